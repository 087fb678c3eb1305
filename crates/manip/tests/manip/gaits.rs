//! Finger-gait planner parts (thesis ch. 9): the dense LP against clarabel on random
//! instances, the gait LP (9.6) in its constraints, and the force-closure guard of the
//! free-finger selection.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
    ZeroConeT,
};
use dexplan_grasp::quality::{Contact, WrenchSettings, is_force_closure_lp};
use dexplan_manip::gaits::lp::{DenseLp, LpStatus};
use dexplan_manip::gaits::quality::{
    FingerState, QualitySettings, remaining_force_closure, select_free_finger,
};
use dexplan_manip::gaits::velocity::{PlannerInput, PlannerSettings, VelocityPlanner};
use nalgebra::{DMatrix, DVector, Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Reference: `max c^T x, A x = b, l <= x <= u` in clarabel (finite bounds).
/// Returns `Some(objective)` when solved, `None` when primal infeasible.
fn clarabel_lp(c: &[f64], a: &[f64], b: &[f64], l: &[f64], u: &[f64]) -> Option<f64> {
    let (n, m) = (c.len(), b.len());
    let (mut rows, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
    let mut rhs = Vec::new();
    for i in 0..m {
        for j in 0..n {
            rows.push(i);
            cols.push(j);
            vals.push(a[i * n + j]);
        }
        rhs.push(b[i]);
    }
    for j in 0..n {
        // -x + s = -l and x + s = u, s >= 0.
        rows.extend([m + 2 * j, m + 2 * j + 1]);
        cols.extend([j, j]);
        vals.extend([-1.0, 1.0]);
        rhs.extend([-l[j], u[j]]);
    }
    let am = CscMatrix::new_from_triplets(m + 2 * n, n, rows, cols, vals);
    let p = CscMatrix::<f64>::zeros((n, n));
    let q: Vec<f64> = c.iter().map(|v| -v).collect();
    let mut cones: Vec<SupportedConeT<f64>> = Vec::new();
    if m > 0 {
        cones.push(ZeroConeT(m));
    }
    cones.push(NonnegativeConeT(2 * n));
    let settings = DefaultSettingsBuilder::default().verbose(false).build().unwrap();
    let mut s = DefaultSolver::new(&p, &q, &am, &rhs, &cones, settings).unwrap();
    s.solve();
    match s.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            Some(c.iter().zip(&s.solution.x).map(|(c, x)| c * x).sum())
        }
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => None,
        other => panic!("clarabel: {other:?}"),
    }
}

fn assert_feasible(a: &[f64], b: &[f64], l: &[f64], u: &[f64], x: &[f64], tol: f64) {
    let n = x.len();
    for (j, &xj) in x.iter().enumerate() {
        assert!(xj >= l[j] - tol && xj <= u[j] + tol, "x[{j}] = {xj} outside [{}, {}]", l[j], u[j]);
    }
    for i in 0..b.len() {
        let r: f64 = (0..n).map(|j| a[i * n + j] * x[j]).sum::<f64>() - b[i];
        assert!(r.abs() < tol, "row {i} residual {r}");
    }
}

#[test]
fn dense_lp_matches_clarabel_on_random_feasible_and_infeasible_instances() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let mut lp = DenseLp::new();
    let (mut feasible, mut infeasible) = (0, 0);
    for case in 0..300 {
        let n = rng.random_range(1..=9usize);
        let m = rng.random_range(0..=n.min(4));
        let c: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let a: Vec<f64> = (0..m * n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let l: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..0.5)).collect();
        let u: Vec<f64> = l.iter().map(|l| l + rng.random_range(0.0..2.0)).collect();
        // Every third instance: a right-hand side from a point far outside the box.
        let far = case % 3 == 2;
        let x0: Vec<f64> = (0..n)
            .map(|j| if far { rng.random_range(5.0..10.0) } else { rng.random_range(l[j]..=u[j]) })
            .collect();
        let b: Vec<f64> = (0..m).map(|i| (0..n).map(|j| a[i * n + j] * x0[j]).sum()).collect();
        let mut x = vec![0.0; n];
        let out = lp.solve(&c, &a, &b, &l, &u, &mut x).unwrap();
        let reference = clarabel_lp(&c, &a, &b, &l, &u);
        match (out.status, reference) {
            (LpStatus::Optimal, Some(obj)) => {
                assert_feasible(&a, &b, &l, &u, &x, 1e-9);
                assert!(
                    (out.objective - obj).abs() < 1e-6 * (1.0 + obj.abs()),
                    "case {case}: {} vs {obj}",
                    out.objective
                );
                feasible += 1;
            }
            (LpStatus::Infeasible, None) => {
                for (j, &xj) in x.iter().enumerate() {
                    assert!(xj >= l[j] && xj <= u[j], "least-violation point leaves the box");
                }
                infeasible += 1;
            }
            (s, r) => panic!("case {case} (n {n}, m {m}): dense {s:?} ({out:?}), clarabel {r:?}"),
        }
    }
    assert!(feasible > 150 && infeasible > 20, "{feasible} feasible, {infeasible} infeasible");
}

