//! A generated data set on disk: `DIR/{train,test}/{images,masks,annotations}/NNNNN.{png,png,json}`
//! and `DIR/{train,test}/coco.json`; where a sample's files are, and reading them back with the
//! path named in every error.

use std::path::{Path, PathBuf};

use sim::sample::Annotation;
use sim::scenario::Split;

use crate::coco;
use crate::error::{Error, Result};
use crate::files;

/// A split's folder in the data set folder `data`.
pub fn split_dir(data: &Path, split: Split) -> PathBuf {
    data.join(split.name())
}

/// The files of sample `index` in the split folder `split_dir`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SamplePaths {
    pub image: PathBuf,
    pub mask: PathBuf,
    pub annotation: PathBuf,
}

impl SamplePaths {
    pub fn new(split_dir: &Path, index: usize) -> Self {
        let file = |folder: &str, extension: &str| {
            split_dir
                .join(folder)
                .join(coco::sample_file(index, extension))
        };
        Self {
            image: file("images", "png"),
            mask: file("masks", "png"),
            annotation: file("annotations", "json"),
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

/// A ground-truth mask: `true` on the garment, row-major.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Mask {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<bool>,
}

/// Reads a sample's annotation.
pub fn read_annotation(path: &Path) -> Result<Annotation> {
    files::read_json(path, "a sample annotation")
}

/// The sample index an annotation file's name gives (`NNNNN.json`); `None` for other files.
pub fn annotation_index(path: &Path) -> Option<usize> {
    path.file_stem()
        .and_then(|s| s.to_str())
        .filter(|_| path.extension().is_some_and(|e| e == "json"))
        .and_then(|s| s.parse::<usize>().ok())
}

/// Every finished sample of a split folder, by index.
pub fn list_samples(split_dir: &Path) -> Result<Vec<StoredSample>> {
    let dir = split_dir.join("annotations");
    let entries = std::fs::read_dir(&dir).map_err(|_| {
        Error::Invalid(format!(
            "{} has no annotations/ folder: is it a split of a generated data set (DIR/train or DIR/test)?",
            split_dir.display()
        ))
    })?;
    let mut samples = Vec::new();
    for entry in entries {
        let path = entry.map_err(Error::io("listing", &dir))?.path();
        let Some(index) = annotation_index(&path) else {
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
        return Err(Error::Invalid(format!(
            "{} holds no samples",
            dir.display()
        )));
    }
    samples.sort_by_key(|s| s.index);
    Ok(samples)
}

/// Reads a ground-truth mask (255 on the garment; any value above 127 counts).
pub fn read_mask(path: &Path) -> Result<Mask> {
    let bytes = files::read_bytes(path)?;
    let mask =
        files::decode_image(&bytes, path, "mask image", files::ImageLimits::default())?.to_luma8();
    let (width, height) = mask.dimensions();
    Ok(Mask {
        width,
        height,
        pixels: mask.pixels().map(|p| p[0] > 127).collect(),
    })
}

/// A sample's image and mask, checked to be of one size.
pub fn read_image_and_mask(paths: &SamplePaths) -> Result<(image::RgbImage, Mask)> {
    let image = files::read_rgb(&paths.image)?;
    let mask = read_mask(&paths.mask)?;
    if (mask.width, mask.height) != image.dimensions() {
        return Err(Error::Invalid(format!(
            "{} is {}×{}, its image {}×{}",
            paths.mask.display(),
            mask.width,
            mask.height,
            image.width(),
            image.height()
        )));
    }
    Ok((image, mask))
}
