//! `mfde optimize`: one run of one algorithm on one benchmark problem, writing
//! `front.csv` (the final population, ranked), `history.csv` (one row per generation)
//! and `run.json` (settings, version, timings) into the output directory.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use serde::Serialize;

use super::output::{ensure_directory, write_csv_atomically, write_json_atomically};
use crate::optim::algorithms::AlgorithmConfig;
use crate::optim::fuzzy::{FuzzyState, INPUT_SETS};
use crate::optim::indicators::{hypervolume, igd};
use crate::optim::observer::GenerationSnapshot;
use crate::optim::problem::Problem;
use crate::optim::problems::Benchmark;
use crate::optim::run::{RunConfig, RunOutcome, Runner};

/// Arguments of `mfde optimize`.
#[derive(Debug, Args)]
pub struct OptimizeArgs {
    /// Benchmark problem: zdt1, zdt2, zdt3, zdt4, zdt6, dtlz1, dtlz2, dtlz2-5.
    #[arg(long)]
    pub problem: String,
    /// Algorithm: mfde (faithful), mfde-plus (improved), nsga2, gde3.
    #[arg(long, default_value = "mfde")]
    pub algorithm: String,
    /// Population size.
    #[arg(long, default_value_t = 80)]
    pub population: usize,
    /// Generations after the initial population.
    #[arg(long, default_value_t = 240)]
    pub generations: usize,
    /// Seed of the run's random number generator.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Evaluation threads (results do not depend on it).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Output directory (created if missing).
    #[arg(long)]
    pub out: PathBuf,
}

/// The default configuration of a named algorithm, or an error listing the valid names.
pub fn algorithm_by_name(name: &str) -> anyhow::Result<AlgorithmConfig> {
    AlgorithmConfig::from_name(name).with_context(|| {
        format!(
            "unknown algorithm `{name}`; valid algorithms are: {}",
            AlgorithmConfig::NAMES.join(", ")
        )
    })
}

/// A run's settings for one benchmark, with the baseline's HV reference point.
pub fn run_config(
    benchmark: &Benchmark,
    algorithm: AlgorithmConfig,
    population: usize,
    generations: usize,
    seed: u64,
    threads: usize,
) -> RunConfig {
    RunConfig {
        algorithm,
        population_size: population,
        generations,
        seed,
        hv_reference: Some(benchmark.hypervolume_reference()),
        threads,
    }
}

/// Hypervolume (at the baseline's reference point) and IGD (against the sampled true
/// front) of the final non-dominated set.
pub fn final_quality(runner: &Runner<'_>, benchmark: &Benchmark) -> (f64, f64) {
    let front: Vec<Vec<f64>> = runner
        .first_front()
        .into_iter()
        .filter_map(|i| i.objectives().map(<[f64]>::to_vec))
        .collect();
    (
        hypervolume(&front, &benchmark.hypervolume_reference()),
        igd(&front, &benchmark.pareto_front()),
    )
}

#[derive(Serialize)]
struct RunRecord<'a> {
    mfde_version: &'static str,
    problem: &'a str,
    n_variables: usize,
    n_objectives: usize,
    config: &'a RunConfig,
    outcome: &'static str,
    generations_completed: usize,
    evaluations: usize,
    final_hypervolume: f64,
    final_igd: f64,
    wall_seconds: f64,
    seconds_per_generation: f64,
}

