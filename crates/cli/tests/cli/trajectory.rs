//! End-to-end tests of `dexplan trajectory` (GTO, thesis ch. 6) and `dexplan bench gto` on real
//! files: trajectories from the pre-grasp to each grasp within the step bounds, the MCAP log,
//! determinism across thread counts, refusal to overwrite, and bad grasp files (missing fields,
//! grasps of another hand, NaN poses) that exit 2 naming the file and the grasp.

use std::path::Path;
use std::process::Output;

use crate::common::{assert_ok, dexplan, stderr};

fn assert_input_error(out: &Output, needles: &[&str]) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    let last = err.lines().last().unwrap_or("");
    assert!(
        last.starts_with("error: ") && needles.iter().all(|n| last.contains(n)),
        "{needles:?} not in {err:?}"
    );
}

fn json(d: &Path, name: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(d.join(name)).unwrap()).unwrap()
}

/// `b.ply` (a 5 x 5 x 10 cm box) and `g.json` (BarrettHand precision grasps on it) in `d`.
fn box_and_grasps(d: &Path) {
    let make = [
        "object", "gen", "box", "--param", "x=0.05", "--param", "y=0.05", "--param", "z=0.1", "--out",
        "b.stl",
    ];
    assert_ok(&dexplan(&make, d));
    assert_ok(&dexplan(&["cloud", "sample", "b.stl", "-n", "2000", "--out", "b.ply"], d));
    let plan = [
        "plan",
        "--hand",
        "barrett-bh8-282",
        "--cloud",
        "b.ply",
        "--method",
        "precision",
        "--samples",
        "6",
        "--out",
        "g.json",
    ];
    let out = dexplan(&plan, d);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn trajectories_lead_from_the_pregrasp_to_each_grasp_deterministically() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    box_and_grasps(d);
    let args = [
        "trajectory",
        "--hand",
        "barrett-bh8-282",
        "--cloud",
        "b.ply",
        "--grasps",
        "g.json",
        "--out",
        "t.json",
        "--mcap",
        "t.mcap",
        "--threads",
        "1",
    ];
    let out = dexplan(&args, d);
    assert_ok(&out);
    assert!(stderr(&out).contains("trajectories collision-free"), "{}", stderr(&out));
    let doc = json(d, "t.json");
    assert_eq!(doc["schema"], "dexplan.trajectory/1");
    assert_eq!(doc["hand"], "barrett-bh8-282");
    let grasps = json(d, "g.json");
    let valid: Vec<&serde_json::Value> =
        grasps["grasps"].as_array().unwrap().iter().filter(|g| g.get("rejected").is_none()).collect();
    let ts = doc["trajectories"].as_array().unwrap();
    assert_eq!(ts.len(), valid.len());
    let samples = doc["settings"]["samples"].as_u64().unwrap() as usize;
    assert_eq!(samples, 30);
    let mut free = 0;
    for t in ts {
        let g = &grasps["grasps"][t["grasp"].as_u64().unwrap() as usize];
        let w = t["waypoints"].as_array().unwrap();
        assert_eq!(w.len(), samples);
        // Ends at the grasp, starts lifted by `lift` (plus `rise`) from it.
        let last = &w[samples - 1];
        assert_eq!(floats(&last["q"]), floats(&g["q"]));
        assert_eq!(floats(&last["palm"]["translation"]), floats(&g["palm"]["translation"]));
        let (p0, pg) = (floats(&w[0]["palm"]["translation"]), floats(&g["palm"]["translation"]));
        let dist = p0.iter().zip(&pg).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
        let (lift, rise) = (t["lift"].as_f64().unwrap(), t["rise"].as_f64().unwrap());
        assert!(dist >= lift - 1e-9 && dist <= lift + rise + 1e-9 && lift > 0.05, "{dist} {lift} {rise}");
        // Joint steps within Delta_q = 0.4 rad (the BarrettHand's DOFs are revolute).
        for pair in w.windows(2) {
            let (a, b) = (floats(&pair[0]["q"]), floats(&pair[1]["q"]));
            assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() <= 0.4 + 1e-6));
        }
        let pen = t["max_penetration"].as_f64().unwrap();
        assert_eq!(t["collision_free"].as_bool().unwrap(), pen <= 1e-3, "{pen}");
        free += usize::from(t["collision_free"].as_bool().unwrap());
    }
    assert!(free >= 1);
    let mcap = std::fs::read(d.join("t.mcap")).unwrap();
    assert!(mcap.starts_with(b"\x89MCAP0\r\n") && mcap.len() > 10_000, "{} bytes", mcap.len());
    // The same at two threads; and no overwrite without --force.
    let mut two = args.to_vec();
    two[8] = "t2.json";
    two[10] = "t2.mcap";
    two[12] = "2";
    assert_ok(&dexplan(&two, d));
    assert_eq!(std::fs::read(d.join("t.json")).unwrap(), std::fs::read(d.join("t2.json")).unwrap());
    let again = dexplan(&args, d);
    assert_input_error(&again, &["t.json"]);
}

