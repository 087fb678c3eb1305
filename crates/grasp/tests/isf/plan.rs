//! Guided sampling (Alg. 3): determinism across thread counts, ranking, JSON.

use dexplan_geometry::PointCloud;
use dexplan_geometry::robot::HandModel;
use dexplan_geometry::shapes::{CylinderParams, ShapeSpec};
use dexplan_grasp::isf::IsfSettings;
use dexplan_grasp::{GraspFile, Planner};

fn cylinder(r: f64, h: f64, n: usize) -> PointCloud {
    ShapeSpec::Cylinder(CylinderParams { radius: r, height: h, segments: 48 })
        .mesh()
        .unwrap()
        .sample_surface(n, 5)
        .unwrap()
}

fn plan_json(threads: usize, settings: &IsfSettings, cloud: &PointCloud) -> String {
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let planner = Planner::new(&hand, cloud, None, settings).unwrap();
    let res = pool.install(|| planner.plan()).unwrap();
    GraspFile {
        hand: "parallel-curved".into(),
        object: "cyl".into(),
        settings: *settings,
        grasps: res.grasps,
    }
    .to_json()
}

#[test]
fn same_seed_same_json_at_1_and_2_threads() {
    let cloud = cylinder(0.01, 0.05, 1500);
    // Sequential (the default) and parallel rounds.
    for batch_size in [1, 4] {
        let settings = IsfSettings { samples: 12, batch_size, ..Default::default() };
        let a = plan_json(1, &settings, &cloud);
        let b = plan_json(2, &settings, &cloud);
        assert_eq!(a, b);
        let other = IsfSettings { seed: 2, ..settings };
        assert_ne!(a, plan_json(2, &other, &cloud));
    }
}

#[test]
fn sequential_samples_follow_the_regrets_and_rounds_of_k_do_not() {
    // A 2 cm cylinder, 5 cm long: the k-means centres (on the side, near
    // the caps) differ in how well the jaws fit, so Alg. 3 (one sample per round)
    // samples the arms of least regret more often; rounds of K samples give
    // every arm the same share whatever its regret.
    let cloud = cylinder(0.01, 0.05, 1500);
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let seq = IsfSettings { samples: 30, ..Default::default() };
    assert_eq!(seq.batch_size, 1);
    let res = Planner::new(&hand, &cloud, None, &seq).unwrap().plan().unwrap();
    let trials = &res.stats.trials;
    assert_eq!(trials.iter().sum::<usize>(), 30);
    // Every arm is tried once, then the least regret is exploited.
    assert!(trials.iter().all(|&t| t >= 1), "{trials:?}");
    let (lo, hi) = (trials.iter().min().unwrap(), trials.iter().max().unwrap());
    assert!(hi - lo >= 3, "trials {trials:?}");
    let best = (0..trials.len()).max_by_key(|&k| (trials[k], usize::MAX - k)).unwrap();
    let regrets = &res.stats.regrets;
    assert!(regrets.iter().filter(|&&r| r < regrets[best]).count() <= 2, "{regrets:?} {trials:?}");
    let rounds = IsfSettings { batch_size: 6, ..seq };
    let res = Planner::new(&hand, &cloud, None, &rounds).unwrap().plan().unwrap();
    assert_eq!(res.stats.trials, vec![5; 6]);
}

#[test]
fn plan_finds_collision_free_grasps_of_a_2cm_cylinder_ranked_first() {
    let cloud = cylinder(0.01, 0.06, 2000);
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let settings = IsfSettings { samples: 24, ..Default::default() };
    let planner = Planner::new(&hand, &cloud, None, &settings).unwrap();
    let res = planner.plan().unwrap();
    assert_eq!(res.stats.samples, 24);
    assert_eq!(res.grasps.len(), 24);
    assert_eq!(res.stats.trials.iter().sum::<usize>(), 24);
    let free = res.grasps.iter().filter(|g| g.is_valid()).count();
    assert_eq!(free, res.stats.collision_free);
    assert!(free >= 8, "only {free} of 24 valid");
    // Valid (collision-free, every finger touching) first, then by error.
    let first_bad = res.grasps.iter().position(|g| !g.is_valid()).unwrap_or(res.grasps.len());
    assert!(res.grasps[first_bad..].iter().all(|g| !g.is_valid()));
    assert!(res.grasps[..first_bad].windows(2).all(|w| w[0].fitting_error <= w[1].fitting_error));
    // The best grasp spans the 2 cm diameter with both fingers in contact.
    let best = &res.grasps[0];
    assert!((best.width - 0.02).abs() < 1.5e-3, "width {}", best.width);
    assert!(best.fitting_error < 2e-3);
    assert!(best.contacts.iter().all(|c| !c.points.is_empty()));
    assert!(res.stats.mean_error_after < res.stats.mean_error_before);
    for g in &res.grasps {
        assert!((0.01 - 1e-9..=0.03 + 1e-9).contains(&g.width));
    }
}

