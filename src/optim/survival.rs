//! NSGA-II survival (Deb et al. 2002): non-dominated sorting, crowding distance and the
//! truncation of a merged population to its best `n` members.
//!
//! Three sorts give the same fronts: Deb's `O(M N^2)` fast non-dominated sort, kept as the
//! test oracle; for two objectives a sort by `f1` followed by a sweep that places each
//! point in its front by binary search (Jensen 2003), `O(N log N)`; for more objectives
//! the efficient non-dominated sort with sequential search (ENS-SS, Zhang et al. 2015),
//! which needs only one-way dominance checks and no dominance lists.
//!
//! Constraints: [`rank_fronts`] sorts by Deb's feasibility rules
//! ([`constrained_dominance`]) without comparing every pair under them: the feasible
//! members are sorted as above; a smaller violation dominates, so the infeasible ones
//! follow in groups of equal violation, least violating first, each group sorted by
//! Pareto dominance; the failed evaluations form one last front. Without constraints
//! every member is feasible and the fronts are the plain Pareto fronts.
//!
//! [`hv_survival`] is the SMS-EMOA alternative to crowding: the front that does not fit
//! is cut by removing its least hypervolume contributor, one at a time.

use std::cmp::Ordering;

use super::indicators::least_contributor_removals;
#[cfg(doc)]
use super::population::constrained_dominance;
use super::population::{Individual, dominance, dominates};

/// Fronts of `points` (all of the same dimension) as lists of indices, best first; each
/// front in increasing index order.
pub fn non_dominated_fronts(points: &[&[f64]]) -> Vec<Vec<usize>> {
    let mut fronts = if points.first().is_some_and(|p| p.len() == 2) {
        two_objective_fronts(points)
    } else {
        ens_fronts(points)
    };
    for front in &mut fronts {
        front.sort_unstable();
    }
    fronts
}

/// Deb's fast non-dominated sort.
pub fn deb_fronts(points: &[&[f64]]) -> Vec<Vec<usize>> {
    deb_fronts_by(points.len(), |i, j| dominance(points[i], points[j]))
}

/// Deb's fast non-dominated sort of `n` items under any dominance relation (`Less`: `i`
/// dominates `j`); the test oracle of the sorts.
pub fn deb_fronts_by(n: usize, relation: impl Fn(usize, usize) -> Ordering) -> Vec<Vec<usize>> {
    let mut dominated_by_count = vec![0usize; n];
    let mut dominates_list: Vec<Vec<usize>> = vec![Vec::new(); n];
    for i in 0..n {
        for j in i + 1..n {
            match relation(i, j) {
                Ordering::Less => {
                    dominates_list[i].push(j);
                    dominated_by_count[j] += 1;
                }
                Ordering::Greater => {
                    dominates_list[j].push(i);
                    dominated_by_count[i] += 1;
                }
                Ordering::Equal => {}
            }
        }
    }
    let mut fronts = Vec::new();
    let mut current: Vec<usize> = (0..n).filter(|&i| dominated_by_count[i] == 0).collect();
    while !current.is_empty() {
        let mut next = Vec::new();
        for &i in &current {
            for &j in &dominates_list[i] {
                dominated_by_count[j] -= 1;
                if dominated_by_count[j] == 0 {
                    next.push(j);
                }
            }
        }
        fronts.push(std::mem::replace(&mut current, next));
    }
    fronts
}

/// Lexicographic order of the points: a dominating point always comes first. `-0.0` is
/// taken as `0.0` (`v + 0.0`), as dominance compares values: in `f64::total_cmp`'s order
/// `(-0.0, 1)` would come before `(0.0, 0.5)`, which dominates it. Points equal in this
/// order have equal values, neither dominates the other and others dominate both
/// alike, so a point's front does not depend on the order of its duplicates (each front
/// is put in index order afterwards) and the sort need not be stable.
fn lexicographic_order(points: &[&[f64]]) -> Vec<usize> {
    // The first objective as an integer key: most pairs differ there, and comparing two
    // integers of one buffer is cheaper than following two points' pointers.
    let mut keyed: Vec<(u64, usize)> = points
        .iter()
        .enumerate()
        .map(|(i, p)| (p.first().map_or(0, |&v| total_order_key(v + 0.0)), i))
        .collect();
    keyed.sort_unstable_by(|a, b| {
        a.0.cmp(&b.0).then_with(|| {
            points[a.1]
                .iter()
                .zip(points[b.1])
                .map(|(x, y)| (x + 0.0).total_cmp(&(y + 0.0)))
                .find(|o| o.is_ne())
                .unwrap_or(Ordering::Equal)
        })
    });
    keyed.into_iter().map(|(_, i)| i).collect()
}

