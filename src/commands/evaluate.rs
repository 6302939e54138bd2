//! `foldbench evaluate DATA/test --model MODEL.json --out reports/NAME`
//! (`harness::job::evaluate`).

use std::path::PathBuf;

use anyhow::Result;
use harness::model_file::ModelFile;

use crate::args::ThreadArgs;
use crate::progress_bars::{ProgressBars, print_summary};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The test split folder of a generated data set (`DIR/test`).
    pub data: PathBuf,
    /// The model to evaluate (from `foldbench train`).
    #[arg(long)]
    pub model: PathBuf,
    /// The report folder (replaced whole).
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub threads: ThreadArgs,
}

pub fn run(args: &Args) -> Result<()> {
    let pool = args.threads.pool()?;
    let model = ModelFile::read(&args.model)?;
    let report = pool.install(|| {
        harness::job::evaluate(&args.data, &model, &args.out, &ProgressBars::default())
    })?;
    print_summary(&report);
    Ok(())
}
