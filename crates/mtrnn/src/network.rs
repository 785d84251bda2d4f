//! The network: parameters, optimiser state and reusable buffers, with the operations of
//! paper 1 (training, recognition, generation/association) and paper 2 (seq2seq training).

use std::borrow::Cow;

use crate::config::{Config, Layout};
use crate::data::Batch;
use crate::engine::{start_chunk, step_chunk, Chunk, StepCols, Upstream};
use crate::error::{MtrnnError, Result};
use crate::optim::{OptimizerSettings, OptimizerState, RecognitionSettings, Trainable};
use crate::params::Params;
use crate::real::Real;
use crate::size::{checked_len, zeros};

/// Loss and gradients of a batch, laid out like [`Params`].
#[derive(Debug, Clone, PartialEq)]
pub struct Gradients<T> {
    /// docs/mtrnn.md's masked loss.
    pub loss: f64,
    /// ∂L/∂weights (zero in unconnected blocks).
    pub weights: Vec<T>,
    /// ∂L/∂u0, n_ctx × S column-major.
    pub u0: Vec<T>,
}

/// What a forward pass produced, sequence-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Outputs<T> {
    /// Loss of the outputs against the batch (observed targets only; 0 when nothing observed).
    pub loss: f64,
    /// y_t for t = 0…T−1, shape (S, T, n_io).
    pub outputs: Vec<T>,
    /// c_fast(t), shape (S, T, n_fast).
    pub fast: Vec<T>,
    /// c_slow(t), shape (S, T, n_slow).
    pub slow: Vec<T>,
    /// The internal states u(T−1) of every leaky row (io rows first in `drawing`), n_rec × S
    /// column-major: with the last output, the [`StepState`] to go on from.
    pub state: Vec<T>,
}

/// A step-by-step run of S sequences ([`Network::start`], [`Network::step`]).
#[derive(Debug, Clone, PartialEq)]
pub struct StepState<T> {
    /// u(t) of every leaky row (io rows first in `drawing`), n_rec × S column-major.
    pub u: Vec<T>,
    /// The output y_t, n_io × S column-major.
    pub y: Vec<T>,
    /// t: the index of the last output (0 after [`Network::start`]).
    pub t: u64,
}

/// The gradients of `own` × the masked loss + Σ upstream ⊙ y ([`Network::vjp`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Vjp<T> {
    /// The masked loss of the outputs (0 when nothing is observed).
    pub loss: f64,
    /// With respect to the weights (zero in unconnected blocks), laid out like [`Params`].
    pub weights: Vec<T>,
    /// With respect to the initial states, n_ctx × S column-major.
    pub u0: Vec<T>,
    /// With respect to the frames x, sequence-major (S, T, n_io).
    pub x: Vec<T>,
}

/// Result of a recognition.
#[derive(Debug, Clone, PartialEq)]
pub struct Recognition<T> {
    /// Recognised initial states, n_ctx × S column-major.
    pub u0: Vec<T>,
    /// Loss before each iteration.
    pub history: Vec<f64>,
    /// Loss at the recognised states.
    pub loss: f64,
}

/// What a backward pass writes besides the chunks' weight gradients (when `weights`): ∂/∂u0
/// (n_ctx × S) and, when given, ∂/∂x (S, T, n_io), of what `up` differentiates.
struct Back<'a, T> {
    u0: &'a mut [T],
    x: Option<&'a mut [T]>,
    weights: bool,
    up: Upstream<'a, T>,
}

/// The sequences `(s0, s)` of each chunk when S sequences are split between `n_threads`: at
/// most `n_threads` chunks of at least two sequences.
fn chunk_shapes(n_seq: usize, n_threads: usize) -> Vec<(usize, usize)> {
    let n_chunks = n_threads.clamp(1, (n_seq / 2).max(1));
    let (base, extra) = (n_seq / n_chunks, n_seq % n_chunks);
    let mut shapes = Vec::with_capacity(n_chunks);
    let mut s0 = 0;
    for k in 0..n_chunks {
        let s = base + usize::from(k < extra);
        shapes.push((s0, s));
        s0 += s;
    }
    shapes
}

