//! The FMI 2.0 model description (`modelDescription.xml`) as typed Rust values.
//!
//! Parsing happens in two passes: a streaming pass checks that the document is
//! well-formed (so a broken file is reported with its line and column) and reads the
//! root's `fmiVersion` (so an FMI 1.0 or 3.0 file is refused by name, not by a confusing
//! schema error); then serde (quick-xml) fills the structs. Defaults follow the FMI 2.0
//! standard (causality `local`, variability `continuous`, unit factor 1, ...).

use quick_xml::events::Event;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Why a model description could not be read or a lookup in it failed.
#[derive(Debug, thiserror::Error)]
pub enum ModelDescriptionError {
    #[error("cannot read {path}: {source}; check that the file exists and is readable")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error(
        "modelDescription.xml is not well-formed XML at line {line}, column {column}: {message}; fix the file or re-export the FMU"
    )]
    Malformed {
        line: usize,
        column: usize,
        message: String,
    },
    #[error(
        "modelDescription.xml does not match the FMI 2.0 schema: {0}; re-export the FMU with an FMI 2.0 compliant tool"
    )]
    Schema(String),
    #[error("unsupported FMI version {0}: mfde imports FMI 2.0 only")]
    UnsupportedVersion(String),
    #[error(
        "model '{0}' is Model Exchange only (no <CoSimulation> element): mfde imports Co-Simulation FMUs; export the model as an FMI 2.0 Co-Simulation FMU"
    )]
    ModelExchangeOnly(String),
    #[error("no variable named '{name}' in the model; {hint}")]
    UnknownVariable { name: String, hint: String },
}

type Result<T> = std::result::Result<T, ModelDescriptionError>;

/// The root `<fmiModelDescription>` element.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct ModelDescription {
    #[serde(rename(deserialize = "@fmiVersion"))]
    pub fmi_version: String,
    #[serde(rename(deserialize = "@modelName"))]
    pub model_name: String,
    #[serde(rename(deserialize = "@guid"))]
    pub guid: String,
    #[serde(rename(deserialize = "@description"), default)]
    pub description: Option<String>,
    #[serde(rename(deserialize = "@author"), default)]
    pub author: Option<String>,
    #[serde(rename(deserialize = "@version"), default)]
    pub version: Option<String>,
    #[serde(rename(deserialize = "@copyright"), default)]
    pub copyright: Option<String>,
    #[serde(rename(deserialize = "@license"), default)]
    pub license: Option<String>,
    #[serde(rename(deserialize = "@generationTool"), default)]
    pub generation_tool: Option<String>,
    #[serde(rename(deserialize = "@generationDateAndTime"), default)]
    pub generation_date_and_time: Option<String>,
    #[serde(
        rename(deserialize = "@variableNamingConvention"),
        default = "default_naming_convention"
    )]
    pub variable_naming_convention: String,
    #[serde(rename(deserialize = "@numberOfEventIndicators"), default)]
    pub number_of_event_indicators: u32,
    #[serde(rename(deserialize = "CoSimulation"), default)]
    pub co_simulation: Option<CoSimulation>,
    #[serde(rename(deserialize = "ModelExchange"), default)]
    pub model_exchange: Option<ModelExchange>,
    #[serde(rename(deserialize = "UnitDefinitions"), default)]
    pub unit_definitions: UnitDefinitions,
    #[serde(rename(deserialize = "TypeDefinitions"), default)]
    pub type_definitions: TypeDefinitions,
    #[serde(rename(deserialize = "LogCategories"), default)]
    pub log_categories: LogCategories,
    #[serde(rename(deserialize = "DefaultExperiment"), default)]
    pub default_experiment: Option<DefaultExperiment>,
    #[serde(rename(deserialize = "ModelVariables"))]
    pub model_variables: ModelVariables,
    #[serde(rename(deserialize = "ModelStructure"), default)]
    pub model_structure: ModelStructure,
}

fn default_naming_convention() -> String {
    "flat".to_owned()
}

