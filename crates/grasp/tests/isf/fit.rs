//! ISF / IPFO on objects whose ideal grasp is known.

use dexplan_geometry::PointCloud;
use dexplan_geometry::robot::{HandConfig, HandModel};
use dexplan_geometry::shapes::{BoxParams, ShapeSpec};
use dexplan_grasp::isf::{IsfHand, IsfObject, IsfSettings, IsfWorkspace, gripper_collision, isf};
use nalgebra::{DVector, Isometry3, Vector3};

fn box_cloud(x: f64, y: f64, z: f64, n: usize) -> PointCloud {
    ShapeSpec::Box(BoxParams { x, y, z }).mesh().unwrap().sample_surface(n, 3).unwrap()
}

/// Palm below the box (approach +z), jaws along y, pads around z = 0.
fn ideal_palm() -> Isometry3<f64> {
    Isometry3::translation(0.0, 0.0, -0.04)
}

fn perturbed(k: usize) -> Isometry3<f64> {
    let s = [1.0, -1.0, 0.5, -0.7][k % 4];
    Isometry3::new(Vector3::new(0.002 * s, -0.003 * s, 0.002), Vector3::new(0.08 * s, -0.06, 0.1 * s))
        * ideal_palm()
}

#[test]
fn parallel_jaw_recovers_a_box_grasp_from_perturbed_starts() {
    let hand = HandModel::builtin("parallel-jaw").unwrap();
    let settings = IsfSettings { initial_q: Some(0.025), ..Default::default() };
    let ih = IsfHand::new(&hand, &settings).unwrap();
    let obj = IsfObject::new(&box_cloud(0.03, 0.04, 0.06, 4000)).unwrap();
    let mut ws = IsfWorkspace::new(&ih);
    // ISF is a local method: require most perturbed starts to reach the ideal
    // grasp (start 1 of these falls into a local optimum at 5.7 mm).
    let mut good = 0;
    for k in 0..4 {
        let fit = isf(&ih, &obj, &perturbed(k), &settings, &mut ws).unwrap();
        let w = ih.width(fit.config.q[0], &mut ws).unwrap();
        if fit.error < 1e-3 && (w - 0.04).abs() < 1e-3 {
            assert!(fit.error < fit.initial_error);
            good += 1;
        }
    }
    assert!(good >= 3, "{good} of 4 starts converged");
}

#[test]
fn parallel_curved_recovers_a_2cm_box_grasp() {
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let settings = IsfSettings { initial_q: Some(0.014), ..Default::default() };
    let ih = IsfHand::new(&hand, &settings).unwrap();
    let obj = IsfObject::new(&box_cloud(0.03, 0.02, 0.04, 4000)).unwrap();
    let mut ws = IsfWorkspace::new(&ih);
    for k in 0..4 {
        let fit = isf(&ih, &obj, &perturbed(k), &settings, &mut ws).unwrap();
        let w = ih.width(fit.config.q[0], &mut ws).unwrap();
        assert!((w - 0.02).abs() < 1e-3, "start {k}: width {w}");
        // A convex 6 mm pad on a flat face: the 120-degree contact arc is on
        // average r (1 - sin(60)/(pi/3)) = 1.04 mm off the plane.
        assert!(fit.error < 1.5e-3, "start {k}: error {}", fit.error);
        assert_eq!(gripper_collision(&ih, &fit.config, &[obj.tree()], 1e-3, true, &mut ws).unwrap(), 0);
    }
}

/// Two parallel planes `y = +-h` (normals pointing away from the gap's centre,
/// as on an object filling it) spanning x, z in [-2, 2] cm.
fn slab(h: f64) -> PointCloud {
    let (mut p, mut n) = (Vec::new(), Vec::new());
    for s in [-1.0, 1.0] {
        for i in 0..41 {
            for j in 0..41 {
                p.push(nalgebra::Point3::new(-0.02 + 0.001 * i as f64, s * h, -0.02 + 0.001 * j as f64));
                n.push(Vector3::new(0.0, s, 0.0));
            }
        }
    }
    PointCloud::with_normals(p, n).unwrap()
}

