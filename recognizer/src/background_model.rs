//! The background colour model and the automatic trimap (Stria et al. 2014, Sec. 2.1–2.2, Eq. 3).
//!
//! A K-component [`ColorGmm`] is learned from background pixels; the thresholds are percentiles
//! of the training pixels' own densities: P_F is the 3rd percentile (3 % of training pixels have
//! p < P_F) and P_B the 20th (80 % have p > P_B). Both are kept as log-densities, since a
//! full-covariance density over [0, 1]^3 can exceed 1.
//!
//! Sources of background pixels: the ground-truth background of training images (the paper),
//! an image of the empty table, or, beyond the paper, a border strip of the input image itself
//! (`auto`), which assumes the garment lies inside the view with a margin.
//!
//! Cost: learning O(K·|Z| + |Z| log |Z|) (the percentiles sort the densities); the trimap O(K·W·H).

use serde::{Deserialize, Serialize};

use crate::color_gmm::{ColorGmm, GmmError};
use crate::color_image::{ColorImage, Rgb};
use crate::morphology::erode_square;

/// The level (of 1) from which a channel counts as clipped by the sensor: an 8-bit camera's
/// 255 less the few levels JPEG's ringing takes off it (247 of 255).
pub const SENSOR_CEILING: f32 = 0.97;

/// The share of training pixels below P_F (Eq. 3).
pub const FOREGROUND_FRACTION: f64 = 0.03;
/// The share of training pixels at or below P_B: 80 % lie above it (Eq. 3).
pub const BACKGROUND_FRACTION: f64 = 0.20;

/// Why a background model could not be learned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BackgroundError {
    #[error("background colour model")]
    Gmm(#[from] GmmError),
    #[error(
        "the background model's thresholds are not ordered: ln P_F = {log_p_f} must not exceed ln P_B = {log_p_b}"
    )]
    Thresholds { log_p_f: f64, log_p_b: f64 },
    #[error("the image is {width}×{height} px: too small for a border strip")]
    TooSmall { width: usize, height: usize },
}

/// One trimap label (Eq. 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TrimapLabel {
    /// p(z) < P_F: surely garment, a hard constraint.
    Foreground,
    /// P_F ≤ p(z) ≤ P_B: left to the graph cut.
    Unknown,
    /// p(z) > P_B: surely table, a hard constraint.
    Background,
}

/// A trimap over an image, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Trimap {
    width: usize,
    height: usize,
    labels: Vec<TrimapLabel>,
}

impl Trimap {
    /// `None` unless `labels.len() == width * height`.
    pub fn new(width: usize, height: usize, labels: Vec<TrimapLabel>) -> Option<Self> {
        (labels.len() == width * height).then_some(Self {
            width,
            height,
            labels,
        })
    }

    pub fn width(&self) -> usize {
        self.width
    }

    pub fn height(&self) -> usize {
        self.height
    }

    pub fn labels(&self) -> &[TrimapLabel] {
        &self.labels
    }

    pub fn count(&self, label: TrimapLabel) -> usize {
        self.labels.iter().filter(|l| **l == label).count()
    }

    /// The trimap with each foreground pixel kept hard only where the whole (2r+1)×(2r+1) square
    /// around it is foreground; elsewhere it becomes unknown. Thin runs of table texture that
    /// Eq. 3 calls foreground (seams, rings, a vignetted corner) stop being hard constraints,
    /// while a garment's interior stays one. Background stays as it is: 20 % of table pixels are
    /// not background by construction, so an eroded background would vanish.
    /// Cost: O(W·H) (separable passes).
    pub fn with_eroded_foreground(&self, radius: usize) -> Trimap {
        let (w, h) = (self.width, self.height);
        let mask: Vec<bool> = self
            .labels
            .iter()
            .map(|l| *l == TrimapLabel::Foreground)
            .collect();
        let kept = erode_square(&mask, w, h, radius);
        let labels = self
            .labels
            .iter()
            .zip(mask.iter().zip(&kept))
            .map(|(&l, (&was, &keep))| {
                if was && !keep {
                    TrimapLabel::Unknown
                } else {
                    l
                }
            })
            .collect();
        Trimap {
            width: w,
            height: h,
            labels,
        }
    }
}

