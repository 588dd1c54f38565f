//! `cargo xtask valgrind`: memory safety of the packaged FMU under valgrind memcheck.
//!
//! The `.so` is extracted from `target/fmu/Vehicle5Dof.fmu` (the binary users get, not
//! the build tree's copy) and driven by `fmu/examples/valgrind_driver.rs`. Any memory
//! error or definitely lost byte fails the task (`--error-exitcode=1
//! --errors-for-leak-kinds=definite`); memcheck's summary is printed either way.

use crate::{MODEL_IDENTIFIER, package_fmu, target_dir, workspace_root};
use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use std::process::Command;

const MEMCHECK_ARGUMENTS: [&str; 4] = [
    "--error-exitcode=1",
    "--leak-check=full",
    "--errors-for-leak-kinds=definite",
    "--track-origins=yes",
];

/// Fails, saying what is missing and how to install it, unless `valgrind --version` runs.
/// The memcheck run is part of the suite: like a missing FMU or fmpy, a missing valgrind
/// is a failure, never a skip.
fn require_valgrind() -> Result<()> {
    let installed = Command::new("valgrind")
        .arg("--version")
        .output()
        .is_ok_and(|output| output.status.success());
    if !installed {
        bail!(
            "valgrind is not installed (no working `valgrind` on PATH), and the memcheck run of the packaged FMU needs it: install it with `apt-get install valgrind`"
        );
    }
    Ok(())
}

/// `cargo xtask valgrind`, also the last part of `cargo xtask test`.
pub fn run_valgrind() -> Result<()> {
    require_valgrind()?;
    let fmu = package_fmu()?;
    let work = target_dir().join("fmu").join("valgrind");
    std::fs::create_dir_all(&work)?;
    let library = extract_binary(&fmu, &work)?;
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    crate::run(
        &cargo,
        &[
            "build",
            "-p",
            "vehicle5dof",
            "--release",
            "--example",
            "valgrind_driver",
        ],
    )?;
    let driver = target_dir()
        .join("release")
        .join("examples")
        .join("valgrind_driver");
    let log = work.join("memcheck.log");
    let log_argument = format!("--log-file={}", log.display());
    println!(
        "+ MFDE_VEHICLE_FMU_SO={} valgrind {} {log_argument} {}",
        library.display(),
        MEMCHECK_ARGUMENTS.join(" "),
        driver.display()
    );
    let status = Command::new("valgrind")
        .args(MEMCHECK_ARGUMENTS)
        .arg(&log_argument)
        .arg(&driver)
        .env("MFDE_VEHICLE_FMU_SO", &library)
        .current_dir(workspace_root())
        .status()
        .context("cannot start valgrind; is it installed and on PATH?")?;
    let report = std::fs::read_to_string(&log)
        .with_context(|| format!("valgrind wrote no log to {}", log.display()))?;
    println!("memcheck summary ({}):", log.display());
    for line in summary_lines(&report) {
        println!("  {line}");
    }
    if !status.success() {
        bail!(
            "the valgrind run failed ({status}): memory errors, definitely lost bytes or a failed driver check; see {}",
            log.display()
        );
    }
    Ok(())
}

/// Writes `binaries/linux64/<id>.so` of the FMU archive into `directory`.
fn extract_binary(fmu: &Path, directory: &Path) -> Result<PathBuf> {
    let file =
        std::fs::File::open(fmu).with_context(|| format!("cannot open {}", fmu.display()))?;
    let mut archive = zip::ZipArchive::new(file)
        .with_context(|| format!("{} is not a zip archive", fmu.display()))?;
    let entry_name = format!("binaries/linux64/{MODEL_IDENTIFIER}.so");
    let mut entry = archive
        .by_name(&entry_name)
        .with_context(|| format!("{} has no {entry_name}", fmu.display()))?;
    let path = directory.join(format!("{MODEL_IDENTIFIER}.so"));
    let mut output = std::fs::File::create(&path)
        .with_context(|| format!("cannot create {}", path.display()))?;
    std::io::copy(&mut entry, &mut output)?;
    Ok(path)
}

/// The heap, leak and error summaries of a memcheck log, without the `==pid==` prefix.
fn summary_lines(report: &str) -> Vec<&str> {
    const KEYS: [&str; 8] = [
        "in use at exit",
        "total heap usage",
        "definitely lost",
        "indirectly lost",
        "possibly lost",
        "still reachable",
        "suppressed:",
        "ERROR SUMMARY",
    ];
    report
        .lines()
        .map(|line| line.split_once("== ").map_or(line, |(_, rest)| rest))
        .filter(|line| KEYS.iter().any(|key| line.contains(key)))
        .collect()
}
