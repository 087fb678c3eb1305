//! Iterative palm-finger optimisation of MDISF (thesis ch. 6, Alg. 8): under fixed correspondences
//! and collision pairs ([`System`]), alternate the palm least squares (6.7)-(6.8) (closed form,
//! [`crate::precision::solve::ppo_step`], with a small damping and a trust region) and the finger
//! box-constrained least squares (6.9)-(6.10): the unconstrained solution clipped to the joint box,
//! then projected-gradient steps with `gamma = 0.1 N_jnt / trace(C^T C)` (capped at
//! `1 / lambda_max(C^T C)`, so every step decreases the objective). IPFO stops when an iteration
//! lowers the error by less than `Delta` and then returns the better of the last two iterates
//! (Alg. 8 lines 10-12 return the previous one).

use dexplan_geometry::robot::HandConfig;
use nalgebra::{DMatrix, DVector, Isometry3};

use crate::error::Result;
use crate::mdisf::hand::MdisfHand;
use crate::mdisf::rows::{RowScratch, System};
use crate::precision::ppo_jpo::apply_palm_step;
use crate::precision::solve::{clamp_step, ppo_step};

/// Buffers of one IPFO thread.
#[derive(Debug, Clone)]
pub struct IpfoScratch {
    /// Link poses of the last evaluation.
    pub poses: Vec<Isometry3<f64>>,
    rows: RowScratch,
    a: DMatrix<f64>,
    c: DMatrix<f64>,
    r0: DVector<f64>,
    ctc: DMatrix<f64>,
    ctb: DVector<f64>,
    tmp: DVector<f64>,
}

impl IpfoScratch {
    /// Buffers for `hand`.
    pub fn new(hand: &MdisfHand) -> Self {
        let nd = hand.hand().num_dofs();
        Self {
            poses: vec![Isometry3::identity(); hand.hand().robot().num_links()],
            rows: RowScratch::new(nd),
            a: DMatrix::zeros(0, 6),
            c: DMatrix::zeros(0, nd),
            r0: DVector::zeros(0),
            ctc: DMatrix::zeros(nd, nd),
            ctb: DVector::zeros(nd),
            tmp: DVector::zeros(nd),
        }
    }
}

/// IPFO's step limits and stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IpfoParams {
    /// `T_max`.
    pub t_max: usize,
    /// `Delta` (m^2).
    pub delta: f64,
    /// Projected-gradient iterations of (6.10).
    pub finger_iterations: usize,
    /// Damping of (6.8) relative to the trace.
    pub damping: f64,
    /// Trust region: largest rotation (rad) and translation (m) of one palm step.
    pub max_rotation: f64,
    /// See `max_rotation`.
    pub max_translation: f64,
}

/// What one IPFO call did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IpfoOutcome {
    /// Error at the start.
    pub start: f64,
    /// Error at the returned configuration.
    pub error: f64,
    /// Palm-finger iterations run.
    pub iterations: usize,
}

/// The objective `||r||^2` of `system` at `config` (poses into `s.poses`).
pub fn objective(hand: &MdisfHand, system: &System, config: &HandConfig, s: &mut IpfoScratch) -> Result<f64> {
    hand.hand().link_poses(config, &mut s.poses)?;
    system.residuals(hand, &s.poses, config.q.as_slice(), &mut s.r0);
    Ok(s.r0.norm_squared())
}

/// One palm step (6.7)-(6.8) from `config`: the new palm pose.
pub fn palm_step(
    hand: &MdisfHand,
    system: &System,
    config: &HandConfig,
    p: &IpfoParams,
    s: &mut IpfoScratch,
) -> Result<Isometry3<f64>> {
    hand.hand().link_poses(config, &mut s.poses)?;
    system.palm_rows(hand, config, &s.poses, &mut s.rows, &mut s.a, &mut s.r0);
    let mut x = ppo_step(&s.a, &s.r0, p.damping);
    clamp_step(&mut x, p.max_rotation, p.max_translation);
    Ok(apply_palm_step(&config.palm, &x, &system.collision.pivot))
}

