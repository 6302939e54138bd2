//! `generate` and `merge`: determinism across thread counts, resuming, shards that merge into
//! the whole, a valid COCO file, clear errors for bad scenarios.

use std::collections::{BTreeMap, HashSet};
use std::path::Path;

use crate::{fails_with, foldbench, stderr};

/// One sample per category in the test split, one towel in the training split.
const TINY: &str = "name = \"tiny\"\nseed = 11\n[counts.train]\ntowel = 1\n[counts.test]\ntowel = 1\npants = 1\nshort_sleeved = 1\nlong_sleeved = 1\n";

fn write_scenario(dir: &Path, text: &str) -> String {
    let path = dir.join("scenario.toml");
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

fn generate(scenario: &str, out: &Path, extra: &[&str]) {
    let mut args = vec!["generate", scenario, "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = foldbench(&args);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// Every sample file of a data set (images, masks, annotations) with its bytes.
fn sample_files(out: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut files = BTreeMap::new();
    for split in ["train", "test"] {
        for kind in ["images", "masks", "annotations"] {
            let dir = out.join(split).join(kind);
            let Ok(entries) = std::fs::read_dir(&dir) else {
                continue;
            };
            for e in entries {
                let p = e.unwrap().path();
                files.insert(
                    format!(
                        "{split}/{kind}/{}",
                        p.file_name().unwrap().to_str().unwrap()
                    ),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    files
}

#[test]
fn the_same_scenario_gives_identical_files_with_one_and_two_threads_and_shards_merge_to_the_whole()
{
    let dir = tempfile::tempdir().unwrap();
    let scenario = write_scenario(dir.path(), TINY);
    let (one, two, sharded) = (
        dir.path().join("one"),
        dir.path().join("two"),
        dir.path().join("sharded"),
    );
    generate(&scenario, &one, &["--threads", "1"]);
    generate(&scenario, &two, &["--threads", "2"]);
    let a = sample_files(&one);
    assert_eq!(a.len(), 3 * 5, "{:?}", a.keys());
    assert!(a == sample_files(&two), "1 and 2 threads differ");
    let coco = |d: &Path| std::fs::read(d.join("test/coco.json")).unwrap();
    assert_eq!(coco(&one), coco(&two));

    generate(&scenario, &sharded, &["--shard", "1/2"]);
    // Shard 1 of 2 owns the odd indices only.
    let part = sample_files(&sharded);
    assert!(
        part.keys().all(|k| k.ends_with("00001.png")
            || k.ends_with("00003.png")
            || k.ends_with("00001.json")
            || k.ends_with("00003.json")),
        "{:?}",
        part.keys()
    );
    fails_with(&["merge", sharded.to_str().unwrap()], "do not make a whole");
    generate(&scenario, &sharded, &["--shard", "0/2"]);
    let o = foldbench(&["merge", sharded.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(sample_files(&sharded) == a, "shards differ from the whole");
    assert_eq!(coco(&sharded), coco(&one));
}

#[test]
fn a_rerun_resumes_and_regenerates_only_what_is_missing() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = write_scenario(
        dir.path(),
        "name = \"resume\"\nseed = 3\n[counts.test]\ntowel = 2\n",
    );
    let out = dir.path().join("data");
    generate(&scenario, &out, &[]);
    let before = sample_files(&out);
    std::fs::remove_file(out.join("test/annotations/00001.json")).unwrap();
    let o = foldbench(&["generate", &scenario, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(summary["splits"]["test"]["skipped_existing"], 1);
    assert_eq!(summary["splits"]["test"]["generated"], 1);
    assert!(sample_files(&out) == before);
}

#[test]
fn a_rerun_with_another_seed_or_parameters_makes_the_stale_samples_again() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("data");
    let run = |text: &str| {
        let scenario = write_scenario(dir.path(), text);
        let o = foldbench(&["generate", &scenario, "--out", out.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
        let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        (summary["splits"]["test"].clone(), sample_files(&out))
    };
    let base = "name = \"stale\"\n[counts.test]\ntowel = 2\n";
    let (first, files) = run(&format!("seed = 3\n{base}"));
    assert_eq!(first["generated"], 2);
    // Another seed: every sample is another one.
    let (reseeded, reseeded_files) = run(&format!("seed = 4\n{base}"));
    assert_eq!(
        (&reseeded["generated"], &reseeded["replaced_stale"]),
        (&2.into(), &2.into()),
        "{reseeded}"
    );
    assert!(reseeded_files != files);
    // Another parameter with the same seed: made again, and the same files as a fresh directory.
    let noisy = format!("seed = 4\n{base}[sensor]\nnoise_sigma = 0.05\n");
    let (renoised, renoised_files) = run(&noisy);
    assert_eq!(renoised["replaced_stale"], 2, "{renoised}");
    let fresh = dir.path().join("fresh");
    generate(&write_scenario(dir.path(), &noisy), &fresh, &[]);
    assert!(renoised_files == sample_files(&fresh));
    // The same scenario again: nothing is stale.
    let (again, _) = run(&noisy);
    assert_eq!(
        (&again["skipped_existing"], &again["replaced_stale"]),
        (&2.into(), &0.into())
    );
    // Fewer samples: those beyond the new count go, and the folder is the fresh one's.
    let one =
        "seed = 4\nname = \"stale\"\n[counts.test]\ntowel = 1\n[sensor]\nnoise_sigma = 0.05\n";
    let (fewer, fewer_files) = run(one);
    assert_eq!(
        (&fewer["removed_beyond_counts"], &fewer["skipped_existing"]),
        (&1.into(), &1.into()),
        "{fewer}"
    );
    let fresh_one = dir.path().join("fresh-one");
    generate(&write_scenario(dir.path(), one), &fresh_one, &[]);
    assert!(fewer_files == sample_files(&fresh_one));
}

#[test]
fn the_coco_file_is_valid() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = write_scenario(dir.path(), TINY);
    let out = dir.path().join("data");
    generate(&scenario, &out, &[]);
    let coco: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("test/coco.json")).unwrap()).unwrap();
    let categories = coco["categories"].as_array().unwrap();
    let keypoint_counts: BTreeMap<u64, usize> = categories
        .iter()
        .map(|c| {
            let names = c["keypoints"].as_array().unwrap().len();
            // The skeleton is the closed polygon over the keypoints, 1-based.
            let skeleton = c["skeleton"].as_array().unwrap();
            assert_eq!(skeleton.len(), names);
            for (i, edge) in skeleton.iter().enumerate() {
                assert_eq!(edge[0].as_u64().unwrap() as usize, i + 1);
                assert_eq!(edge[1].as_u64().unwrap() as usize, (i + 1) % names + 1);
            }
            (c["id"].as_u64().unwrap(), names)
        })
        .collect();
    assert_eq!(
        keypoint_counts.values().copied().collect::<Vec<_>>(),
        vec![4, 7, 10, 10]
    );
    let images: BTreeMap<u64, (f64, f64)> = coco["images"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| {
            assert!(
                out.join("test")
                    .join(i["file_name"].as_str().unwrap())
                    .exists()
            );
            (
                i["id"].as_u64().unwrap(),
                (i["width"].as_f64().unwrap(), i["height"].as_f64().unwrap()),
            )
        })
        .collect();
    assert_eq!(images.len(), 4);
    let annotations = coco["annotations"].as_array().unwrap();
    let ids: HashSet<u64> = annotations
        .iter()
        .map(|a| a["id"].as_u64().unwrap())
        .collect();
    assert_eq!(
        ids.len(),
        annotations.len(),
        "annotation ids are not unique"
    );
    for a in annotations {
        let (w, h) = images[&a["image_id"].as_u64().unwrap()];
        let n = keypoint_counts[&a["category_id"].as_u64().unwrap()];
        let k = a["keypoints"].as_array().unwrap();
        assert_eq!(k.len(), 3 * n);
        assert_eq!(a["num_keypoints"].as_u64().unwrap() as usize, n);
        let b: Vec<f64> = a["bbox"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert!(
            b[0] >= 0.0 && b[1] >= 0.0 && b[0] + b[2] <= w && b[1] + b[3] <= h,
            "{b:?}"
        );
        for p in k.chunks(3) {
            let (x, y, v) = (
                p[0].as_f64().unwrap(),
                p[1].as_f64().unwrap(),
                p[2].as_f64().unwrap(),
            );
            assert!(v == 1.0 || v == 2.0);
            // Keypoints lie in their box (within a pixel: continuous coordinates).
            assert!(
                x >= b[0] - 1.0
                    && x <= b[0] + b[2] + 1.0
                    && y >= b[1] - 1.0
                    && y <= b[1] + b[3] + 1.0
            );
        }
        // The RLE covers the image and its garment runs sum to the area.
        let counts: Vec<u64> = a["segmentation"]["counts"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c.as_u64().unwrap())
            .collect();
        assert_eq!(counts.iter().sum::<u64>() as f64, w * h);
        let garment: u64 = counts.iter().skip(1).step_by(2).sum();
        assert_eq!(garment as f64, a["area"].as_f64().unwrap());
    }
}

#[test]
fn preview_writes_one_sample_per_category_and_a_contact_sheet() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = write_scenario(dir.path(), TINY);
    let out = dir.path().join("preview");
    let o = foldbench(&["generate", &scenario, "--preview", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    for c in ["towel", "pants", "short_sleeved", "long_sleeved"] {
        assert!(out.join(format!("{c}.png")).exists() && out.join(format!("{c}.json")).exists());
    }
    let sheet = image::open(out.join("contact_sheet.png")).unwrap();
    assert_eq!((sheet.width(), sheet.height()), (1280, 1024));
}

#[test]
fn bad_scenarios_and_arguments_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    let bad = write_scenario(
        dir.path(),
        "name = \"x\"\nseed = 1\n[counts.test]\ntowel = 1\n[spread]\nwobble = 2\n",
    );
    fails_with(&["generate", &bad, "--out", out], "wobble");
    let bad = write_scenario(
        dir.path(),
        "name = \"x\"\nseed = 1\n[counts.test]\ntowel = 1\n[camera]\ncm_per_px = 5.0\n",
    );
    fails_with(&["generate", &bad, "--out", out], "camera.cm_per_px");
    fails_with(
        &["generate", "/no/such/scenario.toml", "--out", out],
        "reading scenario",
    );
    let ok = write_scenario(dir.path(), TINY);
    let o = foldbench(&["generate", &ok, "--out", out, "--shard", "2/2"]);
    assert!(
        !o.status.success() && stderr(&o).contains("0 ≤ I < N"),
        "{}",
        stderr(&o)
    );
    // `run` on a scenario with an empty split: refused before anything is generated.
    let data = dir.path().join("data");
    let data = data.to_str().unwrap();
    for (counts, split) in [
        ("[counts.train]\ntowel = 1\n", "counts.test"),
        ("[counts.test]\ntowel = 1\n", "counts.train"),
    ] {
        let one_split = write_scenario(dir.path(), &format!("name = \"x\"\nseed = 1\n{counts}"));
        fails_with(&["run", &one_split, "--out", out, "--data", data], split);
    }
    assert!(!Path::new(data).exists());
    // Nothing was written by the failed runs.
    assert!(!Path::new(out).exists());
}
