//! Grasp quality analysis of the finger-gait planner (thesis ch. 9.3, eq. 9.1 and 9.4) and
//! the free-finger selection of section 9.3.
//!
//! - `Q = w1 Q_o + w2 Q_h` (9.1): `Q_o` twice the area of the contact polygon (the fingertips
//!   in contact plus the free fingertip, projected onto their plane) and `Q_h` the joint-centre
//!   manipulability of the whole hand, both from [`dexplan_grasp::quality`].
//! - [`object_quality_gradient`]: the coefficient `g` of `Qdot_o = g . v_pk` (9.4). With the
//!   free fingertip `p_k` a vertex of the polygon between `p_j2` and `p_j3`, `g` is
//!   `|p_j2 - p_j3| n_j1`, `n_j1` the in-plane unit normal of that segment pointing away from
//!   it: the exact gradient of `2 Area` with respect to `p_k`. Inside the polygon of the others
//!   the area does not depend on `p_k`; `g` then points out through the nearest edge (the way
//!   out that starts to gain area soonest).
//! - [`select_free_finger`]: a finger already off the object continues its gait; otherwise the
//!   free finger maximises `w1 Q_o(remaining) - w2 m_k` (large remaining quality, small finger
//!   manipulability `m_k <= 0`) among the fingers whose release leaves the remaining contacts
//!   in force closure (`require_force_closure`, linearised Coulomb cones).

use dexplan_grasp::quality::{
    Contact, WrenchSettings, contact_polygon_quality, convex_hull_2d, cross_2d as cross, is_force_closure,
    joint_centre_quality,
};
use nalgebra::{Matrix3, Point3, SymmetricEigen, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{ManipError, Result};

/// Weights and rules of the quality analysis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct QualitySettings {
    /// `w1`, weight of `Q_o` (thesis 9.4: 0.99).
    pub w1: f64,
    /// `w2`, weight of `Q_h` (0.01).
    pub w2: f64,
    /// Friction coefficient of the force-closure check of the remaining contacts (thesis 9.4:
    /// the planner's nominal 0.5236).
    pub mu: f64,
    /// Release a finger only if the remaining contacts are in force closure.
    pub require_force_closure: bool,
}

impl Default for QualitySettings {
    // 0.5236 is the thesis' planner friction coefficient (9.4), not pi/6.
    #[allow(clippy::approx_constant)]
    fn default() -> Self {
        Self { w1: 0.99, w2: 0.01, mu: 0.5236, require_force_closure: true }
    }
}

/// One finger as the planner sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct FingerState {
    /// Joint angles of the finger (rad).
    pub q: Vec<f64>,
    /// Lower joint limits.
    pub q_min: Vec<f64>,
    /// Upper joint limits.
    pub q_max: Vec<f64>,
    /// Fingertip contact point (world; the measured contact when in contact).
    pub tip: Point3<f64>,
    /// Contact normal into the object when the fingertip touches it, `None` when free.
    pub normal: Option<Vector3<f64>>,
}

impl FingerState {
    /// Finger manipulability `m_k = -0.5 sum ((q - qbar) / (q_max - q_min))^2`.
    pub fn manipulability(&self) -> Result<f64> {
        joint_centre_quality(&self.q, &self.q_min, &self.q_max)
            .map_err(|e| ManipError::invalid(e.to_string()))
    }
}

/// The parts of (9.1) for one hand state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quality {
    /// `Q_o` (m^2).
    pub object: f64,
    /// `Q_h` (<= 0).
    pub hand: f64,
    /// `Q = w1 Q_o + w2 Q_h`.
    pub total: f64,
}

/// `Q` of (9.1) over all fingertips (in contact or free).
pub fn grasp_quality(fingers: &[FingerState], settings: &QualitySettings) -> Result<Quality> {
    let pts: Vec<Point3<f64>> = fingers.iter().map(|f| f.tip).collect();
    let object = contact_polygon_quality(&pts);
    let mut hand = 0.0;
    for f in fingers {
        hand += f.manipulability()?;
    }
    Ok(Quality { object, hand, total: settings.w1 * object + settings.w2 * hand })
}

