//! The `mfde optimize` and `mfde bench-suite` commands, run as a user runs them: the
//! built binary on a small budget, checking the files it writes and its errors.

use std::path::Path;
use std::process::{Command, Output};

fn mfde(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mfde"))
        .args(args)
        .output()
        .expect("the mfde binary runs")
}

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut reader = csv::Reader::from_path(path).expect("readable CSV");
    let header = reader.headers().unwrap().iter().map(String::from).collect();
    let rows = reader
        .records()
        .map(|r| r.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

fn optimize(problem: &str, algorithm: &str, threads: &str, out: &Path) -> Output {
    mfde(&[
        "optimize",
        "--problem",
        problem,
        "--algorithm",
        algorithm,
        "--population",
        "12",
        "--generations",
        "6",
        "--seed",
        "3",
        "--threads",
        threads,
        "--out",
        out.to_str().unwrap(),
    ])
}

#[test]
fn optimize_writes_front_history_and_run_record() {
    let dir = tempfile::tempdir().unwrap();
    let started = std::time::Instant::now();
    let output = optimize("zdt1", "mfde", "2", dir.path());
    let process_seconds = started.elapsed().as_secs_f64();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );

    let (header, rows) = read_csv(&dir.path().join("front.csv"));
    assert_eq!(header.len(), 30 + 2 + 2);
    assert_eq!(&header[..2], ["x1", "x2"]);
    assert_eq!(&header[30..], ["f1", "f2", "rank", "crowding"]);
    assert_eq!(rows.len(), 12, "the whole final population");
    assert_eq!(rows[0][32], "0", "first front first");
    for row in &rows {
        let f1: f64 = row[30].parse().unwrap();
        assert_eq!(f1, row[0].parse::<f64>().unwrap(), "ZDT1's f1 is x1");
    }

    let (header, rows) = read_csv(&dir.path().join("history.csv"));
    assert_eq!(header.len(), 5 + 6 + 9 + 2);
    assert_eq!(
        &header[..5],
        [
            "generation",
            "evaluations",
            "failed_evaluations",
            "F",
            "diversity"
        ]
    );
    assert_eq!(header[5], "mu_gen_low");
    assert_eq!(header[11], "rule_gen_low_div_low");
    assert_eq!(&header[20..], ["hv", "elapsed_s"]);
    assert_eq!(rows.len(), 7, "generation 0 and six more");
    let last = &rows[6];
    assert_eq!(last[0], "6");
    assert_eq!(last[1], "84");
    assert_eq!(last[2], "0", "ZDT1 never fails");
    let f: f64 = last[3].parse().expect("MFDE records its fuzzy F");
    assert!((0.0..=1.0).contains(&f));
    let strengths: Vec<f64> = last[11..20].iter().map(|v| v.parse().unwrap()).collect();
    assert!(strengths.iter().any(|s| *s > 0.0), "some rule fires");

    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("run.json")).unwrap())
            .unwrap();
    assert_eq!(run["problem"], "zdt1");
    assert_eq!(run["config"]["seed"], 3);
    assert_eq!(run["config"]["population_size"], 12);
    assert_eq!(run["mfde_version"], env!("CARGO_PKG_VERSION"));
    // The session's wall time is measured inside the process, so it is positive (84
    // evaluations take time) and within the process's lifetime as seen from here.
    let wall = run["wall_seconds"]
        .as_f64()
        .expect("wall_seconds is a number");
    assert!(
        wall > 0.0 && wall < process_seconds,
        "wall_seconds {wall} outside (0, {process_seconds}) s"
    );
    assert_eq!(run["evaluations"], 84);
}

#[test]
fn the_same_seed_gives_the_same_front_whatever_the_thread_count() {
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    assert!(optimize("dtlz2", "nsga2", "2", a.path()).status.success());
    assert!(optimize("dtlz2", "nsga2", "1", b.path()).status.success());
    let front = |d: &Path| std::fs::read_to_string(d.join("front.csv")).unwrap();
    assert_eq!(front(a.path()), front(b.path()));
}

#[test]
fn an_unknown_problem_fails_with_the_valid_names() {
    let dir = tempfile::tempdir().unwrap();
    let output = optimize("zdt7", "mfde", "1", dir.path());
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("zdt7") && stderr.contains("zdt1, zdt2"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!dir.path().join("front.csv").exists());
}

