//! The lift-and-rotate task of thesis 9.4 closed in the simulator.

use dexplan_manip::gaits::{RotateSettings, run_rotate};

#[test]
fn probe_rotate() {
    for gaits in [true] {
        let mut s = RotateSettings { gaits, ..Default::default() };
        s.target = 1.5;
        let t0 = std::time::Instant::now();
        let r = run_rotate(&s).unwrap();
        println!("gaits {gaits}: wall {:?} lost {} max_rot {:.3} stall {:?}/{:?} maxpe {:.4} maxoe {:.4} started {} unsafe {}",
            t0.elapsed(), r.grasp_lost, r.max_rotation, r.stall_time, r.stall_rotation, r.max_position_error, r.max_orientation_error, r.gaits_started, r.unsafe_releases);
        for k in (0..r.time.len()).step_by(25) {
            println!("  t {:.2} rot {:.3} ref {:.3} pe {:.4} oe {:.4} Q {:.5} free {} nc {} J1 {:?} J3 {:?}", r.time[k], r.rotation[k], r.reference_rotation[k], r.position_error[k], r.orientation_error[k], r.quality[k], r.free_finger[k], r.fingers_in_contact[k],
                (0..4).map(|f| (r.q[k][3 * f] * 57.3).round()).collect::<Vec<_>>(), (0..4).map(|f| (r.q[k][3 * f + 2] * 57.3).round()).collect::<Vec<_>>());
        }
    }
}

#[test]
fn probe_rotate_detail() {
    use dexplan_manip::spatial::{SpatialController, pose_error};
    use dexplan_sim::scenarios::CylinderReadings;
    let s = RotateSettings { gaits: false, ..Default::default() };
    let mut env = s.scenario.build().unwrap();
    let mut ctl = SpatialController::new(env.hand(), env.fingertips(), nalgebra::Isometry3::identity(), 2e-3, s.controller).unwrap();
    let mut r = CylinderReadings::new(12);
    for k in 0..4000 {
        env.read(&mut r).unwrap();
        let (reference, twist) = s.reference(r.time);
        let tau = ctl.tick(&r, &reference, &twist).unwrap().to_vec();
        if k % 250 == 0 {
            let e = pose_error(&reference, &r.object_pose);
            let tips: Vec<String> = ctl.contacts().iter().map(|c| format!("({:.1},{:.1},{:.1})", c.point.x*1e3, c.point.y*1e3, c.point.z*1e3)).collect();
            println!("t {:.2} e [{:.4} {:.4} {:.4} {:.3} {:.3} {:.3}] q0 {:?} tau0 {:?} F {:?}\n    tips {}", r.time, e[0], e[1], e[2], e[3], e[4], e[5],
                r.q[..3].iter().map(|v| (v * 57.3).round()).collect::<Vec<_>>(), tau[..3].iter().map(|v| (v*100.0).round()/100.0).collect::<Vec<_>>(),
                ctl.last().force.iter().map(|v| (v*100.0).round()/100.0).collect::<Vec<_>>(), tips.join(" "));
        }
        env.apply_torques(&tau).unwrap();
        env.advance().unwrap();
    }
}
