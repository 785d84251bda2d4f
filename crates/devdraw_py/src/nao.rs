//! Exports `planar_arm::nao` (the one definition of NAO's constants) to Python.
use planar_arm::nao;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `head_pitch_limits(head_yaw) -> (min, max)`: HeadPitch range in radians at a HeadYaw (radians).
#[pyfunction]
fn head_pitch_limits(head_yaw: f64) -> (f64, f64) {
    nao::head_pitch_limits(head_yaw)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let d = PyDict::new(py);
    d.set_item("SHOULDER_OFFSET_Y", nao::SHOULDER_OFFSET_Y)?;
    d.set_item("SHOULDER_OFFSET_Z", nao::SHOULDER_OFFSET_Z)?;
    d.set_item("UPPER_ARM_LENGTH", nao::UPPER_ARM_LENGTH)?;
    d.set_item("ELBOW_OFFSET_Y", nao::ELBOW_OFFSET_Y)?;
    d.set_item("LOWER_ARM_LENGTH", nao::LOWER_ARM_LENGTH)?;
    d.set_item("HAND_OFFSET_X", nao::HAND_OFFSET_X)?;
    d.set_item("NECK_OFFSET_Z", nao::NECK_OFFSET_Z)?;
    d.set_item("TOP_CAMERA_POSITION", nao::TOP_CAMERA_POSITION.to_vec())?;
    d.set_item("TOP_CAMERA_PITCH", nao::TOP_CAMERA_PITCH)?;
    d.set_item(
        "BOTTOM_CAMERA_POSITION",
        nao::BOTTOM_CAMERA_POSITION.to_vec(),
    )?;
    d.set_item("BOTTOM_CAMERA_PITCH", nao::BOTTOM_CAMERA_PITCH)?;
    d.set_item("CAMERA_HFOV", nao::CAMERA_HFOV)?;
    d.set_item("CAMERA_VFOV", nao::CAMERA_VFOV)?;
    d.set_item("CAMERA_RESOLUTION", nao::CAMERA_RESOLUTION.to_vec())?;
    d.set_item("ROLL_JOINT_MAX_SPEED", nao::ROLL_JOINT_MAX_SPEED)?;
    d.set_item("SUSTAINED_SPEED_FRACTION", nao::SUSTAINED_SPEED_FRACTION)?;
    let limits = PyDict::new(py);
    for l in nao::JOINT_LIMITS {
        limits.set_item(l.name, (l.min, l.max))?;
    }
    d.set_item("JOINT_LIMITS", limits)?;
    let table: Vec<Vec<f64>> = nao::HEAD_PITCH_LIMITS_DEG
        .iter()
        .map(|r| r.to_vec())
        .collect();
    d.set_item("HEAD_PITCH_LIMITS_DEG", table)?;
    m.add("NAO", d)?;
    m.add_function(wrap_pyfunction!(head_pitch_limits, m)?)?;
    Ok(())
}
