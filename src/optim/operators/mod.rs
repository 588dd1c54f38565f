//! Variation and selection operators, each a small function tested alone. An algorithm is
//! a composition of these: select parents → mutate → cross → repair (→ evaluate → survive,
//! see [`crate::optim::survival`]).

pub mod crossover;
pub mod diversity;
pub mod mutation;
pub mod repair;
pub mod selection;
