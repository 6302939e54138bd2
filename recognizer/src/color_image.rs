//! RGB images as vectors in [0, 1]^3 (the paper's z_n, Sec. 2.1), and area-averaging
//! downsampling (Sec. 4: the input is segmented at 320×256).
//!
//! Area averaging is the box filter whose support is exactly one output pixel: every input pixel
//! contributes with the fraction of its area that falls inside the output pixel, so the mean
//! colour is preserved and sensor noise is averaged down. Cost: O(W·H) for the separable passes.

use image::RgbImage;

/// One pixel's colour, each channel in [0, 1].
pub type Rgb = [f32; 3];

const INV_255: f32 = 1.0 / 255.0;

/// Anything that yields colours in [0, 1]^3 by pixel: a [`ColorImage`], or an 8-bit
/// [`RgbImage`] read in place (no full-resolution copy is made of the input).
pub trait RgbSource {
    fn width(&self) -> usize;
    fn height(&self) -> usize;
    fn rgb(&self, x: usize, y: usize) -> Rgb;

    /// Row `y` from column `x0` into `out` (as many pixels as it holds).
    fn read_row(&self, x0: usize, y: usize, out: &mut [Rgb]) {
        for (k, o) in out.iter_mut().enumerate() {
            *o = self.rgb(x0 + k, y);
        }
    }

    /// Adds the sums of row `y`'s consecutive runs of `kx` pixels from column `x0` to `acc`
    /// (one per run).
    fn add_block_sums(&self, x0: usize, y: usize, kx: usize, acc: &mut [Rgb]) {
        for (o, x) in acc.iter_mut().zip((x0..).step_by(kx)) {
            for k in 0..kx {
                let z = self.rgb(x + k, y);
                for c in 0..3 {
                    o[c] += z[c];
                }
            }
        }
    }
}

impl RgbSource for RgbImage {
    fn width(&self) -> usize {
        RgbImage::width(self) as usize
    }

    fn height(&self) -> usize {
        RgbImage::height(self) as usize
    }

    #[inline]
    fn rgb(&self, x: usize, y: usize) -> Rgb {
        let p = self.get_pixel(x as u32, y as u32);
        [
            f32::from(p[0]) * INV_255,
            f32::from(p[1]) * INV_255,
            f32::from(p[2]) * INV_255,
        ]
    }

    /// Sums whole bytes first: one conversion per block instead of one per pixel.
    fn add_block_sums(&self, x0: usize, y: usize, kx: usize, acc: &mut [Rgb]) {
        let w = RgbImage::width(self) as usize;
        let start = 3 * (y * w + x0);
        let row = &self.as_raw()[start..start + 3 * kx * acc.len()];
        for (o, block) in acc.iter_mut().zip(row.chunks_exact(3 * kx)) {
            let mut sum = [0u32; 3];
            for p in block.chunks_exact(3) {
                for c in 0..3 {
                    sum[c] += u32::from(p[c]);
                }
            }
            for c in 0..3 {
                o[c] += sum[c] as f32 * INV_255;
            }
        }
    }

    fn read_row(&self, x0: usize, y: usize, out: &mut [Rgb]) {
        let w = RgbImage::width(self) as usize;
        let start = 3 * (y * w + x0);
        let bytes = &self.as_raw()[start..start + 3 * out.len()];
        for (o, p) in out.iter_mut().zip(bytes.chunks_exact(3)) {
            *o = [
                f32::from(p[0]) * INV_255,
                f32::from(p[1]) * INV_255,
                f32::from(p[2]) * INV_255,
            ];
        }
    }
}

impl RgbSource for ColorImage {
    fn width(&self) -> usize {
        self.width
    }

    fn height(&self) -> usize {
        self.height
    }

    #[inline]
    fn rgb(&self, x: usize, y: usize) -> Rgb {
        self.get(x, y)
    }
}

/// A rectangle of another source, read in place: pixel (x, y) is the source's
/// (x0 + x, y0 + y). Every read is the source's own, so a crop's colours and block sums are
/// exactly those of a copied crop.
#[derive(Debug, Clone, Copy)]
pub struct Crop<'a, S> {
    source: &'a S,
    x0: usize,
    y0: usize,
    width: usize,
    height: usize,
}

