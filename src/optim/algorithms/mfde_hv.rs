//! MFDE-HV: MFDE's fuzzy-controlled DE with an operator portfolio and SMS-EMOA's
//! hypervolume-contribution survival.
//!
//! Variation: a portfolio of three operators, one drawn per child with probabilities
//! that adapt to the run:
//! - `De`: DE/rand/1/bin with a binary-tournament winner as base vector, whose `F`
//!   is the fuzzy controller's `F` of the generation spread uniformly by ±`f_spread`
//!   per child (as MFDE-plus: the controller's inputs are the generation progress and
//!   the normalised decision-space diversity, so its history columns F, diversity and
//!   memberships mean what they mean for MFDE), with bounce-back repair;
//! - `DePm`: the same, followed by polynomial mutation (probability `1/n` per variable);
//! - `SbxPm`: SBX of two binary-tournament winners (pymoo NSGA-II's mating and SBX
//!   parameters), followed by polynomial mutation.
//!
//! Why tournaments: with the target and uniform mates, nothing but the survival
//! favours the better members, and on ZDT4 the population settles in one basin of the
//! multimodal `g` per variable (often not the global one) before it reaches the front;
//! only polynomial mutation then moves it, one basin every few dozen generations, so
//! 12 of 31 runs were still on a local front at generation 240. The tournaments' mating
//! pressure (as in NSGA-II) reaches the front earlier (see
//! `docs/benchmarks/optimizer.md`).
//!
//! Adaptation (probability matching): after each survival every operator's success
//! rate is the fraction of its children that survived; the shares move by
//! `adapt_rate` towards the rates normalised to sum 1, and no share falls below
//! `share_min`. Problems whose converged variables sit on a bound (ZDT6) favour plain
//! DE, multimodal ones where DE's shrinking differences stall (ZDT4) the mutated and SBX
//! children. The shares are saved in checkpoints and reported in
//! [`ControlInfo::operator_shares`](super::ControlInfo::operator_shares)
//! (`share_de`, `share_de_pm`, `share_sbx_pm` in `history.csv`).
//!
//! Survival: `(mu + mu)`, non-dominated sorting, then the front that does not fit loses
//! its least exclusive hypervolume contributor one at a time, in objectives normalised
//! to that front with the reference point at `1 + reference_offset`
//! ([`hv_survival_selection`]).
//!
//! Defaults: DE as MFDE-plus (CR 0.15, `F` spread ±50 %, bounce-back), polynomial
//! mutation eta 20 and SBX as pymoo's NSGA-II, tournaments, equal initial shares,
//! `adapt_rate` 0.3, `share_min` 0.25 (no operator above a half), reference offset 1
//! (the nadir of the cut front + 1 front range per objective). They were chosen in
//! trials on seeds 1-31 (five, then twenty on ZDT4's reliability; see
//! `docs/benchmarks/optimizer.md`) and checked on the held-out seeds 32-62.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::mfde::MutationFactor;
use super::{Algorithm, AlgorithmState, GenerationContext, Proposal};
use crate::optim::operators::crossover::{SbxParameters, binomial, sbx};
use crate::optim::operators::diversity::DiversityMeasure;
use crate::optim::operators::mutation::{de_mutant, polynomial_mutation};
use crate::optim::operators::repair::BoundRepair;
use crate::optim::operators::selection::{binary_tournament, distinct_donors};
use crate::optim::population::Individual;
use crate::optim::survival::hv_survival_selection;

/// Parameters of MFDE-HV.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MfdeHvConfig {
    /// How the generation's central `F` is set.
    pub mutation_factor: MutationFactor,
    /// The controller's diversity input.
    pub diversity: DiversityMeasure,
    /// Each DE child's `F` is uniform in `[F (1 - spread), F (1 + spread)]`.
    pub f_spread: f64,
    /// DE crossover rate.
    pub cr: f64,
    /// Bound repair of DE children.
    pub repair: BoundRepair,
    /// Polynomial mutation index of `DePm` and `SbxPm` (per-variable probability `1/n`).
    pub pm_eta: f64,
    /// Initial shares of `De`, `DePm` and `SbxPm` (normalised to sum 1).
    pub initial_shares: [f64; 3],
    /// How far the shares move towards the operators' normalised success rates per
    /// generation; 0 keeps them fixed.
    pub adapt_rate: f64,
    /// Smallest share an operator keeps.
    pub share_min: f64,
    /// Reference point of the survival, in objectives normalised to the cut front.
    pub reference_offset: f64,
    /// Mating selection: both SBX parents and the DE base vector are winners of binary
    /// tournaments (dominance, then crowding distance) instead of the target and
    /// uniformly drawn members.
    pub tournament: bool,
}

