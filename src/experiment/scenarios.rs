//! Scenario sets: the roads, loads and speeds every design is evaluated on (`[scenarios]`
//! in a configuration).
//!
//! ```toml
//! [scenarios]
//! road_seed = { from = 1, count = 16 }   # an Integer parameter over a range of values
//!
//! [[scenarios.set]]                      # named parameter sets
//! name = "light"
//! parameters = { m_s = 730.0 }
//!
//! [[scenarios.set]]
//! name = "heavy"
//! parameters = { m_s = 930.0 }
//! ```
//!
//! The scenarios are the Cartesian product of every range (in the order of their names)
//! and the sets (in file order): 16 roads × 2 loads = 32 scenarios above, `road_seed`
//! varying slowest. Every design is evaluated on every scenario, the same scenarios for
//! every design (common random numbers), so two designs are compared on the same roads.
//! Scenario parameters are checked against the model description like design variables;
//! a scenario may not set a design variable or a fixed `[parameters]` entry, and every
//! set must give the same parameters.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::config::ParameterValue;
use super::pool::{PlanError, Settable, SettableKind};
use crate::fmi::model_description::ModelDescription;

/// `[scenarios]` as written in TOML.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ScenariosSection {
    /// Named parameter sets, `[[scenarios.set]]`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub set: Vec<ScenarioSetEntry>,
    /// `name = { from, count }` ranges of Integer (or Real) parameters.
    #[serde(flatten)]
    pub ranges: BTreeMap<String, ValueRange>,
}

/// `{ from = 1, count = 16 }`: the values `from, from + 1, ..., from + count - 1`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValueRange {
    /// The first value.
    pub from: i64,
    /// How many values.
    pub count: usize,
}

/// One `[[scenarios.set]]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSetEntry {
    /// Its name in result files.
    pub name: String,
    /// The parameters it sets.
    pub parameters: BTreeMap<String, ParameterValue>,
}

/// One scenario: a value for each of the set's parameters.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Scenario {
    /// E.g. `road_seed=3 heavy`.
    pub label: String,
    /// One value per [`ScenarioSet::parameters`] entry, in that order.
    pub values: Vec<f64>,
}

/// The resolved scenarios of a problem; a problem without `[scenarios]` has one
/// scenario that sets nothing.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScenarioSet {
    /// The parameters the scenarios set, resolved on the model.
    pub parameters: Vec<Settable>,
    /// The scenarios, in evaluation order.
    pub scenarios: Vec<Scenario>,
    /// False for the implicit single scenario of a configuration without
    /// `[scenarios]`: its result columns keep their plain names.
    pub declared: bool,
}

impl ScenarioSet {
    /// One scenario that sets nothing.
    pub fn single() -> ScenarioSet {
        ScenarioSet {
            parameters: Vec::new(),
            scenarios: vec![Scenario {
                label: "nominal".to_owned(),
                values: Vec::new(),
            }],
            declared: false,
        }
    }

    /// Number of scenarios (at least 1).
    pub fn len(&self) -> usize {
        self.scenarios.len()
    }

    /// Never true: a set has at least one scenario.
    pub fn is_empty(&self) -> bool {
        self.scenarios.is_empty()
    }
}

/// Why `[scenarios]` cannot be used; each message says what to change.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// `[scenarios]` with nothing in it, or a range of count 0.
    #[error(
        "[scenarios] {0}: the scenario set is empty; give a range such as `road_seed = {{ from = 1, count = 16 }}` or at least one [[scenarios.set]], or remove [scenarios]"
    )]
    Empty(String),
    /// A name the model does not have, or not a parameter.
    #[error("[scenarios]: {0}")]
    Parameter(#[from] PlanError),
    /// A scenario that would vary a design variable.
    #[error(
        "[scenarios] sets `{0}`, which is a design variable; a scenario may only set parameters the optimizer does not vary: remove it from [scenarios] or from [[design]]"
    )]
    SetsDesignVariable(String),
    /// A scenario parameter also fixed in `[parameters]`.
    #[error("[scenarios] sets `{0}`, which [parameters] fixes too; remove it from [parameters]")]
    AlsoFixed(String),
    /// A parameter set in a range and in the sets, or twice.
    #[error("[scenarios] sets `{0}` twice; keep one")]
    Twice(String),
    /// Sets that set different parameters.
    #[error(
        "[[scenarios.set]] `{set}` sets {found}, but `{first}` sets {expected}; every set must give the same parameters"
    )]
    UnequalSets {
        /// The set that differs.
        set: String,
        /// Its parameters.
        found: String,
        /// The first set.
        first: String,
        /// The first set's parameters.
        expected: String,
    },
    /// Two sets of one name.
    #[error("[[scenarios.set]] `{0}` appears twice; give each set its own name")]
    DuplicateSet(String),
    /// A fraction for an Integer parameter.
    #[error(
        "[[scenarios.set]] `{set}` gives the Integer parameter `{name}` the value {value}; give a whole number"
    )]
    NotWhole {
        /// The set.
        set: String,
        /// The parameter.
        name: String,
        /// The value.
        value: f64,
    },
}

