//! The grasp lift test (thesis ch. 2-6 verified planned grasps in MuJoCo
//! by closing the hand and lifting): put the hand at the planned
//! `HandConfig` backed off along its approach axis with the fingers opened
//! (pre-grasp), move in, close the fingers (position or torque strategy),
//! lift 10 cm, hold 2 s, optionally shake, and classify the outcome. The
//! back-off (4 cm) and the opening (35% of each range) are shortened until
//! the straight approach keeps the hand out of the object and the table
//! ([`crate::approach`]); the report says which pre-grasp was used.
//!
//! Closing direction: for every DOF the sign that brings the fingertips
//! towards their common centre (finite differences of forward kinematics at
//! the planned configuration); DOFs that barely move the fingertips
//! radially (the BarrettHand spread) are posture DOFs held at the plan.
//!
//! Palm motion ([`PalmMotion`]): by default the test runs in the palm's
//! moving frame on a fixed-root hand ([`crate::palm_frame`]: same physics,
//! 8 instead of 11 multibody DOFs for the BarrettHand, 1.6x faster);
//! [`PalmMotion::Arm`] drives the palm through the 3-DOF arm joint. Runs
//! with [`Support::Table`] always use the arm mode: fingers pressing on the
//! table must be able to push the hand up.

use std::time::Instant;

use dexplan_geometry::robot::{HandConfig, HandModel};
use nalgebra::{Isometry3, Point3, Vector3};

use crate::approach::{Approach, ApproachQuery, HandColliders, choose_approach};
use crate::error::{Result, SimError};
use crate::grip::GripReading;
use crate::hand::{HandSimSettings, SimHand};
use crate::pad::PadFriction;
use crate::palm_frame::PalmFrame;
use crate::sensors::{Contactee, TactileContact, tactile_contacts};
use crate::snapshot::{Observer, SimSnapshot};
use crate::solver_budget::grip_substeps;
use crate::world::{Material, World, WorldSettings};
use crate::{JointCommand, ObjectShape};

/// How the fingers close.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CloseStrategy {
    /// Position targets `squeeze` (fraction of each DOF's range) beyond the
    /// plan; the servo saturates at the effort limit.
    Position {
        /// Overshoot as a fraction of the joint range.
        squeeze: f64,
    },
    /// Constant torque/force `fraction` of each DOF's effort limit.
    Torque {
        /// Fraction of the effort limit in (0, 1].
        fraction: f64,
    },
}

/// What holds the object before the fingers close.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Support {
    /// No table: the object floats (gravity off) until the fingers have
    /// closed, so grasps from any direction can be tested.
    Floating,
    /// A table plane under the object's lowest point (collides with the
    /// hand); the object rests on it under gravity from the start while the
    /// hand approaches from the pre-grasp and closes.
    Table,
}

/// An optional shake during the hold phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shake {
    /// Amplitude (m) of a sinusoidal palm motion along world x and y.
    pub amplitude: f64,
    /// Frequency (Hz).
    pub frequency: f64,
    /// Duration (s), taken from the start of the hold phase.
    pub duration: f64,
}

/// How the lift test moves the palm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PalmMotion {
    /// In the palm's moving frame on a fixed-root hand: the scenery moves
    /// the other way and free bodies feel the frame's fictitious force
    /// (exact for a translating palm; see [`crate::palm_frame`]). Runs with
    /// [`Support::Table`] use [`PalmMotion::Arm`].
    #[default]
    MovingFrame,
    /// Through the arm joint's position servo (a 3-DOF translational
    /// joint between a fixed anchor and the hand root).
    Arm,
}

/// The lift protocol's grip-force limit per fingertip (N): within the range
/// of real grippers (tens to a few hundred newtons), far above what holding
/// the test objects needs, and far below the placeholder efforts of vendor
/// URDFs (see [`HandSimSettings::max_fingertip_force`]).
pub const MAX_FINGERTIP_FORCE: f64 = 100.0;

