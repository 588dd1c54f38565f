//! Builds the TestOscillator FMU (and broken variants of it) for the importer tests:
//! compiles `oscillator.c` with the system C compiler and zips it with a model
//! description into an `.fmu` inside a temporary directory.
//!

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub const XML: &str = include_str!("../fixtures/testfmu/modelDescription.xml");
pub const GUID: &str = "{8c4e810f-3df3-4a00-8276-176fa3c9f000}";

/// How to assemble one FMU.
pub struct Recipe<'a> {
    /// The model description text (`None`: no modelDescription.xml in the archive).
    pub xml: Option<String>,
    /// Extra compiler flags, e.g. `-DOMIT_CANCEL_STEP`.
    pub cflags: &'a [&'a str],
    /// The platform directory under `binaries/`.
    pub platform: &'a str,
    /// Extra `(name, bytes)` entries, written verbatim (e.g. `../evil`).
    pub extra_entries: Vec<(String, Vec<u8>)>,
}

impl Default for Recipe<'_> {
    fn default() -> Self {
        Self {
            xml: Some(XML.to_owned()),
            cflags: &[],
            platform: "linux64",
            extra_entries: Vec::new(),
        }
    }
}

fn fixture_dir() -> PathBuf {
    super::workspace_root().join("tests/fixtures/testfmu")
}

/// Compiles the oscillator into `out` with `cflags`.
pub fn compile(out: &Path, cflags: &[&str]) {
    let source = fixture_dir().join("oscillator.c");
    let status = Command::new("cc")
        .args(["-shared", "-fPIC", "-O2", "-Wall", "-Werror", "-o"])
        .arg(out)
        .arg(&source)
        .args(cflags)
        .arg("-lm")
        .status()
        .expect("the system C compiler `cc` must be installed to build the test FMU");
    assert!(status.success(), "compiling {} failed", source.display());
}

/// Builds `<dir>/<name>.fmu` from `recipe` and returns its path.
pub fn build_fmu(dir: &Path, name: &str, recipe: Recipe<'_>) -> PathBuf {
    let library = dir.join(format!("{name}.so"));
    compile(&library, recipe.cflags);
    let path = dir.join(format!("{name}.fmu"));
    let file = std::fs::File::create(&path).expect("create the .fmu file");
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default();
    if let Some(xml) = &recipe.xml {
        zip.start_file("modelDescription.xml", options).unwrap();
        zip.write_all(xml.as_bytes()).unwrap();
    }
    let binary = format!("binaries/{}/TestOscillator.so", recipe.platform);
    zip.start_file(binary, options).unwrap();
    zip.write_all(&std::fs::read(&library).unwrap()).unwrap();
    for (entry, bytes) in &recipe.extra_entries {
        zip.start_file(entry.as_str(), options).unwrap();
        zip.write_all(bytes).unwrap();
    }
    zip.finish().unwrap();
    path
}

/// Compiles `source` (a variant of the oscillator) with `cflags` and zips it with `xml`
/// into `<dir>/<name>.fmu`, as the TestOscillator binary.
pub fn package_variant(
    dir: &Path,
    name: &str,
    source: &Path,
    cflags: &[&str],
    xml: &str,
) -> PathBuf {
    let library = dir.join(format!("{name}.so"));
    let status = Command::new("cc")
        .args(["-shared", "-fPIC", "-O2", "-Wall", "-Werror"])
        .args(cflags)
        .arg("-o")
        .arg(&library)
        .arg(source)
        .arg("-lm")
        .status()
        .expect("the system C compiler `cc` must be installed to build the test FMU");
    assert!(status.success(), "compiling {} failed", source.display());
    let path = dir.join(format!("{name}.fmu"));
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).expect("create the .fmu"));
    let options = zip::write::SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", options).unwrap();
    zip.write_all(xml.as_bytes()).unwrap();
    zip.start_file("binaries/linux64/TestOscillator.so", options)
        .unwrap();
    zip.write_all(&std::fs::read(&library).unwrap()).unwrap();
    zip.finish().unwrap();
    path
}

/// The working oscillator FMU.
pub fn oscillator(dir: &Path) -> PathBuf {
    build_fmu(dir, "TestOscillator", Recipe::default())
}

pub fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

pub fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

/// Asserts a clean failure: non-zero exit, every `expected` fragment in stderr, no panic.
pub fn assert_clean_failure(output: &Output, expected: &[&str]) {
    let message = stderr(output);
    assert!(
        !output.status.success(),
        "mfde should have failed; stderr: {message}"
    );
    assert!(!message.contains("panicked"), "mfde panicked: {message}");
    assert!(
        !message.contains("RUST_BACKTRACE"),
        "backtrace hint in: {message}"
    );
    for fragment in expected {
        assert!(
            message.contains(fragment),
            "expected {fragment:?} in stderr: {message}"
        );
    }
}

/// Parses a CSV written by `mfde simulate`: header names and numeric rows.
pub fn read_csv(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines
        .next()
        .expect("a header line")
        .split(',')
        .map(|name| name.trim_matches('"').to_owned())
        .collect();
    let rows = lines
        .map(|line| {
            line.split(',')
                .map(|cell| match cell {
                    "True" => 1.0,
                    "False" => 0.0,
                    number => number.parse().expect("a number"),
                })
                .collect()
        })
        .collect();
    (header, rows)
}

/// An experiment on an oscillator FMU, written to `path`: a simulation to `stop_time`
/// in steps of `step`, design variables `(name, lower, upper)`, objectives
/// `(output, aggregate)` and the optimizer's population and generations.
pub struct Experiment<'a> {
    pub fmu: &'a Path,
    pub stop_time: f64,
    pub step: f64,
    pub design: &'a [(&'a str, f64, f64)],
    pub objectives: &'a [(&'a str, &'a str)],
    pub population: usize,
    pub generations: usize,
}

impl Experiment<'_> {
    /// Writes the TOML configuration to `path` and returns it.
    pub fn write(&self, path: &Path) -> PathBuf {
        let mut text = format!(
            "[fmu]\npath = {:?}\n\n[simulation]\nstop_time = {:?}\nstep = {:?}\n\n",
            self.fmu, self.stop_time, self.step
        );
        for (name, lower, upper) in self.design {
            text +=
                &format!("[[design]]\nname = {name:?}\nlower = {lower:?}\nupper = {upper:?}\n\n");
        }
        for (output, aggregate) in self.objectives {
            text += &format!("[[objective]]\noutput = {output:?}\naggregate = {aggregate:?}\n\n");
        }
        text += &format!(
            "[optimizer]\npopulation = {}\ngenerations = {}\n",
            self.population, self.generations
        );
        std::fs::write(path, text).expect("write the experiment");
        path.to_path_buf()
    }
}
