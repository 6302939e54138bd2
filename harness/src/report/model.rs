//! The report data model, `report.json` (schema [`REPORT_SCHEMA`]): what an evaluation scores
//! and what folding adds. Evaluation ([`crate::evaluation`]) and folding ([`crate::fold_set`])
//! produce it; the writers ([`crate::report`]) and `regress` read it.

use std::collections::BTreeMap;

use garment::Category;
use recognizer::StageTimings;
use serde::{Deserialize, Serialize};
use sim::fold_plan::FoldLine;
use sim::fold_score::{FoldCriteria, FoldFault, FoldScores};
use sim::folding::{GraspOutcome, GraspRecord};
use sim::scenario::Split;

use crate::stats::{ErrorStats, PixelErrorStats};

/// The report's schema name; bump the number when a field changes meaning. `/2`: a fold
/// attempt's `success` and `folding.success_rate` follow the strict fold score
/// ([`FoldCriteria`]); under `/1` they followed silhouette IoU (now `iou_success`).
pub const REPORT_SCHEMA: &str = "foldbench.report/2";

/// IoU with the ground-truth mask at which a segmentation counts as correct.
pub const IOU_THRESHOLD: f64 = 0.95;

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
    /// Filled by folding (`fold` and `run`).
    pub folding: Option<FoldingReport>,
    pub samples: Vec<SampleResult>,
    /// Landmark errors in pixels, per category (external data sets).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub landmarks_px: BTreeMap<Category, CategoryLandmarksPx>,
    /// What an external data set held besides its scored images (none for foldbench's own).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dataset: Option<DatasetInfo>,
}

/// What the ground-truth region of an image was made from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TruthKind {
    /// An annotated mask (or COCO polygons).
    Mask,
    /// The filled polygon of the true landmarks.
    LandmarkPolygon,
}

impl TruthKind {
    pub fn as_str(self) -> &'static str {
        match self {
            TruthKind::Mask => "mask",
            TruthKind::LandmarkPolygon => "landmark_polygon",
        }
    }
}

/// An external data set's side of the report.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct DatasetInfo {
    /// `coco` or `ctu`.
    pub format: String,
    pub path: String,
    /// The keypoint mapping's name.
    pub mapping: String,
    /// The scale errors in cm were computed with (none: pixels only).
    pub cm_per_px: Option<f64>,
    /// Scored images by what their segmentation was scored against.
    pub truth: BTreeMap<TruthKind, usize>,
    /// Scored images without labelled landmarks (segmentation and `auto` only).
    pub without_landmarks: usize,
    /// Labelled keypoints the mapping ignores, by name.
    pub unmapped_keypoints: BTreeMap<String, usize>,
    /// Entries left out, with the reason.
    pub skipped: Vec<String>,
    /// Images whose garment is not spread (wrinkled, folded), recognised and listed apart:
    /// not in the scores above.
    pub not_spread: Vec<NotSpread>,
}

/// An image whose garment is not spread, and what recognition made of it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct NotSpread {
    pub shape: String,
    #[serde(flatten)]
    pub result: SampleResult,
}

/// The scenario a test split was generated from.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ScenarioInfo {
    pub name: String,
    pub seed: u64,
    pub counts: BTreeMap<Category, usize>,
}

/// How fast the evaluation ran.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Throughput {
    pub threads: usize,
    pub wall_secs: f64,
    pub images_per_second: f64,
}

/// One test image's outcome.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SampleResult {
    pub index: usize,
    /// The entry of an external data set (its image file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    pub category: Category,
    /// IoU of the segmentation with the ground-truth mask (absent when segmentation failed).
    pub iou: Option<f64>,
    /// Why segmentation or the category-known fit failed.
    pub error: Option<String>,
    /// Landmarks found with the category known, pixels, in landmark order.
    pub found_px: Vec<[f64; 2]>,
    pub truth_px: Vec<[f64; 2]>,
    /// Error of each found landmark, cm on the table (empty without a fit or a scale).
    pub errors_cm: Vec<f64>,
    /// Error of each found landmark, pixels (external data sets; empty without a fit).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub errors_px: Vec<f64>,
    /// What the IoU was measured against (external data sets; foldbench's own: the mask).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub truth: Option<TruthKind>,
    /// For an image without a ground-truth region (category labels), whether segmentation
    /// gave a mask: its IoU cannot be measured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub segmented: Option<bool>,
    /// `auto`'s category, or none when it failed.
    pub auto_category: Option<Category>,
    pub timings_ms: Option<Timings>,
}