/// The `<CoSimulation>` element: how the FMU may be driven.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct CoSimulation {
    #[serde(rename(deserialize = "@modelIdentifier"))]
    pub model_identifier: String,
    #[serde(rename(deserialize = "@needsExecutionTool"), default)]
    pub needs_execution_tool: bool,
    #[serde(
        rename(deserialize = "@canHandleVariableCommunicationStepSize"),
        default
    )]
    pub can_handle_variable_communication_step_size: bool,
    #[serde(rename(deserialize = "@canInterpolateInputs"), default)]
    pub can_interpolate_inputs: bool,
    #[serde(rename(deserialize = "@maxOutputDerivativeOrder"), default)]
    pub max_output_derivative_order: u32,
    /// Spelled as in the standard's schema ("Asynchronuously").
    #[serde(rename(deserialize = "@canRunAsynchronuously"), default)]
    pub can_run_asynchronuously: bool,
    #[serde(rename(deserialize = "@canBeInstantiatedOnlyOncePerProcess"), default)]
    pub can_be_instantiated_only_once_per_process: bool,
    #[serde(rename(deserialize = "@canNotUseMemoryManagementFunctions"), default)]
    pub can_not_use_memory_management_functions: bool,
    #[serde(rename(deserialize = "@canGetAndSetFMUstate"), default)]
    pub can_get_and_set_fmu_state: bool,
    #[serde(rename(deserialize = "@canSerializeFMUstate"), default)]
    pub can_serialize_fmu_state: bool,
    #[serde(rename(deserialize = "@providesDirectionalDerivative"), default)]
    pub provides_directional_derivative: bool,
}

/// The `<ModelExchange>` element; only its identifier is kept, to explain refusals.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct ModelExchange {
    #[serde(rename(deserialize = "@modelIdentifier"))]
    pub model_identifier: String,
}

#[derive(Clone, Debug, Default, Deserialize, Serialize)]
pub struct UnitDefinitions {
    #[serde(rename(deserialize = "Unit"), default)]
    pub units: Vec<Unit>,
}

