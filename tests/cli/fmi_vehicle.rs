//! mfde against the project's own Vehicle5Dof FMU and against fmpy on it.
//!
//! The FMU is read from `MFDE_VEHICLE_FMU` (default `<repo>/target/fmu/Vehicle5Dof.fmu`);
//! the tests fail, never skip, when it or fmpy is missing.

use common::vehicle_fmu;
use mfde_test_support as common;

use mfde_test_support::testfmu as builder;

use std::process::Command;

/// MODEL.md §4 (and modelDescription.xml): names that must be present.
const REQUIRED_VARIABLES: &[&str] = &[
    "k_ss",
    "c_ss",
    "k_s1",
    "c_s1",
    "k_s2",
    "c_s2",
    "r",
    "m_1",
    "m_2",
    "m_c",
    "m_s",
    "I_s",
    "k_p1",
    "k_p2",
    "l_1",
    "l_2",
    "road_type",
    "road_seed",
    "n_c",
    "n_0",
    "G_q",
    "v_0",
    "a",
    "road_dx",
    "bump_height",
    "bump_length",
    "bump_start",
    "bump_spacing",
    "h_internal",
    "z_p1_in",
    "z_p2_in",
    "acc_seat",
    "z_c",
    "z_s",
    "theta",
    "z_1",
    "z_2",
    "v_c",
    "v_s",
    "omega",
    "v_1",
    "v_2",
    "d_1",
    "d_2",
    "z_p1",
    "z_p2",
    "x",
    "speed",
    "peak_acc_seat",
    "peak_v_1",
    "peak_v_2",
    "peak_d_1",
    "peak_d_2",
    "rms_acc_seat",
    "rms_v_1",
    "rms_v_2",
    "rms_d_1",
    "rms_d_2",
    "min_acc_seat",
    "max_acc_seat",
];

#[test]
fn inspect_lists_the_required_variables() {
    let fmu = vehicle_fmu();
    let output = crate::mfde(&["inspect", "--json", fmu.to_str().unwrap()]);
    assert!(output.status.success(), "{}", builder::stderr(&output));
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(json["capabilities"]["model_identifier"], "Vehicle5Dof");
    let variables = json["variables"].as_array().unwrap();
    let find = |name: &str| variables.iter().find(|v| v["name"] == name);
    for name in REQUIRED_VARIABLES {
        assert!(
            find(name).is_some(),
            "MODEL.md §4 variable {name} is missing"
        );
    }
    assert_eq!(find("road_type").unwrap()["type"], "Enumeration");
    assert_eq!(find("road_seed").unwrap()["type"], "Integer");
    assert_eq!(find("k_ss").unwrap()["causality"], "parameter");
    assert_eq!(find("z_p1_in").unwrap()["causality"], "input");
    assert_eq!(find("peak_acc_seat").unwrap()["causality"], "output");
    assert_eq!(find("acc_seat").unwrap()["causality"], "output");
}

const OUTPUTS: &str = "acc_seat,z_c,d_1,d_2,v_1,speed,peak_acc_seat,rms_acc_seat,max_acc_seat";

/// Runs `mfde simulate` with `mfde_args` and fmpy's `simulate_fmu` with `fmpy_kwargs`
/// (Python keyword arguments; `INPUT` in them is the input CSV read by fmpy), both
/// writing their CSV; checks every value agrees within 1e-12 and that the files are
/// byte-identical (same layout and float formatting as fmpy's `write_csv`). Returns
/// the header and the rows.
fn compare_with_fmpy(
    mfde_args: &[&str],
    fmpy_kwargs: &str,
    input: Option<&str>,
) -> (Vec<String>, Vec<Vec<f64>>) {
    let fmu = vehicle_fmu();
    let dir = tempfile::tempdir().unwrap();
    let (ours, theirs) = (dir.path().join("mfde.csv"), dir.path().join("fmpy.csv"));
    let input_path = dir.path().join("input.csv");
    let mut args = vec!["simulate", fmu.to_str().unwrap()];
    args.extend_from_slice(mfde_args);
    if let Some(csv) = input {
        std::fs::write(&input_path, csv).unwrap();
        args.extend_from_slice(&["--input", input_path.to_str().unwrap()]);
    }
    args.extend_from_slice(&["--output", ours.to_str().unwrap()]);
    let output = crate::mfde(&args);
    assert!(output.status.success(), "{}", builder::stderr(&output));
    let script = format!(
        "import sys\ntry:\n    import fmpy, fmpy.util\nexcept ImportError:\n    sys.exit('fmpy is missing: pip install fmpy==0.3.32')\n\
         INPUT = fmpy.util.read_csv({input:?}) if {has_input} else None\n\
         r = fmpy.simulate_fmu({fmu:?}, {fmpy_kwargs})\n\
         fmpy.util.write_csv({csv:?}, r)\n",
        input = input_path.to_str().unwrap(),
        has_input = if input.is_some() { "True" } else { "False" },
        fmu = fmu.to_str().unwrap(),
        csv = theirs.to_str().unwrap(),
    );
    let python = Command::new("python3")
        .args(["-c", &script])
        .output()
        .expect("python3 must be installed");
    assert!(
        python.status.success(),
        "fmpy run failed: {}",
        String::from_utf8_lossy(&python.stderr)
    );
    let (our_header, our_rows) = builder::read_csv(&std::fs::read_to_string(&ours).unwrap());
    let (their_header, their_rows) = builder::read_csv(&std::fs::read_to_string(&theirs).unwrap());
    assert_eq!(our_header, their_header);
    assert_eq!(our_rows.len(), their_rows.len());
    for (row, (a, b)) in our_rows.iter().zip(&their_rows).enumerate() {
        for (column, (x, y)) in a.iter().zip(b).enumerate() {
            assert!(
                (x - y).abs() <= 1e-12,
                "row {row}, {}: mfde {x} vs fmpy {y}",
                our_header[column]
            );
        }
    }
    assert_eq!(
        std::fs::read(&ours).unwrap(),
        std::fs::read(&theirs).unwrap(),
        "the CSV files differ"
    );
    (our_header, our_rows)
}

