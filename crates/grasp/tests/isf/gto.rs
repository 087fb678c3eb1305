//! Grasp trajectory optimisation (thesis ch. 6, eq. 6.14-6.17): trajectories start at the
//! pre-grasp and end at the grasp, respect the step bounds and joint limits, are collision-free
//! by an independent brute-force check against every cloud point and the ground, fix naive
//! finger closing where it collides, and are deterministic at any thread count.

use dexplan_geometry::PointCloud;
use dexplan_geometry::robot::{HandConfig, HandModel, HandSurface, SampleCount, SurfaceOptions};
use dexplan_geometry::shapes::{BoxParams, ShapeSpec};
use dexplan_grasp::gto::{GtoSettings, Trajectory, TrajectoryFile, TrajectoryOptimizer};
use dexplan_grasp::precision::{Ground, PrecisionPlanner, PrecisionSettings};
use nalgebra::{Isometry3, Point3, Unit, Vector3};

fn ground() -> Ground {
    Ground { point: Point3::origin(), normal: Unit::new_normalize(Vector3::z()) }
}

fn on_ground(cloud: PointCloud) -> PointCloud {
    let lowest = cloud.points().iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    cloud.transformed(&Isometry3::translation(0.0, 0.0, -lowest))
}

fn box_cloud(x: f64, y: f64, z: f64, n: usize) -> PointCloud {
    on_ground(ShapeSpec::Box(BoxParams { x, y, z }).mesh().unwrap().sample_surface(n, 3).unwrap())
}

/// Collision-free precision grasps of `hand` on `cloud` (ground at z = 0).
fn grasps(hand: &HandModel, cloud: &PointCloud, samples: usize) -> Vec<HandConfig> {
    let s = PrecisionSettings { samples, seed: 1, ..Default::default() };
    let planner = PrecisionPlanner::new(hand, cloud, None, Some(ground()), &s).unwrap();
    let planned = planner.plan().unwrap();
    planned.grasps.iter().filter(|g| !g.collision).map(|g| g.config.clone()).collect()
}

/// Independent check: the deepest penetration of any cloud point into any link box, or of any
/// box corner below the ground z = 0, over the waypoints before the grasp (brute force over all
/// points, box geometry from the hand surface; not the optimiser's rows or its k-d tree).
fn brute_penetration(hand: &HandModel, cloud: &PointCloud, t: &Trajectory) -> f64 {
    let surface =
        HandSurface::sample(hand, &SurfaceOptions { count: SampleCount::Total(10), ..Default::default() })
            .unwrap();
    let mut poses = vec![Isometry3::identity(); hand.robot().num_links()];
    let mut worst: f64 = 0.0;
    for (palm, q) in t.palm.iter().zip(&t.q).take(t.palm.len() - 1) {
        hand.link_poses(&HandConfig { palm: *palm, q: q.clone() }, &mut poses).unwrap();
        for lb in surface.boxes() {
            let world_from_box = poses[lb.link] * lb.in_link.pose;
            let h = lb.in_link.half_extents;
            for p in cloud.points() {
                let l = world_from_box.inverse_transform_point(p);
                let depth = (h.x - l.x.abs()).min(h.y - l.y.abs()).min(h.z - l.z.abs());
                worst = worst.max(depth);
            }
            for sx in [-1.0, 1.0] {
                for sy in [-1.0, 1.0] {
                    for sz in [-1.0, 1.0] {
                        let c = world_from_box * Point3::new(sx * h.x, sy * h.y, sz * h.z);
                        worst = worst.max(-c.z);
                    }
                }
            }
        }
    }
    worst
}

