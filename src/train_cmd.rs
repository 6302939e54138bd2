//! `foldbench train DATA/train --out MODEL.json`: learns the recognizer's model from a generated
//! training split (the paper's Sec. 2.1, 3.1; the algorithms are `recognizer::training`).
//!
//! Every fourth sample of each category (by index) is held out. The background GMM and the angle
//! distributions are learned from the others (the angles measured on each image's approximating
//! polygon with the default N at the vertices nearest the true landmarks, as the matcher sees
//! them: see `recognizer::training`). The floor of the angle deviations is chosen among
//! [`ANGLE_FLOOR_CANDIDATES_DEG`] by `auto`'s accuracy on the held-out samples; then N, the number of approximation vertices, is
//! chosen per category as the candidate with the lowest mean landmark error on the held-out
//! samples (each segmented once, then fitted with every candidate N; a failed fit counts
//! [`FAILURE_PENALTY_PX`] per landmark). A category with no held-out sample keeps the embedded
//! N = 2M + 4. Writes the model, `angles.png` beside it (the Fig. 5 distributions over the
//! training angles), and prints what it learned as JSON.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use garment::Category;
use rayon::prelude::*;
use recognizer::polygon_approximation::Point;
use recognizer::polygonal_model::{class_names, inner_angles, vertex_classes};
use recognizer::training::{
    MAX_BACKGROUND_SAMPLES, approximation_angles, background_cells, learn_angles, learn_background,
};
use recognizer::{CategoryChoice, Model, Recognizer};
use serde::Serialize;

use crate::dataset::{StoredSample, list_samples, read_mask};
use crate::files;
use crate::plot::{self, Item, Panel};

/// The error a failed held-out fit counts per landmark.
pub const FAILURE_PENALTY_PX: f64 = 200.0;

/// A landmark farther than this from every approximation vertex is not measured on the
/// approximation (its landmark polygon's angles are used for that image).
pub const APPROXIMATION_MATCH_PX: f64 = 10.0;

/// Candidate floors of the angle deviations, degrees; `train` keeps the one with the best `auto`
/// accuracy on the held-out samples (the smallest on ties).
pub const ANGLE_FLOOR_CANDIDATES_DEG: [f64; 4] = [2.0, 4.0, 6.0, 8.0];

/// The floor without held-out samples to choose on.
pub const DEFAULT_ANGLE_FLOOR_DEG: f64 = 4.0;

/// One of every this many samples of a category is held out for choosing N.
pub const HELD_OUT_EVERY: usize = 4;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The training split folder of a generated data set (`DIR/train`).
    pub data: PathBuf,
    /// Where to write the model (JSON).
    #[arg(long)]
    pub out: PathBuf,
    /// Worker threads (default: `RAYON_NUM_THREADS`, else the number of cores).
    #[arg(long)]
    pub threads: Option<usize>,
}

#[derive(Debug, Serialize)]
pub struct ClassSummary {
    pub class: &'static str,
    pub mean_deg: f64,
    pub std_deg: f64,
    pub samples: usize,
}

#[derive(Debug, Serialize)]
pub struct FloorCandidate {
    pub min_std_deg: f64,
    pub held_out_accuracy: f64,
}

#[derive(Debug, Serialize)]
pub struct Candidate {
    pub polygon_vertices: usize,
    pub mean_error_px: f64,
    pub failures: usize,
}

#[derive(Debug, Serialize)]
pub struct CategorySummary {
    pub fit_samples: usize,
    /// Fit samples whose angles were measured on the approximating polygon (the others on
    /// their landmark polygon).
    pub measured_on_approximation: usize,
    pub held_out_samples: usize,
    pub angles: Vec<ClassSummary>,
    pub candidates: Vec<Candidate>,
    pub polygon_vertices: usize,
}

#[derive(Debug, Serialize)]
pub struct TrainingSummary {
    pub samples: usize,
    pub background_cells: usize,
    pub background_components: usize,
    pub log_p_f: f64,
    pub log_p_b: f64,
    pub angle_floor_candidates: Vec<FloorCandidate>,
    pub min_angle_std_deg: f64,
    pub categories: BTreeMap<Category, CategorySummary>,
}

/// The learned model, what was learned, and the angles plot.
#[derive(Debug)]
pub struct Trained {
    pub model: Model,
    pub summary: TrainingSummary,
    pub angles_plot: image::RgbImage,
}

pub fn run(args: &Args) -> Result<()> {
    let pool = crate::generate::thread_pool(args.threads)?;
    let trained = pool.install(|| train(&args.data))?;
    write(&trained, &args.out)?;
    let text = serde_json::to_string_pretty(&trained.summary).context("serialising the summary")?;
    #[allow(clippy::print_stdout)]
    {
        println!("{text}");
    }
    Ok(())
}

