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
/// gallery and `model_text` the model that made the report.
pub fn write(
    out: &Path,
    report: &Report,
    split_dir: &Path,
    model_text: &str,
    extra: &[ExtraFile],
) -> Result<()> {
    let name = out
        .file_name()
        .and_then(|n| n.to_str())
        .with_context(|| format!("{} does not name a report folder", out.display()))?;
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&parent).with_context(|| format!("creating {}", parent.display()))?;
    let staging = tempfile::Builder::new()
        .prefix(&format!(".{name}.staging-"))
        .tempdir_in(&parent)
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
    let md = markdown(
        report,
        &plots.iter().map(|p| p.0).collect::<Vec<_>>(),
        &gallery,
    );
    files::write_atomic(&dir.join("report.md"), md.as_bytes())?;
    let html = html(report, &pngs, &gallery);
    files::write_atomic(&dir.join("report.html"), html.as_bytes())?;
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

/// One row of Table 2: its label and (paper, ours) per category.
type Table2Row = (String, Vec<(f64, Option<f64>)>);

/// Table 2's rows.
fn table2(report: &Report) -> Vec<Table2Row> {
    ["Median", "Mean", "Std. dev."]
        .iter()
        .enumerate()
        .map(|(k, &label)| {
            let cells = PAPER_TABLE2
                .iter()
                .map(|(c, paper)| {
                    let ours = report
                        .landmarks
                        .get(c)
                        .map(|l| [l.all.median_cm, l.all.mean_cm, l.all.std_cm][k]);
                    (paper[k], ours)
                })
                .collect();
            (label.to_string(), cells)
        })
        .collect()
}

/// The report as Markdown.
pub fn markdown(report: &Report, plots: &[&str], gallery: &[(String, Vec<u8>)]) -> String {
    let mut s = String::new();
    let sc = &report.scenario;
    let _ = writeln!(s, "# foldbench report: {}\n", sc.name);
    let _ = writeln!(
        s,
        "Scenario `{}` (seed {}), {} test images ({}); model `{}`; foldbench {}; {} threads, {:.1} images/s.\n",
        sc.name,
        sc.seed,
        report.segmentation.images,
        sc.counts
            .iter()
            .map(|(c, n)| format!("{n} {c}"))
            .collect::<Vec<_>>()
            .join(", "),
        report.model_hash,
        report.binary_version,
        report.throughput.threads,
        report.throughput.images_per_second
    );
    let seg = &report.segmentation;
    let (pc, pn, _) = PAPER_SEGMENTATION;
    let _ = writeln!(
        s,
        "**Segmentation**: {} of {} correct (IoU ≥ {}), {:.1} %; mean IoU {:.4}. The paper: {pc} of {pn}, {:.0} %.\n",
        seg.successes,
        seg.images,
        seg.iou_threshold,
        100.0 * seg.success_rate,
        seg.mean_iou,
        100.0 * pc as f64 / pn as f64
    );
    for f in &seg.failures {
        let _ = writeln!(
            s,
            "- segmentation failure: {} {:05} (IoU {}){}",
            f.category,
            f.index,
            fmt(f.iou, 3),
            f.error
                .as_ref()
                .map(|e| format!(": {e}"))
                .unwrap_or_default()
        );
    }
    for f in &report.recognition_failures {
        let _ = writeln!(
            s,
            "- fit failure: {} {:05}: {}",
            f.category,
            f.index,
            f.error.clone().unwrap_or_default()
        );
    }
    let header = "| | Towel | Pants | Short-sleeved | Long-sleeved |\n|---|---|---|---|---|";
    let _ = writeln!(
        s,
        "\n## Table 1: time per stage (median ms; the paper's in seconds)\n\n{header}"
    );
    for stage in [
        "segmentation",
        "contour",
        "simplification",
        "matching",
        "total",
    ] {
        let row: Vec<String> = Category::ALL
            .iter()
            .map(|c| {
                fmt(
                    report.timing_ms.get(stage).and_then(|m| m.get(c)).copied(),
                    2,
                )
            })
            .collect();
        let _ = writeln!(s, "| {stage} (ours, ms) | {} |", row.join(" | "));
    }
    for (k, label) in ["simplification (paper, s)", "matching (paper, s)"]
        .iter()
        .enumerate()
    {
        let row: Vec<String> = PAPER_TABLE1
            .iter()
            .map(|(_, v)| format!("{:.2}", v[k]))
            .collect();
        let _ = writeln!(s, "| {label} | {} |", row.join(" | "));
    }
    let _ = writeln!(
        s,
        "| segmentation (paper, s, mean of all) | {:.2} | | | |",
        PAPER_SEGMENTATION.2
    );
    let _ = writeln!(
        s,
        "\n## Table 2: landmark displacement (cm), ours / paper\n\n{header}"
    );
    for (label, cells) in table2(report) {
        let row: Vec<String> = cells
            .iter()
            .map(|(p, o)| format!("{} / {p:.2}", fmt(*o, 2)))
            .collect();
        let _ = writeln!(s, "| {label} | {} |", row.join(" | "));
    }
    let n_row: Vec<String> = Category::ALL
        .iter()
        .map(|c| {
            report
                .landmarks
                .get(c)
                .map_or("0".into(), |l| l.all.n.to_string())
        })
        .collect();
    let _ = writeln!(s, "| landmarks scored | {} |", n_row.join(" | "));
    let _ = writeln!(s, "\n### Per landmark (median / mean cm)\n");
    for (category, l) in &report.landmarks {
        let cells: Vec<String> = l
            .per_landmark
            .iter()
            .map(|(name, e)| format!("{name} {:.2} / {:.2}", e.median_cm, e.mean_cm))
            .collect();
        let _ = writeln!(s, "- {category}: {}", cells.join("; "));
    }
    let c = &report.classification;
    let _ = writeln!(
        s,
        "\n## Classification (`auto`)\n\nAccuracy {:.1} % of {} images. Rows: true category; columns: `auto`'s answer.\n",
        100.0 * c.accuracy,
        c.n
    );
    let _ = writeln!(s, "| | {} |", c.labels.join(" | "));
    let _ = writeln!(s, "|---|{}", "---|".repeat(c.labels.len()));
    for (label, row) in c.labels.iter().zip(&c.confusion) {
        let cells: Vec<String> = row.iter().map(usize::to_string).collect();
        let _ = writeln!(s, "| {label} | {} |", cells.join(" | "));
    }
    if let Some(folding) = &report.folding {
        let _ = writeln!(
            s,
            "\n## Folding\n\n```json\n{}\n```",
            serde_json::to_string_pretty(folding).unwrap_or_default()
        );
    }
    let _ = writeln!(s, "\n## Plots\n");
    for p in plots {
        let _ = writeln!(s, "![{p}]({p})");
    }
    let _ = writeln!(s, "\n## Worst images per category\n");
    for (path, _) in gallery {
        let _ = writeln!(s, "![{path}]({path})");
    }
    s
}

