//! The pre-grasp and the palm path of GTO (thesis ch. 6, Sec. 6.3 "Grasp Trajectory
//! Optimization", first step).
//!
//! The thesis lifts the hand 0.3 m from the final grasp (a BarrettHand), turns it to the closest
//! canonical orientation and approaches half-closed; the palm then follows a predefined
//! interpolated path while the fingers are optimised. Here:
//!
//! * the lift is along the grasp's approach axis and derived from the hand and the object
//!   ([`derived_lift`]): far enough that a sphere around the palm holding the whole hand stays
//!   `d_check` behind the object's nearest point along the approach, doubled when the pre-grasp
//!   is rotated, so the turn happens in the first half of the path with that sphere clear of the
//!   object and the second half is a straight approach in the grasp orientation;
//! * canonical orientations are the 24 axis-aligned frames of the world ([`canonical_rotation`]);
//! * "half-closed" is `open_fraction` of the way from the grasp to each closing DOF's open limit;
//!   which limit opens is found from the kinematics ([`opening_signs`]), so it holds for any hand.

use dexplan_geometry::robot::{HandConfig, HandModel, HandSurface, PosedSurface};
use nalgebra::{DVector, Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::error::Result;

/// The rotation among the 24 axis-aligned frames of the world closest to `r` (largest
/// `trace(C^T R)`, i.e. smallest angle; the first of equals in a fixed order, for determinism).
pub fn canonical_rotation(r: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    let m = r.to_rotation_matrix().into_inner();
    let perms = [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]];
    let mut best = (f64::NEG_INFINITY, Matrix3::identity());
    for p in perms {
        for signs in 0..8u32 {
            let mut c = Matrix3::zeros();
            for (col, &axis) in p.iter().enumerate() {
                c[(axis, col)] = if signs & (1 << col) == 0 { 1.0 } else { -1.0 };
            }
            if c.determinant() < 0.0 {
                continue;
            }
            let score = (c.transpose() * m).trace();
            if score > best.0 + 1e-12 {
                best = (score, c);
            }
        }
    }
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(best.1))
}

/// Fingertip reference points: the centre of each fingertip link's box (link frame), or the link
/// origin when the tip has no box.
pub fn tip_points(hand: &HandModel, surface: &HandSurface) -> Vec<(usize, Point3<f64>)> {
    hand.fingers()
        .iter()
        .map(|f| {
            let centre = surface.boxes().iter().find(|b| b.link == f.tip).map(|b| b.in_link.center());
            (f.tip, centre.unwrap_or_else(Point3::origin))
        })
        .collect()
}

/// Whether each DOF closes the hand: it moves exactly one finger (a BarrettHand flexion DOF) or
/// every finger (a coupled gripper). The others are posture DOFs (the BarrettHand's spread,
/// which turns two of three fingers sideways).
pub fn closing_dofs(hand: &HandModel) -> Vec<bool> {
    let fingers = hand.fingers();
    (0..hand.num_dofs())
        .map(|d| {
            let n = fingers.iter().filter(|f| f.dofs.contains(&d)).count();
            n == 1 || (n > 1 && n == fingers.len())
        })
        .collect()
}

/// The direction that opens each DOF at `q` (+1: increasing opens, -1: decreasing opens, 0: a
/// posture DOF, [`closing_dofs`]): the sign of the derivative of the fingertips' total distance
/// from their centroid (palm frame). A DOF that moves the tips by less than 1 mm over 10% of its
/// range is posture too.
pub fn opening_signs(hand: &HandModel, surface: &HandSurface, q: &DVector<f64>) -> Result<Vec<f64>> {
    let closing = closing_dofs(hand);
    let tips = tip_points(hand, surface);
    let mut poses = vec![Isometry3::identity(); hand.robot().num_links()];
    let mut spread = |q: &DVector<f64>| -> Result<f64> {
        hand.link_poses(&HandConfig { palm: Isometry3::identity(), q: q.clone() }, &mut poses)?;
        let pts: Vec<Point3<f64>> = tips.iter().map(|(l, p)| poses[*l] * p).collect();
        let centre = pts.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / pts.len().max(1) as f64;
        Ok(pts.iter().map(|p| (p.coords - centre).norm()).sum())
    };
    let (lo, hi) = hand.robot().dof_limits();
    let mut out = Vec::with_capacity(q.len());
    for d in 0..q.len() {
        let range = (hi[d] - lo[d]).abs().min(1.0);
        let h = (1e-3 * range).max(1e-6);
        let (mut qp, mut qm) = (q.clone(), q.clone());
        qp[d] = (q[d] + h).min(hi[d]);
        qm[d] = (q[d] - h).max(lo[d]);
        let dq = qp[d] - qm[d];
        if dq <= 0.0 || !closing[d] {
            out.push(0.0);
            continue;
        }
        let slope = (spread(&qp)? - spread(&qm)?) / dq;
        out.push(if (slope * 0.1 * range).abs() < 1e-3 { 0.0 } else { slope.signum() });
    }
    Ok(out)
}

