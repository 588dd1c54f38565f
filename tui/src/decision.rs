//! The decision panel's settings: which method picks one design of the first front, and
//! its weights, reference point and order `p`, as the keys adjust them.
//!
//! The view does not choose: a [`Decider`] injected by the optimiser side (the `mfde`
//! bridge calls `mfde::experiment::decide`) turns the settings and the front into the
//! chosen design, or into a message the panel shows.

use std::fmt;
use std::sync::Arc;

/// The decision methods, in the order `m` cycles through them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DecisionMethod {
    /// The smallest sum of min-max normalised objectives (the paper's rule).
    NormalisedSum,
    /// Wierzbicki's achievement scalarising function at a reference point, with weights.
    Asf,
    /// Deb's pseudo-weights closest to the target weights.
    PseudoWeights,
    /// The high-trade-off point.
    Knee,
    /// The weighted L_p distance to the ideal point.
    Compromise,
}

impl DecisionMethod {
    pub const ALL: [DecisionMethod; 5] = [
        DecisionMethod::NormalisedSum,
        DecisionMethod::Asf,
        DecisionMethod::PseudoWeights,
        DecisionMethod::Knee,
        DecisionMethod::Compromise,
    ];

    /// The name `mfde decide --method` takes.
    pub fn name(self) -> &'static str {
        match self {
            DecisionMethod::NormalisedSum => "normalised-sum",
            DecisionMethod::Asf => "asf",
            DecisionMethod::PseudoWeights => "pseudo-weights",
            DecisionMethod::Knee => "knee",
            DecisionMethod::Compromise => "compromise",
        }
    }

    /// The method `by` places after this one in [`Self::ALL`], wrapping around.
    pub fn offset(self, by: isize) -> DecisionMethod {
        let n = Self::ALL.len() as isize;
        let index = Self::ALL.iter().position(|&m| m == self).unwrap_or(0) as isize;
        Self::ALL[(index + by).rem_euclid(n) as usize]
    }

    pub fn uses_weights(self) -> bool {
        matches!(
            self,
            DecisionMethod::Asf | DecisionMethod::PseudoWeights | DecisionMethod::Compromise
        )
    }

    pub fn uses_reference(self) -> bool {
        self == DecisionMethod::Asf
    }

    pub fn uses_p(self) -> bool {
        self == DecisionMethod::Compromise
    }
}

/// Steps of a weight per unit: a step is 0.05.
pub const WEIGHT_STEPS: f64 = 20.0;
/// Steps of the reference point per ideal-to-nadir span: a step is 0.05.
pub const REFERENCE_STEPS: f64 = 20.0;
/// How far the reference may move outside the front's ideal-nadir box, in spans.
pub const REFERENCE_LIMITS: [f64; 2] = [-1.0, 2.0];
/// The orders `p` steps through; the last is the Chebyshev distance.
pub const ORDERS: [f64; 6] = [1.0, 2.0, 3.0, 4.0, 8.0, f64::INFINITY];

/// What the decision panel's keys set.
#[derive(Debug, Clone, PartialEq)]
pub struct DecisionSettings {
    pub method: DecisionMethod,
    /// One weight in [0, 1] per objective (asf, pseudo-weights, compromise); the
    /// methods use them relative to each other.
    pub weights: Vec<f64>,
    /// The asf reference point, normalised on the front: per objective 0 is the front's
    /// best value (the ideal point), 1 its worst (the nadir point).
    pub reference: Vec<f64>,
    /// The compromise's order, one of [`ORDERS`].
    pub p: f64,
}

impl DecisionSettings {
    /// The paper's rule; equal weights, the reference at the ideal point, `p = 2`.
    pub fn new(objectives: usize) -> Self {
        let equal = if objectives == 0 {
            0.0
        } else {
            round_to_step(1.0 / objectives as f64, WEIGHT_STEPS)
        };
        Self {
            method: DecisionMethod::NormalisedSum,
            weights: vec![equal; objectives],
            reference: vec![0.0; objectives],
            p: 2.0,
        }
    }

    /// Raises (`steps > 0`) or lowers the weight of `objective`, within [0, 1].
    pub fn adjust_weight(&mut self, objective: usize, steps: i32) {
        if let Some(weight) = self.weights.get_mut(objective) {
            *weight = round_to_step(*weight + f64::from(steps) / WEIGHT_STEPS, WEIGHT_STEPS)
                .clamp(0.0, 1.0);
        }
    }

    /// Moves the reference of `objective` towards the nadir (`steps > 0`) or the ideal.
    pub fn adjust_reference(&mut self, objective: usize, steps: i32) {
        if let Some(reference) = self.reference.get_mut(objective) {
            *reference = round_to_step(
                *reference + f64::from(steps) / REFERENCE_STEPS,
                REFERENCE_STEPS,
            )
            .clamp(REFERENCE_LIMITS[0], REFERENCE_LIMITS[1]);
        }
    }

