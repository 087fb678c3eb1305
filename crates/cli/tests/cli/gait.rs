//! End-to-end tests of `dexplan manip gait` (thesis ch. 9 planner step) on state files.

use crate::common::{assert_ok, dexplan, stderr};

/// Four contacts on a 30 mm cylinder: three on one side, one opposite (finger 4, every joint
/// near a limit). Releasing finger 4 would leave the rest in a half-space: no force closure.
fn write_state(dir: &std::path::Path) {
    let angles = [0.0f64, 0.6, -0.6, std::f64::consts::PI];
    let zs = [0.0, 0.01, -0.01, 0.0];
    let contacts: Vec<serde_json::Value> = angles
        .iter()
        .zip(zs)
        .map(|(a, z)| {
            serde_json::json!({
                "point": [0.03 * a.cos(), 0.03 * a.sin(), 0.1 + z],
                "normal": [-a.cos(), -a.sin(), 0.0],
                "force": 2.0
            })
        })
        .collect();
    let mut q = Vec::new();
    for f in 0..4 {
        q.extend(if f == 3 { [2.3, 0.75, 2.9] } else { [0.6, 0.0, 1.0] });
    }
    let state = serde_json::json!({ "q": q, "contacts": contacts });
    std::fs::write(dir.join("state.json"), state.to_string()).unwrap();
}

#[test]
fn gait_step_never_frees_the_finger_that_holds_force_closure() {
    let dir = tempfile::tempdir().unwrap();
    write_state(dir.path());
    let out =
        dexplan(&["manip", "gait", "--state", "state.json", "--out", "step.json", "--json"], dir.path());
    assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("step.json")).unwrap()).unwrap();
    assert_eq!(v, file);
    assert_eq!(v["schema"], "dexplan.gait_step/1");
    assert_eq!(v["fingers"][3]["remaining_force_closure"], false);
    let k = v["free_finger"].as_u64().expect("a finger can be released") as usize;
    assert_ne!(k, 3);
    assert_eq!(v["fingers"][k]["remaining_force_closure"], true);
    assert_eq!(v["qdot_des"].as_array().unwrap().len(), 3);
    let torque = v["torque"].as_array().unwrap();
    assert_eq!(torque.len(), 12);
    let dofs: Vec<usize> =
        v["free_dofs"].as_array().unwrap().iter().map(|d| d.as_u64().unwrap() as usize).collect();
    for (d, t) in torque.iter().enumerate() {
        if !dofs.contains(&d) {
            assert_eq!(t.as_f64(), Some(0.0), "torque on a held finger's DOF {d}");
        }
    }
    // The output is not overwritten without --force.
    let again = dexplan(&["manip", "gait", "--state", "state.json", "--out", "step.json"], dir.path());
    assert_eq!(again.status.code(), Some(2), "{}", stderr(&again));
    // Text mode names the free finger.
    let text = dexplan(&["manip", "gait", "--state", "state.json"], dir.path());
    assert_ok(&text);
    assert!(String::from_utf8_lossy(&text.stdout).contains("free finger"));
}

#[test]
fn gait_step_rejects_bad_state_files_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("broken.json"), "{\"q\": [0.0], ").unwrap();
    std::fs::write(
        dir.path().join("short.json"),
        "{\"q\": [0.0, 0.1], \"contacts\": [null, null, null, null]}",
    )
    .unwrap();
    for (file, needle) in
        [("broken.json", "not a gait state"), ("short.json", "joint angles"), ("none.json", "cannot read")]
    {
        let out = dexplan(&["manip", "gait", "--state", file], dir.path());
        assert_eq!(out.status.code(), Some(2), "{file}: {}", stderr(&out));
        let err = stderr(&out);
        assert!(err.contains(file) && err.contains(needle), "{file}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
}
