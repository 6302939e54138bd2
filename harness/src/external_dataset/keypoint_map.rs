//! A keypoint mapping file (TOML): how a data set's category and keypoint names map to
//! foldbench's categories and landmarks (`garment`), and the relabelling of the mapped
//! landmarks into foldbench's order.
//!
//! ```toml
//! name = "ctu"
//! # Relabel a mapped polygon that runs counterclockwise on screen mirror-wise (left ↔ right),
//! # for data sets whose left and right are the wearer's.
//! mirror_counterclockwise = true
//! # The data set's categories without a foldbench model: their images are skipped.
//! skip = ["skirt"]
//!
//! [[category]]
//! from = ["tshirt", "polo"]      # the data set's category names
//! to = "short_sleeved"           # foldbench's
//! [category.keypoints]           # the data set's keypoint name = foldbench's landmark
//! "right-shoulder" = "left_shoulder"
//! ```
//!
//! Every landmark of `to` must be the target of at least one keypoint name (several names may
//! map to one landmark, for a data set's spelling variants; an image may then name only one of
//! them). Keypoint names the table does not list (necklines, collars, fold points) are ignored
//! and counted. foldbench lists landmarks clockwise on screen with `left` the image's left in
//! the garment's canonical pose (see `garment`); with `mirror_counterclockwise`, a mapped
//! polygon of negative signed area is relabelled by swapping each `left` landmark with its
//! `right` twin, which reverses its orientation.
//!
//! Cost: O(keypoints) per image.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use garment::Category;
use recognizer::polygon_approximation::Point;
use serde::Deserialize;

use crate::error::{Error, Result};

/// foldbench's own COCO output (`DIR/{train,test}/coco.json`): the names map to themselves.
pub const FOLDBENCH_MAPPING: &str = include_str!("../../mappings/foldbench.toml");
/// The CTU spread-garment data set (Wagner, Krejčová, Smutný 2013).
pub const CTU_MAPPING: &str = include_str!("../../mappings/ctu.toml");

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MappingFile {
    name: String,
    #[serde(default)]
    mirror_counterclockwise: bool,
    #[serde(default)]
    skip: Vec<String>,
    category: Vec<CategoryEntry>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CategoryEntry {
    from: Vec<String>,
    to: String,
    keypoints: BTreeMap<String, String>,
}

/// One data set category's mapping: foldbench's category and the landmark index of each
/// keypoint name.
#[derive(Debug, Clone, PartialEq)]
pub struct CategoryMap {
    pub category: Category,
    keypoints: BTreeMap<String, usize>,
    mirror_counterclockwise: bool,
}

/// What a data set's category name maps to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CategoryLookup<'a> {
    Mapped(&'a CategoryMap),
    /// Listed in `skip`.
    Skipped,
    Unmapped,
}

/// A validated mapping file.
#[derive(Debug, Clone, PartialEq)]
pub struct KeypointMap {
    pub name: String,
    categories: BTreeMap<String, CategoryMap>,
    skip: BTreeSet<String>,
}

/// Why an image's keypoints do not give its landmarks.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MapError {
    #[error("names both `{first}` and `{second}`, which map to `{landmark}`")]
    Duplicate {
        landmark: &'static str,
        first: String,
        second: String,
    },
    #[error("names none of {sources:?}, which map to `{landmark}`")]
    Missing {
        landmark: &'static str,
        sources: Vec<String>,
    },
}

/// An image's landmarks in foldbench's order, and the keypoints the mapping does not list.
#[derive(Debug, Clone, PartialEq)]
pub struct Mapped {
    /// None when a landmark's keypoint is named but not labelled (COCO's v = 0).
    pub landmarks_px: Option<Vec<Point>>,
    /// The names of the labelled keypoints the mapping ignores.
    pub unmapped: Vec<String>,
}

