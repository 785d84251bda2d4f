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

    /// The method called `name` (`"adam"` with the given constants, or `"sgd"`, which ignores
    /// them), as named at the Python boundary and in `devdraw.optim.METHODS`.
    pub fn from_name(name: &str, beta1: f64, beta2: f64, eps: f64) -> Result<Self> {
        match name {
            "sgd" => Ok(Method::Sgd),
            "adam" => Ok(Method::Adam { beta1, beta2, eps }),
            other => Err(MtrnnError::Config(format!(
                "unknown optimizer {other:?} (expected \"adam\" or \"sgd\")"
            ))),
        }
    }
}

/// How to optimise: the core's mirror of `devdraw.optim.OptimizerSettings`. Built only by
/// [`OptimizerSettings::new`], which checks every value, so a value of this type is always valid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimizerSettings {
    method: Method,
    lr: f64,
    lr_u0: f64,
    clip: Option<f64>,
}

impl OptimizerSettings {
    /// `method` with learning rate `lr` for the weights and biases (α of paper 1) and `lr_u0` for
    /// the initial states (β of paper 1); `clip` rescales the whole gradient to at most that
    /// global L2 norm. Rates must be finite and ≥ 0, Adam's β in [0, 1), ε and `clip` finite
    /// and > 0; anything else is a [`MtrnnError::Config`].
    pub fn new(method: Method, lr: f64, lr_u0: f64, clip: Option<f64>) -> Result<Self> {
        for (name, v) in [("lr", lr), ("lr_u0", lr_u0)] {
            if !v.is_finite() || v < 0.0 {
                return Err(MtrnnError::Config(format!(
                    "{name} must be finite and ≥ 0, got {v}"
                )));
            }
        }
        if let Method::Adam { beta1, beta2, eps } = method {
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
        if let Some(c) = clip {
            if !(c > 0.0 && c.is_finite()) {
                return Err(MtrnnError::Config(format!("clip must be > 0, got {c}")));
            }
        }
        Ok(OptimizerSettings {
            method,
            lr,
            lr_u0,
            clip,
        })
    }

    /// Paper 2's Adam ([`Method::adam`]) at rate `lr` for weights and initial states, no clipping.
    pub fn adam(lr: f64) -> Result<Self> {
        Self::new(Method::adam(), lr, lr, None)
    }

    /// The update rule.
    pub fn method(&self) -> Method {
        self.method
    }

    /// Learning rate of the weights and biases.
    pub fn lr(&self) -> f64 {
        self.lr
    }

    /// Learning rate of the initial states.
    pub fn lr_u0(&self) -> f64 {
        self.lr_u0
    }

    /// The global gradient norm that updates are clipped to, if any.
    pub fn clip(&self) -> Option<f64> {
        self.clip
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
    /// One initial state shared by every sequence: training starts every sequence from the
    /// states' mean and moves them as one parameter (its gradient the sum of the sequences').
    pub shared_u0: bool,
}

impl Trainable {
    /// Everything (training), each sequence its own initial states.
    pub const ALL: Trainable = Trainable {
        weights: true,
        u0_fast: true,
        u0_slow: true,
        shared_u0: false,
    };
}

/// Which initial states a recognition infers; the weights are always frozen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Inferred {
    /// Fast and slow initial states (`"both"`).
    FastAndSlow,
    /// Slow initial states only, the fast ones kept where they start (`"slow"`).
    SlowOnly,
}

impl Inferred {
    /// `"both"` or `"slow"`, as named at the Python boundary.
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "both" => Ok(Inferred::FastAndSlow),
            "slow" => Ok(Inferred::SlowOnly),
            other => Err(MtrnnError::Config(format!(
                "infer must be \"both\" or \"slow\", got {other:?}"
            ))),
        }
    }

    /// The parameter groups a recognition of these states changes.
    pub fn trainable(self) -> Trainable {
        Trainable {
            weights: false,
            u0_fast: self == Inferred::FastAndSlow,
            u0_slow: true,
            shared_u0: false,
        }
    }
}

/// How to recognise (paper 1): the optimiser (its `lr_u0` is the rate of the initial states;
/// its weight rate is unused), the number of iterations, and which initial states are inferred.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecognitionSettings {
    optimizer: OptimizerSettings,
    n_iterations: usize,
    inferred: Inferred,
}

