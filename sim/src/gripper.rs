//! What a closing gripper takes of the cloth, and when held cloth slips out of it.
//!
//! Two models, chosen by `[folding.robot] gripper`:
//!
//! - [`GripperKind::Ideal`]: every particle within `grasp_radius_cm` of the grasp point in the
//!   top view, through every layer, held rigidly; no positioning error, no force bound.
//! - [`GripperKind::TwoFinger`] (the default): a parallel two-finger gripper such as the Robotiq
//!   2F-85 (stroke 85 mm, grip force 20–235 N; Robotiq, *2F-85 & 2F-140 Instruction Manual*,
//!   specifications) or the Franka Hand (stroke 80 mm, 70 N continuous; Franka Emika, *Product
//!   Manual Franka Hand*), lowered onto the cloth on the table with its fingers opened
//!   `finger_opening_cm` and closed. The wrist turns freely about the vertical, so the cloth the
//!   fingers sweep together is taken as the disc of that opening's diameter around the grasp
//!   point ([`TwoFinger::footprint_radius_cm`]).
//!
//! The two-finger decision ([`TwoFinger::close`]), from the particles at the moment of closing:
//!
//! 1. **Positioning error.** The gripper lands at the planned point plus an error drawn from
//!    N(0, σ²) per table axis (`positioning_sigma_cm`: the camera-to-robot calibration error; a
//!    hand-eye calibration leaves a few millimetres, hence 0.5 cm). The draw comes from a ChaCha8
//!    stream keyed by the attempt's seed and the grasp's fold, pass, option and gripper index
//!    ([`positioning_error_cm`]), so it is the same on any thread count.
//! 2. **Pinch.** Fingers can only close on cloth they can get under or gather: at an **edge**,
//!    where the footprint's rim leaves the cloth in the top view (a free edge, a fold's crease or
//!    a stack's border), or at a **ridge**, where the cloth in the footprint stands at least
//!    `ridge_height_cm` above its lowest part (a wrinkle the fingers gather). On flat interior
//!    cloth the fingers slide over it and close on nothing: the grasp is [`Pinch::None`] and
//!    takes no particle (an empty gripper).
//! 3. **Layers.** At an edge the lower finger slides along the table under the cloth, so it
//!    takes every layer in the footprint: a folded stack is grasped whole at its border. At a
//!    ridge the fingertips gather the cloth from above and reach `pinch_depth_cm` below the
//!    topmost particle in the footprint, so a layer lying deeper under another is not taken.
//!    Where one layer lies over another without an edge in the footprint (a flap's free edge on
//!    the cloth beneath), the step down is a ridge only when it is `ridge_height_cm` high.
//!
//! **Hold** ([`TwoFinger::slipping`]): the taken particles are attached rigidly to the gripper
//! (rapier's soft-body attachment, which is stable; the gripper turns over with the flap, see
//! [`crate::g_fold`]), and each step every held particle's pull is estimated from its stretched
//! structural edges to cloth outside the grip: an edge with a free particle of mass m at its
//! other end acts as a spring of stiffness m (2π f)² for the fabric's stretch frequency f
//! (rapier's soft constraints are specified by natural frequency on the constraint's effective
//! mass, which is the free particle's when the other end is driven).
//! Coulomb friction on both pads bounds the hold at 2 μ F for grip force F and pad friction μ
//! (`pad_friction`, rubber on woven cotton about 0.5); it is shared evenly over the particles still
//! held, and a particle pulled harder than its share is let go (slipped). Compression and bending
//! do not pull. The simulated cloth is softer than real cloth, so its pulls are the simulation's
//! and a realistic grip force rarely lets go of an intact fold.
//!
//! Cost: a closing is O(P + T·R) for P particles, T triangles and R = 24 rim samples; a hold
//! check is O(E) for E structural edges.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::geometry::{dist, top_view};

/// Which gripper model closes on the cloth.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GripperKind {
    /// Every particle within the grasp radius, every layer, held rigidly.
    Ideal,
    /// A parallel two-finger gripper: edges (every layer) and ridges (the top) only,
    /// friction-bounded hold.
    #[default]
    TwoFinger,
}

