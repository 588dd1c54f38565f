//! Parent selection: the base vector of MFDE, distinct DE donors and NSGA-II's binary
//! tournament.

use rand::Rng;
use rand::seq::SliceRandom;

#[cfg(doc)]
use crate::optim::population::first_front_indices;
use std::cmp::Ordering;

use crate::optim::population::{Individual, constrained_dominance};

/// A base vector index drawn uniformly from `front`, the indices of the first front of
/// the parents (see [`first_front_indices`]).
pub fn best_of_front<R: Rng + ?Sized>(front: &[usize], rng: &mut R) -> usize {
    front[rng.random_range(0..front.len())]
}

/// `count` distinct indices in `0..n`, all different from `target`, drawn uniformly.
/// Needs `n > count`.
pub fn distinct_donors<R: Rng + ?Sized>(
    n: usize,
    target: usize,
    count: usize,
    rng: &mut R,
) -> Vec<usize> {
    assert!(
        n > count,
        "DE needs more than {count} individuals, population has {n}"
    );
    let mut chosen = Vec::with_capacity(count);
    while chosen.len() < count {
        let r = rng.random_range(0..n);
        if r != target && !chosen.contains(&r) {
            chosen.push(r);
        }
    }
    chosen
}

/// pymoo's binary tournament for NSGA-II (`comp_by_dom_and_crowding`): constrained
/// dominance decides (Deb's feasibility rules, [`constrained_dominance`]; pymoo compares
/// two infeasible ones by violation alone), else the larger crowding distance, else a
/// coin flip. Competitors come from consecutive
/// random permutations, as in pymoo's `TournamentSelection`. Returns `n_select` winners.
pub fn binary_tournament<R: Rng + ?Sized>(
    parents: &[Individual],
    n_select: usize,
    rng: &mut R,
) -> Vec<usize> {
    let n = parents.len();
    let needed = 2 * n_select;
    let mut competitors = Vec::with_capacity(needed + n);
    while competitors.len() < needed {
        let mut perm: Vec<usize> = (0..n).collect();
        perm.shuffle(rng);
        competitors.extend(perm);
    }
    competitors[..needed]
        .chunks_exact(2)
        .map(|pair| tournament_winner(&parents[pair[0]], &parents[pair[1]], pair, rng))
        .collect()
}

fn tournament_winner<R: Rng + ?Sized>(
    a: &Individual,
    b: &Individual,
    pair: &[usize],
    rng: &mut R,
) -> usize {
    match constrained_dominance(a, b) {
        Ordering::Less => return pair[0],
        Ordering::Greater => return pair[1],
        Ordering::Equal => {}
    }
    if a.crowding > b.crowding {
        pair[0]
    } else if b.crowding > a.crowding {
        pair[1]
    } else if rng.random_bool(0.5) {
        pair[0]
    } else {
        pair[1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::population::first_front_indices;
    use crate::optim::rng::seeded;

    #[test]
    fn donors_are_distinct_and_not_the_target() {
        let mut rng = seeded(1);
        for target in 0..4 {
            for _ in 0..200 {
                let d = distinct_donors(4, target, 3, &mut rng);
                assert!(!d.contains(&target));
                assert!(d[0] != d[1] && d[1] != d[2] && d[0] != d[2]);
            }
        }
    }

    #[test]
    fn base_comes_from_the_first_front() {
        let mut pop: Vec<Individual> = (0..6)
            .map(|i| Individual::new(vec![0.0], Ok(vec![f64::from(i)])))
            .collect();
        for (i, ind) in pop.iter_mut().enumerate() {
            ind.rank = usize::from(i % 3 != 0);
        }
        let mut rng = seeded(2);
        let mut seen = [false; 6];
        for _ in 0..200 {
            seen[best_of_front(&first_front_indices(&pop), &mut rng)] = true;
        }
        assert_eq!(seen, [true, false, false, true, false, false]);
    }

    #[test]
    fn tournament_prefers_the_feasible_then_the_less_violating() {
        use crate::optim::population::tests::constrained;
        // The losers' objectives dominate the winners': plain dominance would pick them.
        let feasible_wins = vec![
            constrained(&[0.0, 0.0], &[0.2]),
            constrained(&[9.0, 9.0], &[-0.5]),
        ];
        let less_violating_wins = vec![
            constrained(&[0.0, 0.0], &[0.5]),
            constrained(&[9.0, 9.0], &[0.2]),
        ];
        for pop in [feasible_wins, less_violating_wins] {
            let winners = binary_tournament(&pop, 20, &mut seeded(5));
            assert!(winners.iter().all(|&w| w == 1), "{winners:?}");
        }
    }

    #[test]
    fn tournament_prefers_the_dominating_individual() {
        let pop = vec![
            Individual::new(vec![0.0], Ok(vec![0.0, 0.0])),
            Individual::new(vec![0.0], Ok(vec![1.0, 1.0])),
        ];
        let winners = binary_tournament(&pop, 10, &mut seeded(5));
        assert!(winners.iter().all(|&w| w == 0));
    }
}
