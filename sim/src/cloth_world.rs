//! A rapier3d world with the table and one garment as a soft body (particles from a
//! [`ClothMesh`], structural and bending edges, self-contacts), and its health checks.
//!
//! Units: the physics runs in metres and seconds (gravity 9.81 m/s² along −Y, rapier's default
//! tolerances are tuned for metres); everything this module returns is in centimetres, in the
//! simulator's world frame (right-handed, Y up, table top at Y = 0).
//!
//! Speed: rapier's default prediction distance (2 cm) makes centimetre cloth with self-contacts
//! several times slower than a 5 mm one, which is ample for particles moving < 1 cm per step.
//!
//! Cost: one step is O(P + E + C) for P particles, E edges and C contact candidates.

use glam::Vec3;
use rapier3d::prelude::*;

use crate::cloth_mesh::ClothMesh;
use crate::fabric::FabricPhysics;
use crate::geometry::dist3;
use crate::gripper::ClothSpring;

const M_PER_CM: f32 = 0.01;

/// The table: a fixed slab whose top is the plane Y = 0.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Table {
    /// Half extents of the top along X and Z, cm, centred on the origin.
    pub half_size_cm: [f64; 2],
    pub friction: f64,
}

impl Default for Table {
    fn default() -> Self {
        Self {
            half_size_cm: [80.0, 60.0],
            friction: 0.6,
        }
    }
}

/// Rapier's default bound on a soft body's adaptive extra substeps.
pub const RAPIER_EXTRA_SUBSTEPS: usize = 4;

/// Step rate and solver effort.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepParams {
    pub rate_hz: f64,
    /// Rapier's solver iterations per step (`num_solver_iterations`, at least 1).
    pub solver_iterations: usize,
    /// The most substeps rapier adds to `solver_iterations` while the cloth is hit fast or
    /// loaded (`soft_bodies.max_extra_substeps`; rapier's default is 4, 0 turns them off).
    pub max_extra_substeps: usize,
    pub self_contacts: bool,
}

impl Default for StepParams {
    fn default() -> Self {
        Self {
            rate_hz: 60.0,
            solver_iterations: 4,
            max_extra_substeps: RAPIER_EXTRA_SUBSTEPS,
            self_contacts: true,
        }
    }
}

/// A state the simulation must not reach.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Unhealthy {
    #[error("a particle position is not finite after step {step}")]
    NonFinite { step: usize },
    #[error("particle {particle} moved {distance_cm:.0} cm from the cloth's start (exploded)")]
    Exploded { particle: usize, distance_cm: f64 },
    #[error("an edge is stretched {strain:.3} beyond its rest length (bound {bound})")]
    Strain { strain: f64, bound: f64 },
    #[error("particle {particle} is {depth_cm:.2} cm below the table top")]
    BelowTable { particle: usize, depth_cm: f64 },
}

/// The world: table plus cloth, and any kinematic bodies (grippers) the cloth's particles are
/// attached to.
pub struct ClothWorld {
    world: PhysicsWorld,
    cloth: SoftBodyHandle,
    pub table: Table,
    steps: usize,
    start_centre_cm: [f64; 3],
    extent_cm: f64,
}

impl ClothWorld {
    /// A world with the table and the cloth of `mesh` at rest in the table plane (rest lengths
    /// from the flat mesh), its particles then moved to `positions_cm`.
    pub fn new(
        mesh: &ClothMesh,
        fabric: &FabricPhysics,
        table: Table,
        step: StepParams,
        positions_cm: &[[f64; 3]],
    ) -> Self {
        Self::with_creases(mesh, fabric, table, step, positions_cm, &[])
    }

