//! The hand of MDISF (thesis ch. 6, "Multi-Dimensional Iterative Surface Fitting" and "Fitting
//! Weights Reshaping"): the ch. 5 point representation ([`HandPoints`]: `N_p` points with outward
//! normals sampled area-uniformly, one box per link) with
//!
//! * the front surface that fits ("only the front surface is sampled"): palm points facing along
//!   the approach axis, a fingertip's desired contact surface when the hand marks one, and finger
//!   points facing the approach axis line at a half-closed reference configuration;
//! * the fitting weights of Fig. 6.4: per link a Gaussian over the point's position along the
//!   link's length `l` and width `w` (the two largest extents of its box),
//!   `Sigma = diag(l/2, w/0.1)` at the link centre for power grasps and `diag(l/5, w/0.1)` at the
//!   link's far end (the fingertip) for precision grasps, times the base weight of the link's class
//!   (palm, proximal/intermediate, distal: 0.1, 0.1, 1 and 0.01, 0.01, 1);
//! * the pyramid's downsampled fitting sets (Alg. 9 line 6: every `2^l`-th front point);
//! * the spread DOFs, which the volume regulation (6.12) leaves free, and the hand's reach, the
//!   length every distance of the planner is derived from.

use dexplan_geometry::robot::{HandConfig, HandModel};
use nalgebra::{Isometry3, Point3, Vector3};

use crate::error::Result;
use crate::mdisf::settings::{GraspMode, MdisfSettings};
use crate::precision::{HandPoints, PrecisionSettings};

/// The MDISF hand: points, front surface, weights and pyramid sets.
#[derive(Debug, Clone)]
pub struct MdisfHand {
    points: HandPoints,
    weights: Vec<f64>,
    levels: Vec<Vec<usize>>,
    spread: Vec<bool>,
    reach: f64,
}

impl MdisfHand {
    /// Samples `hand` (`settings.hand_points` points, area-uniform) and derives the front surface
    /// and the weights of `settings.mode`. Fails for hands with fewer than 3 fingers or without
    /// geometry.
    pub fn new(hand: &HandModel, settings: &MdisfSettings) -> Result<Self> {
        let per_tip = fingertip_share(hand, settings.hand_points);
        let ps = PrecisionSettings {
            hand_points: settings.hand_points,
            fingertip_points: per_tip,
            seed: settings.seed,
            ..Default::default()
        };
        let points = HandPoints::new(hand, &ps)?;
        let q_ref = points.open_q(0.5);
        let config = HandConfig { palm: Isometry3::identity(), q: q_ref };
        let mut posed = points.buffers();
        points.pose(&config, &mut posed)?;
        let front = front_surface(&points, &posed);
        let weights = shape_weights(&points, &front, settings.mode);
        let fit: Vec<usize> = (0..weights.len()).filter(|&i| weights[i] > 0.0).collect();
        let levels = (0..settings.levels).map(|l| fit.iter().copied().step_by(1 << l).collect()).collect();
        let spread = spread_dofs(hand, &posed.link_poses);
        let palm = posed.link_poses[hand.palm_link()].translation.vector;
        let reach = points
            .pads()
            .iter()
            .map(|p| (posed.link_poses[p.link] * p.centre_in_link).coords - palm)
            .map(|v| v.norm())
            .fold(0.0, f64::max)
            .max(1e-3);
        Ok(Self { points, weights, levels, spread, reach })
    }

    /// The ch. 5 point representation (surface, boxes, pads, limits).
    pub fn points(&self) -> &HandPoints {
        &self.points
    }

    /// The hand model.
    pub fn hand(&self) -> &HandModel {
        self.points.hand()
    }

    /// Fitting weight of every surface point (0 off the front surface).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// The fitting points of pyramid level `l` (every `2^l`-th front point).
    pub fn level(&self, l: usize) -> &[usize] {
        &self.levels[l.min(self.levels.len() - 1)]
    }

    /// Whether each DOF spreads the fingers (joint axis along the approach, or moving several
    /// fingers): not volume-regulated.
    pub fn spread(&self) -> &[bool] {
        &self.spread
    }

    /// Largest distance of a fingertip pad centre from the palm origin, half closed (m).
    pub fn reach(&self) -> f64 {
        self.reach
    }
}

/// Points per fingertip link for an area-uniform sample of `total` points.
fn fingertip_share(hand: &HandModel, total: usize) -> usize {
    let robot = hand.robot();
    let area = |l: usize| {
        let link = &robot.links()[l];
        let g = if link.collisions.is_empty() { &link.visuals } else { &link.collisions };
        g.iter().map(|e| e.shape.area()).sum::<f64>()
    };
    let all: f64 = (0..robot.num_links()).map(area).sum();
    let tips: f64 =
        hand.fingers().iter().map(|f| area(f.tip)).sum::<f64>() / hand.fingers().len().max(1) as f64;
    if all <= 0.0 { 1 } else { ((total as f64 * tips / all).round() as usize).max(1) }
}

