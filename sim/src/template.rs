//! Parametric garment templates: flat outlines in centimetres with the paper's landmarks at exact
//! vertices (Stria et al. 2014, Fig. 4; names from [`garment::Category`]).
//!
//! Outlines are in the table plane as (X, Z), which the untilted camera shows as image (x, y):
//! canonical pose upright (waist or neck towards −Z, the top of the image), clockwise on the
//! screen, centred near the origin. The default sizes span children's to adult garments that fit
//! the paper's 115×92 cm view (1280×1024 px at 0.09 cm/px); a scenario may draw up to adult XL
//! (a 70 cm wide shirt, 120 cm trousers, a 100 cm wide bath sheet) with a camera that rises to
//! fit them (`camera.max_raise_cm`, `sim/src/sample.rs`); poses vary by sleeve angle and leg spread, and
//! by pose family ([`SleevePose`], [`LegPose`]), each with a weight in the scenario:
//! - sleeves spread (at the `*_sleeve_angle_deg` ranges), down (turned about the shoulder until
//!   the inner cuff corner lies `sleeve_down_gap_cm` beside the body's side: the long sleeve along
//!   the body, the short one dropped onto its side) or, long sleeves only, bent (the forearm turned
//!   up at the elbow, the cloth stretched across the outside of the bend);
//! - pants legs apart (at `pants_leg_spread_deg`) or together (turned in until the hems' inner
//!   corners are `legs_together_gap_cm` apart).
//!
//! Shirts' necks are cut as crew, V or polo necklines or with a hood ([`NecklineKind`], weighted in
//! `necklines`): the silhouette keeps the back neck (the back fills the front's opening) or, with
//! a hood, gains the hood's lobe above it; the deeper front neckline is recorded as the neck's
//! corners and back ([`Neck`]) and drawn by the photo.
//!
//! Towels' corners and shirts' bottom corners may be rounded (`towel_corner_radius_cm`,
//! `hem_corner_radius_cm`; [`GarmentTemplate::with_rounded_corners`]): the landmark is then the
//! arc's middle, the point of the cloth nearest the sharp corner, where a hand or a gripper
//! takes the corner.
//!
//! A pose family keeps the landmarks' definitions (Fig. 4): a sleeve's landmarks are its
//! shoulder, its cuff's two corners and its armpit whatever its pose, and an elbow adds outline
//! vertices but no landmark. Poses that lay cloth over cloth (a corner or a cuff turned over, a
//! sleeve across the body) are drawn by the spread, on the meshed template (`crate::fold_over`).
//!
//! Cost: building an outline is O(vertices).

use std::f64::consts::{PI, TAU};

use garment::Category;
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::geometry::{Bounds, dist, lerp, mid, turned_about};

/// A closed interval to sample from; written `[min, max]` in files.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "[f64; 2]", into = "[f64; 2]")]
pub struct Range {
    pub min: f64,
    pub max: f64,
}

impl TryFrom<[f64; 2]> for Range {
    type Error = String;

    fn try_from([min, max]: [f64; 2]) -> Result<Self, String> {
        if !(min.is_finite() && max.is_finite()) {
            return Err(format!("the range [{min}, {max}] is not finite"));
        }
        if min > max {
            return Err(format!("the range [{min}, {max}] has min > max"));
        }
        Ok(Self { min, max })
    }
}

impl From<Range> for [f64; 2] {
    fn from(r: Range) -> Self {
        [r.min, r.max]
    }
}

impl Range {
    pub const fn new(min: f64, max: f64) -> Self {
        Self { min, max }
    }

    pub fn sample(&self, rng: &mut impl Rng) -> f64 {
        if self.max > self.min {
            rng.random_range(self.min..=self.max)
        } else {
            self.min
        }
    }

    pub fn contains(&self, v: f64) -> bool {
        (self.min..=self.max).contains(&v)
    }
}

/// The largest aspect a square towel is drawn with: below `garment::SQUARE_TOWEL_MAX_ASPECT`,
/// under which scoring takes a towel as square, by the few per cent a spread changes a side.
pub const MAX_SQUARE_TOWEL_ASPECT: f64 = 1.05;

const _: () = assert!(MAX_SQUARE_TOWEL_ASPECT < garment::SQUARE_TOWEL_MAX_ASPECT);

/// Size and pose ranges of every category, in cm and degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ShapeRanges {
    pub towel_short_side_cm: Range,
    /// Long side over short side: clearly rectangular, as the towel model's height > width
    /// condition needs to tell the sides apart.
    pub towel_aspect: Range,
    /// The share of towels that are square (0 to 1; 0: long towels only), a face cloth or a
    /// square kitchen towel. A square towel's corners are labelled only up to a quarter turn
    /// (`garment::equivalent_labelings_of`), so its aspect stays below
    /// `garment::SQUARE_TOWEL_MAX_ASPECT`.
    pub square_towel_weight: f64,
    /// A square towel's long side over its short side.
    pub square_towel_aspect: Range,
    pub pants_waist_cm: Range,
    pub pants_length_cm: Range,
    pub pants_crotch_depth_fraction: Range,
    pub pants_hem_fraction: Range,
    pub pants_leg_spread_deg: Range,
    /// The share of pants that are shorts (0 to 1; 0: trousers only). Shorts have the waist and
    /// leg spread of the trousers' ranges and their own rise, inseam and hem.
    pub shorts_weight: f64,
    /// Waist to crotch, cm.
    pub shorts_rise_cm: Range,
    /// A leg's length from the crotch's level to its hem, along the leg, cm.
    pub shorts_inseam_cm: Range,
    /// A leg opening over the waist width (below one half, so the legs stay apart at the inseam).
    pub shorts_hem_fraction: Range,
    pub shirt_body_width_cm: Range,
    pub shirt_body_length_fraction: Range,
    /// How far a short sleeve's inner cuff corner reaches beyond the body side, over the body
    /// width.
    pub short_sleeve_overhang_fraction: Range,
    /// A long sleeve's top edge (shoulder → outer cuff corner) over the body length.
    pub long_sleeve_fraction: Range,
    pub short_sleeve_angle_deg: Range,
    pub long_sleeve_angle_deg: Range,
    /// The weights of the short sleeves' pose families.
    pub short_sleeve_poses: ShortSleevePoses,
    /// The weights of the long sleeves' pose families.
    pub long_sleeve_poses: LongSleevePoses,
    /// A sleeve down: the gap between the body's side and the inner cuff corner, cm.
    pub sleeve_down_gap_cm: Range,
    /// A bent long sleeve: the elbow's place along the sleeve, from the armpit's level to the
    /// cuff, as a share of that length.
    pub elbow_position_fraction: Range,
    /// A bent long sleeve: the forearm's turn up, away from the body, at the elbow, degrees.
    pub elbow_bend_deg: Range,
    /// The weights of the pants legs' pose families.
    pub leg_poses: LegPoses,
    /// Legs together: the gap between the two hems' inner corners, cm.
    pub legs_together_gap_cm: Range,
    /// The radius of a towel's rounded corners, cm ([0, 0]: square corners).
    pub towel_corner_radius_cm: Range,
    /// The radius of a shirt's rounded bottom corners, cm ([0, 0]: square corners).
    pub hem_corner_radius_cm: Range,
    /// The weights of the shirts' necklines.
    pub necklines: NecklineKinds,
    /// The neck's width between the shoulder seams' inner ends, over the body width.
    pub neck_width_fraction: Range,
    /// A hood laid flat above the neck: its height above the neck seam, over the body width.
    pub hood_height_fraction: Range,
    /// A hood's widest extent, over the body width (more than the neck's width).
    pub hood_width_fraction: Range,
}

/// The least gap between the body's side and a sleeve's inner cuff corner, cm: the smallest
/// `sleeve_down_gap_cm` a scenario may set.
pub const MIN_INNER_CUFF_GAP_CM: f64 = 0.5;