#[test]
fn width_limits_are_respected() {
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let settings = IsfSettings { max_correspondence_distance: 0.015, ..Default::default() };
    let ih = IsfHand::new(&hand, &settings).unwrap();
    let mut ws = IsfWorkspace::new(&ih);
    // Faces 4 cm apart (beyond the 3 cm opening) and 6 mm apart (below 1 cm):
    // the DOF ends at its limits, never beyond.
    for (h, lim) in [(0.02, 0.015), (0.003, 0.005)] {
        let obj = IsfObject::new(&slab(h)).unwrap();
        let fit = isf(&ih, &obj, &ideal_palm(), &settings, &mut ws).unwrap();
        let q = fit.config.q[0];
        assert!((q - lim).abs() < 1e-9, "gap {h}: q {q}");
    }
}

#[test]
fn penetrating_grasp_is_flagged() {
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let ih = IsfHand::new(&hand, &IsfSettings::default()).unwrap();
    let mut ws = IsfWorkspace::new(&ih);
    let obj = IsfObject::new(&box_cloud(0.03, 0.02, 0.04, 3000)).unwrap();
    let trees = [obj.tree()];
    let ok = HandConfig { palm: ideal_palm(), q: DVector::from_element(1, 0.01) };
    assert_eq!(gripper_collision(&ih, &ok, &trees, 1e-3, true, &mut ws).unwrap(), 0);
    // Palm pushed up into the box.
    let deep =
        HandConfig { palm: Isometry3::translation(0.0, 0.0, -0.01), q: DVector::from_element(1, 0.01) };
    assert!(gripper_collision(&ih, &deep, &trees, 1e-3, true, &mut ws).unwrap() > 0);
    // Jaws closed through the faces (width 1 cm on a 2 cm box).
    let closed = HandConfig { palm: ideal_palm(), q: DVector::from_element(1, 0.005) };
    assert!(gripper_collision(&ih, &closed, &trees, 1e-3, true, &mut ws).unwrap() > 0);
}

#[test]
fn grasp_through_the_table_is_flagged() {
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let ih = IsfHand::new(&hand, &IsfSettings::default()).unwrap();
    let mut ws = IsfWorkspace::new(&ih);
    let obj = IsfObject::new(&box_cloud(0.03, 0.02, 0.04, 2000)).unwrap();
    // Table top at z = -0.03 (the box stands 1 cm into it; only the gripper matters here).
    let table: Vec<_> = (0..61 * 61)
        .map(|i| {
            nalgebra::Point3::new(-0.06 + 0.002 * (i % 61) as f64, -0.06 + 0.002 * (i / 61) as f64, -0.03)
        })
        .collect();
    let table = dexplan_geometry::KdTree::new(&table).unwrap();
    // The ideal bottom-up grasp puts the palm (z in [-0.09, -0.04]) through the table.
    let cfg = HandConfig { palm: ideal_palm(), q: DVector::from_element(1, 0.01) };
    assert_eq!(gripper_collision(&ih, &cfg, &[obj.tree()], 1e-3, true, &mut ws).unwrap(), 0);
    assert!(gripper_collision(&ih, &cfg, &[obj.tree(), &table], 1e-3, true, &mut ws).unwrap() > 0);
    // Approaching from the side (approach axis -x, palm beside the box) stays clear of the table.
    let side =
        Isometry3::new(Vector3::new(0.055, 0.0, 0.0), Vector3::new(0.0, -std::f64::consts::FRAC_PI_2, 0.0));
    let cfg = HandConfig { palm: side, q: DVector::from_element(1, 0.01) };
    assert_eq!(gripper_collision(&ih, &cfg, &[obj.tree(), &table], 1e-3, true, &mut ws).unwrap(), 0);
}
