//! Scenarios: what a data set is drawn from, as a TOML file (`scenarios/*.toml`).
//!
//! Parsing is strict: an unknown key is an error naming it (serde's `deny_unknown_fields`), a
//! renamed key an error naming its new name (`spread.substeps` and `folding.robot.substeps` are
//! `solver_iterations`: they set rapier's solver iterations per step), every table is optional
//! and falls back to the defaults of [`SampleParams`], and the parsed file is validated into a
//! [`Scenario`] whose values are all in range, each error naming its field. The scenario does
//! not read files: callers pass the text.
//!
//! Cost: O(file length).

use garment::{Category, PerCategory};
use serde::{Deserialize, Serialize};

use crate::cloth_world::Table;
use crate::fabric::FabricPreset;
use crate::folding::FoldingParams;
use crate::photo::PhotoRanges;
use crate::render::{FabricColour, SensorParams};
use crate::sample::{CameraParams, SampleParams};
use crate::spread::SpreadParams;
use crate::table_texture::Surface;
use crate::template::{
    FamilyWeights, MAX_SQUARE_TOWEL_ASPECT, MIN_INNER_CUFF_GAP_CM, Range, ShapeRanges,
};

/// A data-set split.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Split {
    Train,
    Test,
}

impl Split {
    pub const ALL: [Split; 2] = [Split::Train, Split::Test];

    pub fn name(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::Test => "test",
        }
    }
}

impl std::fmt::Display for Split {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The most samples a scenario may ask for in one split.
pub const MAX_SPLIT_SAMPLES: usize = 100_000;

/// Samples per category in one split.
pub type CategoryCounts = PerCategory<usize>;

/// Counts of both splits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SplitCounts {
    pub train: CategoryCounts,
    pub test: CategoryCounts,
}

impl SplitCounts {
    pub fn of(&self, split: Split) -> &CategoryCounts {
        match split {
            Split::Train => &self.train,
            Split::Test => &self.test,
        }
    }
}

/// Table surfaces, fabrics and colours to draw from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Appearance {
    pub surfaces: Vec<Surface>,
    pub palette: Vec<FabricColour>,
    /// Empty: the typical fabrics of each category.
    pub fabrics: Vec<FabricPreset>,
}

impl Default for Appearance {
    fn default() -> Self {
        let d = SampleParams::default();
        Self {
            surfaces: d.surfaces,
            palette: d.palette,
            fabrics: d.fabrics,
        }
    }
}

/// The physics settings a scenario may change.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Physics {
    pub particle_spacing_cm: f64,
    pub table_friction: f64,
    pub max_attempts: usize,
}

impl Default for Physics {
    fn default() -> Self {
        let d = SampleParams::default();
        Self {
            particle_spacing_cm: d.particle_spacing_cm,
            table_friction: d.table.friction,
            max_attempts: d.max_attempts,
        }
    }
}

/// The background a trained model segments with (`[training] background`, the model `run` and
/// `sweep --train-each` train; `foldbench train --background`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrainedBackground {
    /// The table's colour model learned from the training images outside their garments (the
    /// paper's Sec. 2.1): for photos of the tables the training set shows, under its light.
    #[default]
    Learned,
    /// None: each image's own border strip (`auto`), for photos of other tables, or of several
    /// tables under uneven light, which one colour model of all the training tables does not
    /// describe; the model learns the angle distributions and N alone.
    Auto,
}

/// How `run` trains its model.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainingSettings {
    pub background: TrainedBackground,
}

/// The default of [`FoldingSettings::revise_above_cm`], cm: the strict score's bound on a flap's
/// error ([`crate::fold_score::FoldCriteria`]), so that the plan is revised when the garment lies
/// off it by as much as a failed fold does, and not for the looks' own error (90 % of their
/// corners lie within 1.75 cm of their landmarks). README, "Folding", gives the train split's
/// figures for 1.5 cm, 3 cm and no revision.
pub const REVISE_ABOVE_CM: f64 = 3.0;

/// Which garments are folded and how (the folding split's first `count` samples per category).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FoldingSettings {
    /// The split whose garments are folded: `test` for the figures a report states, `train` to
    /// develop and tune the fold plan on garments no reported figure comes from (the recognizer
    /// has learned from those images, so their recognised landmarks are better than a test
    /// garment's).
    pub split: Split,
    /// Samples folded per category (the first of each category, in index order).
    pub count: usize,
    /// Also fold each garment from its ground-truth landmarks (the reference runs).
    pub reference: bool,
    /// Look again after each fold (the closed loop: recognise the folded state, revise the next
    /// folds from it, retry a fold seen undone); every attempt folds so.
    pub closed_loop: bool,
    /// With the closed loop: how many times a fold seen undone is retried.
    pub retries: usize,
    /// With the closed loop: a look that sees the fold done revises the remaining folds only
    /// when a corner of landmarks lies farther than this from where the plan expects it, cm;
    /// closer, the difference is taken for the look's own error and the plan stands. A bound
    /// beyond any garment (e.g. 100) never revises. Default [`REVISE_ABOVE_CM`].
    pub revise_above_cm: f64,
    /// With the closed loop: also fold each garment from its recognised landmarks open-loop,
    /// for the comparison.
    pub open_loop_beside: bool,
    /// Frames per simulated second in each attempt's recording.
    pub record_rate_hz: f64,
    /// The arms and the motion.
    pub robot: FoldingParams,
}

impl Default for FoldingSettings {
    fn default() -> Self {
        Self {
            split: Split::Test,
            count: 10,
            reference: true,
            closed_loop: true,
            retries: 1,
            revise_above_cm: REVISE_ABOVE_CM,
            open_loop_beside: true,
            record_rate_hz: 20.0,
            robot: FoldingParams::default(),
        }
    }
}

/// The file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    name: String,
    seed: u64,
    counts: SplitCounts,
    #[serde(default)]
    shapes: ShapeRanges,
    #[serde(default)]
    spread: SpreadParams,
    #[serde(default)]
    physics: Physics,
    #[serde(default)]
    camera: CameraParams,
    #[serde(default)]
    appearance: Appearance,
    #[serde(default)]
    sensor: SensorParams,
    #[serde(default)]
    photo: PhotoRanges,
    #[serde(default)]
    training: TrainingSettings,
    #[serde(default)]
    folding: FoldingSettings,
}

