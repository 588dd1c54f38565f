//! Writing result files atomically: the content goes to a temporary file in the target's
//! directory, which is then renamed over the target. A reader (or a crash) never sees a
//! half-written `front.csv`. Every command that writes results uses this module.

use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::Path;

use anyhow::Context;

/// Writes `path` atomically with whatever `fill` writes into the (buffered) temp file.
pub fn write_atomically(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> anyhow::Result<()> {
    write_atomically_with(path, |out| {
        fill(out).with_context(|| format!("cannot write {}", path.display()))
    })
}

/// [`write_atomically`] for a `fill` that can fail for reasons of its own (a
/// simulation that streams its result, say): its error is returned as it is, and the
/// target is left untouched.
pub fn write_atomically_with<T>(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> anyhow::Result<T>,
) -> anyhow::Result<T> {
    let directory = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    };
    let temp = tempfile::NamedTempFile::new_in(directory).with_context(|| {
        format!(
            "cannot create a temporary file in {}; check that the directory exists and is writable",
            directory.display()
        )
    })?;
    let mut writer = BufWriter::new(temp);
    let value = fill(&mut writer)?;
    writer
        .flush()
        .with_context(|| format!("cannot write {}", path.display()))?;
    let temp = writer
        .into_inner()
        .map_err(|e| e.into_error())
        .with_context(|| format!("cannot write {}", path.display()))?;
    temp.persist(path)
        .with_context(|| format!("cannot move the finished file to {}", path.display()))?;
    Ok(value)
}

/// Writes a CSV file atomically: a header row, then one row per record.
pub fn write_csv_atomically(
    path: &Path,
    header: &[String],
    rows: impl IntoIterator<Item = Vec<String>>,
) -> anyhow::Result<()> {
    write_atomically(path, |out| {
        let mut csv = csv::Writer::from_writer(out);
        csv.write_record(header)?;
        for row in rows {
            csv.write_record(&row)?;
        }
        csv.flush()
    })
}

/// Writes a value as pretty-printed JSON, atomically.
pub fn write_json_atomically(path: &Path, value: &impl serde::Serialize) -> anyhow::Result<()> {
    write_atomically(path, |out| {
        serde_json::to_writer_pretty(&mut *out, value)?;
        writeln!(out)
    })
}

/// Writes a value as compact JSON (no indentation), atomically: for state that mfde
/// reads back, such as a run's `checkpoint.json`, where the pretty form's indentation
/// would be 40 % of the bytes written at every checkpoint.
pub fn write_compact_json_atomically(
    path: &Path,
    value: &impl serde::Serialize,
) -> anyhow::Result<()> {
    write_atomically(path, |out| {
        serde_json::to_writer(&mut *out, value)?;
        writeln!(out)
    })
}

/// Creates the output directory (and its parents) if needed.
pub fn ensure_directory(directory: &Path) -> anyhow::Result<()> {
    fs::create_dir_all(directory).with_context(|| {
        format!(
            "cannot create the output directory {}; choose another --out",
            directory.display()
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_the_target_and_leaves_no_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("front.csv");
        fs::write(&path, "old").unwrap();
        write_csv_atomically(
            &path,
            &["a".into(), "b".into()],
            [vec!["1".into(), "2".into()]],
        )
        .unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "a,b\n1,2\n");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_failing_writer_keeps_the_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.json");
        fs::write(&path, "old").unwrap();
        let result = write_atomically(&path, |_| Err(io::Error::other("disk full")));
        assert!(result.is_err());
        assert_eq!(fs::read_to_string(&path).unwrap(), "old");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
