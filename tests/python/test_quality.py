"""Grasp-quality metrics through the Python API."""

import numpy as np
import pytest

import dexplan


def tetra_grasp(radius=0.05):
    s = 1 / np.sqrt(3)
    dirs = np.array([[s, s, s], [s, -s, -s], [-s, s, -s], [-s, -s, s]])
    return dirs * radius, -dirs


def test_symmetric_grasp_is_force_closure_and_invariant_under_rigid_motion():
    pts, nrm = tetra_grasp()
    tan = np.cross(nrm, [0.3, 0.5, 0.8])
    q = dexplan.grasp_quality(pts, nrm, mu=0.5, center=(0, 0, 0), tangents=tan)
    assert q["force_closure"] and q["force_closure_lp"] and q["q_in"]
    assert q["epsilon"] > 0 and q["volume"] > 0 and 0 < q["isotropy"] <= 1
    angle = 0.7
    rot = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]])
    shift = np.array([0.3, -0.2, 0.1])
    moved = dexplan.grasp_quality(pts @ rot.T + shift, nrm @ rot.T, mu=0.5, center=tuple(shift), tangents=tan @ rot.T)
    assert moved["epsilon"] == pytest.approx(q["epsilon"], rel=1e-9)
    # L-infinity (each normal force <= 1) contains the L1 space (sum <= 1): deeper.
    assert q["epsilon_inf"] > q["epsilon"]
    assert moved["epsilon_inf"] == pytest.approx(q["epsilon_inf"], rel=1e-9)
    assert moved["q_vol"] == pytest.approx(q["q_vol"], rel=1e-9)


def test_epsilon_grows_with_friction():
    pts, nrm = tetra_grasp()
    eps = [dexplan.grasp_quality(pts, nrm, mu=mu, center=(0, 0, 0))["epsilon"] for mu in (0.2, 0.5, 1.0)]
    assert eps[0] < eps[1] < eps[2]


def test_degenerate_grasps_are_zero_not_nan():
    one = dexplan.grasp_quality([[0.05, 0, 0]], [[-1, 0, 0]])
    assert one["epsilon"] == 0 and not one["force_closure"] and not one["force_closure_lp"]
    two = dexplan.grasp_quality([[0.05, 0, 0], [-0.05, 0, 0]], [[-1, 0, 0], [1, 0, 0]])
    assert two["epsilon"] == 0 and two["epsilon_inf"] == 0 and not two["force_closure"]
    soft = dexplan.grasp_quality([[0.05, 0, 0], [-0.05, 0, 0]], [[-1, 0, 0], [1, 0, 0]], model="soft", torsional_mu=0.01)
    assert soft["q_in"]
    pts, nrm = tetra_grasp()
    frictionless = dexplan.grasp_quality(pts, nrm, mu=0.0)
    assert frictionless["epsilon"] == 0
    for value in one.values():
        assert not (isinstance(value, float) and np.isnan(value))


def test_quality_input_errors():
    with pytest.raises(dexplan.InvalidInputError, match="normals"):
        dexplan.grasp_quality(np.zeros((3, 3)), np.ones((2, 3)))
    with pytest.raises(dexplan.InvalidInputError, match="model"):
        dexplan.grasp_quality([[0, 0, 0]], [[1, 0, 0]], model="sticky")
    with pytest.raises(dexplan.InvalidInputError):
        dexplan.grasp_quality([[0, 0, 0]], [[1, 0, 0]], mu=-1.0)


def test_exact_cones_soft_pair_threshold_and_linearised_implies_exact():
    # Normals lean by alpha from the line joining the contacts: soft fingers (exact cones) are in
    # force closure iff mu > tan(alpha); point contacts never resist the torque about that line.
    alpha = 0.3
    pts = [[-0.05, 0, 0], [0.05, 0, 0]]
    nrm = [[np.cos(alpha), np.sin(alpha), 0], [-np.cos(alpha), np.sin(alpha), 0]]
    above = dexplan.grasp_quality(pts, nrm, model="soft", mu=1.05 * np.tan(alpha), torsional_mu=0.01)
    below = dexplan.grasp_quality(pts, nrm, model="soft", mu=0.95 * np.tan(alpha), torsional_mu=0.01)
    assert above["force_closure_exact"] and above["exact_cone_margin"] > 0
    assert not below["force_closure_exact"]
    hard = dexplan.grasp_quality(pts, nrm, model="pcwf", mu=2.0)
    assert not hard["force_closure_exact"] and not hard["force_closure"]
    # The 8-edge pyramid is inscribed in the Coulomb cone: linearised force closure implies exact.
    pts, nrm = tetra_grasp()
    for mu in (0.1, 0.3, 0.6):
        q = dexplan.grasp_quality(pts, nrm, mu=mu, center=(0, 0, 0))
        assert q["force_closure_exact"] or not q["force_closure"]
    one = dexplan.grasp_quality([[0.05, 0, 0]], [[-1, 0, 0]])
    # No balancing force exists (infeasible: None) or none with a positive margin.
    assert not one["force_closure_exact"]
    assert one["exact_cone_margin"] is None or one["exact_cone_margin"] <= 0


@pytest.fixture(scope="module")
def cylinder_plan():
    cloud = dexplan.make_object("cylinder", radius=0.01, height=0.06).sample(1500, seed=1)
    return cloud, dexplan.plan(cloud, "parallel-curved", samples=12, seed=1)


def test_evaluate_grasps_extracts_contacts_like_the_cli(cylinder_plan):
    cloud, result = cylinder_plan
    rows = dexplan.evaluate_grasps("parallel-curved", result, cloud)
    assert len(rows) == len(result.grasps)
    closed = [r for r in rows if r["force_closure"]]
    assert closed, rows
    for r in closed:
        # Soft fingers: the linearised wrench set is inside the exact cones.
        assert r["contacts"] >= 2 and r["epsilon"] > 0 and r["q_in"] and r["force_closure_exact"]
    # A sequence of Grasps gives the same rows; the robust means come from the same seed every time.
    again = dexplan.evaluate_grasps(dexplan.Hand("parallel-curved"), list(result.grasps), cloud, robust=4, robust_seed=2)
    assert [r["epsilon"] for r in again] == [r["epsilon"] for r in rows]
    assert "robust_epsilon" not in rows[0]
    third = dexplan.evaluate_grasps("parallel-curved", result, cloud, robust=4, robust_seed=2)
    assert [r["robust_q_gsp"] for r in third] == [r["robust_q_gsp"] for r in again]
    assert all(r["robust_epsilon"] >= 0 and np.isfinite(r["robust_q_gsp"]) for r in again)


def test_evaluate_grasps_input_errors(cylinder_plan):
    cloud, result = cylinder_plan
    with pytest.raises(dexplan.InvalidInputError, match="cloud"):
        dexplan.evaluate_grasps("parallel-curved", result, cloud.points)
    with pytest.raises(dexplan.InvalidInputError, match="model"):
        dexplan.evaluate_grasps("parallel-curved", result, cloud, model="sticky")
    with pytest.raises(dexplan.InvalidInputError, match="contact distance"):
        dexplan.evaluate_grasps("parallel-curved", result, cloud, contact_distance=-1.0)
    with pytest.raises(dexplan.InvalidInputError, match="DOFs"):
        dexplan.evaluate_grasps("barrett-bh8-282", result, cloud)
