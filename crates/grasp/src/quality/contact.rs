//! Contacts, contact models and their linearised wrench cones.
//!
//! A contact is a point on the object surface with the unit normal pointing
//! *into* the object (the direction the finger pushes). Its contact model
//! (Murray, Li & Sastry 1994, ref. [69] of the thesis, ch. 5.2) says which
//! wrenches it can transmit:
//!
//! - frictionless: a pure normal force `f_n >= 0`;
//! - point contact with friction (PCWF): forces in the Coulomb cone
//!   `|f_t| <= mu f_n`;
//! - soft finger: PCWF plus a torsional moment about the normal,
//!   `|tau_n| <= gamma f_n`, with `gamma` (metres) the torsional friction
//!   coefficient.
//!
//! For wrench-space metrics the cone is linearised with `m` edges
//! `f_j = n + mu (cos(2 pi j/m) t1 + sin(2 pi j/m) t2)` (unit normal component,
//! so the normal forces of a grasp sum to at most one in the L1 model of
//! Ferrari & Canny 1992, thesis ref. [30]); a soft finger doubles each edge with
//! torsion `+gamma n` and `-gamma n` (exact linearisation of the product set
//! "polygonal cone x torsion interval"). A primitive wrench is
//! `w = [f; (c - o) x f / L]` (soft finger: plus `tau_n n / L` in the torque),
//! with `o` the torque reference point (object centre) and `L` the
//! characteristic length that makes torques commensurate with forces.

use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{GraspError, Result};

/// How a contact transmits wrenches (Murray, Li & Sastry 1994; thesis ref. [69]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum ContactModel {
    /// Normal force only.
    Frictionless,
    /// Point contact with Coulomb friction coefficient `mu` (dimensionless, >= 0).
    PointWithFriction {
        /// Coulomb friction coefficient `mu`.
        mu: f64,
    },
    /// Soft finger: Coulomb friction `mu` plus torsional friction `torsional_mu`
    /// (metres: the largest torsional moment per unit normal force).
    SoftFinger {
        /// Coulomb friction coefficient `mu`.
        mu: f64,
        /// Torsional friction coefficient `gamma` in metres.
        torsional_mu: f64,
    },
}

impl ContactModel {
    /// Number of wrench-basis columns (contact force dimension `d_c`): 1, 3 or 4.
    pub fn basis_dim(&self) -> usize {
        match self {
            ContactModel::Frictionless => 1,
            ContactModel::PointWithFriction { .. } => 3,
            ContactModel::SoftFinger { .. } => 4,
        }
    }

    /// Coulomb coefficient (0 for frictionless).
    pub fn mu(&self) -> f64 {
        match *self {
            ContactModel::Frictionless => 0.0,
            ContactModel::PointWithFriction { mu } | ContactModel::SoftFinger { mu, .. } => mu,
        }
    }

    /// Torsional coefficient in metres (0 unless soft finger).
    pub fn torsional_mu(&self) -> f64 {
        match *self {
            ContactModel::SoftFinger { torsional_mu, .. } => torsional_mu,
            _ => 0.0,
        }
    }

    /// Checks that the coefficients are finite and non-negative.
    pub fn validate(&self) -> Result<()> {
        let (mu, gamma) = (self.mu(), self.torsional_mu());
        if !(mu.is_finite() && mu >= 0.0) {
            return Err(GraspError::invalid(format!(
                "contact model: friction mu = {mu} must be finite and >= 0"
            )));
        }
        if !(gamma.is_finite() && gamma >= 0.0) {
            return Err(GraspError::invalid(format!(
                "contact model: torsional friction = {gamma} m must be finite and >= 0"
            )));
        }
        Ok(())
    }
}

/// A contact on the object surface.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Contact {
    /// Contact point (object or world frame, consistently with the other contacts).
    pub position: Point3<f64>,
    /// Unit normal pointing into the object (the pushing direction).
    pub normal: Vector3<f64>,
    /// Contact model.
    pub model: ContactModel,
    /// Optional first tangent direction of the contact frame (unit, orthogonal to
    /// the normal). `None` picks a deterministic one from the normal; give it
    /// explicitly when the linearised cone must rotate with the grasp.
    pub tangent: Option<Vector3<f64>>,
}

