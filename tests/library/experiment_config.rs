//! Every way an experiment configuration can be wrong says what and where, checked
//! against the real vehicle FMU's model description.

use mfde_test_support as common;

use mfde::experiment::config::{ConfigSource, ExperimentConfig};
use mfde::experiment::pool::Aggregate;
use mfde::experiment::presets::preset;
use mfde::fmi::{ModelDescription, read_model_description};

fn model() -> ModelDescription {
    read_model_description(&common::vehicle_fmu()).expect("model description")
}

/// The paper-acc-v1 preset with `edit` applied to its text.
fn preset_with(edit: impl Fn(String) -> String) -> String {
    edit(preset("paper-acc-v1").expect("preset").to_owned())
}

/// `text` with its one occurrence of `from` replaced by `to`. Panics unless `from`
/// occurs exactly once: a `replace` that matches nothing (the preset changed) would
/// silently test the unedited preset, and one that matches twice edits more than the
/// test means to.
fn replace_once(text: &str, from: &str, to: &str) -> String {
    let count = text.matches(from).count();
    assert_eq!(
        count, 1,
        "{from:?} occurs {count} times in the text to edit, not once:\n{text}"
    );
    text.replacen(from, to, 1)
}

fn spec_error(text: &str) -> String {
    let config = ExperimentConfig::parse(text, "test.toml").expect("parses");
    config
        .problem_spec(&model())
        .expect_err("must be rejected")
        .to_string()
}

#[test]
fn the_presets_resolve_against_the_fmu() {
    let single_road = mfde::experiment::presets::preset_names()
        .into_iter()
        .filter(|name| !name.contains("robust"));
    for name in single_road {
        let config = ExperimentConfig::parse(preset(name).expect("preset"), name).expect("parses");
        let spec = config.problem_spec(&model()).expect("valid");
        assert_eq!(spec.design.len(), 7);
        assert_eq!(spec.design[0].name, "k_ss");
        assert_eq!(
            (spec.design[0].lower, spec.design[0].upper),
            (50_000.0, 150_000.0)
        );
        assert_eq!(spec.design[6].name, "r");
        assert!(
            spec.objectives
                .iter()
                .all(|o| o.aggregate == Aggregate::Fmu)
        );
        assert_eq!(spec.plan.stop_time, 5.0);
        // road_seed = 1; the paper's presets read peaks only and switch the W_k filter
        // off, comfort-holding reads awk_seat and keeps it at its default (on).
        let fixed: Vec<(&str, f64)> = spec
            .plan
            .fixed
            .iter()
            .map(|(p, v)| (p.name.as_str(), *v))
            .collect();
        let expected: &[(&str, f64)] = if name.starts_with("paper-") {
            &[("iso_weighting", 0.0), ("road_seed", 1.0)]
        } else {
            &[("road_seed", 1.0)]
        };
        assert_eq!(fixed, expected, "{name}");
        let run = config.run_config().expect("valid optimizer");
        assert_eq!(
            (run.population_size, run.generations, run.seed),
            (80, 240, 1)
        );
    }
}

#[test]
fn bounds_default_to_the_fmus_min_and_max() {
    let text = preset_with(|t| replace_once(&t, "lower = 50000.0\nupper = 150000.0\n", ""));
    let config = ExperimentConfig::parse(&text, "test.toml").expect("parses");
    let spec = config.problem_spec(&model()).expect("valid");
    assert_eq!(
        (spec.design[0].lower, spec.design[0].upper),
        (50_000.0, 150_000.0)
    );
}

#[test]
fn a_typo_in_a_key_is_an_error_showing_its_line() {
    let text = preset_with(|t| replace_once(&t, "population = 80", "populaton = 80"));
    let line = text
        .lines()
        .position(|l| l.starts_with("populaton"))
        .expect("edited")
        + 1;
    let err = ExperimentConfig::parse(&text, "problem.toml")
        .expect_err("unknown key")
        .to_string();
    assert!(err.contains("problem.toml"), "{err}");
    assert!(err.contains(&format!("line {line}")), "{err}");
    assert!(err.contains("populaton"), "{err}");
    // An unknown table too.
    let err = ExperimentConfig::parse("[simulaton]\nstop_time = 5.0\n", "p.toml")
        .expect_err("unknown table")
        .to_string();
    assert!(err.contains("line 1") && err.contains("simulaton"), "{err}");
}

