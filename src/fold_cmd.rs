//! `foldbench fold [SCENARIO.toml] --model MODEL.json`: folds the first `[folding] count` test
//! garments of each category, with the landmarks the recognizer finds in their images (and,
//! for reference, with their ground-truth landmarks), and writes the report folder with the
//! evaluation, the folding scores, one rerun recording per attempt under `folds/` and one
//! filmstrip per category under `filmstrips/`.
//!
//! An attempt: the image is recognised (`auto`); the garment's spread state is simulated again
//! from its seed (checked against the stored annotation); the fold plan comes from the
//! recognised landmarks on the table plane; the plan is executed in rapier with both arms and
//! recorded; each fold is scored against the ideal fold across the line planned from the
//! ground-truth landmarks (labelled like the recognised ones where the towel's symmetry allows
//! either), and the whole sequence against all ideal folds in turn.
//!
//! Success: every fold and the sequence reach a silhouette IoU of [`SUCCESS_IOU`] against their
//! ideals. A failed attempt's cause is the first that applies: `recognition` (no usable
//! recognition, a wrong category, or a landmark more than [`RECOGNITION_ERROR_CM`] from its
//! truth), `unreachable`, `arms_cross`, `grasp_slip` (a gripper closed on no cloth, or held
//! particles left it), `physics` (the simulation became unhealthy), else `inaccurate`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use garment::Category;
use image::RgbImage;
use rayon::prelude::*;
use recognizer::{CategoryChoice, Recognizer};
use serde::{Deserialize, Serialize};
use sim::fold_plan::{FoldPlan, plan_folds};
use sim::fold_score::{
    ideal_fold_cm, mean_distance_cm, moved_on_top_fraction, silhouette_iou, top_view_cm,
};
use sim::folding::{Execution, FoldFailure, execute};
use sim::render::ClothSurface;
use sim::sample::{LandmarkTruth, Sample, generate_sample};
use sim::scenario::{Scenario, Split};

use crate::dataset::{StoredSample, list_samples};
use crate::evaluate::{Report, median, table_distance_cm};
use crate::fold_recording::{CameraView, FoldRecorder};
use crate::generate::{progress_bar, split_dir};
use crate::report::{self, ExtraFile};
use crate::run_cmd::{Job, JobArgs};
use crate::{evaluate, files, overlay};

/// A fold, and a sequence, succeed at this silhouette IoU against their ideal. A half fold that
/// does not happen scores 0.5 (the unfolded cloth covers twice the ideal), and a flap laid
/// down shifted across the line by s of its depth D scores about D / (D + s): 0.8 allows a
/// quarter of the flap's depth, about the accuracy the paper's grasps achieved in practice;
/// below it the fold is visibly wrong.
pub const SUCCESS_IOU: f64 = 0.8;

/// A recognised landmark farther than this from its truth makes a failure the recognizer's:
/// twice the gripper's default grasp radius, where a grasp starts to miss its corner.
pub const RECOGNITION_ERROR_CM: f64 = 3.0;

/// The paper's robot folded about 70 % of the garments successfully (Sec. 4).
pub const PAPER_SUCCESS_RATE: f64 = 0.7;

/// Silhouette raster cell, cm.
const SILHOUETTE_CELL_CM: f64 = 0.5;
/// A moved particle lies over a fixed one within this top-view distance, cm.
const LAYER_RADIUS_CM: f64 = 1.0;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub job: JobArgs,
    /// The recognizer's model (from `train`).
    #[arg(long)]
    pub model: PathBuf,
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
    GraspSlip,
    Physics,
    Inaccurate,
}

