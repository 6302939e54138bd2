//! One complete fold sequence of a towel (both folds, from its true landmarks) at the default
//! folding settings (60 Hz, 8 solver iterations, self-contacts, grippers at 45 cm/s, settling
//! for at most 1 s), against the slower motion it replaced (30 cm/s, at most 1.5 s), in one run.
//! The towel is the first data-set sample of a towel (1.25 cm particle spacing, spread and
//! settled); the setup prints its particles and simulated seconds.

use criterion::{Criterion, criterion_group, criterion_main};
use garment::Category;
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
    let slower = FoldingParams {
        gripper_speed_cm_per_s: 30.0,
        max_settle_secs: 1.5,
        ..FoldingParams::default()
    };
    for (name, robot) in [("default", FoldingParams::default()), ("slower", slower)] {
        let plan = plan_folds(Category::Towel, &truth, robot.grasp_inset_cm).expect("a plan");
        let run = || {
            execute(
                &sample.mesh,
                &fabric,
                params.table,
                &sample.positions_cm,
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
            "towel: {} particles, {} folds, {:.1} s simulated in {} steps ({name} motion)",
            sample.mesh.particle_count(),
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