/// Writes the model and `angles.png` beside it.
pub fn write(trained: &Trained, model_path: &Path) -> Result<()> {
    let mut text = trained.model.to_json();
    text.push('\n');
    files::write_atomic(model_path, text.as_bytes())?;
    let dir = model_path.parent().unwrap_or(Path::new("."));
    files::write_png(&dir.join("angles.png"), &trained.angles_plot)
}

/// Whether a sample is held out: every [`HELD_OUT_EVERY`]th of its category, by index.
fn held_out_flags(samples: &[StoredSample]) -> Vec<bool> {
    let mut seen: BTreeMap<Category, usize> = BTreeMap::new();
    samples
        .iter()
        .map(|s| {
            let k = seen.entry(s.annotation.category).or_default();
            *k += 1;
            (*k).is_multiple_of(HELD_OUT_EVERY)
        })
        .collect()
}

fn landmark_points(s: &StoredSample) -> Vec<Point> {
    s.annotation.landmarks.iter().map(|l| [l.x, l.y]).collect()
}

/// A held-out training sample and its segmentation (none when segmentation failed).
struct HeldOut<'a> {
    sample: &'a StoredSample,
    segmented: Option<recognizer::Segmented>,
}

/// Learns a model from the training split folder.
pub fn train(split_dir: &Path) -> Result<Trained> {
    let samples = list_samples(split_dir)?;
    let held_out = held_out_flags(&samples);
    let fit: Vec<&StoredSample> = samples
        .iter()
        .zip(&held_out)
        .filter(|(_, h)| !**h)
        .map(|(s, _)| s)
        .collect();
    let mut model = Model::default();
    let params = model.segmentation;

    // Background: cells of every fit image, evenly thinned to the cap.
    let per_image: Vec<Vec<[f32; 3]>> = fit
        .par_iter()
        .map(|s| {
            let image = files::read_rgb(&s.paths.image)?;
            let (mask, w, h) = read_mask(&s.paths.mask)?;
            anyhow::ensure!(
                (w, h) == image.dimensions(),
                "{} is {w}×{h}, its image {}×{}",
                s.paths.mask.display(),
                image.width(),
                image.height()
            );
            Ok(background_cells(&image, &mask, &params)?)
        })
        .collect::<Result<_>>()?;
    let total: usize = per_image.iter().map(Vec::len).sum();
    let stride = total.div_ceil(MAX_BACKGROUND_SAMPLES).max(1);
    let cells: Vec<[f32; 3]> = per_image
        .iter()
        .flat_map(|c| c.iter().step_by(stride).copied())
        .collect();
    let background = learn_background(&cells, &params).context("learning the table's colours")?;
    let (log_p_f, log_p_b) = (background.log_p_f(), background.log_p_b());
    model.background = Some(background);

    // Angles at the landmarks as the matcher sees them: on each fit image's approximating
    // polygon (default N); the landmark polygon's own where the approximation misses one.
    let with_background = Recognizer::new(model.clone()).context("the learned model is invalid")?;
    let measured: Vec<(Category, Vec<f64>, bool)> = fit
        .par_iter()
        .map(|s| {
            let image = files::read_rgb(&s.paths.image)?;
            let category = s.annotation.category;
            let truth = landmark_points(s);
            let on_approximation = with_background
                .recognize(&image, CategoryChoice::Known(category))
                .ok()
                .and_then(|r| approximation_angles(&r.polygon, &truth, APPROXIMATION_MATCH_PX));
            Ok(match on_approximation {
                Some(angles) => (category, angles, true),
                None => (category, inner_angles(&truth), false),
            })
        })
        .collect::<Result<_>>()?;
    let mut training_angles: BTreeMap<Category, Vec<Vec<f64>>> = BTreeMap::new();
    let mut from_approximation: BTreeMap<Category, usize> = BTreeMap::new();
    for category in Category::ALL {
        let sets: Vec<Vec<f64>> = measured
            .iter()
            .filter(|m| m.0 == category)
            .map(|m| m.1.clone())
            .collect();
        from_approximation.insert(
            category,
            measured.iter().filter(|m| m.0 == category && m.2).count(),
        );
        if !sets.is_empty() {
            training_angles.insert(category, sets);
        }
    }
    let with_floor = |floor_deg: f64| -> Result<Model> {
        let mut m = model.clone();
        for (&category, sets) in &training_angles {
            m.garments
                .get_mut(&category)
                .expect("every category")
                .angles = learn_angles(category, sets, floor_deg)
                .with_context(|| format!("learning the {category} angles"))?;
        }
        Ok(m)
    };
    // The held-out samples, each segmented once: segmentation depends on neither the angles nor
    // N, so the floor and every N candidate are fitted to the same segmentations.
    let held: Vec<HeldOut> = samples
        .iter()
        .zip(&held_out)
        .filter(|(_, h)| **h)
        .collect::<Vec<_>>()
        .par_iter()
        .map(|(s, _)| {
            let image = files::read_rgb(&s.paths.image)?;
            Ok(HeldOut {
                sample: s,
                segmented: with_background.segment(&image).ok(),
            })
        })
        .collect::<Result<_>>()?;
    // The deviation floor: `auto`'s accuracy on the held-out samples.
    let mut floors = Vec::new();
    for floor_deg in ANGLE_FLOOR_CANDIDATES_DEG {
        let recognizer =
            Recognizer::new(with_floor(floor_deg)?).context("the learned model is invalid")?;
        let right = held
            .par_iter()
            .filter(|h| {
                h.segmented.as_ref().is_some_and(|seg| {
                    recognizer
                        .recognize_segmented(seg, CategoryChoice::Auto)
                        .is_ok_and(|r| r.category == h.sample.annotation.category)
                })
            })
            .count();
        floors.push(FloorCandidate {
            min_std_deg: floor_deg,
            held_out_accuracy: right as f64 / held.len().max(1) as f64,
        });
    }
    let floor_deg = if held.is_empty() {
        DEFAULT_ANGLE_FLOOR_DEG
    } else {
        floors
            .iter()
            .max_by(|a, b| {
                a.held_out_accuracy
                    .total_cmp(&b.held_out_accuracy)
                    .then(b.min_std_deg.total_cmp(&a.min_std_deg))
            })
            .map_or(DEFAULT_ANGLE_FLOOR_DEG, |f| f.min_std_deg)
    };
    model = with_floor(floor_deg)?;
    let training_angles: BTreeMap<Category, Vec<Vec<f64>>> = training_angles
        .iter()
        .map(|(&category, sets)| {
            let mut by_class = vec![Vec::new(); class_names(category).len()];
            for set in sets {
                for (a, &k) in set.iter().zip(vertex_classes(category)) {
                    by_class[k].push(a.to_degrees());
                }
            }
            (category, by_class)
        })
        .collect();

    // N per category on the held-out samples.
    let mut categories = BTreeMap::new();
    for category in Category::ALL {
        let of_category: Vec<&HeldOut> = held
            .iter()
            .filter(|h| h.sample.annotation.category == category)
            .collect();
        let candidates = choose_polygon_vertices(&model, category, &of_category)?;
        let default_n = model.garment(category).polygon_vertices;
        let chosen = candidates
            .iter()
            .min_by(|a, b| {
                a.mean_error_px.total_cmp(&b.mean_error_px).then(
                    a.polygon_vertices
                        .abs_diff(default_n)
                        .cmp(&b.polygon_vertices.abs_diff(default_n)),
                )
            })
            .map_or(default_n, |c| c.polygon_vertices);
        model
            .garments
            .get_mut(&category)
            .expect("every category")
            .polygon_vertices = chosen;
        let params = model.garment(category);
        let angle_counts = training_angles
            .get(&category)
            .map(|c| c.iter().map(Vec::len).collect::<Vec<_>>());
        categories.insert(
            category,
            CategorySummary {
                fit_samples: fit
                    .iter()
                    .filter(|s| s.annotation.category == category)
                    .count(),
                measured_on_approximation: from_approximation.get(&category).copied().unwrap_or(0),
                held_out_samples: of_category.len(),
                angles: class_names(category)
                    .iter()
                    .enumerate()
                    .map(|(k, &class)| ClassSummary {
                        class,
                        mean_deg: params.angles[k].mean_rad().to_degrees(),
                        std_deg: params.angles[k].variance_rad2().sqrt().to_degrees(),
                        samples: angle_counts.as_ref().map_or(0, |c| c[k]),
                    })
                    .collect(),
                candidates,
                polygon_vertices: chosen,
            },
        );
    }
    let model = Recognizer::new(model)
        .context("the learned model is invalid")?
        .model()
        .clone();
    let angles_plot = angles_plot(&model, &training_angles);
    Ok(Trained {
        summary: TrainingSummary {
            samples: samples.len(),
            background_cells: cells.len(),
            background_components: params.background_components,
            log_p_f,
            log_p_b,
            angle_floor_candidates: floors,
            min_angle_std_deg: floor_deg,
            categories,
        },
        model,
        angles_plot,
    })
}

