//! Summary statistics of the reports (median, error statistics) and the FNV-1a hash that names
//! a model file.

use serde::{Deserialize, Serialize};

/// The median: the middle value, or the mean of the two middle values; `None` when empty.
pub fn median(values: &[f64]) -> Option<f64> {
    quantile(values, 0.5)
}

/// The `q` quantile (0 ≤ q ≤ 1), linearly interpolated between the order statistics (Hyndman
/// and Fan's type 7, the default of R and NumPy); `None` when empty.
pub fn quantile(values: &[f64], q: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let h = (v.len() - 1) as f64 * q.clamp(0.0, 1.0);
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    Some(v[lo] + (h - lo as f64) * (v[hi] - v[lo]))
}

/// Median, mean and (population) standard deviation of a set of errors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ErrorStats {
    pub median_cm: f64,
    pub mean_cm: f64,
    pub std_cm: f64,
    pub n: usize,
}

impl ErrorStats {
    /// The statistics of `values`; `None` when empty.
    pub fn of(values: &[f64]) -> Option<Self> {
        let median_cm = median(values)?;
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let std = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
        Some(Self {
            median_cm,
            mean_cm: mean,
            std_cm: std,
            n: values.len(),
        })
    }
}

/// Median, mean and (population) standard deviation of a set of errors in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PixelErrorStats {
    pub median_px: f64,
    pub mean_px: f64,
    pub std_px: f64,
    pub n: usize,
}

impl PixelErrorStats {
    /// The statistics of `values`; `None` when empty.
    pub fn of(values: &[f64]) -> Option<Self> {
        ErrorStats::of(values).map(|s| Self {
            median_px: s.median_cm,
            mean_px: s.mean_cm,
            std_px: s.std_cm,
            n: s.n,
        })
    }
}

/// FNV-1a, 64 bits, as 16 hex digits (identifies a file, not a security hash).
pub fn fnv1a64(bytes: &[u8]) -> String {
    format!("{:016x}", sim::fnv::fnv1a64(bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        let v = [4.0, 1.0, 3.0, 2.0];
        assert_eq!(median(&v), Some(2.5));
        assert_eq!(quantile(&v, 0.0), Some(1.0));
        assert_eq!(quantile(&v, 1.0), Some(4.0));
        // h = 3 · 0.9 = 2.7: 3 + 0.7 · (4 − 3).
        assert!((quantile(&v, 0.9).unwrap() - 3.7).abs() < 1e-12);
        assert_eq!(median(&[5.0, 1.0, 3.0]), Some(3.0));
        assert_eq!(quantile(&[], 0.5), None);
    }

    #[test]
    fn error_stats_are_the_hand_computed_ones() {
        let s = ErrorStats::of(&[1.0, 2.0, 3.0, 10.0]).unwrap();
        assert_eq!((s.median_cm, s.mean_cm, s.n), (2.5, 4.0, 4));
        assert!((s.std_cm - ((9.0f64 + 4.0 + 1.0 + 36.0) / 4.0).sqrt()).abs() < 1e-12);
        assert!(ErrorStats::of(&[]).is_none());
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
    }

    #[test]
    fn fnv1a64_is_the_hash_in_lowercase_hex() {
        // `sim::fnv` tests the hash itself; these are two of its published test vectors.
        assert_eq!(fnv1a64(b"a"), "af63dc4c8601ec8c");
        assert_eq!(fnv1a64(b"foobar"), "85944171f73967e8");
    }
}