/// Weights of a garment part's families (its poses, a shirt's necklines): non-negative, not all
/// zero, used in proportion. A family left out of a scenario's table weighs 0; a table left out
/// is the first family alone.
pub trait FamilyWeights {
    /// The weights, in the order of the families' enum.
    fn weights(&self) -> Vec<f64>;
}

/// Draws a family's index by its weight; no draw when one family has all the weight, so a
/// scenario of one family draws as it did before families existed.
pub(crate) fn draw_family(weights: &[f64], rng: &mut impl Rng) -> usize {
    if weights.iter().filter(|&&w| w > 0.0).count() <= 1 {
        return weights.iter().position(|&w| w > 0.0).unwrap_or(0);
    }
    let mut u = rng.random_range(0.0..weights.iter().sum::<f64>());
    for (k, &w) in weights.iter().enumerate() {
        if u < w {
            return k;
        }
        u -= w;
    }
    weights.iter().rposition(|&w| w > 0.0).unwrap_or(0)
}

/// The weights of [`SleevePose::Spread`] and [`SleevePose::Down`] for short sleeves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShortSleevePoses {
    #[serde(default)]
    pub spread: f64,
    #[serde(default)]
    pub down: f64,
}

impl FamilyWeights for ShortSleevePoses {
    fn weights(&self) -> Vec<f64> {
        vec![self.spread, self.down]
    }
}

/// The weights of every [`SleevePose`] for long sleeves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LongSleevePoses {
    #[serde(default)]
    pub spread: f64,
    #[serde(default)]
    pub down: f64,
    #[serde(default)]
    pub bent: f64,
}

impl FamilyWeights for LongSleevePoses {
    fn weights(&self) -> Vec<f64> {
        vec![self.spread, self.down, self.bent]
    }
}

/// The weights of every [`LegPose`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LegPoses {
    #[serde(default)]
    pub apart: f64,
    #[serde(default)]
    pub together: f64,
}

impl FamilyWeights for LegPoses {
    fn weights(&self) -> Vec<f64> {
        vec![self.apart, self.together]
    }
}

/// How a shirt's sleeves lie (both alike: the outline is mirror-symmetric).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SleevePose {
    Spread,
    Down,
    Bent,
}

impl SleevePose {
    /// In the order of [`LongSleevePoses::weights`] (short sleeves have the first two).
    pub const ALL: [Self; 3] = [Self::Spread, Self::Down, Self::Bent];
}

/// How a pair of pants' legs lie.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LegPose {
    Apart,
    Together,
}

impl LegPose {
    /// In the order of [`LegPoses::weights`].
    pub const ALL: [Self; 2] = [Self::Apart, Self::Together];
}

/// How a shirt's neck is cut. Lying face up, the back fills the front's opening, so the
/// silhouette's neckline is the back neck, a shallow dip, whatever the kind, and the kind shows
/// inside the silhouette: the front neckline, deeper than the back (a crew's round, a V's
/// straight sides, a polo's short opening under a collar lying flat about the neck and a
/// buttoned placket), drawn by the photo (`sim/src/photo.rs`). A hood laid flat above the neck
/// also changes the silhouette: a lobe between the shoulders.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NecklineKind {
    Crew,
    V,
    Polo,
    Hood,
}

impl NecklineKind {
    /// In the order of [`NecklineKinds::weights`].
    pub const ALL: [Self; 4] = [Self::Crew, Self::V, Self::Polo, Self::Hood];
}

/// The weights of every [`NecklineKind`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NecklineKinds {
    #[serde(default)]
    pub crew: f64,
    #[serde(default)]
    pub v: f64,
    #[serde(default)]
    pub polo: f64,
    #[serde(default)]
    pub hood: f64,
}

impl FamilyWeights for NecklineKinds {
    fn weights(&self) -> Vec<f64> {
        vec![self.crew, self.v, self.polo, self.hood]
    }
}

impl Default for ShapeRanges {
    fn default() -> Self {
        Self {
            // Hand towel to a small bath towel.
            towel_short_side_cm: Range::new(30.0, 50.0),
            towel_aspect: Range::new(1.25, 1.8),
            square_towel_weight: 0.0,
            square_towel_aspect: Range::new(1.0, 1.04),
            pants_waist_cm: Range::new(26.0, 42.0),
            pants_length_cm: Range::new(55.0, 82.0),
            pants_crotch_depth_fraction: Range::new(0.28, 0.36),
            pants_hem_fraction: Range::new(0.38, 0.5),
            pants_leg_spread_deg: Range::new(2.0, 14.0),
            shorts_weight: 0.0,
            // Children's to adult shorts laid flat: rise 22-32 cm, from briefs to knee length.
            shorts_rise_cm: Range::new(22.0, 32.0),
            shorts_inseam_cm: Range::new(6.0, 26.0),
            shorts_hem_fraction: Range::new(0.4, 0.48),
            shirt_body_width_cm: Range::new(32.0, 50.0),
            shirt_body_length_fraction: Range::new(1.25, 1.45),
            short_sleeve_overhang_fraction: Range::new(0.12, 0.3),
            long_sleeve_fraction: Range::new(0.85, 1.1),
            short_sleeve_angle_deg: Range::new(15.0, 35.0),
            long_sleeve_angle_deg: Range::new(55.0, 75.0),
            short_sleeve_poses: ShortSleevePoses {
                spread: 1.0,
                down: 0.0,
            },
            long_sleeve_poses: LongSleevePoses {
                spread: 1.0,
                down: 0.0,
                bent: 0.0,
            },
            sleeve_down_gap_cm: Range::new(1.0, 4.0),
            elbow_position_fraction: Range::new(0.4, 0.6),
            elbow_bend_deg: Range::new(20.0, 70.0),
            leg_poses: LegPoses {
                apart: 1.0,
                together: 0.0,
            },
            legs_together_gap_cm: Range::new(1.0, 4.0),
            towel_corner_radius_cm: Range::new(0.0, 0.0),
            hem_corner_radius_cm: Range::new(0.0, 0.0),
            necklines: NecklineKinds {
                crew: 1.0,
                v: 0.0,
                polo: 0.0,
                hood: 0.0,
            },
            neck_width_fraction: Range::new(
                DEFAULT_NECK_WIDTH_FRACTION,
                DEFAULT_NECK_WIDTH_FRACTION,
            ),
            // An adult hood laid flat is some 30 cm high and 28 wide on a 50 cm body.
            hood_height_fraction: Range::new(0.5, 0.7),
            hood_width_fraction: Range::new(0.5, 0.65),
        }
    }
}

/// A shirt's neck width over its body width unless a scenario draws it.
pub const DEFAULT_NECK_WIDTH_FRACTION: f64 = 0.38;

/// Where a garment lies: rotation about the template origin (clockwise on the screen), then an
/// offset on the table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Placement {
    pub rotation_rad: f64,
    pub offset_cm: [f64; 2],
}

impl Placement {
    /// A template-frame point (X, Z) where it lies on the table.
    pub fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.rotation_rad.sin_cos();
        [
            c * p[0] - s * p[1] + self.offset_cm[0],
            s * p[0] + c * p[1] + self.offset_cm[1],
        ]
    }
}

/// A garment's flat outline and where its landmarks are on it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GarmentTemplate {
    pub category: Category,
    /// Closed outline, clockwise on the screen, (X, Z) in cm.
    pub outline_cm: Vec<[f64; 2]>,
    /// The outline vertex of each landmark, in landmark order.
    pub landmark_vertices: Vec<usize>,
    /// A shirt's neck; `None` for towels and pants.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neck: Option<Neck>,
}

