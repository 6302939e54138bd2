//! `foldbench fold [SCENARIO.toml] --model MODEL.json`: evaluation and folding of a generated
//! data set's test split (`harness::job::fold`).

use std::path::PathBuf;

use anyhow::Result;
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
}

pub fn run(args: &Args) -> Result<()> {
    let Job {
        scenario,
        data,
        out,
        pool,
    } = args.job.resolve()?;
    let model = ModelFile::read(&args.model)?;
    let report = pool
        .install(|| harness::job::fold(&scenario, &data, &model, &out, &ProgressBars::default()))?;
    print_summary(&report);
    eprintln!("wrote {}", out.join("report.html").display());
    Ok(())
}
