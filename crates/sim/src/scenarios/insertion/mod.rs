//! Peg-in-hole insertion with a 6-axis arm and a wrist force/torque sensor
//! (thesis ch. 10.4, Fig. 10.3/10.9): a 2x2 Lego-like brick (15.8 mm square)
//! into a square socket with 0.1 mm clearance, and the adaptability variants
//! (hole offset unknown to the policy, 4x2 brick, incomplete hole,
//! cylindrical peg, clearances 10 µm, 1 µm and 0).
//!
//! Simulation model (why not a full rapier multibody arm): the task lives in
//! the last centimetre, where what matters is the contact between peg and
//! socket and the wrist compliance; a 6-link multibody with 1 ms steps costs
//! several times the peg's own contact solve and would miss the 5,000 env
//! steps/s target. So the arm is reduced to its kinematics
//! ([`arm`](self): a velocity-controlled UR5-class arm, joint rates by damped
//! least squares on its Jacobian, joint limits and rate caps, as in the
//! thesis experiment where "the velocity was tracked by a low-level tracking
//! controller"), and the peg is a rapier rigid body held at the arm's flange
//! by a stiff 6-D spring-damper — the wrist's compliance, whose wrench is the
//! F/T reading (tared: the peg's weight is compensated). Contacts use the
//! tight-insertion settings of `shared/notes/rapier-0.36-findings.md`
//! (contact recycling off, 1000 Hz contact stiffness, a 1 cm length unit so
//! slops are 10 µm); a zero-clearance peg must block.
//!
//! Actions are tool-frame-independent Cartesian velocities in [-1, 1]^3
//! scaled by [`InsertionScenario::max_speed`] (the thesis simulation used
//! joint torques, its experiment Cartesian velocities; we use the latter).
//! The cost is the thesis's l = 1e-4 ||a|| + ||FK(s) - p_tgt|| with
//! distances in centimetres; success is the peg tip within
//! [`InsertionScenario::success_tolerance`] of full depth.

mod arm;
mod env;
mod socket;

pub use env::{ACTION_DIM, InsertionEnv, InsertionObservation, OBSERVATION_DIM, scripted_servo};

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError};
use crate::world::WorldSettings;

/// The peg's cross-section.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum PegShape {
    /// A rectangular brick: half widths along x and y (m).
    Brick {
        /// Half width along world x (m).
        half_x: f64,
        /// Half width along world y (m).
        half_y: f64,
    },
    /// A cylinder of `radius` (m) into a 16-sided socket inscribed at radius + clearance / 2.
    Cylinder {
        /// Radius (m).
        radius: f64,
    },
}

/// Task names [`InsertionScenario::task`] knows.
pub const INSERTION_TASKS: &[&str] = &["lego-2x2"];

/// Variant names [`InsertionScenario::with_variant`] knows.
pub const INSERTION_VARIANTS: &[&str] = &[
    "nominal",
    "offset-1.4mm",
    "offset-5mm",
    "brick-4x2",
    "incomplete",
    "cylinder",
    "clearance-10um",
    "clearance-1um",
    "clearance-0",
];

/// One Lego stud pitch (m): a 2x2 brick is 2 pitches minus 0.2 mm play wide.
pub const LEGO_PITCH: f64 = 0.008;

/// The insertion scenario as data. `Default` is the thesis's lego-2x2 task.
#[derive(Debug, Clone, PartialEq)]
pub struct InsertionScenario {
    /// Task name (written into policy files).
    pub task: String,
    /// Arm: a built-in name (`ur5`) or a URDF path.
    pub arm: String,
    /// Peg cross-section.
    pub peg: PegShape,
    /// Peg height (m; a Lego brick body is 9.6 mm).
    pub peg_height: f64,
    /// Hole width minus peg width (m; thesis 0.1 mm).
    pub clearance: f64,
    /// Socket depth (m).
    pub hole_depth: f64,
    /// Offset of the true hole from the nominal one the policy observes (m).
    pub hole_offset: Vector2<f64>,
    /// Incomplete hole: the +x wall only reaches half the depth from the bottom.
    pub incomplete: bool,
    /// Distance of the hole's mouth below the flange at the arm's initial
    /// configuration (m): where the socket is placed.
    pub reach_below: f64,
    /// Start: peg tip this far above the hole mouth (m).
    pub start_height: f64,
    /// Start: uniform lateral spread of the peg around the nominal hole (m, +-).
    pub start_spread: f64,
    /// Success: peg tip within this distance of full depth (m).
    pub success_tolerance: f64,
    /// Speed of a unit action (m/s).
    pub max_speed: f64,
    /// Wrist compliance: translational stiffness (N/m).
    pub stiffness: f64,
    /// Wrist compliance: rotational stiffness (N m/rad).
    pub rot_stiffness: f64,
    /// Force limit of the arm controller (N): motion that would press harder stops.
    pub max_force: f64,
    /// Mass of peg + holder (kg).
    pub peg_mass: f64,
    /// Control period (s; 200 Hz).
    pub control_period: f64,
    /// Episode length (control steps).
    pub horizon: usize,
    /// Physics settings (tight-insertion contact settings).
    pub world: WorldSettings,
}

