//! A third-party FMU: one built by PyPI's pythonfmu from `fixtures/pythonfmu/model.py`,
//! driven through `mfde simulate`. pythonfmu's binary expects the host process to
//! provide libpython, so the interpreter's shared library is preloaded (see
//! docs/IMPORTER.md). The test fails, never skips, when pythonfmu is missing.

use mfde_test_support::testfmu as builder;

use std::path::{Path, PathBuf};
use std::process::Command;

fn python(code: &str) -> String {
    let output = Command::new("python3")
        .args(["-c", code])
        .output()
        .expect("python3 must be installed for the pythonfmu test");
    assert!(
        output.status.success(),
        "python3 -c {code:?} failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8_lossy(&output.stdout).trim().to_owned()
}

fn libpython() -> PathBuf {
    let answer = python(
        "import sysconfig; print(sysconfig.get_config_var('LIBDIR'), sysconfig.get_config_var('LDLIBRARY'))",
    );
    let (dir, name) = answer.split_once(' ').expect("LIBDIR and LDLIBRARY");
    let path = Path::new(dir).join(name);
    assert!(
        path.is_file(),
        "libpython not found at {} (Python built without --enable-shared?)",
        path.display()
    );
    path
}

fn build_ramp(dir: &Path) -> PathBuf {
    let check = Command::new("python3")
        .args(["-c", "import pythonfmu"])
        .output()
        .unwrap();
    assert!(
        check.status.success(),
        "pythonfmu is missing: install it with `pip install pythonfmu==0.7.0` (this test must not be skipped)"
    );
    let script = mfde_test_support::workspace_root().join("tests/fixtures/pythonfmu/model.py");
    let status = Command::new("python3")
        .args(["-m", "pythonfmu", "build", "-f"])
        .arg(&script)
        .arg("-d")
        .arg(dir)
        .status()
        .unwrap();
    assert!(status.success(), "pythonfmu build failed");
    dir.join("Ramp.fmu")
}

#[test]
fn pythonfmu_fmu_simulates_with_libpython_preloaded() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_ramp(dir.path());
    let output = Command::new(env!("CARGO_BIN_EXE_mfde"))
        .env("LD_PRELOAD", libpython())
        .args([
            "simulate",
            fmu.to_str().unwrap(),
            "--stop-time",
            "1",
            "--output-interval",
            "0.1",
        ])
        .args(["--set", "slope=3"])
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", builder::stderr(&output));
    let (header, rows) = builder::read_csv(&builder::stdout(&output));
    assert_eq!(header, ["time", "y"]);
    assert_eq!(rows.len(), 11);
    for row in &rows[1..] {
        assert!(
            (row[1] - 3.0 * row[0]).abs() < 1e-12,
            "y({}) = {}",
            row[0],
            row[1]
        );
    }
}

#[test]
fn pythonfmu_fmu_without_libpython_fails_with_advice() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_ramp(dir.path());
    let output = Command::new(env!("CARGO_BIN_EXE_mfde"))
        .env_remove("LD_PRELOAD")
        .args(["simulate", fmu.to_str().unwrap()])
        .output()
        .unwrap();
    builder::assert_clean_failure(
        &output,
        &["cannot load", "undefined symbol", "docs/IMPORTER.md"],
    );
}
