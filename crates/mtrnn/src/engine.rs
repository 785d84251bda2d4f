//! Forward pass and exact BPTT over a chunk of sequences (docs/mtrnn.md's equations).
//!
//! Storage per chunk of `s` sequences and `T` steps, all column-major with one column per
//! sequence:
//! * `z`, slot k (n_z × s): `[x̃_k; c_fast(k); c_slow(k)]`, the input of step k+1;
//! * `y`, slot k (n_io × s): the output y_k;
//! * `e`, slot k (n_rec × s): β ⊙ ∂L/∂u_rec(k+1), the error driving step k+1's weights;
//! * `dout`, slot k (n_io × s): ∂L/∂(readout pre-activation at k) (`seq2seq` only).
//!
//! Weight gradients are then two large products over all steps at once (`E·Zᵀ`, `Dout·C_fastᵀ`),
//! instead of one small product per step.

use crate::config::{IoStart, Layout, Preset};
use crate::data::Batch;
use crate::error::Result;
use crate::params::Params;
use crate::real::{sigmoid_slice, tanh, tanh_slice, Real};
use crate::size::{checked_len, zeros};
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};

/// Steps per readout product when the output is not fed back (teacher forcing): the readout
/// of a block of steps, forward and backward, is one product instead of one per step.
pub const READOUT_BLOCK: usize = 32;

/// What the backward pass differentiates: `own` × the masked loss plus Σ `ext` ⊙ y, with `ext`
/// (when given) an upstream gradient of the outputs, sequence-major (S, T, n_io) over the whole
/// batch. [`Upstream::loss`] is the loss alone.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Upstream<'a, T> {
    pub own: T,
    pub ext: Option<&'a [T]>,
}

impl<T: Real> Upstream<'_, T> {
    /// The masked loss alone.
    pub fn loss() -> Self {
        Upstream {
            own: T::one(),
            ext: None,
        }
    }
}

/// One step of a column of leaky units: u ← α u + β (drive + b).
#[inline]
fn leak<T: Real>(u: &mut [T], drive: &[T], alpha: &[T], beta: &[T], bias: &[T]) {
    let n = u.len();
    let (drive, alpha, beta, bias) = (&drive[..n], &alpha[..n], &beta[..n], &bias[..n]);
    for i in 0..n {
        u[i] = alpha[i] * u[i] + beta[i] * (drive[i] + bias[i]);
    }
}

/// c = act(u) elementwise: sigmoid (`drawing`) or tanh (`seq2seq`).
#[inline]
fn activate<T: Real>(preset: Preset, u: &[T], c: &mut [T]) {
    match preset {
        Preset::Drawing => sigmoid_slice(u, c),
        Preset::Seq2Seq => tanh_slice(u, c),
    }
}

/// Columns at least this tall are leaked and activated column by column (see `Chunk::forward`).
const TALL_COLUMN: usize = 64;

/// ln(x / (1 − x)) with x clamped to [1e-6, 1 − 1e-6]: the internal state whose sigmoid is x.
#[inline]
fn logit<T: Real>(x: T) -> T {
    let eps = T::of(1e-6);
    let x = if x < eps {
        eps
    } else if x > T::one() - eps {
        T::one() - eps
    } else {
        x
    };
    T::of((x.as_f64() / (1.0 - x.as_f64())).ln())
}

/// Derivative of the activation, written in terms of its output c.
#[inline]
fn act_grad<T: Real>(preset: Preset, c: T) -> T {
    match preset {
        Preset::Drawing => c * (T::one() - c),
        Preset::Seq2Seq => T::one() - c * c,
    }
}

/// Views of a network's weights and its per-row constants, shared by forward and backward.
struct View<'a, T> {
    preset: Preset,
    nx: usize,
    nz: usize,
    nr: usize,
    nir: usize,
    /// Recurrent weights (n_rec × n_z).
    w: MatRef<'a, T>,
    /// Recurrent biases (n_rec).
    bias: &'a [T],
    /// Readout weights (n_io × n_fast) and biases (`seq2seq` only).
    readout: Option<(MatRef<'a, T>, &'a [T])>,
    /// Per-row decay α = 1 − 1/τ and gain β = 1/τ.
    alpha: Vec<T>,
    beta: Vec<T>,
}

