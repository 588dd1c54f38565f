//! Loading an FMU's shared library and resolving its FMI 2.0 Co-Simulation functions.
//!
//! This module owns the C ABI of FMI 2.0 (the types of `fmi2FunctionTypes.h`). Every
//! function the standard requires of a Co-Simulation FMU is resolved when the library is
//! loaded, so a broken binary fails at once, naming the missing symbol, rather than in
//! the middle of a run.

use std::ffi::{c_char, c_int, c_uint, c_void};
use std::path::{Path, PathBuf};

pub type Component = *mut c_void;
pub type ComponentEnvironment = *mut c_void;
pub type FmuStatePtr = *mut c_void;
pub type ValueReference = c_uint;
pub type Real = f64;
pub type Integer = c_int;
pub type Boolean = c_int;
pub type FmiString = *const c_char;
pub type Status = c_int;

pub const FMI2_TRUE: Boolean = 1;
pub const FMI2_FALSE: Boolean = 0;
pub const FMI2_CO_SIMULATION: c_int = 1;

/// `fmi2StatusKind` values used with `fmi2Get*Status`.
pub const FMI2_LAST_SUCCESSFUL_TIME: c_int = 2;
pub const FMI2_TERMINATED: c_int = 3;

/// The variadic `fmi2CallbackLogger`; implemented in C (`src/fmi/logger.c`).
pub type Logger =
    unsafe extern "C" fn(ComponentEnvironment, FmiString, Status, FmiString, FmiString, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct CallbackFunctions {
    pub logger: Logger,
    pub allocate_memory: unsafe extern "C" fn(usize, usize) -> *mut c_void,
    pub free_memory: unsafe extern "C" fn(*mut c_void),
    pub step_finished: Option<unsafe extern "C" fn(ComponentEnvironment, Status)>,
    pub component_environment: ComponentEnvironment,
}

type GetFn<T> = unsafe extern "C" fn(Component, *const ValueReference, usize, *mut T) -> Status;
type SetFn<T> = unsafe extern "C" fn(Component, *const ValueReference, usize, *const T) -> Status;
type StatusFn<T> = unsafe extern "C" fn(Component, c_int, *mut T) -> Status;

/// Declares the function table and the loader that resolves every entry by name.
macro_rules! fmi2_functions {
    ($($field:ident : $symbol:literal => $ty:ty;)*) => {
        /// Every FMI 2.0 Co-Simulation function, resolved from the library.
        #[derive(Clone, Copy)]
        pub struct Functions {
            $(pub $field: $ty,)*
        }

        impl Functions {
            /// # Safety
            /// `library` must be an FMI 2.0 binary: each symbol found is assumed to have
            /// the standard's signature.
            unsafe fn resolve(library: &libloading::Library, path: &Path) -> Result<Self, LibraryError> {
                Ok(Self {
                    $($field: unsafe {
                        *library
                            .get::<$ty>(concat!($symbol, "\0").as_bytes())
                            .map_err(|e| LibraryError::MissingSymbol {
                                symbol: $symbol,
                                path: path.to_path_buf(),
                                reason: with_cause(&e),
                            })?
                    },)*
                })
            }
        }
    };
}

fmi2_functions! {
    get_types_platform: "fmi2GetTypesPlatform" => unsafe extern "C" fn() -> *const c_char;
    get_version: "fmi2GetVersion" => unsafe extern "C" fn() -> *const c_char;
    set_debug_logging: "fmi2SetDebugLogging" => unsafe extern "C" fn(Component, Boolean, usize, *const FmiString) -> Status;
    instantiate: "fmi2Instantiate" => unsafe extern "C" fn(FmiString, c_int, FmiString, FmiString, *const CallbackFunctions, Boolean, Boolean) -> Component;
    free_instance: "fmi2FreeInstance" => unsafe extern "C" fn(Component);
    setup_experiment: "fmi2SetupExperiment" => unsafe extern "C" fn(Component, Boolean, Real, Real, Boolean, Real) -> Status;
    enter_initialization_mode: "fmi2EnterInitializationMode" => unsafe extern "C" fn(Component) -> Status;
    exit_initialization_mode: "fmi2ExitInitializationMode" => unsafe extern "C" fn(Component) -> Status;
    terminate: "fmi2Terminate" => unsafe extern "C" fn(Component) -> Status;
    reset: "fmi2Reset" => unsafe extern "C" fn(Component) -> Status;
    get_real: "fmi2GetReal" => GetFn<Real>;
    get_integer: "fmi2GetInteger" => GetFn<Integer>;
    get_boolean: "fmi2GetBoolean" => GetFn<Boolean>;
    get_string: "fmi2GetString" => GetFn<FmiString>;
    set_real: "fmi2SetReal" => SetFn<Real>;
    set_integer: "fmi2SetInteger" => SetFn<Integer>;
    set_boolean: "fmi2SetBoolean" => SetFn<Boolean>;
    set_string: "fmi2SetString" => SetFn<FmiString>;
    get_fmu_state: "fmi2GetFMUstate" => unsafe extern "C" fn(Component, *mut FmuStatePtr) -> Status;
    set_fmu_state: "fmi2SetFMUstate" => unsafe extern "C" fn(Component, FmuStatePtr) -> Status;
    free_fmu_state: "fmi2FreeFMUstate" => unsafe extern "C" fn(Component, *mut FmuStatePtr) -> Status;
    serialized_fmu_state_size: "fmi2SerializedFMUstateSize" => unsafe extern "C" fn(Component, FmuStatePtr, *mut usize) -> Status;
    serialize_fmu_state: "fmi2SerializeFMUstate" => unsafe extern "C" fn(Component, FmuStatePtr, *mut c_char, usize) -> Status;
    deserialize_fmu_state: "fmi2DeSerializeFMUstate" => unsafe extern "C" fn(Component, *const c_char, usize, *mut FmuStatePtr) -> Status;
    get_directional_derivative: "fmi2GetDirectionalDerivative" => unsafe extern "C" fn(Component, *const ValueReference, usize, *const ValueReference, usize, *const Real, *mut Real) -> Status;
    set_real_input_derivatives: "fmi2SetRealInputDerivatives" => unsafe extern "C" fn(Component, *const ValueReference, usize, *const Integer, *const Real) -> Status;
    get_real_output_derivatives: "fmi2GetRealOutputDerivatives" => unsafe extern "C" fn(Component, *const ValueReference, usize, *const Integer, *mut Real) -> Status;
    do_step: "fmi2DoStep" => unsafe extern "C" fn(Component, Real, Real, Boolean) -> Status;
    cancel_step: "fmi2CancelStep" => unsafe extern "C" fn(Component) -> Status;
    get_status: "fmi2GetStatus" => StatusFn<Status>;
    get_real_status: "fmi2GetRealStatus" => StatusFn<Real>;
    get_integer_status: "fmi2GetIntegerStatus" => StatusFn<Integer>;
    get_boolean_status: "fmi2GetBooleanStatus" => StatusFn<Boolean>;
    get_string_status: "fmi2GetStringStatus" => StatusFn<FmiString>;
}

/// The platform directory of this build under `binaries/`.
pub const PLATFORM: &str = "linux64";

#[derive(Debug, thiserror::Error)]
pub enum LibraryError {
    #[error(
        "the FMU has no binary for {platform} (expected {expected}); platforms present: {present}; re-export the FMU for {platform} or run it on a supported platform"
    )]
    NoBinary {
        platform: &'static str,
        expected: PathBuf,
        present: String,
    },
    #[error(
        "the FMU has no {expected}: FMI 2.0 names the binary after the modelIdentifier `{model_identifier}` of modelDescription.xml, but binaries/linux64 holds {present}; re-export the FMU, or make the two names agree"
    )]
    NotTheModelIdentifier {
        expected: PathBuf,
        model_identifier: String,
        present: String,
    },
    #[error(
        "cannot load {path}: {reason}; if the FMU needs a runtime (e.g. libpython for pythonfmu FMUs), make it available, see docs/IMPORTER.md"
    )]
    Load { path: PathBuf, reason: String },
    #[error(
        "{path} does not export {symbol}, which FMI 2.0 requires of every Co-Simulation FMU ({reason}); the FMU is broken, re-export it"
    )]
    MissingSymbol {
        symbol: &'static str,
        path: PathBuf,
        reason: String,
    },
    #[error(
        "the FMU's library reports FMI version {0:?}, expected \"2.0\"; it does not match its model description"
    )]
    WrongVersion(String),
}

