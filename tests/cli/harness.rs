//! `train`, `evaluate`, `fold`, `run` and `regress` on the tiny generated scenario of
//! [`crate::fixture`]: what each writes, the report folder replaced whole, the same folds on one
//! thread and on two, and the regression check failing on a worse report.

use crate::fails_with;
use crate::fixture::{evaluated, fold, folded, json, run_ok, s, tiny};
use crate::{foldbench, stderr};

#[test]
fn train_learns_the_categories_angles_and_the_table_and_writes_the_angles_chart() {
    let t = tiny();
    let summary = &t.training_summary;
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
    let angles = std::fs::read_to_string(t.model.with_file_name("angles.svg")).unwrap();
    assert!(
        angles.starts_with("<svg") && angles.contains("crotch"),
        "{angles:.200}"
    );
    let m = json(&t.model);
    assert_eq!(m["version"], 1);
    assert!(
        m["background"].is_object(),
        "the trained model has a background"
    );
}

#[test]
fn evaluate_writes_the_papers_tables_charts_and_gallery() {
    let dir = evaluated();
    let r = json(&dir.join("report.json"));
    assert_eq!(r["schema"], "foldbench.report/2");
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
    assert!(r["folding"].is_null());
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
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(
        md.contains("Table 1") && md.contains("Table 2") && md.contains("0.41"),
        "{md}"
    );
    assert!(md.contains("](plots/canonical_landmarks.svg)"), "{md}");
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(html.contains("data:image/png;base64,") && html.contains("data:image/svg+xml;base64,"));
    assert!(!html.contains("src=\"plots/"));
    for p in [
        "plots/error_histogram.svg",
        "plots/canonical_landmarks.svg",
        "plots/landmark_errors.svg",
        "gallery/towel_1.png",
    ] {
        assert!(dir.join(p).exists(), "{p}");
    }
}

#[test]
fn a_report_folder_is_replaced_whole() {
    let t = tiny();
    let parent = t.root.join("replaced");
    let out = parent.join("tiny");
    let evaluate = || {
        run_ok(&[
            "evaluate",
            &s(&t.data.join("test")),
            "--model",
            &s(&t.model),
            "--out",
            &s(&out),
        ])
    };
    evaluate();
    std::fs::write(out.join("stray.txt"), "x").unwrap();
    evaluate();
    // A stray file is gone and no staging folder is left beside the report.
    assert!(!out.join("stray.txt").exists());
    let leftovers: Vec<_> = std::fs::read_dir(&parent)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(leftovers, vec![std::ffi::OsString::from("tiny")]);
}

