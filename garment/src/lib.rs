//! Garment categories and the names of their landmarks.
//!
//! This crate is the single definition of the vocabulary that the simulator (which places
//! landmarks on garments), the recognizer (whose polygonal models have one vertex per landmark,
//! Stria et al. 2014, Sec. 3.1, Fig. 4) and the data sets (COCO keypoint names) share.
//!
//! Conventions, fixed once:
//! - Landmarks are listed **clockwise in image coordinates** (x right, y down), i.e. clockwise as
//!   seen on the screen, with the garment in its canonical pose: towel upright, pants with the
//!   waist at the top, shirts with the neck at the top, lying face up and seen from above.
//! - `left` and `right` are the image's left and right in that canonical pose.
//! - The model polygon (the COCO skeleton) joins landmark `i` to landmark `i + 1` and the last to
//!   the first.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// A garment category of the paper (Sec. 3.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Category {
    Towel,
    Pants,
    ShortSleeved,
    LongSleeved,
}

/// One value per garment category, named by category (a scenario's `{ towel = …, pants = …,
/// short_sleeved = …, long_sleeved = … }`; a category left out takes `T::default()` when parsed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PerCategory<T> {
    pub towel: T,
    pub pants: T,
    pub short_sleeved: T,
    pub long_sleeved: T,
}

impl<T: Copy> PerCategory<T> {
    /// The same value for every category.
    pub fn all(value: T) -> Self {
        Self {
            towel: value,
            pants: value,
            short_sleeved: value,
            long_sleeved: value,
        }
    }

    pub fn get(&self, category: Category) -> T {
        match category {
            Category::Towel => self.towel,
            Category::Pants => self.pants,
            Category::ShortSleeved => self.short_sleeved,
            Category::LongSleeved => self.long_sleeved,
        }
    }
}

/// Sample counts.
impl PerCategory<usize> {
    /// The total count; `usize::MAX` when it does not fit (validation refuses it).
    pub fn total(&self) -> usize {
        Category::ALL
            .iter()
            .fold(0usize, |sum, &c| sum.saturating_add(self.get(c)))
    }

    /// The category of sample `index` of a split with these counts: towels first, then pants, short- and
    /// long-sleeved shirts.
    pub fn category_of(&self, index: usize) -> Option<Category> {
        let mut start = 0;
        for c in Category::ALL {
            start += self.get(c);
            if index < start {
                return Some(c);
            }
        }
        None
    }
}

const TOWEL_LANDMARKS: [&str; 4] = ["top_left", "top_right", "bottom_right", "bottom_left"];

const PANTS_LANDMARKS: [&str; 7] = [
    "left_waist",
    "right_waist",
    "right_hem_outer",
    "right_hem_inner",
    "crotch",
    "left_hem_inner",
    "left_hem_outer",
];

const SHIRT_LANDMARKS: [&str; 10] = [
    "left_shoulder",
    "right_shoulder",
    "right_sleeve_outer",
    "right_sleeve_inner",
    "right_armpit",
    "right_bottom",
    "left_bottom",
    "left_armpit",
    "left_sleeve_inner",
    "left_sleeve_outer",
];

impl Category {
    /// Every category, in a fixed order (the order of reports and confusion matrices).
    pub const ALL: [Category; 4] = [
        Category::Towel,
        Category::Pants,
        Category::ShortSleeved,
        Category::LongSleeved,
    ];

    /// The landmark names, clockwise in image coordinates (see the crate doc).
    pub fn landmark_names(self) -> &'static [&'static str] {
        match self {
            Category::Towel => &TOWEL_LANDMARKS,
            Category::Pants => &PANTS_LANDMARKS,
            Category::ShortSleeved | Category::LongSleeved => &SHIRT_LANDMARKS,
        }
    }

    /// M, the number of vertices of the category's polygonal model.
    pub fn landmark_count(self) -> usize {
        self.landmark_names().len()
    }

    /// The index of a landmark by name.
    pub fn landmark_index(self, name: &str) -> Option<usize> {
        self.landmark_names().iter().position(|n| *n == name)
    }

    /// The relabelings of the landmarks that describe the same garment: landmark `i` of the
    /// relabeled garment is landmark `perm[i]` of the original. A towel's model is symmetric
    /// under a half turn (its top and bottom edges are alike), so its corners are only defined
    /// up to that; every other model has the identity alone. Scoring takes the best of them.
    pub fn equivalent_labelings(self) -> &'static [&'static [usize]] {
        match self {
            Category::Towel => &[&[0, 1, 2, 3], &[2, 3, 0, 1]],
            Category::Pants => &[&[0, 1, 2, 3, 4, 5, 6]],
            Category::ShortSleeved | Category::LongSleeved => &[&[0, 1, 2, 3, 4, 5, 6, 7, 8, 9]],
        }
    }

    /// The snake_case name used in files (`short_sleeved`).
    pub fn as_str(self) -> &'static str {
        match self {
            Category::Towel => "towel",
            Category::Pants => "pants",
            Category::ShortSleeved => "short_sleeved",
            Category::LongSleeved => "long_sleeved",
        }
    }
}

