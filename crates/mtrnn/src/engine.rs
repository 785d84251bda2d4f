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

use crate::config::{Layout, Preset};
use crate::data::Batch;
use crate::params::Params;
use crate::real::{sigmoid_slice, tanh, tanh_slice, Real};
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};

/// One step of a run of leaky units: u ← α u + β (drive + b) (when `leak`; at t = 0 u keeps
/// its initial value), then c = act(u). One monomorphic loop per activation, so it vectorises.
#[allow(clippy::too_many_arguments)]
#[inline]
fn leaky_step<T: Real>(
    preset: Preset,
    leak: bool,
    u: &mut [T],
    drive: &[T],
    alpha: &[T],
    beta: &[T],
    bias: &[T],
    c: &mut [T],
) {
    let n = u.len();
    let (drive, alpha, beta, bias, c) = (
        &drive[..n],
        &alpha[..n],
        &beta[..n],
        &bias[..n],
        &mut c[..n],
    );
    if leak {
        for i in 0..n {
            u[i] = alpha[i] * u[i] + beta[i] * (drive[i] + bias[i]);
        }
    }
    match preset {
        Preset::Drawing => sigmoid_slice(u, c),
        Preset::Seq2Seq => tanh_slice(u, c),
    }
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
    drive: Vec<T>,
    du: Vec<T>,
    gz: Vec<T>,
    gy: Vec<T>,
    /// Partial weight gradient of this chunk.
    pub grad_w: Vec<T>,
    /// Partial loss of this chunk.
    pub loss: f64,
}

impl<T: Real> Chunk<T> {
    pub fn new(lay: &Layout, s0: usize, s: usize, t: usize) -> Self {
        let readout = if lay.has_readout() {
            lay.n_x * s * t
        } else {
            0
        };
        Chunk {
            s0,
            s,
            t,
            z: vec![T::zero(); lay.n_z * s * t],
            y: vec![T::zero(); lay.n_x * s * t],
            e: vec![T::zero(); lay.n_rec * s * t.saturating_sub(1)],
            dout: vec![T::zero(); readout],
            u: vec![T::zero(); lay.n_rec * s],
            drive: vec![T::zero(); lay.n_rec * s],
            du: vec![T::zero(); lay.n_rec * s],
            gz: vec![T::zero(); lay.n_z * s],
            gy: vec![T::zero(); lay.n_x * s],
            grad_w: vec![T::zero(); lay.n_weights()],
            loss: 0.0,
        }
    }

    /// True when the buffers fit this chunk shape.
    pub fn fits(&self, s0: usize, s: usize, t: usize) -> bool {
        self.s0 == s0 && self.s == s && self.t == t
    }

    fn slot_len(&self, lay: &Layout) -> (usize, usize, usize) {
        (lay.n_z * self.s, lay.n_x * self.s, lay.n_rec * self.s)
    }

    /// Runs the network over the chunk's sequences; accumulates the chunk's loss.
    pub fn forward(&mut self, p: &Params<T>, batch: &Batch<T>) {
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

        // Step 0: u_io(0) = 0, u_ctx(0) = u0.
        for j in 0..s {
            let g = self.s0 + j;
            self.u[j * nr..j * nr + nir].fill(T::zero());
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
            // u(t) = α u(t−1) + β (drive + b) and c(t) = act(u(t)) in one pass per column:
            // io rows become y_t, context rows go straight into z slot t.
            let leak = t > 0;
            let zt = &mut cur[..zl];
            let yt = &mut self.y[t * yl..(t + 1) * yl];
            for j in 0..s {
                let u = &mut self.u[j * nr..(j + 1) * nr];
                let d = &self.drive[j * nr..(j + 1) * nr];
                let (u_io, u_ctx) = u.split_at_mut(nir);
                let (d_io, d_ctx) = d.split_at(nir);
                let (a_io, a_ctx) = alpha.split_at(nir);
                let (b_io, b_ctx) = beta.split_at(nir);
                let (bias_io, bias_ctx) = bias.split_at(nir);
                let y_io = &mut yt[j * nx..j * nx + nir];
                leaky_step(preset, leak, u_io, d_io, a_io, b_io, bias_io, y_io);
                let z_ctx = &mut zt[j * nz + nx..(j + 1) * nz];
                leaky_step(preset, leak, u_ctx, d_ctx, a_ctx, b_ctx, bias_ctx, z_ctx);
            }
            if let Some((wo, bo)) = v.readout {
                // y_t = tanh(Wo c_fast(t) + bo)
                let nf = lay.config.n_fast;
                let zt = &self.z[t * zl..(t + 1) * zl];
                let cf = MatRef::from_column_major_slice(zt, nz, s).subrows(nx, nf);
                let yt = &mut self.y[t * yl..(t + 1) * yl];
                let ym = MatMut::from_column_major_slice_mut(yt, nx, s);
                matmul(ym, Accum::Replace, wo, cf, T::one(), Par::Seq);
                for col in yt.chunks_exact_mut(nx) {
                    for (v, b) in col.iter_mut().zip(bo) {
                        *v = tanh(*v + *b);
                    }
                }
            }
            // Loss of y_t and the next input x̃_t.
            let (zt, yt) = (
                &mut self.z[t * zl..(t + 1) * zl],
                &self.y[t * yl..(t + 1) * yl],
            );
            for j in 0..s {
                let g = self.s0 + j;
                let (x, m) = (batch.x(t, g), batch.mask(t, g));
                let sw = batch.seq_weight(g);
                let mut seq_loss = T::zero();
                for i in 0..nx {
                    let y = yt[j * nx + i];
                    if t > 0 && m[i] > T::zero() {
                        let d = y - x[i];
                        seq_loss += d * d;
                    }
                    let fed = if t == 0 { m[i] } else { m[i] * ratio[i] };
                    zt[j * nz + i] = if fed > T::zero() {
                        y + fed * (x[i] - y)
                    } else {
                        y
                    };
                }
                loss += (sw * seq_loss).as_f64();
            }
        }
        self.loss = loss;
    }

