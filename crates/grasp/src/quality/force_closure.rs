//! Force closure, decided two independent ways.
//!
//! A grasp (with linearised friction cones) is in force closure iff its
//! primitive wrenches `w_i` positively span R^6, i.e. iff the origin is in the
//! interior of their convex hull (Murray, Li & Sastry 1994, thesis ref. [69];
//! thesis eq. 6.13's `Q_in`). Two tests:
//!
//! - hull: every facet of the 6-D hull lies farther than `tol` from the origin
//!   ([`super::WrenchSpace::contains_origin`]);
//! - LP (clarabel): `max t  s.t.  sum_i lambda_i w_i = 0, sum_i lambda_i = 1,
//!   lambda_i >= t`. The origin is in the relative interior of `conv{w_i}` iff the
//!   optimum `t* > 0`; together with full affine rank this is the interior. The
//!   grasp is reported in force closure when the wrenches are full-dimensional
//!   and `t* > delta`.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
};

use super::contact::{Contact, WrenchSettings, primitive_wrenches};
use super::hull::{is_full_dimensional, summarize_depth};
use super::hull6::Hull6;
use crate::error::{GraspError, Result};

/// Outcome of the force-closure LP.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LpForceClosure {
    /// Optimal `t*` = the largest uniform lower bound on convex-combination
    /// weights that reproduce the zero wrench (`<= 1/n`); `f64::NEG_INFINITY`
    /// when the origin is not in the hull at all (LP infeasible).
    pub margin: f64,
    /// True if the wrenches are full-dimensional and `margin > delta`.
    pub force_closure: bool,
}

/// Default `delta` of [`force_closure_lp`]: well above clarabel's 1e-8 accuracy.
pub const DEFAULT_LP_DELTA: f64 = 1e-7;

/// Default hull margin of [`is_force_closure`] (in wrench units).
pub const DEFAULT_HULL_TOL: f64 = 1e-9;

/// Force-closure LP over explicit primitive wrenches (see the module docs).
/// Errors if the solver fails to reach a verdict.
pub fn force_closure_lp(wrenches: &[[f64; 6]], delta: f64) -> Result<LpForceClosure> {
    let n = wrenches.len();
    let not_fc = LpForceClosure { margin: f64::NEG_INFINITY, force_closure: false };
    if n == 0 || !wrenches.iter().flatten().all(|v| v.is_finite()) {
        return Ok(not_fc);
    }
    // Variables x = [lambda_1..lambda_n, t]; rows: 6 wrench equalities, 1 simplex
    // equality, n inequalities lambda_i - t >= 0 (as -lambda_i + t + s = 0, s >= 0).
    let (mut rows, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
    for (i, w) in wrenches.iter().enumerate() {
        for (r, &v) in w.iter().enumerate() {
            if v != 0.0 {
                rows.push(r);
                cols.push(i);
                vals.push(v);
            }
        }
        rows.extend([6, 7 + i, 7 + i]);
        cols.extend([i, i, n]);
        vals.extend([1.0, -1.0, 1.0]);
    }
    let a = CscMatrix::new_from_triplets(7 + n, n + 1, rows, cols, vals);
    let p = CscMatrix::<f64>::zeros((n + 1, n + 1));
    let mut q = vec![0.0; n + 1];
    q[n] = -1.0;
    let mut b = vec![0.0; 7 + n];
    b[6] = 1.0;
    let cones = [ZeroConeT(7), NonnegativeConeT(n)];
    let mut solver = lp_solver(&p, &q, &a, &b, &cones)?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            let margin = solver.solution.x[n];
            let force_closure = margin > delta && is_full_dimensional(wrenches);
            Ok(LpForceClosure { margin, force_closure })
        }
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => Ok(not_fc),
        other => Err(GraspError::Solver {
            solver: "clarabel LP",
            message: format!("no verdict on {n} wrenches: status {other:?}"),
        }),
    }
}

/// A quiet clarabel solver of `min q.x  s.t.  A x + s = b, s in cones` (LPs: `p = 0`).
fn lp_solver(
    p: &CscMatrix<f64>,
    q: &[f64],
    a: &CscMatrix<f64>,
    b: &[f64],
    cones: &[clarabel::solver::SupportedConeT<f64>],
) -> Result<DefaultSolver<f64>> {
    let solver_error = |e: String| GraspError::Solver { solver: "clarabel LP", message: e };
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .map_err(|e| solver_error(format!("{e:?}")))?;
    DefaultSolver::new(p, q, a, b, cones, settings).map_err(|e| solver_error(format!("{e:?}")))
}

