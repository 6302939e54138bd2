//! The whole pipeline (Stria et al. 2014, Sec. 1): image → segmentation → Moore contour →
//! polygon approximation → model matching → named landmarks; plus, beyond the paper, automatic
//! category choice.
//!
//! `Auto` matches all four models, each with its condition, to one polygon (N the largest of
//! the categories' N) and picks the lowest energy: on the same points Eq. 5 is a negative
//! log-likelihood of the same angles under each model, so energies compare directly. The chosen
//! category's landmarks then come from its own N, as when the category is given. Ties go to the
//! earlier category in [`Category::ALL`]. Scores report that energy and its value per point.
//!
//! For that comparison each vertex distribution is widened to at least
//! [`Model::auto_min_angle_std_deg`] (beyond the paper; 0 switches it off). Distributions
//! learned from a few garments in a few poses are narrow (a few degrees), and a real garment's
//! corner a few tens of degrees off its mean then costs so much that a model with fewer vertices
//! (the towel's four right angles) explains the polygon more cheaply than its own model does.
//! The floor is a prior on how far real garments vary; the landmarks still come from the
//! learned distributions.
//!
//! A fit whose landmarks no garment of its category could have passes to the next category by energy
//! ([`crate::garment_proportions`], beyond the paper).
//!
//! Coordinates: continuous pixel coordinates of the input image, origin at the top-left corner
//! of the top-left pixel, so pixel (i, j) has its centre at (i + 0.5, j + 0.5). Contour points
//! are pixel centres.

use std::time::Instant;

use garment::Category;
use image::RgbImage;

use crate::category_ranking::CategoryRanking;
use crate::corner_refinement::refine_landmark;
use crate::garment_proportions::has_plausible_proportions;
use crate::model::Model;
use crate::model_matching::{MatchError, Matching, match_model};
use crate::moore_tracing::trace_outer_contour;
use crate::polygon_approximation::{Point, approximate_closed_curve, merge_close_vertices};
use crate::polygonal_model::{
    AngleDistribution, inner_angles, mapping_satisfies_condition, vertex_classes,
};
use crate::region_of_interest::RegionOfInterest;
use crate::segmentation::{GarmentMask, GarmentMaskError, segment_garment, segment_garment_in};

/// The smallest image side the pipeline accepts.
pub const MIN_IMAGE_SIDE_PX: u32 = 16;

/// Which model to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CategoryChoice {
    Known(Category),
    Auto,
}

/// Why an image could not be recognised.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RecognizeError {
    #[error("the image is {width}×{height} px; at least {min}×{min} is needed")]
    ImageTooSmall { width: u32, height: u32, min: u32 },
    #[error("segmentation")]
    Segmentation(#[from] GarmentMaskError),
    #[error(
        "the garment contour has {points} points, fewer than the {needed} approximation vertices of the {category} model"
    )]
    ContourTooShort {
        category: Category,
        points: usize,
        needed: usize,
    },
    #[error("matching the {category} model")]
    Match {
        category: Category,
        source: MatchError,
    },
}

/// One landmark: a model vertex name and its position.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Landmark {
    pub name: &'static str,
    pub x: f64,
    pub y: f64,
}

/// One category's fit, for `auto` and for reports.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CategoryScore {
    pub category: Category,
    /// Eq. 5 energy of the best valid mapping (on the common polygon for `auto`).
    pub energy: f64,
    /// Energy per approximation point.
    pub score: f64,
}

/// Something the caller should know about a result that is still returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Flag {
    /// The garment touches the image border: it may be cut off, landmarks there may be wrong.
    TouchesBorder,
}

/// Milliseconds spent in each stage (Table 1).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct StageTimings {
    pub segmentation: f64,
    pub contour: f64,
    pub simplification: f64,
    pub matching: f64,
    pub total: f64,
}

/// A recognised garment.
#[derive(Debug, Clone)]
pub struct Recognition {
    pub category: Category,
    pub landmarks: Vec<Landmark>,
    pub energy: f64,
    /// The scores of the categories `auto` compared, lowest energy first: the answer's, every
    /// category that ranked before it, and any other whose energy the ranking came to know (a
    /// category whose every valid mapping has a higher energy than the answer's may be left
    /// out, see [`crate::category_ranking`]). One entry when the category was given.
    pub scores: Vec<CategoryScore>,
    pub flags: Vec<Flag>,
    pub mask: GarmentMask,
    /// The outer contour, pixel centres, clockwise.
    pub contour: Vec<Point>,
    /// The chosen category's approximating polygon, clockwise.
    pub polygon: Vec<Point>,
    pub timings_ms: StageTimings,
}

/// A segmented garment: the mask, its outer contour and the time both took.
#[derive(Debug, Clone)]
pub struct Segmented {
    pub mask: GarmentMask,
    /// The outer contour, pixel centres, clockwise.
    pub contour: Vec<Point>,
    pub segmentation_ms: f64,
    pub contour_ms: f64,
}

