//! Finger closing after MDISF (an extension; thesis Fig. 6.11: "extra amount of finger motion was
//! executed in order to provide necessary force to clamp the object"): each finger closes its own
//! DOFs in steps of 1/[`CLOSE_STEPS`] of their range, in the direction that moves its pad towards
//! the object centre (from the pad's Jacobian), until the next step would penetrate beyond the
//! collision tolerance (that step is not taken) or the finger would lose the contact it made
//! ([`MIN_FINGER_CONTACTS`] object points within the contact distance).

use dexplan_geometry::robot::{HandConfig, PosedSurface};
use nalgebra::{Matrix6xX, Point3};

use crate::error::Result;
use crate::grasp::MIN_FINGER_CONTACTS;
use crate::mdisf::hand::MdisfHand;
use crate::precision::CollisionScene;

/// Closing steps over a DOF's full range.
pub const CLOSE_STEPS: usize = 30;

/// Object points within `distance` of finger `f`'s surface points, and whether its boxes
/// penetrate the object, obstacles or ground deeper than `tolerance`.
fn finger_state(
    hand: &MdisfHand,
    scene: &CollisionScene,
    posed: &PosedSurface,
    f: usize,
    distance: f64,
    tolerance: f64,
) -> (usize, bool) {
    let surface = hand.points().surface();
    let mut touching = 0;
    for i in (0..surface.len()).filter(|&i| surface.fingers()[i] == Some(f)) {
        scene.object.for_each_within(&posed.points[i], distance, |_| touching += 1);
    }
    let links = &hand.hand().fingers()[f].links;
    let mut deep = false;
    for (lb, b) in surface.boxes().iter().zip(&posed.boxes) {
        if !links.contains(&lb.link) {
            continue;
        }
        let radius = b.half_extents.norm();
        for tree in std::iter::once(&scene.object).chain(scene.obstacles.as_ref()) {
            tree.for_each_within(&b.center(), radius, |j| {
                deep |= -b.signed_distance(&tree.points()[j]) > tolerance
            });
        }
        if let Some(g) = &scene.ground {
            deep |= b.corners().iter().any(|c| (c - g.point).dot(&g.normal) < -tolerance);
        }
    }
    (touching, deep)
}

/// Closes the fingers of `config` (in place) onto the object; `posed` is scratch.
pub fn close_fingers(
    hand: &MdisfHand,
    scene: &CollisionScene,
    centre: &Point3<f64>,
    config: &mut HandConfig,
    (distance, tolerance): (f64, f64),
    posed: &mut PosedSurface,
) -> Result<()> {
    let points = hand.points();
    let (lo, hi) = points.limits();
    let nd = config.q.len();
    let mut jac = Matrix6xX::zeros(nd);
    for (f, pad) in points.pads().iter().enumerate() {
        let dofs: Vec<usize> =
            (0..nd).filter(|&d| points.finger_of_dof()[d] == Some(f) && !hand.spread()[d]).collect();
        if dofs.is_empty() {
            continue;
        }
        points.pose(config, posed)?;
        let (_, deep) = finger_state(hand, scene, posed, f, distance, tolerance);
        if deep {
            continue;
        }
        let p = posed.link_poses[pad.link] * pad.centre_in_link;
        hand.hand().robot().point_jacobian(&posed.link_poses, pad.link, &pad.centre_in_link, &mut jac)?;
        let toward = centre - p;
        let step: Vec<f64> = dofs
            .iter()
            .map(|&d| {
                let v = jac.fixed_view::<3, 1>(0, d).dot(&toward);
                v.signum() * (hi[d] - lo[d]) / CLOSE_STEPS as f64
            })
            .collect();
        let mut contact = false;
        for _ in 0..CLOSE_STEPS {
            let before = config.q.clone();
            for (k, &d) in dofs.iter().enumerate() {
                config.q[d] = (config.q[d] + step[k]).clamp(lo[d], hi[d]);
            }
            if config.q == before {
                break;
            }
            points.pose(config, posed)?;
            let (touching, deep) = finger_state(hand, scene, posed, f, distance, tolerance);
            if deep {
                config.q = before;
                break;
            }
            if touching >= MIN_FINGER_CONTACTS {
                contact = true;
            } else if contact {
                // Slid off: the last touching step is the grasp.
                config.q = before;
                break;
            }
        }
    }
    Ok(())
}
