//! Evaluation in child processes (`mfde optimize --isolate`): an FMU that aborts,
//! segfaults or hangs costs one evaluation, not the run.
//!
//! Each worker is a child process (`mfde worker`, hidden) holding one FMU instance in a
//! one-thread [`FmuPool`]. The children open the directory the parent unpacked the FMU
//! into, so none unpacks it again, and a child that is killed or dies leaves no
//! directory behind; the parent removes it when the pool is dropped. Parent and child
//! speak one JSON object per line over the child's stdin and stdout: first
//! `Request::Setup` (the unpacked FMU's directory and the plan by names; the child
//! answers `Reply::Ready`), then one `Request::Job` per evaluation,
//! answered by `Reply::Values` or `Reply::Failed`. Numbers travel as their IEEE-754
//! bits, so results are bit-identical to in-process evaluation. When a child dies during
//! an evaluation, or does not answer within the evaluation timeout (it is then killed),
//! that evaluation fails with the reason and a new child is started for the next one.
//! Jobs are handed out dynamically and results stored at their job's index, so the
//! results do not depend on the number of workers.
//!
//! The children run in a process group of their own, so that a terminal's Ctrl-C (a
//! SIGINT to the foreground process group) stops the run as it does without
//! `--isolate`: the parent finishes the generation, then stops its children. The parent
//! kills its children whenever the pool is dropped; `mfde worker` also ignores SIGINT,
//! SIGTERM and SIGHUP (its parent decides when it ends) and ends itself when its parent
//! is gone (killed, or ended at once by a second Ctrl-C), even in the middle of an
//! evaluation that hangs.

use std::ffi::OsString;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, mpsc};
use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::experiment::pool::{Aggregate, Evaluator, FmuPool, Plan, Probe, Settable};
use crate::fmi::Fmu;
use crate::optim::parallel::indexed_map;
use crate::optim::problem::EvalError;

/// The default of `--eval-timeout`, s.
pub const DEFAULT_EVAL_TIMEOUT_SECONDS: f64 = 60.0;

/// The environment variable that gives a worker its parent's pid, so that it can tell
/// when the parent is gone (it is then reparented) and end itself.
pub const PARENT_PID_ENV: &str = "MFDE_WORKER_PARENT";

/// Why a worker process could not be started or could not serve.
#[derive(Debug, thiserror::Error)]
pub enum IsolateError {
    #[error(
        "cannot start the worker process {program}: {source}; check that the mfde binary is intact"
    )]
    Spawn {
        program: String,
        #[source]
        source: std::io::Error,
    },
    #[error("the worker process did not get ready: {0}")]
    NotReady(String),
    #[error(
        "the worker's input is not a request: {0}; `mfde worker` is started by `mfde optimize --isolate`, not by hand"
    )]
    BadRequest(String),
    #[error("the worker cannot reach its parent: {0}")]
    Io(#[from] std::io::Error),
}

/// The plan by names, resolved again in the child (or another MPI rank) against the
/// same FMU.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct PlanByName {
    fixed: Vec<(String, u64)>,
    pub(crate) inputs: Vec<String>,
    /// Name, aggregate and reference samples (as bits) of each probe.
    probes: Vec<(String, Aggregate, Option<Vec<u64>>)>,
    start_time: u64,
    stop_time: u64,
    step: u64,
}

impl PlanByName {
    pub(crate) fn of(plan: &Plan) -> PlanByName {
        PlanByName {
            fixed: plan
                .fixed
                .iter()
                .map(|(s, v)| (s.name.clone(), v.to_bits()))
                .collect(),
            inputs: plan.inputs.iter().map(|s| s.name.clone()).collect(),
            probes: plan
                .probes
                .iter()
                .map(|p| {
                    let samples = p.reference_samples.as_deref();
                    let bits = samples.map(|r| r.iter().map(|v| v.to_bits()).collect());
                    (p.name.clone(), p.aggregate, bits)
                })
                .collect(),
            start_time: plan.start_time.to_bits(),
            stop_time: plan.stop_time.to_bits(),
            step: plan.step.to_bits(),
        }
    }

