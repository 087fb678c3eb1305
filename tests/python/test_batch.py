"""dexplan.batch: the same dataset from every engine, per-object failures, resume, seeds."""

import json
import os
import pathlib
import sys

import numpy as np
import pytest

import dexplan
from dexplan import batch

pq = pytest.importorskip("pyarrow.parquet", reason="pyarrow is not installed")

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples"
HAND = "parallel-curved"
FAST = {"samples": 6}


def crash_on_777_points(cloud, hand, *, seed, quality, **settings):
    """A planner callable that kills its process on one particular object (a cloud of 777 points)."""
    if len(cloud) == 777:
        os._exit(3)
    return dexplan.plan(cloud, hand, seed=seed, quality=quality, **settings)


@pytest.fixture(scope="module")
def objects(tmp_path_factory):
    """A small batch of every kind of input, two of them broken."""
    d = tmp_path_factory.mktemp("objects")
    ball = d / "ball.ply"
    dexplan.write_cloud(ball, dexplan.make_object("sphere", radius=0.012).sample(600, seed=1))
    bar = dexplan.make_object("box", x=0.02, y=0.02, z=0.07)
    bar_mm = dexplan.Mesh(bar.vertices * 1000.0, bar.triangles)  # millimetres
    dexplan.write_mesh(d / "bar.obj", bar_mm)
    (d / "garbage.ply").write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1 2\nnot numbers\n")
    marker = dexplan.make_object("cylinder", radius=0.01, height=0.08).sample(700, seed=2)
    raw = dexplan.make_object("sphere", radius=0.011).sample(500, seed=3).points  # no normals
    return [
        str(ball),
        batch.BatchObject(d / "bar.obj", scale=0.001),
        ("marker", marker),
        ("missing", str(d / "missing.ply")),
        ("raw", raw),
        str(d / "garbage.ply"),
    ]


@pytest.fixture(scope="module")
def ray_session():
    """A local two-CPU Ray instance for this module's tests, shut down after them."""
    ray = pytest.importorskip("ray", reason="ray is not installed")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False)
    yield ray
    ray.shutdown()


@pytest.fixture(scope="module")
def inline(objects):
    return list(batch.iter_batch(objects, HAND, seed=5, backend="inline", **FAST))


def read_dataset(folder):
    folder = pathlib.Path(folder)
    docs = {p.name: p.read_text() for p in sorted((folder / "grasps").glob("*.json"))}
    return pq.read_table(folder / "grasps.parquet"), pq.read_table(folder / "objects.parquet"), docs


def test_results_come_in_input_order_with_per_object_failures(inline):
    assert [r.object_id for r in inline] == ["ball", "bar", "marker", "missing", "raw", "garbage"]
    assert [r.index for r in inline] == list(range(6))
    by_id = {r.object_id: r for r in inline}
    assert by_id["missing"].error.startswith("FileError while loading the object:"), by_id["missing"].error
    assert "missing.ply" in by_id["missing"].error
    assert by_id["garbage"].error.startswith("ParseError while loading the object:"), by_id["garbage"].error
    for name in ("ball", "bar", "marker", "raw"):
        r = by_id[name]
        assert r.ok, r.error
        assert len(r.rows) == 6 and r.valid_grasps > 0
        assert [row["grasp_index"] for row in r.rows] == list(range(6))
        doc = json.loads(r.grasps_json)
        assert doc["schema"] == "dexplan.grasps/1" and len(doc["grasps"]) == 6
        assert doc["object"] == (r.object_path or name)
    # The scaled millimetre mesh was planned in metres: grasp positions lie within the 2x2x7 cm bar.
    bar = np.array([row["position"] for row in by_id["bar"].rows if row["valid"]])
    assert np.all(np.abs(bar) < 0.1)
    assert by_id["bar"].object_scale == 0.001 and by_id["bar"].object_path.endswith("bar.obj")


def test_rows_match_the_plan_result_and_say_the_quaternion_order(inline):
    r = inline[0]
    grasps = r.plan.grasps
    for row, g in zip(r.rows, grasps):
        x, y, z, w = row["quaternion_xyzw"]
        rot = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ]
        )
        np.testing.assert_allclose(rot, g.palm[:3, :3], atol=1e-12)
        np.testing.assert_array_equal(row["position"], g.palm[:3, 3])
        assert row["joint_values"] == g.q and row["width"] == g.width and row["valid"] == g.valid
        assert row["fitting_error"] == g.fitting_error and row["collision"] == g.collision
        assert row["ferrari_canny_l1"] is None and row["lift_outcome"] is None


def test_seed_depends_on_the_object_id_not_its_position(objects, inline):
    assert batch.object_seed(5, "ball") == batch.object_seed(5, "ball") == inline[0].seed
    assert len({batch.object_seed(5, "ball"), batch.object_seed(6, "ball"), batch.object_seed(5, "bar")}) == 3
    # The same object alone, or after others, gets the same grasps.
    alone = list(batch.iter_batch([objects[2], objects[0]], HAND, seed=5, backend="inline", **FAST))
    assert alone[0].rows == inline[2].rows and alone[1].rows == inline[0].rows
    assert alone[0].grasps_json == inline[2].grasps_json
    other_seed = next(batch.iter_batch([objects[0]], HAND, seed=6, backend="inline", **FAST))
    assert other_seed.rows != inline[0].rows


