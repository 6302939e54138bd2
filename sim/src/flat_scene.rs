//! Bird's-eye images of garments lying perfectly flat: a template placed on the table, meshed and
//! drawn by the same renderer as the simulated cloth ([`crate::render`]), with the exact mask and
//! landmark pixels (the camera projections of the template's landmark vertices, in continuous
//! pixel coordinates). Fast, physics-free scenes for the recognizer's tests and the demo.
//!
//! Cost: O(W·H) per image.

use garment::Category;
use image::{GrayImage, RgbImage};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::camera::Camera;
use crate::cloth_mesh::ClothMesh;
use crate::photo::Photo;
use crate::render::{ClothSurface, FabricColour, FabricPattern, Light, SensorParams, Stage};
use crate::table_texture::{Surface, TableTexture};
use crate::template::{GarmentTemplate, Placement, ShapeRanges};

/// A rendered flat scene: image, exact mask and landmark pixels.
#[derive(Debug, Clone)]
pub struct FlatRendered {
    pub image: RgbImage,
    /// 255 on the garment, 0 elsewhere.
    pub mask: GrayImage,
    pub landmarks_px: Vec<[f64; 2]>,
}

/// Particle spacing of the flat mesh: flat triangles tile the outline exactly at any spacing.
const FLAT_MESH_SPACING_CM: f64 = 2.5;

/// A flat garment on the table, ready to render.
#[derive(Debug, Clone, PartialEq)]
pub struct FlatScene {
    pub camera: Camera,
    pub table: TableTexture,
    /// The template in its canonical frame, and where it lies: rotation and offset.
    pub template: GarmentTemplate,
    pub rotation_rad: f64,
    pub offset_cm: [f64; 2],
    pub fabric: FabricPattern,
    pub sensor: SensorParams,
    pub seed: u64,
}

/// Pixels of margin kept between the garment and the image border.
pub const VIEW_MARGIN_PX: f64 = 24.0;

impl FlatScene {
    /// A random scene of `category` with the paper's camera (1280×1024, 0.09 cm/px), placed at a
    /// random rotation and position that keeps the garment inside the view with a margin.
    pub fn sample(category: Category, seed: u64, ranges: &ShapeRanges) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let camera = Camera::overhead(1280, 1024, 0.09, 150.0, [0.0, 0.0], 0.0, 0.0);
        let surface = [Surface::LightWood, Surface::DarkWood][rng.random_range(0..2)];
        let table = TableTexture::new(surface, rng.random(), rng.random_range(-0.3..0.3));
        let fabric = FabricPattern::sample(&FabricColour::ALL, &mut rng);
        loop {
            let template = GarmentTemplate::sample(category, ranges, &mut rng);
            for _ in 0..20 {
                let rotation_rad = rng.random_range(0.0..std::f64::consts::TAU);
                if let Some(offset_cm) = fit_in_view(&template, rotation_rad, &camera, &mut rng) {
                    return Self {
                        camera,
                        table,
                        template,
                        rotation_rad,
                        offset_cm,
                        fabric,
                        sensor: SensorParams::default(),
                        seed,
                    };
                }
            }
        }
    }

    /// The template where it lies on the table.
    pub fn placed(&self) -> GarmentTemplate {
        self.template.placed(self.rotation_rad, self.offset_cm)
    }

    /// The landmarks' pixels.
    pub fn landmarks_px(&self) -> Vec<[f64; 2]> {
        self.placed()
            .landmarks_cm()
            .iter()
            .map(|&p| {
                self.camera
                    .pixel_from_table(p)
                    .expect("the table is in front of the camera")
            })
            .collect()
    }

    /// Renders the scene.
    pub fn render(&self) -> FlatRendered {
        let mesh = ClothMesh::from_template(&self.template, FLAT_MESH_SPACING_CM)
            .expect("a sampled template meshes");
        let placement = Placement {
            rotation_rad: self.rotation_rad,
            offset_cm: self.offset_cm,
        };
        let positions_cm = mesh.flat_positions_cm(&placement, 0.0);
        let rendered = self.stage().render(
            Some(ClothSurface {
                positions_cm: &positions_cm,
                triangles: &mesh.triangles,
                rest_cm: &mesh.rest_cm,
                fabric: &self.fabric,
            }),
            self.seed ^ 0x006e_6f69_7365,
        );
        FlatRendered {
            image: rendered.image,
            mask: rendered.mask,
            landmarks_px: self.landmarks_px(),
        }
    }

    /// Renders the same table, light and sensor without the garment (an empty-table image to
    /// learn the background from, or to test that no garment is found). Its noise differs.
    pub fn render_empty_table(&self) -> RgbImage {
        self.stage()
            .render(None, self.seed ^ 0x0074_6162_6c65)
            .image
    }

    fn stage(&self) -> Stage {
        Stage {
            camera: self.camera,
            table: self.table,
            light: Light::default(),
            sensor: self.sensor,
            photo: Photo::default(),
        }
    }
}

