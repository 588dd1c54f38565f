//! Opening an `.fmu`: unzip it into a private temporary directory that is removed when
//! the [`FmuArchive`] is dropped, or use an already-extracted directory as is.
//!
//! An FMU is untrusted input, so extraction refuses entries that would land outside the
//! directory (`../`, absolute paths, symlinks) and stops at a total unpacked size and an
//! entry count, so that a zip bomb is an error and not a full disk.
//!
//! A process that is killed (SIGKILL, `MPI_Abort`, an FMU that crashes it) cannot remove
//! its directory. So each directory holds a lock file, `.mfde-lock`, that its process
//! keeps locked while the directory is in use: the kernel releases the lock however the
//! process ends. Before unpacking, mfde removes the directories of the same host in the
//! same temporary directory whose lock is free. The host is in each directory's name
//! (`mfde-fmu-<host>-XXXXXX`), because a temporary directory shared by several machines
//! may have locks that each machine sees only for itself (Lustre's `localflock`). A
//! directory without the lock file (being unpacked, or from an mfde before the lock), or
//! of another host, is never removed; without a host name, nothing is.

use std::fs::File;
use std::io::{BufWriter, Read, Write};
use std::path::{Path, PathBuf};

/// Default ceiling on the total unpacked size: 1 GiB.
pub const DEFAULT_MAX_UNPACKED_BYTES: u64 = 1 << 30;
/// Default ceiling on the number of entries.
pub const DEFAULT_MAX_ENTRIES: usize = 10_000;
/// Buffer of the copy from an archive entry to its file.
const EXTRACT_BUFFER: usize = 1 << 18;
/// How the name of each directory an FMU is unpacked in starts; the host follows.
const UNPACKED_PREFIX: &str = "mfde-fmu-";
/// The lock file in each such directory, locked while the directory is in use.
const LOCK_FILE: &str = ".mfde-lock";

#[derive(Debug, thiserror::Error)]
pub enum ArchiveError {
    #[error("cannot open {path}: {cause}; check the path")]
    Open {
        path: PathBuf,
        cause: std::io::Error,
    },
    #[error(
        "{path} is not a valid FMU (zip) archive: {reason}; an FMU is a zip file with modelDescription.xml at its root"
    )]
    NotZip { path: PathBuf, reason: String },
    #[error(
        "FMU entry '{0}' would be extracted outside the target directory; refusing this FMU (it may be malicious)"
    )]
    UnsafeEntry(String),
    #[error(
        "FMU entry '{0}' is a symbolic link; refusing this FMU (links could point outside the extraction directory)"
    )]
    Symlink(String),
    #[error(
        "the FMU unpacks to more than {limit} bytes; refusing it as a possible zip bomb (if it is genuine, unzip it yourself and give mfde the directory instead of the .fmu)"
    )]
    TooLarge { limit: u64 },
    #[error(
        "the FMU has more than {limit} entries; refusing it as a possible zip bomb (if it is genuine, unzip it yourself and give mfde the directory instead of the .fmu)"
    )]
    TooManyEntries { limit: usize },
    #[error(
        "cannot extract the FMU into {dir}: {cause}; check free space and permissions of the temporary directory"
    )]
    Extract { dir: PathBuf, cause: std::io::Error },
    #[error("{0} has no modelDescription.xml at its root; this is not an FMU")]
    NoModelDescription(PathBuf),
}

/// Limits applied while unzipping.
#[derive(Clone, Copy, Debug)]
pub struct ExtractLimits {
    pub max_unpacked_bytes: u64,
    pub max_entries: usize,
}

impl Default for ExtractLimits {
    fn default() -> Self {
        Self {
            max_unpacked_bytes: DEFAULT_MAX_UNPACKED_BYTES,
            max_entries: DEFAULT_MAX_ENTRIES,
        }
    }
}

/// The unpacked content of an FMU. The temporary directory (if any) lives as long as
/// this value: keep it alive while the FMU's library is loaded.
#[derive(Debug)]
pub struct FmuArchive {
    root: PathBuf,
    _unpacked: Option<Unpacked>,
}

/// A directory an FMU was unpacked in, removed on drop.
#[derive(Debug)]
struct Unpacked {
    /// The locked `.mfde-lock` (`None` where the file system has no locks); declared
    /// first, so it is closed before the directory is removed.
    _lock: Option<File>,
    _dir: tempfile::TempDir,
}

impl FmuArchive {
    /// Opens an `.fmu` file (unzipped with default limits) or an extracted directory.
    pub fn open(path: &Path) -> Result<Self, ArchiveError> {
        Self::open_with_limits(path, ExtractLimits::default())
    }

