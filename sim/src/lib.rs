//! The simulator: garments spread on a textured table, seen by a bird's-eye camera, with exact
//! ground truth. See `ARCHITECTURE.md` for the world frame and the pixel convention.

pub mod arm;
pub mod camera;
pub mod camera_effects;
pub mod cloth_mesh;
pub mod cloth_world;
pub mod drape;
pub mod fabric;
pub mod fabric_detail;
pub mod flat_scene;
pub mod fnv;
pub mod fold_over;
pub mod fold_plan;
pub mod fold_score;
pub mod folding;
pub mod g_fold;
pub mod gaussian_blur;
pub mod geometry;
pub mod gripper;
pub mod leg_cross;
pub mod mesh_transfer;
pub mod photo;
pub mod render;
pub mod sample;
pub mod scenario;
pub mod shadow_map;
pub mod spread;
pub mod surfaces;
pub mod table_texture;
pub mod template;
