//! The Mamdani fuzzy controller of MODEL.md §5 that sets the mutation factor `F` from the
//! normalised generation and the population diversity.
//!
//! It knows nothing of differential evolution: it maps two inputs on [0, 1] to one output
//! on [0, 1] with triangular sets, AND = min, implication = min (clipping), aggregation =
//! max and an exact centroid. The aggregated set is piecewise linear, so the centroid is
//! integrated segment by segment between all its breakpoints (set vertices, clipping points
//! and intersections of clipped sets); no grid is involved.

use serde::{Deserialize, Serialize};

/// A triangular fuzzy set `(a, b, c)`: 0 outside `[a, c]`, 1 at `b`, linear in between.
/// `a == b` or `b == c` gives a shoulder.
/// Serialisable for a UI that draws the sets (not deserialisable: the sets are constants).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TriangularSet {
    /// Linguistic label, e.g. `Low`.
    pub name: &'static str,
    /// Left foot.
    pub a: f64,
    /// Peak.
    pub b: f64,
    /// Right foot.
    pub c: f64,
}

impl TriangularSet {
    /// Degree of membership of `x`, in [0, 1].
    pub fn membership(&self, x: f64) -> f64 {
        if x < self.a || x > self.c {
            0.0
        } else if x <= self.b {
            if self.b > self.a {
                (x - self.a) / (self.b - self.a)
            } else {
                1.0
            }
        } else if self.c > self.b {
            (self.c - x) / (self.c - self.b)
        } else {
            1.0
        }
    }

    /// The straight lines `mu = slope * x + intercept` that carry the set's sloped sides.
    fn side_lines(&self) -> impl Iterator<Item = Line> {
        let rising = (self.b > self.a).then(|| Line::through((self.a, 0.0), (self.b, 1.0)));
        let falling = (self.c > self.b).then(|| Line::through((self.b, 1.0), (self.c, 0.0)));
        rising.into_iter().chain(falling)
    }
}

/// The input sets shared by both inputs (generation and diversity).
pub const INPUT_SETS: [TriangularSet; 3] = [
    TriangularSet {
        name: "Low",
        a: 0.0,
        b: 0.0,
        c: 0.5,
    },
    TriangularSet {
        name: "Medium",
        a: 0.0,
        b: 0.5,
        c: 1.0,
    },
    TriangularSet {
        name: "High",
        a: 0.5,
        b: 1.0,
        c: 1.0,
    },
];

/// The output sets of the mutation factor.
pub const OUTPUT_SETS: [TriangularSet; 5] = [
    TriangularSet {
        name: "Very Low",
        a: 0.0,
        b: 0.0,
        c: 0.25,
    },
    TriangularSet {
        name: "Low",
        a: 0.0,
        b: 0.25,
        c: 0.5,
    },
    TriangularSet {
        name: "Medium",
        a: 0.25,
        b: 0.5,
        c: 0.75,
    },
    TriangularSet {
        name: "High",
        a: 0.5,
        b: 0.75,
        c: 1.0,
    },
    TriangularSet {
        name: "Very High",
        a: 0.75,
        b: 1.0,
        c: 1.0,
    },
];

/// `RULES[generation set][diversity set]` is the index of the output set in
/// [`OUTPUT_SETS`] (the paper's Table 1): early and diverse means a large `F`.
pub const RULES: [[usize; 3]; 3] = [[2, 3, 4], [1, 2, 3], [0, 1, 2]];

/// Everything the controller computed for one pair of inputs, for display and logs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FuzzyState {
    /// Normalised generation `g / G_max`, clipped to [0, 1].
    pub generation: f64,
    /// Normalised diversity, clipped to [0, 1].
    pub diversity: f64,
    /// Membership of `generation` in Low, Medium, High.
    pub generation_memberships: [f64; 3],
    /// Membership of `diversity` in Low, Medium, High.
    pub diversity_memberships: [f64; 3],
    /// `firing_strengths[g][d]`: strength of the rule (generation set g, diversity set d).
    pub firing_strengths: [[f64; 3]; 3],
    /// Clipping level of each output set (max over the rules that conclude it).
    pub output_activations: [f64; 5],
    /// The aggregated output set as `(x, mu)` breakpoints, sorted by `x`, from 0 to 1;
    /// linear between breakpoints.
    pub aggregated: Vec<(f64, f64)>,
    /// The defuzzified output (centroid of `aggregated`).
    pub mutation_factor: f64,
}

/// Runs the controller for `generation` and `diversity` (both clipped to [0, 1]).
pub fn infer(generation: f64, diversity: f64) -> FuzzyState {
    let generation = clip_unit(generation);
    let diversity = clip_unit(diversity);
    let generation_memberships = INPUT_SETS.map(|s| s.membership(generation));
    let diversity_memberships = INPUT_SETS.map(|s| s.membership(diversity));
    let mut firing_strengths = [[0.0; 3]; 3];
    let mut output_activations = [0.0_f64; 5];
    for (g, row) in RULES.iter().enumerate() {
        for (d, &output) in row.iter().enumerate() {
            let strength = generation_memberships[g].min(diversity_memberships[d]);
            firing_strengths[g][d] = strength;
            output_activations[output] = output_activations[output].max(strength);
        }
    }
    let aggregated = aggregated_breakpoints(&output_activations);
    let mutation_factor = centroid(&aggregated);
    FuzzyState {
        generation,
        diversity,
        generation_memberships,
        diversity_memberships,
        firing_strengths,
        output_activations,
        aggregated,
        mutation_factor,
    }
}

fn clip_unit(x: f64) -> f64 {
    if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) }
}

