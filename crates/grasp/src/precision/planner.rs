//! The outer loop of Fig. 5.2: guided sampling over the k-means centres of the object (ch. 2's
//! regret bandit, [`crate::sampling`], fed 0 for a valid grasp and 1 otherwise, so the centres
//! are ranked by success rate; colliding samples scale the regret by `1 + gamma`), each sample
//! running Alg. 7 ([`super::ppo_jpo`]) and ending as a [`Grasp`] with its collision check and
//! fingertip contact patches.

use std::time::Instant;

use dexplan_geometry::cluster::{KMeansSettings, kmeans};
use dexplan_geometry::random::rng_for_item;
use dexplan_geometry::robot::{HandConfig, HandModel};
use dexplan_geometry::{KdTree, PointCloud};
use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use rand::RngExt;

use crate::error::{GraspError, Result};
use crate::grasp::Grasp;
use crate::precision::PrecisionSettings;
use crate::precision::hand_points::HandPoints;
use crate::precision::penalty::{CollisionScene, Ground};
use crate::precision::ppo_jpo::{PpoJpoResult, Workspace, ppo_jpo, update};
use crate::sampling::bandit::{Bandit, Schedule};
use crate::sampling::{PlanResult, PlanStats};

/// A PPO-JPO precision-grasp planner for one hand and object (thesis ch. 5).
#[derive(Debug)]
pub struct PrecisionPlanner {
    points: HandPoints,
    scene: CollisionScene,
    p_com: Point3<f64>,
    centres: Vec<Point3<f64>>,
    centre_normals: Vec<Unit<Vector3<f64>>>,
    settings: PrecisionSettings,
}

/// One evaluated sample.
struct SampleOut {
    grasp: Grasp,
    run: PpoJpoResult,
}

impl PrecisionPlanner {
    /// Prepares the hand points, the object tree and the k-means centres. The object needs
    /// normals; `obstacles` are penetration-checked only; `ground` is the support plane (Table 5.1).
    pub fn new(
        hand: &HandModel,
        object: &PointCloud,
        obstacles: Option<&PointCloud>,
        ground: Option<Ground>,
        settings: &PrecisionSettings,
    ) -> Result<Self> {
        settings.validate()?;
        if !object.has_normals() {
            return Err(GraspError::invalid("precision planning needs an object cloud with normals"));
        }
        let points = HandPoints::new(hand, settings)?;
        let tree = KdTree::from_cloud(object)?;
        let obstacles = obstacles.map(|o| KdTree::new(o.points())).transpose()?;
        let p_com = object.centroid().ok_or_else(|| GraspError::invalid("empty object cloud"))?;
        let k = settings.clusters.min(object.len());
        let km = kmeans(object, k, &KMeansSettings { seed: settings.seed, ..Default::default() })?;
        let normals = object.normals().unwrap_or_default();
        let centre_normals = km
            .centres
            .iter()
            .map(|c| {
                let n = tree.k_nearest_vec(c, 10).iter().fold(Vector3::zeros(), |a, &(j, _)| a + normals[j]);
                Unit::try_new(n, 1e-9).unwrap_or_else(|| Unit::new_normalize(c - p_com + Vector3::z() * 1e-9))
            })
            .collect();
        // Contact patches need a few object points under a pad: at least 1.5 point spacings.
        let step = (object.len() / 200).max(1);
        let spacing: Vec<f64> = (0..object.len())
            .step_by(step)
            .filter_map(|i| tree.k_nearest_vec(&object.points()[i], 2).get(1).map(|&(_, d)| d))
            .collect();
        let mean_spacing = spacing.iter().sum::<f64>() / spacing.len().max(1) as f64;
        let mut settings = *settings;
        settings.contact_distance = settings.contact_distance.max(1.5 * mean_spacing);
        let scene = CollisionScene { object: tree, obstacles, ground };
        Ok(Self { points, scene, p_com, centres: km.centres, centre_normals, settings })
    }

    /// The settings in use (`contact_distance` raised to 1.5 object point spacings when smaller).
    pub fn settings(&self) -> &PrecisionSettings {
        &self.settings
    }

    /// The hand's point representation.
    pub fn hand_points(&self) -> &HandPoints {
        &self.points
    }

    /// The collision scene (object, obstacles, ground).
    pub fn scene(&self) -> &CollisionScene {
        &self.scene
    }

    /// The object centre `p_com`.
    pub fn object_centre(&self) -> Point3<f64> {
        self.p_com
    }

    /// The k-means centres.
    pub fn centres(&self) -> &[Point3<f64>] {
        &self.centres
    }

