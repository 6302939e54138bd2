//! `foldbench evaluate DATA/test --model MODEL.json --out reports/NAME`: recognises every test
//! image with its category known (the paper's setting) and with `auto`, and scores the results
//! as the paper's Sec. 4 does.
//!
//! Scoring: a segmentation succeeds when its IoU with the ground-truth mask is at least
//! [`IOU_THRESHOLD`] (the paper counts 153 of 158 correct); failed segmentations are excluded from
//! the landmark scores, as in the paper, and listed. A landmark's error is the distance on the
//! table plane between the table points seen at the found and the true pixel (the sample's camera
//! model), under the towel's half-turn symmetry ([`garment::landmark_errors`]). Timings are the
//! medians of the category-known runs; one segmentation serves both runs of an image.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use garment::Category;
use rayon::prelude::*;
use recognizer::{CategoryChoice, Recognizer, StageTimings};
use serde::{Deserialize, Serialize};
use sim::camera::Camera;

use crate::dataset::{StoredSample, list_samples, read_mask};
use crate::files;

/// IoU with the ground-truth mask at which a segmentation counts as correct.
pub const IOU_THRESHOLD: f64 = 0.95;

/// The report's schema name; bump the number when a field changes meaning.
pub const REPORT_SCHEMA: &str = "foldbench.report/1";

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The test split folder of a generated data set (`DIR/test`).
    pub data: PathBuf,
    /// The model to evaluate (from `foldbench train`).
    #[arg(long)]
    pub model: PathBuf,
    /// The report folder (replaced whole).
    #[arg(long)]
    pub out: PathBuf,
    /// Worker threads (default: `RAYON_NUM_THREADS`, else the number of cores).
    #[arg(long)]
    pub threads: Option<usize>,
}

/// One test image's outcome.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SampleResult {
    pub index: usize,
    pub category: Category,
    /// IoU of the segmentation with the ground-truth mask (absent when segmentation failed).
    pub iou: Option<f64>,
    /// Why segmentation or the category-known fit failed.
    pub error: Option<String>,
    /// Landmarks found with the category known, pixels, in landmark order.
    pub found_px: Vec<[f64; 2]>,
    pub truth_px: Vec<[f64; 2]>,
    /// Error of each found landmark, cm on the table (empty without a fit).
    pub errors_cm: Vec<f64>,
    /// `auto`'s category, or none when it failed.
    pub auto_category: Option<Category>,
    pub timings_ms: Option<Timings>,
}

impl SampleResult {
    pub fn segmentation_ok(&self) -> bool {
        self.iou.is_some_and(|iou| iou >= IOU_THRESHOLD)
    }

    /// Scored for landmarks: segmented correctly and fitted.
    pub fn scored(&self) -> bool {
        self.segmentation_ok() && !self.errors_cm.is_empty()
    }

    pub fn mean_error_cm(&self) -> Option<f64> {
        (!self.errors_cm.is_empty())
            .then(|| self.errors_cm.iter().sum::<f64>() / self.errors_cm.len() as f64)
    }
}

/// Stage times of one image, ms.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct Timings {
    pub segmentation: f64,
    pub contour: f64,
    pub simplification: f64,
    pub matching: f64,
    pub total: f64,
}

impl From<StageTimings> for Timings {
    fn from(t: StageTimings) -> Self {
        Self {
            segmentation: t.segmentation,
            contour: t.contour,
            simplification: t.simplification,
            matching: t.matching,
            total: t.total,
        }
    }
}

/// Median, mean and standard deviation of a set of errors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ErrorStats {
    pub median_cm: f64,
    pub mean_cm: f64,
    pub std_cm: f64,
    pub n: usize,
}

impl ErrorStats {
    pub fn of(values: &[f64]) -> Option<Self> {
        if values.is_empty() {
            return None;
        }
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let std = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
        Some(Self {
            median_cm: median(values).expect("non-empty"),
            mean_cm: mean,
            std_cm: std,
            n: values.len(),
        })
    }
}