impl Default for MfdeHvConfig {
    fn default() -> Self {
        MfdeHvConfig {
            mutation_factor: MutationFactor::Fuzzy,
            diversity: DiversityMeasure::Init,
            f_spread: 0.5,
            cr: 0.15,
            repair: BoundRepair::BounceBack,
            pm_eta: 20.0,
            initial_shares: [1.0 / 3.0; 3],
            adapt_rate: 0.3,
            share_min: 0.25,
            reference_offset: 1.0,
            tournament: true,
        }
    }
}

/// Which operator made a child.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Operator {
    De = 0,
    DePm = 1,
    SbxPm = 2,
}

const OPERATORS: [Operator; 3] = [Operator::De, Operator::DePm, Operator::SbxPm];

/// The names of `De`, `DePm` and `SbxPm` in reports (`share_<name>` in `history.csv`).
pub const OPERATOR_NAMES: [&str; 3] = ["de", "de_pm", "sbx_pm"];

/// MFDE-HV.
pub struct MfdeHv {
    config: MfdeHvConfig,
    state: AlgorithmState,
    /// Operators of the last proposal's children, in proposal order.
    made_by: Vec<Operator>,
}

impl MfdeHv {
    /// MFDE-HV with `config` and no history.
    pub fn new(config: MfdeHvConfig) -> MfdeHv {
        MfdeHv {
            config,
            state: AlgorithmState::default(),
            made_by: Vec::new(),
        }
    }

    /// The current shares of `De`, `DePm` and `SbxPm`.
    pub fn shares(&self) -> Vec<f64> {
        self.state
            .operator_shares
            .clone()
            .unwrap_or_else(|| normalised(&self.config.initial_shares))
    }
}

impl MfdeHv {
    /// The DE base vector of target `i` with donors `d`: a tournament winner unless it
    /// is the target or one of the difference vectors (then the donor `d[0]`).
    fn base(&self, i: usize, d: &[usize], parents: &[Individual], rng: &mut ChaCha8Rng) -> usize {
        if !self.config.tournament {
            return d[0];
        }
        let w = binary_tournament(parents, 1, rng)[0];
        if w == i || w == d[1] || w == d[2] {
            d[0]
        } else {
            w
        }
    }
}

fn normalised(shares: &[f64]) -> Vec<f64> {
    let total: f64 = shares.iter().sum();
    shares.iter().map(|s| s / total).collect()
}

/// Probability matching: `shares` moved by `rate` towards the success rates
/// (`survived / made` per operator) normalised to sum 1, then every share raised to at
/// least `min` and all renormalised. An operator that made no child keeps its share's
/// place in the target; nothing changes when no child survived at all.
pub fn adapted_shares(shares: &[f64], success: &[(usize, usize)], rate: f64, min: f64) -> Vec<f64> {
    let rates: Vec<Option<f64>> = success
        .iter()
        .map(|&(survived, made)| (made > 0).then(|| survived as f64 / made as f64))
        .collect();
    let measured: f64 = rates.iter().flatten().sum();
    if measured == 0.0 {
        return shares.to_vec();
    }
    // Operators that made children share the mass of those shares by their rates.
    let mass: f64 = shares
        .iter()
        .zip(&rates)
        .filter_map(|(s, r)| r.map(|_| s))
        .sum();
    let moved: Vec<f64> = shares
        .iter()
        .zip(&rates)
        .map(|(&s, r)| match r {
            Some(r) => s + rate * (mass * r / measured - s),
            None => s,
        })
        .map(|s| s.max(min))
        .collect();
    normalised(&moved)
}

/// The index drawn with probabilities `shares` (summing to 1) from one uniform number.
fn draw(shares: &[f64], u: f64) -> usize {
    let mut acc = 0.0;
    for (k, s) in shares.iter().enumerate() {
        acc += s;
        if u < acc {
            return k;
        }
    }
    shares.len() - 1
}

