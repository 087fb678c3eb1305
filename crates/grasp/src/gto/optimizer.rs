//! The GTO loop (thesis ch. 6, eq. 6.14-6.17): from the pre-grasp to a grasp, fingers optimised
//! against the point cloud along an interpolated palm path.
//!
//! The start is naive finger closing: the DOFs interpolated linearly from the pre-grasp to the
//! grasp while the palm follows its path. Each iteration poses every waypoint, stops when no
//! waypoint before the grasp penetrates the scene by more than the tolerance, else collects the
//! distance rows ([`super::distance`]), solves the convexified step ([`super::qp`]), updates the
//! waypoints and grows the penalty `c <- mu c` (Sec. 6.3, after (6.17)).

use std::time::Instant;

use dexplan_geometry::robot::{
    HandConfig, HandModel, HandSurface, JointKind, PosedSurface, SampleCount, SurfaceOptions,
};
use dexplan_geometry::{KdTree, PointCloud};
use nalgebra::{DVector, Isometry3, Matrix3xX, UnitQuaternion};
use rayon::prelude::*;

use super::distance::{DistanceRow, RowScratch, moving_boxes, rows_at};
use super::pregrasp::{
    PalmPlan, canonical_rotation, derived_lift, ground_rise, hand_radius, opening_signs, palm_path,
    pregrasp_q,
};
use super::qp::{StepBounds, solve_step};
use super::settings::GtoSettings;
use crate::error::{GraspError, Result};
use crate::precision::{CollisionScene, Ground};

/// Points sampled on the hand surface for the penetration check below the ground (`N_p` of ch. 6).
const SURFACE_POINTS: usize = 450;
/// Joint values may exceed the limits by this much in a grasp file (rounding), then are clamped.
const LIMIT_SLACK: f64 = 1e-6;

/// Where the time of one [`TrajectoryOptimizer::plan`] went (s).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GtoTimes {
    /// Signed distances and their Jacobians (Fig. 6.5, (6.16)).
    pub distances: f64,
    /// The QPs (6.17).
    pub qp: f64,
    /// Penetration checks of the waypoints (start, after every step).
    pub checks: f64,
}

/// A planned trajectory: `S` waypoints from the pre-grasp to the grasp.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// `world_from_palm` per waypoint (the predefined palm path).
    pub palm: Vec<Isometry3<f64>>,
    /// Optimised DOFs per waypoint (`q_1 = q_pregrasp`, `q_S = q_final`).
    pub q: Vec<DVector<f64>>,
    /// The naive start: DOFs interpolated linearly (finger closing along the palm path).
    pub naive_q: Vec<DVector<f64>>,
    /// Lift of the pre-grasp along the approach axis (m).
    pub lift: f64,
    /// Rise of the pre-grasp along the ground normal (m; 0 without ground).
    pub rise: f64,
    /// Convexified steps solved.
    pub iterations: usize,
    /// Penetration (m) of every waypoint of the optimised trajectory.
    pub penetration: Vec<f64>,
    /// Penetration (m) of every waypoint of the naive start.
    pub naive_penetration: Vec<f64>,
    /// No waypoint before the grasp penetrates by more than the tolerance.
    pub collision_free: bool,
    /// The same for the naive start.
    pub naive_collision_free: bool,
    /// Wall-clock time of [`TrajectoryOptimizer::plan`] (s); not part of the result proper.
    pub seconds: f64,
    /// Its breakdown.
    pub times: GtoTimes,
}

impl Trajectory {
    /// Deepest penetration (m) before the grasp (the last waypoint, the grasp itself, is the
    /// planner's responsibility).
    pub fn max_penetration(&self) -> f64 {
        before_grasp(&self.penetration)
    }

    /// [`Self::max_penetration`] of the naive start.
    pub fn naive_max_penetration(&self) -> f64 {
        before_grasp(&self.naive_penetration)
    }
}

fn before_grasp(p: &[f64]) -> f64 {
    p[..p.len().saturating_sub(1)].iter().copied().fold(0.0, f64::max)
}

