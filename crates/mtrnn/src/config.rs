//! Network configurations (the two presets of docs/mtrnn.md) and the memory layout they imply.

use crate::error::{MtrnnError, Result};
use crate::size::MAX_UNITS;

/// Which of docs/mtrnn.md's two MTRNN forms a network has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// Paper 1 (Yamashita–Tani form): io, fast and slow leaky layers, sigmoid everywhere; the io
    /// layer is itself a leaky layer driven by the fast context of the previous step.
    Drawing,
    /// Paper 2 eq. 4: inputs drive the fast layer, tanh everywhere, a readout from the fast
    /// context of the same step.
    Seq2Seq,
}

impl Preset {
    /// The preset's name as used in files and at the Python boundary.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Drawing => "drawing",
            Preset::Seq2Seq => "seq2seq",
        }
    }

    /// Parses a preset name.
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "drawing" => Ok(Preset::Drawing),
            "seq2seq" => Ok(Preset::Seq2Seq),
            other => Err(MtrnnError::Config(format!(
                "unknown preset {other:?} (expected \"drawing\" or \"seq2seq\")"
            ))),
        }
    }
}

/// Where the io layer's internal state starts (`drawing` only).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IoStart {
    /// u_io(0) = 0, so y_0 = sigmoid(0) = 0.5 (paper 1's eq. 1).
    Zero,
    /// u_io(0) = logit(x_0) on the dimensions observed at frame 0 (mask > 0; x_0 clamped to
    /// [1e-6, 1 − 1e-6]) and 0 elsewhere, so y_0 = x_0 there: the io layer starts from the
    /// observed current state instead of the middle of the sigmoid's range.
    Observed,
}

impl IoStart {
    /// The name used in files and at the Python boundary.
    pub fn name(self) -> &'static str {
        match self {
            IoStart::Zero => "zero",
            IoStart::Observed => "observed",
        }
    }

    /// Parses a name.
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "zero" => Ok(IoStart::Zero),
            "observed" => Ok(IoStart::Observed),
            other => Err(MtrnnError::Config(format!(
                "unknown io_start {other:?} (expected \"zero\" or \"observed\")"
            ))),
        }
    }
}

/// Sizes and time constants of a network. `n_io` is the width of a frame (inputs = outputs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config {
    /// The form of the network.
    pub preset: Preset,
    /// Width of a frame x_t (io units for `drawing`, inputs and outputs for `seq2seq`).
    pub n_io: usize,
    /// Fast context units.
    pub n_fast: usize,
    /// Slow context units.
    pub n_slow: usize,
    /// Time constant of the io layer (`drawing` only; ignored by `seq2seq`).
    pub tau_io: f64,
    /// Time constant of the fast context.
    pub tau_fast: f64,
    /// Time constant of the slow context.
    pub tau_slow: f64,
    /// Learn biases (on by default); when off they stay 0.
    pub use_bias: bool,
    /// Where the io layer's internal state starts (`drawing` only; `seq2seq` needs `Zero`).
    pub io_start: IoStart,
    /// `drawing` only: the io layer is also driven by the input x̃_{t−1} (the block `w_io_in`), so
    /// y_t sees the recorded frames up to t − 1 (a one-frame horizon) instead of t − 2.
    pub io_input: bool,
}

impl Config {
    /// Paper 1's form with docs/mtrnn.md's default time constants (io 2, fast 5, slow 70).
    pub fn drawing(n_io: usize, n_fast: usize, n_slow: usize) -> Self {
        Config {
            preset: Preset::Drawing,
            n_io,
            n_fast,
            n_slow,
            tau_io: 2.0,
            tau_fast: 5.0,
            tau_slow: 70.0,
            use_bias: true,
            io_start: IoStart::Zero,
            io_input: false,
        }
    }

