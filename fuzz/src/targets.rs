//! The fuzz targets: each feeds one kind of user input, as raw bytes, through the code that reads
//! it in foldbench, and must return (an `Ok` or a typed error) without panicking, hanging or
//! allocating beyond the documented limits.
//!
//! A target's result is an [`Outcome`]: a signature of what happened (`Ok`, or the error chain
//! with its digits removed), which the engine uses as cheap feedback (an input with an unseen
//! outcome joins the corpus). Text targets read their bytes as lossy UTF-8, a superset of what
//! the harness's `read_to_string` accepts.
//!
//! [`TARGETS`] lists every target. A reader `fn(&str) -> Result<T, E>` becomes a target in one
//! line, e.g. for a TOML reader:
//!
//! ```text
//! Target::text("mapping", |t| outcome(KeypointMap::parse(t, Path::new(ORIGIN))), Format::Toml, seeds::KEYPOINT_MAPS, dictionary::KEYPOINT_MAP),
//! ```
//!
//! The external data set readers read files: their targets write each case into a folder of
//! this thread's, next to the images the seeds name ([`seeds::EXTERNAL_IMAGES`]), and read it
//! from there.
//!
//! Cost per case: the readers are linear in the input; `image` decodes (bounded by
//! [`harness::files::ImageLimits`]) and, for images of at least 16×16 px, runs the
//! whole recognizer (segmentation at the model's fixed working size, then five model fits);
//! the external data set targets write the case and read back images of a few pixels.

use std::path::Path;

use garment::Category;
use harness::coco::Coco;
use harness::error::error_chain;
use harness::external_dataset::keypoint_map::{CategoryLookup, KeypointMap};
use harness::regress;
use harness::sample_set::{SampleSet, SetOptions};
use recognizer::{CategoryChoice, Model, Recognizer};
use sim::sample::Annotation;
use sim::scenario::{Scenario, Split};

use crate::dictionary;
use crate::seeds;

/// A signature of a case's result: 0 for success, else a hash of the error's shape.
pub type Outcome = u64;

/// What a target's input looks like, for the structure-aware cases.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Json,
    Toml,
    Yaml,
    Image,
}

/// How a target reads its input.
#[derive(Debug, Clone, Copy)]
enum Reader {
    Bytes(fn(&[u8]) -> Outcome),
    Text(fn(&str) -> Outcome),
}

/// One fuzz target.
#[derive(Debug, Clone, Copy)]
pub struct Target {
    pub name: &'static str,
    reader: Reader,
    pub format: Format,
    /// Seed files, embedded.
    pub seed_files: &'static [&'static [u8]],
    /// Seeds made in code (encoded images, the default model).
    pub made_seeds: fn() -> Vec<Vec<u8>>,
    /// Tokens the mutator inserts: the format's keys and syntax.
    pub dictionary: &'static [&'static str],
}

fn no_seeds() -> Vec<Vec<u8>> {
    Vec::new()
}

impl Target {
    /// A target over raw bytes.
    pub const fn bytes(
        name: &'static str,
        run: fn(&[u8]) -> Outcome,
        format: Format,
        seed_files: &'static [&'static [u8]],
        dictionary: &'static [&'static str],
    ) -> Self {
        Self {
            name,
            reader: Reader::Bytes(run),
            format,
            seed_files,
            made_seeds: no_seeds,
            dictionary,
        }
    }

    /// A target over text.
    pub const fn text(
        name: &'static str,
        run: fn(&str) -> Outcome,
        format: Format,
        seed_files: &'static [&'static [u8]],
        dictionary: &'static [&'static str],
    ) -> Self {
        Self {
            name,
            reader: Reader::Text(run),
            format,
            seed_files,
            made_seeds: no_seeds,
            dictionary,
        }
    }

    /// This target with seeds made in code besides its files.
    pub const fn with_made_seeds(self, made_seeds: fn() -> Vec<Vec<u8>>) -> Self {
        Self { made_seeds, ..self }
    }

    /// Runs one input.
    pub fn run(&self, input: &[u8]) -> Outcome {
        match self.reader {
            Reader::Bytes(run) => run(input),
            Reader::Text(run) => run(&String::from_utf8_lossy(input)),
        }
    }

    /// Every seed: the files, then those made in code.
    pub fn seeds(&self) -> Vec<Vec<u8>> {
        let mut seeds: Vec<Vec<u8>> = self.seed_files.iter().map(|s| s.to_vec()).collect();
        seeds.extend((self.made_seeds)());
        seeds
    }
}

