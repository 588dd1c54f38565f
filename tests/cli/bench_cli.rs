//! `mfde bench --quick` runs end to end on Vehicle5Dof and writes a complete
//! bench.json. Timings are not asserted (speed is for the benchmark itself), only that
//! every figure was measured: present, finite and positive.
//!
//! The FMU is read from `MFDE_VEHICLE_FMU` (default `<repo>/target/fmu/Vehicle5Dof.fmu`);
//! the test fails, never skips, when it is missing.

use common::vehicle_fmu;
use mfde_test_support as common;

use serde_json::Value;
use std::process::Command;

fn positive(report: &Value, pointer: &str) -> f64 {
    let value = report
        .pointer(pointer)
        .unwrap_or_else(|| panic!("bench.json has no {pointer}: {report:#}"));
    let number = value
        .as_f64()
        .unwrap_or_else(|| panic!("{pointer} is not a number: {value}"));
    assert!(
        number.is_finite() && number > 0.0,
        "{pointer} = {number} is not a positive figure"
    );
    number
}

/// `mfde bench --quick` and `extra` arguments into a fresh directory; the printed
/// table, the parsed bench.json and the directory.
fn quick_bench(extra: &[&str]) -> (String, Value, tempfile::TempDir) {
    let out = tempfile::tempdir().unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_mfde"))
        .args(["bench", "--quick", "--fmu"])
        .arg(vehicle_fmu())
        .arg("--out")
        .arg(out.path())
        .args(extra)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "mfde bench --quick {extra:?} failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let table = String::from_utf8_lossy(&output.stdout).into_owned();
    assert!(
        table.contains("| figure | mfde |"),
        "no table printed: {table}"
    );
    let json = std::fs::read_to_string(out.path().join("bench.json")).unwrap();
    (table, serde_json::from_str(&json).unwrap(), out)
}

/// The evaluations of a `--quick` paper run: 80 designs x (1 + 10 generations).
const QUICK_PAPER_EVALUATIONS: f64 = 880.0;

#[test]
fn quick_bench_writes_every_figure() {
    let (table, report, out) = quick_bench(&[]);
    for pointer in [
        "/evaluation/c_abi_ms/median",
        "/evaluation/direct_ms/median",
        "/throughput/one_thread_per_second/median",
        "/throughput/all_threads_per_second/median",
        "/paper_run/wall_seconds/median",
        "/paper_run/cpu_seconds/median",
        "/paper_run/peak_rss_mb",
        "/paper_one_thread/wall_seconds/median",
        "/paper_one_thread/cpu_seconds/median",
        "/master/replay_seconds/median",
        "/master/replay_cpu_seconds/median",
        "/monte_carlo/wall_seconds/median",
        "/monte_carlo/cpu_seconds/median",
        "/monte_carlo/peak_rss_mb",
        "/bench_peak_rss_mb",
        "/machine/cores",
        "/settings/repetitions",
    ] {
        positive(&report, pointer);
    }
    for run in ["paper_run", "paper_one_thread", "master"] {
        assert_eq!(
            positive(&report, &format!("/{run}/evaluations")),
            QUICK_PAPER_EVALUATIONS,
            "{run}"
        );
    }
    // The difference of two timings on a shared machine: finite, of either sign.
    for figure in ["us_per_evaluation", "cpu_us_per_evaluation"] {
        let master = report.pointer(&format!("/master/{figure}/median")).unwrap();
        assert!(
            master.as_f64().is_some_and(f64::is_finite),
            "{figure}: {master}"
        );
    }
    assert!(
        table.contains("the master's cost per evaluation"),
        "{table}"
    );
    assert_eq!(positive(&report, "/monte_carlo/evaluations"), 18_000.0);
    let overhead = report
        .pointer("/evaluation/c_abi_overhead_percent")
        .unwrap();
    assert!(
        overhead.as_f64().is_some_and(f64::is_finite),
        "overhead {overhead}"
    );
    assert!(report["peers"].is_null(), "peers ran without --peers");
    assert!(report["pipelines"].is_null(), "pymoo ran without --peers");
    let markdown = std::fs::read_to_string(out.path().join("bench.md")).unwrap();
    assert_eq!(
        markdown.trim_end(),
        table.trim_end(),
        "bench.md is the printed table"
    );
}

/// With `--peers`, the pymoo + fmpy pipeline runs in full at the bench's budget, serial
/// and on a pool of as many processes as mfde has threads, beside mfde's own runs. Needs
/// python3 with fmpy and pymoo (tests/requirements.txt); fails without them.
#[test]
fn bench_with_peers_runs_the_whole_pymoo_pipeline() {
    let (table, report, _out) = quick_bench(&["--peers"]);
    let threads = positive(&report, "/throughput/threads");
    for (pipeline, processes) in [("serial", 1.0), ("pool", threads)] {
        let at = |field: &str| format!("/pipelines/{pipeline}/{field}");
        assert_eq!(
            positive(&report, &at("evaluations")),
            QUICK_PAPER_EVALUATIONS,
            "{pipeline}: the peer runs the same budget as mfde"
        );
        assert_eq!(positive(&report, &at("processes")), processes);
        positive(&report, &at("wall_seconds/median"));
        let pymoo = report
            .pointer(&at("versions/pymoo"))
            .and_then(Value::as_str);
        assert_eq!(pymoo, Some("0.6.2"), "{pipeline}: {report:#}");
    }
    positive(&report, "/peers/fmpy_fmu2slave/seconds_per_evaluation");
    let row = table
        .lines()
        .find(|l| l.contains("vs pymoo NSGA-II + fmpy, serial"))
        .unwrap_or_else(|| panic!("no pipeline row: {table}"));
    let cells: Vec<&str> = row.split('|').map(str::trim).collect();
    let ratio: f64 = cells[4]
        .strip_suffix('x')
        .and_then(|r| r.parse().ok())
        .unwrap_or_else(|| panic!("no peer / mfde ratio in {row}"));
    assert!(ratio > 0.0, "{row}");
}

#[test]
fn a_missing_fmu_is_named_once_with_the_fix() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.fmu");
    let mut command = Command::new(crate::MFDE);
    command
        .args(["bench", "--quick", "--fmu"])
        .arg(&missing)
        .arg("--out")
        .arg(dir.path().join("out"));
    let stderr = crate::assert_refused(command, &["missing.fmu", "cargo xtask fmu"]);
    for once in ["No such file", "missing.fmu"] {
        assert_eq!(
            stderr.matches(once).count(),
            1,
            "`{once}` once, not repeated: {stderr}"
        );
    }
}
