//! Cluttered bin scenes: objects dropped into an open bin, simulated until
//! they come to rest, then seen by an oblique depth camera.
//!
//! The thesis plans grasps on unsegmented clouds of cluttered bins (ch. 2,
//! Fig. 2.8: an oblique depth camera above a bin of household objects; the
//! clutter pipeline of ch. 6). [`bin_scene`] builds such data reproducibly:
//! a bin on the ground, `count` objects (given shapes, or a procedural set of
//! 3-12 cm objects) spawned at seeded random poses above the bin without
//! overlapping each other, dropped together or one after another, simulated
//! until every object has been slower than the settle thresholds for the hold
//! time (or the time cap is hit, reported as `settled = false`), and a
//! ray-cast camera cloud of everything in view (bin, ground, objects) with
//! per-point labels as ground truth. Same settings and seed give a
//! bit-identical scene and cloud.

use dexplan_geometry::camera::{DepthCamera, DepthNoise, Intrinsics, look_at};
use dexplan_geometry::random::rng_for_item;
use dexplan_geometry::shapes::ShapeSpec;
use dexplan_geometry::{Mesh, PointCloud};
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, RngExt};

use crate::camera::{SurfaceId, ray_cast_cloud};
use crate::error::{Result, SimError};
use crate::object::{Decomposition, ObjectShape};
use crate::snapshot::{Observer, SimSnapshot};
use crate::world::{Material, ObjectId, World, WorldSettings};

/// The bin: an open box standing on the ground, its floor top at z = 0 and
/// centred on the world z axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BinSpec {
    /// Inner length, width and wall height (m); default 0.36 x 0.28 x 0.12
    /// (a tote for 3-12 cm objects, as in thesis Fig. 2.8).
    pub inner: Vector3<f64>,
    /// Wall and floor thickness (m); default 0.01.
    pub wall: f64,
    /// Material of bin and ground; default friction 0.6.
    pub material: Material,
}

impl Default for BinSpec {
    fn default() -> Self {
        Self {
            inner: Vector3::new(0.36, 0.28, 0.12),
            wall: 0.01,
            material: Material { friction: 0.6, restitution: 0.0 },
        }
    }
}

/// One kind of object to drop: a name and its collision shape (object frame).
#[derive(Debug, Clone)]
pub struct BinObject {
    /// Name (objects are named `<name>_<index>` in the world).
    pub name: String,
    /// Collision shape.
    pub shape: ObjectShape,
}

/// How objects enter the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DropMode {
    /// All objects spawn at t = 0 at mutually non-overlapping poses.
    Together,
    /// Object `i` spawns at `i * interval` (s) or later, once its spawn pose
    /// is clear of every object already in the scene.
    Sequential {
        /// Time between spawns (s).
        interval: f64,
    },
}

/// When a scene counts as settled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SettleCriteria {
    /// Largest linear speed at rest (m/s); default 0.005.
    pub linear_speed: f64,
    /// Largest angular speed at rest (rad/s); default 0.1.
    pub angular_speed: f64,
    /// How long every object must stay below both (s); default 0.2.
    pub hold_time: f64,
    /// Simulated-time cap (s); default 10.
    pub max_time: f64,
}

impl Default for SettleCriteria {
    fn default() -> Self {
        Self { linear_speed: 0.005, angular_speed: 0.1, hold_time: 0.2, max_time: 10.0 }
    }
}

/// The depth camera looking into the bin.
#[derive(Debug, Clone, PartialEq)]
pub struct BinCamera {
    /// Intrinsics; default 640 x 480 with a 58 degree horizontal FOV (Kinect-like).
    pub intrinsics: Intrinsics,
    /// Camera position; default 0.5 m from the target, 60 degrees above the
    /// floor on the bin's -x side (above and oblique, Fig. 2.8).
    pub eye: Option<Point3<f64>>,
    /// Point looked at; default the bin centre a quarter of the wall height up.
    pub target: Option<Point3<f64>>,
    /// Axial depth noise (sigma = a + b z^2); default a = 0.5 mm, b = 1 mm/m^2.
    pub noise: DepthNoise,
}

