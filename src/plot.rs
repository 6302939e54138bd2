//! Small PNG charts for the reports: panels with axes, ticks and titles holding histograms, bars
//! with error whiskers, curves and point clouds, drawn with tiny-skia and 8×8 bitmap text.
//!
//! Written here rather than with plotters: plotters' bitmap backend needs a system font (or a
//! font file bundled with the binary) to draw any text, while these charts need a handful of
//! labels that an 8×8 bitmap font draws with no font file at all.

use font8x8::UnicodeFonts;
use image::{Rgb, RgbImage};
use tiny_skia::{Color, FillRule, LineCap, Paint, PathBuilder, Pixmap, Rect, Stroke, Transform};

pub const RED: [u8; 3] = [214, 39, 40];
pub const GREEN: [u8; 3] = [44, 160, 44];
pub const BLUE: [u8; 3] = [31, 119, 180];
pub const ORANGE: [u8; 3] = [255, 127, 14];
pub const GREY: [u8; 3] = [140, 140, 140];
const BLACK: [u8; 3] = [30, 30, 30];

/// Something drawn in a panel, in data coordinates.
#[derive(Debug, Clone)]
pub enum Item {
    /// Bars from `y = 0`: (left edge, right edge, height).
    Bars {
        bars: Vec<(f64, f64, f64)>,
        colour: [u8; 3],
    },
    /// Bars centred on x with a whisker ±error: (x, height, error), `width` in data units.
    ErrorBars {
        bars: Vec<(f64, f64, f64)>,
        width: f64,
        colour: [u8; 3],
    },
    Line {
        points: Vec<[f64; 2]>,
        colour: [u8; 3],
        closed: bool,
    },
    Points {
        points: Vec<[f64; 2]>,
        colour: [u8; 3],
        radius: f32,
    },
    /// Text at a data point.
    Label { at: [f64; 2], text: String },
}

/// One chart.
#[derive(Debug, Clone)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_range: [f64; 2],
    pub y_range: [f64; 2],
    /// Image y grows downwards, as in the camera images (for Fig. 7-like plots).
    pub y_down: bool,
    /// Equal scales on both axes (shapes keep their proportions).
    pub equal_axes: bool,
    pub items: Vec<Item>,
    /// Legend entries (colour, text).
    pub legend: Vec<([u8; 3], String)>,
}

impl Panel {
    pub fn new(title: impl Into<String>, x_range: [f64; 2], y_range: [f64; 2]) -> Self {
        Self {
            title: title.into(),
            x_label: String::new(),
            y_label: String::new(),
            x_range,
            y_range,
            y_down: false,
            equal_axes: false,
            items: Vec::new(),
            legend: Vec::new(),
        }
    }
}

const MARGIN_LEFT: f32 = 64.0;
const MARGIN_RIGHT: f32 = 16.0;
const MARGIN_TOP: f32 = 30.0;
const MARGIN_BOTTOM: f32 = 44.0;

fn colour(c: [u8; 3]) -> Color {
    Color::from_rgba8(c[0], c[1], c[2], 255)
}

fn paint(c: [u8; 3]) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color(colour(c));
    p.anti_alias = true;
    p
}

/// Maps data to pixel coordinates inside one panel's plot area.
struct Frame {
    x0: f32,
    y0: f32,
    w: f32,
    h: f32,
    x_range: [f64; 2],
    y_range: [f64; 2],
    y_down: bool,
}

impl Frame {
    fn px(&self, p: [f64; 2]) -> (f32, f32) {
        let fx = (p[0] - self.x_range[0]) / (self.x_range[1] - self.x_range[0]);
        let fy = (p[1] - self.y_range[0]) / (self.y_range[1] - self.y_range[0]);
        let fy = if self.y_down { fy } else { 1.0 - fy };
        (self.x0 + fx as f32 * self.w, self.y0 + fy as f32 * self.h)
    }
}

