//! One optimiser evaluation, timed in one run: through the FMU's C ABI (the built
//! `libvehicle5dof.so` loaded with libloading, as a master would), by calling
//! `model::Simulator` directly, and, when a baseline library is given, through the C ABI
//! of that library too (e.g. a build of the code before the W_k filter and the measures
//! of issue 18, to see what the 8 filter states and the measures cost). An evaluation =
//! reset, set the 7 design variables, enter/exit initialization, one 5 s step, read the
//! 5 objectives; the instance (and the simulator) is created once, as in an optimisation
//! run, and every evaluation is a design the instance has not seen (a low-discrepancy
//! sequence over the design box), so each pays for its setup.
//! This library is timed twice, with the W_k filter on (the default) and switched off
//! (`iso_weighting = false` set with the design, as the paper's presets do), after
//! checking that both give the same objectives bit for bit.
//!
//! `cargo xtask fmu && cargo run --release -p vehicle5dof --example eval_bench [evaluations] [repetitions]`;
//! `eval_bench setup <designs> <on|off>` runs only the setups, for callgrind, and times
//! them against as many initialisations of one design (see [`setups_only`]).
//!
//! Baseline: `MFDE_BASELINE_SO=path/libvehicle5dof.so MFDE_BASELINE_XML=path/modelDescription.xml`
//! (the baseline's source model description, for its GUID). Both libraries must give the
//! same objectives within 1e-9 relative on 64 designs, which is checked before timing (a
//! change of the setup's arithmetic moves the last bits); the largest difference is
//! printed. The baseline is timed with the filter on and off. "Same design" repeats
//! one design, which times the loop without the per-design setup; the difference to a
//! new design each evaluation is the setup.

// It drives the FMU through its raw C ABI, which takes unsafe calls.
#![allow(unsafe_code)]

#[path = "../tests/support/cabi.rs"]
mod cabi;

use cabi::{Api, C, api, library_path, load_library};
use std::ffi::CString;
use std::hint::black_box;
use std::path::PathBuf;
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

/// The `index`-th design of a Kronecker (R_7) low-discrepancy sequence over the design
/// box of MODEL.md §1.4: no two indices give the same design, so every evaluation pays
/// for its setup (an instance keeps the discretisations of its last 32 designs, which a
/// repeating sequence would hit), and the designs cover the box evenly.
fn design(index: usize) -> [f64; 7] {
    const LOWER: [f64; 7] = [50_000.0, 1000.0, 10_000.0, 500.0, 10_000.0, 500.0, 0.0];
    const UPPER: [f64; 7] = [150_000.0, 4000.0, 20_000.0, 2000.0, 20_000.0, 2000.0, 0.5];
    // The generalised golden ratio of dimension 7: the root of x^8 = x + 1.
    let mut phi: f64 = 1.0;
    for _ in 0..60 {
        phi = (1.0 + phi).powf(1.0 / 8.0);
    }
    std::array::from_fn(|j| {
        let alpha = phi.powi(-(j as i32 + 1));
        let s = (0.5 + alpha * index as f64).fract();
        LOWER[j] + (UPPER[j] - LOWER[j]) * s
    })
}

fn check(status: i32, what: &str) {
    assert_eq!(status, 0, "{what} returned status {status}");
}

fn instantiate(api: &Api, guid: &str) -> C {
    let name = CString::new("bench").unwrap();
    let guid = CString::new(guid).unwrap();
    let c = unsafe {
        (api.fmi2Instantiate)(
            name.as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        )
    };
    assert!(!c.is_null(), "fmi2Instantiate failed");
    c
}

/// Whether an evaluation leaves the W_k filter at its default (on, and the only choice
/// of a baseline library without the switch) or switches it off.
#[derive(Clone, Copy, PartialEq)]
enum Weighting {
    Default,
    Off,
}

fn through_the_abi(api: &Api, c: C, index: usize, weighting: Weighting) -> [f64; 5] {
    initialise(api, c, index, weighting);
    let mut objectives = [0.0; 5];
    unsafe {
        check((api.fmi2DoStep)(c, 0.0, 5.0, 1), "fmi2DoStep");
        check(
            (api.fmi2GetReal)(c, OBJECTIVES.as_ptr(), 5, objectives.as_mut_ptr()),
            "fmi2GetReal",
        );
    }
    objectives
}

