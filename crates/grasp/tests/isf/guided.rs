//! Surface-guided orientations (pregrasp antipodal axes) and the exact
//! primitive collision model of the guided sampling (thesis ch. 2, Alg. 3).

use dexplan_geometry::robot::{HandConfig, HandModel};
use dexplan_geometry::shapes::{BoxParams, CylinderParams, ShapeSpec};
use dexplan_geometry::{KdTree, PointCloud};
use dexplan_grasp::Planner;
use dexplan_grasp::isf::{IsfHand, IsfObject, IsfSettings, IsfWorkspace, gripper_collision};
use nalgebra::{DVector, Isometry3, Point3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};

fn cylinder(r: f64, h: f64, n: usize) -> PointCloud {
    ShapeSpec::Cylinder(CylinderParams { radius: r, height: h, segments: 48 })
        .mesh()
        .unwrap()
        .sample_surface(n, 5)
        .unwrap()
}

fn box_cloud(x: f64, y: f64, z: f64, n: usize) -> PointCloud {
    ShapeSpec::Box(BoxParams { x, y, z }).mesh().unwrap().sample_surface(n, 3).unwrap()
}

/// The parallel-curved hand rolled by `angle` about the pad axis direction (palm x) through
/// the grasp centre (palm z = 0.04), centred on the origin, jaws closed until both
/// cylindrical pads are tangent to the faces y = +-half_gap.
fn rolled(angle: f64, half_gap: f64) -> HandConfig {
    let centre = Vector3::new(0.0, 0.0, 0.04);
    let rot = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), angle);
    let palm = Isometry3::from_parts((-(rot * centre)).into(), rot);
    // Pad axes at palm y = +-(q + 6 mm); rotated, their distance to the mid-plane is (q + 6 mm) cos(angle).
    let q = (half_gap + 0.006) / angle.cos() - 0.006;
    HandConfig { palm, q: DVector::from_element(1, q) }
}

#[test]
fn a_rolled_cylindrical_pad_collides_only_in_the_box_model() {
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let ih = IsfHand::new(&hand, &IsfSettings::default()).unwrap();
    let mut ws = IsfWorkspace::new(&ih);
    // A 2 cm slab (faces y = +-1 cm), wide enough that only the pads are near it.
    let obj = IsfObject::new(&box_cloud(0.03, 0.02, 0.02, 6000)).unwrap();
    let trees = [obj.tree()];
    for deg in [0.0f64, 20.0] {
        let cfg = rolled(deg.to_radians(), 0.01);
        assert_eq!(gripper_collision(&ih, &cfg, &trees, 1e-3, true, &mut ws).unwrap(), 0, "{deg} deg exact");
    }
    // Upright, the pads' bounding boxes are tangent too; rolled by 20 degrees their edges dig in.
    assert_eq!(gripper_collision(&ih, &rolled(0.0, 0.01), &trees, 1e-3, false, &mut ws).unwrap(), 0);
    let boxed =
        gripper_collision(&ih, &rolled(20f64.to_radians(), 0.01), &trees, 1e-3, false, &mut ws).unwrap();
    assert!(boxed > 0, "box model: {boxed}");
    // Pushed 2 mm into the faces, the exact pads collide as well.
    let deep = rolled(20f64.to_radians(), 0.008);
    assert!(gripper_collision(&ih, &deep, &trees, 1e-3, true, &mut ws).unwrap() > 0);
}

#[test]
fn exact_collisions_are_a_subset_of_box_collisions() {
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let ih = IsfHand::new(&hand, &IsfSettings::default()).unwrap();
    let mut ws = IsfWorkspace::new(&ih);
    let cloud = cylinder(0.01, 0.05, 2000);
    let tree = KdTree::new(cloud.points()).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    let (mut strict, mut some) = (0, 0);
    for _ in 0..300 {
        let t = Vector3::new(
            rng.random_range(-0.03..0.03),
            rng.random_range(-0.03..0.03),
            rng.random_range(-0.06..0.0),
        );
        let r = Vector3::new(
            rng.random_range(-3.0..3.0),
            rng.random_range(-3.0..3.0),
            rng.random_range(-3.0..3.0),
        );
        let cfg = HandConfig {
            palm: Isometry3::new(t, r),
            q: DVector::from_element(1, rng.random_range(0.005..0.015)),
        };
        let exact = gripper_collision(&ih, &cfg, &[&tree], 1e-3, true, &mut ws).unwrap();
        let boxed = gripper_collision(&ih, &cfg, &[&tree], 1e-3, false, &mut ws).unwrap();
        assert!(exact <= boxed, "exact {exact} > box {boxed}");
        strict += usize::from(exact < boxed);
        some += usize::from(exact > 0);
    }
    // The sample exercises both outcomes.
    assert!(strict > 0 && some > 0, "strict {strict}, colliding {some}");
}

#[test]
fn surface_guided_starts_put_the_jaws_on_an_antipodal_axis() {
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let cloud = cylinder(0.01, 0.06, 2000);
    let settings = IsfSettings { samples: 12, ..Default::default() };
    let planner = Planner::new(&hand, &cloud, None, &settings).unwrap();
    let all: Vec<_> = planner.pregrasps().iter().flatten().copied().collect();
    assert!(planner.pregrasps().iter().all(|v| !v.is_empty()), "every centre of a 2 cm cylinder has an axis");
    for g in &all {
        assert!((0.01..=0.03).contains(&g.width) && g.centre.coords.xy().norm() < 0.011);
    }
    let mut ws = IsfWorkspace::new(planner.hand());
    let q0 = planner.hand().q0();
    let centre = planner.hand().grasp_centre(q0, &mut ws).unwrap();
    let opening = planner.hand().opening_axis(q0, &mut ws).unwrap().unwrap();
    for i in [0, 5, 11] {
        let start = planner.trace_sample(i).unwrap().start;
        let axis = start.rotation * opening.into_inner();
        let at: Point3<f64> = start * centre;
        assert!(
            all.iter().any(|g| g.axis.dot(&axis).abs() > 1.0 - 1e-9 && (g.centre - at).norm() < 1e-9),
            "sample {i}: opening {axis} at {at} is on no antipodal axis"
        );
    }
    // The thesis' uniform orientations ignore the axes.
    let uniform =
        Planner::new(&hand, &cloud, None, &IsfSettings { surface_orientation: false, ..settings }).unwrap();
    assert!(uniform.pregrasps().iter().all(|v| v.is_empty()));
}

#[test]
fn surface_guidance_finds_more_valid_grasps_on_a_cylinder() {
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let cloud = cylinder(0.01, 0.06, 2000);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let valid = |s: IsfSettings| {
        let p = Planner::new(&hand, &cloud, None, &s).unwrap();
        pool.install(|| p.plan()).unwrap().stats.collision_free
    };
    // Rounds of K = 6 give every k-means centre the same share, so the
    // orientations alone make the difference (the sequential Alg. 3 saturates
    // this easy cylinder with either: 29 of 30).
    let base = IsfSettings { samples: 30, batch_size: 6, ..Default::default() };
    let thesis = valid(IsfSettings { surface_orientation: false, ..base });
    let ours = valid(base);
    assert!(ours > thesis, "surface-guided {ours} vs uniform {thesis}");
    assert!(ours >= 20, "{ours}/30");
    let sequential = valid(IsfSettings { batch_size: 1, ..base });
    assert!(sequential >= ours, "sequential {sequential} vs rounds of 6 {ours}");
}
