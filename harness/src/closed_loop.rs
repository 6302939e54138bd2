//! The closed loop of a fold attempt: after each fold the robot looks again. The camera's view of
//! the cloth as it lies is rendered, the recognizer segments it, and the folded-state model the
//! fold should have made (`crate::folded_state`: the outline carried through the fold) is matched
//! to its contour.
//!
//! - **The fold is seen done** (the folded-state model fits). When a corner of landmarks is
//!   found farther than `revise_above_cm` ([`FoldingSettings`]) from where the plan expects
//!   it, the found corners become the robot's estimate of the garment's outline and the
//!   remaining folds are revised by the affine map that takes the expected corners of
//!   landmarks to the found ones (least
//!   squares; a similarity with two or three corners; a translation with one, or when the map
//!   would stretch or shrink by more than [`MAX_STRETCH`]; a crease's ends are left out, since
//!   the bend of a crease lies beyond its line), so each next fold is planned on the garment as
//!   it lies rather than as the plan assumed it would. Closer, the plan stands.
//! - **The fold is seen undone** (the model of the state before the fold fits instead): the fold
//!   is retried, planned again on the garment as seen (the same affine revision of the fold), its
//!   grasp options taken from the next one on, at most `retries` times.
//! - **Neither fits**: the robot cannot tell, and goes on with the plan.
//!
//! Every look is kept ([`Look`]): what was expected, what was found, and each found corner's
//! distance from the true position of the landmarks that lie there (the landmark particles, seen
//! from above; corners at a crease's end have none). The truth enters only these errors.
//!
//! Cost per look: one render, one segmentation and one folded-state match (see their modules).

use garment::Category;
use recognizer::Recognizer;
use sim::fnv::fnv1a64;
use sim::fold_plan::{Fold, FoldLine, Pass};
use sim::folding::{FoldObserver, FoldSupervisor, SettledFold, Supervision};
use sim::geometry::dist;
use sim::render::ClothSurface;
use sim::sample::Sample;
use sim::scenario::FoldingSettings;

use crate::folded_state::{Outline, OutlineCorner, recognize_folded_state};
use crate::recording::{CameraView, ViewLandmark};
use crate::report::model::{Look, LookCorner, LookOutcome};

/// The most an affine revision may stretch or shrink the garment (its singular values lie in
/// [1 / MAX_STRETCH, MAX_STRETCH]); beyond, only its translation is kept.
pub const MAX_STRETCH: f64 = 1.15;

/// A map of the table plane: `p ↦ m · p + t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Affine {
    pub m: [[f64; 2]; 2],
    pub t: [f64; 2],
}

impl Affine {
    pub const IDENTITY: Self = Self {
        m: [[1.0, 0.0], [0.0, 1.0]],
        t: [0.0, 0.0],
    };

