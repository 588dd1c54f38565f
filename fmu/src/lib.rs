//! Vehicle5Dof: a 5-DOF vehicle vibration model (half car plus seat) excited by a road,
//! packaged as an FMI 2.0 Co-Simulation FMU.
//!
//! - [`model`] holds the physics, the roads and the aggregates: plain safe Rust that
//!   knows nothing of FMI.
//! - [`model_description`] is the variable table generated from
//!   `modelDescription/modelDescription.xml`, with its [`guid`].
//! - [`variables`] gets and sets model values by value reference, with bounds checks.
//! - [`fmi2`] is the C ABI: the only `unsafe` code in the crate.

// The C ABI: the crate's only unsafe code, turning raw pointers into slices at the
// border (the model in `model` is safe Rust).
#[allow(unsafe_code)]
pub mod fmi2;
pub mod guid;
pub mod model;
pub mod model_description;
pub mod variables;
