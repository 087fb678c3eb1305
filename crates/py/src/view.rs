//! `dexplan.view_html`: the self-contained interactive 3-D page of planned grasps
//! (`dexplan_grasp::view`, what `dexplan view` writes).

use std::path::PathBuf;

use dexplan_grasp::Grasp;
use dexplan_grasp::view::{LiftSummary, ViewInput, ViewOptions, view_html as page};
use pyo3::prelude::*;

use crate::errors::{FileError, guard, invalid};
use crate::hand::PyHand;
use crate::plan::{PyGrasp, PyPlanResult, cloud_arg};
use crate::quality::grasp_err;

fn lift_of(item: &Bound<'_, PyAny>, i: usize) -> PyResult<Option<LiftSummary>> {
    if item.is_none() {
        return Ok(None);
    }
    let number = |name: &str| -> PyResult<f64> {
        item.getattr(name).and_then(|v| v.extract()).map_err(|_| {
            invalid(format!("lift[{i}]: expected a LiftResult (or None), it has no number {name:?}"))
        })
    };
    let outcome: String = item
        .getattr("outcome")
        .and_then(|v| v.extract())
        .map_err(|_| invalid(format!("lift[{i}]: expected a LiftResult (or None)")))?;
    Ok(Some(LiftSummary {
        outcome,
        slip_distance: number("slip_distance")?,
        object_rise: number("object_rise")?,
        peak_contact_force: number("peak_contact_force")?,
    }))
}

/// Writes (when `path` is given) and returns one self-contained HTML page (no network at view
/// time) showing `cloud` (a `PointCloud` or (N, 3) array), each grasp of `grasps` (a `PlanResult`
/// or a list of `Grasp`) with `hand` (a `Hand`, built-in name or URDF path) posed at it, its
/// contacts and metrics, and, when `lift` is given (one `LiftResult` or `None` per grasp, in
/// order), the lift outcomes. `scene` is an optional cloud drawn grey. The cloud is thinned to
/// `max_points` (every k-th point). An existing `path` is kept unless `force`.
#[pyfunction]
#[pyo3(signature = (cloud, hand, grasps, path=None, *, lift=None, scene=None, title="dexplan view", max_points=20000, force=false))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn view_html(
    py: Python<'_>,
    cloud: &Bound<'_, PyAny>,
    hand: &Bound<'_, PyAny>,
    grasps: &Bound<'_, PyAny>,
    path: Option<PathBuf>,
    lift: Option<&Bound<'_, PyAny>>,
    scene: Option<&Bound<'_, PyAny>>,
    title: &str,
    max_points: usize,
    force: bool,
) -> PyResult<String> {
    let hand = match hand.cast::<PyHand>() {
        Ok(h) => h.get().inner.clone(),
        Err(_) => {
            PyHand::load(&hand.extract::<String>().map_err(|_| invalid("hand: a Hand or a name/path"))?)?
        }
    };
    let list: Vec<Grasp> = match grasps.cast::<PyPlanResult>() {
        Ok(r) => r.get().grasps.iter().map(|g| g.inner.clone()).collect(),
        Err(_) => grasps
            .try_iter()
            .map_err(|_| invalid("grasps: a PlanResult or a list of Grasp"))?
            .map(|g| {
                Ok(g?
                    .cast::<PyGrasp>()
                    .map_err(|_| invalid("grasps: every item must be a Grasp"))?
                    .get()
                    .inner
                    .clone())
            })
            .collect::<PyResult<_>>()?,
    };
    if let Some(g) = list.iter().find(|g| g.config.q.len() != hand.num_dofs()) {
        return Err(invalid(format!(
            "a grasp has {} joint values but hand {} has {} DOFs",
            g.config.q.len(),
            hand.name(),
            hand.num_dofs()
        )));
    }
    let lifts: Vec<Option<LiftSummary>> = match lift.filter(|l| !l.is_none()) {
        Some(l) => {
            let items: Vec<Bound<'_, PyAny>> = l
                .try_iter()
                .map_err(|_| invalid("lift: a list of LiftResult or None"))?
                .collect::<PyResult<_>>()?;
            if items.len() > list.len() {
                return Err(invalid(format!("lift has {} entries for {} grasps", items.len(), list.len())));
            }
            items.iter().enumerate().map(|(i, item)| lift_of(item, i)).collect::<PyResult<_>>()?
        }
        None => Vec::new(),
    };
    if max_points == 0 {
        return Err(invalid("max_points must be at least 1"));
    }
    let cloud = cloud_arg(cloud)?;
    let scene = scene.filter(|s| !s.is_none()).map(cloud_arg).transpose()?;
    if let Some(p) = &path
        && p.exists()
        && !force
    {
        return Err(FileError::new_err(format!(
            "{}: file exists; pass force=True to overwrite it",
            p.display()
        )));
    }
    let options = ViewOptions { max_cloud_points: max_points, ..Default::default() };
    let html = guard(|| {
        py.detach(|| {
            let input = ViewInput {
                title,
                hand: &hand,
                cloud: &cloud,
                scene: scene.as_ref(),
                grasps: &list,
                lifts: &lifts,
            };
            page(&input, &options)
        })
        .map_err(grasp_err)
    })?;
    if let Some(p) = &path {
        std::fs::write(p, &html)
            .map_err(|e| FileError::new_err(format!("{}: cannot write: {e}", p.display())))?;
    }
    Ok(html)
}
