//! Guided sampling for ISF (thesis ch. 2, Alg. 3).
//!
//! The object cloud is clustered by k-means into `K` centres, the candidate
//! grasp positions. Each sample places the grasp centre (centroid of the
//! contact surfaces at `d0`) on the arm `k*` with the smallest average regret,
//! with a random orientation (or, with `surface_orientation`, the opening
//! axis on an antipodal axis of the centre, see [`crate::isf::pregrasp`]), runs ISF and the collision check `f_col`, then
//! updates the regret: `regret_k <- (regret_k trial_k + error) / (trial_k + 1)`,
//! `regret_k <- (1 + gamma col) regret_k`, `trial_k += 1`.
//!
//! Extension of the update ([`RegretFeedback::Valid`], the default;
//! [`RegretFeedback::Thesis`] is the printed update): `error` is the ISF fitting error only when the
//! sample gives a valid grasp (collision-free, possibly after
//! [`crate::isf::repair`], with every finger touching); otherwise it is the
//! outlier distance, the largest error a correspondence may have. In Alg. 3 a
//! colliding fit with a small error keeps its arm's regret low (`gamma = 0.2`
//! only scales it), so the sequential search keeps returning to centres whose
//! fits collide. Chosen on `dexplan bench isf` (seed 1: 43.6 -> 43.9 valid of 60);
//! re-measured on `dexplan bench grasp` objects nobody chose it on, it holds more
//! grasps on set 1 (1238 vs 1199 of the two curved grippers) and as many on sets 2
//! and 3 (642 vs 640), so it stays (`docs/notes/isf-departures.md`).
//!
//! Deterministic and parallel ([`bandit`]): with `batch_size = 1` (the
//! default) the samples follow the sequential Alg. 3 exactly, every sample
//! going to the arm of least regret so far, and a pool of `P > 1` threads
//! keeps every thread evaluating speculated samples, keeping the ones Alg. 3
//! would have drawn. Sample `i` draws its orientation from
//! `rng_for_item(seed, i)`, so the result is the same at any thread count.
//! `batch_size = b > 1` runs rounds of `b` samples on distinct arms before
//! any feedback, which is not Alg. 3: `b >= K` spreads the samples evenly
//! and ignores the regrets (6.3 fewer valid grasps of 60 with `b = K = 6` in
//! `dexplan bench isf`, see [`IsfSettings::batch_size`]).

pub(crate) mod bandit;

use std::time::Instant;

use dexplan_geometry::cluster::{KMeansSettings, kmeans};
use dexplan_geometry::random::rng_for_item;
use dexplan_geometry::robot::HandModel;
use dexplan_geometry::{KdTree, PointCloud};
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3};
use rand::RngExt;

use bandit::{Bandit, Schedule};

use crate::error::{GraspError, Result};
use crate::grasp::{ContactPatch, Grasp};
use crate::isf::fit::finish;
use crate::isf::pregrasp::{PreGrasp, antipodal_axes};
use crate::isf::repair::repair_collision;
use crate::isf::{
    IsfHand, IsfObject, IsfSettings, IsfTrace, IsfWorkspace, NoTrace, RegretFeedback, gripper_collision,
    isf_from,
};
use dexplan_geometry::robot::HandConfig;

/// One evaluated sample.
struct SampleOut {
    grasp: Grasp,
    /// Fitting error before ISF.
    before: f64,
    /// Fitting error of the ISF result (before any repair).
    after: f64,
    /// The regret update's inputs: the ISF fitting error (the outlier
    /// distance unless the sample gives a valid grasp) and `f_col` of the ISF
    /// result before any repair.
    feedback: (f64, bool),
    /// ISF iterations per level.
    levels: Vec<usize>,
    /// IPFO iterations summed and the most of one call.
    ipfo: (usize, usize),
}

