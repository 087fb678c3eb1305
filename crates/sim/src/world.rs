//! A deterministic fixed-step rapier world: settings, static scenery (ground,
//! table, bin) and free objects.
//!
//! The thesis verified grasps in MuJoCo (ch. 2-6) and ran its controllers
//! there (ch. 7-10); this is dexplan's replacement. Settings follow the
//! measurements in `shared/notes/rapier-0.36-findings.md` (plus per-contact
//! Coulomb friction, needed for exact tactile friction forces): contact softness
//! at several hundred Hz (the defaults let light fingertips sink millimetres
//! into objects), 3 solver substeps of 2 internal PGS iterations (issue 6:
//! the hand multibody's mass matrix is rebuilt every substep and dominated
//! the 4 x 4 settings measured first; 3 x 2 keeps joint limits, held grasps,
//! rest without creep and the tactile force balance, 2 substeps let joints
//! overshoot their limits by 0.02 rad), a sequential solver. Stepping is
//! single-threaded and bit-identical for identical inputs.

use nalgebra::{Isometry3, Vector3};
use rapier3d_f64::prelude::*;

use crate::convert::{iso_from, iso_to, vec_to};
use crate::error::{Result, SimError};
use crate::object::ObjectShape;

/// Physics settings of a world.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldSettings {
    /// Physics step (s); default 1 ms (0.5 ms suits in-hand work).
    pub dt: f64,
    /// Gravity (m/s^2, world frame, z up).
    pub gravity: Vector3<f64>,
    /// Natural frequency of the contact constraints (Hz); default 500
    /// (measured range for stiff, creep-free grasps: 300-1000).
    pub contact_hz: f64,
    /// Internal PGS iterations per substep; default 2 (1 lets a held grasp creep mm).
    pub pgs_iterations: usize,
    /// Solver substeps per step (rapier's `num_solver_iterations`); default 3.
    pub substeps: usize,
    /// Length scale of the scene (m) used by rapier to size its slops and
    /// prediction distance; default 0.05 (grasping scale: 0.25 mm slop).
    pub length_unit: f64,
    /// Contact recycling (off for tight insertion scenes); default on.
    pub contact_recycling: bool,
    /// Continuous collision detection of fast bodies (rapier's sweeps); default on. Off
    /// (`max_ccd_substeps = 0`) where nothing moves far within a step: rapier 0.36
    /// recomputes each swept convex piece's mass properties every step, which made up
    /// 60% of a lift test.
    pub continuous_collision: bool,
}

impl Default for WorldSettings {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            gravity: Vector3::new(0.0, 0.0, -9.81),
            contact_hz: 500.0,
            pgs_iterations: 2,
            substeps: 3,
            length_unit: 0.05,
            contact_recycling: true,
            continuous_collision: true,
        }
    }
}

impl WorldSettings {
    fn validate(&self) -> Result<()> {
        let pos = |v: f64, what: &str| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(SimError::invalid(format!("world settings: {what} must be positive and finite, got {v}")))
            }
        };
        pos(self.dt, "dt")?;
        pos(self.contact_hz, "contact_hz")?;
        pos(self.length_unit, "length_unit")?;
        if self.pgs_iterations == 0 || self.substeps == 0 {
            return Err(SimError::invalid("world settings: pgs_iterations and substeps must be at least 1"));
        }
        if !self.gravity.iter().all(|g| g.is_finite()) {
            return Err(SimError::invalid("world settings: gravity must be finite"));
        }
        Ok(())
    }
}

/// Surface material of a body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Coulomb friction coefficient.
    pub friction: f64,
    /// Restitution coefficient.
    pub restitution: f64,
}

impl Default for Material {
    fn default() -> Self {
        Self { friction: 0.8, restitution: 0.0 }
    }
}

/// Handle of a free object in a [`World`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ObjectId(pub(crate) RigidBodyHandle);

/// A rapier world with dexplan's settings.
pub struct World {
    pub(crate) physics: PhysicsWorld,
    pub(crate) settings: WorldSettings,
    pub(crate) time: f64,
    pub(crate) steps: u64,
    pub(crate) objects: Vec<(String, RigidBodyHandle)>,
}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World")
            .field("settings", &self.settings)
            .field("time", &self.time)
            .field("bodies", &self.physics.bodies.len())
            .finish()
    }
}

