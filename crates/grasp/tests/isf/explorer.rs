//! The learned explorer (thesis ch. 3) and ISF's hooks for it: arm priors, samples at a
//! given centre, data generation, training, model files and inference.

use dexplan_geometry::PointCloud;
use dexplan_geometry::robot::HandModel;
use dexplan_geometry::shapes::{BoxParams, CylinderParams, ShapeSpec};
use dexplan_grasp::explorer::proposals::propose;
use dexplan_grasp::explorer::{
    Dataset, ExplorerModel, ExplorerScene, ExplorerSettings, TrainSettings, generate, train,
};
use dexplan_grasp::isf::IsfSettings;
use dexplan_grasp::{ArmPrior, GraspError, Planner};
use nalgebra::{Isometry3, Point3, Vector3};

fn shape(spec: ShapeSpec, n: usize, seed: u64, at: Vector3<f64>) -> PointCloud {
    let c = spec.mesh().unwrap().sample_surface(n, seed).unwrap();
    let lowest = c.points().iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    c.transformed(&Isometry3::translation(at.x, at.y, at.z - lowest))
}

/// A small clutter scene on a table: two thin objects a 1-3 cm gripper can take (a 2 cm
/// cylinder, a 1.5 cm slab) among two blocks it cannot (6 and 8 cm), shifted by `seed`.
fn clutter(seed: u64) -> ExplorerScene {
    let parts = clutter_parts(seed);
    let object = parts[1..].iter().fold(parts[0].clone(), |a, b| a.concat(b));
    let table: Vec<Point3<f64>> = (0..40)
        .flat_map(|i| {
            (0..40).map(move |j| Point3::new(-0.2 + 0.01 * i as f64, -0.2 + 0.01 * j as f64, -0.001))
        })
        .collect();
    let n = table.len();
    let scene = PointCloud::with_normals(table, vec![Vector3::z(); n]).unwrap();
    ExplorerScene { object, scene: Some(scene), seed }
}

/// The four objects of [`clutter`], thin ones first.
fn clutter_parts(seed: u64) -> [PointCloud; 4] {
    let dx = 0.01 * (seed % 3) as f64;
    [
        shape(
            ShapeSpec::Cylinder(CylinderParams { radius: 0.01, height: 0.07, segments: 32 }),
            900,
            seed,
            Vector3::new(-0.06 + dx, 0.0, 0.0),
        ),
        shape(
            ShapeSpec::Box(BoxParams { x: 0.06, y: 0.015, z: 0.05 }),
            900,
            seed + 1,
            Vector3::new(0.05, 0.05 - dx, 0.0),
        ),
        shape(
            ShapeSpec::Box(BoxParams { x: 0.06, y: 0.06, z: 0.06 }),
            900,
            seed + 2,
            Vector3::new(0.02 + dx, -0.06, 0.0),
        ),
        shape(
            ShapeSpec::Box(BoxParams { x: 0.08, y: 0.08, z: 0.04 }),
            900,
            seed + 3,
            Vector3::new(0.1, -0.03, 0.0),
        ),
    ]
}

fn small() -> ExplorerSettings {
    ExplorerSettings { cells: 4, samples_per_region: 2, min_points: 10, ..Default::default() }
}

#[test]
fn an_arm_prior_sends_the_first_sample_to_its_best_centre_and_sample_at_repeats_it() {
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let s = clutter(1);
    let settings = IsfSettings { samples: 1, clusters: 8, ..Default::default() };
    let mut planner = Planner::new(&hand, &s.object, s.scene.as_ref(), &settings).unwrap();
    for arm in [0, 5] {
        let mut regret = vec![1.0; 8];
        regret[arm] = 0.0;
        planner.set_arm_prior(Some(ArmPrior { regret, trials: vec![1; 8] })).unwrap();
        let planned = planner.plan().unwrap();
        assert_eq!(planned.stats.trials[arm], 2, "{:?}", planned.stats.trials);
        let again = planner.sample_at(0, arm).unwrap();
        assert_eq!(planned.grasps[0].config, again.config);
        assert_eq!(planned.grasps[0].fitting_error, again.fitting_error);
    }
    let bad = ArmPrior { regret: vec![0.0; 3], trials: vec![0; 3] };
    assert!(planner.set_arm_prior(Some(bad)).is_err());
    let nan = ArmPrior { regret: vec![f64::NAN; 8], trials: vec![0; 8] };
    assert!(planner.set_arm_prior(Some(nan)).is_err());
    assert!(planner.sample_at(0, 8).is_err());
}

