//! Grasp imagination of ch. 6 ("Grasp Quality Evaluation"): force closure, Ferrari-Canny epsilon
//! and `Q_gsp` (6.13) of every collision-free grasp (Table 6.1 counts force closure among them) from the thesis's contact extraction (soft fingers,
//! [`GraspEvaluator`]), then the robust `Q_gsp` (the mean over `N_t` perturbed configurations) for
//! the best few only. The grasps are ordered by epsilon, the top `robust_top` re-ordered by robust
//! `Q_gsp`: one wrench hull per grasp and `N_t` per top grasp, so ranking costs less than planning.
//! Also the diagnosis of a plan without a valid grasp.

use dexplan_geometry::robot::HandConfig;
use rayon::prelude::*;
use serde::Serialize;

use crate::error::Result;
use crate::grasp::{Grasp, MIN_FINGER_CONTACTS, QualitySummary};
use crate::mdisf::planner::MdisfPlanner;
use crate::quality::{GraspEvaluator, GraspMap, GspQuality, RobustSettings, WrenchSpace};

/// Settings of [`rank`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RankSettings {
    /// Grasps (best by epsilon) that get the robust `Q_gsp` (default 3).
    pub robust_top: usize,
    /// The perturbations (thesis: `N_t = 9`, `Sigma_r = 0.03^2 I`, `Sigma_t = 0.003^2 I`,
    /// `Sigma_q = 0.05^2 I`).
    pub robust: RobustSettings,
}

impl Default for RankSettings {
    fn default() -> Self {
        Self { robust_top: 3, robust: RobustSettings::default() }
    }
}

/// The rank data of one grasp (same order as the ranked grasps).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GraspRank {
    /// Force closure of the extracted soft-finger contacts (epsilon > 0).
    pub force_closure: bool,
    /// Ferrari-Canny epsilon.
    pub epsilon: f64,
    /// `Q_gsp` (6.13) at the planned configuration.
    pub q_gsp: f64,
    /// Mean `Q_gsp` over the perturbed configurations (top grasps only).
    pub robust_q_gsp: Option<f64>,
}

/// Quality of one configuration: summary and rank (no robust part).
fn evaluate(
    evaluator: &GraspEvaluator,
    config: &HandConfig,
    posed: &mut dexplan_geometry::robot::PosedSurface,
) -> Result<(QualitySummary, GraspRank)> {
    let contacts = evaluator.contacts(config, posed)?;
    let zero = QualitySummary {
        contacts: contacts.len(),
        epsilon: 0.0,
        volume: 0.0,
        force_closure: false,
        force_closure_exact: None,
        q_vol: 0.0,
        isotropy: 0.0,
        q_gsp: 0.0,
    };
    let rank0 = GraspRank { force_closure: false, epsilon: 0.0, q_gsp: 0.0, robust_q_gsp: None };
    if contacts.is_empty() {
        return Ok((zero, rank0));
    }
    let space = WrenchSpace::new(&contacts, evaluator.wrench())?;
    let gsp = GspQuality::of_space(&space, contacts.len());
    let map = GraspMap::new(&contacts, evaluator.wrench())?;
    let epsilon = space.epsilon();
    let q_gsp = if gsp.q_gsp.is_finite() { gsp.q_gsp } else { 0.0 };
    let summary = QualitySummary {
        epsilon,
        volume: space.volume(),
        force_closure: epsilon > 0.0,
        q_vol: map.q_vol(),
        isotropy: map.isotropy(),
        q_gsp,
        ..zero
    };
    Ok((summary, GraspRank { force_closure: epsilon > 0.0, epsilon, q_gsp, robust_q_gsp: None }))
}

