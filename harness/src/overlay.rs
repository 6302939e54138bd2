//! The picture of the paper's Fig. 2: the automatic trimap (F yellow, B blue, U red,
//! translucent), the garment contour (green), the approximating polygon (magenta) and the named
//! landmarks, over the input image; the ground truth and fold filmstrip frames drawn the same way.

use font8x8::UnicodeFonts;
use image::{Rgb, RgbImage};
use recognizer::background_model::{Trimap, TrimapLabel};
use recognizer::boundary_refinement::PixelBox;
use recognizer::{Landmark, Recognition};
use tiny_skia::{Color, LineCap, LineJoin, Paint, PathBuilder, Pixmap, Stroke, Transform};

const TRIMAP_ALPHA: f32 = 0.3;

fn trimap_colour(label: TrimapLabel) -> [f32; 3] {
    match label {
        TrimapLabel::Foreground => [1.0, 0.85, 0.0],
        TrimapLabel::Background => [0.15, 0.35, 1.0],
        TrimapLabel::Unknown => [0.9, 0.1, 0.1],
    }
}

/// What Fig. 2 draws of a recognition: the trimap, the contour, the approximating polygon and
/// the landmarks (pixels of the input image).
#[derive(Debug, Clone)]
pub struct RecognitionOverlay {
    pub trimap: Trimap,
    /// The input pixels the trimap covers (the region of interest's box, or all).
    pub trimap_region: PixelBox,
    pub contour_px: Vec<[f64; 2]>,
    pub polygon_px: Vec<[f64; 2]>,
    pub landmarks: Vec<Landmark>,
}

impl RecognitionOverlay {
    pub fn of(recognition: &Recognition) -> Self {
        Self {
            trimap: recognition.mask.trimap.clone(),
            trimap_region: recognition.mask.trimap_region,
            contour_px: recognition.contour.clone(),
            polygon_px: recognition.polygon.clone(),
            landmarks: recognition.landmarks.clone(),
        }
    }
}

/// Draws the overlay of a recognition on its input image.
pub fn draw(image: &RgbImage, recognition: &RecognitionOverlay) -> RgbImage {
    let (w, h) = image.dimensions();
    let trimap = &recognition.trimap;
    let (tw, th) = (trimap.width(), trimap.height());
    let r = recognition.trimap_region;
    let mut pixmap = Pixmap::new(w, h).expect("non-empty image");
    for (i, px) in pixmap.pixels_mut().iter_mut().enumerate() {
        let (x, y) = (i % w as usize, i / w as usize);
        let p = image.get_pixel(x as u32, y as u32);
        // The trimap's cell under the pixel, none outside its region.
        let alpha = if (r.x0..r.x1).contains(&x) && (r.y0..r.y1).contains(&y) {
            TRIMAP_ALPHA
        } else {
            0.0
        };
        let (cx, cy) = (
            (x.saturating_sub(r.x0) * tw / r.width()).min(tw - 1),
            (y.saturating_sub(r.y0) * th / r.height()).min(th - 1),
        );
        let tint = trimap_colour(trimap.labels()[cy * tw + cx]);
        let c: [u8; 3] = std::array::from_fn(|k| {
            ((1.0 - alpha) * f32::from(p[k]) + alpha * 255.0 * tint[k]).round() as u8
        });
        *px = tiny_skia::ColorU8::from_rgba(c[0], c[1], c[2], 255).premultiply();
    }
    stroke_closed(
        &mut pixmap,
        &recognition.contour_px,
        Color::from_rgba8(0, 220, 0, 255),
        1.5,
    );
    stroke_closed(
        &mut pixmap,
        &recognition.polygon_px,
        Color::from_rgba8(255, 0, 255, 255),
        2.5,
    );
    for landmark in &recognition.landmarks {
        ringed_dot(
            &mut pixmap,
            [landmark.x, landmark.y],
            5.0,
            2.0,
            Color::WHITE,
            Color::from_rgba8(255, 0, 255, 255),
        );
    }
    let mut out = rgb_from(&pixmap, w, h);
    for landmark in &recognition.landmarks {
        label(&mut out, landmark.x + 9.0, landmark.y - 8.0, landmark.name);
    }
    out
}

/// Draws a sample's ground truth on its image: the landmark polygon (cyan) and the named
/// landmarks, green when visible and red when hidden.
pub fn ground_truth(image: &RgbImage, landmarks: &[sim::sample::LandmarkTruth]) -> RgbImage {
    let (w, h) = image.dimensions();
    let mut pixmap = pixmap_from(image);
    let polygon: Vec<[f64; 2]> = landmarks.iter().map(|l| [l.x, l.y]).collect();
    stroke_closed(
        &mut pixmap,
        &polygon,
        Color::from_rgba8(0, 220, 255, 255),
        2.0,
    );
    for l in landmarks {
        let colour = if l.visible {
            Color::from_rgba8(0, 200, 0, 255)
        } else {
            Color::from_rgba8(230, 0, 0, 255)
        };
        ringed_dot(&mut pixmap, [l.x, l.y], 5.0, 2.0, Color::WHITE, colour);
    }
    let mut out = rgb_from(&pixmap, w, h);
    for l in landmarks {
        label(&mut out, l.x + 9.0, l.y - 8.0, &l.name);
    }
    out
}

