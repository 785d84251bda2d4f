//! Sizes checked before anything is allocated: a layer wider than [`MAX_UNITS`], a buffer of
//! more than [`MAX_VALUES`] values, an overflowing product or a refused allocation is a
//! [`MtrnnError::Config`] naming what was asked for, never a panic or an abort.

use crate::error::{MtrnnError, Result};
use crate::real::Real;

/// The most units one layer may have (2^20).
pub const MAX_UNITS: usize = 1 << 20;

/// The most values one buffer may hold (2^33: 64 GiB of f64, 32 GiB of f32).
pub const MAX_VALUES: usize = 1 << 33;

/// The product of `dims`, or a [`MtrnnError::Config`] naming `what` when it overflows or
/// exceeds [`MAX_VALUES`].
pub fn checked_len(what: &str, dims: &[usize]) -> Result<usize> {
    let len = dims
        .iter()
        .try_fold(1usize, |acc, &d| acc.checked_mul(d))
        .filter(|&n| n <= MAX_VALUES);
    len.ok_or_else(|| {
        let dims: Vec<String> = dims.iter().map(ToString::to_string).collect();
        MtrnnError::Config(format!(
            "{what} would hold {} values, more than the limit of {MAX_VALUES}",
            dims.join(" × ")
        ))
    })
}

/// `len` zeros, or a [`MtrnnError::Config`] naming `what` when the allocator refuses them.
pub fn zeros<T: Real>(what: &str, len: usize) -> Result<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| {
        MtrnnError::Config(format!(
            "{what}: cannot allocate {len} values ({:.1} GiB)",
            (len as f64) * (std::mem::size_of::<T>() as f64) / (1u64 << 30) as f64
        ))
    })?;
    v.resize(len, T::zero());
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn products_that_overflow_or_exceed_the_limit_are_config_errors() {
        assert_eq!(checked_len("w", &[3, 4, 5]), Ok(60));
        assert_eq!(checked_len("w", &[]), Ok(1));
        assert_eq!(checked_len("w", &[MAX_VALUES, 1]), Ok(MAX_VALUES));
        for dims in [[MAX_VALUES, 2], [usize::MAX, 2], [1 << 40, 1 << 40]] {
            match checked_len("the weights", &dims) {
                Err(MtrnnError::Config(m)) => assert!(m.contains("the weights"), "{m}"),
                other => panic!("{other:?}"),
            }
        }
    }

    #[test]
    fn zeros_allocates_or_refuses_without_aborting() {
        assert_eq!(zeros::<f64>("x", 3), Ok(vec![0.0; 3]));
        // more bytes than any address space: the allocator refuses, no abort
        assert!(matches!(
            zeros::<f64>("x", usize::MAX / 4),
            Err(MtrnnError::Config(_))
        ));
    }
}
