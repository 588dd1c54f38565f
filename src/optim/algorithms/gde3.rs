//! GDE3 as in pymoo 0.6.2 (`GDE3(variant="DE/rand/1/bin", CR=0.5, F=(0, 1))`): Latin
//! hypercube start; per child a uniform `F` in (0, 1) with a small per-coordinate jitter;
//! bounce-back repair against the base vector, then binomial crossover with the target;
//! a child replaces its parent if it dominates it, is dropped if dominated, and otherwise
//! joins the pool, which NSGA-II survival truncates.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::{Algorithm, ControlInfo, GenerationContext, Proposal, latin_hypercube};
use crate::optim::operators::crossover::binomial;
use crate::optim::operators::mutation::de_mutant;
use crate::optim::operators::repair::BoundRepair;
use crate::optim::operators::selection::distinct_donors;
use crate::optim::population::{Individual, individual_dominates};
use crate::optim::survival::nsga2_survival;

/// Parameters of GDE3.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Gde3Config {
    /// Crossover rate.
    pub cr: f64,
    /// `F` is drawn uniformly from `[f_min, f_max)` per child.
    pub f_min: f64,
    /// Upper end of the `F` range.
    pub f_max: f64,
    /// Relative per-coordinate jitter of `F` (pymoo's `gamma`).
    pub jitter: f64,
    /// Bound repair of the mutant.
    pub repair: BoundRepair,
}

impl Default for Gde3Config {
    fn default() -> Self {
        Gde3Config {
            cr: 0.5,
            f_min: 0.0,
            f_max: 1.0,
            jitter: 1e-4,
            repair: BoundRepair::BounceBack,
        }
    }
}

/// GDE3.
pub struct Gde3 {
    config: Gde3Config,
}

impl Gde3 {
    /// GDE3 with `config`.
    pub fn new(config: Gde3Config) -> Gde3 {
        Gde3 { config }
    }
}

/// GDE3's one-to-one rule, shared with MFDE-plus: child `k` competes with parent `k`; the
/// survivors (one or both) are then truncated to `n` by NSGA-II survival.
pub fn one_to_one_survival(
    parents: Vec<Individual>,
    children: Vec<Individual>,
    n: usize,
) -> Vec<Individual> {
    let mut pool = Vec::with_capacity(2 * parents.len());
    for (parent, child) in parents.into_iter().zip(children) {
        if individual_dominates(&child, &parent) {
            pool.push(child);
        } else if individual_dominates(&parent, &child) {
            pool.push(parent);
        } else {
            pool.extend([parent, child]);
        }
    }
    nsga2_survival(pool, n)
}

impl Algorithm for Gde3 {
    fn initial_population(
        &mut self,
        bounds: &[(f64, f64)],
        n: usize,
        rng: &mut ChaCha8Rng,
    ) -> Vec<Vec<f64>> {
        latin_hypercube(bounds, n, rng)
    }

    fn propose(
        &mut self,
        ctx: &GenerationContext<'_>,
        parents: &[Individual],
        rng: &mut ChaCha8Rng,
    ) -> Proposal {
        let c = &self.config;
        let children = (0..parents.len())
            .map(|i| {
                let d = distinct_donors(parents.len(), i, 3, rng);
                let f = c.f_min + rng.random::<f64>() * (c.f_max - c.f_min);
                let jitter: Vec<f64> = (0..ctx.bounds.len())
                    .map(|_| f * (1.0 + c.jitter * (rng.random::<f64>() - 0.5)))
                    .collect();
                let base = &parents[d[0]].x;
                let mut mutant = de_mutant(base, &parents[d[1]].x, &parents[d[2]].x, |j| jitter[j]);
                c.repair.apply(&mut mutant, base, ctx.bounds, rng);
                binomial(&parents[i].x, &mutant, c.cr, rng)
            })
            .collect();
        Proposal {
            children,
            control: ControlInfo::default(),
        }
    }

    fn survive(
        &mut self,
        parents: Vec<Individual>,
        children: Vec<Individual>,
        n: usize,
    ) -> Vec<Individual> {
        one_to_one_survival(parents, children, n)
    }
}
