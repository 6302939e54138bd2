//! A global check of a model's fit, beyond the paper's local angles: the paper leaves
//! constraints between distant vertices to future work (Stria et al. 2014, Sec. 5), and its
//! Eq. 5 energy only scores each vertex's inner angle, so a model can match a polygon with its
//! landmarks in an arrangement no garment of its category has (a shirt's armpits beside its
//! hem, a chest three times as wide as the hem, pants ten times as long as their waist is wide)
//! at a lower energy than the right model.
//!
//! `auto` passes over a fit whose landmarks fail its category's tests, in favour of the next
//! category by energy (see [`crate::recognition`]); when every category fails, the lowest
//! energy stands. Switch: [`crate::Model::auto_checks_proportions`] (`false`: the energies alone
//! choose).
//!
//! - **Shirts: the armpits lie between the hem and the shoulders.** On the body axis, from the
//!   bottom corners' midpoint to the shoulders' midpoint, the armpits' midpoint projects between
//!   [`MIN_ARMPIT_HEIGHT`] and [`MAX_ARMPIT_HEIGHT`] of the axis's length.
//! - **Shirts: the chest is about as wide as the hem.** The armpit-to-armpit distance lies
//!   between half and twice the bottom-corner-to-bottom-corner distance ([`MAX_CHEST_TO_HEM`]).
//! - **Pants are not much longer than wide.** From the waist's midpoint to the hems' midpoint
//!   (the mean of the four hem corners) is at most [`MAX_PANTS_LENGTH_TO_WAIST`] times the
//!   waist's width: trousers laid flat are some two and a half to three waist widths long,
//!   shorts one.
//! - Towels are not judged: any rectangle is a towel.
//!
//! The bounds lie wide of the garments the recognizer fits right: the synthetic ones (chest
//! over hem 0.98–1.04, armpits at 0.55–0.64 of the axis, pants 1.4–2.5 waist widths long) and
//! the real ones of `../shared/real-photos/`, a development set (0.78–1.47, 0.33–0.79, 2.2–3.0).
//!
//! Cost: O(1).

use garment::Category;

use crate::polygonal_model::{distance as dist, midpoint as mid};
use crate::recognition::Landmark;

/// The lowest the armpits' midpoint may lie on a shirt's body axis, a fraction of its length.
pub const MIN_ARMPIT_HEIGHT: f64 = 0.2;
/// The highest the armpits' midpoint may lie on a shirt's body axis, a fraction of its length.
pub const MAX_ARMPIT_HEIGHT: f64 = 0.95;
/// A shirt's chest may be at most this many times its hem's width, and at least its inverse.
pub const MAX_CHEST_TO_HEM: f64 = 2.0;
/// Pants may be at most this many waist widths long.
pub const MAX_PANTS_LENGTH_TO_WAIST: f64 = 5.0;

/// The pants landmarks the pants test uses.
const PANTS_POINTS: [&str; 6] = [
    "left_waist",
    "right_waist",
    "right_hem_outer",
    "right_hem_inner",
    "left_hem_inner",
    "left_hem_outer",
];
/// The shirt landmarks the shirt tests use.
const SHIRT_POINTS: [&str; 6] = [
    "left_shoulder",
    "right_shoulder",
    "left_armpit",
    "right_armpit",
    "left_bottom",
    "right_bottom",
];

/// Whether `category`'s landmarks (named as [`Category::landmark_names`] names them) can be a
/// garment's of that category. A set missing one of the landmarks the tests use is not judged:
/// `true`.
pub fn has_plausible_proportions(category: Category, landmarks: &[Landmark]) -> bool {
    match category {
        Category::Towel => true,
        Category::Pants => {
            let Some([lw, rw, rho, rhi, lhi, lho]) = positions(landmarks, PANTS_POINTS) else {
                return true;
            };
            let waist = mid(lw, rw);
            let hems = mid(mid(rho, rhi), mid(lho, lhi));
            dist(waist, hems) <= MAX_PANTS_LENGTH_TO_WAIST * dist(lw, rw)
        }
        Category::ShortSleeved | Category::LongSleeved => {
            let Some([ls, rs, la, ra, lb, rb]) = positions(landmarks, SHIRT_POINTS) else {
                return true;
            };
            let (shoulders, armpits, hem) = (mid(ls, rs), mid(la, ra), mid(lb, rb));
            let axis = [shoulders[0] - hem[0], shoulders[1] - hem[1]];
            let axis_sq = axis[0] * axis[0] + axis[1] * axis[1];
            let (hem_width, chest_width) = (dist(lb, rb), dist(la, ra));
            if axis_sq <= 0.0 || hem_width <= 0.0 || chest_width <= 0.0 {
                return false;
            }
            let armpit_height =
                ((armpits[0] - hem[0]) * axis[0] + (armpits[1] - hem[1]) * axis[1]) / axis_sq;
            let chest_to_hem = chest_width / hem_width;
            (MIN_ARMPIT_HEIGHT..=MAX_ARMPIT_HEIGHT).contains(&armpit_height)
                && (1.0 / MAX_CHEST_TO_HEM..=MAX_CHEST_TO_HEM).contains(&chest_to_hem)
        }
    }
}

