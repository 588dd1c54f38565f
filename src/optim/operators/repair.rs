//! Bound repair of DE mutants (MODEL.md §5 step 3).

use rand::Rng;
use serde::{Deserialize, Serialize};

/// How a coordinate outside its bounds is brought back.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BoundRepair {
    /// The mean of the base vector's coordinate and the violated bound (MODEL.md default).
    #[default]
    Midpoint,
    /// The violated bound.
    Clip,
    /// Mirrored at the violated bound (then clipped if still outside).
    Reflect,
    /// Uniform in the bounds.
    Random,
    /// pymoo's "bounce-back": uniform between the violated bound and the base coordinate.
    BounceBack,
}

impl BoundRepair {
    /// Repairs `mutant` in place; `base` is the vector the mutant was built on.
    pub fn apply<R: Rng + ?Sized>(
        self,
        mutant: &mut [f64],
        base: &[f64],
        bounds: &[(f64, f64)],
        rng: &mut R,
    ) {
        for ((v, &b), &(lower, upper)) in mutant.iter_mut().zip(base).zip(bounds) {
            let bound = if *v < lower {
                lower
            } else if *v > upper {
                upper
            } else {
                continue;
            };
            *v = match self {
                BoundRepair::Midpoint => 0.5 * (b + bound),
                BoundRepair::Clip => bound,
                BoundRepair::Reflect => (2.0 * bound - *v).clamp(lower, upper),
                BoundRepair::Random => lower + rng.random::<f64>() * (upper - lower),
                BoundRepair::BounceBack => bound + rng.random::<f64>() * (b - bound),
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::rng::seeded;

    fn repaired(rule: BoundRepair, v: f64) -> f64 {
        let mut m = [v];
        rule.apply(&mut m, &[0.4], &[(0.0, 1.0)], &mut seeded(1));
        m[0]
    }

    #[test]
    fn each_rule_brings_violations_back() {
        assert_eq!(repaired(BoundRepair::Midpoint, -0.3), 0.2);
        assert_eq!(repaired(BoundRepair::Midpoint, 1.7), 0.7);
        assert_eq!(repaired(BoundRepair::Clip, 1.7), 1.0);
        assert!((repaired(BoundRepair::Reflect, 1.25) - 0.75).abs() < 1e-12);
        assert_eq!(repaired(BoundRepair::Reflect, 5.0), 0.0);
        let r = repaired(BoundRepair::Random, -2.0);
        assert!((0.0..=1.0).contains(&r));
        let bb = repaired(BoundRepair::BounceBack, -2.0);
        assert!((0.0..=0.4).contains(&bb));
    }

    #[test]
    fn feasible_coordinates_are_untouched() {
        for rule in [
            BoundRepair::Midpoint,
            BoundRepair::Clip,
            BoundRepair::Reflect,
            BoundRepair::Random,
        ] {
            assert_eq!(repaired(rule, 0.9), 0.9);
        }
    }
}