impl SampleResult {
    /// Segmented with an IoU of at least [`IOU_THRESHOLD`].
    pub fn segmentation_ok(&self) -> bool {
        self.iou.is_some_and(|iou| iou >= IOU_THRESHOLD)
    }

    /// Segmentation gave a mask that counts: one scored correct, or one of an image without a
    /// region to score it against.
    pub fn mask_usable(&self) -> bool {
        self.segmented.unwrap_or_else(|| self.segmentation_ok())
    }

    /// The category-known fit succeeded.
    pub fn fitted(&self) -> bool {
        !self.found_px.is_empty()
    }

    /// Scored for landmarks: fitted, with true landmarks, and segmented correctly. Against a
    /// landmark polygon (no annotated mask) the IoU measures the polygon's fit to the outline
    /// as much as the segmentation, so it does not gate the landmark scores there.
    pub fn scored(&self) -> bool {
        self.fitted()
            && !self.truth_px.is_empty()
            && (self.segmentation_ok() || self.truth == Some(TruthKind::LandmarkPolygon))
    }

    pub fn mean_error_cm(&self) -> Option<f64> {
        mean(&self.errors_cm)
    }

    pub fn mean_error_px(&self) -> Option<f64> {
        mean(&self.errors_px)
    }

    /// The image's name in the report: its entry, else its five-digit index.
    pub fn label(&self) -> String {
        self.name
            .clone()
            .unwrap_or_else(|| format!("{:05}", self.index))
    }
}

fn mean(values: &[f64]) -> Option<f64> {
    (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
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

/// A category's landmark errors, overall and per landmark.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CategoryLandmarks {
    #[serde(flatten)]
    pub all: ErrorStats,
    pub per_landmark: BTreeMap<String, ErrorStats>,
}

/// A category's landmark errors in pixels, overall and per landmark.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CategoryLandmarksPx {
    #[serde(flatten)]
    pub all: PixelErrorStats,
    pub per_landmark: BTreeMap<String, PixelErrorStats>,
}

/// An image left out of the landmark scores.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SegmentationFailure {
    pub index: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    pub category: Category,
    pub iou: Option<f64>,
    pub error: Option<String>,
}

impl SegmentationFailure {
    /// The image's name in the report: its entry, else its five-digit index.
    pub fn label(&self) -> String {
        self.name
            .clone()
            .unwrap_or_else(|| format!("{:05}", self.index))
    }
}

/// The segmentation line of the paper's Sec. 4.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SegmentationScores {
    /// Images with a ground-truth region, whose IoU is scored.
    pub images: usize,
    pub successes: usize,
    pub success_rate: f64,
    pub mean_iou: f64,
    pub iou_threshold: f64,
    /// Every image whose segmentation failed, or was scored below the threshold.
    pub failures: Vec<SegmentationFailure>,
    /// Images without a ground-truth region (category labels), not in `images`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub unannotated: usize,
    /// Of those, how many segmentation gave a mask for.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub unannotated_segmented: usize,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// `auto`'s answers against the true categories.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Classification {
    pub n: usize,
    pub accuracy: f64,
    /// Row: true category, column: `auto`'s answer; the last column counts failures.
    pub labels: Vec<String>,
    pub confusion: Vec<Vec<usize>>,
}

/// The lenient score, reported beside the strict one ([`FoldCriteria`]): a fold, and a sequence,
/// succeed at this silhouette IoU against their ideal. A half fold that does not happen scores
/// 0.5 (the unfolded cloth covers twice the ideal), and a flap laid down shifted across the line
/// by s of its depth D scores about D / (D + s); but a fold moving a fraction f of the area scores
/// about 1 − f undone, so an undone side fold (f ≈ 0.25) scores 0.75 and a sleeve left behind
/// about 0.9.
pub const SUCCESS_IOU: f64 = 0.8;

