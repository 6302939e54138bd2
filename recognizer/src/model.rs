//! The recognizer's model: everything learned or chosen, as one versioned, serialisable value.
//!
//! A [`Model`] holds the background colour model (or none, for `auto`: learned from each input
//! image's border), the segmentation parameters, and per category the number N of approximation
//! vertices and the angle distributions of the model's vertex classes. Files are parsed, then
//! validated into a `Model`; [`Model::default`] is the embedded model that works untrained.

use std::collections::BTreeMap;

use garment::Category;
use serde::{Deserialize, Serialize};

use crate::background_model::BackgroundModel;
use crate::grabcut::GrabCutParams;
use crate::polygon_approximation::MAX_VERTICES;
use crate::polygonal_model::{AngleDistribution, class_names, default_distributions};

/// The model file format version this build reads and writes.
pub const MODEL_VERSION: u32 = 1;

/// Why a model file was rejected.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error("the model file is not valid JSON of a model")]
    Parse(#[from] serde_json::Error),
    #[error("the model file has version {found}; this build reads version {expected}")]
    Version { found: u64, expected: u32 },
    #[error("the model file has no `version` number")]
    NoVersion,
    #[error("invalid model: {field}: {reason}")]
    Invalid { field: String, reason: String },
}

/// The largest segmentation image side a model may ask for (segmentation memory and time grow
/// with the segmentation image's area).
pub const MAX_SEGMENTATION_SIDE_PX: usize = 2048;
/// The largest trimap erosion radius, in segmentation pixels.
pub const MAX_TRIMAP_EROSION_PX: usize = 64;
/// The widest boundary band the full-resolution refinement may re-cut, in segmentation cells.
pub const MAX_REFINEMENT_BAND_CELLS: usize = 16;

/// Segmentation knobs (Sec. 2.2 and 4), with the paper's values by default.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentationParams {
    /// The image is area-averaged to fit this size for segmentation (320×256 in the paper).
    pub width_px: usize,
    pub height_px: usize,
    pub grabcut: GrabCutParams,
    /// Components of the background GMM (K = 3 for the wooden table).
    pub background_components: usize,
    /// Width of the border strip the `auto` background learns from, as a fraction of the
    /// shorter side of the segmentation image.
    pub border_strip_fraction: f64,
    /// A learned table model that does not fit a photo's light is replaced, for that photo, by
    /// one learned from the table the `auto` background finds (beyond the paper, see
    /// [`crate::segmentation`]); `false` uses the learned model whatever the light.
    #[serde(default = "default_true")]
    pub relearn_table_under_other_light: bool,
    /// When the `auto` background finds no garment, cut again without the border strip's pieces
    /// whose colour stands out from the rest (beyond the paper, see [`crate::trimmed_border`]); `false`
    /// keeps the paper's strip.
    #[serde(default = "default_true")]
    pub trim_border_without_garment: bool,
    /// When the `auto` trimap's surely-garment regions look like two garments, cut with the
    /// largest alone and keep the answer if the cut joins them into one (beyond the paper, see
    /// [`crate::segmentation`]); `false` reports two garments at once.
    #[serde(default = "default_true")]
    pub join_split_garment: bool,
    /// When the `auto` cut's garment looks like a whole table seen in a room (large, nearly
    /// convex, away from the border), cut again inside it (beyond the paper, see
    /// [`crate::table_region`]); `false` keeps the first cut.
    #[serde(default = "default_true")]
    pub find_table_region: bool,
    /// When a change of the light explains part of the `auto` cut's surely garment (a lamp's
    /// spot on the table), learn the table from all of that cut's table and cut again with
    /// surely garment only where no light explains the colour; when the strip's trimap looks
    /// like two garments, cut it with that surely garment (beyond the paper, see
    /// [`crate::segmentation`]); `false` keeps the border strip's cut.
    #[serde(default = "default_true")]
    pub recut_under_uneven_light: bool,
    /// Hard foreground is kept only inside a full square of this radius (beyond the paper, see
    /// [`crate::background_model::Trimap::with_eroded_foreground`]); 0 is the paper's trimap.
    pub trimap_erosion_px: usize,
    /// Re-cut a band around the boundary at full resolution (beyond the paper: segmenting at
    /// 320×256 alone quantises the contour to 4 px of a 1280×1024 input).
    pub refine_full_resolution: bool,
    /// Half-width of the refined band, in segmentation cells (thin gaps such as an armpit's
    /// wedge need more than one).
    pub refinement_band_cells: usize,
    /// The garment must cover at least this fraction of the image, else it is "no garment".
    pub min_garment_fraction: f64,
    /// A second component at least this fraction of the largest means two garments.
    pub second_garment_fraction: f64,
}

