//! Closed-loop runs of the spatial cylinder scenario (thesis 8.5: four-finger hand, 0.535 kg
//! cylinder, displacement (4, 4, 11) mm and (0, 0, 0.5) rad) in the rapier simulator.

use dexplan_manip::spatial::{CylinderRunSettings, run_cylinder};

/// MIC moves the cylinder to the goal and settles on every axis without losing the grasp
/// (measured 2.93 s; thesis RMC average 1.31 s).
#[test]
fn mic_settles_the_cylinder_task() {
    let mut s = CylinderRunSettings::default();
    s.scenario.horizon = 4.0;
    let r = run_cylinder(&s).unwrap();
    assert!(!r.grasp_lost, "grasp lost");
    assert_eq!(r.qp_failures, 0);
    let t =
        r.settling_time.unwrap_or_else(|| panic!("not settled: {:?} {:?}", r.settling_axes, r.final_error));
    assert!(t < 3.5, "settling {t} s");
    let e = r.final_error;
    assert!(e[..3].iter().all(|v| v.abs() < 3e-4), "position error {e:?}");
    assert!(e[3..].iter().all(|v| v.abs() < 0.01), "orientation error {e:?}");
    // The held object's weight is carried: F_z converges to m g.
    let fz = r.force.last().unwrap()[2];
    assert!((fz - 0.535 * 9.81).abs() < 0.2, "F_z {fz}");
}

/// A 40% lighter and a 50% heavier object (the belief stays 0.535 kg) are still held and
/// brought within 2 mm; MIC's integral removes the lighter object's z offset slowly
/// (1.5 mm left after 6 s: the reason for RMC in ch. 8).
#[test]
fn mic_holds_the_mass_sweep_ends() {
    for err in [-0.4, 0.5] {
        let mut s = CylinderRunSettings { mass_error: err, ..Default::default() };
        s.scenario.horizon = 6.0;
        let r = run_cylinder(&s).unwrap();
        println!("mass error {err}: settling {:?} axes {:?}", r.settling_time, r.settling_axes);
        assert!(!r.grasp_lost, "mass error {err}: grasp lost");
        assert!(r.final_error[..3].iter().all(|v| v.abs() < 2e-3), "mass error {err}: {:?}", r.final_error);
    }
}

/// Same settings and seed, same run; the seed drives the tactile noise.
#[test]
fn cylinder_runs_are_deterministic_and_seeded() {
    let mut s = CylinderRunSettings::default();
    s.scenario.horizon = 0.5;
    s.scenario.tactile_sigma = 1e-3;
    let a = run_cylinder(&s).unwrap();
    let b = run_cylinder(&s).unwrap();
    assert_eq!(a, b);
    s.seed = 7;
    let c = run_cylinder(&s).unwrap();
    assert_ne!(a.error, c.error);
}
