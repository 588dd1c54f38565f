//! `mfde holdout` through the binary on the vehicle FMU: two short runs (a
//! five-objective and a bi-objective one) and the paper's F and F' on 40 held-out
//! roads; the files and their headers, the summary against the per-road values, the
//! dominance fractions, the thread count, and bad input.

use std::path::Path;
use std::process::Command;

use mfde::paper::holdout::STANDARD_ERROR_HEADER;

use super::experiment_optimize::short_run;
use super::paper_cli::{Row, VALUES_HEADER, assert_header, assert_valid_svg, number, succeed};

const FILES: [&str; 8] = [
    "designs.csv",
    "holdout.csv",
    "summary.csv",
    "summary.md",
    "dominance.csv",
    "standard_error.csv",
    "paired_standard_error.csv",
    "holdout.svg",
];

/// The hold-out of the two runs under `dir` plus F and F' on roads 1001..=1040; returns
/// stdout.
fn holdout(dir: &Path, threads: &str, out: &Path) -> String {
    let run = |label: &str| format!("{label}={}", dir.join(label).display());
    let output = succeed(&[
        "holdout",
        "--run",
        &run("five"),
        "--run",
        &run("plane"),
        "--literature",
        "F,F'",
        "--first-road",
        "1001",
        "--roads",
        "40",
        "--threads",
        threads,
        "--out",
        out.to_str().unwrap(),
    ]);
    String::from_utf8_lossy(&output.stdout).into_owned()
}

#[test]
fn holdout_writes_consistent_tables_whatever_the_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    short_run("paper-5obj", &dir.path().join("five"));
    short_run("paper-acc-v1", &dir.path().join("plane"));
    let one = dir.path().join("threads-1");
    let stdout = holdout(dir.path(), "1", &one);
    assert!(
        stdout.contains("lowest mean:") && stdout.contains("five dominates F:"),
        "{stdout}"
    );

    let values = assert_header(&one.join("holdout.csv"), &VALUES_HEADER);
    assert_eq!(values.len(), 4 * 40);
    assert_eq!(values[0]["road"], "1001");
    assert_eq!(values[values.len() - 1]["road"], "1040");
    let summary = assert_header(
        &one.join("summary.csv"),
        &[
            "design", "quantity", "roads", "failed", "mean", "sd", "min", "q05", "q25", "median",
            "q75", "q95", "max",
        ],
    );
    assert_eq!(summary.len(), 4 * 5);
    assert_summary_follows_from_the_values(&summary, &values);
    let dominance = assert_header(
        &one.join("dominance.csv"),
        &[
            "design_a",
            "design_b",
            "roads",
            "a_dominates_b_envelope",
            "a_dominates_b_peaks",
        ],
    );
    assert_dominance_is_a_fraction(&dominance);
    let errors = assert_header(&one.join("standard_error.csv"), &STANDARD_ERROR_HEADER);
    assert_eq!(errors.len(), 4 * 5 * 7);
    let sixteen = errors
        .iter()
        .find(|r| {
            r["design"] == "five" && r["objective"] == "peak_v_1" && r["roads_per_mean"] == "16"
        })
        .expect("a row for n = 16");
    assert_eq!(sixteen["blocks"], "2");
    let paired = assert_header(
        &one.join("paired_standard_error.csv"),
        &STANDARD_ERROR_HEADER,
    );
    assert_eq!(
        paired.len(),
        3 * 5 * 7,
        "five against each of the other three"
    );
    assert_eq!(paired[0]["design"], "five - plane");
    let markdown = std::fs::read_to_string(one.join("summary.md")).unwrap();
    for section in [
        "## Dominance in the five peaks",
        "## Standard error of an n-road mean",
        "| five | peak_acc_seat |",
        "| plane | peak_v_1 |",
    ] {
        assert!(markdown.contains(section), "{markdown}");
    }
    assert_valid_svg(&one.join("holdout.svg"));
    let designs = assert_header(
        &one.join("designs.csv"),
        &["point", "k_ss", "c_ss", "k_s1", "c_s1", "k_s2", "c_s2", "r"],
    );
    let labels: Vec<&str> = designs.iter().map(|d| d["point"].as_str()).collect();
    assert_eq!(labels, ["five", "plane", "F", "F'"]);
    assert_eq!(
        number(&designs[2], "k_ss"),
        50976.6,
        "F as in the literature table"
    );

    let two = dir.path().join("threads-2");
    holdout(dir.path(), "2", &two);
    for file in FILES {
        assert_eq!(
            std::fs::read(one.join(file)).unwrap(),
            std::fs::read(two.join(file)).unwrap(),
            "{file}: same bytes on 1 and 2 threads"
        );
    }
}

