//! Parameters of finger splitting (thesis ch. 4, "Parameter Lists" of Sec. 4.4).

use serde::{Deserialize, Serialize};

use crate::error::{GraspError, Result};

/// Settings of the iterative CPO-PPO (Alg. 4-6); `Default` is the thesis's parameter list.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SplitSettings {
    /// Time step `T_s` of the tracking controllers (s; thesis 0.05).
    pub t_s: f64,
    /// Weight `w1` of the object quality `Q_o` in `Q = w1 Q_o + w2 Q_h` (4.2; thesis 1).
    pub w1: f64,
    /// Weight of the hand manipulability `Q_h` (thesis `w2 = -0.01`). The thesis prints a
    /// negative weight next to a `Q_h <= 0` that is 0 at the joint centres, which would reward
    /// joint limits; the magnitude is kept and the sign chosen so that `Q` prefers centred joints.
    pub w2: f64,
    /// Largest number of iterations `M` of CPO and of PPO per call (Alg. 4, 5; thesis 50).
    pub max_inner: usize,
    /// Alignment bound `gamma` (Alg. 4, 5 line 7; thesis 0.6): a step is refused when the cosine
    /// between some fingertip normal and the inward surface normal falls below `gamma` (about
    /// 53 degrees) and below its value at the start (a start the hand cannot align better, such as
    /// the BarrettHand's tilted distal links on a small object, may still improve).
    pub gamma: f64,
    /// Iteration threshold `m` of Alg. 6: stop when CPO and PPO both ran fewer iterations (thesis 2).
    pub m: usize,
    /// Tracking gain `K_cpo` (`K_cpo = k I`; thesis 2).
    pub k_cpo: f64,
    /// Tracking gain `K_ppo` (thesis 2).
    pub k_ppo: f64,
    /// Trust region `sigma_cpo` of the tangent step `||d|| <= sigma` (4.3d; thesis 0.15).
    pub sigma_cpo: f64,
    /// Trust region `sigma_ppo` of the joint motion (4.7c; thesis 0.5).
    pub sigma_ppo: f64,
    /// Termination `delta_c` on the CPO quality increment (thesis 0).
    pub delta_c: f64,
    /// Termination `delta_p` on the PPO quality increment (thesis 0).
    pub delta_p: f64,
    /// Line search `F_ls` over the projected step length (thesis: optional, off for speed).
    pub line_search: bool,
    /// Safety bound on the outer CPO-PPO iterations of Alg. 6 (not in the thesis, which loops
    /// until `m`; every accepted step raises `Q`, so the loop ends anyway).
    pub max_outer: usize,
    /// Supervoxel edge as a fraction of the thinnest finger-link box (a surface crossing a link
    /// box then leaves a voxel centroid inside it; not in the thesis, which cites ref. [72]).
    pub voxel_fraction: f64,
    /// Collision depth as a fraction of the supervoxel edge: centroids deeper than this inside a
    /// link box collide (fingertips touch the surface, so touching is not collision).
    pub depth_fraction: f64,
    /// Tikhonov damping of the projections and pseudo-inverses, relative to the matrix trace.
    pub damping: f64,
    /// Object points within this distance (m) of a pad's points form its contact patch.
    pub contact_distance: f64,
    /// Penetration (m) of the final hand into the full cloud above which the grasp collides.
    pub collision_tolerance: f64,
    /// Gauss-Newton iterations of the `Map` inverse kinematics (Alg. 6 line 2).
    pub map_iterations: usize,
    /// Seed of the hand-surface sampling (contact patches, penetration check).
    pub seed: u64,
}

impl Default for SplitSettings {
    fn default() -> Self {
        Self {
            t_s: 0.05,
            w1: 1.0,
            w2: 0.01,
            max_inner: 50,
            gamma: 0.6,
            m: 2,
            k_cpo: 2.0,
            k_ppo: 2.0,
            sigma_cpo: 0.15,
            sigma_ppo: 0.5,
            delta_c: 0.0,
            delta_p: 0.0,
            line_search: false,
            max_outer: 20,
            voxel_fraction: 0.5,
            depth_fraction: 0.25,
            damping: 1e-6,
            contact_distance: 3e-3,
            collision_tolerance: 3e-3,
            map_iterations: 40,
            seed: 1,
        }
    }
}

impl SplitSettings {
    /// Checks ranges; errors name the field.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(GraspError::invalid(format!("splitting settings: {m}")));
        let positive = [
            ("t_s", self.t_s),
            ("k_cpo", self.k_cpo),
            ("k_ppo", self.k_ppo),
            ("sigma_cpo", self.sigma_cpo),
            ("sigma_ppo", self.sigma_ppo),
            ("gamma", self.gamma),
            ("voxel_fraction", self.voxel_fraction),
            ("contact_distance", self.contact_distance),
        ];
        if let Some((name, v)) = positive.iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
            return bad(format!("{name} must be positive and finite, got {v}"));
        }
        let nonneg = [
            ("w1", self.w1),
            ("w2", self.w2),
            ("delta_c", self.delta_c),
            ("delta_p", self.delta_p),
            ("depth_fraction", self.depth_fraction),
            ("damping", self.damping),
            ("collision_tolerance", self.collision_tolerance),
        ];
        if let Some((name, v)) = nonneg.iter().find(|(_, v)| !(v.is_finite() && *v >= 0.0)) {
            return bad(format!("{name} must be non-negative and finite, got {v}"));
        }
        if self.max_inner == 0 || self.m == 0 || self.max_outer == 0 {
            return bad("max_inner, m and max_outer must be at least 1".into());
        }
        if self.k_cpo * self.t_s > 1.0 || self.k_ppo * self.t_s > 1.0 {
            return bad(format!(
                "k_cpo * t_s and k_ppo * t_s must be at most 1 (the tracking would overshoot), got {} and {}",
                self.k_cpo * self.t_s,
                self.k_ppo * self.t_s
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_thesis_list_and_validate_names_fields() {
        let s = SplitSettings::default();
        assert_eq!((s.t_s, s.w1, s.w2, s.max_inner, s.gamma, s.m), (0.05, 1.0, 0.01, 50, 0.6, 2));
        assert_eq!(
            (s.k_cpo, s.k_ppo, s.sigma_cpo, s.sigma_ppo, s.delta_c, s.delta_p),
            (2.0, 2.0, 0.15, 0.5, 0.0, 0.0)
        );
        s.validate().unwrap();
        let e = SplitSettings { sigma_cpo: f64::NAN, ..s }.validate().unwrap_err().to_string();
        assert!(e.contains("sigma_cpo"), "{e}");
        let e = SplitSettings { k_cpo: 30.0, ..s }.validate().unwrap_err().to_string();
        assert!(e.contains("overshoot"), "{e}");
    }
}