#[test]
fn samples_without_a_valid_grasp_feed_back_the_outlier_distance() {
    // A 5 cm cylinder: the gripper opens to 3 cm, so no sample is valid,
    // though many fits touch it with both fingers at a small error (the
    // bounding boxes collide). Every arm's regret is then at least the
    // outlier distance (its mean error, scaled up by collisions) with the `Valid` feedback (the
    // default); with the printed update the small errors of those fits keep some arm below it.
    use dexplan_grasp::isf::RegretFeedback;
    let cloud = cylinder(0.025, 0.08, 2000);
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let settings = IsfSettings { samples: 18, ..Default::default() };
    assert_eq!(settings.regret_feedback, RegretFeedback::Valid);
    let printed = IsfSettings { regret_feedback: RegretFeedback::Thesis, ..settings };
    let res = Planner::new(&hand, &cloud, None, &printed).unwrap().plan().unwrap();
    assert!(
        res.stats.regrets.iter().any(|&r| r < printed.max_correspondence_distance),
        "{:?}",
        res.stats.regrets
    );
    let res = Planner::new(&hand, &cloud, None, &settings).unwrap().plan().unwrap();
    assert_eq!(res.stats.collision_free, 0);
    let touching = res.grasps.iter().filter(|g| g.touches_every_finger()).collect::<Vec<_>>();
    assert!(!touching.is_empty() && touching.iter().all(|g| g.collision));
    assert!(touching.iter().any(|g| g.fitting_error < 0.5 * settings.max_correspondence_distance));
    for (&regret, &trials) in res.stats.regrets.iter().zip(&res.stats.trials) {
        assert!(trials > 0 && regret >= settings.max_correspondence_distance, "{regret} after {trials}");
    }
}

#[test]
fn bad_inputs_are_errors() {
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let no_normals = cylinder(0.01, 0.05, 300).without_normals();
    let e = Planner::new(&hand, &no_normals, None, &IsfSettings::default()).unwrap_err();
    assert!(e.to_string().contains("normals"));
    let barrett = HandModel::builtin("barrett-bh8-282").unwrap();
    let e = Planner::new(&barrett, &cylinder(0.01, 0.05, 300), None, &IsfSettings::default()).unwrap_err();
    assert!(e.to_string().contains("1-DOF"));
    let bad = IsfSettings { levels: 0, ..Default::default() };
    assert!(Planner::new(&hand, &cylinder(0.01, 0.05, 300), None, &bad).is_err());
}

/// Regression: one-sided "grasps" (one finger touching, the other in the air)
/// had a near-zero fitting error and were ranked best.
#[test]
fn one_sided_contacts_never_rank_first() {
    let hand = dexplan_geometry::robot::HandModel::builtin("parallel-curved").unwrap();
    let mesh = dexplan_geometry::shapes::ShapeSpec::from_name_and_params("mug", &[]).unwrap().mesh().unwrap();
    let cloud = mesh.sample_surface(2500, 3).unwrap();
    let settings = dexplan_grasp::isf::IsfSettings { samples: 24, ..Default::default() };
    let result = dexplan_grasp::Planner::new(&hand, &cloud, None, &settings).unwrap().plan().unwrap();
    let valid = result.grasps.iter().take_while(|g| g.is_valid()).count();
    assert_eq!(valid, result.stats.collision_free);
    assert!(result.grasps[valid..].iter().all(|g| !g.is_valid()));
    if let Some(best) = result.grasps.first().filter(|g| g.is_valid()) {
        assert!(best.contacts.iter().all(|c| c.points.len() >= dexplan_grasp::grasp::MIN_FINGER_CONTACTS));
    }
}

