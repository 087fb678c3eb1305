//! End-to-end tests of `dexplan manip run --scenario cylinder` (thesis 8.5) and
//! `dexplan manip gait run` (thesis 9.4) in the simulator.

use crate::common::{assert_ok, dexplan, stderr};

#[test]
fn cylinder_run_settles_and_writes_its_outputs_once() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "manip",
        "run",
        "--scenario",
        "cylinder",
        "--horizon",
        "4",
        "--out",
        "r.json",
        "--plot",
        "e.png",
        "--json",
    ];
    let out = dexplan(&args, dir.path());
    assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["scenario"], "cylinder");
    assert_eq!(v["grasp_lost"], false);
    let t = v["settling_time"].as_f64().expect("settled");
    assert!(t > 0.5 && t < 3.5, "{t}");
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("r.json")).unwrap()).unwrap();
    assert_eq!(run["schema"], "dexplan.manip_run_spatial/1");
    assert_eq!(run["error"][0].as_array().unwrap().len(), 6);
    let png = std::fs::read(dir.path().join("e.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let again = dexplan(&args, dir.path());
    assert_eq!(again.status.code(), Some(2), "{}", stderr(&again));
}

#[test]
fn cylinder_and_gait_runs_reject_what_they_do_not_do_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    for (args, needle) in [
        (vec!["manip", "run", "--scenario", "sphere"], "accepted: planar, cylinder"),
        (vec!["manip", "run", "--scenario", "cylinder", "--controller", "rmc"], "accepted: mic"),
        (vec!["manip", "run", "--scenario", "cylinder", "--sweep", "mass=1:2"], "mass=FROM:TO:COUNT"),
        (vec!["manip", "gait", "run", "--scenario", "flip-box"], "not yet"),
        (vec!["manip", "gait", "run", "--target", "0"], "--target"),
        (vec!["manip", "gait"], "--state"),
    ] {
        let out = dexplan(&args, dir.path());
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        let err = stderr(&out);
        assert!(err.contains(needle), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
}

#[test]
fn gait_run_reports_rotation_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    let args = ["manip", "gait", "run", "--target", "20", "--json", "--out", "g.json", "--plot", "g.png"];
    let out = dexplan(&args, dir.path());
    assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["gaits"], true);
    assert_eq!(v["unsafe_releases"], 0);
    let rot = v["max_rotation_deg"].as_f64().unwrap();
    assert!(rot > 15.0, "{rot}");
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("g.json")).unwrap()).unwrap();
    assert_eq!(run["schema"], "dexplan.gait_run/1");
    assert!(dir.path().join("g.png").exists());
    let text = dexplan(&["manip", "gait", "run", "--target", "5", "--no-gaits"], dir.path());
    assert_ok(&text);
    assert!(String::from_utf8_lossy(&text.stdout).contains("without gaits"));
}
