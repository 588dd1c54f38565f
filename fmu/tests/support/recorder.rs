//! A master's logger for the ABI tests: the C-variadic shim `test_logger.c` formats each
//! message and hands it to [`Recorder`], which keeps the lines for the test to inspect.
#![allow(dead_code)] // each user reads a subset of the recorded lines

use crate::cabi::{C, CallbackFunctions, api};
use std::ffi::{CStr, CString, c_char, c_void};
use std::ptr::null;
use std::sync::Mutex;
use vehicle5dof::model_description::GUID;

pub const ERROR: i32 = 3;
const CO_SIMULATION: i32 = 1;

unsafe extern "C" {
    pub fn vehicle5dof_test_logger(
        environment: *mut c_void,
        instance_name: *const c_char,
        status: i32,
        category: *const c_char,
        format: *const c_char,
        ...
    );
}

/// The environment given to the C shim: its first member is the sink it calls.
#[repr(C)]
pub struct Recorder {
    sink: extern "C" fn(*mut c_void, *const c_char, i32, *const c_char, *const c_char),
    lines: Mutex<Vec<LogLine>>,
}

#[derive(Clone, Debug)]
pub struct LogLine {
    pub instance: String,
    pub status: i32,
    pub category: String,
    pub message: String,
}

extern "C" fn record(
    environment: *mut c_void,
    instance: *const c_char,
    status: i32,
    category: *const c_char,
    message: *const c_char,
) {
    let text = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    let recorder = unsafe { &*(environment as *const Recorder) };
    recorder.lines.lock().unwrap().push(LogLine {
        instance: text(instance),
        status,
        category: text(category),
        message: text(message),
    });
}

impl Recorder {
    pub fn new() -> Box<Recorder> {
        Box::new(Recorder {
            sink: record,
            lines: Mutex::new(Vec::new()),
        })
    }

    pub fn callbacks(&self) -> CallbackFunctions {
        CallbackFunctions {
            logger: Some(vehicle5dof_test_logger),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: self as *const Recorder as *mut c_void,
        }
    }

    pub fn messages(&self) -> Vec<LogLine> {
        self.lines.lock().unwrap().clone()
    }

    pub fn last_error(&self) -> String {
        self.messages()
            .into_iter()
            .rev()
            .find(|line| line.status == ERROR)
            .map(|line| line.message)
            .unwrap_or_default()
    }

    pub fn clear(&self) {
        self.lines.lock().unwrap().clear();
    }
}

/// A Co-Simulation instance of the vehicle FMU named `name`, logging to a new recorder;
/// panics with the logged lines when instantiation fails. The callbacks are returned
/// because the FMU keeps a pointer to them: they must outlive the component.
pub fn instantiate_logged(name: &str) -> (C, Box<Recorder>, Box<CallbackFunctions>) {
    let recorder = Recorder::new();
    let callbacks = Box::new(recorder.callbacks());
    let name = CString::new(name).unwrap();
    let guid = CString::new(GUID).unwrap();
    let c = unsafe {
        (api().fmi2Instantiate)(
            name.as_ptr(),
            CO_SIMULATION,
            guid.as_ptr(),
            null(),
            &*callbacks,
            0,
            0,
        )
    };
    assert!(
        !c.is_null(),
        "instantiate failed: {:?}",
        recorder.messages()
    );
    (c, recorder, callbacks)
}
