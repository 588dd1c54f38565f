//! Choosing one design from a non-dominated set: the decision methods of `mfde decide`,
//! the TUI's decision panel and a run's `tradeoff.json`.
//!
//! Every method works on objective vectors to be **minimised** (a maximised objective is
//! negated by the caller, as [`crate::optim::problem::negate_maximized`] does) and on
//! **feasible** points only: the caller passes the feasible first front. Each objective
//! is normalised by the set's own ideal point (the smallest value of each objective) and
//! nadir point (the largest), `f̂ = (f - ideal) / (nadir - ideal)`; an objective that is
//! constant over the set normalises to 0. The formulas and when to use each method are
//! in `docs/DECIDE.md`.

use serde::Serialize;

use super::tradeoff::tradeoff_point;

/// A decision method and its settings.
#[derive(Clone, Debug, PartialEq)]
pub enum Method {
    /// The paper's rule: the smallest sum of normalised objectives ([`super::tradeoff`]).
    NormalisedSum,
    /// Wierzbicki's achievement scalarising function at a reference point (in the
    /// objectives' own units), with weights.
    Asf {
        /// The reference (aspiration) point, one value per objective.
        reference: Vec<f64>,
        /// Non-negative weights, not all zero, one per objective.
        weights: Vec<f64>,
    },
    /// Deb's pseudo-weights: the point whose pseudo-weight vector is closest to the
    /// target weights.
    PseudoWeights {
        /// Non-negative target weights, not all zero, one per objective.
        weights: Vec<f64>,
    },
    /// The high-trade-off point (knee).
    Knee,
    /// The weighted L_p distance to the ideal point, `p >= 1` (`f64::INFINITY` for
    /// Chebyshev).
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
}

/// The chosen point and how it was chosen.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Decision {
    /// Index of the chosen point in the input.
    pub index: usize,
    /// The method's score of the chosen point (smaller is better for every method but
    /// `knee`, whose score is the trade-off, larger is better).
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
        "{what} has {given} values but there are {expected} objectives; give one per objective"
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
    /// A non-finite objective value.
    #[error("point {index} has a non-finite objective value; only evaluated designs can be chosen")]
    NonFinite {
        /// The point's index.
        index: usize,
    },
}

