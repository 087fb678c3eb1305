//! End-to-end tests of `dexplan plan` and `dexplan register` on real files.

use std::process::Output;

use crate::common::{assert_ok, dexplan, stderr};

fn assert_input_error(out: &Output, needle: &str) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    assert!(
        err.lines().last().unwrap_or("").starts_with("error: ") && err.contains(needle),
        "{needle:?} not in {err:?}"
    );
}

/// Writes `cyl.ply` in `d`: `points` samples of a 2 cm cylinder, 5 cm long.
fn cylinder_cloud(d: &std::path::Path, points: &str) {
    let make =
        ["object", "gen", "cylinder", "--param", "radius=0.01", "--param", "height=0.05", "--out", "cyl.stl"];
    assert_ok(&dexplan(&make, d));
    assert_ok(&dexplan(&["cloud", "sample", "cyl.stl", "-n", points, "--out", "cyl.ply"], d));
}

#[test]
fn plan_a_2cm_cylinder_end_to_end() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    cylinder_cloud(d, "1500");
    let args =
        ["plan", "--hand", "parallel-curved", "--cloud", "cyl.ply", "--method", "isf", "--samples", "12"];
    let mut one = args.to_vec();
    one.extend(["--threads", "1", "--out", "g1.json"]);
    assert_ok(&dexplan(&one, d));
    let text = std::fs::read_to_string(d.join("g1.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["schema"], "dexplan.grasps/1");
    assert_eq!(json["hand"], "parallel-curved");
    let grasps = json["grasps"].as_array().unwrap();
    assert_eq!(grasps.len(), 12);
    assert!(grasps.iter().any(|g| g["collision"] == false), "no collision-free grasp");
    let w = grasps[0]["width"].as_f64().unwrap();
    assert!((w - 0.02).abs() < 2e-3, "width {w}");
    // Same result at 2 threads; no overwrite without --force.
    let mut two = args.to_vec();
    two.extend(["--threads", "2", "--out", "g1.json"]);
    assert_eq!(dexplan(&two, d).status.code(), Some(2));
    two.push("--force");
    assert_ok(&dexplan(&two, d));
    assert_eq!(std::fs::read_to_string(d.join("g1.json")).unwrap(), text);
}

#[test]
fn plan_orders_by_the_physical_ranking_unless_asked_for_fitting_error() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    cylinder_cloud(d, "1200");
    let plan = ["plan", "--hand", "parallel-curved", "--cloud", "cyl.ply", "--samples", "12"];
    let valid = |file: &str| -> Vec<serde_json::Value> {
        let text = std::fs::read_to_string(d.join(file)).unwrap();
        let json: serde_json::Value = serde_json::from_str(&text).unwrap();
        json["grasps"].as_array().unwrap().iter().filter(|g| g["collision"] == false).cloned().collect()
    };
    let out = dexplan(&[&plan[..], &["--out", "ranked.json"]].concat(), d);
    assert_ok(&out);
    assert!(stderr(&out).contains("ms ranking; best: score"), "{}", stderr(&out));
    assert_ok(&dexplan(&[&plan[..], &["--order", "fit", "--out", "fit.json"]].concat(), d));
    let (ranked, fit) = (valid("ranked.json"), valid("fit.json"));
    let scores: Vec<f64> = ranked.iter().filter_map(|g| g["ranking"]["score"].as_f64()).collect();
    assert!(scores.len() >= 4 && scores.windows(2).all(|w| w[0] >= w[1]), "{scores:?}");
    assert!(fit.iter().all(|g| g.get("ranking").is_none()));
    let errors: Vec<f64> = fit.iter().map(|g| g["fitting_error"].as_f64().unwrap()).collect();
    assert!(errors.windows(2).all(|w| w[0] <= w[1]), "{errors:?}");
    // The same valid grasps, reordered.
    let key = |g: &serde_json::Value| g["fitting_error"].as_f64().unwrap().to_bits();
    let (mut a, mut b): (Vec<u64>, Vec<u64>) =
        (ranked.iter().map(key).collect(), fit.iter().map(key).collect());
    a.sort_unstable();
    b.sort_unstable();
    assert_eq!(a, b);
    let bad = dexplan(&[&plan[..], &["--gravity", "0,-9.81", "--out", "x.json"]].concat(), d);
    assert_eq!(bad.status.code(), Some(2), "{}", stderr(&bad));
    assert!(stderr(&bad).contains("x,y,z"), "{}", stderr(&bad));
}

