//! Time per generation of MFDE-HV's hypervolume-contribution survival on fronts of the
//! size of the `paper-5obj` preset (80 parents + 80 children, 5 objectives).
//!
//! `cargo run --release --example hv_survival_timing -- [repeats] [seeds]`
//!
//! Two cases: (1) 160 points drawn uniformly on the positive unit sphere in 5-D (all
//! mutually non-dominated, so 80 removals from one front of 160: the worst case), and
//! (2) whole MFDE-HV runs on the 5-objective DTLZ2 (`dtlz2-5`, population 80), whose
//! evaluations cost next to nothing, so the time per generation is the survival's;
//! MFDE-plus (NSGA-II survival) on the same runs for comparison, with the final HV
//! (all digits, so that two builds can be checked for identical runs).
//! `repeats` sphere draws (default 20), seeds 1..=`seeds` of the runs (default 3; 0
//! times the sphere case alone).

use std::time::Instant;

use mfde::optim::algorithms::{AlgorithmConfig, MfdeHvConfig};
use mfde::optim::driver::{Driver, DriverSettings};
use mfde::optim::indicators::hypervolume;
use mfde::optim::population::Individual;
use mfde::optim::problems::Benchmark;
use mfde::optim::rng::seeded;
use mfde::optim::run::{RunConfig, Runner};
use mfde::optim::survival::hv_survival;
use rand::Rng;

fn main() -> anyhow::Result<()> {
    let repeats: usize = std::env::args().nth(1).map_or(Ok(20), |s| s.parse())?;
    let seeds: u64 = std::env::args().nth(2).map_or(Ok(3), |s| s.parse())?;
    let mut rng = seeded(1);
    let mut times = Vec::new();
    // The survivors' objectives of every draw, summed: equal sums, same survivors.
    let mut checksum = 0.0;
    for _ in 0..repeats {
        let population: Vec<Individual> = (0..160)
            .map(|_| {
                let raw: Vec<f64> = (0..5).map(|_| rng.random::<f64>() + 1e-9).collect();
                let norm = raw.iter().map(|v| v * v).sum::<f64>().sqrt();
                Individual::new(vec![0.0], Ok(raw.iter().map(|v| v / norm).collect()))
            })
            .collect();
        let started = Instant::now();
        let kept = hv_survival(population, 80, MfdeHvConfig::default().reference_offset);
        times.push(started.elapsed().as_secs_f64());
        assert_eq!(kept.len(), 80);
        checksum += kept
            .iter()
            .filter_map(|i| i.objectives())
            .flatten()
            .sum::<f64>();
    }
    times.sort_by(f64::total_cmp);
    println!(
        "sphere, 160 -> 80 points, 5 objectives: median {:.1} ms, max {:.1} ms over {repeats} \
         (survivors' checksum {checksum})",
        1e3 * times[times.len() / 2],
        1e3 * times[times.len() - 1]
    );

    let problem = Benchmark::by_name("dtlz2-5")?;
    let reference = problem.hypervolume_reference();
    let generations = 100;
    for name in ["mfde-hv", "mfde-plus"] {
        for seed in 1..=seeds {
            let config = RunConfig {
                algorithm: AlgorithmConfig::from_name(name).expect("registered"),
                population_size: 80,
                generations,
                seed,
                hv_reference: None,
                derive_hv_reference: false,
                threads: 1,
            };
            let mut driver = Driver::new(Runner::new(&problem, config)?, DriverSettings::default());
            let started = Instant::now();
            driver.run(&mut [])?;
            let runner = driver.runner();
            let per_generation = started.elapsed().as_secs_f64() / generations as f64;
            let front: Vec<Vec<f64>> = runner
                .first_front()
                .iter()
                .filter_map(|i| i.objectives().map(<[f64]>::to_vec))
                .collect();
            println!(
                "dtlz2-5, {name}, seed {seed}: {:.1} ms per generation over {generations} \
                 generations, final HV {}",
                1e3 * per_generation,
                hypervolume(&front, &reference)
            );
        }
    }
    Ok(())
}
