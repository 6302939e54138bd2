//! Scores of a fold against its ideal, and the criteria that make it a success.
//!
//! The ideal of a fold is its pre-fold cloth with every particle on the moving side of the
//! (ground-truth) fold line reflected across it ([`ideal_fold_cm`]); the ideal of a sequence is
//! the spread cloth folded ideally across every line in turn. The **flap** is the particles the
//! ideal moves, the **fixed part** the others. [`fold_scores`] measures, in the top view:
//!
//! - the flap's **travel**: the mean distance its particles travel in the ideal, cm (for one fold,
//!   twice their mean distance from the line). It normalises the flap's scores because it is
//!   exactly the error of doing nothing: a flap left where it was scores an error of 1 and a
//!   moved fraction of 0, whatever its size and shape (the flap's extent across the line would
//!   make that depend on the shape: a triangle's mean particle lies a third of the way out, a
//!   rectangle's half);
//! - how far the flap moved: its particles' mean distance from where they were, as a fraction
//!   of the travel;
//! - the flap's **error**: its particles' mean distance from their ideal places (SoftGym's
//!   particle distance, Lin et al. 2020, on the flap), cm and as a fraction of the travel;
//! - the fixed part's **displacement**: its particles' mean distance from where they were, cm
//!   and as a fraction of the flap's travel;
//! - **moved on top** (folds only): of the flap's particles lying over fixed ones (a fixed
//!   particle within [`LAYER_RADIUS_CM`] in the top view), the fraction higher than the nearest
//!   such fixed particle;
//! - the silhouette **IoU** with the ideal (every triangle filled, rasterised on a common grid of
//!   [`SILHOUETTE_CELL_CM`] cells, |A ∩ B| / |A ∪ B|), that of the cloth before the fold, and the
//!   **IoU gain** over doing nothing, (IoU − IoU before) / (1 − IoU before): 0 doing nothing, 1
//!   the ideal. For a fold moving a fraction f of the area, doing nothing already scores an IoU
//!   of about 1 − f, which is why the IoU alone is a lenient score;
//! - the mean distance of every particle from its ideal place, cm (SoftGym's fold metric).
//!
//! [`FoldCriteria::judge`] passes a fold when the flap moved (at least half its travel), lies in
//! place (a mean error of at most 3 cm), the fixed part stayed (a mean displacement of at most
//! 2 cm) and at least half of the flap's overlap lies on top; else it names the first criterion
//! that fails ([`FoldFault`]). The thresholds and their reasons are on [`FoldCriteria`]. The IoU
//! gain is reported beside them, not judged: for a small flap 1 − IoU before is small and the
//! raster's noise is divided by it.
//!
//! The top-view [`Raster`] is also the drape test's ([`crate::drape`]) area measure.
//!
//! Cost: O(T · a / c²) for T triangles of area a and cells of side c, plus O(P) for the
//! distances and a hash grid for the layer test.

use std::collections::HashMap;

use serde::{Deserialize, Serialize};

use crate::geometry::{FoldLine, dist, top_view};

/// Silhouette raster cell, cm: fine enough to resolve a 1 cm shift of a flap's edge.
pub const SILHOUETTE_CELL_CM: f64 = 0.5;

/// A moved particle lies over a fixed one within this top-view distance, cm.
pub const LAYER_RADIUS_CM: f64 = 1.0;

/// A particle belongs to the flap when its ideal place is farther than this from where it is, cm.
const FLAP_TRAVEL_EPS_CM: f64 = 1e-9;

/// The top view of `positions_cm` after the ideal fold across `line`, (X, Z) cm.
pub fn ideal_fold_cm(positions_cm: &[[f64; 3]], line: &FoldLine) -> Vec<[f64; 2]> {
    positions_cm
        .iter()
        .map(|&p| line.fold(top_view(p)))
        .collect()
}

/// The top view of world points, (X, Z) cm.
pub fn top_view_cm(positions_cm: &[[f64; 3]]) -> Vec<[f64; 2]> {
    positions_cm.iter().map(|&p| top_view(p)).collect()
}

/// The cells of a grid covered by a triangle soup in the top view.
#[derive(Debug, Clone, PartialEq)]
pub struct Raster {
    /// The (X, Z) cm of the grid's first cell's corner.
    pub origin: [f64; 2],
    pub cell_cm: f64,
    /// Cells along X and along Z.
    pub size: [usize; 2],
    /// Row-major (Z rows of X cells): whether the cell's centre is covered.
    pub cells: Vec<bool>,
}

impl Raster {
    /// An empty grid of `size` cells of side `cell_cm`, its corner at `origin` (X, Z) cm.
    pub fn new(origin: [f64; 2], cell_cm: f64, size: [usize; 2]) -> Self {
        Self {
            origin,
            cell_cm,
            size,
            cells: vec![false; size[0] * size[1]],
        }
    }