#[test]
fn plan_quality_stores_the_metrics_dexplan_quality_reports() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    cylinder_cloud(d, "1200");
    // Fitting-error order: the best fit of a thin cylinder is a 2-pad grasp across its side.
    let plan = [
        "plan",
        "--hand",
        "parallel-curved",
        "--cloud",
        "cyl.ply",
        "--samples",
        "8",
        "--quality",
        "--order",
        "fit",
    ];
    let out = dexplan(&[&plan[..], &["--out", "g.json"]].concat(), d);
    assert_ok(&out);
    assert!(stderr(&out).contains("best grasp quality:"), "{}", stderr(&out));
    let planned: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("g.json")).unwrap()).unwrap();
    let args = ["quality", "--hand", "parallel-curved", "--cloud", "cyl.ply", "--grasps", "g.json", "--json"];
    let report = dexplan(&args, d);
    assert_ok(&report);
    let report: serde_json::Value = serde_json::from_slice(&report.stdout).unwrap();
    let (grasps, rows) = (planned["grasps"].as_array().unwrap(), report["grasps"].as_array().unwrap());
    let mut evaluated = 0;
    for (g, row) in grasps.iter().zip(rows) {
        let valid = g["collision"] == false
            && g["contacts"].as_array().unwrap().iter().all(|c| c["points"].as_array().unwrap().len() >= 3);
        let Some(q) = g.get("quality") else {
            assert!(!valid, "a valid grasp without quality: {g}");
            continue;
        };
        assert!(valid, "quality on an invalid grasp: {g}");
        evaluated += 1;
        for key in [
            "contacts",
            "epsilon",
            "volume",
            "force_closure",
            "force_closure_exact",
            "q_vol",
            "isotropy",
            "q_gsp",
        ] {
            assert_eq!(q[key], row[key], "{key}");
        }
    }
    // A 2-pad grasp of a thin cylinder holds in force closure.
    assert!(evaluated >= 4 && grasps[0]["quality"]["force_closure"] == true, "{evaluated} {}", grasps[0]);
    // Without --quality the file has no quality.
    assert_ok(&dexplan(&[&plan[..7], &["--out", "plain.json"]].concat(), d));
    assert!(!std::fs::read_to_string(d.join("plain.json")).unwrap().contains("quality"));
}

#[test]
fn plan_reads_isf_settings_from_toml_and_flags_override() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    cylinder_cloud(d, "800");
    std::fs::write(d.join("isf.toml"), "samples = 9\ngamma = 0.3\nbatch_size = 3\nlevels = 3\n").unwrap();
    let plan = |extra: &[&str], out: &str| {
        let mut args = vec!["plan", "--hand", "parallel-curved", "--cloud", "cyl.ply", "--out", out];
        args.extend_from_slice(extra);
        dexplan(&args, d)
    };
    assert_ok(&plan(&["--config", "isf.toml"], "a.json"));
    let a: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("a.json")).unwrap()).unwrap();
    let s = &a["settings"];
    assert_eq!(
        (s["samples"].as_u64(), s["batch_size"].as_u64(), s["levels"].as_u64()),
        (Some(9), Some(3), Some(3))
    );
    assert_eq!(
        (s["gamma"].as_f64(), s["seed"].as_u64()),
        (Some(0.3), Some(1)),
        "unset seed keeps the CLI default"
    );
    assert_eq!(a["grasps"].as_array().unwrap().len(), 9);
    // Flags override the file.
    assert_ok(&plan(&["--config", "isf.toml", "--samples", "4", "--seed", "7"], "b.json"));
    let b: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("b.json")).unwrap()).unwrap();
    assert_eq!((b["settings"]["samples"].as_u64(), b["settings"]["seed"].as_u64()), (Some(4), Some(7)));
    assert_eq!(b["settings"]["gamma"].as_f64(), Some(0.3));
    // Typos, malformed files and impossible values are bad input naming the file.
    std::fs::write(d.join("typo.toml"), "gamam = 0.3\n").unwrap();
    assert_input_error(&plan(&["--config", "typo.toml"], "c.json"), "typo.toml: unknown setting \"gamam\"");
    std::fs::write(d.join("bad.toml"), "samples = 9\nalpha = [\n").unwrap();
    assert_input_error(&plan(&["--config", "bad.toml"], "c.json"), "bad.toml: line");
    std::fs::write(d.join("zero.toml"), "levels = 0\n").unwrap();
    assert_input_error(&plan(&["--config", "zero.toml"], "c.json"), "zero.toml");
    assert_input_error(&plan(&["--config", "missing.toml"], "c.json"), "missing.toml: cannot read");
}

