//! `evaluate` and `train` on annotated data sets in other formats: foldbench's own COCO output
//! read back scores as the native layout.

use crate::fails_with;
use crate::fixture::{evaluated, json, run_ok, s, tiny};

#[test]
fn foldbench_coco_output_read_back_scores_each_image_as_the_native_layout() {
    let t = tiny();
    let native = json(&evaluated().join("report.json"));
    let out = t.root.join("coco").join("report");
    let coco_file = t.data.join("test").join("coco.json");
    run_ok(&[
        "evaluate",
        &s(&coco_file),
        "--model",
        &s(&t.model),
        "--out",
        &s(&out),
    ]);
    let coco = json(&out.join("report.json"));
    let dataset = &coco["dataset"];
    assert_eq!(dataset["format"], "coco");
    assert_eq!(dataset["mapping"], "foldbench");
    let (a, b) = (
        native["samples"].as_array().unwrap(),
        coco["samples"].as_array().unwrap(),
    );
    assert_eq!(a.len(), b.len());
    assert_eq!(dataset["truth"]["mask"], a.len());
    for (n, c) in a.iter().zip(b) {
        for field in [
            "category",
            "iou",
            "found_px",
            "truth_px",
            "auto_category",
            "error",
        ] {
            assert_eq!(n[field], c[field], "{field} of {}", c["name"]);
        }
        // The pixel errors are the distances between the found and true landmarks, under the
        // labelling the native cm errors chose (a towel's half turn).
        let (found, truth) = (
            c["found_px"].as_array().unwrap(),
            c["truth_px"].as_array().unwrap(),
        );
        let px: Vec<f64> = c["errors_px"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let m = truth.len();
        let shifts: &[usize] = if c["category"] == "towel" {
            &[0, 2]
        } else {
            &[0]
        };
        let matches = shifts.iter().any(|&shift| {
            (0..m).all(|i| {
                let (f, t) = (&found[i], &truth[(i + shift) % m]);
                let d = (f[0].as_f64().unwrap() - t[0].as_f64().unwrap())
                    .hypot(f[1].as_f64().unwrap() - t[1].as_f64().unwrap());
                (d - px[i]).abs() < 1e-9
            })
        });
        assert!(matches, "{px:?}");
    }
    assert_eq!(native["classification"], coco["classification"]);
    for field in ["images", "successes", "mean_iou"] {
        assert_eq!(native["segmentation"][field], coco["segmentation"][field]);
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("## Data set") && md.contains("Landmark displacement (px)"),
        "{md}"
    );
}

#[test]
fn evaluate_names_the_entry_and_field_of_a_bad_coco_file() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("set.json");
    std::fs::write(
        &file,
        r#"{"images": [{"id": 1, "file_name": "a.png"}], "annotations": [{"image_id": 1, "category_id": 9}], "categories": []}"#,
    )
    .unwrap();
    fails_with(
        &["evaluate", &s(&file), "--out", &s(&dir.path().join("r"))],
        "set.json: annotations[0] (image 1): `category_id` names no category of `categories`",
    );
}
