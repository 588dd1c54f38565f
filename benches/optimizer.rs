//! The optimizer's own cost per generation (selection, variation, survival, bookkeeping),
//! with cheap analytic problems so that evaluation time is negligible (a few µs of the
//! total): ZDT1 (2 objectives, 30 variables) and DTLZ2 (5 objectives, 14 variables), N=80.
//! `Runner::step` builds no observer snapshot, so no hypervolume is included;
//! `snapshot_hypervolume` measures the snapshot observers get every generation, with and
//! without the first front's hypervolume (DTLZ2 in 5-D, N=80, the reference derived from
//! the initial population as an FMU run without `hv_reference` does).
//!
//! `cargo bench --bench optimizer`

use criterion::{Criterion, criterion_group, criterion_main};
use mfde::optim::algorithms::AlgorithmConfig;
use mfde::optim::problems::Benchmark;
use mfde::optim::run::{RunConfig, Runner};

fn generation_time(c: &mut Criterion) {
    for problem_name in ["zdt1", "dtlz2-5"] {
        let problem = Benchmark::by_name(problem_name).expect("registered problem");
        for algorithm in ["mfde", "mfde-plus", "mfde-hv", "nsga2", "gde3"] {
            let config = RunConfig {
                algorithm: AlgorithmConfig::from_name(algorithm).expect("known algorithm"),
                population_size: 80,
                // Far from the end, so the fuzzy controller sees a realistic generation input.
                generations: 1_000_000,
                seed: 1,
                hv_reference: None,
                derive_hv_reference: false,
                threads: 1,
            };
            let mut runner = Runner::new(&problem, config).expect("valid configuration");
            for _ in 0..50 {
                runner.step();
            }
            c.bench_function(&format!("{algorithm}/{problem_name}/N80/generation"), |b| {
                b.iter(|| runner.step())
            });
        }
    }
}

fn snapshot_hypervolume(c: &mut Criterion) {
    let problem = Benchmark::by_name("dtlz2-5").expect("registered problem");
    for derive_hv_reference in [false, true] {
        let config = RunConfig {
            algorithm: AlgorithmConfig::from_name("mfde").expect("known algorithm"),
            population_size: 80,
            generations: 1_000_000,
            seed: 1,
            hv_reference: None,
            derive_hv_reference,
            threads: 1,
        };
        let mut runner = Runner::new(&problem, config).expect("valid configuration");
        for _ in 0..50 {
            runner.step();
        }
        let front = runner.first_front().len();
        let name = if derive_hv_reference {
            format!("snapshot/dtlz2-5/N80/with-hypervolume/front{front}")
        } else {
            format!("snapshot/dtlz2-5/N80/without-hypervolume/front{front}")
        };
        c.bench_function(&name, |b| b.iter(|| runner.snapshot()));
    }
}

criterion_group!(benches, generation_time, snapshot_hypervolume);
criterion_main!(benches);
