//! `dexplan.rank_grasps` and `dexplan.centre_of_mass`: the physical ranking of planned grasps
//! (`dexplan_grasp::ranking`).

use dexplan_grasp::ranking::{RankingSettings, centre_of_mass as com_of, rank_grasps as rank};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use dexplan_geometry::process::{NormalOrientation, estimate_normals};

use crate::errors::{geometry_err, guard, invalid};
use crate::plan::{PyGrasp, cloud_arg};
use crate::quality::grasp_err;

/// The cloud of `cloud`, with normals estimated (outward) when it has none.
fn cloud_with_normals(cloud: &Bound<'_, PyAny>) -> PyResult<dexplan_geometry::PointCloud> {
    let c = cloud_arg(cloud)?;
    if c.has_normals() {
        Ok(c)
    } else {
        estimate_normals(&c, 15, NormalOrientation::Outward).map_err(geometry_err)
    }
}

/// The object's centre of mass estimated from `cloud` (a `PointCloud` with normals or an (N, 3)
/// array): the volume centroid by the divergence theorem when the cloud is a closed surface sample
/// with outward normals, else the points' centroid. Returns a (3,) array.
#[pyfunction]
pub(crate) fn centre_of_mass<'py>(
    py: Python<'py>,
    cloud: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let c = com_of(&cloud_with_normals(cloud)?);
    Ok(PyArray1::from_slice(py, &[c.x, c.y, c.z]))
}

/// Orders `grasps` (a `PlanResult` or a sequence of `Grasp`s) by whether they hold: valid grasps
/// first by descending score (the weight balanced per unit grip force with torques about the
/// cloud's centre of mass, plus Ferrari-Canny epsilon about it), then the invalid ones. `mu` is
/// the pads' friction, `gravity` the gravity vector in the cloud's frame. Returns a list of
/// `(grasp, quality)` with `quality` a dict (`score`, `gravity`, `epsilon`, `com_offset`) or `None`
/// for invalid grasps. Releases the GIL.
#[pyfunction]
#[pyo3(signature = (grasps, cloud, mu=0.5, gravity=(0.0, 0.0, -9.81)))]
pub(crate) fn rank_grasps<'py>(
    py: Python<'py>,
    grasps: &Bound<'py, PyAny>,
    cloud: &Bound<'py, PyAny>,
    mu: f64,
    gravity: (f64, f64, f64),
) -> PyResult<Bound<'py, PyList>> {
    if !(mu.is_finite() && mu >= 0.0) {
        return Err(invalid(format!("mu must be finite and >= 0, got {mu}")));
    }
    let object = cloud_with_normals(cloud)?;
    let settings = RankingSettings { mu, gravity: [gravity.0, gravity.1, gravity.2], ..Default::default() };
    let grasps = if grasps.hasattr("grasps")? { grasps.getattr("grasps")? } else { grasps.clone() };
    let mut list = grasps
        .try_iter()
        .map_err(|_| invalid("grasps: a PlanResult or a sequence of Grasp objects"))?
        .map(|g| Ok(g?.cast::<PyGrasp>().map_err(|_| invalid("grasps: not a Grasp"))?.get().inner.clone()))
        .collect::<PyResult<Vec<_>>>()?;
    let scores = guard(|| py.detach(|| rank(&mut list, &object, &settings)).map_err(grasp_err))?;
    let out = PyList::empty(py);
    for (g, q) in list.into_iter().zip(scores) {
        let quality = match q {
            Some(q) => {
                let d = PyDict::new(py);
                d.set_item("score", q.score)?;
                d.set_item("gravity", q.gravity)?;
                d.set_item("epsilon", q.epsilon)?;
                d.set_item("com_offset", q.com_offset)?;
                Some(d)
            }
            None => None,
        };
        out.append((PyGrasp { inner: g }, quality))?;
    }
    Ok(out)
}
