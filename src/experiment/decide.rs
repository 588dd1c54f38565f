//! Choosing one design from a non-dominated set: the decision methods of `mfde decide`,
//! the TUI's decision panel and a run's `tradeoff.json`.
//!
//! Every method works on objective vectors to be **minimised** (a maximised objective is
//! negated by the caller, as [`crate::optim::problem::negate_maximized`] does) and on
//! **feasible** points only: the caller passes the feasible first front
//! ([`super::front::Front`] reads one back from a run directory). Each objective is
//! normalised by the set's own ideal point (the smallest value of each objective) and
//! nadir point (the largest), `f̂ = (f - ideal) / (nadir - ideal)`, so 0 is the best value
//! on the set and 1 the worst; an objective that is constant over the set normalises to
//! 0 for every point and so never decides.
//!
//! The same rules hold for every method:
//! - **ties** go to the first point in the input order, so duplicates (equal objective
//!   vectors) are harmless: the first of them is chosen;
//! - **one point** is chosen whatever the method;
//! - the methods' parameters are checked before anything is chosen ([`DecideError`]).
//!
//! The formulas, when to use each method and how they relate to pymoo 0.6.2's
//! `PseudoWeights`, `HighTradeoffPoints` and `ASF` are in `docs/DECIDE.md`;
//! `tests/python/test_decide_pymoo.py` checks those relations.

use serde::Serialize;

use super::tradeoff::normalised_sum;

/// The augmentation `ρ` of [`Method::Asf`]: small enough not to move the choice away
/// from the Chebyshev term, large enough to prefer a Pareto optimal point over a weakly
/// optimal one of the same maximum.
pub const ASF_AUGMENTATION: f64 = 1e-6;

/// The radius of [`Method::Knee`]'s neighbourhood in the normalised space (pymoo's
/// `HighTradeoffPoints` default).
pub const KNEE_RADIUS: f64 = 0.125;

/// A decision method and its settings.
#[derive(Clone, Debug, PartialEq)]
pub enum Method {
    /// The paper's rule: the smallest sum of normalised objectives, `Σ_i f̂_i`
    /// ([`super::tradeoff`]; what `tradeoff.json` records).
    NormalisedSum,
    /// Wierzbicki's achievement scalarising function at a reference point, augmented:
    /// the smallest `max_i w_i (f̂_i - r̂_i) + ρ Σ_i (f̂_i - r̂_i)`, with `r̂` the reference
    /// normalised like the points and `ρ` = [`ASF_AUGMENTATION`]. A larger weight asks
    /// more of an objective. The reference may be attainable or not.
    Asf {
        /// The reference (aspiration) point, one value per objective, in the objectives'
        /// own units (and, like the points, in the minimisation sense).
        reference: Vec<f64>,
        /// Non-negative weights, not all zero, one per objective; their scale does not
        /// matter.
        weights: Vec<f64>,
    },
    /// Deb's pseudo-weights: each point's pseudo-weights are
    /// `w_i = (1 - f̂_i) / Σ_j (1 - f̂_j)`, how close it is to the best of each objective
    /// relative to the others; the point whose pseudo-weights are closest, in the L1
    /// distance, to the target weights (scaled to sum to 1) is chosen.
    PseudoWeights {
        /// Non-negative target weights, not all zero, one per objective; scaled to sum 1.
        weights: Vec<f64>,
    },
    /// The high-trade-off point (knee): the point that loses most, per unit gained, when
    /// one moves from it to any neighbour. The trade-off of a move from `i` to `j` is
    /// `Σ max(0, f̂_j - f̂_i) / Σ max(0, f̂_i - f̂_j)`, a point's trade-off `μ_i` the smallest
    /// over its neighbours (the points within [`KNEE_RADIUS`] of it, or, when those are
    /// fewer than `min(2m, n - 1)`, that many nearest), and the point of largest `μ` is
    /// chosen; `μ` is the score.
    Knee,
    /// The weighted L_p distance to the ideal point, `(Σ_i (w_i f̂_i)^p)^(1/p)`, `p >= 1`;
    /// `f64::INFINITY` gives the Chebyshev distance `max_i w_i f̂_i`, `p = 1` with equal
    /// weights the normalised sum.
    Compromise {
        /// The norm's order.
        p: f64,
        /// Non-negative weights, not all zero, one per objective; `None` for equal.
        weights: Option<Vec<f64>>,
    },
}