#[test]
fn plan_errors_are_clear() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    // A 10 cm ball does not fit a 1-3 cm gripper (a cube can: the curved pads pinch its edges).
    // With the exact pad shapes a rare pinch of a cap at full opening is collision-free (1 of 60
    // samples); the 6 samples here find none.
    let make = ["object", "gen", "sphere", "--param", "radius=0.05", "--out", "b.stl"];
    assert_ok(&dexplan(&make, d));
    assert_ok(&dexplan(&["cloud", "sample", "b.stl", "-n", "1000", "--out", "b.ply"], d));
    // Good input, nothing valid: exit 3, and the file holds every sample with its reason.
    let out = dexplan(
        &["plan", "--hand", "parallel-curved", "--cloud", "b.ply", "--samples", "6", "--out", "g.json"],
        d,
    );
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("opens at most 3.0 cm") && stderr(&out).contains("g.json"),
        "{}",
        stderr(&out)
    );
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("g.json")).unwrap()).unwrap();
    assert!(file["diagnosis"].as_str().unwrap().contains("no valid grasp among 6 samples"), "{file}");
    let grasps = file["grasps"].as_array().unwrap();
    assert_eq!(grasps.len(), 6);
    assert!(grasps.iter().all(|g| g["rejected"].as_str().is_some_and(|r| !r.is_empty())), "{file}");
    // It reads back like any grasps file (quality, verify, render, view take it).
    let q = dexplan(
        &["quality", "--hand", "parallel-curved", "--cloud", "b.ply", "--grasps", "g.json", "--json"],
        d,
    );
    assert_ok(&q);
    let render =
        ["plan", "--hand", "parallel-curved", "--cloud", "b.ply", "--samples", "6", "--out", "g2.json"];
    let out = dexplan(&[&render[..], &["--render", "rejected.png", "--top", "2"]].concat(), d);
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    assert!(d.join("rejected.png").exists() && stderr(&out).contains("rejected samples"), "{}", stderr(&out));
    // --help documents the exit codes.
    let help = dexplan(&["plan", "--help"], d);
    assert!(String::from_utf8_lossy(&help.stdout).contains("3 planned, but no valid grasp"));
    let out = dexplan(&["plan", "--hand", "no-such-hand", "--cloud", "b.ply", "--out", "g3.json"], d);
    assert_input_error(&out, "no-such-hand");
    let out = dexplan(&["plan", "--hand", "barrett-bh8-282", "--cloud", "b.ply", "--out", "g3.json"], d);
    assert_input_error(&out, "1-DOF");
}

