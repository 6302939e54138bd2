//! Fold recordings: one rerun `.rrd` per attempt ([`Recorder`], behind the `recording` cargo
//! feature, on by default, which brings in the rerun SDK), streamed to a running viewer too when
//! one is given ([`LiveViewer`]), and what an attempt gives it to show.

#[cfg(feature = "recording")]
mod live_viewer;
#[cfg(feature = "recording")]
mod rerun_file;

use sim::cloth_mesh::ClothMesh;
use sim::cloth_world::Table;

#[cfg(feature = "recording")]
pub use live_viewer::{ANSWER_TIMEOUT, LiveViewer};
#[cfg(feature = "recording")]
pub use rerun_file::FoldRecorder as Recorder;

/// The address of a rerun viewer started with its defaults (`rerun`): rerun's
/// `DEFAULT_CONNECT_URL`, spelled out so that it is known without the `recording` feature.
pub const DEFAULT_VIEWER_URL: &str = "rerun+http://127.0.0.1:9876/proxy";

/// A finished recording ([`Recorder::finish`]): its frames on `sim_time`, and what went wrong
/// streaming it to the live viewer, if anything.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FinishedRecording {
    pub frames: usize,
    pub live_error: Option<String>,
}

/// What the camera saw and what the recognizer found there, in pixels.
#[derive(Debug, Clone, Default)]
pub struct CameraView {
    pub jpeg: Vec<u8>,
    pub contour_px: Vec<[f64; 2]>,
    pub polygon_px: Vec<[f64; 2]>,
    pub landmarks: Vec<ViewLandmark>,
}

/// A landmark as the camera view shows it: its name and pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewLandmark {
    pub name: String,
    pub px: [f64; 2],
}

/// The static scene of a recording: the cloth, its colours and start, the table, the camera's
/// view and the frame rate.
#[derive(Debug, Clone, Copy)]
pub struct RecordingScene<'a> {
    pub mesh: &'a ClothMesh,
    pub vertex_colours: &'a [[u8; 3]],
    pub start_cm: &'a [[f64; 3]],
    pub table: Table,
    pub view: Option<&'a CameraView>,
    pub record_rate_hz: f64,
}

/// Without the `recording` feature there is no recorder: a value of this type cannot exist, and
/// asking for one is an error.
#[cfg(not(feature = "recording"))]
#[derive(Debug)]
pub enum Recorder {}

#[cfg(not(feature = "recording"))]
impl Recorder {
    pub fn create(
        path: &std::path::Path,
        _recording_id: &str,
        _scene: &RecordingScene<'_>,
        _live: Option<&LiveViewer>,
    ) -> crate::error::Result<Self> {
        Err(crate::error::Error::Invalid(format!(
            "cannot write {}: foldbench's harness was built without the `recording` feature",
            path.display()
        )))
    }

    pub fn log_text(&mut self, _time_secs: f64, _text: &str) {
        match *self {}
    }

    pub fn log_view(&mut self, _time_secs: f64, _view: &CameraView) {
        match *self {}
    }

    pub fn finish(self) -> crate::error::Result<FinishedRecording> {
        match self {}
    }
}

/// Without the `recording` feature there is nothing to stream to a viewer: a value of this type
/// cannot exist, and asking for one is an error.
#[cfg(not(feature = "recording"))]
#[derive(Debug, Clone)]
pub enum LiveViewer {}

#[cfg(not(feature = "recording"))]
impl LiveViewer {
    fn unavailable() -> crate::error::Error {
        crate::error::Error::Invalid(
            "cannot stream to a viewer: foldbench's harness was built without the `recording` \
             feature"
                .to_owned(),
        )
    }

    pub fn connect(_url: &str) -> crate::error::Result<Self> {
        Err(Self::unavailable())
    }

    pub fn spawn() -> crate::error::Result<Self> {
        Err(Self::unavailable())
    }

    pub fn url(&self) -> &str {
        match *self {}
    }
}

#[cfg(not(feature = "recording"))]
impl sim::folding::FoldObserver for Recorder {}
