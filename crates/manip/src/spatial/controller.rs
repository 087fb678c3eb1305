//! The ch. 7 architecture for a spatial grasp (thesis Fig. 7.2, section 7.2 "general 3D
//! manipulation"): one controller tick
//!
//! 1. state estimate: object pose from "vision", one contact per fingertip from the tactile
//!    readings (force-weighted mean point and normal; the last point seen, fixed on the link,
//!    while a finger reads nothing), object twist from the joint velocities through (7.2);
//! 2. high level: MIC (7.9) on the 6-D pose error `(p_r - p, log(R_r R^T))`, with the integral
//!    term -> object wrench `F` (world frame, about the object origin);
//! 3. mid level: the QP (7.10) with `d_c = 3` over the fingers in the grasp;
//! 4. low level: `tau = J_h^T f`, open loop (the simulated hand is gravity-compensated),
//!    clamped to the URDF efforts.
//!
//! A finger can be taken out of the grasp ([`SpatialController::set_free`]) for a finger gait
//! (ch. 9): the QP then runs over the others (one optimiser per grasp, built up front) and the
//! free finger's torques are left to the gait stage. A tick allocates nothing.

use dexplan_geometry::robot::{HandModel, RobotModel};
use dexplan_sim::scenarios::{CylinderReadings, Fingertip};
use nalgebra::{DMatrix, DVector, Isometry3, Point3, Vector3, Vector6};
use serde::{Deserialize, Serialize};

use super::grasp::{SpatialContact, SpatialGrasp, rotation_error};
use crate::error::{ManipError, Result};
use crate::force_opt::{ForceOptSettings, ForceOptStatus, ForceOptimizer};

/// Diagonal 6-D MIC gains in `(x, y, z, rx, ry, rz)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpatialGains {
    /// Stiffness `K^d` (thesis 8.5, BarrettHand MIC: `diag(50, 50, 50, 2.5, 2.5, 2.5)`).
    pub k: Vector6<f64>,
    /// Damping `B^d` (N s/m, N m s/rad).
    pub b: Vector6<f64>,
    /// Integral gain `I^d` (thesis 8.5: `diag(50, 50, 50, 1, 1, 5)`).
    pub i: Vector6<f64>,
}

impl Default for SpatialGains {
    fn default() -> Self {
        Self {
            k: Vector6::new(50.0, 50.0, 50.0, 2.5, 2.5, 2.5),
            b: Vector6::new(5.0, 5.0, 5.0, 0.05, 0.05, 0.05),
            i: Vector6::new(50.0, 50.0, 50.0, 1.0, 1.0, 5.0),
        }
    }
}

/// Settings of the spatial controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpatialSettings {
    /// MIC gains.
    pub gains: SpatialGains,
    /// QP weights, friction model and force bounds (`d_c` = 3).
    pub force_opt: ForceOptSettings,
    /// Object mass the controller believes (kg).
    pub nominal_mass: f64,
    /// Gravity acting on the object (m/s^2, world).
    pub gravity: Vector3<f64>,
}

impl Default for SpatialSettings {
    fn default() -> Self {
        Self {
            gains: SpatialGains::default(),
            force_opt: ForceOptSettings::default(),
            nominal_mass: 0.535,
            gravity: Vector3::new(0.0, 0.0, -9.81),
        }
    }
}

/// What the last tick computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialTick {
    /// Pose error `(p_r - p, log(R_r R^T))`.
    pub error: Vector6<f64>,
    /// Estimated object twist `(v, omega)`.
    pub twist: Vector6<f64>,
    /// Object wrench command `F`.
    pub force: Vector6<f64>,
    /// QP outcome.
    pub qp: ForceOptStatus,
    /// Fingers that read a tactile contact this tick.
    pub fingers_in_contact: usize,
}

/// One grasp (all fingers, or all but one): its fingers, grasp terms and QP.
struct GraspSet {
    fingers: Vec<usize>,
    grasp: SpatialGrasp,
    qp: ForceOptimizer,
    contacts: Vec<SpatialContact>,
    tmp: DVector<f64>,
}

/// The spatial MIC controller (see the module docs).
pub struct SpatialController {
    settings: SpatialSettings,
    robot: RobotModel,
    tips: Vec<Fingertip>,
    effort: Vec<f64>,
    world_from_palm: Isometry3<f64>,
    period: f64,
    sets: Vec<GraspSet>,
    active: usize,
    poses: Vec<Isometry3<f64>>,
    contacts: Vec<SpatialContact>,
    in_contact: Vec<bool>,
    last_in_link: Vec<Option<(Point3<f64>, Vector3<f64>)>>,
    integral: Vector6<f64>,
    tau: Vec<f64>,
    last: SpatialTick,
}

