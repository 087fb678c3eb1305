//! End-to-end tests of `dexplan assembly train|eval` and `dexplan bench env`
//! (thesis ch. 10): a short training run writes a policy and a curve PNG;
//! eval reads it on variants; a corrupt policy, a policy of another task and
//! an unknown variant exit 2 naming the problem.

use crate::common::{assert_ok, dexplan, stderr};

#[test]
fn train_writes_a_policy_and_curve_that_eval_reads() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "assembly",
        "train",
        "--task",
        "lego-2x2",
        "--algo",
        "td3",
        "--seed",
        "3",
        "--episodes",
        "3",
        "--stop-after",
        "0",
        "--out",
        "policy.json",
        "--curve",
        "curve.png",
        "--json",
    ];
    let out = dexplan(&args, dir.path());
    assert_ok(&out);
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["rollouts"], 3);
    assert!(summary["env_steps"].as_u64().unwrap() >= 3);
    let png = std::fs::read(dir.path().join("curve.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let policy: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("policy.json")).unwrap()).unwrap();
    assert_eq!(policy["schema"], "dexplan.assembly-policy/1");
    assert_eq!(policy["task"], "lego-2x2");
    // Same seed, same policy.
    let again = dexplan(&[&args[..12], &["--out", "again.json", "--json"]].concat(), dir.path());
    assert_ok(&again);
    let a = std::fs::read_to_string(dir.path().join("policy.json")).unwrap();
    let b = std::fs::read_to_string(dir.path().join("again.json")).unwrap();
    let strip = |s: &str| {
        let mut v: serde_json::Value = serde_json::from_str(s).unwrap();
        v.as_object_mut().unwrap().remove("training");
        v
    };
    assert_eq!(strip(&a), strip(&b));
    let eval = dexplan(
        &[
            "assembly",
            "eval",
            "--policy",
            "policy.json",
            "--variant",
            "nominal,clearance-0",
            "--episodes",
            "2",
            "--json",
        ],
        dir.path(),
    );
    assert_ok(&eval);
    let r: serde_json::Value = serde_json::from_slice(&eval.stdout).unwrap();
    assert_eq!(r["variants"][1]["variant"], "clearance-0");
    assert_eq!(r["variants"][1]["successes"], 0);
    // A policy of another task exits 2 naming the file and both tasks.
    let wrong = dexplan(&["assembly", "eval", "--policy", "policy.json", "--task", "ujoint"], dir.path());
    assert_eq!(wrong.status.code(), Some(2));
    assert!(
        stderr(&wrong).contains("policy.json") && stderr(&wrong).contains("lego-2x2"),
        "{}",
        stderr(&wrong)
    );
    // Refuses to overwrite.
    let again = dexplan(&args, dir.path());
    assert_eq!(again.status.code(), Some(2));
    assert!(stderr(&again).contains("policy.json"), "{}", stderr(&again));
}

#[test]
fn bad_policy_files_and_variants_exit_2_naming_them() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("corrupt.json"), "{\"schema\": ").unwrap();
    let out = dexplan(&["assembly", "eval", "--policy", "corrupt.json"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("corrupt.json"), "{}", stderr(&out));
    let other = r#"{"schema": "dexplan.assembly-policy/1", "task": "ujoint", "algo": "td3", "seed": 1,
        "actor": {"schema": "dexplan.mlp/1", "sizes": [9, 3], "activations": ["tanh"], "params": []}}"#;
    std::fs::write(dir.path().join("ujoint.json"), other).unwrap();
    let out = dexplan(&["assembly", "eval", "--policy", "ujoint.json"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("ujoint.json"), "{}", stderr(&out));
    let out = dexplan(&["assembly", "train", "--algo", "bogus", "--out", "p.json"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("guided-ddpg"), "{}", stderr(&out));
    let out = dexplan(
        &["assembly", "train", "--algo", "td3", "--checkpoint", "c.json", "--out", "p.json"],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--checkpoint"), "{}", stderr(&out));
    let out = dexplan(
        &["assembly", "train", "--algo", "guided-ddpg", "--resume", "corrupt.json", "--out", "p.json"],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("corrupt.json"), "{}", stderr(&out));
}

#[test]
fn guided_ddpg_checkpoints_and_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let train = |episodes: &str, extra: &[&str]| {
        let args = [
            &["assembly", "train", "--algo", "guided-ddpg", "--seed", "2", "--stop-after", "0"][..],
            &["--episodes", episodes, "--out", "p.json", "--force", "--json"],
            extra,
        ]
        .concat();
        let out = dexplan(&args, dir.path());
        assert_ok(&out);
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    // One epoch: 4 semi-supervisor batches of 5 rollouts, then 21 actor rollouts.
    let first = train("41", &["--checkpoint", "ck.json", "--curve", "curve.png"]);
    assert_eq!(first["rollouts"], 41);
    assert_eq!(first["supervisor_rollouts"], 20);
    let ck: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("ck.json")).unwrap()).unwrap();
    assert_eq!(ck["schema"], "dexplan.assembly-checkpoint/1");
    assert_eq!(ck["epoch"], 1);
    let png = std::fs::read(dir.path().join("curve.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    // The checkpoint is not overwritten without --force, unless resumed from.
    let out = dexplan(
        &[
            "assembly",
            "train",
            "--algo",
            "guided-ddpg",
            "--episodes",
            "41",
            "--checkpoint",
            "ck.json",
            "--out",
            "q.json",
        ],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(2));
    let resumed = train("43", &["--resume", "ck.json", "--checkpoint", "ck.json"]);
    assert_eq!(resumed["rollouts"], 43);
    assert!(resumed["env_steps"].as_u64().unwrap() > first["env_steps"].as_u64().unwrap());
}

#[test]
fn bench_env_reports_steps_per_second_and_servo_insertions() {
    let dir = tempfile::tempdir().unwrap();
    let out = dexplan(
        &["bench", "env", "--steps", "2000", "--variants", "nominal,clearance-0", "--json"],
        dir.path(),
    );
    assert_ok(&out);
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["schema"], "dexplan.bench.env/1");
    let nominal = &r["variants"][0]["servo"];
    assert!(nominal["insertions"].as_u64().unwrap() >= 5, "{nominal}");
    assert_eq!(r["variants"][1]["servo"]["insertions"], 0);
    assert!(r["nominal_min_steps_per_second"].as_f64().unwrap() > 0.0);
    let out = dexplan(&["bench", "env", "--variants", "bogus"], dir.path());
    assert_eq!(out.status.code(), Some(2));
}