pub fn median(values: &[f64]) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CategoryLandmarks {
    #[serde(flatten)]
    pub all: ErrorStats,
    pub per_landmark: BTreeMap<String, ErrorStats>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SegmentationFailure {
    pub index: usize,
    pub category: Category,
    pub iou: Option<f64>,
    pub error: Option<String>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SegmentationScores {
    pub images: usize,
    pub successes: usize,
    pub success_rate: f64,
    pub mean_iou: f64,
    pub iou_threshold: f64,
    pub failures: Vec<SegmentationFailure>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Classification {
    pub n: usize,
    pub accuracy: f64,
    /// Row: true category, column: `auto`'s answer; the last column counts failures.
    pub labels: Vec<String>,
    pub confusion: Vec<Vec<usize>>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ScenarioInfo {
    pub name: String,
    pub seed: u64,
    pub counts: BTreeMap<Category, usize>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Throughput {
    pub threads: usize,
    pub wall_secs: f64,
    pub images_per_second: f64,
}

/// `report.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Report {
    pub schema: String,
    pub binary_version: String,
    pub scenario: ScenarioInfo,
    /// FNV-1a 64 of the model file's text, hex (identifies the model, not a security hash).
    pub model_hash: String,
    pub segmentation: SegmentationScores,
    pub landmarks: BTreeMap<Category, CategoryLandmarks>,
    /// Images segmented correctly whose category-known fit failed.
    pub recognition_failures: Vec<SegmentationFailure>,
    /// Median ms per stage, per category (category-known runs).
    pub timing_ms: BTreeMap<String, BTreeMap<Category, f64>>,
    pub classification: Classification,
    pub throughput: Throughput,
    /// Filled by `fold` (and `run`).
    pub folding: Option<crate::fold_cmd::FoldingReport>,
    pub samples: Vec<SampleResult>,
}

/// FNV-1a, 64 bits.
pub fn fnv1a64(bytes: &[u8]) -> String {
    let hash = bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    });
    format!("{hash:016x}")
}

/// The table-plane distance, cm, between the points seen at two pixels.
pub fn table_distance_cm(camera: &Camera, a: [f64; 2], b: [f64; 2]) -> f64 {
    match (camera.table_from_pixel(a), camera.table_from_pixel(b)) {
        (Some(p), Some(q)) => (p[0] - q[0]).hypot(p[1] - q[1]),
        _ => f64::INFINITY,
    }
}

/// Recognises and scores one test sample.
fn evaluate_sample(recognizer: &Recognizer, sample: &StoredSample) -> Result<SampleResult> {
    let a = &sample.annotation;
    let image = files::read_rgb(&sample.paths.image)?;
    let (truth_mask, w, h) = read_mask(&sample.paths.mask)?;
    anyhow::ensure!(
        (w, h) == image.dimensions(),
        "{} does not match its image's size",
        sample.paths.mask.display()
    );
    let truth_px: Vec<[f64; 2]> = a.landmarks.iter().map(|l| [l.x, l.y]).collect();
    let mut result = SampleResult {
        index: sample.index,
        category: a.category,
        iou: None,
        error: None,
        found_px: Vec::new(),
        truth_px,
        errors_cm: Vec::new(),
        auto_category: None,
        timings_ms: None,
    };
    let segmented = match recognizer.segment(&image) {
        Ok(s) => s,
        Err(e) => {
            result.error = Some(error_chain(&e));
            return Ok(result);
        }
    };
    let (mut inter, mut union) = (0usize, 0usize);
    for (&p, &t) in segmented.mask.mask.iter().zip(&truth_mask) {
        inter += usize::from(p && t);
        union += usize::from(p || t);
    }
    result.iou = Some(if union == 0 {
        0.0
    } else {
        inter as f64 / union as f64
    });
    match recognizer.recognize_segmented(&segmented, CategoryChoice::Known(a.category)) {
        Ok(r) => {
            result.found_px = r.landmarks.iter().map(|l| [l.x, l.y]).collect();
            result.errors_cm =
                garment::landmark_errors(a.category, &result.found_px, &result.truth_px, |p, q| {
                    table_distance_cm(&a.camera, p, q)
                });
            result.timings_ms = Some(r.timings_ms.into());
        }
        Err(e) => result.error = Some(error_chain(&e)),
    }
    result.auto_category = recognizer
        .recognize_segmented(&segmented, CategoryChoice::Auto)
        .ok()
        .map(|r| r.category);
    Ok(result)
}

fn error_chain(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        text.push_str(": ");
        text.push_str(&s.to_string());
        source = s.source();
    }
    text
}

/// Scenario name and seed from the split's COCO file, counts from the samples.
fn scenario_info(split_dir: &Path, samples: &[StoredSample]) -> ScenarioInfo {
    let info = std::fs::read_to_string(split_dir.join("coco.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<crate::coco::Coco>(&t).ok())
        .map(|c| (c.info.scenario, c.info.seed));
    let mut counts = BTreeMap::new();
    for s in samples {
        *counts.entry(s.annotation.category).or_default() += 1;
    }
    let (name, seed) = info.unwrap_or_else(|| ("unknown".to_string(), 0));
    ScenarioInfo { name, seed, counts }
}

/// Recognises every sample of the split and builds the report.
pub fn evaluate(split_dir: &Path, model_text: &str) -> Result<Report> {
    let model = recognizer::Model::from_json(model_text).context("reading the model")?;
    let recognizer = Recognizer::new(model).context("the model is invalid")?;
    let samples = list_samples(split_dir)?;
    let start = Instant::now();
    let results: Vec<SampleResult> = samples
        .par_iter()
        .map(|s| {
            evaluate_sample(&recognizer, s).with_context(|| format!("test sample {}", s.index))
        })
        .collect::<Result<_>>()?;
    let wall_secs = start.elapsed().as_secs_f64();
    Ok(build_report(
        scenario_info(split_dir, &samples),
        fnv1a64(model_text.as_bytes()),
        results,
        Throughput {
            threads: rayon::current_num_threads(),
            wall_secs,
            images_per_second: samples.len() as f64 / wall_secs.max(1e-9),
        },
    ))
}

/// The report's scores from the per-sample results.
pub fn build_report(
    scenario: ScenarioInfo,
    model_hash: String,
    samples: Vec<SampleResult>,
    throughput: Throughput,
) -> Report {
    let failures: Vec<SegmentationFailure> = samples
        .iter()
        .filter(|s| !s.segmentation_ok())
        .map(|s| SegmentationFailure {
            index: s.index,
            category: s.category,
            iou: s.iou,
            error: s.error.clone(),
        })
        .collect();
    let ious: Vec<f64> = samples.iter().map(|s| s.iou.unwrap_or(0.0)).collect();
    let successes = samples.len() - failures.len();
    let segmentation = SegmentationScores {
        images: samples.len(),
        successes,
        success_rate: successes as f64 / samples.len().max(1) as f64,
        mean_iou: ious.iter().sum::<f64>() / ious.len().max(1) as f64,
        iou_threshold: IOU_THRESHOLD,
        failures,
    };
    let recognition_failures = samples
        .iter()
        .filter(|s| s.segmentation_ok() && s.errors_cm.is_empty())
        .map(|s| SegmentationFailure {
            index: s.index,
            category: s.category,
            iou: s.iou,
            error: s.error.clone(),
        })
        .collect();
    let mut landmarks = BTreeMap::new();
    for category in Category::ALL {
        let scored: Vec<&SampleResult> = samples
            .iter()
            .filter(|s| s.category == category && s.scored())
            .collect();
        let all: Vec<f64> = scored
            .iter()
            .flat_map(|s| s.errors_cm.iter().copied())
            .collect();
        let Some(stats) = ErrorStats::of(&all) else {
            continue;
        };
        let per_landmark = category
            .landmark_names()
            .iter()
            .enumerate()
            .filter_map(|(i, &name)| {
                let v: Vec<f64> = scored.iter().map(|s| s.errors_cm[i]).collect();
                ErrorStats::of(&v).map(|e| (name.to_string(), e))
            })
            .collect();
        landmarks.insert(
            category,
            CategoryLandmarks {
                all: stats,
                per_landmark,
            },
        );
    }
    let mut timing_ms: BTreeMap<String, BTreeMap<Category, f64>> = BTreeMap::new();
    type Stage = fn(&Timings) -> f64;
    let stages: [(&str, Stage); 5] = [
        ("segmentation", |t| t.segmentation),
        ("contour", |t| t.contour),
        ("simplification", |t| t.simplification),
        ("matching", |t| t.matching),
        ("total", |t| t.total),
    ];
    for (name, get) in stages {
        for category in Category::ALL {
            let v: Vec<f64> = samples
                .iter()
                .filter(|s| s.category == category)
                .filter_map(|s| s.timings_ms.as_ref().map(get))
                .collect();
            if let Some(m) = median(&v) {
                timing_ms
                    .entry(name.to_string())
                    .or_default()
                    .insert(category, m);
            }
        }
    }
    let mut confusion = vec![vec![0usize; Category::ALL.len() + 1]; Category::ALL.len()];
    let position = |c: Category| Category::ALL.iter().position(|&x| x == c).expect("listed");
    for s in &samples {
        let column = s.auto_category.map_or(Category::ALL.len(), position);
        confusion[position(s.category)][column] += 1;
    }
    let right: usize = (0..Category::ALL.len()).map(|i| confusion[i][i]).sum();
    let classification = Classification {
        n: samples.len(),
        accuracy: right as f64 / samples.len().max(1) as f64,
        labels: Category::ALL
            .iter()
            .map(|c| c.to_string())
            .chain(std::iter::once("failed".to_string()))
            .collect(),
        confusion,
    };
    Report {
        schema: REPORT_SCHEMA.to_string(),
        binary_version: env!("CARGO_PKG_VERSION").to_string(),
        scenario,
        model_hash,
        segmentation,
        landmarks,
        recognition_failures,
        timing_ms,
        classification,
        throughput,
        folding: None,
        samples,
    }
}

pub fn run(args: &Args) -> Result<()> {
    let pool = crate::generate::thread_pool(args.threads)?;
    let model_text = std::fs::read_to_string(&args.model)
        .with_context(|| format!("reading model {}", args.model.display()))?;
    let report = pool.install(|| evaluate(&args.data, &model_text))?;
    crate::report::write(&args.out, &report, &args.data, &model_text, &[], &[])?;
    crate::report::print_summary(&report);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_distance_is_the_cameras_analytic_scale_untilted_and_the_ray_geometry_tilted() {
        // Untilted at 0.09 cm/px: 100 px along x and 50 along y are 9 and 4.5 cm apart.
        let camera = Camera::overhead(1280, 1024, 0.09, 150.0, [0.0, 0.0], 0.0, 0.0);
        let d = table_distance_cm(&camera, [600.0, 500.0], [700.0, 550.0]);
        assert!((d - (9.0f64).hypot(4.5)).abs() < 1e-9, "{d}");
        // Tilted: back-projection recovers the table points that were projected.
        let tilted = Camera::overhead(1280, 1024, 0.09, 150.0, [2.0, -1.0], 0.02, -0.015);
        let (p, q) = ([10.0, -5.0], [13.0, -1.0]);
        let d = table_distance_cm(
            &tilted,
            tilted.pixel_from_table(p).unwrap(),
            tilted.pixel_from_table(q).unwrap(),
        );
        assert!((d - 5.0).abs() < 1e-9, "{d}");
    }

    #[test]
    fn error_stats_are_the_hand_computed_ones() {
        let s = ErrorStats::of(&[1.0, 2.0, 3.0, 10.0]).unwrap();
        assert_eq!((s.median_cm, s.mean_cm, s.n), (2.5, 4.0, 4));
        assert!((s.std_cm - ((9.0f64 + 4.0 + 1.0 + 36.0) / 4.0).sqrt()).abs() < 1e-12);
        assert!(ErrorStats::of(&[]).is_none());
        assert_eq!(fnv1a64(b""), "cbf29ce484222325");
        assert_eq!(fnv1a64(b"a"), "af63dc4c8601ec8c");
    }
}
