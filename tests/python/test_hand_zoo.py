"""The gripper zoo and vendor-style URDFs through the Python API: package paths (argument and
ROS_PACKAGE_PATH), loader warnings, guessed semantics and the sidecar round trip."""

import pathlib
import pickle
import shutil

import pytest

import dexplan

ASSETS = pathlib.Path(__file__).resolve().parents[2] / "assets" / "hands"


def test_zoo_hands_load_with_their_opening():
    zoo = [n for n in dexplan.hand_names() if n.startswith("zoo/")]
    assert set(zoo) == {"zoo/thesis-curved", "zoo/flat-2f85", "zoo/franka-hand", "zoo/independent-jaws"}
    flat = dexplan.Hand("zoo/flat-2f85")
    assert flat.num_dofs == 1
    at_lower, at_upper = flat.opening_range
    assert at_lower == pytest.approx(0.085, abs=1e-3) and at_upper < 1e-3
    assert set(flat.not_fingers) == {"left_inner_knuckle", "right_inner_knuckle"}
    assert any("drake:" in w for w in flat.warnings)
    assert flat.approach_axis == [0.0, 0.0, 1.0]


def test_package_paths_argument_and_ros_package_path(tmp_path, monkeypatch):
    urdf = tmp_path / "g.urdf"
    shutil.copy(ASSETS / "zoo" / "thesis-curved.urdf", urdf)
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    with pytest.raises(dexplan.DexplanError, match="thesis-curved-fingertip.obj"):
        dexplan.Hand(str(urdf))
    hand = dexplan.Hand(str(urdf), package_paths=[ASSETS])
    assert hand.opening_range == pytest.approx((0.01, 0.03))
    again = pickle.loads(pickle.dumps(hand))
    assert again.opening_range == hand.opening_range
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(ASSETS))
    assert dexplan.Hand(str(urdf)).num_dofs == 1


def test_sidecar_round_trip_and_coupling(tmp_path):
    urdf = ASSETS / "zoo" / "independent-jaws.urdf"
    jaws = tmp_path / "jaws.urdf"
    shutil.copy(urdf, jaws)
    assert dexplan.Hand(str(jaws)).num_dofs == 2  # no sidecar next to the copy
    coupled = dexplan.Hand(str(jaws), sidecar=ASSETS / "zoo" / "independent-jaws.toml")
    assert coupled.num_dofs == 1
    side = tmp_path / "written.toml"
    side.write_text(coupled.sidecar_toml())
    again = dexplan.Hand(str(jaws), sidecar=side)
    assert again.num_dofs == 1
    assert again.fingertips == coupled.fingertips
    assert again.opening_range == pytest.approx(coupled.opening_range, abs=1e-12)
    poses = again.fk([0.02])
    ys = sorted(p[1, 3] for p in poses.values())
    assert ys[0] == pytest.approx(-0.02) and ys[-1] == pytest.approx(0.02)
