//! Times the model the way an optimisation uses it and prints the objectives of the
//! paper's design point F: `cargo run --release -p vehicle5dof --example model_speed`.
//!
//! "cached" re-runs one design (the discretisation is reused: the recurrence, the
//! aggregates and the restart); "new design" changes `k_ss` every evaluation, so each
//! one also pays for the matrix exponential, as in an optimisation.

use std::hint::black_box;
use std::time::Instant;

use vehicle5dof::model::{ExternalRoad, Parameters, RoadType, Simulator};

const HORIZON: f64 = 5.0;
const EVALUATIONS: usize = 20_000;

fn design_f() -> Parameters {
    Parameters {
        k_ss: 50976.6,
        c_ss: 2396.39,
        k_s1: 10006.5,
        c_s1: 1968.389,
        k_s2: 19998.6,
        c_s2: 1997.248,
        r: 0.459830,
        ..Parameters::default()
    }
}

/// (median, best) time of one evaluation (initialize, one 5 s step, read the outputs)
/// over `EVALUATIONS` evaluations timed one by one, in seconds. Timing each one alone
/// keeps the figures meaningful on a shared machine, where a long batch always
/// includes other processes' time slices.
fn seconds_per_evaluation(sim: &mut Simulator, vary_design: bool) -> (f64, f64) {
    let base = design_f();
    let mut times: Vec<f64> = (0..EVALUATIONS)
        .map(|i| {
            let mut p = base.clone();
            if vary_design {
                p.k_ss += i as f64;
            }
            let start = Instant::now();
            sim.initialize(&p, 0.0).expect("valid design");
            sim.do_step(HORIZON, &ExternalRoad::default())
                .expect("valid step");
            black_box(sim.outputs());
            start.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    (times[EVALUATIONS / 2], times[0])
}

fn print_objectives(label: &str, p: &Parameters) {
    let mut sim = Simulator::new();
    sim.initialize(p, 0.0).expect("valid design");
    sim.do_step(HORIZON, &ExternalRoad::default())
        .expect("valid step");
    let o = sim.outputs();
    println!(
        "{label}: peak_acc_seat {:.6} m/s^2, peak_v_1 {:.6} m/s, peak_v_2 {:.6} m/s, \
         peak_d_1 {:.6} m, peak_d_2 {:.6} m, rms_acc_seat {:.6} m/s^2, acc_seat in [{:.6}, {:.6}]",
        o.peak_acc_seat,
        o.peak_v_1,
        o.peak_v_2,
        o.peak_d_1,
        o.peak_d_2,
        o.rms_acc_seat,
        o.min_acc_seat,
        o.max_acc_seat
    );
}

fn main() {
    print_objectives("design F, random road seed 1, 5 s", &design_f());
    let bump = Parameters {
        road_type: RoadType::DoubleBump,
        v_0: 10.0,
        a: 0.0,
        ..design_f()
    };
    print_objectives("design F, double bump at 10 m/s, 5 s", &bump);

    let steps = (HORIZON / design_f().h_internal).round();
    let mut sim = Simulator::new();
    for (label, vary_design) in [("cached design", false), ("new design each eval", true)] {
        let (median, best) = seconds_per_evaluation(&mut sim, vary_design);
        println!(
            "{label}: median {:.1} ns/step = {:.4} ms/eval, best {:.1} ns/step = {:.4} ms/eval \
             ({EVALUATIONS} evaluations of {steps} steps)",
            median / steps * 1e9,
            median * 1e3,
            best / steps * 1e9,
            best * 1e3
        );
    }
}
