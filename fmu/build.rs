//! Generates the Rust variable table from `modelDescription/modelDescription.xml` (the one
//! source of the FMU's interface) and compiles the C logger shim used by the ABI tests.

#[path = "src/guid.rs"]
mod guid;

use serde::Deserialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Deserialize)]
struct FmiModelDescription {
    #[serde(rename = "@guid")]
    guid: String,
    #[serde(rename = "TypeDefinitions")]
    type_definitions: TypeDefinitions,
    #[serde(rename = "LogCategories")]
    log_categories: LogCategories,
    #[serde(rename = "ModelVariables")]
    model_variables: ModelVariables,
}

#[derive(Deserialize)]
struct TypeDefinitions {
    #[serde(rename = "SimpleType", default)]
    simple_types: Vec<SimpleType>,
}

#[derive(Deserialize)]
struct SimpleType {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "Enumeration")]
    enumeration: Option<EnumerationType>,
}

#[derive(Deserialize)]
struct EnumerationType {
    #[serde(rename = "Item", default)]
    items: Vec<Item>,
}

#[derive(Deserialize)]
struct Item {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@value")]
    value: i32,
    #[serde(rename = "@description", default)]
    description: String,
}

#[derive(Deserialize)]
struct LogCategories {
    #[serde(rename = "Category", default)]
    categories: Vec<Category>,
}

#[derive(Deserialize)]
struct Category {
    #[serde(rename = "@name")]
    name: String,
}

#[derive(Deserialize)]
struct ModelVariables {
    #[serde(rename = "ScalarVariable", default)]
    variables: Vec<ScalarVariable>,
}

#[derive(Deserialize)]
struct ScalarVariable {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@description", default)]
    description: String,
    #[serde(rename = "@causality")]
    causality: String,
    #[serde(rename = "@variability")]
    variability: String,
    #[serde(rename = "Real")]
    real: Option<TypedAttributes>,
    #[serde(rename = "Integer")]
    integer: Option<TypedAttributes>,
    #[serde(rename = "Enumeration")]
    enumeration: Option<TypedAttributes>,
    #[serde(rename = "Boolean")]
    boolean: Option<BooleanAttributes>,
}

#[derive(Deserialize)]
struct BooleanAttributes {
    #[serde(rename = "@start")]
    start: Option<bool>,
}

#[derive(Deserialize)]
struct TypedAttributes {
    #[serde(rename = "@declaredType")]
    declared_type: Option<String>,
    #[serde(rename = "@unit")]
    unit: Option<String>,
    #[serde(rename = "@start")]
    start: Option<f64>,
    #[serde(rename = "@min")]
    min: Option<f64>,
    #[serde(rename = "@max")]
    max: Option<f64>,
}

fn main() {
    let manifest_dir =
        PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let xml_path = manifest_dir.join("../modelDescription/modelDescription.xml");
    println!("cargo:rerun-if-changed={}", xml_path.display());
    println!("cargo:rerun-if-changed=src/guid.rs");
    let out_dir = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));

    let source = std::fs::read_to_string(&xml_path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", xml_path.display()));
    let description: FmiModelDescription = quick_xml::de::from_str(&source).unwrap_or_else(|e| {
        panic!(
            "{} is not a valid model description: {e}",
            xml_path.display()
        )
    });
    assert_eq!(
        description.guid,
        guid::GUID_PLACEHOLDER,
        "the source model description must carry guid=\"{}\"; the GUID is computed from it",
        guid::GUID_PLACEHOLDER
    );
    let code = generate(&description, &source, &xml_path);
    std::fs::write(out_dir.join("model_description.rs"), code)
        .expect("cannot write the generated table");

    compile_test_logger(&out_dir);
}

fn generate(description: &FmiModelDescription, source: &str, xml_path: &Path) -> String {
    let mut variables: Vec<&ScalarVariable> =
        description.model_variables.variables.iter().collect();
    variables.sort_by_key(|v| v.value_reference);
    for pair in variables.windows(2) {
        assert_ne!(
            pair[0].value_reference, pair[1].value_reference,
            "{} and {} share a value reference",
            pair[0].name, pair[1].name
        );
    }
    let mut code = String::new();
    writeln!(
        code,
        "/// GUID of this model description (FNV-1a-128 of the source text)."
    )
    .unwrap();
    writeln!(code, "pub const GUID: &str = {:?};", guid::guid_of(source)).unwrap();
    writeln!(
        code,
        "/// The source text of the model description, with the GUID placeholder."
    )
    .unwrap();
    writeln!(
        code,
        "pub const MODEL_DESCRIPTION_SOURCE: &str = include_str!({:?});",
        xml_path
            .canonicalize()
            .expect("the XML exists")
            .display()
            .to_string()
    )
    .unwrap();
    writeln!(
        code,
        "/// The log categories declared in the model description."
    )
    .unwrap();
    let categories: Vec<String> = description
        .log_categories
        .categories
        .iter()
        .map(|c| format!("{:?}", c.name))
        .collect();
    writeln!(
        code,
        "pub static LOG_CATEGORIES: &[&str] = &[{}];",
        categories.join(", ")
    )
    .unwrap();
    writeln!(code, "/// Every variable, sorted by value reference.").unwrap();
    writeln!(code, "pub static VARIABLES: &[Variable] = &[").unwrap();
    for variable in &variables {
        write_variable(&mut code, variable, &description.type_definitions);
    }
    writeln!(code, "];").unwrap();
    writeln!(
        code,
        "/// The value reference of each variable, named after it."
    )
    .unwrap();
    writeln!(code, "pub mod vr {{").unwrap();
    for variable in &variables {
        writeln!(
            code,
            "    pub const {}: u32 = {};",
            variable.name.to_uppercase(),
            variable.value_reference
        )
        .unwrap();
    }
    writeln!(code, "}}").unwrap();
    code
}