/// A loaded FMU library with all its FMI functions. The library stays loaded as long
/// as this value, and instances hold it through an `Arc`.
pub struct FmuLibrary {
    functions: Functions,
    path: PathBuf,
    _library: libloading::Library,
}

impl std::fmt::Debug for FmuLibrary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FmuLibrary")
            .field("path", &self.path)
            .finish()
    }
}

impl FmuLibrary {
    /// Loads `binaries/linux64/<model_identifier>.so` from an extracted FMU.
    pub fn load(fmu_root: &Path, model_identifier: &str) -> Result<Self, LibraryError> {
        let path = fmu_root
            .join("binaries")
            .join(PLATFORM)
            .join(format!("{model_identifier}.so"));
        if !path.is_file() {
            let others = libraries_in(&fmu_root.join("binaries").join(PLATFORM));
            if !others.is_empty() {
                return Err(LibraryError::NotTheModelIdentifier {
                    expected: path,
                    model_identifier: model_identifier.to_owned(),
                    present: others.join(", "),
                });
            }
            return Err(LibraryError::NoBinary {
                platform: PLATFORM,
                expected: path,
                present: platforms_present(fmu_root),
            });
        }
        Self::load_file(&path)
    }

    /// Loads an FMI 2.0 shared library from an explicit path.
    pub fn load_file(path: &Path) -> Result<Self, LibraryError> {
        // SAFETY: loading runs the library's initialisers; that is the point of
        // importing an FMU, and the user chose to trust it.
        let library =
            unsafe { libloading::Library::new(path) }.map_err(|e| LibraryError::Load {
                path: path.to_path_buf(),
                reason: with_cause(&e),
            })?;
        // SAFETY: the symbols are those of the FMI 2.0 standard, with its signatures.
        let functions = unsafe { Functions::resolve(&library, path)? };
        let loaded = Self {
            functions,
            path: path.to_path_buf(),
            _library: library,
        };
        let version = loaded.version();
        if version != "2.0" {
            return Err(LibraryError::WrongVersion(version));
        }
        Ok(loaded)
    }

