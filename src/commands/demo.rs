//! `foldbench demo [--out DIR] [--seed S] [--count N]`: the recognizer on flat drawn garments
//! (`harness::demo::demo`), a line per category.

use std::path::PathBuf;

use anyhow::Result;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Folder for the images, overlays and `demo.json`.
    #[arg(long, default_value = "demo")]
    out: PathBuf,
    /// Seed of the first scene.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Scenes per category.
    #[arg(long, default_value_t = 5)]
    count: u64,
}

pub fn run(args: &Args) -> Result<()> {
    let show = |v: Option<f64>, digits: usize| v.map_or("-".into(), |v| format!("{v:.digits$}"));
    for s in harness::demo::demo(&args.out, args.seed, args.count)? {
        eprintln!(
            "{:<14} {} scenes: auto right {}, every landmark within 3 px {}; landmark error median {} cm, mean {:.3} cm; recognize median {} ms",
            s.category.as_str(),
            s.scenes,
            s.auto_right,
            s.within_3_px,
            show(s.median_error_cm, 3),
            s.mean_error_cm,
            show(s.median_recognize_ms, 1),
        );
    }
    eprintln!("wrote {}", args.out.join("demo.json").display());
    Ok(())
}
