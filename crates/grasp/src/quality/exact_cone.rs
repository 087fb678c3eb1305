//! Force closure with the exact (unlinearised) friction cones, as a second-order cone program.
//!
//! Murray, Li & Sastry (1994, thesis ref. [69], Prop. 5.2): a grasp with grasp map
//! `G` (6 x `sum d_c`) and contact-force cone `FC = FC_1 x ... x FC_k` is in force
//! closure iff `G` has full row rank 6 and some contact force `f` in the interior of
//! `FC` balances, `G f = 0` (internal forces that squeeze the object while every
//! contact keeps a margin to slipping). The cones are the exact ones:
//!
//! - frictionless: `f_n >= 0`;
//! - point contact with friction (PCWF): the Coulomb cone `||f_t|| <= mu f_n`;
//! - soft finger: the Coulomb cone plus the torsion bound `|tau_n| <= gamma f_n`
//!   (the soft-finger contact of ref. [69], Murray, Li & Sastry Sec. 5.2, the model
//!   the thesis names for `Q_gsp` in ch. 6).
//!
//! Each contact's force is written in scaled coordinates `u_i = (f_n, a, b)` with
//! `f_t = mu a`, `tau_n = gamma b`, so every cone is the unit second-order cone
//! `||a|| <= f_n` (soft fingers also `|b| <= f_n`) and a zero coefficient needs no
//! division. The SOCP (clarabel)
//!
//! `max s  s.t.  G_s u = 0,  sum_i f_n,i = 1,  ||a_i|| <= f_n,i - s,  |b_i| <= f_n,i - s  (frictionless: f_n,i >= s)`
//!
//! has an optimum `s* > 0` iff a balancing force strictly inside the (scaled) cones
//! exists; `G_s` is `G` with the tangential columns times `mu` and the torsion
//! column times `gamma`, and its rank is the rank of the contacts' wrench cones'
//! span. The grasp is in force closure iff `s* > delta` and `sigma_min(G_s) >
//! RANK_TOL sigma_max(G_s)`.
//!
//! Relation to the linearised cones of [`super::contact`]: the m-edge pyramid is
//! inscribed in the Coulomb cone and the soft-finger linearisation is that pyramid
//! times the torsion interval, inscribed in the soft-finger cone above; so
//! linearised force closure implies exact force closure, and the linearisations for
//! `m, 2m, 4m, ...` are nested and converge to the exact cones.
//! (MuJoCo's `condim = 4` contacts use the elliptic cone
//! `||f_t||^2 / mu^2 + tau_n^2 / gamma^2 <= f_n^2` instead, which is inside this one.)

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SecondOrderConeT, SolverStatus,
    SupportedConeT, ZeroConeT,
};
use nalgebra::DMatrix;

use super::contact::{Contact, ContactModel, WrenchSettings};
use super::grasp_map::GraspMap;
use crate::error::{GraspError, Result};

/// Default `delta` of [`force_closure_exact`]: the margin `s*` (with normal forces
/// summing to one) must exceed it; well above clarabel's 1e-8 accuracy.
pub const DEFAULT_SOCP_DELTA: f64 = 1e-7;

/// Relative singular-value threshold of the rank test: `G_s` has rank 6 iff
/// `sigma_min > RANK_TOL * sigma_max`.
pub const RANK_TOL: f64 = 1e-9;

/// Outcome of the exact-cone force-closure test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExactForceClosure {
    /// Optimal margin `s*`: how far the most interior balancing contact force
    /// (normal forces summing to one) stays inside every cone; at most `1/k` for
    /// `k` contacts. `f64::NEG_INFINITY` when no balancing force with positive
    /// normal-force sum exists (SOCP infeasible) or there are no contacts.
    pub margin: f64,
    /// `sigma_min(G_s) / sigma_max(G_s)` of the scaled grasp map (0 when it has
    /// fewer than 6 columns or is zero).
    pub rank_ratio: f64,
    /// True iff `rank_ratio > RANK_TOL` and `margin > delta`.
    pub force_closure: bool,
}

impl ExactForceClosure {
    const NONE: ExactForceClosure =
        ExactForceClosure { margin: f64::NEG_INFINITY, rank_ratio: 0.0, force_closure: false };
}

