//! Bird's-eye rendering of a cloth mesh on the table: a z-buffered triangle rasteriser (the
//! nearest layer wins at every pixel, which is drawing the triangles in height order without the
//! ties of a painter's sort), anti-aliased silhouette coverage from tiny-skia, per-pixel
//! interpolated vertex normals (no faceting) under a directional plus ambient light, the fabric's
//! albedo looked up at the interpolated rest position (so patterns follow the cloth), a soft
//! contact shadow, a lighting gradient, vignetting, sensor noise and optional blur. The
//! photographic effects of [`crate::photo`] come on when drawn: fabric detail
//! ([`crate::fabric_detail`]) and a Blinn–Phong sheen on the cloth, a bright spot on the table,
//! soft shadows from the z-buffer's heights ([`crate::shadow_map`]) and the camera's effects
//! ([`crate::camera_effects`]).
//!
//! Ground truth: the mask holds the pixels whose centre lies on a triangle's projection; the
//! mask and the image come from the same projected triangles.
//!
//! Written by hand: the rasteriser (barycentric interpolation and a depth test), because
//! tiny-skia fills paths with flat colours or gradients, not interpolated attributes.
//!
//! Cost: O(W·H + covered pixels per layer + V) per image for V vertices.

use image::{GrayImage, Luma, Rgb, RgbImage};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};
use tiny_skia::{FillRule, Mask, PathBuilder, Transform};

use crate::camera::Camera;
use crate::gaussian_blur::box_blur_f32;
use crate::photo::Photo;
use crate::shadow_map::{self, LightInImage};
use crate::table_texture::TableTexture;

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
    /// Small dots of `second` on `colour`, `period_cm` apart.
    Print {
        colour: [f32; 3],
        second: [f32; 3],
        period_cm: f64,
    },
}

/// The colours fabrics are drawn from: white, black, table-like beige, grey and saturated hues.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FabricColour {
    White,
    Black,
    Beige,
    Red,
    Blue,
    Green,
    Yellow,
    Purple,
    Teal,
    Pink,
    Grey,
    Orange,
}

impl FabricColour {
    pub const ALL: [FabricColour; 12] = [
        FabricColour::White,
        FabricColour::Black,
        FabricColour::Beige,
        FabricColour::Red,
        FabricColour::Blue,
        FabricColour::Green,
        FabricColour::Yellow,
        FabricColour::Purple,
        FabricColour::Teal,
        FabricColour::Pink,
        FabricColour::Grey,
        FabricColour::Orange,
    ];

    /// Linear albedo in [0, 1].
    pub fn rgb(self) -> [f32; 3] {
        match self {
            FabricColour::White => [0.92, 0.92, 0.90],
            FabricColour::Black => [0.08, 0.08, 0.09],
            FabricColour::Beige => [0.82, 0.70, 0.52],
            FabricColour::Red => [0.75, 0.12, 0.12],
            FabricColour::Blue => [0.12, 0.25, 0.65],
            FabricColour::Green => [0.15, 0.50, 0.25],
            FabricColour::Yellow => [0.90, 0.75, 0.15],
            FabricColour::Purple => [0.45, 0.20, 0.55],
            FabricColour::Teal => [0.20, 0.55, 0.70],
            FabricColour::Pink => [0.85, 0.45, 0.60],
            FabricColour::Grey => [0.35, 0.38, 0.42],
            FabricColour::Orange => [0.95, 0.55, 0.20],
        }
    }
}

impl FabricPattern {
    /// The main colour.
    pub fn colour(&self) -> [f32; 3] {
        match *self {
            FabricPattern::Solid { colour }
            | FabricPattern::Stripes { colour, .. }
            | FabricPattern::Checks { colour, .. }
            | FabricPattern::Print { colour, .. } => colour,
        }
    }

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
            FabricPattern::Print {
                colour,
                second,
                period_cm,
            } => {
                let u = (local_cm[0] / period_cm).rem_euclid(1.0) - 0.5;
                let v = (local_cm[1] / period_cm).rem_euclid(1.0) - 0.5;
                if u * u + v * v < 0.04 { second } else { colour }
            }
        }
    }

    /// A random fabric in colours of `palette` (not empty): solid, striped, checked or printed.
    pub fn sample(palette: &[FabricColour], rng: &mut impl Rng) -> Self {
        let pick = |rng: &mut dyn rand::RngCore| palette[rng.random_range(0..palette.len())].rgb();
        let colour = pick(rng);
        let second = pick(rng);
        match rng.random_range(0..10) {
            0..=4 => FabricPattern::Solid { colour },
            5..=6 => FabricPattern::Stripes {
                colour,
                second,
                period_cm: rng.random_range(1.0..5.0),
            },
            7..=8 => FabricPattern::Checks {
                colour,
                second,
                period_cm: rng.random_range(1.5..6.0),
            },
            _ => FabricPattern::Print {
                colour,
                second,
                period_cm: rng.random_range(0.8..2.5),
            },
        }
    }
}

