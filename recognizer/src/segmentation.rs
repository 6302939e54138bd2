//! Garment segmentation, the first stage of the pipeline (Stria et al. 2014, Sec. 2.1–2.2, 4):
//! area-average the image to the segmentation size, build the trimap from the background model
//! (given, or learned from the border strip), run unsupervised GrabCut, keep the largest
//! 8-connected component and fill its holes, then refine the boundary at full resolution.
//!
//! A learned table model that does not fit the photo's light (beyond the paper, whose light is
//! fixed: a change of white balance or gamma moves every table colour, and the model then calls
//! most of the image surely garment) is replaced for that photo: the `auto` background cuts
//! first, and the table model is learned again, with as many components, from every pixel that
//! cut left to the table ([`SegmentationParams::relearn_table_under_other_light`]). The border
//! strip alone sees a thin frame of the table; the whole table the first cut found shows all
//! its colours, so the second cut is the one a model learned under this light would give.
//!
//! It decides the failure cases of a real table: no garment (nothing unlike the table, or only
//! specks), two garments (a second large component), and flags a garment touching the border.
//!
//! Cost, bounded whatever the photo shows: O(W·H) for the area downsampling and the
//! full-resolution mask; at the segmentation size w·h (at most `width_px`·`height_px`, 320×256,
//! whatever the input size), the trimap, and at most two GrabCuts (the second only when a
//! learned table is learned again), each of `grabcut.iterations` GMM fits on at most w·h
//! samples and max-flows over at most w·h nodes; then the band cut at full resolution, whose
//! band and graph are capped by [`crate::boundary_refinement`] at fixed shares of W·H.

use crate::background_model::{BackgroundError, BackgroundModel, Trimap, TrimapLabel};
use crate::boundary_refinement::{PixelBox, Refinement, refine_boundary};
use crate::color_gmm::GmmError;
use crate::color_image::{ColorImage, Rgb, RgbSource, area_downsample};
use crate::connected_components::{Components, fill_holes};
use crate::grabcut::{SegmentationError, grabcut};
use crate::model::SegmentationParams;
use crate::morphology::erode_square;

/// Why no garment mask could be produced.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GarmentMaskError {
    #[error("background model")]
    Background(#[from] BackgroundError),
    #[error(transparent)]
    GrabCut(#[from] SegmentationError),
    #[error(
        "no garment: the largest region unlike the background covers {percent:.2} % of the image (at least {min_percent:.2} % expected)"
    )]
    NoGarment { percent: f64, min_percent: f64 },
    #[error(
        "two garments: a second region covers {second_percent:.2} % of the image beside the largest's {first_percent:.2} %"
    )]
    MultipleGarments {
        first_percent: f64,
        second_percent: f64,
    },
    #[error("full-resolution refinement")]
    Refinement(#[from] GmmError),
}

/// A segmented garment.
#[derive(Debug, Clone)]
pub struct GarmentMask {
    /// Full-resolution mask, row-major, `true` on the garment.
    pub mask: Vec<bool>,
    pub width: usize,
    pub height: usize,
    /// The automatic trimap at the segmentation size (Fig. 2b).
    pub trimap: Trimap,
    /// Whether the garment touches the image border (it may be cut off).
    pub touches_border: bool,
}

/// The segmentation size for an image: fits `params`' box, keeps the aspect ratio, never
/// upsamples.
pub fn segmentation_size(
    width: usize,
    height: usize,
    params: &SegmentationParams,
) -> (usize, usize) {
    let scale = (width as f64 / params.width_px as f64)
        .max(height as f64 / params.height_px as f64)
        .max(1.0);
    (
        ((width as f64 / scale).round() as usize).clamp(1, width),
        ((height as f64 / scale).round() as usize).clamp(1, height),
    )
}

/// Learns the background model from an image of the empty table, at the segmentation size
/// (the thresholds of Eq. 3 depend on the resolution through the averaging of noise).
pub fn learn_table_background(
    table: &impl RgbSource,
    params: &SegmentationParams,
) -> Result<BackgroundModel, BackgroundError> {
    let (w, h) = segmentation_size(table.width(), table.height(), params);
    BackgroundModel::learn_from_table(&area_downsample(table, w, h), params.background_components)
}

