//! The regression check: the accuracy of a report against a committed baseline.
//!
//! The baseline lists metrics (a dotted path into `report.json`), their baseline value, which way
//! is better and a tolerance; a metric regresses when it is worse than the baseline by more than
//! its tolerance, or missing. A tolerance is relative plus absolute: errors may grow by
//! [`ERROR_RELATIVE_TOLERANCE`] of their value plus [`ERROR_ABSOLUTE_TOLERANCE_CM`], so that twice
//! the baseline error fails however small it is; rates (segmentation, `auto`, folding) may drop
//! by [`RATE_TOLERANCE`], less than one image or attempt of a set of 20, since every run of a
//! scenario is the same bit for bit. The exit status is 1 when any metric regresses. Timings are
//! printed beside their baseline but never fail the check: CI machines are shared and noisy.
//! [`update_baseline`] writes the report's values into the baseline (keeping its tolerances).

use std::fmt::Write as _;
use std::path::Path;

use garment::Category;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::files;
use crate::report::model::REPORT_SCHEMA;

pub const BASELINE_SCHEMA: &str = "foldbench.baseline/2";

/// How much a landmark error may grow, as a fraction of its baseline value.
pub const ERROR_RELATIVE_TOLERANCE: f64 = 0.25;
/// How much a landmark error may grow besides, cm (for errors near zero).
pub const ERROR_ABSOLUTE_TOLERANCE_CM: f64 = 0.01;
/// How much a rate may drop.
pub const RATE_TOLERANCE: f64 = 0.02;

/// Which way a metric is better.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Better {
    Higher,
    Lower,
}

/// How much worse than its baseline value a metric may get: `relative` × |value| + `absolute`,
/// in the metric's units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerance {
    pub relative: f64,
    pub absolute: f64,
}

impl Tolerance {
    /// The tolerated change from `value`.
    pub fn of(&self, value: f64) -> f64 {
        self.relative * value.abs() + self.absolute
    }
}

/// One guarded metric.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Metric {
    /// Dotted path into `report.json`.
    pub name: String,
    pub value: f64,
    pub better: Better,
    pub tolerance: Tolerance,
}

impl Metric {
    /// The worst value that still passes.
    pub fn limit(&self) -> f64 {
        let slack = self.tolerance.of(self.value);
        match self.better {
            Better::Higher => self.value - slack,
            Better::Lower => self.value + slack,
        }
    }
}

