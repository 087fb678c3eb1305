//! Cumulative cost of point-to-plane ICP (`isf::register`) by iteration count
//! at 10,000 points (the `bench/icp_vs_open3d.py` set-up: a 6 degree, 5 mm
//! misalignment), so the cost of each iteration is the difference of two
//! rows. `cargo run --release -p dexplan-grasp --example register_iterations`

use std::time::Instant;

use dexplan_geometry::shapes::{ShapeSpec, SuperquadricParams};
use dexplan_grasp::isf::{RegisterSettings, register};
use nalgebra::{Isometry3, Vector3};

fn main() {
    let mesh = ShapeSpec::Superquadric(SuperquadricParams::default()).mesh().unwrap();
    let target = mesh.sample_surface(10_000, 1).unwrap();
    let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
    let truth = Isometry3::new(Vector3::new(0.004, -0.005, 0.003), axis * 6f64.to_radians());
    let source = mesh.sample_surface(10_000, 2).unwrap().transformed(&truth.inverse());
    let rounds: usize = std::env::var("ROUNDS").ok().and_then(|v| v.parse().ok()).unwrap_or(15);
    // ONLY=n times just n iterations (for a profiler).
    let only: Option<usize> = std::env::var("ONLY").ok().and_then(|v| v.parse().ok());
    let all = [0usize, 1, 2, 3, 4, 5, 6, 8, 10, 15, 20, 30];
    let counts: Vec<usize> = only.map_or(all.to_vec(), |n| vec![n]);
    let mut times = vec![Vec::new(); counts.len()];
    for _ in 0..rounds {
        for (k, &n) in counts.iter().enumerate() {
            let settings = RegisterSettings { max_distance: 0.02, max_iterations: n, tolerance: 0.0 };
            let t = Instant::now();
            std::hint::black_box(register(&source, &target, &settings).unwrap());
            times[k].push(t.elapsed().as_secs_f64() * 1e3);
        }
    }
    let mut last = 0.0;
    for (k, &n) in counts.iter().enumerate() {
        let m = median(&mut times[k]);
        println!("{n:>3} iterations: {m:7.3} ms (+{:.3})", m - last);
        last = m;
    }
    println!("threads {}, grid build {:.3} ms", rayon::current_num_threads(), grid_build_ms(&target));
}

/// Median time (ms) of building the voxel grid on `target`.
fn grid_build_ms(target: &dexplan_geometry::PointCloud) -> f64 {
    let mut v: Vec<f64> = (0..50)
        .map(|_| {
            let t = Instant::now();
            std::hint::black_box(dexplan_grasp::isf::grid::NearestGrid::new(target.points()).unwrap());
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    median(&mut v)
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}