/// A unit: `value_in_base_unit = factor * value + offset`, base unit given by SI exponents.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct Unit {
    #[serde(rename(deserialize = "@name"))]
    pub name: String,
    #[serde(rename(deserialize = "BaseUnit"), default)]
    pub base_unit: Option<BaseUnit>,
    #[serde(rename(deserialize = "DisplayUnit"), default)]
    pub display_units: Vec<DisplayUnit>,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct BaseUnit {
    #[serde(rename(deserialize = "@kg"), default)]
    pub kg: i32,
    #[serde(rename(deserialize = "@m"), default)]
    pub m: i32,
    #[serde(rename(deserialize = "@s"), default)]
    pub s: i32,
    #[serde(rename(deserialize = "@A"), default)]
    pub a: i32,
    #[serde(rename(deserialize = "@K"), default)]
    pub k: i32,
    #[serde(rename(deserialize = "@mol"), default)]
    pub mol: i32,
    #[serde(rename(deserialize = "@cd"), default)]
    pub cd: i32,
    #[serde(rename(deserialize = "@rad"), default)]
    pub rad: i32,
    #[serde(rename(deserialize = "@factor"), default = "one")]
    pub factor: f64,
    #[serde(rename(deserialize = "@offset"), default)]
    pub offset: f64,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct DisplayUnit {
    #[serde(rename(deserialize = "@name"))]
    pub name: String,
    #[serde(rename(deserialize = "@factor"), default = "one")]
    pub factor: f64,
    #[serde(rename(deserialize = "@offset"), default)]
    pub offset: f64,
}

fn one() -> f64 {
    1.0
}

#[derive(Clone, Debug, Default, Deserialize, Serialize)]
pub struct TypeDefinitions {
    #[serde(rename(deserialize = "SimpleType"), default)]
    pub simple_types: Vec<SimpleType>,
}

/// A `<SimpleType>`: exactly one of the five type elements is present (checked on load).
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct SimpleType {
    #[serde(rename(deserialize = "@name"))]
    pub name: String,
    #[serde(rename(deserialize = "@description"), default)]
    pub description: Option<String>,
    #[serde(rename(deserialize = "Real"), default)]
    pub real: Option<RealType>,
    #[serde(rename(deserialize = "Integer"), default)]
    pub integer: Option<IntegerType>,
    #[serde(rename(deserialize = "Boolean"), default)]
    pub boolean: Option<Empty>,
    #[serde(rename(deserialize = "String"), default)]
    pub string: Option<Empty>,
    #[serde(rename(deserialize = "Enumeration"), default)]
    pub enumeration: Option<EnumerationType>,
}

/// An element whose attributes mfde does not need.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
pub struct Empty {}

#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct RealType {
    #[serde(rename(deserialize = "@quantity"), default)]
    pub quantity: Option<String>,
    #[serde(rename(deserialize = "@unit"), default)]
    pub unit: Option<String>,
    #[serde(rename(deserialize = "@displayUnit"), default)]
    pub display_unit: Option<String>,
    #[serde(rename(deserialize = "@relativeQuantity"), default)]
    pub relative_quantity: bool,
    #[serde(rename(deserialize = "@min"), default)]
    pub min: Option<f64>,
    #[serde(rename(deserialize = "@max"), default)]
    pub max: Option<f64>,
    #[serde(rename(deserialize = "@nominal"), default)]
    pub nominal: Option<f64>,
    #[serde(rename(deserialize = "@unbounded"), default)]
    pub unbounded: bool,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct IntegerType {
    #[serde(rename(deserialize = "@quantity"), default)]
    pub quantity: Option<String>,
    #[serde(rename(deserialize = "@min"), default)]
    pub min: Option<i32>,
    #[serde(rename(deserialize = "@max"), default)]
    pub max: Option<i32>,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct EnumerationType {
    #[serde(rename(deserialize = "@quantity"), default)]
    pub quantity: Option<String>,
    #[serde(rename(deserialize = "Item"), default)]
    pub items: Vec<EnumerationItem>,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct EnumerationItem {
    #[serde(rename(deserialize = "@name"))]
    pub name: String,
    #[serde(rename(deserialize = "@value"))]
    pub value: i32,
    #[serde(rename(deserialize = "@description"), default)]
    pub description: Option<String>,
}

#[derive(Clone, Debug, Default, Deserialize, Serialize)]
pub struct LogCategories {
    #[serde(rename(deserialize = "Category"), default)]
    pub categories: Vec<LogCategory>,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct LogCategory {
    #[serde(rename(deserialize = "@name"))]
    pub name: String,
    #[serde(rename(deserialize = "@description"), default)]
    pub description: Option<String>,
}

/// The exporter's suggested experiment; every field is optional.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
pub struct DefaultExperiment {
    #[serde(rename(deserialize = "@startTime"), default)]
    pub start_time: Option<f64>,
    #[serde(rename(deserialize = "@stopTime"), default)]
    pub stop_time: Option<f64>,
    #[serde(rename(deserialize = "@tolerance"), default)]
    pub tolerance: Option<f64>,
    #[serde(rename(deserialize = "@stepSize"), default)]
    pub step_size: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize, Serialize)]
pub struct ModelVariables {
    #[serde(rename(deserialize = "ScalarVariable"), default)]
    pub variables: Vec<ScalarVariable>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "camelCase")]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    #[default]
    Local,
    Independent,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "camelCase")]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    #[default]
    Continuous,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "camelCase")]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// A `<ScalarVariable>`: exactly one of the five type elements is present (checked on