impl Contact {
    /// A contact; the normal is normalised. Errors on a zero or non-finite normal,
    /// a non-finite position or invalid model coefficients.
    ///
    /// ```
    /// use dexplan_grasp::quality::{Contact, ContactModel};
    /// use nalgebra::{Point3, Vector3};
    /// let c = Contact::new(Point3::new(1.0, 0.0, 0.0), Vector3::new(-2.0, 0.0, 0.0),
    ///     ContactModel::PointWithFriction { mu: 0.5 }).unwrap();
    /// assert_eq!(c.normal, Vector3::new(-1.0, 0.0, 0.0));
    /// ```
    pub fn new(position: Point3<f64>, normal: Vector3<f64>, model: ContactModel) -> Result<Self> {
        model.validate()?;
        if !position.coords.iter().all(|v| v.is_finite()) {
            return Err(GraspError::invalid(format!("contact position {position} is not finite")));
        }
        let norm = normal.norm();
        if !(norm.is_finite() && norm > 1e-12) {
            return Err(GraspError::invalid(format!("contact normal {normal} is zero or not finite")));
        }
        Ok(Contact { position, normal: normal / norm, model, tangent: None })
    }

    /// Point contact with friction `mu`.
    pub fn with_friction(position: Point3<f64>, normal: Vector3<f64>, mu: f64) -> Result<Self> {
        Contact::new(position, normal, ContactModel::PointWithFriction { mu })
    }

    /// Sets the first tangent direction (projected onto the tangent plane and
    /// normalised; ignored if it is parallel to the normal).
    pub fn with_tangent(mut self, tangent: Vector3<f64>) -> Self {
        let t = tangent - self.normal * self.normal.dot(&tangent);
        let n = t.norm();
        self.tangent = (n.is_finite() && n > 1e-9).then(|| t / n);
        self
    }

    /// Checks the contact's invariants (unit finite normal, finite position, valid model).
    pub fn validate(&self, index: usize) -> Result<()> {
        self.model.validate().map_err(|e| GraspError::invalid(format!("contact {index}: {e}")))?;
        let ok = self.position.coords.iter().chain(self.normal.iter()).all(|v| v.is_finite())
            && (self.normal.norm() - 1.0).abs() < 1e-6;
        if !ok {
            return Err(GraspError::invalid(format!(
                "contact {index}: position {} / normal {} must be finite with a unit normal",
                self.position, self.normal
            )));
        }
        Ok(())
    }

    /// Orthonormal tangents `(t1, t2)` with `t1 x t2 = n`.
    pub fn tangents(&self) -> (Vector3<f64>, Vector3<f64>) {
        let n = self.normal;
        let t1 = self.tangent.unwrap_or_else(|| {
            let a = if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
            (a - n * n.dot(&a)).normalize()
        });
        (t1, n.cross(&t1))
    }
}

/// Frame of the wrench space: torque reference point and torque scaling.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WrenchSettings {
    /// Number of friction-cone edges `m` of the linearisation (default 8, the
    /// usual choice for Ferrari-Canny; thesis ch. 7 uses a pyramid approximation too).
    pub cone_edges: usize,
    /// Characteristic length `L` in metres: torques are divided by it. Default 1 m
    /// (torques in N·m compared with forces in N unscaled); for a comparable
    /// weighting pass the object's largest distance from its centre, see
    /// [`characteristic_length`].
    pub torque_scale: f64,
    /// Torque reference point `o` (the object's centre of mass), default origin.
    pub center: Point3<f64>,
}

impl Default for WrenchSettings {
    fn default() -> Self {
        WrenchSettings { cone_edges: 8, torque_scale: 1.0, center: Point3::origin() }
    }
}

impl WrenchSettings {
    /// Checks `cone_edges >= 3` and a positive finite torque scale / finite centre.
    pub fn validate(&self) -> Result<()> {
        if self.cone_edges < 3 {
            return Err(GraspError::invalid(format!(
                "wrench settings: cone_edges = {} must be at least 3",
                self.cone_edges
            )));
        }
        if !(self.torque_scale.is_finite() && self.torque_scale > 0.0) {
            return Err(GraspError::invalid(format!(
                "wrench settings: torque_scale = {} must be finite and > 0",
                self.torque_scale
            )));
        }
        if !self.center.coords.iter().all(|v| v.is_finite()) {
            return Err(GraspError::invalid("wrench settings: center is not finite"));
        }
        Ok(())
    }
}

/// Largest distance of `points` from `center` (0 for no points): the torque
/// scale `L` that bounds `|r x f| / L <= |f|` for every point on the object.
pub fn characteristic_length(points: &[Point3<f64>], center: &Point3<f64>) -> f64 {
    points.iter().map(|p| (p - center).norm()).fold(0.0, f64::max)
}

