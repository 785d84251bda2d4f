//! The vector-Jacobian product (gradients of `own` × loss + Σ upstream ⊙ y with respect to
//! the frames, the weights and the initial states) against central differences, and the
//! step-by-step run against the whole-sequence forward pass, byte for byte.

use mtrnn::{Batch, Config, IoStart, Network, Params, Preset};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

const S: usize = 3;
const T: usize = 6;
const N: usize = 3;

fn random_network(cfg: Config, n_seq: usize, seed: u64, threads: usize) -> Network<f64> {
    let lay = mtrnn::Layout::new(cfg).expect("cfg");
    let mut p = Params::<f64>::init(lay, n_seq, seed).expect("init");
    let mut rng = Pcg64::seed_from_u64(seed + 100);
    for name in p.names() {
        let (v, r, c) = p.get(name).expect("get");
        let fresh: Vec<f64> = v.iter().map(|_| rng.random_range(-0.9..0.9)).collect();
        p.set(name, &fresh, r, c).expect("set");
    }
    Network::from_params(p, threads).expect("network")
}

fn uniform(n: usize, lo: f64, hi: f64, seed: u64) -> Vec<f64> {
    let mut rng = Pcg64::seed_from_u64(seed);
    (0..n).map(|_| rng.random_range(lo..hi)).collect()
}

fn frames(preset: Preset, n_seq: usize, t: usize, seed: u64) -> Vec<f64> {
    match preset {
        Preset::Drawing => uniform(n_seq * t * N, 0.1, 0.9, seed),
        Preset::Seq2Seq => uniform(n_seq * t * N, -0.8, 0.8, seed),
    }
}

/// own × loss + Σ g ⊙ y of a forward pass over `x` (of order 1 to 10: the differences are
/// judged relative to at least 1e-3, i.e. to 1e-8 absolute, where central differences of step
/// 1e-6 carry about 1e-9 of rounding).
fn objective(
    net: &mut Network<f64>,
    x: &[f64],
    mask: Option<&[f64]>,
    ratio: &[f64],
    own: f64,
    g: &[f64],
) -> f64 {
    let b = Batch::new(x, (S, T, N), mask, ratio).expect("batch");
    let out = net.forward(&b, None).expect("forward");
    own * out.loss + out.outputs.iter().zip(g).map(|(y, g)| y * g).sum::<f64>()
}