impl Algorithm for MfdeHv {
    fn propose(
        &mut self,
        ctx: &GenerationContext<'_>,
        parents: &[Individual],
        rng: &mut ChaCha8Rng,
    ) -> Proposal {
        let shares = self.shares();
        let c = &self.config;
        let mut control = c
            .mutation_factor
            .control(c.diversity, ctx, parents, &mut self.state);
        let f = control.mutation_factor.unwrap_or(0.5);
        let prob_var = 1.0 / ctx.bounds.len() as f64;
        self.made_by.clear();
        let mut children = Vec::with_capacity(parents.len());
        for i in 0..parents.len() {
            let d = distinct_donors(parents.len(), i, 3, rng);
            let operator = OPERATORS[draw(&shares, rng.random::<f64>())];
            let mut child = if operator == Operator::SbxPm {
                let (a, b) = if c.tournament {
                    let w = binary_tournament(parents, 2, rng);
                    (w[0], w[1])
                } else {
                    (i, d[0])
                };
                let params = SbxParameters::default();
                sbx(&parents[a].x, &parents[b].x, ctx.bounds, &params, rng).0
            } else {
                let fi = f * (1.0 + c.f_spread * (2.0 * rng.random::<f64>() - 1.0));
                let base = &parents[self.base(i, &d, parents, rng)].x;
                let mutant = de_mutant(base, &parents[d[1]].x, &parents[d[2]].x, |_| fi);
                let mut child = binomial(&parents[i].x, &mutant, c.cr, rng);
                c.repair.apply(&mut child, base, ctx.bounds, rng);
                child
            };
            if operator != Operator::De {
                polynomial_mutation(&mut child, ctx.bounds, c.pm_eta, prob_var, rng);
            }
            self.made_by.push(operator);
            children.push(child);
        }
        control.operator_shares = Some(shares);
        Proposal { children, control }
    }

    fn survive(
        &mut self,
        parents: Vec<Individual>,
        children: Vec<Individual>,
        n: usize,
    ) -> Vec<Individual> {
        let offset = parents.len();
        let mut merged = parents;
        merged.extend(children);
        let selection = hv_survival_selection(&merged, n, self.config.reference_offset);
        let mut success = [(0, 0); 3];
        for &op in &self.made_by {
            success[op as usize].1 += 1;
        }
        for &(i, _) in &selection {
            if let Some(&op) = i.checked_sub(offset).and_then(|k| self.made_by.get(k)) {
                success[op as usize].0 += 1;
            }
        }
        let c = &self.config;
        self.state.operator_shares = Some(adapted_shares(
            &self.shares(),
            &success,
            c.adapt_rate,
            c.share_min,
        ));
        crate::optim::survival::apply_selection(merged, selection)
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
    use crate::optim::driver::{Driver, DriverSettings};
    use crate::optim::problems::Benchmark;
    use crate::optim::rng::seeded;
    use crate::optim::run::{Checkpoint, RunConfig, Runner};

    #[test]
    fn shares_move_towards_the_normalised_success_rates() {
        let third = [1.0 / 3.0; 3];
        // Rates 0.25, 0.25, 0.5 normalise to the target (0.25, 0.25, 0.5).
        let s = adapted_shares(&third, &[(10, 40), (10, 40), (20, 40)], 1.0, 0.0);
        assert!(
            (s[0] - 0.25).abs() < 1e-15 && (s[2] - 0.5).abs() < 1e-15,
            "{s:?}"
        );
        // A partial step, and the floor: an operator whose children all fail keeps
        // `min` (0.1 here, raised, then all renormalised).
        let s = adapted_shares(&[0.2, 0.3, 0.5], &[(0, 20), (0, 30), (25, 50)], 1.0, 0.1);
        assert!((s[0] - 0.1 / 1.2).abs() < 1e-15 && (s[2] - 1.0 / 1.2).abs() < 1e-15);
        let s = adapted_shares(&[0.2, 0.3, 0.5], &[(0, 20), (6, 30), (10, 50)], 0.5, 0.0);
        // Target (0, 0.5, 0.5): half-way is (0.1, 0.4, 0.5).
        assert!(
            (s[0] - 0.1).abs() < 1e-15 && (s[1] - 0.4).abs() < 1e-15,
            "{s:?}"
        );
        // No information: unchanged; no step: unchanged.
        assert_eq!(
            adapted_shares(&[0.2, 0.3, 0.5], &[(0, 20), (0, 30), (0, 50)], 0.5, 0.05),
            vec![0.2, 0.3, 0.5]
        );
        let same = adapted_shares(&[0.25, 0.25, 0.5], &[(1, 20), (5, 30), (9, 50)], 0.0, 0.0);
        assert_eq!(same, vec![0.25, 0.25, 0.5]);
    }

    #[test]
    fn an_operator_that_made_no_child_keeps_its_share() {
        let s = adapted_shares(&[0.2, 0.3, 0.5], &[(4, 40), (0, 0), (0, 60)], 1.0, 0.0);
        // De and SbxPm share their mass 0.7 by their rates (0.1 and 0): 0.7 and 0.
        assert!((s[0] - 0.7).abs() < 1e-15, "{s:?}");
        assert!((s[1] - 0.3).abs() < 1e-15 && s[2] == 0.0, "{s:?}");
    }

    #[test]
    fn draws_follow_the_cumulative_shares() {
        let shares = [0.2, 0.0, 0.8];
        assert_eq!(draw(&shares, 0.0), 0);
        assert_eq!(draw(&shares, 0.1999), 0);
        assert_eq!(draw(&shares, 0.2), 2);
        assert_eq!(draw(&shares, 0.9999999), 2);
    }

    fn parents(bounds: &[(f64, f64)], n: usize) -> Vec<Individual> {
        super::super::latin_hypercube(bounds, n, &mut seeded(8))
            .into_iter()
            .map(|x| {
                let f = vec![x[0], 1.0 - x[0] + x[1]];
                Individual::new(x, Ok(f))
            })
            .collect()
    }

    fn ctx(bounds: &[(f64, f64)]) -> GenerationContext<'_> {
        GenerationContext {
            bounds,
            generation: 0,
            generations: 10,
        }
    }

