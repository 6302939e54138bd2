//! `foldbench generate [SCENARIO.toml] --out DIR [--shard I/N]` (`harness::generation`), or
//! `--preview DIR`: one sample per category and a contact sheet.

use std::path::PathBuf;

use anyhow::Result;
use harness::generation::{Shard, generate, preview};
use harness::scenario_file::load_scenario;

use crate::args::ThreadArgs;
use crate::progress_bars::ProgressBars;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (TOML); the embedded `scenarios/paper.toml` when omitted.
    pub scenario: Option<PathBuf>,
    /// Output folder of the data set.
    #[arg(long, required_unless_present = "preview")]
    pub out: Option<PathBuf>,
    /// Generate only part I of N (0-based), for array jobs; `merge` joins the parts.
    #[arg(long)]
    pub shard: Option<Shard>,
    #[command(flatten)]
    pub threads: ThreadArgs,
    /// Write one sample per category and a contact sheet to this folder instead.
    #[arg(long, conflicts_with_all = ["out", "shard"])]
    pub preview: Option<PathBuf>,
}

pub fn run(args: &Args) -> Result<()> {
    let scenario = load_scenario(args.scenario.as_deref())?;
    let pool = args.threads.pool()?;
    if let Some(dir) = &args.preview {
        let n = pool.install(|| preview(&scenario, dir))?;
        eprintln!(
            "wrote {n} samples and contact_sheet.png to {}",
            dir.display()
        );
        return Ok(());
    }
    let Some(out) = args.out.as_deref() else {
        anyhow::bail!("--out is required without --preview");
    };
    let summary =
        pool.install(|| generate(&scenario, out, args.shard, &ProgressBars::default()))?;
    let text = serde_json::to_string_pretty(&summary)?;
    #[allow(clippy::print_stdout)]
    {
        println!("{text}");
    }
    Ok(())
}
