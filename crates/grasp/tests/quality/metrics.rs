//! Integration tests of `dexplan_grasp::quality`: analytic cases, degenerate
//! grasps, invariances (proptest) and cross-checks between independent methods.

use dexplan_grasp::quality::{
    Contact, ContactModel, GraspMap, WrenchSettings, WrenchSpace, ferrari_canny_epsilon, force_closure_lp,
    is_force_closure, primitive_wrenches,
};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;

fn on_sphere(u: Vector3<f64>, r: f64, model: ContactModel) -> Contact {
    let u = u.normalize();
    Contact::new(Point3::from(u * r), -u, model).unwrap()
}

fn pcwf(mu: f64) -> ContactModel {
    ContactModel::PointWithFriction { mu }
}

/// Six contacts at +-x, +-y, +-z of the unit sphere, 4 cone edges along the axes.
///
/// Contact at `u = s_a e_a` (normal `-u`) with edge tangent `t = s_b e_b` has the
/// primitive wrench `w = [-u + mu t ; mu u x t]` (L = r = 1). The support function
/// `h(d) = max_i d . w_i` of a pure-torque direction `d = [0; tau]`, |tau| = 1, is
/// `mu max_c |tau_c|` (each `u x t = +-e_c` for the third axis c, both signs
/// available), minimised over the unit sphere at `tau = (1,1,1)/sqrt 3`: `mu / sqrt 3`.
/// Force directions `d = [f; 0]` give `h >= max_a |f_a| + mu max_b |f_b| >= (1 + mu)/sqrt 3`,
/// and for `mu <= 1` mixing force and torque components only raises `h` (the force part
/// contributes `|f_a| >= 0` with the sign of `u` free), so `epsilon = mu / sqrt 3`.
#[test]
fn six_axis_contacts_epsilon_is_mu_over_sqrt3() {
    for mu in [0.2, 0.5] {
        let mut contacts = Vec::new();
        for a in 0..3 {
            for s in [-1.0, 1.0] {
                let mut u = Vector3::zeros();
                u[a] = s;
                let t = Vector3::from_fn(|i, _| if i == (a + 1) % 3 { 1.0 } else { 0.0 });
                contacts.push(on_sphere(u, 1.0, pcwf(mu)).with_tangent(t));
            }
        }
        let s = WrenchSettings { cone_edges: 4, ..Default::default() };
        let eps = ferrari_canny_epsilon(&contacts, &s).unwrap();
        assert!((eps - mu / 3f64.sqrt()).abs() < 1e-9, "mu {mu}: eps {eps}");
    }
}

/// Two antipodal contacts on the unit sphere along x. Point contacts cannot resist a
/// torque about x (every primitive wrench has tau_x = 0: flat wrench set), so epsilon
/// is 0. Soft fingers add `+-gamma` about x and close the grasp.
#[test]
fn antipodal_with_and_without_soft_fingers() {
    let s = WrenchSettings::default();
    let hard = [on_sphere(Vector3::x(), 1.0, pcwf(0.5)), on_sphere(-Vector3::x(), 1.0, pcwf(0.5))];
    assert_eq!(ferrari_canny_epsilon(&hard, &s).unwrap(), 0.0);
    assert!(!is_force_closure(&hard, &s).unwrap());
    let soft = ContactModel::SoftFinger { mu: 0.5, torsional_mu: 0.2 };
    let soft = [on_sphere(Vector3::x(), 1.0, soft), on_sphere(-Vector3::x(), 1.0, soft)];
    let eps = ferrari_canny_epsilon(&soft, &s).unwrap();
    assert!(eps > 0.01, "eps {eps}");
    assert!(is_force_closure(&soft, &s).unwrap());
    // The pure torque about x is resisted only by torsion: epsilon <= gamma.
    assert!(eps <= 0.2 + 1e-12);
}

/// Three contacts 120 degrees apart on the equator of the unit sphere, mu = 0.5. Every
/// primitive wrench `[-u + mu t; mu u x t]` has `u` in the xy-plane, so a torque about
/// any axis is reachable, but the normal forces lie in the xy plane: the z-force comes
/// only from friction. The grasp is in force closure; epsilon is positive and bounded
/// above by the support in the +z force direction, `max_i mu |t_i . z| = mu`.
#[test]
fn symmetric_three_finger_grasp() {
    let s = WrenchSettings::default();
    let contacts: Vec<Contact> = (0..3)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 3.0;
            on_sphere(Vector3::new(a.cos(), a.sin(), 0.0), 1.0, pcwf(0.5))
        })
        .collect();
    let eps = ferrari_canny_epsilon(&contacts, &s).unwrap();
    assert!(eps > 0.0 && eps <= 0.5 + 1e-12, "eps {eps}");
    assert!(
        force_closure_lp(WrenchSpace::new(&contacts, &s).unwrap().wrenches(), 1e-7).unwrap().force_closure
    );
}

