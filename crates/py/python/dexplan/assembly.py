"""Learned assembly (thesis ch. 10): DDPG and TD3 on the peg-in-hole tasks.

:func:`train` runs a learner on a task of the simulator (``"lego-2x2"``: a
2x2 Lego-like brick into a 0.1 mm-clearance socket by a UR5-class arm with a
wrist force/torque sensor) and optionally writes the policy file
(``dexplan.assembly-policy/1``, the same files as ``dexplan assembly train``);
:func:`evaluate` runs a policy file deterministically on its task or a variant
(``offset-1.4mm``, ``offset-5mm``, ``brick-4x2``, ``incomplete``, ``cylinder``,
``clearance-10um``, ``clearance-1um``, ``clearance-0``). The Gymnasium
environment is in :mod:`dexplan.envs`.

>>> import dexplan.assembly as asm
>>> summary = asm.train("lego-2x2", algo="td3", seed=1, episodes=2, stop_after=0)
>>> summary["rollouts"], len(summary["returns"])
(2, 2)
"""

from __future__ import annotations

import os
from typing import Any, Optional, Union

from dexplan._dexplan import InsertionEnv, assembly_evaluate, assembly_train

__all__ = ["InsertionEnv", "train", "evaluate"]


def train(
    task: str = "lego-2x2",
    algo: str = "td3",
    seed: int = 1,
    episodes: int = 300,
    out: Optional[Union[str, os.PathLike[str]]] = None,
    stop_after: int = 20,
    force: bool = False,
) -> dict[str, Any]:
    """Train ``algo`` ("ddpg" or "td3") on ``task`` for up to ``episodes``
    rollouts (stopping after ``stop_after`` consecutive successes; 0 never);
    write the policy to ``out`` if given (an existing file needs ``force``).
    Returns rollouts, env steps, seconds, per-rollout returns and successes,
    the rollout count to 20 consecutive successes (or None) and the policy JSON."""
    return assembly_train(task, algo, seed, episodes, None if out is None else os.fspath(out), stop_after, force)


def evaluate(
    policy: Union[str, os.PathLike[str]],
    variant: str = "nominal",
    episodes: int = 20,
    seed: int = 1000,
) -> dict[str, Any]:
    """Run the policy file deterministically for ``episodes`` episodes on its
    task changed by ``variant``; returns successes, success rate, mean return
    and mean episode length."""
    return assembly_evaluate(os.fspath(policy), variant, episodes, seed)
