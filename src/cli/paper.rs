//! `mfde paper`: the paper's experiments end to end. Runs the four bi-objective presets
//! and `paper-5obj` through `mfde optimize` (one run directory each under `--out`),
//! then [`mfde::paper::analysis`] reads them back, re-evaluates the literature points
//! on the same road, runs the Monte Carlo and the double bump, and writes `report.md`
//! and the figures.

use std::path::PathBuf;
use std::time::Instant;

use clap::{Args, Parser};

use super::montecarlo::open_fmu;
use super::{Cli, Command};
use mfde::paper::{
    analysis::{FIVE_OBJECTIVE_PRESET, PLANE_PRESETS, analyse},
    files,
    writer::write_paper,
};

/// Arguments of `mfde paper`.
#[derive(Debug, Args)]
pub struct PaperArgs {
    /// Output directory: one subdirectory per run, report.md and the figures.
    #[arg(long, default_value = "runs/paper")]
    pub out: PathBuf,
    /// Reduced budget for a smoke test: population 16, 10 generations, 20 roads.
    #[arg(long)]
    pub quick: bool,
    /// Seed of every optimisation run, 0 to 9223372036854775807 (2^63 - 1), as for
    /// `mfde optimize`.
    #[arg(long, default_value_t = 1, value_parser = crate::session::parse_seed)]
    pub seed: u64,
    /// Evaluation threads, 0 (all cores; with --distributed, per rank, and 0 is 1) to
    /// 1024; results do not depend on it.
    #[arg(long, default_value_t = 0, value_parser = crate::session::parse_threads)]
    pub threads: usize,
    /// Random roads of the Monte Carlo [default: 1000, or 20 with --quick].
    #[arg(long)]
    pub roads: Option<u32>,
    /// The FMU (default: $MFDE_FMU, then <exe dir>/../fmu/Vehicle5Dof.fmu, then
    /// ./target/fmu/Vehicle5Dof.fmu).
    #[arg(long, value_name = "FILE")]
    pub fmu: Option<PathBuf>,
    /// No progress output (as for `mfde optimize`); the closing summary is printed.
    #[arg(long)]
    pub quiet: bool,
    /// Run the five optimisations on the other ranks of an MPI job, as `mfde optimize
    /// --distributed mpi` does; the analysis after them runs on rank 0.
    #[arg(long, value_enum, value_name = "KIND")]
    pub distributed: Option<crate::distributed::Distributed>,
}

/// Runs `mfde paper`.
pub fn run(args: &PaperArgs, cluster: Option<&crate::distributed::Cluster>) -> anyhow::Result<()> {
    let started = Instant::now();
    let (population, generations, default_roads) = if args.quick {
        (16, 10, 20)
    } else {
        (80, 240, 1000)
    };
    let roads = args.roads.unwrap_or(default_roads);
    let fmu = open_fmu(args.fmu.as_deref())?;
    let _claim = mfde::experiment::output::claim_output_directory(&args.out)?;
    let presets: Vec<&str> = PLANE_PRESETS
        .iter()
        .copied()
        .chain([FIVE_OBJECTIVE_PRESET])
        .collect();
    for (k, name) in presets.iter().enumerate() {
        if !args.quiet {
            println!(
                "[{}/{}] mfde optimize --preset {name}",
                k + 1,
                presets.len()
            );
        }
        optimize(args, name, population, generations, cluster)?;
    }
    if !args.quiet {
        println!("re-evaluating the literature points, Monte Carlo on {roads} roads, double bump");
    }
    let results = analyse(&fmu, &args.out, roads, args.threads)?;
    let settings = format!(
        "Budget: population {population}, {generations} generations, seed {}, Monte Carlo \
         on roads 1..={roads}{}.",
        args.seed,
        if args.quick {
            " (--quick: a smoke test, not the paper's budget)"
        } else {
            ""
        }
    );
    write_paper(&results, &args.out, &settings)?;
    println!(
        "paper: done in {:.1} s; report in {}",
        started.elapsed().as_secs_f64(),
        args.out.join(files::REPORT).display()
    );
    Ok(())
}

/// One preset through `mfde optimize`, parsed from its command line so that the run is
/// exactly what a user would get typing it.
fn optimize(
    args: &PaperArgs,
    preset: &str,
    population: usize,
    generations: usize,
    cluster: Option<&crate::distributed::Cluster>,
) -> anyhow::Result<()> {
    let out = args.out.join(preset);
    // One MPI rank per core: "all cores" on every rank would oversubscribe each node.
    let threads = match (cluster, args.threads) {
        (Some(_), 0) => 1,
        (_, threads) => threads,
    };
    let mut argv: Vec<String> = [
        "mfde",
        "optimize",
        "--preset",
        preset,
        "--population",
        &population.to_string(),
        "--generations",
        &generations.to_string(),
        "--seed",
        &args.seed.to_string(),
        "--threads",
        &threads.to_string(),
    ]
    .map(String::from)
    .to_vec();
    argv.push("--out".to_owned());
    argv.push(out.display().to_string());
    if let Some(fmu) = &args.fmu {
        argv.push("--fmu".to_owned());
        argv.push(fmu.display().to_string());
    }
    if args.quiet {
        argv.push("--quiet".to_owned());
    }
    if cluster.is_some() {
        argv.extend(["--distributed".to_owned(), "mpi".to_owned()]);
    }
    let cli = Cli::try_parse_from(&argv)?;
    let Command::Optimize(optimize_args) = cli.command else {
        unreachable!("the command line starts with `optimize`");
    };
    super::optimize::run(optimize_args, cluster)
}