/// The recognizer: a validated model and the pipeline.
#[derive(Debug, Clone)]
pub struct Recognizer {
    model: Model,
}

fn ms_since(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1000.0
}

impl Recognizer {
    /// A recognizer for a validated model.
    pub fn new(model: Model) -> Result<Self, crate::model::ModelError> {
        model.validate()?;
        Ok(Self { model })
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Recognises the garment in one bird's-eye RGB image.
    pub fn recognize(
        &self,
        image: &RgbImage,
        choice: CategoryChoice,
    ) -> Result<Recognition, RecognizeError> {
        self.recognize_in(image, None, choice)
    }

    /// [`Self::recognize`] inside a region of interest (see
    /// [`crate::segmentation::segment_garment_in`]); landmarks are in the whole image's
    /// coordinates.
    pub fn recognize_in(
        &self,
        image: &RgbImage,
        roi: Option<&RegionOfInterest>,
        choice: CategoryChoice,
    ) -> Result<Recognition, RecognizeError> {
        let start = Instant::now();
        let segmented = self.segment_in(image, roi)?;
        let mut recognition = self.recognize_segmented(&segmented, choice)?;
        recognition.timings_ms.total = ms_since(start);
        Ok(recognition)
    }

    /// The first two stages: the garment's mask and its outer contour. One segmentation serves
    /// any number of model fits ([`Self::recognize_segmented`]).
    pub fn segment(&self, image: &RgbImage) -> Result<Segmented, RecognizeError> {
        self.segment_in(image, None)
    }

    /// [`Self::segment`] inside a region of interest; the mask and the contour are the whole
    /// image's.
    pub fn segment_in(
        &self,
        image: &RgbImage,
        roi: Option<&RegionOfInterest>,
    ) -> Result<Segmented, RecognizeError> {
        let (width, height) = image.dimensions();
        if width < MIN_IMAGE_SIDE_PX || height < MIN_IMAGE_SIDE_PX {
            return Err(RecognizeError::ImageTooSmall {
                width,
                height,
                min: MIN_IMAGE_SIDE_PX,
            });
        }
        let t = Instant::now();
        let (background, params) = (self.model.background.as_ref(), &self.model.segmentation);
        let mask = match roi {
            Some(roi) => segment_garment_in(image, roi, background, params)?,
            None => segment_garment(image, background, params)?,
        };
        let segmentation_ms = ms_since(t);
        let t = Instant::now();
        let contour: Vec<Point> = trace_outer_contour(&mask.mask, mask.width, mask.height)
            .expect("a segmented garment has pixels")
            .iter()
            .map(|p| [f64::from(p[0]) + 0.5, f64::from(p[1]) + 0.5])
            .collect();
        Ok(Segmented {
            mask,
            contour,
            segmentation_ms,
            contour_ms: ms_since(t),
        })
    }

    /// The last two stages on a segmented garment: polygon approximation and model matching.
    pub fn recognize_segmented(
        &self,
        segmented: &Segmented,
        choice: CategoryChoice,
    ) -> Result<Recognition, RecognizeError> {
        let start = Instant::now();
        let mut timings = StageTimings {
            segmentation: segmented.segmentation_ms,
            contour: segmented.contour_ms,
            ..StageTimings::default()
        };
        let contour = &segmented.contour;
        let categories: Vec<Category> = match choice {
            CategoryChoice::Known(c) => vec![c],
            CategoryChoice::Auto => Category::ALL.to_vec(),
        };
        let t = Instant::now();
        let own: Vec<usize> = categories
            .iter()
            .map(|&c| self.model.garment(c).polygon_vertices)
            .collect();
        let common = *own.iter().max().expect("one category");
        if contour.len() < common {
            let category = categories[own.iter().position(|&n| n == common).expect("max")];
            return Err(RecognizeError::ContourTooShort {
                category,
                points: contour.len(),
                needed: common,
            });
        }
        // The last approximation, with the largest N, is the common polygon `auto` compares on.
        let counts: Vec<usize> = own.iter().copied().chain(std::iter::once(common)).collect();
        let approximations: Vec<Vec<usize>> = approximate_closed_curve(contour, &counts)
            .expect("checked lengths")
            .into_iter()
            .map(|a| merge_close_vertices(contour, &a.indices, self.model.min_polygon_edge_px))
            .collect();
        timings.simplification = ms_since(t);

        let t = Instant::now();
        let polygon_of =
            |k: usize| -> Vec<Point> { approximations[k].iter().map(|&i| contour[i]).collect() };
        // With `auto`, every model is matched to one polygon, so that energies compare as
        // likelihoods of the same angles, and the candidates come in increasing energy.
        let common_polygon = polygon_of(categories.len());
        let min_std_rad = self.model.auto_min_angle_std_deg.to_radians();
        let mut ranking = (categories.len() > 1).then(|| {
            CategoryRanking::new(&categories, &common_polygon, |c| {
                self.vertex_distributions(c, min_std_rad)
            })
        });
        let mut given = (categories.len() == 1).then_some(categories[0]);
        // Landmarks from the best candidate's own polygon (the next one if its own fails). With
        // `auto`, a fit without its category's proportions passes to the next candidate; the
        // first fit stands when no candidate has them.
        let check_proportions = categories.len() > 1 && self.model.auto_checks_proportions;
        let mut chosen = None;
        let mut first_fit = None;
        let mut first_fit_error = None;
        while let Some(category) = match ranking.as_mut() {
            Some(ranking) => ranking.next_category().map(|r| r.category),
            None => given.take(),
        } {
            let k = categories
                .iter()
                .position(|&c| c == category)
                .expect("a candidate");
            match self.fit(category, contour, &approximations[k]) {
                Ok((landmarks, energy)) => {
                    let fit = (category, polygon_of(k), landmarks, energy);
                    if !check_proportions || has_plausible_proportions(category, &fit.2) {
                        chosen = Some(fit);
                        break;
                    }
                    first_fit.get_or_insert(fit);
                }
                Err(e) => {
                    first_fit_error.get_or_insert(e);
                }
            }
        }
        let mut scores: Vec<CategoryScore> = ranking
            .as_ref()
            .map(|r| r.ranked())
            .unwrap_or_default()
            .into_iter()
            .map(|r| CategoryScore {
                category: r.category,
                energy: r.energy,
                score: r.energy / common_polygon.len() as f64,
            })
            .collect();
        // A model no mapping of the common polygon satisfies explains a failure before any fit.
        let first_error = ranking
            .as_ref()
            .and_then(|r| r.first_failure())
            .map(|(category, source)| RecognizeError::Match { category, source })
            .or(first_fit_error);
        let chosen = chosen.or(first_fit);
        if let (1, Some((category, polygon, _, energy))) = (categories.len(), &chosen) {
            scores.push(CategoryScore {
                category: *category,
                energy: *energy,
                score: energy / polygon.len() as f64,
            });
        }
        timings.matching = ms_since(t);
        let Some((category, polygon, landmarks, energy)) = chosen else {
            return Err(first_error.expect("every category failed"));
        };
        let flags = if segmented.mask.touches_border {
            vec![Flag::TouchesBorder]
        } else {
            vec![]
        };
        timings.total = segmented.segmentation_ms + segmented.contour_ms + ms_since(start);
        Ok(Recognition {
            category,
            landmarks,
            energy,
            scores,
            flags,
            mask: segmented.mask.clone(),
            contour: contour.clone(),
            polygon,
            timings_ms: timings,
        })
    }

    /// The vertex distributions of a category's model, each standard deviation at least
    /// `min_std_rad`.
    fn vertex_distributions(&self, category: Category, min_std_rad: f64) -> Vec<AngleDistribution> {
        let params = self.model.garment(category);
        vertex_classes(category)
            .iter()
            .map(|&k| params.angles[k].widened_to(min_std_rad))
            .collect()
    }

    /// The best valid mapping of a category's model onto a polygon (Sec. 3.2–3.3), with every
    /// vertex distribution's standard deviation at least `min_std_rad`.
    fn match_polygon(
        &self,
        category: Category,
        polygon: &[Point],
        min_std_rad: f64,
    ) -> Result<Matching, RecognizeError> {
        let vertices = self.vertex_distributions(category, min_std_rad);
        match_model(&inner_angles(polygon), &vertices, |points| {
            mapping_satisfies_condition(category, polygon, points)
        })
        .map_err(|source| RecognizeError::Match { category, source })
    }

    /// Matches one category's model to its approximating polygon (contour indices), and refines
    /// the matched vertices into landmarks ([`refine_landmark`]).
    fn fit(
        &self,
        category: Category,
        contour: &[Point],
        indices: &[usize],
    ) -> Result<(Vec<Landmark>, f64), RecognizeError> {
        let polygon: Vec<Point> = indices.iter().map(|&i| contour[i]).collect();
        let matching = self.match_polygon(category, &polygon, 0.0)?;
        let landmarks = category
            .landmark_names()
            .iter()
            .zip(&matching.points)
            .map(|(&name, &i)| {
                let [x, y] = refine_landmark(contour, indices, i);
                Landmark { name, x, y }
            })
            .collect();
        Ok((landmarks, matching.energy))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::color_image::ColorImage;
    use crate::model::DEFAULT_AUTO_MIN_ANGLE_STD_DEG;
    use crate::test_scene::Scene;

    fn rgb8(image: &ColorImage) -> RgbImage {
        let (w, h) = (image.width() as u32, image.height() as u32);
        RgbImage::from_fn(w, h, |x, y| {
            let p = image.get(x as usize, y as usize);
            image::Rgb(p.map(|c| (c * 255.0).round() as u8))
        })
    }

    /// Trousers as a phone photo shows them: hips wider than the waist (waist corners near 110°
    /// where the default model expects 94.5° ± 8°) and legs spread 40° (the crotch near 320°,
    /// expected 342° ± 8°), clockwise on the screen.
    fn splayed_trousers() -> Vec<Point> {
        vec![
            [262.0, 60.0],
            [378.0, 60.0],
            [430.0, 200.0],
            [520.0, 440.0],
            [420.0, 470.0],
            [320.0, 230.0],
            [220.0, 470.0],
            [120.0, 440.0],
            [210.0, 200.0],
        ]
    }

    #[test]
    fn auto_names_splayed_trousers_pants_only_with_widened_distributions() {
        let scene = Scene::draw(6, 6, 640, 512, splayed_trousers(), [0.2, 0.3, 0.7]);
        let image = rgb8(&scene.image);
        let auto = |min_std_deg: f64| {
            let model = Model {
                auto_min_angle_std_deg: min_std_deg,
                ..Model::default()
            };
            let r = Recognizer::new(model)
                .unwrap()
                .recognize(&image, CategoryChoice::Auto)
                .unwrap();
            (r.category, r.scores)
        };
        let (paper, scores) = auto(0.0);
        assert_ne!(paper, Category::Pants, "{scores:?}");
        let (widened, scores) = auto(DEFAULT_AUTO_MIN_ANGLE_STD_DEG);
        assert_eq!(widened, Category::Pants, "{scores:?}");
    }

    #[test]
    fn a_drawn_towel_gives_its_four_corners() {
        // A tall rectangle rotated by 20°, 640×512.
        let (c, s) = (20f64.to_radians().cos(), 20f64.to_radians().sin());
        let corners: Vec<Point> = [
            [-90.0, -150.0],
            [90.0, -150.0],
            [90.0, 150.0],
            [-90.0, 150.0],
        ]
        .iter()
        .map(|p| [320.0 + c * p[0] - s * p[1], 256.0 + s * p[0] + c * p[1]])
        .collect();
        let scene = Scene::draw(4, 4, 640, 512, corners.clone(), [0.2, 0.5, 0.8]);
        let recognizer = Recognizer::new(Model::default()).unwrap();
        let r = recognizer
            .recognize(&rgb8(&scene.image), CategoryChoice::Known(Category::Towel))
            .unwrap();
        assert_eq!(r.landmarks.len(), 4);
        // The towel is symmetric under a half turn: score the better of its two labelings.
        let worst = |perm: &[usize]| {
            perm.iter()
                .enumerate()
                .map(|(i, &j)| {
                    (r.landmarks[i].x - corners[j][0]).hypot(r.landmarks[i].y - corners[j][1])
                })
                .fold(0.0, f64::max)
        };
        let best = Category::Towel
            .equivalent_labelings()
            .iter()
            .map(|p| worst(p))
            .fold(f64::INFINITY, f64::min);
        assert!(
            best < 2.0,
            "worst corner {best:.2} px off: {:?} vs {corners:?}",
            r.landmarks
        );
        assert!(r.flags.is_empty());
        assert!(r.timings_ms.total >= r.timings_ms.segmentation);
    }

    #[test]
    fn tiny_images_are_rejected() {
        let recognizer = Recognizer::new(Model::default()).unwrap();
        for (w, h) in [(0, 0), (1, 1), (15, 200)] {
            let err = recognizer
                .recognize(&RgbImage::new(w, h), CategoryChoice::Auto)
                .unwrap_err();
            assert!(matches!(err, RecognizeError::ImageTooSmall { .. }));
        }
    }

    #[test]
    fn a_contour_shorter_than_n_is_an_error() {
        // A 12×12 px garment: about 44 contour points, fewer than N = 60.
        let square = vec![[60.0, 60.0], [72.0, 60.0], [72.0, 72.0], [60.0, 72.0]];
        let scene = Scene::draw(2, 2, 128, 128, square, [0.1, 0.2, 0.9]);
        let mut model = Model::default();
        model.segmentation.min_garment_fraction = 0.002;
        model
            .garments
            .get_mut(&Category::Towel)
            .unwrap()
            .polygon_vertices = 60;
        let recognizer = Recognizer::new(model).unwrap();
        let err = recognizer
            .recognize(&rgb8(&scene.image), CategoryChoice::Known(Category::Towel))
            .unwrap_err();
        assert!(
            matches!(err, RecognizeError::ContourTooShort { points, needed: 60, .. } if (40..60).contains(&points)),
            "{err}"
        );
    }
}
