//! Python bindings of dexplan (`import dexplan`): a thin layer of conversions
//! between numpy arrays and the Rust crates, with docstrings. Long calls
//! release the GIL; every error is a `dexplan.DexplanError` subclass.

mod arrays;
mod assembly;
mod cloud;
mod errors;
mod explorer;
mod gait;
mod geometry_fns;
mod hand;
mod lti;
mod manip_run;
mod nn;
mod plan;
mod pose;
mod quality;
mod ranking;
mod register;
mod sim;
mod split;
mod trajectory;
mod view;

use pyo3::prelude::*;

/// Native core of the `dexplan` package; use `import dexplan` instead.
#[pymodule]
fn _dexplan(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    m.add_class::<cloud::PyPointCloud>()?;
    m.add_class::<cloud::PyMesh>()?;
    m.add_class::<hand::PyHand>()?;
    m.add_function(wrap_pyfunction!(hand::hand_names, m)?)?;
    m.add_function(wrap_pyfunction!(quality::grasp_quality, m)?)?;
    m.add_function(wrap_pyfunction!(quality::evaluate_grasps, m)?)?;
    m.add_class::<plan::PyGrasp>()?;
    m.add_class::<plan::PyPlanResult>()?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_function(wrap_pyfunction!(split::split, m)?)?;
    m.add_function(wrap_pyfunction!(trajectory::trajectory, m)?)?;
    m.add_function(wrap_pyfunction!(ranking::rank_grasps, m)?)?;
    m.add_function(wrap_pyfunction!(ranking::centre_of_mass, m)?)?;
    m.add_function(wrap_pyfunction!(register::register, m)?)?;
    m.add_function(wrap_pyfunction!(plan::_grasp_from_json, m)?)?;
    m.add_function(wrap_pyfunction!(plan::_plan_result_from_json, m)?)?;
    m.add_class::<sim::PyLiftResult>()?;
    m.add_function(wrap_pyfunction!(sim::lift_test, m)?)?;
    m.add_function(wrap_pyfunction!(sim::_lift_result_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(view::view_html, m)?)?;
    m.add_class::<nn::PyMlp>()?;
    m.add_class::<assembly::PyInsertionEnv>()?;
    m.add_function(wrap_pyfunction!(assembly::assembly_train, m)?)?;
    m.add_function(wrap_pyfunction!(assembly::assembly_evaluate, m)?)?;
    use geometry_fns as g;
    m.add_function(wrap_pyfunction!(g::read_cloud, m)?)?;
    m.add_function(wrap_pyfunction!(g::write_cloud, m)?)?;
    m.add_function(wrap_pyfunction!(g::read_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(g::write_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(g::estimate_normals, m)?)?;
    m.add_function(wrap_pyfunction!(g::voxel_downsample, m)?)?;
    m.add_function(wrap_pyfunction!(g::remove_outliers, m)?)?;
    m.add_function(wrap_pyfunction!(g::segment_plane, m)?)?;
    m.add_function(wrap_pyfunction!(g::kmeans, m)?)?;
    m.add_function(wrap_pyfunction!(g::dbscan, m)?)?;
    m.add_function(wrap_pyfunction!(g::object_names, m)?)?;
    m.add_function(wrap_pyfunction!(g::make_object, m)?)?;
    m.add_function(wrap_pyfunction!(g::scan, m)?)?;
    lti::register(m)?;
    m.add_class::<lti::PyStateSpace>()?;
    m.add_function(wrap_pyfunction!(lti::c2d, m)?)?;
    m.add_function(wrap_pyfunction!(lti::hinf_norm, m)?)?;
    m.add_function(wrap_pyfunction!(lti::hinfsyn, m)?)?;
    m.add_function(wrap_pyfunction!(lti::care, m)?)?;
    m.add_function(wrap_pyfunction!(lti::lqr, m)?)?;
    m.add_function(wrap_pyfunction!(lti::rmc_synth, m)?)?;
    m.add_function(wrap_pyfunction!(gait::gait_step, m)?)?;
    m.add_function(wrap_pyfunction!(gait::gait_run, m)?)?;
    m.add_function(wrap_pyfunction!(manip_run::manip_run, m)?)?;
    Ok(())
}
