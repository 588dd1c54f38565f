//! Builds the CrashOscillator FMUs (`crash.c`: the test oscillator whose `fail_at_time`
//! aborts or hangs instead of failing the step) for the isolation tests.
#![allow(dead_code)]

use crate::testfmu;

use std::io::Write;
use std::path::{Path, PathBuf};

pub use testfmu::oscillator;

/// What the step passing `fail_at_time` does.
#[derive(Clone, Copy, Debug)]
pub enum Crash {
    Abort,
    Hang,
}

/// Builds `<dir>/crash-<mode>.fmu` with the oscillator's model description.
pub fn crash_fmu(dir: &Path, crash: Crash) -> PathBuf {
    let (name, flag) = match crash {
        Crash::Abort => ("crash-abort", "-DCRASH_ABORT"),
        Crash::Hang => ("crash-hang", "-DCRASH_HANG"),
    };
    let source = crate::workspace_root().join("tests/fixtures/crashfmu/crash.c");
    let library = dir.join(format!("{name}.so"));
    let status = std::process::Command::new("cc")
        .args(["-shared", "-fPIC", "-O2", "-Wall", "-Werror", flag, "-o"])
        .arg(&library)
        .arg(&source)
        .arg("-lm")
        .status()
        .expect("the system C compiler `cc` must be installed to build the test FMU");
    assert!(status.success(), "compiling {} failed", source.display());
    let path = dir.join(format!("{name}.fmu"));
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).expect("create the .fmu"));
    let options = zip::write::SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", options).unwrap();
    zip.write_all(testfmu::XML.as_bytes()).unwrap();
    zip.start_file("binaries/linux64/TestOscillator.so", options)
        .unwrap();
    zip.write_all(&std::fs::read(&library).unwrap()).unwrap();
    zip.finish().unwrap();
    path
}