impl Default for SegmentationParams {
    fn default() -> Self {
        Self {
            width_px: 320,
            height_px: 256,
            grabcut: GrabCutParams::default(),
            background_components: 3,
            border_strip_fraction: 0.04,
            relearn_table_under_other_light: true,
            trim_border_without_garment: true,
            join_split_garment: true,
            find_table_region: true,
            recut_under_uneven_light: true,
            trimap_erosion_px: 2,
            refine_full_resolution: true,
            refinement_band_cells: 3,
            min_garment_fraction: 0.01,
            second_garment_fraction: 0.25,
        }
    }
}

/// One category's part of the model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GarmentParams {
    /// N, the number of approximation vertices (Sec. 2.3).
    pub polygon_vertices: usize,
    /// One distribution per vertex class (see [`crate::polygonal_model::class_names`]).
    pub angles: Vec<AngleDistribution>,
}

/// The recognizer's model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Model {
    pub version: u32,
    /// `None`: learn the background from each image's border strip (`auto`).
    pub background: Option<BackgroundModel>,
    pub segmentation: SegmentationParams,
    /// Approximation vertices closer than this, in pixels of the input, are one corner (see
    /// [`crate::polygon_approximation::merge_close_vertices`]); 0 keeps the paper's polygon.
    pub min_polygon_edge_px: f64,
    /// When `auto` compares the categories' models on one polygon, every vertex's angle
    /// distribution is widened to at least this standard deviation (beyond the paper; see
    /// [`crate::recognition`]); 0 compares the learned distributions as they are.
    #[serde(default = "default_auto_min_angle_std_deg")]
    pub auto_min_angle_std_deg: f64,
    /// `auto` passes over a model whose landmarks no garment of its category could have (beyond the paper;
    /// see [`crate::garment_proportions`]); `false` lets the energies alone choose.
    #[serde(default = "default_true")]
    pub auto_checks_proportions: bool,
    pub garments: BTreeMap<Category, GarmentParams>,
}

/// See [`Model::auto_min_angle_std_deg`]; chosen on `../shared/real-photos/` (development).
pub const DEFAULT_AUTO_MIN_ANGLE_STD_DEG: f64 = 30.0;

fn default_true() -> bool {
    true
}

fn default_auto_min_angle_std_deg() -> f64 {
    DEFAULT_AUTO_MIN_ANGLE_STD_DEG
}

impl Default for Model {
    /// The embedded model: `auto` background, N = 2M + 4, default angle distributions.
    fn default() -> Self {
        Self {
            version: MODEL_VERSION,
            background: None,
            segmentation: SegmentationParams::default(),
            min_polygon_edge_px: 16.0,
            auto_min_angle_std_deg: DEFAULT_AUTO_MIN_ANGLE_STD_DEG,
            auto_checks_proportions: true,
            garments: Category::ALL
                .iter()
                .map(|&c| {
                    let params = GarmentParams {
                        polygon_vertices: 2 * c.landmark_count() + 4,
                        angles: default_distributions(c),
                    };
                    (c, params)
                })
                .collect(),
        }
    }
}

impl Model {
    /// Parses and validates a model file's text.
    pub fn from_json(text: &str) -> Result<Self, ModelError> {
        let value: serde_json::Value = serde_json::from_str(text)?;
        match value.get("version").and_then(serde_json::Value::as_u64) {
            None => return Err(ModelError::NoVersion),
            Some(v) if v != u64::from(MODEL_VERSION) => {
                return Err(ModelError::Version {
                    found: v,
                    expected: MODEL_VERSION,
                });
            }
            Some(_) => {}
        }
        let model: Model = serde_json::from_value(value)?;
        model.validate()?;
        Ok(model)
    }

