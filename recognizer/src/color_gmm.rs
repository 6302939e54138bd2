//! Gaussian mixture models of RGB colour (Stria et al. 2014, Eq. 1–2), fitted by the binary-tree
//! palette algorithm of Orchard and Bouman (1991) followed by maximum-likelihood estimates.
//!
//! Binary tree: all samples start in one cluster; K − 1 times, the cluster whose covariance has
//! the largest eigenvalue (the paper's "greatest variance", i.e. the variance along the principal
//! direction; not that eigenvalue times the cluster size) is split by the plane through its mean
//! normal to its principal eigenvector. A cluster with fewer than two samples or with no spread is
//! never split, so a flat colour gives fewer than K components instead of degenerate ones.
//! Each cluster C_k then gives π_k = |C_k|/|Z|, μ_k and Σ_k (Eq. 2); Σ_k is regularised by
//! [`COVARIANCE_FLOOR`]·I so that flat and quantised colours have finite densities.
//!
//! Cost: fitting is O(K·|Z|) (one pass per split plus one for the first statistics, 3×3
//! eigen-decompositions aside); one log-density is O(K), with inverses and log-determinants
//! precomputed.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use serde::{Deserialize, Serialize};

use crate::color_image::Rgb;

/// Added to every covariance diagonal: a standard deviation of 0.01 (2.55 grey levels), which is
/// about the quantisation and noise floor of an 8-bit camera.
pub const COVARIANCE_FLOOR: f64 = 1.0e-4;

const LN_2PI: f64 = 1.837_877_066_409_345_5;

/// The most components a mixture may have (the log-density sums them on the stack).
pub const MAX_COMPONENTS: usize = 8;

/// Why a mixture could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GmmError {
    #[error("cannot fit a colour model to no samples")]
    NoSamples,
    #[error("a colour model needs 1 to {MAX_COMPONENTS} components, got {0}")]
    ComponentCount(usize),
    #[error("colour model component {index} is invalid: {reason}")]
    InvalidComponent { index: usize, reason: &'static str },
}

/// One component of a mixture, with its inverse covariance and normaliser precomputed.
#[derive(Debug, Clone, PartialEq)]
pub struct Gaussian {
    weight: f64,
    mean: Vector3<f64>,
    covariance: Matrix3<f64>,
    inverse: Matrix3<f64>,
    /// ln π_k − ½ (3 ln 2π + ln |Σ_k|).
    log_normaliser: f64,
    /// Single-precision copies for the per-pixel hot path: mean, the upper triangle of Σ⁻¹
    /// (xx, xy, xz, yy, yz, zz) with the off-diagonal doubled, and the normaliser.
    fast: [f32; 10],
}

impl Gaussian {
    /// `None` unless the weight is positive and the covariance symmetric positive definite.
    pub fn new(weight: f64, mean: Vector3<f64>, covariance: Matrix3<f64>) -> Option<Self> {
        if !(weight > 0.0 && weight.is_finite() && mean.iter().all(|v| v.is_finite())) {
            return None;
        }
        if (covariance - covariance.transpose()).abs().max() > 1e-9 {
            return None;
        }
        let cholesky = covariance.cholesky()?;
        let log_det = 2.0 * cholesky.l().diagonal().iter().map(|d| d.ln()).sum::<f64>();
        let inverse = cholesky.inverse();
        let log_normaliser = weight.ln() - 0.5 * (3.0 * LN_2PI + log_det);
        let i = &inverse;
        let fast = [
            mean.x,
            mean.y,
            mean.z,
            i[(0, 0)],
            2.0 * i[(0, 1)],
            2.0 * i[(0, 2)],
            i[(1, 1)],
            2.0 * i[(1, 2)],
            i[(2, 2)],
            log_normaliser,
        ]
        .map(|v| v as f32);
        Some(Self {
            weight,
            mean,
            covariance,
            inverse,
            log_normaliser,
            fast,
        })
    }

    pub fn weight(&self) -> f64 {
        self.weight
    }

