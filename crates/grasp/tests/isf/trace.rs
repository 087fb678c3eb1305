//! The ISF iteration trace and the progress hook of the planner.

use dexplan_geometry::PointCloud;
use dexplan_geometry::robot::HandModel;
use dexplan_geometry::shapes::{CylinderParams, ShapeSpec};
use dexplan_grasp::Planner;
use dexplan_grasp::isf::{IsfSettings, IsfWorkspace, StepFn, isf, isf_observed};

fn cylinder() -> PointCloud {
    ShapeSpec::Cylinder(CylinderParams { radius: 0.01, height: 0.05, segments: 48 })
        .mesh()
        .unwrap()
        .sample_surface(1500, 5)
        .unwrap()
}

#[test]
fn trace_sample_replays_the_planned_sample() {
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let settings = IsfSettings { samples: 14, batch_size: 4, ..Default::default() };
    let planner = Planner::new(&hand, &cylinder(), None, &settings).unwrap();
    let plan = planner.plan().unwrap();
    // Sample 9 lies in the third round, so its arm depends on the regrets of two rounds.
    for index in [0, 9, 13] {
        let trace = planner.trace_sample(index).unwrap();
        let fit = trace.fit.as_ref().unwrap();
        assert!(
            plan.grasps.iter().any(|g| g.config == fit.config),
            "sample {index}: traced result is not among the planned grasps"
        );
        let total: usize = fit.level_iterations.iter().sum();
        assert_eq!(trace.steps.len(), total);
        assert_eq!(trace.steps[0].config.palm, trace.start);
        assert_eq!(trace.steps[0].level, settings.levels - 1);
        assert!(trace.steps.windows(2).all(|w| w[0].level >= w[1].level));
        assert!((trace.steps[0].error - fit.initial_error).abs() < 1e-15);
        let ipfo: usize = trace.steps.iter().map(|s| s.ipfo_iterations).sum();
        assert_eq!(ipfo, fit.ipfo_iterations);
        // Hand points at each step and at the end.
        let mut ws = IsfWorkspace::new(planner.hand());
        let first = trace.contact_points(planner.hand(), 0, &mut ws).unwrap().unwrap();
        let last = trace.contact_points(planner.hand(), trace.steps.len(), &mut ws).unwrap().unwrap();
        assert_eq!(first.len(), planner.hand().len());
        assert_ne!(first, last);
        assert!(trace.contact_points(planner.hand(), trace.steps.len() + 1, &mut ws).unwrap().is_none());
    }
    assert!(planner.trace_sample(14).is_err());
}

#[test]
fn observed_run_equals_the_plain_run() {
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let settings = IsfSettings::default();
    let cloud = cylinder();
    let planner = Planner::new(&hand, &cloud, None, &settings).unwrap();
    let obj = dexplan_grasp::isf::IsfObject::new(&cloud).unwrap();
    let mut ws = IsfWorkspace::new(planner.hand());
    let start = nalgebra::Isometry3::new(
        nalgebra::Vector3::new(0.003, 0.0, -0.04),
        nalgebra::Vector3::new(0.2, 0.0, 0.1),
    );
    let plain = isf(planner.hand(), &obj, &start, &settings, &mut ws).unwrap();
    let mut errors = Vec::new();
    let observed =
        isf_observed(planner.hand(), &obj, &start, &settings, &mut ws, &mut StepFn(|s| errors.push(s.error)))
            .unwrap();
    assert_eq!(plain, observed);
    assert_eq!(errors.len(), plain.level_iterations.iter().sum::<usize>());
    // Fig. 2.5: the fitting error falls over the iterations.
    assert!(errors.last().unwrap() < &errors[0], "{errors:?}");
}

#[test]
fn progress_reports_every_round_up_to_the_total() {
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let settings = IsfSettings { samples: 10, batch_size: 4, ..Default::default() };
    let planner = Planner::new(&hand, &cylinder(), None, &settings).unwrap();
    let mut calls = Vec::new();
    let with = planner.plan_with_progress(&mut |done, total| calls.push((done, total))).unwrap();
    assert_eq!(calls, vec![(4, 10), (8, 10), (10, 10)]);
    let without = planner.plan().unwrap();
    assert_eq!(with.grasps, without.grasps);
}
