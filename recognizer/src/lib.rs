pub mod background_model;
pub mod boundary_refinement;
pub mod category_ranking;
pub mod color_gmm;
pub mod color_image;
pub mod connected_components;
pub mod corner_refinement;
pub mod garment_proportions;
pub mod grabcut;
pub mod max_flow;
pub mod model;
pub mod model_matching;
pub mod moore_tracing;
pub mod morphology;
pub mod polygon_approximation;
pub mod polygonal_model;
pub mod recognition;
pub mod region_of_interest;
pub mod segmentation;
pub mod table_region;
#[cfg(test)]
mod test_scene;
pub mod training;
pub mod trimmed_border;

pub use garment::Category;
pub use model::{MODEL_VERSION, Model, ModelError};
pub use recognition::{
    CategoryChoice, CategoryScore, Flag, Landmark, Recognition, RecognizeError, Recognizer,
    Segmented, StageTimings,
};