/// `mu = slope * x + intercept`.
#[derive(Clone, Copy, Debug)]
struct Line {
    slope: f64,
    intercept: f64,
}

impl Line {
    fn through((x0, y0): (f64, f64), (x1, y1): (f64, f64)) -> Line {
        let slope = (y1 - y0) / (x1 - x0);
        Line {
            slope,
            intercept: y0 - slope * x0,
        }
    }

    fn constant(level: f64) -> Line {
        Line {
            slope: 0.0,
            intercept: level,
        }
    }

    fn intersection(&self, other: &Line) -> Option<f64> {
        let ds = self.slope - other.slope;
        (ds != 0.0).then(|| (other.intercept - self.intercept) / ds)
    }
}

/// Value of the aggregated set `max_k min(activation_k, mu_k(x))` at `x`.
fn aggregated_membership(activations: &[f64; 5], x: f64) -> f64 {
    OUTPUT_SETS
        .iter()
        .zip(activations)
        .map(|(set, &level)| set.membership(x).min(level))
        .fold(0.0, f64::max)
}

/// Breakpoints of the aggregated set. Between two consecutive candidates every clipped set
/// is linear and no two of them cross, so the maximum is linear too: candidates are the
/// set vertices and every intersection of the lines that carry the clipped sets (sloped
/// sides and clipping levels), which includes the clipping points.
fn aggregated_breakpoints(activations: &[f64; 5]) -> Vec<(f64, f64)> {
    let mut lines = Vec::new();
    let mut xs = vec![0.0, 1.0];
    for (set, &level) in OUTPUT_SETS.iter().zip(activations) {
        if level > 0.0 {
            xs.extend([set.a, set.b, set.c]);
            lines.extend(set.side_lines());
            lines.push(Line::constant(level));
        }
    }
    for (i, first) in lines.iter().enumerate() {
        for second in &lines[i + 1..] {
            xs.extend(
                first
                    .intersection(second)
                    .filter(|x| (0.0..=1.0).contains(x)),
            );
        }
    }
    xs.sort_by(f64::total_cmp);
    xs.dedup_by(|a, b| (*a - *b).abs() <= 1e-12);
    xs.into_iter()
        .map(|x| (x, aggregated_membership(activations, x)))
        .collect()
}

/// Centroid of a piecewise-linear membership function given by its breakpoints; 0.5 when
/// the set is empty (no rule fires), the middle of the output range.
fn centroid(points: &[(f64, f64)]) -> f64 {
    let (mut area, mut moment) = (0.0, 0.0);
    for pair in points.windows(2) {
        let ((x0, m0), (x1, m1)) = (pair[0], pair[1]);
        let width = x1 - x0;
        area += width * (m0 + m1) / 2.0;
        moment += width * (x0 * (2.0 * m0 + m1) + x1 * (m0 + 2.0 * m1)) / 6.0;
    }
    if area > 0.0 { moment / area } else { 0.5 }
}

#[cfg(test)]
mod tests {
    use super::*;

    const REFERENCE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/fis_reference.csv");

    #[test]
    fn reproduces_reference_table_to_1e5() {
        let text = std::fs::read_to_string(REFERENCE).expect("read fis_reference.csv");
        let mut rows = 0;
        for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
            let v: Vec<f64> = line
                .split(',')
                .map(|s| s.trim().parse().expect("number"))
                .collect();
            let state = infer(v[0], v[1]);
            assert!(
                (state.mutation_factor - v[2]).abs() <= 1e-5,
                "gen {} div {}: got {} expected {}",
                v[0],
                v[1],
                state.mutation_factor,
                v[2]
            );
            rows += 1;
        }
        assert_eq!(rows, 35);
    }

    #[test]
    fn exact_centroid_matches_a_fine_grid() {
        for &(g, d) in &[(0.13, 0.77), (0.42, 0.05), (0.66, 0.58), (0.97, 0.31)] {
            let state = infer(g, d);
            let n = 200_000;
            let (mut area, mut moment) = (0.0, 0.0);
            for k in 0..=n {
                let x = k as f64 / n as f64;
                let weight = if k == 0 || k == n { 0.5 } else { 1.0 }; // trapezoid rule
                let mu = weight * aggregated_membership(&state.output_activations, x);
                area += mu;
                moment += mu * x;
            }
            let grid = moment / area;
            let exact = state.mutation_factor;
            assert!(
                (exact - grid).abs() < 1e-8,
                "g {g} d {d}: exact {exact} grid {grid}"
            );
        }
    }

    #[test]
    fn breakpoints_span_unit_interval_and_follow_the_set() {
        let state = infer(0.3, 0.6);
        assert_eq!(state.aggregated.first().map(|p| p.0), Some(0.0));
        assert_eq!(state.aggregated.last().map(|p| p.0), Some(1.0));
        for pair in state.aggregated.windows(2) {
            let mid = (pair[0].0 + pair[1].0) / 2.0;
            let interpolated = (pair[0].1 + pair[1].1) / 2.0;
            let exact = aggregated_membership(&state.output_activations, mid);
            assert!(
                (interpolated - exact).abs() < 1e-12,
                "set is not linear on {pair:?}"
            );
        }
    }

    #[test]
    fn rule_strengths_use_min_and_clip_inputs() {
        let state = infer(-1.0, 2.0);
        assert_eq!((state.generation, state.diversity), (0.0, 1.0));
        assert_eq!(state.firing_strengths[0][2], 1.0);
        assert_eq!(state.output_activations, [0.0, 0.0, 0.0, 0.0, 1.0]);
    }
}
