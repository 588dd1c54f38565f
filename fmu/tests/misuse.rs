//! The FMI misuse matrix (`support/misuse_matrix.rs`) against the built cdylib: every one
//! of the 44 functions in every reachable state and on a NULL component, with valid and
//! with misused arguments. Each case must return the status of the standard's state
//! table, leave the instance in the state the standard says, and leave it usable after
//! fmi2Reset; the process must survive all of it. Requires `cargo xtask fmu`, like
//! `abi.rs`.
// It drives the FMU through its raw C ABI, which takes unsafe calls.
#![allow(unsafe_code)]

#[path = "support/cabi.rs"]
mod cabi;
#[path = "support/misuse_matrix.rs"]
mod misuse_matrix;
#[path = "support/recorder.rs"]
mod recorder;

use misuse_matrix::{Instance, OK, STATES, State, covered_functions, run_all};

#[test]
fn every_function_in_every_state_answers_as_the_standard_says() {
    let outcomes = run_all();
    let failures: Vec<String> = outcomes
        .iter()
        .filter_map(|o| o.failure.as_ref().map(|f| format!("{}: {f}", o.case)))
        .collect();
    println!(
        "misuse matrix: {} cases ({} probes x {} states + NULL component, plus component-free cases), {} failed",
        outcomes.len(),
        misuse_matrix::probes().len(),
        STATES.len(),
        failures.len()
    );
    assert!(
        failures.is_empty(),
        "{} cases failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn the_matrix_covers_all_44_functions() {
    let covered = covered_functions();
    assert_eq!(covered.len(), 44, "{covered:?}");
    let listing = std::process::Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(cabi::library_path())
        .output()
        .expect("nm (binutils) runs");
    let listing = String::from_utf8_lossy(&listing.stdout);
    for name in listing.lines().filter_map(|l| l.split_whitespace().nth(2)) {
        if name.starts_with("fmi2") {
            assert!(covered.contains(&name), "{name} is exported but not probed");
        }
    }
}

#[test]
fn the_state_probe_sees_every_transition() {
    // The matrix trusts `Instance::state`; check it on a real lifecycle first.
    let instance = Instance::in_state(State::Instantiated);
    let c = instance.c;
    let api = cabi::api();
    unsafe {
        assert_eq!((api.fmi2EnterInitializationMode)(c), OK);
        assert_eq!(instance.state(), Ok(State::InitializationMode));
        assert_eq!((api.fmi2ExitInitializationMode)(c), OK);
        assert_eq!(instance.state(), Ok(State::StepComplete));
        assert_eq!((api.fmi2Terminate)(c), OK);
        assert_eq!(instance.state(), Ok(State::Terminated));
        assert_eq!((api.fmi2DoStep)(c, 0.0, 0.1, 0), misuse_matrix::ERROR);
        assert_eq!(instance.state(), Ok(State::Error));
        assert_eq!((api.fmi2Reset)(c), OK);
        assert_eq!(instance.state(), Ok(State::Instantiated));
    }
}

/// Regression: fmi2DoStep accepted currentCommunicationPoint = NaN (the tolerance test
/// `|t - time| > tol` is false for NaN) and stepped as if it were the FMU time.
#[test]
fn a_nan_communication_point_is_refused() {
    let instance = Instance::in_state(State::StepComplete);
    let status = unsafe { (cabi::api().fmi2DoStep)(instance.c, f64::NAN, 0.01, 0) };
    assert_eq!(status, misuse_matrix::ERROR);
    let message = instance.recorder.last_error();
    assert!(
        message.contains("currentCommunicationPoint = NaN"),
        "{message}"
    );
}