/// load, see [`ScalarVariable::kind`]).
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct ScalarVariable {
    #[serde(rename(deserialize = "@name"))]
    pub name: String,
    #[serde(rename(deserialize = "@valueReference"))]
    pub value_reference: u32,
    #[serde(rename(deserialize = "@description"), default)]
    pub description: Option<String>,
    #[serde(rename(deserialize = "@causality"), default)]
    pub causality: Causality,
    #[serde(rename(deserialize = "@variability"), default)]
    pub variability: Variability,
    /// As written in the XML; [`ScalarVariable::effective_initial`] applies the defaults.
    #[serde(rename(deserialize = "@initial"), default)]
    pub initial: Option<Initial>,
    #[serde(rename(deserialize = "@canHandleMultipleSetPerTimeInstant"), default)]
    pub can_handle_multiple_set_per_time_instant: Option<bool>,
    #[serde(rename(deserialize = "Real"), default)]
    pub real: Option<RealAttributes>,
    #[serde(rename(deserialize = "Integer"), default)]
    pub integer: Option<IntegerAttributes>,
    #[serde(rename(deserialize = "Boolean"), default)]
    pub boolean: Option<BooleanAttributes>,
    #[serde(rename(deserialize = "String"), default)]
    pub string: Option<StringAttributes>,
    #[serde(rename(deserialize = "Enumeration"), default)]
    pub enumeration: Option<EnumerationAttributes>,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct RealAttributes {
    #[serde(rename(deserialize = "@declaredType"), default)]
    pub declared_type: Option<String>,
    #[serde(rename(deserialize = "@quantity"), default)]
    pub quantity: Option<String>,
    #[serde(rename(deserialize = "@unit"), default)]
    pub unit: Option<String>,
    #[serde(rename(deserialize = "@displayUnit"), default)]
    pub display_unit: Option<String>,
    #[serde(rename(deserialize = "@min"), default)]
    pub min: Option<f64>,
    #[serde(rename(deserialize = "@max"), default)]
    pub max: Option<f64>,
    #[serde(rename(deserialize = "@nominal"), default)]
    pub nominal: Option<f64>,
    #[serde(rename(deserialize = "@start"), default)]
    pub start: Option<f64>,
    /// 1-based index of the variable this one is the derivative of.
    #[serde(rename(deserialize = "@derivative"), default)]
    pub derivative: Option<u32>,
    #[serde(rename(deserialize = "@reinit"), default)]
    pub reinit: bool,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct IntegerAttributes {
    #[serde(rename(deserialize = "@declaredType"), default)]
    pub declared_type: Option<String>,
    #[serde(rename(deserialize = "@quantity"), default)]
    pub quantity: Option<String>,
    #[serde(rename(deserialize = "@min"), default)]
    pub min: Option<i32>,
    #[serde(rename(deserialize = "@max"), default)]
    pub max: Option<i32>,
    #[serde(rename(deserialize = "@start"), default)]
    pub start: Option<i32>,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct BooleanAttributes {
    #[serde(rename(deserialize = "@declaredType"), default)]
    pub declared_type: Option<String>,
    #[serde(rename(deserialize = "@start"), default)]
    pub start: Option<bool>,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct StringAttributes {
    #[serde(rename(deserialize = "@declaredType"), default)]
    pub declared_type: Option<String>,
    #[serde(rename(deserialize = "@start"), default)]
    pub start: Option<String>,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct EnumerationAttributes {
    /// Required by the standard: the enumeration type holding the items.
    #[serde(rename(deserialize = "@declaredType"))]
    pub declared_type: String,
    #[serde(rename(deserialize = "@quantity"), default)]
    pub quantity: Option<String>,
    #[serde(rename(deserialize = "@min"), default)]
    pub min: Option<i32>,
    #[serde(rename(deserialize = "@max"), default)]
    pub max: Option<i32>,
    #[serde(rename(deserialize = "@start"), default)]
    pub start: Option<i32>,
}

/// The FMI base type of a variable, which selects the get/set function family.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum VariableType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

/// A start value typed by its variable.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Real(v) => write!(f, "{v}"),
            Value::Integer(v) => write!(f, "{v}"),
            Value::Boolean(v) => write!(f, "{v}"),
            Value::String(v) => f.write_str(v),
        }
    }
}

impl ScalarVariable {
    /// The type element that is present; load guarantees there is exactly one.
    pub fn kind(&self) -> VariableType {
        match (
            &self.real,
            &self.integer,
            &self.boolean,
            &self.string,
            &self.enumeration,
        ) {
            (Some(_), ..) => VariableType::Real,
            (_, Some(_), ..) => VariableType::Integer,
            (_, _, Some(_), ..) => VariableType::Boolean,
            (_, _, _, Some(_), _) => VariableType::String,
            _ => VariableType::Enumeration,
        }
    }

    fn type_element_count(&self) -> usize {
        [
            self.real.is_some(),
            self.integer.is_some(),
            self.boolean.is_some(),
            self.string.is_some(),
            self.enumeration.is_some(),
        ]
        .iter()
        .filter(|present| **present)
        .count()
    }

    /// The start value from the XML, if any.
    pub fn start(&self) -> Option<Value> {
        if let Some(r) = &self.real {
            return r.start.map(Value::Real);
        }
        if let Some(i) = &self.integer {
            return i.start.map(Value::Integer);
        }
        if let Some(b) = &self.boolean {
            return b.start.map(Value::Boolean);
        }
        if let Some(s) = &self.string {
            return s.start.clone().map(Value::String);
        }
        self.enumeration
            .as_ref()
            .and_then(|e| e.start.map(Value::Integer))
    }

    /// `initial` with the standard's defaults (FMI 2.0 section 2.2.7, the table of
    /// causality x variability); `None` where `initial` is not allowed (inputs,
    /// independent).
    pub fn effective_initial(&self) -> Option<Initial> {
        if self.initial.is_some() {
            return self.initial;
        }
        use Causality as C;
        use Variability as V;
        match (self.causality, self.variability) {
            (C::Input | C::Independent, _) => None,
            (C::Parameter, _) => Some(Initial::Exact),
            (C::CalculatedParameter, _) => Some(Initial::Calculated),
            (_, V::Constant) => Some(Initial::Exact),
            _ => Some(Initial::Calculated),
        }
    }

    /// The declared type name, whatever the base type.
    pub fn declared_type(&self) -> Option<&str> {
        self.real
            .as_ref()
            .and_then(|r| r.declared_type.as_deref())
            .or(self
                .integer
                .as_ref()
                .and_then(|i| i.declared_type.as_deref()))
            .or(self
                .boolean
                .as_ref()
                .and_then(|b| b.declared_type.as_deref()))
            .or(self
                .string
                .as_ref()
                .and_then(|s| s.declared_type.as_deref()))
            .or(self.enumeration.as_ref().map(|e| e.declared_type.as_str()))
    }
}

/// `<ModelStructure>`: indices are 1-based positions in `ModelVariables`.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
pub struct ModelStructure {
    #[serde(rename(deserialize = "Outputs"), default)]
    pub outputs: UnknownList,
    #[serde(rename(deserialize = "Derivatives"), default)]
    pub derivatives: UnknownList,
    #[serde(rename(deserialize = "InitialUnknowns"), default)]
    pub initial_unknowns: UnknownList,
}

#[derive(Clone, Debug, Default, Deserialize, Serialize)]
pub struct UnknownList {
    #[serde(rename(deserialize = "Unknown"), default)]
    pub unknowns: Vec<Unknown>,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct Unknown {
    #[serde(rename(deserialize = "@index"))]
    pub index: u32,
    /// Space-separated 1-based indices; absent means "depends on all" (standard).
    #[serde(
        rename(deserialize = "@dependencies"),
        default,
        deserialize_with = "space_separated"
    )]
    pub dependencies: Option<Vec<u32>>,
    #[serde(
        rename(deserialize = "@dependenciesKind"),
        default,
        deserialize_with = "space_separated"
    )]
    pub dependencies_kind: Option<Vec<String>>,
}

