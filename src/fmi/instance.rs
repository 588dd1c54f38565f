//! A safe, owning handle on one FMI 2.0 Co-Simulation instance.
//!
//! [`Instance`] calls `fmi2FreeInstance` on drop, turns every status other than
//! `fmi2OK`/`fmi2Warning` into an [`InstanceError`] that carries the function name, the
//! status and the messages the FMU logged during that call, and keeps everything the
//! FMU logs (warnings included) in a per-instance log that callers can read or drain.
//!
//! Thread safety: FMI 2.0 allows an instance to be called from any thread as long as no
//! two calls on it run at the same time. Every method takes `&mut self`, so an
//! `Instance` is `Send` (it may move to a worker thread) but not `Sync`. Separate
//! instances of one FMU may run on separate threads unless the model description says
//! `canBeInstantiatedOnlyOncePerProcess`, which the caller must respect.

use super::archive::FmuArchive;
use super::library::{
    self, CallbackFunctions, Component, FMI2_CO_SIMULATION, FMI2_FALSE, FMI2_LAST_SUCCESSFUL_TIME,
    FMI2_TERMINATED, FMI2_TRUE, FmiString, FmuLibrary, FmuStatePtr, Functions, ValueReference,
};
use super::model_description::{ModelDescription, ModelDescriptionError, Value, VariableType};
use std::collections::VecDeque;
use std::ffi::{CString, c_char, c_int, c_void};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// `fmi2Status`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum FmiStatus {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
    Pending,
}

impl FmiStatus {
    fn from_raw(status: c_int) -> Self {
        match status {
            0 => Self::Ok,
            1 => Self::Warning,
            2 => Self::Discard,
            3 => Self::Error,
            5 => Self::Pending,
            // 4, and anything outside the standard, leaves the FMU in an unknown state.
            _ => Self::Fatal,
        }
    }
}

impl std::fmt::Display for FmiStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let name = match self {
            Self::Ok => "fmi2OK",
            Self::Warning => "fmi2Warning",
            Self::Discard => "fmi2Discard",
            Self::Error => "fmi2Error",
            Self::Fatal => "fmi2Fatal",
            Self::Pending => "fmi2Pending",
        };
        f.write_str(name)
    }
}

/// One message passed by the FMU to its logger, already formatted.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct LogMessage {
    pub status: FmiStatus,
    pub category: String,
    pub message: String,
}

impl std::fmt::Display for LogMessage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "[{}] {}: {}", self.status, self.category, self.message)
    }
}

#[derive(Debug, thiserror::Error)]
pub enum InstanceError {
    #[error("{function} returned {status}{}", describe_messages(.messages))]
    Call {
        function: &'static str,
        status: FmiStatus,
        messages: Vec<LogMessage>,
    },
    #[error(
        "fmi2Instantiate of '{model}' returned no instance{}; check the GUID and that the FMU was extracted completely",
        describe_messages(.messages)
    )]
    Instantiate {
        model: String,
        messages: Vec<LogMessage>,
    },
    #[error(
        "{operation} needs the capability {capability}, which this FMU does not declare in its model description"
    )]
    Unsupported {
        operation: &'static str,
        capability: &'static str,
    },
    #[error(
        "the FMU reported fmi2Fatal earlier; no further call is allowed on this instance, create a new one"
    )]
    Unusable,
    #[error(transparent)]
    Variable(#[from] ModelDescriptionError),
    #[error("variable '{name}' is of type {actual:?}, but a {given} value was given")]
    WrongType {
        name: String,
        actual: VariableType,
        given: &'static str,
    },
    #[error("{what} contains a NUL character, which cannot be passed to the FMU")]
    Nul { what: String },
    #[error(
        "{values} values given for {references} value references; pass one value per reference"
    )]
    LengthMismatch { references: usize, values: usize },
    #[error("this FMU state was taken from another instance; use it only with its own instance")]
    ForeignState,
}