impl RecognitionSettings {
    /// `n_iterations` updates of the `inferred` initial states by `optimizer`.
    pub fn new(optimizer: OptimizerSettings, n_iterations: usize, inferred: Inferred) -> Self {
        RecognitionSettings {
            optimizer,
            n_iterations,
            inferred,
        }
    }

    /// The optimiser of the initial states.
    pub fn optimizer(&self) -> &OptimizerSettings {
        &self.optimizer
    }

    /// Number of updates.
    pub fn n_iterations(&self) -> usize {
        self.n_iterations
    }

    /// Which initial states are inferred.
    pub fn inferred(&self) -> Inferred {
        self.inferred
    }
}

/// The optimiser's memory across calls: the number of updates taken and Adam's moments (all
/// four empty for SGD or before the first Adam step). Moments are finite, second moments ≥ 0.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct OptimizerState<T> {
    step: u64,
    m_w: Vec<T>,
    v_w: Vec<T>,
    m_u0: Vec<T>,
    v_u0: Vec<T>,
}

impl<T: Real> OptimizerState<T> {
    /// A saved state: `step` updates taken, first and second moments of the weights and of the
    /// initial states. Each pair (first, second) has one length; first
    /// moments must be finite and second moments ≥ 0 (a [`MtrnnError::Shape`] or
    /// [`MtrnnError::NonFinite`] otherwise). [`crate::Network::set_optimizer_state`] checks
    /// that the lengths fit its parameters.
    pub fn from_parts(
        step: u64,
        m_w: Vec<T>,
        v_w: Vec<T>,
        m_u0: Vec<T>,
        v_u0: Vec<T>,
    ) -> Result<Self> {
        if m_w.len() != v_w.len() || m_u0.len() != v_u0.len() {
            return Err(MtrnnError::Shape(format!(
                "optimizer moments must all be empty or come in pairs of one length, got {} / {} \
                 (weights) and {} / {} (initial states)",
                m_w.len(),
                v_w.len(),
                m_u0.len(),
                v_u0.len()
            )));
        }
        let bad_m = m_w.iter().chain(&m_u0).any(|m| !m.is_finite());
        let bad_v = v_w
            .iter()
            .chain(&v_u0)
            .any(|v| v.is_nan() || *v < T::zero());
        if bad_m || bad_v {
            return Err(MtrnnError::NonFinite(
                "optimizer moments must be finite (first) and ≥ 0 (second)".into(),
            ));
        }
        Ok(OptimizerState {
            step,
            m_w,
            v_w,
            m_u0,
            v_u0,
        })
    }

    /// Updates taken so far.
    pub fn step(&self) -> u64 {
        self.step
    }

    /// First moments of the weights.
    pub fn m_w(&self) -> &[T] {
        &self.m_w
    }

    /// Second moments of the weights.
    pub fn v_w(&self) -> &[T] {
        &self.v_w
    }

    /// First moments of the initial states.
    pub fn m_u0(&self) -> &[T] {
        &self.m_u0
    }

    /// Second moments of the initial states.
    pub fn v_u0(&self) -> &[T] {
        &self.v_u0
    }

    /// Whether the moments fit `n_weights` weights and `n_u0` initial-state values.
    pub(crate) fn fits(&self, n_weights: usize, n_u0: usize) -> bool {
        let none = self.m_w.is_empty() && self.m_u0.is_empty();
        none || (self.m_w.len() == n_weights && self.m_u0.len() == n_u0)
    }