#[test]
fn degenerate_grasps_are_zero_not_nan() {
    let s = WrenchSettings::default();
    let one = [on_sphere(Vector3::z(), 1.0, pcwf(0.8))];
    // Zero friction: all forces pass through the centre, no torque.
    let frictionless_sphere: Vec<Contact> =
        [Vector3::x(), -Vector3::x(), Vector3::y(), -Vector3::y(), Vector3::z(), -Vector3::z()]
            .iter()
            .map(|u| on_sphere(*u, 1.0, pcwf(0.0)))
            .collect();
    // Collinear contacts with normals along the line.
    let collinear: Vec<Contact> = (0..4)
        .map(|i| {
            Contact::with_friction(Point3::new(i as f64, 0.0, 0.0), Vector3::x() * (-1f64).powi(i), 0.3)
                .unwrap()
        })
        .collect();
    // Coplanar frictionless contacts (planar wrenches only).
    let coplanar: Vec<Contact> = (0..5)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 5.0;
            let p = Point3::new(a.cos(), a.sin(), 0.0);
            Contact::new(p, Vector3::new(-a.sin(), a.cos(), 0.0) - p.coords * 0.5, ContactModel::Frictionless)
                .unwrap()
        })
        .collect();
    for (name, grasp) in [
        ("empty", vec![]),
        ("one contact", one.to_vec()),
        ("frictionless sphere", frictionless_sphere),
        ("collinear", collinear),
        ("coplanar frictionless", coplanar),
    ] {
        let ws = WrenchSpace::new(&grasp, &s).unwrap();
        assert_eq!(ws.epsilon(), 0.0, "{name}");
        assert_eq!(ws.volume(), 0.0, "{name}");
        assert!(!ws.contains_origin(0.0), "{name}");
        assert!(!is_force_closure(&grasp, &s).unwrap(), "{name}");
        let mut w = Vec::new();
        primitive_wrenches(&grasp, &s, &mut w).unwrap();
        assert!(!force_closure_lp(&w, 1e-7).unwrap().force_closure, "{name}");
        let g = GraspMap::new(&grasp, &s).unwrap();
        assert!(g.q_vol().is_finite() && g.isotropy().is_finite(), "{name}");
    }
}

fn unit(v: [f64; 3]) -> Option<Vector3<f64>> {
    let v = Vector3::from(v);
    (v.norm() > 0.1).then(|| v.normalize())
}

/// 3-5 contacts on a sphere of radius 0.05 m, normals pointing roughly inward.
fn grasp_strategy() -> impl Strategy<Value = Vec<(Vector3<f64>, Vector3<f64>, Vector3<f64>)>> {
    prop::collection::vec(
        (
            prop::array::uniform3(-1.0..1.0f64),
            prop::array::uniform3(-0.3..0.3f64),
            prop::array::uniform3(-1.0..1.0f64),
        ),
        3..=5,
    )
    .prop_map(|raw| {
        raw.into_iter()
            .filter_map(|(u, tilt, t)| {
                let u = unit(u)?;
                let n = (-u + Vector3::from(tilt)).normalize();
                Some((u * 0.05, n, Vector3::from(t)))
            })
            .collect()
    })
}

