//! Fabric detail drawn in the garment's rest coordinates (cm), so it follows the cloth: knit, weave,
//! twill and terry micro-texture (a periodic brightness modulation of the yarn structure),
//! heathered (melange) yarn (light and dark fibre streaks of value noise stretched along the
//! yarn), dashed stitching along the hems (the points at a fixed distance inside the outline), a
//! pocket, a label and buttons placed wholly inside the outline with a margin, and a shirt's
//! front neckline: the inside of the back shaded in its opening, a rib band round it or a polo's
//! collar with its edge's shadow, and a polo's placket.
//!
//! Everything here changes the albedo only, at rest points of the cloth; the mask, which comes
//! from the triangles, never sees it.
//!
//! Cost: O(1) per point for the texture, melange, label, pocket and buttons' test per button;
//! O(neckline vertices) per point for the neckline; O(outline vertices) per point for the
//! stitching (a bounding-box test per edge, the distance to the edges near enough to matter).

use serde::{Deserialize, Serialize};

use crate::table_texture::value_noise;

/// Half the width of a stitch line, cm.
pub const STITCH_HALF_WIDTH_CM: f64 = 0.08;
/// The shortest distance a stitch line keeps from the outline, cm: the renderer's edge pixels
/// take the colour of a garment pixel at most a pixel diagonal away, which must not be stitched.
pub const MIN_STITCH_INSET_CM: f64 = 0.4;

/// The yarn structure of a fabric.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MicroTextureKind {
    /// Chevrons of knitted loops in columns (jersey).
    Knit,
    /// Plain weave: threads over and under in both directions (shirt cotton).
    Weave,
    /// Diagonal ribs (denim).
    Twill,
    /// Random loops (terry towels).
    Loops,
}

/// Periodic brightness modulation of the yarn structure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MicroTexture {
    pub kind: MicroTextureKind,
    pub period_cm: f64,
    /// Relative brightness amplitude.
    pub contrast: f64,
}

/// Heathered yarn: fibres lighter and darker than the dye.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Melange {
    /// How far a fibre moves towards white or black, in [0, 1].
    pub amplitude: f64,
    pub seed: u32,
}

/// Dashed stitching along the outline, `inset_cm` inside it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stitching {
    pub inset_cm: f64,
    /// Length of a stitch plus its gap, cm.
    pub dash_cm: f64,
    pub colour: [f32; 3],
    /// The garment's rest outline.
    pub outline_cm: Vec<[f64; 2]>,
}

/// An axis-aligned rectangle in rest coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RestRect {
    pub min_cm: [f64; 2],
    pub max_cm: [f64; 2],
}

impl RestRect {
    fn contains(&self, p: [f64; 2]) -> bool {
        (0..2).all(|d| p[d] >= self.min_cm[d] && p[d] <= self.max_cm[d])
    }

    /// The distance inwards from the nearest side (negative outside).
    fn depth(&self, p: [f64; 2]) -> f64 {
        (0..2)
            .map(|d| (p[d] - self.min_cm[d]).min(self.max_cm[d] - p[d]))
            .fold(f64::INFINITY, f64::min)
    }

    /// The rectangle fits inside `outline` with `margin_cm` to spare.
    pub fn fits_inside(&self, outline: &[[f64; 2]], margin_cm: f64) -> bool {
        let corners = [
            self.min_cm,
            [self.max_cm[0], self.min_cm[1]],
            self.max_cm,
            [self.min_cm[0], self.max_cm[1]],
        ];
        corners.iter().all(|&c| inside_polygon(outline, c))
            && !outline.iter().any(|&v| self.contains(v))
            && (0..4).all(|k| {
                let (a, b) = (corners[k], corners[(k + 1) % 4]);
                outline_distance(outline, a).distance_cm >= margin_cm
                    && outline_distance(outline, b).distance_cm >= margin_cm
                    && (0..outline.len()).all(|i| {
                        segment_distance(outline[i], outline[(i + 1) % outline.len()], a, b)
                            >= margin_cm
                    })
            })
    }
}

/// A patch pocket: a slightly darker panel with a dark seam round it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pocket {
    pub rect: RestRect,
    /// Brightness factor of the panel.
    pub tone: f64,
}

