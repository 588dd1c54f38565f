//! Evaluation across MPI ranks (the `mpi` feature; `mfde optimize --distributed mpi`).
//!
//! Rank 0 runs the driver and writes every file; its [`MpiEvaluator`] hands jobs to
//! ranks `1..N`, which run [`Mpi::serve`]: each builds its own evaluator from the
//! [`Work`] rank 0 sends (an [`FmuPool`] of `--threads` instances, the FMU extracted
//! into the rank's own temporary directory; an [`IsolatedPool`] with `--isolate`; or a
//! benchmark function) and answers chunks of jobs until rank 0 says to shut down.
//!
//! Jobs are handed out dynamically: every rank has two chunks queued and gets the next
//! one when it returns one (guided scheduling, chunks shrinking towards the end of a
//! batch, never smaller than the rank's thread count), and results are stored at their
//! job's index. Numbers travel
//! as their IEEE-754 bits, and each evaluation depends on its job alone, so the results
//! are bit-identical to a single-process run for any number of ranks.
//!
//! Both sides wait by polling (`MPI_Improbe`) with a growing sleep instead of MPI's
//! busy-waiting receive, so an idle rank leaves its core to the ranks that work, and
//! rank 0 can watch its stop flag and the evaluation timeout while it waits.
//!
//! Faults: Open MPI ends the whole job when one rank dies, so a rank that is killed or
//! whose FMU crashes cannot cost a single evaluation here (that is what `--isolate` on
//! each rank is for). Rank 0 names the ranks and jobs in flight when it is told to stop,
//! and a chunk that is not back within its evaluation timeout aborts the job
//! (`MPI_Abort`) with a message naming the rank and the jobs; in both cases the run
//! directory keeps its last checkpoint, written atomically at a generation boundary.
//!
//! Messages (tag: payload), all from or to rank 0: `SETUP` (JSON [`Work`]) → `READY`
//! (JSON: host, pid, threads, or why the rank cannot evaluate); `JOBS` (batch, first
//! index, count, width, then the values; split into `JOBS_MORE` pieces under MPI's
//! eager limit, sent buffered) → `RESULTS` (first index, count, then per job the values
//! or the error message); `SHUTDOWN` (empty).

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use mpi::Rank;
use mpi::environment::Universe;
use mpi::point_to_point::{Destination, MatchedReceiveVec, Source};
use mpi::topology::{Communicator, SimpleCommunicator};
use serde::{Deserialize, Serialize};

use super::isolate::{IsolatedPool, PlanByName, WorkerCommand};
use super::pool::{Evaluator, FmuPool, Plan};
use crate::fmi::Fmu;
use crate::optim::problem::{EvalError, Evaluation, Problem};
use crate::optim::problems::Benchmark;

/// Exit code of an MPI job that rank 0 aborted because a rank did not answer in time.
pub const FAULT_EXIT_CODE: i32 = 3;

const SETUP: i32 = 1;
const READY: i32 = 2;
const JOBS: i32 = 3;
const RESULTS: i32 = 4;
const SHUTDOWN: i32 = 5;
/// The rest of a `JOBS` message, in pieces of at most [`PIECE`] bytes.
const JOBS_MORE: i32 = 6;

/// Bytes per message of a chunk: under Open MPI's shared-memory eager limit (4 KiB with
/// its header), so that a send completes without the receiver, and a receive without
/// the sender, calling into MPI again (a larger message waits, spinning, for the
/// other side's next call).
const PIECE: usize = 3968;

