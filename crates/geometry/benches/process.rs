//! Cloud-processing benchmarks: normals of 10k points (k = 10, 15), voxel
//! downsampling of 100k points, statistical outlier removal of 10k points, on
//! points sampled from a sphere surface (the shape normals are estimated on).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use dexplan_geometry::PointCloud;
use dexplan_geometry::process::{
    NormalOrientation, estimate_normals, statistical_outlier_removal, voxel_downsample,
};
use dexplan_geometry::random::rng_from_seed;
use nalgebra::{Point3, Vector3};
use rand::RngExt;

fn sphere_cloud(n: usize, seed: u64) -> PointCloud {
    let mut rng = rng_from_seed(seed);
    let pts = (0..n)
        .map(|_| {
            loop {
                let v = Vector3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                );
                let len: f64 = v.norm();
                if len > 1e-3 && len <= 1.0 {
                    break Point3::from(v / len * 0.05);
                }
            }
        })
        .collect();
    PointCloud::new(pts).unwrap()
}

fn bench_process(c: &mut Criterion) {
    let c10k = sphere_cloud(10_000, 1);
    let c100k = sphere_cloud(100_000, 2);
    for k in [10, 15] {
        c.bench_function(&format!("process/normals_10k_k{k}_none"), |b| {
            b.iter(|| estimate_normals(black_box(&c10k), k, NormalOrientation::None).unwrap())
        });
        c.bench_function(&format!("process/normals_10k_k{k}_outward"), |b| {
            b.iter(|| estimate_normals(black_box(&c10k), k, NormalOrientation::Outward).unwrap())
        });
    }
    c.bench_function("process/voxel_downsample_100k_2mm", |b| {
        b.iter(|| voxel_downsample(black_box(&c100k), 0.002).unwrap())
    });
    c.bench_function("process/outlier_removal_10k_k10", |b| {
        b.iter(|| statistical_outlier_removal(black_box(&c10k), 10, 2.0).unwrap())
    });
}

criterion_group!(benches, bench_process);
criterion_main!(benches);