/// The learned background model: the GMM and the two thresholds of Eq. 3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "BackgroundFile", into = "BackgroundFile")]
pub struct BackgroundModel {
    gmm: ColorGmm,
    log_p_f: f64,
    log_p_b: f64,
}

impl BackgroundModel {
    /// A model from its parts; the thresholds must be finite with ln P_F ≤ ln P_B.
    pub fn new(gmm: ColorGmm, log_p_f: f64, log_p_b: f64) -> Result<Self, BackgroundError> {
        if !(log_p_f.is_finite() && log_p_b.is_finite() && log_p_f <= log_p_b) {
            return Err(BackgroundError::Thresholds { log_p_f, log_p_b });
        }
        Ok(Self {
            gmm,
            log_p_f,
            log_p_b,
        })
    }

    /// Learns the GMM with `components` components from background pixels and sets the
    /// thresholds from the same pixels' densities (Sec. 2.1, 2.2).
    pub fn learn(samples: &[Rgb], components: usize) -> Result<Self, BackgroundError> {
        let gmm = ColorGmm::fit_binary_tree(samples, components)?;
        let mut log_densities: Vec<f64> = gmm
            .log_densities(samples)
            .into_iter()
            .map(f64::from)
            .collect();
        log_densities.sort_by(f64::total_cmp);
        let log_p_f = percentile(&log_densities, FOREGROUND_FRACTION);
        let log_p_b = percentile(&log_densities, BACKGROUND_FRACTION);
        Self::new(gmm, log_p_f, log_p_b)
    }

    /// Learns from every pixel of an image of the empty table.
    pub fn learn_from_table(
        table: &ColorImage,
        components: usize,
    ) -> Result<Self, BackgroundError> {
        Self::learn(table.pixels(), components)
    }

    /// Learns from a strip along the image border, `strip_fraction` of the shorter side wide
    /// (at least one pixel): the `auto` background.
    pub fn learn_from_border(
        image: &ColorImage,
        strip_fraction: f64,
        components: usize,
    ) -> Result<Self, BackgroundError> {
        Self::learn_from_border_within(image, None, strip_fraction, components)
    }

    /// [`Self::learn_from_border`] of a region (`inside`, row-major; `None`: the whole image):
    /// the strip is the region's pixels within the strip width of the image border or of a
    /// pixel outside the region, i.e. the band just inside the region's edges.
    pub fn learn_from_border_within(
        image: &ColorImage,
        inside: Option<&[bool]>,
        strip_fraction: f64,
        components: usize,
    ) -> Result<Self, BackgroundError> {
        let samples: Vec<Rgb> = border_strip(image, inside, strip_fraction)?
            .into_iter()
            .map(|[x, y]| image.get(x, y))
            .collect();
        Self::learn(&samples, components)
    }

    pub fn gmm(&self) -> &ColorGmm {
        &self.gmm
    }

    pub fn log_p_f(&self) -> f64 {
        self.log_p_f
    }

    pub fn log_p_b(&self) -> f64 {
        self.log_p_b
    }

    /// Eq. 3 for one colour.
    pub fn label(&self, z: Rgb) -> TrimapLabel {
        self.label_of_log_density(self.gmm.log_density(z))
    }

    fn label_of_log_density(&self, l: f64) -> TrimapLabel {
        if l < self.log_p_f {
            TrimapLabel::Foreground
        } else if l > self.log_p_b {
            TrimapLabel::Background
        } else {
            TrimapLabel::Unknown
        }
    }

    /// Eq. 3 for every pixel.
    pub fn trimap(&self, image: &ColorImage) -> Trimap {
        Trimap {
            width: image.width(),
            height: image.height(),
            labels: self
                .gmm
                .log_densities(image.pixels())
                .into_iter()
                .map(|l| self.label_of_log_density(f64::from(l)))
                .collect(),
        }
    }

