#!/usr/bin/env python3
"""TD3 on the Lego insertion environment: dexplan-assembly versus stable-baselines3.

Both learners run on the same environment (`dexplan/LegoInsert-v0`, thesis ch. 10.4:
2x2 brick, 0.1 mm clearance, Cartesian velocity actions, 200-step episodes): SB3 through
the Gymnasium wrapper (CPU torch, one thread, its TD3 defaults with batch 64 and a
1000-step random warm-up), dexplan through `dexplan.assembly.train` (same batch, warm-up
and network widths 64x64; SB3's default is 400x300, so `--sb3-net 64,64` is the default
here for a like-for-like network). Reported: env steps per second *including learning*
(one gradient step per env step on both sides), rollouts run, successes and the rollout
at which 20 consecutive rollouts succeeded (if any), and the steps/s ratio
dexplan / SB3 (issue 20 target: >= 50).

Usage: bench/td3_vs_sb3.py [--steps 5000] [--seed 1] [--json]
Needs bench/requirements-sb3.txt (and `maturin develop` of crates/py).
"""

import os

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[var] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402

import gymnasium  # noqa: E402
import numpy as np  # noqa: E402

import dexplan.assembly  # noqa: E402
import dexplan.envs  # noqa: E402,F401  (registers dexplan/LegoInsert-v0)


def run_sb3(steps: int, seed: int, net: list[int]) -> dict:
    import torch
    from stable_baselines3 import TD3
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.noise import NormalActionNoise

    torch.set_num_threads(1)
    env = gymnasium.make("dexplan/LegoInsert-v0")
    stats = {"rollouts": 0, "successes": [], "rollout_to_consistent": None}

    class Episodes(BaseCallback):
        def _on_step(self) -> bool:
            for done, info in zip(self.locals["dones"], self.locals["infos"]):
                if done:
                    stats["rollouts"] += 1
                    stats["successes"].append(bool(info.get("inserted", False)))
                    last = stats["successes"][-20:]
                    if stats["rollout_to_consistent"] is None and len(last) == 20 and all(last):
                        stats["rollout_to_consistent"] = stats["rollouts"]
            return True

    noise = NormalActionNoise(mean=np.zeros(3), sigma=0.1 * np.ones(3))
    model = TD3(
        "MlpPolicy",
        env,
        action_noise=noise,
        batch_size=64,
        learning_starts=1000,
        policy_kwargs={"net_arch": net},
        seed=seed,
        device="cpu",
        verbose=0,
    )
    start = time.perf_counter()
    model.learn(total_timesteps=steps, callback=Episodes())
    seconds = time.perf_counter() - start
    return {
        "env_steps": steps,
        "seconds": seconds,
        "steps_per_second": steps / seconds,
        "rollouts": stats["rollouts"],
        "successes": int(sum(stats["successes"])),
        "rollout_to_consistent": stats["rollout_to_consistent"],
    }


def run_dexplan(steps: int, seed: int) -> dict:
    episodes = max(1, steps // 200)
    s = dexplan.assembly.train("lego-2x2", algo="td3", seed=seed, episodes=episodes, stop_after=0)
    return {
        "env_steps": s["env_steps"],
        "seconds": s["seconds"],
        "steps_per_second": s["env_steps"] / s["seconds"],
        "rollouts": s["rollouts"],
        "successes": int(sum(s["successes"])),
        "rollout_to_consistent": s["rollouts_to_consistent_success"],
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--steps", type=int, default=5000)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--sb3-net", default="64,64")
    p.add_argument("--json", action="store_true")
    a = p.parse_args()
    net = [int(v) for v in a.sb3_net.split(",")]
    ours = run_dexplan(a.steps, a.seed)
    sb3 = run_sb3(a.steps, a.seed, net)
    ratio = ours["steps_per_second"] / sb3["steps_per_second"]
    result = {"schema": "dexplan.bench.td3-vs-sb3/1", "dexplan": ours, "sb3": sb3, "ratio": ratio}
    if a.json:
        print(json.dumps(result, indent=2))
    else:
        for name, r in (("dexplan", ours), ("sb3", sb3)):
            print(
                f"{name:8} {r['env_steps']:7d} steps {r['seconds']:8.1f} s {r['steps_per_second']:9.0f} steps/s "
                f"rollouts {r['rollouts']:4d} successes {r['successes']:4d} consistent at {r['rollout_to_consistent']}"
            )
        print(f"steps/s ratio dexplan / sb3: {ratio:.1f} (target >= 50)")


if __name__ == "__main__":
    main()
