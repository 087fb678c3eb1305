//! Short-range jump control around sharp edges (thesis ch. 9.3, eq. 9.9, Fig. 9.3).
//!
//! The fingertip `S` circles the reference point `A` on the edge at radius `r_thres`:
//!
//! ```text
//! max_{v_t, qdot}  v_t                                         (9.9a)
//! s.t.  J qdot = t v_t + n k_n (r_thres - |AS|)                (9.9b)
//!       qdot_min <= qdot <= qdot_max,   v_t >= 0               (9.9c, 9.9d)
//! ```
//!
//! with `n = (S - A)/|AS|` and `t` the unit direction of travel orthogonal to `n` (the gait's
//! desired fingertip velocity with its radial part removed). The LP runs on
//! [`super::lp::DenseLp`]; a finger that cannot follow the circle exactly (fewer than three
//! joints, or at a velocity bound) gets the least-violating velocity. The torque is
//! `tau = K_v qdot_des`. [`jump_triggered`] is the trigger of the thesis: the fingertip is
//! within `trigger_distance` of the edge and the desired velocity points towards it.

use nalgebra::{DMatrix, Point3, Vector3};
use serde::{Deserialize, Serialize};

use super::lp::{DenseLp, LpStatus};
use crate::error::{ManipError, Result};

/// Jump-control parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JumpSettings {
    /// `r_thres`, radius of the jump circle (m).
    pub r_thres: f64,
    /// `k_n`, radial correction gain (1/s).
    pub k_n: f64,
    /// Joint velocity bound (rad/s).
    pub qdot_max: f64,
    /// Distance to the edge that arms the jump (m).
    pub trigger_distance: f64,
}

impl Default for JumpSettings {
    fn default() -> Self {
        Self { r_thres: 0.01, k_n: 20.0, qdot_max: 1.0, trigger_distance: 0.008 }
    }
}

/// One jump step's answer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JumpStep {
    /// Tangential fingertip speed `v_t` (m/s).
    pub v_t: f64,
    /// `|J qdot - t v_t - n k_n (r - |AS|)|_1` (0 when the circle is followed exactly).
    pub residual: f64,
    /// Whether (9.9b) had to be relaxed.
    pub relaxed: bool,
}

/// Jump trigger: `|S - A| <= trigger_distance` and `v_des . (A - S) > 0`.
pub fn jump_triggered(
    settings: &JumpSettings,
    a: &Point3<f64>,
    s: &Point3<f64>,
    v_des: &Vector3<f64>,
) -> bool {
    let d = a - s;
    d.norm() <= settings.trigger_distance && v_des.dot(&d) > 0.0
}

/// The jump controller (LP scratch reused).
#[derive(Debug, Clone, Default)]
pub struct JumpController {
    settings: JumpSettings,
    lp: DenseLp,
    x: Vec<f64>,
    c: Vec<f64>,
    a: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl JumpController {
    /// A controller; errors on non-positive or non-finite settings.
    pub fn new(settings: JumpSettings) -> Result<Self> {
        let s = settings;
        if ![s.r_thres, s.k_n, s.qdot_max, s.trigger_distance].iter().all(|v| v.is_finite() && *v > 0.0) {
            return Err(ManipError::invalid(format!(
                "jump settings {s:?}: every value must be finite and > 0"
            )));
        }
        Ok(Self { settings, ..Self::default() })
    }

    /// Solves (9.9) for the fingertip `s` around `a`, travelling along `travel` (any vector not
    /// parallel to `S - A`); writes `qdot` (length n = Jacobian columns).
    pub fn step(
        &mut self,
        jacobian: &DMatrix<f64>,
        a: &Point3<f64>,
        s: &Point3<f64>,
        travel: &Vector3<f64>,
        qdot: &mut [f64],
    ) -> Result<JumpStep> {
        let n = jacobian.ncols();
        if jacobian.nrows() != 3 || qdot.len() != n {
            return Err(ManipError::invalid(format!(
                "jump control: a 3x{n} Jacobian needs {n} joint velocities"
            )));
        }
        let radial = s - a;
        let dist = radial.norm();
        let nrm = radial
            .try_normalize(1e-12)
            .ok_or_else(|| ManipError::invalid("jump control: the fingertip sits on the reference point"))?;
        let t = (travel - nrm * travel.dot(&nrm))
            .try_normalize(1e-12)
            .ok_or_else(|| ManipError::invalid("jump control: the travel direction is radial"))?;
        let st = self.settings;
        let rhs = nrm * (st.k_n * (st.r_thres - dist));
        let w = n + 1;
        self.c.clear();
        self.c.resize(w, 0.0);
        self.c[0] = 1.0;
        self.a.clear();
        for r in 0..3 {
            self.a.push(-t[r]);
            self.a.extend(jacobian.row(r).iter());
        }
        self.lo.clear();
        self.hi.clear();
        self.lo.push(0.0);
        self.hi.push(f64::INFINITY);
        self.lo.resize(w, -st.qdot_max);
        self.hi.resize(w, st.qdot_max);
        self.x.clear();
        self.x.resize(w, 0.0);
        let out = self.lp.solve(&self.c, &self.a, rhs.as_slice(), &self.lo, &self.hi, &mut self.x)?;
        let relaxed = match out.status {
            LpStatus::Optimal => false,
            LpStatus::Infeasible => true,
            other => {
                return Err(ManipError::Solver { solver: "jump LP", message: format!("status {other:?}") });
            }
        };
        qdot.copy_from_slice(&self.x[1..]);
        Ok(JumpStep { v_t: self.x[0], residual: out.residual, relaxed })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_full_rank_finger_follows_the_circle_at_its_speed_limit() {
        let j = DMatrix::from_diagonal_element(3, 3, 0.05); // 0.05 m/s per rad/s on each axis
        let mut ctl = JumpController::new(JumpSettings::default()).unwrap();
        let a = Point3::origin();
        let s = Point3::new(0.012, 0.0, 0.0); // 2 mm outside the 10 mm circle
        let mut qdot = [0.0; 3];
        let r = ctl.step(&j, &a, &s, &Vector3::new(0.0, 0.0, 1.0), &mut qdot).unwrap();
        assert!(!r.relaxed && r.residual < 1e-12, "{r:?}");
        let v = &j * nalgebra::DVector::from_column_slice(&qdot);
        // Radial part: k_n (r - |AS|) = 20 * -0.002 = -0.04 m/s; tangential: the bound 0.05.
        assert!((v[0] + 0.04).abs() < 1e-12 && (v[2] - 0.05).abs() < 1e-12 && v[1].abs() < 1e-12, "{v}");
        assert!((r.v_t - 0.05).abs() < 1e-12);
    }

    #[test]
    fn trigger_needs_proximity_and_approach() {
        let st = JumpSettings::default();
        let a = Point3::new(0.0, 0.0, 0.005);
        assert!(jump_triggered(&st, &a, &Point3::origin(), &Vector3::z()));
        assert!(!jump_triggered(&st, &a, &Point3::origin(), &-Vector3::z()));
        assert!(!jump_triggered(&st, &Point3::new(0.0, 0.0, 0.05), &Point3::origin(), &Vector3::z()));
    }
}