impl fmt::Display for Category {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Towels whose two side lengths (each the mean of two opposite sides) differ by less than
/// this ratio are square: which side is the long one then depends on how the towel was spread,
/// not on the towel (a spread changes a side's length by a few per cent), so their corners are
/// defined only up to a quarter turn.
pub const SQUARE_TOWEL_MAX_ASPECT: f64 = 1.1;

/// The relabelings under which `truth` (landmark order, any unit) describes the same garment:
/// [`Category::equivalent_labelings`], and for a square towel (see [`SQUARE_TOWEL_MAX_ASPECT`])
/// every quarter turn.
pub fn equivalent_labelings_of(
    category: Category,
    truth: &[[f64; 2]],
) -> &'static [&'static [usize]] {
    if category == Category::Towel && truth.len() == 4 && is_square_towel(truth) {
        &[&[0, 1, 2, 3], &[1, 2, 3, 0], &[2, 3, 0, 1], &[3, 0, 1, 2]]
    } else {
        category.equivalent_labelings()
    }
}

/// Whether a towel's corners (clockwise) make a square in the sense of
/// [`SQUARE_TOWEL_MAX_ASPECT`].
fn is_square_towel(corners: &[[f64; 2]]) -> bool {
    let d =
        |i: usize, j: usize| (corners[i][0] - corners[j][0]).hypot(corners[i][1] - corners[j][1]);
    let across = (d(0, 1) + d(3, 2)) / 2.0;
    let along = (d(1, 2) + d(0, 3)) / 2.0;
    let (short, long) = (across.min(along), across.max(along));
    short > 0.0 && long < SQUARE_TOWEL_MAX_ASPECT * short
}

/// Of the relabelings of `truth` ([`equivalent_labelings_of`]), the one closest to `found` (both
/// in landmark order): landmark `i` of `found` is scored against landmark `perm[i]` of `truth`.
/// `distance` measures one pair (pixels, or centimetres on the table).
pub fn best_labeling(
    category: Category,
    found: &[[f64; 2]],
    truth: &[[f64; 2]],
    distance: impl Fn([f64; 2], [f64; 2]) -> f64,
) -> &'static [usize] {
    let cost = |perm: &[usize]| -> f64 {
        perm.iter()
            .enumerate()
            .map(|(i, &j)| distance(found[i], truth[j]))
            .sum()
    };
    equivalent_labelings_of(category, truth)
        .iter()
        .copied()
        .min_by(|a, b| cost(a).total_cmp(&cost(b)))
        .expect("every category has the identity labeling")
}

/// Per-landmark errors of `found` against `truth` (both in landmark order), under the
/// relabeling of [`best_labeling`]; `distance` measures one pair.
pub fn landmark_errors(
    category: Category,
    found: &[[f64; 2]],
    truth: &[[f64; 2]],
    distance: impl Fn([f64; 2], [f64; 2]) -> f64,
) -> Vec<f64> {
    best_labeling(category, found, truth, &distance)
        .iter()
        .enumerate()
        .map(|(i, &j)| distance(found[i], truth[j]))
        .collect()
}

/// A category name that is none of the four.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown garment category {0:?}: expected towel, pants, short-sleeved or long-sleeved")]
pub struct UnknownCategory(pub String);

impl FromStr for Category {
    type Err = UnknownCategory;

