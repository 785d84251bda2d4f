//! A batch of sequences with its observation mask and closed-loop ratio, in the core's layout.

use crate::error::{MtrnnError, Result};
use crate::real::Real;
use crate::size::checked_len;

/// Which entries of a batch are observed.
#[derive(Debug, Clone, PartialEq)]
pub enum Mask<T> {
    /// Every entry observed.
    All,
    /// One 0/1 value per dimension, the same for every frame.
    PerDim(Vec<T>),
    /// One 0/1 value per entry, stored time-major (T, S, n) like the data.
    PerFrame(Vec<T>),
}

/// Sequences ready for the network: frames stored time-major, `x[(t·S + s)·n + i]`, so that the
/// frames of one step for all sequences are contiguous.
#[derive(Debug, Clone, PartialEq)]
pub struct Batch<T> {
    pub(crate) n_seq: usize,
    pub(crate) n_steps: usize,
    pub(crate) n_dim: usize,
    x: Vec<T>,
    mask: Mask<T>,
    ones: Vec<T>,
    ratio: Vec<T>,
    seq_weight: Vec<T>,
}

impl<T: Real> Batch<T> {
    /// Builds a batch from sequence-major data `x` of shape (S, T, n), row-major.
    ///
    /// `mask`: `None` (all observed), `n` values (per dimension) or `S·T·n` values (per frame, in
    /// the same (S, T, n) order), each 0 or 1. `ratio`: the closed-loop ratio r, 1 value (scalar)
    /// or `n` values, each in [0, 1]. Entries of `x` where the mask is 0 are never read, so they
    /// may hold NaN (e.g. padding). The loss weight of sequence s is 1 / (S · observed targets of
    /// s in frames 1…T−1), or 0 when it observes none.
    pub fn new(
        x: &[T],
        shape: (usize, usize, usize),
        mask: Option<&[T]>,
        ratio: &[T],
    ) -> Result<Self> {
        let (s, t, n) = shape;
        if s == 0 || t == 0 || n == 0 {
            return Err(MtrnnError::Shape(format!(
                "sequences must be a non-empty (S, T, n) array, got shape ({s}, {t}, {n})"
            )));
        }
        let len = checked_len("a batch", &[s, t, n])?;
        if x.len() != len {
            return Err(MtrnnError::Shape(format!(
                "data holds {} values, not S·T·n = {len}",
                x.len()
            )));
        }
        let mask = match mask {
            None => Mask::All,
            Some(m) if m.len() == n => Mask::PerDim(check_binary(m)?.to_vec()),
            Some(m) if m.len() == len => Mask::PerFrame(time_major(check_binary(m)?, s, t, n)),
            Some(m) => {
                return Err(MtrnnError::Shape(format!(
                "mask must have n = {n} values (per dimension) or S·T·n = {} (per frame), got {}",
                len,
                m.len()
            )))
            }
        };
        let ratio = match ratio.len() {
            1 => vec![ratio[0]; n],
            k if k == n => ratio.to_vec(),
            k => {
                return Err(MtrnnError::Shape(format!(
                    "closed-loop ratio must be a scalar or have n = {n} values, got {k}"
                )))
            }
        };
        if let Some(r) = ratio
            .iter()
            .find(|r| !(**r >= T::zero() && **r <= T::one()))
        {
            return Err(MtrnnError::Config(format!(
                "closed-loop ratio must lie in [0, 1], got {r:?}"
            )));
        }
        let mut batch = Batch {
            n_seq: s,
            n_steps: t,
            n_dim: n,
            x: time_major(x, s, t, n),
            mask,
            ones: vec![T::one(); n],
            ratio,
            seq_weight: vec![T::zero(); s],
        };
        batch.check_observed_finite()?;
        batch.seq_weight = batch.sequence_weights();
        Ok(batch)
    }

    /// Number of sequences S.
    pub fn n_seq(&self) -> usize {
        self.n_seq
    }

    /// Frames per sequence T.
    pub fn n_steps(&self) -> usize {
        self.n_steps
    }

    /// Width of a frame n.
    pub fn n_dim(&self) -> usize {
        self.n_dim
    }

    /// (S, T, n).
    pub fn shape(&self) -> (usize, usize, usize) {
        (self.n_seq, self.n_steps, self.n_dim)
    }

    /// Frame t of sequence s (n values).
    #[inline]
    pub fn x(&self, t: usize, s: usize) -> &[T] {
        let i = (t * self.n_seq + s) * self.n_dim;
        &self.x[i..i + self.n_dim]
    }

    /// Mask of frame t of sequence s (n values).
    #[inline]
    pub fn mask(&self, t: usize, s: usize) -> &[T] {
        match &self.mask {
            Mask::All => &self.ones,
            Mask::PerDim(m) => m,
            Mask::PerFrame(m) => {
                let i = (t * self.n_seq + s) * self.n_dim;
                &m[i..i + self.n_dim]
            }
        }
    }