/// An unsigned integer in the order of [`f64::total_cmp`] (the same bit flip).
fn total_order_key(value: f64) -> u64 {
    let bits = value.to_bits();
    // Negative values: flip every bit but the sign, so that larger magnitudes come first;
    // then flip the sign bit, so that negatives come before positives as unsigned.
    let flipped = bits ^ (((bits as i64 >> 63) as u64) >> 1);
    flipped ^ (1 << 63)
}

/// ENS-SS: in lexicographic order only earlier points can dominate a point, so it joins
/// the first front none of whose members dominates it. Members are checked newest first,
/// as they are the likeliest dominators.
fn ens_fronts(points: &[&[f64]]) -> Vec<Vec<usize>> {
    // Fixed sizes for the usual objective counts: the points copied into one buffer of
    // arrays, so that a dominance check is unrolled and follows no pointers (most of
    // the sort's time is these checks: a first-front member is checked against every
    // member of the front).
    match points.first().map_or(0, |p| p.len()) {
        3 => ens_fronts_of::<3>(points),
        4 => ens_fronts_of::<4>(points),
        5 => ens_fronts_of::<5>(points),
        _ => ens_fronts_by(points, |q, p| dominates(points[q], points[p])),
    }
}

/// [`ens_fronts`] of `M`-objective points.
fn ens_fronts_of<const M: usize>(points: &[&[f64]]) -> Vec<Vec<usize>> {
    let fixed: Vec<[f64; M]> = points
        .iter()
        .map(|p| <[f64; M]>::try_from(*p).expect("every point has as many objectives"))
        .collect();
    ens_fronts_by(points, |q, p| dominates_fixed(&fixed[q], &fixed[p]))
}

/// [`dominates`] of two `M`-objective points, without early exit: `a` is nowhere worse
/// (`!(x > y)`, as `dominates` reads it) and somewhere better.
#[inline(always)]
fn dominates_fixed<const M: usize>(a: &[f64; M], b: &[f64; M]) -> bool {
    let (mut worse, mut better) = (false, false);
    for (x, y) in a.iter().zip(b) {
        worse |= x > y;
        better |= x < y;
    }
    better && !worse
}

/// [`ens_fronts`] with `dominates(q, p)` telling whether point `q` dominates point `p`.
fn ens_fronts_by(points: &[&[f64]], dominates: impl Fn(usize, usize) -> bool) -> Vec<Vec<usize>> {
    let mut fronts: Vec<Vec<usize>> = Vec::new();
    for p in lexicographic_order(points) {
        let k = fronts
            .iter()
            .position(|front| !front.iter().rev().any(|&q| dominates(q, p)));
        match k {
            Some(k) => fronts[k].push(p),
            None => fronts.push(vec![p]),
        }
    }
    fronts
}

/// Two-objective sort: in lexicographic `(f1, f2)` order, a point joins the first front
/// whose last member (its smallest `f2`) does not dominate it. "Front k dominates p" is
/// monotone in k, so that front is found by binary search.
fn two_objective_fronts(points: &[&[f64]]) -> Vec<Vec<usize>> {
    let mut fronts: Vec<Vec<usize>> = Vec::new();
    for p in lexicographic_order(points) {
        let k = fronts.partition_point(|front| {
            let last = points[*front.last().expect("fronts are never empty")];
            dominates(last, points[p])
        });
        match fronts.get_mut(k) {
            Some(front) => front.push(p),
            None => fronts.push(vec![p]),
        }
    }
    fronts
}

/// Crowding distance of each member of one front (Deb 2002): the sum over objectives of
/// the normalised gap between its neighbours; the extremes of each objective are infinite.
/// A constant objective adds nothing (no division by a zero range), so duplicates never
/// produce NaN. Ties in an objective are broken by position, deterministically.
pub fn crowding_distances(front: &[&[f64]]) -> Vec<f64> {
    let n = front.len();
    if n <= 2 {
        return vec![f64::INFINITY; n];
    }
    let mut distance = vec![0.0; n];
    let mut order: Vec<usize> = (0..n).collect();
    let mut values = Vec::with_capacity(n);
    for objective in 0..front[0].len() {
        values.clear();
        values.extend(front.iter().map(|p| p[objective]));
        add_normalised_gaps(&values, &mut order, &mut distance);
    }
    distance
}

