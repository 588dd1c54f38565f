//! The 44 functions of the FMI 2.0 C API (25 common, 10 Model Exchange, 9 Co-Simulation),
//! exported unmangled. This is the border: raw pointers become slices and strings once,
//! here; no panic crosses it (each body runs under `catch_unwind`); every failure is
//! returned as a status and logged by [`Instance::call`]. The Model Exchange functions
//! exist because importers resolve every symbol; they answer fmi2Error.
#![allow(non_snake_case)]

use super::fmu_state::FmuState;
use super::instance::{FmiError, Instance};
use super::logging::{LOG_STATUS_ERROR, Logger, c_string, log_to};
use super::machine::{self, FmiFunction};
use super::types::*;
use crate::model_description::GUID;
use std::ffi::{CStr, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// Runs `body` on the instance behind `c` under the state machine and `catch_unwind`.
fn with_instance(
    c: fmi2Component,
    function: FmiFunction,
    body: impl FnOnce(&mut Instance) -> Result<(), FmiError>,
) -> fmi2Status {
    // SAFETY: a non-NULL fmi2Component is a pointer this library returned from
    // fmi2Instantiate and the master has not freed; the standard forbids concurrent calls
    // on one instance, so this is the only reference to it for the call's duration.
    let Some(instance) = (unsafe { c.cast::<Instance>().as_mut() }) else {
        return fmi2Status::fmi2Error;
    };
    match catch_unwind(AssertUnwindSafe(|| instance.call(function, body))) {
        Ok(status) => status,
        Err(panic) => {
            let text = panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("unknown panic");
            instance.enter_fatal(function, text);
            fmi2Status::fmi2Fatal
        }
    }
}

/// The `length` elements at `pointer`; NULL is accepted only for an empty array.
///
/// # Safety
/// A non-NULL `pointer` must point to `length` initialised elements.
unsafe fn input_slice<'a, T>(
    pointer: *const T,
    length: usize,
    name: &'static str,
) -> Result<&'a [T], FmiError> {
    if length == 0 {
        return Ok(&[]);
    }
    if pointer.is_null() {
        return Err(FmiError::NullArgument(name));
    }
    // SAFETY: guaranteed by the caller (the FMI contract on the master's arrays).
    Ok(unsafe { std::slice::from_raw_parts(pointer, length) })
}

/// # Safety
/// A non-NULL `pointer` must point to `length` writable elements.
unsafe fn output_slice<'a, T>(
    pointer: *mut T,
    length: usize,
    name: &'static str,
) -> Result<&'a mut [T], FmiError> {
    if length == 0 {
        return Ok(&mut []);
    }
    if pointer.is_null() {
        return Err(FmiError::NullArgument(name));
    }
    // SAFETY: guaranteed by the caller (the FMI contract on the master's arrays).
    Ok(unsafe { std::slice::from_raw_parts_mut(pointer, length) })
}

/// # Safety
/// A non-NULL `pointer` must be writable.
unsafe fn output<'a, T>(pointer: *mut T, name: &'static str) -> Result<&'a mut T, FmiError> {
    // SAFETY: guaranteed by the caller.
    unsafe { pointer.as_mut() }.ok_or(FmiError::NullArgument(name))
}

/// # Safety
/// A non-NULL `state` must have been returned by this library and not freed.
unsafe fn fmu_state<'a>(state: fmi2FMUstate) -> Result<&'a FmuState, FmiError> {
    // SAFETY: guaranteed by the caller; FMU states are `Box<FmuState>` made below.
    unsafe { state.cast::<FmuState>().as_ref() }.ok_or(FmiError::NullArgument("FMUstate"))
}

/// Stores `state` in `*slot`: into the FMU state already there, or a new one.
///
/// # Safety
/// `*slot` must be NULL or an FMU state returned by this library and not freed.
unsafe fn store_fmu_state(slot: &mut fmi2FMUstate, state: FmuState) {
    match unsafe { slot.cast::<FmuState>().as_mut() } {
        Some(existing) => *existing = state,
        None => *slot = Box::into_raw(Box::new(state)).cast::<c_void>(),
    }
}

fn refuse_all(value_references: &[u32], variable_type: &'static str) -> Result<(), FmiError> {
    match value_references.first() {
        Some(&value_reference) => Err(FmiError::NoVariablesOfType {
            variable_type,
            value_reference,
        }),
        None => Ok(()),
    }
}

