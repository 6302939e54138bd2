//! One rerun recording (`.rrd`) per fold attempt, written while the simulation runs.
//!
//! Coordinates: the simulator's world frame, stated once on `world` as right-handed, Y up, in
//! centimetres; the table top is Y = 0. Time: the `sim_time` timeline (seconds of simulated
//! time), one frame per `1 / record_rate_hz` (the simulation steps faster; frames in between are
//! dropped).
//!
//! Entities: `world/table` (a box), `world/cloth` (a Mesh3D: triangles and vertex colours from
//! the garment's fabric logged once, vertex positions per frame), `world/grasped` (the particles
//! the grippers hold), `world/arms/{left,right}` (base, shoulder, elbow, wrist, gripper as a line
//! strip), `world/plan/fold_K/{line,trajectory}` (the fold line and the planned gripper paths,
//! from the fold's start), `world/grasps/fold_K/pass_P/option_O/{left,right}` (each grasp's taken
//! particles as it closed, logged again with its outcome at the release, coloured by outcome:
//! held green, slipped orange, passed over grey; with `point`, where the gripper closed, the
//! planned point plus its positioning error, labelled with the outcome), `camera/image` (the bird's-eye image the recognizer saw, with
//! `contour`, `polygon` and `landmarks`, at time 0, and again at each later look: the closed
//! loop's view after a fold, with the folded-state model as found), and `log` (a text log of
//! every step, look and score).
//!
//! The file is written beside its destination and renamed into place by [`FoldRecorder::finish`],
//! so a recording is either whole or absent.

use std::path::{Path, PathBuf};

use rerun::{RecordingStream, RecordingStreamBuilder};
use sim::arm::ARM_NAMES;
use sim::folding::{FoldFrame, FoldObserver, GraspOutcome, GraspRecord};
use sim::g_fold::GFold;

use super::{CameraView, FinishedRecording, LiveViewer, RecordingScene};
use crate::error::{Error, Result};

type BoxedError = Box<dyn std::error::Error + Send + Sync>;

/// Writes one attempt's recording, and streams it to a live viewer when one is given.
pub struct FoldRecorder {
    stream: RecordingStream,
    live: Option<LiveStream>,
    temporary: PathBuf,
    path: PathBuf,
    frame_period_secs: f64,
    next_frame_secs: f64,
    frames: usize,
    extent_cm: f64,
    centre_cm: [f64; 2],
    error: Option<BoxedError>,
}

/// The recording streamed to a viewer as it is written. The file is the record: what goes wrong
/// here is kept apart and does not fail the recording.
struct LiveStream {
    stream: RecordingStream,
    url: String,
    error: Option<String>,
}

impl LiveStream {
    /// Waits up to [`LIVE_FLUSH_TIMEOUT`] for the viewer to take what is left; what went wrong
    /// on the way, if anything.
    fn finish(self) -> Option<String> {
        let flushed = self.stream.flush_with_timeout(LIVE_FLUSH_TIMEOUT);
        let error = self.error.or(flushed.err().map(|e| e.to_string()));
        error.map(|e| format!("{}: {e}", self.url))
    }
}

/// How long a finished attempt waits for a live viewer to take the rest of its recording.
const LIVE_FLUSH_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(30);

impl std::fmt::Debug for FoldRecorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FoldRecorder")
            .field("path", &self.path)
            .field("frames", &self.frames)
            .finish_non_exhaustive()
    }
}

fn f32x3(p: [f64; 3]) -> [f32; 3] {
    p.map(|v| v as f32)
}

fn f32x2(p: [f64; 2]) -> [f32; 2] {
    p.map(|v| v as f32)
}

