//! The floating-point types the core runs in (f32 and f64), and the activation functions.
//!
//! The activations are branch-free loops over slices so that the compiler vectorises them: the
//! elementwise work of a step would otherwise cost more than its matrix product. libm's own
//! `tanhf`/`expm1f` are also compiled with legacy SSE encodings that pay the SSE/AVX transition
//! penalty after faer's AVX-512 kernels.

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
    /// e^x, branch-free (vectorisable), relative error below 1e-15 (f64) or correctly rounded
    /// to f32 in almost all cases; arguments are clamped to [−708, 709] (NaN stays NaN).
    fn exp_vec(self) -> Self;
    /// tanh, branch-free (vectorisable): f64 through [`exp_vec`](Real::exp_vec) (relative
    /// error below 1e-14), f32 by a rational minimax approximation (no exponential; absolute
    /// error below 1e-6, |tanh| ≤ 1). NaN stays NaN.
    fn tanh_vec(self) -> Self;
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
    #[inline(always)]
    fn exp_vec(self) -> Self {
        exp_f32(self)
    }
    #[inline(always)]
    fn tanh_vec(self) -> Self {
        tanh_f32(self)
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
    #[inline(always)]
    fn exp_vec(self) -> Self {
        exp_f64(self)
    }
    #[inline(always)]
    fn tanh_vec(self) -> Self {
        tanh_exp(self)
    }
}

/// e^x = 2^k · e^r with k = round(x / ln 2), |r| ≤ ln 2 / 2; e^r by a degree-12 Taylor
/// polynomial (truncation below 4e-16), 2^k built directly in the exponent bits.
#[inline(always)]
fn exp_f64(x: f64) -> f64 {
    const LOG2E: f64 = std::f64::consts::LOG2_E;
    const LN2_HI: f64 = 6.931_471_803_691_238e-1;
    const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
    const ROUND: f64 = 6_755_399_441_055_744.0; // 1.5 · 2^52: adding it rounds to an integer
    let x = x.clamp(-708.0, 709.0); // NaN stays NaN, so divergence is never hidden
    let k = (x * LOG2E + ROUND) - ROUND;
    let r = (x - k * LN2_HI) - k * LN2_LO;
    let mut p = 1.0 / 479_001_600.0;
    for c in [
        1.0 / 39_916_800.0,
        1.0 / 3_628_800.0,
        1.0 / 362_880.0,
        1.0 / 40_320.0,
        1.0 / 5_040.0,
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
        1.0,
        1.0,
    ] {
        p = p * r + c;
    }
    // k + 1023 as the low bits of a double in [2^52, 2^53), shifted into the exponent field.
    let biased = (k + (1023.0 + 4_503_599_627_370_496.0)).to_bits();
    p * f64::from_bits(biased << 52)
}

/// The same scheme in f32: degree-7 polynomial on |r| ≤ ln 2 / 2 (truncation below 2e-9),
/// arguments clamped to [−87, 88].
#[inline(always)]
fn exp_f32(x: f32) -> f32 {
    const LOG2E: f32 = std::f32::consts::LOG2_E;
    const LN2_HI: f32 = 0.693_145_75;
    const LN2_LO: f32 = 1.428_606_8e-6;
    const ROUND: f32 = 12_582_912.0; // 1.5 · 2^23
    let x = x.clamp(-87.0, 88.0); // NaN stays NaN
    let k = (x * LOG2E + ROUND) - ROUND;
    let r = (x - k * LN2_HI) - k * LN2_LO;
    let mut p = 1.0 / 5_040.0;
    for c in [
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
        1.0,
        1.0,
    ] {
        p = p * r + c;
    }
    let biased = (k + (127.0 + 8_388_608.0)).to_bits();
    p * f32::from_bits(biased << 23)
}

/// tanh in f32 as p(x)/q(x), odd degree-13 over even degree-6 (the minimax approximation of
/// Eigen's `ptanh_float`), on x clamped to ±7.9988 (where the quotient reaches 1) and x itself
/// below |x| = 4e-4. Fused multiply-adds throughout, one division, no exponential.
#[inline(always)]
#[allow(clippy::excessive_precision)] // the published coefficients
fn tanh_f32(u: f32) -> f32 {
    const CLAMP: f32 = 7.998_811_7;
    let x = u.clamp(-CLAMP, CLAMP); // NaN stays NaN
    let x2 = x * x;
    let mut p = x2.mul_add(-2.760_768_5e-16, 2.000_187_9e-13);
    for c in [
        -8.604_671_5e-11,
        5.122_297e-8,
        1.485_722_4e-5,
        6.372_619_3e-4,
        4.893_524_6e-3,
    ] {
        p = x2.mul_add(p, c);
    }
    let p = x * p;
    let mut q = x2.mul_add(1.198_258_4e-6, 1.185_347_1e-4);
    for c in [2.268_434_6e-3, 4.893_525_2e-3] {
        q = x2.mul_add(q, c);
    }
    if u.abs() < 4e-4 {
        u
    } else {
        p / q
    }
}