/// Why distributed evaluation could not start or serve.
#[derive(Debug, thiserror::Error)]
pub enum DistributedError {
    /// `MPI_Init_thread` was already called.
    #[error("MPI is already initialised in this process")]
    AlreadyInitialised,
    /// Rank 0 needs at least one rank to evaluate.
    #[error(
        "the MPI world has {size} rank: rank 0 drives the run and ranks 1 and up evaluate, so start at least 2 ranks, e.g. `mpirun -np 3 mfde optimize ... --distributed mpi` (under Slurm: `srun -n 3 ...`); without mpirun, drop --distributed"
    )]
    TooSmall {
        /// The world's size.
        size: usize,
    },
    /// A rank could not build its evaluator (FMU missing on its node, bad plan, ...).
    #[error(
        "rank {rank} on {host} cannot evaluate: {message}; every rank needs the FMU at the same path (a shared file system, or a copy on each node)"
    )]
    Unusable {
        /// The rank.
        rank: Rank,
        /// Its host.
        host: String,
        /// Why.
        message: String,
    },
    /// A message that does not follow the protocol (a version mismatch between ranks).
    #[error(
        "rank {rank} got a malformed message: {detail}; every rank must run the same mfde binary"
    )]
    Protocol {
        /// The rank that noticed.
        rank: Rank,
        /// What was wrong.
        detail: String,
    },
}

/// What the evaluating ranks build: sent once per evaluator by rank 0.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Work(WorkKind);

#[derive(Clone, Debug, Serialize, Deserialize)]
enum WorkKind {
    Fmu {
        fmu: PathBuf,
        plan: PlanByName,
        threads: usize,
        /// `--isolate`'s timeout in seconds, as bits.
        isolate: Option<u64>,
    },
    Benchmark {
        name: String,
    },
}

impl Work {
    /// Evaluate `plan` on the FMU at `fmu` (the same path on every rank) with
    /// `threads` instances per rank (0 = all cores of the rank's node), in child
    /// processes with that evaluation timeout when `isolate` is given.
    pub fn fmu(
        fmu: &Path,
        plan: &Plan,
        threads: usize,
        isolate: Option<Duration>,
    ) -> std::io::Result<Work> {
        Ok(Work(WorkKind::Fmu {
            fmu: std::path::absolute(fmu)?,
            plan: PlanByName::of(plan),
            threads,
            isolate: isolate.map(|t| t.as_secs_f64().to_bits()),
        }))
    }

    /// Evaluate a built-in benchmark problem (one thread per rank).
    pub fn benchmark(benchmark: &Benchmark) -> Work {
        Work(WorkKind::Benchmark {
            name: benchmark.name().to_owned(),
        })
    }

    fn build(&self) -> Result<Box<dyn Evaluator>, String> {
        match &self.0 {
            WorkKind::Fmu {
                fmu,
                plan,
                threads,
                isolate: None,
            } => {
                let fmu = Fmu::open(fmu).map_err(|e| e.to_string())?;
                let plan = plan.resolve(&fmu)?;
                let pool = FmuPool::new(&fmu, plan, *threads).map_err(|e| e.to_string())?;
                Ok(Box::new(pool))
            }
            WorkKind::Fmu {
                fmu,
                plan,
                threads,
                isolate: Some(bits),
            } => {
                let opened = Fmu::open(fmu).map_err(|e| e.to_string())?;
                let plan = plan.resolve(&opened)?;
                let timeout = Duration::from_secs_f64(f64::from_bits(*bits));
                let command = WorkerCommand::current_exe().map_err(|e| e.to_string())?;
                let pool = IsolatedPool::new(&opened, &plan, *threads, timeout, command)
                    .map_err(|e| e.to_string())?;
                Ok(Box::new(pool))
            }
            WorkKind::Benchmark { name } => {
                let benchmark = Benchmark::by_name(name).map_err(|e| e.to_string())?;
                Ok(Box::new(BenchmarkEvaluator(benchmark)))
            }
        }
    }
}

/// A benchmark's objective functions as an [`Evaluator`], on one thread: each result is
/// the objectives followed by the constraint values, split again by
/// [`DistributedBenchmark`].
struct BenchmarkEvaluator(Benchmark);

impl Evaluator for BenchmarkEvaluator {
    fn evaluate(&self, jobs: &[Vec<f64>]) -> Vec<Result<Vec<f64>, EvalError>> {
        self.0
            .evaluate_batch(jobs)
            .into_iter()
            .map(|r| {
                r.map(|e| {
                    let mut values = e.objectives;
                    values.extend(e.constraints);
                    values
                })
            })
            .collect()
    }

