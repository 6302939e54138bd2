//! The spread procedure: a garment placed on the table at a random rotation and position, pushed
//! together a little and lifted by a random low-frequency height field, dropped from a few
//! centimetres and left to settle, so wrinkles and slightly curled edges form as when a person
//! spreads a garment by hand (the paper's setting, Sec. 1: "fairly spread" on a table).
//!
//! Perturbation: the rest mesh is compressed along a random in-plane direction by a random
//! fraction (the cloth's edges are then shorter than their rest length and buckle into wrinkles
//! across that direction), and lifted by `drop + amplitude · f(x, z)` where `f` is a sum of three
//! random plane waves of 15–60 cm wavelength scaled into [0, 1]. A garment with a part laid over
//! (`crate::fold_over`) is perturbed the same way from its laid-out mesh, each layer lifted by
//! its height in the layout, so both layers take the same waves.
//!
//! Settling ends when the fastest particle is slower than the threshold (or the cloth sleeps), or
//! at the time cap. The result is rejected, never returned, when the state is unhealthy.
//!
//! Cost: O(steps · P) for P particles; steps ≈ settle time × step rate.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::cloth_mesh::ClothMesh;
use crate::cloth_world::{ClothWorld, RAPIER_EXTRA_SUBSTEPS, StepParams, Table, Unhealthy};
use crate::fabric::FabricPhysics;
use crate::fold_over::{FlatLayout, FoldOverParams};
use crate::leg_cross::LegCrossParams;
use crate::template::{Placement, Range};

/// The spread procedure's knobs (difficulty and physics).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SpreadParams {
    /// Height of the cloth's lowest point above the table at release, cm.
    pub drop_height_cm: Range,
    /// Peak-to-peak height of the low-frequency lift, cm (wrinkles and curled edges grow with it).
    pub wrinkle_amplitude_cm: Range,
    /// In-plane compression along a random direction, as a fraction of the extent.
    pub compression: Range,
    /// Settled when no particle is faster than this, cm/s.
    pub settle_speed_cm_per_s: f64,
    /// Simulated time before settling is checked, s (the fall).
    pub min_settle_secs: f64,
    /// Time cap, s.
    pub max_settle_secs: f64,
    /// Largest structural edge strain accepted at rest.
    pub max_strain: f64,
    pub step_rate_hz: f64,
    /// Rapier's solver iterations per step.
    pub solver_iterations: usize,
    pub self_contacts: bool,
    /// Parts laid over before the drop (`crate::fold_over`; none by default, and then left out
    /// of the parameters' fingerprint).
    #[serde(skip_serializing_if = "FoldOverParams::is_off")]
    pub fold_over: FoldOverParams,
    /// A pants leg carried across the other after the drop (`crate::leg_cross`; none by
    /// default, and then left out of the parameters' fingerprint).
    #[serde(skip_serializing_if = "LegCrossParams::is_off")]
    pub leg_cross: LegCrossParams,
}

impl Default for SpreadParams {
    fn default() -> Self {
        Self {
            drop_height_cm: Range::new(0.5, 3.0),
            wrinkle_amplitude_cm: Range::new(1.0, 4.0),
            compression: Range::new(0.02, 0.08),
            settle_speed_cm_per_s: 1.0,
            min_settle_secs: 0.3,
            max_settle_secs: 2.5,
            max_strain: 0.08,
            step_rate_hz: 60.0,
            solver_iterations: 4,
            self_contacts: true,
            fold_over: FoldOverParams::default(),
            leg_cross: LegCrossParams::default(),
        }
    }
}

/// When a dropped cloth counts as settled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SettleCriterion {
    /// No particle faster than this, cm/s (or the cloth asleep).
    pub speed_cm_per_s: f64,
    /// Simulated time before the speed is checked, s (the fall).
    pub min_secs: f64,
    /// Time cap, s.
    pub max_secs: f64,
}

impl SpreadParams {
    /// The step rate and solver effort of the spread's world, its solver iterations times
    /// `solver_factor`.
    pub fn step_params(&self, solver_factor: usize) -> StepParams {
        StepParams {
            rate_hz: self.step_rate_hz,
            solver_iterations: self.solver_iterations * solver_factor,
            max_extra_substeps: RAPIER_EXTRA_SUBSTEPS,
            self_contacts: self.self_contacts,
        }
    }