    /// Applies one update to `weights` and `u0` from gradients that already hold zeros for the
    /// groups not being trained. Nothing changes, and [`MtrnnError::Diverged`] is returned, when
    /// a parameter is already non-finite or the update would make one so (e.g. an SGD step that
    /// overflows).
    pub fn apply(
        &mut self,
        settings: &OptimizerSettings,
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

    fn adam(lr: f64) -> OptimizerSettings {
        OptimizerSettings::new(Method::adam(), lr, 0.0, None).expect("valid")
    }

    /// Two Adam steps on f(p) = p²/2 (g = p), computed by hand.
    #[test]
    fn adam_matches_hand_computed_steps() {
        let s = adam(0.1);
        let mut st = OptimizerState::<f64>::default();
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
        assert_eq!(st.step(), 2);
        assert!((st.m_w()[0] - m).abs() < 1e-16 && (st.v_w()[0] - v).abs() < 1e-16);
    }

    #[test]
    fn sgd_uses_separate_rates_and_clipping_scales_globally() {
        let s = OptimizerSettings::new(Method::Sgd, 0.5, 2.0, Some(1.0)).expect("valid");
        let mut st = OptimizerState::<f64>::default();
        let (mut w, mut u) = (vec![0.0], vec![0.0]);
        let (mut gw, mut gu) = (vec![3.0], vec![4.0]); // norm 5 → scaled to 0.6, 0.8
        st.apply(&s, &mut w, &mut u, &mut gw, &mut gu)
            .expect("finite");
        assert!((w[0] + 0.3).abs() < 1e-15 && (u[0] + 1.6).abs() < 1e-15);
        assert!(st.m_w().is_empty() && st.step() == 1);
    }

    #[test]
    fn an_overflowing_update_is_refused_and_changes_nothing() {
        let s = OptimizerSettings::new(Method::Sgd, 1e300, 1e300, None).expect("valid");
        let mut st = OptimizerState::<f64>::default();
        let (mut w, mut u) = (vec![1.0, 2.0], vec![3.0]);
        let (mut gw, mut gu) = (vec![1.0, -1e10], vec![0.5]);
        let err = st.apply(&s, &mut w, &mut u, &mut gw, &mut gu);
        assert!(matches!(err, Err(MtrnnError::Diverged(_))));
        assert_eq!((w, u, st.step()), (vec![1.0, 2.0], vec![3.0], 0));
    }

    #[test]
    fn settings_are_checked_when_built() {
        let ok = |m, lr, lr_u0, clip| OptimizerSettings::new(m, lr, lr_u0, clip).is_ok();
        assert!(ok(Method::adam(), 0.01, 0.0, None));
        assert!(ok(Method::Sgd, 0.0, 0.1, Some(2.0)));
        assert!(!ok(Method::adam(), -1.0, 0.01, None));
        assert!(!ok(Method::adam(), 0.01, f64::NAN, None));
        assert!(!ok(Method::Sgd, 0.01, f64::INFINITY, None));
        assert!(!ok(Method::adam(), 0.01, 0.01, Some(0.0)));
        for (beta1, beta2, eps) in [(1.0, 0.99, 1e-8), (0.9, -0.1, 1e-8), (0.9, 0.99, 0.0)] {
            let m = Method::Adam { beta1, beta2, eps };
            assert!(matches!(
                OptimizerSettings::new(m, 0.01, 0.01, None),
                Err(MtrnnError::Config(_))
            ));
        }
        // SGD ignores Adam's constants, so bad ones given by name do not matter.
        assert!(ok(
            Method::from_name("sgd", 7.0, 7.0, -1.0).expect("sgd"),
            0.1,
            0.1,
            None
        ));
        assert!(Method::from_name("rmsprop", 0.9, 0.99, 1e-8).is_err());
    }

    #[test]
    fn saved_states_are_checked() {
        let ok = |m_w: Vec<f64>, v_w: Vec<f64>| {
            OptimizerState::from_parts(3, m_w, v_w, vec![0.0], vec![1.0]).is_ok()
        };
        assert!(ok(vec![0.1, -0.2], vec![0.0, 1.0]));
        assert!(!ok(vec![0.1, -0.2], vec![0.0]));
        assert!(!ok(vec![f64::NAN, 0.0], vec![0.0, 1.0]));
        assert!(!ok(vec![0.0, 0.0], vec![-1.0, 1.0]));
        let st = OptimizerState::<f64>::from_parts(5, vec![], vec![], vec![], vec![]).expect("SGD");
        assert!(st.fits(10, 4) && st.step() == 5);
        let st = OptimizerState::from_parts(1, vec![0.0; 2], vec![0.0; 2], vec![0.0], vec![0.0])
            .expect("valid");
        assert!(st.fits(2, 1) && !st.fits(3, 1) && !st.fits(2, 2));
    }

    #[test]
    fn inferred_states_name_the_trained_groups() {
        let both = Inferred::from_name("both").expect("both").trainable();
        let slow = Inferred::from_name("slow").expect("slow").trainable();
        assert!(!both.weights && both.u0_fast && both.u0_slow);
        assert!(!slow.weights && !slow.u0_fast && slow.u0_slow);
        assert!(matches!(
            Inferred::from_name("fast"),
            Err(MtrnnError::Config(_))
        ));
    }
}