#[test]
fn fold_scores_every_attempt_with_its_recording_and_filmstrip() {
    let dir = folded();
    let f = json(&dir.join("report.json"));
    let folding = &f["folding"];
    assert_eq!(folding["attempts"], 4);
    assert_eq!(folding["split"], "test");
    assert!(folding["ground_truth"].is_null());
    assert_eq!(folding["success_iou"], 0.8);
    assert_eq!(folding["criteria"]["max_flap_error_cm"], 3.0);
    // The closed loop's attempts (the headline), each garment's open-loop attempt beside.
    assert_eq!(folding["closed_loop"], true);
    assert_eq!(folding["open_loop"]["attempts"], 4);
    let runs = folding["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 8);
    let closed: Vec<&serde_json::Value> =
        runs.iter().filter(|r| r["closed_loop"] == true).collect();
    assert_eq!(closed.len(), 4);
    for run in runs {
        let looks = run["looks"].as_array().unwrap();
        let folds = run["folds"].as_array().unwrap();
        if run["closed_loop"] == true {
            // One look after every try of every fold carried out (a failed fold has none).
            let tries: u64 = folds.iter().map(|f| f["tries"].as_u64().unwrap()).sum();
            assert!(
                looks.len() as u64 <= tries && looks.len() + 1 >= folds.len(),
                "{run}"
            );
            for look in looks {
                assert!(
                    ["done", "retried", "undone", "unrecognised"]
                        .contains(&look["outcome"].as_str().unwrap()),
                    "{look}"
                );
            }
        } else {
            assert!(looks.is_empty(), "{run}");
        }
        if let Some(recording) = run["recording"].as_str() {
            let suffix = if run["closed_loop"] == true || run["same_as_closed_loop"] == true {
                "-recognized.rrd"
            } else {
                "-recognized-open_loop.rrd"
            };
            assert!(recording.ends_with(suffix), "{recording}");
        }
    }
    // An open-loop attempt is its closed-loop twin's simulation exactly when the twin kept to
    // the plan: then it is the twin without the looks; else the twin retried or revised.
    for open in runs.iter().filter(|r| r["closed_loop"] == false) {
        let twin = closed
            .iter()
            .find(|c| c["category"] == open["category"] && c["index"] == open["index"])
            .unwrap();
        let departed = twin["folds"]
            .as_array()
            .unwrap()
            .iter()
            .any(|f| f["tries"].as_u64().unwrap() > 1)
            || twin["looks"]
                .as_array()
                .unwrap()
                .iter()
                .any(|l| l["revised"] == true);
        if open["same_as_closed_loop"] == true {
            let mut expected = (*twin).clone();
            expected["closed_loop"] = false.into();
            expected["looks"] = serde_json::json!([]);
            expected["same_as_closed_loop"] = true.into();
            assert_eq!(open, &expected);
        } else {
            assert!(departed, "{twin}");
        }
    }
    let looks: usize = closed
        .iter()
        .map(|r| r["looks"].as_array().unwrap().len())
        .sum();
    assert_eq!(folding["looks"]["looks"], looks);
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
                    "grasp_empty",
                    "grasp_slip",
                    "physics",
                    "inaccurate"
                ]
                .contains(&cause),
                "{run}"
            );
        }
        if let Some(recording) = run["recording"].as_str() {
            let rrd = dir.join(recording);
            assert!(
                std::fs::metadata(&rrd).unwrap().len() > 10_000,
                "{recording}"
            );
            assert!(run["frames"].as_u64().unwrap() > 2);
            assert!(dir.join(format!("filmstrips/{category}.png")).exists());
            for fold in run["folds"].as_array().unwrap() {
                let iou = fold["iou"].as_f64().unwrap();
                assert!((0.0..=1.0).contains(&iou), "{fold}");
                assert!(fold["flap_error_cm"].as_f64().unwrap() >= 0.0, "{fold}");
                let fault = fold["fault"].as_str();
                assert!(
                    fault.is_none_or(|f| [
                        "flap_not_moved",
                        "misplaced",
                        "fixed_part_moved",
                        "flap_under"
                    ]
                    .contains(&f)),
                    "{fold}"
                );
            }
        }
    }
    let successes = closed.iter().filter(|r| r["success"] == true).count();
    assert_eq!(folding["successes"], successes);
    let iou_successes = closed.iter().filter(|r| r["iou_success"] == true).count();
    assert_eq!(folding["iou_successes"], iou_successes);
    // Every grasp has one outcome; an executed fold took at least two; the summary sums them.
    let count = |v: &serde_json::Value, k: &str| v["grasps"][k].as_u64().unwrap();
    for run in runs {
        let outcomes: u64 = ["held", "slipped", "empty", "passed_over"]
            .iter()
            .map(|k| count(run, k))
            .sum();
        assert_eq!(count(run, "tried"), outcomes, "{run}");
        let folds = run["folds"].as_array().unwrap().len() as u64;
        assert!(count(run, "tried") >= 2 * folds, "{run}");
    }
    let tried: u64 = closed.iter().map(|r| count(r, "tried")).sum();
    assert_eq!(count(folding, "tried"), tried);
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(md.contains("## Folding") && md.contains("70 %"), "{md}");
    assert!(
        md.contains("Recognised landmarks, closed loop")
            && md.contains("Recognised landmarks, open loop")
            && md.contains("Retries tried / won"),
        "{md}"
    );
    // No recordings folder is left beside the report folder.
    assert!(std::fs::read_dir(dir.parent().unwrap()).unwrap().all(|e| {
        !e.unwrap()
            .file_name()
            .to_string_lossy()
            .starts_with(".folds-")
    }));
}

#[test]
fn folding_the_train_split_folds_the_first_training_garments_and_says_so() {
    let t = tiny();
    let scenario = t.root.join("tiny-train-folds.toml");
    let text = crate::fixture::TINY.replace("[folding]\n", "[folding]\nsplit = \"train\"\n");
    std::fs::write(&scenario, text).unwrap();
    let out = t.root.join("train-folds").join("report");
    let o = fold(&scenario, &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r = json(&out.join("report.json"));
    assert_eq!(r["folding"]["split"], "train");
    // The training split holds four of each category, towels first: the first of each.
    let indices: Vec<u64> = r["folding"]["runs"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|run| run["closed_loop"] == true)
        .map(|run| run["index"].as_u64().unwrap())
        .collect();
    assert_eq!(indices, vec![0, 4, 8, 12]);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("## Folding (train split)"), "{md}");
}

