//! The FMI misuse matrix, shared by `tests/misuse.rs` and the valgrind driver: every
//! exported function called in every state a master can reach (instantiated,
//! initializationMode, stepComplete, terminated, error) and on a NULL component (what a
//! freed instance must be replaced by: calling through a freed pointer is undefined
//! behaviour for any C library), each with valid arguments and with misuse (NULL
//! pointers, zero-length and long arrays, unknown and huge value references, NaN and
//! infinite values, out-of-range parameters, unknown status kinds, corrupt FMU states).
//!
//! The expected status of a case comes from the standard's Co-Simulation state table
//! (FMI 2.0, section 4.2.4), written here independently of the FMU's `machine.rs`; the
//! expected state afterwards is read back from the instance's serialized FMU state.
//! Arrays are never shorter than `nvr`: a C caller passing more elements than it owns is
//! undefined behaviour no callee can detect, so "oversized" means a long, valid array.
#![allow(dead_code)] // the valgrind driver runs a subset

use crate::cabi::{C, CallbackFunctions, api};
use crate::recorder::{Recorder, instantiate_logged};
use std::ffi::{CStr, CString, c_char, c_void};
use std::ptr::{null, null_mut};
use vehicle5dof::model_description::{GUID, vr};

/// The outputs added by issue 18 (W_k-weighted seat acceleration, tyre loads).
pub const MEASURES: [u32; 10] = [
    vr::AWK_SEAT,
    vr::VDV_SEAT,
    vr::CREST_SEAT,
    vr::DTL_RMS_1,
    vr::DTL_RMS_2,
    vr::DTL_PEAK_1,
    vr::DTL_PEAK_2,
    vr::LIFT_OFF_1,
    vr::LIFT_OFF_2,
    vr::ACC_SEAT_WK,
];

pub const OK: i32 = 0;
pub const DISCARD: i32 = 2;
pub const ERROR: i32 = 3;
const CO_SIMULATION: i32 = 1;

/// A state of the Co-Simulation state machine that a master can put an instance in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
}

pub const STATES: [State; 5] = [
    State::Instantiated,
    State::InitializationMode,
    State::StepComplete,
    State::Terminated,
    State::Error,
];

/// Where a function may be called, from the standard's table (stepInProgress,
/// stepFailed and stepCanceled are never reachable with this FMU). Model Exchange
/// functions have no column in the Co-Simulation table: they are never allowed.
fn allowed(function: &str, state: State) -> bool {
    use State::*;
    let states: &[State] = match function {
        "fmi2SetDebugLogging"
        | "fmi2Reset"
        | "fmi2GetFMUstate"
        | "fmi2SetFMUstate"
        | "fmi2FreeFMUstate"
        | "fmi2SerializedFMUstateSize"
        | "fmi2SerializeFMUstate"
        | "fmi2DeSerializeFMUstate" => &[
            Instantiated,
            InitializationMode,
            StepComplete,
            Terminated,
            Error,
        ],
        "fmi2SetupExperiment" | "fmi2EnterInitializationMode" => &[Instantiated],
        "fmi2ExitInitializationMode" => &[InitializationMode],
        "fmi2Terminate" | "fmi2DoStep" => &[StepComplete],
        "fmi2GetReal"
        | "fmi2GetInteger"
        | "fmi2GetBoolean"
        | "fmi2GetString"
        | "fmi2GetDirectionalDerivative" => &[InitializationMode, StepComplete, Terminated, Error],
        "fmi2SetReal"
        | "fmi2SetInteger"
        | "fmi2SetBoolean"
        | "fmi2SetString"
        | "fmi2SetRealInputDerivatives" => &[Instantiated, InitializationMode, StepComplete],
        "fmi2GetRealOutputDerivatives" => &[StepComplete, Terminated, Error],
        "fmi2GetStatus"
        | "fmi2GetRealStatus"
        | "fmi2GetIntegerStatus"
        | "fmi2GetBooleanStatus"
        | "fmi2GetStringStatus" => &[StepComplete, Terminated],
        // fmi2CancelStep: stepInProgress only; Model Exchange: no Co-Simulation state.
        _ => &[],
    };
    states.contains(&state)
}

/// The state the standard puts the instance in after `function` returned `status`.
fn state_after(function: &str, before: State, status: i32) -> State {
    match (status, function) {
        (ERROR, _) => State::Error,
        (OK, "fmi2EnterInitializationMode") => State::InitializationMode,
        (OK, "fmi2ExitInitializationMode") => State::StepComplete,
        (OK, "fmi2Terminate") => State::Terminated,
        (OK, "fmi2Reset") => State::Instantiated,
        _ => before,
    }
}

/// What a call answers when its function is allowed in the current state.
#[derive(Clone, Copy, Debug)]
pub enum Expect {
    Status(i32),
    /// Setting a fixed parameter: OK until fmi2ExitInitializationMode, then an error.
    OkBeforeInitializationEnd,
}

impl Expect {
    fn status(self, state: State) -> i32 {
        match self {
            Expect::Status(status) => status,
            Expect::OkBeforeInitializationEnd => match state {
                State::Instantiated | State::InitializationMode => OK,
                _ => ERROR,
            },
        }
    }
}

/// One way of calling one function.
pub struct Probe {
    pub function: &'static str,
    pub variant: &'static str,
    pub expect: Expect,
    pub call: fn(C) -> i32,
}

const fn probe(
    function: &'static str,
    variant: &'static str,
    expect: Expect,
    call: fn(C) -> i32,
) -> Probe {
    Probe {
        function,
        variant,
        expect,
        call,
    }
}

const IS_OK: Expect = Expect::Status(OK);
const IS_ERROR: Expect = Expect::Status(ERROR);
const IS_DISCARD: Expect = Expect::Status(DISCARD);
const FIXED: Expect = Expect::OkBeforeInitializationEnd;

/// More value references than the FMU has variables, all valid.
const LONG: usize = 10_000;
const UNKNOWN_VR: u32 = 4242;

fn get_real(c: C, refs: &[u32]) -> i32 {
    let mut values = vec![0.0; refs.len()];
    unsafe { (api().fmi2GetReal)(c, refs.as_ptr(), refs.len(), values.as_mut_ptr()) }
}

fn set_real(c: C, refs: &[u32], values: &[f64]) -> i32 {
    unsafe { (api().fmi2SetReal)(c, refs.as_ptr(), refs.len(), values.as_ptr()) }
}

