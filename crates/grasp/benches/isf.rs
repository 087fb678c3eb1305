//! ISF benchmarks (thesis ch. 2, Table 2.1): one ISF run and one full plan
//! (`K_s = 60`) of the parallel-curved gripper on a 2000-point cylinder of
//! 2 cm diameter, single-threaded. Before the criterion runs, prints a
//! Table 2.1-style summary (collision-free / total samples, time per
//! collision-free grasp) on benchmark objects scaled so that a part of them
//! is 1-3 cm wide (the gripper's range; `dexplan bench isf` is the full suite):
//!
//! | object | scale | graspable part |
//! |---|---|---|
//! | soup_can | 0.3 | body, 2.0 cm diameter |
//! | tennis_ball | 0.3 | 2.0 cm diameter |
//! | screwdriver | 0.8 | handle 2.2 cm, shaft 0.5 cm (too thin) |
//! | dumbbell | 0.55 | bar 1.1 cm, balls 2.75 cm |
//! | bottle | 0.4 | body 2.8 cm, neck 1.0 cm, cap 1.2 cm |
//! | star | 1.0 | plate thickness 2 cm |

use std::time::Instant;

use criterion::Criterion;
use dexplan_geometry::PointCloud;
use dexplan_geometry::robot::HandModel;
use dexplan_geometry::shapes::{CylinderParams, ShapeSpec, benchmark_objects};
use dexplan_grasp::Planner;
use dexplan_grasp::isf::{IsfHand, IsfObject, IsfSettings, IsfWorkspace, isf};
use nalgebra::{Isometry3, Vector3};

const TABLE: &[(&str, f64)] = &[
    ("soup_can", 0.3),
    ("tennis_ball", 0.3),
    ("screwdriver", 0.8),
    ("dumbbell", 0.55),
    ("bottle", 0.4),
    ("star", 1.0),
];

fn object_cloud(name: &str, scale: f64) -> PointCloud {
    let spec = benchmark_objects().into_iter().find(|(n, _)| n == name).expect("benchmark object").1;
    spec.mesh().unwrap().scaled(Vector3::repeat(scale)).unwrap().sample_surface(2000, 1).unwrap()
}

fn table(hand: &HandModel) {
    let settings = IsfSettings::default();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    println!("Table 2.1 style (parallel-curved, K = 6, K_s = 60, 2000 points, 1 thread):");
    println!("{:<12} {:>6} {:>10} {:>10} {:>14}", "object", "scale", "free/total", "total ms", "ms per free");
    let (mut free_sum, mut time_sum) = (0usize, 0.0);
    for &(name, scale) in TABLE {
        let cloud = object_cloud(name, scale);
        let planner = Planner::new(hand, &cloud, None, &settings).unwrap();
        let t = Instant::now();
        let res = pool.install(|| planner.plan().unwrap());
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let free = res.stats.collision_free;
        free_sum += free;
        time_sum += ms;
        let per = if free > 0 { ms / free as f64 } else { f64::INFINITY };
        println!(
            "{name:<12} {scale:>6.2} {:>10} {ms:>10.1} {per:>14.2}   level its {:?}, error {:.2} -> {:.2} mm",
            format!("{free}/{}", res.stats.samples),
            res.stats.level_iterations,
            res.stats.mean_error_before * 1e3,
            res.stats.mean_error_after * 1e3
        );
    }
    let n = TABLE.len() as f64;
    println!(
        "average: {:.1}/60 collision-free, {:.1} ms per plan, {:.2} ms per collision-free grasp",
        free_sum as f64 / n,
        time_sum / n,
        time_sum / free_sum.max(1) as f64
    );
}

fn main() {
    let hand = HandModel::builtin("parallel-curved").unwrap();
    table(&hand);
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
    let mut c = Criterion::default().configure_from_args();
    c.bench_function("isf_single_run", |b| b.iter(|| isf(&ih, &obj, &start, &settings, &mut ws).unwrap()));
    let planner = Planner::new(&hand, &cloud, None, &settings).unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let mut group = c.benchmark_group("plan");
    group.sample_size(10);
    group.bench_function("plan_ks60_1thread", |b| b.iter(|| pool.install(|| planner.plan().unwrap())));
    group.finish();
    c.final_summary();
}