/// The mean held-out landmark error of every candidate N.
fn choose_polygon_vertices(
    model: &Model,
    category: Category,
    held: &[&HeldOut],
) -> Result<Vec<Candidate>> {
    if held.is_empty() {
        return Ok(Vec::new());
    }
    let m = category.landmark_count();
    let default_n = model.garment(category).polygon_vertices;
    let mut ns: Vec<usize> = (m + 2..=3 * m + 4).step_by(2).collect();
    if !ns.contains(&default_n) {
        ns.push(default_n);
        ns.sort_unstable();
    }
    let recognizers: Vec<Recognizer> = ns
        .iter()
        .map(|&n| {
            let mut candidate = model.clone();
            candidate
                .garments
                .get_mut(&category)
                .expect("every category")
                .polygon_vertices = n;
            Recognizer::new(candidate).context("a candidate model is invalid")
        })
        .collect::<Result<_>>()?;
    // Per held-out sample, per candidate: (summed error, failed).
    let per_sample: Vec<Vec<(f64, bool)>> = held
        .par_iter()
        .map(|h| {
            let truth = landmark_points(h.sample);
            let Some(segmented) = &h.segmented else {
                return vec![(FAILURE_PENALTY_PX * m as f64, true); ns.len()];
            };
            recognizers
                .iter()
                .map(
                    |r| match r.recognize_segmented(segmented, CategoryChoice::Known(category)) {
                        Ok(found) => {
                            let found: Vec<Point> =
                                found.landmarks.iter().map(|l| [l.x, l.y]).collect();
                            let errors =
                                garment::landmark_errors(category, &found, &truth, |a, b| {
                                    (a[0] - b[0]).hypot(a[1] - b[1])
                                });
                            (errors.iter().sum(), false)
                        }
                        Err(_) => (FAILURE_PENALTY_PX * m as f64, true),
                    },
                )
                .collect()
        })
        .collect();
    Ok(ns
        .iter()
        .enumerate()
        .map(|(k, &n)| Candidate {
            polygon_vertices: n,
            mean_error_px: per_sample.iter().map(|s| s[k].0).sum::<f64>() / (held.len() * m) as f64,
            failures: per_sample.iter().filter(|s| s[k].1).count(),
        })
        .collect())
}

