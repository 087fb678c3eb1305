"""Build a small grasp dataset: plan and lift-test every object of a folder in a process pool.

    python examples/batch_plan.py [OBJECT_DIR] [--out OUT_DIR] [--workers 2] [--samples 30] [--lift 2]

Without OBJECT_DIR it writes a few procedural objects (clouds and a mesh in millimetres) into
OUT_DIR-objects (or a temporary folder). The dataset goes to OUT_DIR (default: a temporary folder): ``grasps.parquet``
(one row per grasp), ``objects.parquet`` (one row per object) and ``grasps/<id>.json``
(``dexplan.grasps/1``). Run it again with the same OUT_DIR and finished objects are skipped.
Needs pyarrow (``pip install 'dexplan[batch]'``).
"""

from __future__ import annotations

import argparse
import pathlib
import tempfile

import dexplan
from dexplan import batch

SUFFIXES = {".ply", ".pcd", ".xyz", ".csv", ".obj", ".stl"}


def write_demo_objects(folder: pathlib.Path) -> list[batch.BatchObject]:
    dexplan.write_cloud(folder / "ball.ply", dexplan.make_object("sphere", radius=0.012).sample(1500, seed=1))
    dexplan.write_cloud(
        folder / "marker.ply", dexplan.make_object("cylinder", radius=0.01, height=0.08).sample(1500, seed=2)
    )
    bar = dexplan.make_object("box", x=0.02, y=0.02, z=0.07)
    dexplan.write_mesh(folder / "bar_mm.obj", dexplan.Mesh(bar.vertices * 1000.0, bar.triangles))
    return [
        batch.BatchObject(folder / "ball.ply"),
        batch.BatchObject(folder / "marker.ply"),
        batch.BatchObject(folder / "bar_mm.obj", id="bar", scale=0.001),  # millimetres -> metres
    ]


def main(argv: list[str] | None = None) -> batch.BatchSummary:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folder", nargs="?", type=pathlib.Path)
    parser.add_argument("--out", type=pathlib.Path)
    parser.add_argument("--hand", default="parallel-curved")
    parser.add_argument("--samples", type=int, default=30)
    parser.add_argument("--lift", type=int, default=2, help="lift-test this many best valid grasps per object")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--backend", default="process", choices=batch.BACKENDS)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)

    import pyarrow.parquet as pq

    with tempfile.TemporaryDirectory() as tmp:
        if args.folder is None:
            # Next to --out, so that a second run finds the same paths and resumes.
            demo = args.out.with_name(args.out.name + "-objects") if args.out else pathlib.Path(tmp)
            demo.mkdir(parents=True, exist_ok=True)
            objects: list = write_demo_objects(demo)
        else:
            objects = sorted(str(p) for p in args.folder.iterdir() if p.suffix.lower() in SUFFIXES)
        out = args.out or pathlib.Path(tmp) / "dataset"
        summary = batch.run_batch(
            objects,
            args.hand,
            out,
            backend=args.backend,
            workers=args.workers,
            seed=args.seed,
            quality=True,
            lift=args.lift,
            samples=args.samples,
            progress=True,
        )
        grasps = pq.read_table(summary.grasps_path).to_pylist()
    print(f"{summary}; {len(grasps)} grasps in {summary.grasps_path}")
    for object_id in dict.fromkeys(row["object_id"] for row in grasps):
        rows = [r for r in grasps if r["object_id"] == object_id]
        valid = [r for r in rows if r["valid"]]
        lifted = [r for r in rows if r["lift_outcome"] is not None]
        best = max((r["q_gsp"] for r in valid if r["q_gsp"] is not None), default=float("nan"))
        held = sum(bool(r["lift_held"]) for r in lifted)
        print(f"{object_id:<10} {len(valid):>3}/{len(rows)} valid, best Q_gsp {best:.3g}, {held}/{len(lifted)} held")
    for object_id, error in summary.failed.items():
        print(f"{object_id:<10} FAILED: {error}")
    return summary


if __name__ == "__main__":
    main()
