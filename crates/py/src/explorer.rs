//! `dexplan.plan(..., explorer="model.json")`: ISF primed by the learned explorer (thesis ch. 3).

use std::path::Path;

use dexplan_geometry::PointCloud;
use dexplan_geometry::robot::HandModel;
use dexplan_grasp::explorer::ExplorerModel;
use dexplan_grasp::isf::IsfSettings;
use dexplan_grasp::{GraspError, Planner};

/// The planner of `plan(..., explorer=path)` and the settings it plans with (`clusters` = the
/// number of region proposals).
pub(crate) fn primed_planner(
    path: &Path,
    hand: &HandModel,
    object: &PointCloud,
    scene: Option<&PointCloud>,
    settings: &IsfSettings,
) -> Result<(Planner, IsfSettings), GraspError> {
    let model = ExplorerModel::load(path)?;
    let e = model.explore(hand, object, scene, settings)?;
    let clusters = e.planner.centres().len();
    Ok((e.planner, IsfSettings { clusters, ..*settings }))
}