/// Draws panels in a grid `columns` wide, each `panel_w`×`panel_h` pixels.
pub fn render(panels: &[Panel], columns: usize, panel_w: u32, panel_h: u32) -> RgbImage {
    let columns = columns.max(1);
    let rows = panels.len().div_ceil(columns).max(1);
    let (w, h) = (panel_w * columns as u32, panel_h * rows as u32);
    let mut pixmap = Pixmap::new(w, h).expect("a non-empty chart");
    pixmap.fill(Color::WHITE);
    let mut texts: Vec<(f32, f32, String, bool)> = Vec::new();
    for (k, panel) in panels.iter().enumerate() {
        let ox = (k % columns) as f32 * panel_w as f32;
        let oy = (k / columns) as f32 * panel_h as f32;
        let mut frame = Frame {
            x0: ox + MARGIN_LEFT,
            y0: oy + MARGIN_TOP,
            w: panel_w as f32 - MARGIN_LEFT - MARGIN_RIGHT,
            h: panel_h as f32 - MARGIN_TOP - MARGIN_BOTTOM,
            x_range: panel.x_range,
            y_range: panel.y_range,
            y_down: panel.y_down,
        };
        if panel.equal_axes {
            // Widen one range so a data unit has the same length on both axes.
            let sx = f64::from(frame.w) / (panel.x_range[1] - panel.x_range[0]);
            let sy = f64::from(frame.h) / (panel.y_range[1] - panel.y_range[0]);
            let s = sx.min(sy);
            let grow = |r: [f64; 2], pixels: f32| {
                let half = f64::from(pixels) / s / 2.0;
                let mid = (r[0] + r[1]) / 2.0;
                [mid - half, mid + half]
            };
            frame.x_range = grow(panel.x_range, frame.w);
            frame.y_range = grow(panel.y_range, frame.h);
        }
        draw_axes(&mut pixmap, &frame, &mut texts);
        texts.push((ox + MARGIN_LEFT, oy + 2.0, panel.title.clone(), true));
        texts.push((
            frame.x0 + frame.w / 2.0 - 4.0 * panel.x_label.len() as f32,
            oy + panel_h as f32 - 14.0,
            panel.x_label.clone(),
            false,
        ));
        texts.push((
            ox + 4.0,
            oy + MARGIN_TOP - 12.0,
            panel.y_label.clone(),
            false,
        ));
        for item in &panel.items {
            draw_item(&mut pixmap, &frame, item, &mut texts);
        }
        for (i, (c, text)) in panel.legend.iter().enumerate() {
            let (lx, ly) = (frame.x0 + frame.w - 150.0, frame.y0 + 8.0 + 14.0 * i as f32);
            if let Some(r) = Rect::from_xywh(lx, ly, 10.0, 8.0) {
                pixmap.fill_rect(r, &paint(*c), Transform::identity(), None);
            }
            texts.push((lx + 14.0, ly, text.clone(), false));
        }
    }
    let mut image = RgbImage::from_fn(w, h, |x, y| {
        let p = pixmap.pixel(x, y).expect("inside").demultiply();
        Rgb([p.red(), p.green(), p.blue()])
    });
    for (x, y, text, big) in texts {
        draw_text(
            &mut image,
            x as i64,
            y as i64,
            &text,
            BLACK,
            if big { 2 } else { 1 },
            0,
        );
    }
    image
}

fn nice_step(span: f64) -> f64 {
    let raw = span / 5.0;
    let magnitude = 10f64.powf(raw.log10().floor());
    let fraction = raw / magnitude;
    magnitude
        * if fraction < 1.5 {
            1.0
        } else if fraction < 3.5 {
            2.0
        } else if fraction < 7.5 {
            5.0
        } else {
            10.0
        }
}

fn tick_text(v: f64, step: f64) -> String {
    if step >= 1.0 {
        format!("{v:.0}")
    } else if step >= 0.1 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    }
}

fn draw_axes(pixmap: &mut Pixmap, f: &Frame, texts: &mut Vec<(f32, f32, String, bool)>) {
    let mut frame_path = PathBuilder::new();
    frame_path.move_to(f.x0, f.y0);
    frame_path.line_to(f.x0, f.y0 + f.h);
    frame_path.line_to(f.x0 + f.w, f.y0 + f.h);
    let stroke = Stroke {
        width: 1.0,
        ..Stroke::default()
    };
    if let Some(p) = frame_path.finish() {
        pixmap.stroke_path(&p, &paint(BLACK), &stroke, Transform::identity(), None);
    }
    for (axis, range) in [(0, f.x_range), (1, f.y_range)] {
        let span = range[1] - range[0];
        if !(span.is_finite() && span > 0.0) {
            continue;
        }
        let step = nice_step(span);
        let mut v = (range[0] / step).ceil() * step;
        while v <= range[1] + 1e-9 * span {
            let mut tick = PathBuilder::new();
            let label = tick_text(v, step);
            if axis == 0 {
                let (x, _) = f.px([v, range[0]]);
                tick.move_to(x, f.y0 + f.h);
                tick.line_to(x, f.y0 + f.h + 4.0);
                texts.push((x - 4.0 * label.len() as f32, f.y0 + f.h + 7.0, label, false));
            } else {
                let (_, y) = f.px([f.x_range[0], v]);
                tick.move_to(f.x0 - 4.0, y);
                tick.line_to(f.x0, y);
                texts.push((f.x0 - 8.0 - 8.0 * label.len() as f32, y - 4.0, label, false));
            }
            if let Some(p) = tick.finish() {
                pixmap.stroke_path(&p, &paint(BLACK), &stroke, Transform::identity(), None);
            }
            v += step;
        }
    }
}

