//! `mfde bench-suite`: every algorithm on every benchmark problem for seeds `1..=N`,
//! HV and IGD of each final non-dominated set, and a Markdown table of medians and
//! interquartile ranges beside pymoo 0.6.2's medians (`data/pymoo_nsga2_baseline.csv`,
//! embedded at build time; `--baseline` reads another copy). The constrained problems
//! (`--problems bnh,srn,tnk,osy`) count only the feasible members of the final front
//! (none feasible: HV 0); their pymoo runs are per seed in
//! `data/pymoo_constrained_baseline.csv`, compared by `docs/benchmarks/compare_with_pymoo.py`.
//!
//! Runs are spread over `--threads` worker threads, one run per thread at a time, each
//! run single-threaded; each run depends only on its seed, so the tables do not depend
//! on the thread count (the wall times do).

use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use serde::Deserialize;

use crate::session::{algorithm_by_name, benchmark_run_config as run_config, final_quality};
use mfde::experiment::output::{claim_output_directory, write_atomically};
use mfde::experiment::table::{Num, write_table};
use mfde::optim::algorithms::AlgorithmConfig;
use mfde::optim::driver::{Driver, DriverSettings};
use mfde::optim::parallel::indexed_map;
use mfde::optim::problem::Problem;
use mfde::optim::problems::{Benchmark, SUITE};
use mfde::optim::run::Runner;
use mfde::optim::statistics::quantile;

/// pymoo 0.6.2 medians over 31 seeds, kept in `data/pymoo_nsga2_baseline.csv`.
const EMBEDDED_BASELINE: &str = include_str!("../../data/pymoo_nsga2_baseline.csv");

/// Arguments of `mfde bench-suite`.
#[derive(Debug, Args)]
pub struct BenchSuiteArgs {
    /// Number of seeds; runs use seeds 1..=N.
    #[arg(long, default_value_t = 31)]
    pub seeds: u64,
    /// Output directory for suite.csv and suite.md (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Generations per run.
    #[arg(long, default_value_t = 240)]
    pub generations: usize,
    /// Population size.
    #[arg(long, default_value_t = 80)]
    pub population: usize,
    /// Runs in parallel, 0 (one per core) to 1024 [default: one per core].
    #[arg(long, value_parser = crate::session::parse_threads)]
    pub threads: Option<usize>,
    /// Problems, comma-separated (default: the seven of the pymoo baseline; the
    /// constrained bnh, srn, tnk and osy on request).
    #[arg(long, value_delimiter = ',')]
    pub problems: Vec<String>,
    /// Algorithms, comma-separated (default: all).
    #[arg(long, value_delimiter = ',')]
    pub algorithms: Vec<String>,
    /// Baseline CSV to compare with, instead of the embedded pymoo 0.6.2 table.
    #[arg(long)]
    pub baseline: Option<PathBuf>,
}

/// One finished run.
#[derive(Clone, Debug)]
struct SuiteRun {
    problem: String,
    algorithm: String,
    seed: u64,
    hypervolume: f64,
    igd: f64,
    wall_seconds: f64,
}

/// One row of the baseline CSV.
#[derive(Clone, Debug, Deserialize)]
struct BaselineRow {
    algorithm: String,
    problem: String,
    hv_reference_point: String,
    hv_median: f64,
    igd_median: f64,
    wall_median_s: f64,
}

/// Runs `mfde bench-suite`.
pub fn run(args: BenchSuiteArgs) -> anyhow::Result<()> {
    let problems = if args.problems.is_empty() {
        SUITE.map(String::from).to_vec()
    } else {
        args.problems.clone()
    };
    let algorithms = if args.algorithms.is_empty() {
        AlgorithmConfig::NAMES.map(String::from).to_vec()
    } else {
        args.algorithms.clone()
    };
    let benchmarks = problems
        .iter()
        .map(|p| Benchmark::by_name(p))
        .collect::<Result<Vec<_>, _>>()?;
    for a in &algorithms {
        algorithm_by_name(a)?;
    }
    if args.seeds == 0 {
        anyhow::bail!("--seeds 0 runs nothing; give at least 1");
    }
    let baseline = load_baseline(args.baseline.as_ref())?;
    check_reference_points(&baseline, &benchmarks)?;
    let _claim = claim_output_directory(&args.out)?;

    let jobs: Vec<(usize, &str, u64)> = (0..benchmarks.len())
        .flat_map(|p| algorithms.iter().map(move |a| (p, a.as_str())))
        .flat_map(|(p, a)| (1..=args.seeds).map(move |seed| (p, a, seed)))
        .collect();
    let threads = mfde::experiment::pool::resolve_threads(args.threads.unwrap_or(0));
    let started = Instant::now();
    let runs = run_jobs(&jobs, &benchmarks, &args, threads)?;
    eprintln!(
        "{} runs in {:.1} s on {threads} threads",
        runs.len(),
        started.elapsed().as_secs_f64()
    );

    write_suite_csv(&args, &runs)?;
    let table = markdown(&args, &problems, &algorithms, &runs, &baseline);
    write_atomically(&args.out.join("suite.md"), |out| {
        out.write_all(table.as_bytes())
    })?;
    println!("{table}");
    Ok(())
}

