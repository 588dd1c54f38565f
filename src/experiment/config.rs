//! Experiment configuration: the TOML file of `mfde optimize --config` (and of the
//! built-in presets), parsed strictly and checked against the FMU's model description.
//!
//! ```toml
//! [fmu]
//! path = "Vehicle5Dof.fmu"          # optional; relative to the config file
//!
//! [simulation]
//! start_time = 0.0                  # s; default: the FMU's default experiment, else 0
//! stop_time = 5.0                   # s; default: the FMU's default experiment
//! step = 0.001                      # communication step for stepped aggregates
//!
//! [parameters]                      # fixed overrides, set before every evaluation
//! road_seed = 1
//!
//! [[design]]                        # bounds default to the FMU's min/max
//! name = "k_ss"
//! lower = 50000.0
//! upper = 150000.0
//!
//! [[objective]]
//! output = "peak_acc_seat"
//! aggregate = "fmu"                 # fmu | peak | rms | min | max | final | rmse | mae
//! statistic = "mean"                # over the scenarios: mean | sd | mean_plus_k_sd (k = ...)
//!                                   # | quantile (q = ...) | max | min; default mean
//! sense = "minimize"                # or "maximize"
//! label = "peak_acc_seat"           # optional column name
//! unit = "m/s2"                     # optional; default: the FMU's unit
//!
//! [[objective]]                     # calibration: the error against a measurement
//! output = "d_1"
//! aggregate = "rmse"                # rmse | mae, over the communication points
//! reference = "measured.csv"        # rmse and mae only; relative to the config file;
//!                                   # columns `time` (or `t`) and `d_1` (docs/CALIBRATION.md)
//!
//! [scenarios]                       # optional: every design on every scenario
//! road_seed = { from = 1, count = 16 }
//!
//! [[constraint]]                    # optional: a limit on an output's statistic
//! output = "peak_d_1"
//! statistic = "max"
//! upper = 0.05                      # and/or lower
//!
//! [optimizer]
//! algorithm = "mfde-hv"             # mfde | mfde-plus | mfde-hv (the default) | nsga2 | gde3
//! population = 80
//! generations = 240
//! cr = 0.9                          # crossover rate, 0 to 1
//! mutation = "fuzzy"                # or { fixed = 0.5 } or { linear = [0.9, 0.1] }; F in (0, 2]
//! diversity = "init"                # init | diag
//! repair = "midpoint"               # midpoint | clip | reflect | random | bounce-back
//! seed = 1                          # 0 to 2^63 - 1
//! hv_reference = [30.0, 2.0]        # optional, up to 5 objectives, finite; else derived
//!
//! [output]
//! checkpoint_every = 10             # generations; 0 = only at the end
//! ```
//!
//! `[scenarios]` is described in [`super::scenarios`], statistics in
//! [`super::statistic`], constraints in [`super::constraint`].
//!
//! Every table rejects unknown keys, so a typo is an error that shows its line; an
//! entry whose keys contradict each other (`q` outside (0, 1), `lower > upper`, ...)
//! is an error naming its line too. An `[optimizer]` number outside its range (`cr`,
//! `F`, a non-finite `hv_reference`; NaN and infinities are outside every range) is
//! refused by [`run_config`](ExperimentConfig::run_config), naming the key, the value
//! and the range. Names
//! are then checked against the model description: an unknown name lists the close
//! names or all of them, a design variable must be a Real parameter whose bounds are
//! ordered and inside the FMU's min/max, an objective must be a Real output. A
//! reference file is read, checked and interpolated onto the communication grid by
//! [`problem_spec`](ExperimentConfig::problem_spec), so a bad one stops the run before
//! any evaluation.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::constraint::OutputConstraint;
use super::fmu_problem::{DesignVariable, Objective, ProblemSpec, Sense};
use super::pool::{
    Aggregate, Plan, PlanError, Probe, Settable, SettableKind, check_fixed_step, check_times,
};
use super::presets::{PresetError, preset};
use super::reference::{Reference, ReferenceError};
use super::scenarios::{ScenarioError, ScenarioSet, ScenariosSection};
use super::statistic::{Statistic, StatisticName, statistic_from};
use crate::fmi::model_description::{ModelDescription, ScalarVariable};
use crate::optim::algorithms::{AlgorithmConfig, MutationFactor};
use crate::optim::operators::diversity::DiversityMeasure;
use crate::optim::operators::repair::BoundRepair;
use crate::optim::run::RunConfig;

/// The whole configuration file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentConfig {
    /// Where the FMU is.
    #[serde(default)]
    pub fmu: FmuSection,
    /// Horizon and communication step.
    #[serde(default)]
    pub simulation: SimulationSection,
    /// Fixed parameter overrides.
    #[serde(default)]
    pub parameters: BTreeMap<String, ParameterValue>,
    /// Design variables.
    #[serde(default)]
    pub design: Vec<DesignEntry>,
    /// Objectives.
    #[serde(default)]
    pub objective: Vec<ObjectiveEntry>,
    /// Output constraints.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub constraint: Vec<ConstraintEntry>,
    /// Scenarios every design is evaluated on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenarios: Option<ScenariosSection>,
    /// Algorithm and budget.
    #[serde(default)]
    pub optimizer: OptimizerSection,
    /// Result files.
    #[serde(default)]
    pub output: OutputSection,
}

