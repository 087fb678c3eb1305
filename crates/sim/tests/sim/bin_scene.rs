//! Bin scenes (issue 6): objects come to rest inside the bin, the camera cloud lies on the
//! colliders its labels name, runs are bit-identical for a seed, bad settings are errors.

use std::sync::OnceLock;

use dexplan_geometry::camera::{DepthNoise, Intrinsics};
use dexplan_sim::bin_scene::{bin_object_from_mesh, default_object_specs};
use dexplan_sim::camera::surface_distance;
use dexplan_sim::{
    BinObject, BinScene, BinSceneSettings, DropMode, ObjectShape, SceneLabel, SimError, SurfaceId, bin_scene,
};
use nalgebra::{Point3, Vector3};

fn small_camera(settings: &mut BinSceneSettings, noise: DepthNoise) {
    settings.camera.intrinsics = Intrinsics::from_hfov(96, 72, 58f64.to_radians()).unwrap();
    settings.camera.noise = noise;
}

/// The default eight-object scene with a noise-free 96 x 72 camera, built once.
fn default_scene() -> &'static BinScene {
    static SCENE: OnceLock<BinScene> = OnceLock::new();
    SCENE.get_or_init(|| {
        let mut s = BinSceneSettings::default();
        small_camera(&mut s, DepthNoise::NONE);
        bin_scene(&s, 3).unwrap()
    })
}

#[test]
fn eight_default_objects_settle_inside_the_bin_without_tunnelling() {
    let scene = default_scene();
    let s = BinSceneSettings::default();
    assert!(scene.settled, "not settled after {} s", scene.time);
    assert!(scene.time < s.settle.max_time);
    assert_eq!(scene.objects.len(), 8);
    assert_eq!(scene.escaped(), 0);
    let (hx, hy) = (s.bin.inner.x / 2.0, s.bin.inner.y / 2.0);
    let tol = 2e-3;
    for o in &scene.objects {
        let (lo, hi) = o.bounds;
        assert!(o.in_bin, "{} ended at {:?}", o.name, o.pose.translation);
        assert!(lo.z > -tol, "{} below the bin floor: {}", o.name, lo.z);
        assert!(lo.x > -hx - tol && hi.x < hx + tol, "{} through an x wall: {lo:?} {hi:?}", o.name);
        assert!(lo.y > -hy - tol && hi.y < hy + tol, "{} through a y wall: {lo:?} {hi:?}", o.name);
        // At rest: the world reports (almost) no motion.
        let (v, w) = scene.world.object_velocity(o.id).unwrap();
        assert!(v.norm() < 0.01 && w.norm() < 0.2, "{} still moving: {v:?} {w:?}", o.name);
        // Dropped from above the wall top.
        assert!(o.spawn_time == 0.0);
    }
    let kinds: std::collections::BTreeSet<usize> = scene.objects.iter().map(|o| o.kind).collect();
    assert_eq!(kinds.len(), 8, "eight different default kinds");
}

fn surfaces(label: SceneLabel) -> Vec<SurfaceId> {
    match label {
        SceneLabel::Ground => vec![SurfaceId::Fixed(0)],
        SceneLabel::Bin => (1..=5).map(SurfaceId::Fixed).collect(),
        SceneLabel::Object(i) => vec![SurfaceId::Object(i)],
    }
}

