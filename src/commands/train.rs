//! `foldbench train DATA/train --out MODEL.json`: learns the model from a generated training
//! split (`harness::training`), writes it with `angles.svg` beside it, and prints what it learned
//! as JSON.

use std::path::PathBuf;

use anyhow::Result;
use harness::files;
use harness::model_file::ModelFile;
use harness::training::{load_training_split, train};

use crate::args::ThreadArgs;
use crate::progress_bars::ProgressBars;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The training split folder of a generated data set (`DIR/train`).
    pub data: PathBuf,
    /// Where to write the model (JSON).
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub threads: ThreadArgs,
}

pub fn run(args: &Args) -> Result<()> {
    let pool = args.threads.pool()?;
    let trained =
        pool.install(|| train(&load_training_split(&args.data, &ProgressBars::default())?))?;
    let model = ModelFile::from_model(&trained.model)?;
    let folder = files::folder_of(&args.out);
    for file in harness::job::trained_files(&trained, &model) {
        let path = if file.path == "model.json" {
            args.out.clone()
        } else {
            folder.join(&file.path)
        };
        files::write_atomic(&path, &file.bytes)?;
    }
    let text = serde_json::to_string_pretty(&trained.summary)?;
    #[allow(clippy::print_stdout)]
    {
        println!("{text}");
    }
    Ok(())
}
