//! `mfde decide`: one design chosen from a run's feasible first front (or a CSV front) by
//! a decision method of [`mfde::experiment::decide`], shown as a table or as JSON. The
//! methods and their formulas are in `docs/DECIDE.md`.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context, bail};
use mfde::experiment::decide::{
    ASF_AUGMENTATION, Decision, KNEE_RADIUS, Method, decide, normalise, pseudo_weights,
};
use mfde::experiment::front::Front;
use mfde::experiment::run_dir::files;
use serde::Serialize;
use serde_json::Value;

#[derive(Debug, clap::Args)]
pub struct DecideArgs {
    /// The directory of a finished run (`mfde optimize --out DIR`); its feasible first
    /// front is read from front.csv, names from tradeoff.json, senses and units from
    /// run.json.
    #[arg(conflicts_with = "front")]
    pub run_dir: Option<PathBuf>,
    /// A CSV front instead of a run (e.g. written by pymoo or fmpy scripts): one row per
    /// design, a header row; the objectives are --objectives, or every column of numbers.
    #[arg(long, value_name = "FILE.csv")]
    pub front: Option<PathBuf>,
    /// With --front only: the objective columns, in order (default: every column of
    /// numbers); the other columns of numbers are shown as the design. A run directory's
    /// objectives are the run's own.
    #[arg(long, value_delimiter = ',', value_name = "NAMES")]
    pub objectives: Option<Vec<String>>,
    /// With --front only: the objectives to maximise (the others are minimised). A run
    /// directory's senses are the run's own (run.json).
    #[arg(long, value_delimiter = ',', value_name = "NAMES")]
    pub maximize: Vec<String>,
    /// The decision method: normalised-sum (the paper's rule, tradeoff.json's), asf,
    /// pseudo-weights, knee, compromise.
    #[arg(long, default_value = "normalised-sum", value_name = "METHOD")]
    pub method: String,
    /// Weights, one per objective in the front's order: the target pseudo-weights
    /// (pseudo-weights, required), the ASF's or the L_p distance's weights (asf,
    /// compromise; default equal).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "W1,W2,.."
    )]
    pub weights: Option<Vec<f64>>,
    /// asf: the reference point, one value per objective in its own unit and sense.
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "R1,R2,.."
    )]
    pub reference: Option<Vec<f64>>,
    /// compromise: the order p >= 1 of the L_p distance to the ideal point (`inf`: the
    /// Chebyshev distance) [default: 2].
    #[arg(long, allow_hyphen_values = true, value_name = "P")]
    pub p: Option<f64>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// What the normalisation points are, said in every output.
const NORMALISATION: &str = "the front's ideal and nadir points: the best and the worst value of each objective over the front's designs; a normalised value is 0 at the best, 1 at the worst";

/// Everything `decide` shows; one value serves both the table and `--json`.
#[derive(Debug, Serialize)]
struct Report {
    /// The file the designs come from.
    front_file: PathBuf,
    /// The number of designs chosen from.
    front_size: usize,
    method: &'static str,
    /// The method's parameters, as used (defaults filled in).
    settings: Ordered<Value>,
    normalisation: &'static str,
    /// The chosen design's data row in `front_file` (0 = the first after the header).
    row: usize,
    /// The method's score of the chosen design (null when undefined).
    score: Option<f64>,
    /// How to read the score.
    score_meaning: &'static str,
    /// The chosen design's variables, in the run's order.
    design: Ordered<f64>,
    /// The chosen design's objectives.
    objectives: Vec<ObjectiveRow>,
}

/// Name-value pairs written as a JSON object in their order.
#[derive(Debug)]
struct Ordered<T>(Vec<(String, T)>);

impl<T: Serialize> Serialize for Ordered<T> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_map(self.0.iter().map(|(k, v)| (k, v)))
    }
}

#[derive(Debug, Serialize)]
struct ObjectiveRow {
    name: String,
    unit: Option<String>,
    sense: &'static str,
    value: f64,
    ideal: f64,
    nadir: f64,
    normalised: f64,
    /// pseudo-weights: the chosen design's pseudo-weight of this objective.
    #[serde(skip_serializing_if = "Option::is_none")]
    pseudo_weight: Option<f64>,
}

