//! Criterion bench of the ch. 9 planner target: one solve of the velocity-level gait LP (9.6)
//! for a 3-joint finger <= 50 us (thesis: below 1 ms), on the dense simplex; the jump LP (9.9)
//! and, for comparison, the same LP (9.6) in clarabel.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, ZeroConeT};
use criterion::{Criterion, criterion_group, criterion_main};
use dexplan_manip::gaits::{JumpController, JumpSettings, PlannerInput, PlannerSettings, VelocityPlanner};
use nalgebra::{DMatrix, Point3, Vector3};
use std::hint::black_box;

fn finger_jacobian() -> DMatrix<f64> {
    DMatrix::from_row_slice(3, 3, &[0.041, 0.012, -0.008, -0.006, 0.038, 0.021, 0.015, -0.004, 0.033])
}

fn gait_lp(c: &mut Criterion) {
    let j = finger_jacobian();
    let (q, q_min, q_max) = ([0.3, -0.2, 1.9], [-0.17, -0.78, -0.17], [2.36, 0.78, 2.97]);
    let prev = [0.01, -0.004, 0.02];
    let input = PlannerInput {
        jacobian: &j,
        normal: Vector3::new(0.2, -0.3, 0.93),
        quality_gradient: Vector3::new(0.031, 0.012, -0.004),
        q: &q,
        q_min: &q_min,
        q_max: &q_max,
        qdot_prev: &prev,
    };
    let mut planner = VelocityPlanner::new(PlannerSettings::default()).unwrap();
    let mut qdot = [0.0; 3];
    c.bench_function("gait_lp_9_6_dense", |b| {
        b.iter(|| {
            let r = planner.step(black_box(&input), &mut qdot).unwrap();
            black_box((r.quality_rate, qdot[0]))
        })
    });

    let mut jump = JumpController::new(JumpSettings::default()).unwrap();
    let (a, s, t) = (Point3::origin(), Point3::new(0.011, 0.001, 0.0), Vector3::new(0.0, 0.0, 1.0));
    c.bench_function("jump_lp_9_9_dense", |b| {
        b.iter(|| {
            let r = jump.step(black_box(&j), &a, &s, &t, &mut qdot).unwrap();
            black_box((r.v_t, qdot[0]))
        })
    });

    // The same (9.6) LP in clarabel: 1 equality row, 6 bound rows; setup + solve per step
    // (the data change every step).
    let cost = [-0.0012, 0.0007, -0.0003];
    let arow: Vec<f64> = (0..3).map(|i| 0.2 * j[(0, i)] - 0.3 * j[(1, i)] + 0.93 * j[(2, i)]).collect();
    c.bench_function("gait_lp_9_6_clarabel", |b| {
        b.iter(|| {
            let (mut rows, mut cols, mut vals, mut rhs) = (Vec::new(), Vec::new(), Vec::new(), vec![0.0]);
            for (i, &v) in arow.iter().enumerate() {
                rows.push(0);
                cols.push(i);
                vals.push(v);
            }
            for (i, p) in prev.iter().enumerate() {
                rows.extend([1 + 2 * i, 2 + 2 * i]);
                cols.extend([i, i]);
                vals.extend([-1.0, 1.0]);
                rhs.extend([-(p - 0.002), p + 0.002]);
            }
            let am = CscMatrix::new_from_triplets(7, 3, rows, cols, vals);
            let p = CscMatrix::<f64>::zeros((3, 3));
            let settings = DefaultSettingsBuilder::default().verbose(false).build().unwrap();
            let mut s =
                DefaultSolver::new(&p, &cost, &am, &rhs, &[ZeroConeT(1), NonnegativeConeT(6)], settings)
                    .unwrap();
            s.solve();
            black_box(s.solution.x[0])
        })
    });
}

criterion_group!(benches, gait_lp);
criterion_main!(benches);