/// Reset, set design `index` (and the weighting), enter and exit initialization: the
/// per-design setup without the step.
fn initialise(api: &Api, c: C, index: usize, weighting: Weighting) {
    let values = design(index);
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
        if weighting == Weighting::Off {
            check(
                (api.fmi2SetBoolean)(c, &vr::ISO_WEIGHTING, 1, &0),
                "fmi2SetBoolean",
            );
        }
        check(
            (api.fmi2EnterInitializationMode)(c),
            "fmi2EnterInitializationMode",
        );
        check(
            (api.fmi2ExitInitializationMode)(c),
            "fmi2ExitInitializationMode",
        );
    }
}

/// `eval_bench setup <designs> <on|off>`: only the setups of `designs` new designs through
/// the C ABI of the library of `MFDE_VEHICLE_FMU_SO` (default: this one), for counting
/// instructions per design under callgrind, e.g.
/// `valgrind --tool=callgrind --toggle-collect='*Dynamics*new*' eval_bench setup 200 off`
/// (the inclusive cost of `Dynamics::new` over its 200 calls). Then the same number of
/// initialisations of one design (no setup), and both loops' time per initialisation:
/// their difference is the setup's cost without the step's.
fn setups_only(mut arguments: impl Iterator<Item = String>) {
    let designs: usize = arguments
        .next()
        .and_then(|a| a.parse().ok())
        .expect("eval_bench setup <designs> <on|off>");
    let weighting = match arguments.next().as_deref() {
        Some("on") => Weighting::Default,
        Some("off") => Weighting::Off,
        _ => panic!("eval_bench setup <designs> <on|off>"),
    };
    println!("library: {}", library_path().display());
    let c = instantiate(api(), GUID);
    let start = Instant::now();
    for index in 0..designs {
        initialise(api(), c, index, weighting);
    }
    let new = start.elapsed().as_secs_f64() / designs as f64;
    let start = Instant::now();
    for _ in 0..designs {
        initialise(api(), c, 0, weighting);
    }
    let same = start.elapsed().as_secs_f64() / designs as f64;
    unsafe { (api().fmi2FreeInstance)(c) };
    println!(
        "{designs} setups: {:.2} us an initialisation of a new design, {:.2} us of the same \
         design, setup {:.2} us",
        new * 1e6,
        same * 1e6,
        (new - same) * 1e6
    );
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

/// Median milliseconds of one evaluation over `evaluations` evaluations, each timed
/// alone (a median of single timings is barely moved by other processes' time slices,
/// unlike a batch mean on a shared machine).
fn median_ms(indices: std::ops::Range<usize>, mut evaluate: impl FnMut(usize) -> [f64; 5]) -> f64 {
    let times = indices
        .map(|i| {
            let start = Instant::now();
            black_box(evaluate(i));
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    median(times)
}

fn median(mut samples: Vec<f64>) -> f64 {
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

/// The baseline library and its GUID, from `MFDE_BASELINE_SO` and `MFDE_BASELINE_XML`.
fn baseline() -> Option<(Api, String)> {
    let library = PathBuf::from(std::env::var_os("MFDE_BASELINE_SO")?);
    let xml = std::env::var_os("MFDE_BASELINE_XML")
        .expect("MFDE_BASELINE_XML names the baseline's source modelDescription.xml");
    let source = std::fs::read_to_string(&xml)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", PathBuf::from(&xml).display()));
    Some((load_library(&library), vehicle5dof::guid::guid_of(&source)))
}

fn main() {
    let mut arguments = std::env::args().skip(1).peekable();
    if arguments.peek().map(String::as_str) == Some("setup") {
        arguments.next();
        return setups_only(arguments);
    }
    let mut arguments = arguments.map(|a| a.parse::<usize>().expect("arguments are counts"));
    let evaluations = arguments.next().unwrap_or(200);
    let repetitions = arguments.next().unwrap_or(7);
    println!("library: {}", library_path().display());
    let c = instantiate(api(), GUID);
    let unweighted = instantiate(api(), GUID);
    let baseline = baseline().map(|(library, guid)| {
        let instance = instantiate(&library, &guid);
        (library, instance)
    });
    let mut simulator = Simulator::new();
    let mut largest_move: f64 = 0.0;
    for index in 0..64 {
        let objectives = through_the_abi(api(), c, index, Weighting::Default);
        assert_eq!(
            objectives,
            directly(&mut simulator, index),
            "the ABI and the model agree bit for bit"
        );
        assert_eq!(
            objectives,
            through_the_abi(api(), unweighted, index, Weighting::Off),
            "the filter switched off gives the same objectives bit for bit"
        );
        if let Some((library, instance)) = &baseline {
            // With the filter on and off, as this library's two instances ran them.
            for weighting in [Weighting::Default, Weighting::Off] {
                let theirs = through_the_abi(library, *instance, index, weighting);
                for (ours, theirs) in objectives.iter().zip(theirs) {
                    largest_move = largest_move.max((ours - theirs).abs() / theirs.abs());
                }
            }
        }
    }
    if baseline.is_some() {
        // A change of the setup's arithmetic moves the last bits, not more.
        assert!(
            largest_move <= 1e-9,
            "the baseline's objectives differ by {largest_move:.2e} relative (more than 1e-9)"
        );
        println!(
            "baseline objectives: largest relative difference {largest_move:.2e} over 64 designs"
        );
    }
    // Interleaved repetitions, so that a slower or faster phase of a shared machine
    // affects every path alike. "Same design" repeats design 0: the discretisation is
    // reused, so it times the 5000-step loop, the restart and the calls alone. "New
    // design" takes indices never used before on that instance.
    let (mut abi, mut direct, mut base) = (Vec::new(), Vec::new(), Vec::new());
    let (mut abi_same, mut base_same) = (Vec::new(), Vec::new());
    let (mut off, mut off_same) = (Vec::new(), Vec::new());
    let (mut base_off, mut base_off_same) = (Vec::new(), Vec::new());
    let on = Weighting::Default;
    let same = 0..evaluations;
    for repetition in 0..repetitions {
        let fresh = (repetition + 1) * evaluations..(repetition + 2) * evaluations;
        abi.push(median_ms(fresh.clone(), |i| {
            through_the_abi(api(), c, i, on)
        }));
        abi_same.push(median_ms(same.clone(), |_| {
            through_the_abi(api(), c, 0, on)
        }));
        off.push(median_ms(fresh.clone(), |i| {
            through_the_abi(api(), unweighted, i, Weighting::Off)
        }));
        off_same.push(median_ms(same.clone(), |_| {
            through_the_abi(api(), unweighted, 0, Weighting::Off)
        }));
        if let Some((library, instance)) = &baseline {
            base.push(median_ms(fresh.clone(), |i| {
                through_the_abi(library, *instance, i, on)
            }));
            base_same.push(median_ms(same.clone(), |_| {
                through_the_abi(library, *instance, 0, on)
            }));
            // The same instance, the filter switched off from now on for these designs:
            // indices past the filtered ones, so again new designs.
            let later = fresh.start + 100 * evaluations..fresh.end + 100 * evaluations;
            base_off.push(median_ms(later, |i| {
                through_the_abi(library, *instance, i, Weighting::Off)
            }));
            base_off_same.push(median_ms(same.clone(), |_| {
                through_the_abi(library, *instance, 0, Weighting::Off)
            }));
        }
        direct.push(median_ms(fresh, |i| directly(&mut simulator, i)));
    }
    let (abi, direct, abi_same) = (median(abi), median(direct), median(abi_same));
    let (off, off_same) = (median(off), median(off_same));
    unsafe { (api().fmi2FreeInstance)(c) };
    unsafe { (api().fmi2FreeInstance)(unweighted) };
    println!(
        "{evaluations} evaluations x {repetitions} repetitions (median of the repetitions' \
         medians of single evaluations)"
    );
    let steps = 5000.0;
    let report = |label: &str, new: f64, same: f64| {
        println!(
            "  {label}: {new:.4} ms/eval new design, {same:.4} ms/eval same design \
             ({:.1} ns/step), setup {:.1} us",
            same * 1e6 / steps,
            (new - same) * 1e3
        );
    };
    report("through the C ABI", abi, abi_same);
    report("W_k filter off   ", off, off_same);
    println!(
        "  filter on / off: {:.2}x new design, {:.2}x same design",
        abi / off,
        abi_same / off_same
    );
    if let Some((library, instance)) = &baseline {
        let (base, base_same) = (median(base), median(base_same));
        unsafe { (library.fmi2FreeInstance)(*instance) };
        let (base_off, base_off_same) = (median(base_off), median(base_off_same));
        report("baseline C ABI   ", base, base_same);
        report("baseline, off    ", base_off, base_off_same);
        println!(
            "  baseline / this library: {:.2}x new design, {:.2}x same design; \
             filter off: {:.2}x new design, {:.2}x same design",
            base / abi,
            base_same / abi_same,
            base_off / off,
            base_off_same / off_same
        );
    }
    println!("  model::Simulator : {direct:.4} ms/eval");
    println!(
        "  ABI overhead     : {:+.2} %",
        (abi / direct - 1.0) * 100.0
    );
}