/// Force closure of `contacts` with the exact friction cones (see the module docs),
/// margin threshold `delta`. `settings.cone_edges` is ignored; torques are taken
/// about `settings.center` and divided by `settings.torque_scale` as everywhere.
/// Errors on invalid contacts or settings, or when the solver reaches no verdict.
///
/// ```
/// use dexplan_grasp::quality::{Contact, ContactModel, WrenchSettings};
/// use dexplan_grasp::quality::exact_cone::{force_closure_exact, DEFAULT_SOCP_DELTA};
/// use nalgebra::{Point3, Vector3};
/// // Two antipodal soft fingers resist every wrench (torsion about their axis);
/// // two point contacts do not.
/// let soft = ContactModel::SoftFinger { mu: 0.5, torsional_mu: 0.01 };
/// let pair = |m| [Contact::new(Point3::new(0.05, 0.0, 0.0), -Vector3::x(), m).unwrap(),
///                 Contact::new(Point3::new(-0.05, 0.0, 0.0), Vector3::x(), m).unwrap()];
/// let s = WrenchSettings { torque_scale: 0.05, ..Default::default() };
/// assert!(force_closure_exact(&pair(soft), &s, DEFAULT_SOCP_DELTA).unwrap().force_closure);
/// let hard = ContactModel::PointWithFriction { mu: 0.5 };
/// assert!(!force_closure_exact(&pair(hard), &s, DEFAULT_SOCP_DELTA).unwrap().force_closure);
/// ```
pub fn force_closure_exact(
    contacts: &[Contact],
    settings: &WrenchSettings,
    delta: f64,
) -> Result<ExactForceClosure> {
    let mut g = GraspMap::new(contacts, settings)?.matrix().clone();
    if contacts.is_empty() {
        return Ok(ExactForceClosure::NONE);
    }
    // Scale the columns to u = (a1, a2, f_n, b) (the grasp map's order t1, t2, n, torsion).
    let mut col = 0;
    for c in contacts {
        let (mu, gamma) = (c.model.mu(), c.model.torsional_mu());
        match c.model {
            ContactModel::Frictionless => {}
            ContactModel::PointWithFriction { .. } | ContactModel::SoftFinger { .. } => {
                g.column_mut(col).scale_mut(mu);
                g.column_mut(col + 1).scale_mut(mu);
                if matches!(c.model, ContactModel::SoftFinger { .. }) {
                    g.column_mut(col + 3).scale_mut(gamma);
                }
            }
        }
        col += c.model.basis_dim();
    }
    let rank_ratio = rank_ratio(&g);
    let margin = socp_margin(contacts, &g)?;
    let force_closure = rank_ratio > RANK_TOL && margin > delta;
    Ok(ExactForceClosure { margin, rank_ratio, force_closure })
}

/// Force closure of `contacts` with exact cones and [`DEFAULT_SOCP_DELTA`].
pub fn is_force_closure_exact(contacts: &[Contact], settings: &WrenchSettings) -> Result<bool> {
    Ok(force_closure_exact(contacts, settings, DEFAULT_SOCP_DELTA)?.force_closure)
}

/// `sigma_min / sigma_max` of a 6-row matrix (0 if it has fewer than 6 columns or is zero).
fn rank_ratio(g: &DMatrix<f64>) -> f64 {
    if g.ncols() < 6 {
        return 0.0;
    }
    let sv = g.transpose().singular_values();
    let max = sv.max();
    if !(max.is_finite() && max > 0.0) {
        return 0.0;
    }
    (sv.min() / max).max(0.0)
}