/// A network configuration, its mask (none, per dimension, or per frame), its closed-loop ratio
/// and a label.
type Mode = (Config, Option<Vec<f64>>, Vec<f64>, &'static str);

fn modes() -> Vec<Mode> {
    let observed = Config {
        io_start: IoStart::Observed,
        ..Config::drawing(N, 5, 3)
    };
    let mut frame_mask = vec![1.0; S * T * N];
    for t in 3..T {
        frame_mask[(T + t) * N + 1] = 0.0;
    }
    frame_mask[(2 * T) * N] = 0.0;
    let mut out = Vec::new();
    let one_frame = Config {
        io_input: true,
        io_start: IoStart::Observed,
        ..Config::drawing(N, 5, 3)
    };
    for cfg in [
        Config::drawing(N, 5, 3),
        Config::seq2seq(N, 5, 3),
        observed,
        one_frame,
    ] {
        out.push((cfg, None, vec![1.0], "teacher forcing"));
        out.push((cfg, None, vec![0.3], "r = 0.3"));
        out.push((cfg, None, vec![1.0, 0.0, 0.6], "r per dimension"));
        out.push((cfg, Some(vec![1.0, 0.0, 1.0]), vec![0.7], "dimension mask"));
        out.push((cfg, Some(frame_mask.clone()), vec![0.5], "frame mask"));
    }
    out
}

#[test]
fn the_vjp_matches_central_differences_in_every_mode() {
    let h = 1e-6;
    for (k, (cfg, mask, ratio, label)) in modes().into_iter().enumerate() {
        let label = format!(
            "{:?} {:?} io_input {}, {label}",
            cfg.preset, cfg.io_start, cfg.io_input
        );
        let mut net = random_network(cfg, S, 7 + k as u64, 1);
        let x = frames(cfg.preset, S, T, 11 + k as u64);
        let g = uniform(S * T * N, -1.0, 1.0, 21 + k as u64);
        for (own, up) in [(1.0, None), (0.0, Some(&g[..])), (0.7, Some(&g[..]))] {
            let gz = vec![0.0; g.len()];
            let ext = up.unwrap_or(&gz);
            let b = Batch::new(&x, (S, T, N), mask.as_deref(), &ratio).expect("batch");
            let v = net.vjp(&b, None, own, up).expect("vjp");
            // The frames: every entry, including the unobserved ones (which a mask hides).
            for i in 0..x.len() {
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[i] += h;
                xm[i] -= h;
                let jp = objective(&mut net, &xp, mask.as_deref(), &ratio, own, ext);
                let jm = objective(&mut net, &xm, mask.as_deref(), &ratio, own, ext);
                let fd = (jp - jm) / (2.0 * h);
                let err = (fd - v.x[i]).abs() / fd.abs().max(v.x[i].abs()).max(1e-3);
                assert!(
                    err < 1e-5,
                    "{label}, own {own}: frame value {i}: analytic {} vs {fd}",
                    v.x[i]
                );
            }
            // The parameters: weights, then initial states.
            let (w, u) = (net.params().weights().to_vec(), net.params().u0().to_vec());
            for i in 0..w.len() + u.len() {
                if i < w.len() && w[i] == 0.0 {
                    assert_eq!(v.weights[i], 0.0, "{label}: unconnected weight {i}");
                    continue; // structurally zero: never trained, cannot be nudged
                }
                let nudge = |d: f64| {
                    let (mut w, mut u) = (w.clone(), u.clone());
                    if i < w.len() {
                        w[i] += d;
                    } else {
                        u[i - w.len()] += d;
                    }
                    let p = Params::new(net.params().layout().clone(), w, u, S).expect("params");
                    Network::from_params(p, 1).expect("network")
                };
                let jp = objective(&mut nudge(h), &x, mask.as_deref(), &ratio, own, ext);
                let jm = objective(&mut nudge(-h), &x, mask.as_deref(), &ratio, own, ext);
                let fd = (jp - jm) / (2.0 * h);
                let an = if i < w.len() {
                    v.weights[i]
                } else {
                    v.u0[i - w.len()]
                };
                let err = (fd - an).abs() / fd.abs().max(an.abs()).max(1e-3);
                assert!(
                    err < 1e-5,
                    "{label}, own {own}: parameter {i}: {an} vs {fd}"
                );
            }
            if up.is_none() {
                // With the loss alone it is the training gradient, bit for bit.
                let lg = net.loss_and_gradients(&b).expect("gradients");
                assert_eq!(lg.weights, v.weights, "{label}");
                assert_eq!(lg.u0, v.u0, "{label}");
                assert_eq!(lg.loss, v.loss, "{label}");
            }
        }
    }
}

#[test]
fn a_bad_upstream_gradient_is_refused() {
    let mut net = random_network(Config::seq2seq(N, 5, 3), S, 1, 1);
    let x = frames(Preset::Seq2Seq, S, T, 2);
    let b = Batch::new(&x, (S, T, N), None, &[1.0]).expect("batch");
    assert!(net.vjp(&b, None, 1.0, Some(&[0.0; 4])).is_err());
    let mut g = vec![0.0; S * T * N];
    g[5] = f64::NAN;
    assert!(net.vjp(&b, None, 1.0, Some(&g)).is_err());
    assert!(net.vjp(&b, None, f64::INFINITY, None).is_err());
}

/// Frame t of every sequence as a batch of one frame (mask rows likewise).
fn frame(
    x: &[f64],
    mask: Option<&[f64]>,
    ratio: &[f64],
    n_seq: usize,
    t_len: usize,
    t: usize,
) -> Batch<f64> {
    let pick = |v: &[f64]| -> Vec<f64> {
        (0..n_seq)
            .flat_map(|s| v[(s * t_len + t) * N..(s * t_len + t + 1) * N].to_vec())
            .collect()
    };
    let xt = pick(x);
    let mt = mask.map(|m| if m.len() == N { m.to_vec() } else { pick(m) });
    Batch::new(&xt, (n_seq, 1, N), mt.as_deref(), ratio).expect("frame")
}

#[test]
fn stepping_gives_the_whole_sequence_pass_byte_for_byte() {
    // Long enough for several seq2seq readout blocks under teacher forcing.
    let t_len = mtrnn::READOUT_BLOCK + 7;
    for (k, (cfg, mask, ratio, label)) in modes().into_iter().enumerate() {
        if mask.as_ref().is_some_and(|m| m.len() != N) {
            continue; // the frame mask above is shaped for T steps
        }
        for (n_seq, threads) in [(1, 1), (5, 1), (5, 2)] {
            let label = format!(
                "{:?} {:?}, {label}, {n_seq} sequences, {threads} threads",
                cfg.preset, cfg.io_start
            );
            let mut net = random_network(cfg, n_seq, 3 + k as u64, threads);
            let x = frames(cfg.preset, n_seq, t_len, 5 + k as u64);
            let b = Batch::new(&x, (n_seq, t_len, N), mask.as_deref(), &ratio).expect("batch");
            let whole = net.forward(&b, None).expect("forward");
            let mut st = net
                .start(&frame(&x, mask.as_deref(), &ratio, n_seq, t_len, 0), None)
                .expect("start");
            for t in 0..t_len {
                for s in 0..n_seq {
                    let want = &whole.outputs[(s * t_len + t) * N..(s * t_len + t + 1) * N];
                    assert_eq!(
                        &st.y[s * N..(s + 1) * N],
                        want,
                        "{label}: y_{t} of sequence {s}"
                    );
                }
                if t + 1 < t_len {
                    net.step(
                        &mut st,
                        &frame(&x, mask.as_deref(), &ratio, n_seq, t_len, t),
                    )
                    .expect("step");
                }
            }
            assert_eq!(st.u, whole.state, "{label}: the final internal states");
            assert_eq!(st.t, (t_len - 1) as u64);
        }
    }
}

#[test]
fn a_run_goes_on_from_the_final_state_of_a_forward_pass() {
    let cfg = Config::seq2seq(N, 5, 3);
    let mut net = random_network(cfg, 2, 9, 1);
    let (t_len, split) = (12, 7);
    let x = frames(cfg.preset, 2, t_len, 4);
    let whole = net
        .forward(
            &Batch::new(&x, (2, t_len, N), None, &[0.5]).expect("b"),
            None,
        )
        .expect("f");
    let head: Vec<f64> = (0..2)
        .flat_map(|s| x[s * t_len * N..(s * t_len + split) * N].to_vec())
        .collect();
    let first = net
        .forward(
            &Batch::new(&head, (2, split, N), None, &[0.5]).expect("b"),
            None,
        )
        .expect("f");
    let y: Vec<f64> = (0..2)
        .flat_map(|s| first.outputs[(s * split + split - 1) * N..(s * split + split) * N].to_vec())
        .collect();
    let mut st = mtrnn::StepState {
        u: first.state,
        y,
        t: (split - 1) as u64,
    };
    for t in split - 1..t_len - 1 {
        net.step(&mut st, &frame(&x, None, &[0.5], 2, t_len, t))
            .expect("step");
        for s in 0..2 {
            assert_eq!(
                &st.y[s * N..(s + 1) * N],
                &whole.outputs[(s * t_len + t + 1) * N..(s * t_len + t + 2) * N]
            );
        }
    }
}

#[test]
fn a_state_that_does_not_fit_is_refused() {
    let net = random_network(Config::drawing(N, 5, 3), 2, 1, 1);
    let x = frames(Preset::Drawing, 2, 1, 1);
    let f = Batch::new(&x, (2, 1, N), None, &[1.0]).expect("frame");
    let mut st = net.start(&f, None).expect("start");
    st.u.pop();
    assert!(net.step(&mut st, &f).is_err());
    let mut st = net.start(&f, None).expect("start");
    st.y[0] = f64::NAN;
    assert!(net.step(&mut st, &f).is_err());
    let two = Batch::new(&frames(Preset::Drawing, 2, 2, 1), (2, 2, N), None, &[1.0]).expect("two");
    let mut st = net.start(&f, None).expect("start");
    assert!(net.step(&mut st, &two).is_err());
}

#[test]
fn the_io_input_gives_the_output_the_previous_frame() {
    // With io_input the output y_1 depends on x_0 (a one-frame horizon); without it, not yet.
    for (io_input, depends) in [(true, true), (false, false)] {
        let cfg = Config {
            io_input,
            ..Config::drawing(N, 5, 3)
        };
        let mut net = random_network(cfg, 1, 2, 1);
        let x = frames(Preset::Drawing, 1, 3, 8);
        let mut x2 = x.clone();
        x2[0] += 0.2;
        let y = |net: &mut Network<f64>, x: &[f64]| {
            net.forward(&Batch::new(x, (1, 3, N), None, &[1.0]).expect("b"), None)
                .expect("f")
                .outputs
        };
        let (a, b) = (y(&mut net, &x), y(&mut net, &x2));
        assert_eq!(
            a[N..2 * N] != b[N..2 * N],
            depends,
            "io_input {io_input}: y_1"
        );
        assert!(net.params().names().contains(&"w_io_in") == io_input);
    }
    let bad = Config {
        io_input: true,
        ..Config::seq2seq(N, 5, 3)
    };
    assert!(mtrnn::Layout::new(bad).is_err());
}