pub fn run(args: &DecideArgs) -> anyhow::Result<()> {
    if args.front.is_none() {
        let given = [
            ("--objectives", args.objectives.is_some()),
            ("--maximize", !args.maximize.is_empty()),
        ];
        if let Some((option, _)) = given.iter().find(|(_, given)| *given) {
            bail!(
                "{option} is for a CSV front (--front FILE.csv) only: a run directory's \
                 objectives, their order and their senses are the run's own (tradeoff.json, \
                 run.json's problem_spec), and a decision is made on all of them; leave \
                 {option} out (to choose by other columns or senses, give a CSV with --front: \
                 the run's {} holds its final population, infeasible and dominated designs \
                 included)",
                files::FRONT
            );
        }
    }
    let front = match (&args.run_dir, &args.front) {
        (_, Some(file)) => Front::of_csv(file, args.objectives.as_deref(), &args.maximize)?,
        (Some(dir), None) => Front::of_run(dir)?,
        (None, None) => bail!(
            "nothing to choose from: give a run directory (`mfde decide runs/x`, the --out of \
             `mfde optimize`) or a CSV front (`mfde decide --front front.csv`)"
        ),
    };
    let method = method_of(args, &front)?;
    let names: Vec<&str> = front.objectives.iter().map(|o| o.name.as_str()).collect();
    let decision = decide(&front.minimised(), &method).with_context(|| {
        format!(
            "cannot decide by {} on {} (objectives, in order: {})",
            method.name(),
            front.file.display(),
            names.join(", ")
        )
    })?;
    let report = report_of(&front, &method, args, &decision);
    let text = if args.json {
        serde_json::to_string_pretty(&report)? + "\n"
    } else {
        table(&report)
    };
    // A closed pipe (`mfde decide ... | head`) is the reader's choice, not an error.
    match std::io::stdout().write_all(text.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}

/// The method named by `--method` with its options; an option the method does not use is
/// refused rather than ignored.
fn method_of(args: &DecideArgs, front: &Front) -> anyhow::Result<Method> {
    let m = front.objectives.len();
    let given: Vec<&str> = [
        ("--weights", args.weights.is_some()),
        ("--reference", args.reference.is_some()),
        ("--p", args.p.is_some()),
    ]
    .into_iter()
    .filter_map(|(name, given)| given.then_some(name))
    .collect();
    let (method, takes): (Method, &[&str]) = match args.method.as_str() {
        "normalised-sum" => (Method::NormalisedSum, &[]),
        "knee" => (Method::Knee, &[]),
        "pseudo-weights" => {
            let weights = args.weights.clone().with_context(|| {
                format!(
                    "pseudo-weights needs the target weights: --weights with {m} values, one per objective ({})",
                    objective_list(front)
                )
            })?;
            (Method::PseudoWeights { weights }, &["--weights"])
        }
        "asf" => {
            let reference = args.reference.as_deref().with_context(|| {
                format!(
                    "asf needs a reference point: --reference with {m} values in the objectives' units ({})",
                    objective_list(front)
                )
            })?;
            let method = Method::Asf {
                // The user's sense in, the minimisation sense to the method.
                reference: front.in_user_sense(reference),
                weights: args.weights.clone().unwrap_or_else(|| vec![1.0; m]),
            };
            (method, &["--reference", "--weights"])
        }
        "compromise" => {
            let method = Method::Compromise {
                p: args.p.unwrap_or(2.0),
                weights: args.weights.clone(),
            };
            (method, &["--p", "--weights"])
        }
        other => bail!(
            "unknown method `{other}`; choose one of: {}",
            Method::NAMES.join(", ")
        ),
    };
    if let Some(unused) = given.iter().find(|g| !takes.contains(g)) {
        bail!(
            "{} does not take {unused}{}; leave it out",
            method.name(),
            match takes {
                [] => " (it has no parameters)".to_owned(),
                takes => format!(" (it takes {})", takes.join(", ")),
            }
        );
    }
    Ok(method)
}

fn objective_list(front: &Front) -> String {
    let names: Vec<&str> = front.objectives.iter().map(|o| o.name.as_str()).collect();
    names.join(", ")
}

fn report_of(front: &Front, method: &Method, args: &DecideArgs, decision: &Decision) -> Report {
    let chosen = &front.members[decision.index];
    let value = front.in_user_sense(&chosen.objectives);
    // The best and the worst of each objective, in the user's sense.
    let ideal = front.in_user_sense(&decision.ideal);
    let nadir = front.in_user_sense(&decision.nadir);
    let pseudo = matches!(method, Method::PseudoWeights { .. }).then(|| {
        pseudo_weights(&normalise(
            &chosen.objectives,
            &decision.ideal,
            &decision.nadir,
        ))
    });
    let objectives = front
        .objectives
        .iter()
        .enumerate()
        .map(|(k, o)| ObjectiveRow {
            name: o.name.clone(),
            unit: o.unit.clone(),
            sense: if o.maximized { "maximize" } else { "minimize" },
            value: value[k],
            ideal: ideal[k],
            nadir: nadir[k],
            normalised: decision.normalised[k],
            pseudo_weight: pseudo.as_ref().map(|w| w[k]),
        })
        .collect();
    Report {
        front_file: front.file.clone(),
        front_size: front.members.len(),
        method: method.name(),
        settings: settings_of(method, args),
        normalisation: NORMALISATION,
        row: chosen.row,
        score: decision.score.is_finite().then_some(decision.score),
        score_meaning: score_meaning(method),
        design: Ordered(
            front
                .variables
                .iter()
                .cloned()
                .zip(chosen.design.iter().copied())
                .collect(),
        ),
        objectives,
    }
}

/// The parameters as the user gave them (reference in the user's sense), defaults filled in.
fn settings_of(method: &Method, args: &DecideArgs) -> Ordered<Value> {
    let mut settings = Vec::new();
    let mut set = |key: &str, value: Value| settings.push((key.to_owned(), value));
    match method {
        Method::NormalisedSum => {}
        Method::Asf { weights, .. } => {
            set("reference", Value::from(args.reference.clone()));
            set("weights", Value::from(weights.clone()));
            set("augmentation", Value::from(ASF_AUGMENTATION));
        }
        Method::PseudoWeights { weights } => {
            set("weights", Value::from(weights.clone()));
            set("distance", Value::from("L1"));
        }
        Method::Knee => set("neighbourhood_radius", Value::from(KNEE_RADIUS)),
        Method::Compromise { p, weights } => {
            let p = if p.is_infinite() {
                Value::from("inf")
            } else {
                Value::from(*p)
            };
            set("p", p);
            set(
                "weights",
                weights.clone().map_or(Value::from("equal"), Value::from),
            );
        }
    }
    Ordered(settings)
}

fn score_meaning(method: &Method) -> &'static str {
    match method {
        Method::NormalisedSum => "the sum of the normalised objectives; smaller is better",
        Method::Asf { .. } => {
            "the achievement scalarising function at the reference; smaller is better, <= 0 where the reference is attained"
        }
        Method::PseudoWeights { .. } => {
            "the L1 distance of the design's pseudo-weights to the target weights; smaller is better"
        }
        Method::Knee => {
            "the trade-off: the least loss per unit gain of moving to a neighbour; larger is better"
        }
        Method::Compromise { .. } => {
            "the weighted L_p distance to the ideal point in normalised objectives; smaller is better"
        }
    }
}

