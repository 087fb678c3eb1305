//! Profiles ISF planning (thesis ch. 2, Table 2.1 objects): per object, the
//! outcome categories of the samples (valid, colliding, not touching with every
//! finger) and the time spent in ISF vs the collision check, single-threaded.
//!
//! `cargo run --release -p dexplan-grasp --example isf_profile`

use std::time::Instant;

use dexplan_geometry::PointCloud;
use dexplan_geometry::robot::HandModel;
use dexplan_geometry::shapes::benchmark_objects;
use dexplan_grasp::Planner;
use dexplan_grasp::isf::IsfSettings;
use nalgebra::Vector3;

const TABLE: &[(&str, f64, usize)] = &[
    ("soup_can", 0.3, 2000),
    ("tennis_ball", 0.3, 800),
    ("screwdriver", 0.8, 930),
    ("dumbbell", 0.55, 2200),
    ("bottle", 0.4, 1700),
    ("star", 1.0, 2300),
    ("donut", 0.6, 3700),
];

fn cloud(name: &str, scale: f64, n: usize) -> PointCloud {
    let spec = benchmark_objects().into_iter().find(|(o, _)| o == name).expect("object").1;
    spec.mesh().unwrap().scaled(Vector3::repeat(scale)).unwrap().sample_surface(n, 1).unwrap()
}

fn main() {
    let hand = HandModel::builtin("parallel-curved").unwrap();
    // ISF_STEP=<m>: override the step tolerance.
    let mut settings = IsfSettings::default();
    if let Some(v) = std::env::var("ISF_DAMP").ok().and_then(|v| v.parse().ok()) {
        settings.damping = v;
    }
    if let Some(v) = std::env::var("ISF_STEP").ok().and_then(|v| v.parse().ok()) {
        settings.step_tolerance = v;
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let (mut free, mut secs) = (0usize, 0.0);
    for &(name, scale, n) in TABLE {
        let c = cloud(name, scale, n);
        let t = Instant::now();
        let planner = Planner::new(&hand, &c, None, &settings).unwrap();
        let prep = t.elapsed().as_secs_f64();
        let res = pool.install(|| planner.plan().unwrap());
        let total = t.elapsed().as_secs_f64();
        let st = &res.stats;
        let col = res.grasps.iter().filter(|g| g.collision).count();
        let untouched = res.grasps.iter().filter(|g| !g.touches_every_finger()).count();
        let both = res.grasps.iter().filter(|g| g.collision && !g.touches_every_finger()).count();
        let pinned = res.grasps.iter().filter(|g| !g.width_feasible).count();
        free += st.collision_free;
        secs += total;
        println!(
            "{name:<12} valid {:>2}/{} col {col:>2} untouched {untouched:>2} (both {both:>2}) pinned {pinned:>2} | \
             prep {:.1} ms plan {:.1} ms, {:.2} ms/sample | levels {:?} ipfo {}/{} max {} | err {:.2} -> {:.2} mm",
            st.collision_free,
            st.samples,
            prep * 1e3,
            st.total_seconds * 1e3,
            st.total_seconds * 1e3 / st.samples as f64,
            st.level_iterations,
            st.ipfo_iterations,
            st.ipfo_calls,
            st.ipfo_max_iterations,
            st.mean_error_before * 1e3,
            st.mean_error_after * 1e3,
        );
    }
    println!(
        "average {:.1}/60 valid, {:.2} ms per valid grasp",
        free as f64 / TABLE.len() as f64,
        secs * 1e3 / free.max(1) as f64
    );
}