    /// Paper 2's form with its time constants (fast 2, slow 64).
    pub fn seq2seq(n_in: usize, n_fast: usize, n_slow: usize) -> Self {
        Config {
            preset: Preset::Seq2Seq,
            n_io: n_in,
            n_fast,
            n_slow,
            tau_io: 1.0,
            tau_fast: 2.0,
            tau_slow: 64.0,
            use_bias: true,
            io_start: IoStart::Zero,
            io_input: false,
        }
    }

    /// Checks sizes (all from 1 to [`MAX_UNITS`]) and time constants (finite, ≥ 1).
    pub fn validate(&self) -> Result<()> {
        for (name, n) in [
            ("n_io", self.n_io),
            ("n_fast", self.n_fast),
            ("n_slow", self.n_slow),
        ] {
            if n == 0 {
                return Err(MtrnnError::Config(format!("{name} must be at least 1")));
            }
            if n > MAX_UNITS {
                return Err(MtrnnError::Config(format!(
                    "{name} = {n} is more than the limit of {MAX_UNITS} units per layer"
                )));
            }
        }
        if self.preset == Preset::Seq2Seq && self.io_start != IoStart::Zero {
            return Err(MtrnnError::Config(
                "io_start \"observed\" needs the drawing preset (seq2seq has no io layer)".into(),
            ));
        }
        if self.preset == Preset::Seq2Seq && self.io_input {
            return Err(MtrnnError::Config(
                "io_input needs the drawing preset (seq2seq has no io layer)".into(),
            ));
        }
        let mut taus = vec![("tau_fast", self.tau_fast), ("tau_slow", self.tau_slow)];
        if self.preset == Preset::Drawing {
            taus.push(("tau_io", self.tau_io));
        }
        for (name, tau) in taus {
            if !tau.is_finite() || tau < 1.0 {
                return Err(MtrnnError::Config(format!(
                    "{name} must be a finite number ≥ 1 (got {tau})"
                )));
            }
        }
        Ok(())
    }
}

/// Where everything lives. The recurrent layers are one matrix product per step:
/// `u_rec(t) = α ⊙ u_rec(t−1) + β ⊙ (W z_t + b)` with `z_t = [x̃_{t−1}; c_fast(t−1); c_slow(t−1)]`,
/// rows of `W` ordered `[io (drawing only); fast; slow]` and columns `[x; fast; slow]`. Blocks
/// that the preset does not connect are structurally zero and never trained. Built only by
/// [`Layout::new`] from a validated [`Config`]; read through its accessors.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    pub(crate) config: Config,
    pub(crate) n_x: usize,
    pub(crate) n_io_rows: usize,
    pub(crate) n_rec: usize,
    pub(crate) n_z: usize,
    pub(crate) n_ctx: usize,
    pub(crate) alpha: Vec<f64>,
    pub(crate) beta: Vec<f64>,
}

/// A rectangular block of a parameter matrix that is a named parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Block {
    /// Canonical name (docs/mtrnn.md).
    pub name: &'static str,
    /// Which flat tensor: `W`, `b`, `Wo` or `bo`.
    pub tensor: Tensor,
    /// First row in that tensor.
    pub row: usize,
    /// First column (0 for vectors).
    pub col: usize,
    /// Number of rows.
    pub nrows: usize,
    /// Number of columns (1 for vectors).
    pub ncols: usize,
}

/// The weight tensors of the flat parameter vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tensor {
    /// Recurrent weights (n_rec × n_z).
    W,
    /// Recurrent biases (n_rec).
    B,
    /// Readout weights (`seq2seq`: n_io × n_fast).
    Wo,
    /// Readout biases (`seq2seq`: n_io).
    Bo,
}