#[test]
fn bad_grasp_files_exit_2_naming_the_file_and_the_grasp() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    box_and_grasps(d);
    let text = std::fs::read_to_string(d.join("g.json")).unwrap();
    let mut doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    let run = |file: &str| {
        dexplan(
            &[
                "trajectory",
                "--hand",
                "barrett-bh8-282",
                "--cloud",
                "b.ply",
                "--grasps",
                file,
                "--out",
                "o.json",
            ],
            d,
        )
    };
    // A missing field.
    let mut missing = doc.clone();
    missing["grasps"][0].as_object_mut().unwrap().remove("q");
    std::fs::write(d.join("missing.json"), missing.to_string()).unwrap();
    assert_input_error(&run("missing.json"), &["missing.json", "grasp 0", "\"q\""]);
    // A NaN palm pose (JSON has no NaN: written as a string, or as null by serde).
    let nan = text.replacen("\"translation\": [", "\"translation\": [NaN, ", 1);
    std::fs::write(d.join("nan.json"), nan).unwrap();
    assert_input_error(&run("nan.json"), &["nan.json"]);
    let mut null = doc.clone();
    null["grasps"][1]["palm"]["translation"][0] = serde_json::Value::Null;
    std::fs::write(d.join("null.json"), null.to_string()).unwrap();
    assert_input_error(&run("null.json"), &["null.json", "grasp 1", "palm"]);
    // Grasps of another hand.
    let mut other = doc.clone();
    other["hand"] = "parallel-jaw".into();
    std::fs::write(d.join("other.json"), other.to_string()).unwrap();
    assert_input_error(&run("other.json"), &["other.json", "parallel-jaw", "barrett-bh8-282"]);
    // The right hand name with the wrong number of joints.
    doc["grasps"][2]["q"] = serde_json::json!([0.1, 0.2]);
    std::fs::write(d.join("dofs.json"), doc.to_string()).unwrap();
    assert_input_error(&run("dofs.json"), &["dofs.json", "grasp 2", "4 DOFs"]);
    assert!(!d.join("o.json").exists());
}

#[test]
fn bench_gto_reports_the_table_6_1_protocol() {
    let tmp = tempfile::tempdir().unwrap();
    let out = dexplan(
        &["bench", "gto", "--objects", "soup_can", "--samples", "4", "--top", "2", "--json"],
        tmp.path(),
    );
    assert_ok(&out);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["schema"], "dexplan.bench.gto/1");
    let row = &doc["objects"][0];
    assert_eq!(row["object"], "soup_can");
    let (free, grasps) =
        (row["collision_free_trajectories"].as_u64().unwrap(), row["grasps"].as_u64().unwrap());
    assert!(grasps <= 2 && free <= grasps && grasps >= 1, "{row}");
    assert!(doc["summary"]["ms_per_trajectory"].as_f64().unwrap() > 0.0);
}
