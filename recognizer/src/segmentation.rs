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
//! When the `auto` background finds no garment, the garment may reach the border and put its
//! colours into the strip: the cut is tried once more without the strip's pieces whose colour
//! stands out from the rest ([`crate::trimmed_border`], beyond the paper; switch:
//! [`SegmentationParams::trim_border_without_garment`]).
//!
//! When the surely-garment regions of the `auto` trimap look like two garments, they may be one
//! garment split by a print or a shadow: the cut is tried with the largest region alone, and
//! stands if it joins the others into one garment ([`SegmentationParams::join_split_garment`]).
//!
//! When a change of brightness explains part of the `auto` cut's surely garment (a lamp's spot
//! or a window's light on the table, brighter than anything in the border strip), the table is
//! learned again from all of that cut's table and the image is cut again with surely garment
//! only where no such change explains the colour
//! ([`SegmentationParams::recut_under_uneven_light`]). That first cut is made with one GrabCut
//! iteration when the border strip's trimap already shows the light (it only gives the table);
//! should the second cut find no garment, or two, the first is made in full and stands.
//! A lit part of the table apart from the garment makes the strip's trimap look like two
//! garments. Then the strip's trimap with surely garment only where no change of light explains
//! the colour is cut, before the cut that would join the regions: that cut fits the garment's
//! colour model to the lit table too, and its max-flow over the lit table's weak data terms
//! costs several times a whole segmentation. Where no light explains the regions, the join is
//! tried first.
//!
//! It decides the failure cases of a real table: no garment (nothing unlike the table, or only
//! specks), two garments (a second large component), and flags a garment touching the border.
//!
//! Cost, bounded whatever the photo shows: O(W·H) for the area downsampling and the
//! full-resolution mask; at the segmentation size w·h (at most `width_px`·`height_px`, 320×256,
//! whatever the input size), the trimap (once per background model; light's test takes eight
//! more density passes over the surely-garment pixels), and at most five GrabCuts: the `auto`
//! cut, at most three more after it (two fallbacks when it finds two garments, the unlit cut and
//! the join, or one, the trimmed strip, when it finds none; then the cut under uneven light, and
//! the first cut again in full if that fails after a one-iteration first cut), and the cut of a
//! learned table learned again; each of `grabcut.iterations` GMM fits on at most w·h samples
//! and max-flows over at most w·h nodes; then the band cut at
//! full resolution, whose band and graph are capped by [`crate::boundary_refinement`] at fixed
//! shares of W·H.

use crate::background_model::{BackgroundError, BackgroundModel, Trimap, TrimapLabel};
use crate::boundary_refinement::{PixelBox, Refinement, refine_boundary};
use crate::color_gmm::GmmError;
use crate::color_image::{ColorImage, Crop, Rgb, RgbSource, area_downsample};
use crate::connected_components::{Components, fill_holes};
use crate::grabcut::{GrabCutParams, SegmentationError, grabcut_within};
use crate::model::SegmentationParams;
use crate::morphology::erode_square;
use crate::region_of_interest::RegionOfInterest;
use crate::table_region;
use crate::trimmed_border::learn_from_trimmed_border;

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
    #[error("the region of interest does not fit the {width}×{height} px image")]
    RegionOutsideImage { width: usize, height: usize },
}

/// A segmented garment.
#[derive(Debug, Clone)]
pub struct GarmentMask {
    /// Full-resolution mask, row-major, `true` on the garment.
    pub mask: Vec<bool>,
    pub width: usize,
    pub height: usize,
    /// The automatic trimap at the segmentation size (Fig. 2b) of `trimap_region`.
    pub trimap: Trimap,
    /// The full-resolution pixels the trimap covers: the whole image, or the bounding box of
    /// the region of interest.
    pub trimap_region: PixelBox,
    /// Whether the garment touches the image border, or the region of interest's edge (it may
    /// be cut off).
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
    garment_trimap_within(background, small, None, params)
}

/// [`garment_trimap`] with the pixels outside a region (`inside`, row-major; `None`: all
/// inside) hard background.
pub fn garment_trimap_within(
    background: &BackgroundModel,
    small: &ColorImage,
    inside: Option<&[bool]>,
    params: &SegmentationParams,
) -> Result<Trimap, GarmentMaskError> {
    garment_trimap_from(trimap_within(background, small, inside), params)
}

/// [`garment_trimap`] from the trimap of Eq. 3 ([`trimap_within`]).
fn garment_trimap_from(
    eq3: Trimap,
    params: &SegmentationParams,
) -> Result<Trimap, GarmentMaskError> {
    let (trimap, components) = surely_garment_regions(eq3, params);
    check_garment_count(
        &components.sizes_descending(),
        trimap.width() * trimap.height(),
        params,
    )?;
    Ok(with_largest_region_only(&trimap, &components).expect("checked: a garment region exists"))
}