fn check_shape(opt: &TrajectoryOptimizer, grasp: &HandConfig, t: &Trajectory) {
    let s = opt.settings();
    let hand = opt.hand();
    assert_eq!((t.palm.len(), t.q.len()), (s.samples, s.samples));
    // Ends at the grasp.
    assert_eq!(t.palm[s.samples - 1], grasp.palm);
    assert!((&t.q[s.samples - 1] - &grasp.q).amax() < 1e-12);
    // Starts at the pre-grasp: lifted along the approach axis by `lift`, fingers at the naive start.
    let a = grasp.palm.rotation * hand.approach_axis().into_inner();
    let back = grasp.palm.translation.vector - t.palm[0].translation.vector;
    let up = opt.scene().ground.map_or(Vector3::z(), |g| g.normal.into_inner());
    assert!((back - a * t.lift + up * t.rise).norm() < 1e-9, "pre-grasp not lifted along the approach axis");
    assert!(t.lift > 0.05, "lift {}", t.lift);
    assert_eq!(t.q[0], t.naive_q[0]);
    // Step bounds and limits.
    let (lo, hi) = hand.robot().dof_limits();
    for w in t.q.windows(2) {
        for (d, bound) in opt.step_bounds().iter().enumerate() {
            assert!((w[1][d] - w[0][d]).abs() <= bound + 1e-6, "step bound of DOF {d}");
        }
    }
    for q in &t.q {
        for (d, v) in q.iter().enumerate() {
            assert!(*v >= lo[d] - 1e-9 && *v <= hi[d] + 1e-9);
        }
    }
}

#[test]
fn barrett_trajectories_reach_the_grasp_collision_free_by_an_independent_check() {
    let hand = HandModel::builtin("barrett-bh8-282").unwrap();
    let cloud = box_cloud(0.05, 0.06, 0.12, 2000);
    let configs = grasps(&hand, &cloud, 8);
    assert!(configs.len() >= 3, "{} grasps", configs.len());
    let opt = TrajectoryOptimizer::new(&hand, &cloud, None, Some(ground()), &GtoSettings::default()).unwrap();
    let mut free = 0;
    for g in &configs {
        let t = opt.plan(g).unwrap();
        check_shape(&opt, g, &t);
        let brute = brute_penetration(&hand, &cloud, &t);
        eprintln!(
            "naive {:.4} (free {}), gto {:.4} (free {}), brute {brute:.4}, {} iterations, lift {:.3}, {:.1} ms {:?}",
            t.naive_max_penetration(),
            t.naive_collision_free,
            t.max_penetration(),
            t.collision_free,
            t.iterations,
            t.lift,
            t.seconds * 1e3,
            t.times
        );
        assert_eq!(t.collision_free, brute <= opt.settings().collision_tolerance + 1e-9, "brute {brute}");
        free += usize::from(t.collision_free);
    }
    assert!(free * 5 >= configs.len() * 4, "{free} of {} collision-free", configs.len());
}

/// Fig. 6.10 (the kettle): grasps on the mug, whose handle the fingers pass on the way, where
/// closing the fingers naively along the palm path collides and GTO's trajectory does not, both
/// judged by the independent check.
#[test]
fn gto_avoids_collisions_of_naive_finger_closing_on_the_mug() {
    let hand = HandModel::builtin("barrett-bh8-282").unwrap();
    let specs = dexplan_geometry::shapes::benchmark_objects();
    let mug = &specs.iter().find(|(n, _)| n == "mug").unwrap().1;
    let cloud = on_ground(mug.mesh().unwrap().sample_surface(2000, 1).unwrap());
    let configs = grasps(&hand, &cloud, 10);
    let opt = TrajectoryOptimizer::new(&hand, &cloud, None, Some(ground()), &GtoSettings::default()).unwrap();
    let mut fixed = 0;
    for g in &configs {
        let t = opt.plan(g).unwrap();
        check_shape(&opt, g, &t);
        let naive = Trajectory { q: t.naive_q.clone(), ..t.clone() };
        let (brute, brute_naive) =
            (brute_penetration(&hand, &cloud, &t), brute_penetration(&hand, &cloud, &naive));
        let tol = opt.settings().collision_tolerance + 1e-9;
        assert_eq!((t.collision_free, t.naive_collision_free), (brute <= tol, brute_naive <= tol));
        if brute_naive > tol && brute <= tol {
            fixed += 1;
        }
    }
    assert!(fixed >= 1, "no grasp where GTO fixes naive closing among {}", configs.len());
}

