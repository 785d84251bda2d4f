//! Exports `planar_arm::nao` (the one definition of NAO's constants) to Python as the dict
//! `NAO`, by iterating `nao::constants()`: no constant is named here.
use planar_arm::nao::{self, Constant};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `head_pitch_limits(head_yaw) -> (min, max)`: HeadPitch range in radians at a HeadYaw (radians).
#[pyfunction]
fn head_pitch_limits(head_yaw: f64) -> (f64, f64) {
    nao::head_pitch_limits(head_yaw)
}

/// A constant as Python values: float, list of floats or ints, `{joint: (min, max)}`, or rows.
fn value<'py>(py: Python<'py>, c: Constant) -> PyResult<Bound<'py, PyAny>> {
    Ok(match c {
        Constant::Number(v) => v.into_pyobject(py)?.into_any(),
        Constant::Vector(v) => v.to_vec().into_pyobject(py)?.into_any(),
        Constant::Size(v) => v.to_vec().into_pyobject(py)?.into_any(),
        Constant::Limits(limits) => {
            let d = PyDict::new(py);
            for l in limits {
                d.set_item(l.name, (l.min, l.max))?;
            }
            d.into_any()
        }
        Constant::Table(rows) => {
            let rows: Vec<Vec<f64>> = rows.iter().map(|r| r.to_vec()).collect();
            rows.into_pyobject(py)?.into_any()
        }
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let d = PyDict::new(py);
    for (name, c) in nao::constants() {
        d.set_item(name, value(py, c)?)?;
    }
    m.add("NAO", d)?;
    m.add_function(wrap_pyfunction!(head_pitch_limits, m)?)?;
    Ok(())
}
