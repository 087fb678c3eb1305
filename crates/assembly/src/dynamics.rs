//! Time-varying linear-Gaussian dynamics fitted from rollouts, the model the
//! semi-supervisor's trajectory update optimises under (thesis ch. 10.2 GPS,
//! Alg. 10 line 7 `fit_dynamics`): x_{t+1} ~ N(F_t [x_t; u_t] + f_t, W_t).
//!
//! Each step's fit conditions the joint Gaussian of (x_t, u_t, x_{t+1}) over
//! the samples. A handful of rollouts cannot determine it (n + m + n
//! dimensions from ~5 points), so the step's empirical moments are combined
//! with a normal-inverse-Wishart prior whose mean and scatter are the moments
//! pooled over every step of every sample (as GPS's dynamics prior, with one
//! cluster): mu = (k mu0 + N mu_t) / (k + N),
//! Sigma = (k S0 + N S_t + N k / (N + k) (mu_t - mu0)(mu_t - mu0)') / (N + k),
//! k the prior strength in samples. A ridge term keeps Sigma_zz invertible
//! when features are constant (e.g. a zero F/T reading in free space).

use nalgebra::{DMatrix, DVector};

use crate::error::{AssemblyError, Result};

/// Rollouts of equal length: states x_0..x_T and controls u_0..u_{T-1} per sample.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectories {
    /// States per sample (T + 1 each).
    pub states: Vec<Vec<DVector<f64>>>,
    /// Controls per sample (T each).
    pub controls: Vec<Vec<DVector<f64>>>,
}

impl Trajectories {
    /// Checks shapes; returns (samples, n, m, T).
    pub fn dims(&self) -> Result<(usize, usize, usize, usize)> {
        let bad = |m: &str| AssemblyError::invalid(format!("trajectories: {m}"));
        let first = self.states.first().ok_or_else(|| bad("no samples"))?;
        let horizon = first.len().checked_sub(1).filter(|&t| t > 0).ok_or_else(|| bad("no steps"))?;
        let n = first[0].len();
        let m = self.controls.first().and_then(|c| c.first()).map_or(0, |u| u.len());
        if n == 0 || m == 0 || self.controls.len() != self.states.len() {
            return Err(bad("empty states or controls, or sample counts differ"));
        }
        let ok = self.states.iter().zip(&self.controls).all(|(xs, us)| {
            xs.len() == horizon + 1
                && us.len() == horizon
                && xs.iter().all(|x| x.len() == n)
                && us.iter().all(|u| u.len() == m)
        });
        if !ok {
            return Err(bad("samples differ in length or dimension"));
        }
        Ok((self.states.len(), n, m, horizon))
    }

    /// Mean state at each step (T + 1).
    pub fn mean_states(&self) -> Vec<DVector<f64>> {
        mean_over(&self.states)
    }

    /// Mean control at each step (T).
    pub fn mean_controls(&self) -> Vec<DVector<f64>> {
        mean_over(&self.controls)
    }
}

fn mean_over(v: &[Vec<DVector<f64>>]) -> Vec<DVector<f64>> {
    let n = v.len().max(1) as f64;
    (0..v.first().map_or(0, Vec::len))
        .map(|t| v.iter().map(|s| &s[t]).fold(DVector::zeros(v[0][t].len()), |a, x| a + x) / n)
        .collect()
}

/// Settings of the fit.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FitSettings {
    /// Prior strength k, in samples (0: per-step moments only).
    pub prior_strength: f64,
    /// Ridge added to the diagonal of Sigma_zz.
    pub regularization: f64,
}

impl Default for FitSettings {
    fn default() -> Self {
        Self { prior_strength: 1.0, regularization: 1e-6 }
    }
}

/// Fitted time-varying linear-Gaussian dynamics and initial-state distribution.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearGaussianDynamics {
    /// F_t = [A_t B_t] (n x (n + m)).
    pub f: Vec<DMatrix<f64>>,
    /// f_t (n).
    pub offset: Vec<DVector<f64>>,
    /// Noise covariance W_t (n x n).
    pub noise: Vec<DMatrix<f64>>,
    /// Mean of x_0.
    pub x0_mean: DVector<f64>,
    /// Covariance of x_0.
    pub x0_cov: DMatrix<f64>,
}

impl LinearGaussianDynamics {
    /// State dimension n.
    pub fn state_dim(&self) -> usize {
        self.x0_mean.len()
    }

    /// Control dimension m.
    pub fn control_dim(&self) -> usize {
        self.f.first().map_or(0, |f| f.ncols() - self.state_dim())
    }

    /// Horizon T.
    pub fn horizon(&self) -> usize {
        self.f.len()
    }