impl ScenariosSection {
    /// Resolves the scenarios on `model`; `design` and `fixed` are the names the
    /// configuration varies and fixes.
    pub fn resolve(
        &self,
        model: &ModelDescription,
        design: &[&str],
        fixed: &[&str],
    ) -> Result<ScenarioSet, ScenarioError> {
        if self.ranges.is_empty() && self.set.is_empty() {
            return Err(ScenarioError::Empty("has no range and no set".to_owned()));
        }
        let set_names: Vec<&String> = self
            .set
            .first()
            .map(|s| s.parameters.keys().collect())
            .unwrap_or_default();
        let mut names: Vec<&str> = self.ranges.keys().map(String::as_str).collect();
        for name in &set_names {
            if names.contains(&name.as_str()) {
                return Err(ScenarioError::Twice((*name).clone()));
            }
            names.push(name);
        }
        let mut parameters = Vec::with_capacity(names.len());
        for name in &names {
            if design.contains(name) {
                return Err(ScenarioError::SetsDesignVariable((*name).to_owned()));
            }
            if fixed.contains(name) {
                return Err(ScenarioError::AlsoFixed((*name).to_owned()));
            }
            parameters.push(Settable::parameter_for(model, name, "scenario parameter")?);
        }
        for (name, range) in &self.ranges {
            if range.count == 0 {
                return Err(ScenarioError::Empty(format!("`{name}` has count = 0")));
            }
        }
        self.check_sets(&set_names, &parameters[self.ranges.len()..])?;

        // The Cartesian product, the first range varying slowest and the sets fastest.
        let mut scenarios = vec![Scenario {
            label: String::new(),
            values: Vec::new(),
        }];
        for (name, range) in &self.ranges {
            scenarios = scenarios
                .iter()
                .flat_map(|s| {
                    (0..range.count).map(move |i| {
                        let value = range.from + i as i64;
                        extend(s, &format!("{name}={value}"), &[value as f64])
                    })
                })
                .collect();
        }
        if !self.set.is_empty() {
            scenarios = scenarios
                .iter()
                .flat_map(|s| {
                    self.set.iter().map(move |set| {
                        let values: Vec<f64> =
                            set.parameters.values().map(|v| v.as_f64()).collect();
                        extend(s, &set.name, &values)
                    })
                })
                .collect();
        }
        Ok(ScenarioSet {
            parameters,
            scenarios,
            declared: true,
        })
    }

    fn check_sets(
        &self,
        first_names: &[&String],
        parameters: &[Settable],
    ) -> Result<(), ScenarioError> {
        let list = |names: Vec<&String>| {
            names
                .iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mut seen: Vec<&str> = Vec::new();
        for set in &self.set {
            if seen.contains(&set.name.as_str()) {
                return Err(ScenarioError::DuplicateSet(set.name.clone()));
            }
            seen.push(&set.name);
            let names: Vec<&String> = set.parameters.keys().collect();
            if names != first_names {
                return Err(ScenarioError::UnequalSets {
                    set: set.name.clone(),
                    found: list(names),
                    first: self.set[0].name.clone(),
                    expected: list(first_names.to_vec()),
                });
            }
            for (settable, value) in parameters.iter().zip(set.parameters.values()) {
                let value = value.as_f64();
                if settable.kind == SettableKind::Integer && value.fract() != 0.0 {
                    return Err(ScenarioError::NotWhole {
                        set: set.name.clone(),
                        name: settable.name.clone(),
                        value,
                    });
                }
            }
        }
        Ok(())
    }
}

fn extend(scenario: &Scenario, label: &str, values: &[f64]) -> Scenario {
    let label = if scenario.label.is_empty() {
        label.to_owned()
    } else {
        format!("{} {label}", scenario.label)
    };
    let mut all = scenario.values.clone();
    all.extend_from_slice(values);
    Scenario { label, values: all }
}
