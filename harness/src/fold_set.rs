//! Folding a split (`[folding] split`, the test split unless developing the plan): the first
//! `[folding] count` garments of each category ([`FoldingSet::Scenario`]), or the garments named
//! by their recordings' names ([`FoldingSet::Only`], `fold --only towel-0003`), each from
//! its recognised landmarks and (with `[folding] reference = true`) from its true ones, one
//! [`fold_attempt::attempt`] each, in parallel (each attempt on one thread, so the scores are the
//! same with any thread count); the folding part of the report, the filmstrips and the folder of
//! recordings. An open-loop attempt beside the closed loop is simulated only when its closed-loop
//! twin departed from the plan; otherwise it is the twin's simulation
//! ([`AttemptOutcome::open_loop_twin`]).

use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;
use std::str::FromStr;
use std::time::Instant;

use garment::Category;
use rayon::prelude::*;
use sim::fold_score::{FoldCriteria, FoldScores};
use sim::scenario::{FoldingSettings, Scenario};

use crate::dataset::{StoredSample, list_samples};
use crate::error::{Error, Result};
use crate::files;
use crate::fold_attempt::{self, AttemptKind, AttemptOutcome, Garment, RecordingTarget};
use crate::model_file::ModelFile;
use crate::progress::Progress;
use crate::recording::LiveViewer;
use crate::report::Filmstrip;
use crate::report::model::{
    CategoryFolding, FoldRun, FoldingReport, FoldingSummary, GraspTally, LandmarkSource, LookTally,
    PAPER_SUCCESS_RATE, RECOGNITION_ERROR_CM, SUCCESS_IOU,
};
use crate::stats::median;

/// JPEG quality of the camera image in a recording.
pub const RECORDING_JPEG_QUALITY: u8 = 85;

/// A garment of a split by the name its recordings carry: its category and its index in the
/// split, `towel-0003` (`short_sleeved-0012`; `short-sleeved-0012` too).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GarmentId {
    pub category: Category,
    pub index: usize,
}

/// A garment name that is not `CATEGORY-INDEX`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0:?} does not name a garment: expected CATEGORY-INDEX, e.g. towel-0003")]
pub struct InvalidGarmentId(pub String);

impl FromStr for GarmentId {
    type Err = InvalidGarmentId;

    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        let invalid = || InvalidGarmentId(s.to_owned());
        let (category, index) = s.rsplit_once('-').ok_or_else(invalid)?;
        if index.is_empty() || !index.bytes().all(|b| b.is_ascii_digit()) {
            return Err(invalid());
        }
        Ok(Self {
            category: category.parse().map_err(|_| invalid())?,
            index: index.parse().map_err(|_| invalid())?,
        })
    }
}

impl fmt::Display for GarmentId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}-{:04}", self.category, self.index)
    }
}

/// Which garments of the split are folded.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FoldingSet {
    /// The scenario's: the first `[folding] count` of each category.
    Scenario,
    /// These, in this order, whatever the count (each must be in the split, of its category).
    Only(Vec<GarmentId>),
}

impl FoldingSet {
    /// The samples of `samples` (the split at `split`) this set folds.
    fn choose<'s>(
        &self,
        samples: &'s [StoredSample],
        count: usize,
        split: &Path,
    ) -> Result<Vec<&'s StoredSample>> {
        match self {
            FoldingSet::Scenario => Ok(Category::ALL
                .iter()
                .flat_map(|&c| {
                    samples
                        .iter()
                        .filter(move |s| s.annotation.category == c)
                        .take(count)
                })
                .collect()),
            FoldingSet::Only(ids) => ids
                .iter()
                .map(|id| {
                    let sample = samples
                        .iter()
                        .find(|s| s.index == id.index)
                        .ok_or_else(|| {
                            Error::Invalid(format!(
                                "{id}: {} has no sample {}",
                                split.display(),
                                id.index
                            ))
                        })?;
                    if sample.annotation.category != id.category {
                        return Err(Error::Invalid(format!(
                            "{id}: sample {} of {} is {}, not {}",
                            id.index,
                            split.display(),
                            sample.annotation.category,
                            id.category
                        )));
                    }
                    Ok(sample)
                })
                .collect(),
        }
    }
}

/// The folding part of a report folder: the scores, the filmstrips, and the folder of recordings
/// (beside the report folder, to be moved into it as `folds/`).
#[derive(Debug)]
pub struct Folded {
    pub report: FoldingReport,
    pub filmstrips: Vec<Filmstrip>,
    pub recordings: Option<tempfile::TempDir>,
}