/// Front-surface flags at the posed reference configuration (palm frame = world).
fn front_surface(points: &HandPoints, posed: &dexplan_geometry::robot::PosedSurface) -> Vec<bool> {
    let hand = points.hand();
    let s = points.surface();
    let a = hand.approach_axis().into_inner();
    let o = Point3::from(posed.link_poses[hand.palm_link()].translation.vector);
    let tips: Vec<usize> = hand.fingertip_links();
    let flagged_tip = |l: usize| (0..s.len()).any(|i| s.links()[i] == l && s.contact_flags()[i]);
    let flagged: Vec<bool> = tips.iter().map(|&t| flagged_tip(t)).collect();
    let centre = points
        .pads()
        .iter()
        .fold(Vector3::zeros(), |acc, p| acc + (posed.link_poses[p.link] * p.centre_in_link).coords)
        / points.pads().len().max(1) as f64;
    (0..s.len())
        .map(|i| {
            let (p, n) = (posed.points[i], posed.normals[i]);
            let link = s.links()[i];
            if s.fingers()[i].is_none() {
                return n.dot(&a) > 0.5;
            }
            if let Some(k) = tips.iter().position(|&t| t == link)
                && flagged[k]
            {
                return s.contact_flags()[i];
            }
            let foot = o + a * (p - o).dot(&a);
            let radial = foot - p;
            match radial.try_normalize(1e-6) {
                Some(r) => n.dot(&r) > 0.3,
                None => n.dot(&(Point3::from(centre) - p)) > 0.0,
            }
        })
        .collect()
}

/// The weights of Fig. 6.4 (0 off the front surface).
fn shape_weights(points: &HandPoints, front: &[bool], mode: GraspMode) -> Vec<f64> {
    let hand = points.hand();
    let s = points.surface();
    let tips = hand.fingertip_links();
    let (sigma_l, base) = match mode {
        GraspMode::Power => (0.5, [0.1, 0.1, 1.0]),
        GraspMode::Precision => (0.2, [0.01, 0.01, 1.0]),
    };
    (0..s.len())
        .map(|i| {
            if !front[i] {
                return 0.0;
            }
            let link = s.links()[i];
            let class = if s.fingers()[i].is_none() {
                0
            } else if tips.contains(&link) {
                2
            } else {
                1
            };
            let Some(lb) = s.boxes().iter().find(|b| b.link == link) else { return base[class] };
            let b = &lb.in_link;
            let local = b.pose.inverse_transform_point(&s.points_in_link()[i]);
            let n_local = b.pose.inverse_transform_vector(&s.normals_in_link()[i]);
            let normal_axis =
                (0..3).max_by(|&x, &y| n_local[x].abs().total_cmp(&n_local[y].abs())).unwrap_or(2);
            let mut axes: Vec<usize> = (0..3).filter(|&k| k != normal_axis).collect();
            axes.sort_by(|&x, &y| b.half_extents[y].total_cmp(&b.half_extents[x]));
            let (len, wid) = (axes[0], axes[1]);
            let (l, w) = (2.0 * b.half_extents[len], 2.0 * b.half_extents[wid]);
            let mean = match mode {
                GraspMode::Power => 0.0,
                GraspMode::Precision => {
                    // The end of the length axis farther from the link's joint (its frame origin).
                    let axis_in_link = b.pose.rotation * Vector3::ith(len, 1.0);
                    let toward = b.pose.translation.vector.dot(&axis_in_link);
                    if toward.abs() < 1e-9 { 0.0 } else { toward.signum() * b.half_extents[len] }
                }
            };
            let du = (local[len] - mean) / (sigma_l * l).max(1e-9);
            let dv = local[wid] / (10.0 * w).max(1e-9);
            base[class] * (-0.5 * (du * du + dv * dv)).exp()
        })
        .collect()
}

/// Spread DOFs: joint axis within 45 degrees of the approach axis, or moving several fingers.
fn spread_dofs(hand: &HandModel, poses: &[Isometry3<f64>]) -> Vec<bool> {
    let robot = hand.robot();
    let a = hand.approach_axis().into_inner();
    robot
        .dofs()
        .iter()
        .enumerate()
        .map(|(d, dof)| {
            let j = &robot.joints()[dof.joint];
            let axis = (poses[j.parent] * j.parent_from_joint).rotation * j.axis.into_inner();
            let fingers = hand.fingers().iter().filter(|f| f.dofs.contains(&d)).count();
            axis.dot(&a).abs() > std::f64::consts::FRAC_1_SQRT_2 || fingers > 1
        })
        .collect()
}