#[test]
fn an_unknown_design_variable_suggests_or_lists_names() {
    let err = spec_error(&preset_with(|t| {
        replace_once(&t, "name = \"k_ss\"", "name = \"k_sss\"")
    }));
    assert!(err.contains("design variable `k_sss`"), "{err}");
    assert!(err.contains("did you mean k_ss"), "{err}");
    let err = spec_error(&preset_with(|t| {
        replace_once(&t, "name = \"k_ss\"", "name = \"seat_stiffness\"")
    }));
    assert!(
        err.contains("the variables are:") && err.contains("c_s2"),
        "{err}"
    );
}

#[test]
fn an_output_cannot_be_a_design_variable() {
    let err = spec_error(&preset_with(|t| {
        replace_once(&t, "name = \"k_ss\"", "name = \"acc_seat\"")
    }));
    assert!(
        err.contains("`acc_seat`") && err.contains("not parameter"),
        "{err}"
    );
    assert!(
        err.contains("k_ss"),
        "the error lists the parameters: {err}"
    );
}

#[test]
fn inverted_bounds_are_refused() {
    let err = spec_error(&preset_with(|t| {
        replace_once(
            &t,
            "lower = 50000.0\nupper = 150000.0",
            "lower = 150000.0\nupper = 50000.0",
        )
    }));
    assert!(err.contains("`k_ss`") && err.contains("swap"), "{err}");
}

#[test]
fn bounds_outside_the_fmus_range_are_refused() {
    let err = spec_error(&preset_with(|t| {
        replace_once(&t, "upper = 150000.0", "upper = 200000.0")
    }));
    assert!(
        err.contains("`k_ss`") && err.contains("[50000, 150000]"),
        "{err}"
    );
}

#[test]
fn an_objective_must_be_an_output() {
    let err = spec_error(&preset_with(|t| {
        replace_once(&t, "output = \"peak_v_1\"", "output = \"k_s1\"")
    }));
    assert!(
        err.contains("`k_s1`") && err.contains("not output"),
        "{err}"
    );
    assert!(
        err.contains("peak_acc_seat"),
        "the error lists the outputs: {err}"
    );
    let err = spec_error(&preset_with(|t| {
        replace_once(&t, "output = \"peak_v_1\"", "output = \"peak_v1\"")
    }));
    assert!(err.contains("did you mean peak_v_1"), "{err}");
}

#[test]
fn an_unknown_aggregate_lists_the_valid_ones() {
    let text = preset_with(|t| {
        replace_once(
            &t,
            "output = \"peak_acc_seat\"\naggregate = \"fmu\"",
            "output = \"peak_acc_seat\"\naggregate = \"median\"",
        )
    });
    let err = ExperimentConfig::parse(&text, "p.toml")
        .expect_err("unknown aggregate")
        .to_string();
    assert!(err.contains("median") && err.contains("peak"), "{err}");
}

#[test]
fn a_fixed_parameter_and_a_design_variable_cannot_share_a_name() {
    let err = spec_error(&preset_with(|t| {
        replace_once(&t, "road_seed = 1", "k_ss = 1.0")
    }));
    assert!(err.contains("`k_ss`") && err.contains("both"), "{err}");
}

#[test]
fn mutation_settings_parse_and_reach_the_algorithm() {
    use mfde::optim::algorithms::{AlgorithmConfig, MutationFactor};
    for (setting, expected) in [
        ("\"fuzzy\"", MutationFactor::Fuzzy),
        ("{ fixed = 0.5 }", MutationFactor::Fixed(0.5)),
        (
            "{ linear = [0.9, 0.1] }",
            MutationFactor::LinearDecreasing { from: 0.9, to: 0.1 },
        ),
    ] {
        let text = preset_with(|t| {
            replace_once(&t, "mutation = \"fuzzy\"", &format!("mutation = {setting}"))
        });
        let run = ExperimentConfig::parse(&text, "p.toml")
            .expect("parses")
            .run_config()
            .expect("valid");
        match run.algorithm {
            AlgorithmConfig::Mfde(c) => assert_eq!(c.mutation_factor, expected),
            other => panic!("expected mfde, got {other:?}"),
        }
    }
}

