#!/usr/bin/env python3
"""Nearest-neighbour queries: dexplan's KdTree versus scipy.spatial.cKDTree.

Both sides use the same seeded random cloud (10k points in the unit cube) and
the same 100k query points, written once to raw float64 files that the Rust
timing example reads. scipy queries run with workers=1 (single thread), as
does dexplan. Prints per-query times and the ratio, and checks that both
found the same nearest distances.

Usage: bench/kdtree_vs_scipy.py [--points N] [--queries M] [--seed S] [--repeats R]
Run from the workspace root; needs numpy and scipy (e.g. in .venv-bench).
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.spatial import cKDTree


def best_median(values):
    values = sorted(values)
    return values[0], values[len(values) // 2]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=10_000)
    ap.add_argument("--queries", type=int, default=100_000)
    ap.add_argument("--seed", type=int, default=42)
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()

    rng = np.random.default_rng(args.seed)
    points = rng.random((args.points, 3))
    queries = rng.random((args.queries, 3))

    with tempfile.TemporaryDirectory() as tmp:
        pts_path = os.path.join(tmp, "points.f64")
        q_path = os.path.join(tmp, "queries.f64")
        idx_path = os.path.join(tmp, "indices.u32")
        points.astype("<f8").tofile(pts_path)
        queries.astype("<f8").tofile(q_path)

        # scipy: build once, time the whole batch query, best and median of repeats.
        t = time.perf_counter()
        tree = cKDTree(points)
        scipy_build = time.perf_counter() - t
        wall, cpu = [], []
        for _ in range(args.repeats):
            t, c = time.perf_counter(), time.thread_time()
            dist, idx = tree.query(queries, k=1, workers=1)
            wall.append((time.perf_counter() - t) / args.queries)
            cpu.append((time.thread_time() - c) / args.queries)
        scipy_wall, scipy_cpu = best_median(wall), best_median(cpu)

        cmd = [
            "cargo", "run", "--quiet", "--release", "-p", "dexplan-geometry", "--example", "kdtree_timing",
            "--", pts_path, q_path, idx_path, str(args.repeats),
        ]
        out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
        dex = json.loads(out.strip().splitlines()[-1])
        dex_idx = np.fromfile(idx_path, dtype="<u4").astype(np.int64)

    dex_dist = np.linalg.norm(points[dex_idx] - queries, axis=1)
    same_dist = np.allclose(dex_dist, dist, rtol=0, atol=1e-12)
    same_idx = float(np.mean(dex_idx == idx))

    dex_wall = (dex["query_best_s"], dex["query_median_s"])
    dex_cpu = (dex["query_cpu_best_s"], dex["query_cpu_median_s"])
    print(f"cloud: {args.points} points, {args.queries} nearest queries, seed {args.seed}, "
          f"best/median of {args.repeats} rounds, single thread")
    print(f"build      scipy cKDTree {scipy_build * 1e3:8.3f} ms    dexplan {dex['build_s'] * 1e3:8.3f} ms (wall)")
    rows = [("wall", scipy_wall, dex_wall)]
    if dex_cpu[0] is not None:
        rows.append(("cpu", scipy_cpu, dex_cpu))
    for label, sp, dx in rows:
        print(f"query/{label:4}  scipy cKDTree {sp[1] * 1e9:8.1f} ns    dexplan {dx[1] * 1e9:8.1f} ns  (median; "
              f"best {sp[0] * 1e9:.1f} vs {dx[0] * 1e9:.1f} ns)  ratio scipy/dexplan {sp[1] / dx[1]:.2f}x")
    print(f"agreement  nearest distances equal: {same_dist}; identical indices: {same_idx * 100:.3f}%")
    return 0 if same_dist else 1


if __name__ == "__main__":
    sys.exit(main())
