//! A small dense linear-programming solver for the finger-gait LPs (thesis eqs. 9.6 and 9.9).
//!
//! Problem: `max c^T x  s.t.  A x = b,  l <= x <= u`, with `A` dense `m x n` (row-major),
//! every `l_j` finite and `u_j` finite or `+inf`. Method: the two-phase bounded-variable
//! primal simplex on a full tableau (variables shifted to `y = x - l in [0, u - l]`, one
//! artificial per row, phase 1 minimises their sum, phase 2 the objective), Bland's rule
//! against cycling. The gait LPs have `n <= 10`, `m <= 3`: a few pivots, no factorisation.
//!
//! An infeasible problem returns [`LpStatus::Infeasible`] with `x` the phase-1 point: inside
//! the bounds and with the smallest `|A x - b|_1` the simplex reached (the gait planner uses
//! it as the least-violating velocity). The solver owns its scratch buffers: after the first
//! call of a given size a solve does not allocate.

use serde::{Deserialize, Serialize};

use crate::error::{ManipError, Result};

/// Outcome of one solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum LpStatus {
    /// An optimal vertex was found.
    Optimal,
    /// No `x` within the bounds satisfies `A x = b` (x = least-violation point).
    Infeasible,
    /// The objective grows without bound along a feasible ray.
    Unbounded,
    /// The pivot limit was hit (should not happen with Bland's rule; x = last vertex).
    IterationLimit,
}

/// Result summary of [`DenseLp::solve`] (the solution is written into the caller's `x`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LpOutcome {
    /// Status.
    pub status: LpStatus,
    /// `c^T x` at the returned `x`.
    pub objective: f64,
    /// `|A x - b|_1` at the returned `x`.
    pub residual: f64,
    /// Simplex pivots and bound flips of both phases.
    pub iterations: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum VarState {
    Lower,
    Upper,
    Basic,
}

/// The solver (scratch buffers; reuse one per LP shape).
#[derive(Debug, Clone, Default)]
pub struct DenseLp {
    tab: Vec<f64>,
    beta: Vec<f64>,
    basis: Vec<usize>,
    state: Vec<VarState>,
    ub: Vec<f64>,
    cost: Vec<f64>,
    width: usize,
}

const PIVOT_TOL: f64 = 1e-11;

impl DenseLp {
    /// A solver with empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// Solves `max c^T x, A x = b, l <= x <= u` (see the module docs); `a` is row-major
    /// `b.len() x c.len()`. Errors on inconsistent lengths, non-finite data, an infinite
    /// lower bound or `u < l`.
    ///
    /// ```
    /// use dexplan_manip::gaits::lp::{DenseLp, LpStatus};
    /// // max x0 + x1  s.t.  x0 - x1 = 0,  0 <= x <= 1  ->  x = (1, 1).
    /// let mut x = [0.0; 2];
    /// let out = DenseLp::new().solve(&[1.0, 1.0], &[1.0, -1.0], &[0.0], &[0.0; 2], &[1.0; 2], &mut x).unwrap();
    /// assert_eq!(out.status, LpStatus::Optimal);
    /// assert!((x[0] - 1.0).abs() < 1e-12 && (x[1] - 1.0).abs() < 1e-12);
    /// ```
    pub fn solve(
        &mut self,
        c: &[f64],
        a: &[f64],
        b: &[f64],
        lower: &[f64],
        upper: &[f64],
        x: &mut [f64],
    ) -> Result<LpOutcome> {
        let (n, m) = (c.len(), b.len());
        if a.len() != n * m || lower.len() != n || upper.len() != n || x.len() != n {
            return Err(ManipError::invalid(format!(
                "dense LP: {n} costs, {m} rows need a {m}x{n} matrix ({} given), {n} bounds ({}/{}) and \
                 an output of {n} ({})",
                a.len(),
                lower.len(),
                upper.len(),
                x.len()
            )));
        }
        let finite = c.iter().chain(a).chain(b).chain(lower).all(|v| v.is_finite());
        if !finite || upper.iter().zip(lower).any(|(u, l)| u.is_nan() || *u < *l) {
            return Err(ManipError::invalid(
                "dense LP: costs, matrix, right-hand side and lower bounds must be finite, upper >= lower",
            ));
        }
        let w = n + m;
        self.width = w;
        self.tab.clear();
        self.tab.resize(m * w, 0.0);
        self.beta.clear();
        self.basis.clear();
        self.state.clear();
        self.state.resize(w, VarState::Lower);
        self.ub.clear();
        self.ub.extend(upper.iter().zip(lower).map(|(u, l)| u - l));
        self.ub.resize(w, f64::INFINITY);
        // Rows: A y = b - A l, flipped to a non-negative right-hand side; artificial n + i.
        for i in 0..m {
            let row = &a[i * n..(i + 1) * n];
            let rhs = b[i] - row.iter().zip(lower).map(|(v, l)| v * l).sum::<f64>();
            let s = if rhs < 0.0 { -1.0 } else { 1.0 };
            let t = &mut self.tab[i * w..(i + 1) * w];
            for (tj, &v) in t.iter_mut().zip(row) {
                *tj = s * v;
            }
            t[n + i] = 1.0;
            self.beta.push(s * rhs);
            self.basis.push(n + i);
            self.state[n + i] = VarState::Basic;
        }
        let scale_b = 1.0 + self.beta.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let limit = 50 * (w + 1) + 100;
        let mut iterations = 0;
        // Phase 1: minimise the sum of the artificials.
        self.cost.clear();
        self.cost.resize(w, 0.0);
        for v in &mut self.cost[n..] {
            *v = 1.0;
        }
        let mut status = self.simplex(&mut iterations, limit, 1e-12);
        let infeasibility: f64 = (0..m).map(|i| self.value(n + i)).sum();
        if status == LpStatus::Optimal && infeasibility > 1e-9 * scale_b {
            status = LpStatus::Infeasible;
        }
        if status == LpStatus::Optimal {
            self.drive_out_artificials(n);
            for j in n..w {
                self.ub[j] = 0.0;
            }
            let cmax = c.iter().map(|v| v.abs()).fold(0.0, f64::max);
            for (k, v) in self.cost.iter_mut().enumerate() {
                *v = if k < n { -c[k] } else { 0.0 };
            }
            status = self.simplex(&mut iterations, limit, 1e-12 * (1.0 + cmax));
        }
        for (j, xj) in x.iter_mut().enumerate() {
            *xj = (lower[j] + self.value(j)).clamp(lower[j], upper[j]);
        }
        let objective = c.iter().zip(x.iter()).map(|(c, x)| c * x).sum();
        let residual = (0..m)
            .map(|i| {
                (a[i * n..(i + 1) * n].iter().zip(x.iter()).map(|(a, x)| a * x).sum::<f64>() - b[i]).abs()
            })
            .sum();
        Ok(LpOutcome { status, objective, residual, iterations })
    }

