//! The fast ranking metric `Q_gsp` (thesis ch. 6, eq. 6.13).
//!
//! From the grasp wrench space `P` (convex hull of the soft-finger primitive
//! wrenches of the extracted contacts) the thesis computes three features:
//! `Q_in`, 1 if the origin is inside `P` (resists any small disturbance), else 0;
//! `Q_vol`, the volume of `P`; and `Q_cond`, the condition number of `W W^T`
//! with `W in R^{6 x N_p}` the matrix of the hull vertices. They are combined as
//!
//! `Q_gsp = Q_vol + 3 / Q_cond + 11 Q_in`   (6.13)
//!
//! with weights regressed by the thesis on the Ferrari-Canny metric. A flat wrench
//! set (no 6-D hull) has `Q_in = 0`, `Q_vol = 0` and `Q_cond = inf` (`3/Q_cond = 0`).

use nalgebra::{Matrix6, Point3, SymmetricEigen, Vector3, Vector6};

use super::contact::{Contact, WrenchSettings, primitive_wrenches};
use super::epsilon::{QualityScratch, WrenchSpace};
use super::extraction::{ContactExtractor, ExtractionSettings};
use super::force_closure::DEFAULT_HULL_TOL;
use super::hull::summarize;
use crate::error::Result;

/// Weights of eq. 6.13.
pub const W_COND: f64 = 3.0;
/// Weight of `Q_in` in eq. 6.13.
pub const W_IN: f64 = 11.0;

/// Settings of [`gsp_quality`] and [`GspSettings::evaluate_hand`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GspSettings {
    /// Wrench-space frame (cone edges, torque scale, centre).
    pub wrench: WrenchSettings,
    /// Contact extraction (only for [`GspSettings::evaluate_hand`]).
    pub extraction: ExtractionSettings,
}

/// The features and value of eq. 6.13.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GspQuality {
    /// `Q_in`: origin strictly inside the wrench space (force closure).
    pub q_in: bool,
    /// `Q_vol`: 6-D volume of the wrench space.
    pub q_vol: f64,
    /// `Q_cond`: condition number of `W W^T` (>= 1; infinite when singular or flat).
    pub q_cond: f64,
    /// `Q_gsp = Q_vol + 3/Q_cond + 11 Q_in`.
    pub q_gsp: f64,
    /// Number of contacts the wrench space was built from.
    pub contacts: usize,
}

impl GspQuality {
    fn flat(contacts: usize) -> Self {
        GspQuality { q_in: false, q_vol: 0.0, q_cond: f64::INFINITY, q_gsp: 0.0, contacts }
    }
}

/// `Q_gsp` of given contacts (their own contact models; the thesis uses soft fingers).
///
/// ```
/// use dexplan_grasp::quality::{Contact, ContactModel, WrenchSettings, gsp_quality};
/// use nalgebra::{Point3, Vector3};
/// let soft = ContactModel::SoftFinger { mu: 0.5, torsional_mu: 0.01 };
/// let a = Contact::new(Point3::new(0.05, 0.0, 0.0), -Vector3::x(), soft).unwrap();
/// let b = Contact::new(Point3::new(-0.05, 0.0, 0.0), Vector3::x(), soft).unwrap();
/// let s = WrenchSettings { torque_scale: 0.05, ..Default::default() };
/// let q = gsp_quality(&[a, b], &s).unwrap();
/// assert!(q.q_in && q.q_gsp > 11.0);
/// ```
pub fn gsp_quality(contacts: &[Contact], settings: &WrenchSettings) -> Result<GspQuality> {
    gsp_quality_with(contacts, settings, &mut QualityScratch::new())
}

/// [`gsp_quality`] with caller-owned buffers (allocation-free once they have grown).
pub fn gsp_quality_with(
    contacts: &[Contact],
    settings: &WrenchSettings,
    scratch: &mut QualityScratch,
) -> Result<GspQuality> {
    primitive_wrenches(contacts, settings, &mut scratch.wrenches)?;
    let wrenches = &scratch.wrenches;
    let Some(hull) = summarize(wrenches, &mut scratch.hull) else {
        return Ok(GspQuality::flat(contacts.len()));
    };
    let vertices = (0..wrenches.len()).filter(|&i| hull.is_vertex(i));
    Ok(GspQuality::combine(hull.max_offset(), hull.volume(), vertices.map(|i| &wrenches[i]), contacts.len()))
}

impl GspQuality {
    /// `Q_gsp` of a wrench space that is already built (e.g. for epsilon and volume
    /// too): the same value as [`gsp_quality`] on the contacts it was built from,
    /// without a second hull.
    ///
    /// ```
    /// use dexplan_grasp::quality::{Contact, ContactModel, GspQuality, WrenchSettings, WrenchSpace, gsp_quality};
    /// use nalgebra::{Point3, Vector3};
    /// let soft = ContactModel::SoftFinger { mu: 0.5, torsional_mu: 0.01 };
    /// let c = [Contact::new(Point3::new(0.05, 0.0, 0.0), -Vector3::x(), soft).unwrap(),
    ///          Contact::new(Point3::new(-0.05, 0.0, 0.0), Vector3::x(), soft).unwrap()];
    /// let s = WrenchSettings { torque_scale: 0.05, ..Default::default() };
    /// let space = WrenchSpace::new(&c, &s).unwrap();
    /// let q = GspQuality::of_space(&space, c.len());
    /// assert!((q.q_gsp - gsp_quality(&c, &s).unwrap().q_gsp).abs() < 1e-12);
    /// ```
    pub fn of_space(space: &WrenchSpace, contacts: usize) -> GspQuality {
        let Some(hull) = space.hull() else { return GspQuality::flat(contacts) };
        let vertices = hull.vertices().iter().map(|&i| &space.wrenches()[i]);
        GspQuality::combine(hull.max_offset(), hull.volume(), vertices, contacts)
    }

