//! The report folder of an evaluation: `report.json`, `report.md`, a self-contained
//! `report.html` (images embedded), `plots/*.png` and `gallery/*.png`.
//!
//! Tables follow the paper (Stria et al. 2014, Sec. 4): Table 1 (times per stage and category),
//! Table 2 (landmark displacements in cm), the segmentation line, with the paper's numbers beside
//! ours; then the `auto` confusion matrix. Plots: the error histogram per category, a Fig. 7-like
//! plot (every test sample's found and true landmarks mapped into the canonical garment by the
//! similarity transform that best aligns its true landmarks), and per-landmark error bars. The
//! gallery holds the five worst images per category as Fig. 2-like overlays with the true
//! landmarks in red.
//!
//! The folder is written whole into a staging folder beside it and then swapped in, so a re-run
//! replaces the old report and an interrupted one leaves it untouched.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use base64::Engine;
use garment::Category;
use recognizer::{CategoryChoice, Recognizer};

use crate::dataset::SamplePaths;
use crate::evaluate::{Report, SampleResult};
use crate::files;
use crate::plot::{self, Item, Panel};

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

/// Images per category in the gallery.
pub const GALLERY_SIZE: usize = 5;

/// A file to write into the report folder besides the report's own.
pub type ExtraFile = (String, Vec<u8>);

/// Writes the report folder `out` (replacing it); `split_dir` holds the test images for the
/// gallery and `model_text` the model that made the report. `extra` files are written into it
/// and `folders` (name, path on the same file system) moved into it.
pub fn write(
    out: &Path,
    report: &Report,
    split_dir: &Path,
    model_text: &str,
    extra: &[ExtraFile],
    folders: &[(String, PathBuf)],
) -> Result<()> {
    let name = out
        .file_name()
        .and_then(|n| n.to_str())
        .with_context(|| format!("{} does not name a report folder", out.display()))?;
    let parent = files::folder_of(out);
    std::fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display()))?;
    let staging = tempfile::Builder::new()
        .prefix(&format!(".{name}.staging-"))
        .tempdir_in(parent)
        .with_context(|| format!("creating a staging folder in {}", parent.display()))?;
    let dir = staging.path();
    files::write_json(&dir.join("report.json"), report)?;
    let plots = [
        ("plots/error_histogram.png", error_histograms(report)),
        ("plots/canonical_landmarks.png", canonical_plot(report)),
        ("plots/landmark_errors.png", landmark_error_bars(report)),
    ];
    let mut pngs: Vec<(String, Vec<u8>)> = Vec::new();
    for (path, image) in &plots {
        let bytes = files::png_bytes(&image::DynamicImage::ImageRgb8(image.clone()))?;
        files::write_atomic(&dir.join(path), &bytes)?;
        pngs.push((path.to_string(), bytes));
    }
    let gallery = gallery(report, split_dir, model_text)?;
    for (path, bytes) in &gallery {
        files::write_atomic(&dir.join(path), bytes)?;
    }
    for (path, bytes) in extra {
        files::write_atomic(&dir.join(path), bytes)?;
    }
    for (name, from) in folders {
        std::fs::rename(from, dir.join(name))
            .with_context(|| format!("moving {} into the report as {name}", from.display()))?;
    }
    let filmstrips: Vec<(String, Vec<u8>)> = extra
        .iter()
        .filter(|(path, _)| path.starts_with("filmstrips/"))
        .cloned()
        .collect();
    let content = blocks(report, &pngs, &gallery, &filmstrips);
    files::write_atomic(&dir.join("report.md"), markdown(&content).as_bytes())?;
    files::write_atomic(&dir.join("report.html"), html(&content).as_bytes())?;
    swap_in(staging.keep(), out)
}

