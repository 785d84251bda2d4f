//! Bindings of the `mtrnn` core. Arrays cross as flat, C-contiguous numpy vectors with their
//! shapes beside them; `python/devdraw/mtrnn.py` does the reshaping and all the checking that
//! needs Python types. One class per dtype (`NetworkF32`, `NetworkF64`, `BatchF32`, `BatchF64`).
use crate::errors::{raise, Kind};
use mtrnn::{Batch, Config, Method, MtrnnError, Network, Preset, Settings, Trainable};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn to_py(e: MtrnnError) -> PyErr {
    let kind = match &e {
        MtrnnError::Shape(_) => Kind::Shape,
        MtrnnError::NonFinite(_) => Kind::NonFinite,
        MtrnnError::Config(_) => Kind::Config,
        MtrnnError::Diverged(_) => Kind::Divergence,
    };
    raise(kind, e.to_string())
}

fn slice<'a, T: numpy::Element>(a: &'a PyReadonlyArray1<'_, T>) -> PyResult<&'a [T]> {
    a.as_slice()
        .map_err(|_| raise(Kind::Shape, "arrays passed to the core must be contiguous"))
}

#[allow(clippy::too_many_arguments)]
fn settings(
    method: &str,
    lr: f64,
    lr_u0: f64,
    beta1: f64,
    beta2: f64,
    eps: f64,
    clip: Option<f64>,
) -> PyResult<Settings> {
    let method = match method {
        "sgd" => Method::Sgd,
        "adam" => Method::Adam { beta1, beta2, eps },
        other => {
            return Err(raise(
                Kind::Config,
                format!("unknown optimizer {other:?} (expected \"adam\" or \"sgd\")"),
            ))
        }
    };
    Ok(Settings {
        method,
        lr,
        lr_u0,
        clip,
    })
}

