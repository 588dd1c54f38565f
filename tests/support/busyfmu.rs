//! Builds the BusyOscillator FMU (`busy.c`: the test oscillator whose `cost_ms`
//! parameter burns that much CPU per step) for the scaling measurements of
//! `--distributed mpi` (docs/CLUSTER.md).
#![allow(dead_code)]

use crate::testfmu;

use std::path::{Path, PathBuf};

/// Builds `<dir>/busy.fmu`: the oscillator's model description with `fail_at_time`
/// renamed `cost_ms`.
pub fn busy_fmu(dir: &Path) -> PathBuf {
    let xml = testfmu::XML
        .replace(r#"name="fail_at_time""#, r#"name="cost_ms""#)
        .replace(
            "When >= 0, the step passing this time fails",
            "CPU time each step burns, ms",
        );
    let source = crate::workspace_root().join("tests/fixtures/busyfmu/busy.c");
    testfmu::package_variant(dir, "busy", &source, &[], &xml)
}
