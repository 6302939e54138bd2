//! `foldbench draw --category C [--seed S] --out IMAGE.png`: one flat garment with its exact
//! mask, annotation and empty table (`harness::demo::draw`).

use std::path::PathBuf;

use anyhow::Result;
use garment::Category;
use harness::files;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// towel, pants, short-sleeved or long-sleeved.
    #[arg(long)]
    category: String,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The image (PNG).
    #[arg(long)]
    out: PathBuf,
    /// The ground-truth mask (PNG, 255 on the garment).
    #[arg(long)]
    mask: Option<PathBuf>,
    /// The annotation (JSON): landmarks in pixels and table centimetres, camera, seed.
    #[arg(long)]
    annotation: Option<PathBuf>,
    /// The same table without the garment (PNG), to learn the background from.
    #[arg(long)]
    empty_table: Option<PathBuf>,
}

pub fn run(args: &Args) -> Result<()> {
    let category: Category = args.category.parse()?;
    let drawn = harness::demo::draw(category, args.seed);
    files::write_png(&args.out, &drawn.image)?;
    if let Some(path) = &args.mask {
        files::write_atomic(path, &files::gray_png_bytes(&drawn.mask)?)?;
    }
    if let Some(path) = &args.annotation {
        files::write_json(path, &drawn.annotation)?;
    }
    if let Some(path) = &args.empty_table {
        files::write_png(path, &drawn.empty_table)?;
    }
    Ok(())
}
