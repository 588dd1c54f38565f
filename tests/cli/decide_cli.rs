//! `mfde decide` end to end: on a benchmark run (its normalised-sum choice is the run's
//! `tradeoff.json`), on a vehicle run (units and senses from `run.json`), on a CSV front
//! with a maximised objective, and every bad input refused with the fix and no
//! backtrace.

use std::path::Path;
use std::process::Command;

use serde_json::Value;

use super::experiment_optimize::{csv_table, json, mfde, run_ok};

/// A short ZDT1 run (no FMU) in `out`.
fn zdt1_run(out: &Path) {
    let out = out.to_str().expect("utf-8 path");
    run_ok(&[
        "optimize",
        "--problem",
        "zdt1",
        "--generations",
        "15",
        "--population",
        "24",
        "--quiet",
        "--out",
        out,
    ]);
}

fn decide_json(args: &[&str]) -> Value {
    let mut all = vec!["decide", "--json"];
    all.extend(args);
    let output = run_ok(&all);
    serde_json::from_slice(&output.stdout).expect("decide --json prints JSON")
}

#[test]
fn every_method_chooses_a_feasible_first_front_member_and_normalised_sum_is_the_trade_off() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("zdt1");
    zdt1_run(&out);
    let run = out.to_str().expect("utf-8 path");
    let (header, rows) = csv_table(out.join("front.csv"));
    let column = |name: &str| header.iter().position(|h| h == name).expect(name);
    let (f1, f2, rank) = (column("f1"), column("f2"), column("rank"));

    let chosen = decide_json(&[run]);
    let tradeoff = json(out.join("tradeoff.json"));
    assert_eq!(chosen["method"], "normalised-sum");
    assert_eq!(chosen["design"], tradeoff["design"]);
    assert_eq!(chosen["score"], tradeoff["score"]);
    assert!(
        chosen["normalisation"]
            .as_str()
            .expect("text")
            .contains("ideal and nadir"),
        "{chosen}"
    );

    for args in [
        vec!["--method", "knee"],
        vec!["--method", "pseudo-weights", "--weights", "0.3,0.7"],
        vec![
            "--method",
            "asf",
            "--reference",
            "0.2,0.4",
            "--weights",
            "1,2",
        ],
        vec!["--method", "compromise", "--p", "inf"],
        vec!["--method", "compromise", "--p", "3", "--weights", "2,1"],
    ] {
        let mut all = vec![run];
        all.extend(&args);
        let chosen = decide_json(&all);
        let row = &rows[chosen["row"].as_u64().expect("a row") as usize];
        assert_eq!(row[rank], "0", "{args:?}: a first-front member");
        let objectives = &chosen["objectives"];
        for (k, c) in [(0, f1), (1, f2)] {
            let value = objectives[k]["value"].as_f64().expect("a value");
            assert_eq!(value, row[c].parse::<f64>().expect("a number"), "{args:?}");
            let (ideal, nadir) = (&objectives[k]["ideal"], &objectives[k]["nadir"]);
            assert!(ideal.as_f64() <= Some(value) && Some(value) <= nadir.as_f64());
        }
        assert_eq!(chosen["method"], args[1]);
    }
    // The Chebyshev choice is recorded with p as text (JSON has no infinity).
    let chebyshev = decide_json(&[run, "--method", "compromise", "--p", "inf"]);
    assert_eq!(chebyshev["settings"]["p"], "inf");
    // Pseudo-weights towards f1 and towards f2 choose the two ends of the front.
    let towards = |w: &str| decide_json(&[run, "--method", "pseudo-weights", "--weights", w]);
    let f1_end = towards("1,0");
    let f2_end = towards("0,1");
    assert_eq!(f1_end["objectives"][0]["normalised"], 0.0);
    assert_eq!(f2_end["objectives"][1]["normalised"], 0.0);
}

#[test]
fn a_vehicle_run_shows_units_and_the_table_says_how_it_normalised() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("acc-v1");
    let out_text = out.to_str().expect("utf-8 path");
    run_ok(&[
        "optimize",
        "--preset",
        "paper-acc-v1",
        "--generations",
        "5",
        "--population",
        "16",
        "--quiet",
        "--out",
        out_text,
    ]);
    let output = run_ok(&["decide", out_text, "--method", "knee"]);
    let table = String::from_utf8(output.stdout).expect("utf-8");
    for needle in [
        "method         knee",
        "normalisation  the front's ideal and nadir points",
        "peak_acc_seat  m/s2  min",
        "peak_v_1       m/s   min",
        "k_ss",
    ] {
        assert!(table.contains(needle), "{needle} in:\n{table}");
    }
}

