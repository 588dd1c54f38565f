//! Command-line front end: argument parsing (clap) and one module per subcommand.

pub mod inspect;
pub mod simulate;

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
}

/// Runs the command line and maps any error to a one-paragraph message on stderr.
pub fn main() -> ExitCode {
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
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Inspect(args) => inspect::run(&args),
        Command::Simulate(args) => simulate::run(&args),
    }
}