fn space_separated<'de, D, T>(deserializer: D) -> std::result::Result<Option<Vec<T>>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: std::str::FromStr,
    T::Err: std::fmt::Display,
{
    let text = Option::<String>::deserialize(deserializer)?;
    text.map(|t| {
        t.split_whitespace()
            .map(|item| item.parse::<T>().map_err(serde::de::Error::custom))
            .collect()
    })
    .transpose()
}

impl ModelDescription {
    /// Reads and checks `modelDescription.xml` from a file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| ModelDescriptionError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_xml(&text)
    }

    /// Parses and checks a model description; see the module documentation.
    pub fn from_xml(xml: &str) -> Result<Self> {
        let version = check_well_formed(xml)?;
        if version != "2.0" {
            return Err(ModelDescriptionError::UnsupportedVersion(version));
        }
        let description: ModelDescription = quick_xml::de::from_str(xml)
            .map_err(|e| ModelDescriptionError::Schema(e.to_string()))?;
        description.validate()?;
        Ok(description)
    }

    fn validate(&self) -> Result<()> {
        if self.co_simulation.is_none() {
            return Err(ModelDescriptionError::ModelExchangeOnly(
                self.model_name.clone(),
            ));
        }
        for variable in &self.model_variables.variables {
            if variable.type_element_count() != 1 {
                return Err(ModelDescriptionError::Schema(format!(
                    "variable '{}' must have exactly one of Real, Integer, Boolean, String, Enumeration",
                    variable.name
                )));
            }
        }
        let n_variables = self.model_variables.variables.len() as u32;
        let structure = &self.model_structure;
        for unknown in structure
            .outputs
            .unknowns
            .iter()
            .chain(&structure.derivatives.unknowns)
            .chain(&structure.initial_unknowns.unknowns)
        {
            if unknown.index == 0 || unknown.index > n_variables {
                return Err(ModelDescriptionError::Schema(format!(
                    "ModelStructure refers to variable index {} but there are {n_variables} variables (indices are 1-based)",
                    unknown.index
                )));
            }
        }
        Ok(())
    }

    /// The Co-Simulation capabilities; present after a successful load.
    pub fn co_simulation(&self) -> &CoSimulation {
        self.co_simulation
            .as_ref()
            .expect("ModelDescription::validate guarantees <CoSimulation>")
    }

    pub fn variables(&self) -> &[ScalarVariable] {
        &self.model_variables.variables
    }

    /// Looks a variable up by name; the error suggests close names or lists them all.
    pub fn variable(&self, name: &str) -> Result<&ScalarVariable> {
        self.variables()
            .iter()
            .find(|v| v.name == name)
            .ok_or_else(|| ModelDescriptionError::UnknownVariable {
                name: name.to_owned(),
                hint: self.name_hint(name),
            })
    }

    fn name_hint(&self, name: &str) -> String {
        let names: Vec<&str> = self.variables().iter().map(|v| v.name.as_str()).collect();
        let threshold = (name.chars().count() / 3).max(2);
        // A wrapped model's variables carry a prefix (`vehicle5dof.k_ss`): compare with
        // the last dotted segment too, so `k_ss` finds it.
        let distance = |candidate: &str| {
            let last = candidate.rsplit('.').next().unwrap_or(candidate);
            edit_distance(name, candidate).min(edit_distance(name, last))
        };
        let mut close: Vec<(usize, &str)> = names
            .iter()
            .map(|candidate| (distance(candidate), *candidate))
            .filter(|(distance, _)| *distance <= threshold)
            .collect();
        close.sort();
        if close.is_empty() {
            format!("the variables are: {}", name_list(&names))
        } else {
            let suggestions: Vec<&str> = close.iter().take(3).map(|(_, n)| *n).collect();
            format!("did you mean {}?", suggestions.join(" or "))
        }
    }

    /// The variables with causality `output`, in model order (the default recording).
    pub fn outputs(&self) -> impl Iterator<Item = &ScalarVariable> {
        self.variables()
            .iter()
            .filter(|v| v.causality == Causality::Output)
    }

    pub fn simple_type(&self, name: &str) -> Option<&SimpleType> {
        self.type_definitions
            .simple_types
            .iter()
            .find(|t| t.name == name)
    }

    /// The items of an Enumeration variable's declared type (empty if not found).
    pub fn enumeration_items(&self, variable: &ScalarVariable) -> &[EnumerationItem] {
        variable
            .enumeration
            .as_ref()
            .and_then(|e| self.simple_type(&e.declared_type))
            .and_then(|t| t.enumeration.as_ref())
            .map_or(&[], |e| e.items.as_slice())
    }

    /// The unit of a Real variable, falling back to its declared type's unit.
    pub fn unit<'a>(&'a self, variable: &'a ScalarVariable) -> Option<&'a str> {
        let real = variable.real.as_ref()?;
        real.unit.as_deref().or_else(|| {
            let declared = self.simple_type(real.declared_type.as_deref()?)?;
            declared.real.as_ref()?.unit.as_deref()
        })
    }

    /// `(min, max)` as text, falling back to the declared type's bounds.
    pub fn bounds(&self, variable: &ScalarVariable) -> (Option<String>, Option<String>) {
        let declared = variable.declared_type().and_then(|t| self.simple_type(t));
        let text = |v: Option<f64>| v.map(|x| x.to_string());
        if let Some(r) = &variable.real {
            let t = declared.and_then(|d| d.real.as_ref());
            return (
                text(r.min.or(t.and_then(|t| t.min))),
                text(r.max.or(t.and_then(|t| t.max))),
            );
        }
        let (min, max) = match (&variable.integer, &variable.enumeration) {
            (Some(i), _) => {
                let t = declared.and_then(|d| d.integer.as_ref());
                (
                    i.min.or(t.and_then(|t| t.min)),
                    i.max.or(t.and_then(|t| t.max)),
                )
            }
            (_, Some(e)) => (e.min, e.max),
            _ => (None, None),
        };
        (min.map(|v| v.to_string()), max.map(|v| v.to_string()))
    }
}