impl SpatialController {
    /// A controller for `hand` (root at `world_from_palm`) with contacts on `tips`, run every
    /// `period` seconds.
    pub fn new(
        hand: &HandModel,
        tips: &[Fingertip],
        world_from_palm: Isometry3<f64>,
        period: f64,
        settings: SpatialSettings,
    ) -> Result<Self> {
        if !(period.is_finite() && period > 0.0) {
            return Err(ManipError::invalid(format!("control period must be positive, got {period}")));
        }
        if !(settings.nominal_mass.is_finite() && settings.nominal_mass > 0.0) {
            return Err(ManipError::invalid(format!(
                "nominal mass must be positive, got {}",
                settings.nominal_mass
            )));
        }
        if tips.len() < 3 {
            return Err(ManipError::invalid(format!(
                "a spatial grasp needs >= 3 fingertips, got {}",
                tips.len()
            )));
        }
        let robot = hand.robot().clone();
        let n = robot.num_dofs();
        let mut sets = Vec::with_capacity(tips.len() + 1);
        let all: Vec<usize> = (0..tips.len()).collect();
        let mut groups = vec![all.clone()];
        if tips.len() > 3 {
            groups.extend((0..tips.len()).map(|f| all.iter().copied().filter(|&g| g != f).collect()));
        }
        for fingers in groups {
            let links: Vec<usize> = fingers.iter().map(|&f| tips[f].link).collect();
            let nc = fingers.len();
            sets.push(GraspSet {
                grasp: SpatialGrasp::new(&robot, world_from_palm, &links)?,
                qp: ForceOptimizer::new(6, 3, nc, settings.force_opt)?,
                contacts: vec![SpatialContact { point: Point3::origin(), normal: Vector3::x() }; nc],
                tmp: DVector::zeros(3 * nc),
                fingers,
            });
        }
        let effort = (0..n)
            .map(|d| {
                let j = &robot.joints()[robot.dofs()[d].joint];
                if j.effort > 0.0 { j.effort } else { f64::INFINITY }
            })
            .collect();
        Ok(Self {
            settings,
            poses: vec![Isometry3::identity(); robot.num_links()],
            robot,
            tips: tips.to_vec(),
            effort,
            world_from_palm,
            period,
            sets,
            active: 0,
            contacts: vec![SpatialContact { point: Point3::origin(), normal: Vector3::x() }; tips.len()],
            in_contact: vec![false; tips.len()],
            last_in_link: vec![None; tips.len()],
            integral: Vector6::zeros(),
            tau: vec![0.0; n],
            last: SpatialTick {
                error: Vector6::zeros(),
                twist: Vector6::zeros(),
                force: Vector6::zeros(),
                qp: ForceOptStatus { solved: false, iterations: 0, residual: 0.0 },
                fingers_in_contact: 0,
            },
        })
    }

    /// The settings.
    pub fn settings(&self) -> &SpatialSettings {
        &self.settings
    }

    /// What the last tick computed.
    pub fn last(&self) -> &SpatialTick {
        &self.last
    }

    /// The estimated contact of every finger at the last tick.
    pub fn contacts(&self) -> &[SpatialContact] {
        &self.contacts
    }

    /// Whether each finger read a tactile contact at the last tick.
    pub fn in_contact(&self) -> &[bool] {
        &self.in_contact
    }

    /// The fingers of the current grasp.
    pub fn grasp_fingers(&self) -> &[usize] {
        &self.sets[self.active].fingers
    }

    /// The optimised forces `(f_t1, f_t2, f_n)` of the current grasp's fingers.
    pub fn contact_forces(&self) -> &DVector<f64> {
        self.sets[self.active].qp.forces()
    }

    /// The current grasp map (6 x 3 n_c, about the object origin).
    pub fn grasp_map(&self) -> &DMatrix<f64> {
        &self.sets[self.active].grasp.g
    }

