//! An opened FMU: its unpacked archive, its model description and its loaded library,
//! ready to create instances. This is the usual entry point from Rust:
//! `Fmu::open(path)?.instantiate("name")?`.

use super::archive::{self, ArchiveError, ExtractLimits, FmuArchive};
use super::instance::{Instance, InstanceError};
use super::library::{FmuLibrary, LibraryError};
use super::model_description::{ModelDescription, ModelDescriptionError};
use std::path::Path;
use std::sync::Arc;

#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    #[error(transparent)]
    Archive(#[from] ArchiveError),
    #[error(transparent)]
    ModelDescription(#[from] ModelDescriptionError),
    #[error(transparent)]
    Library(#[from] LibraryError),
}

/// An FMU whose library is loaded. Cheap to share: instances keep the archive (for
/// their resources) and the library alive through `Arc`s.
#[derive(Debug, Clone)]
pub struct Fmu {
    archive: Arc<FmuArchive>,
    model: Arc<ModelDescription>,
    library: Arc<FmuLibrary>,
}

impl Fmu {
    /// Opens an `.fmu` file or extracted directory with the default extraction limits.
    pub fn open(path: &Path) -> Result<Self, OpenError> {
        Self::open_with_limits(path, ExtractLimits::default())
    }

    pub fn open_with_limits(path: &Path, limits: ExtractLimits) -> Result<Self, OpenError> {
        let archive = FmuArchive::open_with_limits(path, limits)?;
        let model = ModelDescription::from_file(&archive.model_description_path())?;
        let library = FmuLibrary::load(archive.root(), &model.co_simulation().model_identifier)?;
        Ok(Self {
            archive: Arc::new(archive),
            model: Arc::new(model),
            library: Arc::new(library),
        })
    }

    pub fn model_description(&self) -> &ModelDescription {
        &self.model
    }

    pub fn library(&self) -> &FmuLibrary {
        &self.library
    }

    /// The directory the FMU is unpacked in (or the extracted directory it was opened
    /// from): `Fmu::open` on it opens the same FMU without unpacking it again.
    pub fn root(&self) -> &Path {
        self.archive.root()
    }

    /// A new Co-Simulation instance logging with [`FmuLogging::Status`]: warnings and
    /// errors reach its log, debug traces do not.
    pub fn instantiate(&self, instance_name: &str) -> Result<Instance, InstanceError> {
        self.instantiate_with_logging(instance_name, FmuLogging::Status)
    }

    /// A new Co-Simulation instance with the given logging.
    pub fn instantiate_with_logging(
        &self,
        instance_name: &str,
        logging: FmuLogging,
    ) -> Result<Instance, InstanceError> {
        let mut instance = Instance::instantiate(
            Arc::clone(&self.library),
            Arc::clone(&self.model),
            Arc::clone(&self.archive),
            instance_name,
            true,
        )?;
        if logging == FmuLogging::Status {
            let status_categories: Vec<&str> = self
                .model
                .log_categories
                .categories
                .iter()
                .map(|category| category.name.as_str())
                .filter(|name| name.starts_with(STATUS_CATEGORY_PREFIX))
                .collect();
            if !status_categories.is_empty() {
                instance.set_debug_logging(false, &[])?;
                instance.set_debug_logging(true, &status_categories)?;
            }
        }
        Ok(instance)
    }
}

/// FMI 2.0's standard categories for messages that come with a non-OK status
/// (`logStatusWarning`, `logStatusError`, ...).
const STATUS_CATEGORY_PREFIX: &str = "logStatus";

/// What an instance's FMU may log. Instances are always created with `loggingOn`, since
/// some FMUs report even their errors only then.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FmuLogging {
    /// Every category.
    All,
    /// When the model declares FMI's standard `logStatus*` categories, only those (so an
    /// FMU that traces every call, as Vehicle5Dof's `logCalls` does, keeps quiet while
    /// its warnings and errors are still kept); otherwise every category.
    #[default]
    Status,
}

/// Reads only the model description of an `.fmu` file or directory: nothing else is
/// unpacked and no library is loaded.
pub fn read_model_description(path: &Path) -> Result<ModelDescription, OpenError> {
    let xml = archive::read_model_description_xml(path, ExtractLimits::default())?;
    Ok(ModelDescription::from_xml(&xml)?)
}