fn distance_to(scene: &BinScene, label: SceneLabel, p: &Point3<f64>) -> f64 {
    surfaces(label)
        .into_iter()
        .filter_map(|s| surface_distance(&scene.world, s, p))
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn noise_free_cloud_points_lie_on_the_labelled_collider() {
    let scene = default_scene();
    assert_eq!(scene.cloud.len(), scene.labels.len());
    assert!(scene.cloud.len() > 96 * 72 / 2, "most pixels return: {}", scene.cloud.len());
    let mut seen = std::collections::BTreeSet::new();
    let (mut object_points, mut ambiguous) = (0, 0);
    for (p, l) in scene.cloud.points().iter().zip(&scene.labels) {
        let d = distance_to(scene, *l, p);
        assert!(d < 1e-6, "point {p:?} labelled {l:?} is {d} m from it");
        if let SceneLabel::Object(i) = l {
            // Another object within 0.1 mm happens only where two objects touch.
            object_points += 1;
            let other = (0..scene.objects.len()).filter(|j| j != i);
            if other.map(|j| distance_to(scene, SceneLabel::Object(j), p)).any(|dj| dj < 1e-4) {
                ambiguous += 1;
            }
        }
        seen.insert(l.code());
    }
    assert!(object_points > 100 && ambiguous * 50 <= object_points, "{ambiguous} of {object_points}");
    assert!(seen.contains(&SceneLabel::Bin.code()), "the bin is in view");
    assert!(seen.contains(&SceneLabel::Ground.code()), "the floor around the bin is in view");
    assert!(seen.iter().filter(|c| **c >= 2).count() >= 5, "most objects are seen: {seen:?}");
}

#[test]
fn normals_are_unit_and_face_the_camera() {
    let scene = default_scene();
    let eye: Point3<f64> = scene.camera.world_from_camera().translation.vector.into();
    for (p, n) in scene.cloud.points().iter().zip(scene.cloud.normals().unwrap()) {
        assert!((n.norm() - 1.0).abs() < 1e-9);
        assert!(n.dot(&(eye - p)) > 0.0);
    }
}

#[test]
fn same_seed_gives_bit_identical_scene_and_cloud_other_seed_differs() {
    let mut s = BinSceneSettings { count: 4, ..Default::default() };
    small_camera(&mut s, DepthNoise { sigma_base: 0.001, sigma_quadratic: 0.001 });
    let a = bin_scene(&s, 11).unwrap();
    let b = bin_scene(&s, 11).unwrap();
    let c = bin_scene(&s, 12).unwrap();
    assert_eq!(a.cloud.points(), b.cloud.points());
    assert_eq!(a.cloud.normals(), b.cloud.normals());
    assert_eq!(a.labels, b.labels);
    assert_eq!(a.time, b.time);
    for (x, y) in a.objects.iter().zip(&b.objects) {
        assert_eq!(x.pose, y.pose);
    }
    assert_ne!(a.objects[0].pose, c.objects[0].pose);
}

#[test]
fn sequential_drops_spawn_in_turn_and_settle() {
    let cube = ObjectShape::cuboid(Vector3::new(0.025, 0.025, 0.025)).unwrap();
    let ball = ObjectShape::ball(0.03).unwrap();
    let mut s = BinSceneSettings {
        objects: vec![
            BinObject { name: "cube".into(), shape: cube },
            BinObject { name: "ball".into(), shape: ball },
        ],
        count: 4,
        drop: DropMode::Sequential { interval: 0.25 },
        ..Default::default()
    };
    small_camera(&mut s, DepthNoise::NONE);
    let scene = bin_scene(&s, 5).unwrap();
    assert!(scene.settled);
    assert_eq!(scene.escaped(), 0);
    let names: Vec<&str> = scene.objects.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["cube_0", "ball_1", "cube_2", "ball_3"]);
    for (i, w) in scene.objects.windows(2).enumerate() {
        assert!(w[1].spawn_time >= w[0].spawn_time + 0.25 - 1e-9, "spawn {i}: {:?}", w);
    }
    // A ball at rest on the floor or on another object: its centre is at least its radius up.
    for o in scene.objects.iter().filter(|o| o.name.starts_with("ball")) {
        assert!(o.pose.translation.z > 0.03 - 2e-3, "{}", o.pose.translation.z);
    }
}

#[test]
fn a_mesh_kind_from_the_procedural_set_is_accepted() {
    let (name, spec) = default_object_specs().into_iter().find(|(n, _)| n == "mug").unwrap();
    let mug = bin_object_from_mesh(&name, &spec.mesh().unwrap()).unwrap();
    assert!(mug.shape.pieces() > 1, "the mug is concave: VHACD pieces");
    let mut s = BinSceneSettings { objects: vec![mug], count: 2, ..Default::default() };
    small_camera(&mut s, DepthNoise::NONE);
    let scene = bin_scene(&s, 2).unwrap();
    assert!(scene.settled && scene.escaped() == 0);
}

