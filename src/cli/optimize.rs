//! `mfde optimize`: one headless optimisation run, of an FMU (a built-in `--preset` or a
//! `--config` file) or of a benchmark `--problem`, writing its run directory
//! ([`mfde::experiment::run_dir`]). `--print-config` prints a preset's TOML, `--resume`
//! continues a run from its checkpoint, `--improve-on DESIGN` searches only for designs
//! that dominate a baseline and ends by saying what they gain (`docs/DECIDE.md`).
//!
//! The run goes through the library's one driver, with the run directory, the progress
//! output and, with `--events`, the event stream as its observers. Ctrl-C stops after
//! the current generation, writes the results and a checkpoint, says where, and exits
//! with code 130; `--resume <dir>` then ends with the same results as an uninterrupted
//! run.

use std::path::PathBuf;

use clap::{ArgGroup, Args};

use mfde::experiment::baseline::{BaselineRecord, summarize};
use mfde::experiment::presets::preset;
use mfde::experiment::run_dir::files;
use mfde::optim::observer::{Ending, FailedStart, Finish, Observer, StopReason};

use crate::distributed::Cluster;
use crate::interrupt::{Interrupted, stop_flag};
use crate::progress::Progress;
use crate::session::{Plan, RunArgs, Target, failed_start_error};

/// Arguments of `mfde optimize`.
#[derive(Debug, Args)]
#[command(group(
    ArgGroup::new("source")
        .required(true)
        .args(["problem", "preset", "config", "resume", "print_config"])
))]
pub struct OptimizeArgs {
    #[command(flatten)]
    pub run: RunArgs,
    /// Print a preset's TOML configuration and exit.
    #[arg(long, value_name = "PRESET")]
    pub print_config: Option<String>,
    /// No progress output.
    #[arg(long)]
    pub quiet: bool,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR", required_unless_present_any = ["print_config", "resume"])]
    pub out: Option<PathBuf>,
}

/// Runs `mfde optimize`; a run stopped by Ctrl-C returns [`Interrupted`] once its files
/// are written, so that the process exits with code 130 after every FMU instance,
/// temporary directory and MPI rank is released.
pub fn run(args: OptimizeArgs, cluster: Option<&Cluster>) -> anyhow::Result<()> {
    if let Some(name) = &args.print_config {
        print!("{}", preset(name)?);
        return Ok(());
    }
    let finish = run_session(&args, cluster)?;
    match finish.ending {
        Ending::Stopped {
            reason: StopReason::Signal,
            ..
        } => Err(Interrupted.into()),
        _ => Ok(()),
    }
}

fn run_session(args: &OptimizeArgs, cluster: Option<&Cluster>) -> anyhow::Result<Finish> {
    let plan = Plan::from_args(
        &args.run,
        args.out.as_deref(),
        None,
        &|_, _| PathBuf::new(),
        stop_flag(),
    )?;
    let open = plan.open(cluster)?;
    let baseline = plan.baseline(&open)?;
    let target = Target::new(&open, baseline.as_ref());
    let (mut driver, mut dir, mut events) = plan.start(&target)?;
    let runner = driver.runner();
    let mut progress = Progress::new(runner.config().generations, runner.generation(), args.quiet);
    let mut failed_start = FailedStart::default();
    let mut observers: Vec<&mut dyn Observer> = vec![&mut dir, &mut progress, &mut failed_start];
    if let Some(events) = events.as_mut() {
        observers.push(events);
    }
    let finish = driver.run(&mut observers)?;
    if let Some(evaluations) = failed_start.tripped() {
        return Err(failed_start_error(&open, evaluations, &plan.out));
    }
    report(&driver, &plan, &finish);
    match &baseline {
        // Its bounds are constraints too: the report on them replaces the warning.
        Some(baseline) => {
            report_improvements(
                open.problem(),
                baseline,
                driver.runner().population(),
                &plan.out,
            );
        }
        None => report_feasibility(driver.runner(), &plan.out),
    }
    Ok(finish)
}

fn report(driver: &mfde::optim::driver::Driver<'_>, plan: &Plan, finish: &Finish) {
    let out = plan.out.display();
    let snapshot = driver.runner().snapshot();
    match finish.ending {
        Ending::Finished { generation } => {
            let failures = if snapshot.failed_evaluations > 0 {
                format!(", {} failed evaluations", snapshot.failed_evaluations)
            } else {
                String::new()
            };
            let hv = snapshot
                .hypervolume
                .map_or_else(String::new, |hv| format!(", HV {hv:.6}"));
            println!(
                "{} on {}: {generation} generations, {} evaluations{failures}{hv}, {:.2} s; results in {out}",
                driver.runner().config().algorithm.name(),
                driver.runner().problem().name(),
                snapshot.evaluations,
                finish.run_time.as_secs_f64(),
            );
        }
        Ending::Stopped { generation, .. } => eprintln!(
            "{} after generation {generation}: results and checkpoint written to {out}; continue with `mfde optimize --resume {out}`",
            finish.ending.name(),
        ),
    }
}

/// What the run found against its `--improve-on` baseline: how many designs dominate
/// it and the best gain per objective, or, if none does, the closest design.
fn report_improvements(
    problem: &dyn mfde::optim::problem::Problem,
    baseline: &BaselineRecord,
    population: &[mfde::optim::population::Individual],
    out: &std::path::Path,
) {
    let (summary, _) = summarize(problem, baseline, population);
    let listed = |pairs: &[(String, f64)], unit: &str| {
        pairs
            .iter()
            .map(|(name, value)| format!("{name} {value:+.2}{unit}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let label = &baseline.label;
    match &summary.closest {
        None if summary.dominating > 0 => println!(
            "{} dominate{} the baseline `{label}`; best gain per objective: {}; in {}",
            match summary.dominating {
                1 => "1 design".to_owned(),
                n => format!("{n} designs"),
            },
            if summary.dominating == 1 { "s" } else { "" },
            listed(&summary.best_gain_percent, " %"),
            out.join(files::IMPROVEMENTS).display()
        ),
        Some(closest) => println!(
            "no design found dominates the baseline `{label}`. The closest{} falls short by epsilon = {:.6} (gain per objective: {}); it is in {}. Run longer, or improve on another design",
            if closest.feasible {
                ""
            } else {
                " (which breaks the configuration's constraints)"
            },
            closest.epsilon,
            listed(&closest.gain_percent, " %"),
            out.join(files::RUN).display()
        ),
        None => println!(
            "no design was evaluated successfully, so none improves on the baseline `{label}`"
        ),
    }
}

/// Says plainly when no design meets every constraint, and which comes closest.
fn report_feasibility(runner: &mfde::optim::run::Runner<'_>, out: &std::path::Path) {
    use mfde::optim::population::{Feasibility, feasibility};
    let problem = runner.problem();
    if problem.n_constraints() == 0 {
        return;
    }
    if let Feasibility::Infeasible(least) = feasibility(runner.population()) {
        let design: Vec<String> = problem
            .variable_names()
            .iter()
            .zip(&least.x)
            .map(|(name, value)| format!("{name} = {value}"))
            .collect();
        eprintln!(
            "warning: no design of the final population meets every constraint. The least violating one (total violation {:.4}: {}) is in {}; relax the limits, widen the design bounds or run longer",
            least.violation,
            design.join(", "),
            out.join("tradeoff.json").display()
        );
    }
}
