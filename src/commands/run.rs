//! `foldbench run [SCENARIO.toml]`: the whole job (`harness::job::run`).

use anyhow::Result;

use crate::args::{Job, JobArgs};
use crate::progress_bars::{ProgressBars, print_summary};

pub type Args = JobArgs;

pub fn run(args: &Args) -> Result<()> {
    let Job {
        scenario,
        data,
        out,
        pool,
    } = args.resolve()?;
    let report =
        pool.install(|| harness::job::run(&scenario, &data, &out, &ProgressBars::default()))?;
    print_summary(&report);
    eprintln!("wrote {}", out.join("report.html").display());
    Ok(())
}
