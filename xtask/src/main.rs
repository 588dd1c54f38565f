//! Project automation.
//!
//! - `cargo xtask fmu` builds the `vehicle5dof` cdylib in release mode and packages
//!   `target/fmu/Vehicle5Dof.fmu`: `modelDescription.xml` with its GUID filled in,
//!   `binaries/linux64/Vehicle5Dof.so` (debug information stripped) and
//!   `documentation/index.html`.
//! - `cargo xtask tui [ARGS]` packages the FMU, then opens the terminal optimizer
//!   (`mfde tui`, release build) on the paper's five-objective problem; ARGS go to
//!   `mfde tui` unchanged (e.g. `--seed 2`, `--preset paper-acc-v1`).
//! - `cargo xtask test` packages the FMU, makes sure the Python test dependencies are
//!   installed, then runs `cargo test --workspace`, the `mpi` feature's tests (`mpirun
//!   -np 3`, needing Open MPI and libclang), the fmpy and pymoo tests in `tests/python`,
//!   then `cargo xtask valgrind`; a missing valgrind or mpirun fails the task (as a
//!   missing FMU, fmpy or pymoo fails the tests), it is never skipped.
//! - `cargo xtask valgrind` runs `fmu/examples/valgrind_driver.rs` under memcheck against
//!   the `.so` extracted from the packaged FMU ([`valgrind`]).
//!
//! Every external command is printed before it runs.

mod documentation;
mod valgrind;

use anyhow::{Context, Result, bail};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use vehicle5dof::model_description::packaged_model_description;
use zip::write::SimpleFileOptions;

const MODEL_IDENTIFIER: &str = "Vehicle5Dof";

fn main() -> Result<()> {
    let task = std::env::args().nth(1);
    match task.as_deref() {
        Some("fmu") => package_fmu().map(|path| println!("packaged {}", path.display())),
        Some("test") => test(),
        Some("tui") => tui(&std::env::args().skip(2).collect::<Vec<_>>()),
        Some("valgrind") => valgrind::run_valgrind(),
        _ => bail!(
            "usage: cargo xtask <fmu|tui|test|valgrind>\n  fmu       build and package target/fmu/{MODEL_IDENTIFIER}.fmu\n  tui       package the FMU, then open the terminal optimizer (arguments go to `mfde tui`)\n  test      package the FMU, then run the Rust (with and without MPI) and the fmpy tests (and valgrind)\n  valgrind  run the FMU's lifecycle and misuse matrix under valgrind memcheck"
        ),
    }
}

pub(crate) fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace root")
        .to_path_buf()
}

pub(crate) fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("target"))
}

/// Prints and runs a command in the workspace root; fails if it does not succeed.
pub(crate) fn run(program: &str, arguments: &[&str]) -> Result<()> {
    println!("+ {program} {}", arguments.join(" "));
    let status = Command::new(program)
        .args(arguments)
        .current_dir(workspace_root())
        .status()
        .with_context(|| format!("cannot start {program}; is it installed and on PATH?"))?;
    if !status.success() {
        bail!("`{program} {}` failed ({status})", arguments.join(" "));
    }
    Ok(())
}