    /// [`ClothWorld::new`] with the particles flagged in `crease` (one flag a particle, or none)
    /// on pressed creases: the bending edges that reach one are left out, so the cloth turns
    /// there freely, as at a pressed fold, instead of springing back open (`crate::fold_over`).
    pub fn with_creases(
        mesh: &ClothMesh,
        fabric: &FabricPhysics,
        table: Table,
        step: StepParams,
        positions_cm: &[[f64; 3]],
        crease: &[bool],
    ) -> Self {
        assert_eq!(positions_cm.len(), mesh.particle_count());
        assert!(crease.is_empty() || crease.len() == mesh.particle_count());
        let mut world = PhysicsWorld::new();
        world.integration_parameters.dt = (1.0 / step.rate_hz) as f32;
        world.integration_parameters.num_solver_iterations = step.solver_iterations.max(1);
        world.integration_parameters.normalized_prediction_distance = 0.005;
        world.integration_parameters.soft_bodies.max_extra_substeps = step.max_extra_substeps;
        const SLAB_HALF_THICKNESS_M: f32 = 0.02;
        world.insert(
            RigidBodyBuilder::fixed().translation(Vector::new(0.0, -SLAB_HALF_THICKNESS_M, 0.0)),
            ColliderBuilder::cuboid(
                table.half_size_cm[0] as f32 * M_PER_CM,
                SLAB_HALF_THICKNESS_M,
                table.half_size_cm[1] as f32 * M_PER_CM,
            )
            .friction(table.friction as f32),
        );
        let rest: Vec<Vec3> = mesh
            .rest_cm
            .iter()
            .map(|p| Vec3::new(p[0] as f32, 0.0, p[1] as f32) * M_PER_CM)
            .collect();
        let kg_per_cm2 = fabric.areal_density_g_per_m2 * 1e-3 * 1e-4;
        let masses_kg: Vec<f32> = mesh
            .particle_areas_cm2()
            .iter()
            .map(|a| (a * kg_per_cm2) as f32)
            .collect();
        let radius_m = fabric.thickness_cm as f32 * 0.5 * M_PER_CM;
        let material = SoftBodyMaterial {
            edge_softness: SpringCoefficients::new(
                fabric.stretch_hz as f32,
                fabric.damping_ratio as f32,
            ),
            bend_softness: SpringCoefficients::new(
                fabric.bend_hz as f32,
                fabric.damping_ratio as f32,
            ),
            ..SoftBodyMaterial::default()
        };
        let builder = SoftBodyBuilder::new(rest)
            .surface(mesh.triangles.clone())
            .edges(mesh.structural_edges())
            .bend_edges(
                mesh.bending_edges()
                    .into_iter()
                    .filter(|e| !e.iter().any(|&p| crease.get(p as usize) == Some(&true)))
                    .collect::<Vec<_>>(),
            )
            .material(material)
            .masses(masses_kg)
            .particle_radius(radius_m)
            .self_contacts(step.self_contacts)
            .linear_damping(fabric.air_damping_per_s as f32)
            .surface_collider(ColliderBuilder::ball(radius_m).friction(fabric.friction as f32));
        let cloth = world.insert_soft_body(builder);
        let body = &mut world.soft_bodies[cloth];
        for (i, p) in positions_cm.iter().enumerate() {
            body.set_particle_position(i, vec_from_cm(*p));
        }
        let n = positions_cm.len() as f64;
        let start_centre_cm =
            std::array::from_fn(|k| positions_cm.iter().map(|p| p[k]).sum::<f64>() / n);
        let extent_cm = positions_cm
            .iter()
            .map(|p| dist3(*p, start_centre_cm))
            .fold(0.0, f64::max);
        Self {
            world,
            cloth,
            table,
            steps: 0,
            start_centre_cm,
            extent_cm,
        }
    }

    pub fn dt_secs(&self) -> f64 {
        f64::from(self.world.integration_parameters.dt)
    }

    pub fn steps(&self) -> usize {
        self.steps
    }

    /// One step; fails if the state went non-finite or exploded.
    pub fn step(&mut self) -> Result<(), Unhealthy> {
        self.world.step();
        self.steps += 1;
        let body = &self.world.soft_bodies[self.cloth];
        for (i, p) in body.particle_positions().enumerate() {
            if !p.is_finite() {
                return Err(Unhealthy::NonFinite { step: self.steps });
            }
            let d = dist3(cm_from_vec(p), self.start_centre_cm);
            if d > 3.0 * self.extent_cm + 50.0 {
                return Err(Unhealthy::Exploded {
                    particle: i,
                    distance_cm: d,
                });
            }
        }
        Ok(())
    }

    pub fn positions_cm(&self) -> Vec<[f64; 3]> {
        self.world.soft_bodies[self.cloth]
            .particle_positions()
            .map(cm_from_vec)
            .collect()
    }

    pub fn max_speed_cm_per_s(&self) -> f64 {
        self.world.soft_bodies[self.cloth]
            .particle_velocities()
            .map(|v| f64::from(v.length()) / f64::from(M_PER_CM))
            .fold(0.0, f64::max)
    }

    /// Kinetic plus gravitational potential energy (table top as zero), joules.
    pub fn mechanical_energy_j(&self) -> f64 {
        let body = &self.world.soft_bodies[self.cloth];
        let g = f64::from(-self.world.gravity.y);
        body.particles()
            .iter()
            .map(|p| {
                let m = f64::from(p.mass());
                let v = f64::from(p.velocity().length());
                m * (g * f64::from(p.position().y) + 0.5 * v * v)
            })
            .sum()
    }

    pub fn is_sleeping(&self) -> bool {
        self.world.soft_bodies[self.cloth].is_sleeping()
    }

    /// Wakes the cloth, so that it moves with the bodies its particles are attached to.
    pub fn wake_cloth(&mut self) {
        self.world.soft_bodies[self.cloth].wake_up();
    }

