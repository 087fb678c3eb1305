//! `dexplan.lift_test`: the simulated lift test of a grasp (thesis ch. 2-6
//! verified planned grasps in MuJoCo; dexplan-sim does it on rapier):
//! pre-grasp, approach, close, lift 10 cm, hold 2 s, optional shake, with a
//! picklable `LiftResult`.

use dexplan_geometry::robot::{HandConfig, HandModel};
use dexplan_sim::{
    CloseStrategy, Decomposition, LiftObject, LiftOutcome, LiftReport, LiftSettings, ObjectShape,
    PadSettings, Shake, SimError, Support, lift_test as sim_lift_test,
};
use nalgebra::{DVector, Isometry3};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::cloud::{PyMesh, PyPointCloud};
use crate::errors::{InternalError, ModelError, guard, invalid};
use crate::hand::PyHand;
use crate::pose::isometry_from_py;

/// Converts a simulator error to the matching Python exception.
fn sim_err(err: SimError) -> PyErr {
    match err {
        SimError::Robot { .. } | SimError::Geometry(_) => ModelError::new_err(err.to_string()),
        SimError::Invalid(_) | SimError::Object { .. } => invalid(err.to_string()),
        other => InternalError::new_err(other.to_string()),
    }
}

fn outcome_name(o: LiftOutcome) -> &'static str {
    match o {
        LiftOutcome::Held => "held",
        LiftOutcome::Slipped => "slipped",
        LiftOutcome::Dropped => "dropped",
    }
}

/// Result of `lift_test`: `outcome` ("held", "slipped" or "dropped"), `slip_distance` (m, object
/// motion relative to the palm from lift start to end), `object_rise` (m), `peak_contact_force` and
/// `peak_total_force` (N, normal forces between hand and object), `links_in_contact` at the end,
/// `steps`, `sim_time` and `wall_time` (s), and the pre-grasp the test chose: `approach_distance` (m
/// back along the approach axis), `approach_open_fraction` (extra opening as a fraction of each DOF's
/// range) and `approach_clear` (the straight approach was checked and stays out of the object).
#[pyclass(name = "LiftResult", module = "dexplan", frozen)]
#[derive(Clone)]
pub(crate) struct PyLiftResult {
    outcome: String,
    slip_distance: f64,
    object_rise: f64,
    peak_contact_force: f64,
    peak_total_force: f64,
    links_in_contact: usize,
    steps: u64,
    sim_time: f64,
    wall_time: f64,
    approach: (f64, f64, bool),
    pre_contact_motion: f64,
    substeps: usize,
}

impl From<&LiftReport> for PyLiftResult {
    fn from(r: &LiftReport) -> Self {
        Self {
            outcome: outcome_name(r.outcome).to_string(),
            slip_distance: r.slip_distance,
            object_rise: r.object_rise,
            peak_contact_force: r.peak_contact_force,
            peak_total_force: r.peak_total_force,
            links_in_contact: r.links_in_contact,
            steps: r.steps,
            sim_time: r.sim_time,
            wall_time: r.wall_time,
            approach: (r.approach.distance, r.approach.open_fraction, r.approach.clear),
            pre_contact_motion: r.pre_contact_motion,
            substeps: r.substeps,
        }
    }
}

type ResultState = (String, f64, f64, f64, f64, usize, u64, f64, f64, (f64, f64, bool), f64, usize);