/// Chooses one point of `front` (each entry one objective vector, minimised) by `method`.
pub fn decide(front: &[Vec<f64>], method: &Method) -> Result<Decision, DecideError> {
    let m = front.first().ok_or(DecideError::Empty)?.len();
    if let Some(index) = front
        .iter()
        .position(|p| p.len() != m || p.iter().any(|v| !v.is_finite()))
    {
        return Err(DecideError::NonFinite { index });
    }
    let (ideal, nadir) = ideal_and_nadir(front);
    let normalised: Vec<Vec<f64>> = front.iter().map(|p| normalise(p, &ideal, &nadir)).collect();
    let (index, score) = match method {
        Method::NormalisedSum => {
            let t = tradeoff_point(front).ok_or(DecideError::Empty)?;
            (t.index, t.score)
        }
        Method::Asf { reference, weights } => {
            check_length("the reference point", reference, m)?;
            check_weights("the weights", weights, m)?;
            if reference.iter().any(|v| !v.is_finite()) {
                return Err(DecideError::Weights {
                    what: "the reference point",
                    values: reference.clone(),
                });
            }
            let r = normalise(reference, &ideal, &nadir);
            argmin(&normalised, |f| asf(f, &r, weights))
        }
        Method::PseudoWeights { weights } => {
            check_weights("the weights", weights, m)?;
            let target = unit_sum(weights);
            let pseudo = pseudo_weights(&normalised);
            argmin(&pseudo, |w| {
                w.iter()
                    .zip(&target)
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum::<f64>()
                    .sqrt()
            })
        }
        Method::Knee => {
            let (index, tradeoff) = knee(&normalised);
            (index, tradeoff)
        }
        Method::Compromise { p, weights } => {
            if p.is_nan() || *p < 1.0 {
                return Err(DecideError::Order(*p));
            }
            let weights = match weights {
                Some(w) => {
                    check_weights("the weights", w, m)?;
                    w.clone()
                }
                None => vec![1.0; m],
            };
            argmin(&normalised, |f| lp(f, &weights, *p))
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

fn normalise(point: &[f64], ideal: &[f64], nadir: &[f64]) -> Vec<f64> {
    point
        .iter()
        .zip(ideal.iter().zip(nadir))
        .map(|(&v, (&lo, &hi))| if hi > lo { (v - lo) / (hi - lo) } else { 0.0 })
        .collect()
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

fn check_weights(what: &'static str, weights: &[f64], m: usize) -> Result<(), DecideError> {
    check_length(what, weights, m)?;
    if weights.iter().any(|w| !w.is_finite() || *w < 0.0) || weights.iter().all(|w| *w == 0.0) {
        return Err(DecideError::Weights {
            what,
            values: weights.to_vec(),
        });
    }
    Ok(())
}

fn unit_sum(weights: &[f64]) -> Vec<f64> {
    let total: f64 = weights.iter().sum();
    weights.iter().map(|w| w / total).collect()
}

/// The first index with the smallest score (ties: the first).
fn argmin<T>(items: &[T], score: impl Fn(&T) -> f64) -> (usize, f64) {
    let mut best = (0, f64::INFINITY);
    for (i, item) in items.iter().enumerate() {
        let s = score(item);
        if s < best.1 {
            best = (i, s);
        }
    }
    best
}

/// Wierzbicki's augmented achievement scalarising function in normalised space.
fn asf(f: &[f64], reference: &[f64], weights: &[f64]) -> f64 {
    const RHO: f64 = 1e-6;
    let terms = f
        .iter()
        .zip(reference)
        .zip(weights)
        .map(|((f, r), w)| w * (f - r));
    let (max, sum) = terms.fold((f64::NEG_INFINITY, 0.0), |(mx, s), t| (mx.max(t), s + t));
    max + RHO * sum
}

/// Deb's pseudo-weights of normalised points: `w_i = (1 - f̂_i) / Σ_j (1 - f̂_j)`; a point
/// at the nadir of every objective gets equal weights.
fn pseudo_weights(normalised: &[Vec<f64>]) -> Vec<Vec<f64>> {
    normalised
        .iter()
        .map(|f| {
            let distances: Vec<f64> = f.iter().map(|v| 1.0 - v).collect();
            let total: f64 = distances.iter().sum();
            if total > 0.0 {
                distances.iter().map(|d| d / total).collect()
            } else {
                vec![1.0 / f.len() as f64; f.len()]
            }
        })
        .collect()
}

fn lp(f: &[f64], weights: &[f64], p: f64) -> f64 {
    if p.is_infinite() {
        f.iter()
            .zip(weights)
            .map(|(f, w)| w * f)
            .fold(0.0, f64::max)
    } else {
        f.iter()
            .zip(weights)
            .map(|(f, w)| w * f.powf(p))
            .sum::<f64>()
            .powf(1.0 / p)
    }
}

/// The high-trade-off point of normalised points. For each point `i`, the trade-off of
/// moving to another point `j` is what the move loses over what it gains,
/// `Σ max(0, f̂_j - f̂_i) / Σ max(0, f̂_i - f̂_j)`; a point's trade-off is the smallest over
/// the others, and the point with the largest trade-off wins (ties: the first).
fn knee(normalised: &[Vec<f64>]) -> (usize, f64) {
    let mut best = (0, f64::NEG_INFINITY);
    for (i, a) in normalised.iter().enumerate() {
        let mut worst = f64::INFINITY;
        for (j, b) in normalised.iter().enumerate() {
            if i == j {
                continue;
            }
            let loss: f64 = a.iter().zip(b).map(|(a, b)| (b - a).max(0.0)).sum();
            let gain: f64 = a.iter().zip(b).map(|(a, b)| (a - b).max(0.0)).sum();
            if gain > 0.0 {
                worst = worst.min(loss / gain);
            }
        }
        let tradeoff = if worst.is_finite() { worst } else { 0.0 };
        if tradeoff > best.1 {
            best = (i, tradeoff);
        }
    }
    best
}
