//! Full-resolution refinement of a low-resolution segmentation (beyond the paper).
//!
//! The paper segments at 320×256 (Sec. 4), which quantises a 1280×1024 contour to 4 px, about
//! 0.36 cm on the table: as large as the landmark errors it reports. Here the low-resolution
//! mask is lifted to full resolution as a trimap: pixels whose low-resolution cell lies farther
//! than `band_cells` cells from a cell of the other label keep its label as a hard constraint;
//! the band along the boundary is unknown. Fresh GMMs are fitted at full resolution (every
//! second pixel each way): the garment's to the pixels inside the band, the table's to all the
//! low resolution calls table, band included (the contact shadow); β is taken over the band,
//! band pixels whose colour decides them by more than [`CONFIDENT_NATS`] are labelled by it, and
//! one GrabCut graph cut (the same energy, [`crate::grabcut::graph_cut`]) labels the rest.
//! Everything runs inside the garment's bounding box grown by one cell more than the band.
//! A narrow wedge of table (between a long sleeve and the body, between the legs of pants)
//! can be closed by the low-resolution cut far beyond the band; such gaps are reopened from the
//! band's table where colour decides them, and their edges left to the same cut
//! (`reopen_closed_gaps`). So that the garment's model does not learn a closed gap's colour, it
//! is fitted again without the few surely-garment pixels whose colour is likelier the table's
//! (`garment_model`).
//!
//! The refinement's work is bounded by construction, whatever the first cut was:
//! - the band holds at most [`MAX_BAND_SHARE`] of the image's pixels (the bench's clean shirt
//!   render's band is 7.4 % of its 1280×1024 pixels, the real photos' 8–14 %; the share does
//!   not depend on the resolution); a longer boundary (a ragged first cut, texture the low
//!   resolution cut along) is not refined;
//! - the cut is left at most [`MAX_UNDECIDED_BAND_SHARE`] of the band and at most
//!   [`MAX_CUT_PX`] pixels: where colour leaves more undecided, the garment and the table are
//!   not told apart at full resolution any better than at low resolution, and the cut of such a
//!   band is slow (max-flow on a large graph with weak data terms: 29 000 such nodes take four
//!   times the clean shirt's whole segmentation). The cap is a count, not a share of the image,
//!   because it bounds the max-flow's work: a larger photo is refined only where its colour
//!   decides nearly all of the band.
//!
//! An unrefined band leaves the low-resolution mask standing ([`Refinement`] says why).
//!
//! Cost: O(W·H) over the box (at most the image) for the trimap and the GMM fits (three, on
//! every second pixel each way, at most W·H/4 samples); the colour test over at most
//! [`MAX_BAND_SHARE`]·W·H band pixels and the reopening flood (at most
//! [`MAX_REOPENED_SHARE`] of the band, and its edge); one max-flow over at most [`MAX_CUT_PX`]
//! nodes with at most four edges each.

use crate::background_model::{Trimap, TrimapLabel};
use crate::color_gmm::{ColorGmm, GmmError};
use crate::color_image::{ColorImage, Rgb, RgbSource};
use crate::grabcut::{graph_cut, smoothness_beta};
use crate::morphology::erode_square;

/// A band pixel whose log-likelihood ratio between the garment and the table models exceeds
/// this is labelled by its colour alone.
pub const CONFIDENT_NATS: f64 = 8.0;

/// The largest share of the band left to the cut; see the module doc.
pub const MAX_UNDECIDED_BAND_SHARE: f64 = 0.25;

/// The largest flood that reopens closed gaps, as a share of the band (`reopen_closed_gaps`).
pub const MAX_REOPENED_SHARE: f64 = 0.25;

/// The largest share of the surely-garment pixels left out of the garment's colour model for
/// looking like the table (`garment_model`).
pub const MAX_TABLE_COLOURED_SHARE: f64 = 0.05;

/// How far from a reopened gap's table the cut decides its edges, in pixels.
pub const REOPENED_EDGE_PX: usize = 2;

/// The largest band, as a share of the image's pixels; see the module doc.
pub const MAX_BAND_SHARE: f64 = 0.2;