impl<'a, S: RgbSource> Crop<'a, S> {
    /// `None` unless the rectangle is non-empty and inside the source.
    pub fn new(source: &'a S, x0: usize, y0: usize, width: usize, height: usize) -> Option<Self> {
        (width > 0 && height > 0 && x0 + width <= source.width() && y0 + height <= source.height())
            .then_some(Self {
                source,
                x0,
                y0,
                width,
                height,
            })
    }
}

impl<S: RgbSource> RgbSource for Crop<'_, S> {
    fn width(&self) -> usize {
        self.width
    }

    fn height(&self) -> usize {
        self.height
    }

    fn rgb(&self, x: usize, y: usize) -> Rgb {
        self.source.rgb(self.x0 + x, self.y0 + y)
    }

    fn read_row(&self, x0: usize, y: usize, out: &mut [Rgb]) {
        self.source.read_row(self.x0 + x0, self.y0 + y, out);
    }

    fn add_block_sums(&self, x0: usize, y: usize, kx: usize, acc: &mut [Rgb]) {
        self.source
            .add_block_sums(self.x0 + x0, self.y0 + y, kx, acc);
    }
}

/// The image area-averaged down to `width`×`height` (each at most the source's size and at
/// least 1).
pub fn area_downsample(source: &impl RgbSource, width: usize, height: usize) -> ColorImage {
    let (src_w, src_h) = (source.width(), source.height());
    assert!(width >= 1 && height >= 1 && width <= src_w && height <= src_h);
    if src_w % width == 0 && src_h % height == 0 {
        return block_mean(source, src_w / width, src_h / height);
    }
    let columns = box_weights(src_w, width);
    let rows = box_weights(src_h, height);
    // Horizontal pass: src_h × width.
    let mut horizontal = vec![[0f32; 3]; src_h * width];
    let mut row = vec![[0f32; 3]; src_w];
    for y in 0..src_h {
        source.read_row(0, y, &mut row);
        for (ox, taps) in columns.iter().enumerate() {
            let mut acc = [0f32; 3];
            for &(sx, w) in taps {
                let z = row[sx];
                for c in 0..3 {
                    acc[c] += w * z[c];
                }
            }
            horizontal[y * width + ox] = acc;
        }
    }
    let mut pixels = vec![[0f32; 3]; width * height];
    for (oy, taps) in rows.iter().enumerate() {
        let out = &mut pixels[oy * width..(oy + 1) * width];
        for &(sy, w) in taps {
            let src = &horizontal[sy * width..(sy + 1) * width];
            for (o, s) in out.iter_mut().zip(src) {
                for c in 0..3 {
                    o[c] += w * s[c];
                }
            }
        }
    }
    ColorImage {
        width,
        height,
        pixels,
    }
}

/// A colour image in [0, 1]^3, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct ColorImage {
    width: usize,
    height: usize,
    pixels: Vec<Rgb>,
}

impl ColorImage {
    /// `None` unless `pixels.len() == width * height`.
    pub fn new(width: usize, height: usize, pixels: Vec<Rgb>) -> Option<Self> {
        (pixels.len() == width * height).then_some(Self {
            width,
            height,
            pixels,
        })
    }

    /// The colours of `width`×`height` pixels of a source, from its pixel (`x0`, `y0`).
    pub fn from_region(
        source: &impl RgbSource,
        x0: usize,
        y0: usize,
        width: usize,
        height: usize,
    ) -> Self {
        let mut pixels = vec![[0f32; 3]; width * height];
        for (k, row) in pixels.chunks_exact_mut(width.max(1)).enumerate() {
            source.read_row(x0, y0 + k, row);
        }
        Self {
            width,
            height,
            pixels,
        }
    }

    pub fn width(&self) -> usize {
        self.width
    }

    pub fn height(&self) -> usize {
        self.height
    }

    pub fn pixels(&self) -> &[Rgb] {
        &self.pixels
    }

    pub fn get(&self, x: usize, y: usize) -> Rgb {
        self.pixels[y * self.width + x]
    }
}

