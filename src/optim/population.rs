//! Individuals and populations as the algorithms and the survival step see them, and
//! the one order between two individuals every comparison uses:
//! [`constrained_dominance`], Deb's feasibility rules.

use std::cmp::Ordering;

use serde::{Deserialize, Serialize};

use super::problem::{EvalError, Evaluation};

/// One evaluated decision vector.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Individual {
    /// Decision vector, inside the problem's bounds.
    pub x: Vec<f64>,
    /// Objective values (all finite), or why the evaluation failed.
    pub evaluation: Result<Vec<f64>, EvalError>,
    /// Constraint values `g_j` (all finite; feasible when every `g_j <= 0`); empty for an
    /// unconstrained problem or a failed evaluation. Left out of the JSON when empty, so
    /// unconstrained checkpoints are as before.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub constraints: Vec<f64>,
    /// Total constraint violation `sum_j max(0, g_j)`; 0 when feasible (and left out of
    /// the JSON then).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub violation: f64,
    /// Non-domination rank from the last survival (0 = first front); failures are last.
    pub rank: usize,
    /// Crowding distance from the last survival; infinite at the ends of a front.
    #[serde(with = "extended_f64")]
    pub crowding: f64,
}

impl Individual {
    /// A freshly evaluated individual of an unconstrained problem, not yet ranked.
    pub fn new(x: Vec<f64>, evaluation: Result<Vec<f64>, EvalError>) -> Individual {
        Individual {
            x,
            evaluation,
            constraints: Vec::new(),
            violation: 0.0,
            rank: usize::MAX,
            crowding: 0.0,
        }
    }

    /// A freshly evaluated individual with its constraint values, not yet ranked.
    pub fn evaluated(x: Vec<f64>, evaluation: Result<Evaluation, EvalError>) -> Individual {
        match evaluation {
            Ok(Evaluation {
                objectives,
                constraints,
            }) => Individual {
                violation: total_violation(&constraints),
                constraints,
                ..Individual::new(x, Ok(objectives))
            },
            Err(e) => Individual::new(x, Err(e)),
        }
    }

    /// The objectives if the evaluation succeeded.
    pub fn objectives(&self) -> Option<&[f64]> {
        self.evaluation.as_deref().ok()
    }

    /// Evaluated successfully and no constraint violated.
    pub fn is_feasible(&self) -> bool {
        self.evaluation.is_ok() && self.violation == 0.0
    }
}

fn is_zero(value: &f64) -> bool {
    *value == 0.0
}

/// `sum_j max(0, g_j)`, summed in order (so it is the same on every thread).
pub fn total_violation(constraints: &[f64]) -> f64 {
    constraints.iter().fold(0.0, |total, g| total + g.max(0.0))
}

/// Pareto dominance for minimisation: `a` is nowhere worse and somewhere better.
pub fn dominates(a: &[f64], b: &[f64]) -> bool {
    let mut strictly_better = false;
    for (x, y) in a.iter().zip(b) {
        if x > y {
            return false;
        }
        strictly_better |= x < y;
    }
    strictly_better
}

/// Which of `a` and `b` dominates the other, in one pass over the objectives.
pub fn dominance(a: &[f64], b: &[f64]) -> Ordering {
    let (mut a_better, mut b_better) = (false, false);
    for (x, y) in a.iter().zip(b) {
        a_better |= x < y;
        b_better |= y < x;
        if a_better && b_better {
            return Ordering::Equal;
        }
    }
    match (a_better, b_better) {
        (true, false) => Ordering::Less,
        (false, true) => Ordering::Greater,
        _ => Ordering::Equal,
    }
}

/// Deb's feasibility rules (constrained domination), the order every survival, selection
/// and choice of a best member uses. `Less` means `a` is better (constrain-dominates
/// `b`), `Greater` that `b` is, `Equal` that neither is:
/// 1. a failed evaluation is worse than any success, and two failures are equal;
/// 2. the smaller total violation wins, so a feasible design (violation 0) beats any
///    infeasible one and of two infeasible ones the less violating wins;
/// 3. at equal violation (both feasible, or both infeasible by exactly as much) Pareto
///    dominance of the objectives decides, as in pymoo's `Dominator.get_relation`
///    (Deb 2002 leaves such a pair mutually non-dominated).
///
/// Without constraints every violation is 0 and this is plain Pareto dominance with
/// failures last.
pub fn constrained_dominance(a: &Individual, b: &Individual) -> Ordering {
    match (a.objectives(), b.objectives()) {
        (Some(fa), Some(fb)) => {
            if a.violation < b.violation {
                Ordering::Less
            } else if b.violation < a.violation {
                Ordering::Greater
            } else {
                dominance(fa, fb)
            }
        }
        (Some(_), None) => Ordering::Less,
        (None, Some(_)) => Ordering::Greater,
        (None, None) => Ordering::Equal,
    }
}