impl FailureCause {
    fn of(failure: &FoldFailure) -> Self {
        match failure {
            FoldFailure::Unreachable { .. } => FailureCause::Unreachable,
            FoldFailure::ArmsCross { .. } => FailureCause::ArmsCross,
            FoldFailure::GraspMissed { .. } | FoldFailure::GraspSlip { .. } => {
                FailureCause::GraspSlip
            }
            FoldFailure::Physics { .. } => FailureCause::Physics,
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            FailureCause::Recognition => "recognition",
            FailureCause::Unreachable => "unreachable",
            FailureCause::ArmsCross => "arms_cross",
            FailureCause::GraspSlip => "grasp_slip",
            FailureCause::Physics => "physics",
            FailureCause::Inaccurate => "inaccurate",
        }
    }
}

/// One executed fold's scores.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FoldScore {
    pub name: String,
    pub iou: f64,
    pub particle_distance_cm: f64,
    /// Of the moved particles over fixed ones, the fraction on top.
    pub moved_on_top: Option<f64>,
    /// Particles each gripper held, pass after pass.
    pub grasped: Vec<usize>,
    pub max_slip_cm: f64,
}

/// One attempt.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FoldRun {
    pub index: usize,
    pub category: Category,
    pub landmarks: LandmarkSource,
    pub success: bool,
    pub cause: Option<FailureCause>,
    /// What went wrong, in words.
    pub message: Option<String>,
    /// `auto`'s category (recognised runs).
    pub recognized_category: Option<Category>,
    /// The largest recognised landmark error on the table, cm (recognised runs).
    pub max_landmark_error_cm: Option<f64>,
    pub planned_folds: usize,
    pub folds: Vec<FoldScore>,
    pub sequence_iou: Option<f64>,
    pub sequence_particle_distance_cm: Option<f64>,
    pub sim_secs: f64,
    pub steps: usize,
    /// The recording, relative to the report folder.
    pub recording: Option<String>,
    pub frames: usize,
}

/// Scores of one category.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CategoryFolding {
    pub attempts: usize,
    pub successes: usize,
    pub success_rate: f64,
    pub median_sequence_iou: Option<f64>,
}

/// Scores of a set of attempts.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FoldingSummary {
    pub attempts: usize,
    pub successes: usize,
    pub success_rate: f64,
    pub median_fold_iou: Option<f64>,
    pub median_sequence_iou: Option<f64>,
    pub median_particle_distance_cm: Option<f64>,
    pub failure_causes: BTreeMap<String, usize>,
    pub categories: BTreeMap<Category, CategoryFolding>,
}

impl FoldingSummary {
    fn of<'a>(runs: impl Iterator<Item = &'a FoldRun> + Clone) -> Self {
        let rate = |s: usize, n: usize| if n == 0 { 0.0 } else { s as f64 / n as f64 };
        let attempts = runs.clone().count();
        let successes = runs.clone().filter(|r| r.success).count();
        let fold_ious: Vec<f64> = runs
            .clone()
            .flat_map(|r| r.folds.iter().map(|f| f.iou))
            .collect();
        let sequence_ious: Vec<f64> = runs.clone().filter_map(|r| r.sequence_iou).collect();
        let distances: Vec<f64> = runs
            .clone()
            .filter_map(|r| r.sequence_particle_distance_cm)
            .collect();
        let mut failure_causes = BTreeMap::new();
        for cause in runs.clone().filter_map(|r| r.cause) {
            *failure_causes
                .entry(cause.as_str().to_string())
                .or_default() += 1;
        }
        let categories = Category::ALL
            .into_iter()
            .filter_map(|c| {
                let of: Vec<&FoldRun> = runs.clone().filter(|r| r.category == c).collect();
                (!of.is_empty()).then(|| {
                    let s = of.iter().filter(|r| r.success).count();
                    let ious: Vec<f64> = of.iter().filter_map(|r| r.sequence_iou).collect();
                    (
                        c,
                        CategoryFolding {
                            attempts: of.len(),
                            successes: s,
                            success_rate: rate(s, of.len()),
                            median_sequence_iou: median(&ious),
                        },
                    )
                })
            })
            .collect();
        Self {
            attempts,
            successes,
            success_rate: rate(successes, attempts),
            median_fold_iou: median(&fold_ious),
            median_sequence_iou: median(&sequence_ious),
            median_particle_distance_cm: median(&distances),
            failure_causes,
            categories,
        }
    }
}

