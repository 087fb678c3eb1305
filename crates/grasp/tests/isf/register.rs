//! Point-to-plane ICP (`isf::register`): known motions recovered, identical
//! results at any thread count, clear errors.

use dexplan_geometry::PointCloud;
use dexplan_geometry::shapes::{ShapeSpec, SuperquadricParams};
use dexplan_grasp::isf::{PARALLEL_MIN_POINTS, RegisterSettings, register};
use nalgebra::{Isometry3, Vector3};

fn block(n: usize, seed: u64) -> PointCloud {
    ShapeSpec::Superquadric(SuperquadricParams::default()).mesh().unwrap().sample_surface(n, seed).unwrap()
}

#[test]
fn recovers_a_known_motion_on_a_different_sample() {
    let target = block(6000, 1);
    let truth = Isometry3::new(Vector3::new(0.004, -0.003, 0.002), Vector3::new(0.03, -0.02, 0.04));
    // The source is another sample of the surface, moved away by the inverse motion.
    let source = block(5000, 2).transformed(&truth.inverse());
    let reg = register(&source, &target, &RegisterSettings::default()).unwrap();
    let err = reg.transform * truth.inverse();
    assert!(err.translation.vector.norm() < 3e-4, "translation error {}", err.translation.vector.norm());
    assert!(err.rotation.angle() < 5e-3, "rotation error {}", err.rotation.angle());
    assert!(reg.rmse < 5e-4, "rmse {}", reg.rmse);
    assert!(reg.iterations > 1 && reg.iterations < 100);
}

#[test]
fn parallel_search_gives_identical_results_at_any_thread_count() {
    let target = block(PARALLEL_MIN_POINTS + 1000, 3);
    let truth = Isometry3::new(Vector3::new(0.002, 0.001, -0.002), Vector3::new(-0.02, 0.01, 0.03));
    let source = block(PARALLEL_MIN_POINTS + 500, 4).transformed(&truth);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| register(&source, &target, &RegisterSettings::default()).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a, b);
    // The small-cloud (sequential) path agrees with the parallel one on the same problem size class.
    let small = block(1000, 4).transformed(&truth);
    let c = register(&small, &target, &RegisterSettings::default()).unwrap();
    assert!((c.transform.translation.vector - a.transform.translation.vector).norm() < 5e-4);
}

#[test]
fn bad_input_is_an_error() {
    let target = block(500, 1);
    let e = register(&target, &target.clone().without_normals(), &RegisterSettings::default()).unwrap_err();
    assert!(e.to_string().contains("normals"));
    let far = target.transformed(&Isometry3::translation(10.0, 0.0, 0.0));
    let e =
        register(&far, &target, &RegisterSettings { max_distance: 0.01, ..Default::default() }).unwrap_err();
    assert!(e.to_string().contains("overlap"));
    let bad = RegisterSettings { max_distance: -1.0, ..Default::default() };
    assert!(register(&target, &target, &bad).is_err());
}
