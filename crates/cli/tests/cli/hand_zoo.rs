//! End-to-end tests of the gripper zoo and of vendor-style URDFs in the CLI:
//! `hand list/check`, `--write-sidecar` round trips, `--package-path` and
//! `ROS_PACKAGE_PATH` on plan/verify/quality/hand, xacro and missing meshes.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use crate::common::{assert_ok, dexplan, stderr};

fn assets() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/hands")
}

/// Runs `dexplan args...` in `dir` with `ROS_PACKAGE_PATH` set to `ros` (or unset).
fn dexplan_env(args: &[&str], dir: &Path, ros: Option<&Path>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_dexplan"));
    c.args(args).current_dir(dir).env_remove("ROS_PACKAGE_PATH");
    if let Some(r) = ros {
        c.env("ROS_PACKAGE_PATH", r);
    }
    c.output().expect("binary runs")
}

fn json(out: &Output) -> serde_json::Value {
    assert_ok(out);
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

fn assert_input_error(out: &Output, needle: &str) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    assert!(err.contains(needle), "{needle:?} not in {err:?}");
}

/// A sphere of `radius` sampled to 2,000 points, as `name` in `d`.
fn sphere_cloud(d: &Path, radius: &str, name: &str) {
    let stl = format!("{name}.stl");
    let r = format!("radius={radius}");
    assert_ok(&dexplan(&["object", "gen", "sphere", "--param", &r, "--out", &stl], d));
    assert_ok(&dexplan(&["cloud", "sample", &stl, "-n", "2000", "--out", name], d));
}

#[test]
fn hand_list_and_check_know_the_zoo() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let out = dexplan(&["hand", "list"], d);
    assert_ok(&out);
    let list = String::from_utf8_lossy(&out.stdout);
    for name in ["zoo/thesis-curved", "zoo/flat-2f85", "zoo/franka-hand", "zoo/independent-jaws"] {
        assert!(list.contains(name), "{name} not in {list}");
    }
    let v = json(&dexplan(&["hand", "check", "zoo/flat-2f85", "--json"], d));
    assert_eq!(v["schema"], "dexplan.hand-check/1");
    assert_eq!(v["fingers"].as_array().unwrap().len(), 2);
    assert_eq!(v["not_fingers"].as_array().unwrap().len(), 2);
    let range = &v["opening_range_m"];
    assert!((range["max"].as_f64().unwrap() - 0.085).abs() < 1e-3, "{range}");
    assert!(range["min"].as_f64().unwrap() < 1e-3 && range["open_at"] == "lower", "{range}");
    assert_eq!(v["couplings"].as_array().unwrap().len(), 5);
    assert!(v["warnings"][0].as_str().unwrap().contains("drake:"));
    // The text report names what it guessed.
    let out = dexplan(&["hand", "check", "zoo/flat-2f85"], d);
    assert_ok(&out);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("opening range: 0.") && text.contains("8.50 cm") && text.contains("not a finger"));
    assert!(stderr(&out).contains("warning: ignored URDF extensions"), "{}", stderr(&out));
}

#[test]
fn written_sidecar_reloads_to_the_same_hand_and_is_not_overwritten() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let urdf = assets().join("zoo/flat-2f85.urdf");
    let urdf = urdf.to_str().unwrap();
    let first = json(&dexplan(&["hand", "check", urdf, "--json", "--write-sidecar", "s.toml"], d));
    let again = json(&dexplan(&["hand", "check", urdf, "--sidecar", "s.toml", "--json"], d));
    for key in ["fingers", "pads", "dofs", "couplings", "palm", "initial_q"] {
        assert_eq!(first[key], again[key], "{key}");
    }
    let close = |a: &serde_json::Value, b: &serde_json::Value| {
        let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
        (a - b).abs() < 1e-12
    };
    assert!(close(&first["opening_range_m"]["max"], &again["opening_range_m"]["max"]));
    assert_eq!(again["guessed"]["fingers"], false);
    let out = dexplan(&["hand", "check", urdf, "--write-sidecar", "s.toml"], d);
    assert_input_error(&out, "s.toml");
    assert_ok(&dexplan(&["hand", "check", urdf, "--write-sidecar", "s.toml", "--force"], d));
}