#[test]
fn data_generation_is_the_same_at_any_thread_count_and_finds_both_labels() {
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let scenes: Vec<ExplorerScene> = (0..3).map(clutter).collect();
    let run = |threads: usize| -> Dataset {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| generate(&hand, &scenes, &IsfSettings::default(), &small(), &|| {})).unwrap()
    };
    let one = run(1);
    assert_eq!(one, run(3));
    let rows = one.rows();
    assert_eq!(one.scene_rows.iter().sum::<usize>(), rows);
    assert!(one.scene_rows.iter().all(|&r| r >= 8), "{:?}", one.scene_rows);
    assert_eq!(one.samples, 2 * rows);
    assert_eq!(one.inputs.len(), rows * one.cols);
    assert!(one.targets.iter().all(|t| (0.0..=1.0).contains(t)));
    let positive = one.targets.iter().filter(|&&t| t > 0.0).count();
    assert!(positive > 0 && positive < rows, "{positive} of {rows} regions gave a grasp");
}

/// A synthetic region data set: the target is 1 exactly when the first patch cell is
/// above the centre (a separable rule the scorer must learn).
fn synthetic(rows: usize, settings: &ExplorerSettings) -> Dataset {
    let cols = dexplan_grasp::explorer::features::feature_count(settings.cells);
    let mut inputs = Vec::with_capacity(rows * cols);
    let mut targets = Vec::with_capacity(rows);
    let mut state = 12345u64;
    for _ in 0..rows {
        for _ in 0..cols {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            inputs.push(((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0);
        }
        targets.push(if inputs[inputs.len() - cols] > 0.0 { 1.0 } else { 0.0 });
    }
    Dataset { inputs, targets, cols, scene_rows: vec![rows], samples: 0 }
}

#[test]
fn training_on_a_separable_problem_reaches_a_low_loss_and_the_file_round_trips_exactly() {
    let settings = small();
    let data = synthetic(400, &settings);
    let t = TrainSettings { epochs: 200, seed: 3, ..Default::default() };
    let (model, report) =
        train(&data, &settings, &t, "parallel-curved", "synthetic", None, |_, _| {}).unwrap();
    assert!(report.final_loss < 0.1, "bce {}", report.final_loss);
    assert!(report.epoch_losses[0] > 3.0 * report.final_loss);
    // The same seed trains the same network, bit for bit.
    let (again, _) = train(&data, &settings, &t, "parallel-curved", "synthetic", None, |_, _| {}).unwrap();
    assert_eq!(model, again);
    let text = model.to_json();
    let back = ExplorerModel::from_json(&text, "m.json").unwrap();
    assert_eq!(back, model);
    assert_eq!(back.to_json(), text);
    let dir = std::env::temp_dir().join(format!("dexplan-explorer-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("model.json");
    model.save(&path).unwrap();
    assert_eq!(ExplorerModel::load(&path).unwrap(), model);
    // Too few rows of the wrong width are an input error.
    let wrong =
        Dataset { cols: 3, inputs: vec![0.0; 6], targets: vec![0.0; 2], scene_rows: vec![2], samples: 0 };
    assert!(train(&wrong, &settings, &t, "h", "s", None, |_, _| {}).is_err());
}

#[test]
fn corrupt_or_wrong_schema_model_text_is_a_parse_error_naming_the_file() {
    let settings = small();
    let t = TrainSettings { epochs: 2, ..Default::default() };
    let (model, _) = train(&synthetic(50, &settings), &settings, &t, "h", "s", None, |_, _| {}).unwrap();
    let text = model.to_json();
    let cases = [
        text[..text.len() / 2].to_string(),
        text.replace("dexplan.explorer/1", "dexplan.explorer/9"),
        text.replace("\"schema\": \"dexplan.explorer/1\",", ""),
        text.replace("\"cells\": 4", "\"cells\": 5"),
        text.replace("dexplan.mlp/1", "dexplan.mlp/2"),
    ];
    for (i, bad) in cases.iter().enumerate() {
        match ExplorerModel::from_json(bad, "bad.json") {
            Err(e @ GraspError::Parse { .. }) => {
                assert!(e.to_string().starts_with("bad.json: "), "{e}");
                assert!(e.is_input_error());
            }
            other => panic!("case {i}: {other:?}"),
        }
    }
}

#[test]
fn the_explorer_starts_inside_the_scene_and_prefers_the_thin_objects() {
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let settings = small();
    let train_scenes: Vec<ExplorerScene> = (0..6).map(clutter).collect();
    let data = generate(&hand, &train_scenes, &IsfSettings::default(), &settings, &|| {}).unwrap();
    let t = TrainSettings { epochs: 300, seed: 1, ..Default::default() };
    let (model, _) = train(&data, &settings, &t, "parallel-curved", "clutter", None, |_, _| {}).unwrap();
    for seed in [10, 11] {
        let s = clutter(seed);
        let e = model
            .explore(&hand, &s.object, s.scene.as_ref(), &IsfSettings { seed, ..Default::default() })
            .unwrap();
        assert_eq!(e.scores.len(), e.planner.centres().len());
        assert_eq!(e.starts.len(), e.scores.len());
        let bounds = s.object.aabb().unwrap();
        for p in &e.starts {
            for k in 0..3 {
                assert!(
                    p[k] >= bounds.min[k] - 1e-12 && p[k] <= bounds.max[k] + 1e-12,
                    "{p:?} outside {bounds:?}"
                );
            }
        }
        assert!(e.scores.iter().all(|p| (0.0..=1.0).contains(p)));
        // The best start is nearest to one of the thin objects.
        let best = e.starts[0];
        let gap = |c: &PointCloud| c.points().iter().map(|p| (p - best).norm()).fold(f64::INFINITY, f64::min);
        let gaps: Vec<f64> = clutter_parts(seed).iter().map(gap).collect();
        assert!(gaps[0].min(gaps[1]) < gaps[2].min(gaps[3]), "best start {best:?}, gaps {gaps:?}");
    }
    // Without confidence the planner is Alg. 3's: same grasps as plain ISF over the proposals.
    let unsure = ExplorerModel { settings: ExplorerSettings { confidence: 1.0, ..settings }, ..model };
    let s = clutter(10);
    let isf = IsfSettings { samples: 10, seed: 10, ..Default::default() };
    let e = unsure.explore(&hand, &s.object, s.scene.as_ref(), &isf).unwrap();
    assert!(e.fallback);
    let plain = propose(&hand, &s.object, s.scene.as_ref(), &isf, &unsure.settings).unwrap().planner;
    assert_eq!(plain.centres(), e.planner.centres());
    let (a, b) = (e.planner.plan().unwrap(), plain.plan().unwrap());
    assert!(a.grasps == b.grasps, "the fallback planner differs from plain guided sampling");
}

#[test]
fn the_holds_label_keeps_the_valid_samples_that_can_hold_and_drops_edge_pinches() {
    // The 6 and 8 cm blocks are wider than the 1-3 cm jaws everywhere: their valid samples pinch
    // an edge (pads on perpendicular faces) and have no force closure, so they count as
    // successes under the `valid` label only. The thin cylinder and slab hold.
    use dexplan_grasp::explorer::RegionLabel;
    use dexplan_grasp::explorer::data::label_regions;
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let isf = IsfSettings::default();
    let (mut valid_total, mut holds_total, mut dropped) = (0.0, 0.0, 0);
    for seed in 0..3 {
        let s = clutter(seed);
        let p = propose(&hand, &s.object, s.scene.as_ref(), &IsfSettings { seed, ..isf }, &small()).unwrap();
        let valid = label_regions(&p.planner, &s.object, 2, RegionLabel::Valid).unwrap();
        let holds = label_regions(&p.planner, &s.object, 2, RegionLabel::Holds).unwrap();
        assert_eq!(valid.len(), holds.len());
        for (v, h) in valid.iter().zip(&holds) {
            assert!(h <= v, "a holding sample is a valid one: {h} > {v}");
            dropped += usize::from(h < v);
        }
        valid_total += valid.iter().sum::<f64>();
        holds_total += holds.iter().sum::<f64>();
    }
    assert!(holds_total > 0.0, "no region holds (valid {valid_total})");
    assert!(dropped >= 1 && holds_total < valid_total, "valid {valid_total}, holds {holds_total}");
    // Model files written before the label existed were trained on valid samples (the default).
    let old = r#"{"region_size":1.0,"min_points":20,"cells":8,"samples_per_region":2,"confidence":0.02,"prior_trials":1}"#;
    let settings: ExplorerSettings = serde_json::from_str(old).unwrap();
    assert_eq!(settings.label, RegionLabel::Valid);
    assert_eq!(ExplorerSettings::default().label, RegionLabel::Valid);
}
