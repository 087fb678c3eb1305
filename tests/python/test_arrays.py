"""numpy round trips, dtype and shape validation, pickling."""

import pickle

import numpy as np
import pytest

import dexplan


def test_points_round_trip_exactly(rng):
    pts = rng.normal(size=(500, 3))
    nrm = rng.normal(size=(500, 3))
    cloud = dexplan.PointCloud(pts, nrm)
    assert cloud.points.dtype == np.float64 and cloud.points.shape == (500, 3)
    np.testing.assert_array_equal(cloud.points, pts)
    np.testing.assert_allclose(np.linalg.norm(cloud.normals, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(cloud.normals, nrm / np.linalg.norm(nrm, axis=1, keepdims=True), atol=1e-12)
    assert len(cloud) == 500 and cloud.has_normals


def test_float32_int_and_non_contiguous_inputs_are_cast(rng):
    pts = rng.normal(size=(10, 6))
    view = pts[:, ::2]  # non-contiguous
    assert not view.flags["C_CONTIGUOUS"]
    np.testing.assert_array_equal(dexplan.PointCloud(view).points, view)
    f32 = pts[:, :3].astype(np.float32)
    np.testing.assert_array_equal(dexplan.PointCloud(f32).points, f32.astype(np.float64))
    ints = np.arange(12).reshape(4, 3)
    np.testing.assert_array_equal(dexplan.PointCloud(ints).points, ints.astype(np.float64))
    assert len(dexplan.PointCloud([[0, 0, 0], [1, 2, 3]])) == 2


@pytest.mark.parametrize(
    "bad, message",
    [
        (np.zeros((3, 2)), "shape"),
        (np.zeros(3), "shape"),
        (np.zeros((2, 3, 1)), "shape"),
        (np.array([[np.nan, 0.0, 0.0]]), "non-finite"),
        (np.array([[np.inf, 0.0, 0.0]]), "non-finite"),
        (np.zeros((2, 3), dtype=complex), "float64"),
        ([["a", "b", "c"]], "float64"),
    ],
)
def test_bad_arrays_raise_invalid_input(bad, message):
    with pytest.raises(dexplan.InvalidInputError, match=message):
        dexplan.PointCloud(bad)


def test_normals_must_match_and_be_nonzero():
    with pytest.raises(dexplan.InvalidInputError, match="normals"):
        dexplan.PointCloud(np.zeros((3, 3)), np.ones((2, 3)))
    with pytest.raises(dexplan.InvalidInputError, match="zero"):
        dexplan.PointCloud(np.zeros((1, 3)), np.zeros((1, 3)))


def test_exception_hierarchy():
    for name in ["InvalidInputError", "FileError", "ParseError", "UnsupportedFormatError", "ModelError", "InternalError"]:
        assert issubclass(getattr(dexplan, name), dexplan.DexplanError)
    assert issubclass(dexplan.DexplanError, Exception)


def test_pickle_round_trips(sphere_cloud, mug):
    assert pickle.loads(pickle.dumps(sphere_cloud)) == sphere_cloud
    assert pickle.loads(pickle.dumps(mug)) == mug
    bare = dexplan.PointCloud(sphere_cloud.points)
    again = pickle.loads(pickle.dumps(bare))
    assert again == bare and not again.has_normals


def test_mesh_arrays_and_validation(mug):
    assert mug.vertices.shape[1] == 3 and mug.triangles.dtype == np.int64
    assert mug.volume > 0 and mug.area > 0
    rebuilt = dexplan.Mesh(mug.vertices, mug.triangles)
    assert rebuilt == mug
    with pytest.raises(dexplan.InvalidInputError, match="vertex"):
        dexplan.Mesh(np.zeros((3, 3)), np.array([[0, 1, 5]]))
    with pytest.raises(dexplan.InvalidInputError):
        dexplan.Mesh(np.zeros((3, 3)), np.array([[0, 1, -1]]))


def test_transformed_applies_rigid_motion(sphere_cloud):
    t = np.eye(4)
    t[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    t[:3, 3] = [0.1, 0.2, 0.3]
    moved = sphere_cloud.transformed(t)
    np.testing.assert_allclose(moved.points, sphere_cloud.points @ t[:3, :3].T + t[:3, 3], atol=1e-12)
    np.testing.assert_allclose(moved.normals, sphere_cloud.normals @ t[:3, :3].T, atol=1e-12)
    shear = np.eye(4)
    shear[0, 1] = 0.5
    with pytest.raises(dexplan.InvalidInputError, match="rigid"):
        sphere_cloud.transformed(shear)
