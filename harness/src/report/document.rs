//! The report's content as one document model ([`Block`]s), rendered as Markdown and as one
//! self-contained HTML page: Table 1 (times per stage and category) and Table 2 (landmark
//! displacements in cm) of the paper (Stria et al. 2014, Sec. 4) with the paper's numbers beside
//! ours, the segmentation line, `auto`'s confusion matrix, the fold table, the charts and the
//! gallery.

use std::fmt::Write as _;

use base64::Engine;
use garment::Category;

use super::NamedFile;
use super::model::{
    CategoryFolding, DatasetInfo, FailureCause, FoldRun, FoldingReport, FoldingSummary, GraspTally,
    LookTally, Report,
};
use sim::fold_score::{FoldFault, FoldScores};

/// The paper's Table 2 (cm): median, mean, standard deviation per category.
pub const PAPER_TABLE2: [(Category, [f64; 3]); 4] = [
    (Category::Towel, [0.41, 0.43, 0.23]),
    (Category::Pants, [0.52, 0.69, 1.00]),
    (Category::ShortSleeved, [0.53, 1.07, 1.40]),
    (Category::LongSleeved, [0.59, 1.26, 1.79]),
];

/// The paper's Table 1 (s): contour simplification and matching per category.
pub const PAPER_TABLE1: [(Category, [f64; 2]); 4] = [
    (Category::Towel, [1.33, 0.01]),
    (Category::Pants, [3.95, 0.01]),
    (Category::ShortSleeved, [0.64, 0.03]),
    (Category::LongSleeved, [1.88, 0.03]),
];

/// The paper's segmentation: 153 of 158 correct, 0.87 s on average.
pub const PAPER_SEGMENTATION: (usize, usize, f64) = (153, 158, 0.87);

/// `v` with `digits` decimals, or a dash.
pub fn fmt(v: Option<f64>, digits: usize) -> String {
    v.map_or("–".to_string(), |v| format!("{v:.digits$}"))
}

/// A piece of the report, rendered as Markdown or HTML.
#[derive(Debug)]
pub enum Block {
    Heading(u8, String),
    Paragraph(String),
    List(Vec<String>),
    /// Header row, then rows; the first column is a label.
    Table(Vec<String>, Vec<Vec<String>>),
    /// A picture: its file in the folder (PNG or SVG, by its extension).
    Image(NamedFile),
}

const CATEGORY_COLUMNS: [&str; 5] = ["", "Towel", "Pants", "Short-sleeved", "Long-sleeved"];

