#!/usr/bin/env python3
"""Guided-DDPG versus DDPG versus TD3 on the Lego insertion task (thesis ch. 10.4, Fig. 10.4).

For every algorithm and seed, runs `dexplan assembly train --json` (release build) with a
rollout budget and stops after `--stop-after` consecutive actor successes, then reports per
run and as median [min, max] over the seeds:

- rollouts to pass the success threshold (50% of the actor's last 10 rollouts succeed),
- rollouts to succeed consistently (`--stop-after` in a row, default 20),
- wall time of the whole run and env steps per second including learning.

Rollout counts include guided-DDPG's semi-supervisor rollouts. A run that never reaches a
threshold counts as "> budget" (its median is then a lower bound). The machine load (1-min
load average before and after) is printed because the benchmark shares its cores.
Issue 20 targets: guided-DDPG needs >= 4x fewer rollouts than DDPG; a whole guided-DDPG
training takes < 10 min.

Usage: bench/assembly_learning.py [--dexplan target/release/dexplan] [--seeds 1,2,3]
       [--algos guided-ddpg,guided-ddpg@10,ddpg,td3] [--episodes 400] [--stop-after 20]
       [--jobs 2] [--json out.json]
("guided-ddpg@C" runs guided-DDPG with w_to = C / (C + N_roll).)
"""

import argparse
import concurrent.futures
import json
import os
import statistics
import subprocess
import sys
import tempfile


def run(dexplan: str, spec: str, seed: int, episodes: int, stop_after: int, workdir: str) -> dict:
    algo, _, decay = spec.partition("@")
    out = os.path.join(workdir, f"{spec}-{seed}.json")
    cmd = [dexplan, "assembly", "train", "--task", "lego-2x2", "--algo", algo, "--seed", str(seed),
           "--episodes", str(episodes), "--stop-after", str(stop_after), "--out", out, "--force", "--json"]
    if decay:
        cmd += ["--decay", decay]
    p = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if p.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed ({p.returncode}): {p.stderr.strip()}")
    return json.loads(p.stdout)


def summary(values: list, budget: int) -> str:
    reached = [v for v in values if v is not None]
    shown = [v if v is not None else budget + 1 for v in values]
    med = statistics.median(shown)
    tag = "" if len(reached) == len(values) else f" ({len(values) - len(reached)} not reached; > {budget} counted as {budget + 1})"
    return f"{med:g} [{min(shown):g}, {max(shown):g}]{tag}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dexplan", default=os.path.join(os.environ.get("CARGO_TARGET_DIR", "target"), "release", "dexplan"))
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--algos", default="guided-ddpg,guided-ddpg@10,ddpg,td3")
    ap.add_argument("--episodes", type=int, default=400)
    ap.add_argument("--jobs", type=int, default=1, help="runs in parallel (each is single-threaded)")
    ap.add_argument("--stop-after", type=int, default=20)
    ap.add_argument("--json", help="also write every run's summary here")
    a = ap.parse_args()
    seeds = [int(s) for s in a.seeds.split(",")]
    algos = a.algos.split(",")
    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores", flush=True)
    rows: dict[str, list] = {}
    jobs = [(algo, seed) for algo in algos for seed in seeds]
    with tempfile.TemporaryDirectory() as tmp, concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        futures = [pool.submit(run, a.dexplan, algo, seed, a.episodes, a.stop_after, tmp) for algo, seed in jobs]
        for (algo, seed), fut in zip(jobs, futures):
            r = fut.result()
            rows.setdefault(algo, []).append(r)
            print(f"{algo:16} seed {seed}: threshold after {r['rollouts_to_half_success_over_10']}, "
                  f"20 in a row after {r['rollouts_to_20_consecutive_successes']}, "
                  f"{r['rollouts']} rollouts ({r['supervisor_rollouts']} supervisor), {r['successes']} actor successes, "
                  f"{r['seconds']:.1f} s, {r['env_steps_per_second']:.0f} steps/s, load {os.getloadavg()[0]:.2f}",
                  flush=True)
    print(f"load average after: {os.getloadavg()[0]:.2f}")
    print(f"\n{'algo':16} {'threshold (50% of 10)':>34} {'consistent':>34} {'wall s':>26}")
    for algo, rs in rows.items():
        thr = summary([r["rollouts_to_half_success_over_10"] for r in rs], a.episodes)
        con = summary([r["rollouts_to_20_consecutive_successes"] for r in rs], a.episodes)
        wall = summary([round(r["seconds"], 1) for r in rs], 10**9)
        print(f"{algo:16} {thr:>34} {con:>34} {wall:>26}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"episodes": a.episodes, "stop_after": a.stop_after, "runs": rows}, f, indent=1)


if __name__ == "__main__":
    main()