/// Regression: a finger counted as touching when its points had correspondences
/// within the 10 mm outlier distance, so a finger hovering millimetres away from
/// the object made a "valid" grasp. Only pairs within `contact_distance` of the
/// object's surface form the contact patches now.
#[test]
fn hovering_fingers_do_not_count_as_contact() {
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let cloud = cylinder(0.01, 0.05, 800);
    let settings = IsfSettings::default();
    let planner = Planner::new(&hand, &cloud, None, &settings).unwrap();
    let mut ws = dexplan_grasp::isf::IsfWorkspace::new(planner.hand());
    let pair = |finger: usize, distance: f64| dexplan_grasp::isf::ContactPair {
        finger,
        point: nalgebra::Point3::new(0.0, 0.0, 0.0),
        normal: nalgebra::Vector3::z(),
        distance,
    };
    // Finger 0 touches with 3 points; finger 1 has 5 pairs 4 mm away (hovering) and 2 touching.
    let mut pairs: Vec<_> = (0..3).map(|_| pair(0, 0.0005)).collect();
    pairs.extend((0..5).map(|_| pair(1, 0.004)));
    pairs.extend((0..2).map(|_| pair(1, 0.001)));
    let far = dexplan_geometry::robot::HandConfig {
        palm: nalgebra::Isometry3::translation(1.0, 0.0, 0.0),
        q: nalgebra::DVector::from_element(1, 0.01),
    };
    let g = planner.grasp_from(&far, 0.001, 1, &pairs, &mut ws).unwrap();
    assert!(!g.collision);
    assert_eq!(g.contacts[0].points.len(), 3);
    assert_eq!(g.contacts[1].points.len(), 2);
    assert!(!g.touches_every_finger() && !g.is_valid());
    let loose = IsfSettings { contact_distance: 0.005, ..settings };
    let planner = Planner::new(&hand, &cloud, None, &loose).unwrap();
    let g = planner.grasp_from(&far, 0.001, 1, &pairs, &mut ws).unwrap();
    assert_eq!(g.contacts[1].points.len(), 7);
    assert!(g.is_valid());
}

#[test]
fn jaws_closed_to_their_limit_do_not_make_a_valid_grasp() {
    // A 4 mm plate between jaws that close to 1 cm: ISF closes the jaws onto it and pins
    // the DOF at its closing limit, where they cannot squeeze. Those grasps are rejected
    // with the reason; a 2 cm block in the same jaws still gets valid grasps.
    use dexplan_geometry::shapes::BoxParams;
    let slab = |z: f64| {
        ShapeSpec::Box(BoxParams { x: 0.04, y: 0.04, z }).mesh().unwrap().sample_surface(2500, 3).unwrap()
    };
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let settings = IsfSettings { samples: 30, ..Default::default() };
    let lo = hand.robot().dofs()[0].lower;
    let pinned = |g: &dexplan_grasp::Grasp| (g.config.q[0] - lo).abs() < 1e-6;

    let thin = Planner::new(&hand, &slab(0.004), None, &settings).unwrap().plan().unwrap();
    let closed: Vec<_> = thin.grasps.iter().filter(|g| g.closed_at_limit).cloned().collect();
    assert!(closed.len() >= 10, "{} of 30 pinned", closed.len());
    assert!(closed.iter().all(|g| pinned(g) && !g.is_valid()));
    assert!(closed.iter().all(|g| g.rejection().unwrap().contains("closed to their limit")));
    assert!(thin.grasps.iter().filter(|g| g.is_valid()).all(|g| !pinned(g)));
    let json =
        GraspFile { hand: "parallel-curved".into(), object: "plate".into(), settings, grasps: thin.grasps }
            .to_json();
    let back = GraspFile::from_json(&json, "plate.json").unwrap();
    assert_eq!(back.grasps.iter().filter(|g| g.closed_at_limit).count(), closed.len());

    let block = Planner::new(&hand, &slab(0.02), None, &settings).unwrap().plan().unwrap();
    assert!(block.stats.collision_free >= 10, "{} valid", block.stats.collision_free);
}
