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

#[test]
fn quick_bench_writes_every_figure() {
    let out = tempfile::tempdir().unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_mfde"))
        .args(["bench", "--quick", "--fmu"])
        .arg(vehicle_fmu())
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "mfde bench --quick failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let table = String::from_utf8_lossy(&output.stdout);
    assert!(
        table.contains("| figure | mfde |"),
        "no table printed: {table}"
    );
    let json = std::fs::read_to_string(out.path().join("bench.json")).unwrap();
    let report: Value = serde_json::from_str(&json).unwrap();
    for pointer in [
        "/evaluation/c_abi_ms/median",
        "/evaluation/direct_ms/median",
        "/throughput/one_thread_per_second/median",
        "/throughput/all_threads_per_second/median",
        "/paper_run/wall_seconds/median",
        "/paper_run/cpu_seconds/median",
        "/paper_run/peak_rss_mb",
        "/monte_carlo/wall_seconds/median",
        "/monte_carlo/cpu_seconds/median",
        "/monte_carlo/peak_rss_mb",
        "/bench_peak_rss_mb",
        "/machine/cores",
        "/settings/repetitions",
    ] {
        positive(&report, pointer);
    }
    assert_eq!(positive(&report, "/paper_run/evaluations"), 19_280.0);
    assert_eq!(positive(&report, "/monte_carlo/evaluations"), 18_000.0);
    let overhead = report
        .pointer("/evaluation/c_abi_overhead_percent")
        .unwrap();
    assert!(
        overhead.as_f64().is_some_and(f64::is_finite),
        "overhead {overhead}"
    );
    assert!(report["peers"].is_null(), "peers ran without --peers");
    let markdown = std::fs::read_to_string(out.path().join("bench.md")).unwrap();
    assert_eq!(
        markdown.trim_end(),
        table.trim_end(),
        "bench.md is the printed table"
    );
}
