//! Fuzzing foldbench's inputs on stable Rust: the inputs a user hands it (image bytes, model
//! files, scenario files, COCO files, sample annotations, `regress` baselines and reports,
//! external data sets as COCO keypoints or CTU files, keypoint mappings), each
//! a [`targets::Target`] that must never panic, hang or allocate past the documented limits.
//!
//! - [`targets`]: the targets and their list, [`targets::TARGETS`].
//! - [`seeds`], [`dictionary`]: the real files each target starts from and its format's tokens.
//! - [`mutation`] (bytes) and [`structured`] (`arbitrary`-built images and edited JSON/TOML/YAML
//!   trees): how a case is made from the corpus.
//! - [`runner`]: the seeded loop, panic and hang detection, the regressions folder and its
//!   replay.
//!
//! The `foldbench-fuzz` binary runs it; `fuzz/cargo-fuzz/` has libFuzzer targets over the same
//! functions for nightly toolchains.

pub mod dictionary;
pub mod mutation;
pub mod runner;
pub mod seeds;
pub mod structured;
pub mod targets;