/// The report's content, once for both formats.
pub fn blocks(
    report: &Report,
    plots: &[NamedFile],
    gallery: &[NamedFile],
    filmstrips: &[NamedFile],
) -> Vec<Block> {
    let mut b = Vec::new();
    let sc = &report.scenario;
    b.push(Block::Heading(1, format!("foldbench report: {}", sc.name)));
    b.push(Block::Paragraph(format!(
        "Scenario `{}` (seed {}), {} test images ({}); model `{}`; foldbench {}; {} threads, {:.1} images/s.",
        sc.name,
        sc.seed,
        report.samples.len(),
        sc.counts.iter().map(|(c, n)| format!("{n} {c}")).collect::<Vec<_>>().join(", "),
        report.model_hash,
        report.binary_version,
        report.throughput.threads,
        report.throughput.images_per_second
    )));
    let seg = &report.segmentation;
    let (pc, pn, paper_secs) = PAPER_SEGMENTATION;
    let mut line = if seg.images > 0 {
        format!(
            "Segmentation: {} of {} correct (IoU ≥ {}), {:.1} %; mean IoU {:.4}. The paper: {pc} of {pn}, {:.0} %.",
            seg.successes,
            seg.images,
            seg.iou_threshold,
            100.0 * seg.success_rate,
            seg.mean_iou,
            100.0 * pc as f64 / pn as f64
        )
    } else {
        "Segmentation: not scored (no image has a ground-truth region).".to_string()
    };
    if seg.unannotated > 0 {
        line.push_str(&format!(
            " Of {} images without a region, {} segmented.",
            seg.unannotated, seg.unannotated_segmented
        ));
    }
    b.push(Block::Paragraph(line));
    let failures: Vec<String> = seg
        .failures
        .iter()
        .map(|f| {
            format!(
                "segmentation failure: {} {} (IoU {}){}",
                f.category,
                f.label(),
                fmt(f.iou, 3),
                f.error
                    .as_ref()
                    .map(|e| format!(": {e}"))
                    .unwrap_or_default()
            )
        })
        .chain(report.recognition_failures.iter().map(|f| {
            format!(
                "fit failure: {} {}: {}",
                f.category,
                f.label(),
                f.error.clone().unwrap_or_default()
            )
        }))
        .collect();
    if !failures.is_empty() {
        b.push(Block::List(failures));
    }
    if let Some(dataset) = &report.dataset {
        dataset_blocks(&mut b, report, dataset);
    }
    let head: Vec<String> = CATEGORY_COLUMNS.iter().map(|s| s.to_string()).collect();
    let mut rows: Vec<Vec<String>> = [
        "segmentation",
        "contour",
        "simplification",
        "matching",
        "total",
    ]
    .iter()
    .map(|stage| {
        std::iter::once(format!("{stage} (ours, ms)"))
            .chain(Category::ALL.iter().map(|c| {
                fmt(
                    report.timing_ms.get(*stage).and_then(|m| m.get(c)).copied(),
                    2,
                )
            }))
            .collect()
    })
    .collect();
    for (k, label) in ["simplification (paper, s)", "matching (paper, s)"]
        .iter()
        .enumerate()
    {
        rows.push(
            std::iter::once(label.to_string())
                .chain(PAPER_TABLE1.iter().map(|(_, v)| format!("{:.2}", v[k])))
                .collect(),
        );
    }
    rows.push(vec![
        format!("segmentation (paper, s, all categories): {paper_secs:.2}"),
        String::new(),
        String::new(),
        String::new(),
        String::new(),
    ]);
    b.push(Block::Heading(
        2,
        "Table 1: time per stage (median ms; the paper's in seconds)".into(),
    ));
    b.push(Block::Table(head.clone(), rows));
    if has_true_landmarks(report) {
        landmark_blocks(&mut b, report, head);
    } else {
        b.push(Block::Paragraph(
            "No image has labelled landmarks: landmark errors are not scored.".into(),
        ));
    }
    let c = &report.classification;
    b.push(Block::Heading(2, "Classification (auto)".into()));
    b.push(Block::Paragraph(format!(
        "Accuracy {:.1} % of {} images. Rows: true category; columns: auto's answer.",
        100.0 * c.accuracy,
        c.n
    )));
    b.push(Block::Table(
        std::iter::once(String::new())
            .chain(c.labels.iter().cloned())
            .collect(),
        c.labels
            .iter()
            .zip(&c.confusion)
            .map(|(label, row)| {
                std::iter::once(label.clone())
                    .chain(row.iter().map(usize::to_string))
                    .collect()
            })
            .collect(),
    ));
    if let Some(folding) = &report.folding {
        folding_blocks(&mut b, folding, filmstrips);
    }
    b.push(Block::Heading(2, "Plots".into()));
    b.extend(plots.iter().map(|f| Block::Image(f.clone())));
    b.push(Block::Heading(2, "Worst images per category".into()));
    b.extend(gallery.iter().map(|f| Block::Image(f.clone())));
    b
}

/// Whether any image of the report has true landmarks to score against.
fn has_true_landmarks(report: &Report) -> bool {
    report.samples.iter().any(|s| !s.truth_px.is_empty())
}

