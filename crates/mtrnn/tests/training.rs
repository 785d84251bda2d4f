//! Training, recognition and divergence handling of the core.

use mtrnn::{
    Batch, Config, Inferred, Method, MtrnnError, Network, OptimizerSettings, OptimizerState,
    RecognitionSettings, Trainable,
};

fn waves(s: usize, t: usize) -> Vec<f64> {
    let mut x = Vec::with_capacity(s * t * 2);
    for k in 0..s {
        for i in 0..t {
            let a = i as f64 * 0.3 + k as f64;
            x.extend([0.5 + 0.3 * a.sin(), 0.5 + 0.3 * a.cos()]);
        }
    }
    x
}

fn adam(lr: f64) -> OptimizerSettings {
    OptimizerSettings::new(Method::adam(), lr, lr, Some(10.0)).expect("settings")
}

#[test]
fn training_lowers_the_loss() {
    let mut net = Network::<f64>::new(Config::drawing(2, 12, 3), 4, 0, 2).expect("net");
    let b = Batch::new(&waves(4, 40), (4, 40, 2), None, &[1.0]).expect("batch");
    let h = net
        .train(&b, 300, &adam(0.02), Trainable::ALL)
        .expect("train");
    assert_eq!(h.len(), 300);
    assert!(h[299] < h[0] / 5.0, "{} → {}", h[0], h[299]);
    assert_eq!(net.n_updates(), 300);
    assert_eq!(net.optimizer().m_w().len(), net.params().weights().len());
}

#[test]
fn recognition_recovers_generating_states() {
    let mut net = Network::<f64>::new(Config::drawing(2, 12, 3), 4, 1, 1).expect("net");
    let b = Batch::new(&waves(4, 40), (4, 40, 2), None, &[1.0]).expect("batch");
    net.train(&b, 400, &adam(0.02), Trainable::ALL)
        .expect("train");
    // Generate freely from the learned states, then recognise those trajectories from zeros.
    let free_mask = vec![0.0; 2];
    let zeros = vec![0.0; 4 * 40 * 2];
    let free = Batch::new(&zeros, (4, 40, 2), Some(&free_mask), &[1.0]).expect("batch");
    let target = net.forward(&free, None).expect("gen").outputs;
    let tb = Batch::new(&target, (4, 40, 2), None, &[0.0]).expect("batch");
    let init = vec![0.0; net.params().u0().len()];
    let settings = RecognitionSettings::new(adam(0.05), 1500, Inferred::FastAndSlow);
    let rec = net.recognize(&tb, init.clone(), &settings).expect("rec");
    let start = net.forward(&tb, Some(init)).expect("fwd").loss;
    assert!(rec.loss < start / 100.0, "{start} → {}", rec.loss);
    assert_eq!(rec.history.len(), 1500);
}

#[test]
fn a_non_finite_loss_stops_training_without_changing_anything() {
    let mut net = Network::<f64>::new(Config::seq2seq(2, 5, 2), 2, 0, 1).expect("net");
    let b = Batch::new(&waves(2, 10), (2, 10, 2), None, &[1.0]).expect("batch");
    net.train(&b, 2, &adam(0.01), Trainable::ALL)
        .expect("train");
    let (params, state) = (net.params().clone(), net.optimizer().clone());
    // Finite targets whose squared error overflows: the loss is infinite at the first update.
    let far: Vec<f64> = waves(2, 10).iter().map(|v| v * 1e200).collect();
    let bad = Batch::new(&far, (2, 10, 2), None, &[1.0]).expect("batch");
    let err = net
        .train(&bad, 3, &adam(0.01), Trainable::ALL)
        .expect_err("must diverge");
    assert!(matches!(err, MtrnnError::Diverged(_)));
    assert_eq!(net.params(), &params);
    assert_eq!(net.optimizer(), &state);
    assert_eq!(net.n_updates(), 2);
}

#[test]
fn recognition_of_slow_states_keeps_the_fast_ones_and_the_network() {
    let mut net = Network::<f64>::new(Config::drawing(2, 6, 3), 3, 2, 1).expect("net");
    let b = Batch::new(&waves(3, 20), (3, 20, 2), None, &[1.0]).expect("batch");
    net.train(&b, 20, &adam(0.02), Trainable::ALL)
        .expect("train");
    let before = net.clone();
    let init: Vec<f64> = (0..net.params().u0().len())
        .map(|i| 0.01 * i as f64)
        .collect();
    let settings = RecognitionSettings::new(adam(0.05), 30, Inferred::SlowOnly);
    let rec = net.recognize(&b, init.clone(), &settings).expect("rec");
    let n_ctx = net.layout().n_ctx();
    let nf = net.layout().config().n_fast;
    for (got, start) in rec.u0.chunks(n_ctx).zip(init.chunks(n_ctx)) {
        assert_eq!(got[..nf], start[..nf]);
        assert_ne!(got[nf..], start[nf..]);
    }
    assert_eq!(net.params(), before.params());
    assert_eq!(net.optimizer(), before.optimizer());
}

