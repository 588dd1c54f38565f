//! The workload `cargo xtask valgrind` runs under valgrind (memcheck) against the
//! packaged `Vehicle5Dof.so` (path from `MFDE_VEHICLE_FMU_SO`): a full lifecycle, the
//! whole misuse matrix of `tests/misuse.rs`, 10,000 instantiate/free cycles and an FMU
//! state round trip (get, serialize, deserialize, set, free). It exits non-zero if any
//! call answers other than expected; valgrind's own exit code reports memory errors.
//!
//! `cargo xtask valgrind` (or, without valgrind: `cargo run --release -p vehicle5dof --example valgrind_driver`)
// It drives the FMU through its raw C ABI, which takes unsafe calls.
#![allow(unsafe_code)]

#[path = "../tests/support/cabi.rs"]
mod cabi;
#[path = "../tests/support/misuse_matrix.rs"]
mod misuse_matrix;
#[path = "../tests/support/recorder.rs"]
mod recorder;

use cabi::api;
use misuse_matrix::{Instance, OK, State, serialized_state};
use std::ffi::c_char;
use std::process::ExitCode;
use std::ptr::null_mut;
use vehicle5dof::model_description::vr;

const CYCLES: usize = 10_000;

fn main() -> ExitCode {
    let mut failures = Vec::new();
    if let Err(problem) = lifecycle() {
        failures.push(format!("lifecycle: {problem}"));
    }
    let outcomes = misuse_matrix::run_all();
    failures.extend(
        outcomes
            .iter()
            .filter_map(|o| o.failure.as_ref().map(|f| format!("{}: {f}", o.case))),
    );
    println!("misuse matrix: {} cases", outcomes.len());
    for _ in 0..CYCLES {
        drop(Instance::new());
    }
    println!("instantiate/free cycles: {CYCLES}");
    if let Err(problem) = fmu_state_round_trip() {
        failures.push(format!("FMU state round trip: {problem}"));
    }
    if failures.is_empty() {
        println!("valgrind driver: all calls answered as expected");
        ExitCode::SUCCESS
    } else {
        eprintln!("{} failures:\n{}", failures.len(), failures.join("\n"));
        ExitCode::FAILURE
    }
}

fn check(status: i32, what: &str, instance: &Instance) -> Result<(), String> {
    match status {
        OK => Ok(()),
        _ => Err(format!(
            "{what} returned {status}: {}",
            instance.recorder.last_error()
        )),
    }
}

/// Design, initialize, one 5 s step, read the objectives, terminate.
fn lifecycle() -> Result<(), String> {
    let instance = Instance::new();
    let c = instance.c;
    let design = [(vr::K_SS, 60_000.0), (vr::C_SS, 1_800.0), (vr::R, 0.4)];
    let (refs, values): (Vec<u32>, Vec<f64>) = design.into_iter().unzip();
    let objectives = [vr::PEAK_ACC_SEAT, vr::PEAK_D_1, vr::RMS_ACC_SEAT];
    let mut read = [0.0; 3];
    unsafe {
        check(
            (api().fmi2SetupExperiment)(c, 0, 0.0, 0.0, 1, 5.0),
            "setup",
            &instance,
        )?;
        check(
            (api().fmi2SetReal)(c, refs.as_ptr(), refs.len(), values.as_ptr()),
            "set",
            &instance,
        )?;
        check((api().fmi2EnterInitializationMode)(c), "enter", &instance)?;
        check((api().fmi2ExitInitializationMode)(c), "exit", &instance)?;
        check((api().fmi2DoStep)(c, 0.0, 5.0, 1), "step", &instance)?;
        check(
            (api().fmi2GetReal)(c, objectives.as_ptr(), 3, read.as_mut_ptr()),
            "get",
            &instance,
        )?;
        check((api().fmi2Terminate)(c), "terminate", &instance)?;
    }
    if read.iter().all(|v| v.is_finite() && *v > 0.0) {
        Ok(())
    } else {
        Err(format!("objectives {read:?} are not positive and finite"))
    }
}

/// Step, save, serialize, step on; then a second instance deserializes and resumes and
/// must reach the same objectives bit for bit.
fn fmu_state_round_trip() -> Result<(), String> {
    let first = Instance::in_state(State::StepComplete);
    let bytes = serialized_state(first.c).map_err(|s| format!("serialize returned {s}"))?;
    let peak = |instance: &Instance, from: f64| -> Result<f64, String> {
        let mut value = 0.0;
        unsafe {
            check(
                (api().fmi2DoStep)(instance.c, from, 0.5, 1),
                "step",
                instance,
            )?;
            check(
                (api().fmi2GetReal)(instance.c, &vr::PEAK_ACC_SEAT, 1, &mut value),
                "get",
                instance,
            )?;
        }
        Ok(value)
    };
    let expected = peak(&first, 0.01)?;
    let second = Instance::new();
    let mut state = null_mut();
    unsafe {
        let status = (api().fmi2DeSerializeFMUstate)(
            second.c,
            bytes.as_ptr().cast::<c_char>(),
            bytes.len(),
            &mut state,
        );
        check(status, "deserialize", &second)?;
        check(
            (api().fmi2SetFMUstate)(second.c, state),
            "set state",
            &second,
        )?;
        check(
            (api().fmi2FreeFMUstate)(second.c, &mut state),
            "free state",
            &second,
        )?;
    }
    let resumed = peak(&second, 0.01)?;
    if resumed.to_bits() == expected.to_bits() {
        Ok(())
    } else {
        Err(format!("resumed peak {resumed} differs from {expected}"))
    }
}