impl<'a, T: Real> View<'a, T> {
    fn new(p: &'a Params<T>) -> Self {
        let lay = &p.layout;
        let (nx, nz, nr, nf) = (lay.n_x, lay.n_z, lay.n_rec, lay.config.n_fast);
        let [ow, ob, owo, obo, end] = lay.offsets();
        let readout = lay.has_readout().then(|| {
            let wo = MatRef::from_column_major_slice(&p.weights[owo..obo], nx, nf);
            (wo, &p.weights[obo..end])
        });
        View {
            preset: lay.config.preset,
            nx,
            nz,
            nr,
            nir: lay.n_io_rows,
            w: MatRef::from_column_major_slice(&p.weights[ow..ob], nr, nz),
            bias: &p.weights[ob..ob + nr],
            readout,
            alpha: lay.alpha.iter().map(|v| T::of(*v)).collect(),
            beta: lay.beta.iter().map(|v| T::of(*v)).collect(),
        }
    }
}

/// Buffers of one chunk of sequences; reused across calls of the same shape.
#[derive(Debug, Clone)]
pub(crate) struct Chunk<T> {
    /// First sequence of the chunk in the batch.
    pub s0: usize,
    /// Sequences in the chunk.
    pub s: usize,
    t: usize,
    z: Vec<T>,
    y: Vec<T>,
    e: Vec<T>,
    dout: Vec<T>,
    u: Vec<T>,
    /// act(u) of one step, all columns (n_rec × s).
    act: Vec<T>,
    drive: Vec<T>,
    du: Vec<T>,
    gz: Vec<T>,
    gy: Vec<T>,
    /// W_outᵀ d_out of a block of steps (n_fast × s·READOUT_BLOCK; `seq2seq` only).
    gf: Vec<T>,
    /// Bias gradient Σ e accumulated during BPTT (n_rec).
    gbias: Vec<T>,
    /// Partial weight gradient of this chunk.
    pub grad_w: Vec<T>,
    /// Partial loss of this chunk.
    pub loss: f64,
}

impl<T: Real> Chunk<T> {
    /// Buffers for `s` sequences of `t` steps, or [`MtrnnError::Config`] when they would exceed
    /// [`MAX_VALUES`](crate::size::MAX_VALUES) or the allocator refuses them.
    pub fn new(lay: &Layout, s0: usize, s: usize, t: usize) -> Result<Self> {
        let len =
            |what: &str, dims: &[usize]| checked_len(what, dims).and_then(|n| zeros::<T>(what, n));
        let readout = if lay.has_readout() { t } else { 0 };
        let n_gf = if lay.has_readout() { READOUT_BLOCK } else { 0 };
        Ok(Chunk {
            s0,
            s,
            t,
            z: len("the step inputs of a batch", &[lay.n_z, s, t])?,
            y: len("the outputs of a batch", &[lay.n_x, s, t])?,
            e: len(
                "the errors of a batch",
                &[lay.n_rec, s, t.saturating_sub(1)],
            )?,
            dout: len("the readout errors of a batch", &[lay.n_x, s, readout])?,
            u: len("the internal states", &[lay.n_rec, s])?,
            act: len("the activations", &[lay.n_rec, s])?,
            drive: len("the drives", &[lay.n_rec, s])?,
            du: len("the state gradients", &[lay.n_rec, s])?,
            gz: len("the input gradients", &[lay.n_z, s])?,
            gy: len("the output gradients", &[lay.n_x, s])?,
            gbias: len("the bias gradients", &[lay.n_rec])?,
            gf: len("the readout gradients", &[lay.config.n_fast, s, n_gf])?,
            grad_w: len("the weight gradients", &[lay.n_weights()])?,
            loss: 0.0,
        })
    }

    /// True when the buffers fit this chunk shape.
    pub fn fits(&self, s0: usize, s: usize, t: usize) -> bool {
        self.s0 == s0 && self.s == s && self.t == t
    }

    fn slot_len(&self, lay: &Layout) -> (usize, usize, usize) {
        (lay.n_z * self.s, lay.n_x * self.s, lay.n_rec * self.s)
    }

    /// y_t = tanh(Wo c_fast(t) + bo) for the steps t0..t1 in one product (`seq2seq`).
    fn readout(&mut self, v: &View<'_, T>, t0: usize, t1: usize) {
        let Some((wo, bo)) = v.readout else {
            return;
        };
        let (nx, nz, s) = (v.nx, v.nz, self.s);
        let nf = wo.ncols();
        let (zl, yl) = (nz * s, nx * s);
        let cols = s * (t1 - t0);
        let zb = &self.z[t0 * zl..t1 * zl];
        let cf = MatRef::from_column_major_slice(zb, nz, cols).subrows(nx, nf);
        let yb = &mut self.y[t0 * yl..t1 * yl];
        let ym = MatMut::from_column_major_slice_mut(yb, nx, cols);
        matmul(ym, Accum::Replace, wo, cf, T::one(), Par::Seq);
        for col in yb.chunks_exact_mut(nx) {
            for (v, b) in col.iter_mut().zip(bo) {
                *v = tanh(*v + *b);
            }
        }
    }