    fn threads(&self) -> usize {
        1
    }
}

/// A rank's answer to `SETUP`.
#[derive(Debug, Serialize, Deserialize)]
enum Ready {
    Serving {
        host: String,
        pid: u32,
        threads: usize,
    },
    Unusable {
        host: String,
        message: String,
    },
}

/// MPI in this process, initialised by [`Mpi::start`] and finalised on drop (after
/// rank 0 told the other ranks to shut down). Evaluators made from it must be dropped
/// before it.
pub struct Mpi {
    /// Shared with the evaluators, which size its buffer for `MPI_Bsend`.
    universe: Arc<Mutex<Universe>>,
    rank: Rank,
    size: Rank,
}

impl std::fmt::Debug for Mpi {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Mpi")
            .field("rank", &self.rank)
            .field("size", &self.size)
            .finish()
    }
}

impl Mpi {
    /// Initialises MPI (calls from one thread at a time); a world of one rank is an
    /// error, as there would be no rank to evaluate.
    pub fn start() -> Result<Mpi, DistributedError> {
        let (universe, _) = mpi::initialize_with_threading(mpi::Threading::Serialized)
            .ok_or(DistributedError::AlreadyInitialised)?;
        let world = universe.world();
        let (rank, size) = (world.rank(), world.size());
        // Rank 0 reports the error; the others of a one-rank world do not exist.
        if size < 2 {
            return Err(DistributedError::TooSmall {
                size: size as usize,
            });
        }
        Ok(Mpi {
            universe: Arc::new(Mutex::new(universe)),
            rank,
            size,
        })
    }

    /// This process's rank.
    pub fn rank(&self) -> Rank {
        self.rank
    }

    /// Number of ranks, rank 0 included.
    pub fn size(&self) -> Rank {
        self.size
    }

    /// True on rank 0, which drives the run.
    pub fn is_root(&self) -> bool {
        self.rank == 0
    }

    /// Ranks 1..N: serve rank 0 until it sends `SHUTDOWN`.
    pub fn serve(&self) -> Result<(), DistributedError> {
        let world = SimpleCommunicator::world();
        let root = world.process_at_rank(0);
        let host = host_name();
        let mut evaluator: Option<Box<dyn Evaluator>> = None;
        let mut pause = Backoff::new();
        loop {
            let Some(probed) = root.immediate_matched_probe() else {
                pause.wait();
                continue;
            };
            let (bytes, status) = probed.matched_receive_vec::<u8>();
            match status.tag() {
                SETUP => {
                    evaluator = None;
                    let ready = match serde_json::from_slice::<Work>(&bytes)
                        .map_err(|e| e.to_string())
                        .and_then(|work| work.build())
                    {
                        Ok(built) => {
                            let threads = built.threads();
                            evaluator = Some(built);
                            Ready::Serving {
                                host: host.clone(),
                                pid: std::process::id(),
                                threads,
                            }
                        }
                        Err(message) => Ready::Unusable {
                            host: host.clone(),
                            message,
                        },
                    };
                    let reply = serde_json::to_vec(&ready).expect("replies serialize");
                    root.send_with_tag(&reply[..], READY);
                }
                JOBS => {
                    let protocol = |detail| DistributedError::Protocol {
                        rank: self.rank,
                        detail,
                    };
                    let mut bytes = bytes;
                    let whole = Chunk::length(&bytes).map_err(protocol)?;
                    while bytes.len() < whole {
                        let (more, _) = root.receive_vec_with_tag::<u8>(JOBS_MORE);
                        bytes.extend_from_slice(&more);
                    }
                    let chunk = Chunk::decode(&bytes).map_err(protocol)?;
                    let results = match &evaluator {
                        Some(evaluator) => evaluator.evaluate(&chunk.jobs),
                        None => Err(DistributedError::Protocol {
                            rank: self.rank,
                            detail: "jobs before the setup".to_owned(),
                        })?,
                    };
                    root.send_with_tag(&encode_results(chunk.first, &results)[..], RESULTS);
                }
                SHUTDOWN => return Ok(()),
                tag => {
                    return Err(DistributedError::Protocol {
                        rank: self.rank,
                        detail: format!("unknown tag {tag}"),
                    });
                }
            }
            // The wait for the next message starts now, not when this one arrived.
            pause = Backoff::new();
        }
    }