    /// Marks every cell whose centre lies in a triangle (either orientation).
    pub fn fill(&mut self, triangles: &[[u32; 3]], points: &[[f64; 2]]) {
        let c = self.cell_cm;
        for t in triangles {
            let [a, b, p] = t.map(|i| points[i as usize]);
            let area = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
            if area == 0.0 {
                continue;
            }
            let lo = [a[0].min(b[0]).min(p[0]), a[1].min(b[1]).min(p[1])];
            let hi = [a[0].max(b[0]).max(p[0]), a[1].max(b[1]).max(p[1])];
            let i0 = (((lo[0] - self.origin[0]) / c - 0.5).ceil().max(0.0)) as usize;
            let j0 = (((lo[1] - self.origin[1]) / c - 0.5).ceil().max(0.0)) as usize;
            let i1 = (((hi[0] - self.origin[0]) / c - 0.5).floor()) as isize;
            let j1 = (((hi[1] - self.origin[1]) / c - 0.5).floor()) as isize;
            let i1 = i1.min(self.size[0] as isize - 1);
            let j1 = j1.min(self.size[1] as isize - 1);
            let edge = |u: [f64; 2], v: [f64; 2], q: [f64; 2]| {
                ((v[0] - u[0]) * (q[1] - u[1]) - (v[1] - u[1]) * (q[0] - u[0])) * area.signum()
            };
            for j in j0 as isize..=j1 {
                for i in i0 as isize..=i1 {
                    let q = [
                        self.origin[0] + (i as f64 + 0.5) * c,
                        self.origin[1] + (j as f64 + 0.5) * c,
                    ];
                    if edge(a, b, q) >= 0.0 && edge(b, p, q) >= 0.0 && edge(p, a, q) >= 0.0 {
                        self.cells[j as usize * self.size[0] + i as usize] = true;
                    }
                }
            }
        }
    }

    /// The covered area, cm².
    pub fn covered_area_cm2(&self) -> f64 {
        self.cells.iter().filter(|&&c| c).count() as f64 * self.cell_cm * self.cell_cm
    }
}

/// The IoU of the top-view silhouettes of one triangle mesh at two sets of positions.
pub fn silhouette_iou(
    triangles: &[[u32; 3]],
    a_cm: &[[f64; 2]],
    b_cm: &[[f64; 2]],
    cell_cm: f64,
) -> f64 {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in a_cm.iter().chain(b_cm) {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if !(lo[0].is_finite() && hi[0].is_finite() && lo[1].is_finite() && hi[1].is_finite()) {
        return 0.0;
    }
    let size = [
        ((hi[0] - lo[0]) / cell_cm).ceil() as usize + 1,
        ((hi[1] - lo[1]) / cell_cm).ceil() as usize + 1,
    ];
    let mut ra = Raster::new(lo, cell_cm, size);
    let mut rb = Raster::new(lo, cell_cm, size);
    ra.fill(triangles, a_cm);
    rb.fill(triangles, b_cm);
    let (mut both, mut either) = (0usize, 0usize);
    for (x, y) in ra.cells.iter().zip(&rb.cells) {
        both += usize::from(*x && *y);
        either += usize::from(*x || *y);
    }
    if either == 0 {
        0.0
    } else {
        both as f64 / either as f64
    }
}

/// The mean distance between corresponding points, cm.
pub fn mean_distance_cm(a_cm: &[[f64; 2]], b_cm: &[[f64; 2]]) -> f64 {
    let n = a_cm.len().min(b_cm.len());
    if n == 0 {
        return 0.0;
    }
    a_cm.iter()
        .zip(b_cm)
        .map(|(&a, &b)| dist(a, b))
        .sum::<f64>()
        / n as f64
}

/// Of the `moved` particles lying over a fixed one (within `radius_cm` in the top view), the
/// fraction higher than the nearest such fixed particle; `None` when no moved particle lies over
/// a fixed one.
pub fn moved_on_top_fraction(
    positions_cm: &[[f64; 3]],
    moved: &[bool],
    radius_cm: f64,
) -> Option<f64> {
    let key = |p: [f64; 3]| {
        (
            (p[0] / radius_cm).floor() as i64,
            (p[2] / radius_cm).floor() as i64,
        )
    };
    let mut fixed: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for (i, p) in positions_cm.iter().enumerate() {
        if !moved[i] {
            fixed.entry(key(*p)).or_default().push(i);
        }
    }
    let (mut over, mut on_top) = (0usize, 0usize);
    for (i, p) in positions_cm.iter().enumerate() {
        if !moved[i] {
            continue;
        }
        let (ci, cj) = key(*p);
        let mut nearest: Option<(f64, usize)> = None;
        for dj in -1..=1 {
            for di in -1..=1 {
                for &f in fixed.get(&(ci + di, cj + dj)).into_iter().flatten() {
                    let q = positions_cm[f];
                    let d = dist(top_view(*p), top_view(q));
                    if d <= radius_cm && nearest.is_none_or(|(best, _)| d < best) {
                        nearest = Some((d, f));
                    }
                }
            }
        }
        if let Some((_, f)) = nearest {
            over += 1;
            on_top += usize::from(p[1] > positions_cm[f][1]);
        }
    }
    (over > 0).then(|| on_top as f64 / over as f64)
}

/// A fold's (or a sequence's) scores against its ideal (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FoldScores {
    /// Silhouette IoU of the cloth with the ideal.
    pub iou: f64,
    /// Silhouette IoU of the cloth before the fold (nothing done) with the ideal.
    pub unfolded_iou: f64,
    /// (iou − unfolded_iou) / (1 − unfolded_iou); none when doing nothing already is the ideal.
    pub iou_gain: Option<f64>,
    /// Mean distance of every particle from its ideal place, cm.
    pub particle_distance_cm: f64,
    /// Particles in the flap.
    pub flap_particles: usize,
    /// Mean distance the flap's particles travel in the ideal, cm: the flap's size.
    pub flap_travel_cm: f64,
    /// Mean distance the flap's particles moved, over `flap_travel_cm` (1 for an empty flap).
    pub flap_moved_fraction: f64,
    /// Mean distance of the flap's particles from their ideal places, cm.
    pub flap_error_cm: f64,
    /// `flap_error_cm` over `flap_travel_cm` (0 for an empty flap).
    pub flap_error_fraction: f64,
    /// The flap's mean offset from its ideal places along its mean travel, cm: positive when it
    /// lies beyond them, negative when short of them (0 for an empty flap). With
    /// `flap_sideways_cm` it says which way a misplaced flap is off; a flap's scatter about its
    /// places (wrinkles, a crease's radius) has no mean offset and shows only in
    /// `flap_error_cm`.
    #[serde(default)]
    pub flap_overshoot_cm: f64,
    /// The length of the flap's mean offset across its mean travel, cm (along a fold's line).
    #[serde(default)]
    pub flap_sideways_cm: f64,
    /// Mean distance the fixed part's particles moved, cm.
    pub fixed_displacement_cm: f64,
    /// `fixed_displacement_cm` over `flap_travel_cm` (0 for an empty flap).
    pub fixed_displacement_fraction: f64,
    /// Of the flap's particles over fixed ones, the fraction on top (none for a sequence, or
    /// when no flap particle lies over a fixed one).
    pub moved_on_top: Option<f64>,
}

