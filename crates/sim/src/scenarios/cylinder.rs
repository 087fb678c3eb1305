//! The spatial manipulation scenario of thesis ch. 8.5 / 9.4: the four-finger 12-DOF hand
//! (`four-finger-12dof`, palm up at the origin, fingers along +z) holds a vertical cylinder
//! (0.535 kg, r = 35 mm) between its four fingertip spheres. The hand is torque-driven and
//! gravity-compensated; the object feels gravity. Physics at 0.5 ms, control at 2 ms (thesis).
//!
//! Start configuration: inverse kinematics puts every fingertip sphere centre on the circle of
//! radius `r + r_tip - preload` around the cylinder axis at the cylinder's `rim` above its bottom face. With
//! the built-in hand the finger bases sit at 40 mm from the axis, inside `r + r_tip` = 44 mm,
//! so a finger cannot reach the cylinder's side in its own vertical plane except fully
//! stretched (tip height 89.8-90.8 mm, no room to lift). Each contact is therefore turned by
//! `pinwheel` about the axis from its finger's base direction: the lateral joints (J2) lean
//! the fingers sideways, all the same way, and the fingers reach the side bent, with room to
//! lift 11 mm. The contacts lie on a ring `rim` above the cylinder's bottom face, so that the
//! distal links below the tips stay clear of the side.
//!
//! Tactile readings carry the seeded errors of thesis 9.4: a constant offset of every
//! contact point plus Gaussian noise (`tactile_offset`, `tactile_sigma`; default zero).

use dexplan_geometry::robot::HandModel;
use nalgebra::{Isometry3, Point3, Vector3};
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d_f64::prelude::*;

use super::fingertip_hand::{Fingertip, FingertipHand, fingertip_spheres, reach_targets};
use crate::convert::iso_to;
use crate::error::{Result, SimError};
use crate::scenarios::planar::PlanarReadings;
use crate::world::{ObjectId, World, WorldSettings};

/// Sensor readings of one control tick (the same fields as the planar scenario's).
pub type CylinderReadings = PlanarReadings;

/// The cylinder scenario as data. `Default` is the thesis object on the built-in hand.
#[derive(Debug, Clone, PartialEq)]
pub struct CylinderScenario {
    /// Hand name or URDF path (default `four-finger-12dof`).
    pub hand: String,
    /// Cylinder radius (m; thesis 35 mm).
    pub radius: f64,
    /// Cylinder length along its axis (m).
    pub length: f64,
    /// True object mass (kg; thesis 0.535).
    pub mass: f64,
    /// Friction coefficient of the cylinder surface (with the hand's 1.0, rapier takes the mean).
    pub friction: f64,
    /// Start pose of the cylinder (axis along its z; world frame, palm at the origin).
    pub start: Isometry3<f64>,
    /// Goal pose of a set-point task (default: start + (4, 4, 11) mm and 0.5 rad about z, ch. 8.5).
    pub goal: Isometry3<f64>,
    /// Height of the contact ring above the cylinder's bottom face (m): the tips touch the side
    /// just above the bottom rim, where the leaning distal links below them stay clear.
    pub rim: f64,
    /// Angle (rad) each contact is turned about the axis from its finger's base direction.
    pub pinwheel: f64,
    /// Fingertip penetration at the start (m).
    pub preload: f64,
    /// Constant offset of every tactile contact point (m, world).
    pub tactile_offset: Vector3<f64>,
    /// Standard deviation of the Gaussian noise on every tactile contact point (m).
    pub tactile_sigma: f64,
    /// Physics settings (default 0.5 ms steps, thesis 9.4).
    pub world: WorldSettings,
    /// Controller period (s; default 2 ms).
    pub control_period: f64,
    /// Episode length (s).
    pub horizon: f64,
    /// Viscous damping of every hand joint (N m s/rad).
    pub joint_damping: f64,
}