/// GTO for one hand and scene; plans trajectories to any number of grasps.
#[derive(Debug)]
pub struct TrajectoryOptimizer {
    hand: HandModel,
    surface: HandSurface,
    moving: Vec<bool>,
    scene: CollisionScene,
    settings: GtoSettings,
    delta_q: Vec<f64>,
    trust: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl TrajectoryOptimizer {
    /// Prepares `hand` against the object `cloud`, optional obstacles (collision only) and ground.
    pub fn new(
        hand: &HandModel,
        cloud: &PointCloud,
        obstacles: Option<&PointCloud>,
        ground: Option<Ground>,
        settings: &GtoSettings,
    ) -> Result<Self> {
        settings.validate()?;
        if cloud.is_empty() {
            return Err(GraspError::invalid("the object cloud is empty"));
        }
        if cloud.points().iter().any(|p| !p.coords.iter().all(|v| v.is_finite())) {
            return Err(GraspError::invalid("the object cloud has non-finite points"));
        }
        let opts = SurfaceOptions { count: SampleCount::Total(SURFACE_POINTS), ..SurfaceOptions::default() };
        let surface = HandSurface::sample(hand, &opts)?;
        let moving = moving_boxes(hand, &surface);
        let object = KdTree::from_cloud(cloud)?;
        let obstacles = obstacles.filter(|o| !o.is_empty()).map(KdTree::from_cloud).transpose()?;
        let scene = CollisionScene { object, obstacles, ground };
        let (lower, upper) = hand.robot().dof_limits();
        let finger_length = finger_length(hand, &surface)?;
        let closing = super::pregrasp::closing_dofs(hand);
        let robot = hand.robot();
        let scale: Vec<f64> = robot
            .dofs()
            .iter()
            .map(|d| if robot.joints()[d.joint].kind == JointKind::Prismatic { finger_length } else { 1.0 })
            .collect();
        let delta_q = scale.iter().map(|s| settings.delta_q * s).collect();
        let trust = scale
            .iter()
            .zip(&closing)
            .map(|(s, &c)| s * if c { settings.delta_delta_q } else { settings.delta_delta_q_shared })
            .collect();
        Ok(Self {
            hand: hand.clone(),
            surface,
            moving,
            scene,
            settings: *settings,
            delta_q,
            trust,
            lower,
            upper,
        })
    }

    /// The settings.
    pub fn settings(&self) -> &GtoSettings {
        &self.settings
    }

    /// The hand.
    pub fn hand(&self) -> &HandModel {
        &self.hand
    }

    /// The collision scene (object, obstacles, ground).
    pub fn scene(&self) -> &CollisionScene {
        &self.scene
    }

    /// The hand surface (link boxes) the distances are computed for.
    pub fn surface(&self) -> &HandSurface {
        &self.surface
    }

    /// `Delta_q` per DOF (rad or m).
    pub fn step_bounds(&self) -> &[f64] {
        &self.delta_q
    }

    /// `Delta_delta_q` per DOF (rad or m).
    pub fn trust_region(&self) -> &[f64] {
        &self.trust
    }

    /// Checks a grasp configuration: DOF count, finite values, joints within the limits.
    fn check(&self, grasp: &HandConfig) -> Result<DVector<f64>> {
        let n = self.hand.num_dofs();
        if grasp.q.len() != n {
            return Err(GraspError::invalid(format!(
                "has {} joint values but hand '{}' has {n} DOFs",
                grasp.q.len(),
                self.hand.name()
            )));
        }
        let t = grasp.palm.translation.vector;
        let r = grasp.palm.rotation;
        if !(t.iter().chain(r.coords.iter()).chain(grasp.q.iter()).all(|v| v.is_finite())) {
            return Err(GraspError::invalid("palm pose or joints are not finite"));
        }
        let mut q = grasp.q.clone();
        for d in 0..n {
            if q[d] < self.lower[d] - LIMIT_SLACK || q[d] > self.upper[d] + LIMIT_SLACK {
                return Err(GraspError::invalid(format!(
                    "DOF {} = {} is outside its limits [{}, {}]",
                    self.hand.robot().dofs()[d].name,
                    q[d],
                    self.lower[d],
                    self.upper[d]
                )));
            }
            q[d] = q[d].clamp(self.lower[d], self.upper[d]);
        }
        Ok(q)
    }

    /// Plans the trajectory to `grasp`. Errors only on malformed input (wrong DOF count,
    /// non-finite values, joints outside their limits).
    pub fn plan(&self, grasp: &HandConfig) -> Result<Trajectory> {
        let start = Instant::now();
        let s = &self.settings;
        let q_final = self.check(grasp)?;
        let signs = opening_signs(&self.hand, &self.surface, &q_final)?;
        let q_pre = pregrasp_q(&q_final, &signs, (&self.lower, &self.upper), s.open_fraction);
        let approach = grasp.palm.rotation * self.hand.approach_axis().into_inner();
        let pre_rotation = if s.canonical_orientation {
            canonical_rotation(&grasp.palm.rotation)
        } else {
            grasp.palm.rotation
        };
        let radius = hand_radius(&self.hand, &self.surface, &[&q_pre, &q_final])?;
        let clear = match s.lift {
            Some(l) => l,
            None => derived_lift(&grasp.palm, &approach, self.scene.object.points(), radius, s.d_check),
        };
        let (rise, up) = match &self.scene.ground {
            Some(g) => {
                let first = grasp.palm.translation.vector - approach * (2.0 * clear);
                (ground_rise(&first, radius, s.d_check, &g.point, &g.normal), g.normal.into_inner())
            }
            None => (0.0, nalgebra::Vector3::z()),
        };
        let PalmPlan { lift, rise, path: palm } =
            palm_path(&grasp.palm, &approach, clear, rise, &up, &pre_rotation, s.samples);
        let last = (s.samples - 1) as f64;
        let naive_q: Vec<DVector<f64>> =
            (0..s.samples).map(|k| &q_pre + (&q_final - &q_pre) * (k as f64 / last)).collect();
        let mut posed = self.surface.posed_buffers(&self.hand);
        let mut times = GtoTimes::default();
        let clock = Instant::now();
        let naive_penetration = self.penetrations(&palm, &naive_q, &mut posed)?;
        times.checks += clock.elapsed().as_secs_f64();
        let tol = s.collision_tolerance;
        let naive_collision_free = before_grasp(&naive_penetration) <= tol;
        let mut q = naive_q.clone();
        let mut penetration = naive_penetration.clone();
        let mut iterations = 0;
        let mut c = s.c0;
        let mut rows: Vec<DistanceRow> = Vec::new();
        let mut jac = Matrix3xX::zeros(self.hand.num_dofs());
        let mut scratch = RowScratch::default();
        let bounds = StepBounds {
            delta_q: &self.delta_q,
            trust: &self.trust,
            limits: (&self.lower, &self.upper),
            d_safe: s.d_safe,
        };
        while before_grasp(&penetration) > tol && iterations < s.max_iterations {
            rows.clear();
            let clock = Instant::now();
            for k in 1..s.samples - 1 {
                self.pose(&palm[k], &q[k], &mut posed)?;
                rows_at(
                    &self.hand,
                    &self.surface,
                    &self.moving,
                    &self.scene,
                    &posed,
                    k,
                    s.d_check,
                    s.points_per_box,
                    &mut jac,
                    &mut scratch,
                    &mut rows,
                );
            }
            times.distances += clock.elapsed().as_secs_f64();
            if rows.is_empty() {
                break;
            }
            let clock = Instant::now();
            let step = solve_step(&q, &rows, c, &bounds)?;
            times.qp += clock.elapsed().as_secs_f64();
            let Some(step) = step else { break };
            for (qk, dk) in q.iter_mut().zip(&step) {
                *qk += dk;
                for d in 0..qk.len() {
                    qk[d] = qk[d].clamp(self.lower[d], self.upper[d]);
                }
            }
            iterations += 1;
            c *= s.mu;
            let clock = Instant::now();
            penetration = self.penetrations(&palm, &q, &mut posed)?;
            times.checks += clock.elapsed().as_secs_f64();
        }
        let collision_free = before_grasp(&penetration) <= tol;
        Ok(Trajectory {
            palm,
            q,
            naive_q,
            lift,
            rise,
            iterations,
            penetration,
            naive_penetration,
            collision_free,
            naive_collision_free,
            seconds: start.elapsed().as_secs_f64(),
            times,
        })
    }

    /// [`Self::plan`] for many grasps in parallel (rayon), results in input order.
    pub fn plan_all(&self, grasps: &[HandConfig]) -> Vec<Result<Trajectory>> {
        grasps.par_iter().map(|g| self.plan(g)).collect()
    }

    fn pose(&self, palm: &Isometry3<f64>, q: &DVector<f64>, posed: &mut PosedSurface) -> Result<()> {
        let config = HandConfig { palm: *palm, q: q.clone() };
        Ok(self.surface.transform_into(&self.hand, &config, posed)?)
    }

    fn penetrations(
        &self,
        palm: &[Isometry3<f64>],
        q: &[DVector<f64>],
        posed: &mut PosedSurface,
    ) -> Result<Vec<f64>> {
        palm.iter()
            .zip(q)
            .map(|(p, qk)| {
                self.pose(p, qk, posed)?;
                Ok(self.scene.penetration(posed))
            })
            .collect()
    }
}

/// Mean distance (m) from the palm origin to the fingertip box centres at the initial DOFs: the
/// lever that turns the angular bounds into prismatic ones.
fn finger_length(hand: &HandModel, surface: &HandSurface) -> Result<f64> {
    let tips = super::pregrasp::tip_points(hand, surface);
    let mut poses = vec![Isometry3::identity(); hand.robot().num_links()];
    hand.link_poses(&hand.initial_config(Isometry3::identity()), &mut poses)?;
    let n = tips.len().max(1) as f64;
    let mean = tips.iter().map(|(l, p)| (poses[*l] * p).coords.norm()).sum::<f64>() / n;
    Ok(if mean > 1e-6 { mean } else { 0.05 })
}

/// The rotation the pre-grasp of `grasp` takes with `settings` (for callers that show it).
pub fn pregrasp_rotation(grasp: &Isometry3<f64>, settings: &GtoSettings) -> UnitQuaternion<f64> {
    if settings.canonical_orientation { canonical_rotation(&grasp.rotation) } else { grasp.rotation }
}
