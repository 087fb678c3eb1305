//! The ch. 7 manipulation architecture as one controller tick (thesis Fig. 7.2), planar case:
//!
//! 1. state estimate: object pose from "vision" (the reading's object pose), contacts from
//!    the tactile readings (force-weighted mean point per fingertip; normal from the
//!    fingertip sphere's centre, as a 1-D distributive tactile sensor infers it; the last
//!    seen point, fixed on the link, while a finger reads no contact), object velocity from
//!    the joint velocities through (7.2);
//! 2. high level: MIC (7.9), the DOB baseline (section 7.3) or the robust controller of
//!    ch. 8 with feedback linearisation ([`crate::rmc`]) -> object force `F`;
//! 3. mid level: the QP (7.10) -> contact forces `f`;
//! 4. low level: `tau = J_h^T f + N_h`, applied open loop as in the thesis simulation
//!    (the trackers of [`crate::tracking`] are for current-driven hands), clamped to the
//!    URDF effort limits.
//!
//! [`PlanarController::tick`] works in buffers sized at construction (no `Vec`/`DMatrix` is
//! created per tick; clarabel's solve reuses its own workspace).

use dexplan_geometry::robot::{HandModel, RobotModel};
use dexplan_sim::scenarios::{Fingertip, PlanarPose, PlanarReadings, planar_pose};
use nalgebra::{DVector, Isometry3, Matrix3, Matrix3xX, Point3, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use crate::dob::{Dob, DobGains};
use crate::dynamics::{
    PlanarContact, PlanarGrasp, composite_inertia, hand_gravity, hand_inertia, object_gravity,
};
use crate::error::{ManipError, Result};
use crate::force_opt::{ForceOptSettings, ForceOptStatus, ForceOptimizer};
use crate::impedance::{ImpedanceGains, Mic};
use crate::lti::RmcPreset;
use crate::rmc::RobustController;

/// Which high-level controller generates the object force.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HighLevel {
    /// Modified impedance control (7.9).
    Mic,
    /// Disturbance-observer baseline (section 7.3).
    Dob,
    /// Robust manipulation controller (ch. 8): H-inf controller + feedback linearisation.
    Rmc,
}

impl HighLevel {
    /// `"mic"`, `"dob"` or `"rmc"`.
    pub fn name(&self) -> &'static str {
        match self {
            HighLevel::Mic => "mic",
            HighLevel::Dob => "dob",
            HighLevel::Rmc => "rmc",
        }
    }
}

/// Controller settings; `Default` is the thesis ch. 7 planar set-up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerSettings {
    /// High-level controller.
    pub high_level: HighLevel,
    /// MIC gains.
    pub mic: ImpedanceGains,
    /// DOB gains.
    pub dob: DobGains,
    /// QP weights, friction model and force bounds.
    pub force_opt: ForceOptSettings,
    /// Object mass the controller believes (kg; its nominal gravity `N_hat`).
    pub nominal_mass: f64,
    /// Object rotational inertia about +y the controller believes (kg m^2; RMC's `M_eq`).
    /// `None`: [`crate::run::run_planar`] takes that of a uniform box of the scenario's size.
    pub nominal_inertia: Option<f64>,
    /// RMC weights preset (`planar` or `table-8.1`: the planar design has 3 channels).
    pub rmc_preset: String,
    /// Gravity acting on the object (m/s^2, world).
    pub gravity: Vector3<f64>,
    /// Gravity to compensate on the hand links (zero: the simulated hand is gravity-compensated).
    pub hand_gravity: Vector3<f64>,
}

impl Default for ControllerSettings {
    fn default() -> Self {
        Self {
            high_level: HighLevel::Mic,
            mic: ImpedanceGains::default(),
            dob: DobGains::default(),
            force_opt: ForceOptSettings::default(),
            nominal_mass: 0.5,
            nominal_inertia: None,
            rmc_preset: "planar".into(),
            gravity: Vector3::new(0.0, 0.0, -9.81),
            hand_gravity: Vector3::zeros(),
        }
    }
}

/// What the last tick computed (for logs and plots).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickInfo {
    /// Estimated object pose `(x, z, theta)`.
    pub pose: Vector3<f64>,
    /// Estimated object velocity.
    pub velocity: Vector3<f64>,
    /// Object force command `F`.
    pub force: Vector3<f64>,
    /// QP outcome.
    pub qp: ForceOptStatus,
    /// Fingers that read a tactile contact this tick.
    pub fingers_in_contact: usize,
}