fn column(header: &[String], name: &str) -> usize {
    header.iter().position(|n| n == name).expect("a column")
}

#[test]
fn simulate_matches_fmpy_within_1e_12() {
    let (header, rows) = compare_with_fmpy(
        &[
            "--stop-time",
            "1.0",
            "--output-interval",
            "1e-3",
            "--set",
            "k_ss=60000",
            "--set",
            "road_seed=3",
            "--output-variables",
            OUTPUTS,
        ],
        &format!(
            "stop_time=1.0, output_interval=1e-3, start_values={{'k_ss': 60000.0, 'road_seed': 3}}, output={:?}",
            OUTPUTS.split(',').collect::<Vec<_>>()
        ),
        None,
    );
    assert_eq!(rows.len(), 1001);
    assert!(
        rows.last().unwrap()[column(&header, "peak_acc_seat")] > 0.0,
        "the road excites the seat"
    );
}

/// The external road (road_type = 2) fed from an input CSV, every output recorded.
#[test]
fn external_road_from_an_input_csv_matches_fmpy() {
    // Two bumps of different heights under the front and rear wheels, sampled every
    // 5 ms; the communication step (2 ms) falls between samples, so both tools
    // interpolate.
    let mut csv = String::from("time,z_p1_in,z_p2_in\n");
    for k in 0..=300 {
        let t = f64::from(k) * 5e-3;
        let bump = |start: f64, height: f64| {
            let along = (t - start) / 0.2;
            if (0.0..=1.0).contains(&along) {
                0.5 * height * (1.0 - (std::f64::consts::TAU * along).cos())
            } else {
                0.0
            }
        };
        csv.push_str(&format!("{t},{},{}\n", bump(0.1, 0.04), bump(0.25, 0.03)));
    }
    let (header, rows) = compare_with_fmpy(
        &[
            "--stop-time",
            "1.5",
            "--output-interval",
            "2e-3",
            "--set",
            "road_type=2",
        ],
        "stop_time=1.5, output_interval=2e-3, start_values={'road_type': 2}, input=INPUT",
        Some(&csv),
    );
    assert_eq!(rows.len(), 751);
    assert!(header.len() > 25, "every output is recorded: {header:?}");
    let (z_p1, z_p2) = (column(&header, "z_p1"), column(&header, "z_p2"));
    let peak = |c: usize| rows.iter().map(|r| r[c]).fold(0.0f64, f64::max);
    assert!(
        (peak(z_p1) - 0.04).abs() < 1e-3,
        "front input {}",
        peak(z_p1)
    );
    assert!(
        (peak(z_p2) - 0.03).abs() < 1e-3,
        "rear input {}",
        peak(z_p2)
    );
    assert!(rows.last().unwrap()[column(&header, "peak_acc_seat")] > 0.1);
}

/// By default an instance keeps the FMU's status messages but not its call traces
/// (Vehicle5Dof's `logCalls`, one message per FMI call); `FmuLogging::All` keeps both.
#[test]
fn instances_keep_status_messages_and_trace_calls_only_when_asked() {
    use mfde::fmi::model_description::Value;
    use mfde::fmi::{Fmu, FmuLogging};
    let fmu = Fmu::open(&vehicle_fmu()).unwrap();
    let run = |instance: &mut mfde::fmi::Instance| {
        instance.setup_experiment(None, 0.0, None).unwrap();
        instance.enter_initialization_mode().unwrap();
        instance.exit_initialization_mode().unwrap();
        for k in 0..10 {
            instance.do_step(f64::from(k) * 1e-3, 1e-3, true).unwrap();
        }
    };
    let mut traced = fmu
        .instantiate_with_logging("traced", FmuLogging::All)
        .unwrap();
    run(&mut traced);
    let calls = |messages: &[mfde::fmi::LogMessage]| {
        messages.iter().filter(|m| m.category == "logCalls").count()
    };
    assert!(
        calls(&traced.messages()) >= 13,
        "every call is traced: {:?}",
        traced.messages()
    );
    let mut quiet = fmu.instantiate("quiet").unwrap();
    run(&mut quiet);
    let after_setup = quiet.take_messages();
    assert!(
        calls(&after_setup) <= 1,
        "at most the fmi2SetDebugLogging call itself is traced: {after_setup:?}"
    );
    // An error still reaches the log, with its message.
    let error = quiet
        .set_value("h_internal", &Value::Real(-1.0))
        .unwrap_err()
        .to_string();
    assert!(error.contains("h_internal"), "{error}");
    assert!(
        quiet
            .messages()
            .iter()
            .any(|m| m.message.contains("h_internal")),
        "{:?}",
        quiet.messages()
    );
    assert_eq!(calls(&quiet.messages()), 0);
}

#[test]
fn simulate_prints_the_fmu_log_with_debug_logging_only() {
    let fmu = vehicle_fmu();
    let run = |extra: &[&str]| {
        let mut args = vec!["simulate", fmu.to_str().unwrap(), "--stop-time", "0.01"];
        args.extend_from_slice(extra);
        let output = crate::mfde(&args);
        assert!(output.status.success(), "{}", builder::stderr(&output));
        builder::stderr(&output)
    };
    let debug = run(&["--debug-logging"]);
    assert!(
        debug
            .lines()
            .any(|l| l.starts_with("fmu: ") && l.contains("fmi2DoStep")),
        "{debug}"
    );
    assert!(!run(&[]).contains("logCalls"));
}
