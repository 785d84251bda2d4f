//! Optimisers: plain gradient descent (paper 1 eq. 4–5) and Adam (paper 2), with separate
//! learning rates for the weights and the initial states, and optional global-norm clipping.

use crate::error::{MtrnnError, Result};
use crate::real::Real;

/// The update rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// w ← w − α ∂L/∂w, u0 ← u0 − β ∂L/∂u0.
    Sgd,
    /// Adam (Kingma & Ba) with bias correction, as in PyTorch.
    Adam {
        /// Decay of the first moment.
        beta1: f64,
        /// Decay of the second moment.
        beta2: f64,
        /// Added to the root of the second moment.
        eps: f64,
    },
}

impl Method {
    /// Paper 2's Adam: β1 = 0.9, β2 = 0.99, ε = 1e-8.
    pub fn adam() -> Self {
        Method::Adam {
            beta1: 0.9,
            beta2: 0.99,
            eps: 1e-8,
        }
    }
}

/// How to optimise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Update rule.
    pub method: Method,
    /// Learning rate of the weights and biases (α).
    pub lr: f64,
    /// Learning rate of the initial states (β of paper 1).
    pub lr_u0: f64,
    /// Rescale the gradient to this global L2 norm when it is larger.
    pub clip: Option<f64>,
}

impl Settings {
    /// Checks rates (finite, ≥ 0), Adam's constants and the clipping norm.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [("lr", self.lr), ("lr_u0", self.lr_u0)] {
            if !v.is_finite() || v < 0.0 {
                return Err(MtrnnError::Config(format!(
                    "{name} must be finite and ≥ 0, got {v}"
                )));
            }
        }
        if let Method::Adam { beta1, beta2, eps } = self.method {
            for (name, b) in [("beta1", beta1), ("beta2", beta2)] {
                if !(0.0..1.0).contains(&b) {
                    return Err(MtrnnError::Config(format!(
                        "{name} must lie in [0, 1), got {b}"
                    )));
                }
            }
            if !(eps > 0.0 && eps.is_finite()) {
                return Err(MtrnnError::Config(format!("eps must be > 0, got {eps}")));
            }
        }
        if let Some(c) = self.clip {
            if !(c > 0.0 && c.is_finite()) {
                return Err(MtrnnError::Config(format!("clip must be > 0, got {c}")));
            }
        }
        Ok(())
    }
}

/// Which parameter groups an optimisation changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Trainable {
    /// Weights and biases.
    pub weights: bool,
    /// Initial states of the fast context.
    pub u0_fast: bool,
    /// Initial states of the slow context.
    pub u0_slow: bool,
}

impl Trainable {
    /// Everything (training).
    pub const ALL: Trainable = Trainable {
        weights: true,
        u0_fast: true,
        u0_slow: true,
    };
}

/// Moments and step count of Adam (empty for SGD or before the first step).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct State<T> {
    /// Number of updates taken.
    pub step: u64,
    /// First moments of the weights.
    pub m_w: Vec<T>,
    /// Second moments of the weights.
    pub v_w: Vec<T>,
    /// First moments of the initial states.
    pub m_u0: Vec<T>,
    /// Second moments of the initial states.
    pub v_u0: Vec<T>,
}

impl<T: Real> State<T> {
    /// Applies one update to `weights` and `u0` from gradients that already hold zeros for the
    /// groups not being trained. Nothing changes, and [`MtrnnError::Diverged`] is returned, when
    /// a parameter is already non-finite or the update would make one so (e.g. an SGD step that
    /// overflows).
    pub fn apply(
        &mut self,
        settings: &Settings,
        weights: &mut [T],
        u0: &mut [T],
        grad_w: &mut [T],
        grad_u0: &mut [T],
    ) -> Result<()> {
        if let Some(max_norm) = settings.clip {
            let sq: f64 = grad_w
                .iter()
                .chain(grad_u0.iter())
                .map(|g| g.as_f64().powi(2))
                .sum();
            let norm = sq.sqrt();
            if norm > max_norm {
                let scale = T::of(max_norm / norm);
                grad_w
                    .iter_mut()
                    .chain(grad_u0.iter_mut())
                    .for_each(|g| *g *= scale);
            }
        }
        let step = self.step + 1;
        let (lr, lr_u0) = (T::of(settings.lr), T::of(settings.lr_u0));
        match settings.method {
            Method::Sgd => {
                // A dry run first: the update is applied only if every new value is finite.
                for write in [false, true] {
                    let ok = sgd(weights, grad_w, lr, write) & sgd(u0, grad_u0, lr_u0, write);
                    if !ok {
                        return Err(diverged(step));
                    }
                }
            }
            Method::Adam { beta1, beta2, eps } => {
                let k = step as i32;
                let c = AdamConstants {
                    b1: T::of(beta1),
                    b2: T::of(beta2),
                    corr1: T::of(1.0 - beta1.powi(k)),
                    corr2_sqrt: T::of((1.0 - beta2.powi(k)).sqrt()),
                    eps: T::of(eps),
                };
                resize(&mut self.m_w, weights.len());
                resize(&mut self.v_w, weights.len());
                resize(&mut self.m_u0, u0.len());
                resize(&mut self.v_u0, u0.len());
                for write in [false, true] {
                    let ok = adam(weights, grad_w, &mut self.m_w, &mut self.v_w, lr, &c, write)
                        & adam(
                            u0,
                            grad_u0,
                            &mut self.m_u0,
                            &mut self.v_u0,
                            lr_u0,
                            &c,
                            write,
                        );
                    if !ok {
                        return Err(diverged(step));
                    }
                }
            }
        }
        self.step = step;
        Ok(())
    }
}

