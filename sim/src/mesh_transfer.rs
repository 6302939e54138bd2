//! Carrying a cloth state from one mesh of a garment to another mesh of the same garment: each
//! particle of the target mesh takes the position of its rest point in the source cloth, by
//! barycentric interpolation in the source triangle that holds that point in the rest (flat)
//! state. The settled spread of a 1.25 cm data-set mesh becomes the start of a fold on a coarser
//! mesh this way (`crate::sample::Sample::with_particle_spacing`).
//!
//! Both meshes sample the same outline (every template vertex is a particle of each,
//! `crate::cloth_mesh`), so every rest point of the target lies in or on a source triangle; a
//! point on an outline edge, a rounding hair outside, takes the triangle it lies least outside.
//! Target particles at template vertices (the landmarks) land exactly on the source particles
//! there.
//!
//! Cost: O(P · T) for P target particles and T source triangles (a brute-force point location:
//! well under the cost of one simulation step at the data-set meshes' sizes).

use crate::cloth_mesh::ClothMesh;

/// The positions (cm) of the particles of `to` when its cloth lies as `from`'s does at
/// `from_positions_cm` (one per particle of `from`).
///
/// # Panics
/// When `from_positions_cm` does not hold one position per particle of `from`, or `from` has no
/// triangles.
pub fn transfer_positions_cm(
    from: &ClothMesh,
    from_positions_cm: &[[f64; 3]],
    to: &ClothMesh,
) -> Vec<[f64; 3]> {
    assert_eq!(from_positions_cm.len(), from.particle_count());
    assert!(!from.triangles.is_empty(), "the source mesh has triangles");
    to.rest_cm
        .iter()
        .map(|&p| {
            let (triangle, weights) = from
                .triangles
                .iter()
                .map(|t| (t, barycentric(t.map(|i| from.rest_cm[i as usize]), p)))
                .max_by(|(_, a), (_, b)| min3(*a).total_cmp(&min3(*b)))
                .expect("at least one triangle");
            // Clamped to the triangle, so a point a hair outside takes its nearest edge point.
            let clamped = weights.map(|w| w.max(0.0));
            let total: f64 = clamped.iter().sum();
            std::array::from_fn(|c| {
                (0..3)
                    .map(|k| clamped[k] / total * from_positions_cm[triangle[k] as usize][c])
                    .sum()
            })
        })
        .collect()
}

fn min3(w: [f64; 3]) -> f64 {
    w[0].min(w[1]).min(w[2])
}

/// The barycentric weights of `p` in the triangle `t` (all ≥ 0 inside it).
fn barycentric(t: [[f64; 2]; 3], p: [f64; 2]) -> [f64; 3] {
    let [a, b, c] = t;
    let det = (b[1] - c[1]) * (a[0] - c[0]) + (c[0] - b[0]) * (a[1] - c[1]);
    let wa = ((b[1] - c[1]) * (p[0] - c[0]) + (c[0] - b[0]) * (p[1] - c[1])) / det;
    let wb = ((c[1] - a[1]) * (p[0] - c[0]) + (a[0] - c[0]) * (p[1] - c[1])) / det;
    [wa, wb, 1.0 - wa - wb]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::template::{GarmentTemplate, ShapeRanges};
    use garment::Category;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Two sampled templates of each category.
    fn templates() -> Vec<GarmentTemplate> {
        let ranges = ShapeRanges::default();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        Category::ALL
            .into_iter()
            .flat_map(|c| std::iter::repeat_n(c, 2))
            .map(|c| GarmentTemplate::sample(c, &ranges, &mut rng))
            .collect()
    }

    /// An affine map of the rest state, lifted off the table: interpolation reproduces any
    /// affine function exactly, so every target particle must land on the map of its rest point.
    fn affine(p: [f64; 2]) -> [f64; 3] {
        [
            0.9 * p[0] - 0.3 * p[1] + 4.0,
            0.05 * p[0] + 0.02 * p[1] + 1.0,
            0.2 * p[0] + 1.1 * p[1] - 7.0,
        ]
    }

    #[test]
    fn an_affine_state_is_carried_exactly() {
        for template in templates() {
            let fine = ClothMesh::from_template(&template, 1.25).unwrap();
            let coarse = ClothMesh::from_template(&template, 2.0).unwrap();
            let fine_positions: Vec<[f64; 3]> = fine.rest_cm.iter().map(|&p| affine(p)).collect();
            let moved = transfer_positions_cm(&fine, &fine_positions, &coarse);
            assert_eq!(moved.len(), coarse.particle_count());
            for (p, q) in coarse.rest_cm.iter().zip(&moved) {
                let want = affine(*p);
                for c in 0..3 {
                    assert!(
                        (q[c] - want[c]).abs() < 1e-9,
                        "{p:?}: {q:?} against {want:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn landmarks_land_on_the_source_landmarks() {
        // A state no interpolation reproduces between particles: each particle at its own
        // random height; a landmark is a particle of both meshes, so its position is copied.
        for template in templates() {
            let fine = ClothMesh::from_template(&template, 1.25).unwrap();
            let coarse = ClothMesh::from_template(&template, 2.5).unwrap();
            let fine_positions: Vec<[f64; 3]> = fine
                .rest_cm
                .iter()
                .enumerate()
                .map(|(i, p)| [p[0], ((i * 7919) % 13) as f64, p[1]])
                .collect();
            let moved = transfer_positions_cm(&fine, &fine_positions, &coarse);
            let pairs = fine
                .landmark_particles
                .iter()
                .zip(&coarse.landmark_particles);
            for (f, c) in pairs {
                let want = fine_positions[*f as usize];
                let got = moved[*c as usize];
                for k in 0..3 {
                    assert!((got[k] - want[k]).abs() < 1e-9, "{got:?} against {want:?}");
                }
            }
        }
    }

    #[test]
    fn the_same_mesh_is_carried_to_itself() {
        let mesh = ClothMesh::from_template(&templates()[0], 2.0).unwrap();
        let positions: Vec<[f64; 3]> = mesh
            .rest_cm
            .iter()
            .enumerate()
            .map(|(i, p)| [p[0] + (i % 3) as f64, (i % 5) as f64, p[1] - (i % 2) as f64])
            .collect();
        let moved = transfer_positions_cm(&mesh, &positions, &mesh);
        for (a, b) in positions.iter().zip(&moved) {
            for k in 0..3 {
                assert!((a[k] - b[k]).abs() < 1e-9, "{a:?} against {b:?}");
            }
        }
    }
}
