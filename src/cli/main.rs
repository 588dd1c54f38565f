//! The `mfde` command line: argument parsing (clap), one module per subcommand, and
//! what only a terminal program needs (progress output, Ctrl-C, the TUI bridge, the
//! speed benchmarks). All the work is done by the `mfde` library; this crate turns
//! arguments into calls and errors into a one-paragraph message and a non-zero exit
//! code, never a backtrace.

mod bench;
mod bench_suite;
mod decide;
mod distributed;
mod holdout;
mod inspect;
mod interrupt;
mod montecarlo;
mod optimize;
mod paper;
mod progress;
mod response;
mod session;
mod simulate;
mod tui;
mod tui_bridge;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Debug, Parser)]
#[command(
    name = "mfde",
    version,
    about = "Fuzzy-adaptive multi-objective differential evolution over FMI 2.0 FMUs"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Show an FMU's model description: capabilities, default experiment, variables.
    Inspect(inspect::InspectArgs),
    /// Simulate an FMI 2.0 Co-Simulation FMU and write the result as CSV.
    Simulate(simulate::SimulateArgs),
    /// Optimise an FMU (a preset or a TOML config) or a benchmark problem headless; write
    /// the run directory (front.csv, history.csv, population.csv, run.json, plots,
    /// checkpoints).
    Optimize(optimize::OptimizeArgs),
    /// Run every algorithm on the benchmark problems over many seeds; write suite.csv and
    /// suite.md (medians and IQRs of HV and IGD beside pymoo 0.6.2's).
    BenchSuite(bench_suite::BenchSuiteArgs),
    /// Measure mfde's speed on Vehicle5Dof (per evaluation, throughput, the paper run, the
    /// Monte Carlo, peak memory), optionally beside fmpy and pymoo; write bench.json/.md.
    Bench(bench::command::BenchArgs),
    /// Choose one design of a run's feasible first front (or of a CSV front) by a
    /// decision method: normalised-sum, asf, pseudo-weights, knee, compromise (see
    /// docs/DECIDE.md); print it as a table or as JSON.
    Decide(decide::DecideArgs),
    /// Drive designs (a CSV with a `point` column) over random roads 1..=N; write
    /// per-road extremes, summary statistics, pairwise dominance fractions and a figure.
    Montecarlo(montecarlo::MonteCarloArgs),
    /// Validate run directories' trade-off designs and literature points on held-out
    /// random roads (default 1001..=2000): per-road peaks, mean, sd and 95 % quantile,
    /// dominance fractions, the standard error against the number of roads, a figure.
    Holdout(holdout::HoldoutArgs),
    /// Time series of designs (name=value pairs or literature points) on the double bump
    /// or a random road; write response.csv and response.svg.
    Response(response::ResponseArgs),
    /// The paper's experiments end to end: the five preset runs, the literature points
    /// on the same road, dominance verdicts, Monte Carlo, double bump, report.md.
    Paper(paper::PaperArgs),
    /// Run the optimisation with the terminal UI: live fronts, fuzzy F, progress, designs.
    Tui(tui::TuiArgs),
    /// Serve evaluations to a parent `mfde optimize --isolate` over stdin/stdout.
    #[command(hide = true)]
    Worker,
}

/// Runs the command line and maps any error to a one-paragraph message on stderr.
fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    let outcome = run(cli);
    crate::bench::memory::report_peak_if_asked();
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.is::<interrupt::Interrupted>() => {
            ExitCode::from(interrupt::INTERRUPTED_EXIT_CODE as u8)
        }
        Err(e) => {
            eprintln!("error: {}", user_message(&e));
            ExitCode::FAILURE
        }
    }
}

/// An error and its causes on one line, as `{:#}` prints them, but with each cause
/// once: an error whose message already quotes its source (`"cannot open {path}:
/// {source}"`, with `source` also its `Error::source`) would otherwise print it twice.
fn user_message(error: &anyhow::Error) -> String {
    let mut message = String::new();
    for cause in error.chain() {
        let text = cause.to_string();
        if message.contains(&text) {
            continue;
        }
        if !message.is_empty() {
            message.push_str(": ");
        }
        message.push_str(&text);
    }
    message
}

fn run(cli: Cli) -> anyhow::Result<()> {
    let requested = match &cli.command {
        Command::Optimize(args) => args.run.distributed,
        Command::Montecarlo(args) => args.distributed,
        Command::Paper(args) => args.distributed,
        _ => None,
    };
    // Ranks 1..N of an MPI job evaluate for rank 0 and run nothing of the command.
    let cluster = match distributed::start(requested)? {
        distributed::Role::Alone => None,
        distributed::Role::Root(cluster) => Some(cluster),
        distributed::Role::Served => return Ok(()),
    };
    let cluster = cluster.as_ref();
    match cli.command {
        Command::Inspect(args) => inspect::run(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::Optimize(args) => optimize::run(args, cluster),
        Command::BenchSuite(args) => bench_suite::run(args),
        Command::Bench(args) => bench::command::run(&args),
        Command::Decide(args) => decide::run(&args),
        Command::Montecarlo(args) => montecarlo::run(&args, cluster),
        Command::Holdout(args) => holdout::run(&args),
        Command::Response(args) => response::run(&args),
        Command::Paper(args) => paper::run(&args, cluster),
        Command::Tui(args) => tui::run(args),
        Command::Worker => {
            interrupt::serve_parent();
            Ok(mfde::experiment::isolate::run_worker()?)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::user_message;

    #[derive(Debug, thiserror::Error)]
    #[error("cannot open the FMU {path}: {source}; pass --fmu")]
    struct Quoting {
        path: &'static str,
        source: std::io::Error,
    }

    #[test]
    fn a_cause_the_message_already_quotes_is_printed_once() {
        let source = std::io::Error::new(std::io::ErrorKind::NotFound, "no such file");
        let error = anyhow::Error::new(Quoting {
            path: "a.fmu",
            source,
        });
        assert_eq!(
            user_message(&error),
            "cannot open the FMU a.fmu: no such file; pass --fmu"
        );
        // A context that does not quote its cause still gets it appended.
        let error = error.context("benchmarking");
        assert_eq!(
            user_message(&error),
            "benchmarking: cannot open the FMU a.fmu: no such file; pass --fmu"
        );
        assert_eq!(
            user_message(&anyhow::anyhow!("plain")),
            format!("{:#}", anyhow::anyhow!("plain"))
        );
    }
}
