//! Reading speed of the file formats. The target: a 1,000,000-point binary
//! little-endian PLY with float x y z + normals reads in under 0.15 s.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use dexplan_geometry::PointCloud;
use dexplan_geometry::io::{CloudFormat, PcdEncoding, Precision, WriteOptions, read_cloud, write_cloud_as};
use nalgebra::{Point3, Vector3};

fn cloud(n: usize) -> PointCloud {
    let points = (0..n).map(|i| {
        let t = i as f64 * 1e-3;
        Point3::new(t.sin(), t.cos(), t * 1e-3)
    });
    let normals = (0..n).map(|i| Vector3::new(1.0, (i % 7) as f64, 0.5));
    PointCloud::with_normals(points.collect(), normals.collect()).expect("finite")
}

/// On-CPU time of this thread in nanoseconds (Linux `schedstat`), if available:
/// unlike wall time it does not grow when other processes compete for the cores.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

fn report_cpu_time(label: &str, mut f: impl FnMut()) {
    let runs = 10;
    let (Some(start), wall) = (thread_cpu_ns(), std::time::Instant::now()) else { return };
    for _ in 0..runs {
        f();
    }
    if let Some(end) = thread_cpu_ns() {
        let cpu = (end - start) as f64 / runs as f64 / 1e6;
        let wall = wall.elapsed().as_secs_f64() * 1e3 / runs as f64;
        println!("{label}: {cpu:.1} ms on-CPU per read ({wall:.1} ms wall)");
    }
}

fn bench_read(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temp dir");
    let big = cloud(1_000_000);
    let ply = dir.path().join("million.ply");
    let single = WriteOptions { precision: Precision::Single, ..Default::default() };
    write_cloud_as(&ply, &big, CloudFormat::Ply, &single).expect("write ply");
    report_cpu_time("read_ply_binary_le_float_normals_1M", || {
        black_box(read_cloud(&ply).expect("read"));
    });
    let bytes = std::fs::read(&ply).expect("read bytes");
    report_cpu_time("  of which decoding from memory", || {
        black_box(dexplan_geometry::io::read_cloud_bytes(&bytes, CloudFormat::Ply, "m").expect("read"));
    });
    let mut group = c.benchmark_group("io");
    group.sample_size(20);
    group.bench_function("read_ply_binary_le_float_normals_1M", |b| {
        b.iter(|| black_box(read_cloud(&ply).expect("read")))
    });
    let pcd = dir.path().join("million.pcd");
    write_cloud_as(&pcd, &big, CloudFormat::Pcd, &single).expect("write pcd");
    group.bench_function("read_pcd_binary_float_normals_1M", |b| {
        b.iter(|| black_box(read_cloud(&pcd).expect("read")))
    });
    let small = cloud(100_000);
    let xyz = dir.path().join("small.xyz");
    write_cloud_as(&xyz, &small, CloudFormat::Xyz, &WriteOptions::default()).expect("write xyz");
    group.bench_function("read_xyz_normals_100k", |b| b.iter(|| black_box(read_cloud(&xyz).expect("read"))));
    let packed = dir.path().join("small.pcd");
    let opts = WriteOptions { pcd: PcdEncoding::BinaryCompressed, ..single };
    write_cloud_as(&packed, &small, CloudFormat::Pcd, &opts).expect("write pcd");
    group.bench_function("read_pcd_binary_compressed_100k", |b| {
        b.iter(|| black_box(read_cloud(&packed).expect("read")))
    });
    group.finish();
}

criterion_group!(benches, bench_read);
criterion_main!(benches);
