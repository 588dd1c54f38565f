//! Robust and constrained runs of `mfde optimize` on the vehicle FMU, end to end: the
//! same files for 1 and 2 threads, checkpoint then resume with scenarios and
//! constraints, `evaluations.csv` against the front, and maximised objectives shown in
//! the user's sense.

use std::path::Path;
use std::process::Output;

use super::experiment_optimize::{csv_table, json, mfde, read, run_ok};

/// The constrained robust preset, shortened: 4 roads instead of 16.
fn short_config(dir: &Path) -> std::path::PathBuf {
    let text = mfde_preset("paper-5obj-robust-constrained")
        .replace("count = 16", "count = 4")
        .replace("upper = 0.05", "upper = 0.045");
    let path = dir.join("robust.toml");
    std::fs::write(&path, text).expect("write config");
    path
}

fn mfde_preset(name: &str) -> String {
    let output = run_ok(&["optimize", "--print-config", name]);
    String::from_utf8(output.stdout).expect("utf-8")
}

fn robust_run(config: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "optimize",
        "--config",
        config.to_str().expect("utf-8"),
        "--generations",
        "6",
        "--population",
        "12",
        "--checkpoint-every",
        "2",
        "--quiet",
        "--per-scenario",
        "--out",
        out.to_str().expect("utf-8"),
    ];
    args.extend(extra);
    run_ok(&args)
}

const FILES: [&str; 4] = [
    "front.csv",
    "population.csv",
    "evaluations.csv",
    "tradeoff.json",
];

#[test]
fn robust_constrained_runs_do_not_depend_on_the_thread_count() {
    let dir = tempfile::tempdir().expect("temp dir");
    let config = short_config(dir.path());
    let (one, two) = (dir.path().join("one"), dir.path().join("two"));
    robust_run(&config, &one, &["--threads", "1"]);
    robust_run(&config, &two, &["--threads", "2"]);
    for file in FILES {
        assert_eq!(read(one.join(file)), read(two.join(file)), "{file}");
    }
    let record = json(one.join("run.json"));
    let spec = &record["problem_spec"];
    assert_eq!(spec["scenario_count"], 4);
    assert_eq!(spec["scenario_labels"][3], "road_seed=4");
    assert_eq!(spec["objectives"][0]["statistic"]["name"], "mean");
    assert_eq!(spec["constraints"][0]["statistic"]["name"], "max");
    assert_eq!(spec["constraints"][0]["upper"], 0.045);
}

#[test]
fn a_resumed_robust_run_ends_as_the_uninterrupted_one() {
    let dir = tempfile::tempdir().expect("temp dir");
    let config = short_config(dir.path());
    let (full, stopped) = (dir.path().join("full"), dir.path().join("stopped"));
    robust_run(&config, &full, &[]);
    robust_run(&config, &stopped, &["--stop-at", "3"]);
    // Rows written after the checkpoint by a run killed before it replaced
    // checkpoint.json: the resume cuts them off. It is not given --per-scenario again.
    let mut file = std::fs::OpenOptions::new()
        .append(true)
        .open(stopped.join("evaluations.csv"))
        .expect("open");
    std::io::Write::write_all(&mut file, b"3,0,0,road_seed=1,1,2,3\n").expect("append");
    drop(file);
    run_ok(&[
        "optimize",
        "--resume",
        stopped.to_str().expect("utf-8"),
        "--quiet",
    ]);
    for file in FILES {
        assert_eq!(read(full.join(file)), read(stopped.join(file)), "{file}");
    }
    let evaluations = read(full.join("evaluations.csv"));
    assert_eq!(
        evaluations.lines().count(),
        1 + 12 * 7 * 4,
        "a header, then every design of generations 0-6 on 4 roads"
    );
}

#[test]
fn front_values_are_the_statistics_of_the_per_scenario_values() {
    let dir = tempfile::tempdir().expect("temp dir");
    let config = dir.path().join("max.toml");
    let text = mfde_preset("paper-5obj-robust")
        .replace("count = 16", "count = 3")
        .replace(
            "output = \"peak_v_2\"\naggregate = \"fmu\"",
            "output = \"peak_v_2\"\naggregate = \"fmu\"\nsense = \"maximize\"\nstatistic = \"max\"",
        );
    assert!(text.contains("sense = \"maximize\""), "the edit applied");
    std::fs::write(&config, text).expect("write");
    let out = dir.path().join("run");
    run_ok(&[
        "optimize",
        "--config",
        config.to_str().expect("utf-8"),
        "--generations",
        "2",
        "--population",
        "8",
        "--per-scenario",
        "--quiet",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    let (front_header, front) = csv_table(out.join("front.csv"));
    let (eval_header, evaluations) = csv_table(out.join("evaluations.csv"));
    let column = |header: &[String], name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
    };
    let acc = column(&front_header, "mean_peak_acc_seat");
    let v2 = column(&front_header, "max_peak_v_2");
    let (e_acc, e_v2) = (
        column(&eval_header, "peak_acc_seat"),
        column(&eval_header, "peak_v_2"),
    );
    let number = |cell: &str| cell.parse::<f64>().expect("number");
    for row in &front {
        // The design's rows in evaluations.csv: same variables, cell for cell.
        let on_roads: Vec<&Vec<String>> = evaluations
            .iter()
            .filter(|e| e[4..11] == row[0..7])
            .collect();
        assert!(on_roads.len() >= 3, "every road of {:?}", &row[0..7]);
        let roads = &on_roads[on_roads.len() - 3..];
        let mean = roads.iter().map(|e| number(&e[e_acc])).sum::<f64>() / 3.0;
        assert_eq!(number(&row[acc]), mean);
        // Maximised, and shown as the FMU gives it: positive, the largest road's value.
        let largest = roads
            .iter()
            .map(|e| number(&e[e_v2]))
            .fold(f64::MIN, f64::max);
        assert_eq!(number(&row[v2]), largest);
        assert!(largest > 0.0);
    }
    let tradeoff = json(out.join("tradeoff.json"));
    assert!(
        tradeoff["objectives"]["max_peak_v_2"]
            .as_f64()
            .expect("number")
            > 0.0
    );
}

#[test]
fn a_robust_config_error_exits_non_zero_with_its_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    let config = dir.path().join("bad.toml");
    let text = mfde_preset("paper-5obj-robust").replacen(
        "output = \"peak_v_1\"",
        "output = \"peak_v_1\"\nstatistic = \"quantile\"\nq = 95",
        1,
    );
    std::fs::write(&config, &text).expect("write");
    let output = mfde()
        .args(["optimize", "--config", config.to_str().expect("utf-8")])
        .args(["--out", dir.path().join("run").to_str().expect("utf-8")])
        .output()
        .expect("runs");
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("q = 95 is outside (0, 1)"), "{stderr}");
    assert!(stderr.contains("line "), "{stderr}");
    assert!(!stderr.contains("panicked") && !stderr.contains("RUST_BACKTRACE"));
    assert!(!dir.path().join("run").exists(), "nothing runs");
}

