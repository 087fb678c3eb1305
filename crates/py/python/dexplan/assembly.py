"""Learned assembly (thesis ch. 10): DDPG, TD3 and guided-DDPG on the peg-in-hole tasks.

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
    checkpoint: Optional[Union[str, os.PathLike[str]]] = None,
    resume: Optional[Union[str, os.PathLike[str]]] = None,
    decay: Optional[float] = None,
) -> dict[str, Any]:
    """Train ``algo`` ("ddpg", "td3" or "guided-ddpg", thesis Alg. 10) on
    ``task`` for up to ``episodes`` rollouts (guided-DDPG's semi-supervisor
    rollouts included), stopping after ``stop_after`` consecutive successes
    of the actor (0: never); write the policy to ``out`` if given (an existing
    file needs ``force``). guided-DDPG writes its full state to ``checkpoint``
    after every epoch, continues a stopped run from ``resume``, and weighs its
    supervision by ``w_to = decay / (decay + N_roll)`` (default 100).
    Returns rollouts, env steps, seconds, per-rollout returns, successes and
    ``supervised`` flags, the rollout counts to 50% success over 10 and to 20
    consecutive successes (or None) and the policy JSON."""

    def path(p: Optional[Union[str, os.PathLike[str]]]) -> Optional[str]:
        return None if p is None else os.fspath(p)

    return assembly_train(
        task, algo, seed, episodes, path(out), stop_after, force, path(checkpoint), path(resume), decay
    )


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