/// The scores of the cloth moved from `before_cm` to `after_cm` (world points) against its
/// ideal top view `ideal_cm`; the layer test runs with `layer_radius_cm` when given (for one
/// fold, not a sequence).
pub fn fold_scores(
    triangles: &[[u32; 3]],
    before_cm: &[[f64; 3]],
    after_cm: &[[f64; 3]],
    ideal_cm: &[[f64; 2]],
    layer_radius_cm: Option<f64>,
) -> FoldScores {
    let before = top_view_cm(before_cm);
    let after = top_view_cm(after_cm);
    let travel: Vec<f64> = before
        .iter()
        .zip(ideal_cm)
        .map(|(&b, &i)| dist(b, i))
        .collect();
    let flap: Vec<bool> = travel.iter().map(|&t| t > FLAP_TRAVEL_EPS_CM).collect();
    // The mean of `values` over the flap (`of_flap`) or the fixed part; 0 over no particle.
    let mean = |values: &[f64], of_flap: bool| -> f64 {
        let (sum, n) = values
            .iter()
            .zip(&flap)
            .filter(|&(_, &f)| f == of_flap)
            .fold((0.0, 0usize), |(sum, n), (v, _)| (sum + v, n + 1));
        if n == 0 { 0.0 } else { sum / n as f64 }
    };
    let moved: Vec<f64> = before
        .iter()
        .zip(&after)
        .map(|(&b, &a)| dist(b, a))
        .collect();
    let error: Vec<f64> = after
        .iter()
        .zip(ideal_cm)
        .map(|(&a, &i)| dist(a, i))
        .collect();
    let flap_travel_cm = mean(&travel, true);
    let flap_error_cm = mean(&error, true);
    // The flap's mean offset from its ideal places, split along and across its mean travel.
    let mean_vector = |from: &[[f64; 2]], to: &[[f64; 2]]| -> [f64; 2] {
        let d: [Vec<f64>; 2] =
            [0, 1].map(|c| from.iter().zip(to).map(|(a, b)| b[c] - a[c]).collect());
        [mean(&d[0], true), mean(&d[1], true)]
    };
    let offset = mean_vector(ideal_cm, &after);
    let heading = mean_vector(&before, ideal_cm);
    let heading_cm = heading[0].hypot(heading[1]);
    let (flap_overshoot_cm, flap_sideways_cm) = if heading_cm > 0.0 {
        let u = [heading[0] / heading_cm, heading[1] / heading_cm];
        (
            offset[0] * u[0] + offset[1] * u[1],
            (offset[0] * u[1] - offset[1] * u[0]).abs(),
        )
    } else {
        (0.0, offset[0].hypot(offset[1]))
    };
    let fixed_displacement_cm = mean(&moved, false);
    let per_travel = |v: f64, empty: f64| {
        if flap_travel_cm > 0.0 {
            v / flap_travel_cm
        } else {
            empty
        }
    };
    let iou = silhouette_iou(triangles, &after, ideal_cm, SILHOUETTE_CELL_CM);
    let unfolded_iou = silhouette_iou(triangles, &before, ideal_cm, SILHOUETTE_CELL_CM);
    FoldScores {
        iou,
        unfolded_iou,
        iou_gain: (unfolded_iou < 1.0).then(|| (iou - unfolded_iou) / (1.0 - unfolded_iou)),
        particle_distance_cm: mean_distance_cm(&after, ideal_cm),
        flap_particles: flap.iter().filter(|&&f| f).count(),
        flap_travel_cm,
        flap_moved_fraction: per_travel(mean(&moved, true), 1.0),
        flap_error_cm,
        flap_error_fraction: per_travel(flap_error_cm, 0.0),
        flap_overshoot_cm,
        flap_sideways_cm,
        fixed_displacement_cm,
        fixed_displacement_fraction: per_travel(fixed_displacement_cm, 0.0),
        moved_on_top: layer_radius_cm.and_then(|r| moved_on_top_fraction(after_cm, &flap, r)),
    }
}

