//! Fabric presets: how heavy, stretchy, stiff and grippy a garment's cloth is.
//!
//! Stiffness is given the way rapier's soft bodies take it (Stria et al. do not simulate, so the
//! numbers are ours): a natural frequency in Hz and a damping ratio per constraint family,
//! independent of mass and time step. Areal densities are typical of the fabrics (terry towels
//! 400–600 g/m², denim 300–450, shirt cotton 110–160, jersey 140–200).

use garment::Category;
use serde::{Deserialize, Serialize};

/// A named fabric.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FabricPreset {
    /// Towel terry: heavy, thick, stiffer to bend.
    Terry,
    /// Woven shirt cotton: light, thin.
    Cotton,
    /// Pants denim: heavy and stiff.
    Denim,
    /// Knitted jersey (T-shirts): light and stretchy.
    Jersey,
}

/// The physical parameters of a fabric.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FabricPhysics {
    pub areal_density_g_per_m2: f64,
    /// Natural frequency of the structural and shear edges (stretch), Hz.
    pub stretch_hz: f64,
    /// Natural frequency of the bending edges, Hz.
    pub bend_hz: f64,
    /// Damping ratio of both families.
    pub damping_ratio: f64,
    /// Coulomb friction coefficient against the table and itself.
    pub friction: f64,
    /// Velocity damping of the particles (air drag), per second.
    pub air_damping_per_s: f64,
    /// Cloth thickness: twice the particles' contact radius, cm.
    pub thickness_cm: f64,
}

impl FabricPreset {
    pub const ALL: [FabricPreset; 4] = [
        FabricPreset::Terry,
        FabricPreset::Cotton,
        FabricPreset::Denim,
        FabricPreset::Jersey,
    ];

    pub fn physics(self) -> FabricPhysics {
        match self {
            FabricPreset::Terry => FabricPhysics {
                areal_density_g_per_m2: 450.0,
                stretch_hz: 120.0,
                bend_hz: 8.0,
                damping_ratio: 1.0,
                friction: 0.8,
                air_damping_per_s: 1.0,
                thickness_cm: 0.5,
            },
            FabricPreset::Cotton => FabricPhysics {
                areal_density_g_per_m2: 140.0,
                stretch_hz: 120.0,
                bend_hz: 3.0,
                damping_ratio: 1.0,
                friction: 0.6,
                air_damping_per_s: 1.5,
                thickness_cm: 0.3,
            },
            FabricPreset::Denim => FabricPhysics {
                areal_density_g_per_m2: 380.0,
                stretch_hz: 120.0,
                bend_hz: 6.0,
                damping_ratio: 1.0,
                friction: 0.7,
                air_damping_per_s: 1.0,
                thickness_cm: 0.4,
            },
            FabricPreset::Jersey => FabricPhysics {
                areal_density_g_per_m2: 160.0,
                stretch_hz: 60.0,
                bend_hz: 2.0,
                damping_ratio: 1.0,
                friction: 0.6,
                air_damping_per_s: 1.5,
                thickness_cm: 0.3,
            },
        }
    }

    /// The fabrics a garment of `category` is usually made of.
    pub fn typical_for(category: Category) -> &'static [FabricPreset] {
        match category {
            Category::Towel => &[FabricPreset::Terry],
            Category::Pants => &[FabricPreset::Denim, FabricPreset::Cotton],
            Category::ShortSleeved => &[FabricPreset::Jersey, FabricPreset::Cotton],
            Category::LongSleeved => &[FabricPreset::Cotton, FabricPreset::Jersey],
        }
    }
}
