//! Time responses of designs on one road: the paper's Figure 13 (seat acceleration of F
//! and F' over the double bump, MODEL.md §2.2: `road_type = 1` at a constant 10 m/s) or on
//! one random road. Each design is simulated at a 1 ms communication step for 5 s and
//! `acc_seat, z_c, d_1, d_2, v_1, v_2` are recorded at every communication point.

use std::path::Path;
use std::str::FromStr;

use super::literature::{Design, LiteratureError};
use super::montecarlo::MAX_ROAD_SEED;
use crate::experiment::plots::{self, LinePanel, LineSeriesData, PALETTE, PlotError};
use crate::experiment::pool::{
    Aggregate, FmuPool, Plan, PlanError, Probe, Settable, SettableKind, TimeSeries,
};
use crate::experiment::table::{Num, write_table};
use crate::fmi::{Fmu, ModelDescription};

/// Recorded outputs, in this order.
pub const SIGNALS: [&str; 6] = ["acc_seat", "z_c", "d_1", "d_2", "v_1", "v_2"];

/// Simulated interval, s (MODEL.md §3).
pub const HORIZON: f64 = 5.0;

/// Communication step of the recorded series, s.
pub const STEP: f64 = 1e-3;

/// The road of a response.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Road {
    /// The paper's double bump at 10 m/s (`road_type = 1, v_0 = 10, a = 0`).
    DoubleBump,
    /// The random road of this seed, accelerating from rest (the FMU's defaults).
    Random {
        /// `road_seed`.
        seed: i32,
    },
}

/// Why a response cannot be computed.
#[derive(Debug, thiserror::Error)]
pub enum ResponseError {
    /// A road specification that is not `double-bump`, `random` or `random:SEED`.
    #[error("road `{0}` is not understood; use double-bump, random or random:SEED (e.g. random:7)")]
    BadRoad(String),
    /// A `random:SEED` whose seed is a whole number outside the road seeds.
    #[error(
        "road `{road}`: the seed {seed} is outside the road seeds, 0 to {max} (`road_seed`, as for `mfde montecarlo` and `mfde holdout`); give one in that range, e.g. random:7"
    )]
    RoadSeedRange {
        /// The text given.
        road: String,
        /// The seed asked for.
        seed: i128,
        /// The largest road seed.
        max: i32,
    },
    /// A `--design` that is not `name=value,...`.
    #[error("design `{spec}`: {problem}; write it as k_ss=60000,c_ss=2000,...")]
    BadDesign {
        /// The text given.
        spec: String,
        /// What is wrong with it.
        problem: String,
    },
    /// No design given.
    #[error("no design to simulate; give --design or --point")]
    NoDesign,
    /// The designs do not all set the same parameters.
    #[error(transparent)]
    Design(#[from] LiteratureError),
    /// The plan was refused (unknown parameter, ...).
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// A simulation failed.
    #[error("the simulation of design `{design}` failed: {message}")]
    Simulation {
        /// The design.
        design: String,
        /// The FMU's message.
        message: String,
    },
}

impl FromStr for Road {
    type Err = ResponseError;

    fn from_str(text: &str) -> Result<Road, ResponseError> {
        let bad = || ResponseError::BadRoad(text.to_owned());
        match text.split_once(':') {
            None if text == "double-bump" => Ok(Road::DoubleBump),
            None if text == "random" => Ok(Road::Random { seed: 1 }),
            Some(("random", seed)) => {
                let seed: i128 = seed.parse().map_err(|_| bad())?;
                match i32::try_from(seed) {
                    Ok(seed) if (0..=MAX_ROAD_SEED).contains(&seed) => Ok(Road::Random { seed }),
                    _ => Err(ResponseError::RoadSeedRange {
                        road: text.to_owned(),
                        seed,
                        max: MAX_ROAD_SEED,
                    }),
                }
            }
            _ => Err(bad()),
        }
    }
}

impl Road {
    /// A short description for titles.
    pub fn describe(&self) -> String {
        match self {
            Road::DoubleBump => "double bump at 10 m/s".to_owned(),
            Road::Random { seed } => format!("random road {seed}"),
        }
    }

    /// The parameters this road sets on the FMU: the one definition of each road kind,
    /// for `mfde response`, `mfde paper` and the TUI's design panel.
    pub fn parameters(&self) -> Vec<(&'static str, f64)> {
        match self {
            Road::DoubleBump => vec![("road_type", 1.0), ("v_0", 10.0), ("a", 0.0)],
            Road::Random { seed } => vec![("road_type", 0.0), ("road_seed", f64::from(*seed))],
        }
    }
}