impl Default for InsertionScenario {
    fn default() -> Self {
        Self {
            task: "lego-2x2".into(),
            arm: "ur5".into(),
            peg: PegShape::Brick { half_x: LEGO_PITCH - 1e-4, half_y: LEGO_PITCH - 1e-4 },
            peg_height: 0.0096,
            clearance: 1e-4,
            hole_depth: 0.006,
            hole_offset: Vector2::zeros(),
            incomplete: false,
            reach_below: 0.1,
            start_height: 0.003,
            start_spread: 0.002,
            success_tolerance: 0.001,
            max_speed: 0.03,
            stiffness: 5000.0,
            rot_stiffness: 20.0,
            max_force: 20.0,
            peg_mass: 0.2,
            control_period: 0.005,
            horizon: 200,
            world: WorldSettings {
                contact_hz: 1000.0,
                length_unit: 0.01,
                contact_recycling: false,
                pgs_iterations: 2,
                substeps: 2,
                ..WorldSettings::default()
            },
        }
    }
}

impl InsertionScenario {
    /// The scenario of a task name ([`INSERTION_TASKS`]).
    pub fn task(name: &str) -> Result<Self> {
        match name {
            "lego-2x2" => Ok(Self::default()),
            "ujoint" => Err(SimError::invalid(
                "task 'ujoint' (the U-shaped joint) is not implemented yet; known tasks: lego-2x2",
            )),
            _ => Err(SimError::invalid(format!(
                "unknown insertion task '{name}' (known: {})",
                INSERTION_TASKS.join(", ")
            ))),
        }
    }

    /// This scenario changed by a variant ([`INSERTION_VARIANTS`]); the task name stays.
    pub fn with_variant(mut self, variant: &str) -> Result<Self> {
        let w = LEGO_PITCH - 1e-4;
        match variant {
            "nominal" => {}
            "offset-1.4mm" => self.hole_offset = Vector2::new(1.4e-3, 0.0),
            "offset-5mm" => self.hole_offset = Vector2::new(5e-3 / 2f64.sqrt(), 5e-3 / 2f64.sqrt()),
            "brick-4x2" => self.peg = PegShape::Brick { half_x: 2.0 * LEGO_PITCH - 1e-4, half_y: w },
            "incomplete" => {
                self.peg = PegShape::Brick { half_x: 2.0 * LEGO_PITCH - 1e-4, half_y: w };
                self.incomplete = true;
            }
            "cylinder" => self.peg = PegShape::Cylinder { radius: w },
            "clearance-10um" => self.clearance = 1e-5,
            "clearance-1um" => self.clearance = 1e-6,
            "clearance-0" => self.clearance = 0.0,
            _ => {
                return Err(SimError::invalid(format!(
                    "unknown insertion variant '{variant}' (known: {})",
                    INSERTION_VARIANTS.join(", ")
                )));
            }
        }
        Ok(self)
    }

    /// Checks the values.
    pub fn validate(&self) -> Result<()> {
        let pos = |v: f64, what: &str| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(SimError::invalid(format!(
                    "insertion scenario: {what} must be positive and finite, got {v}"
                )))
            }
        };
        match self.peg {
            PegShape::Brick { half_x, half_y } => {
                pos(half_x, "peg half width x")?;
                pos(half_y, "peg half width y")?;
            }
            PegShape::Cylinder { radius } => pos(radius, "peg radius")?,
        }
        for (v, what) in [
            (self.peg_height, "peg height"),
            (self.hole_depth, "hole depth"),
            (self.reach_below, "reach below the flange"),
            (self.success_tolerance, "success tolerance"),
            (self.max_speed, "max speed"),
            (self.stiffness, "stiffness"),
            (self.rot_stiffness, "rotational stiffness"),
            (self.max_force, "force limit"),
            (self.peg_mass, "peg mass"),
            (self.control_period, "control period"),
        ] {
            pos(v, what)?;
        }
        let nonneg = [self.clearance, self.start_height, self.start_spread];
        if !nonneg.iter().all(|v| v.is_finite() && *v >= 0.0)
            || !self.hole_offset.iter().all(|v| v.is_finite())
        {
            return Err(SimError::invalid(
                "insertion scenario: clearance, start height and spread must be >= 0, the offset finite",
            ));
        }
        if self.horizon == 0 {
            return Err(SimError::invalid("insertion scenario: horizon must be at least 1 step"));
        }
        if self.hole_depth >= self.peg_height {
            return Err(SimError::invalid(format!(
                "insertion scenario: hole depth {} m must be less than the peg height {} m",
                self.hole_depth, self.peg_height
            )));
        }
        Ok(())
    }

    /// Builds the environment (reset with seed 0).
    pub fn build(&self) -> Result<InsertionEnv> {
        InsertionEnv::new(self.clone())
    }
}