/// Every target, in the order `--target all` runs them.
pub const TARGETS: &[Target] = &[
    Target::bytes("image", image, Format::Image, seeds::IMAGES, &[])
        .with_made_seeds(seeds::encoded_images),
    Target::text(
        "model",
        model,
        Format::Json,
        seeds::MODELS,
        dictionary::MODEL,
    )
    .with_made_seeds(seeds::default_model),
    Target::text(
        "scenario",
        scenario,
        Format::Toml,
        seeds::SCENARIOS,
        dictionary::SCENARIO,
    ),
    Target::text("coco", coco, Format::Json, seeds::COCO, dictionary::COCO),
    Target::text(
        "annotation",
        annotation,
        Format::Json,
        seeds::ANNOTATIONS,
        dictionary::ANNOTATION,
    ),
    Target::text(
        "regress",
        regress,
        Format::Json,
        seeds::REGRESS,
        dictionary::REGRESS,
    ),
    Target::text(
        "coco-keypoints",
        coco_keypoints,
        Format::Json,
        seeds::COCO_KEYPOINTS,
        dictionary::COCO_KEYPOINTS,
    ),
    Target::text("ctu", ctu, Format::Yaml, seeds::CTU, dictionary::CTU),
    Target::text(
        "keypoint-map",
        keypoint_map,
        Format::Toml,
        seeds::KEYPOINT_MAPS,
        dictionary::KEYPOINT_MAP,
    ),
];

/// The target named `name`.
pub fn find(name: &str) -> Option<&'static Target> {
    TARGETS.iter().find(|t| t.name == name)
}

/// The outcome of a result: 0 for `Ok`, else the FNV-1a hash of the error chain's shape: its
/// first line without digits and without what it quotes of the input (so one kind of error at
/// another place or of another value is the same outcome).
pub fn outcome<T, E: std::error::Error>(result: Result<T, E>) -> Outcome {
    let Err(e) = result else {
        return 0;
    };
    let chain = error_chain(&e);
    let (mut quoted, mut escaped) = (false, false);
    chain
        .bytes()
        .take_while(|&b| b != b'\n')
        .filter(|&b| {
            // A quote escaped inside a quoted value (`"a\"b"`) neither opens nor closes one.
            let quote = !escaped && matches!(b, b'"' | b'`' | b'\'');
            escaped = !escaped && b == b'\\';
            quoted ^= quote;
            !quote && !quoted && b.is_ascii() && !b.is_ascii_digit()
        })
        .fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
        })
        .max(1)
}

/// The path errors name: fuzz inputs come from no file.
const ORIGIN: &str = "fuzz-input";

/// Bytes decoded as the harness decodes an image file, within the default limits.
pub fn decode_rgb(bytes: &[u8]) -> Result<image::RgbImage, harness::error::Error> {
    let limits = harness::files::ImageLimits::default();
    harness::files::decode_image(bytes, Path::new(ORIGIN), "image", limits).map(|i| i.to_rgb8())
}

