//! Grasp semantics guessed from the kinematic tree, for hands without a
//! sidecar (or with a partial one). All guesses are made at the middle of the
//! DOF ranges, in the palm frame:
//!
//! * **Tip candidates**: links below the palm with geometry, none of whose
//!   descendants has geometry, moved by at least one joint (a knuckle carrying
//!   a finger is therefore never a tip).
//! * **Parallel linkages**: URDF is a tree, so a four-bar finger (Robotiq
//!   2F-85 style: outer knuckle actuated, inner knuckle mimicking it) is cut
//!   open and its inner knuckle ends as a leaf. A candidate is such a knuckle,
//!   not a finger, when its far end (the geometry point farthest from its
//!   joint) lies on a link of another candidate's chain, that candidate's
//!   chain is moved by the same DOFs, and that candidate reaches farther along
//!   the approach axis: the knuckle closes a loop onto the finger.
//! * **Approach axis**: from the palm origin to the mean of the pads, snapped
//!   to the nearest palm axis within 35 degrees; palm +z if degenerate.
//! * **Pads** (desired contact surfaces): on each fingertip, the collision
//!   elements whose surface reaches within 2 mm of the innermost point
//!   towards the other finger(s) (the centroid of the other tips, across the
//!   approach axis), with that inward direction as the normal and a 60 degree
//!   cone (flat faces: only the inner face; curved pads: their inner part).
//! * **Opening direction** of a two-finger hand: the first finger's prismatic
//!   axis when it has one, else the line between the pads across the approach
//!   axis, from finger 1 towards finger 0.
//! * **Opening range**: the gap between the two pads along the opening
//!   direction with every DOF at its lower and at its upper limit.

use nalgebra::{Isometry3, Point3, Unit, Vector3};

use super::hand::ContactSurface;
use super::{JointKind, LinkGeometry, RobotModel};

/// Pad elements reaching within this of the innermost one count as pads (m).
const PAD_DEPTH: f64 = 0.002;
/// Half-angle of the guessed pad normal cone (rad).
const PAD_CONE_DEG: f64 = 60.0;
/// A knuckle's far end closes a loop when within this of a finger link's box (m).
const LOOP_TOLERANCE: f64 = 0.004;

/// The geometry a link is sampled from: its collisions, else its visuals.
pub(crate) fn geometry_of(robot: &RobotModel, l: usize) -> &[LinkGeometry] {
    let link = &robot.links()[l];
    if link.collisions.is_empty() { &link.visuals } else { &link.collisions }
}

fn has_geometry(robot: &RobotModel, l: usize) -> bool {
    !geometry_of(robot, l).is_empty()
}

/// Link poses in the palm frame at the middle of the DOF ranges.
pub(crate) fn palm_poses(robot: &RobotModel, palm: usize, q: &[f64]) -> Vec<Isometry3<f64>> {
    let mut poses = vec![Isometry3::identity(); robot.num_links()];
    if robot.link_poses(&Isometry3::identity(), q, &mut poses).is_err() {
        return poses;
    }
    let palm_from_root = poses[palm].inverse();
    poses.iter().map(|p| palm_from_root * p).collect()
}

/// Middle of every DOF range.
pub(crate) fn centre_q(robot: &RobotModel) -> Vec<f64> {
    let mut q = vec![0.0; robot.num_dofs()];
    let _ = robot.dof_centres(&mut q);
    q
}

/// Hull points (palm frame) of one element of link `l`.
fn element_points(robot: &RobotModel, poses: &[Isometry3<f64>], l: usize, e: usize) -> Vec<Point3<f64>> {
    let g = &geometry_of(robot, l)[e];
    let m = poses[l] * g.link_from_geometry;
    g.shape.hull_points().iter().map(|p| m * p).collect()
}

fn link_points(robot: &RobotModel, poses: &[Isometry3<f64>], l: usize) -> Vec<Point3<f64>> {
    (0..geometry_of(robot, l).len()).flat_map(|e| element_points(robot, poses, l, e)).collect()
}

fn mean(points: &[Point3<f64>]) -> Option<Vector3<f64>> {
    (!points.is_empty())
        .then(|| points.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / points.len() as f64)
}

/// Whether `t` is moved by a movable joint between the palm and itself.
fn moved(robot: &RobotModel, palm: usize, t: usize) -> bool {
    let mut cur = t;
    while cur != palm {
        let Some(ji) = robot.links()[cur].parent_joint else { return false };
        if robot.joints()[ji].kind != JointKind::Fixed {
            return true;
        }
        cur = robot.joints()[ji].parent;
    }
    false
}

/// Links from `palm` (exclusive) to `tip` (inclusive).
fn chain(robot: &RobotModel, palm: usize, tip: usize) -> Vec<usize> {
    let mut links = Vec::new();
    let mut cur = tip;
    while cur != palm {
        links.push(cur);
        match robot.parent_link(cur) {
            Some(p) => cur = p,
            None => break,
        }
    }
    links.reverse();
    links
}

