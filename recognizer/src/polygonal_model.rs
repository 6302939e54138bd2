//! Polygonal garment models (Stria et al. 2014, Sec. 3.1, Fig. 4): one vertex per landmark of
//! [`garment::Category`], each with a normal distribution of the inner angle of the
//! approximating polygon, shared by symmetric vertices; plus each model's global condition.
//!
//! Inner angles φ ∈ (0, 2π) are measured inside the garment. Polygons are clockwise on the
//! screen (image coordinates, y down), so a convex corner (a towel corner) has φ < π and a
//! reflex one (the pants' crotch, a shirt's armpit) φ > π.
//!
//! Conditions (evaluated on whole candidate mappings, Sec. 3.1):
//! - towel: height ≥ width, height being the distance between the midpoints of the top and the
//!   bottom edge, width between those of the left and the right edge;
//! - short-sleeved shirt: armpit→inner sleeve corner ≤ 50 % of armpit→bottom corner, and
//!   long-sleeved ≥ 50 %, both sides summed: (|a_l s_l| + |a_r s_r|) / (|a_l b_l| + |a_r b_r|);
//! - both shirts, beyond the paper (its future work: "a shoulder cannot sit at the neckline"):
//!   the shoulders are at least [`MIN_SHOULDER_TO_HEM_RATIO`] of the hem's width apart, and each
//!   lies at least [`MIN_SHOULDER_OFFSET_SHARE`] of its armpit's way out from the armpits'
//!   midpoint, along the line through the armpits. A shoulder mapped to a corner of the
//!   neckline brings them closer than the first, unless the hem is narrow, and sits nearer the
//!   middle than the second allows; shoulders and hem of a spread shirt are about as wide as its
//!   body, and a shoulder seam ends about above its armpit.
//!
//! Cost: an inner angle O(1); a condition O(M).

use std::f64::consts::PI;

use garment::Category;
use serde::{Deserialize, Serialize};

use crate::polygon_approximation::Point;

/// A normal distribution of an inner angle, in radians.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "AngleFile", into = "AngleFile")]
pub struct AngleDistribution {
    mean_rad: f64,
    variance_rad2: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct AngleFile {
    mean_rad: f64,
    variance_rad2: f64,
}

impl TryFrom<AngleFile> for AngleDistribution {
    type Error = String;
    fn try_from(f: AngleFile) -> Result<Self, Self::Error> {
        AngleDistribution::new(f.mean_rad, f.variance_rad2).ok_or_else(|| {
            format!(
                "angle distribution needs a mean in [0, 2π] and a positive finite variance, got mean {} and variance {}",
                f.mean_rad, f.variance_rad2
            )
        })
    }
}

impl From<AngleDistribution> for AngleFile {
    fn from(d: AngleDistribution) -> Self {
        AngleFile {
            mean_rad: d.mean_rad,
            variance_rad2: d.variance_rad2,
        }
    }
}

impl AngleDistribution {
    /// The distribution of unmatched points, N(π, π²/16) (Eq. 5).
    pub const SEGMENT: AngleDistribution = AngleDistribution {
        mean_rad: PI,
        variance_rad2: PI * PI / 16.0,
    };

    /// `None` unless the mean is in [0, 2π] and the variance positive and finite.
    pub fn new(mean_rad: f64, variance_rad2: f64) -> Option<Self> {
        ((0.0..=2.0 * PI).contains(&mean_rad) && variance_rad2 > 0.0 && variance_rad2.is_finite())
            .then_some(Self {
                mean_rad,
                variance_rad2,
            })
    }

    /// From a mean and a standard deviation in degrees.
    pub fn from_degrees(mean_deg: f64, std_deg: f64) -> Option<Self> {
        Self::new(mean_deg.to_radians(), std_deg.to_radians().powi(2))
    }

    /// The maximum-likelihood estimate from observed angles (Sec. 3.1, as Eq. 2), its variance
    /// raised to at least `min_variance_rad2` (positive); `None` for fewer than two samples.
    pub fn learn(angles_rad: &[f64], min_variance_rad2: f64) -> Option<Self> {
        if angles_rad.len() < 2 {
            return None;
        }
        let n = angles_rad.len() as f64;
        let mean = angles_rad.iter().sum::<f64>() / n;
        let variance = angles_rad.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / n;
        Self::new(mean, variance.max(min_variance_rad2))
    }