/// Why a fold (or a sequence) fails its criteria.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FoldFault {
    /// The flap moved less than [`FoldCriteria::min_flap_moved_fraction`] of its travel.
    FlapNotMoved,
    /// The flap lies more than [`FoldCriteria::max_flap_error_cm`] from its ideal place.
    Misplaced,
    /// The fixed part moved more than [`FoldCriteria::max_fixed_displacement_cm`].
    FixedPartMoved,
    /// Less than [`FoldCriteria::min_moved_on_top`] of the flap's overlap lies on top.
    FlapUnder,
}

impl FoldFault {
    pub fn as_str(self) -> &'static str {
        match self {
            FoldFault::FlapNotMoved => "flap_not_moved",
            FoldFault::Misplaced => "misplaced",
            FoldFault::FixedPartMoved => "fixed_part_moved",
            FoldFault::FlapUnder => "flap_under",
        }
    }
}

/// The thresholds a fold (and a sequence) must meet. Each bound is inclusive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FoldCriteria {
    /// The flap moves at least this fraction of its ideal travel (mean over its particles):
    /// 0.5, half way, the midpoint between a fold not done (0) and done (1).
    pub min_flap_moved_fraction: f64,
    /// The flap's mean distance from its ideal place, at most, cm: 3, the bound at which a
    /// recognised landmark counts as wrong (twice a grasp's reach from its corner); a flap laid
    /// across a line 1.5 cm off lands 3 cm off.
    pub max_flap_error_cm: f64,
    /// The fixed part's mean displacement, at most, cm: 2, the gripper's grasp radius: later
    /// folds are planned on the cloth before the first, and their grasps close within this
    /// radius of their points.
    pub max_fixed_displacement_cm: f64,
    /// Of the flap's particles over fixed ones, at least this fraction on top: 0.5, most of
    /// them (the particles at the crease, beside their own fixed neighbours, fall either way).
    pub min_moved_on_top: f64,
}

impl Default for FoldCriteria {
    fn default() -> Self {
        Self {
            min_flap_moved_fraction: 0.5,
            max_flap_error_cm: 3.0,
            max_fixed_displacement_cm: 2.0,
            min_moved_on_top: 0.5,
        }
    }
}

impl FoldCriteria {
    /// The first criterion `scores` fail, in the order of [`FoldFault`]; none when it passes. A
    /// fold whose flap lies over no fixed particle (or a sequence) has no layer to judge.
    pub fn judge(&self, scores: &FoldScores) -> Option<FoldFault> {
        if scores.flap_moved_fraction < self.min_flap_moved_fraction {
            Some(FoldFault::FlapNotMoved)
        } else if scores.flap_error_cm > self.max_flap_error_cm {
            Some(FoldFault::Misplaced)
        } else if scores.fixed_displacement_cm > self.max_fixed_displacement_cm {
            Some(FoldFault::FixedPartMoved)
        } else if scores
            .moved_on_top
            .is_some_and(|f| f < self.min_moved_on_top)
        {
            Some(FoldFault::FlapUnder)
        } else {
            None
        }
    }

