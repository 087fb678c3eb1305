//! Inference of the explorer (thesis ch. 3): score the region proposals, and start ISF's
//! guided sampling where the scorer expects valid grasps.
//!
//! The scores become Alg. 3's initial regrets ([`crate::ArmPrior`]): region `k` with
//! score `p_k` (the predicted chance that a sample there gives a valid grasp) starts with
//! regret `(1 - p_k) d_max` and [`ExplorerSettings::prior_trials`] trials, `d_max` being
//! the outlier distance a failed sample feeds back. So the first samples go to the
//! best-scored regions, and the regret update takes over as results come in (a region
//! whose samples fail loses its place, one that gives grasps keeps it). When even the best
//! score is below [`ExplorerSettings::confidence`], the scorer knows nothing useful about
//! the scene and the planner keeps Alg. 3's unbiased guided sampling over the proposals.

use std::time::Instant;

use dexplan_geometry::PointCloud;
use dexplan_geometry::robot::HandModel;
use nalgebra::Point3;

use super::ExplorerModel;
use super::proposals::propose;
use crate::error::{GraspError, Result};
use crate::isf::IsfSettings;
use crate::{ArmPrior, Planner};

/// A planner primed by the explorer.
#[derive(Debug)]
pub struct Exploration {
    /// ISF's planner over the proposals, with the scores as its arm prior (none on fallback).
    pub planner: Planner,
    /// Score (predicted valid fraction) of every proposal, in centre order.
    pub scores: Vec<f64>,
    /// The proposals' centres, best score first: ISF's starting points.
    pub starts: Vec<Point3<f64>>,
    /// The best score was below the confidence threshold: plain guided sampling.
    pub fallback: bool,
    /// Wall time of proposing, describing and scoring (s).
    pub seconds: f64,
}

impl ExplorerModel {
    /// Proposes and scores regions on `object` and returns ISF's planner primed with the
    /// scores (see the module docs). `isf` gives every ISF setting except `clusters`
    /// (the model's proposal count).
    pub fn explore(
        &self,
        hand: &HandModel,
        object: &PointCloud,
        scene: Option<&PointCloud>,
        isf: &IsfSettings,
    ) -> Result<Exploration> {
        let t0 = Instant::now();
        let s = &self.settings;
        let mut p = propose(hand, object, scene, isf, s)?;
        let rows = p.planner.centres().len();
        let scores = self
            .scorer
            .predict(&p.features, rows)
            .map_err(|e| GraspError::invalid(format!("explorer scorer: {e}")))?;
        let scores: Vec<f64> =
            scores.into_iter().map(|v| if v.is_finite() { v.clamp(0.0, 1.0) } else { 0.0 }).collect();
        let mut order: Vec<usize> = (0..rows).collect();
        order.sort_by(|&a, &b| scores[b].total_cmp(&scores[a]).then(a.cmp(&b)));
        let starts = order.iter().map(|&k| p.planner.centres()[k]).collect();
        let best = order.first().map_or(0.0, |&k| scores[k]);
        let fallback = best < s.confidence;
        if !fallback {
            let d = p.planner.settings().max_correspondence_distance;
            let prior = ArmPrior {
                regret: scores.iter().map(|p| (1.0 - p) * d).collect(),
                trials: vec![s.prior_trials; rows],
            };
            p.planner.set_arm_prior(Some(prior))?;
        }
        Ok(Exploration { planner: p.planner, scores, starts, fallback, seconds: t0.elapsed().as_secs_f64() })
    }
}