    pub fn mean(&self) -> &Vector3<f64> {
        &self.mean
    }

    pub fn covariance(&self) -> &Matrix3<f64> {
        &self.covariance
    }

    /// ln(π_k N(z; μ_k, Σ_k)), in single precision.
    #[inline]
    fn weighted_log_density(&self, z: Rgb) -> f32 {
        let f = &self.fast;
        let (x, y, w) = (z[0] - f[0], z[1] - f[1], z[2] - f[2]);
        let quadratic =
            x * (f[3] * x + f[4] * y + f[5] * w) + y * (f[6] * y + f[7] * w) + f[8] * w * w;
        f[9] - 0.5 * quadratic
    }
}

/// A mixture of full-covariance Gaussians over RGB (Eq. 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "GmmFile", into = "GmmFile")]
pub struct ColorGmm {
    components: Vec<Gaussian>,
}

impl ColorGmm {
    /// A mixture from its components; the weights are renormalised to sum to one.
    pub fn from_components(components: Vec<Gaussian>) -> Result<Self, GmmError> {
        if components.is_empty() || components.len() > MAX_COMPONENTS {
            return Err(GmmError::ComponentCount(components.len()));
        }
        let total: f64 = components.iter().map(|c| c.weight).sum();
        let components = components
            .into_iter()
            .enumerate()
            .map(|(index, c)| {
                Gaussian::new(c.weight / total, c.mean, c.covariance).ok_or(
                    GmmError::InvalidComponent {
                        index,
                        reason: "weight not positive",
                    },
                )
            })
            .collect::<Result<_, _>>()?;
        Ok(Self { components })
    }

    /// Fits at most `k` components to `samples` by the binary-tree split and ML estimates.
    pub fn fit_binary_tree(samples: &[Rgb], k: usize) -> Result<Self, GmmError> {
        if k == 0 || k > MAX_COMPONENTS {
            return Err(GmmError::ComponentCount(k));
        }
        let clusters = binary_tree_clusters(samples, k)?;
        let total = samples.len() as f64;
        let components = clusters
            .iter()
            .map(|s| {
                let covariance = s.covariance() + Matrix3::identity() * COVARIANCE_FLOOR;
                Gaussian::new(s.count / total, s.mean(), covariance)
                    .expect("a regularised sample covariance is positive definite")
            })
            .collect();
        Ok(Self { components })
    }

    pub fn components(&self) -> &[Gaussian] {
        &self.components
    }

    /// ln p(z) of many colours at once: the same log-sum-exp with a polynomial exponential,
    /// laid out so that the compiler vectorises it (about 1e-6 relative error).
    pub fn log_densities(&self, pixels: &[Rgb]) -> Vec<f32> {
        const CHUNK: usize = 256;
        let mut out = Vec::with_capacity(pixels.len());
        let mut terms = [[0f32; CHUNK]; MAX_COMPONENTS];
        for chunk in pixels.chunks(CHUNK) {
            let n = chunk.len();
            let mut best = [f32::NEG_INFINITY; CHUNK];
            for (t, c) in terms.iter_mut().zip(&self.components) {
                for k in 0..n {
                    t[k] = c.weighted_log_density(chunk[k]);
                    best[k] = best[k].max(t[k]);
                }
            }
            let mut sum = [0f32; CHUNK];
            for t in &terms[..self.components.len()] {
                for k in 0..n {
                    sum[k] += fast_exp((t[k] - best[k]).max(-30.0));
                }
            }
            out.extend((0..n).map(|k| best[k] + sum[k].ln()));
        }
        out
    }

