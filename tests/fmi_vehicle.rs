//! mfde against the project's own Vehicle5Dof FMU and against fmpy on it.
//!
//! The FMU is read from `MFDE_VEHICLE_FMU` (default `<repo>/target/fmu/Vehicle5Dof.fmu`);
//! the tests fail, never skip, when it or fmpy is missing.

mod common;
use common::vehicle_fmu;

#[path = "fixtures/testfmu/builder.rs"]
mod builder;

use std::process::Command;

/// Section 4 of SPEC.md: names that must be present.
const SPEC_VARIABLES: &[&str] = &[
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
fn inspect_lists_the_spec_variables() {
    let fmu = vehicle_fmu();
    let output = builder::mfde(&["inspect", "--json", fmu.to_str().unwrap()]);
    assert!(output.status.success(), "{}", builder::stderr(&output));
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(json["capabilities"]["model_identifier"], "Vehicle5Dof");
    let variables = json["variables"].as_array().unwrap();
    let find = |name: &str| variables.iter().find(|v| v["name"] == name);
    for name in SPEC_VARIABLES {
        assert!(find(name).is_some(), "SPEC §4 variable {name} is missing");
    }
    assert_eq!(find("road_type").unwrap()["type"], "Enumeration");
    assert_eq!(find("road_seed").unwrap()["type"], "Integer");
    assert_eq!(find("k_ss").unwrap()["causality"], "parameter");
    assert_eq!(find("z_p1_in").unwrap()["causality"], "input");
    assert_eq!(find("peak_acc_seat").unwrap()["causality"], "output");
    assert_eq!(find("acc_seat").unwrap()["causality"], "output");
}

const OUTPUTS: &str = "acc_seat,z_c,d_1,d_2,v_1,speed,peak_acc_seat,rms_acc_seat,max_acc_seat";

#[test]
fn simulate_matches_fmpy_within_1e_12() {
    let fmu = vehicle_fmu();
    let dir = tempfile::tempdir().unwrap();
    let ours = dir.path().join("mfde.csv");
    let theirs = dir.path().join("fmpy.csv");
    let output = builder::mfde(&[
        "simulate",
        fmu.to_str().unwrap(),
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
        "--output",
        ours.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", builder::stderr(&output));
    let script = format!(
        "import sys\ntry:\n    import fmpy, fmpy.util\nexcept ImportError:\n    sys.exit('fmpy is missing: pip install fmpy==0.3.32')\n\
         r = fmpy.simulate_fmu({fmu:?}, stop_time=1.0, output_interval=1e-3, start_values={{'k_ss': 60000.0, 'road_seed': 3}}, output={outputs:?})\n\
         fmpy.util.write_csv({csv:?}, r)\n",
        fmu = fmu.to_str().unwrap(),
        outputs = OUTPUTS.split(',').collect::<Vec<_>>(),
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
    assert_eq!(our_rows.len(), 1001);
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
    // Same layout and float formatting as fmpy's write_csv: the files are identical.
    assert_eq!(
        std::fs::read(&ours).unwrap(),
        std::fs::read(&theirs).unwrap()
    );
    let peak = our_header
        .iter()
        .position(|n| n == "peak_acc_seat")
        .unwrap();
    assert!(
        our_rows.last().unwrap()[peak] > 0.0,
        "the road excites the seat"
    );
}
