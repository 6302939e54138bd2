//! The training procedure: a recognizer model learned from annotated images (the paper's
//! Sec. 2.1, 3.1; the learning algorithms are `recognizer::training`), with the choices the paper
//! leaves open made on held-out samples.
//!
//! Every [`HELD_OUT_EVERY`]th sample of each category (in the order given) is held out. The
//! background GMM and the angle distributions are learned from the others (the angles measured
//! on each image's approximating polygon with the default N at the vertices nearest the true
//! landmarks, as the matcher sees them: see `recognizer::training`). The floor of the angle
//! deviations is chosen among [`ANGLE_FLOOR_CANDIDATES_DEG`] by `auto`'s accuracy on the held-out
//! samples; then N, the number of approximation vertices, is chosen per category by the mean
//! landmark error on the held-out samples (each segmented once, then fitted with every
//! candidate N; a failed fit counts [`FAILURE_PENALTY_PX`] per landmark): the candidate nearest
//! the embedded N = 2M + 4 among those within one standard error of the lowest
//! ([`choose_polygon_vertices`]). A category with no held-out sample keeps the embedded N.
//!
//! The procedure works on samples in memory ([`TrainingSample`]); [`load_training_set`] reads
//! any data set into them ([`crate::sample_set`]: foldbench's own, COCO, CTU; several can be
//! joined), [`load_training_split`] a generated split. Images without labelled landmarks or
//! whose garment is not spread are left out. Where an image has no annotated mask, the
//! background is learned outside its landmark polygon grown by [`POLYGON_MARGIN`] of the
//! image's larger side, so the garment's outline beyond its straight polygon edges does not
//! count as table.
//!
//! Cost: one segmentation per sample, then per held-out sample one fit per floor candidate and
//! per N candidate (matching is O(N²) per candidate, milliseconds).

use std::collections::BTreeMap;
use std::path::Path;

use garment::Category;
use image::RgbImage;
use rayon::prelude::*;
use recognizer::background_model::BackgroundModel;
use recognizer::model::SegmentationParams;
use recognizer::polygon_approximation::Point;
use recognizer::polygonal_model::{class_names, inner_angles, vertex_classes};
use recognizer::training::{
    MAX_BACKGROUND_SAMPLES, approximation_angles, background_cells, learn_angles, learn_background,
};
use recognizer::{CategoryChoice, Model, Recognizer, Segmented};
use serde::Serialize;
pub use sim::scenario::TrainedBackground;

use crate::dataset::Mask;
use crate::error::{Error, Result};
use crate::external_dataset::polygon_fill;
use crate::files;
use crate::progress::Progress;
use crate::report::model::TruthKind;
use crate::sample_set::{self, AnnotatedImage, SampleSet};

/// A landmark polygon standing in for a mask is grown by this fraction of the image's larger
/// side before the background is learned outside it: curved outlines (a shoulder, a waist)
/// bulge beyond the polygon's straight edges by a few percent of the garment's size.
pub const POLYGON_MARGIN: f64 = 0.02;

/// The error a failed held-out fit counts per landmark.
pub const FAILURE_PENALTY_PX: f64 = 200.0;

/// A landmark farther than this from every approximation vertex is not measured on the
/// approximation (its landmark polygon's angles are used for that image).
pub const APPROXIMATION_MATCH_PX: f64 = 10.0;

/// Candidate floors of the angle deviations, degrees; the one with the best `auto` accuracy on
/// the held-out samples is kept (the smallest on ties).
pub const ANGLE_FLOOR_CANDIDATES_DEG: [f64; 4] = [2.0, 4.0, 6.0, 8.0];

/// The floor without held-out samples to choose on.
pub const DEFAULT_ANGLE_FLOOR_DEG: f64 = 4.0;

/// One of every this many samples of a category is held out for the choices.
pub const HELD_OUT_EVERY: usize = 4;

