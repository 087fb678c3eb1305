//! The explorer's model file and its training (thesis ch. 3): the region scorer, a
//! `dexplan-nn` MLP with a sigmoid output (the probability that an ISF sample started in
//! the region succeeds by [`ExplorerSettings::label`]), trained with binary cross-entropy on the fractions of
//! [`super::data`], stored with the settings it was trained with as `dexplan.explorer/1`
//! JSON (the network inside is a `dexplan.mlp/1` model, bit-exact on a round trip).

use std::path::Path;

use dexplan_nn::{Activation, FitReport, FitSettings, Loss, Mlp, fit};
use serde::{Deserialize, Serialize};

use super::data::Dataset;
use super::features::feature_count;
use crate::error::{GraspError, Result};

/// The schema tag of explorer model files.
pub const EXPLORER_SCHEMA: &str = "dexplan.explorer/1";

/// How regions are proposed, described, labelled and used.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExplorerSettings {
    /// Side of the proposal cubes, in the hand's widest jaw openings; default 1.
    pub region_size: f64,
    /// Fewest cloud points of a proposal cube; default 20.
    pub min_points: usize,
    /// Depth-patch cells per side; default 8.
    pub cells: usize,
    /// ISF samples per region when labelling training data; default 2.
    pub samples_per_region: usize,
    /// Which samples count as successes in the labels; default [`RegionLabel::Valid`] (also for
    /// files written before the field existed).
    #[serde(default)]
    pub label: RegionLabel,
    /// Fallback: below this best score the explorer leaves Alg. 3's guided sampling
    /// unbiased; default 0.02 (a 2 % chance of a successful sample, twice the
    /// rate of a random region in the training bins).
    pub confidence: f64,
    /// Weight of the prior in Alg. 3's regret average, in samples; default 1.
    pub prior_trials: usize,
}

impl Default for ExplorerSettings {
    fn default() -> Self {
        Self {
            region_size: 1.0,
            min_points: 20,
            cells: 8,
            samples_per_region: 2,
            label: RegionLabel::Valid,
            confidence: 0.02,
            prior_trials: 1,
        }
    }
}

/// What makes an ISF sample a success in the explorer's training labels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RegionLabel {
    /// The sample gave a valid grasp (collision-free, every finger touching).
    #[default]
    Valid,
    /// The sample gave a valid grasp that the physical ranking ([`crate::ranking`]) says can
    /// hold its object: force closure with torques about the object's estimated centre of mass
    /// (score > 0). In bins most valid grasps are edge pinches of objects wider than the jaws
    /// (one pad on a face, the other on the perpendicular one), which never hold; the thesis
    /// trains on the optimal grasps of baseline ISF, not on any collision-free one (ch. 3).
    /// Measured no better in lift success on held-out bins (`docs/notes/explorer-lift.md`).
    Holds,
}

impl ExplorerSettings {
    /// Checks ranges.
    pub fn validate(&self) -> Result<()> {
        if self.cells == 0 || self.samples_per_region == 0 || self.prior_trials == 0 {
            return Err(GraspError::invalid(
                "explorer: cells, samples_per_region and prior_trials must be at least 1",
            ));
        }
        if !(self.region_size.is_finite() && self.region_size > 0.0) {
            return Err(GraspError::invalid(format!(
                "explorer: region_size must be positive, got {}",
                self.region_size
            )));
        }
        if !(0.0..=1.0).contains(&self.confidence) {
            return Err(GraspError::invalid(format!(
                "explorer: confidence must lie in [0, 1], got {}",
                self.confidence
            )));
        }
        Ok(())
    }
}

/// How the scorer is trained.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainSettings {
    /// Hidden layer widths (ReLU); default [32, 32].
    pub hidden: Vec<usize>,
    /// Passes over the data; default 150.
    pub epochs: usize,
    /// Rows per mini-batch; default 64.
    pub batch_size: usize,
    /// Adam step size; default 1e-3.
    pub learning_rate: f64,
    /// Seed of the initial weights and the shuffling.
    pub seed: u64,
}

impl Default for TrainSettings {
    fn default() -> Self {
        Self { hidden: vec![32, 32], epochs: 150, batch_size: 64, learning_rate: 1e-3, seed: 0 }
    }
}

/// Where a model came from (stored in the file; informative).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// Hand the data was generated with.
    pub hand: String,
    /// Free-form description of the training scenes (e.g. `bin scenes of 8-12 objects`).
    pub scenes: String,
    /// First and last seed of the training scenes, when they are seeded scenes (held-out
    /// benchmarks check they do not overlap).
    pub scene_seeds: Option<[u64; 2]>,
    /// Training rows (regions) and how many had at least one successful sample.
    pub rows: usize,
    /// Regions with at least one successful sample.
    pub positive_rows: usize,
    /// The training settings.
    pub train: TrainSettings,
    /// Binary cross-entropy of the trained scorer over the training data.
    pub final_loss: f64,
}