/// `[fmu]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FmuSection {
    /// Path of the `.fmu`; relative paths are relative to the config file.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path: Option<PathBuf>,
}

/// `[simulation]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSection {
    /// Start of the simulated interval, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_time: Option<f64>,
    /// End of the simulated interval, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stop_time: Option<f64>,
    /// Communication step, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step: Option<f64>,
}

/// A parameter value as written in TOML: a number or a Boolean (anything else is
/// refused with what to write instead, not serde's "did not match any variant").
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(
    untagged,
    expecting = "a number or true/false (an Enumeration takes its item's number, which `mfde inspect FMU` lists; String parameters cannot be set)"
)]
pub enum ParameterValue {
    /// `true` / `false`.
    Boolean(bool),
    /// A whole number.
    Integer(i64),
    /// A real number.
    Real(f64),
}

impl ParameterValue {
    pub(crate) fn as_f64(self) -> f64 {
        match self {
            ParameterValue::Boolean(b) => f64::from(u8::from(b)),
            ParameterValue::Integer(i) => i as f64,
            ParameterValue::Real(r) => r,
        }
    }
}

/// One `[[design]]` entry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignEntry {
    /// Parameter name.
    pub name: String,
    /// Lower bound; default: the FMU's min.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lower: Option<f64>,
    /// Upper bound; default: the FMU's max.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub upper: Option<f64>,
}

/// One `[[objective]]` entry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveEntry {
    /// Output name.
    pub output: String,
    /// How the output becomes one number.
    pub aggregate: Aggregate,
    /// Column name in result files.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    /// Unit for plots and tables.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    /// Statistic over the scenarios; default mean.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub statistic: Option<StatisticName>,
    /// `k` of `mean_plus_k_sd`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k: Option<f64>,
    /// `q` of `quantile`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub q: Option<f64>,
    /// Minimised (the default) or maximised.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sense: Option<Sense>,
    /// The measured series of `rmse` and `mae` (CSV with a time column and a column
    /// named after the output); relative paths are relative to the config file.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference: Option<PathBuf>,
}

/// One `[[constraint]]` entry ([`super::constraint`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstraintEntry {
    /// Output name.
    pub output: String,
    /// How the output becomes one number per scenario; default `fmu`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub aggregate: Option<Aggregate>,
    /// Statistic over the scenarios; default mean.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub statistic: Option<StatisticName>,
    /// `k` of `mean_plus_k_sd`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k: Option<f64>,
    /// `q` of `quantile`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub q: Option<f64>,
    /// Lower limit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lower: Option<f64>,
    /// Upper limit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub upper: Option<f64>,
    /// Column name in result files.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    /// Unit for tables and screens.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    /// Never valid: read only to say so plainly.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sense: Option<Sense>,
}

/// How `F` is set, as written in TOML.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MutationSetting {
    /// The fuzzy controller.
    Fuzzy,
    /// A constant `F`.
    Fixed(f64),
    /// Linear from the first value at generation 0 to the second at the last.
    Linear([f64; 2]),
}

impl From<MutationSetting> for MutationFactor {
    fn from(setting: MutationSetting) -> MutationFactor {
        match setting {
            MutationSetting::Fuzzy => MutationFactor::Fuzzy,
            MutationSetting::Fixed(f) => MutationFactor::Fixed(f),
            MutationSetting::Linear([from, to]) => MutationFactor::LinearDecreasing { from, to },
        }
    }
}

/// `[optimizer]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OptimizerSection {
    /// `mfde`, `mfde-plus`, `mfde-hv`, `nsga2` or `gde3`.
    pub algorithm: String,
    /// Population size.
    pub population: usize,
    /// Generations after the initial population.
    pub generations: usize,
    /// Seed of the run.
    pub seed: u64,
    /// Crossover rate (MFDE variants).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cr: Option<f64>,
    /// Diversity input of the controller (MFDE variants).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diversity: Option<DiversityMeasure>,
    /// Bound repair (MFDE variants).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub repair: Option<BoundRepair>,
    /// Hypervolume reference point for history.csv, the progress line and the TUI, in
    /// the user's sense (up to five objectives); without it the run derives one from
    /// its initial population (`RunConfig::derive_hv_reference`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hv_reference: Option<Vec<f64>>,
    /// How `F` is set (MFDE variants); last, because TOML writes it as a sub-table.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mutation: Option<MutationSetting>,
}

