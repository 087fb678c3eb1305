//! `dexplan view`: one self-contained interactive HTML page of planned grasps
//! (cloud, posed hand, contacts, metrics, lift outcomes; see
//! `dexplan_grasp::view`).

use std::path::{Path, PathBuf};

use clap::Args;
use dexplan_grasp::view::{LiftSummary, ViewInput, ViewOptions, view_html};
use serde_json::Value;

use super::common::{InputCloud, read_grasp_file};
use crate::failure::input_error;
use crate::output::check_writable;

/// Write an interactive 3-D page (one HTML file, nothing loaded from the network) of a grasps file.
#[derive(Debug, Args)]
pub(crate) struct ViewArgs {
    /// The object cloud the grasps were planned on.
    #[arg(long)]
    cloud: PathBuf,
    /// Grasps file (`dexplan.grasps/1`, as written by `dexplan plan`).
    #[arg(long)]
    grasps: PathBuf,
    /// Lift-test results (`dexplan verify --json` output, `dexplan.verify/1`) shown per grasp.
    #[arg(long)]
    verify: Option<PathBuf>,
    /// Optional scene cloud (e.g. the table), drawn grey.
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Hand (built-in name or URDF path) [default: the grasps file's hand].
    #[arg(long)]
    hand: Option<String>,
    #[command(flatten)]
    hand_files: super::hand_args::HandFiles,
    /// Most cloud points drawn (every k-th point beyond it; keeps the page small).
    #[arg(long, default_value_t = ViewOptions::default().max_cloud_points, value_name = "N")]
    max_points: usize,
    /// Output HTML file.
    #[arg(long, short = 'o')]
    out: PathBuf,
    /// Overwrite the output file if it exists.
    #[arg(long)]
    force: bool,
}

/// Reads a `dexplan.verify/1` file: the lift outcome of each tested grasp, by grasp index.
pub(crate) fn read_verify(path: &Path, grasps: usize) -> anyhow::Result<Vec<Option<LiftSummary>>> {
    let named = |m: String| input_error(format!("{}: {m}", path.display()));
    let text = std::fs::read_to_string(path).map_err(|e| named(format!("cannot read: {e}")))?;
    let doc: Value = serde_json::from_str(&text).map_err(|e| named(format!("not JSON: {e}")))?;
    if doc["schema"] != "dexplan.verify/1" {
        return Err(named(format!(
            "schema is {}, expected \"dexplan.verify/1\" (write it with dexplan verify --json)",
            doc["schema"]
        )));
    }
    let results = doc["results"].as_array().ok_or_else(|| named("no \"results\" list".into()))?;
    let mut lifts = vec![None; grasps];
    for (k, r) in results.iter().enumerate() {
        let number = |key: &str| {
            r[key].as_f64().ok_or_else(|| named(format!("result {k}: \"{key}\" is not a number")))
        };
        let index = r["index"].as_u64().ok_or_else(|| named(format!("result {k}: no grasp \"index\"")))?;
        let slot = lifts.get_mut(index as usize).ok_or_else(|| {
            named(format!("result {k} is for grasp {index}, but the grasps file has {grasps} grasps"))
        })?;
        let outcome = r["outcome"].as_str().ok_or_else(|| named(format!("result {k}: no \"outcome\"")))?;
        *slot = Some(LiftSummary {
            outcome: outcome.to_string(),
            slip_distance: number("slip_distance")?,
            object_rise: number("object_rise")?,
            peak_contact_force: number("peak_contact_force")?,
        });
    }
    Ok(lifts)
}

/// Writes the page to `out` (after the overwrite checks done by the caller).
pub(crate) fn write_page(out: &Path, input: &ViewInput<'_>, options: &ViewOptions) -> anyhow::Result<()> {
    let html = view_html(input, options)?;
    std::fs::write(out, html).map_err(|e| input_error(format!("{}: cannot write: {e}", out.display())))
}

pub(crate) fn run(a: ViewArgs) -> anyhow::Result<()> {
    let mut inputs: Vec<&Path> = vec![&a.cloud, &a.grasps];
    inputs.extend(a.verify.as_deref());
    inputs.extend(a.scene.as_deref());
    check_writable(&a.out, a.force, &inputs)?;
    if a.max_points == 0 {
        return Err(input_error("--max-points must be at least 1"));
    }
    let file = read_grasp_file(&a.grasps)?;
    let hand_name = a.hand.clone().unwrap_or_else(|| file.hand.clone());
    let hand = super::hand_args::load_hand(&hand_name, &a.hand_files).map_err(|e| {
        let hint = if a.hand.is_none() { " (the grasps file's hand; pass --hand for a URDF)" } else { "" };
        input_error(format!("{e}{hint}"))
    })?;
    super::common::check_grasp_dofs(&file, &a.grasps, &hand)?;
    let cloud = InputCloud { path: a.cloud.clone(), format: None }.load()?;
    let scene = a.scene.as_ref().map(|p| InputCloud { path: p.clone(), format: None }.load()).transpose()?;
    let lifts = match &a.verify {
        Some(path) => read_verify(path, file.grasps.len())?,
        None => Vec::new(),
    };
    let options = ViewOptions { max_cloud_points: a.max_points, ..Default::default() };
    let title = a
        .cloud
        .file_name()
        .map_or_else(|| a.cloud.display().to_string(), |n| n.to_string_lossy().into_owned());
    let input = ViewInput {
        title: &title,
        hand: &hand,
        cloud: &cloud,
        scene: scene.as_ref(),
        grasps: &file.grasps,
        lifts: &lifts,
    };
    write_page(&a.out, &input, &options)?;
    let size = std::fs::metadata(&a.out).map(|m| m.len()).unwrap_or(0);
    eprintln!(
        "wrote {} ({} grasps, {} of them lift-tested, {:.0} kB); open it in a browser",
        a.out.display(),
        file.grasps.len(),
        lifts.iter().flatten().count(),
        size as f64 / 1e3
    );
    Ok(())
}
