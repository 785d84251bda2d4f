//! Training, recognition and divergence handling of the core.

use mtrnn::{Batch, Config, Method, MtrnnError, Network, Settings, Trainable};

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

fn adam(lr: f64) -> Settings {
    Settings {
        method: Method::adam(),
        lr,
        lr_u0: lr,
        clip: Some(10.0),
    }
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
    assert_eq!(net.optimizer.step, 300);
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
    let init = vec![0.0; net.params.u0.len()];
    let rec = net
        .recognize(&tb, init.clone(), 1500, &adam(0.05), Trainable::ALL)
        .expect("rec");
    let start = net.forward(&tb, Some(init)).expect("fwd").loss;
    assert!(rec.loss < start / 100.0, "{start} → {}", rec.loss);
    assert_eq!(rec.history.len(), 1500);
}

#[test]
fn non_finite_parameters_stop_training_without_an_update() {
    let mut net = Network::<f64>::new(Config::seq2seq(2, 5, 2), 2, 0, 1).expect("net");
    net.params.weights[3] = f64::INFINITY;
    let before = net.params.clone();
    let b = Batch::new(&waves(2, 10), (2, 10, 2), None, &[1.0]).expect("batch");
    let err = net
        .train(&b, 3, &adam(0.01), Trainable::ALL)
        .expect_err("must diverge");
    assert!(matches!(err, MtrnnError::Diverged(_)));
    assert_eq!(net.params, before);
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