/// Statistics of a plan (Table 2.1, Fig. 2.5).
#[derive(Debug, Clone, PartialEq)]
pub struct PlanStats {
    /// Samples evaluated (`K_s`).
    pub samples: usize,
    /// Valid grasps among them: collision-free with every finger touching the object
    /// (the Table 2.1 count).
    pub collision_free: usize,
    /// Wall time of the whole plan (s).
    pub total_seconds: f64,
    /// ISF iterations per pyramid level summed over samples (finest first).
    pub level_iterations: Vec<usize>,
    /// IPFO calls (one per ISF iteration) summed over samples.
    pub ipfo_calls: usize,
    /// IPFO palm-finger iterations summed over samples.
    pub ipfo_iterations: usize,
    /// Most IPFO iterations of any one call (Fig. 2.5b).
    pub ipfo_max_iterations: usize,
    /// Mean fitting error before ISF over samples (m).
    pub mean_error_before: f64,
    /// Mean fitting error after ISF over samples (m; of the ISF results, before
    /// [`crate::isf::repair`] moves colliding ones: the Fig. 2.5 profile).
    pub mean_error_after: f64,
    /// Final regret per k-means centre.
    pub regrets: Vec<f64>,
    /// Trials per centre.
    pub trials: Vec<usize>,
}

/// Grasps (collision-free first, then by fitting error) and statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanResult {
    /// Ranked grasps, one per sample.
    pub grasps: Vec<Grasp>,
    /// Statistics.
    pub stats: PlanStats,
}

/// An ISF grasp planner for one hand and object.
#[derive(Debug)]
pub struct Planner {
    hand: IsfHand,
    object: IsfObject,
    scene: Option<KdTree>,
    centres: Vec<Point3<f64>>,
    /// Antipodal axes per centre (empty without `surface_orientation`).
    pregrasps: Vec<Vec<PreGrasp>>,
    /// The hand's opening axis (palm frame) at `d0`.
    opening: Option<Unit<Vector3<f64>>>,
    /// Jaw widths at `q_min` and `q_max`.
    widths: [f64; 2],
    /// Jaw width at `d0`.
    d0_width: f64,
    settings: IsfSettings,
    /// Initial regret and trial count per centre ([`Self::set_arm_prior`]).
    prior: Option<ArmPrior>,
}

/// Initial regrets and trial counts of the k-means centres (Alg. 3's arms): an external
/// prior on where to sample first, such as the learned explorer's (ch. 3). Alg. 3 starts
/// from zero regrets and trials; a prior arm with `trials = t` counts as `t` samples of
/// average error `regret` in the update `regret_k <- (regret_k trial_k + error) / (trial_k + 1)`.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmPrior {
    /// Initial regret per centre (m, same scale as the fitting error).
    pub regret: Vec<f64>,
    /// Initial trial count per centre.
    pub trials: Vec<usize>,
}

impl Planner {
    /// Prepares the hand surface, the object tree and the k-means centres.
    /// The object needs normals; `scene` (e.g. a table) is only used for collisions.
    pub fn new(
        hand: &HandModel,
        object: &PointCloud,
        scene: Option<&PointCloud>,
        settings: &IsfSettings,
    ) -> Result<Self> {
        let k = settings.clusters.min(object.len());
        let km = kmeans(object, k, &KMeansSettings { seed: settings.seed, ..Default::default() })?;
        Self::with_centres(hand, object, scene, km.centres, settings)
    }

