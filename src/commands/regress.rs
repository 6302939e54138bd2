//! `foldbench regress REPORT.json --baseline BASELINE.json [--update-baseline]`: the accuracy of
//! a report against a committed baseline (`harness::regress`).

use std::path::PathBuf;

use anyhow::Result;
use harness::regress::{compare, read_baseline, read_report, update_baseline};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The report to check (`reports/NAME/report.json`).
    pub report: PathBuf,
    /// The committed baseline (`reports/baseline/NAME.json`).
    #[arg(long)]
    pub baseline: PathBuf,
    /// Write the report's values into the baseline instead of checking.
    #[arg(long)]
    pub update_baseline: bool,
}

/// Whether the report passed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    Passed,
    Regressed,
}

pub fn run(args: &Args) -> Result<Outcome> {
    let report = read_report(&args.report)?;
    if args.update_baseline {
        let baseline = update_baseline(&report, &args.baseline)?;
        eprintln!(
            "wrote {} ({} metrics)",
            args.baseline.display(),
            baseline.metrics.len()
        );
        return Ok(Outcome::Passed);
    }
    let comparison = compare(&report, &read_baseline(&args.baseline)?);
    #[allow(clippy::print_stdout)]
    {
        print!("{}", comparison.table);
    }
    if comparison.regressed {
        eprintln!(
            "error: accuracy regressed against {}",
            args.baseline.display()
        );
        return Ok(Outcome::Regressed);
    }
    Ok(Outcome::Passed)
}
