//! End-to-end tests of `dexplan sim bin`: a settled clutter scene, its PLY cloud read back, labels,
//! poses and MCAP files, ISF planning on the unsegmented cloud (thesis Fig. 2.8), and bad input.

use crate::common::{assert_ok, dexplan, stderr};
use dexplan_geometry::io::read_cloud;
use serde_json::Value;

/// A small, noise-free, top-down camera: quick and mostly the bin's contents.
const CAMERA: &[&str] =
    &["--width", "160", "--height", "120", "--eye", "0,0,0.55", "--target", "0,0,0", "--hfov", "40"];

fn read_json(path: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn sim_bin_writes_a_settled_cloud_with_labels_poses_and_mcap_and_isf_plans_on_it() {
    let dir = tempfile::tempdir().unwrap();
    let mut args = vec![
        "sim",
        "bin",
        "--n",
        "8",
        "--seed",
        "1",
        "--out",
        "scene.ply",
        "--labels",
        "labels.json",
        "--poses",
        "poses.json",
        "--mcap",
        "settle.mcap",
        "--noise",
        "0,0",
        "--json",
    ];
    args.extend_from_slice(CAMERA);
    let out = dexplan(&args, dir.path());
    assert_ok(&out);
    let summary: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["schema"], "dexplan.sim-bin/1");
    assert_eq!(summary["settled"], true);
    assert_eq!(summary["objects"], 8);
    assert_eq!(summary["in_bin"], 8);
    assert!(summary["simulated_s"].as_f64().unwrap() < 10.0);
    let text = stderr(&out);
    assert!(text.contains("8 of 8 objects in the bin, 0 escaped; settled after"), "{text}");

    // The PLY reads back with normals and the point count of the summary.
    let cloud = read_cloud(&dir.path().join("scene.ply")).unwrap();
    assert_eq!(cloud.len() as u64, summary["points"].as_u64().unwrap());
    assert!(cloud.len() > 160 * 120 / 2);
    assert!(cloud.normals().unwrap().iter().all(|n| (n.norm() - 1.0).abs() < 1e-6));
    let b = cloud.aabb().unwrap();
    assert!(b.min.z > -0.011 && b.max.z < 0.4, "ground at -1 cm, objects below 40 cm: {b:?}");

    // Labels: one per point; bin and several objects present, counts match the summary.
    let labels = read_json(&dir.path().join("labels.json"));
    assert_eq!(labels["schema"], "dexplan.bin-labels/1");
    let codes: Vec<u64> = labels["labels"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
    assert_eq!(codes.len(), cloud.len());
    let on_objects = codes.iter().filter(|c| **c >= 2).count() as u64;
    assert_eq!(on_objects, summary["points_by_label"]["objects"].as_u64().unwrap());
    assert!(on_objects > 1000, "objects fill much of the top view: {on_objects}");
    // Object points lie above the bin floor (z = 0) and inside its footprint.
    for (p, c) in cloud.points().iter().zip(&codes) {
        if *c >= 2 {
            assert!(p.z > -1e-3 && p.x.abs() < 0.181 && p.y.abs() < 0.141, "{p:?}");
        }
    }

    // Poses: eight objects inside the bin footprint, unit quaternions.
    let poses = read_json(&dir.path().join("poses.json"));
    assert_eq!(poses["schema"], "dexplan.bin-scene/1");
    let objects = poses["objects"].as_array().unwrap();
    assert_eq!(objects.len(), 8);
    for o in objects {
        let p: Vec<f64> = o["world_from_object"]["position"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert!(p[0].abs() < 0.18 && p[1].abs() < 0.14 && p[2] > 0.0, "{o}");
        let q: f64 = o["world_from_object"]["quaternion_xyzw"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap().powi(2))
            .sum();
        assert!((q - 1.0).abs() < 1e-9);
    }

    // MCAP: a real file with the magic at both ends.
    let mcap = std::fs::read(dir.path().join("settle.mcap")).unwrap();
    assert!(mcap.len() > 10_000);
    assert_eq!(&mcap[..8], b"\x89MCAP0\r\n");
    assert_eq!(&mcap[mcap.len() - 8..], b"\x89MCAP0\r\n");
    let mut counts = std::collections::BTreeMap::<String, usize>::new();
    let (mut last_time, mut last_tf_frames) = (0, 0);
    for m in mcap::MessageStream::new(&mcap).unwrap() {
        let m = m.unwrap();
        assert!(m.log_time >= last_time, "messages in time order");
        last_time = m.log_time;
        *counts.entry(m.channel.topic.clone()).or_default() += 1;
        if m.channel.topic == "/tf" {
            let json: Value = serde_json::from_slice(&m.data).unwrap();
            last_tf_frames = json["transforms"].as_array().unwrap().len();
        }
    }
    let settle_s = summary["simulated_s"].as_f64().unwrap();
    assert_eq!(counts["/scene"], 1);
    assert_eq!(counts["/cloud"], 1);
    assert_eq!(counts["/log"], 1);
    assert!(counts["/tf"] as f64 >= settle_s / 0.01, "a frame every 10 ms: {counts:?}");
    assert_eq!(last_tf_frames, 8, "the final frame places every object");

    // Same seed, same cloud, bit for bit.
    let mut again = vec!["sim", "bin", "--n", "8", "--seed", "1", "--out", "again.ply", "--noise", "0,0"];
    again.extend_from_slice(CAMERA);
    assert_ok(&dexplan(&again, dir.path()));
    assert_eq!(
        std::fs::read(dir.path().join("again.ply")).unwrap(),
        std::fs::read(dir.path().join("scene.ply")).unwrap()
    );

    // Clutter planning on the unsegmented cloud (Fig. 2.8): the bin's floor, walls and the
    // ground go into the collision-only scene, so the valid grasps hold objects.
    let plan = dexplan(
        &[
            "plan",
            "--hand",
            "parallel-curved",
            "--cloud",
            "scene.ply",
            "--support-planes",
            "8",
            "--clusters",
            "40",
            "--samples",
            "300",
            "--out",
            "grasps.json",
        ],
        dir.path(),
    );
    assert_ok(&plan);
    assert!(
        stderr(&plan).contains("points on support planes into the collision-only scene"),
        "{}",
        stderr(&plan)
    );
    let grasps = read_json(&dir.path().join("grasps.json"));
    let valid: Vec<&Value> = grasps["grasps"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|g| {
            g["collision"] == false
                && g["contacts"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .all(|c| c["points"].as_array().unwrap().len() >= 3)
        })
        .collect();
    assert!(valid.len() >= 5, "{} valid grasps", valid.len());
    // Every contact point of the valid grasps is a cloud point on an object (label >= 2).
    let label_of = |p: &Value| {
        let q: Vec<f64> = p.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        let i = cloud
            .points()
            .iter()
            .position(|c| (c.x - q[0]).abs() < 1e-9 && (c.y - q[1]).abs() < 1e-9 && (c.z - q[2]).abs() < 1e-9)
            .expect("contact points are cloud points");
        codes[i]
    };
    for g in &valid {
        for c in g["contacts"].as_array().unwrap() {
            for p in c["points"].as_array().unwrap() {
                assert!(label_of(p) >= 2, "contact on the bin or ground: {g}");
            }
        }
    }
}

#[test]
fn sim_bin_refuses_to_overwrite_and_rejects_bad_input_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("taken.ply"), "x").unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec!["sim", "bin", "--width", "32", "--height", "24"];
        args.extend_from_slice(extra);
        dexplan(&args, dir.path())
    };
    let check = |out: std::process::Output, needle: &str| {
        assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
        let e = stderr(&out);
        assert!(e.contains(needle), "{needle:?} not in {e:?}");
        assert_eq!(e.trim().lines().count(), 1, "one-line message: {e}");
    };
    check(run(&["--out", "taken.ply"]), "taken.ply: file exists; pass --force");
    check(run(&["--out", "a.ply", "--n", "0"]), "--n must be at least 1");
    check(run(&["--out", "a.ply", "--objects", "missing.obj"]), "missing.obj");
    check(run(&["--out", "a.ply", "--bin", "0.36,nan,0.1"]), "--bin");
    check(run(&["--out", "a.ply", "--bin", "0.05,0.05,0.05"]), "does not fit");
    check(run(&["--out", "a.ply", "--noise=-1,0"]), "noise");
    check(run(&["--out", "a.ply", "--labels", "a.ply"]), "name the same file");
    check(run(&["--out", "a.ply", "--eye", "0,0,0.1", "--target", "0,0,0.1"]), "camera");
    assert!(!dir.path().join("a.ply").exists(), "nothing written on bad input");
    // With --force the existing file is replaced by a readable cloud.
    assert_ok(&run(&["--out", "taken.ply", "--force", "--n", "2"]));
    assert!(read_cloud(&dir.path().join("taken.ply")).unwrap().len() > 100);
}

