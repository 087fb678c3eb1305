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
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .map_err(|e| GraspError::Solver { solver: "clarabel LP", message: format!("{e:?}") })?;
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings)
        .map_err(|e| GraspError::Solver { solver: "clarabel LP", message: format!("{e:?}") })?;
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
