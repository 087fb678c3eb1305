//! MDISF (thesis ch. 6): Jacobians against finite differences, descent of the IPFO steps,
//! penetration and joint limits of the planned grasps, a 16-joint URDF hand written here, and
//! determinism across thread counts.

use dexplan_geometry::PointCloud;
use dexplan_geometry::robot::{HandConfig, HandModel};
use dexplan_geometry::shapes::benchmark_objects;
use dexplan_grasp::mdisf::fit::{FitContext, FitWorkspace};
use dexplan_grasp::mdisf::ipfo::{IpfoParams, IpfoScratch, finger_step, ipfo, objective, palm_step};
use dexplan_grasp::mdisf::rows::RowScratch;
use dexplan_grasp::mdisf::{GraspMode, MdisfPlanner, MdisfSettings};
use dexplan_grasp::precision::Ground;
use dexplan_grasp::precision::ppo_jpo::apply_palm_step;
use dexplan_grasp::precision::solve::ppo_step;
use nalgebra::{DMatrix, DVector, Isometry3, Point3, Vector3, Vector6};

fn object(name: &str, points: usize) -> PointCloud {
    let (_, spec) = benchmark_objects().into_iter().find(|(n, _)| n == name).expect("benchmark object");
    let cloud = spec.mesh().unwrap().sample_surface(points, 1).unwrap();
    let lowest = cloud.points().iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    cloud.transformed(&Isometry3::translation(0.0, 0.0, -lowest))
}

fn ground() -> Ground {
    Ground { point: Point3::origin(), normal: Vector3::z_axis() }
}

fn planner(hand: &str, obj: &str, s: &MdisfSettings) -> MdisfPlanner {
    let hand = HandModel::load(hand).unwrap();
    MdisfPlanner::new(&hand, &object(obj, 1500), None, Some(ground()), s).unwrap()
}

/// A start that has correspondences, collisions and ground contacts: sample `index`'s start moved
/// a few IPFO calls in, linearised at level 0.
fn linearised(p: &MdisfPlanner, index: u64, w: f64) -> (HandConfig, FitWorkspace) {
    let ctx =
        FitContext { hand: p.hand(), scene: p.scene(), pivot: p.object_centre(), settings: p.settings() };
    let config = p.start_config(index, index as usize % p.centres().len()).unwrap();
    let mut ws = FitWorkspace::new(p.hand());
    ctx.linearise(&config, 0, w, &mut ws).unwrap();
    (config, ws)
}

fn residuals(p: &MdisfPlanner, ws: &FitWorkspace, c: &HandConfig) -> DVector<f64> {
    let mut poses = vec![Isometry3::identity(); p.hand().hand().robot().num_links()];
    p.hand().hand().link_poses(c, &mut poses).unwrap();
    let mut r = DVector::zeros(0);
    ws.system().residuals(p.hand(), &poses, c.q.as_slice(), &mut r);
    r
}

#[test]
fn palm_and_finger_jacobians_match_finite_differences() {
    let s = MdisfSettings { palm_regulation: 1.0, volume_regulation: 1.0, ..Default::default() };
    for hand in ["barrett-bh8-282", "four-finger-12dof"] {
        let p = planner(hand, "mug", &s);
        for index in 0..3 {
            let (config, ws) = linearised(&p, index, 2.0);
            let sys = ws.system();
            assert!(!sys.fit.is_empty(), "{hand}: a start with correspondences");
            let mut poses = vec![Isometry3::identity(); p.hand().hand().robot().num_links()];
            p.hand().hand().link_poses(&config, &mut poses).unwrap();
            let mut scratch = RowScratch::new(config.q.len());
            let (mut a, mut c, mut r0) = (DMatrix::zeros(0, 6), DMatrix::zeros(0, 0), DVector::zeros(0));
            sys.palm_rows(p.hand(), &config, &poses, &mut scratch, &mut a, &mut r0);
            sys.finger_rows(p.hand(), &config, &poses, &mut scratch, &mut c, &mut r0).unwrap();
            let h = 1e-6;
            for k in 0..6 {
                let mut x = Vector6::zeros();
                x[k] = h;
                let plus = HandConfig {
                    palm: apply_palm_step(&config.palm, &x, &p.object_centre()),
                    ..config.clone()
                };
                x[k] = -h;
                let minus = HandConfig {
                    palm: apply_palm_step(&config.palm, &x, &p.object_centre()),
                    ..config.clone()
                };
                let fd = (residuals(&p, &ws, &plus) - residuals(&p, &ws, &minus)) / (2.0 * h);
                let err = (&fd - a.column(k)).amax();
                assert!(err < 1e-5 * (1.0 + fd.amax()), "{hand} palm column {k}: error {err:e}");
            }
            for d in 0..config.q.len() {
                let mut plus = config.clone();
                plus.q[d] += h;
                let mut minus = config.clone();
                minus.q[d] -= h;
                let fd = (residuals(&p, &ws, &plus) - residuals(&p, &ws, &minus)) / (2.0 * h);
                let err = (&fd - c.column(d)).amax();
                assert!(err < 1e-5 * (1.0 + fd.amax()), "{hand} DOF {d}: error {err:e}");
            }
        }
    }
}

