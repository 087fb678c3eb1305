//! Depth camera and shape generation throughput.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use dexplan_geometry::camera::{DepthCamera, DepthNoise, Intrinsics, look_at, scan};
use dexplan_geometry::shapes::{MugParams, ShapeSpec, benchmark_objects, mug};
use nalgebra::{Point3, Vector3};

fn camera_benches(c: &mut Criterion) {
    let m = mug(&MugParams { segments: 96, ..Default::default() }).unwrap();
    let pose = look_at(Point3::new(0.3, -0.25, 0.3), Point3::origin(), Vector3::z()).unwrap();
    let camera = DepthCamera::new(Intrinsics::realsense_like(), pose).unwrap();
    c.bench_function("render mug 640x480", |b| b.iter(|| black_box(camera.render(black_box(&m)))));
    c.bench_function("scan mug 640x480 noisy", |b| {
        b.iter(|| black_box(scan(black_box(&m), &camera, &DepthNoise::default(), 7).unwrap()))
    });
    let specs: Vec<ShapeSpec> = benchmark_objects().into_iter().map(|(_, s)| s).collect();
    c.bench_function("mesh all benchmark objects", |b| {
        b.iter(|| specs.iter().map(|s| s.mesh().unwrap().num_triangles()).sum::<usize>())
    });
}

criterion_group!(benches, camera_benches);
criterion_main!(benches);
