//! Per-stage timings of the recognizer on a 1280×1024 long-sleeved shirt drawn by the simulator
//! (the reference input), single thread. `cargo bench -p recognizer`.

use criterion::{Criterion, criterion_group, criterion_main};
use garment::Category;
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

criterion_group!(benches, stages);
criterion_main!(benches);