/// Camera and sensor effects.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorParams {
    /// Standard deviation of additive Gaussian noise, in [0, 1] units.
    pub noise_sigma: f32,
    /// Relative darkening at the image corners.
    pub vignetting: f32,
    /// Relative brightness change across the image (a light from one side).
    pub light_gradient: f32,
    /// Radius of a box blur (defocus), px; 0 for none.
    pub blur_px: u32,
    /// JPEG compression of the final image (quality 1–100), or none.
    pub jpeg_quality: Option<u8>,
}

impl Default for SensorParams {
    fn default() -> Self {
        Self {
            noise_sigma: 0.015,
            vignetting: 0.12,
            light_gradient: 0.08,
            blur_px: 0,
            jpeg_quality: None,
        }
    }
}

/// The scene light: a directional light plus ambient.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Light {
    /// Direction towards the light (normalised when used), world frame.
    pub towards: [f64; 3],
    /// Ambient share of the light on a flat surface, in [0, 1].
    pub ambient: f64,
}

impl Default for Light {
    fn default() -> Self {
        Self {
            towards: [0.35, 1.0, -0.25],
            ambient: 0.35,
        }
    }
}

/// A triangle mesh to render: world positions (cm), triangles and the rest positions that
/// carry the fabric pattern.
#[derive(Debug, Clone, Copy)]
pub struct ClothSurface<'a> {
    pub positions_cm: &'a [[f64; 3]],
    pub triangles: &'a [[u32; 3]],
    pub rest_cm: &'a [[f64; 2]],
    pub fabric: &'a FabricPattern,
}

/// A rendered image and its exact mask.
#[derive(Debug, Clone)]
pub struct Rendered {
    pub image: RgbImage,
    /// 255 on the garment, 0 elsewhere.
    pub mask: GrayImage,
}

/// Everything but the garment: camera, table, light, sensor and the photographic look.
#[derive(Debug, Clone, PartialEq)]
pub struct Stage {
    pub camera: Camera,
    pub table: TableTexture,
    pub light: Light,
    pub sensor: SensorParams,
    /// The drawn photographic effects; the default has none.
    pub photo: Photo,
}

/// Per pixel: the nearest triangle and the barycentric weights of its vertices.
#[derive(Debug, Clone, Copy)]
struct Fragment {
    depth: f64,
    triangle: u32,
    weights: [f64; 3],
}

