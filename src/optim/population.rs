//! Individuals and populations as the algorithms and the survival step see them.

use serde::{Deserialize, Serialize};

use super::problem::EvalError;

/// One evaluated decision vector.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Individual {
    /// Decision vector, inside the problem's bounds.
    pub x: Vec<f64>,
    /// Objective values (all finite), or why the evaluation failed.
    pub evaluation: Result<Vec<f64>, EvalError>,
    /// Non-domination rank from the last survival (0 = first front); failures are last.
    pub rank: usize,
    /// Crowding distance from the last survival; infinite at the ends of a front.
    #[serde(with = "extended_f64")]
    pub crowding: f64,
}

impl Individual {
    /// A freshly evaluated individual, not yet ranked.
    pub fn new(x: Vec<f64>, evaluation: Result<Vec<f64>, EvalError>) -> Individual {
        Individual {
            x,
            evaluation,
            rank: usize::MAX,
            crowding: 0.0,
        }
    }

    /// The objectives if the evaluation succeeded.
    pub fn objectives(&self) -> Option<&[f64]> {
        self.evaluation.as_deref().ok()
    }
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
pub fn dominance(a: &[f64], b: &[f64]) -> std::cmp::Ordering {
    use std::cmp::Ordering;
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

/// Dominance between two individuals where a failed evaluation is worse than any success.
pub fn individual_dominates(a: &Individual, b: &Individual) -> bool {
    match (a.objectives(), b.objectives()) {
        (Some(fa), Some(fb)) => dominates(fa, fb),
        (Some(_), None) => true,
        _ => false,
    }
}

/// The members of the first front (rank 0) that were evaluated successfully.
pub fn first_front(population: &[Individual]) -> impl Iterator<Item = &Individual> {
    population.iter().filter(|i| is_in_first_front(i))
}

fn is_in_first_front(individual: &Individual) -> bool {
    individual.rank == 0 && individual.objectives().is_some()
}

/// Indices of the first non-dominated front (rank 0) of a ranked population; all
/// indices when every evaluation failed, so that a base vector always exists.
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
mod tests {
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

    #[test]
    fn infinite_crowding_round_trips_through_json() {
        let mut ind = Individual::new(vec![0.5], Ok(vec![1.0]));
        ind.crowding = f64::INFINITY;
        let back: Individual =
            serde_json::from_str(&serde_json::to_string(&ind).expect("ser")).expect("de");
        assert_eq!(back, ind);
    }
}
