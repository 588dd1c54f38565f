//! The optimizer's inner pieces, each alone: one fuzzy inference of the mutation factor,
//! the non-dominated sort of a merged parent + child population (N = 160) on five
//! objectives, and the exact hypervolume of an 80-point five-objective front (the
//! `hv` column of a `paper-5obj` run's history, once per generation).
//! `cargo bench --bench inner`.
//!
//! One evaluation of Vehicle5Dof, as a direct Rust call and through the C ABI, is
//! timed by `mfde bench` (and `cargo run --release -p vehicle5dof --example
//! eval_bench`): the library has no dependency on the model crate.

use criterion::{Criterion, criterion_group, criterion_main};
use mfde::optim::fuzzy::infer;
use mfde::optim::indicators::hypervolume;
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

fn front_hypervolume(c: &mut Criterion) {
    // Points on the simplex are mutually non-dominated, like a run's first front.
    let mut rng = ChaCha8Rng::from_seed([9; 32]);
    let front: Vec<Vec<f64>> = (0..80)
        .map(|_| {
            let p: Vec<f64> = (0..5).map(|_| rng.random::<f64>()).collect();
            let sum: f64 = p.iter().sum();
            p.iter().map(|v| v / sum).collect()
        })
        .collect();
    let reference = [1.1; 5];
    c.bench_function("indicators/hypervolume/N80/M5", |b| {
        b.iter(|| hypervolume(black_box(&front), black_box(&reference)))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(30)
        .warm_up_time(std::time::Duration::from_millis(500))
        .measurement_time(std::time::Duration::from_secs(2));
    targets = fuzzy_inference, non_dominated_sort, front_hypervolume
}
criterion_main!(benches);
