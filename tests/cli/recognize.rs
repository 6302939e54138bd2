//! `recognize`, `draw` and `demo`: drawn images in, JSON out, clear errors for bad input,
//! outputs written whole.

use std::path::Path;

use crate::{fails_with, foldbench, stderr};

fn draw(dir: &Path, category: &str, seed: u64) -> std::path::PathBuf {
    let image = dir.join(format!("{category}.png"));
    let o = foldbench(&[
        "draw",
        "--category",
        category,
        "--seed",
        &seed.to_string(),
        "--out",
        image.to_str().unwrap(),
        "--mask",
        dir.join(format!("{category}_mask.png")).to_str().unwrap(),
        "--annotation",
        dir.join(format!("{category}.json")).to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    image
}

#[test]
fn recognize_prints_the_landmarks_of_a_drawn_towel_and_writes_the_overlay() {
    let dir = tempfile::tempdir().unwrap();
    let image = draw(dir.path(), "towel", 4);
    let overlay = dir.path().join("overlay.png");
    let o = foldbench(&[
        "recognize",
        image.to_str().unwrap(),
        "--category",
        "towel",
        "--overlay",
        overlay.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(out["category"], "towel");
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("towel.json")).unwrap())
            .unwrap();
    let found = out["landmarks"].as_array().unwrap();
    let expected = truth["landmarks"].as_array().unwrap();
    assert_eq!(found.len(), 4);
    // Within 3 px for one of the towel's two equivalent labelings.
    let error = |shift: usize| {
        (0..4)
            .map(|i| {
                let (a, b) = (&found[i], &expected[(i + shift) % 4]);
                (a["x"].as_f64().unwrap() - b["x"].as_f64().unwrap())
                    .hypot(a["y"].as_f64().unwrap() - b["y"].as_f64().unwrap())
            })
            .fold(0.0, f64::max)
    };
    assert!(error(0).min(error(2)) < 3.0);
    for stage in [
        "segmentation",
        "contour",
        "simplification",
        "matching",
        "total",
    ] {
        assert!(out["timings_ms"][stage].as_f64().unwrap() >= 0.0);
    }
    let drawn = image::open(&overlay).unwrap();
    assert_eq!((drawn.width(), drawn.height()), (1280, 1024));
}

#[test]
fn a_corrupt_image_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.png");
    std::fs::write(&bad, b"\x89PNG\r\n\x1a\nnot really").unwrap();
    fails_with(
        &["recognize", bad.to_str().unwrap()],
        "is not a readable image",
    );
    fails_with(
        &[
            "recognize",
            dir.path().join("missing.png").to_str().unwrap(),
        ],
        "reading",
    );
}

#[test]
fn an_unknown_category_and_a_foreign_model_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let image = draw(dir.path(), "pants", 2);
    let image = image.to_str().unwrap();
    fails_with(
        &["recognize", image, "--category", "sock"],
        "unknown garment category \"sock\"",
    );
    let model = dir.path().join("model.json");
    std::fs::write(&model, r#"{"version": 7}"#).unwrap();
    fails_with(
        &["recognize", image, "--model", model.to_str().unwrap()],
        "version 7",
    );
    std::fs::write(&model, "{ truncated").unwrap();
    fails_with(
        &["recognize", image, "--model", model.to_str().unwrap()],
        "not valid JSON",
    );
}

#[test]
fn an_image_over_the_pixel_limit_is_refused_naming_its_size_and_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    let image = draw(dir.path(), "towel", 4);
    let (width, height) = image::image_dimensions(&image).unwrap();
    let below = (u64::from(width) * u64::from(height)) / 1_000_000;
    let args = ["recognize", image.to_str().unwrap(), "--max-megapixels"];
    fails_with(
        &[&args[..], &[&below.to_string()]].concat(),
        &format!("{width}×{height} image"),
    );
    fails_with(
        &[&args[..], &[&below.to_string()]].concat(),
        &format!("over the limit of {below}000000 pixels"),
    );
    let o = foldbench(&[&args[..], &[&(below + 1).to_string()]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn an_empty_table_and_a_tiny_image_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let table = dir.path().join("table.png");
    let pants = dir.path().join("p.png");
    let o = foldbench(&[
        "draw",
        "--category",
        "pants",
        "--seed",
        "3",
        "--out",
        pants.to_str().unwrap(),
        "--empty-table",
        table.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    fails_with(&["recognize", table.to_str().unwrap()], "no garment");
    let tiny = dir.path().join("tiny.png");
    image::RgbImage::new(1, 1).save(&tiny).unwrap();
    fails_with(&["recognize", tiny.to_str().unwrap()], "1×1");
}

#[test]
fn the_table_learned_from_an_empty_table_image_recognises_the_garment() {
    let dir = tempfile::tempdir().unwrap();
    let image = dir.path().join("shirt.png");
    let table = dir.path().join("table.png");
    let annotation = dir.path().join("shirt.json");
    let o = foldbench(&[
        "draw",
        "--category",
        "long-sleeved",
        "--seed",
        "1",
        "--out",
        image.to_str().unwrap(),
        "--empty-table",
        table.to_str().unwrap(),
        "--annotation",
        annotation.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = foldbench(&[
        "recognize",
        image.to_str().unwrap(),
        "--background",
        table.to_str().unwrap(),
        "--category",
        "long-sleeved",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&annotation).unwrap()).unwrap();
    for (a, b) in out["landmarks"]
        .as_array()
        .unwrap()
        .iter()
        .zip(truth["landmarks"].as_array().unwrap())
    {
        assert_eq!(a["name"], b["name"]);
        let d = (a["x"].as_f64().unwrap() - b["x"].as_f64().unwrap())
            .hypot(a["y"].as_f64().unwrap() - b["y"].as_f64().unwrap());
        assert!(d < 4.0, "{}: {d:.1} px", a["name"]);
    }
}

#[test]
fn a_region_of_interest_keeps_landmarks_in_image_coordinates_and_a_bad_one_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let image = draw(dir.path(), "towel", 4);
    let image = image.to_str().unwrap();
    let landmarks = |args: &[&str]| -> Vec<f64> {
        let o = foldbench(&[&["recognize", image, "--category", "towel"], args].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        let out: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        out["landmarks"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|l| [l["x"].as_f64().unwrap(), l["y"].as_f64().unwrap()])
            .collect()
    };
    // The whole frame as a rectangle and as a polygon: the same as no region.
    let whole = landmarks(&[]);
    assert_eq!(landmarks(&["--roi", "0,0,1280,1024"]), whole);
    assert_eq!(landmarks(&["--roi", "0,0;1280,0;1280,1024;0,1024"]), whole);
    for (roi, needle) in [
        ("0,0,1280", "--roi \"0,0,1280\": "),
        ("0,0,1300,1024", "outside the 1280×1024 px image"),
        ("0,0;100,100;100,0;0,100", "not simple"),
        ("10,10,20,20", "at least 32"),
        ("-5,0,100,100", "outside"),
    ] {
        fails_with(&["recognize", image, "--roi", roi], needle);
    }
}
