//! Prints the ISF iteration trace (thesis Fig. 2.5) of a few planned samples:
//! per iteration the pyramid level, fitting error, palm step and DOF.
//!
//! `cargo run --release -p dexplan-grasp --example isf_trace [object] [scale] [sample...]`

use dexplan_geometry::robot::HandModel;
use dexplan_geometry::shapes::benchmark_objects;
use dexplan_grasp::Planner;
use dexplan_grasp::isf::IsfSettings;
use nalgebra::Vector3;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("soup_can", String::as_str);
    let scale: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0.3);
    let samples: Vec<usize> = args.iter().skip(3).filter_map(|s| s.parse().ok()).collect();
    let spec = benchmark_objects().into_iter().find(|(o, _)| o == name).expect("object").1;
    let cloud = spec.mesh().unwrap().scaled(Vector3::repeat(scale)).unwrap().sample_surface(2000, 1).unwrap();
    let hand = HandModel::builtin("parallel-curved").unwrap();
    let planner = Planner::new(&hand, &cloud, None, &IsfSettings::default()).unwrap();
    for index in if samples.is_empty() { vec![0, 1] } else { samples } {
        let trace = planner.trace_sample(index).unwrap();
        println!("sample {index}: {} iterations", trace.steps.len());
        let mut prev = trace.start;
        for s in &trace.steps {
            let step = (s.config.palm.translation.vector - prev.translation.vector).norm();
            let rot = s.config.palm.rotation.angle_to(&prev.rotation);
            prev = s.config.palm;
            println!(
                "  l{} it{:>3} err {:.3} mm pairs {:>3} ipfo {:>2} q {:.2} mm | palm step {:.4} mm {:.4} deg",
                s.level,
                s.iteration,
                s.error * 1e3,
                s.pairs,
                s.ipfo_iterations,
                s.config.q[0] * 1e3,
                step * 1e3,
                rot.to_degrees()
            );
        }
        if let Some(f) = &trace.fit {
            println!("  final error {:.3} mm, q {:.2} mm", f.error * 1e3, f.config.q[0] * 1e3);
        }
    }
}