#[test]
fn register_recovers_a_shift() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let make = [
        "object", "gen", "box", "--param", "x=0.04", "--param", "y=0.06", "--param", "z=0.08", "--out",
        "b.stl",
    ];
    assert_ok(&dexplan(&make, d));
    assert_ok(&dexplan(&["cloud", "sample", "b.stl", "-n", "3000", "--out", "t.ply"], d));
    // Source: the same cloud shifted by 3 mm along x (ASCII XYZ written by hand).
    assert_ok(&dexplan(&["cloud", "sample", "b.stl", "-n", "2000", "--out", "s.xyz"], d));
    let shifted: String = std::fs::read_to_string(d.join("s.xyz"))
        .unwrap()
        .lines()
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            format!("{} {} {}\n", v[0] + 0.003, v[1], v[2])
        })
        .collect();
    std::fs::write(d.join("s2.xyz"), shifted).unwrap();
    let out = dexplan(&["register", "--source", "s2.xyz", "--target", "t.ply", "--out", "a.ply"], d);
    assert_ok(&out);
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let rmse: f64 = text
        .lines()
        .find(|l| l.starts_with("rmse:"))
        .unwrap()
        .split_whitespace()
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    assert!(rmse < 5e-4, "{text}");
    let tx: f64 = text
        .lines()
        .find(|l| l.starts_with("translation:"))
        .unwrap()
        .split(['[', ','])
        .nth(1)
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    assert!((tx + 0.003).abs() < 5e-4, "{text}");
    assert!(d.join("a.ply").exists());
    // --repeat times several runs of the same registration (the same result).
    let json = |extra: &[&str]| {
        let mut args = vec!["register", "--source", "s2.xyz", "--target", "t.ply", "--json"];
        args.extend_from_slice(extra);
        let out = dexplan(&args, d);
        assert_ok(&out);
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    let (once, thrice) = (json(&[]), json(&["--repeat", "3"]));
    assert_eq!(once["matrix"], thrice["matrix"]);
    assert_eq!((once["repeats"].as_u64(), thrice["repeats"].as_u64()), (Some(1), Some(3)));
    assert!(thrice["first_run_seconds"].as_f64().unwrap() > 0.0);
    assert_input_error(
        &dexplan(&["register", "--source", "s2.xyz", "--target", "t.ply", "--repeat", "0"], d),
        "--repeat",
    );
}

#[test]
fn plan_a_folder_of_clouds_in_parallel() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    cylinder_cloud(d, "1000");
    let clouds = d.join("clouds");
    std::fs::create_dir(&clouds).unwrap();
    std::fs::copy(d.join("cyl.ply"), clouds.join("a-cyl.ply")).unwrap();
    let make = ["object", "gen", "sphere", "--param", "radius=0.05", "--out", "ball.stl"];
    assert_ok(&dexplan(&make, d));
    assert_ok(&dexplan(&["cloud", "sample", "ball.stl", "-n", "800", "--out", "clouds/b-ball.ply"], d));
    std::fs::write(clouds.join("c-broken.ply"), "ply\nformat nonsense\n").unwrap();
    std::fs::write(clouds.join("notes.txt.bak"), "not a cloud").unwrap();
    let args = ["plan", "--hand", "parallel-curved", "--cloud", "clouds", "--samples", "6", "--out", "out"];
    let out = dexplan(&[&args[..], &["--threads", "2"]].concat(), d);
    // One object failed: exit 2; the others were planned and written.
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    let progress: Vec<&str> = err.lines().filter(|l| l.starts_with('[')).collect();
    assert_eq!(progress.len(), 3, "{err}");
    assert!(progress.iter().any(|l| l.contains("a-cyl.ply: ") && l.contains("samples valid")), "{err}");
    assert!(progress.iter().any(|l| l.contains("b-ball.ply: no valid grasp")), "{err}");
    assert!(
        progress.iter().any(|l| l.contains("c-broken.ply: failed: ") && l.contains("c-broken.ply")),
        "{err}"
    );
    assert!(err.contains("1 with valid grasps, 1 without, 1 failed"), "{err}");
    let cyl = std::fs::read_to_string(d.join("out/a-cyl.json")).unwrap();
    assert!(d.join("out/b-ball.json").exists() && !d.join("out/c-broken.json").exists());
    // Each object's plan is the one of the file alone, at any thread count.
    assert_ok(&dexplan(
        &[
            "plan",
            "--hand",
            "parallel-curved",
            "--cloud",
            "clouds/a-cyl.ply",
            "--samples",
            "6",
            "--out",
            "one.json",
            "--threads",
            "1",
        ],
        d,
    ));
    let grasps = |text: &str| serde_json::from_str::<serde_json::Value>(text).unwrap()["grasps"].clone();
    assert_eq!(grasps(&cyl), grasps(&std::fs::read_to_string(d.join("one.json")).unwrap()));
    // No overwrite without --force (checked before any planning); with it, the same files.
    assert_input_error(&dexplan(&args, d), "a-cyl.json: file exists");
    std::fs::remove_file(clouds.join("c-broken.ply")).unwrap();
    let out = dexplan(&[&args[..], &["--force", "--threads", "1"]].concat(), d);
    assert_eq!(out.status.code(), Some(3), "only nothing-valid objects left: {}", stderr(&out));
    assert_eq!(std::fs::read_to_string(d.join("out/a-cyl.json")).unwrap(), cyl);
    // Folder mode takes no --render, and --out must not be a file.
    assert_input_error(&dexplan(&[&args[..], &["--force", "--render", "x.png"]].concat(), d), "--render");
    assert_input_error(
        &dexplan(&["plan", "--hand", "parallel-curved", "--cloud", "clouds", "--out", "one.json"], d),
        "must be a folder",
    );
    std::fs::create_dir(d.join("empty")).unwrap();
    assert_input_error(
        &dexplan(&["plan", "--hand", "parallel-curved", "--cloud", "empty", "--out", "o"], d),
        "no cloud files",
    );
}