/// Fig. 5: per category and class, the histogram of the training angles and the learned
/// normal density scaled to it.
fn angles_plot(model: &Model, training: &BTreeMap<Category, Vec<Vec<f64>>>) -> image::RgbImage {
    const BIN_DEG: f64 = 5.0;
    let colours = [plot::BLUE, plot::ORANGE, plot::GREEN, plot::RED];
    let panels: Vec<Panel> = Category::ALL
        .iter()
        .map(|&category| {
            let mut panel =
                Panel::new(format!("{category} inner angles"), [0.0, 360.0], [0.0, 1.0]);
            panel.x_label = "angle (degrees)".into();
            panel.y_label = "samples per 5 deg".into();
            let mut peak: f64 = 1.0;
            let names = class_names(category);
            for (k, &name) in names.iter().enumerate() {
                let c = colours[k % colours.len()];
                let d = model.garment(category).angles[k];
                let (mean, std) = (
                    d.mean_rad().to_degrees(),
                    d.variance_rad2().sqrt().to_degrees(),
                );
                panel
                    .legend
                    .push((c, format!("{name} {mean:.0}+-{std:.0}")));
                let angles = training
                    .get(&category)
                    .map(|a| a[k].as_slice())
                    .unwrap_or(&[]);
                let bins = (360.0 / BIN_DEG) as usize;
                let mut counts = vec![0usize; bins];
                for &a in angles {
                    counts[((a / BIN_DEG) as usize).min(bins - 1)] += 1;
                }
                peak = peak.max(counts.iter().copied().max().unwrap_or(0) as f64);
                panel.items.push(Item::Bars {
                    bars: counts
                        .iter()
                        .enumerate()
                        .filter(|(_, n)| **n > 0)
                        .map(|(b, &n)| (b as f64 * BIN_DEG, (b + 1) as f64 * BIN_DEG, n as f64))
                        .collect(),
                    colour: c,
                });
                // The density times samples × bin width: the histogram's expected height.
                let scale = angles.len().max(1) as f64 * BIN_DEG;
                let curve: Vec<[f64; 2]> = (0..=720)
                    .map(|i| {
                        let x = f64::from(i) * 0.5;
                        let z = (x - mean) / std;
                        [
                            x,
                            scale * (-0.5 * z * z).exp()
                                / (std * (2.0 * std::f64::consts::PI).sqrt()),
                        ]
                    })
                    .collect();
                peak = peak.max(
                    curve
                        .iter()
                        .map(|p| p[1])
                        .fold(0.0, f64::max)
                        .min(4.0 * peak),
                );
                panel.items.push(Item::Line {
                    points: curve,
                    colour: plot::GREY,
                    closed: false,
                });
            }
            panel.y_range = [0.0, peak * 1.1];
            panel
        })
        .collect();
    plot::render(&panels, 2, 640, 360)
}