#[test]
fn the_saved_configuration_reads_back_identically() {
    let config = ExperimentConfig::parse(preset("paper-5obj").expect("preset"), "p").expect("ok");
    let text = config.to_toml().expect("representable");
    assert_eq!(
        ExperimentConfig::parse(&text, "saved").expect("parses"),
        config
    );
}

#[test]
fn a_file_s_relative_fmu_path_is_taken_from_the_file_s_directory() {
    let dir = tempfile::tempdir().expect("temp dir");
    let write = |name: &str, fmu: &str| {
        let path = dir.path().join(name);
        let text = preset_with(|t| format!("[fmu]\npath = \"{fmu}\"\n\n{t}"));
        std::fs::write(&path, text).expect("write config");
        path
    };
    let relative = write("relative.toml", "models/v.fmu");
    let (config, origin) = ExperimentConfig::load(ConfigSource::File(&relative)).expect("loads");
    assert_eq!(config.fmu.path, Some(dir.path().join("models/v.fmu")));
    assert_eq!(origin, relative.display().to_string());
    let absolute = write("absolute.toml", "/opt/fmus/v.fmu");
    let (config, _) = ExperimentConfig::load(ConfigSource::File(&absolute)).expect("loads");
    assert_eq!(config.fmu.path, Some("/opt/fmus/v.fmu".into()));
}

#[test]
fn a_preset_loads_as_its_text_parses_and_names_itself() {
    let (config, origin) =
        ExperimentConfig::load(ConfigSource::Preset("paper-acc-v1")).expect("loads");
    let text = preset("paper-acc-v1").expect("preset");
    assert_eq!(config, ExperimentConfig::parse(text, "x").expect("parses"));
    assert_eq!(origin, "preset paper-acc-v1");
    let unknown = ExperimentConfig::load(ConfigSource::Preset("no-such-preset"))
        .expect_err("unknown preset")
        .to_string();
    assert!(
        unknown.contains("unknown preset `no-such-preset`"),
        "{unknown}"
    );
}

#[test]
fn an_unreadable_configuration_file_is_named_in_the_error() {
    let dir = tempfile::tempdir().expect("temp dir");
    let missing = dir.path().join("missing.toml");
    let err = ExperimentConfig::load(ConfigSource::File(&missing))
        .expect_err("missing file")
        .to_string();
    assert!(
        err.contains(&format!(
            "cannot read the configuration {}",
            missing.display()
        )),
        "{err}"
    );
    assert!(err.contains("check the path"), "{err}");
}

const CALIBRATION: &str = r#"
[simulation]
stop_time = 1.0
step = 0.01

[[design]]
name = "c_s1"

[[objective]]
output = "d_1"
aggregate = "rmse"
reference = "measured.csv"
"#;

/// The problem of `config` loaded from a file in a fresh directory holding `measured`
/// as measured.csv (so the reference is found relative to the file), with that file's
/// path.
fn calibration_spec(
    config: &str,
    measured: &str,
) -> (
    Result<mfde::experiment::fmu_problem::ProblemSpec, String>,
    std::path::PathBuf,
) {
    let dir = tempfile::tempdir().expect("temp dir");
    let measured_path = dir.path().join("measured.csv");
    std::fs::write(&measured_path, measured).expect("write measured.csv");
    let config_path = dir.path().join("calibration.toml");
    std::fs::write(&config_path, config).expect("write config");
    let (config, _) = ExperimentConfig::load(ConfigSource::File(&config_path)).expect("loads");
    let reference = config.objective[0].reference.as_deref();
    assert_eq!(
        reference.and_then(std::path::Path::parent),
        Some(dir.path())
    );
    let spec = config.problem_spec(&model()).map_err(|e| e.to_string());
    (spec, measured_path)
}

