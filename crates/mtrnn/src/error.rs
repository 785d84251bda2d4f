//! The one error type of the MTRNN core.

/// Everything that can go wrong in the MTRNN core. Each variant maps to one Python exception class.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum MtrnnError {
    /// An array has the wrong number of elements or a dimension is zero.
    #[error("shape error: {0}")]
    Shape(String),
    /// An input holds NaN or infinity.
    #[error("non-finite input: {0}")]
    NonFinite(String),
    /// A setting is out of range (time constant below 1, closed-loop ratio outside [0, 1], mask not 0/1, ...).
    #[error("invalid configuration: {0}")]
    Config(String),
    /// The loss or a parameter became NaN or infinite during optimisation.
    #[error("diverged: {0}")]
    Diverged(String),
}

/// Result alias of the MTRNN core.
pub type Result<T> = std::result::Result<T, MtrnnError>;
