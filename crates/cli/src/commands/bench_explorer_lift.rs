//! The lift tests of `dexplan bench explorer` (thesis ch. 3 with the verification of
//! ch. 2-6): do the grasps each method chooses in heavy clutter hold?
//!
//! Chosen grasps: each method's first `--lift-top` valid grasps of its whole run in the
//! order `dexplan plan` lists them (fitting error). The grasped object is read off the
//! camera's ground-truth labels: every contact point of a finger takes the label of the
//! nearest camera point on an object, a finger the majority of its points' labels, and the
//! grasp the object all fingers agree on. A grasp whose fingers lie on different objects
//! (a pinch across two neighbours) cannot pick either and counts as a failed lift
//! (`split`). The object is lift-tested as `dexplan bench grasp` does it
//! ([`dexplan_sim::lift_test`]: floating, pre-grasp backed off until the approach is clear
//! of the object, position closing, soft pads, lift 10 cm, hold 2 s), alone at its settled
//! pose in the bin, with the bin scene's mass (500 kg/m^3 times its volume, as `bench
//! grasp`, within 5-500 g; [`dexplan_sim::solver_budget`] sets the substeps from the grip
//! force and that weight).
//!
//! Why alone: the ideal protocol lifts the object out of the bin with its neighbours and
//! the bin present (the point of ch. 3 is clutter), but [`dexplan_sim::lift_test`]
//! simulates one object and an optional table, and a lift test among many bodies would
//! copy its controller, pad friction and moving-frame machinery. What the neighbours do to
//! a grasp is partly covered: ISF rejects grasps whose hand penetrates any camera point
//! (other objects, bin, ground), and the pre-grasp's approach is cleared of the object; a
//! neighbour in the approach path or dragged along by the lift is not simulated.

use dexplan_geometry::KdTree;
use dexplan_geometry::robot::{HandConfig, HandModel};
use dexplan_grasp::Grasp;
use dexplan_grasp::explorer::ExplorerScene;
use dexplan_sim::bin_scene::default_objects;
use dexplan_sim::{
    BinObject, BinScene, LiftObject, LiftOutcome, LiftReport, LiftSettings, SceneLabel, lift_test,
};
use nalgebra::Isometry3;
use rayon::prelude::*;
use serde_json::{Value, json};

use super::super::lift::{lift_protocol, lift_settings};
use crate::commands::explorer::bin_clutter_scene;
use crate::commands::verify::sim_error;
use crate::progress::Progress;

/// Mass range of the lifted objects (kg), as in `dexplan bench grasp`.
const MASS_RANGE: [f64; 2] = [0.005, 0.5];

/// What the lift tests need of a held-out bin scene.
pub(super) struct LiftScene {
    /// Camera points on objects.
    labelled: KdTree,
    /// Object index of each of them.
    labels: Vec<usize>,
    /// Per object: kind, settled `world_from_object`, mass (kg).
    objects: Vec<(usize, Isometry3<f64>, f64)>,
}

impl LiftScene {
    fn new(scene: &BinScene) -> anyhow::Result<Self> {
        let (mut points, mut labels) = (Vec::new(), Vec::new());
        for (p, l) in scene.cloud.points().iter().zip(&scene.labels) {
            if let SceneLabel::Object(i) = l {
                points.push(*p);
                labels.push(*i);
            }
        }
        let labelled = KdTree::new(&points)?;
        let objects = scene
            .objects
            .iter()
            .map(|o| {
                let mass = scene.world.object_mass(o.id).unwrap_or(MASS_RANGE[0]);
                (o.kind, o.pose, mass.clamp(MASS_RANGE[0], MASS_RANGE[1]))
            })
            .collect();
        Ok(Self { labelled, labels, objects })
    }

    /// The object every finger of `g` touches (see the module docs); `None` when they disagree.
    fn target(&self, g: &Grasp) -> Option<usize> {
        let mut agreed = None;
        for patch in g.contacts.iter().filter(|c| !c.points.is_empty()) {
            let mut votes: Vec<(usize, usize)> = Vec::new();
            for p in &patch.points {
                let (i, _) = self.labelled.nearest(&nalgebra::Point3::from(*p));
                let l = self.labels[i];
                match votes.iter_mut().find(|v| v.0 == l) {
                    Some(v) => v.1 += 1,
                    None => votes.push((l, 1)),
                }
            }
            // Majority, ties to the lower object index (deterministic).
            let finger = votes.iter().max_by(|a, b| a.1.cmp(&b.1).then(b.0.cmp(&a.0)))?.0;
            if agreed.is_some_and(|o| o != finger) {
                return None;
            }
            agreed = Some(finger);
        }
        agreed
    }
}