    /// Current value of shifted variable `j` (`y_j`).
    fn value(&self, j: usize) -> f64 {
        match self.state[j] {
            VarState::Lower => 0.0,
            VarState::Upper => self.ub[j],
            VarState::Basic => {
                let r = self.basis.iter().position(|&v| v == j).unwrap_or(0);
                self.beta[r]
            }
        }
    }

    /// Bounded-variable primal simplex on the current tableau and `cost` (minimisation).
    fn simplex(&mut self, iterations: &mut usize, limit: usize, dtol: f64) -> LpStatus {
        let (w, m) = (self.width, self.basis.len());
        loop {
            if *iterations >= limit {
                return LpStatus::IterationLimit;
            }
            // Bland: the lowest-index improving non-basic variable enters.
            let mut enter = None;
            for j in 0..w {
                let st = self.state[j];
                if st == VarState::Basic || self.ub[j] == 0.0 {
                    continue;
                }
                let mut d = self.cost[j];
                for i in 0..m {
                    d -= self.cost[self.basis[i]] * self.tab[i * w + j];
                }
                if (st == VarState::Lower && d < -dtol) || (st == VarState::Upper && d > dtol) {
                    enter = Some(j);
                    break;
                }
            }
            let Some(j) = enter else { return LpStatus::Optimal };
            let dir = if self.state[j] == VarState::Lower { 1.0 } else { -1.0 };
            // Ratio test (ties: the lowest basic variable index leaves).
            let mut step = self.ub[j];
            let mut leave: Option<(usize, bool)> = None; // (row, leaves at upper)
            for i in 0..m {
                let alpha = dir * self.tab[i * w + j];
                let bi = self.basis[i];
                let (t, at_upper) = if alpha > PIVOT_TOL {
                    (self.beta[i].max(0.0) / alpha, false)
                } else if alpha < -PIVOT_TOL && self.ub[bi].is_finite() {
                    ((self.ub[bi] - self.beta[i]).max(0.0) / -alpha, true)
                } else {
                    continue;
                };
                let better = match leave {
                    _ if t < step => true,
                    Some((r, _)) => t == step && bi < self.basis[r],
                    None => false,
                };
                if better {
                    step = t;
                    leave = Some((i, at_upper));
                }
            }
            if !step.is_finite() {
                return LpStatus::Unbounded;
            }
            *iterations += 1;
            for i in 0..m {
                self.beta[i] -= dir * self.tab[i * w + j] * step;
            }
            match leave {
                None => {
                    self.state[j] = if dir > 0.0 { VarState::Upper } else { VarState::Lower };
                }
                Some((r, at_upper)) => {
                    let entering_value = if dir > 0.0 { step } else { self.ub[j] - step };
                    let out = self.basis[r];
                    self.state[out] = if at_upper { VarState::Upper } else { VarState::Lower };
                    self.pivot(r, j);
                    self.beta[r] = entering_value;
                }
            }
        }
    }