    /// Eq. 3 for every pixel, with surely garment only where no change of brightness explains
    /// the colour as the table's: a pixel is foreground when its colour times every one of
    /// `gains` has p < P_F ([`Self::unlike_under_every_gain`]), background when its colour
    /// itself has p > P_B, unknown otherwise. For an image whose light may be uneven by up to
    /// the gains: a lit or shaded part of the table is left to the graph cut instead of forced
    /// into the garment. O(K·W·H + K·|F|·|gains|) for the |F| pixels Eq. 3 calls foreground.
    pub fn trimap_under_any_gain(&self, image: &ColorImage, gains: &[f64]) -> Trimap {
        let mut labels = self.trimap(image).labels;
        let surely: Vec<usize> = (0..labels.len())
            .filter(|&i| labels[i] == TrimapLabel::Foreground)
            .collect();
        let colours: Vec<Rgb> = surely.iter().map(|&i| image.pixels()[i]).collect();
        for (&i, unlike) in surely
            .iter()
            .zip(self.unlike_under_every_gain(&colours, gains))
        {
            if !unlike {
                labels[i] = TrimapLabel::Unknown;
            }
        }
        Trimap {
            width: image.width(),
            height: image.height(),
            labels,
        }
    }

    /// Whether each colour times every one of `gains` has p < P_F: no change of brightness
    /// among them makes it a table colour. Each gain tests only the colours no earlier gain
    /// explained. A channel at the sensor's ceiling ([`SENSOR_CEILING`]) was clipped: a lit
    /// pixel's true value there is at least what the image shows, so under a gain g < 1 (the
    /// light taken away) that channel may be anything from g times its value up to the
    /// ceiling, and the colour is explained when some value in that interval makes it a table
    /// colour ([`ColorGmm::max_log_density_over`]). A lamp's spot on a light table clips its
    /// brightest channel first and shifts the hue, which no gain of the unclipped colour
    /// undoes. A colour clipped in every channel is white and says nothing of the light (a
    /// white garment is so too): it is tested as it is. O(K·|colours|·|gains|), and O(K²) more
    /// for each clipped colour and gain.
    pub fn unlike_under_every_gain(&self, colours: &[Rgb], gains: &[f64]) -> Vec<bool> {
        let mut unlike = vec![true; colours.len()];
        let mut left: Vec<usize> = (0..colours.len()).collect();
        for &gain in gains {
            let scaled: Vec<Rgb> = left
                .iter()
                .map(|&k| colours[k].map(|c| (f64::from(c) * gain) as f32))
                .collect();
            let densities = self.gmm.log_densities(&scaled);
            left = left
                .into_iter()
                .zip(densities)
                .zip(&scaled)
                .filter_map(|((k, l), &dimmed)| {
                    let clipped = colours[k].map(|c| c >= SENSOR_CEILING);
                    let explained = f64::from(l) >= self.log_p_f
                        || (gain < 1.0
                            && clipped.contains(&true)
                            && clipped.contains(&false)
                            && self.gmm.max_log_density_over(
                                dimmed,
                                std::array::from_fn(|c| clipped[c].then_some((dimmed[c], 1.0))),
                            ) >= self.log_p_f);
                    unlike[k] = !explained;
                    (!explained).then_some(k)
                })
                .collect();
        }
        unlike
    }
}

