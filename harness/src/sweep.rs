//! Robustness sweeps: one scenario evaluated over a grid of parameter values, the accuracy
//! against each parameter (issue 14: "the robustness curve that none of the public garment
//! benchmarks offers").
//!
//! [`run`] crosses the [`SweepParam`]s into a grid ([`param::grid`]), writes every point into
//! the scenario's TOML tree and validates it (`sim::scenario::Scenario::from_toml`: an unknown
//! key or a mistyped value is an error naming the point before anything is generated), then,
//! point after point, generates the point's test split into `DATA/<point>` (resumed: finished
//! samples are kept, [`crate::generation`]), evaluates the model there
//! ([`crate::evaluation`]) and writes the point's report folder `OUT/<point>`
//! ([`crate::report::write_folder`]). The model is, by [`ModelChoice`], learned once from the
//! unmodified scenario's training split (in `DATA/base`: how a fixed recognizer degrades), a
//! given file, or learned at every point from the point's own training split. Only the splits
//! a point needs are generated. Each data set folder keeps its scenario as `scenario.toml`; a
//! folder holding another scenario's samples is refused rather than mixed in.
//!
//! The sweep report ([`model::SweepReport`], `sweep.json`) holds the points in grid order with
//! their values and scores; [`writer::write`] makes `report.md`, `report.html` and one chart per
//! parameter ([`chart`]) from it alone.
//!
//! Cost: per point, one generation and one evaluation of the test split (plus a training with
//! [`ModelChoice::TrainEach`]); points run one after another, each on the whole rayon pool.

pub mod chart;
pub mod model;
pub mod param;
pub mod writer;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use sim::scenario::{CategoryCounts, Scenario, Split};

pub use model::SweepReport;
pub use param::{GridPoint, SweepError, SweepParam};

use crate::dataset::split_dir;
use crate::error::{Error, Result};
use crate::evaluation;
use crate::files;
use crate::generation;
use crate::job::trained_files;
use crate::model_file::ModelFile;
use crate::progress::Progress;
use crate::report::{self, Artifacts, NamedFile};
use crate::scenario_file::ScenarioText;
use crate::training;
use model::{
    LandmarkSummary, ModelInfo, ModelSource, PointGeneration, PointMetrics, PointValue,
    SweepParameter, SweepPoint,
};

/// Which model every point is evaluated with.
#[derive(Debug)]
pub enum ModelChoice {
    /// Learned once from the training split of the unmodified scenario.
    TrainOnce,
    /// A model file (its path, for the report).
    File {
        model: Box<ModelFile>,
        path: PathBuf,
    },
    /// Learned at every point from the point's training split.
    TrainEach,
}

/// A grid point made into a scenario.
struct PointScenario {
    point: GridPoint,
    scenario: Scenario,
    /// The edited scenario as TOML, kept in the point's data set as `scenario.toml`.
    text: String,
}

/// Sweeps `base` over the grid of `params`: data sets under `data`, the point reports and the
/// sweep report in `out`; returns the sweep report. Runs on the caller's rayon pool.
pub fn run(
    base: &ScenarioText,
    params: &[SweepParam],
    model: ModelChoice,
    data: &Path,
    out: &Path,
    progress: &dyn Progress,
) -> Result<SweepReport> {
    let scenario = base.scenario()?;
    let tree: toml::Table = toml::from_str(&base.text).map_err(|e| {
        Error::Invalid(format!("scenario {} is not a TOML table: {e}", base.origin))
    })?;
    let points = param::grid(params)?
        .into_iter()
        .map(|point| point_scenario(&tree, point))
        .collect::<Result<Vec<_>>>()?;
    if points.is_empty() {
        return Err(Error::Invalid(
            "a sweep needs at least one --param".to_string(),
        ));
    }
    let (fixed, model_info) = match model {
        ModelChoice::TrainOnce => {
            let dir = data.join("base");
            let text = toml::to_string(&tree).map_err(|e| {
                Error::Invalid(format!("writing scenario {} as TOML: {e}", base.origin))
            })?;
            let (trained, model) = train_on(&scenario, &text, &dir, progress)?;
            // The model and its angles chart beside the sweep report.
            for file in trained_files(&trained, &model) {
                files::write_atomic(&out.join(&file.path), &file.bytes)?;
            }
            let info = ModelInfo {
                source: ModelSource::BaseTraining,
                path: Some("model.json".to_string()),
                hash: Some(model.hash()),
            };
            (Some(model), info)
        }
        ModelChoice::File { model, path } => {
            let info = ModelInfo {
                source: ModelSource::File,
                path: Some(path.display().to_string()),
                hash: Some(model.hash()),
            };
            (Some(*model), info)
        }
        ModelChoice::TrainEach => (
            None,
            ModelInfo {
                source: ModelSource::EachPoint,
                path: None,
                hash: None,
            },
        ),
    };
    let mut swept = Vec::new();
    for (i, p) in points.iter().enumerate() {
        progress.note(&format!(
            "[{}/{}] {} ({})",
            i + 1,
            points.len(),
            p.point.name,
            p.point.describe()
        ));
        swept.push(run_point(p, fixed.as_ref(), data, out, progress)?);
    }
    let report = SweepReport {
        schema: model::SWEEP_SCHEMA.to_string(),
        binary_version: env!("CARGO_PKG_VERSION").to_string(),
        scenario: scenario.name.clone(),
        origin: base.origin.clone(),
        parameters: params
            .iter()
            .map(|p| SweepParameter {
                key: p.key.clone(),
                values: p.values.iter().map(|v| v.to_string()).collect(),
            })
            .collect(),
        model: model_info,
        points: swept,
    };
    writer::write(out, &report)?;
    Ok(report)
}

