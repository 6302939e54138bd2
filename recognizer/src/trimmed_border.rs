//! The `auto` background learned from the border strip without the pieces of it the garment
//! covers (beyond the paper).
//!
//! The paper's automatic background (Sec. 2.1) assumes that a strip along the image border shows
//! only the table. A garment whose cuffs or hem reach the border puts its own colours into the
//! strip; the table model learned from it then explains the garment as well, and the cut finds
//! no garment. Here the strip (the image's, or a region of interest's band just inside its
//! edges) is cut into [`PIECES`] pieces by direction from the image centre, equal angles;
//! a piece's colour is the mean of its pixels, and the pieces whose colours stand out
//! (Euclidean distance in RGB from the channel-wise median of all pieces' colours beyond
//! [`OUTLIER_FACTOR`] times the median piece's and beyond [`MIN_OUTLIER_DISTANCE`]), at most
//! [`DROPPED_SHARE`] of them, farthest first, are left out: the table shows on most of the
//! border, so the median is the table's, and what stands out from it lies on the table. When no
//! piece stands out there is nothing to leave out, and no second model. The remaining pixels are learned from as
//! [`BackgroundModel::learn_from_border_within`] learns. The segmentation uses this model only when the
//! whole strip's finds no garment (see [`crate::segmentation`]), since on a clean border it
//! drops table colours for nothing.
//!
//! Cost: O(W·H) to find the strip (as the plain strip), O(strip pixels) to assign them to pieces
//! and average them, O(P log P) to rank the P
//! pieces, then one GMM fit on the kept pixels.

use crate::background_model::{BackgroundError, BackgroundModel, border_strip, percentile};
use crate::color_image::{ColorImage, Rgb};

/// Pieces the border strip is cut into along the perimeter.
pub const PIECES: usize = 32;

/// The largest share of pieces left out: the most of the border a garment is taken to cover.
pub const DROPPED_SHARE: f64 = 0.25;

/// A piece stands out when its colour lies farther from the median colour than this many times
/// the median piece's distance...
pub const OUTLIER_FACTOR: f64 = 4.0;

/// ...and farther than this (RGB in [0, 1]): beyond the falloff of vignetting and a light
/// gradient across a table (a corner 12 % darker than the centre of a mid-grey table lies about
/// 0.1 from it), so that an empty table's border has no piece to leave out.
pub const MIN_OUTLIER_DISTANCE: f64 = 0.15;

/// The border strip's pixels with the piece each lies in: its direction from the image centre,
/// in [`PIECES`] equal angles clockwise on the screen from the direction to the right.
fn strip_pixels_by_piece(
    image: &ColorImage,
    inside: Option<&[bool]>,
    strip_fraction: f64,
) -> Result<Vec<(usize, Rgb)>, BackgroundError> {
    let centre = [image.width() as f64 / 2.0, image.height() as f64 / 2.0];
    Ok(border_strip(image, inside, strip_fraction)?
        .into_iter()
        .map(|[x, y]| {
            let angle = (y as f64 + 0.5 - centre[1]).atan2(x as f64 + 0.5 - centre[0]);
            let turn = angle.rem_euclid(std::f64::consts::TAU) / std::f64::consts::TAU;
            let piece = ((turn * PIECES as f64) as usize).min(PIECES - 1);
            (piece, image.get(x, y))
        })
        .collect())
}

