//! Finger splitting (thesis ch. 4): joint limits never left, fingertips on the surface, the
//! optimised quality never below its start and monotone over accepted steps, `J_q2c` against
//! finite differences, the tangent steps (4.4) and (4.8) against their constraints, hands other
//! than the Barrett, thread-count independence and bad parallel grasps.

use dexplan_geometry::robot::{HandConfig, HandModel};
use dexplan_geometry::shapes::{CylinderParams, ShapeSpec};
use dexplan_geometry::{KdTree, PointCloud};
use dexplan_grasp::Grasp;
use dexplan_grasp::grasp::ContactPatch;
use dexplan_grasp::splitting::context::Context;
use dexplan_grasp::splitting::cpo::tangent_direction;
use dexplan_grasp::splitting::ppo::tangent_step;
use dexplan_grasp::splitting::{ParallelGrasp, SplitOutcome, SplitSettings, Splitter, parallel_from_grasp};
use nalgebra::{DVector, Isometry3, Vector3};

fn can(n: usize) -> PointCloud {
    ShapeSpec::Cylinder(CylinderParams { radius: 0.034, height: 0.102, segments: 48 })
        .mesh()
        .unwrap()
        .sample_surface(n, 7)
        .unwrap()
}

fn big_can(n: usize) -> PointCloud {
    ShapeSpec::Cylinder(CylinderParams { radius: 0.05, height: 0.14, segments: 48 })
        .mesh()
        .unwrap()
        .sample_surface(n, 9)
        .unwrap()
}

/// Parallel grasps across the object's middle: opposite side points, approaching from the top
/// (even `k`) or from the side (odd `k`).
fn parallel_grasps(cloud: &PointCloud, count: usize) -> Vec<ParallelGrasp> {
    let tree = KdTree::from_cloud(cloud).unwrap();
    let centre = cloud.centroid().unwrap();
    (0..count)
        .map(|k| {
            let phi = 0.4 + k as f64 * 1.1;
            let dir = Vector3::new(phi.cos(), phi.sin(), 0.0);
            let lift = Vector3::z() * (0.01 * (k as f64 - 1.0));
            let far = |s: f64| tree.points()[tree.nearest(&(centre + lift + dir * s)).0];
            let (c1, c2) = (far(0.08), far(-0.08));
            let line = (c2 - c1).normalize();
            let side = (Vector3::z() - line * line.dot(&Vector3::z())).normalize();
            let approach = if k % 2 == 0 { -side } else { -line.cross(&Vector3::z()).normalize() };
            ParallelGrasp { c1, c2, approach }
        })
        .collect()
}

fn splitter(hand: &str, cloud: &PointCloud) -> Splitter {
    Splitter::new(&HandModel::builtin(hand).unwrap(), cloud, &SplitSettings::default()).unwrap()
}

fn check_outcomes(sp: &Splitter, out: &[SplitOutcome], on_surface: bool) {
    let (lo, hi) = sp.hand().limits();
    let tolerance = sp.supervoxels().voxel() / 2.0;
    for (k, o) in out.iter().enumerate() {
        let q = &o.grasp.config.q;
        assert!(
            (0..q.len()).all(|d| q[d] >= lo[d] && q[d] <= hi[d]),
            "grasp {k}: joints {q} outside the limits"
        );
        assert!(o.after.q >= o.before.q, "grasp {k}: Q fell from {} to {}", o.before.q, o.after.q);
        assert!(
            o.run.profile.windows(2).all(|w| w[1] > w[0]),
            "grasp {k}: profile not rising: {:?}",
            o.run.profile
        );
        // Fingertips on the surface: at their contacts, which are cloud points.
        assert!(
            !on_surface || o.grasp.fitting_error < tolerance,
            "grasp {k}: fingertips {} m from the contacts",
            o.grasp.fitting_error
        );
        for c in &o.run.state.c {
            let (_, d) = sp.object().nearest(c);
            assert!(d < 1e-12, "grasp {k}: a contact is not on the cloud");
        }
    }
}

