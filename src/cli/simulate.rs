//! `mfde simulate`: run an FMU like fmpy's `simulate_fmu` and write the result as CSV
//! (fmpy's `write_csv` layout) to a file, or to stdout when `--output` is not given.

use anyhow::Context;
use mfde::experiment::output::write_atomically_with;
use mfde::fmi::FmuLogging;
use mfde::fmi::simulation::{InputSignals, SimulationSettings, parse_start_value, simulate_to_csv};
use std::io::Write;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// The FMU (.fmu file or extracted directory).
    pub fmu: PathBuf,
    /// Start time in s [default: the model's DefaultExperiment, else 0].
    #[arg(long)]
    pub start_time: Option<f64>,
    /// Stop time in s [default: the model's DefaultExperiment, else start + 1].
    #[arg(long)]
    pub stop_time: Option<f64>,
    /// Communication and output interval in s [default: DefaultExperiment stepSize,
    /// else (stop - start) / 500].
    #[arg(long)]
    pub output_interval: Option<f64>,
    /// Relative tolerance for fmi2SetupExperiment [default: DefaultExperiment's].
    #[arg(long)]
    pub tolerance: Option<f64>,
    /// Start value NAME=VALUE, typed by the variable (enumerations: number or item
    /// name). Repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub start_values: Vec<String>,
    /// CSV of input signals: first column time, then one column per input name.
    #[arg(long)]
    pub input: Option<PathBuf>,
    /// Pass input slopes with fmi2SetRealInputDerivatives (FMU must declare
    /// canInterpolateInputs).
    #[arg(long)]
    pub input_derivatives: bool,
    /// Comma-separated variables to record [default: all outputs].
    #[arg(long, value_delimiter = ',')]
    pub output_variables: Option<Vec<String>>,
    /// Result CSV path [default: stdout].
    #[arg(long)]
    pub output: Option<PathBuf>,
    /// Let the FMU log every category (debug traces too) and print its log to stderr
    /// [default: only its warnings and errors, from the standard logStatus* categories].
    #[arg(long)]
    pub debug_logging: bool,
}

pub fn run(args: &SimulateArgs) -> anyhow::Result<()> {
    let fmu = crate::session::open_fmu(&args.fmu)?;
    let model = fmu.model_description();
    let start_values = args
        .start_values
        .iter()
        .map(|assignment| parse_start_value(model, assignment))
        .collect::<Result<Vec<_>, _>>()?;
    let input = args
        .input
        .as_deref()
        .map(|path| InputSignals::from_csv(model, path))
        .transpose()?;
    let settings = SimulationSettings {
        start_time: args.start_time,
        stop_time: args.stop_time,
        output_interval: args.output_interval,
        tolerance: args.tolerance,
        start_values,
        input,
        output_variables: args.output_variables.clone(),
        set_input_derivatives: args.input_derivatives,
        logging: if args.debug_logging {
            FmuLogging::All
        } else {
            FmuLogging::Status
        },
    };
    let failed = || format!("simulation of {} failed", args.fmu.display());
    // The CSV is written while the simulation runs; a file appears only when it is
    // complete.
    let result = match &args.output {
        Some(path) => write_atomically_with(path, |out| {
            simulate_to_csv(fmu, &settings, out).with_context(failed)
        })?,
        None => {
            let mut stdout = std::io::BufWriter::new(std::io::stdout().lock());
            let result = simulate_to_csv(fmu, &settings, &mut stdout).with_context(failed)?;
            stdout.flush()?;
            result
        }
    };
    if args.debug_logging {
        for message in &result.log {
            eprintln!("fmu: {message}");
        }
    } else {
        for warning in &result.warnings {
            eprintln!("warning: {warning}");
        }
    }
    Ok(())
}