/// A sewn-in label.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Label {
    pub rect: RestRect,
    pub colour: [f32; 3],
}

/// A row of round buttons.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Buttons {
    pub centres_cm: Vec<[f64; 2]>,
    pub radius_cm: f64,
    pub colour: [f32; 3],
}

/// A shirt's front neckline as the camera sees it from above (`sim/src/photo.rs` draws it from
/// the template's neck).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Neckline {
    /// Where the inside of the back shows: from the front neckline back to the back neck, a
    /// closed polygon.
    pub opening_cm: Vec<[f64; 2]>,
    /// Brightness factor of the inside (the front's edge shades it).
    pub inside_shade: f64,
    /// Width of the rib or binding round the opening, cm, and its brightness factor.
    pub band_cm: f64,
    pub band_tone: f64,
    /// A polo's collar lying flat round the opening: its width, cm (0: none); its outer edge
    /// casts a thin shadow.
    pub collar_cm: f64,
    /// A polo's placket below the opening, a closed polygon (empty: none), seamed round.
    pub placket_cm: Vec<[f64; 2]>,
    /// The placket's buttons.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub placket_buttons: Option<Buttons>,
}

/// Width of a collar edge's shadow and of a placket's seam, cm.
pub const EDGE_LINE_CM: f64 = 0.25;

impl Neckline {
    /// The brightness factor at rest point `p`, or `None` where the neckline draws nothing.
    fn factor(&self, p: [f64; 2]) -> Option<f64> {
        if inside_polygon(&self.opening_cm, p) {
            return Some(self.inside_shade);
        }
        if !self.placket_cm.is_empty() && inside_polygon(&self.placket_cm, p) {
            let edge = outline_distance(&self.placket_cm, p).distance_cm;
            return Some(if edge < EDGE_LINE_CM { 0.55 } else { 1.0 });
        }
        let reach = self.band_cm.max(self.collar_cm);
        let d = outline_distance_within(&self.opening_cm, p, reach)?.distance_cm;
        if self.collar_cm > 0.0 {
            Some(if self.collar_cm - d < EDGE_LINE_CM {
                0.55
            } else {
                1.0
            })
        } else {
            (d < self.band_cm).then_some(self.band_tone)
        }
    }
}

impl Buttons {
    /// The colour at rest point `p` if it lies on a button.
    fn colour_at(&self, p: [f64; 2]) -> Option<[f64; 3]> {
        let r2 = self.radius_cm * self.radius_cm;
        self.centres_cm.iter().find_map(|centre| {
            let (dx, dy) = (p[0] - centre[0], p[1] - centre[1]);
            let d2 = dx * dx + dy * dy;
            (d2 < r2).then(|| {
                // A rim, and four holes.
                let hole = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]
                    .iter()
                    .any(|h: &[f64; 2]| {
                        let (hx, hy) = (
                            dx - 0.3 * self.radius_cm * h[0],
                            dy - 0.3 * self.radius_cm * h[1],
                        );
                        hx * hx + hy * hy < 0.0196 * r2
                    });
                let f = if hole || d2 > 0.64 * r2 { 0.6 } else { 1.0 };
                self.colour.map(|v| f64::from(v) * f)
            })
        })
    }
}

/// All the detail of one garment; each part is absent unless drawn.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct FabricDetail {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub texture: Option<MicroTexture>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub melange: Option<Melange>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stitching: Option<Stitching>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pocket: Option<Pocket>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub label: Option<Label>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub buttons: Option<Buttons>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub neckline: Option<Neckline>,
}

/// Where a point is relative to an outline: its distance, and the distance along the nearest
/// edge from that edge's first vertex to the point's foot on it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutlinePoint {
    pub distance_cm: f64,
    pub along_edge_cm: f64,
}

/// The nearest point of the closed `outline` to `p`.
pub fn outline_distance(outline: &[[f64; 2]], p: [f64; 2]) -> OutlinePoint {
    outline_distance_within(outline, p, f64::INFINITY).expect("an outline with edges")
}

