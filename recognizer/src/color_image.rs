//! RGB images as vectors in [0, 1]^3 (the paper's z_n, Sec. 2.1), and area-averaging
//! downsampling (Sec. 4: the input is segmented at 320×256).
//!
//! Area averaging is the box filter whose support is exactly one output pixel: every input pixel
//! contributes with the fraction of its area that falls inside the output pixel, so the mean
//! colour is preserved and sensor noise is averaged down. Cost: O(W·H) for the separable passes.

use image::RgbImage;

/// One pixel's colour, each channel in [0, 1].
pub type Rgb = [f32; 3];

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

    /// The colours of an 8-bit RGB image, divided by 255.
    pub fn from_rgb8(image: &RgbImage) -> Self {
        let pixels = image
            .pixels()
            .map(|p| {
                [
                    f32::from(p[0]) / 255.0,
                    f32::from(p[1]) / 255.0,
                    f32::from(p[2]) / 255.0,
                ]
            })
            .collect();
        Self {
            width: image.width() as usize,
            height: image.height() as usize,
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

    /// The image area-averaged down to `width`×`height` (each at most the current size and at
    /// least 1).
    pub fn area_downsample(&self, width: usize, height: usize) -> ColorImage {
        assert!(width >= 1 && height >= 1 && width <= self.width && height <= self.height);
        if width == self.width && height == self.height {
            return self.clone();
        }
        let columns = box_weights(self.width, width);
        let rows = box_weights(self.height, height);
        // Horizontal pass: height × width.
        let mut horizontal = vec![[0f32; 3]; self.height * width];
        for y in 0..self.height {
            let src = &self.pixels[y * self.width..(y + 1) * self.width];
            for (ox, taps) in columns.iter().enumerate() {
                let mut acc = [0f32; 3];
                for &(sx, w) in taps {
                    for c in 0..3 {
                        acc[c] += w * src[sx][c];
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
        let small = image.area_downsample(2, 2);
        // Top-left block holds 0, 1, 4, 5.
        assert!((small.get(0, 0)[0] - 2.5).abs() < 1e-6);
        assert!((small.get(1, 1)[0] - 12.5).abs() < 1e-6);
        assert!((small.get(1, 0)[2] - 1.0).abs() < 1e-6);
    }

    #[test]
    fn fractional_factor_preserves_the_mean() {
        let pixels: Vec<Rgb> = (0..35).map(|i| [(i * 7 % 11) as f32, 0.5, 0.0]).collect();
        let image = ColorImage::new(7, 5, pixels).unwrap();
        let small = image.area_downsample(3, 2);
        let mean = |im: &ColorImage| {
            im.pixels().iter().map(|p| f64::from(p[0])).sum::<f64>() / im.pixels().len() as f64
        };
        assert!((mean(&image) - mean(&small)).abs() < 1e-5);
        for w in box_weights(7, 3) {
            let total: f32 = w.iter().map(|t| t.1).sum();
            assert!((total - 1.0).abs() < 1e-6);
        }
    }
}