/// Folds `set` of the split folder `split` (the scenario's `[folding] split`) on the current
/// rayon pool; recordings (with the `recording` feature) go to a temporary folder beside the
/// report folder `out`, and are streamed to `live` as they are written when it is given.
pub fn fold_split(
    scenario: &Scenario,
    split: &Path,
    set: &FoldingSet,
    model: &ModelFile,
    out: &Path,
    live: Option<&LiveViewer>,
    progress: &dyn Progress,
) -> Result<Folded> {
    let samples = list_samples(split)?;
    let settings = &scenario.folding;
    let chosen = set.choose(&samples, settings.count, split)?;
    let kinds = attempt_kinds(settings);
    let recordings = if cfg!(feature = "recording") {
        let parent = files::folder_of(out);
        files::create_folder(parent)?;
        Some(
            tempfile::Builder::new()
                .prefix(".folds-")
                .tempdir_in(parent)
                .map_err(Error::io("creating a folder for recordings in", parent))?,
        )
    } else {
        None
    };
    // The filmstrip of a category shows its first recognised attempt.
    let filmstrip_of = |s: &StoredSample, kind: AttemptKind| {
        kind == kinds[0]
            && chosen
                .iter()
                .find(|c| c.annotation.category == s.annotation.category)
                .is_some_and(|c| c.index == s.index)
    };
    progress.start(
        &format!("folding {}", scenario.name),
        chosen.len() * kinds.len(),
        "attempts",
    );
    let start = Instant::now();
    // One job per garment: its image is read, and its spread simulated again, once for all its
    // attempts.
    let outcomes: Vec<Vec<AttemptOutcome>> = chosen
        .par_iter()
        .map(|&sample| {
            let image = files::read_rgb(&sample.paths.image)?;
            let jpeg = files::jpeg_bytes(&image, RECORDING_JPEG_QUALITY)?;
            let garment = Garment {
                sample,
                image: &image,
                jpeg: &jpeg,
            };
            let mut spread = None;
            let mut outcomes: Vec<AttemptOutcome> = Vec::with_capacity(kinds.len());
            for &kind in &kinds {
                // An open-loop attempt whose closed-loop twin ran the plan as given is that
                // twin's simulation (`AttemptOutcome::open_loop_twin`).
                let twin = outcomes
                    .iter()
                    .filter(|o| !kind.closed_loop && o.run.landmarks == kind.source)
                    .find_map(AttemptOutcome::open_loop_twin);
                let outcome = match twin {
                    Some(twin) => twin,
                    None => fold_attempt::attempt(
                        scenario,
                        &model.recognizer,
                        &garment,
                        &mut spread,
                        kind,
                        recordings.as_ref().map(|folder| RecordingTarget {
                            folder: folder.path(),
                            live,
                        }),
                        filmstrip_of(sample, kind),
                    )
                    .map_err(|e| e.in_sample("folding sample", sample.index))?,
                };
                progress.advance();
                outcomes.push(outcome);
            }
            Ok(outcomes)
        })
        .collect::<Result<_>>()?;
    progress.finish();
    let wall_secs = start.elapsed().as_secs_f64();
    let mut filmstrips = Vec::new();
    let mut runs = Vec::new();
    for outcome in outcomes.into_iter().flatten() {
        if let Some(e) = outcome.live_error {
            progress.note(&format!(
                "the live viewer missed part of {}'s recording ({e}); the file is whole",
                outcome.run.recording.as_deref().unwrap_or("an attempt")
            ));
        }
        if let Some(image) = outcome.filmstrip {
            filmstrips.push(Filmstrip {
                category: outcome.run.category,
                image,
            });
        }
        runs.push(outcome.run);
    }
    let of_kind = |kind: AttemptKind| {
        summarise(
            runs.iter()
                .filter(move |r| r.landmarks == kind.source && r.closed_loop == kind.closed_loop),
        )
    };
    let recognized = of_kind(kinds[0]);
    let ground_truth = settings.reference.then(|| {
        of_kind(AttemptKind {
            source: LandmarkSource::GroundTruth,
            closed_loop: settings.closed_loop,
        })
    });
    let open_loop = (settings.closed_loop && settings.open_loop_beside).then(|| {
        of_kind(AttemptKind {
            source: LandmarkSource::Recognized,
            closed_loop: false,
        })
    });
    Ok(Folded {
        report: FoldingReport {
            split: settings.split,
            criteria: FoldCriteria::default(),
            success_iou: SUCCESS_IOU,
            recognition_error_cm: RECOGNITION_ERROR_CM,
            paper_success_rate: PAPER_SUCCESS_RATE,
            recognized,
            ground_truth,
            open_loop,
            closed_loop: settings.closed_loop,
            retries: settings.retries,
            wall_secs,
            runs,
        },
        filmstrips,
        recordings,
    })
}

/// The attempts made on each garment: from its recognised landmarks with the scenario's loop
/// first (the headline figures), then from them open-loop (when the loop is closed and
/// `open_loop_beside`), then from its true landmarks with the scenario's loop (`reference`).
pub fn attempt_kinds(settings: &FoldingSettings) -> Vec<AttemptKind> {
    let mut kinds = vec![AttemptKind {
        source: LandmarkSource::Recognized,
        closed_loop: settings.closed_loop,
    }];
    if settings.closed_loop && settings.open_loop_beside {
        kinds.push(AttemptKind {
            source: LandmarkSource::Recognized,
            closed_loop: false,
        });
    }
    if settings.reference {
        kinds.push(AttemptKind {
            source: LandmarkSource::GroundTruth,
            closed_loop: settings.closed_loop,
        });
    }
    kinds
}