/// Each summary mean is the mean of the design's column in holdout.csv.
fn assert_summary_follows_from_the_values(summary: &[Row], values: &[Row]) {
    for row in summary {
        let column: Vec<f64> = values
            .iter()
            .filter(|v| v["design"] == row["design"])
            .map(|v| number(v, &row["quantity"]))
            .collect();
        assert_eq!(column.len(), 40);
        let mean = column.iter().sum::<f64>() / column.len() as f64;
        let written = number(row, "mean");
        // The summary sums the sorted values, this sum runs in road order.
        assert!(
            (written - mean).abs() <= 1e-12 * mean.abs(),
            "{} {}: {written} against {mean}",
            row["design"],
            row["quantity"]
        );
        assert!(number(row, "q05") <= number(row, "q95"));
    }
}

/// Fractions lie in [0, 1], and A over B plus B over A is at most 1.
fn assert_dominance_is_a_fraction(dominance: &[Row]) {
    assert_eq!(dominance.len(), 4 * 3);
    let peaks = |a: &str, b: &str| {
        let row = dominance
            .iter()
            .find(|r| r["design_a"] == a && r["design_b"] == b)
            .unwrap_or_else(|| panic!("no row {a} over {b}"));
        number(row, "a_dominates_b_peaks")
    };
    for row in dominance {
        let (a, b) = (&row["design_a"], &row["design_b"]);
        let forward = peaks(a, b);
        assert!((0.0..=1.0).contains(&forward), "{a} over {b}: {forward}");
        assert!(forward + peaks(b, a) <= 1.0, "{a} and {b}");
    }
}

/// `mfde holdout ARGS` on the vehicle FMU must fail naming `needles`, without a
/// backtrace.
fn refuse(args: &[&str], needles: &[&str]) {
    let mut command = Command::new(super::MFDE);
    command
        .arg("holdout")
        .args(args)
        .arg("--fmu")
        .arg(mfde_test_support::vehicle_fmu());
    super::assert_refused(command, needles);
}

#[test]
fn bad_holdout_input_fails_naming_the_problem_and_the_fix() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    let empty = dir.path().join("not-a-run");
    std::fs::create_dir(&empty).unwrap();
    let run = format!("r={}", empty.display());
    refuse(
        &["--run", &run, "--roads", "2", "--out", out],
        &["tradeoff.json", "mfde optimize", "--run r="],
    );
    refuse(
        &["--literature", "F,C9", "--roads", "2", "--out", out],
        &["`C9`", "C''4", "--literature"],
    );
    refuse(&["--roads", "0", "--out", out], &["--roads", "at least 1"]);
    refuse(
        &["--run", "robust", "--out", out],
        &["`robust` is not LABEL=DIR", "--run robust=runs/robust"],
    );
    refuse(
        &["--literature", "F,F", "--roads", "2", "--out", out],
        &["`F`", "labelled"],
    );
    assert!(
        !Path::new(out).join("holdout.csv").exists(),
        "nothing is written on bad input"
    );
}

/// A run stopped early (here `--stop-at`) has a `tradeoff.json` of the population it
/// stopped at: `mfde holdout` refuses it, saying it is unfinished, where it stopped and
/// how to finish it; once resumed to its end, the hold-out takes it. Before, the
/// unfinished run's design was validated as if it were the run's result.
#[test]
fn an_unfinished_run_is_refused_until_it_is_resumed_to_its_end() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("stopped");
    let run_text = run.to_str().unwrap();
    succeed(&[
        "optimize",
        "--preset",
        "paper-acc-v1",
        "--generations",
        "3",
        "--population",
        "8",
        "--stop-at",
        "1",
        "--quiet",
        "--out",
        run_text,
    ]);
    assert!(run.join("tradeoff.json").exists());
    let out = dir.path().join("out");
    let out_text = out.to_str().unwrap();
    let given = format!("s={run_text}");
    let args = [
        "--run",
        &given,
        "--literature",
        "",
        "--roads",
        "2",
        "--out",
        out_text,
    ];
    refuse(
        &args,
        &[
            "unfinished",
            "stopped after generation 1 of 3",
            &format!("mfde optimize --resume {run_text}"),
            "--run s=",
        ],
    );
    assert!(!out.exists(), "nothing is written");
    succeed(&["optimize", "--resume", run_text, "--quiet"]);
    let mut holdout = vec!["holdout"];
    holdout.extend(args);
    succeed(&holdout);
    assert!(out.join("holdout.csv").exists());
}