// ---- Inquiry, creation and destruction -------------------------------------------

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const fmi2Char {
    c"default".as_ptr()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const fmi2Char {
    c"2.0".as_ptr()
}

/// # Safety
/// String arguments must be NULL or NUL-terminated; `functions` NULL or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: fmi2String,
    fmu_type: i32,
    fmu_guid: fmi2String,
    _fmu_resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    catch_unwind(|| {
        // SAFETY: guaranteed by the caller.
        let callbacks = unsafe { functions.as_ref() };
        let logger = callbacks.and_then(|f| f.logger);
        let environment = callbacks.map_or(std::ptr::null_mut(), |f| f.component_environment);
        // SAFETY: guaranteed by the caller.
        let text = |s: fmi2String| unsafe { s.as_ref() }.map(|_| unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned());
        let name = text(instance_name).unwrap_or_default();
        let refuse = |message: String| {
            let message = format!("fmi2Instantiate: {message}");
            // SAFETY: the logger and environment are the master's pair (FMI contract).
            unsafe { log_to(logger, environment, &c_string(&name), fmi2Status::fmi2Error, LOG_STATUS_ERROR, &message) };
            std::ptr::null_mut()
        };
        if name.is_empty() {
            return refuse("instanceName must be a non-empty string".to_owned());
        }
        match text(fmu_guid) {
            Some(guid) if guid == GUID => {}
            given => {
                return refuse(format!(
                    "fmuGUID {given:?} is not this binary's GUID {GUID}: modelDescription.xml and the binary come from different builds; repackage with `cargo xtask fmu`"
                ));
            }
        }
        if fmu_type != FMI2_COSIMULATION {
            return refuse(format!(
                "fmuType = {fmu_type} requested; Vehicle5Dof supports only Co-Simulation (fmi2CoSimulation = {FMI2_COSIMULATION})"
            ));
        }
        // SAFETY: the master keeps its callbacks valid until fmi2FreeInstance (FMI contract).
        let logger = unsafe { Logger::new(logger, environment, &name, logging_on != FMI2_FALSE) };
        let instance = Instance::new(logger);
        Box::into_raw(Box::new(instance)).cast::<c_void>()
    })
    .unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// `c` must be NULL or an instance from fmi2Instantiate, not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if !c.is_null() {
        // SAFETY: guaranteed by the caller; the box was made by fmi2Instantiate.
        let instance = unsafe { Box::from_raw(c.cast::<Instance>()) };
        // A panic while dropping is swallowed: there is nothing left to report it to.
        let _ = catch_unwind(AssertUnwindSafe(move || drop(instance)));
    }
}

/// # Safety
/// `c` as for every function; `categories` points to `n_categories` strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n_categories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    with_instance(c, machine::SET_DEBUG_LOGGING, |instance| {
        let pointers = unsafe { input_slice(categories, n_categories, "categories[]") }?;
        let mut names = Vec::with_capacity(pointers.len());
        for &pointer in pointers {
            if pointer.is_null() {
                return Err(FmiError::NullArgument("categories[i]"));
            }
            // SAFETY: a non-NULL category is a NUL-terminated string (FMI contract).
            names.push(
                unsafe { CStr::from_ptr(pointer) }
                    .to_string_lossy()
                    .into_owned(),
            );
        }
        instance.set_debug_logging(logging_on != FMI2_FALSE, &names)
    })
}

// ---- Initialization, termination, reset --------------------------------------------

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    with_instance(c, machine::SETUP_EXPERIMENT, |instance| {
        let tolerance = (tolerance_defined != FMI2_FALSE).then_some(tolerance);
        let stop_time = (stop_time_defined != FMI2_FALSE).then_some(stop_time);
        instance.setup_experiment(tolerance, start_time, stop_time)
    })
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    with_instance(
        c,
        machine::ENTER_INITIALIZATION_MODE,
        Instance::enter_initialization_mode,
    )
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    with_instance(
        c,
        machine::EXIT_INITIALIZATION_MODE,
        Instance::exit_initialization_mode,
    )
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    with_instance(c, machine::TERMINATE, Instance::terminate)
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    with_instance(c, machine::RESET, Instance::reset)
}

// ---- Getting and setting variables ---------------------------------------------------

/// # Safety
/// `vr` and `value` point to `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    with_instance(c, machine::GET_REAL, |instance| {
        let references = unsafe { input_slice(vr, nvr, "vr[]") }?;
        let values = unsafe { output_slice(value, nvr, "value[]") }?;
        instance.get_real(references, values)
    })
}

/// # Safety
/// `vr` and `value` point to `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    with_instance(c, machine::GET_INTEGER, |instance| {
        let references = unsafe { input_slice(vr, nvr, "vr[]") }?;
        let values = unsafe { output_slice(value, nvr, "value[]") }?;
        instance.get_integer(references, values)
    })
}

/// # Safety
/// `vr` points to `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    with_instance(c, machine::GET_BOOLEAN, |instance| {
        let references = unsafe { input_slice(vr, nvr, "vr[]") }?;
        let values = unsafe { output_slice(value, nvr, "value[]") }?;
        instance.get_boolean(references, values)
    })
}