#[test]
fn barrett_splitting_keeps_limits_stays_on_the_surface_and_never_loses_quality() {
    let cloud = can(4000);
    let sp = splitter("barrett-8dof", &cloud);
    let out: Vec<SplitOutcome> =
        sp.split_all(&parallel_grasps(&cloud, 6)).into_iter().map(Result::unwrap).collect();
    check_outcomes(&sp, &out, true);
    assert!(out.iter().all(|o| !o.grasp.collision), "a Barrett grasp penetrates the can");
    // Splitting does something: most grasps move and improve Q_o and the wrench-space metrics
    // (Fig. 4.9 on average).
    let moved = out.iter().filter(|o| o.run.cpo_iterations + o.run.ppo_iterations > 0).count();
    assert!(moved >= 3, "only {moved} of {} grasps moved", out.len());
    let mean = |f: &dyn Fn(&SplitOutcome) -> f64| out.iter().map(f).sum::<f64>() / out.len() as f64;
    assert!(mean(&|o| o.after.q - o.before.q) > 0.0);
    assert!(
        mean(&|o| o.after.epsilon) > mean(&|o| o.parallel.epsilon),
        "splitting should beat the two-contact grasp"
    );
    for o in &out {
        assert!(o.run.outer >= 1 && o.run.outer <= SplitSettings::default().max_outer);
        assert_eq!(o.run.profile.len(), 1 + o.run.cpo_iterations + o.run.ppo_iterations);
    }
}

#[test]
fn splitting_is_thread_count_independent() {
    let cloud = can(2000);
    let sp = splitter("barrett-8dof", &cloud);
    let grasps = parallel_grasps(&cloud, 4);
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| sp.split_all(&grasps)).into_iter().map(|r| r.unwrap().grasp).collect::<Vec<_>>()
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn fingertip_jacobian_matches_finite_differences() {
    let cloud = can(1500);
    let sp = splitter("barrett-8dof", &cloud);
    let start = sp.map(&parallel_grasps(&cloud, 1)[0]).unwrap();
    let mut tips = sp.hand().tips_buffers();
    sp.hand().tips(&start.config, &start.tip_points, &mut tips).unwrap();
    let jac = tips.jac.clone();
    let h = 1e-6;
    for d in 0..start.config.q.len() {
        let shifted = |delta: f64| {
            let mut q = start.config.q.clone();
            q[d] += delta;
            let mut t = sp.hand().tips_buffers();
            sp.hand()
                .fingertips(&HandConfig { palm: start.config.palm, q }, &start.tip_points, &mut t)
                .unwrap();
            t.f
        };
        let (plus, minus) = (shifted(h), shifted(-h));
        for i in 0..plus.len() {
            let fd = (plus[i] - minus[i]) / (2.0 * h);
            let col = jac.fixed_view::<3, 1>(3 * i, d).into_owned();
            assert!((fd - col).norm() < 1e-6, "dof {d} finger {i}: {fd} vs {col}");
        }
    }
}

#[test]
fn tangent_steps_satisfy_their_linearised_constraints_and_ascend() {
    let cloud = can(1500);
    let sp = splitter("barrett-8dof", &cloud);
    let start = sp.map(&parallel_grasps(&cloud, 1)[0]).unwrap();
    let s = SplitSettings { damping: 1e-13, ..SplitSettings::default() };
    let ctx = Context {
        hand: sp.hand(),
        tree: sp.object(),
        voxels: sp.supervoxels(),
        settings: &s,
        centre: cloud.centroid().unwrap(),
    };
    let mut tips = sp.hand().tips_buffers();
    sp.hand().tips(&start.config, &start.tip_points, &mut tips).unwrap();
    let nf = start.c.len();
    let nd = start.config.q.len();
    // CPO (4.3b-c): n_i . d_c,i = 0 and d_c = J d_q; an ascent direction of Q.
    let d0 = tangent_direction(&ctx, &start, &tips.jac);
    let (dc, dq) = (d0.rows(0, 3 * nf).into_owned(), d0.rows(3 * nf, nd).into_owned());
    let scale = d0.norm();
    assert!(scale > 0.0);
    for i in 0..nf {
        eprintln!("normal residual {}", start.n[i].dot(&dc.fixed_rows::<3>(3 * i)).abs() / scale);
        assert!(
            start.n[i].dot(&dc.fixed_rows::<3>(3 * i)).abs() < 1e-6 * scale,
            "finger {i} leaves the tangent plane"
        );
    }
    assert!((&dc - &tips.jac * &dq).norm() < 1e-6 * scale, "d_c != J d_q");
    let mut gc = vec![Vector3::zeros(); nf];
    sp.hand().objective().grad_c(&start.c, &mut gc);
    let mut gq = vec![0.0; nd];
    sp.hand().objective().grad_q(start.config.q.as_slice(), &mut gq);
    let slope: f64 = (0..nf).map(|i| gc[i].dot(&dc.fixed_rows::<3>(3 * i))).sum::<f64>()
        + (0..nd).map(|d| gq[d] * dq[d]).sum::<f64>();
    assert!(slope > 0.0, "CPO direction does not ascend: {slope}");
    // PPO (4.7b): G^T V = J qdot, and qdot ascends Q_h.
    let grad = DVector::from_vec(gq.clone());
    let (v, qdot) = tangent_step(&ctx, &start.c, &tips.jac, &grad).unwrap();
    let w = Vector3::new(v[3], v[4], v[5]);
    let lin = Vector3::new(v[0], v[1], v[2]);
    let jq = &tips.jac * &qdot;
    for i in 0..nf {
        let contact_velocity = lin + w.cross(&(start.c[i] - ctx.centre));
        let err = (contact_velocity - jq.fixed_rows::<3>(3 * i)).norm();
        assert!(err < 1e-6 * (1.0 + qdot.norm()), "finger {i}: G^T V - J qdot = {err}");
    }
    assert!(grad.dot(&qdot) > 0.0);
    assert!((qdot.norm() - s.sigma_ppo).abs() < 1e-9, "|qdot| = sigma_ppo");
}