fn describe_messages(messages: &[LogMessage]) -> String {
    if messages.is_empty() {
        " (the FMU logged no message)".to_owned()
    } else {
        let lines: Vec<String> = messages.iter().map(|m| m.to_string()).collect();
        format!("; the FMU logged: {}", lines.join(" | "))
    }
}

type Result<T> = std::result::Result<T, InstanceError>;

/// Bound on kept messages so a chatty FMU cannot exhaust memory; oldest go first.
const MAX_KEPT_MESSAGES: usize = 10_000;

/// The message sink that `componentEnvironment` points to. The C logger shim calls
/// `callback` (the first field, see `logger.c`) with each formatted message.
#[repr(C)]
struct LogSink {
    callback: unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char),
    messages: Mutex<VecDeque<LogMessage>>,
    /// Messages received since instantiation, including those dropped from `messages`;
    /// lets a call find its own messages without taking the lock when all is well.
    received: AtomicUsize,
}

unsafe extern "C" {
    fn mfde_fmi2_logger(
        environment: *mut c_void,
        instance_name: FmiString,
        status: c_int,
        category: FmiString,
        message: FmiString,
        ...
    );
    fn calloc(count: usize, size: usize) -> *mut c_void;
    fn free(pointer: *mut c_void);
}

/// Receives a formatted message from `logger.c`. Must not unwind into C.
unsafe extern "C" fn receive_log_message(
    sink: *mut c_void,
    _instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    if sink.is_null() {
        return;
    }
    // SAFETY: the pointer is the `LogSink` this module gave as componentEnvironment,
    // alive for as long as the instance; strings are valid for this call (FMI 2.0).
    let (sink, category, message) = unsafe {
        (
            &*(sink as *const LogSink),
            library::c_text(category),
            library::c_text(message),
        )
    };
    let mut messages = sink
        .messages
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    if messages.len() == MAX_KEPT_MESSAGES {
        messages.pop_front();
    }
    messages.push_back(LogMessage {
        status: FmiStatus::from_raw(status),
        category,
        message,
    });
    sink.received.fetch_add(1, Ordering::Relaxed);
}

/// A snapshot of an FMU's internal state (`fmi2FMUstate`). Give it back to
/// [`Instance::free_fmu_state`]; dropping it without that leaks the FMU's memory.
#[must_use = "free it with Instance::free_fmu_state"]
#[derive(Debug)]
pub struct FmuState {
    pointer: FmuStatePtr,
    owner: Component,
}

/// One FMI 2.0 Co-Simulation instance; see the module documentation.
pub struct Instance {
    component: Component,
    functions: Functions,
    model: Arc<ModelDescription>,
    sink: Box<LogSink>,
    // The FMU may keep a pointer to the callbacks, so they live as long as the instance.
    _callbacks: Box<CallbackFunctions>,
    fatal: bool,
    _archive: Arc<FmuArchive>,
    // Declared last: the library must be unloaded after fmi2FreeInstance (drop order).
    library: Arc<FmuLibrary>,
}

// SAFETY: see the module documentation; FMI 2.0 allows calls from any thread as long
// as they do not overlap, which `&mut self` guarantees.
unsafe impl Send for Instance {}

impl std::fmt::Debug for Instance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance")
            .field("model", &self.model.model_name)
            .field("library", &self.library.path())
            .finish()
    }
}

