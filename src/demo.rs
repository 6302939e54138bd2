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

/// `count` scenes of each category from `seed` on: the first of each is written with its
/// overlay; every result goes to `demo.json`; a summary line per category is printed.
pub fn demo(out: &Path, seed: u64, count: u64) -> Result<()> {
    let recognizer = Recognizer::new(Model::default())?;
    let mut rows = Vec::new();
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
                        &crate::overlay::draw(&rendered.image, r),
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
        let mean_cm = cm.iter().sum::<f64>() / cm.len().max(1) as f64;
        eprintln!(
            "{:<14} {count} scenes: auto right {auto_right}, every landmark within 3 px {within_3_px}; landmark error median {} cm, mean {mean_cm:.3} cm; recognize median {} ms",
            category.as_str(),
            crate::evaluate::median(&cm).map_or("-".into(), |m| format!("{m:.3}")),
            crate::evaluate::median(&total_ms).map_or("-".into(), |m| format!("{m:.1}")),
        );
    }
    files::write_json(&out.join("demo.json"), &rows)?;
    eprintln!("wrote {}", out.join("demo.json").display());
    Ok(())
}
