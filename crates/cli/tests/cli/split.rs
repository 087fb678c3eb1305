//! End-to-end tests of `dexplan split`, `dexplan plan --method split` and `dexplan bench split`
//! (finger splitting, thesis ch. 4) on real files, and their bad-input handling.

use std::f64::consts::PI;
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

/// `can.ply` (a 6.8 cm soup can) and `par.json` (ISF grasps of the parallel-jaw gripper) in `d`.
fn can_and_parallel_grasps(d: &Path) {
    let make =
        ["object", "gen", "cylinder", "--param", "radius=0.034", "--param", "height=0.1", "--out", "can.stl"];
    assert_ok(&dexplan(&make, d));
    assert_ok(&dexplan(&["cloud", "sample", "can.stl", "-n", "3000", "--out", "can.ply"], d));
    let plan =
        ["plan", "--hand", "parallel-jaw", "--cloud", "can.ply", "--samples", "12", "--out", "par.json"];
    assert_ok(&dexplan(&plan, d));
}

fn json(d: &Path, name: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(d.join(name)).unwrap()).unwrap()
}

#[test]
fn split_parallel_grasps_for_the_barrett_end_to_end() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    can_and_parallel_grasps(d);
    let args =
        ["split", "--hand", "barrett-8dof", "--cloud", "can.ply", "--from", "par.json", "--out", "s.json"];
    let out = dexplan(&args, d);
    assert_ok(&out);
    assert!(stderr(&out).contains("split grasps valid"), "{}", stderr(&out));
    let par = json(d, "par.json");
    let valid = par["grasps"].as_array().unwrap().iter().filter(|g| g.get("rejected").is_none()).count();
    let doc = json(d, "s.json");
    assert_eq!(doc["schema"], "dexplan.grasps/1");
    assert_eq!((doc["hand"].as_str(), doc["method"].as_str()), (Some("barrett-8dof"), Some("split")));
    let grasps = doc["grasps"].as_array().unwrap();
    assert_eq!(grasps.len(), valid);
    let stats = doc["split"].as_array().unwrap();
    assert_eq!(stats.len(), valid);
    let (lo, hi) =
        ([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [PI, 2.4435, 0.8378, PI, 2.4435, 0.8378, 2.4435, 0.8378]);
    for (g, s) in grasps.iter().zip(stats) {
        let q: Vec<f64> = g["q"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        assert_eq!(q.len(), 8);
        assert!(
            q.iter().zip(lo.iter().zip(hi)).all(|(v, (l, h))| *v >= l - 1e-12 && *v <= h + 1e-4),
            "{q:?}"
        );
        assert!(s["after"]["q"].as_f64().unwrap() >= s["before"]["q"].as_f64().unwrap());
        let profile: Vec<f64> =
            s["profile"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        assert!(profile.windows(2).all(|w| w[1] > w[0]));
    }
    assert!(grasps.iter().any(|g| g.get("rejected").is_none()), "no valid split grasp");
    // The file readable by the rest of the tool chain.
    assert_ok(&dexplan(
        &["quality", "--hand", "barrett-8dof", "--cloud", "can.ply", "--grasps", "s.json"],
        d,
    ));
    // Not overwritten without --force.
    assert_input_error(&dexplan(&args, d), &["s.json", "--force"]);
}

#[test]
fn bad_grasp_files_exit_2_naming_the_file_and_the_grasp() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    can_and_parallel_grasps(d);
    let par = json(d, "par.json");
    let write = |name: &str, edit: &dyn Fn(&mut serde_json::Value)| {
        let mut doc = par.clone();
        edit(&mut doc);
        std::fs::write(d.join(name), serde_json::to_string(&doc).unwrap()).unwrap();
    };
    let split = |from: &str| {
        dexplan(
            &["split", "--hand", "barrett-8dof", "--cloud", "can.ply", "--from", from, "--out", "o.json"],
            d,
        )
    };
    write("missing.json", &|doc| {
        doc["grasps"][1].as_object_mut().unwrap().remove("palm");
    });
    assert_input_error(&split("missing.json"), &["missing.json", "grasp 1", "palm"]);
    write("nan.json", &|doc| doc["grasps"][2]["palm"]["translation"][0] = serde_json::Value::Null);
    assert_input_error(&split("nan.json"), &["nan.json", "grasp 2", "translation"]);
    write("other.json", &|doc| doc["grasps"][0]["q"] = serde_json::json!([0.0, 0.1, 0.2]));
    assert_input_error(&split("other.json"), &["other.json", "grasp 0", "another hand"]);
    write("barrett.json", &|doc| doc["hand"] = "barrett-8dof".into());
    assert_input_error(&split("barrett.json"), &["barrett.json", "two-finger"]);
    assert_input_error(&split("absent.json"), &["absent.json", "cannot read"]);
    let gripper =
        ["split", "--hand", "parallel-jaw", "--cloud", "can.ply", "--from", "par.json", "--out", "o.json"];
    assert_input_error(&dexplan(&gripper, d), &["can.ply", "at least 3 fingers"]);
    assert!(!d.join("o.json").exists());
}

#[test]
fn plan_method_split_runs_isf_then_splitting() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let make =
        ["object", "gen", "cylinder", "--param", "radius=0.034", "--param", "height=0.1", "--out", "can.stl"];
    assert_ok(&dexplan(&make, d));
    assert_ok(&dexplan(&["cloud", "sample", "can.stl", "-n", "2500", "--out", "can.ply"], d));
    let args =
        ["plan", "--hand", "barrett-8dof", "--cloud", "can.ply", "--method", "split", "--samples", "10"];
    let mut one = args.to_vec();
    one.extend(["--threads", "1", "--out", "a.json"]);
    let out = dexplan(&one, d);
    assert_ok(&out);
    assert!(stderr(&out).contains("parallel grasps (parallel-jaw)"), "{}", stderr(&out));
    let mut two = args.to_vec();
    two.extend(["--threads", "2", "--out", "b.json"]);
    assert_ok(&dexplan(&two, d));
    let (a, b) = (json(d, "a.json"), json(d, "b.json"));
    assert_eq!(a["method"], "split");
    assert_eq!(a["grasps"], b["grasps"], "thread count changed the result");
    assert!(!a["grasps"].as_array().unwrap().is_empty());
}

