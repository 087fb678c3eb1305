//! One iLQG step on a linear-quadratic problem is the Riccati optimum: its
//! gains equal the backward Riccati recursion's, from any nominal trajectory,
//! and its controls are u_t = K_t x_t.

use dexplan_assembly::trajopt::{LinearQuadratic, ilqg_step, riccati_gains};
use nalgebra::{DMatrix, DVector};
use rand::{RngExt, SeedableRng};

fn problem(seed: u64) -> LinearQuadratic {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let (n, m, horizon) = (4, 2, 30);
    let mut rand_m =
        |r: usize, c: usize, s: f64| DMatrix::from_fn(r, c, |_, _| s * rng.random_range(-1.0..1.0));
    let a: Vec<_> = (0..horizon).map(|_| DMatrix::identity(n, n) + rand_m(n, n, 0.2)).collect();
    let b: Vec<_> = (0..horizon).map(|_| rand_m(n, m, 0.5)).collect();
    let l = rand_m(n, n, 1.0);
    LinearQuadratic {
        a,
        b,
        q: &l * l.transpose() + DMatrix::identity(n, n) * 0.1,
        r: DMatrix::identity(m, m) * 0.5,
        qf: DMatrix::identity(n, n) * 2.0,
    }
}

#[test]
fn ilqg_step_matches_the_riccati_solution() {
    let p = problem(5);
    let gains = riccati_gains(&p).unwrap();
    let x0 = DVector::from_vec(vec![1.0, -0.5, 0.3, 0.8]);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let nominal: Vec<DVector<f64>> =
        (0..p.a.len()).map(|_| DVector::from_fn(2, |_, _| rng.random_range(-1.0..1.0))).collect();
    let step = ilqg_step(&p, &x0, &nominal).unwrap();
    for (t, (g, k)) in gains.iter().zip(&step.gains).enumerate() {
        assert!((g - k).amax() < 1e-9, "gain {t} differs by {}", (g - k).amax());
    }
    for (t, (g, (x, u))) in gains.iter().zip(step.states.iter().zip(&step.controls)).enumerate() {
        assert!((g * x - u).amax() < 1e-9, "control {t}");
    }
    // Optimal: a second step does not improve, and perturbing the controls costs more.
    let again = ilqg_step(&p, &x0, &step.controls).unwrap();
    assert!((again.cost - step.cost).abs() < 1e-9 * step.cost.max(1.0));
    assert!(step.cost < p.cost(&p.rollout(&x0, &nominal), &nominal));
    let mut worse = step.controls.clone();
    worse[3][0] += 1e-3;
    assert!(p.cost(&p.rollout(&x0, &worse), &worse) > step.cost);
}
