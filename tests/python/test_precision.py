"""PPO-JPO precision grasps (thesis ch. 5) through the Python API: same PlanResult as ISF."""

import pickle

import numpy as np
import pytest

import dexplan


@pytest.fixture(scope="module")
def box_on_ground():
    cloud = dexplan.make_object("box", x=0.05, y=0.05, z=0.1).sample(2000, seed=3)
    pts = cloud.points.copy()
    pts[:, 2] -= pts[:, 2].min()
    return dexplan.PointCloud(pts, cloud.normals)


def test_precision_plan_respects_limits_and_is_deterministic(box_on_ground):
    result = dexplan.plan(box_on_ground, "barrett-bh8-282", method="precision", samples=10, seed=1)
    assert isinstance(result, dexplan.PlanResult) and len(result) == 10
    assert result.stats["samples"] == 10
    hand = dexplan.Hand("barrett-bh8-282")
    lower, upper = np.array(hand.limits[0]), np.array(hand.limits[1])
    for g in result:
        assert len(g.q) == 4
        assert np.all(np.array(g.q) >= lower) and np.all(np.array(g.q) <= upper)
    # Same seed, same result; results pickle.
    again = dexplan.plan(box_on_ground, "barrett-bh8-282", method="precision", samples=10, seed=1)
    assert [g.q for g in again] == [g.q for g in result]
    back = pickle.loads(pickle.dumps(result))
    assert back.to_dict() == result.to_dict()


@pytest.mark.xfail(strict=True, reason="not yet: PPO-JPO plans no valid Barrett grasp of a box (issue 16)")
def test_precision_plan_returns_valid_barrett_grasps(box_on_ground):
    result = dexplan.plan(box_on_ground, "barrett-bh8-282", method="precision", samples=10, seed=1)
    assert 3 <= result.stats["collision_free"] <= 10
    best = result[0]
    assert best.valid and not best.collision
    # Every fingertip touches: three contact patches with points on the object.
    assert len(best.contacts) == 3 and all(len(c) >= 3 for c in best.contacts)


def test_precision_rejects_grippers_and_unknown_settings(box_on_ground):
    with pytest.raises(dexplan.InvalidInputError, match="multi-fingered"):
        dexplan.plan(box_on_ground, "parallel-curved", method="precision")
    with pytest.raises(dexplan.InvalidInputError, match="unknown setting"):
        dexplan.plan(box_on_ground, "barrett-bh8-282", method="precision", alpha=1.0)
    with pytest.raises(dexplan.InvalidInputError, match="available: isf, precision"):
        dexplan.plan(box_on_ground, "barrett-bh8-282", method="bogus")