impl World {
    /// An empty world.
    pub fn new(settings: WorldSettings) -> Result<Self> {
        settings.validate()?;
        let mut physics = PhysicsWorld::new();
        physics.gravity = vec_to(&settings.gravity);
        let p = &mut physics.integration_parameters;
        p.dt = settings.dt;
        p.min_ccd_dt = settings.dt / 100.0;
        p.contact_softness.natural_frequency = settings.contact_hz;
        p.static_contact_softness.natural_frequency = settings.contact_hz;
        p.num_internal_pgs_iterations = settings.pgs_iterations;
        p.num_solver_iterations = settings.substeps;
        p.length_unit = settings.length_unit;
        p.contact_recycling = settings.contact_recycling;
        if !settings.continuous_collision {
            p.max_ccd_substeps = 0;
        }
        p.friction_model = FrictionModel::Coulomb;
        Ok(Self { physics, settings, time: 0.0, steps: 0, objects: Vec::new() })
    }

    /// The settings.
    pub fn settings(&self) -> &WorldSettings {
        &self.settings
    }

    /// Changes the solver substeps per step (at least 1).
    pub fn set_substeps(&mut self, substeps: usize) {
        self.settings.substeps = substeps.max(1);
        self.physics.integration_parameters.num_solver_iterations = self.settings.substeps;
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Number of physics steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// One physics step of `settings.dt`.
    pub fn step(&mut self) {
        self.physics.step();
        self.steps += 1;
        self.time = self.steps as f64 * self.settings.dt;
    }

    /// A ground slab whose top is the plane z = `height` (a 20 x 20 m box,
    /// 1 m thick: polyhedron-box contacts give full manifolds, whereas
    /// rapier's half-space let a convex hull sink and topple).
    pub fn add_ground(&mut self, height: f64, material: Material) {
        let top = Isometry3::translation(0.0, 0.0, height - 0.5);
        // Half extents are positive constants: this cannot fail.
        let _ = self.add_static_box(&top, Vector3::new(10.0, 10.0, 0.5), material);
    }

    /// A fixed box (a table top, a bin wall) centred at `world_from_box`.
    pub fn add_static_box(
        &mut self,
        world_from_box: &Isometry3<f64>,
        half_extents: Vector3<f64>,
        material: Material,
    ) -> Result<()> {
        if !half_extents.iter().all(|h| h.is_finite() && *h > 0.0) {
            return Err(SimError::invalid(format!(
                "static box: half extents must be positive, got {half_extents:?}"
            )));
        }
        let body = self.physics.bodies.insert(RigidBodyBuilder::fixed().pose(iso_to(world_from_box)));
        let col = ColliderBuilder::cuboid(half_extents.x, half_extents.y, half_extents.z)
            .friction(material.friction)
            .restitution(material.restitution);
        self.physics.colliders.insert_with_parent(col, body, &mut self.physics.bodies);
        Ok(())
    }

    /// An open bin: a floor and four walls (5 boxes) with inner size
    /// `inner` (x, y, wall height), wall thickness `wall`, floor top at
    /// `centre.z`.
    pub fn add_bin(
        &mut self,
        centre: Vector3<f64>,
        inner: Vector3<f64>,
        wall: f64,
        material: Material,
    ) -> Result<()> {
        if !(wall.is_finite() && wall > 0.0 && inner.iter().all(|v| v.is_finite() && *v > 0.0)) {
            return Err(SimError::invalid("bin: inner size and wall thickness must be positive"));
        }
        let (hx, hy, hz) = (inner.x / 2.0, inner.y / 2.0, inner.z / 2.0);
        let t = wall / 2.0;
        let at = |x: f64, y: f64, z: f64| Isometry3::translation(centre.x + x, centre.y + y, centre.z + z);
        self.add_static_box(&at(0.0, 0.0, -t), Vector3::new(hx + wall, hy + wall, t), material)?;
        self.add_static_box(&at(hx + t, 0.0, hz), Vector3::new(t, hy + wall, hz), material)?;
        self.add_static_box(&at(-hx - t, 0.0, hz), Vector3::new(t, hy + wall, hz), material)?;
        self.add_static_box(&at(0.0, hy + t, hz), Vector3::new(hx, t, hz), material)?;
        self.add_static_box(&at(0.0, -hy - t, hz), Vector3::new(hx, t, hz), material)?;
        Ok(())
    }

    /// A free (dynamic) object at `world_from_object` with mass `mass` (kg;
    /// the inertia follows from the shape at uniform density).
    pub fn add_object(
        &mut self,
        name: &str,
        shape: &ObjectShape,
        world_from_object: &Isometry3<f64>,
        mass: f64,
        material: Material,
    ) -> Result<ObjectId> {
        if !(mass.is_finite() && mass > 0.0) {
            return Err(SimError::Object {
                name: name.into(),
                message: format!("mass must be positive, got {mass}"),
            });
        }
        let volume = shape.volume();
        let body = self.physics.bodies.insert(
            RigidBodyBuilder::dynamic().pose(iso_to(world_from_object)).ccd_enabled(true).can_sleep(false),
        );
        for part in shape.parts() {
            let col = ColliderBuilder::new(part.clone())
                .density(mass / volume)
                .friction(material.friction)
                .restitution(material.restitution);
            self.physics.colliders.insert_with_parent(col, body, &mut self.physics.bodies);
        }
        self.objects.push((name.to_string(), body));
        Ok(ObjectId(body))
    }

    /// Names and ids of the free objects, in insertion order.
    pub fn objects(&self) -> impl Iterator<Item = (&str, ObjectId)> {
        self.objects.iter().map(|(n, h)| (n.as_str(), ObjectId(*h)))
    }

    /// `world_from_object` (`None` for an unknown id).
    pub fn object_pose(&self, id: ObjectId) -> Option<Isometry3<f64>> {
        self.physics.bodies.get(id.0).map(|b| iso_from(b.position()))
    }

    /// Linear and angular velocity of an object (world frame).
    pub fn object_velocity(&self, id: ObjectId) -> Option<(Vector3<f64>, Vector3<f64>)> {
        self.physics
            .bodies
            .get(id.0)
            .map(|b| (crate::convert::vec_from(b.linvel()), crate::convert::vec_from(b.angvel())))
    }

    /// Tight world-frame axis-aligned bounds (min, max) of an object's
    /// colliders (per convex piece, so a rotated compound is not inflated).
    pub fn object_bounds(&self, id: ObjectId) -> Option<(nalgebra::Point3<f64>, nalgebra::Point3<f64>)> {
        let body = self.physics.bodies.get(id.0)?;
        let aabb = body
            .colliders()
            .iter()
            .filter_map(|h| self.physics.colliders.get(*h))
            .filter_map(|c| match c.shape().as_compound() {
                Some(compound) => compound
                    .shapes()
                    .iter()
                    .map(|(part_pose, part)| part.compute_aabb(&(c.position() * part_pose)))
                    .reduce(|a, b| a.merged(&b)),
                None => Some(c.compute_aabb()),
            })
            .reduce(|a, b| a.merged(&b))?;
        Some((crate::convert::point_from(aabb.mins), crate::convert::point_from(aabb.maxs)))
    }

    /// World position of an object's centre of mass.
    pub fn object_center_of_mass(&self, id: ObjectId) -> Option<nalgebra::Point3<f64>> {
        self.physics.bodies.get(id.0).map(|b| crate::convert::point_from(b.center_of_mass()))
    }

    /// Mass of an object (kg).
    pub fn object_mass(&self, id: ObjectId) -> Option<f64> {
        self.physics.bodies.get(id.0).map(|b| b.mass())
    }

    /// Turns gravity on or off for one object (e.g. to hold it still until a
    /// grasp has closed).
    pub fn set_object_gravity(&mut self, id: ObjectId, on: bool) -> Result<()> {
        let b = self.physics.bodies.get_mut(id.0).ok_or_else(|| SimError::invalid("unknown object id"))?;
        b.set_gravity_scale(if on { 1.0 } else { 0.0 }, true);
        Ok(())
    }

    /// Sets an object's linear and angular velocity damping (1/s, >= 0; e.g.
    /// rolling resistance so a rocking ellipsoid comes to rest).
    pub fn set_object_damping(&mut self, id: ObjectId, linear: f64, angular: f64) -> Result<()> {
        if !(linear.is_finite() && linear >= 0.0 && angular.is_finite() && angular >= 0.0) {
            return Err(SimError::invalid(format!(
                "damping must be finite and >= 0, got {linear}, {angular}"
            )));
        }
        let b = self.physics.bodies.get_mut(id.0).ok_or_else(|| SimError::invalid("unknown object id"))?;
        b.set_linear_damping(linear);
        b.set_angular_damping(angular);
        Ok(())
    }

    /// Moves an object (teleport; velocities reset).
    pub fn set_object_pose(&mut self, id: ObjectId, world_from_object: &Isometry3<f64>) -> Result<()> {
        let b = self.physics.bodies.get_mut(id.0).ok_or_else(|| SimError::invalid("unknown object id"))?;
        b.set_position(iso_to(world_from_object), true);
        b.set_linvel(Vector::ZERO, true);
        b.set_angvel(Vector::ZERO, true);
        Ok(())
    }
}
