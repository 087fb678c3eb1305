//! The specialised 6-D hull (`quality::hull6`) on random and degenerate wrench
//! sets: certificates, depth-only vs full builds, force-closure verdicts against
//! the LP, the joggled retry on the grasps whose exact build fails (with Qhull's
//! answers recorded in `data/hull6_joggled.json`, which the Python tests check
//! against scipy), and, with `--features qhull`, every hull against Qhull itself.
use dexplan_geometry::random::rng_from_seed;
use dexplan_grasp::quality::force_closure::DEFAULT_LP_DELTA;
use dexplan_grasp::quality::hull::is_full_dimensional;
use dexplan_grasp::quality::{
    Contact, ContactModel, Hull6, Hull6Status, WrenchHull, WrenchSettings, is_force_closure_lp,
    primitive_wrenches,
};
use nalgebra::{Point3, Vector3};
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

fn unit(rng: &mut impl Rng) -> Vector3<f64> {
    loop {
        let v = Vector3::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5);
        if v.norm() > 0.05 && v.norm() < 0.5 {
            return v.normalize();
        }
    }
}

/// Random grasps like bench/quality_vs_scipy.py: 2-5 contacts on a sphere or a
/// box (axis-aligned normals: many exactly coplanar wrenches), random friction,
/// point or soft contacts.
fn random_grasp(rng: &mut impl Rng) -> (Vec<Contact>, WrenchSettings) {
    let k = rng.random_range(2..6);
    let sphere = rng.random::<f64>() < 0.5;
    let mu = rng.random::<f64>() * 1.0;
    let model = if rng.random::<f64>() < 0.3 {
        ContactModel::SoftFinger { mu, torsional_mu: 0.002 + 0.01 * rng.random::<f64>() }
    } else {
        ContactModel::PointWithFriction { mu }
    };
    let half = [0.04, 0.03, 0.02];
    let contacts = (0..k)
        .map(|_| {
            let (p, n) = if sphere {
                let u = unit(rng);
                (u * 0.05, -u)
            } else {
                let axis = rng.random_range(0..3);
                let sign = if rng.random::<f64>() < 0.5 { -1.0 } else { 1.0 };
                let mut p = Vector3::from_fn(|i, _| (rng.random::<f64>() * 2.0 - 1.0) * half[i]);
                p[axis] = sign * half[axis];
                let mut n = Vector3::zeros();
                n[axis] = -sign;
                (p, n)
            };
            Contact::new(Point3::from(p), n, model).unwrap().with_tangent(unit(rng))
        })
        .collect();
    let edges = [4, 6, 8][rng.random_range(0..3)];
    (contacts, WrenchSettings { cone_edges: edges, torque_scale: 0.05, ..Default::default() })
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1e-300)
}

/// Largest coordinate sum `S` of a wrench set (the hull's scale).
fn scale(w: &[[f64; 6]]) -> f64 {
    w.iter().map(|p| p.iter().map(|x| x.abs()).sum::<f64>()).fold(0.0, f64::max)
}

/// One grasp of the fixture: contacts (position, inward normal, first cone tangent)
/// and the Qhull answer recorded for it.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Case {
    model: String,
    mu: f64,
    torsional_mu: f64,
    cone_edges: usize,
    contacts: Vec<[[f64; 3]; 3]>,
    qhull_epsilon: f64,
    qhull_volume: f64,
}

#[derive(Debug, Serialize, Deserialize)]
struct Fixture {
    torque_scale: f64,
    grasps: Vec<Case>,
}

const TORQUE_SCALE: f64 = 0.05;