impl Method {
    /// The method's name on the command line.
    pub fn name(&self) -> &'static str {
        match self {
            Method::NormalisedSum => "normalised-sum",
            Method::Asf { .. } => "asf",
            Method::PseudoWeights { .. } => "pseudo-weights",
            Method::Knee => "knee",
            Method::Compromise { .. } => "compromise",
        }
    }

    /// The names accepted on the command line.
    pub const NAMES: [&'static str; 5] = [
        "normalised-sum",
        "asf",
        "pseudo-weights",
        "knee",
        "compromise",
    ];

    /// Whether a larger score is better (only for [`Method::Knee`]).
    pub fn larger_score_is_better(&self) -> bool {
        matches!(self, Method::Knee)
    }
}

/// The chosen point and how it was chosen.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Decision {
    /// Index of the chosen point in the input.
    pub index: usize,
    /// The method's score of the chosen point (smaller is better for every method but
    /// `knee`, whose score is the trade-off `μ`, larger is better; NaN for a knee when no
    /// point has a neighbour that differs from it, e.g. a single point).
    pub score: f64,
    /// The chosen point's normalised objectives.
    pub normalised: Vec<f64>,
    /// The ideal point used for normalisation (the set's minimum of each objective).
    pub ideal: Vec<f64>,
    /// The nadir point used for normalisation (the set's maximum of each objective).
    pub nadir: Vec<f64>,
}

/// Why a decision cannot be made; each message names the fix.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DecideError {
    /// No point to choose from.
    #[error("the set is empty: there is no feasible non-dominated design to choose from")]
    Empty,
    /// A vector of the wrong length.
    #[error(
        "{what}: {given} values for {expected} objectives; give one value per objective, in the front's order"
    )]
    Length {
        /// Which input.
        what: &'static str,
        /// Its length.
        given: usize,
        /// The number of objectives.
        expected: usize,
    },
    /// Negative, non-finite or all-zero weights.
    #[error("{what} must be finite, non-negative and not all zero (got {values:?})")]
    Weights {
        /// Which input.
        what: &'static str,
        /// The values given.
        values: Vec<f64>,
    },
    /// An L_p order below 1.
    #[error("p = {0} is not a norm; give p >= 1 (p = inf for the Chebyshev distance)")]
    Order(f64),
    /// A non-finite objective value, or a point with another number of objectives than
    /// the first.
    #[error(
        "point {index} has a non-finite objective value or another number of objectives than point 0; only evaluated designs can be chosen"
    )]
    NonFinite {
        /// The point's index.
        index: usize,
    },
    /// A reference point with a non-finite value.
    #[error("the reference point must be finite (got {0:?}); give a number per objective")]
    Reference(Vec<f64>),
}

/// Chooses one point of `front` (each entry one objective vector, minimised) by `method`.
pub fn decide(front: &[Vec<f64>], method: &Method) -> Result<Decision, DecideError> {
    let m = front.first().ok_or(DecideError::Empty)?.len();
    check_method(method, m)?;
    if let Some(index) = front
        .iter()
        .position(|p| p.len() != m || p.iter().any(|v| !v.is_finite()))
    {
        return Err(DecideError::NonFinite { index });
    }
    let (ideal, nadir) = ideal_and_nadir(front);
    let normalised: Vec<Vec<f64>> = front.iter().map(|p| normalise(p, &ideal, &nadir)).collect();
    let (index, score) = match method {
        Method::NormalisedSum => argmin(&normalised, |f| normalised_sum(f)),
        Method::Asf { reference, weights } => {
            let r = normalise(reference, &ideal, &nadir);
            argmin(&normalised, |f| asf(f, &r, weights))
        }
        Method::PseudoWeights { weights } => {
            let total: f64 = weights.iter().sum();
            let target: Vec<f64> = weights.iter().map(|w| w / total).collect();
            argmin(&normalised, |f| {
                pseudo_weights(f)
                    .iter()
                    .zip(&target)
                    .map(|(a, b)| (a - b).abs())
                    .sum()
            })
        }
        Method::Knee => knee(&normalised),
        Method::Compromise { p, weights } => {
            let equal = vec![1.0; m];
            let weights = weights.as_deref().unwrap_or(&equal);
            argmin(&normalised, |f| lp(f, weights, *p))
        }
    };
    Ok(Decision {
        index,
        score,
        normalised: normalised[index].clone(),
        ideal,
        nadir,
    })
}