pub(crate) fn package_fmu() -> Result<PathBuf> {
    if !(cfg!(target_os = "linux") && cfg!(target_arch = "x86_64")) {
        bail!("only the linux64 platform is packaged; run this on x86_64 Linux");
    }
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    run(
        &cargo,
        &["build", "-p", "vehicle5dof", "--release", "--lib"],
    )?;
    let library = target_dir().join("release").join("libvehicle5dof.so");
    let fmu_path = target_dir()
        .join("fmu")
        .join(format!("{MODEL_IDENTIFIER}.fmu"));
    std::fs::create_dir_all(fmu_path.parent().expect("the path has a parent"))?;
    let library = without_debug_info(&library, &fmu_path.with_extension("so"));
    let binary = std::fs::read(&library)
        .with_context(|| format!("cannot read the built library {}", library.display()))?;
    let file = std::fs::File::create(&fmu_path)
        .with_context(|| format!("cannot create {}", fmu_path.display()))?;
    let mut archive = zip::ZipWriter::new(file);
    // The binary is stored, not deflated (FMI allows both): every importer, fmpy and
    // mfde alike, unpacks it again for each run, and inflating 0.7 MB costs about 2 ms,
    // as much as a 5 s simulation. The FMU grows from 0.3 to 0.7 MB.
    let (deflated, stored) = (
        zip::CompressionMethod::Deflated,
        zip::CompressionMethod::Stored,
    );
    let entries: [(String, Vec<u8>, u32, zip::CompressionMethod); 3] = [
        (
            "modelDescription.xml".to_owned(),
            packaged_model_description().into_bytes(),
            0o644,
            deflated,
        ),
        (
            format!("binaries/linux64/{MODEL_IDENTIFIER}.so"),
            binary,
            0o755,
            stored,
        ),
        (
            "documentation/index.html".to_owned(),
            documentation::index_html().into_bytes(),
            0o644,
            deflated,
        ),
    ];
    for (name, bytes, mode, method) in entries {
        let options = SimpleFileOptions::default()
            .compression_method(method)
            .unix_permissions(mode);
        archive.start_file(name.as_str(), options)?;
        archive.write_all(&bytes)?;
    }
    archive.finish()?;
    Ok(fmu_path)
}

/// The `mpi` feature's tests: its unit tests and `mpirun -np 3` end to end (they fail,
/// not skip, without Open MPI).
fn test_mpi(cargo: &str) -> Result<()> {
    let unit = run(
        cargo,
        &[
            "test",
            "-p",
            "mfde",
            "--features",
            "mpi",
            "--lib",
            "distributed",
        ],
    );
    let cli = run(
        cargo,
        &[
            "test",
            "-p",
            "mfde-cli",
            "--features",
            "mpi",
            "--test",
            "cli",
            "distributed_mpi",
        ],
    );
    unit.and(cli)
}

fn tui(arguments: &[String]) -> Result<()> {
    package_fmu()?;
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    let mut command = vec!["run", "--quiet", "--release", "--bin", "mfde", "--", "tui"];
    command.extend(arguments.iter().map(String::as_str));
    run(&cargo, &command)
}

/// A copy of `library` at `stripped` without its debug information, or `library`
/// itself (with a note) when `strip` is not installed. The release profile keeps line
/// tables for profiling (5.5 MB of the library, 0.7 MB without), and every importer
/// (fmpy, mfde) inflates the whole binary each time it unpacks the FMU. The symbol
/// table stays.
fn without_debug_info(library: &Path, stripped: &Path) -> PathBuf {
    let (input, output) = (
        library.display().to_string(),
        stripped.display().to_string(),
    );
    match run("strip", &["--strip-debug", "-o", &output, &input]) {
        Ok(()) => stripped.to_path_buf(),
        Err(e) => {
            println!("note: packaging the library with its debug information ({e})");
            library.to_path_buf()
        }
    }
}

fn test() -> Result<()> {
    let fmu = package_fmu()?;
    println!("packaged {}", fmu.display());
    if run(
        "python3",
        &["-c", "import fmpy, pymoo, pytest, pythonfmu, scipy"],
    )
    .is_err()
    {
        run(
            "python3",
            &["-m", "pip", "install", "-r", "tests/requirements.txt"],
        )?;
    }
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    let rust = run(&cargo, &["test", "--workspace", "--no-fail-fast"]);
    let mpi = test_mpi(&cargo);
    let python = run("python3", &["-m", "pytest", "-q", "tests/python"]);
    let memory = valgrind::run_valgrind();
    match (rust, mpi, python, memory) {
        (Ok(()), Ok(()), Ok(()), Ok(())) => Ok(()),
        (rust, mpi, python, memory) => {
            let failures: Vec<String> = [rust.err(), mpi.err(), python.err(), memory.err()]
                .into_iter()
                .flatten()
                .map(|e| e.to_string())
                .collect();
            bail!("tests failed:\n  {}", failures.join("\n  "))
        }
    }
}
