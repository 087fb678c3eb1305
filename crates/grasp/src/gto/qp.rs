//! One convexified step of GTO (thesis eq. 6.17) as a QP in clarabel.
//!
//! Variables: the joint steps `dq_s` of the interior waypoints (6.17d fixes the first and the
//! last) and one slack `t_r >= 0` per distance row, with `t_r >= d_safe - (sd_r + g_r^T dq_s)`,
//! so that `c sum t_r^2` is the squared hinge penalty `c E_col` (6.15)-(6.16). Cost: the
//! smoothness (6.17a) `sum_s ||q_{s+1} + dq_{s+1} - q_s - dq_s||^2 + c sum t_r^2`. Constraints:
//! the step bound (6.17b) per DOF, the joint limits (6.17c) and the trust region (6.17e), the
//! last two merged into one box per variable.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus};
use nalgebra::DVector;

use super::distance::DistanceRow;
use crate::error::{GraspError, Result};

/// The fixed data of every step of one trajectory.
#[derive(Debug, Clone)]
pub struct StepBounds<'a> {
    /// `Delta_q` per DOF.
    pub delta_q: &'a [f64],
    /// `Delta_delta_q` per DOF.
    pub trust: &'a [f64],
    /// `q_min`, `q_max` per DOF.
    pub limits: (&'a [f64], &'a [f64]),
    /// `d_safe` (m).
    pub d_safe: f64,
}

/// Builds a CSC matrix from `(row, col, value)` triplets with unique positions.
fn csc(rows: usize, cols: usize, mut trip: Vec<(usize, usize, f64)>) -> CscMatrix<f64> {
    trip.sort_by_key(|&(r, c, _)| (c, r));
    let mut colptr = vec![0usize; cols + 1];
    let mut rowval = Vec::with_capacity(trip.len());
    let mut nzval = Vec::with_capacity(trip.len());
    for &(r, c, v) in &trip {
        colptr[c + 1] += 1;
        rowval.push(r);
        nzval.push(v);
    }
    for c in 0..cols {
        colptr[c + 1] += colptr[c];
    }
    CscMatrix::new(rows, cols, colptr, rowval, nzval)
}

