//! `mfde tui`: the optimisation with the terminal UI open. The run is the same as
//! `mfde optimize`'s (the same options, run directory, checkpoints and `--resume`),
//! driven on a worker thread ([`crate::tui_bridge::worker`]) with the TUI as one more
//! observer; the UI owns the main thread and the terminal, time responses are
//! simulated on a third thread.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, sync_channel};
use std::thread;

use anyhow::Context;
use clap::Args;

use mfde::experiment::plots::{NamedPoint, write_front_plot};
use mfde::experiment::run_dir::{front_plot, write_front};
use mfde::experiment::tradeoff::tradeoff_point;
use mfde::optim::observer::{FailedStart, Observer};
use mfde::optim::population::{Individual, first_front};
use mfde::optim::problem::Problem;
use mfde::paper::literature::literature_points as published_points;

use crate::interrupt::stop_flag;
use crate::session::{OpenProblem, Plan, RunArgs, Target, failed_start_error};
use crate::tui_bridge::convert;
use crate::tui_bridge::response::{self, ResponseSetup};
use crate::tui_bridge::worker::{self, Channels, Exporter, SNAPSHOT_CHANNEL_CAPACITY};

/// The preset `mfde tui` opens without `--preset`, `--config`, `--problem` or `--resume`.
pub const DEFAULT_PRESET: &str = "paper-5obj";

