//! The harness's error: what went wrong, naming the file, sample or field it concerns, with the
//! underlying error as its source (the binary prints the whole chain on one line).

use std::path::{Path, PathBuf};

/// A harness operation that could not be carried out.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file or folder could not be read, written, created, renamed or listed.
    #[error("{action} {}", path.display())]
    Io {
        action: &'static str,
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A file that should hold an image does not decode as one.
    #[error("{} is not a readable {what} (PNG or JPEG)", path.display())]
    Image {
        path: PathBuf,
        what: &'static str,
        #[source]
        source: image::ImageError,
    },
    /// An image file larger than the [`crate::files::ImageLimits`] in force.
    #[error(
        "{} is a {width}×{height} {what} ({} pixels), over the limit of {max_pixels} pixels",
        path.display(),
        u64::from(*width) * u64::from(*height)
    )]
    ImageTooLarge {
        path: PathBuf,
        what: &'static str,
        width: u32,
        height: u32,
        max_pixels: u64,
    },
    /// An image could not be encoded.
    #[error("encoding {what}")]
    Encode {
        what: &'static str,
        #[source]
        source: image::ImageError,
    },
    /// A JSON file that does not parse as what it should be.
    #[error("{} is not {what}", path.display())]
    Json {
        path: PathBuf,
        what: &'static str,
        #[source]
        source: serde_json::Error,
    },
    /// A value could not be serialised.
    #[error("serialising {what}")]
    Serialize {
        what: &'static str,
        #[source]
        source: serde_json::Error,
    },
    /// A scenario that does not parse or validate.
    #[error("scenario {origin}")]
    Scenario {
        origin: String,
        #[source]
        source: sim::scenario::ScenarioError,
    },
    /// A model file that does not parse, is of another version or is invalid.
    #[error("reading the model {origin}")]
    Model {
        origin: String,
        #[source]
        source: recognizer::ModelError,
    },
    /// Learning from the training samples failed.
    #[error("learning {what}")]
    Training {
        what: String,
        #[source]
        source: recognizer::training::TrainError,
    },
    /// A sample could not be simulated (for a reason other than an unhealthy simulation, which
    /// is a recorded failure).
    #[error("simulating {what}")]
    Simulation {
        what: String,
        #[source]
        source: sim::sample::SampleError,
    },
    /// The drape test of a fabric could not give a drape coefficient.
    #[error("the drape test of {fabric}")]
    Drape {
        fabric: sim::fabric::FabricPreset,
        #[source]
        source: sim::drape::DrapeError,
    },
    /// The fold plan from the ground-truth landmarks, which scores every attempt, failed.
    #[error("planning sample {index} from its ground-truth landmarks")]
    Plan {
        index: usize,
        #[source]
        source: sim::fold_plan::PlanError,
    },
    /// A fold recording could not be written.
    #[error("writing the recording {}", path.display())]
    Recording {
        path: PathBuf,
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// No rerun viewer to stream recordings to at an address (`fold --connect`, `--spawn`).
    #[error("cannot stream to a rerun viewer at {url}: {reason}")]
    LiveViewer { url: String, reason: String },
    /// A data set or report that is not laid out or consistent as it should be.
    #[error("{0}")]
    Invalid(String),
    /// An annotation file of an external data set (COCO, CTU) that does not parse.
    #[error("{} is not {what}: {message}", path.display())]
    Parse {
        path: PathBuf,
        what: &'static str,
        /// The parser's message, on one line (with its line and column where it gives them).
        message: String,
    },
    /// An entry of an annotation or mapping file that parses but is not valid.
    #[error("{}: {entry}: `{field}` {problem}", file.display())]
    Entry {
        file: PathBuf,
        /// Which entry: "annotation 3 (image 7)", "category `towel`".
        entry: String,
        field: String,
        problem: String,
    },
    /// A sweep's parameters, or one of its points, that are not usable.
    #[error(transparent)]
    Sweep(#[from] crate::sweep::SweepError),
    /// An error about one sample of a split.
    #[error("{what} {index}")]
    Sample {
        what: &'static str,
        index: usize,
        #[source]
        source: Box<Error>,
    },
}

/// The harness's result.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// An [`Error::Io`] on `path`.
    pub fn io<'a>(
        action: &'static str,
        path: &'a Path,
    ) -> impl FnOnce(std::io::Error) -> Self + 'a {
        move |source| Self::Io {
            action,
            path: path.to_path_buf(),
            source,
        }
    }

    /// This error, as concerning sample `index` (`what`: e.g. "test sample").
    pub fn in_sample(self, what: &'static str, index: usize) -> Self {
        Self::Sample {
            what,
            index,
            source: Box::new(self),
        }
    }
}

/// An error and its sources on one line, joined by `: `.
pub fn error_chain(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        text.push_str(": ");
        text.push_str(&s.to_string());
        source = s.source();
    }
    text
}
