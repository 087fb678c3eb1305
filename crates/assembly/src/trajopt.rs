//! The LQG / iLQG trajectory update at the core of the semi-supervisor
//! (thesis eq. 10.11, solved "by LQG with fixed eta and dynamics"): for
//! time-varying linear dynamics x_{t+1} = A_t x_t + B_t u_t and the cost
//! sum_t 1/2 (x_t' Q x_t + u_t' R u_t) + 1/2 x_T' Q_f x_T, the iLQG backward
//! pass around a nominal trajectory gives feedforward terms k_t and gains
//! K_t; the forward pass applies u_t = u_bar_t + k_t + K_t (x_t - x_bar_t).
//! On a linear-quadratic problem one step reaches the optimum, whose gains
//! are the Riccati recursion's ([`riccati_gains`]).
//! The stochastic, KL-constrained version the semi-supervisor uses is
//! [`crate::supervisor`].

use nalgebra::{DMatrix, DVector};

use crate::error::{AssemblyError, Result};

/// A finite-horizon linear-quadratic problem.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearQuadratic {
    /// A_t, one per step (n x n).
    pub a: Vec<DMatrix<f64>>,
    /// B_t, one per step (n x m).
    pub b: Vec<DMatrix<f64>>,
    /// State cost Q (n x n, symmetric positive semi-definite).
    pub q: DMatrix<f64>,
    /// Control cost R (m x m, symmetric positive definite).
    pub r: DMatrix<f64>,
    /// Final state cost Q_f (n x n).
    pub qf: DMatrix<f64>,
}

/// The result of a trajectory update.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryUpdate {
    /// Feedforward terms k_t.
    pub k: Vec<DVector<f64>>,
    /// Feedback gains K_t.
    pub gains: Vec<DMatrix<f64>>,
    /// The new states x_0..x_T.
    pub states: Vec<DVector<f64>>,
    /// The new controls u_0..u_{T-1}.
    pub controls: Vec<DVector<f64>>,
    /// Cost of the new trajectory.
    pub cost: f64,
}

impl LinearQuadratic {
    fn check(&self) -> Result<(usize, usize)> {
        let n = self.q.nrows();
        let m = self.r.nrows();
        let ok = !self.a.is_empty()
            && self.a.len() == self.b.len()
            && self.a.iter().all(|a| a.shape() == (n, n))
            && self.b.iter().all(|b| b.shape() == (n, m))
            && self.q.shape() == (n, n)
            && self.r.shape() == (m, m)
            && self.qf.shape() == (n, n);
        if ok {
            Ok((n, m))
        } else {
            Err(AssemblyError::invalid("linear-quadratic problem: inconsistent shapes"))
        }
    }

    /// Cost of a trajectory.
    pub fn cost(&self, states: &[DVector<f64>], controls: &[DVector<f64>]) -> f64 {
        let mut c = 0.0;
        for (x, u) in states.iter().zip(controls) {
            c += 0.5 * (x.dot(&(&self.q * x)) + u.dot(&(&self.r * u)));
        }
        if let Some(x) = states.get(controls.len()) {
            c += 0.5 * x.dot(&(&self.qf * x));
        }
        c
    }

    /// States from `x0` under `controls`.
    pub fn rollout(&self, x0: &DVector<f64>, controls: &[DVector<f64>]) -> Vec<DVector<f64>> {
        let mut xs = vec![x0.clone()];
        for (t, u) in controls.iter().enumerate() {
            let next = &self.a[t] * &xs[t] + &self.b[t] * u;
            xs.push(next);
        }
        xs
    }
}

fn solve_spd(m: &DMatrix<f64>, rhs: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    m.clone()
        .cholesky()
        .map(|c| c.solve(rhs))
        .ok_or_else(|| AssemblyError::invalid("Q_uu is not positive definite (R must be positive definite)"))
}

/// The optimal feedback gains K_t (u_t = K_t x_t) by the backward Riccati recursion
/// P_T = Q_f, K_t = -(R + B'PB)^-1 B'PA, P_t = Q + A'P(A + BK).
pub fn riccati_gains(p: &LinearQuadratic) -> Result<Vec<DMatrix<f64>>> {
    p.check()?;
    let mut pm = p.qf.clone();
    let mut gains = vec![DMatrix::zeros(0, 0); p.a.len()];
    for t in (0..p.a.len()).rev() {
        let (a, b) = (&p.a[t], &p.b[t]);
        let btp = b.transpose() * &pm;
        let k = -solve_spd(&(&p.r + &btp * b), &(&btp * a))?;
        pm = &p.q + a.transpose() * &pm * (a + b * &k);
        pm = (&pm + pm.transpose()) * 0.5;
        gains[t] = k;
    }
    Ok(gains)
}

/// One iLQG step around the nominal trajectory (`x0`, `controls`): backward
/// pass on the Q-function expansion, forward pass from `x0`.
pub fn ilqg_step(
    p: &LinearQuadratic,
    x0: &DVector<f64>,
    controls: &[DVector<f64>],
) -> Result<TrajectoryUpdate> {
    let (n, m) = p.check()?;
    if x0.len() != n || controls.len() != p.a.len() || controls.iter().any(|u| u.len() != m) {
        return Err(AssemblyError::invalid("iLQG: x0 or controls do not match the problem"));
    }
    let xs = p.rollout(x0, controls);
    let horizon = controls.len();
    let mut vx = &p.qf * &xs[horizon];
    let mut vxx = p.qf.clone();
    let mut ks = vec![DVector::zeros(m); horizon];
    let mut gains = vec![DMatrix::zeros(m, n); horizon];
    for t in (0..horizon).rev() {
        let (a, b) = (&p.a[t], &p.b[t]);
        let qx = &p.q * &xs[t] + a.transpose() * &vx;
        let qu = &p.r * &controls[t] + b.transpose() * &vx;
        let qxx = &p.q + a.transpose() * &vxx * a;
        let quu = &p.r + b.transpose() * &vxx * b;
        let qux = b.transpose() * &vxx * a;
        let k = -solve_spd(&quu, &DMatrix::from_column_slice(m, 1, qu.as_slice()))?;
        let k = DVector::from_column_slice(k.as_slice());
        let gain = -solve_spd(&quu, &qux)?;
        vx = &qx + gain.transpose() * &quu * &k + gain.transpose() * &qu + qux.transpose() * &k;
        vxx = &qxx + gain.transpose() * &quu * &gain + gain.transpose() * &qux + qux.transpose() * &gain;
        vxx = (&vxx + vxx.transpose()) * 0.5;
        ks[t] = k;
        gains[t] = gain;
    }
    let mut states = vec![x0.clone()];
    let mut new_controls = Vec::with_capacity(horizon);
    for t in 0..horizon {
        let u = &controls[t] + &ks[t] + &gains[t] * (&states[t] - &xs[t]);
        states.push(&p.a[t] * &states[t] + &p.b[t] * &u);
        new_controls.push(u);
    }
    let cost = p.cost(&states, &new_controls);
    Ok(TrajectoryUpdate { k: ks, gains, states, controls: new_controls, cost })
}
