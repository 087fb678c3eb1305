//! End-to-end tests of `dexplan explorer train`, `dexplan plan --explorer` and
//! `dexplan bench explorer` (thesis ch. 3) on real files.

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

/// `explorer train` on two tiny scenes.
fn tiny_train(d: &std::path::Path, out: &str, threads: &str) -> Output {
    let args = [
        "explorer",
        "train",
        "--scenes",
        "2",
        "--seed",
        "5",
        "--samples-per-region",
        "1",
        "--epochs",
        "20",
        "--threads",
        threads,
        "--out",
        out,
        "--curve",
        &format!("{out}.png"),
    ];
    dexplan(&args, d)
}

#[test]
fn explorer_train_writes_a_model_and_curve_that_do_not_depend_on_threads_and_plan_uses_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = tiny_train(d, "a.json", "1");
    assert_ok(&out);
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["schema"], "dexplan.explorer-train/1");
    let rows = summary["rows"].as_u64().unwrap();
    assert!(rows >= 20, "{rows} regions in two bins");
    assert_eq!(summary["isf_samples"].as_u64().unwrap(), rows);
    assert_eq!(summary["scene_seeds"], serde_json::json!([5, 6]));
    assert!(summary["final_loss"].as_f64().unwrap() < summary["first_epoch_loss"].as_f64().unwrap());
    assert!(std::fs::read(d.join("a.json.png")).unwrap().starts_with(b"\x89PNG"));
    assert_ok(&tiny_train(d, "b.json", "2"));
    let a = std::fs::read_to_string(d.join("a.json")).unwrap();
    assert_eq!(
        a,
        std::fs::read_to_string(d.join("b.json")).unwrap(),
        "the model depends on the thread count"
    );
    let model: serde_json::Value = serde_json::from_str(&a).unwrap();
    assert_eq!(model["schema"], "dexplan.explorer/1");
    assert_eq!(model["scorer"]["schema"], "dexplan.mlp/1");
    // No overwrite without --force.
    assert_input_error(&tiny_train(d, "a.json", "1"), "a.json");

    // Plan on a bin scene with it: the proposals become the centres.
    assert_ok(&dexplan(&["sim", "bin", "--n", "8", "--seed", "2000000", "--out", "bin.ply"], d));
    let plan = [
        "plan",
        "--hand",
        "parallel-curved",
        "--cloud",
        "bin.ply",
        "--support-planes",
        "6",
        "--samples",
        "10",
        "--explorer",
        "a.json",
        "--out",
        "g.json",
    ];
    let out = dexplan(&plan, d);
    assert!(matches!(out.status.code(), Some(0 | 3)), "{}", stderr(&out));
    let err = stderr(&out);
    let regions: u64 = err
        .split("explorer a.json: ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{err}"));
    assert!(regions >= 10, "{err}");
    let grasps: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("g.json")).unwrap()).unwrap();
    assert_eq!(grasps["settings"]["clusters"].as_u64(), Some(regions));
    assert_eq!(grasps["grasps"].as_array().unwrap().len(), 10);

    // The benchmark refuses held-out seeds the model was trained on, and runs on others.
    let bench = ["bench", "explorer", "--model", "a.json", "--scenes", "1", "--samples", "5", "--json"];
    let mut overlap = bench.to_vec();
    overlap.extend(["--seed", "6"]);
    assert_input_error(&dexplan(&overlap, d), "overlap");
    let out = dexplan(&bench, d);
    assert_ok(&out);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["schema"], "dexplan.bench.explorer/1");
    let methods = &doc["scenes"][0]["methods"];
    for m in ["isf", "isf-regions", "explorer"] {
        let valid = methods[m]["valid"].as_u64().unwrap();
        assert!(valid <= 5 && methods[m]["valid_in_budget"].as_u64().unwrap() <= valid, "{m}: {methods}");
        assert!(methods[m]["total_seconds"].as_f64().unwrap() > 0.0);
    }
}

#[test]
fn a_corrupt_or_wrong_schema_explorer_model_exits_2_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let make =
        ["object", "gen", "cylinder", "--param", "radius=0.01", "--param", "height=0.05", "--out", "cyl.stl"];
    assert_ok(&dexplan(&make, d));
    assert_ok(&dexplan(&["cloud", "sample", "cyl.stl", "-n", "500", "--out", "cyl.ply"], d));
    std::fs::write(d.join("corrupt.json"), "{\"schema\": \"dexplan.explorer/1\", \"settings\": ").unwrap();
    std::fs::write(d.join("mlp.json"), "{\"schema\": \"dexplan.mlp/1\", \"layers\": []}").unwrap();
    for (file, needle) in [
        ("corrupt.json", "not a valid JSON"),
        ("mlp.json", "expected \"dexplan.explorer/1\""),
        ("missing.json", "cannot read"),
    ] {
        let plan = [
            "plan",
            "--hand",
            "parallel-curved",
            "--cloud",
            "cyl.ply",
            "--explorer",
            file,
            "--out",
            "g.json",
        ];
        let out = dexplan(&plan, d);
        assert_input_error(&out, &format!("{file}: "));
        assert!(stderr(&out).contains(needle), "{}", stderr(&out));
        assert!(!d.join("g.json").exists());
        let bench = ["bench", "explorer", "--model", file, "--scenes", "1"];
        assert_input_error(&dexplan(&bench, d), file);
    }
}

