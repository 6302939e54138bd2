//! Fold recordings: one rerun `.rrd` per attempt ([`Recorder`], behind the `recording` cargo
//! feature, on by default, which brings in the rerun SDK), and what an attempt gives it to show.

#[cfg(feature = "recording")]
mod rerun_file;

use sim::cloth_mesh::ClothMesh;
use sim::cloth_world::Table;

#[cfg(feature = "recording")]
pub use rerun_file::FoldRecorder as Recorder;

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

    pub fn finish(self) -> crate::error::Result<usize> {
        match self {}
    }
}

#[cfg(not(feature = "recording"))]
impl sim::folding::FoldObserver for Recorder {}