/// The two-finger gripper's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoFinger {
    /// The finger opening before closing, cm.
    pub finger_opening_cm: f64,
    /// How far below the topmost cloth in the footprint the fingertips reach at a ridge, cm.
    pub pinch_depth_cm: f64,
    /// The relief within the footprint that the fingers can gather, cm.
    pub ridge_height_cm: f64,
    /// The closing force of the fingers, N.
    pub grip_force_n: f64,
    /// Coulomb friction between a finger pad and the cloth.
    pub pad_friction: f64,
}

/// Why a gripper could close on cloth (or could not).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Pinch {
    /// The footprint's rim leaves the cloth: the fingers get under it.
    Edge,
    /// The cloth stands up within the footprint: the fingers gather it.
    Ridge,
    /// Flat interior cloth, or none: the fingers close on nothing.
    None,
}

/// What one closing takes.
#[derive(Debug, Clone, PartialEq)]
pub struct Taken {
    pub particles: Vec<u32>,
    pub pinch: Pinch,
}

/// Identifies a grasp within an attempt, for its positioning error's random stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GraspIndex {
    pub fold: usize,
    pub pass: usize,
    pub option: usize,
    pub gripper: usize,
}

/// A structural edge of the cloth with its rest length, cm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClothSpring {
    pub particles: [u32; 2],
    pub rest_cm: f64,
}

/// Rim samples of the footprint tested for cloth cover.
const RIM_SAMPLES: usize = 24;