    #[test]
    fn a_full_share_makes_every_child_with_that_operator() {
        let bounds = vec![(0.0, 1.0); 4];
        let parents = parents(&bounds, 50);
        for (k, expected) in OPERATORS.into_iter().enumerate() {
            let mut initial_shares = [0.0; 3];
            initial_shares[k] = 1.0;
            let config = MfdeHvConfig {
                initial_shares,
                ..MfdeHvConfig::default()
            };
            let mut algorithm = MfdeHv::new(config);
            let proposal = algorithm.propose(&ctx(&bounds), &parents, &mut seeded(2));
            assert_eq!(proposal.children.len(), 50);
            assert!(algorithm.made_by.iter().all(|&op| op == expected));
            assert_eq!(
                proposal.control.operator_shares,
                Some(initial_shares.to_vec()),
                "the shares the children were drawn with are reported"
            );
            let inside = |v: &f64| (0.0..=1.0).contains(v);
            assert!(proposal.children.iter().flatten().all(inside));
        }
    }

    #[test]
    fn the_fuzzy_controller_sets_f_and_reports_its_state() {
        let bounds = vec![(0.0, 1.0); 4];
        let mut algorithm = MfdeHv::new(MfdeHvConfig::default());
        let proposal = algorithm.propose(&ctx(&bounds), &parents(&bounds, 30), &mut seeded(3));
        let fuzzy = proposal.control.fuzzy.expect("fuzzy state");
        assert_eq!(
            proposal.control.mutation_factor,
            Some(fuzzy.mutation_factor)
        );
        // Generation 0: the diversity is D(0) / D(0) = 1.
        assert_eq!(proposal.control.diversity, Some(1.0));
    }

    #[test]
    fn the_base_vector_is_a_tournament_winner_and_never_the_target_or_a_difference() {
        // A chain: member k dominates every member after it, so a binary tournament
        // returns the smaller index of two distinct uniform ones, mean (n - 2) / 3 = 19.3
        // for n = 60 (uniform: 29.5). A winner equal to the target or a difference vector
        // (about 5 % of draws) is replaced by the uniform donor, which lifts the mean a
        // little.
        let n = 60;
        let chain: Vec<Individual> = (0..n)
            .map(|k| Individual::new(vec![0.0], Ok(vec![k as f64, k as f64])))
            .collect();
        let mean_base = |tournament: bool| {
            let algorithm = MfdeHv::new(MfdeHvConfig {
                tournament,
                ..MfdeHvConfig::default()
            });
            let mut rng = seeded(9);
            let draws = 4000;
            let mut total = 0;
            for t in 0..draws {
                let i = t % n;
                let d = distinct_donors(n, i, 3, &mut rng);
                let b = algorithm.base(i, &d, &chain, &mut rng);
                assert!(b != i && b != d[1] && b != d[2], "{b} of {i}, {d:?}");
                total += b;
            }
            total as f64 / draws as f64
        };
        let with = mean_base(true);
        assert!((18.0..22.0).contains(&with), "tournament base mean {with}");
        let without = mean_base(false);
        assert!(
            (27.0..32.0).contains(&without),
            "uniform base mean {without}"
        );
    }