    /// Rank 0: sends `work` to every other rank and waits until all are ready. With
    /// `eval_timeout`, a chunk that is not back within that many seconds per job and
    /// thread aborts the MPI job; `stop` is the run's stop flag, so that the ranks and
    /// jobs in flight are named when it is raised.
    pub fn evaluator(
        &self,
        work: &Work,
        eval_timeout: Option<Duration>,
        stop: Option<Arc<AtomicBool>>,
    ) -> Result<MpiEvaluator, DistributedError> {
        let world = SimpleCommunicator::world();
        let setup = serde_json::to_vec(work).expect("the work serializes");
        for rank in 1..self.size {
            world.process_at_rank(rank).send_with_tag(&setup[..], SETUP);
        }
        let mut peers = Vec::new();
        let mut unusable = None;
        for rank in 1..self.size {
            let process = world.process_at_rank(rank);
            let probed = poll(|| process.immediate_matched_probe_with_tag(READY), || {});
            let (bytes, _) = probed.matched_receive_vec::<u8>();
            match serde_json::from_slice::<Ready>(&bytes) {
                Ok(Ready::Serving { host, pid, threads }) => peers.push(Peer {
                    rank,
                    host,
                    pid,
                    threads: threads.max(1),
                }),
                Ok(Ready::Unusable { host, message }) => {
                    unusable.get_or_insert(DistributedError::Unusable {
                        rank,
                        host,
                        message,
                    });
                }
                Err(e) => {
                    unusable.get_or_insert(DistributedError::Protocol {
                        rank: 0,
                        detail: format!("rank {rank}'s READY: {e}"),
                    });
                }
            }
        }
        if let Some(error) = unusable {
            return Err(error);
        }
        Ok(MpiEvaluator {
            universe: Arc::clone(&self.universe),
            peers,
            width: work.width(),
            eval_timeout,
            stop,
            hint: String::new(),
            batches: Mutex::new(0),
        })
    }
}

impl Work {
    fn width(&self) -> Option<usize> {
        match &self.0 {
            WorkKind::Fmu { plan, .. } => Some(plan.inputs.len()),
            WorkKind::Benchmark { .. } => None,
        }
    }
}

impl Drop for Mpi {
    fn drop(&mut self) {
        if self.is_root() {
            let world = SimpleCommunicator::world();
            for rank in 1..self.size {
                world
                    .process_at_rank(rank)
                    .send_with_tag(&[0u8; 0][..], SHUTDOWN);
            }
        }
    }
}

/// An evaluating rank, as it introduced itself.
#[derive(Clone, Debug)]
struct Peer {
    rank: Rank,
    host: String,
    pid: u32,
    threads: usize,
}

impl std::fmt::Display for Peer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "rank {} (pid {} on {})", self.rank, self.pid, self.host)
    }
}

/// Rank 0's evaluator; see the module documentation.
pub struct MpiEvaluator {
    universe: Arc<Mutex<Universe>>,
    peers: Vec<Peer>,
    width: Option<usize>,
    eval_timeout: Option<Duration>,
    stop: Option<Arc<AtomicBool>>,
    hint: String,
    /// Batches evaluated so far; one batch at a time.
    batches: Mutex<u64>,
}

impl std::fmt::Debug for MpiEvaluator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MpiEvaluator")
            .field("peers", &self.peers)
            .finish()
    }
}

/// A chunk out at a rank.
#[derive(Clone, Copy)]
struct InFlight {
    first: usize,
    count: usize,
    /// When the rank started on it, as far as rank 0 knows: when it was sent, or when
    /// the chunk before it came back.
    started: Instant,
}

