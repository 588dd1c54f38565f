//! `mfde inspect` and `mfde simulate` on the TestOscillator FMU and its broken variants,
//! driven through the real binary.

use mfde_test_support::testfmu as builder;

use crate::mfde;
use builder::{Recipe, XML, assert_clean_failure, build_fmu, oscillator, read_csv, stderr, stdout};

fn temp() -> tempfile::TempDir {
    tempfile::tempdir().expect("a temporary directory")
}

fn path_str(path: &std::path::Path) -> &str {
    path.to_str().expect("temporary paths are UTF-8")
}

/// The model description with its `<CoSimulation .../>` element replaced.
fn with_co_simulation_replaced(replacement: &str) -> String {
    let start = XML.find("<CoSimulation").unwrap();
    let end = start + XML[start..].find("/>").unwrap() + 2;
    format!("{}{replacement}{}", &XML[..start], &XML[end..])
}

#[test]
fn inspect_lists_model_capabilities_and_variables() {
    let dir = temp();
    let fmu = oscillator(dir.path());
    let output = mfde(&["inspect", path_str(&fmu)]);
    assert!(output.status.success(), "{}", stderr(&output));
    let text = stdout(&output);
    for fragment in [
        "TestOscillator",
        builder::GUID,
        "hand-written",
        "canInterpolateInputs",
        "canSerializeFMUstate",
        "stop 2 s, step 0.01 s",
        "Variables (11)",
    ] {
        assert!(text.contains(fragment), "missing {fragment:?} in:\n{text}");
    }
    let k_line = text
        .lines()
        .find(|l| l.starts_with("k "))
        .expect("a row for k");
    for cell in [
        "parameter",
        "fixed",
        "Real",
        "N/m",
        "1000000",
        "Stiffness per mass",
    ] {
        assert!(k_line.contains(cell), "missing {cell:?} in {k_line:?}");
    }
    let x_line = text
        .lines()
        .find(|l| l.starts_with("x "))
        .expect("a row for x");
    assert!(
        x_line.contains(" m "),
        "unit from the declared type: {x_line:?}"
    );
}

#[test]
fn inspect_json_is_machine_readable() {
    let dir = temp();
    let fmu = oscillator(dir.path());
    let output = mfde(&["inspect", "--json", path_str(&fmu)]);
    assert!(output.status.success(), "{}", stderr(&output));
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).expect("valid JSON");
    assert_eq!(json["model_name"], "TestOscillator");
    assert_eq!(json["capabilities"]["can_get_and_set_fmu_state"], true);
    let variables = json["variables"].as_array().unwrap();
    let integrator = variables
        .iter()
        .find(|v| v["name"] == "integrator")
        .unwrap();
    assert_eq!(integrator["type"], "Enumeration");
    assert_eq!(integrator["start"], 1);
    assert_eq!(json["default_experiment"]["stop_time"], 2.0);
}