    /// Accepts the file names (`short_sleeved`) and the command-line spelling (`short-sleeved`).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().replace('-', "_").as_str() {
            "towel" => Ok(Category::Towel),
            "pants" => Ok(Category::Pants),
            "short_sleeved" => Ok(Category::ShortSleeved),
            "long_sleeved" => Ok(Category::LongSleeved),
            _ => Err(UnknownCategory(s.to_owned())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn landmark_counts_are_the_papers_model_sizes() {
        assert_eq!(Category::Towel.landmark_count(), 4);
        assert_eq!(Category::Pants.landmark_count(), 7);
        assert_eq!(Category::ShortSleeved.landmark_count(), 10);
        assert_eq!(Category::LongSleeved.landmark_count(), 10);
    }

    #[test]
    fn names_are_unique_within_a_category() {
        for c in Category::ALL {
            let names = c.landmark_names();
            for (i, a) in names.iter().enumerate() {
                assert_eq!(c.landmark_index(a), Some(i), "{c}: {a}");
            }
        }
    }

    #[test]
    fn equivalent_labelings_are_permutations_starting_with_the_identity() {
        for c in Category::ALL {
            let m = c.landmark_count();
            let labelings = c.equivalent_labelings();
            assert_eq!(labelings[0], (0..m).collect::<Vec<_>>().as_slice());
            for perm in labelings {
                let mut sorted = perm.to_vec();
                sorted.sort_unstable();
                assert_eq!(sorted, (0..m).collect::<Vec<_>>());
            }
        }
    }

    #[test]
    fn a_half_turned_towel_labeling_scores_as_exact() {
        let truth = [[0.0, 0.0], [2.0, 0.0], [2.0, 4.0], [0.0, 4.0]];
        let turned = [truth[2], truth[3], truth[0], truth[1]];
        let d = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
        assert_eq!(
            landmark_errors(Category::Towel, &turned, &truth, d),
            vec![0.0; 4]
        );
        // Pants have no such symmetry: a shifted labeling is wrong.
        let pants: Vec<[f64; 2]> = (0..7).map(|k| [f64::from(k), 0.0]).collect();
        let shifted: Vec<[f64; 2]> = (0..7).map(|k| pants[(k + 1) % 7]).collect();
        assert!(
            landmark_errors(Category::Pants, &shifted, &pants, d)
                .iter()
                .sum::<f64>()
                > 1.0
        );
    }

    /// The corners of a `w` × `h` towel, clockwise from the top left.
    fn towel(w: f64, h: f64) -> [[f64; 2]; 4] {
        [[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]]
    }

    /// `corners` labelled a quarter turn on: each label on the next corner clockwise.
    fn quarter_turned(corners: [[f64; 2]; 4]) -> [[f64; 2]; 4] {
        std::array::from_fn(|i| corners[(i + 1) % 4])
    }

    #[test]
    fn a_quarter_turned_square_towel_labeling_scores_as_exact() {
        let d = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
        // Sides 40 and 43 cm: within the square bound.
        let square = towel(40.0, 43.0);
        let found = quarter_turned(square);
        assert_eq!(
            landmark_errors(Category::Towel, &found, &square, d),
            vec![0.0; 4]
        );
        assert_eq!(
            best_labeling(Category::Towel, &found, &square, d),
            &[1, 2, 3, 0]
        );
        // Every quarter turn, and the half turn of a long towel, are equivalent; a mirror is not.
        assert_eq!(equivalent_labelings_of(Category::Towel, &square).len(), 4);
        let mirrored = [square[1], square[0], square[3], square[2]];
        let errors = landmark_errors(Category::Towel, &mirrored, &square, d);
        assert!(errors.iter().sum::<f64>() > 100.0, "{errors:?}");
    }

    #[test]
    fn a_quarter_turned_long_towel_labeling_is_wrong() {
        let d = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
        // Sides 40 and 46 cm: beyond the square bound (1.15 > 1.1).
        let long = towel(40.0, 46.0);
        assert_eq!(
            equivalent_labelings_of(Category::Towel, &long),
            Category::Towel.equivalent_labelings()
        );
        // Brute force: the best of the half-turn labelings leaves each corner on a neighbour,
        // 40 or 46 cm away.
        let errors = landmark_errors(Category::Towel, &quarter_turned(long), &long, d);
        let mut sorted = errors.clone();
        sorted.sort_by(f64::total_cmp);
        assert_eq!(sorted, vec![40.0, 40.0, 46.0, 46.0]);
        // Other categories keep their own labelings whatever their shape.
        let pants: Vec<[f64; 2]> = (0..7).map(|k| [f64::from(k), 0.0]).collect();
        assert_eq!(equivalent_labelings_of(Category::Pants, &pants).len(), 1);
    }

    #[test]
    fn parsing_round_trips_and_rejects_unknown_names() {
        for c in Category::ALL {
            assert_eq!(c.as_str().parse::<Category>(), Ok(c));
            assert_eq!(c.as_str().replace('_', "-").parse::<Category>(), Ok(c));
            let json = serde_json::to_string(&c).unwrap();
            assert_eq!(json, format!("\"{}\"", c.as_str()));
        }
        assert_eq!(
            "sock".parse::<Category>(),
            Err(UnknownCategory("sock".into()))
        );
    }
}