#[test]
fn bad_settings_are_errors_not_panics() {
    let cube = ObjectShape::cuboid(Vector3::new(0.02, 0.02, 0.02)).unwrap();
    let ok = BinSceneSettings {
        count: 1,
        objects: vec![BinObject { name: "cube".into(), shape: cube }],
        ..Default::default()
    };
    let err = |s: &BinSceneSettings| bin_scene(s, 1).unwrap_err();
    assert!(matches!(err(&BinSceneSettings { count: 0, ..ok.clone() }), SimError::Invalid(_)));
    let mut nan = ok.clone();
    nan.bin.inner.x = f64::NAN;
    assert!(matches!(err(&nan), SimError::Invalid(_)));
    let mut thin = ok.clone();
    thin.bin.wall = 0.0;
    assert!(matches!(err(&thin), SimError::Invalid(_)));
    let big = ObjectShape::cuboid(Vector3::new(0.2, 0.05, 0.05)).unwrap();
    let huge =
        BinSceneSettings { objects: vec![BinObject { name: "plank".into(), shape: big }], ..ok.clone() };
    match err(&huge) {
        SimError::Object { name, message } => {
            assert_eq!(name, "plank");
            assert!(message.contains("does not fit"), "{message}");
        }
        other => panic!("{other:?}"),
    }
    let mut noisy = ok.clone();
    noisy.camera.noise.sigma_base = -1.0;
    assert!(matches!(err(&noisy), SimError::Invalid(_)));
    let mut cap = ok.clone();
    cap.settle.max_time = f64::INFINITY;
    assert!(matches!(err(&cap), SimError::Invalid(_)));
    let seq = BinSceneSettings { drop: DropMode::Sequential { interval: f64::NAN }, ..ok.clone() };
    assert!(matches!(err(&seq), SimError::Invalid(_)));
    let mut eye = ok;
    eye.camera.eye = Some(Point3::new(0.0, 0.0, 0.03));
    eye.camera.target = Some(Point3::new(0.0, 0.0, 0.03));
    assert!(matches!(bin_scene(&eye, 1).unwrap_err(), SimError::Invalid(_)));
    // Looking straight down is fine (image up falls back to +x).
    let mut down = BinSceneSettings { count: 1, ..eye.clone() };
    down.camera.eye = Some(Point3::new(0.0, 0.0, 0.6));
    down.camera.target = Some(Point3::origin());
    down.camera.intrinsics = Intrinsics::from_hfov(16, 12, 0.5).unwrap();
    assert_eq!(bin_scene(&down, 1).unwrap().cloud.len(), 16 * 12);
}

#[test]
fn a_too_short_time_cap_reports_not_settled() {
    let mut s = BinSceneSettings { count: 3, ..Default::default() };
    s.settle.max_time = 0.05;
    small_camera(&mut s, DepthNoise::NONE);
    let scene = bin_scene(&s, 1).unwrap();
    assert!(!scene.settled);
    assert!((scene.time - 0.05).abs() < 1e-9);
    // Still falling above the bin at 50 ms: counted as in the footprint, above the floor.
    assert!(scene.objects.iter().all(|o| o.pose.translation.z > s.bin.inner.z));
}

/// Regression: an ellipsoid of the default set lying on its flat side kept spinning at about 1.3 rad/s
/// (point contacts have no torsional friction; angular damping 1/s did not stop it) and the six-object
/// scene of seed 2 never settled within 10 s.
#[test]
fn regression_rocking_ellipsoid_settles_with_damping() {
    let mut s = BinSceneSettings { count: 6, ..Default::default() };
    small_camera(&mut s, DepthNoise::NONE);
    let scene = bin_scene(&s, 2).unwrap();
    assert!(scene.settled, "{:?}", scene.objects.iter().map(|o| o.speed).collect::<Vec<_>>());
    assert_eq!(scene.escaped(), 0);
}
