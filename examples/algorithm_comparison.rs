//! Median final hypervolume of each algorithm on the pymoo baseline problems
//! (population 80, 240 generations), to compare with `data/pymoo_nsga2_baseline.csv`.
//!
//! `cargo run --release --example algorithm_comparison -- [seeds | first..=last] [algorithm or JSON config ...]`

use mfde::optim::algorithms::AlgorithmConfig;
use mfde::optim::driver::{Driver, DriverSettings};
use mfde::optim::indicators::hypervolume;
use mfde::optim::problems::{Benchmark, SUITE};
use mfde::optim::run::{RunConfig, Runner};

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    // `31` means seeds 1..=31; `32..=62` names a range (held-out seeds for tuned defaults).
    let seeds_arg = args.next().unwrap_or_else(|| "11".to_owned());
    let seeds: Vec<u64> = match seeds_arg.split_once("..=") {
        Some((first, last)) => (first.parse()?..=last.parse()?).collect(),
        None => (1..=seeds_arg.parse()?).collect(),
    };
    let mut names: Vec<String> = args.collect();
    if names.is_empty() {
        names = AlgorithmConfig::NAMES
            .iter()
            .map(|s| s.to_string())
            .collect();
    }
    println!("algorithm,problem,hv_median,hv_min,hv_max");
    for name in &names {
        // A name, or an algorithm configuration in JSON such as `{"mfde-plus":{"cr":0.2}}`.
        let algorithm = match AlgorithmConfig::from_name(name) {
            Some(config) => config,
            None => serde_json::from_str(name).map_err(|e| {
                anyhow::anyhow!("{name} is neither an algorithm name nor a JSON configuration: {e}")
            })?,
        };
        for problem_name in SUITE {
            let problem = Benchmark::by_name(problem_name)?;
            let reference = problem.hypervolume_reference();
            let mut hvs: Vec<f64> = seeds
                .iter()
                .map(|&seed| {
                    let config = RunConfig {
                        algorithm: algorithm.clone(),
                        seed,
                        // Population 80, 240 generations, one thread.
                        ..RunConfig::default()
                    };
                    let mut driver =
                        Driver::new(Runner::new(&problem, config)?, DriverSettings::default());
                    driver.run(&mut [])?;
                    let runner = driver.runner();
                    let front: Vec<Vec<f64>> = runner
                        .first_front()
                        .iter()
                        .filter_map(|i| i.objectives().map(<[f64]>::to_vec))
                        .collect();
                    Ok(hypervolume(&front, &reference))
                })
                .collect::<anyhow::Result<_>>()?;
            hvs.sort_by(f64::total_cmp);
            let median = hvs[hvs.len() / 2];
            println!(
                "{name},{problem_name},{median:.6},{:.6},{:.6}",
                hvs[0],
                hvs[hvs.len() - 1]
            );
        }
    }
    Ok(())
}