/// Streams through the document so that syntax errors carry a position, and returns the
/// root element's `fmiVersion`.
fn check_well_formed(xml: &str) -> Result<String> {
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut version: Option<String> = None;
    let mut depth = 0usize;
    let mut seen_root = false;
    loop {
        let event = reader
            .read_event()
            .map_err(|e| malformed(xml, reader.error_position() as usize, &e.to_string()))?;
        match event {
            Event::Start(ref e) | Event::Empty(ref e) => {
                if depth == 0 {
                    if seen_root {
                        let at = reader.buffer_position() as usize;
                        return Err(malformed(xml, at, "more than one root element"));
                    }
                    seen_root = true;
                    version = root_version(xml, &reader, e)?;
                }
                if matches!(event, Event::Start(_)) {
                    depth += 1;
                }
            }
            Event::End(_) => depth = depth.saturating_sub(1),
            Event::Eof => break,
            _ => {}
        }
    }
    if !seen_root {
        return Err(malformed(
            xml,
            xml.len(),
            "the document has no root element",
        ));
    }
    if depth != 0 {
        return Err(malformed(xml, xml.len(), "unclosed element at end of file"));
    }
    version.ok_or_else(|| {
        ModelDescriptionError::Schema(
            "the root element has no fmiVersion attribute (is this an FMI model description?)"
                .to_owned(),
        )
    })
}