#[test]
fn palm_and_finger_steps_decrease_the_objective() {
    // Property over starts, objects, hands and modes: from any configuration, the finger step (6.10)
    // never increases the objective of its linearisation, and the palm step (6.8) within its trust
    // region decreases it unless it is already stationary.
    let params = IpfoParams {
        t_max: 1,
        delta: 0.0,
        finger_iterations: 20,
        damping: 1e-6,
        max_rotation: 0.02,
        max_translation: 0.002,
    };
    let mut checked = 0;
    for (hand, obj, mode) in [
        ("barrett-bh8-282", "soup_can", GraspMode::Power),
        ("barrett-bh8-282", "mug", GraspMode::Precision),
        ("three-finger-9dof", "bottle", GraspMode::Power),
        ("four-finger-12dof", "tennis_ball", GraspMode::Precision),
    ] {
        let s = MdisfSettings { mode, volume_regulation: 0.5, ..Default::default() };
        let p = planner(hand, obj, &s);
        let mut scratch = IpfoScratch::new(p.hand());
        for index in 0..6 {
            let (config, ws) = linearised(&p, index, 1.0);
            let sys = ws.system();
            let e0 = objective(p.hand(), sys, &config, &mut scratch).unwrap();
            let dq = finger_step(p.hand(), sys, &config, &params, &mut scratch).unwrap();
            let (lo, hi) = p.hand().points().limits();
            let mut moved = config.clone();
            moved.q += dq;
            for d in 0..moved.q.len() {
                assert!(
                    moved.q[d] >= lo[d] - 1e-12 && moved.q[d] <= hi[d] + 1e-12,
                    "{hand}: DOF {d} left its box"
                );
            }
            let e1 = objective(p.hand(), sys, &moved, &mut scratch).unwrap();
            // Linearisation error is second order in dq; the steps here are small.
            assert!(
                e1 <= e0 * (1.0 + 1e-6) + 1e-12,
                "{hand} {obj} sample {index}: finger step {e0:e} -> {e1:e}"
            );
            // The palm step (6.8) is a descent direction: a short step along it lowers the objective.
            let mut poses = vec![Isometry3::identity(); p.hand().hand().robot().num_links()];
            p.hand().hand().link_poses(&config, &mut poses).unwrap();
            let (mut a, mut r0) = (DMatrix::zeros(0, 6), DVector::zeros(0));
            sys.palm_rows(p.hand(), &config, &poses, &mut RowScratch::new(config.q.len()), &mut a, &mut r0);
            let x = ppo_step(&a, &r0, 1e-6);
            let palm = apply_palm_step(&config.palm, &(x * 1e-3), &p.object_centre());
            let e2 = objective(p.hand(), sys, &HandConfig { palm, ..config.clone() }, &mut scratch).unwrap();
            assert!(
                e2 < e0 || x.norm() < 1e-9,
                "{hand} {obj} sample {index}: palm direction {e0:e} -> {e2:e}"
            );
            // A full IPFO call (Alg. 8) never ends above its start.
            let mut run = config.clone();
            let out =
                ipfo(p.hand(), sys, &mut run, &IpfoParams { t_max: 20, delta: 1e-9, ..params }, &mut scratch)
                    .unwrap();
            assert!(
                out.error <= out.start,
                "{hand} {obj} sample {index}: IPFO {} -> {}",
                out.start,
                out.error
            );
            let _ = palm_step(p.hand(), sys, &config, &params, &mut scratch).unwrap();
            checked += 1;
        }
    }
    assert_eq!(checked, 24);
}

/// Penetration of every grasp the planner reports collision-free stays within the stated
/// tolerance (`collision_tolerance`, 1 mm: object points inside a link box, hand points and box
/// corners below the ground), and every grasp's joints lie within their limits.
fn check_plan(p: &MdisfPlanner, what: &str) -> usize {
    let plan = p.plan().unwrap();
    let points = p.hand().points();
    let (lo, hi) = points.limits();
    let mut posed = points.buffers();
    let mut free = 0;
    for g in &plan.grasps {
        for d in 0..g.config.q.len() {
            assert!(
                g.config.q[d] >= lo[d] && g.config.q[d] <= hi[d],
                "{what}: DOF {d} = {} outside its limits",
                g.config.q[d]
            );
        }
        points.pose(&g.config, &mut posed).unwrap();
        let depth = p.scene().penetration(&posed);
        if !g.collision {
            free += 1;
            assert!(depth <= p.settings().collision_tolerance, "{what}: collision-free grasp {depth} m deep");
        }
        assert!(g.fitting_error.is_finite());
    }
    free
}