/// The most pixels left to the cut (1.25 % of a 1280×1024 image); see the module doc.
pub const MAX_CUT_PX: usize = 16_384;

/// The largest band refined in an image of `image_px` pixels.
pub fn max_band_px(image_px: usize) -> usize {
    (MAX_BAND_SHARE * image_px as f64) as usize
}

/// The most pixels left to the cut of a band of `band_px` pixels.
pub fn max_cut_px(band_px: usize) -> usize {
    ((MAX_UNDECIDED_BAND_SHARE * band_px as f64) as usize).min(MAX_CUT_PX)
}

/// What the refinement of a band did.
#[derive(Debug, Clone, PartialEq)]
pub enum Refinement {
    /// The refined mask of the box (row-major over it), and how many pixels its cut labelled.
    Refined { mask: Vec<bool>, cut_px: usize },
    /// The band exceeds [`max_band_px`]: nothing past the trimap was computed.
    BandTooWide { band_px: usize, max_band_px: usize },
    /// Colour leaves more of the band undecided than [`max_cut_px`]: no cut was made.
    Undecided {
        undecided_px: usize,
        max_cut_px: usize,
    },
}

/// A rectangle of pixels `[x0, x1) × [y0, y1)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixelBox {
    pub x0: usize,
    pub y0: usize,
    pub x1: usize,
    pub y1: usize,
}

impl PixelBox {
    pub fn width(&self) -> usize {
        self.x1 - self.x0
    }

    pub fn height(&self) -> usize {
        self.y1 - self.y0
    }
}

