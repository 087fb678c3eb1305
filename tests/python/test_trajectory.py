"""Grasp trajectory optimisation (thesis ch. 6) through the Python API: dexplan.trajectory."""

import json
import pickle

import numpy as np
import pytest

import dexplan


HAND = "parallel-jaw"


@pytest.fixture(scope="module")
def box():
    return dexplan.make_object("cylinder", radius=0.02, height=0.1).sample(2500, seed=3)


@pytest.fixture(scope="module")
def grasps(box):
    return dexplan.plan(box, HAND, samples=12, seed=1)


def test_trajectories_start_at_the_pregrasp_and_end_at_the_grasp(box, grasps):
    ts = dexplan.trajectory(box, HAND, grasps)
    assert len(ts) == len(grasps.valid) > 0
    for t in ts:
        g = grasps.grasps[t["grasp"]]
        palm, q = t["palm"], t["q"]
        n = len(g.q)
        assert palm.shape == (30, 4, 4) and q.shape == (30, n) and t["naive_q"].shape == (30, n)
        np.testing.assert_allclose(palm[-1], g.palm, atol=1e-12)
        np.testing.assert_allclose(q[-1], g.q, atol=1e-12)
        # Lifted back by `lift` along the approach axis (plus a rise above the ground).
        back = np.linalg.norm(g.palm[:3, 3] - palm[0, :3, 3])
        assert t["lift"] - t["rise"] - 1e-9 <= back <= t["lift"] + t["rise"] + 1e-9 and t["lift"] > 0.02
        # Prismatic jaws: steps of centimetres at most (0.4 rad times the finger length).
        assert np.all(np.abs(np.diff(q, axis=0)) <= 0.1)
        assert t["collision_free"] == (t["penetration"][:-1].max() <= 1e-3)
    assert any(t["collision_free"] for t in ts)
    back = pickle.loads(pickle.dumps(ts))
    np.testing.assert_array_equal(back[0]["q"], ts[0]["q"])


def test_trajectory_reads_grasp_files_and_is_deterministic(box, grasps, tmp_path):
    path = tmp_path / "g.json"
    path.write_text(json.dumps(grasps.to_dict()))
    a = dexplan.trajectory(box, dexplan.Hand(HAND), str(path), top=4, samples=20)
    b = dexplan.trajectory(box, HAND, grasps, top=4, samples=20)
    assert [t["grasp"] for t in a] == [t["grasp"] for t in b]
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x["q"], y["q"])
        assert x["q"].shape[0] == 20


def test_trajectory_bad_inputs_raise_dexplan_errors(box, grasps, tmp_path):
    with pytest.raises(dexplan.InvalidInputError, match=HAND):
        dexplan.trajectory(box, "barrett-8dof", grasps)
    with pytest.raises(dexplan.InvalidInputError, match="unknown setting"):
        dexplan.trajectory(box, HAND, grasps, d_save=0.01)
    with pytest.raises(dexplan.InvalidInputError, match="d_safe"):
        dexplan.trajectory(box, HAND, grasps, d_safe=1.0)
    with pytest.raises(dexplan.FileError):
        dexplan.trajectory(box, HAND, str(tmp_path / "missing.json"))
    bad = grasps.to_dict()
    bad["grasps"][0]["palm"]["translation"] = [None, 0.0, 0.0]
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(bad))
    with pytest.raises(dexplan.DexplanError, match="bad.json"):
        dexplan.trajectory(box, HAND, str(path))
