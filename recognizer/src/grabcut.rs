//! Unsupervised GrabCut (Rother, Kolmogorov and Blake 2004, as modified by Stria et al. 2014,
//! Sec. 2.2): the trimap comes from the background model (Eq. 3) instead of a user; its F and B
//! pixels are hard constraints. Each iteration re-estimates a foreground and a background GMM
//! (three components each, binary tree + ML, Sec. 2.1) from the current labelling, then relabels
//! the unknown pixels by a minimum cut.
//!
//! Energy: data term −ln p(z) under each GMM; smoothness term of Rother et al. over the
//! 8-neighbourhood, γ/dist(m, n) · exp(−β‖z_m − z_n‖²) for neighbours with different labels,
//! with β = (2⟨‖z_m − z_n‖²⟩)⁻¹ averaged over neighbouring pairs and γ = 50.
//! Only unknown pixels are graph nodes: a hard-labelled neighbour turns its smoothness weight into
//! a terminal weight. The n-links are built once and the [`Graph`] is reset each iteration.
//!
//! Cost per iteration: O(K·W·H) for the GMMs and data terms, plus one max-flow over the unknown
//! pixels (near linear in practice, see [`crate::max_flow`]).

use crate::background_model::{Trimap, TrimapLabel};
use crate::color_gmm::{ColorGmm, GmmError, fast_exp};
use crate::color_image::{ColorImage, Rgb};
use crate::max_flow::Graph;
use crate::morphology::erode_square;

/// Rother et al.'s smoothness weight γ.
pub const DEFAULT_GAMMA: f64 = 50.0;

/// GrabCut's knobs, the paper's values by default.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GrabCutParams {
    /// Estimate-and-cut cycles (the paper stops after 3).
    pub iterations: usize,
    /// Components of the foreground and of the background GMM (3).
    pub components: usize,
    /// Smoothness weight γ (50).
    pub gamma: f64,
}

impl Default for GrabCutParams {
    fn default() -> Self {
        Self {
            iterations: 3,
            components: 3,
            gamma: DEFAULT_GAMMA,
        }
    }
}

/// Why GrabCut could not run: the failure mode of an automatic trimap.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SegmentationError {
    #[error(
        "the trimap has no foreground pixel: nothing in the image is unlike the background (an empty table?)"
    )]
    NoForeground,
    #[error("the trimap has no background pixel: the background model does not match this image")]
    NoBackground,
    #[error("colour model")]
    Gmm(#[from] GmmError),
}

/// The 8-neighbourhood offsets that point forward in raster order, with 1/distance.
const FORWARD: [(isize, isize, f64); 4] = [
    (1, 0, 1.0),
    (-1, 1, std::f64::consts::FRAC_1_SQRT_2),
    (0, 1, 1.0),
    (1, 1, std::f64::consts::FRAC_1_SQRT_2),
];

fn squared_distance(a: Rgb, b: Rgb) -> f64 {
    (0..3).map(|c| f64::from(a[c] - b[c]).powi(2)).sum()
}

/// β = (2⟨‖z_m − z_n‖²⟩)⁻¹ over 8-neighbour pairs; with a trimap, only over the pairs whose
/// first pixel (in raster order) is unknown. Zero when there is no contrast at all.
pub fn smoothness_beta(image: &ColorImage, trimap: Option<&Trimap>) -> f64 {
    let (w, h) = (image.width(), image.height());
    let pixels = image.pixels();
    let (mut sum, mut count) = (0.0f64, 0usize);
    for y in 0..h {
        let mut row_sum = 0.0f32;
        for x in 0..w {
            let i = y * w + x;
            if trimap.is_some_and(|t| t.labels()[i] != TrimapLabel::Unknown) {
                continue;
            }
            let z = pixels[i];
            let d2 = |q: usize| {
                let o = pixels[q];
                (z[0] - o[0]).powi(2) + (z[1] - o[1]).powi(2) + (z[2] - o[2]).powi(2)
            };
            if x + 1 < w {
                row_sum += d2(i + 1);
                count += 1;
            }
            if y + 1 < h {
                row_sum += d2(i + w);
                count += 1;
                if x > 0 {
                    row_sum += d2(i + w - 1);
                    count += 1;
                }
                if x + 1 < w {
                    row_sum += d2(i + w + 1);
                    count += 1;
                }
            }
        }
        sum += f64::from(row_sum);
    }
    if sum > 0.0 {
        count as f64 / (2.0 * sum)
    } else {
        0.0
    }
}