#[test]
fn fold_only_folds_the_named_garments_and_rejects_names_the_split_lacks() {
    let t = tiny();
    // The tiny test split: one garment of each category, towel first; fold the pants alone.
    let out = t.root.join("only").join("report");
    let fold = |only: &str| fold(&t.scenario, &out, &["--only", only]);
    let o = fold("pants-0001");
    assert!(o.status.success(), "{}", stderr(&o));
    let r = json(&out.join("report.json"));
    let runs = r["folding"]["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2, "closed and open loop");
    for run in runs {
        assert_eq!(run["index"], 1);
        assert_eq!(run["category"], "pants");
    }
    // The name of a garment of another category, of one beyond the split, of nothing.
    for (only, says) in [
        ("towel-0001", "sample 1 of"),
        ("pants-0009", "has no sample 9"),
        ("trousers-0001", "does not name a garment"),
    ] {
        let o = fold(only);
        assert!(!o.status.success(), "{only}");
        assert!(stderr(&o).contains(says), "{only}: {}", stderr(&o));
    }
}

#[test]
fn fold_connect_without_a_viewer_stops_before_folding_and_writes_nothing() {
    let t = tiny();
    let out = t.root.join("connect").join("report");
    let closed_port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let url = format!("rerun+http://127.0.0.1:{closed_port}/proxy");
    let o = fold(
        &t.scenario,
        &out,
        &["--only", "towel-0000", "--connect", &url],
    );
    assert!(!o.status.success());
    let says = stderr(&o);
    assert!(
        says.starts_with("error: cannot stream to a rerun viewer at")
            && says.contains(&url)
            && says.contains("nothing is listening"),
        "{says}"
    );
    assert!(!out.exists(), "no report folder without a viewer");
    let o = fold(&t.scenario, &out, &["--connect", &url, "--spawn"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("cannot be used with"), "{}", stderr(&o));
}

#[test]
fn run_on_two_threads_resumes_the_data_set_and_gives_the_scores_of_one_thread() {
    let t = tiny();
    let out = t.root.join("run").join("report");
    run_ok(&[
        "run",
        &s(&t.scenario),
        "--data",
        &s(&t.data),
        "--out",
        &s(&out),
        "--threads",
        "2",
    ]);
    let again = json(&out.join("report.json"));
    let evaluated = json(&evaluated().join("report.json"));
    assert_eq!(again["segmentation"], evaluated["segmentation"]);
    assert_eq!(again["landmarks"], evaluated["landmarks"]);
    let folded = json(&folded().join("report.json"));
    assert_eq!(again["folding"]["runs"], folded["folding"]["runs"]);
    let generation = json(&out.join("generation.json"));
    assert_eq!(generation["splits"]["test"]["skipped_existing"], 4);
    // The model `run` learned is the one `train` wrote from the same split.
    assert_eq!(
        std::fs::read(out.join("model.json")).unwrap(),
        std::fs::read(&t.model).unwrap()
    );
    for file in ["angles.svg", "training.json"] {
        assert!(out.join(file).exists(), "{file}");
    }
}

#[test]
fn regress_passes_on_its_own_baseline_and_fails_on_a_worse_report_whatever_the_timings() {
    let t = tiny();
    let report = evaluated().join("report.json");
    let r = json(&report);
    let baseline = t.root.join("baseline.json");
    run_ok(&[
        "regress",
        &s(&report),
        "--baseline",
        &s(&baseline),
        "--update-baseline",
    ]);
    let o = run_ok(&["regress", &s(&report), "--baseline", &s(&baseline)]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("segmentation.success_rate"));
    let mut worse = r.clone();
    worse["classification"]["accuracy"] =
        serde_json::json!(r["classification"]["accuracy"].as_f64().unwrap() - 0.5);
    worse["timing_ms"]["total"]["towel"] = serde_json::json!(1.0e6);
    let worse_path = t.root.join("worse.json");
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
    let slower_path = t.root.join("slower.json");
    std::fs::write(&slower_path, serde_json::to_vec(&slower).unwrap()).unwrap();
    run_ok(&["regress", &s(&slower_path), "--baseline", &s(&baseline)]);
    fails_with(
        &["regress", &s(&t.model), "--baseline", &s(&baseline)],
        "is not a foldbench.report/2 report",
    );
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
        "reading the model",
    );
    let model = &tiny().model;
    fails_with(
        &[
            "fold",
            "--model",
            &s(model),
            "--data",
            &format!("{d}/nothing"),
            "--out",
            &format!("{d}/r"),
        ],
        "has no test split",
    );
}
