//! `foldbench`: the command line over the `sim` and `recognizer` crates.

mod coco;
mod dataset;
mod demo;
mod evaluate;
mod files;
mod fold_cmd;
mod fold_recording;
mod generate;
mod overlay;
mod plot;
mod recognize_cmd;
mod regress;
mod report;
mod run_cmd;
mod train_cmd;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Perceive and fold spread garments: "Polygonal Models for Clothing" (Stria, Průša, Hlaváč 2014)
/// in a simulation-backed evaluation harness.
#[derive(Debug, Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// The whole job: generate the scenario's data set (resuming), train, evaluate, fold, report.
    Run(run_cmd::JobArgs),
    /// Fold the test split's folding set from recognised (and true) landmarks in simulation:
    /// scores, rerun recordings, filmstrips, the report.
    Fold(fold_cmd::Args),
    /// Exit 1 when a report's accuracy is worse than the committed baseline.
    Regress(regress::Args),
    /// Generate a simulated data set from a scenario: images, masks, annotations, COCO files.
    Generate(generate::Args),
    /// Join the COCO files of a data set generated in shards.
    Merge(generate::MergeArgs),
    /// Learn the recognizer's model from a generated training split.
    Train(train_cmd::Args),
    /// Recognise every image of a generated test split and write the report.
    Evaluate(evaluate::Args),
    /// Recognise the garment in one bird's-eye image and print its landmarks as JSON.
    Recognize(recognize_cmd::Args),
    /// Draw a flat garment on the table: image, ground-truth mask and annotation.
    Draw(demo::DrawArgs),
    /// Draw garments of each category, recognise them (category given, and `auto`), report
    /// the landmark errors and the classification.
    Demo {
        /// Folder for the images, overlays and `demo.json`.
        #[arg(long, default_value = "demo")]
        out: PathBuf,
        /// Seed of the first scene.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Scenes per category.
        #[arg(long, default_value_t = 5)]
        count: u64,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(args) => run_cmd::run(&args),
        Command::Fold(args) => fold_cmd::run(&args),
        Command::Regress(args) => match regress::run(&args) {
            Ok(true) => Ok(()),
            Ok(false) => return ExitCode::FAILURE,
            Err(e) => Err(e),
        },
        Command::Generate(args) => generate::run(&args),
        Command::Merge(args) => generate::merge(&args),
        Command::Train(args) => train_cmd::run(&args),
        Command::Evaluate(args) => evaluate::run(&args),
        Command::Recognize(args) => recognize_cmd::run(&args),
        Command::Draw(args) => demo::draw(&args),
        Command::Demo { out, seed, count } => demo::demo(&out, seed, count),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