    pub fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        [
            self.m[0][0] * p[0] + self.m[0][1] * p[1] + self.t[0],
            self.m[1][0] * p[0] + self.m[1][1] * p[1] + self.t[1],
        ]
    }

    /// The map taking `from` to `to` (pairs in order, at least one): the least-squares affine map
    /// with four or more pairs, the least-squares similarity with two or three, the mean
    /// translation with one or when either stretches by more than [`MAX_STRETCH`].
    pub fn fit(from: &[[f64; 2]], to: &[[f64; 2]]) -> Self {
        let n = from.len().min(to.len());
        assert!(n >= 1, "at least one pair");
        let mean = |ps: &[[f64; 2]]| {
            let s = ps[..n]
                .iter()
                .fold([0.0, 0.0], |a, p| [a[0] + p[0], a[1] + p[1]]);
            [s[0] / n as f64, s[1] / n as f64]
        };
        let (cf, ct) = (mean(from), mean(to));
        let translation = Self {
            m: Self::IDENTITY.m,
            t: [ct[0] - cf[0], ct[1] - cf[1]],
        };
        let centred = |ps: &[[f64; 2]], c: [f64; 2]| -> Vec<[f64; 2]> {
            ps[..n].iter().map(|p| [p[0] - c[0], p[1] - c[1]]).collect()
        };
        let (p, q) = (centred(from, cf), centred(to, ct));
        let m = if n >= 4 {
            // Normal equations of q ≈ m p over the centred pairs.
            let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
            let mut sq = [[0.0; 2]; 2];
            for (a, b) in p.iter().zip(&q) {
                sxx += a[0] * a[0];
                sxy += a[0] * a[1];
                syy += a[1] * a[1];
                for r in 0..2 {
                    sq[r][0] += b[r] * a[0];
                    sq[r][1] += b[r] * a[1];
                }
            }
            let det = sxx * syy - sxy * sxy;
            if det.abs() <= 1e-9 * (sxx * syy).max(1e-12) {
                return translation;
            }
            let inv = [[syy / det, -sxy / det], [-sxy / det, sxx / det]];
            std::array::from_fn(|r| {
                std::array::from_fn(|c| sq[r][0] * inv[0][c] + sq[r][1] * inv[1][c])
            })
        } else if n >= 2 {
            // Umeyama's similarity in the plane: rotation and scale from the centred pairs.
            let (mut a, mut b, mut norm) = (0.0, 0.0, 0.0);
            for (u, v) in p.iter().zip(&q) {
                a += u[0] * v[0] + u[1] * v[1];
                b += u[0] * v[1] - u[1] * v[0];
                norm += u[0] * u[0] + u[1] * u[1];
            }
            if norm <= 1e-12 {
                return translation;
            }
            let (c, s) = (a / norm, b / norm);
            [[c, -s], [s, c]]
        } else {
            return translation;
        };
        let (lo, hi) = singular_values(m);
        if !(lo.is_finite() && hi.is_finite()) || lo < 1.0 / MAX_STRETCH || hi > MAX_STRETCH {
            return translation;
        }
        let mc = [
            m[0][0] * cf[0] + m[0][1] * cf[1],
            m[1][0] * cf[0] + m[1][1] * cf[1],
        ];
        Self {
            m,
            t: [ct[0] - mc[0], ct[1] - mc[1]],
        }
    }

    /// `fold` with its line and every grasp point mapped; `None` when the line degenerates.
    pub fn fold(&self, fold: &Fold) -> Option<Fold> {
        let l = fold.line;
        let direction = [-l.normal[1], l.normal[0]];
        let a = l.point_cm;
        let b = [a[0] + 10.0 * direction[0], a[1] + 10.0 * direction[1]];
        let moving = [a[0] + 10.0 * l.normal[0], a[1] + 10.0 * l.normal[1]];
        let line = FoldLine::through(self.apply(a), self.apply(b), self.apply(moving))?;
        Some(Fold {
            name: fold.name.clone(),
            line,
            passes: fold
                .passes
                .iter()
                .map(|pass| Pass {
                    grasp_options_cm: pass
                        .grasp_options_cm
                        .iter()
                        .map(|option| option.iter().map(|&g| self.apply(g)).collect())
                        .collect(),
                })
                .collect(),
        })
    }
}

/// The singular values of a 2 × 2 matrix, smaller first.
fn singular_values(m: [[f64; 2]; 2]) -> (f64, f64) {
    let (a, b, c, d) = (m[0][0], m[0][1], m[1][0], m[1][1]);
    let s1 = (a + d).hypot(c - b);
    let s2 = (a - d).hypot(c + b);
    ((s1 - s2).abs() / 2.0, (s1 + s2) / 2.0)
}

/// `fold` with each pass's grasp options starting `by` options later (the earlier ones last).
fn rotated(mut fold: Fold, by: usize) -> Fold {
    for pass in &mut fold.passes {
        let n = pass.grasp_options_cm.len();
        if n > 0 {
            pass.grasp_options_cm.rotate_left(by % n);
        }
    }
    fold
}

/// A camera view at a simulated time.
#[derive(Debug, Clone)]
pub struct TimedView {
    pub time_secs: f64,
    pub view: CameraView,
}

/// The closed loop's supervisor for one attempt; its looks, and (when asked for, for the
/// recording) the camera views, kept in order.
#[derive(Debug)]
pub struct ClosedLoop<'a> {
    recognizer: &'a Recognizer,
    spread: &'a Sample,
    /// The particle of each landmark, in the order of the landmarks the plan was made from.
    particles: Vec<u32>,
    retries: usize,
    revise_above_cm: f64,
    /// The outline before the fold being carried out, as last seen (or as planned).
    outline: Outline,
    keep_views: bool,
    pub looks: Vec<Look>,
    pub views: Vec<TimedView>,
}

