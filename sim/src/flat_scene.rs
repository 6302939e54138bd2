//! Bird's-eye images of garments lying perfectly flat: the camera view of a template placed on
//! the table, rendered with tiny-skia coverage (anti-aliased edges), a fabric albedo, a soft
//! contact shadow, a lighting gradient, vignetting and sensor noise, with the exact mask and
//! landmark pixels. The simulated cloth renders through the same shading and sensor steps.
//!
//! Ground truth: the mask holds the pixels whose centre lies inside the projected outline
//! (tiny-skia's non-anti-aliased fill); landmarks are the camera projections of the template's
//! landmark vertices, in continuous pixel coordinates.
//!
//! Cost: O(W·H) per image.

use garment::Category;
use image::{GrayImage, Luma, Rgb, RgbImage};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};
use tiny_skia::{FillRule, Mask, PathBuilder, Transform};

use crate::camera::Camera;
use crate::table_texture::{Surface, TableTexture};
use crate::template::{GarmentTemplate, ShapeRanges};

/// A fabric's look.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum FabricPattern {
    Solid {
        colour: [f32; 3],
    },
    Stripes {
        colour: [f32; 3],
        second: [f32; 3],
        period_cm: f64,
    },
    Checks {
        colour: [f32; 3],
        second: [f32; 3],
        period_cm: f64,
    },
}

impl FabricPattern {
    /// The albedo at garment-local coordinates (cm).
    pub fn albedo(&self, local_cm: [f64; 2]) -> [f32; 3] {
        match *self {
            FabricPattern::Solid { colour } => colour,
            FabricPattern::Stripes {
                colour,
                second,
                period_cm,
            } => {
                if (local_cm[1] / period_cm).rem_euclid(1.0) < 0.5 {
                    colour
                } else {
                    second
                }
            }
            FabricPattern::Checks {
                colour,
                second,
                period_cm,
            } => {
                let a = (local_cm[0] / period_cm).floor() as i64
                    + (local_cm[1] / period_cm).floor() as i64;
                if a.rem_euclid(2) == 0 { colour } else { second }
            }
        }
    }

    /// A random fabric from a wide palette: white, black, table-like beige, saturated colours;
    /// solid, striped or checked.
    pub fn sample(rng: &mut impl Rng) -> Self {
        const PALETTE: [[f32; 3]; 12] = [
            [0.92, 0.92, 0.90],
            [0.08, 0.08, 0.09],
            [0.82, 0.70, 0.52],
            [0.75, 0.12, 0.12],
            [0.12, 0.25, 0.65],
            [0.15, 0.50, 0.25],
            [0.90, 0.75, 0.15],
            [0.45, 0.20, 0.55],
            [0.20, 0.55, 0.70],
            [0.85, 0.45, 0.60],
            [0.35, 0.38, 0.42],
            [0.95, 0.55, 0.20],
        ];
        let colour = PALETTE[rng.random_range(0..PALETTE.len())];
        let second = PALETTE[rng.random_range(0..PALETTE.len())];
        match rng.random_range(0..10) {
            0..=5 => FabricPattern::Solid { colour },
            6..=7 => FabricPattern::Stripes {
                colour,
                second,
                period_cm: rng.random_range(1.0..5.0),
            },
            _ => FabricPattern::Checks {
                colour,
                second,
                period_cm: rng.random_range(1.5..6.0),
            },
        }
    }
}

/// Camera and sensor effects.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorParams {
    /// Standard deviation of additive Gaussian noise, in [0, 1] units.
    pub noise_sigma: f32,
    /// Relative darkening at the image corners.
    pub vignetting: f32,
    /// Relative brightness change across the image (a light from one side).
    pub light_gradient: f32,
}

impl Default for SensorParams {
    fn default() -> Self {
        Self {
            noise_sigma: 0.015,
            vignetting: 0.12,
            light_gradient: 0.08,
        }
    }
}

