//! One data-set sample at the default settings (1.25 cm particle spacing, 1280×1024): the spread
//! simulation, the render, and both together, per category; and the whole sample of the
//! photographed `scenarios/paper.toml` (its `[photo]` effects, JPEG, necklines), and of the same
//! with a part of every garment folded over (`[spread.fold_over] share = 1`). The setup prints
//! each garment's particle count and simulated steps per second of the spread.

use criterion::{Criterion, criterion_group, criterion_main};
use garment::Category;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sim::cloth_mesh::ClothMesh;
use sim::fold_over::FlatLayout;
use sim::photo::Photo;
use sim::render::{ClothSurface, FabricPattern, Light, SensorParams, Stage};
use sim::sample::{SampleParams, generate_sample};
use sim::scenario::Scenario;
use sim::spread::{Perturbation, spread};
use sim::table_texture::{Surface, TableTexture};
use sim::template::{GarmentTemplate, Placement};

fn bench(c: &mut Criterion) {
    let params = SampleParams::default();
    let photographed = Scenario::from_toml(include_str!("../../scenarios/paper.toml"))
        .expect("the paper scenario parses")
        .sample;
    let mut folded_over = photographed.clone();
    folded_over.spread.fold_over.share = 1.0;
    let mut group = c.benchmark_group("sample");
    group.sample_size(10);
    for category in Category::ALL {
        // The first seed whose spread is healthy (generation retries the same way).
        let (mesh, fabric, released, settled, secs) = (0u64..)
            .find_map(|seed| {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                let template = GarmentTemplate::sample(category, &params.shapes, &mut rng);
                let mesh = ClothMesh::from_template(&template, params.particle_spacing_cm).ok()?;
                let placement = Placement {
                    rotation_rad: 0.4,
                    offset_cm: [0.0, 0.0],
                };
                let released = Perturbation::sample(&params.spread, &mut rng)
                    .released_positions_cm(&FlatLayout::flat(&mesh), &placement);
                let fabric = sim::fabric::FabricPreset::typical_for(category)[0].physics();
                let start = std::time::Instant::now();
                let settled =
                    spread(&mesh, &fabric, &params.spread, params.table, &released, &[]).ok()?;
                Some((
                    mesh,
                    fabric,
                    released,
                    settled,
                    start.elapsed().as_secs_f64(),
                ))
            })
            .expect("a healthy seed");
        eprintln!(
            "{category}: {} particles, {} steps, {:.0} steps/s",
            mesh.particle_count(),
            settled.stats.steps,
            settled.stats.steps as f64 / secs
        );
        group.bench_function(format!("spread/{category}"), |b| {
            b.iter(|| spread(&mesh, &fabric, &params.spread, params.table, &released, &[]).unwrap())
        });
        let stage = Stage {
            camera: sim::camera::Camera::overhead(1280, 1024, 0.09, 150.0, [0.0, 0.0], 0.0, 0.0),
            table: TableTexture::new(Surface::LightWood, 3, 0.1),
            light: Light::default(),
            sensor: SensorParams::default(),
            photo: Photo::default(),
        };
        let fabric_look = FabricPattern::Solid {
            colour: [0.12, 0.25, 0.65],
        };
        group.bench_function(format!("render/{category}"), |b| {
            b.iter(|| {
                stage.render(
                    Some(ClothSurface {
                        positions_cm: &settled.positions_cm,
                        triangles: &mesh.triangles,
                        rest_cm: &mesh.rest_cm,
                        fabric: &fabric_look,
                    }),
                    1,
                )
            })
        });
        group.bench_function(format!("whole/{category}"), |b| {
            b.iter(|| generate_sample(category, 9, &params).unwrap())
        });
        group.bench_function(format!("photographed/{category}"), |b| {
            b.iter(|| generate_sample(category, 9, &photographed).unwrap())
        });
        group.bench_function(format!("folded_over/{category}"), |b| {
            b.iter(|| generate_sample(category, 9, &folded_over).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
