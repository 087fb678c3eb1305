//! The specialised 6-D hull (`quality::hull6`) against the Qhull reference on
//! random and degenerate wrench sets: facet offsets (epsilon), volume, vertices,
//! force-closure verdicts, and how often the Qhull fallback is needed.
use dexplan_geometry::random::rng_from_seed;
use dexplan_grasp::quality::hull::is_full_dimensional;
use dexplan_grasp::quality::{
    Contact, ContactModel, Hull6, Hull6Status, WrenchHull, WrenchSettings, primitive_wrenches,
};
use nalgebra::{Point3, Vector3};
use rand::{Rng, RngExt};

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

#[test]
fn agrees_with_qhull_on_random_grasps() {
    let mut rng = rng_from_seed(42);
    let mut ws = Hull6::new();
    let (mut full, mut failed, mut fc) = (0, 0, 0);
    let mut w = Vec::new();
    for i in 0..1500 {
        let (contacts, settings) = random_grasp(&mut rng);
        primitive_wrenches(&contacts, &settings, &mut w).unwrap();
        let reference = WrenchHull::qhull(&w);
        if !is_full_dimensional(&w) {
            assert!(reference.is_none(), "grasp {i}");
            continue;
        }
        let status = ws.build(&w);
        if status == Hull6Status::Failed {
            failed += 1;
            continue;
        }
        assert_eq!(status, Hull6Status::Full, "grasp {i}");
        let reference = reference.expect("qhull hull of a full-dimensional set");
        full += 1;
        let viol = ws.max_violation(&w);
        assert!(viol < 1e-11, "grasp {i}: a point {viol:e} above a facet");
        let (ours, theirs) = (-ws.max_offset(), -reference.max_offset());
        let mut depth = Hull6::new();
        assert_eq!(depth.build_depth_only(&w), Hull6Status::Full, "grasp {i}");
        // Same largest offset when the origin is inside (or on the boundary; up
        // to rounding: a flat face may be triangulated differently); outside,
        // only its sign is meaningful.
        let d = -depth.max_offset();
        if ours > 1e-12 {
            assert!(d == ours || rel(d, ours) < 1e-12, "grasp {i}: depth-only build {d} vs {ours}");
        } else if ours < -1e-12 {
            assert!(d < 0.0, "grasp {i}: depth-only build {d} vs {ours}");
        } else {
            assert!(d.abs() < 1e-12, "grasp {i}: depth-only build {d} vs {ours} (origin on the boundary)");
        }
        if ours > 1e-9 && theirs > 1e-9 {
            fc += 1;
            assert!(rel(ours, theirs) < 1e-9, "grasp {i}: epsilon {ours} vs qhull {theirs}");
        } else {
            assert!(ours <= 1e-9 && theirs <= 1e-9, "grasp {i}: depth {ours} vs {theirs}");
            assert!(ours.max(0.0) < 1e-12 && theirs.max(0.0) < 1e-11, "grasp {i}: boundary origin");
        }
        assert!(
            rel(ws.volume(), reference.volume()) < 1e-9,
            "grasp {i}: volume {} vs {} joggled {}",
            ws.volume(),
            reference.volume(),
            reference.joggled()
        );
        if !reference.joggled() {
            let ours_v: Vec<usize> = (0..w.len()).filter(|&j| ws.is_vertex(j)).collect();
            assert_eq!(ours_v, reference.vertices(), "grasp {i}: vertices");
        }
    }
    eprintln!("full {full}, force closure {fc}, fallback to qhull {failed}");
    assert!(full > 1000 && fc > 300, "full {full}, fc {fc}");
    assert!(failed * 100 <= 3 * full, "fallback rate too high: {failed} of {}", full + failed);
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