macro_rules! bind {
    ($net:ident, $batch:ident, $t:ty) => {
        /// A batch of sequences converted once to the core's layout (see `mtrnn::Batch::new`).
        #[pyclass(module = "devdraw._core", frozen)]
        pub struct $batch {
            inner: Batch<$t>,
        }

        #[pymethods]
        impl $batch {
            #[new]
            #[pyo3(signature = (x, shape, mask, ratio))]
            fn new(
                x: PyReadonlyArray1<'_, $t>,
                shape: (usize, usize, usize),
                mask: Option<PyReadonlyArray1<'_, $t>>,
                ratio: PyReadonlyArray1<'_, $t>,
            ) -> PyResult<Self> {
                let mask = match &mask {
                    Some(m) => Some(slice(m)?),
                    None => None,
                };
                let inner = Batch::new(slice(&x)?, shape, mask, slice(&ratio)?).map_err(to_py)?;
                Ok(Self { inner })
            }

            #[getter]
            fn shape(&self) -> (usize, usize, usize) {
                (self.inner.n_seq, self.inner.n_steps, self.inner.n_dim)
            }
        }

        /// An MTRNN (see `mtrnn::Network`).
        #[pyclass(module = "devdraw._core")]
        pub struct $net {
            inner: Network<$t>,
        }

        #[pymethods]
        impl $net {
            #[new]
            #[allow(clippy::too_many_arguments)]
            fn new(
                preset: &str,
                n_io: usize,
                n_fast: usize,
                n_slow: usize,
                tau_io: f64,
                tau_fast: f64,
                tau_slow: f64,
                use_bias: bool,
                n_seq: usize,
                seed: u64,
                n_threads: usize,
            ) -> PyResult<Self> {
                let config = Config {
                    preset: Preset::from_name(preset).map_err(to_py)?,
                    n_io,
                    n_fast,
                    n_slow,
                    tau_io,
                    tau_fast,
                    tau_slow,
                    use_bias,
                };
                let inner = Network::new(config, n_seq, seed, n_threads).map_err(to_py)?;
                Ok(Self { inner })
            }

            #[getter]
            fn n_sequences(&self) -> usize {
                self.inner.params.n_seq
            }

            #[getter]
            fn n_threads(&self) -> usize {
                self.inner.n_threads
            }

            #[setter]
            fn set_n_threads(&mut self, n: usize) {
                self.inner.n_threads = n.max(1);
            }

            /// Canonical parameter names of this preset.
            fn names(&self) -> Vec<&'static str> {
                self.inner.params.names()
            }

            /// `{name: (flat row-major values, (nrows, ncols))}` of every parameter.
            fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                let p = &self.inner.params;
                named(py, p.split_named(&p.weights, &p.u0).map_err(to_py)?)
            }

            /// Overwrites one parameter from flat row-major values of its exact shape.
            fn set(
                &mut self,
                name: &str,
                values: PyReadonlyArray1<'_, $t>,
                shape: (usize, usize),
            ) -> PyResult<()> {
                self.inner
                    .params
                    .set(name, slice(&values)?, shape.0, shape.1)
                    .map_err(to_py)
            }

            /// Replaces the initial-state table: `u0` is (S, n_fast + n_slow) flattened.
            fn set_initial_states(
                &mut self,
                u0: PyReadonlyArray1<'_, $t>,
                n_seq: usize,
            ) -> PyResult<()> {
                let u0 = slice(&u0)?.to_vec();
                self.inner.set_initial_states(u0, n_seq).map_err(to_py)
            }

            /// `(loss, {name: (values, shape)})`.
            fn loss_and_gradients<'py>(
                &mut self,
                py: Python<'py>,
                batch: &$batch,
            ) -> PyResult<(f64, Bound<'py, PyDict>)> {
                let net = &mut self.inner;
                let g = py
                    .detach(|| net.loss_and_gradients(&batch.inner))
                    .map_err(to_py)?;
                let p = &self.inner.params;
                Ok((
                    g.loss,
                    named(py, p.split_named(&g.weights, &g.u0).map_err(to_py)?)?,
                ))
            }

            /// `(loss, outputs, fast, slow)` flat (S, T, ·); `u0` optional (S, n_ctx) flattened.
            #[pyo3(signature = (batch, u0=None))]
            fn forward<'py>(
                &mut self,
                py: Python<'py>,
                batch: &$batch,
                u0: Option<PyReadonlyArray1<'_, $t>>,
            ) -> PyResult<(
                f64,
                Bound<'py, PyArray1<$t>>,
                Bound<'py, PyArray1<$t>>,
                Bound<'py, PyArray1<$t>>,
            )> {
                let u0 = match &u0 {
                    Some(u) => Some(slice(u)?.to_vec()),
                    None => None,
                };
                let net = &mut self.inner;
                let out = py.detach(|| net.forward(&batch.inner, u0)).map_err(to_py)?;
                Ok((
                    out.loss,
                    PyArray1::from_vec(py, out.outputs),
                    PyArray1::from_vec(py, out.fast),
                    PyArray1::from_vec(py, out.slow),
                ))
            }

            /// Takes `n_updates` steps; returns the loss before each.
            #[allow(clippy::too_many_arguments)]
            fn train(
                &mut self,
                py: Python<'_>,
                batch: &$batch,
                n_updates: usize,
                method: &str,
                lr: f64,
                lr_u0: f64,
                beta1: f64,
                beta2: f64,
                eps: f64,
                clip: Option<f64>,
            ) -> PyResult<Vec<f64>> {
                let s = settings(method, lr, lr_u0, beta1, beta2, eps, clip)?;
                let net = &mut self.inner;
                py.detach(|| net.train(&batch.inner, n_updates, &s, Trainable::ALL))
                    .map_err(to_py)
            }

            /// `(u0 (S·n_ctx), history, loss)` of a recognition from `u0_init` (S, n_ctx) flattened.
            #[allow(clippy::too_many_arguments)]
            fn recognize<'py>(
                &self,
                py: Python<'py>,
                batch: &$batch,
                u0_init: PyReadonlyArray1<'_, $t>,
                n_iterations: usize,
                method: &str,
                lr: f64,
                beta1: f64,
                beta2: f64,
                eps: f64,
                clip: Option<f64>,
                infer_fast: bool,
                infer_slow: bool,
            ) -> PyResult<(Bound<'py, PyArray1<$t>>, Vec<f64>, f64)> {
                let s = settings(method, 0.0, lr, beta1, beta2, eps, clip)?;
                let init = slice(&u0_init)?.to_vec();
                let trainable = Trainable {
                    weights: false,
                    u0_fast: infer_fast,
                    u0_slow: infer_slow,
                };
                let net = &self.inner;
                let r = py
                    .detach(|| net.recognize(&batch.inner, init, n_iterations, &s, trainable))
                    .map_err(to_py)?;
                Ok((PyArray1::from_vec(py, r.u0), r.history, r.loss))
            }

            /// `(step, m_w, v_w, m_u0, v_u0)` of the optimiser (empty moments before any Adam step).
            #[allow(clippy::type_complexity)]
            fn optimizer_state<'py>(
                &self,
                py: Python<'py>,
            ) -> (
                u64,
                Bound<'py, PyArray1<$t>>,
                Bound<'py, PyArray1<$t>>,
                Bound<'py, PyArray1<$t>>,
                Bound<'py, PyArray1<$t>>,
            ) {
                let o = &self.inner.optimizer;
                (
                    o.step,
                    PyArray1::from_slice(py, &o.m_w),
                    PyArray1::from_slice(py, &o.v_w),
                    PyArray1::from_slice(py, &o.m_u0),
                    PyArray1::from_slice(py, &o.v_u0),
                )
            }

            fn set_optimizer_state(
                &mut self,
                step: u64,
                m_w: PyReadonlyArray1<'_, $t>,
                v_w: PyReadonlyArray1<'_, $t>,
                m_u0: PyReadonlyArray1<'_, $t>,
                v_u0: PyReadonlyArray1<'_, $t>,
            ) -> PyResult<()> {
                let p = &self.inner.params;
                let (nw, nu) = (p.weights.len(), p.u0.len());
                let (m_w, v_w, m_u0, v_u0) =
                    (slice(&m_w)?, slice(&v_w)?, slice(&m_u0)?, slice(&v_u0)?);
                let ok = |v: &[$t], n: usize| v.is_empty() || v.len() == n;
                if !(ok(m_w, nw) && ok(v_w, nw) && ok(m_u0, nu) && ok(v_u0, nu)) {
                    return Err(raise(
                        Kind::Shape,
                        "optimizer state does not match the network",
                    ));
                }
                let o = &mut self.inner.optimizer;
                o.step = step;
                o.m_w = m_w.to_vec();
                o.v_w = v_w.to_vec();
                o.m_u0 = m_u0.to_vec();
                o.v_u0 = v_u0.to_vec();
                Ok(())
            }
        }
    };
}

fn named<'py, T: numpy::Element>(
    py: Python<'py>,
    blocks: Vec<mtrnn::params::NamedBlock<T>>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, values, r, c) in blocks {
        d.set_item(name, (PyArray1::from_vec(py, values), (r, c)))?;
    }
    Ok(d)
}

bind!(NetworkF64, BatchF64, f64);
bind!(NetworkF32, BatchF32, f32);

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NetworkF64>()?;
    m.add_class::<NetworkF32>()?;
    m.add_class::<BatchF64>()?;
    m.add_class::<BatchF32>()?;
    Ok(())
}