impl FoldRecorder {
    /// Starts the recording `path` (named `recording_id` in the viewer), streamed to `live` too
    /// when given, with the static scene and the cloth at its start as the frame at time 0.
    pub fn create(
        path: &Path,
        recording_id: &str,
        scene: &RecordingScene<'_>,
        live: Option<&LiveViewer>,
    ) -> Result<Self> {
        let failed = |source: BoxedError| Error::Recording {
            path: path.to_path_buf(),
            source,
        };
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .ok_or_else(|| failed("the path does not name a file".into()))?;
        let temporary = path.with_file_name(format!(".{name}.partial"));
        let stream = RecordingStreamBuilder::new("foldbench")
            .recording_id(recording_id)
            .save(&temporary)
            .map_err(|e| failed(e.into()))?;
        let start_cm = scene.start_cm;
        let n = start_cm.len().max(1) as f64;
        let centre_cm = [
            start_cm.iter().map(|p| p[0]).sum::<f64>() / n,
            start_cm.iter().map(|p| p[2]).sum::<f64>() / n,
        ];
        let extent_cm = start_cm
            .iter()
            .map(|p| (p[0] - centre_cm[0]).hypot(p[2] - centre_cm[1]))
            .fold(0.0, f64::max);
        let live = live
            .map(|viewer| -> Result<LiveStream> {
                Ok(LiveStream {
                    stream: viewer.stream(recording_id)?,
                    url: viewer.url().to_owned(),
                    error: None,
                })
            })
            .transpose()?;
        let mut recorder = Self {
            stream,
            live,
            temporary,
            path: path.to_path_buf(),
            frame_period_secs: 1.0 / scene.record_rate_hz,
            next_frame_secs: 0.0,
            frames: 0,
            extent_cm,
            centre_cm,
            error: None,
        };
        recorder.log_scene(scene);
        if let Some(e) = recorder.error.take() {
            let _ = std::fs::remove_file(&recorder.temporary);
            return Err(failed(e));
        }
        Ok(recorder)
    }

    /// Sets the `sim_time` of what is logged next.
    fn set_time_secs(&self, time_secs: f64) {
        self.stream.set_duration_secs("sim_time", time_secs);
        if let Some(live) = &self.live {
            live.stream.set_duration_secs("sim_time", time_secs);
        }
    }

    /// Logs `what` at `path`, in the file (static: with no time) and to the live viewer.
    fn log_to_each<AS: ?Sized + rerun::AsComponents>(
        &mut self,
        path: impl Into<rerun::EntityPath>,
        what: &AS,
        is_static: bool,
    ) {
        let path = path.into();
        let log = |stream: &RecordingStream, path: rerun::EntityPath| {
            if is_static {
                stream.log_static(path, what)
            } else {
                stream.log(path, what)
            }
        };
        if let Some(live) = &mut self.live
            && let Err(e) = log(&live.stream, path.clone())
        {
            live.error.get_or_insert_with(|| e.to_string());
        }
        let result = log(&self.stream, path);
        self.keep_error(result);
    }

    fn log<AS: ?Sized + rerun::AsComponents>(
        &mut self,
        path: impl Into<rerun::EntityPath>,
        what: &AS,
    ) {
        self.log_to_each(path, what, false);
    }

    fn log_static<AS: ?Sized + rerun::AsComponents>(
        &mut self,
        path: impl Into<rerun::EntityPath>,
        what: &AS,
    ) {
        self.log_to_each(path, what, true);
    }

