//! Calibration objectives end to end: the shipped example configuration
//! (`examples/calibration/calibration.toml`) recovers the front suspension's known
//! damping and stiffness from a noisy response the FMU itself simulated, in process and
//! in child processes alike; a bad reference file stops `mfde optimize` before it
//! writes anything.

use mfde_test_support as common;

use std::path::{Path, PathBuf};
use std::process::Output;

use mfde::experiment::reference::{synthetic_measurement, write_reference};
use mfde::fmi::Fmu;

/// The values to recover: c_s1 in N.s/m, k_s1 in N/m (inside the FMU's bounds
/// [500, 2000] and [10000, 20000], away from them).
const TRUTH: [(&str, f64); 2] = [("c_s1", 1100.0), ("k_s1", 17_000.0)];
/// Noise on d_1, m: a fifth of its 5 mm RMS on the default road.
const NOISE: f64 = 1e-3;

/// How far the recovered values may be from the truth. The error of a least-squares
/// fit is set by the noise, not by the optimizer: with the example's budget (20 x 40)
/// a run ends within 0.1 N.s/m and 0.5 N/m of the minimum that a run 4.5 times longer
/// finds, and optimizer seeds 1-3 agree as closely. Over noise seeds 1-10 the minimum
/// was off by -19..+30 N.s/m in c_s1 (standard deviation 17) and -206..+176 N/m in k_s1
/// (standard deviation 113), without bias. The tolerances are four standard
/// deviations, so that any noise seed should pass, while a fit that misses by 4.7 % of
/// c_s1's range or 4.5 % of k_s1's fails.
const TOLERANCE: [f64; 2] = [70.0, 450.0];

fn mfde(args: &[&str], config: &Path, out: &Path) -> Output {
    std::process::Command::new(crate::MFDE)
        .env("MFDE_FMU", common::vehicle_fmu())
        .args(["optimize", "--quiet", "--config"])
        .arg(config)
        .arg("--out")
        .arg(out)
        .args(args)
        .output()
        .expect("mfde runs")
}

/// A directory with the example configuration and `measured.csv`, the FMU's d_1 at
/// [`TRUTH`] from 0 to 2 s at 1 kHz with noise seeded by `seed`.
fn calibration_dir(seed: u64) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("temp dir");
    let fmu = Fmu::open(&common::vehicle_fmu()).expect("open");
    let measured = synthetic_measurement(&fmu, &TRUTH, &["d_1"], (2.0, 1e-3), &[NOISE], seed)
        .expect("simulates");
    write_reference(&dir.path().join("measured.csv"), &measured).expect("writes");
    let example = common::workspace_root().join("examples/calibration/calibration.toml");
    let config = dir.path().join("calibration.toml");
    std::fs::copy(example, &config).expect("copy the example configuration");
    (dir, config)
}

#[test]
fn the_example_recovers_the_front_suspension_from_a_noisy_response() {
    let (dir, config) = calibration_dir(1);
    let out = dir.path().join("run");
    let output = mfde(&[], &config, &out);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let (header, rows) = common::read_csv_table(&out.join("front.csv"));
    assert_eq!(header, ["c_s1", "k_s1", "rmse_d_1", "rank", "crowding"]);
    assert_eq!(rows[0][3], "0", "the best design first");
    let best: Vec<f64> = rows[0][..3]
        .iter()
        .map(|c| c.parse().expect("a number"))
        .collect();
    for ((name, truth), (found, tolerance)) in TRUTH.iter().zip(best.iter().zip(TOLERANCE)) {
        assert!(
            (found - truth).abs() <= tolerance,
            "{name}: found {found}, truth {truth}, tolerance {tolerance}"
        );
    }
    // At the truth the residual is the noise: the model explains everything else.
    assert!(
        (best[2] / NOISE - 1.0).abs() < 0.1,
        "rmse {} for noise {NOISE}",
        best[2]
    );

    // Child processes get the same reference samples, so the same front.
    let isolated = dir.path().join("isolated");
    let output = mfde(&["--isolate", "--threads", "2"], &config, &isolated);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let read = |path: PathBuf| std::fs::read_to_string(path).expect("front.csv");
    assert_eq!(
        read(isolated.join("front.csv")),
        read(out.join("front.csv"))
    );
}

#[test]
fn a_bad_reference_file_stops_the_run_before_anything_is_written() {
    let (dir, config) = calibration_dir(1);
    let measured = dir.path().join("measured.csv");
    let text = std::fs::read_to_string(&measured).expect("measured.csv");
    // Cut at 1.5 s: the file no longer covers the 2 s run.
    let end = text.find("\n1.5,").expect("a sample at 1.5 s");
    std::fs::write(&measured, &text[..=end]).expect("write");
    let out = dir.path().join("run");
    let output = mfde(&[], &config, &out);
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("[[objective]] `rmse_d_1`"), "{stderr}");
    assert!(stderr.contains(&measured.display().to_string()), "{stderr}");
    assert!(stderr.contains("covers [0, 1.499] s"), "{stderr}");
    assert!(
        stderr.contains("give samples from 0 to at least 2 s"),
        "{stderr}"
    );
    assert!(!out.exists(), "nothing written for a bad reference");
}
