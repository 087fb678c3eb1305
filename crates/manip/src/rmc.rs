//! The robust manipulation controller, RMC (thesis ch. 8, Fig. 8.2), high level, planar case.
//!
//! The robust controller `K` (H-inf synthesis on the generalized plant of Fig. 8.3 with the
//! uncertain model (8.15), [`RmcPreset::design`]) maps the pose error `e = r - y` to the
//! acceleration command `u` of the feedback-linearised plant; the feedback linearisation (8.13)
//! with the Coriolis term dropped (section 8.3) turns it into the object force
//! `F = M_eq u + N_bar`, with `M_eq` the nominal composite inertia (7.4) at the equilibrium
//! point (the configuration upon contact, section 8.5) and `N_bar` the nominal gravity. The ch. 7
//! force optimiser then distributes `F` over the contacts (see [`crate::mic`]).
//!
//! A continuous `K` runs discretised by Tustin at the control period; a discrete `K` must have
//! that period. [`RobustController::step`] allocates nothing.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use crate::error::{ManipError, Result};
use crate::lti::{C2dMethod, Domain, RmcPreset, StateSpace, c2d};

/// A discrete robust controller `x+ = A x + B e, u = C x + D e` for the three planar channels.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustController {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
    x: DVector<f64>,
    next: DVector<f64>,
    e: DVector<f64>,
    u: DVector<f64>,
    period: f64,
}

fn lti(e: crate::lti::LtiError) -> ManipError {
    ManipError::invalid(format!("robust controller: {e}"))
}

impl RobustController {
    /// The controller `k` (3 inputs `e`, 3 outputs `u`) at control period `period` (s).
    pub fn new(k: &StateSpace, period: f64) -> Result<Self> {
        if !(period.is_finite() && period > 0.0) {
            return Err(ManipError::invalid(format!("control period must be positive, got {period}")));
        }
        if k.inputs() != 3 || k.outputs() != 3 {
            return Err(ManipError::invalid(format!(
                "robust controller must map 3 pose errors to 3 commands, has {} inputs and {} outputs",
                k.inputs(),
                k.outputs()
            )));
        }
        let kd = match k.domain() {
            Domain::Continuous => c2d(k, period, C2dMethod::Tustin).map_err(lti)?,
            Domain::Discrete(ts) if (ts - period).abs() <= 1e-9 * period => k.clone(),
            Domain::Discrete(ts) => {
                return Err(ManipError::invalid(format!(
                    "discrete robust controller has T_s = {ts} s, the control period is {period} s"
                )));
            }
        };
        let n = kd.order();
        Ok(Self {
            a: kd.a().clone(),
            b: kd.b().clone(),
            c: kd.c().clone(),
            d: kd.d().clone(),
            x: DVector::zeros(n),
            next: DVector::zeros(n),
            e: DVector::zeros(3),
            u: DVector::zeros(3),
            period,
        })
    }

    /// Synthesises `K` for `preset` (3 channels) and discretises it at `period`.
    pub fn from_preset(preset: &RmcPreset, period: f64) -> Result<Self> {
        if preset.channels() != 3 {
            return Err(ManipError::invalid(format!(
                "preset {} has {} channels; the planar RMC needs 3 (x, z, theta)",
                preset.name,
                preset.channels()
            )));
        }
        let design = preset.design().map_err(lti)?;
        Self::new(&design.synthesis.controller, period)
    }

    /// Controller order.
    pub fn order(&self) -> usize {
        self.x.len()
    }

    /// Control period (s).
    pub fn period(&self) -> f64 {
        self.period
    }

    /// Clears the controller state.
    pub fn reset(&mut self) {
        self.x.fill(0.0);
    }

    /// One step: acceleration command `u` from the pose error `e = r - y`.
    pub fn step(&mut self, e: &Vector3<f64>) -> Vector3<f64> {
        self.e.copy_from_slice(e.as_slice());
        self.u.gemv(1.0, &self.c, &self.x, 0.0);
        self.u.gemv(1.0, &self.d, &self.e, 1.0);
        self.next.gemv(1.0, &self.a, &self.x, 0.0);
        self.next.gemv(1.0, &self.b, &self.e, 1.0);
        std::mem::swap(&mut self.x, &mut self.next);
        Vector3::new(self.u[0], self.u[1], self.u[2])
    }

    /// Feedback linearisation (8.13) without the Coriolis term: `F = M_eq u + N_bar`.
    pub fn force(&mut self, e: &Vector3<f64>, m_eq: &Matrix3<f64>, n_bar: &Vector3<f64>) -> Vector3<f64> {
        let u = self.step(e);
        m_eq * u + n_bar
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A continuous first-order lag runs as its Tustin discretisation; the feedback
    /// linearisation scales by the inertia and adds the gravity term.
    #[test]
    fn discretised_controller_matches_tustin() {
        let i3 = DMatrix::<f64>::identity(3, 3);
        let k = StateSpace::new(-&i3, i3.clone(), i3.clone(), DMatrix::zeros(3, 3)).unwrap();
        let mut rc = RobustController::new(&k, 0.01).unwrap();
        // 1/(s+1) under Tustin: y_k = a y_{k-1} + g (e_k + e_{k-1}), a = (1 - T/2)/(1 + T/2), g = (T/2)/(1 + T/2).
        let t = 0.01;
        let (a, g) = ((1.0 - t / 2.0) / (1.0 + t / 2.0), (t / 2.0) / (1.0 + t / 2.0));
        let (mut y, mut e_prev) = (0.0, 0.0);
        for k in 0..50 {
            let e = if k % 7 < 3 { 1.0 } else { -0.5 };
            y = a * y + g * (e + e_prev);
            e_prev = e;
            let u = rc.step(&Vector3::new(e, 2.0 * e, 0.0));
            assert!((u.x - y).abs() < 1e-12 && (u.y - 2.0 * y).abs() < 1e-12 && u.z.abs() < 1e-15, "{k}");
        }
        let m = Matrix3::from_diagonal(&Vector3::new(0.5, 0.5, 1e-3));
        rc.reset();
        let f = rc.force(&Vector3::new(1.0, 0.0, 0.0), &m, &Vector3::new(0.0, 4.9, 0.0));
        assert!((f.x - 0.5 * g).abs() < 1e-12 && (f.y - 4.9).abs() < 1e-12);
    }

    #[test]
    fn wrong_shapes_and_periods_are_errors() {
        let k = StateSpace::gain(DMatrix::identity(2, 2), Domain::Continuous).unwrap();
        assert!(RobustController::new(&k, 0.002).is_err());
        let k = StateSpace::gain(DMatrix::identity(3, 3), Domain::Discrete(0.033)).unwrap();
        assert!(RobustController::new(&k, 0.002).unwrap_err().to_string().contains("T_s"));
        assert!(RobustController::new(&k, 0.033).is_ok());
        assert!(RobustController::new(&k, f64::NAN).is_err());
    }
}
