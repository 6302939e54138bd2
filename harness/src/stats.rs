//! Summary statistics of the reports (median, error statistics) and the FNV-1a hash that names
//! a model file.

use serde::{Deserialize, Serialize};

/// The median: the middle value, or the mean of the two middle values; `None` when empty.
pub fn median(values: &[f64]) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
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