fn get_integer(c: C, refs: &[u32]) -> i32 {
    let mut values = vec![0; refs.len()];
    unsafe { (api().fmi2GetInteger)(c, refs.as_ptr(), refs.len(), values.as_mut_ptr()) }
}

fn set_integer(c: C, refs: &[u32], values: &[i32]) -> i32 {
    unsafe { (api().fmi2SetInteger)(c, refs.as_ptr(), refs.len(), values.as_ptr()) }
}

fn debug_logging(c: C, categories: &[&CStr]) -> i32 {
    let pointers: Vec<*const c_char> = categories.iter().map(|c| c.as_ptr()).collect();
    unsafe { (api().fmi2SetDebugLogging)(c, 1, pointers.len(), pointers.as_ptr()) }
}

fn input_derivatives(c: C, refs: &[u32], orders: &[i32], values: &[f64]) -> i32 {
    unsafe {
        (api().fmi2SetRealInputDerivatives)(
            c,
            refs.as_ptr(),
            refs.len(),
            orders.as_ptr(),
            values.as_ptr(),
        )
    }
}

/// The instance's time where it can tell (stepComplete, terminated), else 0. Elsewhere
/// the query itself is illegal and moves the instance to `error`, where fmi2DoStep is
/// refused just as in the state it was called in.
fn current_time(c: C) -> f64 {
    let mut time = 0.0;
    match unsafe { (api().fmi2GetRealStatus)(c, 2, &mut time) } {
        OK => time,
        _ => 0.0,
    }
}

fn step(c: C, h: f64) -> i32 {
    unsafe { (api().fmi2DoStep)(c, current_time(c), h, 1) }
}

/// Runs `body` with an FMU state of `c` (NULL if it has none) and frees it afterwards.
fn with_fmu_state(c: C, body: impl FnOnce(*mut c_void) -> i32) -> i32 {
    let mut state = null_mut();
    unsafe { (api().fmi2GetFMUstate)(c, &mut state) };
    let status = body(state);
    unsafe { (api().fmi2FreeFMUstate)(c, &mut state) };
    status
}

/// The serialized FMU state of a freshly instantiated instance.
pub fn reference_serialized_state() -> Vec<u8> {
    let instance = Instance::new();
    serialized_state(instance.c).expect("a fresh instance serializes its state")
}

/// The serialized FMU state of `c`, or the status that refused it.
pub fn serialized_state(c: C) -> Result<Vec<u8>, i32> {
    let mut state = null_mut();
    let status = unsafe { (api().fmi2GetFMUstate)(c, &mut state) };
    if status != OK {
        return Err(status);
    }
    let mut size = 0;
    let mut bytes = Vec::new();
    let mut status = unsafe { (api().fmi2SerializedFMUstateSize)(c, state, &mut size) };
    if status == OK {
        bytes = vec![0u8; size];
        status = unsafe {
            (api().fmi2SerializeFMUstate)(c, state, bytes.as_mut_ptr().cast::<c_char>(), size)
        };
    }
    unsafe { (api().fmi2FreeFMUstate)(c, &mut state) };
    if status == OK { Ok(bytes) } else { Err(status) }
}

fn deserialize(c: C, bytes: &[u8]) -> i32 {
    let mut state = null_mut();
    let status = unsafe {
        (api().fmi2DeSerializeFMUstate)(c, bytes.as_ptr().cast::<c_char>(), bytes.len(), &mut state)
    };
    unsafe { (api().fmi2FreeFMUstate)(c, &mut state) };
    status
}

fn reference_state() -> &'static [u8] {
    static BYTES: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    BYTES.get_or_init(reference_serialized_state)
}