    /// Weighted masked squared error of the outputs y_t (t ≥ 1) of the chunk's sequences.
    fn frame_loss(&self, batch: &Batch<T>, t: usize) -> f64 {
        let nx = batch.n_dim();
        let yt = &self.y[t * nx * self.s..(t + 1) * nx * self.s];
        let mut loss = 0.0f64;
        // Branch-free: the select keeps the masked terms out.
        for j in 0..self.s {
            let g = self.s0 + j;
            let (x, m) = (&batch.x(t, g)[..nx], &batch.mask(t, g)[..nx]);
            let yc = &yt[j * nx..(j + 1) * nx];
            let mut seq_loss = T::zero();
            for i in 0..nx {
                let d = yc[i] - x[i];
                seq_loss += if m[i] > T::zero() { d * d } else { T::zero() };
            }
            loss += (batch.seq_weight(g) * seq_loss).as_f64();
        }
        loss
    }

    /// Runs the network over the chunk's sequences; accumulates the chunk's loss. `blocked`
    /// lets a teacher-forced readout run over blocks of steps (training: one product per block);
    /// without it every step's readout is its own product, as in a step-by-step run, so the
    /// outputs are those of [`step_chunk`] to the last bit (a block's product may round
    /// differently).
    pub fn forward(&mut self, p: &Params<T>, batch: &Batch<T>, blocked: bool) {
        let v = View::new(p);
        let View {
            preset,
            nx,
            nz,
            nr,
            nir,
            w,
            bias,
            ..
        } = v;
        let (alpha, beta) = (&v.alpha[..], &v.beta[..]);
        let lay = &p.layout;
        let (zl, yl, _) = self.slot_len(lay);
        let s = self.s;
        let ratio = batch.ratio();
        let mut loss = 0.0f64;
        // With a separate readout and no output fed back, the readout runs over blocks of steps.
        let batched = blocked && v.readout.is_some() && !batch.output_feeds_input();

        // Step 0: u_io(0) = 0 (or logit(x_0) where observed, `IoStart::Observed`), u_ctx(0) = u0.
        let observed_start = preset == Preset::Drawing && lay.config.io_start == IoStart::Observed;
        for j in 0..s {
            let g = self.s0 + j;
            let u_io = &mut self.u[j * nr..j * nr + nir];
            u_io.fill(T::zero());
            if observed_start {
                let (x, m) = (&batch.x(0, g)[..nir], &batch.mask(0, g)[..nir]);
                for i in 0..nir {
                    if m[i] > T::zero() {
                        u_io[i] = logit(x[i]);
                    }
                }
            }
            self.u[j * nr + nir..(j + 1) * nr]
                .copy_from_slice(&p.u0[g * lay.n_ctx..(g + 1) * lay.n_ctx]);
        }
        for t in 0..self.t {
            let (prev, cur) = self.z.split_at_mut(t * zl);
            if t > 0 {
                let zin = MatRef::from_column_major_slice(&prev[(t - 1) * zl..], nz, s);
                let drive = MatMut::from_column_major_slice_mut(&mut self.drive, nr, s);
                matmul(drive, Accum::Replace, w, zin, T::one(), Par::Seq);
            }
            // u(t) = α u(t−1) + β (drive + b) (at t = 0 u keeps its initial value), c(t) =
            // act(u(t)); io rows become y_t, context rows go into z slot t. Tall columns
            // (`seq2seq`: context rows only) do both in one pass per column, straight into z;
            // short ones (`drawing`: 4 io + 28 context rows) would leave the activation
            // unvectorised, so the activation runs once over all columns of the step and the
            // rows are copied out. The same operations either way, so the same bytes.
            let zt = &mut cur[..zl];
            let yt = &mut self.y[t * yl..(t + 1) * yl];
            if nir == 0 && nr >= TALL_COLUMN {
                for j in 0..s {
                    let u = &mut self.u[j * nr..(j + 1) * nr];
                    if t > 0 {
                        leak(u, &self.drive[j * nr..(j + 1) * nr], alpha, beta, bias);
                    }
                    activate(preset, u, &mut zt[j * nz + nx..(j + 1) * nz]);
                }
            } else {
                if t > 0 {
                    for j in 0..s {
                        let u = &mut self.u[j * nr..(j + 1) * nr];
                        leak(u, &self.drive[j * nr..(j + 1) * nr], alpha, beta, bias);
                    }
                }
                activate(preset, &self.u, &mut self.act);
                for j in 0..s {
                    let a = &self.act[j * nr..(j + 1) * nr];
                    yt[j * nx..j * nx + nir].copy_from_slice(&a[..nir]);
                    zt[j * nz + nx..(j + 1) * nz].copy_from_slice(&a[nir..]);
                }
            }
            if batched {
                // Teacher forcing: x̃_t = x_t, and the readout waits for a block of steps.
                for j in 0..s {
                    let x = &batch.x(t, self.s0 + j)[..nx];
                    cur[j * nz..j * nz + nx].copy_from_slice(x);
                }
                if (t + 1) % READOUT_BLOCK == 0 || t + 1 == self.t {
                    let t0 = t + 1 - ((t % READOUT_BLOCK) + 1);
                    self.readout(&v, t0, t + 1);
                    for k in t0.max(1)..=t {
                        loss += self.frame_loss(batch, k);
                    }
                }
                continue;
            }
            if v.readout.is_some() {
                self.readout(&v, t, t + 1);
            }
            // Loss of y_t and the next input x̃_t.
            if t > 0 {
                loss += self.frame_loss(batch, t);
            }
            let (zt, yt) = (
                &mut self.z[t * zl..(t + 1) * zl],
                &self.y[t * yl..(t + 1) * yl],
            );
            for j in 0..s {
                let g = self.s0 + j;
                let (x, m) = (&batch.x(t, g)[..nx], &batch.mask(t, g)[..nx]);
                let (yc, zc) = (&yt[j * nx..(j + 1) * nx], &mut zt[j * nz..j * nz + nx]);
                for i in 0..nx {
                    let fed = if t == 0 { m[i] } else { m[i] * ratio[i] };
                    let y = yc[i];
                    zc[i] = if fed > T::zero() {
                        y + fed * (x[i] - y)
                    } else {
                        y
                    };
                }
            }
        }
        self.loss = loss;
    }

