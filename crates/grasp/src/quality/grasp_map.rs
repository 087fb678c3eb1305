//! Grasp map `G`, hand Jacobian `J_h`, and the metrics derived from `G`.
//!
//! Thesis ch. 4 (eq. 4.6) and ch. 7 (eqs. 7.1-7.2) use the grasp map
//! `G in R^{6 x d_c n_c}` and hand Jacobian `J_h in R^{d_c n_c x n_q}` of Murray,
//! Li & Sastry (thesis ref. [69]) with `G^T V_o = J_h q_dot`. Contact `i` has the
//! frame `R_i = [t1 t2 n]` (normal into the object) and wrench basis `B_i`
//! (frictionless: `n`; point with friction: `t1, t2, n`; soft finger: plus a
//! torsion about `n`), so its block is
//! `G_i = [R_i B_f ; ((c_i - o) x R_i B_f) / L  +  n B_tau / L]`,
//! torques divided by the characteristic length `L` of [`WrenchSettings`].
//! With `L != 1` the relation reads `G^T [v; L w] = J_h q_dot`.
//!
//! Metrics of ch. 4, Fig. 4.9: wrench volume `Q_vol = sqrt(det(G G^T))`
//! (ref. [53]) and isotropy `Q_iso = sigma_min(G) / sigma_max(G)` (ref. [42]).

use nalgebra::{DMatrix, Matrix6};

use super::contact::{Contact, ContactModel, WrenchSettings};
use crate::error::{GraspError, Result};

/// The grasp map of a set of contacts (6 rows, one column per contact-force component).
#[derive(Debug, Clone, PartialEq)]
pub struct GraspMap {
    matrix: DMatrix<f64>,
}

impl GraspMap {
    /// Builds `G` (see the module docs).
    ///
    /// ```
    /// use dexplan_grasp::quality::{Contact, GraspMap, WrenchSettings};
    /// use nalgebra::{Point3, Vector3};
    /// let c = Contact::with_friction(Point3::new(1.0, 0.0, 0.0), -Vector3::x(), 0.5).unwrap();
    /// let g = GraspMap::new(&[c], &WrenchSettings::default()).unwrap();
    /// assert_eq!(g.matrix().shape(), (6, 3));
    /// assert_eq!(g.q_vol(), 0.0); // rank 3 < 6
    /// ```
    pub fn new(contacts: &[Contact], settings: &WrenchSettings) -> Result<Self> {
        settings.validate()?;
        for (i, c) in contacts.iter().enumerate() {
            c.validate(i)?;
        }
        let cols: usize = contacts.iter().map(|c| c.model.basis_dim()).sum();
        let mut g = DMatrix::zeros(6, cols);
        let inv_l = 1.0 / settings.torque_scale;
        let mut k = 0;
        for c in contacts {
            let r = c.position - settings.center;
            let (t1, t2) = c.tangents();
            let n = c.normal;
            let forces: &[_] = match c.model {
                ContactModel::Frictionless => &[n],
                _ => &[t1, t2, n],
            };
            for f in forces {
                let tau = r.cross(f) * inv_l;
                g.fixed_view_mut::<3, 1>(0, k).copy_from(f);
                g.fixed_view_mut::<3, 1>(3, k).copy_from(&tau);
                k += 1;
            }
            if matches!(c.model, ContactModel::SoftFinger { .. }) {
                g.fixed_view_mut::<3, 1>(3, k).copy_from(&(n * inv_l));
                k += 1;
            }
        }
        Ok(GraspMap { matrix: g })
    }

    /// The matrix `G`.
    pub fn matrix(&self) -> &DMatrix<f64> {
        &self.matrix
    }

    /// `G G^T` (6x6, symmetric positive semi-definite).
    pub fn gram(&self) -> Matrix6<f64> {
        let mut m = Matrix6::zeros();
        for col in self.matrix.column_iter() {
            for r in 0..6 {
                for s in 0..6 {
                    m[(r, s)] += col[r] * col[s];
                }
            }
        }
        m
    }

    /// Singular values of `G`, descending (six values; zeros when rank-deficient).
    /// Computed by an SVD of `G` itself, not from the eigenvalues of `G G^T`: those
    /// would put rounding of about `sqrt(u) sigma_1` (1e-8 relative) into the singular
    /// values that should be 0, and make [`Self::isotropy`] and [`Self::q_vol`] of
    /// rank-deficient grasps noise instead of 0.
    pub fn singular_values(&self) -> [f64; 6] {
        let mut s = [0.0; 6];
        if self.matrix.ncols() > 0 {
            let sv = self.matrix.clone().svd(false, false).singular_values;
            for (o, &v) in s.iter_mut().zip(sv.iter()) {
                *o = v.max(0.0);
            }
        }
        s.sort_by(|a, b| b.total_cmp(a));
        s
    }

    /// Wrench volume `Q_vol = sqrt(det(G G^T))` = product of the singular values
    /// (thesis Fig. 4.9(c)); 0 when `G` has rank < 6 (`sigma_6 <= RANK_TOL sigma_1`).
    pub fn q_vol(&self) -> f64 {
        let s = self.singular_values();
        if s[5] <= RANK_TOL * s[0] { 0.0 } else { s.iter().product() }
    }