/// Every probe of the functions that take a component (40 of the 44).
pub fn probes() -> Vec<Probe> {
    vec![
        // ---- fmi2SetDebugLogging
        probe("fmi2SetDebugLogging", "one known category", IS_OK, |c| {
            debug_logging(c, &[c"logCalls"])
        }),
        probe("fmi2SetDebugLogging", "all categories", IS_OK, |c| {
            debug_logging(c, &[])
        }),
        probe("fmi2SetDebugLogging", "off", IS_OK, |c| unsafe {
            (api().fmi2SetDebugLogging)(c, 0, 0, null())
        }),
        probe("fmi2SetDebugLogging", "unknown category", IS_ERROR, |c| {
            debug_logging(c, &[c"noSuchCategory"])
        }),
        probe(
            "fmi2SetDebugLogging",
            "NULL array, n = 1",
            IS_ERROR,
            |c| unsafe { (api().fmi2SetDebugLogging)(c, 1, 1, null()) },
        ),
        probe(
            "fmi2SetDebugLogging",
            "NULL category",
            IS_ERROR,
            |c| unsafe { (api().fmi2SetDebugLogging)(c, 1, 1, [null()].as_ptr()) },
        ),
        // ---- initialization, termination, reset
        probe("fmi2SetupExperiment", "start 0", IS_OK, |c| unsafe {
            (api().fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0)
        }),
        probe(
            "fmi2SetupExperiment",
            "tolerance and stop time",
            IS_OK,
            |c| unsafe { (api().fmi2SetupExperiment)(c, 1, 1e-6, 0.5, 1, 5.0) },
        ),
        probe("fmi2SetupExperiment", "zero tolerance", IS_OK, |c| unsafe {
            (api().fmi2SetupExperiment)(c, 1, 0.0, 0.0, 0, 0.0)
        }),
        probe(
            "fmi2SetupExperiment",
            "negative tolerance",
            IS_ERROR,
            |c| unsafe { (api().fmi2SetupExperiment)(c, 1, -1e-6, 0.0, 0, 0.0) },
        ),
        probe(
            "fmi2SetupExperiment",
            "NaN tolerance",
            IS_ERROR,
            |c| unsafe { (api().fmi2SetupExperiment)(c, 1, f64::NAN, 0.0, 0, 0.0) },
        ),
        probe(
            "fmi2SetupExperiment",
            "infinite tolerance",
            IS_ERROR,
            |c| unsafe { (api().fmi2SetupExperiment)(c, 1, f64::INFINITY, 0.0, 0, 0.0) },
        ),
        probe(
            "fmi2SetupExperiment",
            "negative tolerance, not defined",
            IS_OK,
            |c| unsafe { (api().fmi2SetupExperiment)(c, 0, -1.0, 0.0, 0, 0.0) },
        ),
        probe("fmi2SetupExperiment", "NaN start", IS_ERROR, |c| unsafe {
            (api().fmi2SetupExperiment)(c, 0, 0.0, f64::NAN, 0, 0.0)
        }),
        probe(
            "fmi2SetupExperiment",
            "infinite start",
            IS_ERROR,
            |c| unsafe { (api().fmi2SetupExperiment)(c, 0, 0.0, f64::INFINITY, 0, 0.0) },
        ),
        probe("fmi2EnterInitializationMode", "valid", IS_OK, |c| unsafe {
            (api().fmi2EnterInitializationMode)(c)
        }),
        probe("fmi2ExitInitializationMode", "valid", IS_OK, |c| unsafe {
            (api().fmi2ExitInitializationMode)(c)
        }),
        probe("fmi2Terminate", "valid", IS_OK, |c| unsafe {
            (api().fmi2Terminate)(c)
        }),
        probe("fmi2Reset", "valid", IS_OK, |c| unsafe {
            (api().fmi2Reset)(c)
        }),
        // ---- fmi2GetReal
        probe("fmi2GetReal", "parameter and output", IS_OK, |c| {
            get_real(c, &[vr::K_SS, vr::PEAK_ACC_SEAT])
        }),
        probe("fmi2GetReal", "the issue-18 measures", IS_OK, |c| {
            get_real(c, &MEASURES)
        }),
        probe("fmi2GetReal", "nvr = 0, NULL arrays", IS_OK, |c| unsafe {
            (api().fmi2GetReal)(c, null(), 0, null_mut())
        }),
        probe("fmi2GetReal", "10000 references", IS_OK, |c| {
            get_real(c, &[vr::ACC_SEAT; LONG])
        }),
        probe("fmi2GetReal", "NULL vr", IS_ERROR, |c| unsafe {
            (api().fmi2GetReal)(c, null(), 1, [0.0].as_mut_ptr())
        }),
        probe("fmi2GetReal", "NULL value", IS_ERROR, |c| unsafe {
            (api().fmi2GetReal)(c, [vr::K_SS].as_ptr(), 1, null_mut())
        }),
        probe("fmi2GetReal", "unknown vr", IS_ERROR, |c| {
            get_real(c, &[vr::K_SS, UNKNOWN_VR])
        }),
        probe("fmi2GetReal", "vr = u32::MAX", IS_ERROR, |c| {
            get_real(c, &[u32::MAX])
        }),
        probe("fmi2GetReal", "Integer vr", IS_ERROR, |c| {
            get_real(c, &[vr::ROAD_SEED])
        }),
        // ---- fmi2GetInteger
        probe("fmi2GetInteger", "seed and road type", IS_OK, |c| {
            get_integer(c, &[vr::ROAD_SEED, vr::ROAD_TYPE])
        }),
        probe(
            "fmi2GetInteger",
            "nvr = 0, NULL arrays",
            IS_OK,
            |c| unsafe { (api().fmi2GetInteger)(c, null(), 0, null_mut()) },
        ),
        probe("fmi2GetInteger", "10000 references", IS_OK, |c| {
            get_integer(c, &[vr::ROAD_SEED; LONG])
        }),
        probe("fmi2GetInteger", "NULL vr", IS_ERROR, |c| unsafe {
            (api().fmi2GetInteger)(c, null(), 1, [0].as_mut_ptr())
        }),
        probe("fmi2GetInteger", "NULL value", IS_ERROR, |c| unsafe {
            (api().fmi2GetInteger)(c, [vr::ROAD_SEED].as_ptr(), 1, null_mut())
        }),
        probe("fmi2GetInteger", "Real vr", IS_ERROR, |c| {
            get_integer(c, &[vr::K_SS])
        }),
        probe("fmi2GetInteger", "vr = u32::MAX", IS_ERROR, |c| {
            get_integer(c, &[u32::MAX])
        }),
        // ---- Boolean: the one Boolean, iso_weighting
        probe("fmi2GetBoolean", "iso_weighting", IS_OK, |c| unsafe {
            (api().fmi2GetBoolean)(c, [vr::ISO_WEIGHTING].as_ptr(), 1, [0].as_mut_ptr())
        }),
        probe("fmi2GetBoolean", "nvr = 0", IS_OK, |c| unsafe {
            (api().fmi2GetBoolean)(c, null(), 0, null_mut())
        }),
        probe("fmi2GetBoolean", "10000 references", IS_OK, |c| unsafe {
            let mut values = vec![0; LONG];
            (api().fmi2GetBoolean)(
                c,
                [vr::ISO_WEIGHTING; LONG].as_ptr(),
                LONG,
                values.as_mut_ptr(),
            )
        }),
        probe("fmi2GetBoolean", "Real vr", IS_ERROR, |c| unsafe {
            (api().fmi2GetBoolean)(c, [vr::K_SS].as_ptr(), 1, [0].as_mut_ptr())
        }),
        probe("fmi2GetBoolean", "NULL vr", IS_ERROR, |c| unsafe {
            (api().fmi2GetBoolean)(c, null(), 1, [0].as_mut_ptr())
        }),
        probe("fmi2GetBoolean", "NULL value", IS_ERROR, |c| unsafe {
            (api().fmi2GetBoolean)(c, [vr::ISO_WEIGHTING].as_ptr(), 1, null_mut())
        }),
        probe("fmi2GetInteger", "Boolean vr", IS_ERROR, |c| {
            get_integer(c, &[vr::ISO_WEIGHTING])
        }),
        probe("fmi2GetReal", "Boolean vr", IS_ERROR, |c| {
            get_real(c, &[vr::ISO_WEIGHTING])
        }),
        // ---- String: the FMU has none
        probe("fmi2GetString", "nvr = 0", IS_OK, |c| unsafe {
            (api().fmi2GetString)(c, null(), 0, null_mut())
        }),
        probe("fmi2GetString", "any vr", IS_ERROR, |c| unsafe {
            (api().fmi2GetString)(c, [0].as_ptr(), 1, [null()].as_mut_ptr())
        }),
        probe("fmi2GetString", "NULL vr", IS_ERROR, |c| unsafe {
            (api().fmi2GetString)(c, null(), 1, [null()].as_mut_ptr())
        }),
        probe("fmi2SetBoolean", "nvr = 0", IS_OK, |c| unsafe {
            (api().fmi2SetBoolean)(c, null(), 0, null())
        }),
        probe("fmi2SetBoolean", "iso_weighting off", FIXED, |c| unsafe {
            (api().fmi2SetBoolean)(c, [vr::ISO_WEIGHTING].as_ptr(), 1, [0].as_ptr())
        }),
        probe(
            "fmi2SetBoolean",
            "iso_weighting, any non-zero",
            FIXED,
            |c| unsafe {
                (api().fmi2SetBoolean)(c, [vr::ISO_WEIGHTING].as_ptr(), 1, [-7].as_ptr())
            },
        ),
        probe("fmi2SetBoolean", "Real vr", IS_ERROR, |c| unsafe {
            (api().fmi2SetBoolean)(c, [vr::K_SS].as_ptr(), 1, [1].as_ptr())
        }),
        probe("fmi2SetBoolean", "output vr", IS_ERROR, |c| unsafe {
            (api().fmi2SetBoolean)(c, [vr::AWK_SEAT].as_ptr(), 1, [1].as_ptr())
        }),
        probe("fmi2SetBoolean", "NULL vr", IS_ERROR, |c| unsafe {
            (api().fmi2SetBoolean)(c, null(), 1, [1].as_ptr())
        }),
        probe("fmi2SetBoolean", "NULL value", IS_ERROR, |c| unsafe {
            (api().fmi2SetBoolean)(c, [vr::ISO_WEIGHTING].as_ptr(), 1, null())
        }),
        probe("fmi2SetInteger", "Boolean vr", IS_ERROR, |c| {
            set_integer(c, &[vr::ISO_WEIGHTING], &[0])
        }),
        probe("fmi2SetString", "nvr = 0", IS_OK, |c| unsafe {
            (api().fmi2SetString)(c, null(), 0, null())
        }),
        probe("fmi2SetString", "any vr", IS_ERROR, |c| unsafe {
            (api().fmi2SetString)(c, [0].as_ptr(), 1, [c"x".as_ptr()].as_ptr())
        }),
        probe("fmi2SetString", "NULL vr", IS_ERROR, |c| unsafe {
            (api().fmi2SetString)(c, null(), 1, [c"x".as_ptr()].as_ptr())
        }),
        // ---- fmi2SetReal
        probe("fmi2SetReal", "input", IS_OK, |c| {
            set_real(c, &[vr::Z_P1_IN], &[0.01])
        }),
        probe("fmi2SetReal", "design variable", FIXED, |c| {
            set_real(c, &[vr::K_SS], &[60_000.0])
        }),
        probe("fmi2SetReal", "at both bounds", FIXED, |c| {
            set_real(c, &[vr::K_SS, vr::C_SS], &[150_000.0, 1_000.0])
        }),
        probe("fmi2SetReal", "fault_time", FIXED, |c| {
            set_real(c, &[vr::FAULT_TIME], &[-1.0])
        }),
        probe("fmi2SetReal", "nvr = 0, NULL arrays", IS_OK, |c| unsafe {
            (api().fmi2SetReal)(c, null(), 0, null())
        }),
        probe("fmi2SetReal", "10000 references", IS_OK, |c| {
            set_real(c, &[vr::Z_P2_IN; LONG], &[0.0; LONG])
        }),
        probe("fmi2SetReal", "NULL vr", IS_ERROR, |c| unsafe {
            (api().fmi2SetReal)(c, null(), 1, [0.0].as_ptr())
        }),
        probe("fmi2SetReal", "NULL value", IS_ERROR, |c| unsafe {
            (api().fmi2SetReal)(c, [vr::Z_P1_IN].as_ptr(), 1, null())
        }),
        probe("fmi2SetReal", "NaN", IS_ERROR, |c| {
            set_real(c, &[vr::Z_P1_IN], &[f64::NAN])
        }),
        probe("fmi2SetReal", "+inf", IS_ERROR, |c| {
            set_real(c, &[vr::Z_P1_IN], &[f64::INFINITY])
        }),
        probe("fmi2SetReal", "-inf parameter", IS_ERROR, |c| {
            set_real(c, &[vr::R], &[f64::NEG_INFINITY])
        }),
        probe("fmi2SetReal", "above max", IS_ERROR, |c| {
            set_real(c, &[vr::K_SS], &[200_000.0])
        }),
        probe("fmi2SetReal", "below min", IS_ERROR, |c| {
            set_real(c, &[vr::C_SS], &[999.999])
        }),
        probe("fmi2SetReal", "output", IS_ERROR, |c| {
            set_real(c, &[vr::PEAK_ACC_SEAT], &[1.0])
        }),
        probe("fmi2SetReal", "issue-18 output", IS_ERROR, |c| {
            set_real(c, &[vr::AWK_SEAT, vr::ACC_SEAT_WK], &[1.0, 1.0])
        }),
        probe("fmi2SetReal", "unknown vr", IS_ERROR, |c| {
            set_real(c, &[UNKNOWN_VR], &[1.0])
        }),
        probe("fmi2SetReal", "vr = u32::MAX", IS_ERROR, |c| {
            set_real(c, &[u32::MAX], &[1.0])
        }),
        probe("fmi2SetReal", "Integer vr", IS_ERROR, |c| {
            set_real(c, &[vr::ROAD_SEED], &[1.0])
        }),
        // ---- fmi2SetInteger
        probe("fmi2SetInteger", "seed", FIXED, |c| {
            set_integer(c, &[vr::ROAD_SEED], &[7])
        }),
        probe("fmi2SetInteger", "extreme seeds", FIXED, |c| {
            set_integer(c, &[vr::ROAD_SEED, vr::ROAD_SEED], &[i32::MIN, i32::MAX])
        }),
        probe("fmi2SetInteger", "road type item", FIXED, |c| {
            set_integer(c, &[vr::ROAD_TYPE], &[1])
        }),
        probe(
            "fmi2SetInteger",
            "nvr = 0, NULL arrays",
            IS_OK,
            |c| unsafe { (api().fmi2SetInteger)(c, null(), 0, null()) },
        ),
        probe("fmi2SetInteger", "road type 7", IS_ERROR, |c| {
            set_integer(c, &[vr::ROAD_TYPE], &[7])
        }),
        probe("fmi2SetInteger", "road type -1", IS_ERROR, |c| {
            set_integer(c, &[vr::ROAD_TYPE], &[-1])
        }),
        probe("fmi2SetInteger", "Real vr", IS_ERROR, |c| {
            set_integer(c, &[vr::K_SS], &[1])
        }),
        probe("fmi2SetInteger", "vr = u32::MAX", IS_ERROR, |c| {
            set_integer(c, &[u32::MAX], &[1])
        }),
        probe("fmi2SetInteger", "NULL value", IS_ERROR, |c| unsafe {
            (api().fmi2SetInteger)(c, [vr::ROAD_SEED].as_ptr(), 1, null())
        }),
        // ---- FMU state
        probe("fmi2GetFMUstate", "new state", IS_OK, |c| {
            let mut state = null_mut();
            let status = unsafe { (api().fmi2GetFMUstate)(c, &mut state) };
            unsafe { (api().fmi2FreeFMUstate)(c, &mut state) };
            status
        }),
        probe("fmi2GetFMUstate", "into an existing state", IS_OK, |c| {
            with_fmu_state(c, |mut state| unsafe {
                (api().fmi2GetFMUstate)(c, &mut state)
            })
        }),
        probe("fmi2GetFMUstate", "NULL slot", IS_ERROR, |c| unsafe {
            (api().fmi2GetFMUstate)(c, null_mut())
        }),
        probe("fmi2SetFMUstate", "own state", IS_OK, |c| {
            with_fmu_state(c, |state| unsafe { (api().fmi2SetFMUstate)(c, state) })
        }),
        probe("fmi2SetFMUstate", "NULL state", IS_ERROR, |c| unsafe {
            (api().fmi2SetFMUstate)(c, null_mut())
        }),
        probe("fmi2FreeFMUstate", "own state", IS_OK, |c| {
            let mut state = null_mut();
            unsafe { (api().fmi2GetFMUstate)(c, &mut state) };
            unsafe { (api().fmi2FreeFMUstate)(c, &mut state) }
        }),
        probe("fmi2FreeFMUstate", "slot holding NULL", IS_OK, |c| unsafe {
            (api().fmi2FreeFMUstate)(c, &mut null_mut())
        }),
        probe("fmi2FreeFMUstate", "NULL slot", IS_ERROR, |c| unsafe {
            (api().fmi2FreeFMUstate)(c, null_mut())
        }),
        probe("fmi2SerializedFMUstateSize", "own state", IS_OK, |c| {
            with_fmu_state(c, |state| unsafe {
                (api().fmi2SerializedFMUstateSize)(c, state, &mut 0)
            })
        }),
        probe(
            "fmi2SerializedFMUstateSize",
            "NULL state",
            IS_ERROR,
            |c| unsafe { (api().fmi2SerializedFMUstateSize)(c, null_mut(), &mut 0) },
        ),
        probe("fmi2SerializedFMUstateSize", "NULL size", IS_ERROR, |c| {
            with_fmu_state(c, |state| unsafe {
                (api().fmi2SerializedFMUstateSize)(c, state, null_mut())
            })
        }),
        probe("fmi2SerializeFMUstate", "exact buffer", IS_OK, |c| {
            serialize_into(c, 0)
        }),
        probe("fmi2SerializeFMUstate", "larger buffer", IS_OK, |c| {
            serialize_into(c, 100)
        }),
        probe(
            "fmi2SerializeFMUstate",
            "buffer one byte short",
            IS_ERROR,
            |c| serialize_into(c, -1),
        ),
        probe(
            "fmi2SerializeFMUstate",
            "size 0, NULL buffer",
            IS_ERROR,
            |c| {
                with_fmu_state(c, |state| unsafe {
                    (api().fmi2SerializeFMUstate)(c, state, null_mut(), 0)
                })
            },
        ),
        probe("fmi2SerializeFMUstate", "NULL buffer", IS_ERROR, |c| {
            with_fmu_state(c, |state| unsafe {
                (api().fmi2SerializeFMUstate)(c, state, null_mut(), 1 << 16)
            })
        }),
        probe(
            "fmi2SerializeFMUstate",
            "NULL state",
            IS_ERROR,
            |c| unsafe {
                (api().fmi2SerializeFMUstate)(c, null_mut(), [0 as c_char; 8].as_mut_ptr(), 8)
            },
        ),
        probe("fmi2DeSerializeFMUstate", "reference bytes", IS_OK, |c| {
            deserialize(c, reference_state())
        }),
        probe(
            "fmi2DeSerializeFMUstate",
            "into an existing state",
            IS_OK,
            |c| {
                with_fmu_state(c, |mut state| unsafe {
                    let bytes = reference_state();
                    (api().fmi2DeSerializeFMUstate)(
                        c,
                        bytes.as_ptr().cast(),
                        bytes.len(),
                        &mut state,
                    )
                })
            },
        ),
        probe("fmi2DeSerializeFMUstate", "size 0", IS_ERROR, |c| {
            deserialize(c, &[])
        }),
        probe("fmi2DeSerializeFMUstate", "truncated", IS_ERROR, |c| {
            deserialize(c, &reference_state()[..reference_state().len() - 1])
        }),
        probe("fmi2DeSerializeFMUstate", "one byte more", IS_ERROR, |c| {
            deserialize(c, &[reference_state(), &[0]].concat())
        }),
        probe("fmi2DeSerializeFMUstate", "zeros", IS_ERROR, |c| {
            deserialize(c, &vec![0; reference_state().len()])
        }),
        probe("fmi2DeSerializeFMUstate", "1 MiB of 0xff", IS_ERROR, |c| {
            deserialize(c, &vec![0xff; 1 << 20])
        }),
        probe(
            "fmi2DeSerializeFMUstate",
            "NULL buffer",
            IS_ERROR,
            |c| unsafe { (api().fmi2DeSerializeFMUstate)(c, null(), 64, &mut null_mut()) },
        ),
        probe(
            "fmi2DeSerializeFMUstate",
            "NULL slot",
            IS_ERROR,
            |c| unsafe {
                let bytes = reference_state();
                (api().fmi2DeSerializeFMUstate)(c, bytes.as_ptr().cast(), bytes.len(), null_mut())
            },
        ),
        // ---- not provided
        probe(
            "fmi2GetDirectionalDerivative",
            "one unknown, one known",
            IS_ERROR,
            |c| unsafe {
                (api().fmi2GetDirectionalDerivative)(
                    c,
                    [vr::ACC_SEAT].as_ptr(),
                    1,
                    [vr::Z_P1_IN].as_ptr(),
                    1,
                    [1.0].as_ptr(),
                    [0.0].as_mut_ptr(),
                )
            },
        ),
        probe(
            "fmi2GetDirectionalDerivative",
            "NULL arrays",
            IS_ERROR,
            |c| unsafe {
                (api().fmi2GetDirectionalDerivative)(c, null(), 0, null(), 0, null(), null_mut())
            },
        ),
        probe(
            "fmi2GetRealOutputDerivatives",
            "order 1",
            IS_ERROR,
            |c| unsafe {
                (api().fmi2GetRealOutputDerivatives)(
                    c,
                    [vr::ACC_SEAT].as_ptr(),
                    1,
                    [1].as_ptr(),
                    [0.0].as_mut_ptr(),
                )
            },
        ),
        probe(
            "fmi2GetRealOutputDerivatives",
            "NULL arrays",
            IS_ERROR,
            |c| unsafe { (api().fmi2GetRealOutputDerivatives)(c, null(), 0, null(), null_mut()) },
        ),
        // ---- Model Exchange: an error in every state
        probe("fmi2EnterEventMode", "valid", IS_ERROR, |c| unsafe {
            (api().fmi2EnterEventMode)(c)
        }),
        probe(
            "fmi2NewDiscreteStates",
            "NULL event info",
            IS_ERROR,
            |c| unsafe { (api().fmi2NewDiscreteStates)(c, null_mut()) },
        ),
        probe(
            "fmi2EnterContinuousTimeMode",
            "valid",
            IS_ERROR,
            |c| unsafe { (api().fmi2EnterContinuousTimeMode)(c) },
        ),
        probe(
            "fmi2CompletedIntegratorStep",
            "valid",
            IS_ERROR,
            |c| unsafe { (api().fmi2CompletedIntegratorStep)(c, 1, &mut 0, &mut 0) },
        ),
        probe(
            "fmi2CompletedIntegratorStep",
            "NULL outputs",
            IS_ERROR,
            |c| unsafe { (api().fmi2CompletedIntegratorStep)(c, 1, null_mut(), null_mut()) },
        ),
        probe("fmi2SetTime", "NaN", IS_ERROR, |c| unsafe {
            (api().fmi2SetTime)(c, f64::NAN)
        }),
        probe(
            "fmi2SetContinuousStates",
            "10 states",
            IS_ERROR,
            |c| unsafe { (api().fmi2SetContinuousStates)(c, [0.0; 10].as_ptr(), 10) },
        ),
        probe(
            "fmi2GetDerivatives",
            "NULL, nx = 10",
            IS_ERROR,
            |c| unsafe { (api().fmi2GetDerivatives)(c, null_mut(), 10) },
        ),
        probe("fmi2GetEventIndicators", "ni = 0", IS_ERROR, |c| unsafe {
            (api().fmi2GetEventIndicators)(c, null_mut(), 0)
        }),
        probe(
            "fmi2GetContinuousStates",
            "10 states",
            IS_ERROR,
            |c| unsafe { (api().fmi2GetContinuousStates)(c, [0.0; 10].as_mut_ptr(), 10) },
        ),
        probe(
            "fmi2GetNominalsOfContinuousStates",
            "10 states",
            IS_ERROR,
            |c| unsafe { (api().fmi2GetNominalsOfContinuousStates)(c, [0.0; 10].as_mut_ptr(), 10) },
        ),
        // ---- fmi2SetRealInputDerivatives
        probe(
            "fmi2SetRealInputDerivatives",
            "both inputs, order 1",
            IS_OK,
            |c| input_derivatives(c, &[vr::Z_P1_IN, vr::Z_P2_IN], &[1, 1], &[0.1, -0.1]),
        ),
        probe(
            "fmi2SetRealInputDerivatives",
            "nvr = 0, NULL arrays",
            IS_OK,
            |c| unsafe { (api().fmi2SetRealInputDerivatives)(c, null(), 0, null(), null()) },
        ),
        probe("fmi2SetRealInputDerivatives", "order 2", IS_ERROR, |c| {
            input_derivatives(c, &[vr::Z_P1_IN], &[2], &[0.1])
        }),
        probe("fmi2SetRealInputDerivatives", "order 0", IS_ERROR, |c| {
            input_derivatives(c, &[vr::Z_P1_IN], &[0], &[0.1])
        }),
        probe("fmi2SetRealInputDerivatives", "NaN", IS_ERROR, |c| {
            input_derivatives(c, &[vr::Z_P1_IN], &[1], &[f64::NAN])
        }),
        probe(
            "fmi2SetRealInputDerivatives",
            "parameter vr",
            IS_ERROR,
            |c| input_derivatives(c, &[vr::K_SS], &[1], &[0.1]),
        ),
        probe(
            "fmi2SetRealInputDerivatives",
            "vr = u32::MAX",
            IS_ERROR,
            |c| input_derivatives(c, &[u32::MAX], &[1], &[0.1]),
        ),
        probe(
            "fmi2SetRealInputDerivatives",
            "NULL order",
            IS_ERROR,
            |c| unsafe {
                (api().fmi2SetRealInputDerivatives)(
                    c,
                    [vr::Z_P1_IN].as_ptr(),
                    1,
                    null(),
                    [0.1].as_ptr(),
                )
            },
        ),
        // ---- fmi2DoStep
        probe("fmi2DoStep", "10 ms", IS_OK, |c| step(c, 0.01)),
        probe("fmi2DoStep", "off-grid 0.3 ms", IS_OK, |c| step(c, 3e-4)),
        probe("fmi2DoStep", "1e-300 s", IS_OK, |c| step(c, 1e-300)),
        probe("fmi2DoStep", "noSetFMUStatePrior = 42", IS_OK, |c| unsafe {
            (api().fmi2DoStep)(c, current_time(c), 0.01, 42)
        }),
        probe("fmi2DoStep", "h = 0", IS_ERROR, |c| step(c, 0.0)),
        probe("fmi2DoStep", "h < 0", IS_ERROR, |c| step(c, -0.01)),
        probe("fmi2DoStep", "h = NaN", IS_ERROR, |c| step(c, f64::NAN)),
        probe("fmi2DoStep", "h = inf", IS_ERROR, |c| {
            step(c, f64::INFINITY)
        }),
        probe("fmi2DoStep", "h = 1e300", IS_ERROR, |c| step(c, 1e300)),
        probe("fmi2DoStep", "t = NaN", IS_ERROR, |c| unsafe {
            (api().fmi2DoStep)(c, f64::NAN, 0.01, 0)
        }),
        probe("fmi2DoStep", "t ahead of the FMU", IS_ERROR, |c| unsafe {
            (api().fmi2DoStep)(c, current_time(c) + 1.0, 0.01, 0)
        }),
        probe("fmi2CancelStep", "valid", IS_ERROR, |c| unsafe {
            (api().fmi2CancelStep)(c)
        }),
        // ---- status queries
        probe("fmi2GetStatus", "doStepStatus", IS_DISCARD, |c| unsafe {
            (api().fmi2GetStatus)(c, 0, &mut 0)
        }),
        probe("fmi2GetStatus", "kind 99", IS_ERROR, |c| unsafe {
            (api().fmi2GetStatus)(c, 99, &mut 0)
        }),
        probe("fmi2GetStatus", "kind -1", IS_ERROR, |c| unsafe {
            (api().fmi2GetStatus)(c, -1, &mut 0)
        }),
        probe(
            "fmi2GetRealStatus",
            "lastSuccessfulTime",
            IS_OK,
            |c| unsafe { (api().fmi2GetRealStatus)(c, 2, &mut 0.0) },
        ),
        probe("fmi2GetRealStatus", "NULL value", IS_ERROR, |c| unsafe {
            (api().fmi2GetRealStatus)(c, 2, null_mut())
        }),
        probe("fmi2GetRealStatus", "kind i32::MAX", IS_ERROR, |c| unsafe {
            (api().fmi2GetRealStatus)(c, i32::MAX, &mut 0.0)
        }),
        probe("fmi2GetIntegerStatus", "kind 0", IS_DISCARD, |c| unsafe {
            (api().fmi2GetIntegerStatus)(c, 0, &mut 0)
        }),
        probe("fmi2GetBooleanStatus", "terminated", IS_OK, |c| unsafe {
            (api().fmi2GetBooleanStatus)(c, 3, &mut 0)
        }),
        probe("fmi2GetBooleanStatus", "NULL value", IS_ERROR, |c| unsafe {
            (api().fmi2GetBooleanStatus)(c, 3, null_mut())
        }),
        probe("fmi2GetBooleanStatus", "kind 0", IS_ERROR, |c| unsafe {
            (api().fmi2GetBooleanStatus)(c, 0, &mut 0)
        }),
        probe(
            "fmi2GetStringStatus",
            "pendingStatus",
            IS_DISCARD,
            |c| unsafe { (api().fmi2GetStringStatus)(c, 1, &mut null()) },
        ),
        probe("fmi2GetStringStatus", "kind 0", IS_ERROR, |c| unsafe {
            (api().fmi2GetStringStatus)(c, 0, &mut null())
        }),
    ]
}