    /// The closed-loop ratio per dimension.
    #[inline]
    pub fn ratio(&self) -> &[T] {
        &self.ratio
    }

    /// Loss weight of sequence s.
    #[inline]
    pub fn seq_weight(&self, s: usize) -> T {
        self.seq_weight[s]
    }

    /// True when some input x̃_t depends on the network's own output y_t, i.e. not every entry
    /// is observed with closed-loop ratio 1 (pure teacher forcing).
    pub fn output_feeds_input(&self) -> bool {
        let ratio_one = self.ratio.iter().all(|r| *r == T::one());
        let all_observed = match &self.mask {
            Mask::All => true,
            Mask::PerDim(m) | Mask::PerFrame(m) => m.iter().all(|v| *v == T::one()),
        };
        !(ratio_one && all_observed)
    }

    /// True when at least one target (frames 1…T−1) is observed.
    pub fn observes_anything(&self) -> bool {
        self.seq_weight.iter().any(|w| *w > T::zero())
    }

    fn check_observed_finite(&self) -> Result<()> {
        for t in 0..self.n_steps {
            for s in 0..self.n_seq {
                let (x, m) = (self.x(t, s), self.mask(t, s));
                if let Some(i) = (0..self.n_dim).find(|&i| m[i] > T::zero() && !x[i].is_finite()) {
                    return Err(MtrnnError::NonFinite(format!(
                        "sequence {s}, step {t}, dimension {i} is {:?} and not masked out",
                        x[i]
                    )));
                }
            }
        }
        Ok(())
    }

    fn sequence_weights(&self) -> Vec<T> {
        let total = self.n_seq as f64;
        (0..self.n_seq)
            .map(|s| {
                let observed: f64 = (1..self.n_steps)
                    .map(|t| self.mask(t, s).iter().map(|m| m.as_f64()).sum::<f64>())
                    .sum();
                if observed > 0.0 {
                    T::of(1.0 / (total * observed))
                } else {
                    T::zero()
                }
            })
            .collect()
    }
}

fn check_binary<T: Real>(m: &[T]) -> Result<&[T]> {
    match m.iter().find(|v| **v != T::zero() && **v != T::one()) {
        Some(v) => Err(MtrnnError::Config(format!(
            "mask values must be 0 or 1, found {v:?}"
        ))),
        None => Ok(m),
    }
}

fn time_major<T: Real>(v: &[T], s: usize, t: usize, n: usize) -> Vec<T> {
    let mut out = vec![T::zero(); s * t * n];
    for si in 0..s {
        for ti in 0..t {
            let src = (si * t + ti) * n;
            let dst = (ti * s + si) * n;
            out[dst..dst + n].copy_from_slice(&v[src..src + n]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_mask_and_weights() {
        let x: Vec<f64> = (0..2 * 3 * 2).map(|v| v as f64).collect();
        let mut m = vec![1.0; 12];
        m[(3 + 2) * 2] = 0.0; // sequence 1, step 2, dim 0
        m[(3 + 2) * 2 + 1] = 0.0;
        let b = Batch::new(&x, (2, 3, 2), Some(&m), &[0.5]).expect("valid");
        assert_eq!(b.x(2, 1), &[10.0, 11.0]);
        assert_eq!(b.mask(2, 1), &[0.0, 0.0]);
        assert_eq!(b.ratio(), &[0.5, 0.5]);
        assert!((b.seq_weight(0) - 1.0 / (2.0 * 4.0)).abs() < 1e-15);
        assert!((b.seq_weight(1) - 1.0 / (2.0 * 2.0)).abs() < 1e-15);
    }

    #[test]
    fn rejects_bad_input() {
        let x = vec![0.0f64; 6];
        assert!(matches!(
            Batch::new(&x, (1, 3, 3), None, &[1.0]),
            Err(MtrnnError::Shape(_))
        ));
        assert!(matches!(
            Batch::new(&x, (0, 3, 2), None, &[1.0]),
            Err(MtrnnError::Shape(_))
        ));
        assert!(matches!(
            Batch::new(&x, (1, 3, 2), Some(&[0.5, 1.0]), &[1.0]),
            Err(MtrnnError::Config(_))
        ));
        assert!(matches!(
            Batch::new(&x, (1, 3, 2), None, &[1.5]),
            Err(MtrnnError::Config(_))
        ));
        let mut y = x.clone();
        y[3] = f64::NAN;
        assert!(matches!(
            Batch::new(&y, (1, 3, 2), None, &[1.0]),
            Err(MtrnnError::NonFinite(_))
        ));
        // NaN where the mask hides it is fine.
        assert!(Batch::new(&y, (1, 3, 2), Some(&[1.0, 0.0]), &[1.0]).is_ok());
    }
}
