//! `dexplan plan --cloud DIR --out DIR`: plans every cloud of a folder, in
//! parallel over objects (each object's plan is the one `dexplan plan` gives
//! for that file alone, at any thread count), one line of progress per object
//! on stderr. A failing object is reported and the others continue.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use dexplan_geometry::PointCloud;
use dexplan_geometry::robot::HandModel;
use dexplan_grasp::Planner;
use dexplan_grasp::isf::IsfSettings;
use rayon::prelude::*;

use super::plan::{PlanArgs, grasp_error, load, move_support_planes, plan_with, write_grasps};
use crate::failure::{NOTHING_VALID_EXIT, NothingValid, describe, input_error};
use crate::output::check_writable;

/// File extensions read as clouds (meshes give their vertices).
const CLOUD_EXTENSIONS: [&str; 7] = ["ply", "pcd", "xyz", "txt", "csv", "obj", "stl"];

/// The cloud files of `dir`, sorted by name.
fn list_clouds(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| input_error(format!("{}: cannot read folder: {e}", dir.display())))?;
    let mut clouds = Vec::new();
    for entry in entries {
        let path = entry.map_err(|e| input_error(format!("{}: {e}", dir.display())))?.path();
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
        if path.is_file() && CLOUD_EXTENSIONS.contains(&ext.as_str()) {
            clouds.push(path);
        }
    }
    clouds.sort();
    if clouds.is_empty() {
        return Err(input_error(format!(
            "{}: no cloud files in the folder (expected .{})",
            dir.display(),
            CLOUD_EXTENSIONS.join(", .")
        )));
    }
    Ok(clouds)
}

/// The output file of each cloud (`<stem>.json`); two clouds with the same stem are an error.
fn outputs(clouds: &[PathBuf], out: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let mut seen: std::collections::HashMap<String, &Path> = std::collections::HashMap::new();
    let mut outs = Vec::with_capacity(clouds.len());
    for c in clouds {
        let stem = c.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        if let Some(other) = seen.insert(stem.clone(), c) {
            return Err(input_error(format!(
                "{} and {} would both write {stem}.json; rename one",
                other.display(),
                c.display()
            )));
        }
        outs.push(out.join(format!("{stem}.json")));
    }
    Ok(outs)
}

/// How one object went.
enum Outcome {
    /// Valid grasps found.
    Planned(String),
    /// Planned, no valid grasp (the file is written with the diagnosis).
    NothingValid(String),
}

fn plan_object(
    a: &PlanArgs,
    settings: &IsfSettings,
    hand: &HandModel,
    cloud_path: &Path,
    out: &Path,
    scene: Option<&PointCloud>,
) -> anyhow::Result<Outcome> {
    let (cloud, mut notes) = load(cloud_path, "cloud")?;
    let (cloud, scene, more) = move_support_planes(a, cloud, scene.cloned(), cloud_path)?;
    notes.extend(more);
    let planner = Planner::new(hand, &cloud, scene.as_ref(), settings).map_err(grasp_error)?;
    let planned = plan_with(&planner, hand, &cloud, a.quality, super::plan::ranking(a).as_ref())?;
    let object = cloud_path.display().to_string();
    let summary = planned.diagnosis.clone().unwrap_or_else(|| planned.summary());
    write_grasps(out, hand, &object, settings, planned.grasps, planned.diagnosis.as_deref())?;
    let notes = if notes.is_empty() {
        String::new()
    } else {
        format!(" ({})", notes.iter().map(|n| n.trim_start_matches("note: ")).collect::<Vec<_>>().join("; "))
    };
    let text = format!("{summary}{notes} -> {}", out.display());
    Ok(if planned.diagnosis.is_some() { Outcome::NothingValid(text) } else { Outcome::Planned(text) })
}

pub(crate) fn run(a: &PlanArgs, settings: &IsfSettings, hand: &HandModel) -> anyhow::Result<()> {
    let clouds = list_clouds(&a.cloud)?;
    let outs = outputs(&clouds, &a.out)?;
    std::fs::create_dir_all(&a.out)
        .map_err(|e| input_error(format!("{}: cannot create folder: {e}", a.out.display())))?;
    for (c, o) in clouds.iter().zip(&outs) {
        let mut inputs: Vec<&Path> = vec![c];
        inputs.extend(a.scene.as_deref());
        check_writable(o, a.force, &inputs)?;
    }
    let scene = super::plan::load_scene(a)?;
    let started = Instant::now();
    let done = AtomicUsize::new(0);
    let n = clouds.len();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads.unwrap_or(0)).build()?;
    let results: Vec<anyhow::Result<Outcome>> = pool.install(|| {
        clouds
            .par_iter()
            .zip(&outs)
            .map(|(c, o)| {
                let t = Instant::now();
                let result = plan_object(a, settings, hand, c, o, scene.as_ref());
                let k = done.fetch_add(1, Ordering::Relaxed) + 1;
                let name = c.file_name().map_or_else(String::new, |f| f.to_string_lossy().into_owned());
                let line = match &result {
                    Ok(Outcome::Planned(text)) => text.clone(),
                    Ok(Outcome::NothingValid(text)) => text.clone(),
                    Err(e) => format!("failed: {}", describe(e).1),
                };
                eprintln!("[{k}/{n}] {name}: {line} ({:.1} s)", t.elapsed().as_secs_f64());
                result
            })
            .collect()
    });
    let failed: Vec<(&PathBuf, u8)> = clouds
        .iter()
        .zip(&results)
        .filter_map(|(c, r)| r.as_ref().err().map(|e| (c, describe(e).0)))
        .collect();
    let empty = results.iter().filter(|r| matches!(r, Ok(Outcome::NothingValid(_)))).count();
    let planned = n - failed.len() - empty;
    eprintln!(
        "planned {n} clouds in {:.1} s: {planned} with valid grasps, {empty} without, {} failed; wrote {}",
        started.elapsed().as_secs_f64(),
        failed.len(),
        a.out.display()
    );
    if !failed.is_empty() {
        let names: Vec<String> = failed.iter().map(|(c, _)| c.display().to_string()).collect();
        let message = format!("{} of {n} clouds failed: {}", failed.len(), names.join(", "));
        // Bad input (2) unless one failure was internal (1).
        return Err(if failed.iter().all(|(_, code)| *code == 2 || *code == NOTHING_VALID_EXIT) {
            input_error(message)
        } else {
            anyhow::anyhow!(message)
        });
    }
    if empty > 0 {
        return Err(anyhow::Error::new(NothingValid(format!("{empty} of {n} clouds have no valid grasp"))));
    }
    Ok(())
}