impl Case {
    fn wrenches(&self) -> Vec<[f64; 6]> {
        let model = match self.model.as_str() {
            "soft" => ContactModel::SoftFinger { mu: self.mu, torsional_mu: self.torsional_mu },
            _ => ContactModel::PointWithFriction { mu: self.mu },
        };
        let contacts: Vec<Contact> = self
            .contacts
            .iter()
            .map(|[p, n, t]| {
                let v = |a: &[f64; 3]| Vector3::new(a[0], a[1], a[2]);
                Contact::new(Point3::from(v(p)), v(n), model).unwrap().with_tangent(v(t))
            })
            .collect();
        let settings =
            WrenchSettings { cone_edges: self.cone_edges, torque_scale: TORQUE_SCALE, ..Default::default() };
        let mut w = Vec::new();
        primitive_wrenches(&contacts, &settings, &mut w).unwrap();
        w
    }
}

/// Epsilon and volume of our hull against a reference: relative 1e-9, or for a
/// joggled hull within `1e-10 S` (the joggle moves support values by `sqrt(6) delta`)
/// and volume within 1e-5 relative (flat, thin hulls: up to 6e-7 measured).
fn assert_matches(i: usize, h: &Hull6, w: &[[f64; 6]], eps_ref: f64, vol_ref: f64) {
    let s = scale(w);
    let ours = (-h.max_offset()).max(0.0);
    let tol = if h.joggle() > 0.0 { 1e-10 * s } else { 1e-12 * s };
    assert!(
        rel(ours, eps_ref) < 1e-9 || (ours - eps_ref).abs() < tol,
        "grasp {i}: epsilon {ours:e} vs reference {eps_ref:e} (joggle {:e})",
        h.joggle()
    );
    let vtol = if h.joggle() > 0.0 { 1e-5 } else { 1e-9 };
    assert!(rel(h.volume(), vol_ref) < vtol, "grasp {i}: volume {:e} vs reference {vol_ref:e}", h.volume());
}

/// Every full-dimensional random wrench set gets a certified hull (exact or joggled):
/// no input point above any facet plane, the depth-only build agrees with the full
/// one, and the force-closure verdict agrees with the LP's.
#[test]
fn random_grasps_all_get_certified_hulls() {
    let mut rng = rng_from_seed(42);
    let (mut ws, mut depth) = (Hull6::new(), Hull6::new());
    let (mut full, mut joggled, mut fc) = (0, 0, 0);
    let mut cases = Vec::new();
    let mut w = Vec::new();
    for i in 0..1500 {
        let (contacts, settings) = random_grasp(&mut rng);
        primitive_wrenches(&contacts, &settings, &mut w).unwrap();
        if !is_full_dimensional(&w) {
            continue;
        }
        assert_eq!(ws.build(&w), Hull6Status::Full, "grasp {i}");
        full += 1;
        joggled += usize::from(ws.joggle() > 0.0);
        if ws.joggle() > 0.0 {
            cases.push(case_of(&contacts, &settings));
        }
        let s = scale(&w);
        let viol = ws.max_violation(&w);
        assert!(viol <= 1e-12 * s, "grasp {i}: a point {viol:e} above a facet (joggle {:e})", ws.joggle());
        let ours = -ws.max_offset();
        assert_eq!(depth.build_depth_only(&w), Hull6Status::Full, "grasp {i}");
        let d = -depth.max_offset();
        let tol = if ws.joggle() > 0.0 || depth.joggle() > 0.0 { 1e-10 * s } else { 1e-12 * s.max(1.0) };
        if ours > tol {
            assert!(
                rel(d, ours) < 1e-12 || (d - ours).abs() < tol,
                "grasp {i}: depth-only {d} vs full {ours}"
            );
        } else if ours < -tol {
            assert!(d < 0.0, "grasp {i}: depth-only {d} vs full {ours}");
        } else {
            assert!(d.abs() < tol, "grasp {i}: depth-only {d} vs {ours} (origin on the boundary)");
        }
        // The LP decides force closure independently of any hull; skip the
        // boundary cases (origin within 1e-6 of a facet, or an LP margin near its
        // threshold) where the two tolerances differ.
        let lp = is_force_closure_lp(&contacts, &settings).unwrap();
        if ours.abs() > 1e-6 && (lp.margin - DEFAULT_LP_DELTA).abs() > 1e-7 {
            assert_eq!(lp.force_closure, ours > 0.0, "grasp {i}: LP {lp:?}, hull depth {ours:e}");
            fc += usize::from(lp.force_closure);
        }
    }
    eprintln!("full {full}, joggled {joggled}, force closure {fc}");
    assert!(full > 1000 && fc > 300, "full {full}, fc {fc}");
    // The degenerate grasps that need the joggle (about 2 % of these) are exercised.
    assert!(joggled > 5, "joggled {joggled}");
    if std::env::var_os("DEXPLAN_WRITE_FIXTURE").is_some() {
        // Contacts only: the reference epsilon and volume were then filled in with
        // scipy's Qhull (`_scipy_hull` of tests/python/test_quality.py, which checks them).
        // Keep the cases whose wrenches, rebuilt from the stored contacts, still need the joggle.
        cases.retain(|c| ws.build(&c.wrenches()) == Hull6Status::Full && ws.joggle() > 0.0);
        let fixture = Fixture { torque_scale: TORQUE_SCALE, grasps: cases };
        std::fs::write(fixture_path(), serde_json::to_string_pretty(&fixture).unwrap() + "\n").unwrap();
    }
}

