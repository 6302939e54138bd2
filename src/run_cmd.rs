//! `foldbench run [SCENARIO.toml]`: the whole job. Generates the scenario's data set (resuming
//! what exists), learns the model from its training split, evaluates it on the test split, folds
//! the scenario's folding set (`fold`), and writes the report folder with the model, its
//! `angles.png`, the training summary and the generation summary beside the report.

use std::path::PathBuf;

use anyhow::Result;
use sim::scenario::{Scenario, Split};

use crate::generate::{self, load_scenario, split_dir};
use crate::report::{self, ExtraFile};
use crate::{evaluate, files, fold_cmd, train_cmd};

/// The arguments of a job on a scenario (`run`, `fold`): the scenario, its data set and report
/// folders, and the threads.
#[derive(Debug, clap::Args)]
pub struct JobArgs {
    /// Scenario file (TOML); the embedded `scenarios/paper.toml` when omitted.
    pub scenario: Option<PathBuf>,
    /// The report folder (default `reports/<scenario name>`), replaced whole.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The data set folder (default `data/<scenario name>`); `run` keeps finished samples.
    #[arg(long)]
    pub data: Option<PathBuf>,
    /// Worker threads (default: `RAYON_NUM_THREADS`, else the number of cores).
    #[arg(long)]
    pub threads: Option<usize>,
}

/// A job's arguments resolved: the scenario read and validated, the folders defaulted, the
/// thread pool built.
#[derive(Debug)]
pub struct Job {
    pub scenario: Scenario,
    pub data: PathBuf,
    pub out: PathBuf,
    pub pool: rayon::ThreadPool,
}

impl JobArgs {
    pub fn resolve(&self) -> Result<Job> {
        let scenario = load_scenario(self.scenario.as_deref())?;
        let or_default = |given: &Option<PathBuf>, root: &str| {
            given
                .clone()
                .unwrap_or_else(|| PathBuf::from(root).join(&scenario.name))
        };
        Ok(Job {
            data: or_default(&self.data, "data"),
            out: or_default(&self.out, "reports"),
            pool: generate::thread_pool(self.threads)?,
            scenario,
        })
    }
}

pub fn run(args: &JobArgs) -> Result<()> {
    let Job {
        scenario,
        data,
        out,
        pool,
    } = args.resolve()?;
    pool.install(|| {
        let steps = if scenario.folding.count > 0 { 4 } else { 3 };
        eprintln!(
            "[1/{steps}] generating {} into {}",
            scenario.name,
            data.display()
        );
        let generation = generate::generate(&scenario, &data, None)?;
        if !generation.failures.is_empty() {
            eprintln!(
                "warning: {} samples could not be generated (see {})",
                generation.failures.len(),
                data.join("summary.json").display()
            );
        }
        let (train, test) = (
            split_dir(&data, Split::Train),
            split_dir(&data, Split::Test),
        );
        eprintln!("[2/{steps}] training on {}", train.display());
        let trained = train_cmd::train(&train)?;
        let mut model_text = trained.model.to_json();
        model_text.push('\n');
        eprintln!("[3/{steps}] evaluating on {}", test.display());
        let mut report = evaluate::evaluate(&test, &model_text)?;
        let extra: Vec<ExtraFile> = vec![
            ("model.json".to_string(), model_text.clone().into_bytes()),
            (
                "angles.png".to_string(),
                files::png_bytes(&image::DynamicImage::ImageRgb8(trained.angles_plot.clone()))?,
            ),
            (
                "training.json".to_string(),
                files::json_bytes(&trained.summary)?,
            ),
            (
                "generation.json".to_string(),
                files::json_bytes(&generation)?,
            ),
        ];
        if scenario.folding.count > 0 {
            eprintln!(
                "[4/4] folding {} garments per category",
                scenario.folding.count
            );
            let folded = fold_cmd::fold_test_split(&scenario, &test, &model_text, &out)?;
            fold_cmd::write_report(&out, &mut report, &test, &model_text, folded, extra)?;
        } else {
            report::write(&out, &report, &test, &model_text, &extra, &[])?;
        }
        report::print_summary(&report);
        eprintln!("wrote {}", out.join("report.html").display());
        Ok(())
    })
}
