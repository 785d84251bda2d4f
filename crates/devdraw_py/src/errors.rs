//! devdraw's Python exception classes, defined here (in `devdraw._core`) and re-exported by
//! `devdraw/errors.py`, so the binding needs nothing from the package above it; and the map from
//! core errors to them.
//!
//! Each class but the base derives from two classes (`DevdrawError` and the matching builtin),
//! which pyo3's `create_exception!` cannot express, so module init builds them once with Python's
//! `type(name, bases, namespace)`. Their `__module__` is `devdraw.errors`, where `pickle` looks
//! them up again (process pools send exceptions between processes): that module re-exports these
//! very objects.
use pyo3::exceptions::{
    PyException, PyFloatingPointError, PyImportError, PyRuntimeError, PyValueError,
};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

/// The module the classes name as theirs (`__module__`): the one that re-exports them.
const MODULE: &str = "devdraw.errors";

/// The builtin exception a class derives from besides `DevdrawError`.
type Builtin = for<'py> fn(Python<'py>) -> Bound<'py, PyType>;

/// One exception class: its name, the builtin beside `DevdrawError` (none for the base itself,
/// which derives from `Exception`) and its docstring.
struct Class {
    name: &'static str,
    builtin: Option<Builtin>,
    doc: &'static str,
}

/// Every class, the base first; [`Kind`] indexes this table. The docstrings are also in
/// `python/devdraw/_core.pyi` (for the documentation; a test keeps the two equal).
const CLASSES: [Class; 9] = [
    Class {
        name: "DevdrawError",
        builtin: None,
        doc: "Base class of every error devdraw raises on purpose.",
    },
    Class {
        name: "ShapeError",
        builtin: Some(|py| py.get_type::<PyValueError>()),
        doc: "An array has the wrong number of dimensions, the wrong sizes, or is empty.",
    },
    Class {
        name: "NonFiniteError",
        builtin: Some(|py| py.get_type::<PyValueError>()),
        doc: "An input holds NaN or infinity.",
    },
    Class {
        name: "ConfigError",
        builtin: Some(|py| py.get_type::<PyValueError>()),
        doc: "A setting is out of range (e.g. a time constant below 1) or an option is unknown.",
    },
    Class {
        name: "UnreachableError",
        builtin: Some(|py| py.get_type::<PyValueError>()),
        doc: "A target lies outside what the arm can reach within its joint limits.",
    },
    Class {
        name: "DivergenceError",
        builtin: Some(|py| py.get_type::<PyFloatingPointError>()),
        doc: "Training or recognition produced NaN or infinity and was stopped.",
    },
    Class {
        name: "FormatError",
        builtin: Some(|py| py.get_type::<PyValueError>()),
        doc: "A saved file is not a devdraw file, or has a format version this devdraw cannot \
              read.",
    },
    Class {
        name: "StageError",
        builtin: Some(|py| py.get_type::<PyRuntimeError>()),
        doc: "A staged object's step was called before the step it needs (the message names the \
              call to make first).",
    },
    Class {
        name: "MissingExtraError",
        builtin: Some(|py| py.get_type::<PyImportError>()),
        doc: "A command or function needs an optional dependency that is not installed (the \
              message names the extra to install, e.g. ``pip install 'devdraw[viewpoint]'``).",
    },
];

/// The classes of [`CLASSES`], in its order, built once per interpreter.
static TYPES: PyOnceLock<Vec<Py<PyType>>> = PyOnceLock::new();

/// Builds every class of [`CLASSES`] (the base first, each other one on it and its builtin).
fn build(py: Python<'_>) -> PyResult<Vec<Py<PyType>>> {
    let type_ = py.get_type::<PyType>();
    let mut built: Vec<Py<PyType>> = Vec::with_capacity(CLASSES.len());
    for class in &CLASSES {
        let bases = match (class.builtin, built.first()) {
            (Some(builtin), Some(base)) => PyTuple::new(py, [base.bind(py).clone(), builtin(py)])?,
            _ => PyTuple::new(py, [py.get_type::<PyException>()])?,
        };
        let namespace = PyDict::new(py);
        namespace.set_item("__module__", MODULE)?;
        namespace.set_item("__qualname__", class.name)?;
        namespace.set_item("__doc__", class.doc)?;
        let made = type_.call1((class.name, bases, namespace))?;
        built.push(made.cast_into::<PyType>()?.unbind());
    }
    Ok(built)
}

/// The built classes (building them on first use).
fn types(py: Python<'_>) -> PyResult<&Vec<Py<PyType>>> {
    TYPES.get_or_try_init(py, || build(py))
}

/// Adds every class to the extension module, under its name.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    for (class, made) in CLASSES.iter().zip(types(py)?) {
        m.add(class.name, made.bind(py))?;
    }
    Ok(())
}

/// The classes of `devdraw.errors` the bindings raise.
#[derive(Debug, Clone, Copy)]
pub enum Kind {
    Shape,
    NonFinite,
    Config,
    Unreachable,
    Divergence,
}

impl Kind {
    /// The class's index in [`CLASSES`].
    fn index(self) -> usize {
        match self {
            Kind::Shape => 1,
            Kind::NonFinite => 2,
            Kind::Config => 3,
            Kind::Unreachable => 4,
            Kind::Divergence => 5,
        }
    }
}

/// An exception of class `kind` with `message`.
pub fn raise(kind: Kind, message: impl Into<String>) -> PyErr {
    let message = message.into();
    Python::attach(|py| match types(py) {
        Ok(made) => PyErr::from_type(made[kind.index()].bind(py).clone(), (message,)),
        // Only if Python could not build the classes at all (then module init failed too).
        Err(e) => e,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_kind_indexes_its_class() {
        let names = [
            (Kind::Shape, "ShapeError"),
            (Kind::NonFinite, "NonFiniteError"),
            (Kind::Config, "ConfigError"),
            (Kind::Unreachable, "UnreachableError"),
            (Kind::Divergence, "DivergenceError"),
        ];
        for (kind, name) in names {
            assert_eq!(CLASSES[kind.index()].name, name);
        }
        assert!(CLASSES[0].builtin.is_none());
        assert!(CLASSES[1..].iter().all(|c| c.builtin.is_some()));
    }
}
