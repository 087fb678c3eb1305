"""MDISF power/precision grasps (thesis ch. 6) through the Python API: same PlanResult as ISF."""

import pickle

import numpy as np
import pytest

import dexplan


@pytest.fixture(scope="module")
def can_on_ground():
    cloud = dexplan.make_object("cylinder", radius=0.034, height=0.102).sample(2000, seed=3)
    pts = cloud.points.copy()
    pts[:, 2] -= pts[:, 2].min()
    return dexplan.PointCloud(pts, cloud.normals)


@pytest.mark.parametrize("mode", ["power", "precision"])
def test_mdisf_plan_reports_quality_respects_limits_and_is_deterministic(can_on_ground, mode):
    result = dexplan.plan(can_on_ground, "barrett-bh8-282", method="mdisf", mode=mode, samples=10, seed=1)
    assert isinstance(result, dexplan.PlanResult) and len(result) == 10
    hand = dexplan.Hand("barrett-bh8-282")
    lower, upper = np.array(hand.limits[0]), np.array(hand.limits[1])
    free = [g for g in result if not g.collision]
    for g in result:
        assert np.all(np.array(g.q) >= lower) and np.all(np.array(g.q) <= upper)
    # Collision-free grasps come first and carry force closure and Q_gsp.
    assert [g.collision for g in result] == sorted(g.collision for g in result)
    for g in free:
        q = g.quality
        assert q is not None and isinstance(q["force_closure"], bool) and np.isfinite(q["q_gsp"])
    doc = result.to_dict()
    if not any(g.quality and g.quality["force_closure"] for g in free):
        assert "no valid grasp" in doc["diagnosis"]
    again = dexplan.plan(can_on_ground, "barrett-bh8-282", method="mdisf", mode=mode, samples=10, seed=1)
    assert [g.q for g in again] == [g.q for g in result]
    back = pickle.loads(pickle.dumps(result))
    assert back.to_dict() == result.to_dict()


def test_mdisf_rejects_grippers_bad_modes_and_unknown_settings(can_on_ground):
    with pytest.raises(dexplan.InvalidInputError, match="multi-fingered"):
        dexplan.plan(can_on_ground, "parallel-curved", method="mdisf")
    with pytest.raises(dexplan.InvalidInputError, match="mode"):
        dexplan.plan(can_on_ground, "barrett-bh8-282", method="mdisf", mode="pinch")
    with pytest.raises(dexplan.InvalidInputError, match="unknown setting"):
        dexplan.plan(can_on_ground, "barrett-bh8-282", method="mdisf", beta=1.0)