#[test]
fn dense_lp_survives_degenerate_instances() {
    // Many ties: integer data, duplicated rows, zero costs, fixed variables.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut lp = DenseLp::new();
    for case in 0..200 {
        let n = rng.random_range(2..=8usize);
        let m = rng.random_range(1..=3usize);
        let c: Vec<f64> = (0..n).map(|_| rng.random_range(-1..=1i32) as f64).collect();
        let mut a: Vec<f64> = (0..m * n).map(|_| rng.random_range(-1..=1i32) as f64).collect();
        if m > 1 {
            let (first, rest) = a.split_at_mut(n);
            rest[..n].copy_from_slice(first);
        }
        let l = vec![0.0; n];
        let u: Vec<f64> = (0..n).map(|_| rng.random_range(0..=2i32) as f64).collect();
        let x0: Vec<f64> = u.iter().map(|&u| rng.random_range(0..=u as i32) as f64).collect();
        let b: Vec<f64> = (0..m).map(|i| (0..n).map(|j| a[i * n + j] * x0[j]).sum()).collect();
        let mut x = vec![0.0; n];
        let out = lp.solve(&c, &a, &b, &l, &u, &mut x).unwrap();
        assert_eq!(out.status, LpStatus::Optimal, "case {case}");
        assert_feasible(&a, &b, &l, &u, &x, 1e-9);
        let obj = clarabel_lp(&c, &a, &b, &l, &u).expect("feasible by construction");
        assert!(
            (out.objective - obj).abs() < 1e-6 * (1.0 + obj.abs()),
            "case {case}: {} vs {obj}",
            out.objective
        );
    }
}

/// Jacobian, normal, quality gradient, joint angles, previous velocity.
type GaitInstance = (DMatrix<f64>, Vector3<f64>, Vector3<f64>, [f64; 3], [f64; 3]);

/// A random 3-joint finger state for (9.6).
fn random_gait_instance(rng: &mut ChaCha8Rng) -> GaitInstance {
    let j = DMatrix::from_fn(3, 3, |_, _| rng.random_range(-0.06..0.06));
    let normal =
        Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
    let grad = Vector3::new(
        rng.random_range(-0.05..0.05),
        rng.random_range(-0.05..0.05),
        rng.random_range(-0.05..0.05),
    );
    let q = [rng.random_range(-0.17..2.36), rng.random_range(-0.78..0.78), rng.random_range(-0.17..2.97)];
    let prev = [rng.random_range(-0.05..0.05), rng.random_range(-0.05..0.05), rng.random_range(-0.05..0.05)];
    (j, normal, grad, q, prev)
}