/// `g` with `Qdot_o = g . v_pk` (see the module docs); zero when the others are fewer than two
/// points or `p_k` is collinear with two of them.
pub fn object_quality_gradient(others: &[Point3<f64>], p_k: &Point3<f64>) -> Vector3<f64> {
    let Some((origin, u, v)) = plane_of(others, p_k) else { return Vector3::zeros() };
    let flat = |p: &Point3<f64>| [(p - origin).dot(&u), (p - origin).dot(&v)];
    let p = flat(p_k);
    let mut hull: Vec<[f64; 2]> = others.iter().map(flat).collect();
    convex_hull_2d(&mut hull);
    let g2 = match hull.len() {
        0 | 1 => [0.0, 0.0],
        2 => {
            // A segment: p_k on its left or right decides the outward side.
            let (a, b) = (hull[0], hull[1]);
            let side = cross(a, b, p);
            let d = [b[0] - a[0], b[1] - a[1]];
            if side.abs() < 1e-15 {
                [0.0, 0.0]
            } else if side < 0.0 {
                [d[1], -d[0]]
            } else {
                [-d[1], d[0]]
            }
        }
        h => {
            let visible: Vec<bool> = (0..h).map(|i| cross(hull[i], hull[(i + 1) % h], p) < 0.0).collect();
            let (a, b) = if visible.iter().any(|&x| x) {
                // The visible chain runs from vertex `s` to vertex `e` (CCW).
                let s = (0..h).find(|&i| visible[i] && !visible[(i + h - 1) % h]).unwrap_or(0);
                let mut e = s;
                while visible[e % h] && e < s + h {
                    e += 1;
                }
                (hull[s], hull[e % h])
            } else {
                let i = (0..h)
                    .min_by(|&i, &j| {
                        edge_distance(hull[i], hull[(i + 1) % h], p).total_cmp(&edge_distance(
                            hull[j],
                            hull[(j + 1) % h],
                            p,
                        ))
                    })
                    .unwrap_or(0);
                (hull[i], hull[(i + 1) % h])
            };
            // d(2 Area)/dp for the CCW chain a -> p -> b: the right normal of b - a times |b - a|.
            [b[1] - a[1], a[0] - b[0]]
        }
    };
    u * g2[0] + v * g2[1]
}

/// The free finger (see the module docs), `None` when no finger may be released.
pub fn select_free_finger(fingers: &[FingerState], settings: &QualitySettings) -> Result<Option<usize>> {
    if let Some(k) = fingers.iter().position(|f| f.normal.is_none()) {
        return Ok(Some(k));
    }
    let mut best: Option<(usize, f64)> = None;
    for k in 0..fingers.len() {
        let rest: Vec<&FingerState> =
            fingers.iter().enumerate().filter(|(j, _)| *j != k).map(|(_, f)| f).collect();
        if settings.require_force_closure && !remaining_force_closure(&rest, settings.mu)? {
            continue;
        }
        let pts: Vec<Point3<f64>> = rest.iter().map(|f| f.tip).collect();
        let score =
            settings.w1 * contact_polygon_quality(&pts) - settings.w2 * fingers[k].manipulability()?;
        if best.is_none_or(|(_, s)| score > s) {
            best = Some((k, score));
        }
    }
    Ok(best.map(|(k, _)| k))
}

/// Whether the contacts of `fingers` (all in contact) are in force closure with friction `mu`.
pub fn remaining_force_closure(fingers: &[&FingerState], mu: f64) -> Result<bool> {
    let mut contacts = Vec::with_capacity(fingers.len());
    for f in fingers {
        let Some(n) = f.normal else { continue };
        contacts.push(Contact::with_friction(f.tip, n, mu).map_err(|e| ManipError::invalid(e.to_string()))?);
    }
    if contacts.len() < 2 {
        return Ok(false);
    }
    let centroid =
        contacts.iter().fold(Vector3::zeros(), |a, c| a + c.position.coords) / contacts.len() as f64;
    let settings = WrenchSettings { center: Point3::from(centroid), ..WrenchSettings::default() };
    is_force_closure(&contacts, &settings).map_err(|e| ManipError::invalid(e.to_string()))
}

