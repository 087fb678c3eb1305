"""Seeded irregular objects and the physical ranking of grasps through the Python API."""

import numpy as np
import pytest

import dexplan


def test_random_objects_are_deterministic_closed_and_at_grasping_scale():
    a = dexplan.random_object(10003)
    b = dexplan.make_object("random", seed=10003)
    assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.triangles, b.triangles)
    c = dexplan.random_object(10004)
    assert len(c.vertices) != len(a.vertices)
    for seed in range(7):
        m = dexplan.random_object(seed)
        extent = m.vertices.max(axis=0) - m.vertices.min(axis=0)
        assert 0.02 - 1e-9 <= extent.max() <= 0.15 + 1e-9
    sized = dexplan.random_object(3, size=0.05)
    extent = sized.vertices.max(axis=0) - sized.vertices.min(axis=0)
    assert abs(extent.max() - 0.05) < 1e-12
    with pytest.raises(dexplan.InvalidInputError):
        dexplan.random_object(3, size=5.0)


def test_centre_of_mass_of_a_shifted_box_is_its_centre():
    box = dexplan.make_object("box", x=0.1, y=0.04, z=0.02)
    cloud = box.sample(4000, seed=1)
    shifted = dexplan.PointCloud(cloud.points + np.array([0.2, -0.1, 0.05]), cloud.normals)
    c = dexplan.centre_of_mass(shifted)
    assert c.shape == (3,) and np.linalg.norm(c - [0.2, -0.1, 0.05]) < 2e-3


def test_rank_grasps_orders_valid_grasps_by_score():
    cloud = dexplan.make_object("cylinder", radius=0.01, height=0.06).sample(1500, seed=2)
    result = dexplan.plan(cloud, "parallel-curved", samples=24, seed=1)
    ranked = dexplan.rank_grasps(result, cloud)
    assert len(ranked) == len(result)
    valid = [(g, q) for g, q in ranked if g.valid]
    assert valid and all(q is not None for _, q in valid)
    assert all(q is None for g, q in ranked if not g.valid)
    scores = [q["score"] for _, q in valid]
    assert scores == sorted(scores, reverse=True)
    # A cylinder grasped across its axis: the best grasp balances a good share of mu = 0.5
    # of the weight per unit grip force, and its contacts straddle the centre of mass across
    # gravity (an offset along the vertical axis makes no torque against gravity: the best one
    # measured sits 2.4 cm below the centre of the 6 cm cylinder, 1.9 mm off its axis).
    best_grasp, best = valid[0]
    assert best["gravity"] > 0.2 and best["com_offset"] < 0.03
    centroid = np.concatenate([np.asarray(c) for c in best_grasp.contacts]).mean(axis=0)
    com = dexplan.centre_of_mass(cloud)
    assert np.linalg.norm((centroid - com)[:2]) < 3e-3, (centroid, com)
    assert [g.valid for g, _ in ranked] == sorted([g.valid for g, _ in ranked], reverse=True)
    # Same result from a list of grasps, whatever their order.
    again = dexplan.rank_grasps(list(reversed(result.grasps)), cloud)
    assert [q["score"] for g, q in again if g.valid] == scores
    with pytest.raises(dexplan.InvalidInputError):
        dexplan.rank_grasps(result, cloud, mu=-1.0)
    with pytest.raises(dexplan.InvalidInputError):
        dexplan.rank_grasps([1, 2], cloud)
