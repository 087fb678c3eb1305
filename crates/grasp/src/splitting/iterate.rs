//! Iterative CPO-PPO (thesis ch. 4, Alg. 6): from the mapped start, CPO (Alg. 4) then PPO
//! (Alg. 5) until both ran fewer than `m` iterations (or `max_outer` rounds). Every accepted
//! step raises `Q`, so the quality profile (Fig. 4.8 / 4.9a) rises monotonically.

use crate::error::Result;
use crate::splitting::context::{Context, SplitState, StageTimes};
use crate::splitting::cpo::{StageResult, StopReason, Workspace, cpo};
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
}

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
    };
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
    out.state = state;
    out.profile = profile;
    Ok(out)
}
