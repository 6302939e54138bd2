//! `train`, `evaluate`, `fold`, `run` and `regress` on a tiny generated scenario: the report's
//! content, the fold attempts with their recordings and filmstrips, the report folder replaced
//! whole, the same folds on one thread and on two, and the regression check failing on a worse
//! report.

use std::path::Path;

use crate::{fails_with, foldbench, stderr};

/// Four training samples per category (three to learn from, one held out) and one test sample,
/// folded quickly from its recognised landmarks.
const TINY: &str = "name = \"tiny\"\nseed = 5\n[counts.train]\ntowel = 4\npants = 4\nshort_sleeved = 4\nlong_sleeved = 4\n[counts.test]\ntowel = 1\npants = 1\nshort_sleeved = 1\nlong_sleeved = 1\n[folding]\ncount = 1\nreference = false\nrecord_rate_hz = 10.0\n[folding.robot]\ngripper_speed_cm_per_s = 60.0\nmax_settle_secs = 0.6\n";

fn run_ok(args: &[&str]) -> std::process::Output {
    let o = foldbench(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    o
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

#[test]
fn a_tiny_scenario_end_to_end_and_regress_against_its_own_baseline() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scenario = d.join("tiny.toml");
    std::fs::write(&scenario, TINY).unwrap();
    let data = d.join("data");
    let s = |p: &Path| p.to_str().unwrap().to_string();
    run_ok(&["generate", &s(&scenario), "--out", &s(&data)]);

    // train: a model whose learned angles are the categories' (towel corners right angles,
    // pants crotch reflex), and angles.png beside it.
    let model = d.join("model").join("model.json");
    let o = run_ok(&["train", &s(&data.join("train")), "--out", &s(&model)]);
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(summary["samples"], 16);
    let towel = &summary["categories"]["towel"];
    assert_eq!(
        (
            towel["fit_samples"].as_u64(),
            towel["held_out_samples"].as_u64()
        ),
        (Some(3), Some(1))
    );
    let corner = towel["angles"][0]["mean_deg"].as_f64().unwrap();
    assert!((corner - 90.0).abs() < 3.0, "towel corner {corner}");
    let crotch = summary["categories"]["pants"]["angles"][2]["mean_deg"]
        .as_f64()
        .unwrap();
    assert!((320.0..360.0).contains(&crotch), "crotch {crotch}");
    assert!(d.join("model").join("angles.png").exists());
    let m = json(&model);
    assert_eq!(m["version"], 1);
    assert!(
        m["background"].is_object(),
        "the trained model has a background"
    );

    // evaluate: the report's content.
    let report_dir = d.join("reports").join("tiny");
    run_ok(&[
        "evaluate",
        &s(&data.join("test")),
        "--model",
        &s(&model),
        "--out",
        &s(&report_dir),
    ]);
    let r = json(&report_dir.join("report.json"));
    assert_eq!(r["schema"], "foldbench.report/1");
    assert_eq!(r["scenario"]["name"], "tiny");
    assert_eq!(r["scenario"]["seed"], 5);
    assert_eq!(r["segmentation"]["images"], 4);
    assert!(r["segmentation"]["success_rate"].as_f64().unwrap() >= 0.75);
    assert_eq!(r["classification"]["n"], 4);
    assert_eq!(
        r["classification"]["confusion"].as_array().unwrap().len(),
        4
    );
    assert_eq!(r["samples"].as_array().unwrap().len(), 4);
    for c in ["towel", "pants", "short_sleeved", "long_sleeved"] {
        let l = &r["landmarks"][c];
        if l.is_null() {
            continue; // that image's segmentation failed: listed, not scored
        }
        assert!(l["median_cm"].as_f64().unwrap() < 1.0, "{c}: {l}");
        assert!(l["per_landmark"].as_object().unwrap().len() >= 4);
        assert!(r["timing_ms"]["total"][c].as_f64().unwrap() > 0.0);
    }
    assert_eq!(r["model_hash"].as_str().unwrap().len(), 16);
    let md = std::fs::read_to_string(report_dir.join("report.md")).unwrap();
    assert!(
        md.contains("Table 1") && md.contains("Table 2") && md.contains("0.41"),
        "{md}"
    );
    let html = std::fs::read_to_string(report_dir.join("report.html")).unwrap();
    assert!(html.contains("data:image/png;base64,") && !html.contains("src=\"plots/"));
    for p in [
        "plots/error_histogram.png",
        "plots/canonical_landmarks.png",
        "plots/landmark_errors.png",
        "gallery/towel_1.png",
    ] {
        assert!(report_dir.join(p).exists(), "{p}");
    }
    // A re-run replaces the folder whole: a stray file is gone, no staging folder is left.
    std::fs::write(report_dir.join("stray.txt"), "x").unwrap();
    run_ok(&[
        "evaluate",
        &s(&data.join("test")),
        "--model",
        &s(&model),
        "--out",
        &s(&report_dir),
    ]);
    assert!(!report_dir.join("stray.txt").exists());
    let leftovers: Vec<_> = std::fs::read_dir(d.join("reports"))
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(leftovers, vec![std::ffi::OsString::from("tiny")]);

    // fold (one thread): every test garment folded and scored, a recording and a filmstrip each.
    let fold_dir = d.join("reports").join("fold");
    run_ok(&[
        "fold",
        &s(&scenario),
        "--model",
        &s(&model),
        "--data",
        &s(&data),
        "--out",
        &s(&fold_dir),
        "--threads",
        "1",
    ]);
    let f = json(&fold_dir.join("report.json"));
    let folding = &f["folding"];
    assert_eq!(folding["attempts"], 4);
    assert!(folding["ground_truth"].is_null());
    assert_eq!(folding["success_iou"], 0.8);
    let runs = folding["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4);
    for run in runs {
        let category = run["category"].as_str().unwrap();
        assert_eq!(run["landmarks"], "recognized");
        // A success has no cause; a failure names one of the documented causes.
        let cause = run["cause"].as_str();
        assert_eq!(run["success"].as_bool().unwrap(), cause.is_none(), "{run}");
        if let Some(cause) = cause {
            assert!(
                [
                    "recognition",
                    "unreachable",
                    "arms_cross",
                    "grasp_slip",
                    "physics",
                    "inaccurate"
                ]
                .contains(&cause),
                "{run}"
            );
        }
        if let Some(recording) = run["recording"].as_str() {
            let rrd = fold_dir.join(recording);
            assert!(
                std::fs::metadata(&rrd).unwrap().len() > 10_000,
                "{recording}"
            );
            assert!(run["frames"].as_u64().unwrap() > 2);
            assert!(fold_dir.join(format!("filmstrips/{category}.png")).exists());
            // Every planned fold that ran has its scores in [0, 1].
            for fold in run["folds"].as_array().unwrap() {
                let iou = fold["iou"].as_f64().unwrap();
                assert!((0.0..=1.0).contains(&iou), "{fold}");
            }
        }
    }
    let successes = runs.iter().filter(|r| r["success"] == true).count();
    assert_eq!(folding["successes"], successes);
    let md = std::fs::read_to_string(fold_dir.join("report.md")).unwrap();
    assert!(md.contains("## Folding") && md.contains("70 %"), "{md}");
    // No recordings are left beside the report folder.
    assert!(std::fs::read_dir(d.join("reports")).unwrap().all(|e| {
        !e.unwrap()
            .file_name()
            .to_string_lossy()
            .starts_with(".folds-")
    }));

    // regress: passes on the report itself, fails on a doctored worse one, ignores timings.
    let baseline = d.join("baseline.json");
    let report_json = report_dir.join("report.json");
    run_ok(&[
        "regress",
        &s(&report_json),
        "--baseline",
        &s(&baseline),
        "--update-baseline",
    ]);
    let o = run_ok(&["regress", &s(&report_json), "--baseline", &s(&baseline)]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("segmentation.success_rate"));
    let mut worse = r.clone();
    worse["classification"]["accuracy"] =
        serde_json::json!(r["classification"]["accuracy"].as_f64().unwrap() - 0.5);
    worse["timing_ms"]["total"]["towel"] = serde_json::json!(1.0e6);
    let worse_path = d.join("worse.json");
    std::fs::write(&worse_path, serde_json::to_vec(&worse).unwrap()).unwrap();
    let o = foldbench(&["regress", &s(&worse_path), "--baseline", &s(&baseline)]);
    assert_eq!(o.status.code(), Some(1));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(
        table
            .lines()
            .any(|l| l.starts_with("classification.accuracy") && l.ends_with("REGRESSED")),
        "{table}"
    );
    assert!(
        table
            .lines()
            .any(|l| l.starts_with("timing_ms.total.towel") && l.contains("not checked")),
        "{table}"
    );
    let mut slower = r.clone();
    slower["timing_ms"]["total"]["towel"] = serde_json::json!(1.0e6);
    std::fs::write(&worse_path, serde_json::to_vec(&slower).unwrap()).unwrap();
    run_ok(&["regress", &s(&worse_path), "--baseline", &s(&baseline)]);
    fails_with(
        &["regress", &s(&model), "--baseline", &s(&baseline)],
        "is not a foldbench.report/1 report",
    );

    // run (two threads): the same data set (resumed, nothing regenerated) gives the same
    // scores, and the same folds as one thread did.
    let run_dir = d.join("reports").join("run");
    run_ok(&[
        "run",
        &s(&scenario),
        "--data",
        &s(&data),
        "--out",
        &s(&run_dir),
        "--threads",
        "2",
    ]);
    let again = json(&run_dir.join("report.json"));
    assert_eq!(again["segmentation"], r["segmentation"]);
    assert_eq!(again["landmarks"], r["landmarks"]);
    assert_eq!(again["folding"]["runs"], f["folding"]["runs"]);
    let generation = json(&run_dir.join("generation.json"));
    assert_eq!(generation["splits"]["test"]["skipped_existing"], 4);
    assert!(run_dir.join("model.json").exists() && run_dir.join("angles.png").exists());
}

#[test]
fn train_evaluate_and_fold_reject_folders_that_are_not_splits() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    fails_with(
        &["train", d, "--out", &format!("{d}/m.json")],
        "no annotations/ folder",
    );
    std::fs::write(dir.path().join("model.json"), "{\"version\": 1}").unwrap();
    fails_with(
        &[
            "evaluate",
            d,
            "--model",
            &format!("{d}/model.json"),
            "--out",
            &format!("{d}/r"),
        ],
        "reading the model",
    );
    fails_with(
        &[
            "fold",
            "--model",
            &format!("{d}/model.json"),
            "--data",
            &format!("{d}/nothing"),
            "--out",
            &format!("{d}/r"),
        ],
        "has no test split",
    );
}
