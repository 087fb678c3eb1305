//! The velocity-level finger-gait planner (thesis eqs. 9.5-9.6) and the velocity-force
//! controller (9.7).
//!
//! Every planner step solves the LP
//!
//! ```text
//! max_qdot  Qdot = w1 g^T J qdot + w2 sum_i c_i (qbar_i - q_i) / (q_max,i - q_min,i)^2 qdot_i   (9.5)
//! s.t.      qdot_min <= qdot <= qdot_max                                                          (9.6b)
//!           n_pk^T J qdot = 0                                                                     (9.6c)
//!           |qdot - qdot_prev|_inf <= sigma                                                       (9.6d)
//! ```
//!
//! with `g` the object-quality gradient of (9.4) ([`super::quality::object_quality_gradient`]),
//! `J` the translational Jacobian of the free fingertip and `c_i` the logarithmic joint-limit
//! weight. (9.6b) and (9.6d) intersect to one box, so the LP has one equality row and is
//! solved by [`super::lp::DenseLp`]. When the tangency row cannot be met inside the box (the
//! normal turned faster than `sigma` allows) the least-violating velocity is used and the step
//! is flagged. The torque of the free finger is (9.7):
//! `tau = K_v qdot_des + K_f J^T n_push (f_des - f_act)`, `n_push` the normal into the object.

use nalgebra::{DMatrix, Vector3};
use serde::{Deserialize, Serialize};

use super::lp::{DenseLp, LpStatus};
use crate::error::{ManipError, Result};

/// Parameters of the LP (9.6), thesis section 9.4 defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlannerSettings {
    /// `w1`, weight of `Qdot_o` (0.99).
    pub w1: f64,
    /// `w2`, weight of `Qdot_h` (0.01).
    pub w2: f64,
    /// `q_thres` as a fraction of the half range: `q_thres = ratio (q_max - q_min) / 2` (0.5).
    pub q_thres_ratio: f64,
    /// Joint velocity bound, `qdot in [-qdot_max, qdot_max]` (1 rad/s).
    pub qdot_max: f64,
    /// `sigma`, largest change of `qdot` per step (0.002 rad/s).
    pub sigma: f64,
    /// `delta`, the quality-rate threshold that ends a gait (1e-5).
    pub delta: f64,
}

impl Default for PlannerSettings {
    fn default() -> Self {
        Self { w1: 0.99, w2: 0.01, q_thres_ratio: 0.5, qdot_max: 1.0, sigma: 0.002, delta: 1e-5 }
    }
}

/// The joint-limit weight `c_i` of (9.5): 1 in the centre band `|q - qbar| <= q_thres`,
/// `ln((qbar - q_min - q_thres) / (q - q_min)) + 1` below it (symmetric above); `q` is clamped
/// a hair inside the limits so the weight stays finite.
pub fn joint_limit_weight(q: f64, q_min: f64, q_max: f64, q_thres_ratio: f64) -> f64 {
    let range = q_max - q_min;
    if range <= 0.0 {
        return 1.0;
    }
    let mid = 0.5 * (q_max + q_min);
    let thres = q_thres_ratio * 0.5 * range;
    let eps = 1e-9 * range;
    let q = q.clamp(q_min + eps, q_max - eps);
    if q - mid < -thres {
        ((mid - q_min - thres) / (q - q_min)).ln() + 1.0
    } else if q - mid > thres {
        ((q_max - mid - thres) / (q_max - q)).ln() + 1.0
    } else {
        1.0
    }
}

/// Inputs of one planner step for the free finger `k`.
#[derive(Debug, Clone, Copy)]
pub struct PlannerInput<'a> {
    /// Translational Jacobian of the free fingertip (3 x n, world frame).
    pub jacobian: &'a DMatrix<f64>,
    /// Surface normal at the fingertip (tactile estimate; either sign).
    pub normal: Vector3<f64>,
    /// Object-quality gradient `g` of (9.4).
    pub quality_gradient: Vector3<f64>,
    /// Joint angles of the finger.
    pub q: &'a [f64],
    /// Lower joint limits.
    pub q_min: &'a [f64],
    /// Upper joint limits.
    pub q_max: &'a [f64],
    /// `qdot_des,prev`.
    pub qdot_prev: &'a [f64],
}