/// Area averaging by whole blocks of `kx`×`ky` pixels (the 1280×1024 → 320×256 case).
fn block_mean(source: &impl RgbSource, kx: usize, ky: usize) -> ColorImage {
    let (width, height) = (source.width() / kx, source.height() / ky);
    let mut pixels = vec![[0f32; 3]; width * height];
    let scale = 1.0 / (kx * ky) as f32;
    for y in 0..height * ky {
        source.add_block_sums(
            0,
            y,
            kx,
            &mut pixels[(y / ky) * width..(y / ky + 1) * width],
        );
    }
    for p in &mut pixels {
        for c in p.iter_mut() {
            *c *= scale;
        }
    }
    ColorImage {
        width,
        height,
        pixels,
    }
}

/// For each of `to` output samples, the input samples it covers and their normalised weights.
fn box_weights(from: usize, to: usize) -> Vec<Vec<(usize, f32)>> {
    let ratio = from as f64 / to as f64;
    (0..to)
        .map(|o| {
            let start = o as f64 * ratio;
            let end = (o + 1) as f64 * ratio;
            let first = start.floor() as usize;
            let last = (end.ceil() as usize).min(from);
            (first..last)
                .filter_map(|i| {
                    let overlap = (end.min(i as f64 + 1.0) - start.max(i as f64)).max(0.0);
                    (overlap > 1e-12).then_some((i, (overlap / ratio) as f32))
                })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integer_factor_is_the_block_mean() {
        let pixels: Vec<Rgb> = (0..16).map(|i| [i as f32, 0.0, 1.0]).collect();
        let image = ColorImage::new(4, 4, pixels).unwrap();
        let small = area_downsample(&image, 2, 2);
        // Top-left block holds 0, 1, 4, 5.
        assert!((small.get(0, 0)[0] - 2.5).abs() < 1e-6);
        assert!((small.get(1, 1)[0] - 12.5).abs() < 1e-6);
        assert!((small.get(1, 0)[2] - 1.0).abs() < 1e-6);
    }

    #[test]
    fn an_8_bit_image_downsamples_as_its_colour_image() {
        let rgb = RgbImage::from_fn(12, 8, |x, y| {
            image::Rgb([(x * 21) as u8, (y * 30) as u8, ((x * y) % 256) as u8])
        });
        let colour = ColorImage::from_region(&rgb, 0, 0, 12, 8);
        for (w, h) in [(3, 2), (6, 4), (5, 3)] {
            let (a, b) = (area_downsample(&rgb, w, h), area_downsample(&colour, w, h));
            for (p, q) in a.pixels().iter().zip(b.pixels()) {
                for c in 0..3 {
                    assert!((p[c] - q[c]).abs() < 1e-5, "{w}×{h}: {p:?} vs {q:?}");
                }
            }
        }
    }

    #[test]
    fn fractional_factor_preserves_the_mean() {
        let pixels: Vec<Rgb> = (0..35).map(|i| [(i * 7 % 11) as f32, 0.5, 0.0]).collect();
        let image = ColorImage::new(7, 5, pixels).unwrap();
        let small = area_downsample(&image, 3, 2);
        let mean = |im: &ColorImage| {
            im.pixels().iter().map(|p| f64::from(p[0])).sum::<f64>() / im.pixels().len() as f64
        };
        assert!((mean(&image) - mean(&small)).abs() < 1e-5);
        for w in box_weights(7, 3) {
            let total: f32 = w.iter().map(|t| t.1).sum();
            assert!((total - 1.0).abs() < 1e-6);
        }
    }

    #[test]
    fn a_crop_reads_exactly_what_a_copied_crop_holds() {
        let image = RgbImage::from_fn(37, 29, |x, y| {
            image::Rgb([(x * 7 + y) as u8, (x * y) as u8, (200 - x - y) as u8])
        });
        let copied = image::imageops::crop_imm(&image, 5, 3, 24, 20).to_image();
        let crop = Crop::new(&image, 5, 3, 24, 20).unwrap();
        // Integer factors (block sums) and fractional ones (rows).
        for (w, h) in [(12, 10), (6, 5), (7, 9), (24, 20)] {
            assert_eq!(
                area_downsample(&crop, w, h).pixels(),
                area_downsample(&copied, w, h).pixels(),
                "{w}×{h}"
            );
        }
        assert_eq!(crop.rgb(23, 19), copied.rgb(23, 19));
        assert!(Crop::new(&image, 5, 3, 33, 20).is_none());
        assert!(Crop::new(&image, 5, 3, 0, 20).is_none());
    }
}
