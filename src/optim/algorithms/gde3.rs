//! GDE3 as in pymoo 0.6.2 (`GDE3(variant="DE/rand/1/bin", CR=0.5, F=(0, 1))`): Latin
//! hypercube start; per child a uniform `F` in (0, 1) with a small per-coordinate jitter;
//! bounce-back repair against the base vector, then pymoo's binomial crossover with the
//! target (a coordinate is forced from the mutant only when none was drawn); a child
//! replaces its parent if it dominates it, is dropped if dominated, and otherwise joins
//! the pool, which NSGA-II survival truncates. With constraints "dominates" is Deb's
//! constrained dominance ([`crate::optim::population::constrained_dominance`]).

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::{Algorithm, ControlInfo, GenerationContext, Proposal, latin_hypercube};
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

/// pymoo's binomial crossover (`mut_binomial(..., at_least_once=True)`): each coordinate
/// comes from the mutant with probability `cr`, and one uniform coordinate is forced only
/// when none did. Classic DE always forces its `j_rand`, which raises the rate to about
/// `cr + (1 - cr) / n`: at `cr = 0.5` on the 7-variable DTLZ1 that is 0.57 instead of
/// 0.50, enough to make GDE3 converge much worse than pymoo's.
fn binomial_at_least_once(
    target: &[f64],
    mutant: &[f64],
    cr: f64,
    rng: &mut ChaCha8Rng,
) -> Vec<f64> {
    let mut from_mutant: Vec<bool> = (0..target.len())
        .map(|_| rng.random::<f64>() < cr)
        .collect();
    if !from_mutant.contains(&true) {
        from_mutant[rng.random_range(0..target.len())] = true;
    }
    from_mutant
        .iter()
        .zip(target.iter().zip(mutant))
        .map(|(&take, (&t, &m))| if take { m } else { t })
        .collect()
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
                binomial_at_least_once(&parents[i].x, &mutant, c.cr, rng)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::rng::seeded;

    use crate::optim::population::tests::{constrained, failed};

    /// The objectives and violations the one-to-one rule keeps of parent and child.
    fn kept(parent: Individual, child: Individual) -> Vec<(Option<Vec<f64>>, f64)> {
        one_to_one_survival(vec![parent], vec![child], 2)
            .iter()
            .map(|i| (i.objectives().map(<[f64]>::to_vec), i.violation))
            .collect()
    }

    #[test]
    fn one_to_one_selection_follows_the_feasibility_rules() {
        let feasible = || constrained(&[5.0, 5.0], &[-1.0]);
        let slightly = || constrained(&[1.0, 1.0], &[0.1]);
        let badly = || constrained(&[0.0, 0.0], &[0.7]);
        // A feasible child replaces an infeasible parent with better objectives, and an
        // infeasible child never replaces a feasible parent.
        assert_eq!(kept(slightly(), feasible()), [(Some(vec![5.0, 5.0]), 0.0)]);
        assert_eq!(kept(feasible(), slightly()), [(Some(vec![5.0, 5.0]), 0.0)]);
        // Of two infeasible ones the less violating survives alone.
        assert_eq!(kept(badly(), slightly()), [(Some(vec![1.0, 1.0]), 0.1)]);
        assert_eq!(kept(slightly(), badly()), [(Some(vec![1.0, 1.0]), 0.1)]);
        // Equal violation: dominance decides, and a non-dominated pair both stay.
        let a = constrained(&[1.0, 2.0], &[0.1]);
        let b = constrained(&[2.0, 1.0], &[0.1]);
        let c = constrained(&[2.0, 3.0], &[0.1]);
        assert_eq!(kept(c.clone(), a.clone()), [(Some(vec![1.0, 2.0]), 0.1)]);
        assert_eq!(kept(a, b).len(), 2);
        // A failed child is dropped even against an infeasible parent; a failed parent
        // is replaced.
        assert_eq!(kept(badly(), failed()), [(Some(vec![0.0, 0.0]), 0.7)]);
        assert_eq!(kept(failed(), c), [(Some(vec![2.0, 3.0]), 0.1)]);
    }

    /// Share of coordinates taken from the mutant over many crossovers of 7 variables.
    fn mutant_share(cr: f64) -> f64 {
        let mut rng = seeded(21);
        let (target, mutant) = ([0.0; 7], [1.0; 7]);
        let draws = 20_000;
        let taken: f64 = (0..draws)
            .map(|_| {
                binomial_at_least_once(&target, &mutant, cr, &mut rng)
                    .iter()
                    .sum::<f64>()
            })
            .sum();
        taken / (draws * 7) as f64
    }

    #[test]
    fn pymoo_crossover_keeps_the_rate_at_cr_where_classic_de_raises_it() {
        // pymoo: 0.5 + 0.5^7 / 7 = 0.501; an always-forced j_rand would give 0.571.
        let share = mutant_share(0.5);
        assert!((0.49..0.512).contains(&share), "mutant share {share}");
    }

    #[test]
    fn pymoo_crossover_with_zero_cr_takes_exactly_one_coordinate() {
        let mut rng = seeded(3);
        for _ in 0..200 {
            let child = binomial_at_least_once(&[0.0; 5], &[1.0; 5], 0.0, &mut rng);
            assert_eq!(child.iter().sum::<f64>(), 1.0);
        }
    }

    #[test]
    fn pymoo_crossover_with_full_cr_is_the_mutant() {
        let child = binomial_at_least_once(&[0.0; 3], &[1.0, 2.0, 3.0], 1.0, &mut seeded(1));
        assert_eq!(child, vec![1.0, 2.0, 3.0]);
    }
}
