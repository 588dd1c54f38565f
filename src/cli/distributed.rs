//! `--distributed mpi`: the command runs under `mpirun -np N` (or `srun`); rank 0 runs it
//! and writes every file, ranks 1..N only evaluate ([`mfde::experiment::distributed`],
//! the `mpi` feature). A build without the feature, or a world of one rank, says how to
//! get a working setup instead of running in one process unnoticed.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use clap::ValueEnum;

use mfde::experiment::pool::{Evaluator, Plan};
use mfde::optim::problem::Problem;
use mfde::optim::problems::Benchmark;

/// Where evaluations run besides this process.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Distributed {
    /// Across the ranks of an MPI job: `mpirun -np N mfde ... --distributed mpi`.
    Mpi,
}

/// The MPI world as rank 0 sees it; dropping it shuts the other ranks down and
/// finalises MPI, so it outlives every evaluator made from it.
pub struct Cluster {
    #[cfg(feature = "mpi")]
    mpi: mfde::experiment::distributed::Mpi,
    #[cfg(not(feature = "mpi"))]
    never: std::convert::Infallible,
}

/// What this process does for a command.
#[cfg_attr(
    not(feature = "mpi"),
    allow(dead_code, reason = "only the mpi build has ranks")
)]
pub enum Role {
    /// No `--distributed`: the command runs here alone.
    Alone,
    /// Rank 0: runs the command with the cluster's evaluators.
    Root(Cluster),
    /// Ranks 1..N served until rank 0 shut them down; nothing is left to do.
    Served,
}

/// Starts MPI when `requested`; on ranks 1..N serves rank 0 before returning.
pub fn start(requested: Option<Distributed>) -> anyhow::Result<Role> {
    match requested {
        None => Ok(Role::Alone),
        Some(Distributed::Mpi) => start_mpi(),
    }
}

#[cfg(not(feature = "mpi"))]
fn start_mpi() -> anyhow::Result<Role> {
    anyhow::bail!(
        "this mfde was built without MPI, so --distributed mpi is not available; rebuild with `cargo build --release -p mfde-cli --features mpi` (needs an MPI installation, on Debian: apt install libopenmpi-dev openmpi-bin libclang-dev), or drop --distributed to run in one process"
    )
}

#[cfg(feature = "mpi")]
fn start_mpi() -> anyhow::Result<Role> {
    let mpi = mfde::experiment::distributed::Mpi::start()?;
    if mpi.is_root() {
        return Ok(Role::Root(Cluster { mpi }));
    }
    // A signal to the whole job (Slurm's time limit, Ctrl-C on mpirun) reaches every
    // rank; the evaluating ones keep serving so that rank 0 can finish the generation
    // and checkpoint, then shut them down.
    crate::interrupt::defer_to_root();
    mpi.serve()?;
    Ok(Role::Served)
}

impl Cluster {
    /// An evaluator of `plan` on every other rank: `threads` instances per rank,
    /// child processes with `isolate`'s timeout, or with `eval_timeout` (and no
    /// `isolate`) a job that aborts when an evaluation is not back in time. `hint`
    /// ends fault messages (where the last checkpoint is).
    #[cfg_attr(not(feature = "mpi"), allow(unused_variables))]
    pub fn fmu_evaluator(
        &self,
        fmu: &Path,
        plan: &Plan,
        threads: usize,
        timeouts: Timeouts,
        stop: Option<Arc<AtomicBool>>,
        hint: String,
    ) -> anyhow::Result<Box<dyn Evaluator>> {
        #[cfg(feature = "mpi")]
        {
            use mfde::experiment::distributed::Work;
            let work = Work::fmu(fmu, plan, threads, timeouts.isolate)?;
            let evaluator = self.mpi.evaluator(&work, timeouts.root, stop)?;
            Ok(Box::new(evaluator.with_fault_hint(hint)))
        }
        #[cfg(not(feature = "mpi"))]
        match self.never {}
    }

    /// `benchmark`, evaluated on every other rank.
    #[cfg_attr(not(feature = "mpi"), allow(unused_variables))]
    pub fn benchmark(
        &self,
        benchmark: &Benchmark,
        timeouts: Timeouts,
        stop: Option<Arc<AtomicBool>>,
        hint: String,
    ) -> anyhow::Result<Box<dyn Problem>> {
        #[cfg(feature = "mpi")]
        {
            use mfde::experiment::distributed::{DistributedBenchmark, Work};
            let work = Work::benchmark(benchmark);
            let evaluator = self
                .mpi
                .evaluator(&work, timeouts.root, stop)?
                .with_fault_hint(hint);
            Ok(Box::new(DistributedBenchmark::new(
                benchmark.clone(),
                evaluator,
            )))
        }
        #[cfg(not(feature = "mpi"))]
        match self.never {}
    }
}

/// The evaluation timeouts of a distributed run.
#[derive(Clone, Copy, Debug, Default)]
#[cfg_attr(
    not(feature = "mpi"),
    allow(dead_code, reason = "read by the mpi build")
)]
pub struct Timeouts {
    /// `--isolate`: each rank evaluates in child processes killed after this long.
    pub isolate: Option<Duration>,
    /// `--eval-timeout` without `--isolate`: rank 0 aborts the job when a rank's
    /// evaluation takes longer.
    pub root: Option<Duration>,
}