    /// The same mean with the standard deviation raised to at least `min_std_rad`.
    pub fn widened_to(self, min_std_rad: f64) -> Self {
        Self {
            variance_rad2: self.variance_rad2.max(min_std_rad * min_std_rad),
            ..self
        }
    }

    pub fn mean_rad(&self) -> f64 {
        self.mean_rad
    }

    pub fn variance_rad2(&self) -> f64 {
        self.variance_rad2
    }

    /// −ln N(φ; μ, σ²).
    pub fn neg_log_density(&self, angle_rad: f64) -> f64 {
        0.5 * (2.0 * PI * self.variance_rad2).ln()
            + (angle_rad - self.mean_rad).powi(2) / (2.0 * self.variance_rad2)
    }
}

/// The inner angle at `p` of a clockwise polygon (image coordinates) coming from `prev` and
/// going to `next`, in (0, 2π).
pub fn inner_angle(prev: Point, p: Point, next: Point) -> f64 {
    let e1 = [p[0] - prev[0], p[1] - prev[1]];
    let e2 = [next[0] - p[0], next[1] - p[1]];
    let cross = e1[0] * e2[1] - e1[1] * e2[0];
    let dot = e1[0] * e2[0] + e1[1] * e2[1];
    PI - cross.atan2(dot)
}

/// The inner angle at every vertex of a clockwise polygon.
pub fn inner_angles(polygon: &[Point]) -> Vec<f64> {
    let n = polygon.len();
    (0..n)
        .map(|i| inner_angle(polygon[(i + n - 1) % n], polygon[i], polygon[(i + 1) % n]))
        .collect()
}

/// The angle class (shared distribution) of each landmark, in landmark order.
pub fn vertex_classes(category: Category) -> &'static [usize] {
    match category {
        Category::Towel => &[0, 0, 0, 0],
        // waist, hem, crotch
        Category::Pants => &[0, 0, 1, 1, 2, 1, 1],
        // shoulder, sleeve corner, armpit, bottom corner
        Category::ShortSleeved | Category::LongSleeved => &[0, 0, 1, 1, 2, 3, 3, 2, 1, 1],
    }
}

/// Names of the angle classes, for reports and the Fig. 5 plot.
pub fn class_names(category: Category) -> &'static [&'static str] {
    match category {
        Category::Towel => &["corner"],
        Category::Pants => &["waist", "hem", "crotch"],
        Category::ShortSleeved | Category::LongSleeved => {
            &["shoulder", "sleeve", "armpit", "bottom"]
        }
    }
}

/// Default angle distributions (mean, standard deviation in degrees) per class, for the embedded
/// model: measured on the simulator's garment templates lying flat (500 samples of its default
/// size and pose ranges per category), each deviation raised to at least 8° for the deformation
/// of real cloth. The short-sleeved shirt's shoulder and armpit follow its sleeves over
/// [`SHORT_SLEEVE_SPREAD_DEG`] ([`over_sleeve_range`]). `train` replaces them with ML estimates
/// from data.
pub fn default_distributions(category: Category) -> Vec<AngleDistribution> {
    let d = |a: AngleDeg| {
        AngleDistribution::from_degrees(a.mean_deg, a.std_deg.max(8.0)).expect("valid default")
    };
    let a = |mean_deg, std_deg| AngleDeg { mean_deg, std_deg };
    let spread = |template, angle_per_sleeve_deg| {
        over_sleeve_range(
            template,
            angle_per_sleeve_deg,
            SHORT_SLEEVE_TEMPLATE_DEG,
            SHORT_SLEEVE_SPREAD_DEG,
        )
    };
    match category {
        Category::Towel => vec![d(a(90.0, 0.0))],
        Category::Pants => vec![d(a(94.5, 2.5)), d(a(92.3, 1.5)), d(a(342.0, 7.0))],
        Category::ShortSleeved => vec![
            d(spread(a(167.2, 5.8), -1.0)),
            d(a(106.1, 17.7)),
            d(spread(a(263.4, 14.5), 1.0)),
            d(a(90.0, 0.0)),
        ],
        Category::LongSleeved => vec![
            d(a(127.5, 5.6)),
            d(a(90.3, 2.2)),
            d(a(334.6, 8.7)),
            d(a(90.0, 0.0)),
        ],
    }
}