    #[test]
    fn a_plain_de_child_keeps_the_target_outside_the_crossover() {
        // CR = 0: one coordinate from the mutant, the others exactly the target's.
        let bounds = vec![(0.0, 1.0); 6];
        let parents = parents(&bounds, 40);
        let config = MfdeHvConfig {
            initial_shares: [1.0, 0.0, 0.0],
            cr: 0.0,
            ..MfdeHvConfig::default()
        };
        let children = MfdeHv::new(config)
            .propose(&ctx(&bounds), &parents, &mut seeded(4))
            .children;
        for (parent, child) in parents.iter().zip(&children) {
            let same = parent.x.iter().zip(child).filter(|(a, b)| a == b).count();
            assert!(same >= 5, "{} of 6 kept", same);
        }
    }

    #[test]
    fn survival_rewards_the_operator_whose_children_survive() {
        // Parents on a poor line, children: the SBX ones dominate every parent, the DE
        // ones are dominated by every parent.
        let mk = |f: [f64; 2]| Individual::new(vec![0.0], Ok(f.to_vec()));
        let parents: Vec<Individual> = (0..4)
            .map(|k| mk([f64::from(k), 3.0 - f64::from(k)]))
            .map(|mut i| {
                i.evaluation = i.evaluation.map(|f| f.iter().map(|v| v + 1.0).collect());
                i
            })
            .collect();
        let children: Vec<Individual> = (0..4)
            .map(|k| {
                if k % 2 == 0 {
                    mk([f64::from(k) * 0.1, 0.5 - f64::from(k) * 0.1])
                } else {
                    mk([10.0, 10.0 + f64::from(k)])
                }
            })
            .collect();
        let mut algorithm = MfdeHv::new(MfdeHvConfig {
            adapt_rate: 0.1,
            ..MfdeHvConfig::default()
        });
        algorithm.made_by = vec![Operator::SbxPm, Operator::De, Operator::SbxPm, Operator::De];
        let kept = algorithm.survive(parents, children, 4);
        assert_eq!(kept.len(), 4);
        // SbxPm: 2 of 2 survived, De: 0 of 2, DePm made none. De and SbxPm share their
        // mass 2/3 by rates 0 and 1: targets 0 and 2/3, a tenth of the way from 1/3.
        let shares = algorithm.shares();
        assert!((shares[0] - 0.3).abs() < 1e-15, "{shares:?}");
        assert!((shares[1] - 1.0 / 3.0).abs() < 1e-15);
        assert!((shares[2] - 11.0 / 30.0).abs() < 1e-15);
        assert_eq!(algorithm.state().operator_shares, Some(shares));
    }

    fn run_config(generations: usize, threads: usize, problem: &Benchmark) -> RunConfig {
        RunConfig {
            algorithm: AlgorithmConfig::MfdeHv(MfdeHvConfig::default()),
            population_size: 24,
            generations,
            seed: 42,
            hv_reference: Some(problem.hypervolume_reference()),
            derive_hv_reference: false,
            threads,
        }
    }

    use super::super::AlgorithmConfig;

    fn final_population(problem: &Benchmark, config: RunConfig) -> Vec<Individual> {
        let runner = Runner::new(problem, config).expect("valid config");
        to_the_end(runner).population().to_vec()
    }

    fn to_the_end(runner: Runner<'_>) -> Runner<'_> {
        let mut driver = Driver::new(runner, DriverSettings::default());
        driver.run(&mut []).expect("no observer can fail");
        driver.into_runner()
    }

    #[test]
    fn identical_results_for_one_and_four_threads() {
        for name in ["zdt1", "dtlz2"] {
            let problem = Benchmark::by_name(name).expect("benchmark");
            let one = final_population(&problem, run_config(12, 1, &problem));
            let four = final_population(&problem, run_config(12, 4, &problem));
            assert_eq!(one, four, "{name}");
        }
    }

    #[test]
    fn resumed_run_ends_bit_identical() {
        for name in ["zdt4", "dtlz1"] {
            let problem = Benchmark::by_name(name).expect("benchmark");
            let uninterrupted = final_population(&problem, run_config(15, 1, &problem));
            let mut first = Runner::new(&problem, run_config(15, 1, &problem)).expect("valid");
            for _ in 0..6 {
                first.step();
            }
            let json = serde_json::to_string(&first.checkpoint()).expect("serialise");
            drop(first);
            let checkpoint: Checkpoint = serde_json::from_str(&json).expect("parse");
            assert!(checkpoint.algorithm.operator_shares.is_some());
            let resumed = to_the_end(Runner::resume(&problem, checkpoint).expect("resume"));
            assert_eq!(resumed.population(), uninterrupted.as_slice(), "{name}");
        }
    }
}