/// The value below which `fraction` of the sorted values lie (nearest rank).
pub(crate) fn percentile(sorted: &[f64], fraction: f64) -> f64 {
    let index = ((sorted.len() as f64 * fraction).floor() as usize).min(sorted.len() - 1);
    sorted[index]
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct BackgroundFile {
    gmm: ColorGmm,
    log_p_f: f64,
    log_p_b: f64,
}

impl TryFrom<BackgroundFile> for BackgroundModel {
    type Error = BackgroundError;
    fn try_from(f: BackgroundFile) -> Result<Self, Self::Error> {
        BackgroundModel::new(f.gmm, f.log_p_f, f.log_p_b)
    }
}

impl From<BackgroundModel> for BackgroundFile {
    fn from(m: BackgroundModel) -> Self {
        BackgroundFile {
            gmm: m.gmm,
            log_p_f: m.log_p_f,
            log_p_b: m.log_p_b,
        }
    }
}

/// The pixels (x, y) of the border strip of [`BackgroundModel::learn_from_border_within`], in
/// raster order: the region's pixels within `strip_fraction` of the shorter side (at least one
/// pixel) of the image border or of a pixel outside the region.
pub(crate) fn border_strip(
    image: &ColorImage,
    inside: Option<&[bool]>,
    strip_fraction: f64,
) -> Result<Vec<[usize; 2]>, BackgroundError> {
    let (w, h) = (image.width(), image.height());
    if w < 3 || h < 3 {
        return Err(BackgroundError::TooSmall {
            width: w,
            height: h,
        });
    }
    let strip = ((w.min(h) as f64 * strip_fraction).round() as usize).clamp(1, w.min(h) / 2);
    // Region pixels with a pixel outside the region within `strip` (Chebyshev).
    let near_outside = inside.map(|inside| erode_square(inside, w, h, strip));
    let in_strip = |x: usize, y: usize| match (inside, &near_outside) {
        (Some(inside), Some(kept)) => inside[y * w + x] && !kept[y * w + x],
        _ => false,
    };
    let in_region = |x: usize, y: usize| inside.is_none_or(|inside| inside[y * w + x]);
    Ok((0..h)
        .flat_map(|y| (0..w).map(move |x| [x, y]))
        .filter(|&[x, y]| {
            in_region(x, y)
                && (x < strip || y < strip || x >= w - strip || y >= h - strip || in_strip(x, y))
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

    fn noisy_table(rng: &mut ChaCha8Rng, n: usize) -> Vec<Rgb> {
        (0..n)
            .map(|i| {
                let tone = if i % 3 == 0 {
                    [0.55, 0.35, 0.2]
                } else {
                    [0.7, 0.5, 0.3]
                };
                std::array::from_fn(|c| tone[c] + rng.random_range(-0.05..0.05))
            })
            .collect()
    }

    #[test]
    fn thresholds_split_the_training_pixels_three_and_eighty_percent() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let samples = noisy_table(&mut rng, 20_000);
        let model = BackgroundModel::learn(&samples, 3).unwrap();
        let trimap: Vec<TrimapLabel> = samples.iter().map(|&z| model.label(z)).collect();
        let share = |l| trimap.iter().filter(|t| **t == l).count() as f64 / samples.len() as f64;
        assert!((share(TrimapLabel::Foreground) - 0.03).abs() < 0.002);
        assert!((share(TrimapLabel::Background) - 0.80).abs() < 0.002);
        assert!(model.log_p_f() < model.log_p_b());
    }

    #[test]
    fn a_garment_colour_is_foreground() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let model = BackgroundModel::learn(&noisy_table(&mut rng, 5000), 3).unwrap();
        assert_eq!(model.label([0.1, 0.2, 0.8]), TrimapLabel::Foreground);
        assert_eq!(model.label([0.7, 0.5, 0.3]), TrimapLabel::Background);
    }

    #[test]
    fn erosion_keeps_foreground_only_inside_full_squares() {
        use TrimapLabel::{Background as B, Foreground as F};
        // A 7×5 trimap: a 5×3 block of F in B, and one stray F pixel.
        let mut labels = vec![B; 35];
        for y in 1..4 {
            for x in 1..6 {
                labels[y * 7 + x] = F;
            }
        }
        labels[6] = F;
        let original = Trimap::new(7, 5, labels).unwrap();
        let t = original.with_eroded_foreground(1);
        // Brute force: F survives iff its 3×3 neighbourhood (clipped) is F; B always survives.
        for y in 0..5i64 {
            for x in 0..7i64 {
                let own = original.labels()[(y * 7 + x) as usize];
                let agree = (-1..=1).all(|dy| {
                    (-1..=1).all(|dx| {
                        let (nx, ny) = (x + dx, y + dy);
                        !(0..7).contains(&nx)
                            || !(0..5).contains(&ny)
                            || original.labels()[(ny * 7 + nx) as usize] == own
                    })
                });
                let expected = if agree || own == B {
                    own
                } else {
                    TrimapLabel::Unknown
                };
                assert_eq!(t.labels()[(y * 7 + x) as usize], expected, "({x}, {y})");
            }
        }
        assert_eq!(t.count(F), 3);
    }

    #[test]
    fn border_strip_learns_the_table_not_the_centre() {
        let (w, h) = (40, 30);
        let pixels = (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                if (10..30).contains(&x) && (8..22).contains(&y) {
                    [0.1, 0.1, 0.9]
                } else {
                    [
                        0.6 + 0.01 * (x % 3) as f32,
                        0.4,
                        0.2 + 0.01 * (y % 2) as f32,
                    ]
                }
            })
            .collect();
        let image = ColorImage::new(w, h, pixels).unwrap();
        let model = BackgroundModel::learn_from_border(&image, 0.1, 3).unwrap();
        assert_eq!(model.label([0.1, 0.1, 0.9]), TrimapLabel::Foreground);
        assert_eq!(model.label([0.61, 0.4, 0.2]), TrimapLabel::Background);
        let tiny = ColorImage::new(1, 1, vec![[0.0; 3]]).unwrap();
        assert!(matches!(
            BackgroundModel::learn_from_border(&tiny, 0.1, 3),
            Err(BackgroundError::TooSmall { .. })
        ));
    }

    #[test]
    fn a_lit_table_colour_whose_brightest_channel_clipped_is_explained_by_light() {
        // A light table whose red lies near the ceiling: lit by 1.3 its red clips at 1 and its
        // other channels rise, a colour that no gain of the clipped colour makes the table's.
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let noise = Normal::new(0.0, 0.01).unwrap();
        let table = [0.9f32, 0.7, 0.5];
        let samples: Vec<Rgb> = (0..4000)
            .map(|_| table.map(|c| c + noise.sample(&mut rng) as f32))
            .collect();
        let model = BackgroundModel::learn(&samples, 1).unwrap();
        let lit = table.map(|c| (c * 1.3).min(1.0));
        assert_eq!(lit[0], 1.0);
        let white = [1.0f32; 3];
        let blue = [0.1f32, 0.2, 0.7];
        let gains: Vec<f64> = (-4..=4)
            .filter(|&k| k != 0)
            .map(|k| 1.6f64.powf(f64::from(k) / 4.0))
            .collect();
        // The brute-force truth: the clipped colour under each gain alone is surely garment.
        for &g in &gains {
            let dimmed = lit.map(|c| (f64::from(c) * g) as f32);
            assert_eq!(model.label(dimmed), TrimapLabel::Foreground, "gain {g}");
        }
        assert_eq!(
            model.unlike_under_every_gain(&[lit, white, blue], &gains),
            [false, true, true]
        );
    }

    #[test]
    fn under_any_gain_a_lit_table_colour_is_not_surely_garment() {
        // A table of one colour with noise; by hand: 1.4 × the table is 1.4 / 1.6^(k/4) × the
        // table for the gains 1.6^(−k/4), and k = 3 brings it to 1.4 / 1.42 = 0.99 × the table.
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let noise = Normal::new(0.0, 0.01).unwrap();
        let table = [0.5f32, 0.4, 0.3];
        let samples: Vec<Rgb> = (0..4000)
            .map(|_| table.map(|c| c + noise.sample(&mut rng) as f32))
            .collect();
        let model = BackgroundModel::learn(&samples, 1).unwrap();
        let lit = table.map(|c| c * 1.4);
        let blue = [0.1f32, 0.2, 0.7];
        let image = ColorImage::new(3, 1, vec![table, lit, blue]).unwrap();
        let plain = model.trimap(&image);
        assert_eq!(
            plain.labels(),
            [
                TrimapLabel::Background,
                TrimapLabel::Foreground,
                TrimapLabel::Foreground
            ]
        );
        let gains: Vec<f64> = (-4..=4).map(|k| 1.6f64.powf(f64::from(k) / 4.0)).collect();
        let any = model.trimap_under_any_gain(&image, &gains);
        assert_eq!(any.labels()[0], TrimapLabel::Background);
        assert_ne!(any.labels()[1], TrimapLabel::Foreground);
        assert_eq!(any.labels()[2], TrimapLabel::Foreground);
        // With the one gain 1 it is Eq. 3.
        assert_eq!(model.trimap_under_any_gain(&image, &[1.0]), plain);
    }
}
