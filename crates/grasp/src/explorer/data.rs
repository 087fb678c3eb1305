//! Training data of the explorer (thesis ch. 3): regions of many scenes labelled by what
//! baseline ISF achieves from them.
//!
//! For every scene the regions are proposed ([`super::proposals`]) and ISF runs
//! [`ExplorerSettings::samples_per_region`] samples started in each region (Alg. 3's start
//! poses and repair, [`Planner::sample_at`]); the label is the fraction of those samples
//! that succeeded by [`ExplorerSettings::label`]: by default a valid grasp (collision-free,
//! every finger touching), or one the physical ranking also says can hold its object. Scenes and the samples
//! of a scene run in parallel; sample `j` of region `k` has index `k m + j` under the
//! scene's seed, so the data set is the same at any thread count.

use dexplan_geometry::PointCloud;
use dexplan_geometry::robot::HandModel;
use rayon::prelude::*;

use super::proposals::propose;
use super::{ExplorerSettings, RegionLabel};
use crate::Planner;
use crate::error::Result;
use crate::grasp::Grasp;
use crate::isf::IsfSettings;
use crate::ranking::{RankingSettings, physical_scores};

/// One training scene: the cloud to plan on and the collision-only rest (bin, table).
#[derive(Debug, Clone)]
pub struct ExplorerScene {
    /// Points ISF fits to.
    pub object: PointCloud,
    /// Points only checked for collisions.
    pub scene: Option<PointCloud>,
    /// Seed of the scene's k-means and ISF samples.
    pub seed: u64,
}

/// Labelled regions: `rows x cols` inputs and one target (valid fraction) per row.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// Row-major features.
    pub inputs: Vec<f64>,
    /// Fraction of successful samples per region, in [0, 1].
    pub targets: Vec<f64>,
    /// Features per row.
    pub cols: usize,
    /// Rows per scene (in scene order).
    pub scene_rows: Vec<usize>,
    /// ISF samples run.
    pub samples: usize,
}

impl Dataset {
    /// Number of rows (regions).
    pub fn rows(&self) -> usize {
        self.targets.len()
    }
}

/// The fraction of `m` samples at each centre of `planner` that succeed by `label`
/// (parallel over samples; `cloud` is the planner's object cloud, for the physical ranking).
pub fn label_regions(
    planner: &Planner,
    cloud: &PointCloud,
    m: usize,
    label: RegionLabel,
) -> Result<Vec<f64>> {
    let k = planner.centres().len();
    let grasps: Vec<Grasp> =
        (0..k * m).into_par_iter().map(|i| planner.sample_at(i, i / m)).collect::<Result<_>>()?;
    let success: Vec<bool> = match label {
        RegionLabel::Valid => grasps.iter().map(Grasp::is_valid).collect(),
        RegionLabel::Holds => physical_scores(&grasps, cloud, &RankingSettings::default())?
            .iter()
            .map(|q| q.is_some_and(|q| q.score > 0.0))
            .collect(),
    };
    Ok(success.chunks(m).map(|c| c.iter().filter(|&&v| v).count() as f64 / m as f64).collect())
}

/// Generates the data set of `scenes` (see the module docs), calling `progress()` after
/// each scene (from worker threads).
pub fn generate(
    hand: &HandModel,
    scenes: &[ExplorerScene],
    isf: &IsfSettings,
    settings: &ExplorerSettings,
    progress: &(dyn Fn() + Sync),
) -> Result<Dataset> {
    settings.validate()?;
    let per_scene: Vec<(Vec<f64>, Vec<f64>, usize)> = scenes
        .par_iter()
        .map(|s| {
            let isf = IsfSettings { seed: s.seed, ..*isf };
            let p = propose(hand, &s.object, s.scene.as_ref(), &isf, settings)?;
            let labels = label_regions(&p.planner, &s.object, settings.samples_per_region, settings.label)?;
            progress();
            Ok((p.features, labels, p.cols))
        })
        .collect::<Result<_>>()?;
    let cols = per_scene.first().map_or(super::features::feature_count(settings.cells), |s| s.2);
    let mut data =
        Dataset { inputs: Vec::new(), targets: Vec::new(), cols, scene_rows: Vec::new(), samples: 0 };
    for (f, l, _) in per_scene {
        data.samples += l.len() * settings.samples_per_region;
        data.scene_rows.push(l.len());
        data.inputs.extend(f);
        data.targets.extend(l);
    }
    Ok(data)
}