/// Moves the finished folder to `out`, the old one (if any) out of the way first.
fn swap_in(finished: PathBuf, out: &Path) -> Result<()> {
    if out.exists() {
        let old = out.with_file_name(format!(
            ".{}.old-{}",
            out.file_name().and_then(|n| n.to_str()).unwrap_or("report"),
            std::process::id()
        ));
        std::fs::rename(out, &old)
            .with_context(|| format!("moving the old {} aside", out.display()))?;
        std::fs::rename(&finished, out)
            .with_context(|| format!("moving the new report to {}", out.display()))?;
        std::fs::remove_dir_all(&old).with_context(|| format!("removing {}", old.display()))?;
    } else {
        std::fs::rename(&finished, out)
            .with_context(|| format!("moving the new report to {}", out.display()))?;
    }
    Ok(())
}

fn fmt(v: Option<f64>, digits: usize) -> String {
    v.map_or("–".to_string(), |v| format!("{v:.digits$}"))
}

/// A piece of the report, rendered as Markdown or HTML.
#[derive(Debug)]
enum Block {
    Heading(u8, String),
    Paragraph(String),
    List(Vec<String>),
    /// Header row, then rows; the first column is a label.
    Table(Vec<String>, Vec<Vec<String>>),
    /// An image: its path in the folder and its PNG bytes.
    Image(String, Vec<u8>),
}

const CATEGORY_COLUMNS: [&str; 5] = ["", "Towel", "Pants", "Short-sleeved", "Long-sleeved"];

