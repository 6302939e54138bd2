//! The fuzzing loop (a black-box, outcome-guided variant of AFL's: Zalewski 2014): each target
//! starts from its seeds; a case is a corpus entry mutated by bytes ([`crate::mutation`]) or,
//! one case in five, edited by structure ([`crate::structured`]); a case whose [`Outcome`] has
//! not been seen joins the corpus (up to [`MAX_CORPUS`] entries), so inputs that get past one
//! check are kept to reach the next. Every choice comes from a ChaCha8 generator seeded by
//! `--seed` and the target's name, so a run is the same sequence of cases on every machine.
//!
//! Failures: a panic is caught (`catch_unwind`, the default hook's output silenced on the
//! fuzzing thread) and its input saved; a watchdog thread saves the input of a case running
//! longer than the hang limit, or of a case during which the process's resident memory passes
//! its limit, and then (as the binary runs it) ends the process, since the case cannot be
//! stopped. Inputs go to `REGRESSIONS/<target>/<FNV-1a 64 of the input>.bin`, atomically.
//!
//! Cost: per case, the target's own cost plus O(L) for the mutation and a copy of the input
//! (the watchdog's view of it); the watchdog wakes every 100 ms.

use std::collections::HashSet;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::targets::{Outcome, Target};

/// The most corpus entries a target keeps (its seeds included).
pub const MAX_CORPUS: usize = 512;

/// The longest case, bytes.
pub const MAX_INPUT_BYTES: usize = 256 * 1024;

/// What the watchdog does when a case hangs or the memory limit is passed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OnHang {
    /// Print the summary and end the process with status 1 (the case cannot be stopped).
    Exit,
    /// Count it and go on when the case returns (for tests, whose cases do return).
    Count,
}

/// A run's settings.
#[derive(Debug, Clone)]
pub struct Config {
    pub seed: u64,
    /// Cases per target (seeds included); no limit when `None`.
    pub cases_per_target: Option<u64>,
    /// Wall time across all targets, shared out evenly; no limit when `None`.
    pub budget: Option<Duration>,
    /// A case running longer hangs.
    pub hang_after: Duration,
    /// Resident memory of the process past which the running case is a failure.
    pub max_rss_bytes: Option<u64>,
    /// Where failing inputs are written (`fuzz/regressions`).
    pub regressions: PathBuf,
    pub on_hang: OnHang,
}

/// One target's run.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetReport {
    pub name: &'static str,
    pub cases: u64,
    /// Cases the target accepted whole (outcome 0: no error anywhere).
    pub accepted: u64,
    pub panics: u64,
    pub hangs: u64,
    /// Cases during which resident memory passed the limit.
    pub over_memory: u64,
    pub secs: f64,
    pub corpus: usize,
    pub outcomes: usize,
    /// The failing inputs written, with what went wrong.
    pub saved: Vec<Saved>,
}

/// A failing input written to the regressions folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Saved {
    pub path: PathBuf,
    pub failure: String,
}

impl TargetReport {
    /// `NAME: N cases, P panics, H hangs, M over memory, T s; A accepted, corpus C, O outcomes`.
    pub fn line(&self) -> String {
        format!(
            "{}: {} cases, {} panics, {} hangs, {} over memory, {:.1} s; {} accepted, corpus {}, {} outcomes",
            self.name,
            self.cases,
            self.panics,
            self.hangs,
            self.over_memory,
            self.secs,
            self.accepted,
            self.corpus,
            self.outcomes
        )
    }
}

/// A whole run.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    pub targets: Vec<TargetReport>,
    pub secs: f64,
}

impl Summary {
    fn total(&self, f: impl Fn(&TargetReport) -> u64) -> u64 {
        self.targets.iter().map(f).sum()
    }

    /// Whether nothing failed.
    pub fn clean(&self) -> bool {
        self.total(|t| t.panics + t.hangs + t.over_memory) == 0
    }