def test_process_pool_returns_what_the_inline_run_returns(objects, inline):
    results = list(batch.iter_batch(objects, HAND, seed=5, backend="process", workers=2, **FAST))
    assert results == inline
    assert all(a.grasps_json == b.grasps_json for a, b in zip(results, inline))


def test_ray_backend_writes_the_same_dataset_as_the_process_pool(objects, inline, tmp_path, ray_session):
    procs = batch.run_batch(objects, HAND, tmp_path / "procs", seed=5, workers=2, **FAST)
    assert list(batch.iter_batch(objects, HAND, seed=5, backend="ray", **FAST)) == inline
    rays = batch.run_batch(objects, HAND, tmp_path / "ray", seed=5, backend="ray", **FAST)
    assert rays.failed == procs.failed and sorted(procs.failed) == ["garbage", "missing"]
    grasps_p, objects_p, docs_p = read_dataset(procs.out_dir)
    grasps_r, objects_r, docs_r = read_dataset(rays.out_dir)
    assert grasps_p.equals(grasps_r) and objects_p.equals(objects_r)
    assert docs_p == docs_r and sorted(docs_p) == ["ball.json", "bar.json", "marker.json", "raw.json"]
    assert grasps_p.num_rows == 24 and grasps_p.column_names == list(batch.GRASP_COLUMNS)
    assert grasps_p.to_pylist() == [row for r in inline for row in r.rows]


def test_dataset_tables(objects, inline, tmp_path):
    summary = batch.run_batch(objects, HAND, tmp_path / "out", seed=5, backend="inline", **FAST)
    grasps, objs, docs = read_dataset(summary.out_dir)
    assert objs.column_names == list(batch.OBJECT_COLUMNS)
    table = objs.to_pydict()
    assert table["object_id"] == ["ball", "bar", "marker", "missing", "raw", "garbage"]
    assert table["status"] == ["ok", "ok", "ok", "failed", "ok", "failed"]
    assert table["error"][3] == summary.failed["missing"] and table["error"][0] is None
    assert table["grasps"] == [6, 6, 6, 0, 6, 0]
    assert table["valid_grasps"] == [r.valid_grasps for r in inline]
    assert table["seed"] == [r.seed for r in inline]
    assert grasps.schema.field("quaternion_xyzw").type.list_size == 4
    for r in inline:
        if r.ok:
            assert docs[f"{r.object_id}.json"] == r.grasps_json


def test_resume_skips_complete_objects_and_redoes_half_written_and_failed_ones(objects, tmp_path):
    out = tmp_path / "out"
    first = batch.run_batch(objects, HAND, out, seed=5, workers=2, **FAST)
    assert first.planned == ["ball", "bar", "marker", "raw"] and first.skipped == []
    reference = read_dataset(out)
    marker_rows = out / "rows" / "marker.parquet"
    ball_rows = out / "rows" / "ball.parquet"
    stamp = ball_rows.stat().st_mtime_ns
    # A half-written part (a crash mid-write by some other tool), a stray temporary file, and the
    # missing object now present.
    marker_rows.write_bytes(marker_rows.read_bytes()[:100])
    (out / "rows" / ".raw.parquet.123.tmp").write_bytes(b"PAR1")
    missing = pathlib.Path(objects[3][1])
    dexplan.write_cloud(missing, dexplan.make_object("sphere", radius=0.013).sample(400, seed=4))
    lines: list[str] = []
    try:
        second = batch.run_batch(objects, HAND, out, seed=5, workers=2, progress=lines.append, **FAST)
    finally:
        missing.unlink()
    assert second.skipped == ["ball", "bar", "raw"]
    assert second.planned == ["marker", "missing"] and list(second.failed) == ["garbage"]
    assert ball_rows.stat().st_mtime_ns == stamp
    assert len(lines) == 6 and sum("skipped" in line for line in lines) == 3
    grasps, objs, docs = read_dataset(out)
    ref_grasps = reference[0].to_pylist()
    new_rows = grasps.to_pylist()
    assert [r for r in new_rows if r["object_id"] != "missing"] == ref_grasps
    assert sum(r["object_id"] == "missing" for r in new_rows) == 6
    assert docs["marker.json"] == reference[2]["marker.json"]
    assert objs.to_pydict()["status"] == ["ok", "ok", "ok", "ok", "ok", "failed"]


def test_resume_refuses_other_settings_and_an_existing_folder_without_resume(objects, tmp_path):
    out = tmp_path / "out"
    batch.run_batch(objects[:1], HAND, out, seed=5, backend="inline", **FAST)
    with pytest.raises(dexplan.InvalidInputError, match="other seed"):
        batch.run_batch(objects[:1], HAND, out, seed=6, backend="inline", **FAST)
    with pytest.raises(dexplan.InvalidInputError, match="other settings"):
        batch.run_batch(objects[:1], HAND, out, seed=5, backend="inline", samples=7)
    with pytest.raises(dexplan.FileError, match="already holds a batch"):
        batch.run_batch(objects[:1], HAND, out, seed=5, backend="inline", resume=False, **FAST)