/// The sleeve angles below the horizontal, in degrees, of the short-sleeved templates behind
/// [`default_distributions`] (`sim`'s default `shapes.short_sleeve_angle_deg`).
const SHORT_SLEEVE_TEMPLATE_DEG: [f64; 2] = [15.0, 35.0];

/// The sleeve angles below the horizontal, in degrees, that the embedded model expects of a
/// short-sleeved shirt: from nearly level to hanging down beside the body, as short sleeves fall
/// when a tee is laid out. The long-sleeved templates' 55–75° stays: it names all of the
/// development photos' long-sleeved shirts, and the wider 10–70° two fewer of the 35 (chosen on
/// `../shared/real-photos/` and the independent drawings' development seeds).
pub const SHORT_SLEEVE_SPREAD_DEG: [f64; 2] = [10.0, 60.0];

/// A normal distribution of an inner angle by its mean and standard deviation in degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngleDeg {
    pub mean_deg: f64,
    pub std_deg: f64,
}

/// A template's angle distribution, moved from the sleeve angles
/// `from` to the sleeve angles `to` (each a uniform range in degrees below the horizontal), for
/// a vertex whose inner angle changes by `angle_per_sleeve_deg` with the sleeve's angle: the
/// shoulder's inner angle is 180° + the shoulder seam's slope − the sleeve's angle (−1), the
/// armpit's 270° + the sleeve's angle − the slant of its lower edge (+1); the cuff's corners do
/// not move with the sleeve. The mean moves with the ranges' midpoints; the sleeve's share of
/// the variance, a uniform range's width² / 12, is replaced by the new range's.
///
/// The templates bear the geometry out: the shoulders measure 167.2° with sleeves at 15–35° and
/// 127.5° at 55–75°, a seam slope of 12.2° and 12.5°; the short sleeves' 5.8° deviation is
/// nearly all their range's (20 / √12 = 5.77°).
pub fn over_sleeve_range(
    template: AngleDeg,
    angle_per_sleeve_deg: f64,
    from: [f64; 2],
    to: [f64; 2],
) -> AngleDeg {
    let middle = |r: [f64; 2]| (r[0] + r[1]) / 2.0;
    let sleeve_variance = |r: [f64; 2]| (angle_per_sleeve_deg * (r[1] - r[0])).powi(2) / 12.0;
    let variance =
        (template.std_deg.powi(2) - sleeve_variance(from)).max(0.0) + sleeve_variance(to);
    AngleDeg {
        mean_deg: template.mean_deg + angle_per_sleeve_deg * (middle(to) - middle(from)),
        std_deg: variance.sqrt(),
    }
}

/// The distance between two points.
pub(crate) fn distance(a: Point, b: Point) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The point halfway between two points.
pub(crate) fn midpoint(a: Point, b: Point) -> Point {
    [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0]
}

/// The named landmark of a shirt's landmarks (both shirts share their landmarks).
fn shirt_landmark(landmarks: &[Point], name: &str) -> Point {
    landmarks[Category::ShortSleeved
        .landmark_index(name)
        .expect("shirt landmark")]
}

/// The armpit→inner sleeve corner over armpit→bottom corner ratio of a shirt's landmarks.
pub fn sleeve_ratio(landmarks: &[Point]) -> f64 {
    let [la, ls, lb, ra, rs, rb] = [
        "left_armpit",
        "left_sleeve_inner",
        "left_bottom",
        "right_armpit",
        "right_sleeve_inner",
        "right_bottom",
    ]
    .map(|n| shirt_landmark(landmarks, n));
    (distance(la, ls) + distance(ra, rs)) / (distance(la, lb) + distance(ra, rb))
}

/// The least distance between a shirt's shoulders, as a fraction of the distance between its
/// bottom corners (see the module doc). The paper scenario's training shirts have 0.96–1.01;
/// a spread shirt's shoulders are about as wide as its hem. A shoulder on a corner of a neckline n of the body wide
/// gives (1 + n)/2 on the near corner and (1 − n)/2 on the far one: below this bound for every
/// neckline up to half the body's width.
pub const MIN_SHOULDER_TO_HEM_RATIO: f64 = 0.75;