/// The nearest point of the closed `outline` to `p` when it is within `reach_cm`: edges whose
/// bounding box is farther than that are skipped without computing their distance.
pub fn outline_distance_within(
    outline: &[[f64; 2]],
    p: [f64; 2],
    reach_cm: f64,
) -> Option<OutlinePoint> {
    let mut best: Option<(f64, [f64; 2], f64)> = None;
    for i in 0..outline.len() {
        let (a, b) = (outline[i], outline[(i + 1) % outline.len()]);
        if p[0] < a[0].min(b[0]) - reach_cm
            || p[0] > a[0].max(b[0]) + reach_cm
            || p[1] < a[1].min(b[1]) - reach_cm
            || p[1] > a[1].max(b[1]) + reach_cm
        {
            continue;
        }
        let e = [b[0] - a[0], b[1] - a[1]];
        let len2 = e[0] * e[0] + e[1] * e[1];
        let t = if len2 > 0.0 {
            (((p[0] - a[0]) * e[0] + (p[1] - a[1]) * e[1]) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (dx, dy) = (p[0] - a[0] - t * e[0], p[1] - a[1] - t * e[1]);
        let d2 = dx * dx + dy * dy;
        if best.is_none_or(|(b2, _, _)| d2 < b2) {
            best = Some((d2, e, t));
        }
    }
    best.map(|(d2, e, t)| OutlinePoint {
        distance_cm: d2.sqrt(),
        along_edge_cm: t * (e[0] * e[0] + e[1] * e[1]).sqrt(),
    })
    .filter(|o| o.distance_cm <= reach_cm)
}

/// Even-odd point-in-polygon test.
pub fn inside_polygon(polygon: &[[f64; 2]], p: [f64; 2]) -> bool {
    let mut inside = false;
    for i in 0..polygon.len() {
        let (a, b) = (polygon[i], polygon[(i + 1) % polygon.len()]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// The distance between segments ab and cd (zero when they cross).
fn segment_distance(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> f64 {
    let cross = |o: [f64; 2], p: [f64; 2], q: [f64; 2]| {
        (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])
    };
    let (d1, d2) = (cross(a, b, c), cross(a, b, d));
    let (d3, d4) = (cross(c, d, a), cross(c, d, b));
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return 0.0;
    }
    let to = |p: [f64; 2], s: [[f64; 2]; 2]| outline_distance(&s, p).distance_cm;
    to(a, [c, d])
        .min(to(b, [c, d]))
        .min(to(c, [a, b]))
        .min(to(d, [a, b]))
}

fn luma(c: [f32; 3]) -> f64 {
    0.299 * f64::from(c[0]) + 0.587 * f64::from(c[1]) + 0.114 * f64::from(c[2])
}

fn dashed(arc_cm: f64, dash_cm: f64) -> bool {
    (arc_cm / dash_cm).rem_euclid(1.0) < 0.6
}

impl MicroTexture {
    /// The brightness modulation in [−1, 1] at rest point `p`.
    fn modulation(&self, p: [f64; 2]) -> f64 {
        use std::f64::consts::TAU;
        let (u, v) = (p[0] / self.period_cm, p[1] / self.period_cm);
        match self.kind {
            MicroTextureKind::Knit => {
                (TAU * (v / 0.8 + 2.0 * (u.rem_euclid(1.0) - 0.5).abs())).cos()
            }
            MicroTextureKind::Weave => (TAU * u).sin() * (TAU * v).sin(),
            MicroTextureKind::Twill => (TAU * (u + v)).cos(),
            MicroTextureKind::Loops => 2.0 * value_noise(u, v, 0) - 1.0,
        }
    }
}

impl FabricDetail {
    /// Nothing is drawn.
    pub fn is_none(&self) -> bool {
        self.texture.is_none()
            && self.melange.is_none()
            && self.stitching.is_none()
            && self.pocket.is_none()
            && self.label.is_none()
            && self.buttons.is_none()
            && self.neckline.is_none()
    }

    /// The albedo `albedo` of the fabric at rest point `p` (cm) with the detail drawn on it.
    pub fn apply(&self, p: [f64; 2], albedo: [f32; 3]) -> [f32; 3] {
        if self.is_none() {
            return albedo;
        }
        let mut c = albedo.map(f64::from);
        if let Some(t) = &self.texture {
            let f = 1.0 + t.contrast * t.modulation(p);
            c = c.map(|v| v * f);
        }
        if let Some(m) = &self.melange {
            // Fibres: thin along the yarn (X), long across it.
            let n = 2.0 * value_noise(p[0] * 8.0, p[1] * 0.7, m.seed) - 1.0;
            let shift = m.amplitude * n.signum() * n * n;
            c = c.map(|v| {
                if shift > 0.0 {
                    v + shift * (1.0 - v)
                } else {
                    v * (1.0 + shift)
                }
            });
        }
        if let Some(pocket) = &self.pocket
            && pocket.rect.contains(p)
        {
            let depth = pocket.rect.depth(p);
            let seam = depth < 2.0 * STITCH_HALF_WIDTH_CM
                || ((depth - 0.5).abs() < STITCH_HALF_WIDTH_CM && dashed(p[0] + p[1], 0.4));
            let f = if seam { 0.55 } else { pocket.tone };
            c = c.map(|v| v * f);
        }
        if let Some(f) = self.neckline.as_ref().and_then(|n| n.factor(p)) {
            c = c.map(|v| v * f);
        }
        if let Some(s) = &self.stitching
            && let Some(o) =
                outline_distance_within(&s.outline_cm, p, s.inset_cm + STITCH_HALF_WIDTH_CM)
            && (o.distance_cm - s.inset_cm).abs() < STITCH_HALF_WIDTH_CM
            && dashed(o.along_edge_cm, s.dash_cm)
        {
            c = s.colour.map(f64::from);
        }
        if let Some(label) = &self.label
            && label.rect.contains(p)
        {
            // A woven label: its colour with two darker text lines.
            let height = label.rect.max_cm[1] - label.rect.min_cm[1];
            let row = (p[1] - label.rect.min_cm[1]) / height;
            let text = ((row - 0.35).abs() < 0.07 || (row - 0.65).abs() < 0.07)
                && dashed(p[0] - label.rect.min_cm[0], 0.3);
            let f = if text { 0.35 } else { 1.0 };
            c = label.colour.map(|v| f64::from(v) * f);
        }
        let placket_buttons = self
            .neckline
            .as_ref()
            .and_then(|n| n.placket_buttons.as_ref());
        if let Some(colour) = self
            .buttons
            .iter()
            .chain(placket_buttons)
            .find_map(|b| b.colour_at(p))
        {
            c = colour;
        }
        c.map(|v| v.clamp(0.0, 1.0) as f32)
    }
}

/// A thread colour that stands out from `fabric`: dark on light cloth, light on dark.
pub fn contrasting_thread(fabric: [f32; 3]) -> [f32; 3] {
    if luma(fabric) > 0.45 {
        fabric.map(|v| v * 0.45)
    } else {
        fabric.map(|v| v + (1.0 - v) * 0.6)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SQUARE: [[f64; 2]; 4] = [[-10.0, -10.0], [10.0, -10.0], [10.0, 10.0], [-10.0, 10.0]];

    #[test]
    fn distance_and_arc_along_a_square() {
        let o = outline_distance(&SQUARE, [0.0, -9.0]);
        assert!((o.distance_cm - 1.0).abs() < 1e-12);
        assert!((o.along_edge_cm - 10.0).abs() < 1e-12);
        let o = outline_distance(&SQUARE, [9.5, 5.0]);
        assert!((o.distance_cm - 0.5).abs() < 1e-12);
        assert!((o.along_edge_cm - 15.0).abs() < 1e-12);
        assert_eq!(outline_distance_within(&SQUARE, [9.5, 5.0], 0.4), None);
        assert_eq!(outline_distance_within(&SQUARE, [9.5, 5.0], 0.6), Some(o));
        assert!(inside_polygon(&SQUARE, [0.0, 0.0]));
        assert!(!inside_polygon(&SQUARE, [10.5, 0.0]));
    }

    #[test]
    fn a_rectangle_fits_only_with_its_margin() {
        let rect = RestRect {
            min_cm: [-5.0, -5.0],
            max_cm: [8.0, 5.0],
        };
        assert!(rect.fits_inside(&SQUARE, 1.9));
        assert!(!rect.fits_inside(&SQUARE, 2.1));
        // A notch from the top edge into the rectangle, though all its corners are inside.
        let notched = [
            [-10.0, -10.0],
            [10.0, -10.0],
            [10.0, 10.0],
            [1.0, 10.0],
            [1.0, 2.0],
            [-1.0, 2.0],
            [-1.0, 10.0],
            [-10.0, 10.0],
        ];
        let across = RestRect {
            min_cm: [-5.0, -5.0],
            max_cm: [5.0, 5.0],
        };
        assert!(across.fits_inside(&SQUARE, 4.9));
        assert!(!across.fits_inside(&notched, 0.1));
    }

    #[test]
    fn stitches_lie_at_the_inset_and_are_dashed() {
        let detail = FabricDetail {
            stitching: Some(Stitching {
                inset_cm: 0.8,
                dash_cm: 0.5,
                colour: [0.0, 0.0, 1.0],
                outline_cm: SQUARE.to_vec(),
            }),
            ..FabricDetail::default()
        };
        let base = [0.5, 0.5, 0.5];
        let mut stitched = 0;
        for i in 0..200 {
            let x = -9.0 + f64::from(i) * 0.09;
            // On the line 0.8 cm inside the bottom edge: stitches for 60 % of the length.
            if detail.apply([x, -9.2], base) == [0.0, 0.0, 1.0] {
                stitched += 1;
            }
            // Nowhere else.
            assert_eq!(detail.apply([x, -9.5], base), base);
            assert_eq!(detail.apply([x, -8.9], base), base);
        }
        assert!((100..140).contains(&stitched), "{stitched}");
    }

    #[test]
    fn texture_and_melange_modulate_around_the_dye() {
        let base = [0.4, 0.3, 0.2];
        for kind in [
            MicroTextureKind::Knit,
            MicroTextureKind::Weave,
            MicroTextureKind::Twill,
            MicroTextureKind::Loops,
        ] {
            let detail = FabricDetail {
                texture: Some(MicroTexture {
                    kind,
                    period_cm: 0.3,
                    contrast: 0.2,
                }),
                melange: Some(Melange {
                    amplitude: 0.2,
                    seed: 3,
                }),
                ..FabricDetail::default()
            };
            let reds: Vec<f64> = (0..2000)
                .map(|i| {
                    let p = [f64::from(i % 50) * 0.037, f64::from(i / 50) * 0.041];
                    f64::from(detail.apply(p, base)[0])
                })
                .collect();
            let mean = reds.iter().sum::<f64>() / reds.len() as f64;
            let (lo, hi) = reds
                .iter()
                .fold((f64::MAX, f64::MIN), |(l, h), &r| (l.min(r), h.max(r)));
            assert!((mean - 0.4).abs() < 0.04, "{kind:?}: mean {mean}");
            assert!(hi - lo > 0.1, "{kind:?} is flat");
            assert!(lo >= 0.4 * 0.8 * 0.8 - 1e-6 && hi <= 0.4 * 1.2 + 0.2 * 0.6 + 1e-6);
        }
    }

    #[test]
    fn pocket_label_and_buttons_draw_inside_their_shapes_only() {
        let detail = FabricDetail {
            pocket: Some(Pocket {
                rect: RestRect {
                    min_cm: [0.0, 0.0],
                    max_cm: [4.0, 4.0],
                },
                tone: 0.9,
            }),
            label: Some(Label {
                rect: RestRect {
                    min_cm: [-6.0, -6.0],
                    max_cm: [-3.0, -5.0],
                },
                colour: [1.0, 1.0, 1.0],
            }),
            buttons: Some(Buttons {
                centres_cm: vec![[-5.0, 5.0]],
                radius_cm: 0.6,
                colour: [0.0, 1.0, 0.0],
            }),
            ..FabricDetail::default()
        };
        let base = [0.5, 0.5, 0.5];
        assert_eq!(detail.apply([2.0, 2.0], base), [0.45, 0.45, 0.45]);
        assert_eq!(detail.apply([0.05, 2.0], base), [0.275, 0.275, 0.275]);
        assert_eq!(detail.apply([-4.5, -5.9], base), [1.0, 1.0, 1.0]);
        assert_eq!(detail.apply([-5.0, 5.0], base), [0.0, 1.0, 0.0]);
        for p in [[4.1, 2.0], [-2.9, -5.5], [-5.0, 5.65], [8.0, 8.0]] {
            assert_eq!(detail.apply(p, base), base, "{p:?}");
        }
    }
}