/// Settings of [`lift_test`].
#[derive(Debug, Clone, PartialEq)]
pub struct LiftSettings {
    /// Physics settings.
    pub world: WorldSettings,
    /// Hand settings.
    pub hand: HandSimSettings,
    /// Object mass (kg).
    pub object_mass: f64,
    /// Object material.
    pub object_material: Material,
    /// Support before closing.
    pub support: Support,
    /// Pre-grasp back-off along the approach axis (m); the longest tried
    /// with `clear_approach`.
    pub pregrasp_distance: f64,
    /// Opening of the pre-grasp: fraction of each DOF's range opened
    /// beyond the plan (clamped at the limit); the widest tried with
    /// `clear_approach`.
    pub open_fraction: f64,
    /// Shorten the back-off and the opening until the straight approach
    /// keeps the hand out of the object and the table ([`crate::approach`]);
    /// `false` always uses `pregrasp_distance` and `open_fraction`.
    pub clear_approach: bool,
    /// Approach speed (m/s).
    pub approach_speed: f64,
    /// Time allowed for closing (s).
    pub close_time: f64,
    /// Closing strategy.
    pub strategy: CloseStrategy,
    /// Lift height (m, world +z).
    pub lift_height: f64,
    /// Lift duration (s).
    pub lift_time: f64,
    /// Hold duration after lifting (s).
    pub hold_time: f64,
    /// Optional shake during the hold.
    pub shake: Option<Shake>,
    /// Controller period (s): palm targets update at this rate.
    pub control_period: f64,
    /// Object displacement relative to the palm (m) above which a held
    /// object counts as slipped.
    pub slip_tolerance: f64,
    /// Call the observer every this many physics steps.
    pub observe_every: u64,
    /// How the palm is moved.
    pub palm_motion: PalmMotion,
    /// Position targets of the closing fingers move at each joint's URDF
    /// velocity limit (a servo gripper closes no faster) instead of jumping
    /// to the closing target, for the DOFs whose limit gets there within
    /// `close_time`.
    pub close_at_velocity_limit: bool,
    /// Most solver substeps per physics step: a light object squeezed far
    /// harder than its weight gets up to this many
    /// ([`crate::solver_budget`]); `world.substeps` turns that off.
    pub max_substeps: usize,
}

impl Default for LiftSettings {
    fn default() -> Self {
        Self {
            // The hand moves at most 0.2 mm per step, far less than any part's thickness, and an
            // object that flies off has failed the test anyway: no sweeps needed.
            world: WorldSettings { continuous_collision: false, ..Default::default() },
            hand: HandSimSettings { max_fingertip_force: Some(MAX_FINGERTIP_FORCE), ..Default::default() },
            object_mass: 0.1,
            object_material: Material::default(),
            support: Support::Floating,
            pregrasp_distance: 0.04,
            open_fraction: 0.35,
            clear_approach: true,
            approach_speed: 0.2,
            close_time: 0.3,
            strategy: CloseStrategy::Position { squeeze: 0.3 },
            lift_height: 0.10,
            lift_time: 0.5,
            hold_time: 2.0,
            shake: None,
            control_period: 2e-3,
            slip_tolerance: 0.005,
            observe_every: 10,
            palm_motion: PalmMotion::MovingFrame,
            close_at_velocity_limit: true,
            max_substeps: crate::solver_budget::MAX_SUBSTEPS,
        }
    }
}

/// The object of a lift test.
#[derive(Debug, Clone)]
pub struct LiftObject {
    /// Name (for reports and recordings).
    pub name: String,
    /// Collision shape in the object frame.
    pub shape: ObjectShape,
    /// `world_from_object` at the start (the frame the grasp was planned in).
    pub pose: Isometry3<f64>,
}

/// Outcome of a lift test.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LiftOutcome {
    /// Lifted and held with less than the slip tolerance of motion in the hand.
    Held,
    /// Still in the hand at the end but moved more than the tolerance.
    Slipped,
    /// Not in the hand at the end.
    Dropped,
}

