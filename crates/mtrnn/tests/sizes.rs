//! Absurd sizes are refused with a configuration error before anything is allocated: no
//! panic, no abort, no overflow wrapping to a small size.
use mtrnn::{Batch, Config, MtrnnError, Network, MAX_UNITS};

fn config_error<T: std::fmt::Debug>(r: Result<T, MtrnnError>) -> String {
    match r {
        Err(MtrnnError::Config(m)) => m,
        other => panic!("expected a configuration error, got {other:?}"),
    }
}

#[test]
fn layers_wider_than_the_limit_are_refused() {
    for n in [MAX_UNITS + 1, 1 << 61, usize::MAX] {
        let m = config_error(Network::<f64>::new(Config::drawing(4, n, 3), 2, 0, 1));
        assert!(m.contains("n_fast") && m.contains("limit"), "{m}");
        let m = config_error(Network::<f32>::new(Config::seq2seq(n, 10, 3), 2, 0, 1));
        assert!(m.contains("n_io"), "{m}");
    }
}

#[test]
fn parameter_tables_too_large_to_hold_are_refused() {
    // 2^20 fast units would need about 2^40 weights, past MAX_VALUES; 2^60 sequences overflow n_ctx × S
    let m = config_error(Network::<f64>::new(
        Config::drawing(4, MAX_UNITS, 3),
        2,
        0,
        1,
    ));
    assert!(m.contains("weights"), "{m}");
    for n_seq in [1usize << 40, 1 << 60, usize::MAX] {
        let m = config_error(Network::<f64>::new(Config::drawing(4, 10, 3), n_seq, 0, 1));
        assert!(m.contains("initial-state"), "{m}");
    }
}

#[test]
fn thread_counts_and_batch_shapes_out_of_range_are_errors() {
    for n in [0, 1025, usize::MAX] {
        config_error(Network::<f64>::new(Config::drawing(4, 10, 3), 2, 0, n));
    }
    // S·T·n overflowing to a small number must not match a small data vector
    let x = vec![0.0f64; 4];
    let shape = (1usize << 32, 1usize << 32, 4);
    assert!(Batch::new(&x, shape, None, &[1.0]).is_err());
}