/// A recognised landmark farther than this from its truth makes a failure the recognizer's:
/// twice the gripper's default grasp radius, where a grasp starts to miss its corner.
pub const RECOGNITION_ERROR_CM: f64 = 3.0;

/// The paper's robot folded about 70 % of the garments successfully (Sec. 4).
pub const PAPER_SUCCESS_RATE: f64 = 0.7;

/// `report.json`'s `folding`: the recognised attempts' summary at the top (what `regress`
/// checks), the reference attempts' beside it, then every attempt.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FoldingReport {
    /// The split the folded garments come from (`[folding] split`).
    pub split: Split,
    /// The strict score's thresholds: what makes an attempt a success.
    pub criteria: FoldCriteria,
    /// The lenient score's bound (`iou_success`).
    pub success_iou: f64,
    pub recognition_error_cm: f64,
    pub paper_success_rate: f64,
    #[serde(flatten)]
    pub recognized: FoldingSummary,
    pub ground_truth: Option<FoldingSummary>,
    /// The recognised landmarks' attempts open-loop, beside the closed loop's (`[folding]
    /// open_loop_beside`).
    #[serde(default)]
    pub open_loop: Option<FoldingSummary>,
    /// Whether the headline and reference attempts looked again after each fold, and how many
    /// retries a fold had.
    #[serde(default)]
    pub closed_loop: bool,
    #[serde(default)]
    pub retries: usize,
    pub wall_secs: f64,
    pub runs: Vec<FoldRun>,
}

/// Scores of a set of attempts.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FoldingSummary {
    pub attempts: usize,
    /// Attempts that succeeded by the strict criteria.
    pub successes: usize,
    pub success_rate: f64,
    /// Attempts that succeeded by the lenient IoU score.
    pub iou_successes: usize,
    pub iou_success_rate: f64,
    /// Medians over the executed folds.
    pub median_flap_moved_fraction: Option<f64>,
    pub median_flap_error_cm: Option<f64>,
    pub median_fixed_displacement_cm: Option<f64>,
    pub median_fold_iou: Option<f64>,
    pub median_sequence_iou: Option<f64>,
    pub median_particle_distance_cm: Option<f64>,
    pub failure_causes: BTreeMap<String, usize>,
    /// The attempts' grasps by outcome.
    #[serde(default)]
    pub grasps: GraspTally,
    /// The closed loop's looks.
    #[serde(default)]
    pub looks: LookTally,
    /// Executed folds and sequences by the criterion they failed.
    pub fold_faults: BTreeMap<String, usize>,
    pub categories: BTreeMap<Category, CategoryFolding>,
}

/// Scores of one category's attempts.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CategoryFolding {
    pub attempts: usize,
    pub successes: usize,
    pub success_rate: f64,
    pub iou_successes: usize,
    pub iou_success_rate: f64,
    pub median_flap_error_cm: Option<f64>,
    pub median_sequence_iou: Option<f64>,
    #[serde(default)]
    pub grasps: GraspTally,
    #[serde(default)]
    pub looks: LookTally,
}

/// Where an attempt's landmarks come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LandmarkSource {
    Recognized,
    GroundTruth,
}

impl LandmarkSource {
    pub fn as_str(self) -> &'static str {
        match self {
            LandmarkSource::Recognized => "recognized",
            LandmarkSource::GroundTruth => "ground_truth",
        }
    }
}

/// Why an attempt failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureCause {
    Recognition,
    Unreachable,
    ArmsCross,
    /// Every option of a pass closed a gripper on no cloth.
    GraspEmpty,
    /// Grasped cloth left a gripper: held particles pulled away, or all slipped out of its grip.
    GraspSlip,
    Physics,
    Inaccurate,
}

impl FailureCause {
    pub fn as_str(self) -> &'static str {
        match self {
            FailureCause::Recognition => "recognition",
            FailureCause::Unreachable => "unreachable",
            FailureCause::ArmsCross => "arms_cross",
            FailureCause::GraspEmpty => "grasp_empty",
            FailureCause::GraspSlip => "grasp_slip",
            FailureCause::Physics => "physics",
            FailureCause::Inaccurate => "inaccurate",
        }
    }
}