/// Table 2 (ours beside the paper's) and the per-landmark errors.
fn landmark_blocks(b: &mut Vec<Block>, report: &Report, head: Vec<String>) {
    let mut rows: Vec<Vec<String>> = ["Median", "Mean", "Std. dev."]
        .iter()
        .enumerate()
        .map(|(k, label)| {
            std::iter::once(label.to_string())
                .chain(PAPER_TABLE2.iter().map(|(c, paper)| {
                    let ours = report
                        .landmarks
                        .get(c)
                        .map(|l| [l.all.median_cm, l.all.mean_cm, l.all.std_cm][k]);
                    format!("{} / {:.2}", fmt(ours, 2), paper[k])
                }))
                .collect()
        })
        .collect();
    rows.push(landmarks_scored_row(|c| {
        report.landmarks.get(&c).map(|l| l.all.n)
    }));
    b.push(Block::Heading(
        2,
        "Table 2: landmark displacement (cm), ours / paper".into(),
    ));
    b.push(Block::Table(head, rows));
    b.push(Block::Heading(3, "Per landmark (median / mean cm)".into()));
    b.push(Block::List(
        report
            .landmarks
            .iter()
            .map(|(category, l)| {
                let cells: Vec<String> = l
                    .per_landmark
                    .iter()
                    .map(|(name, e)| format!("{name} {:.2} / {:.2}", e.median_cm, e.mean_cm))
                    .collect();
                format!("{category}: {}", cells.join("; "))
            })
            .collect(),
    ));
}

/// The "landmarks scored" row of a landmark table: each category's count, 0 where none.
fn landmarks_scored_row(count: impl Fn(Category) -> Option<usize>) -> Vec<String> {
    std::iter::once("landmarks scored".to_string())
        .chain(
            Category::ALL
                .iter()
                .map(|&c| count(c).unwrap_or(0).to_string()),
        )
        .collect()
}

/// An external data set's lines: where its truth came from, what was ignored, the landmark
/// errors in pixels and the images that are not spread.
fn dataset_blocks(b: &mut Vec<Block>, report: &Report, dataset: &DatasetInfo) {
    let truth: Vec<String> = dataset
        .truth
        .iter()
        .map(|(kind, n)| format!("{n} against {}", kind.as_str().replace('_', " ")))
        .collect();
    let unmapped: Vec<String> = dataset
        .unmapped_keypoints
        .iter()
        .map(|(name, n)| format!("`{name}` × {n}"))
        .collect();
    b.push(Block::Heading(2, "Data set".into()));
    b.push(Block::Paragraph(format!(
        "{} data set `{}`, keypoints mapped by `{}`; {}. Segmentation scored {}; {} images without labelled landmarks. Keypoints the mapping ignores: {}. {} entries left out; {} images not spread, listed apart.",
        dataset.format,
        dataset.path,
        dataset.mapping,
        dataset
            .cm_per_px
            .map_or("errors in pixels only".to_string(), |k| format!("{k} cm per pixel")),
        if truth.is_empty() { "against nothing".to_string() } else { truth.join(", ") },
        dataset.without_landmarks,
        if unmapped.is_empty() { "none".to_string() } else { unmapped.join(", ") },
        dataset.skipped.len(),
        dataset.not_spread.len(),
    )));
    if !dataset.skipped.is_empty() {
        b.push(Block::List(dataset.skipped.clone()));
    }
    if has_true_landmarks(report) {
        pixel_error_blocks(b, report);
    }
    if !dataset.not_spread.is_empty() {
        b.push(Block::Heading(3, "Not spread (not scored)".into()));
        b.push(Block::List(
            dataset
                .not_spread
                .iter()
                .map(|n| {
                    let r = &n.result;
                    format!(
                        "{} {} ({}): IoU {}, mean error {} px, auto: {}",
                        r.category,
                        r.label(),
                        n.shape,
                        fmt(r.iou, 3),
                        fmt(r.mean_error_px(), 1),
                        r.auto_category
                            .map_or("failed".to_string(), |c| c.to_string())
                    )
                })
                .collect(),
        ));
    }
}