/// The shoulder-to-shoulder over bottom-corner-to-bottom-corner distance of a shirt's landmarks.
pub fn shoulder_to_hem_ratio(landmarks: &[Point]) -> f64 {
    let at = |n| shirt_landmark(landmarks, n);
    distance(at("left_shoulder"), at("right_shoulder"))
        / distance(at("left_bottom"), at("right_bottom"))
}

/// The least share of its armpit's offset that a shirt's shoulder keeps from the armpits'
/// midpoint along the line through the armpits (see the module doc). A spread shirt's shoulder
/// seam ends about above its armpit (1; a dropped shoulder beyond it); the corner of a neckline n
/// of the body wide lies at n of the way (0.3–0.45 for crew, scoop and V necks).
pub const MIN_SHOULDER_OFFSET_SHARE: f64 = 0.7;

/// Each shoulder's offset from the armpits' midpoint along the line through the armpits, as a
/// share of its own armpit's offset (half the armpits' distance): left, then right.
pub fn shoulder_offset_shares(landmarks: &[Point]) -> [f64; 2] {
    let at = |n| shirt_landmark(landmarks, n);
    let (la, ra) = (at("left_armpit"), at("right_armpit"));
    let middle = midpoint(la, ra);
    let half = distance(la, ra) / 2.0;
    if half <= 0.0 {
        return [0.0, 0.0];
    }
    // The unit vector from the middle towards the right armpit.
    let u = [(ra[0] - middle[0]) / half, (ra[1] - middle[1]) / half];
    let offset = |p: Point| (p[0] - middle[0]) * u[0] + (p[1] - middle[1]) * u[1];
    [
        -offset(at("left_shoulder")) / half,
        offset(at("right_shoulder")) / half,
    ]
}

/// Whether a mapping (the polygon point of each model vertex, in vertex order) satisfies the
/// category's global condition: the matcher's test of a complete mapping.
pub fn mapping_satisfies_condition(
    category: Category,
    polygon: &[Point],
    points: &[usize],
) -> bool {
    let landmarks: Vec<Point> = points.iter().map(|&i| polygon[i]).collect();
    satisfies_condition(category, &landmarks)
}

/// Whether the landmarks (in landmark order) satisfy the category's global condition.
pub fn satisfies_condition(category: Category, landmarks: &[Point]) -> bool {
    match category {
        Category::Towel => {
            let [tl, tr, br, bl] = [landmarks[0], landmarks[1], landmarks[2], landmarks[3]];
            let height = distance(midpoint(tl, tr), midpoint(bl, br));
            let width = distance(midpoint(tl, bl), midpoint(tr, br));
            height >= width
        }
        Category::Pants => true,
        Category::ShortSleeved => sleeve_ratio(landmarks) <= 0.5 && shoulders_fit(landmarks),
        Category::LongSleeved => sleeve_ratio(landmarks) >= 0.5 && shoulders_fit(landmarks),
    }
}

