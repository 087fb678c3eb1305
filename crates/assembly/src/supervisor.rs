//! The semi-supervisor of guided-DDPG (thesis ch. 10.3, eqs. 10.8-10.12):
//! the trajectory update
//!
//!   min_p E_p[l(tau)]  s.t.  KL(p(tau) || p_hat(tau)) <= epsilon      (10.11)
//!
//! under time-varying linear-Gaussian dynamics fitted from the samples
//! ([`crate::dynamics`]), solved through its dual (10.12): for a fixed eta
//! the Lagrangian is an LQG problem with cost l / eta - log p_hat(u | x),
//! whose backward pass gives the new controller K_t, k_t and covariance
//! Q_uu^-1 (GPS's maximum-entropy LQG, thesis ref. [48]); eta is found by
//! log-space bisection — raised while the KL exceeds epsilon, lowered while
//! it is below. The trust region adapts as in GPS: epsilon = epsilon_0 T m
//! with m multiplied by predicted / (2 (predicted - actual)) improvement
//! (clipped to [0.1, 5]) after each sub-iteration, so it shrinks when the
//! actual improvement falls far short of the predicted one.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::controller::{CostExpansion, LinearGaussianController};
use crate::dynamics::{FitSettings, LinearGaussianDynamics, Trajectories, fit_dynamics};
use crate::error::{AssemblyError, Result};

/// Settings of the semi-supervisor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SupervisorSettings {
    /// Base KL step per time step epsilon_0 (GPS's kl_step; default 0.2).
    pub kl_step: f64,
    /// Bounds of the adaptive multiplier of epsilon (default 0.01, 10).
    pub min_mult: f64,
    /// Upper bound of the multiplier.
    pub max_mult: f64,
    /// Dynamics fit.
    pub fit: FitSettings,
    /// Bisection steps of the eta dual (default 60).
    pub eta_iterations: usize,
}

impl Default for SupervisorSettings {
    fn default() -> Self {
        Self { kl_step: 0.2, min_mult: 0.01, max_mult: 10.0, fit: FitSettings::default(), eta_iterations: 60 }
    }
}

/// State and action marginals of a controller under dynamics: mean and covariance of z_t = [x_t; u_t].
pub fn marginals(
    c: &LinearGaussianController,
    d: &LinearGaussianDynamics,
) -> Result<Vec<(DVector<f64>, DMatrix<f64>)>> {
    let (n, m) = (d.state_dim(), d.control_dim());
    if c.horizon() != d.horizon() || c.gains.iter().any(|k| k.shape() != (m, n)) {
        return Err(AssemblyError::invalid("controller and dynamics differ in horizon or dimensions"));
    }
    let (mut mu, mut sx) = (d.x0_mean.clone(), d.x0_cov.clone());
    let mut out = Vec::with_capacity(c.horizon());
    for t in 0..c.horizon() {
        let k = &c.gains[t];
        let mu_u = k * &mu + &c.k[t];
        let mut sz = DMatrix::zeros(n + m, n + m);
        sz.view_mut((0, 0), (n, n)).copy_from(&sx);
        let sxu = &sx * k.transpose();
        sz.view_mut((0, n), (n, m)).copy_from(&sxu);
        sz.view_mut((n, 0), (m, n)).copy_from(&sxu.transpose());
        sz.view_mut((n, n), (m, m)).copy_from(&(k * &sxu + &c.cov[t]));
        let mz = DVector::from_iterator(n + m, mu.iter().chain(mu_u.iter()).copied());
        let f = &d.f[t];
        mu = f * &mz + &d.offset[t];
        sx = f * &sz * f.transpose() + &d.noise[t];
        sx = (&sx + sx.transpose()) * 0.5;
        out.push((mz, sz));
    }
    Ok(out)
}

