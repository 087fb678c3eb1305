//! The MDISF planner (thesis ch. 6, Fig. 6.1): guided sampling over the object's k-means centres
//! (ch. 2's regret bandit, [`crate::sampling`]: 0 for a valid grasp, 1 otherwise, colliding samples
//! scaled by `1 + gamma`), MDISF ([`super::fit`]) from every start, and the collision check and
//! finger contacts of the result. Every length is derived from the hand's reach and the object's
//! point spacing.

use std::time::Instant;

use dexplan_geometry::cluster::{KMeansSettings, kmeans};
use dexplan_geometry::random::rng_for_item;
use dexplan_geometry::robot::{HandConfig, HandModel};
use dexplan_geometry::{KdTree, PointCloud};
use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use rand::RngExt;

use crate::error::{GraspError, Result};
use crate::grasp::{ContactPatch, Grasp};
use crate::mdisf::close::close_fingers;
use crate::mdisf::fit::{FitContext, FitWorkspace, MdisfRun};
use crate::mdisf::hand::MdisfHand;
use crate::mdisf::settings::MdisfSettings;
use crate::precision::{CollisionScene, Ground};
use crate::sampling::bandit::{Bandit, Schedule};
use crate::sampling::{PlanResult, PlanStats};

/// An MDISF planner for one hand and object.
#[derive(Debug)]
pub struct MdisfPlanner {
    hand: MdisfHand,
    scene: CollisionScene,
    centre: Point3<f64>,
    radius: f64,
    centres: Vec<Point3<f64>>,
    centre_normals: Vec<Unit<Vector3<f64>>>,
    settings: MdisfSettings,
}

/// One evaluated sample: the grasp and its MDISF run.
#[derive(Debug, Clone)]
pub struct MdisfSample {
    /// The grasp.
    pub grasp: Grasp,
    /// The run (profile, iterations).
    pub run: MdisfRun,
}

/// A plan with its per-sample runs (for the Fig. 6.7 profiles).
#[derive(Debug, Clone)]
pub struct MdisfPlan {
    /// Grasps (valid first) and statistics.
    pub result: PlanResult,
    /// The runs, in sample order.
    pub runs: Vec<MdisfRun>,
}

impl MdisfPlanner {
    /// Prepares the hand, the object tree and the k-means centres. The object needs normals;
    /// `obstacles` collide only; `ground` is the support plane.
    pub fn new(
        hand: &HandModel,
        object: &PointCloud,
        obstacles: Option<&PointCloud>,
        ground: Option<Ground>,
        settings: &MdisfSettings,
    ) -> Result<Self> {
        settings.validate()?;
        if !object.has_normals() {
            return Err(GraspError::invalid("MDISF needs an object cloud with normals"));
        }
        let hand = MdisfHand::new(hand, settings)?;
        let tree = KdTree::from_cloud(object)?;
        let obstacles = obstacles.filter(|o| !o.is_empty()).map(|o| KdTree::new(o.points())).transpose()?;
        let centre = object.centroid().ok_or_else(|| GraspError::invalid("empty object cloud"))?;
        let radius = object.points().iter().map(|p| (p - centre).norm()).fold(0.0, f64::max);
        let k = settings.clusters.min(object.len());
        let km = kmeans(object, k, &KMeansSettings { seed: settings.seed, ..Default::default() })?;
        let normals = object.normals().unwrap_or_default();
        let centre_normals = km
            .centres
            .iter()
            .map(|c| {
                let n = tree.k_nearest_vec(c, 10).iter().fold(Vector3::zeros(), |a, &(j, _)| a + normals[j]);
                Unit::try_new(n, 1e-9)
                    .unwrap_or_else(|| Unit::new_normalize(c - centre + Vector3::z() * 1e-9))
            })
            .collect();
        let step = (object.len() / 200).max(1);
        let spacing: Vec<f64> = (0..object.len())
            .step_by(step)
            .filter_map(|i| tree.k_nearest_vec(&object.points()[i], 2).get(1).map(|&(_, d)| d))
            .collect();
        let mean_spacing = spacing.iter().sum::<f64>() / spacing.len().max(1) as f64;
        let mut settings = *settings;
        settings.contact_distance = settings.contact_distance.max(1.5 * mean_spacing);
        let scene = CollisionScene { object: tree, obstacles, ground };
        Ok(Self { hand, scene, centre, radius, centres: km.centres, centre_normals, settings })
    }

