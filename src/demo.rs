//! `foldbench draw` and `foldbench demo`: flat garments drawn by the simulator's renderer, and
//! the recognizer run on them against their exact landmarks.

use std::path::{Path, PathBuf};

use anyhow::Result;
use garment::Category;
use recognizer::{CategoryChoice, Model, Recognizer};
use serde::Serialize;
use sim::camera::Camera;
use sim::flat_scene::FlatScene;
use sim::template::ShapeRanges;

use crate::files;

#[derive(Debug, clap::Args)]
pub struct DrawArgs {
    /// towel, pants, short-sleeved or long-sleeved.
    #[arg(long)]
    category: String,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The image (PNG).
    #[arg(long)]
    out: PathBuf,
    /// The ground-truth mask (PNG, 255 on the garment).
    #[arg(long)]
    mask: Option<PathBuf>,
    /// The annotation (JSON): landmarks in pixels and table centimetres, camera, seed.
    #[arg(long)]
    annotation: Option<PathBuf>,
    /// The same table without the garment (PNG), to learn the background from.
    #[arg(long)]
    empty_table: Option<PathBuf>,
}

/// One landmark of an annotation.
#[derive(Debug, Serialize)]
struct AnnotatedLandmark {
    name: &'static str,
    x: f64,
    y: f64,
    x_cm: f64,
    y_cm: f64,
}

#[derive(Debug, Serialize)]
struct Annotation {
    category: Category,
    seed: u64,
    landmarks: Vec<AnnotatedLandmark>,
    camera: Camera,
}

fn annotation(scene: &FlatScene, landmarks_px: &[[f64; 2]]) -> Annotation {
    let cm = scene.placed().landmarks_cm();
    Annotation {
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

pub fn draw(args: &DrawArgs) -> Result<()> {
    let category: Category = args.category.parse()?;
    let scene = FlatScene::sample(category, args.seed, &ShapeRanges::default());
    let rendered = scene.render();
    files::write_png(&args.out, &rendered.image)?;
    if let Some(path) = &args.mask {
        files::write_atomic(
            path,
            &files::png_bytes(&image::DynamicImage::ImageLuma8(rendered.mask.clone()))?,
        )?;
    }
    if let Some(path) = &args.annotation {
        files::write_json(path, &annotation(&scene, &rendered.landmarks_px))?;
    }
    if let Some(path) = &args.empty_table {
        files::write_png(path, &scene.render_empty_table())?;
    }
    Ok(())
}

/// One demo row.
#[derive(Debug, Serialize)]
struct DemoResult {
    truth: Category,
    recognised: Option<Category>,
    error: Option<String>,
    /// Per landmark displacement on the table, cm.
    landmark_errors_cm: Vec<(String, f64)>,
    max_error_px: Option<f64>,
    total_ms: Option<f64>,
    timings: Option<recognizer::StageTimings>,
}

pub fn demo(out: &Path, seed: u64) -> Result<()> {
    let recognizer = Recognizer::new(Model::default())?;
    let mut rows = Vec::new();
    for (k, category) in Category::ALL.into_iter().enumerate() {
        let scene = FlatScene::sample(category, seed + k as u64, &ShapeRanges::default());
        let rendered = scene.render();
        let name = category.as_str();
        files::write_png(&out.join(format!("{name}.png")), &rendered.image)?;
        files::write_json(
            &out.join(format!("{name}.json")),
            &annotation(&scene, &rendered.landmarks_px),
        )?;
        let row = match recognizer.recognize(&rendered.image, CategoryChoice::Auto) {
            Ok(r) => {
                files::write_png(
                    &out.join(format!("{name}_overlay.png")),
                    &crate::overlay::draw(&rendered.image, &r),
                )?;
                let errors: Vec<(String, f64, f64)> =
                    if r.category.landmark_names() == category.landmark_names() {
                        let found: Vec<[f64; 2]> = r.landmarks.iter().map(|l| [l.x, l.y]).collect();
                        let px = garment::landmark_errors(
                            category,
                            &found,
                            &rendered.landmarks_px,
                            |a, b| (a[0] - b[0]).hypot(a[1] - b[1]),
                        );
                        let cm = garment::landmark_errors(
                            category,
                            &found,
                            &rendered.landmarks_px,
                            |a, b| {
                                let (a, b) = (
                                    scene.camera.table_from_pixel(a).expect("table"),
                                    scene.camera.table_from_pixel(b).expect("table"),
                                );
                                (a[0] - b[0]).hypot(a[1] - b[1])
                            },
                        );
                        category
                            .landmark_names()
                            .iter()
                            .zip(cm.into_iter().zip(px))
                            .map(|(n, (c, p))| ((*n).to_owned(), c, p))
                            .collect()
                    } else {
                        Vec::new()
                    };
                DemoResult {
                    truth: category,
                    recognised: Some(r.category),
                    error: None,
                    max_error_px: errors.iter().map(|e| e.2).reduce(f64::max),
                    landmark_errors_cm: errors.into_iter().map(|(n, cm, _)| (n, cm)).collect(),
                    total_ms: Some(r.timings_ms.total),
                    timings: Some(r.timings_ms),
                }
            }
            Err(e) => DemoResult {
                truth: category,
                recognised: None,
                error: Some(e.to_string()),
                landmark_errors_cm: Vec::new(),
                max_error_px: None,
                total_ms: None,
                timings: None,
            },
        };
        eprintln!(
            "{:<14} recognised as {:<14} max landmark error {:>6} px  {:>7} ms{}{}",
            category.as_str(),
            row.recognised.map_or("-".to_owned(), |c| c.to_string()),
            row.max_error_px
                .map_or("-".to_owned(), |e| format!("{e:.2}")),
            row.total_ms.map_or("-".to_owned(), |t| format!("{t:.1}")),
            row.timings.map_or(String::new(), |t| format!(
                " (segmentation {:.1}, contour {:.1}, simplification {:.1}, matching {:.1})",
                t.segmentation, t.contour, t.simplification, t.matching
            )),
            row.error
                .as_ref()
                .map_or(String::new(), |e| format!("  error: {e}")),
        );
        rows.push(row);
    }
    files::write_json(&out.join("demo.json"), &rows)?;
    eprintln!("wrote {}", out.join("demo.json").display());
    Ok(())
}