    /// Adds a kinematic (position-based) body at `position_cm`: a body the caller moves, such
    /// as a gripper.
    pub fn insert_kinematic_body(&mut self, position_cm: [f64; 3]) -> RigidBodyHandle {
        self.world.insert_body(
            RigidBodyBuilder::kinematic_position_based().translation(vec_from_cm(position_cm)),
        )
    }

    /// Puts `body` at `position_cm`, unturned, at once (and wakes it).
    pub fn set_body_translation(&mut self, body: RigidBodyHandle, position_cm: [f64; 3]) {
        self.world.bodies[body]
            .set_position(Pose::from_translation(vec_from_cm(position_cm)), true);
    }

    /// Where the kinematic `body` is to be after the next step: at `position_cm`, turned by
    /// `turn` from where it was put ([`Self::set_body_translation`]).
    pub fn set_next_kinematic_pose(
        &mut self,
        body: RigidBodyHandle,
        position_cm: [f64; 3],
        turn: Turn,
    ) {
        let axis = Vec3::new(
            turn.axis[0] as f32,
            turn.axis[1] as f32,
            turn.axis[2] as f32,
        );
        self.world.bodies[body].set_next_kinematic_position(Pose::from_parts(
            vec_from_cm(position_cm),
            Rotation::from_axis_angle(axis, turn.angle_rad as f32),
        ));
    }

    /// Attaches cloth particle `particle` to `body` (rapier's soft-body attachment): it follows
    /// the body until detached.
    pub fn attach_particle(&mut self, particle: usize, body: RigidBodyHandle) {
        self.world.soft_bodies[self.cloth].attach_particle(particle, body, &self.world.bodies);
    }

    /// Pins cloth particle `particle` where it is: it no longer moves.
    pub fn pin_particle(&mut self, particle: usize) {
        self.world.soft_bodies[self.cloth].set_particle_pinned(particle, true);
    }

    /// Frees cloth particle `particle` from the body it is attached to.
    pub fn detach_particle(&mut self, particle: usize) {
        self.world.soft_bodies[self.cloth].detach_particle(particle);
    }

    /// The structural edges with their rest lengths.
    pub fn structural_springs(&self) -> Vec<ClothSpring> {
        self.world.soft_bodies[self.cloth]
            .edges()
            .iter()
            .filter(|e| e.kind == SoftBodyEdgeKind::Structural)
            .map(|e| ClothSpring {
                particles: e.vertices,
                rest_cm: f64::from(e.rest_length / M_PER_CM),
            })
            .collect()
    }

    pub fn particle_masses_kg(&self) -> Vec<f64> {
        self.world.soft_bodies[self.cloth]
            .particles()
            .iter()
            .map(|p| f64::from(p.mass()))
            .collect()
    }

    /// The largest relative stretch of a structural edge, length / rest − 1 (compression, as in a
    /// wrinkle's fold, does not count).
    pub fn max_strain(&self) -> f64 {
        let body = &self.world.soft_bodies[self.cloth];
        body.edges()
            .iter()
            .filter(|e| e.kind == SoftBodyEdgeKind::Structural)
            .map(|e| {
                let [a, b] = e.vertices.map(|i| body.particle_position(i as usize));
                f64::from((a - b).length() / e.rest_length - 1.0)
            })
            .fold(0.0, f64::max)
    }

    /// Fails if an edge is stretched beyond `strain_bound` or a particle centre sank below the
    /// table top (within the table's extent).
    pub fn check_rest_state(&self, strain_bound: f64) -> Result<(), Unhealthy> {
        let strain = self.max_strain();
        if strain > strain_bound {
            return Err(Unhealthy::Strain {
                strain,
                bound: strain_bound,
            });
        }
        for (i, p) in self.positions_cm().into_iter().enumerate() {
            let over_table = p[0].abs() <= self.table.half_size_cm[0]
                && p[2].abs() <= self.table.half_size_cm[1];
            if over_table && p[1] < 0.0 {
                return Err(Unhealthy::BelowTable {
                    particle: i,
                    depth_cm: -p[1],
                });
            }
        }
        Ok(())
    }
}

impl std::fmt::Debug for ClothWorld {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ClothWorld")
            .field("cloth", &self.cloth)
            .field("table", &self.table)
            .field("steps", &self.steps)
            .finish_non_exhaustive()
    }
}

/// A rotation by `angle_rad` about the unit `axis` (right-handed), world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Turn {
    pub axis: [f64; 3],
    pub angle_rad: f64,
}

impl Turn {
    /// No rotation.
    pub const NONE: Turn = Turn {
        axis: [0.0, 1.0, 0.0],
        angle_rad: 0.0,
    };

