//! Test fixtures shared by the folding tests.

use crate::cloth_mesh::ClothMesh;
use crate::fabric::FabricPreset;
use crate::template::{Placement, towel};

/// A terry towel of `width_cm` × `length_cm` with particles `spacing_cm` apart lying flat,
/// turned and moved a little: its mesh, particles and landmarks.
pub(super) fn flat_towel(
    width_cm: f64,
    length_cm: f64,
    spacing_cm: f64,
) -> (ClothMesh, Vec<[f64; 3]>, Vec<[f64; 2]>) {
    let template = towel(width_cm, length_cm);
    let mesh = ClothMesh::from_template(&template, spacing_cm).unwrap();
    let placement = Placement {
        rotation_rad: 0.4,
        offset_cm: [3.0, -5.0],
    };
    let thickness = FabricPreset::Terry.physics().thickness_cm;
    let positions = mesh.flat_positions_cm(&placement, thickness / 2.0);
    let landmarks = template
        .landmarks_cm()
        .into_iter()
        .map(|p| placement.apply(p))
        .collect();
    (mesh, positions, landmarks)
}
