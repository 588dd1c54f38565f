//! Quality indicators of an approximation set, all for minimisation: the hypervolume
//! (exact), IGD and IGD+ against a sampled true front, and Schott's spacing.

mod distance;
mod hypervolume;

pub use distance::{igd, igd_plus, spacing};
pub use hypervolume::hypervolume;
