//! ISF benchmarks (thesis ch. 2, Table 2.1): one ISF run and one full plan
//! (`K_s = 60`) of the parallel-curved gripper on a 2000-point cylinder of
//! 2 cm diameter, single-threaded.

use criterion::{Criterion, criterion_group, criterion_main};
use dexplan_geometry::robot::HandModel;
use dexplan_geometry::shapes::{CylinderParams, ShapeSpec};
use dexplan_grasp::Planner;
use dexplan_grasp::isf::{IsfHand, IsfObject, IsfSettings, IsfWorkspace, isf};
use nalgebra::{Isometry3, Vector3};

fn bench(c: &mut Criterion) {
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let cloud = ShapeSpec::Cylinder(CylinderParams { radius: 0.01, height: 0.06, segments: 48 })
        .mesh()
        .unwrap()
        .sample_surface(2000, 1)
        .unwrap();
    let settings = IsfSettings::default();
    let ih = IsfHand::new(&hand, &settings).unwrap();
    let obj = IsfObject::new(&cloud).unwrap();
    let mut ws = IsfWorkspace::new(&ih);
    let start = Isometry3::new(Vector3::new(0.002, 0.0, -0.04), Vector3::new(0.1, 0.0, 0.05));
    c.bench_function("isf_single_run", |b| b.iter(|| isf(&ih, &obj, &start, &settings, &mut ws).unwrap()));
    let planner = Planner::new(&hand, &cloud, None, &settings).unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let mut group = c.benchmark_group("plan");
    group.sample_size(10);
    group.bench_function("plan_ks60_1thread", |b| b.iter(|| pool.install(|| planner.plan().unwrap())));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
