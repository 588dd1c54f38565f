//! Faithful MFDE (MODEL.md §5): DE/best-of-front/1/bin with a mutation factor set once per
//! generation by the fuzzy controller, bound repair, and NSGA-II survival.

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::{Algorithm, AlgorithmState, ControlInfo, GenerationContext, Proposal};
use crate::optim::fuzzy;
use crate::optim::operators::crossover::binomial;
use crate::optim::operators::diversity::{DiversityMeasure, mean_distance_to_centroid};
use crate::optim::operators::mutation::de_mutant;
use crate::optim::operators::repair::BoundRepair;
use crate::optim::operators::selection::{best_of_front, distinct_donors};
use crate::optim::population::{Individual, first_front_indices};

/// How the mutation factor `F` is set each generation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MutationFactor {
    /// The fuzzy controller of [`crate::optim::fuzzy`] (MODEL.md default).
    #[default]
    Fuzzy,
    /// A constant.
    Fixed(f64),
    /// Linear from `from` at the first generation to `to` at `G_max`.
    LinearDecreasing {
        /// `F` at generation 0.
        from: f64,
        /// `F` at generation `G_max`.
        to: f64,
    },
}

impl MutationFactor {
    /// `F` for this generation, with the diversity it used and the controller state.
    /// `D(0)` is measured on the first call and kept in `state`.
    pub fn control(
        self,
        measure: DiversityMeasure,
        ctx: &GenerationContext<'_>,
        parents: &[Individual],
        state: &mut AlgorithmState,
    ) -> ControlInfo {
        let xs: Vec<&[f64]> = parents.iter().map(|p| p.x.as_slice()).collect();
        let distance = mean_distance_to_centroid(&xs, ctx.bounds);
        let initial = *state.initial_diversity.get_or_insert(distance);
        let diversity = measure.normalise(distance, initial, ctx.bounds.len());
        let progress = ctx.generation as f64 / ctx.generations.max(1) as f64;
        let (f, fuzzy) = match self {
            MutationFactor::Fuzzy => {
                let s = fuzzy::infer(progress, diversity);
                (s.mutation_factor, Some(s))
            }
            MutationFactor::Fixed(f) => (f, None),
            MutationFactor::LinearDecreasing { from, to } => (from + (to - from) * progress, None),
        };
        ControlInfo {
            mutation_factor: Some(f),
            fuzzy,
            diversity: Some(diversity),
            operator_shares: None,
        }
    }
}

/// Parameters of faithful MFDE.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MfdeConfig {
    /// How `F` is set.
    pub mutation_factor: MutationFactor,
    /// The controller's diversity input.
    pub diversity: DiversityMeasure,
    /// Crossover rate.
    pub cr: f64,
    /// Bound repair rule.
    pub repair: BoundRepair,
}

impl Default for MfdeConfig {
    fn default() -> Self {
        MfdeConfig {
            mutation_factor: MutationFactor::Fuzzy,
            diversity: DiversityMeasure::Init,
            cr: 0.9,
            repair: BoundRepair::Midpoint,
        }
    }
}

/// Faithful MFDE.
pub struct Mfde {
    config: MfdeConfig,
    state: AlgorithmState,
}

impl Mfde {
    /// MFDE with `config` and no history.
    pub fn new(config: MfdeConfig) -> Mfde {
        Mfde {
            config,
            state: AlgorithmState::default(),
        }
    }
}

