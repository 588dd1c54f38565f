//! The FMI 2.0 Co-Simulation C ABI, shaped like the generic layer of the Reference FMUs:
//! the exported functions ([`exports`]), the per-function allowed states ([`machine`]),
//! the instance that runs each call ([`instance`]), the logger ([`logging`]) and the FMU
//! state format ([`fmu_state`]). This module holds the only `unsafe` code of the crate.

pub mod exports;
pub mod fmu_state;
pub mod instance;
pub mod logging;
pub mod machine;
pub mod types;