/// The algorithm of a configuration that names none, and of `--problem` runs: mfde-hv,
/// ahead of the best of pymoo's NSGA-II, GDE3, SMS-EMOA and MOEA/D on all seven
/// benchmark problems (docs/benchmarks/optimizer.md). The paper's presets keep
/// faithful `mfde`, because they reproduce the paper.
pub const DEFAULT_ALGORITHM: &str = "mfde-hv";

impl Default for OptimizerSection {
    fn default() -> Self {
        OptimizerSection {
            // The project's best algorithm (docs/benchmarks/optimizer.md); the paper's
            // presets name faithful `mfde` themselves.
            algorithm: DEFAULT_ALGORITHM.to_owned(),
            population: 80,
            generations: 240,
            seed: 1,
            cr: None,
            diversity: None,
            repair: None,
            hv_reference: None,
            mutation: None,
        }
    }
}

/// `[output]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSection {
    /// Write checkpoint.json every this many generations (0 = only at the end).
    pub checkpoint_every: usize,
}

impl Default for OutputSection {
    fn default() -> Self {
        OutputSection {
            checkpoint_every: 10,
        }
    }
}

/// The largest seed a run takes: TOML integers are 64-bit signed, and a run's seed is
/// saved in its `config.toml`, so every command accepts seeds `0..=MAX_SEED` alike.
pub const MAX_SEED: u64 = i64::MAX as u64;

/// `seed` if it is at most [`MAX_SEED`].
pub fn check_seed(seed: u64) -> Result<u64, ConfigError> {
    if seed > MAX_SEED {
        return Err(ConfigError::OutOfRange {
            key: "[optimizer] seed",
            value: seed.to_string(),
            range: format!("a whole number from 0 to {MAX_SEED} (2^63 - 1)"),
        });
    }
    Ok(seed)
}

/// Why a configuration cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// A numeric setting outside its valid range (or not a finite number).
    #[error("{key} = {value} is out of range: it must be {range}")]
    OutOfRange {
        /// The key, with its table: `[optimizer] cr`.
        key: &'static str,
        /// The value as given.
        value: String,
        /// The valid values.
        range: String,
    },
    /// A value TOML cannot write.
    #[error("the configuration cannot be written as TOML: {0}")]
    NotRepresentable(String),
    /// Not valid TOML, or a key or value the schema does not have.
    #[error("{origin}: {error}")]
    Parse {
        /// The file or preset.
        origin: String,
        /// toml's error, with line, column and the offending text.
        error: toml::de::Error,
    },
    /// A name that does not fit the model description.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// `lower > upper`.
    #[error(
        "design variable `{name}`: lower bound {lower} is above upper bound {upper}; swap them"
    )]
    InvertedBounds {
        /// Variable.
        name: String,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// A bound outside the FMU's declared range.
    #[error(
        "design variable `{name}`: bounds [{lower}, {upper}] leave the FMU's range [{min}, {max}]; choose bounds inside it"
    )]
    OutsideModelRange {
        /// Variable.
        name: String,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
        /// The FMU's min (-inf if none).
        min: f64,
        /// The FMU's max (inf if none).
        max: f64,
    },
    /// No bound given and none declared by the FMU.
    #[error(
        "design variable `{name}` has no {which} bound and the FMU declares no finite one; set `{which}` in its [[design]] entry"
    )]
    MissingBound {
        /// Variable.
        name: String,
        /// `lower` or `upper`.
        which: &'static str,
    },
    /// Design variables must be Real.
    #[error(
        "design variable `{name}` is not a Real parameter; DE varies only Real parameters (fix it in [parameters] instead)"
    )]
    DesignNotReal {
        /// Variable.
        name: String,
    },
    /// Something listed twice.
    #[error("{what} `{name}` appears twice; keep one")]
    Duplicate {
        /// What kind of entry.
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A constraint's column name that an objective or another constraint has; result
    /// files need one column per name.
    #[error(
        "{entry}: its label `{label}` is {with}; every objective and constraint needs its own column name, so give this constraint another with `label = \"...\"` in its entry{}",
        if *given { "" } else { " (without `label`, a constraint's column is named after its output, aggregate and statistic, as an objective's is)" }
    )]
    LabelClash {
        /// The constraint, by its index and output.
        entry: String,
        /// The label.
        label: String,
        /// What has it too.
        with: &'static str,
        /// Whether the entry gave the label itself (else it is the default).
        given: bool,
    },
    /// A fixed parameter that is also varied.
    #[error(
        "`{name}` is both a design variable and a fixed [parameters] entry; remove one of them"
    )]
    FixedAndVaried {
        /// The name.
        name: String,
    },
    /// Nothing to vary or nothing to minimise.
    #[error("the configuration has no {0}; add at least one [[{0}]] entry")]
    Empty(&'static str),
    /// An entry whose keys contradict each other; `line` is its header's line.
    #[error("{origin}{}: {entry}: {message}", line.map(|l| format!(", line {l}")).unwrap_or_default())]
    Entry {
        /// The file or preset.
        origin: String,
        /// The line of the entry's `[[table]]` header, if found.
        line: Option<usize>,
        /// E.g. `[[constraint]] 2 (output `peak_d_1`)`.
        entry: String,
        /// What is wrong and how to fix it.
        message: String,
    },
    /// `[scenarios]` cannot be used.
    #[error(transparent)]
    Scenarios(#[from] ScenarioError),
    /// No horizon.
    #[error("set [simulation] stop_time: the FMU's model description has no default stop time")]
    MissingStopTime,
    /// An algorithm option for another algorithm.
    #[error(
        "[optimizer] {option} applies to mfde, mfde-plus and mfde-hv, not to {algorithm}; remove it"
    )]
    NotForAlgorithm {
        /// The option.
        option: &'static str,
        /// The algorithm.
        algorithm: String,
    },
    /// An unknown algorithm name.
    #[error(
        "[optimizer] algorithm `{0}` is unknown; use one of mfde, mfde-plus, mfde-hv, nsga2, gde3"
    )]
    UnknownAlgorithm(String),
    /// No built-in preset of that name.
    #[error(transparent)]
    Preset(#[from] PresetError),
    /// `rmse` or `mae` without a measured series to compare with.
    #[error(
        "objective `{output}`: aggregate `{aggregate}` compares the output with a measurement but no `reference` is given; add `reference = \"measured.csv\"` (a CSV with a time column and a `{output}` column) to its [[objective]] entry"
    )]
    MissingReference {
        /// The output.
        output: String,
        /// The aggregate's name.
        aggregate: &'static str,
    },
    /// A `reference` for an aggregate that does not use it.
    #[error(
        "objective `{output}`: `reference` is only used by the aggregates rmse and mae, not by `{aggregate}`; set `aggregate = \"rmse\"` or `\"mae\"`, or remove `reference`"
    )]
    UnusedReference {
        /// The output.
        output: String,
        /// The aggregate's name.
        aggregate: &'static str,
    },
    /// A reference file that cannot be used.
    #[error("[[objective]] `{label}`: {error}")]
    Reference {
        /// The objective's label.
        label: String,
        /// What is wrong with the file.
        error: ReferenceError,
    },
    /// The configuration file cannot be read.
    #[error("cannot read the configuration {}: {error}; check the path", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why it cannot be read.
        error: std::io::Error,
    },
}