    /// [`Self::new`] with the candidate positions (Alg. 3's arms) given instead of the
    /// k-means centres, e.g. the learned explorer's region proposals (ch. 3);
    /// `settings.clusters` is ignored. Errors when `centres` is empty or not finite.
    pub fn with_centres(
        hand: &HandModel,
        object: &PointCloud,
        scene: Option<&PointCloud>,
        centres: Vec<Point3<f64>>,
        settings: &IsfSettings,
    ) -> Result<Self> {
        if centres.is_empty() || centres.iter().any(|c| !c.coords.iter().all(|v| v.is_finite())) {
            return Err(GraspError::invalid("planner: the centres must be finite and at least one"));
        }
        let isf_hand = IsfHand::new(hand, settings)?;
        let obj = IsfObject::new(object)?;
        let scene = scene.map(|s| KdTree::new(s.points())).transpose()?;
        let mut ws = IsfWorkspace::new(&isf_hand);
        let [lo, hi] = isf_hand.q_range();
        let opening = isf_hand.opening_axis(isf_hand.q0(), &mut ws)?;
        let widths = [isf_hand.width(lo, &mut ws)?, isf_hand.width(hi, &mut ws)?];
        let d0_width = isf_hand.width(isf_hand.q0(), &mut ws)?;
        let settings = &settings.for_hand(isf_hand.flat_pads());
        let pregrasps = if settings.surface_orientation && opening.is_some() {
            let [w_lo, w_hi] = widths;
            centres.iter().map(|c| antipodal_axes(obj.tree(), c, w_lo.min(w_hi), w_lo.max(w_hi))).collect()
        } else {
            vec![Vec::new(); centres.len()]
        };
        Ok(Self {
            hand: isf_hand,
            object: obj,
            scene,
            centres,
            pregrasps,
            opening,
            widths,
            d0_width,
            settings: *settings,
            prior: None,
        })
    }

    /// Starts Alg. 3 from `prior` instead of zero regrets (`None`: Alg. 3 as printed).
    /// Errors when its lengths differ from the number of centres or a regret is negative
    /// or not finite.
    pub fn set_arm_prior(&mut self, prior: Option<ArmPrior>) -> Result<()> {
        if let Some(p) = &prior {
            let k = self.centres.len();
            if p.regret.len() != k || p.trials.len() != k {
                return Err(GraspError::invalid(format!(
                    "arm prior: {} regrets and {} trial counts for {k} centres",
                    p.regret.len(),
                    p.trials.len()
                )));
            }
            if p.regret.iter().any(|r| !(r.is_finite() && *r >= 0.0)) {
                return Err(GraspError::invalid("arm prior: regrets must be finite and >= 0"));
            }
        }
        self.prior = prior;
        Ok(())
    }

    /// Evaluates sample `index` started at centre `arm` outside the bandit: the start pose,
    /// ISF, repair and collision check of one Alg. 3 sample (the same grasp [`Self::plan`]
    /// gives a sample of that index on that arm). For data generation (ch. 3 explorer labels).
    pub fn sample_at(&self, index: usize, arm: usize) -> Result<Grasp> {
        if arm >= self.centres.len() {
            return Err(GraspError::invalid(format!(
                "sample_at: centre {arm} out of range ({} centres)",
                self.centres.len()
            )));
        }
        let mut ws = IsfWorkspace::new(&self.hand);
        let centre = self.hand.grasp_centre(self.hand.q0(), &mut ws)?;
        Ok(self.sample(index as u64, arm, &centre, &mut ws)?.grasp)
    }

    /// The settings in use (after [`IsfSettings::for_hand`]).
    pub fn settings(&self) -> &IsfSettings {
        &self.settings
    }

    /// The prepared hand.
    pub fn hand(&self) -> &IsfHand {
        &self.hand
    }

    /// The k-means centres (candidate positions).
    pub fn centres(&self) -> &[Point3<f64>] {
        &self.centres
    }

    /// The object cloud's tree.
    pub fn object_tree(&self) -> &KdTree {
        self.object.tree()
    }

    /// The collision-only scene's tree, if any.
    pub fn scene_tree(&self) -> Option<&KdTree> {
        self.scene.as_ref()
    }

    /// The antipodal axes of every centre used for surface-guided orientations.
    pub fn pregrasps(&self) -> &[Vec<PreGrasp>] {
        &self.pregrasps
    }

