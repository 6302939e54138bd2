//! `foldbench evaluate PATH [--format foldbench|coco|ctu|labels] [--keypoints MAP.toml] [--model M]
//! [--cm-per-px X] [--out reports/NAME]`: recognises every image of a generated test split or
//! an external data set and writes the report (`harness::job::evaluate`).

use std::path::{Path, PathBuf};

use anyhow::Result;
use harness::model_file::ModelFile;
use harness::sample_set;

use crate::args::{SetArgs, ThreadArgs};
use crate::progress_bars::{ProgressBars, print_summary};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The data set: a generated test split (`DIR/test`), a COCO keypoints file (or a folder
    /// with `coco.json`), a CTU annotation file or folder of them, or a category labels file
    /// (`labels.json`, or a folder with one).
    pub data: PathBuf,
    /// The model to evaluate (from `foldbench train`); the embedded default otherwise.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Centimetres per pixel of an external data set's images (the CTU data: 0.09): errors are
    /// then reported in cm besides pixels.
    #[arg(long, value_name = "X")]
    pub cm_per_px: Option<f64>,
    /// The report folder (replaced whole); default `reports/<data set name>`.
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub set: SetArgs,
    #[command(flatten)]
    pub threads: ThreadArgs,
}

pub fn run(args: &Args) -> Result<()> {
    let pool = args.threads.pool()?;
    let model = ModelFile::read_or_embedded(args.model.as_deref())?;
    let set = sample_set::open(&args.data, &args.set.options(args.cm_per_px))?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("reports").join(set.name.replace('/', "-")));
    let report =
        pool.install(|| harness::job::evaluate(&set, &model, &out, &ProgressBars::default()))?;
    print_summary(&report);
    Ok(())
}