    pub(crate) fn resolve(&self, fmu: &Fmu) -> Result<Plan, String> {
        let model = fmu.model_description();
        let settable = |name: &str| Settable::parameter(model, name).map_err(|e| e.to_string());
        Ok(Plan {
            fixed: self
                .fixed
                .iter()
                .map(|(name, bits)| Ok((settable(name)?, f64::from_bits(*bits))))
                .collect::<Result<_, String>>()?,
            inputs: self
                .inputs
                .iter()
                .map(|n| settable(n))
                .collect::<Result<_, _>>()?,
            probes: self
                .probes
                .iter()
                .map(|(name, aggregate, bits)| {
                    let mut probe =
                        Probe::output(model, name, *aggregate).map_err(|e| e.to_string())?;
                    probe.reference_samples = bits
                        .as_ref()
                        .map(|bits| bits.iter().map(|b| f64::from_bits(*b)).collect());
                    Ok::<_, String>(probe)
                })
                .collect::<Result<_, _>>()?,
            start_time: f64::from_bits(self.start_time),
            stop_time: f64::from_bits(self.stop_time),
            step: f64::from_bits(self.step),
        })
    }
}

/// Parent to child.
#[derive(Debug, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Request {
    Setup {
        /// The directory the parent unpacked the FMU in.
        fmu: PathBuf,
        plan: PlanByName,
    },
    /// One value per plan input, as bits.
    Job(Vec<u64>),
}

/// Child to parent.
#[derive(Debug, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Reply {
    Ready,
    /// The setup failed; the child exits.
    Unusable(String),
    /// One value per plan probe, as bits.
    Values(Vec<u64>),
    Failed(String),
}

fn to_line<T: Serialize>(message: &T) -> String {
    let mut line = serde_json::to_string(message).expect("protocol messages serialize");
    line.push('\n');
    line
}

/// `mfde worker`: serves one parent over stdin/stdout until stdin closes.
pub fn run_worker() -> Result<(), IsolateError> {
    let stdin = std::io::stdin().lock();
    let mut stdout = std::io::stdout().lock();
    let mut lines = stdin.lines();
    let parse = |line: std::io::Result<String>| -> Result<Request, IsolateError> {
        serde_json::from_str(&line?).map_err(|e| IsolateError::BadRequest(e.to_string()))
    };
    let Some(first) = lines.next() else {
        return Ok(());
    };
    let Request::Setup { fmu, plan } = parse(first)? else {
        return Err(IsolateError::BadRequest(
            "the first request must be the setup".to_owned(),
        ));
    };
    let pool = match setup(&fmu, &plan) {
        Ok(pool) => pool,
        Err(message) => {
            stdout.write_all(to_line(&Reply::Unusable(message)).as_bytes())?;
            return Ok(());
        }
    };
    stdout.write_all(to_line(&Reply::Ready).as_bytes())?;
    stdout.flush()?;
    for line in lines {
        let Request::Job(bits) = parse(line)? else {
            return Err(IsolateError::BadRequest("setup sent twice".to_owned()));
        };
        let job: Vec<f64> = bits.into_iter().map(f64::from_bits).collect();
        let reply = match pool.evaluate_jobs(&[job]).pop() {
            Some(Ok(values)) => Reply::Values(values.into_iter().map(f64::to_bits).collect()),
            Some(Err(error)) => Reply::Failed(error.message),
            None => Reply::Failed("the pool returned no result".to_owned()),
        };
        stdout.write_all(to_line(&reply).as_bytes())?;
        stdout.flush()?;
    }
    Ok(())
}

fn setup(fmu: &Path, plan: &PlanByName) -> Result<FmuPool, String> {
    let fmu = Fmu::open(fmu).map_err(|e| e.to_string())?;
    let plan = plan.resolve(&fmu)?;
    FmuPool::new(&fmu, plan, 1).map_err(|e| e.to_string())
}

