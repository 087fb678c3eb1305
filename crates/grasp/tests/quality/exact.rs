//! Exact-cone force closure (`quality::exact_cone`): analytic friction thresholds,
//! soft vs hard fingers, and agreement with the linearised LP as the cone edges grow.

use dexplan_geometry::random::rng_from_seed;
use dexplan_grasp::quality::exact_cone::{DEFAULT_SOCP_DELTA, force_closure_exact};
use dexplan_grasp::quality::{Contact, ContactModel, WrenchSettings, is_force_closure_lp};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rand::RngExt;

fn exact(contacts: &[Contact], s: &WrenchSettings) -> bool {
    force_closure_exact(contacts, s, DEFAULT_SOCP_DELTA).unwrap().force_closure
}

fn lp(contacts: &[Contact], edges: usize) -> bool {
    let s = WrenchSettings { cone_edges: edges, ..Default::default() };
    is_force_closure_lp(contacts, &s).unwrap().force_closure
}

/// Two contacts at `(-1, 0, 0)` and `(1, 0, 0)` whose normals lean by `alpha` from the line
/// joining them: `n = (+-cos a, sin a, 0)`. Balancing forces must be equal and opposite along
/// the line (any torsion or off-line force only adds tangential load), so the tangential/normal
/// ratio is at least `tan a` and the soft pair is in force closure iff `mu > tan a`.
fn leaning_pair(alpha: f64, model: ContactModel) -> [Contact; 2] {
    let (c, s) = (alpha.cos(), alpha.sin());
    [
        Contact::new(Point3::new(-1.0, 0.0, 0.0), Vector3::new(c, s, 0.0), model).unwrap(),
        Contact::new(Point3::new(1.0, 0.0, 0.0), Vector3::new(-c, s, 0.0), model).unwrap(),
    ]
}

#[test]
fn soft_pair_friction_threshold_is_tan_alpha() {
    let s = WrenchSettings::default();
    for alpha in [0.1f64, 0.3, 0.6] {
        let t = alpha.tan();
        let soft = |mu| ContactModel::SoftFinger { mu, torsional_mu: 0.05 };
        assert!(exact(&leaning_pair(alpha, soft(1.03 * t)), &s), "alpha {alpha}: mu above tan alpha");
        assert!(!exact(&leaning_pair(alpha, soft(0.97 * t)), &s), "alpha {alpha}: mu below tan alpha");
        // Point contacts never resist the torque about the joining line, whatever the friction.
        let hard = ContactModel::PointWithFriction { mu: 3.0 * t };
        let r = force_closure_exact(&leaning_pair(alpha, hard), &s, DEFAULT_SOCP_DELTA).unwrap();
        assert!(!r.force_closure && r.rank_ratio < 1e-9, "{r:?}");
    }
    // Without torsional friction, or without Coulomb friction, a soft pair is a hard pair or worse.
    let no_torsion = ContactModel::SoftFinger { mu: 0.5, torsional_mu: 0.0 };
    assert!(!exact(&leaning_pair(0.0, no_torsion), &s));
    let no_friction = ContactModel::SoftFinger { mu: 0.0, torsional_mu: 0.05 };
    assert!(!exact(&leaning_pair(0.0, no_friction), &s));
}

/// Three contacts 120 degrees apart on the latitude `theta` of the unit sphere, normals to the
/// centre. Every admissible force has an upward component at most `f_n (mu cos t - sin t)`, so
/// the forces can only balance strictly inside the cones iff `mu > tan theta` (exact cone).
/// The m-edge pyramid whose edges straddle the meridian by `pi/m` reaches only
/// `mu cos(pi/m)` upwards: the linearised LP needs `mu cos(pi/m) > tan theta`.
fn latitude_grasp(theta: f64, mu: f64, edges: usize) -> Vec<Contact> {
    (0..3)
        .map(|k| {
            let phi = std::f64::consts::TAU * k as f64 / 3.0;
            let (ct, st, cp, sp) = (theta.cos(), theta.sin(), phi.cos(), phi.sin());
            let p = Point3::new(ct * cp, ct * sp, st);
            let north = Vector3::new(-st * cp, -st * sp, ct);
            let east = Vector3::new(-sp, cp, 0.0);
            let h = std::f64::consts::PI / edges as f64;
            Contact::with_friction(p, -p.coords, mu).unwrap().with_tangent(north * h.cos() + east * h.sin())
        })
        .collect()
}