    /// Runs Alg. 3 (in rayon's current pool, on one of its workers:
    /// [`dexplan_geometry::parallel::on_pool`], as the samples are parallel
    /// loops or tasks).
    pub fn plan(&self) -> Result<PlanResult> {
        dexplan_geometry::parallel::on_pool(|| self.plan_with_progress(&mut |_, _| {}))
    }

    /// [`Self::plan`] calling `progress(done, total)` after every round of
    /// `batch_size` samples, or with `batch_size = 1` as samples are kept
    /// (for progress bars; called on the calling thread).
    pub fn plan_with_progress(&self, progress: &mut dyn FnMut(usize, usize)) -> Result<PlanResult> {
        let t0 = Instant::now();
        let s = &self.settings;
        let bandit = self.run_rounds(s.samples, progress)?;
        let Bandit { results, regret, trial, .. } = bandit;
        let samples = results.len();
        let mut level_iterations = vec![0; s.levels];
        let (mut before, mut after) = (0.0, 0.0);
        let (mut ipfo_iterations, mut ipfo_max_iterations) = (0, 0);
        for r in &results {
            for (acc, v) in level_iterations.iter_mut().zip(&r.levels) {
                *acc += v;
            }
            before += r.before;
            after += r.after;
            ipfo_iterations += r.ipfo.0;
            ipfo_max_iterations = ipfo_max_iterations.max(r.ipfo.1);
        }
        let ipfo_calls = level_iterations.iter().sum();
        let mut grasps: Vec<Grasp> = results.into_iter().map(|r| r.grasp).collect();
        grasps.sort_by(Grasp::plan_order);
        let collision_free = grasps.iter().filter(|g| g.is_valid()).count();
        let stats = PlanStats {
            samples,
            collision_free,
            total_seconds: t0.elapsed().as_secs_f64(),
            level_iterations,
            ipfo_calls,
            ipfo_iterations,
            ipfo_max_iterations,
            mean_error_before: before / samples.max(1) as f64,
            mean_error_after: after / samples.max(1) as f64,
            regrets: regret,
            trials: trial,
        };
        Ok(PlanResult { grasps, stats })
    }

    /// The iteration trace of sample `index` of [`Self::plan`] (same seed, same
    /// arm, same result): replays the regret rounds before the sample's round,
    /// then runs that sample with a recording observer. Costs at most one plan.
    /// The steps are those of ISF; when the plan repaired the sample's
    /// collision ([`crate::isf::repair`]), the trace's `fit` holds the repaired
    /// configuration, error and contacts (the planned grasp), so it still ends
    /// where the plan did.
    pub fn trace_sample(&self, index: usize) -> Result<IsfTrace> {
        let s = &self.settings;
        if index >= s.samples {
            return Err(GraspError::invalid(format!(
                "trace_sample: sample {index} out of range (the plan has {} samples)",
                s.samples
            )));
        }
        let round_start = index - index % s.batch_size;
        let bandit = self.run_rounds(round_start, &mut |_, _| {})?;
        let arm = bandit.arms(round_start, s.batch_size.min(s.samples - round_start))[index - round_start].1;
        let mut ws = IsfWorkspace::new(&self.hand);
        let centre = self.hand.grasp_centre(self.hand.q0(), &mut ws)?;
        let start = self.start_pose(index as u64, arm, &centre, &mut ws)?;
        let mut trace = IsfTrace::new(index, start.palm);
        let mut fit = isf_from(&self.hand, &self.object, start, &self.settings, &mut ws, &mut trace)?;
        let iterations = fit.level_iterations.iter().sum();
        let grasp = self.grasp_from(&fit.config, fit.error, iterations, &fit.contacts, &mut ws)?;
        if let Some((fixed, error, contacts)) = self.repair(&grasp, &mut ws)? {
            fit.config = fixed.config;
            fit.error = error;
            fit.contacts = contacts;
        }
        trace.fit = Some(fit);
        Ok(trace)
    }