/// Where an experiment's configuration comes from.
#[derive(Clone, Copy, Debug)]
pub enum ConfigSource<'a> {
    /// A built-in preset, by name.
    Preset(&'a str),
    /// A TOML file.
    File(&'a Path),
}

impl ExperimentConfig {
    /// The configuration of `source`, with its origin (`preset <name>` or the file's
    /// path) for messages. A relative FMU or reference path in a file is taken relative
    /// to the file, so that the file means the same thing from any working directory.
    pub fn load(source: ConfigSource<'_>) -> Result<(ExperimentConfig, String), ConfigError> {
        match source {
            ConfigSource::Preset(name) => {
                let origin = format!("preset {name}");
                Ok((ExperimentConfig::parse(preset(name)?, &origin)?, origin))
            }
            ConfigSource::File(path) => {
                let origin = path.display().to_string();
                let text = std::fs::read_to_string(path).map_err(|error| ConfigError::Read {
                    path: path.to_owned(),
                    error,
                })?;
                let mut config = ExperimentConfig::parse(&text, &origin)?;
                if let Some(dir) = path.parent() {
                    let references = config.objective.iter_mut().map(|o| &mut o.reference);
                    let paths = std::iter::once(&mut config.fmu.path).chain(references);
                    for relative in paths.flatten() {
                        *relative = dir.join(&*relative);
                    }
                }
                Ok((config, origin))
            }
        }
    }

    /// Parses TOML and checks that each entry's keys fit together; `origin` names the
    /// file or preset in errors.
    pub fn parse(text: &str, origin: &str) -> Result<ExperimentConfig, ConfigError> {
        let config: ExperimentConfig =
            toml::from_str(text).map_err(|error| ConfigError::Parse {
                origin: origin.to_owned(),
                error,
            })?;
        if let Some((table, index, output, message)) = config.entry_problem() {
            return Err(ConfigError::Entry {
                origin: origin.to_owned(),
                line: entry_line(text, table, index),
                entry: format!("[[{table}]] {} (output `{output}`)", index + 1),
                message,
            });
        }
        Ok(config)
    }

    /// The first entry whose keys contradict each other: its table, index, output and
    /// what to fix.
    fn entry_problem(&self) -> Option<(&'static str, usize, &str, String)> {
        for (index, o) in self.objective.iter().enumerate() {
            if let Err(message) = statistic_from(o.statistic, o.k, o.q) {
                return Some(("objective", index, &o.output, message));
            }
        }
        for (index, c) in self.constraint.iter().enumerate() {
            let problem = match statistic_from(c.statistic, c.k, c.q) {
                Err(message) => Some(message),
                Ok(_) => constraint_problem(c),
            };
            if let Some(message) = problem {
                return Some(("constraint", index, &c.output, message));
            }
        }
        None
    }

    /// The configuration as TOML (what `run_dir` saves as `config.toml`). Fails, naming
    /// the field, on what TOML cannot hold: a seed above [`MAX_SEED`] (TOML integers are
    /// 64-bit signed).
    pub fn to_toml(&self) -> Result<String, ConfigError> {
        check_seed(self.optimizer.seed)?;
        toml::to_string_pretty(self)
            .map_err(|error| ConfigError::NotRepresentable(error.to_string()))
    }

    /// Checks every name and bound against `model` and builds the problem.
    pub fn problem_spec(&self, model: &ModelDescription) -> Result<ProblemSpec, ConfigError> {
        if self.design.is_empty() {
            return Err(ConfigError::Empty("design"));
        }
        if self.objective.is_empty() {
            return Err(ConfigError::Empty("objective"));
        }
        let design = self.design_variables(model)?;
        let scenarios = self.scenario_set(model, &design)?;
        let objectives = self.objectives(model, &scenarios)?;
        let constraints = self.constraints(model, &scenarios, &objectives)?;
        let plan = self.plan(model, &design, &scenarios, &objectives, &constraints)?;
        Ok(ProblemSpec {
            name: format!("fmu:{}", model.model_name),
            design,
            objectives,
            constraints,
            scenarios,
            plan,
        })
    }

    fn scenario_set(
        &self,
        model: &ModelDescription,
        design: &[DesignVariable],
    ) -> Result<ScenarioSet, ConfigError> {
        let Some(section) = &self.scenarios else {
            return Ok(ScenarioSet::single());
        };
        let design: Vec<&str> = design.iter().map(|d| d.name.as_str()).collect();
        let fixed: Vec<&str> = self.parameters.keys().map(String::as_str).collect();
        Ok(section.resolve(model, &design, &fixed)?)
    }

    fn constraints(
        &self,
        model: &ModelDescription,
        scenarios: &ScenarioSet,
        objectives: &[Objective],
    ) -> Result<Vec<OutputConstraint>, ConfigError> {
        let mut constraints: Vec<OutputConstraint> = Vec::with_capacity(self.constraint.len());
        for (index, entry) in self.constraint.iter().enumerate() {
            let aggregate = entry.aggregate.unwrap_or(Aggregate::Fmu);
            Probe::output_for(model, &entry.output, aggregate, "constraint")?;
            let entry_error = |message| entry_error("constraint", index, &entry.output, message);
            // Checked by `parse`.
            let statistic =
                statistic_from(entry.statistic, entry.k, entry.q).map_err(entry_error)?;
            check_scenario_count(statistic, scenarios).map_err(entry_error)?;
            let label = entry
                .label
                .clone()
                .unwrap_or_else(|| column_name(&entry.output, aggregate, statistic, scenarios));
            let clash = if objectives.iter().any(|o| o.label == label) {
                Some("the label of an objective")
            } else if constraints.iter().any(|c| c.label == label) {
                Some("the label of another [[constraint]]")
            } else {
                None
            };
            if let Some(with) = clash {
                return Err(ConfigError::LabelClash {
                    entry: format!("[[constraint]] {} (output `{}`)", index + 1, entry.output),
                    label,
                    with,
                    given: entry.label.is_some(),
                });
            }
            constraints.push(OutputConstraint {
                output: entry.output.clone(),
                aggregate,
                statistic,
                label,
                lower: entry.lower,
                upper: entry.upper,
                unit: entry
                    .unit
                    .clone()
                    .or_else(|| output_unit(model, &entry.output)),
            });
        }
        Ok(constraints)
    }

    fn design_variables(
        &self,
        model: &ModelDescription,
    ) -> Result<Vec<DesignVariable>, ConfigError> {
        let mut design = Vec::with_capacity(self.design.len());
        for entry in &self.design {
            if design.iter().any(|d: &DesignVariable| d.name == entry.name) {
                return Err(duplicate("design variable", &entry.name));
            }
            if self.parameters.contains_key(&entry.name) {
                return Err(ConfigError::FixedAndVaried {
                    name: entry.name.clone(),
                });
            }
            let settable = Settable::parameter_for(model, &entry.name, "design variable")?;
            if settable.kind != SettableKind::Real {
                return Err(ConfigError::DesignNotReal {
                    name: entry.name.clone(),
                });
            }
            // Resolved by `parameter_for` just above.
            let variable =
                model
                    .variable(&entry.name)
                    .map_err(|lookup| PlanError::UnknownVariable {
                        role: "design variable",
                        name: entry.name.clone(),
                        lookup,
                    })?;
            design.push(design_variable(model, variable, entry)?);
        }
        Ok(design)
    }

    fn objectives(
        &self,
        model: &ModelDescription,
        scenarios: &ScenarioSet,
    ) -> Result<Vec<Objective>, ConfigError> {
        let mut objectives: Vec<Objective> = Vec::with_capacity(self.objective.len());
        for (index, entry) in self.objective.iter().enumerate() {
            Probe::output(model, &entry.output, entry.aggregate)?;
            check_reference_given(entry)?;
            let entry_error = |message| entry_error("objective", index, &entry.output, message);
            // Checked by `parse`.
            let statistic =
                statistic_from(entry.statistic, entry.k, entry.q).map_err(entry_error)?;
            check_scenario_count(statistic, scenarios).map_err(entry_error)?;
            let label = entry.label.clone().unwrap_or_else(|| {
                column_name(&entry.output, entry.aggregate, statistic, scenarios)
            });
            if objectives.iter().any(|o| o.label == label) {
                return Err(duplicate("objective label", &label));
            }
            objectives.push(Objective {
                output: entry.output.clone(),
                aggregate: entry.aggregate,
                statistic,
                sense: entry.sense.unwrap_or_default(),
                label,
                unit: entry
                    .unit
                    .clone()
                    .or_else(|| output_unit(model, &entry.output)),
            });
        }
        Ok(objectives)
    }

    fn plan(
        &self,
        model: &ModelDescription,
        design: &[DesignVariable],
        scenarios: &ScenarioSet,
        objectives: &[Objective],
        constraints: &[OutputConstraint],
    ) -> Result<Plan, ConfigError> {
        let fixed = self
            .parameters
            .iter()
            .map(|(name, value)| Ok((Settable::parameter(model, name)?, value.as_f64())))
            .collect::<Result<Vec<_>, PlanError>>()?;
        // A job is a design followed by its scenario's values; a result the objectives'
        // outputs followed by the constraints'.
        let mut inputs = design
            .iter()
            .map(|d| Settable::parameter_for(model, &d.name, "design variable"))
            .collect::<Result<Vec<_>, _>>()?;
        inputs.extend(scenarios.parameters.iter().cloned());
        let mut probes = objectives
            .iter()
            .map(|o| Probe::output(model, &o.output, o.aggregate))
            .collect::<Result<Vec<_>, _>>()?;
        for c in constraints {
            // An output an objective reads already is read once.
            if !probes
                .iter()
                .any(|p| p.name == c.output && p.aggregate == c.aggregate)
            {
                probes.push(Probe::output_for(
                    model,
                    &c.output,
                    c.aggregate,
                    "constraint",
                )?);
            }
        }
        let experiment = model.default_experiment.as_ref();
        let start_time = self
            .simulation
            .start_time
            .or(experiment.and_then(|e| e.start_time))
            .unwrap_or(0.0);
        let stop_time = self
            .simulation
            .stop_time
            .or(experiment.and_then(|e| e.stop_time))
            .ok_or(ConfigError::MissingStopTime)?;
        // Without a stepped aggregate the step is unused (one large step).
        let step = self
            .simulation
            .step
            .or(experiment.and_then(|e| e.step_size))
            .unwrap_or((stop_time - start_time) / 1000.0);
        // The grid the references are interpolated onto must be finite.
        check_times(start_time, stop_time, step)?;
        let stepped = probes.iter().any(|p| p.aggregate.needs_steps());
        check_fixed_step(model, (start_time, stop_time), step, stepped)?;
        // `objectives` follow `self.objective`, one for one.
        for ((probe, entry), objective) in probes.iter_mut().zip(&self.objective).zip(objectives) {
            if let Some(path) = &entry.reference {
                let samples = Reference::read(path, &entry.output)
                    .and_then(|reference| reference.samples((start_time, stop_time), step))
                    .map_err(|error| ConfigError::Reference {
                        label: objective.label.clone(),
                        error,
                    })?;
                probe.reference_samples = Some(samples);
            }
        }
        Ok(Plan {
            fixed,
            inputs,
            probes,
            start_time,
            stop_time,
            step,
        })
    }

    /// The optimizer's settings. `threads` is 1: the FMU pool parallelises instead.
    pub fn run_config(&self) -> Result<RunConfig, ConfigError> {
        let o = &self.optimizer;
        check_seed(o.seed)?;
        o.check_ranges()?;
        let mut algorithm = AlgorithmConfig::from_name(&o.algorithm)
            .ok_or_else(|| ConfigError::UnknownAlgorithm(o.algorithm.clone()))?;
        match &mut algorithm {
            AlgorithmConfig::Mfde(c) => {
                apply_option(&mut c.cr, o.cr);
                apply_option(&mut c.diversity, o.diversity);
                apply_option(&mut c.repair, o.repair);
                apply_option(&mut c.mutation_factor, o.mutation.map(Into::into));
            }
            AlgorithmConfig::MfdePlus(c) => {
                apply_option(&mut c.cr, o.cr);
                apply_option(&mut c.diversity, o.diversity);
                apply_option(&mut c.repair, o.repair);
                apply_option(&mut c.mutation_factor, o.mutation.map(Into::into));
            }
            AlgorithmConfig::MfdeHv(c) => {
                apply_option(&mut c.cr, o.cr);
                apply_option(&mut c.diversity, o.diversity);
                apply_option(&mut c.repair, o.repair);
                apply_option(&mut c.mutation_factor, o.mutation.map(Into::into));
            }
            AlgorithmConfig::Nsga2(_) | AlgorithmConfig::Gde3(_) => self.refuse_mfde_options()?,
        }
        // The optimizer minimises a maximised objective's negation, so its reference
        // coordinate (given in the user's sense) is negated too.
        let hv_reference = o.hv_reference.as_ref().map(|reference| {
            reference
                .iter()
                .zip(
                    self.objective
                        .iter()
                        .map(|e| e.sense)
                        .chain(std::iter::repeat(None)),
                )
                .map(|(&r, sense)| match sense {
                    Some(Sense::Maximize) => -r,
                    _ => r,
                })
                .collect()
        });
        Ok(RunConfig {
            algorithm,
            population_size: o.population,
            generations: o.generations,
            seed: o.seed,
            // Without a reference, one is derived from the initial population, so that
            // every run shows and records a hypervolume (`RunConfig::derive_hv_reference`).
            derive_hv_reference: hv_reference.is_none(),
            hv_reference,
            threads: 1,
        })
    }

    fn refuse_mfde_options(&self) -> Result<(), ConfigError> {
        let o = &self.optimizer;
        match o.mfde_options_given().first() {
            Some(option) => Err(ConfigError::NotForAlgorithm {
                option,
                algorithm: o.algorithm.clone(),
            }),
            None => Ok(()),
        }
    }
}

impl OptimizerSection {
    /// Every numeric setting inside its range: `cr` in [0, 1], `F` (fixed or both ends
    /// of linear) in (0, 2], the hypervolume reference finite. NaN and the infinities
    /// are out of every range. (The population's minimum of 4 is the runner's check.)
    pub fn check_ranges(&self) -> Result<(), ConfigError> {
        let out_of_range = |key, value: f64, range: &str| ConfigError::OutOfRange {
            key,
            value: value.to_string(),
            range: range.to_owned(),
        };
        if let Some(cr) = self.cr
            && !(0.0..=1.0).contains(&cr)
        {
            return Err(out_of_range(
                "[optimizer] cr",
                cr,
                "a number from 0 to 1 (the crossover rate)",
            ));
        }
        let f_range = "a number above 0 and at most 2 (the mutation factor F)";
        let in_f_range = |f: f64| f > 0.0 && f <= 2.0;
        match self.mutation {
            Some(MutationSetting::Fixed(f)) if !in_f_range(f) => {
                return Err(out_of_range("[optimizer] mutation.fixed", f, f_range));
            }
            Some(MutationSetting::Linear(ends)) => {
                if let Some(&f) = ends.iter().find(|&&f| !in_f_range(f)) {
                    return Err(out_of_range("[optimizer] mutation.linear", f, f_range));
                }
            }
            _ => {}
        }
        if let Some(reference) = &self.hv_reference
            && let Some(&r) = reference.iter().find(|r| !r.is_finite())
        {
            return Err(out_of_range(
                "[optimizer] hv_reference",
                r,
                "a list of finite numbers, one per objective",
            ));
        }
        Ok(())
    }

    /// The MFDE-only options (`cr`, `diversity`, `repair`, `mutation`) this section
    /// sets, in that order.
    pub fn mfde_options_given(&self) -> Vec<&'static str> {
        [
            ("cr", self.cr.is_some()),
            ("diversity", self.diversity.is_some()),
            ("repair", self.repair.is_some()),
            ("mutation", self.mutation.is_some()),
        ]
        .into_iter()
        .filter_map(|(name, set)| set.then_some(name))
        .collect()
    }

    /// Removes every MFDE-only option.
    pub fn clear_mfde_options(&mut self) {
        self.cr = None;
        self.diversity = None;
        self.repair = None;
        self.mutation = None;
    }
}

