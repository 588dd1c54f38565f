//! Opening an `.fmu`: unzip it into a private temporary directory that is removed when
//! the [`FmuArchive`] is dropped, or use an already-extracted directory as is.
//!
//! An FMU is untrusted input, so extraction refuses entries that would land outside the
//! directory (`../`, absolute paths, symlinks) and stops at a total unpacked size and an
//! entry count, so that a zip bomb is an error and not a full disk.

use std::fs::File;
use std::io::{BufWriter, Read, Write};
use std::path::{Path, PathBuf};

/// Default ceiling on the total unpacked size: 1 GiB.
pub const DEFAULT_MAX_UNPACKED_BYTES: u64 = 1 << 30;
/// Default ceiling on the number of entries.
pub const DEFAULT_MAX_ENTRIES: usize = 10_000;
/// Buffer of the copy from an archive entry to its file.
const EXTRACT_BUFFER: usize = 1 << 18;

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
        "the FMU unpacks to more than {limit} bytes; refusing it as a possible zip bomb (raise the limit with ExtractLimits if it is genuine)"
    )]
    TooLarge { limit: u64 },
    #[error(
        "the FMU has more than {limit} entries; refusing it as a possible zip bomb (raise the limit with ExtractLimits if it is genuine)"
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
    _temp: Option<tempfile::TempDir>,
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
                _temp: None,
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
    let temp = tempfile::Builder::new()
        .prefix("mfde-fmu-")
        .tempdir()
        .map_err(|cause| ArchiveError::Extract {
            dir: std::env::temp_dir(),
            cause,
        })?;
    let mut budget = limits.max_unpacked_bytes;
    for index in 0..zip.len() {
        let mut entry = zip.by_index(index).map_err(|e| ArchiveError::NotZip {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        extract_entry(&mut entry, temp.path(), &mut budget, limits)?;
    }
    Ok(FmuArchive {
        root: temp.path().to_path_buf(),
        _temp: Some(temp),
    })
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