/// A validated scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub name: String,
    pub seed: u64,
    pub counts: SplitCounts,
    pub sample: SampleParams,
    pub training: TrainingSettings,
    pub folding: FoldingSettings,
}

/// Why a scenario is not usable.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("the scenario is not valid TOML or has an unknown or mistyped key: {0}")]
    Parse(#[from] toml::de::Error),
    #[error("`{field}` {reason}")]
    Invalid { field: &'static str, reason: String },
}

/// A key that has been renamed: where it was and what to write instead.
struct RenamedKey {
    /// The key's table, from the top.
    table: &'static [&'static str],
    key: &'static str,
    /// The old key in full, as the error names it.
    field: &'static str,
    reason: &'static str,
}

const RENAMED_KEYS: [RenamedKey; 2] = [
    RenamedKey {
        table: &["spread"],
        key: "substeps",
        field: "spread.substeps",
        reason: "was renamed: use `spread.solver_iterations` (rapier's solver iterations per step)",
    },
    RenamedKey {
        table: &["folding", "robot"],
        key: "substeps",
        field: "folding.robot.substeps",
        reason: "was renamed: use `folding.robot.solver_iterations` (rapier's solver iterations \
                 per step)",
    },
];

/// The error for the first renamed key of `text`, when `text` is TOML and has one.
fn renamed_key(text: &str) -> Option<ScenarioError> {
    let raw: toml::Table = toml::from_str(text).ok()?;
    RENAMED_KEYS.iter().find_map(|renamed| {
        let table = renamed
            .table
            .iter()
            .try_fold(&raw, |t, part| t.get(*part)?.as_table())?;
        table
            .contains_key(renamed.key)
            .then(|| invalid(renamed.field, renamed.reason))
    })
}

fn invalid(field: &'static str, reason: impl Into<String>) -> ScenarioError {
    ScenarioError::Invalid {
        field,
        reason: reason.into(),
    }
}

/// `range` must lie within [lo, hi].
fn check_range(field: &'static str, range: Range, lo: f64, hi: f64) -> Result<(), ScenarioError> {
    if range.min < lo || range.max > hi {
        return Err(invalid(
            field,
            format!(
                "is [{}, {}], which leaves the allowed [{lo}, {hi}]",
                range.min, range.max
            ),
        ));
    }
    Ok(())
}

/// Every weight finite and non-negative, and one of them positive.
fn check_family_weights(
    field: &'static str,
    poses: &impl FamilyWeights,
) -> Result<(), ScenarioError> {
    let weights = poses.weights();
    if let Some(w) = weights.iter().find(|w| !(w.is_finite() && **w >= 0.0)) {
        return Err(invalid(
            field,
            format!("has the weight {w}; weights are finite and at least 0"),
        ));
    }
    if weights.iter().all(|&w| w == 0.0) {
        return Err(invalid(field, "has no positive weight"));
    }
    Ok(())
}

fn check_value(field: &'static str, v: f64, lo: f64, hi: f64) -> Result<(), ScenarioError> {
    if !(v.is_finite() && v >= lo && v <= hi) {
        return Err(invalid(
            field,
            format!("is {v}, outside the allowed [{lo}, {hi}]"),
        ));
    }
    Ok(())
}

impl PhotoRanges {
    /// Every range and chance within its allowed bounds.
    fn validate(&self) -> Result<(), ScenarioError> {
        let optional = [
            ("photo.bright_spot_gain", self.bright_spot_gain, 0.0, 3.0),
            ("photo.shadow_strength", self.shadow_strength, 0.0, 1.0),
            ("photo.sheen", self.sheen, 0.0, 2.0),
            ("photo.texture_contrast", self.texture_contrast, 0.0, 0.5),
            ("photo.melange", self.melange, 0.0, 0.5),
            ("photo.defocus_sigma_px", self.defocus_sigma_px, 0.0, 10.0),
            ("photo.exposure_stops", self.exposure_stops, -3.0, 3.0),
            (
                "photo.white_balance_gain",
                self.white_balance_gain,
                0.25,
                4.0,
            ),
            (
                "photo.chroma_noise_sigma",
                self.chroma_noise_sigma,
                0.0,
                0.2,
            ),
            ("photo.neckline_shade", self.neckline_shade, 0.2, 1.2),
        ];
        for (field, range, lo, hi) in optional {
            if let Some(range) = range {
                check_range(field, range, lo, hi)?;
            }
        }
        check_range(
            "photo.bright_spot_radius_fraction",
            self.bright_spot_radius_fraction,
            0.01,
            1.0,
        )?;
        check_range("photo.shadow_blur_px", self.shadow_blur_px, 0.0, 30.0)?;
        check_range(
            "photo.stitch_inset_cm",
            self.stitch_inset_cm,
            crate::fabric_detail::MIN_STITCH_INSET_CM,
            3.0,
        )?;
        check_range(
            "photo.chroma_noise_scale_px",
            self.chroma_noise_scale_px,
            1.0,
            32.0,
        )?;
        // Necklines within the shirt: at most one and a half neck widths deep.
        for (field, range) in self.front_neck_depth_fraction.named() {
            check_range(field, range, 0.0, 1.5)?;
        }
        check_range(
            "photo.collar_width_fraction",
            self.collar_width_fraction,
            0.1,
            0.8,
        )?;
        check_range(
            "photo.placket_length_fraction",
            self.placket_length_fraction,
            0.2,
            1.5,
        )?;
        for (field, p) in [
            ("photo.stitching_probability", self.stitching_probability),
            ("photo.pocket_probability", self.pocket_probability),
            ("photo.label_probability", self.label_probability),
            ("photo.buttons_probability", self.buttons_probability),
        ] {
            check_value(field, p, 0.0, 1.0)?;
        }
        Ok(())
    }
}

impl Scenario {
    /// Parses and validates the text of a scenario file.
    pub fn from_toml(text: &str) -> Result<Self, ScenarioError> {
        let file: ScenarioFile = toml::from_str(text)
            .map_err(|e| renamed_key(text).unwrap_or(ScenarioError::Parse(e)))?;
        file.validate()
    }