#[pymethods]
impl PyLiftResult {
    /// "held", "slipped" or "dropped".
    #[getter]
    fn outcome(&self) -> String {
        self.outcome.clone()
    }
    /// Lifted and held within the slip tolerance.
    #[getter]
    fn held(&self) -> bool {
        self.outcome == "held"
    }
    /// Still in the hand but moved more than the slip tolerance.
    #[getter]
    fn slipped(&self) -> bool {
        self.outcome == "slipped"
    }
    /// Not in the hand at the end.
    #[getter]
    fn dropped(&self) -> bool {
        self.outcome == "dropped"
    }
    /// Object displacement relative to the palm from the start of the lift to the end (m).
    #[getter]
    fn slip_distance(&self) -> f64 {
        self.slip_distance
    }
    /// How far the object rose from the start of the lift (m).
    #[getter]
    fn object_rise(&self) -> f64 {
        self.object_rise
    }
    /// Largest single-contact normal force on the hand (N).
    #[getter]
    fn peak_contact_force(&self) -> f64 {
        self.peak_contact_force
    }
    /// Largest total normal force between hand and object (N).
    #[getter]
    fn peak_total_force(&self) -> f64 {
        self.peak_total_force
    }
    /// Hand links touching the object at the end.
    #[getter]
    fn links_in_contact(&self) -> usize {
        self.links_in_contact
    }
    /// Physics steps taken.
    #[getter]
    fn steps(&self) -> u64 {
        self.steps
    }
    /// Simulated time (s).
    #[getter]
    fn sim_time(&self) -> f64 {
        self.sim_time
    }
    /// Wall-clock time of the run (s).
    #[getter]
    fn wall_time(&self) -> f64 {
        self.wall_time
    }
    /// Pre-grasp back-off along the approach axis (m).
    #[getter]
    fn approach_distance(&self) -> f64 {
        self.approach.0
    }
    /// Pre-grasp opening beyond the plan, as a fraction of each DOF's range.
    #[getter]
    fn approach_open_fraction(&self) -> f64 {
        self.approach.1
    }
    /// Whether the straight approach was checked and keeps the hand out of the object and table.
    #[getter]
    fn approach_clear(&self) -> bool {
        self.approach.2
    }
    /// Largest displacement of the object before the hand first touched it (m; on a table: how far
    /// it settled or was pushed by the table).
    #[getter]
    fn pre_contact_motion(&self) -> f64 {
        self.pre_contact_motion
    }
    /// Solver substeps per physics step the test ran with (more for a light object squeezed hard).
    #[getter]
    fn substeps(&self) -> usize {
        self.substeps
    }
    fn __repr__(&self) -> String {
        format!(
            "LiftResult(outcome={:?}, slip_distance={:.5}, object_rise={:.4}, peak_total_force={:.2})",
            self.outcome, self.slip_distance, self.object_rise, self.peak_total_force
        )
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let r = slf.get();
        let state: ResultState = (
            r.outcome.clone(),
            r.slip_distance,
            r.object_rise,
            r.peak_contact_force,
            r.peak_total_force,
            r.links_in_contact,
            r.steps,
            r.sim_time,
            r.wall_time,
            r.approach,
            r.pre_contact_motion,
            r.substeps,
        );
        let ctor = py.import("dexplan._dexplan")?.getattr("_lift_result_from_state")?;
        Ok((ctor, (state,).into_pyobject(py)?))
    }
}

/// Rebuilds a lift result (used by pickling).
#[pyfunction]
pub(crate) fn _lift_result_from_state(state: ResultState) -> PyResult<PyLiftResult> {
    let (
        outcome,
        slip_distance,
        object_rise,
        peak_contact_force,
        peak_total_force,
        links,
        steps,
        sim,
        wall,
        approach,
        pre_contact_motion,
        substeps,
    ) = state;
    if !["held", "slipped", "dropped"].contains(&outcome.as_str()) {
        return Err(invalid(format!("lift result: unknown outcome {outcome:?}")));
    }
    Ok(PyLiftResult {
        outcome,
        slip_distance,
        object_rise,
        peak_contact_force,
        peak_total_force,
        links_in_contact: links,
        steps,
        sim_time: sim,
        wall_time: wall,
        approach,
        pre_contact_motion,
        substeps,
    })
}

pub(crate) fn hand_arg(hand: &Bound<'_, PyAny>) -> PyResult<HandModel> {
    match hand.cast::<PyHand>() {
        Ok(h) => Ok(h.get().inner.clone()),
        Err(_) => {
            PyHand::load(&hand.extract::<String>().map_err(|_| invalid("hand: a Hand or a name/path"))?)
        }
    }
}

/// The grasp configuration: a `Grasp` (or anything with `palm` and `q`), or a 4x4 palm pose with `q`.
pub(crate) fn config_arg(
    hand: &HandModel,
    grasp: &Bound<'_, PyAny>,
    q: Option<Vec<f64>>,
) -> PyResult<HandConfig> {
    let (palm, q) = match (grasp.hasattr("palm")?, q) {
        (true, None) => {
            (isometry_from_py(&grasp.getattr("palm")?, "grasp.palm")?, grasp.getattr("q")?.extract()?)
        }
        (true, Some(_)) => return Err(invalid("q: give q only with a 4x4 palm pose, not with a Grasp")),
        (false, Some(q)) => (isometry_from_py(grasp, "palm")?, q),
        (false, None) => return Err(invalid("grasp: a Grasp, or a 4x4 palm pose together with q")),
    };
    let q: Vec<f64> = q;
    if q.len() != hand.num_dofs() || q.iter().any(|v| !v.is_finite()) {
        return Err(invalid(format!(
            "q: hand {} has {} actuated DOFs, got {} values (all must be finite)",
            hand.name(),
            hand.num_dofs(),
            q.len()
        )));
    }
    Ok(HandConfig { palm, q: DVector::from_vec(q) })
}