/// The result of a lift test.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LiftReport {
    /// Outcome.
    pub outcome: LiftOutcome,
    /// Object displacement relative to the palm from the start of the lift
    /// to the end (m).
    pub slip_distance: f64,
    /// How far the object rose (m) from the start of the lift.
    pub object_rise: f64,
    /// Largest single-contact normal force on the hand (N).
    pub peak_contact_force: f64,
    /// Largest total normal force between hand and object (N).
    pub peak_total_force: f64,
    /// Number of hand links touching the object at the end.
    pub links_in_contact: usize,
    /// Physics steps taken.
    pub steps: u64,
    /// Simulated time (s).
    pub sim_time: f64,
    /// Wall-clock time (s).
    pub wall_time: f64,
    /// The pre-grasp the test started from.
    pub approach: Approach,
    /// Hand-object contact forces and the hand's wrench on the object at the end.
    pub grip: GripReading,
    /// Largest displacement (m) of the object from its start before the hand
    /// first touched it (on a table: how far it settled or was pushed by the table).
    pub pre_contact_motion: f64,
    /// Solver substeps per physics step the test ran with ([`crate::solver_budget`]).
    pub substeps: usize,
}

fn pos(v: f64, what: &str) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(SimError::invalid(format!("lift settings: {what} must be positive and finite, got {v}")))
    }
}

impl LiftSettings {
    fn validate(&self) -> Result<()> {
        pos(self.object_mass, "object_mass")?;
        pos(self.approach_speed, "approach_speed")?;
        pos(self.close_time, "close_time")?;
        pos(self.lift_time, "lift_time")?;
        pos(self.control_period, "control_period")?;
        pos(self.slip_tolerance, "slip_tolerance")?;
        for (v, w) in [
            (self.pregrasp_distance, "pregrasp_distance"),
            (self.hold_time, "hold_time"),
            (self.lift_height, "lift_height"),
            (self.open_fraction, "open_fraction"),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SimError::invalid(format!("lift settings: {w} must be >= 0, got {v}")));
            }
        }
        match self.strategy {
            CloseStrategy::Position { squeeze } if !(squeeze.is_finite() && squeeze >= 0.0) => {
                return Err(SimError::invalid(format!("lift settings: squeeze must be >= 0, got {squeeze}")));
            }
            CloseStrategy::Torque { fraction } if !(fraction > 0.0 && fraction <= 1.0) => {
                return Err(SimError::invalid(format!(
                    "lift settings: torque fraction must be in (0, 1], got {fraction}"
                )));
            }
            _ => {}
        }
        if self.observe_every == 0 {
            return Err(SimError::invalid("lift settings: observe_every must be at least 1"));
        }
        if self.max_substeps == 0 {
            return Err(SimError::invalid("lift settings: max_substeps must be at least 1"));
        }
        Ok(())
    }
}

/// Closing sign of every DOF (+1, -1, or 0 for posture DOFs).
pub fn closing_directions(hand: &HandModel, config: &HandConfig) -> Result<Vec<f64>> {
    let robot = hand.robot();
    let tips = hand.fingertip_links();
    let mut poses = vec![Isometry3::identity(); robot.num_links()];
    let spread = |q: &[f64], poses: &mut [Isometry3<f64>]| -> Result<f64> {
        let c = HandConfig { palm: config.palm, q: nalgebra::DVector::from_column_slice(q) };
        hand.link_poses(&c, poses)?;
        let pts: Vec<Point3<f64>> = tips
            .iter()
            .map(|&t| {
                poses[t]
                    * robot.links()[t].collisions.first().map_or(Point3::origin(), |g| g.centre_in_link())
            })
            .collect();
        let centre = pts.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / pts.len().max(1) as f64;
        Ok(pts.iter().map(|p| (p.coords - centre).norm()).sum())
    };
    let (lo, hi) = robot.dof_limits();
    let base: Vec<f64> = config.q.iter().copied().collect();
    let mut out = Vec::with_capacity(base.len());
    for d in 0..base.len() {
        let range = (hi[d] - lo[d]).abs().min(1.0);
        let h = (1e-3 * range).max(1e-6);
        let mut qp = base.clone();
        let mut qm = base.clone();
        qp[d] = (base[d] + h).min(hi[d]);
        qm[d] = (base[d] - h).max(lo[d]);
        let dq = qp[d] - qm[d];
        if dq <= 0.0 {
            out.push(0.0);
            continue;
        }
        let slope = (spread(&qp, &mut poses)? - spread(&qm, &mut poses)?) / dq;
        // Posture DOF when moving it through 10% of its range moves the tips by < 1 mm.
        out.push(if (slope * 0.1 * range).abs() < 1e-3 { 0.0 } else { -slope.signum() });
    }
    Ok(out)
}

