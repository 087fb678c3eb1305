//! `dexplan.Hand`: hands and grippers (built-in or URDF) with forward
//! kinematics, point Jacobians and surface sampling.

use std::collections::HashMap;
use std::path::PathBuf;

use dexplan_geometry::robot::sidecar::Sidecar;
use dexplan_geometry::robot::{
    HandConfig, HandModel, HandSurface, LoadOptions, SampleCount, SurfaceOptions, builtin_hands,
};
use nalgebra::{DVector, Isometry3, Matrix6xX, Point3};
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::cloud::PyPointCloud;
use crate::errors::{geometry_err, guard, invalid};
use crate::pose::{isometry_from_py, isometry_to_py};

/// A hand or gripper: a built-in name (see `hand_names()`) or a URDF path (with an optional
/// sidecar `<name>.toml` next to it). Joint vectors `q` are over the actuated DOFs.
#[pyclass(name = "Hand", module = "dexplan", frozen)]
pub(crate) struct PyHand {
    pub(crate) inner: HandModel,
    /// What the hand was loaded from, for pickling.
    spec: (String, Vec<PathBuf>, Option<PathBuf>),
}

impl PyHand {
    /// Loads a built-in hand or a URDF file (without extra package paths).
    pub(crate) fn load(name_or_path: &str) -> PyResult<HandModel> {
        Ok(Self::new(name_or_path, Vec::new(), None)?.inner)
    }

    fn config(&self, q: Option<Vec<f64>>, palm: Option<&Bound<'_, PyAny>>) -> PyResult<HandConfig> {
        let palm = match palm {
            Some(p) if !p.is_none() => isometry_from_py(p, "palm")?,
            _ => Isometry3::identity(),
        };
        let mut config = self.inner.initial_config(palm);
        if let Some(q) = q {
            if q.len() != self.inner.num_dofs() || q.iter().any(|v| !v.is_finite()) {
                return Err(invalid(format!(
                    "q: hand {} has {} actuated DOFs, got {} values (all must be finite)",
                    self.inner.name(),
                    self.inner.num_dofs(),
                    q.len()
                )));
            }
            config.q = DVector::from_vec(q);
        }
        Ok(config)
    }

    fn link(&self, name: &str) -> PyResult<usize> {
        self.inner.robot().link_index(name).ok_or_else(|| {
            let names: Vec<&str> = self.inner.robot().links().iter().map(|l| l.name.as_str()).collect();
            invalid(format!("unknown link {name:?}; links: {}", names.join(", ")))
        })
    }
}

#[pymethods]
impl PyHand {
    /// Loads a built-in hand by name or a URDF file. `package_paths` (then the folders of
    /// `ROS_PACKAGE_PATH`) resolve `package://` meshes; `sidecar` is a grasp-semantics TOML
    /// (default: `<stem>.toml` next to the URDF, if present).
    #[new]
    #[pyo3(signature = (name_or_path, package_paths=Vec::new(), sidecar=None))]
    fn new(name_or_path: &str, package_paths: Vec<PathBuf>, sidecar: Option<PathBuf>) -> PyResult<Self> {
        guard(|| {
            let inner = if builtin_hands().contains(&name_or_path) {
                match &sidecar {
                    None => HandModel::builtin(name_or_path),
                    Some(side) => {
                        let text = std::fs::read_to_string(side).map_err(|e| {
                            invalid(format!("{}: cannot read the sidecar: {e}", side.display()))
                        })?;
                        Sidecar::parse(&text, &side.display().to_string()).and_then(|sc| {
                            HandModel::new(
                                dexplan_geometry::robot::RobotModel::builtin(name_or_path)?,
                                Some(&sc),
                            )
                        })
                    }
                }
            } else {
                let mut paths = package_paths.clone();
                if let Some(env) = std::env::var_os("ROS_PACKAGE_PATH") {
                    paths.extend(std::env::split_paths(&env).filter(|p| !p.as_os_str().is_empty()));
                }
                let options = LoadOptions { package_paths: paths, ..LoadOptions::default() };
                if !std::path::Path::new(name_or_path).is_file() {
                    return Err(invalid(format!(
                        "{name_or_path}: neither a built-in hand ({}) nor an existing URDF file",
                        builtin_hands().join(", ")
                    )));
                }
                HandModel::from_urdf_file_with_sidecar(name_or_path, sidecar.as_deref(), &options)
            }
            .map_err(geometry_err)?;
            Ok(Self { inner, spec: (name_or_path.to_string(), package_paths, sidecar) })
        })
    }

