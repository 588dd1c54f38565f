//! The FMU as a master sees it: the built cdylib loaded with `libloading` and driven
//! through the raw FMI 2.0 C ABI. Requires the library built by `cargo xtask fmu` (path
//! from `MFDE_VEHICLE_FMU_SO`, default `target/release/libvehicle5dof.so`); a missing
//! library fails the tests, it never skips them.
//!
//! The logger is `tests/support/test_logger.c`, compiled by `build.rs` and linked into
//! test targets only: stable Rust cannot define the C-variadic logger, and a C logger
//! that formats with `vsnprintf` is what a real master does.
// It drives the FMU through its raw C ABI, which takes unsafe calls.
#![allow(unsafe_code)]

use std::ffi::{CString, c_char};
use std::ptr::{null, null_mut};
#[path = "support/cabi.rs"]
mod cabi;
#[path = "support/recorder.rs"]
mod recorder;

use cabi::{C, CallbackFunctions, api, library_path};
use recorder::{Recorder, instantiate_logged};
use vehicle5dof::model::{ExternalRoad, Parameters, Simulator};
use vehicle5dof::model_description::{GUID, vr};

const OK: i32 = 0;
const DISCARD: i32 = 2;
const ERROR: i32 = 3;
const CO_SIMULATION: i32 = 1;
const MODEL_EXCHANGE: i32 = 0;

/// One FMU instance with its recorder; freed on drop.
struct Fmu {
    c: C,
    recorder: Box<Recorder>,
    _callbacks: Box<CallbackFunctions>,
}

// The standard allows different instances on different threads.
unsafe impl Send for Fmu {}

const DESIGN: [(u32, f64); 7] = [
    (vr::K_SS, 60_000.0),
    (vr::C_SS, 1_800.0),
    (vr::K_S1, 12_000.0),
    (vr::C_S1, 900.0),
    (vr::K_S2, 18_000.0),
    (vr::C_S2, 1_100.0),
    (vr::R, 0.4),
];
const OBJECTIVES: [u32; 5] = [
    vr::PEAK_ACC_SEAT,
    vr::PEAK_V_1,
    vr::PEAK_V_2,
    vr::PEAK_D_1,
    vr::PEAK_D_2,
];

fn instantiate_with(name: &str, fmu_type: i32, guid: &str, recorder: &Recorder) -> C {
    let callbacks = recorder.callbacks();
    let name = CString::new(name).unwrap();
    let guid = CString::new(guid).unwrap();
    unsafe {
        (api().fmi2Instantiate)(
            name.as_ptr(),
            fmu_type,
            guid.as_ptr(),
            null(),
            &callbacks,
            0,
            0,
        )
    }
}

impl Fmu {
    fn new() -> Fmu {
        let (c, recorder, callbacks) = instantiate_logged("vehicle");
        Fmu {
            c,
            recorder,
            _callbacks: callbacks,
        }
    }

    fn set_real(&self, pairs: &[(u32, f64)]) -> i32 {
        let (refs, values): (Vec<u32>, Vec<f64>) = pairs.iter().copied().unzip();
        unsafe { (api().fmi2SetReal)(self.c, refs.as_ptr(), refs.len(), values.as_ptr()) }
    }

    fn set_integer(&self, pairs: &[(u32, i32)]) -> i32 {
        let (refs, values): (Vec<u32>, Vec<i32>) = pairs.iter().copied().unzip();
        unsafe { (api().fmi2SetInteger)(self.c, refs.as_ptr(), refs.len(), values.as_ptr()) }
    }

    fn get_real(&self, refs: &[u32]) -> Result<Vec<f64>, i32> {
        let mut values = vec![f64::NAN; refs.len()];
        let status =
            unsafe { (api().fmi2GetReal)(self.c, refs.as_ptr(), refs.len(), values.as_mut_ptr()) };
        if status == OK {
            Ok(values)
        } else {
            Err(status)
        }
    }

    fn setup(&self, start: f64) -> i32 {
        unsafe { (api().fmi2SetupExperiment)(self.c, 0, 0.0, start, 0, 0.0) }
    }

    /// Set up with a defined stop time.
    fn setup_until(&self, start: f64, stop: f64) -> i32 {
        unsafe { (api().fmi2SetupExperiment)(self.c, 0, 0.0, start, 1, stop) }
    }

    fn enter(&self) -> i32 {
        unsafe { (api().fmi2EnterInitializationMode)(self.c) }
    }

    fn exit(&self) -> i32 {
        unsafe { (api().fmi2ExitInitializationMode)(self.c) }
    }

    fn step(&self, t: f64, h: f64) -> i32 {
        unsafe { (api().fmi2DoStep)(self.c, t, h, 1) }
    }

    fn reset(&self) -> i32 {
        unsafe { (api().fmi2Reset)(self.c) }
    }

    /// Set up with `design` and the double bump or random road, and initialise at 0.
    fn initialize(&self, design: &[(u32, f64)]) {
        assert_eq!(self.setup(0.0), OK);
        assert_eq!(self.set_real(design), OK, "{}", self.recorder.last_error());
        assert_eq!(self.enter(), OK);
        assert_eq!(self.exit(), OK, "{}", self.recorder.last_error());
    }

    /// One evaluation as the optimiser does it: one 5 s step, then the objectives.
    fn evaluate(&self, design: &[(u32, f64)]) -> Vec<f64> {
        self.initialize(design);
        assert_eq!(self.step(0.0, 5.0), OK, "{}", self.recorder.last_error());
        self.get_real(&OBJECTIVES)
            .expect("objectives are readable after a step")
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { (api().fmi2FreeInstance)(self.c) }
    }
}

fn reference_objectives(design: &[(u32, f64)], step: f64, stop: f64) -> Vec<f64> {
    let mut parameters = Parameters::default();
    for &(value_reference, value) in design {
        match value_reference {
            vr::K_SS => parameters.k_ss = value,
            vr::C_SS => parameters.c_ss = value,
            vr::K_S1 => parameters.k_s1 = value,
            vr::C_S1 => parameters.c_s1 = value,
            vr::K_S2 => parameters.k_s2 = value,
            vr::C_S2 => parameters.c_s2 = value,
            vr::R => parameters.r = value,
            _ => unreachable!("only design variables are set here"),
        }
    }
    let mut simulator = Simulator::new();
    simulator.initialize(&parameters, 0.0).unwrap();
    let mut time = 0.0;
    while time < stop {
        simulator.do_step(step, &ExternalRoad::default()).unwrap();
        time += step;
    }
    let o = simulator.outputs();
    vec![
        o.peak_acc_seat,
        o.peak_v_1,
        o.peak_v_2,
        o.peak_d_1,
        o.peak_d_2,
    ]
}

