//! Joins the optimiser to the terminal UI of `mfde-tui`: [`convert`] turns the
//! optimiser's per-generation state into the view model, [`worker`] runs the optimisation
//! on its own thread and obeys the UI's actions without ever waiting for the UI, and
//! [`response`] simulates a selected design's seat acceleration on a thread of its own.
//!
//! The view crate knows nothing of `mfde`; everything it draws crosses this bridge.

pub mod convert;
pub mod response;
pub mod worker;