/// Origin and in-plane orthonormal axes of the plane of `others` (least squares for more than
/// three points), or of the two others and `p_k`.
fn plane_of(others: &[Point3<f64>], p_k: &Point3<f64>) -> Option<(Point3<f64>, Vector3<f64>, Vector3<f64>)> {
    let normal = match others.len() {
        0 | 1 => return None,
        2 => (others[1] - others[0]).cross(&(p_k - others[0])),
        _ => {
            let c = others.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / others.len() as f64;
            let mut s = Matrix3::zeros();
            for p in others {
                let d = p.coords - c;
                s += d * d.transpose();
            }
            let e = SymmetricEigen::new(s);
            let i = (0..3).min_by(|&a, &b| e.eigenvalues[a].total_cmp(&e.eigenvalues[b])).unwrap_or(2);
            e.eigenvectors.column(i).into()
        }
    };
    let n = normal.try_normalize(1e-15)?;
    let seed = if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let u = n.cross(&seed).normalize();
    let v = n.cross(&u);
    Some((others[0], u, v))
}

fn edge_distance(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1]];
    let len2 = d[0] * d[0] + d[1] * d[1];
    let t =
        if len2 > 0.0 { (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / len2).clamp(0.0, 1.0) } else { 0.0 };
    ((a[0] + t * d[0] - p[0]).powi(2) + (a[1] + t * d[1] - p[1]).powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tip_state(tip: Point3<f64>, normal: Option<Vector3<f64>>, q: f64) -> FingerState {
        FingerState { q: vec![q, 0.0, 0.0], q_min: vec![-1.0; 3], q_max: vec![1.0; 3], tip, normal }
    }

    #[test]
    fn gradient_matches_finite_differences_of_the_polygon_area() {
        let rot = nalgebra::Rotation3::from_euler_angles(0.4, -0.3, 0.9);
        let others: Vec<Point3<f64>> = [[0.0, 0.0], [0.03, 0.0], [0.035, 0.03]]
            .iter()
            .map(|p| rot * Point3::new(p[0], p[1], 0.0))
            .collect();
        for pk in [[-0.01, 0.02], [0.0, 0.035], [0.05, -0.01]] {
            let p = rot * Point3::new(pk[0], pk[1], 0.0);
            let g = object_quality_gradient(&others, &p);
            let area = |p: Point3<f64>| {
                let mut all = others.clone();
                all.push(p);
                contact_polygon_quality(&all)
            };
            for axis in [rot * Vector3::x(), rot * Vector3::y()] {
                let h = 1e-7;
                let fd = (area(p + axis * h) - area(p - axis * h)) / (2.0 * h);
                assert!((fd - g.dot(&axis)).abs() < 1e-8, "{pk:?}: fd {fd} vs {}", g.dot(&axis));
            }
        }
    }

    #[test]
    fn two_others_give_the_triangle_gradient_of_eq_9_4() {
        let a = Point3::new(0.0, 0.0, 0.0);
        let b = Point3::new(0.04, 0.0, 0.0);
        let g = object_quality_gradient(&[a, b], &Point3::new(0.01, 0.02, 0.0));
        assert!((g - Vector3::new(0.0, 0.04, 0.0)).norm() < 1e-15, "{g}");
    }

    #[test]
    fn quality_combines_the_weighted_parts() {
        let f = [
            tip_state(Point3::new(0.0, 0.0, 0.0), Some(Vector3::x()), 0.5),
            tip_state(Point3::new(1.0, 0.0, 0.0), Some(-Vector3::x()), 0.0),
            tip_state(Point3::new(0.0, 1.0, 0.0), None, 0.0),
        ];
        let q = grasp_quality(&f, &QualitySettings::default()).unwrap();
        assert!((q.object - 1.0).abs() < 1e-12);
        assert!((q.hand + 0.5 * 0.25 * 0.25).abs() < 1e-12);
        assert!((q.total - (0.99 * q.object + 0.01 * q.hand)).abs() < 1e-15);
    }

    #[test]
    fn a_finger_off_the_object_continues() {
        let f = [
            tip_state(Point3::new(0.0, 0.0, 0.0), Some(Vector3::x()), 0.0),
            tip_state(Point3::new(1.0, 0.0, 0.0), None, 0.0),
        ];
        assert_eq!(select_free_finger(&f, &QualitySettings::default()).unwrap(), Some(1));
    }
}