/// The landmark errors of an external data set in pixels.
fn pixel_error_blocks(b: &mut Vec<Block>, report: &Report) {
    let head: Vec<String> = CATEGORY_COLUMNS.iter().map(|s| s.to_string()).collect();
    let stat = |c: &Category, k: usize| {
        fmt(
            report
                .landmarks_px
                .get(c)
                .map(|l| [l.all.median_px, l.all.mean_px, l.all.std_px][k]),
            1,
        )
    };
    let mut rows: Vec<Vec<String>> = ["Median", "Mean", "Std. dev."]
        .iter()
        .enumerate()
        .map(|(k, label)| {
            std::iter::once(label.to_string())
                .chain(Category::ALL.iter().map(|c| stat(c, k)))
                .collect()
        })
        .collect();
    rows.push(landmarks_scored_row(|c| {
        report.landmarks_px.get(&c).map(|l| l.all.n)
    }));
    b.push(Block::Heading(3, "Landmark displacement (px)".into()));
    b.push(Block::Table(head, rows));
}

/// The fold tables (per category: the strict and the IoU success rates beside the paper's; per
/// attempt: every fold's and the sequence's scores and verdict), the failures and the
/// filmstrips.
fn folding_blocks(b: &mut Vec<Block>, folding: &FoldingReport, filmstrips: &[NamedFile]) {
    let pct = |v: f64| format!("{:.0} %", 100.0 * v);
    let of = |s: usize, n: usize, r: f64| format!("{s}/{n} ({})", pct(r));
    let strict = |s: &FoldingSummary, c| {
        per_category(
            s,
            c,
            |s| of(s.successes, s.attempts, s.success_rate),
            |x| of(x.successes, x.attempts, x.success_rate),
        )
    };
    let lenient = |s: &FoldingSummary, c| {
        per_category(
            s,
            c,
            |s| of(s.iou_successes, s.attempts, s.iou_success_rate),
            |x| of(x.iou_successes, x.attempts, x.iou_success_rate),
        )
    };
    let flap_error = |s: &FoldingSummary, c| {
        per_category(
            s,
            c,
            |s| fmt(s.median_flap_error_cm, 2),
            |x| fmt(x.median_flap_error_cm, 2),
        )
    };
    let median_iou = |s: &FoldingSummary, c| {
        per_category(
            s,
            c,
            |s| fmt(s.median_sequence_iou, 3),
            |x| fmt(x.median_sequence_iou, 3),
        )
    };
    let grasps = |s: &FoldingSummary, c| {
        let cell = |g: &GraspTally| format!("{} / {} / {}", g.tried, g.empty, g.slipped);
        per_category(s, c, |s| cell(&s.grasps), |x| cell(&x.grasps))
    };
    let k = &folding.criteria;
    b.push(Block::Heading(
        2,
        format!("Folding ({} split)", folding.split),
    ));
    b.push(Block::Paragraph(format!(
        "Dual-arm g-folds planned from the landmarks and simulated in rapier, each scored against \
         the ideal fold across the line planned from the ground-truth landmarks \
         (`sim/src/fold_score.rs`). A fold succeeds when its flap (the cloth the ideal moves) \
         moved at least {} of its ideal travel, lies at most {} cm from its mirrored place on \
         average, the fixed part moved at most {} cm, and at least {} of the flap's overlap lies \
         on top; an attempt when every fold and the whole sequence do. The lenient score beside \
         it asks a silhouette IoU ≥ {} of every fold and the sequence. The paper's robot folded \
         about {} of real garments. Median fold: flap moved {} of its travel, {} cm from its \
         place, fixed part moved {} cm, IoU {}; median particle distance to the ideal {} cm. One \
         rerun recording per attempt in `folds/`.",
        k.min_flap_moved_fraction,
        k.max_flap_error_cm,
        k.max_fixed_displacement_cm,
        k.min_moved_on_top,
        folding.success_iou,
        pct(folding.paper_success_rate),
        fmt(folding.recognized.median_flap_moved_fraction, 2),
        fmt(folding.recognized.median_flap_error_cm, 2),
        fmt(folding.recognized.median_fixed_displacement_cm, 2),
        fmt(folding.recognized.median_fold_iou, 3),
        fmt(folding.recognized.median_particle_distance_cm, 2),
    )));
    let cats: Vec<Option<Category>> = Category::ALL
        .into_iter()
        .map(Some)
        .chain(std::iter::once(None))
        .collect();
    let row = |label: &str, cell: &dyn Fn(Option<Category>) -> String| -> Vec<String> {
        std::iter::once(label.to_string())
            .chain(cats.iter().map(|&c| cell(c)))
            .collect()
    };
    let r = &folding.recognized;
    let loop_kind = if folding.closed_loop {
        ", closed loop"
    } else {
        ""
    };
    let mut rows = vec![
        row(&format!("Recognised landmarks{loop_kind}"), &|c| {
            strict(r, c)
        }),
        row("Recognised, IoU score", &|c| lenient(r, c)),
        row("Median flap error (cm)", &|c| flap_error(r, c)),
        row("Median sequence IoU", &|c| median_iou(r, c)),
        row("Grasps tried / empty / slipped", &|c| grasps(r, c)),
    ];
    if folding.closed_loop {
        let seen = |s: &FoldingSummary, c| {
            let cell = |t: &LookTally| format!("{} / {} / {}", t.looks, t.done, t.unrecognised);
            per_category(s, c, |s| cell(&s.looks), |x| cell(&x.looks))
        };
        let retries = |s: &FoldingSummary, c| {
            let cell = |t: &LookTally| format!("{} / {}", t.retries, t.retries_won);
            per_category(s, c, |s| cell(&s.looks), |x| cell(&x.looks))
        };
        let corner_error = |s: &FoldingSummary, c| {
            let cell = |t: &LookTally| {
                format!(
                    "{} / {}",
                    fmt(t.median_corner_error_cm, 2),
                    fmt(t.p90_corner_error_cm, 2)
                )
            };
            per_category(s, c, |s| cell(&s.looks), |x| cell(&x.looks))
        };
        rows.push(row("Looks / seen done / unrecognised", &|c| seen(r, c)));
        rows.push(row("Retries tried / won", &|c| retries(r, c)));
        rows.push(row(
            "Folded-state landmark error, median / 90 % (cm)",
            &|c| corner_error(r, c),
        ));
    }
    if let Some(open) = &folding.open_loop {
        rows.push(row("Recognised landmarks, open loop", &|c| strict(open, c)));
        rows.push(row("Open loop, IoU score", &|c| lenient(open, c)));
        rows.push(row("Open loop, median flap error (cm)", &|c| {
            flap_error(open, c)
        }));
    }
    if let Some(gt) = &folding.ground_truth {
        rows.push(row(&format!("Ground-truth landmarks{loop_kind}"), &|c| {
            strict(gt, c)
        }));
        rows.push(row("Ground-truth, IoU score", &|c| lenient(gt, c)));
    }
    rows.push(row("Paper (real robot)", &|c| {
        if c.is_none() {
            pct(folding.paper_success_rate)
        } else {
            "–".to_string()
        }
    }));
    b.push(Block::Table(
        CATEGORY_COLUMNS
            .iter()
            .map(|s| s.to_string())
            .chain(std::iter::once("All".to_string()))
            .collect(),
        rows,
    ));
    b.push(Block::Table(
        [
            "Attempt",
            "Fold",
            "Flap moved",
            "Flap error (cm)",
            "Fixed moved (cm)",
            "On top",
            "IoU",
            "IoU gain",
            "Verdict",
        ]
        .map(String::from)
        .to_vec(),
        folding.runs.iter().flat_map(attempt_rows).collect(),
    ));
    let failures: Vec<String> = folding
        .runs
        .iter()
        .filter(|r| !r.success)
        .map(|r| {
            format!(
                "{} {} ({}): {} — {}{}",
                r.category,
                r.index,
                attempt_kind(r),
                r.cause.map_or("?", FailureCause::as_str),
                r.message.clone().unwrap_or_default(),
                if r.iou_success {
                    " (a success by the IoU score)"
                } else {
                    ""
                }
            )
        })
        .collect();
    if !failures.is_empty() {
        b.push(Block::Paragraph("Failed attempts:".into()));
        b.push(Block::List(failures));
    }
    b.extend(filmstrips.iter().map(|f| Block::Image(f.clone())));
}