/// Serializes the instance's state into a buffer `extra` bytes longer than needed.
fn serialize_into(c: C, extra: isize) -> i32 {
    with_fmu_state(c, |state| {
        let mut size = 0;
        unsafe { (api().fmi2SerializedFMUstateSize)(c, state, &mut size) };
        let length = size.saturating_add_signed(extra);
        let mut buffer = vec![0 as c_char; length.max(1)];
        unsafe { (api().fmi2SerializeFMUstate)(c, state, buffer.as_mut_ptr(), length) }
    })
}

/// One instance with its logger; freed on drop (fmi2FreeInstance in whatever state).
pub struct Instance {
    pub c: C,
    pub recorder: Box<Recorder>,
    _callbacks: Box<CallbackFunctions>,
}

impl Instance {
    pub fn new() -> Instance {
        let (c, recorder, callbacks) = instantiate_logged("misuse");
        Instance {
            c,
            recorder,
            _callbacks: callbacks,
        }
    }

    /// A new instance driven to `state` along the standard's transitions.
    pub fn in_state(state: State) -> Instance {
        let instance = Instance::new();
        let c = instance.c;
        let check = |status: i32, what: &str| {
            assert_eq!(status, OK, "{what}: {}", instance.recorder.last_error());
        };
        unsafe {
            match state {
                State::Instantiated => {}
                State::InitializationMode => check((api().fmi2EnterInitializationMode)(c), "enter"),
                State::StepComplete | State::Terminated => {
                    check((api().fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0), "setup");
                    check((api().fmi2EnterInitializationMode)(c), "enter");
                    check((api().fmi2ExitInitializationMode)(c), "exit");
                    check((api().fmi2DoStep)(c, 0.0, 0.01, 1), "step");
                    if state == State::Terminated {
                        check((api().fmi2Terminate)(c), "terminate");
                    }
                }
                State::Error => assert_eq!((api().fmi2DoStep)(c, 0.0, 0.01, 1), ERROR),
            }
        }
        assert_eq!(
            instance.state(),
            Ok(state),
            "driving the instance to {state:?}"
        );
        instance
    }