fn object_arg(object: &Bound<'_, PyAny>, decomposition: &str) -> PyResult<ObjectShape> {
    let decomposition = match decomposition {
        "auto" => Decomposition::Auto { resolution: 64 },
        "hull" => Decomposition::ConvexHull,
        "vhacd" => Decomposition::Vhacd { resolution: 32 },
        other => {
            return Err(invalid(format!("decomposition must be 'auto', 'hull' or 'vhacd', got {other:?}")));
        }
    };
    let shape = if let Ok(m) = object.cast::<PyMesh>() {
        ObjectShape::from_mesh(&m.get().inner, decomposition, "object")
    } else if let Ok(c) = object.cast::<PyPointCloud>() {
        ObjectShape::from_cloud(&c.get().inner, None, "object")
    } else {
        let points = crate::arrays::points_from_py(object, "object")?;
        ObjectShape::hull(&points, "object")
    };
    shape.map_err(sim_err)
}

/// Lift-tests one grasp of `hand` (a `Hand`, built-in name or URDF path) on `object` in the rapier
/// simulator, in the frame the grasp was planned in.
///
/// `grasp` is a `Grasp` from `plan`, or a 4x4 palm pose with the actuated joint values `q`. `object`
/// is a `Mesh` (convex pieces by `decomposition`: "auto" = hull when convex else VHACD, "hull",
/// "vhacd"), a `PointCloud` or an (N, 3) array (convex hull). The test: pre-grasp up to 4 cm back along
/// the approach axis with the fingers opened (shortened until the straight approach is
/// collision-free), approach, close (`strategy` "position": targets beyond the
/// plan, or "torque": half the effort limits), lift 10 cm, hold 2 s (with `shake`: 5 mm at 3 Hz for
/// 1 s). `support` "floating" holds the object still (gravity off) until the fingers have closed;
/// "table" rests it on a table under gravity while the hand approaches and closes. `contacts` "soft":
/// the pads' Hertz contact patches resist twisting (soft-finger); "point": rigid point contacts.
/// `clear_approach=False` skips the approach check and always starts 4 cm back, 35% open.
/// `grip_force` (N) caps the force each fingertip is pushed with (a DOF's URDF effort is lowered to
/// it times the DOF's lever; vendor URDFs often carry placeholder efforts); 0 keeps the URDF's.
/// Deterministic; releases the GIL.
// The `grip_force` default above is the simulator's.
const _: () = assert!(dexplan_sim::lift::MAX_FINGERTIP_FORCE == 100.0);
#[pyfunction]
#[pyo3(signature = (hand, grasp, object, q=None, mass=0.1, friction=0.8, strategy="position", support="floating", shake=false, decomposition="auto", clear_approach=true, contacts="soft", grip_force=100.0))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn lift_test(
    py: Python<'_>,
    hand: &Bound<'_, PyAny>,
    grasp: &Bound<'_, PyAny>,
    object: &Bound<'_, PyAny>,
    q: Option<Vec<f64>>,
    mass: f64,
    friction: f64,
    strategy: &str,
    support: &str,
    shake: bool,
    decomposition: &str,
    clear_approach: bool,
    contacts: &str,
    grip_force: f64,
) -> PyResult<PyLiftResult> {
    let hand = hand_arg(hand)?;
    let config = config_arg(&hand, grasp, q)?;
    let shape = object_arg(object, decomposition)?;
    if !(friction.is_finite() && friction >= 0.0) {
        return Err(invalid(format!("friction must be >= 0, got {friction}")));
    }
    let mut settings = LiftSettings {
        object_mass: mass,
        strategy: match strategy {
            "position" => CloseStrategy::Position { squeeze: 0.3 },
            "torque" => CloseStrategy::Torque { fraction: 0.5 },
            other => return Err(invalid(format!("strategy must be 'position' or 'torque', got {other:?}"))),
        },
        support: match support {
            "floating" => Support::Floating,
            "table" => Support::Table,
            other => return Err(invalid(format!("support must be 'floating' or 'table', got {other:?}"))),
        },
        shake: shake.then_some(Shake { amplitude: 0.005, frequency: 3.0, duration: 1.0 }),
        clear_approach,
        ..LiftSettings::default()
    };
    settings.object_material.friction = friction;
    if !(grip_force.is_finite() && grip_force >= 0.0) {
        return Err(invalid(format!("grip_force must be >= 0, got {grip_force}")));
    }
    settings.hand.max_fingertip_force = (grip_force > 0.0).then_some(grip_force);
    match contacts {
        "soft" => {}
        "point" => settings.hand.pads = PadSettings { modulus: None },
        other => return Err(invalid(format!("contacts must be 'soft' or 'point', got {other:?}"))),
    }
    let object = LiftObject { name: "object".into(), shape, pose: Isometry3::identity() };
    let report =
        guard(|| py.detach(|| sim_lift_test(&hand, &config, &object, &settings, None)).map_err(sim_err))?;
    Ok(PyLiftResult::from(&report))
}
