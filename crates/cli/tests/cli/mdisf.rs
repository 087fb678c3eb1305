//! `dexplan plan --method mdisf` and `dexplan bench mdisf` (thesis ch. 6).

use std::process::Output;

use crate::common::{assert_ok, dexplan, stderr};

/// Exit 2 with a one-line message containing `needle`.
fn assert_input_error(out: &Output, needle: &str) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    assert!(
        err.lines().last().unwrap_or("").starts_with("error: ") && err.contains(needle),
        "{needle:?} not in {err:?}"
    );
}

#[test]
fn plan_mdisf_writes_ranked_grasps_with_force_closure_and_q_gsp() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let make =
        ["object", "gen", "cylinder", "--param", "radius=0.034", "--param", "height=0.102", "--out", "c.stl"];
    assert_ok(&dexplan(&make, d));
    assert_ok(&dexplan(&["cloud", "sample", "c.stl", "-n", "2000", "--out", "c.ply"], d));
    for mode in ["power", "precision"] {
        let out_file = format!("{mode}.json");
        let plan = [
            "plan",
            "--hand",
            "barrett-bh8-282",
            "--cloud",
            "c.ply",
            "--method",
            "mdisf",
            "--mode",
            mode,
            "--out",
            &out_file,
            "--threads",
            "1",
        ];
        let out = dexplan(&plan, d);
        assert!(matches!(out.status.code(), Some(0 | 3)), "{}", stderr(&out));
        let doc: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join(&out_file)).unwrap()).unwrap();
        assert_eq!(
            (doc["schema"].as_str(), doc["method"].as_str()),
            (Some("dexplan.grasps/1"), Some("mdisf"))
        );
        assert_eq!(doc["mdisf_settings"]["mode"], mode);
        let grasps = doc["grasps"].as_array().unwrap();
        assert_eq!(grasps.len(), 10);
        // Collision-free grasps come first, each with its force closure and Q_gsp; a plan without a
        // force-closure grasp says why.
        let free: Vec<&serde_json::Value> = grasps.iter().take_while(|g| g["collision"] == false).collect();
        assert!(free.iter().all(|g| g["force_closure"].is_boolean() && g["q_gsp"].is_number()), "{doc}");
        assert!(grasps[free.len()..].iter().all(|g| g["collision"] == true));
        if out.status.code() == Some(3) {
            assert!(doc["diagnosis"].as_str().unwrap().contains("no valid grasp"), "{doc}");
        } else {
            assert!(free.iter().any(|g| g["force_closure"] == true));
            assert!(stderr(&out).contains("force closure"), "{}", stderr(&out));
        }
        // Same seed at two threads: the same file (timings aside).
        let two = format!("{mode}2.json");
        let out2 = dexplan(&[&plan[..10], &[&two, "--threads", "2"]].concat(), d);
        assert_eq!(out2.status.code(), out.status.code());
        let strip = |s: String| s.lines().filter(|l| !l.contains("seconds")).collect::<Vec<_>>().join("\n");
        assert_eq!(
            strip(std::fs::read_to_string(d.join(&two)).unwrap()),
            strip(std::fs::read_to_string(d.join(&out_file)).unwrap())
        );
        assert_input_error(&dexplan(&plan, d), &out_file);
    }
    // A gripper is refused with a one-line message naming the cloud.
    let gripper =
        ["plan", "--hand", "parallel-jaw", "--cloud", "c.ply", "--method", "mdisf", "--out", "x.json"];
    assert_input_error(&dexplan(&gripper, d), "c.ply");
}

/// `bench mdisf` (Table 6.1 protocol) on three objects in power mode at seed 1: the report adds up
/// and the collision-free count does not drop below what MDISF measured (see CHANGELOG: 17 of 30
/// on soup_can, mug, screwdriver when this test was written; margin 4).
#[test]
fn bench_mdisf_reports_table_6_1_and_does_not_regress() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let args = [
        "bench",
        "mdisf",
        "--json",
        "--objects",
        "soup_can,mug,screwdriver",
        "--mode",
        "power",
        "--plot",
        "p.png",
    ];
    let out = dexplan(&args, d);
    assert_ok(&out);
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["schema"], "dexplan.bench.mdisf/1");
    let rows = r["objects"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    let mut free = 0;
    for o in rows {
        let n = |k: &str| o[k].as_u64().unwrap_or_else(|| panic!("{k}: {o}"));
        assert_eq!(n("samples"), 10);
        assert!(n("valid") <= n("collision_free") && n("force_closure") <= n("collision_free"), "{o}");
        free += n("collision_free");
    }
    let s = &r["summary"][0];
    assert_eq!(s["mode"], "power");
    assert!((s["collision_free_per_object"].as_f64().unwrap() - free as f64 / 3.0).abs() < 1e-12);
    assert!(free >= MEASURED_FREE - MARGIN, "collision-free {free} of 30");
    let png = std::fs::read(d.join("p.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

/// Collision-free grasps of `bench_mdisf_reports_table_6_1_and_does_not_regress` when written.
const MEASURED_FREE: u64 = 17;
/// Allowed drop.
const MARGIN: u64 = 4;