/// `bench explorer` lift-tests the first valid grasps of `isf` and `explorer` (held-out bin
/// 1000012: both find one within 3 samples) and its JSON adds up.
#[test]
fn bench_explorer_lift_tests_the_chosen_grasps_of_both_arms_and_reports_them() {
    let dir = tempfile::tempdir().unwrap();
    let model =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/explorer/parallel-curved.json");
    let model = model.to_str().unwrap();
    let args = [
        "bench",
        "explorer",
        "--model",
        model,
        "--scenes",
        "1",
        "--seed",
        "1000012",
        "--samples",
        "3",
        "--lift-top",
        "1",
        "--json",
    ];
    let out = dexplan(&args, dir.path());
    assert_ok(&out);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["lift_top"], 1);
    assert_eq!(doc["lift_protocol"]["support"], "floating");
    assert_eq!(doc["lift_protocol"]["lift_height_m"], 0.1);
    let scene = &doc["scenes"][0];
    let objects = scene["objects"].as_u64().unwrap();
    for m in ["isf", "explorer"] {
        let run = &scene["methods"][m];
        let lift = &run["lift"];
        let tested = lift["lift_tested"].as_u64().unwrap();
        assert_eq!(tested, run["valid"].as_u64().unwrap().min(1), "{m}: {run}");
        assert_eq!(tested, 1, "{m} found no valid grasp in 3 samples: {run}");
        let g = &lift["grasps"][0];
        let outcome = g["outcome"].as_str().unwrap();
        assert!(["held", "slipped", "dropped", "split"].contains(&outcome), "{g}");
        assert_eq!(lift["top1_held"], outcome == "held");
        assert_eq!(lift["held"].as_u64().unwrap(), u64::from(outcome == "held"));
        if outcome != "split" {
            assert!(g["object"].as_u64().unwrap() < objects, "{g}");
            let mass = g["mass_kg"].as_f64().unwrap();
            assert!((0.005..=0.5).contains(&mass), "{g}");
            assert!(g["rise_m"].as_f64().unwrap().is_finite());
        }
        let s = &doc["summary"][m]["lift"];
        assert_eq!(s["lift_tested"], 1);
        assert_eq!(s["held"], lift["held"]);
        assert_eq!(s["scenes_lift_tested"], 1);
        assert_eq!(s["held_fraction"].as_f64().unwrap(), lift["held"].as_f64().unwrap());
    }
    assert!(doc["summary"]["isf-regions"].get("lift").is_none());
    assert!(scene["methods"]["isf-regions"].get("lift").is_none());
    // --lift-top 0 skips the lift tests.
    let mut none = args.to_vec();
    none[11] = "0";
    let out = dexplan(&none, dir.path());
    assert_ok(&out);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["summary"]["explorer"]["lift"]["lift_tested"], 0);
    assert!(doc["summary"]["explorer"]["lift"]["held_fraction"].is_null());
}

/// Regression guard of the explorer's lift success (issue 19): on held-out bins
/// 1000008-1000012 with 200 samples and the first 3 valid grasps per method, the shipped
/// model's grasps held 7 of 14 (0.50; baseline ISF 0 of 6) when measured. Fails below
/// 0.35 (the measured value minus a margin of two grasps) or below the baseline's held count.
#[test]
fn the_shipped_explorer_keeps_its_lift_success_on_five_held_out_bins() {
    let dir = tempfile::tempdir().unwrap();
    let model =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/explorer/parallel-curved.json");
    let args = [
        "bench",
        "explorer",
        "--model",
        model.to_str().unwrap(),
        "--scenes",
        "5",
        "--seed",
        "1000008",
        "--samples",
        "200",
        "--lift-top",
        "3",
        "--json",
    ];
    let out = dexplan(&args, dir.path());
    assert_ok(&out);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let (e, b) = (&doc["summary"]["explorer"]["lift"], &doc["summary"]["isf"]["lift"]);
    let fraction = e["held_fraction"].as_f64().unwrap();
    assert!(
        fraction >= 0.35,
        "explorer held {} of {} ({fraction}); measured 7 of 14",
        e["held"],
        e["lift_tested"]
    );
    assert!(e["held"].as_u64().unwrap() >= b["held"].as_u64().unwrap(), "explorer {e}, isf {b}");
    assert_eq!(e["scenes_lift_tested"], 5);
}
