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



def test_plan_result_is_a_sequence_with_valid_and_best(cylinder_cloud):
    result = dexplan.plan(cylinder_cloud, "parallel-curved", samples=12, seed=1, quality=True)
    dicts = [g.to_dict() for g in result.grasps]
    assert [g.to_dict() for g in result] == dicts
    assert result[0].to_dict() == dicts[0] and result[-1].to_dict() == dicts[-1]
    assert result[-12].to_dict() == dicts[0]
    with pytest.raises(IndexError):
        result[12]
    with pytest.raises(IndexError):
        result[-13]
    with pytest.raises(TypeError):
        result["best"]
    # Slices are lists of grasps, with Python's slice semantics.
    assert isinstance(result[1:4], list)
    assert [g.to_dict() for g in result[1:4]] == dicts[1:4]
    assert [g.to_dict() for g in result[::-3]] == dicts[::-3]
    assert result[20:] == []
    valid = result.valid
    assert valid and all(g.valid for g in valid)
    assert [g.to_dict() for g in valid] == [d for g, d in zip(result, dicts) if g.valid]
    assert [g.to_dict() for g in result.best(3)] == [g.to_dict() for g in valid[:3]]
    assert result.best().__len__() == 1 and len(result.best(100)) == len(valid)
    by_eps = result.best(len(valid), by="epsilon")
    eps = [g.quality["epsilon"] for g in by_eps]
    assert eps == sorted(eps, reverse=True)
    with pytest.raises(dexplan.InvalidInputError, match="quality=True"):
        dexplan.plan(cylinder_cloud, "parallel-curved", samples=4, seed=1).best(by="q_gsp")
    with pytest.raises(dexplan.InvalidInputError, match="expected"):
        result.best(by="width")
    errors = [g.fitting_error for g in result.best(len(valid), by="fitting_error")]
    assert errors == sorted(errors)


def test_plan_orders_grasps_physically_by_default_and_by_fit_on_request(cylinder_cloud):
    ranked = dexplan.plan(cylinder_cloud, "parallel-curved", samples=12, seed=1)
    by_fit = dexplan.plan(cylinder_cloud, "parallel-curved", samples=12, seed=1, order="fit")
    scores = [g.ranking["score"] for g in ranked.valid]
    assert scores and scores == sorted(scores, reverse=True)
    assert set(ranked.valid[0].ranking) == {"gravity", "epsilon", "com_offset", "score"}
    assert all(g.ranking is None for g in by_fit)
    errors = [g.fitting_error for g in by_fit.valid]
    assert errors == sorted(errors)
    # The same grasps, only reordered; the order agrees with rank_grasps on the fit-ordered plan.
    key = lambda g: (tuple(g.q), g.width, g.fitting_error)
    assert sorted(map(key, ranked.valid)) == sorted(map(key, by_fit.valid))
    again = [g for g, q in dexplan.rank_grasps(by_fit, cylinder_cloud) if q is not None]
    assert list(map(key, again)) == list(map(key, ranked.valid))
    # Gravity along -x ranks for a cloud whose "down" is -x.
    sideways = dexplan.plan(cylinder_cloud, "parallel-curved", samples=12, seed=1, gravity=(-9.81, 0.0, 0.0))
    assert sorted(map(key, sideways.valid)) == sorted(map(key, by_fit.valid))
    with pytest.raises(dexplan.InvalidInputError, match="order"):
        dexplan.plan(cylinder_cloud, "parallel-curved", samples=4, order="best")
    with pytest.raises(dexplan.InvalidInputError, match="gravity"):
        dexplan.plan(cylinder_cloud, "parallel-curved", samples=4, gravity=(0.0, float("nan"), 1.0))


def test_view_html_writes_one_self_contained_page(cylinder_cloud, tmp_path):
    import json
    import re

    result = dexplan.plan(cylinder_cloud, "parallel-curved", samples=6, seed=1)
    lift = dexplan.lift_test("parallel-curved", result[0], cylinder_cloud)
    path = tmp_path / "view.html"
    html = dexplan.view_html(cylinder_cloud, "parallel-curved", result, path, lift=[lift], max_points=500)
    assert path.read_text() == html
    assert "https://" not in html and "http://" not in html
    data = json.loads(re.search(r'id="dexplan-data">(.*?)</script>', html, re.S).group(1))
    assert len(data["grasps"]) == 6 and len(data["cloud"]) == 3 * 500
    assert data["grasps"][0]["lift"]["outcome"] == lift.outcome
    assert all(g["lift"] is None for g in data["grasps"][1:])
    assert data["grasps"][0]["width"] == result[0].width
    # A list of grasps works too; no overwrite without force.
    html2 = dexplan.view_html(cylinder_cloud, dexplan.Hand("parallel-curved"), result.valid[:2])
    assert len(json.loads(re.search(r'id="dexplan-data">(.*?)</script>', html2, re.S).group(1))["grasps"]) == 2
    with pytest.raises(dexplan.FileError, match="force"):
        dexplan.view_html(cylinder_cloud, "parallel-curved", result, path)
    dexplan.view_html(cylinder_cloud, "parallel-curved", result, path, force=True)
    with pytest.raises(dexplan.InvalidInputError, match="entries"):
        dexplan.view_html(cylinder_cloud, "parallel-curved", result[:1], lift=[lift, lift])
    with pytest.raises(dexplan.InvalidInputError, match="DOFs"):
        dexplan.view_html(cylinder_cloud, "barrett-bh8-282", result)