#[test]
fn an_unknown_algorithm_fails_with_the_valid_names() {
    let dir = tempfile::tempdir().unwrap();
    let output = optimize("zdt1", "nsga3", "1", dir.path());
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("nsga3") && stderr.contains("mfde, "),
        "{stderr}"
    );
}

#[test]
fn bench_suite_writes_one_row_per_run_and_a_table_beside_pymoo() {
    let dir = tempfile::tempdir().unwrap();
    let output = mfde(&[
        "bench-suite",
        "--seeds",
        "2",
        "--generations",
        "3",
        "--population",
        "8",
        "--threads",
        "2",
        "--problems",
        "zdt1,dtlz1",
        "--algorithms",
        "mfde,gde3",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let (header, rows) = read_csv(&dir.path().join("suite.csv"));
    assert_eq!(
        header,
        [
            "problem",
            "algorithm",
            "seed",
            "population",
            "generations",
            "hv",
            "igd",
            "wall_s"
        ]
    );
    assert_eq!(rows.len(), 2 * 2 * 2);
    assert_eq!(&rows[0][..3], ["zdt1", "mfde", "1"]);
    assert_eq!(&rows[7][..3], ["dtlz1", "gde3", "2"]);
    for row in &rows {
        let igd: f64 = row[6].parse().unwrap();
        assert!(igd.is_finite() && igd > 0.0);
    }
    let table = std::fs::read_to_string(dir.path().join("suite.md")).unwrap();
    assert!(table.contains("| zdt1 | mfde |"), "{table}");
    assert!(
        table.contains("*pymoo-0.6.2-nsga2* | *0.867341*"),
        "{table}"
    );
    assert!(
        table.contains("fewer than the baseline's 31 seeds"),
        "{table}"
    );
}

#[test]
fn a_constrained_problem_runs_end_to_end_and_reports_feasible_designs() {
    use mfde::optim::problems::Benchmark;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("osy");
    let output = mfde(&[
        "optimize",
        "--problem",
        "osy",
        "--algorithm",
        "nsga2",
        "--population",
        "40",
        "--generations",
        "30",
        "--seed",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let osy = Benchmark::by_name("osy").unwrap();
    let (header, rows) = read_csv(&out.join("front.csv"));
    let column = |name: &str| header.iter().position(|h| h == name).expect(name);
    let (rank, violation) = (column("rank"), column("violation"));
    assert_eq!(violation, 8, "after x1..x6, f1, f2");
    let first: Vec<&Vec<String>> = rows.iter().filter(|r| r[rank] == "0").collect();
    assert!(!first.is_empty());
    for row in first {
        let x: Vec<f64> = row[..6].iter().map(|v| v.parse().unwrap()).collect();
        let g = osy.evaluation(&x).constraints;
        assert!(g.iter().all(|v| *v <= 0.0), "{x:?} violates {g:?}");
        assert_eq!(row[violation], "0.0", "the file says feasible too");
    }
    let suite = dir.path().join("suite");
    let output = mfde(&[
        "bench-suite",
        "--seeds",
        "1",
        "--generations",
        "20",
        "--population",
        "20",
        "--threads",
        "1",
        "--problems",
        "bnh,srn,tnk,osy",
        "--algorithms",
        "nsga2",
        "--out",
        suite.to_str().unwrap(),
    ]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let (_, rows) = read_csv(&suite.join("suite.csv"));
    let problems: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
    assert_eq!(problems, ["bnh", "srn", "tnk", "osy"]);
    for row in &rows {
        let hv: f64 = row[5].parse().unwrap();
        assert!(hv > 0.0, "{row:?}");
    }
}

#[test]
fn bench_suite_results_do_not_depend_on_the_thread_count() {
    let suite = |threads: &str| {
        let dir = tempfile::tempdir().unwrap();
        let output = mfde(&[
            "bench-suite",
            "--seeds",
            "3",
            "--generations",
            "4",
            "--population",
            "8",
            "--threads",
            threads,
            "--problems",
            "zdt3",
            "--algorithms",
            "mfde-plus,nsga2",
            "--out",
            dir.path().to_str().unwrap(),
        ]);
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let (_, rows) = read_csv(&dir.path().join("suite.csv"));
        // Everything but the wall time.
        rows.into_iter()
            .map(|mut r| {
                r.pop();
                r
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(suite("1"), suite("2"));
}

#[test]
fn benchmarks_and_configs_default_to_mfde_hv_and_the_paper_presets_keep_mfde() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("zdt1");
    let output = crate::mfde(&[
        "optimize",
        "--problem",
        "zdt1",
        "--generations",
        "2",
        "--population",
        "8",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.starts_with("mfde-hv on zdt1:"), "{stdout}");
    for preset in [
        "paper-acc-v1",
        "paper-acc-v2",
        "paper-acc-d1",
        "paper-acc-d2",
        "paper-5obj",
    ] {
        let printed = crate::mfde(&["optimize", "--print-config", preset]);
        let text = String::from_utf8_lossy(&printed.stdout);
        assert!(
            text.contains("algorithm = \"mfde\"  # faithful MFDE"),
            "{preset} must keep faithful mfde and say why:\n{text}"
        );
    }
    let default = mfde::experiment::config::OptimizerSection::default();
    assert_eq!(default.algorithm, "mfde-hv");
}

#[test]
fn mfde_hv_history_has_its_operator_shares_and_a_resume_keeps_them() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name);
    let run = |out: &Path, extra: &[&str]| {
        let mut args = vec![
            "optimize",
            "--problem",
            "zdt4",
            "--algorithm",
            "mfde-hv",
            "--population",
            "12",
            "--generations",
            "6",
            "--checkpoint-every",
            "2",
            "--seed",
            "5",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(extra);
        let output = mfde(&args);
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
    };
    run(&path("full"), &[]);
    let (header, rows) = read_csv(&path("full").join("history.csv"));
    assert_eq!(header.len(), 5 + 6 + 9 + 3 + 2);
    assert_eq!(
        &header[20..],
        ["share_de", "share_de_pm", "share_sbx_pm", "hv", "elapsed_s"]
    );
    assert_eq!(rows.len(), 7);
    assert!(
        rows[0][20..23].iter().all(String::is_empty),
        "the initial population was drawn by no operator: {:?}",
        rows[0]
    );
    let shares =
        |row: &[String]| -> Vec<f64> { row[20..23].iter().map(|v| v.parse().unwrap()).collect() };
    let first = shares(&rows[1]);
    assert!(
        first.iter().all(|s| (s - 1.0 / 3.0).abs() < 1e-12),
        "generation 1 draws with the equal initial shares: {first:?}"
    );
    for row in &rows[1..] {
        let s = shares(row);
        assert!((s.iter().sum::<f64>() - 1.0).abs() < 1e-12, "{s:?}");
        assert!(
            s.iter().all(|&v| v >= 0.05 / 1.15),
            "the floor holds: {s:?}"
        );
    }
    assert!(
        rows[2..].iter().any(|row| shares(row) != first),
        "the shares adapt after the first survival"
    );

    run(&path("stopped"), &["--stop-at", "3"]);
    let resumed = path("stopped");
    let output = mfde(&["optimize", "--resume", resumed.to_str().unwrap(), "--quiet"]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let without_elapsed = |dir: &Path| -> Vec<Vec<String>> {
        let (head, rows) = read_csv(&dir.join("history.csv"));
        std::iter::once(head)
            .chain(rows)
            .map(|mut row| {
                row.pop();
                row
            })
            .collect()
    };
    assert_eq!(without_elapsed(&path("full")), without_elapsed(&resumed));
    let front = |d: &Path| std::fs::read_to_string(d.join("front.csv")).unwrap();
    assert_eq!(front(&path("full")), front(&resumed));
}

#[test]
fn histories_of_algorithms_without_operator_shares_have_no_share_columns() {
    for algorithm in ["mfde-plus", "nsga2", "gde3"] {
        let dir = tempfile::tempdir().unwrap();
        assert!(
            optimize("zdt1", algorithm, "1", dir.path())
                .status
                .success()
        );
        let (header, _) = read_csv(&dir.path().join("history.csv"));
        assert_eq!(header.len(), 5 + 6 + 9 + 2, "{algorithm}");
        assert!(
            !header.iter().any(|h| h.starts_with("share_")),
            "{algorithm}"
        );
    }
}