    /// `N cases, P panics, H hangs over T s`.
    pub fn line(&self) -> String {
        summary_line(
            self.total(|t| t.cases),
            self.total(|t| t.panics),
            self.total(|t| t.hangs),
            self.secs,
        )
    }
}

fn summary_line(cases: u64, panics: u64, hangs: u64, secs: f64) -> String {
    format!("{cases} cases, {panics} panics, {hangs} hangs over {secs:.1} s")
}

/// The case the watchdog watches.
#[derive(Debug)]
struct Running {
    target: &'static str,
    input: Arc<Vec<u8>>,
    started: Instant,
    /// Set by the watchdog once it has reported this case.
    reported: Option<Failure>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Failure {
    Hang,
    Memory,
}

/// What the fuzzing thread and the watchdog share.
#[derive(Debug)]
struct Shared {
    running: Mutex<Option<Running>>,
    saved: Mutex<Vec<Saved>>,
    cases: AtomicU64,
    panics: AtomicU64,
    hangs: AtomicU64,
    done: AtomicBool,
    start: Instant,
}

thread_local! {
    /// Whether this thread is running a case (its panics are caught and reported, not printed).
    static IN_CASE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    /// The message and location of this thread's last panic in a case.
    static LAST_PANIC: std::cell::RefCell<String> = const { std::cell::RefCell::new(String::new()) };
}

/// The FNV-1a 64 hash of a target's name, mixed into its generator's seed.
fn name_hash(name: &str) -> u64 {
    name.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Writes a failing input to `dir/<target>/<hash>.bin`.
pub fn save_input(dir: &Path, target: &str, input: &[u8]) -> harness::Result<PathBuf> {
    let path = dir
        .join(target)
        .join(format!("{}.bin", harness::stats::fnv1a64(input)));
    harness::files::write_atomic(&path, input)?;
    Ok(path)
}

/// The resident memory of this process, bytes (Linux; `None` elsewhere).
fn resident_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Watches the running case until the run is done.
#[allow(clippy::print_stdout)]
fn watchdog(shared: &Shared, config: &Config) {
    let tick = (config.hang_after / 10).min(Duration::from_millis(100));
    while !shared.done.load(Ordering::Relaxed) {
        std::thread::sleep(tick);
        let mut running = shared.running.lock().expect("not poisoned");
        let Some(case) = running.as_mut().filter(|c| c.reported.is_none()) else {
            continue;
        };
        let failure = if case.started.elapsed() > config.hang_after {
            Failure::Hang
        } else if config
            .max_rss_bytes
            .is_some_and(|max| resident_bytes().is_some_and(|rss| rss > max))
        {
            Failure::Memory
        } else {
            continue;
        };
        case.reported = Some(failure);
        let what = match failure {
            Failure::Hang => format!("hang: still running after {:?}", config.hang_after),
            Failure::Memory => format!(
                "memory: resident above {} MB",
                config.max_rss_bytes.unwrap_or(0) / 1_000_000
            ),
        };
        let saved = save_input(&config.regressions, case.target, &case.input);
        let path = match &saved {
            Ok(path) => path.display().to_string(),
            Err(e) => format!("(not saved: {e})"),
        };
        eprintln!("{}: {what}; input {path}", case.target);
        if let Ok(path) = saved {
            shared.saved.lock().expect("not poisoned").push(Saved {
                path,
                failure: what,
            });
        }
        if failure == Failure::Hang {
            shared.hangs.fetch_add(1, Ordering::Relaxed);
        }
        if config.on_hang == OnHang::Exit {
            println!(
                "{}",
                summary_line(
                    shared.cases.load(Ordering::Relaxed),
                    shared.panics.load(Ordering::Relaxed),
                    shared.hangs.load(Ordering::Relaxed),
                    shared.start.elapsed().as_secs_f64(),
                )
            );
            std::process::exit(1);
        }
    }
}

/// Runs the targets in turn, each for an even share of the budget left and at most
/// `cases_per_target` cases; `progress` gets each target's report as it finishes.
pub fn run(
    targets: &[&'static Target],
    config: &Config,
    progress: &mut dyn FnMut(&TargetReport),
) -> Summary {
    install_panic_hook();
    let shared = Shared {
        running: Mutex::new(None),
        saved: Mutex::new(Vec::new()),
        cases: AtomicU64::new(0),
        panics: AtomicU64::new(0),
        hangs: AtomicU64::new(0),
        done: AtomicBool::new(false),
        start: Instant::now(),
    };
    let reports = std::thread::scope(|scope| {
        scope.spawn(|| watchdog(&shared, config));
        let mut reports = Vec::new();
        for (i, target) in targets.iter().enumerate() {
            let deadline = config.budget.map(|budget| {
                let left = budget.saturating_sub(shared.start.elapsed());
                Instant::now() + left / (targets.len() - i) as u32
            });
            let report = fuzz_target(target, config, deadline, &shared);
            progress(&report);
            reports.push(report);
        }
        shared.done.store(true, Ordering::Relaxed);
        reports
    });
    Summary {
        targets: reports,
        secs: shared.start.elapsed().as_secs_f64(),
    }
}

/// Installs, once per process, a panic hook that records a panic inside a case for its report
/// and leaves every other panic to the hook it replaces.
fn install_panic_hook() {
    static INSTALLED: std::sync::Once = std::sync::Once::new();
    INSTALLED.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if IN_CASE.with(std::cell::Cell::get) {
                LAST_PANIC.with(|p| *p.borrow_mut() = info.to_string());
            } else {
                previous(info);
            }
        }));
    });
}

