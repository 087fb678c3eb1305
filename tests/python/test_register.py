"""Rigid point-to-plane ICP through the Python API (dexplan.register)."""


import numpy as np
import pytest

import dexplan


def _rigid(angle: float, axis, translation) -> np.ndarray:
    """A 4x4 rigid transform (Rodrigues)."""
    k = np.asarray(axis, dtype=float)
    k /= np.linalg.norm(k)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    m = np.eye(4)
    m[:3, :3] = np.eye(3) + np.sin(angle) * kx + (1 - np.cos(angle)) * kx @ kx
    m[:3, 3] = translation
    return m


@pytest.fixture(scope="module")
def mug_cloud() -> dexplan.PointCloud:
    # An asymmetric object (the handle fixes the rotation about the axis).
    return dexplan.make_object("mug").sample(3000, seed=3)


def test_register_recovers_a_known_rigid_transform(mug_cloud):
    truth = _rigid(0.08, [0.3, -0.5, 1.0], [0.006, -0.004, 0.003])
    # source = truth^-1 * target, so target_from_source = truth.
    source = mug_cloud.transformed(np.linalg.inv(truth))
    res = dexplan.register(source, mug_cloud)
    assert set(res) == {"transform", "rmse", "pairs", "iterations", "converged"}
    assert res["transform"].shape == (4, 4)
    assert res["converged"] and 1 <= res["iterations"] < 100
    assert res["rmse"] < 1e-6
    assert res["pairs"] > 2500
    np.testing.assert_allclose(res["transform"], truth, atol=1e-5)


def test_register_accepts_arrays_and_an_initial_guess(mug_cloud):
    truth = _rigid(0.3, [0.0, 0.0, 1.0], [0.01, 0.0, 0.0])
    pts = mug_cloud.points
    source = (pts - truth[:3, 3]) @ truth[:3, :3]  # truth^-1 applied to rows
    # A raw target array gets estimated normals; the initial guess is close to the truth.
    guess = _rigid(0.27, [0.0, 0.0, 1.0], [0.009, 0.001, 0.0])
    res = dexplan.register(source, pts, init=guess, max_distance=0.02)
    assert res["converged"]
    np.testing.assert_allclose(res["transform"], truth, atol=1e-4)


def test_register_iteration_cap_reports_not_converged(mug_cloud):
    truth = _rigid(0.08, [0.3, -0.5, 1.0], [0.006, -0.004, 0.003])
    source = mug_cloud.transformed(np.linalg.inv(truth))
    res = dexplan.register(source, mug_cloud, max_iterations=1)
    assert res["iterations"] == 1 and not res["converged"]


@pytest.mark.parametrize(
    "source, target, kwargs, message",
    [
        (np.array([[0.0, 0.0, np.nan]] * 4), np.zeros((4, 3)), {}, "non-finite"),
        (np.zeros((0, 3)), np.random.default_rng(1).random((50, 3)), {}, "at least 3 points"),
        (np.random.default_rng(1).random((50, 3)), np.zeros((2, 3)), {}, "at least 3 points"),
        (np.zeros((5, 2)), np.zeros((5, 3)), {}, "shape"),
        (None, None, {"max_distance": -1.0}, "max_distance"),
        (None, None, {"max_iterations": 0}, "max_iterations"),
        (None, None, {"init": np.eye(3)}, "init"),
    ],
)
def test_register_bad_input_raises_invalid_input(mug_cloud, source, target, kwargs, message):
    source = mug_cloud if source is None else source
    target = mug_cloud if target is None else target
    with pytest.raises(dexplan.InvalidInputError, match=message) as info:
        dexplan.register(source, target, **kwargs)
    assert isinstance(info.value, dexplan.DexplanError)


def test_register_of_disjoint_clouds_is_an_error(mug_cloud):
    far = mug_cloud.transformed(_rigid(0.0, [0, 0, 1], [10.0, 0.0, 0.0]))
    with pytest.raises(dexplan.InvalidInputError, match="no correspondences"):
        dexplan.register(far, mug_cloud, max_distance=0.01)


def test_register_releases_the_gil(assert_releases_gil):
    big = dexplan.make_object("mug").sample(20000, seed=4)
    truth = _rigid(0.05, [1.0, 0.0, 0.0], [0.004, 0.0, 0.0])
    source = big.transformed(np.linalg.inv(truth))
    res = assert_releases_gil(lambda: dexplan.register(source, big, tolerance=0.0, max_iterations=150))
    assert res["iterations"] == 150
