//! Writing result files atomically: the content goes to a temporary file in the target's
//! directory, which is then renamed over the target. A reader (or a crash) never sees a
//! half-written `front.csv`. Every command that writes results uses this module.
//!
//! A command's output directory is also claimed for as long as the command writes it
//! ([`claim_output_directory`]): a second mfde process given the same directory (the
//! same `--out`, or the default of the same preset and seed) is refused with the first
//! one's pid instead of interleaving its files with the first one's.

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
    let cannot_create = || {
        format!(
            "cannot create a temporary file in {}; check that the directory exists and is writable",
            directory.display()
        )
    };
    let temp = tempfile::Builder::new()
        .prefix(TEMPORARY_PREFIX)
        .tempfile_in(directory)
        .with_context(cannot_create)?;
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

/// The lock file of an output directory in use, which holds the pid of its process.
pub const OUTPUT_LOCK: &str = ".mfde-out.lock";

/// How the names of the temporary files of atomic writes start (six random letters or
/// digits follow), so that those a killed process left are known as mfde's.
pub const TEMPORARY_PREFIX: &str = ".mfde-tmp";

/// An output directory claimed by this process: see [`claim_output_directory`]. The
/// claim ends when this value is dropped, or however the process ends.
#[derive(Debug)]
#[must_use = "the directory is claimed only while this value lives"]
pub struct OutputClaim {
    _lock: Option<fs::File>,
}

/// Creates `directory` if needed and claims it for this process: its [`OUTPUT_LOCK`]
/// file is locked (`flock`; the kernel releases it however the process ends) and holds
/// this process's pid. Fails, naming the directory and the other process, when another
/// process holds the claim. Temporary files that an atomic write of a killed process
/// left (named [`TEMPORARY_PREFIX`]...) are removed, since no other mfde writes here now.
/// On a file system without locks the directory is used unclaimed.
pub fn claim_output_directory(directory: &Path) -> anyhow::Result<OutputClaim> {
    ensure_directory(directory)?;
    let path = directory.join(OUTPUT_LOCK);
    let mut lock = fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .with_context(|| {
            format!(
                "cannot create {}; check that the output directory is writable, or choose another --out",
                path.display()
            )
        })?;
    match lock.try_lock() {
        Ok(()) => {}
        Err(fs::TryLockError::WouldBlock) => {
            let holder = fs::read_to_string(&path).unwrap_or_default();
            let holder = holder.trim();
            let holder = if holder.is_empty() {
                "another mfde process".to_owned()
            } else {
                format!("another mfde process ({holder})")
            };
            anyhow::bail!(
                "the output directory {} is in use by {holder}; wait for it to end, or choose another --out",
                directory.display()
            );
        }
        Err(fs::TryLockError::Error(_)) => return Ok(OutputClaim { _lock: None }),
    }
    lock.set_len(0)
        .and_then(|()| writeln!(lock, "pid {}", std::process::id()))
        .with_context(|| format!("cannot write {}", path.display()))?;
    remove_abandoned_temporaries(directory);
    Ok(OutputClaim { _lock: Some(lock) })
}

/// Removes the temporary files of atomic writes that never finished (a process killed
/// mid-write) from `directory`. Best effort: what cannot be removed stays.
fn remove_abandoned_temporaries(directory: &Path) {
    let Ok(entries) = fs::read_dir(directory) else {
        return;
    };
    for entry in entries.flatten() {
        let temporary = entry
            .file_name()
            .to_string_lossy()
            .starts_with(TEMPORARY_PREFIX);
        if temporary && entry.file_type().is_ok_and(|kind| kind.is_file()) {
            let _ = fs::remove_file(entry.path());
        }
    }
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

    #[test]
    fn an_output_directory_is_claimed_by_one_process_at_a_time() {
        let parent = tempfile::tempdir().unwrap();
        let dir = parent.path().join("run");
        let claim = claim_output_directory(&dir).expect("the first claim");
        assert_eq!(
            fs::read_to_string(dir.join(OUTPUT_LOCK)).unwrap(),
            format!("pid {}\n", std::process::id())
        );
        // flock locks belong to open files, so a second claim conflicts even in the
        // same process.
        let refused = claim_output_directory(&dir).unwrap_err().to_string();
        assert!(
            refused.contains(&dir.display().to_string())
                && refused.contains(&format!("pid {}", std::process::id()))
                && refused.contains("choose another --out"),
            "{refused}"
        );
        drop(claim);
        let _again = claim_output_directory(&dir).expect("free once dropped");
    }

    #[test]
    fn a_claim_removes_only_the_temporary_files_of_unfinished_atomic_writes() {
        let dir = tempfile::tempdir().unwrap();
        // Another program's temporary file (`tempfile`'s default name) is not ours.
        for name in [".mfde-tmpAb12Cd", "front.csv", ".tmpAb12Cd", "mfde-tmp"] {
            fs::write(dir.path().join(name), "x").unwrap();
        }
        fs::create_dir(dir.path().join(".mfde-tmpDirect")).unwrap();
        let _claim = claim_output_directory(dir.path()).unwrap();
        let mut left: Vec<String> = fs::read_dir(dir.path())
            .unwrap()
            .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(
            left,
            [
                OUTPUT_LOCK,
                ".mfde-tmpDirect",
                ".tmpAb12Cd",
                "front.csv",
                "mfde-tmp"
            ]
        );
    }
}
