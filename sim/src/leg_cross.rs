//! Crossed legs (issue 14's poses): a pair of pants spread with its legs apart, then one leg
//! carried by its hem across the other, as a hand that picks up a leg's hem and lays it over the
//! other leg leaves it.
//!
//! After the spread has settled, the carried leg's two hem corners are pinched (the particles
//! within [`PINCH_RADIUS_CM`] of each corner's particle in the top view, every layer there),
//! lifted on an arc (at its middle `lift_fraction` of the hem's distance from the hip high, so
//! the leg hangs from the pinches instead of being dragged over the table and the other leg) and carried about the leg's outer hip (that side's waist corner) in the table
//! plane, until the line from the hip to the hem's middle lies `past_deg` beyond the other leg's
//! hem middle, then set down and let go; the cloth settles as after the drop. The other hand
//! holds the waist down at that hip (the particles within [`PINCH_RADIUS_CM`] of the waist
//! corner) through the carry and for [`WAIST_HOLD_SECS`] after the hem is let go, so the
//! carried leg relaxes against it instead of dragging the garment after it. The carry runs at
//! [`CARRY_SOLVER_FACTOR`] times the spread's solver iterations. About the outer
//! hip the leg's side seam keeps its length and the cloth between the legs is pushed together,
//! which cloth takes by buckling; a turn about a point inside the leg would stretch the side
//! seam at the hip by the turn times its distance, far past what cloth gives. The pinches turn with the carry, so the hem keeps its place on the leg. How
//! the hip turns, bunches and lies over the other leg is the simulation's: nothing is imposed on
//! the mesh but the two pinches' path. A crossing that goes unhealthy or leaves an edge stretched
//! past the spread's strain bound is rejected and drawn again like an unhealthy drop.
//!
//! Landmarks stay the cloth's particles, followed through the carry: the carried hem's corners
//! lie beyond the other leg, whose inner hem corner or the crotch may lie under the carried leg
//! (hidden: `LandmarkTruth::visible`).
//!
//! Cost: O(steps · P) for P particles, like the drop; steps ≈ (carry time + settle) × step rate.

use std::f64::consts::PI;

use garment::Category;
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::cloth_mesh::ClothMesh;
use crate::cloth_world::{ClothWorld, Table, Turn, Unhealthy};
use crate::fabric::FabricPhysics;
use crate::spread::{SettledCloth, SpreadParams, settle_at_rest};
use crate::template::Range;

/// A pinch takes the particles this close to its hem corner in the top view, cm: a thumb and
/// finger's reach.
pub const PINCH_RADIUS_CM: f64 = 2.0;

/// The hem's middle travels at this mean speed along its arc, cm/s.
pub const CARRY_SPEED_CM_PER_S: f64 = 20.0;

/// The carry and its settle run this many times the spread's solver iterations: the pinched
/// hem pulls the leg through some forty edges, which few iterations leave stretched.
pub const CARRY_SOLVER_FACTOR: usize = 8;

/// How long the waist stays held after the hem is let go, s.
pub const WAIST_HOLD_SECS: f64 = 0.5;

/// The shortest carry, s.
pub const MIN_CARRY_SECS: f64 = 1.0;

/// Crossed legs: how often, how far past the other leg, how high the hem is carried
/// (`[spread.leg_cross]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LegCrossParams {
    /// The share of pants with a leg carried across the other (0 to 1; 0, the default: none).
    pub share: f64,
    /// How far beyond the other leg's hem middle the carried hem's middle is laid, seen from
    /// the carried leg's hip, degrees.
    pub past_deg: Range,
    /// The carry's height at its middle, as a share of the hem's distance from the hip.
    pub lift_fraction: Range,
}

impl Default for LegCrossParams {
    fn default() -> Self {
        Self {
            share: 0.0,
            past_deg: Range::new(5.0, 25.0),
            lift_fraction: Range::new(0.5, 0.8),
        }
    }
}

impl LegCrossParams {
    /// Whether no leg is crossed (the parameters then leave the sample's stamp as it was before
    /// crossed legs existed).
    pub fn is_off(&self) -> bool {
        self.share == 0.0
    }