/// Chunks out at each rank, oldest first: a rank works on its first and has the next
/// one queued, so that it never waits for rank 0 between chunks.
type Queues = [VecDeque<InFlight>];

/// Chunks queued per rank.
const QUEUED: usize = 2;

impl MpiEvaluator {
    /// What to add to fault messages, e.g. `"; the run directory D keeps its last
    /// checkpoint: ..."`.
    pub fn with_fault_hint(mut self, hint: String) -> MpiEvaluator {
        self.hint = hint;
        self
    }

    /// Makes the `MPI_Bsend` buffer large enough for every chunk of `jobs` to be queued
    /// at once (more than [`QUEUED`] per rank never are).
    fn reserve_send_buffer(&self, jobs: &[Vec<f64>]) {
        /// Header and `MPI_BSEND_OVERHEAD` of one message, generously.
        const PER_MESSAGE: usize = 512;
        let bytes = 8 * jobs.iter().map(Vec::len).sum::<usize>();
        let messages = bytes / PIECE + 2 * QUEUED * self.peers.len();
        let needed = bytes + PER_MESSAGE * messages;
        let mut universe = self.universe.lock().unwrap_or_else(|p| p.into_inner());
        if universe.buffer_size() < needed {
            // Nothing is pending between batches, so detaching the old buffer is immediate.
            universe.set_buffer_size(needed.next_power_of_two());
        }
    }

    /// The next chunk for `peer`: guided scheduling, at least the peer's threads.
    fn chunk_size(&self, peer: &Peer, remaining: usize) -> usize {
        let share = remaining.div_ceil(2 * self.peers.len());
        share.max(peer.threads).min(remaining)
    }

    fn send(
        &self,
        world: &SimpleCommunicator,
        slot: usize,
        batch: u64,
        jobs: &[Vec<f64>],
        next: &mut usize,
        in_flight: &mut Queues,
    ) {
        let peer = &self.peers[slot];
        let count = self.chunk_size(peer, jobs.len() - *next);
        if count == 0 || in_flight[slot].len() >= QUEUED {
            return;
        }
        let first = *next;
        let message = encode_chunk(batch, first, &jobs[first..first + count]);
        // Buffered: a plain send of a chunk to a rank that is busy with the one before
        // would wait (spinning) until that rank is ready to receive.
        let rank = world.process_at_rank(peer.rank);
        let mut pieces = message.chunks(PIECE);
        if let Some(head) = pieces.next() {
            rank.buffered_send_with_tag(head, JOBS);
        }
        for piece in pieces {
            rank.buffered_send_with_tag(piece, JOBS_MORE);
        }
        in_flight[slot].push_back(InFlight {
            first,
            count,
            started: Instant::now(),
        });
        *next += count;
    }

    fn describe_in_flight(&self, batch: u64, total: usize, in_flight: &Queues) -> String {
        let busy: Vec<String> = self
            .peers
            .iter()
            .zip(in_flight)
            .filter_map(|(peer, queue)| {
                let (first, last) = (queue.front()?, queue.back()?);
                Some(format!(
                    "{peer}: jobs {}..={} of batch {batch} ({total} jobs)",
                    first.first,
                    last.first + last.count - 1
                ))
            })
            .collect();
        busy.join("; ")
    }

    /// Ends the MPI job: a rank did not answer in time.
    fn abort(&self, message: String) -> ! {
        eprintln!("error: {message}{}", self.hint);
        SimpleCommunicator::world().abort(FAULT_EXIT_CODE)
    }