/// Runs the lift test of one grasp. The observer, if any, is called every
/// `settings.observe_every` steps.
pub fn lift_test(
    hand: &HandModel,
    config: &HandConfig,
    object: &LiftObject,
    settings: &LiftSettings,
    mut observer: Option<Observer<'_>>,
) -> Result<LiftReport> {
    settings.validate()?;
    let start = Instant::now();
    let robot = hand.robot();
    if config.q.len() != robot.num_dofs() {
        return Err(SimError::invalid(format!(
            "grasp has {} DOFs, hand '{}' has {}",
            config.q.len(),
            hand.name(),
            robot.num_dofs()
        )));
    }
    let (lo, hi) = robot.dof_limits();
    let close = closing_directions(hand, config)?;
    let n = robot.num_dofs();
    let mut close_cmd = Vec::with_capacity(n);
    for d in 0..n {
        let range = if (hi[d] - lo[d]).is_finite() { hi[d] - lo[d] } else { 1.0 };
        close_cmd.push(match settings.strategy {
            _ if close[d] == 0.0 => JointCommand::Position(config.q[d]),
            CloseStrategy::Position { squeeze } => {
                JointCommand::Position(config.q[d] + close[d] * squeeze * range)
            }
            CloseStrategy::Torque { fraction } => {
                let effort = robot.joints()[robot.dofs()[d].joint].effort;
                let effort = if effort > 0.0 { effort } else { settings.hand.default_effort };
                JointCommand::Torque(close[d] * fraction * effort)
            }
        });
    }
    let approach_world = config.palm.rotation * hand.approach_axis().into_inner();
    // The table top touches the object's lowest vertex (tight, also for a rotated object).
    let table = (settings.support == Support::Table).then(|| {
        object
            .shape
            .convex_pieces()
            .iter()
            .flat_map(|(v, _)| v.iter().map(|p| (object.pose * p).z))
            .fold(f64::INFINITY, f64::min)
    });
    let query = ApproachQuery {
        hand,
        colliders: &HandColliders::new(hand)?,
        grasp: config,
        axis: approach_world,
        close: &close,
        object: object.shape.shared(),
        object_pose: &object.pose,
        table,
    };
    let approach = if settings.clear_approach {
        choose_approach(&query, settings.pregrasp_distance, settings.open_fraction)?
    } else {
        Approach {
            distance: settings.pregrasp_distance,
            open_fraction: settings.open_fraction,
            clear: false,
            grasp_penetration: 0.0,
        }
    };
    let planned_palm = Point3::from(config.palm.translation.vector);
    let pre_palm = planned_palm - approach_world * approach.distance;
    let pre = HandConfig {
        palm: Isometry3::from_parts(pre_palm.coords.into(), config.palm.rotation),
        q: query.opened(approach.open_fraction),
    };
    let scene = build_scene(hand, &pre, object, settings, table)?;
    let Scene { mut world, hand: mut sim, obj, mut frame } = scene;
    let mut pads = PadFriction::new(&settings.hand.pads);
    let dt = settings.world.dt;
    let ctrl_every = ((settings.control_period / dt).round() as u64).max(1);
    let link_names: Vec<String> = robot.links().iter().map(|l| l.name.clone()).collect();
    let object_names = vec![object.name.clone()];
    let mut link_poses = vec![Isometry3::identity(); robot.num_links()];
    let mut object_poses = vec![object.pose];
    let mut contacts: Vec<TactileContact> = Vec::new();
    let mut peak_contact: f64 = 0.0;
    let mut peak_total: f64 = 0.0;
    // World poses: the moving frame's bodies are shifted by the palm displacement.
    let to_world = |frame: &Option<PalmFrame>, pose: Isometry3<f64>| match frame {
        Some(f) => f.to_world(&pose),
        None => pose,
    };

    let approach_time = approach.distance / settings.approach_speed;
    let t_close = approach_time;
    // Velocity-limited closing for DOFs whose limit reaches the target within the close phase;
    // slower DOFs (the BarrettHand's 1 rad/s over 0.9 rad) jump to it as the phase is too short.
    let vmax: Vec<f64> = (0..n)
        .map(|d| {
            let v = robot.joints()[robot.dofs()[d].joint].velocity.max(0.0);
            let span = match close_cmd[d] {
                JointCommand::Position(goal) => (goal - pre.q[d]).abs(),
                _ => f64::INFINITY,
            };
            if settings.close_at_velocity_limit && v * settings.close_time >= span { v } else { 0.0 }
        })
        .collect();
    let t_lift = t_close + settings.close_time;
    let t_hold = t_lift + settings.lift_time;
    let t_end = t_hold + settings.hold_time;
    let total_steps = (t_end / dt).ceil() as u64;
    let mut closed = false;
    let (mut touched, mut pre_contact_motion) = (false, 0.0f64);
    let mut lift_start: Option<(Isometry3<f64>, Isometry3<f64>)> = None;
    for step in 0..total_steps {
        let t = step as f64 * dt;
        if step % ctrl_every == 0 {
            if t >= t_close && !closed {
                // Position targets move from the opening to the closing target at the
                // joint's velocity limit (a servo gripper closes no faster); torques apply at once.
                let elapsed = t - t_close + settings.control_period;
                closed = true;
                for (d, c) in close_cmd.iter().enumerate() {
                    let cmd = match (*c, vmax[d]) {
                        (JointCommand::Position(goal), v) if v > 0.0 => {
                            let from = pre.q[d];
                            let span = goal - from;
                            let moved = (v * elapsed).min(span.abs());
                            closed &= moved >= span.abs();
                            JointCommand::Position(from + span.signum() * moved)
                        }
                        (cmd, _) => cmd,
                    };
                    sim.set_command(&mut world, d, cmd)?;
                }
            }
            let mut target = if t < t_close {
                pre_palm + approach_world * (settings.approach_speed * t).min(approach.distance)
            } else {
                planned_palm
            };
            if t >= t_lift {
                if lift_start.is_none() {
                    world.set_object_gravity(obj, true)?;
                    let op = world.object_pose(obj).ok_or_else(|| SimError::invalid("object vanished"))?;
                    lift_start = Some((to_world(&frame, sim.palm_pose(&world)), to_world(&frame, op)));
                }
                let s = ((t - t_lift) / settings.lift_time).min(1.0);
                let smooth = 0.5 - 0.5 * (std::f64::consts::PI * s).cos();
                target.z += settings.lift_height * smooth;
                if let Some(sh) = settings.shake.filter(|sh| t >= t_hold && t < t_hold + sh.duration) {
                    let ph = std::f64::consts::TAU * sh.frequency * (t - t_hold);
                    target.x += sh.amplitude * ph.sin();
                    target.y += sh.amplitude * (ph * 1.3).sin();
                }
            }
            match frame.as_mut() {
                Some(f) => f.set_target(&target),
                None => sim.set_palm_target(&mut world, &target)?,
            }
        }
        if let Some(f) = frame.as_mut() {
            f.before_step(&mut world);
        }
        if let Some(p) = pads.as_mut() {
            p.before_step(&mut world, &sim, obj);
        }
        world.step();
        let observe = observer.is_some() && world.steps() % settings.observe_every == 0;
        if step % ctrl_every == 0 || observe {
            tactile_contacts(&world, &sim, &mut contacts);
            let mut total = 0.0;
            for c in contacts.iter().filter(|c| c.other == Contactee::Object(obj)) {
                peak_contact = peak_contact.max(c.normal_force);
                total += c.normal_force;
            }
            peak_total = peak_total.max(total);
            if !touched {
                touched = total > 0.0;
                let p = world.object_pose(obj).ok_or_else(|| SimError::invalid("object vanished"))?;
                let moved = (to_world(&frame, p).translation.vector - object.pose.translation.vector).norm();
                pre_contact_motion = pre_contact_motion.max(moved);
            }
        }
        if let Some(obs) = observer.as_mut().filter(|_| observe) {
            sim.link_poses(&world, &mut link_poses)?;
            object_poses[0] = world.object_pose(obj).unwrap_or(object.pose);
            if let Some(f) = &frame {
                let d = f.displacement();
                for p in link_poses.iter_mut().chain(object_poses.iter_mut()) {
                    *p = f.to_world(p);
                }
                for c in &mut contacts {
                    c.point += d;
                }
            }
            let snap = SimSnapshot {
                time: world.time(),
                step: world.steps(),
                link_names: &link_names,
                link_poses: &link_poses,
                object_names: &object_names,
                object_poses: &object_poses,
                contacts: &contacts,
            };
            obs(&snap);
        }
    }
    tactile_contacts(&world, &sim, &mut contacts);
    let mut touching: Vec<usize> = contacts
        .iter()
        .filter(|c| c.other == Contactee::Object(obj) && c.normal_force > 0.0)
        .map(|c| c.link)
        .collect();
    touching.sort_unstable();
    touching.dedup();
    let palm_end = to_world(&frame, sim.palm_pose(&world));
    let obj_end =
        to_world(&frame, world.object_pose(obj).ok_or_else(|| SimError::invalid("object vanished"))?);
    let com = world.object_center_of_mass(obj).ok_or_else(|| SimError::invalid("object vanished"))?;
    let mut grip = GripReading::from_contacts(&contacts, obj, &com);
    if let Some(p) = &pads {
        let t = Vector3::from(grip.torque_on_object) + p.torque_on_object();
        grip.torque_on_object = t.into();
    }
    let (slip, rise) = match lift_start {
        Some((palm0, obj0)) => {
            let rel0 = palm0.inverse_transform_point(&Point3::from(obj0.translation.vector));
            let rel1 = palm_end.inverse_transform_point(&Point3::from(obj_end.translation.vector));
            ((rel1 - rel0).norm(), obj_end.translation.z - obj0.translation.z)
        }
        None => (0.0, 0.0),
    };
    let outcome = if touching.is_empty() || rise < 0.5 * settings.lift_height {
        LiftOutcome::Dropped
    } else if slip > settings.slip_tolerance {
        LiftOutcome::Slipped
    } else {
        LiftOutcome::Held
    };
    Ok(LiftReport {
        outcome,
        slip_distance: slip,
        object_rise: rise,
        peak_contact_force: peak_contact,
        peak_total_force: peak_total,
        links_in_contact: touching.len(),
        steps: world.steps(),
        sim_time: world.time(),
        wall_time: start.elapsed().as_secs_f64(),
        approach,
        grip,
        pre_contact_motion,
        substeps: world.settings().substeps,
    })
}