/// A rendered sample: image, exact mask and landmark pixels.
#[derive(Debug, Clone)]
pub struct Rendered {
    pub image: RgbImage,
    /// 255 on the garment, 0 elsewhere.
    pub mask: GrayImage,
    pub landmarks_px: Vec<[f64; 2]>,
}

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
        let fabric = FabricPattern::sample(&mut rng);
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

    /// Renders the scene.
    pub fn render(&self) -> Rendered {
        self.render_with(true)
    }

    /// Renders the same table, light and sensor without the garment (an empty-table image to
    /// learn the background from, or to test that no garment is found). Its noise differs.
    pub fn render_empty_table(&self) -> RgbImage {
        self.render_with(false).image
    }

    fn render_with(&self, garment: bool) -> Rendered {
        let placed = self.placed();
        let outline_px: Vec<[f64; 2]> = placed
            .outline_cm
            .iter()
            .map(|&p| {
                self.camera
                    .pixel_from_table(p)
                    .expect("the table is in front of the camera")
            })
            .collect();
        let landmarks_px = placed
            .landmarks_cm()
            .iter()
            .map(|&p| self.camera.pixel_from_table(p).expect("visible"))
            .collect();
        let (w, h) = (self.camera.width_px, self.camera.height_px);
        let outline_px: &[[f64; 2]] = if garment { &outline_px } else { &[] };
        let coverage = polygon_mask(outline_px, w, h, true, [0.0, 0.0]);
        let inside = polygon_mask(outline_px, w, h, false, [0.0, 0.0]);
        let shadow = box_blur(
            &polygon_mask(outline_px, w, h, true, [3.0, 4.0]),
            w as usize,
            h as usize,
            6,
        );
        let (s, c) = self.rotation_rad.sin_cos();
        let mut rng = ChaCha8Rng::seed_from_u64(
            self.seed
                ^ if garment {
                    0x006e_6f69_7365
                } else {
                    0x0074_6162_6c65
                },
        );
        let noise = Normal::new(0.0, f64::from(self.sensor.noise_sigma)).expect("finite sigma");
        let mut image = RgbImage::new(w, h);
        let mut mask = GrayImage::new(w, h);
        let (half_w, half_h) = (f64::from(w) / 2.0, f64::from(h) / 2.0);
        for y in 0..h {
            for x in 0..w {
                let i = (y * w + x) as usize;
                let pixel = [f64::from(x) + 0.5, f64::from(y) + 0.5];
                let table_cm = self.camera.table_from_pixel(pixel).expect("looking down");
                let shade_table = 1.0 - 0.35 * f64::from(shadow[i]) / 255.0;
                let table = self
                    .table
                    .albedo(table_cm)
                    .map(|v| f64::from(v) * shade_table);
                let a = f64::from(coverage[i]) / 255.0;
                let colour = if a > 0.0 {
                    let d = [
                        table_cm[0] - self.offset_cm[0],
                        table_cm[1] - self.offset_cm[1],
                    ];
                    let local = [c * d[0] + s * d[1], -s * d[0] + c * d[1]];
                    let fabric = self.fabric.albedo(local).map(f64::from);
                    std::array::from_fn(|k| a * fabric[k] + (1.0 - a) * table[k])
                } else {
                    table
                };
                let r2 =
                    ((pixel[0] - half_w) / half_w).powi(2) + ((pixel[1] - half_h) / half_h).powi(2);
                let light = (1.0 - f64::from(self.sensor.vignetting) * r2 / 2.0)
                    * (1.0
                        + f64::from(self.sensor.light_gradient) * (pixel[0] / f64::from(w) - 0.5));
                let rgb: [u8; 3] = std::array::from_fn(|k| {
                    ((colour[k] * light + noise.sample(&mut rng)).clamp(0.0, 1.0) * 255.0).round()
                        as u8
                });
                image.put_pixel(x, y, Rgb(rgb));
                mask.put_pixel(x, y, Luma([if inside[i] > 0 { 255 } else { 0 }]));
            }
        }
        Rendered {
            image,
            mask,
            landmarks_px,
        }
    }
}

/// An offset that keeps the rotated template inside the view with the margin, or `None`.
fn fit_in_view(
    template: &GarmentTemplate,
    rotation_rad: f64,
    camera: &Camera,
    rng: &mut impl Rng,
) -> Option<[f64; 2]> {
    let at_origin = template.placed(rotation_rad, [0.0, 0.0]);
    let margin_cm = VIEW_MARGIN_PX * camera.cm_per_px_at_centre();
    let lo = camera.table_from_pixel([0.0, 0.0])?;
    let hi = camera.table_from_pixel([f64::from(camera.width_px), f64::from(camera.height_px)])?;
    let (mut min, mut max) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in &at_origin.outline_cm {
        for k in 0..2 {
            min[k] = min[k].min(p[k]);
            max[k] = max[k].max(p[k]);
        }
    }
    let mut offset = [0.0; 2];
    for k in 0..2 {
        let (from, to) = (lo[k] + margin_cm - min[k], hi[k] - margin_cm - max[k]);
        if from > to {
            return None;
        }
        offset[k] = rng.random_range(from..=to);
    }
    Some(offset)
}

/// Coverage (0–255) of a pixel polygon, moved by `shift_px`.
fn polygon_mask(
    outline_px: &[[f64; 2]],
    w: u32,
    h: u32,
    anti_alias: bool,
    shift_px: [f64; 2],
) -> Vec<u8> {
    let mut builder = PathBuilder::new();
    for (k, p) in outline_px.iter().enumerate() {
        let (x, y) = ((p[0] + shift_px[0]) as f32, (p[1] + shift_px[1]) as f32);
        if k == 0 {
            builder.move_to(x, y)
        } else {
            builder.line_to(x, y)
        }
    }
    builder.close();
    let mut mask = Mask::new(w, h).expect("a non-empty image");
    if let Some(path) = builder.finish() {
        mask.fill_path(&path, FillRule::Winding, anti_alias, Transform::identity());
    }
    mask.data().to_vec()
}

/// A separable box blur of radius `r`.
fn box_blur(values: &[u8], w: usize, h: usize, r: usize) -> Vec<u8> {
    let pass = |src: &[f32], stride: usize, step: usize, len: usize, lines: usize| {
        let mut out = vec![0f32; src.len()];
        for line in 0..lines {
            let at = |k: usize| line * stride + k * step;
            let mut sum: f32 = (0..=r.min(len - 1)).map(|k| src[at(k)]).sum();
            for k in 0..len {
                let count = (k + r).min(len - 1) - k.saturating_sub(r) + 1;
                out[at(k)] = sum / count as f32;
                if k + r + 1 < len {
                    sum += src[at(k + r + 1)];
                }
                if k >= r {
                    sum -= src[at(k - r)];
                }
            }
        }
        out
    };
    let v: Vec<f32> = values.iter().map(|&b| f32::from(b)).collect();
    let horizontal = pass(&v, w, 1, w, h);
    let both = pass(&horizontal, 1, w, h, w);
    both.iter().map(|&f| f.round() as u8).collect()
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

    #[test]
    fn box_blur_preserves_a_constant_and_spreads_a_point() {
        let flat = box_blur(&[100; 25], 5, 5, 2);
        assert!(flat.iter().all(|&v| v == 100));
        let mut point = vec![0u8; 49];
        point[24] = 245;
        let blurred = box_blur(&point, 7, 7, 1);
        assert_eq!(blurred[24], (245.0f32 / 9.0).round() as u8);
        assert_eq!(blurred[0], 0);
    }
}