/// An offset that keeps the rotated template inside the view with the margin, or `None`.
pub(crate) fn fit_in_view(
    template: &GarmentTemplate,
    rotation_rad: f64,
    camera: &Camera,
    rng: &mut impl Rng,
) -> Option<[f64; 2]> {
    let at_origin = template.placed(rotation_rad, [0.0, 0.0]);
    let margin_cm = VIEW_MARGIN_PX * camera.cm_per_px_at_centre();
    let lo = camera.table_from_pixel([0.0, 0.0])?;
    let hi = camera.table_from_pixel([f64::from(camera.width_px), f64::from(camera.height_px)])?;
    let bounds = at_origin.bounds();
    let mut offset = [0.0; 2];
    for k in 0..2 {
        let (from, to) = (
            lo[k] + margin_cm - bounds.min_cm[k],
            hi[k] - margin_cm - bounds.max_cm[k],
        );
        if from > to {
            return None;
        }
        offset[k] = rng.random_range(from..=to);
    }
    Some(offset)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn landmarks_are_the_projection_and_lie_on_the_mask() {
        let ranges = ShapeRanges::default();
        for (k, category) in Category::ALL.into_iter().enumerate() {
            let scene = FlatScene::sample(category, 10 + k as u64, &ranges);
            let r = scene.render();
            for (p, cm) in r.landmarks_px.iter().zip(scene.placed().landmarks_cm()) {
                let q = scene.camera.pixel_from_table(cm).unwrap();
                assert!((p[0] - q[0]).abs() < 1e-9 && (p[1] - q[1]).abs() < 1e-9);
                // A garment pixel within 1 px of every landmark.
                let near = (-1i64..=1).any(|dy| {
                    (-1i64..=1).any(|dx| {
                        let (x, y) = (p[0] as i64 + dx, p[1] as i64 + dy);
                        r.mask.get_pixel(x as u32, y as u32)[0] == 255
                    })
                });
                assert!(near, "{category}: no mask pixel near {p:?}");
                assert!(p[0] > VIEW_MARGIN_PX - 1.0 && p[0] < 1280.0 - VIEW_MARGIN_PX + 1.0);
            }
        }
    }

    #[test]
    fn the_same_seed_renders_the_same_image() {
        let ranges = ShapeRanges::default();
        let a = FlatScene::sample(Category::Pants, 3, &ranges).render();
        let b = FlatScene::sample(Category::Pants, 3, &ranges).render();
        assert_eq!(a.image, b.image);
        assert_ne!(
            a.image,
            FlatScene::sample(Category::Pants, 4, &ranges)
                .render()
                .image
        );
    }

    #[test]
    fn the_empty_table_has_the_same_texture_and_no_garment() {
        let scene = FlatScene::sample(Category::Towel, 5, &ShapeRanges::default());
        let with = scene.render();
        let without = scene.render_empty_table();
        // Far from the garment, the two images differ by sensor noise only.
        let (mut far, mut differ) = (0u32, 0.0f64);
        for (x, y, p) in without.enumerate_pixels() {
            if with.mask.get_pixel(x, y)[0] == 0 && x % 7 == 0 && y % 7 == 0 {
                let q = with.image.get_pixel(x, y);
                differ += (0..3)
                    .map(|c| (f64::from(p[c]) - f64::from(q[c])).abs())
                    .sum::<f64>();
                far += 3;
            }
        }
        let mean_abs = differ / f64::from(far);
        assert!(mean_abs < 10.0, "mean difference {mean_abs} grey levels");
        assert_ne!(with.image, without);
    }
}