    /// The settings in use (`contact_distance` raised to 1.5 object point spacings when smaller).
    pub fn settings(&self) -> &MdisfSettings {
        &self.settings
    }

    /// The MDISF hand.
    pub fn hand(&self) -> &MdisfHand {
        &self.hand
    }

    /// Object, obstacles and ground.
    pub fn scene(&self) -> &CollisionScene {
        &self.scene
    }

    /// The object centroid (the pivot of palm rotations).
    pub fn object_centre(&self) -> Point3<f64> {
        self.centre
    }

    /// Largest distance of an object point from the centroid (m).
    pub fn object_radius(&self) -> f64 {
        self.radius
    }

    /// The k-means centres.
    pub fn centres(&self) -> &[Point3<f64>] {
        &self.centres
    }

    fn context(&self) -> FitContext<'_> {
        FitContext { hand: &self.hand, scene: &self.scene, pivot: self.centre, settings: &self.settings }
    }

    /// Start of sample `index` at centre `arm`: approach against the surface normal there
    /// (reflected downwards when it would come from below the ground), a random roll about it, the
    /// open hand, the fingertip pad centroid on the centre.
    pub fn start_config(&self, index: u64, arm: usize) -> Result<HandConfig> {
        let points = self.hand.points();
        let hand = points.hand();
        let q = points.open_q(self.settings.open_fraction);
        let mut rng = rng_for_item(self.settings.seed, index);
        let n = self.centre_normals[arm];
        let mut a = -n.into_inner();
        if let Some(g) = &self.scene.ground {
            let up = a.dot(&g.normal);
            if up > 0.0 {
                a -= g.normal.into_inner() * (2.0 * up);
            }
        }
        let a = Unit::try_new(a, 1e-9).unwrap_or(-Vector3::z_axis());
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
        let pads = points.pads();
        let m = pads.iter().fold(Vector3::zeros(), |acc, p| acc + (poses[p.link] * p.centre_in_link).coords)
            / pads.len() as f64;
        let palm = Isometry3::from_parts(Translation3::from(self.centres[arm].coords - rot * m), rot);
        Ok(HandConfig { palm, q })
    }

    /// Runs the guided sampling (rayon's current pool; same result at any thread count).
    pub fn plan(&self) -> Result<PlanResult> {
        Ok(self.plan_with_runs()?.result)
    }

    /// [`Self::plan`] keeping every sample's MDISF run.
    pub fn plan_with_runs(&self) -> Result<MdisfPlan> {
        dexplan_geometry::parallel::on_pool(|| {
            let t0 = Instant::now();
            let s = &self.settings;
            let bandit = Bandit::new(self.centres.len(), s.gamma).run(
                &Schedule { limit: s.samples, batch_size: 1 },
                || FitWorkspace::new(&self.hand),
                |ws, i, arm| self.sample(i as u64, arm, ws),
                |r: &MdisfSample| (if r.grasp.is_valid() { 0.0 } else { 1.0 }, r.grasp.collision),
                &mut |_| {},
            )?;
            let Bandit { results, regret, trial, .. } = bandit;
            let samples = results.len();
            let (mut before, mut after, mut calls, mut pfo) = (0.0, 0.0, 0, 0);
            let mut runs = Vec::with_capacity(samples);
            let mut grasps = Vec::with_capacity(samples);
            for r in results {
                before += r.run.before.fitting;
                after += r.grasp.fitting_error;
                calls += r.run.ipfo_calls;
                pfo += r.run.pfo_iterations;
                grasps.push(r.grasp);
                runs.push(r.run);
            }
            grasps.sort_by(Grasp::plan_order);
            let collision_free = grasps.iter().filter(|g| g.is_valid()).count();
            let stats = PlanStats {
                samples,
                collision_free,
                total_seconds: t0.elapsed().as_secs_f64(),
                level_iterations: vec![calls],
                ipfo_calls: calls,
                ipfo_iterations: pfo,
                ipfo_max_iterations: s.t_max,
                mean_error_before: before / samples.max(1) as f64,
                mean_error_after: after / samples.max(1) as f64,
                regrets: regret,
                trials: trial,
            };
            Ok(MdisfPlan { result: PlanResult { grasps, stats }, runs })
        })
    }

    /// MDISF for sample `index` at centre `arm`, its fingers closed onto the object
    /// ([`super::close`]), evaluated.
    pub fn sample(&self, index: u64, arm: usize, ws: &mut FitWorkspace) -> Result<MdisfSample> {
        let start = self.start_config(index, arm)?;
        let mut run = self.context().run(&start, ws)?;
        let s = &self.settings;
        let tol = (s.contact_distance, s.collision_tolerance);
        close_fingers(&self.hand, &self.scene, &self.centre, &mut run.config, tol, &mut ws.posed)?;
        let mut grasp = self.grasp_from(&run.config, ws)?;
        grasp.iterations = run.ipfo_calls;
        grasp.sample = Some(index as usize);
        Ok(MdisfSample { grasp, run })
    }

    /// Evaluates a configuration: penetration of object, obstacles and ground beyond
    /// `collision_tolerance`; per finger the object points within `contact_distance` of the
    /// finger's surface points; the fitting error (mean point-to-plane distance of the finest
    /// level's correspondences); the span (largest pad-centre distance); and whether every DOF
    /// ended strictly inside its range.
    pub fn grasp_from(&self, config: &HandConfig, ws: &mut FitWorkspace) -> Result<Grasp> {
        let s = &self.settings;
        let ctx = self.context();
        ctx.linearise(config, 0, s.w0, ws)?;
        self.hand.hand().link_poses(config, &mut ws.ipfo.poses)?;
        let mut r = nalgebra::DVector::zeros(0);
        let parts = ws.system().parts(&self.hand, &ws.ipfo.poses, config.q.as_slice(), &mut r);
        let fitting_error =
            if ws.system().fit.is_empty() { ctx.outlier_distance() } else { parts.mean_distance };
        let depth = self.scene.penetration(&ws.posed);
        let contacts = self.finger_contacts(ws);
        let points = self.hand.points();
        let tips: Vec<Point3<f64>> =
            points.pads().iter().map(|p| ws.posed.link_poses[p.link] * p.centre_in_link).collect();
        let width = tips
            .iter()
            .enumerate()
            .flat_map(|(i, a)| tips[i + 1..].iter().map(move |b| (a - b).norm()))
            .fold(0.0, f64::max);
        let (lo, hi) = points.limits();
        let width_feasible = (0..config.q.len()).all(|d| {
            let m = 1e-6 * (hi[d] - lo[d]).abs().max(1e-9);
            config.q[d] >= lo[d] - m && config.q[d] <= hi[d] + m
        });
        Ok(Grasp {
            config: config.clone(),
            width,
            fitting_error,
            collision: depth > s.collision_tolerance,
            width_feasible,
            closed_at_limit: false,
            contacts,
            iterations: 0,
            sample: None,
            quality: None,
            ranking: None,
        })
    }

    /// Per finger, the object points within `contact_distance` of its surface points (posed in
    /// `ws.posed`).
    fn finger_contacts(&self, ws: &FitWorkspace) -> Vec<ContactPatch> {
        let surface = self.hand.points().surface();
        let tree = &self.scene.object;
        let normals = tree.normals().unwrap_or_default();
        let d = self.settings.contact_distance;
        (0..self.hand.hand().fingers().len())
            .map(|f| {
                let mut idx = Vec::new();
                for i in (0..surface.len()).filter(|&i| surface.fingers()[i] == Some(f)) {
                    tree.for_each_within(&ws.posed.points[i], d, |j| idx.push(j));
                }
                idx.sort_unstable();
                idx.dedup();
                ContactPatch {
                    finger: f,
                    points: idx.iter().map(|&j| tree.points()[j].coords.into()).collect(),
                    normals: idx
                        .iter()
                        .map(|&j| normals.get(j).copied().unwrap_or_default().into())
                        .collect(),
                }
            })
            .collect()
    }
}