/// # Safety
/// `vr` points to `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *mut fmi2String,
) -> fmi2Status {
    with_instance(c, machine::GET_STRING, |_| {
        refuse_all(unsafe { input_slice(vr, nvr, "vr[]") }?, "String")
    })
}

/// # Safety
/// `vr` and `value` point to `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    with_instance(c, machine::SET_REAL, |instance| {
        let references = unsafe { input_slice(vr, nvr, "vr[]") }?;
        let values = unsafe { input_slice(value, nvr, "value[]") }?;
        instance.set_real(references, values)
    })
}

/// # Safety
/// `vr` and `value` point to `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    with_instance(c, machine::SET_INTEGER, |instance| {
        let references = unsafe { input_slice(vr, nvr, "vr[]") }?;
        let values = unsafe { input_slice(value, nvr, "value[]") }?;
        instance.set_integer(references, values)
    })
}

/// # Safety
/// `vr` points to `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    with_instance(c, machine::SET_BOOLEAN, |instance| {
        let references = unsafe { input_slice(vr, nvr, "vr[]") }?;
        let values = unsafe { input_slice(value, nvr, "value[]") }?;
        instance.set_boolean(references, values)
    })
}

/// # Safety
/// `vr` points to `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *const fmi2String,
) -> fmi2Status {
    with_instance(c, machine::SET_STRING, |_| {
        refuse_all(unsafe { input_slice(vr, nvr, "vr[]") }?, "String")
    })
}

// ---- FMU state -------------------------------------------------------------------------

/// # Safety
/// `state` is writable and `*state` NULL or an FMU state of this library.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    with_instance(c, machine::GET_FMU_STATE, |instance| {
        let slot = unsafe { output(state, "FMUstate") }?;
        unsafe { store_fmu_state(slot, instance.fmu_state()) };
        Ok(())
    })
}

/// # Safety
/// `state` NULL or an FMU state of this library.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    with_instance(c, machine::SET_FMU_STATE, |instance| {
        instance.set_fmu_state(unsafe { fmu_state(state) }?)
    })
}

/// # Safety
/// `state` is writable and `*state` NULL or an FMU state of this library.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    with_instance(c, machine::FREE_FMU_STATE, |_| {
        let slot = unsafe { output(state, "FMUstate") }?;
        if !slot.is_null() {
            // SAFETY: a non-NULL FMU state is a `Box<FmuState>` made by this library.
            drop(unsafe { Box::from_raw(slot.cast::<FmuState>()) });
            *slot = std::ptr::null_mut();
        }
        Ok(())
    })
}

/// # Safety
/// `state` an FMU state of this library; `size` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    with_instance(c, machine::SERIALIZED_FMU_STATE_SIZE, |_| {
        let length = unsafe { fmu_state(state) }?.to_bytes().len();
        *unsafe { output(size, "size") }? = length;
        Ok(())
    })
}

/// # Safety
/// `state` an FMU state of this library; `serialized_state` has `size` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    state: fmi2FMUstate,
    serialized_state: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    with_instance(c, machine::SERIALIZE_FMU_STATE, |_| {
        let bytes = unsafe { fmu_state(state) }?.to_bytes();
        if size < bytes.len() {
            return Err(FmiError::BufferSize {
                given: size,
                needed: bytes.len(),
            });
        }
        let buffer = unsafe {
            output_slice(
                serialized_state.cast::<u8>(),
                bytes.len(),
                "serializedState[]",
            )
        }?;
        buffer.copy_from_slice(&bytes);
        Ok(())
    })
}

/// # Safety
/// `serialized_state` has `size` readable bytes; `state` writable, `*state` NULL or an
/// FMU state of this library.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serialized_state: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    with_instance(c, machine::DESERIALIZE_FMU_STATE, |_| {
        let bytes =
            unsafe { input_slice(serialized_state.cast::<u8>(), size, "serializedState[]") }?;
        let parsed = FmuState::from_bytes(bytes).map_err(FmiError::CorruptState)?;
        let slot = unsafe { output(state, "FMUstate") }?;
        unsafe { store_fmu_state(slot, parsed) };
        Ok(())
    })
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _v_unknown_ref: *const fmi2ValueReference,
    _n_unknown: usize,
    _v_known_ref: *const fmi2ValueReference,
    _n_known: usize,
    _dv_known: *const fmi2Real,
    _dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    with_instance(c, machine::GET_DIRECTIONAL_DERIVATIVE, |_| {
        Err(FmiError::NotProvided(
            "directional derivatives are not provided (providesDirectionalDerivative is false)",
        ))
    })
}

// ---- Model Exchange: exported, refused -------------------------------------------------