    /// The spread's settling criterion.
    pub fn settle(&self) -> SettleCriterion {
        SettleCriterion {
            speed_cm_per_s: self.settle_speed_cm_per_s,
            min_secs: self.min_settle_secs,
            max_secs: self.max_settle_secs,
        }
    }
}

/// Steps `world` (at `rate_hz`) until it settles by `criterion` (`Ok(true)`) or reaches the
/// time cap (`Ok(false)`), both counted from the world's step at the call; `Err` when the state
/// became unhealthy.
pub fn settle(
    world: &mut ClothWorld,
    criterion: &SettleCriterion,
    rate_hz: f64,
) -> Result<bool, Unhealthy> {
    let start = world.steps();
    let max_steps = start + (criterion.max_secs * rate_hz).ceil() as usize;
    let min_steps = start + (criterion.min_secs * rate_hz).ceil() as usize;
    while world.steps() < max_steps {
        world.step()?;
        if world.steps() >= min_steps
            && (world.is_sleeping() || world.max_speed_cm_per_s() < criterion.speed_cm_per_s)
        {
            return Ok(true);
        }
    }
    Ok(false)
}

/// What the simulation did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SimStats {
    pub particles: usize,
    pub steps: usize,
    pub settle_secs: f64,
    /// Whether the speed threshold was reached before the time cap.
    pub settled: bool,
    pub max_strain: f64,
    pub final_max_speed_cm_per_s: f64,
}

/// The settled cloth: particle positions in the world frame (cm).
#[derive(Debug, Clone, PartialEq)]
pub struct SettledCloth {
    pub positions_cm: Vec<[f64; 3]>,
    pub stats: SimStats,
}

/// The random draws of one spread.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Perturbation {
    pub drop_height_cm: f64,
    pub wrinkle_amplitude_cm: f64,
    pub compression: f64,
    pub compression_direction_rad: f64,
    /// (wave vector X, Z in rad/cm, phase) of each plane wave.
    pub waves: [[f64; 3]; 3],
}

impl Perturbation {
    pub fn sample(params: &SpreadParams, rng: &mut impl Rng) -> Self {
        Self {
            drop_height_cm: params.drop_height_cm.sample(rng),
            wrinkle_amplitude_cm: params.wrinkle_amplitude_cm.sample(rng),
            compression: params.compression.sample(rng),
            compression_direction_rad: rng.random_range(0.0..std::f64::consts::PI),
            waves: std::array::from_fn(|_| {
                let wavelength_cm = rng.random_range(15.0..60.0);
                let direction: f64 = rng.random_range(0.0..std::f64::consts::TAU);
                let k = std::f64::consts::TAU / wavelength_cm;
                [
                    k * direction.cos(),
                    k * direction.sin(),
                    rng.random_range(0.0..std::f64::consts::TAU),
                ]
            }),
        }
    }

    /// The released particle positions of a garment laid out as `layout` (its mesh flat, or
    /// with a part laid over) and placed by `placement`: each particle lifted by the drop, the
    /// wave field at its place and its layer's height in the layout.
    pub fn released_positions_cm(
        &self,
        layout: &FlatLayout,
        placement: &Placement,
    ) -> Vec<[f64; 3]> {
        let placed: Vec<[f64; 2]> = layout
            .plane_cm
            .iter()
            .map(|&p| placement.apply(p))
            .collect();
        let n = placed.len() as f64;
        let centre = [
            placed.iter().map(|p| p[0]).sum::<f64>() / n,
            placed.iter().map(|p| p[1]).sum::<f64>() / n,
        ];
        let d = [
            self.compression_direction_rad.cos(),
            self.compression_direction_rad.sin(),
        ];
        let lift = |p: [f64; 2]| -> f64 {
            self.waves
                .iter()
                .map(|w| (w[0] * p[0] + w[1] * p[1] + w[2]).cos())
                .sum::<f64>()
        };
        let heights: Vec<f64> = placed.iter().map(|&p| lift(p)).collect();
        let (lo, hi) = heights
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &h| {
                (a.min(h), b.max(h))
            });
        let span = (hi - lo).max(1e-9);
        placed
            .iter()
            .zip(&heights)
            .zip(&layout.lift_cm)
            .map(|((p, h), layer_cm)| {
                let along = (p[0] - centre[0]) * d[0] + (p[1] - centre[1]) * d[1];
                let squeeze = self.compression * along;
                [
                    p[0] - squeeze * d[0],
                    self.drop_height_cm + self.wrinkle_amplitude_cm * (h - lo) / span + layer_cm,
                    p[1] - squeeze * d[1],
                ]
            })
            .collect()
    }
}

