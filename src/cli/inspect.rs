//! `mfde inspect`: what an FMU is and which variables it has, as a table or as JSON.

use mfde::fmi::model_description::{
    CoSimulation, DefaultExperiment, ModelDescription, ScalarVariable, Value, VariableType,
};
use serde::Serialize;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct InspectArgs {
    /// The FMU (.fmu file or extracted directory).
    pub fmu: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Everything `inspect` shows; one value serves both the table and `--json`.
#[derive(Debug, Serialize)]
struct Inspection<'a> {
    model_name: &'a str,
    fmi_version: &'a str,
    guid: &'a str,
    description: Option<&'a str>,
    generation_tool: Option<&'a str>,
    generation_date_and_time: Option<&'a str>,
    capabilities: &'a CoSimulation,
    default_experiment: Option<&'a DefaultExperiment>,
    variables: Vec<VariableRow<'a>>,
}

#[derive(Debug, Serialize)]
struct VariableRow<'a> {
    name: &'a str,
    value_reference: u32,
    #[serde(rename = "type")]
    kind: VariableType,
    causality: mfde::fmi::model_description::Causality,
    variability: mfde::fmi::model_description::Variability,
    start: Option<Value>,
    unit: Option<&'a str>,
    min: Option<String>,
    max: Option<String>,
    description: Option<&'a str>,
}

fn variable_row<'a>(model: &'a ModelDescription, variable: &'a ScalarVariable) -> VariableRow<'a> {
    let (min, max) = model.bounds(variable);
    VariableRow {
        name: &variable.name,
        value_reference: variable.value_reference,
        kind: variable.kind(),
        causality: variable.causality,
        variability: variable.variability,
        start: variable.start(),
        unit: model.unit(variable),
        min,
        max,
        description: variable.description.as_deref(),
    }
}

pub fn run(args: &InspectArgs) -> anyhow::Result<()> {
    let model = mfde::fmi::read_model_description(&args.fmu)
        .map_err(|error| crate::session::naming_the_file(&error, &args.fmu, "cannot inspect"))?;
    let inspection = Inspection {
        model_name: &model.model_name,
        fmi_version: &model.fmi_version,
        guid: &model.guid,
        description: model.description.as_deref(),
        generation_tool: model.generation_tool.as_deref(),
        generation_date_and_time: model.generation_date_and_time.as_deref(),
        capabilities: model.co_simulation(),
        default_experiment: model.default_experiment.as_ref(),
        variables: model
            .variables()
            .iter()
            .map(|v| variable_row(&model, v))
            .collect(),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&inspection)?);
    } else {
        print!("{}", render_text(&inspection));
    }
    Ok(())
}

fn render_text(inspection: &Inspection<'_>) -> String {
    let none = "-";
    let mut out = String::new();
    let mut field = |label: &str, value: &str| out.push_str(&format!("{label:<20}{value}\n"));
    field("Model", inspection.model_name);
    field("FMI version", inspection.fmi_version);
    field("GUID", inspection.guid);
    field("Description", inspection.description.unwrap_or(none));
    field(
        "Generation tool",
        inspection.generation_tool.unwrap_or(none),
    );
    field(
        "Generated",
        inspection.generation_date_and_time.unwrap_or(none),
    );
    field("Capabilities", &capabilities(inspection.capabilities));
    field(
        "Default experiment",
        &experiment(inspection.default_experiment),
    );
    out.push('\n');
    out.push_str(&variable_table(&inspection.variables));
    out
}

fn capabilities(cs: &CoSimulation) -> String {
    let flags = [
        ("needsExecutionTool", cs.needs_execution_tool),
        (
            "canHandleVariableCommunicationStepSize",
            cs.can_handle_variable_communication_step_size,
        ),
        ("canInterpolateInputs", cs.can_interpolate_inputs),
        ("canRunAsynchronuously", cs.can_run_asynchronuously),
        (
            "canBeInstantiatedOnlyOncePerProcess",
            cs.can_be_instantiated_only_once_per_process,
        ),
        (
            "canNotUseMemoryManagementFunctions",
            cs.can_not_use_memory_management_functions,
        ),
        ("canGetAndSetFMUstate", cs.can_get_and_set_fmu_state),
        ("canSerializeFMUstate", cs.can_serialize_fmu_state),
        (
            "providesDirectionalDerivative",
            cs.provides_directional_derivative,
        ),
    ];
    let mut set: Vec<String> = flags
        .iter()
        .filter(|(_, on)| *on)
        .map(|(n, _)| (*n).to_owned())
        .collect();
    set.push(format!(
        "maxOutputDerivativeOrder={}",
        cs.max_output_derivative_order
    ));
    format!(
        "Co-Simulation (modelIdentifier {}): {}",
        cs.model_identifier,
        set.join(", ")
    )
}

fn experiment(experiment: Option<&DefaultExperiment>) -> String {
    let Some(e) = experiment else {
        return "-".to_owned();
    };
    let text = |v: Option<f64>| v.map_or("-".to_owned(), |x| x.to_string());
    format!(
        "start {} s, stop {} s, step {} s, tolerance {}",
        text(e.start_time),
        text(e.stop_time),
        text(e.step_size),
        text(e.tolerance)
    )
}

fn variable_table(rows: &[VariableRow<'_>]) -> String {
    let header = [
        "name",
        "causality",
        "variability",
        "type",
        "start",
        "unit",
        "min",
        "max",
        "description",
    ];
    let cells: Vec<[String; 9]> = rows
        .iter()
        .map(|r| {
            let text = |v: Option<&str>| v.unwrap_or("").to_owned();
            [
                r.name.to_owned(),
                format!("{:?}", r.causality).to_lowercase(),
                format!("{:?}", r.variability).to_lowercase(),
                format!("{:?}", r.kind),
                r.start.as_ref().map_or(String::new(), |v| v.to_string()),
                text(r.unit),
                r.min.clone().unwrap_or_default(),
                r.max.clone().unwrap_or_default(),
                text(r.description),
            ]
        })
        .collect();
    let mut widths = header.map(str::len);
    for row in &cells {
        for (width, cell) in widths.iter_mut().zip(row) {
            *width = (*width).max(cell.chars().count());
        }
    }
    let mut out = format!("Variables ({}):\n", rows.len());
    let mut line = |row: &[String]| {
        let padded: Vec<String> = row
            .iter()
            .zip(widths)
            .map(|(c, w)| format!("{c:<w$}"))
            .collect();
        out.push_str(padded.join("  ").trim_end());
        out.push('\n');
    };
    line(&header.map(str::to_owned));
    for row in &cells {
        line(row);
    }
    out
}
