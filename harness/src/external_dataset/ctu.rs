//! The CTU spread-garment format (the CTU Color and Depth Image Dataset of Spread Garments,
//! Wagner, Krejčová, Smutný 2013; the paper's ref. [14]): one YAML file per image with
//! `path_c` (the colour image, relative to the YAML file), `type` (`towel`, `pants`, `tshirt`,
//! `polo`, `shirt`, …), `shape` (`flat`, `wrinkled`, `folded`), `node_names` (each a name or a
//! one-name list, in the data set's spellings: `right-sleave-inner`, `rigth-leg-outer`) and
//! `poly_c` (the landmark polygon, `[x, y]` pixels in `node_names` order). Other fields
//! (`path_d`, `facing`, `moves`) are ignored. There is no mask: segmentation is scored against
//! the filled landmark polygon.
//!
//! Cost: O(file size) per annotation.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::keypoint_map::{CategoryLookup, KeypointMap};
use super::{Collected, image_path, scale};
use crate::error::{Error, Result};
use crate::files;
use crate::sample_set::{AnnotatedImage, SetOptions, TruthRegion, is_spread};

#[derive(Debug, Deserialize)]
struct CtuFile {
    path_c: String,
    #[serde(rename = "type")]
    kind: String,
    shape: Option<String>,
    node_names: Vec<NodeName>,
    poly_c: Vec<[f64; 2]>,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum NodeName {
    Name(String),
    Listed([String; 1]),
}

impl NodeName {
    fn as_str(&self) -> &str {
        match self {
            NodeName::Name(s) | NodeName::Listed([s]) => s,
        }
    }
}

/// The annotation files at `path`: the file itself, or the folder's `.yaml`/`.yml` files by
/// name.
fn annotation_files(path: &Path) -> Result<Vec<PathBuf>> {
    if path.is_file() {
        return Ok(vec![path.to_path_buf()]);
    }
    let entries = std::fs::read_dir(path).map_err(Error::io("listing", path))?;
    let mut found = Vec::new();
    for entry in entries {
        let p = entry.map_err(Error::io("listing", path))?.path();
        if p.extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("yaml") || e.eq_ignore_ascii_case("yml"))
        {
            found.push(p);
        }
    }
    found.sort();
    Ok(found)
}

/// Reads and validates every CTU annotation at `path`.
pub(super) fn read(path: &Path, map: &KeypointMap, options: &SetOptions) -> Result<Collected> {
    let mut collected = Collected::default();
    for file in annotation_files(path)? {
        read_one(&file, map, options, &mut collected)?;
    }
    Ok(collected)
}

fn read_one(
    file: &Path,
    map: &KeypointMap,
    options: &SetOptions,
    collected: &mut Collected,
) -> Result<()> {
    let text = files::read_text(file)?;
    let ctu: CtuFile = serde_yaml_ng::from_str(&text).map_err(|e| Error::Parse {
        path: file.to_path_buf(),
        what: "a CTU garment annotation (YAML)",
        message: e.to_string().replace('\n', " "),
    })?;
    let entry = format!("the {} annotation", ctu.kind);
    let error = |field: &str, problem: String| Error::Entry {
        file: file.to_path_buf(),
        entry: entry.clone(),
        field: field.to_string(),
        problem,
    };
    let category_map = match map.category(&ctu.kind) {
        CategoryLookup::Mapped(m) => m,
        CategoryLookup::Skipped => {
            collected.skipped.push(format!(
                "{}: type `{}` is skipped by the mapping",
                file.display(),
                ctu.kind
            ));
            return Ok(());
        }
        CategoryLookup::Unmapped => {
            return Err(error(
                "type",
                format!(
                    "is `{}`, which the mapping `{}` does not map (it maps {}; list it in the mapping's `skip` to leave its images out)",
                    ctu.kind,
                    map.name,
                    map.known_categories().join(", ")
                ),
            ));
        }
    };
    if ctu.poly_c.len() != ctu.node_names.len() {
        return Err(error(
            "poly_c",
            format!(
                "has {} points, `node_names` {} names",
                ctu.poly_c.len(),
                ctu.node_names.len()
            ),
        ));
    }
    if let Some(p) = ctu.poly_c.iter().find(|p| !(p[0].is_finite() && p[1].is_finite())) {
        return Err(error("poly_c", format!("has a point {p:?} that is not finite")));
    }
    let mapped = category_map
        .map(
            ctu.node_names
                .iter()
                .zip(&ctu.poly_c)
                .map(|(n, p)| (n.as_str(), Some(*p))),
        )
        .map_err(|e| error("node_names", format!("(type `{}`) {e}", ctu.kind)))?;
    collected.count_unmapped(mapped.unmapped);
    let folder = files::folder_of(file);
    let image = image_path(folder, &ctu.path_c, file, &entry, "path_c")?;
    collected.images.push(AnnotatedImage {
        index: collected.images.len(),
        name: Some(
            file.file_name()
                .map_or_else(|| ctu.path_c.clone(), |n| n.to_string_lossy().into_owned()),
        ),
        image,
        category: category_map.category,
        landmarks_px: mapped.landmarks_px,
        region: TruthRegion::LandmarkPolygon,
        not_spread: ctu.shape.filter(|s| !is_spread(s)),
        scale: scale(options),
    });
    Ok(())
}