/// One annotated training image.
#[derive(Debug, Clone)]
pub struct TrainingSample {
    pub category: Category,
    pub image: RgbImage,
    /// The garment's ground-truth mask, of the image's size.
    pub mask: Mask,
    /// The true landmarks, pixels, in the category's landmark order.
    pub landmarks_px: Vec<Point>,
}

/// Reads every sample of a generated split folder into memory (in index order).
pub fn load_training_split(
    split_dir: &Path,
    progress: &dyn Progress,
) -> Result<Vec<TrainingSample>> {
    Ok(load_training_set(&sample_set::native(split_dir)?, progress)?.samples)
}

/// A data set's training samples and the images left out.
#[derive(Debug, Clone)]
pub struct LoadedSamples {
    pub samples: Vec<TrainingSample>,
    /// The images left out, each with the reason.
    pub left_out: Vec<String>,
}

/// Reads the images of `set` with labelled landmarks and a spread garment into memory (in the
/// set's order), each with its garment mask (see the module doc for sets without masks).
pub fn load_training_set(set: &SampleSet, progress: &dyn Progress) -> Result<LoadedSamples> {
    progress.start(
        &format!("reading {}", set.path.display()),
        set.images.len(),
        "samples",
    );
    let read: Vec<Result<std::result::Result<TrainingSample, String>>> = set
        .images
        .par_iter()
        .map(|s| {
            let sample = match (&s.landmarks_px, &s.not_spread) {
                (None, _) => Ok(Err(format!("{}: no labelled landmarks", s.label()))),
                (_, Some(shape)) => Ok(Err(format!("{}: not spread ({shape})", s.label()))),
                (Some(landmarks_px), None) => read_training_sample(s, landmarks_px).map(Ok),
            };
            progress.advance();
            sample.map_err(|e: Error| e.in_sample("training sample", s.index))
        })
        .collect();
    progress.finish();
    let mut loaded = LoadedSamples {
        samples: Vec::new(),
        left_out: Vec::new(),
    };
    for r in read {
        match r? {
            Ok(sample) => loaded.samples.push(sample),
            Err(why) => loaded.left_out.push(why),
        }
    }
    Ok(loaded)
}

/// One image's pixels and garment mask.
fn read_training_sample(s: &AnnotatedImage, landmarks_px: &[Point]) -> Result<TrainingSample> {
    let image = files::read_rgb(&s.image)?;
    let (mut mask, kind) = s
        .truth_mask(image.width(), image.height())?
        .ok_or_else(|| {
            Error::Invalid(format!(
                "{} has no garment region to learn the table from",
                s.label()
            ))
        })?;
    if kind == TruthKind::LandmarkPolygon {
        let radius = (POLYGON_MARGIN * f64::from(mask.width.max(mask.height))).round() as usize;
        mask.pixels = polygon_fill::dilate(
            &mask.pixels,
            mask.width as usize,
            mask.height as usize,
            radius,
        );
    }
    Ok(TrainingSample {
        category: s.category,
        image,
        mask,
        landmarks_px: landmarks_px.to_vec(),
    })
}

/// One angle class's learned distribution.
#[derive(Debug, Clone, Serialize)]
pub struct ClassSummary {
    pub class: &'static str,
    pub mean_deg: f64,
    pub std_deg: f64,
    pub samples: usize,
}

/// `auto`'s held-out accuracy with one floor of the angle deviations.
#[derive(Debug, Clone, Serialize)]
pub struct FloorCandidate {
    pub min_std_deg: f64,
    pub held_out_accuracy: f64,
}

/// The held-out landmark error with one N.
#[derive(Debug, Clone, Serialize)]
pub struct Candidate {
    pub polygon_vertices: usize,
    pub mean_error_px: f64,
    /// The standard error of `mean_error_px` over the held-out samples (each sample's mean
    /// landmark error one observation).
    pub standard_error_px: f64,
    pub failures: usize,
}

/// What was learned for one category.
#[derive(Debug, Clone, Serialize)]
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

