//! Finite-difference checks (f64) of every gradient, both presets, every input mode.

use mtrnn::{Batch, Config, IoStart, Network, Params, Preset};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

const S: usize = 3;
const T: usize = 7;

fn random_network(cfg: Config, seed: u64) -> Network<f64> {
    let mut p = Params::<f64>::init(mtrnn::Layout::new(cfg).expect("cfg"), S, seed).expect("init");
    let mut rng = Pcg64::seed_from_u64(seed + 100);
    // Non-zero biases and initial states, weights large enough to make the dynamics non-trivial.
    for name in p.names() {
        let (v, r, c) = p.get(name).expect("get");
        let fresh: Vec<f64> = v.iter().map(|_| rng.random_range(-0.9..0.9)).collect();
        p.set(name, &fresh, r, c).expect("set");
    }
    Network::from_params(p, 1).expect("network")
}

fn data(n: usize, t: usize, seed: u64, preset: Preset) -> Vec<f64> {
    let mut rng = Pcg64::seed_from_u64(seed);
    let (lo, hi) = match preset {
        Preset::Drawing => (0.1, 0.9),
        Preset::Seq2Seq => (-0.8, 0.8),
    };
    (0..S * t * n).map(|_| rng.random_range(lo..hi)).collect()
}

fn loss(net: &mut Network<f64>, b: &Batch<f64>) -> f64 {
    net.loss_and_gradients(b).expect("loss").loss
}

/// Compares every analytic gradient entry to a central difference.
fn check(cfg: Config, mask: Option<Vec<f64>>, ratio: Vec<f64>, label: &str) {
    check_steps(cfg, mask, ratio, label, T);
}

/// [`check`] on sequences of `t` steps.
fn check_steps(cfg: Config, mask: Option<Vec<f64>>, ratio: Vec<f64>, label: &str, t: usize) {
    let n = cfg.n_io;
    let mut net = random_network(cfg, 7);
    let x = data(n, t, 11, cfg.preset);
    let b = Batch::new(&x, (S, t, n), mask.as_deref(), &ratio).expect("batch");
    let g = net.loss_and_gradients(&b).expect("grads");
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    let n_w = net.params().weights().len();
    let lay = net.layout().clone();
    let n_rec = lay.n_rec();
    let mut structural = vec![false; n_w];
    for ((r0, nr), (c0, nc)) in lay.zero_blocks() {
        for c in c0..c0 + nc {
            structural[c * n_rec + r0..c * n_rec + r0 + nr].fill(true);
        }
    }
    #[allow(clippy::needless_range_loop)] // i runs past `structural` into u0's indices
    for i in 0..n_w + net.params().u0().len() {
        if i < n_w && structural[i] {
            continue; // never trained; checked to stay zero below
        }
        let lp = loss(&mut nudged(&net, i, h), &b);
        let lm = loss(&mut nudged(&net, i, -h), &b);
        let fd = (lp - lm) / (2.0 * h);
        let an = if i < n_w { g.weights[i] } else { g.u0[i - n_w] };
        let err = (fd - an).abs() / (fd.abs().max(an.abs()).max(1e-4));
        worst = worst.max(err);
        assert!(
            err < 1e-5,
            "{label}: parameter {i}: analytic {an} vs finite difference {fd}"
        );
    }
    assert!(g.loss > 0.0 && worst < 1e-5, "{label}");
}

/// A copy of `net` with parameter `i` (weights first, then initial states) moved by `h`.
fn nudged(net: &Network<f64>, i: usize, h: f64) -> Network<f64> {
    let p = net.params();
    let (mut w, mut u) = (p.weights().to_vec(), p.u0().to_vec());
    let n_w = w.len();
    if i < n_w {
        w[i] += h;
    } else {
        u[i - n_w] += h;
    }
    let p = Params::new(p.layout().clone(), w, u, p.n_seq()).expect("params");
    Network::from_params(p, 1).expect("network")
}

fn configs() -> [Config; 2] {
    [Config::drawing(3, 5, 3), Config::seq2seq(3, 5, 3)]
}

#[test]
fn teacher_forcing() {
    for cfg in configs() {
        check(
            cfg,
            None,
            vec![1.0],
            &format!("{:?} teacher forcing", cfg.preset),
        );
    }
}

/// Under teacher forcing the `seq2seq` readout runs over blocks of `READOUT_BLOCK` steps, forward
/// and backward: sequences spanning several blocks and a partial last one.
#[test]
fn teacher_forcing_over_several_readout_blocks() {
    let t = 2 * mtrnn::READOUT_BLOCK + 5;
    let cfg = Config::seq2seq(3, 5, 3);
    check_steps(cfg, None, vec![1.0], "seq2seq teacher forcing, long", t);
    check_steps(cfg, None, vec![0.5], "seq2seq r=0.5, long", t);
}

