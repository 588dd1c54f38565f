//! NSGA-II as in pymoo 0.6.2's defaults: binary tournament (dominance, then crowding),
//! SBX (eta 15, probability 0.9, per-variable 0.5, swap 0.5), polynomial mutation (eta 20,
//! applied to an individual with probability 0.9, per variable `min(0.5, 1/n)`), exact
//! duplicates removed and re-mated, NSGA-II survival.

use std::collections::HashSet;

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::{Algorithm, ControlInfo, GenerationContext, Proposal};
use crate::optim::operators::crossover::{SbxParameters, sbx};
use crate::optim::operators::mutation::polynomial_mutation;
use crate::optim::operators::selection::binary_tournament;
use crate::optim::population::Individual;

/// Parameters of NSGA-II.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Nsga2Config {
    /// Simulated binary crossover.
    pub sbx: SbxParameters,
    /// Polynomial mutation distribution index.
    pub pm_eta: f64,
    /// Probability that an offspring is mutated at all.
    pub pm_prob: f64,
    /// Per-variable mutation probability; `None` means `min(0.5, 1/n)`.
    pub pm_prob_var: Option<f64>,
}

impl Default for Nsga2Config {
    fn default() -> Self {
        Nsga2Config {
            sbx: SbxParameters::default(),
            pm_eta: 20.0,
            pm_prob: 0.9,
            pm_prob_var: None,
        }
    }
}

/// pymoo gives up filling the offspring with new (non-duplicate) children after this many
/// mating rounds.
const MAX_MATING_ROUNDS: usize = 100;

/// NSGA-II.
pub struct Nsga2 {
    config: Nsga2Config,
}

impl Nsga2 {
    /// NSGA-II with `config`.
    pub fn new(config: Nsga2Config) -> Nsga2 {
        Nsga2 { config }
    }

    fn mate(
        &self,
        ctx: &GenerationContext<'_>,
        parents: &[Individual],
        n: usize,
        rng: &mut ChaCha8Rng,
    ) -> Vec<Vec<f64>> {
        let prob_var = self
            .config
            .pm_prob_var
            .unwrap_or((1.0 / ctx.bounds.len() as f64).min(0.5));
        let winners = binary_tournament(parents, 2 * n.div_ceil(2), rng);
        let mut children = Vec::with_capacity(winners.len());
        for pair in winners.chunks_exact(2) {
            let (c1, c2) = sbx(
                &parents[pair[0]].x,
                &parents[pair[1]].x,
                ctx.bounds,
                &self.config.sbx,
                rng,
            );
            children.extend([c1, c2]);
        }
        for child in &mut children {
            if rng.random::<f64>() <= self.config.pm_prob {
                polynomial_mutation(child, ctx.bounds, self.config.pm_eta, prob_var, rng);
            }
        }
        children
    }
}

fn key(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

impl Algorithm for Nsga2 {
    fn propose(
        &mut self,
        ctx: &GenerationContext<'_>,
        parents: &[Individual],
        rng: &mut ChaCha8Rng,
    ) -> Proposal {
        let n = parents.len();
        let mut seen: HashSet<Vec<u64>> = parents.iter().map(|p| key(&p.x)).collect();
        let mut children = Vec::with_capacity(n);
        for _ in 0..MAX_MATING_ROUNDS {
            for child in self.mate(ctx, parents, n - children.len(), rng) {
                if children.len() < n && seen.insert(key(&child)) {
                    children.push(child);
                }
            }
            if children.len() == n {
                break;
            }
        }
        Proposal {
            children,
            control: ControlInfo::default(),
        }
    }
}