/// An attempt's landmarks and loop, in words: "recognized, closed loop"; "recognized, open
/// loop, as the closed loop" for an open-loop attempt that is its closed-loop twin's simulation.
fn attempt_kind(r: &FoldRun) -> String {
    format!(
        "{}, {} loop{}",
        r.landmarks.as_str().replace('_', " "),
        if r.closed_loop { "closed" } else { "open" },
        if r.same_as_closed_loop {
            ", as the closed loop"
        } else {
            ""
        }
    )
}

/// A summary's cell for category `c` (`one` of its scores), or for all (`all`, when none).
fn per_category(
    s: &FoldingSummary,
    c: Option<Category>,
    all: impl Fn(&FoldingSummary) -> String,
    one: impl Fn(&CategoryFolding) -> String,
) -> String {
    match c {
        None => all(s),
        Some(c) => s.categories.get(&c).map_or("–".to_string(), one),
    }
}

/// An attempt's rows of the per-attempt fold table: one per executed fold, then the sequence's
/// with the attempt's verdict by both scores (or one row saying why nothing was folded).
fn attempt_rows(r: &FoldRun) -> Vec<Vec<String>> {
    let attempt = format!("{} {} ({})", r.category, r.index, attempt_kind(r));
    let cells = |fold: &str, s: &FoldScores, fault: Option<FoldFault>| -> Vec<String> {
        vec![
            attempt.clone(),
            fold.to_string(),
            format!("{:.2}", s.flap_moved_fraction),
            format!("{:.2}", s.flap_error_cm),
            format!("{:.2}", s.fixed_displacement_cm),
            fmt(s.moved_on_top, 2),
            format!("{:.3}", s.iou),
            fmt(s.iou_gain, 2),
            fault.map_or("pass", FoldFault::as_str).to_string(),
        ]
    };
    let mut rows: Vec<Vec<String>> = r
        .folds
        .iter()
        .enumerate()
        .map(|(k, f)| {
            let tries = if f.tries > 1 {
                format!(" ({} tries)", f.tries)
            } else {
                String::new()
            };
            cells(&format!("{}. {}{tries}", k + 1, f.name), &f.scores, f.fault)
        })
        .collect();
    let outcome = format!(
        "attempt: {}; IoU score: {}",
        r.cause.map_or("success", FailureCause::as_str),
        if r.iou_success { "success" } else { "failure" }
    );
    match &r.sequence {
        Some(s) => {
            let mut last = cells("sequence", s, r.sequence_fault);
            last[8] = format!("{}; {outcome}", last[8]);
            rows.push(last);
        }
        None => {
            let mut none = vec!["–".to_string(); 9];
            none[0] = attempt;
            none[1] = "not folded".to_string();
            none[8] = outcome;
            rows.push(none);
        }
    }
    rows
}

