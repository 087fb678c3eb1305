"""dexplan.manip.gait_step: one ch. 9 finger-gait planner step on the four-finger hand."""

import math

import numpy as np
import pytest

from dexplan import InvalidInputError
from dexplan.manip import gait_step


def cylinder_state():
    """Three contacts on one side of a 30 mm cylinder, one opposite (finger 4, joints near limits)."""
    angles = np.array([0.0, 0.6, -0.6, math.pi])
    z = np.array([0.0, 0.01, -0.01, 0.0]) + 0.1
    points = np.column_stack([0.03 * np.cos(angles), 0.03 * np.sin(angles), z])
    normals = np.column_stack([-np.cos(angles), -np.sin(angles), np.zeros(4)])
    q = [0.6, 0.0, 1.0] * 3 + [2.3, 0.75, 2.9]
    return q, points, normals


def test_the_free_finger_keeps_force_closure_and_its_velocity_is_tangent():
    q, points, normals = cylinder_state()
    r = gait_step("four-finger-12dof", q, points, normals, forces=[2.0] * 4)
    assert r["fingers"][3]["remaining_force_closure"] is False
    k = r["free_finger"]
    assert k is not None and k != 3
    assert r["fingers"][k]["remaining_force_closure"] is True
    assert r["free_dofs"] == [3 * k, 3 * k + 1, 3 * k + 2]
    qdot = r["qdot_des"]
    assert isinstance(qdot, np.ndarray) and qdot.shape == (3,)
    # First step of a gait: |qdot - 0| <= sigma (0.002 rad/s).
    assert np.all(np.abs(qdot) <= 0.002 + 1e-12)
    torque = r["torque"]
    assert torque.shape == (12,)
    held = [d for d in range(12) if d not in r["free_dofs"]]
    assert np.all(torque[held] == 0.0)
    assert math.isclose(r["quality"], 0.99 * r["q_o"] + 0.01 * r["q_h"], rel_tol=1e-12)


def test_a_finger_off_the_object_continues_its_gait():
    q, points, normals = cylinder_state()
    r = gait_step("four-finger-12dof", q, points, normals, in_contact=[True, True, False, True])
    assert r["free_finger"] == 2
    assert r["fingers"][2]["in_contact"] is False


def test_bad_input_raises_invalid_input():
    q, points, normals = cylinder_state()
    with pytest.raises(InvalidInputError):
        gait_step("four-finger-12dof", q[:5], points, normals)
    with pytest.raises(InvalidInputError):
        gait_step("four-finger-12dof", q, points, normals[:3])
    with pytest.raises(InvalidInputError):
        gait_step("four-finger-12dof", q, points, np.zeros((4, 3)))


def test_gait_run_returns_numpy_series_and_never_releases_unsafely():
    from dexplan.manip import gait

    r = gait(target=10.0)
    n = r["time"].shape[0]
    assert n > 10 and np.all(np.diff(r["time"]) > 0)
    for key in ["rotation", "reference_rotation", "position_error", "orientation_error", "quality", "free_finger"]:
        assert r[key].shape == (n,), key
    assert r["gaits"] and r["unsafe_releases"] == 0 and not r["grasp_lost"]
    assert r["max_rotation"] > np.radians(8.0)
    off = gait(target=5.0, gaits=False)
    assert np.isnan(off["quality"]).all() and (off["free_finger"] == -1).all()


def test_gait_run_rejects_bad_arguments():
    from dexplan import InvalidInputError
    from dexplan.manip import gait

    for kwargs in [{"scenario": "flip-box"}, {"target": 0.0}, {"rate": float("nan")}]:
        with pytest.raises(InvalidInputError):
            gait(**kwargs)