/// Reusable per-thread buffers: one chunk of sequences per thread.
#[derive(Debug, Clone, Default)]
struct Workspace<T> {
    chunks: Vec<Chunk<T>>,
}

impl<T: Real> Workspace<T> {
    /// Splits S sequences into at most `n_threads` chunks of at least two sequences and makes
    /// sure each chunk's buffers fit (reallocating only when the shape changed).
    fn prepare(
        &mut self,
        lay: &Layout,
        n_seq: usize,
        n_steps: usize,
        n_threads: usize,
    ) -> Result<()> {
        let shapes = chunk_shapes(n_seq, n_threads);
        let fits =
            self.chunks.len() == shapes.len()
                && self.chunks.iter().zip(&shapes).all(|(c, &(s0, s))| {
                    c.fits(s0, s, n_steps) && c.grad_w.len() == lay.n_weights()
                });
        if !fits {
            self.chunks = Vec::new(); // the old buffers go before the new ones are allocated
            self.chunks = shapes
                .into_iter()
                .map(|(s0, s)| Chunk::new(lay, s0, s, n_steps))
                .collect::<Result<_>>()?;
        }
        Ok(())
    }

    /// Runs forward, and backward when `back` is given, on every chunk in parallel.
    /// Returns the loss; per-chunk weight gradients stay in the chunks. Fails only when the
    /// buffers cannot be allocated.
    fn run(
        &mut self,
        p: &Params<T>,
        batch: &Batch<T>,
        n_threads: usize,
        back: Option<Back<'_, T>>,
    ) -> Result<f64> {
        self.prepare(&p.layout, batch.n_seq, batch.n_steps, n_threads)?;
        let n_ctx = p.layout.n_ctx;
        let per_x = batch.n_steps * batch.n_dim;
        type Part<'b, T> = Option<(&'b mut [T], Option<&'b mut [T]>)>;
        let mut parts: Vec<Part<'_, T>> = Vec::with_capacity(self.chunks.len());
        let (weights, up) = match &back {
            Some(b) => (b.weights, b.up),
            None => (false, Upstream::loss()),
        };
        match back {
            Some(Back { u0, x, .. }) => {
                let (mut rest, mut rest_x) = (u0, x);
                for c in &self.chunks {
                    let (head, tail) = rest.split_at_mut(c.s * n_ctx);
                    rest = tail;
                    let head_x = match rest_x.take() {
                        Some(rx) => {
                            let (h, t) = rx.split_at_mut(c.s * per_x);
                            rest_x = Some(t);
                            Some(h)
                        }
                        None => None,
                    };
                    parts.push(Some((head, head_x)));
                }
            }
            None => parts.resize_with(self.chunks.len(), || None),
        }
        let work = |chunk: &mut Chunk<T>, part: Part<'_, T>| {
            chunk.forward(p, batch, part.is_some());
            if let Some((gu0, gx)) = part {
                chunk.backward(p, batch, gu0, weights, &up, gx);
            }
        };
        if self.chunks.len() == 1 {
            work(&mut self.chunks[0], parts.pop().flatten());
        } else {
            std::thread::scope(|scope| {
                for (chunk, part) in self.chunks.iter_mut().zip(parts) {
                    let work = &work;
                    scope.spawn(move || work(chunk, part));
                }
            });
        }
        Ok(self.chunks.iter().map(|c| c.loss).sum())
    }

    /// Sums the chunks' weight gradients into `out`.
    fn sum_weight_grads(&self, out: &mut [T]) {
        out.fill(T::zero());
        for c in &self.chunks {
            for (o, g) in out.iter_mut().zip(&c.grad_w) {
                *o += *g;
            }
        }
    }
}

/// An MTRNN with its per-sequence initial states, optimiser state and buffers. Its fields are
/// private: parameters change only through checked setters and the optimiser, so they stay
/// finite, shaped like the layout, and the optimiser's moments always fit them.
#[derive(Debug, Clone)]
pub struct Network<T> {
    params: Params<T>,
    optimizer: OptimizerState<T>,
    n_threads: usize,
    workspace: Workspace<T>,
}

