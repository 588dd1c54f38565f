//! The C types of the FMI 2.0 headers (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`),
//! with the exact widths of the standard 64-bit platform.
#![allow(non_camel_case_types)]

use std::ffi::{c_char, c_void};

pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = u32;
pub type fmi2Real = f64;
pub type fmi2Integer = i32;
pub type fmi2Boolean = i32;
pub type fmi2Char = c_char;
pub type fmi2String = *const fmi2Char;
pub type fmi2Byte = c_char;

pub const FMI2_FALSE: fmi2Boolean = 0;

/// `fmi2Status`. Returned by value; never read from the master (it could be any int).
#[repr(i32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum fmi2Status {
    fmi2OK = 0,
    fmi2Warning = 1,
    fmi2Discard = 2,
    fmi2Error = 3,
    fmi2Fatal = 4,
    // fmi2Pending (5) is never returned: every step is synchronous.
}

/// `fmi2Type` value for Co-Simulation (`fmi2ModelExchange` is 0). Read as a plain int
/// because a master may pass anything.
pub const FMI2_COSIMULATION: i32 = 1;

/// `fmi2StatusKind` values, read as plain ints for the same reason.
pub const FMI2_DO_STEP_STATUS: i32 = 0;
pub const FMI2_PENDING_STATUS: i32 = 1;
pub const FMI2_LAST_SUCCESSFUL_TIME: i32 = 2;
pub const FMI2_TERMINATED: i32 = 3;

/// `fmi2CallbackLogger`: printf-style, hence C-variadic. Rust may call it, and does so
/// only as `logger(env, name, status, category, "%s", message)`.
pub type fmi2CallbackLogger = unsafe extern "C" fn(
    component_environment: fmi2ComponentEnvironment,
    instance_name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
    ...
);

/// `fmi2CallbackFunctions`. Every pointer may be NULL; the memory functions are never used
/// (`canNotUseMemoryManagementFunctions="true"`) and neither is `stepFinished` (no
/// asynchronous steps).
#[repr(C)]
pub struct fmi2CallbackFunctions {
    pub logger: Option<fmi2CallbackLogger>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>,
    pub component_environment: fmi2ComponentEnvironment,
}