#[test]
fn collision_free_grasps_do_not_penetrate_and_respect_joint_limits() {
    let mut free = 0;
    for (hand, obj, mode) in [
        ("barrett-bh8-282", "soup_can", GraspMode::Power),
        ("barrett-bh8-282", "screwdriver", GraspMode::Precision),
        ("barrett-8dof", "mug", GraspMode::Power),
        ("three-finger-9dof", "bottle", GraspMode::Precision),
        ("four-finger-12dof", "tennis_ball", GraspMode::Power),
    ] {
        let s = MdisfSettings { mode, ..Default::default() };
        free += check_plan(&planner(hand, obj, &s), &format!("{hand} on {obj}"));
    }
    assert!(free > 0, "no collision-free grasp at all");
}

/// A four-finger hand with 16 joints that is not built in (abduction + three flexion joints per
/// finger, box links), written here as URDF with a sidecar, plans end to end.
#[test]
fn a_sixteen_joint_urdf_hand_plans_end_to_end() {
    let dir = std::env::temp_dir().join(format!("dexplan-mdisf-16dof-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut urdf = String::from(
        r#"<?xml version="1.0"?><robot name="test-16dof"><link name="palm"><collision><origin xyz="0 0 -0.01"/><geometry><box size="0.09 0.09 0.02"/></geometry></collision></link>"#,
    );
    let bases = [
        (0.035, 0.02, 0.0),
        (0.035, -0.02, 0.0),
        (-0.035, 0.02, std::f64::consts::PI),
        (-0.035, -0.02, std::f64::consts::PI),
    ];
    let mut toml = String::from("palm = \"palm\"\napproach = [0.0, 0.0, 1.0]\n");
    for (f, (x, y, yaw)) in bases.iter().enumerate() {
        let n = f + 1;
        urdf += &format!(
            r#"<link name="f{n}_base"/><joint name="f{n}_abd" type="revolute"><parent link="palm"/><child link="f{n}_base"/><origin xyz="{x} {y} 0" rpy="0 0 {yaw}"/><axis xyz="0 0 1"/><limit lower="-0.3" upper="0.3" effort="1" velocity="1"/></joint>"#
        );
        let mut parent = format!("f{n}_base");
        for (k, len) in [(1, 0.045), (2, 0.035), (3, 0.03)] {
            let link = format!("f{n}_l{k}");
            let origin = if k == 1 { 0.0 } else { [0.0, 0.045, 0.035][k - 1] };
            urdf += &format!(
                r#"<link name="{link}"><collision><origin xyz="0 0 {h}"/><geometry><box size="0.016 0.016 {len}"/></geometry></collision></link><joint name="f{n}_j{k}" type="revolute"><parent link="{parent}"/><child link="{link}"/><origin xyz="0 0 {origin}"/><axis xyz="0 -1 0"/><limit lower="-0.2" upper="1.6" effort="1" velocity="1"/></joint>"#,
                h = len / 2.0
            );
            parent = link;
        }
        toml += &format!("[[finger]]\nname = \"f{n}\"\ntip = \"f{n}_l3\"\n");
    }
    urdf += "</robot>";
    std::fs::write(dir.join("test-16dof.urdf"), urdf).unwrap();
    std::fs::write(dir.join("test-16dof.toml"), toml).unwrap();
    let path = dir.join("test-16dof.urdf");
    let hand = HandModel::load(path.to_str().unwrap()).unwrap();
    assert_eq!((hand.num_dofs(), hand.fingers().len()), (16, 4));
    let p =
        MdisfPlanner::new(&hand, &object("soup_can", 1500), None, Some(ground()), &MdisfSettings::default())
            .unwrap();
    assert_eq!(p.hand().spread().iter().filter(|&&s| s).count(), 4, "the abduction joints spread");
    check_plan(&p, "16-DOF hand");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn plans_are_the_same_at_one_and_two_threads() {
    let s = MdisfSettings { mode: GraspMode::Precision, ..Default::default() };
    let p = planner("barrett-bh8-282", "mug", &s);
    let at = |n: usize| {
        rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap().install(|| p.plan().unwrap())
    };
    let (one, two) = (at(1), at(2));
    assert_eq!(one.grasps.len(), two.grasps.len());
    for (a, b) in one.grasps.iter().zip(&two.grasps) {
        assert_eq!(
            (a.config.palm, &a.config.q, a.collision, a.fitting_error),
            (b.config.palm, &b.config.q, b.collision, b.fitting_error)
        );
    }
}
