//! The floating-point types the core runs in (f32 and f64).

/// A real scalar the MTRNN can run in: faer's field (for its matrix products) plus the usual
/// elementary functions.
pub trait Real:
    faer::traits::RealField
    + num_traits::Float
    + Default
    + Copy
    + Send
    + Sync
    + std::fmt::Debug
    + 'static
{
    /// Converts from f64 (rounding for f32).
    fn of(v: f64) -> Self;
    /// Converts to f64 (exact).
    fn as_f64(self) -> f64;
}

impl Real for f32 {
    #[inline]
    fn of(v: f64) -> Self {
        v as f32
    }
    #[inline]
    fn as_f64(self) -> f64 {
        f64::from(self)
    }
}

impl Real for f64 {
    #[inline]
    fn of(v: f64) -> Self {
        v
    }
    #[inline]
    fn as_f64(self) -> f64 {
        self
    }
}