/// E_p[sum_t l(x_t, u_t)] of `c` under `d` and the quadratic cost model.
pub fn expected_cost(
    c: &LinearGaussianController,
    d: &LinearGaussianDynamics,
    cost: &CostExpansion,
) -> Result<f64> {
    if cost.horizon() != c.horizon() {
        return Err(AssemblyError::invalid("cost expansion and controller differ in horizon"));
    }
    let mut total = 0.0;
    for (t, (mu, s)) in marginals(c, d)?.iter().enumerate() {
        let dz = mu - &cost.at[t];
        let h = &cost.hess[t];
        total += cost.value[t] + cost.grad[t].dot(&dz) + 0.5 * (dz.dot(&(h * &dz)) + (h * s).trace());
    }
    Ok(total)
}

fn inv_logdet(s: &DMatrix<f64>) -> Result<(DMatrix<f64>, f64)> {
    let ch = s
        .clone()
        .cholesky()
        .ok_or_else(|| AssemblyError::invalid("controller covariance is not positive definite"))?;
    let logdet = 2.0 * ch.l().diagonal().iter().map(|v| v.ln()).sum::<f64>();
    Ok((ch.inverse(), logdet))
}

/// KL(p(tau) || p_hat(tau)) = sum_t E_{p(x_t)} KL(p(u | x_t) || p_hat(u | x_t)) for trajectory
/// distributions sharing the dynamics `d`.
pub fn trajectory_kl(
    p: &LinearGaussianController,
    p_hat: &LinearGaussianController,
    d: &LinearGaussianDynamics,
) -> Result<f64> {
    if p.horizon() != p_hat.horizon() {
        return Err(AssemblyError::invalid("KL: controllers differ in horizon"));
    }
    let n = d.state_dim();
    let m = d.control_dim();
    let mut kl = 0.0;
    for (t, (mz, sz)) in marginals(p, d)?.iter().enumerate() {
        let (prec, logdet_hat) = inv_logdet(&p_hat.cov[t])?;
        let (_, logdet) = inv_logdet(&p.cov[t])?;
        let mu_x = mz.rows(0, n);
        let sx = sz.view((0, 0), (n, n));
        let dk = &p.gains[t] - &p_hat.gains[t];
        let dbar = &dk * mu_x + (&p.k[t] - &p_hat.k[t]);
        let term = (&prec * &p.cov[t]).trace()
            + dbar.dot(&(&prec * &dbar))
            + (dk.transpose() * &prec * &dk * sx).trace()
            - m as f64
            + logdet_hat
            - logdet;
        kl += 0.5 * term.max(0.0);
    }
    Ok(kl)
}

/// The LQG backward pass of the eta-Lagrangian: cost l / eta - log p_hat(u | x).
pub fn kl_lqg(
    eta: f64,
    p_hat: &LinearGaussianController,
    d: &LinearGaussianDynamics,
    cost: &CostExpansion,
) -> Result<LinearGaussianController> {
    let (n, m) = (d.state_dim(), d.control_dim());
    let horizon = d.horizon();
    if p_hat.horizon() != horizon || cost.horizon() != horizon || !(eta.is_finite() && eta > 0.0) {
        return Err(AssemblyError::invalid("LQG: horizons differ or eta is not positive"));
    }
    let nz = n + m;
    let mut vxx = DMatrix::<f64>::zeros(n, n);
    let mut vx = DVector::<f64>::zeros(n);
    let mut out = LinearGaussianController {
        gains: vec![DMatrix::zeros(m, n); horizon],
        k: vec![DVector::zeros(m); horizon],
        cov: vec![DMatrix::zeros(m, m); horizon],
    };
    for t in (0..horizon).rev() {
        let (prec, _) = inv_logdet(&p_hat.cov[t])?;
        // -log p_hat = 1/2 (u - K x - k)' P (u - K x - k): Hessian [K'PK, -K'P; -PK, P].
        let mut kneg = DMatrix::zeros(m, nz);
        kneg.view_mut((0, 0), (m, n)).copy_from(&(-&p_hat.gains[t]));
        kneg.view_mut((0, n), (m, m)).fill_with_identity();
        let pkl_m = kneg.transpose() * &prec * &kneg;
        let pkl_v = -(kneg.transpose() * &prec * &p_hat.k[t]);
        let h = &cost.hess[t];
        let c_m = h / eta + pkl_m;
        let c_v = (&cost.grad[t] - h * &cost.at[t]) / eta + pkl_v;
        let f = &d.f[t];
        let qm = &c_m + f.transpose() * &vxx * f;
        let qv = &c_v + f.transpose() * (&vxx * &d.offset[t] + &vx);
        let quu = qm.view((n, n), (m, m)).into_owned();
        let qux = qm.view((n, 0), (m, n)).into_owned();
        let qu = qv.rows(n, m).into_owned();
        if !qm.iter().chain(qv.iter()).all(|v| v.is_finite()) {
            return Err(AssemblyError::invalid(format!("LQG: non-finite Q-function at step {t}")));
        }
        let ch = regularized_cholesky((&quu + quu.transpose()) * 0.5)
            .ok_or_else(|| AssemblyError::invalid("LQG: Q_uu is not positive definite"))?;
        let gain = -ch.solve(&qux);
        let k = -ch.solve(&qu);
        let qxx = qm.view((0, 0), (n, n));
        let qxu = qm.view((0, n), (n, m));
        vxx = qxx + qxu * &gain;
        vxx = (&vxx + vxx.transpose()) * 0.5;
        vx = qv.rows(0, n) + qxu * &k;
        out.cov[t] = ch.inverse();
        out.gains[t] = gain;
        out.k[t] = k;
    }
    Ok(out)
}