/// The trimap of Eq. 3, hard background outside `inside`.
fn trimap_within(
    background: &BackgroundModel,
    small: &ColorImage,
    inside: Option<&[bool]>,
) -> Trimap {
    restricted(background.trimap(small), inside)
}

/// The trimap, hard background outside `inside`.
fn restricted(trimap: Trimap, inside: Option<&[bool]>) -> Trimap {
    let Some(inside) = inside else {
        return trimap;
    };
    let labels = trimap
        .labels()
        .iter()
        .zip(inside)
        .map(|(&l, &i)| if i { l } else { TrimapLabel::Background })
        .collect();
    Trimap::new(trimap.width(), trimap.height(), labels).expect("same size")
}

/// The trimap of Eq. 3 (`eq3`) with eroded hard foreground, and the 8-connected regions of
/// that hard foreground.
fn surely_garment_regions(eq3: Trimap, params: &SegmentationParams) -> (Trimap, Components) {
    let trimap = eq3.with_eroded_foreground(params.trimap_erosion_px);
    let foreground: Vec<bool> = trimap
        .labels()
        .iter()
        .map(|l| *l == TrimapLabel::Foreground)
        .collect();
    let components = Components::label(&foreground, trimap.width(), trimap.height());
    (trimap, components)
}

/// The trimap with hard foreground only in the largest region, the rest of it unknown; `None`
/// without hard foreground.
fn with_largest_region_only(trimap: &Trimap, components: &Components) -> Option<Trimap> {
    let largest = components.largest()?;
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
    Trimap::new(trimap.width(), trimap.height(), labels)
}

/// The cut of a trimap whose surely-garment regions looked like two garments, when they are one:
/// the trimap keeps the largest region surely garment and leaves the others to the cut (as
/// [`garment_trimap`] does with small ones), and the answer stands only if the cut's garment
/// takes in nearly all of every region that counted as a garment ([`JOINED_SHARE`]). A garment
/// split by a print or a shadow band is joined by the cut; a second garment stays outside it,
/// and then `None`: it is two garments.
fn one_garment_split_in_the_trimap(
    background: &BackgroundModel,
    small: &ColorImage,
    inside: Option<&[bool]>,
    params: &SegmentationParams,
) -> Option<(Trimap, Vec<bool>)> {
    let (w, h) = (small.width(), small.height());
    let (hard, components) =
        surely_garment_regions(trimap_within(background, small, inside), params);
    let min_pixels = (params.min_garment_fraction * (w * h) as f64).ceil() as usize;
    let regions = components.at_least(min_pixels);
    let trimap = with_largest_region_only(&hard, &components)?;
    let labelling = grabcut_within(small, &trimap, &params.grabcut, inside).ok()?;
    let mask = garment_component(&labelling, w, h, params).ok()?;
    let in_regions = regions.iter().filter(|&&r| r).count();
    let joined = regions.iter().zip(&mask).filter(|&(&r, &m)| r && m).count();
    (joined as f64 >= JOINED_SHARE * in_regions as f64).then_some((trimap, mask))
}

/// The share of the garment-sized surely-garment regions a cut must take in to make them one
/// garment: a second garment at least [`SegmentationParams::second_garment_fraction`] the size
/// of the first brings the share below 1/(1 + 0.25) = 0.8 when it is left out.
pub const JOINED_SHARE: f64 = 0.95;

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

/// Segments the garment in a full-resolution image. With the `auto` background, a first cut
/// that looks like a whole table seen in a room is cut again inside that table
/// ([`crate::table_region`]).
pub fn segment_garment(
    full: &impl RgbSource,
    background: Option<&BackgroundModel>,
    params: &SegmentationParams,
) -> Result<GarmentMask, GarmentMaskError> {
    let first = segment_region(full, None, background, params)?;
    if background.is_some() || !params.find_table_region {
        return Ok(first);
    }
    Ok(garment_on_the_table(full, &first, params).unwrap_or(first))
}

