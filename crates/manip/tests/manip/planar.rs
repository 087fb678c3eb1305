//! Closed-loop runs of the planar scenario (thesis 7.3) in the rapier simulator.

use dexplan_manip::mic::{ControllerSettings, HighLevel};
use dexplan_manip::run::{RunSettings, run_planar};

fn settings(high_level: HighLevel, mass_error: f64, horizon: f64) -> RunSettings {
    let mut s = RunSettings {
        controller: ControllerSettings { high_level, ..Default::default() },
        mass_error,
        ..Default::default()
    };
    s.scenario.horizon = horizon;
    s
}

/// MIC on the nominal plant converges on every axis (thesis 7.3: 3.14 s under 20% mass error;
/// measured here 1.27 s nominal). The z offset of earlier versions was rapier's default joint
/// damping (0.1 N m s/rad per multibody DOF), see `joint_damping_slows_the_gravity_axis`.
#[test]
fn mic_settles_every_axis_on_the_nominal_plant() {
    let r = run_planar(&settings(HighLevel::Mic, 0.0, 4.0), None).unwrap();
    assert!(!r.grasp_lost, "grasp lost");
    assert_eq!(r.qp_failures, 0);
    let t = r
        .settling_time
        .unwrap_or_else(|| panic!("not settled: {:?} final {:?}", r.settling_axes, r.final_error));
    assert!(t < 3.0, "{t}");
    let e = r.final_error;
    assert!(e[0].abs() < 2e-4 && e[1].abs() < 2e-4 && e[2].abs() < 0.05f64.to_radians(), "{e:?}");
}

/// With rapier's default joint damping the object creeps: the commanded force above the
/// weight goes into the joints, z stays millimetres off the goal long after x and theta settle.
#[test]
fn joint_damping_slows_the_gravity_axis() {
    let mut s = settings(HighLevel::Mic, 0.0, 6.0);
    s.scenario.joint_damping = 0.1;
    let damped = run_planar(&s, None).unwrap();
    assert!(damped.final_error[1].abs() > 1e-3, "{:?}", damped.final_error);
    assert!(damped.settling_axes[1].is_none());
}

/// RMC (H-inf controller of the `planar` preset + feedback linearisation + the ch. 7 QP) on the
/// nominal plant: settles within a second (thesis 8.5: 0.72 s) and faster than MIC (measured
/// 0.61 s vs 1.27 s: 2.1x, short of the 3x target).
#[test]
fn rmc_settles_fast_on_the_nominal_plant() {
    let rmc = run_planar(&settings(HighLevel::Rmc, 0.0, 3.0), None).unwrap();
    assert!(!rmc.grasp_lost && rmc.qp_failures == 0);
    let t = rmc
        .settling_time
        .unwrap_or_else(|| panic!("not settled: {:?} final {:?}", rmc.settling_axes, rmc.final_error));
    assert!(t < 1.0, "{t}");
    let mic = run_planar(&settings(HighLevel::Mic, 0.0, 3.0), None).unwrap();
    let tm = mic.settling_time.expect("MIC settles");
    assert!(1.5 * t <= tm, "RMC {t} s vs MIC {tm} s");
}

/// A robust controller synthesised for another period, or an unknown preset, is an error.
#[test]
fn rmc_rejects_a_mismatched_controller_and_unknown_presets() {
    let mut s = settings(HighLevel::Rmc, 0.0, 0.1);
    s.robust = Some(
        dexplan_manip::rmc::RobustController::from_preset(&dexplan_manip::lti::RmcPreset::planar(), 0.004)
            .unwrap(),
    );
    assert!(run_planar(&s, None).unwrap_err().to_string().contains("control period"));
    let mut s = settings(HighLevel::Rmc, 0.0, 0.1);
    s.controller.rmc_preset = "table-9.9".into();
    assert!(run_planar(&s, None).unwrap_err().to_string().contains("table-9.9"));
}

/// Prints the MIC, DOB and RMC numbers at 0 and 20% mass error (run with `--ignored --nocapture`).
#[test]
#[ignore = "report, not a check"]
fn report_mic_dob_rmc_at_20_percent() {
    for hl in [HighLevel::Mic, HighLevel::Dob, HighLevel::Rmc] {
        for me in [0.0, 0.2] {
            let r = run_planar(&settings(hl, me, 12.0), None).unwrap();
            eprintln!(
                "{hl:?} mass error {me}: settling {:?} axes {:?} final {:?} lost {} qp failures {}",
                r.settling_time, r.settling_axes, r.final_error, r.grasp_lost, r.qp_failures
            );
        }
    }
}

/// Same inputs, same trajectory, bit for bit.
#[test]
fn runs_are_deterministic() {
    for hl in [HighLevel::Dob, HighLevel::Rmc] {
        let a = run_planar(&settings(hl, 0.2, 0.5), None).unwrap();
        let b = run_planar(&settings(hl, 0.2, 0.5), None).unwrap();
        assert_eq!(a, b);
    }
}