    /// Runs the bandit of Alg. 3 until `limit` samples are done (`limit`
    /// must be a multiple of `batch_size` or `samples`).
    fn run_rounds(&self, limit: usize, progress: &mut dyn FnMut(usize, usize)) -> Result<Bandit<SampleOut>> {
        let s = &self.settings;
        let mut ws0 = IsfWorkspace::new(&self.hand);
        let centre = self.hand.grasp_centre(self.hand.q0(), &mut ws0)?;
        let bandit = match &self.prior {
            Some(p) => Bandit::with_prior(p.regret.clone(), p.trials.clone(), s.gamma),
            None => Bandit::new(self.centres.len(), s.gamma),
        };
        bandit.run(
            &Schedule { limit, batch_size: s.batch_size },
            || IsfWorkspace::new(&self.hand),
            |ws, i, arm| self.sample(i as u64, arm, &centre, ws),
            |r| r.feedback,
            &mut |done| progress(done, s.samples),
        )
    }

    /// Initial palm pose of sample `index` at centre `arm` (Alg. 3 line 4):
    /// the grasp centre on the k-means centre with a uniformly random
    /// orientation, or, when the centre has antipodal axes, the grasp centre
    /// on the midpoint of a random one with the opening axis along it (random
    /// sign) and the best of `roll_candidates` random rolls about it: fewest
    /// penetrating points with the jaws closed to the axis' width (a cheap
    /// predictor of the fitted grasp, which mostly collides where a pad's
    /// box corners dig into a surface curving across it), ties to the first.
    /// The start configuration keeps the DOF at `d0`, except that with
    /// [`IsfSettings::object_opening`] a `d0` wider than the axis' width plus
    /// the correspondence distance is narrowed to that width (each pad starts
    /// half the correspondence distance off the surface, within reach of it).
    fn start_pose(
        &self,
        index: u64,
        arm: usize,
        grasp_centre: &Point3<f64>,
        ws: &mut IsfWorkspace,
    ) -> Result<HandConfig> {
        let q0 = self.hand.q0();
        let at_d0 = |palm: Isometry3<f64>| HandConfig { palm, q: nalgebra::DVector::from_element(1, q0) };
        let mut rng = rng_for_item(self.settings.seed, index);
        let place = |rot: UnitQuaternion<f64>, at: &Point3<f64>| {
            Isometry3::from_parts(Translation3::from(at.coords - rot * grasp_centre.coords), rot)
        };
        let axes = &self.pregrasps[arm];
        let Some(opening) = self.opening.filter(|_| !axes.is_empty()) else {
            return Ok(at_d0(place(random_rotation(&mut rng), &self.centres[arm])));
        };
        let pick = &axes[rng.random_range(0..axes.len())];
        let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
        let axis = Unit::new_unchecked(pick.axis.into_inner() * sign);
        let align = UnitQuaternion::rotation_between_axis(&opening, &axis).unwrap_or_else(|| {
            // Antiparallel: half a turn about any axis perpendicular to the opening.
            let helper = if opening.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
            UnitQuaternion::from_axis_angle(
                &Unit::new_normalize(opening.cross(&helper)),
                std::f64::consts::PI,
            )
        });
        let trees = self.trees();
        let mut best: Option<(usize, Isometry3<f64>)> = None;
        let [lo, hi] = self.hand.q_range();
        let [w_lo, w_hi] = self.widths;
        let q_at = |width: f64| {
            if (w_hi - w_lo).abs() > 1e-12 {
                (lo + (width - w_lo) / (w_hi - w_lo) * (hi - lo)).clamp(lo.min(hi), lo.max(hi))
            } else {
                q0
            }
        };
        let closed = q_at(pick.width);
        let reach = pick.width + self.settings.max_correspondence_distance;
        let start_q = if self.settings.object_opening && self.d0_width > reach { q_at(reach) } else { q0 };
        let start =
            |palm: Isometry3<f64>| HandConfig { palm, q: nalgebra::DVector::from_element(1, start_q) };
        let mut config =
            HandConfig { palm: Isometry3::identity(), q: nalgebra::DVector::from_element(1, closed) };
        for _ in 0..self.settings.roll_candidates {
            let roll = UnitQuaternion::from_axis_angle(&axis, rng.random_range(0.0..std::f64::consts::TAU));
            config.palm = place(roll * align, &pick.centre);
            if self.settings.roll_candidates == 1 {
                return Ok(start(config.palm));
            }
            let inside = gripper_collision(
                &self.hand,
                &config,
                &trees,
                self.settings.collision_tolerance,
                self.settings.exact_collision,
                ws,
            )?;
            if best.is_none_or(|(n, _)| inside < n) {
                best = Some((inside, config.palm));
            }
            if inside == 0 {
                break;
            }
        }
        Ok(start(best.map_or(config.palm, |(_, p)| p)))
    }