/// Where a shirt's neck lies on its outline: the kind, the two neck corners (the shoulder seams'
/// inner ends, outline vertices) and the middle of the back neck between them (on the outline,
/// or under a hood at the corners' level). What the front neckline looks like follows from
/// these (`sim/src/photo.rs`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Neck {
    pub kind: NecklineKind,
    pub left_corner_cm: [f64; 2],
    pub right_corner_cm: [f64; 2],
    pub back_centre_cm: [f64; 2],
}

impl Neck {
    fn mapped(&self, f: impl Fn([f64; 2]) -> [f64; 2]) -> Self {
        Self {
            kind: self.kind,
            left_corner_cm: f(self.left_corner_cm),
            right_corner_cm: f(self.right_corner_cm),
            back_centre_cm: f(self.back_centre_cm),
        }
    }
}

impl GarmentTemplate {
    /// The landmarks' positions, in landmark order.
    pub fn landmarks_cm(&self) -> Vec<[f64; 2]> {
        self.landmark_vertices
            .iter()
            .map(|&i| self.outline_cm[i])
            .collect()
    }

    /// The template rotated by `angle_rad` (clockwise on the screen) about the origin, then
    /// moved by `offset_cm`.
    pub fn placed(&self, angle_rad: f64, offset_cm: [f64; 2]) -> Self {
        let placement = Placement {
            rotation_rad: angle_rad,
            offset_cm,
        };
        Self {
            category: self.category,
            outline_cm: self
                .outline_cm
                .iter()
                .map(|&p| placement.apply(p))
                .collect(),
            landmark_vertices: self.landmark_vertices.clone(),
            neck: self.neck.map(|n| n.mapped(|p| placement.apply(p))),
        }
    }

    /// The outline's bounding box.
    pub fn bounds(&self) -> Bounds {
        Bounds::of(&self.outline_cm).expect("an outline has vertices")
    }