impl Instance {
    /// `fmi2Instantiate` as Co-Simulation, invisible, with the given logging switch.
    /// The instance keeps `archive` alive: the FMU may read its resources at any time.
    pub fn instantiate(
        library: Arc<FmuLibrary>,
        model: Arc<ModelDescription>,
        archive: Arc<FmuArchive>,
        instance_name: &str,
        logging_on: bool,
    ) -> Result<Self> {
        let sink = Box::new(LogSink {
            callback: receive_log_message,
            messages: Mutex::new(VecDeque::new()),
            received: AtomicUsize::new(0),
        });
        let callbacks = Box::new(CallbackFunctions {
            logger: mfde_fmi2_logger,
            allocate_memory: calloc,
            free_memory: free,
            step_finished: None,
            component_environment: &*sink as *const LogSink as *mut c_void,
        });
        let name = c_string("the instance name", instance_name)?;
        let guid = c_string("the GUID", &model.guid)?;
        let resources = c_string("the resource path", &file_uri(&archive.resources_dir()))?;
        let functions = *library.functions();
        // SAFETY: all pointers are valid NUL-terminated strings or live boxes; the
        // callbacks outlive the instance (kept in the struct).
        let component = unsafe {
            (functions.instantiate)(
                name.as_ptr(),
                FMI2_CO_SIMULATION,
                guid.as_ptr(),
                resources.as_ptr(),
                &*callbacks,
                FMI2_FALSE,
                if logging_on { FMI2_TRUE } else { FMI2_FALSE },
            )
        };
        if component.is_null() {
            let messages = sink
                .messages
                .lock()
                .map(|m| m.iter().cloned().collect())
                .unwrap_or_default();
            return Err(InstanceError::Instantiate {
                model: model.model_name.clone(),
                messages,
            });
        }
        Ok(Self {
            component,
            functions,
            model,
            sink,
            _callbacks: callbacks,
            fatal: false,
            _archive: archive,
            library,
        })
    }

    pub fn model_description(&self) -> &ModelDescription {
        &self.model
    }

    /// Every message the FMU logged so far (bounded to the last 10 000).
    pub fn messages(&self) -> Vec<LogMessage> {
        self.lock_messages().iter().cloned().collect()
    }

    /// Removes and returns the logged messages.
    pub fn take_messages(&mut self) -> Vec<LogMessage> {
        self.lock_messages().drain(..).collect()
    }

    /// Messages of status `fmi2Warning`, including calls that returned it.
    pub fn warnings(&self) -> Vec<LogMessage> {
        let messages = self.lock_messages();
        let warnings = messages.iter().filter(|m| m.status == FmiStatus::Warning);
        warnings.cloned().collect()
    }

    fn lock_messages(&self) -> std::sync::MutexGuard<'_, VecDeque<LogMessage>> {
        self.sink
            .messages
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// Runs one FMI call and maps its status; an error carries the messages logged
    /// during the call.
    fn call(
        &mut self,
        function: &'static str,
        run: impl FnOnce(&Functions, Component) -> c_int,
    ) -> Result<()> {
        if self.fatal {
            return Err(InstanceError::Unusable);
        }
        let received_before = self.sink.received.load(Ordering::Relaxed);
        let status = FmiStatus::from_raw(run(&self.functions, self.component));
        match status {
            FmiStatus::Ok => Ok(()),
            FmiStatus::Warning => {
                self.lock_messages().push_back(LogMessage {
                    status,
                    category: "mfde".to_owned(),
                    message: format!("{function} returned fmi2Warning"),
                });
                Ok(())
            }
            _ => {
                self.fatal = status == FmiStatus::Fatal;
                let during_call = self.sink.received.load(Ordering::Relaxed) - received_before;
                let messages = self.lock_messages();
                let start = messages.len().saturating_sub(during_call);
                let messages = messages.range(start..).cloned().collect();
                Err(InstanceError::Call {
                    function,
                    status,
                    messages,
                })
            }
        }
    }

