//! `documentation/index.html` of the FMU, generated from the variable table (and so from
//! `modelDescription.xml`): every variable with its unit, bounds and meaning.

use vehicle5dof::model_description::{Causality, VARIABLES, Variable, VariableType};

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn number(value: Option<f64>) -> String {
    value.map_or_else(String::new, |v| format!("{v}"))
}

fn row(variable: &Variable) -> String {
    let kind = match variable.variable_type {
        VariableType::Real => "Real".to_owned(),
        VariableType::Integer => "Integer".to_owned(),
        VariableType::Enumeration => {
            let items: Vec<String> = variable
                .items
                .iter()
                .map(|i| format!("{} = {}", i.value, i.name))
                .collect();
            format!("Enumeration ({})", items.join(", "))
        }
    };
    format!(
        "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
        escape(variable.name),
        variable.value_reference,
        escape(&kind),
        escape(variable.unit.unwrap_or("")),
        number(variable.start),
        number(variable.min),
        number(variable.max),
        escape(variable.description),
    )
}

fn section(title: &str, causality: Causality) -> String {
    let rows: String = VARIABLES
        .iter()
        .filter(|v| v.causality == causality)
        .map(row)
        .collect();
    format!(
        "<h2>{title}</h2>\n<table>\n<tr><th>name</th><th>value reference</th><th>type</th><th>unit</th><th>start</th><th>min</th><th>max</th><th>meaning</th></tr>\n{rows}</table>\n"
    )
}

pub fn index_html() -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head><meta charset=\"utf-8\"><title>Vehicle5Dof</title>\n\
         <style>body{{font-family:sans-serif;max-width:72em;margin:2em auto}}table{{border-collapse:collapse}}td,th{{border:1px solid #bbb;padding:0.2em 0.5em;text-align:left}}</style></head>\n\
         <body>\n<h1>Vehicle5Dof</h1>\n\
         <p>5-DOF vehicle vibration model (half car plus seat) as an FMI 2.0 Co-Simulation FMU. \
         The road is a non-stationary random road (<code>road_type = 0</code>), a double bump (1) \
         or the inputs <code>z_p1_in</code>, <code>z_p2_in</code> (2). The peak and RMS outputs \
         aggregate from the start time, so a master may take one large step and read the \
         objectives. Parameters are fixed: set them before <code>fmi2ExitInitializationMode</code>; \
         a value outside [min, max] is refused with fmi2Error.</p>\n{}{}{}</body>\n</html>\n",
        section("Parameters", Causality::Parameter),
        section("Inputs", Causality::Input),
        section("Outputs", Causality::Output),
    )
}
