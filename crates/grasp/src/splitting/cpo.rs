//! Contact point optimisation, CPO (thesis ch. 4, Alg. 4): with the palm fixed, the tangent step
//! of (4.3) by the projected gradient (4.4), `d_0 = (I - A^T (A A^T)^-1 A) grad_x Q` with
//! `A = [n^T(c), 0; -I, J_q2c]` and `x = [c; q]`, scaled to the trust region `sigma_cpo` (or
//! line-searched over the projected quality), then the nonlinear projection: the nearest cloud
//! point `c_ref` of `c + d_c*`, tracked by the stiffness controller
//! `qdot = J_q2c^-1 K_cpo (c_ref - f)`, `q_des = q + qdot T_s`, and the new contacts as the
//! nearest cloud points of the fingertips. A step is accepted while it raises `Q` by more than
//! `delta_c`, keeps the fingertip normals aligned (`gamma`) and adds no collision.

use nalgebra::{DMatrix, DVector, Point3, Vector3};

use crate::error::Result;
use crate::splitting::context::{Context, Lap, SplitState, StageTimes};
use crate::splitting::fingers::{Tips, damped_solve, damped_spd_solve};

/// Why a stage stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The projected gradient vanished.
    Converged,
    /// The quality increment was at most `delta`.
    NoGain,
    /// A fingertip normal left the `gamma` cone.
    Misaligned,
    /// The step collided.
    Collision,
    /// `M` iterations ran.
    MaxIterations,
}

impl StopReason {
    /// Why a rejected step stopped a stage: collision first, then misalignment, else no gain.
    pub(crate) fn rejected(collide: bool, misaligned: bool) -> Self {
        if collide {
            Self::Collision
        } else if misaligned {
            Self::Misaligned
        } else {
            Self::NoGain
        }
    }
}

/// Outcome of one CPO or PPO call.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageResult {
    /// Accepted iterations (`it_cpo` / `it_ppo`).
    pub iterations: usize,
    /// Tangent searches run (accepted plus the refused last one).
    pub searches: usize,
    /// Time breakdown.
    pub times: StageTimes,
    /// Why it stopped.
    pub stop: StopReason,
}

/// Buffers of one splitting run.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// Fingertips of the current state.
    pub cur: Tips,
    /// Fingertips of a trial state.
    pub trial: Tips,
    /// Supervoxel depth bound of the run (see [`Context::collides`]).
    pub depth_bound: f64,
    /// Misalignment bounds of the run (see [`Context::misaligned`]).
    pub mis_bounds: Vec<f64>,
}

/// A projected trial state.
struct Trial {
    q: DVector<f64>,
    c: Vec<Point3<f64>>,
    n: Vec<Vector3<f64>>,
    quality: f64,
    n_f: Vec<Vector3<f64>>,
}

/// The tangent step `d_0` of (4.4) for state `x = [c; q]` (length `3F + n_dof`).
pub fn tangent_direction(ctx: &Context, state: &SplitState, jac: &DMatrix<f64>) -> DVector<f64> {
    let nf = state.c.len();
    let nd = state.config.q.len();
    let mut grad = DVector::zeros(3 * nf + nd);
    let mut gc = vec![Vector3::zeros(); nf];
    ctx.hand.objective().grad_c(&state.c, &mut gc);
    for (i, g) in gc.iter().enumerate() {
        grad.rows_mut(3 * i, 3).copy_from(g);
    }
    ctx.hand.objective().grad_q(state.config.q.as_slice(), grad.rows_mut(3 * nf, nd).as_mut_slice());
    let mut a = DMatrix::zeros(4 * nf, 3 * nf + nd);
    for i in 0..nf {
        for k in 0..3 {
            a[(i, 3 * i + k)] = state.n[i][k];
            a[(nf + 3 * i + k, 3 * i + k)] = -1.0;
        }
        a.view_mut((nf + 3 * i, 3 * nf), (3, nd)).copy_from(&jac.rows(3 * i, 3));
    }
    let y = damped_spd_solve(&a * a.transpose(), &(&a * &grad), ctx.settings.damping);
    grad - a.transpose() * y
}

