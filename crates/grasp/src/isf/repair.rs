//! Repair of colliding ISF results: an extension of Alg. 2/3 (thesis ch. 2).
//!
//! ISF (Alg. 2) fits only the desired contact surfaces, so its optimum may
//! leave another part of the gripper inside the object: the bounding box of a
//! curved pad whose corners dig into a surface curving across it, or the palm
//! when the fingers reach over a small object. Alg. 3 simply counts such a
//! sample as colliding (`f_col = 1`). Here, before it is counted, the
//! smallest rigid correction that takes every penetrating element out of the
//! object is tried:
//!
//! * an element that does not move with the DOF (the palm) retreats along the
//!   approach axis;
//! * only with `IsfSettings::repair_fingers` (off by default: the grasps it
//!   adds mostly fail the simulated lift test, see the setting), an element
//!   on finger `f` moves out along the finger's opening motion while the
//!   other fingers stay: the DOF opens by `dq` and the palm shifts by
//!   `-dq u_o` (`u_o` the mean `dp/dq` of the other fingers' contact points),
//!   so finger `f` moves by `dq (u_f - u_o)` (for a symmetric parallel
//!   gripper: one jaw moves by `2 dq`, the other stays). Without it, a
//!   collision of a finger element ends the repair.
//!
//! The distance is exact for the box model: the largest exit distance, along
//! the motion, of the object points inside the element's box shrunk by the
//! collision tolerance. A correction can uncover a collision elsewhere, so the
//! step repeats for a few rounds; the total motion of each kind is bounded by
//! `IsfSettings::repair_distance`. The caller re-evaluates the corrected
//! configuration with the unchanged yardstick (collision check and contact
//! test of [`crate::sampling`]) and keeps it only when it is valid; the
//! regret update of Alg. 3 still sees the ISF result's collision (`f_col`),
//! and a failed repair feeds back the outlier distance as the sample's error
//! (see [`crate::sampling`]). Repair allocates only the returned
//! configuration (the searches use the workspace buffers).

use dexplan_geometry::KdTree;
use dexplan_geometry::robot::HandConfig;
use nalgebra::{Point3, Translation3, Vector3};

use super::fit::{IsfHand, IsfWorkspace, pose_active, select_level};
use crate::error::Result;

/// Correction rounds (each can uncover a collision of another element).
const ROUNDS: usize = 4;
/// Extra clearance beyond the exact exit distance (m).
const CLEARANCE: f64 = 1e-5;
/// Most fingers handled (1-DOF grippers have two or three).
const MAX_FINGERS: usize = 8;