#[test]
fn a_calibration_objective_carries_its_reference_on_the_grid() {
    // d_1 = t / 10 at the ends: linear, so the samples are t / 10 on the 0.01 s grid.
    let (spec, _) = calibration_spec(CALIBRATION, "t,d_1\n0,0\n1,0.1\n");
    let spec = spec.expect("valid");
    assert_eq!(spec.objectives[0].label, "rmse_d_1");
    assert_eq!(spec.objectives[0].unit.as_deref(), Some("m"));
    let samples = spec.plan.probes[0]
        .reference_samples
        .as_deref()
        .expect("samples");
    assert_eq!(samples.len(), 101);
    for (i, r) in samples.iter().enumerate() {
        assert!((r - i as f64 / 1000.0).abs() < 1e-15, "{i}: {r}");
    }
}

#[test]
fn every_reference_file_problem_stops_the_configuration_with_the_fix() {
    let cases: [(&str, &[&str]); 5] = [
        (
            "time,d_2\n0,0\n1,0\n",
            &[
                "no column `d_1`",
                "its columns are: time, d_2",
                "add the measured `d_1`",
            ],
        ),
        (
            "time,d_1\n0,0\n0.6,0\n0.4,0\n1,0\n",
            &[
                "line 4: time 0.4 does not follow 0.6",
                "sort the rows by time",
            ],
        ),
        (
            "time,d_1\n0,0\n0.5,0\n",
            &[
                "covers [0, 0.5] s",
                "[0, 1] s",
                "give samples from 0 to at least 1 s",
            ],
        ),
        (
            "time,d_1\n0,0\n0.5,0.01 m\n1,0\n",
            &[
                "line 3, column `d_1`",
                "`0.01 m` is not a finite number",
                "write a number",
            ],
        ),
        ("when,d_1\n0,0\n1,0\n", &["no time column", "`time` or `t`"]),
    ];
    for (measured, expected) in cases {
        let (spec, path) = calibration_spec(CALIBRATION, measured);
        let err = spec.expect_err(measured);
        assert!(err.starts_with("[[objective]] `rmse_d_1`: "), "{err}");
        assert!(
            err.contains(&format!("reference {}", path.display())),
            "{err}"
        );
        for part in expected {
            assert!(err.contains(part), "{part:?} not in: {err}");
        }
    }
    let (spec, _) = calibration_spec(&CALIBRATION.replace("measured.csv", "missing.csv"), "");
    let err = spec.expect_err("no such file");
    assert!(
        err.contains("cannot read the reference") && err.contains("missing.csv"),
        "{err}"
    );
}

#[test]
fn rmse_and_mae_need_a_reference_and_only_they_take_one() {
    for aggregate in ["rmse", "mae"] {
        let text = replace_once(CALIBRATION, "reference = \"measured.csv\"\n", "")
            .replace("\"rmse\"", &format!("\"{aggregate}\""));
        let err = spec_error(&text);
        assert!(
            err.contains(&format!("objective `d_1`: aggregate `{aggregate}`")),
            "{err}"
        );
        assert!(err.contains("add `reference = \"measured.csv\"`"), "{err}");
    }
    let err = spec_error(&replace_once(CALIBRATION, "\"rmse\"", "\"peak\""));
    assert!(
        err.contains("not by `peak`") && err.contains("or remove `reference`"),
        "{err}"
    );
}

#[test]
fn a_bad_step_is_refused_before_a_reference_is_interpolated() {
    // A zero step would make the grid endless; the times are checked first.
    let config = replace_once(CALIBRATION, "step = 0.01", "step = 0.0");
    let (spec, _) = calibration_spec(&config, "time,d_1\n0,0\n1,0\n");
    let err = spec.expect_err("zero step");
    assert!(err.contains("step 0: all must be finite"), "{err}");
    assert!(err.contains("0 < step <= stop_time - start_time"), "{err}");
}

