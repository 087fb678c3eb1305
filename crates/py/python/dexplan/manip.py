"""In-hand manipulation (thesis ch. 7-9).

This holds the ch. 8 LTI toolbox of the robust manipulation controller, the same objects as
``dexplan.lti``, and ``gait_step``: one step of the ch. 9 finger-gait planner on a hand state
(quality analysis, the force-closure guarded free finger, its LP velocity and torques; the same
as ``dexplan manip gait``). The closed-loop gait scenarios (``dexplan.manip.gait``) are not built
yet. The ch. 7 controllers run from the command line (``dexplan manip run --scenario planar
--controller mic|dob``); their Python binding (``dexplan.manip.run``) is not built yet.

>>> from dexplan.manip import StateSpace, hinf_norm
>>> import numpy as np
>>> g = StateSpace(np.array([[-1.0]]), np.array([[1.0]]), np.array([[1.0]]), np.array([[0.0]]))
>>> round(hinf_norm(g)[0], 9)
1.0
"""

from dexplan._dexplan import gait_step
from dexplan.lti import ControlError, StateSpace, c2d, care, hinf_norm, hinfsyn, lqr, rmc_synth

__all__ = ["ControlError", "StateSpace", "c2d", "care", "hinf_norm", "hinfsyn", "gait_step", "lqr", "rmc_synth"]