/// The automatic trimap (Eq. 3) with two guards beyond the paper: hard foreground is eroded
/// ([`Trimap::with_eroded_foreground`]), and only the largest 8-connected region of hard foreground stays hard,
/// since one garment is one region: foreground blobs elsewhere (table texture unlike the
/// learned table) are left to the graph cut instead of forcing themselves and their colours
/// into the garment. The regions also decide "no garment" (the largest is too small) and "two
/// garments" (the second is large too).
pub fn garment_trimap(
    background: &BackgroundModel,
    small: &ColorImage,
    params: &SegmentationParams,
) -> Result<Trimap, GarmentMaskError> {
    let trimap = background
        .trimap(small)
        .with_eroded_foreground(params.trimap_erosion_px);
    let (w, h) = (trimap.width(), trimap.height());
    let foreground: Vec<bool> = trimap
        .labels()
        .iter()
        .map(|l| *l == TrimapLabel::Foreground)
        .collect();
    let components = Components::label(&foreground, w, h);
    check_garment_count(&components.sizes_descending(), w * h, params)?;
    let largest = components
        .largest()
        .expect("checked: a garment region exists");
    let labels = trimap
        .labels()
        .iter()
        .zip(&largest)
        .map(|(&l, &keep)| {
            if l == TrimapLabel::Foreground && !keep {
                TrimapLabel::Unknown
            } else {
                l
            }
        })
        .collect();
    Ok(Trimap::new(w, h, labels).expect("same size"))
}

/// "No garment" unless the largest region covers the minimum fraction of the image; "two
/// garments" if the second covers it too and is not much smaller than the first.
fn check_garment_count(
    sizes_descending: &[usize],
    pixels: usize,
    params: &SegmentationParams,
) -> Result<(), GarmentMaskError> {
    let total = pixels as f64;
    let first = sizes_descending.first().copied().unwrap_or(0) as f64;
    if first < params.min_garment_fraction * total {
        return Err(GarmentMaskError::NoGarment {
            percent: 100.0 * first / total,
            min_percent: 100.0 * params.min_garment_fraction,
        });
    }
    if let Some(&second) = sizes_descending.get(1) {
        let second = second as f64;
        if second >= params.second_garment_fraction * first
            && second >= params.min_garment_fraction * total
        {
            return Err(GarmentMaskError::MultipleGarments {
                first_percent: 100.0 * first / total,
                second_percent: 100.0 * second / total,
            });
        }
    }
    Ok(())
}

/// Segments the garment in a full-resolution image.
pub fn segment_garment(
    full: &impl RgbSource,
    background: Option<&BackgroundModel>,
    params: &SegmentationParams,
) -> Result<GarmentMask, GarmentMaskError> {
    let (w, h) = segmentation_size(full.width(), full.height(), params);
    let small = area_downsample(full, w, h);
    let cut = |background: &BackgroundModel| -> Result<(Trimap, Vec<bool>), GarmentMaskError> {
        let trimap = garment_trimap(background, &small, params)?;
        let labelling = grabcut(&small, &trimap, &params.grabcut)?;
        Ok((trimap, garment_component(&labelling, w, h, params)?))
    };
    let auto_cut = || {
        let strip = BackgroundModel::learn_from_border(
            &small,
            params.border_strip_fraction,
            params.background_components,
        )?;
        cut(&strip)
    };
    let (trimap, low_mask) = match background {
        Some(table) if params.relearn_table_under_other_light && !fits_the_light(table, &small) => {
            // The table as the `auto` background finds it, then the model learned again from
            // it; the auto cut stands if the relearned model cannot cut.
            let first = auto_cut()?;
            let relearned = BackgroundModel::learn(
                &table_pixels(&small, &first.1),
                table.gmm().components().len(),
            )?;
            cut(&relearned).unwrap_or(first)
        }
        Some(table) => cut(table)?,
        None => auto_cut()?,
    };

    let (full_w, full_h) = (full.width(), full.height());
    let refined = if params.refine_full_resolution && (full_w > w || full_h > h) {
        let region = grown_bounding_box(
            &low_mask,
            w,
            h,
            full_w,
            full_h,
            params.refinement_band_cells + 1,
        );
        match refine_boundary(
            full,
            &low_mask,
            w,
            h,
            region,
            params.refinement_band_cells,
            params.grabcut.components,
            params.grabcut.gamma,
        )? {
            Refinement::Refined { mask, .. } => Some((region, mask)),
            Refinement::BandTooWide { .. } | Refinement::Undecided { .. } => None,
        }
    } else {
        None
    };
    let mask = match refined {
        Some((region, refined)) => {
            // Empty only if the garment is thinner than the band and the cut took all of it.
            let mut refined = Components::label(&refined, region.width(), region.height())
                .largest()
                .ok_or(GarmentMaskError::NoGarment {
                    percent: 0.0,
                    min_percent: 100.0 * params.min_garment_fraction,
                })?;
            fill_holes(&mut refined, region.width(), region.height());
            let mut mask = vec![false; full_w * full_h];
            for (y, row) in refined.chunks_exact(region.width()).enumerate() {
                let start = (region.y0 + y) * full_w + region.x0;
                mask[start..start + region.width()].copy_from_slice(row);
            }
            mask
        }
        // Nearest-cell upsampling (the identity when no downsampling happened).
        None => (0..full_w * full_h)
            .map(|i| {
                let (x, y) = (i % full_w, i / full_w);
                low_mask[(y * h / full_h) * w + x * w / full_w]
            })
            .collect(),
    };
    let touches_border = (0..full_w).any(|x| mask[x] || mask[(full_h - 1) * full_w + x])
        || (0..full_h).any(|y| mask[y * full_w] || mask[y * full_w + full_w - 1]);
    Ok(GarmentMask {
        mask,
        width: full_w,
        height: full_h,
        trimap,
        touches_border,
    })
}