    /// Twice the signed area, positive when clockwise on the screen.
    pub fn doubled_signed_area(&self) -> f64 {
        let p = &self.outline_cm;
        (0..p.len())
            .map(|i| {
                let (a, b) = (p[i], p[(i + 1) % p.len()]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum()
    }

    /// Samples a template of `category` from the ranges.
    pub fn sample(category: Category, ranges: &ShapeRanges, rng: &mut impl Rng) -> Self {
        match category {
            Category::Towel => {
                // Drawn only when square towels can occur, so long-only ranges draw as they
                // always have.
                let square = ranges.square_towel_weight > 0.0
                    && rng.random_bool(ranges.square_towel_weight.min(1.0));
                let short = ranges.towel_short_side_cm.sample(rng);
                let aspect = if square {
                    ranges.square_towel_aspect
                } else {
                    ranges.towel_aspect
                };
                let towel = towel(short, short * aspect.sample(rng));
                rounded_at(towel, &[0, 1, 2, 3], ranges.towel_corner_radius_cm, rng)
            }
            Category::Pants => {
                // Drawn only when shorts can occur, so trousers-only ranges draw as they always have.
                let shorts =
                    ranges.shorts_weight > 0.0 && rng.random_bool(ranges.shorts_weight.min(1.0));
                let waist = ranges.pants_waist_cm.sample(rng);
                let (length, crotch_depth, hem) = if shorts {
                    let rise = ranges.shorts_rise_cm.sample(rng);
                    let inseam = ranges.shorts_inseam_cm.sample(rng);
                    (
                        rise + inseam,
                        rise,
                        ranges.shorts_hem_fraction.sample(rng) * waist,
                    )
                } else {
                    let length = ranges.pants_length_cm.sample(rng);
                    (
                        length,
                        ranges.pants_crotch_depth_fraction.sample(rng) * length,
                        ranges.pants_hem_fraction.sample(rng) * waist,
                    )
                };
                let spread_rad = match LegPose::ALL[draw_family(&ranges.leg_poses.weights(), rng)] {
                    LegPose::Apart => ranges.pants_leg_spread_deg.sample(rng).to_radians(),
                    LegPose::Together => legs_together_spread_rad(
                        waist,
                        length - crotch_depth,
                        hem,
                        ranges.legs_together_gap_cm.sample(rng),
                    ),
                };
                pants(waist, length, crotch_depth, hem, spread_rad)
            }
            Category::ShortSleeved | Category::LongSleeved => {
                let pose = if category == Category::LongSleeved {
                    SleevePose::ALL[draw_family(&ranges.long_sleeve_poses.weights(), rng)]
                } else {
                    SleevePose::ALL[draw_family(&ranges.short_sleeve_poses.weights(), rng)]
                };
                let body_width = ranges.shirt_body_width_cm.sample(rng);
                let body_length = ranges.shirt_body_length_fraction.sample(rng) * body_width;
                let (angle, cuff, sleeve_length) = if category == Category::LongSleeved {
                    let angle = ranges.long_sleeve_angle_deg.sample(rng).to_radians();
                    (
                        angle,
                        0.2 * body_width,
                        ranges.long_sleeve_fraction.sample(rng) * body_length,
                    )
                } else {
                    // The top edge that puts the inner cuff corner `overhang` beyond the side.
                    let angle = ranges.short_sleeve_angle_deg.sample(rng).to_radians();
                    let cuff = 0.34 * body_width;
                    let overhang = ranges.short_sleeve_overhang_fraction.sample(rng) * body_width;
                    (angle, cuff, (overhang + cuff * angle.sin()) / angle.cos())
                };
                let mut sleeve = Sleeve::straight(sleeve_length, angle, cuff);
                // However it lies, the inner cuff corner stays outside the body's side: a long
                // sleeve as short and as steep as a scenario allows would put it inside.
                sleeve.angle_rad = sleeve
                    .angle_rad
                    .min(sleeve.angle_for_inner_cuff_gap(MIN_INNER_CUFF_GAP_CM));
                match pose {
                    SleevePose::Spread => {}
                    SleevePose::Down => {
                        // Turned down about the shoulder from its spread angle, never up.
                        let down =
                            sleeve.angle_for_inner_cuff_gap(ranges.sleeve_down_gap_cm.sample(rng));
                        sleeve.angle_rad = sleeve.angle_rad.max(down);
                    }
                    SleevePose::Bent => {
                        sleeve.elbow = Some(Elbow {
                            position_fraction: ranges.elbow_position_fraction.sample(rng),
                            bend_rad: ranges.elbow_bend_deg.sample(rng).to_radians(),
                        });
                    }
                }
                let kind = NecklineKind::ALL[draw_family(&ranges.necklines.weights(), rng)];
                let neck = NeckCut {
                    kind,
                    width_fraction: ranges.neck_width_fraction.sample(rng),
                    hood: (kind == NecklineKind::Hood).then(|| Hood {
                        height_fraction: ranges.hood_height_fraction.sample(rng),
                        width_fraction: ranges.hood_width_fraction.sample(rng),
                    }),
                };
                let shirt = shirt(category, body_width, body_length, sleeve, neck);
                let bottom = ["right_bottom", "left_bottom"]
                    .map(|n| category.landmark_index(n).expect("shirt landmark"));
                rounded_at(shirt, &bottom, ranges.hem_corner_radius_cm, rng)
            }
        }
    }
}

/// `template` with the corners of the landmarks `landmarks` (indices in landmark order) rounded
/// at a radius drawn from `radius_cm`; drawn only when the range allows a radius above 0, so a
/// scenario of square corners draws as it did before.
fn rounded_at(
    template: GarmentTemplate,
    landmarks: &[usize],
    radius_cm: Range,
    rng: &mut impl Rng,
) -> GarmentTemplate {
    if radius_cm.max <= 0.0 {
        return template;
    }
    template.with_rounded_corners(landmarks, radius_cm.sample(rng))
}

/// Outline points along a rounded corner: at most this far apart, cm (below the finest
/// particle spacing a scenario uses, so the cloth follows the arc).
const ARC_STEP_CM: f64 = 1.0;

/// A rounded corner takes at most this share of each edge beside it.
pub const MAX_ROUNDED_EDGE_SHARE: f64 = 0.45;

impl GarmentTemplate {
    /// The template with the corners of the landmarks `landmarks` (indices in landmark order)
    /// rounded: each corner vertex replaced by a circular arc of radius `radius_cm` tangent to
    /// both edges beside it (smaller where the edges are too short for it: the arc takes at most
    /// [`MAX_ROUNDED_EDGE_SHARE`] of each), and the landmark moved to the arc's middle, the
    /// point of the rounded outline nearest the sharp corner: where the cloth is that a hand or
    /// a gripper takes for the corner. The landmark then lies r·(1/sin(θ/2) − 1) inside the
    /// corner of inner angle θ. Reflex corners are left sharp.
    pub fn with_rounded_corners(&self, landmarks: &[usize], radius_cm: f64) -> Self {
        let n = self.outline_cm.len();
        let rounded: Vec<usize> = landmarks
            .iter()
            .map(|&l| self.landmark_vertices[l])
            .collect();
        let mut outline = Vec::with_capacity(n + 16 * rounded.len());
        // The outline index each old vertex (or its arc's middle) has in the new outline.
        let mut new_index = vec![0; n];
        for (i, &corner) in self.outline_cm.iter().enumerate() {
            let (prev, next) = (
                self.outline_cm[(i + n - 1) % n],
                self.outline_cm[(i + 1) % n],
            );
            let arc = rounded
                .contains(&i)
                .then(|| corner_arc(prev, corner, next, radius_cm))
                .flatten();
            match arc {
                Some(points) => {
                    new_index[i] = outline.len() + points.len() / 2;
                    outline.extend(points);
                }
                None => {
                    new_index[i] = outline.len();
                    outline.push(corner);
                }
            }
        }
        Self {
            category: self.category,
            outline_cm: outline,
            landmark_vertices: self
                .landmark_vertices
                .iter()
                .map(|&v| new_index[v])
                .collect(),
            neck: self.neck,
        }
    }
}

/// The arc that rounds the convex corner `corner` between the edges from `prev` and to `next`
/// at radius `radius_cm`, an odd number of points from tangent point to tangent point (the
/// middle one on the corner's bisector); `None` for a reflex or straight corner or no radius.
fn corner_arc(
    prev: [f64; 2],
    corner: [f64; 2],
    next: [f64; 2],
    radius_cm: f64,
) -> Option<Vec<[f64; 2]>> {
    let (to_prev, to_next) = (dist(corner, prev), dist(corner, next));
    let u = [
        (prev[0] - corner[0]) / to_prev,
        (prev[1] - corner[1]) / to_prev,
    ];
    let v = [
        (next[0] - corner[0]) / to_next,
        (next[1] - corner[1]) / to_next,
    ];
    // A clockwise outline on the screen (y down) turns right at its convex corners.
    let turn = (corner[0] - prev[0]) * (next[1] - corner[1])
        - (corner[1] - prev[1]) * (next[0] - corner[0]);
    let angle = (u[0] * v[0] + u[1] * v[1]).clamp(-1.0, 1.0).acos();
    if turn <= 0.0 || radius_cm <= 0.0 || angle < 1e-6 {
        return None;
    }
    let half = angle / 2.0;
    // The tangent points lie r / tan(θ/2) from the corner along each edge.
    let reach = (radius_cm / half.tan()).min(MAX_ROUNDED_EDGE_SHARE * to_prev.min(to_next));
    let radius = reach * half.tan();
    let bisector = mid(u, v);
    let centre_distance = radius / half.sin() / dist(bisector, [0.0, 0.0]);
    let centre = [
        corner[0] + bisector[0] * centre_distance,
        corner[1] + bisector[1] * centre_distance,
    ];
    // From the tangent point on the edge from `prev` to the one on the edge to `next`, the
    // short way round (the arc turns by π − θ < π).
    let heading = |p: [f64; 2]| (p[1] - centre[1]).atan2(p[0] - centre[0]);
    let start = heading(lerp(corner, prev, reach / to_prev));
    let end = heading(lerp(corner, next, reach / to_next));
    let sweep = (end - start + PI).rem_euclid(TAU) - PI;
    let steps = ((sweep.abs() * radius / ARC_STEP_CM).ceil() as usize).max(2);
    let steps = steps + steps % 2;
    Some(
        (0..=steps)
            .map(|k| {
                let a = start + sweep * k as f64 / steps as f64;
                [centre[0] + radius * a.cos(), centre[1] + radius * a.sin()]
            })
            .collect(),
    )
}

/// A `width`×`height` rectangle, corners as landmarks.
pub fn towel(width_cm: f64, height_cm: f64) -> GarmentTemplate {
    let (w, h) = (width_cm / 2.0, height_cm / 2.0);
    GarmentTemplate {
        category: Category::Towel,
        outline_cm: vec![[-w, -h], [w, -h], [w, h], [-w, h]],
        landmark_vertices: vec![0, 1, 2, 3],
        neck: None,
    }
}

/// Pants: waist at Z = −length/2, each leg turned outwards by `spread_rad` about its top.
pub fn pants(
    waist_cm: f64,
    length_cm: f64,
    crotch_depth_cm: f64,
    hem_cm: f64,
    spread_rad: f64,
) -> GarmentTemplate {
    let top = -length_cm / 2.0;
    let leg_top = [waist_cm / 4.0, top + crotch_depth_cm];
    let leg = length_cm - crotch_depth_cm;
    let (s, c) = spread_rad.sin_cos();
    let hem_centre = [leg_top[0] + leg * s, leg_top[1] + leg * c];
    let half = hem_cm / 2.0;
    let hem_outer = [hem_centre[0] + half * c, hem_centre[1] - half * s];
    let hem_inner = [hem_centre[0] - half * c, hem_centre[1] + half * s];
    let mirror = |p: [f64; 2]| [-p[0], p[1]];
    GarmentTemplate {
        category: Category::Pants,
        outline_cm: vec![
            [-waist_cm / 2.0, top],
            [waist_cm / 2.0, top],
            hem_outer,
            hem_inner,
            [0.0, top + crotch_depth_cm],
            mirror(hem_inner),
            mirror(hem_outer),
        ],
        landmark_vertices: (0..7).collect(),
        neck: None,
    }
}

/// The spread that lays pants' hems' inner corners `gap_cm` apart: each leg of length `leg_cm`
/// (crotch level to hem) turned about its top, a quarter of the waist out, where its hem of
/// width `hem_cm` has its inner corner at x = waist/4 + leg·sin σ − (hem/2)·cos σ = gap/2.
pub fn legs_together_spread_rad(waist_cm: f64, leg_cm: f64, hem_cm: f64, gap_cm: f64) -> f64 {
    let half_hem = hem_cm / 2.0;
    // leg·sin σ − h·cos σ = r·sin(σ − ψ) with r = |(leg, h)| and ψ = atan2(h, leg).
    let r = leg_cm.hypot(half_hem);
    let psi = half_hem.atan2(leg_cm);
    psi + ((gap_cm / 2.0 - waist_cm / 4.0) / r)
        .clamp(-1.0, 1.0)
        .asin()
}

/// A shirt's sleeve: its top edge runs `length_cm` from the shoulder at `angle_rad` below the
/// horizontal, its cuff of `cuff_cm` is perpendicular to it, and its underarm runs from the inner
/// cuff corner back to the armpit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sleeve {
    pub length_cm: f64,
    pub angle_rad: f64,
    pub cuff_cm: f64,
    /// A bent sleeve's elbow; `None`: straight.
    pub elbow: Option<Elbow>,
}

/// Where a sleeve bends and by how much.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Elbow {
    /// The elbow's place along the sleeve, from the armpit's level (its projection on the top
    /// edge) to the cuff, as a share of that length (0 to 1).
    pub position_fraction: f64,
    /// The forearm's turn about the elbow's point on the top edge, up (towards the top edge's
    /// side, away from the body).
    pub bend_rad: f64,
}

impl Sleeve {
    /// A straight sleeve.
    pub const fn straight(length_cm: f64, angle_rad: f64, cuff_cm: f64) -> Self {
        Self {
            length_cm,
            angle_rad,
            cuff_cm,
            elbow: None,
        }
    }