const ALL_FUNCTIONS: [&str; 44] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

#[test]
fn the_library_exports_every_fmi2_function_and_no_other_fmi2_symbol() {
    let output = std::process::Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(library_path())
        .output()
        .expect("nm (binutils) runs");
    assert!(output.status.success());
    let listing = String::from_utf8_lossy(&output.stdout);
    let exported: Vec<&str> = listing
        .lines()
        .filter_map(|line| line.split_whitespace().nth(2))
        .filter(|s| s.starts_with("fmi2"))
        .collect();
    for name in ALL_FUNCTIONS {
        assert!(exported.contains(&name), "{name} is not exported");
    }
    assert_eq!(
        exported.len(),
        ALL_FUNCTIONS.len(),
        "unexpected fmi2 symbols: {exported:?}"
    );
}

/// The outputs added by issue 18, in value-reference order.
const MEASURES: [u32; 10] = [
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

#[test]
fn the_measures_match_the_model_and_resume_bit_for_bit_from_a_serialized_state() {
    let fmu = Fmu::new();
    fmu.initialize(&DESIGN);
    // 2.5003 s ends between grid points: the filter is propagated over the fraction.
    assert_eq!(fmu.step(0.0, 2.5003), OK);
    let mut state = null_mut();
    assert_eq!(unsafe { (api().fmi2GetFMUstate)(fmu.c, &mut state) }, OK);
    let mut size = 0;
    assert_eq!(
        unsafe { (api().fmi2SerializedFMUstateSize)(fmu.c, state, &mut size) },
        OK
    );
    let mut buffer = vec![0 as c_char; size];
    assert_eq!(
        unsafe { (api().fmi2SerializeFMUstate)(fmu.c, state, buffer.as_mut_ptr(), size) },
        OK
    );
    assert_eq!(unsafe { (api().fmi2FreeFMUstate)(fmu.c, &mut state) }, OK);
    assert_eq!(fmu.step(2.5003, 0.7), OK);
    assert_eq!(fmu.step(3.2003, 1.7997), OK);
    let expected = fmu.get_real(&MEASURES).unwrap();

    let mut parameters = Parameters::default();
    (
        parameters.k_ss,
        parameters.c_ss,
        parameters.k_s1,
        parameters.c_s1,
    ) = (60_000.0, 1_800.0, 12_000.0, 900.0);
    (parameters.k_s2, parameters.c_s2, parameters.r) = (18_000.0, 1_100.0, 0.4);
    let mut simulator = Simulator::new();
    simulator.initialize(&parameters, 0.0).unwrap();
    for h in [2.5003, 0.7, 1.7997] {
        simulator.do_step(h, &ExternalRoad::default()).unwrap();
    }
    let o = simulator.outputs();
    let model = [
        o.awk_seat,
        o.vdv_seat,
        o.crest_seat,
        o.dtl_rms_1,
        o.dtl_rms_2,
        o.dtl_peak_1,
        o.dtl_peak_2,
        o.lift_off_1,
        o.lift_off_2,
        o.acc_seat_wk,
    ];
    assert_eq!(expected, model, "the ABI reads the model's measures");
    assert!(o.awk_seat > 0.05 && o.vdv_seat > 0.05 && o.acc_seat_wk != 0.0);

    let other = Fmu::new();
    let mut restored = null_mut();
    assert_eq!(
        unsafe { (api().fmi2DeSerializeFMUstate)(other.c, buffer.as_ptr(), size, &mut restored) },
        OK
    );
    assert_eq!(unsafe { (api().fmi2SetFMUstate)(other.c, restored) }, OK);
    assert_eq!(other.step(2.5003, 0.7), OK);
    assert_eq!(other.step(3.2003, 1.7997), OK);
    assert_eq!(
        other.get_real(&MEASURES).unwrap(),
        expected,
        "the filter states and the measures resume bit for bit"
    );
    assert_eq!(
        unsafe { (api().fmi2FreeFMUstate)(other.c, &mut restored) },
        OK
    );
}

#[test]
fn a_full_lifecycle_twice_through_reset_matches_the_model() {
    let fmu = Fmu::new();
    let first = fmu.evaluate(&DESIGN);
    assert_eq!(unsafe { (api().fmi2Terminate)(fmu.c) }, OK);
    assert!(
        fmu.get_real(&OBJECTIVES).is_ok(),
        "outputs stay readable after terminate"
    );
    assert_eq!(fmu.reset(), OK);
    let second = fmu.evaluate(&DESIGN);
    assert_eq!(first, second);
    assert_eq!(first, reference_objectives(&DESIGN, 5.0, 5.0));
    assert!(first.iter().all(|v| v.is_finite() && *v > 0.0), "{first:?}");
}

/// Every Real output, after one evaluation of `design` on the road of `seed`.
fn every_output(fmu: &Fmu, design: &[(u32, f64)], seed: i32) -> Vec<u64> {
    assert_eq!(fmu.set_integer(&[(vr::ROAD_SEED, seed)]), OK);
    fmu.evaluate(design);
    output_bits(fmu).expect("outputs are readable")
}

/// The value references of every Real output.
fn real_outputs() -> Vec<u32> {
    let outputs: Vec<u32> = vehicle5dof::model_description::VARIABLES
        .iter()
        .filter(|v| {
            v.variable_type == vehicle5dof::model_description::VariableType::Real
                && v.causality == vehicle5dof::model_description::Causality::Output
        })
        .map(|v| v.value_reference)
        .collect();
    assert!(outputs.len() > 30, "{} outputs", outputs.len());
    outputs
}

/// The bits of every Real output.
fn output_bits(fmu: &Fmu) -> Result<Vec<u64>, i32> {
    let values = fmu.get_real(&real_outputs())?;
    Ok(values.into_iter().map(f64::to_bits).collect())
}

#[test]
fn reset_then_new_parameters_or_a_new_road_gives_a_fresh_instances_numbers() {
    // The instance keeps its discretisation across fmi2Reset and reuses it when only the
    // road changes (issue 15); the numbers must be those of a fresh instance anyway.
    let other: Vec<(u32, f64)> = DESIGN.iter().map(|&(r, v)| (r, v * 1.1)).collect();
    let reused = Fmu::new();
    let mut results = Vec::new();
    for (design, seed) in [
        (&DESIGN[..], 1),
        (&DESIGN[..], 7),
        (&other[..], 7),
        (&DESIGN[..], 1),
    ] {
        assert_eq!(reused.reset(), OK);
        let fresh = every_output(&Fmu::new(), design, seed);
        let again = every_output(&reused, design, seed);
        assert_eq!(again, fresh, "seed {seed}, design {design:?}");
        results.push(fresh);
    }
    assert_ne!(results[0], results[1], "a new road seed moves the outputs");
    assert_ne!(results[1], results[2], "a new design moves the outputs");
    assert_eq!(results[0], results[3]);
}

#[test]
fn reset_restores_the_start_values() {
    let fmu = Fmu::new();
    fmu.initialize(&DESIGN);
    assert_eq!(fmu.reset(), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(
        fmu.get_real(&[vr::K_SS, vr::FAULT_TIME]),
        Ok(vec![100_000.0, -1.0])
    );
    let mut seed = 0;
    assert_eq!(
        unsafe { (api().fmi2GetInteger)(fmu.c, &vr::ROAD_SEED, 1, &mut seed) },
        OK
    );
    assert_eq!(seed, 1);
}

#[test]
fn illegal_call_sequences_are_refused_with_the_function_and_the_state() {
    let fmu = Fmu::new();
    assert_eq!(fmu.step(0.0, 0.1), ERROR);
    let message = fmu.recorder.last_error();
    assert!(
        message.contains("fmi2DoStep")
            && message.contains("instantiated")
            && message.contains("stepComplete"),
        "{message}"
    );
    // The error state allows reading and resetting, nothing that advances the model.
    assert_eq!(fmu.enter(), ERROR);
    assert!(fmu.recorder.last_error().contains("state error"));
    assert_eq!(fmu.reset(), OK);

    assert_eq!(fmu.get_real(&[vr::K_SS]), Err(ERROR));
    assert!(fmu.recorder.last_error().contains("fmi2GetReal"));
    assert_eq!(fmu.reset(), OK);

    fmu.initialize(&DESIGN);
    assert_eq!(fmu.set_real(&[(vr::K_SS, 70_000.0)]), ERROR);
    let message = fmu.recorder.last_error();
    assert!(
        message.contains("k_ss") && message.contains("fixed parameter"),
        "{message}"
    );
    assert_eq!(fmu.reset(), OK);

    fmu.initialize(&DESIGN);
    assert_eq!(unsafe { (api().fmi2CancelStep)(fmu.c) }, ERROR);
    assert!(fmu.recorder.last_error().contains("fmi2CancelStep"));

    let mut state = null_mut();
    assert_eq!(
        unsafe { (api().fmi2GetFMUstate)(null_mut(), &mut state) },
        ERROR,
        "no instance, no state"
    );
    assert_eq!(
        unsafe { (api().fmi2DoStep)(null_mut(), 0.0, 1.0, 0) },
        ERROR
    );
}

#[test]
fn a_wrong_guid_an_empty_name_and_model_exchange_are_refused() {
    let recorder = Recorder::new();
    assert!(
        instantiate_with(
            "vehicle",
            CO_SIMULATION,
            "{00000000-0000-0000-0000-000000000000}",
            &recorder
        )
        .is_null()
    );
    assert!(
        recorder.last_error().contains("cargo xtask fmu"),
        "{}",
        recorder.last_error()
    );
    assert!(instantiate_with("vehicle", MODEL_EXCHANGE, GUID, &recorder).is_null());
    assert!(recorder.last_error().contains("only Co-Simulation"));
    assert!(instantiate_with("", CO_SIMULATION, GUID, &recorder).is_null());
    assert!(recorder.last_error().contains("instanceName"));
    let callbacks = recorder.callbacks();
    let name = CString::new("vehicle").unwrap();
    assert!(
        unsafe {
            (api().fmi2Instantiate)(
                name.as_ptr(),
                CO_SIMULATION,
                null(),
                null(),
                &callbacks,
                0,
                0,
            )
        }
        .is_null()
    );
}

#[test]
fn out_of_range_and_non_finite_parameters_are_refused_with_their_bounds() {
    let fmu = Fmu::new();
    assert_eq!(fmu.set_real(&[(vr::K_SS, 200_000.0)]), ERROR);
    assert!(
        fmu.recorder
            .last_error()
            .contains("k_ss = 200000 is outside its bounds [50000, 150000]"),
        "{}",
        fmu.recorder.last_error()
    );
    assert_eq!(fmu.reset(), OK);
    assert_eq!(fmu.set_real(&[(vr::R, f64::NAN)]), ERROR);
    assert!(
        fmu.recorder
            .last_error()
            .contains("r = NaN is not a finite number")
    );
    assert_eq!(fmu.reset(), OK);
    assert_eq!(fmu.set_integer(&[(vr::ROAD_TYPE, 7)]), ERROR);
    assert!(fmu.recorder.last_error().contains("road_type = 7"));
}

#[test]
fn a_parameter_set_the_model_refuses_fails_initialization_with_its_message() {
    let fmu = Fmu::new();
    assert_eq!(fmu.setup(0.0), OK);
    // Each value is within its declared bounds; together they are beyond any vehicle
    // (a 1 g wheel on a 10^9 N/m tyre), which only the model can tell.
    assert_eq!(
        fmu.set_real(&BEYOND_ANY_VEHICLE),
        OK,
        "each value is within its declared bounds"
    );
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.exit(), ERROR);
    let message = fmu.recorder.last_error();
    assert!(
        message.contains("fmi2ExitInitializationMode") && message.contains("fastest rate"),
        "{message}"
    );
    assert_eq!(
        fmu.step(0.0, 0.1),
        ERROR,
        "the instance is in the error state"
    );
}

/// Instantiates, sets `road_type` and the parameter `value_reference` to `value`,
/// initialises at 0 and steps 0.1 s; the status of the first call that failed, with the
/// last error logged.
fn run_with(road_type: i32, value_reference: u32, value: f64) -> Result<Vec<f64>, String> {
    let fmu = Fmu::new();
    let fail = |what: &str| Err(format!("{what}: {}", fmu.recorder.last_error()));
    if fmu.setup(0.0) != OK || fmu.set_integer(&[(vr::ROAD_TYPE, road_type)]) != OK {
        return fail("set-up");
    }
    if fmu.set_real(&[(value_reference, value)]) != OK {
        return fail("fmi2SetReal");
    }
    if fmu.enter() != OK || fmu.exit() != OK {
        return fail("initialization");
    }
    if fmu.step(0.0, 0.1) != OK {
        return fail("fmi2DoStep");
    }
    fmu.get_real(&real_outputs())
        .map_err(|status| format!("fmi2GetReal: {status}"))
}

#[test]
fn every_declared_bound_is_accepted_and_a_value_just_outside_is_refused() {
    use vehicle5dof::model_description::{Causality, VARIABLES, VariableType};
    let mut bounds_checked = 0;
    for variable in VARIABLES
        .iter()
        .filter(|v| v.variable_type == VariableType::Real && v.causality == Causality::Parameter)
    {
        let name = variable.name;
        for (bound, outside) in [
            (variable.min, variable.min.map(f64::next_down)),
            (variable.max, variable.max.map(f64::next_up)),
        ] {
            let (Some(bound), Some(outside)) = (bound, outside) else {
                continue;
            };
            // FMI 2.0 bounds are inclusive: the bound itself initialises and steps, on
            // every road, with finite outputs.
            for road_type in [0, 1, 2] {
                let outputs = run_with(road_type, variable.value_reference, bound)
                    .unwrap_or_else(|e| panic!("{name} = {bound} (road {road_type}): {e}"));
                assert!(
                    outputs.iter().all(|v| v.is_finite()),
                    "{name} = {bound} (road {road_type}): {outputs:?}"
                );
            }
            let refused = run_with(0, variable.value_reference, outside)
                .expect_err(&format!("{name} = {outside} is outside its bounds"));
            assert!(
                refused.starts_with("fmi2SetReal")
                    && refused.contains(&format!("{name} = {outside} is outside its bounds")),
                "{refused}"
            );
            bounds_checked += 1;
        }
    }
    // 7 design variables with both bounds, h_internal with both, and 19 more minimums.
    assert_eq!(
        bounds_checked,
        7 * 2 + 2 + 18,
        "every declared bound was walked"
    );
    // The enumeration's bounds are its smallest and largest items.
    let road_type = VARIABLES.iter().find(|v| v.name == "road_type").unwrap();
    assert_eq!((road_type.min, road_type.max), (Some(0.0), Some(2.0)));
    for outside in [-1, 3] {
        let fmu = Fmu::new();
        assert_eq!(fmu.set_integer(&[(vr::ROAD_TYPE, outside)]), ERROR);
    }
}

#[test]
fn an_external_input_at_the_start_time_counts_in_the_tyre_loads_through_the_abi() {
    let input = [(vr::Z_P1_IN, 0.01), (vr::Z_P2_IN, -0.05)];
    let measures = [
        vr::DTL_PEAK_1,
        vr::DTL_RMS_1,
        vr::LIFT_OFF_1,
        vr::LIFT_OFF_2,
    ];
    // The model with the same input from the start time: the reference bits.
    let parameters = Parameters {
        road_type: vehicle5dof::model::RoadType::External,
        ..Parameters::default()
    };
    let mut simulator = Simulator::new();
    simulator.initialize(&parameters, 0.0).unwrap();
    let external = ExternalRoad {
        z_p1: 0.01,
        z_p2: -0.05,
        dz_p1: 0.0,
        dz_p2: 0.0,
    };
    simulator.do_step(1e-3, &external).unwrap();
    let o = simulator.outputs();
    let reference = [o.dtl_peak_1, o.dtl_rms_1, o.lift_off_1, o.lift_off_2];
    assert_eq!(
        (o.lift_off_1, o.lift_off_2),
        (0.0, 1.0),
        "the rear tyre is off the road at the start time and after it"
    );
    // The input set before initialization, and set after it at the start time.
    for before_initialization in [true, false] {
        let fmu = Fmu::new();
        assert_eq!(fmu.setup(0.0), OK);
        assert_eq!(fmu.set_integer(&[(vr::ROAD_TYPE, 2)]), OK);
        if before_initialization {
            assert_eq!(fmu.set_real(&input), OK);
        }
        assert_eq!(fmu.enter(), OK);
        assert_eq!(fmu.exit(), OK);
        if !before_initialization {
            assert_eq!(fmu.set_real(&input), OK);
        }
        assert_eq!(fmu.step(0.0, 1e-3), OK, "{}", fmu.recorder.last_error());
        let read = fmu.get_real(&measures).unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(&read),
            bits(&reference),
            "before init: {before_initialization}"
        );
    }
}

