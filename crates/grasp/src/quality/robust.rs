//! Robust quality: a metric averaged over perturbed hand configurations (thesis ch. 6).
//!
//! "To enhance the robustness of MDISF, the candidate grasps are randomly sampled
//! from a Gaussian distribution to mimic the uncertainties": for a final grasp
//! `(R, t, q)` the thesis draws `N_t` samples
//! `(R_t, t_t, q_t) ~ N((R, t, q), diag(Sigma_r, Sigma_t, Sigma_q))` and averages
//! their qualities, with `N_t = 9`, `Sigma_r = 0.03^2 I`, `Sigma_t = 0.003^2 I`,
//! `Sigma_q = 0.05^2 I` (ch. 6 experimental settings).
//!
//! The thesis perturbs the Euler angles of `R`; here the rotation noise
//! `d ~ N(0, Sigma_r)` is applied as a body-frame rotation vector,
//! `R_t = R exp([d]_x)`, which agrees with an Euler-angle perturbation to first
//! order and has no gimbal singularity. Translation noise is added in the world
//! frame, joint noise per joint. Samples are drawn from a ChaCha8 stream of the
//! seed, so the result is deterministic; a non-finite metric value counts as 0.
//!
//! The thesis's joint variance is for the BarrettHand's revolute motor values
//! (rad^2). For a hand with prismatic DOFs (parallel jaws, metres) that value
//! would be a 5 cm jaw error, so [`RobustSettings::dof_variances`] gives
//! prismatic DOFs the palm translation's variance instead (our choice; the
//! thesis has no prismatic hand in ch. 6).

use dexplan_geometry::random::rng_from_seed;
use dexplan_geometry::robot::{HandModel, JointKind};
use nalgebra::{DVector, Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, RngExt};

use crate::error::{GraspError, Result};

/// Settings of [`robust_quality`]; defaults are the thesis values (ch. 6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustSettings {
    /// `N_t`, number of perturbed samples (thesis default 9).
    pub samples: usize,
    /// `Sigma_r`, covariance of the rotation perturbation in rad^2 (thesis 0.03^2 I).
    pub sigma_r: Matrix3<f64>,
    /// `Sigma_t`, covariance of the translation perturbation in m^2 (thesis 0.003^2 I).
    pub sigma_t: Matrix3<f64>,
    /// `Sigma_q = sigma_q I`, per-joint variance in rad^2 (thesis 0.05^2, over the
    /// BarrettHand's 4 motor values; here applied to every entry of `q`).
    pub sigma_q: f64,
    /// Per-DOF variance of prismatic DOFs in m^2 (default 0.003^2, the palm
    /// translation's; used by [`RobustSettings::dof_variances`]).
    pub sigma_q_prismatic: f64,
    /// Seed of the perturbation stream.
    pub seed: u64,
}

impl RobustSettings {
    /// Joint variance of each actuated DOF of `hand`: `sigma_q` for revolute
    /// DOFs, `sigma_q_prismatic` for prismatic ones (see the module docs).
    pub fn dof_variances(&self, hand: &HandModel) -> Vec<f64> {
        let robot = hand.robot();
        robot
            .dofs()
            .iter()
            .map(|d| match robot.joints()[d.joint].kind {
                JointKind::Prismatic => self.sigma_q_prismatic,
                _ => self.sigma_q,
            })
            .collect()
    }
}

impl Default for RobustSettings {
    fn default() -> Self {
        RobustSettings {
            samples: 9,
            sigma_r: Matrix3::identity() * 0.03f64.powi(2),
            sigma_t: Matrix3::identity() * 0.003f64.powi(2),
            sigma_q: 0.05f64.powi(2),
            sigma_q_prismatic: 0.003f64.powi(2),
            seed: 0,
        }
    }
}

