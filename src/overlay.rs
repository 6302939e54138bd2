//! The picture of the paper's Fig. 2: the automatic trimap (F yellow, B blue, U red,
//! translucent), the garment contour (green), the approximating polygon (magenta) and the named
//! landmarks, over the input image.

use font8x8::UnicodeFonts;
use image::{Rgb, RgbImage};
use recognizer::Recognition;
use recognizer::background_model::TrimapLabel;
use tiny_skia::{Color, LineCap, LineJoin, Paint, PathBuilder, Pixmap, Stroke, Transform};

const TRIMAP_ALPHA: f32 = 0.3;

fn trimap_colour(label: TrimapLabel) -> [f32; 3] {
    match label {
        TrimapLabel::Foreground => [1.0, 0.85, 0.0],
        TrimapLabel::Background => [0.15, 0.35, 1.0],
        TrimapLabel::Unknown => [0.9, 0.1, 0.1],
    }
}

/// Draws the overlay of a recognition on its input image.
pub fn draw(image: &RgbImage, recognition: &Recognition) -> RgbImage {
    let (w, h) = image.dimensions();
    let trimap = &recognition.mask.trimap;
    let (tw, th) = (trimap.width() as u32, trimap.height() as u32);
    let mut pixmap = Pixmap::new(w, h).expect("non-empty image");
    for (i, px) in pixmap.pixels_mut().iter_mut().enumerate() {
        let (x, y) = (i as u32 % w, i as u32 / w);
        let label = trimap.labels()[((y * th / h) * tw + x * tw / w) as usize];
        let tint = trimap_colour(label);
        let p = image.get_pixel(x, y);
        let c: [u8; 3] = std::array::from_fn(|k| {
            ((1.0 - TRIMAP_ALPHA) * f32::from(p[k]) + TRIMAP_ALPHA * 255.0 * tint[k]).round() as u8
        });
        *px = tiny_skia::ColorU8::from_rgba(c[0], c[1], c[2], 255).premultiply();
    }
    stroke_closed(
        &mut pixmap,
        &recognition.contour,
        Color::from_rgba8(0, 220, 0, 255),
        1.5,
    );
    stroke_closed(
        &mut pixmap,
        &recognition.polygon,
        Color::from_rgba8(255, 0, 255, 255),
        2.5,
    );
    for landmark in &recognition.landmarks {
        dot(&mut pixmap, landmark.x, landmark.y, 7.0, Color::WHITE);
        dot(
            &mut pixmap,
            landmark.x,
            landmark.y,
            5.0,
            Color::from_rgba8(255, 0, 255, 255),
        );
    }
    let mut out = RgbImage::from_fn(w, h, |x, y| {
        let p = pixmap.pixel(x, y).expect("inside").demultiply();
        Rgb([p.red(), p.green(), p.blue()])
    });
    for landmark in &recognition.landmarks {
        label(&mut out, landmark.x + 9.0, landmark.y - 8.0, landmark.name);
    }
    out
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

fn dot(pixmap: &mut Pixmap, x: f64, y: f64, radius: f32, colour: Color) {
    if let Some(path) = PathBuilder::from_circle(x as f32, y as f32, radius) {
        let mut paint = Paint::default();
        paint.set_color(colour);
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

/// White text with a dark outline, 8×8 glyphs scaled ×2.
fn label(image: &mut RgbImage, x: f64, y: f64, text: &str) {
    const SCALE: i64 = 2;
    let (w, h) = (i64::from(image.width()), i64::from(image.height()));
    let mut put = |px: i64, py: i64, c: [u8; 3]| {
        if (0..w).contains(&px) && (0..h).contains(&py) {
            image.put_pixel(px as u32, py as u32, Rgb(c));
        }
    };
    for (colour, reach) in [([20, 20, 20], 1i64), ([255, 255, 255], 0)] {
        for (k, ch) in text.chars().enumerate() {
            let Some(glyph) = font8x8::BASIC_FONTS.get(ch) else {
                continue;
            };
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..8 {
                    if bits >> col & 1 == 1 {
                        for sy in 0..SCALE {
                            for sx in 0..SCALE {
                                let px = x as i64 + (k as i64 * 8 + col) * SCALE + sx;
                                let py = y as i64 + row as i64 * SCALE + sy;
                                for dy in -reach..=reach {
                                    for dx in -reach..=reach {
                                        put(px + dx, py + dy, colour);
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