/// The cut graph over the unknown pixels of a trimap: topology and smoothness weights.
#[derive(Debug)]
struct CutGraph {
    /// Pixel index of each node.
    pixels: Vec<usize>,
    /// Smoothness weight to hard-foreground (source) and hard-background (sink) neighbours.
    hard_weights: Vec<(f64, f64)>,
    graph: Graph,
}

impl CutGraph {
    fn new(image: &ColorImage, trimap: &Trimap, gamma: f64, beta: f64) -> Self {
        let (w, h) = (image.width() as isize, image.height() as isize);
        let labels = trimap.labels();
        let mut node_of = vec![u32::MAX; labels.len()];
        let pixels: Vec<usize> = (0..labels.len())
            .filter(|&i| labels[i] == TrimapLabel::Unknown)
            .collect();
        for (n, &p) in pixels.iter().enumerate() {
            node_of[p] = n as u32;
        }
        let mut graph = Graph::new(pixels.len(), 4 * pixels.len());
        let mut hard_weights = vec![(0.0, 0.0); pixels.len()];
        for (n, &p) in pixels.iter().enumerate() {
            let (x, y) = ((p as isize) % w, (p as isize) / w);
            for &(dx, dy, inv_dist) in &FORWARD {
                for sign in [1isize, -1] {
                    let (nx, ny) = (x + sign * dx, y + sign * dy);
                    if nx < 0 || ny < 0 || nx >= w || ny >= h {
                        continue;
                    }
                    let q = (ny * w + nx) as usize;
                    // An edge between unknown pixels is added once, from its first pixel.
                    if labels[q] == TrimapLabel::Unknown && sign == -1 {
                        continue;
                    }
                    let contrast =
                        (-beta * squared_distance(image.pixels()[p], image.pixels()[q])) as f32;
                    let weight = gamma * inv_dist * f64::from(fast_exp(contrast.max(-30.0)));
                    match labels[q] {
                        TrimapLabel::Unknown => {
                            graph.add_edge(n, node_of[q] as usize, weight, weight)
                        }
                        TrimapLabel::Foreground => hard_weights[n].0 += weight,
                        TrimapLabel::Background => hard_weights[n].1 += weight,
                    }
                }
            }
        }
        Self {
            pixels,
            hard_weights,
            graph,
        }
    }

    /// One minimum cut; `data(node, pixel)` is (−ln p_B, −ln p_F) of that unknown pixel.
    /// Writes the unknown pixels' labels.
    fn cut(&mut self, data: impl Fn(usize, usize) -> (f64, f64), mask: &mut [bool]) {
        self.graph.reset();
        for (n, &p) in self.pixels.iter().enumerate() {
            // Cutting source → n labels n background: pay −ln p_B(z); n → sink: −ln p_F(z).
            let (cost_background, cost_foreground) = data(n, p);
            let (to_fg, to_bg) = self.hard_weights[n];
            self.graph
                .add_terminal_weights(n, cost_background + to_fg, cost_foreground + to_bg);
        }
        self.graph.max_flow();
        for (n, &p) in self.pixels.iter().enumerate() {
            mask[p] = self.graph.is_source_side(n);
        }
    }
}

/// Runs unsupervised GrabCut from an automatic trimap; the labelling, `true` for the garment,
/// row-major.
pub fn grabcut(
    image: &ColorImage,
    trimap: &Trimap,
    params: &GrabCutParams,
) -> Result<Vec<bool>, SegmentationError> {
    grabcut_within(image, trimap, params, None)
}