#[test]
fn closed_loop_scalar_and_per_dimension() {
    for cfg in configs() {
        check(cfg, None, vec![0.3], &format!("{:?} r=0.3", cfg.preset));
        check(cfg, None, vec![0.0], &format!("{:?} r=0", cfg.preset));
        check(
            cfg,
            None,
            vec![1.0, 0.2, 0.6],
            &format!("{:?} r per dim", cfg.preset),
        );
    }
}

#[test]
fn masks_per_dimension_and_per_frame() {
    for cfg in configs() {
        check(
            cfg,
            Some(vec![0.0, 1.0, 1.0]),
            vec![0.7],
            &format!("{:?} dim mask", cfg.preset),
        );
        // Per frame: sequence 1 ends after 4 steps (padding), sequence 2 hides dim 0 at times.
        let mut m = vec![1.0; S * T * 3];
        for t in 4..T {
            for i in 0..3 {
                m[(T + t) * 3 + i] = 0.0;
            }
        }
        for t in [0, 2, 3] {
            m[(2 * T + t) * 3] = 0.0;
        }
        check(
            cfg,
            Some(m),
            vec![0.5],
            &format!("{:?} frame mask", cfg.preset),
        );
    }
}

#[test]
fn unconnected_blocks_have_zero_gradient_and_threads_agree() {
    for cfg in configs() {
        let mut net = random_network(cfg, 3);
        let x = data(3, T, 5, cfg.preset);
        let b = Batch::new(&x, (S, T, 3), None, &[0.4]).expect("batch");
        let g1 = net.loss_and_gradients(&b).expect("g");
        let lay = net.layout().clone();
        for ((r0, nr), (c0, nc)) in lay.zero_blocks() {
            for c in c0..c0 + nc {
                for r in r0..r0 + nr {
                    assert_eq!(g1.weights[c * lay.n_rec() + r], 0.0);
                    assert_eq!(net.params().weights()[c * lay.n_rec() + r], 0.0);
                }
            }
        }
        net.set_n_threads(2).expect("threads");
        let g2 = net.loss_and_gradients(&b).expect("g");
        assert!((g1.loss - g2.loss).abs() < 1e-14);
        for (a, b) in g1
            .weights
            .iter()
            .zip(&g2.weights)
            .chain(g1.u0.iter().zip(&g2.u0))
        {
            assert!((a - b).abs() < 1e-13);
        }
    }
}

/// `IoStart::Observed`: the io layer starts at logit(x_0) where frame 0 is observed, so
/// y_0 = x_0 there and 0.5 elsewhere; gradients stay exact (u_io(0) is data, not a parameter).
#[test]
fn io_layer_started_at_the_observed_frame() {
    let cfg = Config {
        io_start: IoStart::Observed,
        ..Config::drawing(3, 5, 3)
    };
    check(cfg, None, vec![1.0], "observed start, teacher forcing");
    check(cfg, None, vec![0.3], "observed start, r=0.3");
    let mut m = vec![1.0; S * T * 3];
    m[0] = 0.0; // sequence 0 hides dim 0 at frame 0
    for i in 0..3 {
        m[(2 * T) * 3 + i] = 0.0; // sequence 2 hides all of frame 0
    }
    check(
        cfg,
        Some(m.clone()),
        vec![0.5],
        "observed start, frame mask",
    );

    let mut net = random_network(cfg, 3);
    let x = data(3, T, 5, Preset::Drawing);
    let b = Batch::new(&x, (S, T, 3), Some(&m), &[0.5]).expect("batch");
    let y = net.forward(&b, None).expect("forward").outputs;
    for s in 0..S {
        for i in 0..3 {
            let (k, want) = (
                (s * T) * 3 + i,
                if m[(s * T) * 3 + i] > 0.0 {
                    x[(s * T) * 3 + i]
                } else {
                    0.5
                },
            );
            assert!(
                (y[k] - want).abs() < 1e-12,
                "y_0 of sequence {s}, dim {i}: {} vs {want}",
                y[k]
            );
        }
    }
    // The zero start leaves y_0 at 0.5 everywhere.
    let mut zero = random_network(Config::drawing(3, 5, 3), 3);
    let y = zero.forward(&b, None).expect("forward").outputs;
    assert!((0..S).all(|s| (0..3).all(|i| y[(s * T) * 3 + i] == 0.5)));
}

#[test]
fn observed_io_start_needs_the_drawing_preset() {
    let cfg = Config {
        io_start: IoStart::Observed,
        ..Config::seq2seq(3, 5, 3)
    };
    assert!(mtrnn::Layout::new(cfg).is_err());
}