/// One planner step's answer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlannerStep {
    /// Optimal quality rate `Qdot` (the LP objective).
    pub quality_rate: f64,
    /// `|n^T J qdot|` (0 when the tangency row held).
    pub tangency_residual: f64,
    /// Whether the tangency row had to be relaxed.
    pub relaxed: bool,
    /// Simplex iterations.
    pub iterations: usize,
}

/// The planner (LP scratch reused across steps: a step does not allocate once warmed up).
#[derive(Debug, Clone, Default)]
pub struct VelocityPlanner {
    settings: PlannerSettings,
    lp: DenseLp,
    c: Vec<f64>,
    a: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl VelocityPlanner {
    /// A planner; errors on non-finite or non-positive bounds and weights.
    pub fn new(settings: PlannerSettings) -> Result<Self> {
        let s = settings;
        let ok = [s.w1, s.w2, s.q_thres_ratio, s.qdot_max, s.sigma, s.delta]
            .iter()
            .all(|v| v.is_finite() && *v >= 0.0)
            && s.qdot_max > 0.0
            && s.sigma > 0.0
            && s.q_thres_ratio < 1.0;
        if !ok {
            return Err(ManipError::invalid(format!(
                "gait planner settings {s:?}: weights, delta >= 0, qdot_max, sigma > 0 and 0 <= q_thres_ratio < 1 required"
            )));
        }
        Ok(Self { settings, ..Self::default() })
    }

    /// The settings.
    pub fn settings(&self) -> &PlannerSettings {
        &self.settings
    }

    /// Solves (9.6) into `qdot` (length n). Errors on inconsistent shapes or non-finite input.
    pub fn step(&mut self, input: &PlannerInput<'_>, qdot: &mut [f64]) -> Result<PlannerStep> {
        let j = input.jacobian;
        let n = j.ncols();
        if j.nrows() != 3
            || [input.q.len(), input.q_min.len(), input.q_max.len(), input.qdot_prev.len(), qdot.len()]
                .iter()
                .any(|&l| l != n)
        {
            return Err(ManipError::invalid(format!(
                "gait planner: a 3x{n} Jacobian needs {n} joint angles, limits, previous and output velocities"
            )));
        }
        let s = self.settings;
        self.c.clear();
        self.a.clear();
        self.lo.clear();
        self.hi.clear();
        for i in 0..n {
            let col = j.fixed_view::<3, 1>(0, i);
            let range = input.q_max[i] - input.q_min[i];
            let mid = 0.5 * (input.q_max[i] + input.q_min[i]);
            let hand = if range > 0.0 {
                joint_limit_weight(input.q[i], input.q_min[i], input.q_max[i], s.q_thres_ratio)
                    * (mid - input.q[i])
                    / (range * range)
            } else {
                0.0
            };
            self.c.push(s.w1 * input.quality_gradient.dot(&col.into_owned()) + s.w2 * hand);
            self.a.push(input.normal.dot(&col.into_owned()));
            let prev = input.qdot_prev[i].clamp(-s.qdot_max, s.qdot_max);
            self.lo.push((prev - s.sigma).max(-s.qdot_max));
            self.hi.push((prev + s.sigma).min(s.qdot_max));
        }
        // The tangency row in units of fingertip speed: scale by |J^T n| so tolerances are relative.
        let an = self.a.iter().map(|v| v * v).sum::<f64>().sqrt();
        if an > 0.0 {
            for v in &mut self.a {
                *v /= an;
            }
        }
        let out = self.lp.solve(&self.c, &self.a, &[0.0], &self.lo, &self.hi, qdot)?;
        let relaxed = match out.status {
            LpStatus::Optimal => false,
            LpStatus::Infeasible => true,
            other => {
                return Err(ManipError::Solver {
                    solver: "gait LP",
                    message: format!("status {other:?} on a bounded problem"),
                });
            }
        };
        Ok(PlannerStep {
            quality_rate: out.objective,
            tangency_residual: out.residual * an,
            relaxed,
            iterations: out.iterations,
        })
    }
}

/// Gains of the velocity-force controller (9.7), thesis 9.4: `K_v` 0.1-0.25, `K_f` 1.5-3.4.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VelocityForceGains {
    /// `K_v` (N m s / rad, one value for every joint).
    pub k_v: f64,
    /// `K_f` (dimensionless gain on the normal-force error through `J^T`).
    pub k_f: f64,
    /// `f_des^n`, the small constant normal force kept while sliding (N).
    pub f_des: f64,
}