impl<'a> ClosedLoop<'a> {
    /// The loop for folding the garment of `spread` from `landmarks_cm` (whose particles are
    /// `particles`), with the retries and the revision bound of `settings`; each look's camera
    /// view is kept when `keep_views` (a recording shows them).
    pub fn new(
        recognizer: &'a Recognizer,
        spread: &'a Sample,
        landmarks_cm: &[[f64; 2]],
        particles: Vec<u32>,
        settings: &FoldingSettings,
        keep_views: bool,
    ) -> Self {
        Self {
            recognizer,
            spread,
            particles,
            retries: settings.retries,
            revise_above_cm: settings.revise_above_cm,
            outline: Outline::of_landmarks(landmarks_cm),
            keep_views,
            looks: Vec::new(),
            views: Vec::new(),
        }
    }

    fn category(&self) -> Category {
        self.spread.annotation.category
    }

    /// The camera's image of the cloth at `positions_cm`, after try `tries` of fold `k`.
    fn view(&self, k: usize, tries: usize, positions_cm: &[[f64; 3]]) -> image::RgbImage {
        let s = self.spread;
        let seed = fnv1a64(format!("look {} {} {}", s.annotation.seed, k, tries).as_bytes());
        s.stage
            .render(
                Some(ClothSurface {
                    positions_cm,
                    triangles: &s.mesh.triangles,
                    rest_cm: &s.mesh.rest_cm,
                    fabric: &s.annotation.pattern,
                }),
                seed,
            )
            .image
    }

    /// The look's record of `model` found at `found_cm` (none: not found), each corner's error
    /// against the landmark particles at `positions_cm`.
    fn corners(
        &self,
        model: &Outline,
        found_cm: Option<&[[f64; 2]]>,
        positions_cm: &[[f64; 3]],
    ) -> Vec<LookCorner> {
        let names = self.category().landmark_names();
        model
            .corners
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let found = found_cm.map(|f| f[i]);
                let error_cm = found.and_then(|f| {
                    c.landmarks
                        .iter()
                        .map(|&l| {
                            let p = positions_cm[self.particles[l] as usize];
                            (p[0] - f[0]).hypot(p[2] - f[1])
                        })
                        .min_by(f64::total_cmp)
                });
                LookCorner {
                    landmarks: c.landmarks.iter().map(|&l| names[l].to_string()).collect(),
                    expected_cm: c.point_cm,
                    found_cm: found,
                    error_cm,
                }
            })
            .collect()
    }
}

impl ClosedLoop<'_> {
    /// A look's view for the recording: the rendered `image`, its `contour`, and the model as
    /// found (when one was) with its corners labelled by their landmarks (`crease` at a
    /// crease's end).
    fn camera_view(
        &self,
        image: &image::RgbImage,
        contour: &[[f64; 2]],
        found: Option<&Outline>,
    ) -> CameraView {
        let camera = &self.spread.stage.camera;
        let names = self.category().landmark_names();
        let corners = found.map_or(&[][..], |m| &m.corners);
        CameraView {
            jpeg: crate::files::jpeg_bytes(image, crate::fold_set::RECORDING_JPEG_QUALITY)
                .unwrap_or_default(),
            contour_px: contour.to_vec(),
            polygon_px: corners
                .iter()
                .filter_map(|c| camera.pixel_from_table(c.point_cm))
                .collect(),
            landmarks: corners
                .iter()
                .filter_map(|c| {
                    let px = camera.pixel_from_table(c.point_cm)?;
                    let name = if c.landmarks.is_empty() {
                        "crease".to_string()
                    } else {
                        c.landmarks
                            .iter()
                            .map(|&l| names[l])
                            .collect::<Vec<_>>()
                            .join("+")
                    };
                    Some(ViewLandmark { name, px })
                })
                .collect(),
        }
    }
}

