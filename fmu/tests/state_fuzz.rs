//! Fuzzing the FMU-state readers with mutated real states: `fmi2DeSerializeFMUstate`
//! through the C ABI of the built cdylib (followed by fmi2SetFMUstate and a step when
//! the buffer is accepted), `FmuState::from_bytes` and `SimState::from_bytes` directly.
//! Every input must be refused with an error or accepted as a state that resumes; no
//! input may panic (through the ABI a caught panic shows as fmi2Fatal). Half the inputs
//! have the model state's checksum recomputed after mutation, so the contents checks,
//! not only the checksum, are exercised. Cases: `PROPTEST_CASES` (default 2,000).

#[path = "support/cabi.rs"]
mod cabi;
#[path = "support/misuse_matrix.rs"]
mod misuse_matrix;
#[path = "support/mutation.rs"]
mod mutation;
#[path = "support/recorder.rs"]
mod recorder;

use cabi::api;
use misuse_matrix::{ERROR, Instance, OK, State, serialized_state};
use mutation::{apply, edits, fuzz};
use proptest::prelude::*;
use std::ffi::c_char;
use std::ptr::null_mut;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};
use vehicle5dof::fmi2::fmu_state::FmuState;
use vehicle5dof::model::{ExternalRoad, Parameters, SimState, Simulator};
use vehicle5dof::model_description::vr;

const SIM_MAGIC: &[u8] = b"V5DS";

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
        [fresh, stepped, external]
            .iter()
            .map(|instance| serialized_state(instance.c).expect("serializes"))
            .collect()
    })
}

/// Model states: at rest, on a grid point, between grid points.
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

/// Deserializes through the ABI; an accepted state must be settable or refused, and a
/// set state must step or refuse the step, all without fmi2Fatal. Returns whether the
/// state was accepted and set.
fn deserialize_set_and_step(bytes: &[u8]) -> Result<bool, TestCaseError> {
    let mut accepted = false;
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
            let step = unsafe { (api().fmi2DoStep)(c, time, 0.01, 1) };
            prop_assert!(step == OK || step == ERROR, "step returned {}", step);
        }
        unsafe { (api().fmi2FreeFMUstate)(c, &mut state) };
        accepted = set == OK;
    }
    let reset = unsafe { (api().fmi2Reset)(c) };
    prop_assert_eq!(
        reset,
        OK,
        "the instance survives: {}",
        instance.recorder.last_error()
    );
    Ok(accepted)
}

#[test]
fn deserializing_mutated_fmu_states_through_the_abi_never_crashes() {
    let accepted = AtomicUsize::new(0);
    fuzz(
        "fmi2DeSerializeFMUstate (mutated)",
        mutated(fmu_seeds),
        |bytes| {
            if deserialize_set_and_step(&bytes)? {
                accepted.fetch_add(1, Ordering::Relaxed);
            }
            Ok(())
        },
    );
    println!(
        "  accepted (deserialized and set): {}",
        accepted.into_inner()
    );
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
    let accepted = AtomicUsize::new(0);
    fuzz("SimState::from_bytes", mutated(sim_seeds), |bytes| {
        if let Ok(state) = SimState::from_bytes(&bytes) {
            prop_assert_eq!(&state.to_bytes(), &bytes, "an accepted state is canonical");
            let mut simulator = Simulator::new();
            if simulator.set_state(&state).is_ok() {
                accepted.fetch_add(1, Ordering::Relaxed);
                let _ = simulator.do_step(0.01, &ExternalRoad::default());
            }
        }
        Ok(())
    });
    println!("  accepted (read and resumed): {}", accepted.into_inner());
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
    // Payload: 27 parameter reals, road type, seed, start time, time, then the index;
    // the sample count is followed (format version 2) by the two filter states (16
    // reals) and the measures (7 reals, 2 counts), then the checksum.
    let grid_index_at = 12 + 27 * 8 + 4 + 4 + 2 * 8;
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
    assert!(matches!(deserialize_set_and_step(&framed), Ok(false)));
}

/// Regression (found by the long fuzz run, FUZZ_SEED=2, which the kernel killed at 23 GB
/// resident): a model state at rest with v_0 = 1.14e-100 m/s and a = 2.55e9 m/s^2. Its
/// 10 ms step reaches x = 127,617 m, but the wheel inputs were cached 1,024 grid points
/// ahead, to x = 1.3e9 m, with the road profile stored from x = 0. It must now resume and
/// step (a few MB), directly and through the ABI.
#[test]
fn a_state_with_a_huge_acceleration_resumes_and_steps_in_bounded_memory() {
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
    let state = SimState::from_bytes(&bytes).expect("a valid parameter set at rest");
    let mut simulator = Simulator::new();
    simulator.set_state(&state).expect("consistent");
    simulator
        .do_step(0.01, &ExternalRoad::default())
        .expect("a 10 ms step is accepted");
    let mut framed = fmu_seeds()[0].clone();
    let start = framed.windows(4).position(|w| w == SIM_MAGIC).unwrap();
    framed.truncate(start);
    framed.extend_from_slice(&bytes);
    assert!(matches!(deserialize_set_and_step(&framed), Ok(true)));
}