/// What the closed loop saw after a try of a fold (`crate::closed_loop`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LookOutcome {
    /// The folded state the fold should have made was recognised; the next folds were revised
    /// from it.
    Done,
    /// The state before the fold was recognised: the fold was not made, and was retried.
    Retried,
    /// The state before the fold was recognised, with no retry left.
    Undone,
    /// Neither state was recognised; the plan went on unrevised.
    Unrecognised,
}

impl LookOutcome {
    pub fn as_str(self) -> &'static str {
        match self {
            LookOutcome::Done => "done",
            LookOutcome::Retried => "retried",
            LookOutcome::Undone => "undone",
            LookOutcome::Unrecognised => "unrecognised",
        }
    }
}

/// One corner of the outline a look matched: the landmarks that lie there (none at a crease's
/// end), where it was expected and found on the table, and the found corner's distance from the
/// nearest of those landmarks' true positions, cm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LookCorner {
    pub landmarks: Vec<String>,
    pub expected_cm: [f64; 2],
    pub found_cm: Option<[f64; 2]>,
    pub error_cm: Option<f64>,
}

/// One look of the closed loop: after try `tries` (from 1) of fold `fold` (from 0), at
/// simulated time `time_secs`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Look {
    pub fold: usize,
    pub tries: usize,
    pub time_secs: f64,
    pub outcome: LookOutcome,
    pub corners: Vec<LookCorner>,
    /// Whether the remaining folds were revised from it.
    #[serde(default)]
    pub revised: bool,
    pub message: Option<String>,
}

/// The closed loop's looks over a set of attempts: how many, by outcome; retries tried and won
/// (a retried fold seen done afterwards); and the error of the folded-state landmarks the looks
/// found (`corners` of them, with a landmark), median and 90th percentile, cm.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct LookTally {
    pub looks: usize,
    pub done: usize,
    pub unrecognised: usize,
    pub retries: usize,
    pub retries_won: usize,
    pub corners: usize,
    pub median_corner_error_cm: Option<f64>,
    pub p90_corner_error_cm: Option<f64>,
}

impl LookTally {
    /// The tally of the looks of `runs`.
    pub fn of<'a>(runs: impl Iterator<Item = &'a FoldRun>) -> Self {
        let mut t = Self::default();
        let mut errors = Vec::new();
        for run in runs {
            for (i, look) in run.looks.iter().enumerate() {
                t.looks += 1;
                match look.outcome {
                    LookOutcome::Done => t.done += 1,
                    LookOutcome::Unrecognised => t.unrecognised += 1,
                    LookOutcome::Retried => {
                        t.retries += 1;
                        let next = run.looks[i + 1..].iter().find(|l| l.fold == look.fold);
                        if next.is_some_and(|l| l.outcome == LookOutcome::Done) {
                            t.retries_won += 1;
                        }
                    }
                    LookOutcome::Undone => {}
                }
                errors.extend(look.corners.iter().filter_map(|c| c.error_cm));
            }
        }
        t.corners = errors.len();
        t.median_corner_error_cm = crate::stats::median(&errors);
        t.p90_corner_error_cm = crate::stats::quantile(&errors, 0.9);
        t
    }
}

/// One executed fold's scores.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FoldScore {
    pub name: String,
    #[serde(flatten)]
    pub scores: FoldScores,
    /// The criterion the fold failed (none: it passed).
    pub fault: Option<FoldFault>,
    /// Particles each gripper held, pass after pass.
    pub grasped: Vec<usize>,
    pub max_slip_cm: f64,
    /// The fold's line as carried out (planned from the landmarks, revised by the closed loop),
    /// and the line it is scored against (planned from the true landmarks).
    #[serde(default)]
    pub line: Option<FoldLine>,
    #[serde(default)]
    pub ideal_line: Option<FoldLine>,
    /// How many times its passes were carried out (1, and one more a retry).
    #[serde(default = "one")]
    pub tries: usize,
}

fn one() -> usize {
    1
}