fn diverged(step: u64) -> MtrnnError {
    MtrnnError::Diverged(format!(
        "update {step} would leave a non-finite parameter (or one already is); parameters are \
         those before this update — lower the learning rate or clip gradients"
    ))
}

fn resize<T: Real>(v: &mut Vec<T>, n: usize) {
    if v.len() != n {
        v.clear();
        v.resize(n, T::zero());
    }
}

/// p ← p − lr g; with `write` false only reports whether every result (and p) would be finite.
fn sgd<T: Real>(p: &mut [T], g: &[T], lr: T, write: bool) -> bool {
    let mut ok = true;
    for (p, g) in p.iter_mut().zip(g) {
        let new = *p - lr * *g;
        ok &= new.is_finite() && p.is_finite();
        if write {
            *p = new;
        }
    }
    ok
}

struct AdamConstants<T> {
    b1: T,
    b2: T,
    corr1: T,
    corr2_sqrt: T,
    eps: T,
}

/// One Adam step; with `write` false only reports whether every result would be finite.
fn adam<T: Real>(
    p: &mut [T],
    g: &[T],
    m: &mut [T],
    v: &mut [T],
    lr: T,
    c: &AdamConstants<T>,
    write: bool,
) -> bool {
    let step = lr / c.corr1;
    let mut ok = true;
    for i in 0..p.len() {
        let mi = c.b1 * m[i] + (T::one() - c.b1) * g[i];
        let vi = c.b2 * v[i] + (T::one() - c.b2) * g[i] * g[i];
        let denom = vi.sqrt() / c.corr2_sqrt + c.eps;
        let new = p[i] - step * mi / denom;
        ok &= new.is_finite() && p[i].is_finite();
        if write {
            m[i] = mi;
            v[i] = vi;
            p[i] = new;
        }
    }
    ok
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two Adam steps on f(p) = p²/2 (g = p), computed by hand.
    #[test]
    fn adam_matches_hand_computed_steps() {
        let s = Settings {
            method: Method::Adam {
                beta1: 0.9,
                beta2: 0.99,
                eps: 1e-8,
            },
            lr: 0.1,
            lr_u0: 0.0,
            clip: None,
        };
        let mut st = State::<f64>::default();
        let mut p = vec![1.0];
        let mut u = vec![];
        let mut g = vec![1.0];
        st.apply(&s, &mut p, &mut u, &mut g, &mut [])
            .expect("finite");
        // step 1: m = 0.1, v = 0.01, m̂ = 1, v̂ = 1 → p = 1 − 0.1·1/(1 + 1e-8)
        let p1 = 1.0 - 0.1 / (1.0 + 1e-8);
        assert!((p[0] - p1).abs() < 1e-15);
        let mut g = vec![p1];
        st.apply(&s, &mut p, &mut u, &mut g, &mut [])
            .expect("finite");
        let m = 0.9 * 0.1 + 0.1 * p1;
        let v = 0.99 * 0.01 + 0.01 * p1 * p1;
        let (mh, vh) = (m / (1.0 - 0.81), v / (1.0 - 0.9801));
        let p2 = p1 - 0.1 * mh / (vh.sqrt() + 1e-8);
        assert!((p[0] - p2).abs() < 1e-14, "{} vs {}", p[0], p2);
    }

    #[test]
    fn sgd_uses_separate_rates_and_clipping_scales_globally() {
        let s = Settings {
            method: Method::Sgd,
            lr: 0.5,
            lr_u0: 2.0,
            clip: Some(1.0),
        };
        let mut st = State::<f64>::default();
        let (mut w, mut u) = (vec![0.0], vec![0.0]);
        let (mut gw, mut gu) = (vec![3.0], vec![4.0]); // norm 5 → scaled to 0.6, 0.8
        st.apply(&s, &mut w, &mut u, &mut gw, &mut gu)
            .expect("finite");
        assert!((w[0] + 0.3).abs() < 1e-15 && (u[0] + 1.6).abs() < 1e-15);
    }

    #[test]
    fn settings_are_validated() {
        let mut s = Settings {
            method: Method::adam(),
            lr: 0.01,
            lr_u0: 0.01,
            clip: None,
        };
        assert!(s.validate().is_ok());
        s.lr = -1.0;
        assert!(s.validate().is_err());
        s.lr = 0.01;
        s.method = Method::Adam {
            beta1: 1.0,
            beta2: 0.99,
            eps: 1e-8,
        };
        assert!(s.validate().is_err());
    }
}