fn write_variable(code: &mut String, variable: &ScalarVariable, types: &TypeDefinitions) {
    // A Boolean's start travels as 0 or 1, like an Integer's.
    let boolean = variable.boolean.as_ref().map(|b| TypedAttributes {
        declared_type: None,
        unit: None,
        start: b.start.map(|start| f64::from(u8::from(start))),
        min: None,
        max: None,
    });
    let (variable_type, attributes) = match (
        &variable.real,
        &variable.integer,
        &variable.enumeration,
        &boolean,
    ) {
        (Some(a), None, None, None) => ("Real", a),
        (None, Some(a), None, None) => ("Integer", a),
        (None, None, Some(a), None) => ("Enumeration", a),
        (None, None, None, Some(a)) => ("Boolean", a),
        _ => panic!(
            "{} must have exactly one of Real, Integer, Enumeration, Boolean",
            variable.name
        ),
    };
    let items: &[Item] = match variable_type {
        "Enumeration" => {
            let declared = attributes
                .declared_type
                .as_deref()
                .unwrap_or_else(|| panic!("{} needs a declaredType", variable.name));
            let simple_type = types
                .simple_types
                .iter()
                .find(|t| t.name == declared)
                .unwrap_or_else(|| panic!("type {declared} of {} is not declared", variable.name));
            &simple_type
                .enumeration
                .as_ref()
                .unwrap_or_else(|| panic!("type {declared} is not an Enumeration"))
                .items
        }
        _ => &[],
    };
    let item_values = items.iter().map(|i| f64::from(i.value));
    let min = attributes
        .min
        .or_else(|| item_values.clone().reduce(f64::min));
    let max = attributes.max.or_else(|| item_values.reduce(f64::max));
    let causality = match variable.causality.as_str() {
        "parameter" => "Parameter",
        "input" => "Input",
        "output" => "Output",
        other => panic!(
            "{}: causality {other} is not supported by the generator",
            variable.name
        ),
    };
    let variability = match variable.variability.as_str() {
        "fixed" => "Fixed",
        "continuous" => "Continuous",
        other => panic!(
            "{}: variability {other} is not supported by the generator",
            variable.name
        ),
    };
    let item_code: Vec<String> = items
        .iter()
        .map(|i| {
            format!(
                "EnumerationItem {{ name: {:?}, value: {}, description: {:?} }}",
                i.name, i.value, i.description
            )
        })
        .collect();
    writeln!(
        code,
        "    Variable {{ value_reference: {}, name: {:?}, variable_type: VariableType::{variable_type}, causality: Causality::{causality}, variability: Variability::{variability}, start: {}, min: {}, max: {}, unit: {:?}, description: {:?}, items: &[{}] }},",
        variable.value_reference,
        variable.name,
        option_f64(attributes.start),
        option_f64(min),
        option_f64(max),
        attributes.unit,
        variable.description,
        item_code.join(", "),
    )
    .unwrap();
}

fn option_f64(value: Option<f64>) -> String {
    match value {
        Some(v) => format!("Some({v:?}_f64)"),
        None => "None".to_owned(),
    }
}

/// The ABI tests and the valgrind driver need a C-variadic logger, which stable Rust
/// cannot define. The shim is linked into test and example targets only, never into the
/// FMU.
fn compile_test_logger(out_dir: &Path) {
    let shim = "tests/support/test_logger.c";
    println!("cargo:rerun-if-changed={shim}");
    cc::Build::new()
        .file(shim)
        .cargo_metadata(false)
        .warnings(true)
        .compile("vehicle5dof_test_logger");
    let archive = out_dir.join("libvehicle5dof_test_logger.a");
    println!("cargo:rustc-link-arg-tests={}", archive.display());
    println!("cargo:rustc-link-arg-examples={}", archive.display());
}