    /// Eq. 6.13 from the hull's largest facet offset, volume and vertices.
    fn combine<'w>(
        max_offset: f64,
        q_vol: f64,
        vertices: impl Iterator<Item = &'w [f64; 6]>,
        contacts: usize,
    ) -> GspQuality {
        let q_in = max_offset < -DEFAULT_HULL_TOL;
        let mut wwt = Matrix6::zeros();
        for w in vertices {
            let w = Vector6::from_column_slice(w);
            wwt.syger(1.0, &w, &w, 1.0);
        }
        let eig = SymmetricEigen::new(wwt).eigenvalues;
        let (lo, hi) = eig.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        let inv_cond = if hi > 0.0 && lo > 0.0 { lo / hi } else { 0.0 };
        let q_cond = if inv_cond > 0.0 { 1.0 / inv_cond } else { f64::INFINITY };
        let q_gsp = q_vol + W_COND * inv_cond + if q_in { W_IN } else { 0.0 };
        GspQuality { q_in, q_vol, q_cond, q_gsp, contacts }
    }
}

impl GspSettings {
    /// Full thesis pipeline: extract contacts of the posed hand surface on the
    /// object (see [`super::extraction`]) and evaluate eq. 6.13.
    pub fn evaluate_hand(
        &self,
        object: &ContactExtractor,
        hand_points: &[Point3<f64>],
        hand_normals: &[Vector3<f64>],
        link_ids: &[usize],
    ) -> Result<GspQuality> {
        let contacts = object.extract(hand_points, hand_normals, link_ids, &self.extraction)?;
        gsp_quality(&contacts, &self.wrench)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quality::ContactModel;

    #[test]
    fn flat_and_empty_grasps_score_zero() {
        let q = gsp_quality(&[], &WrenchSettings::default()).unwrap();
        assert_eq!(q.q_gsp, 0.0);
        let c = Contact::new(Point3::new(1.0, 0.0, 0.0), -Vector3::x(), ContactModel::Frictionless).unwrap();
        let q = gsp_quality(&[c, c, c], &WrenchSettings::default()).unwrap();
        assert!(!q.q_in && q.q_vol == 0.0 && q.q_gsp == 0.0 && q.q_cond.is_infinite());
    }

    #[test]
    fn soft_antipodal_is_better_than_hard_antipodal() {
        let mk = |model| {
            [
                Contact::new(Point3::new(0.05, 0.0, 0.0), -Vector3::x(), model).unwrap(),
                Contact::new(Point3::new(-0.05, 0.0, 0.0), Vector3::x(), model).unwrap(),
            ]
        };
        let s = WrenchSettings { torque_scale: 0.05, ..Default::default() };
        let soft = gsp_quality(&mk(ContactModel::SoftFinger { mu: 0.5, torsional_mu: 0.01 }), &s).unwrap();
        let hard = gsp_quality(&mk(ContactModel::PointWithFriction { mu: 0.5 }), &s).unwrap();
        assert!(soft.q_in && !hard.q_in);
        assert!(soft.q_gsp > hard.q_gsp + 10.0);
        assert!(soft.q_cond >= 1.0 && soft.q_vol > 0.0);
        let expect = soft.q_vol + 3.0 / soft.q_cond + 11.0;
        assert!((soft.q_gsp - expect).abs() < 1e-9);
    }

    #[test]
    fn a_built_wrench_space_gives_the_same_quality() {
        let s = WrenchSettings { torque_scale: 0.05, ..Default::default() };
        let soft = ContactModel::SoftFinger { mu: 0.5, torsional_mu: 0.005 };
        let contacts: Vec<Contact> = [[1.0, 0.0, 0.1], [-0.5, 0.87, -0.1], [-0.5, -0.87, 0.05]]
            .iter()
            .map(|d| {
                let p = Vector3::new(d[0], d[1], d[2]).normalize() * 0.05;
                Contact::new(Point3::from(p), -p, soft).unwrap()
            })
            .collect();
        for k in [1, 2, 3] {
            let direct = gsp_quality(&contacts[..k], &s).unwrap();
            let space = WrenchSpace::new(&contacts[..k], &s).unwrap();
            let reused = GspQuality::of_space(&space, k);
            assert_eq!(direct.q_in, reused.q_in, "{k} contacts");
            assert!((direct.q_vol - reused.q_vol).abs() <= 1e-12 * direct.q_vol.max(1e-300), "{k} contacts");
            assert!((direct.q_gsp - reused.q_gsp).abs() < 1e-9, "{direct:?} {reused:?}");
        }
        assert!(GspQuality::of_space(&WrenchSpace::new(&contacts, &s).unwrap(), 3).q_in);
    }
}