/// `report.json`'s `folding`: the recognised runs' summary at the top (what `regress` checks),
/// the reference runs' beside it, then every attempt.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FoldingReport {
    pub success_iou: f64,
    pub recognition_error_cm: f64,
    pub paper_success_rate: f64,
    #[serde(flatten)]
    pub recognized: FoldingSummary,
    pub ground_truth: Option<FoldingSummary>,
    pub wall_secs: f64,
    pub runs: Vec<FoldRun>,
}

/// The folding part of a report folder: the scores, the filmstrips, and the folder of
/// recordings to move in as `folds/`.
#[derive(Debug)]
pub struct Folded {
    pub report: FoldingReport,
    pub filmstrips: Vec<ExtraFile>,
    pub recordings: tempfile::TempDir,
}

pub fn run(args: &Args) -> Result<()> {
    let Job {
        scenario,
        data,
        out,
        pool,
    } = args.job.resolve()?;
    let model_text = std::fs::read_to_string(&args.model)
        .with_context(|| format!("reading the model {}", args.model.display()))?;
    let test = split_dir(&data, Split::Test);
    anyhow::ensure!(
        test.is_dir(),
        "{} has no test split: run `foldbench generate` first",
        data.display()
    );
    pool.install(|| {
        let mut report = evaluate::evaluate(&test, &model_text)?;
        let folded = fold_test_split(&scenario, &test, &model_text, &out)?;
        write_report(&out, &mut report, &test, &model_text, folded, Vec::new())?;
        report::print_summary(&report);
        eprintln!("wrote {}", out.join("report.html").display());
        Ok(())
    })
}

/// Puts `folded` into `report` and writes the report folder with its files.
pub fn write_report(
    out: &Path,
    report: &mut Report,
    test: &Path,
    model_text: &str,
    folded: Folded,
    mut extra: Vec<ExtraFile>,
) -> Result<()> {
    report.folding = Some(folded.report);
    extra.extend(folded.filmstrips);
    report::write(
        out,
        report,
        test,
        model_text,
        &extra,
        &[("folds".to_string(), folded.recordings.path().to_path_buf())],
    )
}

