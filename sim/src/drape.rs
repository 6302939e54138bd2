//! The Cusick drape test in the simulator (G. E. Cusick, "The measurement of fabric drape",
//! Journal of the Textile Institute 59(6), 253–260, 1968; the geometry of BS 5058): a disc of
//! fabric 30 cm across, clamped on a pedestal 18 cm across, hangs under its own weight, and its
//! shadow seen from above gives the drape coefficient
//! DC = (projected area − pedestal area) / (disc area − pedestal area):
//! 1 for a disc that stays flat, 0 for one that hangs straight down.
//!
//! Simulation: the disc is meshed like a garment ([`ClothMesh::from_outline`], the samples'
//! particle spacing), laid flat 40 cm above the table ([`ClothWorld`], with the spread's step
//! rate and solver iterations, so a preset drapes here as it does in the samples), the particles
//! within the pedestal's radius pinned (Cusick's clamping discs: the clamped part does not move,
//! and the skirt beyond it hangs free of any support), and released; it settles by the spread's
//! criterion ([`crate::spread::settle`]). The clamp is pinning rather than a cylinder collider:
//! rapier's contacts between the cloth's particles and a cylinder's rim do not come to rest (the
//! skirt jitters at metres per second and never settles), and a skirt hanging outside the disc
//! touches nothing anyway. The projected area is the top-view [`Raster`] of the settled
//! triangles (the fold scores' raster); the disc area is the flat mesh's, so a disc that keeps
//! its shape scores 1 up to the raster's cell.
//!
//! Drape nodes (the folds of the skirt): the outermost particle radius in each of
//! [`NODE_BINS`] angular bins, smoothed, and the number of its rises above the mean by more than
//! a quarter of its half range, with hysteresis.
//!
//! Cost: O(steps · P) for P particles (the simulation; steps ≈ settle time × step rate), plus
//! O(T · a / c²) for the raster of T triangles of area a on cells of side c.

use image::{Rgb, RgbImage};

use crate::cloth_mesh::{ClothMesh, MeshError};
use crate::cloth_world::{ClothWorld, RAPIER_EXTRA_SUBSTEPS, StepParams, Table, Unhealthy};
use crate::fabric::FabricPhysics;
use crate::fold_score::{Raster, top_view_cm};
use crate::spread::{SettleCriterion, SpreadParams, settle};

/// The specimen's diameter in Cusick's test, cm.
pub const DISC_DIAMETER_CM: f64 = 30.0;
/// The support disc's diameter in Cusick's test, cm.
pub const PEDESTAL_DIAMETER_CM: f64 = 18.0;
/// Angular bins of the skirt's outline for counting drape nodes.
pub const NODE_BINS: usize = 72;

/// The test's knobs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrapeParams {
    /// Particle spacing of the disc's mesh, cm (the samples' default).
    pub particle_spacing_cm: f64,
    /// Height of the clamp above the table, cm.
    pub pedestal_height_cm: f64,
    pub settle: SettleCriterion,
    pub step_rate_hz: f64,
    pub solver_iterations: usize,
    pub self_contacts: bool,
    /// Side of the raster's cells (and of the picture's pixels), cm.
    pub cell_cm: f64,
}

impl Default for DrapeParams {
    fn default() -> Self {
        let spread = SpreadParams::default();
        Self {
            particle_spacing_cm: crate::sample::SampleParams::default().particle_spacing_cm,
            pedestal_height_cm: 40.0,
            // The spread's speed threshold; a hanging skirt swings longer than a spread garment.
            settle: SettleCriterion {
                speed_cm_per_s: spread.settle_speed_cm_per_s,
                min_secs: 0.5,
                max_secs: 6.0,
            },
            step_rate_hz: spread.step_rate_hz,
            solver_iterations: spread.solver_iterations,
            self_contacts: spread.self_contacts,
            cell_cm: 0.1,
        }
    }
}