/// The scores of a set of attempts: success rates (strict and by IoU) overall and per category,
/// median fold scores, IoUs and particle distance, failure causes and failed criteria.
pub fn summarise<'a>(runs: impl Iterator<Item = &'a FoldRun> + Clone) -> FoldingSummary {
    let rate = |s: usize, n: usize| if n == 0 { 0.0 } else { s as f64 / n as f64 };
    let attempts = runs.clone().count();
    let successes = runs.clone().filter(|r| r.success).count();
    let iou_successes = runs.clone().filter(|r| r.iou_success).count();
    let fold_median = |score: fn(&FoldScores) -> f64| -> Option<f64> {
        let values: Vec<f64> = runs
            .clone()
            .flat_map(|r| r.folds.iter().map(move |f| score(&f.scores)))
            .collect();
        median(&values)
    };
    let sequence_ious: Vec<f64> = runs
        .clone()
        .filter_map(|r| r.sequence.map(|s| s.iou))
        .collect();
    let distances: Vec<f64> = runs
        .clone()
        .filter_map(|r| r.sequence.map(|s| s.particle_distance_cm))
        .collect();
    let mut failure_causes = BTreeMap::new();
    for cause in runs.clone().filter_map(|r| r.cause) {
        *failure_causes
            .entry(cause.as_str().to_string())
            .or_default() += 1;
    }
    let mut fold_faults = BTreeMap::new();
    for fault in runs.clone().flat_map(|r| {
        r.folds
            .iter()
            .filter_map(|f| f.fault)
            .chain(r.sequence_fault)
    }) {
        *fold_faults.entry(fault.as_str().to_string()).or_default() += 1;
    }
    let categories = Category::ALL
        .into_iter()
        .filter_map(|c| {
            let of: Vec<&FoldRun> = runs.clone().filter(|r| r.category == c).collect();
            (!of.is_empty()).then(|| {
                let s = of.iter().filter(|r| r.success).count();
                let iou_s = of.iter().filter(|r| r.iou_success).count();
                let ious: Vec<f64> = of
                    .iter()
                    .filter_map(|r| r.sequence.map(|s| s.iou))
                    .collect();
                let flap_errors: Vec<f64> = of
                    .iter()
                    .flat_map(|r| r.folds.iter().map(|f| f.scores.flap_error_cm))
                    .collect();
                (
                    c,
                    CategoryFolding {
                        attempts: of.len(),
                        successes: s,
                        success_rate: rate(s, of.len()),
                        iou_successes: iou_s,
                        iou_success_rate: rate(iou_s, of.len()),
                        median_flap_error_cm: median(&flap_errors),
                        median_sequence_iou: median(&ious),
                        grasps: GraspTally::sum(of.iter().map(|r| &r.grasps)),
                        looks: LookTally::of(of.iter().copied()),
                    },
                )
            })
        })
        .collect();
    FoldingSummary {
        attempts,
        successes,
        success_rate: rate(successes, attempts),
        iou_successes,
        iou_success_rate: rate(iou_successes, attempts),
        median_flap_moved_fraction: fold_median(|s| s.flap_moved_fraction),
        median_flap_error_cm: fold_median(|s| s.flap_error_cm),
        median_fixed_displacement_cm: fold_median(|s| s.fixed_displacement_cm),
        median_fold_iou: fold_median(|s| s.iou),
        median_sequence_iou: median(&sequence_ious),
        median_particle_distance_cm: median(&distances),
        failure_causes,
        grasps: GraspTally::sum(runs.clone().map(|r| &r.grasps)),
        looks: LookTally::of(runs.clone()),
        fold_faults,
        categories,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn garment_names_parse_as_the_recordings_write_them() {
        for (text, category, index) in [
            ("towel-0003", Category::Towel, 3),
            ("pants-12", Category::Pants, 12),
            ("short_sleeved-0000", Category::ShortSleeved, 0),
            ("short-sleeved-0007", Category::ShortSleeved, 7),
            ("long_sleeved-0101", Category::LongSleeved, 101),
        ] {
            let id: GarmentId = text.parse().unwrap();
            assert_eq!(id, GarmentId { category, index });
            // Written back as the recording's name begins, and read again.
            assert_eq!(id.to_string().parse::<GarmentId>(), Ok(id));
        }
        assert_eq!(
            GarmentId {
                category: Category::LongSleeved,
                index: 7
            }
            .to_string(),
            "long_sleeved-0007"
        );
        for bad in [
            "towel",
            "towel-",
            "sock-0001",
            "towel-3a",
            "towel--1",
            "-0003",
            "",
        ] {
            assert_eq!(
                bad.parse::<GarmentId>(),
                Err(InvalidGarmentId(bad.to_owned())),
                "{bad}"
            );
        }
    }
}