/// The garment cut inside the table that `first` may be: `None` when `first` is no table
/// candidate, or the cut inside it finds no garment that keeps off the table's edge and covers
/// [`table_region::MIN_GARMENT_SHARE_OF_TABLE`] of it.
fn garment_on_the_table(
    full: &impl RgbSource,
    first: &GarmentMask,
    params: &SegmentationParams,
) -> Option<GarmentMask> {
    let (w, _) = segmentation_size(full.width(), full.height(), params);
    let cell_px = full.width() as f64 / w as f64;
    let table = table_region::table_candidate(
        &first.mask,
        first.width,
        first.height,
        TABLE_EDGE_MARGIN_CELLS * cell_px,
    )?;
    let roi = RegionOfInterest::polygon(table.polygon, full.width(), full.height()).ok()?;
    let garment = segment_garment_in(full, &roi, None, params).ok()?;
    let area_px = garment.mask.iter().filter(|&&m| m).count();
    (!garment.touches_border
        && area_px as f64 >= table_region::MIN_GARMENT_SHARE_OF_TABLE * table.area_px as f64)
        .then_some(garment)
}

/// How far inside a found table's edge, in segmentation cells, its region of interest begins
/// (the edge's blur with the room stays out of the table's border strip).
pub const TABLE_EDGE_MARGIN_CELLS: f64 = 2.0;

/// Segments the garment inside a region of interest of a full-resolution image: on the
/// region's bounding box, with the pixels outside the region hard table that no colour model
/// is fitted to, and the `auto` background learned from the strip just inside the region's
/// edges. The mask is the whole image's (nothing outside the region is garment); the trimap is
/// the bounding box's at its segmentation size; `touches_border` says whether the garment
/// reaches the region's edge.
pub fn segment_garment_in(
    full: &impl RgbSource,
    roi: &RegionOfInterest,
    background: Option<&BackgroundModel>,
    params: &SegmentationParams,
) -> Result<GarmentMask, GarmentMaskError> {
    let (full_w, full_h) = (full.width(), full.height());
    let b = roi.bounding_box();
    let crop = Crop::new(full, b.x0, b.y0, b.width(), b.height()).ok_or(
        GarmentMaskError::RegionOutsideImage {
            width: full_w,
            height: full_h,
        },
    )?;
    let inside = (!roi.fills_its_box()).then(|| roi.inside_mask());
    let local = segment_region(&crop, inside.as_deref(), background, params)?;
    let mut mask = vec![false; full_w * full_h];
    for (y, row) in local.mask.chunks_exact(b.width()).enumerate() {
        let start = (b.y0 + y) * full_w + b.x0;
        mask[start..start + b.width()].copy_from_slice(row);
    }
    Ok(GarmentMask {
        mask,
        width: full_w,
        height: full_h,
        trimap_region: b,
        ..local
    })
}

