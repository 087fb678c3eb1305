//! `dexplan quality`: every grasp-quality metric for each grasp of a grasps file.
//!
//! Contacts are extracted as in thesis ch. 6 (Q_gsp): the hand surface posed at
//! each grasp is matched to the object by nearest neighbours within a distance,
//! filtered by normal alignment and reduced to k-means contact centres per link.

use std::path::PathBuf;

use anyhow::Context;
use clap::{Args, ValueEnum};
use dexplan_geometry::process::{NormalOrientation, estimate_normals};
use dexplan_grasp::quality::{
    ContactModel, EvaluatorSettings, GraspEvaluator, GraspMetrics, RobustMetrics, RobustSettings,
};
use rayon::prelude::*;
use serde_json::{Value, json};

use super::common::InputCloud;
use crate::failure::input_error;
use crate::output::{check_writable, print_json};
use crate::progress::Progress;

/// Grasp-quality metrics (epsilon, wrench volume, force closure with linearised and exact friction
/// cones, Q_vol, isotropy, Q_o, Q_gsp) per grasp.
#[derive(Debug, Args)]
pub(crate) struct QualityArgs {
    #[command(flatten)]
    hand: super::hand_args::HandArg,
    /// Object cloud the grasps were planned on (normals estimated when missing).
    #[arg(long)]
    cloud: PathBuf,
    /// Grasps file (`dexplan.grasps/1`, as written by `dexplan plan`).
    #[arg(long)]
    grasps: PathBuf,
    /// Contact model.
    #[arg(long, value_enum, default_value = "soft")]
    model: ModelArg,
    /// Coulomb friction coefficient.
    #[arg(long, default_value_t = 0.5)]
    mu: f64,
    /// Torsional friction (m) of the soft-finger model.
    #[arg(long, default_value_t = 0.005)]
    torsional_mu: f64,
    /// Friction-cone edges of the linearisation.
    #[arg(long, default_value_t = 8)]
    cone_edges: usize,
    /// Maximum hand-object distance (m) of a contact.
    #[arg(long, default_value_t = 0.005)]
    contact_distance: f64,
    /// Write the metrics as JSON (`dexplan.quality/1`) to this file.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Overwrite --out.
    #[arg(long)]
    force: bool,
    /// Print JSON to stdout instead of a table.
    #[arg(long)]
    json: bool,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Robust quality (thesis ch. 6): also average epsilon and Q_gsp over this many configurations
    /// perturbed around each grasp (thesis N_t = 9; 0 = off).
    #[arg(long, default_value_t = 0, value_name = "N_T")]
    robust: usize,
    /// Seed of the robust-quality perturbations.
    #[arg(long, default_value_t = 0)]
    robust_seed: u64,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum ModelArg {
    /// Normal forces only.
    Frictionless,
    /// Point contact with friction.
    Pcwf,
    /// Soft finger (friction + torsional friction).
    Soft,
}

/// One grasp's metrics as a JSON row (`dexplan.quality/1`).
fn metrics_json(
    i: usize,
    grasp: &dexplan_grasp::Grasp,
    m: &GraspMetrics,
    robust: Option<RobustMetrics>,
) -> Value {
    let mut row = json!({
        "grasp": i,
        "contacts": m.contacts,
        "collision": grasp.collision,
        "fitting_error": grasp.fitting_error,
        "epsilon": m.epsilon,
        "epsilon_inf": m.epsilon_inf,
        "volume": m.volume,
        "force_closure": m.force_closure,
        "force_closure_lp": m.force_closure_lp,
        "force_closure_exact": m.force_closure_exact,
        "exact_cone_margin": m.exact_cone_margin,
        "q_vol": m.q_vol,
        "isotropy": m.isotropy,
        "q_o": m.q_o,
        "q_gsp": m.gsp.q_gsp,
        "q_cond": if m.gsp.q_cond.is_finite() { json!(m.gsp.q_cond) } else { Value::Null },
    });
    if let Some(r) = robust {
        row["robust_epsilon"] = json!(r.epsilon);
        row["robust_q_gsp"] = json!(r.q_gsp);
    }
    row
}

pub(crate) fn run(a: QualityArgs) -> anyhow::Result<()> {
    if a.threads == Some(0) {
        return Err(input_error("--threads must be at least 1"));
    }
    if let Some(out) = &a.out {
        check_writable(out, a.force, &[&a.cloud, &a.grasps])?;
    }
    let hand = a.hand.load()?;
    let cloud = InputCloud { path: a.cloud.clone(), format: None }.load()?;
    let cloud =
        if cloud.has_normals() { cloud } else { estimate_normals(&cloud, 15, NormalOrientation::Outward)? };
    let file = super::common::read_grasp_file_for(&a.grasps, &hand)?;
    if file.hand != hand.name() {
        eprintln!(
            "note: {} was planned with hand {:?}; evaluating with {:?}",
            a.grasps.display(),
            file.hand,
            hand.name()
        );
    }
    let model = match a.model {
        ModelArg::Frictionless => ContactModel::Frictionless,
        ModelArg::Pcwf => ContactModel::PointWithFriction { mu: a.mu },
        ModelArg::Soft => ContactModel::SoftFinger { mu: a.mu, torsional_mu: a.torsional_mu },
    };
    let normals = cloud.normals().context("cloud has normals")?;
    let settings =
        EvaluatorSettings { model, cone_edges: a.cone_edges, contact_distance: a.contact_distance };
    let evaluator = GraspEvaluator::new(&hand, cloud.points(), normals, &settings)?;
    let robust = (a.robust > 0).then(|| RobustSettings {
        samples: a.robust,
        seed: a.robust_seed,
        ..Default::default()
    });
    let progress = Progress::new(file.grasps.len() as u64, "quality");
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads.unwrap_or(0)).build()?;
    // Grasps are independent: evaluated in parallel, collected in file order.
    let rows = pool.install(|| {
        file.grasps
            .par_iter()
            .enumerate()
            .map_init(
                || evaluator.posed_buffers(),
                |posed, (i, grasp)| {
                    progress.inc(1);
                    let metrics = evaluator.evaluate(&grasp.config, posed)?;
                    let robust =
                        robust.as_ref().map(|r| evaluator.robust(&grasp.config, r, posed)).transpose()?;
                    Ok(metrics_json(i, grasp, &metrics, robust))
                },
            )
            .collect::<anyhow::Result<Vec<Value>>>()
    })?;
    progress.finish();
    let report = json!({
        "schema": "dexplan.quality/1",
        "hand": hand.name(),
        "cloud": a.cloud.display().to_string(),
        "grasps_file": a.grasps.display().to_string(),
        "torque_scale": evaluator.wrench().torque_scale,
        "robust": robust.map(|r| json!({"samples": r.samples, "seed": r.seed})),
        "grasps": rows,
    });
    if let Some(out) = &a.out {
        std::fs::write(out, serde_json::to_string_pretty(&report)?)
            .with_context(|| out.display().to_string())?;
    }
    if a.json {
        return print_json(&report);
    }
    let robust_header =
        if robust.is_some() { format!(" {:>10} {:>8}", "rob_eps", "rob_Q_gsp") } else { String::new() };
    println!(
        "{:>5} {:>8} {:>9} {:>10} {:>10} {:>5} {:>8} {:>9} {:>9} {:>8}{robust_header}",
        "grasp", "contacts", "collision", "epsilon", "volume", "FC", "FC_exact", "Q_vol", "isotropy", "Q_gsp"
    );
    for r in &rows {
        let robust_cells = match (r["robust_epsilon"].as_f64(), r["robust_q_gsp"].as_f64()) {
            (Some(e), Some(g)) => format!(" {e:>10.3e} {g:>8.3}"),
            _ => String::new(),
        };
        println!(
            "{:>5} {:>8} {:>9} {:>10.3e} {:>10.3e} {:>5} {:>8} {:>9.3e} {:>9.3e} {:>8.3}{robust_cells}",
            r["grasp"].as_u64().unwrap_or(0),
            r["contacts"].as_u64().unwrap_or(0),
            r["collision"].as_bool().unwrap_or(false),
            r["epsilon"].as_f64().unwrap_or(0.0),
            r["volume"].as_f64().unwrap_or(0.0),
            if r["force_closure"] == true { "yes" } else { "no" },
            match r["force_closure_exact"].as_bool() {
                Some(true) => "yes",
                Some(false) => "no",
                None => "-",
            },
            r["q_vol"].as_f64().unwrap_or(0.0),
            r["isotropy"].as_f64().unwrap_or(0.0),
            r["q_gsp"].as_f64().unwrap_or(0.0)
        );
    }
    Ok(())
}