/// `model` with its corners moved to `found_cm`.
fn moved(model: &Outline, found_cm: &[[f64; 2]]) -> Outline {
    Outline {
        corners: model
            .corners
            .iter()
            .zip(found_cm)
            .map(|(c, &f)| OutlineCorner {
                point_cm: f,
                landmarks: c.landmarks.clone(),
            })
            .collect(),
    }
}

impl FoldSupervisor for ClosedLoop<'_> {
    fn after_fold(
        &mut self,
        settled: &SettledFold<'_>,
        observer: &mut dyn FoldObserver,
    ) -> Supervision {
        let &SettledFold {
            index: k,
            fold,
            tries,
            remaining,
            positions_cm,
            time_secs,
        } = settled;
        let camera = &self.spread.stage.camera;
        let expected = self.outline.folded(&fold.line);
        let image = self.view(k, tries, positions_cm);
        let segmented = self.recognizer.segment(&image);
        let contour: &[[f64; 2]] = segmented.as_ref().map_or(&[], |s| &s.contour);
        let mut look = Look {
            fold: k,
            tries,
            time_secs,
            outcome: LookOutcome::Unrecognised,
            corners: Vec::new(),
            revised: false,
            message: None,
        };
        let mut seen_model = None;
        let mut supervision = Supervision::Continue;
        match (&segmented, &expected) {
            (Err(e), _) => look.message = Some(crate::error::error_chain(e)),
            (_, None) => look.message = Some("the fold leaves no outline".to_string()),
            (Ok(_), Some(expected)) => match recognize_folded_state(expected, contour, camera) {
                Ok(seen) => {
                    look.outcome = LookOutcome::Done;
                    look.corners = self.corners(expected, Some(&seen.found_cm), positions_cm);
                    let found = moved(expected, &seen.found_cm);
                    if off_by_more_than(expected, &seen.found_cm, self.revise_above_cm) {
                        let affine = landmark_fit(expected, &seen.found_cm);
                        let revised: Vec<Fold> = remaining
                            .iter()
                            .map(|f| affine.fold(f).unwrap_or_else(|| f.clone()))
                            .collect();
                        self.outline = found.clone();
                        look.revised = true;
                        supervision = Supervision::Revise(revised);
                    } else {
                        self.outline = expected.clone();
                    }
                    seen_model = Some(found);
                }
                Err(folded_error) => {
                    let before = &self.outline;
                    match recognize_folded_state(before, contour, camera) {
                        Ok(seen) => {
                            look.outcome = LookOutcome::Undone;
                            look.corners = self.corners(before, Some(&seen.found_cm), positions_cm);
                            if tries <= self.retries {
                                let affine = landmark_fit(before, &seen.found_cm);
                                let again = affine.fold(fold).unwrap_or_else(|| fold.clone());
                                look.outcome = LookOutcome::Retried;
                                supervision = Supervision::Retry(rotated(again, 1));
                            }
                            self.outline = moved(before, &seen.found_cm);
                            seen_model = Some(self.outline.clone());
                        }
                        Err(_) => {
                            look.corners = self.corners(expected, None, positions_cm);
                            look.message = Some(format!("folded state: {folded_error}"));
                            self.outline = expected.clone();
                        }
                    }
                }
            },
        }
        observer.event(
            time_secs,
            &format!(
                "looked after fold {} (try {tries}): {}{}",
                k + 1,
                look.outcome.as_str(),
                look.message
                    .as_ref()
                    .map_or(String::new(), |m| format!(" ({m})"))
            ),
        );
        if self.keep_views {
            let view = self.camera_view(&image, contour, seen_model.as_ref());
            self.views.push(TimedView { time_secs, view });
        }
        self.looks.push(look);
        supervision
    }
}

/// The map taking `model`'s corners of landmarks to where they were found ([`Affine::fit`]);
/// a crease's ends are left out, since the crease's bend lies beyond the fold line by its
/// radius. The identity when no corner has a landmark.
fn landmark_fit(model: &Outline, found_cm: &[[f64; 2]]) -> Affine {
    let (from, to): (Vec<[f64; 2]>, Vec<[f64; 2]>) = model
        .corners
        .iter()
        .zip(found_cm)
        .filter(|(c, _)| !c.landmarks.is_empty())
        .map(|(c, &f)| (c.point_cm, f))
        .unzip();
    if from.is_empty() {
        Affine::IDENTITY
    } else {
        Affine::fit(&from, &to)
    }
}