/// Evaluates every collision-free grasp (in parallel; same values at any thread count), stores
/// its [`QualitySummary`] and re-orders `grasps`: collision-free ones by epsilon with the top
/// `robust_top` by robust `Q_gsp`, then the colliding ones in their order. Returns the rank of
/// every collision-free grasp, in the new order.
pub fn rank(
    evaluator: &GraspEvaluator,
    grasps: &mut Vec<Grasp>,
    settings: &RankSettings,
) -> Result<Vec<GraspRank>> {
    let valid: Vec<usize> = (0..grasps.len()).filter(|&i| !grasps[i].collision).collect();
    let evaluated: Vec<Result<(QualitySummary, GraspRank)>> = valid
        .par_iter()
        .map_init(|| evaluator.posed_buffers(), |posed, &i| evaluate(evaluator, &grasps[i].config, posed))
        .collect();
    let mut scored = Vec::with_capacity(valid.len());
    for (&i, e) in valid.iter().zip(evaluated) {
        let (summary, r) = e?;
        grasps[i].quality = Some(summary);
        scored.push((i, r));
    }
    scored.sort_by(|a, b| b.1.epsilon.total_cmp(&a.1.epsilon).then(a.0.cmp(&b.0)));
    let top = settings.robust_top.min(scored.len());
    let robust: Vec<Result<f64>> = scored[..top]
        .par_iter()
        .map_init(
            || evaluator.posed_buffers(),
            |posed, (i, _)| Ok(evaluator.robust(&grasps[*i].config, &settings.robust, posed)?.q_gsp),
        )
        .collect();
    for (k, q) in robust.into_iter().enumerate() {
        scored[k].1.robust_q_gsp = Some(q?);
    }
    scored[..top].sort_by(|a, b| {
        b.1.robust_q_gsp.unwrap_or(0.0).total_cmp(&a.1.robust_q_gsp.unwrap_or(0.0)).then(a.0.cmp(&b.0))
    });
    let mut order: Vec<usize> = scored.iter().map(|(i, _)| *i).collect();
    order.extend((0..grasps.len()).filter(|i| grasps[*i].collision));
    let mut old: Vec<Option<Grasp>> = std::mem::take(grasps).into_iter().map(Some).collect();
    *grasps = order.iter().filter_map(|&i| old[i].take()).collect();
    Ok(scored.into_iter().map(|(_, r)| r).collect())
}

/// Why a plan found no valid grasp: the object against the hand's reach, how many samples
/// penetrate (and how many of those the ground), how many leave a finger without contact, how
/// many collision-free ones are not in force closure (after [`rank`]).
pub fn diagnose(planner: &MdisfPlanner, grasps: &[Grasp]) -> Result<String> {
    let points = planner.hand().points();
    let mut posed = points.buffers();
    let mut on_ground = 0;
    if let Some(g) = &planner.scene().ground {
        for grasp in grasps.iter().filter(|g| g.collision) {
            points.pose(&grasp.config, &mut posed)?;
            let tol = planner.settings().collision_tolerance;
            let corners = posed.boxes.iter().flat_map(|b| b.corners());
            if posed.points.iter().copied().chain(corners).any(|p| (p - g.point).dot(&g.normal) < -tol) {
                on_ground += 1;
            }
        }
    }
    let colliding = grasps.iter().filter(|g| g.collision).count();
    let idle = grasps.iter().filter(|g| !g.collision && !g.touches_every_finger()).count();
    let open = grasps.iter().filter(|g| !g.collision && !g.quality.is_some_and(|q| q.force_closure)).count();
    let mut why = format!(
        "no valid grasp among {} samples: {colliding} penetrate the object, scene or ground ({on_ground} of them \
         the ground), {idle} leave a finger with fewer than {MIN_FINGER_CONTACTS} object points within {:.1} mm \
         and {open} collision-free ones are not in force closure",
        grasps.len(),
        planner.settings().contact_distance * 1e3
    );
    let (radius, reach) = (planner.object_radius(), planner.hand().reach());
    if radius > 1.5 * reach {
        why += &format!(
            "; the object (radius {:.0} mm) is larger than the hand's span (reach {:.0} mm)",
            radius * 1e3,
            reach * 1e3
        );
    } else if !grasps.is_empty() && on_ground == grasps.len() {
        why += "; every sample collides with the support: the object may be too flat for this hand";
    } else if idle > colliding {
        why += "; too few object points near the fingers: the cloud may be sparse or partial";
    }
    Ok(why + "; try more --samples, another seed or the other --mode")
}
