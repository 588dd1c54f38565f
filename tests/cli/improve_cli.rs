//! `mfde optimize --improve-on DESIGN` end to end: on ZDT1, every design returned
//! dominates a dominated baseline, and a baseline on the true front is reported as not
//! dominated with an epsilon of about 1; on the vehicle, the baseline is evaluated in the
//! run's own scenarios, results do not depend on the thread count and a resumed run ends
//! as the uninterrupted one; bad designs exit non-zero, say what is wrong and leave no
//! run directory.

use std::path::{Path, PathBuf};
use std::process::Output;

use serde_json::Value;

use super::experiment_optimize::{csv_table, json, mfde, read, run_ok};

/// ZDT1's 30 variables as `name=value`: `x1` and the rest.
fn zdt1_design(x1: f64, rest: f64) -> String {
    let mut entries = vec![format!("x1={x1}")];
    entries.extend((2..=30).map(|i| format!("x{i}={rest}")));
    entries.join(",")
}

fn improve_zdt1(design: &str, out: &Path, extra: &[&str]) -> Output {
    let out = out.to_str().expect("utf-8");
    let mut args = vec!["optimize", "--problem", "zdt1", "--quiet", "--out", out];
    args.extend(["--improve-on", design]);
    args.extend(extra);
    run_ok(&args)
}

/// The baseline's objectives as `baseline.json` records them, in the user's sense.
fn baseline_objectives(out: &Path) -> Vec<f64> {
    let record = json(out.join("baseline.json"));
    let objectives = record["objectives"].as_object().expect("objectives");
    objectives
        .values()
        .map(|v| v.as_f64().expect("number"))
        .collect()
}

fn number(cell: &str) -> f64 {
    cell.parse()
        .unwrap_or_else(|_| panic!("`{cell}` is a number"))
}

#[test]
fn every_design_returned_dominates_a_dominated_baseline_on_zdt1() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("run");
    let output = improve_zdt1(&zdt1_design(0.5, 0.1), &out, &["--generations", "60"]);
    let base = baseline_objectives(&out);
    // f1 = x1, g = 1 + 9 * 0.1 = 1.9, f2 = g (1 - sqrt(f1 / g)).
    let g: f64 = 1.0 + 9.0 * 0.1;
    assert_eq!(base[0], 0.5);
    assert!(
        (base[1] - g * (1.0 - (0.5 / g).sqrt())).abs() < 1e-12,
        "{base:?}"
    );

    let (header, rows) = csv_table(out.join("improvements.csv"));
    let column = |name: &str| header.iter().position(|h| h == name).expect(name);
    let (f1, f2) = (column("f1"), column("f2"));
    assert!(
        !rows.is_empty(),
        "the run finds designs that dominate the baseline"
    );
    let objectives: Vec<[f64; 2]> = rows
        .iter()
        .map(|r| [number(&r[f1]), number(&r[f2])])
        .collect();
    for (row, f) in rows.iter().zip(&objectives) {
        assert!(
            f[0] <= base[0] && f[1] <= base[1] && f != &[base[0], base[1]],
            "{f:?}"
        );
        let gain = number(&row[column("gain_f1_pct")]);
        assert!((gain - 100.0 * (base[0] - f[0]) / base[0]).abs() < 1e-9);
        let epsilon = number(&row[column("epsilon")]);
        let worst = (f[0] / base[0]).max(f[1] / base[1]);
        assert!(
            (epsilon - worst).abs() < 1e-12 && epsilon < 1.0,
            "{epsilon}"
        );
    }
    // Non-dominated among themselves.
    for a in &objectives {
        assert!(
            !objectives
                .iter()
                .any(|b| b[0] <= a[0] && b[1] <= a[1] && b != a)
        );
    }
    let summary = &json(out.join("run.json"))["improve_on"];
    assert_eq!(summary["dominating"], rows.len());
    assert_eq!(summary["baseline"]["label"], "given");
    let best_f1 = objectives
        .iter()
        .map(|f| f[0])
        .fold(f64::INFINITY, f64::min);
    let reported = summary["best_gain_percent"]["f1"].as_f64().expect("gain");
    assert!((reported - 100.0 * (base[0] - best_f1) / base[0]).abs() < 1e-9);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        stdout.contains(&format!(
            "{} designs dominate the baseline `given`",
            rows.len()
        )),
        "{stdout}"
    );
}