    /// One sample: random orientation about the centre, ISF, collision check.
    fn sample(
        &self,
        index: u64,
        arm: usize,
        grasp_centre: &Point3<f64>,
        ws: &mut IsfWorkspace,
    ) -> Result<SampleOut> {
        let start = self.start_pose(index, arm, grasp_centre, ws)?;
        let fit = isf_from(&self.hand, &self.object, start, &self.settings, ws, &mut NoTrace)?;
        let mut out = self.evaluate(fit, ws)?;
        if let Some((grasp, _, _)) = self.repair(&out.grasp, ws)? {
            out.grasp = grasp;
        }
        if !out.grasp.is_valid() && self.settings.regret_feedback == RegretFeedback::Valid {
            // No grasp from this sample: the largest error (module docs).
            out.feedback.0 = self.settings.max_correspondence_distance;
        }
        out.grasp.sample = Some(index as usize);
        Ok(out)
    }

    /// The correction ([`crate::isf::repair`]) of a colliding `grasp` with its
    /// fitting error and contacts, when it is valid by the same yardstick
    /// (collision-free, every finger touching); `None` otherwise. The regret
    /// update still sees the ISF result's `f_col` = 1 and fitting error when
    /// the repair succeeds (the outlier distance when it fails, see the
    /// module docs).
    fn repair(
        &self,
        grasp: &Grasp,
        ws: &mut IsfWorkspace,
    ) -> Result<Option<(Grasp, f64, Vec<crate::isf::ContactPair>)>> {
        let s = &self.settings;
        if !grasp.collision || s.repair_distance <= 0.0 {
            return Ok(None);
        }
        let trees = self.trees();
        let Some(mut config) = repair_collision(
            &self.hand,
            &grasp.config,
            &trees,
            s.collision_tolerance,
            s.repair_distance,
            s.repair_fingers,
            ws,
        )?
        else {
            return Ok(None);
        };
        let (error, contacts) = finish(&self.hand, &self.object, &mut config, s, ws)?;
        let fixed = self.grasp_from(&config, error, grasp.iterations, &contacts, ws)?;
        Ok(fixed.is_valid().then_some((fixed, error, contacts)))
    }

    /// The object tree and the scene's, for collision checks.
    fn trees(&self) -> Vec<&KdTree> {
        let mut trees: Vec<&KdTree> = vec![self.object.tree()];
        if let Some(t) = &self.scene {
            trees.push(t);
        }
        trees
    }