    /// The highest ln p over the colours that agree with `z` on its fixed channels and take any
    /// value in `free[c]` on a free channel `c` (a channel the sensor clipped, whose true value
    /// is only bounded): each component proposes the colour whose free channels are its
    /// conditional mean given the fixed ones, clamped into their intervals, and the mixture's
    /// density is taken at the best proposal. With one free channel the proposal is the maximum
    /// of that component's own density along it; in general it is a lower bound of the
    /// maximum, so a test `≥ threshold` on it errs towards "unlike". With no free channel it is
    /// [`Self::log_density`]. O(K²) per colour.
    pub fn max_log_density_over(&self, z: Rgb, free: [Option<(f32, f32)>; 3]) -> f64 {
        if free.iter().all(Option::is_none) {
            return self.log_density(z);
        }
        self.components
            .iter()
            .map(|g| {
                let conditional = conditional_mean(g, z, free.map(|f| f.is_some()));
                let proposal: Rgb = std::array::from_fn(|c| match free[c] {
                    Some((lo, hi)) => (conditional[c] as f32).clamp(lo, hi),
                    None => z[c],
                });
                self.log_density(proposal)
            })
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// ln p(z), computed stably as a log-sum-exp in single precision (the per-pixel hot path
    /// of the trimap and of GrabCut's data term; about 1e-6 relative error).
    pub fn log_density(&self, z: Rgb) -> f64 {
        let mut terms = [f32::NEG_INFINITY; MAX_COMPONENTS];
        let mut best = f32::NEG_INFINITY;
        for (t, c) in terms.iter_mut().zip(&self.components) {
            *t = c.weighted_log_density(z);
            best = best.max(*t);
        }
        // Components more than 15 nats below the best add less than 3e-7 to the sum: skip
        // their exponential (most pixels are dominated by one component).
        let mut others = 0.0f32;
        for &l in &terms[..self.components.len()] {
            let d = l - best;
            if d < 0.0 && d > -15.0 {
                others += d.exp();
            }
        }
        f64::from(if others > 0.0 {
            best + (1.0 + others).ln()
        } else {
            best
        })
    }
}

/// The mean of component `g`'s channels flagged `loose` given `z` on the others (the fixed
/// channels F): μ_L + Σ_LF Σ_FF⁻¹ (z_F − μ_F), or μ_L when nothing is fixed; the fixed
/// channels of the result are `z`'s. Σ_FF is a principal submatrix of a positive definite
/// matrix, so it is invertible (1×1 or 2×2, inverted in closed form).
fn conditional_mean(g: &Gaussian, z: Rgb, loose: [bool; 3]) -> [f64; 3] {
    let (mean, cov) = (g.mean(), g.covariance());
    let zf = z.map(f64::from);
    let (mut fixed_channels, mut n) = ([0usize; 3], 0);
    for c in (0..3).filter(|&c| !loose[c]) {
        fixed_channels[n] = c;
        n += 1;
    }
    let fixed = &fixed_channels[..n];
    // Σ_FF⁻¹ (z_F − μ_F), one entry per fixed channel.
    let solved: [f64; 2] = match *fixed {
        [] => [0.0; 2],
        [a] => [(zf[a] - mean[a]) / cov[(a, a)], 0.0],
        [a, b] => {
            let (saa, sab, sbb) = (cov[(a, a)], cov[(a, b)], cov[(b, b)]);
            let det = saa * sbb - sab * sab;
            let (ra, rb) = (zf[a] - mean[a], zf[b] - mean[b]);
            [(sbb * ra - sab * rb) / det, (saa * rb - sab * ra) / det]
        }
        _ => unreachable!("at least one channel is loose"),
    };
    std::array::from_fn(|c| {
        if loose[c] {
            mean[c]
                + fixed
                    .iter()
                    .zip(solved)
                    .map(|(&f, s)| cov[(c, f)] * s)
                    .sum::<f64>()
        } else {
            zf[c]
        }
    })
}

/// e^x for x in [−30, 0], branch-free: x·log2(e) = n + f with n an integer and |f| ≤ ½,
/// 2^f = e^(f ln 2) by its degree-6 Taylor polynomial (truncation below 2e-7, so rounding
/// dominates), 2^n by the exponent bits.
#[inline(always)]
pub(crate) fn fast_exp(x: f32) -> f32 {
    // Round to the nearest integer with the 1.5·2²³ trick: plain additions, which vectorise
    // (`f32::round` is a library call on baseline x86-64).
    const ROUNDER: f32 = 12_582_912.0;
    let t = x * std::f32::consts::LOG2_E;
    let n = (t + ROUNDER) - ROUNDER;
    let f = (t - n) * std::f32::consts::LN_2;
    let p = 1.0
        + f * (1.0
            + f * (0.5
                + f * (1.0 / 6.0 + f * (1.0 / 24.0 + f * (1.0 / 120.0 + f * (1.0 / 720.0))))));
    p * f32::from_bits(((n as i32 + 127) as u32) << 23)
}

/// Sufficient statistics of one cluster.
#[derive(Debug, Clone, Copy, Default)]
struct ClusterStats {
    count: f64,
    sum: Vector3<f64>,
    outer: Matrix3<f64>,
}

impl ClusterStats {
    fn add(&mut self, z: Rgb) {
        let [r, g, b] = z.map(f64::from);
        self.count += 1.0;
        self.sum += Vector3::new(r, g, b);
        // The upper triangle; `covariance` mirrors it.
        let o = &mut self.outer;
        o[(0, 0)] += r * r;
        o[(0, 1)] += r * g;
        o[(0, 2)] += r * b;
        o[(1, 1)] += g * g;
        o[(1, 2)] += g * b;
        o[(2, 2)] += b * b;
    }