/// Checks `method`'s parameters for `m` objectives.
fn check_method(method: &Method, m: usize) -> Result<(), DecideError> {
    match method {
        Method::NormalisedSum | Method::Knee => Ok(()),
        Method::Asf { reference, weights } => {
            check_length("the reference point", reference, m)?;
            if reference.iter().any(|v| !v.is_finite()) {
                return Err(DecideError::Reference(reference.clone()));
            }
            check_weights(weights, m)
        }
        Method::PseudoWeights { weights } => check_weights(weights, m),
        Method::Compromise { p, weights } => {
            if p.is_nan() || *p < 1.0 {
                return Err(DecideError::Order(*p));
            }
            weights.as_deref().map_or(Ok(()), |w| check_weights(w, m))
        }
    }
}

/// The smallest and the largest value of each objective over `front`.
pub fn ideal_and_nadir(front: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
    let m = front.first().map_or(0, Vec::len);
    let mut ideal = vec![f64::INFINITY; m];
    let mut nadir = vec![f64::NEG_INFINITY; m];
    for point in front {
        for (k, &v) in point.iter().enumerate() {
            ideal[k] = ideal[k].min(v);
            nadir[k] = nadir[k].max(v);
        }
    }
    (ideal, nadir)
}

/// `point` normalised by `ideal` and `nadir`: `(f - ideal) / (nadir - ideal)`, 0 where
/// the two are equal (also the normalisation of [`super::tradeoff`]).
pub fn normalise(point: &[f64], ideal: &[f64], nadir: &[f64]) -> Vec<f64> {
    point
        .iter()
        .zip(ideal.iter().zip(nadir))
        .map(|(&v, (&lo, &hi))| {
            let span = hi - lo;
            if span > 0.0 { (v - lo) / span } else { 0.0 }
        })
        .collect()
}

/// Deb's pseudo-weights of one normalised point, `w_i = (1 - f̂_i) / Σ_j (1 - f̂_j)`; a
/// point at the nadir of every objective gets equal weights.
pub fn pseudo_weights(normalised: &[f64]) -> Vec<f64> {
    let distances: Vec<f64> = normalised.iter().map(|v| 1.0 - v).collect();
    let total: f64 = distances.iter().sum();
    if total > 0.0 {
        distances.iter().map(|d| d / total).collect()
    } else {
        vec![1.0 / normalised.len() as f64; normalised.len()]
    }
}

fn check_length(what: &'static str, values: &[f64], expected: usize) -> Result<(), DecideError> {
    if values.len() == expected {
        Ok(())
    } else {
        Err(DecideError::Length {
            what,
            given: values.len(),
            expected,
        })
    }
}

fn check_weights(weights: &[f64], m: usize) -> Result<(), DecideError> {
    check_length("the weights", weights, m)?;
    if weights.iter().any(|w| !w.is_finite() || *w < 0.0) || weights.iter().all(|w| *w == 0.0) {
        return Err(DecideError::Weights {
            what: "the weights",
            values: weights.to_vec(),
        });
    }
    Ok(())
}

/// The first index with the smallest score (ties: the first).
fn argmin<T>(items: &[T], score: impl Fn(&T) -> f64) -> (usize, f64) {
    let mut best = (0, f64::INFINITY);
    for (i, item) in items.iter().enumerate() {
        let s = score(item);
        if i == 0 || s < best.1 {
            best = (i, s);
        }
    }
    best
}