#[test]
fn simulate_follows_the_oscillator_solution() {
    let dir = temp();
    let fmu = oscillator(dir.path());
    let output = mfde(&[
        "simulate",
        path_str(&fmu),
        "--stop-time",
        "3.145",
        "--output-interval",
        "0.01",
        "--set",
        "d=0",
        "--set",
        "integrator=semi_implicit_euler",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let (header, rows) = read_csv(&stdout(&output));
    assert_eq!(header, ["time", "x", "v", "steps", "positive"]);
    assert_eq!(
        rows.len(),
        316,
        "t = 0, 0.01, ..., 3.14 and the shortened last step"
    );
    let last = rows.last().unwrap();
    assert_eq!(
        last[0], 3.145,
        "the last step ends exactly at the stop time"
    );
    assert!((rows[100][0] - 1.0).abs() < 1e-15);
    for row in &rows {
        assert!(
            (row[1] - row[0].cos()).abs() < 2e-3,
            "x({}) = {} vs cos",
            row[0],
            row[1]
        );
    }
    assert_eq!(last[3], 315.0, "one step per communication point");
    assert_eq!(last[4], 0.0, "x(pi) = -1 is not positive");
}

#[test]
fn simulate_ends_where_the_model_terminates_itself() {
    // `-DTERMINATE_AT_FAIL_TIME`: the step passing fail_at_time ends there with
    // fmi2Discard and fmi2Terminated; the run ends at fmi2LastSuccessfulTime, cleanly.
    let dir = temp();
    let recipe = Recipe {
        cflags: &["-DTERMINATE_AT_FAIL_TIME"],
        ..Recipe::default()
    };
    let fmu = build_fmu(dir.path(), "Terminating", recipe);
    let output = mfde(&[
        "simulate",
        path_str(&fmu),
        "--stop-time",
        "1",
        "--output-interval",
        "0.1",
        "--set",
        "fail_at_time=0.55",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let (_, rows) = read_csv(&stdout(&output));
    let times: Vec<f64> = rows.iter().map(|row| row[0]).collect();
    assert_eq!(times.last(), Some(&0.55), "{times:?}");
    assert_eq!(times.len(), 7, "0, 0.1, ..., 0.5, then 0.55: {times:?}");
}

#[test]
fn simulate_reads_inputs_and_writes_selected_outputs() {
    let dir = temp();
    let fmu = oscillator(dir.path());
    let input = dir.path().join("in.csv");
    // A ramp u = t on a critically damped oscillator (k = 100, d = 20): after the
    // transient x = (t - d/k) / k; once u is held at 1, x settles at 1/k.
    std::fs::write(&input, "time,u\n0,0\n1,1\n").unwrap();
    let out = dir.path().join("out.csv");
    let output = mfde(&[
        "simulate",
        path_str(&fmu),
        "--stop-time",
        "2",
        "--output-interval",
        "0.01",
        "--set",
        "k=100",
        "--set",
        "d=20",
        "--set",
        "x0=0",
        "--input",
        path_str(&input),
        "--input-derivatives",
        "--output-variables",
        "steps,x",
        "--output",
        path_str(&out),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.starts_with("\"time\",\"x\",\"steps\"\n"),
        "fmpy order: Real before Integer"
    );
    let (_, rows) = read_csv(&text);
    let at = |t: f64| rows.iter().find(|r| (r[0] - t).abs() < 1e-9).unwrap()[1];
    assert!((at(0.9) - 0.7 / 100.0).abs() < 2e-4, "x(0.9) = {}", at(0.9));
    assert!(
        (at(2.0) - 1.0 / 100.0).abs() < 2e-4,
        "input held after its last sample"
    );
}

#[test]
fn fmu_error_mid_run_carries_its_logged_message() {
    let dir = temp();
    let fmu = oscillator(dir.path());
    let output = mfde(&["simulate", path_str(&fmu), "--set", "fail_at_time=0.5"]);
    assert_clean_failure(
        &output,
        &[
            "fmi2DoStep at t = 0.5",
            "fmi2Error",
            "100% of the budget used (fail_at_time=0.5)",
        ],
    );
    // 1500 characters of tail prove that long messages are not truncated.
    assert!(stderr(&output).contains(&format!("{}|end", "x".repeat(1500))));
    // The CSV is streamed while the FMU runs, yet a failed run leaves no file (and no
    // temporary one) behind.
    let csv = dir.path().join("out.csv");
    let output = mfde(&[
        "simulate",
        path_str(&fmu),
        "--set",
        "fail_at_time=0.5",
        "--output-interval",
        "1e-4",
        "--output",
        path_str(&csv),
    ]);
    assert_clean_failure(&output, &["fmi2DoStep at t = 0.5"]);
    assert!(!csv.exists());
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|entry| entry.unwrap().file_name())
        .filter(|name| {
            name.to_string_lossy()
                .starts_with(mfde::experiment::output::TEMPORARY_PREFIX)
        })
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

#[test]
fn unknown_variable_suggests_a_name() {
    let dir = temp();
    let fmu = oscillator(dir.path());
    let output = mfde(&["simulate", path_str(&fmu), "--set", "fail_at_tim=1"]);
    assert_clean_failure(
        &output,
        &[
            "no variable named 'fail_at_tim'",
            "did you mean fail_at_time",
        ],
    );
}

#[test]
fn start_values_are_parsed_with_the_variable_type() {
    let dir = temp();
    let fmu = oscillator(dir.path());
    let output = mfde(&["simulate", path_str(&fmu), "--set", "k=stiff"]);
    assert_clean_failure(&output, &["'stiff' is not a number"]);
    let output = mfde(&["simulate", path_str(&fmu), "--set", "integrator=rk4"]);
    assert_clean_failure(&output, &["1=semi_implicit_euler, 2=reserved"]);
    let output = mfde(&["simulate", path_str(&fmu), "--set", "k"]);
    assert_clean_failure(&output, &["expected NAME=VALUE"]);
    let output = mfde(&["simulate", path_str(&fmu), "--set", "x=1"]);
    assert_clean_failure(&output, &["'x' is calculated by the FMU"]);
}

#[test]
fn missing_symbol_is_named() {
    let dir = temp();
    let recipe = Recipe {
        cflags: &["-DOMIT_CANCEL_STEP"],
        ..Recipe::default()
    };
    let fmu = build_fmu(dir.path(), "NoCancel", recipe);
    assert_clean_failure(
        &mfde(&["simulate", path_str(&fmu)]),
        &["does not export fmi2CancelStep"],
    );
}

#[test]
fn guid_mismatch_reports_the_fmu_message() {
    let dir = temp();
    let xml = XML.replace(builder::GUID, "{00000000-0000-0000-0000-000000000000}");
    let fmu = build_fmu(
        dir.path(),
        "OtherGuid",
        Recipe {
            xml: Some(xml),
            ..Recipe::default()
        },
    );
    assert_clean_failure(
        &mfde(&["simulate", path_str(&fmu)]),
        &[
            "fmi2Instantiate",
            "returned no instance",
            "does not match the compiled GUID",
        ],
    );
}

#[test]
fn missing_platform_lists_the_platforms_present() {
    let dir = temp();
    let fmu = build_fmu(
        dir.path(),
        "WinOnly",
        Recipe {
            platform: "win64",
            ..Recipe::default()
        },
    );
    assert_clean_failure(
        &mfde(&["simulate", path_str(&fmu)]),
        &["no binary for linux64", "platforms present: win64"],
    );
}

#[test]
fn a_binary_not_named_after_the_model_identifier_is_named_with_the_fix() {
    let dir = temp();
    let xml = XML.replace(
        r#"modelIdentifier="TestOscillator""#,
        r#"modelIdentifier="Oscillator""#,
    );
    assert_ne!(xml, XML, "the identifier was replaced");
    let fmu = build_fmu(
        dir.path(),
        "Renamed",
        Recipe {
            xml: Some(xml),
            ..Recipe::default()
        },
    );
    assert_clean_failure(
        &mfde(&["simulate", path_str(&fmu)]),
        &[
            "binaries/linux64/Oscillator.so",
            "after the modelIdentifier `Oscillator`",
            "binaries/linux64 holds TestOscillator.so",
        ],
    );
}

#[test]
fn model_exchange_only_is_refused() {
    let dir = temp();
    let xml = with_co_simulation_replaced(r#"<ModelExchange modelIdentifier="TestOscillator"/>"#);
    let fmu = build_fmu(
        dir.path(),
        "MeOnly",
        Recipe {
            xml: Some(xml),
            ..Recipe::default()
        },
    );
    assert_clean_failure(
        &mfde(&["inspect", path_str(&fmu)]),
        &["Model Exchange only", "Co-Simulation"],
    );
}

#[test]
fn other_fmi_versions_are_refused_by_name() {
    for version in ["1.0", "3.0"] {
        let dir = temp();
        let xml = XML.replace("fmiVersion=\"2.0\"", &format!("fmiVersion=\"{version}\""));
        let fmu = build_fmu(
            dir.path(),
            "OtherVersion",
            Recipe {
                xml: Some(xml),
                ..Recipe::default()
            },
        );
        assert_clean_failure(
            &mfde(&["simulate", path_str(&fmu)]),
            &[&format!(
                "unsupported FMI version {version}: mfde imports FMI 2.0 only"
            )],
        );
    }
}

#[test]
fn malformed_xml_reports_line_and_column() {
    let dir = temp();
    let xml = XML.replace("</ModelVariables>", "</ModelVariablez>");
    let line = XML
        .lines()
        .position(|l| l.contains("</ModelVariables>"))
        .unwrap()
        + 1;
    let fmu = build_fmu(
        dir.path(),
        "Malformed",
        Recipe {
            xml: Some(xml),
            ..Recipe::default()
        },
    );
    assert_clean_failure(
        &mfde(&["inspect", path_str(&fmu)]),
        &["not well-formed XML", &format!("at line {line}, column")],
    );
}

#[test]
fn missing_model_description_is_reported() {
    let dir = temp();
    let fmu = build_fmu(
        dir.path(),
        "NoXml",
        Recipe {
            xml: None,
            ..Recipe::default()
        },
    );
    assert_clean_failure(
        &mfde(&["inspect", path_str(&fmu)]),
        &["no modelDescription.xml"],
    );
}

#[test]
fn a_file_that_is_not_a_zip_is_reported() {
    let dir = temp();
    let fmu = dir.path().join("text.fmu");
    std::fs::write(&fmu, "this is not a zip archive").unwrap();
    assert_clean_failure(
        &mfde(&["simulate", path_str(&fmu)]),
        &["not a valid FMU (zip) archive"],
    );
    let missing = dir.path().join("missing.fmu");
    assert_clean_failure(&mfde(&["inspect", path_str(&missing)]), &["cannot open"]);
}

#[test]
fn an_entry_escaping_the_directory_is_refused() {
    let dir = temp();
    let recipe = Recipe {
        extra_entries: vec![("../evil".to_owned(), b"owned".to_vec())],
        ..Recipe::default()
    };
    let fmu = build_fmu(dir.path(), "Evil", recipe);
    assert_clean_failure(
        &mfde(&["simulate", path_str(&fmu)]),
        &["'../evil'", "outside"],
    );
}

#[test]
fn bad_settings_and_input_files_are_explained() {
    let dir = temp();
    let fmu = oscillator(dir.path());
    let fmu = path_str(&fmu);
    let backwards = mfde(&["simulate", fmu, "--start-time", "2", "--stop-time", "1"]);
    assert_clean_failure(&backwards, &["must be finite and after the start time"]);
    let zero_interval = mfde(&["simulate", fmu, "--output-interval", "0"]);
    assert_clean_failure(
        &zero_interval,
        &["output interval must be a positive number"],
    );
    let input = dir.path().join("in.csv");
    std::fs::write(&input, "time,k\n0,1\n").unwrap();
    let not_an_input = mfde(&["simulate", fmu, "--input", path_str(&input)]);
    assert_clean_failure(&not_an_input, &["column 'k' is not an input", "Parameter"]);
    std::fs::write(&input, "time,u\n1,1\n0,2\n").unwrap();
    let backwards_time = mfde(&["simulate", fmu, "--input", path_str(&input)]);
    assert_clean_failure(&backwards_time, &["line 3", "non-decreasing"]);
    let string_output = mfde(&["simulate", fmu, "--output-variables", "label"]);
    assert_clean_failure(&string_output, &["'label' is a String variable"]);
}

#[test]
fn inputs_match_fmpy_on_the_test_fmu() {
    let dir = temp();
    let fmu = oscillator(dir.path());
    let input = dir.path().join("in.csv");
    // Samples off the output grid, a jump at t = 0.5 (repeated time) and a hold after 0.9.
    std::fs::write(&input, "time,u\n0,0\n0.123,1.5\n0.5,-1\n0.5,2\n0.9,0.25\n").unwrap();
    let ours = dir.path().join("mfde.csv");
    let theirs = dir.path().join("fmpy.csv");
    // Plain inputs only: fmpy 0.3.32 cannot pass input derivatives for a single input
    // (its buffer has 9 slots and `derivatives[:] = d` raises).
    {
        let args = [
            "simulate",
            path_str(&fmu),
            "--stop-time",
            "1.2",
            "--output-interval",
            "0.01",
            "--set",
            "k=40",
            "--input",
            path_str(&input),
            "--output",
            path_str(&ours),
        ];
        let output = mfde(&args);
        assert!(output.status.success(), "{}", stderr(&output));
        let script = format!(
            "import sys\ntry:\n    import fmpy, fmpy.util\nexcept ImportError:\n    sys.exit('fmpy is missing: pip install fmpy==0.3.32')\n\
             signals = fmpy.util.read_csv({input:?})\n\
             r = fmpy.simulate_fmu({fmu:?}, stop_time=1.2, output_interval=0.01, start_values={{'k': 40.0}}, input=signals, set_input_derivatives=False)\n\
             fmpy.util.write_csv({out:?}, r)\n",
            input = path_str(&input),
            fmu = path_str(&fmu),
            out = path_str(&theirs),
        );
        let python = std::process::Command::new("python3")
            .args(["-c", &script])
            .output()
            .expect("python3");
        assert!(
            python.status.success(),
            "fmpy failed: {}",
            String::from_utf8_lossy(&python.stderr)
        );
        let (ours, theirs) = (
            std::fs::read_to_string(&ours).unwrap(),
            std::fs::read_to_string(&theirs).unwrap(),
        );
        let (header, a) = read_csv(&ours);
        let (their_header, b) = read_csv(&theirs);
        assert_eq!(header, their_header, "the same columns in the same order");
        assert_eq!(header[0], "time");
        assert!(header.len() > 1, "outputs besides time: {header:?}");
        assert_eq!(a.len(), b.len(), "as many rows");
        for (row, (x, y)) in a.iter().zip(&b).enumerate() {
            assert_eq!(x.len(), header.len(), "mfde row {row}");
            assert_eq!(y.len(), header.len(), "fmpy row {row}");
            for (column, (p, q)) in x.iter().zip(y).enumerate() {
                assert_eq!(
                    p.to_bits(),
                    q.to_bits(),
                    "row {row} {}: mfde {p:e} vs fmpy {q:e}",
                    header[column]
                );
            }
        }
        // fmpy writes each value with Python's shortest round-trip repr, as mfde does.
        assert_eq!(ours, theirs, "the CSV files differ");
    }
}

#[test]
fn fixed_step_fmu_stops_at_the_last_full_step_with_a_warning() {
    let dir = temp();
    let xml = XML.replace(
        "canHandleVariableCommunicationStepSize=\"true\"",
        "canHandleVariableCommunicationStepSize=\"false\"",
    );
    let fmu = build_fmu(
        dir.path(),
        "FixedStep",
        Recipe {
            xml: Some(xml),
            ..Recipe::default()
        },
    );
    let output = mfde(&[
        "simulate",
        path_str(&fmu),
        "--stop-time",
        "0.255",
        "--output-interval",
        "0.01",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let (_, rows) = read_csv(&stdout(&output));
    assert_eq!(rows.last().unwrap()[0], 0.25);
    assert!(
        stderr(&output).contains("warning: [fmi2Warning] mfde: stopped at t = 0.25"),
        "{}",
        stderr(&output)
    );
}