    fn log_scene(&mut self, scene: &RecordingScene<'_>) {
        let RecordingScene {
            mesh,
            vertex_colours,
            start_cm,
            table,
            view,
            ..
        } = *scene;
        self.log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Y_UP());
        self.log_static(
            "world/description",
            &rerun::TextDocument::new(
                "World frame of the simulator: right-handed, Y up, centimetres; the table top is \
                 Y = 0. Time: `sim_time`, simulated seconds.",
            ),
        );
        const SLAB_CM: f32 = 2.0;
        self.log_static(
            "world/table",
            &rerun::Boxes3D::from_centers_and_half_sizes(
                [[0.0, -SLAB_CM / 2.0, 0.0]],
                [[
                    table.half_size_cm[0] as f32,
                    SLAB_CM / 2.0,
                    table.half_size_cm[1] as f32,
                ]],
            )
            .with_colors([rerun::Color::from_rgb(150, 110, 70)])
            .with_fill_mode(rerun::FillMode::Solid),
        );
        self.log_static(
            "world/cloth",
            &rerun::Mesh3D::new(start_cm.iter().map(|p| f32x3(*p)))
                .with_triangle_indices(mesh.triangles.iter().copied())
                .with_vertex_colors(
                    vertex_colours
                        .iter()
                        .map(|c| rerun::Color::from_rgb(c[0], c[1], c[2])),
                ),
        );
        if let Some(view) = view {
            self.log_view(0.0, view);
        }
        self.set_time_secs(0.0);
        self.log(
            "world/cloth",
            &rerun::Mesh3D::update_fields()
                .with_vertex_positions(start_cm.iter().map(|p| f32x3(*p))),
        );
        self.frames = 1;
        self.next_frame_secs = self.frame_period_secs;
    }

    /// What the camera saw at `time_secs` and what was found there: the image on `camera/image`,
    /// the contour, the matched polygon and the landmarks (or folded-state corners) on it; at 0,
    /// the view the plan came from, later the closed loop's looks after a fold.
    pub fn log_view(&mut self, time_secs: f64, view: &CameraView) {
        self.set_time_secs(time_secs);
        self.log(
            "camera/image",
            &rerun::EncodedImage::from_file_contents(view.jpeg.clone())
                .with_media_type(rerun::MediaType::JPEG),
        );
        let closed = |points: &[[f64; 2]]| -> Vec<[f32; 2]> {
            points
                .iter()
                .chain(points.first())
                .map(|p| f32x2(*p))
                .collect()
        };
        self.log(
            "camera/image/contour",
            &rerun::LineStrips2D::new([closed(&view.contour_px)])
                .with_colors([rerun::Color::from_rgb(0, 200, 255)]),
        );
        self.log(
            "camera/image/polygon",
            &rerun::LineStrips2D::new([closed(&view.polygon_px)])
                .with_colors([rerun::Color::from_rgb(255, 220, 0)]),
        );
        self.log(
            "camera/image/landmarks",
            &rerun::Points2D::new(view.landmarks.iter().map(|l| f32x2(l.px)))
                .with_labels(view.landmarks.iter().map(|l| l.name.clone()))
                .with_radii([6.0])
                .with_colors([rerun::Color::from_rgb(255, 40, 40)]),
        );
    }

    /// A line in the text log at simulated time `time_secs`.
    pub fn log_text(&mut self, time_secs: f64, text: &str) {
        self.set_time_secs(time_secs);
        self.log("log", &rerun::TextLog::new(text.to_string()));
    }

    fn keep_error<E: std::error::Error + Send + Sync + 'static>(&mut self, result: Result<(), E>) {
        if let Err(e) = result {
            self.error.get_or_insert_with(|| Box::new(e));
        }
    }

    /// Flushes the recording and renames it into place; then waits for the live viewer, if any.
    pub fn finish(mut self) -> Result<FinishedRecording> {
        let failed = |path: &Path, source: BoxedError| Error::Recording {
            path: path.to_path_buf(),
            source,
        };
        if let Some(e) = self.error.take() {
            let _ = std::fs::remove_file(&self.temporary);
            return Err(failed(&self.path, e));
        }
        self.stream
            .flush_blocking()
            .map_err(|e| failed(&self.path, e.into()))?;
        drop(self.stream);
        std::fs::rename(&self.temporary, &self.path)
            .map_err(Error::io("renaming the finished recording to", &self.path))?;
        Ok(FinishedRecording {
            frames: self.frames,
            live_error: self.live.and_then(LiveStream::finish),
        })
    }

    /// The temporary file being written (removed by `finish` on error).
    #[cfg(test)]
    pub fn temporary_path(&self) -> &Path {
        &self.temporary
    }
}

impl FoldObserver for FoldRecorder {
    fn fold_started(&mut self, time_secs: f64, fold: usize, motion: &GFold, arms: &[usize]) {
        self.set_time_secs(time_secs);
        let n = motion.line.normal;
        let direction = [-n[1], n[0]];
        let centre = motion.line.foot(self.centre_cm);
        let half = self.extent_cm + 5.0;
        let line = [-half, half].map(|t| {
            [
                (centre[0] + t * direction[0]) as f32,
                0.3,
                (centre[1] + t * direction[1]) as f32,
            ]
        });
        self.log(
            format!("world/plan/fold_{}/line", fold + 1),
            &rerun::LineStrips3D::new([line]).with_colors([rerun::Color::from_rgb(255, 60, 60)]),
        );
        const SAMPLES: usize = 48;
        let paths: Vec<Vec<[f32; 3]>> = (0..motion.starts_cm.len())
            .map(|g| {
                (0..=SAMPLES)
                    .map(|i| {
                        f32x3(
                            motion.position_cm(g, motion.duration_secs * i as f64 / SAMPLES as f64),
                        )
                    })
                    .collect()
            })
            .collect();
        let labels: Vec<String> = arms
            .iter()
            .map(|&a| format!("{} arm", ARM_NAMES[a]))
            .collect();
        self.log(
            format!("world/plan/fold_{}/trajectory", fold + 1),
            &rerun::LineStrips3D::new(paths)
                .with_labels(labels)
                .with_colors([rerun::Color::from_rgb(255, 170, 0)]),
        );
    }