/// The segmentation of `full`, of which only the pixels `inside` (row-major, `None`: all) are
/// table or garment.
fn segment_region(
    full: &impl RgbSource,
    inside: Option<&[bool]>,
    background: Option<&BackgroundModel>,
    params: &SegmentationParams,
) -> Result<GarmentMask, GarmentMaskError> {
    let (full_w, full_h) = (full.width(), full.height());
    let (w, h) = segmentation_size(full_w, full_h, params);
    let small = area_downsample(full, w, h);
    // A cell is inside where the pixel under its centre is.
    let small_inside: Option<Vec<bool>> = inside.map(|inside| {
        (0..w * h)
            .map(|i| {
                let x = ((i % w) * 2 + 1) * full_w / (2 * w);
                let y = ((i / w) * 2 + 1) * full_h / (2 * h);
                inside[y * full_w + x]
            })
            .collect()
    });
    let small_inside = small_inside.as_deref();
    // GrabCut of a garment trimap (from `garment_trimap_from`) with `iterations` cycles.
    let cut_garment_trimap =
        |trimap: Trimap, iterations: usize| -> Result<(Trimap, Vec<bool>), GarmentMaskError> {
            let grabcut = GrabCutParams {
                iterations,
                ..params.grabcut
            };
            let labelling = grabcut_within(&small, &trimap, &grabcut, small_inside)?;
            Ok((trimap, garment_component(&labelling, w, h, params)?))
        };
    let cut_trimap = |eq3: Trimap| {
        cut_garment_trimap(garment_trimap_from(eq3, params)?, params.grabcut.iterations)
    };
    let cut =
        |background: &BackgroundModel| cut_trimap(trimap_within(background, &small, small_inside));
    // The border strip's cut, with the background model it cut with.
    let border_cut = || -> Result<BorderCut, GarmentMaskError> {
        let strip = BackgroundModel::learn_from_border_within(
            &small,
            small_inside,
            params.border_strip_fraction,
            params.background_components,
        )?;
        let eq3 = trimap_within(&strip, &small, small_inside);
        let hard = garment_trimap_from(eq3.clone(), params);
        // Where light explains the strip's surely garment, the cut under uneven light follows
        // and this one only gives it the table: one GrabCut iteration does (its max-flow over
        // the lit table's weak data terms is the slow part of such a photo).
        let lit = params.recut_under_uneven_light
            && hard
                .as_ref()
                .is_ok_and(|hard| explained_by_light(&strip, hard, small.pixels()));
        let iterations = if lit { 1 } else { params.grabcut.iterations };
        match hard.and_then(|hard| cut_garment_trimap(hard, iterations)) {
            Err(two @ GarmentMaskError::MultipleGarments { .. })
                if params.join_split_garment || params.recut_under_uneven_light =>
            {
                let joined = || {
                    params
                        .join_split_garment
                        .then(|| {
                            one_garment_split_in_the_trimap(&strip, &small, small_inside, params)
                        })
                        .flatten()
                };
                // A lit part of the table may be the second garment: surely garment only where
                // no light explains the colour.
                let unlit = || {
                    params
                        .recut_under_uneven_light
                        .then(|| {
                            cut_trimap(restricted(
                                strip.trimap_under_any_gain(&small, &light_gains()),
                                small_inside,
                            ))
                            .ok()
                        })
                        .flatten()
                };
                // Where light explains the surely garment, the lit table is the likelier second
                // garment, and the unlit cut is tried first (the cut that joins the regions
                // would spread the garment's colour model over the lit table: a slow cut).
                let regions_lit = params.recut_under_uneven_light
                    && explained_by_light(
                        &strip,
                        &surely_garment_regions(eq3, params).0,
                        small.pixels(),
                    );
                let one = if regions_lit {
                    unlit().or_else(joined)
                } else {
                    joined().or_else(unlit)
                };
                Ok(BorderCut {
                    background: strip,
                    first: one.ok_or(two)?,
                    lit: None,
                })
            }
            // The strip's colours may explain the garment: it reaches the border. The strip
            // without its pieces that stand out, if any do and that cuts; else the first answer.
            Err(no_garment @ GarmentMaskError::NoGarment { .. })
                if params.trim_border_without_garment =>
            {
                match learn_from_trimmed_border(
                    &small,
                    small_inside,
                    params.border_strip_fraction,
                    params.background_components,
                )? {
                    Some(trimmed) => {
                        let cut = cut(&trimmed).map_err(|_| no_garment)?;
                        Ok(BorderCut {
                            background: trimmed,
                            first: cut,
                            lit: None,
                        })
                    }
                    None => Err(no_garment),
                }
            }
            first => Ok(BorderCut {
                background: strip,
                first: first?,
                lit: Some(lit),
            }),
        }
    };
    let auto_cut = || -> Result<(Trimap, Vec<bool>), GarmentMaskError> {
        let BorderCut {
            background,
            first,
            lit,
        } = border_cut()?;
        if !params.recut_under_uneven_light {
            return Ok(first);
        }
        let recut = || cut_under_uneven_light(&small, small_inside, &first, params, cut_trimap);
        match lit {
            // A one-iteration cut: made in full when the cut under uneven light fails.
            Some(true) => recut().map_or_else(|| cut(&background), Ok),
            Some(false) => Ok(first),
            None if explained_by_light(&background, &first.0, small.pixels()) => {
                Ok(recut().unwrap_or(first))
            }
            None => Ok(first),
        }
    };
    let (trimap, low_mask) = match background {
        Some(table) => {
            let eq3 = trimap_within(table, &small, small_inside);
            if !params.relearn_table_under_other_light || fits_the_light(&eq3, small_inside) {
                cut_trimap(eq3)?
            } else {
                // The table as the `auto` background finds it, then the model learned again
                // from it; the auto cut stands if the relearned model cannot cut.
                let first = auto_cut()?;
                let relearned = BackgroundModel::learn(
                    &table_pixels(&small, &first.1, small_inside),
                    table.gmm().components().len(),
                )?;
                cut(&relearned).unwrap_or(first)
            }
        }
        None => auto_cut()?,
    };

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
            inside,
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
                    && inside.is_none_or(|inside| inside[i])
            })
            .collect(),
    };
    let outside = |x: usize, y: usize| inside.is_some_and(|inside| !inside[y * full_w + x]);
    let touches_border = (0..full_w).any(|x| mask[x] || mask[(full_h - 1) * full_w + x])
        || (0..full_h).any(|y| mask[y * full_w] || mask[y * full_w + full_w - 1])
        || (inside.is_some()
            && (1..full_h - 1).any(|y| {
                (1..full_w - 1).any(|x| {
                    mask[y * full_w + x]
                        && (outside(x - 1, y)
                            || outside(x + 1, y)
                            || outside(x, y - 1)
                            || outside(x, y + 1))
                })
            }));
    Ok(GarmentMask {
        mask,
        width: full_w,
        height: full_h,
        trimap,
        trimap_region: PixelBox {
            x0: 0,
            y0: 0,
            x1: full_w,
            y1: full_h,
        },
        touches_border,
    })
}

