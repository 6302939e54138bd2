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

use super::{CameraView, RecordingScene};
use crate::error::{Error, Result};

type BoxedError = Box<dyn std::error::Error + Send + Sync>;

/// Writes one attempt's recording.
pub struct FoldRecorder {
    stream: RecordingStream,
    temporary: PathBuf,
    path: PathBuf,
    frame_period_secs: f64,
    next_frame_secs: f64,
    frames: usize,
    extent_cm: f64,
    centre_cm: [f64; 2],
    error: Option<BoxedError>,
}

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
    /// Starts the recording `path` (named `recording_id` in the viewer) with the static scene and
    /// the cloth at its start as the frame at time 0.
    pub fn create(path: &Path, recording_id: &str, scene: &RecordingScene<'_>) -> Result<Self> {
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
        let mut recorder = Self {
            stream,
            temporary,
            path: path.to_path_buf(),
            frame_period_secs: 1.0 / scene.record_rate_hz,
            next_frame_secs: 0.0,
            frames: 0,
            extent_cm,
            centre_cm,
            error: None,
        };
        recorder.log_scene(scene).map_err(|e| failed(e.into()))?;
        Ok(recorder)
    }

    fn log_scene(&mut self, scene: &RecordingScene<'_>) -> Result<(), rerun::RecordingStreamError> {
        let RecordingScene {
            mesh,
            vertex_colours,
            start_cm,
            table,
            view,
            ..
        } = *scene;
        let s = &self.stream;
        s.log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Y_UP())?;
        s.log_static(
            "world/description",
            &rerun::TextDocument::new(
                "World frame of the simulator: right-handed, Y up, centimetres; the table top is \
                 Y = 0. Time: `sim_time`, simulated seconds.",
            ),
        )?;
        const SLAB_CM: f32 = 2.0;
        s.log_static(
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
        )?;
        s.log_static(
            "world/cloth",
            &rerun::Mesh3D::new(start_cm.iter().map(|p| f32x3(*p)))
                .with_triangle_indices(mesh.triangles.iter().copied())
                .with_vertex_colors(
                    vertex_colours
                        .iter()
                        .map(|c| rerun::Color::from_rgb(c[0], c[1], c[2])),
                ),
        )?;
        if let Some(view) = view {
            self.log_camera_view(0.0, view)?;
        }
        s.set_duration_secs("sim_time", 0.0);
        s.log(
            "world/cloth",
            &rerun::Mesh3D::update_fields()
                .with_vertex_positions(start_cm.iter().map(|p| f32x3(*p))),
        )?;
        self.frames = 1;
        self.next_frame_secs = self.frame_period_secs;
        Ok(())
    }

    /// What the camera saw at `time_secs` and what was found there: the image on `camera/image`,
    /// the contour, the matched polygon and the landmarks (or folded-state corners) on it.
    fn log_camera_view(
        &self,
        time_secs: f64,
        view: &CameraView,
    ) -> Result<(), rerun::RecordingStreamError> {
        let s = &self.stream;
        s.set_duration_secs("sim_time", time_secs);
        s.log(
            "camera/image",
            &rerun::EncodedImage::from_file_contents(view.jpeg.clone())
                .with_media_type(rerun::MediaType::JPEG),
        )?;
        let closed = |points: &[[f64; 2]]| -> Vec<[f32; 2]> {
            points
                .iter()
                .chain(points.first())
                .map(|p| f32x2(*p))
                .collect()
        };
        s.log(
            "camera/image/contour",
            &rerun::LineStrips2D::new([closed(&view.contour_px)])
                .with_colors([rerun::Color::from_rgb(0, 200, 255)]),
        )?;
        s.log(
            "camera/image/polygon",
            &rerun::LineStrips2D::new([closed(&view.polygon_px)])
                .with_colors([rerun::Color::from_rgb(255, 220, 0)]),
        )?;
        s.log(
            "camera/image/landmarks",
            &rerun::Points2D::new(view.landmarks.iter().map(|l| f32x2(l.px)))
                .with_labels(view.landmarks.iter().map(|l| l.name.clone()))
                .with_radii([6.0])
                .with_colors([rerun::Color::from_rgb(255, 40, 40)]),
        )?;
        Ok(())
    }

    /// A later look of the camera (the closed loop's view after a fold) at `time_secs`.
    pub fn log_view(&mut self, time_secs: f64, view: &CameraView) {
        let result = self.log_camera_view(time_secs, view);
        self.keep_error(result);
    }

    /// A line in the text log at simulated time `time_secs`.
    pub fn log_text(&mut self, time_secs: f64, text: &str) {
        self.stream.set_duration_secs("sim_time", time_secs);
        let result = self
            .stream
            .log("log", &rerun::TextLog::new(text.to_string()));
        self.keep_error(result);
    }

    fn keep_error<E: std::error::Error + Send + Sync + 'static>(&mut self, result: Result<(), E>) {
        if let Err(e) = result {
            self.error.get_or_insert_with(|| Box::new(e));
        }
    }

    /// Flushes the recording and renames it into place; the number of frames on `sim_time`.
    pub fn finish(mut self) -> Result<usize> {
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
        Ok(self.frames)
    }

    /// The temporary file being written (removed by `finish` on error).
    #[cfg(test)]
    pub fn temporary_path(&self) -> &Path {
        &self.temporary
    }
}

