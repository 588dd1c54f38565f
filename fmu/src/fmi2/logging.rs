//! Messages to the master's logger, filtered by `fmi2SetDebugLogging` and the log
//! categories of the model description. Errors and fatal errors are always reported.

use super::types::{fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Status};
use crate::model_description::LOG_CATEGORIES;
use std::ffi::CString;

pub const LOG_STATUS_WARNING: &str = "logStatusWarning";
pub const LOG_STATUS_DISCARD: &str = "logStatusDiscard";
pub const LOG_STATUS_ERROR: &str = "logStatusError";
pub const LOG_STATUS_FATAL: &str = "logStatusFatal";
pub const LOG_CALLS: &str = "logCalls";
const LOG_ALL: &str = "logAll";

/// The logger of one instance and which categories it reports.
pub struct Logger {
    callback: Option<fmi2CallbackLogger>,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
    /// Indexed like `LOG_CATEGORIES`.
    enabled: Vec<bool>,
}

/// The text as a C string; an interior NUL (which C cannot carry) becomes a space.
pub fn c_string(text: &str) -> CString {
    CString::new(text.replace('\0', " ")).expect("interior NULs were replaced")
}

impl Logger {
    /// # Safety
    /// `callback`, if any, must be safe to call with `environment` for as long as the
    /// logger lives (the master's promise for the callbacks given to fmi2Instantiate).
    pub unsafe fn new(
        callback: Option<fmi2CallbackLogger>,
        environment: fmi2ComponentEnvironment,
        instance_name: &str,
        logging_on: bool,
    ) -> Logger {
        Logger {
            callback,
            environment,
            instance_name: c_string(instance_name),
            enabled: vec![logging_on; LOG_CATEGORIES.len()],
        }
    }

    /// `fmi2SetDebugLogging`: with no categories, every category follows `logging_on`;
    /// otherwise the listed ones are switched to `logging_on`.
    pub fn set_debug_logging(
        &mut self,
        logging_on: bool,
        categories: &[String],
    ) -> Result<(), String> {
        let mut indices = Vec::new();
        for category in categories {
            match category.as_str() {
                LOG_ALL => indices.extend(0..LOG_CATEGORIES.len()),
                name => indices.push(
                    LOG_CATEGORIES
                        .iter()
                        .position(|known| *known == name)
                        .ok_or_else(|| {
                            format!(
                                "unknown log category \"{name}\"; the categories are: {}",
                                LOG_CATEGORIES.join(", ")
                            )
                        })?,
                ),
            }
        }
        if categories.is_empty() {
            self.enabled.fill(logging_on);
        } else {
            indices
                .into_iter()
                .for_each(|index| self.enabled[index] = logging_on);
        }
        Ok(())
    }

    fn reports(&self, status: fmi2Status, category: &str) -> bool {
        if matches!(status, fmi2Status::fmi2Error | fmi2Status::fmi2Fatal) {
            return true;
        }
        let index = LOG_CATEGORIES.iter().position(|known| *known == category);
        index.is_some_and(|index| self.enabled[index])
    }

    pub fn log(&self, status: fmi2Status, category: &str, message: &str) {
        if self.reports(status, category) {
            // SAFETY: the pair was promised valid for the logger's lifetime in `new`.
            unsafe {
                log_to(
                    self.callback,
                    self.environment,
                    &self.instance_name,
                    status,
                    category,
                    message,
                )
            };
        }
    }
}

/// Calls the master's logger, if there is one, with `"%s"` as the format so that a `%`
/// in the message is printed, never interpreted.
///
/// # Safety
/// `callback`, if any, must be safe to call with `environment`.
pub unsafe fn log_to(
    callback: Option<fmi2CallbackLogger>,
    environment: fmi2ComponentEnvironment,
    instance_name: &CString,
    status: fmi2Status,
    category: &str,
    message: &str,
) {
    let Some(callback) = callback else { return };
    let category = c_string(category);
    let message = c_string(message);
    // SAFETY: the pair is valid (the caller's promise); every argument is a valid
    // NUL-terminated string that outlives the call, and the format "%s" consumes exactly
    // the one string argument passed.
    unsafe {
        callback(
            environment,
            instance_name.as_ptr(),
            status,
            category.as_ptr(),
            c"%s".as_ptr(),
            message.as_ptr(),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn silent_logger() -> Logger {
        // SAFETY: there is no callback to call.
        unsafe { Logger::new(None, std::ptr::null_mut(), "test", false) }
    }

    #[test]
    fn errors_are_reported_even_with_logging_off() {
        let logger = silent_logger();
        assert!(logger.reports(fmi2Status::fmi2Error, LOG_STATUS_ERROR));
        assert!(!logger.reports(fmi2Status::fmi2Warning, LOG_STATUS_WARNING));
    }

    #[test]
    fn listed_categories_are_switched_on_alone() {
        let mut logger = silent_logger();
        logger.set_debug_logging(false, &[]).unwrap();
        logger
            .set_debug_logging(true, &[LOG_CALLS.to_owned()])
            .unwrap();
        assert!(logger.reports(fmi2Status::fmi2OK, LOG_CALLS));
        assert!(!logger.reports(fmi2Status::fmi2Warning, LOG_STATUS_WARNING));
    }

    #[test]
    fn an_unknown_category_is_refused_with_the_known_ones() {
        let error = silent_logger()
            .set_debug_logging(true, &["logNothing".to_owned()])
            .unwrap_err();
        assert!(
            error.contains("logNothing") && error.contains(LOG_STATUS_ERROR),
            "{error}"
        );
    }

    #[test]
    fn the_categories_used_in_code_are_declared() {
        for category in [
            LOG_STATUS_WARNING,
            LOG_STATUS_DISCARD,
            LOG_STATUS_ERROR,
            LOG_STATUS_FATAL,
            LOG_CALLS,
            LOG_ALL,
        ] {
            assert!(
                LOG_CATEGORIES.contains(&category),
                "{category} is not in modelDescription.xml"
            );
        }
    }
}