/// The `auto` background's first cut at the segmentation size.
struct BorderCut {
    /// The table model it cut with: the border strip's, or the trimmed strip's.
    background: BackgroundModel,
    /// Its trimap and garment.
    first: (Trimap, Vec<bool>),
    /// Whether light explains part of its surely garment, when the border strip's own trimap
    /// was tested (`None` for a fallback's cut, not tested yet). When it does, the cut is made
    /// with one GrabCut iteration: it only gives the table the model is learned again from, for
    /// the cut under uneven light.
    lit: Option<bool>,
}

/// Whether a learned table model fits the photo's light: its trimap of Eq. 3 (`labels`, from
/// [`trimap_within`]) calls at most [`MAX_SURELY_GARMENT_SHARE`] of the image (of the region
/// `inside`) surely garment.
fn fits_the_light(labels: &Trimap, inside: Option<&[bool]>) -> bool {
    let in_region = |i: usize| inside.is_none_or(|inside| inside[i]);
    let garment = (0..labels.labels().len())
        .filter(|&i| in_region(i) && labels.labels()[i] == TrimapLabel::Foreground)
        .count();
    let region = (0..labels.labels().len()).filter(|&i| in_region(i)).count();
    garment as f64 <= MAX_SURELY_GARMENT_SHARE * region as f64
}

/// More of the image than a spread garment covers: a learned table model that calls more of
/// the photo surely garment has met other light than it was learned in.
pub const MAX_SURELY_GARMENT_SHARE: f64 = 0.75;

/// The colours of the pixels a cut left to the table ([`table_cells`]).
fn table_pixels(small: &ColorImage, garment: &[bool], inside: Option<&[bool]>) -> Vec<Rgb> {
    let table = table_cells(small.width(), small.height(), garment, inside);
    small
        .pixels()
        .iter()
        .zip(&table)
        .filter(|(_, t)| **t)
        .map(|(&p, _)| p)
        .collect()
}

/// The cells a cut left to the table (inside the region), farther than [`TABLE_MARGIN_CELLS`]
/// from its garment.
fn table_cells(w: usize, h: usize, garment: &[bool], inside: Option<&[bool]>) -> Vec<bool> {
    let outside: Vec<bool> = garment.iter().map(|&g| !g).collect();
    let mut table = erode_square(&outside, w, h, TABLE_MARGIN_CELLS);
    if let Some(inside) = inside {
        table.iter_mut().zip(inside).for_each(|(t, &i)| *t &= i);
    }
    table
}

/// Whether a change of the light explains part of a trimap's surely garment (beyond the
/// paper; switch: [`SegmentationParams::recut_under_uneven_light`]). A lamp's spot or a
/// window's gradient makes part of the table brighter than anything in the border strip, and
/// Eq. 3 calls that part surely garment: a hard constraint that no colour model undoes. Such a
/// part is the table's colour times a gain, so it is no longer surely garment under
/// [`BackgroundModel::trimap_under_any_gain`] with gains within [`LIGHT_RANGE`]. True when at
/// least [`MIN_LIT_SHARE`] of the surely garment of `trimap` (over the cells `pixels`) is of
/// that kind under `background`.
fn explained_by_light(background: &BackgroundModel, trimap: &Trimap, pixels: &[Rgb]) -> bool {
    let surely: Vec<Rgb> = (trimap.labels().iter().zip(pixels))
        .filter(|&(&l, _)| l == TrimapLabel::Foreground)
        .map(|(_, &p)| p)
        .collect();
    let lit = background
        .unlike_under_every_gain(&surely, &light_gains())
        .into_iter()
        .filter(|&unlike| !unlike)
        .count();
    lit as f64 >= MIN_LIT_SHARE * surely.len() as f64
}

