//! The report: its data model ([`model`], `report.json`) and the report folder written from it.
//!
//! A report folder holds `report.json`, `report.md`, a self-contained `report.html` (pictures
//! embedded), `plots/*.svg` (vector charts, [`crate::charts`]), `gallery/*.png` and whatever the
//! job adds ([`Artifacts`]: filmstrips, fold recordings, the model and the training and
//! generation summaries). Every writer here is a function of the [`Report`] and the
//! [`Artifacts`]: none runs the recognizer or the simulator or reads the data set.
//!
//! The folder is written whole into a staging folder beside it and then swapped in, so a re-run
//! replaces the old report and an interrupted one leaves it untouched.

pub mod document;
pub mod model;
mod plots;

use std::path::{Path, PathBuf};

use garment::Category;
use image::RgbImage;

pub use model::Report;

use crate::error::{Error, Result};
use crate::files;
use crate::overlay::{self, RecognitionOverlay};

/// Images per category in the gallery.
pub const GALLERY_SIZE: usize = 5;

/// One image of the gallery (the worst of its category): the image the recognizer saw and what
/// it found there (none when segmentation or the fit failed).
#[derive(Debug, Clone)]
pub struct GalleryImage {
    pub category: Category,
    /// 1 for the worst.
    pub rank: usize,
    /// The test sample's index (its result in `report.samples`).
    pub index: usize,
    pub image: RgbImage,
    pub overlay: Option<RecognitionOverlay>,
}

/// The camera's view of one category's first recognised fold attempt, before every fold and at
/// the end.
#[derive(Debug, Clone)]
pub struct Filmstrip {
    pub category: Category,
    pub image: RgbImage,
}

/// A file for the report folder, by its path in the folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NamedFile {
    pub path: String,
    pub bytes: Vec<u8>,
}

/// What a report folder shows besides the report: made by evaluation and folding, written by
/// [`write_folder`].
#[derive(Debug, Default)]
pub struct Artifacts {
    pub gallery: Vec<GalleryImage>,
    pub filmstrips: Vec<Filmstrip>,
    /// Files written as they are (the model, summaries, the angles chart).
    pub files: Vec<NamedFile>,
    /// A folder of fold recordings on the report's file system, moved in as `folds/`.
    pub recordings: Option<tempfile::TempDir>,
}

/// Writes the report folder `out` (replacing it) from the report and its artifacts.
pub fn write_folder(out: &Path, report: &Report, artifacts: &Artifacts) -> Result<()> {
    let name = out.file_name().and_then(|n| n.to_str()).ok_or_else(|| {
        Error::Invalid(format!("{} does not name a report folder", out.display()))
    })?;
    let parent = files::folder_of(out);
    files::create_folder(parent)?;
    let staging = tempfile::Builder::new()
        .prefix(&format!(".{name}.staging-"))
        .tempdir_in(parent)
        .map_err(Error::io("creating a staging folder in", parent))?;
    let dir = staging.path();
    files::write_json(&dir.join("report.json"), report)?;
    let mut pictures = Vec::new();
    for chart in plots::charts(report) {
        files::write_atomic(&dir.join(&chart.path), &chart.bytes)?;
        pictures.push(chart);
    }
    let gallery = gallery_pictures(report, &artifacts.gallery)?;
    let filmstrips = artifacts
        .filmstrips
        .iter()
        .map(|f| {
            Ok(NamedFile {
                path: format!("filmstrips/{}.png", f.category),
                bytes: files::rgb_png_bytes(&f.image)?,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    for file in gallery.iter().chain(&filmstrips).chain(&artifacts.files) {
        files::write_atomic(&dir.join(&file.path), &file.bytes)?;
    }
    if let Some(recordings) = &artifacts.recordings {
        let from = recordings.path();
        std::fs::rename(from, dir.join("folds")).map_err(Error::io(
            "moving the recordings into the report from",
            from,
        ))?;
    }
    let content = document::blocks(report, &pictures, &gallery, &filmstrips);
    files::write_atomic(
        &dir.join("report.md"),
        document::markdown(&content).as_bytes(),
    )?;
    files::write_atomic(
        &dir.join("report.html"),
        document::html(&content).as_bytes(),
    )?;
    swap_in(staging.keep(), out)
}

/// Moves the finished folder to `out`, the old one (if any) out of the way first.
fn swap_in(finished: PathBuf, out: &Path) -> Result<()> {
    if out.exists() {
        let old = out.with_file_name(format!(
            ".{}.old-{}",
            out.file_name().and_then(|n| n.to_str()).unwrap_or("report"),
            std::process::id()
        ));
        std::fs::rename(out, &old).map_err(Error::io("moving aside the old report", out))?;
        std::fs::rename(&finished, out).map_err(Error::io("moving the new report to", out))?;
        std::fs::remove_dir_all(&old).map_err(Error::io("removing", &old))?;
    } else {
        std::fs::rename(&finished, out).map_err(Error::io("moving the new report to", out))?;
    }
    Ok(())
}

/// The gallery's pictures: Fig. 2 overlays with the true landmarks in red and a caption, at
/// half size.
fn gallery_pictures(report: &Report, gallery: &[GalleryImage]) -> Result<Vec<NamedFile>> {
    gallery
        .iter()
        .map(|g| {
            let result = report
                .samples
                .iter()
                .find(|s| s.index == g.index)
                .ok_or_else(|| {
                    Error::Invalid(format!(
                        "the gallery's sample {} is not in the report",
                        g.index
                    ))
                })?;
            let mut picture = match &g.overlay {
                Some(o) => overlay::draw(&g.image, o),
                None => g.image.clone(),
            };
            overlay::mark(&mut picture, &result.truth_px, [230, 0, 0]);
            let iou = document::fmt(result.iou, 3);
            let mean_error = match (result.mean_error_cm(), result.mean_error_px()) {
                (Some(cm), _) => Some(format!("{cm:.2} cm")),
                (None, Some(px)) => Some(format!("{px:.1} px")),
                (None, None) => None,
            };
            let caption = match mean_error {
                Some(e) if result.scored() => format!(
                    "{} {}: mean error {e}, IoU {iou}",
                    g.category,
                    result.label()
                ),
                _ => format!(
                    "{} {}: failed ({}), IoU {iou}",
                    g.category,
                    result.label(),
                    result
                        .error
                        .clone()
                        .unwrap_or_else(|| "segmentation".into()),
                ),
            };
            let captioned = overlay::with_caption(&picture, &caption);
            let shrunk = overlay::contact_sheet(&[captioned], 1, 2)
                .ok_or_else(|| Error::Invalid("an empty gallery image".to_string()))?;
            Ok(NamedFile {
                path: format!("gallery/{}_{}.png", g.category, g.rank),
                bytes: files::rgb_png_bytes(&shrunk)?,
            })
        })
        .collect()
}
