//! One optimiser evaluation, timed two ways in one run: through the FMU's C ABI (the
//! built `libvehicle5dof.so` loaded with libloading, as a master would) and by calling
//! `model::Simulator` directly. An evaluation = reset, set the 7 design variables,
//! enter/exit initialization, one 5 s step, read the 5 objectives; the instance (and
//! the simulator) is created once, as in an optimisation run.
//!
//! `cargo xtask fmu && cargo run --release -p vehicle5dof --example eval_bench [evaluations] [repetitions]`
// It drives the FMU through its raw C ABI, which takes unsafe calls.
#![allow(unsafe_code)]

#[path = "../tests/support/cabi.rs"]
mod cabi;

use cabi::{C, api, library_path};
use std::ffi::CString;
use std::hint::black_box;
use std::time::Instant;
use vehicle5dof::model::{ExternalRoad, Parameters, Simulator};
use vehicle5dof::model_description::{GUID, vr};

const DESIGN_REFERENCES: [u32; 7] = [
    vr::K_SS,
    vr::C_SS,
    vr::K_S1,
    vr::C_S1,
    vr::K_S2,
    vr::C_S2,
    vr::R,
];
const OBJECTIVES: [u32; 5] = [
    vr::PEAK_ACC_SEAT,
    vr::PEAK_V_1,
    vr::PEAK_V_2,
    vr::PEAK_D_1,
    vr::PEAK_D_2,
];

/// A design that moves with the evaluation index, so no run sees a cached result.
fn design(index: usize) -> [f64; 7] {
    let s = (index % 17) as f64 / 16.0;
    [
        50_000.0 + 1e5 * s,
        1000.0 + 3000.0 * s,
        10_000.0 + 1e4 * s,
        500.0 + 1500.0 * s,
        20_000.0 - 1e4 * s,
        2000.0 - 1500.0 * s,
        0.5 * s,
    ]
}

fn check(status: i32, what: &str) {
    assert_eq!(status, 0, "{what} returned status {status}");
}

fn through_the_abi(c: C, index: usize) -> [f64; 5] {
    let api = api();
    let values = design(index);
    let mut objectives = [0.0; 5];
    unsafe {
        check((api.fmi2Reset)(c), "fmi2Reset");
        check(
            (api.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0),
            "fmi2SetupExperiment",
        );
        check(
            (api.fmi2SetReal)(c, DESIGN_REFERENCES.as_ptr(), 7, values.as_ptr()),
            "fmi2SetReal",
        );
        check(
            (api.fmi2EnterInitializationMode)(c),
            "fmi2EnterInitializationMode",
        );
        check(
            (api.fmi2ExitInitializationMode)(c),
            "fmi2ExitInitializationMode",
        );
        check((api.fmi2DoStep)(c, 0.0, 5.0, 1), "fmi2DoStep");
        check(
            (api.fmi2GetReal)(c, OBJECTIVES.as_ptr(), 5, objectives.as_mut_ptr()),
            "fmi2GetReal",
        );
    }
    objectives
}

fn directly(simulator: &mut Simulator, index: usize) -> [f64; 5] {
    let [k_ss, c_ss, k_s1, c_s1, k_s2, c_s2, r] = design(index);
    let parameters = Parameters {
        k_ss,
        c_ss,
        k_s1,
        c_s1,
        k_s2,
        c_s2,
        r,
        ..Parameters::default()
    };
    simulator
        .initialize(&parameters, 0.0)
        .expect("the design is within bounds");
    simulator
        .do_step(5.0, &ExternalRoad::default())
        .expect("a 5 s step succeeds");
    let o = simulator.outputs();
    [
        o.peak_acc_seat,
        o.peak_v_1,
        o.peak_v_2,
        o.peak_d_1,
        o.peak_d_2,
    ]
}

/// Mean milliseconds per evaluation over `evaluations` evaluations.
fn mean_ms(evaluations: usize, mut evaluate: impl FnMut(usize) -> [f64; 5]) -> f64 {
    let start = Instant::now();
    (0..evaluations).for_each(|i| {
        black_box(evaluate(i));
    });
    start.elapsed().as_secs_f64() * 1e3 / evaluations as f64
}

fn median(mut samples: Vec<f64>) -> f64 {
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

fn main() {
    let mut arguments = std::env::args()
        .skip(1)
        .map(|a| a.parse::<usize>().expect("arguments are counts"));
    let evaluations = arguments.next().unwrap_or(200);
    let repetitions = arguments.next().unwrap_or(7);
    let name = CString::new("bench").unwrap();
    let guid = CString::new(GUID).unwrap();
    let c = unsafe {
        (api().fmi2Instantiate)(
            name.as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        )
    };
    assert!(
        !c.is_null(),
        "fmi2Instantiate failed for {}",
        library_path().display()
    );
    let mut simulator = Simulator::new();
    for index in 0..17 {
        assert_eq!(
            through_the_abi(c, index),
            directly(&mut simulator, index),
            "both paths agree bit for bit"
        );
    }
    // Interleaved repetitions, so that a slower or faster phase of a shared machine
    // affects both paths alike.
    let (mut abi, mut direct) = (Vec::new(), Vec::new());
    for _ in 0..repetitions {
        abi.push(mean_ms(evaluations, |i| through_the_abi(c, i)));
        direct.push(mean_ms(evaluations, |i| directly(&mut simulator, i)));
    }
    let (abi, direct) = (median(abi), median(direct));
    unsafe { (api().fmi2FreeInstance)(c) };
    println!(
        "{evaluations} evaluations x {repetitions} repetitions (median of per-evaluation means)"
    );
    println!("  through the C ABI: {abi:.4} ms/eval");
    println!("  model::Simulator : {direct:.4} ms/eval");
    println!(
        "  ABI overhead     : {:+.2} %",
        (abi / direct - 1.0) * 100.0
    );
}
