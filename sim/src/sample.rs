//! One data-set sample: a garment template sampled from the ranges, meshed, spread on the table by
//! the physics, seen by a slightly jittered bird's-eye camera, rendered, and annotated with exact
//! ground truth.
//!
//! Each sample depends only on its seed (see [`sample_seed`]): attempt `k` draws everything from
//! the sub-seed `(seed, k)`. An attempt whose simulation is unhealthy or whose garment leaves the
//! view is rejected and the next attempt runs; rejections are recorded, never written as labels.
//!
//! Landmark visibility: the camera ray to the landmark particle is cast against the cloth's
//! triangle mesh (parry3d); the landmark is hidden when the ray meets the cloth more than half a
//! cloth thickness before reaching it (a corner under a sleeve).
//!
//! Cost: one spread (O(steps · P)) and one render (O(W·H)) per attempt.

use garment::Category;
use image::{GrayImage, RgbImage};
use parry3d::math::Vector as ParryVector;
use parry3d::query::{Ray, RayCast};
use parry3d::shape::TriMesh;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::camera::Camera;
use crate::cloth_mesh::{ClothMesh, MeshError};
use crate::cloth_world::Table;
use crate::fabric::FabricPreset;
use crate::flat_scene::{VIEW_MARGIN_PX, fit_in_view};
use crate::fold_over::{FlatLayout, FoldOver, FoldOverKind, layer_gap_cm};
use crate::leg_cross::{LegCross, cross_leg};
use crate::photo::{Photo, PhotoRanges, PhotoSubject};
use crate::render::{ClothSurface, FabricColour, FabricPattern, Light, SensorParams, Stage};
use crate::spread::{Perturbation, SettledCloth, SimStats, SpreadParams, spread};
use crate::table_texture::{Surface, TableTexture};
use crate::template::{GarmentTemplate, Placement, Range, ShapeRanges};

/// The camera of a data set: the paper's by default (1280×1024, ≈ 0.09 cm/px), with a small
/// random offset and tilt per sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraParams {
    pub width_px: u32,
    pub height_px: u32,
    /// Centimetres per pixel at the table, image centre.
    pub cm_per_px: f64,
    pub height_cm: f64,
    /// Offset of the point below the camera from the table centre, each axis, cm.
    pub offset_cm: Range,
    /// Tilt about each horizontal axis, degrees.
    pub tilt_deg: Range,
    /// How far the camera may rise above `height_cm` to fit a garment the view does not hold,
    /// cm (0: never): it rises by [`CAMERA_RAISE_STEP`] of its height at a time until some
    /// rotation fits, and its cm per pixel grows with its height (recorded in the annotation's
    /// camera), as a person raises a camera over a large garment.
    pub max_raise_cm: f64,
}

/// A raised camera's step, a share of its nominal height.
pub const CAMERA_RAISE_STEP: f64 = 0.05;

impl CameraParams {
    /// The highest the camera may stand, cm.
    pub fn highest_cm(&self) -> f64 {
        self.height_cm + self.max_raise_cm
    }

    /// Centimetres per pixel at the table from `height_cm`: the view scales with the height.
    pub fn cm_per_px_at(&self, height_cm: f64) -> f64 {
        self.cm_per_px * height_cm / self.height_cm
    }

    /// The camera at `height_cm` above the table point `offset_cm`, tilted by the angles.
    pub fn camera_at(
        &self,
        height_cm: f64,
        offset_cm: [f64; 2],
        tilt_x_rad: f64,
        tilt_z_rad: f64,
    ) -> Camera {
        Camera::overhead(
            self.width_px,
            self.height_px,
            self.cm_per_px_at(height_cm),
            height_cm,
            offset_cm,
            tilt_x_rad,
            tilt_z_rad,
        )
    }
}

impl Default for CameraParams {
    fn default() -> Self {
        Self {
            width_px: 1280,
            height_px: 1024,
            cm_per_px: 0.09,
            height_cm: 150.0,
            offset_cm: Range::new(-3.0, 3.0),
            tilt_deg: Range::new(-1.5, 1.5),
            max_raise_cm: 0.0,
        }
    }
}