/// Runs every job on a pool of `threads` workers; results come back in job order.
fn run_jobs(
    jobs: &[(usize, &str, u64)],
    benchmarks: &[Benchmark],
    args: &BenchSuiteArgs,
    threads: usize,
) -> anyhow::Result<Vec<SuiteRun>> {
    // About twenty progress lines, whatever the number of runs.
    let progress_step = jobs.len().div_ceil(20).max(1);
    let done = AtomicUsize::new(0);
    let mut workers = vec![(); threads.clamp(1, jobs.len().max(1))];
    indexed_map(&mut workers, jobs, |(), _, &(p, algorithm, seed)| {
        let outcome = one_run(&benchmarks[p], algorithm, seed, args);
        let done = done.fetch_add(1, Ordering::Relaxed) + 1;
        if done.is_multiple_of(progress_step) || done == jobs.len() {
            eprintln!("{done}/{} runs", jobs.len());
        }
        outcome
    })
    .into_iter()
    .collect()
}

fn one_run(
    benchmark: &Benchmark,
    algorithm: &str,
    seed: u64,
    args: &BenchSuiteArgs,
) -> anyhow::Result<SuiteRun> {
    let config = run_config(
        benchmark,
        algorithm_by_name(algorithm)?,
        args.population,
        args.generations,
        seed,
        1,
    );
    let started = Instant::now();
    let mut driver = Driver::new(Runner::new(benchmark, config)?, DriverSettings::default());
    driver.run(&mut [])?;
    let wall_seconds = started.elapsed().as_secs_f64();
    let (hypervolume, igd) = final_quality(driver.runner().population(), benchmark);
    Ok(SuiteRun {
        problem: benchmark.name().to_owned(),
        algorithm: algorithm.to_owned(),
        seed,
        hypervolume,
        igd,
        wall_seconds,
    })
}

fn load_baseline(path: Option<&PathBuf>) -> anyhow::Result<Vec<BaselineRow>> {
    let text = match path {
        Some(path) => std::fs::read_to_string(path)
            .with_context(|| format!("cannot read the baseline {}", path.display()))?,
        None => EMBEDDED_BASELINE.to_owned(),
    };
    parse_baseline(&text)
}

fn parse_baseline(text: &str) -> anyhow::Result<Vec<BaselineRow>> {
    csv::Reader::from_reader(text.as_bytes())
        .deserialize()
        .collect::<Result<_, _>>()
        .context(
            "the baseline CSV needs the columns algorithm, problem, hv_median, igd_median, \
             wall_median_s (as data/pymoo_nsga2_baseline.csv)",
        )
}

impl BaselineRow {
    /// The reference point, written as `"(1.1, 1.1)"` in the CSV.
    fn reference_point(&self) -> anyhow::Result<Vec<f64>> {
        self.hv_reference_point
            .trim_matches(|c| c == '(' || c == ')')
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .with_context(|| {
                format!(
                    "baseline reference point `{}` is not of the form (a, b, ...)",
                    self.hv_reference_point
                )
            })
    }
}

/// HV medians are only comparable at the same reference point.
fn check_reference_points(
    baseline: &[BaselineRow],
    benchmarks: &[Benchmark],
) -> anyhow::Result<()> {
    for row in baseline {
        let Some(benchmark) = benchmarks.iter().find(|b| Problem::name(*b) == row.problem) else {
            continue;
        };
        let ours = benchmark.hypervolume_reference();
        if row.reference_point()? != ours {
            anyhow::bail!(
                "the baseline's {} HV reference point {} differs from ours {ours:?}; \
                 its HV medians would not be comparable: fix the baseline file",
                row.problem,
                row.hv_reference_point
            );
        }
    }
    Ok(())
}

fn write_suite_csv(args: &BenchSuiteArgs, runs: &[SuiteRun]) -> anyhow::Result<()> {
    let header = [
        "problem",
        "algorithm",
        "seed",
        "population",
        "generations",
        "hv",
        "igd",
        "wall_s",
    ]
    .map(String::from);
    let rows = runs.iter().map(|r| SuiteRow {
        problem: &r.problem,
        algorithm: &r.algorithm,
        seed: r.seed,
        population: args.population,
        generations: args.generations,
        hv: Num(r.hypervolume),
        igd: Num(r.igd),
        wall_s: format!("{:.4}", r.wall_seconds),
    });
    write_table(&args.out.join("suite.csv"), &header, rows)
}

/// A row of `suite.csv`.
#[derive(serde::Serialize)]
struct SuiteRow<'a> {
    problem: &'a str,
    algorithm: &'a str,
    seed: u64,
    population: usize,
    generations: usize,
    hv: Num,
    igd: Num,
    /// Rounded: a measurement, not a result.
    wall_s: String,
}

/// The `q`-quantile with linear interpolation between order statistics (numpy's
/// default), so medians compare with pymoo's `np.median`.
/// Median and interquartile range.
fn median_iqr(mut values: Vec<f64>) -> (f64, f64) {
    values.sort_by(f64::total_cmp);
    (
        quantile(&values, 0.5),
        quantile(&values, 0.75) - quantile(&values, 0.25),
    )
}