    /// The machine state, read from the serialized FMU state (byte 12: after the 8-byte
    /// magic and the 4-byte version, see `fmu_state.rs`).
    pub fn state(&self) -> Result<State, String> {
        let bytes = serialized_state(self.c).map_err(|s| format!("no FMU state (status {s})"))?;
        match bytes.get(12) {
            Some(&byte) if (byte as usize) < STATES.len() => Ok(STATES[byte as usize]),
            other => Err(format!("machine state byte {other:?}")),
        }
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        unsafe { (api().fmi2FreeInstance)(self.c) }
    }
}

/// One run of a probe in one state: what it returned against what the standard says.
#[derive(Debug)]
pub struct Outcome {
    pub case: String,
    pub failure: Option<String>,
}

/// Runs `probe` on a fresh instance in `state`, then checks the status, the state the
/// instance is left in, and that reset brings it back to a working lifecycle.
pub fn run_in_state(probe: &Probe, state: State) -> Outcome {
    let case = format!("{} [{}] in {state:?}", probe.function, probe.variant);
    let instance = Instance::in_state(state);
    let expected = if allowed(probe.function, state) {
        probe.expect.status(state)
    } else {
        ERROR
    };
    let status = (probe.call)(instance.c);
    let mut failures = Vec::new();
    if status != expected {
        failures.push(format!(
            "returned {status}, the standard says {expected} (last error: {:?})",
            instance.recorder.last_error()
        ));
    }
    let after = state_after(probe.function, state, status);
    match instance.state() {
        Ok(actual) if actual == after => {}
        actual => failures.push(format!("left in {actual:?}, expected {after:?}")),
    }
    if status == ERROR && instance.recorder.last_error().is_empty() {
        failures.push("an error was returned without a log message".to_owned());
    }
    if let Err(problem) = lifecycle_after_reset(&instance) {
        failures.push(problem);
    }
    Outcome {
        case,
        failure: (!failures.is_empty()).then(|| failures.join("; ")),
    }
}