/// The corrected configuration, or `None` when `config` is collision-free
/// already, cannot be corrected within `max_distance` (m per kind of motion),
/// or still collides after the last round, or (with `fingers = false`) when
/// an element on a finger collides. Collisions are those of the box
/// model of [`super::gripper_collision`] (`exact = false`) with the given
/// tolerance against every tree; a box-model repair is also collision-free
/// under the exact model, which only removes box corners.
pub fn repair_collision(
    hand: &IsfHand,
    config: &HandConfig,
    trees: &[&KdTree],
    tolerance: f64,
    max_distance: f64,
    fingers: bool,
    ws: &mut IsfWorkspace,
) -> Result<Option<HandConfig>> {
    let nf = hand.hand().fingers().len().min(MAX_FINGERS);
    let mut config = config.clone();
    let approach = hand.hand().approach_axis().into_inner();
    let palm = hand.hand().palm_link();
    let (mut retreat, mut moved) = (0.0, [0.0f64; MAX_FINGERS]);
    for round in 0..=ROUNDS {
        // Contact points, their dp/dq and the link poses at q and q + h.
        select_level(hand, 1, &mut ws.active);
        pose_active(hand, &config, ws)?;
        let h = super::fit::dq_step(hand, config.q[0]);
        let mut ubar = [Vector3::zeros(); MAX_FINGERS];
        let mut cbar = [Vector3::zeros(); MAX_FINGERS];
        let mut count = [0usize; MAX_FINGERS];
        for (k, &i) in ws.active.iter().enumerate() {
            let f = hand.fingers[i];
            if f < nf {
                ubar[f] += ws.dirs[k];
                cbar[f] += ws.points[k].coords;
                count[f] += 1;
            }
        }
        for f in 0..nf {
            if count[f] > 0 {
                ubar[f] /= count[f] as f64;
                cbar[f] /= count[f] as f64;
            }
        }
        let others = |f: usize, v: &[Vector3<f64>; MAX_FINGERS]| {
            let (mut s, mut n) = (Vector3::zeros(), 0);
            for g in (0..nf).filter(|&g| g != f && count[g] > 0) {
                s += v[g];
                n += 1;
            }
            if n > 0 { s / n as f64 } else { s }
        };
        let world_approach = ws.poses[palm].rotation * approach;
        // Needed motion distance per finger and palm retreat of this round.
        let mut dist = [0.0f64; MAX_FINGERS];
        let mut back = 0.0f64;
        let mut colliding = false;
        for b in &hand.boxes {
            let inner = b.in_link.transformed(&ws.poses[b.link]).inflated(-tolerance);
            if inner.half_extents.min() <= 0.0 {
                continue;
            }
            let c_link = b.in_link.center();
            let v = (ws.poses_h[b.link] * c_link - ws.poses[b.link] * c_link) / h;
            // The element's motion per unit of the correction and the scale to DOF/retreat.
            let (dir, finger) = if v.norm() < 1e-9 {
                (-world_approach, None)
            } else {
                let f = (0..nf)
                    .filter(|&f| count[f] > 0)
                    .max_by(|&a, &b| v.dot(&ubar[a]).total_cmp(&v.dot(&ubar[b])).then(b.cmp(&a)));
                let Some(f) = f else { continue };
                let w = v - others(f, &ubar);
                // Open: move finger f away from the other fingers' contact centroid.
                let sign = if (cbar[f] - others(f, &cbar)).dot(&w) >= 0.0 { 1.0 } else { -1.0 };
                let len = w.norm();
                if len < 1e-9 {
                    continue;
                }
                (w * (sign / len), Some(f))
            };
            let rel = inner.pose.rotation.inverse() * -dir;
            let mut need = 0.0f64;
            for t in trees {
                // A maximum: the visiting order does not matter.
                t.for_each_within(&inner.center(), inner.half_extents.norm(), |i| {
                    let p = t.points()[i];
                    if inner.contains(&p) {
                        need = need.max(exit_distance(
                            &inner.pose.inverse_transform_point(&p),
                            &rel,
                            &inner.half_extents,
                        ));
                    }
                });
            }
            if need <= 0.0 {
                continue;
            }
            colliding = true;
            if finger.is_some() && !fingers {
                return Ok(None);
            }
            match finger {
                None => back = back.max(need + CLEARANCE),
                Some(f) => dist[f] = dist[f].max(need + CLEARANCE),
            }
        }
        if !colliding {
            return Ok((round > 0).then_some(config));
        }
        if round == ROUNDS {
            return Ok(None);
        }
        // Apply: every colliding finger moves out by its distance, the others stay.
        let mut shift = -world_approach * back;
        let mut q = config.q[0];
        for f in (0..nf).filter(|&f| dist[f] > 0.0) {
            let w = ubar[f] - others(f, &ubar);
            let sign = if (cbar[f] - others(f, &cbar)).dot(&w) >= 0.0 { 1.0 } else { -1.0 };
            let step = sign * dist[f] / w.norm();
            q += step;
            shift -= others(f, &ubar) * step;
            moved[f] += dist[f];
        }
        retreat += back;
        if retreat > max_distance || moved.iter().any(|&m| m > max_distance) {
            return Ok(None);
        }
        let [lo, hi] = hand.q_range;
        if q < lo.min(hi) - 1e-12 || q > lo.max(hi) + 1e-12 {
            return Ok(None);
        }
        config.q[0] = q;
        config.palm = Translation3::from(shift) * config.palm;
    }
    Ok(None)
}

/// Distance a point at `p` (box frame, inside the box of half extents `half`)
/// travels along the unit direction `rel` before it leaves the box.
fn exit_distance(p: &Point3<f64>, rel: &Vector3<f64>, half: &Vector3<f64>) -> f64 {
    let mut t = f64::INFINITY;
    for k in 0..3 {
        if rel[k].abs() > 1e-12 {
            let face = half[k] * rel[k].signum();
            t = t.min((face - p[k]) / rel[k]);
        }
    }
    if t.is_finite() { t.max(0.0) } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exit_distance_is_the_distance_to_the_face_along_the_motion() {
        let half = Vector3::new(0.01, 0.02, 0.03);
        let p = Point3::new(0.004, 0.0, 0.0);
        assert!((exit_distance(&p, &Vector3::x(), &half) - 0.006).abs() < 1e-12);
        assert!((exit_distance(&p, &-Vector3::x(), &half) - 0.014).abs() < 1e-12);
        // Diagonal: the nearer face along the motion wins.
        let d = Vector3::new(1.0, 1.0, 0.0).normalize();
        let t = exit_distance(&p, &d, &half);
        assert!((t - 0.006 * 2f64.sqrt()).abs() < 1e-12, "{t}");
    }
}