/// Held-out scenes `seeds` with what their lift tests need, built in parallel (seed order).
pub(super) fn held_out_scenes(
    seeds: &[u64],
    progress: &Progress,
) -> anyhow::Result<Vec<(ExplorerScene, LiftScene)>> {
    seeds
        .par_iter()
        .map(|&s| {
            let (e, b) = bin_clutter_scene(s)?;
            let l = LiftScene::new(&b)?;
            progress.inc(1);
            Ok((e, l))
        })
        .collect()
}

/// The outcome of one chosen grasp.
#[derive(Debug, Clone)]
pub(super) struct GraspLift {
    /// Object index in the scene (`None`: the fingers touch different objects).
    object: Option<usize>,
    /// Its kind's name.
    kind: Option<String>,
    /// `held`, `slipped`, `dropped` or `split`.
    outcome: &'static str,
    fitting_error: f64,
    /// Angle between the first two fingers' mean contact normals and opposition (deg).
    opposition: Option<f64>,
    mass: Option<f64>,
    /// The simulator's report (`None` for `split`).
    report: Option<LiftReport>,
}

impl GraspLift {
    pub(super) fn held(&self) -> bool {
        self.outcome == "held"
    }

    fn json(&self) -> Value {
        json!({
            "object": self.object,
            "kind": self.kind,
            "outcome": self.outcome,
            "fitting_error_mm": self.fitting_error * 1e3,
            "opposition_deg": self.opposition,
            "mass_kg": self.mass,
            "rise_m": self.report.as_ref().map(|r| r.object_rise),
            "slip_m": self.report.as_ref().map(|r| r.slip_distance),
            "links_in_contact": self.report.as_ref().map(|r| r.links_in_contact),
            "peak_total_force_n": self.report.as_ref().map(|r| r.peak_total_force),
            "substeps": self.report.as_ref().map(|r| r.substeps),
            "approach": self.report.as_ref().map(|r| &r.approach),
        })
    }
}

/// The angle (deg) between the mean outward contact normal of the first finger and the
/// reverse of the second's: 0 for an antipodal pinch, 90 across an edge.
fn opposition(g: &Grasp) -> Option<f64> {
    let mean = |i: usize| -> Option<nalgebra::Vector3<f64>> {
        let n = &g.contacts.get(i)?.normals;
        let s = n.iter().fold(nalgebra::Vector3::zeros(), |a, v| a + nalgebra::Vector3::from(*v));
        (s.norm() > 0.0).then(|| s.normalize())
    };
    let (a, b) = (mean(0)?, mean(1)?);
    Some((-a.dot(&b)).clamp(-1.0, 1.0).acos().to_degrees())
}

/// The lift protocol of the bench.
pub(super) fn settings() -> LiftSettings {
    lift_settings("position", "soft")
}

/// The protocol as recorded in the JSON report.
pub(super) fn protocol(top: usize) -> Value {
    let lift = settings();
    let mut p = lift_protocol(&lift, "position", "soft");
    p["object_mass_kg"] =
        json!(format!("bin scene density (500 kg/m^3) x volume, {}-{} kg", MASS_RANGE[0], MASS_RANGE[1]));
    p["chosen"] = json!(format!(
        "best {top} valid grasps of each method's run in dexplan plan's order (physical ranking, each grasp \
         about the object it holds)"
    ));
    p["object"] = json!(
        "the object all fingers' contacts lie on (camera labels), alone at its settled pose; fingers on \
         different objects count as a failed lift (split)"
    );
    p
}

/// One lift job: scene, method, grasp.
pub(super) struct Job<'a> {
    pub scene: usize,
    pub method: usize,
    pub grasp: &'a Grasp,
}

