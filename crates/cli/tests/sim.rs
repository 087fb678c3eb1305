//! End-to-end tests of `dexplan verify` (and the demo's physical verification).

use std::process::Output;

mod common;
use common::{assert_ok, dexplan, stderr};

fn assert_input_error(out: &Output, needle: &str) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    let last = err.lines().last().unwrap_or("");
    assert!(last.starts_with("error: ") && err.contains(needle), "{needle:?} not in {err:?}");
    assert_eq!(err.trim().lines().count(), 1, "one-line message expected: {err:?}");
}

/// Plans a few ISF grasps on a 2 cm cylinder; returns the temp dir.
fn planned_cylinder() -> tempfile::TempDir {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let make =
        ["object", "gen", "cylinder", "--param", "radius=0.01", "--param", "height=0.06", "--out", "cyl.stl"];
    assert_ok(&dexplan(&make, d));
    assert_ok(&dexplan(&["cloud", "sample", "cyl.stl", "-n", "1500", "--out", "cyl.ply"], d));
    let plan =
        ["plan", "--hand", "parallel-curved", "--cloud", "cyl.ply", "--samples", "8", "--out", "g.json"];
    assert_ok(&dexplan(&plan, d));
    tmp
}

#[test]
fn verify_lifts_planned_grasps_and_reports_json() {
    let tmp = planned_cylinder();
    let d = tmp.path();
    let args = [
        "verify",
        "--hand",
        "parallel-curved",
        "--object",
        "cyl.stl",
        "--grasps",
        "g.json",
        "--max-grasps",
        "3",
        "--valid-only",
        "--json",
    ];
    let out = dexplan(&args, d);
    assert_ok(&out);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["schema"], "dexplan.verify/1");
    assert_eq!(json["tested"], 3);
    let results = json["results"].as_array().unwrap();
    assert_eq!(results.len(), 3);
    // Collision-free ISF grasps of a 2 cm cylinder with the 1-3 cm gripper hold.
    assert!(json["held"].as_u64().unwrap() >= 2, "{json}");
    for r in results {
        assert!(["held", "slipped", "dropped"].contains(&r["outcome"].as_str().unwrap()));
        if r["outcome"] == "held" {
            assert!(r["object_rise"].as_f64().unwrap() > 0.09);
            assert!(r["slip_distance"].as_f64().unwrap() < 0.005);
        }
    }
    // Thread count does not change the results; the cloud works as an object too.
    let mut one = args.to_vec();
    one.extend(["--threads", "1"]);
    let out1 = dexplan(&one, d);
    assert_ok(&out1);
    assert_eq!(out1.stdout, out.stdout);
    let table = dexplan(
        &[
            "verify",
            "--hand",
            "parallel-curved",
            "--object",
            "cyl.ply",
            "--grasps",
            "g.json",
            "--max-grasps",
            "1",
        ],
        d,
    );
    assert_ok(&table);
    let text = String::from_utf8_lossy(&table.stdout);
    assert!(text.contains("held") && text.contains("collision-free grasps held"), "{text}");
}

#[test]
fn verify_errors_are_clear() {
    let tmp = planned_cylinder();
    let d = tmp.path();
    let base = ["verify", "--hand", "parallel-curved", "--object", "cyl.stl", "--grasps"];
    let mut a = base.to_vec();
    a.push("missing.json");
    let out = dexplan(&a, d);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let out =
        dexplan(&["verify", "--hand", "barrett-bh8-282", "--object", "cyl.stl", "--grasps", "g.json"], d);
    assert_input_error(&out, "g.json: grasp 0 has 1 joint values");
    let mut a = base.to_vec();
    a.extend(["g.json", "--mass=-1"]);
    assert_input_error(&dexplan(&a, d), "--mass");
    std::fs::write(d.join("flat.xyz"), "0 0 0\n1 0 0\n0 1 0\n1 1 0\n").unwrap();
    let out =
        dexplan(&["verify", "--hand", "parallel-curved", "--object", "flat.xyz", "--grasps", "g.json"], d);
    assert_input_error(&out, "flat.xyz");
}