impl Stage {
    /// Renders the stage with `cloth` on it (or the empty table); `noise_seed` seeds the sensor
    /// noise.
    pub fn render(&self, cloth: Option<ClothSurface<'_>>, noise_seed: u64) -> Rendered {
        let (w, h) = (self.camera.width_px, self.camera.height_px);
        let (wu, hu) = (w as usize, h as usize);
        let projected: Vec<Option<([f64; 2], f64)>> = cloth
            .map(|c| {
                c.positions_cm
                    .iter()
                    .map(|&p| self.camera.project(p).map(|px| (px, self.camera.depth(p))))
                    .collect()
            })
            .unwrap_or_default();
        let mut fragments: Vec<Option<Fragment>> = vec![None; wu * hu];
        let mut outline = Vec::new();
        let mut normals = Vec::new();
        if let Some(c) = cloth {
            normals = vertex_normals(c.positions_cm, c.triangles, self.camera.position_cm);
            for (t, tri) in c.triangles.iter().enumerate() {
                let Some(corners) = tri
                    .iter()
                    .map(|&i| projected[i as usize])
                    .collect::<Option<Vec<_>>>()
                else {
                    continue;
                };
                rasterise(&corners, t as u32, wu, hu, &mut fragments);
                outline.push(corners.iter().map(|c| c.0).collect::<Vec<_>>());
            }
        }
        let coverage = triangles_coverage(&outline, w, h, [0.0, 0.0]);
        let shadow = box_blur(&triangles_coverage(&outline, w, h, [3.0, 4.0]), wu, hu, 6);
        let light_dir = normalised(self.light.towards);
        let flat_shade = self.light.ambient + (1.0 - self.light.ambient) * light_dir[1].max(0.0);
        let photo = &self.photo;
        let world_point = |f: &Fragment| -> [f64; 3] {
            let c = cloth.expect("fragments come from the cloth");
            let tri = c.triangles[f.triangle as usize];
            std::array::from_fn(|d| {
                (0..3)
                    .map(|k| f.weights[k] * c.positions_cm[tri[k] as usize][d])
                    .sum()
            })
        };
        let cast_shadow: Option<(f64, Vec<f32>)> = photo.shadow.and_then(|shadow| {
            let light = light_in_image(&self.camera, light_dir)?;
            let heights: Vec<f32> = fragments
                .iter()
                .map(|f| f.map_or(0.0, |f| world_point(&f)[1].max(0.0) as f32))
                .collect();
            let occlusion = shadow_map::occlusion(&heights, wu, hu, light, shadow.blur_px);
            Some((shadow.strength, occlusion))
        });
        let garment_colour = |f: &Fragment| -> [f64; 3] {
            let c = cloth.expect("fragments come from the cloth");
            let tri = c.triangles[f.triangle as usize];
            let mut rest = [0.0; 2];
            let mut n = [0.0; 3];
            for k in 0..3 {
                let i = tri[k] as usize;
                for d in 0..2 {
                    rest[d] += f.weights[k] * c.rest_cm[i][d];
                }
                for d in 0..3 {
                    n[d] += f.weights[k] * normals[i][d];
                }
            }
            let n = normalised(n);
            let lambert =
                (n[0] * light_dir[0] + n[1] * light_dir[1] + n[2] * light_dir[2]).max(0.0);
            let shade = (self.light.ambient + (1.0 - self.light.ambient) * lambert) / flat_shade;
            let albedo = photo.detail.apply(rest, c.fabric.albedo(rest));
            let diffuse = albedo.map(|v| f64::from(v) * shade);
            match photo.sheen {
                Some(sheen) => {
                    let p = world_point(f);
                    let eye = self.camera.position_cm;
                    let view = normalised([eye[0] - p[0], eye[1] - p[1], eye[2] - p[2]]);
                    let half = normalised(std::array::from_fn(|d| light_dir[d] + view[d]));
                    let facing = (n[0] * half[0] + n[1] * half[1] + n[2] * half[2]).max(0.0);
                    let highlight = sheen.strength * facing.powf(sheen.exponent);
                    diffuse.map(|v| v + highlight)
                }
                None => diffuse,
            }
        };
        let mut linear = vec![[0.0f64; 3]; wu * hu];
        let mut mask = GrayImage::new(w, h);
        let (half_w, half_h) = (f64::from(w) / 2.0, f64::from(h) / 2.0);
        for y in 0..hu {
            for x in 0..wu {
                let i = y * wu + x;
                let pixel = [x as f64 + 0.5, y as f64 + 0.5];
                let table_cm = self.camera.table_from_pixel(pixel).unwrap_or([0.0, 0.0]);
                let shade_table = 1.0 - 0.35 * f64::from(shadow[i]) / 255.0;
                let table = self
                    .table
                    .albedo(table_cm)
                    .map(|v| f64::from(v) * shade_table);
                let table = match photo.bright_spot {
                    Some(spot) => table.map(|v| v * spot.factor(pixel)),
                    None => table,
                };
                let a = f64::from(coverage[i]) / 255.0;
                let colour = if a > 0.0 {
                    // An edge pixel whose centre misses the cloth takes a neighbour's colour.
                    let fragment =
                        fragments[i].or_else(|| neighbour_fragment(&fragments, x, y, wu, hu));
                    match fragment {
                        Some(f) => {
                            let fabric = garment_colour(&f);
                            std::array::from_fn(|k| a * fabric[k] + (1.0 - a) * table[k])
                        }
                        None => table,
                    }
                } else {
                    table
                };
                let r2 =
                    ((pixel[0] - half_w) / half_w).powi(2) + ((pixel[1] - half_h) / half_h).powi(2);
                let light = (1.0 - f64::from(self.sensor.vignetting) * r2 / 2.0)
                    * (1.0
                        + f64::from(self.sensor.light_gradient) * (pixel[0] / f64::from(w) - 0.5));
                let light = match &cast_shadow {
                    Some((strength, occlusion)) => {
                        light * (1.0 - strength * f64::from(occlusion[i]))
                    }
                    None => light,
                };
                linear[i] = colour.map(|v| v * light);
                if fragments[i].is_some() {
                    mask.put_pixel(x as u32, y as u32, Luma([255]));
                }
            }
        }
        if self.sensor.blur_px > 0 {
            for k in 0..3 {
                let channel: Vec<f32> = linear.iter().map(|c| c[k] as f32).collect();
                let blurred = box_blur_f32(&channel, wu, hu, self.sensor.blur_px as usize);
                for (c, b) in linear.iter_mut().zip(blurred) {
                    c[k] = f64::from(b);
                }
            }
        }
        photo.camera.apply(&mut linear, wu, hu, noise_seed);
        let mut rng = ChaCha8Rng::seed_from_u64(noise_seed);
        let noise =
            Normal::new(0.0, f64::from(self.sensor.noise_sigma.max(0.0))).expect("finite sigma");
        let mut image = RgbImage::new(w, h);
        for (i, c) in linear.iter().enumerate() {
            let rgb: [u8; 3] = std::array::from_fn(|k| {
                ((c[k] + noise.sample(&mut rng)).clamp(0.0, 1.0) * 255.0).round() as u8
            });
            image.put_pixel((i % wu) as u32, (i / wu) as u32, Rgb(rgb));
        }
        if let Some(quality) = self.sensor.jpeg_quality {
            image = jpeg_round_trip(&image, quality);
        }
        Rendered { image, mask }
    }
}