impl<T: Real> Network<T> {
    /// A freshly initialised network with `n_seq` initial states (see [`Params::init`]) that
    /// splits batches between `n_threads` ≥ 1 threads.
    pub fn new(config: Config, n_seq: usize, seed: u64, n_threads: usize) -> Result<Self> {
        Self::from_params(Params::init(Layout::new(config)?, n_seq, seed)?, n_threads)
    }

    /// Wraps existing parameters, with a fresh optimiser.
    pub fn from_params(params: Params<T>, n_threads: usize) -> Result<Self> {
        check_threads(n_threads)?;
        Ok(Network {
            params,
            optimizer: OptimizerState::default(),
            n_threads,
            workspace: Workspace::default(),
        })
    }

    /// The layout of this network.
    pub fn layout(&self) -> &Layout {
        self.params.layout()
    }

    /// Weights and initial states.
    pub fn params(&self) -> &Params<T> {
        &self.params
    }

    /// The optimiser's step count and moments (kept across training calls, so training resumes).
    pub fn optimizer(&self) -> &OptimizerState<T> {
        &self.optimizer
    }

    /// Optimiser updates taken so far.
    pub fn n_updates(&self) -> u64 {
        self.optimizer.step()
    }

    /// Number of sequences (initial states).
    pub fn n_seq(&self) -> usize {
        self.params.n_seq()
    }

    /// Threads a batch is split between.
    pub fn n_threads(&self) -> usize {
        self.n_threads
    }

    /// Sets the number of threads (≥ 1; results are deterministic for a given count).
    pub fn set_n_threads(&mut self, n_threads: usize) -> Result<()> {
        check_threads(n_threads)?;
        self.n_threads = n_threads;
        Ok(())
    }

    /// Overwrites one named parameter (see [`Params::set`]); the optimiser's moments are kept.
    pub fn set_param(
        &mut self,
        name: &str,
        values: &[T],
        nrows: usize,
        ncols: usize,
    ) -> Result<()> {
        self.params.set(name, values, nrows, ncols)
    }

    /// Restores a saved optimiser state. Its moments must be empty or fit this network's
    /// weights and initial states ([`MtrnnError::Shape`] otherwise).
    pub fn set_optimizer_state(&mut self, state: OptimizerState<T>) -> Result<()> {
        if !state.fits(self.params.weights().len(), self.params.u0().len()) {
            return Err(MtrnnError::Shape(format!(
                "optimizer state does not match the network ({} weights, {} initial-state values)",
                self.params.weights().len(),
                self.params.u0().len()
            )));
        }
        self.optimizer = state;
        Ok(())
    }

    /// Replaces the initial-state table (any number of sequences) and resets the optimiser,
    /// whose moments belonged to the old table.
    pub fn set_initial_states(&mut self, u0: Vec<T>, n_seq: usize) -> Result<()> {
        self.params = self.params.with_u0(u0, n_seq)?;
        self.optimizer = OptimizerState::default();
        Ok(())
    }

    fn check_batch(&self, batch: &Batch<T>, n_seq: usize) -> Result<()> {
        let lay = self.layout();
        if batch.n_dim != lay.n_x {
            return Err(MtrnnError::Shape(format!(
                "frames have {} dimensions but the network has {} io units",
                batch.n_dim, lay.n_x
            )));
        }
        if batch.n_seq != n_seq {
            return Err(MtrnnError::Shape(format!(
                "the batch has {} sequences but there are {n_seq} initial states",
                batch.n_seq
            )));
        }
        Ok(())
    }

    fn check_loss_batch(&self, batch: &Batch<T>, n_seq: usize) -> Result<()> {
        self.check_batch(batch, n_seq)?;
        if batch.n_steps < 2 {
            return Err(MtrnnError::Shape(
                "a loss needs sequences of at least 2 steps (y_1 predicts x_1)".into(),
            ));
        }
        if !batch.observes_anything() {
            return Err(MtrnnError::Config(
                "the mask observes no target in frames 1…T−1: nothing to learn from".into(),
            ));
        }
        Ok(())
    }

