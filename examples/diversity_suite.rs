//! Issue 17, goal 5 on the suite: what the fuzzy controller's diversity input does on
//! the seven problems of the pymoo baseline. One CSV row per run (problem, algorithm,
//! input, seed): the generations whose input is at 1 (saturated; generation 1 included,
//! where `init` is 1 by definition), the run's minimum, median and maximum input, its
//! `F` range and its final HV at the baseline's reference point.
//! `docs/benchmarks/diversity_suite.py` turns the rows into the table of
//! `docs/benchmarks/optimizer.md` (saturation counts, medians, Mann-Whitney U against
//! `init`).
//!
//! `cargo run --release --example diversity_suite -- FIRST..=LAST ALGORITHM[,ALGORITHM...] INPUT[,INPUT...] [THREADS] > OUT.csv`
//!
//! ALGORITHM is one with a fuzzy controller (`mfde`, `mfde-plus`, `mfde-hv`), INPUT a
//! `diversity` measure (`init`, `diag`, `box`); everything else is the algorithm's
//! default. Population 80, 240 generations after the initial population (19,280
//! evaluations), each run on one thread; THREADS runs at a time (default 1). The rows are
//! in a fixed order and do not depend on THREADS.

use std::ops::ControlFlow;

use mfde::optim::algorithms::AlgorithmConfig;
use mfde::optim::driver::{Driver, DriverSettings};
use mfde::optim::indicators::hypervolume;
use mfde::optim::observer::RunView;
use mfde::optim::parallel::indexed_map;
use mfde::optim::problems::{Benchmark, SUITE};
use mfde::optim::run::{RunConfig, Runner};
use mfde::optim::statistics::quantile;

/// What one run's controller saw, and where it ended.
struct Outcome {
    generations: usize,
    at_one: usize,
    input: [f64; 3],
    f_range: [f64; 2],
    hv: f64,
}

fn one_run(problem: &Benchmark, algorithm: &AlgorithmConfig, seed: u64) -> anyhow::Result<Outcome> {
    let config = RunConfig {
        algorithm: algorithm.clone(),
        seed,
        // Population 80, 240 generations, one thread.
        ..RunConfig::default()
    };
    let (mut inputs, mut fs) = (Vec::new(), Vec::new());
    let mut watch = |view: &RunView<'_>| {
        // Generation 0 is the initial sample: no controller was asked for it.
        let control = &view.snapshot.control;
        if let (Some(d), Some(f)) = (control.diversity, control.mutation_factor) {
            inputs.push(d);
            fs.push(f);
        }
        ControlFlow::Continue(())
    };
    let mut driver = Driver::new(Runner::new(problem, config)?, DriverSettings::default());
    driver.run(&mut [&mut watch])?;
    anyhow::ensure!(
        inputs.len() == 240,
        "{} reported a diversity input in {} of 240 generations: not a fuzzy-controlled algorithm",
        algorithm.name(),
        inputs.len()
    );
    let front: Vec<Vec<f64>> = driver
        .runner()
        .first_front()
        .iter()
        .filter_map(|i| i.objectives().map(<[f64]>::to_vec))
        .collect();
    let at_one = inputs.iter().filter(|&&d| d >= 1.0).count();
    inputs.sort_by(f64::total_cmp);
    fs.sort_by(f64::total_cmp);
    Ok(Outcome {
        generations: inputs.len(),
        at_one,
        input: [inputs[0], quantile(&inputs, 0.5), inputs[inputs.len() - 1]],
        f_range: [fs[0], fs[fs.len() - 1]],
        hv: hypervolume(&front, &problem.hypervolume_reference()),
    })
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: diversity_suite FIRST..=LAST ALGORITHM[,...] INPUT[,...] [THREADS]";
    anyhow::ensure!((3..=4).contains(&args.len()), "{usage}");
    let (first, last) = args[0]
        .split_once("..=")
        .ok_or_else(|| anyhow::anyhow!("seeds as FIRST..=LAST, not {}; {usage}", args[0]))?;
    let seeds: Vec<u64> = (first.parse()?..=last.parse()?).collect();
    let threads: usize = args.get(3).map_or(Ok(1), |t| t.parse())?;
    anyhow::ensure!(threads > 0, "THREADS must be at least 1");
    let mut jobs = Vec::new();
    for problem in SUITE {
        for algorithm in args[1].split(',') {
            for input in args[2].split(',') {
                // The algorithm's defaults with only `diversity` set, as the vehicle runs.
                let json = format!(r#"{{"{algorithm}":{{"diversity":"{input}"}}}}"#);
                let config: AlgorithmConfig = serde_json::from_str(&json)
                    .map_err(|e| anyhow::anyhow!("{algorithm} with diversity {input}: {e}"))?;
                for &seed in &seeds {
                    jobs.push((problem, algorithm, input, config.clone(), seed));
                }
            }
        }
    }
    let problems: Vec<Benchmark> = SUITE
        .iter()
        .map(|p| Benchmark::by_name(p))
        .collect::<Result<_, _>>()?;
    let mut workers = vec![(); threads];
    let outcomes = indexed_map(
        &mut workers,
        &jobs,
        |(), _, (problem, _, _, config, seed)| {
            let k = SUITE
                .iter()
                .position(|p| p == problem)
                .expect("a suite problem");
            one_run(&problems[k], config, *seed)
        },
    );
    println!(
        "problem,algorithm,diversity,seed,generations,at_one,input_min,input_median,input_max,f_min,f_max,hv"
    );
    for ((problem, algorithm, input, _, seed), outcome) in jobs.iter().zip(outcomes) {
        let o = outcome?;
        println!(
            "{problem},{algorithm},{input},{seed},{},{},{},{},{},{},{},{}",
            o.generations,
            o.at_one,
            o.input[0],
            o.input[1],
            o.input[2],
            o.f_range[0],
            o.f_range[1],
            o.hv
        );
    }
    Ok(())
}