    /// The samples of a split, as (index, category).
    pub fn samples(&self, split: Split) -> impl Iterator<Item = (usize, Category)> + '_ {
        let counts = *self.counts.of(split);
        (0..counts.total()).filter_map(move |i| counts.category_of(i).map(|c| (i, c)))
    }

    /// The seed of sample `index` of `split`.
    pub fn sample_seed(&self, split: Split, index: usize) -> u64 {
        crate::sample::sample_seed(self.seed, split.name(), index)
    }
}

impl ScenarioFile {
    fn validate(self) -> Result<Scenario, ScenarioError> {
        if self.name.is_empty()
            || !self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err(invalid(
                "name",
                "must be non-empty letters, digits, '-' or '_' (it names report folders)",
            ));
        }
        if self
            .counts
            .train
            .total()
            .saturating_add(self.counts.test.total())
            == 0
        {
            return Err(invalid("counts", "has no samples in either split"));
        }
        for split in Split::ALL {
            if self.counts.of(split).total() > MAX_SPLIT_SAMPLES {
                return Err(invalid(
                    "counts",
                    format!("has more than {MAX_SPLIT_SAMPLES} samples in a split"),
                ));
            }
        }
        let s = &self.shapes;
        check_range(
            "shapes.towel_short_side_cm",
            s.towel_short_side_cm,
            10.0,
            100.0,
        )?;
        check_range("shapes.towel_aspect", s.towel_aspect, 1.05, 3.0)?;
        check_value(
            "shapes.square_towel_weight",
            s.square_towel_weight,
            0.0,
            1.0,
        )?;
        check_range(
            "shapes.square_towel_aspect",
            s.square_towel_aspect,
            1.0,
            MAX_SQUARE_TOWEL_ASPECT,
        )?;
        check_range("shapes.pants_waist_cm", s.pants_waist_cm, 15.0, 60.0)?;
        // Children's sizes to adult XL: the largest fit the view only from a raised camera
        // (`camera.max_raise_cm`; checked below).
        check_range("shapes.pants_length_cm", s.pants_length_cm, 30.0, 120.0)?;
        check_range(
            "shapes.pants_crotch_depth_fraction",
            s.pants_crotch_depth_fraction,
            0.15,
            0.5,
        )?;
        check_range("shapes.pants_hem_fraction", s.pants_hem_fraction, 0.25, 0.7)?;
        check_range(
            "shapes.pants_leg_spread_deg",
            s.pants_leg_spread_deg,
            0.0,
            30.0,
        )?;
        check_value("shapes.shorts_weight", s.shorts_weight, 0.0, 1.0)?;
        check_range("shapes.shorts_rise_cm", s.shorts_rise_cm, 12.0, 40.0)?;
        check_range("shapes.shorts_inseam_cm", s.shorts_inseam_cm, 2.0, 40.0)?;
        // Below one half: a leg opening of half the waist closes the gap between the legs.
        check_range(
            "shapes.shorts_hem_fraction",
            s.shorts_hem_fraction,
            0.25,
            0.49,
        )?;
        check_range(
            "shapes.shirt_body_width_cm",
            s.shirt_body_width_cm,
            20.0,
            70.0,
        )?;
        check_range(
            "shapes.shirt_body_length_fraction",
            s.shirt_body_length_fraction,
            1.0,
            1.8,
        )?;
        check_range(
            "shapes.short_sleeve_overhang_fraction",
            s.short_sleeve_overhang_fraction,
            0.05,
            0.4,
        )?;
        check_range(
            "shapes.long_sleeve_fraction",
            s.long_sleeve_fraction,
            0.6,
            1.3,
        )?;
        check_range(
            "shapes.short_sleeve_angle_deg",
            s.short_sleeve_angle_deg,
            0.0,
            60.0,
        )?;
        check_range(
            "shapes.long_sleeve_angle_deg",
            s.long_sleeve_angle_deg,
            20.0,
            85.0,
        )?;
        check_family_weights("shapes.short_sleeve_poses", &s.short_sleeve_poses)?;
        check_family_weights("shapes.long_sleeve_poses", &s.long_sleeve_poses)?;
        check_family_weights("shapes.leg_poses", &s.leg_poses)?;
        check_family_weights("shapes.necklines", &s.necklines)?;
        // A neck narrower than the shoulders, a hood narrower than the body (its width is at
        // least `MIN_HOOD_OVER_NECK` necks whatever the range).
        check_range(
            "shapes.neck_width_fraction",
            s.neck_width_fraction,
            0.25,
            0.5,
        )?;
        check_range(
            "shapes.hood_height_fraction",
            s.hood_height_fraction,
            0.2,
            1.0,
        )?;
        check_range(
            "shapes.hood_width_fraction",
            s.hood_width_fraction,
            0.3,
            0.8,
        )?;
        // At least half a particle spacing of table between the cloth's parts, at most what
        // keeps a sleeve down beside the body.
        check_range(
            "shapes.sleeve_down_gap_cm",
            s.sleeve_down_gap_cm,
            MIN_INNER_CUFF_GAP_CM,
            10.0,
        )?;
        check_range(
            "shapes.elbow_position_fraction",
            s.elbow_position_fraction,
            0.1,
            0.9,
        )?;
        check_range("shapes.elbow_bend_deg", s.elbow_bend_deg, 0.0, 90.0)?;
        check_range(
            "shapes.towel_corner_radius_cm",
            s.towel_corner_radius_cm,
            0.0,
            10.0,
        )?;
        check_range(
            "shapes.hem_corner_radius_cm",
            s.hem_corner_radius_cm,
            0.0,
            10.0,
        )?;
        check_range(
            "shapes.legs_together_gap_cm",
            s.legs_together_gap_cm,
            0.5,
            10.0,
        )?;
        let p = &self.spread;
        check_range("spread.drop_height_cm", p.drop_height_cm, 0.0, 30.0)?;
        check_range(
            "spread.wrinkle_amplitude_cm",
            p.wrinkle_amplitude_cm,
            0.0,
            15.0,
        )?;
        check_range("spread.compression", p.compression, 0.0, 0.3)?;
        check_value(
            "spread.settle_speed_cm_per_s",
            p.settle_speed_cm_per_s,
            0.01,
            100.0,
        )?;
        check_value("spread.min_settle_secs", p.min_settle_secs, 0.0, 60.0)?;
        check_value(
            "spread.max_settle_secs",
            p.max_settle_secs,
            p.min_settle_secs,
            60.0,
        )?;
        check_value("spread.max_strain", p.max_strain, 0.001, 1.0)?;
        check_value("spread.step_rate_hz", p.step_rate_hz, 30.0, 1000.0)?;
        check_value(
            "spread.solver_iterations",
            p.solver_iterations as f64,
            1.0,
            64.0,
        )?;
        let f = &p.fold_over;
        check_value("spread.fold_over.share", f.share, 0.0, 1.0)?;
        check_family_weights("spread.fold_over.kinds", &f.kinds)?;
        // From a centimetre (a particle spacing) to a third of the widest garment.
        check_range("spread.fold_over.depth_cm", f.depth_cm, 1.0, 40.0)?;
        check_range("spread.fold_over.tilt_deg", f.tilt_deg, -60.0, 60.0)?;
        check_value("spread.fold_over.under_share", f.under_share, 0.0, 1.0)?;
        let c = &p.leg_cross;
        check_value("spread.leg_cross.share", c.share, 0.0, 1.0)?;
        check_range("spread.leg_cross.past_deg", c.past_deg, 0.0, 60.0)?;
        // From dragging the leg to lifting it higher than it is long.
        check_range("spread.leg_cross.lift_fraction", c.lift_fraction, 0.05, 1.5)?;
        let ph = &self.physics;
        check_value(
            "physics.particle_spacing_cm",
            ph.particle_spacing_cm,
            0.5,
            5.0,
        )?;
        check_value("physics.table_friction", ph.table_friction, 0.0, 2.0)?;
        check_value("physics.max_attempts", ph.max_attempts as f64, 1.0, 100.0)?;
        let c = &self.camera;
        check_value("camera.width_px", f64::from(c.width_px), 64.0, 8192.0)?;
        check_value("camera.height_px", f64::from(c.height_px), 64.0, 8192.0)?;
        check_value("camera.cm_per_px", c.cm_per_px, 0.01, 1.0)?;
        check_value("camera.height_cm", c.height_cm, 30.0, 1000.0)?;
        check_range("camera.offset_cm", c.offset_cm, -50.0, 50.0)?;
        check_range("camera.tilt_deg", c.tilt_deg, -10.0, 10.0)?;
        check_value("camera.max_raise_cm", c.max_raise_cm, 0.0, 1000.0)?;
        let a = &self.appearance;
        if a.surfaces.is_empty() {
            return Err(invalid(
                "appearance.surfaces",
                "must name at least one surface",
            ));
        }
        if a.palette.is_empty() {
            return Err(invalid(
                "appearance.palette",
                "must name at least one colour",
            ));
        }
        let n = &self.sensor;
        check_value("sensor.noise_sigma", f64::from(n.noise_sigma), 0.0, 0.5)?;
        check_value("sensor.vignetting", f64::from(n.vignetting), 0.0, 0.9)?;
        check_value(
            "sensor.light_gradient",
            f64::from(n.light_gradient),
            -0.9,
            0.9,
        )?;
        check_value("sensor.blur_px", f64::from(n.blur_px), 0.0, 10.0)?;
        if let Some(q) = n.jpeg_quality {
            check_value("sensor.jpeg_quality", f64::from(q), 1.0, 100.0)?;
        }
        self.photo.validate()?;
        let f = &self.folding;
        check_value("folding.count", f.count as f64, 0.0, 10_000.0)?;
        check_value("folding.record_rate_hz", f.record_rate_hz, 1.0, 240.0)?;
        check_value(
            "folding.retries",
            f.retries as f64,
            0.0,
            (crate::folding::MAX_TRIES - 1) as f64,
        )?;
        check_value("folding.revise_above_cm", f.revise_above_cm, 0.0, 1000.0)?;
        let r = &f.robot;
        for (field, base) in [
            ("folding.robot.arm_bases_cm[0]", r.arm_bases_cm[0]),
            ("folding.robot.arm_bases_cm[1]", r.arm_bases_cm[1]),
        ] {
            check_value(field, base[0], -1000.0, 1000.0)?;
            check_value(field, base[1], -1000.0, 1000.0)?;
        }
        check_value(
            "folding.robot.shoulder_height_cm",
            r.shoulder_height_cm,
            0.0,
            300.0,
        )?;
        check_value("folding.robot.reach_cm", r.reach_cm, 10.0, 500.0)?;
        check_value("folding.robot.tool_length_cm", r.tool_length_cm, 0.0, 100.0)?;
        check_value(
            "folding.robot.arm_clearance_cm",
            r.arm_clearance_cm,
            0.0,
            100.0,
        )?;
        check_value(
            "folding.robot.grasp_radius_cm",
            r.grasp_radius_cm,
            0.2,
            10.0,
        )?;
        check_value("folding.robot.grasp_inset_cm", r.grasp_inset_cm, 0.0, 10.0)?;
        check_value(
            "folding.robot.finger_opening_cm",
            r.finger_opening_cm,
            0.5,
            20.0,
        )?;
        check_value("folding.robot.pinch_depth_cm", r.pinch_depth_cm, 0.05, 10.0)?;
        check_value(
            "folding.robot.ridge_height_cm",
            r.ridge_height_cm,
            0.1,
            20.0,
        )?;
        check_value("folding.robot.grip_force_n", r.grip_force_n, 0.001, 1000.0)?;
        check_value("folding.robot.pad_friction", r.pad_friction, 0.01, 3.0)?;
        check_value(
            "folding.robot.positioning_sigma_cm",
            r.positioning_sigma_cm,
            0.0,
            5.0,
        )?;
        let table = Table::default();
        for (arm, base) in r.arm_bases_cm.iter().enumerate() {
            // The top-view distance from the base to the nearest point of the table top.
            let off = [0, 1].map(|c| (base[c].abs() - table.half_size_cm[c]).max(0.0));
            let near_edge_cm = off[0].hypot(off[1]);
            if r.reach_cm <= near_edge_cm {
                return Err(invalid(
                    "folding.robot.reach_cm",
                    format!(
                        "is {}, not beyond the {near_edge_cm:.1} cm from arm base {arm} to the \
                         table's near edge",
                        r.reach_cm
                    ),
                ));
            }
        }
        check_value(
            "folding.robot.gripper_speed_cm_per_s",
            r.gripper_speed_cm_per_s,
            1.0,
            200.0,
        )?;
        check_value(
            "folding.robot.release_height_cm",
            r.release_height_cm,
            0.0,
            20.0,
        )?;
        check_value("folding.robot.g_fold_slack", r.g_fold_slack, 0.0, 0.5)?;
        let overshoot = &r.release_overshoot;
        for (field, folds) in [
            (
                "folding.robot.release_overshoot.towel",
                &overshoot.towel[..],
            ),
            (
                "folding.robot.release_overshoot.pants",
                &overshoot.pants[..],
            ),
            (
                "folding.robot.release_overshoot.short_sleeved",
                &overshoot.short_sleeved[..],
            ),
            (
                "folding.robot.release_overshoot.long_sleeved",
                &overshoot.long_sleeved[..],
            ),
        ] {
            for &v in folds {
                check_value(field, v, -0.3, 0.3)?;
            }
        }
        check_value("folding.robot.slip_cm", r.slip_cm, 0.01, 20.0)?;
        check_value(
            "folding.robot.settle_speed_cm_per_s",
            r.settle_speed_cm_per_s,
            0.01,
            100.0,
        )?;
        check_value(
            "folding.robot.min_settle_secs",
            r.min_settle_secs,
            0.0,
            60.0,
        )?;
        check_value(
            "folding.robot.max_settle_secs",
            r.max_settle_secs,
            r.min_settle_secs,
            60.0,
        )?;
        check_value(
            "folding.robot.max_rest_strain",
            r.max_rest_strain,
            0.001,
            1.0,
        )?;
        check_value("folding.robot.step_rate_hz", r.step_rate_hz, 30.0, 1000.0)?;
        let spacing = &r.particle_spacing_cm;
        for (field, v) in [
            ("folding.robot.particle_spacing_cm.towel", spacing.towel),
            ("folding.robot.particle_spacing_cm.pants", spacing.pants),
            (
                "folding.robot.particle_spacing_cm.short_sleeved",
                spacing.short_sleeved,
            ),
            (
                "folding.robot.particle_spacing_cm.long_sleeved",
                spacing.long_sleeved,
            ),
        ] {
            check_value(field, v, 0.5, 5.0)?;
        }
        check_value(
            "folding.robot.solver_iterations",
            r.solver_iterations as f64,
            1.0,
            64.0,
        )?;
        check_value(
            "folding.robot.max_extra_substeps",
            r.max_extra_substeps as f64,
            0.0,
            64.0,
        )?;
        let scenario = Scenario {
            name: self.name,
            seed: self.seed,
            counts: self.counts,
            sample: SampleParams {
                shapes: self.shapes,
                spread: self.spread,
                particle_spacing_cm: ph.particle_spacing_cm,
                camera: self.camera,
                surfaces: self.appearance.surfaces,
                palette: self.appearance.palette,
                fabrics: self.appearance.fabrics,
                sensor: self.sensor,
                photo: self.photo,
                table: Table {
                    friction: ph.table_friction,
                    ..Table::default()
                },
                max_attempts: ph.max_attempts,
            },
            training: self.training,
            folding: self.folding,
        };
        scenario.check_garments_fit_the_view()?;
        Ok(scenario)
    }
}

