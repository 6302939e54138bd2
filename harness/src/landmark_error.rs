//! A landmark's error as the paper's Sec. 4 measures it: the distance on the table plane between
//! the points seen at the found and the true pixel, through the sample's camera model, under the
//! category's label symmetries ([`garment::landmark_errors`]).

use garment::Category;
use sim::camera::Camera;

/// The table-plane distance, cm, between the points seen at two pixels (infinite when a ray
/// misses the table).
pub fn table_distance_cm(camera: &Camera, a: [f64; 2], b: [f64; 2]) -> f64 {
    match (camera.table_from_pixel(a), camera.table_from_pixel(b)) {
        (Some(p), Some(q)) => (p[0] - q[0]).hypot(p[1] - q[1]),
        _ => f64::INFINITY,
    }
}

/// Each found landmark's error on the table, cm, in landmark order, under the labelling of the
/// truth closest to the found landmarks.
pub fn table_errors_cm(
    category: Category,
    camera: &Camera,
    found_px: &[[f64; 2]],
    truth_px: &[[f64; 2]],
) -> Vec<f64> {
    garment::landmark_errors(category, found_px, truth_px, |p, q| {
        table_distance_cm(camera, p, q)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_distance_is_the_cameras_analytic_scale_untilted_and_the_ray_geometry_tilted() {
        // Untilted at 0.09 cm/px: 100 px along x and 50 along y are 9 and 4.5 cm apart.
        let camera = Camera::overhead(1280, 1024, 0.09, 150.0, [0.0, 0.0], 0.0, 0.0);
        let d = table_distance_cm(&camera, [600.0, 500.0], [700.0, 550.0]);
        assert!((d - (9.0f64).hypot(4.5)).abs() < 1e-9, "{d}");
        // Tilted: back-projection recovers the table points that were projected.
        let tilted = Camera::overhead(1280, 1024, 0.09, 150.0, [2.0, -1.0], 0.02, -0.015);
        let (p, q) = ([10.0, -5.0], [13.0, -1.0]);
        let d = table_distance_cm(
            &tilted,
            tilted.pixel_from_table(p).unwrap(),
            tilted.pixel_from_table(q).unwrap(),
        );
        assert!((d - 5.0).abs() < 1e-9, "{d}");
    }

    #[test]
    fn a_towel_found_turned_by_half_a_turn_has_no_error() {
        let camera = Camera::overhead(1280, 1024, 0.1, 150.0, [0.0, 0.0], 0.0, 0.0);
        let truth = [
            [100.0, 100.0],
            [300.0, 100.0],
            [300.0, 400.0],
            [100.0, 400.0],
        ];
        let turned = [truth[2], truth[3], truth[0], truth[1]];
        let errors = table_errors_cm(Category::Towel, &camera, &turned, &truth);
        assert!(errors.iter().all(|&e| e < 1e-9), "{errors:?}");
        // One corner 10 px off: 1 cm at 0.1 cm/px.
        let mut off = truth;
        off[1][0] += 10.0;
        let errors = table_errors_cm(Category::Towel, &camera, &off, &truth);
        assert!((errors[1] - 1.0).abs() < 1e-9, "{errors:?}");
    }
}