/// How to start a worker: the mfde binary and `worker` (tests pass `CARGO_BIN_EXE_mfde`).
#[derive(Clone, Debug)]
pub struct WorkerCommand {
    pub program: PathBuf,
    pub arguments: Vec<OsString>,
}

impl WorkerCommand {
    /// This very executable, run as `<exe> worker`.
    pub fn current_exe() -> std::io::Result<WorkerCommand> {
        Ok(WorkerCommand {
            program: std::env::current_exe()?,
            arguments: vec!["worker".into()],
        })
    }
}

/// One live child and the lines it has written.
struct Worker {
    child: Child,
    stdin: ChildStdin,
    replies: mpsc::Receiver<String>,
}

impl Worker {
    fn spawn(
        command: &WorkerCommand,
        setup: &str,
        timeout: Duration,
    ) -> Result<Worker, IsolateError> {
        let mut child = Command::new(&command.program);
        child
            .args(&command.arguments)
            .env(PARENT_PID_ENV, std::process::id().to_string())
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit());
        // In a process group of its own: a terminal's Ctrl-C (SIGINT to the foreground
        // group) reaches the parent only, which finishes the generation with its
        // children, then stops them; children killed by it would count as failed
        // evaluations. The parent stops its children when it ends (`Drop`), and a child
        // whose parent dies ends itself (`mfde worker` watches its parent).
        #[cfg(unix)]
        std::os::unix::process::CommandExt::process_group(&mut child, 0);
        let mut child = child.spawn().map_err(|source| IsolateError::Spawn {
            program: command.program.display().to_string(),
            source,
        })?;
        let stdin = child.stdin.take().expect("stdin is piped");
        let stdout = child.stdout.take().expect("stdout is piped");
        let (sender, replies) = mpsc::channel();
        // A reader thread turns the blocking pipe into a channel with a receive timeout;
        // it ends when the child's stdout closes.
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                if sender.send(line).is_err() {
                    break;
                }
            }
        });
        let mut worker = Worker {
            child,
            stdin,
            replies,
        };
        match worker.exchange(setup, timeout) {
            Ok(Reply::Ready) => Ok(worker),
            Ok(Reply::Unusable(message)) => Err(IsolateError::NotReady(message)),
            Ok(other) => Err(IsolateError::NotReady(format!(
                "unexpected reply {other:?}"
            ))),
            Err(failure) => Err(IsolateError::NotReady(failure.describe(timeout))),
        }
    }

    /// Sends one request line and waits for the reply.
    fn exchange(&mut self, line: &str, timeout: Duration) -> Result<Reply, Failure> {
        if self
            .stdin
            .write_all(line.as_bytes())
            .and_then(|()| self.stdin.flush())
            .is_err()
        {
            return Err(Failure::Died(self.exit_status()));
        }
        match self.replies.recv_timeout(timeout) {
            Ok(text) => serde_json::from_str(&text)
                .map_err(|e| Failure::Garbled(format!("{e} in {text:?}"))),
            Err(mpsc::RecvTimeoutError::Timeout) => Err(Failure::TimedOut),
            Err(mpsc::RecvTimeoutError::Disconnected) => Err(Failure::Died(self.exit_status())),
        }
    }

    fn exit_status(&mut self) -> String {
        match self.child.wait() {
            Ok(status) => status.to_string(),
            Err(e) => format!("unknown status ({e})"),
        }
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Why a child gave no answer.
enum Failure {
    Died(String),
    TimedOut,
    Garbled(String),
}

impl Failure {
    fn describe(&self, timeout: Duration) -> String {
        match self {
            Failure::Died(status) => format!(
                "the worker process died during the evaluation ({status}): the FMU crashed or aborted; a new worker was started"
            ),
            Failure::TimedOut => format!(
                "the evaluation did not finish within {} s (--eval-timeout): the worker process was killed and a new one started",
                timeout.as_secs_f64()
            ),
            Failure::Garbled(detail) => format!(
                "the worker process answered garbage ({detail}); it was killed and a new one started"
            ),
        }
    }
}

type JobResult = Result<Vec<f64>, EvalError>;

/// Evaluates jobs in child processes; see the module documentation.
pub struct IsolatedPool {
    command: WorkerCommand,
    setup: String,
    width: usize,
    timeout: Duration,
    /// One slot per worker; `None` until started, and after its child was lost. One
    /// batch at a time takes them all.
    workers: Mutex<Vec<Option<Worker>>>,
    count: usize,
    lost: AtomicUsize,
    /// The opened FMU, whose unpacked directory the children use. Declared after
    /// `workers`, so the children are stopped before the directory is removed.
    _fmu: Fmu,
}

impl std::fmt::Debug for IsolatedPool {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("IsolatedPool")
            .field("workers", &self.count)
            .field("timeout", &self.timeout)
            .finish()
    }
}