/// Everything a sample is drawn from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SampleParams {
    pub shapes: ShapeRanges,
    pub spread: SpreadParams,
    pub particle_spacing_cm: f64,
    pub camera: CameraParams,
    pub surfaces: Vec<Surface>,
    pub palette: Vec<FabricColour>,
    /// Fabrics to draw from; empty: the typical fabrics of each category.
    pub fabrics: Vec<FabricPreset>,
    pub sensor: SensorParams,
    /// The photographic effects' ranges (none by default).
    pub photo: PhotoRanges,
    pub table: Table,
    /// Attempts before a sample is given up.
    pub max_attempts: usize,
}

impl Default for SampleParams {
    fn default() -> Self {
        Self {
            shapes: ShapeRanges::default(),
            spread: SpreadParams::default(),
            particle_spacing_cm: 1.25,
            camera: CameraParams::default(),
            surfaces: vec![Surface::LightWood, Surface::DarkWood],
            palette: FabricColour::ALL.to_vec(),
            fabrics: Vec::new(),
            sensor: SensorParams::default(),
            photo: PhotoRanges::default(),
            table: Table::default(),
            max_attempts: 8,
        }
    }
}

/// A landmark's ground truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LandmarkTruth {
    pub name: String,
    /// Continuous pixel coordinates (pixel (i, j) covers [i, i+1)×[j, j+1)).
    pub x: f64,
    pub y: f64,
    /// Where the camera ray through (x, y) meets the table plane, cm: what pixel errors are
    /// converted to centimetres with.
    pub x_cm: f64,
    pub y_cm: f64,
    /// The landmark particle, world frame, cm.
    pub position_cm: [f64; 3],
    pub particle: u32,
    pub visible: bool,
}

impl LandmarkTruth {
    /// The landmark particle seen from above: (X, Z) on the table plane, cm.
    pub fn top_view_cm(&self) -> [f64; 2] {
        [self.position_cm[0], self.position_cm[2]]
    }
}

/// The revision of the simulator's output: raised by every change that makes a different sample
/// from the same parameters and seed (cloth, meshing, spreading, rendering, the order of random
/// draws). A data set's samples of another revision are made again when it is resumed.
pub const SIMULATOR_REVISION: u32 = 1;

/// What made a sample: the simulator's revision and a fingerprint of every parameter it was
/// drawn from. Two samples with the same stamp and seed are the same sample.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct GeneratorStamp {
    pub simulator_revision: u32,
    /// FNV-1a of the parameters' JSON, 16 hex digits.
    pub params_fnv: String,
}

/// Garments drawn when checking that a scenario's garments fit the view.
pub const FIT_CHECK_DRAWS: usize = 64;

impl SampleParams {
    /// `None` when some garment of `category` drawn from these parameters' ranges fits the view
    /// of the highest camera (untilted, centred) at some rotation (in steps of 5° and, where
    /// none fits, of 0.25°); else the largest upright extent (width, height, cm) of
    /// [`FIT_CHECK_DRAWS`] garments drawn, none of which fits. Garments that do not fit are
    /// rejected and drawn again when sampling, so only ranges that draw no fitting garment
    /// leave every sample rejected.
    pub fn garments_beyond_the_view(&self, category: Category) -> Option<[f64; 2]> {
        let camera = self
            .camera
            .camera_at(self.camera.highest_cm(), [0.0, 0.0], 0.0, 0.0);
        let mut rng = ChaCha8Rng::seed_from_u64(FIT_CHECK_DRAWS as u64);
        let mut offsets = ChaCha8Rng::seed_from_u64(0);
        let mut largest = [0.0f64; 2];
        for _ in 0..FIT_CHECK_DRAWS {
            let template = GarmentTemplate::sample(category, &self.shapes, &mut rng);
            let mut fits = |step_deg: f64| {
                (0..(360.0 / step_deg) as usize).any(|k| {
                    let rotation_rad = (k as f64 * step_deg).to_radians();
                    fit_in_view(&template, rotation_rad, &camera, &mut offsets).is_some()
                })
            };
            if fits(5.0) || fits(0.25) {
                return None;
            }
            let extent = template.bounds().size_cm();
            largest = [largest[0].max(extent[0]), largest[1].max(extent[1])];
        }
        Some(largest)
    }

