//! `foldbench train PATH... [--format foldbench|coco|ctu] [--keypoints MAP.toml]
//! [--background learned|auto] --out MODEL.json`: learns the model from one or more data sets
//! (generated training splits, COCO or CTU sets, joined in the order given;
//! `harness::training`), writes it with `angles.svg` beside it, and prints what it learned as
//! JSON.

use std::path::PathBuf;

use anyhow::Result;
use harness::files;
use harness::model_file::ModelFile;
use harness::sample_set;
use harness::training::{TrainedBackground, load_training_set, train};

use crate::args::{SetArgs, ThreadArgs};
use crate::progress_bars::ProgressBars;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The data sets: generated training splits (`DIR/train`), COCO keypoints files, CTU
    /// annotation folders.
    #[arg(required = true, num_args = 1..)]
    pub data: Vec<PathBuf>,
    /// Where to write the model (JSON).
    #[arg(long)]
    pub out: PathBuf,
    /// The model's background: `learned`, the training images' table (the paper's; for photos
    /// of the same table), or `auto`, each image's own border strip (for photos of other tables:
    /// the model learns only the angle distributions and N).
    #[arg(long, value_enum, default_value_t = Background::Learned)]
    pub background: Background,
    #[command(flatten)]
    pub set: SetArgs,
    #[command(flatten)]
    pub threads: ThreadArgs,
}

/// [`TrainedBackground`] on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Background {
    Learned,
    Auto,
}

impl From<Background> for TrainedBackground {
    fn from(b: Background) -> Self {
        match b {
            Background::Learned => Self::Learned,
            Background::Auto => Self::Auto,
        }
    }
}

pub fn run(args: &Args) -> Result<()> {
    let pool = args.threads.pool()?;
    let progress = ProgressBars::default();
    let mut samples = Vec::new();
    for path in &args.data {
        let set = sample_set::open(path, &args.set.options(None))?;
        let loaded = pool.install(|| load_training_set(&set, &progress))?;
        if !loaded.left_out.is_empty() {
            eprintln!(
                "{}: left out {} of {} images (the first: {})",
                path.display(),
                loaded.left_out.len(),
                set.images.len(),
                loaded.left_out[0]
            );
        }
        samples.extend(loaded.samples);
    }
    let trained = pool.install(|| train(&samples, args.background.into()))?;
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
