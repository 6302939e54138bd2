//! The CTU spread-garment format (the CTU Color and Depth Image Dataset of Spread Garments,
//! Wagner, Krejčová, Smutný 2013; the paper's ref. \[14\]): one YAML file per image with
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
    if let Some(p) = ctu
        .poly_c
        .iter()
        .find(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        return Err(error(
            "poly_c",
            format!("has a point {p:?} that is not finite"),
        ));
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

#[cfg(test)]
mod tests {
    use garment::Category;

    use crate::external_dataset::keypoint_map::signed_area2;
    use crate::sample_set::{SetOptions, TruthRegion, open};

    /// The CTU data set's example cloA01158.yaml (a polo, wrinkled), its image replaced.
    const POLO: &str = "path_c: c.png\npath_d: cloD01158.png\nfacing: front\nshape: wrinkled\ntype: polo\nnode_names:\n- [bottom-left]\n- [bottom-right]\n- [right-armpit]\n- [right-sleave-inner]\n- [right-sleave-outer]\n- [right-shoulder]\n- [neckline-right]\n- [collar-rigth]\n- [collar-left]\n- [neckline-left]\n- [left-shoulder]\n- [left-sleave-outer]\n- [left-sleave-inner]\n- [left-armpit]\npoly_c:\n- [800.3, 875.3]\n- [526.3, 636.8]\n- [679.8, 345.0]\n- [678.6, 337.4]\n- [616.4, 183.9]\n- [830.8, 133.2]\n- [948.8, 190.3]\n- [998.2, 173.8]\n- [1116.2, 294.3]\n- [1099.7, 336.2]\n- [1159.4, 459.2]\n- [1210.1, 629.2]\n- [1056.6, 644.4]\n- [1013.5, 595.0]\nmoves: []\n";

    fn folder(files: &[(&str, &str)]) -> tempfile::TempDir {
        let dir = tempfile::tempdir().unwrap();
        image::RgbImage::new(4, 4)
            .save(dir.path().join("c.png"))
            .unwrap();
        for (name, text) in files {
            std::fs::write(dir.path().join(name), text).unwrap();
        }
        dir
    }

    #[test]
    fn ctus_example_reads_clockwise_with_its_necklines_and_collars_counted_and_its_shape_apart() {
        let flat = POLO
            .replace("shape: wrinkled", "shape: flat")
            .replace("type: polo", "type: tshirt");
        let dir = folder(&[("a.yaml", POLO), ("b.yml", &flat), ("notes.txt", "x")]);
        let set = open(dir.path(), &SetOptions::default()).unwrap();
        assert_eq!(set.images.len(), 2);
        let info = set.external.as_ref().unwrap();
        assert_eq!(info.mapping, "ctu");
        for name in [
            "neckline-right",
            "collar-rigth",
            "collar-left",
            "neckline-left",
        ] {
            assert_eq!(info.unmapped_keypoints[name], 2, "{name}");
        }
        let (polo, tshirt) = (&set.images[0], &set.images[1]);
        assert_eq!(polo.not_spread.as_deref(), Some("wrinkled"));
        assert_eq!(tshirt.not_spread, None);
        assert_eq!(polo.category, Category::ShortSleeved);
        assert_eq!(polo.region, TruthRegion::LandmarkPolygon);
        let l = polo.landmarks_px.as_ref().unwrap();
        assert!(signed_area2(l) > 0.0, "foldbench's landmarks run clockwise");
        // foldbench's left shoulder is the wearer's right (CTU `right-shoulder`).
        assert_eq!(l[0], [830.8, 133.2]);
        assert_eq!(polo.name.as_deref(), Some("a.yaml"));
    }

    #[test]
    fn each_bad_input_is_a_one_line_error_naming_the_file_entry_and_field() {
        let error = |text: &str| {
            let dir = folder(&[("a.yaml", text)]);
            let e = open(&dir.path().join("a.yaml"), &SetOptions::default())
                .unwrap_err()
                .to_string();
            assert!(!e.contains('\n') && e.contains("a.yaml"), "{e}");
            e
        };
        let e = error("path_c: [c.png\n");
        assert!(
            e.contains("is not a CTU garment annotation (YAML): "),
            "{e}"
        );
        let e = error(&POLO.replace("type: polo\n", ""));
        assert!(e.contains("missing field `type`"), "{e}");
        let e = error(&POLO.replace("- [1013.5, 595.0]\n", ""));
        assert!(
            e.contains("the polo annotation: `poly_c` has 13 points, `node_names` 14 names"),
            "{e}"
        );
        let e = error(&POLO.replace("type: polo", "type: skirt"));
        assert!(
            e.contains("`type` is `skirt`, which the mapping `ctu` does not map"),
            "{e}"
        );
        let e = error(&POLO.replace("- [left-armpit]", "- [left-elbow]"));
        assert!(
            e.contains("`node_names` (type `polo`) names none of [\"left-armpit\"]"),
            "{e}"
        );
        let e = error(&POLO.replace("path_c: c.png", "path_c: gone.png"));
        assert!(
            e.contains("`path_c` names ") && e.contains("gone.png, which does not exist"),
            "{e}"
        );
    }
}