/// The scenario of a grid point: the base tree edited and validated.
fn point_scenario(tree: &toml::Table, point: GridPoint) -> Result<PointScenario> {
    let edited = param::apply(tree, &point)?;
    let text = toml::to_string(&edited)
        .map_err(|e| Error::Invalid(format!("writing sweep point {} as TOML: {e}", point.name)))?;
    let scenario = Scenario::from_toml(&text).map_err(|source| SweepError::Point {
        point: point.name.clone(),
        assignments: point.describe(),
        source: Box::new(source),
    })?;
    if scenario.counts.test.total() == 0 {
        return Err(SweepError::NoTestSamples {
            point: point.name.clone(),
            assignments: point.describe(),
        }
        .into());
    }
    Ok(PointScenario {
        point,
        scenario,
        text,
    })
}

/// The scenario with only the samples of `splits`: the seeds of a sample depend on its split
/// and index alone, so the samples made are those of the whole scenario.
fn only_splits(scenario: &Scenario, splits: &[Split]) -> Scenario {
    let mut s = scenario.clone();
    if !splits.contains(&Split::Train) {
        s.counts.train = CategoryCounts::default();
    }
    if !splits.contains(&Split::Test) {
        s.counts.test = CategoryCounts::default();
    }
    s
}

/// Generates (resuming) the `splits` of `scenario` into `dir`, which must hold no other
/// scenario's samples; `text` is the scenario's TOML, kept there as `scenario.toml`.
fn generate_splits(
    scenario: &Scenario,
    text: &str,
    dir: &Path,
    splits: &[Split],
    progress: &dyn Progress,
) -> Result<generation::Summary> {
    let kept = dir.join("scenario.toml");
    if kept.exists() {
        if files::read_text(&kept)? != text {
            return Err(Error::Invalid(format!(
                "{} holds a data set of another scenario ({} differs): remove it or choose \
                 another --data",
                dir.display(),
                kept.display()
            )));
        }
    } else {
        files::write_atomic(&kept, text.as_bytes())?;
    }
    generation::generate(&only_splits(scenario, splits), dir, None, progress)
}

/// Generates the training split of `scenario` into `dir` and learns a model from it.
fn train_on(
    scenario: &Scenario,
    text: &str,
    dir: &Path,
    progress: &dyn Progress,
) -> Result<(training::Trained, ModelFile)> {
    if scenario.counts.train.total() == 0 {
        return Err(Error::Invalid(format!(
            "scenario {} has no training samples to learn the model from: give a --model",
            scenario.name
        )));
    }
    progress.note(&format!(
        "learning the model from the training split of {} in {}",
        scenario.name,
        dir.display()
    ));
    generate_splits(scenario, text, dir, &[Split::Train], progress)?;
    let trained = training::train(
        &training::load_training_split(&split_dir(dir, Split::Train), progress)?,
        scenario.training.background,
    )?;
    let model = ModelFile::from_model(&trained.model)?;
    Ok((trained, model))
}

/// One point: its data set generated, the model evaluated on its test split, its report folder
/// written.
fn run_point(
    p: &PointScenario,
    fixed: Option<&ModelFile>,
    data: &Path,
    out: &Path,
    progress: &dyn Progress,
) -> Result<SweepPoint> {
    let dir = data.join(&p.point.folder);
    let learned;
    let (model, mut files) = match fixed {
        Some(model) => (model, Vec::new()),
        None => {
            let (trained, model) = train_on(&p.scenario, &p.text, &dir, progress)?;
            let files = trained_files(&trained, &model);
            learned = model;
            (&learned, files)
        }
    };
    let summary = generate_splits(&p.scenario, &p.text, &dir, &[Split::Test], progress)?;
    let test = summary
        .splits
        .get(&Split::Test)
        .cloned()
        .unwrap_or_default();
    let evaluation = evaluation::evaluate(&split_dir(&dir, Split::Test), model, progress)?;
    files.push(NamedFile {
        path: "scenario.toml".to_string(),
        bytes: p.text.clone().into_bytes(),
    });
    let artifacts = Artifacts {
        gallery: evaluation.gallery,
        files,
        ..Artifacts::default()
    };
    let point_report = evaluation.report;
    report::write_folder(&out.join(&p.point.folder), &point_report, &artifacts)?;
    Ok(SweepPoint {
        name: p.point.name.clone(),
        values: p
            .point
            .assignments
            .iter()
            .map(|a| PointValue {
                key: a.key.clone(),
                value: a.value_text(),
                number: a.number(),
            })
            .collect(),
        report: p.point.folder.clone(),
        data: dir.display().to_string(),
        model_hash: point_report.model_hash.clone(),
        generation: PointGeneration {
            requested: test.requested,
            generated: test.generated,
            skipped_existing: test.skipped_existing,
            failed: test.failed,
        },
        metrics: PointMetrics {
            test_images: point_report.segmentation.images,
            segmentation_rate: point_report.segmentation.success_rate,
            mean_iou: point_report.segmentation.mean_iou,
            auto_accuracy: point_report.classification.accuracy,
            landmarks: point_report
                .landmarks
                .iter()
                .map(|(c, l)| {
                    (
                        *c,
                        LandmarkSummary {
                            median_cm: l.all.median_cm,
                            mean_cm: l.all.mean_cm,
                            n: l.all.n,
                        },
                    )
                })
                .collect::<BTreeMap<_, _>>(),
        },
    })
}