/// Whether a corner of `model` with landmarks was found farther than `bound_cm` from where it was
/// expected.
fn off_by_more_than(model: &Outline, found_cm: &[[f64; 2]], bound_cm: f64) -> bool {
    model
        .corners
        .iter()
        .zip(found_cm)
        .any(|(c, f)| !c.landmarks.is_empty() && dist(c.point_cm, *f) > bound_cm)
}

#[cfg(test)]
mod tests {
    use super::*;
    use recognizer::Model;
    use recognizer::segmentation::learn_table_background;
    use sim::fold_plan::{FoldPlan, plan_folds};
    use sim::folding::NoObserver;
    use sim::geometry::top_view;
    use sim::sample::{SampleParams, generate_sample};

    fn close(a: [f64; 2], b: [f64; 2], tolerance: f64) -> bool {
        (a[0] - b[0]).hypot(a[1] - b[1]) <= tolerance
    }

    const POINTS: [[f64; 2]; 5] = [
        [0.0, 0.0],
        [30.0, 2.0],
        [28.0, 25.0],
        [-3.0, 22.0],
        [12.0, 40.0],
    ];

    #[test]
    fn an_affine_map_is_recovered_from_four_or_more_pairs() {
        let truth = Affine {
            m: [[1.05, 0.08], [-0.03, 0.95]],
            t: [4.0, -2.5],
        };
        let to: Vec<[f64; 2]> = POINTS.iter().map(|&p| truth.apply(p)).collect();
        let fitted = Affine::fit(&POINTS, &to);
        for p in [[100.0, -50.0], [7.0, 7.0]] {
            assert!(close(fitted.apply(p), truth.apply(p), 1e-9));
        }
    }

    #[test]
    fn three_pairs_give_the_similarity_that_fits_them() {
        let (angle, scale): (f64, f64) = (0.2, 1.04);
        let truth = Affine {
            m: [
                [scale * angle.cos(), -scale * angle.sin()],
                [scale * angle.sin(), scale * angle.cos()],
            ],
            t: [-6.0, 3.0],
        };
        let from = &POINTS[..3];
        let to: Vec<[f64; 2]> = from.iter().map(|&p| truth.apply(p)).collect();
        let fitted = Affine::fit(from, &to);
        assert!(close(
            fitted.apply([50.0, 50.0]),
            truth.apply([50.0, 50.0]),
            1e-9
        ));
    }

    #[test]
    fn a_map_that_stretches_too_much_keeps_only_its_mean_translation() {
        let stretch = Affine {
            m: [[MAX_STRETCH * 1.1, 0.0], [0.0, 1.0]],
            t: [1.0, 2.0],
        };
        let to: Vec<[f64; 2]> = POINTS.iter().map(|&p| stretch.apply(p)).collect();
        let fitted = Affine::fit(&POINTS, &to);
        assert_eq!(fitted.m, Affine::IDENTITY.m);
        let mean = |ps: &[[f64; 2]]| {
            let n = ps.len() as f64;
            [
                ps.iter().map(|p| p[0]).sum::<f64>() / n,
                ps.iter().map(|p| p[1]).sum::<f64>() / n,
            ]
        };
        assert!(close(fitted.apply(mean(&POINTS)), mean(&to), 1e-9));
    }

    #[test]
    fn a_fold_moved_rigidly_mirrors_the_moved_points_and_keeps_its_moving_side() {
        let line = FoldLine::through([10.0, 0.0], [12.0, 30.0], [30.0, 10.0]).unwrap();
        let fold = Fold {
            name: "f".to_string(),
            line,
            passes: vec![Pass {
                grasp_options_cm: vec![vec![[25.0, 5.0], [24.0, 20.0]], vec![[20.0, 12.0]]],
            }],
        };
        let angle: f64 = 0.3;
        let motion = Affine {
            m: [[angle.cos(), -angle.sin()], [angle.sin(), angle.cos()]],
            t: [5.0, -7.0],
        };
        let moved = motion.fold(&fold).unwrap();
        for &p in &POINTS {
            assert!(close(
                moved.line.mirror(motion.apply(p)),
                motion.apply(line.mirror(p)),
                1e-9
            ));
            let side = line.signed_distance_cm(p);
            let moved_side = moved.line.signed_distance_cm(motion.apply(p));
            assert!((side - moved_side).abs() < 1e-9);
        }
        assert!(close(
            moved.passes[0].grasp_options_cm[1][0],
            motion.apply([20.0, 12.0]),
            1e-12
        ));
    }