/// The pre-grasp DOFs: each closing DOF `fraction` of the way from `q_final` to its open limit,
/// posture DOFs as in the grasp.
pub fn pregrasp_q(
    q_final: &DVector<f64>,
    signs: &[f64],
    limits: (&[f64], &[f64]),
    fraction: f64,
) -> DVector<f64> {
    DVector::from_fn(q_final.len(), |d, _| {
        let open = if signs[d] > 0.0 {
            limits.1[d]
        } else if signs[d] < 0.0 {
            limits.0[d]
        } else {
            q_final[d]
        };
        q_final[d] + fraction * (open - q_final[d])
    })
}

/// Radius of a sphere around the palm origin that holds every link box of the hand at any of
/// `qs` (palm frame).
pub fn hand_radius(hand: &HandModel, surface: &HandSurface, qs: &[&DVector<f64>]) -> Result<f64> {
    let mut posed: PosedSurface = surface.posed_buffers(hand);
    let mut r: f64 = 0.0;
    for q in qs {
        surface.transform_into(
            hand,
            &HandConfig { palm: Isometry3::identity(), q: (*q).clone() },
            &mut posed,
        )?;
        for b in &posed.boxes {
            for c in b.corners() {
                r = r.max(c.coords.norm());
            }
        }
    }
    Ok(r)
}

/// The clearance distance `L_c = p_g . a - min_o (o . a) + R + d_check` (m, at least 0): moving
/// the palm back by `L_c` along the world approach `a` puts the hand sphere of radius `R` (around
/// the palm origin `p_g`) `d_check` behind the object's nearest point along `a`. The lift is
/// `L_c`, or `2 L_c` when the pre-grasp turns or rises ([`palm_path`]).
pub fn derived_lift(
    palm: &Isometry3<f64>,
    approach_world: &Vector3<f64>,
    object: &[Point3<f64>],
    radius: f64,
    d_check: f64,
) -> f64 {
    let near = object.iter().map(|o| o.coords.dot(approach_world)).fold(f64::INFINITY, f64::min);
    let near = if near.is_finite() { near } else { palm.translation.vector.dot(approach_world) };
    (palm.translation.vector.dot(approach_world) - near + radius + d_check).max(0.0)
}

/// The pre-grasp palm position and the palm path of one grasp.
#[derive(Debug, Clone, PartialEq)]
pub struct PalmPlan {
    /// Lift along the approach axis (m).
    pub lift: f64,
    /// Rise along the ground normal added so the hand sphere clears the ground (m).
    pub rise: f64,
    /// The palm poses, pre-grasp first, grasp last.
    pub path: Vec<Isometry3<f64>>,
}

/// The palm path: `samples` poses from the pre-grasp to the grasp `g` (world approach `a`).
/// With `clear` the clearance distance `L_c` ([`derived_lift`], without doubling), `rise` the
/// height the pre-grasp must gain along the ground normal `up`, and a pre-grasp rotation
/// different from the grasp's, the path has two halves: the first moves from the pre-grasp
/// `g - 2 L_c a + rise up` to `g - L_c a` while the rotation slerps to the grasp's; the second is
/// the straight approach along `a`. Without turn or rise it is one straight line from `g - L_c a`.
/// `lift` (when given) replaces `L_c`.
pub fn palm_path(
    grasp: &Isometry3<f64>,
    approach_world: &Vector3<f64>,
    clear: f64,
    rise: f64,
    up: &Vector3<f64>,
    pre_rotation: &UnitQuaternion<f64>,
    samples: usize,
) -> PalmPlan {
    let turned = pre_rotation.angle_to(&grasp.rotation) > 1e-9 || rise > 0.0;
    let lift = if turned { 2.0 * clear } else { clear };
    let g = grasp.translation.vector;
    let mid = g - approach_world * clear;
    let start = g - approach_world * lift + up * rise;
    let last = (samples - 1).max(1) as f64;
    let path = (0..samples)
        .map(|s| {
            let t = s as f64 / last;
            if s + 1 == samples {
                return *grasp;
            }
            let (p, r) = if turned && t < 0.5 {
                let w = t / 0.5;
                let r = pre_rotation.try_slerp(&grasp.rotation, w, 1e-9).unwrap_or(grasp.rotation);
                (start + (mid - start) * w, r)
            } else if turned {
                (mid + (g - mid) * ((t - 0.5) / 0.5), grasp.rotation)
            } else {
                (start + (g - start) * t, grasp.rotation)
            };
            Isometry3::from_parts(Translation3::from(p), r)
        })
        .collect();
    PalmPlan { lift, rise, path }
}