/// The world of one lift test.
struct Scene {
    world: World,
    hand: SimHand,
    obj: crate::world::ObjectId,
    /// The moving frame (`None` in the arm mode).
    frame: Option<PalmFrame>,
}

/// Builds the world of a lift test: table (top at `table`, if any), object
/// (gravity off until the lift) and hand at the pre-grasp `pre`. With a
/// table the hand is on the arm whatever `palm_motion` says: fingers pressing
/// on the table must be able to push the hand up (a fixed root against the
/// table gives unbounded forces).
fn build_scene(
    hand: &HandModel,
    pre: &HandConfig,
    object: &LiftObject,
    settings: &LiftSettings,
    table: Option<f64>,
) -> Result<Scene> {
    let mut world = World::new(settings.world.clone())?;
    if let Some(z) = table {
        world.add_ground(z, Material::default());
    }
    let obj = world.add_object(
        &object.name,
        &object.shape,
        &object.pose,
        settings.object_mass,
        settings.object_material,
    )?;
    // Floating: gravity acts on the object from the start of the lift, until
    // then it stays where it was planned. On a table it rests under gravity
    // from the start, and the hand approaches and closes around it.
    world.set_object_gravity(obj, table.is_some())?;
    let weight = settings.object_mass * settings.world.gravity.norm();
    let budget = |world: &mut World, sim: &SimHand| {
        let n = grip_substeps(settings.world.substeps, sim.grip_force(), weight, settings.max_substeps);
        world.set_substeps(n);
    };
    if table.is_some() || settings.palm_motion == PalmMotion::Arm {
        let sim = SimHand::build(&mut world, hand, pre, &settings.hand)?;
        budget(&mut world, &sim);
        return Ok(Scene { world, hand: sim, obj, frame: None });
    }
    let sim = SimHand::build_fixed(&mut world, hand, pre, &settings.hand)?;
    budget(&mut world, &sim);
    let frame = PalmFrame::new(&world, &sim, &settings.hand);
    Ok(Scene { world, hand: sim, obj, frame: Some(frame) })
}
