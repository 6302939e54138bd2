//! `foldbench generate` and `foldbench merge`: simulated data sets on disk.
//!
//! Layout: `DIR/{train,test}/{images,masks,annotations}/NNNNN.{png,png,json}` and
//! `DIR/{train,test}/coco.json`. A sample's files are written atomically, the annotation last,
//! so an annotation on disk means a finished sample: re-running skips those (resume). With
//! `--shard I/N` only the samples whose index is I modulo N are made, and their COCO file is
//! `coco.shard-I-of-N.json`; `merge` joins the shards' files into `coco.json`.
//!
//! Every sample depends only on (scenario seed, split, index), so the files are identical
//! whatever the thread count or sharding.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use garment::Category;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;
use sim::sample::{Annotation, Sample, SampleError, generate_sample};
use sim::scenario::{Scenario, Split};

use crate::coco::{self, Coco};
use crate::dataset::{SamplePaths, read_annotation};
use crate::files;

/// The scenario used when none is given (the README's main job).
pub const DEFAULT_SCENARIO: &str = include_str!("../scenarios/paper.toml");

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (TOML); the embedded `scenarios/paper.toml` when omitted.
    pub scenario: Option<PathBuf>,
    /// Output folder of the data set.
    #[arg(long, required_unless_present = "preview")]
    pub out: Option<PathBuf>,
    /// Generate only part I of N (0-based), for array jobs; `merge` joins the parts.
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<Shard>,
    /// Worker threads (default: `RAYON_NUM_THREADS`, else the number of cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Write one sample per category and a contact sheet to this folder instead.
    #[arg(long, conflicts_with_all = ["out", "shard"])]
    pub preview: Option<PathBuf>,
}

/// Part `index` of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    fn owns(&self, sample: usize) -> bool {
        sample % self.count == self.index
    }

    fn suffix(&self) -> String {
        format!("shard-{}-of-{}", self.index, self.count)
    }
}

fn parse_shard(text: &str) -> Result<Shard, String> {
    let (i, n) = text
        .split_once('/')
        .ok_or_else(|| format!("`{text}` is not I/N"))?;
    let index: usize = i
        .trim()
        .parse()
        .map_err(|_| format!("`{i}` is not a number"))?;
    let count: usize = n
        .trim()
        .parse()
        .map_err(|_| format!("`{n}` is not a number"))?;
    if count == 0 || index >= count {
        return Err(format!("shard {index}/{count}: need 0 ≤ I < N"));
    }
    Ok(Shard { index, count })
}

/// Reads and validates a scenario file, or the embedded default.
pub fn load_scenario(path: Option<&Path>) -> Result<Scenario> {
    match path {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading scenario {}", path.display()))?;
            Scenario::from_toml(&text).with_context(|| format!("scenario {}", path.display()))
        }
        None => Scenario::from_toml(DEFAULT_SCENARIO).context("the embedded scenario"),
    }
}

/// A progress bar over `len` `items` with `prefix` before it.
pub fn progress_bar(len: usize, items: &str, prefix: String) -> ProgressBar {
    let bar = ProgressBar::new(len as u64).with_style(
        ProgressStyle::with_template(&format!(
            "{{prefix}} [{{bar:40}}] {{pos}}/{{len}} {items}, {{elapsed}} elapsed, eta {{eta}}"
        ))
        .expect("a valid template")
        .progress_chars("=> "),
    );
    bar.set_prefix(prefix);
    bar
}

/// A pool of `threads` workers (default: `RAYON_NUM_THREADS`, else the number of cores).
pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .context("starting the worker threads")
}

/// A split's folder.
pub fn split_dir(out: &Path, split: Split) -> PathBuf {
    out.join(split.name())
}

fn write_sample(paths: &SamplePaths, sample: &Sample) -> Result<()> {
    files::write_png(&paths.image, &sample.image)?;
    files::write_atomic(
        &paths.mask,
        &files::png_bytes(&image::DynamicImage::ImageLuma8(sample.mask.clone()))?,
    )?;
    files::write_json(&paths.annotation, &sample.annotation)
}

/// What happened to one sample.
enum Outcome {
    Generated { rejected: usize, secs: f64 },
    Skipped,
    Failed(String),
}

#[derive(Debug, Serialize)]
pub struct Failure {
    split: Split,
    index: usize,
    reason: String,
}

#[derive(Debug, Serialize)]
struct SplitSummary {
    requested: usize,
    generated: usize,
    skipped_existing: usize,
    failed: usize,
    /// Attempts rejected (unhealthy physics, garment off the view) before samples were accepted.
    rejected_attempts: usize,
}