/// Reset, initialize and step: an instance that survived misuse must still work.
fn lifecycle_after_reset(instance: &Instance) -> Result<(), String> {
    let c = instance.c;
    let calls: [(&str, i32); 5] = unsafe {
        [
            ("fmi2Reset", (api().fmi2Reset)(c)),
            (
                "fmi2SetupExperiment",
                (api().fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0),
            ),
            (
                "fmi2EnterInitializationMode",
                (api().fmi2EnterInitializationMode)(c),
            ),
            (
                "fmi2ExitInitializationMode",
                (api().fmi2ExitInitializationMode)(c),
            ),
            ("fmi2DoStep", (api().fmi2DoStep)(c, 0.0, 0.01, 1)),
        ]
    };
    match calls.iter().find(|(_, status)| *status != OK) {
        None => Ok(()),
        Some((name, status)) => Err(format!(
            "after reset, {name} returned {status}: {}",
            instance.recorder.last_error()
        )),
    }
}

/// Runs `probe` with a NULL component: every function must refuse it with an error.
pub fn run_on_null(probe: &Probe) -> Outcome {
    let status = (probe.call)(null_mut());
    Outcome {
        case: format!("{} [{}] on a NULL component", probe.function, probe.variant),
        failure: (status != ERROR).then(|| format!("returned {status}, expected {ERROR}")),
    }
}