/// The `auto` cut `first` made again under uneven light ([`explained_by_light`]): the table
/// model is learned again from all of the table `first` found (its colours under every light
/// the table is in, not the border's alone), and the image is cut again with surely garment
/// only where no gain explains the colour; the graph cut then gives the lit table back to the
/// table by its colour models and the garment's edges. A second cut that finds no garment, or
/// two, leaves the first standing.
fn cut_under_uneven_light(
    small: &ColorImage,
    inside: Option<&[bool]>,
    first: &(Trimap, Vec<bool>),
    params: &SegmentationParams,
    cut_trimap: impl Fn(Trimap) -> Result<(Trimap, Vec<bool>), GarmentMaskError>,
) -> Option<(Trimap, Vec<bool>)> {
    let table = BackgroundModel::learn(
        &table_pixels(small, &first.1, inside),
        params.background_components,
    )
    .ok()?;
    cut_trimap(restricted(
        table.trimap_under_any_gain(small, &light_gains()),
        inside,
    ))
    .ok()
}

/// The gains other than 1 from 1/[`LIGHT_RANGE`] to [`LIGHT_RANGE`], evenly spaced in their
/// logarithm. Gain 1 is not among them because the colours they test are those Eq. 3 calls
/// surely garment, which gain 1 does not explain.
fn light_gains() -> Vec<f64> {
    let steps = LIGHT_GAIN_STEPS as i32;
    (-steps..=steps)
        .filter(|&k| k != 0)
        .map(|k| LIGHT_RANGE.powf(f64::from(k) / f64::from(steps)))
        .collect()
}

/// How much brighter or darker than the border strip part of the table may be lit: a lamp's
/// spot or a window's fall-off across a room's floor, short of a change of tone between a
/// garment and the table it lies on.
pub const LIGHT_RANGE: f64 = 1.6;

/// The gains on each side of 1 that [`light_gains`] tries.
const LIGHT_GAIN_STEPS: usize = 4;

