//! foldbench's harness: everything between the command line and the libraries it evaluates.
//!
//! - Data sets: [`scenario_file`] (scenario files), [`generation`] (simulated data sets,
//!   shards, merge), [`dataset`] (the layout on disk), [`coco`] (COCO keypoints),
//!   [`external_dataset`] (COCO keypoints and CTU data sets read in), [`sample_set`] (the annotated
//!   images evaluation and training consume, from any format).
//! - Learning and scoring: [`training`] (the model and the held-out choices, on samples in
//!   memory), [`evaluation`] (recognition scored against the ground truth), [`fold_attempt`] and
//!   [`fold_set`] (folding in simulation from recognised or true landmarks, scored).
//! - Reports: [`report`] (the data model and the folder's writers), [`charts`] (vector charts),
//!   [`overlay`] (the paper's Fig. 2 and other pictures on images), [`recording`] (rerun
//!   recordings of fold attempts), [`regress`] (the baseline check).
//! - [`drape`]: the Cusick drape test of the fabric presets.
//! - [`job`]: the jobs the commands run, end to end; [`sweep`]: a scenario evaluated over a grid
//!   of parameter values (robustness curves).
//!
//! Errors are [`Error`]; long steps report to a [`Progress`]. Nothing here prints.

pub mod charts;
pub mod closed_loop;
pub mod coco;
pub mod dataset;
pub mod demo;
pub mod drape;
pub mod error;
pub mod evaluation;
pub mod external_dataset;
pub mod files;
pub mod fold_attempt;
pub mod fold_set;
pub mod folded_state;
pub mod generation;
pub mod job;
pub mod landmark_error;
pub mod model_file;
pub mod overlay;
pub mod progress;
pub mod recording;
pub mod regress;
pub mod report;
pub mod sample_set;
pub mod scenario_file;
pub mod stats;
pub mod sweep;
pub mod training;

pub use error::{Error, Result};
pub use progress::{NoProgress, Progress};
