//! Flat garments drawn by the simulator's renderer without physics (`foldbench draw`), and the
//! recognizer run on them against their exact landmarks (`foldbench demo`): a quick check of the
//! recognizer that needs no data set and no training.

use std::path::Path;

use garment::Category;
use recognizer::{CategoryChoice, Model, Recognizer};
use serde::Serialize;
use sim::camera::Camera;
use sim::flat_scene::FlatScene;
use sim::template::ShapeRanges;

use crate::error::Result;
use crate::files;
use crate::overlay::{self, RecognitionOverlay};
use crate::stats::median;

/// One landmark of an annotation.
#[derive(Debug, Clone, Serialize)]
pub struct AnnotatedLandmark {
    pub name: &'static str,
    pub x: f64,
    pub y: f64,
    pub x_cm: f64,
    pub y_cm: f64,
}

/// A drawn garment's annotation: its landmarks in pixels and on the table, and the camera.
#[derive(Debug, Clone, Serialize)]
pub struct FlatAnnotation {
    pub category: Category,
    pub seed: u64,
    pub landmarks: Vec<AnnotatedLandmark>,
    pub camera: Camera,
}

fn annotation(scene: &FlatScene, landmarks_px: &[[f64; 2]]) -> FlatAnnotation {
    let cm = scene.placed().landmarks_cm();
    FlatAnnotation {
        category: scene.template.category,
        seed: scene.seed,
        landmarks: scene
            .template
            .category
            .landmark_names()
            .iter()
            .zip(landmarks_px.iter().zip(cm))
            .map(|(&name, (px, cm))| AnnotatedLandmark {
                name,
                x: px[0],
                y: px[1],
                x_cm: cm[0],
                y_cm: cm[1],
            })
            .collect(),
        camera: scene.camera,
    }
}

/// One flat garment drawn on the table: the image, its exact mask, its annotation and the same
/// table without the garment.
#[derive(Debug, Clone)]
pub struct DrawnGarment {
    pub image: image::RgbImage,
    pub mask: image::GrayImage,
    pub annotation: FlatAnnotation,
    pub empty_table: image::RgbImage,
}

/// Draws a flat garment of `category` from `seed` (the default shape ranges).
pub fn draw(category: Category, seed: u64) -> DrawnGarment {
    let scene = FlatScene::sample(category, seed, &ShapeRanges::default());
    let rendered = scene.render();
    DrawnGarment {
        annotation: annotation(&scene, &rendered.landmarks_px),
        image: rendered.image,
        mask: rendered.mask,
        empty_table: scene.render_empty_table(),
    }
}

/// One demo scene's result.
#[derive(Debug, Serialize)]
struct DemoResult {
    category: Category,
    seed: u64,
    /// The category `auto` chose, or its error.
    auto: std::result::Result<Category, String>,
    /// With the category given: every landmark's displacement on the table (cm) and in pixels,
    /// or the error.
    landmarks: std::result::Result<Vec<LandmarkError>, String>,
    timings_ms: Option<recognizer::StageTimings>,
}

#[derive(Debug, Serialize)]
struct LandmarkError {
    name: &'static str,
    error_cm: f64,
    error_px: f64,
}

/// One category's demo scores.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoSummary {
    pub category: Category,
    pub scenes: u64,
    /// Scenes where `auto` named the category.
    pub auto_right: usize,
    /// Scenes where every landmark was within 3 px.
    pub within_3_px: usize,
    pub median_error_cm: Option<f64>,
    pub mean_error_cm: f64,
    pub median_recognize_ms: Option<f64>,
}

/// `count` scenes of each category from `seed` on, recognised with the embedded model: the first
/// of each is written to `out` with its overlay; every result goes to `out/demo.json`.
pub fn demo(out: &Path, seed: u64, count: u64) -> Result<Vec<DemoSummary>> {
    let recognizer = Recognizer::new(Model::default()).map_err(|source| crate::Error::Model {
        origin: "(embedded)".to_string(),
        source,
    })?;
    let mut rows = Vec::new();
    let mut summaries = Vec::new();
    for (k, category) in Category::ALL.into_iter().enumerate() {
        let (mut cm, mut total_ms) = (Vec::new(), Vec::new());
        let (mut auto_right, mut within_3_px) = (0, 0);
        for i in 0..count {
            let seed = seed + 1000 * k as u64 + i;
            let scene = FlatScene::sample(category, seed, &ShapeRanges::default());
            let rendered = scene.render();
            let known = recognizer.recognize(&rendered.image, CategoryChoice::Known(category));
            let auto = recognizer.recognize(&rendered.image, CategoryChoice::Auto);
            if i == 0 {
                let name = category.as_str();
                files::write_png(&out.join(format!("{name}.png")), &rendered.image)?;
                files::write_json(
                    &out.join(format!("{name}.json")),
                    &annotation(&scene, &rendered.landmarks_px),
                )?;
                if let Ok(r) = &known {
                    files::write_png(
                        &out.join(format!("{name}_overlay.png")),
                        &overlay::draw(&rendered.image, &RecognitionOverlay::of(r)),
                    )?;
                }
            }
            let landmarks = known.as_ref().map_err(ToString::to_string).map(|r| {
                let found: Vec<[f64; 2]> = r.landmarks.iter().map(|l| [l.x, l.y]).collect();
                let px =
                    garment::landmark_errors(category, &found, &rendered.landmarks_px, |a, b| {
                        (a[0] - b[0]).hypot(a[1] - b[1])
                    });
                let on_table = |p: [f64; 2]| {
                    scene
                        .camera
                        .table_from_pixel(p)
                        .expect("the camera looks at the table")
                };
                let in_cm =
                    garment::landmark_errors(category, &found, &rendered.landmarks_px, |a, b| {
                        let (a, b) = (on_table(a), on_table(b));
                        (a[0] - b[0]).hypot(a[1] - b[1])
                    });
                category
                    .landmark_names()
                    .iter()
                    .zip(in_cm.into_iter().zip(px))
                    .map(|(&name, (error_cm, error_px))| LandmarkError {
                        name,
                        error_cm,
                        error_px,
                    })
                    .collect::<Vec<_>>()
            });
            if let Ok(errors) = &landmarks {
                cm.extend(errors.iter().map(|e| e.error_cm));
                within_3_px += usize::from(errors.iter().all(|e| e.error_px <= 3.0));
            }
            if let Ok(r) = &known {
                total_ms.push(r.timings_ms.total);
            }
            let auto = auto.map(|r| r.category).map_err(|e| e.to_string());
            auto_right += usize::from(auto.as_ref() == Ok(&category));
            rows.push(DemoResult {
                category,
                seed,
                auto,
                landmarks,
                timings_ms: known.as_ref().ok().map(|r| r.timings_ms),
            });
        }
        summaries.push(DemoSummary {
            category,
            scenes: count,
            auto_right,
            within_3_px,
            median_error_cm: median(&cm),
            mean_error_cm: cm.iter().sum::<f64>() / cm.len().max(1) as f64,
            median_recognize_ms: median(&total_ms),
        });
    }
    files::write_json(&out.join("demo.json"), &rows)?;
    Ok(summaries)
}