#[test]
fn plan_precision_plans_barrett_grasps_on_a_generated_box() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let make = [
        "object", "gen", "box", "--param", "x=0.05", "--param", "y=0.05", "--param", "z=0.1", "--out",
        "b.stl",
    ];
    assert_ok(&dexplan(&make, d));
    assert_ok(&dexplan(&["cloud", "sample", "b.stl", "-n", "2000", "--out", "b.ply"], d));
    let plan =
        ["plan", "--hand", "barrett-bh8-282", "--cloud", "b.ply", "--method", "precision", "--out", "g.json"];
    let out = dexplan(&plan, d);
    // 0 with valid grasps, 3 (file written with a diagnosis) without: both are plans.
    assert!(matches!(out.status.code(), Some(0 | 3)), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("collision-free") || stderr(&out).contains("penetrate"),
        "{}",
        stderr(&out)
    );
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("g.json")).unwrap()).unwrap();
    assert_eq!(
        (doc["schema"].as_str(), doc["method"].as_str()),
        (Some("dexplan.grasps/1"), Some("precision"))
    );
    let grasps = doc["grasps"].as_array().unwrap();
    assert_eq!(grasps.len(), 10);
    assert!(grasps.iter().any(|g| g["collision"] == false), "no collision-free grasp");
    assert_eq!(grasps[0]["q"].as_array().unwrap().len(), 4);
    assert_eq!(grasps[0]["contacts"].as_array().unwrap().len(), 3);
    // The grasps file works with the other commands.
    assert_ok(&dexplan(
        &["quality", "--hand", "barrett-bh8-282", "--cloud", "b.ply", "--grasps", "g.json"],
        d,
    ));
    assert_ok(&dexplan(
        &["view", "--cloud", "b.ply", "--grasps", "g.json", "--hand", "barrett-bh8-282", "--out", "v.html"],
        d,
    ));
    // Same plan again refuses to overwrite; with --force it writes the same file.
    assert_input_error(&dexplan(&plan, d), "g.json");
    let first = std::fs::read_to_string(d.join("g.json")).unwrap();
    let again = dexplan(&[&plan[..], &["--force"]].concat(), d);
    assert_eq!(again.status.code(), out.status.code());
    let strip = |s: &str| s.lines().filter(|l| !l.contains("seconds")).collect::<Vec<_>>().join("\n");
    assert_eq!(strip(&std::fs::read_to_string(d.join("g.json")).unwrap()), strip(&first));
    // A hand given as a URDF path plans the same way.
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/hands/barrett-bh8-282.urdf");
    let by_path = ["plan", "--hand", urdf, "--cloud", "b.ply", "--method", "precision", "--out", "p.json"];
    assert_eq!(dexplan(&by_path, d).status.code(), out.status.code());
    let p: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("p.json")).unwrap()).unwrap();
    assert_eq!(p["grasps"], doc["grasps"]);
    // Grippers are refused with a pointer to ISF; multi-fingered hands with ISF point to precision.
    let gripper =
        ["plan", "--hand", "parallel-curved", "--cloud", "b.ply", "--method", "precision", "--out", "x.json"];
    assert_input_error(&dexplan(&gripper, d), "multi-fingered");
    let isf = ["plan", "--hand", "barrett-bh8-282", "--cloud", "b.ply", "--out", "y.json"];
    assert_input_error(&dexplan(&isf, d), "--method precision");
}