/// `a` constrain-dominates `b` ([`constrained_dominance`]).
pub fn individual_dominates(a: &Individual, b: &Individual) -> bool {
    constrained_dominance(a, b) == Ordering::Less
}

/// The feasible members of the first front (rank 0): the reported front. Empty when no
/// member is feasible (see [`feasibility`] for the best of such a population).
pub fn first_front(population: &[Individual]) -> impl Iterator<Item = &Individual> {
    population.iter().filter(|i| i.rank == 0 && i.is_feasible())
}

/// Whether a population holds a feasible design, and its best member if not.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Feasibility<'a> {
    /// At least one member is feasible.
    Feasible,
    /// Every success violates a constraint: the least violating member (the first of
    /// equals).
    Infeasible(&'a Individual),
    /// No evaluation succeeded.
    NoneEvaluated,
}

/// Whether `population` holds a feasible member, else its least violating one.
pub fn feasibility(population: &[Individual]) -> Feasibility<'_> {
    let mut least: Option<&Individual> = None;
    for individual in population.iter().filter(|i| i.objectives().is_some()) {
        if individual.violation == 0.0 {
            return Feasibility::Feasible;
        }
        if least.is_none_or(|l| individual.violation < l.violation) {
            least = Some(individual);
        }
    }
    least.map_or(Feasibility::NoneEvaluated, Feasibility::Infeasible)
}

fn is_in_first_front(individual: &Individual) -> bool {
    individual.rank == 0 && individual.objectives().is_some()
}

/// Indices of the first front (rank 0) of a ranked population, the best members by
/// [`constrained_dominance`]: the feasible non-dominated ones, or when none is feasible
/// the least violating ones. All indices when every evaluation failed, so that a base
/// vector always exists.
pub fn first_front_indices(population: &[Individual]) -> Vec<usize> {
    let front: Vec<usize> = (0..population.len())
        .filter(|&i| is_in_first_front(&population[i]))
        .collect();
    if front.is_empty() {
        (0..population.len()).collect()
    } else {
        front
    }
}

