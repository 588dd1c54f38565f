//! The FMI 2.0 C API of the built `libvehicle5dof.so` as a master sees it, loaded with
//! `libloading`: shared by the ABI tests and the `eval_bench` example. Written from the
//! standard's headers, independently of the crate's own `fmi2::types`, so that the two
//! sides of the ABI are checked against each other.
#![allow(non_snake_case, dead_code)] // FMI names; each user calls a subset of the API

use std::ffi::{c_char, c_void};
use std::path::PathBuf;
use std::sync::OnceLock;

pub type Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, i32, *const c_char, *const c_char, ...);

#[repr(C)]
pub struct CallbackFunctions {
    pub logger: Option<Logger>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, i32)>,
    pub component_environment: *mut c_void,
}

macro_rules! api {
    ($($name:ident: $type:ty;)+) => {
        #[allow(non_snake_case)]
        pub struct Api {
            _library: libloading::Library,
            $(pub $name: $type,)+
        }

        fn load(path: &PathBuf) -> Api {
            let library = unsafe { libloading::Library::new(path) }
                .unwrap_or_else(|e| panic!("cannot load {}: {e}", path.display()));
            $(let $name = *unsafe { library.get::<$type>(concat!(stringify!($name), "\0").as_bytes()) }
                .unwrap_or_else(|e| panic!("{} is not exported: {e}", stringify!($name)));)+
            Api { _library: library, $($name,)+ }
        }
    };
}

pub type C = *mut c_void;
api! {
    fmi2Instantiate: unsafe extern "C" fn(*const c_char, i32, *const c_char, *const c_char, *const CallbackFunctions, i32, i32) -> C;
    fmi2FreeInstance: unsafe extern "C" fn(C);
    fmi2SetDebugLogging: unsafe extern "C" fn(C, i32, usize, *const *const c_char) -> i32;
    fmi2SetupExperiment: unsafe extern "C" fn(C, i32, f64, f64, i32, f64) -> i32;
    fmi2EnterInitializationMode: unsafe extern "C" fn(C) -> i32;
    fmi2ExitInitializationMode: unsafe extern "C" fn(C) -> i32;
    fmi2Terminate: unsafe extern "C" fn(C) -> i32;
    fmi2Reset: unsafe extern "C" fn(C) -> i32;
    fmi2GetReal: unsafe extern "C" fn(C, *const u32, usize, *mut f64) -> i32;
    fmi2SetReal: unsafe extern "C" fn(C, *const u32, usize, *const f64) -> i32;
    fmi2GetInteger: unsafe extern "C" fn(C, *const u32, usize, *mut i32) -> i32;
    fmi2SetInteger: unsafe extern "C" fn(C, *const u32, usize, *const i32) -> i32;
    fmi2GetBoolean: unsafe extern "C" fn(C, *const u32, usize, *mut i32) -> i32;
    fmi2GetFMUstate: unsafe extern "C" fn(C, *mut *mut c_void) -> i32;
    fmi2SetFMUstate: unsafe extern "C" fn(C, *mut c_void) -> i32;
    fmi2FreeFMUstate: unsafe extern "C" fn(C, *mut *mut c_void) -> i32;
    fmi2SerializedFMUstateSize: unsafe extern "C" fn(C, *mut c_void, *mut usize) -> i32;
    fmi2SerializeFMUstate: unsafe extern "C" fn(C, *mut c_void, *mut c_char, usize) -> i32;
    fmi2DeSerializeFMUstate: unsafe extern "C" fn(C, *const c_char, usize, *mut *mut c_void) -> i32;
    fmi2SetRealInputDerivatives: unsafe extern "C" fn(C, *const u32, usize, *const i32, *const f64) -> i32;
    fmi2DoStep: unsafe extern "C" fn(C, f64, f64, i32) -> i32;
    fmi2GetStatus: unsafe extern "C" fn(C, i32, *mut i32) -> i32;
    fmi2GetRealStatus: unsafe extern "C" fn(C, i32, *mut f64) -> i32;
    fmi2GetBooleanStatus: unsafe extern "C" fn(C, i32, *mut i32) -> i32;
    fmi2SetTime: unsafe extern "C" fn(C, f64) -> i32;
    fmi2CancelStep: unsafe extern "C" fn(C) -> i32;
    fmi2GetTypesPlatform: unsafe extern "C" fn() -> *const c_char;
    fmi2GetVersion: unsafe extern "C" fn() -> *const c_char;
    fmi2GetString: unsafe extern "C" fn(C, *const u32, usize, *mut *const c_char) -> i32;
    fmi2SetBoolean: unsafe extern "C" fn(C, *const u32, usize, *const i32) -> i32;
    fmi2SetString: unsafe extern "C" fn(C, *const u32, usize, *const *const c_char) -> i32;
    fmi2GetDirectionalDerivative: unsafe extern "C" fn(C, *const u32, usize, *const u32, usize, *const f64, *mut f64) -> i32;
    fmi2EnterEventMode: unsafe extern "C" fn(C) -> i32;
    fmi2NewDiscreteStates: unsafe extern "C" fn(C, *mut c_void) -> i32;
    fmi2EnterContinuousTimeMode: unsafe extern "C" fn(C) -> i32;
    fmi2CompletedIntegratorStep: unsafe extern "C" fn(C, i32, *mut i32, *mut i32) -> i32;
    fmi2SetContinuousStates: unsafe extern "C" fn(C, *const f64, usize) -> i32;
    fmi2GetDerivatives: unsafe extern "C" fn(C, *mut f64, usize) -> i32;
    fmi2GetEventIndicators: unsafe extern "C" fn(C, *mut f64, usize) -> i32;
    fmi2GetContinuousStates: unsafe extern "C" fn(C, *mut f64, usize) -> i32;
    fmi2GetNominalsOfContinuousStates: unsafe extern "C" fn(C, *mut f64, usize) -> i32;
    fmi2GetRealOutputDerivatives: unsafe extern "C" fn(C, *const u32, usize, *const i32, *mut f64) -> i32;
    fmi2GetIntegerStatus: unsafe extern "C" fn(C, i32, *mut i32) -> i32;
    fmi2GetStringStatus: unsafe extern "C" fn(C, i32, *mut *const c_char) -> i32;
}

pub fn library_path() -> PathBuf {
    let default =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/release/libvehicle5dof.so");
    let path = std::env::var_os("MFDE_VEHICLE_FMU_SO")
        .map(PathBuf::from)
        .unwrap_or(default);
    assert!(
        path.exists(),
        "{} does not exist: run `cargo xtask fmu` first (or set MFDE_VEHICLE_FMU_SO)",
        path.display()
    );
    path
}

/// The API of another build of the library (the benchmark's baseline).
pub fn load_library(path: &PathBuf) -> Api {
    load(path)
}

pub fn api() -> &'static Api {
    static API: OnceLock<Api> = OnceLock::new();
    API.get_or_init(|| load(&library_path()))
}
