//! Drawn test scenes with exact masks: a textured two-tone table and a noisy coloured polygon,
//! anti-aliased by 4×4 supersampling. For the crate's own tests only.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use std::collections::VecDeque;

use crate::color_image::{ColorImage, Rgb};

#[derive(Debug)]
pub struct Scene {
    pub image: ColorImage,
    /// Pixel centres inside the polygon.
    pub mask: Vec<bool>,
    pub polygon: Vec<[f64; 2]>,
    seed: u64,
}

/// Whether `p` lies inside the polygon (crossing number).
pub fn inside(polygon: &[[f64; 2]], p: [f64; 2]) -> bool {
    let mut inside = false;
    let mut j = polygon.len() - 1;
    for i in 0..polygon.len() {
        let (a, b) = (polygon[i], polygon[j]);
        if (a[1] > p[1]) != (b[1] > p[1])
            && p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0]
        {
            inside = !inside;
        }
        j = i;
    }
    inside
}

fn table_colour(x: f64, y: f64, seed: u64) -> Rgb {
    // Grain along a slanted direction; two tones in bands.
    let angle = 0.3 + (seed % 7) as f64 * 0.1;
    let u = x * angle.cos() + y * angle.sin();
    let band = ((u / 23.0).sin() + 0.4 * (u / 5.3 + y / 50.0).sin()) > 0.2;
    let (light, dark) = ([0.72, 0.55, 0.36], [0.58, 0.40, 0.24]);
    if band { dark } else { light }
}

impl Scene {
    /// A star-shaped polygon of 6–10 vertices covering about half of a `width`×`height` table.
    pub fn random_polygon(seed: u64, width: usize, height: usize) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let vertices = rng.random_range(6..=10);
        let (cx, cy) = (width as f64 / 2.0, height as f64 / 2.0);
        let radius = width.min(height) as f64 * 0.4;
        let polygon: Vec<[f64; 2]> = (0..vertices)
            .map(|k| {
                let t = f64::from(k) / f64::from(vertices) * std::f64::consts::TAU
                    + rng.random_range(-0.2..0.2);
                let r = radius * rng.random_range(0.7..1.0);
                [cx + r * t.cos(), cy + r * t.sin()]
            })
            .collect();
        let colour = [
            rng.random_range(0.05..0.3),
            rng.random_range(0.3..0.8),
            rng.random_range(0.5..0.9),
        ];
        Self::draw(seed, seed, width, height, polygon, colour)
    }

    /// The polygon in `colour` on the table, with sensor noise.
    pub fn draw(
        seed: u64,
        noise_seed: u64,
        width: usize,
        height: usize,
        polygon: Vec<[f64; 2]>,
        colour: Rgb,
    ) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(noise_seed ^ 0x5eed);
        let noise = Normal::new(0.0, 0.02).unwrap();
        let mut pixels = Vec::with_capacity(width * height);
        let mut mask = Vec::with_capacity(width * height);
        for y in 0..height {
            for x in 0..width {
                let mut coverage = 0.0;
                for sy in 0..4 {
                    for sx in 0..4 {
                        let p = [
                            x as f64 + (f64::from(sx) + 0.5) / 4.0,
                            y as f64 + (f64::from(sy) + 0.5) / 4.0,
                        ];
                        if inside(&polygon, p) {
                            coverage += 1.0 / 16.0;
                        }
                    }
                }
                mask.push(inside(&polygon, [x as f64 + 0.5, y as f64 + 0.5]));
                let table = table_colour(x as f64, y as f64, seed);
                pixels.push(std::array::from_fn(|c| {
                    let v =
                        coverage * f64::from(colour[c]) + (1.0 - coverage) * f64::from(table[c]);
                    (v + noise.sample(&mut rng)).clamp(0.0, 1.0) as f32
                }));
            }
        }
        Self {
            image: ColorImage::new(width, height, pixels).unwrap(),
            mask,
            polygon,
            seed,
        }
    }

    /// The scene's image under uneven light: every channel of a pixel times `light` at its
    /// centre, clipped to 1 as a camera does.
    pub fn lit(&self, light: impl Fn(f64, f64) -> f64) -> ColorImage {
        let w = self.image.width();
        let pixels = self
            .image
            .pixels()
            .iter()
            .enumerate()
            .map(|(i, rgb)| {
                let l = light((i % w) as f64 + 0.5, (i / w) as f64 + 0.5);
                rgb.map(|c| (f64::from(c) * l).min(1.0) as f32)
            })
            .collect();
        ColorImage::new(w, self.image.height(), pixels).unwrap()
    }

    /// The same table with no polygon and fresh noise.
    pub fn empty_table(&self) -> ColorImage {
        let outside = vec![[-5.0, -5.0], [-4.0, -5.0], [-4.0, -4.0]];
        let (w, h) = (self.image.width(), self.image.height());
        Self::draw(self.seed, self.seed + 1000, w, h, outside, [0.0; 3]).image
    }
}

/// A mask from rows of `#` (set) and `.`.
pub fn parse_mask(rows: &[&str]) -> (Vec<bool>, usize, usize) {
    let w = rows[0].len();
    (
        rows.iter()
            .flat_map(|r| r.chars().map(|c| c == '#'))
            .collect(),
        w,
        rows.len(),
    )
}

/// Breadth-first flood fill over pixels equal to `value`, 8- or 4-connected: the component
/// label of every such pixel (`usize::MAX` elsewhere). The tests' oracle.
pub fn flood_labels(mask: &[bool], w: usize, h: usize, value: bool, diagonal: bool) -> Vec<usize> {
    let mut label = vec![usize::MAX; mask.len()];
    let mut next = 0;
    for start in 0..mask.len() {
        if mask[start] != value || label[start] != usize::MAX {
            continue;
        }
        label[start] = next;
        let mut queue = VecDeque::from([start]);
        while let Some(p) = queue.pop_front() {
            let (x, y) = ((p % w) as i64, (p / w) as i64);
            for dy in -1..=1i64 {
                for dx in -1..=1i64 {
                    if (dx == 0 && dy == 0) || (!diagonal && dx != 0 && dy != 0) {
                        continue;
                    }
                    let (nx, ny) = (x + dx, y + dy);
                    if nx >= 0 && ny >= 0 && nx < w as i64 && ny < h as i64 {
                        let q = ny as usize * w + nx as usize;
                        if mask[q] == value && label[q] == usize::MAX {
                            label[q] = next;
                            queue.push_back(q);
                        }
                    }
                }
            }
        }
        next += 1;
    }
    label
}