impl Default for BinCamera {
    fn default() -> Self {
        Self {
            intrinsics: Intrinsics::from_hfov(640, 480, 58f64.to_radians()).expect("constant intrinsics"),
            eye: None,
            target: None,
            noise: DepthNoise { sigma_base: 0.0005, sigma_quadratic: 0.001 },
        }
    }
}

/// Distance of the default camera from its target (m).
const CAMERA_DISTANCE: f64 = 0.5;
/// Elevation of the default camera (degrees).
const CAMERA_ELEVATION_DEG: f64 = 60.0;
/// Clearance between spawn bounding spheres and above the wall top (m).
const SPAWN_CLEARANCE: f64 = 0.005;
/// Spawn attempts before giving up (the search volume grows with attempts).
const SPAWN_ATTEMPTS: usize = 10_000;

/// Everything [`bin_scene`] needs.
#[derive(Debug, Clone)]
pub struct BinSceneSettings {
    /// The bin.
    pub bin: BinSpec,
    /// Object kinds, used in turn (object `i` is `objects[i % len]`); empty
    /// = [`default_objects`].
    pub objects: Vec<BinObject>,
    /// Number of objects to drop (at least 1); default 8.
    pub count: usize,
    /// Object density (kg/m^3) giving each mass; default 500.
    pub density: f64,
    /// Object material; default friction 0.6.
    pub object_material: Material,
    /// Linear and angular velocity damping of the objects (1/s); default
    /// (0.5, 5.0): stands in for rolling and spinning resistance (point
    /// contacts have no torsional friction: an ellipsoid lying on its flat
    /// side kept spinning at 1.3 rad/s with 1/s angular damping).
    pub damping: (f64, f64),
    /// Spawn schedule; default together.
    pub drop: DropMode,
    /// Settle thresholds and time cap.
    pub settle: SettleCriteria,
    /// The camera.
    pub camera: BinCamera,
    /// Physics settings.
    pub world: WorldSettings,
}

impl Default for BinSceneSettings {
    fn default() -> Self {
        Self {
            bin: BinSpec::default(),
            objects: Vec::new(),
            count: 8,
            density: 500.0,
            object_material: Material { friction: 0.6, restitution: 0.0 },
            damping: (0.5, 5.0),
            drop: DropMode::Together,
            settle: SettleCriteria::default(),
            camera: BinCamera::default(),
            world: WorldSettings::default(),
        }
    }
}

/// What a camera point lies on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SceneLabel {
    /// The ground outside the bin.
    Ground,
    /// The bin's floor or walls.
    Bin,
    /// Object `i` of [`BinScene::objects`].
    Object(usize),
}

impl SceneLabel {
    /// Integer code for files: 0 ground, 1 bin, 2 + i object i.
    pub fn code(self) -> usize {
        match self {
            Self::Ground => 0,
            Self::Bin => 1,
            Self::Object(i) => 2 + i,
        }
    }
}

/// One dropped object at the end of the run.
#[derive(Debug, Clone)]
pub struct PlacedObject {
    /// World name (`<kind>_<index>`).
    pub name: String,
    /// Index of its kind in the object list used.
    pub kind: usize,
    /// Handle in [`BinScene::world`].
    pub id: ObjectId,
    /// Final `world_from_object`.
    pub pose: Isometry3<f64>,
    /// World-frame bounds of its collider at the end (min, max).
    pub bounds: (Point3<f64>, Point3<f64>),
    /// Its centre is inside the bin's footprint and above the bin floor.
    pub in_bin: bool,
    /// Simulated time it was spawned (s).
    pub spawn_time: f64,
    /// Final linear (m/s) and angular (rad/s) speed.
    pub speed: (f64, f64),
}

/// A settled bin scene.
#[derive(Debug)]
pub struct BinScene {
    /// The world at the end of the run (bin, ground, objects).
    pub world: World,
    /// Names of the object kinds used (indexed by [`PlacedObject::kind`]).
    pub kinds: Vec<String>,
    /// The dropped objects, in spawn-schedule order.
    pub objects: Vec<PlacedObject>,
    /// Whether every object came to rest before the time cap.
    pub settled: bool,
    /// Simulated time at the end of the run (s).
    pub time: f64,
    /// The camera the cloud was taken with.
    pub camera: DepthCamera,
    /// The camera cloud (world frame, camera-facing normals).
    pub cloud: PointCloud,
    /// What each cloud point lies on.
    pub labels: Vec<SceneLabel>,
}

