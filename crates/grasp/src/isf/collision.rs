//! Collision check `f_col` of Alg. 3 for the whole gripper.
//!
//! Every link of the hand (palm, finger bodies, pads) is covered by its
//! oriented bounding box ([`dexplan_geometry::robot::LinkBox`]). A grasp
//! collides when any object or scene point lies inside a link box shrunk by
//! the tolerance on every side (so points touching a contact pad, which lies
//! on the box boundary, do not count). Candidate points come from a k-d tree
//! ball query around each box, so the check costs far less than a scan.

use dexplan_geometry::robot::HandConfig;
use dexplan_geometry::{KdTree, OrientedBox};

use super::fit::{IsfHand, IsfWorkspace};
use crate::error::Result;

/// Number of points of `tree` inside any of the boxes shrunk by `tolerance`
/// (`near` is a reusable buffer).
pub fn points_inside_boxes(
    boxes: &[OrientedBox],
    tree: &KdTree,
    tolerance: f64,
    near: &mut Vec<usize>,
) -> usize {
    let mut count = 0;
    for b in boxes {
        let inner = b.inflated(-tolerance);
        if inner.half_extents.min() <= 0.0 {
            continue;
        }
        tree.within_radius(&inner.center(), inner.half_extents.norm(), near);
        count += near.iter().filter(|&&i| inner.contains(&tree.points()[i])).count();
    }
    count
}

/// Whether the gripper at `config` penetrates the object or any scene tree
/// deeper than `tolerance`; returns the number of penetrating points.
pub fn gripper_collision(
    hand: &IsfHand,
    config: &HandConfig,
    trees: &[&KdTree],
    tolerance: f64,
    ws: &mut IsfWorkspace,
) -> Result<usize> {
    hand.posed_boxes(config, ws)?;
    let mut near = std::mem::take(&mut ws.near);
    let n = trees.iter().map(|t| points_inside_boxes(&ws.boxes, t, tolerance, &mut near)).sum();
    ws.near = near;
    Ok(n)
}
