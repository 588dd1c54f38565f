//! Terminal views of mfde: the Pareto fronts, the fuzzy controller of F, the run's
//! progress and the selected design, drawn live from snapshots an optimiser thread sends.
//!
//! The crate does not know the optimiser: the `mfde` side converts its state into the
//! plain data of [`model`], sends it as [`UiEvent`]s and receives [`Action`]s back.
//! [`run_terminal`] owns the terminal; [`App`] and [`ui::draw`] can be driven alone
//! (e.g. on a `TestBackend`).

pub mod app;
pub mod decision;
pub mod demo;
mod format;
pub mod model;
mod panels;
mod plot;
mod terminal;
mod theme;
pub mod ui;

#[cfg(test)]
mod testing;

pub use app::{Action, App, FrontsView, Panel, ResponseRequest, UiEvent};
pub use decision::{DecideFn, Decider, DecisionMethod, DecisionSettings};
pub use model::{
    DesignVariable, FrontMember, FuzzySet, FuzzyState, GenerationSnapshot, History,
    HypervolumeReference, LiteraturePoint, ProblemInfo, Quantity, RankedPoint, Road, RunState,
    TimeResponse, Triangle,
};
pub use terminal::run_terminal;
