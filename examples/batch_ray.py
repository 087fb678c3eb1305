"""Plan a batch of objects on Ray: one task per object, results streamed back in input order.

    python examples/batch_ray.py [--address ray://head:10001] [--objects 6] [--samples 30]

Connects to an existing cluster (``--address``, or the ``RAY_ADDRESS`` environment variable), or
starts a local Ray instance. On a cluster every node needs dexplan installed; objects given as
paths must be readable on every node (shared storage), while in-memory clouds and meshes, as
here, travel with the tasks. Needs Ray (``pip install 'dexplan[ray]'``).
"""

from __future__ import annotations

import argparse
import os

import dexplan
from dexplan import batch


def demo_objects(n: int) -> list[tuple[str, dexplan.PointCloud]]:
    """`n` spheres and cylinders of 2 to 2.6 cm, as in-memory clouds with ids."""
    objects = []
    for i in range(n):
        r = 0.010 + 0.0003 * i
        kind = "sphere" if i % 2 == 0 else "cylinder"
        size = {"radius": r} if kind == "sphere" else {"radius": r, "height": 0.08}
        shape = dexplan.make_object(kind, **size)
        objects.append((f"{kind}-{i:03d}", shape.sample(1000, seed=i)))
    return objects


def main(argv: list[str] | None = None) -> list[batch.ObjectResult]:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--address", default=os.environ.get("RAY_ADDRESS"), help="Ray cluster (default: local)")
    parser.add_argument("--objects", type=int, default=6)
    parser.add_argument("--samples", type=int, default=30)
    parser.add_argument("--hand", default="parallel-curved")
    args = parser.parse_args(argv)

    import ray

    started = not ray.is_initialized()
    if started:
        ray.init(address=args.address, include_dashboard=False)
    try:
        results = []
        for result in batch.iter_batch(demo_objects(args.objects), args.hand, backend="ray", samples=args.samples):
            status = f"{result.valid_grasps}/{len(result.rows)} valid" if result.ok else f"FAILED {result.error}"
            print(f"{result.object_id:<14} {status} ({result.seconds:.2f} s in its task)")
            results.append(result)
    finally:
        if started:
            ray.shutdown()
    return results


if __name__ == "__main__":
    main()
