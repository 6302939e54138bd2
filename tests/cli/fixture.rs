//! One tiny scenario generated and trained on once per test run, shared by the tests of
//! `train`, `evaluate`, `fold`, `run` and `regress`; each later stage is made once, when a test
//! first asks for it.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use crate::{foldbench, stderr};

/// Four training samples per category (three to learn from, one held out) and one test sample,
/// folded quickly from its recognised landmarks.
pub const TINY: &str = "name = \"tiny\"\nseed = 5\n[counts.train]\ntowel = 4\npants = 4\nshort_sleeved = 4\nlong_sleeved = 4\n[counts.test]\ntowel = 1\npants = 1\nshort_sleeved = 1\nlong_sleeved = 1\n[folding]\ncount = 1\nreference = false\nrecord_rate_hz = 10.0\n[folding.robot]\ngripper_speed_cm_per_s = 60.0\nmax_settle_secs = 0.6\n";

/// The tiny scenario's files.
#[derive(Debug)]
pub struct Tiny {
    /// Kept for the test run's lifetime.
    _dir: tempfile::TempDir,
    pub root: PathBuf,
    pub scenario: PathBuf,
    pub data: PathBuf,
    pub model: PathBuf,
    /// What `train` printed.
    pub training_summary: serde_json::Value,
}

pub fn run_ok(args: &[&str]) -> std::process::Output {
    let o = foldbench(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    o
}

pub fn json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

pub fn s(p: &Path) -> String {
    p.to_str().unwrap().to_string()
}

/// The generated data set and the model trained on it.
pub fn tiny() -> &'static Tiny {
    static TINY_FIXTURE: OnceLock<Tiny> = OnceLock::new();
    TINY_FIXTURE.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let root = dir.path().to_path_buf();
        let scenario = root.join("tiny.toml");
        std::fs::write(&scenario, TINY).unwrap();
        let data = root.join("data");
        run_ok(&["generate", &s(&scenario), "--out", &s(&data)]);
        let model = root.join("model").join("model.json");
        let o = run_ok(&["train", &s(&data.join("train")), "--out", &s(&model)]);
        Tiny {
            _dir: dir,
            training_summary: serde_json::from_slice(&o.stdout).unwrap(),
            root,
            scenario,
            data,
            model,
        }
    })
}

/// A report folder of the tiny scenario made once by `make` (given its path) and kept.
fn report_once(
    cell: &'static OnceLock<PathBuf>,
    name: &str,
    make: fn(&Tiny, &Path),
) -> &'static Path {
    cell.get_or_init(|| {
        let t = tiny();
        // Each report in a folder of its own: the tests run at once, and one checks that its
        // report's folder holds nothing but the report.
        let out = t.root.join(name).join("report");
        make(t, &out);
        out
    })
}

/// `evaluate`'s report folder.
pub fn evaluated() -> &'static Path {
    static CELL: OnceLock<PathBuf> = OnceLock::new();
    report_once(&CELL, "evaluated", |t, out| {
        run_ok(&[
            "evaluate",
            &s(&t.data.join("test")),
            "--model",
            &s(&t.model),
            "--out",
            &s(out),
        ]);
    })
}

/// `fold` of the tiny data set and model under `scenario` into the report folder `out`, with
/// `extra` arguments.
pub fn fold(scenario: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let t = tiny();
    let (scenario, model, data, out) = (s(scenario), s(&t.model), s(&t.data), s(out));
    let mut args = vec![
        "fold", &scenario, "--model", &model, "--data", &data, "--out", &out,
    ];
    args.extend_from_slice(extra);
    foldbench(&args)
}

/// `fold`'s report folder, on one thread.
pub fn folded() -> &'static Path {
    static CELL: OnceLock<PathBuf> = OnceLock::new();
    report_once(&CELL, "folded", |t, out| {
        let o = fold(&t.scenario, out, &["--threads", "1"]);
        assert!(o.status.success(), "{}", stderr(&o));
    })
}