/// Folds the scenario's folding set of the test split in `test`; recordings go to a temporary
/// folder beside the report folder `out`.
pub fn fold_test_split(
    scenario: &Scenario,
    test: &Path,
    model_text: &str,
    out: &Path,
) -> Result<Folded> {
    let model = recognizer::Model::from_json(model_text).context("reading the model")?;
    let recognizer = Recognizer::new(model).context("the model is invalid")?;
    let samples = list_samples(test)?;
    let settings = &scenario.folding;
    let mut chosen: Vec<&StoredSample> = Vec::new();
    for c in Category::ALL {
        chosen.extend(
            samples
                .iter()
                .filter(|s| s.annotation.category == c)
                .take(settings.count),
        );
    }
    let sources: &[LandmarkSource] = if settings.reference {
        &[LandmarkSource::Recognized, LandmarkSource::GroundTruth]
    } else {
        &[LandmarkSource::Recognized]
    };
    let parent = files::folder_of(out);
    std::fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display()))?;
    let recordings = tempfile::Builder::new()
        .prefix(".folds-")
        .tempdir_in(parent)
        .with_context(|| format!("creating a folder for recordings in {}", parent.display()))?;
    // The filmstrip of a category shows its first recognised attempt.
    let filmstrip_of = |s: &StoredSample, m: LandmarkSource| {
        m == LandmarkSource::Recognized
            && chosen
                .iter()
                .find(|c| c.annotation.category == s.annotation.category)
                .is_some_and(|c| c.index == s.index)
    };
    let bar = progress_bar(
        chosen.len() * sources.len(),
        "attempts",
        format!("folding {}", scenario.name),
    );
    let start = Instant::now();
    // One job per garment: its image is read, and its spread simulated again, once for all its
    // attempts.
    let outcomes: Vec<Vec<(FoldRun, Option<RgbImage>)>> = chosen
        .par_iter()
        .map(|&sample| {
            let image = files::read_rgb(&sample.paths.image)?;
            let jpeg = jpeg_bytes(&image)?;
            let mut spread = None;
            sources
                .iter()
                .map(|&source| {
                    let outcome = attempt(
                        scenario,
                        &recognizer,
                        sample,
                        &image,
                        &jpeg,
                        &mut spread,
                        source,
                        recordings.path(),
                        filmstrip_of(sample, source),
                    )
                    .with_context(|| {
                        format!("folding test sample {} ({})", sample.index, source.as_str())
                    });
                    bar.inc(1);
                    outcome
                })
                .collect()
        })
        .collect::<Result<_>>()?;
    bar.finish_and_clear();
    let wall_secs = start.elapsed().as_secs_f64();
    let mut filmstrips = Vec::new();
    let mut runs = Vec::new();
    for (run, strip) in outcomes.into_iter().flatten() {
        if let Some(strip) = strip {
            filmstrips.push((
                format!("filmstrips/{}.png", run.category),
                files::png_bytes(&image::DynamicImage::ImageRgb8(strip))?,
            ));
        }
        runs.push(run);
    }
    let recognized = FoldingSummary::of(
        runs.iter()
            .filter(|r| r.landmarks == LandmarkSource::Recognized),
    );
    let ground_truth = settings.reference.then(|| {
        FoldingSummary::of(
            runs.iter()
                .filter(|r| r.landmarks == LandmarkSource::GroundTruth),
        )
    });
    Ok(Folded {
        report: FoldingReport {
            success_iou: SUCCESS_IOU,
            recognition_error_cm: RECOGNITION_ERROR_CM,
            paper_success_rate: PAPER_SUCCESS_RATE,
            recognized,
            ground_truth,
            wall_secs,
            runs,
        },
        filmstrips,
        recordings,
    })
}

/// The landmarks an attempt folds by, on the table (X, Z) cm, with what the recognizer saw.
struct Landmarks {
    category: Category,
    table_cm: Vec<[f64; 2]>,
    view: CameraView,
    max_error_cm: Option<f64>,
}

/// Recognises the image; `Err(message)` when recognition gives nothing to fold by.
fn recognized_landmarks(
    recognizer: &Recognizer,
    image: &RgbImage,
    sample: &StoredSample,
) -> std::result::Result<Landmarks, (Option<Category>, String)> {
    let a = &sample.annotation;
    let r = recognizer
        .recognize(image, CategoryChoice::Auto)
        .map_err(|e| (None, format!("recognition failed: {e}")))?;
    if r.category != a.category {
        return Err((
            Some(r.category),
            format!("recognised as {} instead of {}", r.category, a.category),
        ));
    }
    let found_px: Vec<[f64; 2]> = r.landmarks.iter().map(|l| [l.x, l.y]).collect();
    let truth_px: Vec<[f64; 2]> = a.landmarks.iter().map(|l| [l.x, l.y]).collect();
    let errors = garment::landmark_errors(a.category, &found_px, &truth_px, |p, q| {
        table_distance_cm(&a.camera, p, q)
    });
    let table_cm = found_px
        .iter()
        .map(|&p| a.camera.table_from_pixel(p))
        .collect::<Option<Vec<_>>>()
        .ok_or((
            Some(r.category),
            "a landmark's ray misses the table".to_string(),
        ))?;
    Ok(Landmarks {
        category: r.category,
        table_cm,
        view: CameraView {
            jpeg: Vec::new(),
            contour_px: r.contour.clone(),
            polygon_px: r.polygon.clone(),
            landmarks_px: r
                .landmarks
                .iter()
                .map(|l| (l.name.to_string(), [l.x, l.y]))
                .collect(),
        },
        max_error_cm: Some(errors.iter().copied().fold(0.0, f64::max)),
    })
}