#[derive(Debug, Serialize)]
pub struct Summary {
    scenario: String,
    seed: u64,
    shard: Option<Shard>,
    threads: usize,
    splits: std::collections::BTreeMap<Split, SplitSummary>,
    pub failures: Vec<Failure>,
    wall_secs: f64,
    /// Median seconds per generated sample, one worker.
    median_sample_secs: Option<f64>,
    /// Median particles and simulated steps over the split's samples on disk.
    median_particles: Option<f64>,
    median_steps: Option<f64>,
}

pub fn run(args: &Args) -> Result<()> {
    let scenario = load_scenario(args.scenario.as_deref())?;
    let pool = thread_pool(args.threads)?;
    if let Some(dir) = &args.preview {
        return pool.install(|| preview(&scenario, dir));
    }
    let out = args
        .out
        .as_deref()
        .expect("clap requires --out without --preview");
    let summary = pool.install(|| generate(&scenario, out, args.shard))?;
    let text = serde_json::to_string_pretty(&summary).context("serialising the summary")?;
    #[allow(clippy::print_stdout)]
    {
        println!("{text}");
    }
    if !summary.failures.is_empty() {
        eprintln!(
            "warning: {} samples could not be generated (listed under `failures`)",
            summary.failures.len()
        );
    }
    Ok(())
}

/// Generates (resuming) the scenario's samples into `out`, writing the COCO files; returns the
/// summary.
pub fn generate(scenario: &Scenario, out: &Path, shard: Option<Shard>) -> Result<Summary> {
    let start = Instant::now();
    let jobs: Vec<(Split, usize, Category)> = Split::ALL
        .into_iter()
        .flat_map(|split| scenario.samples(split).map(move |(i, c)| (split, i, c)))
        .filter(|(_, i, _)| shard.is_none_or(|s| s.owns(*i)))
        .collect();
    let bar = progress_bar(
        jobs.len(),
        "samples",
        format!("generating {}", scenario.name),
    );
    let outcomes: Vec<Result<Outcome>> = jobs
        .par_iter()
        .map(|&(split, index, category)| {
            let result = generate_one(scenario, out, split, index, category);
            bar.inc(1);
            result
        })
        .collect();
    bar.finish_and_clear();
    let mut splits = std::collections::BTreeMap::new();
    let mut failures = Vec::new();
    let mut sample_secs = Vec::new();
    for (&(split, index, _), outcome) in jobs.iter().zip(outcomes) {
        let s = splits.entry(split).or_insert(SplitSummary {
            requested: 0,
            generated: 0,
            skipped_existing: 0,
            failed: 0,
            rejected_attempts: 0,
        });
        s.requested += 1;
        match outcome? {
            Outcome::Generated { rejected, secs } => {
                s.generated += 1;
                s.rejected_attempts += rejected;
                sample_secs.push(secs);
            }
            Outcome::Skipped => s.skipped_existing += 1,
            Outcome::Failed(reason) => {
                s.failed += 1;
                failures.push(Failure {
                    split,
                    index,
                    reason,
                });
            }
        }
    }
    let mut particles = Vec::new();
    let mut steps = Vec::new();
    for split in Split::ALL {
        if scenario.counts.of(split).total() == 0 {
            continue;
        }
        // Written even when this shard owns none of the split's samples, so merge sees every
        // shard.
        // The shard's finished samples, each annotation read once.
        let mut stored = Vec::new();
        for &(_, i, _) in jobs.iter().filter(|j| j.0 == split) {
            let path = SamplePaths::new(&split_dir(out, split), i).annotation;
            if path.exists() {
                stored.push((i, read_annotation(&path)?));
            }
        }
        let name = match shard {
            Some(s) => format!("coco.{}.json", s.suffix()),
            None => "coco.json".to_string(),
        };
        files::write_json(
            &split_dir(out, split).join(name),
            &coco_of(scenario, split, &stored),
        )?;
        for (_, a) in &stored {
            particles.push(a.sim.particles as f64);
            steps.push(a.sim.steps as f64);
        }
    }
    let summary = Summary {
        scenario: scenario.name.clone(),
        seed: scenario.seed,
        shard,
        threads: rayon::current_num_threads(),
        splits,
        failures,
        wall_secs: start.elapsed().as_secs_f64(),
        median_sample_secs: crate::evaluate::median(&sample_secs),
        median_particles: crate::evaluate::median(&particles),
        median_steps: crate::evaluate::median(&steps),
    };
    let name = match shard {
        Some(s) => format!("summary.{}.json", s.suffix()),
        None => "summary.json".to_string(),
    };
    files::write_json(&out.join(name), &summary)?;
    Ok(summary)
}

