//! Parameters of the grasp trajectory optimisation (thesis ch. 6, "Parameter Lists" of Sec. 6.4).

use serde::{Deserialize, Serialize};

use crate::error::{GraspError, Result};

/// Settings of GTO (6.14)-(6.17); `Default` is the thesis's parameter list, generalised to any
/// hand (the thesis lists four values for the four DOFs of the BarrettHand BH8-282).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GtoSettings {
    /// `d_check` (m; thesis 0.03): link boxes are inflated by this much to collect the object
    /// points near them (Fig. 6.5); ground rows enter for box corners closer than this.
    pub d_check: f64,
    /// `d_safe` (m; thesis 0.01): the safety distance of the hinge penalty (6.15).
    pub d_safe: f64,
    /// `S`: waypoints of the trajectory, pre-grasp and grasp included (thesis 30).
    pub samples: usize,
    /// `Delta_q` (6.14c, 6.17b; thesis 0.4 rad): the largest change of a DOF between waypoints.
    /// Revolute DOFs use it in radians; prismatic DOFs use the arc a fingertip of the hand's
    /// finger length travels for this angle (m).
    pub delta_q: f64,
    /// `Delta_delta_q` of a closing DOF (one that moves one finger or all of them, 6.17e; thesis
    /// 0.2 rad, the three flexion DOFs of the BarrettHand): the trust region of one convexified
    /// step. Prismatic DOFs scale it like `delta_q`.
    pub delta_delta_q: f64,
    /// `Delta_delta_q` of a posture DOF (thesis 0.4 rad: the BarrettHand's spread, which turns two
    /// of its three fingers).
    pub delta_delta_q_shared: f64,
    /// Largest number of convexified steps (6.17) (thesis 20).
    pub max_iterations: usize,
    /// Starting collision penalty `c_0` (thesis 1).
    pub c0: f64,
    /// Penalty growth `mu`: `c <- mu c` after every step (thesis 2).
    pub mu: f64,
    /// Object points per link box and waypoint that enter a step (thesis 1: the critical point
    /// `l_k^*` of each box; more rows steady the step when the critical point switches).
    pub points_per_box: usize,
    /// Clearance distance `L_c` (m) of the pre-grasp along the approach axis; `None` derives it
    /// from the hand and the object ([`crate::gto::pregrasp::derived_lift`]). The pre-grasp lies
    /// `L_c` back, or `2 L_c` when it turns or rises ([`crate::gto::pregrasp::palm_path`]). The
    /// thesis lifts 0.3 m (the BarrettHand).
    pub lift: Option<f64>,
    /// Rotate the pre-grasp to the nearest canonical orientation (an axis-aligned frame of the
    /// world, thesis ch. 6); `false` keeps the grasp's orientation.
    pub canonical_orientation: bool,
    /// Pre-grasp fingers: this fraction of the way from the grasp to the fully open limit of each
    /// closing DOF (the thesis approaches with the hand half-closed: 0.5).
    pub open_fraction: f64,
    /// Penetration (m) of a waypoint before the grasp above which the trajectory collides (the
    /// precision planner's collision tolerance, [`crate::precision::PrecisionSettings`]).
    pub collision_tolerance: f64,
}

impl Default for GtoSettings {
    fn default() -> Self {
        Self {
            d_check: 0.03,
            d_safe: 0.01,
            samples: 30,
            delta_q: 0.4,
            delta_delta_q: 0.2,
            delta_delta_q_shared: 0.4,
            max_iterations: 20,
            c0: 1.0,
            mu: 2.0,
            points_per_box: 1,
            lift: None,
            canonical_orientation: true,
            open_fraction: 0.5,
            collision_tolerance: 1e-3,
        }
    }
}

impl GtoSettings {
    /// Checks ranges; the message names the field.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(GraspError::invalid(format!("trajectory settings: {m}")));
        let positive = [
            ("d_check", self.d_check),
            ("delta_q", self.delta_q),
            ("delta_delta_q", self.delta_delta_q),
            ("delta_delta_q_shared", self.delta_delta_q_shared),
            ("c0", self.c0),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return bad(format!("{name} must be a positive number, got {v}"));
            }
        }
        if !(self.d_safe.is_finite() && (0.0..=self.d_check).contains(&self.d_safe)) {
            return bad(format!("d_safe must be in [0, d_check = {}], got {}", self.d_check, self.d_safe));
        }
        if !(self.mu.is_finite() && self.mu >= 1.0) {
            return bad(format!("mu must be at least 1, got {}", self.mu));
        }
        if self.samples < 3 {
            return bad(format!("samples must be at least 3, got {}", self.samples));
        }
        if self.points_per_box == 0 {
            return bad("points_per_box must be at least 1".into());
        }
        if let Some(l) = self.lift
            && !(l.is_finite() && l >= 0.0)
        {
            return bad(format!("lift must be a non-negative number, got {l}"));
        }
        if !(0.0..=1.0).contains(&self.open_fraction) {
            return bad(format!("open_fraction must be in [0, 1], got {}", self.open_fraction));
        }
        if !(self.collision_tolerance.is_finite() && self.collision_tolerance >= 0.0) {
            return bad(format!(
                "collision_tolerance must be non-negative, got {}",
                self.collision_tolerance
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::GtoSettings;

    #[test]
    fn defaults_are_the_thesis_list_and_valid() {
        let s = GtoSettings::default();
        assert_eq!((s.d_check, s.d_safe, s.samples, s.max_iterations), (0.03, 0.01, 30, 20));
        assert_eq!(
            (s.delta_q, s.delta_delta_q, s.delta_delta_q_shared, s.c0, s.mu),
            (0.4, 0.2, 0.4, 1.0, 2.0)
        );
        s.validate().unwrap();
        let e = GtoSettings { d_safe: 0.05, ..s }.validate().unwrap_err().to_string();
        assert!(e.contains("d_safe"), "{e}");
        assert!(GtoSettings { samples: 2, ..s }.validate().is_err());
        assert!(GtoSettings { mu: f64::NAN, ..s }.validate().is_err());
    }
}