/// Drops and settles the cloth of `mesh` from `released_cm`, the particles flagged in `crease`
/// (one flag a particle, or none) on pressed creases ([`FlatLayout::crease`]); `Err` when the
/// state became unhealthy.
pub fn spread(
    mesh: &ClothMesh,
    fabric: &FabricPhysics,
    params: &SpreadParams,
    table: Table,
    released_cm: &[[f64; 3]],
    crease: &[bool],
) -> Result<SettledCloth, Unhealthy> {
    let mut world = ClothWorld::with_creases(
        mesh,
        fabric,
        table,
        params.step_params(1),
        released_cm,
        crease,
    );
    settle_at_rest(&mut world, params)
}

/// Lets the cloth of `world` settle by the spread's criterion and checks its rest state against
/// the spread's strain bound: the cloth as it lies, its stats counting every step of the world
/// and the settle's time; `Err` when the state became unhealthy.
pub fn settle_at_rest(
    world: &mut ClothWorld,
    params: &SpreadParams,
) -> Result<SettledCloth, Unhealthy> {
    let start = world.steps();
    let settled = settle(world, &params.settle(), params.step_rate_hz)?;
    world.check_rest_state(params.max_strain)?;
    let positions_cm = world.positions_cm();
    Ok(SettledCloth {
        stats: SimStats {
            particles: positions_cm.len(),
            steps: world.steps(),
            settle_secs: (world.steps() - start) as f64 * world.dt_secs(),
            settled,
            max_strain: world.max_strain(),
            final_max_speed_cm_per_s: world.max_speed_cm_per_s(),
        },
        positions_cm,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fabric::FabricPreset;
    use crate::template::towel;

    fn flat_drop(mesh: &ClothMesh, height_cm: f64) -> Vec<[f64; 3]> {
        mesh.rest_cm
            .iter()
            .map(|p| [p[0], height_cm, p[1]])
            .collect()
    }

    #[test]
    fn a_flat_towel_dropped_from_5_cm_settles_flat() {
        let mesh = ClothMesh::from_template(&towel(40.0, 60.0), 1.25).unwrap();
        let fabric = FabricPreset::Terry.physics();
        let params = SpreadParams::default();
        let settled = spread(
            &mesh,
            &fabric,
            &params,
            Table::default(),
            &flat_drop(&mesh, 5.0),
            &[],
        )
        .unwrap();
        eprintln!("{:?}", settled.stats);
        for p in &settled.positions_cm {
            assert!(p[1] >= 0.0 && p[1] <= 1.0, "particle at height {} cm", p[1]);
        }
        assert!(settled.stats.max_strain <= 0.03, "{:?}", settled.stats);
        assert!(settled.stats.settled);
    }

    #[test]
    fn a_towel_over_the_table_edge_hangs_down() {
        // The towel's right 20 cm lie beyond the table's edge at X = 80 cm.
        let mesh = ClothMesh::from_template(&towel(40.0, 60.0), 1.25).unwrap();
        let fabric = FabricPreset::Terry.physics();
        // The slab's edge is a sharp corner that the cloth wraps around: strain concentrates
        // there, which this test does not judge.
        let params = SpreadParams {
            min_settle_secs: 1.0,
            max_settle_secs: 1.5,
            max_strain: 0.5,
            ..SpreadParams::default()
        };
        let released: Vec<[f64; 3]> = mesh
            .rest_cm
            .iter()
            .map(|p| [p[0] + 80.0, 2.0, p[1]])
            .collect();
        let settled = spread(&mesh, &fabric, &params, Table::default(), &released, &[]).unwrap();
        let outside: Vec<&[f64; 3]> = settled
            .positions_cm
            .iter()
            .filter(|p| p[0] > 81.0)
            .collect();
        assert!(!outside.is_empty());
        // The part beyond the edge hangs: its far end is well below the top.
        let lowest = outside.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
        assert!(lowest < -10.0, "lowest {lowest} cm");
        // The part on the table stays on it.
        assert!(
            settled
                .positions_cm
                .iter()
                .filter(|p| p[0] < 75.0)
                .all(|p| p[1] > -0.5)
        );
    }
}
