//! Helpers shared by the workspace's test suites (a crate, so that no test includes
//! another crate's files by `#[path]`): locating the packaged vehicle FMU, building
//! the TestOscillator, CrashOscillator and BusyOscillator fixture FMUs, and the byte-mutation fuzzer.

pub mod busyfmu;
pub mod crashfmu;
pub mod mutation;
pub mod testfmu;

use std::path::PathBuf;

/// `$MFDE_VEHICLE_FMU`, else `<repo>/target/fmu/Vehicle5Dof.fmu`; panics (never skips)
/// when it is missing.
pub fn vehicle_fmu() -> PathBuf {
    let path = std::env::var_os("MFDE_VEHICLE_FMU").map_or_else(
        || workspace_root().join("target/fmu/Vehicle5Dof.fmu"),
        PathBuf::from,
    );
    assert!(
        path.is_file(),
        "{} is missing: build it with `cargo xtask fmu` (or set MFDE_VEHICLE_FMU)",
        path.display()
    );
    path
}

/// The workspace's root directory (this crate lives in `tests/support`).
pub fn workspace_root() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

/// A CSV file's header and rows, as text (panics, naming the file, if it cannot be read).
pub fn read_csv_table(path: &std::path::Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut reader = csv::Reader::from_path(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let header = reader
        .headers()
        .expect("a header")
        .iter()
        .map(String::from)
        .collect();
    let rows = reader
        .records()
        .map(|r| r.expect("a row").iter().map(String::from).collect())
        .collect();
    (header, rows)
}