/// The result of one case.
enum CaseResult {
    Returned(Outcome),
    Panicked(String),
}

/// Runs `input` through `target`, catching a panic.
fn run_case(target: &Target, input: &[u8]) -> CaseResult {
    IN_CASE.with(|c| c.set(true));
    let result = catch_unwind(AssertUnwindSafe(|| target.run(input)));
    IN_CASE.with(|c| c.set(false));
    match result {
        Ok(outcome) => CaseResult::Returned(outcome),
        Err(_) => CaseResult::Panicked(LAST_PANIC.with(|p| p.take())),
    }
}

/// The location part of a panic report ("panicked at FILE:LINE:COL:"), which names the bug.
fn panic_site(message: &str) -> &str {
    message.lines().next().unwrap_or(message)
}

fn fuzz_target(
    target: &'static Target,
    config: &Config,
    deadline: Option<Instant>,
    shared: &Shared,
) -> TargetReport {
    let start = Instant::now();
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed ^ name_hash(target.name));
    let seeds = target.seeds();
    let mut corpus: Vec<Vec<u8>> = Vec::new();
    let mut outcomes: HashSet<Outcome> = HashSet::new();
    let mut panic_sites: HashSet<String> = HashSet::new();
    let mut report = TargetReport {
        name: target.name,
        cases: 0,
        accepted: 0,
        panics: 0,
        hangs: 0,
        over_memory: 0,
        secs: 0.0,
        corpus: 0,
        outcomes: 0,
        saved: Vec::new(),
    };
    let mut structure_bytes = vec![0u8; 4096];
    loop {
        let case_index = report.cases;
        if config.cases_per_target.is_some_and(|n| case_index >= n)
            || deadline.is_some_and(|d| Instant::now() >= d)
        {
            break;
        }
        let input = match seeds.get(case_index as usize) {
            Some(seed) => seed.clone(),
            None if corpus.is_empty() => Vec::new(),
            None => {
                let entry = &corpus[rng.random_range(0..corpus.len())];
                let structured = rng.random_bool(0.2).then(|| {
                    let n = rng.random_range(64..=structure_bytes.len());
                    rng.fill_bytes(&mut structure_bytes[..n]);
                    let mut u = arbitrary::Unstructured::new(&structure_bytes[..n]);
                    crate::structured::case(&mut u, target.format, entry, target.dictionary)
                });
                match structured.flatten() {
                    Some(case) if case.len() <= MAX_INPUT_BYTES => case,
                    _ => {
                        let mut case = entry.clone();
                        crate::mutation::mutate(
                            &mut rng,
                            &mut case,
                            &corpus,
                            target.dictionary,
                            MAX_INPUT_BYTES,
                        );
                        case
                    }
                }
            }
        };
        let input = Arc::new(input);
        *shared.running.lock().expect("not poisoned") = Some(Running {
            target: target.name,
            input: Arc::clone(&input),
            started: Instant::now(),
            reported: None,
        });
        let result = run_case(target, &input);
        let reported = shared
            .running
            .lock()
            .expect("not poisoned")
            .take()
            .and_then(|r| r.reported);
        report.cases += 1;
        shared.cases.fetch_add(1, Ordering::Relaxed);
        match reported {
            Some(Failure::Hang) => report.hangs += 1,
            Some(Failure::Memory) => report.over_memory += 1,
            None => {}
        }
        match result {
            CaseResult::Returned(outcome) => {
                report.accepted += u64::from(outcome == 0);
                let new = outcomes.insert(outcome);
                if corpus.len() < MAX_CORPUS && (new || case_index < seeds.len() as u64) {
                    corpus.push(Arc::unwrap_or_clone(input));
                } else if new {
                    // A full corpus keeps its seeds and gives a random later entry's place.
                    let seeds_kept = seeds.len().min(corpus.len() - 1);
                    let at = rng.random_range(seeds_kept..corpus.len());
                    corpus[at] = Arc::unwrap_or_clone(input);
                }
            }
            CaseResult::Panicked(message) => {
                report.panics += 1;
                shared.panics.fetch_add(1, Ordering::Relaxed);
                let site = panic_site(&message).to_string();
                if panic_sites.insert(site) {
                    let path = save_input(&config.regressions, target.name, &input)
                        .unwrap_or_else(|e| PathBuf::from(format!("(not saved: {e})")));
                    report.saved.push(Saved {
                        path,
                        failure: message,
                    });
                }
            }
        }
    }
    report
        .saved
        .extend(shared.saved.lock().expect("not poisoned").drain(..));
    report.secs = start.elapsed().as_secs_f64();
    report.corpus = corpus.len();
    report.outcomes = outcomes.len();
    report
}