impl IsolatedPool {
    /// Starts `workers` children (0 = all cores) for `fmu` and `plan`; fails if the first
    /// cannot get ready (a broken FMU or plan is reported here, not per evaluation).
    /// The pool keeps `fmu` (a cheap clone) open, so its unpacked directory lives as
    /// long as the children that use it.
    pub fn new(
        fmu: &Fmu,
        plan: &Plan,
        workers: usize,
        timeout: Duration,
        command: WorkerCommand,
    ) -> Result<IsolatedPool, IsolateError> {
        let setup = to_line(&Request::Setup {
            fmu: std::path::absolute(fmu.root())?,
            plan: PlanByName::of(plan),
        });
        let count = crate::experiment::pool::resolve_threads(workers);
        let pool = IsolatedPool {
            command,
            setup,
            width: plan.inputs.len(),
            timeout,
            workers: Mutex::new((0..count).map(|_| None).collect()),
            count,
            lost: AtomicUsize::new(0),
            _fmu: fmu.clone(),
        };
        let first = Worker::spawn(&pool.command, &pool.setup, timeout)?;
        pool.workers.lock().expect("no worker panicked yet")[0] = Some(first);
        Ok(pool)
    }

    /// How many children were lost (died or killed) so far.
    pub fn lost_workers(&self) -> usize {
        self.lost.load(Ordering::Relaxed)
    }

    fn evaluate_on(&self, slot: &mut Option<Worker>, job: &[f64]) -> Result<Vec<f64>, EvalError> {
        let failed = |message: String| Err(EvalError { message });
        if job.len() != self.width {
            return failed(format!(
                "a job needs {} values, got {}",
                self.width,
                job.len()
            ));
        }
        if slot.is_none() {
            match Worker::spawn(&self.command, &self.setup, self.timeout) {
                Ok(worker) => *slot = Some(worker),
                Err(error) => return failed(error.to_string()),
            }
        }
        let worker = slot.as_mut().expect("started above");
        let request = to_line(&Request::Job(job.iter().map(|v| v.to_bits()).collect()));
        match worker.exchange(&request, self.timeout) {
            Ok(Reply::Values(bits)) => Ok(bits.into_iter().map(f64::from_bits).collect()),
            Ok(Reply::Failed(message)) => failed(message),
            Ok(other) => {
                self.lose(slot);
                failed(Failure::Garbled(format!("{other:?}")).describe(self.timeout))
            }
            Err(failure) => {
                self.lose(slot);
                failed(failure.describe(self.timeout))
            }
        }
    }

    /// Drops (kills) the child in `slot`; the next evaluation there starts a new one.
    fn lose(&self, slot: &mut Option<Worker>) {
        *slot = None;
        self.lost.fetch_add(1, Ordering::Relaxed);
    }
}

impl Evaluator for IsolatedPool {
    fn evaluate(&self, jobs: &[Vec<f64>]) -> Vec<JobResult> {
        let mut slots = self.workers.lock().unwrap_or_else(|p| p.into_inner());
        indexed_map(&mut slots, jobs, |slot, _, job| self.evaluate_on(slot, job))
    }

    fn threads(&self) -> usize {
        self.count
    }
}