#[test]
fn bad_steps_and_unknown_references_are_errors() {
    let fmu = Fmu::new();
    for (t, h, expected) in [
        (0.0, 0.0, "must be positive"),
        (0.0, -1.0, "must be positive"),
        (0.0, f64::NAN, "must be positive"),
        (0.5, 0.1, "is not the FMU time"),
    ] {
        fmu.initialize(&DESIGN);
        assert_eq!(fmu.step(t, h), ERROR, "t = {t}, h = {h}");
        assert!(
            fmu.recorder.last_error().contains(expected),
            "{}",
            fmu.recorder.last_error()
        );
        assert_eq!(fmu.reset(), OK);
    }
    fmu.initialize(&DESIGN);
    assert_eq!(fmu.step(0.0, 0.1), OK);
    assert_eq!(
        fmu.step(0.1 + 1e-12, 0.1),
        OK,
        "a rounding difference in the master's time is tolerated"
    );
    assert_eq!(fmu.get_real(&[vr::PEAK_D_1, 4242]), Err(ERROR));
    assert!(fmu.recorder.last_error().contains("value reference 4242"));
    assert_eq!(fmu.reset(), OK);
    fmu.initialize(&DESIGN);
    let mut flag = 0;
    assert_eq!(
        unsafe { (api().fmi2GetBoolean)(fmu.c, [vr::K_SS].as_ptr(), 1, &mut flag) },
        ERROR
    );
    assert!(fmu.recorder.last_error().contains("no Boolean variable"));
    assert_eq!(
        unsafe { (api().fmi2GetBoolean)(fmu.c, null(), 0, null_mut()) },
        OK,
        "reading is allowed in the error state"
    );
    assert_eq!(
        unsafe { (api().fmi2GetReal)(fmu.c, [vr::K_SS].as_ptr(), 1, null_mut()) },
        ERROR
    );
    assert!(
        fmu.recorder
            .last_error()
            .contains("value[] must not be NULL")
    );
}