/// A trained explorer: settings, scorer, provenance.
#[derive(Debug, Clone, PartialEq)]
pub struct ExplorerModel {
    /// Settings the scorer was trained with (and inference uses).
    pub settings: ExplorerSettings,
    /// The region scorer.
    pub scorer: Mlp,
    /// Where it came from.
    pub provenance: Provenance,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelFile {
    schema: String,
    settings: ExplorerSettings,
    provenance: Provenance,
    scorer: serde_json::Value,
}

/// Trains a scorer on `data` (binary cross-entropy, standardised inputs, Adam), calling
/// `on_epoch(epoch, loss)` after each epoch. Deterministic for `train.seed`.
pub fn train(
    data: &Dataset,
    settings: &ExplorerSettings,
    train: &TrainSettings,
    hand: &str,
    scenes: &str,
    scene_seeds: Option<[u64; 2]>,
    on_epoch: impl FnMut(usize, f64),
) -> Result<(ExplorerModel, FitReport)> {
    settings.validate()?;
    let inputs = feature_count(settings.cells);
    if data.cols != inputs {
        return Err(GraspError::invalid(format!(
            "explorer training: data rows have {} features, the settings need {inputs}",
            data.cols
        )));
    }
    let mut sizes = vec![inputs];
    sizes.extend(&train.hidden);
    sizes.push(1);
    let mut acts = vec![Activation::Relu; train.hidden.len()];
    acts.push(Activation::Sigmoid);
    let nn = |e: dexplan_nn::NnError| GraspError::invalid(format!("explorer training: {e}"));
    let mut scorer = Mlp::new(&sizes, &acts, train.seed).map_err(nn)?;
    let fit_settings = FitSettings {
        epochs: train.epochs,
        batch_size: train.batch_size,
        loss: Loss::Bce,
        learning_rate: train.learning_rate,
        clip_norm: Some(10.0),
        seed: train.seed,
        standardize: true,
    };
    let report = fit(&mut scorer, &data.inputs, &data.targets, &fit_settings, on_epoch).map_err(nn)?;
    let provenance = Provenance {
        hand: hand.to_string(),
        scenes: scenes.to_string(),
        scene_seeds,
        rows: data.rows(),
        positive_rows: data.targets.iter().filter(|&&t| t > 0.0).count(),
        train: train.clone(),
        final_loss: report.final_loss,
    };
    Ok((ExplorerModel { settings: *settings, scorer, provenance }, report))
}

impl ExplorerModel {
    /// The model as `dexplan.explorer/1` JSON text.
    pub fn to_json(&self) -> String {
        let scorer: serde_json::Value =
            serde_json::from_str(&self.scorer.to_json()).expect("the MLP writes valid JSON");
        let file = ModelFile {
            schema: EXPLORER_SCHEMA.to_string(),
            settings: self.settings,
            provenance: self.provenance.clone(),
            scorer,
        };
        serde_json::to_string_pretty(&file).expect("a model of finite numbers always serialises") + "\n"
    }

    /// Parses `dexplan.explorer/1` JSON; every error names `source_name`.
    pub fn from_json(text: &str, source_name: &str) -> Result<Self> {
        let err = |message: String| GraspError::Parse { file: source_name.to_string(), message };
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| err(format!("not a valid JSON explorer model: {e}")))?;
        match value.get("schema").and_then(|s| s.as_str()) {
            Some(EXPLORER_SCHEMA) => {}
            Some(other) => return Err(err(format!("schema is {other:?}, expected {EXPLORER_SCHEMA:?}"))),
            None => return Err(err(format!("no \"schema\" field; not a {EXPLORER_SCHEMA} model file"))),
        }
        let file: ModelFile = serde_json::from_value(value)
            .map_err(|e| err(format!("malformed {EXPLORER_SCHEMA} model: {e}")))?;
        file.settings.validate().map_err(|e| err(e.to_string()))?;
        let scorer = Mlp::from_json(&file.scorer.to_string(), source_name).map_err(|e| match e {
            dexplan_nn::NnError::Model { message, .. } => err(format!("scorer: {message}")),
            other => err(format!("scorer: {other}")),
        })?;
        let inputs = feature_count(file.settings.cells);
        if scorer.inputs() != inputs || scorer.outputs() != 1 {
            return Err(err(format!(
                "the scorer takes {} inputs and gives {} outputs; {} patch cells need {inputs} inputs and 1 output",
                scorer.inputs(),
                scorer.outputs(),
                file.settings.cells
            )));
        }
        Ok(Self { settings: file.settings, scorer, provenance: file.provenance })
    }

    /// Writes the model to `path`.
    pub fn save(&self, path: &Path) -> Result<()> {
        std::fs::write(path, self.to_json()).map_err(|e| GraspError::Parse {
            file: path.display().to_string(),
            message: format!("cannot write the explorer model: {e}"),
        })
    }

    /// Reads a model written by [`Self::save`]; errors name `path`.
    pub fn load(path: &Path) -> Result<Self> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| GraspError::Parse { file: name.clone(), message: format!("cannot read: {e}") })?;
        Self::from_json(&text, &name)
    }
}
