//! Shared by the integration tests that need the packaged vehicle FMU.

use std::path::PathBuf;

/// `$MFDE_VEHICLE_FMU`, else `<repo>/target/fmu/Vehicle5Dof.fmu`; panics (never skips)
/// when it is missing.
pub fn vehicle_fmu() -> PathBuf {
    let path = std::env::var_os("MFDE_VEHICLE_FMU").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/fmu/Vehicle5Dof.fmu"),
        PathBuf::from,
    );
    assert!(
        path.is_file(),
        "{} is missing: build it with `cargo xtask fmu` (or set MFDE_VEHICLE_FMU)",
        path.display()
    );
    path
}