#[test]
fn other_three_and_four_finger_hands_split_without_code_changes() {
    // The limits, the quality and the contacts hold for any hand; the fingertips reach the surface
    // where `Map` reaches it (the uncoupled Barrett's pads above; the coupled Barrett's distal
    // joints, these hands' rounded tips and the lone thumb do not always, see `splitting::map`).
    let cloud = big_can(3000);
    for hand in ["three-finger-9dof", "four-finger-12dof", "barrett-bh8-282"] {
        let sp = splitter(hand, &cloud);
        assert!(sp.groups().groups.iter().all(|g| !g.is_empty()), "{hand}: groups {:?}", sp.groups().groups);
        let out: Vec<SplitOutcome> =
            sp.split_all(&parallel_grasps(&cloud, 3)).into_iter().map(|r| r.unwrap()).collect();
        check_outcomes(&sp, &out, false);
    }
}

#[test]
fn bad_parallel_grasps_are_refused_with_the_grasp_named() {
    let gripper = HandModel::builtin("parallel-jaw").unwrap();
    let patch =
        |finger, p: [f64; 3]| ContactPatch { finger, points: vec![p; 3], normals: vec![[0.0, 0.0, 1.0]; 3] };
    let good = Grasp {
        config: HandConfig { palm: Isometry3::identity(), q: DVector::from_vec(vec![0.02]) },
        width: 0.04,
        fitting_error: 1e-4,
        collision: false,
        width_feasible: true,
        closed_at_limit: false,
        contacts: vec![patch(0, [0.0, 0.02, 0.05]), patch(1, [0.0, -0.02, 0.05])],
        iterations: 3,
        sample: None,
        quality: None,
        ranking: None,
    };
    let p = parallel_from_grasp(&good, &gripper, 0, "g.json").unwrap();
    assert!((p.approach - Vector3::z()).norm() < 1e-12 && (p.c1.y - 0.02).abs() < 1e-12);
    let other = Grasp { config: HandConfig { q: DVector::zeros(8), ..good.config.clone() }, ..good.clone() };
    let e = parallel_from_grasp(&other, &gripper, 4, "g.json").unwrap_err().to_string();
    assert!(e.contains("g.json") && e.contains("grasp 4") && e.contains("another hand"), "{e}");
    let one = Grasp { contacts: vec![patch(0, [0.0, 0.02, 0.05])], ..good.clone() };
    let e = parallel_from_grasp(&one, &gripper, 2, "g.json").unwrap_err().to_string();
    assert!(e.contains("grasp 2") && e.contains("finger 1"), "{e}");
    let along = Grasp { contacts: vec![patch(0, [0.0, 0.0, 0.02]), patch(1, [0.0, 0.0, 0.08])], ..good };
    let e = parallel_from_grasp(&along, &gripper, 1, "g.json").unwrap_err().to_string();
    assert!(e.contains("grasp 1") && e.contains("approach"), "{e}");
    // Splitting needs three fingers and normals.
    let cloud = can(500);
    let e = Splitter::new(&gripper, &cloud, &SplitSettings::default()).unwrap_err().to_string();
    assert!(e.contains("at least 3 fingers"), "{e}");
    let bare = cloud.clone().without_normals();
    let barrett = HandModel::builtin("barrett-8dof").unwrap();
    assert!(
        Splitter::new(&barrett, &bare, &SplitSettings::default())
            .unwrap_err()
            .to_string()
            .contains("normals")
    );
}