#[test]
fn optimizer_states_that_do_not_fit_are_refused() {
    let mut net = Network::<f64>::new(Config::seq2seq(2, 5, 2), 2, 0, 1).expect("net");
    let (nw, nu) = (net.params().weights().len(), net.params().u0().len());
    let fitting = OptimizerState::from_parts(
        4,
        vec![0.0; nw],
        vec![0.0; nw],
        vec![0.0; nu],
        vec![0.0; nu],
    )
    .expect("state");
    net.set_optimizer_state(fitting).expect("fits");
    assert_eq!(net.n_updates(), 4);
    let short = OptimizerState::from_parts(
        1,
        vec![0.0; nw - 1],
        vec![0.0; nw - 1],
        vec![0.0; nu],
        vec![0.0; nu],
    )
    .expect("state");
    assert!(matches!(
        net.set_optimizer_state(short),
        Err(MtrnnError::Shape(_))
    ));
    assert_eq!(net.n_updates(), 4);
    assert!(matches!(net.set_n_threads(0), Err(MtrnnError::Config(_))));
    assert!(Network::<f64>::new(Config::seq2seq(2, 5, 2), 2, 0, 0).is_err());
}

#[test]
fn mismatched_batches_are_rejected() {
    let mut net = Network::<f64>::new(Config::seq2seq(2, 5, 2), 3, 0, 1).expect("net");
    let b = Batch::new(&waves(2, 10), (2, 10, 2), None, &[1.0]).expect("batch");
    assert!(matches!(
        net.loss_and_gradients(&b),
        Err(MtrnnError::Shape(_))
    ));
    let nothing =
        Batch::new(&waves(3, 10)[..60], (3, 10, 2), Some(&[0.0, 0.0]), &[1.0]).expect("b");
    assert!(matches!(
        net.loss_and_gradients(&nothing),
        Err(MtrnnError::Config(_))
    ));
}

#[test]
fn a_shared_initial_state_is_one_parameter_whose_gradient_is_the_sequences_sum() {
    let (s, n_ctx) = (4, 12 + 3);
    let b = Batch::new(&waves(s, 30), (s, 30, 2), None, &[1.0]).expect("batch");
    let mut net = Network::<f64>::new(Config::drawing(2, 12, 3), s, 0, 1).expect("net");
    let u0: Vec<f64> = (0..s * n_ctx)
        .map(|i| 0.1 * ((i * 7 % 11) as f64 - 5.0))
        .collect();
    net.set_initial_states(u0.clone(), s).expect("u0");
    // the expected first update, by hand: every sequence from the mean state, which moves by
    // lr times the sum of the sequences' gradients (plain gradient descent, no clipping)
    let mean: Vec<f64> = (0..n_ctx)
        .map(|r| (0..s).map(|j| u0[j * n_ctx + r]).sum::<f64>() / s as f64)
        .collect();
    let mut by_hand = Network::<f64>::new(Config::drawing(2, 12, 3), s, 0, 1).expect("net");
    by_hand.set_initial_states(mean.repeat(s), s).expect("u0");
    let g = by_hand.loss_and_gradients(&b).expect("gradients");
    let lr = 0.05;
    let expected: Vec<f64> = (0..n_ctx)
        .map(|r| mean[r] - lr * (0..s).map(|j| g.u0[j * n_ctx + r]).sum::<f64>())
        .collect();
    let sgd = OptimizerSettings::new(Method::Sgd, lr, lr, None).expect("settings");
    let shared = Trainable {
        shared_u0: true,
        ..Trainable::ALL
    };
    net.train(&b, 1, &sgd, shared).expect("train");
    for j in 0..s {
        let col = &net.params().u0()[j * n_ctx..(j + 1) * n_ctx];
        for r in 0..n_ctx {
            assert!(
                (col[r] - expected[r]).abs() < 1e-13,
                "sequence {j}, unit {r}: {} vs {}",
                col[r],
                expected[r]
            );
        }
    }
    // and it stays one state through Adam with clipping
    net.train(&b, 20, &adam(0.02), shared).expect("train");
    let first = net.params().u0()[..n_ctx].to_vec();
    for j in 1..s {
        assert_eq!(&net.params().u0()[j * n_ctx..(j + 1) * n_ctx], &first[..]);
    }
}
