//! The recognizer sees only pixels: its normal dependency tree (what a user of the crate
//! compiles) holds nothing of the simulator, the renderer or the recorder.

use std::process::Command;

#[test]
fn the_recognizers_normal_dependencies_hold_no_simulator_renderer_or_recorder() {
    let output = Command::new(env!("CARGO"))
        .args([
            "tree",
            "--offline",
            "-p",
            "recognizer",
            "-e",
            "normal",
            "--prefix",
            "none",
            "--format",
            "{p}",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo runs");
    assert!(
        output.status.success(),
        "cargo tree failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let tree = String::from_utf8_lossy(&output.stdout);
    let crates: Vec<&str> = tree
        .lines()
        .filter_map(|line| line.split_whitespace().next())
        .collect();
    // The tree is the real one: the recognizer and what it does use are in it.
    for present in ["recognizer", "garment", "nalgebra"] {
        assert!(
            crates.contains(&present),
            "{present} missing from {crates:?}"
        );
    }
    for absent in [
        "sim",
        "rapier3d",
        "parry3d",
        "tiny-skia",
        "rerun",
        "harness",
    ] {
        assert!(!crates.contains(&absent), "{absent} in {crates:?}");
    }
}