#[test]
fn a_csv_front_honours_maximised_objectives() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("front.csv");
    // comfort minimised, grip maximised: (0.3, 7) is the balanced design; read as two
    // minimised objectives the balanced one would be (0.1, 1).
    std::fs::write(
        &path,
        "label,stiffness,comfort,grip\nA,1,0.5,9\nB,2,0.1,1\nC,3,0.3,7\n",
    )
    .expect("csv");
    let path = path.to_str().expect("utf-8 path");
    let front = ["--front", path, "--objectives", "comfort,grip"];
    let mut args = front.to_vec();
    args.extend(["--maximize", "grip"]);
    let chosen = decide_json(&args);
    assert_eq!(chosen["row"], 2);
    assert_eq!(chosen["design"]["stiffness"], 3.0);
    assert_eq!(chosen["objectives"][1]["sense"], "maximize");
    assert_eq!(chosen["objectives"][1]["ideal"], 9.0, "the best grip");
    assert_eq!(chosen["objectives"][1]["nadir"], 1.0, "the worst grip");
    // An ASF reference is given in the user's sense: grip 9 is asked for.
    args.extend([
        "--method",
        "asf",
        "--reference",
        "0.5,9",
        "--weights",
        "1,1",
    ]);
    assert_eq!(decide_json(&args)["row"], 0);
    assert_eq!(decide_json(&front)["row"], 1, "both minimised");
}

/// `mfde decide ARGS` must fail naming `needles`, without a backtrace.
fn refuse(args: &[&str], needles: &[&str]) {
    let mut command = Command::new(super::MFDE);
    command.arg("decide").args(args);
    super::assert_refused(command, needles);
}

#[test]
fn bad_decide_input_fails_naming_the_problem_and_the_fix() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("zdt1");
    zdt1_run(&out);
    let run = out.to_str().expect("utf-8 path");
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).expect("a directory");
    let nowhere = dir.path().join("nowhere");
    refuse(
        &[run, "--method", "best"],
        &[
            "unknown method `best`",
            "normalised-sum, asf, pseudo-weights, knee, compromise",
        ],
    );
    refuse(
        &[run, "--method", "pseudo-weights", "--weights", "1,2,3"],
        &[
            "3 values for 2 objectives",
            "give one value per objective",
            "f1, f2",
        ],
    );
    refuse(
        &[run, "--method", "pseudo-weights", "--weights", "-1,2"],
        &["non-negative and not all zero"],
    );
    refuse(
        &[run, "--method", "compromise", "--weights", "0,0"],
        &["non-negative and not all zero"],
    );
    refuse(
        &[run, "--method", "pseudo-weights"],
        &[
            "pseudo-weights needs the target weights",
            "--weights with 2 values",
        ],
    );
    refuse(
        &[run, "--method", "compromise", "--p", "0.5"],
        &["give p >= 1"],
    );
    refuse(
        &[run, "--method", "asf", "--reference", "1,2,3"],
        &["the reference point: 3 values for 2 objectives"],
    );
    refuse(&[run, "--method", "asf"], &["asf needs a reference point"]);
    refuse(
        &[run, "--method", "knee", "--p", "2"],
        &["knee does not take --p", "leave it out"],
    );
    refuse(
        &[nowhere.to_str().expect("utf-8")],
        &["is not a directory", "mfde optimize"],
    );
    refuse(
        &[empty.to_str().expect("utf-8")],
        &[
            "is not a finished run directory",
            "mfde optimize --preset paper-5obj --out",
        ],
    );
    refuse(&[], &["--front"]);
    // --objectives and --maximize are for a CSV front: a run's objectives are its own.
    for (option, value) in [("--maximize", "f2"), ("--objectives", "f1")] {
        refuse(
            &[run, option, value],
            &[
                &format!("{option} is for a CSV front (--front FILE.csv) only"),
                "the run's own",
                &format!("leave {option} out"),
            ],
        );
    }
}

#[test]
fn a_closed_pipe_is_not_an_error() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("zdt1");
    zdt1_run(&out);
    let mut child = mfde()
        .args(["decide", out.to_str().expect("utf-8"), "--json"])
        .env("RUST_BACKTRACE", "1")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("mfde runs");
    drop(child.stdout.take());
    let output = child.wait_with_output().expect("mfde ends");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// `mfde decide RUN` on a run with no feasible design: refused with the message naming
