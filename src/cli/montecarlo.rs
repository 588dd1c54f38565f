//! `mfde montecarlo`: designs from a CSV file driven over random roads `1..=N`
//! ([`mfde::paper::montecarlo`]), writing `montecarlo.csv`, `summary.csv`,
//! `summary.md`, `dominance.csv`, `montecarlo.svg`, and the designs by the field's
//! measures ([`mfde::paper::measures`]) in `measures.csv` and `winners.csv`.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use clap::Args;

use mfde::experiment::output::claim_output_directory;
use mfde::experiment::presets::locate_fmu;
use mfde::fmi::Fmu;
use mfde::optim::parallel::join;
use mfde::paper::measures::{field_measures, write_measures, write_winners};
use mfde::paper::montecarlo::{
    MonteCarlo, MonteCarloJobs, parse_designs, run_monte_carlo, write_monte_carlo,
};

use crate::distributed::{Cluster, Distributed, Timeouts};

/// Arguments of `mfde montecarlo`.
#[derive(Debug, Args)]
pub struct MonteCarloArgs {
    /// CSV with a `point` column (labels) and one column per design variable (k_ss,
    /// c_ss, ...); columns naming model outputs and text columns are ignored, so
    /// data/literature_points.csv works as it is.
    #[arg(long, value_name = "FILE")]
    pub designs: PathBuf,
    /// Number of random roads (road_seed 1..=N).
    #[arg(long, default_value_t = 1000)]
    pub roads: u32,
    /// The FMU and the threads.
    #[command(flatten)]
    pub evaluation: EvaluationArgs,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Evaluate on the other ranks of an MPI job, `mpirun -np N mfde montecarlo ...
    /// --distributed mpi` (the `mpi` build); rank 0 writes the results; --threads is per
    /// rank (0 = all cores of its node).
    #[arg(long, value_enum, value_name = "KIND")]
    pub distributed: Option<Distributed>,
}

/// Where the vehicle FMU is and how many threads drive it, for the commands that run
/// designs over roads.
#[derive(Debug, Args)]
pub struct EvaluationArgs {
    /// The FMU (default: $MFDE_FMU, then <exe dir>/../fmu/Vehicle5Dof.fmu, then
    /// ./target/fmu/Vehicle5Dof.fmu).
    #[arg(long, value_name = "FILE")]
    pub fmu: Option<PathBuf>,
    /// Evaluation threads, 0 (all cores) to 1024; results do not depend on it.
    #[arg(long, default_value_t = 0, value_parser = crate::session::parse_threads)]
    pub threads: usize,
}

/// Runs `mfde montecarlo`, on the other ranks of `cluster` with `--distributed`.
pub fn run(args: &MonteCarloArgs, cluster: Option<&Cluster>) -> anyhow::Result<()> {
    let fmu_path = locate_fmu(args.evaluation.fmu.as_deref())?;
    let fmu = crate::session::open_fmu(&fmu_path)?;
    let text = std::fs::read_to_string(&args.designs)
        .with_context(|| format!("cannot read the designs file {}", args.designs.display()))?;
    let origin = args.designs.display().to_string();
    let designs = parse_designs(&text, &origin, fmu.model_description())?;
    let _claim = claim_output_directory(&args.out)?;
    let started = Instant::now();
    let threads = args.evaluation.threads;
    let result = match cluster {
        None => run_monte_carlo(&fmu, &designs, 1, args.roads, threads)?,
        Some(cluster) => {
            let work = MonteCarloJobs::new(&fmu, &designs, 1, args.roads)?;
            let evaluator = cluster.fmu_evaluator(
                &fmu_path,
                &work.plan,
                threads,
                Timeouts::default(),
                None,
                String::new(),
            )?;
            work.evaluate(evaluator.as_ref())
        }
    };
    let seconds = started.elapsed().as_secs_f64();
    // The field's measures are independent of the other files: side by side.
    let (written, measured) = join(
        || write_monte_carlo(&result, &args.out),
        || -> anyhow::Result<()> {
            let scored = field_measures(&result);
            write_measures(&scored, &args.out.join("measures.csv"))?;
            write_winners(&scored, &args.out.join("winners.csv"))
        },
    );
    written?;
    measured?;
    warn_of_failures(&result, "montecarlo.csv");
    println!(
        "{} designs x {} roads = {} evaluations in {seconds:.2} s; results in {}",
        designs.len(),
        args.roads,
        result.outcomes.len(),
        args.out.display()
    );
    Ok(())
}

/// Warns on stderr when some road runs failed, naming the file that holds their messages.
pub fn warn_of_failures(result: &MonteCarlo, values_file: &str) {
    let failed = result.outcomes.iter().filter(|o| o.is_err()).count();
    if failed > 0 {
        eprintln!(
            "warning: {failed} of {} evaluations failed; their rows in {values_file} carry the FMU's message",
            result.outcomes.len()
        );
    }
}

/// Opens the FMU given on the command line or found in the default places.
pub fn open_fmu(explicit: Option<&std::path::Path>) -> anyhow::Result<Fmu> {
    let path = locate_fmu(explicit)?;
    crate::session::open_fmu(&path)
}