fn chain_dofs(robot: &RobotModel, links: &[usize]) -> Vec<usize> {
    let mut d: Vec<usize> = links
        .iter()
        .filter_map(|&l| robot.links()[l].parent_joint)
        .filter_map(|j| robot.joints()[j].coupling.filter(|_| robot.joints()[j].kind != JointKind::Fixed))
        .map(|c| c.dof)
        .collect();
    d.sort_unstable();
    d.dedup();
    d
}

/// A guessed tip that was set aside, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Excluded {
    /// The link.
    pub link: usize,
    /// Why it is not a finger.
    pub reason: String,
}

/// Fingertip links below `palm`, and the leaf links that were set aside as
/// parts of parallel linkages.
pub(crate) fn infer_tips(robot: &RobotModel, palm: usize) -> (Vec<usize>, Vec<Excluded>) {
    let n = robot.num_links();
    let mut below = vec![false; n];
    for l in (1..n).rev() {
        if let Some(p) = robot.parent_link(l) {
            below[p] |= below[l] || has_geometry(robot, l);
        }
    }
    let under = |l: usize| l != palm && robot.is_ancestor(palm, l) && moved(robot, palm, l);
    let candidates: Vec<usize> =
        (0..n).filter(|&l| under(l) && has_geometry(robot, l) && !below[l]).collect();
    if candidates.is_empty() {
        let leaves = (0..n).filter(|&l| under(l) && robot.links()[l].child_joints.is_empty()).collect();
        return (leaves, Vec::new());
    }
    let poses = palm_poses(robot, palm, &centre_q(robot));
    let centres: Vec<Vector3<f64>> =
        candidates.iter().map(|&c| mean(&link_points(robot, &poses, c)).unwrap_or_default()).collect();
    let approach = guess_approach(&centres);
    let reach = |l: usize| {
        link_points(robot, &poses, l)
            .iter()
            .map(|p| p.coords.dot(&approach))
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let mut excluded = Vec::new();
    for &c in &candidates {
        let origin = poses[c].translation.vector;
        let Some(far) = link_points(robot, &poses, c)
            .into_iter()
            .max_by(|a, b| (a.coords - origin).norm().total_cmp(&(b.coords - origin).norm()))
        else {
            continue;
        };
        let c_dofs = chain_dofs(robot, &chain(robot, palm, c));
        for &t in candidates.iter().filter(|&&t| t != c) {
            let t_chain = chain(robot, palm, t);
            let t_dofs = chain_dofs(robot, &t_chain);
            if c_dofs.is_empty() || !c_dofs.iter().all(|d| t_dofs.contains(d)) || reach(c) >= reach(t) {
                continue;
            }
            let touched =
                t_chain.iter().copied().filter(|&k| !robot.is_ancestor(k, c) && has_geometry(robot, k)).find(
                    |&k| {
                        (0..geometry_of(robot, k).len()).any(|e| {
                            let g = &geometry_of(robot, k)[e];
                            let to_elem = (poses[k] * g.link_from_geometry).inverse();
                            let local: Vec<Point3<f64>> = g.shape.hull_points();
                            let p = to_elem * far;
                            (0..3).all(|a| {
                                let lo = local.iter().map(|q| q[a]).fold(f64::INFINITY, f64::min);
                                let hi = local.iter().map(|q| q[a]).fold(f64::NEG_INFINITY, f64::max);
                                p[a] >= lo - LOOP_TOLERANCE && p[a] <= hi + LOOP_TOLERANCE
                            })
                        })
                    },
                );
            if let Some(k) = touched {
                excluded.push(Excluded {
                    link: c,
                    reason: format!(
                        "its far end lies on '{}' (finger '{}'), which moves with the same DOF: \
                         a parallel-linkage knuckle, not a finger",
                        robot.links()[k].name,
                        robot.links()[t].name
                    ),
                });
                break;
            }
        }
    }
    let tips = candidates.into_iter().filter(|c| !excluded.iter().any(|e| e.link == *c)).collect();
    (tips, excluded)
}

/// The direction from the palm origin to the mean of `points`, snapped to the
/// nearest palm axis within 35 degrees; +z when degenerate.
fn guess_approach(points: &[Vector3<f64>]) -> Vector3<f64> {
    let Some(m) = (!points.is_empty()).then(|| points.iter().sum::<Vector3<f64>>() / points.len() as f64)
    else {
        return Vector3::z();
    };
    let Some(d) = Unit::try_new(m, 1e-4) else { return Vector3::z() };
    let k = d.iamax();
    let mut axis = Vector3::zeros();
    axis[k] = d[k].signum();
    if d.dot(&axis) >= 35f64.to_radians().cos() { axis } else { d.into_inner() }
}

/// The guessed approach axis (palm frame) of a hand with these fingertips.
pub(crate) fn infer_approach(robot: &RobotModel, palm: usize, tips: &[usize]) -> Unit<Vector3<f64>> {
    let poses = palm_poses(robot, palm, &centre_q(robot));
    let centres: Vec<Vector3<f64>> =
        tips.iter().filter_map(|&t| mean(&link_points(robot, &poses, t))).collect();
    Unit::new_normalize(guess_approach(&centres))
}

/// Guessed pads: per fingertip, its innermost collision elements with an inward normal cone.
pub(crate) fn infer_pads(
    robot: &RobotModel,
    palm: usize,
    tips: &[usize],
    approach: &Unit<Vector3<f64>>,
) -> Vec<ContactSurface> {
    let whole =
        |t: usize| ContactSurface { link: t, geometry: None, normal: None, max_angle: std::f64::consts::PI };
    if tips.len() < 2 {
        return tips.iter().map(|&t| whole(t)).collect();
    }
    let poses = palm_poses(robot, palm, &centre_q(robot));
    let centres: Vec<Vector3<f64>> =
        tips.iter().map(|&t| mean(&link_points(robot, &poses, t)).unwrap_or_default()).collect();
    let mut out = Vec::new();
    for (i, &t) in tips.iter().enumerate() {
        let others: Vector3<f64> =
            centres.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, c)| c).sum::<Vector3<f64>>()
                / (tips.len() - 1) as f64;
        let d = others - centres[i];
        let d = d - approach.into_inner() * d.dot(approach);
        let Some(inward) = Unit::try_new(d, 1e-9) else {
            out.push(whole(t));
            continue;
        };
        let n = geometry_of(robot, t).len();
        let reach: Vec<f64> = (0..n)
            .map(|e| {
                element_points(robot, &poses, t, e)
                    .iter()
                    .map(|p| p.coords.dot(&inward))
                    .fold(f64::NEG_INFINITY, f64::max)
            })
            .collect();
        let best = reach.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let normal_in_link = Unit::new_normalize(poses[t].rotation.inverse() * inward.into_inner());
        let chosen: Vec<usize> = (0..n).filter(|&e| reach[e] >= best - PAD_DEPTH).collect();
        let all = chosen.len() == n;
        for e in chosen {
            out.push(ContactSurface {
                link: t,
                geometry: if all && n == 1 { None } else { Some(e) },
                normal: Some(normal_in_link),
                max_angle: PAD_CONE_DEG.to_radians(),
            });
            if all && n == 1 {
                break;
            }
        }
    }
    out
}

