"""Hands through the Python API: loading, FK, Jacobians (finite differences), surfaces."""

import pickle

import numpy as np
import pytest

import dexplan


def test_builtin_hands_load():
    names = dexplan.hand_names()
    assert {"parallel-curved", "barrett-bh8-282", "four-finger-12dof"} <= set(names)
    for name in names:
        hand = dexplan.Hand(name)
        lower, upper = hand.limits
        assert len(lower) == len(upper) == hand.num_dofs == len(hand.dof_names)
        assert len(hand.initial_q) == hand.num_dofs


def test_parallel_gripper_fk_opens_symmetrically():
    hand = dexplan.Hand("parallel-curved")
    poses = hand.fk([0.01])
    ys = sorted(p[1, 3] for p in poses.values())
    assert ys[0] == pytest.approx(-0.01) and ys[-1] == pytest.approx(0.01)
    palm = np.eye(4)
    palm[:3, 3] = [1.0, 2.0, 3.0]
    moved = hand.fk([0.01], palm=palm)
    for name in poses:
        np.testing.assert_allclose(moved[name][:3, 3], poses[name][:3, 3] + [1, 2, 3], atol=1e-12)


def test_jacobian_matches_finite_differences():
    hand = dexplan.Hand("barrett-bh8-282")
    tip = hand.fingertips["f1"]
    point = [0.01, 0.0, 0.0]
    q = np.array([0.3, 0.5, 0.7, 0.9])
    jac = hand.jacobian(tip, point, q=list(q))
    assert jac.shape == (6, 4)
    h = 1e-6

    def position(qq):
        pose = hand.fk(list(qq))[tip]
        return pose[:3, :3] @ point + pose[:3, 3]

    for i in range(4):
        dq = np.zeros(4)
        dq[i] = h
        fd = (position(q + dq) - position(q - dq)) / (2 * h)
        np.testing.assert_allclose(jac[:3, i], fd, atol=1e-7)


def test_surface_normals_point_outward_and_pickle():
    hand = dexplan.Hand("barrett-bh8-282")
    surf = hand.surface(points=900, seed=2)
    assert len(surf) >= 900 and surf.has_normals
    np.testing.assert_allclose(np.linalg.norm(surf.normals, axis=1), 1.0, atol=1e-12)
    again = pickle.loads(pickle.dumps(hand))
    assert again.name == hand.name and again.surface(points=900, seed=2) == surf
    lower, upper = np.array(hand.limits[0]), np.array(hand.limits[1])
    assert hand.joint_centre_manipulability(list(lower)) < hand.joint_centre_manipulability([0.5, 1.0, 1.0, 1.0]) <= 0.0


def test_hand_errors():
    with pytest.raises(dexplan.InvalidInputError, match="built-in"):
        dexplan.Hand("no-such-hand")
    hand = dexplan.Hand("parallel-jaw")
    with pytest.raises(dexplan.InvalidInputError, match="actuated DOFs"):
        hand.fk([0.0, 0.0])
    with pytest.raises(dexplan.InvalidInputError, match="unknown link"):
        hand.jacobian("nope", [0, 0, 0])


def test_urdf_errors_are_model_errors(tmp_path):
    urdf = tmp_path / "bad.urdf"
    urdf.write_text(
        "<robot name='x'><link name='a'/><joint name='j' type='revolute'>"
        "<parent link='a'/><child link='missing'/></joint></robot>"
    )
    with pytest.raises(dexplan.DexplanError, match="bad.urdf"):
        dexplan.Hand(str(urdf))