#[test]
fn three_finger_sphere_grasp_threshold_and_linearisation() {
    let s = WrenchSettings::default();
    let theta = 20f64.to_radians();
    let t = theta.tan();
    // Exact cone: the threshold is tan theta.
    assert!(exact(&latitude_grasp(theta, 1.03 * t, 8), &s));
    assert!(!exact(&latitude_grasp(theta, 0.97 * t, 8), &s));
    // On the equator any friction closes the grasp, none does not.
    assert!(exact(&latitude_grasp(0.0, 0.05, 8), &s));
    assert!(!exact(&latitude_grasp(0.0, 0.0, 8), &s));
    // The 8-edge pyramid is conservative (cos(pi/8) = 0.924), the 64-edge one is not (0.9988).
    assert!(!lp(&latitude_grasp(theta, 1.03 * t, 8), 8));
    assert!(lp(&latitude_grasp(theta, 1.03 * t, 64), 64));
    assert!(!lp(&latitude_grasp(theta, 0.97 * t, 64), 64));
}

#[test]
fn margin_grows_with_friction_and_is_rigid_motion_invariant() {
    let theta = 10f64.to_radians();
    let s = WrenchSettings::default();
    let margins: Vec<f64> = [0.2, 0.4, 0.8, 1.6]
        .iter()
        .map(|&mu| force_closure_exact(&latitude_grasp(theta, mu, 8), &s, DEFAULT_SOCP_DELTA).unwrap().margin)
        .collect();
    assert!(margins.windows(2).all(|w| w[1] > w[0]), "{margins:?}");
    let iso = Isometry3::from_parts(
        Translation3::new(0.3, -1.2, 0.7),
        UnitQuaternion::from_euler_angles(0.4, -0.9, 2.1),
    );
    let grasp = latitude_grasp(theta, 0.4, 8);
    let moved: Vec<Contact> = grasp
        .iter()
        .map(|c| Contact::with_friction(iso * c.position, iso * c.normal, 0.4).unwrap())
        .collect();
    let a = force_closure_exact(&grasp, &s, DEFAULT_SOCP_DELTA).unwrap();
    let moved_s = WrenchSettings { center: iso * Point3::origin(), ..s };
    let b = force_closure_exact(&moved, &moved_s, DEFAULT_SOCP_DELTA).unwrap();
    assert!(a.force_closure && b.force_closure);
    assert!((a.margin - b.margin).abs() < 1e-6 && (a.rank_ratio - b.rank_ratio).abs() < 1e-9, "{a:?} {b:?}");
}

/// Random 2- to 4-contact grasps on a sphere-like object. The m-edge pyramid is inscribed in
/// the Coulomb cone (soft fingers: pyramid x torsion interval inside Coulomb cone x torsion
/// bound) and the pyramids for m = 4, 8, ..., 64 are nested, so LP(m) => LP(2m) => exact, and
/// the number of grasps on which they disagree shrinks with m.
fn check_linearised_implies_exact(
    seed: u64,
    contacts_of: impl Fn(usize) -> usize,
    model: impl Fn(f64) -> ContactModel,
) -> usize {
    let mut rng = rng_from_seed(seed);
    let edges = [4usize, 8, 16, 32, 64];
    let mut disagree = [0usize; 5];
    let mut exact_count = 0;
    for g in 0..120 {
        let k = contacts_of(g);
        let m = model(rng.random_range(0.15..0.9));
        let contacts: Vec<Contact> = (0..k)
            .map(|_| {
                let u = Vector3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                )
                .normalize();
                let tilt = Vector3::new(rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2), 0.0);
                let t = Vector3::new(rng.random_range(-1.0..1.0), 1.0, rng.random_range(-1.0..1.0));
                Contact::new(Point3::from(u), -(u + tilt), m).unwrap().with_tangent(t)
            })
            .collect();
        let ex = exact(&contacts, &WrenchSettings::default());
        exact_count += usize::from(ex);
        let verdicts: Vec<bool> = edges.iter().map(|&m| lp(&contacts, m)).collect();
        for (i, &v) in verdicts.iter().enumerate() {
            assert!(!v || ex, "grasp {g}: LP with {} edges in force closure, exact cone not", edges[i]);
            if i + 1 < verdicts.len() {
                assert!(!v || verdicts[i + 1], "grasp {g}: {} edges FC but {} not", edges[i], edges[i + 1]);
            }
            disagree[i] += usize::from(v != ex);
        }
    }
    assert!(exact_count > 20 && exact_count < 110, "exact force closures {exact_count} of 120");
    assert!(disagree.windows(2).all(|w| w[1] <= w[0]), "{disagree:?}");
    assert!(disagree[0] > disagree[4], "{disagree:?}");
    assert!(disagree[4] <= 2, "{disagree:?}");
    exact_count
}

#[test]
fn linearised_force_closure_implies_exact_and_converges() {
    check_linearised_implies_exact(11, |g| 3 + g % 2, |mu| ContactModel::PointWithFriction { mu });
}

#[test]
fn linearised_soft_fingers_imply_exact_and_converge() {
    // Two soft fingers can close a grasp (torsion about their axis); 2-3 contacts.
    let soft = |mu| ContactModel::SoftFinger { mu, torsional_mu: 0.1 };
    let closed = check_linearised_implies_exact(12, |g| 2 + g % 2, soft);
    eprintln!("soft exact force closures: {closed} of 120");
}
