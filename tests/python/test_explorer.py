"""The learned grasp explorer (thesis ch. 3) through dexplan.plan(..., explorer=...)."""

import json
import pathlib

import pytest

import dexplan

MODEL = pathlib.Path(__file__).resolve().parents[2] / "assets" / "explorer" / "parallel-curved.json"


@pytest.fixture(scope="module")
def cloud() -> dexplan.PointCloud:
    return dexplan.make_object("cylinder", radius=0.01, height=0.06).sample(1500, seed=2)


def test_plan_with_the_shipped_explorer_uses_its_proposals(cloud: dexplan.PointCloud) -> None:
    assert json.loads(MODEL.read_text())["schema"] == "dexplan.explorer/1"
    result = dexplan.plan(cloud, "parallel-curved", explorer=str(MODEL), samples=12, seed=3)
    assert len(result) == 12
    doc = result.to_dict()
    # The region proposals (3 cm cubes over a 6 cm cylinder) replace the 6 k-means centres.
    plain = dexplan.plan(cloud, "parallel-curved", samples=12, seed=3).to_dict()
    assert plain["settings"]["clusters"] == 6 and doc["settings"]["clusters"] != 6
    assert result.stats["collision_free"] > 0
    again = dexplan.plan(cloud, "parallel-curved", explorer=MODEL, samples=12, seed=3)
    assert again.to_dict() == doc


def test_a_bad_explorer_model_raises_a_dexplan_error_naming_the_file(
    cloud: dexplan.PointCloud, tmp_path: pathlib.Path
) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text('{"schema": "dexplan.mlp/1", "layers": []}')
    with pytest.raises(dexplan.ParseError, match="bad.json"):
        dexplan.plan(cloud, "parallel-curved", explorer=bad, samples=4)
    with pytest.raises(dexplan.DexplanError, match="missing.json"):
        dexplan.plan(cloud, "parallel-curved", explorer=tmp_path / "missing.json", samples=4)
    with pytest.raises(dexplan.InvalidInputError, match="explorer"):
        dexplan.plan(cloud, "barrett-bh8-282", method="precision", explorer=MODEL)
