//! The GEMM bound of one training update: the matrix products of one `seq2seq` update (forward,
//! BPTT and the weight gradients; the shapes of `engine.rs`), timed alone as plain faer GEMMs on
//! the same split of sequences between threads, with no other work between them. The readout
//! products run over blocks of `READOUT_BLOCK` steps, as the engine's do under teacher forcing.
//!
//! `cargo run --release -p mtrnn --example gemm_bound [S] [T] [n_in] [n_fast] [n_slow] [threads] [repeats] [readout_block]`
//! (default 100 1800 20 180 20 2 3 READOUT_BLOCK; a readout block of 1 times one readout product
//! per step) prints one JSON line: the median seconds of all products and
//! of each group, and the floating-point work.
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par};
use mtrnn::READOUT_BLOCK;
use std::time::Instant;

struct Shapes {
    s: usize,
    t: usize,
    nx: usize,
    nf: usize,
    nr: usize,
    nz: usize,
    readout_block: usize,
}

/// Seconds of each group of products of one chunk of `sh.s` sequences: [forward, backward, weights].
fn chunk_products(sh: &Shapes) -> [f64; 3] {
    let Shapes {
        s,
        t,
        nx,
        nf,
        nr,
        nz,
        ..
    } = *sh;
    let fill = |r: usize, c: usize, k: f32| {
        Mat::<f32>::from_fn(r, c, |i, j| ((i * 7 + j * 3) % 11) as f32 * k - 0.2)
    };
    let w = fill(nr, nz, 0.01);
    let wo = fill(nx, nf, 0.01);
    let z = fill(nz, s * t, 0.05);
    let e = fill(nr, s * t, 0.01);
    let dout = fill(nx, s * t, 0.01);
    let mut drive = Mat::<f32>::zeros(nr, s);
    let mut gz = Mat::<f32>::zeros(nz, s);
    let one = 1.0f32;

    // Teacher forcing (the benchmark's case): the readout runs over blocks of
    // `READOUT_BLOCK` steps, forward and backward, as in engine.rs.
    let rb = sh.readout_block;
    let mut gf = Mat::<f32>::zeros(nf, s * rb);
    let mut yb = Mat::<f32>::zeros(nx, s * rb);
    let t0 = Instant::now();
    for k in 0..t {
        if k > 0 {
            let zin = z.as_ref().subcols((k - 1) * s, s);
            matmul(
                drive.as_mut(),
                Accum::Replace,
                w.as_ref(),
                zin,
                one,
                Par::Seq,
            );
        }
        if (k + 1) % rb == 0 || k + 1 == t {
            let lo = k / rb * rb;
            let cols = s * (k + 1 - lo);
            let cf = z.as_ref().subcols(lo * s, cols).subrows(nx, nf);
            matmul(
                yb.as_mut().subcols_mut(0, cols),
                Accum::Replace,
                wo.as_ref(),
                cf,
                one,
                Par::Seq,
            );
        }
    }
    let fwd = t0.elapsed().as_secs_f64();

    let t1 = Instant::now();
    for k in (0..t).rev() {
        if (k + 1) % rb == 0 || k + 1 == t {
            let lo = k / rb * rb;
            let cols = s * (k + 1 - lo);
            let dm = dout.as_ref().subcols(lo * s, cols);
            matmul(
                gf.as_mut().subcols_mut(0, cols),
                Accum::Replace,
                wo.as_ref().transpose(),
                dm,
                one,
                Par::Seq,
            );
        }
        if k == 0 {
            break;
        }
        let em = e.as_ref().subcols((k - 1) * s, s);
        // Teacher forcing: the rows of x̃ get no gradient (engine.rs skips them).
        matmul(
            gz.as_mut().subrows_mut(nx, nz - nx),
            Accum::Replace,
            w.as_ref().transpose().subrows(nx, nz - nx),
            em,
            one,
            Par::Seq,
        );
    }
    let bwd = t1.elapsed().as_secs_f64();

    let t2 = Instant::now();
    let steps = (t - 1) * s;
    let mut gw = Mat::<f32>::zeros(nr, nz);
    matmul(
        gw.as_mut(),
        Accum::Replace,
        e.as_ref().subcols(0, steps),
        z.as_ref().subcols(0, steps).transpose(),
        one,
        Par::Seq,
    );
    let mut gwo = Mat::<f32>::zeros(nx, nf);
    matmul(
        gwo.as_mut(),
        Accum::Replace,
        dout.as_ref(),
        z.as_ref().subrows(nx, nf).transpose(),
        one,
        Par::Seq,
    );
    let wgt = t2.elapsed().as_secs_f64();
    std::hint::black_box((&drive, &yb, &gz, &gf, &gw, &gwo));
    [fwd, bwd, wgt]
}

