//! MFDE-plus, this project's improved MFDE. Faithful MFDE pulls every child towards the
//! first front with one `F` per generation; on ZDT-like problems that loses spread and
//! stalls on multimodal landscapes (MODEL.md §6). MFDE-plus keeps the fuzzy controller but
//! (1) builds on a random base vector (DE/rand/1), (2) spreads `F` per child uniformly
//! around the fuzzy `F` (±50 %), (3) uses a low crossover rate (0.15), which suits
//! near-separable problems and keeps children close to their targets, with bounce-back
//! repair, (4) makes a fifth of the children by SBX with a random mate instead, whose
//! jumps between basins DE's shrinking differences cannot make (ZDT4), and (5) adds
//! polynomial mutation (eta 40, 1/n) to every child to escape local fronts (ZDT4, DTLZ1).
//! Survival stays NSGA-II on the merged set; GDE3's one-to-one rule is an option.
//! Defaults were chosen with `examples/algorithm_comparison.rs` on seeds 1-31 against
//! pymoo's NSGA-II medians and checked on the held-out seeds 32-62.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::gde3::one_to_one_survival;
use super::{Algorithm, AlgorithmState, GenerationContext, Proposal};
use crate::optim::operators::crossover::{SbxParameters, binomial, sbx};
use crate::optim::operators::diversity::DiversityMeasure;
use crate::optim::operators::mutation::{de_mutant, polynomial_mutation};
use crate::optim::operators::repair::BoundRepair;
use crate::optim::operators::selection::{best_of_front, distinct_donors};
use crate::optim::population::{Individual, first_front_indices};
use crate::optim::survival::nsga2_survival;

use super::mfde::MutationFactor;

/// Where the DE mutant starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BaseVector {
    /// A random individual (DE/rand/1).
    Rand,
    /// A uniform member of the first front (as faithful MFDE).
    BestOfFront,
}

/// How the next parents are chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SurvivalRule {
    /// NSGA-II survival of parents and children merged.
    Merged,
    /// GDE3's child-versus-parent rule, then NSGA-II truncation.
    OneToOne,
}

/// Parameters of MFDE-plus.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MfdePlusConfig {
    /// How the generation's central `F` is set.
    pub mutation_factor: MutationFactor,
    /// The controller's diversity input.
    pub diversity: DiversityMeasure,
    /// Each child's `F` is uniform in `[F (1 - spread), F (1 + spread)]`.
    pub f_spread: f64,
    /// Crossover rate.
    pub cr: f64,
    /// Base vector of the mutant.
    pub base: BaseVector,
    /// Bound repair rule.
    pub repair: BoundRepair,
    /// Polynomial mutation index (per-variable probability `1/n`); `None` disables it.
    pub pm_eta: Option<f64>,
    /// Survival rule.
    pub survival: SurvivalRule,
    /// Share of children made by SBX (pymoo's NSGA-II defaults) of the target with a
    /// random mate instead of by DE; polynomial mutation follows either way.
    pub sbx_share: f64,
}

impl Default for MfdePlusConfig {
    fn default() -> Self {
        MfdePlusConfig {
            mutation_factor: MutationFactor::Fuzzy,
            diversity: DiversityMeasure::Init,
            f_spread: 0.5,
            cr: 0.15,
            base: BaseVector::Rand,
            repair: BoundRepair::BounceBack,
            pm_eta: Some(40.0),
            survival: SurvivalRule::Merged,
            sbx_share: 0.2,
        }
    }
}

/// MFDE-plus.
pub struct MfdePlus {
    config: MfdePlusConfig,
    state: AlgorithmState,
}

impl MfdePlus {
    /// MFDE-plus with `config` and no history.
    pub fn new(config: MfdePlusConfig) -> MfdePlus {
        MfdePlus {
            config,
            state: AlgorithmState::default(),
        }
    }
}