/// Why the test could not give a drape coefficient.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum DrapeError {
    #[error("drape parameter {field} must be positive and finite, got {value}")]
    Param { field: &'static str, value: f64 },
    #[error("meshing the disc: {0}")]
    Mesh(#[from] MeshError),
    #[error("the draped disc's simulation is unhealthy: {0}")]
    Unhealthy(#[from] Unhealthy),
}

/// The outcome of one drape test.
#[derive(Debug, Clone, PartialEq)]
pub struct Drape {
    pub drape_coefficient: f64,
    /// The settled disc's top-view area, cm².
    pub projected_area_cm2: f64,
    /// The flat disc's area (the mesh's), cm².
    pub disc_area_cm2: f64,
    pub pedestal_area_cm2: f64,
    /// Simulated time until settled (or the cap), s.
    pub settle_secs: f64,
    /// Whether the settling criterion was met before the time cap.
    pub settled: bool,
    /// The largest relative stretch of a structural edge at rest (the skirt's weight hangs on
    /// the edges at the clamp's rim).
    pub max_strain: f64,
    /// The disc mesh's particles.
    pub particles: usize,
    /// Folds of the skirt.
    pub drape_nodes: usize,
    /// The settled disc's particles, world frame, cm.
    pub positions_cm: Vec<[f64; 3]>,
    /// The top view: the shadow dark grey, the pedestal's rim red, the flat disc's rim blue.
    pub top_view: RgbImage,
}

/// The closed outline of a disc of `radius_cm` centred on the origin, vertices at most
/// `spacing_cm` apart, clockwise on the screen.
fn disc_outline(radius_cm: f64, spacing_cm: f64) -> Vec<[f64; 2]> {
    let n = ((std::f64::consts::TAU * radius_cm / spacing_cm).ceil() as usize).max(8);
    (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            [radius_cm * a.cos(), radius_cm * a.sin()]
        })
        .collect()
}

fn check_positive(field: &'static str, value: f64) -> Result<(), DrapeError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(DrapeError::Param { field, value })
    }
}

/// Runs the Cusick test on `fabric`.
pub fn drape_test(fabric: &FabricPhysics, params: &DrapeParams) -> Result<Drape, DrapeError> {
    check_positive("particle_spacing_cm", params.particle_spacing_cm)?;
    check_positive("pedestal_height_cm", params.pedestal_height_cm)?;
    check_positive("step_rate_hz", params.step_rate_hz)?;
    check_positive("cell_cm", params.cell_cm)?;
    let disc_radius_cm = 0.5 * DISC_DIAMETER_CM;
    let pedestal_radius_cm = 0.5 * PEDESTAL_DIAMETER_CM;
    let mesh = ClothMesh::from_outline(
        &disc_outline(disc_radius_cm, params.particle_spacing_cm),
        params.particle_spacing_cm,
    )?;
    let rest_height_cm = params.pedestal_height_cm + 0.5 * fabric.thickness_cm;
    let flat: Vec<[f64; 3]> = mesh
        .rest_cm
        .iter()
        .map(|p| [p[0], rest_height_cm, p[1]])
        .collect();
    let mut world = ClothWorld::new(
        &mesh,
        fabric,
        Table::default(),
        StepParams {
            rate_hz: params.step_rate_hz,
            solver_iterations: params.solver_iterations,
            max_extra_substeps: RAPIER_EXTRA_SUBSTEPS,
            self_contacts: params.self_contacts,
        },
        &flat,
    );
    for (i, p) in mesh.rest_cm.iter().enumerate() {
        if p[0].hypot(p[1]) <= pedestal_radius_cm {
            world.pin_particle(i);
        }
    }
    let settled = settle(&mut world, &params.settle, params.step_rate_hz)?;
    let positions_cm = world.positions_cm();
    let raster = top_view_raster(&mesh.triangles, &positions_cm, params.cell_cm);
    let projected_area_cm2 = raster.covered_area_cm2();
    let disc_area_cm2 = mesh.area_cm2();
    let pedestal_area_cm2 = std::f64::consts::PI * pedestal_radius_cm * pedestal_radius_cm;
    Ok(Drape {
        drape_coefficient: drape_coefficient(projected_area_cm2, disc_area_cm2, pedestal_area_cm2),
        projected_area_cm2,
        disc_area_cm2,
        pedestal_area_cm2,
        settle_secs: world.steps() as f64 * world.dt_secs(),
        settled,
        max_strain: world.max_strain(),
        particles: mesh.particle_count(),
        drape_nodes: drape_nodes(&positions_cm),
        top_view: picture(&raster, pedestal_radius_cm, disc_radius_cm),
        positions_cm,
    })
}