/// Cholesky of `m`, adding the Levenberg-Marquardt term mu I (mu from 1e-9 of the mean
/// diagonal, growing tenfold) when round-off makes it indefinite.
fn regularized_cholesky(m: DMatrix<f64>) -> Option<nalgebra::Cholesky<f64, nalgebra::Dyn>> {
    if let Some(c) = m.clone().cholesky() {
        return Some(c);
    }
    let scale = (m.trace() / m.nrows().max(1) as f64).abs().max(1e-12);
    (0..12).find_map(|k| {
        let mu = scale * 1e-9 * 10f64.powi(k);
        (&m + DMatrix::identity(m.nrows(), m.ncols()) * mu).cholesky()
    })
}

/// The solution of the dual (10.12) for one epsilon.
#[derive(Debug, Clone, PartialEq)]
pub struct DualSolution {
    /// The new controller p.
    pub controller: LinearGaussianController,
    /// The multiplier eta.
    pub eta: f64,
    /// KL(p || p_hat) (<= epsilon).
    pub kl: f64,
}

/// Finds eta with KL(p_eta || p_hat) <= epsilon, as close to epsilon as bisection gets.
pub fn solve_dual(
    p_hat: &LinearGaussianController,
    d: &LinearGaussianDynamics,
    cost: &CostExpansion,
    epsilon: f64,
    iterations: usize,
) -> Result<DualSolution> {
    let (mut lo, mut hi) = (1e-8_f64, 1e16_f64);
    let eval = |eta: f64| -> Result<DualSolution> {
        let controller = kl_lqg(eta, p_hat, d, cost)?;
        let kl = trajectory_kl(&controller, p_hat, d)?;
        Ok(DualSolution { controller, eta, kl })
    };
    // A backward pass that fails (Q_uu numerically indefinite at a tiny eta) counts as a
    // step too large: eta goes up, as in GPS.
    if let Ok(low) = eval(lo)
        && low.kl <= epsilon
    {
        return Ok(low);
    }
    let mut best = eval(hi)?;
    for _ in 0..iterations {
        let mid = (lo * hi).sqrt();
        match eval(mid) {
            Ok(s) if s.kl <= epsilon => {
                hi = mid;
                let close = s.kl > 0.9 * epsilon;
                best = s;
                if close {
                    break;
                }
            }
            _ => lo = mid,
        }
    }
    Ok(best)
}

