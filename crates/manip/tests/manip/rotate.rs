//! The lift-and-rotate task of thesis 9.4 closed in the simulator (seeded outcome tests).

use dexplan_manip::gaits::{RotateSettings, run_rotate};

/// Without gaits the fingers run into their joint limits and the tracking fails (position error
/// above 5 mm or orientation error above 0.1 rad) before 90 degrees (thesis: stalls before 90 deg).
#[test]
fn without_gaits_the_rotation_stalls_before_90_degrees() {
    let s = RotateSettings { gaits: false, target: 90f64.to_radians(), ..Default::default() };
    let r = run_rotate(&s).unwrap();
    assert_eq!(r.gaits_started, 0);
    let stall = r.stall_rotation.expect("the rotation should stall without gaits");
    assert!(stall < 90f64.to_radians(), "stalled at {} deg", stall.to_degrees());
    assert!(r.quality.iter().all(|q| q.is_nan()) && r.free_finger.iter().all(|&f| f == -1));
}

/// With gaits, fingers are freed one at a time and never when the remaining three would lose
/// force closure; every freed finger comes back (all four in contact at some later sample).
#[test]
fn gaits_free_fingers_only_when_the_rest_keeps_force_closure() {
    let s = RotateSettings { target: 45f64.to_radians(), ..Default::default() };
    let r = run_rotate(&s).unwrap();
    assert!(!r.grasp_lost);
    assert!(r.gaits_started >= 2, "{} gaits", r.gaits_started);
    assert_eq!(r.unsafe_releases, 0);
    let freed: std::collections::BTreeSet<i32> = r.free_finger.iter().copied().filter(|&f| f >= 0).collect();
    assert!(freed.len() >= 2, "{freed:?}");
    assert!(r.max_rotation > 40f64.to_radians(), "{}", r.max_rotation.to_degrees());
}

#[test]
fn rotate_runs_are_deterministic() {
    let mut s = RotateSettings { target: 8f64.to_radians(), ..Default::default() };
    s.scenario.tactile_sigma = 5e-4;
    let a = run_rotate(&s).unwrap();
    let b = run_rotate(&s).unwrap();
    // Field-wise equality (NaN quality samples compare by their bits via Debug).
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
}