/// The shirts' shoulder conditions: their span against the hem's, and each one's offset against
/// its armpit's.
fn shoulders_fit(landmarks: &[Point]) -> bool {
    shoulder_to_hem_ratio(landmarks) >= MIN_SHOULDER_TO_HEM_RATIO
        && shoulder_offset_shares(landmarks)
            .iter()
            .all(|&share| share >= MIN_SHOULDER_OFFSET_SHARE)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inner_angles_of_a_clockwise_l_shape() {
        // Clockwise on the screen (y down): convex corners 90°, the notch 270°.
        let l: Vec<Point> = vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [2.0, 1.0],
            [2.0, 2.0],
            [0.0, 2.0],
        ];
        let deg: Vec<f64> = inner_angles(&l)
            .iter()
            .map(|a| a.to_degrees().round())
            .collect();
        assert_eq!(deg, vec![90.0, 90.0, 270.0, 90.0, 90.0, 90.0]);
        // The angles of a simple n-gon sum to (n − 2)π.
        let sum: f64 = inner_angles(&l).iter().sum();
        assert!((sum - 4.0 * PI).abs() < 1e-12);
    }

    #[test]
    fn neg_log_density_is_the_normal_formula() {
        let d = AngleDistribution::new(1.0, 0.25).unwrap();
        let at = 1.5f64;
        let direct = -((-(at - 1.0).powi(2) / 0.5).exp() / (2.0 * PI * 0.25).sqrt()).ln();
        assert!((d.neg_log_density(at) - direct).abs() < 1e-12);
        assert!(AngleDistribution::new(1.0, 0.0).is_none());
        assert!(AngleDistribution::new(7.0, 1.0).is_none());
    }

    #[test]
    fn learning_recovers_mean_and_ml_variance() {
        let d = AngleDistribution::learn(&[1.0, 2.0, 3.0], 1e-9).unwrap();
        assert!((d.mean_rad() - 2.0).abs() < 1e-12);
        assert!((d.variance_rad2() - 2.0 / 3.0).abs() < 1e-12);
        assert!(AngleDistribution::learn(&[1.0], 1e-9).is_none());
        let floored = AngleDistribution::learn(&[1.0, 1.0], 0.25).unwrap();
        assert_eq!((floored.mean_rad(), floored.variance_rad2()), (1.0, 0.25));
    }

    #[test]
    fn towel_condition_picks_the_upright_labelling() {
        // A tall rectangle: 2 wide, 4 high.
        let upright = [[0.0, 0.0], [2.0, 0.0], [2.0, 4.0], [0.0, 4.0]];
        let rotated = [[2.0, 0.0], [2.0, 4.0], [0.0, 4.0], [0.0, 0.0]];
        assert!(satisfies_condition(Category::Towel, &upright));
        assert!(!satisfies_condition(Category::Towel, &rotated));
    }

    /// Sets the named landmark of a shirt (both shirts share their landmarks).
    fn set(shirt: &mut [Point; 10], name: &str, p: Point) {
        shirt[Category::ShortSleeved.landmark_index(name).unwrap()] = p;
    }

    #[test]
    fn sleeve_ratio_separates_short_from_long_sleeves() {
        let mut shirt = [[0.0, 0.0]; 10];
        for (side, sign) in [("left", -1.0), ("right", 1.0)] {
            set(&mut shirt, &format!("{side}_shoulder"), [sign * 10.0, 0.0]);
            set(&mut shirt, &format!("{side}_armpit"), [sign * 10.0, 10.0]);
            set(&mut shirt, &format!("{side}_bottom"), [sign * 10.0, 40.0]);
            set(
                &mut shirt,
                &format!("{side}_sleeve_inner"),
                [sign * 18.0, 16.0],
            ); // 10 from the armpit
        }
        assert!((sleeve_ratio(&shirt) - 10.0 / 30.0).abs() < 1e-12);
        assert!(satisfies_condition(Category::ShortSleeved, &shirt));
        assert!(!satisfies_condition(Category::LongSleeved, &shirt));
    }

    #[test]
    fn a_shoulder_at_the_neckline_breaks_the_shirt_condition() {
        // A short-sleeved shirt 20 wide with a neckline 8 wide (x from −4 to 4) at the top.
        let mut shirt = [[0.0, 0.0]; 10];
        for (side, sign) in [("left", -1.0), ("right", 1.0)] {
            set(&mut shirt, &format!("{side}_shoulder"), [sign * 10.0, 0.0]);
            set(
                &mut shirt,
                &format!("{side}_sleeve_outer"),
                [sign * 18.0, 6.0],
            );
            set(
                &mut shirt,
                &format!("{side}_sleeve_inner"),
                [sign * 14.0, 12.0],
            );
            set(&mut shirt, &format!("{side}_armpit"), [sign * 10.0, 10.0]);
            set(&mut shirt, &format!("{side}_bottom"), [sign * 10.0, 40.0]);
        }
        assert!((shoulder_to_hem_ratio(&shirt) - 1.0).abs() < 1e-12);
        assert!(satisfies_condition(Category::ShortSleeved, &shirt));
        // The left shoulder on the far corner of the neckline: 6 from the right one, 0.3.
        set(&mut shirt, "left_shoulder", [4.0, 0.0]);
        assert!((shoulder_to_hem_ratio(&shirt) - 0.3).abs() < 1e-12);
        assert!(!satisfies_condition(Category::ShortSleeved, &shirt));
        // On the near corner, with a wider hem, the span passes (14 of 16) but the offset does
        // not: 4 of the armpit's 10.
        set(&mut shirt, "left_shoulder", [-4.0, 0.0]);
        set(&mut shirt, "left_bottom", [-8.0, 40.0]);
        set(&mut shirt, "right_bottom", [8.0, 40.0]);
        assert!(shoulder_to_hem_ratio(&shirt) >= MIN_SHOULDER_TO_HEM_RATIO);
        let shares = shoulder_offset_shares(&shirt);
        assert!((shares[0] - 0.4).abs() < 1e-12 && (shares[1] - 1.0).abs() < 1e-12);
        assert!(!satisfies_condition(Category::ShortSleeved, &shirt));
    }

    #[test]
    fn shoulder_offsets_are_measured_along_the_armpit_line_whatever_the_turn() {
        // Armpits at (±10, 10) turned by 0.7 rad about (3, −2); the left shoulder above its
        // armpit, the right one 2 beyond its own; then the whole turned.
        let (s, c) = 0.7f64.sin_cos();
        let turn = |p: Point| [3.0 + c * p[0] - s * p[1], -2.0 + s * p[0] + c * p[1]];
        let mut shirt = [[0.0, 0.0]; 10];
        set(&mut shirt, "left_armpit", turn([-10.0, 10.0]));
        set(&mut shirt, "right_armpit", turn([10.0, 10.0]));
        set(&mut shirt, "left_shoulder", turn([-10.0, -5.0]));
        set(&mut shirt, "right_shoulder", turn([12.0, -4.0]));
        let shares = shoulder_offset_shares(&shirt);
        assert!((shares[0] - 1.0).abs() < 1e-12, "{shares:?}");
        assert!((shares[1] - 1.2).abs() < 1e-12, "{shares:?}");
    }

    #[test]
    fn over_the_same_sleeve_range_a_distribution_stays() {
        let template = AngleDeg {
            mean_deg: 167.2,
            std_deg: 5.8,
        };
        let moved = over_sleeve_range(template, -1.0, [15.0, 35.0], [15.0, 35.0]);
        assert!((moved.mean_deg - 167.2).abs() < 1e-12, "{moved:?}");
        assert!((moved.std_deg - 5.8).abs() < 1e-12, "{moved:?}");
    }

    #[test]
    fn the_shoulder_follows_its_sleeves_to_a_wider_range() {
        // By hand: the midpoints move 25° → 35°, so the shoulder's mean falls by 10°; its
        // variance 5.8² − 20²/12 + 50²/12 = 33.64 − 33.33 + 208.33 = 208.64.
        let template = AngleDeg {
            mean_deg: 167.2,
            std_deg: 5.8,
        };
        let moved = over_sleeve_range(template, -1.0, [15.0, 35.0], [10.0, 60.0]);
        assert!((moved.mean_deg - 157.2).abs() < 1e-9, "{moved:?}");
        assert!((moved.std_deg.powi(2) - 208.64).abs() < 1e-2, "{moved:?}");
        // A sleeve-led angle of a pose uniform over the new range, by brute force: the angle
        // 180 + 12.2 − θ over θ on a fine grid of [10, 60] has that mean and the range's variance.
        let angles: Vec<f64> = (0..=50_000)
            .map(|k| 192.2 - (10.0 + 50.0 * f64::from(k) / 50_000.0))
            .collect();
        let n = angles.len() as f64;
        let grid_mean = angles.iter().sum::<f64>() / n;
        let grid_variance = angles.iter().map(|a| (a - grid_mean).powi(2)).sum::<f64>() / n;
        let exact = AngleDeg {
            mean_deg: 167.2,
            std_deg: 0.0,
        };
        let moved = over_sleeve_range(exact, -1.0, [25.0, 25.0], [10.0, 60.0]);
        assert!(
            (moved.mean_deg - grid_mean).abs() < 1e-6,
            "{moved:?} {grid_mean}"
        );
        assert!(
            (moved.std_deg.powi(2) - grid_variance).abs() < 1e-2,
            "{moved:?} {grid_variance}"
        );
    }

    #[test]
    fn classes_cover_every_landmark_and_every_distribution() {
        for c in Category::ALL {
            let classes = vertex_classes(c);
            assert_eq!(classes.len(), c.landmark_count());
            let count = default_distributions(c).len();
            assert_eq!(count, class_names(c).len());
            assert!((0..count).all(|k| classes.contains(&k)));
        }
    }
}