    /// The start configuration of sample `index` at centre `arm`: approach against the surface
    /// normal there (reflected downwards when it would come from below the ground), a random roll
    /// about it, the open hand of [`HandPoints::open_q`], the fingertip centroid on the centre.
    pub fn start_config(&self, index: u64, arm: usize) -> Result<HandConfig> {
        let s = &self.settings;
        let hand = self.points.hand();
        let q = self.points.open_q(s.open_fraction);
        let mut rng = rng_for_item(s.seed, index);
        let n = self.centre_normals[arm];
        let mut a = -n.into_inner();
        if let Some(g) = &self.scene.ground {
            let up = a.dot(&g.normal);
            if up > 0.0 {
                a -= g.normal.into_inner() * (2.0 * up);
            }
        }
        let a = Unit::new_normalize(a);
        let axis = hand.approach_axis();
        let align = UnitQuaternion::rotation_between_axis(&axis, &a).unwrap_or_else(|| {
            let helper = if axis.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
            UnitQuaternion::from_axis_angle(&Unit::new_normalize(axis.cross(&helper)), std::f64::consts::PI)
        });
        let roll = UnitQuaternion::from_axis_angle(&a, rng.random_range(0.0..std::f64::consts::TAU));
        let rot = roll * align;
        let at_origin = HandConfig { palm: Isometry3::identity(), q: q.clone() };
        let mut poses = vec![Isometry3::identity(); hand.robot().num_links()];
        hand.link_poses(&at_origin, &mut poses)?;
        let pads = self.points.pads();
        let m = pads.iter().fold(Vector3::zeros(), |acc, p| acc + (poses[p.link] * p.centre_in_link).coords)
            / pads.len() as f64;
        let target = self.centres[arm] + n.into_inner() * s.standoff;
        let palm = Isometry3::from_parts(Translation3::from(target.coords - rot * m), rot);
        Ok(HandConfig { palm, q })
    }

    /// Runs the guided sampling (in rayon's current pool; same result at any thread count).
    pub fn plan(&self) -> Result<PlanResult> {
        dexplan_geometry::parallel::on_pool(|| self.plan_with_progress(&mut |_, _| {}))
    }

    /// [`Self::plan`] calling `progress(done, total)` as samples are kept.
    pub fn plan_with_progress(&self, progress: &mut dyn FnMut(usize, usize)) -> Result<PlanResult> {
        let t0 = Instant::now();
        let s = &self.settings;
        let bandit = Bandit::new(self.centres.len(), s.gamma).run(
            &Schedule { limit: s.samples, batch_size: 1 },
            || Workspace::new(&self.points),
            |ws, i, arm| self.sample(i as u64, arm, ws),
            |r| (if r.grasp.is_valid() { 0.0 } else { 1.0 }, r.grasp.collision),
            &mut |done| progress(done, s.samples),
        )?;
        let Bandit { results, regret, trial, .. } = bandit;
        let samples = results.len();
        let (mut before, mut after, mut iterations) = (0.0, 0.0, 0);
        for r in &results {
            before += r.run.before.fitting;
            after += r.run.after.fitting;
            iterations += r.run.iterations;
        }
        let mut grasps: Vec<Grasp> = results.into_iter().map(|r| r.grasp).collect();
        grasps.sort_by(Grasp::plan_order);
        let collision_free = grasps.iter().filter(|g| g.is_valid()).count();
        let stats = PlanStats {
            samples,
            collision_free,
            total_seconds: t0.elapsed().as_secs_f64(),
            level_iterations: vec![iterations],
            ipfo_calls: 0,
            ipfo_iterations: 0,
            ipfo_max_iterations: 0,
            mean_error_before: before / samples.max(1) as f64,
            mean_error_after: after / samples.max(1) as f64,
            regrets: regret,
            trials: trial,
        };
        Ok(PlanResult { grasps, stats })
    }

    /// Runs Alg. 7 for sample `index` at centre `arm` and evaluates the result.
    fn sample(&self, index: u64, arm: usize, ws: &mut Workspace) -> Result<SampleOut> {
        let start = self.start_config(index, arm)?;
        let run = ppo_jpo(&self.points, &self.scene, &self.p_com, &start, &self.settings, ws)?;
        let mut grasp = self.grasp_from(&run.config, run.after.fitting, run.iterations, ws)?;
        grasp.sample = Some(index as usize);
        Ok(SampleOut { grasp, run })
    }

    /// Evaluates a configuration: penetration of object, obstacles and ground beyond
    /// `collision_tolerance`, fingertip contact patches, span (`width`: the largest fingertip
    /// distance) and whether every single-finger DOF ended strictly inside its range.
    pub fn grasp_from(
        &self,
        config: &HandConfig,
        fitting_error: f64,
        iterations: usize,
        ws: &mut Workspace,
    ) -> Result<Grasp> {
        let s = &self.settings;
        update(&self.points, &self.scene, &self.p_com, config, s.w0, s, ws)?;
        let depth = self.scene.penetration(&ws.posed);
        let contacts = self.scene.grasp_contacts(&self.points, &ws.posed, s.contact_distance);
        let tips: Vec<Point3<f64>> = ws.contacts.iter().map(|c| c.p_f).collect();
        let width = tips
            .iter()
            .enumerate()
            .flat_map(|(i, a)| tips[i + 1..].iter().map(move |b| (a - b).norm()))
            .fold(0.0, f64::max);
        let (lo, hi) = self.points.limits();
        let width_feasible =
            (0..config.q.len()).filter(|&d| self.points.finger_of_dof()[d].is_some()).all(|d| {
                let m = 1e-6 * (hi[d] - lo[d]).abs().max(1e-9);
                config.q[d] > lo[d] + m && config.q[d] < hi[d] - m
            });
        Ok(Grasp {
            config: config.clone(),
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