    /// ∂L/∂y_t into `gy` (its own error plus what flowed back through x̃_t = ... + (1 − m r)
    /// y_t) and, with a readout, d_out slot t and `gz`'s fast rows += W_outᵀ d_out.
    fn output_error(
        &mut self,
        preset: Preset,
        batch: &Batch<T>,
        t: usize,
        wo: Option<MatRef<'_, T>>,
        up: &Upstream<'_, T>,
    ) {
        let (s, nx) = (self.s, batch.n_dim());
        let nz = self.gz.len() / s;
        let yl = nx * s;
        let ratio = batch.ratio();
        let two = T::of(2.0);
        let yt = &self.y[t * yl..(t + 1) * yl];
        for j in 0..s {
            let g = self.s0 + j;
            let (x, m) = (&batch.x(t, g)[..nx], &batch.mask(t, g)[..nx]);
            let tw = two * batch.seq_weight(g) * up.own;
            let (yc, gzc) = (&yt[j * nx..(j + 1) * nx], &self.gz[j * nz..j * nz + nx]);
            let gyc = &mut self.gy[j * nx..(j + 1) * nx];
            for i in 0..nx {
                let fed = if t == 0 { m[i] } else { m[i] * ratio[i] };
                let own = if t > 0 && m[i] > T::zero() {
                    tw * (yc[i] - x[i])
                } else {
                    T::zero()
                };
                gyc[i] = (T::one() - fed) * gzc[i] + own;
            }
            if let Some(ext) = up.ext {
                let e = &ext[(g * self.t + t) * nx..(g * self.t + t + 1) * nx];
                for (a, b) in gyc.iter_mut().zip(e) {
                    *a += *b;
                }
            }
        }
        if let Some(wo) = wo {
            let dt = &mut self.dout[t * yl..(t + 1) * yl];
            let gy = &self.gy[..yl];
            match preset {
                Preset::Drawing => {
                    for k in 0..yl {
                        dt[k] = gy[k] * (yt[k] * (T::one() - yt[k]));
                    }
                }
                Preset::Seq2Seq => {
                    for k in 0..yl {
                        dt[k] = gy[k] * (T::one() - yt[k] * yt[k]);
                    }
                }
            }
            let nf = wo.ncols();
            let gz = MatMut::from_column_major_slice_mut(&mut self.gz, nz, s).subrows_mut(nx, nf);
            let dm = MatRef::from_column_major_slice(&*dt, nx, s);
            matmul(gz, Accum::Add, wo.transpose(), dm, T::one(), Par::Seq);
        }
    }