/// The report's content, once for both formats.
fn blocks(
    report: &Report,
    plots: &[(String, Vec<u8>)],
    gallery: &[(String, Vec<u8>)],
    filmstrips: &[(String, Vec<u8>)],
) -> Vec<Block> {
    let mut b = Vec::new();
    let sc = &report.scenario;
    b.push(Block::Heading(1, format!("foldbench report: {}", sc.name)));
    b.push(Block::Paragraph(format!(
        "Scenario `{}` (seed {}), {} test images ({}); model `{}`; foldbench {}; {} threads, {:.1} images/s.",
        sc.name,
        sc.seed,
        report.segmentation.images,
        sc.counts.iter().map(|(c, n)| format!("{n} {c}")).collect::<Vec<_>>().join(", "),
        report.model_hash,
        report.binary_version,
        report.throughput.threads,
        report.throughput.images_per_second
    )));
    let seg = &report.segmentation;
    let (pc, pn, paper_secs) = PAPER_SEGMENTATION;
    b.push(Block::Paragraph(format!(
        "Segmentation: {} of {} correct (IoU ≥ {}), {:.1} %; mean IoU {:.4}. The paper: {pc} of {pn}, {:.0} %.",
        seg.successes,
        seg.images,
        seg.iou_threshold,
        100.0 * seg.success_rate,
        seg.mean_iou,
        100.0 * pc as f64 / pn as f64
    )));
    let failures: Vec<String> = seg
        .failures
        .iter()
        .map(|f| {
            format!(
                "segmentation failure: {} {:05} (IoU {}){}",
                f.category,
                f.index,
                fmt(f.iou, 3),
                f.error
                    .as_ref()
                    .map(|e| format!(": {e}"))
                    .unwrap_or_default()
            )
        })
        .chain(report.recognition_failures.iter().map(|f| {
            format!(
                "fit failure: {} {:05}: {}",
                f.category,
                f.index,
                f.error.clone().unwrap_or_default()
            )
        }))
        .collect();
    if !failures.is_empty() {
        b.push(Block::List(failures));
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
    rows.push(
        std::iter::once("landmarks scored".to_string())
            .chain(Category::ALL.iter().map(|c| {
                report
                    .landmarks
                    .get(c)
                    .map_or("0".into(), |l| l.all.n.to_string())
            }))
            .collect(),
    );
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
    b.extend(
        plots
            .iter()
            .map(|(p, bytes)| Block::Image(p.clone(), bytes.clone())),
    );
    b.push(Block::Heading(2, "Worst images per category".into()));
    b.extend(
        gallery
            .iter()
            .map(|(p, bytes)| Block::Image(p.clone(), bytes.clone())),
    );
    b
}

/// The fold table beside the paper's success rate, the failure causes and the filmstrips.
fn folding_blocks(
    b: &mut Vec<Block>,
    folding: &crate::fold_cmd::FoldingReport,
    filmstrips: &[(String, Vec<u8>)],
) {
    let pct = |v: f64| format!("{:.0} %", 100.0 * v);
    let rate = |s: &crate::fold_cmd::FoldingSummary, c: Option<Category>| -> String {
        match c {
            None => format!("{}/{} ({})", s.successes, s.attempts, pct(s.success_rate)),
            Some(c) => s.categories.get(&c).map_or("–".to_string(), |x| {
                format!("{}/{} ({})", x.successes, x.attempts, pct(x.success_rate))
            }),
        }
    };
    let median_iou = |s: &crate::fold_cmd::FoldingSummary, c: Option<Category>| -> String {
        match c {
            None => fmt(s.median_sequence_iou, 3),
            Some(c) => fmt(s.categories.get(&c).and_then(|x| x.median_sequence_iou), 3),
        }
    };
    b.push(Block::Heading(2, "Folding".into()));
    b.push(Block::Paragraph(format!(
        "Dual-arm g-folds planned from the landmarks and simulated in rapier. A fold succeeds \
         when its top-view silhouette reaches IoU ≥ {} against the ideal fold across the line \
         planned from the ground-truth landmarks; an attempt when every fold and the whole \
         sequence do. The paper's robot folded about {} of real garments. Median fold IoU {}; \
         median particle distance to the ideal {} cm. One rerun recording per attempt in \
         `folds/`.",
        folding.success_iou,
        pct(folding.paper_success_rate),
        fmt(folding.recognized.median_fold_iou, 3),
        fmt(folding.recognized.median_particle_distance_cm, 2),
    )));
    let cats: Vec<Option<Category>> = Category::ALL
        .into_iter()
        .map(Some)
        .chain(std::iter::once(None))
        .collect();
    let mut rows = vec![
        std::iter::once("Recognised landmarks".to_string())
            .chain(cats.iter().map(|&c| rate(&folding.recognized, c)))
            .collect::<Vec<_>>(),
        std::iter::once("Median sequence IoU".to_string())
            .chain(cats.iter().map(|&c| median_iou(&folding.recognized, c)))
            .collect(),
    ];
    if let Some(gt) = &folding.ground_truth {
        rows.push(
            std::iter::once("Ground-truth landmarks".to_string())
                .chain(cats.iter().map(|&c| rate(gt, c)))
                .collect(),
        );
    }
    rows.push(
        std::iter::once("Paper (real robot)".to_string())
            .chain(cats.iter().map(|&c| {
                if c.is_none() {
                    pct(folding.paper_success_rate)
                } else {
                    "–".to_string()
                }
            }))
            .collect(),
    );
    b.push(Block::Table(
        CATEGORY_COLUMNS
            .iter()
            .map(|s| s.to_string())
            .chain(std::iter::once("All".to_string()))
            .collect(),
        rows,
    ));
    let failures: Vec<String> = folding
        .runs
        .iter()
        .filter(|r| !r.success)
        .map(|r| {
            format!(
                "{} {} ({}): {} — {}",
                r.category,
                r.index,
                r.landmarks.as_str().replace('_', " "),
                r.cause.map_or("?", crate::fold_cmd::FailureCause::as_str),
                r.message.clone().unwrap_or_default()
            )
        })
        .collect();
    if !failures.is_empty() {
        b.push(Block::Paragraph("Failed attempts:".into()));
        b.push(Block::List(failures));
    }
    b.extend(
        filmstrips
            .iter()
            .map(|(p, bytes)| Block::Image(p.clone(), bytes.clone())),
    );
}

/// The report as Markdown (images linked by their paths in the folder).
fn markdown(blocks: &[Block]) -> String {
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
            Block::Image(path, _) => {
                let _ = writeln!(s, "![{path}]({path})\n");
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
fn html(blocks: &[Block]) -> String {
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
            Block::Image(path, bytes) => {
                let _ = writeln!(
                    s,
                    "<figure><img alt=\"{path}\" src=\"data:image/png;base64,{}\"><figcaption>{path}</figcaption></figure>",
                    engine.encode(bytes)
                );
            }
        }
    }
    s.push_str("</body></html>\n");
    s
}

/// One line per category on stderr: what a user wants to see after a run.
pub fn print_summary(report: &Report) {
    let seg = &report.segmentation;
    eprintln!(
        "segmentation {}/{} ({:.1} %), auto accuracy {:.1} %, {:.1} images/s",
        seg.successes,
        seg.images,
        100.0 * seg.success_rate,
        100.0 * report.classification.accuracy,
        report.throughput.images_per_second
    );
    for (c, l) in &report.landmarks {
        eprintln!(
            "{c:>14}: median {:.2} cm, mean {:.2} cm, std {:.2} cm over {} landmarks",
            l.all.median_cm, l.all.mean_cm, l.all.std_cm, l.all.n
        );
    }
}

fn scored(report: &Report, category: Category) -> impl Iterator<Item = &SampleResult> {
    report
        .samples
        .iter()
        .filter(move |s| s.category == category && s.scored())
}

fn error_histograms(report: &Report) -> image::RgbImage {
    const BIN_CM: f64 = 0.05;
    let panels: Vec<Panel> = Category::ALL
        .iter()
        .map(|&c| {
            let errors: Vec<f64> = scored(report, c)
                .flat_map(|s| s.errors_cm.iter().copied())
                .collect();
            let top = errors.iter().copied().fold(1.0, f64::max).min(5.0);
            let bins = (top / BIN_CM).ceil() as usize;
            let bins = bins.max(1);
            let mut counts = vec![0usize; bins];
            for e in &errors {
                counts[((e / BIN_CM) as usize).min(bins - 1)] += 1;
            }
            let mut panel = Panel::new(
                format!("{c}: landmark errors"),
                [0.0, bins as f64 * BIN_CM],
                [
                    0.0,
                    counts.iter().copied().max().unwrap_or(1).max(1) as f64 * 1.1,
                ],
            );
            panel.x_label = "error on the table (cm; the last bin holds the rest)".into();
            panel.y_label = "landmarks".into();
            panel.items.push(Item::Bars {
                bars: counts
                    .iter()
                    .enumerate()
                    .map(|(b, &n)| (b as f64 * BIN_CM, (b + 1) as f64 * BIN_CM * 0.999, n as f64))
                    .collect(),
                colour: plot::BLUE,
            });
            panel
        })
        .collect();
    plot::render(&panels, 2, 640, 360)
}

fn landmark_error_bars(report: &Report) -> image::RgbImage {
    let panels: Vec<Panel> = Category::ALL
        .iter()
        .map(|&c| {
            let names = c.landmark_names();
            let stats: Vec<(f64, f64)> = names
                .iter()
                .map(|n| {
                    report
                        .landmarks
                        .get(&c)
                        .and_then(|l| l.per_landmark.get(*n))
                        .map_or((0.0, 0.0), |e| (e.mean_cm, e.std_cm))
                })
                .collect();
            let top = stats.iter().map(|(m, s)| m + s).fold(0.5, f64::max);
            let mut panel = Panel::new(
                format!("{c}: mean error per landmark, +-1 std"),
                [-0.5, names.len() as f64 - 0.5],
                [0.0, top * 1.15],
            );
            panel.y_label = "cm".into();
            panel.x_label = "landmark (numbered clockwise, see labels)".into();
            panel.items.push(Item::ErrorBars {
                bars: stats
                    .iter()
                    .enumerate()
                    .map(|(i, &(m, s))| (i as f64, m, s))
                    .collect(),
                width: 0.6,
                colour: plot::ORANGE,
            });
            for (i, n) in names.iter().enumerate() {
                panel.items.push(Item::Label {
                    at: [i as f64 - 0.3, top * (1.1 - 0.05 * (i % 2) as f64)],
                    text: n
                        .split('_')
                        .map(|w| &w[..w.len().min(4)])
                        .collect::<Vec<_>>()
                        .join("_"),
                });
            }
            panel
        })
        .collect();
    plot::render(&panels, 2, 640, 360)
}

/// The similarity transform (rotation, scale, translation; no reflection) that best maps
/// `from` onto `to` in least squares: z ↦ a (z − f̄) + t̄ with a complex.
fn similarity(from: &[[f64; 2]], to: &[[f64; 2]]) -> impl Fn([f64; 2]) -> [f64; 2] + use<> {
    let n = from.len() as f64;
    let mean = |p: &[[f64; 2]]| {
        [
            p.iter().map(|q| q[0]).sum::<f64>() / n,
            p.iter().map(|q| q[1]).sum::<f64>() / n,
        ]
    };
    let (fm, tm) = (mean(from), mean(to));
    let (mut re, mut im, mut norm) = (0.0, 0.0, 0.0);
    for (f, t) in from.iter().zip(to) {
        let (fx, fy) = (f[0] - fm[0], f[1] - fm[1]);
        let (tx, ty) = (t[0] - tm[0], t[1] - tm[1]);
        // conj(f) · t
        re += fx * tx + fy * ty;
        im += fx * ty - fy * tx;
        norm += fx * fx + fy * fy;
    }
    let (a, b) = if norm > 0.0 {
        (re / norm, im / norm)
    } else {
        (1.0, 0.0)
    };
    move |p: [f64; 2]| {
        let (x, y) = (p[0] - fm[0], p[1] - fm[1]);
        [a * x - b * y + tm[0], b * x + a * y + tm[1]]
    }
}

/// The canonical shape of a category: the mean of the true landmark sets after aligning each to
/// the running mean (generalised Procrustes, a few rounds), scaled to unit RMS radius.
fn canonical_shape(shapes: &[Vec<[f64; 2]>]) -> Vec<[f64; 2]> {
    let normalise = |s: &[[f64; 2]]| -> Vec<[f64; 2]> {
        let n = s.len() as f64;
        let c = [
            s.iter().map(|p| p[0]).sum::<f64>() / n,
            s.iter().map(|p| p[1]).sum::<f64>() / n,
        ];
        let r = (s
            .iter()
            .map(|p| (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2))
            .sum::<f64>()
            / n)
            .sqrt()
            .max(1e-12);
        s.iter()
            .map(|p| [(p[0] - c[0]) / r, (p[1] - c[1]) / r])
            .collect()
    };
    let mut mean = normalise(&shapes[0]);
    for _ in 0..5 {
        let mut sum = vec![[0.0; 2]; mean.len()];
        for s in shapes {
            let t = similarity(s, &mean);
            for (acc, p) in sum.iter_mut().zip(s) {
                let q = t(*p);
                acc[0] += q[0];
                acc[1] += q[1];
            }
        }
        mean = normalise(&sum);
    }
    mean
}

fn canonical_plot(report: &Report) -> image::RgbImage {
    let panels: Vec<Panel> = Category::ALL
        .iter()
        .map(|&c| {
            let samples: Vec<&SampleResult> = scored(report, c).collect();
            let mut panel = Panel::new(
                format!("{c}: found (green), true (red)"),
                [-2.0, 2.0],
                [-2.0, 2.0],
            );
            panel.y_down = true;
            panel.equal_axes = true;
            if samples.is_empty() {
                return panel;
            }
            let truths: Vec<Vec<[f64; 2]>> = samples.iter().map(|s| s.truth_px.clone()).collect();
            let canonical = canonical_shape(&truths);
            panel.items.push(Item::Line {
                points: canonical.clone(),
                colour: plot::GREY,
                closed: true,
            });
            let (mut found, mut truth) = (Vec::new(), Vec::new());
            for s in &samples {
                let t = similarity(&s.truth_px, &canonical);
                truth.extend(s.truth_px.iter().map(|&p| t(p)));
                found.extend(s.found_px.iter().map(|&p| t(p)));
            }
            panel.items.push(Item::Points {
                points: truth,
                colour: plot::RED,
                radius: 2.0,
            });
            panel.items.push(Item::Points {
                points: found,
                colour: plot::GREEN,
                radius: 1.5,
            });
            panel
        })
        .collect();
    plot::render(&panels, 2, 560, 560)
}

/// The worst [`GALLERY_SIZE`] images per category (failures first, then by mean error) as
/// overlays: Fig. 2 from a fresh recognition, true landmarks as red dots.
fn gallery(report: &Report, split_dir: &Path, model_text: &str) -> Result<Vec<(String, Vec<u8>)>> {
    let model = recognizer::Model::from_json(model_text).context("reading the model")?;
    let recognizer = Recognizer::new(model).context("the model is invalid")?;
    let mut out = Vec::new();
    for category in Category::ALL {
        let mut samples: Vec<&SampleResult> = report
            .samples
            .iter()
            .filter(|s| s.category == category)
            .collect();
        samples.sort_by(|a, b| {
            let key = |s: &SampleResult| {
                if s.scored() {
                    s.mean_error_cm().unwrap_or(f64::INFINITY)
                } else {
                    f64::INFINITY
                }
            };
            key(b).total_cmp(&key(a)).then(a.index.cmp(&b.index))
        });
        for (rank, s) in samples.iter().take(GALLERY_SIZE).enumerate() {
            let paths = SamplePaths::new(split_dir, s.index);
            let image = files::read_rgb(&paths.image)?;
            let mut picture = match recognizer.recognize(&image, CategoryChoice::Known(category)) {
                Ok(r) => crate::overlay::draw(&image, &r),
                Err(_) => image.clone(),
            };
            crate::overlay::mark(&mut picture, &s.truth_px, [230, 0, 0]);
            let caption = match s.mean_error_cm() {
                Some(e) if s.scored() => format!(
                    "{category} {:05}: mean error {e:.2} cm, IoU {}",
                    s.index,
                    fmt(s.iou, 3)
                ),
                _ => format!(
                    "{category} {:05}: failed ({}), IoU {}",
                    s.index,
                    s.error.clone().unwrap_or_else(|| "segmentation".into()),
                    fmt(s.iou, 3)
                ),
            };
            plot::draw_text(&mut picture, 12, 12, &caption, [255, 255, 255], 2, 1);
            let shrunk = crate::overlay::contact_sheet(&[picture], 1, 2).expect("one image");
            let bytes = files::png_bytes(&image::DynamicImage::ImageRgb8(shrunk))?;
            out.push((format!("gallery/{category}_{}.png", rank + 1), bytes));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn similarity_recovers_a_known_transform_and_procrustes_ignores_pose() {
        // Rotate by 30°, scale by 2, move by (5, −3): the fit maps the points exactly.
        let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let from = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 2.0], [0.0, 2.0]];
        let to: Vec<[f64; 2]> = from
            .iter()
            .map(|p| {
                [
                    2.0 * (c * p[0] - s * p[1]) + 5.0,
                    2.0 * (s * p[0] + c * p[1]) - 3.0,
                ]
            })
            .collect();
        let t = similarity(&from, &to);
        for (f, q) in from.iter().zip(&to) {
            let p = t(*f);
            assert!((p[0] - q[0]).abs() < 1e-12 && (p[1] - q[1]).abs() < 1e-12);
        }
        // The canonical shape of two poses of one shape is that shape, normalised.
        let canonical = canonical_shape(&[from.clone(), to]);
        let direct = canonical_shape(&[from]);
        let back = similarity(&canonical, &direct);
        for (p, q) in canonical.iter().zip(&direct) {
            let r = back(*p);
            assert!((r[0] - q[0]).abs() < 1e-9 && (r[1] - q[1]).abs() < 1e-9);
        }
    }
}