    fn frame(&mut self, frame: &FoldFrame<'_>) {
        if frame.time_secs + 1e-9 < self.next_frame_secs {
            return;
        }
        self.next_frame_secs += self.frame_period_secs;
        while self.next_frame_secs <= frame.time_secs + 1e-9 {
            self.next_frame_secs += self.frame_period_secs;
        }
        self.frames += 1;
        self.set_time_secs(frame.time_secs);
        self.log(
            "world/cloth",
            &rerun::Mesh3D::update_fields()
                .with_vertex_positions(frame.positions_cm.iter().map(|p| f32x3(*p))),
        );
        let grasped: Vec<[f32; 3]> = frame
            .grasped
            .iter()
            .flat_map(|g| g.iter())
            .map(|&i| f32x3(frame.positions_cm[i as usize]))
            .collect();
        self.log(
            "world/grasped",
            &rerun::Points3D::new(grasped)
                .with_radii([0.5])
                .with_colors([rerun::Color::from_rgb(255, 0, 200)]),
        );
        for (arm, pose) in frame.arms.iter().enumerate() {
            let strip = pose.joints().map(f32x3);
            self.log(
                format!("world/arms/{}", ARM_NAMES[arm]),
                &rerun::LineStrips3D::new([strip])
                    .with_radii([1.5])
                    .with_colors([rerun::Color::from_rgb(90, 90, 110)]),
            );
        }
    }

    fn event(&mut self, time_secs: f64, text: &str) {
        self.log_text(time_secs, text);
    }