/// Image bytes decoded as the harness reads an image file, then recognised with the default
/// model: the category given (each of the four) and `auto`.
pub fn image(bytes: &[u8]) -> Outcome {
    let image = match decode_rgb(bytes) {
        Ok(image) => image,
        Err(e) => return outcome(Err::<(), _>(e)),
    };
    thread_local! {
        static RECOGNIZER: Recognizer =
            Recognizer::new(Model::default()).expect("the default model is valid");
    }
    RECOGNIZER.with(|recognizer| {
        let segmented = match recognizer.segment(&image) {
            Ok(s) => s,
            Err(e) => return outcome(Err::<(), _>(e)),
        };
        let choices = Category::ALL
            .map(CategoryChoice::Known)
            .into_iter()
            .chain([CategoryChoice::Auto]);
        choices.fold(0, |signature: Outcome, choice| {
            signature.rotate_left(7) ^ outcome(recognizer.recognize_segmented(&segmented, choice))
        })
    })
}

/// A model file's text, parsed and validated as the harness reads a model file; a valid model
/// then recognises a small drawn garment, so that every parameter a file may set is exercised.
pub fn model(text: &str) -> Outcome {
    let model = match harness::model_file::ModelFile::from_text(text.to_string(), ORIGIN) {
        Ok(m) => m,
        Err(e) => return outcome(Err::<(), _>(e)),
    };
    let image = seeds::small_scene();
    outcome(
        model
            .recognizer
            .recognize(&image, CategoryChoice::Auto)
            .and_then(|_| {
                model
                    .recognizer
                    .recognize(&image, CategoryChoice::Known(Category::Towel))
            }),
    )
}

/// A scenario file's text, parsed and validated; a valid scenario then lists its samples and
/// their seeds as generation does, and must hold what validation promises.
pub fn scenario(text: &str) -> Outcome {
    let scenario = match Scenario::from_toml(text) {
        Ok(s) => s,
        Err(e) => return outcome(Err::<(), _>(e)),
    };
    for split in Split::ALL {
        let counts = scenario.counts.of(split);
        let total = Category::ALL
            .iter()
            .try_fold(0usize, |sum, &c| sum.checked_add(counts.get(c)));
        assert!(
            total.is_some_and(|t| t <= sim::scenario::MAX_SPLIT_SAMPLES),
            "a validated scenario has at most {} samples in a split: {counts:?}",
            sim::scenario::MAX_SPLIT_SAMPLES
        );
        for (index, _category) in scenario.samples(split) {
            std::hint::black_box(scenario.sample_seed(split, index));
        }
    }
    std::hint::black_box(harness::scenario_file::default_report_dir(&scenario));
    0
}

/// A COCO file's text as evaluation and `merge` read it: parsed, merged with itself (a
/// duplicate-id error) and alone, and written back.
pub fn coco(text: &str) -> Outcome {
    let coco: Coco = match harness::files::parse_json(text, Path::new(ORIGIN), "a COCO file") {
        Ok(c) => c,
        Err(e) => return outcome(Err::<(), _>(e)),
    };
    let twice = harness::coco::merge(vec![coco.clone(), coco.clone()]).map_err(Message);
    let once = harness::coco::merge(vec![coco]).map_err(Message);
    if let Ok(merged) = &once {
        std::hint::black_box(harness::files::json_bytes(merged)).expect("a COCO file serialises");
    }
    outcome(twice).rotate_left(7) ^ outcome(once)
}

/// A sample annotation's text as the data set reader parses it, then turned into its COCO entry
/// as generation does.
pub fn annotation(text: &str) -> Outcome {
    let annotation: Annotation =
        match harness::files::parse_json(text, Path::new(ORIGIN), "a sample annotation") {
            Ok(a) => a,
            Err(e) => return outcome(Err::<(), _>(e)),
        };
    std::hint::black_box(harness::coco::entry(0, &annotation));
    0
}

/// Text read both as a `regress` baseline (compared with the seed report) and as a report
/// (compared with the seed baseline and turned into a new baseline keeping its tolerances).
pub fn regress(text: &str) -> Outcome {
    let path = Path::new(ORIGIN);
    let reference_report = regress::parse_report(seeds::REPORT, path).expect("the seed report");
    let reference_baseline =
        regress::parse_baseline(seeds::BASELINE, path).expect("the seed baseline");
    let as_baseline = regress::parse_baseline(text, path)
        .map(|baseline| std::hint::black_box(regress::compare(&reference_report, &baseline)));
    let as_report = regress::parse_report(text, path).map(|report| {
        std::hint::black_box(regress::compare(&report, &reference_baseline));
        std::hint::black_box(regress::baseline_from(&report, Some(&reference_baseline)));
    });
    outcome(as_baseline).rotate_left(7) ^ outcome(as_report)
}

