//! Seed inputs: real files of each format (the scenarios, the smoke baseline, a COCO file, a
//! sample annotation, a report and a learned model from a smoke run, real photographs and renders
//! downscaled to 64 px, the shipped keypoint mappings), small hand-written external data set
//! files (COCO keypoints and CTU annotations naming the images of [`EXTERNAL_IMAGES`]) and
//! inputs made in code (the embedded default model, a drawn garment encoded as PNG of every
//! pixel type and as JPEG).
//!
//! Cost: the embedded files are static; the made seeds encode a few 128×96 images once per run.

use garment::Category;
use image::{DynamicImage, RgbImage};
use recognizer::Model;

pub const IMAGES: &[&[u8]] = &[
    include_bytes!("../seeds/images/photo-0.jpg"),
    include_bytes!("../seeds/images/photo-0.png"),
    include_bytes!("../seeds/images/photo-1.jpg"),
    include_bytes!("../seeds/images/photo-2.jpg"),
    include_bytes!("../seeds/images/render-0.jpg"),
    include_bytes!("../seeds/images/render-0.png"),
    include_bytes!("../seeds/images/render-1.jpg"),
    include_bytes!("../seeds/images/render-1.png"),
];

pub const MODELS: &[&[u8]] = &[include_bytes!("../seeds/model-smoke.json")];

pub const SCENARIOS: &[&[u8]] = &[
    include_bytes!("../../scenarios/paper.toml"),
    include_bytes!("../../scenarios/smoke.toml"),
];

pub const COCO: &[&[u8]] = &[include_bytes!("../seeds/coco.json")];

pub const ANNOTATIONS: &[&[u8]] = &[include_bytes!("../seeds/annotation.json")];

/// COCO keypoints files naming `a.png` and `b.png`: towels with a polygon and an uncompressed
/// run-length mask, a shirt with a compressed one, an unmapped keypoint and an image left out.
pub const COCO_KEYPOINTS: &[&[u8]] = &[
    include_bytes!("../seeds/external/coco-towels.json"),
    include_bytes!("../seeds/external/coco-shirt.json"),
];

/// CTU annotations naming `a.png`: the data set's polo example, its pants example in flow
/// style, a towel with both forms of node name.
pub const CTU: &[&[u8]] = &[
    include_bytes!("../seeds/external/ctu-polo.yaml"),
    include_bytes!("../seeds/external/ctu-pants.yaml"),
    include_bytes!("../seeds/external/ctu-towel.yaml"),
];

/// The shipped keypoint mappings.
pub const KEYPOINT_MAPS: &[&[u8]] = &[
    include_bytes!("../../harness/mappings/ctu.toml"),
    include_bytes!("../../harness/mappings/foldbench.toml"),
];

/// An image the external data set seeds name: its file name and size.
#[derive(Debug, Clone, Copy)]
pub struct ExternalImage {
    pub file_name: &'static str,
    pub width_px: u32,
    pub height_px: u32,
}

/// The images next to an external data set seed.
pub const EXTERNAL_IMAGES: [ExternalImage; 2] = [
    ExternalImage {
        file_name: "a.png",
        width_px: 6,
        height_px: 4,
    },
    ExternalImage {
        file_name: "b.png",
        width_px: 4,
        height_px: 4,
    },
];

/// The CTU data set's nodes of `category`, in its examples' order: the towel's corners,
/// cloA00023.yaml's pants, cloA01158.yaml's polo (necklines and collars included).
pub fn ctu_nodes(category: Category) -> &'static [&'static str] {
    match category {
        Category::Towel => &["top-left", "top-right", "bottom-right", "bottom-left"],
        Category::Pants => &[
            "left-leg-outer",
            "left-leg-inner",
            "crotch",
            "right-leg-inner",
            "rigth-leg-outer",
            "top-right",
            "top-left",
        ],
        Category::ShortSleeved | Category::LongSleeved => &[
            "bottom-left",
            "bottom-right",
            "right-armpit",
            "right-sleave-inner",
            "right-sleave-outer",
            "right-shoulder",
            "neckline-right",
            "collar-rigth",
            "collar-left",
            "neckline-left",
            "left-shoulder",
            "left-sleave-outer",
            "left-sleave-inner",
            "left-armpit",
        ],
    }
}

/// A report of the smoke scenario (two of its samples kept).
pub const REPORT: &str = include_str!("../seeds/report.json");

/// The committed smoke baseline.
pub const BASELINE: &str = include_str!("../../reports/baseline/smoke.json");

pub const REGRESS: &[&[u8]] = &[REPORT.as_bytes(), BASELINE.as_bytes()];

/// The embedded default model as its file reads.
pub fn default_model() -> Vec<Vec<u8>> {
    vec![Model::default().to_json().into_bytes()]
}

/// A 128×96 bird's-eye scene: a light towel, a rectangle turned by 20°, on a darker table, with
/// ±12 levels of fixed pseudo-random noise (a colour model needs some spread), so the
/// recognizer's every stage runs on it.
pub fn small_scene() -> RgbImage {
    let (width, height) = (128u32, 96u32);
    let (cx, cy) = (64.0f64, 48.0f64);
    let (sin, cos) = 0.35f64.sin_cos();
    RgbImage::from_fn(width, height, |x, y| {
        let dx = f64::from(x) + 0.5 - cx;
        let dy = f64::from(y) + 0.5 - cy;
        let (u, v) = (dx * cos + dy * sin, -dx * sin + dy * cos);
        let base: [u8; 3] = if u.abs() < 32.0 && v.abs() < 19.2 {
            [225, 215, 200]
        } else {
            [90, 60, 40]
        };
        let noise = ((x * 7919 + y * 104_729) % 25) as u8;
        image::Rgb(base.map(|c| (c + noise).saturating_sub(12)))
    })
}

/// The small scene as PNG in every pixel type the decoder converts from, and as JPEG.
pub fn encoded_images() -> Vec<Vec<u8>> {
    let scene = DynamicImage::ImageRgb8(small_scene());
    let mut seeds: Vec<Vec<u8>> = [
        scene.clone(),
        DynamicImage::ImageRgba8(scene.to_rgba8()),
        DynamicImage::ImageLuma8(scene.to_luma8()),
        DynamicImage::ImageLumaA8(scene.to_luma_alpha8()),
        DynamicImage::ImageRgb16(scene.to_rgb16()),
        DynamicImage::ImageRgba16(scene.to_rgba16()),
    ]
    .iter()
    .map(|image| harness::files::png_bytes(image).expect("PNG encodes"))
    .collect();
    seeds.push(harness::files::jpeg_bytes(&small_scene(), 90).expect("JPEG encodes"));
    seeds
}