    /// `fault` in words, with the score and its bound.
    pub fn explain(&self, fault: FoldFault, scores: &FoldScores) -> String {
        let what = match fault {
            FoldFault::FlapNotMoved => format!(
                "the flap moved {:.2} of its {:.1} cm travel (at least {})",
                scores.flap_moved_fraction, scores.flap_travel_cm, self.min_flap_moved_fraction
            ),
            FoldFault::Misplaced => format!(
                "the flap lies {:.2} cm from its place (at most {})",
                scores.flap_error_cm, self.max_flap_error_cm
            ),
            FoldFault::FixedPartMoved => format!(
                "the fixed part moved {:.2} cm (at most {})",
                scores.fixed_displacement_cm, self.max_fixed_displacement_cm
            ),
            FoldFault::FlapUnder => format!(
                "{:.2} of the flap's overlap lies on top (at least {})",
                scores.moved_on_top.unwrap_or_default(),
                self.min_moved_on_top
            ),
        };
        format!("{}: {what}", fault.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::lerp;

    /// A `w`×`h` grid of unit squares, two triangles each, lower-left corner at `origin`.
    fn sheet(w: usize, h: usize, origin: [f64; 2]) -> (Vec<[f64; 2]>, Vec<[u32; 3]>) {
        let points = (0..=h)
            .flat_map(|j| (0..=w).map(move |i| [origin[0] + i as f64, origin[1] + j as f64]))
            .collect();
        let idx = |i: usize, j: usize| (j * (w + 1) + i) as u32;
        let triangles = (0..h)
            .flat_map(|j| {
                (0..w).flat_map(move |i| {
                    [
                        [idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)],
                        [idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)],
                    ]
                })
            })
            .collect();
        (points, triangles)
    }

    #[test]
    fn iou_of_shifted_rectangles_is_the_analytic_ratio() {
        // 20 × 10 shifted by 5 along X: overlap 15 × 10, union 25 × 10.
        let (a, t) = sheet(20, 10, [0.0, 0.0]);
        let b: Vec<[f64; 2]> = a.iter().map(|p| [p[0] + 5.0, p[1]]).collect();
        let iou = silhouette_iou(&t, &a, &b, 0.1);
        assert!((iou - 15.0 / 25.0).abs() < 0.01, "{iou}");
        assert!((silhouette_iou(&t, &a, &a, 0.5) - 1.0).abs() < 1e-12);
        // Disjoint.
        let far: Vec<[f64; 2]> = a.iter().map(|p| [p[0] + 100.0, p[1]]).collect();
        assert_eq!(silhouette_iou(&t, &a, &far, 0.5), 0.0);
    }

    #[test]
    fn an_ideal_half_fold_of_a_flat_sheet_covers_the_fixed_half_and_an_unfolded_one_scores_half() {
        let (flat, t) = sheet(20, 10, [-10.0, 0.0]);
        let world: Vec<[f64; 3]> = flat.iter().map(|p| [p[0], 0.0, p[1]]).collect();
        let line = FoldLine::through([0.0, 0.0], [0.0, 1.0], [5.0, 0.0]).unwrap();
        let ideal = ideal_fold_cm(&world, &line);
        assert!(ideal.iter().all(|p| p[0] <= 1e-12));
        // The ideal silhouette is the fixed half: the ideal against itself is 1, the unfolded
        // sheet against it 1/2.
        assert!((silhouette_iou(&t, &ideal, &ideal, 0.25) - 1.0).abs() < 1e-12);
        let unfolded = silhouette_iou(&t, &flat, &ideal, 0.1);
        assert!((unfolded - 0.5).abs() < 0.01, "{unfolded}");
        // The moved particles are 0..20 cm from their ideal places: mean of 2|x| over x > 0.
        let d = mean_distance_cm(&top_view_cm(&world), &ideal);
        let expected = world
            .iter()
            .map(|p| if p[0] > 0.0 { 2.0 * p[0] } else { 0.0 })
            .sum::<f64>()
            / world.len() as f64;
        assert!((d - expected).abs() < 1e-12);
    }