/// The positions of the landmarks `names`, in that order; none when one is missing.
fn positions<const N: usize>(landmarks: &[Landmark], names: [&str; N]) -> Option<[[f64; 2]; N]> {
    let mut found = [[0.0; 2]; N];
    for (place, name) in found.iter_mut().zip(names) {
        let l = landmarks.iter().find(|l| l.name == name)?;
        *place = [l.x, l.y];
    }
    Some(found)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn named(category: Category, points: &[[f64; 2]]) -> Vec<Landmark> {
        category
            .landmark_names()
            .iter()
            .zip(points)
            .map(|(&name, &[x, y])| Landmark { name, x, y })
            .collect()
    }

    fn is_shirt(landmarks: &[Landmark]) -> bool {
        has_plausible_proportions(Category::ShortSleeved, landmarks)
    }

    /// A T-shape shirt, y down: shoulders at y = 0, armpits at y = 20, hem at y = 60; body 40
    /// wide at the chest, `hem` wide at the bottom; sleeves out to x = ±40.
    fn shirt(hem: f64) -> Vec<Landmark> {
        let h = hem / 2.0;
        named(
            Category::ShortSleeved,
            &[
                [-20.0, 0.0],  // left_shoulder
                [20.0, 0.0],   // right_shoulder
                [40.0, 5.0],   // right_sleeve_outer
                [40.0, 20.0],  // right_sleeve_inner
                [20.0, 20.0],  // right_armpit
                [h, 60.0],     // right_bottom
                [-h, 60.0],    // left_bottom
                [-20.0, 20.0], // left_armpit
                [-40.0, 20.0], // left_sleeve_inner
                [-40.0, 5.0],  // left_sleeve_outer
            ],
        )
    }

    /// Pants `waist` wide at y = 0, their hems 100 down, legs spread by 10 each side.
    fn pants(waist: f64) -> Vec<Landmark> {
        let w = waist / 2.0;
        named(
            Category::Pants,
            &[
                [-w, 0.0],          // left_waist
                [w, 0.0],           // right_waist
                [w + 10.0, 100.0],  // right_hem_outer
                [w - 12.0, 100.0],  // right_hem_inner
                [0.0, 30.0],        // crotch
                [-w + 12.0, 100.0], // left_hem_inner
                [-w - 10.0, 100.0], // left_hem_outer
            ],
        )
    }

    fn moved(mut landmarks: Vec<Landmark>, name: &str, to: [f64; 2]) -> Vec<Landmark> {
        let l = landmarks.iter_mut().find(|l| l.name == name).unwrap();
        (l.x, l.y) = (to[0], to[1]);
        landmarks
    }

    #[test]
    fn a_shirt_turned_and_scaled_any_way_has_plausible_proportions() {
        // Armpits at 40/60 = 0.67 of the axis, chest = hem.
        for turn_deg in [0.0_f64, 37.0, 90.0, 180.0, 271.0] {
            let (s, c) = turn_deg.to_radians().sin_cos();
            for scale in [0.1, 1.0, 25.0] {
                let turned: Vec<Landmark> = shirt(40.0)
                    .into_iter()
                    .map(|l| Landmark {
                        x: scale * (c * l.x - s * l.y) + 300.0,
                        y: scale * (s * l.x + c * l.y) - 7.0,
                        ..l
                    })
                    .collect();
                assert!(is_shirt(&turned), "{turn_deg}° ×{scale}");
            }
        }
    }

    #[test]
    fn armpits_beside_the_hem_or_above_the_shoulders_are_no_shirt() {
        // Hem at y = 60, shoulders at 0: an armpit height h puts the armpits at y = 60 − 60 h.
        let at_height = |h: f64| {
            let y = 60.0 - 60.0 * h;
            moved(
                moved(shirt(40.0), "left_armpit", [-20.0, y]),
                "right_armpit",
                [20.0, y],
            )
        };
        assert!(!is_shirt(&at_height(0.1)));
        assert!(is_shirt(&at_height(0.25)));
        assert!(is_shirt(&at_height(0.9)));
        assert!(!is_shirt(&at_height(1.05)));
        // Armpits on the hem's side of it: below the hem.
        assert!(!is_shirt(&at_height(-0.3)));
    }

    #[test]
    fn a_chest_more_than_twice_the_hem_or_less_than_half_is_no_shirt() {
        // Chest 40 wide: the hem may be 20 to 80 wide.
        assert!(!is_shirt(&shirt(19.0)));
        assert!(is_shirt(&shirt(21.0)));
        assert!(is_shirt(&shirt(79.0)));
        assert!(!is_shirt(&shirt(81.0)));
    }

    #[test]
    fn pants_more_than_five_waist_widths_long_are_no_pants() {
        // 100 long: the waist must be at least 20 wide.
        assert!(has_plausible_proportions(Category::Pants, &pants(40.0)));
        assert!(has_plausible_proportions(Category::Pants, &pants(20.5)));
        assert!(!has_plausible_proportions(Category::Pants, &pants(19.5)));
        // The shirt tests do not apply to pants, nor the pants test to shirts.
        assert!(has_plausible_proportions(Category::Pants, &shirt(81.0)));
        assert!(is_shirt(&pants(5.0)));
    }

    #[test]
    fn a_hem_collapsed_to_a_point_is_no_shirt_and_towels_or_missing_landmarks_are_not_judged() {
        let collapsed = moved(
            moved(shirt(40.0), "left_bottom", [0.0, 60.0]),
            "right_bottom",
            [0.0, 60.0],
        );
        assert!(!is_shirt(&collapsed));
        // Every corner on one point is still a towel; a shirt's landmarks are missing.
        let towel = named(Category::Towel, &[[0.0, 0.0]; 4]);
        assert!(has_plausible_proportions(Category::Towel, &towel));
        assert!(is_shirt(&towel));
        assert!(has_plausible_proportions(Category::Pants, &towel));
    }
}