    /// The angle below the horizontal at which the straight sleeve's inner cuff corner lies
    /// `gap_cm` outside the body's side: the shoulder sits on the side, so the corner's offset
    /// from it is length·cos θ − cuff·sin θ = r·cos(θ + φ) with r = |(length, cuff)| and
    /// φ = atan2(cuff, length).
    pub fn angle_for_inner_cuff_gap(&self, gap_cm: f64) -> f64 {
        let r = self.length_cm.hypot(self.cuff_cm);
        let phi = self.cuff_cm.atan2(self.length_cm);
        (gap_cm / r).clamp(-1.0, 1.0).acos() - phi
    }
}

/// How a shirt's neck is cut: its kind, its width over the body width and, for a hood, the
/// hood's size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NeckCut {
    pub kind: NecklineKind,
    pub width_fraction: f64,
    /// The hood laid flat above the neck; `Some` exactly for [`NecklineKind::Hood`].
    pub hood: Option<Hood>,
}

impl NeckCut {
    /// A crew neck of the default width.
    pub const CREW: Self = Self {
        kind: NecklineKind::Crew,
        width_fraction: DEFAULT_NECK_WIDTH_FRACTION,
        hood: None,
    };
}

/// A hood laid flat above the neck, sizes over the body width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hood {
    /// From the neck seam (the corners' level) to the hood's top.
    pub height_fraction: f64,
    /// The hood's widest extent; at least [`MIN_HOOD_OVER_NECK`] times the neck's width.
    pub width_fraction: f64,
}

/// The least ratio of a hood's width to the neck's: the hood's outline leaves the neck corners
/// outwards.
pub const MIN_HOOD_OVER_NECK: f64 = 1.1;

/// Outline points along a hood's crown, odd so that one lies at its top.
const HOOD_CROWN_POINTS: usize = 21;

/// A hood's crown, the rounded part above its straight sides, as a share of its height.
pub const HOOD_TOP_SHARE: f64 = 0.6;

/// A shirt with two mirrored sleeves and a neck cut by `neck`: a shallow curved back neck (0.07
/// of the body wide deep) or a hood laid flat above it: straight sides widening from the neck
/// corners to the hood's half-width, under a crown that is the upper half of an ellipse
/// [`HOOD_TOP_SHARE`] of the hood's height high.
pub fn shirt(
    category: Category,
    body_width_cm: f64,
    body_length_cm: f64,
    sleeve: Sleeve,
    neck: NeckCut,
) -> GarmentTemplate {
    let top = -body_length_cm / 2.0;
    let half = body_width_cm / 2.0;
    let neck_half = neck.width_fraction / 2.0 * body_width_cm;
    // The silhouette's neckline is the back neck, a shallow dip.
    let neck_depth = 0.07 * body_width_cm;
    let shoulder_drop = 0.07 * body_width_cm;
    let armhole = 0.5 * body_width_cm;
    let shoulder = [half, top + shoulder_drop];
    let armpit = [half, shoulder[1] + armhole];
    let bottom = [half, top + body_length_cm];
    let (s, c) = sleeve.angle_rad.sin_cos();
    let outer = [
        shoulder[0] + sleeve.length_cm * c,
        shoulder[1] + sleeve.length_cm * s,
    ];
    let inner = [outer[0] - sleeve.cuff_cm * s, outer[1] + sleeve.cuff_cm * c];
    // The right half from the shoulder to the bottom corner, landmarks flagged; the left half is
    // its mirror image, in reverse.
    let mut right: Vec<([f64; 2], bool)> = vec![(shoulder, true)];
    match sleeve.elbow {
        None => right.extend([(outer, true), (inner, true)]),
        Some(elbow) => {
            // Between the armpit's level along the sleeve and the cuff, so that the top edge's
            // normal through the elbow meets the underarm.
            let armpit_along = ((armpit[0] - shoulder[0]) * c + (armpit[1] - shoulder[1]) * s)
                .clamp(0.0, sleeve.length_cm);
            let a = armpit_along + elbow.position_fraction * (sleeve.length_cm - armpit_along);
            let elbow_top = [shoulder[0] + a * c, shoulder[1] + a * s];
            // The underarm's point across from the elbow: on the armpit → inner cuff edge,
            // where the top edge's normal through the elbow meets it.
            let along = |p: [f64; 2]| (p[0] - elbow_top[0]) * c + (p[1] - elbow_top[1]) * s;
            let t = along(armpit) / (along(armpit) - along(inner));
            let elbow_under = [
                armpit[0] + t * (inner[0] - armpit[0]),
                armpit[1] + t * (inner[1] - armpit[1]),
            ];
            // Up, away from the body: towards the top edge's side, counter-clockwise on the
            // screen for the right sleeve.
            let turn = |p| turned_about(p, elbow_top, -elbow.bend_rad);
            right.extend([
                (elbow_top, false),
                (turn(outer), true),
                (turn(inner), true),
                (turn(elbow_under), false),
                (elbow_under, false),
            ]);
        }
    }
    right.extend([(armpit, true), (bottom, true)]);
    let mirror = |p: [f64; 2]| [-p[0], p[1]];
    let mut outline = vec![mirror(shoulder)];
    let mut landmark_vertices = vec![0];
    let back_centre = match neck.hood {
        None => {
            const NECK_POINTS: usize = 9;
            for k in 0..NECK_POINTS {
                // A parabola through both neck corners, `neck_depth` deep in the middle.
                let u = 2.0 * k as f64 / (NECK_POINTS - 1) as f64 - 1.0;
                outline.push([neck_half * u, top + neck_depth * (1.0 - u * u)]);
            }
            [0.0, top + neck_depth]
        }
        Some(hood) => {
            outline.extend(hood_arc(neck_half, top, body_width_cm, hood));
            [0.0, top]
        }
    };
    let left = right[1..]
        .iter()
        .rev()
        .map(|&(p, landmark)| (mirror(p), landmark));
    for (p, landmark) in right.iter().copied().chain(left) {
        if landmark {
            landmark_vertices.push(outline.len());
        }
        outline.push(p);
    }
    GarmentTemplate {
        category,
        outline_cm: outline,
        landmark_vertices,
        neck: Some(Neck {
            kind: neck.kind,
            left_corner_cm: [-neck_half, top],
            right_corner_cm: [neck_half, top],
            back_centre_cm: back_centre,
        }),
    }
}