/// The true landmarks on the table, relabelled (among the category's equivalent labelings) to
/// be closest to `like`.
fn truth_landmarks_cm(sample: &StoredSample, like: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let a = &sample.annotation;
    let truth: Vec<[f64; 2]> = a.landmarks.iter().map(LandmarkTruth::top_view_cm).collect();
    let cost = |perm: &[usize]| -> f64 {
        perm.iter()
            .zip(like)
            .map(|(&j, p)| (truth[j][0] - p[0]).hypot(truth[j][1] - p[1]))
            .sum()
    };
    let best = a
        .category
        .equivalent_labelings()
        .iter()
        .min_by(|x, y| cost(x).total_cmp(&cost(y)))
        .expect("every category has the identity labeling");
    best.iter().map(|&j| truth[j]).collect()
}

/// One fold attempt on `sample` seen in `image` (`jpeg` for the recording): recognise,
/// simulate, score, record; with a filmstrip when asked. `spread` holds the sample's spread once
/// simulated again, for its other attempts.
#[allow(clippy::too_many_arguments)]
fn attempt(
    scenario: &Scenario,
    recognizer: &Recognizer,
    sample: &StoredSample,
    image: &RgbImage,
    jpeg: &[u8],
    spread: &mut Option<Sample>,
    source: LandmarkSource,
    recordings: &Path,
    want_filmstrip: bool,
) -> Result<(FoldRun, Option<RgbImage>)> {
    let a = &sample.annotation;
    let settings = &scenario.folding;
    let mut run = FoldRun {
        index: sample.index,
        category: a.category,
        landmarks: source,
        success: false,
        cause: None,
        message: None,
        recognized_category: None,
        max_landmark_error_cm: None,
        planned_folds: 0,
        folds: Vec::new(),
        sequence_iou: None,
        sequence_particle_distance_cm: None,
        sim_secs: 0.0,
        steps: 0,
        recording: None,
        frames: 0,
    };
    let landmarks = match source {
        LandmarkSource::GroundTruth => Landmarks {
            category: a.category,
            table_cm: a.landmarks.iter().map(LandmarkTruth::top_view_cm).collect(),
            view: CameraView {
                landmarks_px: a
                    .landmarks
                    .iter()
                    .map(|l| (l.name.clone(), [l.x, l.y]))
                    .collect(),
                ..CameraView::default()
            },
            max_error_cm: None,
        },
        LandmarkSource::Recognized => match recognized_landmarks(recognizer, image, sample) {
            Ok(l) => {
                run.recognized_category = Some(l.category);
                l
            }
            Err((category, message)) => {
                run.recognized_category = category;
                run.cause = Some(FailureCause::Recognition);
                run.message = Some(message);
                return Ok((run, None));
            }
        },
    };
    run.max_landmark_error_cm = landmarks.max_error_cm;
    let robot = &settings.robot;
    let plan = match plan_folds(
        landmarks.category,
        &landmarks.table_cm,
        robot.grasp_inset_cm,
    ) {
        Ok(p) => p,
        Err(e) => {
            run.cause = Some(FailureCause::Recognition);
            run.message = Some(format!("no fold plan from the landmarks: {e}"));
            return Ok((run, None));
        }
    };
    run.planned_folds = plan.folds.len();
    let truth_cm = truth_landmarks_cm(sample, &landmarks.table_cm);
    let ideal_plan = plan_folds(a.category, &truth_cm, robot.grasp_inset_cm)
        .context("planning from the ground-truth landmarks")?;
    let spread = match spread {
        Some(s) => &*s,
        None => &*spread.insert(respread(scenario, sample)?),
    };
    let colours: Vec<[u8; 3]> = spread
        .mesh
        .rest_cm
        .iter()
        .map(|&p| {
            a.pattern
                .albedo(p)
                .map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
        })
        .collect();
    let name = format!("{}-{:04}-{}.rrd", a.category, sample.index, source.as_str());
    let mut view = landmarks.view;
    view.jpeg = jpeg.to_vec();
    let mut recorder = FoldRecorder::create(
        &recordings.join(&name),
        &name,
        &spread.mesh,
        &colours,
        &spread.positions_cm,
        scenario.sample.table,
        Some(&view),
        settings.record_rate_hz,
    )?;
    recorder.log_text(
        0.0,
        &format!(
            "{} test sample {}, folded from {} landmarks{}",
            a.category,
            sample.index,
            source.as_str().replace('_', " "),
            run.max_landmark_error_cm
                .map_or(String::new(), |e| format!(" (largest error {e:.2} cm)"))
        ),
    );
    let execution = execute(
        &spread.mesh,
        &a.fabric.physics(),
        scenario.sample.table,
        &spread.positions_cm,
        &plan,
        robot,
        &mut recorder,
    );
    score(&mut run, spread, &execution, &ideal_plan);
    let end = execution.sim_secs;
    for (k, f) in run.folds.iter().enumerate() {
        recorder.log_text(
            end,
            &format!(
                "score fold {}: IoU {:.3}, mean particle distance {:.2} cm",
                k + 1,
                f.iou,
                f.particle_distance_cm
            ),
        );
    }
    recorder.log_text(
        end,
        &match (run.success, &run.cause) {
            (true, _) => format!(
                "success: sequence IoU {:.3}",
                run.sequence_iou.unwrap_or_default()
            ),
            (false, cause) => format!(
                "failure ({}): {}",
                cause.map_or("?", FailureCause::as_str),
                run.message.clone().unwrap_or_default()
            ),
        },
    );
    run.frames = recorder.finish()?;
    run.recording = Some(format!("folds/{name}"));
    let strip = if want_filmstrip {
        Some(filmstrip(spread, &plan, &execution, &run))
    } else {
        None
    };
    Ok((run, strip))
}

