//! Parameters of MDISF (thesis ch. 6, "Parameter Lists" of Sec. 6.4).

use serde::{Deserialize, Serialize};

use crate::error::{GraspError, Result};

/// Which regions of the hand the fitting emphasises (Fig. 6.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GraspMode {
    /// Power grasps: Gaussians `Sigma = diag(l/2, w/0.1)` at every link's centre, base weights
    /// palm 0.1, proximal 0.1, distal 1 (Fig. 6.4a).
    Power,
    /// Precision grasps: Gaussians `Sigma = diag(l/5, w/0.1)` at the fingertip end of every link,
    /// base weights 0.01, 0.01, 1 (Fig. 6.4b).
    Precision,
}

/// Settings of [`crate::mdisf::MdisfPlanner`]; `Default` is the thesis's parameter list where the
/// thesis gives one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MdisfSettings {
    /// Fitting-weight shaping (Fig. 6.4).
    pub mode: GraspMode,
    /// `alpha`, the scale of the normal alignment in `E_fit` (6.3) (Sec. 6.4: 0.03).
    pub alpha: f64,
    /// Hand surface points `N_p` (Sec. 6.4: 450; only the front surface fits, all points collide).
    pub hand_points: usize,
    /// Pyramid levels `L` of Alg. 9 (Sec. 6.4: 4).
    pub levels: usize,
    /// `I_0`, iterations of the finest level of Alg. 9 (Sec. 6.4: 200; level `l` gets `I_0 / 2^l`).
    pub i0: usize,
    /// `epsilon_0`, the tolerance of `eta = e / e_prev` at the finest level (Sec. 6.4: 0.02).
    pub eps0: f64,
    /// `Delta`, IPFO's stop on the error reduction (Alg. 8 line 10; Sec. 6.4: 1e-5 m^2).
    pub delta: f64,
    /// `T_max`, IPFO iterations per call (Alg. 8; Sec. 6.4: 20).
    pub t_max: usize,
    /// Projected-gradient iterations of the finger step (6.10) after the unconstrained start (the
    /// thesis: "10 ~ 50").
    pub finger_iterations: usize,
    /// Initial penalty weight `w` of `E_col` in (6.6) (not in ch. 6; ch. 5's `w_0 = 1`).
    pub w0: f64,
    /// Growth of `w` per MDISF iteration (ch. 5's 1.1; the penalty method of ref. [60]).
    pub w_growth: f64,
    /// Tikhonov damping of the palm normal equations relative to their trace (not in the thesis:
    /// (6.8) is singular when the fitting rows do not constrain every motion).
    pub damping: f64,
    /// Largest palm rotation (rad) of one palm step (trust region of the small-angle model).
    pub max_rotation_step: f64,
    /// Largest palm translation of one palm step, as a fraction of the hand's reach.
    pub max_translation_fraction: f64,
    /// Palm-orientation regulation `E_pr` (6.11): weight relative to the normal-alignment rows
    /// (`weight alpha sqrt(|I|)`); 0 switches it off.
    pub palm_regulation: f64,
    /// Grasp-volume regulation `E_vr` (6.12): weight relative to the normal-alignment rows; 0
    /// switches it off. Spread DOFs (axis along the approach) are not regulated (`alpha_1^1 = 0`).
    pub volume_regulation: f64,
    /// Correspondences farther than this fraction of the hand's reach are outliers (not in the
    /// thesis; 0.25 gave the most collision-free grasps of 0.15-0.5 in `dexplan bench mdisf`).
    pub outlier_fraction: f64,
    /// Start: each finger's own DOFs at this fraction of their range from the lower limit.
    pub open_fraction: f64,
    /// k-means centres `K` of the guided sampling (ch. 2).
    pub clusters: usize,
    /// Samples per object (Table 6.1: 10).
    pub samples: usize,
    /// Regret penalty `gamma` of a colliding sample (Alg. 3: 0.2).
    pub gamma: f64,
    /// Object or ground points deeper than this inside the hand count as collision (m).
    pub collision_tolerance: f64,
    /// Object points within this distance of a finger's surface points are its contacts (m);
    /// raised to 1.5 object point spacings when smaller.
    pub contact_distance: f64,
    /// Random seed (surface sampling, k-means, start orientations).
    pub seed: u64,
}

impl Default for MdisfSettings {
    fn default() -> Self {
        Self {
            mode: GraspMode::Power,
            alpha: 0.03,
            hand_points: 450,
            levels: 4,
            i0: 200,
            eps0: 0.02,
            delta: 1e-5,
            t_max: 20,
            finger_iterations: 20,
            w0: 1.0,
            w_growth: 1.1,
            damping: 1e-6,
            max_rotation_step: 0.2,
            max_translation_fraction: 0.1,
            palm_regulation: 0.0,
            volume_regulation: 0.0,
            outlier_fraction: 0.25,
            open_fraction: 0.3,
            clusters: 6,
            samples: 10,
            gamma: 0.2,
            collision_tolerance: 1e-3,
            contact_distance: 3e-3,
            seed: 1,
        }
    }
}

impl MdisfSettings {
    /// Checks ranges; errors name the field.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: &str| Err(GraspError::invalid(format!("mdisf settings: {m}")));
        let pos = [
            ("alpha", self.alpha),
            ("eps0", self.eps0),
            ("w0", self.w0),
            ("w_growth", self.w_growth),
            ("max_rotation_step", self.max_rotation_step),
            ("max_translation_fraction", self.max_translation_fraction),
            ("outlier_fraction", self.outlier_fraction),
            ("contact_distance", self.contact_distance),
        ];
        if let Some((name, v)) = pos.iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
            return bad(&format!("{name} must be positive and finite, got {v}"));
        }
        let nonneg = [
            ("delta", self.delta),
            ("damping", self.damping),
            ("palm_regulation", self.palm_regulation),
            ("volume_regulation", self.volume_regulation),
            ("gamma", self.gamma),
            ("collision_tolerance", self.collision_tolerance),
        ];
        if let Some((name, v)) = nonneg.iter().find(|(_, v)| !(v.is_finite() && *v >= 0.0)) {
            return bad(&format!("{name} must be non-negative and finite, got {v}"));
        }
        if !(0.0..=1.0).contains(&self.open_fraction) {
            return bad(&format!("open_fraction must be in [0, 1], got {}", self.open_fraction));
        }
        if self.samples == 0 || self.clusters == 0 || self.hand_points == 0 || self.t_max == 0 {
            return bad("samples, clusters, hand_points and t_max must be at least 1");
        }
        if self.levels == 0 || self.levels > 8 || self.i0 == 0 {
            return bad(&format!(
                "levels must be in 1..=8 and i0 at least 1, got {} and {}",
                self.levels, self.i0
            ));
        }
        Ok(())
    }
}
