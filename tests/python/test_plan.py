"""Grasp planning through the Python API: plan, results, pickling, GIL release."""

import pickle

import numpy as np
import pytest

import dexplan


@pytest.fixture(scope="module")
def cylinder_cloud():
    return dexplan.make_object("cylinder", radius=0.01, height=0.06).sample(1500, seed=2)


def test_plan_finds_valid_grasps_ranked_first(cylinder_cloud):
    result = dexplan.plan(cylinder_cloud, "parallel-curved", samples=24, seed=1)
    assert len(result) == 24
    stats = result.stats
    assert stats["samples"] == 24 and 0 < stats["collision_free"] <= 24
    best = result.grasps[0]
    assert best.valid and not best.collision
    assert 0.01 <= best.width <= 0.03 and abs(best.width - 0.02) < 0.004
    assert best.palm.shape == (4, 4) and len(best.q) == 1
    assert all(c.shape[1] == 3 and len(c) >= 3 for c in best.contacts)
    flags = [g.valid for g in result.grasps]
    assert flags == sorted(flags, reverse=True)
    doc = result.to_dict()
    assert doc["schema"] == "dexplan.grasps/1" and len(doc["grasps"]) == 24
    assert best.to_dict() == doc["grasps"][0]


def test_plan_is_deterministic_and_accepts_raw_arrays(cylinder_cloud):
    a = dexplan.plan(cylinder_cloud, dexplan.Hand("parallel-curved"), samples=12, seed=5)
    b = dexplan.plan(cylinder_cloud, "parallel-curved", samples=12, seed=5)
    assert a.to_dict() == b.to_dict()
    raw = dexplan.plan(cylinder_cloud.points, "parallel-curved", samples=6, seed=5)
    assert len(raw) == 6


def test_plan_with_quality_stores_what_evaluate_grasps_reports(cylinder_cloud):
    result = dexplan.plan(cylinder_cloud, "parallel-curved", samples=12, seed=1, quality=True)
    evaluated = dexplan.evaluate_grasps("parallel-curved", result, cylinder_cloud)
    assert any(g.valid for g in result.grasps)
    for g, e in zip(result.grasps, evaluated):
        if not g.valid:
            assert g.quality is None
            continue
        q = g.quality
        assert set(q) == {"contacts", "epsilon", "volume", "force_closure", "force_closure_exact",
                          "q_vol", "isotropy", "q_gsp"}
        for key in q:
            assert q[key] == e[key], key
        assert g.to_dict()["quality"]["epsilon"] == q["epsilon"]
    # Without the option nothing is evaluated.
    plain = dexplan.plan(cylinder_cloud, "parallel-curved", samples=12, seed=1)
    assert all(g.quality is None for g in plain.grasps)


def test_results_pickle(cylinder_cloud):
    result = dexplan.plan(cylinder_cloud, "parallel-curved", samples=6, seed=3)
    again = pickle.loads(pickle.dumps(result))
    assert again.to_dict() == result.to_dict() and again.stats == result.stats
    g = pickle.loads(pickle.dumps(result.grasps[0]))
    np.testing.assert_array_equal(g.palm, result.grasps[0].palm)


def test_plan_errors(cylinder_cloud):
    with pytest.raises(dexplan.InvalidInputError, match="method"):
        dexplan.plan(cylinder_cloud, "parallel-curved", method="magic")
    with pytest.raises(dexplan.InvalidInputError, match="unknown setting"):
        dexplan.plan(cylinder_cloud, "parallel-curved", sample=3)
    with pytest.raises(dexplan.DexplanError):
        dexplan.plan(cylinder_cloud, "barrett-bh8-282")
    with pytest.raises(dexplan.InvalidInputError):
        dexplan.plan(np.zeros((5, 2)), "parallel-curved")


def test_plan_releases_the_gil(cylinder_cloud, assert_releases_gil):
    result = assert_releases_gil(
        lambda: dexplan.plan(cylinder_cloud, "parallel-curved", samples=240, seed=9, batch_size=1)
    )
    assert len(result) == 240