#[test]
fn plan_runs_on_every_zoo_hand() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    sphere_cloud(d, "0.02", "s4.ply");
    sphere_cloud(d, "0.01", "s2.ply");
    for (hand, cloud) in [
        ("zoo/thesis-curved", "s2.ply"),
        ("zoo/flat-2f85", "s4.ply"),
        ("zoo/franka-hand", "s4.ply"),
        ("zoo/independent-jaws", "s4.ply"),
    ] {
        let out_file = format!("{}.json", hand.replace('/', "_"));
        let out =
            dexplan(&["plan", "--hand", hand, "--cloud", cloud, "--samples", "6", "--out", &out_file], d);
        // The loader and ISF accept every zoo hand; how many samples end collision-free is the
        // planner's business (then its diagnosis, not a loader error, is the message).
        if !out.status.success() {
            assert_input_error(&out, "samples collide");
            continue;
        }
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join(&out_file)).unwrap()).unwrap();
        assert_eq!(v["hand"], hand.trim_start_matches("zoo/"), "{hand}");
        assert_eq!(v["grasps"].as_array().unwrap().len(), 6, "{hand}");
    }
    // The coupled gripper needs its sidecar: without it ISF refuses the 2 DOFs.
    let jaws = assets().join("zoo/independent-jaws.urdf");
    std::fs::copy(&jaws, d.join("jaws.urdf")).unwrap();
    let out = dexplan(
        &["plan", "--hand", "jaws.urdf", "--cloud", "s4.ply", "--samples", "6", "--out", "j.json"],
        d,
    );
    assert_input_error(&out, "1-DOF");
    let side = assets().join("zoo/independent-jaws.toml");
    let args = ["plan", "--hand", "jaws.urdf", "--sidecar", side.to_str().unwrap(), "--cloud", "s4.ply"];
    let out = dexplan(&[&args[..], &["--samples", "6", "--out", "j.json"]].concat(), d);
    assert!(out.status.success() || stderr(&out).contains("samples collide"), "{}", stderr(&out));
}

#[test]
fn package_path_and_ros_package_path_work_on_every_command() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    // The thesis-curved URDF outside its package: its package://zoo/ collision mesh is not found.
    std::fs::copy(assets().join("zoo/thesis-curved.urdf"), d.join("g.urdf")).unwrap();
    let pkg = assets();
    let pkg_s = pkg.to_str().unwrap();
    let out = dexplan_env(&["hand", "info", "g.urdf"], d, None);
    assert_input_error(&out, "package://zoo/meshes/thesis-curved-fingertip.obj");
    assert_ok(&dexplan_env(&["hand", "info", "g.urdf", "--package-path", pkg_s], d, None));
    assert_ok(&dexplan_env(&["hand", "check", "g.urdf"], d, Some(&pkg)));
    assert_ok(&dexplan_env(&["hand", "fk", "g.urdf"], d, Some(&pkg)));
    let make =
        ["object", "gen", "cylinder", "--param", "radius=0.01", "--param", "height=0.05", "--out", "c.stl"];
    assert_ok(&dexplan(&make, d));
    assert_ok(&dexplan(&["cloud", "sample", "c.stl", "-n", "1500", "--out", "s2.ply"], d));
    let plan = ["plan", "--hand", "g.urdf", "--cloud", "s2.ply", "--samples", "12", "--out", "g.json"];
    assert_input_error(&dexplan_env(&plan, d, None), "thesis-curved-fingertip.obj");
    assert_ok(&dexplan_env(&[&plan[..], &["--package-path", pkg_s]].concat(), d, None));
    let verify =
        ["verify", "--hand", "g.urdf", "--object", "c.stl", "--grasps", "g.json", "--max-grasps", "1"];
    assert_input_error(&dexplan_env(&verify, d, None), "thesis-curved-fingertip.obj");
    assert_ok(&dexplan_env(&verify, d, Some(&pkg)));
    let quality = ["quality", "--hand", "g.urdf", "--cloud", "s2.ply", "--grasps", "g.json"];
    assert_input_error(&dexplan_env(&quality, d, None), "thesis-curved-fingertip.obj");
    assert_ok(&dexplan_env(&quality, d, Some(&pkg)));
    assert_ok(&dexplan_env(&[&quality[..], &["--package-path", pkg_s]].concat(), d, None));
}