/// that and every one of `needles`, and advising a new, longer run rather than
/// `--resume`. Returns the message.
fn refused_as_infeasible(run: &str, needles: &[&str]) -> String {
    let mut command = Command::new(super::MFDE);
    command.args(["decide", run]);
    let mut all = vec!["no feasible non-dominated design"];
    all.extend(needles);
    let message = super::assert_refused(command, &all);
    assert!(!message.contains("optimize --resume"), "{message}");
    message
}

/// The command of the advice in `message` (the text between "`mfde " and the next "`"),
/// as arguments, with `NEW_DIR` replaced by `out`.
fn advised_command(message: &str, out: &Path) -> Vec<String> {
    let start = message
        .find("`mfde optimize ")
        .expect("a command in the advice")
        + 6;
    let end = start + message[start..].find('`').expect("the command's end");
    let out = out.to_str().expect("utf-8 path");
    message[start..end]
        .split_whitespace()
        .map(|word| word.replace("NEW_DIR", out))
        .collect()
}

#[test]
fn an_infeasible_benchmark_run_is_advised_a_command_that_runs() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("zdt1");
    let out_text = out.to_str().expect("utf-8 path");
    // x1 = 0.3 and the rest 0 is on ZDT1's Pareto front: no design dominates it, so no
    // design meets the run's constraints (the baseline's bounds).
    let mut baseline = vec!["x1=0.3".to_owned()];
    baseline.extend((2..=30).map(|i| format!("x{i}=0")));
    let baseline = baseline.join(",");
    run_ok(&[
        "optimize",
        "--problem",
        "zdt1",
        "--generations",
        "4",
        "--population",
        "12",
        "--improve-on",
        &baseline,
        "--quiet",
        "--out",
        out_text,
    ]);
    let message = refused_as_infeasible(
        out_text,
        &[
            "`mfde optimize --problem zdt1 --improve-on DESIGN --generations 8 --out NEW_DIR`",
            "baseline.json",
        ],
    );
    // The advice runs: a new, longer run (with the run's --improve-on again).
    let new = dir.path().join("longer");
    let mut advised = advised_command(&message, &new);
    let design = advised
        .iter()
        .position(|a| a == "DESIGN")
        .expect("--improve-on DESIGN in the command");
    advised[design] = baseline;
    advised.extend(["--population", "12", "--quiet"].map(str::to_owned));
    let advised: Vec<&str> = advised.iter().map(String::as_str).collect();
    run_ok(&advised);
    assert_eq!(json(new.join("run.json"))["generations_completed"], 8);
}

#[test]
fn an_infeasible_vehicle_run_is_advised_a_command_that_runs() {
    let dir = tempfile::tempdir().expect("temp dir");
    let config = dir.path().join("capped.toml");
    let preset = run_ok(&["optimize", "--print-config", "paper-acc-v1"]);
    let mut text = String::from_utf8(preset.stdout).expect("utf-8");
    // No suspension keeps the front wheel's travel under 0.1 mm on the paper's road.
    text += "\n[[constraint]]\noutput = \"peak_d_1\"\nupper = 0.0001\n";
    std::fs::write(&config, text).expect("config");
    let out = dir.path().join("capped");
    let out_text = out.to_str().expect("utf-8 path");
    run_ok(&[
        "optimize",
        "--config",
        config.to_str().expect("utf-8 path"),
        "--generations",
        "2",
        "--population",
        "8",
        "--quiet",
        "--out",
        out_text,
    ]);
    let message = refused_as_infeasible(
        out_text,
        &["[[constraint]]", "--generations 4 --out NEW_DIR"],
    );
    // The advice runs: a new, longer run from the run's own configuration.
    let new = dir.path().join("longer");
    let mut advised = advised_command(&message, &new);
    assert!(advised.contains(&"--config".to_owned()), "{advised:?}");
    advised.push("--quiet".to_owned());
    let advised: Vec<&str> = advised.iter().map(String::as_str).collect();
    run_ok(&advised);
    assert_eq!(json(new.join("run.json"))["generations_completed"], 4);
}

#[test]
fn a_csv_column_of_numbers_with_nan_or_inf_is_refused_not_dropped() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("f.csv");
    let path_text = path.to_str().expect("utf-8 path");
    for value in ["nan", "inf"] {
        std::fs::write(&path, format!("a,b\n1,{value}\n2,1\n")).expect("csv");
        let needles = [
            "row 0",
            "objective column `b`",
            &format!("`{value}` is not a finite number"),
            "fix the value or remove the row",
        ];
        // Without --objectives, `b` is an objective all the same: not decided on `a` alone.
        let mut needles_auto = needles.to_vec();
        needles_auto.push("--objectives");
        refuse(&["--front", path_text], &needles_auto);
        refuse(&["--front", path_text, "--objectives", "a,b"], &needles);
    }
}