fn root_version(
    xml: &str,
    reader: &quick_xml::Reader<&[u8]>,
    root: &quick_xml::events::BytesStart,
) -> Result<Option<String>> {
    if root.name().as_ref() != b"fmiModelDescription" {
        return Err(ModelDescriptionError::Schema(format!(
            "the root element is <{}>, expected <fmiModelDescription>",
            String::from_utf8_lossy(root.name().as_ref())
        )));
    }
    for attribute in root.attributes() {
        let at = reader.buffer_position() as usize;
        let attribute = attribute.map_err(|e| malformed(xml, at, &e.to_string()))?;
        if attribute.key.as_ref() == b"fmiVersion" {
            let value = attribute
                .unescape_value()
                .map_err(|e| malformed(xml, at, &e.to_string()))?;
            return Ok(Some(value.trim().to_owned()));
        }
    }
    Ok(None)
}

fn malformed(xml: &str, byte_offset: usize, message: &str) -> ModelDescriptionError {
    let (line, column) = line_and_column(xml, byte_offset);
    ModelDescriptionError::Malformed {
        line,
        column,
        message: message.to_owned(),
    }
}

/// 1-based line and column (in characters) of a byte offset.
fn line_and_column(text: &str, byte_offset: usize) -> (usize, usize) {
    let mut end = byte_offset.min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let before = &text[..end];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

/// Levenshtein distance, for "did you mean" suggestions.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut previous: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut current = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let substitution = previous[j] + usize::from(ca != *cb);
            current[j + 1] = substitution.min(previous[j + 1] + 1).min(current[j] + 1);
        }
        previous = current;
    }
    previous[b.len()]
}

/// Most names an error message lists: a large model has tens of thousands of
/// variables, and a message of megabytes helps no one.
const LISTED_NAMES: usize = 20;