/// Whether a learned table model fits the photo's light: it calls at most
/// [`MAX_SURELY_GARMENT_SHARE`] of the image surely garment (Eq. 3).
fn fits_the_light(table: &BackgroundModel, small: &ColorImage) -> bool {
    let labels = table.trimap(small);
    let garment = labels
        .labels()
        .iter()
        .filter(|&&l| l == TrimapLabel::Foreground)
        .count();
    garment as f64 <= MAX_SURELY_GARMENT_SHARE * labels.labels().len() as f64
}

/// More of the image than a spread garment covers: a learned table model that calls more of
/// the photo surely garment has met other light than it was learned in.
pub const MAX_SURELY_GARMENT_SHARE: f64 = 0.75;

/// The colours of the pixels a cut left to the table, farther than [`TABLE_MARGIN_CELLS`]
/// from its garment.
fn table_pixels(small: &ColorImage, garment: &[bool]) -> Vec<Rgb> {
    let (w, h) = (small.width(), small.height());
    let outside: Vec<bool> = garment.iter().map(|&g| !g).collect();
    let table = erode_square(&outside, w, h, TABLE_MARGIN_CELLS);
    small
        .pixels()
        .iter()
        .zip(&table)
        .filter(|&(_, &t)| t)
        .map(|(&p, _)| p)
        .collect()
}

/// How far from the first cut's garment, in segmentation cells, the pixels lie that the table
/// model is learned again from (the boundary's blur and the cut's own error stay out).
pub const TABLE_MARGIN_CELLS: usize = 3;

/// The largest component with holes filled, after the no-garment and two-garment checks.
fn garment_component(
    mask: &[bool],
    w: usize,
    h: usize,
    params: &SegmentationParams,
) -> Result<Vec<bool>, GarmentMaskError> {
    let components = Components::label(mask, w, h);
    check_garment_count(&components.sizes_descending(), w * h, params)?;
    let mut largest = components
        .largest()
        .expect("checked: a garment region exists");
    fill_holes(&mut largest, w, h);
    Ok(largest)
}