/// A committed baseline.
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
fn default_metrics() -> Vec<(String, Better, Tolerance)> {
    let rate = Tolerance {
        relative: 0.0,
        absolute: RATE_TOLERANCE,
    };
    let error = Tolerance {
        relative: ERROR_RELATIVE_TOLERANCE,
        absolute: ERROR_ABSOLUTE_TOLERANCE_CM,
    };
    let mut m = vec![
        (
            "segmentation.success_rate".to_string(),
            Better::Higher,
            rate,
        ),
        ("classification.accuracy".to_string(), Better::Higher, rate),
    ];
    for c in Category::ALL {
        m.push((format!("landmarks.{c}.median_cm"), Better::Lower, error));
        m.push((format!("landmarks.{c}.mean_cm"), Better::Lower, error));
    }
    m.push(("folding.success_rate".to_string(), Better::Higher, rate));
    m.push((
        "folding.looks.median_corner_error_cm".to_string(),
        Better::Lower,
        error,
    ));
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

/// Whether a rate of the report counts anything: a set without ground-truth regions (category
/// labels) scores no segmentation, and its success rate of 0 of 0 is no metric.
fn counted(report: &serde_json::Value, name: &str) -> bool {
    let denominator = match name {
        "segmentation.success_rate" => "segmentation.images",
        "classification.accuracy" => "classification.n",
        _ => return true,
    };
    lookup(report, denominator) != Some(0.0)
}

/// A baseline from a report, with `previous`'s tolerances where it has the metric.
pub fn baseline_from(report: &serde_json::Value, previous: Option<&Baseline>) -> Baseline {
    let metrics = default_metrics()
        .into_iter()
        .filter(|(name, _, _)| counted(report, name))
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
        let limit = m.limit();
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
    parse_report(&files::read_text(path)?, path)
}

/// Parses the text of the `report.json` at `path` (named in errors), checking its schema.
pub fn parse_report(text: &str, path: &Path) -> Result<serde_json::Value> {
    let report: serde_json::Value = files::parse_json(text, path, "JSON")?;
    if report.get("schema").and_then(|s| s.as_str()) != Some(REPORT_SCHEMA) {
        return Err(Error::Invalid(format!(
            "{} is not a {REPORT_SCHEMA} report",
            path.display()
        )));
    }
    Ok(report)
}

/// Reads a baseline file, checking its schema before its fields.
pub fn read_baseline(path: &Path) -> Result<Baseline> {
    parse_baseline(&files::read_text(path)?, path)
}

/// Parses the text of the baseline file at `path` (named in errors), checking its schema before
/// its fields.
pub fn parse_baseline(text: &str, path: &Path) -> Result<Baseline> {
    let value: serde_json::Value = files::parse_json(text, path, "JSON")?;
    let schema = value.get("schema").and_then(|s| s.as_str());
    if schema != Some(BASELINE_SCHEMA) {
        return Err(Error::Invalid(format!(
            "{} has schema {schema:?}; this build reads {BASELINE_SCHEMA:?} (write a new one with \
             --update-baseline)",
            path.display()
        )));
    }
    serde_json::from_value(value).map_err(|source| Error::Json {
        path: path.to_path_buf(),
        what: "a foldbench baseline",
        source,
    })
}

/// Writes the report's values into the baseline file `path`, keeping the tolerances of the
/// baseline there (if any); returns the new baseline.
pub fn update_baseline(report: &serde_json::Value, path: &Path) -> Result<Baseline> {
    // A baseline of an older schema gives no tolerances to keep.
    let previous = match path.exists() {
        true => match read_baseline(path) {
            Ok(b) => Some(b),
            Err(Error::Invalid(_)) => None,
            Err(e) => return Err(e),
        },
        false => None,
    };
    let baseline = baseline_from(report, previous.as_ref());
    files::write_json(path, &baseline)?;
    Ok(baseline)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A report with the smoke scenario's kind of values: every rate from sets of 20.
    fn report() -> serde_json::Value {
        serde_json::json!({
            "schema": REPORT_SCHEMA,
            "scenario": {"name": "smoke"},
            "segmentation": {"success_rate": 1.0},
            "classification": {"accuracy": 0.95},
            "landmarks": {
                "towel": {"median_cm": 0.037, "mean_cm": 0.039},
                "pants": {"median_cm": 0.027, "mean_cm": 0.84},
                "short_sleeved": {"median_cm": 0.033, "mean_cm": 0.048},
                "long_sleeved": {"median_cm": 0.069, "mean_cm": 0.106}
            },
            "folding": {"success_rate": 0.9},
            "timing_ms": {"total": {"towel": 30.0}}
        })
    }

    fn regressed(report: &serde_json::Value, baseline: &Baseline) -> bool {
        compare(report, baseline).regressed
    }

    #[test]
    fn a_rate_of_nothing_is_no_metric_of_the_baseline() {
        // Category labels: no image has a region, so no segmentation rate; auto's stands.
        let mut labels = report();
        labels["segmentation"] = serde_json::json!({"success_rate": 0.0, "images": 0});
        labels["classification"]["n"] = serde_json::json!(35);
        let names: Vec<String> = baseline_from(&labels, None)
            .metrics
            .into_iter()
            .map(|m| m.name)
            .collect();
        assert!(!names.contains(&"segmentation.success_rate".to_string()));
        assert!(names.contains(&"classification.accuracy".to_string()));
        assert_eq!(names.len(), 10, "{names:?}");
    }

    #[test]
    fn the_closed_loops_folded_state_error_is_guarded_when_the_report_has_looks() {
        let mut looked = report();
        looked["folding"]["looks"] = serde_json::json!({"median_corner_error_cm": 0.28});
        let baseline = baseline_from(&looked, None);
        let name = "folding.looks.median_corner_error_cm";
        assert!(baseline.metrics.iter().any(|m| m.name == name));
        assert!(
            !baseline_from(&report(), None)
                .metrics
                .iter()
                .any(|m| m.name == name)
        );
        assert!(!regressed(&looked, &baseline));
        // Within 25 % plus 0.01 cm it passes; twice the error fails.
        looked["folding"]["looks"]["median_corner_error_cm"] = serde_json::json!(0.28 * 1.25);
        assert!(!regressed(&looked, &baseline));
        looked["folding"]["looks"]["median_corner_error_cm"] = serde_json::json!(0.56);
        assert!(regressed(&looked, &baseline));
    }

    #[test]
    fn the_report_itself_and_better_reports_pass_and_timings_never_fail() {
        let baseline = baseline_from(&report(), None);
        assert_eq!(baseline.metrics.len(), 11, "{:?}", baseline.metrics);
        assert!(!regressed(&report(), &baseline));
        let mut better = report();
        better["landmarks"]["pants"]["mean_cm"] = serde_json::json!(0.1);
        better["folding"]["success_rate"] = serde_json::json!(1.0);
        assert!(!regressed(&better, &baseline));
        let mut slow = report();
        slow["timing_ms"]["total"]["towel"] = serde_json::json!(3000.0);
        let c = compare(&slow, &baseline);
        assert!(
            !c.regressed && c.table.contains("not checked"),
            "{}",
            c.table
        );
    }

    #[test]
    fn doubled_errors_fail_in_every_category_however_small_they_are() {
        let baseline = baseline_from(&report(), None);
        for c in Category::ALL {
            for stat in ["median_cm", "mean_cm"] {
                let mut worse = report();
                let v = worse["landmarks"][c.as_str()][stat].as_f64().unwrap();
                worse["landmarks"][c.as_str()][stat] = serde_json::json!(2.0 * v);
                let comparison = compare(&worse, &baseline);
                assert!(comparison.regressed, "{c} {stat} doubled passed");
                let name = format!("landmarks.{c}.{stat}");
                assert!(
                    comparison
                        .table
                        .lines()
                        .any(|l| l.starts_with(&name) && l.ends_with("REGRESSED")),
                    "{}",
                    comparison.table
                );
                // A fifth more is within the tolerance.
                worse["landmarks"][c.as_str()][stat] = serde_json::json!(1.2 * v);
                assert!(!regressed(&worse, &baseline), "{c} {stat} +20 % failed");
            }
        }
    }

    #[test]
    fn one_image_or_attempt_in_twenty_lost_fails_and_ten_points_of_folding_fail() {
        let baseline = baseline_from(&report(), None);
        for (path, value) in [
            ("/segmentation/success_rate", 0.95),
            ("/classification/accuracy", 0.90),
            ("/folding/success_rate", 0.85),
            ("/folding/success_rate", 0.80),
        ] {
            let mut worse = report();
            *worse.pointer_mut(path).unwrap() = serde_json::json!(value);
            assert!(regressed(&worse, &baseline), "{path} = {value} passed");
        }
    }

    #[test]
    fn a_missing_metric_fails_and_the_table_says_so() {
        let baseline = baseline_from(&report(), None);
        for path in ["landmarks", "folding", "classification"] {
            let mut missing = report();
            missing.as_object_mut().unwrap().remove(path);
            let c = compare(&missing, &baseline);
            assert!(
                c.regressed && c.table.contains("missing"),
                "{path}: {}",
                c.table
            );
        }
    }

    #[test]
    fn a_tolerance_is_relative_plus_absolute_and_updating_keeps_it() {
        let t = Tolerance {
            relative: 0.25,
            absolute: 0.01,
        };
        assert!((t.of(0.04) - 0.02).abs() < 1e-12);
        let mut baseline = baseline_from(&report(), None);
        baseline.metrics[2].tolerance = Tolerance {
            relative: 1.0,
            absolute: 0.0,
        };
        let again = baseline_from(&report(), Some(&baseline));
        assert_eq!(again.metrics[2].tolerance, baseline.metrics[2].tolerance);
        assert_eq!(again.metrics[3].tolerance, t);
    }
}
