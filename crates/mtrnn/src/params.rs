//! Learnable parameters: the flat weight vector and the per-sequence initial states.

use crate::config::{Layout, Tensor};
use crate::error::{MtrnnError, Result};
use crate::real::Real;
use crate::size::{checked_len, zeros};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

/// One named parameter: (canonical name, row-major values, rows, columns).
pub type NamedBlock<T> = (&'static str, Vec<T>, usize, usize);

/// All learnable numbers of a network.
///
/// `weights` is `[W (n_rec × n_z, column-major); b (n_rec); Wo (n_io × n_fast); bo (n_io)]`
/// (the readout only for `seq2seq`); `u0` is `n_ctx × n_seq` column-major, column s being
/// `[u0_fast[s]; u0_slow[s]]`, the initial internal state of sequence s.
///
/// Invariants, held by every constructor and setter: the vectors have the layout's lengths,
/// `n_seq` ≥ 1, every value is finite, the blocks the preset leaves unconnected are zero, and so
/// are the biases when the configuration has none.
#[derive(Debug, Clone, PartialEq)]
pub struct Params<T> {
    pub(crate) layout: Layout,
    pub(crate) weights: Vec<T>,
    pub(crate) u0: Vec<T>,
    pub(crate) n_seq: usize,
}

impl<T: Real> Params<T> {
    /// Seeded initialisation. Each connected weight of a unit is drawn from U(−1/√k, 1/√k), k the
    /// number of inputs connected to that unit (the readout likewise with k = n_fast); biases and
    /// initial states start at 0. Structurally unconnected blocks are 0.
    pub fn init(layout: Layout, n_seq: usize, seed: u64) -> Result<Self> {
        if n_seq == 0 {
            return Err(MtrnnError::Shape(
                "a network needs at least one sequence".into(),
            ));
        }
        let n_u0 = checked_len("the initial-state table", &[layout.n_ctx, n_seq])?;
        let mut weights = zeros(
            "the weights",
            checked_len("the weights", &[layout.n_weights()])?,
        )?;
        let u0 = zeros("the initial-state table", n_u0)?;
        let mut rng = Pcg64::seed_from_u64(seed);
        let blocks = layout.blocks();
        let mut fan_in = vec![0usize; layout.n_rec];
        for b in blocks.iter().filter(|b| b.tensor == Tensor::W) {
            for r in 0..b.nrows {
                fan_in[b.row + r] += b.ncols;
            }
        }
        for b in &blocks {
            if !matches!(b.tensor, Tensor::W | Tensor::Wo) {
                continue;
            }
            for c in 0..b.ncols {
                for r in 0..b.nrows {
                    let k = match b.tensor {
                        Tensor::W => fan_in[b.row + r],
                        _ => layout.config.n_fast,
                    };
                    let bound = 1.0 / (k as f64).sqrt();
                    let v: f64 = rng.random_range(-bound..bound);
                    weights[layout.index(b, r, c)] = T::of(v);
                }
            }
        }
        Ok(Params {
            layout,
            weights,
            u0,
            n_seq,
        })
    }

    /// Parameters from their flat vectors (laid out as described on [`Params`]), checked
    /// against every invariant: [`MtrnnError::Shape`] for wrong lengths, [`MtrnnError::NonFinite`]
    /// for NaN or infinity, [`MtrnnError::Config`] for a non-zero unconnected weight or bias.
    pub fn new(layout: Layout, weights: Vec<T>, u0: Vec<T>, n_seq: usize) -> Result<Self> {
        if weights.len() != layout.n_weights() {
            return Err(MtrnnError::Shape(format!(
                "the weight vector needs {} values, got {}",
                layout.n_weights(),
                weights.len()
            )));
        }
        if let Some(v) = weights.iter().find(|v| !v.is_finite()) {
            return Err(MtrnnError::NonFinite(format!("a weight holds {v:?}")));
        }
        let fixed = fixed_zeros(&layout);
        if let Some(i) = fixed.iter().position(|&i| weights[i] != T::zero()) {
            return Err(MtrnnError::Config(format!(
                "weight {} is unconnected (or a bias of a network without biases) and must be 0",
                fixed[i]
            )));
        }
        let empty = Params {
            layout,
            weights,
            u0: Vec::new(),
            n_seq: 0,
        };
        empty.with_u0(u0, n_seq)
    }

    /// Where each named block lives.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The flat weight vector.
    pub fn weights(&self) -> &[T] {
        &self.weights
    }

    /// Initial internal states, one column of n_ctx values per sequence.
    pub fn u0(&self) -> &[T] {
        &self.u0
    }

    /// Number of sequences (columns of `u0`).
    pub fn n_seq(&self) -> usize {
        self.n_seq
    }

    /// The same weights with other initial states (`u0`: n_ctx × n_seq column-major).
    pub fn with_u0(&self, u0: Vec<T>, n_seq: usize) -> Result<Self> {
        if n_seq == 0 || Some(u0.len()) != self.layout.n_ctx.checked_mul(n_seq) {
            return Err(MtrnnError::Shape(format!(
                "initial states need {} values per sequence for {n_seq} sequences, got {} values",
                self.layout.n_ctx,
                u0.len()
            )));
        }
        if let Some(v) = u0.iter().find(|v| !v.is_finite()) {
            return Err(MtrnnError::NonFinite(format!(
                "an initial state holds {v:?}"
            )));
        }
        Ok(Params {
            layout: self.layout.clone(),
            weights: self.weights.clone(),
            u0,
            n_seq,
        })
    }

    /// Copies a named block out, row-major (`nrows × ncols`); `u0_fast`/`u0_slow` are (n_seq × n).
    pub fn get(&self, name: &str) -> Result<(Vec<T>, usize, usize)> {
        self.extract(name, &self.weights, &self.u0)
    }

    /// Splits a weight-shaped and a u0-shaped vector (e.g. gradients) into the named blocks,
    /// in the order of [`Params::names`]: (name, row-major values, nrows, ncols).
    pub fn split_named(&self, weights: &[T], u0: &[T]) -> Result<Vec<NamedBlock<T>>> {
        if weights.len() != self.weights.len() || u0.len() != self.u0.len() {
            return Err(MtrnnError::Shape(
                "vectors do not match this network's parameters".into(),
            ));
        }
        self.names()
            .into_iter()
            .map(|name| {
                let (v, r, c) = self.extract(name, weights, u0)?;
                Ok((name, v, r, c))
            })
            .collect()
    }

    fn extract(&self, name: &str, weights: &[T], u0: &[T]) -> Result<(Vec<T>, usize, usize)> {
        if let Some((start, n)) = self.u0_rows(name) {
            let nctx = self.layout.n_ctx;
            let mut out = Vec::with_capacity(self.n_seq * n);
            for s in 0..self.n_seq {
                out.extend_from_slice(&u0[s * nctx + start..s * nctx + start + n]);
            }
            return Ok((out, self.n_seq, n));
        }
        let b = self.block(name)?;
        let mut out = Vec::with_capacity(b.nrows * b.ncols);
        for r in 0..b.nrows {
            for c in 0..b.ncols {
                out.push(weights[self.layout.index(&b, r, c)]);
            }
        }
        Ok((out, b.nrows, b.ncols))
    }

    /// Overwrites a named block from row-major values of its exact shape. For `u0_*` the number
    /// of rows must equal the current number of sequences. Values must be finite, and a bias of
    /// a network without biases must stay 0.
    pub fn set(&mut self, name: &str, values: &[T], nrows: usize, ncols: usize) -> Result<()> {
        if let Some(v) = values.iter().find(|v| !v.is_finite()) {
            return Err(MtrnnError::NonFinite(format!("{name} holds {v:?}")));
        }
        if let Some((start, n)) = self.u0_rows(name) {
            check_shape(name, (nrows, ncols), (self.n_seq, n), values.len())?;
            let nctx = self.layout.n_ctx;
            for s in 0..self.n_seq {
                self.u0[s * nctx + start..s * nctx + start + n]
                    .copy_from_slice(&values[s * n..(s + 1) * n]);
            }
            return Ok(());
        }
        let b = self.block(name)?;
        check_shape(name, (nrows, ncols), (b.nrows, b.ncols), values.len())?;
        let is_bias = matches!(b.tensor, Tensor::B | Tensor::Bo);
        if is_bias && !self.layout.config.use_bias && values.iter().any(|v| *v != T::zero()) {
            return Err(MtrnnError::Config(format!(
                "{name} must stay 0: the network was configured without biases"
            )));
        }
        for r in 0..b.nrows {
            for c in 0..b.ncols {
                let i = self.layout.index(&b, r, c);
                self.weights[i] = values[r * b.ncols + c];
            }
        }
        Ok(())
    }

    /// Canonical names of this preset's parameters, weights first, then `u0_fast`, `u0_slow`.
    pub fn names(&self) -> Vec<&'static str> {
        let mut names: Vec<_> = self.layout.blocks().iter().map(|b| b.name).collect();
        names.extend(["u0_fast", "u0_slow"]);
        names
    }

    fn u0_rows(&self, name: &str) -> Option<(usize, usize)> {
        let nf = self.layout.config.n_fast;
        match name {
            "u0_fast" => Some((0, nf)),
            "u0_slow" => Some((nf, self.layout.config.n_slow)),
            _ => None,
        }
    }

    fn block(&self, name: &str) -> Result<crate::config::Block> {
        self.layout
            .blocks()
            .into_iter()
            .find(|b| b.name == name)
            .ok_or_else(|| {
                MtrnnError::Config(format!(
                    "{name:?} is not a parameter of the {} preset (it has {:?})",
                    self.layout.config.preset.name(),
                    self.names()
                ))
            })
    }
}