thread_local! {
    /// This thread's data set folder, holding the images the external data set seeds name.
    static EXTERNAL_FOLDER: tempfile::TempDir = external_folder();
}

/// A new temporary folder with the images of [`seeds::EXTERNAL_IMAGES`] (a colour gradient each).
fn external_folder() -> tempfile::TempDir {
    let dir = tempfile::Builder::new()
        .prefix("foldbench-fuzz-")
        .tempdir()
        .expect("a temporary folder");
    for image in seeds::EXTERNAL_IMAGES {
        let pixels = image::RgbImage::from_fn(image.width_px, image.height_px, |x, y| {
            image::Rgb([(40 * x) as u8, (60 * y) as u8, 128])
        });
        let png = harness::files::rgb_png_bytes(&pixels).expect("a PNG encodes");
        harness::files::write_atomic(&dir.path().join(image.file_name), &png)
            .expect("the temporary folder is writable");
    }
    dir
}

/// `text` written as `file_name` in this thread's data set folder and read with `read` and the
/// default options; each image of a set read is then read as evaluation and training read it:
/// its pixels, then its truth mask at their size.
fn external_set(
    text: &str,
    file_name: &str,
    read: fn(&Path, &SetOptions) -> harness::Result<SampleSet>,
) -> Outcome {
    EXTERNAL_FOLDER.with(|dir| {
        let file = dir.path().join(file_name);
        std::fs::write(&file, text).expect("the temporary folder is writable");
        let set = match read(&file, &SetOptions::default()) {
            Ok(set) => set,
            Err(e) => return outcome(Err::<(), _>(e)),
        };
        set.images.iter().fold(0, |signature, image| {
            let truth = harness::files::read_rgb(&image.image)
                .and_then(|pixels| image.truth_mask(pixels.width(), pixels.height()));
            signature.rotate_left(7) ^ outcome(truth)
        })
    })
}

/// A COCO keypoints file's text read as an external data set (`evaluate --data coco.json`).
pub fn coco_keypoints(text: &str) -> Outcome {
    external_set(text, "coco.json", harness::external_dataset::read_coco)
}

/// A CTU annotation's text read as an external data set (`evaluate --data annotation.yaml`).
pub fn ctu(text: &str) -> Outcome {
    external_set(text, "annotation.yaml", harness::external_dataset::read_ctu)
}

/// A keypoint mapping's text, parsed and validated as `--keypoints FILE` is; each category a
/// valid mapping maps then maps two namings of its landmarks, foldbench's names and the CTU
/// data set's nodes ([`seeds::ctu_nodes`]), on a polygon clockwise on screen and on its mirror
/// image (which `mirror_counterclockwise` relabels), and must give every landmark. A category
/// is accepted when one of the namings maps.
pub fn keypoint_map(text: &str) -> Outcome {
    let map = match KeypointMap::parse(text, Path::new(ORIGIN)) {
        Ok(map) => map,
        Err(e) => return outcome(Err::<(), _>(e)),
    };
    map.known_categories()
        .into_iter()
        .fold(0, |signature: Outcome, name| {
            let lookup = map.category(name);
            let CategoryLookup::Mapped(category_map) = lookup else {
                panic!("`{name}`, a category the mapping lists, looks up as {lookup:?}");
            };
            let category = category_map.category;
            let naming = |names: &[&str]| {
                [1.0, -1.0]
                    .into_iter()
                    .fold(0, |signature: Outcome, mirror| {
                        let n = names.len() as f64;
                        let keypoints = names.iter().enumerate().map(|(i, &name)| {
                            let (sin, cos) = (std::f64::consts::TAU * i as f64 / n).sin_cos();
                            (name, Some([20.0 + mirror * 10.0 * cos, 20.0 + 10.0 * sin]))
                        });
                        let mapped = category_map.map(keypoints);
                        if let Ok(m) = &mapped {
                            let count = m.landmarks_px.as_ref().map(Vec::len);
                            assert_eq!(count, Some(category.landmark_count()), "{mapped:?}");
                        }
                        signature.rotate_left(7) ^ outcome(mapped)
                    })
            };
            let best = naming(category.landmark_names()).min(naming(seeds::ctu_nodes(category)));
            signature.rotate_left(7) ^ best
        })
}