#[test]
fn gait_lp_solutions_satisfy_9_6_and_match_clarabel() {
    let mut rng = ChaCha8Rng::seed_from_u64(96);
    let settings = PlannerSettings { sigma: 0.05, ..Default::default() };
    let mut planner = VelocityPlanner::new(settings).unwrap();
    let (q_min, q_max) = ([-0.17, -0.78, -0.17], [2.36, 0.78, 2.97]);
    for case in 0..200 {
        let (j, normal, grad, q, prev) = random_gait_instance(&mut rng);
        let input = PlannerInput {
            jacobian: &j,
            normal,
            quality_gradient: grad,
            q: &q,
            q_min: &q_min,
            q_max: &q_max,
            qdot_prev: &prev,
        };
        let mut qdot = [0.0; 3];
        let step = planner.step(&input, &mut qdot).unwrap();
        // |prev| < sigma: the box of (9.6b)/(9.6d) contains 0, so the tangency row is feasible.
        assert!(!step.relaxed, "case {case}: {step:?}");
        let v = &j * DVector::from_column_slice(&qdot);
        assert!(normal.dot(&v).abs() < 1e-12, "case {case}: normal velocity {}", normal.dot(&v));
        for i in 0..3 {
            assert!(qdot[i].abs() <= 1.0 + 1e-12 && (qdot[i] - prev[i]).abs() <= settings.sigma + 1e-12);
        }
        // Same LP in clarabel: objective coefficients recovered from the planner's own definition.
        let c: Vec<f64> = (0..3)
            .map(|i| {
                let col = Vector3::new(j[(0, i)], j[(1, i)], j[(2, i)]);
                let range = q_max[i] - q_min[i];
                let w = dexplan_manip::gaits::joint_limit_weight(q[i], q_min[i], q_max[i], 0.5);
                0.99 * grad.dot(&col) + 0.01 * w * (0.5 * (q_max[i] + q_min[i]) - q[i]) / (range * range)
            })
            .collect();
        let a: Vec<f64> =
            (0..3).map(|i| normal.dot(&Vector3::new(j[(0, i)], j[(1, i)], j[(2, i)]))).collect();
        let l: Vec<f64> = prev.iter().map(|p| p - settings.sigma).collect();
        let u: Vec<f64> = prev.iter().map(|p| p + settings.sigma).collect();
        let obj = clarabel_lp(&c, &a, &[0.0], &l, &u).expect("feasible");
        assert!(
            (step.quality_rate - obj).abs() < 1e-7 * (1.0 + obj.abs()),
            "case {case}: {} vs {obj}",
            step.quality_rate
        );
    }
}

fn finger(tip: Point3<f64>, q: [f64; 3]) -> FingerState {
    let normal = Some(-Vector3::new(tip.x, tip.y, 0.0).normalize());
    FingerState {
        q: q.to_vec(),
        q_min: vec![-0.17, -0.78, -0.17],
        q_max: vec![2.36, 0.78, 2.97],
        tip,
        normal,
    }
}

fn on_cylinder(angle: f64, z: f64) -> Point3<f64> {
    Point3::new(0.03 * angle.cos(), 0.03 * angle.sin(), z)
}

#[test]
fn a_finger_is_never_released_when_the_rest_would_lose_force_closure() {
    // Three fingers on one side, one opposite: releasing the opposite finger leaves all contacts
    // within a half-space; it also has the worst manipulability (every joint near a limit), so the
    // score alone would pick it.
    let fingers = [
        finger(on_cylinder(0.0, 0.0), [0.6, 0.0, 1.0]),
        finger(on_cylinder(0.6, 0.01), [0.6, 0.0, 1.0]),
        finger(on_cylinder(-0.6, -0.01), [0.6, 0.0, 1.0]),
        finger(on_cylinder(std::f64::consts::PI, 0.0), [2.3, 0.75, 2.9]),
    ];
    let settings = QualitySettings::default();
    let rest: Vec<&FingerState> = fingers[..3].iter().collect();
    assert!(!remaining_force_closure(&rest, settings.mu).unwrap());
    let loose = QualitySettings { require_force_closure: false, ..settings };
    assert_eq!(
        select_free_finger(&fingers, &loose).unwrap(),
        Some(3),
        "score alone picks the opposite finger"
    );
    let k = select_free_finger(&fingers, &settings).unwrap();
    assert_ne!(k, Some(3));

    // Random four-finger grasps on the cylinder: whatever is selected leaves a force-closure
    // grasp, checked with the independent LP test; `None` only if no release keeps closure.
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let (mut released, mut held) = (0, 0);
    for _ in 0..150 {
        let fingers: Vec<FingerState> = (0..4)
            .map(|_| {
                finger(
                    on_cylinder(rng.random_range(0.0..std::f64::consts::TAU), rng.random_range(-0.02..0.02)),
                    [
                        rng.random_range(-0.17..2.36),
                        rng.random_range(-0.78..0.78),
                        rng.random_range(-0.17..2.97),
                    ],
                )
            })
            .collect();
        let closure_without = |k: usize| {
            let contacts: Vec<Contact> = fingers
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != k)
                .map(|(_, f)| Contact::with_friction(f.tip, f.normal.unwrap(), settings.mu).unwrap())
                .collect();
            is_force_closure_lp(&contacts, &WrenchSettings::default()).unwrap().force_closure
        };
        match select_free_finger(&fingers, &settings).unwrap() {
            Some(k) => {
                assert!(closure_without(k), "released finger {k} breaks force closure");
                released += 1;
            }
            None => {
                assert!((0..4).all(|k| !closure_without(k)), "a finger could have been released");
                held += 1;
            }
        }
    }
    assert!(released > 20 && held > 20, "{released} released, {held} held");
}