/// The sample's cloth simulated again from its seed, checked against the stored annotation.
fn respread(scenario: &Scenario, sample: &StoredSample) -> Result<Sample> {
    let a = &sample.annotation;
    let spread = generate_sample(a.category, a.seed, &scenario.sample)
        .with_context(|| format!("simulating test sample {} again", sample.index))?;
    let drift = spread
        .annotation
        .landmarks
        .iter()
        .zip(&a.landmarks)
        .map(|(x, y)| {
            (0..3)
                .map(|k| (x.position_cm[k] - y.position_cm[k]).abs())
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    anyhow::ensure!(
        spread.annotation.attempt == a.attempt && drift < 1e-3,
        "test sample {} simulated again differs from its annotation (landmarks {drift:.3} cm \
         apart): was the data set generated from another scenario than {}?",
        sample.index,
        scenario.name
    );
    Ok(spread)
}

/// Fills `run`'s scores and outcome from the execution, against `ideal_plan`'s fold lines.
fn score(run: &mut FoldRun, spread: &Sample, execution: &Execution, ideal_plan: &FoldPlan) {
    let triangles = &spread.mesh.triangles;
    for (fold, ideal) in execution.folds.iter().zip(&ideal_plan.folds) {
        let target = ideal_fold_cm(&fold.before_cm, &ideal.line);
        let after = top_view_cm(&fold.after_cm);
        let moved: Vec<bool> = fold
            .before_cm
            .iter()
            .map(|p| ideal.line.signed_distance_cm([p[0], p[2]]) > 0.0)
            .collect();
        run.folds.push(FoldScore {
            name: ideal.name.clone(),
            iou: silhouette_iou(triangles, &after, &target, SILHOUETTE_CELL_CM),
            particle_distance_cm: mean_distance_cm(&after, &target),
            moved_on_top: moved_on_top_fraction(&fold.after_cm, &moved, LAYER_RADIUS_CM),
            grasped: fold.grippers.iter().map(|g| g.grasped.len()).collect(),
            max_slip_cm: fold.max_slip_cm,
        });
    }
    let mut ideal = top_view_cm(&spread.positions_cm);
    for fold in &ideal_plan.folds {
        ideal = ideal.iter().map(|&p| fold.line.fold(p)).collect();
    }
    let last = top_view_cm(&execution.final_cm);
    let sequence_iou = silhouette_iou(triangles, &last, &ideal, SILHOUETTE_CELL_CM);
    run.sequence_iou = Some(sequence_iou);
    run.sequence_particle_distance_cm = Some(mean_distance_cm(&last, &ideal));
    run.sim_secs = execution.sim_secs;
    run.steps = execution.steps;
    let complete = execution.failure.is_none() && execution.folds.len() == ideal_plan.folds.len();
    run.success =
        complete && sequence_iou >= SUCCESS_IOU && run.folds.iter().all(|f| f.iou >= SUCCESS_IOU);
    if run.success {
        return;
    }
    let recognition = run
        .max_landmark_error_cm
        .filter(|&e| e > RECOGNITION_ERROR_CM);
    (run.cause, run.message) = if let Some(e) = recognition {
        (
            Some(FailureCause::Recognition),
            Some(format!("a landmark is {e:.1} cm from its truth")),
        )
    } else if let Some(f) = &execution.failure {
        (Some(FailureCause::of(f)), Some(f.to_string()))
    } else {
        let worst = run
            .folds
            .iter()
            .enumerate()
            .min_by(|x, y| x.1.iou.total_cmp(&y.1.iou))
            .map(|(k, f)| format!("fold {} IoU {:.3}", k + 1, f.iou))
            .unwrap_or_default();
        (
            Some(FailureCause::Inaccurate),
            Some(format!("sequence IoU {sequence_iou:.3}, worst {worst}")),
        )
    };
}

fn jpeg_bytes(image: &RgbImage) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut bytes, 85)
        .encode_image(image)
        .context("encoding the camera image as JPEG")?;
    Ok(bytes)
}