#[test]
fn xacro_and_missing_meshes_are_reported() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::write(d.join("g.urdf.xacro"), "<robot name='g' xmlns:xacro='http://www.ros.org/wiki/xacro'/>")
        .unwrap();
    let out = dexplan(&["hand", "info", "g.urdf.xacro"], d);
    assert_input_error(&out, "xacro g.urdf.xacro > g.urdf");
    assert_eq!(stderr(&out).lines().count(), 1, "{}", stderr(&out));
    std::fs::write(
        d.join("v.urdf"),
        r#"<robot name="v"><link name="a"><visual><geometry><mesh filename="body.dae"/></geometry></visual>
           <collision><geometry><box size="0.05 0.05 0.05"/></geometry></collision></link>
           <link name="b"><collision><geometry><box size="0.01 0.01 0.04"/></geometry></collision></link>
           <joint name="j" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/>
           <limit lower="0" upper="0.02" effort="1" velocity="1"/></joint></robot>"#,
    )
    .unwrap();
    let out = dexplan(&["hand", "info", "v.urdf"], d);
    assert_ok(&out);
    assert!(stderr(&out).contains("warning:") && stderr(&out).contains("body.dae"), "{}", stderr(&out));
    std::fs::write(
        d.join("c.urdf"),
        r#"<robot name="c"><link name="a"><collision><geometry><mesh filename="pad.stl"/></geometry></collision></link></robot>"#,
    )
    .unwrap();
    assert_input_error(&dexplan(&["hand", "info", "c.urdf"], d), "pad.stl");
}

/// Writes `o.stl` (the random object `seed`), `o.ply` (2500 points, cloud seed 1) and `g.json` (the
/// 2F-85-class gripper's plan with `samples` samples, planner seed 1) into `d`.
fn plan_flat_2f85_on_random_object(d: &std::path::Path, seed: &str, samples: &str) {
    let seed = format!("seed={seed}");
    assert_ok(&dexplan(&["object", "gen", "random", "--param", &seed, "--out", "o.stl"], d));
    assert_ok(&dexplan(&["cloud", "sample", "o.stl", "-n", "2500", "--seed", "1", "--out", "o.ply"], d));
    let plan = ["plan", "--hand", "zoo/flat-2f85", "--cloud", "o.ply", "--samples", samples, "--seed", "1"];
    assert_ok(&dexplan(&[&plan[..], &["--out", "g.json"]].concat(), d));
}

/// `dexplan verify --json` of the first `max_grasps` valid grasps of `g.json` on `o.stl` at `mass` kg.
fn verify_flat_2f85(
    d: &std::path::Path,
    max_grasps: &str,
    mass: &str,
    extra: &[&str],
) -> std::process::Output {
    let args = [
        "verify",
        "--hand",
        "zoo/flat-2f85",
        "--object",
        "o.stl",
        "--grasps",
        "g.json",
        "--valid-only",
        "--max-grasps",
        max_grasps,
        "--mass",
        mass,
        "--json",
    ];
    dexplan(&[&args[..], extra].concat(), d)
}

/// Regression: the 2F-85-class gripper's URDF effort (235 N m at the knuckle, about 4 kN at the
/// pads) squeezed objects out of the simulator, so its valid grasps dropped (35 of 661 held in
/// `bench grasp`). The lift test now caps each fingertip's force (`--grip-force`, 100 N).
#[test]
fn flat_2f85_grasps_hold_under_the_grip_force_limit() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    plan_flat_2f85_on_random_object(d, "10003", "12");
    let r = json(&verify_flat_2f85(d, "3", "0.05", &[]));
    assert_eq!(r["valid"], 3, "{r}");
    // Measured: 3 of 3 (and 8 of 8 over the first eight); without the limit 0 of 8.
    assert!(r["valid_held"].as_u64().unwrap() >= 2, "{r}");
    let bad = verify_flat_2f85(d, "3", "0.05", &["--grip-force=-1"]);
    assert_input_error(&bad, "--grip-force");
}

/// Regression: a 5 g object squeezed with 200 N by the 2F-85-class gripper was shaken loose or
/// ejected by the solver in most lift tests at the default 3 substeps (1 of these 6 held); the lift
/// test now gives light, hard-squeezed objects more substeps (`dexplan_sim::solver_budget`).
#[test]
fn light_objects_squeezed_hard_hold_with_more_solver_substeps() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    plan_flat_2f85_on_random_object(d, "10011", "60");
    let verify = |mass: &str| json(&verify_flat_2f85(d, "6", mass, &[]));
    let light = verify("0.005");
    assert_eq!(light["valid"], 6, "{light}");
    // Measured: 6 of 6 (1 of 6 at 3 substeps).
    assert!(light["valid_held"].as_u64().unwrap() >= 5, "{light}");
    for r in light["results"].as_array().unwrap() {
        assert_eq!(r["substeps"], 12, "{r}");
    }
    // A heavy object keeps the default substeps.
    let heavy = verify("0.5");
    for r in heavy["results"].as_array().unwrap().iter().take(1) {
        assert_eq!(r["substeps"], 3, "{r}");
    }
}
