//! `foldbench-fuzz`: runs the fuzz targets for a number of cases or seconds and prints one line
//! per target, then `N cases, P panics, H hangs over T s`; exits 1 when any case panicked, hung
//! or passed the memory limit, with its input saved under `fuzz/regressions/<target>/`.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use clap::Parser;
use foldbench_fuzz::runner::{self, Config, OnHang};
use foldbench_fuzz::targets::{TARGETS, Target};

#[derive(Debug, Parser)]
#[command(about = "Fuzz foldbench's input readers and the recognizer on stable Rust")]
struct Args {
    /// A target name, or `all`.
    #[arg(long, default_value = "all")]
    target: String,
    /// Wall time across all the targets, seconds (shared out evenly).
    #[arg(long)]
    secs: Option<f64>,
    /// Cases per target (its seeds included).
    #[arg(long)]
    cases: Option<u64>,
    /// The seed of every random choice.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// A case running longer than this hangs, seconds.
    #[arg(long, default_value_t = 10.0)]
    hang_secs: f64,
    /// Resident memory past which the running case fails, MB.
    #[arg(long, default_value_t = 2048)]
    max_rss_mb: u64,
    /// Where failing inputs are written.
    #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/regressions"))]
    regressions: PathBuf,
}

#[allow(clippy::print_stdout)]
fn main() -> ExitCode {
    let args = Args::parse();
    let targets: Vec<&'static Target> = match args.target.as_str() {
        "all" => TARGETS.iter().collect(),
        name => match foldbench_fuzz::targets::find(name) {
            Some(t) => vec![t],
            None => {
                let names: Vec<&str> = TARGETS.iter().map(|t| t.name).collect();
                eprintln!(
                    "error: no fuzz target {name:?}; the targets: {}, all",
                    names.join(", ")
                );
                return ExitCode::from(2);
            }
        },
    };
    if args.secs.is_none() && args.cases.is_none() {
        eprintln!("error: give --secs, --cases or both");
        return ExitCode::from(2);
    }
    let config = Config {
        seed: args.seed,
        cases_per_target: args.cases,
        budget: args.secs.map(Duration::from_secs_f64),
        hang_after: Duration::from_secs_f64(args.hang_secs),
        max_rss_bytes: Some(args.max_rss_mb * 1_000_000),
        regressions: args.regressions,
        on_hang: OnHang::Exit,
    };
    let summary = runner::run(&targets, &config, &mut |report| {
        println!("{}", report.line());
        for saved in &report.saved {
            println!(
                "  {}: {}",
                saved.path.display(),
                saved.failure.replace('\n', " ")
            );
        }
    });
    println!("{}", summary.line());
    if summary.clean() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