    /// The next (`steps > 0`) or previous order in [`ORDERS`], stopping at the ends.
    pub fn adjust_p(&mut self, steps: i32) {
        let index = ORDERS.iter().position(|&p| p == self.p).unwrap_or(1) as i32;
        let last = ORDERS.len() as i32 - 1;
        self.p = ORDERS[(index + steps).clamp(0, last) as usize];
    }

    /// `p = 2`, `p = inf`, ... as the panel shows it.
    pub fn p_label(&self) -> String {
        if self.p.is_infinite() {
            "p = inf (Chebyshev)".into()
        } else {
            format!("p = {}", self.p)
        }
    }
}

/// The nearest multiple of `1 / per_unit`, without the drift of repeated additions
/// (0.1 + 0.2 ...): `k / per_unit` is the double nearest to the decimal.
fn round_to_step(value: f64, per_unit: f64) -> f64 {
    (value * per_unit).round() / per_unit
}

/// The signature of a [`Decider`]: the settings and the first front's objective vectors
/// (in the order of `ProblemInfo::objectives`, as displayed) to the index of the chosen
/// member, or a message saying what is wrong and what to change.
pub type DecideFn = dyn Fn(&DecisionSettings, &[Vec<f64>]) -> Result<usize, String> + Send + Sync;

/// Chooses a design of the first front; supplied by the optimiser side.
#[derive(Clone)]
pub struct Decider(Arc<DecideFn>);

impl Decider {
    pub fn new(
        decide: impl Fn(&DecisionSettings, &[Vec<f64>]) -> Result<usize, String> + Send + Sync + 'static,
    ) -> Self {
        Decider(Arc::new(decide))
    }

    /// The chosen member's index into `front`; an index outside the front is an error
    /// rather than a panic later.
    pub fn decide(&self, settings: &DecisionSettings, front: &[Vec<f64>]) -> Result<usize, String> {
        let index = (self.0)(settings, front)?;
        if index < front.len() {
            Ok(index)
        } else {
            Err(format!(
                "the decider chose design {index} of a front of {}",
                front.len()
            ))
        }
    }
}

impl fmt::Debug for Decider {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Decider")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_method_cycles_both_ways_through_all_five() {
        let mut method = DecisionMethod::NormalisedSum;
        let mut seen = vec![method];
        for _ in 0..5 {
            method = method.offset(1);
            seen.push(method);
        }
        assert_eq!(&seen[..5], &DecisionMethod::ALL);
        assert_eq!(seen[5], DecisionMethod::NormalisedSum);
        assert_eq!(
            DecisionMethod::NormalisedSum.offset(-1),
            DecisionMethod::Compromise
        );
    }

    #[test]
    fn weights_move_in_steps_within_zero_and_one() {
        let mut settings = DecisionSettings::new(5);
        assert_eq!(settings.weights, vec![0.2; 5]);
        settings.adjust_weight(1, 3);
        assert_eq!(settings.weights[1], 0.35);
        for _ in 0..30 {
            settings.adjust_weight(1, 1);
            settings.adjust_weight(2, -1);
        }
        assert_eq!((settings.weights[1], settings.weights[2]), (1.0, 0.0));
        settings.adjust_weight(9, 1);
        assert_eq!(settings.weights.len(), 5, "no objective 9: nothing changes");
    }

    #[test]
    fn the_reference_moves_in_normalised_steps_within_its_limits() {
        let mut settings = DecisionSettings::new(2);
        settings.adjust_reference(0, 4);
        assert_eq!(settings.reference, vec![0.2, 0.0]);
        for _ in 0..100 {
            settings.adjust_reference(1, -1);
        }
        assert_eq!(settings.reference[1], REFERENCE_LIMITS[0]);
    }

    #[test]
    fn p_steps_through_the_orders_and_stops_at_the_ends() {
        let mut settings = DecisionSettings::new(2);
        assert_eq!(settings.p_label(), "p = 2");
        settings.adjust_p(-5);
        assert_eq!(settings.p, 1.0);
        settings.adjust_p(10);
        assert!(settings.p.is_infinite());
        assert_eq!(settings.p_label(), "p = inf (Chebyshev)");
    }

    #[test]
    fn a_decider_choosing_outside_the_front_is_an_error() {
        let wild = Decider::new(|_, _| Ok(7));
        let front = vec![vec![0.0, 1.0]];
        let error = wild
            .decide(&DecisionSettings::new(2), &front)
            .expect_err("index 7 of 1");
        assert!(error.contains("design 7 of a front of 1"), "{error}");
    }
}