/// Arguments of `mfde tui`.
#[derive(Debug, Args)]
pub struct TuiArgs {
    #[command(flatten)]
    pub run: RunArgs,
    /// Run directory (default: runs/tui-<preset or problem>-seed<seed>; with --resume,
    /// the resumed directory).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// Runs `mfde tui`.
pub fn run(args: TuiArgs) -> anyhow::Result<()> {
    let plan = Plan::from_args(
        &args.run,
        args.out.as_deref(),
        Some(DEFAULT_PRESET),
        &|name, seed| Path::new("runs").join(format!("tui-{name}-seed{seed}")),
        stop_flag(),
    )?;
    // Before the FMU is opened and the run directory claimed: a new run removes the
    // earlier run's files, which must survive a start that cannot show anything.
    require_a_terminal()?;
    let open = plan.open(None)?;
    let baseline = plan.baseline(&open)?;
    let target = Target::new(&open, baseline.as_ref());
    let problem = target.problem();
    let designs = convert::literature_designs(published_points(), &problem.variable_names());
    let literature = convert::literature_points(problem, designs);
    let mut info = convert::problem_info(problem, literature.clone());
    let responses = response_setup(&open);
    let (mut driver, mut dir, mut events) = plan.start(&target)?;
    // Known once the initial population is evaluated, when the run derives it.
    info.hypervolume_reference =
        convert::hypervolume_reference(driver.runner().config(), &problem.maximized());
    let app = mfde_tui::App::new(info).with_decider(convert::decider(problem.maximized()));
    let mut exporter = TuiExporter {
        dir: plan.out.clone(),
        title: plan.name.clone(),
        literature,
        exports: 0,
    };

    let (events_tx, ui_events) = sync_channel(SNAPSHOT_CHANNEL_CAPACITY);
    let (actions, actions_rx) = channel();
    let (responses_tx, responses_rx) = channel();
    let responder = response::spawn(responses, responses_rx, events_tx.clone())
        .context("cannot start the time-response thread")?;
    let channels = Channels {
        actions: actions_rx,
        events: events_tx,
        responses: responses_tx,
    };
    let mut failed_start = FailedStart::default();
    let (ui, finish) = thread::scope(|scope| {
        let optimiser = thread::Builder::new()
            .name("mfde-optimiser".into())
            .spawn_scoped(scope, || {
                let mut observers: Vec<&mut dyn Observer> = vec![&mut dir, &mut failed_start];
                if let Some(events) = events.as_mut() {
                    observers.push(events);
                }
                let finish = worker::run(
                    &mut driver,
                    &mut observers,
                    &plan.out,
                    &mut exporter,
                    convert::trade_off_index,
                    &channels,
                );
                drop(channels);
                finish
            })
            .context("cannot start the optimisation thread")?;
        let ui = mfde_tui::run_terminal(app, ui_events, actions);
        let finish = optimiser
            .join()
            .map_err(|_| anyhow::anyhow!("the optimisation thread panicked"))?;
        anyhow::Ok((ui, finish))
    })?;
    // The UI and the worker are gone, so the response thread's channels are closed.
    let _ = responder.join();
    ui.context("the terminal UI failed")?;
    let finish = finish?;
    if let Some(evaluations) = failed_start.tripped() {
        return Err(failed_start_error(&open, evaluations, &plan.out));
    }
    let out = plan.out.display();
    match finish.ending.name() {
        "finished" => println!("results in {out}"),
        ending => println!(
            "{ending} after generation {}: results in {out} with a checkpoint; continue with `mfde tui --resume {out}`",
            finish.ending.generation()
        ),
    }
    Ok(())
}

/// The terminal UI reads keys from standard input and draws on standard output, so
/// both must be a terminal; else the error says which is not and what runs headless.
fn require_a_terminal() -> anyhow::Result<()> {
    let redirected: Vec<&str> = [
        ("standard input", std::io::stdin().is_terminal()),
        ("standard output", std::io::stdout().is_terminal()),
    ]
    .into_iter()
    .filter(|(_, terminal)| !terminal)
    .map(|(name, _)| name)
    .collect();
    if redirected.is_empty() {
        return Ok(());
    }
    anyhow::bail!(
        "mfde tui needs a terminal, but its {} {} not one (redirected or piped); nothing was started and the run directory was not touched. Run it in a terminal, or run the same options headless with `mfde optimize` (with --out; --resume works the same)",
        redirected.join(" and "),
        if redirected.len() == 1 { "is" } else { "are" }
    )
}

/// How the Design panel simulates a design: the FMU, the evaluation plan's fixed
/// start values (e.g. `road_seed`), the design variables and the horizon. `None` for a
/// benchmark, which has no time response.
fn response_setup(open: &OpenProblem) -> Option<ResponseSetup> {
    let OpenProblem::Fmu { problem, fmu, .. } = open else {
        return None;
    };
    let spec = problem.spec();
    Some(ResponseSetup {
        fmu: fmu.clone(),
        base: spec.plan.fixed.clone(),
        variable_names: spec.design.iter().map(|d| d.name.clone()).collect(),
        interval: (spec.plan.start_time, spec.plan.stop_time),
    })
}

/// Writes the snapshots the user exports, next to the run's files.
struct TuiExporter {
    dir: PathBuf,
    title: String,
    /// The published designs as evaluated for the UI, for the exported plots.
    literature: Vec<mfde_tui::LiteraturePoint>,
    exports: usize,
}

impl Exporter for TuiExporter {
    /// `export-NN-genG.csv` (the population as in front.csv) and, with two objectives
    /// or more, `export-NN-genG.svg`.
    fn export(
        &mut self,
        problem: &dyn Problem,
        population: &[Individual],
        generation: usize,
    ) -> Result<PathBuf, String> {
        self.exports += 1;
        let stem = format!("export-{:02}-gen{generation}", self.exports);
        let csv = self.dir.join(format!("{stem}.csv"));
        write_front(&csv, problem, population).map_err(|e| format!("{e:#}"))?;
        let front: Vec<Vec<f64>> = first_front(population)
            .filter_map(|i| i.objectives().map(<[f64]>::to_vec))
            .collect();
        let tradeoff = tradeoff_point(&front).map(|t| front[t.index].clone());
        let title = format!("{}, generation {generation}", self.title);
        let Some(mut plot) = front_plot(problem, population, &title, tradeoff.as_deref()) else {
            return Ok(csv);
        };
        plot.literature = self
            .literature
            .iter()
            .map(|p| NamedPoint {
                label: p.label.clone(),
                x: p.objectives[0],
                y: p.objectives[1],
            })
            .collect();
        let svg = self.dir.join(format!("{stem}.svg"));
        write_front_plot(&svg, &plot).map_err(|e| e.to_string())?;
        Ok(svg.with_extension("{csv,svg}"))
    }
}
