//! The photographic look of one image, drawn from a scenario's `[photo]` ranges: the light's
//! bright spot on the table, soft shadows, the fabric's sheen, fabric detail (micro-texture,
//! melange, stitching, pocket, label, buttons, a shirt's front neckline) and the camera's
//! defocus, exposure, white balance and chroma noise.
//!
//! A shirt's front neckline is drawn from the template's neck ([`crate::template::Neck`]) in the
//! neck's frame: s across from corner (−1) to corner (1), t down into the body. The back neck is
//! the outline's; the front is deeper, a crew's or a polo's round t = f·√(1 − s²) or a V's
//! straight t = f·(1 − |s|), at a depth f drawn per kind in neck widths. Between them the inside
//! of the back shows, shaded. A hood's opening is its face opening instead, an ellipse f high
//! just above the seam, where its lining shows. A rib band runs round the opening, or a polo's
//! collar lies flat round it with a placket and its buttons below. A label drawn on a shirt
//! with a neckline sits at the back neck, inside the opening, where garments have it.
//!
//! Every effect is off unless its range is given, draws from its own ChaCha8 stream of the
//! sample's seed (so switching one effect on or off changes no other effect's draw, and none of
//! the sample's other draws), and is recorded in the annotation as drawn.
//!
//! Cost: O(1) per effect, O(tries · outline) to place a pocket, a label or buttons.

use garment::Category;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::camera_effects::{CameraEffects, ChromaNoise};
use crate::fabric::FabricPreset;
use crate::fabric_detail::{
    Buttons, FabricDetail, Label, Melange, MicroTexture, MicroTextureKind, Neckline, Pocket,
    RestRect, Stitching, contrasting_thread, inside_polygon,
};
use crate::geometry::{Bounds, dist};
use crate::shadow_map::SoftShadow;
use crate::template::{GarmentTemplate, Neck, NecklineKind, Range};

/// The ranges each image's look is drawn from; an absent range (or a zero probability) is an
/// effect that is off.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PhotoRanges {
    /// Peak relative brightening of the table at the bright spot.
    pub bright_spot_gain: Option<Range>,
    /// The spot's radius (a Gaussian's σ) over the image width.
    pub bright_spot_radius_fraction: Range,
    /// Share of the light a shadowed point loses.
    pub shadow_strength: Option<Range>,
    /// Penumbra σ, px.
    pub shadow_blur_px: Range,
    /// Specular sheen, times the fabric's own sheen.
    pub sheen: Option<Range>,
    /// Relative brightness amplitude of the knit or weave micro-texture.
    pub texture_contrast: Option<Range>,
    /// How far heathered fibres move towards white or black.
    pub melange: Option<Range>,
    /// Chance that a garment has stitched hems.
    pub stitching_probability: f64,
    /// Distance of the stitching inside the outline, cm.
    pub stitch_inset_cm: Range,
    /// Chance of a pocket (pants and shirts).
    pub pocket_probability: f64,
    /// Chance of a label.
    pub label_probability: f64,
    /// Chance of a row of buttons (shirts).
    pub buttons_probability: f64,
    /// Defocus blur σ, px.
    pub defocus_sigma_px: Option<Range>,
    /// Exposure change, stops (a gain of 2^stops).
    pub exposure_stops: Option<Range>,
    /// Red and blue gains of the white balance (each drawn; green stays 1).
    pub white_balance_gain: Option<Range>,
    /// Chroma noise σ, in [0, 1] units.
    pub chroma_noise_sigma: Option<Range>,
    /// The chroma noise's correlation length, px.
    pub chroma_noise_scale_px: Range,
    /// Brightness factor of the inside of the back seen through a shirt's front neckline;
    /// absent: the front neckline is not drawn.
    pub neckline_shade: Option<Range>,
    /// The front neckline's depth below the neck corners, over the neck's width, per kind.
    pub front_neck_depth_fraction: FrontNeckDepths,
    /// A polo's collar: its width over the neck's width.
    pub collar_width_fraction: Range,
    /// A polo's placket: its length over the neck's width.
    pub placket_length_fraction: Range,
}

/// The front neckline's depth of each [`NecklineKind`], over the neck's width.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FrontNeckDepths {
    pub crew: Range,
    pub v: Range,
    pub polo: Range,
    pub hood: Range,
}

