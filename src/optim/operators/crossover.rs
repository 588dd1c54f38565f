//! Crossover operators: DE's binomial crossover and pymoo's simulated binary crossover.

use rand::Rng;

/// Binomial crossover: `u_j = v_j` if `rand <= cr` or `j == j_rand`, else `x_j`. `j_rand`
/// is drawn first, then one uniform number per coordinate, so the child always takes at
/// least one coordinate of the mutant.
pub fn binomial<R: Rng + ?Sized>(target: &[f64], mutant: &[f64], cr: f64, rng: &mut R) -> Vec<f64> {
    let j_rand = rng.random_range(0..target.len());
    (0..target.len())
        .map(|j| {
            if rng.random::<f64>() <= cr || j == j_rand {
                mutant[j]
            } else {
                target[j]
            }
        })
        .collect()
}

/// Parameters of simulated binary crossover, with pymoo 0.6.2's NSGA-II defaults.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SbxParameters {
    /// Distribution index.
    pub eta: f64,
    /// Probability that a mating is crossed at all.
    pub prob: f64,
    /// Per-variable probability of crossing a coordinate.
    pub prob_var: f64,
    /// Per-variable probability of swapping the two children's values.
    pub prob_swap: f64,
}

impl Default for SbxParameters {
    fn default() -> Self {
        SbxParameters {
            eta: 15.0,
            prob: 0.9,
            prob_var: 0.5,
            prob_swap: 0.5,
        }
    }
}

/// Coordinates closer than this are not crossed (pymoo's `eps`).
const SBX_EPS: f64 = 1e-14;

/// Simulated binary crossover as pymoo 0.6.2's `cross_sbx`: two parents give two children,
/// clipped to the bounds.
pub fn sbx<R: Rng + ?Sized>(
    p1: &[f64],
    p2: &[f64],
    bounds: &[(f64, f64)],
    params: &SbxParameters,
    rng: &mut R,
) -> (Vec<f64>, Vec<f64>) {
    let (mut c1, mut c2) = (p1.to_vec(), p2.to_vec());
    if rng.random::<f64>() >= params.prob {
        return (c1, c2);
    }
    for j in 0..p1.len() {
        let (lower, upper) = bounds[j];
        let crossed = rng.random::<f64>() < params.prob_var;
        if !crossed || (p1[j] - p2[j]).abs() <= SBX_EPS || lower == upper {
            continue;
        }
        let (y1, y2) = (p1[j].min(p2[j]), p1[j].max(p2[j]));
        let delta = y2 - y1;
        let u: f64 = rng.random();
        let beta_low = 1.0 + 2.0 * (y1 - lower) / delta;
        let beta_high = 1.0 + 2.0 * (upper - y2) / delta;
        let mut a = 0.5 * ((y1 + y2) - spread_factor(beta_low, params.eta, u) * delta);
        let mut b = 0.5 * ((y1 + y2) + spread_factor(beta_high, params.eta, u) * delta);
        if rng.random::<f64>() < params.prob_swap {
            std::mem::swap(&mut a, &mut b);
        }
        c1[j] = a.clamp(lower, upper);
        c2[j] = b.clamp(lower, upper);
    }
    (c1, c2)
}

/// pymoo's `calc_betaq`: the bounded spread factor for one side.
fn spread_factor(beta: f64, eta: f64, u: f64) -> f64 {
    let alpha = 2.0 - beta.powf(-(eta + 1.0));
    if u <= 1.0 / alpha {
        (u * alpha).powf(1.0 / (eta + 1.0))
    } else {
        (1.0 / (2.0 - u * alpha)).powf(1.0 / (eta + 1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::rng::seeded;

    #[test]
    fn binomial_with_zero_cr_takes_exactly_the_forced_coordinate() {
        let mut rng = seeded(9);
        let mut forced_hits = [0usize; 5];
        for _ in 0..500 {
            let u = binomial(&[0.0; 5], &[1.0; 5], 0.0, &mut rng);
            // rand <= 0 has probability zero: only j_rand comes from the mutant.
            assert_eq!(u.iter().filter(|&&v| v == 1.0).count(), 1);
            forced_hits[u
                .iter()
                .position(|&v| v == 1.0)
                .expect("one mutant coordinate")] += 1;
        }
        assert!(
            forced_hits.iter().all(|&h| h > 50),
            "j_rand not uniform: {forced_hits:?}"
        );
    }

    #[test]
    fn binomial_with_full_cr_is_the_mutant() {
        let u = binomial(&[0.0; 4], &[1.0, 2.0, 3.0, 4.0], 1.0, &mut seeded(1));
        assert_eq!(u, vec![1.0, 2.0, 3.0, 4.0]);
    }

    #[test]
    fn sbx_children_stay_in_bounds() {
        let bounds = vec![(0.0, 1.0); 8];
        let mut rng = seeded(11);
        let params = SbxParameters {
            prob: 1.0,
            ..SbxParameters::default()
        };
        for _ in 0..500 {
            let p1: Vec<f64> = (0..8).map(|_| rng.random()).collect();
            let p2: Vec<f64> = (0..8).map(|_| rng.random()).collect();
            let (c1, c2) = sbx(&p1, &p2, &bounds, &params, &mut rng);
            assert!(c1.iter().chain(&c2).all(|v| (0.0..=1.0).contains(v)));
        }
    }

    #[test]
    fn sbx_far_from_bounds_is_symmetric_about_the_parents_mean() {
        // With distant bounds both sides get the same spread factor.
        let bounds = vec![(-1e6, 1e6); 8];
        let mut rng = seeded(12);
        let params = SbxParameters {
            prob: 1.0,
            prob_var: 1.0,
            ..SbxParameters::default()
        };
        let (p1, p2) = (vec![0.2; 8], vec![0.7; 8]);
        let (c1, c2) = sbx(&p1, &p2, &bounds, &params, &mut rng);
        for j in 0..8 {
            assert!((c1[j] + c2[j] - 0.9).abs() < 1e-9, "{} {}", c1[j], c2[j]);
            assert_ne!(c1[j], 0.2);
        }
    }

    #[test]
    fn sbx_without_crossover_copies_the_parents() {
        let params = SbxParameters {
            prob: 0.0,
            ..SbxParameters::default()
        };
        let (c1, c2) = sbx(
            &[0.1, 0.2],
            &[0.3, 0.4],
            &[(0.0, 1.0); 2],
            &params,
            &mut seeded(1),
        );
        assert_eq!((c1, c2), (vec![0.1, 0.2], vec![0.3, 0.4]));
    }
}