/// Parses `name=value,name=value,...` into a design labelled `label`; every name must
/// be a Real parameter of `model`.
pub fn parse_design(
    spec: &str,
    label: &str,
    model: &ModelDescription,
) -> Result<Design, ResponseError> {
    let bad = |problem: String| ResponseError::BadDesign {
        spec: spec.to_owned(),
        problem,
    };
    let mut assignments: Vec<(String, f64)> = Vec::new();
    for part in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (name, value) = part
            .split_once('=')
            .ok_or_else(|| bad(format!("`{part}` has no `=`")))?;
        let name = name.trim();
        let value: f64 = value
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| bad(format!("the value of `{name}` is not a finite number")))?;
        let settable = Settable::parameter_for(model, name, "design variable")?;
        if settable.kind != SettableKind::Real {
            return Err(bad(format!("`{name}` is not a Real parameter")));
        }
        if assignments.iter().any(|(n, _)| n == name) {
            return Err(bad(format!("`{name}` is given twice")));
        }
        assignments.push((name.to_owned(), value));
    }
    if assignments.is_empty() {
        return Err(bad("no assignment".to_owned()));
    }
    Ok(Design {
        label: label.to_owned(),
        assignments,
    })
}

/// The recorded series of every design on one road.
#[derive(Clone, Debug, PartialEq)]
pub struct Response {
    /// The road.
    pub road: Road,
    /// Design labels.
    pub designs: Vec<String>,
    /// Sample times, s (the same for every design).
    pub time: Vec<f64>,
    /// `values[d][k][i]`: design `d`, signal `SIGNALS[k]`, at `time[i]`.
    pub values: Vec<Vec<Vec<f64>>>,
    /// The unit of each signal, from the model description.
    pub units: Vec<Option<String>>,
}

/// Simulates every design on `road`.
pub fn run_response(fmu: &Fmu, designs: &[Design], road: Road) -> Result<Response, ResponseError> {
    let first = designs.first().ok_or(ResponseError::NoDesign)?;
    let names = first.names();
    let jobs = designs
        .iter()
        .map(|d| d.values_of(&names))
        .collect::<Result<Vec<_>, _>>()?;
    let plan = response_plan(
        fmu.model_description(),
        &[],
        &names,
        Some(road),
        &SIGNALS,
        (0.0, HORIZON),
    )?;
    let pool = FmuPool::new(fmu, plan, designs.len().min(2))?;
    let mut time = Vec::new();
    let mut values = Vec::with_capacity(designs.len());
    for (design, series) in designs.iter().zip(pool.time_series(&jobs)) {
        let series = series.map_err(|e| ResponseError::Simulation {
            design: design.label.clone(),
            message: e.message,
        })?;
        time = series.time;
        values.push(series.values);
    }
    let model = fmu.model_description();
    let units = SIGNALS
        .iter()
        .map(|s| {
            let variable = model.variable(s).ok()?;
            model.unit(variable).map(str::to_owned)
        })
        .collect();
    Ok(Response {
        road,
        designs: designs.iter().map(|d| d.label.clone()).collect(),
        time,
        values,
        units,
    })
}

/// One design's `signals` every [`STEP`] over `interval` (`start_time`, `stop_time`), on
/// `road` set on top of `base` (an evaluation plan's fixed values, its road seed for
/// one; `road = None` keeps that road). The TUI's design panel simulates through here,
/// as [`run_response`] does.
pub fn simulate_design(
    fmu: &Fmu,
    base: &[(Settable, f64)],
    names: &[String],
    design: &[f64],
    road: Option<Road>,
    signals: &[&str],
    interval: (f64, f64),
) -> Result<TimeSeries, ResponseError> {
    let plan = response_plan(
        fmu.model_description(),
        base,
        names,
        road,
        signals,
        interval,
    )?;
    let pool = FmuPool::new(fmu, plan, 1)?;
    let series = pool.time_series(&[design.to_vec()]).pop();
    series
        .expect("one job gives one series")
        .map_err(|e| ResponseError::Simulation {
            design: "the selected design".to_owned(),
            message: e.message,
        })
}