/// Lift-tests `jobs` in parallel (the results do not depend on the thread count).
pub(super) fn lift_all(
    hand: &HandModel,
    scenes: &[(ExplorerScene, LiftScene)],
    jobs: &[Job<'_>],
    progress: &Progress,
) -> anyhow::Result<Vec<GraspLift>> {
    let kinds: Vec<BinObject> = default_objects().map_err(|e| sim_error("bin objects", e))?;
    let base = settings();
    jobs.par_iter()
        .map(|j| {
            let scene = &scenes[j.scene].1;
            let g = j.grasp;
            let out = match scene.target(g) {
                None => Ok(GraspLift {
                    object: None,
                    kind: None,
                    outcome: "split",
                    fitting_error: g.fitting_error,
                    opposition: opposition(g),
                    mass: None,
                    report: None,
                }),
                Some(i) => {
                    let (kind, pose, mass) = scene.objects[i];
                    let k = &kinds[kind];
                    let object = LiftObject { name: format!("{}_{i}", k.name), shape: k.shape.clone(), pose };
                    let lift = LiftSettings { object_mass: mass, ..base.clone() };
                    let config: &HandConfig = &g.config;
                    lift_test(hand, config, &object, &lift, None).map_err(|e| sim_error("lift test", e)).map(
                        |r| GraspLift {
                            object: Some(i),
                            kind: Some(k.name.clone()),
                            outcome: match r.outcome {
                                LiftOutcome::Held => "held",
                                LiftOutcome::Slipped => "slipped",
                                LiftOutcome::Dropped => "dropped",
                            },
                            fitting_error: g.fitting_error,
                            opposition: opposition(g),
                            mass: Some(mass),
                            report: Some(r),
                        },
                    )
                }
            };
            progress.inc(1);
            out
        })
        .collect()
}

/// The lift results of one method on one scene, in chosen order.
pub(super) fn scene_json(lifts: &[&GraspLift]) -> Value {
    json!({
        "lift_tested": lifts.len(),
        "held": lifts.iter().filter(|l| l.held()).count(),
        "top1_held": lifts.first().map(|l| l.held()),
        "grasps": lifts.iter().map(|l| l.json()).collect::<Vec<_>>(),
    })
}

/// Per-method lift summary over scenes (`per_scene[s]` = that scene's lifts in chosen order).
pub(super) struct LiftSummary {
    pub tested: usize,
    pub held: usize,
    pub split: usize,
    /// Scenes with at least one chosen grasp.
    pub scenes: usize,
    /// Of those, scenes whose first chosen grasp held.
    pub top1: usize,
    /// Scenes with at least one held grasp.
    pub any_held: usize,
    /// All scenes (a scene without a chosen grasp is a failed pick).
    pub all: usize,
}

impl LiftSummary {
    pub(super) fn new(per_scene: &[Vec<&GraspLift>]) -> Self {
        let all = per_scene.iter().flatten();
        Self {
            tested: per_scene.iter().map(Vec::len).sum(),
            held: all.clone().filter(|l| l.held()).count(),
            split: all.filter(|l| l.outcome == "split").count(),
            scenes: per_scene.iter().filter(|s| !s.is_empty()).count(),
            top1: per_scene.iter().filter(|s| s.first().is_some_and(|l| l.held())).count(),
            any_held: per_scene.iter().filter(|s| s.iter().any(|l| l.held())).count(),
            all: per_scene.len(),
        }
    }

    pub(super) fn held_fraction(&self) -> Option<f64> {
        (self.tested > 0).then(|| self.held as f64 / self.tested as f64)
    }

    pub(super) fn top1_fraction(&self) -> Option<f64> {
        (self.scenes > 0).then(|| self.top1 as f64 / self.scenes as f64)
    }

    pub(super) fn json(&self) -> Value {
        json!({
            "lift_tested": self.tested,
            "held": self.held,
            "held_fraction": self.held_fraction(),
            "split": self.split,
            "scenes_lift_tested": self.scenes,
            "top1_held": self.top1,
            "top1_held_fraction": self.top1_fraction(),
            "top1_held_of_all_scenes": (self.all > 0).then(|| self.top1 as f64 / self.all as f64),
            "scenes_with_a_held_grasp": self.any_held,
        })
    }
}