    /// The mean next state F_t [x; u] + f_t.
    pub fn predict(&self, t: usize, x: &DVector<f64>, u: &DVector<f64>) -> DVector<f64> {
        let n = self.state_dim();
        let f = &self.f[t];
        f.columns(0, n) * x + f.columns(n, u.len()) * u + &self.offset[t]
    }
}

/// Joint moments of z = [x_t; u_t; x_{t+1}] at each step, and pooled.
fn moments(data: &Trajectories, t: usize, dim: usize) -> (DVector<f64>, DMatrix<f64>) {
    let pts: Vec<DVector<f64>> = data
        .states
        .iter()
        .zip(&data.controls)
        .map(|(xs, us)| stack(&[&xs[t], &us[t], &xs[t + 1]], dim))
        .collect();
    empirical(&pts, dim)
}

fn stack(parts: &[&DVector<f64>], dim: usize) -> DVector<f64> {
    let mut z = DVector::zeros(dim);
    let mut at = 0;
    for p in parts {
        z.rows_mut(at, p.len()).copy_from(p);
        at += p.len();
    }
    z
}

/// Mean and (biased, 1/N) covariance of points.
fn empirical(pts: &[DVector<f64>], dim: usize) -> (DVector<f64>, DMatrix<f64>) {
    let n = pts.len().max(1) as f64;
    let mu = pts.iter().fold(DVector::zeros(dim), |a, p| a + p) / n;
    let mut s = DMatrix::zeros(dim, dim);
    for p in pts {
        let d = p - &mu;
        s += &d * d.transpose();
    }
    (mu, s / n)
}

/// Fits the dynamics from `data` (see the module docs).
pub fn fit_dynamics(data: &Trajectories, settings: &FitSettings) -> Result<LinearGaussianDynamics> {
    let (samples, n, m, horizon) = data.dims()?;
    if !(settings.prior_strength >= 0.0 && settings.regularization >= 0.0) {
        return Err(AssemblyError::invalid("dynamics fit: prior strength and ridge must be >= 0"));
    }
    let dim = 2 * n + m;
    let per_step: Vec<_> = (0..horizon).map(|t| moments(data, t, dim)).collect();
    // The prior: moments pooled over all steps (mean of means; scatter within and between steps).
    let mu0 = per_step.iter().fold(DVector::zeros(dim), |a, (mu, _)| a + mu) / horizon as f64;
    let mut s0 = DMatrix::zeros(dim, dim);
    for (mu, s) in &per_step {
        let d = mu - &mu0;
        s0 += s + &d * d.transpose();
    }
    s0 /= horizon as f64;
    let (k, big_n) = (settings.prior_strength, samples as f64);
    let nz = n + m;
    let mut out = LinearGaussianDynamics {
        f: Vec::with_capacity(horizon),
        offset: Vec::with_capacity(horizon),
        noise: Vec::with_capacity(horizon),
        x0_mean: DVector::zeros(n),
        x0_cov: DMatrix::zeros(n, n),
    };
    for (mu_t, s_t) in &per_step {
        let d = mu_t - &mu0;
        let mu = (&mu0 * k + mu_t * big_n) / (k + big_n);
        let mut sigma =
            (&s0 * k + s_t * big_n + &d * d.transpose() * (big_n * k / (big_n + k))) / (big_n + k);
        sigma = (&sigma + sigma.transpose()) * 0.5;
        let mut szz = sigma.view((0, 0), (nz, nz)).into_owned();
        for i in 0..nz {
            szz[(i, i)] += settings.regularization;
        }
        let syz = sigma.view((nz, 0), (n, nz)).into_owned();
        let chol = szz.clone().cholesky().ok_or_else(|| {
            AssemblyError::invalid("dynamics fit: singular state-control covariance (use a ridge > 0)")
        })?;
        // F = Syz Szz^-1  <=>  Szz F' = Syz'.
        let f = chol.solve(&syz.transpose()).transpose();
        let offset = mu.rows(nz, n) - &f * mu.rows(0, nz);
        let mut w = sigma.view((nz, nz), (n, n)) - &f * &szz * f.transpose();
        w = (&w + w.transpose()) * 0.5;
        out.f.push(f);
        out.offset.push(offset);
        out.noise.push(w);
    }
    let x0: Vec<DVector<f64>> = data.states.iter().map(|xs| xs[0].clone()).collect();
    let (m0, mut c0) = empirical(&x0, n);
    for i in 0..n {
        c0[(i, i)] += settings.regularization.max(1e-9);
    }
    out.x0_mean = m0;
    out.x0_cov = c0;
    Ok(out)
}