/// The augmented achievement scalarising function in normalised space.
fn asf(f: &[f64], reference: &[f64], weights: &[f64]) -> f64 {
    let (max, sum) = f
        .iter()
        .zip(reference)
        .zip(weights)
        .fold((f64::NEG_INFINITY, 0.0), |(max, sum), ((f, r), w)| {
            (max.max(w * (f - r)), sum + (f - r))
        });
    max + ASF_AUGMENTATION * sum
}

/// `(Σ (w_i f_i)^p)^(1/p)` of non-negative `f`, computed as `M (Σ (w_i f_i / M)^p)^(1/p)`
/// with `M = max w_i f_i`, so that a large `p` neither underflows nor overflows.
fn lp(f: &[f64], weights: &[f64], p: f64) -> f64 {
    let largest = f
        .iter()
        .zip(weights)
        .map(|(f, w)| w * f)
        .fold(0.0, f64::max);
    if p.is_infinite() || largest == 0.0 {
        return largest;
    }
    if p == 1.0 {
        // The plain sum, so that equal weights give the normalised sum's bits.
        return f.iter().zip(weights).map(|(f, w)| w * f).sum();
    }
    let sum: f64 = f
        .iter()
        .zip(weights)
        .map(|(f, w)| (w * f / largest).powf(p))
        .sum();
    largest * sum.powf(1.0 / p)
}

/// The high-trade-off point of normalised points and its trade-off `μ` (see
/// [`Method::Knee`]). A neighbour equal to the point counts for nothing; a point that
/// dominates all its differing neighbours has `μ = ∞`; a point with no differing
/// neighbour has no `μ` and is chosen only when no point has one (the first, score NaN).
fn knee(normalised: &[Vec<f64>]) -> (usize, f64) {
    let mut best: Option<(usize, f64)> = None;
    for i in 0..normalised.len() {
        let a = &normalised[i];
        let mut mu: Option<f64> = None;
        for j in knee_neighbours(normalised, i) {
            let b = &normalised[j];
            let loss: f64 = a.iter().zip(b).map(|(a, b)| (b - a).max(0.0)).sum();
            let gain: f64 = a.iter().zip(b).map(|(a, b)| (a - b).max(0.0)).sum();
            let tradeoff = match (gain > 0.0, loss > 0.0) {
                (true, _) => loss / gain,
                (false, true) => f64::INFINITY,
                (false, false) => continue,
            };
            mu = Some(mu.map_or(tradeoff, |m| m.min(tradeoff)));
        }
        if let Some(mu) = mu
            && best.is_none_or(|(_, b)| mu > b)
        {
            best = Some((i, mu));
        }
    }
    best.unwrap_or((0, f64::NAN))
}