/// The rise (m) along the ground normal `up` that puts a hand sphere of `radius` around the
/// palm at `palm_position` `d_check` above the ground through `ground_point` (0 when it is).
pub fn ground_rise(
    palm_position: &Vector3<f64>,
    radius: f64,
    d_check: f64,
    ground_point: &Point3<f64>,
    up: &Vector3<f64>,
) -> f64 {
    let height = (palm_position - ground_point.coords).dot(up);
    (radius + d_check - height).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn canonical_rotation_is_axis_aligned_and_nearest() {
        let r = UnitQuaternion::from_euler_angles(0.2, -0.3, 1.7);
        let c = canonical_rotation(&r);
        let m = c.to_rotation_matrix().into_inner();
        assert!(m.iter().all(|v| v.abs() < 1e-12 || (v.abs() - 1.0).abs() < 1e-12), "{m}");
        // Nearest: no other axis-aligned frame (e.g. turned by 90 degrees about an axis) is closer.
        for axis in [Vector3::x_axis(), Vector3::y_axis(), Vector3::z_axis()] {
            for k in 1..4 {
                let other =
                    c * UnitQuaternion::from_axis_angle(&axis, k as f64 * std::f64::consts::FRAC_PI_2);
                assert!(other.angle_to(&r) >= c.angle_to(&r) - 1e-12);
            }
        }
        assert!(c.angle_to(&r) < 1.1, "at most ~62.8 degrees from the nearest frame");
        let id = canonical_rotation(&UnitQuaternion::from_euler_angles(0.1, 0.0, 0.0));
        assert!(id.angle() < 1e-12);
    }

    #[test]
    fn palm_path_starts_lifted_and_ends_at_the_grasp() {
        let g = Isometry3::new(Vector3::new(0.1, 0.0, 0.2), Vector3::new(0.0, 0.4, 0.0));
        let a = g.rotation * Vector3::z();
        let pre = canonical_rotation(&g.rotation);
        let plan = palm_path(&g, &a, 0.15, 0.0, &Vector3::z(), &pre, 30);
        let path = &plan.path;
        assert_eq!((path.len(), plan.lift), (30, 0.3));
        assert!((path[0].translation.vector - (g.translation.vector - 0.3 * a)).norm() < 1e-12);
        assert!(path[0].rotation.angle_to(&pre) < 1e-12);
        assert_eq!(path[29], g);
        // The second half is a straight approach in the grasp orientation.
        assert!(path[15..].iter().all(|p| p.rotation.angle_to(&g.rotation) < 1e-9));
        for p in &path[15..] {
            let off = g.translation.vector - p.translation.vector;
            assert!(off.cross(&a).norm() < 1e-12 && off.dot(&a) >= 0.0);
        }
        // A rise lifts the start along the ground normal; no turn and no rise: one straight line.
        let risen = palm_path(&g, &a, 0.15, 0.05, &Vector3::z(), &g.rotation, 30);
        assert!(
            (risen.path[0].translation.vector - (g.translation.vector - 0.3 * a + Vector3::z() * 0.05))
                .norm()
                < 1e-12
        );
        let straight = palm_path(&g, &a, 0.15, 0.0, &Vector3::z(), &g.rotation, 30);
        assert_eq!(straight.lift, 0.15);
        assert!((straight.path[0].translation.vector - (g.translation.vector - 0.15 * a)).norm() < 1e-12);
    }

    #[test]
    fn pregrasp_q_opens_closing_dofs_only() {
        let q = DVector::from_vec(vec![1.0, 0.5, 0.2]);
        let lo = [0.0, 0.0, -1.0];
        let hi = [2.0, 1.0, 1.0];
        let pre = pregrasp_q(&q, &[-1.0, 1.0, 0.0], (&lo, &hi), 0.5);
        assert_eq!(pre.as_slice(), &[0.5, 0.75, 0.2]);
    }
}
