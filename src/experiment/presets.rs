//! The paper's experiments as built-in configurations (`presets/*.toml`, embedded in
//! the binary), and where to find the vehicle FMU when a preset does not name one.

use std::path::{Path, PathBuf};

/// Name and TOML text of every built-in preset.
pub const PRESETS: [(&str, &str); 10] = [
    (
        "paper-acc-v1",
        include_str!("../../presets/paper-acc-v1.toml"),
    ),
    (
        "paper-acc-v2",
        include_str!("../../presets/paper-acc-v2.toml"),
    ),
    (
        "paper-acc-d1",
        include_str!("../../presets/paper-acc-d1.toml"),
    ),
    (
        "paper-acc-d2",
        include_str!("../../presets/paper-acc-d2.toml"),
    ),
    ("paper-5obj", include_str!("../../presets/paper-5obj.toml")),
    (
        "paper-5obj-robust",
        include_str!("../../presets/paper-5obj-robust.toml"),
    ),
    (
        "paper-5obj-robust-q95",
        include_str!("../../presets/paper-5obj-robust-q95.toml"),
    ),
    (
        "paper-5obj-robust-constrained",
        include_str!("../../presets/paper-5obj-robust-constrained.toml"),
    ),
    (
        "comfort-holding",
        include_str!("../../presets/comfort-holding.toml"),
    ),
    (
        "comfort-holding-robust",
        include_str!("../../presets/comfort-holding-robust.toml"),
    ),
];

/// The environment variable naming the FMU for presets.
pub const FMU_ENV: &str = "MFDE_FMU";

/// File name of the vehicle FMU built by `cargo xtask fmu`.
pub const FMU_FILE: &str = "Vehicle5Dof.fmu";

/// Why a preset or the FMU cannot be found.
#[derive(Debug, thiserror::Error)]
pub enum PresetError {
    /// No preset of that name.
    #[error("unknown preset `{name}`; the presets are: {}", preset_names().join(", "))]
    Unknown {
        /// The name asked for.
        name: String,
    },
    /// None of the default locations holds the FMU.
    #[error(
        "cannot find {FMU_FILE}; tried: {}; build it with `cargo xtask fmu`, or pass --fmu <path> or set {FMU_ENV}",
        tried.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
    )]
    FmuNotFound {
        /// Every path tried, in order.
        tried: Vec<PathBuf>,
    },
    /// `$MFDE_FMU` is set but names no file: a typo must not silently pick another FMU.
    #[error(
        "{FMU_ENV} is set to {}, which is not a file; correct it, or unset it to use the built FMU",
        path.display()
    )]
    FmuEnvMissing {
        /// The variable's value.
        path: PathBuf,
    },
}

/// The names of the presets.
pub fn preset_names() -> Vec<&'static str> {
    PRESETS.iter().map(|(name, _)| *name).collect()
}

/// The TOML text of a preset.
pub fn preset(name: &str) -> Result<&'static str, PresetError> {
    PRESETS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
        .ok_or_else(|| PresetError::Unknown {
            name: name.to_owned(),
        })
}

/// The FMU to use: `explicit` (from `--fmu` or a config file) if given, else
/// `$MFDE_FMU`, else `<dir of the running executable>/../fmu/Vehicle5Dof.fmu` (so
/// `target/release/mfde` finds `target/fmu/Vehicle5Dof.fmu`), else
/// `./target/fmu/Vehicle5Dof.fmu`. An explicit path is returned as given (opening it
/// reports a missing file); `$MFDE_FMU`, when set (and not empty), must name a file; the
/// defaults must exist.
pub fn locate_fmu(explicit: Option<&Path>) -> Result<PathBuf, PresetError> {
    if let Some(path) = explicit {
        return Ok(path.to_owned());
    }
    if let Some(path) = std::env::var_os(FMU_ENV).filter(|value| !value.is_empty()) {
        let path = PathBuf::from(path);
        return if path.is_file() {
            Ok(path)
        } else {
            Err(PresetError::FmuEnvMissing { path })
        };
    }
    let mut tried = Vec::new();
    if let Some(dir) = std::env::current_exe()
        .ok()
        .and_then(|exe| exe.parent().map(Path::to_owned))
    {
        tried.push(dir.join("..").join("fmu").join(FMU_FILE));
    }
    tried.push(Path::new("target").join("fmu").join(FMU_FILE));
    match tried.iter().find(|p| p.is_file()) {
        Some(found) => Ok(found.clone()),
        None => Err(PresetError::FmuNotFound { tried }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::config::ExperimentConfig;

    #[test]
    fn every_preset_parses_with_the_papers_budget() {
        for (name, text) in PRESETS {
            let config = ExperimentConfig::parse(text, name).expect("preset parses");
            assert_eq!(config.optimizer.population, 80, "{name}");
            assert_eq!(config.optimizer.generations, 240, "{name}");
            assert_eq!(config.design.len(), 7, "{name}");
            let (expected, first) = match name {
                "paper-5obj"
                | "paper-5obj-robust"
                | "paper-5obj-robust-q95"
                | "paper-5obj-robust-constrained" => (5, "peak_acc_seat"),
                "comfort-holding" | "comfort-holding-robust" => (3, "awk_seat"),
                _ => (2, "peak_acc_seat"),
            };
            assert_eq!(config.objective.len(), expected, "{name}");
            assert_eq!(config.objective[0].output, first, "{name}");
        }
    }

    #[test]
    fn an_unknown_preset_lists_the_known_ones() {
        let err = preset("paper-6obj").expect_err("unknown");
        assert!(err.to_string().contains("paper-5obj"), "{err}");
    }
}