impl Default for CylinderScenario {
    fn default() -> Self {
        // Contact ring 60 mm above the palm: centre = 0.06 + length / 2 - rim.
        let z0 = 0.06 + 0.03 - 0.003;
        let start = Isometry3::translation(0.0, 0.0, z0);
        let goal = Isometry3::from_parts(
            nalgebra::Translation3::new(0.004, 0.004, z0 + 0.011),
            nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.5),
        );
        Self {
            hand: "four-finger-12dof".into(),
            radius: 0.035,
            length: 0.06,
            mass: 0.535,
            friction: 1.0,
            start,
            goal,
            pinwheel: -1.7,
            rim: 0.003,
            preload: 2e-4,
            tactile_offset: Vector3::zeros(),
            tactile_sigma: 0.0,
            world: WorldSettings { dt: 5e-4, ..WorldSettings::default() },
            control_period: 2e-3,
            horizon: 5.0,
            joint_damping: 0.0,
        }
    }
}

impl CylinderScenario {
    /// Checks the values.
    pub fn validate(&self) -> Result<()> {
        let pos = |v: f64, what: &str| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(SimError::invalid(format!(
                    "cylinder scenario: {what} must be positive and finite, got {v}"
                )))
            }
        };
        pos(self.radius, "radius")?;
        pos(self.length, "length")?;
        if !(self.rim.is_finite() && self.rim >= 0.0 && self.rim <= self.length) {
            return Err(SimError::invalid(format!(
                "cylinder scenario: rim {} must lie in [0, length = {}]",
                self.rim, self.length
            )));
        }
        pos(self.mass, "mass")?;
        pos(self.control_period, "control_period")?;
        pos(self.horizon, "horizon")?;
        let nonneg = [self.friction, self.joint_damping, self.tactile_sigma];
        if !nonneg.iter().all(|v| v.is_finite() && *v >= 0.0) {
            return Err(SimError::invalid(
                "cylinder scenario: friction, joint_damping and tactile_sigma must be >= 0",
            ));
        }
        let finite = [self.pinwheel, self.preload].into_iter().chain(self.tactile_offset.iter().copied());
        let poses = [self.start, self.goal].into_iter().flat_map(|p| p.to_homogeneous().data.0.concat());
        if !finite.chain(poses).all(f64::is_finite) {
            return Err(SimError::invalid(
                "cylinder scenario: poses, pinwheel, preload and offsets must be finite",
            ));
        }
        Ok(())
    }

    /// Builds the environment (reset with seed 0).
    pub fn build(&self) -> Result<CylinderEnv> {
        self.validate()?;
        let model = HandModel::load(&self.hand)?;
        let fingertips = fingertip_spheres(&model, "cylinder")?;
        if fingertips.len() < 3 {
            return Err(SimError::Robot {
                robot: model.robot().name().into(),
                message: format!(
                    "the cylinder scenario needs at least three fingers, the hand has {}",
                    fingertips.len()
                ),
            });
        }
        let q0 = start_configuration(&model, &fingertips, self)?;
        let hand = FingertipHand::new(model, fingertips, q0, "CylinderEnv");
        let mut env = CylinderEnv { scenario: self.clone(), hand, rng: ChaCha8Rng::seed_from_u64(0) };
        env.reset(0)?;
        Ok(env)
    }
}

/// Damped Gauss-Newton IK of the fingertip sphere centres onto the pinwheel targets.
fn start_configuration(model: &HandModel, tips: &[Fingertip], s: &CylinderScenario) -> Result<Vec<f64>> {
    let robot = model.robot();
    let n = robot.num_dofs();
    let mut poses = vec![Isometry3::identity(); robot.num_links()];
    let (lo, hi) = robot.dof_limits();
    // Start from the middle of the lower quarter of every joint range (fingers slightly bent).
    let q: Vec<f64> = (0..n).map(|d| mid_low(lo[d], hi[d])).collect();
    robot.link_poses(&Isometry3::identity(), &vec![0.0; n], &mut poses)?;
    let axis = s.start.rotation * Vector3::z();
    let axis_point = s.start.translation.vector + axis * (s.rim - s.length / 2.0);
    let reach = s.radius - s.preload;
    let targets: Vec<Point3<f64>> = tips
        .iter()
        .map(|t| {
            let base = poses[t.link] * t.centre - Point3::from(axis_point);
            let radial = (base - axis * axis.dot(&base)).try_normalize(1e-9).unwrap_or(Vector3::x());
            let turned =
                nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(axis), s.pinwheel)
                    * radial;
            Point3::from(axis_point + turned * (reach + t.radius))
        })
        .collect();
    if let Some(q) = reach_targets(model, tips, &targets, q, 200, 0.2)? {
        if let Some(d) = (0..n).find(|&d| q[d] < lo[d] - 1e-9 || q[d] > hi[d] + 1e-9) {
            return Err(SimError::Robot {
                robot: robot.name().into(),
                message: format!(
                    "the fingertips reach the cylinder only outside the limits of DOF {d} ({} rad); change pinwheel or the start height",
                    q[d]
                ),
            });
        }
        return Ok(q);
    }
    Err(SimError::Robot {
        robot: robot.name().into(),
        message: format!(
            "the fingertips cannot reach the cylinder side at the start pose {:?}",
            s.start.translation
        ),
    })
}

