//! Optimisers over a flat parameter vector (Adam, SGD with momentum) and
//! gradient clipping by global norm.

use crate::NnError;

/// A first-order optimiser: one step of `params` along `grad` (same length).
pub trait Optimizer {
    /// Updates `params` in place from `grad`. Never allocates after the first call.
    fn step(&mut self, params: &mut [f64], grad: &[f64]);
}

/// Adam (Kingma & Ba 2015) with bias correction.
#[derive(Clone, Debug, PartialEq)]
pub struct Adam {
    /// Step size alpha (default 1e-3).
    pub learning_rate: f64,
    /// First-moment decay beta1 (default 0.9).
    pub beta1: f64,
    /// Second-moment decay beta2 (default 0.999).
    pub beta2: f64,
    /// Denominator guard epsilon (default 1e-8).
    pub epsilon: f64,
    m: Vec<f64>,
    v: Vec<f64>,
    t: u64,
}

impl Adam {
    /// Adam with step size `learning_rate` and the usual defaults for the rest.
    pub fn new(learning_rate: f64) -> Result<Self, NnError> {
        if !(learning_rate.is_finite() && learning_rate > 0.0) {
            return Err(NnError::Invalid(format!(
                "learning rate must be finite and > 0, got {learning_rate}"
            )));
        }
        Ok(Self {
            learning_rate,
            beta1: 0.9,
            beta2: 0.999,
            epsilon: 1e-8,
            m: Vec::new(),
            v: Vec::new(),
            t: 0,
        })
    }

    /// Steps taken so far.
    pub fn steps(&self) -> u64 {
        self.t
    }

    /// The moment estimates (m, v) and step count, for checkpoints.
    pub fn moments(&self) -> (&[f64], &[f64], u64) {
        (&self.m, &self.v, self.t)
    }

    /// Restores moment estimates and step count saved by [`Adam::moments`].
    pub fn set_moments(&mut self, m: &[f64], v: &[f64], t: u64) -> Result<(), NnError> {
        if m.len() != v.len() {
            return Err(NnError::Invalid(format!(
                "Adam moments of different lengths ({} and {})",
                m.len(),
                v.len()
            )));
        }
        self.m = m.to_vec();
        self.v = v.to_vec();
        self.t = t;
        Ok(())
    }
}

impl Optimizer for Adam {
    fn step(&mut self, params: &mut [f64], grad: &[f64]) {
        if self.m.len() != params.len() {
            self.m = vec![0.0; params.len()];
            self.v = vec![0.0; params.len()];
            self.t = 0;
        }
        self.t += 1;
        let (b1, b2) = (self.beta1, self.beta2);
        let t = self.t as i32;
        let step = self.learning_rate / (1.0 - b1.powi(t));
        let v_corr = 1.0 / (1.0 - b2.powi(t));
        for (((p, g), m), v) in params.iter_mut().zip(grad).zip(&mut self.m).zip(&mut self.v) {
            *m = b1 * *m + (1.0 - b1) * g;
            *v = b2 * *v + (1.0 - b2) * g * g;
            *p -= step * *m / ((*v * v_corr).sqrt() + self.epsilon);
        }
    }
}

/// Stochastic gradient descent with optional (heavy-ball) momentum.
#[derive(Clone, Debug, PartialEq)]
pub struct Sgd {
    /// Step size.
    pub learning_rate: f64,
    /// Momentum coefficient in [0, 1) (0: plain SGD).
    pub momentum: f64,
    velocity: Vec<f64>,
}

impl Sgd {
    /// SGD with step size `learning_rate` and `momentum`.
    pub fn new(learning_rate: f64, momentum: f64) -> Result<Self, NnError> {
        if !(learning_rate.is_finite() && learning_rate > 0.0 && (0.0..1.0).contains(&momentum)) {
            return Err(NnError::Invalid(format!(
                "SGD needs a finite learning rate > 0 and momentum in [0, 1), got {learning_rate} and {momentum}"
            )));
        }
        Ok(Self { learning_rate, momentum, velocity: Vec::new() })
    }
}

impl Optimizer for Sgd {
    fn step(&mut self, params: &mut [f64], grad: &[f64]) {
        if self.velocity.len() != params.len() {
            self.velocity = vec![0.0; params.len()];
        }
        for ((p, g), u) in params.iter_mut().zip(grad).zip(&mut self.velocity) {
            *u = self.momentum * *u + g;
            *p -= self.learning_rate * *u;
        }
    }
}

/// Scales `grad` so that its Euclidean norm is at most `max_norm`; returns the norm before
/// clipping. A non-finite gradient is zeroed (the step is skipped rather than poisoning the
/// parameters).
pub fn clip_grad_norm(grad: &mut [f64], max_norm: f64) -> f64 {
    let norm = grad.iter().map(|g| g * g).sum::<f64>().sqrt();
    if !norm.is_finite() {
        grad.fill(0.0);
    } else if norm > max_norm {
        let s = max_norm / norm;
        grad.iter_mut().for_each(|g| *g *= s);
    }
    norm
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn adam_first_step_moves_each_parameter_by_the_learning_rate() {
        let mut adam = Adam::new(0.1).unwrap();
        let mut p = [1.0, -2.0, 0.5];
        adam.step(&mut p, &[3.0, -0.01, 0.0]);
        assert!((p[0] - 0.9).abs() < 1e-9 && (p[1] + 1.9).abs() < 1e-6 && p[2] == 0.5);
    }

    #[test]
    fn sgd_with_momentum_accumulates() {
        let mut sgd = Sgd::new(0.5, 0.5).unwrap();
        let mut p = [0.0];
        sgd.step(&mut p, &[1.0]);
        sgd.step(&mut p, &[1.0]);
        assert_eq!(p[0], -0.5 - 0.75);
        assert!(Sgd::new(0.1, 1.0).is_err());
    }

    #[test]
    fn clipping_bounds_the_global_norm() {
        let mut g = [3.0, 4.0];
        assert_eq!(clip_grad_norm(&mut g, 1.0), 5.0);
        assert!((g[0] - 0.6).abs() < 1e-15 && (g[1] - 0.8).abs() < 1e-15);
        let mut small = [0.1, 0.1];
        clip_grad_norm(&mut small, 1.0);
        assert_eq!(small, [0.1, 0.1]);
        let mut bad = [f64::NAN, 1.0];
        clip_grad_norm(&mut bad, 1.0);
        assert_eq!(bad, [0.0, 0.0]);
    }
}
