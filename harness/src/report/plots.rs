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

/// The found landmarks relabelled, among the garment's equivalent labelings (the towel's half
/// turn, a square towel's quarter turns: [`garment::best_labeling`]), to the one closest to the
/// truth, as the errors are measured: each found landmark
/// then sits at its true landmark's index.
fn found_labelled_as_truth(
    category: Category,
    found_px: &[[f64; 2]],
    truth_px: &[[f64; 2]],
) -> Vec<[f64; 2]> {
    if found_px.len() != truth_px.len() {
        return found_px.to_vec();
    }
    let best = garment::best_labeling(category, found_px, truth_px, |p, q| {
        (p[0] - q[0]).hypot(p[1] - q[1])
    });
    let mut labelled = found_px.to_vec();
    for (i, &j) in best.iter().enumerate() {
        labelled[j] = found_px[i];
    }
    labelled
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
                            found_px: found_labelled_as_truth(c, &s.found_px, &s.truth_px),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_towel_found_half_turned_is_relabelled_corner_by_corner_and_shirts_never_are() {
        let truth = [[0.0, 0.0], [10.0, 0.0], [10.0, 20.0], [0.0, 20.0]];
        let found = [[10.1, 20.0], [0.0, 20.2], [0.3, 0.0], [10.0, 0.4]];
        assert_eq!(
            found_labelled_as_truth(Category::Towel, &found, &truth),
            vec![found[2], found[3], found[0], found[1]]
        );
        // Found in the truth's own labelling: unchanged.
        let near: Vec<[f64; 2]> = truth.iter().map(|p| [p[0] + 0.5, p[1]]).collect();
        assert_eq!(
            found_labelled_as_truth(Category::Towel, &near, &truth),
            near
        );
        let shirt: Vec<[f64; 2]> = (0..10).map(|k| [f64::from(k), 0.0]).collect();
        let reversed: Vec<[f64; 2]> = shirt.iter().rev().copied().collect();
        assert_eq!(
            found_labelled_as_truth(Category::LongSleeved, &reversed, &shirt),
            reversed
        );
    }
}