/// The image as a JPEG decoder would see it after compression at `quality`.
fn jpeg_round_trip(image: &RgbImage, quality: u8) -> RgbImage {
    let mut bytes = Vec::new();
    let encoded =
        image::codecs::jpeg::JpegEncoder::new_with_quality(&mut bytes, quality.clamp(1, 100))
            .encode_image(image);
    match encoded
        .ok()
        .and_then(|()| image::load_from_memory_with_format(&bytes, image::ImageFormat::Jpeg).ok())
    {
        Some(decoded) => decoded.to_rgb8(),
        None => image.clone(),
    }
}

/// The light's direction across the image and the rise of a ray to it per pixel, at the image
/// centre; `None` for a light straight overhead or below the table.
fn light_in_image(camera: &Camera, towards: [f64; 3]) -> Option<LightInImage> {
    const STEP_CM: f64 = 10.0;
    let horizontal = towards[0].hypot(towards[2]);
    if horizontal < 1e-6 || towards[1] <= 0.0 {
        return None;
    }
    let centre = [
        f64::from(camera.width_px) / 2.0,
        f64::from(camera.height_px) / 2.0,
    ];
    let table = camera.table_from_pixel(centre)?;
    let a = camera.pixel_from_table(table)?;
    let b = camera.pixel_from_table([
        table[0] + STEP_CM * towards[0] / horizontal,
        table[1] + STEP_CM * towards[2] / horizontal,
    ])?;
    let length_px = (b[0] - a[0]).hypot(b[1] - a[1]);
    Some(LightInImage {
        direction_px: [(b[0] - a[0]) / length_px, (b[1] - a[1]) / length_px],
        rise_cm_per_px: towards[1] / horizontal * STEP_CM / length_px,
    })
}

fn normalised(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if n > 0.0 {
        v.map(|c| c / n)
    } else {
        [0.0, 1.0, 0.0]
    }
}

/// Area-weighted vertex normals, each turned towards the camera (cloth is two-sided).
fn vertex_normals(
    positions_cm: &[[f64; 3]],
    triangles: &[[u32; 3]],
    camera_cm: [f64; 3],
) -> Vec<[f64; 3]> {
    let mut normals = vec![[0.0; 3]; positions_cm.len()];
    for tri in triangles {
        let [a, b, c] = tri.map(|i| positions_cm[i as usize]);
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let mut n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let to_camera = [
            camera_cm[0] - a[0],
            camera_cm[1] - a[1],
            camera_cm[2] - a[2],
        ];
        if n[0] * to_camera[0] + n[1] * to_camera[1] + n[2] * to_camera[2] < 0.0 {
            n = n.map(|c| -c);
        }
        for &i in tri {
            for d in 0..3 {
                normals[i as usize][d] += n[d];
            }
        }
    }
    normals.into_iter().map(normalised).collect()
}

/// Writes the triangle's fragments at pixel centres where it is the nearest so far.
fn rasterise(
    corners: &[([f64; 2], f64)],
    triangle: u32,
    w: usize,
    h: usize,
    fragments: &mut [Option<Fragment>],
) {
    let [(a, da), (b, db), (c, dc)] = [corners[0], corners[1], corners[2]];
    let area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    if area.abs() < 1e-12 {
        return;
    }
    let min_x = a[0].min(b[0]).min(c[0]).floor().max(0.0) as usize;
    let max_x = (a[0].max(b[0]).max(c[0]).ceil() as usize).min(w);
    let min_y = a[1].min(b[1]).min(c[1]).floor().max(0.0) as usize;
    let max_y = (a[1].max(b[1]).max(c[1]).ceil() as usize).min(h);
    for y in min_y..max_y {
        for x in min_x..max_x {
            let p = [x as f64 + 0.5, y as f64 + 0.5];
            let wa = ((b[0] - p[0]) * (c[1] - p[1]) - (b[1] - p[1]) * (c[0] - p[0])) / area;
            let wb = ((c[0] - p[0]) * (a[1] - p[1]) - (c[1] - p[1]) * (a[0] - p[0])) / area;
            let wc = 1.0 - wa - wb;
            if wa < 0.0 || wb < 0.0 || wc < 0.0 {
                continue;
            }
            let depth = wa * da + wb * db + wc * dc;
            let slot = &mut fragments[y * w + x];
            if slot.is_none_or(|f| depth < f.depth) {
                *slot = Some(Fragment {
                    depth,
                    triangle,
                    weights: [wa, wb, wc],
                });
            }
        }
    }
}

