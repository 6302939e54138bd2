//! The report's charts from its samples: the data each chart of [`crate::charts`] draws.

use garment::Category;

use super::NamedFile;
use super::model::{Report, SampleResult};
use crate::charts::{
    CanonicalData, ErrorHistogramData, LandmarkErrorData, LandmarkSet, LandmarkStat,
    canonical_landmarks_svg, error_histograms_svg, landmark_errors_svg,
};

fn scored(report: &Report, category: Category) -> impl Iterator<Item = &SampleResult> {
    report
        .samples
        .iter()
        .filter(move |s| s.category == category && s.scored())
}

/// `plots/error_histogram.svg`, `plots/canonical_landmarks.svg` (the paper's Fig. 7) and
/// `plots/landmark_errors.svg`.
pub fn charts(report: &Report) -> Vec<NamedFile> {
    let histograms = ErrorHistogramData {
        categories: Category::ALL
            .iter()
            .map(|&c| {
                (
                    c,
                    scored(report, c)
                        .flat_map(|s| s.errors_cm.iter().copied())
                        .collect(),
                )
            })
            .collect(),
    };
    let canonical = CanonicalData {
        categories: Category::ALL
            .iter()
            .map(|&c| {
                (
                    c,
                    scored(report, c)
                        .map(|s| LandmarkSet {
                            truth_px: s.truth_px.clone(),
                            found_px: s.found_px.clone(),
                        })
                        .collect(),
                )
            })
            .collect(),
    };
    let per_landmark = LandmarkErrorData {
        categories: Category::ALL
            .iter()
            .map(|&c| {
                let stats = c
                    .landmark_names()
                    .iter()
                    .map(|name| {
                        report
                            .landmarks
                            .get(&c)
                            .and_then(|l| l.per_landmark.get(*name))
                            .map(|e| LandmarkStat {
                                mean_cm: e.mean_cm,
                                std_cm: e.std_cm,
                                n: e.n,
                            })
                    })
                    .collect();
                (c, stats)
            })
            .collect(),
    };
    [
        (
            "plots/error_histogram.svg",
            error_histograms_svg(&histograms),
        ),
        (
            "plots/canonical_landmarks.svg",
            canonical_landmarks_svg(&canonical),
        ),
        (
            "plots/landmark_errors.svg",
            landmark_errors_svg(&per_landmark),
        ),
    ]
    .into_iter()
    .map(|(path, svg)| NamedFile {
        path: path.to_string(),
        bytes: svg.into_bytes(),
    })
    .collect()
}