    /// The stamp of the samples these parameters make with this simulator.
    pub fn stamp(&self) -> GeneratorStamp {
        let json = serde_json::to_vec(self).expect("sample parameters serialise");
        GeneratorStamp {
            simulator_revision: SIMULATOR_REVISION,
            params_fnv: format!("{:016x}", crate::fnv::fnv1a64(&json)),
        }
    }
}

/// A sample's annotation (written as JSON beside the image and mask).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Annotation {
    pub category: Category,
    pub seed: u64,
    /// What made the sample; absent in annotations written before stamps.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generator: Option<GeneratorStamp>,
    /// The accepted attempt (0 unless earlier ones were rejected).
    pub attempt: usize,
    pub rejected: Vec<String>,
    pub landmarks: Vec<LandmarkTruth>,
    pub template: GarmentTemplate,
    pub placement: Placement,
    pub fabric: FabricPreset,
    pub pattern: FabricPattern,
    pub surface: Surface,
    pub camera: Camera,
    pub sim: SimStats,
    /// The part laid over before the drop, in the template frame; absent when none is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fold_over: Option<FoldOver>,
    /// The pants leg carried across the other after the drop; absent when none is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub leg_cross: Option<LegCross>,
    /// The photographic effects as drawn for this image; absent when none is on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub photo: Option<Photo>,
    /// Garment pixels in the mask.
    pub area_px: u64,
    /// Bounding box of the mask: x, y, width, height in pixels.
    pub bbox_px: [u32; 4],
    /// The mask as COCO's uncompressed run-length encoding: alternating background and garment
    /// run lengths in column-major order, starting with background.
    pub mask_rle: Vec<u32>,
}

/// A generated sample.
#[derive(Debug, Clone)]
pub struct Sample {
    pub image: RgbImage,
    pub mask: GrayImage,
    pub annotation: Annotation,
    /// Particle positions and triangles of the settled cloth (for previews and folding).
    pub positions_cm: Vec<[f64; 3]>,
    pub mesh: ClothMesh,
    /// The camera, table, light and sensor that took the image (to show the cloth again later).
    pub stage: Stage,
}

impl Sample {
    /// This sample with its cloth on a mesh of its template with particles `spacing_cm`
    /// apart: the settled positions carried over (`crate::mesh_transfer`) and each landmark's
    /// particle renumbered; the image, mask and the landmarks' positions stay as they are (a
    /// landmark is a particle of both meshes, at the same place). A coarser mesh folds faster
    /// (`crate::folding`).
    pub fn with_particle_spacing(mut self, spacing_cm: f64) -> Result<Sample, MeshError> {
        if spacing_cm == self.mesh.spacing_cm {
            return Ok(self);
        }
        let mesh = ClothMesh::from_template(&self.annotation.template, spacing_cm)?;
        self.positions_cm =
            crate::mesh_transfer::transfer_positions_cm(&self.mesh, &self.positions_cm, &mesh);
        for (landmark, &particle) in self
            .annotation
            .landmarks
            .iter_mut()
            .zip(&mesh.landmark_particles)
        {
            landmark.particle = particle;
        }
        self.mesh = mesh;
        Ok(self)
    }
}