fn neighbour_fragment(
    fragments: &[Option<Fragment>],
    x: usize,
    y: usize,
    w: usize,
    h: usize,
) -> Option<Fragment> {
    for dy in -1i64..=1 {
        for dx in -1i64..=1 {
            let (nx, ny) = (x as i64 + dx, y as i64 + dy);
            if nx >= 0
                && ny >= 0
                && (nx as usize) < w
                && (ny as usize) < h
                && let Some(f) = fragments[ny as usize * w + nx as usize]
            {
                return Some(f);
            }
        }
    }
    None
}

/// Anti-aliased coverage (0–255) of the union of pixel triangles, moved by `shift_px`. Each
/// triangle is added with the same orientation, so overlapping layers add up under the non-zero
/// rule instead of cancelling.
fn triangles_coverage(
    triangles_px: &[Vec<[f64; 2]>],
    w: u32,
    h: u32,
    shift_px: [f64; 2],
) -> Vec<u8> {
    let mut builder = PathBuilder::new();
    for t in triangles_px {
        let (a, mut b, mut c) = (t[0], t[1], t[2]);
        if (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) < 0.0 {
            std::mem::swap(&mut b, &mut c);
        }
        for (k, p) in [a, b, c].iter().enumerate() {
            let (x, y) = ((p[0] + shift_px[0]) as f32, (p[1] + shift_px[1]) as f32);
            if k == 0 {
                builder.move_to(x, y)
            } else {
                builder.line_to(x, y)
            }
        }
        builder.close();
    }
    let mut mask = Mask::new(w, h).expect("a non-empty image");
    if let Some(path) = builder.finish() {
        mask.fill_path(&path, FillRule::Winding, true, Transform::identity());
    }
    mask.data().to_vec()
}