/// Refines the box `region` of the full image, within the work bounds of the module doc;
/// pixels not `inside` a region of interest (row-major over the full image; `None`: all are)
/// stay table and take no part in the colour models.
pub fn refine_boundary(
    full: &impl RgbSource,
    low_mask: &[bool],
    low_width: usize,
    low_height: usize,
    region: PixelBox,
    band_cells: usize,
    inside: Option<&[bool]>,
    components: usize,
    gamma: f64,
) -> Result<Refinement, GmmError> {
    let (sx, sy) = (
        full.width() as f64 / low_width as f64,
        full.height() as f64 / low_height as f64,
    );
    // The low-resolution cell of every column and row of the region.
    let column_cell: Vec<usize> = (region.x0..region.x1)
        .map(|x| ((x as f64 / sx) as usize).min(low_width - 1))
        .collect();
    let row_cell: Vec<usize> = (region.y0..region.y1)
        .map(|y| ((y as f64 / sy) as usize).min(low_height - 1))
        .collect();
    let cell_of = |x: usize, y: usize| (column_cell[x - region.x0], row_cell[y - region.y0]);
    // Cells within `band_cells` of a cell of the other label are unknown.
    let inside_cells = erode_square(low_mask, low_width, low_height, band_cells);
    let outside_mask: Vec<bool> = low_mask.iter().map(|m| !m).collect();
    let outside_cells = erode_square(&outside_mask, low_width, low_height, band_cells);
    // Pixels outside the region of interest are table no model is fitted to.
    let in_region = |x: usize, y: usize| inside.is_none_or(|inside| inside[y * full.width() + x]);
    let (w, h) = (region.width(), region.height());
    let image = ColorImage::from_region(full, region.x0, region.y0, w, h);
    let mut labels = Vec::with_capacity(w * h);
    let mut band_px = 0;
    for y in region.y0..region.y1 {
        for x in region.x0..region.x1 {
            let (cx, cy) = cell_of(x, y);
            let cell = cy * low_width + cx;
            labels.push(if outside_cells[cell] || !in_region(x, y) {
                TrimapLabel::Background
            } else if inside_cells[cell] {
                TrimapLabel::Foreground
            } else {
                band_px += 1;
                TrimapLabel::Unknown
            });
        }
    }
    let image_px = full.width() * full.height();
    if band_px > max_band_px(image_px) {
        return Ok(Refinement::BandTooWide {
            band_px,
            max_band_px: max_band_px(image_px),
        });
    }
    // Colour models: the garment from the band's inside (surely garment), the table from all
    // that the low resolution calls table, the band included, so that the table right beside
    // the garment (its contact shadow) is background the model knows. Band pixels the low
    // resolution calls garment are left out of both: a closed-up gap is among them.
    let (mut fg, mut bg) = (Vec::new(), Vec::new());
    for y in (region.y0..region.y1).step_by(2) {
        for x in (region.x0..region.x1).step_by(2) {
            let (cx, cy) = cell_of(x, y);
            let cell = cy * low_width + cx;
            let z = image.get(x - region.x0, y - region.y0);
            if !in_region(x, y) {
                continue;
            }
            if inside_cells[cell] {
                fg.push(z);
            } else if !low_mask[cell] {
                bg.push(z);
            }
        }
    }
    let background = ColorGmm::fit_binary_tree(&bg, components)?;
    let foreground = garment_model(&fg, &background, components)?;
    let beta = smoothness_beta(
        &image,
        Some(&Trimap::new(w, h, labels.clone()).expect("sizes agree")),
    );
    // Band pixels whose colour alone decides them by a wide margin become hard labels: the cut
    // is left only the ambiguous strip (mixed edge pixels, shadows), a fraction of the band.
    let unknown: Vec<usize> = (0..labels.len())
        .filter(|&p| labels[p] == TrimapLabel::Unknown)
        .collect();
    let colours: Vec<Rgb> = unknown.iter().map(|&p| image.pixels()[p]).collect();
    let (to_background, to_foreground) = (
        background.log_densities(&colours),
        foreground.log_densities(&colours),
    );
    let mut undecided = 0;
    for (k, &p) in unknown.iter().enumerate() {
        // How much likelier the garment is than the table.
        let margin = f64::from(to_foreground[k] - to_background[k]);
        if margin > CONFIDENT_NATS {
            labels[p] = TrimapLabel::Foreground;
        } else if margin < -CONFIDENT_NATS {
            labels[p] = TrimapLabel::Background;
        } else {
            undecided += 1;
        }
    }
    let in_region_at = |p: usize| in_region(region.x0 + p % w, region.y0 + p / w);
    let reopened = reopen_closed_gaps(
        &image,
        &mut labels,
        &unknown,
        &in_region_at,
        &foreground,
        &background,
    );
    undecided += reopened.pixels.len();
    let max_cut_px = max_cut_px(band_px);
    if undecided > max_cut_px {
        return Ok(Refinement::Undecided {
            undecided_px: undecided,
            max_cut_px,
        });
    }
    let trimap = Trimap::new(w, h, labels).expect("sizes agree");
    Ok(Refinement::Refined {
        // The data terms of an undecided pixel, found by its place among the band's or the
        // reopened gaps' pixels (raster order each): no full-box array of them.
        mask: graph_cut(
            &image,
            &trimap,
            |p| match unknown.binary_search(&p) {
                Ok(k) => (-f64::from(to_background[k]), -f64::from(to_foreground[k])),
                Err(_) => {
                    let k = reopened
                        .pixels
                        .binary_search(&p)
                        .expect("an undecided pixel");
                    reopened.data_terms[k]
                }
            },
            gamma,
            beta,
        ),
        cut_px: undecided,
    })
}

/// The garment's colour model from the surely-garment `samples`, without those whose colour is
/// likelier the table's when they are at most [`MAX_TABLE_COLOURED_SHARE`] of them: a gap the
/// low resolution closed lies among them, and a model that has learned its colour cannot tell
/// it from the garment (`reopen_closed_gaps`). A larger share is the garment's own colour.
fn garment_model(
    samples: &[Rgb],
    background: &ColorGmm,
    components: usize,
) -> Result<ColorGmm, GmmError> {
    let first = ColorGmm::fit_binary_tree(samples, components)?;
    let (garment, table) = (
        first.log_densities(samples),
        background.log_densities(samples),
    );
    let garment_coloured: Vec<Rgb> = samples
        .iter()
        .zip(garment.iter().zip(&table))
        .filter(|(_, (g, t))| g >= t)
        .map(|(&z, _)| z)
        .collect();
    let table_coloured = samples.len() - garment_coloured.len();
    if table_coloured == 0
        || table_coloured as f64 > MAX_TABLE_COLOURED_SHARE * samples.len() as f64
    {
        return Ok(first);
    }
    ColorGmm::fit_binary_tree(&garment_coloured, components)
}