/// The plan of a response: `base`, with the road's parameters replacing or added to it,
/// the design variables as inputs, `signals` read at every communication point.
fn response_plan(
    model: &ModelDescription,
    base: &[(Settable, f64)],
    names: &[String],
    road: Option<Road>,
    signals: &[&str],
    (start_time, stop_time): (f64, f64),
) -> Result<Plan, PlanError> {
    let mut fixed = base.to_vec();
    for (name, value) in road.map(|r| r.parameters()).unwrap_or_default() {
        fixed.retain(|(settable, _)| settable.name != name);
        fixed.push((Settable::parameter(model, name)?, value));
    }
    let inputs = names
        .iter()
        .map(|n| Settable::parameter_for(model, n, "design variable"))
        .collect::<Result<Vec<_>, _>>()?;
    let probes = signals
        .iter()
        .map(|s| Probe::output(model, s, Aggregate::Final))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Plan {
        fixed,
        inputs,
        probes,
        start_time,
        stop_time,
        step: STEP,
    })
}

/// Column names of `response.csv`.
pub fn response_header() -> Vec<String> {
    let mut header = vec!["design".to_owned(), "time".to_owned()];
    header.extend(SIGNALS.iter().map(|s| (*s).to_owned()));
    header
}

/// A row of `response.csv`: one design at one sample time.
#[derive(serde::Serialize)]
struct ResponseRow<'a> {
    design: &'a str,
    time: Num,
    signals: Vec<Num>,
}

/// Writes `response.csv` (one row per design and sample) and `response.svg` (seat
/// acceleration of every design) into `directory`.
pub fn write_response(response: &Response, directory: &Path) -> anyhow::Result<()> {
    let rows = response
        .designs
        .iter()
        .zip(&response.values)
        .flat_map(|(label, signals)| {
            response
                .time
                .iter()
                .enumerate()
                .map(move |(i, &t)| ResponseRow {
                    design: label,
                    time: Num(t),
                    signals: signals.iter().map(|s| Num(s[i])).collect(),
                })
        });
    write_table(&directory.join("response.csv"), &response_header(), rows)?;
    plots::write_svg(&directory.join("response.svg"), &response_svg(response)?)?;
    Ok(())
}

/// Figure 13: seat acceleration over time, one curve per design.
pub fn response_svg(response: &Response) -> Result<String, PlotError> {
    let series = response
        .designs
        .iter()
        .zip(&response.values)
        .enumerate()
        .map(|(k, (label, signals))| LineSeriesData {
            legend: label.clone(),
            color: PALETTE[k % PALETTE.len()],
            points: response
                .time
                .iter()
                .copied()
                .zip(signals[0].iter().copied())
                .collect(),
        })
        .collect();
    let panel = LinePanel {
        title: format!("Seat acceleration on the {}", response.road.describe()),
        x_label: "time [s]".to_owned(),
        y_label: plots::axis_label(SIGNALS[0], response.units[0].as_deref()),
        series,
        x_categories: Vec::new(),
    };
    plots::line_svg(&panel, (1000, 550))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn road_specifications_parse_or_say_what_is_accepted() {
        assert_eq!("double-bump".parse::<Road>().unwrap(), Road::DoubleBump);
        assert_eq!("random".parse::<Road>().unwrap(), Road::Random { seed: 1 });
        assert_eq!(
            "random:42".parse::<Road>().unwrap(),
            Road::Random { seed: 42 }
        );
        for bad in ["bump", "random:x", "double-bump:3", ""] {
            let message = bad.parse::<Road>().unwrap_err().to_string();
            assert!(message.contains("random:SEED"), "{bad}: {message}");
        }
    }

    /// The road seeds of `random:SEED` are the Monte Carlo's, 0 to `i32::MAX`; before,
    /// any `i32` was taken, `random:-1` included.
    #[test]
    fn a_random_road_seed_outside_the_road_seeds_is_refused_naming_the_range() {
        for (text, seed) in [("random:0", 0), ("random:2147483647", i32::MAX)] {
            assert_eq!(text.parse::<Road>().unwrap(), Road::Random { seed });
        }
        for (bad, seed) in [
            ("random:-1", "-1"),
            ("random:2147483648", "2147483648"),
            ("random:-99999999999", "-99999999999"),
        ] {
            let message = bad.parse::<Road>().unwrap_err().to_string();
            for needle in [bad, seed, "0 to 2147483647", "road_seed"] {
                assert!(message.contains(needle), "{needle} in {message}");
            }
        }
    }

    #[test]
    fn the_double_bump_runs_at_a_constant_ten_metres_per_second() {
        let parameters = Road::DoubleBump.parameters();
        assert!(parameters.contains(&("road_type", 1.0)));
        assert!(parameters.contains(&("v_0", 10.0)));
        assert!(parameters.contains(&("a", 0.0)));
    }
}