impl Default for FrontNeckDepths {
    fn default() -> Self {
        // An adult tee's 18 cm neck drops 7-10 cm in front, a V 12-20 cm; a polo's opening
        // above its placket and a hoodie's at the hood's seam are shallow.
        Self {
            crew: Range::new(0.4, 0.55),
            v: Range::new(0.65, 1.1),
            polo: Range::new(0.25, 0.35),
            hood: Range::new(0.3, 0.45),
        }
    }
}

impl FrontNeckDepths {
    fn of(&self, kind: NecklineKind) -> Range {
        match kind {
            NecklineKind::Crew => self.crew,
            NecklineKind::V => self.v,
            NecklineKind::Polo => self.polo,
            NecklineKind::Hood => self.hood,
        }
    }

    /// Every range, named as in a scenario file.
    pub fn named(&self) -> [(&'static str, Range); 4] {
        [
            ("photo.front_neck_depth_fraction.crew", self.crew),
            ("photo.front_neck_depth_fraction.v", self.v),
            ("photo.front_neck_depth_fraction.polo", self.polo),
            ("photo.front_neck_depth_fraction.hood", self.hood),
        ]
    }
}

impl Default for PhotoRanges {
    fn default() -> Self {
        Self {
            bright_spot_gain: None,
            bright_spot_radius_fraction: Range::new(0.1, 0.3),
            shadow_strength: None,
            shadow_blur_px: Range::new(1.5, 4.0),
            sheen: None,
            texture_contrast: None,
            melange: None,
            stitching_probability: 0.0,
            stitch_inset_cm: Range::new(0.5, 1.5),
            pocket_probability: 0.0,
            label_probability: 0.0,
            buttons_probability: 0.0,
            defocus_sigma_px: None,
            exposure_stops: None,
            white_balance_gain: None,
            chroma_noise_sigma: None,
            chroma_noise_scale_px: Range::new(2.0, 6.0),
            neckline_shade: None,
            front_neck_depth_fraction: FrontNeckDepths::default(),
            collar_width_fraction: Range::new(0.3, 0.45),
            placket_length_fraction: Range::new(0.65, 0.85),
        }
    }
}

/// A Gaussian hot spot of the light on the table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BrightSpot {
    pub centre_px: [f64; 2],
    /// σ of the spot, px.
    pub radius_px: f64,
    /// Relative brightening at the centre.
    pub gain: f64,
}

impl BrightSpot {
    /// The brightness factor at `pixel`.
    pub fn factor(&self, pixel: [f64; 2]) -> f64 {
        let d2 = (pixel[0] - self.centre_px[0]).powi(2) + (pixel[1] - self.centre_px[1]).powi(2);
        1.0 + self.gain * (-d2 / (2.0 * self.radius_px * self.radius_px)).exp()
    }
}

/// A Blinn–Phong specular term on the cloth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sheen {
    pub strength: f64,
    pub exponent: f64,
}

/// One image's drawn look.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct Photo {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bright_spot: Option<BrightSpot>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shadow: Option<SoftShadow>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sheen: Option<Sheen>,
    #[serde(skip_serializing_if = "FabricDetail::is_none")]
    pub detail: FabricDetail,
    #[serde(skip_serializing_if = "CameraEffects::is_none")]
    pub camera: CameraEffects,
}

/// What the look of a garment depends on.
#[derive(Debug, Clone, Copy)]
pub struct PhotoSubject<'a> {
    pub category: Category,
    pub fabric: FabricPreset,
    /// The fabric's main colour.
    pub colour: [f32; 3],
    /// The garment in rest coordinates.
    pub template: &'a GarmentTemplate,
    pub image_size_px: [u32; 2],
}

/// A smooth fabric shines more, and more tightly.
pub fn fabric_sheen(fabric: FabricPreset) -> Sheen {
    let (strength, exponent) = match fabric {
        FabricPreset::Cotton => (0.5, 24.0),
        FabricPreset::Jersey => (0.3, 10.0),
        FabricPreset::Denim => (0.25, 8.0),
        FabricPreset::Terry => (0.08, 3.0),
    };
    Sheen { strength, exponent }
}

/// The yarn structure and its period, cm.
pub fn fabric_texture(fabric: FabricPreset) -> (MicroTextureKind, f64) {
    match fabric {
        FabricPreset::Jersey => (MicroTextureKind::Knit, 0.3),
        FabricPreset::Cotton => (MicroTextureKind::Weave, 0.2),
        FabricPreset::Denim => (MicroTextureKind::Twill, 0.25),
        FabricPreset::Terry => (MicroTextureKind::Loops, 0.35),
    }
}