impl Scenario {
    /// Every category the scenario draws has garments that fit the view at some rotation (from
    /// the highest camera it allows); where none does, every sample would be rejected.
    fn check_garments_fit_the_view(&self) -> Result<(), ScenarioError> {
        for category in Category::ALL {
            if Split::ALL
                .iter()
                .all(|&split| self.counts.of(split).get(category) == 0)
            {
                continue;
            }
            if let Some([w, h]) = self.sample.garments_beyond_the_view(category) {
                let c = &self.sample.camera;
                let scale = c.cm_per_px_at(c.highest_cm());
                let fields = match category {
                    Category::Towel => "towel_short_side_cm, towel_aspect",
                    Category::Pants => "pants_length_cm, pants_waist_cm, pants_leg_spread_deg",
                    Category::ShortSleeved | Category::LongSleeved => {
                        "shirt_body_width_cm, shirt_body_length_fraction, the sleeves' ranges"
                    }
                };
                return Err(invalid(
                    "shapes",
                    format!(
                        "draws {category} garments up to {w:.0} × {h:.0} cm, none of {} of which \
                         the camera's {:.0} × {:.0} cm view holds at any rotation: narrow their \
                         ranges ({fields}) or let the camera rise (camera.max_raise_cm)",
                        crate::sample::FIT_CHECK_DRAWS,
                        f64::from(c.width_px) * scale,
                        f64::from(c.height_px) * scale,
                    ),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = "name = \"tiny\"\nseed = 1\n[counts.test]\ntowel = 2\npants = 1\n";

    fn error_of(text: &str) -> String {
        Scenario::from_toml(text).unwrap_err().to_string()
    }

    #[test]
    fn a_minimal_file_takes_the_defaults() {
        let s = Scenario::from_toml(MINIMAL).unwrap();
        assert_eq!(s.sample, SampleParams::default());
        assert_eq!(s.folding, FoldingSettings::default());
        assert_eq!(s.folding.robot.reach_cm, 140.0);
        assert_eq!(s.folding.split, Split::Test);
        let developing =
            Scenario::from_toml(&format!("{MINIMAL}[folding]\nsplit = \"train\"\n")).unwrap();
        assert_eq!(developing.folding.split, Split::Train);
        assert_eq!(s.training.background, TrainedBackground::Learned);
        let auto =
            Scenario::from_toml(&format!("{MINIMAL}[training]\nbackground = \"auto\"\n")).unwrap();
        assert_eq!(auto.training.background, TrainedBackground::Auto);
        let e = error_of(&format!("{MINIMAL}[training]\nbackground = \"sky\"\n"));
        assert!(e.contains("sky") && e.contains("learned"), "{e}");
        assert_eq!(s.counts.test.total(), 3);
        assert_eq!(
            s.samples(Split::Test).collect::<Vec<_>>(),
            vec![
                (0, Category::Towel),
                (1, Category::Towel),
                (2, Category::Pants)
            ]
        );
        assert_eq!(s.samples(Split::Train).count(), 0);
        // Seeds differ by split and index, and depend on nothing else.
        assert_ne!(
            s.sample_seed(Split::Test, 0),
            s.sample_seed(Split::Train, 0)
        );
        assert_ne!(s.sample_seed(Split::Test, 0), s.sample_seed(Split::Test, 1));
        assert_eq!(
            s.sample_seed(Split::Test, 1),
            Scenario::from_toml(MINIMAL)
                .unwrap()
                .sample_seed(Split::Test, 1)
        );
    }

    #[test]
    fn the_shipped_scenarios_parse() {
        for (name, text) in [
            ("paper", include_str!("../../scenarios/paper.toml")),
            ("clean", include_str!("../../scenarios/clean.toml")),
            ("smoke", include_str!("../../scenarios/smoke.toml")),
        ] {
            let s = Scenario::from_toml(text).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(s.name, name);
        }
        let paper = Scenario::from_toml(include_str!("../../scenarios/paper.toml")).unwrap();
        assert_eq!(
            [
                paper.counts.test.towel,
                paper.counts.test.pants,
                paper.counts.test.short_sleeved,
                paper.counts.test.long_sleeved
            ],
            [29, 45, 45, 39]
        );
    }

    #[test]
    fn photo_ranges_and_new_surfaces_parse() {
        let s = Scenario::from_toml(&format!(
            "{MINIMAL}[appearance]\nsurfaces = [\"laminate\", \"felt\", \"carpet\", \"bed_sheet\", \
             \"patterned_fabric\"]\n[photo]\nbright_spot_gain = [0.2, 0.6]\nexposure_stops = \
             [-0.5, 0.5]\npocket_probability = 0.5\n"
        ))
        .unwrap();
        assert_eq!(s.sample.surfaces.len(), 5);
        assert_eq!(s.sample.photo.bright_spot_gain, Some(Range::new(0.2, 0.6)));
        assert_eq!(s.sample.photo.exposure_stops, Some(Range::new(-0.5, 0.5)));
        assert_eq!(s.sample.photo.pocket_probability, 0.5);
        assert_eq!(s.sample.photo.sheen, None);
        let e = error_of(&format!("{MINIMAL}[photo]\nbright_spot = [0.2, 0.6]\n"));
        assert!(e.contains("bright_spot"), "{e}");
    }

    #[test]
    fn the_folding_mesh_spacing_is_given_per_category_and_checked() {
        let s = Scenario::from_toml(&format!(
            "{MINIMAL}[folding.robot.particle_spacing_cm]\ntowel = 2.5\npants = 1.5\n\
             short_sleeved = 1.0\nlong_sleeved = 0.75\n"
        ))
        .unwrap();
        let spacing = s.folding.robot.particle_spacing_cm;
        assert_eq!(Category::ALL.map(|c| spacing.get(c)), [2.5, 1.5, 1.0, 0.75]);
        // A category left out is 0 cm, which no mesh can have: an error naming it.
        let e = error_of(&format!(
            "{MINIMAL}[folding.robot.particle_spacing_cm]\ntowel = 2.0\npants = 2.0\n\
             long_sleeved = 1.25\n"
        ));
        assert!(
            e.contains("folding.robot.particle_spacing_cm.short_sleeved") && e.contains("is 0"),
            "{e}"
        );
    }

    #[test]
    fn counts_whose_sum_wraps_are_refused() {
        // 4 + (2⁶⁴ − 1) + 4 + 4 wraps to 11 in unchecked arithmetic (found by fuzzing).
        let text = "name = \"x\"\nseed = 1\n[counts.train]\ntowel = 4\npants = 18446744073709551615\nshort_sleeved = 4\nlong_sleeved = 4\n";
        let e = error_of(text);
        assert!(e.contains("more than 100000 samples in a split"), "{e}");
    }

    #[test]
    fn an_unknown_key_is_named() {
        let e = error_of(&format!("{MINIMAL}[spread]\ndrop_hieght_cm = [1.0, 2.0]\n"));
        assert!(e.contains("drop_hieght_cm"), "{e}");
        let e = error_of(&format!("{MINIMAL}[folding.robot]\nreach_m = 1.4\n"));
        assert!(e.contains("reach_m"), "{e}");
        let e = error_of("name = \"x\"\nseed = 1\ncolour = 3\n[counts.test]\ntowel = 1\n");
        assert!(e.contains("colour"), "{e}");
        // A pose family the generator does not draw (crossed legs need two layers).
        let e = error_of(&format!(
            "{MINIMAL}[shapes]\nleg_poses = {{ crossed = 1.0 }}\n"
        ));
        assert!(e.contains("crossed"), "{e}");
        let e = error_of(&format!(
            "{MINIMAL}[shapes]\nnecklines = {{ turtle = 1.0 }}\n"
        ));
        assert!(e.contains("turtle"), "{e}");
    }

    #[test]
    fn fold_overs_are_read_with_the_kinds_left_out_at_zero_and_none_by_default() {
        let s = Scenario::from_toml(MINIMAL).unwrap();
        assert!(s.sample.spread.fold_over.is_off());
        let s = Scenario::from_toml(&format!(
            "{MINIMAL}[spread.fold_over]\nshare = 0.4\nkinds = {{ sleeve = 2.0 }}\n"
        ))
        .unwrap();
        let f = s.sample.spread.fold_over;
        assert_eq!(f.share, 0.4);
        assert_eq!(
            [f.kinds.corner, f.kinds.edge, f.kinds.sleeve],
            [0.0, 0.0, 2.0]
        );
        assert_eq!(
            f.depth_cm,
            crate::fold_over::FoldOverParams::default().depth_cm
        );
        let e = error_of(&format!(
            "{MINIMAL}[spread.fold_over]\nkinds = {{ collar = 1.0 }}\n"
        ));
        assert!(e.contains("collar"), "{e}");
    }

    #[test]
    fn crossed_legs_are_read_none_by_default_and_out_of_range_values_named() {
        let s = Scenario::from_toml(MINIMAL).unwrap();
        assert!(s.sample.spread.leg_cross.is_off());
        let s = Scenario::from_toml(&format!(
            "{MINIMAL}[spread.leg_cross]\nshare = 0.3\npast_deg = [10.0, 20.0]\n"
        ))
        .unwrap();
        let c = s.sample.spread.leg_cross;
        assert_eq!((c.share, c.past_deg), (0.3, Range::new(10.0, 20.0)));
        assert_eq!(
            c.lift_fraction,
            crate::leg_cross::LegCrossParams::default().lift_fraction
        );
        for (key, value) in [
            ("share", "1.5"),
            ("past_deg", "[0.0, 90.0]"),
            ("lift_fraction", "[0.0, 0.5]"),
        ] {
            let e = error_of(&format!("{MINIMAL}[spread.leg_cross]\n{key} = {value}\n"));
            assert!(e.contains(&format!("spread.leg_cross.{key}")), "{e}");
        }
    }

    #[test]
    fn pose_weights_are_read_with_the_families_left_out_at_zero() {
        let s = Scenario::from_toml(&format!(
            "{MINIMAL}[shapes]\nlong_sleeve_poses = {{ down = 2.0, bent = 1.0 }}\n"
        ))
        .unwrap();
        let poses = s.sample.shapes.long_sleeve_poses;
        assert_eq!([poses.spread, poses.down, poses.bent], [0.0, 2.0, 1.0]);
        // A table left out is the first family alone.
        let legs = s.sample.shapes.leg_poses;
        assert_eq!([legs.apart, legs.together], [1.0, 0.0]);
        let s = Scenario::from_toml(&format!(
            "{MINIMAL}[shapes]\nnecklines = {{ v = 1.0, hood = 3.0 }}\n"
        ))
        .unwrap();
        let n = s.sample.shapes.necklines;
        assert_eq!([n.crew, n.v, n.polo, n.hood], [0.0, 1.0, 0.0, 3.0]);
    }

    #[test]
    fn garments_the_view_cannot_hold_are_refused_unless_the_camera_may_rise() {
        // 75 × 120 cm towels against the 115 × 92 cm view.
        let big = "[shapes]\ntowel_short_side_cm = [75.0, 75.0]\ntowel_aspect = [1.6, 1.6]\n";
        let e = error_of(&format!("{MINIMAL}{big}"));
        assert!(
            e.contains("`shapes`") && e.contains("towel garments up to 75 × 120 cm"),
            "{e}"
        );
        assert!(
            e.contains("115 × 92 cm") && e.contains("camera.max_raise_cm"),
            "{e}"
        );
        // A camera that may rise 30 cm sees 138 × 111 cm.
        Scenario::from_toml(&format!("{MINIMAL}{big}[camera]\nmax_raise_cm = 30.0\n")).unwrap();
        // An adult XL long-sleeved shirt, 66 cm wide with its sleeves spread, fits only from a
        // camera raised by up to two metres.
        let xl = "name = \"xl\"\nseed = 1\n[counts.test]\nlong_sleeved = 1\n[shapes]\nshirt_body_width_cm = [66.0, 66.0]\nshirt_body_length_fraction = [1.4, 1.4]\n";
        assert!(error_of(xl).contains("long_sleeved garments up to"));
        Scenario::from_toml(&format!("{xl}[camera]\nmax_raise_cm = 200.0\n")).unwrap();
        // Only the categories drawn are checked.
        let pants_only = "name = \"p\"\nseed = 1\n[counts.test]\npants = 1\n";
        Scenario::from_toml(&format!("{pants_only}{big}")).unwrap();
        // Some towels too large among others that fit: those are drawn again when sampling.
        Scenario::from_toml(&format!(
            "{MINIMAL}[shapes]\ntowel_short_side_cm = [30.0, 75.0]\ntowel_aspect = [1.6, 1.6]\n"
        ))
        .unwrap();
    }

    #[test]
    fn a_renamed_key_names_its_new_name() {
        for (table, new) in [
            ("spread", "`spread.solver_iterations`"),
            ("folding.robot", "`folding.robot.solver_iterations`"),
        ] {
            let e = error_of(&format!("{MINIMAL}[{table}]\nsubsteps = 4\n"));
            assert_eq!(
                e,
                format!(
                    "`{table}.substeps` was renamed: use {new} (rapier's solver iterations per step)"
                )
            );
            let s = Scenario::from_toml(&format!("{MINIMAL}[{table}]\nsolver_iterations = 5\n"))
                .unwrap();
            let iterations = match table {
                "spread" => s.sample.spread.solver_iterations,
                _ => s.folding.robot.solver_iterations,
            };
            assert_eq!(iterations, 5);
        }
        // Inline and dotted tables too; other keys in the table do not hide it.
        let e = error_of(&format!(
            "{MINIMAL}[folding]\ncount = 1\nrobot = {{ reach_cm = 120.0, substeps = 8 }}\n"
        ));
        assert!(e.starts_with("`folding.robot.substeps` was renamed"), "{e}");
        let e = error_of(&format!("spread.substeps = 4\n{MINIMAL}"));
        assert!(e.starts_with("`spread.substeps` was renamed"), "{e}");
        // Out of range under its new name.
        let e = error_of(&format!("{MINIMAL}[spread]\nsolver_iterations = 0\n"));
        assert!(e.contains("`spread.solver_iterations`"), "{e}");
    }

    #[test]
    fn missing_and_mistyped_fields_are_errors() {
        assert!(error_of("seed = 1\n[counts.test]\ntowel = 1\n").contains("name"));
        let e = error_of("name = \"x\"\nseed = \"one\"\n[counts.test]\ntowel = 1\n");
        assert!(e.contains("seed"), "{e}");
        let e = error_of(&format!("{MINIMAL}[camera]\nwidth_px = -3\n"));
        assert!(e.contains("width_px"), "{e}");
        assert!(error_of("name = \"x\"\nseed = 1\n[counts.test]\ntowel = 1\n[appearance]\nsurfaces = [\"marble\"]\n").contains("marble"));
    }

    #[test]
    fn out_of_range_values_name_their_field() {
        for (table, key, value, field) in [
            ("spread", "compression", "[0.0, 0.5]", "spread.compression"),
            ("spread", "drop_height_cm", "[3.0, 1.0]", "drop_height_cm"),
            (
                "physics",
                "particle_spacing_cm",
                "0.0",
                "physics.particle_spacing_cm",
            ),
            ("camera", "tilt_deg", "[-20.0, 0.0]", "camera.tilt_deg"),
            ("camera", "cm_per_px", "nan", "camera.cm_per_px"),
            ("camera", "max_raise_cm", "-5.0", "camera.max_raise_cm"),
            ("sensor", "noise_sigma", "2.0", "sensor.noise_sigma"),
            (
                "shapes",
                "towel_aspect",
                "[0.5, 1.0]",
                "shapes.towel_aspect",
            ),
            ("shapes", "shorts_weight", "-0.1", "shapes.shorts_weight"),
            (
                "shapes",
                "leg_poses",
                "{ apart = 1.0, together = -0.5 }",
                "shapes.leg_poses",
            ),
            (
                "shapes",
                "long_sleeve_poses",
                "{ spread = 0.0, down = 0.0 }",
                "shapes.long_sleeve_poses",
            ),
            (
                "shapes",
                "short_sleeve_poses",
                "{ down = nan }",
                "shapes.short_sleeve_poses",
            ),
            (
                "shapes",
                "sleeve_down_gap_cm",
                "[0.1, 2.0]",
                "shapes.sleeve_down_gap_cm",
            ),
            (
                "shapes",
                "elbow_bend_deg",
                "[10.0, 120.0]",
                "shapes.elbow_bend_deg",
            ),
            (
                "shapes",
                "towel_corner_radius_cm",
                "[-1.0, 2.0]",
                "shapes.towel_corner_radius_cm",
            ),
            ("shapes", "necklines", "{ crew = 0.0 }", "shapes.necklines"),
            (
                "shapes",
                "neck_width_fraction",
                "[0.3, 0.7]",
                "shapes.neck_width_fraction",
            ),
            (
                "shapes",
                "hood_width_fraction",
                "[0.2, 0.5]",
                "shapes.hood_width_fraction",
            ),
            (
                "shapes",
                "square_towel_weight",
                "1.5",
                "shapes.square_towel_weight",
            ),
            (
                "shapes",
                "square_towel_aspect",
                "[1.0, 1.2]",
                "shapes.square_towel_aspect",
            ),
            (
                "shapes",
                "shorts_hem_fraction",
                "[0.4, 0.5]",
                "shapes.shorts_hem_fraction",
            ),
            ("appearance", "palette", "[]", "appearance.palette"),
            (
                "photo",
                "white_balance_gain",
                "[0.1, 1.0]",
                "photo.white_balance_gain",
            ),
            (
                "photo",
                "front_neck_depth_fraction",
                "{ v = [0.5, 2.0] }",
                "photo.front_neck_depth_fraction.v",
            ),
            (
                "photo",
                "neckline_shade",
                "[0.1, 0.8]",
                "photo.neckline_shade",
            ),
            (
                "photo",
                "stitch_inset_cm",
                "[0.1, 1.0]",
                "photo.stitch_inset_cm",
            ),
            (
                "photo",
                "label_probability",
                "1.5",
                "photo.label_probability",
            ),
            (
                "photo",
                "defocus_sigma_px",
                "[2.0, 1.0]",
                "defocus_sigma_px",
            ),
            (
                "photo",
                "chroma_noise_scale_px",
                "[0.0, 4.0]",
                "photo.chroma_noise_scale_px",
            ),
            ("spread.fold_over", "share", "1.5", "spread.fold_over.share"),
            (
                "spread.fold_over",
                "kinds",
                "{ corner = -1.0 }",
                "spread.fold_over.kinds",
            ),
            (
                "spread.fold_over",
                "depth_cm",
                "[0.0, 5.0]",
                "spread.fold_over.depth_cm",
            ),
            (
                "spread.fold_over",
                "tilt_deg",
                "[-90.0, 0.0]",
                "spread.fold_over.tilt_deg",
            ),
            (
                "spread.fold_over",
                "under_share",
                "nan",
                "spread.fold_over.under_share",
            ),
            ("folding", "record_rate_hz", "0.0", "folding.record_rate_hz"),
            ("folding", "retries", "9", "folding.retries"),
            (
                "folding",
                "revise_above_cm",
                "-1.0",
                "folding.revise_above_cm",
            ),
            ("folding", "split", "\"dev\"", "split"),
            ("folding.robot", "reach_cm", "5.0", "folding.robot.reach_cm"),
            (
                "folding.robot",
                "max_extra_substeps",
                "65",
                "folding.robot.max_extra_substeps",
            ),
            (
                "folding.robot",
                "finger_opening_cm",
                "0.0",
                "folding.robot.finger_opening_cm",
            ),
            (
                "folding.robot",
                "grip_force_n",
                "-5.0",
                "folding.robot.grip_force_n",
            ),
            (
                "folding.robot",
                "pad_friction",
                "-0.1",
                "folding.robot.pad_friction",
            ),
            (
                "folding.robot",
                "release_overshoot",
                "-0.5",
                "folding.robot.release_overshoot.towel",
            ),
            (
                "folding.robot",
                "release_overshoot",
                "{ long_sleeved = [0.0, 0.0, 0.9] }",
                "folding.robot.release_overshoot.long_sleeved",
            ),
            (
                "folding.robot",
                "release_overshoot",
                "{ pants = [0.1] }",
                "release_overshoot.pants has 1 values",
            ),
            (
                "folding.robot",
                "positioning_sigma_cm",
                "nan",
                "folding.robot.positioning_sigma_cm",
            ),
            (
                "folding.robot",
                "pinch_depth_cm",
                "0.0",
                "folding.robot.pinch_depth_cm",
            ),
            ("folding.robot", "gripper", "\"three_finger\"", "gripper"),
            // Bases 200 cm beyond the table's near edge (Z = 60) with a 150 cm reach.
            (
                "folding.robot",
                "arm_bases_cm",
                "[[-45.0, 260.0], [45.0, 260.0]]\nreach_cm = 150.0",
                "folding.robot.reach_cm",
            ),
            (
                "folding.robot",
                "gripper_speed_cm_per_s",
                "inf",
                "folding.robot.gripper_speed_cm_per_s",
            ),
            (
                "folding.robot",
                "arm_bases_cm",
                "[[0.0, 70.0], [1e9, 70.0]]",
                "folding.robot.arm_bases_cm[1]",
            ),
        ] {
            let e = error_of(&format!("{MINIMAL}[{table}]\n{key} = {value}\n"));
            assert!(e.contains(field), "{table}.{key} = {value}: {e}");
        }
        assert!(error_of("name = \"x\"\nseed = 1\n[counts.test]\n").contains("counts"));
        assert!(error_of("name = \"a/b\"\nseed = 1\n[counts.test]\ntowel = 1\n").contains("name"));
    }
}