#[test]
fn trajectories_are_deterministic_at_any_thread_count_and_round_trip_through_json() {
    let hand = HandModel::builtin("barrett-8dof").unwrap();
    let cloud = box_cloud(0.05, 0.05, 0.1, 1500);
    let configs = grasps(&hand, &cloud, 4);
    assert!(!configs.is_empty());
    let opt = TrajectoryOptimizer::new(&hand, &cloud, None, Some(ground()), &GtoSettings::default()).unwrap();
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| opt.plan_all(&configs)).into_iter().map(|r| r.unwrap()).collect::<Vec<_>>()
    };
    let (one, two) = (run(1), run(2));
    for (a, b) in one.iter().zip(&two) {
        assert_eq!((&a.q, &a.palm, a.iterations), (&b.q, &b.palm, b.iterations));
        check_shape(&opt, &configs[0], &one[0]);
    }
    let file = TrajectoryFile {
        hand: hand.name().into(),
        object: "box".into(),
        grasps: "g.json".into(),
        settings: *opt.settings(),
        ground: Some(ground()),
        trajectories: one.iter().cloned().enumerate().collect(),
    };
    let text = file.to_json();
    let back = TrajectoryFile::from_json(&text, "t.json").unwrap();
    assert_eq!(back.to_json(), text);
    assert_eq!(back.trajectories[0].1.q, one[0].q);
    let bad =
        text.replacen("\"schema\": \"dexplan.trajectory/1\"", "\"schema\": \"dexplan.trajectory/9\"", 1);
    assert!(TrajectoryFile::from_json(&bad, "t.json").unwrap_err().to_string().contains("schema"));
}

#[test]
fn grippers_get_trajectories_and_malformed_grasps_are_refused() {
    let hand = HandModel::builtin("parallel-jaw").unwrap();
    let cloud = box_cloud(0.02, 0.03, 0.06, 1500);
    let s = dexplan_grasp::isf::IsfSettings { samples: 10, seed: 1, ..Default::default() };
    let planned = dexplan_grasp::Planner::new(&hand, &cloud, None, &s).unwrap().plan().unwrap();
    let configs: Vec<HandConfig> =
        planned.grasps.iter().filter(|g| g.is_valid()).map(|g| g.config.clone()).collect();
    assert!(!configs.is_empty());
    let opt = TrajectoryOptimizer::new(&hand, &cloud, None, Some(ground()), &GtoSettings::default()).unwrap();
    let mut free = 0;
    for g in &configs {
        let t = opt.plan(g).unwrap();
        check_shape(&opt, g, &t);
        let brute = brute_penetration(&hand, &cloud, &t);
        assert_eq!(t.collision_free, brute <= opt.settings().collision_tolerance + 1e-9);
        free += usize::from(t.collision_free);
    }
    assert!(free >= 1, "{free} of {}", configs.len());
    // Prismatic bounds: the angular ones times the finger length (centimetres, not 0.4 m).
    assert!(opt.step_bounds().iter().all(|&b| b > 0.001 && b < 0.1), "{:?}", opt.step_bounds());
    let mut bad = configs[0].clone();
    bad.q = nalgebra::DVector::from_vec(vec![0.0; hand.num_dofs() + 1]);
    assert!(opt.plan(&bad).unwrap_err().to_string().contains("DOFs"));
    let mut nan = configs[0].clone();
    nan.palm.translation.vector.x = f64::NAN;
    assert!(opt.plan(&nan).unwrap_err().to_string().contains("not finite"));
}
