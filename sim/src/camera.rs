//! The bird's-eye pinhole camera above the table (Stria et al. 2014, Sec. 4: 1280×1024 px,
//! about 0.09 cm per pixel at the table).
//!
//! World frame (stated once for the whole simulator): right-handed, Y up, in centimetres; the
//! table top is the plane Y = 0 and the camera looks down −Y. With no tilt, image x runs along +X
//! and image y along +Z, so a table point (X, Z) maps to the pixel (X, Z)/(cm per px) plus the
//! principal point. Pixel coordinates are continuous: pixel (i, j) covers [i, i+1)×[j, j+1).
//!
//! Cost: projecting a point or back-projecting a pixel is O(1).

use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

use crate::geometry::dist;

/// A pinhole camera: intrinsics and pose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Camera {
    pub width_px: u32,
    pub height_px: u32,
    pub focal_px: f64,
    /// Principal point in pixels.
    pub cx_px: f64,
    pub cy_px: f64,
    /// Camera centre in the world, cm.
    pub position_cm: [f64; 3],
    /// Rotation from camera to world coordinates, row-major. Camera axes: x right, y down (both
    /// in the image), z forward (the viewing direction).
    pub camera_to_world: [[f64; 3]; 3],
}

impl Camera {
    /// A camera `height_cm` above the table point (`x_cm`, `z_cm`), looking straight down, with
    /// `cm_per_px` at the table, then tilted by `tilt_x_rad` and `tilt_z_rad` about the world X
    /// and Z axes through its centre.
    pub fn overhead(
        width_px: u32,
        height_px: u32,
        cm_per_px: f64,
        height_cm: f64,
        centre_cm: [f64; 2],
        tilt_x_rad: f64,
        tilt_z_rad: f64,
    ) -> Self {
        // Straight down: camera x = world X, camera y = world Z, camera z = world −Y.
        let down = Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0);
        let tilt = Rotation3::from_euler_angles(tilt_x_rad, 0.0, tilt_z_rad);
        let r = tilt.matrix() * down;
        Self {
            width_px,
            height_px,
            focal_px: height_cm / cm_per_px,
            cx_px: f64::from(width_px) / 2.0,
            cy_px: f64::from(height_px) / 2.0,
            position_cm: [centre_cm[0], height_cm, centre_cm[1]],
            camera_to_world: std::array::from_fn(|i| std::array::from_fn(|j| r[(i, j)])),
        }
    }

    fn rotation(&self) -> Matrix3<f64> {
        Matrix3::from_fn(|i, j| self.camera_to_world[i][j])
    }

    /// The pixel of a world point, or `None` behind the camera.
    pub fn project(&self, world_cm: [f64; 3]) -> Option<[f64; 2]> {
        let p = Vector3::from(world_cm) - Vector3::from(self.position_cm);
        let c = self.rotation().transpose() * p;
        (c.z > 1e-9).then(|| {
            [
                self.cx_px + self.focal_px * c.x / c.z,
                self.cy_px + self.focal_px * c.y / c.z,
            ]
        })
    }

    /// A world point's depth along the viewing direction, cm (nearer is smaller).
    pub fn depth(&self, world_cm: [f64; 3]) -> f64 {
        let p = Vector3::from(world_cm) - Vector3::from(self.position_cm);
        (self.rotation().transpose() * p).z
    }

    /// The pixel of a table-plane point (X, Z) in cm.
    pub fn pixel_from_table(&self, table_cm: [f64; 2]) -> Option<[f64; 2]> {
        self.project([table_cm[0], 0.0, table_cm[1]])
    }

    /// The table-plane point (X, Z) in cm seen at a pixel, or `None` if the ray misses the table
    /// plane.
    pub fn table_from_pixel(&self, pixel: [f64; 2]) -> Option<[f64; 2]> {
        let ray_camera = Vector3::new(
            (pixel[0] - self.cx_px) / self.focal_px,
            (pixel[1] - self.cy_px) / self.focal_px,
            1.0,
        );
        let ray = self.rotation() * ray_camera;
        let origin = Vector3::from(self.position_cm);
        if ray.y >= -1e-12 {
            return None;
        }
        let t = -origin.y / ray.y;
        Some([origin.x + t * ray.x, origin.z + t * ray.z])
    }

    /// Centimetres per pixel at the table, at the image centre.
    pub fn cm_per_px_at_centre(&self) -> f64 {
        let c = [self.cx_px, self.cy_px];
        let a = self.table_from_pixel(c).expect("the centre sees the table");
        let b = self
            .table_from_pixel([c[0] + 1.0, c[1]])
            .expect("the centre sees the table");
        dist(a, b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn untilted_camera_is_the_analytic_scale_map() {
        let cam = Camera::overhead(1280, 1024, 0.09, 150.0, [10.0, -5.0], 0.0, 0.0);
        // Table (X, Z) ↦ centre + (X − 10, Z + 5) / 0.09.
        let p = cam.pixel_from_table([19.0, 4.0]).unwrap();
        assert!((p[0] - (640.0 + 100.0)).abs() < 1e-9 && (p[1] - (512.0 + 100.0)).abs() < 1e-9);
        assert!((cam.cm_per_px_at_centre() - 0.09).abs() < 1e-12);
        // A point above the table projects farther from the centre (closer to the camera).
        let q = cam.project([19.0, 10.0, 4.0]).unwrap();
        assert!((q[0] - 640.0) > (p[0] - 640.0));
    }

    #[test]
    fn back_projection_inverts_projection_with_tilt() {
        let cam = Camera::overhead(1280, 1024, 0.09, 150.0, [0.0, 0.0], 0.03, -0.02);
        for t in [[0.0, 0.0], [30.0, -20.0], [-50.0, 40.0]] {
            let px = cam.pixel_from_table(t).unwrap();
            let back = cam.table_from_pixel(px).unwrap();
            assert!((back[0] - t[0]).abs() < 1e-9 && (back[1] - t[1]).abs() < 1e-9);
        }
    }
}