/// The planar MIC / DOB controller (see the module docs).
pub struct PlanarController {
    settings: ControllerSettings,
    robot: RobotModel,
    tips: Vec<Fingertip>,
    effort: Vec<f64>,
    world_from_palm: Isometry3<f64>,
    goal: Vector3<f64>,
    period: f64,
    grasp: PlanarGrasp,
    qp: ForceOptimizer,
    mic: Mic,
    dob: Dob,
    rmc: Option<RobustController>,
    m_eq: Option<Matrix3<f64>>,
    poses: Vec<Isometry3<f64>>,
    contacts: Vec<PlanarContact>,
    last_in_link: Vec<Option<Point3<f64>>>,
    jac: Matrix3xX<f64>,
    nh: Vec<f64>,
    tmp: DVector<f64>,
    tau: Vec<f64>,
    last: TickInfo,
}

impl PlanarController {
    /// A controller for `hand` (root at `world_from_palm`) with contacts on `tips`, driving
    /// the object to `goal` at the control period `period` (s). For [`HighLevel::Rmc`] this
    /// synthesises the robust controller of `settings.rmc_preset`.
    pub fn new(
        hand: &HandModel,
        tips: &[Fingertip],
        world_from_palm: Isometry3<f64>,
        goal: PlanarPose,
        period: f64,
        settings: ControllerSettings,
    ) -> Result<Self> {
        Self::with_robust(hand, tips, world_from_palm, goal, period, settings, None)
    }

    /// As [`Self::new`], with an already synthesised robust controller (used for RMC only;
    /// `None` synthesises one when RMC is selected).
    pub fn with_robust(
        hand: &HandModel,
        tips: &[Fingertip],
        world_from_palm: Isometry3<f64>,
        goal: PlanarPose,
        period: f64,
        settings: ControllerSettings,
        robust: Option<RobustController>,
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
        let robot = hand.robot().clone();
        let links: Vec<usize> = tips.iter().map(|t| t.link).collect();
        let grasp = PlanarGrasp::new(&robot, world_from_palm, &links)?;
        let qp = ForceOptimizer::new(3, 2, tips.len(), settings.force_opt)?;
        let n = robot.num_dofs();
        let effort = (0..n)
            .map(|d| {
                let j = &robot.joints()[robot.dofs()[d].joint];
                if j.effort > 0.0 { j.effort } else { f64::INFINITY }
            })
            .collect();
        let rmc = match (settings.high_level, robust) {
            (HighLevel::Rmc, Some(rc)) => {
                if (rc.period() - period).abs() > 1e-9 * period {
                    return Err(ManipError::invalid(format!(
                        "robust controller runs at {} s, the control period is {period} s",
                        rc.period()
                    )));
                }
                Some(rc)
            }
            (HighLevel::Rmc, None) => {
                let preset = RmcPreset::by_name(&settings.rmc_preset).ok_or_else(|| {
                    ManipError::invalid(format!(
                        "unknown RMC preset '{}' (accepted: planar, table-8.1)",
                        settings.rmc_preset
                    ))
                })?;
                Some(RobustController::from_preset(&preset, period)?)
            }
            _ => None,
        };
        if settings.high_level == HighLevel::Rmc
            && !settings.nominal_inertia.is_some_and(|i| i.is_finite() && i > 0.0)
        {
            return Err(ManipError::invalid(format!(
                "RMC needs a positive nominal object inertia, got {:?}",
                settings.nominal_inertia
            )));
        }
        Ok(Self {
            rmc,
            m_eq: None,
            mic: Mic::new(settings.mic),
            dob: Dob::new(settings.dob)?,
            robot,
            tips: tips.to_vec(),
            effort,
            world_from_palm,
            goal: Vector3::from(goal.to_array()),
            period,
            grasp,
            qp,
            poses: vec![Isometry3::identity(); hand.robot().num_links()],
            contacts: vec![PlanarContact { point: Vector2::zeros(), normal: Vector2::x() }; tips.len()],
            last_in_link: vec![None; tips.len()],
            jac: Matrix3xX::zeros(n),
            nh: vec![0.0; n],
            tmp: DVector::zeros(2 * tips.len()),
            tau: vec![0.0; n],
            last: TickInfo {
                pose: Vector3::zeros(),
                velocity: Vector3::zeros(),
                force: Vector3::zeros(),
                qp: ForceOptStatus { solved: false, iterations: 0, residual: 0.0 },
                fingers_in_contact: 0,
            },
            settings,
        })
    }

    /// The settings.
    pub fn settings(&self) -> &ControllerSettings {
        &self.settings
    }

    /// What the last tick computed.
    pub fn last(&self) -> &TickInfo {
        &self.last
    }

    /// The contact forces of the last tick (`(f_t, f_n)` per contact).
    pub fn contact_forces(&self) -> &DVector<f64> {
        self.qp.forces()
    }