impl Default for VelocityForceGains {
    fn default() -> Self {
        Self { k_v: 0.2, k_f: 2.0, f_des: 1.0 }
    }
}

/// (9.7): `tau = K_v qdot_des + K_f J^T n_push (f_des - f_act)` into `tau` (length n);
/// `n_push` is the unit normal pointing into the object.
pub fn velocity_force_torque(
    gains: &VelocityForceGains,
    jacobian: &DMatrix<f64>,
    n_push: &Vector3<f64>,
    qdot_des: &[f64],
    f_act: f64,
    tau: &mut [f64],
) -> Result<()> {
    let n = jacobian.ncols();
    if jacobian.nrows() != 3 || qdot_des.len() != n || tau.len() != n {
        return Err(ManipError::invalid(format!(
            "velocity-force control: a 3x{n} Jacobian needs {n} velocities and torques"
        )));
    }
    let push = gains.k_f * (gains.f_des - f_act);
    for (i, t) in tau.iter_mut().enumerate() {
        let col = jacobian.fixed_view::<3, 1>(0, i);
        *t = gains.k_v * qdot_des[i] + push * col.dot(n_push);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joint_limit_weight_is_continuous_and_grows_at_the_limits() {
        let (lo, hi) = (-1.0, 3.0); // mid 1, half range 2, q_thres 1
        assert_eq!(joint_limit_weight(1.5, lo, hi, 0.5), 1.0);
        assert!((joint_limit_weight(-1e-12, lo, hi, 0.5) - 1.0).abs() < 1e-9);
        assert!((joint_limit_weight(2.0 + 1e-12, lo, hi, 0.5) - 1.0).abs() < 1e-9);
        assert!(joint_limit_weight(-0.9, lo, hi, 0.5) > 3.0);
        assert!(joint_limit_weight(3.5, lo, hi, 0.5).is_finite());
    }

    #[test]
    fn step_stays_tangent_and_inside_the_acceleration_box() {
        let j = DMatrix::from_row_slice(3, 3, &[0.05, 0.02, 0.0, 0.0, 0.04, 0.03, 0.01, 0.0, 0.05]);
        let prev = [0.1, -0.2, 0.05];
        let (q, lo, hi) = ([0.2, -0.1, 1.0], [-0.17, -0.78, -0.17], [2.36, 0.78, 2.97]);
        let input = PlannerInput {
            jacobian: &j,
            normal: Vector3::new(0.0, 0.0, 1.0),
            quality_gradient: Vector3::new(0.03, 0.01, 0.0),
            q: &q,
            q_min: &lo,
            q_max: &hi,
            qdot_prev: &prev,
        };
        let mut planner = VelocityPlanner::new(PlannerSettings { sigma: 0.5, ..Default::default() }).unwrap();
        let mut qdot = [0.0; 3];
        let r = planner.step(&input, &mut qdot).unwrap();
        assert!(!r.relaxed);
        let v = &j * nalgebra::DVector::from_column_slice(&qdot);
        assert!(v[2].abs() < 1e-12, "fingertip leaves the tangent plane: {v}");
        for i in 0..3 {
            assert!((qdot[i] - prev[i]).abs() <= 0.5 + 1e-12 && qdot[i].abs() <= 1.0 + 1e-12);
        }
        assert!(r.quality_rate > 0.0);
    }

    #[test]
    fn velocity_force_pushes_along_the_normal_when_the_force_is_low() {
        let j = DMatrix::identity(3, 3);
        let mut tau = [0.0; 3];
        let g = VelocityForceGains { k_v: 0.2, k_f: 2.0, f_des: 1.0 };
        velocity_force_torque(&g, &j, &Vector3::new(0.0, 0.0, -1.0), &[1.0, 0.0, 0.0], 0.5, &mut tau)
            .unwrap();
        assert_eq!(tau, [0.2, 0.0, -1.0]);
    }
}
