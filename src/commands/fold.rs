//! `foldbench fold [SCENARIO.toml] --model MODEL.json`: evaluation and folding of a generated
//! data set's test split (`harness::job::fold`).

use std::path::PathBuf;

use anyhow::Result;
use harness::fold_set::{FoldingSet, GarmentId};
use harness::model_file::ModelFile;

use crate::args::{Job, JobArgs};
use crate::progress_bars::{ProgressBars, print_summary};

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub job: JobArgs,
    /// The recognizer's model (from `train`).
    #[arg(long)]
    pub model: PathBuf,
    /// Fold only this garment of the folding split, by its recordings' name (`towel-0003`:
    /// category and index in the split), whatever `[folding] count` says; repeat for more.
    #[arg(long, value_name = "GARMENT")]
    pub only: Vec<GarmentId>,
}

pub fn run(args: &Args) -> Result<()> {
    let Job {
        scenario,
        data,
        out,
        pool,
    } = args.job.resolve()?;
    let model = ModelFile::read(&args.model)?;
    let set = if args.only.is_empty() {
        FoldingSet::Scenario
    } else {
        FoldingSet::Only(args.only.clone())
    };
    let report = pool.install(|| {
        harness::job::fold(
            &scenario,
            &data,
            &set,
            &model,
            &out,
            &ProgressBars::default(),
        )
    })?;
    print_summary(&report);
    eprintln!("wrote {}", out.join("report.html").display());
    Ok(())
}