    fn mean(&self) -> Vector3<f64> {
        self.sum / self.count
    }

    /// The ML (biased) covariance of Eq. 2, from the upper triangle of the outer products.
    fn covariance(&self) -> Matrix3<f64> {
        let m = self.mean();
        let o = &self.outer;
        Matrix3::from_fn(|i, j| {
            let (a, b) = if i <= j { (i, j) } else { (j, i) };
            o[(a, b)] / self.count - m[a] * m[b]
        })
    }

    /// The largest eigenvalue of the covariance and its eigenvector.
    fn principal_axis(&self) -> (f64, Vector3<f64>) {
        let eigen = SymmetricEigen::new(self.covariance());
        let (i, &value) = eigen
            .eigenvalues
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .expect("three eigenvalues");
        (value, eigen.eigenvectors.column(i).into_owned())
    }
}

/// The binary-tree clusters' statistics (at most `k`, each non-empty).
fn binary_tree_clusters(samples: &[Rgb], k: usize) -> Result<Vec<ClusterStats>, GmmError> {
    if samples.is_empty() {
        return Err(GmmError::NoSamples);
    }
    let mut labels = vec![0u8; samples.len()];
    let mut all = ClusterStats::default();
    samples.iter().for_each(|&z| all.add(z));
    let mut clusters = vec![all];
    while clusters.len() < k {
        let candidate = clusters
            .iter()
            .enumerate()
            .filter(|(_, s)| s.count >= 2.0)
            .map(|(i, s)| (i, s.principal_axis()))
            .filter(|(_, (value, _))| *value > 1e-12)
            .max_by(|a, b| a.1.0.total_cmp(&b.1.0));
        let Some((split, (_, axis))) = candidate else {
            break;
        };
        let mean = clusters[split].mean();
        let threshold = axis.dot(&mean);
        let new_label = clusters.len() as u8;
        let (mut kept, mut moved) = (ClusterStats::default(), ClusterStats::default());
        for (label, &z) in labels.iter_mut().zip(samples) {
            if *label as usize != split {
                continue;
            }
            let projection =
                axis.x * f64::from(z[0]) + axis.y * f64::from(z[1]) + axis.z * f64::from(z[2]);
            if projection > threshold {
                *label = new_label;
                moved.add(z);
            } else {
                kept.add(z);
            }
        }
        if kept.count == 0.0 || moved.count == 0.0 {
            // All samples on one side of the plane through the mean: only possible by rounding
            // for a cluster with no real spread. Stop splitting.
            for label in labels.iter_mut().filter(|l| **l == new_label) {
                *label = split as u8;
            }
            break;
        }
        clusters[split] = kept;
        clusters.push(moved);
    }
    Ok(clusters)
}

/// The file form of a mixture: only what Eq. 1 needs.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct GmmFile {
    components: Vec<GaussianFile>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct GaussianFile {
    weight: f64,
    mean: [f64; 3],
    covariance: [[f64; 3]; 3],
}

impl TryFrom<GmmFile> for ColorGmm {
    type Error = GmmError;