    /// Takes finger `free` out of the grasp (`None`: every finger holds). The QP of the new
    /// grasp starts from the previous forces of its fingers.
    pub fn set_free(&mut self, free: Option<usize>) -> Result<()> {
        let next = match free {
            None => 0,
            Some(f) if f < self.tips.len() && self.sets.len() > 1 => f + 1,
            Some(f) => {
                return Err(ManipError::invalid(format!(
                    "finger {f} cannot be freed ({} fingers; at least 3 must hold)",
                    self.tips.len()
                )));
            }
        };
        if next == self.active {
            return Ok(());
        }
        let mut prev = DVector::zeros(3 * self.sets[next].fingers.len());
        let old = &self.sets[self.active];
        for (i, f) in self.sets[next].fingers.iter().enumerate() {
            if let Some(j) = old.fingers.iter().position(|g| g == f) {
                prev.rows_mut(3 * i, 3).copy_from(&old.qp.forces().rows(3 * j, 3));
            } else {
                prev[3 * i + 2] = self.settings.force_opt.f_min;
            }
        }
        self.sets[next].qp.set_previous(&prev)?;
        self.active = next;
        Ok(())
    }

    /// Clears the integral term.
    pub fn reset_integral(&mut self) {
        self.integral = Vector6::zeros();
    }

    /// One control period: readings and the reference pose and twist in, joint torques out
    /// (the free finger's entries are zero).
    pub fn tick(
        &mut self,
        r: &CylinderReadings,
        reference: &Isometry3<f64>,
        reference_twist: &Vector6<f64>,
    ) -> Result<&[f64]> {
        let n = self.tau.len();
        if r.q.len() != n || r.qd.len() != n {
            return Err(ManipError::invalid(format!("readings have {} DOFs, the hand has {n}", r.q.len())));
        }
        let origin = Point3::from(r.object_pose.translation.vector);
        self.robot.link_poses(&self.world_from_palm, &r.q, &mut self.poses)?;
        let mut seen = 0;
        for (i, tip) in self.tips.iter().enumerate() {
            let (mut w, mut acc, mut nacc) = (0.0, Vector3::zeros(), Vector3::zeros());
            for c in r.contacts.iter().filter(|c| c.link == tip.link) {
                let wc = c.normal_force.max(1e-9);
                w += wc;
                acc += c.point.coords * wc;
                nacc -= c.normal * wc;
            }
            let world_from_link = self.poses[tip.link];
            let centre = world_from_link * tip.centre;
            let (point, normal) = if w > 0.0 {
                seen += 1;
                let pt = Point3::from(acc / w);
                let nrm = nacc.try_normalize(1e-12).unwrap_or_else(|| (pt - centre).normalize());
                self.last_in_link[i] = Some((
                    world_from_link.inverse_transform_point(&pt),
                    world_from_link.inverse_transform_vector(&nrm),
                ));
                (pt, nrm)
            } else if let Some((pl, nl)) = self.last_in_link[i] {
                (world_from_link * pl, world_from_link * nl)
            } else {
                let to_obj = (origin - centre).try_normalize(1e-12).unwrap_or(Vector3::x());
                (centre + to_obj * tip.radius, to_obj)
            };
            self.in_contact[i] = w > 0.0;
            self.contacts[i] = SpatialContact { point, normal };
        }
        let set = &mut self.sets[self.active];
        for (k, &f) in set.fingers.iter().enumerate() {
            set.contacts[k] = self.contacts[f];
        }
        set.grasp.update(&self.robot, &r.q, &set.contacts, &origin)?;
        let twist = set.grasp.object_velocity(&r.qd, &mut set.tmp);
        let ep = reference.translation.vector - r.object_pose.translation.vector;
        let er = rotation_error(&reference.rotation, &r.object_pose.rotation);
        let e = Vector6::new(ep.x, ep.y, ep.z, er.x, er.y, er.z);
        self.integral += e * self.period;
        let g = &self.settings.gains;
        let mut force = g.b.component_mul(&(reference_twist - twist))
            + g.k.component_mul(&e)
            + g.i.component_mul(&self.integral);
        let weight = -self.settings.gravity * self.settings.nominal_mass;
        for k in 0..3 {
            force[k] += weight[k];
        }
        let qp = set.qp.solve(&set.grasp.g, force.as_slice())?;
        self.tau.iter_mut().for_each(|t| *t = 0.0);
        set.grasp.torques(set.qp.forces(), &mut self.tau);
        for (t, &e) in self.tau.iter_mut().zip(&self.effort) {
            *t = t.clamp(-e, e);
        }
        self.last = SpatialTick { error: e, twist, force, qp, fingers_in_contact: seen };
        Ok(&self.tau)
    }
}