fn mid_low(lo: f64, hi: f64) -> f64 {
    if lo.is_finite() && hi.is_finite() { (lo.max(0.0) + (hi - lo) / 8.0).min(hi) } else { 0.0 }
}

/// The cylinder scenario as a torque-driven [`Env`].
pub struct CylinderEnv {
    scenario: CylinderScenario,
    hand: FingertipHand,
    rng: ChaCha8Rng,
}

impl CylinderEnv {
    /// The scenario.
    pub fn scenario(&self) -> &CylinderScenario {
        &self.scenario
    }

    /// The hand model.
    pub fn hand(&self) -> &HandModel {
        &self.hand.model
    }

    /// The fingertip spheres, one per finger.
    pub fn fingertips(&self) -> &[Fingertip] {
        &self.hand.fingertips
    }

    /// The start configuration (fingertips on the cylinder's side).
    pub fn initial_q(&self) -> &[f64] {
        &self.hand.q0
    }

    /// The world (after [`Env::reset`]).
    pub fn world(&self) -> Option<&World> {
        self.hand.world()
    }

    /// Sets every DOF's torque (N m), held until the next call.
    pub fn apply_torques(&mut self, tau: &[f64]) -> Result<()> {
        self.hand.apply_torques(tau)
    }

    /// Applies an external force (N) and torque (N m) at the object's centre of mass for the
    /// next control period (world frame), e.g. the disturbances of thesis 9.4.
    pub fn push_object(&mut self, force: &Vector3<f64>, torque: &Vector3<f64>) -> Result<()> {
        let (world, _, obj) = self.hand.parts_mut()?;
        let b = world.physics.bodies.get_mut(obj.0).ok_or_else(|| SimError::invalid("object vanished"))?;
        b.reset_forces(true);
        b.reset_torques(true);
        b.add_force(crate::convert::vec_to(force), true);
        b.add_torque(crate::convert::vec_to(torque), true);
        Ok(())
    }

    /// Steps the physics for one control period.
    pub fn advance(&mut self) -> Result<()> {
        self.hand.advance(self.scenario.control_period)
    }

    /// Fills `out` with the current readings (tactile errors drawn from the seeded stream).
    pub fn read(&mut self, out: &mut CylinderReadings) -> Result<()> {
        self.hand.read(out)?;
        let (offset, sigma) = (self.scenario.tactile_offset, self.scenario.tactile_sigma);
        if sigma > 0.0 || offset != Vector3::zeros() {
            for c in &mut out.contacts {
                let noise = Vector3::new(gauss(&mut self.rng), gauss(&mut self.rng), gauss(&mut self.rng));
                c.point += offset + noise * sigma;
            }
        }
        Ok(())
    }

    /// Object linear and angular velocity (world frame; ground truth, for logs).
    pub fn object_velocity(&self) -> Option<(Vector3<f64>, Vector3<f64>)> {
        self.hand.object_velocity()
    }

    /// `world_from_link` of every URDF link of the simulated hand.
    pub fn link_poses(&self, out: &mut [Isometry3<f64>]) -> Result<()> {
        self.hand.link_poses(out)
    }