    pub fn open_with_limits(path: &Path, limits: ExtractLimits) -> Result<Self, ArchiveError> {
        let archive = if path.is_dir() {
            FmuArchive {
                root: path.to_path_buf(),
                _unpacked: None,
            }
        } else {
            extract(path, limits)?
        };
        if !archive.model_description_path().is_file() {
            return Err(ArchiveError::NoModelDescription(path.to_path_buf()));
        }
        Ok(archive)
    }

    /// The directory holding `modelDescription.xml`, `binaries/`, `resources/`.
    pub fn root(&self) -> &Path {
        &self.root
    }

    pub fn model_description_path(&self) -> PathBuf {
        self.root.join("modelDescription.xml")
    }

    /// The `resources` directory (it may not exist; FMUs get its URI anyway).
    pub fn resources_dir(&self) -> PathBuf {
        self.root.join("resources")
    }
}

/// Reads only `modelDescription.xml` of an `.fmu` file or extracted directory, without
/// unpacking the binaries (for inspection).
pub fn read_model_description_xml(
    path: &Path,
    limits: ExtractLimits,
) -> Result<String, ArchiveError> {
    let missing = || ArchiveError::NoModelDescription(path.to_path_buf());
    let open_error = |cause| ArchiveError::Open {
        path: path.to_path_buf(),
        cause,
    };
    if path.is_dir() {
        let xml = path.join("modelDescription.xml");
        if !xml.is_file() {
            return Err(missing());
        }
        return std::fs::read_to_string(xml).map_err(open_error);
    }
    let file = File::open(path).map_err(open_error)?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| ArchiveError::NotZip {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    let entry = zip.by_name("modelDescription.xml").map_err(|_| missing())?;
    let mut text = String::new();
    let read = entry
        .take(limits.max_unpacked_bytes + 1)
        .read_to_string(&mut text)
        .map_err(open_error)?;
    if read as u64 > limits.max_unpacked_bytes {
        return Err(ArchiveError::TooLarge {
            limit: limits.max_unpacked_bytes,
        });
    }
    Ok(text)
}

fn extract(path: &Path, limits: ExtractLimits) -> Result<FmuArchive, ArchiveError> {
    let file = File::open(path).map_err(|cause| ArchiveError::Open {
        path: path.to_path_buf(),
        cause,
    })?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| ArchiveError::NotZip {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    if zip.len() > limits.max_entries {
        return Err(ArchiveError::TooManyEntries {
            limit: limits.max_entries,
        });
    }
    let parent = std::env::temp_dir();
    let host = host_prefix();
    if let Some(host) = &host {
        remove_abandoned(&parent, host);
    }
    let prefix = host.unwrap_or_else(|| UNPACKED_PREFIX.to_owned());
    let temp = tempfile::Builder::new()
        .prefix(&prefix)
        .tempdir_in(&parent)
        .map_err(|cause| ArchiveError::Extract { dir: parent, cause })?;
    let mut budget = limits.max_unpacked_bytes;
    for index in 0..zip.len() {
        let mut entry = zip.by_index(index).map_err(|e| ArchiveError::NotZip {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        extract_entry(&mut entry, temp.path(), &mut budget, limits)?;
    }
    // Locked only once unpacked: a directory without its lock file is never removed by
    // another process, and no entry of the FMU can replace the lock.
    let lock = lock_in_use(temp.path()).map_err(|cause| ArchiveError::Extract {
        dir: temp.path().to_path_buf(),
        cause,
    })?;
    Ok(FmuArchive {
        root: temp.path().to_path_buf(),
        _unpacked: Some(Unpacked {
            _lock: lock,
            _dir: temp,
        }),
    })
}

/// Creates `dir`'s lock file already locked: it is locked under another name, then
/// renamed, so no other process sees it unlocked. `None` where the file system does not
/// support locks: the directory is then never taken for abandoned.
fn lock_in_use(dir: &Path) -> std::io::Result<Option<File>> {
    let pending = dir.join(".mfde-lock.new");
    let file = File::create(&pending)?;
    if file.try_lock().is_err() {
        drop(file);
        std::fs::remove_file(&pending)?;
        return Ok(None);
    }
    std::fs::rename(&pending, dir.join(LOCK_FILE))?;
    Ok(Some(file))
}

/// `mfde-fmu-<host>-`, with the host name's characters other than ASCII letters,
/// digits and dots as `_` (so that the `-` after it ends it): `None` where the host
/// has no name mfde can read.
fn host_prefix() -> Option<String> {
    let name = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())?;
    let name: String = name
        .trim()
        .chars()
        .take(64)
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect();
    (!name.is_empty()).then(|| format!("{UNPACKED_PREFIX}{name}-"))
}

/// Removes the directories in `parent` named `prefix` and more (this host's) that an
/// mfde process unpacked an FMU in and no longer uses: those whose lock file exists and
/// is not locked (its process ended without removing it). Best effort: whatever cannot
/// be read, locked or removed (another user's directory, a file system without locks)
/// is left as it is.
fn remove_abandoned(parent: &Path, prefix: &str) {
    let Ok(entries) = std::fs::read_dir(parent) else {
        return;
    };
    for entry in entries.flatten() {
        let is_dir = entry.file_type().is_ok_and(|kind| kind.is_dir());
        if !is_dir || !entry.file_name().to_string_lossy().starts_with(prefix) {
            continue;
        }
        let dir = entry.path();
        let Ok(lock) = File::open(dir.join(LOCK_FILE)) else {
            continue;
        };
        // Held while removing, so that no other process removes it at the same time.
        if lock.try_lock().is_ok() {
            let _ = std::fs::remove_dir_all(&dir);
        }
    }
}

fn extract_entry(
    entry: &mut zip::read::ZipFile<'_, File>,
    dir: &Path,
    budget: &mut u64,
    limits: ExtractLimits,
) -> Result<(), ArchiveError> {
    let name = entry.name().to_owned();
    if entry.is_symlink() {
        return Err(ArchiveError::Symlink(name));
    }
    let relative = entry
        .enclosed_name()
        .ok_or_else(|| ArchiveError::UnsafeEntry(name.clone()))?;
    let target = dir.join(relative);
    let io_error = |cause| ArchiveError::Extract {
        dir: dir.to_path_buf(),
        cause,
    };
    if entry.is_dir() {
        return std::fs::create_dir_all(&target).map_err(io_error);
    }
    if let Some(parent) = target.parent() {
        std::fs::create_dir_all(parent).map_err(io_error)?;
    }
    // `io::copy` reads straight into a BufWriter's buffer: 256 KiB calls, not 8 KiB ones.
    let mut out =
        BufWriter::with_capacity(EXTRACT_BUFFER, File::create(&target).map_err(io_error)?);
    // The declared size may lie, so count what is actually inflated.
    let mut limited = entry.take(*budget + 1);
    let written = std::io::copy(&mut limited, &mut out).map_err(io_error)?;
    if written > *budget {
        return Err(ArchiveError::TooLarge {
            limit: limits.max_unpacked_bytes,
        });
    }
    *budget -= written;
    out.flush().map_err(io_error)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unpacked(parent: &Path, name: &str) -> PathBuf {
        let dir = parent.join(name);
        std::fs::create_dir(&dir).unwrap();
        std::fs::write(dir.join("modelDescription.xml"), "<fmiModelDescription/>").unwrap();
        dir
    }

    /// Only directories named like mfde's of this host, holding a lock file that no
    /// process locks, are removed: not one in use, not one being unpacked (no lock file
    /// yet), not another host's (whose lock this host may not see), not another
    /// program's.
    #[test]
    fn only_unpacked_directories_whose_lock_is_free_are_removed() {
        let parent = tempfile::tempdir().unwrap();
        let host = "mfde-fmu-node1-";
        let abandoned = unpacked(parent.path(), "mfde-fmu-node1-abandoned");
        drop(
            lock_in_use(&abandoned)
                .unwrap()
                .expect("this file system has locks"),
        );
        let in_use = unpacked(parent.path(), "mfde-fmu-node1-in-use");
        let held = lock_in_use(&in_use).unwrap().expect("locked");
        let unpacking = unpacked(parent.path(), "mfde-fmu-node1-unpacking");
        let kept: Vec<PathBuf> = ["mfde-fmu-node1_b-other-host", "other-program"]
            .iter()
            .map(|name| {
                let dir = unpacked(parent.path(), name);
                drop(lock_in_use(&dir).unwrap());
                dir
            })
            .chain([unpacking])
            .collect();
        std::fs::write(parent.path().join("mfde-fmu-node1-file"), "not a directory").unwrap();

        remove_abandoned(parent.path(), host);
        assert!(!abandoned.exists(), "the abandoned directory is removed");
        assert!(in_use.join(LOCK_FILE).is_file(), "the one in use is kept");
        assert!(!in_use.join(".mfde-lock.new").exists());
        assert!(kept.iter().all(|dir| dir.exists()));
        assert!(parent.path().join("mfde-fmu-node1-file").is_file());

        drop(held);
        remove_abandoned(parent.path(), host);
        assert!(!in_use.exists(), "removed once its lock is free");
        assert!(kept.iter().all(|dir| dir.exists()));
    }

    /// The host part of the name is a single field: no character of the host name can
    /// make one host's prefix the start of another's.
    #[test]
    fn the_host_prefix_ends_at_the_hosts_name() {
        let prefix = host_prefix().expect("Linux names its host");
        let host = &prefix[UNPACKED_PREFIX.len()..prefix.len() - 1];
        assert!(!host.is_empty() && prefix.ends_with('-'));
        assert!(
            host.chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '.' || c == '_'),
            "{prefix}"
        );
    }
}