    fn check_waiting(&self, batch: u64, total: usize, in_flight: &Queues, told: &mut bool) {
        if !*told && self.stop.as_ref().is_some_and(|s| s.load(Ordering::SeqCst)) {
            *told = true;
            eprintln!(
                "rank 0: stop requested while evaluations are in flight ({}); waiting for them. If a rank died, MPI ends the job now{}",
                self.describe_in_flight(batch, total, in_flight),
                self.hint
            );
        }
        let Some(timeout) = self.eval_timeout else {
            return;
        };
        for (peer, queue) in self.peers.iter().zip(in_flight) {
            let Some(chunk) = queue.front() else { continue };
            let rounds = chunk.count.div_ceil(peer.threads) as u32;
            if chunk.started.elapsed() > timeout * rounds {
                self.abort(format!(
                    "{peer} did not return jobs {}..={} of batch {batch} within {} s (--eval-timeout {} s per evaluation): an evaluation hangs or the rank is stuck; the MPI job is aborted",
                    chunk.first,
                    chunk.first + chunk.count - 1,
                    (timeout * rounds).as_secs_f64(),
                    timeout.as_secs_f64()
                ));
            }
        }
    }
}

impl Evaluator for MpiEvaluator {
    fn evaluate(&self, jobs: &[Vec<f64>]) -> Vec<Result<Vec<f64>, EvalError>> {
        let mut batches = self.batches.lock().unwrap_or_else(|p| p.into_inner());
        *batches += 1;
        let batch = *batches;
        if let Some(width) = self.width
            && let Some(bad) = jobs.iter().position(|job| job.len() != width)
        {
            let message = format!(
                "job {bad} has {} values but the plan sets {width} inputs",
                jobs[bad].len()
            );
            return jobs
                .iter()
                .map(|_| {
                    Err(EvalError {
                        message: message.clone(),
                    })
                })
                .collect();
        }
        self.reserve_send_buffer(jobs);
        let world = SimpleCommunicator::world();
        let mut results: Vec<Option<Result<Vec<f64>, EvalError>>> = vec![None; jobs.len()];
        let mut in_flight: Vec<VecDeque<InFlight>> = vec![VecDeque::new(); self.peers.len()];
        let mut next = 0;
        for _ in 0..QUEUED {
            for slot in 0..self.peers.len() {
                self.send(&world, slot, batch, jobs, &mut next, &mut in_flight);
            }
        }
        let mut told = false;
        let mut done = 0;
        while done < jobs.len() {
            let probed = poll(
                || {
                    world
                        .any_process()
                        .immediate_matched_probe_with_tag(RESULTS)
                },
                || self.check_waiting(batch, jobs.len(), &in_flight, &mut told),
            );
            let (bytes, status) = probed.matched_receive_vec::<u8>();
            let Some(slot) = self
                .peers
                .iter()
                .position(|p| p.rank == status.source_rank())
            else {
                self.abort(format!(
                    "results from rank {}, which is not an evaluating rank",
                    status.source_rank()
                ));
            };
            let (first, values) = match decode_results(&bytes) {
                Ok(decoded) => decoded,
                Err(detail) => self.abort(format!(
                    "{}'s results are malformed ({detail}); every rank must run the same mfde binary",
                    self.peers[slot]
                )),
            };
            for (offset, value) in values.into_iter().enumerate() {
                if results[first + offset].replace(value).is_none() {
                    done += 1;
                }
            }
            in_flight[slot].pop_front();
            if let Some(queued) = in_flight[slot].front_mut() {
                queued.started = Instant::now();
            }
            self.send(&world, slot, batch, jobs, &mut next, &mut in_flight);
        }
        results
            .into_iter()
            .map(|r| r.expect("every job came back"))
            .collect()
    }

    fn threads(&self) -> usize {
        self.peers.iter().map(|p| p.threads).sum()
    }
}

/// A benchmark problem whose batches are evaluated by other ranks.
pub struct DistributedBenchmark {
    benchmark: Benchmark,
    evaluator: MpiEvaluator,
}

impl DistributedBenchmark {
    /// `benchmark`, evaluated by `evaluator` (made from [`Work::benchmark`]).
    pub fn new(benchmark: Benchmark, evaluator: MpiEvaluator) -> DistributedBenchmark {
        DistributedBenchmark {
            benchmark,
            evaluator,
        }
    }
}

impl Problem for DistributedBenchmark {
    fn name(&self) -> &str {
        self.benchmark.name()
    }

    fn bounds(&self) -> &[(f64, f64)] {
        self.benchmark.bounds()
    }