    /// The loss and its gradient with respect to every parameter (exact BPTT).
    pub fn loss_and_gradients(&mut self, batch: &Batch<T>) -> Result<Gradients<T>> {
        self.check_loss_batch(batch, self.params.n_seq())?;
        gradients(
            &self.params,
            batch,
            &mut self.workspace,
            self.n_threads,
            true,
        )
    }

    /// Runs the network over a batch from its own initial states (`u0 = None`) or from
    /// given ones (n_ctx × S column-major). With a mask of zeros this is free generation; with
    /// some channels observed it is association.
    pub fn forward(&mut self, batch: &Batch<T>, u0: Option<Vec<T>>) -> Result<Outputs<T>> {
        let p = with_given_u0(&self.params, u0, batch.n_seq)?;
        let p = &*p;
        self.check_batch(batch, p.n_seq())?;
        let loss = self.workspace.run(p, batch, self.n_threads, None)?;
        let lay = &p.layout;
        let (s, t) = (batch.n_seq, batch.n_steps);
        let buffer =
            |what: &str, n: usize| checked_len(what, &[s, t, n]).and_then(|n| zeros(what, n));
        let mut out = Outputs {
            loss,
            outputs: buffer("the outputs", lay.n_x)?,
            fast: buffer("the fast states", lay.config.n_fast)?,
            slow: buffer("the slow states", lay.config.n_slow)?,
            state: checked_len("the final states", &[s, lay.n_rec])
                .and_then(|n| zeros("the final states", n))?,
        };
        for c in &self.workspace.chunks {
            c.write_outputs(lay, &mut out.outputs, &mut out.fast, &mut out.slow);
            c.write_state(lay, &mut out.state);
        }
        Ok(out)
    }

    /// The gradients of `own` × the masked loss + Σ `upstream` ⊙ y (a vector-Jacobian product:
    /// `upstream` the gradient of some outer objective with respect to the outputs, sequence-major
    /// (S, T, n_io), or `None` for 0), from the network's own initial states or given ones
    /// (n_ctx × S), with respect to the weights, the initial states and the frames x. The
    /// frames enter twice, as targets and through the inputs x̃ (and, `IoStart::Observed`,
    /// through u_io(0)); every path is differentiated exactly.
    pub fn vjp(
        &mut self,
        batch: &Batch<T>,
        u0: Option<Vec<T>>,
        own: T,
        upstream: Option<&[T]>,
    ) -> Result<Vjp<T>> {
        let p = with_given_u0(&self.params, u0, batch.n_seq)?;
        let p = &*p;
        self.check_batch(batch, p.n_seq())?;
        if !own.is_finite() {
            return Err(MtrnnError::NonFinite(
                "the loss's weight is not finite".into(),
            ));
        }
        let n = checked_len(
            "the frames' gradient",
            &[batch.n_seq, batch.n_steps, batch.n_dim],
        )?;
        if let Some(g) = upstream {
            if g.len() != n {
                return Err(MtrnnError::Shape(format!(
                    "the upstream gradient has {} values for outputs of {n}",
                    g.len()
                )));
            }
            if g.iter().any(|v| !v.is_finite()) {
                return Err(MtrnnError::NonFinite(
                    "the upstream gradient holds NaN or infinite values".into(),
                ));
            }
        }
        let mut grad_u0 = zeros("the initial states' gradient", p.u0.len())?;
        let mut grad_x = zeros("the frames' gradient", n)?;
        let back = Back {
            u0: &mut grad_u0,
            x: Some(&mut grad_x),
            weights: true,
            up: Upstream { own, ext: upstream },
        };
        let loss = self.workspace.run(p, batch, self.n_threads, Some(back))?;
        let mut weights = zeros("the weights' gradient", p.weights.len())?;
        self.workspace.sum_weight_grads(&mut weights);
        Ok(Vjp {
            loss,
            weights,
            u0: grad_u0,
            x: grad_x,
        })
    }

