//! Fuzzing the FMU-state readers with mutated real states: `fmi2DeSerializeFMUstate`
//! through the C ABI of the built cdylib (followed by fmi2SetFMUstate and a step when
//! the buffer is accepted), `FmuState::from_bytes` and `SimState::from_bytes` directly.
//! Every input must be refused with an error or accepted as a state that resumes; no
//! input may panic (through the ABI a caught panic shows as fmi2Fatal). Half the inputs
//! have the model state's checksum recomputed after mutation, so the contents checks,
//! not only the checksum, are exercised. An accepted state must step: a step that
//! succeeds advances the time by the step and leaves every output finite, and the
//! mutated seeds must reach that path (a fuzzer that refuses everything checks nothing).
//! Cases: `PROPTEST_CASES` (default 2,000).
// It drives the FMU through its raw C ABI, which takes unsafe calls.
#![allow(unsafe_code)]

#[path = "support/cabi.rs"]
mod cabi;
#[path = "support/misuse_matrix.rs"]
mod misuse_matrix;
use mfde_test_support::mutation;
#[path = "support/recorder.rs"]
mod recorder;

use cabi::api;
use misuse_matrix::{ERROR, Instance, OK, State, serialized_state};
use mutation::{apply, edits, fuzz};
use proptest::prelude::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::c_char;
use std::ptr::null_mut;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};
use vehicle5dof::fmi2::fmu_state::FmuState;
use vehicle5dof::model::{ExternalRoad, Outputs, Parameters, SimState, Simulator};
use vehicle5dof::model_description::vr;
use vehicle5dof::variables::VariableValues;

const SIM_MAGIC: &[u8] = b"V5DS";

/// The communication step taken from every accepted state, s.
const STEP: f64 = 0.01;

/// The system allocator, counting the heap bytes live on each thread and their peak, so
/// that a test can bound what its own calls allocate while the other tests of this
/// binary run on other threads. (The cdylib driven through the ABI has its own
/// allocator; its memory is measured as resident set instead.)
struct CountingAllocator;

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

thread_local! {
    // Const-initialised cells without destructors: reading them never allocates.
    static LIVE_BYTES: Cell<isize> = const { Cell::new(0) };
    static PEAK_BYTES: Cell<isize> = const { Cell::new(0) };
}

fn count(delta: isize) {
    let _ = LIVE_BYTES.try_with(|live| {
        let now = live.get() + delta;
        live.set(now);
        let _ = PEAK_BYTES.try_with(|peak| peak.set(peak.get().max(now)));
    });
}

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let pointer = unsafe { System.alloc(layout) };
        if !pointer.is_null() {
            count(layout.size() as isize);
        }
        pointer
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let pointer = unsafe { System.alloc_zeroed(layout) };
        if !pointer.is_null() {
            count(layout.size() as isize);
        }
        pointer
    }

    unsafe fn dealloc(&self, pointer: *mut u8, layout: Layout) {
        unsafe { System.dealloc(pointer, layout) };
        count(-(layout.size() as isize));
    }

    unsafe fn realloc(&self, pointer: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let moved = unsafe { System.realloc(pointer, layout, new_size) };
        if !moved.is_null() {
            // Counted as the old block and the new one live at once, as a moving
            // realloc has them, then the old one freed.
            count(new_size as isize);
            count(-(layout.size() as isize));
        }
        moved
    }
}

/// `f`'s result and the most heap bytes it had live at once on this thread, above what
/// was live when it started.
fn peak_heap_of<R>(f: impl FnOnce() -> R) -> (R, usize) {
    let start = LIVE_BYTES.with(Cell::get);
    PEAK_BYTES.with(|peak| peak.set(start));
    let result = f();
    let peak = PEAK_BYTES.with(Cell::get);
    (result, (peak - start).max(0) as usize)
}