/// What one trajectory update did.
#[derive(Debug, Clone, PartialEq)]
pub struct UpdateReport {
    /// The new controller p.
    pub controller: LinearGaussianController,
    /// eta of the dual.
    pub eta: f64,
    /// KL(p || p_hat) reached.
    pub kl: f64,
    /// The trust region epsilon used.
    pub epsilon: f64,
    /// The adaptive multiplier after this update.
    pub step_mult: f64,
    /// Expected cost of p_hat under the fitted model.
    pub reference_cost: f64,
    /// Expected cost of p under the fitted model.
    pub predicted_cost: f64,
}

struct Previous {
    sampled: LinearGaussianController,
    output: LinearGaussianController,
    dynamics: LinearGaussianDynamics,
    cost: CostExpansion,
}

/// The semi-supervisor: successive trajectory updates with the adaptive trust region.
pub struct Supervisor {
    settings: SupervisorSettings,
    step_mult: f64,
    previous: Option<Previous>,
}

impl Supervisor {
    /// A supervisor with multiplier 1.
    pub fn new(settings: SupervisorSettings) -> Result<Self> {
        let s = &settings;
        let ok = s.kl_step > 0.0 && s.min_mult > 0.0 && s.min_mult <= 1.0 && s.max_mult >= 1.0;
        if !ok || !s.kl_step.is_finite() || !s.max_mult.is_finite() {
            return Err(AssemblyError::invalid(format!("supervisor settings out of range: {s:?}")));
        }
        Ok(Self { settings, step_mult: 1.0, previous: None })
    }

    /// The adaptive multiplier of epsilon.
    pub fn step_mult(&self) -> f64 {
        self.step_mult
    }

    /// Restores the multiplier (checkpoints).
    pub fn set_step_mult(&mut self, m: f64) {
        self.step_mult = m.clamp(self.settings.min_mult, self.settings.max_mult);
    }

    /// Forgets the previous sub-iteration: the next update's samples do not
    /// come from the last controller it produced (a new epoch starts from the actor).
    pub fn restart(&mut self) {
        self.previous = None;
    }

    /// One sub-iteration: fit the dynamics and the cost model to `samples`
    /// (drawn from `reference`, or from the last output after a
    /// [`Supervisor::update`] without [`Supervisor::restart`]), adapt epsilon,
    /// and solve (10.11) around `reference`.
    pub fn update(
        &mut self,
        samples: &Trajectories,
        reference: &LinearGaussianController,
        cost: &dyn Fn(&[f64], &[f64]) -> f64,
    ) -> Result<UpdateReport> {
        let (_, _, _, horizon) = samples.dims()?;
        if reference.horizon() != horizon {
            return Err(AssemblyError::invalid(format!(
                "supervisor: the reference controller has {} steps, the samples {horizon}",
                reference.horizon()
            )));
        }
        let dynamics = fit_dynamics(samples, &self.settings.fit)?;
        let means = samples.mean_states();
        let expansion = CostExpansion::fit(cost, &means[..horizon], &samples.mean_controls())?;
        if let Some(prev) = &self.previous
            && prev.output.horizon() == horizon
        {
            let before = expected_cost(&prev.sampled, &prev.dynamics, &prev.cost)?;
            let predicted = before - expected_cost(&prev.output, &prev.dynamics, &prev.cost)?;
            let actual = before - expected_cost(&prev.output, &dynamics, &expansion)?;
            let mult = (predicted / (2.0 * (predicted - actual).max(1e-4))).clamp(0.1, 5.0);
            self.set_step_mult(self.step_mult * mult);
        }
        let epsilon = self.settings.kl_step * self.step_mult * horizon as f64;
        let sol = solve_dual(reference, &dynamics, &expansion, epsilon, self.settings.eta_iterations)?;
        let report = UpdateReport {
            reference_cost: expected_cost(reference, &dynamics, &expansion)?,
            predicted_cost: expected_cost(&sol.controller, &dynamics, &expansion)?,
            controller: sol.controller.clone(),
            eta: sol.eta,
            kl: sol.kl,
            epsilon,
            step_mult: self.step_mult,
        };
        self.previous =
            Some(Previous { sampled: reference.clone(), output: sol.controller, dynamics, cost: expansion });
        Ok(report)
    }
}