/// [`grabcut`] where only the pixels `inside` a region (row-major, `None`: all) are fitted
/// by the colour models; the trimap labels the others background.
pub fn grabcut_within(
    image: &ColorImage,
    trimap: &Trimap,
    params: &GrabCutParams,
    inside: Option<&[bool]>,
) -> Result<Vec<bool>, SegmentationError> {
    let labels = trimap.labels();
    if !labels.contains(&TrimapLabel::Foreground) {
        return Err(SegmentationError::NoForeground);
    }
    if !labels.contains(&TrimapLabel::Background) {
        return Err(SegmentationError::NoBackground);
    }
    let beta = smoothness_beta(image, None);
    let mut graph = CutGraph::new(image, trimap, params.gamma, beta);
    let mut mask: Vec<bool> = labels
        .iter()
        .map(|l| *l == TrimapLabel::Foreground)
        .collect();
    // The unknown pixels' colours, for the data terms of every iteration.
    let colours: Vec<Rgb> = graph.pixels.iter().map(|&p| image.pixels()[p]).collect();
    // The first background model also takes the unknown pixels away from the hard foreground:
    // by Eq. 3, 17 % of the table is unknown, and leaving it out leaves whole planks of a table
    // to neither model. Unknown pixels next to the foreground (the garment's edge) stay out.
    let not_foreground: Vec<bool> = labels
        .iter()
        .map(|l| *l != TrimapLabel::Foreground)
        .collect();
    let far_from_foreground = erode_square(&not_foreground, image.width(), image.height(), 2);
    for iteration in 0..params.iterations.max(1) {
        let counted = |i: usize| {
            inside.is_none_or(|inside| inside[i])
                && (iteration > 0 || labels[i] != TrimapLabel::Unknown || far_from_foreground[i])
        };
        let (foreground, background) = fit_models(image, &mask, counted, params.components)?;
        let (to_background, to_foreground) = (
            background.log_densities(&colours),
            foreground.log_densities(&colours),
        );
        graph.cut(
            |n, _| (-f64::from(to_background[n]), -f64::from(to_foreground[n])),
            &mut mask,
        );
    }
    Ok(mask)
}

/// One cut with given data terms (`data(p)` is (−ln p_B, −ln p_F) of pixel `p`) and β: the
/// full-resolution refinement's step.
pub fn graph_cut(
    image: &ColorImage,
    trimap: &Trimap,
    data: impl Fn(usize) -> (f64, f64),
    gamma: f64,
    beta: f64,
) -> Vec<bool> {
    let mut mask: Vec<bool> = trimap
        .labels()
        .iter()
        .map(|l| *l == TrimapLabel::Foreground)
        .collect();
    CutGraph::new(image, trimap, gamma, beta).cut(|_, p| data(p), &mut mask);
    mask
}

/// Fits the foreground and background GMMs to the counted pixels of each label; a label with
/// more than [`FIT_SAMPLES_BEFORE_THINNING`] of them is fitted to every second one (three
/// Gaussians' statistics do not need every pixel, and the fit is a third of GrabCut's time).
fn fit_models(
    image: &ColorImage,
    mask: &[bool],
    counted: impl Fn(usize) -> bool,
    components: usize,
) -> Result<(ColorGmm, ColorGmm), GmmError> {
    let (mut fg, mut bg) = (Vec::new(), Vec::new());
    for (i, (&z, &m)) in image.pixels().iter().zip(mask).enumerate() {
        if counted(i) {
            if m { fg.push(z) } else { bg.push(z) }
        }
    }
    let thinned = |v: Vec<Rgb>| -> Vec<Rgb> {
        if v.len() > FIT_SAMPLES_BEFORE_THINNING {
            v.into_iter().step_by(2).collect()
        } else {
            v
        }
    };
    Ok((
        ColorGmm::fit_binary_tree(&thinned(fg), components)?,
        ColorGmm::fit_binary_tree(&thinned(bg), components)?,
    ))
}