    /// `v` turned.
    pub fn apply(&self, v: [f64; 3]) -> [f64; 3] {
        glam::DQuat::from_axis_angle(glam::DVec3::from_array(self.axis), self.angle_rad)
            .mul_vec3(glam::DVec3::from_array(v))
            .to_array()
    }
}

pub(crate) fn vec_from_cm(p: [f64; 3]) -> Vec3 {
    Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32) * M_PER_CM
}

pub(crate) fn cm_from_vec(v: Vec3) -> [f64; 3] {
    (v / M_PER_CM).to_array().map(f64::from)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fabric::FabricPreset;
    use crate::template::towel;

    #[test]
    fn a_crease_leaves_out_exactly_the_bending_edges_that_reach_it() {
        let mesh = ClothMesh::from_template(&towel(30.0, 40.0), 1.25).unwrap();
        let flat: Vec<[f64; 3]> = mesh.rest_cm.iter().map(|p| [p[0], 1.0, p[1]]).collect();
        // A crease along the band 0 <= X < 2 cm.
        let crease: Vec<bool> = mesh
            .rest_cm
            .iter()
            .map(|p| (0.0..2.0).contains(&p[0]))
            .collect();
        let bends = |world: &ClothWorld| -> Vec<[u32; 2]> {
            let mut e: Vec<[u32; 2]> = world.world.soft_bodies[world.cloth]
                .edges()
                .iter()
                .filter(|e| e.kind == SoftBodyEdgeKind::Bend)
                .map(|e| {
                    let [a, b] = e.vertices;
                    [a.min(b), a.max(b)]
                })
                .collect();
            e.sort_unstable();
            e
        };
        let physics = FabricPreset::Cotton.physics();
        let all = bends(&ClothWorld::new(
            &mesh,
            &physics,
            Table::default(),
            StepParams::default(),
            &flat,
        ));
        let creased = bends(&ClothWorld::with_creases(
            &mesh,
            &physics,
            Table::default(),
            StepParams::default(),
            &flat,
            &crease,
        ));
        let expected: Vec<[u32; 2]> = all
            .iter()
            .copied()
            .filter(|e| !crease[e[0] as usize] && !crease[e[1] as usize])
            .collect();
        assert!(expected.len() < all.len(), "the band holds bending edges");
        assert_eq!(creased, expected);
    }

    fn towel_world(positions: impl Fn([f64; 2]) -> [f64; 3]) -> ClothWorld {
        let mesh = ClothMesh::from_template(&towel(30.0, 40.0), 1.25).unwrap();
        let released: Vec<[f64; 3]> = mesh.rest_cm.iter().map(|&p| positions(p)).collect();
        ClothWorld::new(
            &mesh,
            &FabricPreset::Terry.physics(),
            Table::default(),
            StepParams::default(),
            &released,
        )
    }

    #[test]
    fn the_energy_of_a_dropped_towel_does_not_grow() {
        let mut world = towel_world(|p| [p[0], 5.0, p[1]]);
        let start = world.mechanical_energy_j();
        // m g h for the whole towel: 450 g/m² × 0.12 m² × 9.81 × 0.05 m.
        let expected = 0.450 * 0.12 * 9.81 * 0.05;
        assert!(
            (start - expected).abs() < 1e-3 * expected,
            "{start} vs {expected}"
        );
        for _ in 0..40 {
            world.step().unwrap();
            let e = world.mechanical_energy_j();
            assert!(e <= start * 1.001, "energy grew to {e} from {start}");
        }
        assert!(world.mechanical_energy_j() < 0.1 * start);
    }

    #[test]
    fn non_finite_and_exploded_states_are_caught() {
        let mut world =
            towel_world(|p| [p[0], if p == [-15.0, -20.0] { f64::NAN } else { 2.0 }, p[1]]);
        let mut error = None;
        for _ in 0..3 {
            if let Err(e) = world.step() {
                error = Some(e);
                break;
            }
        }
        assert!(
            matches!(error, Some(Unhealthy::NonFinite { .. })),
            "{error:?}"
        );
        // One corner flung 10 m away: its edges are torn far beyond any bound.
        let world = towel_world(|p| {
            if p == [15.0, 20.0] {
                [1000.0, 2.0, 20.0]
            } else {
                [p[0], 2.0, p[1]]
            }
        });
        assert!(matches!(
            world.check_rest_state(0.08),
            Err(Unhealthy::Strain { .. })
        ));
        // A flat towel at rest is healthy; one pushed into the table is not.
        assert!(
            towel_world(|p| [p[0], 0.3, p[1]])
                .check_rest_state(0.08)
                .is_ok()
        );
        let sunk = towel_world(|p| [p[0], -0.2, p[1]]);
        assert!(matches!(
            sunk.check_rest_state(0.08),
            Err(Unhealthy::BelowTable { .. })
        ));
    }
}