    /// d_out slot t = ∂L/∂y_t ⊙ tanh'(y_t) when y_t is not fed back (its own error only).
    fn own_dout(&mut self, batch: &Batch<T>, t: usize, up: &Upstream<'_, T>) {
        let (s, nx) = (self.s, batch.n_dim());
        let yl = nx * s;
        let two = T::of(2.0);
        let yt = &self.y[t * yl..(t + 1) * yl];
        let dt = &mut self.dout[t * yl..(t + 1) * yl];
        for j in 0..s {
            let g = self.s0 + j;
            let (x, m) = (&batch.x(t, g)[..nx], &batch.mask(t, g)[..nx]);
            let tw = two * batch.seq_weight(g) * up.own;
            let (yc, dc) = (&yt[j * nx..(j + 1) * nx], &mut dt[j * nx..(j + 1) * nx]);
            let ext = up
                .ext
                .map(|e| &e[(g * self.t + t) * nx..(g * self.t + t + 1) * nx]);
            for i in 0..nx {
                let mut own = if t > 0 && m[i] > T::zero() {
                    tw * (yc[i] - x[i])
                } else {
                    T::zero()
                };
                if let Some(e) = ext {
                    own += e[i];
                }
                dc[i] = own * (T::one() - yc[i] * yc[i]);
            }
        }
    }

    /// ∂/∂x_t of what `up` differentiates, into `gx` (the chunk's sequences, (s, T, n_io)):
    /// x_t enters as a target (−own · 2w(y_t − x_t) where observed, t ≥ 1) and through the next
    /// input x̃_t = y_t + f_t (x_t − y_t) (f_t ⊙ ∂L/∂x̃_t, which `gz`'s x rows hold at step t).
    fn input_grad(&self, batch: &Batch<T>, t: usize, up: &Upstream<'_, T>, gx: &mut [T]) {
        let (s, nx) = (self.s, batch.n_dim());
        let nz = self.gz.len() / s;
        let yl = nx * s;
        let ratio = batch.ratio();
        let two = T::of(2.0);
        let yt = &self.y[t * yl..(t + 1) * yl];
        for j in 0..s {
            let g = self.s0 + j;
            let (x, m) = (&batch.x(t, g)[..nx], &batch.mask(t, g)[..nx]);
            let tw = two * batch.seq_weight(g) * up.own;
            let (yc, gzc) = (&yt[j * nx..(j + 1) * nx], &self.gz[j * nz..j * nz + nx]);
            let out = &mut gx[(j * self.t + t) * nx..(j * self.t + t + 1) * nx];
            for i in 0..nx {
                let fed = if t == 0 { m[i] } else { m[i] * ratio[i] };
                let target = if t > 0 && m[i] > T::zero() {
                    tw * (yc[i] - x[i])
                } else {
                    T::zero()
                };
                out[i] = fed * gzc[i] - target;
            }
        }
    }

