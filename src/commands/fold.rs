//! `foldbench fold [SCENARIO.toml] [--model MODEL.json]`: evaluation and folding of a generated
//! data set's test split (`harness::job::fold`), each attempt's recording streamed to a running
//! rerun viewer too with `--connect` or `--spawn`.

use std::path::PathBuf;

use anyhow::Result;
use harness::fold_set::{FoldingSet, GarmentId};
use harness::model_file::ModelFile;
use harness::recording::{DEFAULT_VIEWER_URL, LiveViewer};

use crate::args::{Job, JobArgs};
use crate::progress_bars::{ProgressBars, print_summary};

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub job: JobArgs,
    /// The recognizer's model (from `foldbench train`); the embedded default otherwise.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Fold only this garment of the folding split, by its recordings' name (`towel-0003`:
    /// category and index in the split), whatever `[folding] count` says; repeat for more.
    #[arg(long, value_name = "GARMENT")]
    pub only: Vec<GarmentId>,
    /// Stream every attempt's recording, as it is simulated, to the rerun viewer at URL (default:
    /// a viewer started with `rerun` on this machine), besides writing it to `folds/`. The viewer
    /// must be running when the job starts.
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = DEFAULT_VIEWER_URL)]
    pub connect: Option<String>,
    /// Start rerun's viewer (the `rerun` executable on `PATH`) and stream to it as `--connect`
    /// does; a viewer already listening on rerun's default port is used instead.
    #[arg(long, conflicts_with = "connect")]
    pub spawn: bool,
}

pub fn run(args: &Args) -> Result<()> {
    let Job {
        scenario,
        data,
        out,
        pool,
    } = args.job.resolve()?;
    let model = ModelFile::read_or_embedded(args.model.as_deref())?;
    let live = match (&args.connect, args.spawn) {
        (Some(url), _) => Some(LiveViewer::connect(url)?),
        (None, true) => Some(LiveViewer::spawn()?),
        (None, false) => None,
    };
    if let Some(viewer) = &live {
        eprintln!("streaming the recordings to {}", viewer.url());
    }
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
            live.as_ref(),
            &ProgressBars::default(),
        )
    })?;
    print_summary(&report);
    eprintln!("wrote {}", out.join("report.html").display());
    Ok(())
}
