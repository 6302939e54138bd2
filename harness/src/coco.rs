//! The COCO keypoints format of a generated split (`DIR/{split}/coco.json`): one image and one
//! annotation per sample, categories with their keypoint names and the model polygon as the
//! skeleton (1-based keypoint indices, each vertex joined to the next clockwise).
//!
//! Keypoint visibility follows COCO: 2 labelled and visible, 1 labelled but hidden.

use garment::Category;
use serde::{Deserialize, Serialize};
use sim::sample::Annotation;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Coco {
    pub info: Info,
    pub images: Vec<Image>,
    pub annotations: Vec<CocoAnnotation>,
    pub categories: Vec<CocoCategory>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Info {
    pub description: String,
    pub version: String,
    /// The scenario's name and seed.
    pub scenario: String,
    pub seed: u64,
    pub split: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Image {
    pub id: u64,
    pub file_name: String,
    pub width: u32,
    pub height: u32,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rle {
    pub counts: Vec<u32>,
    /// [height, width], as COCO writes it.
    pub size: [u32; 2],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CocoAnnotation {
    pub id: u64,
    pub image_id: u64,
    pub category_id: u64,
    /// x, y, v per keypoint.
    pub keypoints: Vec<f64>,
    pub num_keypoints: usize,
    /// x, y, width, height.
    pub bbox: [f64; 4],
    pub area: f64,
    pub segmentation: Rle,
    pub iscrowd: u8,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CocoCategory {
    pub id: u64,
    pub name: String,
    pub supercategory: String,
    pub keypoints: Vec<String>,
    pub skeleton: Vec<[usize; 2]>,
}

/// The COCO id of a category (1-based, in [`Category::ALL`] order).
pub fn category_id(category: Category) -> u64 {
    Category::ALL
        .iter()
        .position(|&c| c == category)
        .expect("a listed category") as u64
        + 1
}

pub fn categories() -> Vec<CocoCategory> {
    Category::ALL
        .into_iter()
        .map(|c| {
            let n = c.landmark_count();
            CocoCategory {
                id: category_id(c),
                name: c.to_string(),
                supercategory: "garment".to_string(),
                keypoints: c.landmark_names().iter().map(|s| s.to_string()).collect(),
                skeleton: (0..n).map(|i| [i + 1, (i + 1) % n + 1]).collect(),
            }
        })
        .collect()
}

/// The image and annotation of sample `index` (COCO id `index + 1`).
pub fn entry(index: usize, annotation: &Annotation) -> (Image, CocoAnnotation) {
    let id = index as u64 + 1;
    let (w, h) = (annotation.camera.width_px, annotation.camera.height_px);
    let image = Image {
        id,
        file_name: format!("images/{}", sample_file(index, "png")),
        width: w,
        height: h,
    };
    let keypoints = annotation
        .landmarks
        .iter()
        .flat_map(|l| [l.x, l.y, if l.visible { 2.0 } else { 1.0 }])
        .collect();
    let b = annotation.bbox_px;
    let coco = CocoAnnotation {
        id,
        image_id: id,
        category_id: category_id(annotation.category),
        keypoints,
        num_keypoints: annotation.landmarks.len(),
        bbox: b.map(f64::from),
        area: annotation.area_px as f64,
        segmentation: Rle {
            counts: annotation.mask_rle.clone(),
            size: [h, w],
        },
        iscrowd: 0,
    };
    (image, coco)
}

/// The file name of sample `index`: five digits, then the extension.
pub fn sample_file(index: usize, extension: &str) -> String {
    format!("{index:05}.{extension}")
}

/// Joins shard files of one split: images and annotations sorted by id; a duplicate id or
/// differing info is an error.
pub fn merge(parts: Vec<Coco>) -> Result<Coco, String> {
    let mut parts = parts.into_iter();
    let mut merged = parts.next().ok_or("no COCO files to merge")?;
    for part in parts {
        if part.info != merged.info {
            return Err(format!(
                "the shards come from different runs: {:?} and {:?}",
                merged.info, part.info
            ));
        }
        merged.images.extend(part.images);
        merged.annotations.extend(part.annotations);
    }
    merged.images.sort_by_key(|i| i.id);
    merged.annotations.sort_by_key(|a| a.id);
    if let Some(w) = merged.images.windows(2).find(|w| w[0].id == w[1].id) {
        return Err(format!("image id {} appears in two shards", w[0].id));
    }
    Ok(merged)
}
