#!/usr/bin/env python3
"""Ferrari-Canny epsilon: dexplan vs. a scipy (ConvexHull / Qhull) reference.

Generates seeded random grasps (3-5 point contacts with friction on a sphere or a
box), computes the L1 epsilon with the reference written below and with dexplan
(crates/grasp/examples/epsilon_json.rs, release build), and prints the largest
relative difference where both are positive (above the NOISE floor below), the number of zero/positive
disagreements and the speed ratio (time in the metric only, excluding JSON I/O).

With --norm linf it compares the L-infinity epsilon instead (each normal force at most one): the
reference hulls the explicit Minkowski sum of conv({0} u W_i) over the contacts, (m+1)^k points, so
these grasps have 3-4 contacts and 4 cone edges; dexplan finds the depth by EPA without the sum.

Usage: python3 bench/quality_vs_scipy.py [--grasps 1000] [--seed 0] [--norm l1|linf]
Needs numpy and scipy (e.g. python3 -m venv .venv-bench && .venv-bench/bin/pip install numpy scipy).
"""
import argparse
import json
import pathlib
import subprocess
import time

import numpy as np
from scipy.spatial import ConvexHull, QhullError

ROOT = pathlib.Path(__file__).resolve().parent.parent
CONE_EDGES = 8
LINF_CONE_EDGES = 4
TORQUE_SCALE = 0.05
FLAT_TOL = 1e-12
# Epsilons below this are rounding noise of an origin lying on a facet plane
# (true epsilon 0): qhull may report e.g. 7e-18 where dexplan reports 0.
NOISE = 1e-12


def random_grasp(rng, max_contacts=5):
    k = int(rng.integers(3, max_contacts + 1))
    contacts = []
    on_sphere = rng.random() < 0.5
    half = np.array([0.04, 0.03, 0.02])
    for _ in range(k):
        if on_sphere:
            u = rng.normal(size=3)
            u /= np.linalg.norm(u)
            p, n = 0.05 * u, -u
        else:
            axis, sign = int(rng.integers(0, 3)), rng.choice([-1.0, 1.0])
            p = rng.uniform(-half, half)
            p[axis] = sign * half[axis]
            n = np.zeros(3)
            n[axis] = -sign
        t = rng.normal(size=3)
        t -= n * n.dot(t)
        t /= np.linalg.norm(t)
        contacts.append({"p": p.tolist(), "n": n.tolist(), "t": t.tolist()})
    return {"mu": float(rng.uniform(0.1, 1.0)), "contacts": contacts}


def primitive_wrenches(grasp, cone_edges=CONE_EDGES):
    rows = []
    mu = grasp["mu"]
    for c in grasp["contacts"]:
        p, n, t1 = (np.array(c[k]) for k in ("p", "n", "t"))
        t2 = np.cross(n, t1)
        for j in range(cone_edges):
            th = 2.0 * np.pi * j / cone_edges
            f = n + mu * (np.cos(th) * t1 + np.sin(th) * t2)
            rows.append(np.concatenate([f, np.cross(p, f) / TORQUE_SCALE]))
    return np.array(rows)


def minkowski_sum(grasp, cone_edges):
    """Every choice of one primitive wrench or zero per contact, summed."""
    w = primitive_wrenches(grasp, cone_edges)
    sums = np.zeros((1, 6))
    for c in range(len(grasp["contacts"])):
        options = np.vstack([np.zeros((1, 6)), w[c * cone_edges:(c + 1) * cone_edges]])
        sums = (sums[:, None, :] + options[None, :, :]).reshape(-1, 6)
    return sums


def reference_epsilon(grasp, norm="l1"):
    w = primitive_wrenches(grasp) if norm == "l1" else minkowski_sum(grasp, LINF_CONE_EDGES)
    centred = w - w.mean(axis=0)
    eig = np.linalg.eigvalsh(centred.T @ centred)
    if eig.max() <= 0 or eig.min() <= FLAT_TOL * eig.max():
        return 0.0
    try:
        hull = ConvexHull(w, qhull_options="Qt")
    except QhullError:
        return 0.0
    return max(0.0, -hull.equations[:, -1].max())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--grasps", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--norm", choices=["l1", "linf"], default="l1")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    linf = args.norm == "linf"
    grasps = [random_grasp(rng, max_contacts=4 if linf else 5) for _ in range(args.grasps)]
    edges = LINF_CONE_EDGES if linf else CONE_EDGES

    t0 = time.perf_counter()
    ref = np.array([reference_epsilon(g, args.norm) for g in grasps])
    t_ref = time.perf_counter() - t0

    subprocess.run(["cargo", "build", "--release", "-q", "-p", "dexplan-grasp", "--example", "epsilon_json"],
                   cwd=ROOT, check=True)
    exe = ROOT / "target" / "release" / "examples" / "epsilon_json"
    payload = json.dumps({"cone_edges": edges, "torque_scale": TORQUE_SCALE, "norm": args.norm, "grasps": grasps})
    out = subprocess.run([str(exe)], input=payload, capture_output=True, text=True, check=True)
    res = json.loads(out.stdout)
    ours = np.array(res["epsilon"])
    t_ours = res["seconds"]

    both = (ref > NOISE) & (ours > NOISE)
    rel = np.abs(ours[both] - ref[both]) / ref[both]
    disagree = int(np.sum((ref > NOISE) != (ours > NOISE)))
    max_rel = float(rel.max()) if rel.size else 0.0
    print(f"{args.norm} epsilon, {edges} cone edges")
    print(f"grasps: {len(grasps)}  force-closure (both): {int(both.sum())}  zero (both): "
          f"{int(np.sum((ref <= NOISE) & (ours <= NOISE)))}  zero/positive disagreements: {disagree}")
    print(f"max relative difference (both > 0): {max_rel:.3e}")
    print(f"scipy reference: {t_ref * 1e3 / len(grasps):.3f} ms/grasp   dexplan: "
          f"{t_ours * 1e3 / len(grasps):.3f} ms/grasp   speed ratio: {t_ref / t_ours:.1f}x")
    if disagree:
        idx = np.nonzero((ref > NOISE) != (ours > NOISE))[0][:5]
        print("disagreements (index, scipy, dexplan):", [(int(i), ref[i], ours[i]) for i in idx])
    ok = max_rel < 1e-9 and disagree == 0
    print("PASS" if ok else "FAIL")
    raise SystemExit(0 if ok else 1)


if __name__ == "__main__":
    main()