/// Runs `mfde optimize`.
pub fn run(args: OptimizeArgs) -> anyhow::Result<()> {
    let benchmark = Benchmark::by_name(&args.problem)?;
    let algorithm = algorithm_by_name(&args.algorithm)?;
    let config = run_config(
        &benchmark,
        algorithm,
        args.population,
        args.generations,
        args.seed,
        args.threads,
    );
    ensure_directory(&args.out)?;
    let started = Instant::now();
    let mut runner = Runner::new(&benchmark, config.clone())?;
    let mut history = Vec::with_capacity(args.generations + 1);
    let outcome = runner.run(&mut |s: &GenerationSnapshot| {
        history.push(history_row(s));
        ControlFlow::Continue(())
    });
    let wall_seconds = started.elapsed().as_secs_f64();
    let (final_hypervolume, final_igd) = final_quality(&runner, &benchmark);
    let snapshot = runner.snapshot();

    write_front(&args.out.join("front.csv"), &benchmark, &runner)?;
    write_csv_atomically(&args.out.join("history.csv"), &history_header(), history)?;
    let record = RunRecord {
        mfde_version: env!("CARGO_PKG_VERSION"),
        problem: benchmark.name(),
        n_variables: benchmark.bounds().len(),
        n_objectives: benchmark.n_objectives(),
        config: &config,
        outcome: match outcome {
            RunOutcome::Finished => "finished",
            RunOutcome::Stopped { .. } => "stopped",
        },
        generations_completed: runner.generation(),
        evaluations: snapshot.evaluations,
        final_hypervolume,
        final_igd,
        wall_seconds,
        seconds_per_generation: wall_seconds / runner.generation().max(1) as f64,
    };
    write_json_atomically(&args.out.join("run.json"), &record)?;
    println!(
        "{} on {}: {} generations, HV {final_hypervolume:.6}, IGD {final_igd:.6}, {wall_seconds:.2} s; results in {}",
        config.algorithm.name(),
        benchmark.name(),
        runner.generation(),
        args.out.display()
    );
    Ok(())
}

/// The final population, first front first: variables, objectives, rank, crowding.
fn write_front(path: &Path, problem: &dyn Problem, runner: &Runner<'_>) -> anyhow::Result<()> {
    let mut header = problem.variable_names();
    header.extend(problem.objective_names());
    header.extend(["rank".to_owned(), "crowding".to_owned()]);
    let m = problem.n_objectives();
    let rows = runner.population().iter().map(|individual| {
        let mut row: Vec<String> = individual.x.iter().map(f64::to_string).collect();
        match individual.objectives() {
            Some(f) => row.extend(f.iter().map(f64::to_string)),
            None => row.extend(std::iter::repeat_n(String::new(), m)),
        }
        row.push(individual.rank.to_string());
        row.push(individual.crowding.to_string());
        row
    });
    write_csv_atomically(path, &header, rows)
}

fn history_header() -> Vec<String> {
    let mut header: Vec<String> = ["generation", "evaluations", "F", "diversity"]
        .map(String::from)
        .to_vec();
    let set_name = |name: &str| name.to_ascii_lowercase().replace(' ', "_");
    for input in ["gen", "div"] {
        header.extend(
            INPUT_SETS
                .iter()
                .map(|s| format!("mu_{input}_{}", set_name(s.name))),
        );
    }
    for g in &INPUT_SETS {
        for d in &INPUT_SETS {
            header.push(format!(
                "rule_gen_{}_div_{}",
                set_name(g.name),
                set_name(d.name)
            ));
        }
    }
    header.extend(["hv", "elapsed_s"].map(String::from));
    header
}

/// One `history.csv` row; cells the algorithm does not define (e.g. `F` of NSGA-II) are
/// empty.
fn history_row(s: &GenerationSnapshot) -> Vec<String> {
    let cell = |v: Option<f64>| v.map_or_else(String::new, |v| v.to_string());
    let mut row = vec![
        s.generation.to_string(),
        s.evaluations.to_string(),
        cell(s.control.mutation_factor),
        cell(s.control.diversity),
    ];
    let fuzzy = s.control.fuzzy.as_ref();
    let memberships =
        |pick: fn(&FuzzyState) -> [f64; 3]| (0..3).map(move |k| cell(fuzzy.map(|f| pick(f)[k])));
    row.extend(memberships(|f| f.generation_memberships));
    row.extend(memberships(|f| f.diversity_memberships));
    for g in 0..3 {
        row.extend((0..3).map(|d| cell(fuzzy.map(|f| f.firing_strengths[g][d]))));
    }
    row.push(cell(s.hypervolume));
    row.push(s.elapsed.as_secs_f64().to_string());
    row
}