def test_quality_and_lift_columns_match_the_direct_calls(objects):
    (r,) = batch.iter_batch(
        [objects[0]], HAND, seed=5, backend="inline", quality=True, lift=1, lift_settings={"mass": 0.05}, **FAST
    )
    assert r.ok, r.error
    cloud = dexplan.read_cloud(objects[0])
    direct = dexplan.plan(cloud, HAND, seed=r.seed, quality=True, **FAST)
    first_valid = next(i for i, g in enumerate(direct.grasps) if g.valid)
    lift = dexplan.lift_test(HAND, direct.grasps[first_valid], cloud, mass=0.05)
    lifted = [row for row in r.rows if row["lift_outcome"] is not None]
    assert [row["grasp_index"] for row in lifted] == [first_valid] and list(r.lifts) == [first_valid]
    row = lifted[0]
    assert row["lift_outcome"] == lift.outcome and row["lift_held"] == lift.held
    assert row["lift_peak_total_force"] == lift.peak_total_force
    assert row["lift_slip_distance"] == lift.slip_distance
    quality = direct.grasps[first_valid].quality
    assert row["ferrari_canny_l1"] == quality["epsilon"] and row["q_gsp"] == quality["q_gsp"]
    assert row["force_closure"] == quality["force_closure"] and row["grasp_isotropy"] == quality["isotropy"]
    invalid = [row for row in r.rows if not row["valid"]]
    assert all(row["ferrari_canny_l1"] is None for row in invalid)


def test_a_worker_that_dies_fails_only_its_object(objects):
    crash = ("crash", dexplan.make_object("sphere", radius=0.012).sample(777, seed=9))
    items = [objects[0], crash, objects[2]]
    results = list(
        batch.iter_batch(items, HAND, seed=5, method=crash_on_777_points, backend="process", workers=2, **FAST)
    )
    assert [r.object_id for r in results] == ["ball", "crash", "marker"]
    assert results[1].error is not None and "worker process died" in results[1].error
    plain = list(batch.iter_batch([objects[0], objects[2]], HAND, seed=5, backend="inline", **FAST))
    assert {row["method"] for row in results[0].rows} == {"test_batch.crash_on_777_points"}
    both = (results[0], results[2], *plain)
    strip = [[{k: v for k, v in row.items() if k != "method"} for row in r.rows] for r in both]
    assert strip[:2] == strip[2:]


@pytest.mark.parametrize(
    ("objs", "kwargs", "message"),
    [
        (["a/x.ply", "b/x.ply"], {}, "share the id 'x'"),
        ([("bad/id", np.zeros((3, 3)))], {}, "is not a file name"),
        ([3.5], {}, "got float"),
        ([("a", "a.ply", -1.0)], {}, "scale must be"),
        (["a.ply"], {"lift_settings": {"mas": 1.0}}, "unknown mas"),
        (["a.ply"], {"backend": "dask"}, "backend must be"),
        (["a.ply"], {"lift": -1}, "lift"),
    ],
)
def test_bad_arguments_raise_before_any_work(objs, kwargs, message):
    with pytest.raises(dexplan.InvalidInputError, match=message):
        list(batch.iter_batch(objs, HAND, **kwargs))


def test_a_bad_hand_fails_once():
    with pytest.raises(dexplan.DexplanError):
        list(batch.iter_batch(["a.ply"], "no-such-hand"))


def test_batch_plan_example_builds_and_resumes_a_dataset(monkeypatch, capsys, tmp_path):
    monkeypatch.syspath_prepend(str(EXAMPLES))
    import batch_plan

    args = ["--samples", "6", "--lift", "1", "--out", str(tmp_path / "dataset")]
    first = batch_plan.main(args)
    assert first.ok and first.planned == ["ball", "marker", "bar"]
    out = capsys.readouterr().out
    assert "18 grasps" in out and out.count("held") == 3
    grasps = pq.read_table(first.grasps_path).to_pydict()
    assert sum(v is not None for v in grasps["lift_outcome"]) == 3
    assert all(v is not None for v, ok in zip(grasps["q_gsp"], grasps["valid"]) if ok)
    again = batch_plan.main(args)
    assert again.skipped == ["ball", "marker", "bar"] and again.planned == []
    sys.modules.pop("batch_plan", None)


def test_batch_ray_example_streams_what_the_inline_run_gives(monkeypatch, capsys, ray_session):
    monkeypatch.syspath_prepend(str(EXAMPLES))
    import batch_ray

    results = batch_ray.main(["--objects", "3", "--samples", "6"])
    assert [r.object_id for r in results] == ["sphere-000", "cylinder-001", "sphere-002"]
    assert ray_session.is_initialized(), "the example leaves a Ray it did not start running"
    expected = list(batch.iter_batch(batch_ray.demo_objects(3), HAND, backend="inline", samples=6))
    assert results == expected and all(r.ok for r in results)
    assert capsys.readouterr().out.count("valid") == 3
    sys.modules.pop("batch_ray", None)