    fn try_from(file: GmmFile) -> Result<Self, Self::Error> {
        let components = file
            .components
            .into_iter()
            .enumerate()
            .map(|(index, c)| {
                let covariance = Matrix3::from_fn(|r, k| c.covariance[r][k]);
                Gaussian::new(c.weight, Vector3::from(c.mean), covariance).ok_or(
                    GmmError::InvalidComponent {
                        index,
                        reason: "needs a positive weight, a finite mean and a symmetric positive definite covariance",
                    },
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        ColorGmm::from_components(components)
    }
}

impl From<ColorGmm> for GmmFile {
    fn from(gmm: ColorGmm) -> Self {
        GmmFile {
            components: gmm
                .components
                .iter()
                .map(|c| GaussianFile {
                    weight: c.weight,
                    mean: [c.mean.x, c.mean.y, c.mean.z],
                    covariance: std::array::from_fn(|r| {
                        std::array::from_fn(|k| c.covariance[(r, k)])
                    }),
                })
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, StandardNormal};

    fn sample_gaussian(
        rng: &mut ChaCha8Rng,
        mean: [f64; 3],
        sigma: [f64; 3],
        n: usize,
    ) -> Vec<Rgb> {
        (0..n)
            .map(|_| {
                std::array::from_fn(|c| {
                    let e: f64 = StandardNormal.sample(rng);
                    (mean[c] + sigma[c] * e) as f32
                })
            })
            .collect()
    }

    #[test]
    fn recovers_the_parameters_of_a_sampled_three_component_mixture() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        // Two close clusters and a far one: the plane of each split falls between clusters,
        // the configuration in which the binary tree alone (no EM, as in the paper) is exact.
        let truth = [
            ([0.2, 0.2, 0.6], [0.03, 0.02, 0.04], 3000),
            ([0.2, 0.5, 0.6], [0.02, 0.03, 0.02], 3000),
            ([0.85, 0.7, 0.2], [0.04, 0.02, 0.03], 4000),
        ];
        let mut samples = Vec::new();
        for (mean, sigma, n) in truth {
            samples.extend(sample_gaussian(&mut rng, mean, sigma, n));
        }
        let gmm = ColorGmm::fit_binary_tree(&samples, 3).unwrap();
        assert_eq!(gmm.components().len(), 3);
        for (mean, sigma, n) in truth {
            let c = gmm
                .components()
                .iter()
                .min_by(|a, b| {
                    let da = (a.mean() - Vector3::from(mean)).norm();
                    let db = (b.mean() - Vector3::from(mean)).norm();
                    da.total_cmp(&db)
                })
                .unwrap();
            assert!(
                (c.mean() - Vector3::from(mean)).norm() < 0.005,
                "{:?}",
                c.mean()
            );
            assert!((c.weight() - n as f64 / 10_000.0).abs() < 0.005);
            for d in 0..3 {
                let var = sigma[d] * sigma[d] + COVARIANCE_FLOOR;
                assert!((c.covariance()[(d, d)] - var).abs() < 0.15 * var);
            }
        }
    }

    #[test]
    fn hand_computed_binary_tree_split() {
        // Points on a line along red: {0, 0.1} and {0.9, 1.0}, plus a near-constant green.
        // The principal axis is red, the mean is 0.5: the split separates the pairs.
        let samples: Vec<Rgb> = vec![
            [0.0, 0.5, 0.5],
            [0.1, 0.5, 0.5],
            [0.9, 0.5, 0.5],
            [1.0, 0.5, 0.5],
        ];
        let clusters = binary_tree_clusters(&samples, 2).unwrap();
        assert_eq!(clusters.len(), 2);
        let mut means: Vec<f64> = clusters.iter().map(|c| c.mean().x).collect();
        means.sort_by(f64::total_cmp);
        assert!((means[0] - 0.05).abs() < 1e-6 && (means[1] - 0.95).abs() < 1e-6);
        // Each half has variance 0.05² = 0.0025 along red (ML, divided by 2).
        for c in &clusters {
            assert!((c.covariance()[(0, 0)] - 0.0025).abs() < 1e-7, "f32 inputs");
        }
        // A third split takes one of the two (equal-variance) pairs apart.
        let clusters = binary_tree_clusters(&samples, 3).unwrap();
        let mut counts: Vec<f64> = clusters.iter().map(|c| c.count).collect();
        counts.sort_by(f64::total_cmp);
        assert_eq!(counts, vec![1.0, 1.0, 2.0]);
    }

    #[test]
    fn a_flat_colour_gives_one_finite_component() {
        let samples = vec![[0.4f32, 0.4, 0.4]; 500];
        let gmm = ColorGmm::fit_binary_tree(&samples, 3).unwrap();
        assert_eq!(gmm.components().len(), 1);
        let at_mean = gmm.log_density([0.4, 0.4, 0.4]);
        // N(0; 0, 1e-4 I) in 3-D: −1.5 ln(2π·1e-4).
        let expected = -1.5 * (2.0 * std::f64::consts::PI * COVARIANCE_FLOOR).ln();
        assert!((at_mean - expected).abs() < 1e-3, "{at_mean} vs {expected}");
        assert!(gmm.log_density([0.9, 0.1, 0.1]).is_finite());
    }

    #[test]
    fn the_density_over_a_free_channel_is_the_maximum_a_grid_search_finds() {
        // Correlated channels (the second follows the first), so the best value of a free
        // channel depends on the fixed ones: a grid over the free interval is the truth.
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let samples: Vec<Rgb> = (0..3000)
            .map(|_| {
                let t: f64 = StandardNormal.sample(&mut rng);
                let u: f64 = StandardNormal.sample(&mut rng);
                let v: f64 = StandardNormal.sample(&mut rng);
                [0.6 + 0.1 * t, 0.5 + 0.08 * t + 0.02 * u, 0.3 + 0.03 * v].map(|c| c as f32)
            })
            .collect();
        let one = ColorGmm::fit_binary_tree(&samples, 1).unwrap();
        let two = ColorGmm::fit_binary_tree(&samples, 2).unwrap();
        let grid_max = |gmm: &ColorGmm, z: Rgb, c: usize, (lo, hi): (f32, f32)| {
            (0..=2000)
                .map(|k| {
                    let mut w = z;
                    w[c] = lo + (hi - lo) * k as f32 / 2000.0;
                    gmm.log_density(w)
                })
                .fold(f64::NEG_INFINITY, f64::max)
        };
        for (z, c, interval) in [
            ([0.7f32, 0.0, 0.3], 1, (0.0f32, 1.0f32)),
            ([0.45, 0.0, 0.28], 1, (0.2, 1.0)),
            ([0.0, 0.55, 0.32], 0, (0.75, 1.0)),
            ([0.62, 0.52, 0.0], 2, (0.0, 0.1)),
        ] {
            let mut free = [None; 3];
            free[c] = Some(interval);
            // One component: the conditional mean clamped is the exact maximum.
            let truth = grid_max(&one, z, c, interval);
            let ours = one.max_log_density_over(z, free);
            assert!((ours - truth).abs() < 1e-3, "{z:?}: {ours} against {truth}");
            // A mixture: a proposal is a point of the interval, so it never beats the maximum
            // (up to the grid's step), and it lies near it.
            let truth = grid_max(&two, z, c, interval);
            let ours = two.max_log_density_over(z, free);
            assert!(
                ours <= truth + 1e-3 && ours > truth - 1.0,
                "{z:?}: {ours} against {truth}"
            );
        }
        // No free channel: the plain density.
        let z = [0.6f32, 0.5, 0.3];
        assert_eq!(two.max_log_density_over(z, [None; 3]), two.log_density(z));
    }

    #[test]
    fn log_density_matches_eq1_by_direct_sum() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut samples = sample_gaussian(&mut rng, [0.3, 0.3, 0.3], [0.1, 0.05, 0.08], 400);
        samples.extend(sample_gaussian(
            &mut rng,
            [0.7, 0.2, 0.6],
            [0.05, 0.1, 0.05],
            400,
        ));
        let gmm = ColorGmm::fit_binary_tree(&samples, 2).unwrap();
        for z in [[0.3f32, 0.3, 0.3], [0.5, 0.25, 0.45], [0.0, 1.0, 0.0]] {
            let v = Vector3::new(f64::from(z[0]), f64::from(z[1]), f64::from(z[2]));
            let direct: f64 = gmm
                .components()
                .iter()
                .map(|c| {
                    let d = v - c.mean();
                    let det = c.covariance().determinant();
                    let q = d.dot(&(c.covariance().try_inverse().unwrap() * d));
                    c.weight() * (-0.5 * q).exp()
                        / ((2.0 * std::f64::consts::PI).powi(3) * det).sqrt()
                })
                .sum();
            let ours = gmm.log_density(z);
            assert!(
                (ours - direct.ln()).abs() < 1e-5 * ours.abs().max(1.0),
                "{ours} {direct}"
            );
        }
    }

    #[test]
    fn fast_exp_and_batch_densities_match_the_library_functions() {
        for k in 0..=3000 {
            let x = -30.0 * k as f32 / 3000.0;
            let (ours, libm) = (fast_exp(x), x.exp());
            // f32 rounding of x·log2(e) costs up to about 1e-6 relative at x = −30.
            assert!(
                ((ours - libm) / libm).abs() < 2e-6,
                "exp({x}): {ours} vs {libm}"
            );
        }
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        let mut samples = sample_gaussian(&mut rng, [0.3, 0.4, 0.2], [0.05, 0.05, 0.08], 500);
        samples.extend(sample_gaussian(
            &mut rng,
            [0.6, 0.4, 0.7],
            [0.1, 0.02, 0.05],
            500,
        ));
        let gmm = ColorGmm::fit_binary_tree(&samples, 3).unwrap();
        let probes: Vec<Rgb> = (0..700)
            .map(|i| {
                [
                    (i % 7) as f32 / 7.0,
                    (i % 11) as f32 / 11.0,
                    (i % 13) as f32 / 13.0,
                ]
            })
            .collect();
        for (z, batch) in probes.iter().zip(gmm.log_densities(&probes)) {
            let scalar = gmm.log_density(*z);
            assert!(
                (f64::from(batch) - scalar).abs() < 1e-5 * scalar.abs().max(1.0),
                "{batch} vs {scalar}"
            );
        }
    }

    #[test]
    fn serde_round_trip_and_rejection_of_a_bad_covariance() {
        let samples: Vec<Rgb> = (0..100).map(|i| [i as f32 / 100.0, 0.5, 0.2]).collect();
        let gmm = ColorGmm::fit_binary_tree(&samples, 2).unwrap();
        let json = serde_json::to_string(&gmm).unwrap();
        let back: ColorGmm = serde_json::from_str(&json).unwrap();
        for (a, b) in gmm.components().iter().zip(back.components()) {
            assert!((a.mean() - b.mean()).norm() < 1e-12);
        }
        let bad = r#"{"components":[{"weight":1.0,"mean":[0,0,0],"covariance":[[1,0,0],[0,-1,0],[0,0,1]]}]}"#;
        assert!(serde_json::from_str::<ColorGmm>(bad).is_err());
        assert!(matches!(
            ColorGmm::fit_binary_tree(&[], 3),
            Err(GmmError::NoSamples)
        ));
    }
}
