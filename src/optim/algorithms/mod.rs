//! Algorithms: each is a composition of the operators in [`crate::optim::operators`] and
//! a survival rule. The [`crate::optim::run::Runner`] drives them one generation at a time:
//! [`Algorithm::propose`] gives the children, the runner evaluates them, and
//! [`Algorithm::survive`] picks the next parents.

pub mod gde3;
pub mod mfde;
pub mod mfde_hv;
pub mod mfde_plus;
pub mod nsga2;

use rand::Rng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::fuzzy::FuzzyState;
use super::population::Individual;
use super::survival::nsga2_survival;

pub use gde3::Gde3Config;
pub use mfde::{MfdeConfig, MutationFactor};
pub use mfde_hv::MfdeHvConfig;
pub use mfde_plus::MfdePlusConfig;
pub use nsga2::Nsga2Config;

/// Which algorithm to run, with its parameters; serialisable for config files and
/// checkpoints (`{"mfde": {...}}`, `{"nsga2": {...}}`, ...).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AlgorithmConfig {
    /// Faithful MFDE (MODEL.md §5).
    Mfde(MfdeConfig),
    /// This project's improved MFDE variant.
    MfdePlus(MfdePlusConfig),
    /// Fuzzy-controlled DE with an SBX portfolio and hypervolume-contribution survival.
    MfdeHv(MfdeHvConfig),
    /// NSGA-II with SBX and polynomial mutation, as pymoo 0.6.2.
    Nsga2(Nsga2Config),
    /// GDE3 (DE/rand/1/bin), as pymoo 0.6.2.
    Gde3(Gde3Config),
}

impl Default for AlgorithmConfig {
    fn default() -> Self {
        AlgorithmConfig::Mfde(MfdeConfig::default())
    }
}

impl AlgorithmConfig {
    /// A short name for logs and result files.
    pub fn name(&self) -> &'static str {
        match self {
            AlgorithmConfig::Mfde(_) => "mfde",
            AlgorithmConfig::MfdePlus(_) => "mfde-plus",
            AlgorithmConfig::MfdeHv(_) => "mfde-hv",
            AlgorithmConfig::Nsga2(_) => "nsga2",
            AlgorithmConfig::Gde3(_) => "gde3",
        }
    }

    /// Looks a default configuration up by its [`name`](Self::name).
    pub fn from_name(name: &str) -> Option<AlgorithmConfig> {
        Some(match name {
            "mfde" => AlgorithmConfig::Mfde(MfdeConfig::default()),
            "mfde-plus" => AlgorithmConfig::MfdePlus(MfdePlusConfig::default()),
            "mfde-hv" => AlgorithmConfig::MfdeHv(MfdeHvConfig::default()),
            "nsga2" => AlgorithmConfig::Nsga2(Nsga2Config::default()),
            "gde3" => AlgorithmConfig::Gde3(Gde3Config::default()),
            _ => return None,
        })
    }

    /// Names accepted by [`from_name`](Self::from_name).
    pub const NAMES: [&'static str; 5] = ["mfde", "mfde-plus", "mfde-hv", "nsga2", "gde3"];

    /// The operators whose adapted shares the algorithm reports in
    /// [`ControlInfo::operator_shares`], in that order; empty for the algorithms that
    /// have no such shares.
    pub fn operator_names(&self) -> &'static [&'static str] {
        match self {
            AlgorithmConfig::MfdeHv(_) => &mfde_hv::OPERATOR_NAMES,
            _ => &[],
        }
    }

    /// The algorithm, with fresh state.
    pub fn build(&self) -> Box<dyn Algorithm> {
        match self {
            AlgorithmConfig::Mfde(c) => Box::new(mfde::Mfde::new(c.clone())),
            AlgorithmConfig::MfdePlus(c) => Box::new(mfde_plus::MfdePlus::new(c.clone())),
            AlgorithmConfig::MfdeHv(c) => Box::new(mfde_hv::MfdeHv::new(c.clone())),
            AlgorithmConfig::Nsga2(c) => Box::new(nsga2::Nsga2::new(c.clone())),
            AlgorithmConfig::Gde3(c) => Box::new(gde3::Gde3::new(c.clone())),
        }
    }
}

/// What an algorithm sees of the run besides the parents.
#[derive(Clone, Copy, Debug)]
pub struct GenerationContext<'a> {
    /// Bounds of the decision variables.
    pub bounds: &'a [(f64, f64)],
    /// Index of the generation being produced, from 0.
    pub generation: usize,
    /// Total number of generations of the run (`G_max`).
    pub generations: usize,
}

