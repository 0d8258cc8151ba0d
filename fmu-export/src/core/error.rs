//! What a model or the boundary reports instead of success. The guard turns it into the
//! fmi2Status of the call and the log line that explains it, in one place.
#![forbid(unsafe_code)]

use std::fmt;

/// How bad it is, in the terms of FMI 2.0 section 2.1.3.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    /// The call did what it was asked, but the user must hear about something (fmi2Warning).
    Warning,
    /// The call did not take effect and the instance is as it was; a master may try again
    /// differently, e.g. a shorter step (fmi2Discard).
    Discard,
    /// The call failed; the instance is in the error state until reset (fmi2Error).
    Error,
    /// The instance is corrupted and can only be freed (fmi2Fatal).
    Fatal,
}

/// A reason, with its severity.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FmuError {
    pub severity: Severity,
    pub message: String,
}

impl FmuError {
    pub fn new(severity: Severity, message: impl Into<String>) -> Self {
        FmuError { severity, message: message.into() }
    }

    pub fn warning(message: impl Into<String>) -> Self {
        FmuError::new(Severity::Warning, message)
    }

    pub fn discard(message: impl Into<String>) -> Self {
        FmuError::new(Severity::Discard, message)
    }

    pub fn error(message: impl Into<String>) -> Self {
        FmuError::new(Severity::Error, message)
    }

    pub fn fatal(message: impl Into<String>) -> Self {
        FmuError::new(Severity::Fatal, message)
    }

    /// The same problem, said of `what` (a variable name, a field of a snapshot).
    pub fn of(self, what: &str) -> Self {
        FmuError { message: format!("{what}: {}", self.message), ..self }
    }

    /// The same problem behind a leading explanation.
    pub fn after(self, prefix: &str) -> Self {
        FmuError { message: format!("{prefix}{}", self.message), ..self }
    }
}

impl fmt::Display for FmuError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for FmuError {}

/// Plain text is an error: what every check of the boundary and most of a model's say.
impl From<String> for FmuError {
    fn from(message: String) -> Self {
        FmuError::error(message)
    }
}

impl From<&str> for FmuError {
    fn from(message: &str) -> Self {
        FmuError::error(message)
    }
}

pub type FmuResult<T = ()> = Result<T, FmuError>;

/// Success if nothing is wrong, else one error that lists every problem: what a model's
/// `validate` reports, so that a user mends all of them at once.
pub fn all_of(problems: Vec<String>) -> FmuResult {
    if problems.is_empty() {
        Ok(())
    } else {
        Err(FmuError::error(problems.join("; ")))
    }
}
