//! Times dexplan's KD-tree on a point set and query set given as raw
//! little-endian f64 files (x, y, z per point), for `bench/kdtree_vs_scipy.py`.
//!
//! Usage: `cargo run --release --example kdtree_timing -- POINTS QUERIES [INDICES_OUT] [REPEATS]`
//!
//! Prints one JSON object: build time, best and median per-query time of the
//! nearest-neighbour queries over REPEATS rounds (single thread), both wall-clock
//! and on-CPU (from `/proc/thread-self/schedstat`, Linux; `null` elsewhere), and
//! writes the nearest index of every query as little-endian u32 to INDICES_OUT if
//! given. Each round runs the query set enough times to last about 0.2 s, so the
//! scheduler-tick granularity of the CPU clock does not matter; CPU time is the
//! fairer number on a machine shared with other jobs.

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

/// Nanoseconds this thread has spent on a CPU, if the kernel reports it.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

/// Best and median of `values` (sorted in place).
fn best_median(values: &mut [f64]) -> (f64, f64) {
    values.sort_by(f64::total_cmp);
    (values[0], values[values.len() / 2])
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

    if queries.is_empty() {
        return Err("the query file is empty".into());
    }
    let mut indices = vec![0u32; queries.len()];
    let passes = (2_000_000 / queries.len()).max(1);
    let per_round = (passes * queries.len()) as f64;
    let mut wall = Vec::with_capacity(repeats);
    let mut cpu = Vec::with_capacity(repeats);
    for _ in 0..repeats.max(1) {
        let c0 = thread_cpu_ns();
        let t = Instant::now();
        for _ in 0..passes {
            for (out, q) in indices.iter_mut().zip(&queries) {
                *out = tree.nearest(black_box(q)).0 as u32;
            }
        }
        wall.push(t.elapsed().as_secs_f64() / per_round);
        if let (Some(c0), Some(c1)) = (c0, thread_cpu_ns()) {
            cpu.push((c1 - c0) as f64 * 1e-9 / per_round);
        }
    }
    let (wall_best, wall_median) = best_median(&mut wall);
    let cpu_json = if cpu.is_empty() {
        "\"query_cpu_best_s\": null, \"query_cpu_median_s\": null".to_string()
    } else {
        let (b, m) = best_median(&mut cpu);
        format!("\"query_cpu_best_s\": {b:e}, \"query_cpu_median_s\": {m:e}")
    };
    if let Some(path) = args.get(2) {
        let bytes: Vec<u8> = indices.iter().flat_map(|i| i.to_le_bytes()).collect();
        std::fs::write(path, bytes).map_err(|e| format!("{path}: {e}"))?;
    }
    println!(
        "{{\"points\": {}, \"queries\": {}, \"passes\": {passes}, \"repeats\": {}, \"build_s\": {build_s:e}, \
         \"query_best_s\": {wall_best:e}, \"query_median_s\": {wall_median:e}, {cpu_json}}}",
        points.len(),
        queries.len(),
        wall.len(),
    );
    Ok(())
}
