//! Mutation operators: the DE difference vector and pymoo's polynomial mutation.

use rand::Rng;

/// DE mutant `v = base + F (x_r1 - x_r2)`; `scale` gives `F` per coordinate, so a single
/// factor, a per-individual factor and a jittered per-coordinate factor share one home.
pub fn de_mutant(base: &[f64], r1: &[f64], r2: &[f64], scale: impl Fn(usize) -> f64) -> Vec<f64> {
    (0..base.len())
        .map(|j| base[j] + scale(j) * (r1[j] - r2[j]))
        .collect()
}

/// Polynomial mutation as pymoo 0.6.2's `mut_pm`: each variable mutates with probability
/// `prob_var`; the perturbation uses the distance to both bounds, and the result is
/// clipped to the bounds. Fixed variables (`lower == upper`) never move.
pub fn polynomial_mutation<R: Rng + ?Sized>(
    x: &mut [f64],
    bounds: &[(f64, f64)],
    eta: f64,
    prob_var: f64,
    rng: &mut R,
) {
    let power = 1.0 / (eta + 1.0);
    for (xj, &(lower, upper)) in x.iter_mut().zip(bounds) {
        if rng.random::<f64>() >= prob_var || lower == upper {
            continue;
        }
        let range = upper - lower;
        let delta1 = (*xj - lower) / range;
        let delta2 = (upper - *xj) / range;
        let u: f64 = rng.random();
        let deltaq = if u <= 0.5 {
            let val = 2.0 * u + (1.0 - 2.0 * u) * (1.0 - delta1).powf(eta + 1.0);
            val.powf(power) - 1.0
        } else {
            let val = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * (1.0 - delta2).powf(eta + 1.0);
            1.0 - val.powf(power)
        };
        *xj = (*xj + deltaq * range).clamp(lower, upper);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::rng::seeded;

    #[test]
    fn de_mutant_adds_the_scaled_difference() {
        let v = de_mutant(&[1.0, 2.0], &[3.0, 1.0], &[1.0, 1.0], |_| 0.5);
        assert_eq!(v, vec![2.0, 2.0]);
    }

    #[test]
    fn polynomial_mutation_stays_in_bounds_and_moves_about_prob_var() {
        let bounds = vec![(0.0, 1.0); 10];
        let mut rng = seeded(4);
        let mut moved = 0;
        for _ in 0..1000 {
            let mut x = vec![0.999; 10];
            polynomial_mutation(&mut x, &bounds, 20.0, 0.1, &mut rng);
            assert!(x.iter().all(|v| (0.0..=1.0).contains(v)));
            moved += x.iter().filter(|&&v| v != 0.999).count();
        }
        assert!(
            (800..1200).contains(&moved),
            "moved {moved} of 10000 coordinates"
        );
    }
}