    /// The state at t = 0 of a step-by-step run from the network's own initial states or
    /// given ones (n_ctx × S), with y_0. `frame0` (a batch of one frame) is read only by
    /// `IoStart::Observed` (u_io(0) = logit(x_0) where observed); the number of sequences is
    /// the batch's.
    pub fn start(&self, frame0: &Batch<T>, u0: Option<Vec<T>>) -> Result<StepState<T>> {
        let p = with_given_u0(&self.params, u0, frame0.n_seq)?;
        let p = &*p;
        self.check_batch(frame0, p.n_seq())?;
        let lay = &p.layout;
        let s = frame0.n_seq;
        let mut st = StepState {
            u: zeros(
                "the internal states",
                checked_len("the internal states", &[s, lay.n_rec])?,
            )?,
            y: zeros("the outputs", checked_len("the outputs", &[s, lay.n_x])?)?,
            t: 0,
        };
        self.each_chunk(&mut st, |s0, cols| start_chunk(p, frame0, s0, cols));
        Ok(st)
    }

    /// One step of a step-by-step run: the input x̃_t is mixed from `frame` (a batch of one
    /// frame, its mask and closed-loop ratio; at t = 0 the fraction is the mask alone, as in
    /// [`Network::forward`]) and y_t; the state moves to t + 1 with y_{t+1}. A whole-sequence
    /// [`Network::forward`] over the same frames, with the same thread count, gives the same
    /// bytes.
    pub fn step(&self, state: &mut StepState<T>, frame: &Batch<T>) -> Result<()> {
        let lay = self.layout();
        self.check_batch(frame, frame.n_seq)?;
        if frame.n_steps != 1 {
            return Err(MtrnnError::Shape(format!(
                "a step takes one frame per sequence, got {}",
                frame.n_steps
            )));
        }
        let s = frame.n_seq;
        if state.u.len() != s * lay.n_rec || state.y.len() != s * lay.n_x {
            return Err(MtrnnError::Shape(format!(
                "the state holds {} internal values and {} outputs; {s} sequences need {} and {}",
                state.u.len(),
                state.y.len(),
                s * lay.n_rec,
                s * lay.n_x
            )));
        }
        if state.u.iter().chain(&state.y).any(|v| !v.is_finite()) {
            return Err(MtrnnError::NonFinite(
                "the state holds NaN or infinite values".into(),
            ));
        }
        let first = state.t == 0;
        let p = &self.params;
        self.each_chunk(state, |s0, cols| step_chunk(p, frame, s0, first, cols));
        state.t += 1;
        Ok(())
    }