    /// Isotropy `Q_iso = sigma_min(G) / sigma_max(G)` in [0, 1] (thesis Fig. 4.9(b));
    /// 0 when `G` has rank < 6, as for [`Self::q_vol`].
    pub fn isotropy(&self) -> f64 {
        let s = self.singular_values();
        if s[0] > 0.0 && s[5] > RANK_TOL * s[0] { (s[5] / s[0]).clamp(0.0, 1.0) } else { 0.0 }
    }
}

/// Relative singular-value threshold below which `G` counts as rank-deficient.
const RANK_TOL: f64 = 1e-12;

/// Composes the hand Jacobian `J_h` (rows in the order of `G`'s columns) from
/// per-contact point Jacobians of the finger links at the contact points.
///
/// `point_jacobians[i]` maps joint velocities to the finger's velocity at contact
/// `i` in the contacts' frame: 3 x n (linear velocity) or 6 x n (linear on top,
/// then angular velocity of the link). Contact `i` contributes
/// `B_i^T [R_i^T J_v ; R_i^T J_w]`: `n^T J_v` (frictionless), `t1^T J_v, t2^T J_v,
/// n^T J_v` (with friction) and additionally `n^T J_w` (soft finger, needs 6 rows).
///
/// ```
/// use dexplan_grasp::quality::{Contact, hand_jacobian};
/// use nalgebra::{DMatrix, Point3, Vector3};
/// let c = Contact::with_friction(Point3::origin(), Vector3::z(), 0.5).unwrap();
/// let j = DMatrix::from_row_slice(3, 1, &[0.0, 0.0, 2.0]);
/// let jh = hand_jacobian(&[c], &[j]).unwrap();
/// assert_eq!(jh[(2, 0)], 2.0); // normal row
/// ```
pub fn hand_jacobian(contacts: &[Contact], point_jacobians: &[DMatrix<f64>]) -> Result<DMatrix<f64>> {
    if contacts.len() != point_jacobians.len() {
        return Err(GraspError::invalid(format!(
            "hand_jacobian: {} contacts but {} point Jacobians",
            contacts.len(),
            point_jacobians.len()
        )));
    }
    let nq = point_jacobians.first().map_or(0, |j| j.ncols());
    for (i, (c, j)) in contacts.iter().zip(point_jacobians).enumerate() {
        c.validate(i)?;
        let soft = matches!(c.model, ContactModel::SoftFinger { .. });
        if j.ncols() != nq || !(j.nrows() == 6 || (j.nrows() == 3 && !soft)) {
            return Err(GraspError::invalid(format!(
                "hand_jacobian: point Jacobian {i} is {}x{}, expected {}x{nq}",
                j.nrows(),
                j.ncols(),
                if soft { "6" } else { "3 or 6" }
            )));
        }
    }
    let rows: usize = contacts.iter().map(|c| c.model.basis_dim()).sum();
    let mut jh = DMatrix::zeros(rows, nq);
    let mut k = 0;
    for (c, j) in contacts.iter().zip(point_jacobians) {
        let (t1, t2) = c.tangents();
        let n = c.normal;
        let jv = j.rows(0, 3);
        let dirs: &[_] = match c.model {
            ContactModel::Frictionless => &[n],
            _ => &[t1, t2, n],
        };
        for d in dirs {
            jh.row_mut(k).copy_from(&(d.transpose() * jv));
            k += 1;
        }
        if matches!(c.model, ContactModel::SoftFinger { .. }) {
            jh.row_mut(k).copy_from(&(n.transpose() * j.rows(3, 3)));
            k += 1;
        }
    }
    Ok(jh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Point3, Vector3};

    #[test]
    fn grasp_map_transpose_maps_twist_to_contact_velocity() {
        // G^T [v; w] must equal the object's point velocity v + w x r in the contact frame.
        let c =
            Contact::with_friction(Point3::new(0.3, -0.2, 0.5), Vector3::new(1.0, 2.0, 0.5), 0.4).unwrap();
        let g = GraspMap::new(&[c], &WrenchSettings::default()).unwrap();
        let v = Vector3::new(0.1, -0.7, 0.2);
        let w = Vector3::new(0.5, 0.3, -0.4);
        let tw = nalgebra::DVector::from_column_slice(&[v.x, v.y, v.z, w.x, w.y, w.z]);
        let out = g.matrix().transpose() * tw;
        let pv = v + w.cross(&c.position.coords);
        let (t1, t2) = c.tangents();
        let expect = [t1.dot(&pv), t2.dot(&pv), c.normal.dot(&pv)];
        for k in 0..3 {
            assert!((out[k] - expect[k]).abs() < 1e-12);
        }
    }

    #[test]
    fn hand_jacobian_rejects_bad_shapes() {
        let c = Contact::new(
            Point3::origin(),
            Vector3::z(),
            ContactModel::SoftFinger { mu: 0.5, torsional_mu: 0.01 },
        )
        .unwrap();
        assert!(hand_jacobian(&[c], &[DMatrix::zeros(3, 2)]).is_err());
        assert!(hand_jacobian(&[c], &[]).is_err());
        let jh = hand_jacobian(&[c], &[DMatrix::from_fn(6, 2, |r, k| (r * 2 + k) as f64)]).unwrap();
        assert_eq!(jh.shape(), (4, 2));
        // Torsion row = n^T J_w = row 5 of J.
        assert_eq!(jh[(3, 0)], 10.0);
        assert_eq!(jh[(3, 1)], 11.0);
    }
}