fn generate_one(
    scenario: &Scenario,
    out: &Path,
    split: Split,
    index: usize,
    category: Category,
) -> Result<Outcome> {
    let paths = SamplePaths::new(&split_dir(out, split), index);
    if paths.annotation.exists()
        && read_annotation(&paths.annotation).is_ok_and(|a| a.category == category)
    {
        return Ok(Outcome::Skipped);
    }
    let start = Instant::now();
    match generate_sample(
        category,
        scenario.sample_seed(split, index),
        &scenario.sample,
    ) {
        Ok(sample) => {
            write_sample(&paths, &sample)?;
            Ok(Outcome::Generated {
                rejected: sample.annotation.rejected.len(),
                secs: start.elapsed().as_secs_f64(),
            })
        }
        Err(e @ SampleError::Rejected { .. }) => Ok(Outcome::Failed(e.to_string())),
        Err(e) => Err(e).with_context(|| format!("{split} sample {index}")),
    }
}

/// The COCO file of a split's stored samples (index, annotation).
fn coco_of(scenario: &Scenario, split: Split, stored: &[(usize, Annotation)]) -> Coco {
    let (images, annotations) = stored.iter().map(|(i, a)| coco::entry(*i, a)).unzip();
    Coco {
        info: coco::Info {
            description: "foldbench simulated garments".to_string(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            scenario: scenario.name.clone(),
            seed: scenario.seed,
            split: split.name().to_string(),
        },
        images,
        annotations,
        categories: coco::categories(),
    }
}

/// One sample per category (the test split's seeds of a separate `preview` stream) with their
/// files and a contact sheet of the ground truth.
fn preview(scenario: &Scenario, dir: &Path) -> Result<()> {
    let samples: Vec<(Category, Result<Sample, SampleError>)> = Category::ALL
        .par_iter()
        .map(|&c| {
            let seed = sim::sample::sample_seed(scenario.seed, "preview", c as usize);
            (c, generate_sample(c, seed, &scenario.sample))
        })
        .collect();
    let mut overlays = Vec::new();
    for (category, sample) in samples {
        let sample = sample.with_context(|| format!("preview of {category}"))?;
        files::write_png(&dir.join(format!("{category}.png")), &sample.image)?;
        files::write_atomic(
            &dir.join(format!("{category}_mask.png")),
            &files::png_bytes(&image::DynamicImage::ImageLuma8(sample.mask.clone()))?,
        )?;
        files::write_json(&dir.join(format!("{category}.json")), &sample.annotation)?;
        overlays.push(crate::overlay::ground_truth(
            &sample.image,
            &sample.annotation.landmarks,
        ));
    }
    let sheet = crate::overlay::contact_sheet(&overlays, 2, 2).context("no preview samples")?;
    files::write_png(&dir.join("contact_sheet.png"), &sheet)?;
    eprintln!(
        "wrote {} samples and contact_sheet.png to {}",
        overlays.len(),
        dir.display()
    );
    Ok(())
}

#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The data set folder whose splits hold `coco.shard-I-of-N.json` files.
    pub dir: PathBuf,
}

/// Joins each split's shard COCO files into `coco.json`; every shard 0..N must be present.
pub fn merge(args: &MergeArgs) -> Result<()> {
    let mut merged_any = false;
    for split in Split::ALL {
        let dir = split_dir(&args.dir, split);
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        let mut shards: Vec<(Shard, PathBuf)> = Vec::new();
        for entry in entries {
            let path = entry
                .with_context(|| format!("listing {}", dir.display()))?
                .path();
            let name = path
                .file_name()
                .and_then(|n| n.to_str())
                .unwrap_or_default();
            if let Some(rest) = name
                .strip_prefix("coco.shard-")
                .and_then(|r| r.strip_suffix(".json"))
            {
                let shard = rest
                    .split_once("-of-")
                    .and_then(|(i, n)| parse_shard(&format!("{i}/{n}")).ok())
                    .with_context(|| {
                        format!("{} is not named coco.shard-I-of-N.json", path.display())
                    })?;
                shards.push((shard, path));
            }
        }
        if shards.is_empty() {
            continue;
        }
        shards.sort_by_key(|(s, _)| s.index);
        let count = shards[0].0.count;
        let indices: Vec<usize> = shards.iter().map(|(s, _)| s.index).collect();
        if shards.iter().any(|(s, _)| s.count != count) || indices != (0..count).collect::<Vec<_>>()
        {
            bail!(
                "{}: shards {:?} of {count} do not make a whole (need 0..{count}, one each)",
                dir.display(),
                indices
            );
        }
        let parts = shards
            .iter()
            .map(|(_, path)| {
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("reading {}", path.display()))?;
                serde_json::from_str::<Coco>(&text)
                    .with_context(|| format!("{} is not a COCO file", path.display()))
            })
            .collect::<Result<Vec<_>>>()?;
        let merged = coco::merge(parts).map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))?;
        files::write_json(&dir.join("coco.json"), &merged)?;
        eprintln!(
            "{split}: merged {count} shards, {} images",
            merged.images.len()
        );
        merged_any = true;
    }
    if !merged_any {
        bail!(
            "no coco.shard-I-of-N.json files under {}",
            args.dir.display()
        );
    }
    Ok(())
}