fn apply_option<T>(target: &mut T, value: Option<T>) {
    if let Some(value) = value {
        *target = value;
    }
}

/// A reference exactly for the aggregates that compare with one.
fn check_reference_given(entry: &ObjectiveEntry) -> Result<(), ConfigError> {
    let (output, aggregate) = (entry.output.clone(), aggregate_name(entry.aggregate));
    match (entry.aggregate.needs_reference(), entry.reference.is_some()) {
        (true, false) => Err(ConfigError::MissingReference { output, aggregate }),
        (false, true) => Err(ConfigError::UnusedReference { output, aggregate }),
        _ => Ok(()),
    }
}

fn duplicate(what: &'static str, name: &str) -> ConfigError {
    ConfigError::Duplicate {
        what,
        name: name.to_owned(),
    }
}

/// An entry's error found once the model is known (no line: the entry is named).
fn entry_error(table: &str, index: usize, output: &str, message: String) -> ConfigError {
    ConfigError::Entry {
        origin: "the configuration".to_owned(),
        line: None,
        entry: format!("[[{table}]] {} (output `{output}`)", index + 1),
        message,
    }
}

/// What is wrong with a `[[constraint]]` entry's bounds or keys, if anything.
fn constraint_problem(c: &ConstraintEntry) -> Option<String> {
    if c.sense.is_some() {
        return Some(
            "a constraint has limits, not a sense; remove `sense` and give `lower` and/or `upper` (to optimise the output, make it an [[objective]])"
                .to_owned(),
        );
    }
    match (c.lower, c.upper) {
        (None, None) => Some("give `upper` and/or `lower`, the limit on the output".to_owned()),
        (Some(l), Some(u)) if l > u => Some(format!("lower = {l} is above upper = {u}; swap them")),
        (l, u) if l.is_some_and(|v| !v.is_finite()) || u.is_some_and(|v| !v.is_finite()) => {
            Some("limits must be finite numbers".to_owned())
        }
        _ => None,
    }
}