impl BinScene {
    /// Number of objects that ended outside the bin.
    pub fn escaped(&self) -> usize {
        self.objects.iter().filter(|o| !o.in_bin).count()
    }
}

/// The default procedural object set (3-12 cm, convex and concave).
pub fn default_object_specs() -> Vec<(String, ShapeSpec)> {
    let names = ["box", "cylinder", "mug", "sphere", "l_bracket", "ellipsoid", "u_block", "capsule", "cross"];
    names
        .iter()
        .map(|n| {
            let spec = ShapeSpec::from_name_and_params(n, &[]).expect("default parameters are valid");
            (n.to_string(), spec)
        })
        .collect()
}

/// A mesh as a bin object (convex hull for convex meshes, VHACD at
/// resolution 32 otherwise).
pub fn bin_object_from_mesh(name: &str, mesh: &Mesh) -> Result<BinObject> {
    Ok(BinObject {
        name: name.to_string(),
        shape: ObjectShape::from_mesh(mesh, Decomposition::Auto { resolution: 32 }, name)?,
    })
}

/// [`default_object_specs`] as collision shapes.
pub fn default_objects() -> Result<Vec<BinObject>> {
    default_object_specs().iter().map(|(n, s)| bin_object_from_mesh(n, &s.mesh()?)).collect()
}

fn positive(v: f64, what: &str) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(SimError::invalid(format!("bin scene: {what} must be positive and finite, got {v}")))
    }
}

/// Radius of the bounding sphere of a shape about its frame origin.
fn bounding_radius(shape: &ObjectShape) -> f64 {
    let (lo, hi) = shape.local_bounds();
    let m = lo.coords.abs().sup(&hi.coords.abs());
    m.norm()
}

fn validate(s: &BinSceneSettings) -> Result<()> {
    if s.count == 0 {
        return Err(SimError::invalid("bin scene: the object count must be at least 1"));
    }
    for (v, what) in [(s.bin.inner.x, "bin length"), (s.bin.inner.y, "bin width")] {
        positive(v, what)?;
    }
    positive(s.bin.inner.z, "bin wall height")?;
    positive(s.bin.wall, "bin wall thickness")?;
    positive(s.density, "object density")?;
    let c = &s.settle;
    positive(c.linear_speed, "settle linear speed")?;
    positive(c.angular_speed, "settle angular speed")?;
    positive(c.hold_time, "settle hold time")?;
    positive(c.max_time, "settle time cap")?;
    let (lin, ang) = s.damping;
    if !(lin.is_finite() && lin >= 0.0 && ang.is_finite() && ang >= 0.0) {
        return Err(SimError::invalid(format!(
            "bin scene: damping must be finite and >= 0, got {lin}, {ang}"
        )));
    }
    if let DropMode::Sequential { interval } = s.drop
        && !(interval.is_finite() && interval >= 0.0)
    {
        return Err(SimError::invalid(format!("bin scene: drop interval must be >= 0, got {interval}")));
    }
    Ok(())
}

fn validate_kinds(s: &BinSceneSettings, kinds: &[BinObject]) -> Result<()> {
    let fit = s.bin.inner.x.min(s.bin.inner.y);
    for k in kinds {
        let d = 2.0 * bounding_radius(&k.shape);
        if d >= fit {
            return Err(SimError::Object {
                name: k.name.clone(),
                message: format!(
                    "{:.1} cm across (bounding sphere) does not fit the {:.1} x {:.1} cm bin",
                    d * 100.0,
                    s.bin.inner.x * 100.0,
                    s.bin.inner.y * 100.0
                ),
            });
        }
    }
    Ok(())
}

/// A uniformly random rotation.
fn random_rotation(rng: &mut impl Rng) -> UnitQuaternion<f64> {
    loop {
        let q: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let n2: f64 = q.iter().map(|v| v * v).sum();
        if n2 > 1e-6 && n2 <= 1.0 {
            return UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]));
        }
    }
}