#[test]
fn sim_bin_drops_given_meshes_in_turn() {
    let dir = tempfile::tempdir().unwrap();
    let cube = [
        "object", "gen", "box", "--param", "x=0.04", "--param", "y=0.04", "--param", "z=0.04", "--out",
        "cube.obj",
    ];
    assert_ok(&dexplan(&cube, dir.path()));
    assert_ok(&dexplan(
        &["object", "gen", "sphere", "--param", "radius=0.03", "--out", "ball.stl"],
        dir.path(),
    ));
    let out = dexplan(
        &[
            "sim",
            "bin",
            "--objects",
            "cube.obj,ball.stl",
            "--n",
            "3",
            "--out",
            "s.ply",
            "--poses",
            "p.json",
            "--drop-interval",
            "0.2",
            "--width",
            "64",
            "--height",
            "48",
        ],
        dir.path(),
    );
    assert_ok(&out);
    let poses = read_json(&dir.path().join("p.json"));
    let names: Vec<&str> =
        poses["objects"].as_array().unwrap().iter().map(|o| o["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["cube_0", "ball_1", "cube_2"]);
    let t: Vec<f64> =
        poses["objects"].as_array().unwrap().iter().map(|o| o["spawn_time_s"].as_f64().unwrap()).collect();
    assert!(t[1] >= t[0] + 0.2 - 1e-9 && t[2] >= t[1] + 0.2 - 1e-9, "{t:?}");
    assert_eq!(poses["settled"], true);
}