/// The ChaCha8 streams of the effects (stream 0 is the sample's own).
#[derive(Debug, Clone, Copy)]
enum Stream {
    BrightSpot = 1,
    Shadow,
    Sheen,
    Texture,
    Melange,
    Stitching,
    Pocket,
    Label,
    Buttons,
    Defocus,
    Exposure,
    WhiteBalance,
    ChromaNoise,
    Neckline,
}

fn stream(seed: u64, which: Stream) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(which as u64);
    rng
}

/// Tries to place a `size_cm` rectangle inside the outline with `margin_cm` to spare.
fn place_rect(
    outline: &[[f64; 2]],
    size_cm: [f64; 2],
    margin_cm: f64,
    rng: &mut impl Rng,
) -> Option<RestRect> {
    const TRIES: usize = 40;
    let Bounds {
        min_cm: lo,
        max_cm: hi,
    } = Bounds::of(outline)?;
    (0..TRIES).find_map(|_| {
        let span = [hi[0] - lo[0] - size_cm[0], hi[1] - lo[1] - size_cm[1]];
        if span[0] <= 0.0 || span[1] <= 0.0 {
            return None;
        }
        let min_cm = [
            lo[0] + rng.random_range(0.0..span[0]),
            lo[1] + rng.random_range(0.0..span[1]),
        ];
        let rect = RestRect {
            min_cm,
            max_cm: [min_cm[0] + size_cm[0], min_cm[1] + size_cm[1]],
        };
        rect.fits_inside(outline, margin_cm).then_some(rect)
    })
}

/// Margin kept between the outline and a pocket, a label or a button, cm.
const PLACEMENT_MARGIN_CM: f64 = 1.0;

/// Points along each of a neckline's curves.
const NECKLINE_POINTS: usize = 17;

/// How far a hood's face opening lies above the neck seam, cm.
const HOOD_OPENING_GAP_CM: f64 = 1.0;

/// The neck's frame: the corners' midpoint, the unit vector from the left corner to the right
/// one, the unit normal into the body (a quarter turn clockwise on the screen, as the outline
/// runs) and the neck's half-width.
struct NeckFrame {
    origin: [f64; 2],
    across: [f64; 2],
    down: [f64; 2],
    half_width_cm: f64,
}

impl NeckFrame {
    fn new(neck: &Neck) -> Self {
        let (l, r) = (neck.left_corner_cm, neck.right_corner_cm);
        let width = dist(l, r);
        let across = [(r[0] - l[0]) / width, (r[1] - l[1]) / width];
        Self {
            origin: [(l[0] + r[0]) / 2.0, (l[1] + r[1]) / 2.0],
            across,
            down: [-across[1], across[0]],
            half_width_cm: width / 2.0,
        }
    }

    /// The point at s half-widths across and `t_cm` down.
    fn point(&self, s: f64, t_cm: f64) -> [f64; 2] {
        let x = s * self.half_width_cm;
        [
            self.origin[0] + x * self.across[0] + t_cm * self.down[0],
            self.origin[1] + x * self.across[1] + t_cm * self.down[1],
        ]
    }

    /// How far `p` lies down from the corners' line, cm.
    fn depth(&self, p: [f64; 2]) -> f64 {
        (p[0] - self.origin[0]) * self.down[0] + (p[1] - self.origin[1]) * self.down[1]
    }
}

/// A label of `size_cm` centred across the back neck just below it, if it lies inside the
/// opening.
fn label_at_back_neck(neckline: &Neckline, neck: Neck, size_cm: [f64; 2]) -> Option<RestRect> {
    let frame = NeckFrame::new(&neck);
    let below = frame.depth(neck.back_centre_cm) + 0.3;
    let centre = frame.point(0.0, below + size_cm[1] / 2.0);
    let rect = RestRect {
        min_cm: [centre[0] - size_cm[0] / 2.0, centre[1] - size_cm[1] / 2.0],
        max_cm: [centre[0] + size_cm[0] / 2.0, centre[1] + size_cm[1] / 2.0],
    };
    let corners = [
        rect.min_cm,
        [rect.max_cm[0], rect.min_cm[1]],
        rect.max_cm,
        [rect.min_cm[0], rect.max_cm[1]],
    ];
    corners
        .iter()
        .all(|&c| inside_polygon(&neckline.opening_cm, c))
        .then_some(rect)
}