/// The 1-based line of the `index`-th `[[table]]` header of `text`.
fn entry_line(text: &str, table: &str, index: usize) -> Option<usize> {
    text.lines()
        .enumerate()
        .filter(|(_, line)| {
            let line = line.trim_start();
            line.strip_prefix("[[")
                .and_then(|rest| rest.split("]]").next())
                .is_some_and(|name| name.trim() == table)
        })
        .nth(index)
        .map(|(number, _)| number + 1)
}

/// `sd` and `mean_plus_k_sd` need two scenarios.
fn check_scenario_count(statistic: Statistic, scenarios: &ScenarioSet) -> Result<(), String> {
    if statistic.needs_two() && scenarios.len() < 2 {
        return Err(format!(
            "statistic `{}` needs at least two scenarios but there is {}; add a [scenarios] section or use statistic = \"mean\"",
            statistic.prefix(),
            scenarios.len()
        ));
    }
    Ok(())
}

/// The default column name: `output` for the `fmu` aggregate and `<aggregate>_<output>`
/// otherwise, prefixed with the statistic (`mean_peak_acc_seat`) when `[scenarios]` is
/// declared.
fn column_name(
    output: &str,
    aggregate: Aggregate,
    statistic: Statistic,
    scenarios: &ScenarioSet,
) -> String {
    let base = match aggregate {
        Aggregate::Fmu => output.to_owned(),
        other => format!("{}_{output}", aggregate_name(other)),
    };
    if scenarios.declared {
        format!("{}_{base}", statistic.prefix())
    } else {
        base
    }
}

