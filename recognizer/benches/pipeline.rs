//! Per-stage timings of the recognizer on a 1280×1024 long-sleeved shirt drawn by the simulator
//! (the reference input), single thread, and the whole pipeline on real photographs
//! scaled to the same size beside it. `cargo bench -p recognizer`.
//!
//! Beside the clean shirt, the group `adversarial_1280x1024` segments inputs built to grow the
//! segmentation's work (see the work bounds of `recognizer::segmentation`): uniform noise, the
//! garment filling the frame, the shirt on a table of two very different colours, and on a
//! table of strong per-pixel texture. The issue asks each to stay within 2× of the clean
//! shirt's time, which the same run measures beside them. Two more cost the table search
//! (`recognizer::table_region`) against the first cut alone: the shirt's table seen whole in a
//! room, where the search finds it, and a towel, where it looks and finds nothing.
//!
//! The photographs are three of `../shared/real-photos/` (jeans on a wood floor, a tee on a
//! sheet, a sweater on tiles), read from beside the checkout; the group is left out, with a
//! message, where that folder is absent.

use criterion::{Criterion, criterion_group, criterion_main};
use garment::Category;
use image::{Rgb, RgbImage};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use recognizer::model::SegmentationParams;
use recognizer::model_matching::match_model;
use recognizer::moore_tracing::trace_outer_contour;
use recognizer::polygon_approximation::{Point, approximate_closed_curve};
use recognizer::polygonal_model::{inner_angles, satisfies_condition, vertex_classes};
use recognizer::segmentation::segment_garment;
use recognizer::{CategoryChoice, Model, Recognizer};
use sim::flat_scene::FlatScene;
use sim::template::ShapeRanges;

fn stages(c: &mut Criterion) {
    let category = Category::LongSleeved;
    let image = FlatScene::sample(category, 3, &ShapeRanges::default())
        .render()
        .image;
    let model = Model::default();
    let params = model.segmentation;
    let mask = segment_garment(&image, None, &params).expect("segments");
    let contour: Vec<Point> = trace_outer_contour(&mask.mask, mask.width, mask.height)
        .expect("a garment")
        .iter()
        .map(|p| [f64::from(p[0]) + 0.5, f64::from(p[1]) + 0.5])
        .collect();
    let n = model.garment(category).polygon_vertices;
    let polygon: Vec<Point> = approximate_closed_curve(&contour, &[n]).expect("long enough")[0]
        .indices
        .iter()
        .map(|&i| contour[i])
        .collect();
    let distributions = &model.garment(category).angles;
    let vertices: Vec<_> = vertex_classes(category)
        .iter()
        .map(|&k| distributions[k])
        .collect();
    let angles = inner_angles(&polygon);
    let recognizer = Recognizer::new(model.clone()).expect("valid");

    let mut group = c.benchmark_group("long_sleeved_1280x1024");
    group.sample_size(30);
    group.bench_function("segmentation", |b| {
        b.iter(|| segment_garment(&image, None, &params))
    });
    group.bench_function("contour", |b| {
        b.iter(|| trace_outer_contour(&mask.mask, mask.width, mask.height))
    });
    group.bench_function("simplification", |b| {
        b.iter(|| approximate_closed_curve(&contour, &[n]))
    });
    group.bench_function("matching", |b| {
        b.iter(|| {
            match_model(&angles, &vertices, |points| {
                let landmarks: Vec<Point> = points.iter().map(|&i| polygon[i]).collect();
                satisfies_condition(category, &landmarks)
            })
        })
    });
    group.bench_function("recognize_known_category", |b| {
        b.iter(|| recognizer.recognize(&image, CategoryChoice::Known(category)))
    });
    group.bench_function("recognize_auto", |b| {
        b.iter(|| recognizer.recognize(&image, CategoryChoice::Auto))
    });
    group.finish();
}