/// The low-resolution mask's bounding box, grown by `cells`, in full-resolution pixels.
fn grown_bounding_box(
    low: &[bool],
    w: usize,
    h: usize,
    full_w: usize,
    full_h: usize,
    cells: usize,
) -> PixelBox {
    let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0, 0);
    for (i, _) in low.iter().enumerate().filter(|(_, m)| **m) {
        let (x, y) = (i % w, i / w);
        x0 = x0.min(x);
        y0 = y0.min(y);
        x1 = x1.max(x + 1);
        y1 = y1.max(y + 1);
    }
    let (sx, sy) = (full_w as f64 / w as f64, full_h as f64 / h as f64);
    PixelBox {
        x0: ((x0.saturating_sub(cells)) as f64 * sx).floor() as usize,
        y0: ((y0.saturating_sub(cells)) as f64 * sy).floor() as usize,
        x1: (((x1 + cells).min(w)) as f64 * sx)
            .ceil()
            .min(full_w as f64) as usize,
        y1: (((y1 + cells).min(h)) as f64 * sy)
            .ceil()
            .min(full_h as f64) as usize,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_scene::Scene;

    fn iou(a: &[bool], b: &[bool]) -> f64 {
        let inter = a.iter().zip(b).filter(|(x, y)| **x && **y).count();
        let union = a.iter().zip(b).filter(|(x, y)| **x || **y).count();
        inter as f64 / union as f64
    }

    #[test]
    fn segments_at_full_resolution_with_the_auto_background() {
        let scene = Scene::random_polygon(5, 640, 512);
        let params = SegmentationParams::default();
        let garment = segment_garment(&scene.image, None, &params).unwrap();
        let score = iou(&garment.mask, &scene.mask);
        assert!(score > 0.99, "IoU {score}");
        assert!(!garment.touches_border);
        assert_eq!(segmentation_size(640, 512, &params), (320, 256));
        assert_eq!(segmentation_size(100, 50, &params), (100, 50));
        assert_eq!(segmentation_size(1000, 1000, &params), (256, 256));
    }

    #[test]
    fn an_empty_table_is_no_garment() {
        let scene = Scene::random_polygon(6, 320, 256);
        let err = segment_garment(&scene.empty_table(), None, &SegmentationParams::default())
            .unwrap_err();
        assert!(matches!(err, GarmentMaskError::NoGarment { .. }), "{err}");
    }

    /// The light of another day: red × 1.12, blue × 0.85, then gamma 0.85.
    fn relit(image: &ColorImage) -> ColorImage {
        let pixels = image
            .pixels()
            .iter()
            .map(|z| [z[0] * 1.12, z[1], z[2] * 0.85].map(|c| c.clamp(0.0, 1.0).powf(0.85)))
            .collect();
        ColorImage::new(image.width(), image.height(), pixels).unwrap()
    }

    #[test]
    fn a_table_learned_under_other_light_is_learned_again_from_the_photo() {
        let corners = vec![[90.0, 60.0], [230.0, 70.0], [220.0, 200.0], [100.0, 190.0]];
        let scene = Scene::draw(7, 7, 320, 256, corners, [0.15, 0.55, 0.35]);
        let table = BackgroundModel::learn_from_table(&scene.empty_table(), 3).unwrap();
        let photo = relit(&scene.image);
        let as_learned = SegmentationParams {
            relearn_table_under_other_light: false,
            ..SegmentationParams::default()
        };
        // As learned, the relit table is all unlike the table: one huge region or none.
        let paper = segment_garment(&photo, Some(&table), &as_learned);
        match &paper {
            Ok(g) => assert!(iou(&g.mask, &scene.mask) < 0.5),
            Err(e) => assert!(
                matches!(
                    e,
                    GarmentMaskError::GrabCut(_) | GarmentMaskError::NoGarment { .. }
                ),
                "{e}"
            ),
        }
        let garment =
            segment_garment(&photo, Some(&table), &SegmentationParams::default()).unwrap();
        assert!(iou(&garment.mask, &scene.mask) > 0.97);
        // Under the light it was learned in, the model is used as it is: the same mask.
        let clean = |params| {
            segment_garment(&scene.image, Some(&table), &params)
                .unwrap()
                .mask
        };
        assert_eq!(clean(SegmentationParams::default()), clean(as_learned));
    }

    #[test]
    fn two_garments_are_an_error_and_a_cut_garment_is_flagged() {
        let two = vec![[40.0, 40.0], [120.0, 40.0], [120.0, 200.0], [40.0, 200.0]];
        let scene = Scene::draw(1, 1, 320, 256, two, [0.1, 0.3, 0.8]);
        let mut image = scene.image.clone();
        let other = Scene::draw(
            1,
            2,
            320,
            256,
            vec![[180.0, 40.0], [280.0, 40.0], [280.0, 200.0], [180.0, 200.0]],
            [0.8, 0.1, 0.1],
        );
        let pixels: Vec<_> = image
            .pixels()
            .iter()
            .zip(other.image.pixels())
            .zip(&other.mask)
            .map(|((a, b), m)| if *m { *b } else { *a })
            .collect();
        image = ColorImage::new(320, 256, pixels).unwrap();
        let err = segment_garment(&image, None, &SegmentationParams::default()).unwrap_err();
        assert!(
            matches!(err, GarmentMaskError::MultipleGarments { .. }),
            "{err}"
        );

        // A garment cut by the border, with the table learned from an empty-table image (the
        // `auto` background assumes the border strip is table).
        let cut = vec![[200.0, 40.0], [330.0, 40.0], [330.0, 200.0], [200.0, 200.0]];
        let scene = Scene::draw(1, 3, 320, 256, cut, [0.1, 0.3, 0.8]);
        let table = BackgroundModel::learn_from_table(&scene.empty_table(), 3).unwrap();
        let garment =
            segment_garment(&scene.image, Some(&table), &SegmentationParams::default()).unwrap();
        assert!(garment.touches_border);
        assert!(iou(&garment.mask, &scene.mask) > 0.98);
    }
}
