//! One fold attempt on a test garment: recognise its image (`auto`), simulate its spread again
//! from its seed (checked against the stored annotation), plan the folds from the landmarks on
//! the table plane (`sim::fold_plan`, where the plan is described), execute the plan in rapier
//! with both arms (`sim::folding`), open-loop or looking again after each fold
//! ([`crate::closed_loop`], which may retry a fold or revise the next ones), record it, and
//! score each fold (its retries with it) against the ideal fold across
//! the line planned from the ground-truth landmarks (labelled like the recognised ones where the
//! towel's symmetry allows either), and the whole sequence against all ideal folds in turn.
//!
//! Success ([`verdict`]): every fold and the sequence pass the strict criteria
//! ([`FoldCriteria`], described with the scores in `sim::fold_score`): the flap moved, lies in
//! its mirrored place and on top, and the fixed part stayed. The lenient score (every fold and
//! the sequence at a silhouette IoU of [`SUCCESS_IOU`]) is kept beside it as `iou_success`. A
//! failed attempt's cause is the first that applies: `recognition` (no
//! usable recognition, a wrong category, or a landmark more than [`RECOGNITION_ERROR_CM`] from
//! its truth), `unreachable`, `arms_cross`, `grasp_empty` (a gripper closed on no cloth),
//! `grasp_slip` (held particles left a gripper, or all slipped out of its grip), `physics` (the simulation became unhealthy), else `inaccurate`, whose
//! message names the first fold (or the sequence) that failed and its criterion.

use std::path::Path;

use garment::Category;
use image::RgbImage;
use recognizer::{CategoryChoice, Recognizer};
use sim::fold_plan::{FoldPlan, plan_folds};
use sim::fold_score::{
    FoldCriteria, FoldScores, LAYER_RADIUS_CM, fold_scores, ideal_fold_cm, top_view_cm,
};
use sim::folding::{Execution, FoldFailure, FoldObserver, FoldSupervisor, OpenLoop, execute};
use sim::render::ClothSurface;
use sim::sample::{LandmarkTruth, Sample, generate_sample};
use sim::scenario::Scenario;

use crate::closed_loop::ClosedLoop;
use crate::dataset::StoredSample;
use crate::error::{Error, Result};
use crate::landmark_error::table_errors_cm;
use crate::overlay;
use crate::recording::{CameraView, LiveViewer, Recorder, RecordingScene, ViewLandmark};
use crate::report::model::{
    FailureCause, FoldRun, FoldScore, GraspTally, LandmarkSource, RECOGNITION_ERROR_CM, SUCCESS_IOU,
};

impl FailureCause {
    /// The cause of an execution that stopped with `failure`.
    pub fn of(failure: &FoldFailure) -> Self {
        match failure {
            FoldFailure::Unreachable { .. } => FailureCause::Unreachable,
            FoldFailure::ArmsCross { .. } => FailureCause::ArmsCross,
            FoldFailure::GraspMissed { .. } => FailureCause::GraspEmpty,
            FoldFailure::GraspSlip { .. } | FoldFailure::GraspLost { .. } => {
                FailureCause::GraspSlip
            }
            FoldFailure::Physics { .. } => FailureCause::Physics,
        }
    }
}

/// A test garment to fold: the sample, its image as the camera took it, and that image as JPEG
/// for the recording.
#[derive(Debug, Clone, Copy)]
pub struct Garment<'a> {
    pub sample: &'a StoredSample,
    pub image: &'a RgbImage,
    pub jpeg: &'a [u8],
}

/// An attempt's scores, the filmstrip when one was asked for, what went wrong streaming its
/// recording to a live viewer, if anything (not part of the scores: the file is the record), and
/// whether it ran its plan as given (`sim::folding::Execution::followed_plan`; also when nothing
/// was executed).
#[derive(Debug)]
pub struct AttemptOutcome {
    pub run: FoldRun,
    pub filmstrip: Option<RgbImage>,
    pub live_error: Option<String>,
    pub followed_plan: bool,
}