fn case_of(contacts: &[Contact], settings: &WrenchSettings) -> Case {
    let (model, mu, torsional_mu) = match contacts[0].model {
        ContactModel::SoftFinger { mu, torsional_mu } => ("soft", mu, torsional_mu),
        ContactModel::PointWithFriction { mu } => ("pcwf", mu, 0.0),
        ContactModel::Frictionless => ("frictionless", 0.0, 0.0),
    };
    let a = |v: &Vector3<f64>| [v.x, v.y, v.z];
    Case {
        model: model.into(),
        mu,
        torsional_mu,
        cone_edges: settings.cone_edges,
        contacts: contacts
            .iter()
            .map(|c| [a(&c.position.coords), a(&c.normal), a(&c.tangents().0)])
            .collect(),
        qhull_epsilon: f64::NAN,
        qhull_volume: f64::NAN,
    }
}

fn fixture_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/hull6_joggled.json")
}

/// The grasps of the random test whose exact build fails (they fell back to Qhull
/// before the joggled retry existed): the joggled hull gives Qhull's epsilon and volume.
#[test]
fn previously_failing_grasps_match_recorded_qhull_answers() {
    let fixture: Fixture = serde_json::from_str(&std::fs::read_to_string(fixture_path()).unwrap()).unwrap();
    assert_eq!(fixture.torque_scale, TORQUE_SCALE);
    assert!(fixture.grasps.len() >= 10, "{} cases", fixture.grasps.len());
    let mut ws = Hull6::new();
    let mut depth = Hull6::new();
    for (i, case) in fixture.grasps.iter().enumerate() {
        let w = case.wrenches();
        assert!(is_full_dimensional(&w), "case {i}");
        assert_eq!(ws.build(&w), Hull6Status::Full, "case {i}");
        assert!(ws.joggle() > 0.0, "case {i}: the exact build succeeds now; not a joggle case");
        assert_matches(i, &ws, &w, case.qhull_epsilon, case.qhull_volume);
        assert_eq!(depth.build_depth_only(&w), Hull6Status::Full, "case {i}");
        let d = (-depth.max_offset()).max(0.0);
        assert!((d - case.qhull_epsilon).abs() <= 1e-10 * scale(&w), "case {i}: depth-only {d:e}");
        let hull = WrenchHull::build(&w).unwrap();
        assert!(hull.joggled() && !hull.vertices().is_empty(), "case {i}");
    }
}

#[cfg(feature = "qhull")]
mod against_qhull {
    use super::*;

