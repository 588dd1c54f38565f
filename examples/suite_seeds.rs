//! Per-seed results in the format of `mfde bench-suite`'s `suite.csv`, for any seed
//! range: `mfde bench-suite` runs seeds 1..=N only, and the held-out check of
//! `docs/benchmarks/optimizer.md` needs seeds 32-62.
//!
//! `cargo run --release --example suite_seeds -- FIRST..=LAST ALGORITHM[,ALGORITHM...] > OUT.csv`
//!
//! Population 80, 240 generations after the initial population (19,280 evaluations), one
//! thread, the seven problems of the pymoo baseline; HV at the baseline's reference
//! points, IGD against the sampled true fronts, as `bench-suite`.

use std::time::Instant;

use mfde::optim::algorithms::AlgorithmConfig;
use mfde::optim::driver::{Driver, DriverSettings};
use mfde::optim::indicators::{hypervolume, igd};
use mfde::optim::problems::{Benchmark, SUITE};
use mfde::optim::run::{RunConfig, Runner};

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let range = args.next().unwrap_or_else(|| "32..=62".to_owned());
    let (first, last) = range
        .split_once("..=")
        .ok_or_else(|| anyhow::anyhow!("seeds as FIRST..=LAST, not {range}"))?;
    let seeds = first.parse::<u64>()?..=last.parse::<u64>()?;
    let names = args.next().unwrap_or_else(|| "mfde-hv".to_owned());
    println!("problem,algorithm,seed,population,generations,hv,igd,wall_s");
    for problem_name in SUITE {
        let problem = Benchmark::by_name(problem_name)?;
        for name in names.split(',') {
            let algorithm = AlgorithmConfig::from_name(name)
                .ok_or_else(|| anyhow::anyhow!("unknown algorithm {name}"))?;
            for seed in seeds.clone() {
                let config = RunConfig {
                    algorithm: algorithm.clone(),
                    seed,
                    // Population 80, 240 generations, one thread.
                    ..RunConfig::default()
                };
                let (population, generations) = (config.population_size, config.generations);
                let started = Instant::now();
                let mut driver =
                    Driver::new(Runner::new(&problem, config)?, DriverSettings::default());
                driver.run(&mut [])?;
                let runner = driver.runner();
                let wall = started.elapsed().as_secs_f64();
                let front: Vec<Vec<f64>> = runner
                    .first_front()
                    .iter()
                    .filter_map(|i| i.objectives().map(<[f64]>::to_vec))
                    .collect();
                let hv = hypervolume(&front, &problem.hypervolume_reference());
                let igd = igd(&front, &problem.pareto_front());
                println!(
                    "{problem_name},{name},{seed},{population},{generations},{hv},{igd},{wall:.4}"
                );
            }
        }
    }
    Ok(())
}