/// Marks points with dots of `colour` ringed in white.
pub fn mark(image: &mut RgbImage, points: &[[f64; 2]], colour: [u8; 3]) {
    let (w, h) = image.dimensions();
    let mut pixmap = pixmap_from(image);
    for p in points {
        ringed_dot(
            &mut pixmap,
            *p,
            3.5,
            1.5,
            Color::WHITE,
            Color::from_rgba8(colour[0], colour[1], colour[2], 255),
        );
    }
    *image = rgb_from(&pixmap, w, h);
}

fn pixmap_from(image: &RgbImage) -> Pixmap {
    let (w, h) = image.dimensions();
    let mut pixmap = Pixmap::new(w, h).expect("non-empty image");
    for (px, p) in pixmap.pixels_mut().iter_mut().zip(image.pixels()) {
        *px = tiny_skia::ColorU8::from_rgba(p[0], p[1], p[2], 255).premultiply();
    }
    pixmap
}

fn rgb_from(pixmap: &Pixmap, w: u32, h: u32) -> RgbImage {
    RgbImage::from_fn(w, h, |x, y| {
        let p = pixmap.pixel(x, y).expect("inside").demultiply();
        Rgb([p.red(), p.green(), p.blue()])
    })
}

/// One filmstrip frame: the fold line (red; none when its ends coincide), the grasp points
/// (yellow) and a caption in glyphs large enough to read at half the size.
pub fn fold_step(
    image: &RgbImage,
    line_px: [[f64; 2]; 2],
    grasps_px: &[[f64; 2]],
    caption: &str,
) -> RgbImage {
    let (w, h) = image.dimensions();
    let mut pixmap = pixmap_from(image);
    if line_px[0] != line_px[1] {
        let mut builder = PathBuilder::new();
        builder.move_to(line_px[0][0] as f32, line_px[0][1] as f32);
        builder.line_to(line_px[1][0] as f32, line_px[1][1] as f32);
        if let Some(path) = builder.finish() {
            let mut paint = Paint::default();
            paint.set_color(Color::from_rgba8(230, 20, 20, 255));
            paint.anti_alias = true;
            let stroke = Stroke {
                width: 8.0,
                dash: tiny_skia::StrokeDash::new(vec![40.0, 24.0], 0.0),
                ..Stroke::default()
            };
            pixmap.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
        }
    }
    for g in grasps_px {
        ringed_dot(
            &mut pixmap,
            *g,
            13.0,
            5.0,
            Color::BLACK,
            Color::from_rgba8(255, 220, 0, 255),
        );
    }
    let mut out = rgb_from(&pixmap, w, h);
    draw_text(&mut out, 16, 16, caption, [255, 255, 255], 4, 2);
    out
}

/// The image below a dark band holding `caption` in white, so the caption never covers the
/// picture.
pub fn with_caption(image: &RgbImage, caption: &str) -> RgbImage {
    const BAND_PX: u32 = 56;
    let (w, h) = image.dimensions();
    let mut out = RgbImage::from_pixel(w, h + BAND_PX, Rgb([25, 25, 25]));
    for (x, y, p) in image.enumerate_pixels() {
        out.put_pixel(x, y + BAND_PX, *p);
    }
    draw_text(&mut out, 16, 16, caption, [255, 255, 255], 3, 0);
    out
}

/// Tiles images (all of the first one's size) into a grid `columns` wide, each shrunk by
/// `shrink` (block average).
pub fn contact_sheet(images: &[RgbImage], columns: u32, shrink: u32) -> Option<RgbImage> {
    let first = images.first()?;
    let (w, h) = (first.width() / shrink, first.height() / shrink);
    let rows = (images.len() as u32).div_ceil(columns);
    let mut sheet = RgbImage::from_pixel(w * columns, h * rows, Rgb([255, 255, 255]));
    for (k, image) in images.iter().enumerate() {
        let (ox, oy) = ((k as u32 % columns) * w, (k as u32 / columns) * h);
        for y in 0..h.min(image.height() / shrink) {
            for x in 0..w.min(image.width() / shrink) {
                let mut sum = [0u32; 3];
                for dy in 0..shrink {
                    for dx in 0..shrink {
                        let p = image.get_pixel(x * shrink + dx, y * shrink + dy);
                        for c in 0..3 {
                            sum[c] += u32::from(p[c]);
                        }
                    }
                }
                let n = shrink * shrink;
                sheet.put_pixel(ox + x, oy + y, Rgb(sum.map(|v| (v / n) as u8)));
            }
        }
    }
    Some(sheet)
}

