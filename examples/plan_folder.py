"""Plan grasps for every point cloud in a folder, in parallel processes.

    python examples/plan_folder.py CLOUD_DIR [--hand parallel-curved] [--samples 60] [--workers 2]

Without CLOUD_DIR it first writes a few procedural objects (sampled clouds) into
a temporary folder. Each worker process loads one cloud, plans, and sends back
a picklable ``dexplan.PlanResult``; results are reported in file order.
"""

from __future__ import annotations

import argparse
import concurrent.futures as futures
import multiprocessing
import pathlib
import tempfile

import dexplan

CLOUD_SUFFIXES = {".ply", ".pcd", ".xyz", ".csv"}


def plan_file(path: str, hand: str, samples: int, seed: int) -> tuple[str, dexplan.PlanResult]:
    cloud = dexplan.read_cloud(path)
    if not cloud.has_normals:
        cloud = dexplan.estimate_normals(cloud, orient="outward")
    return path, dexplan.plan(cloud, hand, samples=samples, seed=seed)


def write_demo_objects(folder: pathlib.Path) -> None:
    objects = {
        "marker": dexplan.make_object("cylinder", radius=0.01, height=0.08),
        "ball": dexplan.make_object("sphere", radius=0.012),
        "bar": dexplan.make_object("box", x=0.02, y=0.02, z=0.07),
    }
    for name, mesh in objects.items():
        dexplan.write_cloud(folder / f"{name}.ply", mesh.sample(1500, seed=1))


def main(argv: list[str] | None = None) -> list[tuple[str, dexplan.PlanResult]]:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folder", nargs="?", type=pathlib.Path)
    parser.add_argument("--hand", default="parallel-curved")
    parser.add_argument("--samples", type=int, default=60)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)

    with tempfile.TemporaryDirectory() as tmp:
        folder = args.folder
        if folder is None:
            folder = pathlib.Path(tmp)
            write_demo_objects(folder)
        paths = sorted(str(p) for p in folder.iterdir() if p.suffix.lower() in CLOUD_SUFFIXES)
        if not paths:
            parser.error(f"{folder}: no point clouds ({', '.join(sorted(CLOUD_SUFFIXES))})")
        # "spawn": a forked worker would inherit dexplan's thread pool without its threads and hang
        # when the parent has planned before.
        spawn = multiprocessing.get_context("spawn")
        with futures.ProcessPoolExecutor(max_workers=args.workers, mp_context=spawn) as pool:
            jobs = [pool.submit(plan_file, p, args.hand, args.samples, args.seed) for p in paths]
            results = [job.result() for job in jobs]
    for path, result in results:
        best = next((g for g in result.grasps if g.valid), None)
        summary = f"width {best.width * 1e3:.1f} mm, error {best.fitting_error * 1e3:.2f} mm" if best else "no valid grasp"
        print(f"{pathlib.Path(path).name:<20} {result.stats['collision_free']:>3}/{len(result)} valid; best: {summary}")
    return results


if __name__ == "__main__":
    main()