/// The neighbours of point `i` (itself included), as pymoo's `NeighborFinder` with
/// `epsilon = 0.125`, `n_min_neigbors = "auto"`: the points within [`KNEE_RADIUS`]
/// (Euclidean, inclusive), or when those are fewer than `min(2m, n - 1)`, the
/// `min(2m, n - 1) + 1` nearest (ties of distance: the first index).
fn knee_neighbours(normalised: &[Vec<f64>], i: usize) -> Vec<usize> {
    let n = normalised.len();
    let m = normalised[i].len();
    let fewest = (2 * m).min(n - 1);
    let distance = |j: usize| -> f64 {
        normalised[i]
            .iter()
            .zip(&normalised[j])
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt()
    };
    let within: Vec<usize> = (0..n).filter(|&j| distance(j) <= KNEE_RADIUS).collect();
    if within.len() >= fewest {
        return within;
    }
    let mut nearest: Vec<(f64, usize)> = (0..n).map(|j| (distance(j), j)).collect();
    nearest.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    nearest
        .into_iter()
        .take(fewest + 1)
        .map(|(_, j)| j)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::tradeoff::tradeoff_point;

    /// A convex front `f2 = (1 - sqrt(f1))^2`-like, sampled unevenly.
    fn convex() -> Vec<Vec<f64>> {
        vec![
            vec![0.0, 1.0],
            vec![0.05, 0.6],
            vec![0.2, 0.3],
            vec![0.5, 0.1],
            vec![1.0, 0.0],
        ]
    }

    fn chosen(front: &[Vec<f64>], method: &Method) -> usize {
        decide(front, method).expect("a decision").index
    }

    fn pseudo(weights: &[f64]) -> Method {
        Method::PseudoWeights {
            weights: weights.to_vec(),
        }
    }

    fn asf_at(reference: &[f64], weights: &[f64]) -> Method {
        Method::Asf {
            reference: reference.to_vec(),
            weights: weights.to_vec(),
        }
    }

    fn compromise(p: f64) -> Method {
        Method::Compromise { p, weights: None }
    }

    #[test]
    fn normalised_sum_is_the_trade_off_point_bit_for_bit() {
        for front in [
            convex(),
            vec![vec![3.0, 1.0], vec![2.0, 2.0], vec![1.0, 3.0]],
        ] {
            let d = decide(&front, &Method::NormalisedSum).expect("a decision");
            let t = tradeoff_point(&front).expect("a trade-off point");
            assert_eq!((d.index, d.score.to_bits()), (t.index, t.score.to_bits()));
            assert_eq!(d.normalised, t.normalised);
        }
        assert_eq!(chosen(&convex(), &Method::NormalisedSum), 2);
    }

    #[test]
    fn normalisation_uses_the_fronts_ideal_and_nadir() {
        let d = decide(&convex(), &Method::Knee).expect("a decision");
        assert_eq!((d.ideal, d.nadir), (vec![0.0, 0.0], vec![1.0, 1.0]));
        let scaled: Vec<Vec<f64>> = convex()
            .iter()
            .map(|p| vec![1e4 * p[0] + 3.0, 0.01 * p[1] - 7.0])
            .collect();
        let methods = [
            Method::NormalisedSum,
            Method::Knee,
            pseudo(&[0.3, 0.7]),
            compromise(2.0),
        ];
        for method in methods {
            assert_eq!(
                chosen(&scaled, &method),
                chosen(&convex(), &method),
                "{method:?}"
            );
        }
    }

    #[test]
    fn pseudo_weights_pick_the_point_whose_weights_match() {
        // Pseudo-weights of the convex front: (1, 0), (0.69, 0.31), (0.53, 0.47),
        // (0.36, 0.64), (0, 1).
        let front = convex();
        assert_eq!(chosen(&front, &pseudo(&[1.0, 0.0])), 0);
        assert_eq!(chosen(&front, &pseudo(&[0.0, 1.0])), 4);
        assert_eq!(chosen(&front, &pseudo(&[0.5, 0.5])), 2);
        assert_eq!(chosen(&front, &pseudo(&[0.35, 0.65])), 3);
        // Only the weights' ratio matters.
        assert_eq!(chosen(&front, &pseudo(&[7.0, 13.0])), 3);
        let w = pseudo_weights(&[0.2, 0.3]);
        assert!((w[0] - 0.8 / 1.5).abs() < 1e-15 && (w[1] - 0.7 / 1.5).abs() < 1e-15);
        let d = decide(&front, &pseudo(&[0.5, 0.5])).expect("a decision");
        let expected = (0.8f64 / 1.5 - 0.5).abs() + (0.7f64 / 1.5 - 0.5).abs();
        assert!((d.score - expected).abs() < 1e-15, "{d:?}");
    }

    #[test]
    fn the_knee_is_the_point_that_costs_most_to_leave() {
        // A sharp knee at (0.1, 0.1): leaving it gains little and loses a lot.
        let front = vec![
            vec![0.0, 1.0],
            vec![0.02, 0.6],
            vec![0.1, 0.1],
            vec![0.6, 0.02],
            vec![1.0, 0.0],
        ];
        let d = decide(&front, &Method::Knee).expect("a decision");
        assert_eq!(d.index, 2);
        // Its neighbours are the whole set (none within the radius, so the
        // min(2m, n - 1) + 1 = 5 nearest); the cheapest move, to (0.02, 0.6) or to
        // (0.6, 0.02), loses 0.5 and gains 0.08.
        assert!((d.score - 0.5 / 0.08).abs() < 1e-12, "{d:?}");
        assert!(Method::Knee.larger_score_is_better());
    }

    #[test]
    fn the_knee_of_a_straight_front_is_undecided_and_goes_to_the_first() {
        // On a straight line every move trades one for one: all trade-offs are 1.
        let front: Vec<Vec<f64>> = (0..5).map(|i| vec![i as f64, 4.0 - i as f64]).collect();
        let d = decide(&front, &Method::Knee).expect("a decision");
        assert_eq!(d.index, 0);
        assert!((d.score - 1.0).abs() < 1e-12);
    }

    #[test]
    fn asf_picks_the_point_nearest_the_reference_along_the_weights() {
        let front = convex();
        // The reference at the ideal, equal weights: the Chebyshev choice, (0.2, 0.3).
        assert_eq!(chosen(&front, &asf_at(&[0.0, 0.0], &[1.0, 1.0])), 2);
        // A reference that asks for a small f1 and does not care much about f2.
        assert_eq!(chosen(&front, &asf_at(&[0.05, 0.5], &[1.0, 1.0])), 1);
        // Weighting f2 heavily pulls the choice towards a small f2.
        assert_eq!(chosen(&front, &asf_at(&[0.0, 0.0], &[1.0, 10.0])), 3);
        // An unattainable reference below the front gives the same as the ideal.
        assert_eq!(chosen(&front, &asf_at(&[-1.0, -1.0], &[1.0, 1.0])), 2);
        let d = decide(&front, &asf_at(&[0.0, 0.0], &[1.0, 1.0])).expect("a decision");
        assert!(
            (d.score - (0.3 + ASF_AUGMENTATION * 0.5)).abs() < 1e-15,
            "{d:?}"
        );
    }

    #[test]
    fn asf_augmentation_prefers_the_pareto_optimal_of_equal_maxima() {
        // Both have max 0.5 against the ideal; the second is better in f1.
        let front = vec![
            vec![0.5, 0.5],
            vec![0.2, 0.5],
            vec![1.0, 0.0],
            vec![0.0, 1.0],
        ];
        assert_eq!(chosen(&front, &asf_at(&[0.0, 0.0], &[1.0, 1.0])), 1);
    }

    #[test]
    fn compromise_distances_of_every_order() {
        let front = convex();
        // p = 1 with equal weights is the normalised sum.
        assert_eq!(chosen(&front, &compromise(1.0)), 2);
        let d1 = decide(&front, &compromise(1.0)).expect("a decision");
        let sum = decide(&front, &Method::NormalisedSum).expect("a decision");
        assert_eq!(d1.score.to_bits(), sum.score.to_bits());
        // p = 2: (0.2, 0.3) has 0.36, (0.05, 0.6) 0.602, (0.5, 0.1) 0.51.
        let d2 = decide(&front, &compromise(2.0)).expect("a decision");
        assert_eq!(d2.index, 2);
        assert!((d2.score - 0.13f64.sqrt()).abs() < 1e-15);
        // p = inf: the smallest largest coordinate, 0.3.
        let dinf = decide(&front, &compromise(f64::INFINITY)).expect("a decision");
        assert_eq!((dinf.index, dinf.score), (2, 0.3));
        // A huge p converges to the Chebyshev distance instead of underflowing.
        let big = decide(&front, &compromise(1e6)).expect("a decision");
        assert_eq!(big.index, 2);
        assert!((big.score - 0.3).abs() < 1e-6, "{big:?}");
        // Weights: f1 counts ten times as much.
        let weighted = Method::Compromise {
            p: 2.0,
            weights: Some(vec![10.0, 1.0]),
        };
        assert_eq!(chosen(&front, &weighted), 1);
    }

    #[test]
    fn ties_and_duplicates_go_to_the_first() {
        let symmetric = vec![vec![0.0, 1.0], vec![0.25, 0.25], vec![1.0, 0.0]];
        let mirrored = vec![
            vec![0.0, 1.0],
            vec![0.3, 0.2],
            vec![0.2, 0.3],
            vec![1.0, 0.0],
        ];
        // (0.3, 0.2) and (0.2, 0.3) tie under every symmetric method.
        for method in [
            Method::NormalisedSum,
            compromise(2.0),
            compromise(f64::INFINITY),
            asf_at(&[0.0, 0.0], &[1.0, 1.0]),
            pseudo(&[0.5, 0.5]),
            Method::Knee,
        ] {
            assert_eq!(chosen(&mirrored, &method), 1, "{method:?}");
            assert_eq!(chosen(&symmetric, &method), 1, "{method:?}");
        }
        // A duplicate of the chosen point: the first copy wins, and the duplicate does
        // not change the knee's trade-offs.
        let mut duplicated = symmetric.clone();
        duplicated.insert(2, vec![0.25, 0.25]);
        for method in [Method::NormalisedSum, compromise(2.0), Method::Knee] {
            assert_eq!(chosen(&duplicated, &method), 1, "{method:?}");
        }
        let all_equal = vec![vec![1.0, 2.0]; 3];
        for method in [Method::NormalisedSum, pseudo(&[1.0, 1.0]), compromise(3.0)] {
            assert_eq!(chosen(&all_equal, &method), 0, "{method:?}");
        }
        let d = decide(&all_equal, &Method::Knee).expect("a decision");
        assert!(d.index == 0 && d.score.is_nan(), "{d:?}");
    }

    #[test]
    fn one_point_and_constant_objectives() {
        let single = vec![vec![4.0, 5.0, 6.0]];
        for method in [
            Method::NormalisedSum,
            Method::Knee,
            pseudo(&[1.0, 1.0, 1.0]),
            asf_at(&[0.0, 0.0, 0.0], &[1.0, 1.0, 1.0]),
            compromise(2.0),
        ] {
            let d = decide(&single, &method).expect("a decision");
            assert_eq!((d.index, d.normalised), (0, vec![0.0; 3]), "{method:?}");
        }
        // A constant third objective never decides.
        let with_constant: Vec<Vec<f64>> =
            convex().iter().map(|p| vec![p[0], p[1], 42.0]).collect();
        for (method, flat) in [
            (Method::NormalisedSum, Method::NormalisedSum),
            (Method::Knee, Method::Knee),
            (compromise(2.0), compromise(2.0)),
            (
                asf_at(&[0.0, 0.0, 42.0], &[1.0, 1.0, 1.0]),
                asf_at(&[0.0, 0.0], &[1.0, 1.0]),
            ),
        ] {
            assert_eq!(chosen(&with_constant, &method), chosen(&convex(), &flat));
        }
    }

    #[test]
    fn bad_parameters_are_refused_with_the_fix() {
        let front = convex();
        let error = |method: Method| decide(&front, &method).expect_err("refused");
        assert_eq!(
            error(pseudo(&[1.0, 2.0, 3.0])),
            DecideError::Length {
                what: "the weights",
                given: 3,
                expected: 2
            }
        );
        for weights in [
            [-1.0, 2.0],
            [0.0, 0.0],
            [f64::NAN, 1.0],
            [f64::INFINITY, 1.0],
        ] {
            assert!(matches!(
                error(pseudo(&weights)),
                DecideError::Weights { .. }
            ));
        }
        assert!(matches!(
            error(asf_at(&[0.0], &[1.0, 1.0])),
            DecideError::Length {
                what: "the reference point",
                ..
            }
        ));
        assert!(matches!(
            error(asf_at(&[f64::NAN, 0.0], &[1.0, 1.0])),
            DecideError::Reference(_)
        ));
        assert_eq!(error(compromise(0.5)), DecideError::Order(0.5));
        assert!(matches!(error(compromise(f64::NAN)), DecideError::Order(_)));
        let message = error(compromise(0.5)).to_string();
        assert!(message.contains("p >= 1"), "{message}");
        let message = error(pseudo(&[1.0])).to_string();
        assert!(
            message.contains("give one value per objective"),
            "{message}"
        );
        assert_eq!(decide(&[], &Method::Knee), Err(DecideError::Empty));
        assert_eq!(
            decide(&[vec![1.0, 2.0], vec![f64::NAN, 1.0]], &Method::Knee),
            Err(DecideError::NonFinite { index: 1 })
        );
        assert_eq!(
            decide(&[vec![1.0, 2.0], vec![1.0]], &Method::Knee),
            Err(DecideError::NonFinite { index: 1 })
        );
    }
}