/// `names` joined by commas: the first 20 of them and a count of the rest,
/// with where to see them all.
pub fn name_list(names: &[&str]) -> String {
    if names.len() <= LISTED_NAMES {
        return names.join(", ");
    }
    format!(
        "{}, and {} more (`mfde inspect FMU` lists them all)",
        names[..LISTED_NAMES].join(", "),
        names.len() - LISTED_NAMES
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{1}">
  <CoSimulation modelIdentifier="M" canHandleVariableCommunicationStepSize="true"/>
  <TypeDefinitions>
    <SimpleType name="Road"><Enumeration><Item name="random" value="0"/><Item name="bump" value="1"/></Enumeration></SimpleType>
  </TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="k" valueReference="0" causality="parameter" variability="fixed"><Real start="2" unit="N/m"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="road" valueReference="2" causality="parameter" variability="fixed"><Enumeration declaredType="Road" start="1"/></ScalarVariable>
    <ScalarVariable name="z" valueReference="3"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="2" dependencies=""/></Outputs></ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn standard_defaults_apply() {
        let md = ModelDescription::from_xml(MINIMAL).unwrap();
        let z = md.variable("z").unwrap();
        assert_eq!(z.causality, Causality::Local);
        assert_eq!(z.variability, Variability::Continuous);
        assert_eq!(z.effective_initial(), Some(Initial::Calculated));
        assert_eq!(
            md.variable("k").unwrap().effective_initial(),
            Some(Initial::Exact)
        );
        assert_eq!(md.variable_naming_convention, "flat");
        assert_eq!(
            md.model_structure.outputs.unknowns[0].dependencies,
            Some(vec![])
        );
        assert_eq!(md.enumeration_items(md.variable("road").unwrap()).len(), 2);
    }

    #[test]
    fn unknown_name_suggests_close_names() {
        let md = ModelDescription::from_xml(MINIMAL).unwrap();
        let message = md.variable("rod").unwrap_err().to_string();
        assert!(message.contains("did you mean road"), "{message}");
        let message = md.variable("completely_else").unwrap_err().to_string();
        assert!(message.contains("k, y, road, z"), "{message}");
    }

    #[test]
    fn a_large_models_names_are_listed_in_part_with_a_count() {
        let many: String = (0..5000)
            .map(|i| {
                format!(
                    r#"<ScalarVariable name="block{i}.gain" valueReference="{}" causality="parameter" variability="fixed"><Real start="1"/></ScalarVariable>"#,
                    10 + i
                )
            })
            .collect();
        let large = MINIMAL.replace("</ModelVariables>", &format!("{many}</ModelVariables>"));
        let md = ModelDescription::from_xml(&large).unwrap();
        let message = md.variable("completely_else").unwrap_err().to_string();
        assert!(message.len() < 1000, "{} bytes", message.len());
        assert!(message.contains("k, y, road, z, block0.gain"), "{message}");
        assert!(message.contains("and 4984 more"), "{message}");
        assert!(
            message.contains("`mfde inspect FMU` lists them all"),
            "{message}"
        );
        let names = ["a", "b"];
        assert_eq!(name_list(&names), "a, b");
    }

    #[test]
    fn a_wrapped_models_prefixed_name_is_suggested_for_its_bare_name() {
        let wrapped = MINIMAL
            .replace(r#"name="k" "#, r#"name="vehicle5dof.k_ss" "#)
            .replace(r#"name="z" "#, r#"name="vehicle5dof.v_s" "#);
        assert_ne!(wrapped, MINIMAL, "the names were replaced");
        let md = ModelDescription::from_xml(&wrapped).unwrap();
        let message = md.variable("k_ss").unwrap_err().to_string();
        assert!(
            message.contains("did you mean vehicle5dof.k_ss?")
                || message.contains("did you mean vehicle5dof.k_ss or"),
            "{message}"
        );
    }

    #[test]
    fn malformed_xml_reports_line_and_column() {
        let broken = MINIMAL.replace("</ModelVariables>", "</ModelVariable>");
        match ModelDescription::from_xml(&broken) {
            Err(ModelDescriptionError::Malformed { line, .. }) => assert_eq!(line, 12),
            other => panic!("expected a malformed error, got {other:?}"),
        }
    }

    #[test]
    fn edit_distance_counts_edits() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
    }
}
