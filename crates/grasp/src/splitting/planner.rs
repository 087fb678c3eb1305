//! The finger-splitting planner: a hand and an object prepared once (hand pads and boxes, k-d
//! tree, supervoxels, finger groups), then any number of parallel grasps split (Alg. 6) into
//! [`Grasp`]s with the Fig. 4.9 qualities before and after. Grasps are independent: a batch runs
//! in parallel and returns in input order (same result at any thread count).

use std::time::Instant;

use dexplan_geometry::robot::{HandModel, PosedSurface};
use dexplan_geometry::{KdTree, PointCloud};
use nalgebra::{Point3, Vector3};
use rayon::prelude::*;

use crate::error::{GraspError, Result};
use crate::grasp::Grasp;
use crate::precision::CollisionScene;
use crate::quality::{
    Contact, ContactModel, EvaluatorSettings, GraspMap, WrenchSettings, WrenchSpace, characteristic_length,
};
use crate::splitting::SplitSettings;
use crate::splitting::context::{Context, SplitState};
use crate::splitting::cpo::Workspace;
use crate::splitting::fingers::SplitHand;
use crate::splitting::iterate::{IterateResult, iterate};
use crate::splitting::map::{FingerGroups, ParallelGrasp, map_parallel};
use crate::splitting::supervoxel::Supervoxels;

/// The Fig. 4.9 metrics of a set of contacts.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SplitMetrics {
    /// The optimised quality `Q` (for the parallel grasp: `w1 Q_o` of its two contacts, 0).
    pub q: f64,
    /// Isotropy `sigma_min(G) / sigma_max(G)`.
    pub isotropy: f64,
    /// Wrench-space volume metric `Q_vol = sqrt(det G G^T)`.
    pub q_vol: f64,
    /// Ferrari-Canny epsilon.
    pub epsilon: f64,
}

/// One split grasp.
#[derive(Debug, Clone, PartialEq)]
pub struct SplitOutcome {
    /// The result as a grasp (collision by the full cloud, contact patches, fitting error = the
    /// mean fingertip-to-contact distance).
    pub grasp: Grasp,
    /// The mapped start state.
    pub start: SplitState,
    /// Alg. 6's run.
    pub run: IterateResult,
    /// Metrics of the input parallel grasp (two contacts).
    pub parallel: SplitMetrics,
    /// Metrics of the start and of the result.
    pub before: SplitMetrics,
    /// See `before`.
    pub after: SplitMetrics,
    /// Mean fingertip-to-contact distance of the mapped start (m; the result's is
    /// `grasp.fitting_error`).
    pub start_fitting_error: f64,
    /// Seconds of `Map` and of the whole split (Map, Alg. 6, evaluation).
    pub map_seconds: f64,
    /// See `map_seconds`.
    pub total_seconds: f64,
}

/// A finger-splitting planner for one hand and object (thesis ch. 4).
#[derive(Debug)]
pub struct Splitter {
    hand: SplitHand,
    groups: FingerGroups,
    voxels: Supervoxels,
    scene: CollisionScene,
    centre: Point3<f64>,
    wrench: WrenchSettings,
    model: ContactModel,
    settings: SplitSettings,
}

impl Splitter {
    /// Prepares `hand` (at least three fingers) and `object` (with normals).
    pub fn new(hand: &HandModel, object: &PointCloud, settings: &SplitSettings) -> Result<Self> {
        settings.validate()?;
        if !object.has_normals() {
            return Err(GraspError::invalid("finger splitting needs an object cloud with normals"));
        }
        let hand = SplitHand::new(hand, settings)?;
        let groups = FingerGroups::of(&hand)?;
        let voxels = Supervoxels::new(&hand, object, settings)?;
        let tree = KdTree::from_cloud(object)?;
        let centre = object.centroid().ok_or_else(|| GraspError::invalid("empty object cloud"))?;
        let length = characteristic_length(object.points(), &centre).max(1e-6);
        let wrench = WrenchSettings { torque_scale: length, center: centre, ..WrenchSettings::default() };
        let model = EvaluatorSettings::default().model;
        let scene = CollisionScene { object: tree, obstacles: None, ground: None };
        Ok(Self { hand, groups, voxels, scene, centre, wrench, model, settings: *settings })
    }