fn markdown(
    args: &BenchSuiteArgs,
    problems: &[String],
    algorithms: &[String],
    runs: &[SuiteRun],
    baseline: &[BaselineRow],
) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "Population {}, {} generations, seeds 1-{} ({} runs per cell{}). HV at the pymoo \
         baseline's reference points, IGD against pymoo's sampled fronts; median [IQR].\n",
        args.population,
        args.generations,
        args.seeds,
        args.seeds,
        if args.seeds < 31 {
            "; fewer than the baseline's 31 seeds"
        } else {
            ""
        },
    );
    md.push_str(
        "| problem | algorithm | HV median | HV IQR | IGD median | IGD IQR | wall median (s) |\n",
    );
    md.push_str("|---|---|---:|---:|---:|---:|---:|\n");
    for problem in problems {
        let problem = problem.to_ascii_lowercase();
        for algorithm in algorithms {
            let cell: Vec<&SuiteRun> = runs
                .iter()
                .filter(|r| r.problem == problem && &r.algorithm == algorithm)
                .collect();
            let (hv, hv_iqr) = median_iqr(cell.iter().map(|r| r.hypervolume).collect());
            let (igd, igd_iqr) = median_iqr(cell.iter().map(|r| r.igd).collect());
            let (wall, _) = median_iqr(cell.iter().map(|r| r.wall_seconds).collect());
            let _ = writeln!(
                md,
                "| {problem} | {algorithm} | {hv:.6} | {hv_iqr:.6} | {igd:.6} | {igd_iqr:.6} | {wall:.2} |"
            );
        }
        for row in baseline.iter().filter(|b| b.problem == problem) {
            let _ = writeln!(
                md,
                "| {problem} | *{}* | *{:.6}* | | *{:.6}* | | *{:.2}* |",
                row.algorithm, row.hv_median, row.igd_median, row.wall_median_s
            );
        }
    }
    md.push_str(&wins_table(problems, algorithms, runs, baseline));
    md
}

/// For each algorithm, on how many problems its median HV is above each baseline
/// algorithm's median HV.
fn wins_table(
    problems: &[String],
    algorithms: &[String],
    runs: &[SuiteRun],
    baseline: &[BaselineRow],
) -> String {
    let mut references: Vec<&str> = baseline.iter().map(|b| b.algorithm.as_str()).collect();
    references.dedup();
    let mut md = String::from(
        "\nProblems where the median HV is above the baseline's median HV:\n\n| algorithm |",
    );
    for reference in &references {
        let _ = write!(md, " vs {reference} |");
    }
    md.push_str("\n|---|");
    md.push_str(&"---:|".repeat(references.len()));
    md.push('\n');
    for algorithm in algorithms {
        let _ = write!(md, "| {algorithm} |");
        for reference in &references {
            let mut compared = 0;
            let mut wins = 0;
            for problem in problems {
                let problem = problem.to_ascii_lowercase();
                let Some(target) = baseline
                    .iter()
                    .find(|b| b.problem == problem && b.algorithm == *reference)
                else {
                    continue;
                };
                let hvs: Vec<f64> = runs
                    .iter()
                    .filter(|r| r.problem == problem && &r.algorithm == algorithm)
                    .map(|r| r.hypervolume)
                    .collect();
                compared += 1;
                wins += usize::from(median_iqr(hvs).0 > target.hv_median);
            }
            let _ = write!(md, " {wins} of {compared} |");
        }
        md.push('\n');
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_like_numpy() {
        // numpy: np.percentile([1, 2, 4, 8], [25, 50, 75]) = [1.75, 3.0, 5.0].
        let (median, iqr) = median_iqr(vec![8.0, 1.0, 4.0, 2.0]);
        assert_eq!(median, 3.0);
        assert_eq!(iqr, 5.0 - 1.75);
        assert_eq!(median_iqr(vec![2.5]), (2.5, 0.0));
    }

    #[test]
    fn embedded_baseline_covers_the_suite_with_our_reference_points() {
        let rows = parse_baseline(EMBEDDED_BASELINE).unwrap();
        for problem in SUITE {
            for algorithm in ["pymoo-0.6.2-nsga2", "pymoo-0.6.2-gde3"] {
                assert!(
                    rows.iter()
                        .any(|r| r.problem == problem && r.algorithm == algorithm),
                    "{algorithm} on {problem} missing"
                );
            }
        }
        for row in &rows {
            let reference: Vec<f64> = row
                .hv_reference_point
                .trim_matches(|c| c == '(' || c == ')')
                .split(',')
                .map(|v| v.trim().parse().unwrap())
                .collect();
            let benchmark = Benchmark::by_name(&row.problem).unwrap();
            assert_eq!(
                benchmark.hypervolume_reference(),
                reference,
                "{}",
                row.problem
            );
        }
        let zdt1 = rows.iter().find(|r| r.problem == "zdt1").unwrap();
        assert_eq!(zdt1.hv_median, 0.867341);
    }
}