#[test]
fn another_algorithm_over_a_preset_takes_or_drops_its_mfde_options() {
    let dir = tempfile::tempdir().expect("temp dir");
    let run = |algorithm: &str| {
        let out = dir.path().join(algorithm);
        let output = run_ok(&[
            "optimize",
            "--preset",
            "paper-acc-v1",
            "--algorithm",
            algorithm,
            "--generations",
            "2",
            "--population",
            "8",
            "--quiet",
            "--out",
            out.to_str().expect("utf-8"),
        ]);
        (
            read(out.join("config.toml")),
            String::from_utf8_lossy(&output.stderr).into_owned(),
        )
    };
    let (nsga2, note) = run("nsga2");
    assert!(
        note.contains(
            "does not use the configuration's MFDE options (cr, diversity, repair, mutation)"
        ),
        "{note}"
    );
    assert!(
        !nsga2.contains("cr =") && nsga2.contains("algorithm = \"nsga2\""),
        "{nsga2}"
    );
    let (hv, note) = run("mfde-hv");
    assert!(note.is_empty(), "{note}");
    assert!(
        hv.contains("cr = 0.9") && hv.contains("algorithm = \"mfde-hv\""),
        "{hv}"
    );
}

#[test]
fn constrained_fronts_hold_feasible_designs_and_the_violation_is_written() {
    let dir = tempfile::tempdir().expect("temp dir");
    let config = short_config(dir.path());
    let out = dir.path().join("run");
    robust_run(&config, &out, &[]);
    for file in ["front.csv", "population.csv"] {
        let (header, _) = csv_table(out.join(file));
        let at = header
            .iter()
            .position(|h| h == "violation")
            .expect("violation");
        assert_eq!(header[at + 1], "rank", "{file}: violation before rank");
    }
    let (header, rows) = csv_table(out.join("front.csv"));
    let (violation, rank) = (
        header
            .iter()
            .position(|h| h == "violation")
            .expect("violation"),
        header.iter().position(|h| h == "rank").expect("rank"),
    );
    let feasible = rows.iter().filter(|r| r[violation] == "0.0").count();
    assert!(feasible > 0, "some design meets 4.5 cm on 4 roads");
    for row in rows.iter().filter(|r| r[rank] == "0") {
        assert_eq!(
            row[violation], "0.0",
            "the first front is feasible: {row:?}"
        );
    }
    let tradeoff = json(out.join("tradeoff.json"));
    assert_eq!(tradeoff["feasible"], true);
    assert_eq!(tradeoff["violation"], 0.0);
    let record = json(out.join("run.json"));
    assert_eq!(
        record["problem_spec"]["final_feasible"].as_u64(),
        Some(feasible as u64)
    );
}

#[test]
fn a_run_without_a_feasible_design_says_so_and_shows_the_least_violating() {
    let dir = tempfile::tempdir().expect("temp dir");
    let config = dir.path().join("impossible.toml");
    let text = mfde_preset("paper-5obj-robust-constrained")
        .replace("count = 16", "count = 2")
        .replace("upper = 0.05", "upper = 0.001");
    std::fs::write(&config, text).expect("write");
    let out = dir.path().join("run");
    let output = run_ok(&[
        "optimize",
        "--config",
        config.to_str().expect("utf-8"),
        "--generations",
        "2",
        "--population",
        "8",
        "--quiet",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("no design of the final population meets every constraint"),
        "{stderr}"
    );
    assert!(stderr.contains("relax the limits"), "{stderr}");
    let tradeoff = json(out.join("tradeoff.json"));
    assert_eq!(tradeoff["feasible"], false);
    let least = tradeoff["violation"].as_f64().expect("violation");
    let (header, rows) = csv_table(out.join("population.csv"));
    let at = header
        .iter()
        .position(|h| h == "violation")
        .expect("violation");
    let smallest = rows
        .iter()
        .rev()
        .take(8)
        .map(|r| r[at].parse::<f64>().expect("number"))
        .fold(f64::MAX, f64::min);
    assert!(least > 0.0);
    assert_eq!(
        least, smallest,
        "the least violating design of the final population"
    );
}
