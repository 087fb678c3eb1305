//! Signed distances between the point cloud and the inflated link boxes (thesis Fig. 6.5) and
//! their linearisation in the joint step, the rows of the collision penalty (6.16).
//!
//! For every link box `B_k` at a waypoint, the object (and obstacle) points inside `B_k` inflated
//! by `d_check` are collected; each point `o` is projected onto the surface of `B_k` (the nearest
//! face for a point inside, the closest point for one outside), giving the box point `p` and the
//! outward face normal `n`, so that `sd(B_k, o) = (o - p)^T n` is negative inside. The
//! `points_per_box` points of smallest `sd` (thesis: one, the critical point `l_k^*`) become rows
//! `sd + g^T dq` with `g = -J_p^T n` (the box point moves with the link by `J_p dq`). Ground rows:
//! each box's lowest corner (its lowest point) when closer than `d_check` to the plane,
//! `sd = (p - q_g)^T n_g`, `g = J_p^T n_g`. Boxes of links that no DOF moves (the palm) give no rows:
//! the fingers cannot change them.

use dexplan_geometry::robot::{HandModel, HandSurface, PosedSurface};
use nalgebra::{Matrix3xX, Point3, Vector3};

use crate::precision::CollisionScene;

/// One linearised signed distance at a waypoint: `sd(dq) ~ sd + g^T dq`.
#[derive(Debug, Clone, PartialEq)]
pub struct DistanceRow {
    /// Waypoint index.
    pub sample: usize,
    /// Signed distance at the current joints (m; negative: penetration).
    pub sd: f64,
    /// Gradient with respect to the DOFs of that waypoint (m per rad or m).
    pub gradient: Vec<f64>,
}

/// Reusable buffers of [`rows_at`].
#[derive(Debug, Default, Clone)]
pub struct RowScratch {
    near: Vec<(f64, Point3<f64>)>,
}

/// Whether any DOF moves each link box of `surface` (boxes of the palm and of fixed links do not).
pub fn moving_boxes(hand: &HandModel, surface: &HandSurface) -> Vec<bool> {
    let robot = hand.robot();
    surface
        .boxes()
        .iter()
        .map(|b| {
            let mut link = b.link;
            loop {
                if link == hand.palm_link() {
                    return false;
                }
                let Some(j) = robot.links()[link].parent_joint else { return false };
                let joint = &robot.joints()[j];
                if joint.coupling.is_some() {
                    return true;
                }
                link = joint.parent;
            }
        })
        .collect()
}

/// Appends the rows of waypoint `sample` (posed as `posed`) to `out`.
#[allow(clippy::too_many_arguments)]
pub fn rows_at(
    hand: &HandModel,
    surface: &HandSurface,
    moving: &[bool],
    scene: &CollisionScene,
    posed: &PosedSurface,
    sample: usize,
    d_check: f64,
    points_per_box: usize,
    jac: &mut Matrix3xX<f64>,
    scratch: &mut RowScratch,
    out: &mut Vec<DistanceRow>,
) {
    let robot = hand.robot();
    let mut push =
        |link: usize, p_world: &Point3<f64>, dir: &Vector3<f64>, sd: f64, out: &mut Vec<DistanceRow>| {
            let p_link = posed.link_poses[link].inverse_transform_point(p_world);
            if robot.point_jacobian_translational(&posed.link_poses, link, &p_link, jac).is_err() {
                return;
            }
            let gradient: Vec<f64> = (0..jac.ncols()).map(|d| jac.column(d).dot(dir)).collect();
            if gradient.iter().any(|g| g.abs() > 1e-12) {
                out.push(DistanceRow { sample, sd, gradient });
            }
        };
    for (k, b) in posed.boxes.iter().enumerate() {
        if !moving[k] {
            continue;
        }
        let link = surface.boxes()[k].link;
        let inflated = b.inflated(d_check);
        let radius = inflated.half_extents.norm();
        scratch.near.clear();
        for tree in std::iter::once(&scene.object).chain(scene.obstacles.as_ref()) {
            tree.for_each_within(&b.center(), radius, |j| {
                let o = tree.points()[j];
                if inflated.contains(&o) {
                    scratch.near.push((b.signed_distance(&o), o));
                }
            });
        }
        // The `points_per_box` smallest distances, ties by position (deterministic).
        let key = |a: &(f64, Point3<f64>)| (a.0, a.1.x, a.1.y, a.1.z);
        let order = |a: &(f64, Point3<f64>), b: &(f64, Point3<f64>)| {
            key(a).partial_cmp(&key(b)).unwrap_or(std::cmp::Ordering::Equal)
        };
        let keep = points_per_box.min(scratch.near.len());
        if keep > 0 && keep < scratch.near.len() {
            scratch.near.select_nth_unstable_by(keep - 1, order);
        }
        scratch.near[..keep].sort_by(order);
        for (_, o) in &scratch.near[..keep] {
            let (p, n) = b.closest_surface_point(o);
            push(link, &p, &-n, (o - p).dot(&n), out);
        }
        if let Some(g) = &scene.ground {
            // The lowest corner (the box's lowest point), when within d_check of the plane.
            let lowest = b
                .corners()
                .into_iter()
                .map(|c| ((c - g.point).dot(&g.normal), c))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((h, c)) = lowest.filter(|(h, _)| *h < d_check) {
                push(link, &c, &g.normal, h, out);
            }
        }
    }
}

/// The deepest penetration (m) of the hand posed as `posed` into the scene: the
/// [`CollisionScene::penetration`] of the precision planner (object and obstacle points inside
/// link boxes, hand points and box corners below the ground).
pub fn penetration(scene: &CollisionScene, posed: &PosedSurface) -> f64 {
    scene.penetration(posed)
}
