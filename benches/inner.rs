//! The inner pieces of an optimisation on Vehicle5Dof, each alone: one 5 s evaluation
//! of the model as a direct Rust call and through the C ABI (mfde's importer), one
//! fuzzy inference of the mutation factor, and the non-dominated sort of a merged
//! parent + child population (N = 160) on five objectives.
//!
//! `cargo xtask fmu && cargo bench --bench inner` (the C ABI case needs the FMU; it is
//! skipped with a note when `target/fmu/Vehicle5Dof.fmu` is absent).

use criterion::{Criterion, criterion_group, criterion_main};
use mfde::bench::evaluation::{AbiEvaluator, DirectEvaluator, design};
use mfde::fmi::Fmu;
use mfde::optim::fuzzy::infer;
use mfde::optim::survival::non_dominated_fronts;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::path::Path;

fn evaluation(c: &mut Criterion) {
    let mut direct = DirectEvaluator::default();
    let mut index = 0;
    c.bench_function("vehicle5dof/evaluation/direct", |b| {
        b.iter(|| {
            index += 1;
            direct.evaluate(&design(index)).expect("a valid design")
        })
    });
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fmu/Vehicle5Dof.fmu");
    let Ok(fmu) = Fmu::open(&path) else {
        eprintln!(
            "{} not found: run `cargo xtask fmu` for the C ABI case",
            path.display()
        );
        return;
    };
    let mut abi = AbiEvaluator::new(&fmu).expect("the FMU has the benchmark's variables");
    c.bench_function("vehicle5dof/evaluation/c_abi", |b| {
        b.iter(|| {
            index += 1;
            abi.evaluate(&design(index)).expect("a valid design")
        })
    });
}

fn fuzzy_inference(c: &mut Criterion) {
    c.bench_function("fuzzy/infer", |b| {
        b.iter(|| infer(black_box(0.37), black_box(0.62)))
    });
}

fn non_dominated_sort(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::from_seed([7; 32]);
    let points: Vec<Vec<f64>> = (0..160)
        .map(|_| (0..5).map(|_| rng.random::<f64>()).collect())
        .collect();
    let views: Vec<&[f64]> = points.iter().map(Vec::as_slice).collect();
    c.bench_function("survival/non_dominated_fronts/N160/M5", |b| {
        b.iter(|| non_dominated_fronts(black_box(&views)))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(30)
        .warm_up_time(std::time::Duration::from_millis(500))
        .measurement_time(std::time::Duration::from_secs(2));
    targets = evaluation, fuzzy_inference, non_dominated_sort
}
criterion_main!(benches);
