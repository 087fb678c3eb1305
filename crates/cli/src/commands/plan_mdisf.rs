//! `dexplan plan --method mdisf [--mode power|precision]`: MDISF (thesis ch. 6) on one cloud; every
//! collision-free grasp carries its force closure and `Q_gsp`, ranked by epsilon with the robust
//! `Q_gsp` for the top ones (`dexplan_grasp::mdisf::rank`). Exit 3 with a diagnosis when no
//! collision-free grasp is in force closure.

use dexplan_grasp::isf::IsfSettings;
use dexplan_grasp::mdisf::{MdisfPlanner, MdisfSettings, RankSettings, diagnose, rank};
use dexplan_grasp::quality::{EvaluatorSettings, GraspEvaluator};

use super::{DEFAULT_SEED, PlanArgs, check_outputs, grasp_error, grasps_doc, multi_finger_inputs};
use crate::failure::{NothingValid, input_error};

pub(super) fn run_mdisf(a: PlanArgs) -> anyhow::Result<()> {
    if a.cloud.is_dir() || a.mcap.is_some() || a.thesis_exact {
        return Err(input_error(format!(
            "{}: --method mdisf plans one cloud and takes neither a folder, --mcap nor --thesis-exact",
            a.cloud.display()
        )));
    }
    check_outputs(&a)?;
    if a.threads == Some(0) || a.samples == Some(0) || a.clusters == Some(0) {
        return Err(input_error("--threads, --samples and --clusters must be at least 1"));
    }
    let mut s = match &a.config {
        Some(path) => {
            let named = |m: String| input_error(format!("{}: {m}", path.display()));
            let text = std::fs::read_to_string(path).map_err(|e| named(format!("cannot read: {e}")))?;
            toml::from_str::<MdisfSettings>(&text).map_err(|e| named(e.message().to_string()))?
        }
        None => MdisfSettings { seed: DEFAULT_SEED, ..Default::default() },
    };
    s.mode = a.mode.into();
    s.samples = a.samples.unwrap_or(s.samples);
    s.clusters = a.clusters.unwrap_or(s.clusters);
    s.seed = a.seed.unwrap_or(s.seed);
    s.validate().map_err(grasp_error)?;
    let (hand, cloud, scene, ground) = multi_finger_inputs(&a)?;
    let planner = MdisfPlanner::new(&hand, &cloud, scene.as_ref(), ground, &s)
        .map_err(|e| input_error(format!("{}: {e}", a.cloud.display())))?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads.unwrap_or(0)).build()?;
    let result = pool.install(|| planner.plan()).map_err(grasp_error)?;
    let mut grasps = result.grasps;
    let t_rank = std::time::Instant::now();
    let normals = cloud.normals().unwrap_or_default();
    let evaluator = GraspEvaluator::new(&hand, cloud.points(), normals, &EvaluatorSettings::default())
        .map_err(grasp_error)?;
    let ranks =
        pool.install(|| rank(&evaluator, &mut grasps, &RankSettings::default())).map_err(grasp_error)?;
    let rank_seconds = t_rank.elapsed().as_secs_f64();
    let fc = ranks.iter().filter(|r| r.force_closure).count();
    let diagnosis = if fc == 0 { Some(diagnose(&planner, &grasps).map_err(grasp_error)?) } else { None };
    if let Some(png) = &a.render {
        let top: Vec<&dexplan_grasp::Grasp> =
            grasps.iter().filter(|g| !g.collision || fc == 0).take(a.top).collect();
        pool.install(|| super::super::plan_output::render(png, &hand, &cloud, scene.as_ref(), &top))?;
        eprintln!("rendered the best {} grasps to {}", top.len(), png.display());
    }
    let object = a.cloud.display().to_string();
    let isf = IsfSettings { seed: s.seed, samples: s.samples, clusters: s.clusters, ..Default::default() };
    let mut doc = grasps_doc(&hand, &object, &isf, grasps, diagnosis.as_deref())?;
    if let Some(d) = doc.as_object_mut() {
        d.insert("method".into(), "mdisf".into());
        d.insert("mdisf_settings".into(), serde_json::to_value(planner.settings())?);
        d.insert("planning_seconds".into(), result.stats.total_seconds.into());
        d.insert("ranking_seconds".into(), rank_seconds.into());
    }
    if let Some(list) = doc["grasps"].as_array_mut() {
        for (g, r) in list.iter_mut().zip(&ranks) {
            if let Some(g) = g.as_object_mut() {
                g.insert("force_closure".into(), r.force_closure.into());
                g.insert("q_gsp".into(), r.q_gsp.into());
                g.insert("robust_q_gsp".into(), serde_json::to_value(r.robust_q_gsp)?);
            }
        }
    }
    std::fs::write(&a.out, serde_json::to_string_pretty(&doc)? + "\n")
        .map_err(|e| input_error(format!("{}: cannot write: {e}", a.out.display())))?;
    if let Some(why) = diagnosis {
        return Err(anyhow::Error::new(NothingValid(format!(
            "{object}: {why}; wrote every sample with its reason for rejection to {}",
            a.out.display()
        ))));
    }
    eprintln!(
        "{} of {} samples collision-free, {fc} of them in force closure, best Q_gsp {:.2}; planned in {:.0} ms, \
         ranked in {:.0} ms; wrote {}",
        ranks.len(),
        result.stats.samples,
        ranks.first().map_or(0.0, |r| r.robust_q_gsp.unwrap_or(r.q_gsp)),
        result.stats.total_seconds * 1e3,
        rank_seconds * 1e3,
        a.out.display()
    );
    Ok(())
}
