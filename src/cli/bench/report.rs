//! The results of one `mfde bench`: `bench.json` (every sample) and `bench.md` (the
//! table, the same one printed on the terminal), with the peers' figures beside mfde's
//! and the ratio peer / mfde (above 1: mfde is faster).

use super::machine::Machine;
use super::peers::{PeerFigures, PipelineFigure};
use super::timing::Measured;
use serde::Serialize;
use std::fmt::Write;

/// Everything one `mfde bench` measured.
#[derive(Clone, Debug, Serialize)]
pub struct BenchReport {
    pub machine: Machine,
    pub settings: Settings,
    pub evaluation: EvaluationFigures,
    pub throughput: ThroughputFigures,
    /// (c) The paper run on one thread.
    pub paper_one_thread: CommandFigures,
    /// (c) The paper run on all threads (`throughput.threads`).
    pub paper_run: CommandFigures,
    /// (e) The master's cost per evaluation of the one-thread paper run.
    pub master: MasterFigures,
    pub monte_carlo: CommandFigures,
    /// Peak RSS of the `mfde bench` process itself (the evaluations of (a) and (b)), MB.
    pub bench_peak_rss_mb: f64,
    /// Peers (i) and (ii); `None` without `--peers`.
    pub peers: Option<PeerFigures>,
    /// Peer (iii), the whole pymoo + fmpy paper run; `None` without `--peers`.
    pub pipelines: Option<PipelineFigures>,
}

/// (e) The one-thread paper run's wall time minus its evaluations replayed alone.
#[derive(Clone, Debug, Serialize)]
pub struct MasterFigures {
    pub evaluations: usize,
    /// The replay of the run's evaluations through the C ABI, wall and CPU, s.
    pub replay_seconds: Measured,
    pub replay_cpu_seconds: Measured,
    /// (run wall - replay wall) / evaluations, per repetition, µs.
    pub us_per_evaluation: Measured,
    /// (run CPU - replay CPU) / evaluations, per repetition, µs: the steadier figure on
    /// a loaded machine.
    pub cpu_us_per_evaluation: Measured,
}

/// Peer (iii): the whole paper run in pymoo + fmpy, serial and on a process pool.
#[derive(Clone, Debug, Serialize)]
pub struct PipelineFigures {
    pub serial: PipelineFigure,
    pub pool: PipelineFigure,
}

#[derive(Clone, Debug, Serialize)]
pub struct Settings {
    pub quick: bool,
    pub repetitions: usize,
    /// Evaluations timed together in one repetition of (a) and (b).
    pub evaluations_per_repetition: usize,
    pub fmu: String,
}

/// (a) One 5 s random-road evaluation of Vehicle5Dof.
#[derive(Clone, Debug, Serialize)]
pub struct EvaluationFigures {
    /// Through mfde's importer and the FMU's C ABI, ms per evaluation.
    pub c_abi_ms: Measured,
    /// `vehicle5dof::model::Simulator` called directly, ms per evaluation.
    pub direct_ms: Measured,
    /// `c_abi / direct - 1` of the medians, %.
    pub c_abi_overhead_percent: f64,
}

/// (b) Evaluations per second through the optimiser's evaluation pool.
#[derive(Clone, Debug, Serialize)]
pub struct ThroughputFigures {
    pub threads: usize,
    pub one_thread_per_second: Measured,
    pub all_threads_per_second: Measured,
}

/// (c), (d) A whole `mfde` command in a child process.
#[derive(Clone, Debug, Serialize)]
pub struct CommandFigures {
    pub command: String,
    pub evaluations: usize,
    pub wall_seconds: Measured,
    /// The child's CPU time, user + system over all its threads: on an idle machine
    /// with `cores` cores the wall time cannot be below `cpu_seconds / cores`.
    pub cpu_seconds: Measured,
    /// The child's own peak RSS (VmHWM at exit), largest over the repetitions, MB.
    pub peak_rss_mb: f64,
}

/// One line of the table.
struct Row {
    figure: String,
    mfde: String,
    peer: String,
    ratio: String,
    target: &'static str,
}

impl BenchReport {
    /// The table as Markdown, with the machine and settings above it.
    pub fn markdown(&self) -> String {
        let m = &self.machine;
        let mut text = format!(
            "mfde bench, {} UTC; {} ({} cores), load average {:.2} at start; {}; mfde {}\n\
             medians of {} repetitions ({} evaluations each for per-evaluation figures){}\n\n\
             | figure | mfde | peer | peer / mfde | target |\n|---|---|---|---|---|\n",
            m.date_utc,
            m.cpu,
            m.cores,
            m.load_average_at_start,
            m.rustc,
            m.mfde,
            self.settings.repetitions,
            self.settings.evaluations_per_repetition,
            if self.settings.quick { ", --quick" } else { "" },
        );
        for row in self.rows() {
            let _ = writeln!(
                text,
                "| {} | {} | {} | {} | {} |",
                row.figure, row.mfde, row.peer, row.ratio, row.target
            );
        }
        text
    }

