//! Linear-Gaussian controllers p(u_t | x_t) = N(K_t x_t + k_t, S_t), the
//! trajectory distributions of the semi-supervisor (thesis eqs. 10.8-10.12),
//! and the quadratic cost expansion the LQG update optimises.
//!
//! - [`LinearGaussianController::linearize`]: Alg. 10 line 8, the actor
//!   u_theta linearised about the samples' mean states (K_t = du/dx by
//!   backpropagation), with exploration covariance sigma^2 I.
//! - [`CostExpansion::fit`]: second-order expansion of a smooth task cost
//!   l(x, u) about the mean trajectory by central differences, its Hessian
//!   projected onto the positive semi-definite cone.

use dexplan_nn::{Grads, Mlp};
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use serde::{Deserialize, Serialize};

use crate::error::{AssemblyError, Result};

/// p(u_t | x_t) = N(K_t x_t + k_t, S_t) for t = 0..T-1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinearGaussianController {
    /// K_t (m x n).
    pub gains: Vec<DMatrix<f64>>,
    /// k_t (m).
    pub k: Vec<DVector<f64>>,
    /// S_t (m x m, positive definite).
    pub cov: Vec<DMatrix<f64>>,
}

impl LinearGaussianController {
    /// Horizon T.
    pub fn horizon(&self) -> usize {
        self.k.len()
    }

    /// The mean action at step `t` (clamped to the last step beyond the horizon).
    pub fn mean(&self, t: usize, x: &DVector<f64>) -> DVector<f64> {
        let t = t.min(self.horizon().saturating_sub(1));
        &self.gains[t] * x + &self.k[t]
    }

    /// A sample K x + k + chol(S) xi for standard normal `xi` (m values).
    pub fn sample(&self, t: usize, x: &DVector<f64>, xi: &[f64]) -> Result<DVector<f64>> {
        let t = t.min(self.horizon().saturating_sub(1));
        let l = self.cov[t]
            .clone()
            .cholesky()
            .ok_or_else(|| AssemblyError::invalid("controller covariance is not positive definite"))?;
        Ok(self.mean(t, x) + l.l() * DVector::from_column_slice(xi))
    }

    /// The actor linearised about `means` (x_0..x_{T-1}), covariance sigma^2 I.
    pub fn linearize(actor: &Mlp, means: &[DVector<f64>], sigma: f64) -> Result<Self> {
        let (n, m) = (actor.inputs(), actor.outputs());
        if !(sigma.is_finite() && sigma > 0.0) {
            return Err(AssemblyError::invalid(format!("controller sigma must be > 0, got {sigma}")));
        }
        let mut ws = actor.workspace(1);
        let mut out = Self { gains: Vec::new(), k: Vec::new(), cov: Vec::new() };
        let mut e = vec![0.0; m];
        for x in means {
            if x.len() != n {
                return Err(AssemblyError::invalid("linearize: state size differs from the actor's inputs"));
            }
            let u = DVector::from_column_slice(actor.forward(x.as_slice(), 1, &mut ws)?);
            let mut jac = DMatrix::zeros(m, n);
            for j in 0..m {
                e.iter_mut().enumerate().for_each(|(i, v)| *v = f64::from(u8::from(i == j)));
                actor.forward(x.as_slice(), 1, &mut ws)?;
                actor.backward(x.as_slice(), &e, &mut ws, Grads::Input)?;
                for (i, g) in ws.input_grad().iter().enumerate() {
                    jac[(j, i)] = *g;
                }
            }
            out.k.push(&u - &jac * x);
            out.gains.push(jac);
            out.cov.push(DMatrix::identity(m, m) * (sigma * sigma));
        }
        Ok(out)
    }
}

/// l(z) ~ l0 + g'(z - z_bar) + 1/2 (z - z_bar)' H (z - z_bar), z = [x; u], per step.
#[derive(Debug, Clone, PartialEq)]
pub struct CostExpansion {
    /// Expansion points z_bar_t.
    pub at: Vec<DVector<f64>>,
    /// l(z_bar_t).
    pub value: Vec<f64>,
    /// Gradients g_t.
    pub grad: Vec<DVector<f64>>,
    /// PSD Hessians H_t.
    pub hess: Vec<DMatrix<f64>>,
}

impl CostExpansion {
    /// Expands `cost(x, u)` about the mean states and controls (T each).
    pub fn fit(
        cost: &dyn Fn(&[f64], &[f64]) -> f64,
        states: &[DVector<f64>],
        controls: &[DVector<f64>],
    ) -> Result<Self> {
        let mut out = Self { at: Vec::new(), value: Vec::new(), grad: Vec::new(), hess: Vec::new() };
        for (x, u) in states.iter().zip(controls) {
            let n = x.len();
            let z = DVector::from_iterator(n + u.len(), x.iter().chain(u.iter()).copied());
            let d = z.len();
            let f = |z: &DVector<f64>| cost(&z.as_slice()[..n], &z.as_slice()[n..]);
            let l0 = f(&z);
            if !l0.is_finite() {
                return Err(AssemblyError::invalid("cost expansion: the cost is not finite"));
            }
            let h: Vec<f64> = z.iter().map(|v| 1e-3 * (1.0 + v.abs())).collect();
            let shifted = |i: usize, si: f64, j: usize, sj: f64| {
                let mut p = z.clone();
                p[i] += si * h[i];
                p[j] += sj * h[j];
                f(&p)
            };
            let mut g = DVector::zeros(d);
            let mut hs = DMatrix::zeros(d, d);
            for i in 0..d {
                let (fp, fm) = (shifted(i, 1.0, i, 0.0), shifted(i, -1.0, i, 0.0));
                g[i] = (fp - fm) / (2.0 * h[i]);
                hs[(i, i)] = (fp - 2.0 * l0 + fm) / (h[i] * h[i]);
                for j in 0..i {
                    let v = (shifted(i, 1.0, j, 1.0) - shifted(i, 1.0, j, -1.0) - shifted(i, -1.0, j, 1.0)
                        + shifted(i, -1.0, j, -1.0))
                        / (4.0 * h[i] * h[j]);
                    hs[(i, j)] = v;
                    hs[(j, i)] = v;
                }
            }
            out.at.push(z);
            out.value.push(l0);
            out.grad.push(g);
            out.hess.push(psd(&hs));
        }
        Ok(out)
    }

    /// Horizon T.
    pub fn horizon(&self) -> usize {
        self.at.len()
    }
}

/// The nearest positive semi-definite matrix (negative eigenvalues set to 0).
pub(crate) fn psd(m: &DMatrix<f64>) -> DMatrix<f64> {
    let sym = (m + m.transpose()) * 0.5;
    let eig = SymmetricEigen::new(sym);
    let vals = eig.eigenvalues.map(|v| if v.is_finite() { v.max(0.0) } else { 0.0 });
    &eig.eigenvectors * DMatrix::from_diagonal(&vals) * eig.eigenvectors.transpose()
}