/// A separable box blur of radius `r` on 0–255 values.
fn box_blur(values: &[u8], w: usize, h: usize, r: usize) -> Vec<u8> {
    let v: Vec<f32> = values.iter().map(|&b| f32::from(b)).collect();
    box_blur_f32(&v, w, h, r)
        .iter()
        .map(|&f| f.round() as u8)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloth_mesh::ClothMesh;
    use crate::fnv::fnv1a64;
    use crate::photo::{BrightSpot, Sheen};
    use crate::table_texture::Surface;

    /// A wrinkled 30 × 40 cm towel under a small camera (240 × 192 px, 0.3 cm/px).
    fn towel_scene() -> (ClothMesh, Vec<[f64; 3]>) {
        let mesh = ClothMesh::from_template(&crate::template::towel(30.0, 40.0), 2.5).unwrap();
        let positions = mesh
            .rest_cm
            .iter()
            .map(|p| {
                [
                    p[0] + 3.0,
                    0.25 + 1.5 * (p[0] / 6.0).sin().max(0.0),
                    p[1] - 2.0,
                ]
            })
            .collect();
        (mesh, positions)
    }

    fn small_stage(surface: Surface, sensor: SensorParams) -> Stage {
        Stage {
            camera: Camera::overhead(240, 192, 0.3, 150.0, [0.0, 0.0], 0.0, 0.0),
            table: TableTexture::new(surface, 11, 0.2),
            light: Light::default(),
            sensor,
            photo: Photo::default(),
        }
    }

    /// Image and mask bytes of the towel on each surface with the default sensor, and with blur
    /// and JPEG.
    fn default_render_hashes() -> Vec<u64> {
        let (mesh, positions) = towel_scene();
        let fabric = FabricPattern::Checks {
            colour: [0.75, 0.12, 0.12],
            second: [0.92, 0.92, 0.90],
            period_cm: 4.0,
        };
        let cloth = ClothSurface {
            positions_cm: &positions,
            triangles: &mesh.triangles,
            rest_cm: &mesh.rest_cm,
            fabric: &fabric,
        };
        let blurred = SensorParams {
            blur_px: 2,
            jpeg_quality: Some(80),
            ..SensorParams::default()
        };
        [
            (Surface::LightWood, SensorParams::default()),
            (Surface::DarkWood, SensorParams::default()),
            (Surface::GreenFelt, blurred),
        ]
        .into_iter()
        .map(|(surface, sensor)| {
            let r = small_stage(surface, sensor).render(Some(cloth), 5);
            fnv1a64(r.image.as_raw()) ^ fnv1a64(r.mask.as_raw()).rotate_left(1)
        })
        .collect()
    }

    #[test]
    fn default_renders_match_the_renderer_before_the_photographic_effects() {
        // The hashes of the same renders by the renderer of commit 8742be7 (no photographic
        // effects): absent new parameters must render bit for bit as before.
        let hashes = default_render_hashes();
        assert_eq!(
            hashes,
            vec![
                0x9c66_1e0e_782a_47c2,
                0xd862_6d72_3e3f_390a,
                0x2e77_34b3_b730_0ace
            ]
        );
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

    /// The towel on laminate, rendered with `photo` under the default light.
    fn render_with(photo: Photo, sensor: SensorParams) -> Rendered {
        render_lit(photo, sensor, Light::default())
    }

    fn render_lit(photo: Photo, sensor: SensorParams, light: Light) -> Rendered {
        let (mesh, positions) = towel_scene();
        let fabric = FabricPattern::Solid {
            colour: [0.75, 0.12, 0.12],
        };
        let stage = Stage {
            photo,
            light,
            ..small_stage(Surface::Laminate, sensor)
        };
        stage.render(
            Some(ClothSurface {
                positions_cm: &positions,
                triangles: &mesh.triangles,
                rest_cm: &mesh.rest_cm,
                fabric: &fabric,
            }),
            5,
        )
    }

    fn quiet() -> SensorParams {
        SensorParams {
            noise_sigma: 0.0,
            ..SensorParams::default()
        }
    }

    fn mean_channel(image: &RgbImage, k: usize) -> f64 {
        image.pixels().map(|p| f64::from(p[k])).sum::<f64>()
            / f64::from(image.width() * image.height())
    }

    /// Pixels of the two renders that differ, each with whether the mask holds it.
    fn changed(a: &Rendered, b: &Rendered) -> Vec<(u32, u32, bool)> {
        assert_eq!(a.mask, b.mask, "an effect changed the mask");
        a.image
            .enumerate_pixels()
            .filter(|&(x, y, p)| b.image.get_pixel(x, y) != p)
            .map(|(x, y, _)| (x, y, a.mask.get_pixel(x, y)[0] > 0))
            .collect()
    }

    /// Whether the mask holds a pixel within one of (x, y) (the cloth's anti-aliased edge).
    fn near_mask(mask: &GrayImage, x: u32, y: u32) -> bool {
        (x.saturating_sub(1)..=(x + 1).min(mask.width() - 1)).any(|i| {
            (y.saturating_sub(1)..=(y + 1).min(mask.height() - 1))
                .any(|j| mask.get_pixel(i, j)[0] > 0)
        })
    }

    #[test]
    fn white_balance_and_exposure_move_the_mean_colour_not_the_mask() {
        let plain = render_with(Photo::default(), quiet());
        let mut photo = Photo::default();
        photo.camera.white_balance = Some([1.2, 1.0, 0.8]);
        let balanced = render_with(photo.clone(), quiet());
        assert!(!changed(&balanced, &plain).is_empty());
        let ratio = |k| mean_channel(&balanced.image, k) / mean_channel(&plain.image, k);
        assert!((ratio(0) - 1.2).abs() < 0.03, "{}", ratio(0));
        assert!((ratio(1) - 1.0).abs() < 0.005, "{}", ratio(1));
        assert!((ratio(2) - 0.8).abs() < 0.03, "{}", ratio(2));
        photo.camera.white_balance = None;
        photo.camera.exposure_stops = Some(-1.0);
        let darker = render_with(photo, quiet());
        changed(&darker, &plain);
        for k in 0..3 {
            let r = mean_channel(&darker.image, k) / mean_channel(&plain.image, k);
            assert!((r - 0.5).abs() < 0.01, "{k}: {r}");
        }
    }

    #[test]
    fn a_bright_spot_brightens_the_table_round_its_centre_only() {
        let plain = render_with(Photo::default(), quiet());
        let spot = BrightSpot {
            centre_px: [30.0, 30.0],
            radius_px: 10.0,
            gain: 0.5,
        };
        let lit = render_with(
            Photo {
                bright_spot: Some(spot),
                ..Photo::default()
            },
            quiet(),
        );
        let diffs = changed(&lit, &plain);
        assert!(diffs.len() > 100, "{}", diffs.len());
        for (x, y, on_cloth) in diffs {
            assert!(!on_cloth);
            let d = (f64::from(x) + 0.5 - 30.0).hypot(f64::from(y) + 0.5 - 30.0);
            assert!(d < 50.0, "({x}, {y}) is {d} px away");
            let (a, b) = (lit.image.get_pixel(x, y), plain.image.get_pixel(x, y));
            assert!((0..3).all(|k| a[k] >= b[k]));
        }
        let gain = |x, y| {
            f64::from(lit.image.get_pixel(x, y)[1]) / f64::from(plain.image.get_pixel(x, y)[1])
        };
        assert!(gain(30, 30) > 1.4, "{}", gain(30, 30));
    }

    #[test]
    fn stitching_pocket_label_buttons_and_neckline_change_only_pixels_inside_the_mask() {
        use crate::fabric_detail::*;
        let outline = crate::template::towel(30.0, 40.0).outline_cm;
        let detail = FabricDetail {
            stitching: Some(Stitching {
                inset_cm: 1.0,
                dash_cm: 1.2,
                colour: [0.1, 0.1, 0.1],
                outline_cm: outline,
            }),
            pocket: Some(Pocket {
                rect: RestRect {
                    min_cm: [-12.0, -16.0],
                    max_cm: [0.0, -4.0],
                },
                tone: 0.85,
            }),
            label: Some(Label {
                rect: RestRect {
                    min_cm: [3.0, 10.0],
                    max_cm: [9.0, 13.0],
                },
                colour: [0.95, 0.95, 0.93],
            }),
            buttons: Some(Buttons {
                centres_cm: vec![[6.0, 0.0], [6.0, 5.0]],
                radius_cm: 1.0,
                colour: [0.9, 0.9, 0.2],
            }),
            // An opening reaching the top edge, as a neckline does, with a collar and placket.
            neckline: Some(Neckline {
                opening_cm: vec![[4.0, -20.0], [10.0, -20.0], [7.0, -14.0]],
                inside_shade: 0.6,
                band_cm: 1.0,
                band_tone: 0.9,
                collar_cm: 3.0,
                placket_cm: vec![[6.0, -14.0], [8.0, -14.0], [8.0, -6.0], [6.0, -6.0]],
                placket_buttons: Some(Buttons {
                    centres_cm: vec![[7.0, -10.0]],
                    radius_cm: 0.6,
                    colour: [0.1, 0.1, 0.1],
                }),
            }),
            ..FabricDetail::default()
        };
        let plain = render_with(Photo::default(), quiet());
        let detailed_photo = Photo {
            detail,
            ..Photo::default()
        };
        let detailed = render_with(detailed_photo.clone(), quiet());
        let diffs = changed(&detailed, &plain);
        assert!(diffs.len() > 300, "{}", diffs.len());
        // The neckline's opening reaches the outline, so the anti-aliased edge beside it
        // blends its shade; without it every change lies inside the mask.
        for &(x, y, on_cloth) in &diffs {
            assert!(on_cloth || near_mask(&plain.mask, x, y), "({x}, {y})");
        }
        let without_neckline = render_with(
            Photo {
                detail: FabricDetail {
                    neckline: None,
                    ..detailed_photo.detail
                },
                ..Photo::default()
            },
            quiet(),
        );
        let diffs = changed(&without_neckline, &plain);
        assert!(diffs.len() > 300, "{}", diffs.len());
        assert!(diffs.iter().all(|&(_, _, on_cloth)| on_cloth));
    }

    #[test]
    fn texture_melange_and_sheen_change_only_the_cloth() {
        use crate::fabric_detail::*;
        let plain = render_with(Photo::default(), quiet());
        for photo in [
            Photo {
                detail: FabricDetail {
                    texture: Some(MicroTexture {
                        kind: MicroTextureKind::Weave,
                        period_cm: 1.0,
                        contrast: 0.2,
                    }),
                    melange: Some(Melange {
                        amplitude: 0.2,
                        seed: 1,
                    }),
                    ..FabricDetail::default()
                },
                ..Photo::default()
            },
            Photo {
                sheen: Some(Sheen {
                    strength: 0.3,
                    exponent: 10.0,
                }),
                ..Photo::default()
            },
        ] {
            let shiny = photo.sheen.is_some();
            let r = render_with(photo, quiet());
            let diffs = changed(&r, &plain);
            assert!(diffs.len() > 1000, "{}", diffs.len());
            for (x, y, _) in diffs {
                assert!(near_mask(&r.mask, x, y), "({x}, {y})");
                if shiny {
                    let (a, b) = (r.image.get_pixel(x, y), plain.image.get_pixel(x, y));
                    assert!((0..3).all(|k| a[k] >= b[k]), "sheen only adds light");
                }
            }
        }
    }

    #[test]
    fn soft_shadows_darken_near_the_raised_cloth_only() {
        // A low light from +X: a ray to it rises 0.25 cm per cm, less than the wrinkles' steepest
        // slope (1.5 / 6 = 0.25 where they start), so they shadow the towel too.
        let low = Light {
            towards: [1.0, 0.24, 0.0],
            ambient: 0.35,
        };
        let plain = render_lit(Photo::default(), quiet(), low);
        let shaded = render_lit(
            Photo {
                shadow: Some(shadow_map::SoftShadow {
                    strength: 0.5,
                    blur_px: 1.5,
                }),
                ..Photo::default()
            },
            quiet(),
            low,
        );
        let diffs = changed(&shaded, &plain);
        // Cast on the table and by the wrinkles onto the towel itself.
        assert!(diffs.iter().any(|d| d.2) && diffs.iter().any(|d| !d.2));
        for &(x, y, _) in &diffs {
            let (a, b) = (shaded.image.get_pixel(x, y), plain.image.get_pixel(x, y));
            assert!((0..3).all(|k| a[k] <= b[k]), "a shadow only darkens");
            // The highest point is 1.75 cm up: shadows reach 1.75 / 0.24 = 7.3 cm (24 px) from
            // the cloth towards −X, plus the penumbra (σ 1.5 px, a few pixels either way); none
            // falls on its +X side.
            let near = (x.saturating_sub(6)..(x + 30).min(240)).any(|i| {
                (y.saturating_sub(6)..(y + 7).min(192)).any(|j| plain.mask.get_pixel(i, j)[0] > 0)
            });
            assert!(near, "({x}, {y})");
        }
    }

    #[test]
    fn defocus_keeps_the_mean_and_jpeg_and_chroma_noise_keep_the_mask() {
        let plain = render_with(Photo::default(), quiet());
        let mut photo = Photo::default();
        photo.camera.defocus_sigma_px = Some(2.0);
        let blurred = render_with(photo, quiet());
        assert!(changed(&blurred, &plain).len() > 1000);
        for k in 0..3 {
            let (a, b) = (
                mean_channel(&blurred.image, k),
                mean_channel(&plain.image, k),
            );
            assert!((a - b).abs() < 0.5, "{k}: {a} vs {b}");
        }
        let jpeg = render_with(
            Photo::default(),
            SensorParams {
                jpeg_quality: Some(60),
                ..quiet()
            },
        );
        assert!(!changed(&jpeg, &plain).is_empty());
        let mut photo = Photo::default();
        photo.camera.chroma_noise = Some(crate::camera_effects::ChromaNoise {
            sigma: 0.04,
            scale_px: 4.0,
        });
        let noisy = render_with(photo, quiet());
        let diffs = changed(&noisy, &plain);
        assert!(diffs.len() > 10_000);
        let luma = |p: &Rgb<u8>| {
            0.299 * f64::from(p[0]) + 0.587 * f64::from(p[1]) + 0.114 * f64::from(p[2])
        };
        let (mut dl, mut dr) = (0.0, 0.0);
        for (a, b) in noisy.image.pixels().zip(plain.image.pixels()) {
            dl += (luma(a) - luma(b)).abs();
            dr += (f64::from(a[0]) - f64::from(b[0])).abs();
        }
        assert!(dl * 5.0 < dr, "luma moved {dl}, red {dr}");
    }

    #[test]
    fn the_nearest_layer_wins_and_the_mask_is_the_pixel_centres_inside() {
        // Two overlapping squares of two triangles each, the red one nearer the camera.
        let mut fragments = vec![None; 20 * 20];
        let square = |x0: f64, depth: f64, first: u32, fragments: &mut [Option<Fragment>]| {
            let (a, b, c, d) = ([x0, 2.0], [x0 + 10.0, 2.0], [x0 + 10.0, 12.0], [x0, 12.0]);
            rasterise(
                &[(a, depth), (b, depth), (c, depth)],
                first,
                20,
                20,
                fragments,
            );
            rasterise(
                &[(a, depth), (c, depth), (d, depth)],
                first + 1,
                20,
                20,
                fragments,
            );
        };
        square(2.0, 10.0, 0, &mut fragments);
        square(6.0, 5.0, 2, &mut fragments);
        // Pixel centres (x + 0.5) in [2, 12) are covered by the first square, [6, 16) by the
        // second, rows y + 0.5 in [2, 12).
        for y in 0..20 {
            for x in 0..20 {
                let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
                let f = fragments[y * 20 + x];
                let in_first = (2.0..=12.0).contains(&cx) && (2.0..=12.0).contains(&cy);
                let in_second = (6.0..=16.0).contains(&cx) && (2.0..=12.0).contains(&cy);
                assert_eq!(f.is_some(), in_first || in_second, "({x}, {y})");
                if in_second {
                    assert!(f.unwrap().triangle >= 2);
                }
                if let Some(f) = f {
                    assert!((f.weights.iter().sum::<f64>() - 1.0).abs() < 1e-12);
                }
            }
        }
    }
}