/// Grasps of a set of attempts by outcome (`sim::folding::GraspOutcome`): every closing of a
/// gripper is `tried`; each is held, slipped (some of its particles pulled out), empty, or
/// passed over (it took cloth, but another gripper of its option closed on nothing).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct GraspTally {
    pub tried: usize,
    pub held: usize,
    pub slipped: usize,
    pub empty: usize,
    pub passed_over: usize,
}

impl GraspTally {
    /// The tally of `grasps`.
    pub fn of(grasps: &[GraspRecord]) -> Self {
        let mut t = Self::default();
        for g in grasps {
            t.tried += 1;
            match g.outcome {
                GraspOutcome::Held { .. } => t.held += 1,
                GraspOutcome::Slipped { .. } => t.slipped += 1,
                GraspOutcome::Empty => t.empty += 1,
                GraspOutcome::PassedOver { .. } => t.passed_over += 1,
            }
        }
        t
    }

    /// The sum of `tallies`.
    pub fn sum<'a>(tallies: impl Iterator<Item = &'a GraspTally>) -> Self {
        tallies.fold(Self::default(), |a, b| Self {
            tried: a.tried + b.tried,
            held: a.held + b.held,
            slipped: a.slipped + b.slipped,
            empty: a.empty + b.empty,
            passed_over: a.passed_over + b.passed_over,
        })
    }
}

/// One fold attempt.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FoldRun {
    pub index: usize,
    pub category: Category,
    pub landmarks: LandmarkSource,
    /// By the strict criteria.
    pub success: bool,
    /// By the lenient score: every fold and the sequence at IoU ≥ [`SUCCESS_IOU`].
    pub iou_success: bool,
    pub cause: Option<FailureCause>,
    /// What went wrong, in words.
    pub message: Option<String>,
    /// `auto`'s category (recognised attempts).
    pub recognized_category: Option<Category>,
    /// The largest recognised landmark error on the table, cm (recognised attempts).
    pub max_landmark_error_cm: Option<f64>,
    pub planned_folds: usize,
    pub folds: Vec<FoldScore>,
    /// The final cloth against the ideal of the whole plan (no layer test).
    pub sequence: Option<FoldScores>,
    /// The criterion the sequence failed (none: it passed, or did not run).
    pub sequence_fault: Option<FoldFault>,
    pub sim_secs: f64,
    pub steps: usize,
    /// The recording, relative to the report folder (an attempt [`Self::same_as_closed_loop`]
    /// shares its closed-loop twin's).
    pub recording: Option<String>,
    pub frames: usize,
    /// The attempt's grasps by outcome.
    #[serde(default)]
    pub grasps: GraspTally,
    /// Whether the robot looked again after each fold (the closed loop).
    #[serde(default)]
    pub closed_loop: bool,
    /// What it saw, look by look (closed loop).
    #[serde(default)]
    pub looks: Vec<Look>,
    /// An open-loop attempt that is its closed-loop twin's simulation: the closed loop on the
    /// same garment ran its plan as given (no retry, no revision taken), so it folded exactly as
    /// the open loop does (`sim::folding::Execution::followed_plan`) and was not simulated again.
    #[serde(default)]
    pub same_as_closed_loop: bool,
}

impl FoldRun {
    /// An attempt on test sample `index` not yet carried out.
    pub fn new(index: usize, category: Category, landmarks: LandmarkSource) -> Self {
        Self {
            index,
            category,
            landmarks,
            success: false,
            iou_success: false,
            cause: None,
            message: None,
            recognized_category: None,
            max_landmark_error_cm: None,
            planned_folds: 0,
            folds: Vec::new(),
            sequence: None,
            sequence_fault: None,
            sim_secs: 0.0,
            steps: 0,
            recording: None,
            frames: 0,
            grasps: GraspTally::default(),
            closed_loop: false,
            looks: Vec::new(),
            same_as_closed_loop: false,
        }
    }

    /// Fails the attempt with `cause`, described by `message`.
    pub fn fail(&mut self, cause: FailureCause, message: impl Into<String>) {
        self.success = false;
        self.cause = Some(cause);
        self.message = Some(message.into());
    }
}