/// Indices of the weights that must stay 0: unconnected blocks of W, and every bias when the
/// configuration has none.
fn fixed_zeros(lay: &Layout) -> Vec<usize> {
    let mut out = Vec::new();
    for ((r0, nr), (c0, nc)) in lay.zero_blocks() {
        for c in c0..c0 + nc {
            out.extend((r0..r0 + nr).map(|r| c * lay.n_rec + r));
        }
    }
    if !lay.config.use_bias {
        for b in lay.blocks() {
            if matches!(b.tensor, Tensor::B | Tensor::Bo) {
                out.extend((0..b.nrows).map(|r| lay.index(&b, r, 0)));
            }
        }
    }
    out
}

fn check_shape(name: &str, got: (usize, usize), want: (usize, usize), len: usize) -> Result<()> {
    if got != want || len != want.0 * want.1 {
        return Err(MtrnnError::Shape(format!(
            "{name} must have shape {want:?}, got {got:?}"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;

    fn layout(use_bias: bool) -> Layout {
        Layout::new(Config {
            use_bias,
            ..Config::drawing(2, 3, 2)
        })
        .expect("valid")
    }

    #[test]
    fn new_checks_lengths_values_and_fixed_zeros() {
        let lay = layout(true);
        let p = Params::<f64>::init(lay.clone(), 2, 1).expect("init");
        let (w, u) = (p.weights().to_vec(), p.u0().to_vec());
        let again = Params::new(lay.clone(), w.clone(), u.clone(), 2).expect("same");
        assert_eq!(again, p);
        let short = Params::new(lay.clone(), w[1..].to_vec(), u.clone(), 2);
        assert!(matches!(short, Err(MtrnnError::Shape(_))));
        assert!(matches!(
            Params::new(lay.clone(), w.clone(), u.clone(), 3),
            Err(MtrnnError::Shape(_))
        ));
        let mut nan = u.clone();
        nan[1] = f64::NAN;
        assert!(matches!(
            Params::new(lay.clone(), w.clone(), nan, 2),
            Err(MtrnnError::NonFinite(_))
        ));
        // Row 0 (io) of W does not read the slow context: column n_x + n_fast is unconnected.
        let mut unconnected = w.clone();
        unconnected[(2 + 3) * lay.n_rec()] = 0.5;
        assert!(matches!(
            Params::new(lay, unconnected, u, 2),
            Err(MtrnnError::Config(_))
        ));
    }

    #[test]
    fn biases_stay_zero_without_biases() {
        let mut p = Params::<f64>::init(layout(false), 1, 0).expect("init");
        assert!(matches!(
            p.set("b_fast", &[0.0, 0.1, 0.0], 3, 1),
            Err(MtrnnError::Config(_))
        ));
        p.set("b_fast", &[0.0; 3], 3, 1).expect("zeros are fine");
        let mut w = p.weights().to_vec();
        let [_, b, ..] = p.layout().offsets();
        w[b] = 1.0;
        let u = p.u0().to_vec();
        assert!(Params::new(p.layout().clone(), w, u, 1).is_err());
    }
}
