//! The recognizer's closed-curve polygon approximation against the exact optimum
//! (`recognizer::polygon_approximation::exact_closed_curve`) on the paper scenario's test
//! contours at full resolution: each image segmented and traced as `Recognizer::segment` does,
//! N from the default model for the image's category. Offline and slow (minutes on 2 cores), so
//! ignored by default:
//!
//! ```sh
//! FOLDBENCH_DATA=data/paper cargo test -p harness --release --test polygon_gap -- --ignored --nocapture
//! ```
//!
//! `FOLDBENCH_DATA` is the data set folder (default `data/paper` at the workspace root);
//! `FOLDBENCH_GAP_EVERY=K` measures every K-th test sample only. Prints (on stderr) one line
//! per contour and the relative gap (production / exact − 1): median, worst, count, and the
//! exact solver's wall time.

use std::path::PathBuf;
use std::time::Instant;

use harness::dataset::{list_samples, split_dir};
use harness::files::read_rgb;
use rayon::prelude::*;
use recognizer::polygon_approximation::{approximate_closed_curve, exact_closed_curve};
use recognizer::{Model, Recognizer};
use sim::scenario::Split;

/// One contour's comparison.
struct Gap {
    index: usize,
    points: usize,
    vertices: usize,
    production: f64,
    exact: f64,
    starts_searched: usize,
    exact_secs: f64,
}

impl Gap {
    fn relative(&self) -> f64 {
        self.production / self.exact - 1.0
    }
}

#[test]
#[ignore = "offline measurement on a generated data set: minutes"]
fn production_polygon_gap_to_the_exact_optimum_on_paper_test_contours() {
    let data = std::env::var_os("FOLDBENCH_DATA").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../data/paper"),
        PathBuf::from,
    );
    let every: usize = std::env::var("FOLDBENCH_GAP_EVERY")
        .map_or(1, |v| v.parse().expect("FOLDBENCH_GAP_EVERY is a count"));
    let samples = list_samples(&split_dir(&data, Split::Test)).expect("a generated data set");
    let model = Model::default();
    let recognizer = Recognizer::new(model.clone()).expect("the default model is valid");
    let start = Instant::now();
    let mut gaps: Vec<Gap> = samples
        .par_iter()
        .step_by(every)
        .filter_map(|sample| {
            let image = read_rgb(&sample.paths.image).expect("a readable image");
            let segmented = recognizer.segment(&image).ok()?;
            let contour = &segmented.contour;
            let vertices = model.garment(sample.annotation.category).polygon_vertices;
            let production = approximate_closed_curve(contour, &[vertices])?[0].cost;
            let t = Instant::now();
            let exact = exact_closed_curve(contour, vertices)?;
            let gap = Gap {
                index: sample.index,
                points: contour.len(),
                vertices,
                production,
                exact: exact.approximation.cost,
                starts_searched: exact.starts_searched,
                exact_secs: t.elapsed().as_secs_f64(),
            };
            eprintln!(
                "sample {:05} {:?}: L={} N={} production {:.1} exact {:.1} gap {:.4} % ({} starts, {:.1} s)",
                gap.index,
                sample.annotation.category,
                gap.points,
                gap.vertices,
                gap.production,
                gap.exact,
                100.0 * gap.relative(),
                gap.starts_searched,
                gap.exact_secs
            );
            Some(gap)
        })
        .collect();
    assert!(!gaps.is_empty(), "no contour measured");
    for gap in &gaps {
        // The production polygon is a feasible one, so the exact optimum costs no more.
        assert!(
            gap.exact <= gap.production * (1.0 + 1e-9),
            "sample {}: exact {} above production {}",
            gap.index,
            gap.exact,
            gap.production
        );
    }
    gaps.sort_by(|a, b| a.relative().total_cmp(&b.relative()));
    let worst = gaps.last().expect("non-empty");
    let median = gaps[gaps.len() / 2].relative();
    let exact_optimal = gaps.iter().filter(|g| g.relative() <= 1e-9).count();
    let mut secs: Vec<f64> = gaps.iter().map(|g| g.exact_secs).collect();
    secs.sort_by(f64::total_cmp);
    eprintln!(
        "{} contours (L {}–{}): gap median {:.3} %, worst {:.3} % (sample {:05}), production \
         exact on {}; exact solver {:.1} s median, {:.1} s worst per contour, {:.0} s wall in all",
        gaps.len(),
        gaps.iter().map(|g| g.points).min().expect("non-empty"),
        gaps.iter().map(|g| g.points).max().expect("non-empty"),
        100.0 * median,
        100.0 * worst.relative(),
        worst.index,
        exact_optimal,
        secs[secs.len() / 2],
        secs[secs.len() - 1],
        start.elapsed().as_secs_f64()
    );
}
