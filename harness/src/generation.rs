//! Simulated data sets on disk: generation (resumed, sharded), the preview of a scenario, and
//! the merge of shards' COCO files.
//!
//! Layout: see [`crate::dataset`]. A sample's files are written atomically, the annotation last,
//! so an annotation on disk means a finished sample: generating again skips those (resume). With
//! a [`Shard`] only the samples whose index is I modulo N are made, and their COCO file is
//! `coco.shard-I-of-N.json`; [`merge`] joins the shards' files into `coco.json`.
//!
//! Every sample depends only on (scenario seed, split, index), so the files are identical
//! whatever the thread count or sharding.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use garment::Category;
use image::RgbImage;
use rayon::prelude::*;
use serde::Serialize;
use sim::sample::{Annotation, GeneratorStamp, Sample, SampleError, generate_sample};
use sim::scenario::{Scenario, Split};

use crate::coco::{self, Coco};
use crate::dataset::{SamplePaths, annotation_index, read_annotation, split_dir};
use crate::error::{Error, Result};
use crate::files;
use crate::overlay;
use crate::progress::Progress;
use crate::stats::median;

/// Part `index` of `count` (0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// Part `index` of `count`; `None` unless 0 ≤ index < count.
    pub fn new(index: usize, count: usize) -> Option<Self> {
        (index < count).then_some(Self { index, count })
    }

    fn owns(&self, sample: usize) -> bool {
        sample % self.count == self.index
    }

    fn suffix(&self) -> String {
        format!("shard-{}-of-{}", self.index, self.count)
    }
}

impl std::str::FromStr for Shard {
    type Err = String;

    /// `I/N`.
    fn from_str(text: &str) -> Result<Self, String> {
        let (i, n) = text
            .split_once('/')
            .ok_or_else(|| format!("`{text}` is not I/N"))?;
        let number = |t: &str| {
            t.trim()
                .parse::<usize>()
                .map_err(|_| format!("`{t}` is not a number"))
        };
        let (index, count) = (number(i)?, number(n)?);
        Shard::new(index, count).ok_or_else(|| format!("shard {index}/{count}: need 0 ≤ I < N"))
    }
}

/// What happened to one sample.
enum Outcome {
    /// `replaced`: a stale sample (another seed, scenario or simulator revision) was in its place.
    Generated {
        rejected: usize,
        replaced: bool,
        secs: f64,
    },
    Skipped,
    Failed(String),
}

/// A sample that could not be generated: every attempt was rejected.
#[derive(Debug, Clone, Serialize)]
pub struct Failure {
    pub split: Split,
    pub index: usize,
    pub reason: String,
}

/// The counts of one split.
#[derive(Debug, Clone, Default, Serialize)]
pub struct SplitSummary {
    pub requested: usize,
    pub generated: usize,
    pub skipped_existing: usize,
    /// Samples on disk from another seed, scenario or simulator revision, made again (counted
    /// in `generated` or `failed` too).
    pub replaced_stale: usize,
    /// Samples on disk beyond the split's count (another scenario's), removed.
    pub removed_beyond_counts: usize,
    pub failed: usize,
    /// Attempts rejected (unhealthy physics, garment off the view) before samples were accepted.
    pub rejected_attempts: usize,
}

/// `summary.json`: what a generation did.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub scenario: String,
    pub seed: u64,
    pub shard: Option<Shard>,
    pub threads: usize,
    pub splits: BTreeMap<Split, SplitSummary>,
    pub failures: Vec<Failure>,
    pub wall_secs: f64,
    /// Median seconds per generated sample, one worker.
    pub median_sample_secs: Option<f64>,
    /// Median particles and simulated steps over the split's samples on disk.
    pub median_particles: Option<f64>,
    pub median_steps: Option<f64>,
}

