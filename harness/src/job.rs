//! The jobs the commands run, from their inputs to a report folder: the whole job on a scenario
//! ([`run`]: generate, train, evaluate, fold), folding a generated data set ([`fold`]), and
//! evaluating a model on a test split or an external data set ([`evaluate`]). Each runs on the
//! caller's rayon pool and reports its steps through [`Progress`].

use std::path::Path;

use recognizer::polygonal_model::class_names;
use sim::scenario::{Scenario, Split};

use crate::charts;
use crate::dataset::split_dir;
use crate::error::{Error, Result};
use crate::evaluation::{self, Evaluation};
use crate::files;
use crate::fold_set::{self, Folded, FoldingSet};
use crate::generation;
use crate::model_file::ModelFile;
use crate::progress::Progress;
use crate::recording::LiveViewer;
use crate::report::{self, Artifacts, NamedFile, Report};
use crate::sample_set::SampleSet;
use crate::training::{self, Trained};

/// The report folder's artifacts from an evaluation, with folding's when there is one.
fn artifacts(
    evaluation: Evaluation,
    folded: Option<Folded>,
    files: Vec<NamedFile>,
) -> (Report, Artifacts) {
    let mut report = evaluation.report;
    let mut artifacts = Artifacts {
        gallery: evaluation.gallery,
        files,
        ..Artifacts::default()
    };
    if let Some(folded) = folded {
        report.folding = Some(folded.report);
        artifacts.filmstrips = folded.filmstrips;
        artifacts.recordings = folded.recordings;
    }
    (report, artifacts)
}

/// The model file and the angles chart (the paper's Fig. 5) of a training.
pub fn trained_files(trained: &Trained, model: &ModelFile) -> Vec<NamedFile> {
    vec![
        NamedFile {
            path: "model.json".to_string(),
            bytes: model.text.clone().into_bytes(),
        },
        NamedFile {
            path: "angles.svg".to_string(),
            bytes: charts::angles_svg(&angle_data(trained)).into_bytes(),
        },
    ]
}

/// The angles chart's data: per category, each class's learned distribution and training angles.
fn angle_data(trained: &Trained) -> charts::AngleData {
    charts::AngleData {
        categories: trained
            .angles
            .iter()
            .map(|a| {
                let learned = &trained.model.garment(a.category).angles;
                let classes = class_names(a.category)
                    .iter()
                    .zip(learned)
                    .zip(&a.by_class_deg)
                    .map(|((name, d), samples)| charts::AngleClass {
                        name: name.to_string(),
                        mean_deg: d.mean_rad().to_degrees(),
                        std_deg: d.variance_rad2().sqrt().to_degrees(),
                        samples_deg: samples.clone(),
                    })
                    .collect();
                (a.category, classes)
            })
            .collect(),
    }
}

/// Evaluates `model` on the data set `set` (a generated test split or an external data set)
/// and writes the report folder `out`.
pub fn evaluate(
    set: &SampleSet,
    model: &ModelFile,
    out: &Path,
    progress: &dyn Progress,
) -> Result<Report> {
    let (report, artifacts) = artifacts(
        evaluation::evaluate_set(set, model, progress)?,
        None,
        Vec::new(),
    );
    report::write_folder(out, &report, &artifacts)?;
    Ok(report)
}

/// Evaluates `model` on the test split of the data set `data` and folds `set` of the
/// scenario's folding split, streaming each attempt's recording to `live` when given; writes the
/// report folder `out`.
pub fn fold(
    scenario: &Scenario,
    data: &Path,
    set: &FoldingSet,
    model: &ModelFile,
    out: &Path,
    live: Option<&LiveViewer>,
    progress: &dyn Progress,
) -> Result<Report> {
    let (test, folding) = (
        split_dir(data, Split::Test),
        split_dir(data, scenario.folding.split),
    );
    for (dir, split) in [(&test, Split::Test), (&folding, scenario.folding.split)] {
        if !dir.is_dir() {
            return Err(Error::Invalid(format!(
                "{} has no {split} split: run `foldbench generate` first",
                data.display()
            )));
        }
    }
    let evaluation = evaluation::evaluate(&test, model, progress)?;
    let folded = fold_set::fold_split(scenario, &folding, set, model, out, live, progress)?;
    let (report, artifacts) = artifacts(evaluation, Some(folded), Vec::new());
    report::write_folder(out, &report, &artifacts)?;
    Ok(report)
}

/// The whole job: generates the scenario's data set into `data` (resuming what exists), learns
/// the model from its training split, evaluates it on the test split, folds the scenario's
/// folding set, and writes the report folder `out` with the model, its angles chart, the
/// training summary and the generation summary beside the report.
pub fn run(
    scenario: &Scenario,
    data: &Path,
    out: &Path,
    progress: &dyn Progress,
) -> Result<Report> {
    // Checked before anything is generated: a job that would train or evaluate on nothing.
    for (split, counts) in [
        (Split::Train, &scenario.counts.train),
        (Split::Test, &scenario.counts.test),
    ] {
        if counts.total() == 0 {
            return Err(Error::Invalid(format!(
                "scenario {}: counts.{split} are all 0, but `run` trains on the train split and \
                 evaluates on the test split (`generate` makes a data set of one split alone)",
                scenario.name
            )));
        }
    }
    let steps = if scenario.folding.count > 0 { 4 } else { 3 };
    progress.note(&format!(
        "[1/{steps}] generating {} into {}",
        scenario.name,
        data.display()
    ));
    let generation = generation::generate(scenario, data, None, progress)?;
    let (train, test) = (split_dir(data, Split::Train), split_dir(data, Split::Test));
    progress.note(&format!("[2/{steps}] training on {}", train.display()));
    let trained = training::train(
        &training::load_training_split(&train, progress)?,
        scenario.training.background,
    )?;
    let model = ModelFile::from_model(&trained.model)?;
    progress.note(&format!("[3/{steps}] evaluating on {}", test.display()));
    let evaluation = evaluation::evaluate(&test, &model, progress)?;
    let mut files = trained_files(&trained, &model);
    files.push(NamedFile {
        path: "training.json".to_string(),
        bytes: files::json_bytes(&trained.summary)?,
    });
    files.push(NamedFile {
        path: "generation.json".to_string(),
        bytes: files::json_bytes(&generation)?,
    });
    let folded = if scenario.folding.count > 0 {
        progress.note(&format!(
            "[4/4] folding {} {} garments per category",
            scenario.folding.count, scenario.folding.split
        ));
        Some(fold_set::fold_split(
            scenario,
            &split_dir(data, scenario.folding.split),
            &FoldingSet::Scenario,
            &model,
            out,
            None,
            progress,
        )?)
    } else {
        None
    };
    let (report, artifacts) = artifacts(evaluation, folded, files);
    report::write_folder(out, &report, &artifacts)?;
    Ok(report)
}