    fn n_objectives(&self) -> usize {
        self.benchmark.n_objectives()
    }

    fn variable_names(&self) -> Vec<String> {
        self.benchmark.variable_names()
    }

    fn objective_names(&self) -> Vec<String> {
        self.benchmark.objective_names()
    }

    fn n_constraints(&self) -> usize {
        self.benchmark.n_constraints()
    }

    fn constraint_names(&self) -> Vec<String> {
        self.benchmark.constraint_names()
    }

    fn evaluate_batch(&self, xs: &[Vec<f64>]) -> Vec<Result<Evaluation, EvalError>> {
        let m = self.benchmark.n_objectives();
        self.evaluator
            .evaluate(xs)
            .into_iter()
            .map(|r| {
                r.map(|mut values| {
                    let constraints = values.split_off(m.min(values.len()));
                    Evaluation {
                        objectives: values,
                        constraints,
                    }
                })
            })
            .collect()
    }

    fn objective_units(&self) -> Vec<Option<String>> {
        self.benchmark.objective_units()
    }

    fn variable_units(&self) -> Vec<Option<String>> {
        self.benchmark.variable_units()
    }
}

fn host_name() -> String {
    mpi::environment::processor_name().unwrap_or_else(|_| "unknown host".to_owned())
}

/// Waits for `attempt` to succeed: spins for a few microseconds, then sleeps a tenth of
/// the time waited so far (at most 100 µs: a rank pulling a chunk larger than MPI's
/// eager limit waits for the sender's next call into MPI), calling `idle` between
/// attempts.
fn poll<T>(mut attempt: impl FnMut() -> Option<T>, mut idle: impl FnMut()) -> T {
    let mut pause = Backoff::new();
    loop {
        if let Some(found) = attempt() {
            return found;
        }
        idle();
        pause.wait();
    }
}

struct Backoff {
    started: Instant,
}

impl Backoff {
    const SPIN: Duration = Duration::from_micros(20);
    const LONGEST: Duration = Duration::from_micros(100);

    fn new() -> Backoff {
        Backoff {
            started: Instant::now(),
        }
    }

    fn wait(&mut self) {
        let waited = self.started.elapsed();
        if waited < Self::SPIN {
            std::hint::spin_loop();
        } else {
            std::thread::sleep((waited / 10).min(Self::LONGEST));
        }
    }
}

/// `JOBS`: batch, first index, count, width, then every job's values as bits.
fn encode_chunk(batch: u64, first: usize, jobs: &[Vec<f64>]) -> Vec<u8> {
    let width = jobs.first().map_or(0, Vec::len);
    let mut out = Vec::with_capacity(8 * (4 + jobs.len() * width));
    for word in [batch, first as u64, jobs.len() as u64, width as u64] {
        out.extend_from_slice(&word.to_le_bytes());
    }
    for value in jobs.iter().flatten() {
        out.extend_from_slice(&value.to_bits().to_le_bytes());
    }
    out
}

struct Chunk {
    first: usize,
    jobs: Vec<Vec<f64>>,
}

impl Chunk {
    /// The length of the whole message whose first piece is `head`.
    fn length(head: &[u8]) -> Result<usize, String> {
        let mut reader = Reader(head);
        let _batch = reader.word()?;
        let _first = reader.word()?;
        let count = reader.word()? as usize;
        let width = reader.word()? as usize;
        count
            .checked_mul(width)
            .and_then(|values| values.checked_mul(8))
            .and_then(|bytes| bytes.checked_add(32))
            .ok_or_else(|| format!("a chunk of {count} jobs of {width} values"))
    }

    fn decode(bytes: &[u8]) -> Result<Chunk, String> {
        let mut reader = Reader(bytes);
        let _batch = reader.word()?;
        let first = reader.word()? as usize;
        let count = reader.word()? as usize;
        let width = reader.word()? as usize;
        let jobs = (0..count)
            .map(|_| (0..width).map(|_| reader.value()).collect())
            .collect::<Result<Vec<Vec<f64>>, String>>()?;
        reader.end()?;
        Ok(Chunk { first, jobs })
    }
}

