//! Learning the model from annotated training images (Stria et al. 2014, Sec. 2.1 and 3.1):
//! the background colour GMM and the thresholds of Eq. 3 from the background pixels of the
//! training images (given by their ground-truth masks), and the normal distribution of every
//! model vertex class's inner angle from the ground-truth landmark polygons (maximum
//! likelihood, as Eq. 2 for the colours).
//!
//! Background pixels are taken at the segmentation size, where the recognizer applies the
//! model (averaging over blocks changes the noise and so the thresholds): a segmentation cell is
//! background when no garment pixel lies within one cell of it, so cells mixing garment and
//! table do not widen the table's colour model. At most [`MAX_BACKGROUND_SAMPLES`] cells are
//! kept, evenly spaced over the pooled cells.
//!
//! Beyond the paper, the angles are measured where the matcher measures them: on the
//! *approximating polygon* of each training image, at the vertex nearest each true landmark
//! ([`approximation_angles`]; the landmark polygon's own angles when the fit misses a landmark).
//! The two differ systematically where a landmark's neighbourhood is not straight: a shirt's
//! shoulder lies between the sleeve and the curved neckline, so the landmark polygon (shoulder to
//! shoulder straight across the neck) measures it some 15° off the approximation's angle, and
//! wrinkled edges and rounded corners add spread. Learned from exact simulated landmark polygons
//! alone, a towel's corners come out right angles within 2°, so sharp that the towel model
//! outbids every other on any polygon with right angles. A class's deviation is floored at a
//! caller's minimum (the `train` command chooses it on held-out images).
//!
//! Cost: O(W·H) per image for the background cells; O(samples · M) for the angles.

use garment::Category;

use crate::background_model::{BackgroundError, BackgroundModel};
use crate::color_image::{Rgb, RgbSource, area_downsample};
use crate::model::SegmentationParams;
use crate::polygon_approximation::Point;
use crate::polygonal_model::{AngleDistribution, class_names, inner_angles, vertex_classes};
use crate::segmentation::segmentation_size;

/// Background cells kept for the GMM fit.
pub const MAX_BACKGROUND_SAMPLES: usize = 200_000;

/// Why a model could not be learned.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    #[error("the mask has {mask} pixels but the image {image}")]
    MaskSize { mask: usize, image: usize },
    #[error("no background pixels to learn the table from")]
    NoBackground,
    #[error("learning the background")]
    Background(#[from] BackgroundError),
    #[error("{category}: a landmark polygon has {found} points, the model {expected}")]
    LandmarkCount {
        category: Category,
        found: usize,
        expected: usize,
    },
    #[error("{category}: fewer than two `{class}` angles to learn from")]
    TooFewAngles {
        category: Category,
        class: &'static str,
    },
}

/// The background colours of one training image at the segmentation size: the cells with no
/// garment pixel within one cell. `garment_mask` is row-major at the image's resolution.
pub fn background_cells(
    image: &impl RgbSource,
    garment_mask: &[bool],
    params: &SegmentationParams,
) -> Result<Vec<Rgb>, TrainError> {
    let (w, h) = (image.width(), image.height());
    if garment_mask.len() != w * h {
        return Err(TrainError::MaskSize {
            mask: garment_mask.len(),
            image: w * h,
        });
    }
    let (sw, sh) = segmentation_size(w, h, params);
    let small = area_downsample(image, sw, sh);
    // Garment cells: any garment pixel inside the cell's block.
    let mut garment = vec![false; sw * sh];
    for y in 0..h {
        for x in 0..w {
            if garment_mask[y * w + x] {
                garment[(y * sh / h) * sw + x * sw / w] = true;
            }
        }
    }
    let mut cells = Vec::new();
    for cy in 0..sh {
        for cx in 0..sw {
            let near_garment = (cy.saturating_sub(1)..(cy + 2).min(sh))
                .any(|y| (cx.saturating_sub(1)..(cx + 2).min(sw)).any(|x| garment[y * sw + x]));
            if !near_garment {
                cells.push(small.get(cx, cy));
            }
        }
    }
    Ok(cells)
}

/// Learns the background model from pooled background cells.
pub fn learn_background(
    cells: &[Rgb],
    params: &SegmentationParams,
) -> Result<BackgroundModel, TrainError> {
    if cells.is_empty() {
        return Err(TrainError::NoBackground);
    }
    let stride = cells.len().div_ceil(MAX_BACKGROUND_SAMPLES);
    let samples: Vec<Rgb> = cells.iter().step_by(stride).copied().collect();
    Ok(BackgroundModel::learn(
        &samples,
        params.background_components,
    )?)
}