/// Generates (resuming) the scenario's samples into `out` on the current rayon pool, writing
/// the COCO files and `summary.json`; returns the summary.
pub fn generate(
    scenario: &Scenario,
    out: &Path,
    shard: Option<Shard>,
    progress: &dyn Progress,
) -> Result<Summary> {
    let start = Instant::now();
    let removed = remove_beyond_counts(scenario, out)?;
    let stamp = scenario.sample.stamp();
    let jobs: Vec<(Split, usize, Category)> = Split::ALL
        .into_iter()
        .flat_map(|split| scenario.samples(split).map(move |(i, c)| (split, i, c)))
        .filter(|(_, i, _)| shard.is_none_or(|s| s.owns(*i)))
        .collect();
    progress.start(
        &format!("generating {}", scenario.name),
        jobs.len(),
        "samples",
    );
    let outcomes: Vec<Result<Outcome>> = jobs
        .par_iter()
        .map(|&(split, index, category)| {
            let result = generate_one(scenario, &stamp, out, split, index, category);
            progress.advance();
            result
        })
        .collect();
    progress.finish();
    let mut splits: BTreeMap<Split, SplitSummary> = removed
        .into_iter()
        .map(|(split, removed_beyond_counts)| {
            let summary = SplitSummary {
                removed_beyond_counts,
                ..SplitSummary::default()
            };
            (split, summary)
        })
        .collect();
    let mut failures = Vec::new();
    let mut sample_secs = Vec::new();
    for (&(split, index, _), outcome) in jobs.iter().zip(outcomes) {
        let s = splits.entry(split).or_default();
        s.requested += 1;
        match outcome? {
            Outcome::Generated {
                rejected,
                replaced,
                secs,
            } => {
                s.generated += 1;
                s.replaced_stale += usize::from(replaced);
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
        // shard. The shard's finished samples, each annotation read once.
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
        median_sample_secs: median(&sample_secs),
        median_particles: median(&particles),
        median_steps: median(&steps),
    };
    let name = match shard {
        Some(s) => format!("summary.{}.json", s.suffix()),
        None => "summary.json".to_string(),
    };
    files::write_json(&out.join(name), &summary)?;
    let beyond: usize = summary
        .splits
        .values()
        .map(|s| s.removed_beyond_counts)
        .sum();
    if beyond > 0 {
        progress.note(&format!(
            "{beyond} samples on disk lay beyond this scenario's counts (another scenario's) and were removed"
        ));
    }
    let replaced: usize = summary.splits.values().map(|s| s.replaced_stale).sum();
    if replaced > 0 {
        progress.note(&format!(
            "{replaced} samples on disk came from another seed, scenario or simulator revision and were made again"
        ));
    }
    if !summary.failures.is_empty() {
        progress.note(&format!(
            "{} samples could not be generated (listed under `failures` in {})",
            summary.failures.len(),
            out.join("summary.json").display()
        ));
    }
    Ok(summary)
}

/// Removes, in every split the scenario generates, the samples on disk whose index lies beyond
/// the split's count (left by another scenario), annotation first so that an interruption leaves
/// no finished-looking sample; the count per split.
fn remove_beyond_counts(scenario: &Scenario, out: &Path) -> Result<BTreeMap<Split, usize>> {
    let mut removed = BTreeMap::new();
    for split in Split::ALL {
        let count = scenario.counts.of(split).total();
        let dir = split_dir(out, split);
        let Ok(entries) = std::fs::read_dir(dir.join("annotations")) else {
            continue;
        };
        if count == 0 {
            continue;
        }
        let mut beyond: Vec<usize> = Vec::new();
        for entry in entries {
            let path = entry.map_err(Error::io("listing", &dir))?.path();
            beyond.extend(annotation_index(&path).filter(|&i| i >= count));
        }
        for &i in &beyond {
            let paths = SamplePaths::new(&dir, i);
            for path in [&paths.annotation, &paths.image, &paths.mask] {
                files::remove_if_exists(path)?;
            }
        }
        if !beyond.is_empty() {
            removed.insert(split, beyond.len());
        }
    }
    Ok(removed)
}

fn write_sample(paths: &SamplePaths, sample: &Sample) -> Result<()> {
    files::write_png(&paths.image, &sample.image)?;
    files::write_atomic(&paths.mask, &files::gray_png_bytes(&sample.mask)?)?;
    files::write_json(&paths.annotation, &sample.annotation)
}

fn generate_one(
    scenario: &Scenario,
    stamp: &GeneratorStamp,
    out: &Path,
    split: Split,
    index: usize,
    category: Category,
) -> Result<Outcome> {
    let paths = SamplePaths::new(&split_dir(out, split), index);
    let seed = scenario.sample_seed(split, index);
    let mut replaced = false;
    if paths.annotation.exists() {
        let same = read_annotation(&paths.annotation).is_ok_and(|a| {
            a.category == category && a.seed == seed && a.generator.as_ref() == Some(stamp)
        });
        if same {
            return Ok(Outcome::Skipped);
        }
        // Another scenario's or simulator's sample: unfinished until made again, so that a
        // failed attempt below leaves no stale sample behind.
        files::remove_if_exists(&paths.annotation)?;
        replaced = true;
    }
    let start = Instant::now();
    match generate_sample(category, seed, &scenario.sample) {
        Ok(sample) => {
            write_sample(&paths, &sample)?;
            Ok(Outcome::Generated {
                rejected: sample.annotation.rejected.len(),
                replaced,
                secs: start.elapsed().as_secs_f64(),
            })
        }
        Err(e @ SampleError::Rejected { .. }) => Ok(Outcome::Failed(e.to_string())),
        Err(source) => Err(Error::Simulation {
            what: format!("{split} sample {index}"),
            source,
        }),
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

/// One sample per category of a scenario (from a separate `preview` seed stream), written to
/// `dir` with its mask and annotation, and `contact_sheet.png` with the ground truth drawn;
/// returns the number of samples.
pub fn preview(scenario: &Scenario, dir: &Path) -> Result<usize> {
    let samples: Vec<(Category, Result<Sample, SampleError>)> = Category::ALL
        .par_iter()
        .map(|&c| {
            let seed = sim::sample::sample_seed(scenario.seed, "preview", c as usize);
            (c, generate_sample(c, seed, &scenario.sample))
        })
        .collect();
    let mut overlays: Vec<RgbImage> = Vec::new();
    for (category, sample) in samples {
        let sample = sample.map_err(|source| Error::Simulation {
            what: format!("the preview of {category}"),
            source,
        })?;
        files::write_png(&dir.join(format!("{category}.png")), &sample.image)?;
        files::write_atomic(
            &dir.join(format!("{category}_mask.png")),
            &files::gray_png_bytes(&sample.mask)?,
        )?;
        files::write_json(&dir.join(format!("{category}.json")), &sample.annotation)?;
        overlays.push(overlay::ground_truth(
            &sample.image,
            &sample.annotation.landmarks,
        ));
    }
    let sheet = overlay::contact_sheet(&overlays, 2, 2)
        .ok_or_else(|| Error::Invalid("no preview samples".to_string()))?;
    files::write_png(&dir.join("contact_sheet.png"), &sheet)?;
    Ok(overlays.len())
}

/// One split's merge.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MergedSplit {
    pub split: Split,
    pub shards: usize,
    pub images: usize,
}

/// Joins each split's shard COCO files (`coco.shard-I-of-N.json`) of the data set `dir` into
/// `coco.json`; every shard 0..N must be present.
pub fn merge(dir: &Path) -> Result<Vec<MergedSplit>> {
    let mut merged_splits = Vec::new();
    for split in Split::ALL {
        let folder = split_dir(dir, split);
        let Ok(entries) = std::fs::read_dir(&folder) else {
            continue;
        };
        let mut shards: Vec<(Shard, PathBuf)> = Vec::new();
        for entry in entries {
            let path = entry.map_err(Error::io("listing", &folder))?.path();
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
                    .and_then(|(i, n)| format!("{i}/{n}").parse::<Shard>().ok())
                    .ok_or_else(|| {
                        Error::Invalid(format!(
                            "{} is not named coco.shard-I-of-N.json",
                            path.display()
                        ))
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
            return Err(Error::Invalid(format!(
                "{}: shards {indices:?} of {count} do not make a whole (need 0..{count}, one each)",
                folder.display()
            )));
        }
        let parts = shards
            .iter()
            .map(|(_, path)| files::read_json::<Coco>(path, "a COCO file"))
            .collect::<Result<Vec<_>>>()?;
        let merged =
            coco::merge(parts).map_err(|e| Error::Invalid(format!("{}: {e}", folder.display())))?;
        files::write_json(&folder.join("coco.json"), &merged)?;
        merged_splits.push(MergedSplit {
            split,
            shards: count,
            images: merged.images.len(),
        });
    }
    if merged_splits.is_empty() {
        return Err(Error::Invalid(format!(
            "no coco.shard-I-of-N.json files under {}",
            dir.display()
        )));
    }
    Ok(merged_splits)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_shard_is_i_of_n_with_i_below_n() {
        assert_eq!("1/3".parse::<Shard>(), Ok(Shard { index: 1, count: 3 }));
        assert!("3/3".parse::<Shard>().unwrap_err().contains("0 ≤ I < N"));
        assert!("0/0".parse::<Shard>().is_err());
        assert!("x/2".parse::<Shard>().unwrap_err().contains("not a number"));
        let s = Shard::new(1, 3).unwrap();
        assert!(s.owns(4) && !s.owns(3));
    }
}