    fn grasp(&mut self, time_secs: f64, grasp: &GraspRecord, positions_cm: &[[f64; 3]]) {
        let path = format!(
            "world/grasps/fold_{}/pass_{}/option_{}/{}",
            grasp.fold + 1,
            grasp.pass + 1,
            grasp.option + 1,
            ARM_NAMES[grasp.arm]
        );
        let colour = match grasp.outcome {
            GraspOutcome::Held { .. } => rerun::Color::from_rgb(40, 200, 80),
            GraspOutcome::Slipped { .. } => rerun::Color::from_rgb(255, 140, 0),
            GraspOutcome::Empty => rerun::Color::from_rgb(230, 30, 30),
            GraspOutcome::PassedOver { .. } => rerun::Color::from_rgb(150, 150, 150),
        };
        let outcome = match grasp.outcome {
            GraspOutcome::Held { particles } => format!("held {particles}"),
            GraspOutcome::Slipped {
                particles,
                slipped,
                first_secs,
            } => format!("{slipped} of {particles} slipped from {first_secs:.2} s"),
            GraspOutcome::Empty => "empty".to_string(),
            GraspOutcome::PassedOver { particles } => format!("passed over ({particles} taken)"),
        };
        let at = [0, 1].map(|c| grasp.planned_cm[c] + grasp.error_cm[c]);
        self.set_time_secs(time_secs);
        let taken: Vec<[f32; 3]> = grasp
            .particles
            .iter()
            .map(|&i| f32x3(positions_cm[i as usize]))
            .collect();
        self.log(
            path.as_str(),
            &rerun::Points3D::new(taken)
                .with_radii([0.4])
                .with_colors([colour]),
        );
        self.log(
            format!("{path}/point"),
            &rerun::Points3D::new([[at[0] as f32, 0.0, at[1] as f32]])
                .with_radii([0.6])
                .with_colors([colour])
                .with_labels([outcome.clone()]),
        );
        self.log_text(
            time_secs,
            &format!(
                "grasp of fold {}, pass {}, option {} ({} arm): {outcome}; positioning error \
                 ({:.2}, {:.2}) cm",
                grasp.fold + 1,
                grasp.pass + 1,
                grasp.option + 1,
                ARM_NAMES[grasp.arm],
                grasp.error_cm[0],
                grasp.error_cm[1]
            ),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recording::{CameraView, ViewLandmark};
    use garment::Category;
    use rerun::external::re_log_encoding::DecoderApp;
    use rerun::external::re_log_types::LogMsg;
    use rerun::log::Chunk;
    use sim::cloth_mesh::ClothMesh;
    use sim::cloth_world::Table;
    use sim::fabric::{FabricPhysics, FabricPreset};
    use sim::fold_plan::{FoldPlan, plan_folds};
    use sim::folding::{Execution, FoldingParams, OpenLoop, execute};
    use sim::template::{Placement, towel};
    use std::collections::{BTreeMap, BTreeSet};

    const RATE_HZ: f64 = 20.0;

    /// A small coarse towel folded once: fast, and every entity gets logged.
    struct TowelFold {
        mesh: ClothMesh,
        fabric: FabricPhysics,
        start_cm: Vec<[f64; 3]>,
        colours: Vec<[u8; 3]>,
        plan: FoldPlan,
        params: FoldingParams,
        view: CameraView,
    }

    impl TowelFold {
        fn new() -> Self {
            let template = towel(16.0, 24.0);
            let mesh = ClothMesh::from_template(&template, 2.0).unwrap();
            let fabric = FabricPreset::Cotton.physics();
            let unmoved = Placement {
                rotation_rad: 0.0,
                offset_cm: [0.0, 0.0],
            };
            let start_cm = mesh.flat_positions_cm(&unmoved, fabric.thickness_cm / 2.0);
            let params = FoldingParams::default();
            let mut plan = plan_folds(
                Category::Towel,
                &template.landmarks_cm(),
                params.grasp_inset_cm,
            )
            .unwrap();
            plan.folds.truncate(1);
            let colours = vec![[200, 40, 40]; mesh.particle_count()];
            let mut jpeg = Vec::new();
            image::RgbImage::from_pixel(8, 8, image::Rgb([10, 20, 30]))
                .write_to(
                    &mut std::io::Cursor::new(&mut jpeg),
                    image::ImageFormat::Jpeg,
                )
                .unwrap();
            let view = CameraView {
                jpeg,
                contour_px: vec![[1.0, 1.0], [6.0, 1.0], [6.0, 6.0]],
                polygon_px: vec![[1.0, 1.0], [6.0, 6.0], [1.0, 6.0]],
                landmarks: vec![ViewLandmark {
                    name: "top_left".into(),
                    px: [1.0, 1.0],
                }],
            };
            Self {
                mesh,
                fabric,
                start_cm,
                colours,
                plan,
                params,
                view,
            }
        }

        /// A recorder at `path`, streaming to `live` when given.
        fn recorder(&self, path: &Path, live: Option<&LiveViewer>) -> FoldRecorder {
            let scene = RecordingScene {
                mesh: &self.mesh,
                vertex_colours: &self.colours,
                start_cm: &self.start_cm,
                table: Table::default(),
                view: Some(&self.view),
                record_rate_hz: RATE_HZ,
            };
            FoldRecorder::create(path, "test", &scene, live).unwrap()
        }

        /// The fold, observed by `recorder`, and a later look of the camera (the closed loop's,
        /// after the fold).
        fn fold(&self, recorder: &mut FoldRecorder) -> Execution {
            let run = execute(
                &self.mesh,
                &self.fabric,
                Table::default(),
                &self.start_cm,
                &self.plan,
                &self.params,
                0,
                recorder,
                &mut OpenLoop,
            );
            assert_eq!(run.failure, None);
            recorder.log_view(run.sim_secs, &self.view);
            run
        }
    }

    /// The rows logged per entity path in `messages`.
    fn rows_by_entity(messages: impl IntoIterator<Item = LogMsg>) -> BTreeMap<String, usize> {
        let mut rows = BTreeMap::new();
        for msg in messages {
            if let LogMsg::ArrowMsg(_, arrow) = msg {
                let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
                *rows.entry(chunk.entity_path().to_string()).or_default() += chunk.num_rows();
            }
        }
        rows
    }

    fn read_back(path: &Path) -> Vec<LogMsg> {
        let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
        DecoderApp::decode_lazy(file).map(|m| m.unwrap()).collect()
    }

    #[test]
    fn a_recording_is_renamed_into_place_whole_and_reads_back_with_its_entities_and_frames() {
        let towel = TowelFold::new();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("towel.rrd");
        let mut recorder = towel.recorder(&path, None);
        let temporary = recorder.temporary_path().to_path_buf();
        let run = towel.fold(&mut recorder);
        assert!(!path.exists(), "nothing at the destination before finish");
        assert!(temporary.exists());
        let finished = recorder.finish().unwrap();
        assert_eq!(finished.live_error, None);
        let frames = finished.frames;
        assert!(path.exists() && !temporary.exists());
        // Frames: time 0 and then one per 1/20 s of the run's steps (the step times t_k = k·dt
        // with the first at or after each multiple of 0.05 s).
        let dt = 1.0 / towel.params.step_rate_hz;
        let mut expected_frames = 1;
        let mut next = 1.0 / RATE_HZ;
        for k in 1..=run.steps {
            let t = k as f64 * dt;
            if t + 1e-9 >= next {
                expected_frames += 1;
                while next <= t + 1e-9 {
                    next += 1.0 / RATE_HZ;
                }
            }
        }
        assert!(expected_frames > 10);
        assert_eq!(frames, expected_frames);

        // Read it back with rerun's own decoder.
        let messages = read_back(&path);
        let entities = rows_by_entity(messages.iter().cloned());
        let mut cloth_times: BTreeSet<i64> = BTreeSet::new();
        let mut image_times: BTreeSet<i64> = BTreeSet::new();
        for msg in &messages {
            if let LogMsg::ArrowMsg(_, arrow) = msg {
                let chunk = Chunk::from_arrow_msg(arrow).unwrap();
                let entity = chunk.entity_path().to_string();
                if entity == "/world/cloth"
                    && let Some(times) = chunk.timelines().get(&"sim_time".into())
                {
                    cloth_times.extend(times.times_raw().iter().copied());
                }
                if entity == "/camera/image"
                    && let Some(times) = chunk.timelines().get(&"sim_time".into())
                {
                    image_times.extend(times.times_raw().iter().copied());
                }
            }
        }
        for expected in [
            "/world",
            "/world/table",
            "/world/cloth",
            "/world/grasped",
            "/world/arms/left",
            "/world/arms/right",
            "/world/plan/fold_1/line",
            "/world/plan/fold_1/trajectory",
            "/world/grasps/fold_1/pass_1/option_1/left",
            "/world/grasps/fold_1/pass_1/option_1/left/point",
            "/world/grasps/fold_1/pass_1/option_1/right",
            "/camera/image",
            "/camera/image/contour",
            "/camera/image/polygon",
            "/camera/image/landmarks",
            "/log",
        ] {
            assert!(
                entities.contains_key(expected),
                "{expected} missing: {entities:?}"
            );
        }
        // Every frame updates the cloth once, at its own time point (the static topology has no
        // time), the first at 0.
        assert_eq!(cloth_times.len(), expected_frames);
        assert_eq!(cloth_times.first(), Some(&0));
        // The camera's image at the start and at the later look, on the same timeline.
        let last_ns = (run.sim_secs * 1e9).round() as i64;
        assert_eq!(
            image_times.into_iter().collect::<Vec<_>>(),
            vec![0, last_ns]
        );
    }

    #[test]
    fn a_live_viewer_receives_every_row_the_file_holds() {
        use rerun::external::re_grpc_server::{self, ServerOptions, shutdown};
        use std::time::{Duration, Instant};

        // rerun's own gRPC proxy, in process: the server a viewer runs, with the receiving end
        // of what it is sent (the viewer's side).
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .enable_all()
            .build()
            .unwrap();
        let _entered = runtime.enter();
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        let (received, _proxy) = re_grpc_server::spawn_with_recv(
            std::net::SocketAddr::from(([127, 0, 0, 1], port)),
            ServerOptions::default(),
            shutdown::never(),
        );
        // The server binds in the background: the check is tried until it answers.
        let url = format!("rerun+http://127.0.0.1:{port}/proxy");
        let started = Instant::now();
        let viewer = loop {
            match LiveViewer::connect(&url) {
                Ok(viewer) => break viewer,
                Err(e) if started.elapsed() > Duration::from_secs(10) => panic!("{e}"),
                Err(_) => std::thread::sleep(Duration::from_millis(20)),
            }
        };

        let towel = TowelFold::new();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("towel.rrd");
        let mut recorder = towel.recorder(&path, Some(&viewer));
        towel.fold(&mut recorder);
        let finished = recorder.finish().unwrap();
        assert_eq!(finished.live_error, None);

        // The viewer's side, until nothing more comes.
        let mut streamed = Vec::new();
        while let Ok(message) = received.recv_timeout(Duration::from_secs(3)) {
            if let Some(re_log_channel::DataSourceMessage::LogMsg(msg)) = message.data() {
                streamed.push(msg.clone());
            }
        }
        let in_file = rows_by_entity(read_back(&path));
        assert!(in_file.len() > 10 && in_file["/world/cloth"] > 10);
        assert_eq!(rows_by_entity(streamed), in_file);
    }
}
