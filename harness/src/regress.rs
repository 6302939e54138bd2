//! The regression check: the accuracy of a report against a committed baseline.
//!
//! The baseline lists metrics (a dotted path into `report.json`), their baseline value, which way
//! is better and a tolerance; a metric regresses when it is worse than the baseline by more than
//! its tolerance, or missing. The exit status is 1 when any metric regresses. Timings are printed
//! beside their baseline but never fail the check: CI machines are shared and noisy.
//! [`update_baseline`] writes the report's values into the baseline (keeping its tolerances).

use std::fmt::Write as _;
use std::path::Path;

use garment::Category;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::files;
use crate::report::model::REPORT_SCHEMA;

pub const BASELINE_SCHEMA: &str = "foldbench.baseline/1";

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Better {
    Higher,
    Lower,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Metric {
    /// Dotted path into `report.json`.
    pub name: String,
    pub value: f64,
    pub better: Better,
    /// How much worse than `value` is still accepted, in the metric's units.
    pub tolerance: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Baseline {
    pub schema: String,
    pub scenario: String,
    pub metrics: Vec<Metric>,
    /// Median total ms per category: printed, never checked.
    pub timing_total_ms: std::collections::BTreeMap<String, f64>,
}

/// The metrics a new baseline guards, with their default tolerances.
fn default_metrics() -> Vec<(String, Better, f64)> {
    let mut m = vec![
        (
            "segmentation.success_rate".to_string(),
            Better::Higher,
            0.02,
        ),
        ("classification.accuracy".to_string(), Better::Higher, 0.03),
    ];
    for c in Category::ALL {
        m.push((format!("landmarks.{c}.median_cm"), Better::Lower, 0.05));
        m.push((format!("landmarks.{c}.mean_cm"), Better::Lower, 0.1));
    }
    m.push(("folding.success_rate".to_string(), Better::Higher, 0.05));
    m
}

fn lookup(report: &serde_json::Value, path: &str) -> Option<f64> {
    path.split('.')
        .try_fold(report, |v, key| v.get(key))
        .and_then(serde_json::Value::as_f64)
}

fn timing_totals(report: &serde_json::Value) -> std::collections::BTreeMap<String, f64> {
    report
        .get("timing_ms")
        .and_then(|t| t.get("total"))
        .and_then(|t| t.as_object())
        .map(|o| {
            o.iter()
                .filter_map(|(k, v)| v.as_f64().map(|v| (k.clone(), v)))
                .collect()
        })
        .unwrap_or_default()
}

/// A baseline from a report, with `previous`'s tolerances where it has the metric.
pub fn baseline_from(report: &serde_json::Value, previous: Option<&Baseline>) -> Baseline {
    let metrics = default_metrics()
        .into_iter()
        .filter_map(|(name, better, tolerance)| {
            let value = lookup(report, &name)?;
            let tolerance = previous
                .and_then(|b| b.metrics.iter().find(|m| m.name == name))
                .map_or(tolerance, |m| m.tolerance);
            Some(Metric {
                name,
                value,
                better,
                tolerance,
            })
        })
        .collect();
    Baseline {
        schema: BASELINE_SCHEMA.to_string(),
        scenario: report
            .pointer("/scenario/name")
            .and_then(|v| v.as_str())
            .unwrap_or("unknown")
            .to_string(),
        metrics,
        timing_total_ms: timing_totals(report),
    }
}

/// A report checked against a baseline.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Comparison {
    /// The side-by-side table, one metric per line.
    pub table: String,
    pub regressed: bool,
}

/// The side-by-side table and whether any metric regressed.
pub fn compare(report: &serde_json::Value, baseline: &Baseline) -> Comparison {
    let mut table = String::new();
    let mut regressed = false;
    let _ = writeln!(
        table,
        "{:<36} {:>10} {:>10} {:>10}  status",
        "metric", "baseline", "current", "limit"
    );
    for m in &baseline.metrics {
        let limit = match m.better {
            Better::Higher => m.value - m.tolerance,
            Better::Lower => m.value + m.tolerance,
        };
        let (current, status) = match lookup(report, &m.name) {
            None => ("missing".to_string(), "REGRESSED (missing)"),
            Some(v) => {
                let worse = match m.better {
                    Better::Higher => v < limit,
                    Better::Lower => v > limit,
                };
                (format!("{v:.4}"), if worse { "REGRESSED" } else { "ok" })
            }
        };
        regressed |= status != "ok";
        let _ = writeln!(
            table,
            "{:<36} {:>10.4} {:>10} {:>10.4}  {status}",
            m.name, m.value, current, limit
        );
    }
    let current = timing_totals(report);
    for (category, base) in &baseline.timing_total_ms {
        let now = current
            .get(category)
            .map_or("missing".to_string(), |v| format!("{v:.1}"));
        let _ = writeln!(
            table,
            "{:<36} {:>10.1} {:>10} {:>10}  (timing, not checked)",
            format!("timing_ms.total.{category}"),
            base,
            now,
            ""
        );
    }
    Comparison { table, regressed }
}

/// Reads a `report.json` as JSON, checking its schema.
pub fn read_report(path: &Path) -> Result<serde_json::Value> {
    let report: serde_json::Value = files::read_json(path, "JSON")?;
    if report.get("schema").and_then(|s| s.as_str()) != Some(REPORT_SCHEMA) {
        return Err(Error::Invalid(format!(
            "{} is not a {REPORT_SCHEMA} report",
            path.display()
        )));
    }
    Ok(report)
}

/// Reads a baseline file, checking its schema.
pub fn read_baseline(path: &Path) -> Result<Baseline> {
    let baseline: Baseline = files::read_json(path, "a foldbench baseline")?;
    if baseline.schema != BASELINE_SCHEMA {
        return Err(Error::Invalid(format!(
            "{} has schema {:?}; this build reads {BASELINE_SCHEMA:?}",
            path.display(),
            baseline.schema
        )));
    }
    Ok(baseline)
}

/// Writes the report's values into the baseline file `path`, keeping the tolerances of the
/// baseline there (if any); returns the new baseline.
pub fn update_baseline(report: &serde_json::Value, path: &Path) -> Result<Baseline> {
    let previous = path.exists().then(|| read_baseline(path)).transpose()?;
    let baseline = baseline_from(report, previous.as_ref());
    files::write_json(path, &baseline)?;
    Ok(baseline)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report(towel_mean: f64, accuracy: f64) -> serde_json::Value {
        serde_json::json!({
            "schema": REPORT_SCHEMA,
            "scenario": {"name": "t"},
            "segmentation": {"success_rate": 1.0},
            "classification": {"accuracy": accuracy},
            "landmarks": {"towel": {"median_cm": 0.1, "mean_cm": towel_mean}},
            "timing_ms": {"total": {"towel": 30.0}}
        })
    }

    #[test]
    fn a_metric_worse_beyond_its_tolerance_regresses_and_within_it_does_not() {
        let baseline = baseline_from(&report(0.2, 0.9), None);
        assert_eq!(baseline.metrics.len(), 4, "{:?}", baseline.metrics);
        assert!(!compare(&report(0.2, 0.9), &baseline).regressed);
        // Tolerances: mean 0.1 cm, accuracy 0.03.
        assert!(!compare(&report(0.29, 0.88), &baseline).regressed);
        assert!(compare(&report(0.31, 0.9), &baseline).regressed);
        assert!(compare(&report(0.2, 0.86), &baseline).regressed);
        // Better is never a regression; a missing metric is.
        assert!(!compare(&report(0.0, 1.0), &baseline).regressed);
        let mut missing = report(0.2, 0.9);
        missing["landmarks"] = serde_json::json!({});
        let c = compare(&missing, &baseline);
        assert!(c.regressed && c.table.contains("missing"));
        // Timings never fail.
        let mut slow = report(0.2, 0.9);
        slow["timing_ms"]["total"]["towel"] = serde_json::json!(3000.0);
        assert!(!compare(&slow, &baseline).regressed);
    }
}