impl FoldObserver for FoldRecorder {
    fn fold_started(&mut self, time_secs: f64, fold: usize, motion: &GFold, arms: &[usize]) {
        self.stream.set_duration_secs("sim_time", time_secs);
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
        let result = self.stream.log(
            format!("world/plan/fold_{}/line", fold + 1),
            &rerun::LineStrips3D::new([line]).with_colors([rerun::Color::from_rgb(255, 60, 60)]),
        );
        self.keep_error(result);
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
        let result = self.stream.log(
            format!("world/plan/fold_{}/trajectory", fold + 1),
            &rerun::LineStrips3D::new(paths)
                .with_labels(labels)
                .with_colors([rerun::Color::from_rgb(255, 170, 0)]),
        );
        self.keep_error(result);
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
        let s = &self.stream;
        s.set_duration_secs("sim_time", frame.time_secs);
        let mut results = vec![
            s.log(
                "world/cloth",
                &rerun::Mesh3D::update_fields()
                    .with_vertex_positions(frame.positions_cm.iter().map(|p| f32x3(*p))),
            ),
        ];
        let grasped: Vec<[f32; 3]> = frame
            .grasped
            .iter()
            .flat_map(|g| g.iter())
            .map(|&i| f32x3(frame.positions_cm[i as usize]))
            .collect();
        results.push(
            s.log(
                "world/grasped",
                &rerun::Points3D::new(grasped)
                    .with_radii([0.5])
                    .with_colors([rerun::Color::from_rgb(255, 0, 200)]),
            ),
        );
        for (arm, pose) in frame.arms.iter().enumerate() {
            let strip = pose.joints().map(f32x3);
            results.push(
                s.log(
                    format!("world/arms/{}", ARM_NAMES[arm]),
                    &rerun::LineStrips3D::new([strip])
                        .with_radii([1.5])
                        .with_colors([rerun::Color::from_rgb(90, 90, 110)]),
                ),
            );
        }
        for result in results {
            self.keep_error(result);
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
        self.stream.set_duration_secs("sim_time", time_secs);
        let taken: Vec<[f32; 3]> = grasp
            .particles
            .iter()
            .map(|&i| f32x3(positions_cm[i as usize]))
            .collect();
        let results = [
            self.stream.log(
                path.as_str(),
                &rerun::Points3D::new(taken)
                    .with_radii([0.4])
                    .with_colors([colour]),
            ),
            self.stream.log(
                format!("{path}/point"),
                &rerun::Points3D::new([[at[0] as f32, 0.0, at[1] as f32]])
                    .with_radii([0.6])
                    .with_colors([colour])
                    .with_labels([outcome.clone()]),
            ),
        ];
        for result in results {
            self.keep_error(result);
        }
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
    use sim::fabric::FabricPreset;
    use sim::fold_plan::plan_folds;
    use sim::folding::{FoldingParams, OpenLoop, execute};
    use sim::template::{Placement, towel};
    use std::collections::{BTreeMap, BTreeSet};

    #[test]
    fn a_recording_is_renamed_into_place_whole_and_reads_back_with_its_entities_and_frames() {
        // A small coarse towel folded once: fast, and every entity gets logged.
        let template = towel(16.0, 24.0);
        let mesh = ClothMesh::from_template(&template, 2.0).unwrap();
        let fabric = FabricPreset::Cotton.physics();
        let unmoved = Placement {
            rotation_rad: 0.0,
            offset_cm: [0.0, 0.0],
        };
        let start = mesh.flat_positions_cm(&unmoved, fabric.thickness_cm / 2.0);
        let params = FoldingParams::default();
        let mut plan = plan_folds(
            Category::Towel,
            &template.landmarks_cm(),
            params.grasp_inset_cm,
        )
        .unwrap();
        plan.folds.truncate(1);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("towel.rrd");
        let colours = vec![[200, 40, 40]; mesh.particle_count()];
        let view = CameraView {
            jpeg: {
                let mut bytes = Vec::new();
                image::RgbImage::from_pixel(8, 8, image::Rgb([10, 20, 30]))
                    .write_to(
                        &mut std::io::Cursor::new(&mut bytes),
                        image::ImageFormat::Jpeg,
                    )
                    .unwrap();
                bytes
            },
            contour_px: vec![[1.0, 1.0], [6.0, 1.0], [6.0, 6.0]],
            polygon_px: vec![[1.0, 1.0], [6.0, 6.0], [1.0, 6.0]],
            landmarks: vec![ViewLandmark {
                name: "top_left".into(),
                px: [1.0, 1.0],
            }],
        };
        const RATE_HZ: f64 = 20.0;
        let scene = RecordingScene {
            mesh: &mesh,
            vertex_colours: &colours,
            start_cm: &start,
            table: Table::default(),
            view: Some(&view),
            record_rate_hz: RATE_HZ,
        };
        let mut recorder = FoldRecorder::create(&path, "test", &scene).unwrap();
        let temporary = recorder.temporary_path().to_path_buf();
        let run = execute(
            &mesh,
            &fabric,
            Table::default(),
            &start,
            &plan,
            &params,
            0,
            &mut recorder,
            &mut OpenLoop,
        );
        assert_eq!(run.failure, None);
        // A later look of the camera (the closed loop's, after the fold).
        recorder.log_view(run.sim_secs, &view);
        assert!(!path.exists(), "nothing at the destination before finish");
        assert!(temporary.exists());
        let frames = recorder.finish().unwrap();
        assert!(path.exists() && !temporary.exists());
        // Frames: time 0 and then one per 1/20 s of the run's steps (the step times t_k = k·dt
        // with the first at or after each multiple of 0.05 s).
        let dt = 1.0 / params.step_rate_hz;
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
        let file = std::io::BufReader::new(std::fs::File::open(&path).unwrap());
        let mut cloth_times: BTreeSet<i64> = BTreeSet::new();
        let mut image_times: BTreeSet<i64> = BTreeSet::new();
        let mut entities: BTreeMap<String, usize> = BTreeMap::new();
        for msg in DecoderApp::decode_lazy(file) {
            if let LogMsg::ArrowMsg(_, arrow) = msg.unwrap() {
                let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
                let entity = chunk.entity_path().to_string();
                *entities.entry(entity.clone()).or_default() += chunk.num_rows();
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
}
