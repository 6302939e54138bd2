//! `foldbench recognize IMAGE [--roi ...]`: one image in, one JSON object out (the recognizer itself, with
//! the harness's file reading and overlay).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow};
use garment::Category;
use recognizer::region_of_interest::RegionOfInterest;
use recognizer::segmentation::learn_table_background;
use recognizer::{
    CategoryChoice, CategoryScore, Flag, Landmark, Model, Recognition, Recognizer, StageTimings,
};
use serde::Serialize;

use harness::files::{self, ImageLimits};
use harness::overlay::{self, RecognitionOverlay};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The bird's-eye image (PNG or JPEG).
    image: PathBuf,
    /// A model file written by `foldbench train`; the embedded default otherwise.
    #[arg(long)]
    model: Option<PathBuf>,
    /// `auto` learns the table from the image's border strip; a path learns it from an image of
    /// the empty table. Default: the model's background, or `auto` if it has none.
    #[arg(long)]
    background: Option<String>,
    /// towel, pants, short-sleeved, long-sleeved, or auto.
    #[arg(long, default_value = "auto")]
    category: String,
    /// Write the Fig. 2 overlay (trimap, contour, polygon, landmarks) to this PNG.
    #[arg(long)]
    overlay: Option<PathBuf>,
    /// Write the garment mask (255 on the garment) to this PNG.
    #[arg(long)]
    mask: Option<PathBuf>,
    /// Segment only inside this region of interest, in pixels: a rectangle `x0,y0,x1,y1` or a
    /// polygon `x,y;x,y;...` (the table in a photo of a room); the `auto` background learns
    /// from the strip just inside its edges. Landmarks stay in the whole image's coordinates.
    #[arg(long, allow_hyphen_values = true)]
    roi: Option<String>,
    /// Refuse images (and the table image) of more megapixels, before decoding them.
    #[arg(long, default_value_t = ImageLimits::DEFAULT_MAX_PIXELS / 1_000_000)]
    max_megapixels: u64,
}

/// The printed result.
#[derive(Debug, Serialize)]
pub struct Output<'a> {
    pub category: Category,
    pub landmarks: &'a [Landmark],
    pub energy: f64,
    pub scores: &'a [CategoryScore],
    pub flags: &'a [Flag],
    pub timings_ms: StageTimings,
}

impl<'a> From<&'a Recognition> for Output<'a> {
    fn from(r: &'a Recognition) -> Self {
        Self {
            category: r.category,
            landmarks: &r.landmarks,
            energy: r.energy,
            scores: &r.scores,
            flags: &r.flags,
            timings_ms: r.timings_ms,
        }
    }
}

/// Parses `--category`.
fn parse_choice(text: &str) -> Result<CategoryChoice> {
    if text.eq_ignore_ascii_case("auto") {
        return Ok(CategoryChoice::Auto);
    }
    Ok(CategoryChoice::Known(text.parse::<Category>()?))
}

/// Reads and validates a model file.
fn load_model(path: &Path) -> Result<Model> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading model {}", path.display()))?;
    Model::from_json(&text).with_context(|| format!("model {}", path.display()))
}

pub fn run(args: &Args) -> Result<()> {
    let choice = parse_choice(&args.category)?;
    let limits = ImageLimits {
        max_pixels: args.max_megapixels.saturating_mul(1_000_000),
    };
    let mut model = match &args.model {
        Some(path) => load_model(path)?,
        None => Model::default(),
    };
    match args.background.as_deref() {
        None => {}
        Some(a) if a.eq_ignore_ascii_case("auto") => model.background = None,
        Some(path) => {
            let table = files::read_rgb_within(Path::new(path), limits)?;
            let background = learn_table_background(&table, &model.segmentation)
                .with_context(|| format!("learning the table from {path}"))?;
            model.background = Some(background);
        }
    }
    let image = files::read_rgb_within(&args.image, limits)?;
    let roi = args
        .roi
        .as_deref()
        .map(|text| {
            RegionOfInterest::parse(text, image.width() as usize, image.height() as usize)
                .map_err(|e| anyhow!("--roi {text:?}: {e}"))
        })
        .transpose()?;
    let recognizer = Recognizer::new(model)?;
    let recognition = recognizer
        .recognize_in(&image, roi.as_ref(), choice)
        .with_context(|| format!("recognising {}", args.image.display()))?;
    if let Some(path) = &args.overlay {
        files::write_png(
            path,
            &overlay::draw(&image, &RecognitionOverlay::of(&recognition)),
        )?;
    }
    if let Some(path) = &args.mask {
        let m = &recognition.mask;
        let gray = image::GrayImage::from_fn(m.width as u32, m.height as u32, |x, y| {
            image::Luma([if m.mask[y as usize * m.width + x as usize] {
                255
            } else {
                0
            }])
        });
        files::write_atomic(path, &files::gray_png_bytes(&gray)?)?;
    }
    let text = serde_json::to_string(&Output::from(&recognition))?;
    #[allow(clippy::print_stdout)]
    {
        println!("{text}");
    }
    Ok(())
}
