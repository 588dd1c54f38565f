//! The optimizer's inner pieces, each alone: one fuzzy inference of the mutation factor,
//! and the non-dominated sort of a merged parent + child population (N = 160) on five
//! objectives. `cargo bench --bench inner`.
//!
//! One evaluation of Vehicle5Dof, as a direct Rust call and through the C ABI, is
//! timed by `mfde bench` (and `cargo run --release -p vehicle5dof --example
//! eval_bench`): the library has no dependency on the model crate.

use criterion::{Criterion, criterion_group, criterion_main};
use mfde::optim::fuzzy::infer;
use mfde::optim::survival::non_dominated_fronts;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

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
    targets = fuzzy_inference, non_dominated_sort
}
criterion_main!(benches);
