//! Recognising a partially folded garment: the paper's polygonal models (Stria et al. 2014,
//! Sec. 3) carried through the planned folds, matched to what the camera sees after each fold by
//! the paper's own dynamic programming (Alg. 1). Recognising folded states is the paper's future
//! work (Sec. 5) and the next step of its authors' pipeline (Doumanoglou et al., "Folding
//! Clothes Autonomously", T-RO 2016), which recognises them with models of the folded states.
//!
//! **The folded-state model.** A garment's outline before the first fold is the polygon of its
//! landmarks. A fold across a line splits the outline into the part that stays and the part that
//! moves; the moved part is mirrored across the line, and the folded outline is the outline of
//! the union of the two. Its corners are the corners of the staying part, of the mirrored part,
//! and the two ends of the crease (where the line crosses the outline), those that lie on the
//! union's outline and turn it: corners closer than [`MERGE_CM`] are one (each corner keeps the
//! landmarks that lie at it, a folded towel's moved corner on the corner beneath, and the place
//! of the corner that stayed), and a corner
//! that turns the outline by less than [`MIN_TURN_DEG`] is no corner. The union is found on a
//! raster of [`RASTER_CM`] in the table plane (traced by `recognizer::moore_tracing`), so any
//! simple outline and line work, convex or not.
//!
//! **Matching.** Each corner's inner angle, seen in the camera, is the mean of its angle
//! distribution (standard deviation [`ANGLE_STD_DEG`]); the observed contour is approximated by
//! the paper's polygon approximation with [`EXTRA_VERTICES`] more vertices than the model has
//! corners, and the model is matched to it by `recognizer::model_matching` with the condition
//! that every corner is found within a radius of where the model expects it: less than half the
//! distance to the corner expected nearest it (so that no corner can be taken for another, which
//! the angles alone cannot tell on a folded rectangle), and at most [`MAX_SHIFT_CM`]. Each matched
//! corner is refined to the crossing of its two fitted edge lines (`corner_refinement`), then
//! taken to the table plane by the camera.
//!
//! Cost: O(R + C²) for the raster of R cells and C outline corners, plus the approximation and the
//! match of the recognizer (`polygon_approximation`, `model_matching`).

use recognizer::corner_refinement::refine_landmark;
use recognizer::model_matching::match_model;
use recognizer::moore_tracing::trace_outer_contour;
use recognizer::polygon_approximation::approximate_closed_curve;
use recognizer::polygonal_model::{AngleDistribution, inner_angles};
use sim::camera::Camera;

use crate::external_dataset::keypoint_map::signed_area2;
use crate::external_dataset::polygon_fill::fill;
use sim::geometry::{FoldLine, dist};

/// The raster the union of the staying and the mirrored parts is found on, cm a cell.
pub const RASTER_CM: f64 = 0.25;
/// Corners of a folded outline closer than this are one corner, cm.
pub const MERGE_CM: f64 = 3.0;
/// A corner turns the outline by at least this much, degrees.
pub const MIN_TURN_DEG: f64 = 20.0;
/// The standard deviation of a folded-state corner's angle distribution, degrees.
pub const ANGLE_STD_DEG: f64 = 20.0;
/// How many vertices the observed polygon has beyond the model's corners.
pub const EXTRA_VERTICES: usize = 4;
/// The farthest a corner is looked for from where the model expects it, cm.
pub const MAX_SHIFT_CM: f64 = 10.0;

/// One corner of a garment's outline on the table: where it is, and the garment's landmarks
/// that lie there (none at a crease's end).
#[derive(Debug, Clone, PartialEq)]
pub struct OutlineCorner {
    pub point_cm: [f64; 2],
    pub landmarks: Vec<usize>,
}

/// A garment's outline: its corners in order around it (either way round).
#[derive(Debug, Clone, PartialEq)]
pub struct Outline {
    pub corners: Vec<OutlineCorner>,
}

impl Outline {
    /// The outline of a spread garment: its landmarks, in order.
    pub fn of_landmarks(landmarks_cm: &[[f64; 2]]) -> Self {
        Self {
            corners: landmarks_cm
                .iter()
                .enumerate()
                .map(|(i, &p)| OutlineCorner {
                    point_cm: p,
                    landmarks: vec![i],
                })
                .collect(),
        }
    }