/// A hood's outline from the left neck corner (−`neck_half`, `top`) over the top to the right
/// one, corners included, the shape of a hood laid flat: its sides widen straight from the neck
/// corners to the hood's half-width a, and its top is the upper half of an ellipse of half-width
/// a and half-height [`HOOD_TOP_SHARE`] of the hood's height, whose top lies the hood's height
/// above the corners.
fn hood_arc(neck_half: f64, top: f64, body_width_cm: f64, hood: Hood) -> Vec<[f64; 2]> {
    let a = (hood.width_fraction / 2.0 * body_width_cm).max(MIN_HOOD_OVER_NECK * neck_half);
    let height = hood.height_fraction * body_width_cm;
    let crown = HOOD_TOP_SHARE * height;
    // Where the sides reach the full width (image y points down: up is −y).
    let sides_top = top - (height - crown);
    let mut outline = vec![[-neck_half, top]];
    // φ from π (the left end) through 3π/2 (the top) to 2π (the right end).
    outline.extend((0..HOOD_CROWN_POINTS).map(|k| {
        let phi = PI * (1.0 + k as f64 / (HOOD_CROWN_POINTS - 1) as f64);
        [a * phi.cos(), sides_top + crown * phi.sin()]
    }));
    outline.push([neck_half, top]);
    outline
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::dist;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use std::f64::consts::PI;

    fn segments_cross(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
        let orient = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
            (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
        };
        let (d1, d2) = (orient(c, d, a), orient(c, d, b));
        let (d3, d4) = (orient(a, b, c), orient(a, b, d));
        d1 * d2 < 0.0 && d3 * d4 < 0.0
    }

    /// The default ranges with half the pants shorts, at the widest leg spread and leg opening
    /// a scenario may set.
    fn ranges_with_shorts() -> ShapeRanges {
        ShapeRanges {
            shorts_weight: 0.5,
            shorts_inseam_cm: Range::new(2.0, 40.0),
            shorts_hem_fraction: Range::new(0.25, 0.49),
            pants_leg_spread_deg: Range::new(0.0, 30.0),
            ..ShapeRanges::default()
        }
    }

    /// Every pose family in equal shares, at the widest ranges a scenario may set.
    fn ranges_with_every_pose() -> ShapeRanges {
        ShapeRanges {
            short_sleeve_poses: ShortSleevePoses {
                spread: 1.0,
                down: 1.0,
            },
            long_sleeve_poses: LongSleevePoses {
                spread: 1.0,
                down: 1.0,
                bent: 1.0,
            },
            leg_poses: LegPoses {
                apart: 1.0,
                together: 1.0,
            },
            long_sleeve_angle_deg: Range::new(20.0, 85.0),
            long_sleeve_fraction: Range::new(0.6, 1.3),
            sleeve_down_gap_cm: Range::new(0.5, 10.0),
            elbow_position_fraction: Range::new(0.1, 0.9),
            elbow_bend_deg: Range::new(0.0, 90.0),
            legs_together_gap_cm: Range::new(0.5, 10.0),
            towel_corner_radius_cm: Range::new(0.0, 10.0),
            hem_corner_radius_cm: Range::new(0.0, 10.0),
            necklines: NecklineKinds {
                crew: 1.0,
                v: 1.0,
                polo: 1.0,
                hood: 1.0,
            },
            neck_width_fraction: Range::new(0.25, 0.5),
            hood_height_fraction: Range::new(0.2, 1.0),
            hood_width_fraction: Range::new(0.3, 0.8),
            ..ranges_with_shorts()
        }
    }

    #[test]
    fn sampled_templates_are_simple_clockwise_polygons_with_named_landmarks() {
        for (seed, ranges) in [
            (1, ShapeRanges::default()),
            (7, ranges_with_shorts()),
            (11, ranges_with_every_pose()),
        ] {
            simple_clockwise_polygons_with_named_landmarks(seed, &ranges);
        }
    }

    fn simple_clockwise_polygons_with_named_landmarks(seed: u64, ranges: &ShapeRanges) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for category in Category::ALL {
            for _ in 0..200 {
                let t = GarmentTemplate::sample(category, ranges, &mut rng);
                assert!(t.doubled_signed_area() > 0.0, "{category} not clockwise");
                assert_eq!(t.landmark_vertices.len(), category.landmark_count());
                let n = t.outline_cm.len();
                for i in 0..n {
                    for j in i + 2..n {
                        if i == 0 && j == n - 1 {
                            continue;
                        }
                        let (a, b) = (t.outline_cm[i], t.outline_cm[(i + 1) % n]);
                        let (c, d) = (t.outline_cm[j], t.outline_cm[(j + 1) % n]);
                        assert!(
                            !segments_cross(a, b, c, d),
                            "{category}: edges {i} and {j} cross"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn square_towels_have_their_aspect_in_their_share() {
        let ranges = ShapeRanges {
            square_towel_weight: 0.25,
            ..ShapeRanges::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let n = 2000u32;
        let mut square = 0u32;
        for _ in 0..n {
            let t = GarmentTemplate::sample(Category::Towel, &ranges, &mut rng);
            let [tl, tr, br] = [t.outline_cm[0], t.outline_cm[1], t.outline_cm[2]];
            let (w, h) = (tr[0] - tl[0], br[1] - tr[1]);
            assert!(ranges.towel_short_side_cm.contains(w));
            // The two aspect ranges are apart: each towel falls in one.
            if ranges.square_towel_aspect.contains(h / w) {
                square += 1;
            } else {
                assert!(ranges.towel_aspect.contains(h / w), "aspect {}", h / w);
            }
        }
        // Binomial(2000, 0.25): σ ≈ 0.0097; four σ either side.
        let share = f64::from(square) / f64::from(n);
        assert!((share - 0.25).abs() < 0.039, "square share {share}");
    }

    #[test]
    fn shorts_have_the_drawn_rise_inseam_and_leg_opening_in_their_share() {
        // Shorts at most 32 + 22 cm long, trousers at least 55: told apart by their length.
        let ranges = ShapeRanges {
            shorts_weight: 0.3,
            shorts_inseam_cm: Range::new(2.0, 22.0),
            ..ranges_with_shorts()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let n = 2000u32;
        let mut shorts = 0u32;
        for _ in 0..n {
            let t = GarmentTemplate::sample(Category::Pants, &ranges, &mut rng);
            let at = |name| t.landmarks_cm()[Category::Pants.landmark_index(name).unwrap()];
            let (waist_l, waist_r) = (at("left_waist"), at("right_waist"));
            let waist = waist_r[0] - waist_l[0];
            let rise = at("crotch")[1] - waist_l[1];
            let (outer, inner) = (at("right_hem_outer"), at("right_hem_inner"));
            let hem_centre = [(outer[0] + inner[0]) / 2.0, (outer[1] + inner[1]) / 2.0];
            // The leg's axis runs from a quarter of the waist across, at the crotch's level.
            let leg = dist(hem_centre, [waist / 4.0, at("crotch")[1]]);
            let is_shorts = rise + leg < ranges.pants_length_cm.min - 1e-9;
            if is_shorts {
                shorts += 1;
                assert!(ranges.shorts_rise_cm.contains(rise), "rise {rise}");
                assert!(
                    (ranges.shorts_inseam_cm.min - 1e-9..=ranges.shorts_inseam_cm.max + 1e-9)
                        .contains(&leg),
                    "inseam {leg}"
                );
                let opening = dist(outer, inner) / waist;
                assert!(
                    (ranges.shorts_hem_fraction.min - 1e-9..=ranges.shorts_hem_fraction.max + 1e-9)
                        .contains(&opening),
                    "opening {opening}"
                );
            }
            // The legs stay apart at the inseam, on both kinds.
            assert!(inner[0] > 0.0 && at("left_hem_inner")[0] < 0.0);
        }
        // Binomial(2000, 0.3): σ ≈ 0.010; four σ either side.
        let share = f64::from(shorts) / f64::from(n);
        assert!((share - 0.3).abs() < 0.041, "shorts share {share}");
    }

    /// The named landmark of a template.
    fn landmark(t: &GarmentTemplate, name: &str) -> [f64; 2] {
        t.landmarks_cm()[t.category.landmark_index(name).unwrap()]
    }

    #[test]
    fn a_sleeve_down_has_its_inner_cuff_corner_at_the_gap_beside_the_body() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for category in [Category::ShortSleeved, Category::LongSleeved] {
            for _ in 0..100 {
                let (width, length) = (rng.random_range(30.0..50.0), rng.random_range(40.0..70.0));
                let straight = Sleeve::straight(
                    rng.random_range(12.0..60.0),
                    0.0,
                    rng.random_range(6.0..16.0),
                );
                let gap = rng.random_range(0.5..10.0);
                let sleeve = Sleeve {
                    angle_rad: straight.angle_for_inner_cuff_gap(gap),
                    ..straight
                };
                let t = shirt(category, width, length, sleeve, NeckCut::CREW);
                // The body's right side is the vertical through the shoulder and the armpit.
                let side = landmark(&t, "right_shoulder")[0];
                assert!((landmark(&t, "right_armpit")[0] - side).abs() < 1e-9);
                let inner = landmark(&t, "right_sleeve_inner");
                assert!(
                    (inner[0] - side - gap).abs() < 1e-9,
                    "{category}: gap {gap}"
                );
                // The sleeve as drawn: its top edge and its cuff keep their lengths.
                let outer = landmark(&t, "right_sleeve_outer");
                assert!(
                    (dist(landmark(&t, "right_shoulder"), outer) - sleeve.length_cm).abs() < 1e-9
                );
                assert!((dist(outer, inner) - sleeve.cuff_cm).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn a_bent_sleeve_turns_its_forearm_up_at_the_elbow_and_keeps_its_length() {
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        for _ in 0..200 {
            let bend_rad = rng.random_range(0.0..90.0f64).to_radians();
            let sleeve = Sleeve {
                elbow: Some(Elbow {
                    position_fraction: rng.random_range(0.1..0.9),
                    bend_rad,
                }),
                ..Sleeve::straight(
                    rng.random_range(35.0..70.0),
                    rng.random_range(20.0..85.0f64).to_radians(),
                    rng.random_range(6.0..12.0),
                )
            };
            let straight = shirt(
                Category::LongSleeved,
                40.0,
                56.0,
                Sleeve {
                    elbow: None,
                    ..sleeve
                },
                NeckCut::CREW,
            );
            let t = shirt(Category::LongSleeved, 40.0, 56.0, sleeve, NeckCut::CREW);
            assert_eq!(t.outline_cm.len(), straight.outline_cm.len() + 6);
            // The right sleeve: shoulder, elbow, outer and inner cuff corners.
            let shoulder_vertex = t.landmark_vertices[1];
            let [shoulder, elbow, outer, inner] =
                [0, 1, 2, 3].map(|k| t.outline_cm[shoulder_vertex + k]);
            assert_eq!(outer, landmark(&t, "right_sleeve_outer"));
            assert_eq!(inner, landmark(&t, "right_sleeve_inner"));
            // The top edge keeps its length through the bend, the cuff its width.
            let top_edge = dist(shoulder, elbow) + dist(elbow, outer);
            assert!(
                (top_edge - sleeve.length_cm).abs() < 1e-9,
                "top edge {top_edge}"
            );
            assert!((dist(outer, inner) - sleeve.cuff_cm).abs() < 1e-9);
            // The forearm's direction is the upper arm's turned counter-clockwise on the screen
            // (up, away from the body) by the bend.
            let heading = |a: [f64; 2], b: [f64; 2]| (b[1] - a[1]).atan2(b[0] - a[0]);
            let turn = heading(shoulder, elbow) - heading(elbow, outer);
            assert!((turn - bend_rad).abs() < 1e-9, "turn {turn} for {bend_rad}");
            // The cuff's outer corner rises (the screen's y points down).
            assert!(outer[1] <= landmark(&straight, "right_sleeve_outer")[1] + 1e-9);
        }
    }

    #[test]
    fn a_rounded_corner_is_an_arc_tangent_to_both_edges_with_the_landmark_at_its_middle() {
        let mut rng = ChaCha8Rng::seed_from_u64(10);
        for _ in 0..100 {
            let (w, h) = (rng.random_range(20.0..50.0), rng.random_range(30.0..80.0));
            let radius = rng.random_range(0.5..8.0);
            let sharp = towel(w, h);
            let t = sharp.with_rounded_corners(&[0, 1, 2, 3], radius);
            assert!(t.doubled_signed_area() > 0.0);
            for (corner, landmark) in sharp.landmarks_cm().into_iter().zip(t.landmarks_cm()) {
                // A right angle: the arc's middle lies r·(√2 − 1) inside the corner, on its
                // bisector, and every arc point r from the centre r·√2 inside it.
                let inside = [-corner[0].signum(), -corner[1].signum()];
                let centre = [
                    corner[0] + inside[0] * radius,
                    corner[1] + inside[1] * radius,
                ];
                assert!((dist(corner, landmark) - radius * (2f64.sqrt() - 1.0)).abs() < 1e-9);
                assert!((dist(centre, landmark) - radius).abs() < 1e-9);
                let arc: Vec<[f64; 2]> = t
                    .outline_cm
                    .iter()
                    .copied()
                    .filter(|p| {
                        (p[0] - corner[0]).abs() <= radius + 1e-9
                            && (p[1] - corner[1]).abs() <= radius + 1e-9
                    })
                    .collect();
                assert!(
                    arc.len() >= 3 && arc.len() % 2 == 1,
                    "{} arc points",
                    arc.len()
                );
                for p in &arc {
                    assert!((dist(centre, *p) - radius).abs() < 1e-9);
                }
                // Its ends touch the two edges: one on the corner's side x = ±w/2, one on y = ±h/2.
                let on_side = |p: &[f64; 2]| (p[0].abs() - w / 2.0).abs() < 1e-9;
                let on_end = |p: &[f64; 2]| (p[1].abs() - h / 2.0).abs() < 1e-9;
                assert_eq!(arc.iter().filter(|p| on_side(p)).count(), 1);
                assert_eq!(arc.iter().filter(|p| on_end(p)).count(), 1);
            }
        }
        // A reflex corner stays sharp: the pants' crotch.
        let p = pants(36.0, 72.0, 23.0, 16.0, 0.1);
        let crotch = Category::Pants.landmark_index("crotch").unwrap();
        assert_eq!(p.with_rounded_corners(&[crotch], 3.0), p);
    }

    #[test]
    fn legs_together_have_their_hems_inner_corners_at_the_gap() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        for _ in 0..200 {
            let waist = rng.random_range(15.0..60.0);
            let length = rng.random_range(30.0..90.0);
            let crotch = rng.random_range(0.15..0.5) * length;
            let hem = rng.random_range(0.25..0.7) * waist;
            let gap = rng.random_range(0.5..10.0);
            let spread = legs_together_spread_rad(waist, length - crotch, hem, gap);
            let t = pants(waist, length, crotch, hem, spread);
            let between = landmark(&t, "right_hem_inner")[0] - landmark(&t, "left_hem_inner")[0];
            assert!((between - gap).abs() < 1e-9, "gap {between} for {gap}");
            // The hem keeps its width.
            let width = dist(
                landmark(&t, "right_hem_inner"),
                landmark(&t, "right_hem_outer"),
            );
            assert!((width - hem).abs() < 1e-9);
        }
    }

    #[test]
    fn pose_families_are_drawn_in_their_shares() {
        // Spread long sleeves at 20-30°; a sleeve down with a gap of at most 4 cm lies at more
        // than 60° (its top edge at least 34 cm, its cuff at most 10): told apart by the angle,
        // a bent one by its six more vertices.
        let ranges = ShapeRanges {
            long_sleeve_poses: LongSleevePoses {
                spread: 1.0,
                down: 1.0,
                bent: 2.0,
            },
            leg_poses: LegPoses {
                apart: 3.0,
                together: 1.0,
            },
            long_sleeve_angle_deg: Range::new(20.0, 30.0),
            ..ShapeRanges::default()
        };
        let plain_vertices = GarmentTemplate::sample(
            Category::LongSleeved,
            &ShapeRanges::default(),
            &mut ChaCha8Rng::seed_from_u64(0),
        )
        .outline_cm
        .len();
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let n = 2000u32;
        let mut counts = [0u32; 3];
        let mut together = 0u32;
        for _ in 0..n {
            let t = GarmentTemplate::sample(Category::LongSleeved, &ranges, &mut rng);
            let (shoulder, outer) = (
                landmark(&t, "right_shoulder"),
                landmark(&t, "right_sleeve_outer"),
            );
            let angle_deg = (outer[1] - shoulder[1])
                .atan2(outer[0] - shoulder[0])
                .to_degrees();
            let family = if t.outline_cm.len() == plain_vertices + 6 {
                2
            } else if angle_deg > 60.0 {
                1
            } else {
                assert!(ranges.long_sleeve_angle_deg.contains(angle_deg));
                0
            };
            counts[family] += 1;
            let p = GarmentTemplate::sample(Category::Pants, &ranges, &mut rng);
            let between = landmark(&p, "right_hem_inner")[0] - landmark(&p, "left_hem_inner")[0];
            // Apart legs spread at least 2°, which opens the hems more than 4 cm.
            if ranges.legs_together_gap_cm.contains(between) {
                together += 1;
            }
        }
        // Binomial(2000, p): four σ either side.
        for (count, p) in counts.into_iter().zip([0.25, 0.25, 0.5]) {
            let share = f64::from(count) / f64::from(n);
            let sigma = (p * (1.0 - p) / f64::from(n)).sqrt();
            assert!((share - p).abs() < 4.0 * sigma, "share {share} for {p}");
        }
        let share = f64::from(together) / f64::from(n);
        assert!(
            (share - 0.25).abs() < 4.0 * 0.0097,
            "legs together share {share}"
        );
    }

    #[test]
    fn a_hood_is_a_lobe_of_its_size_above_the_neck_and_moves_no_landmark() {
        // A 40 cm body, a neck 0.4 wide (corners at x = ±8), a hood 0.6 wide (half-width 12)
        // and 0.75 high (30 cm above the corners, at z = −28 − 30).
        let sleeve = Sleeve::straight(12.0, 0.4, 13.0);
        let neck = NeckCut {
            kind: NecklineKind::Hood,
            width_fraction: 0.4,
            hood: Some(Hood {
                height_fraction: 0.75,
                width_fraction: 0.6,
            }),
        };
        let crew = shirt(Category::ShortSleeved, 40.0, 56.0, sleeve, NeckCut::CREW);
        let hooded = shirt(Category::ShortSleeved, 40.0, 56.0, sleeve, neck);
        assert_eq!(crew.landmarks_cm(), hooded.landmarks_cm());
        let top = -28.0;
        let recorded = hooded.neck.unwrap();
        assert_eq!(recorded.kind, NecklineKind::Hood);
        assert_eq!(recorded.left_corner_cm, [-8.0, top]);
        assert_eq!(recorded.right_corner_cm, [8.0, top]);
        for corner in [recorded.left_corner_cm, recorded.right_corner_cm] {
            assert!(hooded.outline_cm.contains(&corner));
        }
        // Everything between the corners lies above them, up to the hood's top, within its
        // half-width.
        let start = hooded
            .outline_cm
            .iter()
            .position(|&p| p == recorded.left_corner_cm)
            .unwrap();
        let n = HOOD_CROWN_POINTS + 2;
        let arc = &hooded.outline_cm[start..start + n];
        assert_eq!(arc[n - 1], recorded.right_corner_cm);
        assert!(arc[1..n - 1].iter().all(|p| p[1] < top));
        // The crown's middle point is the top, 30 cm up; its ends are the sides' tops, at the
        // half-width 12, 30 · (1 − 0.6) = 12 cm up.
        let crown_top = arc[1 + HOOD_CROWN_POINTS / 2];
        assert!(crown_top[0].abs() < 1e-9 && (crown_top[1] - (top - 30.0)).abs() < 1e-9);
        for (end, x) in [(arc[1], -12.0), (arc[n - 2], 12.0)] {
            assert!((end[0] - x).abs() < 1e-9 && (end[1] - (top - 12.0)).abs() < 1e-9);
        }
        let highest = arc.iter().map(|p| p[1]).fold(f64::MAX, f64::min);
        let widest = arc.iter().map(|p| p[0].abs()).fold(0.0, f64::max);
        assert!((highest - (top - 30.0)).abs() < 1e-9 && (widest - 12.0).abs() < 1e-9);
        // The crew shirt's back neck is the outline's dip 0.07 of the body deep.
        let crew_neck = crew.neck.unwrap();
        assert_eq!(crew_neck.back_centre_cm, [0.0, top + 2.8]);
        assert!(crew.outline_cm.contains(&crew_neck.back_centre_cm));
    }

    #[test]
    fn necklines_are_drawn_in_their_shares_and_only_hoods_rise_above_the_neck() {
        let ranges = ShapeRanges {
            necklines: NecklineKinds {
                crew: 1.0,
                v: 1.0,
                polo: 0.0,
                hood: 2.0,
            },
            ..ShapeRanges::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let n = 2000u32;
        let mut counts = [0u32; 4];
        for _ in 0..n {
            let t = GarmentTemplate::sample(Category::ShortSleeved, &ranges, &mut rng);
            let neck = t.neck.unwrap();
            let kind = NecklineKind::ALL
                .iter()
                .position(|&k| k == neck.kind)
                .unwrap();
            counts[kind] += 1;
            let rises = t
                .outline_cm
                .iter()
                .any(|p| p[1] < neck.left_corner_cm[1] - 1.0);
            assert_eq!(rises, neck.kind == NecklineKind::Hood);
        }
        for (count, p) in counts.into_iter().zip([0.25, 0.25, 0.0, 0.5]) {
            let share = f64::from(count) / f64::from(n);
            let sigma = (p * (1.0 - p) / f64::from(n)).sqrt();
            assert!((share - p).abs() <= 4.0 * sigma, "share {share} for {p}");
        }
    }

    #[test]
    fn towels_are_upright_and_sizes_stay_in_their_ranges() {
        let ranges = ShapeRanges::default();
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        for _ in 0..100 {
            let t = GarmentTemplate::sample(Category::Towel, &ranges, &mut rng);
            let [tl, tr, br, _] = [
                t.outline_cm[0],
                t.outline_cm[1],
                t.outline_cm[2],
                t.outline_cm[3],
            ];
            let (w, h) = (tr[0] - tl[0], br[1] - tr[1]);
            assert!(ranges.towel_aspect.contains(h / w) && ranges.towel_short_side_cm.contains(w));
            let p = GarmentTemplate::sample(Category::Pants, &ranges, &mut rng);
            assert!(
                ranges
                    .pants_waist_cm
                    .contains(p.outline_cm[1][0] - p.outline_cm[0][0])
            );
        }
    }

    #[test]
    fn sleeve_lengths_satisfy_the_models_fifty_percent_condition() {
        // armpit → inner sleeve corner against armpit → bottom corner (Sec. 3.1).
        let ranges = ShapeRanges::default();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for (category, long) in [
            (Category::ShortSleeved, false),
            (Category::LongSleeved, true),
        ] {
            for _ in 0..200 {
                let l = GarmentTemplate::sample(category, &ranges, &mut rng).landmarks_cm();
                let idx = |n| category.landmark_index(n).unwrap();
                let ratio = dist(l[idx("right_armpit")], l[idx("right_sleeve_inner")])
                    / dist(l[idx("right_armpit")], l[idx("right_bottom")]);
                assert_eq!(ratio >= 0.5, long, "{category}: ratio {ratio}");
            }
        }
    }

    #[test]
    fn placing_rotates_clockwise_and_keeps_orientation() {
        let t = towel(2.0, 4.0).placed(PI / 2.0, [10.0, 0.0]);
        // (1, −2) turned a quarter clockwise on the screen (y down) is (2, 1).
        assert!(
            (t.outline_cm[1][0] - 12.0).abs() < 1e-12 && (t.outline_cm[1][1] - 1.0).abs() < 1e-12
        );
        assert!(t.doubled_signed_area() > 0.0);
    }
}