/// Cusick's drape coefficient of a shadow of `projected_cm2` from a disc of `disc_cm2` on a
/// pedestal of `pedestal_cm2`.
pub fn drape_coefficient(projected_cm2: f64, disc_cm2: f64, pedestal_cm2: f64) -> f64 {
    (projected_cm2 - pedestal_cm2) / (disc_cm2 - pedestal_cm2)
}

/// The top view of the triangles at `positions_cm` on a square grid centred on the pedestal's
/// axis, wide enough for the flat disc.
fn top_view_raster(triangles: &[[u32; 3]], positions_cm: &[[f64; 3]], cell_cm: f64) -> Raster {
    let half_cm = 0.5 * DISC_DIAMETER_CM + 1.0;
    let side = (2.0 * half_cm / cell_cm).ceil() as usize;
    let mut raster = Raster::new([-half_cm, -half_cm], cell_cm, [side, side]);
    raster.fill(triangles, &top_view_cm(positions_cm));
    raster
}

/// The number of drape nodes of a settled disc (see the module doc).
pub fn drape_nodes(positions_cm: &[[f64; 3]]) -> usize {
    let mut outer = [0.0f64; NODE_BINS];
    for p in positions_cm {
        let angle = p[2].atan2(p[0]).rem_euclid(std::f64::consts::TAU);
        let bin = ((angle / std::f64::consts::TAU * NODE_BINS as f64) as usize).min(NODE_BINS - 1);
        outer[bin] = outer[bin].max(p[0].hypot(p[2]));
    }
    // A circular moving average over five bins evens out the bins the mesh's rim samples miss.
    let smooth: Vec<f64> = (0..NODE_BINS)
        .map(|i| {
            (0..5)
                .map(|k| outer[(i + NODE_BINS + k - 2) % NODE_BINS])
                .sum::<f64>()
                / 5.0
        })
        .collect();
    let mean = smooth.iter().sum::<f64>() / NODE_BINS as f64;
    let (lo, hi) = smooth
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &r| {
            (a.min(r), b.max(r))
        });
    let band = 0.25 * 0.5 * (hi - lo);
    if band <= 1e-6 {
        return 0;
    }
    // Start in a trough, so that the count of rises is the count of peaks around the circle.
    let start = (0..NODE_BINS)
        .min_by(|&a, &b| smooth[a].total_cmp(&smooth[b]))
        .unwrap_or(0);
    let mut high = false;
    let mut nodes = 0;
    for k in 0..NODE_BINS {
        let r = smooth[(start + k) % NODE_BINS];
        if !high && r > mean + band {
            high = true;
            nodes += 1;
        } else if high && r < mean - band {
            high = false;
        }
    }
    nodes
}

