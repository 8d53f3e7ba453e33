//! Conventions shared by every subcommand.

/// An error in how the program was invoked (a bad flag value, an unknown name): exit code 2.
/// Every other failure exits with 1.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

impl UsageError {
    pub fn new(msg: impl Into<String>) -> Self {
        UsageError(msg.into())
    }
}