    #[test]
    fn the_moved_layer_is_on_top_when_its_particles_are_higher() {
        // Two stacked layers of the same points: the moved one 0.3 cm above, or below.
        let (flat, _) = sheet(5, 5, [0.0, 0.0]);
        let n = flat.len();
        let layered = |moved_height: f64| -> Vec<[f64; 3]> {
            flat.iter()
                .map(|p| [p[0], 0.1, p[1]])
                .chain(flat.iter().map(|p| [p[0] + 0.1, moved_height, p[1]]))
                .collect()
        };
        let moved: Vec<bool> = (0..2 * n).map(|i| i >= n).collect();
        assert_eq!(moved_on_top_fraction(&layered(0.4), &moved, 0.6), Some(1.0));
        assert_eq!(moved_on_top_fraction(&layered(0.0), &moved, 0.6), Some(0.0));
        // Nothing under the moved layer.
        let apart: Vec<[f64; 3]> = layered(0.4)
            .into_iter()
            .enumerate()
            .map(|(i, p)| if i >= n { [p[0] + 50.0, p[1], p[2]] } else { p })
            .collect();
        assert_eq!(moved_on_top_fraction(&apart, &moved, 0.6), None);
    }
    /// A mesh of the unit grid cells whose centres `keep` holds, within `x` × `z` (cm), two
    /// triangles a cell; the particles are the kept cells' corners.
    fn grid_mesh(
        x: [i32; 2],
        z: [i32; 2],
        keep: impl Fn(f64, f64) -> bool,
    ) -> (Vec<[f64; 2]>, Vec<[u32; 3]>) {
        let mut index: HashMap<(i32, i32), u32> = HashMap::new();
        let mut points = Vec::new();
        let mut vertex = |i: i32, j: i32| -> u32 {
            *index.entry((i, j)).or_insert_with(|| {
                points.push([f64::from(i), f64::from(j)]);
                (points.len() - 1) as u32
            })
        };
        let mut triangles = Vec::new();
        for j in z[0]..z[1] {
            for i in x[0]..x[1] {
                if keep(f64::from(i) + 0.5, f64::from(j) + 0.5) {
                    let [a, b, c, d] = [
                        vertex(i, j),
                        vertex(i + 1, j),
                        vertex(i + 1, j + 1),
                        vertex(i, j + 1),
                    ];
                    triangles.extend([[a, b, c], [a, c, d]]);
                }
            }
        }
        (points, triangles)
    }

    /// A 40 × 20 cm towel, X from −20 to 20, folded in half across X = 0.
    fn towel() -> (Vec<[f64; 2]>, Vec<[u32; 3]>, FoldLine) {
        let (points, triangles) = grid_mesh([-20, 20], [0, 20], |_, _| true);
        let line = FoldLine::through([0.0, 0.0], [0.0, 1.0], [1.0, 0.0]).unwrap();
        (points, triangles, line)
    }

    /// A shirt: a 24 × 30 cm body (X from −12 to 12) with 6 × 6 cm sleeves at Z 22–28, its
    /// right side folded across X = 6.
    fn shirt() -> (Vec<[f64; 2]>, Vec<[u32; 3]>, FoldLine) {
        let (points, triangles) = grid_mesh([-18, 18], [0, 30], |x, z| {
            x.abs() < 12.0 || (22.0..28.0).contains(&z)
        });
        let line = FoldLine::through([6.0, 0.0], [6.0, 1.0], [7.0, 0.0]).unwrap();
        (points, triangles, line)
    }

    /// World points on the table (height 0) from top-view points.
    fn flat(points: &[[f64; 2]]) -> Vec<[f64; 3]> {
        points.iter().map(|p| [p[0], 0.0, p[1]]).collect()
    }

    /// The cloth after a fold: each particle's top view from `place`, the particles moved by
    /// `line` at `flap_height_cm`, the others at `fixed_height_cm`.
    fn folded(
        points: &[[f64; 2]],
        line: &FoldLine,
        place: impl Fn(usize, [f64; 2]) -> [f64; 2],
        flap_height_cm: f64,
        fixed_height_cm: f64,
    ) -> Vec<[f64; 3]> {
        points
            .iter()
            .enumerate()
            .map(|(k, &p)| {
                let q = place(k, p);
                let y = if line.signed_distance_cm(p) > 0.0 {
                    flap_height_cm
                } else {
                    fixed_height_cm
                };
                [q[0], y, q[1]]
            })
            .collect()
    }

    /// The scores and the default criteria's verdict of the fold `before` → `after` across
    /// `line`.
    fn judged(
        triangles: &[[u32; 3]],
        before: &[[f64; 3]],
        after: &[[f64; 3]],
        line: &FoldLine,
    ) -> (FoldScores, Option<FoldFault>) {
        let ideal = ideal_fold_cm(before, line);
        let s = fold_scores(triangles, before, after, &ideal, Some(LAYER_RADIUS_CM));
        (s, FoldCriteria::default().judge(&s))
    }

