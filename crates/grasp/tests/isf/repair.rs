//! Repair of colliding ISF results (`isf::repair`, an extension of thesis
//! ch. 2 Alg. 2/3): exact box-model corrections on a box object whose
//! geometry makes the needed motion known.

use dexplan_geometry::robot::{HandConfig, HandModel};
use dexplan_geometry::{KdTree, PointCloud};
use dexplan_grasp::isf::{IsfHand, IsfSettings, IsfWorkspace, gripper_collision, repair_collision};
use nalgebra::{DVector, Isometry3, Point3, Translation3, Vector3};

const TOL: f64 = 0.001;

/// Points (with outward normals) on the faces of the box `[lo, hi]`, 1 mm grid.
fn box_cloud(lo: Vector3<f64>, hi: Vector3<f64>) -> PointCloud {
    let (mut pts, mut nrm) = (Vec::new(), Vec::new());
    let step = 0.001;
    for axis in 0..3 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let nu = ((hi[u] - lo[u]) / step).round() as usize;
        let nv = ((hi[v] - lo[v]) / step).round() as usize;
        for (side, value) in [(-1.0, lo[axis]), (1.0, hi[axis])] {
            for i in 0..=nu {
                for j in 0..=nv {
                    let mut p = Vector3::zeros();
                    p[axis] = value;
                    p[u] = lo[u] + i as f64 * step;
                    p[v] = lo[v] + j as f64 * step;
                    let mut n = Vector3::zeros();
                    n[axis] = side;
                    pts.push(Point3::from(p));
                    nrm.push(n);
                }
            }
        }
    }
    PointCloud::with_normals(pts, nrm).unwrap()
}

struct Setup {
    hand: IsfHand,
    ws: IsfWorkspace,
    /// Height of the grasp centre above the palm (palm frame z).
    zc: f64,
}

fn setup() -> Setup {
    let model = HandModel::builtin("parallel-curved").unwrap();
    let hand = IsfHand::new(&model, &IsfSettings::default()).unwrap();
    let mut ws = IsfWorkspace::new(&hand);
    let zc = hand.grasp_centre(0.01, &mut ws).unwrap().z;
    Setup { hand, ws, zc }
}

fn config(palm: Isometry3<f64>, q: f64) -> HandConfig {
    HandConfig { palm, q: DVector::from_element(1, q) }
}

/// Mean contact point of finger `f` at `c`.
fn finger_centre(s: &mut Setup, c: &HandConfig, f: usize) -> Point3<f64> {
    let mut pts = Vec::new();
    s.hand.contact_points_at(c, &mut s.ws, &mut pts).unwrap();
    let on: Vec<_> =
        pts.iter().zip(s.hand.point_fingers()).filter(|(_, g)| **g == f).map(|(p, _)| p.coords).collect();
    Point3::from(on.iter().sum::<Vector3<f64>>() / on.len() as f64)
}

fn collisions(s: &mut Setup, c: &HandConfig, tree: &KdTree) -> usize {
    gripper_collision(&s.hand, c, &[tree], TOL, false, &mut s.ws).unwrap()
}

#[test]
fn a_pad_pushed_into_a_face_moves_out_alone_by_its_depth() {
    let mut s = setup();
    // A 2 cm wide block (faces y = +-1 cm) around the pads; the jaws at 2 cm
    // but the palm shifted by 1.5 mm along +y: the right pad (at -y) sinks in.
    let cloud = box_cloud(Vector3::new(-0.01, -0.01, s.zc - 0.01), Vector3::new(0.01, 0.01, s.zc + 0.01));
    let tree = KdTree::from_cloud(&cloud).unwrap();
    let start = config(Translation3::new(0.0, 0.0015, 0.0).into(), 0.01);
    assert!(collisions(&mut s, &start, &tree) > 0);
    // Palm-only repair (the default) leaves finger collisions alone.
    assert!(repair_collision(&s.hand, &start, &[&tree], TOL, 0.003, false, &mut s.ws).unwrap().is_none());
    let fixed = repair_collision(&s.hand, &start, &[&tree], TOL, 0.003, true, &mut s.ws)
        .unwrap()
        .expect("repairable");
    assert_eq!(collisions(&mut s, &fixed, &tree), 0);
    // The left finger stays, the right one moved out along -y by the depth
    // beyond the tolerance (0.5 mm), not more than the clearance on top.
    let (l0, l1) = (finger_centre(&mut s, &start, 0), finger_centre(&mut s, &fixed, 0));
    let (r0, r1) = (finger_centre(&mut s, &start, 1), finger_centre(&mut s, &fixed, 1));
    assert!((l1 - l0).norm() < 1e-9, "left moved {:?}", l1 - l0);
    let moved = r1 - r0;
    assert!(moved.y < 0.0 && moved.x.abs() < 1e-9 && moved.z.abs() < 1e-9, "{moved:?}");
    assert!((-moved.y - 0.0005).abs() < 1e-4, "moved {}", -moved.y);
    // The palm never retreated.
    assert!((fixed.palm.translation.vector.z).abs() < 1e-12);
}