/// Twice the signed area of a polygon in image coordinates: positive when it runs clockwise
/// on screen.
pub fn signed_area2(polygon: &[Point]) -> f64 {
    let n = polygon.len();
    (0..n)
        .map(|i| {
            let (a, b) = (polygon[i], polygon[(i + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum()
}

/// The landmark of `category` that is landmark `i` seen in a mirror: `left` and `right`
/// swapped in its name (the crotch is its own twin).
pub fn mirror_twin(category: Category, i: usize) -> usize {
    let name = category.landmark_names()[i];
    let twin = if name.contains("left") {
        name.replace("left", "right")
    } else {
        name.replace("right", "left")
    };
    category
        .landmark_index(&twin)
        .expect("every left landmark has a right twin")
}

impl KeypointMap {
    /// Parses and validates a mapping file's text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &Path) -> Result<Self> {
        let file: MappingFile = toml::from_str(text).map_err(|e| Error::Parse {
            path: origin.to_path_buf(),
            what: "a keypoint mapping (TOML)",
            message: toml_message(text, &e),
        })?;
        let entry_error = |entry: String, field: &str, problem: String| Error::Entry {
            file: origin.to_path_buf(),
            entry,
            field: field.to_string(),
            problem,
        };
        let mut categories = BTreeMap::new();
        for (k, entry) in file.category.iter().enumerate() {
            let at = format!("category {} (`{}`)", k + 1, entry.to);
            let category: Category = entry.to.parse().map_err(|_| {
                entry_error(
                    at.clone(),
                    "to",
                    format!(
                        "names no foldbench category (one of {})",
                        Category::ALL.map(Category::as_str).join(", ")
                    ),
                )
            })?;
            let mut keypoints = BTreeMap::new();
            for (source, target) in &entry.keypoints {
                let index = category.landmark_index(target).ok_or_else(|| {
                    entry_error(
                        at.clone(),
                        &format!("keypoints.{source}"),
                        format!(
                            "maps to `{target}`, not a {category} landmark (one of {})",
                            category.landmark_names().join(", ")
                        ),
                    )
                })?;
                keypoints.insert(source.clone(), index);
            }
            if let Some(missing) =
                (0..category.landmark_count()).find(|i| !keypoints.values().any(|v| v == i))
            {
                return Err(entry_error(
                    at,
                    "keypoints",
                    format!(
                        "maps no keypoint to `{}`",
                        category.landmark_names()[missing]
                    ),
                ));
            }
            if entry.from.is_empty() {
                return Err(entry_error(at, "from", "is empty".to_string()));
            }
            let map = CategoryMap {
                category,
                keypoints,
                mirror_counterclockwise: file.mirror_counterclockwise,
            };
            for name in &entry.from {
                if categories.insert(name.clone(), map.clone()).is_some()
                    || file.skip.contains(name)
                {
                    return Err(entry_error(
                        at,
                        "from",
                        format!("lists `{name}`, which another entry or `skip` lists too"),
                    ));
                }
            }
        }
        Ok(Self {
            name: file.name,
            categories,
            skip: file.skip.into_iter().collect(),
        })
    }

    /// Reads and validates a mapping file.
    pub fn read(path: &Path) -> Result<Self> {
        Self::parse(&crate::files::read_text(path)?, path)
    }

    /// What the data set's category `name` maps to.
    pub fn category(&self, name: &str) -> CategoryLookup<'_> {
        match self.categories.get(name) {
            Some(map) => CategoryLookup::Mapped(map),
            None if self.skip.contains(name) => CategoryLookup::Skipped,
            None => CategoryLookup::Unmapped,
        }
    }

    /// The data set's category names the mapping knows, for error messages.
    pub fn known_categories(&self) -> Vec<&str> {
        self.categories.keys().map(String::as_str).collect()
    }
}

impl CategoryMap {
    /// The landmarks of an image from its keypoints (name, and position when labelled), in
    /// foldbench's order.
    pub fn map<'a>(
        &self,
        keypoints: impl IntoIterator<Item = (&'a str, Option<Point>)>,
    ) -> Result<Mapped, MapError> {
        let m = self.category.landmark_count();
        let mut seen: Vec<Option<(&str, Option<Point>)>> = vec![None; m];
        let mut unmapped = Vec::new();
        for (name, point) in keypoints {
            match self.keypoints.get(name) {
                Some(&i) => {
                    if let Some((first, _)) = seen[i] {
                        return Err(MapError::Duplicate {
                            landmark: self.category.landmark_names()[i],
                            first: first.to_string(),
                            second: name.to_string(),
                        });
                    }
                    seen[i] = Some((name, point));
                }
                None if point.is_some() => unmapped.push(name.to_string()),
                None => {}
            }
        }
        let mut landmarks = Vec::with_capacity(m);
        for (i, s) in seen.iter().enumerate() {
            match s {
                Some((_, point)) => landmarks.push(*point),
                None => {
                    return Err(MapError::Missing {
                        landmark: self.category.landmark_names()[i],
                        sources: self
                            .keypoints
                            .iter()
                            .filter(|&(_, &v)| v == i)
                            .map(|(k, _)| k.clone())
                            .collect(),
                    });
                }
            }
        }
        let landmarks_px: Option<Vec<Point>> = landmarks.into_iter().collect();
        let landmarks_px = landmarks_px.map(|l| {
            if self.mirror_counterclockwise && signed_area2(&l) < 0.0 {
                (0..m).map(|i| l[mirror_twin(self.category, i)]).collect()
            } else {
                l
            }
        });
        Ok(Mapped {
            landmarks_px,
            unmapped,
        })
    }
}

/// A TOML error on one line: its message and where it is.
fn toml_message(text: &str, e: &toml::de::Error) -> String {
    let message = e.message().replace('\n', " ");
    match e.span() {
        Some(span) => {
            let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
            format!("{message} (line {line})")
        }
        None => message,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<KeypointMap> {
        KeypointMap::parse(text, Path::new("map.toml"))
    }

    #[test]
    fn the_shipped_mappings_are_valid_and_cover_their_data_sets_names() {
        let own = parse(FOLDBENCH_MAPPING).unwrap();
        for c in Category::ALL {
            let CategoryLookup::Mapped(map) = own.category(c.as_str()) else {
                panic!("{c} unmapped");
            };
            assert_eq!(map.category, c);
            // foldbench's names map to themselves, in order.
            let points: Vec<Point> = (0..c.landmark_count()).map(|i| [i as f64, 0.0]).collect();
            let mapped = map
                .map(
                    c.landmark_names()
                        .iter()
                        .zip(&points)
                        .map(|(n, p)| (*n, Some(*p))),
                )
                .unwrap();
            assert_eq!(mapped.landmarks_px, Some(points));
        }
        let ctu = parse(CTU_MAPPING).unwrap();
        for (name, category) in [
            ("towel", Category::Towel),
            ("pants", Category::Pants),
            ("tshirt", Category::ShortSleeved),
            ("polo", Category::ShortSleeved),
            ("shirt", Category::LongSleeved),
            ("sweater", Category::LongSleeved),
        ] {
            assert!(
                matches!(ctu.category(name), CategoryLookup::Mapped(m) if m.category == category),
                "{name}"
            );
        }
        assert_eq!(ctu.category("hat"), CategoryLookup::Unmapped);
    }

    #[test]
    fn ctus_pants_example_maps_clockwise_with_the_wearers_right_on_the_image_left() {
        // The pants of the CTU data set's example cloA00023.yaml, in its node order.
        let nodes = [
            ("left-leg-outer", [788.9, 65.96]),
            ("left-leg-inner", [875.2, 124.3]),
            ("crotch", [497.2, 627.9]),
            ("right-leg-inner", [1132.7, 465.6]),
            ("rigth-leg-outer", [1172.0, 570.9]),
            ("top-right", [344.9, 936.2]),
            ("top-left", [171.1, 668.5]),
        ];
        let ctu = parse(CTU_MAPPING).unwrap();
        let CategoryLookup::Mapped(map) = ctu.category("pants") else {
            panic!()
        };
        let mapped = map.map(nodes.iter().map(|(n, p)| (*n, Some(*p)))).unwrap();
        let l = mapped.landmarks_px.unwrap();
        // foldbench's left waist is CTU's top-right; the polygon runs clockwise.
        assert_eq!(l[0], [344.9, 936.2]);
        assert_eq!(l[4], [497.2, 627.9]);
        assert!(signed_area2(&l) > 0.0);
        // The same garment seen from the back (a mirror image, its nodes in the same order)
        // maps clockwise too, relabelled.
        let mirrored: Vec<(&str, Option<Point>)> = nodes
            .iter()
            .map(|(n, p)| (*n, Some([2000.0 - p[0], p[1]])))
            .collect();
        let l = map.map(mirrored).unwrap().landmarks_px.unwrap();
        assert!(signed_area2(&l) > 0.0);
        assert_eq!(l[0], [2000.0 - 171.1, 668.5]);
    }

    #[test]
    fn unmapped_points_are_counted_unlabelled_ones_leave_no_landmarks_and_gaps_are_errors() {
        let map = parse(
            "name = \"t\"\n[[category]]\nfrom = [\"sq\"]\nto = \"towel\"\n[category.keypoints]\na = \"top_left\"\nb = \"top_right\"\nc = \"bottom_right\"\nd = \"bottom_left\"\nd2 = \"bottom_left\"\n",
        )
        .unwrap();
        let CategoryLookup::Mapped(m) = map.category("sq") else {
            panic!()
        };
        let p = Some([0.0, 0.0]);
        let mapped = m
            .map([
                ("a", p),
                ("fold", p),
                ("b", p),
                ("c", p),
                ("d2", p),
                ("x", None),
            ])
            .unwrap();
        assert_eq!(mapped.unmapped, vec!["fold"]);
        assert!(mapped.landmarks_px.is_some());
        let unlabelled = m.map([("a", p), ("b", None), ("c", p), ("d", p)]).unwrap();
        assert_eq!(unlabelled.landmarks_px, None);
        assert_eq!(
            m.map([("a", p), ("b", p), ("c", p)])
                .unwrap_err()
                .to_string(),
            "names none of [\"d\", \"d2\"], which map to `bottom_left`"
        );
        assert!(matches!(
            m.map([("a", p), ("b", p), ("c", p), ("d", p), ("d2", p)]),
            Err(MapError::Duplicate { .. })
        ));
    }

    #[test]
    fn bad_mapping_files_are_one_line_errors_naming_the_entry_and_field() {
        let e = parse("name = \"t\"\n[[category]]\nfrom = [\"a\"]\nto = \"hat\"\nkeypoints = {}\n")
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "map.toml: category 1 (`hat`): `to` names no foldbench category (one of towel, pants, short_sleeved, long_sleeved)"
        );
        let e = parse("name = \"t\"\n[[category]]\nfrom = [\"a\"]\nto = \"towel\"\n[category.keypoints]\na = \"top_left\"\nb = \"collar\"\n")
            .unwrap_err();
        assert!(
            e.to_string()
                .contains("`keypoints.b` maps to `collar`, not a towel landmark"),
            "{e}"
        );
        let e = parse("name = \"t\"\n[[category]]\nfrom = [\"a\"]\nto = \"towel\"\n[category.keypoints]\na = \"top_left\"\n")
            .unwrap_err();
        assert!(
            e.to_string()
                .contains("`keypoints` maps no keypoint to `top_right`"),
            "{e}"
        );
        let e = parse("name = \"t\"\n[[category]]\nfrom = 3\n").unwrap_err();
        let text = e.to_string();
        assert!(
            text.starts_with("map.toml is not a keypoint mapping (TOML): "),
            "{text}"
        );
        assert!(text.contains("(line 3)") && !text.contains('\n'), "{text}");
    }
}