/// How far the ray `t d` (t >= 0) from the origin reaches inside `conv{w_i}`:
/// `max t  s.t.  sum_i lambda_i w_i = t d, sum_i lambda_i = 1, lambda >= 0`
/// (the boundary distance along `d` for unit `d`, when the origin is inside).
/// 0 when the ray leaves the hull at once or the origin is outside it.
pub fn ray_depth(wrenches: &[[f64; 6]], d: &[f64; 6]) -> Result<f64> {
    let n = wrenches.len();
    if n == 0 || !wrenches.iter().flatten().chain(d).all(|v| v.is_finite()) {
        return Ok(0.0);
    }
    // Variables x = [lambda_1..lambda_n, t]; rows: 6 equalities sum lambda w - t d = 0,
    // 1 simplex equality, n + 1 inequalities lambda_i >= 0 and t >= 0.
    let (mut rows, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
    for (i, w) in wrenches.iter().enumerate() {
        for (r, &v) in w.iter().enumerate().filter(|(_, v)| **v != 0.0) {
            rows.push(r);
            cols.push(i);
            vals.push(v);
        }
        rows.extend([6, 7 + i]);
        cols.extend([i, i]);
        vals.extend([1.0, -1.0]);
    }
    for (r, &v) in d.iter().enumerate().filter(|(_, v)| **v != 0.0) {
        rows.push(r);
        cols.push(n);
        vals.push(-v);
    }
    rows.push(7 + n);
    cols.push(n);
    vals.push(-1.0);
    let a = CscMatrix::new_from_triplets(8 + n, n + 1, rows, cols, vals);
    let p = CscMatrix::<f64>::zeros((n + 1, n + 1));
    let mut q = vec![0.0; n + 1];
    q[n] = -1.0;
    let mut b = vec![0.0; 8 + n];
    b[6] = 1.0;
    let mut solver = lp_solver(&p, &q, &a, &b, &[ZeroConeT(7), NonnegativeConeT(n + 1)])?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(solver.solution.x[n].max(0.0)),
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => Ok(0.0),
        // Unbounded: the ray never leaves a hull of these wrenches (cannot happen for a
        // bounded set; reported rather than guessed).
        other => Err(GraspError::Solver {
            solver: "clarabel LP",
            message: format!("no ray depth on {n} wrenches: status {other:?}"),
        }),
    }
}

/// Force closure of `contacts` by the LP (linearised cones of `settings`).
pub fn is_force_closure_lp(contacts: &[Contact], settings: &WrenchSettings) -> Result<LpForceClosure> {
    let mut w = Vec::new();
    primitive_wrenches(contacts, settings, &mut w)?;
    force_closure_lp(&w, DEFAULT_LP_DELTA)
}

/// Force closure of `contacts` by the convex hull (origin inside with margin
/// [`DEFAULT_HULL_TOL`]). Uses the depth-only hull ([`super::Hull6::build_depth_only`]),
/// the same verdict as [`super::WrenchSpace::contains_origin`] without building every facet.
///
/// ```
/// use dexplan_grasp::quality::{Contact, WrenchSettings, is_force_closure};
/// use nalgebra::{Point3, Vector3};
/// // Two antipodal point contacts cannot resist torque about their axis.
/// let a = Contact::with_friction(Point3::new(1.0, 0.0, 0.0), -Vector3::x(), 0.5).unwrap();
/// let b = Contact::with_friction(Point3::new(-1.0, 0.0, 0.0), Vector3::x(), 0.5).unwrap();
/// assert!(!is_force_closure(&[a, b], &WrenchSettings::default()).unwrap());
/// ```
pub fn is_force_closure(contacts: &[Contact], settings: &WrenchSettings) -> Result<bool> {
    let mut w = Vec::new();
    primitive_wrenches(contacts, settings, &mut w)?;
    Ok(summarize_depth(&w, &mut Hull6::new()).is_some_and(|h| h.max_offset() < -DEFAULT_HULL_TOL))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_depth_matches_the_hull_facets() {
        // The cross-polytope conv{+-e_i}: along e_1 the boundary is at 1, along the diagonal
        // (1,1,0,0,0,0)/sqrt(2) at 1/sqrt(2) (facet sum |x_i| = 1).
        let mut w = Vec::new();
        for i in 0..6 {
            let mut e = [0.0; 6];
            e[i] = 1.0;
            w.push(e);
            e[i] = -1.0;
            w.push(e);
        }
        let mut e1 = [0.0; 6];
        e1[0] = 1.0;
        assert!((ray_depth(&w, &e1).unwrap() - 1.0).abs() < 1e-6);
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let diag = [h, h, 0.0, 0.0, 0.0, 0.0];
        assert!((ray_depth(&w, &diag).unwrap() - h).abs() < 1e-6);
        // Shifted so that the origin lies outside: nothing along -e_1 from the origin.
        let shifted: Vec<[f64; 6]> = w.iter().map(|p| [p[0] + 3.0, p[1], p[2], p[3], p[4], p[5]]).collect();
        let back = [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        assert!(ray_depth(&shifted, &back).unwrap() < 1e-6);
    }

    #[test]
    fn lp_on_cross_polytope() {
        let mut w = crate::quality::signed_axes(6, 1.0);
        let r = force_closure_lp(&w, DEFAULT_LP_DELTA).unwrap();
        assert!(r.force_closure);
        // All weights equal 1/12 at the optimum.
        assert!((r.margin - 1.0 / 12.0).abs() < 1e-6);
        // Shift out of the origin: infeasible or zero margin.
        for p in &mut w {
            p[0] += 2.0;
        }
        assert!(!force_closure_lp(&w, DEFAULT_LP_DELTA).unwrap().force_closure);
        assert!(!force_closure_lp(&[], DEFAULT_LP_DELTA).unwrap().force_closure);
    }

    #[test]
    fn lp_rejects_flat_sets_containing_origin() {
        // +-e_k for k < 5: origin in the relative interior, but no 6-D interior.
        let w = crate::quality::signed_axes(5, 1.0);
        let r = force_closure_lp(&w, DEFAULT_LP_DELTA).unwrap();
        assert!(r.margin > 0.05 && !r.force_closure);
    }
}