    /// Back-propagates through time after [`Chunk::forward`] what `up` differentiates; writes
    /// its gradient with respect to u0 of the chunk's sequences into `grad_u0` (n_ctx × s, the
    /// chunk's own columns), with respect to the inputs into `grad_x` when given ((s, T, n_io),
    /// the chunk's sequences) and, when `weights` is set, the chunk's weight gradient into
    /// `grad_w`.
    pub fn backward(
        &mut self,
        p: &Params<T>,
        batch: &Batch<T>,
        grad_u0: &mut [T],
        weights: bool,
        up: &Upstream<'_, T>,
        mut grad_x: Option<&mut [T]>,
    ) {
        let v = View::new(p);
        let View {
            preset,
            nx,
            nz,
            nr,
            nir,
            w,
            ..
        } = v;
        let (alpha, beta) = (&v.alpha[..], &v.beta[..]);
        let lay = &p.layout;
        let nf = lay.config.n_fast;
        let (zl, yl, el) = self.slot_len(lay);
        let (s, tt) = (self.s, self.t);
        let wo = v.readout.map(|(wo, _)| wo);
        let feeds_back = batch.output_feeds_input();
        let observed_start = preset == Preset::Drawing && lay.config.io_start == IoStart::Observed;
        self.du.fill(T::zero());
        self.gz.fill(T::zero());
        self.gbias.fill(T::zero());

        // With a separate readout and no output fed back (teacher forcing), ∂L/∂y_t is the
        // output's own error: d_out and W_outᵀ d_out run over blocks of steps (as forward).
        let batched = wo.is_some() && !feeds_back;
        let mut block_lo = tt;

        for t in (0..tt).rev() {
            if let Some(gx) = grad_x.as_deref_mut() {
                self.input_grad(batch, t, up, gx);
            }
            if let (Some(wo), true) = (wo, batched) {
                if t < block_lo {
                    let lo = t / READOUT_BLOCK * READOUT_BLOCK;
                    for k in lo..=t {
                        self.own_dout(batch, k, up);
                    }
                    let cols = s * (t + 1 - lo);
                    let dm = &self.dout[lo * yl..(t + 1) * yl];
                    let dm = MatRef::from_column_major_slice(dm, nx, cols);
                    let gf = &mut self.gf[..nf * cols];
                    let gf = MatMut::from_column_major_slice_mut(gf, nf, cols);
                    matmul(gf, Accum::Replace, wo.transpose(), dm, T::one(), Par::Seq);
                    block_lo = lo;
                }
                let gf = &self.gf[(t - block_lo) * nf * s..(t - block_lo + 1) * nf * s];
                for (gzc, gfc) in self.gz.chunks_exact_mut(nz).zip(gf.chunks_exact(nf)) {
                    for (a, b) in gzc[nx..nx + nf].iter_mut().zip(gfc) {
                        *a += *b;
                    }
                }
            } else {
                self.output_error(preset, batch, t, wo, up);
            }
            let zt = &self.z[t * zl..(t + 1) * zl];
            if t == 0 {
                for j in 0..s {
                    for r in nir..nr {
                        let k = j * nr + r;
                        let c = zt[j * nz + nx + r - nir];
                        let d = self.gz[j * nz + nx + r - nir] * act_grad(preset, c)
                            + alpha[r] * self.du[k];
                        grad_u0[j * lay.n_ctx + r - nir] = d;
                    }
                }
                if let (Some(gx), true) = (grad_x.as_deref_mut(), observed_start) {
                    // u_io(0) = logit(x_0) where observed: x_0 also reaches the io layer.
                    let (eps, one) = (T::of(1e-6), T::one());
                    for j in 0..s {
                        let (x, m) = (
                            &batch.x(0, self.s0 + j)[..nir],
                            &batch.mask(0, self.s0 + j)[..nir],
                        );
                        for i in 0..nir {
                            if m[i] > T::zero() && x[i] > eps && x[i] < one - eps {
                                let y0 = self.y[j * nx + i];
                                let d = self.gy[j * nx + i] * act_grad(preset, y0)
                                    + alpha[i] * self.du[j * nr + i];
                                gx[j * tt * nx + i] += d / (x[i] * (one - x[i]));
                            }
                        }
                    }
                }
                break;
            }
            let et = &mut self.e[(t - 1) * el..t * el];
            for j in 0..s {
                let (du_io, du_ctx) = self.du[j * nr..(j + 1) * nr].split_at_mut(nir);
                let (e_io, e_ctx) = et[j * nr..(j + 1) * nr].split_at_mut(nir);
                let (a_io, a_ctx) = alpha.split_at(nir);
                let (b_io, b_ctx) = beta.split_at(nir);
                let y_io = &self.y[t * yl + j * nx..t * yl + j * nx + nir];
                let gy_io = &self.gy[j * nx..j * nx + nir];
                leaky_grad(preset, y_io, gy_io, a_io, b_io, du_io, e_io);
                let ctx = j * nz + nx..(j + 1) * nz;
                let (c_ctx, g_ctx) = (&zt[ctx.clone()], &self.gz[ctx]);
                leaky_grad(preset, c_ctx, g_ctx, a_ctx, b_ctx, du_ctx, e_ctx);
            }
            // The bias gradient Σ_t Σ_j e, summed while e_t is in cache (not in a pass over all
            // steps at the end).
            if weights && lay.config.use_bias {
                for col in et.chunks_exact(nr) {
                    for (o, v) in self.gbias.iter_mut().zip(col) {
                        *o += *v;
                    }
                }
            }
            // ∂L/∂z_t = Wᵀ e. Under full teacher forcing no gradient reaches x̃ (it is data), so
            // its rows are skipped (they stay 0).
            let em = MatRef::from_column_major_slice(&*et, nr, s);
            let gz = MatMut::from_column_major_slice_mut(&mut self.gz, nz, s);
            let skip = if feeds_back || grad_x.is_some() {
                0
            } else {
                nx
            };
            let (gz, wt) = (
                gz.subrows_mut(skip, nz - skip),
                w.transpose().subrows(skip, nz - skip),
            );
            matmul(gz, Accum::Replace, wt, em, T::one(), Par::Seq);
        }

        if !weights {
            return;
        }
        self.grad_w.fill(T::zero());
        let [_, ob, owo, obo, _] = lay.offsets();
        let (gw, rest) = self.grad_w.split_at_mut(ob);
        let (gb, rest) = rest.split_at_mut(owo - ob);
        let (gwo, gbo) = rest.split_at_mut(obo - owo);
        let steps = tt - 1;
        if steps > 0 {
            let e_all = MatRef::from_column_major_slice(&self.e[..el * steps], nr, s * steps);
            let z_all = MatRef::from_column_major_slice(&self.z[..zl * steps], nz, s * steps);
            let gwm = MatMut::from_column_major_slice_mut(gw, nr, nz);
            matmul(
                gwm,
                Accum::Replace,
                e_all,
                z_all.transpose(),
                T::one(),
                Par::Seq,
            );
            if lay.config.use_bias {
                gb[..nr].copy_from_slice(&self.gbias);
            }
            for ((r0, nrows), (c0, ncols)) in lay.zero_blocks() {
                for c in c0..c0 + ncols {
                    gw[c * nr + r0..c * nr + r0 + nrows].fill(T::zero());
                }
            }
        }
        if preset == Preset::Seq2Seq {
            let d_all = MatRef::from_column_major_slice(&self.dout, nx, s * tt);
            let cf_all = MatRef::from_column_major_slice(&self.z, nz, s * tt).subrows(nx, nf);
            let gwom = MatMut::from_column_major_slice_mut(gwo, nx, nf);
            matmul(
                gwom,
                Accum::Replace,
                d_all,
                cf_all.transpose(),
                T::one(),
                Par::Seq,
            );
            if lay.config.use_bias {
                row_sums(&self.dout, nx, &mut gbo[..nx]);
            }
        }
    }