/// Number of primitive wrenches a contact contributes.
pub fn primitive_count(contact: &Contact, cone_edges: usize) -> usize {
    match contact.model {
        ContactModel::Frictionless => 1,
        ContactModel::PointWithFriction { .. } => cone_edges,
        ContactModel::SoftFinger { .. } => 2 * cone_edges,
    }
}

/// Number of primitive wrenches of each contact ([`primitive_wrenches`] writes
/// them in contact order): 1 frictionless, `m` with friction, `2m` soft.
pub(crate) fn primitive_counts(contacts: &[Contact], settings: &WrenchSettings) -> Vec<usize> {
    let m = settings.cone_edges;
    contacts
        .iter()
        .map(|c| match c.model {
            ContactModel::Frictionless => 1,
            ContactModel::PointWithFriction { .. } => m,
            ContactModel::SoftFinger { .. } => 2 * m,
        })
        .collect()
}

/// Appends the primitive wrenches of all contacts to `out` (cleared first), in
/// contact order. Validates contacts and settings.
pub fn primitive_wrenches(
    contacts: &[Contact],
    settings: &WrenchSettings,
    out: &mut Vec<[f64; 6]>,
) -> Result<()> {
    settings.validate()?;
    out.clear();
    for (i, c) in contacts.iter().enumerate() {
        c.validate(i)?;
    }
    let inv_l = 1.0 / settings.torque_scale;
    let m = settings.cone_edges;
    for c in contacts {
        let r = c.position - settings.center;
        let n = c.normal;
        let push = |out: &mut Vec<[f64; 6]>, f: Vector3<f64>, torsion: f64| {
            let tau = (r.cross(&f) + n * torsion) * inv_l;
            out.push([f.x, f.y, f.z, tau.x, tau.y, tau.z]);
        };
        match c.model {
            ContactModel::Frictionless => push(out, n, 0.0),
            ContactModel::PointWithFriction { mu } | ContactModel::SoftFinger { mu, .. } => {
                let gamma = c.model.torsional_mu();
                let soft = matches!(c.model, ContactModel::SoftFinger { .. });
                let (t1, t2) = c.tangents();
                for j in 0..m {
                    let th = std::f64::consts::TAU * j as f64 / m as f64;
                    let f = n + (t1 * th.cos() + t2 * th.sin()) * mu;
                    if soft {
                        push(out, f, gamma);
                        push(out, f, -gamma);
                    } else {
                        push(out, f, 0.0);
                    }
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tangents_are_orthonormal_and_right_handed() {
        for n in [Vector3::x(), Vector3::y(), Vector3::new(1.0, 2.0, -3.0)] {
            let c = Contact::with_friction(Point3::origin(), n, 0.3).unwrap();
            let (t1, t2) = c.tangents();
            assert!(t1.dot(&c.normal).abs() < 1e-12 && t2.dot(&c.normal).abs() < 1e-12);
            assert!((t1.cross(&t2) - c.normal).norm() < 1e-12);
        }
    }

    #[test]
    fn primitive_wrench_torque_is_r_cross_f_over_l() {
        let c = Contact::with_friction(Point3::new(0.0, 0.0, 2.0), -Vector3::z(), 0.0).unwrap();
        let s = WrenchSettings { cone_edges: 4, torque_scale: 2.0, center: Point3::new(1.0, 0.0, 0.0) };
        let mut w = Vec::new();
        primitive_wrenches(&[c], &s, &mut w).unwrap();
        assert_eq!(w.len(), 4);
        // r = (-1, 0, 2), f = (0, 0, -1): r x f = (0, -1, 0); / L = (0, -0.5, 0).
        for wi in &w {
            assert!((wi[4] + 0.5).abs() < 1e-12 && wi[3].abs() < 1e-12 && wi[5].abs() < 1e-12);
        }
    }

    #[test]
    fn invalid_input_is_an_error() {
        assert!(Contact::with_friction(Point3::origin(), Vector3::zeros(), 0.5).is_err());
        assert!(Contact::with_friction(Point3::origin(), Vector3::x(), -0.1).is_err());
        assert!(Contact::with_friction(Point3::new(f64::NAN, 0.0, 0.0), Vector3::x(), 0.1).is_err());
        let c = Contact::with_friction(Point3::origin(), Vector3::x(), 0.5).unwrap();
        let s = WrenchSettings { cone_edges: 2, ..Default::default() };
        assert!(primitive_wrenches(&[c], &s, &mut Vec::new()).is_err());
    }
}