/// A standard normal sample (Box-Muller).
fn standard_normal(rng: &mut impl Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Lower Cholesky factor of a covariance (zero matrix allowed: no noise).
fn chol(sigma: &Matrix3<f64>, name: &str) -> Result<Matrix3<f64>> {
    if sigma.iter().all(|&v| v == 0.0) {
        return Ok(Matrix3::zeros());
    }
    let sym = (sigma + sigma.transpose()) * 0.5;
    sym.cholesky().map(|c| c.l()).ok_or_else(|| {
        GraspError::invalid(format!("robust quality: {name} is not a symmetric positive-definite covariance"))
    })
}

fn gaussian3(l: &Matrix3<f64>, rng: &mut impl Rng) -> Vector3<f64> {
    let z = Vector3::new(standard_normal(rng), standard_normal(rng), standard_normal(rng));
    l * z
}

/// Mean of `metric` over `settings.samples` perturbations of `(palm, q)`.
///
/// `metric(world_from_palm, q)` evaluates the quality at a perturbed palm pose and
/// joint vector (e.g. forward kinematics, contact extraction and [`super::gsp_quality`]).
///
/// ```
/// use dexplan_grasp::quality::{RobustSettings, robust_quality};
/// use nalgebra::{DVector, Isometry3};
/// // A metric that only looks at the palm height averages to about 1.
/// let q = robust_quality(&Isometry3::translation(0.0, 0.0, 1.0), &DVector::zeros(4),
///     &RobustSettings::default(), |palm, _q| palm.translation.vector.z).unwrap();
/// assert!((q - 1.0).abs() < 0.01);
/// ```
pub fn robust_quality<F>(
    world_from_palm: &Isometry3<f64>,
    q: &DVector<f64>,
    settings: &RobustSettings,
    metric: F,
) -> Result<f64>
where
    F: FnMut(&Isometry3<f64>, &DVector<f64>) -> f64,
{
    robust_quality_per_dof(world_from_palm, q, &vec![settings.sigma_q; q.len()], settings, metric)
}

/// [`robust_quality`] with one joint variance per entry of `q` (e.g. from
/// [`RobustSettings::dof_variances`]); `settings.sigma_q` is then unused. The same
/// seed draws the same normal samples, so with all variances equal to `sigma_q` the
/// result equals [`robust_quality`]'s.
pub fn robust_quality_per_dof<F>(
    world_from_palm: &Isometry3<f64>,
    q: &DVector<f64>,
    variances: &[f64],
    settings: &RobustSettings,
    mut metric: F,
) -> Result<f64>
where
    F: FnMut(&Isometry3<f64>, &DVector<f64>) -> f64,
{
    if settings.samples == 0 {
        return Err(GraspError::invalid("robust quality: samples (N_t) must be at least 1"));
    }
    if variances.len() != q.len() {
        return Err(GraspError::invalid(format!(
            "robust quality: {} joint variances for {} joint values",
            variances.len(),
            q.len()
        )));
    }
    if let Some(v) = variances.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
        return Err(GraspError::invalid(format!(
            "robust quality: joint variance sigma_q = {v} must be finite and >= 0"
        )));
    }
    let lr = chol(&settings.sigma_r, "Sigma_r")?;
    let lt = chol(&settings.sigma_t, "Sigma_t")?;
    let mut rng = rng_from_seed(settings.seed);
    let mut q_t = q.clone();
    let mut sum = 0.0;
    for _ in 0..settings.samples {
        let d_rot = gaussian3(&lr, &mut rng);
        let d_t = gaussian3(&lt, &mut rng);
        for ((qt, &q0), &var) in q_t.iter_mut().zip(q.iter()).zip(variances) {
            *qt = q0 + var.sqrt() * standard_normal(&mut rng);
        }
        let rotation = world_from_palm.rotation * UnitQuaternion::from_scaled_axis(d_rot);
        let translation = Translation3::from(world_from_palm.translation.vector + d_t);
        let v = metric(&Isometry3::from_parts(translation, rotation), &q_t);
        sum += if v.is_finite() { v } else { 0.0 };
    }
    Ok(sum / settings.samples as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deterministic_and_sample_statistics() {
        let s = RobustSettings { samples: 4000, ..Default::default() };
        let palm = Isometry3::identity();
        let q0 = DVector::from_element(3, 0.2);
        let a = robust_quality(&palm, &q0, &s, |p, q| p.translation.vector.x.powi(2) + q[1]).unwrap();
        let b = robust_quality(&palm, &q0, &s, |p, q| p.translation.vector.x.powi(2) + q[1]).unwrap();
        assert_eq!(a, b);
        // E[x^2] = 0.003^2, E[q1] = 0.2.
        assert!((a - 0.2 - 9e-6).abs() < 3e-3);
        let var_q = robust_quality(&palm, &q0, &s, |_, q| (q[0] - 0.2).powi(2)).unwrap();
        assert!((var_q / 0.0025 - 1.0).abs() < 0.1);
        let var_r = robust_quality(&palm, &q0, &s, |p, _| p.rotation.scaled_axis().norm_squared()).unwrap();
        assert!((var_r / (3.0 * 0.0009) - 1.0).abs() < 0.1);
    }

    #[test]
    fn invalid_settings_and_nan_metrics() {
        let palm = Isometry3::identity();
        let q0 = DVector::zeros(1);
        let bad = RobustSettings { sigma_r: -Matrix3::identity(), ..Default::default() };
        assert!(robust_quality(&palm, &q0, &bad, |_, _| 1.0).is_err());
        let none = RobustSettings { samples: 0, ..Default::default() };
        assert!(robust_quality(&palm, &q0, &none, |_, _| 1.0).is_err());
        let v = robust_quality(&palm, &q0, &RobustSettings::default(), |_, _| f64::NAN).unwrap();
        assert_eq!(v, 0.0);
        let s = RobustSettings::default();
        assert!(robust_quality_per_dof(&palm, &q0, &[0.1, 0.1], &s, |_, _| 1.0).is_err());
        assert!(robust_quality_per_dof(&palm, &q0, &[f64::NAN], &s, |_, _| 1.0).is_err());
    }

    #[test]
    fn per_dof_variances_scale_each_joint() {
        let s = RobustSettings { samples: 4000, ..Default::default() };
        let (palm, q0) = (Isometry3::identity(), DVector::from_element(2, 0.0));
        let var = robust_quality_per_dof(&palm, &q0, &[0.0025, 9e-6], &s, |_, q| q[1].powi(2)).unwrap();
        assert!((var / 9e-6 - 1.0).abs() < 0.1, "{var}");
        // Equal variances reproduce robust_quality exactly (same stream).
        let f = |p: &Isometry3<f64>, q: &DVector<f64>| p.translation.vector.y + q[0] * q[1];
        let a = robust_quality(&palm, &q0, &s, f).unwrap();
        let b = robust_quality_per_dof(&palm, &q0, &[s.sigma_q; 2], &s, f).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn prismatic_dofs_get_the_translation_variance() {
        let s = RobustSettings::default();
        let jaw = HandModel::load("parallel-jaw").unwrap();
        assert!(s.dof_variances(&jaw).iter().all(|&v| v == s.sigma_q_prismatic));
        let barrett = HandModel::load("barrett-bh8-282").unwrap();
        assert!(s.dof_variances(&barrett).iter().all(|&v| v == s.sigma_q));
    }
}