    fn rows(&self) -> Vec<Row> {
        let peers = self.peers.as_ref();
        let abi = self.evaluation.c_abi_ms.median;
        let all_threads_ms = 1e3 / self.throughput.all_threads_per_second.median;
        let slave_ms = peers.map(|p| p.fmpy_fmu2slave.seconds_per_evaluation * 1e3);
        let simulate_ms = peers.map(|p| p.fmpy_simulate_fmu.seconds_per_evaluation * 1e3);
        let pipelines = self.pipelines.as_ref();
        let serial = pipelines.map(|p| p.serial.wall_seconds.median);
        let pool = pipelines.map(|p| p.pool.wall_seconds.median);
        let threads = self.throughput.threads;
        let monte_carlo_slave = slave_ms.map(|ms| ms * 1e-3 * self.monte_carlo.evaluations as f64);
        let mb = |v: f64| format!("{v:.1} MB");
        vec![
            compared(
                "one evaluation, C ABI, 1 core vs fmpy simulate_fmu (1 ms output)",
                abi,
                simulate_ms,
                ms,
                ">= 100x",
            ),
            compared(
                "one evaluation, C ABI, 1 core vs fmpy FMU2Slave one step",
                abi,
                slave_ms,
                ms,
                "",
            ),
            compared(
                &format!(
                    "one evaluation, all {} threads vs fmpy FMU2Slave one step",
                    self.throughput.threads
                ),
                all_threads_ms,
                slave_ms,
                ms,
                ">= 3x",
            ),
            compared("one evaluation, C ABI, 1 core", abi, None, ms, "<= 0.1 ms"),
            compared(
                "one evaluation, direct Rust call",
                self.evaluation.direct_ms.median,
                None,
                ms,
                "",
            ),
            Row {
                figure: "C ABI overhead over the direct call".to_owned(),
                mfde: format!("{:+.1} %", self.evaluation.c_abi_overhead_percent),
                peer: String::new(),
                ratio: String::new(),
                target: "<= 20 %",
            },
            compared(
                "evaluations per second, 1 thread",
                self.throughput.one_thread_per_second.median,
                None,
                per_second,
                "",
            ),
            compared(
                &format!(
                    "evaluations per second, {} threads",
                    self.throughput.threads
                ),
                self.throughput.all_threads_per_second.median,
                None,
                per_second,
                "",
            ),
            compared(
                &format!(
                    "paper run, {} evaluations, 1 thread (wall) vs pymoo NSGA-II + fmpy, serial",
                    self.paper_one_thread.evaluations
                ),
                self.paper_one_thread.wall_seconds.median,
                serial,
                seconds,
                "<= 1.3 s, >= 2x",
            ),
            compared(
                &format!(
                    "paper run, {threads} threads (wall) vs pymoo NSGA-II + fmpy, {threads}-process pool"
                ),
                self.paper_run.wall_seconds.median,
                pool,
                seconds,
                "<= 0.8 s",
            ),
            compared(
                &format!("paper run, {threads} threads (wall) vs pymoo NSGA-II + fmpy, serial"),
                self.paper_run.wall_seconds.median,
                serial,
                seconds,
                ">= 3.5x",
            ),
            Row {
                figure: format!(
                    "the master's cost per evaluation, wall / CPU: 1-thread paper run minus its \
                     {} evaluations replayed alone ({} / {})",
                    self.master.evaluations,
                    seconds(self.master.replay_seconds.median),
                    seconds(self.master.replay_cpu_seconds.median)
                ),
                mfde: format!(
                    "{:.1} / {:.1} µs",
                    self.master.us_per_evaluation.median, self.master.cpu_us_per_evaluation.median
                ),
                peer: String::new(),
                ratio: String::new(),
                target: "<= 5 µs",
            },
            compared(
                &format!(
                    "Monte Carlo, {} evaluations (wall) vs FMU2Slave 1-core median x N (no waiting)",
                    self.monte_carlo.evaluations
                ),
                self.monte_carlo.wall_seconds.median,
                monte_carlo_slave,
                seconds,
                "",
            ),
            Row {
                figure: format!(
                    "CPU time (user + system): paper run on 1 / {threads} threads / Monte Carlo"
                ),
                mfde: format!(
                    "{} / {} / {}",
                    seconds(self.paper_one_thread.cpu_seconds.median),
                    seconds(self.paper_run.cpu_seconds.median),
                    seconds(self.monte_carlo.cpu_seconds.median)
                ),
                peer: String::new(),
                ratio: String::new(),
                target: "",
            },
            Row {
                figure: "peak RSS: bench process / paper run / Monte Carlo".to_owned(),
                mfde: format!(
                    "{} / {} / {}",
                    mb(self.bench_peak_rss_mb),
                    mb(self.paper_run.peak_rss_mb),
                    mb(self.monte_carlo.peak_rss_mb)
                ),
                peer: String::new(),
                ratio: String::new(),
                target: "<= 100 MB",
            },
        ]
    }
}

fn ms(value: f64) -> String {
    format!("{value:.4} ms")
}

fn per_second(value: f64) -> String {
    format!("{value:.0} /s")
}

fn seconds(value: f64) -> String {
    format!("{value:.2} s")
}

/// A row of a time (smaller is better) beside the peer's, if any.
fn compared(
    figure: &str,
    mfde: f64,
    peer: Option<f64>,
    unit: fn(f64) -> String,
    target: &'static str,
) -> Row {
    Row {
        figure: figure.to_owned(),
        mfde: unit(mfde),
        peer: peer.map(unit).unwrap_or_default(),
        ratio: peer
            .map(|p| format!("{:.1}x", p / mfde))
            .unwrap_or_default(),
        target,
    }
}