    /// Settings.
    pub fn settings(&self) -> &SplitSettings {
        &self.settings
    }

    /// The hand as splitting sees it.
    pub fn hand(&self) -> &SplitHand {
        &self.hand
    }

    /// The finger groups of `Map`.
    pub fn groups(&self) -> &FingerGroups {
        &self.groups
    }

    /// The supervoxels.
    pub fn supervoxels(&self) -> &Supervoxels {
        &self.voxels
    }

    /// The object tree.
    pub fn object(&self) -> &KdTree {
        &self.scene.object
    }

    fn context(&self) -> Context<'_> {
        Context {
            hand: &self.hand,
            tree: &self.scene.object,
            voxels: &self.voxels,
            settings: &self.settings,
            centre: self.centre,
        }
    }

    /// Buffers for [`Self::split_with`].
    pub fn workspace(&self) -> Workspace {
        Workspace {
            cur: self.hand.tips_buffers(),
            trial: self.hand.tips_buffers(),
            depth_bound: 0.0,
            mis_bounds: Vec::new(),
        }
    }

    /// The mapped start of a parallel grasp (Alg. 6 line 2).
    pub fn map(&self, grasp: &ParallelGrasp) -> Result<SplitState> {
        map_parallel(&self.context(), &self.groups, grasp, &mut self.hand.tips_buffers())
    }

    /// Splits one parallel grasp.
    pub fn split(&self, grasp: &ParallelGrasp) -> Result<SplitOutcome> {
        self.split_with(grasp, &mut self.workspace())
    }

    /// Splits every grasp (in parallel, results in input order).
    pub fn split_all(&self, grasps: &[ParallelGrasp]) -> Vec<Result<SplitOutcome>> {
        dexplan_geometry::parallel::on_pool(|| {
            grasps.par_iter().map_init(|| self.workspace(), |ws, g| self.split_with(g, ws)).collect()
        })
    }

    /// [`Self::split`] with caller-owned buffers.
    pub fn split_with(&self, grasp: &ParallelGrasp, ws: &mut Workspace) -> Result<SplitOutcome> {
        let t0 = Instant::now();
        let ctx = self.context();
        let start = map_parallel(&ctx, &self.groups, grasp, &mut ws.cur)?;
        let map_seconds = t0.elapsed().as_secs_f64();
        self.hand.fingertips(&start.config, &start.tip_points, &mut ws.trial)?;
        let start_fitting_error = ws.trial.f.iter().zip(&start.c).map(|(f, c)| (f - c).norm()).sum::<f64>()
            / start.c.len().max(1) as f64;
        let run = iterate(&ctx, start.clone(), ws)?;
        let mut posed = self.hand.points().buffers();
        let grasp_out = self.grasp_from(&run.state, run.outer, &mut posed, ws)?;
        let parallel = {
            let (n1, n2) = (ctx.nearest(&grasp.c1).1, ctx.nearest(&grasp.c2).1);
            SplitMetrics { q: 0.0, ..self.metrics(&[grasp.c1, grasp.c2], &[n1, n2]) }
        };
        let before = SplitMetrics { q: start.quality, ..self.metrics(&start.c, &start.n) };
        let after = SplitMetrics { q: run.state.quality, ..self.metrics(&run.state.c, &run.state.n) };
        Ok(SplitOutcome {
            grasp: grasp_out,
            start,
            run,
            parallel,
            before,
            after,
            start_fitting_error,
            map_seconds,
            total_seconds: t0.elapsed().as_secs_f64(),
        })
    }

    /// Isotropy, `Q_vol` and epsilon of contacts (soft fingers as `dexplan quality`, torques
    /// about the object centre scaled by its characteristic length); `q` is left 0.
    pub fn metrics(&self, c: &[Point3<f64>], n: &[Vector3<f64>]) -> SplitMetrics {
        let contacts: Vec<Contact> =
            c.iter().zip(n).filter_map(|(p, n)| Contact::new(*p, -n, self.model).ok()).collect();
        let map = GraspMap::new(&contacts, &self.wrench).ok();
        let space = WrenchSpace::new(&contacts, &self.wrench).ok();
        SplitMetrics {
            q: 0.0,
            isotropy: map.as_ref().map_or(0.0, GraspMap::isotropy),
            q_vol: map.as_ref().map_or(0.0, GraspMap::q_vol),
            epsilon: space.as_ref().map_or(0.0, WrenchSpace::epsilon),
        }
    }

    /// The state as a [`Grasp`]: penetration of the full cloud, pad contact patches, the mean
    /// fingertip-to-contact distance as fitting error, joints strictly inside their limits.
    fn grasp_from(
        &self,
        state: &SplitState,
        iterations: usize,
        posed: &mut PosedSurface,
        ws: &mut Workspace,
    ) -> Result<Grasp> {
        let s = &self.settings;
        self.hand.points().pose(&state.config, posed)?;
        let depth = self.scene.penetration(posed);
        let contacts = self.scene.grasp_contacts(self.hand.points(), posed, s.contact_distance);
        self.hand.fingertips(&state.config, &state.tip_points, &mut ws.trial)?;
        let tips = &ws.trial.f;
        let fitting_error =
            tips.iter().zip(&state.c).map(|(f, c)| (f - c).norm()).sum::<f64>() / tips.len() as f64;
        let width = tips
            .iter()
            .enumerate()
            .flat_map(|(i, a)| tips[i + 1..].iter().map(move |b| (a - b).norm()))
            .fold(0.0, f64::max);
        let (lo, hi) = self.hand.limits();
        let width_feasible = (0..state.config.q.len()).all(|d| {
            let m = 1e-6 * (hi[d] - lo[d]).abs().max(1e-9);
            hi[d] <= lo[d] || (state.config.q[d] > lo[d] + m && state.config.q[d] < hi[d] - m)
        });
        Ok(Grasp {
            config: state.config.clone(),
            width,
            fitting_error,
            collision: depth > s.collision_tolerance,
            width_feasible,
            closed_at_limit: false,
            contacts,
            iterations,
            sample: None,
            quality: None,
            ranking: None,
        })
    }
}