#[test]
fn a_baseline_on_the_true_front_is_not_dominated_and_its_epsilon_is_about_one() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("run");
    // x1 = 0.3 and the rest 0 is on ZDT1's Pareto front (g = 1).
    let output = improve_zdt1(&zdt1_design(0.3, 0.0), &out, &[]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        stdout.contains("no design found dominates the baseline `given`"),
        "{stdout}"
    );
    let (_, rows) = csv_table(out.join("improvements.csv"));
    assert!(rows.is_empty());
    let closest = &json(out.join("run.json"))["improve_on"]["closest"];
    let epsilon = closest["epsilon"].as_f64().expect("epsilon");
    // No design can be better in every objective than a Pareto-optimal one, so
    // epsilon >= 1 (up to rounding); the default budget (80 x 240) brings the closest
    // design within 1 % of the baseline (1.0005 measured).
    assert!((1.0 - 1e-12..=1.01).contains(&epsilon), "{epsilon}");
    assert_eq!(closest["feasible"], true);
    // The stdout's own warning about infeasible designs is replaced by this report.
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        !stderr.contains("no design of the final population"),
        "{stderr}"
    );
}

#[test]
fn a_label_is_looked_up_in_designs() {
    let dir = tempfile::tempdir().expect("temp dir");
    let designs = dir.path().join("designs.csv");
    let mut header = vec!["point".to_owned(), "note".to_owned()];
    header.extend((1..=30).map(|i| format!("x{i}")));
    let mut row = vec!["mine".to_owned(), "text".to_owned(), "0.7".to_owned()];
    row.extend((2..=30).map(|_| "0.2".to_owned()));
    std::fs::write(
        &designs,
        format!("{}\n{}\n", header.join(","), row.join(",")),
    )
    .expect("write");
    let out = dir.path().join("run");
    let designs = designs.to_str().expect("utf-8");
    improve_zdt1("mine", &out, &["--designs", designs, "--generations", "5"]);
    let record = json(out.join("baseline.json"));
    assert_eq!(record["label"], "mine");
    assert_eq!(record["design"]["x1"], 0.7);
    assert_eq!(record["design"]["x30"], 0.2);
}

/// Runs `mfde` expecting a refusal: exit code 1, `expected` in the message, no
/// backtrace, no run directory.
fn refused(args: &[&str], out: &Path, expected: &[&str]) {
    let output = mfde().args(args).output().expect("mfde runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{args:?}: {stderr}");
    for text in expected {
        assert!(stderr.contains(text), "{args:?}: `{text}` not in {stderr}");
    }
    assert!(
        !stderr.contains("panicked") && !stderr.contains("backtrace"),
        "{stderr}"
    );
    assert!(!out.exists(), "{args:?} left {}", out.display());
}

#[test]
fn bad_designs_are_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("run");
    let at = out.to_str().expect("utf-8");
    let vehicle = |design: &str| {
        [
            "optimize",
            "--preset",
            "paper-5obj",
            "--out",
            at,
            "--improve-on",
            design,
        ]
        .map(str::to_owned)
    };
    let check = |args: &[String], expected: &[&str]| {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&args, &out, expected);
    };
    check(&vehicle("G"), &["no design labelled `G`", "C''4, F, F'"]);
    check(
        &vehicle("k_ss=1e5,c_ss"),
        &["`c_ss` in --improve-on is not `name=value`"],
    );
    check(
        &vehicle("k_ss=1e5,c_s=2000"),
        &["`c_s`", "did you mean `c_ss`?"],
    );
    check(
        &vehicle("k_ss=1e5"),
        &["no value for c_ss, k_s1, c_s1, k_s2, c_s2, r"],
    );
    let outside = "k_ss=1e6,c_ss=2000,k_s1=15000,c_s1=1000,k_s2=15000,c_s2=1000,r=0.2";
    check(
        &vehicle(outside),
        &["k_ss = 1000000", "outside its bounds [50000, 150000]"],
    );
    // A vehicle label on a benchmark names the variables it lacks.
    let benchmark = [
        "optimize",
        "--problem",
        "zdt1",
        "--out",
        at,
        "--improve-on",
        "F'",
    ]
    .map(str::to_owned);
    check(
        &benchmark,
        &["design `F'` of the literature table", "no value for x1"],
    );
    let missing = dir.path().join("none.csv");
    let mut with_file = vehicle("A").to_vec();
    with_file.extend(["--designs".to_owned(), missing.display().to_string()]);
    check(&with_file, &["cannot read the designs file", "none.csv"]);

    // A resumed run keeps its baseline.
    let first = dir.path().join("first");
    improve_zdt1(&zdt1_design(0.5, 0.1), &first, &["--generations", "2"]);
    let resume = [
        "optimize",
        "--resume",
        first.to_str().expect("utf-8"),
        "--improve-on",
        "x1=1",
    ];
    refused(
        &resume,
        &out,
        &["--improve-on cannot be given with --resume"],
    );
}

