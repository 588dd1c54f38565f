//! The library is not the command line: its normal dependencies, read from
//! `cargo metadata`, include none of the binary's crates, and MPI is optional.

use std::process::Command;

/// Crates only the `mfde` binary (src/cli) may depend on.
const BINARY_ONLY: [&str; 8] = [
    "clap",
    "indicatif",
    "ctrlc",
    "ratatui",
    "crossterm",
    "mfde-tui",
    "vehicle5dof",
    "criterion",
];

#[test]
fn the_library_depends_on_none_of_the_binarys_crates() {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    let output = Command::new(cargo)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo metadata runs");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let metadata: serde_json::Value = serde_json::from_slice(&output.stdout).expect("JSON");
    let packages = metadata["packages"].as_array().expect("packages");
    let library = packages
        .iter()
        .find(|p| p["name"] == "mfde")
        .expect("the mfde package");
    let normal: Vec<&str> = library["dependencies"]
        .as_array()
        .expect("dependencies")
        .iter()
        .filter(|d| d["kind"].is_null())
        .map(|d| d["name"].as_str().expect("a name"))
        .collect();
    assert!(
        normal.contains(&"quick-xml"),
        "the list is read: {normal:?}"
    );
    for crate_name in BINARY_ONLY {
        assert!(
            !normal.contains(&crate_name),
            "the mfde library depends on `{crate_name}`; it belongs to the binary (src/cli): {normal:?}"
        );
    }
    let cli = packages
        .iter()
        .find(|p| p["name"] == "mfde-cli")
        .expect("the mfde-cli package");
    let cli_dependencies: Vec<&str> = cli["dependencies"]
        .as_array()
        .expect("dependencies")
        .iter()
        .map(|d| d["name"].as_str().expect("a name"))
        .collect();
    assert!(
        cli_dependencies.contains(&"clap"),
        "the check would notice clap: {cli_dependencies:?}"
    );
    // The default build needs no MPI installation: `mpi` is behind the feature of the
    // same name, which the command line forwards.
    let mpi = library["dependencies"]
        .as_array()
        .expect("dependencies")
        .iter()
        .find(|d| d["name"] == "mpi")
        .expect("the mpi dependency");
    assert_eq!(mpi["optional"], true, "mpi must stay optional: {mpi}");
    assert_eq!(library["features"]["mpi"][0], "dep:mpi");
    assert!(
        library["features"]["default"].is_null(),
        "no default features: {}",
        library["features"]
    );
    let forwarded = cli["features"]["mpi"]
        .as_array()
        .expect("mfde-cli's mpi feature");
    assert!(
        forwarded.iter().any(|f| f == "mfde/mpi"),
        "mfde-cli --features mpi enables the library's: {forwarded:?}"
    );
}
