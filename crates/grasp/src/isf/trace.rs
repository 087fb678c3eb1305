//! Iteration traces of ISF (thesis ch. 2, Alg. 2; Fig. 2.5 profiles), for
//! logging and visualisation (e.g. MCAP).
//!
//! [`crate::isf::isf_observed`] reports every ISF iteration of every pyramid
//! level to an [`IsfObserver`]. The observer's `ACTIVE` constant gates the
//! extra work (the per-iteration fitting error): [`NoTrace`], the observer of
//! [`crate::isf::isf`], has `ACTIVE = false`, so the untraced run compiles to
//! the same loop as before (zero cost). [`IsfTrace`] records the steps.

use dexplan_geometry::robot::HandConfig;
use nalgebra::Point3;

use super::fit::{IsfFit, IsfHand, IsfWorkspace};
use crate::error::Result;

/// One ISF iteration (Alg. 2, lines 8-13) as seen by an observer.
#[derive(Debug, Clone, PartialEq)]
pub struct IsfStep {
    /// Pyramid level `l` (0 = finest).
    pub level: usize,
    /// Iteration within the level (0-based).
    pub iteration: usize,
    /// Configuration at which the correspondences of this iteration were
    /// found (before its IPFO update).
    pub config: HandConfig,
    /// Mean point-to-plane distance of these correspondences (m); the
    /// outlier distance when there are none.
    pub error: f64,
    /// Number of correspondences after filtering.
    pub pairs: usize,
    /// IPFO palm-finger iterations of this ISF iteration (Alg. 1).
    pub ipfo_iterations: usize,
    /// Final IPFO energy `E` of eq. 2.9a for these correspondences (m^2).
    pub ipfo_error: f64,
    /// IPFO energy `E` before its first step (m^2).
    pub ipfo_initial_error: f64,
    /// Normal-alignment share of the final energy: `alpha^2 sum ((R n^p)^T n^q + 1)^2` (m^2).
    pub ipfo_normal_error: f64,
}

/// Receives the ISF iterations of one run.
pub trait IsfObserver {
    /// Whether [`Self::step`] is called at all (and the per-step error computed).
    const ACTIVE: bool;
    /// Called once per ISF iteration, in order.
    fn step(&mut self, step: IsfStep);
}

/// The observer that records nothing (zero cost).
#[derive(Debug, Clone, Copy, Default)]
pub struct NoTrace;

impl IsfObserver for NoTrace {
    const ACTIVE: bool = false;
    fn step(&mut self, _step: IsfStep) {}
}

/// The recorded iterations of one ISF run plus its result.
#[derive(Debug, Clone, PartialEq)]
pub struct IsfTrace {
    /// Sample index (when traced from a plan) or 0.
    pub sample: usize,
    /// Initial palm pose of the run.
    pub start: nalgebra::Isometry3<f64>,
    /// Every ISF iteration, coarsest level first.
    pub steps: Vec<IsfStep>,
    /// The final fit (after the last level and the contact closing).
    pub fit: Option<IsfFit>,
}

impl IsfTrace {
    /// An empty trace starting at `start`.
    pub fn new(sample: usize, start: nalgebra::Isometry3<f64>) -> Self {
        Self { sample, start, steps: Vec::new(), fit: None }
    }

    /// The contact-surface points of `hand` (world frame) at the configuration
    /// of step `k`, or at the final configuration when `k == steps.len()`.
    /// `None` if `k` is out of range.
    pub fn contact_points(
        &self,
        hand: &IsfHand,
        k: usize,
        ws: &mut IsfWorkspace,
    ) -> Result<Option<Vec<Point3<f64>>>> {
        let config = match self.steps.get(k) {
            Some(s) => &s.config,
            None if k == self.steps.len() => match &self.fit {
                Some(f) => &f.config,
                None => return Ok(None),
            },
            None => return Ok(None),
        };
        let mut out = Vec::with_capacity(hand.len());
        hand.contact_points_at(config, ws, &mut out)?;
        Ok(Some(out))
    }
}

impl IsfObserver for IsfTrace {
    const ACTIVE: bool = true;
    fn step(&mut self, step: IsfStep) {
        self.steps.push(step);
    }
}

/// Any `FnMut(IsfStep)` closure is an (active) observer.
pub struct StepFn<F: FnMut(IsfStep)>(pub F);

impl<F: FnMut(IsfStep)> IsfObserver for StepFn<F> {
    const ACTIVE: bool = true;
    fn step(&mut self, step: IsfStep) {
        (self.0)(step)
    }
}