impl Algorithm for MfdePlus {
    fn propose(
        &mut self,
        ctx: &GenerationContext<'_>,
        parents: &[Individual],
        rng: &mut ChaCha8Rng,
    ) -> Proposal {
        let c = &self.config;
        let control = c
            .mutation_factor
            .control(c.diversity, ctx, parents, &mut self.state);
        let f = control.mutation_factor.unwrap_or(0.5);
        let front = first_front_indices(parents);
        let prob_var = 1.0 / ctx.bounds.len() as f64;
        let children = (0..parents.len())
            .map(|i| {
                let d = distinct_donors(parents.len(), i, 3, rng);
                let mut child = if rng.random::<f64>() < c.sbx_share {
                    let mate = &parents[d[0]].x;
                    sbx(
                        &parents[i].x,
                        mate,
                        ctx.bounds,
                        &SbxParameters::default(),
                        rng,
                    )
                    .0
                } else {
                    let base_index = match c.base {
                        BaseVector::Rand => d[0],
                        BaseVector::BestOfFront => best_of_front(&front, rng),
                    };
                    let fi = f * (1.0 + c.f_spread * (2.0 * rng.random::<f64>() - 1.0));
                    let base = &parents[base_index].x;
                    let mutant = de_mutant(base, &parents[d[1]].x, &parents[d[2]].x, |_| fi);
                    let mut child = binomial(&parents[i].x, &mutant, c.cr, rng);
                    c.repair.apply(&mut child, base, ctx.bounds, rng);
                    child
                };
                if let Some(eta) = c.pm_eta {
                    polynomial_mutation(&mut child, ctx.bounds, eta, prob_var, rng);
                }
                child
            })
            .collect();
        Proposal { children, control }
    }

    fn survive(
        &mut self,
        parents: Vec<Individual>,
        children: Vec<Individual>,
        n: usize,
    ) -> Vec<Individual> {
        match self.config.survival {
            SurvivalRule::OneToOne => one_to_one_survival(parents, children, n),
            SurvivalRule::Merged => {
                let mut merged = parents;
                merged.extend(children);
                nsga2_survival(merged, n)
            }
        }
    }

    fn state(&self) -> AlgorithmState {
        self.state.clone()
    }

    fn restore(&mut self, state: AlgorithmState) {
        self.state = state;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::rng::seeded;

    /// How many of 200 children (no polynomial mutation, `F` = 0.5) equal their target.
    fn unchanged_children(sbx_share: f64) -> usize {
        let bounds = vec![(0.0, 1.0); 4];
        let mut rng = seeded(8);
        let parents: Vec<Individual> = super::super::latin_hypercube(&bounds, 200, &mut rng)
            .into_iter()
            .map(|x| {
                let f = vec![x[0], 1.0 - x[0] + x[1]];
                Individual::new(x, Ok(f))
            })
            .collect();
        let ctx = GenerationContext {
            bounds: &bounds,
            generation: 0,
            generations: 10,
        };
        let config = MfdePlusConfig {
            mutation_factor: MutationFactor::Fixed(0.5),
            sbx_share,
            pm_eta: None,
            ..MfdePlusConfig::default()
        };
        let children = MfdePlus::new(config)
            .propose(&ctx, &parents, &mut rng)
            .children;
        assert!(children.iter().flatten().all(|v| (0.0..=1.0).contains(v)));
        parents
            .iter()
            .zip(&children)
            .filter(|(p, c)| &p.x == *c)
            .count()
    }

    #[test]
    fn sbx_share_sets_which_operator_makes_the_children() {
        // A DE child always takes its forced coordinate from the mutant; an SBX child is
        // its target with probability 0.1 + 0.9 * 0.5^4 = 0.156 (31 of 200).
        assert_eq!(unchanged_children(0.0), 0);
        let unchanged = unchanged_children(1.0);
        assert!(
            (15..50).contains(&unchanged),
            "{unchanged} of 200 unchanged"
        );
    }
}