/// One finger step (6.9)-(6.10) from `config`: the displacement `dq` (inside the joint box).
pub fn finger_step(
    hand: &MdisfHand,
    system: &System,
    config: &HandConfig,
    p: &IpfoParams,
    s: &mut IpfoScratch,
) -> Result<DVector<f64>> {
    hand.hand().link_poses(config, &mut s.poses)?;
    system.finger_rows(hand, config, &s.poses, &mut s.rows, &mut s.c, &mut s.r0)?;
    let (lo, hi) = hand.points().limits();
    let IpfoScratch { c, r0, ctc, ctb, tmp, .. } = s;
    Ok(box_least_squares(c, r0, config.q.as_slice(), (lo, hi), p.finger_iterations, (ctc, ctb, tmp)))
}

/// `argmin ||c dq + r0||^2` subject to `lo <= q + dq <= hi` by (6.10) from the clipped damped
/// unconstrained solution.
fn box_least_squares(
    c: &DMatrix<f64>,
    r0: &DVector<f64>,
    q: &[f64],
    (lo, hi): (&[f64], &[f64]),
    iterations: usize,
    (ctc, ctb, tmp): (&mut DMatrix<f64>, &mut DVector<f64>, &mut DVector<f64>),
) -> DVector<f64> {
    let n = c.ncols();
    c.tr_mul_to(c, ctc);
    c.tr_mul_to(r0, ctb);
    ctb.neg_mut();
    let trace = ctc.trace();
    if trace.is_nan() || trace <= 1e-18 {
        return DVector::zeros(n);
    }
    let mut damped = ctc.clone();
    for i in 0..n {
        damped[(i, i)] += 1e-9 * trace / n as f64 + 1e-15;
    }
    let mut dq = damped.cholesky().map_or_else(|| DVector::zeros(n), |ch| ch.solve(ctb));
    let clip = |dq: &mut DVector<f64>| {
        for i in 0..n {
            dq[i] = dq[i].min(hi[i] - q[i]).max(lo[i] - q[i]);
        }
    };
    clip(&mut dq);
    let gamma = (0.1 * n as f64 / trace).min(1.0 / largest_eigenvalue(ctc, tmp).max(1e-300));
    for _ in 0..iterations {
        // C^T (C dq + r0) = C^T C dq - C^T b.
        ctc.mul_to(&dq, tmp);
        *tmp -= &*ctb;
        dq.axpy(-gamma, tmp, 1.0);
        clip(&mut dq);
    }
    dq
}

/// An upper bound of the largest eigenvalue of the PSD matrix `m` (power iteration, then the
/// Gershgorin bound if smaller): the cap of the gradient step.
fn largest_eigenvalue(m: &DMatrix<f64>, v: &mut DVector<f64>) -> f64 {
    let gershgorin =
        (0..m.nrows()).map(|i| m.row(i).iter().map(|x| x.abs()).sum::<f64>()).fold(0.0, f64::max);
    v.fill(1.0);
    let mut lambda = 0.0;
    for _ in 0..30 {
        let w = m * &*v;
        let norm = w.norm();
        if norm <= 1e-300 {
            return gershgorin;
        }
        lambda = norm / v.norm();
        *v = w / norm;
    }
    // Power iteration approaches from below: leave a margin.
    (1.05 * lambda).min(gershgorin).max(lambda)
}

/// Alg. 8 from `config` (updated in place to the returned iterate).
pub fn ipfo(
    hand: &MdisfHand,
    system: &System,
    config: &mut HandConfig,
    p: &IpfoParams,
    s: &mut IpfoScratch,
) -> Result<IpfoOutcome> {
    let start = objective(hand, system, config, s)?;
    let mut prev = (config.clone(), start);
    let (lo, hi) = hand.points().limits();
    let mut iterations = 0;
    for _ in 0..p.t_max {
        iterations += 1;
        config.palm = palm_step(hand, system, config, p, s)?;
        let dq = finger_step(hand, system, config, p, s)?;
        config.q += dq;
        for d in 0..config.q.len() {
            config.q[d] = config.q[d].clamp(lo[d], hi[d]);
        }
        let e = objective(hand, system, config, s)?;
        if prev.1 - e < p.delta || !e.is_finite() {
            if e > prev.1 || !e.is_finite() {
                *config = prev.0;
                return Ok(IpfoOutcome { start, error: prev.1, iterations });
            }
            return Ok(IpfoOutcome { start, error: e, iterations });
        }
        prev = (config.clone(), e);
    }
    Ok(IpfoOutcome { start, error: prev.1, iterations })
}
