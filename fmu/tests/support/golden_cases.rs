//! The runs behind `tests/data/existing_outputs.txt`: four designs on four roads, each
//! run once as one 5 s step and once in uneven steps that end between grid points, with
//! every output that existed before the W_k and tyre-load measures (issue 18) read at
//! several points. `tests/existing_outputs.rs` compares these against the numbers the
//! unchanged code produced, bit for bit.
#![allow(dead_code)] // the generator uses only part of it

use vehicle5dof::model::{ExternalRoad, Outputs, Parameters, RoadType, Simulator};

/// The 29 outputs of docs/MODEL.md §4, in the model description's order.
pub const EXISTING_NAMES: [&str; 29] = [
    "acc_seat",
    "z_c",
    "z_s",
    "theta",
    "z_1",
    "z_2",
    "v_c",
    "v_s",
    "omega",
    "v_1",
    "v_2",
    "d_1",
    "d_2",
    "z_p1",
    "z_p2",
    "x",
    "speed",
    "peak_acc_seat",
    "peak_v_1",
    "peak_v_2",
    "peak_d_1",
    "peak_d_2",
    "rms_acc_seat",
    "rms_v_1",
    "rms_v_2",
    "rms_d_1",
    "rms_d_2",
    "min_acc_seat",
    "max_acc_seat",
];

pub fn existing(o: &Outputs) -> [f64; 29] {
    [
        o.acc_seat,
        o.z_c,
        o.z_s,
        o.theta,
        o.z_1,
        o.z_2,
        o.v_c,
        o.v_s,
        o.omega,
        o.v_1,
        o.v_2,
        o.d_1,
        o.d_2,
        o.z_p1,
        o.z_p2,
        o.x,
        o.speed,
        o.peak_acc_seat,
        o.peak_v_1,
        o.peak_v_2,
        o.peak_d_1,
        o.peak_d_2,
        o.rms_acc_seat,
        o.rms_v_1,
        o.rms_v_2,
        o.rms_d_1,
        o.rms_d_2,
        o.min_acc_seat,
        o.max_acc_seat,
    ]
}

fn designs() -> Vec<(&'static str, Parameters)> {
    let design = |k_ss, c_ss, k_s1, c_s1, k_s2, c_s2, r| Parameters {
        k_ss,
        c_ss,
        k_s1,
        c_s1,
        k_s2,
        c_s2,
        r,
        ..Parameters::default()
    };
    vec![
        ("default", Parameters::default()),
        (
            "paper_F",
            design(
                50976.6, 2396.39, 10006.5, 1968.389, 19998.6, 1997.248, 0.459830,
            ),
        ),
        (
            "box_low",
            design(50_000.0, 1_000.0, 10_000.0, 500.0, 10_000.0, 500.0, 0.0),
        ),
        (
            "box_high",
            design(
                150_000.0, 4_000.0, 20_000.0, 2_000.0, 20_000.0, 2_000.0, 0.5,
            ),
        ),
    ]
}

fn with_road(p: &Parameters, road: &str) -> Parameters {
    let p = p.clone();
    match road {
        "random" => p,
        "random_seed7_20ms" => Parameters {
            road_seed: 7,
            v_0: 20.0,
            a: 0.0,
            ..p
        },
        "double_bump" => Parameters {
            road_type: RoadType::DoubleBump,
            v_0: 10.0,
            a: 0.0,
            ..p
        },
        "external" => Parameters {
            road_type: RoadType::External,
            ..p
        },
        other => unreachable!("no road {other}"),
    }
}

const ROADS: [&str; 4] = ["random", "random_seed7_20ms", "double_bump", "external"];

/// The master's input at `t` on the external road: two phase-shifted sines with their
/// derivatives.
fn external_at(t: f64) -> ExternalRoad {
    let w = 2.0 * std::f64::consts::PI * 1.3;
    ExternalRoad {
        z_p1: 0.01 * (w * t).sin(),
        z_p2: 0.01 * (w * (t - 0.4)).sin(),
        dz_p1: 0.01 * w * (w * t).cos(),
        dz_p2: 0.01 * w * (w * (t - 0.4)).cos(),
    }
}

/// One record per (design, road, step pattern, reading): its label and the 29 values,
/// with the W_k filter on or off (`iso_weighting`).
pub fn records(iso_weighting: bool) -> Vec<(String, [f64; 29])> {
    let mut records = Vec::new();
    for (design, base) in designs() {
        for road in ROADS {
            let params = Parameters {
                iso_weighting,
                ..with_road(&base, road)
            };
            let patterns: [(&str, Vec<f64>); 2] = [
                ("one_step", vec![5.0]),
                ("uneven", {
                    let mut steps = vec![0.0123; 20];
                    steps.push(1.7);
                    steps.push(0.5);
                    steps
                }),
            ];
            for (pattern, steps) in patterns {
                let mut sim = Simulator::new();
                sim.initialize(&params, 0.0).expect("valid parameters");
                for (i, &h) in steps.iter().enumerate() {
                    sim.do_step(h, &external_at(sim.time()))
                        .expect("valid step");
                    if i == 0 || i == 9 || i + 2 >= steps.len() {
                        records.push((
                            format!("{design} {road} {pattern} step{i}"),
                            existing(&sim.outputs()),
                        ));
                    }
                }
            }
        }
    }
    records
}
