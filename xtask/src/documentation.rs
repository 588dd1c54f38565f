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

/// The start value as the model description writes it.
fn start(variable: &Variable) -> String {
    match (variable.variable_type, variable.start) {
        (VariableType::Boolean, Some(start)) => (start != 0.0).to_string(),
        (_, start) => number(start),
    }
}

fn row(variable: &Variable) -> String {
    let kind = match variable.variable_type {
        VariableType::Real => "Real".to_owned(),
        VariableType::Integer => "Integer".to_owned(),
        VariableType::Boolean => "Boolean".to_owned(),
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
        start(variable),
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
         a value outside [min, max] is refused with fmi2Error.</p>\n\
         <p>Ride comfort and road holding (aggregated the same way): <code>awk_seat</code>, \
         <code>vdv_seat</code> and <code>crest_seat</code> are the RMS, vibration dose value and \
         crest factor of the seat acceleration weighted with W<sub>k</sub> of ISO 2631-1 \
         (ISO 8041 parameters), <code>acc_seat_wk</code> the weighted acceleration itself; \
         <code>dtl_rms_i</code> and <code>dtl_peak_i</code> are the dynamic tyre force \
         k<sub>pi</sub> (z<sub>pi</sub> - z<sub>i</sub>) over the static wheel load of axle i, \
         <code>lift_off_i</code> the fraction of time in which the total tyre force would be \
         negative. Unit 1 means dimensionless; m/s1.75 is m s<sup>-1.75</sup>. \
         The W<sub>k</sub> filter costs every run its 8 states; a master that reads none of \
         the weighted outputs may set <code>iso_weighting = false</code> to leave it out: \
         the weighted outputs are then NaN and every other output is unchanged.</p>\n{}{}{}</body>\n</html>\n",
        section("Parameters", Causality::Parameter),
        section("Inputs", Causality::Input),
        section("Outputs", Causality::Output),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_output_shows_its_unit_and_meaning() {
        let html = index_html();
        for variable in VARIABLES
            .iter()
            .filter(|v| v.causality == Causality::Output)
        {
            let unit = variable
                .unit
                .unwrap_or_else(|| panic!("{} has no unit", variable.name));
            assert!(!variable.description.is_empty(), "{}", variable.name);
            let row = format!(
                "<tr><td><code>{}</code></td><td>{}</td><td>Real</td><td>{}</td>",
                variable.name,
                variable.value_reference,
                escape(unit)
            );
            assert!(html.contains(&row), "no row {row}");
            assert!(html.contains(&escape(variable.description)));
        }
        for name in [
            "awk_seat",
            "vdv_seat",
            "dtl_peak_2",
            "lift_off_1",
            "acc_seat_wk",
        ] {
            assert!(html.contains(&format!("<code>{name}</code>")), "{name}");
        }
        assert!(html.contains("<td>m/s1.75</td>"));
        assert!(html.contains(
            "<tr><td><code>iso_weighting</code></td><td>31</td><td>Boolean</td><td></td><td>true</td>"
        ));
    }
}
