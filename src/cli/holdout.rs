//! `mfde holdout`: the trade-off designs of run directories and literature points
//! driven over held-out random roads ([`mfde::paper::holdout`]), writing `designs.csv`,
//! `holdout.csv`,
//! `summary.csv`, `summary.md`, `dominance.csv`, `standard_error.csv`,
//! `paired_standard_error.csv` and `holdout.svg`, and printing which design wins.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Args;

use mfde::experiment::output::claim_output_directory;
use mfde::paper::holdout::{
    DEFAULT_FIRST_ROAD, DEFAULT_LITERATURE, DEFAULT_ROADS, HoldoutReport, TunedObjectives,
    console_summary, files, literature_designs, repeated_label, run_design, write_designs,
    write_holdout,
};
use mfde::paper::literature::Design;
use mfde::paper::montecarlo::{parse_designs, run_monte_carlo};

use super::montecarlo::{EvaluationArgs, open_fmu, warn_of_failures};

/// One `--run LABEL=DIR`.
#[derive(Clone, Debug)]
pub struct RunArg {
    /// The design's label in the tables.
    pub label: String,
    /// The run directory.
    pub dir: PathBuf,
}

fn parse_run(text: &str) -> Result<RunArg, String> {
    match text.split_once('=') {
        Some((label, dir)) if !label.trim().is_empty() && !dir.is_empty() => Ok(RunArg {
            label: label.trim().to_owned(),
            dir: PathBuf::from(dir),
        }),
        _ => Err(format!(
            "`{text}` is not LABEL=DIR; name the design and its run directory, e.g. `--run robust=runs/robust`"
        )),
    }
}

/// Arguments of `mfde holdout`.
#[derive(Debug, Args)]
pub struct HoldoutArgs {
    /// A run directory whose trade-off design (its tradeoff.json) is validated, with the
    /// label it gets in the tables; repeat for several runs.
    #[arg(long = "run", value_name = "LABEL=DIR", value_parser = parse_run)]
    pub runs: Vec<RunArg>,
    /// Comma-separated labels of data/literature_points.csv to validate beside the runs
    /// (default "F,F'"; "" for none).
    #[arg(long, value_name = "LABELS", conflicts_with = "designs")]
    pub literature: Option<String>,
    /// A designs CSV in `mfde montecarlo`'s layout instead of literature points.
    #[arg(long, value_name = "FILE")]
    pub designs: Option<PathBuf>,
    /// First held-out road (road_seed).
    #[arg(long, default_value_t = DEFAULT_FIRST_ROAD)]
    pub first_road: u32,
    /// Number of held-out roads (seeds first-road ..= first-road + roads - 1).
    #[arg(long, default_value_t = DEFAULT_ROADS)]
    pub roads: u32,
    /// The FMU and the threads.
    #[command(flatten)]
    pub evaluation: EvaluationArgs,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Runs `mfde holdout`.
pub fn run(args: &HoldoutArgs) -> anyhow::Result<()> {
    if args.roads == 0 {
        bail!("--roads must be at least 1; give the number of held-out roads, e.g. --roads 1000");
    }
    let fmu = open_fmu(args.evaluation.fmu.as_deref())?;
    let (designs, tuned) = designs_of(args, &fmu)?;
    let _claim = claim_output_directory(&args.out)?;
    let started = Instant::now();
    let result = run_monte_carlo(
        &fmu,
        &designs,
        args.first_road,
        args.roads,
        args.evaluation.threads,
    )?;
    let seconds = started.elapsed().as_secs_f64();
    let report = HoldoutReport::new(&result).with_tuned(tuned);
    write_holdout(&report, &args.out)?;
    write_designs(&designs, &args.out.join(files::DESIGNS))?;
    warn_of_failures(&result, files::VALUES);
    println!(
        "{} designs x {} roads ({}..={}) = {} evaluations in {seconds:.2} s; results in {}",
        designs.len(),
        result.roads,
        result.first_road,
        result.road_seeds().end(),
        result.outcomes.len(),
        args.out.display()
    );
    print!("{}", console_summary(&report));
    Ok(())
}

/// The runs' trade-off designs, then the literature points or the designs file; and
/// the runs' own objective values of their designs.
fn designs_of(
    args: &HoldoutArgs,
    fmu: &mfde::fmi::Fmu,
) -> anyhow::Result<(Vec<Design>, Vec<TunedObjectives>)> {
    let (mut designs, tuned): (Vec<Design>, Vec<TunedObjectives>) = args
        .runs
        .iter()
        .map(|r| {
            run_design(&r.label, &r.dir)
                .with_context(|| format!("--run {}={}", r.label, r.dir.display()))
        })
        .collect::<anyhow::Result<Vec<_>>>()?
        .into_iter()
        .unzip();
    match &args.designs {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("cannot read the designs file {}", path.display()))?;
            let origin = path.display().to_string();
            designs.extend(parse_designs(&text, &origin, fmu.model_description())?);
        }
        None => {
            let labels = args.literature.as_deref().unwrap_or(DEFAULT_LITERATURE);
            let points = literature_designs(labels).with_context(|| {
                format!("--literature `{labels}`: give labels of data/literature_points.csv")
            })?;
            designs.extend(points);
        }
    }
    if designs.is_empty() {
        bail!(
            "no designs to validate; give --run LABEL=DIR, --literature LABELS or --designs FILE"
        );
    }
    if let Some(label) = repeated_label(&designs) {
        bail!("two designs are labelled `{label}`; give each --run a label no other design has");
    }
    Ok((designs, tuned))
}