/// `RESULTS`: first index, count, then per job 0 and the values, or 1 and the message.
fn encode_results(first: usize, results: &[Result<Vec<f64>, EvalError>]) -> Vec<u8> {
    let mut out = Vec::new();
    let word = |out: &mut Vec<u8>, w: u64| out.extend_from_slice(&w.to_le_bytes());
    word(&mut out, first as u64);
    word(&mut out, results.len() as u64);
    for result in results {
        match result {
            Ok(values) => {
                word(&mut out, 0);
                word(&mut out, values.len() as u64);
                for v in values {
                    word(&mut out, v.to_bits());
                }
            }
            Err(error) => {
                word(&mut out, 1);
                word(&mut out, error.message.len() as u64);
                out.extend_from_slice(error.message.as_bytes());
            }
        }
    }
    out
}

type Decoded = (usize, Vec<Result<Vec<f64>, EvalError>>);

fn decode_results(bytes: &[u8]) -> Result<Decoded, String> {
    let mut reader = Reader(bytes);
    let first = reader.word()? as usize;
    let count = reader.word()? as usize;
    let results = (0..count)
        .map(|_| {
            let kind = reader.word()?;
            let len = reader.word()? as usize;
            match kind {
                0 => Ok(Ok((0..len)
                    .map(|_| reader.value())
                    .collect::<Result<Vec<f64>, String>>()?)),
                1 => Ok(Err(EvalError {
                    message: String::from_utf8_lossy(reader.bytes(len)?).into_owned(),
                })),
                other => Err(format!("result kind {other}")),
            }
        })
        .collect::<Result<Vec<_>, String>>()?;
    reader.end()?;
    Ok((first, results))
}

struct Reader<'a>(&'a [u8]);

impl<'a> Reader<'a> {
    fn bytes(&mut self, len: usize) -> Result<&'a [u8], String> {
        if self.0.len() < len {
            return Err(format!("{} bytes short", len - self.0.len()));
        }
        let (head, tail) = self.0.split_at(len);
        self.0 = tail;
        Ok(head)
    }

    fn word(&mut self) -> Result<u64, String> {
        let bytes = self.bytes(8)?;
        Ok(u64::from_le_bytes(bytes.try_into().expect("eight bytes")))
    }

    fn value(&mut self) -> Result<f64, String> {
        self.word().map(f64::from_bits)
    }

    fn end(&self) -> Result<(), String> {
        if self.0.is_empty() {
            Ok(())
        } else {
            Err(format!("{} bytes left over", self.0.len()))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunks_and_results_round_trip_bit_for_bit() {
        let jobs = vec![vec![0.1, -0.0, f64::MIN_POSITIVE], vec![1e300, 2.5, -7.0]];
        let message = encode_chunk(3, 40, &jobs);
        assert_eq!(Chunk::length(&message[..32]), Ok(message.len()));
        let chunk = Chunk::decode(&message).expect("decodes");
        assert_eq!(chunk.first, 40);
        let bits = |jobs: &[Vec<f64>]| -> Vec<Vec<u64>> {
            jobs.iter()
                .map(|j| j.iter().map(|v| v.to_bits()).collect())
                .collect()
        };
        assert_eq!(bits(&chunk.jobs), bits(&jobs));
        let results = vec![
            Ok(vec![f64::NAN, 1.0 / 3.0]),
            Err(EvalError {
                message: "fmi2DoStep: diverged".to_owned(),
            }),
        ];
        let (first, back) = decode_results(&encode_results(7, &results)).expect("decodes");
        assert_eq!(first, 7);
        let Ok(values) = &back[0] else {
            panic!("the first is a value")
        };
        assert!(values[0].is_nan());
        assert_eq!(values[1].to_bits(), (1.0f64 / 3.0).to_bits());
        assert_eq!(back[1], results[1]);
        assert!(decode_results(&[1, 2, 3]).is_err());
    }
}