#[test]
fn bench_split_reports_tables_4_1_4_2_and_fig_4_9() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let args = [
        "bench",
        "split",
        "--objects",
        "soup_can,tennis_ball",
        "--max-points",
        "3000",
        "--grasps",
        "2",
        "--json",
    ];
    let out = dexplan(&args, d);
    assert_ok(&out);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["schema"], "dexplan.bench.split/1");
    let rows = doc["objects"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    let grasps = doc["quality"]["grasps"].as_u64().unwrap();
    assert!((2..=4).contains(&grasps), "{grasps}");
    assert_eq!(doc["quality"]["q_never_lower"].as_u64(), Some(grasps));
    assert_eq!(doc["quality"]["profiles_monotone"].as_u64(), Some(grasps));
    let b = &doc["time_breakdown_ms"];
    let parts = b["cpo"]["total"].as_f64().unwrap()
        + b["ppo"]["total"].as_f64().unwrap()
        + b["map"].as_f64().unwrap();
    let total = b["total"].as_f64().unwrap();
    assert!(parts > 0.0 && parts <= total + 1e-9, "{parts} > {total}");
    for r in rows {
        assert_eq!(r["points"].as_u64(), Some(3000));
        assert!(r["ms_per_grasp"].as_f64().unwrap() > 0.0);
    }
    let table =
        dexplan(&["bench", "split", "--objects", "soup_can", "--max-points", "2000", "--grasps", "1"], d);
    assert_ok(&table);
    let text = String::from_utf8_lossy(&table.stdout);
    assert!(text.contains("Table 4.2") && text.contains("epsilon") && text.contains("#CPO/PPO"), "{text}");
    assert_input_error(&dexplan(&["bench", "split", "--objects", "teapot"], d), &["teapot"]);
}

#[test]
fn bench_split_lift_tests_both_grasps_of_every_pair() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let args = [
        "bench",
        "split",
        "--objects",
        "screwdriver",
        "--max-points",
        "3000",
        "--grasps",
        "3",
        "--lift",
        "--json",
    ];
    let out = dexplan(&args, d);
    assert_ok(&out);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let (row, lift) = (&doc["objects"][0], &doc["lift"]["objects"][0]);
    let n = |v: &serde_json::Value, k: &str| v[k].as_u64().unwrap();
    assert_eq!(n(lift, "parallel_tested"), n(row, "parallel_grasps"));
    assert_eq!(n(lift, "split_tested"), n(row, "valid"));
    assert!(n(lift, "parallel_held") <= n(lift, "parallel_tested"));
    assert!(n(lift, "split_held") <= n(lift, "split_tested"));
    // Measured: the 100 N parallel jaws hold every screwdriver grasp (6 of 6 at full size).
    assert!(n(lift, "parallel_held") >= 2, "{lift}");
    let indices =
        |k: &str| -> Vec<u64> { lift[k].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect() };
    let (pairs, reverse) = (indices("pairs"), indices("reverse"));
    assert!(pairs.iter().chain(&reverse).all(|&i| i < n(row, "parallel_grasps")));
    assert!(pairs.iter().all(|i| !reverse.contains(i)));
    let s = &doc["lift"]["summary"];
    assert_eq!(n(s, "pairs"), pairs.len() as u64);
    assert_eq!(n(s, "split_held"), n(lift, "split_held"));
    assert!(doc["lift"]["protocol"]["pair"].as_str().unwrap().contains("Fig. 4.10"));
}
