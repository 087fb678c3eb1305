//! A collision-free pre-grasp for the lift test.
//!
//! The grasp planners check the final grasp only (ISF, thesis ch. 2: `f_col`
//! at the fitted pose), not the way there. A lift test that always backs the
//! hand off by the same distance along its approach axis and opens the
//! fingers by the same fraction sweeps the opened fingers through the object
//! for grasps in holes and notches (a finger through a torus, a jaw between
//! two points of a star) and pushes the object away before closing; the test
//! then measures the approach, not the grasp. The thesis plans the approach
//! separately (ch. 6: the hand approaches half-closed, then finger
//! trajectories are optimised against the point cloud), so the lift test
//! does the same in its simplest form: a straight approach along the
//! approach axis, the longest back-off and widest opening from a fixed
//! ladder whose whole sweep keeps every hand collider out of the object (and
//! above the table). When nothing on the ladder is clear the hand starts at
//! the grasp with the smallest opening and the report says so.

use dexplan_geometry::robot::{HandConfig, HandModel};
use nalgebra::{Isometry3, Vector3};
use rapier3d_f64::parry::query;
use rapier3d_f64::prelude::SharedShape;

use crate::convert::iso_to;
use crate::error::{Result, SimError};
use crate::hand::shape_collider;

/// Penetration (m) beyond the planned grasp's own that still counts as clear.
/// Planned grasps touch the object, and the planners' collision models allow
/// overlaps up to their contact distance, so the grasp itself is the baseline.
const PENETRATION_TOLERANCE: f64 = 5e-4;
/// Spacing (m) of the poses checked along the approach.
const SWEEP_STEP: f64 = 2e-3;
/// Back-off fractions tried, longest first (the last one starts at the grasp).
const DISTANCE_LADDER: [f64; 4] = [1.0, 0.5, 0.25, 0.0];
/// Opening fractions tried at each back-off, widest first.
const OPENING_LADDER: [f64; 3] = [1.0, 0.5, 0.25];

/// The pre-grasp the lift test starts from.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Approach {
    /// Back-off along the approach axis (m).
    pub distance: f64,
    /// Opening as a fraction of each DOF's range beyond the plan.
    pub open_fraction: f64,
    /// Whether the straight sweep from the pre-grasp to the grasp was checked
    /// and keeps every hand collider out of the object and the table, beyond
    /// the planned grasp's own overlap (`false` also when
    /// `LiftSettings::clear_approach` is off).
    pub clear: bool,
    /// Deepest overlap (m) of a hand collider with the object or the table at
    /// the planned grasp itself (0 when unchecked).
    pub grasp_penetration: f64,
}

/// The hand's colliders (link index, shape, `link_from_shape`), as the
/// simulator builds them.
pub(crate) struct HandColliders {
    parts: Vec<(usize, SharedShape, Isometry3<f64>)>,
}

impl HandColliders {
    pub(crate) fn new(hand: &HandModel) -> Result<Self> {
        let mut parts = Vec::new();
        for (i, link) in hand.robot().links().iter().enumerate() {
            for g in &link.collisions {
                let (shape, geometry_from_shape) = shape_collider(&g.shape, &link.name)?;
                parts.push((i, shape, g.link_from_geometry * geometry_from_shape));
            }
        }
        Ok(Self { parts })
    }

    /// Deepest overlap (m) of any collider at the link poses `poses` with the
    /// object (`object` at `object_pose`) or below the table top `table`; 0
    /// when nothing overlaps.
    fn penetration(
        &self,
        poses: &[Isometry3<f64>],
        object: &SharedShape,
        object_pose: &Isometry3<f64>,
        table: Option<f64>,
    ) -> Result<f64> {
        let object_pose = iso_to(object_pose);
        let mut deepest = 0.0f64;
        for (link, shape, link_from_shape) in &self.parts {
            let pose = iso_to(&(poses[*link] * link_from_shape));
            if let Some(top) = table {
                deepest = deepest.max(top - shape.compute_aabb(&pose).mins.z);
            }
            let contact = query::contact(&pose, shape.as_ref(), &object_pose, object.as_ref(), 0.0)
                .map_err(|_| SimError::invalid("approach check: unsupported collider pair"))?;
            if let Some(c) = contact {
                deepest = deepest.max(-c.dist);
            }
        }
        Ok(deepest)
    }
}