/// Ranks `population` and keeps its best `n` members: whole fronts while they fit, then
/// the most crowded-apart members of the next front (ties by position). Every survivor
/// gets its rank and crowding distance; failures come last with rank = number of
/// successful fronts. Survivors are ordered by front, then as kept.
pub fn nsga2_survival(population: Vec<Individual>, n: usize) -> Vec<Individual> {
    let mut fronts = rank_fronts(&population);
    let mut slots: Vec<Option<Individual>> = population.into_iter().map(Some).collect();
    let mut survivors = Vec::with_capacity(n);
    for (rank, front) in fronts.iter_mut().enumerate() {
        if survivors.len() >= n {
            break;
        }
        let distances = front_crowding(&slots, front);
        let room = n - survivors.len();
        let order = if front.len() > room {
            most_crowded_apart(&distances, room)
        } else {
            (0..front.len()).collect()
        };
        for k in order {
            let mut member = slots[front[k]].take().expect("each index is in one front");
            member.rank = rank;
            member.crowding = distances[k];
            survivors.push(member);
        }
    }
    survivors
}

/// The positions of the `room` largest `distances`, largest first, ties by position.
fn most_crowded_apart(distances: &[f64], room: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..distances.len()).collect();
    if distances.iter().any(|d| d.is_nan()) {
        // NaN compares equal to everything here, as it always did; the order then
        // depends on the sort, so it stays this one.
        order.sort_by(|&a, &b| {
            distances[b]
                .partial_cmp(&distances[a])
                .unwrap_or(Ordering::Equal)
                .then(a.cmp(&b))
        });
    } else {
        // The same order from integer keys, unique with the position: the bit flip of
        // `total_order_key` reversed, with `-0.0` taken as `0.0` as `partial_cmp` does.
        let mut keyed: Vec<(u64, usize)> = distances
            .iter()
            .enumerate()
            .map(|(k, &d)| (!total_order_key(d + 0.0), k))
            .collect();
        keyed.sort_unstable();
        order = keyed.into_iter().map(|(_, k)| k).collect();
    }
    order.truncate(room);
    order
}

/// Hypervolume-contribution survival (SMS-EMOA's selection, applied `(mu + lambda)`):
/// whole fronts while they fit; the front that does not fit is normalised by its own
/// ideal and nadir point (an objective constant on the front is left unscaled), the
/// reference point is put at `1 + reference_offset` in every normalised objective, and
/// the member with the least exclusive hypervolume contribution is removed, contributions
/// updated, until the front fits (ties: the latest member goes first). When the cut
/// falls in an infeasible front or in the front of failed evaluations, its first members
/// stay: the largest violation goes first, but an infeasible front's members all violate
/// the constraints by the same amount (the less violating ones form earlier fronts, see
/// [`rank_fronts`]), so no contributions are computed for it.
///
/// Returns the kept indices of `population`, by front, each front in index order, with
/// their ranks. Deterministic: no random numbers.
pub fn hv_survival_selection(
    population: &[Individual],
    n: usize,
    reference_offset: f64,
) -> Vec<(usize, usize)> {
    let mut kept = Vec::with_capacity(n);
    for (rank, front) in rank_fronts(population).into_iter().enumerate() {
        let room = n - kept.len();
        if room == 0 {
            break;
        }
        let mut front = front;
        if front.len() > room {
            if population[front[0]].is_feasible() {
                front = least_contributors_removed(population, front, room, reference_offset);
            } else {
                // Infeasible fronts are ordered by violation already (see above).
                front.truncate(room);
            }
        }
        kept.extend(front.into_iter().map(|i| (i, rank)));
    }
    kept
}

/// The `room` members of a feasible `front` left after removing its least hypervolume
/// contributors one at a time, in index order.
fn least_contributors_removed(
    population: &[Individual],
    front: Vec<usize>,
    room: usize,
    reference_offset: f64,
) -> Vec<usize> {
    let points: Vec<&[f64]> = front
        .iter()
        .map(|&i| {
            population[i]
                .objectives()
                .expect("a feasible member was evaluated")
        })
        .collect();
    let normalised = normalise_to_front(&points);
    let reference = vec![1.0 + reference_offset; normalised[0].len()];
    let removed = least_contributor_removals(&normalised, front.len() - room, &reference);
    let mut keep = vec![true; front.len()];
    removed.into_iter().for_each(|k| keep[k] = false);
    front
        .into_iter()
        .zip(keep)
        .filter_map(|(i, k)| k.then_some(i))
        .collect()
}

