//! Reference aggregates computed by calling the model directly, on the same
//! communication grid as fmpy's `simulate_fmu` (steps to `start + k * interval`, the last
//! one cut at the stop time), so that the fmpy tests can compare the FMU against it.
//!
//! `cargo run --release -p vehicle5dof --example aggregates -- --json
//!  [--road-type 0|1] [--v0 m/s] [--a m/s2] [--seed n] [--stop-time s] [--interval s]`

use std::collections::BTreeMap;
use vehicle5dof::model::{ExternalRoad, Parameters, RoadType, Simulator};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut parameters = Parameters::default();
    let (mut stop_time, mut interval, mut json) = (5.0, 1e-3, false);
    let mut arguments = std::env::args().skip(1);
    while let Some(flag) = arguments.next() {
        if flag == "--json" {
            json = true;
            continue;
        }
        let value = arguments
            .next()
            .ok_or_else(|| format!("{flag} needs a value"))?;
        match flag.as_str() {
            "--road-type" => {
                parameters.road_type = match value.as_str() {
                    "0" => RoadType::Random,
                    "1" => RoadType::DoubleBump,
                    other => {
                        return Err(format!(
                            "--road-type {other}: use 0 (random) or 1 (double bump)"
                        )
                        .into());
                    }
                }
            }
            "--v0" => parameters.v_0 = value.parse()?,
            "--a" => parameters.a = value.parse()?,
            "--seed" => parameters.road_seed = value.parse()?,
            "--stop-time" => stop_time = value.parse()?,
            "--interval" => interval = value.parse()?,
            other => return Err(format!("unknown option {other}").into()),
        }
    }
    let mut simulator = Simulator::new();
    simulator.initialize(&parameters, 0.0)?;
    for (_, step) in fmpy_grid(0.0, stop_time, interval) {
        simulator.do_step(step, &ExternalRoad::default())?;
    }
    let o = simulator.outputs();
    let aggregates = BTreeMap::from([
        ("peak_acc_seat", o.peak_acc_seat),
        ("peak_v_1", o.peak_v_1),
        ("peak_v_2", o.peak_v_2),
        ("peak_d_1", o.peak_d_1),
        ("peak_d_2", o.peak_d_2),
        ("rms_acc_seat", o.rms_acc_seat),
        ("rms_v_1", o.rms_v_1),
        ("rms_v_2", o.rms_v_2),
        ("rms_d_1", o.rms_d_1),
        ("rms_d_2", o.rms_d_2),
        ("min_acc_seat", o.min_acc_seat),
        ("max_acc_seat", o.max_acc_seat),
    ]);
    if json {
        println!("{}", serde_json::to_string(&aggregates)?);
    } else {
        aggregates
            .iter()
            .for_each(|(name, value)| println!("{name:>14} {value:.9e}"));
    }
    Ok(())
}

/// Python's `math.isclose` with its default relative tolerance.
fn isclose(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// The (communication point, step size) pairs of fmpy 0.3's `simulateCS` loop.
fn fmpy_grid(start: f64, stop: f64, interval: f64) -> Vec<(f64, f64)> {
    let (mut time, mut n_steps, mut grid) = (start, 0u64, Vec::new());
    while !(time > stop || isclose(time, stop)) {
        let next_regular_point = start + (n_steps + 1) as f64 * interval;
        let mut next = next_regular_point;
        if next > stop && !isclose(next, stop) {
            next = stop;
        }
        grid.push((time, next - time));
        time = next;
        if isclose(time, next_regular_point) {
            n_steps += 1;
        }
    }
    grid
}