    /// What the loader skipped without failing: ignored extension elements (`<gazebo>`,
    /// `drake:*`, ...) and unreadable visual meshes.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings().to_vec()
    }

    /// Pad gap (m) of a two-finger gripper with every DOF at its lower and at its upper limit.
    #[getter]
    fn opening_range(&self) -> Option<(f64, f64)> {
        self.inner.guesses().opening_range.map(|[a, b]| (a, b))
    }

    /// Leaf links that were not taken as fingers (parallel-linkage knuckles), with the reason.
    #[getter]
    fn not_fingers(&self) -> HashMap<String, String> {
        let links = self.inner.robot().links();
        self.inner
            .guesses()
            .excluded_tips
            .iter()
            .map(|e| (links[e.link].name.clone(), e.reason.clone()))
            .collect()
    }

    /// Approach axis (palm frame), guessed from the kinematics unless the sidecar gives it.
    #[getter]
    fn approach_axis(&self) -> [f64; 3] {
        let a = self.inner.approach_axis();
        [a.x, a.y, a.z]
    }

    /// The hand's semantics (fingers, pads, approach, opening, initial DOFs, couplings) as an
    /// editable sidecar TOML that re-loads to the same hand (as `dexplan hand check --write-sidecar`).
    fn sidecar_toml(&self) -> String {
        self.inner.sidecar_toml()
    }

    /// The hand's name.
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    /// Number of actuated DOFs (the length of `q`).
    #[getter]
    fn num_dofs(&self) -> usize {
        self.inner.num_dofs()
    }

    /// Names of the actuated DOFs, in `q` order.
    #[getter]
    fn dof_names(&self) -> Vec<String> {
        self.inner.robot().dofs().iter().map(|d| d.name.clone()).collect()
    }

    /// Lower and upper limits of the actuated DOFs.
    #[getter]
    fn limits(&self) -> (Vec<f64>, Vec<f64>) {
        self.inner.robot().dof_limits()
    }

    /// Link names.
    #[getter]
    fn link_names(&self) -> Vec<String> {
        self.inner.robot().links().iter().map(|l| l.name.clone()).collect()
    }

    /// Finger names mapped to their fingertip link names.
    #[getter]
    fn fingertips(&self) -> HashMap<String, String> {
        let links = self.inner.robot().links();
        self.inner.fingers().iter().map(|f| (f.name.clone(), links[f.tip].name.clone())).collect()
    }

    /// The initial (pre-grasp) joint vector.
    #[getter]
    fn initial_q(&self) -> Vec<f64> {
        self.inner.initial_q().as_slice().to_vec()
    }

    /// Forward kinematics: link name -> 4x4 pose in the world, for joints `q` and palm pose `palm` (4x4).
    #[pyo3(signature = (q=None, palm=None))]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: Option<Vec<f64>>,
        palm: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<HashMap<String, Bound<'py, PyArray2<f64>>>> {
        let config = self.config(q, palm)?;
        let mut poses = vec![Isometry3::identity(); self.inner.robot().num_links()];
        guard(|| self.inner.link_poses(&config, &mut poses).map_err(geometry_err))?;
        Ok(self
            .inner
            .robot()
            .links()
            .iter()
            .zip(&poses)
            .map(|(l, p)| (l.name.clone(), isometry_to_py(py, p)))
            .collect())
    }

    /// The 6 x num_dofs Jacobian of a point fixed on `link` (given in that link's frame):
    /// rows 0-2 linear velocity, rows 3-5 angular velocity, both in the world frame.
    #[pyo3(signature = (link, point, q=None, palm=None))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        link: &str,
        point: [f64; 3],
        q: Option<Vec<f64>>,
        palm: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let link = self.link(link)?;
        if !point.iter().all(|v| v.is_finite()) {
            return Err(invalid(format!("point: non-finite {point:?}")));
        }
        let config = self.config(q, palm)?;
        let robot = self.inner.robot();
        let mut poses = vec![Isometry3::identity(); robot.num_links()];
        let mut jac = Matrix6xX::zeros(robot.num_dofs());
        guard(|| {
            self.inner.link_poses(&config, &mut poses).map_err(geometry_err)?;
            robot.point_jacobian(&poses, link, &Point3::from(point), &mut jac).map_err(geometry_err)
        })?;
        let array = numpy::ndarray::Array2::from_shape_fn((6, robot.num_dofs()), |(r, c)| jac[(r, c)]);
        Ok(PyArray2::from_owned_array(py, array))
    }

    /// Points with outward normals sampled on the hand's surface, posed at `q` / `palm`.
    #[pyo3(signature = (points=450, q=None, palm=None, contact_only=false, per_fingertip=None, seed=0))]
    #[allow(clippy::too_many_arguments)]
    fn surface(
        &self,
        py: Python<'_>,
        points: usize,
        q: Option<Vec<f64>>,
        palm: Option<&Bound<'_, PyAny>>,
        contact_only: bool,
        per_fingertip: Option<usize>,
        seed: u64,
    ) -> PyResult<PyPointCloud> {
        let config = self.config(q, palm)?;
        let options = SurfaceOptions { count: SampleCount::Total(points), seed, contact_only, per_fingertip };
        let hand = &self.inner;
        guard(|| {
            py.detach(|| {
                let surface = HandSurface::sample(hand, &options)?;
                let mut posed = surface.posed_buffers(hand);
                surface.transform_into(hand, &config, &mut posed)?;
                dexplan_geometry::PointCloud::with_normals(posed.points, posed.normals)
            })
            .map(|inner| PyPointCloud { inner })
            .map_err(geometry_err)
        })
    }

    /// Joint-centre manipulability Q_h at `q` (thesis eq. 9.1): 0 with every joint mid-range, negative otherwise.
    fn joint_centre_manipulability(&self, q: Vec<f64>) -> PyResult<f64> {
        let config = self.config(Some(q), None)?;
        self.inner.robot().joint_centre_manipulability(config.q.as_slice()).map_err(geometry_err)
    }

    fn __repr__(&self) -> String {
        format!("Hand({:?}, dofs={})", self.inner.name(), self.inner.num_dofs())
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let me = slf.get();
        let args = (me.spec.0.clone(), me.spec.1.clone(), me.spec.2.clone()).into_pyobject(py)?;
        Ok((py.get_type::<Self>().into_any(), args))
    }
}

/// Names of the built-in hands.
#[pyfunction]
pub(crate) fn hand_names() -> Vec<&'static str> {
    builtin_hands().to_vec()
}