fn main() {
    let a: Vec<usize> = std::env::args()
        .skip(1)
        .map(|s| s.parse().expect("integer argument"))
        .collect();
    let get = |i: usize, d: usize| a.get(i).copied().unwrap_or(d);
    let (n_seq, t, nx, nf, ns, threads, repeats) = (
        get(0, 100),
        get(1, 1800),
        get(2, 20),
        get(3, 180),
        get(4, 20),
        get(5, 2).max(1),
        get(6, 3).max(1),
    );
    // 1: one readout product per step (the engine's shapes when the output is fed back).
    let readout_block = get(7, READOUT_BLOCK).max(1);
    let nr = nf + ns;
    let nz = nx + nr;
    // The engine's split: at most `threads` chunks of at least two sequences.
    let n_chunks = threads.clamp(1, (n_seq / 2).max(1));
    let sizes: Vec<usize> = (0..n_chunks)
        .map(|k| n_seq / n_chunks + usize::from(k < n_seq % n_chunks))
        .collect();
    let mut samples: Vec<[f64; 4]> = Vec::new();
    for _ in 0..=repeats {
        let parts: Vec<[f64; 3]> = std::thread::scope(|scope| {
            let handles: Vec<_> = sizes
                .iter()
                .map(|&s| {
                    let sh = Shapes {
                        s,
                        t,
                        nx,
                        nf,
                        nr,
                        nz,
                        readout_block,
                    };
                    scope.spawn(move || chunk_products(&sh))
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("thread"))
                .collect()
        });
        // Wall time of the products: the slowest thread's sum of timed sections.
        let mut g = [0.0f64; 4];
        for p in &parts {
            for (i, v) in p.iter().enumerate() {
                g[i] = g[i].max(*v);
            }
            g[3] = g[3].max(p.iter().sum());
        }
        samples.push(g);
    }
    samples.remove(0); // warm-up (page faults of the operands)
    let med = |i: usize| {
        let mut v: Vec<f64> = samples.iter().map(|g| g[i]).collect();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (s, tt) = (n_seq as f64, t as f64);
    let (fx, ff, fr, fz) = (nx as f64, nf as f64, nr as f64, nz as f64);
    let flop_fwd = 2.0 * s * ((tt - 1.0) * fr * fz + tt * fx * ff);
    let flop_bwd = 2.0 * s * (tt * ff * fx + (tt - 1.0) * (fz - fx) * fr);
    let flop_wgt = 2.0 * s * (tt - 1.0) * fr * fz + 2.0 * s * tt * fx * ff;
    println!(
        "{{\"library\": \"faer 0.24.4\", \"threads\": {threads}, \"readout_block\": {readout_block}, \"chunks\": {n_chunks}, \"products_s\": {:.6}, \"forward_s\": {:.6}, \"backward_s\": {:.6}, \"weights_s\": {:.6}, \"gflop\": {:.4}, \"gflop_forward\": {:.4}, \"gflop_backward\": {:.4}, \"gflop_weights\": {:.4}}}",
        med(3),
        med(0),
        med(1),
        med(2),
        (flop_fwd + flop_bwd + flop_wgt) * 1e-9,
        flop_fwd * 1e-9,
        flop_bwd * 1e-9,
        flop_wgt * 1e-9
    );
}
