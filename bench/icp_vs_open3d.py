#!/usr/bin/env python3
"""Point-to-plane ICP: `dexplan register` versus Open3D's registration_icp.

Both sides align the same clouds: a seeded 10,000-point sample of a
procedural object (`dexplan object gen` + `dexplan cloud sample`, normals from
the mesh) as the target, and another seeded 10,000-point sample of the same
mesh, moved by a known rigid motion, as the source. Both run the same number
of iterations (convergence tests disabled: `--tolerance 0` for dexplan,
relative_fitness = relative_rmse = 0 for Open3D) with the same correspondence
distance. The converged alignments are compared on one metric: Open3D's
evaluate_registration (inlier RMSE of the final transform) applied to both
transforms. Time per iteration = wall time of the whole registration (the
search structure is built inside it on both sides: dexplan's voxel grid,
Open3D's KD-tree) / iterations; dexplan reports its own in-process time
(`--json`), so process start-up and file loading are excluded, and Open3D's
is timed around registration_icp.

--repeats interleaved rounds; a round is one dexplan process registering
--inner times (`--repeat`, its median time), then --inner Open3D calls (their
median), so both sides are timed warm, in a running process (Open3D's Python
process stays warm across rounds). The speed-up is the median of the rounds'
ratios, the times are medians. For reference, the first registration of each
dexplan process (which also starts the thread pool and touches fresh memory)
is reported too, with its ratio to Open3D's warm time.

Usage: bench/icp_vs_open3d.py [--dexplan target/release/dexplan] [--points 10000]
       [--iterations 30] [--repeats 5] [--inner 5] [--seed 1] [--json]
Run from the workspace root; needs open3d-cpu and numpy (`.venv-bench`).
Exit status 1 when a target is missed (RMSE within 1 %, >= 5x faster per iteration).
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import open3d as o3d

RMSE_TOLERANCE = 0.01
SPEED_TARGET = 5.0


def run(cmd):
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed ({out.returncode}): {out.stderr.strip()}")
    return out.stdout


def known_motion(seed):
    rng = np.random.default_rng(seed)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    angle = np.deg2rad(6.0)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    rot = np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k
    m = np.eye(4)
    m[:3, :3] = rot
    m[:3, 3] = rng.uniform(-0.006, 0.006, size=3)
    return m


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dexplan", default=os.path.join("target", "release", "dexplan"))
    ap.add_argument("--points", type=int, default=10_000)
    ap.add_argument("--iterations", type=int, default=30)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--inner", type=int, default=5, help="registrations per round and side (median)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--max-distance", type=float, default=0.02)
    ap.add_argument("--shape", default="superquadric")
    ap.add_argument("--json", action="store_true", help="print the results as JSON")
    args = ap.parse_args()
    exe = os.path.abspath(args.dexplan)
    if not os.path.exists(exe):
        sys.exit(f"{exe}: not found; build it with `cargo build --release -p dexplan`")

    with tempfile.TemporaryDirectory() as tmp:
        mesh = os.path.join(tmp, "object.stl")
        tgt_path, src0_path, src_path = (os.path.join(tmp, n) for n in ("target.ply", "src0.ply", "source.ply"))
        run([exe, "object", "gen", args.shape, "--out", mesh])
        run([exe, "cloud", "sample", mesh, "-n", str(args.points), "--seed", str(args.seed), "--out", tgt_path])
        run([exe, "cloud", "sample", mesh, "-n", str(args.points), "--seed", str(args.seed + 1), "--out", src0_path])
        target = o3d.io.read_point_cloud(tgt_path)
        source = o3d.io.read_point_cloud(src0_path)
        if len(target.points) != args.points or not target.has_normals():
            sys.exit(f"{tgt_path}: expected {args.points} points with normals")
        truth = known_motion(args.seed)
        # The source is displaced by the inverse motion; ICP should recover `truth`.
        source.transform(np.linalg.inv(truth))
        o3d.io.write_point_cloud(src_path, source, write_ascii=False)
        source = o3d.io.read_point_cloud(src_path)

        est = o3d.pipelines.registration.TransformationEstimationPointToPlane()
        crit = o3d.pipelines.registration.ICPConvergenceCriteria(
            relative_fitness=0.0, relative_rmse=0.0, max_iteration=args.iterations)
        # Interleaved rounds (dexplan, then Open3D): both sides of a round see the same machine
        # speed, so the per-round ratio is robust to the shared machine speeding up or slowing down.
        ours, theirs, o3d_result = [], [], None
        for _ in range(args.repeats):
            text = run([exe, "register", "--source", src_path, "--target", tgt_path, "--json",
                        "--iterations", str(args.iterations), "--tolerance", "0",
                        "--max-distance", str(args.max_distance), "--repeat", str(args.inner)])
            ours.append(json.loads(text))
            calls = []
            for _ in range(args.inner):
                t0 = time.perf_counter()
                o3d_result = o3d.pipelines.registration.registration_icp(
                    source, target, args.max_distance, np.eye(4), est, crit)
                calls.append(time.perf_counter() - t0)
            theirs.append(float(np.median(calls)))

    ours_T = np.array(ours[-1]["matrix"])
    ours_iters = ours[-1]["iterations"]
    ours_per_iter = float(np.median([o["seconds_per_iteration"] for o in ours]))
    o3d_per_iter = float(np.median(theirs)) / args.iterations
    round_ratios = [t / args.iterations / o["seconds_per_iteration"] for o, t in zip(ours, theirs)]
    first_per_iter = [o["first_run_seconds"] / o["iterations"] for o in ours]
    first_ratio = float(np.median([t / args.iterations / f for f, t in zip(first_per_iter, theirs)]))
    ev = o3d.pipelines.registration.evaluate_registration
    rmse_ours = ev(source, target, args.max_distance, ours_T).inlier_rmse
    rmse_o3d = ev(source, target, args.max_distance, o3d_result.transformation).inlier_rmse
    rel = abs(rmse_ours - rmse_o3d) / max(rmse_o3d, 1e-300)
    ratio = float(np.median(round_ratios))

    def pose_error(m):
        d = m @ np.linalg.inv(truth)
        ang = np.degrees(np.arccos(np.clip((np.trace(d[:3, :3]) - 1) / 2, -1, 1)))
        return float(np.linalg.norm(d[:3, 3])), float(ang)

    result = {
        "schema": "dexplan.bench.icp_vs_open3d/1",
        "points": args.points, "iterations": args.iterations, "repeats": args.repeats, "inner": args.inner,
        "max_distance": args.max_distance, "shape": args.shape, "seed": args.seed,
        "dexplan": {"iterations_run": ours_iters, "ms_per_iteration": ours_per_iter * 1e3,
                    "first_run_ms_per_iteration": float(np.median(first_per_iter)) * 1e3,
                    "inlier_rmse": rmse_ours, "point_to_plane_rmse": ours[-1]["rmse"],
                    "pose_error_m_deg": pose_error(ours_T)},
        "open3d": {"version": o3d.__version__, "ms_per_iteration": o3d_per_iter * 1e3,
                   "inlier_rmse": rmse_o3d, "pose_error_m_deg": pose_error(o3d_result.transformation)},
        "rmse_relative_difference": rel,
        "speedup_per_iteration": ratio,
        "speedup_per_round": round_ratios,
        "speedup_first_run": first_ratio,
        "targets": {"rmse_within": RMSE_TOLERANCE, "speedup_at_least": SPEED_TARGET},
        "pass": bool(rel <= RMSE_TOLERANCE and ratio >= SPEED_TARGET),
    }
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print(f"point-to-plane ICP, {args.points} points, {args.iterations} iterations, "
              f"{args.repeats} rounds of {args.inner} runs a side ({args.shape}, seed {args.seed})")
        print(f"  dexplan register : {ours_per_iter * 1e3:8.3f} ms/iteration, inlier RMSE {rmse_ours:.6e} m, "
              f"pose error {pose_error(ours_T)[0] * 1e3:.3f} mm / {pose_error(ours_T)[1]:.3f} deg")
        print(f"  Open3D {o3d.__version__:<10}: {o3d_per_iter * 1e3:8.3f} ms/iteration, inlier RMSE {rmse_o3d:.6e} m, "
              f"pose error {pose_error(o3d_result.transformation)[0] * 1e3:.3f} mm / "
              f"{pose_error(o3d_result.transformation)[1]:.3f} deg")
        print(f"  RMSE relative difference {rel * 100:.3f} % (target <= {RMSE_TOLERANCE * 100:.0f} %), "
              f"speed-up per iteration {ratio:.2f}x (median of the rounds' ratios, "
              f"{min(round_ratios):.2f}-{max(round_ratios):.2f}x; target >= {SPEED_TARGET:.0f}x): "
              f"{'PASS' if result['pass'] else 'MISS'}")
        print(f"  first registration of each dexplan process: {np.median(first_per_iter) * 1e3:.3f} ms/iteration "
              f"({first_ratio:.2f}x)")
    return 0 if result["pass"] else 1


if __name__ == "__main__":
    sys.exit(main())
