//! Bindings of `planar_arm`: the NAO planar arm, the pen tablet and the motor model.
//! Arrays cross as (N, 2) float64; batching of leading dimensions is done in `devdraw/arm.py`.
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2};
use planar_arm::{
    ArmError, ArmRun, Frame, MotorModel, NaoArm, PenTablet, Side, DEFAULT_TABLET_CENTRE,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Mutex;

use crate::errors::{raise, Kind};
use crate::interrupt::Interrupt;

fn to_py(e: ArmError) -> PyErr {
    let kind = match e {
        ArmError::Unreachable(_) => Kind::Unreachable,
        ArmError::NonFinite { .. } => Kind::NonFinite,
        ArmError::Empty(_) => Kind::Shape,
        ArmError::Config(_) => Kind::Config,
    };
    raise(kind, e.to_string())
}

fn rows(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<[f64; 2]>> {
    let a = a.as_array();
    if a.ncols() != 2 {
        return Err(raise(
            Kind::Shape,
            format!("{name} must have shape (N, 2), got {:?}", a.shape()),
        ));
    }
    Ok(a.rows().into_iter().map(|r| [r[0], r[1]]).collect())
}

fn array2<const K: usize>(py: Python<'_>, v: Vec<[f64; K]>) -> PyResult<Bound<'_, PyArray2<f64>>> {
    let n = v.len();
    Array2::from_shape_vec((n, K), v.into_flattened())
        .map(|a| a.into_pyarray(py))
        .map_err(|e| raise(Kind::Shape, e.to_string()))
}

/// (readings with NaN where none, in-proximity flags).
type Reading<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<bool>>);

fn bools(py: Python<'_>, v: Vec<bool>) -> Bound<'_, PyArray1<bool>> {
    v.into_pyarray(py)
}

/// `NaoArmCore(side, pen_offset, tablet_centre)`: planar_arm::NaoArm. Use `devdraw.arm.NaoArm`.
#[pyclass(frozen, name = "NaoArmCore", module = "devdraw._core")]
struct NaoArmCore(NaoArm);

#[pymethods]
impl NaoArmCore {
    #[new]
    fn new(side: &str, pen_offset: [f64; 2], tablet_centre: [f64; 2]) -> PyResult<Self> {
        let side: Side = side.parse().map_err(to_py)?;
        NaoArm::with_pen(side, pen_offset, tablet_centre)
            .map(Self)
            .map_err(to_py)
    }

    #[getter]
    fn side(&self) -> &'static str {
        self.0.side().name()
    }
    #[getter]
    fn joint_names(&self) -> [&'static str; 2] {
        self.0.joint_names()
    }
    #[getter]
    fn limits(&self) -> [[f64; 2]; 2] {
        self.0.limits().map(|l| [l.min, l.max])
    }
    #[getter]
    fn pen_offset(&self) -> [f64; 2] {
        self.0.pen_offset()
    }
    #[getter]
    fn tablet_centre(&self) -> [f64; 2] {
        self.0.tablet_centre()
    }
    #[getter]
    fn shoulder(&self) -> [f64; 2] {
        self.0.shoulder().into()
    }
    #[getter]
    fn reach(&self) -> (f64, f64) {
        self.0.reach()
    }

    fn forward<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array2(py, self.0.forward_batch(&rows("q", &q)?).map_err(to_py)?)
    }

    fn elbow<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array2(py, self.0.elbow_batch(&rows("q", &q)?).map_err(to_py)?)
    }

    fn inverse<'py>(
        &self,
        py: Python<'py>,
        p: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array2(py, self.0.inverse_batch(&rows("p", &p)?).map_err(to_py)?)
    }

    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let j = self.0.jacobian_batch(&rows("q", &q)?).map_err(to_py)?;
        let n = j.len();
        Array3::from_shape_vec((n, 2, 2), j.into_flattened())
            .map(|a| a.into_pyarray(py))
            .map_err(|e| raise(Kind::Shape, e.to_string()))
    }

    fn within_limits<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        Ok(bools(
            py,
            self.0.within_limits_batch(&rows("q", &q)?).map_err(to_py)?,
        ))
    }

    fn clip<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array2(py, self.0.clamp_batch(&rows("q", &q)?).map_err(to_py)?)
    }

    fn reachable<'py>(
        &self,
        py: Python<'py>,
        p: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        Ok(bools(
            py,
            self.0.reachable_batch(&rows("p", &p)?).map_err(to_py)?,
        ))
    }

    fn reach_fraction(
        &self,
        py: Python<'_>,
        tablet: &PenTabletCore,
        samples: usize,
    ) -> PyResult<f64> {
        let (arm, tablet) = (self.0, tablet.0);
        let mut interrupt = Interrupt::new();
        let r = py.detach(|| arm.reach_fraction_with(&tablet, samples, || interrupt.pending()));
        interrupt.raise()?;
        match r.map_err(to_py)? {
            Some(f) => Ok(f),
            None => Err(raise(
                Kind::Config,
                "reach_fraction stopped before it finished",
            )),
        }
    }

    /// Returns (joints, pen, pen_height, reading with NaN where none, in_proximity).
    #[allow(clippy::type_complexity)] // the tuple is the Python return value, spelled out
    #[pyo3(signature = (targets, motor, tablet, seed, start=None))]
    fn execute<'py>(
        &self,
        py: Python<'py>,
        targets: PyReadonlyArray2<'py, f64>,
        motor: &MotorModelCore,
        tablet: &PenTabletCore,
        seed: u64,
        start: Option<[f64; 2]>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray1<bool>>,
    )> {
        let targets = rows("targets", &targets)?;
        let (arm, motor, tablet) = (self.0, motor.0, tablet.0);
        let e = py
            .detach(|| arm.execute(&targets, &motor, &tablet, seed, start))
            .map_err(to_py)?;
        let reading = e
            .reading
            .into_iter()
            .map(|r| r.unwrap_or([f64::NAN; 2]))
            .collect();
        Ok((
            array2(py, e.joints)?,
            array2(py, e.pen)?,
            e.pen_height.into_pyarray(py),
            array2(py, reading)?,
            bools(py, e.in_proximity),
        ))
    }
}

