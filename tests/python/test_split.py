"""Finger splitting (thesis ch. 4) through the Python API: split, plan(method="split"), errors."""

import json
import pickle

import numpy as np
import pytest

import dexplan


@pytest.fixture(scope="module")
def can():
    return dexplan.make_object("cylinder", radius=0.034, height=0.1).sample(2500, seed=3)


@pytest.fixture(scope="module")
def parallel(can):
    return dexplan.plan(can, "parallel-jaw", samples=12, seed=1)


BARRETT_UPPER = [np.pi, 2.4435, 0.8378, np.pi, 2.4435, 0.8378, 2.4435, 0.8378]


def test_split_turns_parallel_grasps_into_barrett_grasps(can, parallel):
    result = dexplan.split(can, "barrett-8dof", parallel)
    stats = result.stats
    assert stats["samples"] == len(parallel.valid) == len(result)
    assert 0 < stats["collision_free"] <= stats["samples"]
    best = result.grasps[0]
    assert best.valid and len(best.q) == 8 and best.palm.shape == (4, 4)
    for g in result.grasps:
        assert all(0.0 <= v <= hi + 1e-9 for v, hi in zip(g.q, BARRETT_UPPER))
    assert result.to_dict()["hand"] == "barrett-8dof"
    # Fingertips start and end on the surface (at their contacts, within millimetres).
    assert stats["mean_error_before"] < 0.005 and stats["mean_error_after"] < 0.005
    back = pickle.loads(pickle.dumps(result))
    assert back.to_dict() == result.to_dict()


def test_split_reads_grasp_files_and_plan_method_split_matches(can, parallel, tmp_path):
    path = tmp_path / "par.json"
    path.write_text(json.dumps(parallel.to_dict()))
    from_file = dexplan.split(can, dexplan.Hand("barrett-8dof"), str(path), gripper="parallel-jaw")
    from_result = dexplan.split(can, "barrett-8dof", parallel)
    assert from_file.to_dict()["grasps"] == from_result.to_dict()["grasps"]
    planned = dexplan.plan(can, "barrett-8dof", method="split", samples=12, seed=1)
    assert planned.to_dict()["grasps"] == from_result.to_dict()["grasps"]


def test_split_bad_inputs_raise_dexplan_errors(can, parallel, tmp_path):
    with pytest.raises(dexplan.InvalidInputError, match="at least 3 fingers"):
        dexplan.split(can, "parallel-jaw", parallel)
    with pytest.raises(dexplan.InvalidInputError, match="two-finger"):
        dexplan.split(can, "barrett-8dof", parallel, gripper="barrett-8dof")
    with pytest.raises(dexplan.InvalidInputError, match="unknown setting"):
        dexplan.split(can, "barrett-8dof", parallel, sigma=1.0)
    with pytest.raises(dexplan.InvalidInputError, match="sigma_cpo"):
        dexplan.split(can, "barrett-8dof", parallel, sigma_cpo=-1.0)
    with pytest.raises(dexplan.FileError):
        dexplan.split(can, "barrett-8dof", str(tmp_path / "absent.json"))
    doc = parallel.to_dict()
    doc["grasps"][0]["q"] = [0.0, 0.1, 0.2]
    bad = tmp_path / "other.json"
    bad.write_text(json.dumps(doc))
    with pytest.raises(dexplan.DexplanError, match="grasp 0.*another hand"):
        dexplan.split(can, "barrett-8dof", str(bad))
    with pytest.raises(dexplan.InvalidInputError, match="split"):
        dexplan.plan(can, "barrett-8dof", method="splitting")