    /// Whether a garment of `category` has a leg carried across, and how: none for a category
    /// other than pants, or at the share's odds. Draws nothing from `rng` when the share is 0
    /// or the garment is no pair of pants.
    ///
    /// A sample draws this once, from its own seed, and keeps it through its attempts
    /// (`crate::sample::generate_sample`), so the accepted pants keep the share.
    pub fn draw(&self, category: Category, rng: &mut impl Rng) -> Option<LegCross> {
        if self.is_off() || category != Category::Pants || rng.random_range(0.0..1.0) >= self.share
        {
            return None;
        }
        Some(LegCross {
            leg: if rng.random_bool(0.5) {
                Leg::Left
            } else {
                Leg::Right
            },
            past_deg: self.past_deg.sample(rng),
            lift_fraction: self.lift_fraction.sample(rng),
        })
    }
}

/// Which leg is carried (the garment's own left, as its landmarks name it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Leg {
    Left,
    Right,
}

/// One crossing, as drawn and recorded in the annotation (`leg_cross`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LegCross {
    pub leg: Leg,
    pub past_deg: f64,
    pub lift_fraction: f64,
}

/// The pants' landmark indices a crossing uses (`garment`'s pants order: left waist, right
/// waist, right hem outer, right hem inner, crotch, left hem inner, left hem outer).
struct PantsLandmarks {
    /// The carried leg's hem corners.
    hem: [usize; 2],
    /// The other leg's hem corners.
    other_hem: [usize; 2],
    /// The carried leg's waist corner, its outer hip.
    waist: usize,
}

impl Leg {
    fn landmarks(self) -> PantsLandmarks {
        match self {
            Leg::Left => PantsLandmarks {
                hem: [6, 5],
                other_hem: [2, 3],
                waist: 0,
            },
            Leg::Right => PantsLandmarks {
                hem: [2, 3],
                other_hem: [6, 5],
                waist: 1,
            },
        }
    }
}

/// The angle of a top-view vector (X, Z) about the vertical, in the sense a [`Turn`] about +Y
/// adds to: atan2(x, z).
fn heading_rad(v: [f64; 2]) -> f64 {
    v[0].atan2(v[1])
}

/// `a` wrapped into (−π, π].
fn wrapped_rad(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * PI);
    if w > PI { w - 2.0 * PI } else { w }
}