/// An error that is only a message (the COCO merge's).
#[derive(Debug)]
struct Message(String);

impl std::fmt::Display for Message {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Message {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_seeds_reach_the_end_of_the_model_and_image_targets() {
        let recognizer = Recognizer::new(Model::default()).unwrap();
        let auto = recognizer.recognize(&seeds::small_scene(), CategoryChoice::Auto);
        assert!(auto.is_ok(), "{:?}", auto.err());
        // The default model recognises the small scene: the model target's fits run to the end.
        assert_eq!(model(&Model::default().to_json()), 0);
        let png = harness::files::rgb_png_bytes(&seeds::small_scene()).unwrap();
        assert_eq!(decode_rgb(&png).unwrap(), seeds::small_scene());
        let towel = recognizer
            .recognize(
                &seeds::small_scene(),
                CategoryChoice::Known(Category::Towel),
            )
            .unwrap();
        assert_eq!(towel.landmarks.len(), 4);
    }

    #[test]
    fn the_external_seeds_read_whole_and_break_where_expected() {
        for seed in seeds::COCO_KEYPOINTS {
            assert_eq!(coco_keypoints(std::str::from_utf8(seed).unwrap()), 0);
        }
        for seed in seeds::CTU {
            assert_eq!(ctu(std::str::from_utf8(seed).unwrap()), 0);
        }
        for seed in seeds::KEYPOINT_MAPS {
            assert_eq!(keypoint_map(std::str::from_utf8(seed).unwrap()), 0);
        }
        // An image named but absent, a mask of another size than its image, a mapping that
        // maps no CTU name: errors, not successes.
        let towels = std::str::from_utf8(seeds::COCO_KEYPOINTS[0]).unwrap();
        assert_ne!(coco_keypoints(&towels.replace("b.png", "c.png")), 0);
        let mask_too_small = towels.replace(
            "\"file_name\": \"b.png\", \"width\": 4, \"height\": 4",
            "\"file_name\": \"a.png\"",
        );
        assert_ne!(mask_too_small, towels);
        assert_ne!(coco_keypoints(&mask_too_small), 0);
        let polo = std::str::from_utf8(seeds::CTU[0]).unwrap();
        assert_ne!(ctu(&polo.replace("a.png", "c.png")), 0);
        let ctu_map = std::str::from_utf8(seeds::KEYPOINT_MAPS[0]).unwrap();
        let misnamed = ctu_map.replace(
            "\"top-left\" = \"top_left\"",
            "\"top-leftish\" = \"top_left\"",
        );
        assert_ne!(misnamed, ctu_map);
        assert!(KeypointMap::parse(&misnamed, Path::new(ORIGIN)).is_ok());
        assert_ne!(keypoint_map(&misnamed), 0);
    }

    #[test]
    fn an_outcome_ignores_digits_and_quoted_values_but_not_the_kind_of_error() {
        let e = |text: &str| outcome(Err::<(), _>(Message(text.to_string())));
        assert_eq!(
            e("field `a` is 12 at line 3"),
            e("field `bcd` is 7 at line 40")
        );
        assert_ne!(e("field `a` is 12"), e("value `a` is 12"));
        assert_eq!(e(r#"string "a\"b" at 1"#), e(r#"string "c" at 2"#));
        assert_eq!(outcome(Ok::<(), Message>(())), 0);
        assert_ne!(e(""), 0);
    }
}