    /// Runs `f` on the columns of each chunk of sequences, split as a batch of the state's size
    /// is split between this network's threads (so a step has a whole-sequence pass's shapes).
    fn each_chunk(&self, st: &mut StepState<T>, mut f: impl FnMut(usize, StepCols<'_, T>)) {
        let lay = self.layout();
        let s = st.y.len() / lay.n_x.max(1);
        let (mut u, mut y) = (&mut st.u[..], &mut st.y[..]);
        for (s0, n) in chunk_shapes(s, self.n_threads) {
            let (hu, tu) = std::mem::take(&mut u).split_at_mut(n * lay.n_rec);
            let (hy, ty) = std::mem::take(&mut y).split_at_mut(n * lay.n_x);
            f(s0, StepCols { u: hu, y: hy });
            (u, y) = (tu, ty);
        }
    }

    /// Takes `n_updates` optimisation steps on `batch` (one per full pass over all sequences),
    /// returning the loss before each. Stops with [`MtrnnError::Diverged`], parameters left as
    /// they were before the failing step, if a loss or gradient is not finite.
    pub fn train(
        &mut self,
        batch: &Batch<T>,
        n_updates: usize,
        settings: &OptimizerSettings,
        trainable: Trainable,
    ) -> Result<Vec<f64>> {
        let mut losses = Vec::with_capacity(n_updates.min(1 << 16));
        self.train_with(batch, n_updates, settings, trainable, &mut losses, || false)?;
        Ok(losses)
    }

    /// [`train`](Self::train) that pushes each update's loss onto `losses` as it is taken (so
    /// after an error or a stop `losses` holds exactly the updates applied) and asks `stop`
    /// before every update whether to end early. Returns the number of updates taken.
    pub fn train_with(
        &mut self,
        batch: &Batch<T>,
        n_updates: usize,
        settings: &OptimizerSettings,
        trainable: Trainable,
        losses: &mut Vec<f64>,
        mut stop: impl FnMut() -> bool,
    ) -> Result<usize> {
        self.check_loss_batch(batch, self.params.n_seq())?;
        let n_ctx = self.params.layout().n_ctx;
        let shared = trainable.shared_u0 && self.params.n_seq() > 1;
        if shared {
            share_mean(n_ctx, &mut self.params.u0);
        }
        for k in 0..n_updates {
            if stop() {
                return Ok(k);
            }
            let mut g = gradients(
                &self.params,
                batch,
                &mut self.workspace,
                self.n_threads,
                trainable.weights,
            )?;
            check_finite(&g, self.optimizer.step() + 1, k)?;
            mask_groups(self.params.layout(), &mut g, trainable);
            if shared {
                // the shared state's gradient in the first column, none in the others, so the
                // clipping norm and Adam's moments see the one parameter once
                sum_into_first(n_ctx, &mut g.u0);
            }
            let Params { weights, u0, .. } = &mut self.params;
            self.optimizer
                .apply(settings, weights, u0, &mut g.weights, &mut g.u0)?;
            if shared {
                copy_first(n_ctx, u0);
            }
            losses.push(g.loss);
        }
        Ok(n_updates)
    }

    /// Recognition (paper 1): with the weights frozen, finds initial states that make the
    /// network reproduce the observed parts of `batch`, starting from `u0_init` (n_ctx × S):
    /// `settings.n_iterations()` updates of the inferred states by `settings.optimizer()` (at
    /// its `lr_u0`), with an optimiser state of their own, so Adam's moments persist across the
    /// iterations but never touch the network's.
    pub fn recognize(
        &self,
        batch: &Batch<T>,
        u0_init: Vec<T>,
        settings: &RecognitionSettings,
    ) -> Result<Recognition<T>> {
        let r = self.recognize_with(batch, u0_init, settings, || false)?;
        r.ok_or_else(|| MtrnnError::Config("recognition stopped".into()))
    }

    /// [`recognize`](Self::recognize) that asks `stop` before every iteration whether to end
    /// early (`Ok(None)`: nothing recognised, the network untouched either way).
    pub fn recognize_with(
        &self,
        batch: &Batch<T>,
        u0_init: Vec<T>,
        settings: &RecognitionSettings,
        mut stop: impl FnMut() -> bool,
    ) -> Result<Option<Recognition<T>>> {
        let mut params = self.params.with_u0(u0_init, batch.n_seq())?;
        self.check_loss_batch(batch, params.n_seq())?;
        let trainable = settings.inferred().trainable();
        let n_iterations = settings.n_iterations();
        let mut ws = Workspace::default();
        let mut state = OptimizerState::default();
        let mut history = Vec::with_capacity(n_iterations.min(1 << 16));
        let mut no_weights: Vec<T> = Vec::new();
        let mut no_grad: Vec<T> = Vec::new();
        for k in 0..n_iterations {
            if stop() {
                return Ok(None);
            }
            let mut g = gradients(&params, batch, &mut ws, self.n_threads, false)?;
            check_finite(&g, k as u64 + 1, k)?;
            mask_groups(params.layout(), &mut g, trainable);
            state.apply(
                settings.optimizer(),
                &mut no_weights,
                &mut params.u0,
                &mut no_grad,
                &mut g.u0,
            )?;
            history.push(g.loss);
        }
        let loss = ws.run(&params, batch, self.n_threads, None)?;
        Ok(Some(Recognition {
            u0: params.u0,
            history,
            loss,
        }))
    }
}

/// The most threads a batch is split between.
const MAX_THREADS: usize = 1024;

/// `params` itself, or a copy with the given initial states (n_ctx × n_seq) in place of its own.
fn with_given_u0<T: Real>(
    params: &Params<T>,
    u0: Option<Vec<T>>,
    n_seq: usize,
) -> Result<Cow<'_, Params<T>>> {
    Ok(match u0 {
        Some(u0) => Cow::Owned(params.with_u0(u0, n_seq)?),
        None => Cow::Borrowed(params),
    })
}