/// Why no sample could be made.
#[derive(Debug, thiserror::Error)]
pub enum SampleError {
    #[error("meshing failed")]
    Mesh(#[from] MeshError),
    #[error("all {attempts} attempts were rejected; the last: {last}")]
    Rejected { attempts: usize, last: String },
    #[error("the sample parameters are invalid: {0}")]
    Params(String),
}

/// The seed of sample `index` of a split, from the scenario seed alone.
pub fn sample_seed(scenario_seed: u64, split: &str, index: usize) -> u64 {
    let tag = crate::fnv::fnv1a64(split.as_bytes());
    splitmix(scenario_seed ^ splitmix(tag ^ splitmix(index as u64)))
}

fn splitmix(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Generates one sample of `category` from `seed`: attempts drawn one after another until one
/// is healthy (at most `max_attempts`), each from its own sub-seed, with the fold-over's kind
/// drawn once for the sample ([`crate::fold_over::FoldOverParams::draw_kind`]).
pub fn generate_sample(
    category: Category,
    seed: u64,
    params: &SampleParams,
) -> Result<Sample, SampleError> {
    if params.surfaces.is_empty() || params.palette.is_empty() {
        return Err(SampleError::Params(
            "surfaces and palette must not be empty".to_string(),
        ));
    }
    let fold_over_kind = params.spread.fold_over.draw_kind(
        category,
        &mut ChaCha8Rng::seed_from_u64(splitmix(seed ^ FOLD_OVER_STREAM)),
    );
    let leg_cross = params.spread.leg_cross.draw(
        category,
        &mut ChaCha8Rng::seed_from_u64(splitmix(seed ^ LEG_CROSS_STREAM)),
    );
    let held = HeldDraws {
        fold_over_kind,
        leg_cross,
    };
    let mut rejected = Vec::new();
    for attempt in 0..params.max_attempts.max(1) {
        match attempt_sample(category, seed, attempt, held, &rejected, params)? {
            Ok(sample) => return Ok(sample),
            Err(reason) => rejected.push(reason),
        }
    }
    Err(SampleError::Rejected {
        attempts: rejected.len(),
        last: rejected.pop().unwrap_or_default(),
    })
}

/// The streams of a sample's draws that hold through its attempts (its fold-over's kind, its
/// crossed leg), mixed into the sample's seed.
const FOLD_OVER_STREAM: u64 = 0x666f_6c64_6f76_6572;
const LEG_CROSS_STREAM: u64 = 0x6c65_6763_726f_7373;

/// A sample's draws that hold through its attempts.
#[derive(Debug, Clone, Copy)]
struct HeldDraws {
    /// The kind of part laid over before the drop, if any.
    fold_over_kind: Option<FoldOverKind>,
    /// The leg carried across after the drop, if any.
    leg_cross: Option<LegCross>,
}

/// Attempt `attempt` of sample `seed`, drawn from the sub-seed (seed, attempt), after the
/// `rejected` ones, with the `held` draws: `Ok(Err(reason))` when it is rejected too.
fn attempt_sample(
    category: Category,
    seed: u64,
    attempt: usize,
    held: HeldDraws,
    rejected: &[String],
    params: &SampleParams,
) -> Result<Result<Sample, String>, SampleError> {
    let attempt_seed = splitmix(seed ^ splitmix(attempt as u64));
    let mut rng = ChaCha8Rng::seed_from_u64(attempt_seed);
    let c = &params.camera;
    let offset_cm = [c.offset_cm.sample(&mut rng), c.offset_cm.sample(&mut rng)];
    let tilt_x_rad = c.tilt_deg.sample(&mut rng).to_radians();
    let tilt_z_rad = c.tilt_deg.sample(&mut rng).to_radians();
    let camera_at = |height_cm: f64| c.camera_at(height_cm, offset_cm, tilt_x_rad, tilt_z_rad);
    let surface = params.surfaces[rng.random_range(0..params.surfaces.len())];
    let table = TableTexture::new(surface, rng.random(), rng.random_range(-0.3..0.3));
    let pattern = FabricPattern::sample(&params.palette, &mut rng);
    let fabrics = if params.fabrics.is_empty() {
        FabricPreset::typical_for(category)
    } else {
        &params.fabrics[..]
    };
    let fabric = fabrics[rng.random_range(0..fabrics.len())];
    let template = GarmentTemplate::sample(category, &params.shapes, &mut rng);
    // Rotations that fit the view are found by trying: a long garment fits only along the
    // diagonal or the long side.
    const ROTATION_TRIES: usize = 20;
    let fitting = |camera: &Camera, rng: &mut ChaCha8Rng| {
        (0..ROTATION_TRIES).find_map(|_| {
            let rotation_rad = rng.random_range(0.0..std::f64::consts::TAU);
            fit_in_view(&template, rotation_rad, camera, rng).map(|o| (rotation_rad, o))
        })
    };
    let mut camera = camera_at(c.height_cm);
    let mut fit = fitting(&camera, &mut rng);
    // A garment too large for the view raises the camera, a step at a time, up to its limit.
    let highest_cm = c.highest_cm();
    let mut height_cm = c.height_cm;
    while fit.is_none() && height_cm < highest_cm {
        height_cm = (height_cm + CAMERA_RAISE_STEP * c.height_cm).min(highest_cm);
        camera = camera_at(height_cm);
        fit = fitting(&camera, &mut rng);
    }
    let Some((rotation_rad, offset_cm)) = fit else {
        return Ok(Err("the garment does not fit the view".to_string()));
    };
    let placement = Placement {
        rotation_rad,
        offset_cm,
    };
    let mesh = ClothMesh::from_template(&template, params.particle_spacing_cm)?;
    let perturbation = Perturbation::sample(&params.spread, &mut rng);
    let physics = fabric.physics();
    let fold_over = held.fold_over_kind.and_then(|kind| {
        FoldOver::sample(kind, &template, &mesh, &params.spread.fold_over, &mut rng)
    });
    let layout = match &fold_over {
        None => FlatLayout::flat(&mesh),
        Some(f) => match f.layout(&mesh, layer_gap_cm(physics.thickness_cm, mesh.spacing_cm)) {
            Ok(layout) => layout,
            Err(e) => return Ok(Err(format!("fold-over: {e}"))),
        },
    };
    let released = perturbation.released_positions_cm(&layout, &placement);
    let settled = match spread(
        &mesh,
        &physics,
        &params.spread,
        params.table,
        &released,
        &layout.crease,
    ) {
        Ok(s) => s,
        Err(unhealthy) => return Ok(Err(format!("physics: {unhealthy}"))),
    };
    let settled = match &held.leg_cross {
        None => settled,
        Some(cross) => match cross_leg(
            &mesh,
            &physics,
            &params.spread,
            params.table,
            &settled.positions_cm,
            cross,
        ) {
            Ok(crossed) => SettledCloth {
                stats: SimStats {
                    steps: settled.stats.steps + crossed.stats.steps,
                    settle_secs: settled.stats.settle_secs + crossed.stats.settle_secs,
                    ..crossed.stats
                },
                ..crossed
            },
            Err(unhealthy) => return Ok(Err(format!("leg cross: {unhealthy}"))),
        },
    };
    if let Some(l) = fold_over
        .as_ref()
        .and_then(|f| f.opened_landmark(&mesh, &placement, &settled.positions_cm))
    {
        return Ok(Err(format!(
            "fold-over: the part fell back open at landmark {l}"
        )));
    }
    // Every particle inside the view with half the margin.
    let margin = VIEW_MARGIN_PX / 2.0;
    let (w, h) = (f64::from(c.width_px), f64::from(c.height_px));
    for p in &settled.positions_cm {
        match camera.project(*p) {
            Some(px)
                if px[0] >= margin
                    && px[1] >= margin
                    && px[0] <= w - margin
                    && px[1] <= h - margin => {}
            _ => return Ok(Err("the settled garment leaves the view".to_string())),
        }
    }
    let photo = params.photo.sample(
        attempt_seed,
        PhotoSubject {
            category,
            fabric,
            colour: pattern.colour(),
            template: &template,
            image_size_px: [c.width_px, c.height_px],
        },
    );
    let stage = Stage {
        camera,
        table,
        light: Light::default(),
        sensor: params.sensor,
        photo: photo.clone(),
    };
    let rendered = stage.render(
        Some(ClothSurface {
            positions_cm: &settled.positions_cm,
            triangles: &mesh.triangles,
            rest_cm: &mesh.rest_cm,
            fabric: &pattern,
        }),
        rng.random(),
    );
    let landmarks = landmark_truth(
        category,
        &mesh,
        &settled.positions_cm,
        &camera,
        physics.thickness_cm,
    );
    let (area_px, bbox_px) = mask_extent(&rendered.mask);
    let mask_rle = column_major_rle(&rendered.mask);
    Ok(Ok(Sample {
        image: rendered.image,
        mask: rendered.mask,
        annotation: Annotation {
            category,
            seed,
            generator: Some(params.stamp()),
            attempt,
            rejected: rejected.to_vec(),
            landmarks,
            template,
            placement,
            fabric,
            pattern,
            surface,
            camera,
            sim: settled.stats,
            fold_over,
            leg_cross: held.leg_cross,
            photo: (photo != Photo::default()).then_some(photo),
            area_px,
            bbox_px,
            mask_rle,
        },
        positions_cm: settled.positions_cm,
        mesh,
        stage,
    }))
}

/// The landmarks' pixels, table points and visibility.
fn landmark_truth(
    category: Category,
    mesh: &ClothMesh,
    positions_cm: &[[f64; 3]],
    camera: &Camera,
    thickness_cm: f64,
) -> Vec<LandmarkTruth> {
    let vertices: Vec<ParryVector> = positions_cm
        .iter()
        .map(|p| ParryVector::new(p[0] as f32, p[1] as f32, p[2] as f32))
        .collect();
    let surface = TriMesh::new(vertices, mesh.triangles.clone()).ok();
    let eye = camera.position_cm;
    category
        .landmark_names()
        .iter()
        .zip(&mesh.landmark_particles)
        .map(|(&name, &particle)| {
            let p = positions_cm[particle as usize];
            let pixel = camera
                .project(p)
                .expect("the cloth is in front of the camera");
            let table = camera
                .table_from_pixel(pixel)
                .expect("a landmark's ray meets the table");
            let to = [p[0] - eye[0], p[1] - eye[1], p[2] - eye[2]];
            let distance = (to[0] * to[0] + to[1] * to[1] + to[2] * to[2]).sqrt();
            let ray = Ray::new(
                ParryVector::new(eye[0] as f32, eye[1] as f32, eye[2] as f32),
                ParryVector::new(
                    (to[0] / distance) as f32,
                    (to[1] / distance) as f32,
                    (to[2] / distance) as f32,
                ),
            );
            let visible = surface.as_ref().is_none_or(|s| {
                s.cast_local_ray(&ray, distance as f32, false)
                    .is_none_or(|t| f64::from(t) >= distance - 0.5 * thickness_cm)
            });
            LandmarkTruth {
                name: name.to_string(),
                x: pixel[0],
                y: pixel[1],
                x_cm: table[0],
                y_cm: table[1],
                position_cm: p,
                particle,
                visible,
            }
        })
        .collect()
}

/// The mask's pixel count and bounding box (x, y, width, height).
fn mask_extent(mask: &GrayImage) -> (u64, [u32; 4]) {
    let (mut area, mut min, mut max) = (0u64, [u32::MAX; 2], [0u32; 2]);
    for (x, y, p) in mask.enumerate_pixels() {
        if p[0] > 0 {
            area += 1;
            min = [min[0].min(x), min[1].min(y)];
            max = [max[0].max(x), max[1].max(y)];
        }
    }
    if area == 0 {
        return (0, [0; 4]);
    }
    (
        area,
        [min[0], min[1], max[0] - min[0] + 1, max[1] - min[1] + 1],
    )
}

/// COCO's uncompressed RLE of a mask: column-major runs, the first one background.
pub fn column_major_rle(mask: &GrayImage) -> Vec<u32> {
    let mut runs = Vec::new();
    let (mut current, mut run) = (false, 0u32);
    for x in 0..mask.width() {
        for y in 0..mask.height() {
            let garment = mask.get_pixel(x, y)[0] > 0;
            if garment != current {
                runs.push(run);
                current = garment;
                run = 0;
            }
            run += 1;
        }
    }
    runs.push(run);
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corners_under_a_folded_half_are_hidden() {
        // A towel folded in half along X = 0: the right half mirrored onto the left, one cloth
        // thickness higher. The left corners are under it; the right corners (on top) are seen.
        let template = crate::template::towel(30.0, 40.0);
        let mesh = ClothMesh::from_template(&template, 1.25).unwrap();
        let folded: Vec<[f64; 3]> = mesh
            .rest_cm
            .iter()
            .map(|p| {
                if p[0] > 0.0 {
                    [-p[0], 0.75, p[1]]
                } else {
                    [p[0], 0.25, p[1]]
                }
            })
            .collect();
        let camera = Camera::overhead(1280, 1024, 0.09, 150.0, [0.0, 0.0], 0.0, 0.0);
        let truth = landmark_truth(Category::Towel, &mesh, &folded, &camera, 0.5);
        let visible: Vec<(&str, bool)> =
            truth.iter().map(|l| (l.name.as_str(), l.visible)).collect();
        assert_eq!(
            visible,
            vec![
                ("top_left", false),
                ("top_right", true),
                ("bottom_right", true),
                ("bottom_left", false)
            ]
        );
        // Flat, all four are seen.
        let flat: Vec<[f64; 3]> = mesh.rest_cm.iter().map(|p| [p[0], 0.25, p[1]]).collect();
        assert!(
            landmark_truth(Category::Towel, &mesh, &flat, &camera, 0.5)
                .iter()
                .all(|l| l.visible)
        );
    }

    #[test]
    fn the_annotation_records_the_drawn_look_and_omits_it_when_off() {
        let mut params = SampleParams::default();
        params.photo.exposure_stops = Some(Range::new(-1.0, 1.0));
        params.photo.label_probability = 1.0;
        let s = generate_sample(Category::Towel, 3, &params).unwrap();
        let photo = s.annotation.photo.clone().expect("a drawn look");
        assert_eq!(photo, s.stage.photo);
        assert!((-1.0..=1.0).contains(&photo.camera.exposure_stops.unwrap()));
        assert!(photo.detail.label.is_some());
        assert_eq!(photo.bright_spot, None);
        let json = serde_json::to_string(&s.annotation).unwrap();
        assert!(json.contains("\"exposure_stops\":"), "{json}");
        let back: Annotation = serde_json::from_str(&json).unwrap();
        assert_eq!(back.photo, s.annotation.photo);
        // Off: the same garment, pose, mask and landmarks, and no `photo` key.
        let plain = generate_sample(Category::Towel, 3, &SampleParams::default()).unwrap();
        assert_eq!(plain.annotation.photo, None);
        assert!(
            !serde_json::to_string(&plain.annotation)
                .unwrap()
                .contains("\"photo\"")
        );
        assert_eq!(plain.mask, s.mask);
        assert_eq!(plain.annotation.landmarks, s.annotation.landmarks);
        assert_ne!(plain.image, s.image);
        // Each annotation is stamped with the parameters it was made from, and only equal
        // parameters stamp alike.
        assert_eq!(s.annotation.generator, Some(params.stamp()));
        assert_eq!(
            plain.annotation.generator,
            Some(SampleParams::default().stamp())
        );
        assert_ne!(params.stamp(), SampleParams::default().stamp());
        assert_eq!(back.generator, s.annotation.generator);
    }

    #[test]
    fn a_garment_too_large_for_the_view_raises_the_camera_and_only_then() {
        // A 75 × 120 cm bath towel: the 115 × 92 cm view holds it at no rotation.
        let big = SampleParams {
            shapes: ShapeRanges {
                towel_short_side_cm: Range::new(75.0, 75.0),
                towel_aspect: Range::new(1.6, 1.6),
                ..ShapeRanges::default()
            },
            max_attempts: 1,
            ..SampleParams::default()
        };
        match generate_sample(Category::Towel, 1, &big) {
            Err(SampleError::Rejected { last, .. }) => {
                assert!(last.contains("does not fit the view"), "{last}");
            }
            other => panic!(
                "expected a rejection, got {:?}",
                other.map(|s| s.annotation.camera)
            ),
        }
        let raised = SampleParams {
            camera: CameraParams {
                max_raise_cm: 100.0,
                ..CameraParams::default()
            },
            ..big
        };
        let s = generate_sample(Category::Towel, 1, &raised).unwrap();
        let camera = s.annotation.camera;
        let height_cm = camera.position_cm[1];
        assert!(height_cm > 150.0 && height_cm <= 250.0, "{height_cm}");
        // The height is a whole number of steps up, and cm per pixel grows with it.
        let steps = (height_cm - 150.0) / (CAMERA_RAISE_STEP * 150.0);
        assert!((steps - steps.round()).abs() < 1e-9, "{steps}");
        let expected = 0.09 * height_cm / 150.0;
        assert!(
            (camera.cm_per_px_at_centre() / expected - 1.0).abs() < 0.01,
            "{} against {expected}",
            camera.cm_per_px_at_centre()
        );
        // The towel is whole in the image: its landmarks inside, at the size drawn.
        for l in &s.annotation.landmarks {
            assert!(l.x > 0.0 && l.x < 1280.0 && l.y > 0.0 && l.y < 1024.0);
        }
        // A garment that fits stays at the camera's own height, drawn as without the raise.
        let small = generate_sample(Category::Towel, 1, &SampleParams::default()).unwrap();
        let allowed = SampleParams {
            camera: raised.camera,
            ..SampleParams::default()
        };
        let same = generate_sample(Category::Towel, 1, &allowed).unwrap();
        assert_eq!(same.annotation.camera, small.annotation.camera);
        assert_eq!(same.image, small.image);
    }

    #[test]
    fn rle_runs_alternate_and_decode_to_the_mask() {
        let mut mask = GrayImage::new(3, 2);
        mask.put_pixel(0, 1, image::Luma([255]));
        mask.put_pixel(1, 0, image::Luma([255]));
        mask.put_pixel(1, 1, image::Luma([255]));
        // Column-major: (0,0) bg, (0,1) fg, (1,0) fg, (1,1) fg, (2,0) bg, (2,1) bg.
        assert_eq!(column_major_rle(&mask), vec![1, 3, 2]);
        assert_eq!(column_major_rle(&GrayImage::new(2, 2)), vec![4]);
    }

    #[test]
    fn spread_square_towels_stay_square_for_scoring() {
        // Every towel square, at the widest drawn aspect: after the spread's wrinkles the
        // scoring must still take each as square (labels up to a quarter turn).
        let params = SampleParams {
            shapes: ShapeRanges {
                square_towel_weight: 1.0,
                square_towel_aspect: Range::new(
                    crate::template::MAX_SQUARE_TOWEL_ASPECT,
                    crate::template::MAX_SQUARE_TOWEL_ASPECT,
                ),
                ..ShapeRanges::default()
            },
            ..SampleParams::default()
        };
        for seed in 0..4 {
            let s = generate_sample(Category::Towel, seed, &params).unwrap();
            let corners: Vec<[f64; 2]> = s
                .annotation
                .landmarks
                .iter()
                .map(LandmarkTruth::top_view_cm)
                .collect();
            assert_eq!(
                garment::equivalent_labelings_of(Category::Towel, &corners).len(),
                4,
                "seed {seed}: {corners:?}"
            );
        }
    }

    #[test]
    fn landmarks_are_the_projection_of_their_particles_and_lie_on_the_mask() {
        let params = SampleParams::default();
        for (k, category) in Category::ALL.into_iter().enumerate() {
            let t = std::time::Instant::now();
            let s = generate_sample(category, 100 + k as u64, &params).unwrap();
            eprintln!(
                "{category}: {:?} {:.2}s",
                s.annotation.sim,
                t.elapsed().as_secs_f64()
            );
            for l in &s.annotation.landmarks {
                let p = s.positions_cm[l.particle as usize];
                let px = s.annotation.camera.project(p).unwrap();
                assert!((px[0] - l.x).abs() < 1e-9 && (px[1] - l.y).abs() < 1e-9);
                let back = s
                    .annotation
                    .camera
                    .pixel_from_table([l.x_cm, l.y_cm])
                    .unwrap();
                assert!((back[0] - l.x).abs() < 1e-6 && (back[1] - l.y).abs() < 1e-6);
                if l.visible {
                    let near = (-1i64..=1).any(|dy| {
                        (-1i64..=1).any(|dx| {
                            let (x, y) = (l.x as i64 + dx, l.y as i64 + dy);
                            s.mask.get_pixel(x as u32, y as u32)[0] == 255
                        })
                    });
                    assert!(near, "{category} {}: no mask pixel within 1 px", l.name);
                }
            }
            assert!(s.annotation.area_px > 10_000);
            // On a coarser folding mesh each landmark is still its particle, at the same place.
            let coarse = s.clone().with_particle_spacing(2.0).unwrap();
            assert!(coarse.mesh.particle_count() < s.mesh.particle_count() / 2);
            assert_eq!(coarse.positions_cm.len(), coarse.mesh.particle_count());
            for (l, c) in s
                .annotation
                .landmarks
                .iter()
                .zip(&coarse.annotation.landmarks)
            {
                let p = coarse.positions_cm[c.particle as usize];
                assert!(
                    (0..3).all(|k| (p[k] - l.position_cm[k]).abs() < 1e-9),
                    "{category} {}: {p:?} against {:?}",
                    l.name,
                    l.position_cm
                );
            }
        }
    }
}