impl PhotoRanges {
    /// A shirt's front neckline (module doc) at inside shade range `shade`.
    fn neckline(
        &self,
        outline: &[[f64; 2]],
        neck: &Neck,
        shade: Range,
        colour: [f32; 3],
        rng: &mut ChaCha8Rng,
    ) -> Neckline {
        let frame = NeckFrame::new(neck);
        let width = 2.0 * frame.half_width_cm;
        let back = frame.depth(neck.back_centre_cm);
        // Deeper than the back everywhere across: a V's straight sides need more than twice
        // the back's depth, as the back's parabola falls at most twice as fast near a corner.
        let least = match neck.kind {
            NecklineKind::V => 2.0 * back,
            _ => back,
        } + 0.5;
        let front = (self.front_neck_depth_fraction.of(neck.kind).sample(rng) * width).max(least);
        let across = |k: usize| 2.0 * k as f64 / (NECKLINE_POINTS - 1) as f64 - 1.0;
        let front_depth = |s: f64| match neck.kind {
            NecklineKind::V => front * (1.0 - s.abs()),
            _ => front * (1.0 - s * s).max(0.0).sqrt(),
        };
        let opening_cm = if neck.kind == NecklineKind::Hood {
            // The hood's face opening, its lining seen: an ellipse narrower than the neck, its
            // lower end `HOOD_OPENING_GAP_CM` above the seam, `front` high (less than the hood).
            let hood_cm = outline.iter().map(|&p| -frame.depth(p)).fold(0.0, f64::max);
            let front = front.min(0.8 * (hood_cm - HOOD_OPENING_GAP_CM));
            let centre = -(HOOD_OPENING_GAP_CM + front / 2.0);
            // A multiple of four points, so that the ellipse's ends are among them.
            let points = 2 * (NECKLINE_POINTS - 1);
            (0..points)
                .map(|k| {
                    let phi = std::f64::consts::TAU * k as f64 / points as f64;
                    frame.point(0.6 * phi.cos(), centre + front / 2.0 * phi.sin())
                })
                .collect()
        } else {
            // The front from the left corner to the right one, then back along the outline's
            // back neck (its vertices between the corners).
            let mut opening_cm: Vec<[f64; 2]> = (0..NECKLINE_POINTS)
                .map(|k| frame.point(across(k), front_depth(across(k))))
                .collect();
            let at = |c: [f64; 2]| outline.iter().position(|&p| p == c);
            if let (Some(l), Some(r)) = (at(neck.left_corner_cm), at(neck.right_corner_cm)) {
                opening_cm.extend(outline[l + 1..r].iter().rev());
            }
            opening_cm
        };
        let inside_shade = shade.sample(rng);
        let band_cm = rng.random_range(0.8..1.8);
        let band_tone = rng.random_range(0.9..1.05);
        let (collar_cm, placket_cm, placket_buttons) = if neck.kind == NecklineKind::Polo {
            let collar_cm = self.collar_width_fraction.sample(rng) * width;
            let length = self.placket_length_fraction.sample(rng) * width;
            // A fifth of the neck wide: a tenth of it either side of the middle.
            let side = 0.2;
            let placket_cm = vec![
                frame.point(-side, front),
                frame.point(side, front),
                frame.point(side, front + length),
                frame.point(-side, front + length),
            ];
            let count = rng.random_range(2..=3);
            let radius_cm = rng.random_range(0.45..0.65);
            let centres_cm = (0..count)
                .map(|k| {
                    frame.point(
                        0.0,
                        front + length * (f64::from(k) + 0.6) / (f64::from(count) + 0.4),
                    )
                })
                .collect();
            let buttons = Buttons {
                centres_cm,
                radius_cm,
                colour: contrasting_thread(colour),
            };
            (collar_cm, placket_cm, Some(buttons))
        } else {
            (0.0, Vec::new(), None)
        };
        Neckline {
            opening_cm,
            inside_shade,
            band_cm,
            band_tone,
            collar_cm,
            placket_cm,
            placket_buttons,
        }
    }

