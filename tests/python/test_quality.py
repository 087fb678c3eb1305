"""Grasp-quality metrics through the Python API."""

import json
import pathlib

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


# --- The 6-D hull against scipy's Qhull -------------------------------------------------------------
# dexplan computes every wrench-space hull itself (a 6-D Quickhull with a joggled retry on degenerate
# input); scipy.spatial.ConvexHull (Qhull, "Qt", joggled "QJ" only on a precision error) is the
# reference. The wrenches are rebuilt here exactly as dexplan's primitive_wrenches builds them.

HULL_FIXTURE = pathlib.Path(__file__).resolve().parents[2] / "crates/grasp/tests/data/hull6_joggled.json"
TORQUE_SCALE = 0.05


def _primitive_wrenches(points, normals, tangents, model, mu, torsional_mu, edges):
    rows = []
    for p, n, t in zip(np.asarray(points, float), np.asarray(normals, float), np.asarray(tangents, float)):
        t1 = t - n * n.dot(t)
        t1 /= np.linalg.norm(t1)
        t2 = np.cross(n, t1)
        for j in range(edges):
            th = 2.0 * np.pi * j / edges
            f = n + (t1 * np.cos(th) + t2 * np.sin(th)) * mu
            for torsion in ((torsional_mu, -torsional_mu) if model == "soft" else (0.0,)):
                rows.append(np.concatenate([f, (np.cross(p, f) + n * torsion) / TORQUE_SCALE]))
    return np.array(rows)


def _scipy_hull(w):
    """(epsilon, volume) by scipy's Qhull; (0, 0) for sets without 6-D interior (dexplan's rank test)."""
    from scipy.spatial import ConvexHull, QhullError

    centred = w - w.mean(axis=0)
    eig = np.linalg.eigvalsh(centred.T @ centred)
    if len(w) < 7 or eig.max() <= 0 or eig.min() <= 1e-12 * eig.max():
        return 0.0, 0.0
    try:
        hull = ConvexHull(w, qhull_options="Qt")
    except QhullError:
        hull = ConvexHull(w, qhull_options="QJ")
    return max(0.0, -hull.equations[:, -1].max()), hull.volume


def _assert_hull_matches(label, ours, ref, scale, vol_tol=None):
    """Epsilon within 1e-9 relative or 1e-10 S absolute (a joggled hull moves support values by
    at most sqrt(6) 1e-12 S per joggle level), volume within 1e-9 relative, 1e-5 for the ~2 % of
    grasps whose hull is joggled (thin hulls: up to 6e-7 measured)."""
    (eps, vol), (eps_ref, vol_ref) = ours, ref
    assert abs(eps - eps_ref) <= max(1e-9 * max(eps, eps_ref), 1e-10 * scale), (label, eps, eps_ref)
    assert abs(vol - vol_ref) <= (1e-9 if vol_tol is None else vol_tol) * max(vol, vol_ref, 1e-300), (label, vol, vol_ref)


def _random_grasp(rng):
    k = int(rng.integers(2, 6))
    model = "soft" if rng.random() < 0.3 else "pcwf"
    mu, torsional = float(rng.random()), float(0.002 + 0.01 * rng.random())
    half = np.array([0.04, 0.03, 0.02])
    on_sphere = rng.random() < 0.5
    pts, nrm = [], []
    for _ in range(k):
        if on_sphere:
            u = rng.normal(size=3)
            u /= np.linalg.norm(u)
            pts.append(0.05 * u)
            nrm.append(-u)
        else:  # a box face: exactly axis-aligned normals, many coplanar wrenches
            axis, sign = int(rng.integers(0, 3)), float(rng.choice([-1.0, 1.0]))
            p = rng.uniform(-half, half)
            p[axis] = sign * half[axis]
            n = np.zeros(3)
            n[axis] = -sign
            pts.append(p)
            nrm.append(n)
    tan = rng.normal(size=(k, 3))
    return np.array(pts), np.array(nrm), tan, model, mu, torsional, int(rng.choice([4, 6, 8]))


def _ours(pts, nrm, tan, model, mu, torsional, edges):
    q = dexplan.grasp_quality(pts, nrm, model=model, mu=mu, torsional_mu=torsional, cone_edges=edges,
                              torque_scale=TORQUE_SCALE, center=(0.0, 0.0, 0.0), tangents=tan)
    return q["epsilon"], q["volume"]


def test_epsilon_and_volume_match_scipy_qhull_on_random_grasps():
    rng = np.random.default_rng(2024)
    closed = 0
    for i in range(400):
        pts, nrm, tan, model, mu, torsional, edges = _random_grasp(rng)
        w = _primitive_wrenches(pts, nrm, tan, model, mu, torsional, edges)
        ref = _scipy_hull(w)
        _assert_hull_matches(f"grasp {i}", _ours(pts, nrm, tan, model, mu, torsional, edges), ref,
                             np.abs(w).sum(axis=1).max(), vol_tol=1e-5)
        closed += ref[0] > 1e-9
    assert closed > 80, closed


def test_hull_fixture_of_joggled_grasps_matches_scipy():
    # The grasps whose exact 6-D hull build fails (crates/grasp/tests/quality/hull6.rs): the Qhull answers
    # recorded there and dexplan's joggled hull both agree with scipy.
    fixture = json.loads(HULL_FIXTURE.read_text())
    assert fixture["torque_scale"] == TORQUE_SCALE and len(fixture["grasps"]) >= 10
    for i, g in enumerate(fixture["grasps"]):
        c = np.array(g["contacts"])
        pts, nrm, tan = c[:, 0], c[:, 1], c[:, 2]
        args = (pts, nrm, tan, g["model"], g["mu"], g["torsional_mu"], g["cone_edges"])
        w = _primitive_wrenches(*args)
        ref = _scipy_hull(w)
        scale = np.abs(w).sum(axis=1).max()
        _assert_hull_matches(f"case {i} (recorded)", (g["qhull_epsilon"], g["qhull_volume"]), ref, scale)
        _assert_hull_matches(f"case {i} (dexplan)", _ours(*args), ref, scale, vol_tol=1e-5)