    /// Gauss-Jordan pivot on `(r, j)`; `j` becomes basic in row `r`.
    fn pivot(&mut self, r: usize, j: usize) {
        let (w, m) = (self.width, self.basis.len());
        let p = self.tab[r * w + j];
        for k in 0..w {
            self.tab[r * w + k] /= p;
        }
        for i in 0..m {
            if i == r {
                continue;
            }
            let f = self.tab[i * w + j];
            if f != 0.0 {
                for k in 0..w {
                    self.tab[i * w + k] -= f * self.tab[r * w + k];
                }
            }
        }
        self.basis[r] = j;
        self.state[j] = VarState::Basic;
    }

    /// After phase 1: replaces basic artificials (value 0) by structural columns where the
    /// row allows; a row with no structural entry is redundant and keeps its artificial.
    fn drive_out_artificials(&mut self, n: usize) {
        let w = self.width;
        for r in 0..self.basis.len() {
            if self.basis[r] < n {
                continue;
            }
            let mut best: Option<(usize, f64)> = None;
            for j in 0..n {
                let v = self.tab[r * w + j].abs();
                if self.state[j] != VarState::Basic && v > 1e-9 && best.is_none_or(|(_, b)| v > b) {
                    best = Some((j, v));
                }
            }
            if let Some((j, _)) = best {
                let value = if self.state[j] == VarState::Upper { self.ub[j] } else { 0.0 };
                let out = self.basis[r];
                self.state[out] = VarState::Lower;
                self.pivot(r, j);
                self.beta[r] = value;
            } else {
                // Numerically redundant row: clear its structural round-off.
                for v in &mut self.tab[r * w..r * w + n] {
                    *v = 0.0;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_only_goes_to_the_signed_bounds() {
        let mut x = [0.0; 3];
        let out = DenseLp::new()
            .solve(&[1.0, -2.0, 0.0], &[], &[], &[-1.0, -1.0, -1.0], &[2.0, 3.0, 1.0], &mut x)
            .unwrap();
        assert_eq!(out.status, LpStatus::Optimal);
        assert_eq!(&x[..2], &[2.0, -1.0]);
        assert!((out.objective - 4.0).abs() < 1e-12);
    }

    #[test]
    fn infeasible_equality_reports_least_violation() {
        // x0 + x1 = 5 with x in [0, 1]^2: best is x = (1, 1), residual 3.
        let mut x = [0.0; 2];
        let out =
            DenseLp::new().solve(&[1.0, 0.0], &[1.0, 1.0], &[5.0], &[0.0; 2], &[1.0; 2], &mut x).unwrap();
        assert_eq!(out.status, LpStatus::Infeasible);
        assert!((out.residual - 3.0).abs() < 1e-12, "{out:?}");
    }

    #[test]
    fn unbounded_ray_is_detected() {
        let mut x = [0.0; 2];
        let out = DenseLp::new()
            .solve(&[1.0, 0.0], &[1.0, -1.0], &[0.0], &[0.0; 2], &[f64::INFINITY; 2], &mut x)
            .unwrap();
        assert_eq!(out.status, LpStatus::Unbounded);
    }

    #[test]
    fn redundant_rows_are_kept_feasible() {
        // Two copies of x0 - x1 = 0 and a zero row 0 = 0.
        let a = [1.0, -1.0, 2.0, -2.0, 0.0, 0.0];
        let mut x = [0.0; 2];
        let out =
            DenseLp::new().solve(&[1.0, 2.0], &a, &[0.0, 0.0, 0.0], &[-1.0; 2], &[0.5; 2], &mut x).unwrap();
        assert_eq!(out.status, LpStatus::Optimal);
        assert!((x[0] - 0.5).abs() < 1e-12 && (x[1] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn bad_input_is_an_error() {
        let mut x = [0.0; 2];
        let mut lp = DenseLp::new();
        assert!(lp.solve(&[1.0, 0.0], &[1.0], &[0.0], &[0.0; 2], &[1.0; 2], &mut x).is_err());
        assert!(lp.solve(&[1.0, 0.0], &[], &[], &[f64::NEG_INFINITY, 0.0], &[1.0; 2], &mut x).is_err());
        assert!(lp.solve(&[1.0, 0.0], &[], &[], &[0.0; 2], &[1.0, -1.0], &mut x).is_err());
    }
}
