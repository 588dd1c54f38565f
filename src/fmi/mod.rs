//! FMI 2.0 Co-Simulation importer, usable without the optimizer.
//!
//! The layers follow an FMU's life, each usable alone:
//! [`archive`] unpacks the `.fmu` safely, [`model_description`] types its XML,
//! [`library`] loads the binary and resolves every FMI function, [`instance`] wraps one
//! instance with RAII and typed errors, [`simulation`] runs it over time like fmpy's
//! `simulate_fmu`. [`Fmu`] joins the first three.
//!
//! ```no_run
//! use mfde::fmi::{Fmu, simulation::{simulate, SimulationSettings}};
//! let fmu = Fmu::open("Vehicle5Dof.fmu".as_ref())?;
//! let settings = SimulationSettings { stop_time: Some(5.0), ..Default::default() };
//! let result = simulate(&fmu, &settings)?;
//! println!("{} rows", result.rows());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod archive;
mod fmu;
// The FFI layer: the only unsafe code of the library. `library` loads the FMU's shared
// object and holds its C function pointers; `instance` calls them.
#[allow(unsafe_code)]
pub mod instance;
#[allow(unsafe_code)]
pub mod library;
pub mod model_description;
pub mod python_float;
pub mod simulation;

pub use fmu::{Fmu, FmuLogging, OpenError, read_model_description};
pub use instance::{FmiStatus, Instance, InstanceError, LogMessage};
pub use model_description::ModelDescription;