/// The adaptive parameters an algorithm used for one generation, for observers.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ControlInfo {
    /// The mutation factor `F`, when the algorithm has a single one per generation.
    pub mutation_factor: Option<f64>,
    /// The fuzzy controller's full state, when `F` is fuzzy.
    pub fuzzy: Option<FuzzyState>,
    /// The normalised diversity in [0, 1], when the algorithm measures it.
    pub diversity: Option<f64>,
    /// The shares of the algorithm's operators ([`AlgorithmConfig::operator_names`])
    /// the generation's children were drawn with, when it adapts them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub operator_shares: Option<Vec<f64>>,
}

/// Children to evaluate, and the parameters used to make them.
#[derive(Clone, Debug)]
pub struct Proposal {
    /// Decision vectors, inside the bounds.
    pub children: Vec<Vec<f64>>,
    /// Adaptive parameters of this generation.
    pub control: ControlInfo,
}

/// State an algorithm carries between generations (beyond the population and the RNG),
/// saved in checkpoints.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct AlgorithmState {
    /// `D(0)`, the raw diversity of the initial population (MFDE's `init` measure).
    pub initial_diversity: Option<f64>,
    /// MFDE-HV's adapted operator shares (absent for the other algorithms).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub operator_shares: Option<Vec<f64>>,
}

/// One multi-objective evolutionary algorithm. All randomness comes from the `rng`
/// argument, in an order that depends only on the population, never on threads.
pub trait Algorithm: Send {
    /// The initial decision vectors (uniform in the bounds unless overridden).
    fn initial_population(
        &mut self,
        bounds: &[(f64, f64)],
        n: usize,
        rng: &mut ChaCha8Rng,
    ) -> Vec<Vec<f64>> {
        uniform_sample(bounds, n, rng)
    }

    /// Children of `parents` (ranked by the last survival).
    fn propose(
        &mut self,
        ctx: &GenerationContext<'_>,
        parents: &[Individual],
        rng: &mut ChaCha8Rng,
    ) -> Proposal;

    /// The next `n` parents from the parents and their evaluated children (in proposal
    /// order). NSGA-II survival of the merged set unless overridden.
    fn survive(
        &mut self,
        parents: Vec<Individual>,
        children: Vec<Individual>,
        n: usize,
    ) -> Vec<Individual> {
        let mut merged = parents;
        merged.extend(children);
        nsga2_survival(merged, n)
    }

    /// State to save in a checkpoint.
    fn state(&self) -> AlgorithmState {
        AlgorithmState::default()
    }

    /// Restores state saved by [`state`](Self::state).
    fn restore(&mut self, _state: AlgorithmState) {}
}

/// `n` points uniform in the box.
pub fn uniform_sample<R: Rng + ?Sized>(
    bounds: &[(f64, f64)],
    n: usize,
    rng: &mut R,
) -> Vec<Vec<f64>> {
    (0..n)
        .map(|_| {
            bounds
                .iter()
                .map(|&(lo, hi)| lo + rng.random::<f64>() * (hi - lo))
                .collect()
        })
        .collect()
}

/// `n` points of a Latin hypercube: each variable's range cut into `n` strata, one point
/// per stratum, strata shuffled independently per variable.
pub fn latin_hypercube<R: Rng + ?Sized>(
    bounds: &[(f64, f64)],
    n: usize,
    rng: &mut R,
) -> Vec<Vec<f64>> {
    let mut points = vec![vec![0.0; bounds.len()]; n];
    for (j, &(lo, hi)) in bounds.iter().enumerate() {
        let mut strata: Vec<usize> = (0..n).collect();
        strata.shuffle(rng);
        for (point, stratum) in points.iter_mut().zip(strata) {
            let unit = (stratum as f64 + rng.random::<f64>()) / n as f64;
            point[j] = lo + unit * (hi - lo);
        }
    }
    points
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::rng::seeded;

    #[test]
    fn latin_hypercube_has_one_point_per_stratum() {
        let pts = latin_hypercube(&[(0.0, 1.0), (-2.0, 2.0)], 10, &mut seeded(1));
        for (j, (lo, hi)) in [(0.0, 1.0), (-2.0, 2.0)].into_iter().enumerate() {
            let mut strata: Vec<usize> = pts
                .iter()
                .map(|p| ((p[j] - lo) / (hi - lo) * 10.0) as usize)
                .collect();
            strata.sort_unstable();
            assert_eq!(strata, (0..10).collect::<Vec<_>>());
        }
    }

    #[test]
    fn configs_round_trip_and_names_resolve() {
        for name in AlgorithmConfig::NAMES {
            let config = AlgorithmConfig::from_name(name).expect("known name");
            assert_eq!(config.name(), name);
            let json = serde_json::to_string(&config).expect("ser");
            assert_eq!(
                serde_json::from_str::<AlgorithmConfig>(&json).expect("de"),
                config
            );
        }
    }
}