    /// Copies the chunk's internal states u(T−1) into their columns of `u` (n_rec × S).
    pub fn write_state(&self, lay: &Layout, u: &mut [T]) {
        let nr = lay.n_rec;
        u[self.s0 * nr..(self.s0 + self.s) * nr].copy_from_slice(&self.u[..self.s * nr]);
    }

    /// Copies the chunk's outputs and context activations into sequence-major (S, T, ·) arrays.
    pub fn write_outputs(&self, lay: &Layout, y: &mut [T], fast: &mut [T], slow: &mut [T]) {
        let (nx, nz, nf, ns) = (lay.n_x, lay.n_z, lay.config.n_fast, lay.config.n_slow);
        let (zl, yl, _) = self.slot_len(lay);
        for t in 0..self.t {
            for j in 0..self.s {
                let g = self.s0 + j;
                let yi = (g * self.t + t) * nx;
                y[yi..yi + nx].copy_from_slice(&self.y[t * yl + j * nx..t * yl + (j + 1) * nx]);
                let zc = t * zl + j * nz + nx;
                let fi = (g * self.t + t) * nf;
                fast[fi..fi + nf].copy_from_slice(&self.z[zc..zc + nf]);
                let si = (g * self.t + t) * ns;
                slow[si..si + ns].copy_from_slice(&self.z[zc + nf..zc + nf + ns]);
            }
        }
    }
}

/// The state of a step-by-step run of a chunk of `s` sequences: `u` (n_rec × s) the internal
/// states u(t) of every leaky row, `y` (n_io × s) the output y_t.
pub(crate) struct StepCols<'a, T> {
    pub u: &'a mut [T],
    pub y: &'a mut [T],
}

/// y and the context activations of the states `u` (n_rec × s), as [`Chunk::forward`] computes
/// them at one step: `act` ← act(u), the context rows into `z` (n_z × s), the io rows (`drawing`)
/// or the readout of the fast rows (`seq2seq`, one product over the s columns) into `y`.
fn emit<T: Real>(v: &View<'_, T>, u: &[T], act: &mut [T], z: &mut [T], y: &mut [T]) {
    let (nx, nz, nr, nir) = (v.nx, v.nz, v.nr, v.nir);
    let s = u.len() / nr;
    activate(v.preset, u, act);
    for j in 0..s {
        let a = &act[j * nr..(j + 1) * nr];
        y[j * nx..j * nx + nir].copy_from_slice(&a[..nir]);
        z[j * nz + nx..(j + 1) * nz].copy_from_slice(&a[nir..]);
    }
    if let Some((wo, bo)) = v.readout {
        let nf = wo.ncols();
        let cf = MatRef::from_column_major_slice(&*z, nz, s).subrows(nx, nf);
        let ym = MatMut::from_column_major_slice_mut(&mut y[..nx * s], nx, s);
        matmul(ym, Accum::Replace, wo, cf, T::one(), Par::Seq);
        for col in y[..nx * s].chunks_exact_mut(nx) {
            for (v, b) in col.iter_mut().zip(bo) {
                *v = tanh(*v + *b);
            }
        }
    }
}