/// The turn about the vertical through the carried leg's outer hip that lays its hem's middle
/// `past_deg` beyond the other hem's middle, for the cloth at `positions_cm`; and the hip.
fn carry_turn(mesh: &ClothMesh, positions_cm: &[[f64; 3]], cross: &LegCross) -> (f64, [f64; 2]) {
    let l = cross.leg.landmarks();
    let at = |k: usize| {
        let p = positions_cm[mesh.landmark_particles[k] as usize];
        [p[0], p[2]]
    };
    let mid = |a: [f64; 2], b: [f64; 2]| [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
    let hip = at(l.waist);
    let hem = mid(at(l.hem[0]), at(l.hem[1]));
    let other = mid(at(l.other_hem[0]), at(l.other_hem[1]));
    let towards = wrapped_rad(
        heading_rad([other[0] - hip[0], other[1] - hip[1]])
            - heading_rad([hem[0] - hip[0], hem[1] - hip[1]]),
    );
    let turn = towards + towards.signum() * cross.past_deg.to_radians();
    (turn, hip)
}

/// Carries the leg `cross` names across the other, from the settled cloth at `positions_cm`, and
/// lets the cloth settle again (module doc); `Err` when the state became unhealthy. The stats
/// count the carry's steps and the settle's.
pub fn cross_leg(
    mesh: &ClothMesh,
    fabric: &FabricPhysics,
    params: &SpreadParams,
    table: Table,
    positions_cm: &[[f64; 3]],
    cross: &LegCross,
) -> Result<SettledCloth, Unhealthy> {
    let mut world = ClothWorld::new(
        mesh,
        fabric,
        table,
        params.step_params(CARRY_SOLVER_FACTOR),
        positions_cm,
    );
    let (turn_rad, hip) = carry_turn(mesh, positions_cm, cross);
    let corners: Vec<[f64; 3]> = cross
        .leg
        .landmarks()
        .hem
        .iter()
        .map(|&k| positions_cm[mesh.landmark_particles[k] as usize])
        .collect();
    // Each particle within reach goes to its nearer corner's pinch.
    let mut pinched: Vec<Vec<usize>> = vec![Vec::new(); corners.len()];
    for (i, p) in positions_cm.iter().enumerate() {
        let (nearest, d2) = corners
            .iter()
            .map(|c| (p[0] - c[0]).powi(2) + (p[2] - c[2]).powi(2))
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |best, (k, d2)| {
                    if d2 < best.1 { (k, d2) } else { best }
                },
            );
        if d2 <= PINCH_RADIUS_CM * PINCH_RADIUS_CM {
            pinched[nearest].push(i);
        }
    }
    let bodies: Vec<_> = corners
        .iter()
        .zip(&pinched)
        .map(|(&c, particles)| {
            let body = world.insert_kinematic_body(c);
            for &i in particles {
                world.attach_particle(i, body);
            }
            body
        })
        .collect();
    // The other hand holds the waist down at the carried leg's hip while the leg turns about it.
    let waist = positions_cm[mesh.landmark_particles[cross.leg.landmarks().waist] as usize];
    let held: Vec<usize> = (0..positions_cm.len())
        .filter(|&i| {
            let p = positions_cm[i];
            (p[0] - waist[0]).powi(2) + (p[2] - waist[2]).powi(2)
                <= PINCH_RADIUS_CM * PINCH_RADIUS_CM
        })
        .collect();
    let hold = world.insert_kinematic_body(waist);
    for &i in &held {
        world.attach_particle(i, hold);
    }
    world.wake_cloth();
    let radius_cm = corners
        .iter()
        .map(|c| ((c[0] - hip[0]).powi(2) + (c[2] - hip[1]).powi(2)).sqrt())
        .fold(0.0, f64::max);
    let carry_secs = (turn_rad.abs() * radius_cm / CARRY_SPEED_CM_PER_S).max(MIN_CARRY_SECS);
    let steps = (carry_secs * params.step_rate_hz).ceil() as usize;
    for step in 1..=steps {
        let t = step as f64 / steps as f64;
        // Smooth-step: the pinches start and stop at rest.
        let s = t * t * (3.0 - 2.0 * t);
        let turn = Turn {
            axis: [0.0, 1.0, 0.0],
            angle_rad: turn_rad * s,
        };
        for (&body, c) in bodies.iter().zip(&corners) {
            let offset = turn.apply([c[0] - hip[0], 0.0, c[2] - hip[1]]);
            world.set_next_kinematic_pose(
                body,
                [
                    hip[0] + offset[0],
                    c[1] + cross.lift_fraction * radius_cm * (PI * s).sin(),
                    hip[1] + offset[2],
                ],
                turn,
            );
        }
        world.step()?;
    }
    // The hem is let go first and the leg relaxes against the held waist, then the waist.
    for i in pinched.iter().flatten() {
        world.detach_particle(*i);
    }
    for _ in 0..(WAIST_HOLD_SECS * params.step_rate_hz).ceil() as usize {
        world.step()?;
    }
    for &i in &held {
        world.detach_particle(i);
    }
    settle_at_rest(&mut world, params)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fabric::FabricPreset;
    use crate::template::pants;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn the_turn_lays_the_hem_past_the_other_leg_by_the_drawn_angle() {
        // Upright pants, legs spread 10° each: seen from the left waist corner the right hem's
        // middle lies at a heading computed from the outline; the turn is the difference of
        // the two hems' headings plus the angle past.
        let template = pants(36.0, 70.0, 22.0, 16.0, 10f64.to_radians());
        let mesh = ClothMesh::from_template(&template, 1.25).unwrap();
        let flat: Vec<[f64; 3]> = mesh.rest_cm.iter().map(|p| [p[0], 0.0, p[1]]).collect();
        let cross = LegCross {
            leg: Leg::Left,
            past_deg: 15.0,
            lift_fraction: 0.5,
        };
        let (turn, hip) = carry_turn(&mesh, &flat, &cross);
        let o = &template.outline_cm;
        let v = &template.landmark_vertices;
        assert!((hip[0] - o[v[0]][0]).abs() < 1e-9 && (hip[1] - o[v[0]][1]).abs() < 1e-9);
        let mid = |a: usize, b: usize| {
            [
                (o[v[a]][0] + o[v[b]][0]) / 2.0,
                (o[v[a]][1] + o[v[b]][1]) / 2.0,
            ]
        };
        let (left, right) = (mid(5, 6), mid(2, 3));
        let angle = |p: [f64; 2]| (p[0] - hip[0]).atan2(p[1] - hip[1]);
        let expected = angle(right) - angle(left) + 15f64.to_radians();
        assert!((turn - expected).abs() < 1e-9, "{turn} against {expected}");
        // The left leg turns towards the right one: towards +X, a positive heading change.
        assert!(turn > 0.0);
        // The right leg turns the other way.
        let (turn_right, _) = carry_turn(
            &mesh,
            &flat,
            &LegCross {
                leg: Leg::Right,
                ..cross
            },
        );
        assert!((turn_right + turn).abs() < 1e-9, "mirror-symmetric pants");
    }

    #[test]
    fn a_crossed_leg_lies_over_the_other_with_its_hem_beyond_it() {
        let template = pants(36.0, 70.0, 22.0, 16.0, 8f64.to_radians());
        let mesh = ClothMesh::from_template(&template, 1.25).unwrap();
        let fabric = FabricPreset::Denim.physics();
        // Generation redraws a crossing that ends past the spread's strain bound; this test
        // judges the pose, not the bound.
        let params = SpreadParams {
            max_strain: 1.0,
            ..SpreadParams::default()
        };
        let flat: Vec<[f64; 3]> = mesh.rest_cm.iter().map(|p| [p[0], 0.2, p[1]]).collect();
        let cross = LegCross {
            leg: Leg::Left,
            past_deg: 15.0,
            lift_fraction: 0.5,
        };
        let crossed = cross_leg(&mesh, &fabric, &params, Table::default(), &flat, &cross).unwrap();
        let at = |k: usize| crossed.positions_cm[mesh.landmark_particles[k] as usize];
        let start = |k: usize| flat[mesh.landmark_particles[k] as usize];
        // Seen from the left waist corner, the carried hem's middle lies past the right hem's
        // middle by about the drawn angle (the cloth settles a few degrees back or on).
        let heading = |p: [f64; 3], q: [f64; 3], hip: [f64; 3]| {
            let m = [(p[0] + q[0]) / 2.0, (p[2] + q[2]) / 2.0];
            (m[0] - hip[0]).atan2(m[1] - hip[2]).to_degrees()
        };
        let past = heading(at(5), at(6), at(0)) - heading(at(2), at(3), at(0));
        assert!(
            (past - cross.past_deg).abs() < 8.0,
            "{past}° past the right leg"
        );
        // The other leg stays where it lay: the carried one is laid over it, not dragged
        // across it.
        for k in [2, 3] {
            let d = ((at(k)[0] - start(k)[0]).powi(2) + (at(k)[2] - start(k)[2]).powi(2)).sqrt();
            assert!(d < 1.0, "right hem corner {k} moved {d} cm");
        }
        // Part of the carried leg lies over the right leg: some particle stands a layer high.
        let highest = crossed
            .positions_cm
            .iter()
            .map(|p| p[1])
            .fold(0.0, f64::max);
        assert!(
            highest > fabric.thickness_cm,
            "highest particle {highest} cm"
        );
    }

    #[test]
    fn only_pants_draw_a_crossing_and_none_at_share_zero() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let on = LegCrossParams {
            share: 1.0,
            ..LegCrossParams::default()
        };
        assert!(on.draw(Category::Pants, &mut rng).is_some());
        assert!(on.draw(Category::Towel, &mut rng).is_none());
        assert!(on.draw(Category::LongSleeved, &mut rng).is_none());
        let mut a = ChaCha8Rng::seed_from_u64(2);
        let b = a.clone();
        assert!(
            LegCrossParams::default()
                .draw(Category::Pants, &mut a)
                .is_none()
        );
        assert_eq!(a, b, "share 0 draws nothing");
        let drawn = on.draw(Category::Pants, &mut rng).unwrap();
        assert!(
            on.past_deg.contains(drawn.past_deg) && on.lift_fraction.contains(drawn.lift_fraction)
        );
    }
}
