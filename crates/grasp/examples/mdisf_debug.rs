use dexplan_geometry::robot::HandModel;
use dexplan_geometry::shapes::benchmark_objects;
use dexplan_grasp::mdisf::{MdisfPlanner, MdisfSettings, GraspMode};
use dexplan_grasp::precision::Ground;
use nalgebra::{Isometry3, Point3, Vector3};

fn env(k: &str, d: f64) -> f64 { std::env::var(k).ok().and_then(|v| v.parse().ok()).unwrap_or(d) }

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let hand = HandModel::load(args.get(1).map(|s| s.as_str()).unwrap_or("barrett-bh8-282")).unwrap();
    let mode = if args.get(2).map(|s| s.as_str()) == Some("precision") { GraspMode::Precision } else { GraspMode::Power };
    let d = MdisfSettings::default();
    let s = MdisfSettings { mode,
        outlier_fraction: env("OUT", d.outlier_fraction), open_fraction: env("OPEN", d.open_fraction),
        w0: env("W0", d.w0), w_growth: env("WG", d.w_growth), alpha: env("ALPHA", d.alpha),
        max_translation_fraction: env("MT", d.max_translation_fraction),
        ..Default::default() };
    let (mut free, mut valid, mut t, mut depth_sum) = (0, 0, 0.0, 0.0);
    for (name, spec) in benchmark_objects().into_iter().take(10) {
        let cloud = spec.mesh().unwrap().sample_surface(2000, 1).unwrap();
        let lowest = cloud.points().iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
        let cloud = cloud.transformed(&Isometry3::translation(0.0, 0.0, -lowest));
        let ground = Ground { point: Point3::origin(), normal: Vector3::z_axis() };
        let t0 = std::time::Instant::now();
        let p = MdisfPlanner::new(&hand, &cloud, None, Some(ground), &s).unwrap();
        let plan = p.plan_with_runs().unwrap();
        t += t0.elapsed().as_secs_f64();
        let f = plan.result.grasps.iter().filter(|g| !g.collision).count();
        let v = plan.result.grasps.iter().filter(|g| g.is_valid()).count();
        let mut posed = p.hand().points().buffers();
        let mut depths = Vec::new();
        for g in &plan.result.grasps { p.hand().points().pose(&g.config, &mut posed).unwrap(); 
            let gp = posed.points.iter().map(|q| q.z).fold(f64::INFINITY, f64::min);
            let gc = posed.boxes.iter().flat_map(|b| b.corners()).map(|q| q.z).fold(f64::INFINITY, f64::min);
            let mut ob: f64 = 0.0; let mut which = 0;
            for (k, b) in posed.boxes.iter().enumerate() { for q in p.scene().object.points() { let d = -b.signed_distance(q); if d > ob { ob = d; which = k; } } }
            if std::env::var("V").is_ok() { print!("({:.0} pts {:.0} corners {:.0} obj box{} ) ", -gp*1e3, -gc*1e3, ob*1e3, which); }
            depths.push((p.scene().penetration(&posed)*1e3).round()); }
        depth_sum += depths.iter().sum::<f64>();
        let calls: usize = plan.runs.iter().map(|r| r.ipfo_calls).sum();
        println!("{name:<14} free {f} valid {v} calls {calls} depths {:?} fit {:.1}mm", depths, plan.result.stats.mean_error_after*1e3);
        free += f; valid += v;
    }
    println!("TOTAL free {free} valid {valid} time {:.0} ms  ms/free {:.1} mean depth {:.1}", t*1e3, t*1e3/free.max(1) as f64, depth_sum/100.0);
}
