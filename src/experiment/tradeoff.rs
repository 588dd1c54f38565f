//! The trade-off point of a non-dominated set (MODEL.md §3): min-max normalise each
//! objective over the set, sum the normalised values per point, take the smallest sum
//! (ties: the first). An objective that is constant over the set contributes 0.

use serde::Serialize;

use super::decide::{ideal_and_nadir, normalise};

/// The chosen point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Tradeoff {
    /// Index of the chosen point in the input.
    pub index: usize,
    /// Its normalised objectives, each in [0, 1].
    pub normalised: Vec<f64>,
    /// Their sum, the smallest of the set.
    pub score: f64,
}

/// The trade-off point of `front` (each entry one objective vector), or `None` if the
/// set is empty.
pub fn tradeoff_point(front: &[Vec<f64>]) -> Option<Tradeoff> {
    front.first()?;
    let (ideal, nadir) = ideal_and_nadir(front);
    let mut best: Option<Tradeoff> = None;
    for (index, point) in front.iter().enumerate() {
        let normalised = normalise(point, &ideal, &nadir);
        let score = normalised_sum(&normalised);
        if best.as_ref().is_none_or(|b| score < b.score) {
            best = Some(Tradeoff {
                index,
                normalised,
                score,
            });
        }
    }
    best
}

/// The rule's score of one normalised point: the sum of its objectives.
pub(crate) fn normalised_sum(normalised: &[f64]) -> f64 {
    normalised.iter().sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn picks_the_knee_of_a_convex_front() {
        let front = vec![
            vec![0.0, 1.0],
            vec![0.2, 0.3],
            vec![0.5, 0.1],
            vec![1.0, 0.0],
        ];
        let t = tradeoff_point(&front).expect("non-empty");
        assert_eq!(t.index, 1);
        assert!((t.score - 0.5).abs() < 1e-12, "{t:?}");
        assert_eq!(t.normalised, vec![0.2, 0.3]);
    }

    #[test]
    fn normalisation_makes_the_choice_independent_of_units() {
        let front = vec![
            vec![0.0, 1.0],
            vec![0.2, 0.3],
            vec![0.5, 0.1],
            vec![1.0, 0.0],
        ];
        let scaled: Vec<Vec<f64>> = front.iter().map(|p| vec![p[0] * 1e4, p[1] - 7.0]).collect();
        assert_eq!(
            tradeoff_point(&scaled).map(|t| t.index),
            tradeoff_point(&front).map(|t| t.index)
        );
    }

    #[test]
    fn constant_objectives_and_empty_sets() {
        assert_eq!(tradeoff_point(&[]), None);
        let flat = vec![vec![1.0, 3.0], vec![1.0, 2.0]];
        let t = tradeoff_point(&flat).expect("non-empty");
        assert_eq!((t.index, t.normalised), (1, vec![0.0, 0.0]));
    }
}
