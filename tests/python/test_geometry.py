"""File I/O, processing, clustering, objects and scans through the Python API."""

import numpy as np
import pytest

import dexplan


@pytest.mark.parametrize("ext", ["ply", "pcd", "xyz", "csv"])
def test_cloud_file_round_trip(tmp_path, sphere_cloud, ext):
    path = tmp_path / f"cloud.{ext}"
    dexplan.write_cloud(path, sphere_cloud)
    back = dexplan.read_cloud(path)
    assert len(back) == len(sphere_cloud)
    np.testing.assert_allclose(back.points, sphere_cloud.points, atol=1e-9)
    assert back.has_normals


@pytest.mark.parametrize("ext", ["obj", "stl", "ply"])
def test_mesh_file_round_trip(tmp_path, mug, ext):
    path = tmp_path / f"mug.{ext}"
    dexplan.write_mesh(str(path), mug)
    back = dexplan.read_mesh(path)
    assert back.triangles.shape == mug.triangles.shape
    assert back.volume == pytest.approx(mug.volume, rel=1e-5)


def test_file_errors_name_the_file(tmp_path):
    bad = tmp_path / "broken.ply"
    bad.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n")
    with pytest.raises(dexplan.ParseError, match="broken.ply"):
        dexplan.read_cloud(bad)
    with pytest.raises(dexplan.FileError, match="missing.ply"):
        dexplan.read_cloud(tmp_path / "missing.ply")
    with pytest.raises(dexplan.DexplanError, match="cloud.foo"):
        dexplan.read_cloud(tmp_path / "cloud.foo")


def test_normals_point_outward_on_a_sphere(sphere_cloud):
    bare = dexplan.PointCloud(sphere_cloud.points)
    est = dexplan.estimate_normals(bare, k=12, orient="outward")
    radial = est.points / np.linalg.norm(est.points, axis=1, keepdims=True)
    assert np.mean(np.sum(est.normals * radial, axis=1) > 0.9) > 0.98
    toward = dexplan.estimate_normals(bare, k=12, viewpoint=(0.0, 0.0, 0.0))
    assert np.all(np.sum(toward.normals * radial, axis=1) < 0)
    with pytest.raises(dexplan.InvalidInputError):
        dexplan.estimate_normals(bare, k=0)


def test_downsample_outliers_and_clusters(rng):
    a = rng.normal(scale=0.01, size=(400, 3))
    b = rng.normal(scale=0.01, size=(400, 3)) + [0.5, 0, 0]
    cloud = dexplan.PointCloud(np.vstack([a, b, [[5.0, 5.0, 5.0]]]))
    down = dexplan.voxel_downsample(cloud, 0.01)
    assert 0 < len(down) < len(cloud)
    clean, kept = dexplan.remove_outliers(cloud, k=10, std_ratio=2.0)
    assert 800 not in kept and len(clean) == len(kept)
    centres, labels = dexplan.kmeans(dexplan.PointCloud(np.vstack([a, b])), 2, seed=3)
    assert centres.shape == (2, 3) and len(set(labels[:400])) == 1 and labels[0] != labels[400]
    db = dexplan.dbscan(cloud, eps=0.02, min_points=5)
    assert db[800] == -1 and db[0] != db[400] and db[0] >= 0


def test_plane_segmentation_finds_the_table(rng):
    table = np.column_stack([rng.uniform(-0.2, 0.2, 2000), rng.uniform(-0.2, 0.2, 2000), np.zeros(2000)])
    obj = rng.normal(scale=0.02, size=(300, 3)) + [0, 0, 0.1]
    seg = dexplan.segment_plane(dexplan.PointCloud(np.vstack([table, obj])), distance=0.003, seed=2)
    assert abs(abs(seg["normal"][2]) - 1.0) < 1e-6
    assert len(seg["inliers"]) >= 2000 and len(seg["rest"]) <= 300


def test_objects_and_scan(mug):
    assert "mug" in dexplan.object_names()
    with pytest.raises(dexplan.InvalidInputError, match="valid"):
        dexplan.make_object("blob")
    with pytest.raises(dexplan.InvalidInputError):
        dexplan.make_object("sphere", radius=-1.0)
    cloud = dexplan.scan(mug, eye=(0.4, 0.0, 0.3), target=(0.0, 0.0, 0.05), width=160, height=120, seed=4)
    assert len(cloud) > 100 and cloud.has_normals
    again = dexplan.scan(mug, eye=(0.4, 0.0, 0.3), target=(0.0, 0.0, 0.05), width=160, height=120, seed=4)
    assert again == cloud
    to_eye = np.array([0.4, 0.0, 0.3]) - cloud.points
    assert np.all(np.sum(cloud.normals * to_eye, axis=1) > 0)