    /// The contacts estimated at the last tick.
    pub fn contacts(&self) -> &[PlanarContact] {
        &self.contacts
    }

    /// The nominal composite inertia (7.4) at the current contacts, kept as the equilibrium
    /// inertia `M_eq` of the feedback linearisation (computed once, at the first RMC tick).
    fn equilibrium_inertia(&mut self) -> Result<Matrix3<f64>> {
        let inertia = self.settings.nominal_inertia.unwrap_or(0.0);
        let m = self.settings.nominal_mass;
        let m_o = Matrix3::from_diagonal(&Vector3::new(m, m, inertia));
        let m_h = hand_inertia(&self.robot, self.grasp.link_poses())?;
        let m_eq = composite_inertia(&m_o, &self.grasp.g, &self.grasp.jh, &m_h);
        self.m_eq = Some(m_eq);
        Ok(m_eq)
    }

    /// The equilibrium inertia `M_eq` of RMC (after its first tick).
    pub fn equilibrium_inertia_matrix(&self) -> Option<Matrix3<f64>> {
        self.m_eq
    }

    /// One control period: readings in, joint torques out (see the module docs).
    pub fn tick(&mut self, r: &PlanarReadings) -> Result<&[f64]> {
        let n = self.tau.len();
        if r.q.len() != n || r.qd.len() != n {
            return Err(ManipError::invalid(format!("readings have {} DOFs, the hand has {n}", r.q.len())));
        }
        let p = planar_pose(&r.object_pose);
        let x = Vector3::new(p.x, p.z, p.theta);
        let origin = Vector2::new(p.x, p.z);
        self.robot.link_poses(&self.world_from_palm, &r.q, &mut self.poses)?;
        let mut seen = 0;
        for (i, tip) in self.tips.iter().enumerate() {
            let (mut w, mut acc) = (0.0, Vector3::zeros());
            for c in r.contacts.iter().filter(|c| c.link == tip.link) {
                let wc = c.normal_force.max(1e-9);
                w += wc;
                acc += c.point.coords * wc;
            }
            let world_from_link = self.poses[tip.link];
            let centre = world_from_link * tip.centre;
            let point = if w > 0.0 {
                seen += 1;
                let pt = Point3::from(acc / w);
                self.last_in_link[i] = Some(world_from_link.inverse_transform_point(&pt));
                pt
            } else if let Some(pl) = self.last_in_link[i] {
                world_from_link * pl
            } else {
                let to_obj = Vector3::new(origin.x - centre.x, 0.0, origin.y - centre.z);
                centre + to_obj.try_normalize(1e-12).unwrap_or(Vector3::x()) * tip.radius
            };
            let d = Vector2::new(point.x - centre.x, point.z - centre.z);
            let normal = d
                .try_normalize(1e-12)
                .unwrap_or_else(|| (origin - Vector2::new(centre.x, centre.z)).normalize());
            self.contacts[i] = PlanarContact { point: Vector2::new(point.x, point.z), normal };
        }
        self.grasp.update(&self.robot, &r.q, &self.contacts, &origin)?;
        let xd = self.grasp.object_velocity(&r.qd, &mut self.tmp);
        let n_hat = object_gravity(self.settings.nominal_mass, &self.settings.gravity);
        let zero = Vector3::zeros();
        let force = match self.settings.high_level {
            HighLevel::Mic => self.mic.force(&x, &xd, &self.goal, &zero, &n_hat, self.period),
            HighLevel::Dob => self.dob.force(&x, &xd, &self.goal, &zero, &zero, &n_hat, self.period),
            HighLevel::Rmc => {
                let m_eq = match self.m_eq {
                    Some(m) => m,
                    None => self.equilibrium_inertia()?,
                };
                let rc = self.rmc.as_mut().expect("built with RMC");
                rc.force(&(self.goal - x), &m_eq, &n_hat)
            }
        };
        let qp = self.qp.solve(&self.grasp.g, force.as_slice())?;
        self.grasp.torques(self.qp.forces(), &mut self.tau);
        if self.settings.hand_gravity != Vector3::zeros() {
            hand_gravity(
                &self.robot,
                self.grasp.link_poses(),
                &self.settings.hand_gravity,
                &mut self.jac,
                &mut self.nh,
            )?;
            for (t, g) in self.tau.iter_mut().zip(&self.nh) {
                *t += g;
            }
        }
        for (t, &e) in self.tau.iter_mut().zip(&self.effort) {
            *t = t.clamp(-e, e);
        }
        self.last = TickInfo { pose: x, velocity: xd, force, qp, fingers_in_contact: seen };
        Ok(&self.tau)
    }
}