/// Solves (6.17) around the waypoints `q` with the distance rows `rows` and penalty `c`; returns
/// the steps of every waypoint (zero at both ends), or `None` when clarabel reports no solution.
#[allow(clippy::needless_range_loop)] // waypoint and DOF indices address several arrays at once
pub fn solve_step(
    q: &[DVector<f64>],
    rows: &[DistanceRow],
    c: f64,
    b: &StepBounds<'_>,
) -> Result<Option<Vec<DVector<f64>>>> {
    let s_count = q.len();
    let n = q.first().map_or(0, |v| v.len());
    let interior = s_count.saturating_sub(2);
    let nd = interior * n;
    let nv = nd + rows.len();
    // Variable index of DOF d at waypoint s (1..S-1), None at the fixed ends.
    let var = |s: usize, d: usize| (s >= 1 && s + 1 < s_count).then(|| (s - 1) * n + d);
    // P (upper triangle) and q of (1/2) x^T P x + q^T x.
    let mut p_trip = Vec::new();
    let mut lin = vec![0.0; nv];
    for s in 0..s_count - 1 {
        for d in 0..n {
            let step = q[s + 1][d] - q[s][d];
            let (a, bv) = (var(s, d), var(s + 1, d));
            // ||step + x_b - x_a||^2: Hessian 2 [[1, -1], [-1, 1]], gradient 2 step [-1, 1].
            if let Some(a) = a {
                p_trip.push((a, a, 2.0));
                lin[a] -= 2.0 * step;
            }
            if let Some(bv) = bv {
                p_trip.push((bv, bv, 2.0));
                lin[bv] += 2.0 * step;
            }
            if let (Some(a), Some(bv)) = (a, bv) {
                p_trip.push((a.min(bv), a.max(bv), -2.0));
            }
        }
    }
    // Merge the duplicated diagonal entries.
    p_trip.sort_by_key(|&(r, c, _)| (c, r));
    let mut merged: Vec<(usize, usize, f64)> = Vec::with_capacity(p_trip.len());
    for t in p_trip {
        match merged.last_mut() {
            Some(last) if last.0 == t.0 && last.1 == t.1 => last.2 += t.2,
            _ => merged.push(t),
        }
    }
    for r in 0..rows.len() {
        merged.push((nd + r, nd + r, 2.0 * c));
    }
    let p = csc(nv, nv, merged);
    // A x <= b (nonnegative cone on b - A x).
    let mut a_trip = Vec::new();
    let mut rhs = Vec::new();
    let mut push_row = |entries: &[(usize, f64)], bound: f64, a_trip: &mut Vec<(usize, usize, f64)>| {
        let r = rhs.len();
        for &(col, v) in entries {
            a_trip.push((r, col, v));
        }
        rhs.push(bound);
    };
    for (r, row) in rows.iter().enumerate() {
        let t = nd + r;
        // -g^T dq - t <= sd - d_safe.
        let mut e: Vec<(usize, f64)> = Vec::with_capacity(n + 1);
        if let Some(base) = var(row.sample, 0) {
            e.extend(
                row.gradient.iter().enumerate().filter(|(_, g)| **g != 0.0).map(|(d, g)| (base + d, -g)),
            );
        }
        e.push((t, -1.0));
        push_row(&e, row.sd - b.d_safe, &mut a_trip);
        push_row(&[(t, -1.0)], 0.0, &mut a_trip);
    }
    for s in 0..s_count - 1 {
        for d in 0..n {
            let step = q[s + 1][d] - q[s][d];
            let (a, bv) = (var(s, d), var(s + 1, d));
            if a.is_none() && bv.is_none() {
                continue;
            }
            let mut plus = Vec::with_capacity(2);
            let mut minus = Vec::with_capacity(2);
            if let Some(bv) = bv {
                plus.push((bv, 1.0));
                minus.push((bv, -1.0));
            }
            if let Some(a) = a {
                plus.push((a, -1.0));
                minus.push((a, 1.0));
            }
            push_row(&plus, b.delta_q[d] - step, &mut a_trip);
            push_row(&minus, b.delta_q[d] + step, &mut a_trip);
        }
    }
    for s in 1..s_count.saturating_sub(1) {
        for d in 0..n {
            let v = var(s, d).expect("interior");
            let hi = b.trust[d].min(b.limits.1[d] - q[s][d]).max(0.0);
            let lo = (-b.trust[d]).max(b.limits.0[d] - q[s][d]).min(0.0);
            push_row(&[(v, 1.0)], hi, &mut a_trip);
            push_row(&[(v, -1.0)], -lo, &mut a_trip);
        }
    }
    let m = rhs.len();
    let a = csc(m, nv, a_trip);
    let cones = [NonnegativeConeT(m)];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(100)
        .tol_gap_abs(1e-7)
        .tol_gap_rel(1e-7)
        .tol_feas(1e-7)
        .build()
        .map_err(|e| GraspError::Solver { solver: "clarabel QP", message: format!("{e:?}") })?;
    let mut solver = DefaultSolver::new(&p, &lin, &a, &rhs, &cones, settings)
        .map_err(|e| GraspError::Solver { solver: "clarabel QP", message: format!("{e:?}") })?;
    solver.solve();
    let sol = &solver.solution;
    if !matches!(sol.status, SolverStatus::Solved | SolverStatus::AlmostSolved)
        || sol.x.iter().any(|v| !v.is_finite())
    {
        return Ok(None);
    }
    let mut out = vec![DVector::zeros(n); s_count];
    for (s, step) in out.iter_mut().enumerate() {
        for d in 0..n {
            if let Some(v) = var(s, d) {
                step[d] = sol.x[v];
            }
        }
    }
    Ok(Some(out))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bounds<'a>(dq: &'a [f64], tr: &'a [f64], lo: &'a [f64], hi: &'a [f64]) -> StepBounds<'a> {
        StepBounds { delta_q: dq, trust: tr, limits: (lo, hi), d_safe: 0.01 }
    }

    #[test]
    fn without_collisions_a_kinked_path_is_straightened() {
        // 1-DOF path 0, 0.5, 0.5, 1: the straight line is 0, 1/3, 2/3, 1.
        let q: Vec<DVector<f64>> = [0.0, 0.5, 0.5, 1.0].iter().map(|&v| DVector::from_vec(vec![v])).collect();
        let st = solve_step(&q, &[], 1.0, &bounds(&[1.0], &[1.0], &[-5.0], &[5.0])).unwrap().unwrap();
        assert!(st[0][0] == 0.0 && st[3][0] == 0.0);
        assert!((q[1][0] + st[1][0] - 1.0 / 3.0).abs() < 1e-6, "{}", st[1][0]);
        assert!((q[2][0] + st[2][0] - 2.0 / 3.0).abs() < 1e-6, "{}", st[2][0]);
    }

    #[test]
    fn trust_region_and_penalty_act() {
        let q: Vec<DVector<f64>> = [0.0, 0.0, 0.0].iter().map(|&v| DVector::from_vec(vec![v])).collect();
        // A row at the middle waypoint: sd = -0.02 + 0.1 dq; a strong penalty pushes dq up to the
        // trust region 0.05 (sd + g dq = -0.015 < d_safe, still penalised).
        let row = DistanceRow { sample: 1, sd: -0.02, gradient: vec![0.1] };
        let st = solve_step(&q, std::slice::from_ref(&row), 1e6, &bounds(&[1.0], &[0.05], &[-5.0], &[5.0]))
            .unwrap()
            .unwrap();
        assert!((st[1][0] - 0.05).abs() < 1e-5, "{}", st[1][0]);
        // A weak penalty barely moves it: the smoothness cost 4 dq^2 wins.
        let weak = solve_step(&q, &[row], 1e-6, &bounds(&[1.0], &[0.05], &[-5.0], &[5.0])).unwrap().unwrap();
        assert!(weak[1][0].abs() < 1e-6 && weak[1][0] >= 0.0, "{}", weak[1][0]);
        // The step bound caps |q_{s+1} - q_s|.
        let q: Vec<DVector<f64>> = [0.0, 0.0, 0.0, 0.0].iter().map(|&v| DVector::from_vec(vec![v])).collect();
        let row = DistanceRow { sample: 1, sd: -1.0, gradient: vec![1.0] };
        let st = solve_step(&q, &[row], 1e6, &bounds(&[0.1], &[1.0], &[-5.0], &[5.0])).unwrap().unwrap();
        assert!((st[1][0] - 0.1).abs() < 1e-5 && st[2][0] <= 0.1 + 1e-6, "{st:?}");
    }
}