/// Runs Alg. 4 from `state` (palm fixed); appends the accepted qualities to `profile`.
pub fn cpo(
    ctx: &Context,
    state: &mut SplitState,
    ws: &mut Workspace,
    profile: &mut Vec<f64>,
) -> Result<StageResult> {
    let s = ctx.settings;
    let nf = state.c.len();
    let mut times = StageTimes::default();
    let mut lap = Lap::start();
    let mut out = StageResult { iterations: 0, searches: 0, times, stop: StopReason::MaxIterations };
    while out.iterations < s.max_inner {
        out.searches += 1;
        ctx.hand.tips(&state.config, &state.tip_points, &mut ws.cur)?;
        let d0 = tangent_direction(ctx, state, &ws.cur.jac);
        let norm = d0.norm();
        times.tangent += lap.lap();
        if norm.is_nan() || norm <= 1e-12 {
            out.stop = StopReason::Converged;
            break;
        }
        let full = s.sigma_cpo / norm;
        let alphas: &[f64] = if s.line_search { &[1.0, 0.5, 0.25, 0.125] } else { &[1.0] };
        let mut best: Option<Trial> = None;
        for &frac in alphas {
            let t = project(ctx, state, &d0, frac * full, ws)?;
            if best.as_ref().is_none_or(|b| t.quality > b.quality) {
                best = Some(t);
            }
        }
        let Some(t) = best else { break };
        let gain = t.quality - state.quality;
        let misaligned = ctx.misaligned(&ws.mis_bounds, &t.n_f, &t.n);
        times.projection += lap.lap();
        let trial_config = dexplan_geometry::robot::HandConfig { palm: state.config.palm, q: t.q.clone() };
        let (collide, _) = ctx.collides(ws.depth_bound, &trial_config, &mut ws.trial)?;
        times.collision += lap.lap();
        if gain <= s.delta_c || misaligned || collide {
            out.stop = StopReason::rejected(collide, misaligned);
            break;
        }
        state.config.q = t.q;
        state.c = t.c;
        state.n = t.n;
        state.quality = t.quality;
        ctx.hand.select_tip_points(&ws.trial.poses, &state.c, &state.n, &mut state.tip_points);
        profile.push(state.quality);
        out.iterations += 1;
        debug_assert_eq!(state.c.len(), nf);
    }
    out.times = times;
    Ok(out)
}

/// Alg. 4 lines 4-6: nearest reference contacts of `c + alpha d_c`, tracked for one step.
fn project(
    ctx: &Context,
    state: &SplitState,
    d0: &DVector<f64>,
    alpha: f64,
    ws: &mut Workspace,
) -> Result<Trial> {
    let s = ctx.settings;
    let nf = state.c.len();
    let mut e = DVector::zeros(3 * nf);
    for i in 0..nf {
        let target = state.c[i] + d0.fixed_rows::<3>(3 * i) * alpha;
        let (c_ref, _) = ctx.nearest(&target);
        e.fixed_rows_mut::<3>(3 * i).copy_from(&((c_ref - ws.cur.f[i]) * s.k_cpo));
    }
    let qdot = damped_solve(&ws.cur.jac, &e, s.damping);
    let mut q = &state.config.q + qdot * s.t_s;
    ctx.hand.clamp(&mut q);
    let config = dexplan_geometry::robot::HandConfig { palm: state.config.palm, q };
    ctx.hand.fingertips(&config, &state.tip_points, &mut ws.trial)?;
    let (c, n): (Vec<_>, Vec<_>) = ws.trial.f.iter().map(|f| ctx.nearest(f)).unzip();
    let quality = ctx.quality(&c, config.q.as_slice());
    Ok(Trial { q: config.q, c, n, quality, n_f: ws.trial.n_f.clone() })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tangent_direction_satisfies_the_linearised_constraints() {
        // Checked on a real hand in the integration tests; here the algebra of (4.4) alone:
        // A d_0 = 0 for a random A and gradient.
        let a = DMatrix::from_fn(4, 7, |i, j| ((i * 7 + j) as f64 * 0.37).sin());
        let g = DVector::from_fn(7, |i, _| (i as f64 * 1.3).cos());
        let y = damped_spd_solve(&a * a.transpose(), &(&a * &g), 1e-12);
        let d0 = &g - a.transpose() * y;
        assert!((&a * &d0).norm() < 1e-9 * g.norm());
        assert!(d0.dot(&g) > 0.0, "an ascent direction");
    }
}
