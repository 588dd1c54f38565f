//! Robust and constrained FMU problems on the real vehicle FMU: scenario sets,
//! statistics over them, output constraints, maximisation, failed scenarios, and every
//! way their configuration can be wrong.

use mfde_test_support as common;

use mfde::experiment::config::ExperimentConfig;
use mfde::experiment::fmu_problem::FmuProblem;
use mfde::experiment::presets::preset;
use mfde::fmi::{Fmu, ModelDescription, read_model_description};
use mfde::optim::problem::Evaluation;
use mfde::optim::problem::Problem;

fn model() -> ModelDescription {
    read_model_description(&common::vehicle_fmu()).expect("model description")
}

/// Seven design variables as in the paper's presets, then `rest`.
fn config(rest: &str) -> String {
    let design = preset("paper-5obj").expect("preset");
    let start = design.find("[[design]]").expect("design");
    let end = design.find("[[objective]]").expect("objective");
    format!(
        "[simulation]\nstop_time = 2.0\nstep = 0.001\n\n{}\n{rest}",
        &design[start..end]
    )
}

fn problem(text: &str, threads: usize) -> FmuProblem {
    let fmu = Fmu::open(&common::vehicle_fmu()).expect("fmu");
    let config = ExperimentConfig::parse(text, "test.toml").expect("parses");
    let spec = config.problem_spec(fmu.model_description()).expect("valid");
    FmuProblem::new(&fmu, spec, threads).expect("pool")
}

fn designs() -> Vec<Vec<f64>> {
    vec![
        vec![
            100_000.0, 2_500.0, 15_000.0, 1_250.0, 15_000.0, 1_250.0, 0.25,
        ],
        vec![50_000.0, 1_000.0, 20_000.0, 500.0, 10_000.0, 2_000.0, 0.0],
        vec![150_000.0, 4_000.0, 10_000.0, 2_000.0, 20_000.0, 500.0, 0.5],
    ]
}

fn values(problem: &FmuProblem, xs: &[Vec<f64>]) -> Vec<Evaluation> {
    problem
        .evaluate_designs(xs)
        .into_iter()
        .map(|r| r.expect("evaluates"))
        .collect()
}

const OBJECTIVES: &str = r#"
[[objective]]
output = "peak_acc_seat"
aggregate = "fmu"

[[objective]]
output = "peak_v_1"
aggregate = "fmu"
statistic = "quantile"
q = 0.75

[[objective]]
output = "peak_d_1"
aggregate = "fmu"
statistic = "max"

[[objective]]
output = "peak_d_2"
aggregate = "fmu"
statistic = "mean_plus_k_sd"
k = 2.0

[[objective]]
output = "acc_seat"
aggregate = "rms"
statistic = "min"
sense = "maximize"

[[constraint]]
output = "peak_v_2"
statistic = "sd"
upper = 0.1
"#;

/// The outputs of [`OBJECTIVES`] (the constraint's last), plainly, for one road.
const PLAIN: &str = r#"
[[objective]]
output = "peak_acc_seat"
aggregate = "fmu"

[[objective]]
output = "peak_v_1"
aggregate = "fmu"

[[objective]]
output = "peak_d_1"
aggregate = "fmu"

[[objective]]
output = "peak_d_2"
aggregate = "fmu"

[[objective]]
output = "acc_seat"
aggregate = "rms"

[[objective]]
output = "peak_v_2"
aggregate = "fmu"
"#;

/// numpy's linear quantile, written out independently of the library's.
fn numpy_quantile(values: &[f64], q: f64) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let h = (sorted.len() - 1) as f64 * q;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