    /// Every hull of the random grasps against Qhull's (the joggled ones included).
    #[test]
    fn agrees_with_qhull_on_random_grasps() {
        let mut rng = rng_from_seed(42);
        let mut ws = Hull6::new();
        let (mut full, mut fc) = (0, 0);
        let mut w = Vec::new();
        for i in 0..1500 {
            let (contacts, settings) = random_grasp(&mut rng);
            primitive_wrenches(&contacts, &settings, &mut w).unwrap();
            let reference = WrenchHull::qhull(&w);
            if !is_full_dimensional(&w) {
                assert!(reference.is_none(), "grasp {i}");
                continue;
            }
            assert_eq!(ws.build(&w), Hull6Status::Full, "grasp {i}");
            let reference = reference.expect("qhull hull of a full-dimensional set");
            full += 1;
            let (ours, theirs) = (-ws.max_offset(), -reference.max_offset());
            if ours > 1e-9 && theirs > 1e-9 {
                fc += 1;
            } else {
                assert!(ours <= 1e-9 && theirs <= 1e-9, "grasp {i}: depth {ours} vs {theirs}");
            }
            assert_matches(i, &ws, &w, theirs.max(0.0), reference.volume());
            if ws.joggle() == 0.0 && !reference.joggled() {
                let ours_v: Vec<usize> = (0..w.len()).filter(|&j| ws.is_vertex(j)).collect();
                assert_eq!(ours_v, reference.vertices(), "grasp {i}: vertices");
            }
        }
        assert!(full > 1000 && fc > 300, "full {full}, fc {fc}");
    }
}

fn cross_polytope(scale: f64) -> Vec<[f64; 6]> {
    let mut pts = Vec::new();
    for k in 0..6 {
        for s in [-1.0, 1.0] {
            let mut p = [0.0; 6];
            p[k] = s * scale;
            pts.push(p);
        }
    }
    pts
}

#[test]
fn cross_polytope_facets_depth_volume() {
    let pts = cross_polytope(2.0);
    let mut h = Hull6::new();
    assert_eq!(h.build(&pts), Hull6Status::Full);
    assert_eq!(h.num_facets(), 64);
    assert!((h.max_offset() + 2.0 / 6f64.sqrt()).abs() < 1e-14);
    assert!((h.volume() - 64.0 * 64.0 / 720.0).abs() < 1e-11);
    assert!((0..12).all(|i| h.is_vertex(i)));
    assert!(h.max_violation(&pts) < 1e-14);
}

#[test]
fn hypercube_with_interior_and_coplanar_points() {
    // 64 cube corners, plus face centres (coplanar) and interior points:
    // 2^6 volume, depth 1, only the corners are vertices.
    let mut pts = Vec::new();
    for m in 0..64u32 {
        pts.push(std::array::from_fn(|k| if m >> k & 1 == 1 { 1.0 } else { -1.0 }));
    }
    for k in 0..6 {
        let mut p = [0.0; 6];
        p[k] = 1.0;
        pts.push(p);
        pts.push([0.1 * k as f64; 6]);
    }
    let mut h = Hull6::new();
    assert_eq!(h.build(&pts), Hull6Status::Full);
    assert!((h.volume() - 64.0).abs() < 1e-10);
    assert!((h.max_offset() + 1.0).abs() < 1e-14);
    let wrong: Vec<usize> = (0..pts.len()).filter(|&i| h.is_vertex(i) != (i < 64)).collect();
    assert!(wrong.is_empty(), "{wrong:?}");
    assert!(h.max_violation(&pts) < 1e-13);
    // Workspace reuse gives the same answer.
    let v = h.volume();
    assert_eq!(h.build(&pts), Hull6Status::Full);
    assert_eq!(h.volume(), v);
}

#[test]
fn flat_and_bad_input() {
    let mut h = Hull6::new();
    let mut pts = cross_polytope(1.0);
    for p in &mut pts {
        p[5] = 0.0;
    }
    assert_eq!(h.build(&pts), Hull6Status::Flat);
    assert_eq!(h.build(&[]), Hull6Status::Flat);
    assert_eq!(h.build(&[[f64::NAN; 6]; 8]), Hull6Status::Flat);
    assert_eq!(h.build(&[[0.0; 6]; 9]), Hull6Status::Flat);
    assert_eq!(h.num_facets(), 0);
}
