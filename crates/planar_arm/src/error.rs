//! The one error type of the crate.
use thiserror::Error;

/// What can go wrong with the arm, the tablet or the motor model.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ArmError {
    /// A pen target lies outside the arm's reach, or within reach but with no elbow branch
    /// inside the joint limits. The message says which, and by how much.
    #[error("{0}")]
    Unreachable(String),
    /// An input (joint angles, pen positions, targets, a setting) holds NaN or infinity.
    #[error("{what} must be finite, got {value}")]
    NonFinite {
        /// Which input, e.g. `targets[12]`.
        what: String,
        /// The offending value, formatted.
        value: String,
    },
    /// A trajectory or batch that must hold at least one frame is empty.
    #[error("{0} must hold at least one frame")]
    Empty(&'static str),
    /// A setting is out of range or an option is unknown (e.g. side "middle", a negative speed).
    #[error("{0}")]
    Config(String),
}

/// `Err(NonFinite)` unless every value is finite.
pub(crate) fn check_finite(what: impl Fn() -> String, values: &[f64]) -> Result<(), ArmError> {
    match values.iter().find(|v| !v.is_finite()) {
        None => Ok(()),
        Some(v) => Err(ArmError::NonFinite {
            what: what(),
            value: format!("{v}"),
        }),
    }
}

/// `Err(Config)` unless `value` is finite and `value > 0` (or `>= 0` when `allow_zero`).
pub(crate) fn check_positive(name: &str, value: f64, allow_zero: bool) -> Result<(), ArmError> {
    let ok = value.is_finite() && (value > 0.0 || (allow_zero && value == 0.0));
    if ok {
        Ok(())
    } else {
        let want = if allow_zero { ">= 0" } else { "> 0" };
        Err(ArmError::Config(format!(
            "{name} must be finite and {want}, got {value}"
        )))
    }
}
