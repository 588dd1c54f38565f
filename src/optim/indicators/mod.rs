//! Quality indicators of an approximation set, all for minimisation: the hypervolume
//! (exact) and exclusive hypervolume contributions, IGD and IGD+ against a sampled true
//! front, and Schott's spacing.

mod contribution;
mod distance;
mod hypervolume;
#[cfg(test)]
mod previous;

pub use contribution::{
    exclusive_contribution, exclusive_contributions, least_contributor_removals,
};
pub use distance::{igd, igd_plus, spacing};
pub use hypervolume::{DERIVED_REFERENCE_MARGIN, derived_reference, hypervolume};