fn stroke_closed(pixmap: &mut Pixmap, points: &[[f64; 2]], colour: Color, width: f32) {
    let mut builder = PathBuilder::new();
    for (k, p) in points.iter().enumerate() {
        if k == 0 {
            builder.move_to(p[0] as f32, p[1] as f32)
        } else {
            builder.line_to(p[0] as f32, p[1] as f32)
        }
    }
    builder.close();
    if let Some(path) = builder.finish() {
        let mut paint = Paint::default();
        paint.set_color(colour);
        paint.anti_alias = true;
        let stroke = Stroke {
            width,
            line_cap: LineCap::Round,
            line_join: LineJoin::Round,
            ..Stroke::default()
        };
        pixmap.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
    }
}

/// A dot of `radius` px and `colour` at `p`, ringed `ring_px` wide in `ring`.
fn ringed_dot(
    pixmap: &mut Pixmap,
    p: [f64; 2],
    radius: f32,
    ring_px: f32,
    ring: Color,
    colour: Color,
) {
    for (r, c) in [(radius + ring_px, ring), (radius, colour)] {
        if let Some(path) = PathBuilder::from_circle(p[0] as f32, p[1] as f32, r) {
            let mut paint = Paint::default();
            paint.set_color(c);
            paint.anti_alias = true;
            pixmap.fill_path(
                &path,
                &paint,
                tiny_skia::FillRule::Winding,
                Transform::identity(),
                None,
            );
        }
    }
}

/// White text with a dark outline, 8×8 glyphs scaled ×2.
fn label(image: &mut RgbImage, x: f64, y: f64, text: &str) {
    draw_text(image, x as i64, y as i64, text, [255, 255, 255], 2, 1);
}

/// Draws `text` with its top-left at (x, y), 8×8 glyphs scaled by `scale`, with an outline of
/// `outline` pixels in the opposite brightness.
pub fn draw_text(
    image: &mut RgbImage,
    x: i64,
    y: i64,
    text: &str,
    colour: [u8; 3],
    scale: i64,
    outline: i64,
) {
    let (w, h) = (i64::from(image.width()), i64::from(image.height()));
    let bright = colour.iter().map(|&c| u32::from(c)).sum::<u32>() > 3 * 128;
    let halo = if bright {
        [20, 20, 20]
    } else {
        [255, 255, 255]
    };
    let passes: &[([u8; 3], i64)] = if outline > 0 {
        &[(halo, outline), (colour, 0)]
    } else {
        &[(colour, 0)]
    };
    for &(c, reach) in passes {
        for (k, ch) in text.chars().enumerate() {
            let Some(glyph) = font8x8::BASIC_FONTS.get(ch) else {
                continue;
            };
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..8 {
                    if bits >> col & 1 == 0 {
                        continue;
                    }
                    for sy in 0..scale {
                        for sx in 0..scale {
                            let px = x + (k as i64 * 8 + col) * scale + sx;
                            let py = y + row as i64 * scale + sy;
                            for dy in -reach..=reach {
                                for dx in -reach..=reach {
                                    let (qx, qy) = (px + dx, py + dy);
                                    if (0..w).contains(&qx) && (0..h).contains(&qy) {
                                        image.put_pixel(qx as u32, qy as u32, Rgb(c));
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_caption_sits_in_a_band_above_the_unchanged_picture() {
        let image = RgbImage::from_fn(40, 20, |x, y| Rgb([x as u8, y as u8, 7]));
        let out = with_caption(&image, "ab");
        assert_eq!(out.dimensions(), (40, 76));
        for (x, y, p) in image.enumerate_pixels() {
            assert_eq!(out.get_pixel(x, y + 56), p);
        }
        // The band holds white glyph pixels and its dark ground, nothing of the picture.
        let band: Vec<Rgb<u8>> = (0..56)
            .flat_map(|y| (0..40).map(move |x| (x, y)))
            .map(|(x, y)| *out.get_pixel(x, y))
            .collect();
        assert!(band.contains(&Rgb([255, 255, 255])));
        assert!(
            band.iter()
                .all(|p| *p == Rgb([255, 255, 255]) || *p == Rgb([25, 25, 25]))
        );
    }

    #[test]
    fn a_contact_sheet_tiles_block_averages() {
        // 2×2 blocks of 0 and 4 average to 2; two images side by side.
        let a = RgbImage::from_fn(4, 2, |x, _| Rgb([if x % 2 == 0 { 0 } else { 4 }; 3]));
        let b = RgbImage::from_pixel(4, 2, Rgb([100, 100, 100]));
        let sheet = contact_sheet(&[a, b], 2, 2).unwrap();
        assert_eq!(sheet.dimensions(), (4, 1));
        assert_eq!(sheet.get_pixel(0, 0), &Rgb([2, 2, 2]));
        assert_eq!(sheet.get_pixel(3, 0), &Rgb([100, 100, 100]));
        assert!(contact_sheet(&[], 1, 1).is_none());
    }
}