/// The parallel grasp of a planned gripper grasp: the contact-patch centroids of its two fingers
/// and the palm's approach axis. `index` and `file` name the grasp in errors.
pub fn parallel_from_grasp(
    grasp: &Grasp,
    gripper: &HandModel,
    index: usize,
    file: &str,
) -> Result<ParallelGrasp> {
    let bad =
        |m: String| GraspError::Parse { file: file.to_string(), message: format!("grasp {index}: {m}") };
    if grasp.config.q.len() != gripper.num_dofs() {
        return Err(bad(format!(
            "has {} joint values but hand '{}' has {} DOFs (a grasp for another hand?)",
            grasp.config.q.len(),
            gripper.name(),
            gripper.num_dofs()
        )));
    }
    let mut centres = Vec::new();
    for f in 0..2 {
        let patch = grasp.contacts.iter().find(|c| c.finger == f);
        let Some(patch) = patch.filter(|p| !p.points.is_empty()) else {
            return Err(bad(format!(
                "finger {f} has no contact points (a parallel grasp needs two contacts)"
            )));
        };
        let sum = patch.points.iter().fold(Vector3::zeros(), |a, p| a + Vector3::from(*p));
        let c = Point3::from(sum / patch.points.len() as f64);
        if !c.iter().all(|v| v.is_finite()) {
            return Err(bad(format!("finger {f} has non-finite contact points")));
        }
        centres.push(c);
    }
    let approach = grasp.config.palm.rotation * gripper.approach_axis().into_inner();
    let p = ParallelGrasp { c1: centres[0], c2: centres[1], approach };
    p.validate().map_err(|e| bad(e.to_string()))?;
    Ok(p)
}