impl Layout {
    /// Builds the layout of a validated configuration.
    pub fn new(config: Config) -> Result<Self> {
        config.validate()?;
        let n_x = config.n_io;
        let n_io_rows = match config.preset {
            Preset::Drawing => config.n_io,
            Preset::Seq2Seq => 0,
        };
        let n_ctx = config.n_fast + config.n_slow;
        let n_rec = n_io_rows + n_ctx;
        let mut taus = vec![config.tau_io; n_io_rows];
        taus.extend(std::iter::repeat_n(config.tau_fast, config.n_fast));
        taus.extend(std::iter::repeat_n(config.tau_slow, config.n_slow));
        Ok(Layout {
            config,
            n_x,
            n_io_rows,
            n_rec,
            n_z: n_x + n_ctx,
            n_ctx,
            alpha: taus.iter().map(|t| 1.0 - 1.0 / t).collect(),
            beta: taus.iter().map(|t| 1.0 / t).collect(),
        })
    }

    /// The configuration this layout was made from.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// Width of a frame.
    pub fn n_x(&self) -> usize {
        self.n_x
    }

    /// Rows of W belonging to the io layer (n_io for `drawing`, 0 for `seq2seq`).
    pub fn n_io_rows(&self) -> usize {
        self.n_io_rows
    }

    /// Rows of W: all leaky units.
    pub fn n_rec(&self) -> usize {
        self.n_rec
    }

    /// Columns of W: the step input z.
    pub fn n_z(&self) -> usize {
        self.n_z
    }

    /// Context units (fast + slow): the rows of one sequence's initial state.
    pub fn n_ctx(&self) -> usize {
        self.n_ctx
    }

    /// Per-row decay α = 1 − 1/τ.
    pub fn alpha(&self) -> &[f64] {
        &self.alpha
    }

    /// Per-row input gain β = 1/τ.
    pub fn beta(&self) -> &[f64] {
        &self.beta
    }

    /// True when the readout is a separate layer (`seq2seq`).
    pub fn has_readout(&self) -> bool {
        self.config.preset == Preset::Seq2Seq
    }

    /// Elements of W.
    pub fn w_len(&self) -> usize {
        self.n_rec * self.n_z
    }

    /// Elements of the readout weights (0 for `drawing`).
    pub fn wo_len(&self) -> usize {
        if self.has_readout() {
            self.n_x * self.config.n_fast
        } else {
            0
        }
    }

    /// Offsets of W, b, Wo, bo in the flat weight vector, and its total length.
    pub fn offsets(&self) -> [usize; 5] {
        let w = 0;
        let b = w + self.w_len();
        let wo = b + self.n_rec;
        let bo = wo + self.wo_len();
        let end = bo + if self.has_readout() { self.n_x } else { 0 };
        [w, b, wo, bo, end]
    }

    /// Length of the flat weight vector (W, b, and the readout for `seq2seq`).
    pub fn n_weights(&self) -> usize {
        self.offsets()[4]
    }

    fn rows_io(&self) -> (usize, usize) {
        (0, self.n_io_rows)
    }
    fn rows_fast(&self) -> (usize, usize) {
        (self.n_io_rows, self.config.n_fast)
    }
    fn rows_slow(&self) -> (usize, usize) {
        (self.n_io_rows + self.config.n_fast, self.config.n_slow)
    }
    fn cols_x(&self) -> (usize, usize) {
        (0, self.n_x)
    }
    fn cols_fast(&self) -> (usize, usize) {
        (self.n_x, self.config.n_fast)
    }
    fn cols_slow(&self) -> (usize, usize) {
        (self.n_x + self.config.n_fast, self.config.n_slow)
    }

