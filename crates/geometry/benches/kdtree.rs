//! KD-tree benchmarks: build (10k, 100k), nearest, k = 10 nearest, radius and
//! filtered correspondences of 2k source points, all on uniform random clouds.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use dexplan_geometry::random::rng_from_seed;
use dexplan_geometry::{CorrespondenceFilter, Correspondences, KdTree};
use nalgebra::Point3;
use rand::RngExt;

fn cloud(n: usize, seed: u64) -> Vec<Point3<f64>> {
    let mut rng = rng_from_seed(seed);
    (0..n).map(|_| Point3::new(rng.random(), rng.random(), rng.random())).collect()
}

fn bench_kdtree(c: &mut Criterion) {
    let pts10k = cloud(10_000, 1);
    let pts100k = cloud(100_000, 2);
    let queries = cloud(1000, 3);
    c.bench_function("kdtree/build_10k", |b| b.iter(|| KdTree::new(black_box(&pts10k)).unwrap()));
    c.bench_function("kdtree/build_100k", |b| b.iter(|| KdTree::new(black_box(&pts100k)).unwrap()));

    let tree = KdTree::new(&pts10k).unwrap();
    // Per-iteration work is 1000 queries: divide the reported time by 1000 for per-query cost.
    c.bench_function("kdtree/nearest_10k_x1000", |b| {
        b.iter(|| {
            let mut acc = 0usize;
            for q in &queries {
                acc += tree.nearest(black_box(q)).0;
            }
            acc
        })
    });
    let mut knn = Vec::with_capacity(10);
    c.bench_function("kdtree/knn10_10k_x1000", |b| {
        b.iter(|| {
            let mut acc = 0usize;
            for q in &queries {
                tree.k_nearest(black_box(q), 10, &mut knn);
                acc += knn[0].0;
            }
            acc
        })
    });
    // r = 0.05 in a unit cube of 10k points: about 5 neighbours per query.
    let mut near = Vec::new();
    c.bench_function("kdtree/radius_0.05_10k_x1000", |b| {
        b.iter(|| {
            let mut acc = 0usize;
            for q in &queries {
                tree.within_radius(black_box(q), 0.05, &mut near);
                acc += near.len();
            }
            acc
        })
    });
    let source = cloud(2000, 4);
    let filter = CorrespondenceFilter { max_distance: 0.03, ..Default::default() };
    let mut out = Correspondences::new();
    c.bench_function("kdtree/correspondences_2k_into_10k", |b| {
        b.iter(|| {
            tree.correspondences(black_box(&source), &filter, &mut out).unwrap();
            out.len()
        })
    });
    c.bench_function("kdtree/par_correspondences_2k_into_10k", |b| {
        b.iter(|| {
            tree.par_correspondences(black_box(&source), &filter, &mut out).unwrap();
            out.len()
        })
    });
}

criterion_group!(benches, bench_kdtree);
criterion_main!(benches);