    /// A towel spread by the simulator, its true landmarks and their particles, and a recognizer
    /// with the default model and the table learned from the empty table's image (as `train`
    /// learns it).
    fn towel() -> (Sample, Vec<[f64; 2]>, Vec<u32>, Recognizer) {
        let spread = generate_sample(Category::Towel, 3, &SampleParams::default()).unwrap();
        let landmarks: Vec<[f64; 2]> = spread
            .annotation
            .landmarks
            .iter()
            .map(|l| l.top_view_cm())
            .collect();
        let particles = spread
            .annotation
            .landmarks
            .iter()
            .map(|l| l.particle)
            .collect();
        let mut model = Model::default();
        let table = spread.stage.render(None, 1).image;
        model.background = Some(learn_table_background(&table, &model.segmentation).unwrap());
        (
            spread,
            landmarks,
            particles,
            Recognizer::new(model).unwrap(),
        )
    }

    /// What `supervisor` says after try `tries` of `plan`'s first fold, carried out as `fold`,
    /// left the cloth at `positions_cm`.
    fn after_first_fold(
        supervisor: &mut ClosedLoop<'_>,
        plan: &FoldPlan,
        fold: &Fold,
        tries: usize,
        positions_cm: &[[f64; 3]],
    ) -> Supervision {
        let settled = SettledFold {
            index: 0,
            fold,
            tries,
            remaining: &plan.folds[1..],
            positions_cm,
            time_secs: tries as f64,
        };
        supervisor.after_fold(&settled, &mut NoObserver)
    }

    #[test]
    fn a_fold_seen_not_made_is_retried_from_its_next_grasp_then_given_up() {
        let (spread, landmarks, particles, recognizer) = towel();
        let plan = plan_folds(Category::Towel, &landmarks, 2.0).unwrap();
        let mut supervisor = ClosedLoop::new(
            &recognizer,
            &spread,
            &landmarks,
            particles,
            &settings(),
            false,
        );
        // The cloth as it was before the fold: nothing moved.
        let unmoved = &spread.positions_cm;
        let first = after_first_fold(&mut supervisor, &plan, &plan.folds[0], 1, unmoved);
        let Supervision::Retry(again) = first else {
            panic!("expected a retry, got {first:?}");
        };
        let planned = &plan.folds[0].passes[0].grasp_options_cm;
        let retried = &again.passes[0].grasp_options_cm;
        assert_eq!(retried.len(), planned.len());
        for (g, p) in retried[0].iter().zip(&planned[1]) {
            assert!(close(*g, *p, 2.0), "{g:?} against {p:?}");
        }
        assert_eq!(supervisor.looks[0].outcome, LookOutcome::Retried);
        // The retry, carried out, left the cloth as it was again.
        let second = after_first_fold(&mut supervisor, &plan, &again, 2, unmoved);
        assert_eq!(second, Supervision::Continue);
        assert_eq!(supervisor.looks[1].outcome, LookOutcome::Undone);
        assert!(supervisor.views.is_empty(), "no views kept unless asked");
    }

    /// The towel's cloth after the ideal first fold of `plan`: each particle of the moving half
    /// laid at its mirror image a layer above, then everything shifted by `shift_cm`.
    fn ideally_folded(spread: &Sample, line: FoldLine, shift_cm: [f64; 2]) -> Vec<[f64; 3]> {
        spread
            .positions_cm
            .iter()
            .map(|&p| {
                let q = top_view(p);
                let (q, y) = if line.signed_distance_cm(q) > 0.0 {
                    (line.mirror(q), p[1] + 0.5)
                } else {
                    (q, p[1])
                };
                [q[0] + shift_cm[0], y, q[1] + shift_cm[1]]
            })
            .collect()
    }