#[test]
fn a_palm_inside_the_object_retreats_along_the_approach_axis() {
    let mut s = setup();
    // The block reaches 2 mm below the palm face (z = 0): retreat by ~1 mm (beyond the tolerance).
    let cloud = box_cloud(Vector3::new(-0.01, -0.01, -0.002), Vector3::new(0.01, 0.01, s.zc + 0.01));
    let tree = KdTree::from_cloud(&cloud).unwrap();
    let start = config(Isometry3::identity(), 0.01);
    assert!(collisions(&mut s, &start, &tree) > 0);
    let fixed = repair_collision(&s.hand, &start, &[&tree], TOL, 0.003, false, &mut s.ws)
        .unwrap()
        .expect("repairable");
    assert_eq!(collisions(&mut s, &fixed, &tree), 0);
    let t = fixed.palm.translation.vector;
    assert!(t.x.abs() < 1e-12 && t.y.abs() < 1e-12, "{t:?}");
    assert!((-t.z - 0.001).abs() < 1e-4, "retreat {}", -t.z);
    assert!((fixed.q[0] - 0.01).abs() < 1e-12);
}

#[test]
fn collisions_beyond_the_budget_and_free_poses_are_left_alone() {
    let mut s = setup();
    let cloud = box_cloud(Vector3::new(-0.01, -0.01, -0.006), Vector3::new(0.01, 0.01, s.zc + 0.01));
    let tree = KdTree::from_cloud(&cloud).unwrap();
    // 5 mm deep in the palm, 3 mm allowed.
    let deep = config(Isometry3::identity(), 0.01);
    assert!(repair_collision(&s.hand, &deep, &[&tree], TOL, 0.003, true, &mut s.ws).unwrap().is_none());
    // The same pose 6 mm further back is free: nothing to repair.
    let free = config(Translation3::new(0.0, 0.0, -0.006).into(), 0.01);
    assert_eq!(collisions(&mut s, &free, &tree), 0);
    assert!(repair_collision(&s.hand, &free, &[&tree], TOL, 0.003, true, &mut s.ws).unwrap().is_none());
}

#[test]
fn repair_keeps_every_sample_and_only_turns_colliding_ones_valid() {
    use dexplan_geometry::shapes::{CylinderParams, ShapeSpec};
    use dexplan_grasp::Planner;
    // A 2 cm cylinder: starts near its ends put the palm on a cap.
    let cloud = ShapeSpec::Cylinder(CylinderParams { radius: 0.01, height: 0.06, segments: 48 })
        .mesh()
        .unwrap()
        .sample_surface(2000, 5)
        .unwrap();
    let model = HandModel::builtin("parallel-curved").unwrap();
    let planner = |repair: f64| {
        let settings = IsfSettings { samples: 24, repair_distance: repair, ..Default::default() };
        Planner::new(&model, &cloud, None, &settings).unwrap()
    };
    let plan = |repair: f64| {
        let mut g = planner(repair).plan().unwrap().grasps;
        g.sort_by_key(|g| g.sample);
        g
    };
    let (off, on) = (plan(0.0), plan(0.01));
    let repairing = planner(0.01);
    assert_eq!(off.len(), on.len());
    let mut repaired = 0;
    for (a, b) in off.iter().zip(&on) {
        assert_eq!(a.sample, b.sample);
        if a != b {
            assert!(a.collision && b.is_valid(), "sample {:?} changed without being repaired", a.sample);
            // Palm-only repair: the orientation stays, the palm moved back along its approach
            // axis, the jaw at most opened (to touching contact, `close_to_contact`).
            assert!(b.config.q[0] >= a.config.q[0]);
            assert!(a.config.palm.rotation.angle_to(&b.config.palm.rotation) < 1e-12);
            let moved = b.config.palm.translation.vector - a.config.palm.translation.vector;
            let approach = a.config.palm.rotation * model.approach_axis().into_inner();
            assert!(moved.cross(&approach).norm() < 1e-9, "{moved:?}");
            assert!((-0.01..0.0).contains(&moved.dot(&approach)), "{moved:?}");
            // The replayed trace ends at the repaired grasp (the MCAP log's check).
            let trace = repairing.trace_sample(b.sample.unwrap()).unwrap();
            assert_eq!(trace.fit.as_ref().map(|f| &f.config), Some(&b.config));
            repaired += 1;
        }
    }
    let valid = |g: &[dexplan_grasp::Grasp]| g.iter().filter(|g| g.is_valid()).count();
    assert_eq!(valid(&on), valid(&off) + repaired);
    assert!(repaired > 0, "no sample needed a repair");
}