impl AttemptOutcome {
    /// The open-loop attempt on the same garment, when this closed-loop one stands for it: it ran
    /// its plan as given, and the simulation is deterministic and untouched by looking, so the
    /// open loop would have carried out the same steps to the same cloth. Its run is this one's
    /// without the looks, marked [`FoldRun::same_as_closed_loop`], with this recording.
    pub fn open_loop_twin(&self) -> Option<AttemptOutcome> {
        (self.run.closed_loop && self.followed_plan).then(|| {
            let mut run = self.run.clone();
            run.closed_loop = false;
            run.looks.clear();
            run.same_as_closed_loop = true;
            AttemptOutcome {
                run,
                filmstrip: None,
                live_error: None,
                followed_plan: true,
            }
        })
    }
}

/// Where an attempt's recording goes: a file in `folder`, named after the attempt, and the live
/// viewer when there is one.
#[derive(Debug, Clone, Copy)]
pub struct RecordingTarget<'a> {
    pub folder: &'a Path,
    pub live: Option<&'a LiveViewer>,
}

/// The landmarks an attempt folds by, on the table (X, Z) cm, with what the recognizer saw.
struct Landmarks {
    category: Category,
    table_cm: Vec<[f64; 2]>,
    view: CameraView,
    max_error_cm: Option<f64>,
}

/// A recognition that gives nothing to fold by: the category `auto` named (if any) and why.
struct Unusable {
    category: Option<Category>,
    message: String,
}

/// Recognises the image.
fn recognized_landmarks(
    recognizer: &Recognizer,
    garment: &Garment<'_>,
) -> std::result::Result<Landmarks, Unusable> {
    let a = &garment.sample.annotation;
    let r = recognizer
        .recognize(garment.image, CategoryChoice::Auto)
        .map_err(|e| Unusable {
            category: None,
            message: format!("recognition failed: {e}"),
        })?;
    if r.category != a.category {
        return Err(Unusable {
            category: Some(r.category),
            message: format!("recognised as {} instead of {}", r.category, a.category),
        });
    }
    let found_px: Vec<[f64; 2]> = r.landmarks.iter().map(|l| [l.x, l.y]).collect();
    let truth_px: Vec<[f64; 2]> = a.landmarks.iter().map(|l| [l.x, l.y]).collect();
    let errors = table_errors_cm(a.category, &a.camera, &found_px, &truth_px);
    let table_cm = found_px
        .iter()
        .map(|&p| a.camera.table_from_pixel(p))
        .collect::<Option<Vec<_>>>()
        .ok_or(Unusable {
            category: Some(r.category),
            message: "a landmark's ray misses the table".to_string(),
        })?;
    Ok(Landmarks {
        category: r.category,
        table_cm,
        view: CameraView {
            jpeg: Vec::new(),
            contour_px: r.contour.clone(),
            polygon_px: r.polygon.clone(),
            landmarks: r
                .landmarks
                .iter()
                .map(|l| ViewLandmark {
                    name: l.name.to_string(),
                    px: [l.x, l.y],
                })
                .collect(),
        },
        max_error_cm: Some(errors.iter().copied().fold(0.0, f64::max)),
    })
}

/// For each of `like`'s landmarks, the index of the true landmark it is labelled as (among the
/// garment's equivalent labelings, [`garment::best_labeling`]: the one closest to `like`).
fn truth_labeling(sample: &StoredSample, like: &[[f64; 2]]) -> Vec<usize> {
    let a = &sample.annotation;
    let truth: Vec<[f64; 2]> = a.landmarks.iter().map(LandmarkTruth::top_view_cm).collect();
    garment::best_labeling(a.category, like, &truth, |p, q| {
        (p[0] - q[0]).hypot(p[1] - q[1])
    })
    .to_vec()
}

/// How an attempt is made: from which landmarks, and whether the robot looks again after each
/// fold (`crate::closed_loop`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AttemptKind {
    pub source: LandmarkSource,
    pub closed_loop: bool,
}