macro_rules! model_exchange_only {
    ($($name:ident($($argument:ident: $type:ty),*) => $function:ident;)+) => {$(
        /// Model Exchange only: answers fmi2Error with a message.
        ///
        /// # Safety
        /// `c` must be NULL or a live instance.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: fmi2Component, $($argument: $type),*) -> fmi2Status {
            $(let _ = $argument;)*
            with_instance(c, machine::$function, |_| Err(FmiError::ModelExchangeOnly))
        }
    )+};
}

model_exchange_only! {
    fmi2EnterEventMode() => ENTER_EVENT_MODE;
    fmi2NewDiscreteStates(event_info: *mut c_void) => NEW_DISCRETE_STATES;
    fmi2EnterContinuousTimeMode() => ENTER_CONTINUOUS_TIME_MODE;
    fmi2CompletedIntegratorStep(no_set_fmu_state_prior: fmi2Boolean, enter_event_mode: *mut fmi2Boolean, terminate_simulation: *mut fmi2Boolean) => COMPLETED_INTEGRATOR_STEP;
    fmi2SetTime(time: fmi2Real) => SET_TIME;
    fmi2SetContinuousStates(x: *const fmi2Real, nx: usize) => SET_CONTINUOUS_STATES;
    fmi2GetDerivatives(derivatives: *mut fmi2Real, nx: usize) => GET_DERIVATIVES;
    fmi2GetEventIndicators(event_indicators: *mut fmi2Real, ni: usize) => GET_EVENT_INDICATORS;
    fmi2GetContinuousStates(x: *mut fmi2Real, nx: usize) => GET_CONTINUOUS_STATES;
    fmi2GetNominalsOfContinuousStates(x_nominal: *mut fmi2Real, nx: usize) => GET_NOMINALS_OF_CONTINUOUS_STATES;
}

// ---- Co-Simulation -----------------------------------------------------------------------

/// # Safety
/// `vr`, `order` and `value` point to `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    with_instance(c, machine::SET_REAL_INPUT_DERIVATIVES, |instance| {
        let references = unsafe { input_slice(vr, nvr, "vr[]") }?;
        let orders = unsafe { input_slice(order, nvr, "order[]") }?;
        let values = unsafe { input_slice(value, nvr, "value[]") }?;
        instance.set_real_input_derivatives(references, orders, values)
    })
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    with_instance(c, machine::GET_REAL_OUTPUT_DERIVATIVES, |_| {
        Err(FmiError::NotProvided(
            "output derivatives are not provided (maxOutputDerivativeOrder is 0)",
        ))
    })
}

/// `noSetFMUStatePriorToCurrentPoint` is ignored: keeping earlier states costs nothing.
///
/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    current_communication_point: fmi2Real,
    communication_step_size: fmi2Real,
    _no_set_fmu_state_prior_to_current_point: fmi2Boolean,
) -> fmi2Status {
    with_instance(c, machine::DO_STEP, |instance| {
        instance.do_step(current_communication_point, communication_step_size)
    })
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    with_instance(c, machine::CANCEL_STEP, |_| Ok(()))
}

const NO_PENDING_STEP: &str = "not available: steps are synchronous, none is ever pending";

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    kind: i32,
    _value: *mut fmi2Status,
) -> fmi2Status {
    with_instance(c, machine::GET_STATUS, |_| match kind {
        FMI2_DO_STEP_STATUS => Err(FmiError::StatusNotAvailable(NO_PENDING_STEP)),
        other => Err(FmiError::WrongStatusKind(other)),
    })
}

/// # Safety
/// `value` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    kind: i32,
    value: *mut fmi2Real,
) -> fmi2Status {
    with_instance(c, machine::GET_REAL_STATUS, |instance| match kind {
        FMI2_LAST_SUCCESSFUL_TIME => {
            *unsafe { output(value, "value") }? = instance.last_successful_time();
            Ok(())
        }
        other => Err(FmiError::WrongStatusKind(other)),
    })
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    _kind: i32,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    with_instance(c, machine::GET_INTEGER_STATUS, |_| {
        Err(FmiError::StatusNotAvailable(
            "not available: FMI 2.0 defines no Integer status",
        ))
    })
}

/// # Safety
/// `value` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    kind: i32,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    with_instance(c, machine::GET_BOOLEAN_STATUS, |_| match kind {
        // The slave never asks to terminate: no step ever returns fmi2Discard.
        FMI2_TERMINATED => {
            *unsafe { output(value, "value") }? = FMI2_FALSE;
            Ok(())
        }
        other => Err(FmiError::WrongStatusKind(other)),
    })
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    kind: i32,
    _value: *mut fmi2String,
) -> fmi2Status {
    with_instance(c, machine::GET_STRING_STATUS, |_| match kind {
        FMI2_PENDING_STATUS => Err(FmiError::StatusNotAvailable(NO_PENDING_STEP)),
        other => Err(FmiError::WrongStatusKind(other)),
    })
}