/// The shadow in dark grey on white, one pixel per cell (+X right, +Z down, as the camera sees
/// it), the pedestal's rim red and the flat disc's rim blue.
fn picture(raster: &Raster, pedestal_radius_cm: f64, disc_radius_cm: f64) -> RgbImage {
    let [w, h] = raster.size;
    let c = raster.cell_cm;
    RgbImage::from_fn(w as u32, h as u32, |i, j| {
        let x = raster.origin[0] + (f64::from(i) + 0.5) * c;
        let z = raster.origin[1] + (f64::from(j) + 0.5) * c;
        let r = x.hypot(z);
        if (r - pedestal_radius_cm).abs() < 0.6 * c {
            Rgb([220, 30, 30])
        } else if (r - disc_radius_cm).abs() < 0.6 * c {
            Rgb([40, 80, 220])
        } else if raster.cells[j as usize * w + i as usize] {
            Rgb([70, 70, 70])
        } else {
            Rgb([255, 255, 255])
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fabric(bend_hz: f64, areal_density_g_per_m2: f64) -> FabricPhysics {
        FabricPhysics {
            areal_density_g_per_m2,
            stretch_hz: 120.0,
            bend_hz,
            damping_ratio: 1.0,
            friction: 0.6,
            air_damping_per_s: 1.5,
            thickness_cm: 0.3,
        }
    }

    #[test]
    fn the_coefficient_is_one_for_the_flat_disc_and_zero_for_the_pedestal_alone() {
        assert_eq!(drape_coefficient(700.0, 700.0, 254.0), 1.0);
        assert_eq!(drape_coefficient(254.0, 700.0, 254.0), 0.0);
        assert!((drape_coefficient(477.0, 700.0, 254.0) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn a_very_stiff_disc_stays_nearly_flat_and_a_very_limp_one_hangs() {
        // The bending edges are distance springs across each hinge, which resist a fold only at
        // second order, and the solver's iterations bound how stiff they get: the stiff disc
        // needs many more iterations than the samples use to stay nearly flat.
        let stiff = drape_test(
            &FabricPhysics {
                stretch_hz: 400.0,
                ..fabric(400.0, 150.0)
            },
            &DrapeParams {
                solver_iterations: 32,
                ..DrapeParams::default()
            },
        )
        .unwrap();
        assert!(stiff.drape_coefficient > 0.8, "{}", stiff.drape_coefficient);
        let params = DrapeParams::default();
        let limp = drape_test(&fabric(0.05, 400.0), &params).unwrap();
        assert!(limp.drape_coefficient < 0.1, "{}", limp.drape_coefficient);
        assert!(limp.settled && stiff.settled);
        // The clamped centre stays where it was laid.
        let spacing_cm = params.particle_spacing_cm;
        let mesh = ClothMesh::from_outline(&disc_outline(15.0, spacing_cm), spacing_cm).unwrap();
        let rest_height_cm = params.pedestal_height_cm + 0.15;
        for (rest, p) in mesh.rest_cm.iter().zip(&limp.positions_cm) {
            if rest[0].hypot(rest[1]) <= 9.0 {
                assert!((p[1] - rest_height_cm).abs() < 1e-3, "{p:?}");
                assert!((p[0] - rest[0]).abs() < 1e-3 && (p[2] - rest[1]).abs() < 1e-3);
            }
        }
        // The limp skirt hangs below the clamp by about its width (6 cm).
        let lowest = limp
            .positions_cm
            .iter()
            .map(|p| p[1])
            .fold(f64::INFINITY, f64::min);
        assert!(
            (params.pedestal_height_cm - lowest - 6.0).abs() < 1.0,
            "lowest {lowest} cm"
        );
    }

    #[test]
    fn nodes_are_counted_from_the_outline_of_a_wavy_skirt() {
        // A skirt whose rim radius is 12 + 2 cos(kθ) has k nodes.
        for k in [4usize, 6, 9] {
            let positions: Vec<[f64; 3]> = (0..720)
                .map(|i| {
                    let a = std::f64::consts::TAU * f64::from(i) / 720.0;
                    let r = 12.0 + 2.0 * (k as f64 * a + 0.3).cos();
                    [r * a.cos(), 30.0, r * a.sin()]
                })
                .collect();
            assert_eq!(drape_nodes(&positions), k);
        }
        // A flat round disc has none.
        let round: Vec<[f64; 3]> = disc_outline(15.0, 0.5)
            .into_iter()
            .map(|p| [p[0], 40.0, p[1]])
            .collect();
        assert_eq!(drape_nodes(&round), 0);
    }

    #[test]
    fn bad_parameters_are_named() {
        let params = DrapeParams {
            cell_cm: 0.0,
            ..DrapeParams::default()
        };
        assert_eq!(
            drape_test(&fabric(3.0, 150.0), &params),
            Err(DrapeError::Param {
                field: "cell_cm",
                value: 0.0
            })
        );
        let nan = FabricPhysics {
            areal_density_g_per_m2: f64::NAN,
            ..fabric(3.0, 150.0)
        };
        assert!(matches!(
            drape_test(&nan, &DrapeParams::default()),
            Err(DrapeError::Unhealthy(_))
        ));
    }
}
