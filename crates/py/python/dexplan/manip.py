"""In-hand manipulation (thesis ch. 7-9).

This holds the ch. 8 LTI toolbox of the robust manipulation controller, the same objects as
``dexplan.lti``, and ``gait_step``: one step of the ch. 9 finger-gait planner on a hand state
(quality analysis, the force-closure guarded free finger, its LP velocity and torques; the same
as ``dexplan manip gait``); ``gait`` runs the closed-loop lift-and-rotate task of thesis 9.4 on
the four-finger cylinder with or without the gait stage (``dexplan manip gait run``). ``run`` drives the planar two-finger scenario with MIC, the DOB baseline or RMC (the same as
``dexplan manip run --scenario planar --controller mic|dob|rmc``) and returns numpy time series;
``run(scenario="cylinder")`` drives the four-finger cylinder task of thesis 8.5 with MIC.

>>> from dexplan.manip import StateSpace, hinf_norm
>>> import numpy as np
>>> g = StateSpace(np.array([[-1.0]]), np.array([[1.0]]), np.array([[1.0]]), np.array([[0.0]]))
>>> round(hinf_norm(g)[0], 9)
1.0
"""

from typing import Any

from dexplan._dexplan import gait_run, gait_step, manip_run
from dexplan.lti import ControlError, StateSpace, c2d, care, hinf_norm, hinfsyn, lqr, rmc_synth



def run(
    controller: str = "mic",
    mass_error: float = 0.0,
    horizon: float = 6.0,
    rmc_preset: str = "planar",
    scenario: str = "planar",
    seed: int = 0,
) -> dict[str, Any]:
    """Runs ``controller`` (``mic``, ``dob`` or ``rmc``) on ``scenario`` (``planar``, or
    ``cylinder`` with ``mic``: the four-finger task of thesis 8.5); see ``manip_run``."""
    return manip_run(
        controller=controller,
        mass_error=mass_error,
        horizon=horizon,
        rmc_preset=rmc_preset,
        scenario=scenario,
        seed=seed,
    )


def gait(
    scenario: str = "rotate-cylinder", gaits: bool = True, target: float = 360.0, rate: float = 0.2, seed: int = 0
) -> dict[str, Any]:
    """Runs the lift-and-rotate task (``target`` in deg, ``rate`` in rad/s); see ``gait_run``."""
    return gait_run(scenario=scenario, gaits=gaits, target=target, rate=rate, seed=seed)


__all__ = [
    "ControlError",
    "StateSpace",
    "c2d",
    "care",
    "hinf_norm",
    "hinfsyn",
    "gait",
    "gait_run",
    "gait_step",
    "lqr",
    "rmc_synth",
    "run",
]