/// The four functions without a component: inquiry, instantiation and freeing.
pub fn component_free_cases() -> Vec<Outcome> {
    let recorder = Recorder::new();
    let callbacks = recorder.callbacks();
    let guid = CString::new(GUID).unwrap();
    let wrong_guid = c"{00000000-0000-0000-0000-000000000000}";
    type Arguments = (*const c_char, i32, *const c_char, *const c_void, i32, i32);
    let callbacks_pointer = &callbacks as *const _ as *const c_void;
    let name = c"misuse".as_ptr();
    let instantiations: [(&str, Arguments, bool); 11] = [
        (
            "valid",
            (name, CO_SIMULATION, guid.as_ptr(), callbacks_pointer, 0, 0),
            true,
        ),
        (
            "visible, logging on",
            (name, CO_SIMULATION, guid.as_ptr(), callbacks_pointer, 1, 1),
            true,
        ),
        (
            "NULL callbacks",
            (name, CO_SIMULATION, guid.as_ptr(), null(), 0, 1),
            true,
        ),
        (
            "NULL name",
            (
                null(),
                CO_SIMULATION,
                guid.as_ptr(),
                callbacks_pointer,
                0,
                0,
            ),
            false,
        ),
        (
            "empty name",
            (
                c"".as_ptr(),
                CO_SIMULATION,
                guid.as_ptr(),
                callbacks_pointer,
                0,
                0,
            ),
            false,
        ),
        (
            "NULL GUID",
            (name, CO_SIMULATION, null(), callbacks_pointer, 0, 0),
            false,
        ),
        (
            "wrong GUID",
            (
                name,
                CO_SIMULATION,
                wrong_guid.as_ptr(),
                callbacks_pointer,
                0,
                0,
            ),
            false,
        ),
        (
            "empty GUID",
            (name, CO_SIMULATION, c"".as_ptr(), callbacks_pointer, 0, 0),
            false,
        ),
        (
            "Model Exchange",
            (name, 0, guid.as_ptr(), callbacks_pointer, 0, 0),
            false,
        ),
        (
            "fmuType 99",
            (name, 99, guid.as_ptr(), callbacks_pointer, 0, 0),
            false,
        ),
        (
            "fmuType -1",
            (name, -1, guid.as_ptr(), callbacks_pointer, 0, 0),
            false,
        ),
    ];
    let mut outcomes: Vec<Outcome> = instantiations
        .into_iter()
        .map(
            |(variant, (name, kind, guid, callbacks, visible, logging), succeeds)| {
                let c = unsafe {
                    (api().fmi2Instantiate)(
                        name,
                        kind,
                        guid,
                        c"file:///nowhere".as_ptr(),
                        callbacks.cast(),
                        visible,
                        logging,
                    )
                };
                let failure = (c.is_null() == succeeds).then(|| {
                    format!(
                        "instance {}, expected {}",
                        if c.is_null() { "NULL" } else { "created" },
                        if succeeds { "created" } else { "NULL" }
                    )
                });
                unsafe { (api().fmi2FreeInstance)(c) };
                Outcome {
                    case: format!("fmi2Instantiate [{variant}]"),
                    failure,
                }
            },
        )
        .collect();
    unsafe { (api().fmi2FreeInstance)(null_mut()) };
    outcomes.push(Outcome {
        case: "fmi2FreeInstance [NULL]".to_owned(),
        failure: None,
    });
    for state in STATES {
        // Freeing in every state is what dropping the instance does.
        drop(Instance::in_state(state));
        outcomes.push(Outcome {
            case: format!("fmi2FreeInstance in {state:?}"),
            failure: None,
        });
    }
    let text = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    for (function, answer, expected) in [
        (
            "fmi2GetTypesPlatform",
            text(unsafe { (api().fmi2GetTypesPlatform)() }),
            "default",
        ),
        (
            "fmi2GetVersion",
            text(unsafe { (api().fmi2GetVersion)() }),
            "2.0",
        ),
    ] {
        outcomes.push(Outcome {
            case: format!("{function} [no component]"),
            failure: (answer != expected).then(|| format!("{answer:?}, expected {expected:?}")),
        });
    }
    outcomes
}

/// The names of the functions the probes and the component-free cases cover.
pub fn covered_functions() -> Vec<&'static str> {
    let mut names: Vec<&str> = probes().iter().map(|p| p.function).collect();
    names.extend([
        "fmi2Instantiate",
        "fmi2FreeInstance",
        "fmi2GetTypesPlatform",
        "fmi2GetVersion",
    ]);
    names.sort_unstable();
    names.dedup();
    names
}

/// The whole matrix: every probe in every state and on NULL, plus the component-free
/// cases.
pub fn run_all() -> Vec<Outcome> {
    let probes = probes();
    let mut outcomes = Vec::new();
    for probe in &probes {
        for state in STATES {
            outcomes.push(run_in_state(probe, state));
        }
        outcomes.push(run_on_null(probe));
    }
    outcomes.extend(component_free_cases());
    outcomes
}