/// The report as one self-contained HTML page (the Markdown's content, images inline).
pub fn html(report: &Report, plots: &[(String, Vec<u8>)], gallery: &[(String, Vec<u8>)]) -> String {
    let engine = base64::engine::general_purpose::STANDARD;
    let img = |bytes: &[u8], alt: &str| {
        format!(
            "<img alt=\"{alt}\" style=\"max-width:100%\" src=\"data:image/png;base64,{}\">",
            engine.encode(bytes)
        )
    };
    let mut s = String::from(
        "<!doctype html><html><head><meta charset=\"utf-8\"><title>foldbench report</title><style>body{font-family:sans-serif;max-width:1300px;margin:2em auto;padding:0 1em}table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:4px 8px;text-align:right}th:first-child,td:first-child{text-align:left}</style></head><body>",
    );
    let sc = &report.scenario;
    let _ = write!(
        s,
        "<h1>foldbench report: {}</h1><p>Scenario <code>{}</code> (seed {}), {} test images; model <code>{}</code>; foldbench {}; {} threads, {:.1} images/s.</p>",
        sc.name,
        sc.name,
        sc.seed,
        report.segmentation.images,
        report.model_hash,
        report.binary_version,
        report.throughput.threads,
        report.throughput.images_per_second
    );
    let seg = &report.segmentation;
    let (pc, pn, _) = PAPER_SEGMENTATION;
    let _ = write!(
        s,
        "<p><b>Segmentation</b>: {} of {} correct (IoU ≥ {}), {:.1} %, mean IoU {:.4}. The paper: {pc} of {pn}, {:.0} %.</p>",
        seg.successes,
        seg.images,
        seg.iou_threshold,
        100.0 * seg.success_rate,
        seg.mean_iou,
        100.0 * pc as f64 / pn as f64
    );
    let head =
        "<tr><th></th><th>Towel</th><th>Pants</th><th>Short-sleeved</th><th>Long-sleeved</th></tr>";
    let _ = write!(
        s,
        "<h2>Table 1: time per stage (median ms; the paper's in seconds)</h2><table>{head}"
    );
    for stage in [
        "segmentation",
        "contour",
        "simplification",
        "matching",
        "total",
    ] {
        let _ = write!(s, "<tr><td>{stage} (ours, ms)</td>");
        for c in Category::ALL {
            let _ = write!(
                s,
                "<td>{}</td>",
                fmt(
                    report.timing_ms.get(stage).and_then(|m| m.get(&c)).copied(),
                    2
                )
            );
        }
        s.push_str("</tr>");
    }
    for (k, label) in ["simplification (paper, s)", "matching (paper, s)"]
        .iter()
        .enumerate()
    {
        let _ = write!(s, "<tr><td>{label}</td>");
        for (_, v) in PAPER_TABLE1 {
            let _ = write!(s, "<td>{:.2}</td>", v[k]);
        }
        s.push_str("</tr>");
    }
    let _ = write!(
        s,
        "</table><h2>Table 2: landmark displacement (cm), ours / paper</h2><table>{head}"
    );
    for (label, cells) in table2(report) {
        let _ = write!(s, "<tr><td>{label}</td>");
        for (p, o) in cells {
            let _ = write!(s, "<td>{} / {p:.2}</td>", fmt(o, 2));
        }
        s.push_str("</tr>");
    }
    let c = &report.classification;
    let _ = write!(
        s,
        "</table><h2>Classification (auto)</h2><p>Accuracy {:.1} % of {} images (rows: true category, columns: answer).</p><table><tr><th></th>",
        100.0 * c.accuracy,
        c.n
    );
    for l in &c.labels {
        let _ = write!(s, "<th>{l}</th>");
    }
    s.push_str("</tr>");
    for (label, row) in c.labels.iter().zip(&c.confusion) {
        let _ = write!(s, "<tr><td>{label}</td>");
        for v in row {
            let _ = write!(s, "<td>{v}</td>");
        }
        s.push_str("</tr>");
    }
    s.push_str("</table>");
    if let Some(folding) = &report.folding {
        let _ = write!(
            s,
            "<h2>Folding</h2><pre>{}</pre>",
            serde_json::to_string_pretty(folding).unwrap_or_default()
        );
    }
    s.push_str("<h2>Plots</h2>");
    for (path, bytes) in plots {
        s.push_str(&img(bytes, path));
    }
    s.push_str("<h2>Worst images per category</h2>");
    for (path, bytes) in gallery {
        let _ = write!(s, "<p>{path}</p>{}", img(bytes, path));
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