/// [`hv_survival_selection`] applied: the survivors, each with its rank and its
/// crowding distance within the survivors of its front (for observers; the selection
/// does not use it).
pub fn hv_survival(
    population: Vec<Individual>,
    n: usize,
    reference_offset: f64,
) -> Vec<Individual> {
    let selection = hv_survival_selection(&population, n, reference_offset);
    apply_selection(population, selection)
}

/// The members `selection` names (`(index, rank)`, grouped by rank), in its order, with
/// their ranks and their crowding distances within the kept members of their front.
pub fn apply_selection(
    population: Vec<Individual>,
    selection: Vec<(usize, usize)>,
) -> Vec<Individual> {
    let mut slots: Vec<Option<Individual>> = population.into_iter().map(Some).collect();
    let mut survivors: Vec<Individual> = selection
        .into_iter()
        .map(|(i, rank)| {
            let mut member = slots[i].take().expect("each index is kept once");
            member.rank = rank;
            member
        })
        .collect();
    let mut start = 0;
    while start < survivors.len() {
        let rank = survivors[start].rank;
        let end = start + survivors[start..].partition_point(|s| s.rank == rank);
        let points: Option<Vec<&[f64]>> = survivors[start..end]
            .iter()
            .map(Individual::objectives)
            .collect();
        let distances = points.map_or_else(|| vec![0.0; end - start], |p| crowding_distances(&p));
        for (member, d) in survivors[start..end].iter_mut().zip(distances) {
            member.crowding = d;
        }
        start = end;
    }
    survivors
}

/// Each point mapped to `(f - ideal) / (nadir - ideal)` with the ideal and nadir point of
/// `points`; a constant objective is only shifted.
fn normalise_to_front(points: &[&[f64]]) -> Vec<Vec<f64>> {
    let m = points[0].len();
    let (mut ideal, mut nadir) = (vec![f64::INFINITY; m], vec![f64::NEG_INFINITY; m]);
    for p in points {
        for j in 0..m {
            ideal[j] = ideal[j].min(p[j]);
            nadir[j] = nadir[j].max(p[j]);
        }
    }
    points
        .iter()
        .map(|p| {
            (0..m)
                .map(|j| {
                    let range = nadir[j] - ideal[j];
                    let scale = if range > 0.0 { range } else { 1.0 };
                    (p[j] - ideal[j]) / scale
                })
                .collect()
        })
        .collect()
}

/// Adds one objective's contribution to the crowding distances. Ties are broken by
/// position, so the order is unique and the sort need not be stable.
fn add_normalised_gaps(values: &[f64], order: &mut [usize], distance: &mut [f64]) {
    let n = values.len();
    // Sorting (key, position) pairs gives the order of `total_cmp`, ties by position,
    // without an indirect comparison per step.
    let mut keyed: Vec<(u64, usize)> = values
        .iter()
        .enumerate()
        .map(|(i, &v)| (total_order_key(v), i))
        .collect();
    keyed.sort_unstable();
    for (slot, (_, i)) in order.iter_mut().zip(keyed) {
        *slot = i;
    }
    distance[order[0]] = f64::INFINITY;
    distance[order[n - 1]] = f64::INFINITY;
    let range = values[order[n - 1]] - values[order[0]];
    if range > 0.0 {
        for w in order.windows(3) {
            distance[w[1]] += (values[w[2]] - values[w[0]]) / range;
        }
    }
}

/// The fronts of [`constrained_dominance`], best first, each in index order: the Pareto
/// fronts of the feasible members; then, least violating first, the Pareto fronts of each
/// group of infeasible members of equal violation; then one front of failures (if any).
pub fn rank_fronts(population: &[Individual]) -> Vec<Vec<usize>> {
    let mut feasible = Vec::with_capacity(population.len());
    let (mut infeasible, mut failed) = (Vec::new(), Vec::new());
    for (i, individual) in population.iter().enumerate() {
        match individual.objectives() {
            None => failed.push(i),
            Some(_) if individual.violation > 0.0 => infeasible.push(i),
            Some(_) => feasible.push(i),
        }
    }
    let mut fronts = pareto_fronts(population, &feasible);
    infeasible.sort_by(|&a, &b| {
        population[a]
            .violation
            .total_cmp(&population[b].violation)
            .then(a.cmp(&b))
    });
    for group in infeasible.chunk_by(|&a, &b| population[a].violation == population[b].violation) {
        fronts.extend(pareto_fronts(population, group));
    }
    if !failed.is_empty() {
        fronts.push(failed);
    }
    fronts
}