    /// The named weight blocks of this preset (every trainable weight is in exactly one).
    pub fn blocks(&self) -> Vec<Block> {
        let w = |name, (row, nrows): (usize, usize), (col, ncols): (usize, usize)| Block {
            name,
            tensor: Tensor::W,
            row,
            col,
            nrows,
            ncols,
        };
        let v = |name, tensor, (row, nrows): (usize, usize)| Block {
            name,
            tensor,
            row,
            col: 0,
            nrows,
            ncols: 1,
        };
        let (fast, slow) = (self.rows_fast(), self.rows_slow());
        let (cx, cf, cs) = (self.cols_x(), self.cols_fast(), self.cols_slow());
        match self.config.preset {
            Preset::Drawing => [
                w("w_io_fast", self.rows_io(), cf),
                w("w_fast_io", fast, cx),
                w("w_fast_fast", fast, cf),
                w("w_fast_slow", fast, cs),
                w("w_slow_fast", slow, cf),
                w("w_slow_slow", slow, cs),
                v("b_io", Tensor::B, self.rows_io()),
                v("b_fast", Tensor::B, fast),
                v("b_slow", Tensor::B, slow),
            ]
            .into_iter()
            .chain(
                self.config
                    .io_input
                    .then(|| w("w_io_in", self.rows_io(), cx)),
            )
            .collect(),
            Preset::Seq2Seq => vec![
                w("w_fast_in", fast, cx),
                w("w_fast_fast", fast, cf),
                w("w_fast_slow", fast, cs),
                w("w_slow_fast", slow, cf),
                w("w_slow_slow", slow, cs),
                Block {
                    name: "w_out_fast",
                    tensor: Tensor::Wo,
                    row: 0,
                    col: 0,
                    nrows: self.n_x,
                    ncols: self.config.n_fast,
                },
                v("b_fast", Tensor::B, fast),
                v("b_slow", Tensor::B, slow),
                v("b_out", Tensor::Bo, (0, self.n_x)),
            ],
        }
    }

    /// Blocks of W that the preset leaves unconnected (kept at zero).
    pub fn zero_blocks(&self) -> Vec<((usize, usize), (usize, usize))> {
        let mut z = vec![(self.rows_slow(), self.cols_x())];
        if self.config.preset == Preset::Drawing {
            if !self.config.io_input {
                z.push((self.rows_io(), self.cols_x()));
            }
            z.push((self.rows_io(), self.cols_slow()));
        }
        z
    }

    /// Flat index of element (row, col) of a block, in the weight vector.
    pub fn index(&self, block: &Block, row: usize, col: usize) -> usize {
        let [w, b, wo, bo, _] = self.offsets();
        let (r, c) = (block.row + row, block.col + col);
        match block.tensor {
            Tensor::W => w + c * self.n_rec + r,
            Tensor::B => b + r,
            Tensor::Wo => wo + c * self.n_x + r,
            Tensor::Bo => bo + r,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_tile_the_connected_weights_exactly_once() {
        for cfg in [Config::drawing(3, 5, 2), Config::seq2seq(4, 6, 3)] {
            let lay = Layout::new(cfg).expect("valid");
            let mut seen = vec![0u8; lay.n_weights()];
            for b in lay.blocks() {
                for r in 0..b.nrows {
                    for c in 0..b.ncols {
                        seen[lay.index(&b, r, c)] += 1;
                    }
                }
            }
            let [w, _, _, _, _] = lay.offsets();
            for ((r0, nr), (c0, nc)) in lay.zero_blocks() {
                for r in r0..r0 + nr {
                    for c in c0..c0 + nc {
                        seen[w + c * lay.n_rec + r] += 1;
                    }
                }
            }
            assert!(seen.iter().all(|&k| k == 1), "{cfg:?}");
        }
    }

    #[test]
    fn rejects_bad_time_constants_and_sizes() {
        let mut c = Config::drawing(2, 3, 4);
        c.tau_slow = 0.5;
        assert!(matches!(Layout::new(c), Err(MtrnnError::Config(_))));
        let mut c = Config::seq2seq(2, 3, 4);
        c.tau_fast = f64::NAN;
        assert!(Layout::new(c).is_err());
        assert!(Layout::new(Config::seq2seq(2, 0, 4)).is_err());
        let mut c = Config::seq2seq(2, 3, 4);
        c.tau_io = 0.0; // unused by seq2seq
        assert!(Layout::new(c).is_ok());
    }
}