#[test]
fn a_parameter_value_that_is_neither_a_number_nor_a_boolean_says_what_to_write() {
    // An Enumeration's item name, or a String parameter's text.
    let text = preset_with(|t| replace_once(&t, "road_seed = 1 ", "road_type = \"random\" "));
    let err = ExperimentConfig::parse(&text, "test.toml")
        .expect_err("refused")
        .to_string();
    assert!(err.contains("a number or true/false"), "{err}");
    assert!(err.contains("`mfde inspect FMU` lists"), "{err}");
    assert!(!err.contains("untagged enum"), "{err}");
}

/// A model of one parameter `k` (declared with `range`, e.g. `min="0" max="5"`) and
/// one output `y`, with `experiment` (a DefaultExperiment element, or nothing).
fn one_parameter_model(range: &str, experiment: &str) -> ModelDescription {
    let xml = format!(
        r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{{1}}">
  <CoSimulation modelIdentifier="M" canHandleVariableCommunicationStepSize="true"/>
  {experiment}
  <ModelVariables>
    <ScalarVariable name="k" valueReference="0" causality="parameter" variability="fixed"><Real start="2" {range}/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="2"/></Outputs></ModelStructure>
</fmiModelDescription>"#
    );
    ModelDescription::from_xml(&xml).expect("valid model description")
}

