//! Exclusive hypervolume contributions and the greedy removal of the least contributor,
//! the selection step of SMS-EMOA (Beume, Naujoks, Emmerich 2007).
//!
//! The exclusive contribution of `p` to a set `S` is `HV(S) - HV(S \ {p})`: the volume
//! that only `p` dominates. It is computed as WFG computes it: the box between `p` and
//! the reference minus the hypervolume of the other points "limited" by `p`
//! (`max(q, p)` coordinate-wise), with the exact code of [`hypervolume`].
//!
//! Removing points one at a time can only raise the contributions of those left (the
//! contribution of `p` to `S` is non-increasing in `S`), so a contribution computed
//! against a larger set is a lower bound. [`least_contributor_removals`] uses that:
//! after a removal it recomputes only the current smallest bound, until the smallest is
//! up to date, instead of every contribution. In exact arithmetic it removes the same
//! points as recomputing everything after each removal.

use super::hypervolume::hypervolume_of_rows;

/// The volume only `points[k]` dominates within the box bounded by `reference`
/// (minimisation). Zero when `points[k]` does not strictly dominate the reference, when
/// another point weakly dominates it (a duplicate included), or when it has a
/// non-finite objective.
pub fn exclusive_contribution(points: &[Vec<f64>], k: usize, reference: &[f64]) -> f64 {
    contribution_among(points, 0..points.len(), k, reference)
}

/// The exclusive contribution of `points[k]` to the points `members` (which include
/// `k`), as [`exclusive_contribution`] of those points.
fn contribution_among(
    points: &[Vec<f64>],
    members: impl IntoIterator<Item = usize>,
    k: usize,
    reference: &[f64],
) -> f64 {
    let inside = |q: &[f64]| q.iter().zip(reference).all(|(v, r)| v.is_finite() && v < r);
    let p = &points[k];
    if !inside(p) {
        return 0.0;
    }
    // Points outside the box dominate nothing in it; a NaN must not be limited away
    // (`f64::max` ignores NaN).
    let mut limited: Vec<f64> = Vec::with_capacity(points.len() * reference.len());
    for j in members {
        let q = &points[j];
        if j != k && inside(q) {
            limited.extend(q.iter().zip(p).map(|(a, b)| a.max(*b)));
        }
    }
    let own: f64 = p.iter().zip(reference).map(|(v, r)| r - v).product();
    (own - hypervolume_of_rows(limited, reference)).max(0.0)
}

/// The exclusive contribution of every point (see [`exclusive_contribution`]).
pub fn exclusive_contributions(points: &[Vec<f64>], reference: &[f64]) -> Vec<f64> {
    (0..points.len())
        .map(|k| exclusive_contribution(points, k, reference))
        .collect()
}