    #[test]
    fn a_good_fold_passes_with_no_error_and_a_full_iou_gain() {
        let (points, t, line) = towel();
        let after = folded(&points, &line, |_, p| line.fold(p), 0.5, 0.0);
        let (s, fault) = judged(&t, &flat(&points), &after, &line);
        assert_eq!(fault, None, "{s:?}");
        assert_eq!(s.flap_particles, 20 * 21);
        // The flap's particles lie 1..20 cm from the line: they travel 21 cm on average.
        assert!((s.flap_travel_cm - 21.0).abs() < 1e-12);
        assert!((s.flap_moved_fraction - 1.0).abs() < 1e-12);
        assert_eq!((s.flap_error_cm, s.fixed_displacement_cm), (0.0, 0.0));
        assert_eq!((s.flap_overshoot_cm, s.flap_sideways_cm), (0.0, 0.0));
        assert_eq!(s.moved_on_top, Some(1.0));
        assert!((s.iou - 1.0).abs() < 1e-12);
        assert!((s.unfolded_iou - 0.5).abs() < 0.01, "{}", s.unfolded_iou);
        assert!((s.iou_gain.unwrap() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn an_undone_side_fold_has_not_moved_its_flap_though_its_iou_is_three_quarters() {
        let (points, t, line) = shirt();
        let before = flat(&points);
        let (s, fault) = judged(&t, &before, &before, &line);
        assert_eq!(fault, Some(FoldFault::FlapNotMoved));
        assert_eq!(s.flap_moved_fraction, 0.0);
        assert!((s.flap_error_fraction - 1.0).abs() < 1e-12);
        // Left where it was, the flap lies its whole travel short of its places, straight back.
        assert!(
            (s.flap_overshoot_cm + s.flap_travel_cm).abs() < 1e-9,
            "{s:?}"
        );
        assert!(s.flap_sideways_cm < 1e-9, "{s:?}");
        assert_eq!(s.iou_gain, Some(0.0));
        // Ideal: the body from −12 to 6 and the left sleeve, 18·30 + 36 cm²; the shirt as it
        // lies covers it and 216 cm² more.
        assert!((s.iou - 576.0 / 792.0).abs() < 0.01, "{}", s.iou);
    }

    #[test]
    fn a_sleeve_left_behind_misplaces_the_flap_though_its_iou_is_about_0_9() {
        let (points, t, line) = shirt();
        let before = flat(&points);
        // The body's strip folds; the sleeve beyond X = 12 stays where it was.
        let after = folded(
            &points,
            &line,
            |_, p| if p[0] > 12.0 { p } else { line.fold(p) },
            0.5,
            0.0,
        );
        let (s, fault) = judged(&t, &before, &after, &line);
        assert_eq!(fault, Some(FoldFault::Misplaced), "{s:?}");
        // The strip: 6 columns of 31 particles 1..6 cm from the line; the sleeve: 6 columns of
        // 7 particles 7..12 cm from it, each left twice its distance from its place.
        let (strip_travel, sleeve_travel) = (31.0 * 2.0 * 21.0, 7.0 * 2.0 * 57.0);
        assert_eq!(s.flap_particles, 6 * 31 + 6 * 7);
        assert!((s.flap_error_cm - sleeve_travel / 228.0).abs() < 1e-9);
        let moved = strip_travel / (strip_travel + sleeve_travel);
        assert!((s.flap_moved_fraction - moved).abs() < 1e-9);
        // The sleeve's triangles at the shoulder now span X 0..13: the ideal and 72 cm² more.
        assert!((s.iou - 576.0 / 648.0).abs() < 0.01, "{}", s.iou);
        assert!(s.iou >= 0.8);
    }

    #[test]
    fn a_flap_laid_under_the_fixed_part_fails_on_its_layer() {
        let (points, t, line) = towel();
        let after = folded(&points, &line, |_, p| line.fold(p), 0.0, 0.5);
        let (s, fault) = judged(&t, &flat(&points), &after, &line);
        assert_eq!(fault, Some(FoldFault::FlapUnder), "{s:?}");
        assert_eq!(s.moved_on_top, Some(0.0));
        assert_eq!(s.flap_error_cm, 0.0);
    }

    #[test]
    fn a_fold_across_a_line_3_cm_off_misplaces_the_flap() {
        let (points, t, line) = towel();
        let before = flat(&points);
        for offset_cm in [3.0, -3.0] {
            let off = FoldLine::through([offset_cm, 0.0], [offset_cm, 1.0], [21.0, 0.0]).unwrap();
            let after = folded(&points, &line, |_, p| off.fold(p), 0.5, 0.0);
            let (s, fault) = judged(&t, &before, &after, &line);
            assert_eq!(fault, Some(FoldFault::Misplaced), "{offset_cm}: {s:?}");
            // Beyond both lines a particle lands 6 cm off; towards +X the 3 columns between
            // them (1, 2, 3 cm out) stay, 2, 4, 6 cm from their places; towards −X they lie on
            // the fixed side, and the fixed part's 3 columns there move 6, 4, 2 cm.
            let (flap_error, fixed) = if offset_cm > 0.0 {
                ((17.0 * 6.0 + 2.0 + 4.0 + 6.0) / 20.0, 0.0)
            } else {
                (6.0, 12.0 / 21.0)
            };
            assert!((s.flap_error_cm - flap_error).abs() < 1e-9, "{s:?}");
            assert!((s.fixed_displacement_cm - fixed).abs() < 1e-9, "{s:?}");
            // Folded across a line 3 cm further out, the flap lands short of its places, all
            // of its error along its travel; across one 3 cm in, beyond them. Every offset
            // points the same way, so the overshoot's size is the error.
            let overshoot = if offset_cm > 0.0 {
                -flap_error
            } else {
                flap_error
            };
            assert!((s.flap_overshoot_cm - overshoot).abs() < 1e-9, "{s:?}");
            assert!(s.flap_sideways_cm < 1e-9, "{s:?}");
        }
    }

    #[test]
    fn a_flap_laid_just_within_the_misplacement_bound_passes_and_just_beyond_fails() {
        let (points, t, line) = towel();
        let bound = FoldCriteria::default().max_flap_error_cm;
        for (shift_cm, expected) in [
            (bound - 0.01, None),
            (bound + 0.01, Some(FoldFault::Misplaced)),
        ] {
            let place = |_, p| {
                let q = line.fold(p);
                if line.signed_distance_cm(p) > 0.0 {
                    [q[0], q[1] + shift_cm]
                } else {
                    q
                }
            };
            let after = folded(&points, &line, place, 0.5, 0.0);
            let (s, fault) = judged(&t, &flat(&points), &after, &line);
            assert!((s.flap_error_cm - shift_cm).abs() < 1e-9);
            // Shifted along the line: sideways, neither short nor beyond.
            assert!(s.flap_overshoot_cm.abs() < 1e-9, "{s:?}");
            assert!((s.flap_sideways_cm - shift_cm).abs() < 1e-9, "{s:?}");
            assert_eq!(fault, expected, "{s:?}");
        }
    }

    #[test]
    fn a_fixed_part_moved_just_within_its_bound_passes_and_just_beyond_fails() {
        let (points, t, line) = towel();
        let bound = FoldCriteria::default().max_fixed_displacement_cm;
        for (shift_cm, expected) in [
            (bound - 0.01, None),
            (bound + 0.01, Some(FoldFault::FixedPartMoved)),
        ] {
            let place = |_, p| {
                if line.signed_distance_cm(p) > 0.0 {
                    line.fold(p)
                } else {
                    [p[0], p[1] + shift_cm]
                }
            };
            let after = folded(&points, &line, place, 0.5, 0.0);
            let (s, fault) = judged(&t, &flat(&points), &after, &line);
            assert!((s.fixed_displacement_cm - shift_cm).abs() < 1e-9);
            assert!((s.fixed_displacement_fraction - shift_cm / 21.0).abs() < 1e-9);
            assert_eq!(fault, expected, "{s:?}");
        }
    }

    #[test]
    fn a_flap_moved_just_over_half_way_has_moved_and_just_under_has_not() {
        let (points, t, line) = towel();
        let criteria = FoldCriteria::default();
        let bound = criteria.min_flap_moved_fraction;
        // Every flap particle the same fraction of the way to its place: misplaced, but only
        // the moved fraction is judged here.
        let lenient = FoldCriteria {
            max_flap_error_cm: f64::INFINITY,
            ..criteria
        };
        for (fraction, expected) in [
            (bound + 0.01, None),
            (bound - 0.01, Some(FoldFault::FlapNotMoved)),
        ] {
            let after = folded(
                &points,
                &line,
                |_, p| lerp(p, line.fold(p), fraction),
                0.5,
                0.0,
            );
            let (s, _) = judged(&t, &flat(&points), &after, &line);
            assert!((s.flap_moved_fraction - fraction).abs() < 1e-9);
            assert!((s.flap_error_fraction - (1.0 - fraction)).abs() < 1e-9);
            assert_eq!(lenient.judge(&s), expected, "{s:?}");
        }
    }

    #[test]
    fn a_flap_just_half_on_top_passes_and_less_fails() {
        let (points, t, line) = towel();
        let after = folded(&points, &line, |_, p| line.fold(p), 0.5, 0.0);
        let (good, _) = judged(&t, &flat(&points), &after, &line);
        let criteria = FoldCriteria::default();
        let with = |on_top: f64| FoldScores {
            moved_on_top: Some(on_top),
            ..good
        };
        assert_eq!(criteria.judge(&with(criteria.min_moved_on_top)), None);
        assert_eq!(
            criteria.judge(&with(criteria.min_moved_on_top - 0.01)),
            Some(FoldFault::FlapUnder)
        );
        // No overlap, no layer to judge.
        assert_eq!(
            criteria.judge(&FoldScores {
                moved_on_top: None,
                ..good
            }),
            None
        );
        assert_eq!(
            criteria.explain(FoldFault::FlapUnder, &with(0.25)),
            "flap_under: 0.25 of the flap's overlap lies on top (at least 0.5)"
        );
    }
}