fn output_unit(model: &ModelDescription, output: &str) -> Option<String> {
    let variable = model.variable(output).ok()?;
    model.unit(variable).map(str::to_owned)
}

/// The name of an aggregate as written in TOML.
pub fn aggregate_name(aggregate: Aggregate) -> &'static str {
    match aggregate {
        Aggregate::Fmu => "fmu",
        Aggregate::Peak => "peak",
        Aggregate::Rms => "rms",
        Aggregate::Min => "min",
        Aggregate::Max => "max",
        Aggregate::Final => "final",
        Aggregate::Rmse => "rmse",
        Aggregate::Mae => "mae",
    }
}

/// The FMU's min and max of a Real variable, falling back to its declared type.
fn model_range(model: &ModelDescription, variable: &ScalarVariable) -> (Option<f64>, Option<f64>) {
    let Some(real) = &variable.real else {
        return (None, None);
    };
    let declared = real
        .declared_type
        .as_deref()
        .and_then(|t| model.simple_type(t))
        .and_then(|t| t.real.as_ref());
    (
        real.min.or(declared.and_then(|d| d.min)),
        real.max.or(declared.and_then(|d| d.max)),
    )
}

fn design_variable(
    model: &ModelDescription,
    variable: &ScalarVariable,
    entry: &DesignEntry,
) -> Result<DesignVariable, ConfigError> {
    let name = &entry.name;
    let (min, max) = model_range(model, variable);
    let missing = |which| ConfigError::MissingBound {
        name: name.clone(),
        which,
    };
    // A declared `min="-INF"` or `max="INF"` is no bound to search within.
    let lower = entry.lower.or(min.filter(|m| m.is_finite()));
    let upper = entry.upper.or(max.filter(|m| m.is_finite()));
    let lower = lower.ok_or_else(|| missing("lower"))?;
    let upper = upper.ok_or_else(|| missing("upper"))?;
    if lower > upper {
        return Err(ConfigError::InvertedBounds {
            name: name.clone(),
            lower,
            upper,
        });
    }
    let (min, max) = (
        min.unwrap_or(f64::NEG_INFINITY),
        max.unwrap_or(f64::INFINITY),
    );
    if lower < min || upper > max || !lower.is_finite() || !upper.is_finite() {
        return Err(ConfigError::OutsideModelRange {
            name: name.clone(),
            lower,
            upper,
            min,
            max,
        });
    }
    Ok(DesignVariable {
        name: name.clone(),
        lower,
        upper,
        unit: model.unit(variable).map(str::to_owned),
    })
}
