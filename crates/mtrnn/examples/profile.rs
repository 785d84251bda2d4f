//! Times training updates at the benchmark sizes:
//! `cargo run --release -p mtrnn --example profile [a|b] [threads]`.
use mtrnn::{Batch, Config, Network, OptimizerSettings, Trainable};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let case = args.get(1).map_or("a", |s| s.as_str());
    let threads: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(2);
    let (cfg, s, t, n) = match case {
        "b" => (Config::seq2seq(20, 180, 20), 100, 1800, 3),
        _ => (Config::drawing(4, 20, 8), 80, 100, 50),
    };
    let mut net = Network::<f32>::new(cfg, s, 0, threads).expect("net");
    let x: Vec<f32> = (0..s * t * cfg.n_io)
        .map(|i| ((i % 97) as f32 / 97.0) * 0.8 + 0.1)
        .collect();
    let b = Batch::new(&x, (s, t, cfg.n_io), None, &[1.0]).expect("batch");
    let st = OptimizerSettings::adam(0.01).expect("settings");
    net.train(&b, 1, &st, Trainable::ALL).expect("warm");
    let t0 = Instant::now();
    net.train(&b, n, &st, Trainable::ALL).expect("train");
    let dt = t0.elapsed().as_secs_f64() / n as f64;
    let t1 = Instant::now();
    net.forward(&b, None).expect("fwd");
    let df = t1.elapsed().as_secs_f64();
    println!(
        "{:?} S={s} T={t} threads={threads}: update {:.1} ms, forward {:.1} ms",
        cfg.preset,
        dt * 1e3,
        df * 1e3
    );
}