/// The pixels a gap's reopening leaves to the cut (raster order) and their data terms (the
/// table's and the garment's negative log densities).
struct ReopenedGaps {
    pixels: Vec<usize>,
    data_terms: Vec<(f64, f64)>,
}

/// Reopens the gaps the low resolution closed: a narrow wedge of table between a sleeve and
/// the body, or between the legs of pants, is a cell or less wide near its tip, and the
/// low-resolution cut labels it garment for tens of pixels beyond the band. From the band's
/// table, surely-garment pixels whose colour is table's by more than [`CONFIDENT_NATS`] become
/// table (a flood, 4-connected, inside the region of interest), and the surely-garment pixels
/// within [`REOPENED_EDGE_PX`] of them that colour does not decide are left to the cut, as the
/// band's are, so that the gap's edges are placed at full resolution. A flood of more than
/// [`MAX_REOPENED_SHARE`] of the band is no gap but table-coloured garment: it is undone.
///
/// Cost: O(band) for the seeds, one colour test for each pixel the flood and its edge touch,
/// and O(W·H) to clear the box's marks.
fn reopen_closed_gaps(
    image: &ColorImage,
    labels: &mut [TrimapLabel],
    band: &[usize],
    in_region: &impl Fn(usize) -> bool,
    foreground: &ColorGmm,
    background: &ColorGmm,
) -> ReopenedGaps {
    let (w, h) = (image.width(), image.height());
    let neighbours = |p: usize| {
        let (x, y) = (p % w, p / w);
        [
            (x > 0).then(|| p - 1),
            (x + 1 < w).then(|| p + 1),
            (y > 0).then(|| p - w),
            (y + 1 < h).then(|| p + w),
        ]
        .into_iter()
        .flatten()
    };
    // The table's and the garment's log densities of pixel `p`'s colour.
    let densities_at = |p: usize| {
        let z = image.pixels()[p];
        (background.log_density(z), foreground.log_density(z))
    };
    // Surely garment beside the band's table (the surely-table pixels lie more than a cell from
    // any garment): the seeds' neighbours.
    let mut stack: Vec<usize> = band
        .iter()
        .filter(|&&p| labels[p] == TrimapLabel::Background)
        .flat_map(|&p| neighbours(p).filter(|&q| labels[q] == TrimapLabel::Foreground))
        .collect();
    let max_flooded = (MAX_REOPENED_SHARE * band.len() as f64) as usize;
    let mut flooded = Vec::new();
    let mut tested = vec![false; labels.len()];
    while let Some(p) = stack.pop() {
        if tested[p] || labels[p] != TrimapLabel::Foreground || !in_region(p) {
            continue;
        }
        tested[p] = true;
        let (table, garment) = densities_at(p);
        if garment - table < -CONFIDENT_NATS {
            labels[p] = TrimapLabel::Background;
            flooded.push(p);
            if flooded.len() > max_flooded {
                for &q in &flooded {
                    labels[q] = TrimapLabel::Foreground;
                }
                return ReopenedGaps {
                    pixels: Vec::new(),
                    data_terms: Vec::new(),
                };
            }
            stack.extend(neighbours(p));
        }
    }
    // The flood's edge: surely-garment pixels within `REOPENED_EDGE_PX` steps that colour does
    // not decide (those it calls garment by the margin stay surely garment).
    let mut edge: Vec<(usize, (f64, f64))> = Vec::new();
    let mut ring = flooded;
    for _ in 0..REOPENED_EDGE_PX {
        let mut next = Vec::new();
        for &p in &ring {
            for q in neighbours(p) {
                if labels[q] != TrimapLabel::Foreground || !in_region(q) {
                    continue;
                }
                let (table, garment) = densities_at(q);
                if garment - table <= CONFIDENT_NATS {
                    labels[q] = TrimapLabel::Unknown;
                    edge.push((q, (-table, -garment)));
                    next.push(q);
                }
            }
        }
        ring = next;
    }
    edge.sort_unstable_by_key(|&(p, _)| p);
    let (pixels, data_terms) = edge.into_iter().unzip();
    ReopenedGaps { pixels, data_terms }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_scene::Scene;

    /// The whole of a 640×512 test image.
    const WHOLE: PixelBox = PixelBox {
        x0: 0,
        y0: 0,
        x1: 640,
        y1: 512,
    };

    #[test]
    fn a_band_colour_cannot_decide_is_left_unrefined() {
        // The "garment" is the table itself: its colour models cannot tell them apart.
        let scene = Scene::draw(
            5,
            5,
            640,
            512,
            vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
            [0.0; 3],
        );
        let low_mask: Vec<bool> = (0..160 * 128)
            .map(|i| (40..120).contains(&(i % 160)) && (30..100).contains(&(i / 160)))
            .collect();
        let refined =
            refine_boundary(&scene.image, &low_mask, 160, 128, WHOLE, 3, None, 3, 50.0).unwrap();
        assert!(
            matches!(refined, Refinement::Undecided { undecided_px, max_cut_px }
                if undecided_px > max_cut_px),
            "{refined:?}"
        );
    }

    /// The pixels of a 640×512 image whose 4×4 cell lies within `band_cells` cells (Chebyshev)
    /// of a cell of the other label of a 160×128 mask, by brute force.
    fn brute_force_band_px(low_mask: &[bool], band_cells: usize) -> usize {
        let (w, h, r) = (160isize, 128isize, band_cells as isize);
        let label = |x: isize, y: isize| low_mask[(y * w + x) as usize];
        let in_band = |x: isize, y: isize| {
            (-r..=r).any(|dy| {
                (-r..=r).any(|dx| {
                    let (nx, ny) = (x + dx, y + dy);
                    (0..w).contains(&nx) && (0..h).contains(&ny) && label(nx, ny) != label(x, y)
                })
            })
        };
        (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .filter(|&(x, y)| in_band(x, y))
            .count()
            * 16
    }

    #[test]
    fn a_ragged_first_cut_is_not_refined() {
        // A first cut that followed table texture: blobs of 3×3 cells scattered over the
        // image, so that almost every cell is near a boundary.
        let scene = Scene::random_polygon(4, 640, 512);
        let low_mask: Vec<bool> = (0..160 * 128)
            .map(|i| {
                let (bx, by) = ((i % 160) / 3, (i / 160) / 3);
                (bx * 7 + by * 13) % 5 < 2
            })
            .collect();
        let refined =
            refine_boundary(&scene.image, &low_mask, 160, 128, WHOLE, 3, None, 3, 50.0).unwrap();
        let band_px = brute_force_band_px(&low_mask, 3);
        assert!(band_px > max_band_px(640 * 512));
        assert_eq!(
            refined,
            Refinement::BandTooWide {
                band_px,
                max_band_px: max_band_px(640 * 512)
            }
        );
    }

    #[test]
    fn a_garment_band_is_refined_within_the_work_bounds() {
        for seed in 0..4 {
            let scene = Scene::random_polygon(seed, 640, 512);
            let low_mask: Vec<bool> = (0..160 * 128)
                .map(|i| {
                    let p = [
                        f64::from(i % 160) * 4.0 + 2.0,
                        f64::from(i / 160) * 4.0 + 2.0,
                    ];
                    crate::test_scene::inside(&scene.polygon, p)
                })
                .collect();
            let band_px = brute_force_band_px(&low_mask, 3);
            assert!(
                band_px <= max_band_px(640 * 512),
                "seed {seed}: band {band_px}"
            );
            match refine_boundary(&scene.image, &low_mask, 160, 128, WHOLE, 3, None, 3, 50.0)
                .unwrap()
            {
                Refinement::Refined { mask, cut_px } => {
                    assert!(cut_px <= max_cut_px(band_px), "seed {seed}");
                    assert_eq!(mask.len(), 640 * 512);
                }
                other => panic!("seed {seed}: a drawn polygon's band is refined, got {other:?}"),
            }
        }
    }

    #[test]
    fn a_gap_the_low_resolution_closed_is_reopened() {
        // A garment with a narrow wedge of table cut up into it from its lower edge (half-angle
        // 3.9°, as between a long sleeve and the body), and a first cut that closed the wedge's
        // upper 120 px, far beyond a band of 3 cells (12 px).
        let (apex, base_y, half_base) = ([320.0, 200.0], 420.0, 15.0);
        let garment = vec![
            [120.0, 100.0],
            [520.0, 100.0],
            [520.0, base_y],
            [apex[0] + half_base, base_y],
            apex,
            [apex[0] - half_base, base_y],
            [120.0, base_y],
        ];
        let scene = Scene::draw(7, 7, 640, 512, garment.clone(), [0.1, 0.45, 0.8]);
        let closed_y = 320.0;
        let half_closed = half_base * (closed_y - apex[1]) / (base_y - apex[1]);
        let mut first_cut = garment;
        first_cut.splice(
            4..5,
            [
                [apex[0] + half_closed, closed_y],
                [apex[0] - half_closed, closed_y],
            ],
        );
        let low_mask: Vec<bool> = (0..160 * 128)
            .map(|i| {
                let p = [
                    f64::from(i % 160) * 4.0 + 2.0,
                    f64::from(i / 160) * 4.0 + 2.0,
                ];
                crate::test_scene::inside(&first_cut, p)
            })
            .collect();
        let refined =
            refine_boundary(&scene.image, &low_mask, 160, 128, WHOLE, 3, None, 3, 50.0).unwrap();
        let Refinement::Refined { mask, .. } = refined else {
            panic!("the wedge's band is refined: {refined:?}");
        };
        // The wedge's table beyond the band (rows 200–307), where the first cut says garment:
        // pixels whose neighbours across the wedge are table too (not mixed with its edges).
        let beyond_band = |i: usize| (200..308).contains(&(i / 640));
        let wedge_table = (0..640 * 512)
            .filter(|&i| {
                beyond_band(i)
                    && (300..340).contains(&(i % 640))
                    && !(scene.mask[i - 1] || scene.mask[i] || scene.mask[i + 1])
            })
            .collect::<Vec<_>>();
        let reopened = wedge_table.iter().filter(|&&i| !mask[i]).count();
        assert!(
            reopened * 10 >= wedge_table.len() * 9,
            "{reopened} of the closed wedge's {} table pixels reopened",
            wedge_table.len()
        );
        // And no garment is taken for table there: the wedge's edges are placed, not smeared.
        let garment_lost = (0..640 * 512)
            .filter(|&i| beyond_band(i) && scene.mask[i] && !mask[i])
            .count();
        assert!(
            garment_lost * 10 <= wedge_table.len(),
            "{garment_lost} garment pixels called table beside {} reopened",
            reopened
        );
    }

    #[test]
    fn refinement_is_more_accurate_than_the_upsampled_mask() {
        let scene = Scene::random_polygon(3, 640, 512);
        let low = crate::color_image::area_downsample(&scene.image, 160, 128);
        // The low-resolution truth: cell centres inside the polygon (scaled by 4).
        let low_mask: Vec<bool> = (0..160 * 128)
            .map(|i| {
                let (x, y) = (
                    f64::from(i % 160) * 4.0 + 2.0,
                    f64::from(i / 160) * 4.0 + 2.0,
                );
                crate::test_scene::inside(&scene.polygon, [x, y])
            })
            .collect();
        let refined = refine_boundary(
            &scene.image,
            &low_mask,
            low.width(),
            low.height(),
            WHOLE,
            1,
            None,
            3,
            50.0,
        )
        .unwrap();
        let Refinement::Refined { mask: refined, .. } = refined else {
            panic!("a drawn polygon's colour decides most of the band: {refined:?}");
        };
        let upsampled: Vec<bool> = (0..640 * 512)
            .map(|i| low_mask[(i / 640 / 4) * 160 + (i % 640) / 4])
            .collect();
        let errors = |m: &[bool]| m.iter().zip(&scene.mask).filter(|(a, b)| a != b).count();
        let (before, after) = (errors(&upsampled), errors(&refined));
        assert!(
            after * 4 < before,
            "refined {after} wrong pixels vs upsampled {before}"
        );
    }
}
