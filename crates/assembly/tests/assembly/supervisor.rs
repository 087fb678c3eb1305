//! The semi-supervisor on linear-Gaussian systems with a quadratic cost:
//! the dynamics fit recovers the true matrices (from many rollouts without a
//! prior, from three with it), the trajectory update stays within the KL
//! trust region and lowers the true expected cost, and epsilon adapts.

use dexplan_assembly::controller::{CostExpansion, LinearGaussianController};
use dexplan_assembly::dynamics::{FitSettings, LinearGaussianDynamics, Trajectories, fit_dynamics};
use dexplan_assembly::supervisor::{
    Supervisor, SupervisorSettings, expected_cost, solve_dual, trajectory_kl,
};
use nalgebra::{DMatrix, DVector};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const N: usize = 3;
const M: usize = 2;

fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.random::<f64>().max(1e-300);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * rng.random::<f64>()).cos()
}

/// True system: F_t = [A_t B_t] (time-varying when `varying`), offset f_t, noise std 0.01.
fn system(horizon: usize, varying: bool) -> LinearGaussianDynamics {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let base_a = DMatrix::identity(N, N) + DMatrix::from_fn(N, N, |_, _| 0.1 * rng.random_range(-1.0..1.0));
    let base_b = DMatrix::from_fn(N, M, |_, _| 0.5 * rng.random_range(-1.0..1.0));
    let mut f = Vec::new();
    let mut offset = Vec::new();
    for t in 0..horizon {
        let w = if varying { (t as f64 * 0.7).sin() * 0.2 } else { 0.0 };
        let mut ft = DMatrix::zeros(N, N + M);
        ft.view_mut((0, 0), (N, N)).copy_from(&(&base_a + DMatrix::identity(N, N) * w));
        ft.view_mut((0, N), (N, M)).copy_from(&(&base_b * (1.0 + w)));
        f.push(ft);
        offset.push(DVector::from_element(N, 0.05 * w));
    }
    LinearGaussianDynamics {
        noise: vec![DMatrix::identity(N, N) * 1e-4; horizon],
        f,
        offset,
        x0_mean: DVector::from_vec(vec![1.0, -0.5, 0.5]),
        x0_cov: DMatrix::identity(N, N) * 0.01,
    }
}

fn rollouts(
    d: &LinearGaussianDynamics,
    c: &LinearGaussianController,
    count: usize,
    seed: u64,
) -> Trajectories {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Trajectories::default();
    for _ in 0..count {
        let mut x = d.x0_mean.map(|m| m + 0.1 * gauss(&mut rng));
        let (mut xs, mut us) = (vec![x.clone()], Vec::new());
        for t in 0..d.horizon() {
            let xi: Vec<f64> = (0..M).map(|_| gauss(&mut rng)).collect();
            let u = c.sample(t, &x, &xi).unwrap();
            x = d.predict(t, &x, &u) + DVector::from_fn(N, |_, _| 0.01 * gauss(&mut rng));
            us.push(u);
            xs.push(x.clone());
        }
        out.states.push(xs);
        out.controls.push(us);
    }
    out
}

fn noise_controller(horizon: usize, sigma: f64) -> LinearGaussianController {
    LinearGaussianController {
        gains: vec![DMatrix::zeros(M, N); horizon],
        k: vec![DVector::zeros(M); horizon],
        cov: vec![DMatrix::identity(M, M) * sigma * sigma; horizon],
    }
}

fn cost(x: &[f64], u: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>() + 0.1 * u.iter().map(|v| v * v).sum::<f64>()
}

fn max_error(fit: &LinearGaussianDynamics, truth: &LinearGaussianDynamics) -> f64 {
    fit.f.iter().zip(&truth.f).map(|(a, b)| (a - b).amax()).fold(0.0, f64::max)
}

#[test]
fn the_fit_recovers_the_true_time_varying_dynamics() {
    let truth = system(12, true);
    let data = rollouts(&truth, &noise_controller(12, 1.0), 200, 1);
    let fit = fit_dynamics(&data, &FitSettings { prior_strength: 0.0, regularization: 1e-9 }).unwrap();
    let err = max_error(&fit, &truth);
    assert!(err < 0.03, "max |F_fit - F_true| = {err}");
    let off = fit.offset.iter().zip(&truth.offset).map(|(a, b)| (a - b).amax()).fold(0.0, f64::max);
    assert!(off < 0.03, "offset error {off}");
    // The noise covariance is the 0.01^2 the rollouts used, up to sampling error.
    assert!(fit.noise.iter().all(|w| (w[(0, 0)] - 1e-4).abs() < 6e-5), "{:?}", fit.noise[0]);
}

