//! Times dexplan's KD-tree on a point set and query set given as raw
//! little-endian f64 files (x, y, z per point), for `bench/kdtree_vs_scipy.py`.
//!
//! Usage: `cargo run --release --example kdtree_timing -- POINTS QUERIES [INDICES_OUT] [REPEATS]`
//!
//! Prints one JSON object: build time, best and median per-query time of the
//! nearest-neighbour queries over REPEATS rounds (single thread), and writes the
//! nearest index of every query as little-endian u32 to INDICES_OUT if given.

use std::hint::black_box;
use std::time::Instant;

use dexplan_geometry::KdTree;
use nalgebra::Point3;

fn read_points(path: &str) -> Result<Vec<Point3<f64>>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{path}: {e}"))?;
    if bytes.len() % 24 != 0 {
        return Err(format!("{path}: size {} is not a multiple of 24 bytes (3 x f64)", bytes.len()));
    }
    let vals: Vec<f64> = bytes.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect();
    Ok(vals.chunks_exact(3).map(|v| Point3::new(v[0], v[1], v[2])).collect())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("kdtree_timing: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 2 {
        return Err("usage: kdtree_timing POINTS QUERIES [INDICES_OUT] [REPEATS]".into());
    }
    let points = read_points(&args[0])?;
    let queries = read_points(&args[1])?;
    let repeats: usize =
        args.get(3).map(|s| s.parse().map_err(|e| format!("REPEATS: {e}"))).transpose()?.unwrap_or(7);

    let t = Instant::now();
    let tree = KdTree::new(&points).map_err(|e| e.to_string())?;
    let build_s = t.elapsed().as_secs_f64();

    let mut indices = vec![0u32; queries.len()];
    let mut rounds = Vec::with_capacity(repeats);
    for _ in 0..repeats.max(1) {
        let t = Instant::now();
        for (out, q) in indices.iter_mut().zip(&queries) {
            *out = tree.nearest(black_box(q)).0 as u32;
        }
        rounds.push(t.elapsed().as_secs_f64() / queries.len() as f64);
    }
    rounds.sort_by(f64::total_cmp);
    let median = rounds[rounds.len() / 2];
    if let Some(path) = args.get(2) {
        let bytes: Vec<u8> = indices.iter().flat_map(|i| i.to_le_bytes()).collect();
        std::fs::write(path, bytes).map_err(|e| format!("{path}: {e}"))?;
    }
    println!(
        "{{\"points\": {}, \"queries\": {}, \"repeats\": {}, \"build_s\": {:e}, \"query_best_s\": {:e}, \"query_median_s\": {:e}}}",
        points.len(),
        queries.len(),
        rounds.len(),
        build_s,
        rounds[0],
        median
    );
    Ok(())
}