/// The state at t = 0 of the batch's sequences `s0..s0 + s`: u_io(0) = 0 (or logit(x_0) where
/// frame 0 of `batch` is observed, `IoStart::Observed`), u_ctx(0) = u0, and y_0.
pub(crate) fn start_chunk<T: Real>(
    p: &Params<T>,
    batch: &Batch<T>,
    s0: usize,
    st: StepCols<'_, T>,
) {
    let v = View::new(p);
    let (nz, nr, nir) = (v.nz, v.nr, v.nir);
    let lay = &p.layout;
    let s = st.u.len() / nr;
    let observed = v.preset == Preset::Drawing && lay.config.io_start == IoStart::Observed;
    for j in 0..s {
        let g = s0 + j;
        let u_io = &mut st.u[j * nr..j * nr + nir];
        u_io.fill(T::zero());
        if observed {
            let (x, m) = (&batch.x(0, g)[..nir], &batch.mask(0, g)[..nir]);
            for i in 0..nir {
                if m[i] > T::zero() {
                    u_io[i] = logit(x[i]);
                }
            }
        }
        st.u[j * nr + nir..(j + 1) * nr].copy_from_slice(&p.u0[g * lay.n_ctx..(g + 1) * lay.n_ctx]);
    }
    let (mut act, mut z) = (vec![T::zero(); nr * s], vec![T::zero(); nz * s]);
    emit(&v, st.u, &mut act, &mut z, st.y);
}

/// One step of the batch's sequences `s0..s0 + s` from their state at t: the input x̃_t mixed
/// from frame 0 of `batch` and y_t (the fraction m, or m·r when not `first`), then u(t + 1) and
/// y_{t+1}. The operations and product shapes of [`Chunk::forward`] on a chunk of the same
/// sequences, so the same bytes.
pub(crate) fn step_chunk<T: Real>(
    p: &Params<T>,
    batch: &Batch<T>,
    s0: usize,
    first: bool,
    st: StepCols<'_, T>,
) {
    let v = View::new(p);
    let (nx, nz, nr) = (v.nx, v.nz, v.nr);
    let s = st.u.len() / nr;
    let (mut act, mut z) = (vec![T::zero(); nr * s], vec![T::zero(); nz * s]);
    activate(v.preset, st.u, &mut act);
    let ratio = batch.ratio();
    for j in 0..s {
        let a = &act[j * nr..(j + 1) * nr];
        z[j * nz + nx..(j + 1) * nz].copy_from_slice(&a[v.nir..]);
        let (x, m) = (&batch.x(0, s0 + j)[..nx], &batch.mask(0, s0 + j)[..nx]);
        let (yc, zc) = (&st.y[j * nx..(j + 1) * nx], &mut z[j * nz..j * nz + nx]);
        for i in 0..nx {
            let fed = if first { m[i] } else { m[i] * ratio[i] };
            let y = yc[i];
            zc[i] = if fed > T::zero() {
                y + fed * (x[i] - y)
            } else {
                y
            };
        }
    }
    let mut drive = vec![T::zero(); nr * s];
    let zin = MatRef::from_column_major_slice(&z, nz, s);
    let dm = MatMut::from_column_major_slice_mut(&mut drive, nr, s);
    matmul(dm, Accum::Replace, v.w, zin, T::one(), Par::Seq);
    for j in 0..s {
        let u = &mut st.u[j * nr..(j + 1) * nr];
        leak(u, &drive[j * nr..(j + 1) * nr], &v.alpha, &v.beta, v.bias);
    }
    emit(&v, st.u, &mut act, &mut z, st.y);
}

/// One step of the leaky units' error: d = gc ⊙ act'(c) + α ⊙ d_next; stores d (the next
/// step's carry) in `du` and β ⊙ d in `e`. One monomorphic loop per activation, so it vectorises.
fn leaky_grad<T: Real>(
    preset: Preset,
    c: &[T],
    gc: &[T],
    alpha: &[T],
    beta: &[T],
    du: &mut [T],
    e: &mut [T],
) {
    let n = c.len();
    let (gc, alpha, beta, du, e) = (&gc[..n], &alpha[..n], &beta[..n], &mut du[..n], &mut e[..n]);
    match preset {
        Preset::Drawing => {
            for i in 0..n {
                let d = gc[i] * (c[i] * (T::one() - c[i])) + alpha[i] * du[i];
                du[i] = d;
                e[i] = beta[i] * d;
            }
        }
        Preset::Seq2Seq => {
            for i in 0..n {
                let d = gc[i] * (T::one() - c[i] * c[i]) + alpha[i] * du[i];
                du[i] = d;
                e[i] = beta[i] * d;
            }
        }
    }
}

/// `out[r] = Σ_k m[k·rows + r]` for a column-major matrix with `rows` rows.
fn row_sums<T: Real>(m: &[T], rows: usize, out: &mut [T]) {
    out[..rows].fill(T::zero());
    for col in m.chunks_exact(rows) {
        for (o, v) in out.iter_mut().zip(col) {
            *o += *v;
        }
    }
}