/// A label's GMM is fitted to every second of its pixels when it has more than this many
/// (three Gaussians' statistics do not need every pixel).
pub const FIT_SAMPLES_BEFORE_THINNING: usize = 8192;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::background_model::BackgroundModel;
    use crate::connected_components::{Components, fill_holes};
    use crate::test_scene::Scene;

    /// The paper's clean-up: the largest component with its holes filled.
    fn garment(mask: &[bool], w: usize, h: usize) -> Vec<bool> {
        let mut m = Components::label(mask, w, h).largest().unwrap();
        fill_holes(&mut m, w, h);
        m
    }

    fn iou(a: &[bool], b: &[bool]) -> f64 {
        let inter = a.iter().zip(b).filter(|(x, y)| **x && **y).count();
        let union = a.iter().zip(b).filter(|(x, y)| **x || **y).count();
        inter as f64 / union as f64
    }

    #[test]
    fn segments_a_noisy_polygon_on_a_textured_two_tone_table() {
        for seed in 0..4 {
            let scene = Scene::random_polygon(seed, 320, 256);
            let table = BackgroundModel::learn_from_table(&scene.empty_table(), 3).unwrap();
            let trimap = table.trimap(&scene.image);
            assert!(trimap.count(TrimapLabel::Unknown) > 0);
            let seg = grabcut(&scene.image, &trimap, &GrabCutParams::default()).unwrap();
            let score = iou(&garment(&seg, 320, 256), &scene.mask);
            assert!(score >= 0.98, "seed {seed}: IoU {score}");
        }
    }

    #[test]
    fn the_cut_improves_on_the_trimap_alone_for_a_table_like_garment() {
        let polygon = Scene::random_polygon(9, 320, 256).polygon;
        let scene = Scene::draw(9, 9, 320, 256, polygon, [0.80, 0.66, 0.50]);
        let table = BackgroundModel::learn_from_table(&scene.empty_table(), 3).unwrap();
        let trimap = table.trimap(&scene.image);
        let trimap_mask: Vec<bool> = trimap
            .labels()
            .iter()
            .map(|l| *l == TrimapLabel::Foreground)
            .collect();
        let seg = grabcut(&scene.image, &trimap, &GrabCutParams::default()).unwrap();
        let cut = iou(&garment(&seg, 320, 256), &scene.mask);
        let threshold_only = iou(&garment(&trimap_mask, 320, 256), &scene.mask);
        assert!(cut > threshold_only, "{cut} vs {threshold_only}");
    }

    #[test]
    fn a_trimap_without_foreground_or_background_is_an_error() {
        let image = ColorImage::new(4, 4, vec![[0.5; 3]; 16]).unwrap();
        let all = |l| Trimap::new(4, 4, vec![l; 16]).unwrap();
        let p = GrabCutParams::default();
        assert_eq!(
            grabcut(&image, &all(TrimapLabel::Background), &p).unwrap_err(),
            SegmentationError::NoForeground
        );
        assert_eq!(
            grabcut(&image, &all(TrimapLabel::Foreground), &p).unwrap_err(),
            SegmentationError::NoBackground
        );
    }

    #[test]
    fn beta_is_half_the_inverse_mean_squared_neighbour_difference() {
        // A vertical two-colour split on a 3×2 image: columns 0 | 1 2.
        let a = [0.0f32; 3];
        let b = [1.0f32, 0.0, 0.0];
        let image = ColorImage::new(3, 2, vec![a, b, b, a, b, b]).unwrap();
        // Pairs: horizontal 4 (2 differ), vertical 3 (0 differ), diagonals 2 + 2 (2 differ):
        // 11 pairs, 4 with ‖Δ‖² = 1 ⇒ β = 11 / 8.
        assert!((smoothness_beta(&image, None) - 11.0 / 8.0).abs() < 1e-12);
    }
}