/// `ArmRunCore(arm, motor, tablet, seed, start)`: planar_arm::ArmRun, one target a frame.
#[pyclass(frozen, name = "ArmRunCore", module = "devdraw._core")]
struct ArmRunCore(Mutex<ArmRun>, Frame);

/// (joints, pen, pen_height, reading (NaN, NaN when none), in_proximity) of a frame.
type FrameTuple = ([f64; 2], [f64; 2], f64, [f64; 2], bool);

fn frame_tuple(f: Frame) -> FrameTuple {
    let reading = f.reading.unwrap_or([f64::NAN; 2]);
    (f.joints, f.pen, f.pen_height, reading, f.reading.is_some())
}

#[pymethods]
impl ArmRunCore {
    #[new]
    fn new(
        arm: &NaoArmCore,
        motor: &MotorModelCore,
        tablet: &PenTabletCore,
        seed: u64,
        start: [f64; 2],
    ) -> PyResult<Self> {
        let (run, frame) =
            ArmRun::start(&arm.0, &motor.0, &tablet.0, seed, start).map_err(to_py)?;
        Ok(Self(Mutex::new(run), frame))
    }

    /// Frame 0, the start pose.
    fn first(&self) -> FrameTuple {
        frame_tuple(self.1)
    }

    /// Sends one target; returns the next frame.
    fn step(&self, target: [f64; 2]) -> PyResult<FrameTuple> {
        let mut run = self
            .0
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        run.step(target).map(frame_tuple).map_err(to_py)
    }

    #[getter]
    fn n_steps(&self) -> u64 {
        self.0
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .n_steps()
    }
}

