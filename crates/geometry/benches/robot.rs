//! Robot model benchmarks: FK + one fingertip Jacobian of the coupled
//! BarrettHand (target: at most 2 us), and posing a 450-point hand surface.

use criterion::{Criterion, criterion_group, criterion_main};
use dexplan_geometry::robot::{HandModel, HandSurface, SurfaceOptions};
use nalgebra::{Isometry3, Matrix6xX, Point3, Vector3};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let hand = HandModel::builtin("barrett-bh8-282").expect("built-in hand");
    let robot = hand.robot();
    let tip = hand.fingers()[0].tip;
    let mut poses = vec![Isometry3::identity(); robot.num_links()];
    let mut jac = Matrix6xX::zeros(robot.num_dofs());
    let base = Isometry3::new(Vector3::new(0.1, 0.2, 0.3), Vector3::new(0.1, 0.2, 0.3));
    let q = [0.3, 0.8, 0.9, 1.0];
    let point = Point3::new(0.0, 0.0, 0.05);
    c.bench_function("barrett_fk_plus_fingertip_jacobian", |b| {
        b.iter(|| {
            robot.link_poses(black_box(&base), black_box(&q), &mut poses).expect("fk");
            robot.point_jacobian(&poses, tip, black_box(&point), &mut jac).expect("jacobian");
            black_box(jac[(0, 1)])
        })
    });
    let surface = HandSurface::sample(&hand, &SurfaceOptions::default()).expect("surface");
    let mut posed = surface.posed_buffers(&hand);
    let mut config = hand.initial_config(base);
    config.q.copy_from_slice(&q);
    c.bench_function("barrett_pose_450_point_surface", |b| {
        b.iter(|| {
            surface.transform_into(&hand, black_box(&config), &mut posed).expect("pose");
            black_box(posed.points[0])
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