/// JSON has no infinities: crowding distances are written as numbers or as `"inf"`.
mod extended_f64 {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(value: &f64, serializer: S) -> Result<S::Ok, S::Error> {
        if value.is_finite() {
            serializer.serialize_f64(*value)
        } else {
            serializer.serialize_str("inf")
        }
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Repr {
        Number(f64),
        Text(String),
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
        match Repr::deserialize(deserializer)? {
            Repr::Number(v) => Ok(v),
            Repr::Text(t) if t == "inf" => Ok(f64::INFINITY),
            Repr::Text(t) => Err(serde::de::Error::custom(format!(
                "expected a number or \"inf\" for a crowding distance, found {t:?}"
            ))),
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    #[test]
    fn dominance_needs_one_strict_improvement() {
        assert!(dominates(&[1.0, 2.0], &[1.0, 3.0]));
        assert!(!dominates(&[1.0, 2.0], &[1.0, 2.0]));
        assert!(!dominates(&[0.0, 3.0], &[1.0, 2.0]));
        use std::cmp::Ordering::*;
        assert_eq!(dominance(&[1.0, 2.0], &[1.0, 3.0]), Less);
        assert_eq!(dominance(&[1.0, 3.0], &[1.0, 2.0]), Greater);
        assert_eq!(dominance(&[0.0, 3.0], &[1.0, 2.0]), Equal);
        assert_eq!(dominance(&[1.0, 2.0], &[1.0, 2.0]), Equal);
    }

    /// An evaluated individual with objectives `f` and constraint values `g`.
    pub(crate) fn constrained(f: &[f64], g: &[f64]) -> Individual {
        Individual::evaluated(
            vec![0.0],
            Ok(Evaluation {
                objectives: f.to_vec(),
                constraints: g.to_vec(),
            }),
        )
    }

    pub(crate) fn failed() -> Individual {
        Individual::new(
            vec![0.0],
            Err(EvalError {
                message: "failed".into(),
            }),
        )
    }

    #[test]
    fn feasibility_rules_order_feasible_infeasible_and_failed() {
        use Ordering::*;
        let feasible = constrained(&[5.0, 5.0], &[-1.0, 0.0]);
        let slightly = constrained(&[0.0, 0.0], &[0.1, -3.0]);
        let badly = constrained(&[-1.0, -1.0], &[0.2, 0.3]);
        assert_eq!((feasible.violation, slightly.violation), (0.0, 0.1));
        assert!((badly.violation - 0.5).abs() < 1e-15);
        // A feasible design beats an infeasible one whose objectives dominate it.
        assert_eq!(constrained_dominance(&feasible, &slightly), Less);
        assert_eq!(constrained_dominance(&slightly, &feasible), Greater);
        // Of two infeasible ones the smaller violation wins, whatever the objectives.
        assert_eq!(constrained_dominance(&slightly, &badly), Less);
        assert!(individual_dominates(&slightly, &badly));
        assert!(!individual_dominates(&badly, &slightly));
        // A failure is worse than an infeasible design; two failures tie.
        assert_eq!(constrained_dominance(&badly, &failed()), Less);
        assert_eq!(constrained_dominance(&failed(), &badly), Greater);
        assert_eq!(constrained_dominance(&failed(), &failed()), Equal);
        assert!(!failed().is_feasible() && feasible.is_feasible() && !badly.is_feasible());
    }

    #[test]
    fn equal_violation_falls_back_to_pareto_dominance() {
        use Ordering::*;
        // Both infeasible by exactly 0.5 (different constraints violated).
        let a = constrained(&[1.0, 1.0], &[0.5, -1.0]);
        let b = constrained(&[1.0, 2.0], &[-1.0, 0.5]);
        let c = constrained(&[0.0, 3.0], &[0.25, 0.25]);
        assert_eq!(a.violation, b.violation);
        assert_eq!(constrained_dominance(&a, &b), Less);
        assert_eq!(constrained_dominance(&b, &a), Greater);
        assert_eq!(
            constrained_dominance(&a, &c),
            Equal,
            "mutually non-dominated"
        );
        // Equal violation and equal objectives: neither wins.
        let twin = constrained(&[1.0, 1.0], &[-2.0, 0.5]);
        assert_eq!(constrained_dominance(&a, &twin), Equal);
        // Both feasible: plain dominance, and equal objectives tie.
        let (p, q) = (
            constrained(&[1.0, 2.0], &[-1.0]),
            constrained(&[1.0, 3.0], &[0.0]),
        );
        assert_eq!(constrained_dominance(&p, &q), Less);
        assert_eq!(constrained_dominance(&p, &p.clone()), Equal);
        // Unconstrained individuals: exactly `dominates`.
        let (u, v) = (
            Individual::new(vec![0.0], Ok(vec![1.0, 2.0])),
            Individual::new(vec![0.0], Ok(vec![2.0, 2.0])),
        );
        assert!(individual_dominates(&u, &v) && !individual_dominates(&v, &u));
    }

    #[test]
    fn feasibility_finds_the_least_violating_member_when_none_is_feasible() {
        let mut pop = vec![
            failed(),
            constrained(&[0.0, 0.0], &[0.3]),
            constrained(&[1.0, 0.0], &[0.1]),
            constrained(&[0.0, 1.0], &[0.1]),
        ];
        match feasibility(&pop) {
            Feasibility::Infeasible(best) => assert_eq!(best, &pop[2], "the first of equals"),
            other => panic!("{other:?}"),
        }
        pop.push(constrained(&[9.0, 9.0], &[-0.1]));
        assert_eq!(feasibility(&pop), Feasibility::Feasible);
        assert_eq!(feasibility(&[failed()]), Feasibility::NoneEvaluated);
        assert_eq!(feasibility(&[]), Feasibility::NoneEvaluated);
    }

    #[test]
    fn the_reported_front_holds_only_feasible_members() {
        let mut pop = vec![
            constrained(&[0.0, 0.0], &[0.3]),
            constrained(&[1.0, 1.0], &[-0.3]),
        ];
        pop.iter_mut().for_each(|i| i.rank = 0);
        let front: Vec<&Individual> = first_front(&pop).collect();
        assert_eq!(front, vec![&pop[1]]);
        // For x_best, rank 0 counts whatever the feasibility.
        assert_eq!(first_front_indices(&pop), vec![0, 1]);
    }

    #[test]
    fn unconstrained_json_is_unchanged_and_constraints_round_trip() {
        let plain = Individual::new(vec![0.5], Ok(vec![1.0, 2.0]));
        let json = serde_json::to_string(&plain).expect("ser");
        assert_eq!(
            json,
            r#"{"x":[0.5],"evaluation":{"Ok":[1.0,2.0]},"rank":18446744073709551615,"crowding":0.0}"#
        );
        assert_eq!(
            serde_json::from_str::<Individual>(&json).expect("de"),
            plain
        );
        for ind in [
            constrained(&[1.0, 2.0], &[0.25, -1.0]),
            constrained(&[1.0, 2.0], &[-0.25, -1.0]),
        ] {
            let json = serde_json::to_string(&ind).expect("ser");
            assert!(json.contains("constraints"), "{json}");
            assert_eq!(json.contains("violation"), ind.violation > 0.0, "{json}");
            assert_eq!(serde_json::from_str::<Individual>(&json).expect("de"), ind);
        }
    }

    #[test]
    fn infinite_crowding_round_trips_through_json() {
        let mut ind = Individual::new(vec![0.5], Ok(vec![1.0]));
        ind.crowding = f64::INFINITY;
        let back: Individual =
            serde_json::from_str(&serde_json::to_string(&ind).expect("ser")).expect("de");
        assert_eq!(back, ind);
    }
}
