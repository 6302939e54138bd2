pub mod background_model;
pub mod color_gmm;
pub mod color_image;
pub mod max_flow;
