//! Synthetic but plausible data for trying the UI without an optimiser: the vehicle
//! problem of MODEL.md §1-3 with its literature points, a 30-point first front that closes in
//! over the generations, the fuzzy controller of MODEL.md §5, and seat-acceleration traces.
//! The `demo` example animates it; the snapshot tests render it. Nothing here is a
//! result of the model, and [`decider`] is a stand-in for mfde's decision methods.

use crate::decision::{Decider, DecisionMethod};
use crate::model::*;
use std::time::Duration;

const MAX_GENERATIONS: usize = 240;
/// Members of the first front in every snapshot.
pub const FRONT_SIZE: usize = 30;
const DOMINATED: usize = 50;

/// The five peak objectives, the seven design variables and the 18 literature points.
pub fn problem() -> ProblemInfo {
    let objectives = [
        ("peak_acc_seat", "m/s^2"),
        ("peak_v_1", "m/s"),
        ("peak_v_2", "m/s"),
        ("peak_d_1", "m"),
        ("peak_d_2", "m"),
    ];
    let variables = [
        ("k_ss", "N/m", 50000.0, 150000.0),
        ("c_ss", "N s/m", 1000.0, 4000.0),
        ("k_s1", "N/m", 10000.0, 20000.0),
        ("c_s1", "N s/m", 500.0, 2000.0),
        ("k_s2", "N/m", 10000.0, 20000.0),
        ("c_s2", "N s/m", 500.0, 2000.0),
        ("r", "m", 0.0, 0.5),
    ];
    // Objectives of data/literature_points.csv, reordered to the objective order above.
    let literature: [(&str, [f64; 5]); 18] = [
        ("A", [1.39203, 1.30356, 1.11013, 0.067085, 0.036970]),
        ("B1", [3.29802, 0.703351, 0.649977, 0.0460817, 0.028797]),
        ("B2", [3.08173, 0.728469, 0.626211, 0.044261, 0.024257]),
        ("B3", [2.12941, 1.28811, 0.626469, 0.076021, 0.023296]),
        ("C1", [2.35564, 0.770300, 1.06836, 0.046300, 0.060718]),
        ("C2", [1.62659, 1.30349, 0.626406, 0.065951, 0.023499]),
        ("C3", [2.51411, 0.718504, 1.12987, 0.042630, 0.068094]),
        ("C4", [1.62659, 1.30349, 0.626406, 0.065951, 0.023499]),
        ("C'1", [2.50693, 0.875027, 0.663335, 0.052170, 0.028169]),
        ("C'2", [2.59635, 0.870031, 0.722343, 0.051910, 0.032129]),
        ("C'3", [3.29476, 0.718302, 0.722187, 0.043117, 0.032805]),
        ("C'4", [2.56306, 0.861698, 0.629932, 0.052073, 0.024513]),
        ("C''1", [2.72220, 0.884721, 0.644679, 0.052652, 0.026948]),
        ("C''2", [2.62818, 0.876576, 0.702759, 0.052249, 0.0307688]),
        ("C''3", [3.12842, 0.718101, 0.738786, 0.043108, 0.034027]),
        ("C''4", [2.79624, 0.854808, 0.6263638, 0.051785, 0.024040]),
        ("F", [2.809716, 0.723237, 0.626598, 0.043934, 0.02432]),
        ("F'", [2.832621, 0.866753, 0.645288, 0.051777, 0.027044]),
    ];
    ProblemInfo {
        objectives: objectives
            .iter()
            .map(|(n, u)| Quantity::new(*n, *u))
            .collect(),
        variables: variables
            .iter()
            .map(|&(n, u, lower, upper)| DesignVariable {
                quantity: Quantity::new(n, u),
                lower,
                upper,
            })
            .collect(),
        literature: literature
            .iter()
            .map(|(label, o)| LiteraturePoint {
                label: label.to_string(),
                objectives: o.to_vec(),
            })
            .collect(),
        hypervolume_reference: Some(HypervolumeReference {
            point: vec![4.2, 1.6, 1.4, 0.085, 0.075],
            derived: true,
        }),
    }
}