#[test]
fn an_infinite_fmu_range_is_no_bound_to_search_within() {
    let model = one_parameter_model(r#"min="0" max="INF""#, "");
    let config = "[simulation]\nstop_time = 1.0\n\n[[design]]\nname = \"k\"\nlower = 1.0\n\n\
                  [[objective]]\noutput = \"y\"\naggregate = \"final\"\n";
    let config = ExperimentConfig::parse(config, "test.toml").expect("parses");
    let err = config
        .problem_spec(&model)
        .expect_err("refused")
        .to_string();
    assert!(
        err.contains("`k` has no upper bound and the FMU declares no finite one"),
        "{err}"
    );
    assert!(err.contains("set `upper`"), "{err}");
}

/// TOML integers are 64-bit signed: a seed above 2^63 - 1, which only a program (or a
/// command line) can set, is an error naming the seed and its range, never a panic.
#[test]
fn a_seed_toml_cannot_hold_is_an_error_not_a_panic() {
    use mfde::experiment::config::MAX_SEED;
    let mut config =
        ExperimentConfig::parse(preset("paper-acc-v1").expect("preset"), "p").expect("ok");
    config.optimizer.seed = MAX_SEED;
    let text = config.to_toml().expect("the largest seed is representable");
    assert_eq!(
        ExperimentConfig::parse(&text, "saved").expect("parses"),
        config
    );
    config.optimizer.seed = MAX_SEED + 1;
    for err in [
        config.to_toml().expect_err("above 2^63 - 1").to_string(),
        config.run_config().expect_err("above 2^63 - 1").to_string(),
    ] {
        assert!(
            err.contains("seed = 9223372036854775808") && err.contains("9223372036854775807"),
            "{err}"
        );
    }
}

/// `[optimizer]` numbers outside their range are refused, naming the key, the value and
/// the range (before, `cr = nan` ran and recorded `"cr": null`, which a resume could not
/// read back).
#[test]
fn optimizer_numbers_out_of_range_are_refused_with_the_key_value_and_range() {
    for (from, to, needles) in [
        (
            "cr = 0.9",
            "cr = 1.5",
            &["[optimizer] cr = 1.5", "0 to 1"][..],
        ),
        (
            "cr = 0.9",
            "cr = -0.1",
            &["[optimizer] cr = -0.1", "0 to 1"],
        ),
        ("cr = 0.9", "cr = nan", &["[optimizer] cr = NaN", "0 to 1"]),
        ("cr = 0.9", "cr = inf", &["[optimizer] cr = inf", "0 to 1"]),
        (
            "mutation = \"fuzzy\"",
            "mutation = { fixed = 2.5 }",
            &["[optimizer] mutation.fixed = 2.5", "above 0 and at most 2"],
        ),
        (
            "mutation = \"fuzzy\"",
            "mutation = { fixed = nan }",
            &["[optimizer] mutation.fixed = NaN", "at most 2"],
        ),
        (
            "mutation = \"fuzzy\"",
            "mutation = { linear = [0.9, -0.1] }",
            &["[optimizer] mutation.linear = -0.1", "at most 2"],
        ),
        (
            "hv_reference = [3.0, 1.5]",
            "hv_reference = [3.0, nan]",
            &["[optimizer] hv_reference = NaN", "finite"],
        ),
    ] {
        let text = preset_with(|t| replace_once(&t, from, to));
        let err = ExperimentConfig::parse(&text, "p.toml")
            .expect("parses")
            .run_config()
            .expect_err(to)
            .to_string();
        for needle in needles {
            assert!(err.contains(needle), "{to}: {needle} in {err}");
        }
    }
    // The ends of the ranges are valid.
    for (from, to) in [
        ("cr = 0.9", "cr = 0.0"),
        ("cr = 0.9", "cr = 1.0"),
        ("mutation = \"fuzzy\"", "mutation = { fixed = 2.0 }"),
    ] {
        let text = preset_with(|t| replace_once(&t, from, to));
        ExperimentConfig::parse(&text, "p.toml")
            .expect("parses")
            .run_config()
            .expect(to);
    }
}

/// A constraint on an output an objective reads gets the objective's default label;
/// the error says what it clashes with and how to fix it, not "appears twice".
#[test]
fn a_constraint_label_that_an_objective_has_says_so_and_how_to_fix_it() {
    let base = preset("paper-5obj").expect("preset");
    let constraint = "\n[[constraint]]\noutput = \"peak_d_1\"\nupper = 0.001\n";
    let err = spec_error(&format!("{base}{constraint}"));
    assert!(!err.contains("appears twice"), "{err}");
    for needle in [
        "[[constraint]] 1 (output `peak_d_1`)",
        "`peak_d_1`",
        "the label of an objective",
        "label = \"...\"",
    ] {
        assert!(err.contains(needle), "{needle} in {err}");
    }
    // With a label of its own, it is fine.
    let labelled = format!("{base}{constraint}label = \"peak_d_1_limit\"\n");
    let config = ExperimentConfig::parse(&labelled, "p.toml").expect("parses");
    config.problem_spec(&model()).expect("a label of its own");
    // Two constraints with the same label: named as such.
    let twice = format!("{base}{constraint}label = \"x\"\n{constraint}label = \"x\"\n");
    let err = spec_error(&twice);
    assert!(
        err.contains("[[constraint]] 2") && err.contains("another [[constraint]]"),
        "{err}"
    );
}

/// The simulated interval: the DefaultExperiment's startTime unless `[simulation]
/// start_time` says otherwise, the step's default a thousandth of the interval, and a
/// start time not before the stop time refused with what to change.
#[test]
fn the_start_time_comes_from_the_default_experiment_or_the_configuration() {
    let model = one_parameter_model(
        r#"min="0" max="5""#,
        r#"<DefaultExperiment startTime="10" stopTime="12"/>"#,
    );
    let plan = |simulation: &str| {
        let config = format!(
            "[simulation]\n{simulation}\n[[design]]\nname = \"k\"\n\n\
             [[objective]]\noutput = \"y\"\naggregate = \"peak\"\n"
        );
        let config = ExperimentConfig::parse(&config, "test.toml").expect("parses");
        config
            .problem_spec(&model)
            .map(|spec| spec.plan)
            .map_err(|e| e.to_string())
    };
    let default = plan("").expect("the default experiment");
    assert_eq!(
        (default.start_time, default.stop_time, default.step),
        (10.0, 12.0, 0.002)
    );
    let given = plan("start_time = 11.5\nstep = 0.1").expect("given");
    assert_eq!((given.start_time, given.stop_time), (11.5, 12.0));
    let err = plan("start_time = 12.0").expect_err("an empty interval");
    assert!(
        err.contains("start_time 12, stop_time 12") && err.contains("stop_time > start_time"),
        "{err}"
    );
    let err = plan("start_time = nan").expect_err("not a time");
    assert!(err.contains("start_time NaN"), "{err}");
}