/// The ML angle distribution of each vertex class of `category` from the inner angles at the
/// landmarks of training polygons (each set in landmark order: [`inner_angles`] of a landmark
/// polygon, or [`approximation_angles`]), each deviation at least `min_std_deg`.
pub fn learn_angles(
    category: Category,
    angle_sets: &[Vec<f64>],
    min_std_deg: f64,
) -> Result<Vec<AngleDistribution>, TrainError> {
    let classes = vertex_classes(category);
    let names = class_names(category);
    let mut by_class: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for angles in angle_sets {
        if angles.len() != classes.len() {
            return Err(TrainError::LandmarkCount {
                category,
                found: angles.len(),
                expected: classes.len(),
            });
        }
        for (&angle, &class) in angles.iter().zip(classes) {
            by_class[class].push(angle);
        }
    }
    let floor = min_std_deg.to_radians().powi(2).max(f64::MIN_POSITIVE);
    by_class
        .iter()
        .zip(names)
        .map(|(angles, &class)| {
            AngleDistribution::learn(angles, floor)
                .ok_or(TrainError::TooFewAngles { category, class })
        })
        .collect()
}

/// The inner angles of an approximating polygon at its vertices nearest each true landmark (in
/// landmark order); `None` when a landmark has no vertex within `max_distance_px` or two
/// landmarks share one.
pub fn approximation_angles(
    polygon: &[Point],
    landmarks: &[Point],
    max_distance_px: f64,
) -> Option<Vec<f64>> {
    if polygon.len() < 3 {
        return None;
    }
    let angles = inner_angles(polygon);
    let mut used = Vec::with_capacity(landmarks.len());
    for t in landmarks {
        let (j, d) = polygon
            .iter()
            .enumerate()
            .map(|(j, p)| (j, (p[0] - t[0]).hypot(p[1] - t[1])))
            .min_by(|a, b| a.1.total_cmp(&b.1))?;
        if d > max_distance_px || used.contains(&j) {
            return None;
        }
        used.push(j);
    }
    Some(used.iter().map(|&j| angles[j]).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::color_image::ColorImage;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn angles_of_random_parallelograms_give_the_known_mean_and_deviation() {
        // Parallelograms with corners 90° ± d alternating: the pooled corner class has mean 90°
        // and deviation exactly d, whatever the side lengths and orientation.
        let d_deg: f64 = 12.0;
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let polygons: Vec<Vec<Point>> = (0..100)
            .map(|_| {
                let (a, b) = (rng.random_range(40.0..200.0), rng.random_range(40.0..200.0));
                let turn: f64 = rng.random_range(0.0..std::f64::consts::TAU);
                let skew = d_deg.to_radians();
                let u = [a * turn.cos(), a * turn.sin()];
                // The second side turned clockwise on the screen (y down) by 90° − d.
                let phi = turn + std::f64::consts::FRAC_PI_2 - skew;
                let v = [b * phi.cos(), b * phi.sin()];
                let o = [rng.random_range(0.0..500.0), rng.random_range(0.0..500.0)];
                vec![
                    o,
                    [o[0] + u[0], o[1] + u[1]],
                    [o[0] + u[0] + v[0], o[1] + u[1] + v[1]],
                    [o[0] + v[0], o[1] + v[1]],
                ]
            })
            .collect();
        let sets: Vec<Vec<f64>> = polygons.iter().map(|p| inner_angles(p)).collect();
        let d = learn_angles(Category::Towel, &sets, 2.0).unwrap();
        assert!(
            (d[0].mean_rad().to_degrees() - 90.0).abs() < 1e-9,
            "{}",
            d[0].mean_rad().to_degrees()
        );
        assert!((d[0].variance_rad2().sqrt().to_degrees() - d_deg).abs() < 1e-9);
    }

    #[test]
    fn angles_learned_from_rectangles_and_trapezoids_are_their_angles() {
        // Towels: rectangles of random sizes → every corner 90° (deviation floored).
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let rectangles: Vec<Vec<Point>> = (0..50)
            .map(|_| {
                let (w, h) = (rng.random_range(50.0..300.0), rng.random_range(50.0..300.0));
                vec![[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]]
            })
            .collect();
        let sets: Vec<Vec<f64>> = rectangles.iter().map(|p| inner_angles(p)).collect();
        let d = learn_angles(Category::Towel, &sets, 2.0).unwrap();
        assert!((d[0].mean_rad().to_degrees() - 90.0).abs() < 1e-9);
        assert!((d[0].variance_rad2().sqrt().to_degrees() - 2.0).abs() < 1e-9);
        // Pants: a heptagon with hand-computed angles: waist (−20, 0), (20, 0); hems (30, 80),
        // (10, 80); crotch (0, 30); mirrored hems (−10, 80), (−30, 80).
        let pants: Vec<Point> = vec![
            [-20.0, 0.0],
            [20.0, 0.0],
            [30.0, 80.0],
            [10.0, 80.0],
            [0.0, 30.0],
            [-10.0, 80.0],
            [-30.0, 80.0],
        ];
        let d = learn_angles(
            Category::Pants,
            &[inner_angles(&pants), inner_angles(&pants)],
            2.0,
        )
        .unwrap();
        // Waist corner: the angle between (−40, 0) and (10, 80), acos(−400 / (40 · 80.62)) =
        // 97.125° = 90° + atan(10/80).
        assert!(
            (d[0].mean_rad().to_degrees() - 97.125).abs() < 1e-2,
            "{}",
            d[0].mean_rad().to_degrees()
        );
        // Hem corners: outer (30, 80) between (−10, −80) and (−20, 0): acos(200 / (80.62·20))
        // = 82.875°; inner (10, 80) between (20, 0) and (−10, −50): acos(−200/(20·50.99))
        // = 101.31°; the class mean is the mean of both sides' four corners.
        let hem = (82.875 + 101.31) / 2.0;
        assert!(
            (d[1].mean_rad().to_degrees() - hem).abs() < 1e-2,
            "{}",
            d[1].mean_rad().to_degrees()
        );
        // Crotch: reflex, 360° − 2 · atan(10/50) = 337.38°.
        assert!(
            (d[2].mean_rad().to_degrees() - 337.38).abs() < 1e-2,
            "{}",
            d[2].mean_rad().to_degrees()
        );
        assert!(matches!(
            learn_angles(Category::Pants, &[vec![0.0; 3]], 2.0),
            Err(TrainError::LandmarkCount { .. })
        ));
        // One pair of pants has one crotch: too few to learn its spread.
        assert!(matches!(
            learn_angles(Category::Pants, &[inner_angles(&pants)], 2.0),
            Err(TrainError::TooFewAngles {
                class: "crotch",
                ..
            })
        ));
    }

    #[test]
    fn approximation_angles_are_taken_at_the_vertices_nearest_the_landmarks() {
        // A square's landmarks; the approximation cuts corner 2 off with two vertices, (100, 98)
        // 2 px from it and (97, 100) 3 px away: the nearer one's angle is the corner's.
        let truth: Vec<Point> = vec![[0.0, 0.0], [100.0, 0.0], [100.0, 100.0], [0.0, 100.0]];
        let polygon: Vec<Point> = vec![
            [0.0, 0.0],
            [100.0, 0.0],
            [100.0, 98.0],
            [97.0, 100.0],
            [0.0, 100.0],
        ];
        let all = inner_angles(&polygon);
        let angles = approximation_angles(&polygon, &truth, 5.0).unwrap();
        assert_eq!(angles, vec![all[0], all[1], all[2], all[4]]);
        // The cut corner's vertex: between (0, −98) up the side and (−3, 2) along the cut,
        // 180° − atan(3/2) = 123.69°.
        assert!(
            (angles[2].to_degrees() - (180.0 - (3.0f64 / 2.0).atan().to_degrees())).abs() < 1e-9
        );
        // A landmark with no vertex near it: no angles.
        assert_eq!(approximation_angles(&polygon, &truth, 1.0), None);
        // Two landmarks on one vertex: no angles.
        assert_eq!(
            approximation_angles(
                &polygon,
                &[[0.0, 0.0], [1.0, 1.0], [100.0, 0.0], [0.0, 100.0]],
                5.0
            ),
            None
        );
    }

    #[test]
    fn background_cells_exclude_the_garment_and_its_edge() {
        // 64×64 grey image with a 16×16 red square at (16, 16); segmentation at 32×32 (2×2
        // blocks): garment cells 8..16, dilated by one cell: 7..17 excluded.
        let params = SegmentationParams {
            width_px: 32,
            height_px: 32,
            ..SegmentationParams::default()
        };
        let mut pixels = vec![[0.5f32, 0.5, 0.5]; 64 * 64];
        let mut mask = vec![false; 64 * 64];
        for y in 16..32 {
            for x in 16..32 {
                pixels[y * 64 + x] = [0.9, 0.1, 0.1];
                mask[y * 64 + x] = true;
            }
        }
        let image = ColorImage::new(64, 64, pixels).unwrap();
        let cells = background_cells(&image, &mask, &params).unwrap();
        assert_eq!(cells.len(), 32 * 32 - 10 * 10);
        assert!(cells.iter().all(|c| (c[0] - 0.5).abs() < 1e-6));
        assert!(matches!(
            background_cells(&image, &mask[1..], &params),
            Err(TrainError::MaskSize { .. })
        ));
    }
}