/// Mutually non-overlapping spawn poses above the bin: bounding spheres at
/// least `SPAWN_CLEARANCE` apart and above the wall top, centres inside the
/// footprint shrunk by each radius; the height range grows with failed tries.
fn spawn_poses(bin: &BinSpec, radii: &[f64], rng: &mut impl Rng) -> Result<Vec<Isometry3<f64>>> {
    let mut placed: Vec<(Point3<f64>, f64)> = Vec::with_capacity(radii.len());
    let mut poses = Vec::with_capacity(radii.len());
    for &r in radii {
        let (hx, hy) = (bin.inner.x / 2.0 - r, bin.inner.y / 2.0 - r);
        let z0 = bin.inner.z + r + SPAWN_CLEARANCE;
        let mut found = None;
        for attempt in 0..SPAWN_ATTEMPTS {
            let span = 0.02 * (1.0 + attempt as f64 / 10.0);
            let c = Point3::new(
                rng.random_range(-hx..=hx),
                rng.random_range(-hy..=hy),
                z0 + rng.random_range(0.0..=span),
            );
            if placed.iter().all(|(p, q)| (p - c).norm() > r + q + SPAWN_CLEARANCE) {
                found = Some(c);
                break;
            }
        }
        let c = found.ok_or_else(|| SimError::invalid("bin scene: no free spawn pose found"))?;
        placed.push((c, r));
        poses.push(Isometry3::from_parts(Translation3::from(c.coords), random_rotation(rng)));
    }
    Ok(poses)
}

/// The camera of `settings` for `bin`.
pub fn bin_camera(camera: &BinCamera, bin: &BinSpec) -> Result<DepthCamera> {
    let target = camera.target.unwrap_or(Point3::new(0.0, 0.0, bin.inner.z / 4.0));
    let eye = camera.eye.unwrap_or_else(|| {
        let el = CAMERA_ELEVATION_DEG.to_radians();
        target + Vector3::new(-el.cos(), 0.0, el.sin()) * CAMERA_DISTANCE
    });
    let bad = |e: dexplan_geometry::GeometryError| SimError::invalid(format!("bin scene camera: {e}"));
    // Image "up" toward +z, or toward +x for a camera looking straight down or up.
    let pose =
        look_at(eye, target, Vector3::z()).or_else(|_| look_at(eye, target, Vector3::x())).map_err(bad)?;
    DepthCamera::new(camera.intrinsics, pose).map_err(bad)
}

/// Builds, settles and photographs a bin scene (see the module docs).
///
/// Errors ([`SimError::Invalid`] / [`SimError::Object`]): a zero count,
/// non-positive or non-finite sizes, thresholds or density, an object kind
/// whose bounding sphere does not fit the bin, bad camera settings.
pub fn bin_scene(settings: &BinSceneSettings, seed: u64) -> Result<BinScene> {
    bin_scene_observed(settings, seed, 0, &mut |_| {})
}

