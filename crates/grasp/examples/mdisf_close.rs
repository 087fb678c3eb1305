use dexplan_geometry::robot::HandModel;
use dexplan_geometry::shapes::benchmark_objects;
use dexplan_grasp::mdisf::{MdisfPlanner, MdisfSettings};
use dexplan_grasp::mdisf::fit::FitWorkspace;
use dexplan_grasp::precision::Ground;
use nalgebra::{Isometry3, Point3, Vector3};
fn main() {
    let hand = HandModel::load("barrett-bh8-282").unwrap();
    let (_, spec) = benchmark_objects().into_iter().find(|(n, _)| n == "bottle").unwrap();
    let cloud = spec.mesh().unwrap().sample_surface(2000, 1).unwrap();
    let lowest = cloud.points().iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    let cloud = cloud.transformed(&Isometry3::translation(0.0, 0.0, -lowest));
    let p = MdisfPlanner::new(&hand, &cloud, None, Some(Ground { point: Point3::origin(), normal: Vector3::z_axis() }), &MdisfSettings::default()).unwrap();
    let mut ws = FitWorkspace::new(p.hand());
    for i in 0..6u64 {
        let out = p.sample(i, i as usize % 6, &mut ws).unwrap();
        let g = &out.grasp;
        println!("collision {} contacts {:?} q {:?} palm z {:.3} approach {:?}", g.collision, g.contacts.iter().map(|c| c.points.len()).collect::<Vec<_>>(), g.config.q.as_slice().iter().map(|v| (v*100.0).round()/100.0).collect::<Vec<_>>(), g.config.palm.translation.z, (g.config.palm.rotation * Vector3::z()).map(|v| (v*100.0).round()/100.0));
        if let Some(q) = &g.quality { println!("   fc {} eps {:.3}", q.force_closure, q.epsilon); }
    }
    println!("contact distance {}", p.settings().contact_distance);
}