/// The positioning error of grasp `index` of the attempt seeded `seed`: (X, Z) cm, each axis
/// N(0, `sigma_cm`²).
pub fn positioning_error_cm(seed: u64, index: GraspIndex, sigma_cm: f64) -> [f64; 2] {
    if sigma_cm <= 0.0 {
        return [0.0, 0.0];
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let key = |v: usize, bits: u32| (v as u64) & ((1 << bits) - 1);
    rng.set_stream(
        key(index.fold, 16) << 48
            | key(index.pass, 16) << 32
            | key(index.option, 24) << 8
            | key(index.gripper, 8),
    );
    [0, 1].map(|_| {
        let z: f64 = StandardNormal.sample(&mut rng);
        sigma_cm * z
    })
}

impl TwoFinger {
    pub fn footprint_radius_cm(&self) -> f64 {
        self.finger_opening_cm / 2.0
    }

    /// The most the two pads hold by friction, N.
    pub fn capacity_n(&self) -> f64 {
        2.0 * self.pad_friction * self.grip_force_n
    }

    /// What the fingers take closing at `point_cm` (top view, after the positioning error) on
    /// the cloth of `triangles` at `positions_cm`.
    pub fn close(
        &self,
        positions_cm: &[[f64; 3]],
        triangles: &[[u32; 3]],
        point_cm: [f64; 2],
    ) -> Taken {
        let r = self.footprint_radius_cm();
        let inside: Vec<u32> = (0..positions_cm.len() as u32)
            .filter(|&i| dist(top_view(positions_cm[i as usize]), point_cm) <= r)
            .collect();
        let height = |i: &u32| positions_cm[*i as usize][1];
        let Some(top) = inside.iter().map(height).max_by(f64::total_cmp) else {
            return Taken {
                particles: Vec::new(),
                pinch: Pinch::None,
            };
        };
        let lowest = inside.iter().map(height).fold(f64::INFINITY, f64::min);
        let pinch = if rim_leaves_cloth(positions_cm, triangles, point_cm, r) {
            Pinch::Edge
        } else if top - lowest >= self.ridge_height_cm {
            Pinch::Ridge
        } else {
            Pinch::None
        };
        let particles = match pinch {
            Pinch::None => Vec::new(),
            Pinch::Edge => inside,
            Pinch::Ridge => inside
                .into_iter()
                .filter(|i| height(i) >= top - self.pinch_depth_cm)
                .collect(),
        };
        Taken { particles, pinch }
    }

    /// Of the particles `held` (a mask over all particles), those whose pull exceeds their
    /// share of the grip's friction bound: the pull of each is the vector sum, over its springs
    /// to particles outside the grip, of m (2π `stretch_hz`)² times the spring's stretch, with m
    /// the outside particle's mass (`masses_kg`); positions in cm.
    pub fn slipping(
        &self,
        positions_cm: &[[f64; 3]],
        springs: &[ClothSpring],
        masses_kg: &[f64],
        stretch_hz: f64,
        held: &[bool],
    ) -> Vec<u32> {
        let count = held.iter().filter(|&&h| h).count();
        if count == 0 {
            return Vec::new();
        }
        let omega2 = (2.0 * std::f64::consts::PI * stretch_hz).powi(2);
        let mut pull_n = vec![[0.0f64; 3]; positions_cm.len()];
        for s in springs {
            let [a, b] = s.particles.map(|i| i as usize);
            let (inner, outer) = match (held[a], held[b]) {
                (true, false) => (a, b),
                (false, true) => (b, a),
                _ => continue,
            };
            let d: [f64; 3] =
                std::array::from_fn(|c| positions_cm[outer][c] - positions_cm[inner][c]);
            let length = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let stretch_m = (length - s.rest_cm) * 0.01;
            if stretch_m <= 0.0 || length <= 0.0 {
                continue;
            }
            let force = masses_kg[outer] * omega2 * stretch_m;
            for c in 0..3 {
                pull_n[inner][c] += force * d[c] / length;
            }
        }
        let share_n = self.capacity_n() / count as f64;
        (0..positions_cm.len() as u32)
            .filter(|&i| {
                let f = pull_n[i as usize];
                held[i as usize] && (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt() > share_n
            })
            .collect()
    }
}

/// Whether some sample of the circle of radius `r` around `centre` lies outside every
/// triangle's top view.
fn rim_leaves_cloth(
    positions_cm: &[[f64; 3]],
    triangles: &[[u32; 3]],
    centre: [f64; 2],
    r: f64,
) -> bool {
    let near: Vec<[[f64; 2]; 3]> = triangles
        .iter()
        .map(|t| t.map(|i| top_view(positions_cm[i as usize])))
        .filter(|t| t.iter().any(|&p| dist(p, centre) <= r + edge_bound(t)))
        .collect();
    (0..RIM_SAMPLES).any(|k| {
        let a = std::f64::consts::TAU * k as f64 / RIM_SAMPLES as f64;
        let q = [centre[0] + r * a.cos(), centre[1] + r * a.sin()];
        !near.iter().any(|t| in_triangle(q, t))
    })
}

/// The longest side of a triangle: any point of it lies within this of a corner.
fn edge_bound(t: &[[f64; 2]; 3]) -> f64 {
    dist(t[0], t[1]).max(dist(t[1], t[2])).max(dist(t[2], t[0]))
}

fn in_triangle(q: [f64; 2], t: &[[f64; 2]; 3]) -> bool {
    let side =
        |a: [f64; 2], b: [f64; 2]| (b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0]);
    let s = [side(t[0], t[1]), side(t[1], t[2]), side(t[2], t[0])];
    s.iter().all(|&v| v >= 0.0) || s.iter().all(|&v| v <= 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A flat grid of `nx` × `nz` particles `h` cm apart at height `y`, from the origin, with
    /// its triangles (offset by `first` particle).
    fn grid(nx: u32, nz: u32, h: f64, y: f64, first: u32) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let positions = (0..nx)
            .flat_map(|i| (0..nz).map(move |j| [f64::from(i) * h, y, f64::from(j) * h]))
            .collect();
        let at = |i: u32, j: u32| first + i * nz + j;
        let triangles = (0..nx - 1)
            .flat_map(|i| {
                (0..nz - 1).flat_map(move |j| {
                    [
                        [at(i, j), at(i + 1, j), at(i + 1, j + 1)],
                        [at(i, j), at(i + 1, j + 1), at(i, j + 1)],
                    ]
                })
            })
            .collect();
        (positions, triangles)
    }

    fn gripper() -> TwoFinger {
        TwoFinger {
            finger_opening_cm: 4.0,
            pinch_depth_cm: 0.5,
            ridge_height_cm: 1.0,
            grip_force_n: 20.0,
            pad_friction: 0.5,
        }
    }

    /// Brute force: the particles of `positions` within `r` of `q` in the top view and at least
    /// `min_y` high.
    fn within(positions: &[[f64; 3]], q: [f64; 2], r: f64, min_y: f64) -> Vec<u32> {
        (0..positions.len() as u32)
            .filter(|&i| {
                let p = positions[i as usize];
                (p[0] - q[0]).hypot(p[2] - q[1]) <= r && p[1] >= min_y
            })
            .collect()
    }

    #[test]
    fn a_grasp_at_an_edge_takes_the_cloth_within_the_footprint() {
        // 30 × 20 cm at 1 cm; the grasp 1 cm inside the edge X = 0.
        let (positions, triangles) = grid(31, 21, 1.0, 0.2, 0);
        let q = [1.0, 10.0];
        let taken = gripper().close(&positions, &triangles, q);
        assert_eq!(taken.pinch, Pinch::Edge);
        assert_eq!(taken.particles, within(&positions, q, 2.0, 0.0));
        assert!(taken.particles.len() >= 9);
        // The edge particles are among them.
        assert!(
            taken
                .particles
                .iter()
                .any(|&i| positions[i as usize][0] == 0.0)
        );
    }

    #[test]
    fn a_grasp_in_the_middle_of_flat_cloth_takes_nothing() {
        let (positions, triangles) = grid(31, 21, 1.0, 0.2, 0);
        let taken = gripper().close(&positions, &triangles, [15.0, 10.0]);
        assert_eq!(
            taken,
            Taken {
                particles: Vec::new(),
                pinch: Pinch::None
            }
        );
        // Beside the cloth entirely: nothing either.
        let off = gripper().close(&positions, &triangles, [-10.0, 10.0]);
        assert!(off.particles.is_empty());
    }

    #[test]
    fn a_wrinkle_standing_above_the_ridge_height_is_gathered() {
        let (mut positions, triangles) = grid(31, 21, 1.0, 0.2, 0);
        // A 1.5 cm high wrinkle along X = 15.
        for p in positions.iter_mut() {
            p[1] += 1.5 * (-(p[0] - 15.0).powi(2)).exp();
        }
        let taken = gripper().close(&positions, &triangles, [15.0, 10.0]);
        assert_eq!(taken.pinch, Pinch::Ridge);
        // The crest within the pinch depth: the line X = 15 (1.7 cm) only, the neighbours at
        // 0.2 + 1.5/e ≈ 0.75 cm lie 0.95 cm below it.
        assert_eq!(
            taken.particles,
            within(&positions, [15.0, 10.0], 2.0, 1.7 - 0.5)
        );
        assert_eq!(taken.particles.len(), 5);
    }

    /// A 20 × 20 cm sheet at 0.2 cm and a 10 × 20 cm flap over its half X ≤ 10 at 0.8 cm, the
    /// flap's free edge at X = 10 (a fold over the edge X = 0 would look the same).
    fn double_layer() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let (mut positions, mut triangles) = grid(21, 21, 1.0, 0.2, 0);
        let (flap, flap_triangles) = grid(11, 21, 1.0, 0.8, positions.len() as u32);
        positions.extend(flap);
        triangles.extend(flap_triangles);
        (positions, triangles)
    }

    #[test]
    fn at_a_stacks_border_every_layer_is_taken() {
        let (positions, triangles) = double_layer();
        // At the stack's border X = 0 both layers end: the rim leaves the cloth and the lower
        // finger slides under both.
        let q = [1.0, 10.0];
        let taken = gripper().close(&positions, &triangles, q);
        assert_eq!(taken.pinch, Pinch::Edge);
        assert_eq!(taken.particles, within(&positions, q, 2.0, 0.0));
        let sheet = 21 * 21;
        assert!(taken.particles.iter().any(|&i| i < sheet));
        assert!(taken.particles.iter().any(|&i| i >= sheet));
    }

    #[test]
    fn over_a_layer_beneath_only_the_top_is_taken() {
        let (mut positions, triangles) = double_layer();
        // At the flap's edge the footprint stays on the cloth below: no rim leaves the cloth,
        // and the step down is 0.6 cm, under the ridge height.
        let q = [10.0, 10.0];
        assert_eq!(
            gripper().close(&positions, &triangles, q).pinch,
            Pinch::None
        );
        // A 1.5 cm wrinkle of the flap along X = 5 is gathered from above: its crest within the
        // pinch depth, nothing of the sheet 0.6 cm under the flap.
        let sheet = 21 * 21;
        for p in positions.iter_mut().skip(sheet) {
            p[1] += 1.5 * (-(p[0] - 5.0).powi(2)).exp();
        }
        let q = [5.0, 10.0];
        let taken = gripper().close(&positions, &triangles, q);
        assert_eq!(taken.pinch, Pinch::Ridge);
        assert_eq!(taken.particles, within(&positions, q, 2.0, 2.3 - 0.5));
        assert!(!taken.particles.is_empty());
        assert!(taken.particles.iter().all(|&i| i as usize >= sheet));
    }

    #[test]
    fn the_positioning_error_has_its_sigma_and_is_reproducible() {
        const N: usize = 4000;
        let sigma = 0.5;
        let draws: Vec<f64> = (0..N)
            .flat_map(|k| {
                let index = GraspIndex {
                    fold: k % 7,
                    pass: k / 7 % 3,
                    option: k / 21,
                    gripper: k % 2,
                };
                positioning_error_cm(99, index, sigma)
            })
            .collect();
        let n = draws.len() as f64;
        let mean = draws.iter().sum::<f64>() / n;
        let var = draws.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
        // Standard errors: σ/√n for the mean, σ²·√(2/(n−1)) for the variance; 4 of them.
        assert!(mean.abs() < 4.0 * sigma / n.sqrt(), "mean {mean}");
        assert!(
            (var - sigma * sigma).abs() < 4.0 * sigma * sigma * (2.0 / (n - 1.0)).sqrt(),
            "variance {var}"
        );
        let index = GraspIndex {
            fold: 1,
            pass: 0,
            option: 2,
            gripper: 1,
        };
        let here = positioning_error_cm(5, index, sigma);
        let there = std::thread::spawn(move || positioning_error_cm(5, index, sigma))
            .join()
            .unwrap();
        assert_eq!(here, there);
        assert_ne!(here, positioning_error_cm(6, index, sigma));
        assert_ne!(
            here,
            positioning_error_cm(
                5,
                GraspIndex {
                    gripper: 0,
                    ..index
                },
                sigma
            )
        );
        assert_eq!(positioning_error_cm(5, index, 0.0), [0.0, 0.0]);
    }

    #[test]
    fn a_held_particle_pulled_beyond_its_share_of_the_friction_bound_slips() {
        // Two held particles (0, 1) each with a spring to a free one (2, 3) of 10 g, stretched
        // 1 cm and 3 cm along X; stretch frequency 10 Hz: k = 0.01 (20π)² ≈ 39.5 N/m, pulls
        // 0.395 N and 1.18 N.
        let positions = [
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0],
            [2.0, 0.0, 0.0],
            [4.0, 0.0, 1.0],
        ];
        let springs = [
            ClothSpring {
                particles: [0, 2],
                rest_cm: 1.0,
            },
            ClothSpring {
                particles: [3, 1],
                rest_cm: 1.0,
            },
            // Between the held particles: no pull out of the grip.
            ClothSpring {
                particles: [0, 1],
                rest_cm: 0.1,
            },
        ];
        let masses = [0.01; 4];
        let held = [true, true, false, false];
        let k = 0.01 * (20.0 * std::f64::consts::PI).powi(2);
        let with_force = |grip_force_n: f64| {
            TwoFinger {
                grip_force_n,
                pad_friction: 0.5,
                ..gripper()
            }
            .slipping(&positions, &springs, &masses, 10.0, &held)
        };
        // Capacity 2 μ F = F, shared by 2: each holds F / 2.
        assert_eq!(with_force(2.0 * 3.0 * k * 0.01 + 0.01), Vec::<u32>::new());
        assert_eq!(with_force(2.0 * 2.0 * k * 0.01), vec![1]);
        assert_eq!(with_force(2.0 * 0.5 * k * 0.01), vec![0, 1]);
    }
}