/// The share of the `auto` cut's surely garment that a change of light must explain for the
/// cut under uneven light ([`SegmentationParams::recut_under_uneven_light`]) to run (chosen on
/// the photographed paper scenario's train split and the development photographs of
/// `../shared/real-photos/`).
pub const MIN_LIT_SHARE: f64 = 0.02;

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

    #[test]
    fn a_garment_whose_sleeves_reach_two_borders_is_found_by_the_trimmed_strip() {
        // A dark long-sleeved shape whose sleeves run off the left and right borders.
        let shirt = vec![
            [-5.0, 100.0],
            [110.0, 90.0],
            [120.0, 40.0],
            [200.0, 40.0],
            [210.0, 90.0],
            [325.0, 100.0],
            [325.0, 140.0],
            [210.0, 135.0],
            [205.0, 220.0],
            [115.0, 220.0],
            [110.0, 135.0],
            [-5.0, 140.0],
        ];
        let scene = Scene::draw(3, 3, 320, 256, shirt, [0.05, 0.05, 0.07]);
        let paper_strip = SegmentationParams {
            trim_border_without_garment: false,
            ..SegmentationParams::default()
        };
        assert!(matches!(
            segment_garment(&scene.image, None, &paper_strip),
            Err(GarmentMaskError::NoGarment { .. })
        ));
        let garment = segment_garment(&scene.image, None, &SegmentationParams::default()).unwrap();
        assert!(garment.touches_border);
        assert!(iou(&garment.mask, &scene.mask) > 0.97);
    }

    /// A 400×320 table scene placed at (120, 96) in a 640×512 room of a noisy slate blue,
    /// the table only where `table` holds (in room pixels); the image and the garment's mask.
    fn in_a_room(seed: u64, table: impl Fn(usize, usize) -> bool) -> (ColorImage, Vec<bool>) {
        let inner = Scene::random_polygon(seed, 400, 320);
        let (mut pixels, mut mask) = (Vec::new(), Vec::new());
        for y in 0..512usize {
            for x in 0..640usize {
                let (ix, iy) = (x.wrapping_sub(120), y.wrapping_sub(96));
                let on_table = ix < 400 && iy < 320 && table(x, y);
                let ripple = ((x * 7 + y * 13) % 9) as f32 * 0.01;
                pixels.push(if on_table {
                    inner.image.get(ix, iy)
                } else {
                    [0.18 + ripple, 0.22, 0.34 - ripple]
                });
                mask.push(on_table && inner.mask[iy * 400 + ix]);
            }
        }
        (ColorImage::new(640, 512, pixels).unwrap(), mask)
    }

    #[test]
    fn a_table_in_a_room_is_segmented_inside_its_rectangle() {
        let (image, truth) = in_a_room(5, |_, _| true);
        let params = SegmentationParams::default();
        // The border strip sees the room: the whole table is unlike it.
        let paper = SegmentationParams {
            find_table_region: false,
            ..params
        };
        match segment_garment(&image, None, &paper) {
            Ok(g) => assert!(iou(&g.mask, &truth) < 0.5, "{}", iou(&g.mask, &truth)),
            Err(e) => assert!(
                !matches!(e, GarmentMaskError::RegionOutsideImage { .. }),
                "{e}"
            ),
        }
        // Found, the table is cut again inside: the garment, and nothing of the room.
        let found = segment_garment(&image, None, &params).unwrap();
        let score = iou(&found.mask, &truth);
        assert!(score > 0.97, "IoU {score}");
        assert!(found.mask.iter().enumerate().all(|(i, &m)| {
            let (x, y) = (i % 640, i / 640);
            !m || ((120..520).contains(&x) && (96..416).contains(&y))
        }));
        assert!(!found.touches_border);
        let roi = RegionOfInterest::rectangle(120.0, 96.0, 520.0, 416.0, 640, 512).unwrap();
        let garment = segment_garment_in(&image, &roi, None, &params).unwrap();
        let score = iou(&garment.mask, &truth);
        assert!(score > 0.98, "IoU {score}");
        assert!(!garment.touches_border);
        // The rectangle segments exactly as the cropped image does.
        let cropped = ColorImage::from_region(&image, 120, 96, 400, 320);
        let alone = segment_garment(&cropped, None, &params).unwrap();
        for y in 0..512usize {
            for x in 0..640usize {
                let (ix, iy) = (x.wrapping_sub(120), y.wrapping_sub(96));
                let expected = ix < 400 && iy < 320 && alone.mask[iy * 400 + ix];
                assert_eq!(garment.mask[y * 640 + x], expected, "({x}, {y})");
            }
        }
    }

    #[test]
    fn a_polygonal_table_is_segmented_inside_its_polygon() {
        // The table's rectangle with its corners cut off by 60 px: the room shows inside the
        // polygon's bounding box.
        let octagon = vec![
            [180.0, 96.0],
            [460.0, 96.0],
            [520.0, 156.0],
            [520.0, 356.0],
            [460.0, 416.0],
            [180.0, 416.0],
            [120.0, 356.0],
            [120.0, 156.0],
        ];
        let on_table = |x: usize, y: usize| {
            crate::test_scene::inside(&octagon, [x as f64 + 0.5, y as f64 + 0.5])
        };
        let (image, truth) = in_a_room(6, on_table);
        let roi = RegionOfInterest::polygon(octagon.clone(), 640, 512).unwrap();
        let params = SegmentationParams::default();
        let given = segment_garment_in(&image, &roi, None, &params).unwrap();
        // The same table found by the `auto` background, with no region given.
        let found = segment_garment(&image, None, &params).unwrap();
        for garment in [given, found] {
            let score = iou(&garment.mask, &truth);
            assert!(score > 0.98, "IoU {score}");
            assert!(
                garment
                    .mask
                    .iter()
                    .enumerate()
                    .all(|(i, &m)| !m || on_table(i % 640, i / 640))
            );
        }
        // The same ROI on a smaller image does not fit it.
        let small = ColorImage::from_region(&image, 0, 0, 500, 400);
        assert_eq!(
            segment_garment_in(&small, &roi, None, &params).unwrap_err(),
            GarmentMaskError::RegionOutsideImage {
                width: 500,
                height: 400
            }
        );
    }

    #[test]
    fn a_towel_with_a_print_is_cut_as_the_towel_not_as_a_table() {
        // A convex towel (large, away from the border: a table candidate) with a small print:
        // the cut inside it finds the print, too small a share to be a garment on a table.
        let towel = vec![[90.0, 70.0], [550.0, 70.0], [550.0, 440.0], [90.0, 440.0]];
        let scene = Scene::draw(3, 3, 640, 512, towel, [0.2, 0.45, 0.75]);
        let mut pixels = scene.image.pixels().to_vec();
        for y in 230..270 {
            pixels[y * 640 + 290..y * 640 + 350].fill([0.9, 0.85, 0.2]);
        }
        let image = ColorImage::new(640, 512, pixels).unwrap();
        let params = SegmentationParams::default();
        let garment = segment_garment(&image, None, &params).unwrap();
        let score = iou(&garment.mask, &scene.mask);
        assert!(score > 0.98, "IoU {score}");
        let paper = SegmentationParams {
            find_table_region: false,
            ..params
        };
        assert_eq!(
            segment_garment(&image, None, &paper).unwrap().mask,
            garment.mask
        );
    }

    /// The border strip's cut alone (`recut_under_uneven_light` off) misses the garment of
    /// `truth` in `image` (IoU < 0.97), and the default segmentation, which cuts again under
    /// uneven light, finds it (IoU ≥ 0.97).
    fn assert_the_recut_alone_reaches_the_garment(image: &ColorImage, truth: &[bool]) {
        let params = SegmentationParams::default();
        let strip_only = SegmentationParams {
            recut_under_uneven_light: false,
            ..params
        };
        let paper = segment_garment(image, None, &strip_only)
            .map(|g| iou(&g.mask, truth))
            .unwrap_or(0.0);
        assert!(paper < 0.97, "the border strip alone: IoU {paper}");
        let score = iou(&segment_garment(image, None, &params).unwrap().mask, truth);
        assert!(
            score >= 0.97,
            "cut again: IoU {score} (strip alone {paper})"
        );
    }

    #[test]
    fn a_garment_under_a_light_gradient_and_a_bright_spot_is_cut_again_without_the_lit_table() {
        // Light rising from 0.6 to 1.0 across the table and a lamp's spot (+0.45, σ 70 px)
        // over the garment's right edge: the border strip sees the gradient but not the spot,
        // so Eq. 3 calls the spot's table surely garment, joined to the garment.
        let scene = Scene::random_polygon(5, 640, 512);
        let light = |x: f64, y: f64| {
            let spot = ((x - 470.0).powi(2) + (y - 300.0).powi(2)) / (2.0 * 70.0 * 70.0);
            0.6 + 0.4 * x / 640.0 + 0.45 * (-spot).exp()
        };
        assert_the_recut_alone_reaches_the_garment(&scene.lit(light), &scene.mask);
    }

    #[test]
    fn a_spot_that_clips_a_light_tables_red_is_cut_away_from_the_garment() {
        // A bright table (its light tone's red at 0.97 of the ceiling) and a lamp's spot
        // (+0.45, σ 60 px) at the garment's right edge: the lit table's red clips at 1 while
        // its green and blue rise, a hue no gain of the clipped colour gives back.
        let garment = vec![
            [80.0, 120.0],
            [330.0, 100.0],
            [360.0, 380.0],
            [110.0, 410.0],
        ];
        let scene = Scene::draw(4, 4, 640, 512, garment, [0.15, 0.3, 0.75]);
        let light = |x: f64, y: f64| {
            let spot = ((x - 430.0).powi(2) + (y - 250.0).powi(2)) / (2.0 * 60.0 * 60.0);
            1.35 + 0.45 * (-spot).exp()
        };
        let image = scene.lit(light);
        let clipped = image.pixels().iter().filter(|p| p[0] >= 1.0).count();
        assert!(clipped > 5000, "{clipped} pixels clipped");
        assert_the_recut_alone_reaches_the_garment(&image, &scene.mask);
    }

    #[test]
    fn a_garment_no_light_explains_keeps_the_border_strips_cut() {
        // Blue garments on the brown two-tone table under even light: no gain turns a blue
        // into the table's brown, so the first cut stands, bit for bit.
        let params = SegmentationParams::default();
        let strip_only = SegmentationParams {
            recut_under_uneven_light: false,
            ..params
        };
        for seed in [6, 7, 8] {
            let scene = Scene::random_polygon(seed, 640, 512);
            assert_eq!(
                segment_garment(&scene.image, None, &params).unwrap().mask,
                segment_garment(&scene.image, None, &strip_only)
                    .unwrap()
                    .mask,
                "seed {seed}"
            );
        }
    }

    #[test]
    fn a_bright_spot_apart_from_the_garment_is_not_a_second_garment() {
        // A lamp's spot (+0.6, σ 65 px) on the table to the right of the garment: Eq. 3 calls
        // it surely garment, a second region as large as a garment; no gain explains the
        // garment's blue, and one does the spot's brown.
        let garment = vec![
            [60.0, 140.0],
            [200.0, 110.0],
            [320.0, 150.0],
            [300.0, 400.0],
            [150.0, 420.0],
            [70.0, 330.0],
        ];
        let scene = Scene::draw(2, 2, 640, 512, garment, [0.15, 0.3, 0.75]);
        let light = |x: f64, y: f64| {
            let spot = ((x - 480.0).powi(2) + (y - 260.0).powi(2)) / (2.0 * 65.0 * 65.0);
            0.75 + 0.6 * (-spot).exp()
        };
        let image = scene.lit(light);
        let params = SegmentationParams::default();
        let strip_only = SegmentationParams {
            recut_under_uneven_light: false,
            ..params
        };
        assert!(matches!(
            segment_garment(&image, None, &strip_only),
            Err(GarmentMaskError::MultipleGarments { .. })
        ));
        let garment = segment_garment(&image, None, &params).unwrap();
        let score = iou(&garment.mask, &scene.mask);
        assert!(score >= 0.97, "IoU {score}");
    }
}