/// The demo's stand-in for the decision methods `mfde tui` takes from the library:
/// on objectives min-max normalised over the front, normalised-sum is the smallest sum,
/// asf the smallest weighted largest excess over the reference, compromise the smallest
/// weighted L_p distance to the ideal point. Pseudo-weights and the knee are left to
/// mfde and answer with a message, which also shows how the panel reports an error.
pub fn decider() -> Decider {
    Decider::new(|settings, front| {
        let m = front.first().map_or(0, Vec::len);
        let range = |j: usize| {
            let values = front.iter().map(|p| p[j]);
            let lo = values.clone().fold(f64::INFINITY, f64::min);
            let hi = values.fold(f64::NEG_INFINITY, f64::max);
            (lo, (hi - lo).max(f64::MIN_POSITIVE))
        };
        let ranges: Vec<(f64, f64)> = (0..m).map(range).collect();
        let normalised = |p: &[f64]| -> Vec<f64> {
            p.iter()
                .zip(&ranges)
                .map(|(v, (lo, span))| (v - lo) / span)
                .collect()
        };
        let w = &settings.weights;
        let score = |p: &[f64]| -> f64 {
            let f = normalised(p);
            match settings.method {
                DecisionMethod::NormalisedSum => f.iter().sum(),
                DecisionMethod::Asf => (0..m)
                    .map(|j| w[j] * (f[j] - settings.reference[j]))
                    .fold(f64::NEG_INFINITY, f64::max),
                DecisionMethod::Compromise if settings.p.is_infinite() => {
                    (0..m).map(|j| w[j] * f[j]).fold(0.0, f64::max)
                }
                DecisionMethod::Compromise => (0..m)
                    .map(|j| w[j] * f[j].powf(settings.p))
                    .sum::<f64>()
                    .powf(1.0 / settings.p),
                DecisionMethod::PseudoWeights | DecisionMethod::Knee => f64::NAN,
            }
        };
        if matches!(
            settings.method,
            DecisionMethod::PseudoWeights | DecisionMethod::Knee
        ) {
            return Err(format!(
                "{} is not in the demo; `mfde tui` computes it",
                settings.method.name()
            ));
        }
        (0..front.len())
            .min_by(|&a, &b| score(&front[a]).total_cmp(&score(&front[b])))
            .ok_or_else(|| "the first front is empty".to_owned())
    })
}

/// The fractional part of `k * phi`: a deterministic, well-spread sequence in [0, 1).
fn spread(k: usize, phi: f64) -> f64 {
    (k as f64 * phi).fract()
}

fn front_objectives(t: f64) -> Vec<f64> {
    let u = 1.0 - t;
    vec![
        1.35 + 2.0 * t,
        0.70 + 0.60 * u * u,
        0.62 + 0.45 * u * u,
        0.042 + 0.028 * t * t,
        0.023 + 0.04 * t * t,
    ]
}

/// The front approaches its final shape as the generations pass.
fn front(generation: usize) -> Vec<FrontMember> {
    let closing = 1.0 + 0.3 * (-(generation as f64) / 40.0).exp();
    let bounds: Vec<[f64; 2]> = problem()
        .variables
        .iter()
        .map(|v| [v.lower, v.upper])
        .collect();
    (0..FRONT_SIZE)
        .map(|i| {
            let t = i as f64 / (FRONT_SIZE - 1) as f64;
            let variables = bounds
                .iter()
                .enumerate()
                .map(|(j, [lo, hi])| {
                    lo + (hi - lo) * (0.05 + 0.9 * spread(i * 3 + j * 7 + 1, 0.618_034))
                })
                .collect();
            let objectives = front_objectives(t).iter().map(|o| o * closing).collect();
            FrontMember {
                objectives,
                variables,
            }
        })
        .collect()
}

fn population(front: &[FrontMember]) -> Vec<RankedPoint> {
    let first = front.iter().map(|m| RankedPoint {
        objectives: m.objectives.clone(),
        rank: 0,
        feasible: true,
    });
    let dominated = (0..DOMINATED).map(|k| {
        let base = &front[(k * 7) % FRONT_SIZE].objectives;
        let worse = [
            0.08 + 0.5 * spread(k, 0.618_034),
            0.03 + 0.25 * spread(k, 0.414_214),
            0.05,
            0.004,
            0.003,
        ];
        RankedPoint {
            objectives: base.iter().zip(worse).map(|(b, w)| b + w).collect(),
            rank: 1 + k % 4,
            feasible: true,
        }
    });
    first.chain(dominated).collect()
}

/// The smallest sum of min-max normalised objectives over the front (MODEL.md §3).
fn trade_off(front: &[FrontMember]) -> usize {
    let objectives = front[0].objectives.len();
    let range = |j: usize| {
        let values = front.iter().map(|m| m.objectives[j]);
        (
            values.clone().fold(f64::INFINITY, f64::min),
            values.fold(f64::NEG_INFINITY, f64::max),
        )
    };
    let ranges: Vec<(f64, f64)> = (0..objectives).map(range).collect();
    let score = |m: &FrontMember| -> f64 {
        m.objectives
            .iter()
            .zip(&ranges)
            .map(|(v, (lo, hi))| (v - lo) / (hi - lo))
            .sum()
    };
    (0..front.len())
        .min_by(|&a, &b| score(&front[a]).total_cmp(&score(&front[b])))
        .unwrap_or(0)
}