/// What the learned table's colour model was learned from.
#[derive(Debug, Clone, Serialize)]
pub struct BackgroundSummary {
    pub cells: usize,
    pub components: usize,
    pub log_p_f: f64,
    pub log_p_b: f64,
}

/// `training.json`: what was learned and chosen.
#[derive(Debug, Clone, Serialize)]
pub struct TrainingSummary {
    pub samples: usize,
    /// The learned table; `None` for a model that segments with the `auto` background.
    pub background: Option<BackgroundSummary>,
    pub angle_floor_candidates: Vec<FloorCandidate>,
    pub min_angle_std_deg: f64,
    pub categories: BTreeMap<Category, CategorySummary>,
}

/// The training angles of one category, degrees, by angle class (the paper's Fig. 5 data).
#[derive(Debug, Clone, PartialEq)]
pub struct ClassAngles {
    pub category: Category,
    pub by_class_deg: Vec<Vec<f64>>,
}

/// The learned model, what was learned, and the angles it was learned from.
#[derive(Debug, Clone)]
pub struct Trained {
    pub model: Model,
    pub summary: TrainingSummary,
    pub angles: Vec<ClassAngles>,
}

/// Whether each sample is held out: every [`HELD_OUT_EVERY`]th of its category, in order.
fn held_out_flags(samples: &[TrainingSample]) -> Vec<bool> {
    let mut seen: BTreeMap<Category, usize> = BTreeMap::new();
    samples
        .iter()
        .map(|s| {
            let k = seen.entry(s.category).or_default();
            *k += 1;
            (*k).is_multiple_of(HELD_OUT_EVERY)
        })
        .collect()
}

/// A held-out sample and its segmentation (none when segmentation failed).
struct HeldOut<'a> {
    sample: &'a TrainingSample,
    segmented: Option<Segmented>,
}

/// An angle set measured on one fit sample.
struct MeasuredAngles {
    category: Category,
    angles_rad: Vec<f64>,
    on_approximation: bool,
}

fn invalid_model(e: recognizer::ModelError) -> Error {
    Error::Model {
        origin: "learned".to_string(),
        source: e,
    }
}

/// A learned table and what it was learned from.
struct LearnedTable {
    model: BackgroundModel,
    summary: BackgroundSummary,
}

/// The table's colour model from the cells of every fit image outside its garment, evenly
/// thinned to [`MAX_BACKGROUND_SAMPLES`].
fn learn_table(fit: &[&TrainingSample], params: &SegmentationParams) -> Result<LearnedTable> {
    let per_image: Vec<Vec<[f32; 3]>> = fit
        .par_iter()
        .map(|s| background_cells(&s.image, &s.mask.pixels, params))
        .collect::<Result<_, _>>()
        .map_err(|source| Error::Training {
            what: "the table's colours".to_string(),
            source,
        })?;
    let total: usize = per_image.iter().map(Vec::len).sum();
    let stride = total.div_ceil(MAX_BACKGROUND_SAMPLES).max(1);
    let cells: Vec<[f32; 3]> = per_image
        .iter()
        .flat_map(|c| c.iter().step_by(stride).copied())
        .collect();
    let model = learn_background(&cells, params).map_err(|source| Error::Training {
        what: "the table's colours".to_string(),
        source,
    })?;
    let summary = BackgroundSummary {
        cells: cells.len(),
        components: params.background_components,
        log_p_f: model.log_p_f(),
        log_p_b: model.log_p_b(),
    };
    Ok(LearnedTable { model, summary })
}