fn draw_item(
    pixmap: &mut Pixmap,
    f: &Frame,
    item: &Item,
    texts: &mut Vec<(f32, f32, String, bool)>,
) {
    let clip = |v: f64, r: [f64; 2]| v.clamp(r[0].min(r[1]), r[0].max(r[1]));
    match item {
        Item::Bars { bars, colour: c } => {
            for &(left, right, height) in bars {
                let (x0, y0) = f.px([clip(left, f.x_range), clip(0.0, f.y_range)]);
                let (x1, y1) = f.px([clip(right, f.x_range), clip(height, f.y_range)]);
                if let Some(r) = Rect::from_ltrb(x0.min(x1), y0.min(y1), x0.max(x1), y0.max(y1)) {
                    pixmap.fill_rect(r, &paint(*c), Transform::identity(), None);
                }
            }
        }
        Item::ErrorBars {
            bars,
            width,
            colour: c,
        } => {
            for &(x, height, error) in bars {
                let (x0, y0) = f.px([x - width / 2.0, clip(0.0, f.y_range)]);
                let (x1, y1) = f.px([x + width / 2.0, clip(height, f.y_range)]);
                if let Some(r) = Rect::from_ltrb(x0.min(x1), y0.min(y1), x0.max(x1), y0.max(y1)) {
                    pixmap.fill_rect(r, &paint(*c), Transform::identity(), None);
                }
                let (xm, top) = f.px([x, clip(height + error, f.y_range)]);
                let (_, bottom) = f.px([x, clip((height - error).max(0.0), f.y_range)]);
                let mut whisker = PathBuilder::new();
                whisker.move_to(xm, top);
                whisker.line_to(xm, bottom);
                whisker.move_to(xm - 3.0, top);
                whisker.line_to(xm + 3.0, top);
                if let Some(p) = whisker.finish() {
                    let stroke = Stroke {
                        width: 1.5,
                        ..Stroke::default()
                    };
                    pixmap.stroke_path(&p, &paint(BLACK), &stroke, Transform::identity(), None);
                }
            }
        }
        Item::Line {
            points,
            colour: c,
            closed,
        } => {
            let mut path = PathBuilder::new();
            for (k, &p) in points.iter().enumerate() {
                let (x, y) = f.px(p);
                if k == 0 {
                    path.move_to(x, y)
                } else {
                    path.line_to(x, y)
                }
            }
            if *closed {
                path.close();
            }
            if let Some(p) = path.finish() {
                let stroke = Stroke {
                    width: 2.0,
                    line_cap: LineCap::Round,
                    ..Stroke::default()
                };
                pixmap.stroke_path(&p, &paint(*c), &stroke, Transform::identity(), None);
            }
        }
        Item::Points {
            points,
            colour: c,
            radius,
        } => {
            for &p in points {
                let (x, y) = f.px(p);
                if let Some(circle) = PathBuilder::from_circle(x, y, *radius) {
                    pixmap.fill_path(
                        &circle,
                        &paint(*c),
                        FillRule::Winding,
                        Transform::identity(),
                        None,
                    );
                }
            }
        }
        Item::Label { at, text } => {
            let (x, y) = f.px(*at);
            texts.push((x + 4.0, y - 4.0, text.clone(), false));
        }
    }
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
    fn bars_fill_their_data_rectangle_and_nothing_else() {
        // One panel of 200×150 px: plot area 120×76 px from (64, 30); a bar over x ∈ [0, 5] of
        // height 5 in ranges [0, 10]² covers the left half and the lower half of the area.
        let mut panel = Panel::new("", [0.0, 10.0], [0.0, 10.0]);
        panel.items.push(Item::Bars {
            bars: vec![(0.0, 5.0, 5.0)],
            colour: RED,
        });
        let image = render(&[panel], 1, 200, 150);
        let red = |x: u32, y: u32| *image.get_pixel(x, y) == Rgb(RED);
        assert!(red(64 + 30, 30 + 57), "inside the bar");
        assert!(!red(64 + 90, 30 + 57), "right of the bar");
        assert!(!red(64 + 30, 30 + 19), "above the bar");
        assert!((nice_step(10.0) - 2.0).abs() < 1e-12 && (nice_step(0.7) - 0.1).abs() < 1e-12);
    }
}
