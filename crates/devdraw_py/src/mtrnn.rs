//! Bindings of the `mtrnn` core. Arrays cross as flat, C-contiguous numpy vectors with their
//! shapes beside them; `python/devdraw/mtrnn.py` does the reshaping. Settings cross as the
//! Python dataclasses themselves (`MTRNNConfig`, `devdraw.optim.OptimizerSettings`), read here
//! attribute by attribute into the core's checked types. One class per dtype (`NetworkF32`,
//! `NetworkF64`, `BatchF32`, `BatchF64`).
use crate::errors::{raise, Kind};
use crate::interrupt::Interrupt;
use mtrnn::{
    Batch, Config, Inferred, IoStart, Method, MtrnnError, Network, OptimizerSettings,
    OptimizerState, Preset, RecognitionSettings, StepState, Trainable,
};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, PoisonError};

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

/// Attribute `name` of a Python object, converted to `V` (a TypeError if it does not convert).
fn attr<'py, V: for<'a> FromPyObject<'a, 'py>>(o: &Bound<'py, PyAny>, name: &str) -> PyResult<V>
where
    for<'a> <V as FromPyObject<'a, 'py>>::Error: Into<PyErr>,
{
    o.getattr(name)?.extract::<V>().map_err(Into::into)
}

/// `mtrnn::Config` from a `devdraw.mtrnn.MTRNNConfig`.
fn config(c: &Bound<'_, PyAny>) -> PyResult<Config> {
    let preset: String = attr(c, "preset")?;
    Ok(Config {
        preset: Preset::from_name(&preset).map_err(to_py)?,
        n_io: attr(c, "n_io")?,
        n_fast: attr(c, "n_fast")?,
        n_slow: attr(c, "n_slow")?,
        tau_io: attr(c, "tau_io")?,
        tau_fast: attr(c, "tau_fast")?,
        tau_slow: attr(c, "tau_slow")?,
        use_bias: attr(c, "bias")?,
        io_start: IoStart::from_name(&attr::<String>(c, "io_start")?).map_err(to_py)?,
        io_input: attr(c, "io_input")?,
    })
}

/// `mtrnn::OptimizerSettings` from a `devdraw.optim.OptimizerSettings` (its `initial_state_lr`
/// is the core's `lr_u0`).
fn optimizer(o: &Bound<'_, PyAny>) -> PyResult<OptimizerSettings> {
    let name: String = attr(o, "method")?;
    let (beta1, beta2): (f64, f64) = attr(o, "betas")?;
    let method = Method::from_name(&name, beta1, beta2, attr(o, "eps")?).map_err(to_py)?;
    let (lr, lr_u0) = (attr(o, "lr")?, attr(o, "initial_state_lr")?);
    OptimizerSettings::new(method, lr, lr_u0, attr(o, "clip")?).map_err(to_py)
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
                self.inner.shape()
            }
        }

        /// An MTRNN (see `mtrnn::Network`) and the loss of every update it took. Both sit
        /// behind one lock, taken only with the GIL released: two threads using one network
        /// take turns, and the history always has one entry per update.
        #[pyclass(module = "devdraw._core", frozen)]
        pub struct $net {
            state: Mutex<Trained<$t>>,
            /// The thread holding `state` (0: none), to refuse re-entry from that same thread
            /// (a signal handler run during a core call) instead of deadlocking on the lock.
            owner: AtomicU64,
        }

        impl $net {
            /// Runs `f` on the network with the GIL released and the lock held; a
            /// `ConfigError` if this thread already holds it.
            fn with<R: Send>(
                &self,
                py: Python<'_>,
                f: impl FnOnce(&mut Trained<$t>) -> R + Send,
            ) -> PyResult<R> {
                let me = thread_token();
                if self.owner.load(Ordering::Acquire) == me {
                    return Err(raise(Kind::Config, BUSY));
                }
                Ok(py.detach(|| {
                    let mut state = self.state.lock().unwrap_or_else(PoisonError::into_inner);
                    self.owner.store(me, Ordering::Release);
                    let r = f(&mut state);
                    self.owner.store(0, Ordering::Release);
                    r
                }))
            }
        }

        #[pymethods]
        impl $net {
            /// `config` is a `devdraw.mtrnn.MTRNNConfig`.
            #[new]
            fn new(
                py: Python<'_>,
                config: &Bound<'_, PyAny>,
                n_seq: usize,
                seed: u64,
                n_threads: usize,
            ) -> PyResult<Self> {
                let config = self::config(config)?;
                let net = py
                    .detach(|| Network::new(config, n_seq, seed, n_threads))
                    .map_err(to_py)?;
                Ok(Self {
                    state: Mutex::new(Trained {
                        net,
                        history: Vec::new(),
                    }),
                    owner: AtomicU64::new(0),
                })
            }

            #[getter]
            fn n_sequences(&self, py: Python<'_>) -> PyResult<usize> {
                self.with(py, |t| t.net.n_seq())
            }

            #[getter]
            fn n_threads(&self, py: Python<'_>) -> PyResult<usize> {
                self.with(py, |t| t.net.n_threads())
            }

            #[setter]
            fn set_n_threads(&self, py: Python<'_>, n: usize) -> PyResult<()> {
                self.with(py, |t| t.net.set_n_threads(n))?.map_err(to_py)
            }

            /// Optimiser updates taken so far.
            #[getter]
            fn n_updates(&self, py: Python<'_>) -> PyResult<u64> {
                self.with(py, |t| t.net.n_updates())
            }

            /// The loss before each update taken so far (one entry per update).
            #[getter]
            fn history<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
                Ok(PyArray1::from_vec(
                    py,
                    self.with(py, |t| t.history.clone())?,
                ))
            }

            /// Replaces the history (when loading a saved network).
            #[setter]
            fn set_history(
                &self,
                py: Python<'_>,
                history: PyReadonlyArray1<'_, f64>,
            ) -> PyResult<()> {
                let h = slice(&history)?.to_vec();
                self.with(py, |t| t.history = h)
            }

            /// Canonical parameter names of this preset.
            fn names(&self, py: Python<'_>) -> PyResult<Vec<&'static str>> {
                self.with(py, |t| t.net.params().names())
            }

            /// `{name: (flat row-major values, (nrows, ncols))}` of every parameter.
            fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                let blocks = self.with(py, |t| {
                    let p = t.net.params();
                    p.split_named(p.weights(), p.u0())
                })?;
                named(py, blocks.map_err(to_py)?)
            }

            /// Overwrites one parameter from flat row-major values of its exact shape.
            fn set(
                &self,
                py: Python<'_>,
                name: &str,
                values: PyReadonlyArray1<'_, $t>,
                shape: (usize, usize),
            ) -> PyResult<()> {
                let values = slice(&values)?;
                self.with(py, |t| t.net.set_param(name, values, shape.0, shape.1))?
                    .map_err(to_py)
            }

            /// Replaces the initial-state table: `u0` is (S, n_fast + n_slow) flattened.
            fn set_initial_states(
                &self,
                py: Python<'_>,
                u0: PyReadonlyArray1<'_, $t>,
                n_seq: usize,
            ) -> PyResult<()> {
                let u0 = slice(&u0)?.to_vec();
                self.with(py, |t| t.net.set_initial_states(u0, n_seq))?
                    .map_err(to_py)
            }

            /// `(loss, {name: (values, shape)})`.
            fn loss_and_gradients<'py>(
                &self,
                py: Python<'py>,
                batch: &$batch,
            ) -> PyResult<(f64, Bound<'py, PyDict>)> {
                let (loss, blocks) = self
                    .with(py, |t| {
                        let g = t.net.loss_and_gradients(&batch.inner)?;
                        let blocks = t.net.params().split_named(&g.weights, &g.u0)?;
                        Ok((g.loss, blocks))
                    })?
                    .map_err(to_py)?;
                Ok((loss, named(py, blocks)?))
            }

            /// `(loss, outputs, fast, slow)` flat (S, T, ·); `u0` optional (S, n_ctx) flattened.
            #[pyo3(signature = (batch, u0=None))]
            fn forward<'py>(
                &self,
                py: Python<'py>,
                batch: &$batch,
                u0: Option<PyReadonlyArray1<'_, $t>>,
            ) -> PyResult<(
                f64,
                Bound<'py, PyArray1<$t>>,
                Bound<'py, PyArray1<$t>>,
                Bound<'py, PyArray1<$t>>,
                Bound<'py, PyArray1<$t>>,
            )> {
                let u0 = match &u0 {
                    Some(u) => Some(slice(u)?.to_vec()),
                    None => None,
                };
                let out = self
                    .with(py, |t| t.net.forward(&batch.inner, u0))?
                    .map_err(to_py)?;
                Ok((
                    out.loss,
                    PyArray1::from_vec(py, out.outputs),
                    PyArray1::from_vec(py, out.fast),
                    PyArray1::from_vec(py, out.slow),
                    PyArray1::from_vec(py, out.state),
                ))
            }

            /// `(loss, {name: (values, shape)}, grad_x)`: the gradients of `own` × the loss +
            /// Σ `upstream` ⊙ y (`upstream` flat (S, T, n) or None), `grad_x` flat (S, T, n).
            #[pyo3(signature = (batch, u0, own, upstream))]
            fn vjp<'py>(
                &self,
                py: Python<'py>,
                batch: &$batch,
                u0: Option<PyReadonlyArray1<'_, $t>>,
                own: $t,
                upstream: Option<PyReadonlyArray1<'_, $t>>,
            ) -> PyResult<(f64, Bound<'py, PyDict>, Bound<'py, PyArray1<$t>>)> {
                let u0 = match &u0 {
                    Some(u) => Some(slice(u)?.to_vec()),
                    None => None,
                };
                let up = match &upstream {
                    Some(g) => Some(slice(g)?),
                    None => None,
                };
                let (loss, blocks, gx) = self
                    .with(py, |t| {
                        let v = t.net.vjp(&batch.inner, u0, own, up)?;
                        let n = batch.inner.shape().0;
                        let blocks = if n == t.net.n_seq() {
                            t.net.params().split_named(&v.weights, &v.u0)?
                        } else {
                            // Given initial states for another number of sequences.
                            let p = t.net.params().with_u0(vec![0.0; v.u0.len()], n)?;
                            p.split_named(&v.weights, &v.u0)?
                        };
                        Ok((v.loss, blocks, v.x))
                    })?
                    .map_err(to_py)?;
                Ok((loss, named(py, blocks)?, PyArray1::from_vec(py, gx)))
            }

            /// `(u, y)` flat, (S, n_rec) and (S, n): the state at t = 0 of a step-by-step run
            /// (`frame` one frame per sequence, read by the observed io start only).
            #[pyo3(signature = (frame, u0=None))]
            fn start<'py>(
                &self,
                py: Python<'py>,
                frame: &$batch,
                u0: Option<PyReadonlyArray1<'_, $t>>,
            ) -> PyResult<(Bound<'py, PyArray1<$t>>, Bound<'py, PyArray1<$t>>)> {
                let u0 = match &u0 {
                    Some(u) => Some(slice(u)?.to_vec()),
                    None => None,
                };
                let st = self
                    .with(py, |t| t.net.start(&frame.inner, u0))?
                    .map_err(to_py)?;
                Ok((PyArray1::from_vec(py, st.u), PyArray1::from_vec(py, st.y)))
            }

            /// `(u, y)` after one step from the state `(u, y)` at `t`, fed `frame`.
            fn step<'py>(
                &self,
                py: Python<'py>,
                u: PyReadonlyArray1<'_, $t>,
                y: PyReadonlyArray1<'_, $t>,
                t: u64,
                frame: &$batch,
            ) -> PyResult<(Bound<'py, PyArray1<$t>>, Bound<'py, PyArray1<$t>>)> {
                let mut st = StepState {
                    u: slice(&u)?.to_vec(),
                    y: slice(&y)?.to_vec(),
                    t,
                };
                let st = self
                    .with(py, |n| n.net.step(&mut st, &frame.inner).map(|_| st))?
                    .map_err(to_py)?;
                Ok((PyArray1::from_vec(py, st.u), PyArray1::from_vec(py, st.y)))
            }

            /// Takes `n_updates` steps with `optimizer` (a `devdraw.optim.OptimizerSettings`);
            /// returns the loss before each. Every update's loss joins the history as it is
            /// taken, so a divergence or a Ctrl-C (checked between updates: the pending
            /// `KeyboardInterrupt` is raised here) leaves the history matching the updates.
            /// With `shared_initial_state` every sequence starts from one initial state, trained
            /// as one parameter (it starts at the sequences' mean).
            #[pyo3(signature = (batch, n_updates, optimizer, shared_initial_state=false))]
            fn train(
                &self,
                py: Python<'_>,
                batch: &$batch,
                n_updates: usize,
                optimizer: &Bound<'_, PyAny>,
                shared_initial_state: bool,
            ) -> PyResult<Vec<f64>> {
                let s = self::optimizer(optimizer)?;
                let mut interrupt = Interrupt::new();
                let r = self.with(py, |t| {
                    let start = t.history.len();
                    let r = t.net.train_with(
                        &batch.inner,
                        n_updates,
                        &s,
                        Trainable {
                            shared_u0: shared_initial_state,
                            ..Trainable::ALL
                        },
                        &mut t.history,
                        || interrupt.pending(),
                    );
                    r.map(|_| t.history[start..].to_vec())
                })?;
                interrupt.raise()?;
                r.map_err(to_py)
            }

            /// `(u0 (S·n_ctx), history, loss)` of a recognition from `u0_init` (S, n_ctx)
            /// flattened: `n_iterations` updates by `optimizer` (an `OptimizerSettings`) of the
            /// initial states named by `infer` (`"both"` or `"slow"`). Ctrl-C is checked
            /// between iterations.
            fn recognize<'py>(
                &self,
                py: Python<'py>,
                batch: &$batch,
                u0_init: PyReadonlyArray1<'_, $t>,
                optimizer: &Bound<'_, PyAny>,
                n_iterations: usize,
                infer: &str,
            ) -> PyResult<(Bound<'py, PyArray1<$t>>, Vec<f64>, f64)> {
                let inferred = Inferred::from_name(infer).map_err(to_py)?;
                let s =
                    RecognitionSettings::new(self::optimizer(optimizer)?, n_iterations, inferred);
                let init = slice(&u0_init)?.to_vec();
                let mut interrupt = Interrupt::new();
                let r = self.with(py, |t| {
                    t.net
                        .recognize_with(&batch.inner, init, &s, || interrupt.pending())
                })?;
                interrupt.raise()?;
                match r.map_err(to_py)? {
                    Some(r) => Ok((PyArray1::from_vec(py, r.u0), r.history, r.loss)),
                    None => Err(raise(
                        Kind::Config,
                        "recognition stopped before it finished",
                    )),
                }
            }

            /// `(step, m_w, v_w, m_u0, v_u0)` of the optimiser (empty moments before any Adam step).
            #[allow(clippy::type_complexity)] // the tuple is the Python return value, spelled out
            fn optimizer_state<'py>(
                &self,
                py: Python<'py>,
            ) -> PyResult<(
                u64,
                Bound<'py, PyArray1<$t>>,
                Bound<'py, PyArray1<$t>>,
                Bound<'py, PyArray1<$t>>,
                Bound<'py, PyArray1<$t>>,
            )> {
                let o = self.with(py, |t| t.net.optimizer().clone())?;
                Ok((
                    o.step(),
                    PyArray1::from_slice(py, o.m_w()),
                    PyArray1::from_slice(py, o.v_w()),
                    PyArray1::from_slice(py, o.m_u0()),
                    PyArray1::from_slice(py, o.v_u0()),
                ))
            }

            fn set_optimizer_state(
                &self,
                py: Python<'_>,
                step: u64,
                m_w: PyReadonlyArray1<'_, $t>,
                v_w: PyReadonlyArray1<'_, $t>,
                m_u0: PyReadonlyArray1<'_, $t>,
                v_u0: PyReadonlyArray1<'_, $t>,
            ) -> PyResult<()> {
                let state = OptimizerState::from_parts(
                    step,
                    slice(&m_w)?.to_vec(),
                    slice(&v_w)?.to_vec(),
                    slice(&m_u0)?.to_vec(),
                    slice(&v_u0)?.to_vec(),
                )
                .map_err(to_py)?;
                self.with(py, |t| t.net.set_optimizer_state(state))?
                    .map_err(to_py)
            }
        }
    };
}

const BUSY: &str =
    "this network is in use by a core call of this same thread (a signal handler cannot use \
                    the network it interrupted); use it after the call returns";

/// A small number naming the calling thread (never 0).
fn thread_token() -> u64 {
    static NEXT: AtomicU64 = AtomicU64::new(1);
    thread_local!(static TOKEN: u64 = NEXT.fetch_add(1, Ordering::Relaxed));
    TOKEN.with(|t| *t)
}

/// A network with the loss of each update it took.
pub struct Trained<T> {
    net: Network<T>,
    history: Vec<f64>,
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
