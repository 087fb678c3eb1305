//! Reads grasps as JSON on stdin, writes their Ferrari-Canny epsilon as JSON on
//! stdout (used by `bench/quality_vs_scipy.py`).
//!
//! Input: `{"cone_edges": 8, "torque_scale": 0.05, "norm": "l1", "grasps": [{"mu": 0.5,
//! "contacts": [{"p": [x,y,z], "n": [x,y,z], "t": [x,y,z]}, ...]}, ...]}`; `norm` is "l1" (default) or
//! "linf" (the L-infinity epsilon).
//! Output: `{"epsilon": [...], "seconds": <time spent in the metric>}`.
use std::io::Read;
use std::time::Instant;

use dexplan_grasp::quality::{Contact, WrenchSettings, ferrari_canny_epsilon, ferrari_canny_epsilon_inf};
use nalgebra::{Point3, Vector3};
use serde::Deserialize;

#[derive(Deserialize)]
struct In {
    cone_edges: usize,
    torque_scale: f64,
    #[serde(default)]
    norm: Option<String>,
    grasps: Vec<Grasp>,
}
#[derive(Deserialize)]
struct Grasp {
    mu: f64,
    contacts: Vec<C>,
}
#[derive(Deserialize)]
struct C {
    p: [f64; 3],
    n: [f64; 3],
    t: [f64; 3],
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut text = String::new();
    std::io::stdin().read_to_string(&mut text)?;
    let input: In = serde_json::from_str(&text)?;
    let settings = WrenchSettings {
        cone_edges: input.cone_edges,
        torque_scale: input.torque_scale,
        ..Default::default()
    };
    let grasps: Vec<Vec<Contact>> = input
        .grasps
        .iter()
        .map(|g| {
            g.contacts
                .iter()
                .map(|c| {
                    Contact::with_friction(Point3::from(c.p), Vector3::from(c.n), g.mu)
                        .map(|k| k.with_tangent(Vector3::from(c.t)))
                })
                .collect::<Result<Vec<_>, _>>()
        })
        .collect::<Result<_, _>>()?;
    let metric = match input.norm.as_deref().unwrap_or("l1") {
        "l1" => ferrari_canny_epsilon,
        "linf" => ferrari_canny_epsilon_inf,
        other => return Err(format!("norm must be \"l1\" or \"linf\", got {other:?}").into()),
    };
    let start = Instant::now();
    let eps = grasps.iter().map(|g| metric(g, &settings)).collect::<Result<Vec<f64>, _>>()?;
    let seconds = start.elapsed().as_secs_f64();
    println!("{}", serde_json::json!({ "epsilon": eps, "seconds": seconds }));
    Ok(())
}
