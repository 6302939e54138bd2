//! The fuzz engine tested: the committed regressions replay clean, every target runs a short
//! deterministic campaign clean, and the engine catches a panicking and a hanging toy target
//! and writes their inputs; the binary prints its summary line.

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use foldbench_fuzz::runner::{self, Config, OnHang, Summary};
use foldbench_fuzz::targets::{Format, TARGETS, Target};

fn config(seed: u64, cases: u64, regressions: &Path, hang_after: Duration) -> Config {
    Config {
        seed,
        cases_per_target: Some(cases),
        budget: None,
        hang_after,
        max_rss_bytes: None,
        regressions: regressions.to_path_buf(),
        on_hang: OnHang::Count,
    }
}

fn run(targets: &[&'static Target], config: &Config) -> Summary {
    runner::run(targets, config, &mut |_| {})
}

#[test]
fn every_committed_regression_input_replays_without_a_panic() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("regressions");
    let replayed = runner::replay(&dir, TARGETS).unwrap();
    assert!(!replayed.is_empty(), "no inputs under {}", dir.display());
    let failing: Vec<_> = replayed.iter().filter(|r| r.panic.is_some()).collect();
    assert!(failing.is_empty(), "{failing:#?}");
}

#[test]
fn every_target_runs_a_short_campaign_clean_and_the_same_twice() {
    let dir = tempfile::tempdir().unwrap();
    let all: Vec<&'static Target> = TARGETS.iter().collect();
    let c = config(11, 300, dir.path(), Duration::from_secs(10));
    let first = run(&all, &c);
    assert!(first.clean(), "{}", first.line());
    for t in &first.targets {
        assert_eq!(t.cases, 300, "{}", t.line());
        // Mutation finds more than the seeds' outcomes.
        assert!(t.outcomes > 1, "{}", t.line());
    }
    let second = run(&all, &c);
    let shape = |s: &Summary| -> Vec<(u64, usize, usize)> {
        s.targets
            .iter()
            .map(|t| (t.cases, t.corpus, t.outcomes))
            .collect()
    };
    assert_eq!(shape(&first), shape(&second));
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

fn bang(input: &[u8]) -> u64 {
    assert!(!input.contains(&b'!'), "bang");
    0
}

static PANICKING: Target = Target::bytes("panicking", bang, Format::Json, &[b"hello"], &["!"]);

#[test]
fn a_panicking_target_is_caught_and_its_input_written_and_replayed() {
    let dir = tempfile::tempdir().unwrap();
    let summary = run(
        &[&PANICKING],
        &config(3, 2000, dir.path(), Duration::from_secs(10)),
    );
    let report = &summary.targets[0];
    assert_eq!(report.cases, 2000);
    assert!(report.panics > 0, "{}", report.line());
    assert!(!summary.clean());
    // One panic site: one input kept, named by its hash, holding the byte that panics.
    assert_eq!(report.saved.len(), 1, "{:?}", report.saved);
    let path = &report.saved[0].path;
    assert!(report.saved[0].failure.contains("bang"));
    let input = std::fs::read(path).unwrap();
    assert!(input.contains(&b'!'));
    assert_eq!(
        path.file_name().unwrap().to_str().unwrap(),
        format!("{}.bin", harness::stats::fnv1a64(&input))
    );
    assert_eq!(path.parent().unwrap(), dir.path().join("panicking"));
    let replayed = runner::replay(dir.path(), &[PANICKING]).unwrap();
    assert_eq!(replayed.len(), 1);
    assert!(replayed[0].panic.as_ref().unwrap().contains("bang"));
    // A folder named for no target is an error, not a silent skip.
    assert!(runner::replay(dir.path(), TARGETS).is_err());
}

fn slow(input: &[u8]) -> u64 {
    if input == b"wait" {
        std::thread::sleep(Duration::from_millis(600));
    }
    0
}

static HANGING: Target = Target::bytes("hanging", slow, Format::Json, &[b"wait"], &[]);

#[test]
fn a_case_past_the_hang_limit_is_counted_and_its_input_written() {
    let dir = tempfile::tempdir().unwrap();
    let summary = run(
        &[&HANGING],
        &config(3, 1, dir.path(), Duration::from_millis(100)),
    );
    let report = &summary.targets[0];
    assert_eq!((report.cases, report.hangs, report.panics), (1, 1, 0));
    assert_eq!(
        summary.line().split(" over ").next(),
        Some("1 cases, 0 panics, 1 hangs")
    );
    let saved = &report.saved[0].path;
    assert_eq!(std::fs::read(saved).unwrap(), b"wait");
}

#[test]
fn the_binary_prints_per_target_lines_and_the_summary_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_foldbench-fuzz"))
        .args(["--target", "scenario", "--cases", "200", "--seed", "5"])
        .arg("--regressions")
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 2, "{stdout}");
    assert!(
        lines[0].starts_with("scenario: 200 cases, 0 panics, 0 hangs"),
        "{stdout}"
    );
    let (counts, secs) = lines[1].split_once(" over ").unwrap();
    assert_eq!(counts, "200 cases, 0 panics, 0 hangs");
    let secs: f64 = secs.strip_suffix(" s").unwrap().parse().unwrap();
    assert!(secs >= 0.0);
    let unknown = Command::new(env!("CARGO_BIN_EXE_foldbench-fuzz"))
        .args(["--target", "nope", "--cases", "1"])
        .output()
        .unwrap();
    assert_eq!(unknown.status.code(), Some(2));
}
