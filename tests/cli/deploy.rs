//! The scale-out recipes in `deploy/` run as written: the Slurm array task and merge scripts
//! (with the scheduler's variables set as Slurm sets them) and the Kubernetes Indexed Job's
//! commands (with `JOB_COMPLETION_INDEX` per pod) make the smoke scenario's data set
//! byte-identical to one unsharded run.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::fixture::{run_ok, s};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn binary() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_foldbench"))
}

/// Every file of a data set but the per-run summaries and the shards' own COCO files, by path.
fn data_set_files(root: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(dir: &Path, root: &Path, out: &mut BTreeMap<String, Vec<u8>>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, root, out);
                continue;
            }
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            if name.starts_with("summary") || name.starts_with("coco.shard-") {
                continue;
            }
            let relative = path
                .strip_prefix(root)
                .unwrap()
                .to_string_lossy()
                .into_owned();
            out.insert(relative, std::fs::read(&path).unwrap());
        }
    }
    let mut out = BTreeMap::new();
    walk(root, root, &mut out);
    out
}

fn succeed(command: &mut Command) {
    let o = command.output().unwrap();
    assert!(
        o.status.success(),
        "{command:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The `args:` command line of a Kubernetes Job manifest that starts with `foldbench`.
fn job_command(manifest: &str) -> String {
    let text = std::fs::read_to_string(repo().join("deploy/k8s").join(manifest)).unwrap();
    text.lines()
        .map(str::trim)
        .find_map(|l| l.strip_prefix("- foldbench "))
        .map(|rest| format!("foldbench {rest}"))
        .unwrap_or_else(|| panic!("{manifest} has no foldbench command"))
}

/// The value of an environment variable set in a Kubernetes manifest.
fn job_env(manifest: &str, name: &str) -> String {
    let text = std::fs::read_to_string(repo().join("deploy/k8s").join(manifest)).unwrap();
    let lines: Vec<&str> = text.lines().map(str::trim).collect();
    let at = lines
        .iter()
        .position(|l| *l == format!("- name: {name}"))
        .unwrap_or_else(|| panic!("{manifest} sets no {name}"));
    lines[at + 1]
        .strip_prefix("value: ")
        .unwrap()
        .trim_matches('"')
        .to_string()
}

#[test]
fn slurm_array_and_kubernetes_indexed_job_make_the_data_set_of_one_run() {
    let dir = tempfile::tempdir().unwrap();
    let smoke = repo().join("scenarios/smoke.toml");
    let whole = dir.path().join("whole");
    run_ok(&[
        "generate",
        &s(&smoke),
        "--out",
        &s(&whole),
        "--threads",
        "2",
    ]);
    let expected = data_set_files(&whole);
    assert!(expected.keys().any(|k| k.ends_with("coco.json")));

    // Slurm: three array tasks, then the dependent merge, as the scripts run them.
    let slurm = dir.path().join("slurm");
    const TASKS: usize = 3;
    for task in 0..TASKS {
        succeed(
            Command::new("bash")
                .arg(repo().join("deploy/slurm/generate.sbatch"))
                .args([&smoke, &slurm])
                .env("FOLDBENCH", binary())
                .env("SLURM_ARRAY_TASK_ID", task.to_string())
                .env("SLURM_ARRAY_TASK_COUNT", TASKS.to_string())
                .env("SLURM_CPUS_PER_TASK", "1"),
        );
    }
    succeed(
        Command::new("bash")
            .arg(repo().join("deploy/slurm/merge.sbatch"))
            .arg(&slurm)
            .env("FOLDBENCH", binary()),
    );
    assert_eq!(data_set_files(&slurm), expected);

    // Kubernetes: every index of the Indexed Job, then the merge Job; the manifests' commands
    // with their scenario and volume paths pointed at the test's.
    let k8s = dir.path().join("k8s");
    let local = |command: String| {
        command
            .replace("/scenarios/paper.toml", &s(&smoke))
            .replace("/data/paper", &s(&k8s))
    };
    let path = format!(
        "{}:{}",
        binary().parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let shards: usize = job_env("generate-job.yaml", "SHARDS").parse().unwrap();
    let generate = local(job_command("generate-job.yaml"));
    assert!(generate.contains("--shard \"${JOB_COMPLETION_INDEX}/${SHARDS}\""));
    for index in 0..shards {
        succeed(
            Command::new("/bin/sh")
                .args(["-c", &generate])
                .env("PATH", &path)
                .env("JOB_COMPLETION_INDEX", index.to_string())
                .env("SHARDS", shards.to_string())
                .env("THREADS", job_env("generate-job.yaml", "THREADS")),
        );
    }
    succeed(
        Command::new("/bin/sh")
            .args(["-c", &local(job_command("merge-job.yaml"))])
            .env("PATH", &path),
    );
    assert_eq!(data_set_files(&k8s), expected);
}