fn degree(t: Triangle, x: f64) -> f64 {
    let rising = if t.b > t.a {
        (x - t.a) / (t.b - t.a)
    } else {
        f64::from(u8::from(x >= t.a))
    };
    let falling = if t.c > t.b {
        (t.c - x) / (t.c - t.b)
    } else {
        f64::from(u8::from(x <= t.c))
    };
    rising.min(falling).clamp(0.0, 1.0)
}

fn set(name: &str, a: f64, b: f64, c: f64) -> FuzzySet {
    FuzzySet {
        name: name.into(),
        triangle: Triangle { a, b, c },
    }
}

/// The controller of MODEL.md §5 evaluated by brute force on a 1001-point grid.
fn fuzzy(generation_input: f64, diversity_input: f64) -> FuzzyState {
    let input_sets = [
        set("Low", 0.0, 0.0, 0.5),
        set("Medium", 0.0, 0.5, 1.0),
        set("High", 0.5, 1.0, 1.0),
    ];
    let output_sets = vec![
        set("Very Low", 0.0, 0.0, 0.25),
        set("Low", 0.0, 0.25, 0.5),
        set("Medium", 0.25, 0.5, 0.75),
        set("High", 0.5, 0.75, 1.0),
        set("Very High", 0.75, 1.0, 1.0),
    ];
    let rule_outputs = [[2, 3, 4], [1, 2, 3], [0, 1, 2]];
    let degrees = |x: f64| input_sets.each_ref().map(|s| degree(s.triangle, x));
    let (generation_degrees, diversity_degrees) =
        (degrees(generation_input), degrees(diversity_input));
    let firing_strengths = generation_degrees.map(|g| diversity_degrees.map(|d| g.min(d)));
    let mu = |x: f64| -> f64 {
        (0..9)
            .map(|k| {
                firing_strengths[k / 3][k % 3]
                    .min(degree(output_sets[rule_outputs[k / 3][k % 3]].triangle, x))
            })
            .fold(0.0, f64::max)
    };
    let aggregated_output: Vec<(f64, f64)> = (0..=1000)
        .map(|i| i as f64 / 1000.0)
        .map(|x| (x, mu(x)))
        .collect();
    let mass: f64 = aggregated_output.iter().map(|p| p.1).sum();
    let centroid = aggregated_output.iter().map(|p| p.0 * p.1).sum::<f64>() / mass;
    FuzzyState {
        generation_input,
        diversity_input,
        input_sets,
        output_sets,
        generation_degrees,
        diversity_degrees,
        rule_outputs,
        firing_strengths,
        aggregated_output,
        centroid,
    }
}

fn diversity_at(generation: usize) -> f64 {
    0.25 + 0.75 * (-(generation as f64) / 60.0).exp()
}

/// The state after `generation`, with two failed evaluations on record.
pub fn snapshot(generation: usize) -> GenerationSnapshot {
    let front = front(generation);
    let fuzzy = fuzzy(
        generation as f64 / MAX_GENERATIONS as f64,
        diversity_at(generation),
    );
    GenerationSnapshot {
        generation,
        max_generations: MAX_GENERATIONS,
        evaluations: 80 * (generation as u64 + 1),
        evaluations_per_second: 1523.0,
        elapsed: Duration::from_millis(53 * (generation as u64 + 1)),
        mutation_factor: fuzzy.centroid,
        diversity: fuzzy.diversity_input,
        fuzzy: Some(fuzzy),
        population: population(&front),
        trade_off: Some(trade_off(&front)),
        first_front: front,
        hypervolume: Some(0.9 * (1.0 - (-(generation as f64 + 1.0) / 40.0).exp())),
        failed_evaluations: 2,
        last_failure: Some("fmi2DoStep returned fmi2Error at t = 3.21 s".into()),
    }
}

/// A plausible seat acceleration for `variables`: decaying oscillation after each bump, or
/// a sum of incommensurate sines for the random road.
pub fn response(variables: &[f64], road: Road) -> TimeResponse {
    let time: Vec<f64> = (0..=500).map(|i| i as f64 * 0.01).collect();
    let seat_acceleration = time
        .iter()
        .map(|&t| match road {
            Road::DoubleBump => [0.5, 1.0]
                .iter()
                .filter(|&&start| t >= start)
                .map(|start| 2.4 * (-(t - start) * 2.2).exp() * (9.0 * (t - start)).sin())
                .sum(),
            Road::Optimisation => {
                0.9 * (7.1 * t).sin() * (0.4 + t / 5.0) + 0.5 * (19.3 * t + 0.7).sin()
            }
        })
        .collect();
    TimeResponse {
        variables: variables.to_vec(),
        road,
        time,
        seat_acceleration,
    }
}