/// [`bin_scene`], calling `observer` with the object poses every `every`
/// steps (0 = never) and once at the end, e.g. to record the settling run.
pub fn bin_scene_observed(
    settings: &BinSceneSettings,
    seed: u64,
    every: u64,
    observer: Observer<'_>,
) -> Result<BinScene> {
    validate(settings)?;
    let camera = bin_camera(&settings.camera, &settings.bin)?;
    crate::camera::check_noise(&settings.camera.noise)?;
    let kinds = if settings.objects.is_empty() { default_objects()? } else { settings.objects.clone() };
    validate_kinds(settings, &kinds)?;
    let bin = &settings.bin;
    let mut world = World::new(settings.world.clone())?;
    world.add_ground(-bin.wall, bin.material);
    world.add_bin(Vector3::zeros(), bin.inner, bin.wall, bin.material)?;

    let schedule: Vec<usize> = (0..settings.count).map(|i| i % kinds.len()).collect();
    let radii: Vec<f64> = schedule.iter().map(|&k| bounding_radius(&kinds[k].shape)).collect();
    let mut rng = rng_for_item(seed, 1);
    let poses = spawn_poses(bin, &radii, &mut rng)?;
    let interval = match settings.drop {
        DropMode::Together => 0.0,
        DropMode::Sequential { interval } => interval,
    };

    let dt = world.settings().dt;
    let max_steps = (settings.settle.max_time / dt).ceil() as u64;
    let hold_steps = (settings.settle.hold_time / dt).ceil() as u64;
    let names: Vec<String> =
        schedule.iter().enumerate().map(|(i, &k)| format!("{}_{i}", kinds[k].name)).collect();
    let mut ids: Vec<ObjectId> = Vec::with_capacity(names.len());
    let mut spawn_times = Vec::with_capacity(names.len());
    let mut snapshot_poses: Vec<Isometry3<f64>> = Vec::with_capacity(names.len());
    let mut calm_steps = 0;
    let mut settled = false;
    for _ in 0..max_steps {
        while ids.len() < schedule.len() && world.time() + 1e-12 >= ids.len() as f64 * interval {
            let i = ids.len();
            let clear = ids.iter().zip(&radii).all(|(id, r)| {
                world.object_pose(*id).is_some_and(|p| {
                    (p.translation.vector - poses[i].translation.vector).norm()
                        > r + radii[i] + SPAWN_CLEARANCE
                })
            });
            if !clear {
                break;
            }
            let kind = &kinds[schedule[i]];
            let mass = settings.density * kind.shape.volume();
            let id = world.add_object(&names[i], &kind.shape, &poses[i], mass, settings.object_material)?;
            world.set_object_damping(id, settings.damping.0, settings.damping.1)?;
            ids.push(id);
            spawn_times.push(world.time());
        }
        world.step();
        if every > 0 && world.steps().is_multiple_of(every) {
            observe(&world, &ids, &names, &mut snapshot_poses, observer);
        }
        let calm = ids.len() == schedule.len()
            && ids.iter().all(|id| {
                world.object_velocity(*id).is_some_and(|(v, w)| {
                    v.norm() <= settings.settle.linear_speed && w.norm() <= settings.settle.angular_speed
                })
            });
        calm_steps = if calm { calm_steps + 1 } else { 0 };
        if calm_steps >= hold_steps {
            settled = true;
            break;
        }
    }
    observe(&world, &ids, &names, &mut snapshot_poses, observer);

    let objects = ids
        .iter()
        .enumerate()
        .map(|(i, id)| {
            let pose = world.object_pose(*id).unwrap_or(poses[i]);
            let bounds =
                world.object_bounds(*id).unwrap_or((pose * Point3::origin(), pose * Point3::origin()));
            let c = pose.translation.vector;
            let in_bin = c.x.abs() < bin.inner.x / 2.0 && c.y.abs() < bin.inner.y / 2.0 && c.z > 0.0;
            PlacedObject {
                name: names[i].clone(),
                kind: schedule[i],
                id: *id,
                pose,
                bounds,
                in_bin,
                spawn_time: spawn_times[i],
                speed: world.object_velocity(*id).map_or((0.0, 0.0), |(v, w)| (v.norm(), w.norm())),
            }
        })
        .collect();
    let shot = ray_cast_cloud(&world, &camera, &settings.camera.noise, seed)?;
    // Fixed colliders in insertion order: the ground slab, then the bin's five boxes.
    let labels = shot
        .hits
        .iter()
        .map(|h| match h {
            SurfaceId::Object(i) => SceneLabel::Object(*i),
            SurfaceId::Fixed(0) => SceneLabel::Ground,
            SurfaceId::Fixed(_) => SceneLabel::Bin,
        })
        .collect();
    let time = world.time();
    Ok(BinScene {
        world,
        kinds: kinds.iter().map(|k| k.name.clone()).collect(),
        objects,
        settled,
        time,
        camera,
        cloud: shot.cloud,
        labels,
    })
}

fn observe(
    world: &World,
    ids: &[ObjectId],
    names: &[String],
    poses: &mut Vec<Isometry3<f64>>,
    observer: Observer<'_>,
) {
    poses.clear();
    poses.extend(ids.iter().map(|id| world.object_pose(*id).unwrap_or_else(Isometry3::identity)));
    observer(&SimSnapshot {
        time: world.time(),
        step: world.steps(),
        link_names: &[],
        link_poses: &[],
        object_names: &names[..ids.len()],
        object_poses: poses,
        contacts: &[],
    });
}