/// The adversarial inputs, each 1280×1024, named, built from the clean shirt render.
fn adversarial_images() -> Vec<(&'static str, RgbImage)> {
    let shirt = FlatScene::sample(Category::LongSleeved, 3, &ShapeRanges::default()).render();
    let (width, height) = shirt.image.dimensions();
    let on_table = |x: u32, y: u32| shirt.mask.get_pixel(x, y)[0] == 0;
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let noise = RgbImage::from_fn(width, height, |_, _| Rgb(rng.random()));
    // The middle of the shirt (sleeves, body) scaled up to cover the whole view.
    let fills_frame = image::imageops::resize(
        &image::imageops::crop_imm(
            &shirt.image,
            width * 5 / 16,
            height * 5 / 16,
            3 * width / 8,
            3 * height / 8,
        )
        .to_image(),
        width,
        height,
        image::imageops::FilterType::Triangle,
    );
    // The right half of the table turned blue, its texture kept.
    let two_colours = RgbImage::from_fn(width, height, |x, y| {
        let p = *shirt.image.get_pixel(x, y);
        if on_table(x, y) && x >= width / 2 {
            Rgb([p[2] / 3, p[1] / 2 + 40, 255 - p[0] / 3])
        } else {
            p
        }
    });
    // Every table pixel brightened or darkened by up to 90 levels at random.
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let textured = RgbImage::from_fn(width, height, |x, y| {
        let p = *shirt.image.get_pixel(x, y);
        if on_table(x, y) {
            let v: i16 = rng.random_range(-90..90);
            Rgb(p.0.map(|c| (i16::from(c) + v).clamp(0, 255) as u8))
        } else {
            p
        }
    });
    // The shirt's table seen whole in a room: the render at 3/4 size, framed by a dark floor.
    let smaller = image::imageops::resize(
        &shirt.image,
        width * 3 / 4,
        height * 3 / 4,
        image::imageops::FilterType::Triangle,
    );
    let (mx, my) = (width / 8, height / 8);
    let table_in_a_room = RgbImage::from_fn(width, height, |x, y| {
        let (ix, iy) = (x.wrapping_sub(mx), y.wrapping_sub(my));
        if ix < smaller.width() && iy < smaller.height() {
            *smaller.get_pixel(ix, iy)
        } else {
            Rgb([40 + ((x * 7 + y * 13) % 9) as u8, 52, 70])
        }
    });
    // The shirt under a lamp: light rising 0.7 to 1.0 across the view and a spot (+0.4, σ a
    // tenth of the width) beside the shirt's right side, clipped as a camera clips.
    let under_a_lamp = RgbImage::from_fn(width, height, |x, y| {
        let (u, v) = (
            f64::from(x) / f64::from(width),
            f64::from(y) / f64::from(height),
        );
        let spot = ((u - 0.72).powi(2) + (v - 0.55).powi(2)) / (2.0 * 0.1 * 0.1);
        let light = 0.7 + 0.3 * u + 0.4 * (-spot).exp();
        let p = *shirt.image.get_pixel(x, y);
        Rgb(p.0.map(|c| (f64::from(c) * light).min(255.0) as u8))
    });
    // A towel: convex and large, so the table search looks inside it and finds nothing.
    let towel = FlatScene::sample(Category::Towel, 3, &ShapeRanges::default()).render();
    vec![
        ("clean_shirt", shirt.image),
        ("table_in_a_room", table_in_a_room),
        ("towel", towel.image),
        ("uniform_noise", noise),
        ("garment_fills_frame", fills_frame),
        ("two_colour_table", two_colours),
        ("under_a_lamp", under_a_lamp),
        ("textured_table", textured),
    ]
}

fn adversarial(c: &mut Criterion) {
    let params = Model::default().segmentation;
    let mut group = c.benchmark_group("adversarial_1280x1024");
    group.sample_size(20);
    let first_cut_only = SegmentationParams {
        find_table_region: false,
        ..params
    };
    let strip_only = SegmentationParams {
        recut_under_uneven_light: false,
        ..params
    };
    for (name, image) in adversarial_images() {
        group.bench_function(format!("{name}/segmentation"), |b| {
            b.iter(|| segment_garment(&image, None, &params))
        });
        if matches!(name, "under_a_lamp" | "clean_shirt") {
            group.bench_function(format!("{name}/segmentation_without_recut"), |b| {
                b.iter(|| segment_garment(&image, None, &strip_only))
            });
        }
        if matches!(name, "table_in_a_room" | "towel") {
            group.bench_function(format!("{name}/segmentation_without_table_search"), |b| {
                b.iter(|| segment_garment(&image, None, &first_cut_only))
            });
        }
    }
    group.finish();
}

/// The photographs of the real-photo group, by file-name prefix.
const REAL_PHOTOS: [(&str, &str); 3] = [
    ("6cd51968", "jeans_on_wood"),
    ("7462a8de", "tee_on_sheet"),
    ("a1207d92", "sweater_on_tiles"),
];

fn real_photos(c: &mut Criterion) {
    let folder = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/real-photos");
    let Ok(entries) = std::fs::read_dir(&folder) else {
        eprintln!("{} is absent: no real-photo benches", folder.display());
        return;
    };
    let files: Vec<std::path::PathBuf> = entries.flatten().map(|e| e.path()).collect();
    let recognizer = Recognizer::new(Model::default()).expect("valid");
    let params = recognizer.model().segmentation;
    let mut group = c.benchmark_group("real_photo_1280x1024");
    group.sample_size(20);
    for (prefix, name) in REAL_PHOTOS {
        let Some(path) = files.iter().find(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with(prefix))
        }) else {
            eprintln!("{prefix}* is absent from {}", folder.display());
            continue;
        };
        let photo = image::open(path).expect("a photo").to_rgb8();
        let image =
            image::imageops::resize(&photo, 1280, 1024, image::imageops::FilterType::Triangle);
        group.bench_function(format!("{name}/segmentation"), |b| {
            b.iter(|| segment_garment(&image, None, &params))
        });
        group.bench_function(format!("{name}/recognize_auto"), |b| {
            b.iter(|| recognizer.recognize(&image, CategoryChoice::Auto))
        });
    }
    group.finish();
}

criterion_group!(benches, stages, adversarial, real_photos);
criterion_main!(benches);
