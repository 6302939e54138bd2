//! `foldbench run [SCENARIO.toml]`: the whole job. Generates the scenario's data set (resuming
//! what exists), learns the model from its training split, evaluates it on the test split, folds
//! the scenario's folding set (`fold`), and writes the report folder with the model, its
//! `angles.png`, the training summary and the generation summary beside the report.

use std::path::PathBuf;

use anyhow::Result;

use crate::generate::{self, folder_or_default, load_scenario, split_dir};
use crate::report::{self, ExtraFile};
use crate::{evaluate, files, fold_cmd, train_cmd};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (TOML); the embedded `scenarios/paper.toml` when omitted.
    pub scenario: Option<PathBuf>,
    /// The report folder (default `reports/<scenario name>`), replaced whole.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The data set folder (default `data/<scenario name>`); finished samples are kept.
    #[arg(long)]
    pub data: Option<PathBuf>,
    /// Worker threads (default: `RAYON_NUM_THREADS`, else the number of cores).
    #[arg(long)]
    pub threads: Option<usize>,
}

pub fn run(args: &Args) -> Result<()> {
    let scenario = load_scenario(args.scenario.as_deref())?;
    let data = folder_or_default(args.data.as_deref(), "data", &scenario);
    let out = folder_or_default(args.out.as_deref(), "reports", &scenario);
    let pool = generate::thread_pool(args.threads)?;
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
        eprintln!(
            "[2/{steps}] training on {}",
            split_dir(&data, sim::scenario::Split::Train).display()
        );
        let trained = train_cmd::train(&split_dir(&data, sim::scenario::Split::Train))?;
        let mut model_text = trained.model.to_json();
        model_text.push('\n');
        eprintln!(
            "[3/{steps}] evaluating on {}",
            split_dir(&data, sim::scenario::Split::Test).display()
        );
        let test = split_dir(&data, sim::scenario::Split::Test);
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