/// `PenTabletCore(width, height, resolution, proximity_height)`: planar_arm::PenTablet.
#[pyclass(frozen, name = "PenTabletCore", module = "devdraw._core")]
struct PenTabletCore(PenTablet);

#[pymethods]
impl PenTabletCore {
    #[new]
    fn new(width: f64, height: f64, resolution: f64, proximity_height: f64) -> PyResult<Self> {
        PenTablet::new(width, height, resolution, proximity_height)
            .map(Self)
            .map_err(to_py)
    }

    #[getter]
    fn x_range(&self) -> (f64, f64) {
        self.0.x_range()
    }
    #[getter]
    fn y_range(&self) -> (f64, f64) {
        self.0.y_range()
    }

    fn contains<'py>(
        &self,
        py: Python<'py>,
        p: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        Ok(bools(
            py,
            self.0.contains_batch(&rows("p", &p)?).map_err(to_py)?,
        ))
    }

    /// Returns (reading with NaN where none, in_proximity); `lift` empty = pen on the surface.
    fn read<'py>(
        &self,
        py: Python<'py>,
        pen: PyReadonlyArray2<'py, f64>,
        lift: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Reading<'py>> {
        let lift = lift.as_array().to_vec();
        let (readings, near) = self
            .0
            .read_batch(&rows("pen", &pen)?, &lift)
            .map_err(to_py)?;
        let readings = readings
            .into_iter()
            .map(|r| r.unwrap_or([f64::NAN; 2]))
            .collect();
        Ok((array2(py, readings)?, bools(py, near)))
    }
}

/// `MotorModelCore(fps, max_speed, lag, noise_sd, outward_roughness_sd, roughness_speed,
/// lift_sd, outward_lift_sd)`: a validated planar_arm::MotorModel.
#[pyclass(frozen, name = "MotorModelCore", module = "devdraw._core")]
struct MotorModelCore(MotorModel);

#[pymethods]
impl MotorModelCore {
    #[new]
    #[allow(clippy::too_many_arguments)] // the Python constructor's keyword arguments
    fn new(
        fps: f64,
        max_speed: f64,
        lag: f64,
        noise_sd: f64,
        outward_roughness_sd: f64,
        roughness_speed: f64,
        lift_sd: f64,
        outward_lift_sd: f64,
    ) -> PyResult<Self> {
        let m = MotorModel {
            fps,
            max_speed,
            lag,
            noise_sd,
            outward_roughness_sd,
            roughness_speed,
            lift_sd,
            outward_lift_sd,
        };
        m.validate().map_err(to_py)?;
        Ok(Self(m))
    }
}

/// The core's default motor model as a dict of its fields.
#[pyfunction]
fn motor_model_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let m = MotorModel::default();
    let d = PyDict::new(py);
    d.set_item("fps", m.fps)?;
    d.set_item("max_speed", m.max_speed)?;
    d.set_item("lag", m.lag)?;
    d.set_item("noise_sd", m.noise_sd)?;
    d.set_item("outward_roughness_sd", m.outward_roughness_sd)?;
    d.set_item("roughness_speed", m.roughness_speed)?;
    d.set_item("lift_sd", m.lift_sd)?;
    d.set_item("outward_lift_sd", m.outward_lift_sd)?;
    Ok(d)
}

/// The core's default pen tablet as a dict of its settings.
#[pyfunction]
fn pen_tablet_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let t = PenTablet::default();
    let d = PyDict::new(py);
    d.set_item("width", t.width())?;
    d.set_item("height", t.height())?;
    d.set_item("resolution", t.resolution())?;
    d.set_item("proximity_height", t.proximity_height())?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NaoArmCore>()?;
    m.add_class::<PenTabletCore>()?;
    m.add_class::<MotorModelCore>()?;
    m.add_class::<ArmRunCore>()?;
    m.add_function(wrap_pyfunction!(motor_model_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(pen_tablet_defaults, m)?)?;
    m.add("DEFAULT_TABLET_CENTRE", DEFAULT_TABLET_CENTRE.to_vec())?;
    Ok(())
}
