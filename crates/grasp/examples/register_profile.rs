//! Times the phases of one point-to-plane ICP iteration (`isf::register`) at
//! 10,000 points: k-d tree build, correspondences (sequential and parallel),
//! the IPFO palm step. `cargo run --release -p dexplan-grasp --example register_profile`

use std::time::Instant;

use dexplan_geometry::shapes::{ShapeSpec, SuperquadricParams};
use dexplan_geometry::{CorrespondenceFilter, Correspondences, KdTree};
use dexplan_grasp::isf::{FitPair, Ipfo, IpfoParams, RegisterSettings, register};
use nalgebra::{Isometry3, Vector3};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let mesh = ShapeSpec::Superquadric(SuperquadricParams::default()).mesh().unwrap();
    let target = mesh.sample_surface(10_000, 1).unwrap();
    let truth = Isometry3::new(Vector3::new(0.004, -0.003, 0.002), Vector3::new(0.05, -0.04, 0.06));
    let source = mesh.sample_surface(10_000, 2).unwrap().transformed(&truth.inverse());
    let time = |f: &mut dyn FnMut()| {
        median(
            (0..15)
                .map(|_| {
                    let t = Instant::now();
                    f();
                    t.elapsed().as_secs_f64() * 1e3
                })
                .collect(),
        )
    };
    let tree_ms = time(&mut || {
        std::hint::black_box(KdTree::new(target.points()).unwrap());
    });
    let tree = KdTree::new(target.points()).unwrap();
    let filter = CorrespondenceFilter { max_distance: 0.02, remove_duplicates: true, ..Default::default() };
    let mut corr = Correspondences::new();
    let raw_ms = time(&mut || {
        let mut acc = 0usize;
        for p in source.points() {
            acc += tree.nearest_squared(p).0;
        }
        std::hint::black_box(acc);
    });
    let self_ms = time(&mut || {
        let mut acc = 0usize;
        for p in target.points() {
            acc += tree.nearest_squared(p).0;
        }
        std::hint::black_box(acc);
    });
    let grid = dexplan_grasp::isf::grid::NearestGrid::new(target.points()).unwrap();
    let near: Vec<_> = target.points().iter().map(|p| p + Vector3::new(0.0005, -0.0003, 0.0004)).collect();
    let grid_src = time(&mut || {
        let mut acc = 0usize;
        for p in source.points() {
            acc += grid.nearest_squared(p).0;
        }
        std::hint::black_box(acc);
    });
    let grid_near = time(&mut || {
        let mut acc = 0usize;
        for p in &near {
            acc += grid.nearest_squared(p).0;
        }
        std::hint::black_box(acc);
    });
    let tree_near = time(&mut || {
        let mut acc = 0usize;
        for p in &near {
            acc += tree.nearest_squared(p).0;
        }
        std::hint::black_box(acc);
    });
    println!(
        "raw nearest: tree source {raw_ms:.3} ms, tree target points {self_ms:.3} ms, tree 0.7 mm off {tree_near:.3} ms; \
         grid source {grid_src:.3} ms, grid 0.7 mm off {grid_near:.3} ms"
    );
    let seq_ms = time(&mut || tree.correspondences(source.points(), &filter, &mut corr).unwrap());
    let par_ms = time(&mut || tree.par_correspondences(source.points(), &filter, &mut corr).unwrap());
    let normals = target.normals().unwrap();
    let pairs: Vec<FitPair> = corr
        .pairs()
        .iter()
        .map(|c| FitPair {
            p: source.points()[c.source],
            u: Vector3::zeros(),
            np: Vector3::zeros(),
            q: target.points()[c.target],
            nq: normals[c.target],
        })
        .collect();
    let params = IpfoParams::single_rigid_step();
    let mut ipfo = Ipfo::new();
    let ipfo_ms = time(&mut || {
        std::hint::black_box(ipfo.solve(&pairs, &params));
    });
    let settings = RegisterSettings { max_distance: 0.02, max_iterations: 30, tolerance: 0.0 };
    let reg_ms = time(&mut || {
        std::hint::black_box(register(&source, &target, &settings).unwrap());
    });
    println!(
        "10k points: tree build {tree_ms:.3} ms, correspondences {seq_ms:.3} ms (parallel {par_ms:.3} ms), \
         IPFO step {ipfo_ms:.3} ms, register 30 iterations {reg_ms:.2} ms = {:.3} ms/iteration (threads {})",
        reg_ms / 30.0,
        rayon::current_num_threads()
    );
}