/// Removes `count` points one at a time, each time the one with the smallest exclusive
/// contribution to the points still there; returns the removed indices in removal
/// order. Ties are broken by removing the highest index first, so among equals the
/// points that came first stay. `count` is capped at `points.len()`.
pub fn least_contributor_removals(
    points: &[Vec<f64>],
    count: usize,
    reference: &[f64],
) -> Vec<usize> {
    let n = points.len();
    let count = count.min(n);
    let mut alive: Vec<usize> = (0..n).collect();
    let mut bound = exclusive_contributions(points, reference);
    let mut fresh = vec![true; n];
    let mut removed = Vec::with_capacity(count);
    while removed.len() < count {
        // Smallest bound, highest index among equal bounds.
        let position = (0..alive.len())
            .min_by(|&a, &b| {
                bound[alive[a]]
                    .total_cmp(&bound[alive[b]])
                    .then(alive[b].cmp(&alive[a]))
            })
            .expect("fewer removals than points");
        let k = alive[position];
        if fresh[k] {
            alive.remove(position);
            removed.push(k);
            fresh.iter_mut().for_each(|f| *f = false);
        } else {
            bound[k] = contribution_among(points, alive.iter().copied(), k, reference);
            fresh[k] = true;
        }
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::indicators::hypervolume;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Recomputes every contribution after each removal: the definition, as an oracle.
    fn naive_removals(points: &[Vec<f64>], count: usize, reference: &[f64]) -> Vec<usize> {
        let mut alive: Vec<usize> = (0..points.len()).collect();
        let mut removed = Vec::new();
        for _ in 0..count {
            let current: Vec<Vec<f64>> = alive.iter().map(|&i| points[i].clone()).collect();
            let c = exclusive_contributions(&current, reference);
            let position = (0..alive.len())
                .min_by(|&a, &b| c[a].total_cmp(&c[b]).then(alive[b].cmp(&alive[a])))
                .expect("non-empty");
            removed.push(alive.remove(position));
        }
        removed
    }

    #[test]
    fn contributions_of_a_hand_made_staircase() {
        // Reference (4, 4): (1, 3) owns [1,2)x[3,4) = 1, (2, 2) owns [2,3)x[2,3) = 1 and
        // (3, 1) owns [3,4)x[1,2) = 1.
        let points = vec![vec![1.0, 3.0], vec![2.0, 2.0], vec![3.0, 1.0]];
        let c = exclusive_contributions(&points, &[4.0, 4.0]);
        assert_eq!(c, vec![1.0, 1.0, 1.0]);
        let with_middle = vec![
            vec![1.0, 3.0],
            vec![2.0, 2.0],
            vec![3.0, 1.0],
            vec![1.5, 2.5],
        ];
        let c = exclusive_contributions(&with_middle, &[4.0, 4.0]);
        // (1.5, 2.5) alone dominates [1.5, 2) x [2.5, 3): 0.25. (1, 3) keeps [1,1.5)x[3,4)
        // = 0.5; (2, 2) keeps [2,3)x[2,2.5) = 0.5; (3, 1) is unaffected.
        assert_eq!(c, vec![0.5, 0.5, 1.0, 0.25]);
        assert_eq!(
            least_contributor_removals(&with_middle, 1, &[4.0, 4.0]),
            vec![3]
        );
    }

    #[test]
    fn contributions_in_three_objectives_by_hand() {
        // Unit corner points of the simplex and the reference (2, 2, 2): each extreme
        // point (1,0,0) owns the slab where it is the only dominator.
        let points = vec![
            vec![0.0, 1.0, 1.0],
            vec![1.0, 0.0, 1.0],
            vec![1.0, 1.0, 0.0],
        ];
        // (0,1,1) alone dominates x in [0,1), y in [1,2), z in [1,2): 1.
        let c = exclusive_contributions(&points, &[2.0, 2.0, 2.0]);
        assert_eq!(c, vec![1.0, 1.0, 1.0]);
    }

    #[test]
    fn ties_remove_the_highest_index_first() {
        let points = vec![vec![1.0, 3.0], vec![2.0, 2.0], vec![3.0, 1.0]];
        // All three own 1: the last goes; (1, 3) and (2, 2) then own [1,2)x[3,4) = 1
        // and [2,4)x[2,3) = 2.
        assert_eq!(
            least_contributor_removals(&points, 2, &[4.0, 4.0]),
            vec![2, 0]
        );
    }

    #[test]
    fn duplicates_and_dominated_points_contribute_nothing() {
        let points = vec![
            vec![1.0, 1.0],
            vec![1.0, 1.0],
            vec![2.0, 2.0],
            vec![0.5, 3.0],
        ];
        let c = exclusive_contributions(&points, &[4.0, 4.0]);
        assert_eq!(c[0], 0.0);
        assert_eq!(c[1], 0.0);
        assert_eq!(c[2], 0.0);
        assert!((c[3] - 0.5).abs() < 1e-15);
        // The dominated point and one duplicate go first, and then the other duplicate
        // owns its box.
        let removed = least_contributor_removals(&points, 2, &[4.0, 4.0]);
        assert_eq!(removed, vec![2, 1]);
        let left = vec![points[0].clone(), points[3].clone()];
        assert!(exclusive_contribution(&left, 0, &[4.0, 4.0]) > 0.0);
    }

    #[test]
    fn a_set_of_which_all_but_one_are_dominated_keeps_the_dominator() {
        let points = vec![
            vec![2.0, 2.0, 2.0],
            vec![1.0, 1.0, 1.0],
            vec![3.0, 1.5, 2.0],
            vec![1.0, 2.0, 3.0],
        ];
        let c = exclusive_contributions(&points, &[4.0; 3]);
        // (1, 1, 1) owns its box of 27 but what the others also dominate.
        let others = vec![points[0].clone(), points[2].clone(), points[3].clone()];
        assert_eq!(c[1], 27.0 - hypervolume(&others, &[4.0; 3]));
        assert_eq!([c[0], c[2], c[3]], [0.0; 3]);
        let removed = least_contributor_removals(&points, 3, &[4.0; 3]);
        assert_eq!(removed, vec![3, 2, 0]);
    }

    #[test]
    fn points_outside_the_reference_contribute_nothing() {
        let points = vec![vec![0.5, 5.0], vec![1.0, 1.0], vec![f64::NAN, 0.0]];
        let c = exclusive_contributions(&points, &[2.0, 2.0]);
        assert_eq!(c, vec![0.0, 1.0, 0.0]);
    }

    #[test]
    fn contributions_add_up_to_hypervolume_differences() {
        let mut rng = ChaCha8Rng::from_seed([5; 32]);
        for m in 2..=5 {
            for _ in 0..10 {
                let points: Vec<Vec<f64>> = (0..12)
                    .map(|_| (0..m).map(|_| rng.random::<f64>()).collect())
                    .collect();
                let reference = vec![1.1; m];
                let total = hypervolume(&points, &reference);
                for k in 0..points.len() {
                    let mut without = points.clone();
                    without.remove(k);
                    let expected = total - hypervolume(&without, &reference);
                    let got = exclusive_contribution(&points, k, &reference);
                    assert!((expected - got).abs() < 1e-12, "m={m}: {expected} vs {got}");
                }
            }
        }
    }

    #[test]
    fn lazy_removal_matches_recomputing_everything() {
        let mut rng = ChaCha8Rng::from_seed([9; 32]);
        for m in 2..=5 {
            for trial in 0..8 {
                // Points on the simplex are mutually non-dominated, as a last front is.
                let points: Vec<Vec<f64>> = (0..16)
                    .map(|_| {
                        let raw: Vec<f64> = (0..m).map(|_| rng.random::<f64>()).collect();
                        let sum: f64 = raw.iter().sum();
                        raw.iter().map(|v| v / sum).collect()
                    })
                    .collect();
                let reference = vec![1.2; m];
                let count = 4 + trial;
                assert_eq!(
                    least_contributor_removals(&points, count, &reference),
                    naive_removals(&points, count, &reference),
                    "m={m} trial={trial}"
                );
            }
        }
    }

    /// Random sets of the shapes a cut front and its tests produce: coarse values (ties,
    /// duplicates, dominated points), points on the simplex (mutually non-dominated),
    /// chains where every point but the first is dominated, and a point outside the
    /// reference or with a NaN.
    fn shaped_set(rng: &mut ChaCha8Rng, shape: usize, n: usize, m: usize) -> Vec<Vec<f64>> {
        let mut points: Vec<Vec<f64>> = match shape {
            0 => (0..n)
                .map(|_| {
                    (0..m)
                        .map(|_| f64::from(rng.random_range(0..5u8)) / 4.0)
                        .collect()
                })
                .collect(),
            1 => (0..n)
                .map(|_| {
                    let raw: Vec<f64> = (0..m).map(|_| rng.random::<f64>()).collect();
                    let sum: f64 = raw.iter().sum();
                    raw.iter().map(|v| v / sum).collect()
                })
                .collect(),
            _ => {
                let best: Vec<f64> = (0..m).map(|_| 0.2 * rng.random::<f64>()).collect();
                (0..n)
                    .map(|i| {
                        best.iter()
                            .map(|b| {
                                b + if i == 0 {
                                    0.0
                                } else {
                                    rng.random::<f64>() * 0.8
                                }
                            })
                            .collect()
                    })
                    .collect()
            }
        };
        if n > 3 && shape != 1 {
            points[n - 1] = points[1].clone();
            points[2][m - 1] = if shape == 0 { 1.5 } else { f64::NAN };
        }
        points
    }

    #[test]
    fn removes_the_same_points_as_the_vector_per_point_code() {
        use crate::optim::indicators::previous;
        let mut rng = ChaCha8Rng::from_seed([21; 32]);
        for m in 2..=5 {
            for shape in 0..3 {
                for trial in 0..6 {
                    let n = 5 + 5 * trial;
                    let points = shaped_set(&mut rng, shape, n, m);
                    let reference = vec![1.1; m];
                    let now = exclusive_contributions(&points, &reference);
                    let before = previous::exclusive_contributions(&points, &reference);
                    let bits = |c: &[f64]| c.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(&now), bits(&before), "m={m} shape={shape} n={n}");
                    for count in [1, n / 2, n - 1, n] {
                        assert_eq!(
                            least_contributor_removals(&points, count, &reference),
                            previous::least_contributor_removals(&points, count, &reference),
                            "m={m} shape={shape} n={n} count={count}"
                        );
                    }
                }
            }
        }
    }
}
