//! Policy files round-trip bit-exactly; a corrupt file or one for another
//! task is an error naming the file.

use dexplan_assembly::{Algo, AssemblyError, Policy, actor_network};

fn policy() -> Policy {
    Policy { task: "lego-2x2".into(), algo: Algo::Td3, seed: 4, actor: actor_network(9, 3, &[8], 4).unwrap() }
}

#[test]
fn policy_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.json");
    let p = policy();
    p.save(&path, None).unwrap();
    assert_eq!(Policy::load_for(&path, "lego-2x2").unwrap(), p);
}

#[test]
fn another_task_or_a_corrupt_file_names_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.json");
    policy().save(&path, None).unwrap();
    let err = Policy::load_for(&path, "ujoint").unwrap_err();
    assert!(matches!(err, AssemblyError::Policy { .. }));
    assert!(err.to_string().contains("p.json") && err.to_string().contains("lego-2x2"), "{err}");
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, "{\"schema\": \"dexplan.assembly-policy/1\", \"task\": \"lego-2x2\"").unwrap();
    let err = Policy::load(&bad).unwrap_err();
    assert!(err.to_string().contains("bad.json") && err.to_string().contains("not a JSON"), "{err}");
    let other = dir.path().join("mlp.json");
    std::fs::write(&other, actor_network(2, 1, &[], 0).unwrap().to_json()).unwrap();
    let err = Policy::load(&other).unwrap_err();
    assert!(err.to_string().contains("mlp.json") && err.to_string().contains("schema"), "{err}");
}