/// The opening direction (palm frame, from finger 1 towards finger 0) of a
/// two-finger hand.
pub(crate) fn infer_opening(
    robot: &RobotModel,
    palm: usize,
    tips: &[usize],
    pads: &[ContactSurface],
    approach: &Unit<Vector3<f64>>,
) -> Option<Unit<Vector3<f64>>> {
    if tips.len() != 2 {
        return None;
    }
    let poses = palm_poses(robot, palm, &centre_q(robot));
    let c0 = mean(&pad_points(robot, &poses, tips[0], pads))?;
    let c1 = mean(&pad_points(robot, &poses, tips[1], pads))?;
    let d = c0 - c1;
    let prismatic = chain(robot, palm, tips[0]).iter().find_map(|&l| {
        let j = &robot.joints()[robot.links()[l].parent_joint?];
        (j.kind == JointKind::Prismatic).then(|| poses[l].rotation * j.axis.into_inner())
    });
    let axis = match prismatic {
        Some(a) => a,
        None => d - approach.into_inner() * d.dot(approach),
    };
    let s = if axis.dot(&d) < 0.0 { -1.0 } else { 1.0 };
    Unit::try_new(axis * s, 1e-9)
}

/// Hull points (palm frame) of the pad elements of fingertip `tip`.
fn pad_points(
    robot: &RobotModel,
    poses: &[Isometry3<f64>],
    tip: usize,
    pads: &[ContactSurface],
) -> Vec<Point3<f64>> {
    let n = geometry_of(robot, tip).len();
    let mine: Vec<&ContactSurface> = pads.iter().filter(|c| c.link == tip).collect();
    (0..n)
        .filter(|&e| mine.is_empty() || mine.iter().any(|c| c.geometry.is_none_or(|g| g == e)))
        .flat_map(|e| element_points(robot, poses, tip, e))
        .collect()
}

/// The gap between the pads of the first two fingers along `opening` at
/// actuated DOFs `q` (0 when they overlap).
pub(crate) fn pad_gap(
    robot: &RobotModel,
    palm: usize,
    tips: &[usize],
    pads: &[ContactSurface],
    opening: &Unit<Vector3<f64>>,
    q: &[f64],
) -> Option<f64> {
    if tips.len() < 2 {
        return None;
    }
    let poses = palm_poses(robot, palm, q);
    let p0 = pad_points(robot, &poses, tips[0], pads);
    let p1 = pad_points(robot, &poses, tips[1], pads);
    let a = p0.iter().map(|p| p.coords.dot(opening)).fold(f64::INFINITY, f64::min);
    let b = p1.iter().map(|p| p.coords.dot(opening)).fold(f64::NEG_INFINITY, f64::max);
    (a.is_finite() && b.is_finite()).then(|| (a - b).max(0.0))
}