#[test]
fn null_callbacks_environment_and_logger_are_tolerated() {
    let name = CString::new("quiet").unwrap();
    let guid = CString::new(GUID).unwrap();
    let no_logger = CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: null_mut(),
    };
    for callbacks in [&no_logger as *const CallbackFunctions, null()] {
        let c = unsafe {
            (api().fmi2Instantiate)(
                name.as_ptr(),
                CO_SIMULATION,
                guid.as_ptr(),
                null(),
                callbacks,
                0,
                1,
            )
        };
        assert!(!c.is_null());
        unsafe {
            assert_eq!(
                (api().fmi2DoStep)(c, 0.0, 1.0, 0),
                ERROR,
                "errors are still returned without a logger"
            );
            assert_eq!((api().fmi2Reset)(c), OK);
            assert_eq!((api().fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!((api().fmi2EnterInitializationMode)(c), OK);
            assert_eq!((api().fmi2ExitInitializationMode)(c), OK);
            assert_eq!((api().fmi2DoStep)(c, 0.0, 0.5, 0), OK);
            (api().fmi2FreeInstance)(c);
        }
    }
    let recorder = Recorder::new();
    let mut callbacks = recorder.callbacks();
    callbacks.component_environment = null_mut();
    let c = unsafe {
        (api().fmi2Instantiate)(
            name.as_ptr(),
            CO_SIMULATION,
            guid.as_ptr(),
            null(),
            &callbacks,
            0,
            1,
        )
    };
    assert!(!c.is_null());
    unsafe {
        assert_eq!(
            (api().fmi2DoStep)(c, 0.0, 1.0, 0),
            ERROR,
            "the logger gets a NULL environment and copes"
        );
        (api().fmi2FreeInstance)(c);
    }
}

#[test]
fn a_percent_sign_in_a_message_arrives_intact() {
    let fmu = Fmu::new();
    let category = CString::new("log%s%n%d").unwrap();
    let categories = [category.as_ptr()];
    assert_eq!(
        unsafe { (api().fmi2SetDebugLogging)(fmu.c, 1, 1, categories.as_ptr()) },
        ERROR
    );
    let line = fmu.recorder.messages().pop().unwrap();
    assert!(line.message.contains("\"log%s%n%d\""), "{}", line.message);
    assert_eq!(
        (line.instance.as_str(), line.category.as_str()),
        ("vehicle", "logStatusError")
    );
}

#[test]
fn debug_logging_switches_categories() {
    let fmu = Fmu::new();
    fmu.initialize(&DESIGN);
    assert!(
        fmu.recorder.messages().is_empty(),
        "logging is off: {:?}",
        fmu.recorder.messages()
    );
    let calls = CString::new("logCalls").unwrap();
    assert_eq!(
        unsafe { (api().fmi2SetDebugLogging)(fmu.c, 1, 1, [calls.as_ptr()].as_ptr()) },
        OK
    );
    assert_eq!(fmu.step(0.0, 0.1), OK);
    let lines = fmu.recorder.messages();
    assert_eq!(
        lines
            .last()
            .map(|l| (l.category.as_str(), l.message.as_str())),
        Some(("logCalls", "fmi2DoStep"))
    );
    assert_eq!(
        unsafe { (api().fmi2SetDebugLogging)(fmu.c, 0, 0, null()) },
        OK
    );
    assert_eq!(fmu.step(0.1, 0.1), OK);
    assert_eq!(
        fmu.recorder.messages().len(),
        lines.len() + 1,
        "only the SetDebugLogging call itself was logged"
    );
}

#[test]
fn fmu_state_round_trips_in_memory_and_serialized_and_refuses_corrupt_buffers() {
    let fmu = Fmu::new();
    fmu.initialize(&DESIGN);
    assert_eq!(fmu.step(0.0, 1.0), OK);
    let mut state = null_mut();
    assert_eq!(unsafe { (api().fmi2GetFMUstate)(fmu.c, &mut state) }, OK);
    assert_eq!(fmu.step(1.0, 1.0), OK);
    let expected = fmu.get_real(&OBJECTIVES).unwrap();

    assert_eq!(unsafe { (api().fmi2SetFMUstate)(fmu.c, state) }, OK);
    assert_eq!(
        fmu.step(1.0, 1.0),
        OK,
        "time is restored to 1 s: {}",
        fmu.recorder.last_error()
    );
    assert_eq!(fmu.get_real(&OBJECTIVES).unwrap(), expected);

    let mut size = 0;
    assert_eq!(
        unsafe { (api().fmi2SerializedFMUstateSize)(fmu.c, state, &mut size) },
        OK
    );
    let mut buffer = vec![0 as c_char; size];
    assert_eq!(
        unsafe { (api().fmi2SerializeFMUstate)(fmu.c, state, buffer.as_mut_ptr(), size) },
        OK
    );
    assert_eq!(unsafe { (api().fmi2FreeFMUstate)(fmu.c, &mut state) }, OK);
    assert!(state.is_null());

    let other = Fmu::new();
    let mut restored = null_mut();
    assert_eq!(
        unsafe { (api().fmi2DeSerializeFMUstate)(other.c, buffer.as_ptr(), size, &mut restored) },
        OK
    );
    assert_eq!(unsafe { (api().fmi2SetFMUstate)(other.c, restored) }, OK);
    assert_eq!(other.step(1.0, 1.0), OK);
    assert_eq!(
        other.get_real(&OBJECTIVES).unwrap(),
        expected,
        "another instance resumes bit for bit"
    );
    assert_eq!(
        unsafe { (api().fmi2FreeFMUstate)(other.c, &mut restored) },
        OK
    );

    let mut corrupt = null_mut();
    let mut flipped = buffer.clone();
    flipped[0] ^= 1;
    for bytes in [&buffer[..size - 1], &buffer[..10], &flipped[..]] {
        assert_eq!(
            unsafe {
                (api().fmi2DeSerializeFMUstate)(other.c, bytes.as_ptr(), bytes.len(), &mut corrupt)
            },
            ERROR
        );
        assert!(
            other
                .recorder
                .last_error()
                .contains("FMU state buffer is invalid")
        );
        assert!(corrupt.is_null());
        assert_eq!(other.reset(), OK);
    }
    assert_eq!(
        unsafe { (api().fmi2SerializeFMUstate)(fmu.c, null_mut(), buffer.as_mut_ptr(), size) },
        ERROR
    );
}

#[test]
fn an_fmu_state_taken_before_initialization_restores_the_instantiated_state() {
    let fmu = Fmu::new();
    let mut state = null_mut();
    assert_eq!(
        unsafe { (api().fmi2GetFMUstate)(fmu.c, &mut state) },
        OK,
        "{}",
        fmu.recorder.last_error()
    );
    let first = fmu.evaluate(&DESIGN);
    assert_eq!(
        unsafe { (api().fmi2SetFMUstate)(fmu.c, state) },
        OK,
        "{}",
        fmu.recorder.last_error()
    );
    assert_eq!(
        fmu.step(5.0, 0.1),
        ERROR,
        "back in instantiated, stepping is illegal"
    );
    assert_eq!(unsafe { (api().fmi2SetFMUstate)(fmu.c, state) }, OK);
    assert_eq!(fmu.evaluate(&DESIGN), first);
    assert_eq!(unsafe { (api().fmi2FreeFMUstate)(fmu.c, &mut state) }, OK);
}

#[test]
fn two_instances_on_two_threads_give_the_serial_results() {
    let other_design: Vec<(u32, f64)> = DESIGN
        .iter()
        .map(|&(r, v)| if r == vr::R { (r, 0.1) } else { (r, v) })
        .collect();
    let serial = [
        Fmu::new().evaluate(&DESIGN),
        Fmu::new().evaluate(&other_design),
    ];
    let designs = [DESIGN.to_vec(), other_design];
    let parallel: Vec<Vec<f64>> = std::thread::scope(|scope| {
        let handles: Vec<_> = designs
            .iter()
            .map(|design| {
                scope.spawn(move || {
                    // Repeated evaluations on one instance keep both threads busy at once.
                    let fmu = Fmu::new();
                    let runs: Vec<Vec<f64>> = (0..3)
                        .map(|_| {
                            let objectives = fmu.evaluate(design);
                            assert_eq!(fmu.reset(), OK);
                            objectives
                        })
                        .collect();
                    assert!(runs.windows(2).all(|pair| pair[0] == pair[1]));
                    runs[0].clone()
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(parallel, serial);
    assert_ne!(serial[0], serial[1]);
}

#[test]
fn fault_injection_fails_the_step_that_passes_fault_time() {
    let fmu = Fmu::new();
    assert_eq!(fmu.set_real(&[(vr::FAULT_TIME, 0.25)]), OK);
    fmu.initialize(&DESIGN);
    assert_eq!(fmu.step(0.0, 0.2), OK);
    assert_eq!(fmu.step(0.2, 0.1), ERROR);
    assert!(fmu.recorder.last_error().contains("injected fault"));
}

#[test]
fn status_queries_answer_honestly() {
    let fmu = Fmu::new();
    fmu.initialize(&DESIGN);
    assert_eq!(fmu.step(0.0, 0.3), OK);
    let mut time = 0.0;
    assert_eq!(
        unsafe { (api().fmi2GetRealStatus)(fmu.c, 2, &mut time) },
        OK
    );
    assert_eq!(time, 0.3);
    let mut terminated = -1;
    assert_eq!(
        unsafe { (api().fmi2GetBooleanStatus)(fmu.c, 3, &mut terminated) },
        OK
    );
    assert_eq!(terminated, 0);
    let mut status = -1;
    assert_eq!(
        unsafe { (api().fmi2GetStatus)(fmu.c, 0, &mut status) },
        DISCARD
    );
    assert_eq!(
        fmu.step(0.3, 0.1),
        OK,
        "a discard does not leave stepComplete"
    );
    assert_eq!(unsafe { (api().fmi2SetTime)(fmu.c, 1.0) }, ERROR);
    assert!(
        fmu.recorder.last_error().contains("fmi2SetTime")
            && fmu.recorder.last_error().contains("only Co-Simulation")
    );
}

#[test]
fn external_road_inputs_follow_their_derivatives_within_a_step() {
    let fmu = Fmu::new();
    assert_eq!(fmu.set_integer(&[(vr::ROAD_TYPE, 2)]), OK);
    fmu.initialize(&DESIGN);
    assert_eq!(fmu.set_real(&[(vr::Z_P1_IN, 0.01), (vr::Z_P2_IN, 0.0)]), OK);
    let (refs, orders, slopes) = ([vr::Z_P1_IN, vr::Z_P2_IN], [1, 1], [0.1, -0.05]);
    assert_eq!(
        unsafe {
            (api().fmi2SetRealInputDerivatives)(
                fmu.c,
                refs.as_ptr(),
                2,
                orders.as_ptr(),
                slopes.as_ptr(),
            )
        },
        OK
    );
    assert_eq!(fmu.step(0.0, 0.2), OK);
    let heights = fmu.get_real(&[vr::Z_P1, vr::Z_P2]).unwrap();
    assert!(
        (heights[0] - 0.03).abs() < 1e-12 && (heights[1] + 0.01).abs() < 1e-12,
        "{heights:?}"
    );
    let second_order = [2, 2];
    assert_eq!(
        unsafe {
            (api().fmi2SetRealInputDerivatives)(
                fmu.c,
                refs.as_ptr(),
                2,
                second_order.as_ptr(),
                slopes.as_ptr(),
            )
        },
        ERROR
    );
}

/// Steps of `h` from `t` until `stop`, accumulating the time as a master does.
fn step_until(fmu: &Fmu, mut t: f64, h: f64, stop: f64) -> f64 {
    while t < stop - h / 2.0 {
        assert_eq!(fmu.step(t, h), OK, "{}", fmu.recorder.last_error());
        t += h;
    }
    t
}

#[test]
fn a_step_past_the_defined_stop_time_fails_and_steps_ending_on_it_do_not() {
    let fmu = Fmu::new();
    assert_eq!(fmu.setup_until(0.0, 1.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.exit(), OK);
    // Ten steps of 0.1 s end within rounding of 1 s, not on it.
    let t = step_until(&fmu, 0.0, 0.1, 1.0);
    assert_ne!(t, 1.0);
    assert_eq!(fmu.step(t, 0.5), ERROR);
    let message = fmu.recorder.last_error();
    assert!(
        message.contains("fmi2DoStep") && message.contains("passes stopTime = 1 s"),
        "{message}"
    );

    // fmi2Reset forgets the stop time: without one, any step is fine.
    assert_eq!(fmu.reset(), OK);
    assert_eq!(fmu.setup(0.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.exit(), OK);
    assert_eq!(fmu.step(0.0, 1.5), OK, "{}", fmu.recorder.last_error());
}

#[test]
fn a_stop_time_not_finite_or_before_the_start_time_is_refused() {
    for stop in [1.0, f64::NAN, f64::INFINITY] {
        let fmu = Fmu::new();
        assert_eq!(fmu.setup_until(2.0, stop), ERROR, "stop {stop}");
        let message = fmu.recorder.last_error();
        assert!(
            message.contains(&format!("stopTime = {stop} s")) && message.contains("startTime = 2"),
            "{message}"
        );
    }
    let fmu = Fmu::new();
    assert_eq!(
        fmu.setup_until(2.0, 2.0),
        OK,
        "a stop time at the start time"
    );
    assert_eq!(
        unsafe { (api().fmi2SetupExperiment)(fmu.c, 0, 0.0, 2.0, 0, f64::NAN) },
        OK,
        "an undefined stop time is not looked at"
    );
}

#[test]
fn a_defined_tolerance_that_is_negative_or_not_finite_is_refused_and_logged() {
    for tolerance in [-1e-6, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let fmu = Fmu::new();
        let status = unsafe { (api().fmi2SetupExperiment)(fmu.c, 1, tolerance, 0.0, 0, 0.0) };
        assert_eq!(status, ERROR, "tolerance {tolerance}");
        let message = fmu.recorder.last_error();
        assert!(
            message.contains("fmi2SetupExperiment")
                && message.contains(&format!("tolerance = {tolerance} "))
                && message.contains("finite number >= 0"),
            "{message}"
        );
        assert_eq!(fmu.enter(), ERROR, "the instance is in the error state");
        assert_eq!(fmu.reset(), OK);
        assert_eq!(fmu.setup(0.0), OK, "usable again after fmi2Reset");
    }
}

#[test]
fn a_tolerance_not_defined_is_ignored_and_a_valid_one_changes_no_result() {
    let reference = Fmu::new().evaluate(&DESIGN);
    for (defined, tolerance) in [
        (0, -1.0),
        (0, f64::NAN),
        (0, f64::NEG_INFINITY),
        (1, 0.0),
        (1, 1e-12),
        (1, 0.5),
        (1, 1e300),
    ] {
        let fmu = Fmu::new();
        let status = unsafe { (api().fmi2SetupExperiment)(fmu.c, defined, tolerance, 0.0, 0, 0.0) };
        assert_eq!(
            status,
            OK,
            "defined {defined}, tolerance {tolerance}: {}",
            fmu.recorder.last_error()
        );
        assert_eq!(fmu.set_real(&DESIGN), OK);
        assert_eq!(fmu.enter(), OK);
        assert_eq!(fmu.exit(), OK);
        assert_eq!(fmu.step(0.0, 5.0), OK);
        let objectives = fmu.get_real(&OBJECTIVES).unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&objectives), bits(&reference), "tolerance {tolerance}");
    }
}

#[test]
fn an_fmu_state_carries_the_stop_time() {
    let fmu = Fmu::new();
    assert_eq!(fmu.setup_until(0.0, 1.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.exit(), OK);
    let mut state = null_mut();
    assert_eq!(unsafe { (api().fmi2GetFMUstate)(fmu.c, &mut state) }, OK);
    let mut size = 0;
    assert_eq!(
        unsafe { (api().fmi2SerializedFMUstateSize)(fmu.c, state, &mut size) },
        OK
    );
    let mut buffer = vec![0 as c_char; size];
    assert_eq!(
        unsafe { (api().fmi2SerializeFMUstate)(fmu.c, state, buffer.as_mut_ptr(), size) },
        OK
    );
    assert_eq!(unsafe { (api().fmi2FreeFMUstate)(fmu.c, &mut state) }, OK);

    // A fresh instance, set up without a stop time, takes the state's.
    let other = Fmu::new();
    assert_eq!(other.setup(0.0), OK);
    let mut restored = null_mut();
    assert_eq!(
        unsafe { (api().fmi2DeSerializeFMUstate)(other.c, buffer.as_ptr(), size, &mut restored) },
        OK
    );
    assert_eq!(unsafe { (api().fmi2SetFMUstate)(other.c, restored) }, OK);
    assert_eq!(
        unsafe { (api().fmi2FreeFMUstate)(other.c, &mut restored) },
        OK
    );
    assert_eq!(other.step(0.0, 1.0), OK);
    assert_eq!(other.step(1.0, 0.1), ERROR);
    assert!(other.recorder.last_error().contains("stopTime"));
}

/// The outputs that are the state at the current time (not aggregates, not `x`).
const CURRENT_STATE: [u32; 13] = [
    vr::ACC_SEAT,
    vr::Z_C,
    vr::Z_S,
    vr::THETA,
    vr::Z_1,
    vr::Z_2,
    vr::V_C,
    vr::V_S,
    vr::OMEGA,
    vr::V_1,
    vr::V_2,
    vr::D_1,
    vr::D_2,
];

#[test]
fn a_master_stepping_exact_communication_points_stays_on_the_grid_in_a_long_run() {
    // 2e5 steps of 1 ms at t = k h: summed by the FMU, the time would drift more than
    // 1e-7 internal steps off the grid (after about 1e5 steps), and the last point would
    // be a fractional one whose state differs from the grid state.
    let constant_speed = [(vr::V_0, 10.0), (vr::A, 0.0)];
    let (h, steps) = (1e-3, 200_000);
    let stepped = Fmu::new();
    stepped.initialize(&constant_speed);
    for k in 0..steps {
        let t = k as f64 * h;
        assert_eq!(stepped.step(t, h), OK, "{}", stepped.recorder.last_error());
    }
    let at_once = Fmu::new();
    at_once.initialize(&constant_speed);
    assert_eq!(at_once.step(0.0, steps as f64 * h), OK);
    let bits = |fmu: &Fmu| -> Vec<u64> {
        let values = fmu.get_real(&CURRENT_STATE).unwrap();
        values.into_iter().map(f64::to_bits).collect()
    };
    assert_eq!(bits(&stepped), bits(&at_once));
    assert!(stepped.get_real(&[vr::Z_C]).unwrap()[0] != 0.0);
}

#[test]
fn parameters_and_inputs_read_in_initialization_mode_without_initializing_the_model() {
    let fmu = Fmu::new();
    assert_eq!(fmu.setup(0.0), OK);
    assert_eq!(
        fmu.set_real(&[BEYOND_ANY_VEHICLE[0], (vr::Z_P1_IN, 0.02)]),
        OK
    );
    assert_eq!(fmu.set_real(&BEYOND_ANY_VEHICLE[1..]), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(
        fmu.get_real(&[vr::M_1, vr::Z_P1_IN, vr::K_P1]),
        Ok(vec![1e-3, 0.02, 1e9])
    );
    // An output needs the model, which refuses a 1 g wheel on a 10^9 N/m tyre.
    assert_eq!(fmu.get_real(&[vr::X]), Err(ERROR));
    assert!(fmu.recorder.last_error().contains("fastest rate"));
}

/// Values each within its declared bounds that the model refuses together when it
/// initialises: a 1 g wheel on a 10^9 N/m tyre.
const BEYOND_ANY_VEHICLE: [(u32, f64); 2] = [(vr::M_1, 1e-3), (vr::K_P1, 1e9)];

/// Set up at 0 with [`BEYOND_ANY_VEHICLE`], which the model refuses when it initialises.
fn fail_initialization(fmu: &Fmu) {
    assert_eq!(fmu.setup(0.0), OK);
    assert_eq!(fmu.set_real(&BEYOND_ANY_VEHICLE), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.exit(), ERROR);
}

#[test]
fn after_reset_a_failed_initialization_reads_a_fresh_instances_outputs() {
    let fmu = Fmu::new();
    fmu.initialize(&DESIGN);
    assert_eq!(fmu.step(0.0, 3.0), OK);
    assert_eq!(unsafe { (api().fmi2Terminate)(fmu.c) }, OK);
    assert_eq!(fmu.reset(), OK);
    fail_initialization(&fmu);
    let fresh = Fmu::new();
    fail_initialization(&fresh);
    let expected = output_bits(&fresh).unwrap();
    assert_eq!(
        output_bits(&fmu).unwrap(),
        expected,
        "no output of the old run"
    );
    assert_eq!(
        fmu.get_real(&[vr::X, vr::PEAK_ACC_SEAT]),
        Ok(vec![0.0, 0.0])
    );
}

#[test]
fn external_road_heights_read_the_inputs_set_at_the_current_grid_point() {
    let inputs = [(vr::Z_P1_IN, 0.05), (vr::Z_P2_IN, 0.02)];
    let heights = |fmu: &Fmu| fmu.get_real(&[vr::Z_P1, vr::Z_P2]).unwrap();
    let fmu = Fmu::new();
    assert_eq!(fmu.set_integer(&[(vr::ROAD_TYPE, 2)]), OK);
    assert_eq!(fmu.setup(0.0), OK);
    assert_eq!(fmu.set_real(&inputs), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(heights(&fmu), [0.05, 0.02], "in initialization mode");
    assert_eq!(fmu.exit(), OK);
    assert_eq!(heights(&fmu), [0.05, 0.02], "after initialization");
    assert_eq!(fmu.step(0.0, 1e-3), OK);
    assert_eq!(heights(&fmu), [0.05, 0.02], "held over the step");

    // The trajectory is the model's with the inputs from t = 0, as before.
    let mut simulator = Simulator::new();
    let road = Parameters {
        road_type: vehicle5dof::model::RoadType::External,
        ..Parameters::default()
    };
    simulator.initialize(&road, 0.0).unwrap();
    let external = ExternalRoad {
        z_p1: 0.05,
        z_p2: 0.02,
        ..ExternalRoad::default()
    };
    simulator.do_step(1e-3, &external).unwrap();
    let o = simulator.outputs();
    assert_eq!(
        fmu.get_real(&[vr::ACC_SEAT, vr::D_1, vr::Z_1]).unwrap(),
        [o.acc_seat, o.d_1, o.z_1]
    );

    // On a grid point a new value replaces the input there; off the grid it takes effect
    // at the next grid point, and the heights stay those the outputs were computed with.
    assert_eq!(fmu.set_real(&[(vr::Z_P1_IN, 0.01)]), OK);
    assert_eq!(
        heights(&fmu),
        [0.01, 0.02],
        "set in stepComplete on the grid"
    );
    assert_eq!(fmu.step(1e-3, 0.5e-3), OK);
    assert_eq!(fmu.set_real(&[(vr::Z_P1_IN, 0.03)]), OK);
    assert_eq!(heights(&fmu), [0.01, 0.02], "set off the grid");
}

#[test]
fn inputs_do_not_move_the_heights_of_a_built_in_road() {
    let fmu = Fmu::new();
    fmu.initialize(&DESIGN);
    assert_eq!(fmu.step(0.0, 1.0), OK);
    let before = fmu.get_real(&[vr::Z_P1, vr::Z_P2]).unwrap();
    assert_eq!(fmu.set_real(&[(vr::Z_P1_IN, 0.5), (vr::Z_P2_IN, 0.5)]), OK);
    assert_eq!(fmu.get_real(&[vr::Z_P1, vr::Z_P2]).unwrap(), before);
    assert!(before[0] != 0.0);
}

#[test]
fn the_kinematics_use_the_absolute_time_as_the_descriptions_say() {
    let description = |value_reference| {
        vehicle5dof::model_description::VARIABLES
            .iter()
            .find(|v| v.value_reference == value_reference)
            .unwrap()
            .description
    };
    assert!(description(vr::V_0).contains("absolute time t = 0"));
    assert!(description(vr::X).contains("absolute time t, x(t) = v_0 t + a t^2/2"));
    assert!(description(vr::SPEED).contains("absolute time t, v_0 + a t"));
    // A run from t = 10 s starts 180 m down the road at 36 m/s (v_0 = 0, a = 3.6).
    let fmu = Fmu::new();
    assert_eq!(fmu.setup(10.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.exit(), OK);
    assert_eq!(fmu.get_real(&[vr::X, vr::SPEED]), Ok(vec![180.0, 36.0]));
}