    /// Turns an ISF result into a [`Grasp`] (collision, width, contact patches).
    fn evaluate(&self, fit: crate::isf::IsfFit, ws: &mut IsfWorkspace) -> Result<SampleOut> {
        let grasp =
            self.grasp_from(&fit.config, fit.error, fit.level_iterations.iter().sum(), &fit.contacts, ws)?;
        // A sample whose fingers do not all touch fitted nothing: count it at the
        // largest error a correspondence may have, not at its (tiny) one-sided error.
        let error = if grasp.touches_every_finger() || self.settings.regret_feedback == RegretFeedback::Thesis
        {
            grasp.fitting_error
        } else {
            self.settings.max_correspondence_distance
        };
        let feedback = (error, grasp.collision);
        Ok(SampleOut {
            grasp,
            before: fit.initial_error,
            after: fit.error,
            feedback,
            levels: fit.level_iterations,
            ipfo: (fit.ipfo_iterations, fit.ipfo_max_iterations),
        })
    }

    /// Evaluates a given configuration (collision, width) without fitting; the
    /// fitting error and contacts are those of the final correspondences of ISF
    /// when called from [`Self::plan`].
    pub fn grasp_from(
        &self,
        config: &dexplan_geometry::robot::HandConfig,
        fitting_error: f64,
        iterations: usize,
        contacts: &[crate::isf::ContactPair],
        ws: &mut IsfWorkspace,
    ) -> Result<Grasp> {
        let trees = self.trees();
        let inside = gripper_collision(
            &self.hand,
            config,
            &trees,
            self.settings.collision_tolerance,
            self.settings.exact_collision,
            ws,
        )?;
        let q = config.q.get(0).copied().ok_or_else(|| GraspError::invalid("configuration has no DOF"))?;
        let [lo, hi] = self.hand.q_range();
        let margin = 1e-6 * (hi - lo).abs().max(1e-9);
        let nf = self.hand.hand().fingers().len();
        let mut patches: Vec<ContactPatch> =
            (0..nf).map(|f| ContactPatch { finger: f, points: Vec::new(), normals: Vec::new() }).collect();
        for c in contacts.iter().filter(|c| c.distance <= self.settings.contact_distance) {
            if let Some(p) = patches.get_mut(c.finger) {
                p.points.push([c.point.x, c.point.y, c.point.z]);
                p.normals.push([c.normal.x, c.normal.y, c.normal.z]);
            }
        }
        let width = self.hand.width(q, ws)?;
        let closed_at_limit = self.at_closing_limit(q, margin, ws)?;
        Ok(Grasp {
            config: config.clone(),
            width,
            fitting_error,
            collision: inside > 0,
            width_feasible: q > lo + margin && q < hi - margin,
            closed_at_limit,
            contacts: patches,
            iterations,
            sample: None,
            quality: None,
            ranking: None,
        })
    }
}

impl Planner {
    /// Whether `q` sits (within `margin`) at the joint limit where the jaws are narrowest: closed
    /// as far as the hardware goes, so they cannot squeeze what they touch. The URDF's limits,
    /// not a narrower planning range: at the end of that range the jaws can still close.
    fn at_closing_limit(&self, q: f64, margin: f64, ws: &mut IsfWorkspace) -> Result<bool> {
        let Some(dof) = self.hand.hand().robot().dofs().first() else { return Ok(false) };
        let (lo, hi) = (dof.lower, dof.upper);
        let (at_lo, at_hi) = ((q - lo).abs() <= margin, (q - hi).abs() <= margin);
        if !(at_lo || at_hi) || !(lo.is_finite() && hi.is_finite()) {
            return Ok(false);
        }
        let (w_lo, w_hi) = (self.hand.width(lo, ws)?, self.hand.width(hi, ws)?);
        Ok(if w_lo <= w_hi { at_lo } else { at_hi })
    }
}

/// A uniformly distributed rotation (Shoemake's method).
pub fn random_rotation(rng: &mut impl rand::Rng) -> UnitQuaternion<f64> {
    let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
    let tau = std::f64::consts::TAU;
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    let q = Quaternion::new(
        a * (tau * u2).sin(),
        a * (tau * u2).cos(),
        b * (tau * u3).sin(),
        b * (tau * u3).cos(),
    );
    UnitQuaternion::from_quaternion(q)
}
