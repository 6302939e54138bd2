//! A generated split on disk (`DIR/{train,test}`): where a sample's files are, and reading them
//! back with the path named in every error.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use sim::sample::Annotation;

use crate::coco;

/// The files of sample `index` in the split folder `split_dir`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SamplePaths {
    pub image: PathBuf,
    pub mask: PathBuf,
    pub annotation: PathBuf,
}

impl SamplePaths {
    pub fn new(split_dir: &Path, index: usize) -> Self {
        Self {
            image: split_dir
                .join("images")
                .join(coco::sample_file(index, "png")),
            mask: split_dir
                .join("masks")
                .join(coco::sample_file(index, "png")),
            annotation: split_dir
                .join("annotations")
                .join(coco::sample_file(index, "json")),
        }
    }
}

/// A sample found on disk: its index, files and annotation.
#[derive(Debug, Clone)]
pub struct StoredSample {
    pub index: usize,
    pub paths: SamplePaths,
    pub annotation: Annotation,
}

/// Reads a sample's annotation.
pub fn read_annotation(path: &Path) -> Result<Annotation> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text)
        .with_context(|| format!("{} is not a sample annotation", path.display()))
}

/// Every finished sample of a split folder, by index.
pub fn list_samples(split_dir: &Path) -> Result<Vec<StoredSample>> {
    let dir = split_dir.join("annotations");
    let entries = std::fs::read_dir(&dir).with_context(|| {
        format!(
            "{} has no annotations/ folder: is it a split of a generated data set (DIR/train or DIR/test)?",
            split_dir.display()
        )
    })?;
    let mut samples = Vec::new();
    for entry in entries {
        let path = entry
            .with_context(|| format!("listing {}", dir.display()))?
            .path();
        let Some(index) = path
            .file_stem()
            .and_then(|s| s.to_str())
            .filter(|_| path.extension().is_some_and(|e| e == "json"))
            .and_then(|s| s.parse::<usize>().ok())
        else {
            continue;
        };
        let paths = SamplePaths::new(split_dir, index);
        samples.push(StoredSample {
            index,
            annotation: read_annotation(&paths.annotation)?,
            paths,
        });
    }
    if samples.is_empty() {
        bail!("{} holds no samples", dir.display());
    }
    samples.sort_by_key(|s| s.index);
    Ok(samples)
}

/// Reads a ground-truth mask: `true` on the garment, row-major.
pub fn read_mask(path: &Path) -> Result<(Vec<bool>, u32, u32)> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    let mask = image::load_from_memory(&bytes)
        .with_context(|| format!("{} is not a readable mask image", path.display()))?
        .to_luma8();
    let (w, h) = mask.dimensions();
    Ok((mask.pixels().map(|p| p[0] > 127).collect(), w, h))
}