    /// The model as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a model serialises")
    }

    /// The parameters of one category (every validated model has all four).
    pub fn garment(&self, category: Category) -> &GarmentParams {
        &self.garments[&category]
    }

    /// Checks what the types cannot: ranges and counts.
    pub fn validate(&self) -> Result<(), ModelError> {
        let invalid = |field: &str, reason: String| {
            Err(ModelError::Invalid {
                field: field.to_owned(),
                reason,
            })
        };
        let s = &self.segmentation;
        let sides = 8..=MAX_SEGMENTATION_SIDE_PX;
        if !sides.contains(&s.width_px) || !sides.contains(&s.height_px) {
            return invalid(
                "segmentation.width_px/height_px",
                format!(
                    "must be 8 to {MAX_SEGMENTATION_SIDE_PX}, got {}×{}",
                    s.width_px, s.height_px
                ),
            );
        }
        if s.trimap_erosion_px > MAX_TRIMAP_EROSION_PX {
            return invalid(
                "segmentation.trimap_erosion_px",
                format!(
                    "must be at most {MAX_TRIMAP_EROSION_PX}, got {}",
                    s.trimap_erosion_px
                ),
            );
        }
        if s.refinement_band_cells > MAX_REFINEMENT_BAND_CELLS {
            return invalid(
                "segmentation.refinement_band_cells",
                format!(
                    "must be at most {MAX_REFINEMENT_BAND_CELLS}, got {}",
                    s.refinement_band_cells
                ),
            );
        }
        if !(1..=8).contains(&s.grabcut.components) || !(1..=8).contains(&s.background_components) {
            return invalid(
                "segmentation.grabcut.components/background_components",
                "must be 1 to 8".into(),
            );
        }
        if s.grabcut.iterations == 0 || s.grabcut.iterations > 100 {
            return invalid(
                "segmentation.grabcut.iterations",
                format!("must be 1 to 100, got {}", s.grabcut.iterations),
            );
        }
        if !(s.grabcut.gamma >= 0.0 && s.grabcut.gamma.is_finite()) {
            return invalid(
                "segmentation.grabcut.gamma",
                format!("must be finite and non-negative, got {}", s.grabcut.gamma),
            );
        }
        if !(self.min_polygon_edge_px >= 0.0 && self.min_polygon_edge_px.is_finite()) {
            return invalid(
                "min_polygon_edge_px",
                format!(
                    "must be finite and non-negative, got {}",
                    self.min_polygon_edge_px
                ),
            );
        }
        if !(0.0..=90.0).contains(&self.auto_min_angle_std_deg) {
            return invalid(
                "auto_min_angle_std_deg",
                format!("must be 0 to 90, got {}", self.auto_min_angle_std_deg),
            );
        }
        for (field, v) in [
            (
                "segmentation.border_strip_fraction",
                s.border_strip_fraction,
            ),
            ("segmentation.min_garment_fraction", s.min_garment_fraction),
            (
                "segmentation.second_garment_fraction",
                s.second_garment_fraction,
            ),
        ] {
            if !(v > 0.0 && v < 1.0) {
                return invalid(field, format!("must be in (0, 1), got {v}"));
            }
        }
        for c in Category::ALL {
            let field = format!("garments.{c}");
            let Some(g) = self.garments.get(&c) else {
                return invalid(&field, "missing".into());
            };
            let m = c.landmark_count();
            if g.polygon_vertices < m || g.polygon_vertices > MAX_VERTICES {
                return invalid(
                    &format!("{field}.polygon_vertices"),
                    format!(
                        "must be between the model's {m} vertices and {MAX_VERTICES}, got {}",
                        g.polygon_vertices
                    ),
                );
            }
            let classes = class_names(c).len();
            if g.angles.len() != classes {
                return invalid(
                    &format!("{field}.angles"),
                    format!(
                        "needs {classes} distributions ({}), got {}",
                        class_names(c).join(", "),
                        g.angles.len()
                    ),
                );
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_model_round_trips_through_json() {
        let model = Model::default();
        model.validate().unwrap();
        let back = Model::from_json(&model.to_json()).unwrap();
        assert_eq!(back, model);
    }

    /// The default model with one JSON field set.
    fn with_field(path: &[&str], value: serde_json::Value) -> Result<Model, ModelError> {
        let mut json: serde_json::Value =
            serde_json::from_str(&Model::default().to_json()).unwrap();
        let (last, parents) = path.split_last().unwrap();
        let parent = parents.iter().fold(&mut json, |v, key| &mut v[*key]);
        parent[*last] = value;
        Model::from_json(&json.to_string())
    }

    #[test]
    fn resource_limits_accept_their_bound_and_name_the_value_past_it() {
        let limits: [(&[&str], usize); 5] = [
            (
                &["garments", "long_sleeved", "polygon_vertices"],
                MAX_VERTICES,
            ),
            (&["segmentation", "width_px"], MAX_SEGMENTATION_SIDE_PX),
            (&["segmentation", "height_px"], MAX_SEGMENTATION_SIDE_PX),
            (
                &["segmentation", "trimap_erosion_px"],
                MAX_TRIMAP_EROSION_PX,
            ),
            (
                &["segmentation", "refinement_band_cells"],
                MAX_REFINEMENT_BAND_CELLS,
            ),
        ];
        for (path, limit) in limits {
            with_field(path, limit.into()).unwrap();
            let err = with_field(path, (limit + 1).into())
                .unwrap_err()
                .to_string();
            assert!(err.contains(path.last().unwrap()), "{err}");
            assert!(err.contains(&limit.to_string()), "{err}");
            assert!(err.contains(&(limit + 1).to_string()), "{err}");
        }
    }

    #[test]
    fn the_auto_angle_floor_defaults_when_absent_and_is_range_checked() {
        let mut json: serde_json::Value =
            serde_json::from_str(&Model::default().to_json()).unwrap();
        json.as_object_mut()
            .unwrap()
            .remove("auto_min_angle_std_deg");
        let model = Model::from_json(&json.to_string()).unwrap();
        assert_eq!(model.auto_min_angle_std_deg, DEFAULT_AUTO_MIN_ANGLE_STD_DEG);
        with_field(&["auto_min_angle_std_deg"], 0.0.into()).unwrap();
        let err = with_field(&["auto_min_angle_std_deg"], 91.0.into()).unwrap_err();
        assert!(err.to_string().contains("auto_min_angle_std_deg"), "{err}");
    }

    #[test]
    fn corrupt_versioned_and_invalid_files_are_rejected_with_reasons() {
        assert!(matches!(
            Model::from_json("{not json"),
            Err(ModelError::Parse(_))
        ));
        assert!(matches!(Model::from_json("{}"), Err(ModelError::NoVersion)));
        let mut value: serde_json::Value =
            serde_json::from_str(&Model::default().to_json()).unwrap();
        value["version"] = 2.into();
        assert!(matches!(
            Model::from_json(&value.to_string()),
            Err(ModelError::Version {
                found: 2,
                expected: 1
            })
        ));
        let mut value: serde_json::Value =
            serde_json::from_str(&Model::default().to_json()).unwrap();
        value["garments"]["towel"]["polygon_vertices"] = 3.into();
        let err = Model::from_json(&value.to_string())
            .unwrap_err()
            .to_string();
        assert!(err.contains("garments.towel.polygon_vertices"), "{err}");
        let mut value: serde_json::Value =
            serde_json::from_str(&Model::default().to_json()).unwrap();
        value["garments"]["pants"]["angles"][0]["variance_rad2"] = (-1.0).into();
        assert!(matches!(
            Model::from_json(&value.to_string()),
            Err(ModelError::Parse(_))
        ));
        let mut value: serde_json::Value =
            serde_json::from_str(&Model::default().to_json()).unwrap();
        value["surprise"] = 1.into();
        assert!(matches!(
            Model::from_json(&value.to_string()),
            Err(ModelError::Parse(_))
        ));
    }
}
