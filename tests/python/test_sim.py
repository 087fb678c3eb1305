"""dexplan.lift_test: the simulated lift test of planned grasps (issue 6)."""

import pickle

import numpy as np
import pytest

import dexplan


def _palm_above(height: float) -> np.ndarray:
    """Palm `height` above the origin, approach axis (palm z) pointing down."""
    m = np.diag([1.0, -1.0, -1.0, 1.0])
    m[2, 3] = height
    return m


@pytest.fixture(scope="module")
def ball_plan() -> tuple[dexplan.PointCloud, dexplan.PlanResult]:
    cloud = dexplan.make_object("sphere", radius=0.012).sample(800, seed=1)
    return cloud, dexplan.plan(cloud, "parallel-curved", samples=8, seed=1)


def test_planned_grasp_on_a_sphere_holds(ball_plan) -> None:
    cloud, result = ball_plan
    valid = [g for g in result.grasps if g.valid]
    assert valid, result
    r = dexplan.lift_test("parallel-curved", valid[0], cloud)
    assert r.outcome == "held" and r.held and not r.slipped and not r.dropped, r
    assert r.object_rise > 0.09
    assert r.slip_distance < 0.005
    assert r.peak_total_force > 0.1 * 9.81  # the grip carries at least the weight
    assert r.links_in_contact >= 2
    assert r.steps == round(r.sim_time / 1e-3)
    # Deterministic: the same run again gives the same numbers.
    again = dexplan.lift_test(dexplan.Hand("parallel-curved"), valid[0], cloud.points)
    assert again.slip_distance == r.slip_distance
    assert again.peak_total_force == r.peak_total_force


def _box() -> dexplan.Mesh:
    return dexplan.Mesh(
        np.array([[x, y, z] for x in (-0.015, 0.015) for y in (-0.015, 0.015) for z in (-0.03, 0.03)]),
        np.array(
            [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
             [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]
        ),
    )


def test_closing_on_air_drops_and_results_pickle() -> None:
    box = _box()
    held = dexplan.lift_test("parallel-jaw", _palm_above(0.035), box, q=[0.015])
    assert held.held, held
    # The approach the test chose: checked, clear, within the 4 cm / 35% ladder.
    assert held.approach_clear and 0.0 <= held.approach_distance <= 0.04 + 1e-12
    assert 0.0 < held.approach_open_fraction <= 0.35 + 1e-12
    blind = dexplan.lift_test("parallel-jaw", _palm_above(0.035), box, q=[0.015], clear_approach=False)
    assert not blind.approach_clear
    assert (blind.approach_distance, blind.approach_open_fraction) == pytest.approx((0.04, 0.35))
    away = _palm_above(0.035)
    away[0, 3] = 0.12
    dropped = dexplan.lift_test("parallel-jaw", away, box, q=[0.015])
    assert dropped.outcome == "dropped" and dropped.dropped
    for r in (held, dropped):
        back = pickle.loads(pickle.dumps(r))
        assert isinstance(back, dexplan.LiftResult)
        assert (back.outcome, back.slip_distance, back.peak_total_force, back.steps) == (
            r.outcome, r.slip_distance, r.peak_total_force, r.steps)
        assert (back.approach_distance, back.approach_open_fraction, back.approach_clear) == (
            r.approach_distance, r.approach_open_fraction, r.approach_clear)
        assert back.pre_contact_motion == r.pre_contact_motion
        assert back.substeps == r.substeps == 3  # a 100 g box: the default substeps


def test_on_a_table_the_box_is_held_and_an_empty_grasp_leaves_it() -> None:
    box = _box()
    held = dexplan.lift_test("parallel-jaw", _palm_above(0.035), box, q=[0.015], support="table")
    assert held.held and held.object_rise > 0.09, held
    # Resting under gravity, the box does not move before the jaws touch it.
    assert held.pre_contact_motion < 2e-4, held.pre_contact_motion
    away = _palm_above(0.035)
    away[0, 3] = 0.12
    empty = dexplan.lift_test("parallel-jaw", away, box, q=[0.015], support="table")
    assert empty.dropped and abs(empty.object_rise) < 1e-3, empty
    # Rigid point contacts hold a flat-faced box too (its face contacts resist twisting).
    point = dexplan.lift_test("parallel-jaw", _palm_above(0.035), box, q=[0.015], contacts="point")
    assert point.held, point


def test_lift_test_releases_the_gil(ball_plan, assert_releases_gil) -> None:
    cloud, result = ball_plan
    grasp = next(g for g in result.grasps if g.valid)
    r = assert_releases_gil(lambda: dexplan.lift_test("parallel-curved", grasp, cloud))
    assert r.held, r


@pytest.mark.parametrize(
    "kwargs, exc, needle",
    [
        ({"q": [0.01, 0.02]}, dexplan.InvalidInputError, "DOFs"),
        ({"q": None}, dexplan.InvalidInputError, "palm pose together with q"),
        ({"q": [0.015], "strategy": "squeeze"}, dexplan.InvalidInputError, "strategy"),
        ({"q": [0.015], "support": "shelf"}, dexplan.InvalidInputError, "support"),
        ({"q": [0.015], "mass": -1.0}, dexplan.InvalidInputError, "object_mass"),
        ({"q": [0.015], "friction": float("nan")}, dexplan.InvalidInputError, "friction"),
        ({"q": [0.015], "decomposition": "voxels"}, dexplan.InvalidInputError, "decomposition"),
        ({"q": [0.015], "contacts": "sticky"}, dexplan.InvalidInputError, "contacts"),
    ],
)
def test_bad_input_raises(kwargs, exc, needle) -> None:
    pts = np.random.default_rng(3).normal(size=(50, 3)) * 0.01
    with pytest.raises(exc, match=needle):
        dexplan.lift_test("parallel-jaw", _palm_above(0.035), pts, **kwargs)


def test_bad_objects_and_hands_raise() -> None:
    with pytest.raises(dexplan.DexplanError):
        dexplan.lift_test("parallel-jaw", _palm_above(0.03), np.zeros((5, 3)), q=[0.015])
    with pytest.raises(dexplan.InvalidInputError):
        dexplan.lift_test("parallel-jaw", _palm_above(0.03), np.full((5, 3), np.nan), q=[0.015])
    with pytest.raises(dexplan.InvalidInputError, match="rigid transform"):
        dexplan.lift_test("parallel-jaw", np.ones((4, 4)), np.eye(3), q=[0.015])
    with pytest.raises(dexplan.DexplanError):
        dexplan.lift_test("no-such-hand", _palm_above(0.03), np.eye(3), q=[0.015])