    /// The corners' points, in order.
    pub fn points(&self) -> Vec<[f64; 2]> {
        self.corners.iter().map(|c| c.point_cm).collect()
    }

    /// The outline after the ideal fold across `line` (see the module doc); `None` when nothing
    /// of it is left (an outline of fewer than three corners).
    pub fn folded(&self, line: &FoldLine) -> Option<Self> {
        let (staying, moving) = split(&self.corners, line);
        let mirrored: Vec<OutlineCorner> = moving
            .iter()
            .map(|c| OutlineCorner {
                point_cm: line.mirror(c.point_cm),
                landmarks: c.landmarks.clone(),
            })
            .collect();
        let parts: Vec<Vec<[f64; 2]>> = [&staying, &mirrored]
            .iter()
            .filter(|p| p.len() >= 3)
            .map(|p| p.iter().map(|c| c.point_cm).collect())
            .collect();
        let traced = union_outline(&parts)?;
        // Candidates on the union's outline, those that stay first, so that a moved corner
        // laid on one that stays is merged into it and the corner keeps the place of the one
        // beneath (where the plan put it, not where the fold should have laid the other).
        let on_outline = |corners: Vec<OutlineCorner>| -> Vec<(usize, OutlineCorner)> {
            corners
                .into_iter()
                .filter_map(|c| {
                    let (index, d) = nearest(&traced, c.point_cm);
                    (d <= 2.0 * RASTER_CM + 1e-9).then_some((index, c))
                })
                .collect()
        };
        let mut merged: Vec<(usize, OutlineCorner)> = Vec::new();
        for (index, c) in on_outline(staying).into_iter().chain(on_outline(mirrored)) {
            match merged
                .iter_mut()
                .find(|(_, k)| dist(k.point_cm, c.point_cm) < MERGE_CM)
            {
                Some((_, k)) => {
                    k.landmarks.extend(&c.landmarks);
                    k.landmarks.sort_unstable();
                    k.landmarks.dedup();
                }
                None => merged.push((index, c)),
            }
        }
        merged.sort_by_key(|(index, _)| *index);
        let mut corners: Vec<OutlineCorner> = merged.into_iter().map(|(_, c)| c).collect();
        // Drop the corners that hardly turn the outline, flattest first.
        while corners.len() > 3 {
            let points: Vec<[f64; 2]> = corners.iter().map(|c| c.point_cm).collect();
            let (flattest, turn) = turns_deg(&points)
                .into_iter()
                .enumerate()
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .expect("corners");
            if turn >= MIN_TURN_DEG {
                break;
            }
            corners.remove(flattest);
        }
        (corners.len() >= 3).then_some(Self { corners })
    }
}

