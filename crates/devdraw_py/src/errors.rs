//! Maps core errors to devdraw's Python exception classes (defined in `devdraw/errors.py`).
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The Python exception classes of `devdraw.errors` the bindings raise.
#[derive(Debug, Clone, Copy)]
pub enum Kind {
    Shape,
    NonFinite,
    Config,
    Unreachable,
    Divergence,
}

impl Kind {
    fn class_name(self) -> &'static str {
        match self {
            Kind::Shape => "ShapeError",
            Kind::NonFinite => "NonFiniteError",
            Kind::Config => "ConfigError",
            Kind::Unreachable => "UnreachableError",
            Kind::Divergence => "DivergenceError",
        }
    }
}

/// Builds an exception of class `kind` from `devdraw.errors` with `message`.
/// Falls back to `ValueError` only if the Python package itself cannot be imported.
pub fn raise(kind: Kind, message: impl Into<String>) -> PyErr {
    let message = message.into();
    Python::attach(|py| {
        let class = py
            .import("devdraw.errors")
            .and_then(|m| m.getattr(kind.class_name()));
        match class.and_then(|c| c.call1((message.clone(),))) {
            Ok(instance) => PyErr::from_value(instance),
            Err(_) => PyValueError::new_err(message),
        }
    })
}