    /// `fmi2SetDebugLogging` for the given categories (empty: all).
    pub fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> Result<()> {
        let owned = categories
            .iter()
            .map(|c| c_string("a log category", c))
            .collect::<Result<Vec<_>>>()?;
        let pointers: Vec<FmiString> = owned.iter().map(|c| c.as_ptr()).collect();
        let on = if logging_on { FMI2_TRUE } else { FMI2_FALSE };
        // SAFETY: the category pointers live until the end of this function.
        self.call("fmi2SetDebugLogging", |f, c| unsafe {
            (f.set_debug_logging)(c, on, pointers.len(), pointers.as_ptr())
        })
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<()> {
        let flag = |defined: bool| if defined { FMI2_TRUE } else { FMI2_FALSE };
        // SAFETY: plain values only.
        self.call("fmi2SetupExperiment", |f, c| unsafe {
            (f.setup_experiment)(
                c,
                flag(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start_time,
                flag(stop_time.is_some()),
                stop_time.unwrap_or(0.0),
            )
        })
    }

    pub fn enter_initialization_mode(&mut self) -> Result<()> {
        // SAFETY: no pointer argument besides the component.
        self.call("fmi2EnterInitializationMode", |f, c| unsafe {
            (f.enter_initialization_mode)(c)
        })
    }

    pub fn exit_initialization_mode(&mut self) -> Result<()> {
        // SAFETY: as above.
        self.call("fmi2ExitInitializationMode", |f, c| unsafe {
            (f.exit_initialization_mode)(c)
        })
    }

    /// `fmi2DoStep` from `current_time` over `step_size`.
    pub fn do_step(
        &mut self,
        current_time: f64,
        step_size: f64,
        no_set_fmu_state_prior: bool,
    ) -> Result<()> {
        let flag = if no_set_fmu_state_prior {
            FMI2_TRUE
        } else {
            FMI2_FALSE
        };
        // SAFETY: plain values only.
        self.call("fmi2DoStep", |f, c| unsafe {
            (f.do_step)(c, current_time, step_size, flag)
        })
    }

    pub fn terminate(&mut self) -> Result<()> {
        // SAFETY: no pointer argument besides the component.
        self.call("fmi2Terminate", |f, c| unsafe { (f.terminate)(c) })
    }

    pub fn reset(&mut self) -> Result<()> {
        // SAFETY: as above.
        self.call("fmi2Reset", |f, c| unsafe { (f.reset)(c) })
    }

    /// Whether `stepped`, the result of a [`do_step`](Self::do_step), is the FMU ending
    /// the simulation itself: `fmi2Discard` with `fmi2Terminated`, a stop condition of
    /// the model's own, after which the run ends at `fmi2LastSuccessfulTime` rather than
    /// failing. Any other error is returned as it is.
    pub fn ended_by_the_model(&mut self, stepped: Result<()>) -> Result<bool> {
        match stepped {
            Ok(()) => Ok(false),
            Err(InstanceError::Call {
                status: FmiStatus::Discard,
                ..
            }) if self.is_terminated().unwrap_or(false) => Ok(true),
            Err(error) => Err(error),
        }
    }

    /// `fmi2GetBooleanStatus(fmi2Terminated)`: whether the FMU wants the run to end.
    pub fn is_terminated(&mut self) -> Result<bool> {
        let mut value = FMI2_FALSE;
        // SAFETY: `value` is a valid out pointer.
        self.call("fmi2GetBooleanStatus", |f, c| unsafe {
            (f.get_boolean_status)(c, FMI2_TERMINATED, &mut value)
        })?;
        Ok(value != FMI2_FALSE)
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`.
    pub fn last_successful_time(&mut self) -> Result<f64> {
        let mut value = 0.0;
        // SAFETY: `value` is a valid out pointer.
        self.call("fmi2GetRealStatus", |f, c| unsafe {
            (f.get_real_status)(c, FMI2_LAST_SUCCESSFUL_TIME, &mut value)
        })?;
        Ok(value)
    }

    pub fn get_real(&mut self, references: &[ValueReference], values: &mut [f64]) -> Result<()> {
        same_length(references.len(), values.len())?;
        // SAFETY: both slices have `references.len()` elements.
        self.call("fmi2GetReal", |f, c| unsafe {
            (f.get_real)(
                c,
                references.as_ptr(),
                references.len(),
                values.as_mut_ptr(),
            )
        })
    }

    pub fn set_real(&mut self, references: &[ValueReference], values: &[f64]) -> Result<()> {
        same_length(references.len(), values.len())?;
        // SAFETY: both slices have `references.len()` elements.
        self.call("fmi2SetReal", |f, c| unsafe {
            (f.set_real)(c, references.as_ptr(), references.len(), values.as_ptr())
        })
    }

    pub fn get_integer(&mut self, references: &[ValueReference], values: &mut [i32]) -> Result<()> {
        same_length(references.len(), values.len())?;
        // SAFETY: both slices have `references.len()` elements.
        self.call("fmi2GetInteger", |f, c| unsafe {
            (f.get_integer)(
                c,
                references.as_ptr(),
                references.len(),
                values.as_mut_ptr(),
            )
        })
    }

    pub fn set_integer(&mut self, references: &[ValueReference], values: &[i32]) -> Result<()> {
        same_length(references.len(), values.len())?;
        // SAFETY: both slices have `references.len()` elements.
        self.call("fmi2SetInteger", |f, c| unsafe {
            (f.set_integer)(c, references.as_ptr(), references.len(), values.as_ptr())
        })
    }

    pub fn get_boolean(
        &mut self,
        references: &[ValueReference],
        values: &mut [bool],
    ) -> Result<()> {
        same_length(references.len(), values.len())?;
        let mut raw = vec![FMI2_FALSE; references.len()];
        // SAFETY: both buffers have `references.len()` elements.
        self.call("fmi2GetBoolean", |f, c| unsafe {
            (f.get_boolean)(c, references.as_ptr(), references.len(), raw.as_mut_ptr())
        })?;
        for (value, raw) in values.iter_mut().zip(raw) {
            *value = raw != FMI2_FALSE;
        }
        Ok(())
    }

    pub fn set_boolean(&mut self, references: &[ValueReference], values: &[bool]) -> Result<()> {
        same_length(references.len(), values.len())?;
        let raw: Vec<c_int> = values
            .iter()
            .map(|v| if *v { FMI2_TRUE } else { FMI2_FALSE })
            .collect();
        // SAFETY: both buffers have `references.len()` elements.
        self.call("fmi2SetBoolean", |f, c| unsafe {
            (f.set_boolean)(c, references.as_ptr(), references.len(), raw.as_ptr())
        })
    }

    /// `fmi2GetString`; the strings are copied before the next call can invalidate them.
    pub fn get_string(&mut self, references: &[ValueReference]) -> Result<Vec<String>> {
        let mut raw: Vec<FmiString> = vec![std::ptr::null(); references.len()];
        // SAFETY: both buffers have `references.len()` elements.
        self.call("fmi2GetString", |f, c| unsafe {
            (f.get_string)(c, references.as_ptr(), references.len(), raw.as_mut_ptr())
        })?;
        // SAFETY: FMI 2.0 keeps the returned strings valid until the next call.
        Ok(raw
            .into_iter()
            .map(|p| unsafe { library::c_text(p) })
            .collect())
    }

    pub fn set_string(&mut self, references: &[ValueReference], values: &[&str]) -> Result<()> {
        same_length(references.len(), values.len())?;
        let owned = values
            .iter()
            .map(|v| c_string("a String value", v))
            .collect::<Result<Vec<_>>>()?;
        let pointers: Vec<FmiString> = owned.iter().map(|s| s.as_ptr()).collect();
        // SAFETY: the strings live until the end of this function.
        self.call("fmi2SetString", |f, c| unsafe {
            (f.set_string)(c, references.as_ptr(), references.len(), pointers.as_ptr())
        })
    }

    /// `fmi2SetRealInputDerivatives` (first order) for the given inputs.
    pub fn set_real_input_derivatives(
        &mut self,
        references: &[ValueReference],
        derivatives: &[f64],
    ) -> Result<()> {
        same_length(references.len(), derivatives.len())?;
        if !self.model.co_simulation().can_interpolate_inputs {
            return Err(InstanceError::Unsupported {
                operation: "fmi2SetRealInputDerivatives",
                capability: "canInterpolateInputs",
            });
        }
        let orders = vec![1; references.len()];
        // SAFETY: all three buffers have `references.len()` elements.
        self.call("fmi2SetRealInputDerivatives", |f, c| unsafe {
            (f.set_real_input_derivatives)(
                c,
                references.as_ptr(),
                references.len(),
                orders.as_ptr(),
                derivatives.as_ptr(),
            )
        })
    }

    /// Reads a variable by name, typed by its declaration (Enumeration as Integer).
    pub fn get_value(&mut self, name: &str) -> Result<Value> {
        let variable = self.model.variable(name)?;
        let reference = [variable.value_reference];
        Ok(match variable.kind() {
            VariableType::Real => {
                let mut v = [0.0];
                self.get_real(&reference, &mut v)?;
                Value::Real(v[0])
            }
            VariableType::Integer | VariableType::Enumeration => {
                let mut v = [0];
                self.get_integer(&reference, &mut v)?;
                Value::Integer(v[0])
            }
            VariableType::Boolean => {
                let mut v = [false];
                self.get_boolean(&reference, &mut v)?;
                Value::Boolean(v[0])
            }
            VariableType::String => Value::String(self.get_string(&reference)?.remove(0)),
        })
    }

    /// Writes a variable by name; the value's type must match the declaration.
    pub fn set_value(&mut self, name: &str, value: &Value) -> Result<()> {
        let variable = self.model.variable(name)?;
        let reference = [variable.value_reference];
        let kind = variable.kind();
        match (kind, value) {
            (VariableType::Real, Value::Real(v)) => self.set_real(&reference, &[*v]),
            (VariableType::Integer | VariableType::Enumeration, Value::Integer(v)) => {
                self.set_integer(&reference, &[*v])
            }
            (VariableType::Boolean, Value::Boolean(v)) => self.set_boolean(&reference, &[*v]),
            (VariableType::String, Value::String(v)) => self.set_string(&reference, &[v]),
            (_, given) => Err(InstanceError::WrongType {
                name: name.to_owned(),
                actual: kind,
                given: match given {
                    Value::Real(_) => "Real",
                    Value::Integer(_) => "Integer",
                    Value::Boolean(_) => "Boolean",
                    Value::String(_) => "String",
                },
            }),
        }
    }

    fn require(
        &self,
        capable: bool,
        operation: &'static str,
        capability: &'static str,
    ) -> Result<()> {
        if capable {
            Ok(())
        } else {
            Err(InstanceError::Unsupported {
                operation,
                capability,
            })
        }
    }

    /// `fmi2GetFMUstate`: a snapshot to restore later with [`Instance::set_fmu_state`].
    pub fn get_fmu_state(&mut self) -> Result<FmuState> {
        let capable = self.model.co_simulation().can_get_and_set_fmu_state;
        self.require(capable, "fmi2GetFMUstate", "canGetAndSetFMUstate")?;
        let mut pointer: FmuStatePtr = std::ptr::null_mut();
        // SAFETY: `pointer` is a valid out pointer (null asks for a new state).
        self.call("fmi2GetFMUstate", |f, c| unsafe {
            (f.get_fmu_state)(c, &mut pointer)
        })?;
        Ok(FmuState {
            pointer,
            owner: self.component,
        })
    }

    pub fn set_fmu_state(&mut self, state: &FmuState) -> Result<()> {
        self.check_owner(state)?;
        let pointer = state.pointer;
        // SAFETY: the state belongs to this instance and has not been freed (it is
        // consumed by `free_fmu_state`).
        self.call("fmi2SetFMUstate", |f, c| unsafe {
            (f.set_fmu_state)(c, pointer)
        })
    }

    pub fn free_fmu_state(&mut self, state: FmuState) -> Result<()> {
        self.check_owner(&state)?;
        let mut pointer = state.pointer;
        // SAFETY: as for `set_fmu_state`; the state is consumed.
        self.call("fmi2FreeFMUstate", |f, c| unsafe {
            (f.free_fmu_state)(c, &mut pointer)
        })
    }

    /// `fmi2SerializedFMUstateSize` + `fmi2SerializeFMUstate`.
    pub fn serialize_fmu_state(&mut self, state: &FmuState) -> Result<Vec<u8>> {
        let capable = self.model.co_simulation().can_serialize_fmu_state;
        self.require(capable, "fmi2SerializeFMUstate", "canSerializeFMUstate")?;
        self.check_owner(state)?;
        let pointer = state.pointer;
        let mut size = 0usize;
        // SAFETY: valid state and out pointer.
        self.call("fmi2SerializedFMUstateSize", |f, c| unsafe {
            (f.serialized_fmu_state_size)(c, pointer, &mut size)
        })?;
        let mut bytes = vec![0u8; size];
        // SAFETY: `bytes` holds `size` bytes as the FMU asked.
        self.call("fmi2SerializeFMUstate", |f, c| unsafe {
            (f.serialize_fmu_state)(c, pointer, bytes.as_mut_ptr().cast(), size)
        })?;
        Ok(bytes)
    }

    /// `fmi2DeSerializeFMUstate`: a new state from bytes of [`Instance::serialize_fmu_state`].
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> Result<FmuState> {
        let capable = self.model.co_simulation().can_serialize_fmu_state;
        self.require(capable, "fmi2DeSerializeFMUstate", "canSerializeFMUstate")?;
        let mut pointer: FmuStatePtr = std::ptr::null_mut();
        // SAFETY: `bytes` is valid for its length; `pointer` is a valid out pointer.
        self.call("fmi2DeSerializeFMUstate", |f, c| unsafe {
            (f.deserialize_fmu_state)(c, bytes.as_ptr().cast(), bytes.len(), &mut pointer)
        })?;
        Ok(FmuState {
            pointer,
            owner: self.component,
        })
    }

    fn check_owner(&self, state: &FmuState) -> Result<()> {
        if state.owner == self.component {
            Ok(())
        } else {
            Err(InstanceError::ForeignState)
        }
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // After fmi2Fatal no call is allowed at all, so the instance is leaked.
        if !self.fatal {
            // SAFETY: the component came from fmi2Instantiate and is freed once.
            unsafe { (self.functions.free_instance)(self.component) };
        }
    }
}

fn same_length(references: usize, values: usize) -> Result<()> {
    if references == values {
        Ok(())
    } else {
        Err(InstanceError::LengthMismatch { references, values })
    }
}

fn c_string(what: &str, text: &str) -> Result<CString> {
    CString::new(text).map_err(|_| InstanceError::Nul {
        what: what.to_owned(),
    })
}

/// `file://` URI of a directory, percent-encoding what a URI path cannot hold.
fn file_uri(path: &Path) -> String {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut uri = String::from("file://");
    for byte in absolute.to_string_lossy().bytes() {
        match byte {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'/' | b'-' | b'_' | b'.' | b'~' => {
                uri.push(byte as char)
            }
            _ => uri.push_str(&format!("%{byte:02X}")),
        }
    }
    uri
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uri_percent_encodes() {
        assert_eq!(file_uri(Path::new("/tmp/a b/res")), "file:///tmp/a%20b/res");
    }

    #[test]
    fn unknown_status_is_fatal() {
        assert_eq!(FmiStatus::from_raw(42), FmiStatus::Fatal);
        assert_eq!(FmiStatus::from_raw(1), FmiStatus::Warning);
    }
}