/// What [`choose_approach`] needs to know about the test.
pub(crate) struct ApproachQuery<'a> {
    pub hand: &'a HandModel,
    pub colliders: &'a HandColliders,
    pub grasp: &'a HandConfig,
    /// Unit approach direction in the world.
    pub axis: Vector3<f64>,
    /// Closing sign of every DOF (see [`crate::lift::closing_directions`]).
    pub close: &'a [f64],
    pub object: &'a SharedShape,
    pub object_pose: &'a Isometry3<f64>,
    pub table: Option<f64>,
}

impl ApproachQuery<'_> {
    /// The grasp's DOFs opened by `fraction` of each range, clamped at the limits.
    pub(crate) fn opened(&self, fraction: f64) -> nalgebra::DVector<f64> {
        let (lo, hi) = self.hand.robot().dof_limits();
        let mut q = self.grasp.q.clone();
        for d in 0..q.len() {
            let range = if (hi[d] - lo[d]).is_finite() { hi[d] - lo[d] } else { 1.0 };
            q[d] = (self.grasp.q[d] - self.close[d] * fraction * range).clamp(lo[d], hi[d]);
        }
        q
    }

    /// Overlap of the hand at the grasp backed off by `back`, with `config`'s DOFs (its palm is overwritten).
    fn penetration_at(
        &self,
        back: f64,
        config: &mut HandConfig,
        poses: &mut [Isometry3<f64>],
    ) -> Result<f64> {
        config.palm = self.grasp.palm;
        config.palm.translation.vector -= self.axis * back;
        self.hand.link_poses(config, poses)?;
        self.colliders.penetration(poses, self.object, self.object_pose, self.table)
    }

    /// Whether the straight sweep from `distance` back to the grasp with the
    /// fingers opened by `fraction` stays within `limit` of overlap.
    fn sweep_is_clear(
        &self,
        distance: f64,
        fraction: f64,
        limit: f64,
        poses: &mut [Isometry3<f64>],
    ) -> Result<bool> {
        let mut config = HandConfig { palm: self.grasp.palm, q: self.opened(fraction) };
        let steps = (distance / SWEEP_STEP).ceil() as usize;
        for k in 0..=steps {
            let back = if steps == 0 { 0.0 } else { distance * (1.0 - k as f64 / steps as f64) };
            if self.penetration_at(back, &mut config, poses)? > limit {
                return Ok(false);
            }
        }
        Ok(true)
    }
}

/// The longest back-off (fractions of `max_distance`) and, at it, the widest
/// opening (fractions of `max_opening`) whose straight sweep overlaps the
/// object and the table no deeper than the planned grasp itself (plus the
/// tolerance); the grasp itself with the smallest opening, marked not clear,
/// if none does.
pub(crate) fn choose_approach(
    query: &ApproachQuery<'_>,
    max_distance: f64,
    max_opening: f64,
) -> Result<Approach> {
    let mut poses = vec![Isometry3::identity(); query.hand.robot().num_links()];
    let grasp_penetration = query.penetration_at(0.0, &mut query.grasp.clone(), &mut poses)?;
    let limit = grasp_penetration + PENETRATION_TOLERANCE;
    for d in DISTANCE_LADDER {
        for o in OPENING_LADDER {
            let (distance, open_fraction) = (d * max_distance, o * max_opening);
            if query.sweep_is_clear(distance, open_fraction, limit, &mut poses)? {
                return Ok(Approach { distance, open_fraction, clear: true, grasp_penetration });
            }
        }
    }
    let smallest = OPENING_LADDER[OPENING_LADDER.len() - 1] * max_opening;
    Ok(Approach { distance: 0.0, open_fraction: smallest, clear: false, grasp_penetration })
}