    /// Back-propagates through time after [`Chunk::forward`]; writes ∂L/∂u0 of the chunk's
    /// sequences into `grad_u0` (n_ctx × s, the chunk's own columns) and, when `weights` is set,
    /// the chunk's weight gradient into `grad_w`.
    pub fn backward(&mut self, p: &Params<T>, batch: &Batch<T>, grad_u0: &mut [T], weights: bool) {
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
        let ratio = batch.ratio();
        let feeds_back = batch.output_feeds_input();
        let two = T::of(2.0);
        self.du.fill(T::zero());
        self.gz.fill(T::zero());

        for t in (0..tt).rev() {
            // ∂L/∂y_t: its own error plus what flowed back through x̃_t = ... + (1 − m r) y_t.
            let yt = &self.y[t * yl..(t + 1) * yl];
            for j in 0..s {
                let g = self.s0 + j;
                let (x, m) = (batch.x(t, g), batch.mask(t, g));
                let sw = batch.seq_weight(g);
                for i in 0..nx {
                    let fed = if t == 0 { m[i] } else { m[i] * ratio[i] };
                    let mut gy = (T::one() - fed) * self.gz[j * nz + i];
                    if t > 0 && m[i] > T::zero() {
                        gy += two * sw * (yt[j * nx + i] - x[i]);
                    }
                    self.gy[j * nx + i] = gy;
                }
            }
            if let Some(wo) = wo {
                let dt = &mut self.dout[t * yl..(t + 1) * yl];
                for k in 0..yl {
                    dt[k] = self.gy[k] * act_grad(preset, yt[k]);
                }
                let gz =
                    MatMut::from_column_major_slice_mut(&mut self.gz, nz, s).subrows_mut(nx, nf);
                let dm = MatRef::from_column_major_slice(&*dt, nx, s);
                matmul(gz, Accum::Add, wo.transpose(), dm, T::one(), Par::Seq);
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
                break;
            }
            let et = &mut self.e[(t - 1) * el..t * el];
            for j in 0..s {
                let (du_io, du_ctx) = self.du[j * nr..(j + 1) * nr].split_at_mut(nir);
                let (e_io, e_ctx) = et[j * nr..(j + 1) * nr].split_at_mut(nir);
                let (a_io, a_ctx) = alpha.split_at(nir);
                let (b_io, b_ctx) = beta.split_at(nir);
                let y_io = &yt[j * nx..j * nx + nir];
                let gy_io = &self.gy[j * nx..j * nx + nir];
                leaky_grad(preset, y_io, gy_io, a_io, b_io, du_io, e_io);
                let ctx = j * nz + nx..(j + 1) * nz;
                let (c_ctx, g_ctx) = (&zt[ctx.clone()], &self.gz[ctx]);
                leaky_grad(preset, c_ctx, g_ctx, a_ctx, b_ctx, du_ctx, e_ctx);
            }
            // ∂L/∂z_t = Wᵀ e. Under full teacher forcing no gradient reaches x̃ (it is data), so
            // its rows are skipped (they stay 0).
            let em = MatRef::from_column_major_slice(&*et, nr, s);
            let gz = MatMut::from_column_major_slice_mut(&mut self.gz, nz, s);
            let skip = if feeds_back { 0 } else { nx };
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
                row_sums(&self.e[..el * steps], nr, gb);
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