/// The camera's view before each fold (with its line and grasps) and at the end.
fn filmstrip(spread: &Sample, plan: &FoldPlan, execution: &Execution, run: &FoldRun) -> RgbImage {
    let stage = &spread.stage;
    let camera = &stage.camera;
    let render = |positions: &[[f64; 3]]| {
        stage
            .render(
                Some(ClothSurface {
                    positions_cm: positions,
                    triangles: &spread.mesh.triangles,
                    rest_cm: &spread.mesh.rest_cm,
                    fabric: &spread.annotation.pattern,
                }),
                0,
            )
            .image
    };
    let px = |p: [f64; 2]| camera.pixel_from_table(p).unwrap_or([0.0, 0.0]);
    let mut frames = Vec::new();
    for (k, (fold, planned)) in execution.folds.iter().zip(&plan.folds).enumerate() {
        let n = planned.line.normal;
        let centre = planned.line.foot(fold.grasps_cm[0]);
        let d = [-n[1], n[0]];
        let line_px = [-80.0, 80.0].map(|t| px([centre[0] + t * d[0], centre[1] + t * d[1]]));
        let grasps_px: Vec<[f64; 2]> = fold.grasps_cm.iter().map(|&g| px(g)).collect();
        let score = run
            .folds
            .get(k)
            .map_or(String::new(), |f| format!(" IoU {:.2}", f.iou));
        frames.push(overlay::fold_step(
            &render(&fold.before_cm),
            line_px,
            &grasps_px,
            &format!("{}. {}{score}", k + 1, planned.name),
        ));
    }
    let caption = match (run.success, run.cause) {
        (true, _) => format!("done: IoU {:.2}", run.sequence_iou.unwrap_or_default()),
        (false, cause) => format!("failed: {}", cause.map_or("?", FailureCause::as_str)),
    };
    frames.push(overlay::fold_step(
        &render(&execution.final_cm),
        [[0.0; 2]; 2],
        &[],
        &caption,
    ));
    overlay::contact_sheet(&frames, frames.len() as u32, 2).expect("at least the final frame")
}