    /// The scenario's folding settings with one retry and the default revision bound.
    fn settings() -> FoldingSettings {
        FoldingSettings {
            retries: 1,
            ..FoldingSettings::default()
        }
    }

    /// The look after the towel's first fold laid ideally, then shifted by `shift_cm`, with
    /// `settings`: the plan, what the supervisor said and its look.
    fn look_after_first_fold(
        shift_cm: [f64; 2],
        settings: &FoldingSettings,
    ) -> (FoldPlan, Supervision, Look) {
        let (spread, landmarks, particles, recognizer) = towel();
        let plan = plan_folds(Category::Towel, &landmarks, 2.0).unwrap();
        let folded = ideally_folded(&spread, plan.folds[0].line, shift_cm);
        let mut supervisor =
            ClosedLoop::new(&recognizer, &spread, &landmarks, particles, settings, true);
        let next = after_first_fold(&mut supervisor, &plan, &plan.folds[0], 1, &folded);
        let look = supervisor.looks.remove(0);
        // The view kept for the recording shows the model as found, corner for corner.
        let views = &supervisor.views;
        assert_eq!(views.len(), 1);
        assert_eq!(views[0].view.polygon_px.len(), look.corners.len());
        assert!(!views[0].view.jpeg.is_empty());
        (plan, next, look)
    }

    #[test]
    fn an_ideal_fold_is_seen_done_with_its_corners_at_their_landmarks_and_the_plan_kept() {
        let (_, next, look) = look_after_first_fold([0.0, 0.0], &settings());
        assert_eq!(next, Supervision::Continue, "{look:?}");
        assert_eq!(look.outcome, LookOutcome::Done);
        assert!(!look.revised);
        assert_eq!(look.corners.len(), 4);
        let errors: Vec<f64> = look.corners.iter().filter_map(|c| c.error_cm).collect();
        assert_eq!(errors.len(), 2, "two corners of landmarks, two crease ends");
        assert!(errors.iter().all(|&e| e < 1.0), "{errors:?}");
    }

    #[test]
    fn a_folded_garment_that_slid_is_seen_where_it_lies_and_the_next_fold_follows_it() {
        let shift = [3.0, -2.0];
        let revising = FoldingSettings {
            revise_above_cm: 1.5,
            ..settings()
        };
        let (plan, next, look) = look_after_first_fold(shift, &revising);
        let Supervision::Revise(revised) = next else {
            panic!("expected a revision, got {next:?}: {look:?}");
        };
        assert!(look.revised);
        // The next fold moved with the garment: its grasps and its line by the shift.
        let planned = &plan.folds[1];
        for (g, p) in revised[0].passes[0].grasp_options_cm[0]
            .iter()
            .zip(&planned.passes[0].grasp_options_cm[0])
        {
            assert!(
                close(*g, [p[0] + shift[0], p[1] + shift[1]], 1.0),
                "{g:?} against {p:?}"
            );
        }
        let (a, b) = (planned.line, revised[0].line);
        let moved_point = [a.point_cm[0] + shift[0], a.point_cm[1] + shift[1]];
        assert!(b.signed_distance_cm(moved_point).abs() < 1.0);
        assert!(a.normal[0] * b.normal[0] + a.normal[1] * b.normal[1] > 0.99);
    }

    #[test]
    fn a_slide_within_the_revision_bound_leaves_the_plan_and_one_beyond_it_revises() {
        // The slide moves every corner √13 ≈ 3.6 cm; the look finds them within 1 cm of that.
        let shift = [3.0, -2.0];
        for (bound_cm, revises) in [(5.0, false), (2.5, true)] {
            let settings = FoldingSettings {
                revise_above_cm: bound_cm,
                ..settings()
            };
            let (_, next, look) = look_after_first_fold(shift, &settings);
            assert_eq!(look.outcome, LookOutcome::Done, "{look:?}");
            assert_eq!(look.revised, revises, "bound {bound_cm} cm: {look:?}");
            assert_eq!(matches!(next, Supervision::Revise(_)), revises);
        }
    }
}