/// The fingertip sphere centre of every finger (link frame), from the hand's collision geometry.
fn tip_spheres(model: &dexplan_geometry::robot::HandModel) -> Vec<(Point3<f64>, f64)> {
    model
        .fingers()
        .iter()
        .map(|f| {
            model.robot().links()[f.tip]
                .collisions
                .iter()
                .find_map(|g| match g.shape {
                    dexplan_geometry::robot::Shape::Sphere { radius } => {
                        Some((Point3::from(g.link_from_geometry.translation.vector), radius))
                    }
                    _ => None,
                })
                .expect("fingertip sphere")
        })
        .collect()
}

/// Kinematic gait on the four-finger hand: the other fingertips hold still on a vertical
/// cylinder through their centroid, the free fingertip is integrated with the planned joint
/// velocity and its contact normal is the cylinder's. The gait must start (threshold above
/// `Q_0`), keep the tip on the surface (tangency), raise `Q_o`, and keep every joint in range.
#[test]
fn four_finger_gait_slides_the_free_tip_along_the_surface_and_raises_the_quality() {
    use dexplan_manip::gaits::{GaitPlanner, GaitSettings, TipContact, grasp_quality};
    let model = dexplan_geometry::robot::HandModel::load("four-finger-12dof").unwrap();
    let tips = dexplan_manip::gaits::fingertip_points(&model);
    assert_eq!(tips, tip_spheres(&model).iter().map(|s| s.0).collect::<Vec<_>>());
    let settings = GaitSettings { delta_q_ratio: 2.0, min_steps: 10_000, ..Default::default() };
    let mut planner = GaitPlanner::new(&model, &tips, settings).unwrap();
    let n = model.num_dofs();
    let mut q: Vec<f64> = (0..n).map(|d| [0.9, 0.0, 0.9][d % 3]).collect();
    let robot = model.robot();
    let mut poses = vec![nalgebra::Isometry3::identity(); robot.num_links()];
    robot.link_poses(&nalgebra::Isometry3::identity(), &q, &mut poses).unwrap();
    let centres: Vec<Point3<f64>> =
        model.fingers().iter().zip(&tips).map(|(f, p)| poses[f.tip] * p).collect();
    let axis = centres.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / centres.len() as f64;
    let radial = |p: &Point3<f64>| Vector3::new(p.x - axis.x, p.y - axis.y, 0.0);
    let contact =
        |p: Point3<f64>| Some(TipContact { point: p, normal: -radial(&p).normalize(), normal_force: 1.0 });
    let mut contacts: Vec<Option<TipContact>> = centres.iter().map(|&p| contact(p)).collect();
    let mut tau = vec![0.0; n];
    let first = planner.tick(&q, &contacts, &mut tau).unwrap();
    let k = first.free_finger.expect("the gait starts below the threshold");
    assert!(first.started);
    let dofs = model.fingers()[k].dofs.clone();
    let r0 = radial(&centres[k]).norm();
    let q_o0 = first.quality.object;
    let (lo, hi) = robot.dof_limits();
    let dt = 2e-3;
    let mut moved = 0.0f64;
    let mut q_o_prev = q_o0;
    for step in 0..300 {
        let t = planner.tick(&q, &contacts, &mut tau).unwrap();
        assert_eq!(t.free_finger, Some(k));
        assert!(!t.relaxed);
        for (i, &d) in dofs.iter().enumerate() {
            q[d] += planner.planned_velocity()[i] * dt;
            assert!(q[d] > lo[d] && q[d] < hi[d]);
        }
        robot.link_poses(&nalgebra::Isometry3::identity(), &q, &mut poses).unwrap();
        let p = poses[model.fingers()[k].tip] * tips[k];
        moved = moved.max((p - centres[k]).norm());
        assert!((radial(&p).norm() - r0).abs() < 5e-4, "tip left the surface: {} vs {r0}", radial(&p).norm());
        contacts[k] = contact(p);
        if step % 50 == 49 {
            let q_o = grasp_quality(&planner.finger_states(&q, &contacts).unwrap(), &settings.quality)
                .unwrap()
                .object;
            assert!(q_o > q_o_prev, "Q_o fell from {q_o_prev} to {q_o} by step {step}");
            q_o_prev = q_o;
        }
    }
    let states = planner.finger_states(&q, &contacts).unwrap();
    let last = grasp_quality(&states, &settings.quality).unwrap();
    assert!(moved > 2e-3, "the free tip moved only {moved} m");
    assert!(last.object > q_o0 * 1.01, "Q_o {q_o0} -> {}", last.object);
}
