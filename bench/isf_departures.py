#!/usr/bin/env python3
"""Re-measure each of ISF's departures from the thesis on objects nobody chose them on.

Every default of `IsfSettings` that departs from Alg. 3 as printed (issue 23) was chosen on the
`bench isf` objects at seed 1. This script switches each departure off on its own and runs
`dexplan bench grasp` (seeded irregular objects of the real-grippers generator, lift-tested) on
object sets that were never used to choose anything, then prints, per departure, gripper and set,
the difference it makes: objects with a valid grasp, valid grasps, top-1 / top-5 lift success,
held fraction and time per plan. A departure earns its place where switching it off loses.

    python3 bench/isf_departures.py --dexplan target/release/dexplan --seeds 2,3 --objects 12 \
        --hands parallel-curved,parallel-jaw --out departures.json

Only the standard library and a `dexplan` binary are needed.
"""

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

# Each departure and the TOML that switches it off (the thesis value), see
# `IsfSettings::without_departures`.
DEPARTURES = {
    "defaults": "",
    "surface_orientation": "surface_orientation = false\nroll_candidates = 1\n",
    "repair": "repair_distance = 0.0\nrepair_fingers = false\n",
    "step_tolerance": "step_tolerance = 0.0\n",
    "regret_feedback": 'regret_feedback = "thesis"\n',
    "hand_scaling": "hand_scaling = false\n",
    "object_opening": "object_opening = false\n",
}

METRICS = ["objects_with_valid", "valid_grasps", "top1", "top5", "held_fraction", "plan_seconds_median"]


def run_bench(dexplan, hands, objects, seed, samples, threads, toml_text, workdir):
    cmd = [dexplan, "bench", "grasp", "--json", "--objects", str(objects), "--seed", str(seed),
           "--samples", str(samples), "--hands", hands]
    if threads:
        cmd += ["--threads", str(threads)]
    if toml_text:
        path = Path(workdir) / f"departure-{abs(hash(toml_text))}.toml"
        path.write_text(toml_text)
        cmd += ["--config", str(path)]
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"{' '.join(map(str, cmd))} failed ({out.returncode}): {out.stderr.strip()[-400:]}")
    return {h["hand"]: h["summary"] for h in json.loads(out.stdout)["hands"]}


def fmt(key, value):
    if value is None:
        return "-"
    if key in ("top1", "top5", "held_fraction"):
        return f"{100 * value:.1f}%"
    if key == "plan_seconds_median":
        return f"{1e3 * value:.0f} ms"
    return str(value)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dexplan", default="target/release/dexplan")
    ap.add_argument("--seeds", default="2,3", help="object sets (seed 1 chose the defaults)")
    ap.add_argument("--objects", type=int, default=12)
    ap.add_argument("--samples", type=int, default=60)
    ap.add_argument("--hands", default="parallel-curved,parallel-jaw")
    ap.add_argument("--departures", default=",".join(DEPARTURES),
                    help=f"subset of {', '.join(DEPARTURES)}")
    ap.add_argument("--threads", type=int, default=0, help="0: all cores")
    ap.add_argument("--out", help="also write every summary as JSON")
    a = ap.parse_args()
    names = [d for d in a.departures.split(",") if d]
    unknown = [d for d in names if d not in DEPARTURES]
    if unknown:
        sys.exit(f"unknown departure(s) {unknown}; known: {', '.join(DEPARTURES)}")
    if "defaults" not in names:
        names.insert(0, "defaults")
    seeds = [int(s) for s in a.seeds.split(",")]
    results = {}
    with tempfile.TemporaryDirectory() as work:
        for seed in seeds:
            for name in names:
                print(f"seed {seed}: {name} off" if name != "defaults" else f"seed {seed}: defaults",
                      file=sys.stderr, flush=True)
                results[(seed, name)] = run_bench(a.dexplan, a.hands, a.objects, seed, a.samples,
                                                  a.threads, DEPARTURES[name], work)
    hands = list(results[(seeds[0], "defaults")])
    print(f"ISF departures switched off one at a time: bench grasp, {a.objects} objects per set, "
          f"K_s = {a.samples}, sets {a.seeds} (never used to choose the defaults)")
    for hand in hands:
        print(f"\n{hand}")
        print("| set | setting | " + " | ".join(METRICS) + " |")
        print("|---|---|" + "---|" * len(METRICS))
        for seed in seeds:
            for name in names:
                s = results[(seed, name)][hand]
                label = "defaults" if name == "defaults" else f"{name} off"
                print(f"| {seed} | {label} | " + " | ".join(fmt(k, s.get(k)) for k in METRICS) + " |")
    if a.out:
        rows = [{"seed": s, "departure_off": n, "hand": h, **v}
                for (s, n), per in results.items() for h, v in per.items()]
        Path(a.out).write_text(json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