/// The report as aligned text.
fn table(report: &Report) -> String {
    let mut out = String::new();
    let settings: Vec<String> = report
        .settings
        .0
        .iter()
        .map(|(k, v)| format!("{k} {}", setting_text(v)))
        .collect();
    out += &format!("method         {}", report.method);
    if !settings.is_empty() {
        out += &format!(" ({})", settings.join("; "));
    }
    out += &format!(
        "\nfront          {} designs of {}\nnormalisation  {}\nchosen         row {} of {}, score {} ({})\n",
        report.front_size,
        report.front_file.display(),
        report.normalisation,
        report.row,
        report.front_file.display(),
        report.score.map_or("undefined".to_owned(), number),
        report.score_meaning,
    );
    let design = &report.design.0;
    if !design.is_empty() {
        out += "\ndesign\n";
        let width = design.iter().map(|(name, _)| name.len()).max().unwrap_or(0);
        for (name, value) in design {
            out += &format!("  {name:<width$}  {:>12}\n", number(*value));
        }
    }
    let pseudo = report.objectives.iter().any(|o| o.pseudo_weight.is_some());
    let mut rows = vec![
        [
            "objective",
            "unit",
            "sense",
            "value",
            "ideal",
            "nadir",
            "normalised",
            "pseudo-weight",
        ]
        .map(str::to_owned)
        .to_vec(),
    ];
    for o in &report.objectives {
        rows.push(vec![
            o.name.clone(),
            o.unit.clone().unwrap_or_else(|| "-".to_owned()),
            o.sense.trim_end_matches("imize").to_owned(),
            number(o.value),
            number(o.ideal),
            number(o.nadir),
            number(o.normalised),
            o.pseudo_weight.map_or(String::new(), number),
        ]);
    }
    let columns = if pseudo { 8 } else { 7 };
    let widths: Vec<usize> = (0..columns)
        .map(|c| rows.iter().map(|r| r[c].len()).max().unwrap_or(0))
        .collect();
    out += "\n";
    for row in rows {
        let cells: Vec<String> = (0..columns)
            .map(|c| match c {
                0..=2 => format!("{:<w$}", row[c], w = widths[c]),
                _ => format!("{:>w$}", row[c], w = widths[c]),
            })
            .collect();
        out += cells.join("  ").trim_end();
        out += "\n";
    }
    out
}

fn setting_text(value: &Value) -> String {
    match value {
        Value::Array(values) => values
            .iter()
            .map(|v| v.as_f64().map_or(v.to_string(), number))
            .collect::<Vec<_>>()
            .join(", "),
        Value::String(s) => s.clone(),
        Value::Number(n) => n.as_f64().map_or(n.to_string(), number),
        other => other.to_string(),
    }
}

/// Six significant digits for the table (`--json` gives every digit).
fn number(v: f64) -> String {
    if v == 0.0 {
        return "0".to_owned();
    }
    if !v.is_finite() {
        return format!("{v}");
    }
    let magnitude = v.abs().log10().floor() as i32;
    if !(-4..6).contains(&magnitude) {
        let text = format!("{v:.5e}");
        let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        return format!("{mantissa}e{exponent}");
    }
    let decimals = (5 - magnitude).max(0) as usize;
    let text = format!("{v:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        text
    }
}