/// c = sigmoid(u) elementwise.
pub(crate) fn sigmoid_slice<T: Real>(u: &[T], c: &mut [T]) {
    for (c, u) in c.iter_mut().zip(u) {
        *c = T::one() / (T::one() + (-*u).exp_vec());
    }
}

/// c = tanh(u) elementwise: (1 − e^{−2|u|}) / (1 + e^{−2|u|}) with the sign of u, and a Taylor
/// series below |u| = 1/16 where that quotient would lose digits.
pub(crate) fn tanh_slice<T: Real>(u: &[T], c: &mut [T]) {
    for (c, u) in c.iter_mut().zip(u) {
        *c = u.tanh_vec();
    }
}

/// tanh of one value (see [`tanh_slice`]).
#[inline(always)]
pub(crate) fn tanh<T: Real>(u: T) -> T {
    u.tanh_vec()
}

/// tanh through the exponential (the f64 one; see [`tanh_slice`]).
#[inline(always)]
fn tanh_exp<T: Real>(u: T) -> T {
    let a = u.abs();
    let e = (T::of(-2.0) * a).exp_vec();
    let big = (T::one() - e) / (T::one() + e);
    let a2 = u * u;
    let p = T::of(62.0 / 2835.0);
    let p = p * a2 - T::of(17.0 / 315.0);
    let p = p * a2 + T::of(2.0 / 15.0);
    let p = p * a2 - T::of(1.0 / 3.0);
    let small = a + a * a2 * p;
    let t = if a < T::of(0.0625) { small } else { big };
    if u < T::zero() {
        -t
    } else {
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_matches_libm() {
        let mut worst: f64 = 0.0;
        for k in -70_000..=70_000 {
            let x = k as f64 * 0.01 + 1e-9;
            let (a, b) = (x.exp_vec(), x.exp());
            worst = worst.max(((a - b) / b).abs());
        }
        assert!(worst < 2e-15, "worst relative error {worst}");
        assert!(f64::NAN.exp_vec().is_nan());
        assert!((-1e4f64).exp_vec() < 1e-300 && (1e4f64).exp_vec() > 1e300);
        let mut worst32: f64 = 0.0;
        for k in -8_600..=8_700 {
            let x = k as f32 * 0.01 + 1e-4;
            let (a, b) = (f64::from(x.exp_vec()), f64::from(x).exp());
            worst32 = worst32.max(((a - b) / b).abs());
        }
        assert!(worst32 < 3e-7, "f32 worst relative error {worst32}");
        assert!(f32::NAN.exp_vec().is_nan());
    }

    #[test]
    fn tanh_matches_libm() {
        let mut worst: f64 = 0.0;
        for k in -20_000..=20_000 {
            let u = k as f64 * 1e-3 + 1e-7;
            let (a, b) = (tanh(u), u.tanh());
            worst = worst.max((a - b).abs() / b.abs().max(1e-300));
        }
        assert!(worst < 1e-14, "worst relative error {worst}");
        assert_eq!(tanh(0.0f64), 0.0);
        assert!((tanh(40.0f32) - 1.0).abs() < 1e-7 && (tanh(-40.0f64) + 1.0).abs() < 1e-15);
        assert!(tanh(f64::NAN).is_nan());
    }

    #[test]
    fn tanh_f32_is_close_and_bounded() {
        let mut worst: f64 = 0.0;
        let mut worst_rel: f64 = 0.0;
        for k in -200_000..=200_000 {
            let u = k as f32 * 1e-4 + 1e-6;
            let (a, b) = (f64::from(tanh(u)), f64::from(u).tanh());
            worst = worst.max((a - b).abs());
            worst_rel = worst_rel.max((a - b).abs() / b.abs());
            assert!(a.abs() <= 1.0, "|tanh({u})| = {a} > 1");
        }
        assert!(worst < 1e-6, "f32 worst absolute error {worst}");
        assert!(worst_rel < 2e-6, "f32 worst relative error {worst_rel}");
        assert!(tanh(f32::NAN).is_nan());
        assert_eq!(tanh(0.0f32), 0.0);
        assert_eq!(tanh(1e30f32), 1.0);
        assert_eq!(tanh(-1e30f32), -1.0);
        assert!((tanh(1e-30f32) - 1e-30).abs() < 1e-36);
    }
}
