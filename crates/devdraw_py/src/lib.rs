//! `devdraw._core`: thin pyo3 bindings of the Rust cores. No logic lives here: each module
//! converts numpy arrays to core types, releases the GIL for long work, and maps errors to the
//! exception classes it defines (`errors`, re-exported by `devdraw.errors`).
use pyo3::prelude::*;

mod arm;
mod errors;
mod interrupt;
mod mtrnn;
mod nao;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    nao::register(m)?;
    arm::register(m)?;
    mtrnn::register(m)?;
    Ok(())
}