/// The Pareto fronts of the successfully evaluated `members` (in increasing order), as
/// indices of `population`.
fn pareto_fronts(population: &[Individual], members: &[usize]) -> Vec<Vec<usize>> {
    let points: Vec<&[f64]> = members
        .iter()
        .filter_map(|&i| population[i].objectives())
        .collect();
    non_dominated_fronts(&points)
        .into_iter()
        .map(|front| front.into_iter().map(|k| members[k]).collect())
        .collect()
}

fn front_crowding(slots: &[Option<Individual>], front: &[usize]) -> Vec<f64> {
    let points: Option<Vec<&[f64]>> = front
        .iter()
        .map(|&i| slots[i].as_ref().and_then(Individual::objectives))
        .collect();
    match points {
        Some(points) => crowding_distances(&points),
        None => vec![0.0; front.len()],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::problem::EvalError;
    use crate::optim::rng::seeded;
    use rand::Rng;

    fn random_points(rng: &mut impl Rng, n: usize, m: usize, levels: u32) -> Vec<Vec<f64>> {
        // Few distinct levels force duplicates and ties in every objective.
        (0..n)
            .map(|_| {
                (0..m)
                    .map(|_| f64::from(rng.random_range(0..levels)))
                    .collect()
            })
            .collect()
    }

    #[test]
    fn the_integer_key_orders_as_total_cmp() {
        let mut rng = seeded(3);
        let mut values: Vec<f64> = vec![
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            f64::MAX,
            f64::MIN,
        ];
        values.extend(
            (0..200).map(|_| (rng.random::<f64>() - 0.5) * 10f64.powi(rng.random_range(-30..30))),
        );
        for a in &values {
            for b in &values {
                assert_eq!(
                    total_order_key(*a).cmp(&total_order_key(*b)),
                    a.total_cmp(b),
                    "{a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn the_most_crowded_apart_come_first_ties_by_position() {
        let mut rng = seeded(9);
        let levels = [0.0, -0.0, 0.25, 1.0, 3.0, f64::INFINITY];
        for trial in 0..300 {
            let n = 1 + trial % 40;
            let mut distances: Vec<f64> = (0..n)
                .map(|_| levels[rng.random_range(0..levels.len())])
                .collect();
            if trial % 7 == 0 {
                distances[0] = f64::NAN;
            }
            let mut expected: Vec<usize> = (0..n).collect();
            expected.sort_by(|&a, &b| {
                distances[b]
                    .partial_cmp(&distances[a])
                    .unwrap_or(Ordering::Equal)
                    .then(a.cmp(&b))
            });
            let room = rng.random_range(0..=n);
            expected.truncate(room);
            assert_eq!(
                most_crowded_apart(&distances, room),
                expected,
                "{distances:?}"
            );
        }
    }

    #[test]
    fn the_fixed_size_check_reads_dominance_as_dominates_does() {
        let values = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        let mut rng = seeded(5);
        for _ in 0..5000 {
            let mut pick =
                || std::array::from_fn::<f64, 3, _>(|_| values[rng.random_range(0..values.len())]);
            let (a, b) = (pick(), pick());
            assert_eq!(dominates_fixed(&a, &b), dominates(&a, &b), "{a:?} vs {b:?}");
        }
    }

    #[test]
    fn a_negative_zero_does_not_put_a_dominated_point_first() {
        // (0.0, 0.5) dominates (-0.0, 1.0): the values are compared, not the bits.
        for points in [
            vec![vec![-0.0, 1.0], vec![0.0, 0.5], vec![1.0, 0.0]],
            vec![
                vec![-0.0, 1.0, 1.0],
                vec![0.0, 0.5, 1.0],
                vec![1.0, 0.0, 0.0],
            ],
        ] {
            let refs: Vec<&[f64]> = points.iter().map(Vec::as_slice).collect();
            assert_eq!(non_dominated_fronts(&refs), deb_fronts(&refs));
            assert_eq!(non_dominated_fronts(&refs), vec![vec![1, 2], vec![0]]);
        }
    }

    #[test]
    fn fast_sort_matches_deb_on_random_sets_with_duplicates() {
        let mut rng = seeded(3);
        // 3, 4 and 5 objectives take the fixed-size checks, 6 the general one.
        for &m in &[2usize, 3, 4, 5, 6] {
            for trial in 0..60 {
                let levels = if trial % 2 == 0 { 4 } else { 1000 };
                let pts = random_points(&mut rng, 1 + trial * 3, m, levels);
                let refs: Vec<&[f64]> = pts.iter().map(Vec::as_slice).collect();
                let mut oracle = deb_fronts(&refs);
                oracle.iter_mut().for_each(|f| f.sort_unstable());
                assert_eq!(non_dominated_fronts(&refs), oracle, "m={m} trial={trial}");
                let mut ens = ens_fronts(&refs);
                ens.iter_mut().for_each(|f| f.sort_unstable());
                assert_eq!(ens, oracle, "ENS m={m} trial={trial}");
                if m == 2 {
                    let mut sweep = two_objective_fronts(&refs);
                    sweep.iter_mut().for_each(|f| f.sort_unstable());
                    assert_eq!(sweep, oracle);
                }
            }
        }
    }

    /// A random mix of feasible, infeasible (few violation levels, so ties) and failed
    /// members with few objective levels (so ties in objectives too).
    fn random_mixed(rng: &mut impl Rng, n: usize, m: usize) -> Vec<Individual> {
        use crate::optim::population::tests::{constrained, failed};
        random_points(rng, n, m, 4)
            .into_iter()
            .map(|f| match rng.random_range(0..5) {
                0 => failed(),
                1 | 2 => constrained(&f, &[-1.0, -0.5]),
                _ => {
                    let g = [f64::from(rng.random_range(0..3)) * 0.25, -1.0];
                    constrained(&f, &g)
                }
            })
            .collect()
    }

    #[test]
    fn constrained_fronts_match_deb_under_the_feasibility_rules() {
        use crate::optim::population::constrained_dominance;
        let mut rng = seeded(17);
        for &m in &[2usize, 3] {
            for trial in 0..40 {
                let pop = random_mixed(&mut rng, 1 + trial * 2, m);
                let mut oracle =
                    deb_fronts_by(pop.len(), |i, j| constrained_dominance(&pop[i], &pop[j]));
                oracle.iter_mut().for_each(|f| f.sort_unstable());
                assert_eq!(rank_fronts(&pop), oracle, "m={m} trial={trial}");
            }
        }
    }

    #[test]
    fn survival_of_a_mixed_population_ranks_feasible_infeasible_failed() {
        use crate::optim::population::tests::{constrained, failed};
        let pop = vec![
            failed(),
            constrained(&[0.0, 0.0], &[0.4]),
            constrained(&[3.0, 3.0], &[-1.0]),
            constrained(&[5.0, 5.0], &[0.1]),
            constrained(&[1.0, 4.0], &[-0.5]),
            constrained(&[4.0, 1.0], &[0.0]),
            constrained(&[9.0, 0.0], &[0.1]),
        ];
        let kept = nsga2_survival(pop.clone(), 6);
        let x: Vec<(Vec<f64>, usize)> = kept
            .iter()
            .map(|i| (i.objectives().map_or(vec![], <[f64]>::to_vec), i.rank))
            .collect();
        assert_eq!(
            x,
            vec![
                (vec![3.0, 3.0], 0),
                (vec![1.0, 4.0], 0),
                (vec![4.0, 1.0], 0),
                (vec![5.0, 5.0], 1),
                (vec![9.0, 0.0], 1),
                (vec![0.0, 0.0], 2),
            ]
        );
        // Room for all: the failure comes last, below the worst infeasible design.
        let all = nsga2_survival(pop.clone(), 7);
        assert!(all[6].objectives().is_none());
        assert_eq!(all[6].rank, 3);
        // Room for four: the two members of the infeasible front violate equally, so
        // crowding (both infinite), then position, decides.
        let four = nsga2_survival(pop, 4);
        assert_eq!(four[3].objectives(), Some(&[5.0, 5.0][..]));
    }

    #[test]
    fn all_infeasible_survival_keeps_the_least_violating_and_x_best_exists() {
        use crate::optim::population::tests::constrained;
        use crate::optim::population::{
            Feasibility, feasibility, first_front, first_front_indices,
        };
        let pop: Vec<Individual> = [0.5, 0.2, 0.9, 0.2, 0.7]
            .iter()
            .enumerate()
            .map(|(k, &g)| constrained(&[k as f64, 4.0 - k as f64], &[g]))
            .collect();
        for kept in [
            nsga2_survival(pop.clone(), 3),
            hv_survival(pop.clone(), 3, 1.0),
        ] {
            let violations: Vec<f64> = kept.iter().map(|i| i.violation).collect();
            assert_eq!(violations, vec![0.2, 0.2, 0.5]);
            assert_eq!(kept.iter().map(|i| i.rank).collect::<Vec<_>>(), [0, 0, 1]);
            assert_eq!(
                first_front_indices(&kept),
                vec![0, 1],
                "x_best from the least violating"
            );
            assert_eq!(first_front(&kept).count(), 0, "nothing feasible to report");
            assert_eq!(feasibility(&kept), Feasibility::Infeasible(&kept[0]));
        }
    }

    #[test]
    fn hv_survival_cuts_an_infeasible_front_by_violation_not_contribution() {
        use crate::optim::population::tests::constrained;
        // Feasible: (0, 4) and (4, 0); then violation 0.1 (two, mutually non-dominated),
        // 0.2 and 0.3, whose fronts follow by violation although (1, 1) dominates the
        // 0.1 group in objectives.
        let pop = vec![
            constrained(&[0.0, 4.0], &[-1.0]),
            constrained(&[3.0, 3.0], &[0.3]),
            constrained(&[1.0, 1.0], &[0.2]),
            constrained(&[2.0, 9.0], &[0.1]),
            constrained(&[9.0, 2.0], &[0.1]),
            constrained(&[4.0, 0.0], &[-1.0]),
        ];
        assert_eq!(
            hv_survival_selection(&pop, 5, 1.0),
            vec![(0, 0), (5, 0), (3, 1), (4, 1), (2, 2)]
        );
        // The cut in the 0.1 front keeps its first member.
        assert_eq!(
            hv_survival_selection(&pop, 3, 1.0),
            vec![(0, 0), (5, 0), (3, 1)]
        );
    }

    #[test]
    fn fronts_respect_dominance() {
        let pts = [
            vec![1.0, 1.0],
            vec![2.0, 2.0],
            vec![0.0, 3.0],
            vec![1.0, 1.0],
            vec![3.0, 3.0],
        ];
        let refs: Vec<&[f64]> = pts.iter().map(Vec::as_slice).collect();
        assert_eq!(
            non_dominated_fronts(&refs),
            vec![vec![0, 2, 3], vec![1], vec![4]]
        );
    }

    #[test]
    fn crowding_on_a_known_front() {
        let pts = [
            vec![0.0, 4.0],
            vec![1.0, 3.0],
            vec![3.0, 1.0],
            vec![4.0, 0.0],
        ];
        let refs: Vec<&[f64]> = pts.iter().map(Vec::as_slice).collect();
        let d = crowding_distances(&refs);
        assert_eq!(d[0], f64::INFINITY);
        assert_eq!(d[3], f64::INFINITY);
        assert!((d[1] - 1.5).abs() < 1e-12, "{d:?}");
        assert!((d[2] - 1.5).abs() < 1e-12, "{d:?}");
    }

    #[test]
    fn crowding_with_duplicates_and_constant_objective_has_no_nan() {
        let pts = [
            vec![1.0, 1.0],
            vec![1.0, 1.0],
            vec![1.0, 1.0],
            vec![1.0, 1.0],
        ];
        let refs: Vec<&[f64]> = pts.iter().map(Vec::as_slice).collect();
        let d = crowding_distances(&refs);
        assert!(d.iter().all(|v| !v.is_nan()));
        assert_eq!(d.iter().filter(|v| v.is_infinite()).count(), 2);
    }

    #[test]
    fn survival_keeps_best_fronts_and_ranks_failures_last() {
        let mk = |f: Option<[f64; 2]>| {
            Individual::new(
                vec![0.0],
                f.map(|v| v.to_vec()).ok_or(EvalError {
                    message: "failed".into(),
                }),
            )
        };
        let pop = vec![
            mk(None),
            mk(Some([3.0, 3.0])),
            mk(Some([0.0, 2.0])),
            mk(Some([1.0, 1.0])),
            mk(Some([2.0, 0.0])),
            mk(Some([1.5, 1.5])),
        ];
        let kept = nsga2_survival(pop.clone(), 4);
        let objs: Vec<_> = kept
            .iter()
            .map(|i| i.objectives().map(|o| o.to_vec()))
            .collect();
        assert_eq!(
            objs[..3],
            [
                Some(vec![0.0, 2.0]),
                Some(vec![1.0, 1.0]),
                Some(vec![2.0, 0.0])
            ]
        );
        assert_eq!(objs[3], Some(vec![1.5, 1.5]));
        assert_eq!(
            kept.iter().map(|i| i.rank).collect::<Vec<_>>(),
            vec![0, 0, 0, 1]
        );
        let all = nsga2_survival(pop, 6);
        assert!(all[5].objectives().is_none());
        assert_eq!(all[5].rank, 3);
    }

    fn evaluated(points: &[[f64; 2]]) -> Vec<Individual> {
        points
            .iter()
            .map(|f| Individual::new(vec![0.0], Ok(f.to_vec())))
            .collect()
    }

    fn kept_objectives(kept: &[Individual]) -> Vec<Vec<f64>> {
        kept.iter()
            .map(|i| i.objectives().expect("evaluated").to_vec())
            .collect()
    }

    #[test]
    fn hv_survival_removes_the_least_contributor_of_the_cut_front() {
        // One front of five plus a dominated point. Normalised by the front's ideal (0, 0)
        // and nadir (4, 4) with the reference at (2, 2), (1.5, 2.6) owns
        // 0.125 x 0.1 = 0.0125, less than anyone else ((1, 3) owns 0.03125).
        let pop = evaluated(&[
            [0.0, 4.0],
            [1.0, 3.0],
            [3.0, 3.0],
            [1.5, 2.6],
            [2.0, 2.0],
            [4.0, 0.0],
        ]);
        assert_eq!(
            hv_survival_selection(&pop, 4, 1.0),
            vec![(0, 0), (1, 0), (4, 0), (5, 0)]
        );
        let kept = hv_survival(pop.clone(), 4, 1.0);
        assert_eq!(
            kept_objectives(&kept),
            vec![
                vec![0.0, 4.0],
                vec![1.0, 3.0],
                vec![2.0, 2.0],
                vec![4.0, 0.0]
            ]
        );
        assert!(kept.iter().all(|i| i.rank == 0));
        assert_eq!(kept[0].crowding, f64::INFINITY);
        assert!(kept[1].crowding.is_finite());
        // Room for the whole front: the dominated point is cut, as by NSGA-II.
        let five: Vec<usize> = hv_survival_selection(&pop, 5, 1.0)
            .iter()
            .map(|&(i, _)| i)
            .collect();
        assert_eq!(five, vec![0, 1, 3, 4, 5]);
        // And room for all: it is kept with rank 1.
        assert_eq!(hv_survival_selection(&pop, 6, 1.0)[5], (2, 1));
    }

    #[test]
    fn hv_survival_breaks_ties_by_removing_the_latest_member() {
        // Symmetric staircase: (1, 2) and (2, 1) own the same volume.
        let pop = evaluated(&[[0.0, 3.0], [1.0, 2.0], [2.0, 1.0], [3.0, 0.0]]);
        let kept: Vec<usize> = hv_survival_selection(&pop, 3, 1.0)
            .iter()
            .map(|&(i, _)| i)
            .collect();
        assert_eq!(kept, vec![0, 1, 3]);
        // Duplicates own nothing: the later copy goes first.
        let pop = evaluated(&[[0.0, 3.0], [1.0, 1.0], [3.0, 0.0], [1.0, 1.0]]);
        let kept: Vec<usize> = hv_survival_selection(&pop, 3, 1.0)
            .iter()
            .map(|&(i, _)| i)
            .collect();
        assert_eq!(kept, vec![0, 1, 2]);
    }

    #[test]
    fn hv_survival_of_a_dominated_chain_keeps_the_best_fronts() {
        // Every point is dominated by the one before it: one point per front.
        let pop = evaluated(&[[3.0, 3.0], [1.0, 1.0], [2.0, 2.0], [4.0, 4.0]]);
        assert_eq!(hv_survival_selection(&pop, 2, 1.0), vec![(1, 0), (2, 1)]);
        // The cut falls in a front whose members are all dominated by the first.
        let pop = evaluated(&[[0.0, 0.0], [1.0, 3.0], [2.0, 2.1], [3.0, 1.0]]);
        assert_eq!(
            hv_survival_selection(&pop, 3, 1.0),
            vec![(0, 0), (1, 1), (3, 1)]
        );
    }

    #[test]
    fn hv_survival_with_a_constant_objective_and_failures() {
        // Three equal points form one front, constant in both objectives (so only
        // shifted by the normalisation); each owns nothing and the latest goes.
        let mut pop = evaluated(&[[1.0, 1.0], [1.0, 1.0], [1.0, 1.0]]);
        pop.push(Individual::new(
            vec![0.0],
            Err(EvalError {
                message: "failed".into(),
            }),
        ));
        pop.push(Individual::new(
            vec![1.0],
            Err(EvalError {
                message: "failed".into(),
            }),
        ));
        assert_eq!(hv_survival_selection(&pop, 2, 1.0), vec![(0, 0), (1, 0)]);
        // The cut in the failures' front keeps the first failure.
        let kept = hv_survival_selection(&pop, 4, 1.0);
        assert_eq!(kept, vec![(0, 0), (1, 0), (2, 0), (3, 1)]);
        let survivors = hv_survival(pop, 4, 1.0);
        assert!(survivors[3].objectives().is_none());
        assert_eq!(survivors[3].x, vec![0.0]);
    }
}