#[test]
fn with_the_prior_three_rollouts_suffice() {
    let truth = system(40, false);
    let data = rollouts(&truth, &noise_controller(40, 1.0), 3, 2);
    let with_prior = fit_dynamics(&data, &FitSettings::default()).unwrap();
    let without = fit_dynamics(&data, &FitSettings { prior_strength: 0.0, regularization: 1e-6 }).unwrap();
    let (e1, e0) = (max_error(&with_prior, &truth), max_error(&without, &truth));
    assert!(e1 < 0.05, "with the prior: {e1}");
    assert!(e0 > 5.0 * e1, "3 samples of 5 dimensions cannot determine F_t alone: {e0} vs {e1}");
}

#[test]
fn the_linearised_actor_has_the_actor_jacobian() {
    let actor = dexplan_assembly::actor_network(N, M, &[8], 5).unwrap();
    let x = DVector::from_vec(vec![0.3, -0.2, 0.1]);
    let c = LinearGaussianController::linearize(&actor, std::slice::from_ref(&x), 0.3).unwrap();
    let u = |x: &DVector<f64>| DVector::from_vec(actor.predict(x.as_slice(), 1).unwrap());
    assert!((c.mean(0, &x) - u(&x)).amax() < 1e-12);
    for i in 0..N {
        let mut xp = x.clone();
        xp[i] += 1e-6;
        let fd = (u(&xp) - u(&x)) / 1e-6;
        assert!((fd - c.gains[0].column(i)).amax() < 1e-5, "column {i}");
    }
    assert!((c.cov[0][(0, 0)] - 0.09).abs() < 1e-15);
}

#[test]
fn the_update_stays_in_the_trust_region_and_lowers_the_cost() {
    let horizon = 20;
    let truth = system(horizon, true);
    let reference = noise_controller(horizon, 0.5);
    let data = rollouts(&truth, &reference, 10, 3);
    let mut sup = Supervisor::new(SupervisorSettings::default()).unwrap();
    let rep = sup.update(&data, &reference, &cost).unwrap();
    assert!(rep.kl <= rep.epsilon * (1.0 + 1e-12), "KL {} > epsilon {}", rep.kl, rep.epsilon);
    assert!(rep.kl > 0.5 * rep.epsilon, "the bound should be nearly active: {} of {}", rep.kl, rep.epsilon);
    assert!(rep.predicted_cost < rep.reference_cost);
    // True expected cost (true dynamics, exact quadratic cost) decreases over sub-iterations.
    let exact = |c: &LinearGaussianController, d: &Trajectories| {
        let means = d.mean_states();
        let e = CostExpansion::fit(&cost, &means[..horizon], &d.mean_controls()).unwrap();
        expected_cost(c, &truth, &e).unwrap()
    };
    let mut previous = exact(&reference, &data);
    let mut controller = rep.controller;
    for it in 0..4 {
        let d = rollouts(&truth, &controller, 10, 10 + it);
        let now = exact(&controller, &d);
        assert!(now < previous, "sub-iteration {it}: true cost {now} not below {previous}");
        previous = now;
        let r = sup.update(&d, &controller, &cost).unwrap();
        assert!(r.kl <= r.epsilon * (1.0 + 1e-12));
        controller = r.controller;
    }
    // An exact linear model predicts the improvement well, so the trust region grew.
    assert!(sup.step_mult() > 1.0, "step multiplier {}", sup.step_mult());
}

#[test]
fn the_dual_trades_kl_for_cost_monotonically() {
    let horizon = 15;
    let truth = system(horizon, false);
    let reference = noise_controller(horizon, 0.5);
    let data = rollouts(&truth, &reference, 8, 4);
    let fit = fit_dynamics(&data, &FitSettings::default()).unwrap();
    let means = data.mean_states();
    let e = CostExpansion::fit(&cost, &means[..horizon], &data.mean_controls()).unwrap();
    let mut last = (f64::INFINITY, f64::NEG_INFINITY);
    for eps in [0.5, 2.0, 8.0] {
        let s = solve_dual(&reference, &fit, &e, eps, 60).unwrap();
        let c = expected_cost(&s.controller, &fit, &e).unwrap();
        assert!(s.kl <= eps * (1.0 + 1e-12));
        assert!((trajectory_kl(&s.controller, &reference, &fit).unwrap() - s.kl).abs() < 1e-12);
        assert!(c < last.0 && s.kl > last.1, "a larger trust region must buy a lower cost");
        last = (c, s.kl);
    }
}

#[test]
fn epsilon_shrinks_when_the_model_overpromises() {
    let horizon = 20;
    let truth = system(horizon, false);
    let reference = noise_controller(horizon, 0.5);
    let mut sup = Supervisor::new(SupervisorSettings::default()).unwrap();
    let rep = sup.update(&rollouts(&truth, &reference, 10, 5), &reference, &cost).unwrap();
    // The world changes: the actuators reverse, so the update's promised improvement does not come.
    let mut flipped = truth.clone();
    for f in &mut flipped.f {
        let b = -f.columns(N, M).into_owned();
        f.columns_mut(N, M).copy_from(&b);
    }
    sup.update(&rollouts(&flipped, &rep.controller, 10, 6), &rep.controller, &cost).unwrap();
    assert!(sup.step_mult() < 1.0, "step multiplier {}", sup.step_mult());
}