fn check_threads(n_threads: usize) -> Result<()> {
    if n_threads == 0 || n_threads > MAX_THREADS {
        return Err(MtrnnError::Config(format!(
            "n_threads must be from 1 to {MAX_THREADS}, got {n_threads}"
        )));
    }
    Ok(())
}

fn gradients<T: Real>(
    p: &Params<T>,
    batch: &Batch<T>,
    ws: &mut Workspace<T>,
    n_threads: usize,
    weights: bool,
) -> Result<Gradients<T>> {
    let mut u0 = vec![T::zero(); p.u0.len()];
    let back = Back {
        u0: &mut u0,
        x: None,
        weights,
        up: Upstream::loss(),
    };
    let loss = ws.run(p, batch, n_threads, Some(back))?;
    let mut w = vec![T::zero(); if weights { p.weights.len() } else { 0 }];
    if weights {
        ws.sum_weight_grads(&mut w);
    }
    Ok(Gradients {
        loss,
        weights: w,
        u0,
    })
}

fn check_finite<T: Real>(g: &Gradients<T>, step: u64, k: usize) -> Result<()> {
    let bad = !g.loss.is_finite() || g.weights.iter().chain(&g.u0).any(|v| !v.is_finite());
    if bad {
        return Err(MtrnnError::Diverged(format!(
            "loss or gradient is not finite at update {step} (iteration {k} of this call; loss = {}); \
             parameters are those before this update — lower the learning rate or clip gradients",
            g.loss
        )));
    }
    Ok(())
}

/// Zeroes the gradient of the groups that are not trained.
/// Every column (n_ctx each) of `u0` set to the columns' mean.
fn share_mean<T: Real>(n_ctx: usize, u0: &mut [T]) {
    let n = u0.len() / n_ctx;
    let mut mean = vec![T::zero(); n_ctx];
    for col in u0.chunks_exact(n_ctx) {
        mean.iter_mut().zip(col).for_each(|(m, &v)| *m += v);
    }
    let scale = T::of(1.0 / n as f64);
    mean.iter_mut().for_each(|m| *m *= scale);
    u0.chunks_exact_mut(n_ctx)
        .for_each(|col| col.copy_from_slice(&mean));
}

/// The sum of the columns (n_ctx each) of `g` in its first column, zeros in the others.
fn sum_into_first<T: Real>(n_ctx: usize, g: &mut [T]) {
    let (first, rest) = g.split_at_mut(n_ctx);
    for col in rest.chunks_exact_mut(n_ctx) {
        first.iter_mut().zip(col.iter_mut()).for_each(|(f, v)| {
            *f += *v;
            *v = T::zero();
        });
    }
}

/// Every column (n_ctx each) of `u0` set to its first.
fn copy_first<T: Real>(n_ctx: usize, u0: &mut [T]) {
    let (first, rest) = u0.split_at_mut(n_ctx);
    rest.chunks_exact_mut(n_ctx)
        .for_each(|col| col.copy_from_slice(first));
}

fn mask_groups<T: Real>(lay: &Layout, g: &mut Gradients<T>, trainable: Trainable) {
    if !trainable.weights {
        g.weights.iter_mut().for_each(|v| *v = T::zero());
    }
    let nf = lay.config.n_fast;
    for col in g.u0.chunks_exact_mut(lay.n_ctx) {
        if !trainable.u0_fast {
            col[..nf].fill(T::zero());
        }
        if !trainable.u0_slow {
            col[nf..].fill(T::zero());
        }
    }
}