    /// Rebuilds the world at the start pose; `seed` drives the tactile noise.
    pub fn reset(&mut self, seed: u64) -> Result<()> {
        let s = &self.scenario;
        let mut world = World::new(s.world.clone())?;
        // A true cylinder (parry's runs along y: turned onto the object's z axis).
        let volume = std::f64::consts::PI * s.radius * s.radius * s.length;
        let body = world
            .physics
            .bodies
            .insert(RigidBodyBuilder::dynamic().pose(iso_to(&s.start)).ccd_enabled(true).can_sleep(false));
        let col = ColliderBuilder::cylinder(s.length / 2.0, s.radius)
            .rotation(Vector::new(std::f64::consts::FRAC_PI_2, 0.0, 0.0))
            .density(s.mass / volume)
            .friction(s.friction)
            .restitution(0.0);
        world.physics.colliders.insert_with_parent(col, body, &mut world.physics.bodies);
        world.objects.push(("cylinder".into(), body));
        let obj = ObjectId(body);
        self.hand.start(world, obj, s.joint_damping)?;
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        Ok(())
    }
}

fn gauss(rng: &mut impl Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn start_configuration_puts_every_tip_on_the_side_within_limits() {
        let s = CylinderScenario::default();
        let env = s.build().unwrap();
        let robot = env.hand().robot();
        let mut poses = vec![Isometry3::identity(); robot.num_links()];
        robot.link_poses(&Isometry3::identity(), env.initial_q(), &mut poses).unwrap();
        let (lo, hi) = robot.dof_limits();
        for (d, q) in env.initial_q().iter().enumerate() {
            assert!(*q >= lo[d] && *q <= hi[d], "dof {d}: {q}");
        }
        for t in env.fingertips() {
            let c = poses[t.link] * t.centre;
            let r = (c.x * c.x + c.y * c.y).sqrt();
            assert!((r - (s.radius + t.radius - s.preload)).abs() < 1e-8, "radius {r}");
            assert!((c.z - (s.start.translation.z - s.length / 2.0 + s.rim)).abs() < 1e-8);
        }
        println!("q0 = {:?}", env.initial_q());
    }

    #[test]
    fn unheld_cylinder_falls_and_readings_touch_only_the_tips() {
        let mut env = CylinderScenario::default().build().unwrap();
        let tips: Vec<usize> = env.fingertips().iter().map(|t| t.link).collect();
        let mut r = CylinderReadings::new(12);
        env.apply_torques(&[0.0; 12]).unwrap();
        env.advance().unwrap();
        env.read(&mut r).unwrap();
        assert!(!r.contacts.is_empty());
        assert!(r.contacts.iter().all(|c| tips.contains(&c.link)), "{:?}", r.contacts);
        // Every fingertip sphere touches the side (the leaning distal links may graze it too).
        let robot = env.hand().robot();
        let mut poses = vec![Isometry3::identity(); robot.num_links()];
        robot.link_poses(&Isometry3::identity(), &r.q, &mut poses).unwrap();
        for t in env.fingertips() {
            let d = r
                .contacts
                .iter()
                .filter(|c| c.link == t.link)
                .map(|c| (c.point - poses[t.link] * t.centre).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(d < t.radius + 1e-3, "nearest contact {d} m from the tip centre");
        }
        for _ in 0..100 {
            env.advance().unwrap();
        }
        env.read(&mut r).unwrap();
        assert!(r.object_pose.translation.z < 0.087 - 1e-3, "z = {}", r.object_pose.translation.z);
    }

    #[test]
    fn tactile_noise_is_seeded() {
        let s = CylinderScenario { tactile_sigma: 1e-3, ..Default::default() };
        let mut env = s.build().unwrap();
        let read = |env: &mut CylinderEnv, seed| {
            env.reset(seed).unwrap();
            env.advance().unwrap();
            let mut r = CylinderReadings::new(12);
            env.read(&mut r).unwrap();
            r.contacts.iter().map(|c| c.point).collect::<Vec<_>>()
        };
        let (a, b, c) = (read(&mut env, 1), read(&mut env, 1), read(&mut env, 2));
        assert_eq!(a, b);
        assert_ne!(a, c);
    }
}