fn make(raw: &[(Vector3<f64>, Vector3<f64>, Vector3<f64>)], mu: f64, iso: &Isometry3<f64>) -> Vec<Contact> {
    raw.iter()
        .map(|(p, n, t)| {
            let c = Contact::with_friction(iso * Point3::from(*p), iso * n, mu).unwrap();
            let t = iso * t;
            if t.cross(&c.normal).norm() > 0.1 {
                c.with_tangent(t)
            } else {
                c.with_tangent(iso * Vector3::x())
            }
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 40, ..ProptestConfig::default() })]

    #[test]
    fn epsilon_invariant_under_rigid_motion(
        raw in grasp_strategy(),
        axis in prop::array::uniform3(-3.0..3.0f64),
        shift in prop::array::uniform3(-1.0..1.0f64),
    ) {
        let iso = Isometry3::from_parts(Translation3::from(Vector3::from(shift)),
            UnitQuaternion::from_scaled_axis(Vector3::from(axis)));
        let base = WrenchSettings { torque_scale: 0.05, ..Default::default() };
        let moved = WrenchSettings { center: iso * base.center, ..base };
        let e0 = ferrari_canny_epsilon(&make(&raw, 0.5, &Isometry3::identity()), &base).unwrap();
        let e1 = ferrari_canny_epsilon(&make(&raw, 0.5, &iso), &moved).unwrap();
        prop_assert!((e0 - e1).abs() <= 1e-9 * (1.0 + e0), "{e0} vs {e1}");
        let g0 = GraspMap::new(&make(&raw, 0.5, &Isometry3::identity()), &base).unwrap();
        let g1 = GraspMap::new(&make(&raw, 0.5, &iso), &moved).unwrap();
        prop_assert!((g0.isotropy() - g1.isotropy()).abs() < 1e-9);
        prop_assert!((g0.q_vol() - g1.q_vol()).abs() <= 1e-9 * (1.0 + g0.q_vol()));
    }

    #[test]
    fn epsilon_monotone_in_friction(raw in grasp_strategy(), mu1 in 0.0..1.0f64, dmu in 0.0..0.5f64) {
        let s = WrenchSettings { torque_scale: 0.05, ..Default::default() };
        let id = Isometry3::identity();
        let e1 = ferrari_canny_epsilon(&make(&raw, mu1, &id), &s).unwrap();
        let e2 = ferrari_canny_epsilon(&make(&raw, mu1 + dmu, &id), &s).unwrap();
        prop_assert!(e1 <= e2 + 1e-9, "mu {mu1}: {e1} > {e2} at mu {}", mu1 + dmu);
    }

    #[test]
    fn q_vol_and_isotropy_match_svd(raw in grasp_strategy(), mu in 0.0..1.0f64) {
        let s = WrenchSettings { torque_scale: 0.05, ..Default::default() };
        let g = GraspMap::new(&make(&raw, mu, &Isometry3::identity()), &s).unwrap();
        // Fewer than six columns (the filter can leave 0-2 contacts): the missing singular
        // values are zero, so isotropy and Q_vol are 0.
        let mut sv: Vec<f64> = if g.matrix().ncols() == 0 {
            Vec::new()
        } else {
            g.matrix().clone().svd(false, false).singular_values.iter().copied().collect()
        };
        sv.resize(6.max(sv.len()), 0.0);
        sv.sort_by(|a, b| b.total_cmp(a));
        let expect = if sv[0] > 0.0 { sv[5] / sv[0] } else { 0.0 };
        let det = (g.matrix() * g.matrix().transpose()).determinant().max(0.0).sqrt();
        if g.q_vol() > 0.0 {
            prop_assert!((g.isotropy() - expect).abs() < 1e-9);
            prop_assert!((g.q_vol() - det).abs() <= 1e-8 * det);
        } else {
            // Rank-deficient (sigma_6 <= 1e-12 sigma_1): isotropy is 0 too.
            prop_assert!(g.isotropy() == 0.0 && expect < 1e-9, "{expect}");
            // det(G G^T) of a rank-deficient G is rounding of about u sigma_1^12.
            prop_assert!(det <= 1e-6 * sv[0].powi(6) + 1e-300, "{det}");
        }
    }

    #[test]
    fn hull_and_lp_agree_on_force_closure(raw in grasp_strategy(), mu in 0.0..1.0f64) {
        let s = WrenchSettings { torque_scale: 0.05, ..Default::default() };
        let ws = WrenchSpace::new(&make(&raw, mu, &Isometry3::identity()), &s).unwrap();
        let lp = force_closure_lp(ws.wrenches(), 1e-7).unwrap();
        let eps = ws.epsilon();
        // Near the boundary both tests are at their tolerances; elsewhere they must agree.
        if eps > 1e-5 || (eps == 0.0 && lp.margin < 1e-9) || ws.hull().is_none() {
            prop_assert_eq!(ws.contains_origin(1e-9), lp.force_closure, "eps {} margin {}", eps, lp.margin);
        }
    }
}