    pub fn functions(&self) -> &Functions {
        &self.functions
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// `fmi2GetVersion()`.
    pub fn version(&self) -> String {
        // SAFETY: fmi2GetVersion takes no argument and returns a static string.
        unsafe { c_text((self.functions.get_version)()) }
    }

    /// `fmi2GetTypesPlatform()`, "default" for standard FMUs.
    pub fn types_platform(&self) -> String {
        // SAFETY: as for `version`.
        unsafe { c_text((self.functions.get_types_platform)()) }
    }
}

/// libloading's message plus the system's (`dlerror`) reason, which it keeps as source.
fn with_cause(error: &libloading::Error) -> String {
    match std::error::Error::source(error) {
        Some(cause) => format!("{error}: {cause}"),
        None => error.to_string(),
    }
}

/// Copies a C string owned by the FMU; null gives an empty string.
///
/// # Safety
/// `text` must be null or point to a NUL-terminated string valid for this call.
pub(crate) unsafe fn c_text(text: *const c_char) -> String {
    if text.is_null() {
        String::new()
    } else {
        unsafe { std::ffi::CStr::from_ptr(text) }
            .to_string_lossy()
            .into_owned()
    }
}

/// The shared libraries in a platform directory, by name, sorted.
fn libraries_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter(|entry| entry.path().is_file())
        .map(|entry| entry.file_name().to_string_lossy().into_owned())
        .filter(|name| name.ends_with(".so"))
        .collect();
    names.sort();
    names
}

fn platforms_present(fmu_root: &Path) -> String {
    let mut platforms: Vec<String> = std::fs::read_dir(fmu_root.join("binaries"))
        .into_iter()
        .flatten()
        .flatten()
        .filter(|entry| entry.path().is_dir())
        .map(|entry| entry.file_name().to_string_lossy().into_owned())
        .collect();
    platforms.sort();
    if platforms.is_empty() {
        "none (the FMU has no binaries, it may be source-only)".to_owned()
    } else {
        platforms.join(", ")
    }
}