/// Learns a model from `samples` on the current rayon pool, with the background `background`.
pub fn train(samples: &[TrainingSample], background: TrainedBackground) -> Result<Trained> {
    if samples.is_empty() {
        return Err(Error::Invalid("no training samples".to_string()));
    }
    let held_out = held_out_flags(samples);
    let fit: Vec<&TrainingSample> = samples
        .iter()
        .zip(&held_out)
        .filter(|(_, h)| !**h)
        .map(|(s, _)| s)
        .collect();
    let mut model = Model::default();
    let params = model.segmentation;

    let background_summary = match background {
        TrainedBackground::Learned => {
            let learned = learn_table(&fit, &params)?;
            model.background = Some(learned.model);
            Some(learned.summary)
        }
        TrainedBackground::Auto => None,
    };

    // Angles at the landmarks as the matcher sees them: on each fit image's approximating
    // polygon (default N); the landmark polygon's own where the approximation misses one.
    let with_background = Recognizer::new(model.clone()).map_err(invalid_model)?;
    let measured: Vec<MeasuredAngles> = fit
        .par_iter()
        .map(|s| {
            let on_approximation = with_background
                .recognize(&s.image, CategoryChoice::Known(s.category))
                .ok()
                .and_then(|r| {
                    approximation_angles(&r.polygon, &s.landmarks_px, APPROXIMATION_MATCH_PX)
                });
            match on_approximation {
                Some(angles_rad) => MeasuredAngles {
                    category: s.category,
                    angles_rad,
                    on_approximation: true,
                },
                None => MeasuredAngles {
                    category: s.category,
                    angles_rad: inner_angles(&s.landmarks_px),
                    on_approximation: false,
                },
            }
        })
        .collect();
    let mut training_angles: BTreeMap<Category, Vec<Vec<f64>>> = BTreeMap::new();
    let mut from_approximation: BTreeMap<Category, usize> = BTreeMap::new();
    for category in Category::ALL {
        let sets: Vec<Vec<f64>> = measured
            .iter()
            .filter(|m| m.category == category)
            .map(|m| m.angles_rad.clone())
            .collect();
        from_approximation.insert(
            category,
            measured
                .iter()
                .filter(|m| m.category == category && m.on_approximation)
                .count(),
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
                .expect("the default model has every category")
                .angles =
                learn_angles(category, sets, floor_deg).map_err(|source| Error::Training {
                    what: format!("the {category} angles"),
                    source,
                })?;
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
        .map(|(s, _)| HeldOut {
            sample: s,
            segmented: with_background.segment(&s.image).ok(),
        })
        .collect();
    // The deviation floor: `auto`'s accuracy on the held-out samples.
    let mut floors = Vec::new();
    for floor_deg in ANGLE_FLOOR_CANDIDATES_DEG {
        let recognizer = Recognizer::new(with_floor(floor_deg)?).map_err(invalid_model)?;
        let right = held
            .par_iter()
            .filter(|h| {
                h.segmented.as_ref().is_some_and(|seg| {
                    recognizer
                        .recognize_segmented(seg, CategoryChoice::Auto)
                        .is_ok_and(|r| r.category == h.sample.category)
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
    let angles: Vec<ClassAngles> = training_angles
        .iter()
        .map(|(&category, sets)| {
            let mut by_class_deg = vec![Vec::new(); class_names(category).len()];
            for set in sets {
                for (a, &k) in set.iter().zip(vertex_classes(category)) {
                    by_class_deg[k].push(a.to_degrees());
                }
            }
            ClassAngles {
                category,
                by_class_deg,
            }
        })
        .collect();

    // N per category on the held-out samples.
    let mut categories = BTreeMap::new();
    for category in Category::ALL {
        let of_category: Vec<&HeldOut> = held
            .iter()
            .filter(|h| h.sample.category == category)
            .collect();
        let candidates = polygon_vertex_candidates(&model, category, &of_category)?;
        let default_n = model.garment(category).polygon_vertices;
        let chosen = choose_polygon_vertices(&candidates, default_n);
        model
            .garments
            .get_mut(&category)
            .expect("the default model has every category")
            .polygon_vertices = chosen;
        let params = model.garment(category);
        let angle_counts = angles
            .iter()
            .find(|a| a.category == category)
            .map(|a| a.by_class_deg.iter().map(Vec::len).collect::<Vec<_>>());
        categories.insert(
            category,
            CategorySummary {
                fit_samples: fit.iter().filter(|s| s.category == category).count(),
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
        .map_err(invalid_model)?
        .model()
        .clone();
    Ok(Trained {
        summary: TrainingSummary {
            samples: samples.len(),
            background: background_summary,
            angle_floor_candidates: floors,
            min_angle_std_deg: floor_deg,
            categories,
        },
        model,
        angles,
    })
}

/// The N to keep: of the candidates whose mean held-out error lies within one standard error
/// of the lowest (the one-standard-error rule of model selection: Breiman et al., *Classification
/// and Regression Trees*, 1984, Sec. 3.4.3), the one nearest `default_n`, then the lower error.
/// A few held-out samples whose fits fail or turn dominate the mean, so candidates that differ
/// by less than that noise are not told apart by it, and the default N, which fits the real
/// photographs, is kept unless another is clearly better. `default_n` with no candidates.
pub fn choose_polygon_vertices(candidates: &[Candidate], default_n: usize) -> usize {
    let Some(best) = candidates
        .iter()
        .min_by(|a, b| a.mean_error_px.total_cmp(&b.mean_error_px))
    else {
        return default_n;
    };
    let bound = best.mean_error_px + best.standard_error_px;
    candidates
        .iter()
        .filter(|c| c.mean_error_px <= bound)
        .min_by(|a, b| {
            a.polygon_vertices
                .abs_diff(default_n)
                .cmp(&b.polygon_vertices.abs_diff(default_n))
                .then(a.mean_error_px.total_cmp(&b.mean_error_px))
        })
        .map_or(default_n, |c| c.polygon_vertices)
}

/// The mean held-out landmark error of every candidate N of `category`.
fn polygon_vertex_candidates(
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
                .expect("the default model has every category")
                .polygon_vertices = n;
            Recognizer::new(candidate).map_err(invalid_model)
        })
        .collect::<Result<_>>()?;
    // Per held-out sample, per candidate: the summed error and whether the fit failed.
    let per_sample: Vec<Vec<(f64, bool)>> = held
        .par_iter()
        .map(|h| {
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
                            let errors = garment::landmark_errors(
                                category,
                                &found,
                                &h.sample.landmarks_px,
                                |a, b| (a[0] - b[0]).hypot(a[1] - b[1]),
                            );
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
        .map(|(k, &n)| {
            // Each sample's mean landmark error, then their mean and its standard error.
            let errors: Vec<f64> = per_sample.iter().map(|s| s[k].0 / m as f64).collect();
            let count = errors.len() as f64;
            let mean = errors.iter().sum::<f64>() / count;
            let variance = if errors.len() > 1 {
                errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (count - 1.0)
            } else {
                0.0
            };
            Candidate {
                polygon_vertices: n,
                mean_error_px: mean,
                standard_error_px: (variance / count).sqrt(),
                failures: per_sample.iter().filter(|s| s[k].1).count(),
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model_file::ModelFile;
    use sim::flat_scene::FlatScene;
    use sim::table_texture::{Surface, TableTexture};
    use sim::template::ShapeRanges;

    /// A flat garment drawn by the renderer, with its exact mask and landmarks.
    fn drawn(category: Category, seed: u64) -> TrainingSample {
        let rendered = FlatScene::sample(category, seed, &ShapeRanges::default()).render();
        let (width, height) = rendered.mask.dimensions();
        TrainingSample {
            category,
            mask: Mask {
                width,
                height,
                pixels: rendered.mask.pixels().map(|p| p[0] > 127).collect(),
            },
            image: rendered.image,
            landmarks_px: rendered.landmarks_px,
        }
    }

    /// Four drawn garments of each category: three to learn from, one held out.
    fn four_of_each_category() -> Vec<TrainingSample> {
        Category::ALL
            .iter()
            .flat_map(|&c| (0..4).map(move |k| drawn(c, 100 + 10 * c as u64 + k)))
            .collect()
    }

    /// The pixel errors of the towel's landmarks `recognizer` finds in `image`.
    fn towel_errors_px(recognizer: &Recognizer, image: &RgbImage, truth_px: &[Point]) -> Vec<f64> {
        let found = recognizer
            .recognize(image, CategoryChoice::Known(Category::Towel))
            .unwrap();
        let found_px: Vec<Point> = found.landmarks.iter().map(|l| [l.x, l.y]).collect();
        garment::landmark_errors(Category::Towel, &found_px, truth_px, |a, b| {
            (a[0] - b[0]).hypot(a[1] - b[1])
        })
    }

    #[test]
    fn every_fourth_sample_of_a_category_is_held_out_in_order() {
        let categories = [
            Category::Towel,
            Category::Pants,
            Category::Towel,
            Category::Towel,
            Category::Pants,
            Category::Towel,
            Category::Towel,
        ];
        let samples: Vec<TrainingSample> = categories
            .iter()
            .map(|&category| TrainingSample {
                category,
                image: RgbImage::new(1, 1),
                mask: Mask {
                    width: 1,
                    height: 1,
                    pixels: vec![false],
                },
                landmarks_px: Vec::new(),
            })
            .collect();
        // The fourth towel is the sixth sample; pants have only two.
        assert_eq!(
            held_out_flags(&samples),
            vec![false, false, false, false, false, true, false]
        );
    }

    fn candidate(polygon_vertices: usize, mean_error_px: f64, standard_error_px: f64) -> Candidate {
        Candidate {
            polygon_vertices,
            mean_error_px,
            standard_error_px,
            failures: 0,
        }
    }

    #[test]
    fn n_is_the_default_unless_another_is_better_by_more_than_a_standard_error() {
        // The lowest mean, 30 ± 5 px at N = 34: the default's 33 px lies within it, 36 does not.
        let noisy = [
            candidate(20, 36.0, 6.0),
            candidate(24, 33.0, 5.0),
            candidate(34, 30.0, 5.0),
        ];
        assert_eq!(choose_polygon_vertices(&noisy, 24), 24);
        // Clearly better: 20 ± 1 px against the default's 33.
        let clear = [candidate(24, 33.0, 5.0), candidate(34, 20.0, 1.0)];
        assert_eq!(choose_polygon_vertices(&clear, 24), 34);
        // Within the bound but for the default, the nearest to it wins, then the lower error.
        let near = [
            candidate(16, 30.0, 4.0),
            candidate(22, 32.0, 4.0),
            candidate(26, 31.0, 4.0),
            candidate(24, 50.0, 9.0),
        ];
        assert_eq!(choose_polygon_vertices(&near, 24), 26);
        // Without a standard error the lowest mean wins, as no noise hides a difference.
        let exact = [candidate(24, 33.0, 0.0), candidate(34, 32.9, 0.0)];
        assert_eq!(choose_polygon_vertices(&exact, 24), 34);
        assert_eq!(choose_polygon_vertices(&[], 24), 24);
    }

    #[test]
    fn training_on_drawn_garments_learns_their_angles_and_table_and_recognises_a_new_one() {
        let samples = four_of_each_category();
        let trained = train(&samples, TrainedBackground::Learned).unwrap();
        let s = &trained.summary;
        assert_eq!(s.samples, 16);
        for c in Category::ALL {
            let summary = &s.categories[&c];
            assert_eq!(
                (summary.fit_samples, summary.held_out_samples),
                (3, 1),
                "{c}"
            );
            // Every held-out candidate N was tried, and the chosen one is among them.
            assert!(
                summary
                    .candidates
                    .iter()
                    .any(|k| k.polygon_vertices == summary.polygon_vertices)
            );
        }
        // A towel's corners are right angles; the pants crotch is reflex.
        let corner = s.categories[&Category::Towel].angles[0].mean_deg;
        assert!((corner - 90.0).abs() < 3.0, "towel corner {corner}°");
        let crotch = s.categories[&Category::Pants].angles[2].mean_deg;
        assert!(crotch > 200.0, "crotch {crotch}°");
        // Each class's training angles are what the summary counts.
        for a in &trained.angles {
            for (k, class) in s.categories[&a.category].angles.iter().enumerate() {
                assert_eq!(a.by_class_deg[k].len(), class.samples);
            }
        }
        // The table is learned (P_F below P_B), and the learned model finds the landmarks of a
        // towel it has not seen within 3 px.
        let table = s.background.as_ref().unwrap();
        assert!(table.log_p_f < table.log_p_b);
        let model = ModelFile::from_model(&trained.model).unwrap();
        let unseen = drawn(Category::Towel, 999);
        let errors = towel_errors_px(&model.recognizer, &unseen.image, &unseen.landmarks_px);
        assert!(errors.iter().all(|&e| e < 3.0), "{errors:?}");
    }

    #[test]
    fn a_model_trained_with_the_auto_background_segments_as_the_border_strip_does() {
        // The drawn garments lie on wooden tables; the unseen towel lies on green felt.
        let samples = four_of_each_category();
        let trained = train(&samples, TrainedBackground::Auto).unwrap();
        assert!(trained.model.background.is_none() && trained.summary.background.is_none());
        // The angles are learned all the same: a towel's corners are right angles.
        let corner = trained.summary.categories[&Category::Towel].angles[0].mean_deg;
        assert!((corner - 90.0).abs() < 3.0, "towel corner {corner}°");
        let mut unseen = FlatScene::sample(Category::Towel, 999, &ShapeRanges::default());
        unseen.table = TableTexture::new(Surface::GreenFelt, 7, 0.0);
        let unseen = unseen.render();
        let recognizer = Recognizer::new(trained.model).unwrap();
        // The same mask as the embedded model's border strip gives.
        let strip = Recognizer::new(Model::default()).unwrap();
        let mask = |r: &Recognizer| r.segment(&unseen.image).unwrap().mask.mask;
        assert!(mask(&recognizer) == mask(&strip));
        let errors = towel_errors_px(&recognizer, &unseen.image, &unseen.landmarks_px);
        assert!(errors.iter().all(|&e| e < 3.0), "{errors:?}");
    }

    #[test]
    fn no_samples_or_a_mask_of_another_size_are_errors() {
        assert!(train(&[], TrainedBackground::Learned).is_err());
        let mut bad = drawn(Category::Towel, 1);
        bad.mask.pixels.truncate(10);
        let e = train(&[bad.clone(), bad.clone(), bad], TrainedBackground::Learned).unwrap_err();
        assert!(
            e.to_string().contains("learning the table's colours"),
            "{e}"
        );
    }

    /// Pants drawn flat on a noisy table of known colour, each with its crotch gap drawn from
    /// N(40°, 10°) (the polygon's inner angle there is 360° minus the gap), written as CTU
    /// annotations (landmark polygons, no masks).
    fn ctu_pants(dir: &Path, n: usize) -> (Vec<f64>, [f64; 3]) {
        use rand::SeedableRng;
        use rand_distr::{Distribution, Normal};
        let table = [90.0, 140.0, 200.0];
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let gap = Normal::new(40.0f64, 10.0).unwrap();
        let noise = Normal::new(0.0f64, 6.0).unwrap();
        let (w, h) = (400usize, 320usize);
        let mut crotch_deg = Vec::new();
        for k in 0..n {
            let alpha = gap.sample(&mut rng).to_radians();
            let crotch = [200.0 + k as f64, 130.0];
            let leg = 150.0;
            let inner_left = [
                crotch[0] - leg * (alpha / 2.0).sin(),
                crotch[1] + leg * (alpha / 2.0).cos(),
            ];
            let inner_right = [
                crotch[0] + leg * (alpha / 2.0).sin(),
                crotch[1] + leg * (alpha / 2.0).cos(),
            ];
            let polygon = vec![
                [crotch[0] - 75.0, 50.0],
                [crotch[0] + 75.0, 50.0],
                [inner_right[0] + 55.0, inner_right[1] - 5.0],
                inner_right,
                crotch,
                inner_left,
                [inner_left[0] - 55.0, inner_left[1] - 5.0],
            ];
            crotch_deg.push(360.0 - alpha.to_degrees());
            let inside = polygon_fill::fill(std::slice::from_ref(&polygon), w, h);
            let image = RgbImage::from_fn(w as u32, h as u32, |x, y| {
                let base = if inside[y as usize * w + x as usize] {
                    [200.0, 60.0, 50.0]
                } else {
                    table
                };
                image::Rgb(base.map(|c| (c + noise.sample(&mut rng)).clamp(0.0, 255.0) as u8))
            });
            image.save(dir.join(format!("c{k:02}.png"))).unwrap();
            let names = [
                "top-right",
                "top-left",
                "left-leg-outer",
                "left-leg-inner",
                "crotch",
                "right-leg-inner",
                "rigth-leg-outer",
            ];
            let mut yaml = format!("path_c: c{k:02}.png\ntype: pants\nshape: flat\nnode_names:\n");
            for name in names {
                yaml.push_str(&format!("- [{name}]\n"));
            }
            yaml.push_str("poly_c:\n");
            for p in &polygon {
                yaml.push_str(&format!("- [{}, {}]\n", p[0], p[1]));
            }
            std::fs::write(dir.join(format!("a{k:02}.yaml")), yaml).unwrap();
        }
        (crotch_deg, table)
    }

    #[test]
    fn training_on_a_ctu_set_recovers_the_table_colour_and_the_angle_distribution_it_was_drawn_from()
     {
        let dir = tempfile::tempdir().unwrap();
        let (crotch_deg, table) = ctu_pants(dir.path(), 12);
        let set = sample_set::open(dir.path(), &sample_set::SetOptions::default()).unwrap();
        let loaded = load_training_set(&set, &crate::NoProgress).unwrap();
        assert_eq!((loaded.samples.len(), loaded.left_out.len()), (12, 0));
        let trained = train(&loaded.samples, TrainedBackground::Learned).unwrap();
        // The fit samples are all but every fourth: their crotch angles' mean and deviation.
        let fit: Vec<f64> = crotch_deg
            .iter()
            .enumerate()
            .filter(|(k, _)| (k + 1) % HELD_OUT_EVERY != 0)
            .map(|(_, &a)| a)
            .collect();
        let mean = fit.iter().sum::<f64>() / fit.len() as f64;
        let std = (fit.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / fit.len() as f64).sqrt();
        let crotch = &trained.summary.categories[&Category::Pants].angles[2];
        assert_eq!((crotch.class, crotch.samples), ("crotch", 9));
        // Measured on the approximating polygon of the segmentation, whose vertices sit a pixel
        // or two off the drawn corners: about 1–2° at the 150 px legs.
        assert!(
            (crotch.mean_deg - mean).abs() < 3.0,
            "{} vs {mean}",
            crotch.mean_deg
        );
        assert!(
            (crotch.std_deg - std).abs() < 0.15 * std,
            "{} vs {std}",
            crotch.std_deg
        );
        // The table: the learned colour model's mean is the drawn table colour (the model's
        // colours are in [0, 1]).
        let gmm = trained.model.background.as_ref().unwrap().gmm();
        let mut learned = [0.0; 3];
        for g in gmm.components() {
            for c in 0..3 {
                learned[c] += 255.0 * g.weight() * g.mean()[c];
            }
        }
        for c in 0..3 {
            assert!(
                (learned[c] - table[c]).abs() < 2.0,
                "{learned:?} vs {table:?}"
            );
        }
    }
}