fn vehicle_run(out: &Path, config: Option<&Path>, extra: &[&str]) -> Output {
    let mut args: Vec<String> = [
        "optimize",
        "--quiet",
        "--population",
        "12",
        "--generations",
        "4",
    ]
    .map(str::to_owned)
    .to_vec();
    match config {
        Some(config) => args.extend(["--config".to_owned(), config.display().to_string()]),
        None => args.extend(["--preset".to_owned(), "paper-5obj".to_owned()]),
    }
    args.extend(["--improve-on".to_owned(), "F'".to_owned()]);
    args.extend(["--out".to_owned(), out.display().to_string()]);
    args.extend(extra.iter().map(|s| (*s).to_owned()));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    run_ok(&args)
}

const FILES: [&str; 5] = [
    "baseline.json",
    "front.csv",
    "population.csv",
    "improvements.csv",
    "tradeoff.json",
];

fn improve_on(out: &Path) -> Value {
    json(out.join("run.json"))["improve_on"].clone()
}

#[test]
fn vehicle_results_do_not_depend_on_the_thread_count() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (one, two) = (dir.path().join("one"), dir.path().join("two"));
    vehicle_run(&one, None, &["--threads", "1"]);
    vehicle_run(&two, None, &["--threads", "2"]);
    for file in FILES {
        assert_eq!(read(one.join(file)), read(two.join(file)), "{file}");
    }
    assert_eq!(improve_on(&one), improve_on(&two));
    // The baseline's bounds are constraints: five of them, named after the objectives.
    let (header, _) = csv_table(one.join("front.csv"));
    assert!(header.contains(&"violation".to_owned()), "{header:?}");
}

#[test]
fn a_resumed_run_ends_as_the_uninterrupted_one_without_evaluating_the_baseline_again() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = |name: &str| -> PathBuf { dir.path().join(name) };
    let every = ["--checkpoint-every", "1"];
    vehicle_run(&path("full"), None, &every);
    let mut stopped = every.to_vec();
    stopped.extend(["--stop-at", "2"]);
    vehicle_run(&path("resumed"), None, &stopped);
    // Were the baseline evaluated again, this changed value would not survive.
    let baseline = path("resumed").join("baseline.json");
    let recorded = read(&baseline);
    let first_value = json(&baseline)["evaluation"]["objectives"][0].clone();
    let changed = recorded.replace(&first_value.to_string(), "1000.5");
    std::fs::write(&baseline, &changed).expect("write");
    let resumed = path("resumed");
    resume(&resumed);
    assert_eq!(
        improve_on(&resumed)["baseline"]["evaluation"]["objectives"][0],
        1000.5
    );
    std::fs::write(&baseline, &recorded).expect("write");
    let again = path("again");
    vehicle_run(&again, None, &stopped);
    resume(&again);
    for file in FILES {
        assert_eq!(
            read(path("full").join(file)),
            read(again.join(file)),
            "{file}"
        );
    }
    let (full, resumed) = (improve_on(&path("full")), improve_on(&again));
    assert_eq!(full, resumed);
    assert_eq!(json(again.join("run.json"))["resumed_from_generation"], 2);
}

fn resume(dir: &Path) {
    run_ok(&[
        "optimize",
        "--resume",
        dir.to_str().expect("utf-8"),
        "--quiet",
    ]);
}

/// A copy of `paper-5obj-robust` on `count` roads from `from`.
fn roads_config(dir: &Path, from: u32, count: u32) -> PathBuf {
    let output = run_ok(&["optimize", "--print-config", "paper-5obj-robust"]);
    let text = String::from_utf8(output.stdout).expect("utf-8").replace(
        "road_seed = { from = 1, count = 16 }",
        &format!("road_seed = {{ from = {from}, count = {count} }}"),
    );
    assert!(
        text.contains(&format!("count = {count} }}")),
        "the preset's scenarios changed"
    );
    let path = dir.join(format!("roads-{from}-{count}.toml"));
    std::fs::write(&path, text).expect("write config");
    path
}

#[test]
fn the_baseline_is_evaluated_in_the_runs_scenarios() {
    let dir = tempfile::tempdir().expect("temp dir");
    let evaluate = |from: u32, count: u32| {
        let out = dir.path().join(format!("run-{from}-{count}"));
        let config = roads_config(dir.path(), from, count);
        vehicle_run(&out, Some(&config), &[]);
        baseline_objectives(&out)
    };
    let mean = evaluate(1, 3);
    let roads: Vec<Vec<f64>> = (1..=3).map(|road| evaluate(road, 1)).collect();
    for (k, value) in mean.iter().enumerate() {
        let expected = roads.iter().map(|r| r[k]).sum::<f64>() / 3.0;
        assert!(
            (value - expected).abs() <= 1e-12 * expected.abs(),
            "{k}: {value} vs {expected}"
        );
        assert_ne!(*value, roads[0][k], "the mean differs from road 1's value");
    }
}