/// The index of the point of `points` nearest `p`, and its distance.
fn nearest(points: &[[f64; 2]], p: [f64; 2]) -> (usize, f64) {
    points
        .iter()
        .enumerate()
        .map(|(i, &q)| (i, dist(p, q)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("a traced outline has points")
}

/// How much the polygon turns at each vertex, degrees in [0, 180]: how far its inner angle is
/// from a straight one, whichever way the polygon runs.
fn turns_deg(points: &[[f64; 2]]) -> Vec<f64> {
    inner_angles(points)
        .into_iter()
        .map(|a| (std::f64::consts::PI - a).abs().to_degrees())
        .collect()
}

/// The outline split by `line`: the staying part and the moving part (Sutherland–Hodgman against
/// each half-plane), each with the crease's points where the outline crosses the line.
fn split(corners: &[OutlineCorner], line: &FoldLine) -> (Vec<OutlineCorner>, Vec<OutlineCorner>) {
    let mut staying = Vec::new();
    let mut moving = Vec::new();
    let n = corners.len();
    for i in 0..n {
        let (a, b) = (&corners[i], &corners[(i + 1) % n]);
        let (da, db) = (
            line.signed_distance_cm(a.point_cm),
            line.signed_distance_cm(b.point_cm),
        );
        if da <= 0.0 {
            staying.push(a.clone());
        }
        if da > 0.0 {
            moving.push(a.clone());
        }
        if (da <= 0.0) != (db <= 0.0) {
            let t = da / (da - db);
            let crease = OutlineCorner {
                point_cm: [
                    a.point_cm[0] + t * (b.point_cm[0] - a.point_cm[0]),
                    a.point_cm[1] + t * (b.point_cm[1] - a.point_cm[1]),
                ],
                landmarks: Vec::new(),
            };
            staying.push(crease.clone());
            moving.push(crease);
        }
    }
    (staying, moving)
}

/// The outer outline of the union of `parts`, traced on the raster, as the cells' centres, cm.
fn union_outline(parts: &[Vec<[f64; 2]>]) -> Option<Vec<[f64; 2]>> {
    let all = parts.iter().flatten();
    let lo = all
        .clone()
        .fold([f64::INFINITY; 2], |m, p| [m[0].min(p[0]), m[1].min(p[1])]);
    let hi = all.fold([f64::NEG_INFINITY; 2], |m, p| {
        [m[0].max(p[0]), m[1].max(p[1])]
    });
    if !(lo[0].is_finite() && hi[0].is_finite()) {
        return None;
    }
    // One empty cell around, so the outline is traced inside the raster.
    let origin = [lo[0] - 2.0 * RASTER_CM, lo[1] - 2.0 * RASTER_CM];
    let width = ((hi[0] - origin[0]) / RASTER_CM).ceil() as usize + 2;
    let height = ((hi[1] - origin[1]) / RASTER_CM).ceil() as usize + 2;
    let centre = |x: usize, y: usize| {
        [
            origin[0] + (x as f64 + 0.5) * RASTER_CM,
            origin[1] + (y as f64 + 0.5) * RASTER_CM,
        ]
    };
    // Each part filled on its own (the fill's even–odd rule would cut their overlap out), then
    // the union.
    let mut mask = vec![false; width * height];
    for part in parts {
        let cells: Vec<[f64; 2]> = part
            .iter()
            .map(|p| {
                [
                    (p[0] - origin[0]) / RASTER_CM,
                    (p[1] - origin[1]) / RASTER_CM,
                ]
            })
            .collect();
        for (m, f) in mask.iter_mut().zip(fill(&[cells], width, height)) {
            *m |= f;
        }
    }
    let traced = trace_outer_contour(&mask, width, height)?;
    Some(
        traced
            .iter()
            .map(|p| centre(p[0] as usize, p[1] as usize))
            .collect(),
    )
}

/// A folded state as the camera saw it: where each corner of the model was found, cm, in the
/// model's order.
#[derive(Debug, Clone, PartialEq)]
pub struct SeenOutline {
    pub found_cm: Vec<[f64; 2]>,
    /// The matched polygon's energy (Eq. 5).
    pub energy: f64,
}

/// Why a folded state was not recognised.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FoldedStateError {
    #[error("a corner of the folded-state model is outside the camera's view")]
    OutOfView,
    #[error("the contour of {points} points is too short for a polygon of {vertices} vertices")]
    ContourTooShort { points: usize, vertices: usize },
    #[error("no corner of the contour fits the folded-state model near where it expects them")]
    NoMatch,
    #[error("a found corner's ray misses the table")]
    OffTable,
}

/// Matches `model` to the garment's outer `contour_px` (clockwise on the screen, as
/// `recognizer` traces it) seen by `camera`; see the module doc.
pub fn recognize_folded_state(
    model: &Outline,
    contour_px: &[[f64; 2]],
    camera: &Camera,
) -> Result<SeenOutline, FoldedStateError> {
    let mut expected_px: Vec<[f64; 2]> = model
        .points()
        .iter()
        .map(|&p| camera.pixel_from_table(p))
        .collect::<Option<_>>()
        .ok_or(FoldedStateError::OutOfView)?;
    let m = expected_px.len();
    // The model clockwise on the screen, as the contour.
    let clockwise = signed_area2(&expected_px) > 0.0;
    if !clockwise {
        expected_px.reverse();
    }
    let order: Vec<usize> = if clockwise {
        (0..m).collect()
    } else {
        (0..m).rev().collect()
    };
    let vertices = m + EXTRA_VERTICES;
    let too_short = FoldedStateError::ContourTooShort {
        points: contour_px.len(),
        vertices,
    };
    let approximation = approximate_closed_curve(contour_px, &[vertices])
        .and_then(|a| a.into_iter().next())
        .ok_or(too_short)?;
    let polygon: Vec<[f64; 2]> = approximation
        .indices
        .iter()
        .map(|&i| contour_px[i])
        .collect();
    let distributions: Vec<AngleDistribution> = inner_angles(&expected_px)
        .into_iter()
        .map(|a| {
            AngleDistribution::new(a, ANGLE_STD_DEG.to_radians().powi(2))
                .expect("a finite angle and a positive variance")
        })
        .collect();
    // Each corner within less than half the distance to the corner expected nearest it, and at
    // most MAX_SHIFT_CM (in pixels at that corner).
    let radius_px: Vec<f64> = (0..m)
        .map(|v| {
            let nearest_px = (0..m)
                .filter(|&u| u != v)
                .map(|u| dist(expected_px[u], expected_px[v]))
                .fold(f64::INFINITY, f64::min);
            let p = model.corners[order[v]].point_cm;
            let shifted = camera
                .pixel_from_table([p[0] + MAX_SHIFT_CM, p[1]])
                .unwrap_or([f64::INFINITY; 2]);
            dist(shifted, expected_px[v]).min(0.49 * nearest_px)
        })
        .collect();
    let matching = match_model(&inner_angles(&polygon), &distributions, |points| {
        points
            .iter()
            .enumerate()
            .all(|(v, &i)| dist(polygon[i], expected_px[v]) <= radius_px[v])
    })
    .map_err(|_| FoldedStateError::NoMatch)?;
    let mut found_cm = vec![[0.0; 2]; m];
    for (v, &k) in order.iter().enumerate() {
        let refined = refine_landmark(contour_px, &approximation.indices, matching.points[v]);
        found_cm[k] = camera
            .table_from_pixel(refined)
            .ok_or(FoldedStateError::OffTable)?;
    }
    Ok(SeenOutline {
        found_cm,
        energy: matching.energy,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 40 × 30 cm rectangle, its corners landmarks 0–3.
    fn rectangle() -> Outline {
        Outline::of_landmarks(&[[0.0, 0.0], [40.0, 0.0], [40.0, 30.0], [0.0, 30.0]])
    }

    /// The line x = `x`, the side beyond it moving.
    fn vertical(x: f64) -> FoldLine {
        FoldLine::through([x, 0.0], [x, 30.0], [x + 1.0, 15.0]).unwrap()
    }

    /// The outline's corners from the one nearest the origin on, with their landmarks, rounded to
    /// the raster.
    fn corners(outline: &Outline) -> Vec<([f64; 2], Vec<usize>)> {
        let n = outline.corners.len();
        let first = (0..n)
            .min_by(|&a, &b| {
                let d = |k: usize| dist(outline.corners[k].point_cm, [-100.0, -100.0]);
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        (0..n)
            .map(|i| &outline.corners[(first + i) % n])
            .map(|c| {
                (
                    c.point_cm.map(|v| (v / RASTER_CM).round() * RASTER_CM),
                    c.landmarks.clone(),
                )
            })
            .collect()
    }

    /// `expected` up to the direction the outline runs.
    fn assert_corners(outline: &Outline, expected: &[([f64; 2], Vec<usize>)]) {
        let got = corners(outline);
        let mut reversed = expected.to_vec();
        reversed[1..].reverse();
        assert!(
            got == expected || got == reversed,
            "got {got:?}, expected {expected:?}"
        );
    }

    #[test]
    fn a_rectangle_folded_in_half_has_the_half_for_outline_with_each_corner_on_the_one_beneath() {
        let folded = rectangle().folded(&vertical(20.0)).unwrap();
        assert_corners(
            &folded,
            &[
                ([0.0, 0.0], vec![0, 1]),
                ([20.0, 0.0], vec![]),
                ([20.0, 30.0], vec![]),
                ([0.0, 30.0], vec![2, 3]),
            ],
        );
    }

    #[test]
    fn a_narrow_flap_lies_inside_and_its_corners_do_not_turn_the_outline() {
        // The flap [30, 40] lands on [20, 30], inside what stays: its corners lie on the
        // outline's straight edges.
        let folded = rectangle().folded(&vertical(30.0)).unwrap();
        assert_corners(
            &folded,
            &[
                ([0.0, 0.0], vec![0]),
                ([30.0, 0.0], vec![]),
                ([30.0, 30.0], vec![]),
                ([0.0, 30.0], vec![3]),
            ],
        );
    }

    #[test]
    fn a_wide_flap_reaches_beyond_what_stays_and_makes_the_outline() {
        // The flap [10, 40] lands on [−20, 10] and covers what stays, [0, 10].
        let folded = rectangle().folded(&vertical(10.0)).unwrap();
        assert_corners(
            &folded,
            &[
                ([-20.0, 0.0], vec![1]),
                ([10.0, 0.0], vec![]),
                ([10.0, 30.0], vec![]),
                ([-20.0, 30.0], vec![2]),
            ],
        );
    }

    #[test]
    fn a_line_that_misses_the_outline_folds_all_of_it_or_none() {
        let all = rectangle().folded(&vertical(-5.0)).unwrap();
        assert_corners(
            &all,
            &[
                ([-50.0, 0.0], vec![1]),
                ([-10.0, 0.0], vec![0]),
                ([-10.0, 30.0], vec![3]),
                ([-50.0, 30.0], vec![2]),
            ],
        );
        let none = rectangle().folded(&vertical(45.0)).unwrap();
        assert_corners(
            &none,
            &[
                ([0.0, 0.0], vec![0]),
                ([40.0, 0.0], vec![1]),
                ([40.0, 30.0], vec![2]),
                ([0.0, 30.0], vec![3]),
            ],
        );
    }

    /// A camera over the table at 0.25 cm a pixel, tilted a little.
    fn camera() -> Camera {
        Camera::overhead(320, 256, 0.25, 150.0, [10.0, 15.0], 0.03, -0.02)
    }

    /// The clockwise outer contour of the polygon `cm` as `camera` sees it, pixel centres.
    fn seen_contour(cm: &[[f64; 2]], camera: &Camera) -> Vec<[f64; 2]> {
        let px: Vec<[f64; 2]> = cm
            .iter()
            .map(|&p| camera.pixel_from_table(p).unwrap())
            .collect();
        let (w, h) = (camera.width_px as usize, camera.height_px as usize);
        let mask = fill(&[px], w, h);
        trace_outer_contour(&mask, w, h)
            .unwrap()
            .iter()
            .map(|p| [f64::from(p[0]) + 0.5, f64::from(p[1]) + 0.5])
            .collect()
    }

    #[test]
    fn a_folded_state_shifted_from_the_model_is_found_where_it_lies() {
        let model = rectangle().folded(&vertical(20.0)).unwrap();
        let camera = camera();
        let shift = [1.5, -2.0];
        let truth: Vec<[f64; 2]> = model
            .points()
            .iter()
            .map(|p| [p[0] + shift[0], p[1] + shift[1]])
            .collect();
        let seen = recognize_folded_state(&model, &seen_contour(&truth, &camera), &camera).unwrap();
        for (found, truth) in seen.found_cm.iter().zip(&truth) {
            assert!(dist(*found, *truth) < 0.5, "{found:?} against {truth:?}");
        }
    }

    #[test]
    fn a_folded_state_farther_off_than_the_search_radius_is_not_recognised() {
        let model = rectangle().folded(&vertical(20.0)).unwrap();
        let camera = camera();
        let far: Vec<[f64; 2]> = model
            .points()
            .iter()
            .map(|p| [p[0] + MAX_SHIFT_CM + 2.0, p[1]])
            .collect();
        assert_eq!(
            recognize_folded_state(&model, &seen_contour(&far, &camera), &camera),
            Err(FoldedStateError::NoMatch)
        );
    }
}
