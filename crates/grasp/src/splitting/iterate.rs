//! Iterative CPO-PPO (thesis ch. 4, Alg. 6): from the mapped start, CPO (Alg. 4) then PPO
//! (Alg. 5) until both ran fewer than `m` iterations (or `max_outer` rounds). Every accepted
//! step raises `Q`, so the quality profile (Fig. 4.8 / 4.9a) rises monotonically. A final
//! seating (not in the thesis) closes the tracking lag of the last steps: Gauss-Newton steps on
//! the palm translation and the joints moving the fingertips onto their contacts, kept while they add no collision and leave `Q` no
//! lower than at the start (the millimetre moves are exempt from the `gamma` test).

use crate::error::Result;
use crate::splitting::context::{Context, SplitState, StageTimes};
use crate::splitting::cpo::{StageResult, StopReason, Workspace, cpo};
use crate::splitting::fingers::damped_solve;
use crate::splitting::ppo::ppo;

/// One run of Alg. 6.
#[derive(Debug, Clone, PartialEq)]
pub struct IterateResult {
    /// The final state.
    pub state: SplitState,
    /// Outer iterations (`#Iters` of Table 4.1).
    pub outer: usize,
    /// Accepted CPO / PPO iterations (`#CPO/PPO` of Table 4.1).
    pub cpo_iterations: usize,
    /// See `cpo_iterations`.
    pub ppo_iterations: usize,
    /// Tangent searches run by CPO / PPO (accepted ones plus each stage's refused last one).
    pub cpo_searches: usize,
    /// See `cpo_searches`.
    pub ppo_searches: usize,
    /// CPO time breakdown (Table 4.2 row).
    pub cpo_times: StageTimes,
    /// PPO time breakdown.
    pub ppo_times: StageTimes,
    /// `Q` at the start and after every accepted step.
    pub profile: Vec<f64>,
    /// Why the last CPO and PPO stopped.
    pub last_stops: [StopReason; 2],
    /// Seating iterations kept.
    pub seating: usize,
}

/// Seating iterations at most.
pub const SEAT_ITERATIONS: usize = 5;

/// Runs Alg. 6 from `start` (the `Map`ped parallel grasp).
pub fn iterate(ctx: &Context, start: SplitState, ws: &mut Workspace) -> Result<IterateResult> {
    let mut state = start;
    let mut profile = vec![state.quality];
    let depth = ctx.voxels.depth_of(ctx.hand, &state.config, &mut ws.cur.poses)?;
    ws.depth_bound = depth.max(ctx.voxels.tolerance()) + 1e-9;
    ctx.hand.fingertips(&state.config, &state.tip_points, &mut ws.cur)?;
    ws.mis_bounds = ctx.alignment_bounds(&ws.cur.n_f, &state.n);
    let mut out = IterateResult {
        state: state.clone(),
        outer: 0,
        cpo_iterations: 0,
        ppo_iterations: 0,
        cpo_searches: 0,
        ppo_searches: 0,
        cpo_times: StageTimes::default(),
        ppo_times: StageTimes::default(),
        profile: Vec::new(),
        last_stops: [StopReason::MaxIterations; 2],
        seating: 0,
    };
    let start_quality = state.quality;
    let add = |total: &mut usize, searches: &mut usize, times: &mut StageTimes, r: &StageResult| {
        *total += r.iterations;
        *searches += r.searches;
        times.add(&r.times);
    };
    while out.outer < ctx.settings.max_outer {
        out.outer += 1;
        let c = cpo(ctx, &mut state, ws, &mut profile)?;
        add(&mut out.cpo_iterations, &mut out.cpo_searches, &mut out.cpo_times, &c);
        let p = ppo(ctx, &mut state, ws, &mut profile)?;
        add(&mut out.ppo_iterations, &mut out.ppo_searches, &mut out.ppo_times, &p);
        out.last_stops = [c.stop, p.stop];
        if c.iterations < ctx.settings.m && p.iterations < ctx.settings.m {
            break;
        }
    }
    out.seating = seat(ctx, &mut state, start_quality, ws)?;
    out.state = state;
    out.profile = profile;
    Ok(out)
}

/// Gauss-Newton steps on the palm translation and the joints moving the fingertips onto their
/// fixed contacts; returns the steps kept.
fn seat(ctx: &Context, state: &mut SplitState, floor: f64, ws: &mut Workspace) -> Result<usize> {
    let nf = state.c.len();
    let nd = state.config.q.len();
    let mut kept = 0;
    let mut jac = nalgebra::DMatrix::zeros(3 * nf, 3 + nd);
    for _ in 0..SEAT_ITERATIONS {
        ctx.hand.tips(&state.config, &state.tip_points, &mut ws.cur)?;
        let mut e = nalgebra::DVector::zeros(3 * nf);
        for i in 0..nf {
            e.fixed_rows_mut::<3>(3 * i).copy_from(&(state.c[i] - ws.cur.f[i]));
            jac.view_mut((3 * i, 0), (3, 3)).copy_from(&nalgebra::Matrix3::identity());
        }
        jac.view_mut((0, 3), (3 * nf, nd)).copy_from(&ws.cur.jac);
        let before = e.norm();
        let step = damped_solve(&jac, &e, ctx.settings.damping);
        let mut q = &state.config.q + step.rows(3, nd);
        ctx.hand.clamp(&mut q);
        let palm = nalgebra::Translation3::from(step.fixed_rows::<3>(0).into_owned()) * state.config.palm;
        let trial = dexplan_geometry::robot::HandConfig { palm, q };
        ctx.hand.fingertips(&trial, &state.tip_points, &mut ws.trial)?;
        let after = ws.trial.f.iter().zip(&state.c).map(|(f, c)| (f - c).norm_squared()).sum::<f64>().sqrt();
        let quality = ctx.quality(&state.c, trial.q.as_slice());
        let (collide, _) = ctx.collides(ws.depth_bound, &trial, &mut ws.trial)?;
        if after.is_nan() || after >= before || quality < floor || collide {
            break;
        }
        state.config = trial;
        state.quality = quality;
        kept += 1;
    }
    Ok(kept)
}