/// The report as Markdown (images linked by their paths in the folder).
pub fn markdown(blocks: &[Block]) -> String {
    let mut s = String::new();
    for block in blocks {
        match block {
            Block::Heading(level, text) => {
                let _ = writeln!(s, "{} {text}\n", "#".repeat(usize::from(*level)));
            }
            Block::Paragraph(text) => {
                let _ = writeln!(s, "{text}\n");
            }
            Block::List(items) => {
                for item in items {
                    let _ = writeln!(s, "- {item}");
                }
                s.push('\n');
            }
            Block::Table(head, rows) => {
                let _ = writeln!(s, "| {} |", head.join(" | "));
                let _ = writeln!(s, "|{}", "---|".repeat(head.len()));
                for row in rows {
                    let _ = writeln!(s, "| {} |", row.join(" | "));
                }
                s.push('\n');
            }
            Block::Image(file) => {
                let _ = writeln!(s, "![{0}]({0})\n", file.path);
            }
        }
    }
    s
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The report as one self-contained HTML page (images inline).
pub fn html(blocks: &[Block]) -> String {
    let engine = base64::engine::general_purpose::STANDARD;
    let mut s = String::from(
        "<!doctype html><html><head><meta charset=\"utf-8\"><title>foldbench report</title><style>body{font-family:sans-serif;max-width:1300px;margin:2em auto;padding:0 1em}table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:4px 8px;text-align:right}th:first-child,td:first-child{text-align:left}img{max-width:100%}</style></head><body>\n",
    );
    for block in blocks {
        match block {
            Block::Heading(level, text) => {
                let _ = writeln!(s, "<h{level}>{}</h{level}>", escape(text));
            }
            Block::Paragraph(text) => {
                let _ = writeln!(s, "<p>{}</p>", escape(text));
            }
            Block::List(items) => {
                s.push_str("<ul>");
                for item in items {
                    let _ = write!(s, "<li>{}</li>", escape(item));
                }
                s.push_str("</ul>\n");
            }
            Block::Table(head, rows) => {
                s.push_str("<table><tr>");
                for h in head {
                    let _ = write!(s, "<th>{}</th>", escape(h));
                }
                s.push_str("</tr>");
                for row in rows {
                    s.push_str("<tr>");
                    for cell in row {
                        let _ = write!(s, "<td>{}</td>", escape(cell));
                    }
                    s.push_str("</tr>");
                }
                s.push_str("</table>\n");
            }
            Block::Image(file) => {
                let mime = if file.path.ends_with(".svg") {
                    "image/svg+xml"
                } else {
                    "image/png"
                };
                let _ = writeln!(
                    s,
                    "<figure><img alt=\"{0}\" src=\"data:{mime};base64,{1}\"><figcaption>{0}</figcaption></figure>",
                    escape(&file.path),
                    engine.encode(&file.bytes)
                );
            }
        }
    }
    s.push_str("</body></html>\n");
    s
}

/// What a user wants to see after a run: the segmentation and classification line, then one line
/// per category.
pub fn summary_lines(report: &Report) -> Vec<String> {
    let seg = &report.segmentation;
    let segmentation = if seg.images > 0 {
        format!(
            "segmentation {}/{} ({:.1} %)",
            seg.successes,
            seg.images,
            100.0 * seg.success_rate
        )
    } else {
        format!(
            "segmented {}/{} (no regions to score)",
            seg.unannotated_segmented, seg.unannotated
        )
    };
    let c = &report.classification;
    let right: usize = (0..c.confusion.len()).map(|i| c.confusion[i][i]).sum();
    let mut lines = vec![format!(
        "{segmentation}, auto {right}/{} right ({:.1} %), {:.1} images/s",
        c.n,
        100.0 * c.accuracy,
        report.throughput.images_per_second
    )];
    for (c, l) in &report.landmarks {
        lines.push(format!(
            "{c:>14}: median {:.2} cm, mean {:.2} cm, std {:.2} cm over {} landmarks",
            l.all.median_cm, l.all.mean_cm, l.all.std_cm, l.all.n
        ));
    }
    if let Some(f) = &report.folding {
        lines.push(format!(
            "folding from recognised landmarks {}/{} ({:.1} %; by the IoU score {}/{})",
            f.recognized.successes,
            f.recognized.attempts,
            100.0 * f.recognized.success_rate,
            f.recognized.iou_successes,
            f.recognized.attempts,
        ));
    }
    lines
}