#[test]
fn a_robust_objective_is_the_statistic_of_single_road_evaluations() {
    let robust = problem(
        &config(&format!(
            "[scenarios]\nroad_seed = {{ from = 3, count = 5 }}\n{OBJECTIVES}"
        )),
        2,
    );
    assert_eq!(
        robust.objective_names(),
        [
            "mean_peak_acc_seat",
            "q0.75_peak_v_1",
            "max_peak_d_1",
            "mean+2sd_peak_d_2",
            "min_rms_acc_seat"
        ]
    );
    assert_eq!(robust.maximized(), [false, false, false, false, true]);
    let xs = designs();
    let got = values(&robust, &xs);
    // The same designs, one road at a time, without [scenarios].
    let per_road: Vec<Vec<Evaluation>> = (3..=7)
        .map(|road| {
            let single = problem(
                &config(&format!("[parameters]\nroad_seed = {road}\n{PLAIN}")),
                1,
            );
            assert_eq!(single.objective_names()[0], "peak_acc_seat");
            values(&single, &xs)
        })
        .collect();
    for (d, design) in got.iter().enumerate() {
        let column =
            |k: usize| -> Vec<f64> { per_road.iter().map(|road| road[d].objectives[k]).collect() };
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let sd = |v: &[f64]| {
            let m = mean(v);
            (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
        };
        let acc = column(0);
        assert_eq!(design.objectives[0], mean(&acc), "mean, design {d}");
        assert_eq!(design.objectives[1], numpy_quantile(&column(1), 0.75));
        let d1 = column(2);
        assert_eq!(
            design.objectives[2],
            d1.iter().copied().fold(f64::MIN, f64::max)
        );
        let d2 = column(3);
        assert_eq!(design.objectives[3], mean(&d2) + 2.0 * sd(&d2));
        // Maximised: the optimizer is handed -min over the roads of rms.
        let min_rms = column(4).iter().copied().fold(f64::MAX, f64::min);
        assert!(min_rms > 0.0);
        assert_eq!(design.objectives[4], -min_rms);
        // The constraint: sd over the roads of peak_v_2, normalised by its limit.
        assert_eq!(design.constraints, [(sd(&column(5)) - 0.1) / 0.1]);
    }
}

#[test]
fn scenario_results_do_not_depend_on_the_thread_count() {
    let text = config(&format!(
        "[scenarios]\nroad_seed = {{ from = 1, count = 4 }}\n\n[[scenarios.set]]\nname = \"light\"\nparameters = {{ m_s = 730.0 }}\n\n[[scenarios.set]]\nname = \"heavy\"\nparameters = {{ m_s = 930.0 }}\n{OBJECTIVES}"
    ));
    let one = problem(&text, 1);
    assert_eq!(one.spec().scenarios.len(), 8);
    assert_eq!(one.spec().scenarios.scenarios[1].label, "road_seed=1 heavy");
    assert_eq!(one.spec().scenarios.scenarios[2].label, "road_seed=2 light");
    let two = problem(&text, 2);
    assert_eq!(values(&one, &designs()), values(&two, &designs()));
}

#[test]
fn the_load_sets_reach_the_fmu() {
    let text = |sets: &str| {
        config(&format!(
            "[scenarios]\n{sets}\n[[objective]]\noutput = \"peak_acc_seat\"\naggregate = \"fmu\"\nstatistic = \"max\"\n"
        ))
    };
    let light = problem(
        &text("[[scenarios.set]]\nname = \"light\"\nparameters = { m_s = 730.0 }\n"),
        1,
    );
    let heavy = problem(
        &text("[[scenarios.set]]\nname = \"heavy\"\nparameters = { m_s = 930.0 }\n"),
        1,
    );
    let (l, h) = (values(&light, &designs()), values(&heavy, &designs()));
    assert_ne!(
        l[0].objectives, h[0].objectives,
        "m_s must change the response"
    );
}

#[test]
fn a_failed_scenario_fails_its_design_and_is_counted() {
    // A negative sprung mass is refused by the FMU at initialisation.
    let text = config(
        "[scenarios]\n[[scenarios.set]]\nname = \"ok\"\nparameters = { m_s = 830.0 }\n\n[[scenarios.set]]\nname = \"broken\"\nparameters = { m_s = -1.0 }\n\n[[objective]]\noutput = \"peak_acc_seat\"\naggregate = \"fmu\"\n",
    );
    let robust = problem(&text, 1);
    let results = robust.evaluate_designs(&designs()[..2]);
    for result in &results {
        let error = result
            .as_ref()
            .expect_err("the broken scenario fails the design");
        assert!(
            error.message.contains("scenario 2 (broken)"),
            "{}",
            error.message
        );
    }
    let failures = robust.failures();
    assert_eq!((failures.count, failures.failed_scenarios), (2, 2));
}

#[test]
fn the_robust_presets_resolve() {
    for name in [
        "paper-5obj-robust",
        "paper-5obj-robust-q95",
        "paper-5obj-robust-constrained",
    ] {
        let config = ExperimentConfig::parse(preset(name).expect("preset"), name).expect("parses");
        let spec = config.problem_spec(&model()).expect("valid");
        assert_eq!(spec.scenarios.len(), 16, "{name}");
        assert_eq!(spec.scenarios.parameters[0].name, "road_seed");
        assert_eq!(spec.objectives.len(), 5);
        // road_seed is a scenario parameter; the peaks need no W_k filter.
        let fixed: Vec<(&str, f64)> = spec
            .plan
            .fixed
            .iter()
            .map(|(p, v)| (p.name.as_str(), *v))
            .collect();
        assert_eq!(fixed, [("iso_weighting", 0.0)], "{name}");
        assert_eq!(
            spec.plan.inputs.len(),
            8,
            "7 design variables and road_seed"
        );
    }
    let constrained = ExperimentConfig::parse(
        preset("paper-5obj-robust-constrained").expect("preset"),
        "c",
    )
    .expect("parses")
    .problem_spec(&model())
    .expect("valid");
    assert_eq!(constrained.constraints.len(), 2);
    assert_eq!(constrained.constraints[0].label, "max_peak_d_1");
    assert_eq!(
        constrained.plan.probes.len(),
        5,
        "peak_d_1 and peak_d_2 read once"
    );
}

#[test]
fn the_saved_robust_configuration_reads_back_identically() {
    let text = config(&format!(
        "[scenarios]\nroad_seed = {{ from = 1, count = 4 }}\n\n[[scenarios.set]]\nname = \"heavy\"\nparameters = {{ m_s = 930.0, v_0 = 20.0 }}\n{OBJECTIVES}"
    ));
    let config = ExperimentConfig::parse(&text, "t").expect("parses");
    let saved = config.to_toml().expect("representable");
    assert_eq!(
        ExperimentConfig::parse(&saved, "saved").expect("parses"),
        config
    );
}

fn parse_error(text: &str) -> String {
    ExperimentConfig::parse(text, "test.toml")
        .expect_err("must be rejected")
        .to_string()
}

fn spec_error(text: &str) -> String {
    ExperimentConfig::parse(text, "test.toml")
        .expect("parses")
        .problem_spec(&model())
        .expect_err("must be rejected")
        .to_string()
}

fn assert_mentions(message: &str, parts: &[&str]) {
    for part in parts {
        assert!(message.contains(part), "{part:?} missing from: {message}");
    }
}

const ONE_OBJECTIVE: &str = "[[objective]]\noutput = \"peak_acc_seat\"\naggregate = \"fmu\"\n";

#[test]
fn bad_scenarios_are_refused_with_the_fix() {
    let with = |scenarios: &str| config(&format!("{scenarios}\n{ONE_OBJECTIVE}"));
    assert_mentions(
        &spec_error(&with("[scenarios]\n")),
        &[
            "scenario set is empty",
            "road_seed = { from = 1, count = 16 }",
        ],
    );
    assert_mentions(
        &spec_error(&with("[scenarios]\nroad_seed = { from = 1, count = 0 }\n")),
        &["count = 0", "empty"],
    );
    assert_mentions(
        &spec_error(&with("[scenarios]\nroad_sed = { from = 1, count = 4 }\n")),
        &["scenario parameter `road_sed`", "road_seed"],
    );
    assert_mentions(
        &spec_error(&with(
            "[scenarios]\n[[scenarios.set]]\nname = \"a\"\nparameters = { k_ss = 1.0 }\n",
        )),
        &["`k_ss`", "design variable", "remove it"],
    );
    assert_mentions(
        &spec_error(&with(
            "[parameters]\nroad_seed = 2\n[scenarios]\nroad_seed = { from = 1, count = 4 }\n",
        )),
        &["`road_seed`", "[parameters]", "remove it"],
    );
    assert_mentions(
        &spec_error(&with(
            "[scenarios]\n[[scenarios.set]]\nname = \"a\"\nparameters = { m_s = 1.0 }\n[[scenarios.set]]\nname = \"b\"\nparameters = { v_0 = 1.0 }\n",
        )),
        &["`b` sets `v_0`", "same parameters"],
    );
    assert_mentions(
        &spec_error(&with(
            "[scenarios]\n[[scenarios.set]]\nname = \"a\"\nparameters = { road_seed = 1.5 }\n",
        )),
        &["Integer", "1.5", "whole number"],
    );
    assert_mentions(
        &parse_error(&with("[scenarios]\nroad_seed = { from = 1, cuont = 4 }\n")),
        &["cuont"],
    );
}

#[test]
fn bad_statistics_are_refused_at_their_line() {
    let objective = |keys: &str| {
        config(&format!(
            "[[objective]]\noutput = \"peak_acc_seat\"\naggregate = \"fmu\"\n{keys}\n"
        ))
    };
    let line = |text: &str| {
        let at = text.find("[[objective]]").expect("objective");
        text[..at].lines().count() + 1
    };
    let text = objective("statistic = \"quantile\"\nq = 1.5");
    assert_mentions(
        &parse_error(&text),
        &[
            &format!("test.toml, line {}", line(&text)),
            "[[objective]] 1 (output `peak_acc_seat`)",
            "q = 1.5 is outside (0, 1)",
        ],
    );
    assert_mentions(
        &parse_error(&objective("statistic = \"mean_plus_k_sd\"\nk = -1.0")),
        &["k = -1", "k >= 0"],
    );
    assert_mentions(
        &parse_error(&objective("q = 0.9")),
        &["`q` belongs to statistic = \"quantile\""],
    );
    assert_mentions(
        &parse_error(&objective("statistic = \"median\"")),
        &["median", "quantile"],
    );
    // sd needs two scenarios.
    assert_mentions(
        &spec_error(&objective("statistic = \"sd\"")),
        &["needs at least two scenarios", "[scenarios]"],
    );
    assert_mentions(
        &parse_error(&objective("sense = \"maximise\"")),
        &["maximise", "maximize"],
    );
}

#[test]
fn bad_constraints_are_refused_with_the_fix() {
    let constraint = |keys: &str| {
        config(&format!(
            "{ONE_OBJECTIVE}\n[[constraint]]\noutput = \"peak_d_1\"\nupper = 0.05\n\n[[constraint]]\n{keys}\n"
        ))
    };
    let text = constraint("output = \"peak_d_2\"\nlower = 0.2\nupper = 0.1");
    let second = text
        .match_indices("[[constraint]]")
        .nth(1)
        .expect("second")
        .0;
    assert_mentions(
        &parse_error(&text),
        &[
            &format!("line {}", text[..second].lines().count() + 1),
            "[[constraint]] 2 (output `peak_d_2`)",
            "lower = 0.2 is above upper = 0.1",
        ],
    );
    assert_mentions(
        &parse_error(&constraint("output = \"peak_d_2\"")),
        &["give `upper` and/or `lower`"],
    );
    assert_mentions(
        &parse_error(&constraint(
            "output = \"peak_d_2\"\nupper = 0.1\nsense = \"maximize\"",
        )),
        &["a constraint has limits, not a sense", "[[objective]]"],
    );
    assert_mentions(
        &spec_error(&constraint("output = \"k_ss\"\nupper = 0.1")),
        &["`k_ss`", "cannot be a constraint", "outputs"],
    );
    assert_mentions(
        &spec_error(&constraint("output = \"peak_d_3\"\nupper = 0.1")),
        &["constraint `peak_d_3`", "peak_d_1"],
    );
}
