pub mod background_model;
pub mod color_gmm;
pub mod color_image;
pub mod connected_components;
pub mod max_flow;
pub mod model_matching;
pub mod moore_tracing;
pub mod polygon_approximation;
pub mod polygonal_model;
pub mod grabcut;
#[cfg(test)]
mod test_scene;
