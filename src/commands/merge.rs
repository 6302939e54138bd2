//! `foldbench merge DIR`: joins the COCO files of a data set generated in shards
//! (`harness::generation::merge`).

use std::path::PathBuf;

use anyhow::Result;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The data set folder whose splits hold `coco.shard-I-of-N.json` files.
    pub dir: PathBuf,
}

pub fn run(args: &Args) -> Result<()> {
    for merged in harness::generation::merge(&args.dir)? {
        eprintln!(
            "{}: merged {} shards, {} images",
            merged.split, merged.shards, merged.images
        );
    }
    Ok(())
}