impl Algorithm for Mfde {
    fn propose(
        &mut self,
        ctx: &GenerationContext<'_>,
        parents: &[Individual],
        rng: &mut ChaCha8Rng,
    ) -> Proposal {
        let control = self.config.mutation_factor.control(
            self.config.diversity,
            ctx,
            parents,
            &mut self.state,
        );
        let f = control.mutation_factor.unwrap_or(0.5);
        let front = first_front_indices(parents);
        let children = (0..parents.len())
            .map(|i| {
                let base = &parents[best_of_front(&front, rng)].x;
                let donors = distinct_donors(parents.len(), i, 2, rng);
                let mutant = de_mutant(base, &parents[donors[0]].x, &parents[donors[1]].x, |_| f);
                let mut child = binomial(&parents[i].x, &mutant, self.config.cr, rng);
                self.config.repair.apply(&mut child, base, ctx.bounds, rng);
                child
            })
            .collect();
        Proposal { children, control }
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
    use crate::optim::algorithms::uniform_sample;
    use crate::optim::rng::seeded;

    fn population(points: Vec<Vec<f64>>) -> Vec<Individual> {
        points
            .into_iter()
            .map(|x| Individual::new(x, Ok(vec![0.0])))
            .collect()
    }

    fn ctx(bounds: &[(f64, f64)], generation: usize) -> GenerationContext<'_> {
        GenerationContext {
            bounds,
            generation,
            generations: 100,
        }
    }

    #[test]
    fn first_fuzzy_generation_sees_full_diversity() {
        let bounds = vec![(0.0, 1.0); 5];
        let parents = population(uniform_sample(&bounds, 20, &mut seeded(1)));
        let mut state = AlgorithmState::default();
        let info = MutationFactor::Fuzzy.control(
            DiversityMeasure::Init,
            &ctx(&bounds, 0),
            &parents,
            &mut state,
        );
        assert_eq!(info.diversity, Some(1.0));
        // gen = 0, div = 1: only (Low, High) -> Very High fires; centroid of (0.75, 1, 1).
        assert!((info.mutation_factor.expect("F") - 0.9166667).abs() < 1e-6);
        assert!(state.initial_diversity.is_some_and(|d| d > 0.0));
    }

    #[test]
    fn collapsed_population_lowers_diversity_against_d0() {
        let bounds = vec![(0.0, 1.0); 3];
        let mut state = AlgorithmState {
            initial_diversity: Some(0.4),
            ..AlgorithmState::default()
        };
        let parents = population(vec![vec![0.5; 3]; 10]);
        let info = MutationFactor::Fuzzy.control(
            DiversityMeasure::Init,
            &ctx(&bounds, 50),
            &parents,
            &mut state,
        );
        assert_eq!(info.diversity, Some(0.0));
        let diag = MutationFactor::Fixed(0.3).control(
            DiversityMeasure::Diag,
            &ctx(&bounds, 50),
            &parents,
            &mut state,
        );
        assert_eq!(
            (diag.mutation_factor, diag.diversity, diag.fuzzy),
            (Some(0.3), Some(0.0), None)
        );
    }

    #[test]
    fn linear_decreasing_factor_interpolates_over_the_run() {
        let bounds = vec![(0.0, 1.0)];
        let parents = population(vec![vec![0.1], vec![0.9]]);
        let mode = MutationFactor::LinearDecreasing { from: 0.9, to: 0.1 };
        let at = |g| {
            mode.control(
                DiversityMeasure::Init,
                &ctx(&bounds, g),
                &parents,
                &mut AlgorithmState::default(),
            )
        };
        assert_eq!(at(0).mutation_factor, Some(0.9));
        assert!((at(50).mutation_factor.expect("F") - 0.5).abs() < 1e-12);
    }

    #[test]
    fn children_stay_in_bounds_and_differ_from_their_targets() {
        let bounds = vec![(-1.0, 1.0); 6];
        let mut rng = seeded(3);
        let mut parents = population(uniform_sample(&bounds, 12, &mut rng));
        parents.iter_mut().for_each(|p| p.rank = 0);
        let mut mfde = Mfde::new(MfdeConfig {
            mutation_factor: MutationFactor::Fixed(2.0),
            ..MfdeConfig::default()
        });
        let proposal = mfde.propose(&ctx(&bounds, 0), &parents, &mut rng);
        assert_eq!(proposal.children.len(), 12);
        for (child, parent) in proposal.children.iter().zip(&parents) {
            assert!(child.iter().all(|v| (-1.0..=1.0).contains(v)), "{child:?}");
            assert_ne!(
                child, &parent.x,
                "j_rand forces at least one mutant coordinate"
            );
        }
    }
}