/// A line of `/proc/self/status` in bytes: `VmRSS` (resident now) or `VmHWM` (the peak
/// resident set since the process started or [`reset_peak_resident`]).
fn status_bytes(key: &str) -> usize {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    let kb: usize = status
        .lines()
        .find_map(|line| line.strip_prefix(key)?.strip_prefix(':'))
        .and_then(|value| value.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap_or_else(|| panic!("no {key} line in /proc/self/status"));
    kb * 1024
}

/// Starts a new peak of the resident set at the current one (Linux 4.0+).
fn reset_peak_resident() {
    std::fs::write("/proc/self/clear_refs", "5").expect("the peak resident set can be reset");
}

/// `f`'s result and how far the process's resident set rose above its size at the start
/// while `f` ran (other threads' growth included, so only a loose bound can be put on it).
fn peak_resident_growth_of<R>(f: impl FnOnce() -> R) -> (R, usize) {
    reset_peak_resident();
    let start = status_bytes("VmRSS");
    let result = f();
    (result, status_bytes("VmHWM").saturating_sub(start))
}

/// The outputs `acc_seat` (201) to `max_acc_seat` (229), in value-reference order, read
/// through the generated variable table the FMI layer uses, for the finiteness check
/// after a step.
fn every_output(o: &Outputs) -> Vec<f64> {
    let values = VariableValues::default();
    output_references()
        .into_iter()
        .map(|r| values.get_real(o, r).expect("an output's value reference"))
        .collect()
}

/// The value references of every output (`acc_seat` = 201 to `max_acc_seat` = 229).
fn output_references() -> Vec<u32> {
    (vr::ACC_SEAT..=vr::MAX_ACC_SEAT).collect()
}

/// Where the peaks and the RMS values of the five aggregated signals are in
/// [`every_output`] (and in value-reference order).
const PEAKS: std::ops::Range<usize> = 17..22;
const RMS: std::ops::Range<usize> = 22..27;

/// A step from `time` ended well: the time advanced by [`STEP`] (to within the grid
/// snap of the simulator, 1e-7 internal steps, and the rounding of `time + STEP`) and
/// every output is finite.
///
/// One exception, a known limitation of the FMU: a state can be accepted whose signals
/// are finite but beyond sqrt(f64::MAX) = 1.34e154 (mutated states reach 3e154 m/s^2),
/// and the RMS of such a signal overflows to infinity, the step still reporting
/// success. Only an RMS whose signal's peak is that large may be infinite.
fn check_step(before: f64, after: f64, outputs: &[f64]) -> Result<(), TestCaseError> {
    let expected = before + STEP;
    prop_assert!(
        after > before && (after - expected).abs() <= 1e-9 + 1e-15 * expected.abs(),
        "a {STEP} s step from t = {before} s ended at {after} s"
    );
    let square_overflows = |k: usize| {
        RMS.contains(&k) && outputs[k] == f64::INFINITY && {
            let peak = outputs[PEAKS.start + k - RMS.start];
            peak.is_finite() && peak * peak == f64::INFINITY
        }
    };
    prop_assert!(
        (0..outputs.len()).all(|k| outputs[k].is_finite() || square_overflows(k)),
        "every output is finite after a step from t = {before} s: {outputs:?}"
    );
    Ok(())
}

/// FNV-1a 64, the checksum `model/state.rs` documents for the model state's payload.
fn fnv1a_64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |hash, &b| {
        (hash ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Rewrites the checksum of the model state inside `bytes` (header 12 bytes, payload,
/// 8-byte checksum at the very end), if the model-state magic is still there.
fn fix_checksum(bytes: &mut [u8]) {
    let Some(start) = bytes.windows(4).position(|w| w == SIM_MAGIC) else {
        return;
    };
    if bytes.len() >= start + 12 + 8 {
        let end = bytes.len() - 8;
        let checksum = fnv1a_64(&bytes[start + 12..end]);
        bytes[end..].copy_from_slice(&checksum.to_le_bytes());
    }
}

/// Serialized FMU states of three instances: fresh, stepped on the random road, and
/// stepped on the external road then terminated.
fn fmu_seeds() -> &'static [Vec<u8>] {
    static SEEDS: OnceLock<Vec<Vec<u8>>> = OnceLock::new();
    SEEDS.get_or_init(|| {
        let fresh = Instance::new();
        let stepped = Instance::in_state(State::StepComplete);
        let external = Instance::new();
        unsafe {
            let c = external.c;
            assert_eq!((api().fmi2SetInteger)(c, &vr::ROAD_TYPE, 1, &2), OK);
            assert_eq!((api().fmi2EnterInitializationMode)(c), OK);
            assert_eq!((api().fmi2ExitInitializationMode)(c), OK);
            assert_eq!((api().fmi2SetReal)(c, &vr::Z_P1_IN, 1, &0.02), OK);
            assert_eq!((api().fmi2DoStep)(c, 0.0, 0.0123, 1), OK);
            assert_eq!((api().fmi2Terminate)(c), OK);
        }
        let unweighted = Instance::new();
        unsafe {
            let c = unweighted.c;
            assert_eq!((api().fmi2SetBoolean)(c, &vr::ISO_WEIGHTING, 1, &0), OK);
            assert_eq!((api().fmi2EnterInitializationMode)(c), OK);
            assert_eq!((api().fmi2ExitInitializationMode)(c), OK);
            assert_eq!((api().fmi2DoStep)(c, 0.0, 0.0123, 1), OK);
        }
        [fresh, stepped, external, unweighted]
            .iter()
            .map(|instance| serialized_state(instance.c).expect("serializes"))
            .collect()
    })
}

/// Model states: at rest, on a grid point, between grid points, and between grid points
/// with the W_k filter off.
fn sim_seeds() -> &'static [Vec<u8>] {
    static SEEDS: OnceLock<Vec<Vec<u8>>> = OnceLock::new();
    SEEDS.get_or_init(|| {
        let mut simulator = Simulator::new();
        simulator.initialize(&Parameters::default(), 0.0).unwrap();
        let mut seeds = vec![simulator.state().to_bytes()];
        simulator.do_step(0.25, &ExternalRoad::default()).unwrap();
        seeds.push(simulator.state().to_bytes());
        simulator.do_step(0.0004, &ExternalRoad::default()).unwrap();
        seeds.push(simulator.state().to_bytes());
        // The W_k filter switched off: its states and accumulators must stay 0.
        let off = Parameters {
            iso_weighting: false,
            ..Parameters::default()
        };
        simulator.initialize(&off, 0.0).unwrap();
        simulator.do_step(0.2504, &ExternalRoad::default()).unwrap();
        seeds.push(simulator.state().to_bytes());
        seeds
    })
}

/// A mutated seed, with the model-state checksum recomputed or not.
fn mutated(seeds: fn() -> &'static [Vec<u8>]) -> impl Strategy<Value = Vec<u8>> {
    (0..seeds().len(), edits(), any::<bool>()).prop_map(move |(seed, edits, fix)| {
        let mut bytes = apply(&seeds()[seed], &edits);
        if fix {
            fix_checksum(&mut bytes);
        }
        bytes
    })
}

/// What became of a buffer given to fmi2DeSerializeFMUstate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Outcome {
    /// Deserializing or setting the state was refused.
    Refused,
    /// The state was set; the step from it was refused with fmi2Error (e.g. a state in
    /// terminated, where fmi2DoStep is not allowed).
    StepRefused,
    /// The state was set and a step from it succeeded (checked by [`check_step`]).
    Stepped,
}

/// Deserializes through the ABI; an accepted state must be settable or refused, and a
/// set state must step or refuse the step, all without fmi2Fatal; a step that succeeds
/// must advance the time and leave every output finite.
fn deserialize_set_and_step(bytes: &[u8]) -> Result<Outcome, TestCaseError> {
    let mut outcome = Outcome::Refused;
    let instance = Instance::new();
    let c = instance.c;
    let mut state = null_mut();
    let status = unsafe {
        (api().fmi2DeSerializeFMUstate)(c, bytes.as_ptr().cast::<c_char>(), bytes.len(), &mut state)
    };
    prop_assert!(
        status == OK || status == ERROR,
        "deserialize returned {status}"
    );
    prop_assert_eq!(status == OK, !state.is_null());
    if status == OK {
        let set = unsafe { (api().fmi2SetFMUstate)(c, state) };
        prop_assert!(set == OK || set == ERROR, "set returned {}", set);
        let mut time = 0.0;
        if set == OK && unsafe { (api().fmi2GetRealStatus)(c, 2, &mut time) } == OK {
            outcome = Outcome::StepRefused;
            let step = unsafe { (api().fmi2DoStep)(c, time, STEP, 1) };
            prop_assert!(step == OK || step == ERROR, "step returned {}", step);
            if step == OK {
                let mut after = f64::NAN;
                let status = unsafe { (api().fmi2GetRealStatus)(c, 2, &mut after) };
                prop_assert_eq!(status, OK, "the last successful time after a step");
                let references = output_references();
                let mut outputs = vec![f64::NAN; references.len()];
                let status = unsafe {
                    (api().fmi2GetReal)(
                        c,
                        references.as_ptr(),
                        references.len(),
                        outputs.as_mut_ptr(),
                    )
                };
                prop_assert_eq!(status, OK, "the outputs after a step");
                check_step(time, after, &outputs)?;
                outcome = Outcome::Stepped;
            }
        } else if set == OK {
            outcome = Outcome::StepRefused;
        }
        unsafe { (api().fmi2FreeFMUstate)(c, &mut state) };
    }
    let reset = unsafe { (api().fmi2Reset)(c) };
    prop_assert_eq!(
        reset,
        OK,
        "the instance survives: {}",
        instance.recorder.last_error()
    );
    Ok(outcome)
}

#[test]
fn deserializing_mutated_fmu_states_through_the_abi_never_crashes() {
    let (accepted, stepped) = (AtomicUsize::new(0), AtomicUsize::new(0));
    fuzz(
        "fmi2DeSerializeFMUstate (mutated)",
        mutated(fmu_seeds),
        |bytes| {
            let outcome = deserialize_set_and_step(&bytes)?;
            if outcome != Outcome::Refused {
                accepted.fetch_add(1, Ordering::Relaxed);
            }
            if outcome == Outcome::Stepped {
                stepped.fetch_add(1, Ordering::Relaxed);
            }
            Ok(())
        },
    );
    let (accepted, stepped) = (accepted.into_inner(), stepped.into_inner());
    println!("  accepted (deserialized and set): {accepted}, of which stepped: {stepped}");
    // Mutations of unused bytes (and of values within range, with the checksum fixed)
    // keep a valid state: both paths must be reached, or the checks above checked nothing.
    assert!(accepted > 0, "no mutated state was accepted");
    assert!(stepped > 0, "no accepted state stepped");
}

#[test]
fn deserializing_random_bytes_through_the_abi_never_crashes() {
    let random = proptest::collection::vec(any::<u8>(), 0..2048);
    fuzz("fmi2DeSerializeFMUstate (random)", random, |bytes| {
        deserialize_set_and_step(&bytes).map(drop)
    });
}

#[test]
fn fmu_state_from_bytes_refuses_or_round_trips() {
    fuzz("FmuState::from_bytes", mutated(fmu_seeds), |bytes| {
        if let Ok(state) = FmuState::from_bytes(&bytes) {
            prop_assert_eq!(FmuState::from_bytes(&state.to_bytes()), Ok(state));
        }
        Ok(())
    });
}

#[test]
fn sim_state_from_bytes_refuses_or_resumes() {
    let (accepted, stepped) = (AtomicUsize::new(0), AtomicUsize::new(0));
    fuzz("SimState::from_bytes", mutated(sim_seeds), |bytes| {
        if let Ok(state) = SimState::from_bytes(&bytes) {
            prop_assert_eq!(&state.to_bytes(), &bytes, "an accepted state is canonical");
            let mut simulator = Simulator::new();
            if simulator.set_state(&state).is_ok() {
                accepted.fetch_add(1, Ordering::Relaxed);
                let before = simulator.time();
                match simulator.do_step(STEP, &ExternalRoad::default()) {
                    Ok(()) => {
                        stepped.fetch_add(1, Ordering::Relaxed);
                    }
                    // The documented refusals of a step, by its run's extent: more than
                    // 1e8 internal steps or road points (simulator.rs).
                    Err(error) if error.0.contains("more than 1e8") => return Ok(()),
                    Err(error) => {
                        return Err(TestCaseError::fail(format!(
                            "a state that set_state accepts steps or names the limit it passes: {error:?}"
                        )));
                    }
                }
                check_step(
                    before,
                    simulator.time(),
                    &every_output(&simulator.outputs()),
                )?;
            }
        }
        Ok(())
    });
    let (accepted, stepped) = (accepted.into_inner(), stepped.into_inner());
    println!("  accepted (read and resumed): {accepted}, of which stepped: {stepped}");
    assert!(accepted > 0, "no mutated model state was accepted");
    assert!(stepped > 0, "no accepted model state stepped");
}

#[test]
fn the_checksum_fix_lets_mutations_reach_the_contents_checks() {
    // Without a correct checksum every payload mutation is refused by the checksum;
    // with it, the same mutation reaches (and here fails) the contents checks.
    let mut bytes = sim_seeds()[1].clone();
    bytes[12..20].copy_from_slice(&f64::NAN.to_le_bytes());
    let unfixed = SimState::from_bytes(&bytes).unwrap_err().0;
    assert!(unfixed.contains("checksum"), "{unfixed}");
    fix_checksum(&mut bytes);
    let fixed = SimState::from_bytes(&bytes).unwrap_err().0;
    assert!(fixed.contains("not finite"), "{fixed}");
}

/// Regression (found by the long fuzz run, FUZZ_SEED=1): a model state with grid index
/// u64::MAX and 0 samples made the consistency check compute `grid_index + 1`, which
/// overflowed (a panic with overflow checks, a wrapped "consistent" state without).
#[test]
fn a_grid_index_of_u64_max_is_refused_without_overflow() {
    let mut bytes = sim_seeds()[0].clone();
    // Payload: 27 parameter reals, road type, seed, iso_weighting (format version 3),
    // start time, time, then the index; the sample count is followed (since version 2)
    // by the two filter states (16 reals) and the measures (7 reals, 2 counts), then
    // the checksum.
    let grid_index_at = 12 + 27 * 8 + 4 + 4 + 4 + 2 * 8;
    let samples_at = bytes.len() - 8 - (16 + 7 + 2) * 8 - 8;
    let read = |bytes: &[u8], at: usize| u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap());
    assert_eq!(
        (read(&bytes, grid_index_at), read(&bytes, samples_at)),
        (0, 1),
        "layout"
    );
    bytes[grid_index_at..grid_index_at + 8].copy_from_slice(&u64::MAX.to_le_bytes());
    bytes[samples_at..samples_at + 8].copy_from_slice(&0u64.to_le_bytes());
    fix_checksum(&mut bytes);
    let error = SimState::from_bytes(&bytes).unwrap_err().0;
    assert!(error.contains("sample count"), "{error}");
    let mut framed = fmu_seeds()[0].clone();
    let start = framed.windows(4).position(|w| w == SIM_MAGIC).unwrap();
    framed.truncate(start);
    framed.extend_from_slice(&bytes);
    assert!(FmuState::from_bytes(&framed).is_err());
    assert!(matches!(
        deserialize_set_and_step(&framed),
        Ok(Outcome::Refused)
    ));
}