impl AttemptKind {
    /// The name its recording carries: `recognized`, `ground_truth`, with `-open_loop` when the
    /// scenario's loop is closed and this attempt's is not.
    pub fn recording_suffix(self, scenario_closed_loop: bool) -> String {
        if scenario_closed_loop && !self.closed_loop {
            format!("{}-open_loop", self.source.as_str())
        } else {
            self.source.as_str().to_string()
        }
    }
}

/// One fold attempt on `garment` of `kind`: recognise, simulate, score, record (to
/// `recordings` when given); with a filmstrip when asked. `spread` holds the sample's spread once
/// simulated again, for its other attempts.
pub fn attempt(
    scenario: &Scenario,
    recognizer: &Recognizer,
    garment: &Garment<'_>,
    spread: &mut Option<Sample>,
    kind: AttemptKind,
    recordings: Option<RecordingTarget<'_>>,
    want_filmstrip: bool,
) -> Result<AttemptOutcome> {
    let source = kind.source;
    let sample = garment.sample;
    let a = &sample.annotation;
    let settings = &scenario.folding;
    let mut run = FoldRun::new(sample.index, a.category, source);
    run.closed_loop = kind.closed_loop;
    let unfolded = |run: FoldRun| AttemptOutcome {
        run,
        filmstrip: None,
        live_error: None,
        followed_plan: true,
    };
    let landmarks = match source {
        LandmarkSource::GroundTruth => Landmarks {
            category: a.category,
            table_cm: a.landmarks.iter().map(LandmarkTruth::top_view_cm).collect(),
            view: CameraView {
                landmarks: a
                    .landmarks
                    .iter()
                    .map(|l| ViewLandmark {
                        name: l.name.clone(),
                        px: [l.x, l.y],
                    })
                    .collect(),
                ..CameraView::default()
            },
            max_error_cm: None,
        },
        LandmarkSource::Recognized => match recognized_landmarks(recognizer, garment) {
            Ok(l) => {
                run.recognized_category = Some(l.category);
                l
            }
            Err(unusable) => {
                run.recognized_category = unusable.category;
                run.fail(FailureCause::Recognition, unusable.message);
                return Ok(unfolded(run));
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
            run.fail(
                FailureCause::Recognition,
                format!("no fold plan from the landmarks: {e}"),
            );
            return Ok(unfolded(run));
        }
    };
    run.planned_folds = plan.folds.len();
    let labeling = truth_labeling(sample, &landmarks.table_cm);
    let truth_cm: Vec<[f64; 2]> = labeling
        .iter()
        .map(|&j| a.landmarks[j].top_view_cm())
        .collect();
    let ideal_plan =
        plan_folds(a.category, &truth_cm, robot.grasp_inset_cm).map_err(|source| Error::Plan {
            index: sample.index,
            source,
        })?;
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
    let name = format!(
        "{}-{:04}-{}.rrd",
        a.category,
        sample.index,
        kind.recording_suffix(settings.closed_loop)
    );
    let mut view = landmarks.view;
    view.jpeg = garment.jpeg.to_vec();
    let mut recorder = match recordings {
        Some(target) => Some(Recorder::create(
            &target.folder.join(&name),
            &name,
            &RecordingScene {
                mesh: &spread.mesh,
                vertex_colours: &colours,
                start_cm: &spread.positions_cm,
                table: scenario.sample.table,
                view: Some(&view),
                record_rate_hz: settings.record_rate_hz,
            },
            target.live,
        )?),
        None => None,
    };
    let log = |recorder: &mut Option<Recorder>, time_secs: f64, text: &str| {
        if let Some(r) = recorder {
            r.log_text(time_secs, text);
        }
    };
    log(
        &mut recorder,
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
    let mut no_observer = sim::folding::NoObserver;
    let observer: &mut dyn FoldObserver = match &mut recorder {
        Some(r) => r,
        None => &mut no_observer,
    };
    let particles: Vec<u32> = labeling
        .iter()
        .map(|&j| spread.annotation.landmarks[j].particle)
        .collect();
    let mut closed_loop = kind.closed_loop.then(|| {
        ClosedLoop::new(
            recognizer,
            spread,
            &landmarks.table_cm,
            particles,
            settings,
            recordings.is_some(),
        )
    });
    let mut open_loop = OpenLoop;
    let supervisor: &mut dyn FoldSupervisor = match &mut closed_loop {
        Some(c) => c,
        None => &mut open_loop,
    };
    let execution = execute(
        &spread.mesh,
        &a.fabric.physics(),
        scenario.sample.table,
        &spread.positions_cm,
        &plan,
        robot,
        a.seed,
        observer,
        supervisor,
    );
    if let Some(c) = closed_loop {
        if let Some(r) = &mut recorder {
            for v in &c.views {
                r.log_view(v.time_secs, &v.view);
            }
        }
        run.looks = c.looks;
    }
    score(
        &mut run,
        spread,
        &execution,
        &ideal_plan,
        &FoldCriteria::default(),
    );
    let end = execution.sim_secs;
    for (k, f) in run.folds.iter().enumerate() {
        let s = &f.scores;
        log(
            &mut recorder,
            end,
            &format!(
                "score fold {}: flap moved {:.2} of its travel, {:.2} cm from its place, fixed \
                 part moved {:.2} cm, on top {}, IoU {:.3} (gain {}): {}",
                k + 1,
                s.flap_moved_fraction,
                s.flap_error_cm,
                s.fixed_displacement_cm,
                s.moved_on_top
                    .map_or("–".to_string(), |v| format!("{v:.2}")),
                s.iou,
                s.iou_gain.map_or("–".to_string(), |g| format!("{g:.2}")),
                f.fault.map_or("pass", |x| x.as_str()),
            ),
        );
    }
    log(
        &mut recorder,
        end,
        &match (run.success, &run.cause) {
            (true, _) => format!(
                "success: sequence flap {:.2} cm from its place, IoU {:.3}",
                run.sequence.map_or(0.0, |s| s.flap_error_cm),
                run.sequence.map_or(0.0, |s| s.iou)
            ),
            (false, cause) => format!(
                "failure ({}): {}",
                cause.map_or("?", FailureCause::as_str),
                run.message.clone().unwrap_or_default()
            ),
        },
    );
    let mut live_error = None;
    if let Some(recorder) = recorder {
        let finished = recorder.finish()?;
        run.frames = finished.frames;
        run.recording = Some(format!("folds/{name}"));
        live_error = finished.live_error;
    }
    let filmstrip = want_filmstrip.then(|| filmstrip(spread, &execution, &run));
    Ok(AttemptOutcome {
        run,
        filmstrip,
        live_error,
        followed_plan: execution.followed_plan,
    })
}

/// The sample's cloth simulated again from its seed, checked against the stored annotation,
/// on the folding mesh (`folding.robot.particle_spacing_cm`).
fn respread(scenario: &Scenario, sample: &StoredSample) -> Result<Sample> {
    let a = &sample.annotation;
    let what = || format!("test sample {} again", sample.index);
    let spread = generate_sample(a.category, a.seed, &scenario.sample).map_err(|source| {
        Error::Simulation {
            what: what(),
            source,
        }
    })?;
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
    if spread.annotation.attempt != a.attempt || drift >= 1e-3 {
        return Err(Error::Invalid(format!(
            "test sample {} simulated again differs from its annotation (landmarks {drift:.3} cm \
             apart): was the data set generated from another scenario than {}?",
            sample.index, scenario.name
        )));
    }
    spread
        .with_particle_spacing(scenario.folding.robot.particle_spacing_cm.get(a.category))
        .map_err(|source| Error::Simulation {
            what: what(),
            source: source.into(),
        })
}

/// Fills `run`'s scores and outcome from the execution, against `ideal_plan`'s fold lines,
/// judged by `criteria`.
fn score(
    run: &mut FoldRun,
    spread: &Sample,
    execution: &Execution,
    ideal_plan: &FoldPlan,
    criteria: &FoldCriteria,
) {
    let triangles = &spread.mesh.triangles;
    for (fold, ideal) in execution.folds.iter().zip(&ideal_plan.folds) {
        let target = ideal_fold_cm(&fold.before_cm, &ideal.line);
        let scores = fold_scores(
            triangles,
            &fold.before_cm,
            &fold.after_cm,
            &target,
            Some(LAYER_RADIUS_CM),
        );
        run.folds.push(FoldScore {
            name: ideal.name.clone(),
            scores,
            fault: criteria.judge(&scores),
            grasped: fold.grippers.iter().map(|g| g.grasped.len()).collect(),
            max_slip_cm: fold.max_slip_cm,
            line: Some(fold.line),
            ideal_line: Some(ideal.line),
            tries: fold.tries,
        });
    }
    let mut ideal = top_view_cm(&spread.positions_cm);
    for fold in &ideal_plan.folds {
        ideal = ideal.iter().map(|&p| fold.line.fold(p)).collect();
    }
    let sequence = fold_scores(
        triangles,
        &spread.positions_cm,
        &execution.final_cm,
        &ideal,
        None,
    );
    run.sequence = Some(sequence);
    run.sequence_fault = criteria.judge(&sequence);
    run.sim_secs = execution.sim_secs;
    run.steps = execution.steps;
    run.grasps = GraspTally::of(&execution.grasps);
    let v = verdict(
        &run.folds,
        &sequence,
        ideal_plan.folds.len(),
        execution.failure.as_ref(),
        run.max_landmark_error_cm,
        criteria,
    );
    run.success = v.cause.is_none();
    run.iou_success = v.iou_success;
    (run.cause, run.message) = (v.cause, v.message);
}

/// Whether an executed attempt succeeded, and if not, why.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// None on success (by the strict criteria).
    pub cause: Option<FailureCause>,
    pub message: Option<String>,
    /// The lenient score's success: complete, every fold and the sequence at IoU ≥
    /// [`SUCCESS_IOU`].
    pub iou_success: bool,
}

/// The success/cause decision of an executed attempt: `folds` are the scores of the folds that
/// ran (of `planned` ideal folds), `sequence` the final cloth's against the plan's ideal,
/// `failure` why the execution stopped, if it did, and `max_landmark_error_cm` the largest
/// recognised landmark error (none from true landmarks). It succeeds when the execution is
/// complete and every fold and the sequence pass `criteria`.
pub fn verdict(
    folds: &[FoldScore],
    sequence: &FoldScores,
    planned: usize,
    failure: Option<&FoldFailure>,
    max_landmark_error_cm: Option<f64>,
    criteria: &FoldCriteria,
) -> Verdict {
    let complete = failure.is_none() && folds.len() == planned;
    let iou_success = complete
        && sequence.iou >= SUCCESS_IOU
        && folds.iter().all(|f| f.scores.iou >= SUCCESS_IOU);
    let fault = folds
        .iter()
        .enumerate()
        .find_map(|(k, f)| {
            criteria.judge(&f.scores).map(|fault| {
                format!(
                    "fold {} ({}): {}",
                    k + 1,
                    f.name,
                    criteria.explain(fault, &f.scores)
                )
            })
        })
        .or_else(|| {
            criteria
                .judge(sequence)
                .map(|fault| format!("sequence: {}", criteria.explain(fault, sequence)))
        });
    if complete && fault.is_none() {
        return Verdict {
            cause: None,
            message: None,
            iou_success,
        };
    }
    let (cause, message) =
        if let Some(e) = max_landmark_error_cm.filter(|&e| e > RECOGNITION_ERROR_CM) {
            (
                FailureCause::Recognition,
                format!("a landmark is {e:.1} cm from its truth"),
            )
        } else if let Some(f) = failure {
            (FailureCause::of(f), f.to_string())
        } else {
            (
                FailureCause::Inaccurate,
                fault.unwrap_or_else(|| format!("{} of {planned} folds ran", folds.len())),
            )
        };
    Verdict {
        cause: Some(cause),
        message: Some(message),
        iou_success,
    }
}

/// The camera's view before each fold (with its line and grasps) and at the end.
fn filmstrip(spread: &Sample, execution: &Execution, run: &FoldRun) -> RgbImage {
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
    for (k, fold) in execution.folds.iter().enumerate() {
        let n = fold.line.normal;
        let centre = fold.line.foot(fold.grasps_cm[0]);
        let d = [-n[1], n[0]];
        let line_px = [-80.0, 80.0].map(|t| px([centre[0] + t * d[0], centre[1] + t * d[1]]));
        let grasps_px: Vec<[f64; 2]> = fold.grasps_cm.iter().map(|&g| px(g)).collect();
        let score = run.folds.get(k).map_or(String::new(), |f| {
            format!(
                " flap {:.1} cm off, IoU {:.2}",
                f.scores.flap_error_cm, f.scores.iou
            )
        });
        frames.push(overlay::fold_step(
            &render(&fold.before_cm),
            line_px,
            &grasps_px,
            &format!("{}. {}{score}", k + 1, fold.name),
        ));
    }
    let caption = match (run.success, run.cause) {
        (true, _) => format!(
            "done: flap {:.1} cm off, IoU {:.2}",
            run.sequence.map_or(0.0, |s| s.flap_error_cm),
            run.sequence.map_or(0.0, |s| s.iou)
        ),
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A fold's scores: its flap moved all the way, 0.5 cm from its place, the fixed part
    /// 0.2 cm, all on top, at silhouette IoU `iou`.
    fn scores(iou: f64) -> FoldScores {
        FoldScores {
            iou,
            unfolded_iou: 0.5,
            iou_gain: Some((iou - 0.5) / 0.5),
            particle_distance_cm: 0.3,
            flap_particles: 100,
            flap_travel_cm: 12.0,
            flap_moved_fraction: 1.0,
            flap_error_cm: 0.5,
            flap_error_fraction: 0.5 / 12.0,
            flap_overshoot_cm: 0.0,
            flap_sideways_cm: 0.0,
            fixed_displacement_cm: 0.2,
            fixed_displacement_fraction: 0.2 / 12.0,
            moved_on_top: Some(1.0),
        }
    }

    fn fold(name: &str, scores: FoldScores) -> FoldScore {
        FoldScore {
            line: None,
            ideal_line: None,
            tries: 1,
            name: name.to_string(),
            scores,
            fault: FoldCriteria::default().judge(&scores),
            grasped: vec![10, 10],
            max_slip_cm: 0.1,
        }
    }

    fn good(iou: f64) -> FoldScore {
        fold("fold", scores(iou))
    }

    fn judge(
        folds: &[FoldScore],
        sequence: &FoldScores,
        planned: usize,
        failure: Option<&FoldFailure>,
        max_landmark_error_cm: Option<f64>,
    ) -> Verdict {
        let criteria = FoldCriteria::default();
        verdict(
            folds,
            sequence,
            planned,
            failure,
            max_landmark_error_cm,
            &criteria,
        )
    }

    #[test]
    fn every_fold_and_the_sequence_passing_is_a_success_by_both_scores_at_the_success_iou() {
        let v = judge(
            &[good(0.95), good(SUCCESS_IOU)],
            &scores(SUCCESS_IOU),
            2,
            None,
            Some(1.0),
        );
        assert_eq!(
            v,
            Verdict {
                cause: None,
                message: None,
                iou_success: true,
            }
        );
        // From true landmarks there is no landmark error at all.
        assert_eq!(judge(&[good(0.9)], &scores(0.9), 1, None, None).cause, None);
        // The strict criteria do not look at the IoU: below it only the IoU score fails.
        let v = judge(&[good(0.75)], &scores(0.9), 1, None, None);
        assert_eq!((v.cause, v.iou_success), (None, false));
    }

    #[test]
    fn an_undone_fold_fails_naming_the_fold_and_its_criterion_though_its_iou_passes() {
        let undone = FoldScores {
            flap_moved_fraction: 0.0,
            flap_error_cm: 12.0,
            flap_error_fraction: 1.0,
            flap_overshoot_cm: -12.0,
            ..scores(0.85)
        };
        let v = judge(
            &[
                good(0.95),
                fold("left side onto the back", undone),
                good(0.9),
            ],
            &scores(0.85),
            3,
            None,
            Some(0.5),
        );
        assert_eq!(v.cause, Some(FailureCause::Inaccurate));
        assert_eq!(
            v.message.as_deref(),
            Some(
                "fold 2 (left side onto the back): flap_not_moved: the flap moved 0.00 of its \
                 12.0 cm travel (at least 0.5)"
            )
        );
        assert!(v.iou_success);
    }

    #[test]
    fn a_sequence_failing_alone_fails_the_attempt_naming_the_sequence() {
        let off = FoldScores {
            flap_error_cm: 4.25,
            ..scores(0.9)
        };
        let v = judge(&[good(0.9), good(0.9)], &off, 2, None, None);
        assert_eq!(v.cause, Some(FailureCause::Inaccurate));
        assert_eq!(
            v.message.as_deref(),
            Some("sequence: misplaced: the flap lies 4.25 cm from its place (at most 3)")
        );
        // Every fold good, the sequence's IoU not: a failure by the IoU score only.
        let v = judge(&[good(0.9), good(0.9)], &scores(0.79), 2, None, None);
        assert_eq!((v.cause, v.iou_success), (None, false));
    }

    #[test]
    fn fewer_folds_than_planned_are_no_success_even_when_each_was_good() {
        let v = judge(&[good(0.95)], &scores(0.9), 2, None, None);
        assert_eq!(v.cause, Some(FailureCause::Inaccurate));
        assert_eq!(v.message.as_deref(), Some("1 of 2 folds ran"));
        assert!(!v.iou_success);
    }

    #[test]
    fn an_execution_failure_is_the_cause_unless_a_landmark_was_too_far_off() {
        let slip = FoldFailure::GraspSlip {
            fold: 1,
            gripper: 0,
            particles: 3,
            distance_cm: 2.5,
        };
        let v = judge(
            &[good(0.9)],
            &scores(0.6),
            2,
            Some(&slip),
            Some(RECOGNITION_ERROR_CM),
        );
        assert_eq!(v.cause, Some(FailureCause::GraspSlip));
        assert_eq!(v.message, Some(slip.to_string()));
        let unreachable = FoldFailure::Unreachable {
            fold: 0,
            reason: "left arm: out of reach".to_string(),
        };
        assert_eq!(
            judge(&[], &scores(0.5), 2, Some(&unreachable), None).cause,
            Some(FailureCause::Unreachable)
        );
        // A landmark beyond the bound makes any failure the recognizer's.
        let v = judge(&[good(0.9)], &scores(0.6), 2, Some(&slip), Some(4.3));
        assert_eq!(v.cause, Some(FailureCause::Recognition));
        assert_eq!(
            v.message.as_deref(),
            Some("a landmark is 4.3 cm from its truth")
        );
        // ... but not a success: a far landmark that still folds well succeeds.
        assert_eq!(
            judge(&[good(0.9)], &scores(0.9), 1, None, Some(4.3)).cause,
            None
        );
    }

    #[test]
    fn each_execution_failure_has_its_cause() {
        let cases = [
            (
                FoldFailure::ArmsCross {
                    fold: 0,
                    clearance_cm: 10.0,
                },
                FailureCause::ArmsCross,
            ),
            (
                FoldFailure::GraspMissed {
                    fold: 0,
                    gripper: 1,
                    radius_cm: 2.0,
                },
                FailureCause::GraspEmpty,
            ),
            (
                FoldFailure::GraspLost {
                    fold: 1,
                    gripper: 0,
                    particles: 12,
                },
                FailureCause::GraspSlip,
            ),
            (
                FoldFailure::Physics {
                    fold: 2,
                    reason: "exploded".to_string(),
                },
                FailureCause::Physics,
            ),
        ];
        for (failure, cause) in cases {
            assert_eq!(FailureCause::of(&failure), cause, "{failure}");
        }
    }
}