/// The `auto` background from the border strip without the pieces that stand out from the rest
/// (at most [`DROPPED_SHARE`] of them); `None` when none stands out. See the module doc.
pub fn learn_from_trimmed_border(
    image: &ColorImage,
    inside: Option<&[bool]>,
    strip_fraction: f64,
    components: usize,
) -> Result<Option<BackgroundModel>, BackgroundError> {
    let pixels = strip_pixels_by_piece(image, inside, strip_fraction)?;
    let mut sums = [[0.0f64; 4]; PIECES];
    for (piece, rgb) in &pixels {
        let s = &mut sums[*piece];
        for c in 0..3 {
            s[c] += f64::from(rgb[c]);
        }
        s[3] += 1.0;
    }
    let means: Vec<(usize, [f64; 3])> = sums
        .iter()
        .enumerate()
        .filter(|(_, s)| s[3] > 0.0)
        .map(|(piece, s)| (piece, [s[0] / s[3], s[1] / s[3], s[2] / s[3]]))
        .collect();
    let median: [f64; 3] = std::array::from_fn(|c| {
        let mut v: Vec<f64> = means.iter().map(|(_, m)| m[c]).collect();
        v.sort_by(f64::total_cmp);
        percentile(&v, 0.5)
    });
    let mut by_distance: Vec<(f64, usize)> = means
        .iter()
        .map(|(piece, m)| {
            let d2: f64 = (0..3).map(|c| (m[c] - median[c]).powi(2)).sum();
            (d2.sqrt(), *piece)
        })
        .collect();
    // Ties keep the earlier piece, so the choice does not depend on the sort's stability.
    by_distance.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let typical = by_distance[by_distance.len() / 2].0;
    let outlier = (OUTLIER_FACTOR * typical).max(MIN_OUTLIER_DISTANCE);
    let most = (by_distance.len() as f64 * DROPPED_SHARE).floor() as usize;
    let dropped = by_distance
        .iter()
        .rev()
        .take(most)
        .take_while(|(d, _)| *d > outlier)
        .count();
    if dropped == 0 {
        return Ok(None);
    }
    let mut kept = [false; PIECES];
    for &(_, piece) in &by_distance[..by_distance.len() - dropped] {
        kept[piece] = true;
    }
    let samples: Vec<Rgb> = pixels
        .into_iter()
        .filter(|(piece, _)| kept[*piece])
        .map(|(_, rgb)| rgb)
        .collect();
    BackgroundModel::learn(&samples, components).map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::background_model::TrimapLabel;

    /// A grey table `w`×`h` with the given rectangles painted `colour`.
    fn table_with(w: usize, h: usize, rects: &[[usize; 4]], colour: Rgb) -> ColorImage {
        let pixels = (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                let on = rects
                    .iter()
                    .any(|r| (r[0]..r[2]).contains(&x) && (r[1]..r[3]).contains(&y));
                // A little deterministic texture so the table's GMM has a spread.
                let t = ((x * 7 + y * 13) % 11) as f32 / 11.0 * 0.04;
                if on {
                    colour
                } else {
                    [0.6 + t, 0.6 + t, 0.58 + t]
                }
            })
            .collect();
        ColorImage::new(w, h, pixels).unwrap()
    }

    #[test]
    fn pieces_are_directions_from_the_centre_clockwise_from_the_right() {
        // 8×8, a one-pixel strip: 28 pixels; centre (4, 4).
        let image = table_with(8, 8, &[], [0.0; 3]);
        let by = strip_pixels_by_piece(&image, None, 1.0 / 8.0).unwrap();
        assert_eq!(by.len(), 28);
        let piece = |x: usize, y: usize| {
            by[border_strip(&image, None, 1.0 / 8.0)
                .unwrap()
                .iter()
                .position(|&p| p == [x, y])
                .unwrap()]
            .0
        };
        // Pixel centres from the centre: (7, 4) at (3.5, 0.5), 8.1° below the right: piece 0 of
        // 32 (11.25° each); (4, 7) at (0.5, 3.5), 81.9°: piece 7; (0, 4) at (−3.5, 0.5), 171.9°:
        // piece 15; (4, 0) at (0.5, −3.5), 278.1°: piece 24.
        assert_eq!(piece(7, 4), 0);
        assert_eq!(piece(4, 7), 7);
        assert_eq!(piece(0, 4), 15);
        assert_eq!(piece(4, 0), 24);
    }

    #[test]
    fn a_garment_on_a_fifth_of_the_border_is_left_out_of_the_table_model() {
        // A black garment across the middle reaching the left and right borders (two cuffs),
        // covering 2 × 20 px of the 2 × (160 + 128) px perimeter.
        let (w, h) = (160, 128);
        let garment = [[0, 54, 160, 74], [50, 30, 110, 110]];
        let black = [0.05, 0.05, 0.06];
        let image = table_with(w, h, &garment, black);
        let plain = BackgroundModel::learn_from_border(&image, 0.04, 3).unwrap();
        let trimmed = learn_from_trimmed_border(&image, None, 0.04, 3)
            .unwrap()
            .unwrap();
        // The whole strip's model takes the black for table; the trimmed one calls it garment.
        assert_ne!(plain.label(black), TrimapLabel::Foreground);
        assert_eq!(trimmed.label(black), TrimapLabel::Foreground);
        assert_eq!(trimmed.label([0.62, 0.62, 0.6]), TrimapLabel::Background);
    }

    #[test]
    fn an_empty_table_under_vignetting_and_a_light_gradient_has_nothing_to_leave_out() {
        // The sensor's defaults: corners 12 % darker (vignetting), 8 % more light to the right.
        let (w, h) = (160usize, 128usize);
        let plain = table_with(w, h, &[], [0.0; 3]);
        let pixels = (0..w * h)
            .map(|i| {
                let (x, y) = ((i % w) as f32 + 0.5, (i / w) as f32 + 0.5);
                let (u, v) = (x / w as f32 * 2.0 - 1.0, y / h as f32 * 2.0 - 1.0);
                let light = (1.0 - 0.12 * (u * u + v * v) / 2.0) * (1.0 + 0.04 * u);
                plain.pixels()[i].map(|c| c * light)
            })
            .collect();
        let image = ColorImage::new(w, h, pixels).unwrap();
        assert!(
            learn_from_trimmed_border(&image, None, 0.04, 3)
                .unwrap()
                .is_none()
        );
    }
}
