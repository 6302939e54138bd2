//! One complete fold sequence of a towel (both folds, from its true landmarks) at the default
//! folding settings (60 Hz, 8 solver iterations, self-contacts, grippers at 45 cm/s, settling
//! for at most 1 s, the cloth on the default folding mesh), against the same on the data set's
//! 1.25 cm mesh, in one run. The towel is the first data-set sample of a towel (spread and
//! settled on the 1.25 cm mesh); the setup prints its particles and simulated seconds.

use criterion::{Criterion, criterion_group, criterion_main};
use garment::{Category, PerCategory};
use sim::fold_plan::plan_folds;
use sim::folding::{FoldingParams, NoObserver, OpenLoop, execute};
use sim::sample::{LandmarkTruth, SampleParams, generate_sample};

fn bench(c: &mut Criterion) {
    let params = SampleParams::default();
    let sample = generate_sample(Category::Towel, 1, &params).expect("a towel sample");
    let truth: Vec<[f64; 2]> = sample
        .annotation
        .landmarks
        .iter()
        .map(LandmarkTruth::top_view_cm)
        .collect();
    let fabric = sample.annotation.fabric.physics();
    let mut group = c.benchmark_group("fold");
    group.sample_size(10);
    let data_set_mesh = FoldingParams {
        particle_spacing_cm: PerCategory::all(params.particle_spacing_cm),
        ..FoldingParams::default()
    };
    for (name, robot) in [
        ("default", FoldingParams::default()),
        ("data_set_mesh", data_set_mesh),
    ] {
        let plan = plan_folds(Category::Towel, &truth, robot.grasp_inset_cm).expect("a plan");
        let cloth = sample
            .clone()
            .with_particle_spacing(robot.particle_spacing_cm.get(Category::Towel))
            .expect("the towel meshes");
        let run = || {
            execute(
                &cloth.mesh,
                &fabric,
                params.table,
                &cloth.positions_cm,
                &plan,
                &robot,
                sample.annotation.seed,
                &mut NoObserver,
                &mut OpenLoop,
            )
        };
        let once = run();
        assert_eq!(once.failure, None, "the benchmark towel folds");
        eprintln!(
            "towel: {} particles, {} folds, {:.1} s simulated in {} steps ({name})",
            cloth.mesh.particle_count(),
            once.folds.len(),
            once.sim_secs,
            once.steps
        );
        group.bench_function(format!("towel_sequence/{name}"), |b| b.iter(run));
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