/// Solves the SOCP of the module docs over the scaled grasp map `g`; returns `s*`.
fn socp_margin(contacts: &[Contact], g: &DMatrix<f64>) -> Result<f64> {
    let nu = g.ncols();
    let nx = nu + 1; // u and the margin s (last)
    let s_col = nu;
    let (mut rows, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
    // Rows 0..6: G_s u = 0.
    for j in 0..nu {
        for r in 0..6 {
            let v = g[(r, j)];
            if v != 0.0 {
                rows.push(r);
                cols.push(j);
                vals.push(v);
            }
        }
    }
    let mut cones: Vec<SupportedConeT<f64>> = vec![ZeroConeT(7)];
    let mut row = 7;
    let mut col = 0;
    for c in contacts {
        let dim = c.model.basis_dim();
        // Normal-force column within the contact's block: frictionless 0, otherwise 2.
        let normal = if dim == 1 { col } else { col + 2 };
        // Row 6: sum of normal forces = 1.
        rows.push(6);
        cols.push(normal);
        vals.push(1.0);
        // Cone slack (f_n - s, a1, a2) = b - A x with b = 0 (frictionless: f_n - s).
        rows.extend([row, row]);
        cols.extend([normal, s_col]);
        vals.extend([-1.0, 1.0]);
        if dim == 1 {
            cones.push(NonnegativeConeT(1));
            row += 1;
        } else {
            // Coulomb: ||(a1, a2)|| <= f_n - s.
            for (k, j) in [col, col + 1].into_iter().enumerate() {
                rows.push(row + 1 + k);
                cols.push(j);
                vals.push(-1.0);
            }
            cones.push(SecondOrderConeT(3));
            row += 3;
            if dim == 4 {
                // Torsion (soft finger): f_n - s -+ b >= 0.
                for sign in [1.0, -1.0] {
                    rows.extend([row, row, row]);
                    cols.extend([normal, s_col, col + 3]);
                    vals.extend([-1.0, 1.0, sign]);
                    row += 1;
                }
                cones.push(NonnegativeConeT(2));
            }
        }
        col += dim;
    }
    let a = CscMatrix::new_from_triplets(row, nx, rows, cols, vals);
    let p = CscMatrix::<f64>::zeros((nx, nx));
    let mut q = vec![0.0; nx];
    q[s_col] = -1.0;
    let mut b = vec![0.0; row];
    b[6] = 1.0;
    let solver_err = |e: String| GraspError::Solver { solver: "clarabel SOCP", message: e };
    let settings =
        DefaultSettingsBuilder::default().verbose(false).build().map_err(|e| solver_err(format!("{e:?}")))?;
    let mut solver =
        DefaultSolver::new(&p, &q, &a, &b, &cones, settings).map_err(|e| solver_err(format!("{e:?}")))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            let s = solver.solution.x[s_col];
            Ok(if s.is_finite() { s } else { f64::NEG_INFINITY })
        }
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => Ok(f64::NEG_INFINITY),
        other => Err(solver_err(format!("no verdict on {} contacts: status {other:?}", contacts.len()))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Point3, Vector3};

    #[test]
    fn degenerate_inputs_are_not_force_closure() {
        let s = WrenchSettings::default();
        let r = force_closure_exact(&[], &s, DEFAULT_SOCP_DELTA).unwrap();
        assert_eq!(r, ExactForceClosure::NONE);
        let one = Contact::with_friction(Point3::new(1.0, 0.0, 0.0), -Vector3::x(), 0.5).unwrap();
        let r = force_closure_exact(&[one], &s, DEFAULT_SOCP_DELTA).unwrap();
        assert!(!r.force_closure && !r.margin.is_nan() && r.rank_ratio == 0.0);
        // Coincident contacts: rank deficient, never NaN.
        let r = force_closure_exact(&[one; 4], &s, DEFAULT_SOCP_DELTA).unwrap();
        assert!(!r.force_closure && !r.margin.is_nan() && r.rank_ratio < RANK_TOL);
        let mut bad = one;
        bad.normal = Vector3::new(f64::NAN, 0.0, 0.0);
        assert!(force_closure_exact(&[one, bad], &s, DEFAULT_SOCP_DELTA).is_err());
    }

    #[test]
    fn frictionless_cube_grasp_needs_two_contacts_per_face() {
        // Frictionless force closure needs at least 7 contacts (Mishra, Schwartz & Sharir 1987);
        // a cube held by two contacts per face, offset so that they resist every torque.
        let mut contacts = Vec::new();
        for axis in 0..3 {
            for sign in [-1.0, 1.0] {
                let mut n = Vector3::zeros();
                n[axis] = -sign;
                let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                for off in [-0.5, 0.5] {
                    let mut p = Point3::origin();
                    p[axis] = sign;
                    p[u] = off;
                    p[v] = off * sign;
                    contacts.push(Contact::new(p, n, ContactModel::Frictionless).unwrap());
                }
            }
        }
        let r = force_closure_exact(&contacts, &WrenchSettings::default(), DEFAULT_SOCP_DELTA).unwrap();
        assert!(r.force_closure, "{r:?}");
        let lp = crate::quality::is_force_closure_lp(&contacts, &WrenchSettings::default()).unwrap();
        assert_eq!(lp.force_closure, r.force_closure);
        // Six of them (one per face) cannot resist torques.
        let six: Vec<_> = contacts.iter().step_by(2).copied().collect();
        assert!(
            !force_closure_exact(&six, &WrenchSettings::default(), DEFAULT_SOCP_DELTA).unwrap().force_closure
        );
    }
}