    /// Every effect on at a moderate strength, every chance certain: the stress case of the
    /// photo bench and of the effects' tests.
    pub fn every_effect() -> Self {
        PhotoRanges {
            bright_spot_gain: Some(Range::new(0.2, 0.5)),
            shadow_strength: Some(Range::new(0.3, 0.6)),
            sheen: Some(Range::new(0.5, 1.0)),
            texture_contrast: Some(Range::new(0.05, 0.15)),
            melange: Some(Range::new(0.05, 0.2)),
            stitching_probability: 1.0,
            pocket_probability: 1.0,
            label_probability: 1.0,
            buttons_probability: 1.0,
            defocus_sigma_px: Some(Range::new(0.5, 1.5)),
            exposure_stops: Some(Range::new(-0.5, 0.5)),
            white_balance_gain: Some(Range::new(0.8, 1.2)),
            chroma_noise_sigma: Some(Range::new(0.01, 0.03)),
            neckline_shade: Some(Range::new(0.55, 0.85)),
            ..PhotoRanges::default()
        }
    }

    /// Draws the look of the image of sample seed `seed`.
    pub fn sample(&self, seed: u64, subject: PhotoSubject<'_>) -> Photo {
        let draw = |range: Option<Range>, which| range.map(|r| r.sample(&mut stream(seed, which)));
        let chance = |p: f64, which| {
            let mut rng = stream(seed, which);
            (p > 0.0 && rng.random_bool(p.min(1.0))).then_some(rng)
        };
        let outline = &subject.template.outline_cm;
        let [w, h] = subject.image_size_px.map(f64::from);
        let shirt = matches!(
            subject.category,
            Category::ShortSleeved | Category::LongSleeved
        );
        let neckline = self
            .neckline_shade
            .zip(subject.template.neck)
            .map(|(shade, neck)| {
                let mut rng = stream(seed, Stream::Neckline);
                self.neckline(outline, &neck, shade, subject.colour, &mut rng)
            });
        let detail = FabricDetail {
            texture: draw(self.texture_contrast, Stream::Texture).map(|contrast| {
                let (kind, period_cm) = fabric_texture(subject.fabric);
                MicroTexture {
                    kind,
                    period_cm,
                    contrast,
                }
            }),
            melange: self.melange.map(|r| {
                let mut rng = stream(seed, Stream::Melange);
                Melange {
                    amplitude: r.sample(&mut rng),
                    seed: rng.random(),
                }
            }),
            stitching: chance(self.stitching_probability, Stream::Stitching).map(|mut rng| {
                Stitching {
                    inset_cm: self.stitch_inset_cm.sample(&mut rng),
                    dash_cm: rng.random_range(0.25..0.5),
                    colour: contrasting_thread(subject.colour),
                    outline_cm: outline.clone(),
                }
            }),
            pocket: chance(
                if subject.category == Category::Towel {
                    0.0
                } else {
                    self.pocket_probability
                },
                Stream::Pocket,
            )
            .and_then(|mut rng| {
                let size = [rng.random_range(10.0..15.0), rng.random_range(11.0..16.0)];
                let tone = rng.random_range(0.88..0.97);
                place_rect(outline, size, PLACEMENT_MARGIN_CM, &mut rng)
                    .map(|rect| Pocket { rect, tone })
            }),
            label: chance(self.label_probability, Stream::Label).and_then(|mut rng| {
                let size = [rng.random_range(4.0..6.0), rng.random_range(1.5..2.5)];
                let colour = if rng.random_bool(0.5) {
                    [0.95, 0.95, 0.93]
                } else {
                    [0.10, 0.12, 0.25]
                };
                neckline
                    .as_ref()
                    .and_then(|n| label_at_back_neck(n, subject.template.neck?, size))
                    .or_else(|| place_rect(outline, size, PLACEMENT_MARGIN_CM, &mut rng))
                    .map(|rect| Label { rect, colour })
            }),
            buttons: chance(
                if shirt { self.buttons_probability } else { 0.0 },
                Stream::Buttons,
            )
            .and_then(|mut rng| {
                let radius_cm = rng.random_range(0.5..0.8);
                let spacing_cm = rng.random_range(6.0..9.0);
                let colour = if rng.random_bool(0.5) {
                    [0.90, 0.88, 0.82]
                } else {
                    contrasting_thread(subject.colour)
                };
                let bounds = Bounds::of(outline)?;
                let x = 0.5 * (bounds.min_cm[0] + bounds.max_cm[0]);
                let (y0, y1) = (bounds.min_cm[1], bounds.max_cm[1]);
                let side = 2.0 * radius_cm;
                let centres_cm: Vec<[f64; 2]> = (0..)
                    .map(|k| y0 + spacing_cm * (0.5 + f64::from(k)))
                    .take_while(|&y| y < y1)
                    .map(|y| [x, y])
                    .filter(|c| {
                        RestRect {
                            min_cm: [c[0] - radius_cm, c[1] - radius_cm],
                            max_cm: [c[0] - radius_cm + side, c[1] - radius_cm + side],
                        }
                        .fits_inside(outline, PLACEMENT_MARGIN_CM)
                    })
                    .collect();
                (!centres_cm.is_empty()).then_some(Buttons {
                    centres_cm,
                    radius_cm,
                    colour,
                })
            }),
            neckline,
        };
        Photo {
            bright_spot: self.bright_spot_gain.map(|gain| {
                let mut rng = stream(seed, Stream::BrightSpot);
                BrightSpot {
                    gain: gain.sample(&mut rng),
                    centre_px: [rng.random_range(0.0..w), rng.random_range(0.0..h)],
                    radius_px: self.bright_spot_radius_fraction.sample(&mut rng) * w,
                }
            }),
            shadow: self.shadow_strength.map(|strength| {
                let mut rng = stream(seed, Stream::Shadow);
                SoftShadow {
                    strength: strength.sample(&mut rng),
                    blur_px: self.shadow_blur_px.sample(&mut rng),
                }
            }),
            sheen: draw(self.sheen, Stream::Sheen).map(|scale| {
                let own = fabric_sheen(subject.fabric);
                Sheen {
                    strength: scale * own.strength,
                    exponent: own.exponent,
                }
            }),
            detail,
            camera: CameraEffects {
                defocus_sigma_px: draw(self.defocus_sigma_px, Stream::Defocus),
                exposure_stops: draw(self.exposure_stops, Stream::Exposure),
                white_balance: self.white_balance_gain.map(|r| {
                    let mut rng = stream(seed, Stream::WhiteBalance);
                    [r.sample(&mut rng), 1.0, r.sample(&mut rng)]
                }),
                chroma_noise: self.chroma_noise_sigma.map(|r| {
                    let mut rng = stream(seed, Stream::ChromaNoise);
                    ChromaNoise {
                        sigma: r.sample(&mut rng),
                        scale_px: self.chroma_noise_scale_px.sample(&mut rng),
                    }
                }),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fabric_detail::EDGE_LINE_CM;

    fn subject(template: &GarmentTemplate) -> PhotoSubject<'_> {
        PhotoSubject {
            category: template.category,
            fabric: FabricPreset::Cotton,
            colour: [0.2, 0.3, 0.6],
            template,
            image_size_px: [1280, 1024],
        }
    }

    fn shirt() -> GarmentTemplate {
        GarmentTemplate::sample(
            Category::LongSleeved,
            &crate::template::ShapeRanges::default(),
            &mut ChaCha8Rng::seed_from_u64(2),
        )
    }

    #[test]
    fn nothing_is_drawn_by_default() {
        let t = shirt();
        assert!(PhotoRanges::default().sample(9, subject(&t)) == Photo::default());
        assert_eq!(serde_json::to_string(&Photo::default()).unwrap(), "{}");
    }

    #[test]
    fn draws_lie_in_their_ranges_and_place_details_inside() {
        let t = shirt();
        let ranges = PhotoRanges::every_effect();
        for seed in 0..20 {
            let p = ranges.sample(seed, subject(&t));
            let spot = p.bright_spot.unwrap();
            assert!(ranges.bright_spot_gain.unwrap().contains(spot.gain));
            assert!((0.1 * 1280.0..=0.3 * 1280.0).contains(&spot.radius_px));
            assert!(
                ranges
                    .shadow_strength
                    .unwrap()
                    .contains(p.shadow.unwrap().strength)
            );
            let sheen = p.sheen.unwrap();
            assert!(
                (0.25..=0.5).contains(&sheen.strength),
                "cotton's sheen 0.5 × [0.5, 1]"
            );
            let wb = p.camera.white_balance.unwrap();
            assert!(wb[1] == 1.0 && (0.8..=1.2).contains(&wb[0]) && (0.8..=1.2).contains(&wb[2]));
            let stitching = p.detail.stitching.unwrap();
            assert!(ranges.stitch_inset_cm.contains(stitching.inset_cm));
            assert_eq!(stitching.outline_cm, t.outline_cm);
            if let Some(pocket) = p.detail.pocket {
                assert!(pocket.rect.fits_inside(&t.outline_cm, PLACEMENT_MARGIN_CM));
            }
            // The label sits at the back neck, inside the front neckline's opening.
            let opening = &p.detail.neckline.as_ref().unwrap().opening_cm;
            if let Some(label) = p.detail.label {
                let r = label.rect;
                assert!((r.min_cm[0] + r.max_cm[0]).abs() < 1e-9);
                for c in [
                    r.min_cm,
                    r.max_cm,
                    [r.min_cm[0], r.max_cm[1]],
                    [r.max_cm[0], r.min_cm[1]],
                ] {
                    assert!(inside_polygon(opening, c), "{r:?}");
                }
            }
            for c in p.detail.buttons.iter().flat_map(|b| &b.centres_cm) {
                assert!(
                    crate::fabric_detail::outline_distance(&t.outline_cm, *c).distance_cm > 1.5
                );
            }
        }
        // A shirt this size takes a pocket, a label and buttons nearly always.
        let placed = (0..20)
            .filter(|&s| {
                let d = ranges.sample(s, subject(&t)).detail;
                d.pocket.is_some() && d.label.is_some() && d.buttons.is_some()
            })
            .count();
        assert!(placed >= 15, "{placed}");
    }

    #[test]
    fn each_effect_draws_from_its_own_stream() {
        let t = shirt();
        let all = PhotoRanges::every_effect().sample(4, subject(&t));
        let only_wb = PhotoRanges {
            white_balance_gain: PhotoRanges::every_effect().white_balance_gain,
            ..PhotoRanges::default()
        }
        .sample(4, subject(&t));
        assert_eq!(only_wb.camera.white_balance, all.camera.white_balance);
        assert_eq!(only_wb.bright_spot, None);
        assert_ne!(
            PhotoRanges::every_effect()
                .sample(5, subject(&t))
                .camera
                .white_balance,
            all.camera.white_balance
        );
        // A towel gets neither pocket nor buttons.
        let towel = crate::template::towel(40.0, 60.0);
        let d = PhotoRanges::every_effect()
            .sample(4, subject(&towel))
            .detail;
        assert!(d.pocket.is_none() && d.buttons.is_none() && d.label.is_some());
    }

    /// A sampled short-sleeved shirt with the neckline `kind`.
    fn shirt_with(kind: NecklineKind) -> GarmentTemplate {
        let weights = NecklineKind::ALL.map(|k| if k == kind { 1.0 } else { 0.0 });
        let ranges = crate::template::ShapeRanges {
            necklines: crate::template::NecklineKinds {
                crew: weights[0],
                v: weights[1],
                polo: weights[2],
                hood: weights[3],
            },
            ..crate::template::ShapeRanges::default()
        };
        GarmentTemplate::sample(
            Category::ShortSleeved,
            &ranges,
            &mut ChaCha8Rng::seed_from_u64(3),
        )
    }

    #[test]
    fn a_front_neckline_opens_from_the_back_neck_to_its_drawn_depth() {
        let ranges = PhotoRanges::every_effect();
        for kind in NecklineKind::ALL {
            let t = shirt_with(kind);
            let neck = t.neck.unwrap();
            let width = dist(neck.left_corner_cm, neck.right_corner_cm);
            let top = neck.left_corner_cm[1];
            for seed in 0..10 {
                let n = ranges.sample(seed, subject(&t)).detail.neckline.unwrap();
                let on_or_inside = |p: [f64; 2]| {
                    inside_polygon(&t.outline_cm, p)
                        || crate::fabric_detail::outline_distance(&t.outline_cm, p).distance_cm
                            < 1e-9
                };
                assert!(n.opening_cm.iter().all(|&p| on_or_inside(p)), "{kind:?}");
                let depth = |p: [f64; 2]| p[1] - top;
                if kind == NecklineKind::Hood {
                    // The face opening: above the seam from 1 cm up to the drawn height.
                    let lowest = n
                        .opening_cm
                        .iter()
                        .map(|&p| depth(p))
                        .fold(f64::MIN, f64::max);
                    let highest = n.opening_cm.iter().map(|&p| depth(p)).fold(0.0, f64::min);
                    assert!((lowest + HOOD_OPENING_GAP_CM).abs() < 1e-9, "{lowest}");
                    let height = (lowest - highest) / width;
                    assert!(
                        ranges.front_neck_depth_fraction.hood.contains(height),
                        "{height}"
                    );
                } else {
                    // The front's deepest point is the middle one, at the drawn depth.
                    let deepest = n.opening_cm[NECKLINE_POINTS / 2];
                    assert!(deepest[0].abs() < 1e-9);
                    let drawn = depth(deepest) / width;
                    assert!(
                        ranges.front_neck_depth_fraction.of(kind).contains(drawn),
                        "{kind:?}: {drawn}"
                    );
                    // A V's sides are straight: halfway across, half as deep.
                    let quarter = n.opening_cm[NECKLINE_POINTS / 4];
                    let expected = if kind == NecklineKind::V {
                        0.5
                    } else {
                        (1.0f64 - 0.25).sqrt()
                    };
                    assert!((depth(quarter) - expected * depth(deepest)).abs() < 1e-9);
                    // The rest runs back along the outline's back neck, through its middle.
                    let back = &n.opening_cm[NECKLINE_POINTS..];
                    assert!(back.contains(&neck.back_centre_cm));
                    assert!(back.iter().all(|p| t.outline_cm.contains(p)), "{kind:?}");
                }
                // Only a polo has a collar, a placket and its buttons.
                let polo = kind == NecklineKind::Polo;
                assert_eq!(n.collar_cm > 0.0, polo);
                assert_eq!(n.placket_cm.len(), if polo { 4 } else { 0 });
                assert_eq!(n.placket_buttons.is_some(), polo);
                for b in n.placket_buttons.iter().flat_map(|b| &b.centres_cm) {
                    assert!(inside_polygon(&n.placket_cm, *b));
                }
            }
        }
        // Without its shade the neckline is not drawn, and neither towels nor pants have one.
        let t = shirt_with(NecklineKind::V);
        let off = PhotoRanges {
            neckline_shade: None,
            ..ranges
        };
        assert!(off.sample(1, subject(&t)).detail.neckline.is_none());
        let towel = crate::template::towel(40.0, 60.0);
        assert!(ranges.sample(1, subject(&towel)).detail.neckline.is_none());
    }

    #[test]
    fn a_neckline_shades_its_opening_tones_its_band_and_draws_a_collar_edge() {
        let ranges = PhotoRanges::every_effect();
        let t = shirt_with(NecklineKind::Crew);
        let neck = t.neck.unwrap();
        let top = neck.left_corner_cm[1];
        let albedo = [0.5f32, 0.4, 0.3];
        let detail = FabricDetail {
            neckline: ranges.sample(2, subject(&t)).detail.neckline,
            ..FabricDetail::default()
        };
        let n = detail.neckline.clone().unwrap();
        let front = n.opening_cm[NECKLINE_POINTS / 2][1];
        let back = neck.back_centre_cm[1];
        let scaled = |f: f64| albedo.map(|v| (f64::from(v) * f) as f32);
        // Halfway between the back neck and the front: inside the opening.
        assert_eq!(
            detail.apply([0.0, (front + back) / 2.0], albedo),
            scaled(n.inside_shade)
        );
        // Below the front, within the band, and below the band.
        let in_band = [0.0, front + n.band_cm / 2.0];
        assert_eq!(detail.apply(in_band, albedo), scaled(n.band_tone));
        assert_eq!(detail.apply([0.0, front + n.band_cm + 0.1], albedo), albedo);
        assert!(front > top && back > top && front > back);
        // A polo: its collar's outer edge shadowed, the collar itself untoned.
        let polo = shirt_with(NecklineKind::Polo);
        let detail = FabricDetail {
            neckline: ranges.sample(2, subject(&polo)).detail.neckline,
            ..FabricDetail::default()
        };
        let n = detail.neckline.clone().unwrap();
        // Beside the opening, off the placket: a quarter across, down from the front curve.
        let edge = n.opening_cm[NECKLINE_POINTS / 4];
        let below = |d: f64| [edge[0], edge[1] + d];
        let distance = |p| crate::fabric_detail::outline_distance(&n.opening_cm, p).distance_cm;
        let mut d = 0.05;
        while distance(below(d)) < n.collar_cm - EDGE_LINE_CM / 2.0 {
            d += 0.01;
        }
        assert_eq!(detail.apply(below(d), albedo), scaled(0.55));
        assert_eq!(detail.apply(below(d / 2.0), albedo), albedo);
    }
}