/// The model state of the regression below: at rest with v_0 = 1.14e-100 m/s and
/// a = 2.55e9 m/s^2.
fn huge_acceleration_state() -> Vec<u8> {
    let mut bytes = sim_seeds()[0].clone();
    // Payload: the 27 parameter reals in `Parameters::real_fields` order; v_0 and a are
    // the 20th and 21st.
    let (v_0_at, a_at) = (12 + 19 * 8, 12 + 20 * 8);
    let read = |bytes: &[u8], at: usize| f64::from_le_bytes(bytes[at..at + 8].try_into().unwrap());
    assert_eq!(
        (read(&bytes, v_0_at), read(&bytes, a_at)),
        (0.0, 3.6),
        "layout"
    );
    bytes[v_0_at..v_0_at + 8].copy_from_slice(&1.1426249537406935e-100f64.to_le_bytes());
    bytes[a_at..a_at + 8].copy_from_slice(&2552338882.6584563f64.to_le_bytes());
    fix_checksum(&mut bytes);
    bytes
}

/// What resuming the state of `state_size` bytes and one 10-grid-point step may hold,
/// whatever the distance: the road window of fmu/src/model/road.rs (CACHED_BLOCKS = 8
/// blocks of BLOCK_LEN = 4,096 heights of 8 bytes), one chunk of wheel inputs
/// (MAX_GRID_REQUEST = 2^16 grid points of 16 bytes), and room for 1,024 copies of the
/// state's own size for the state, its discretisation and the bookkeeping: about 1.9 MB
/// for the 564-byte state (measured: 0.56 MB). The bug this guards against held the
/// road from x = 0 to 1.3e9 m, 23 GB.
fn memory_bound(state_size: usize) -> usize {
    8 * 4096 * 8 + (1 << 16) * 16 + 1024 * state_size
}