/// A regression input that still fails.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Replayed {
    pub path: PathBuf,
    /// `None` when the input now returns; else the panic.
    pub panic: Option<String>,
}

/// Runs every file of `dir/<target>/` through its target (a folder named for no target is an
/// error, so a renamed target cannot silently drop its regressions).
pub fn replay(dir: &Path, targets: &[Target]) -> Result<Vec<Replayed>, String> {
    install_panic_hook();
    let mut replayed = Vec::new();
    let Ok(folders) = std::fs::read_dir(dir) else {
        return Ok(replayed);
    };
    let mut folders: Vec<PathBuf> = folders.filter_map(|e| e.ok().map(|e| e.path())).collect();
    folders.sort();
    for folder in folders.iter().filter(|f| f.is_dir()) {
        let name = folder.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let target = targets
            .iter()
            .find(|t| t.name == name)
            .ok_or_else(|| format!("{} names no fuzz target", folder.display()))?;
        let mut files: Vec<PathBuf> = std::fs::read_dir(folder)
            .map_err(|e| format!("{}: {e}", folder.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "bin"))
            .collect();
        files.sort();
        for path in files {
            let input = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
            let panic = match run_case(target, &input) {
                CaseResult::Returned(_) => None,
                CaseResult::Panicked(message) => Some(message),
            };
            replayed.push(Replayed { path, panic });
        }
    }
    Ok(replayed)
}