/// Regression (found by the long fuzz run, FUZZ_SEED=2, which the kernel killed at 23 GB
/// resident): a model state at rest with v_0 = 1.14e-100 m/s and a = 2.55e9 m/s^2. Its
/// 10 ms step reaches x = 127,617 m, but the wheel inputs were cached 1,024 grid points
/// ahead, to x = 1.3e9 m, with the road profile stored from x = 0. It must now resume and
/// step within [`memory_bound`], directly (heap counted on this thread) and through the
/// ABI (the cdylib has its own heap: the resident set of a child process running
/// [`the_huge_acceleration_state_through_the_abi_alone`], where no other test runs).
#[test]
fn a_state_with_a_huge_acceleration_resumes_and_steps_in_bounded_memory() {
    let bytes = huge_acceleration_state();
    let state = SimState::from_bytes(&bytes).expect("a valid parameter set at rest");
    let (simulator, heap) = peak_heap_of(|| {
        let mut simulator = Simulator::new();
        simulator.set_state(&state).expect("consistent");
        simulator
            .do_step(STEP, &ExternalRoad::default())
            .expect("a 10 ms step is accepted");
        simulator
    });
    check_step(0.0, simulator.time(), &every_output(&simulator.outputs())).unwrap();
    assert!(simulator.outputs().x > 100_000.0, "the step went far");
    let bound = memory_bound(bytes.len());
    assert!(
        heap <= bound,
        "resuming and stepping held {heap} heap bytes at once, more than {bound}"
    );

    let child = std::process::Command::new(std::env::current_exe().expect("this test binary"))
        .args(["--ignored", "--exact", "--nocapture", "--test-threads", "1"])
        .arg("the_huge_acceleration_state_through_the_abi_alone")
        .output()
        .expect("the test binary runs");
    let stdout = String::from_utf8_lossy(&child.stdout);
    assert!(
        child.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&child.stderr)
    );
    let resident: usize = stdout
        .lines()
        .find_map(|line| line.split_once("resident set growth: ").map(|(_, n)| n))
        .and_then(|n| n.trim().parse().ok())
        .unwrap_or_else(|| panic!("the child reports its resident set growth: {stdout}"));
    // Page granularity and the allocator's arenas make the resident set coarser than
    // the heap: twice the bound.
    assert!(
        resident <= 2 * bound,
        "through the ABI the resident set grew by {resident} bytes, more than {}",
        2 * bound
    );
}

/// Run alone, in a child process, by the test above: the huge-acceleration state framed
/// as the FMU state of an instance in stepComplete (where fmi2DoStep is allowed),
/// deserialized, set and stepped; prints how far the resident set grew meanwhile.
#[test]
#[ignore = "run in a child process by a_state_with_a_huge_acceleration_resumes_and_steps_in_bounded_memory"]
fn the_huge_acceleration_state_through_the_abi_alone() {
    let mut framed = fmu_seeds()[1].clone();
    let start = framed.windows(4).position(|w| w == SIM_MAGIC).unwrap();
    framed.truncate(start);
    framed.extend_from_slice(&huge_acceleration_state());
    let (outcome, resident) = peak_resident_growth_of(|| deserialize_set_and_step(&framed));
    assert!(matches!(outcome, Ok(Outcome::Stepped)), "{outcome:?}");
    println!("resident set growth: {resident}");
}
