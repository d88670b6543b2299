//! Throughput of `PointSet::fill`: 2^20 points in 6 dimensions per call (a 48 MiB buffer,
//! bigger than the caches: bound by memory writes for the fast kinds), and the same points
//! as 16 calls of 2^16 into a 3 MiB buffer, one thread, for every kind. Prints points/s
//! (best of several) and then runs criterion on the 2^20 calls.

use std::hint::black_box;
use std::time::Instant;

use criterion::{Criterion, Throughput};
use montelux::mc::sequence::{PointSet, PointSetKind};

const N: usize = 1 << 20;
const DIM: usize = 6;

fn best_rate(set: &PointSet, out: &mut [f64]) -> f64 {
    let mut best = f64::INFINITY;
    for rep in 0..7 {
        let t = Instant::now();
        set.fill(rep, 0, out);
        black_box(&mut *out);
        best = best.min(t.elapsed().as_secs_f64());
    }
    N as f64 / best
}

/// The same N points as 16 calls of N/16 into one smaller buffer.
fn best_rate_small(set: &PointSet, out: &mut [f64]) -> f64 {
    let m = (N / 16) as u64;
    let mut best = f64::INFINITY;
    for rep in 0..7 {
        let t = Instant::now();
        for k in 0..16 {
            set.fill(rep, k * m, out);
            black_box(&mut *out);
        }
        best = best.min(t.elapsed().as_secs_f64());
    }
    N as f64 / best
}

fn main() {
    let mut out = vec![0.0f64; N * DIM];
    let mut small = vec![0.0f64; N / 16 * DIM];
    println!("fill() of {N} points in {DIM}D, one thread (best of 7); then as 16 calls of {}:", N / 16);
    for kind in PointSetKind::ALL {
        let set = PointSet::new(kind, DIM, N as u64, 1).expect("valid point set");
        let rate = best_rate(&set, &mut out);
        let rate_small = best_rate_small(&set, &mut small);
        println!("  {:<16} {:>8.1} M points/s   (2^16-point calls: {:>6.1} M points/s)", kind.name(), rate / 1e6, rate_small / 1e6);
    }

    let mut c = Criterion::default().configure_from_args().sample_size(10);
    let mut group = c.benchmark_group("fill_6d_2^20");
    group.throughput(Throughput::Elements(N as u64));
    for kind in PointSetKind::ALL {
        let set = PointSet::new(kind, DIM, N as u64, 1).expect("valid point set");
        let mut rep = 0u64;
        group.bench_function(kind.name(), |b| {
            b.iter(|| {
                rep += 1;
                set.fill(rep, 0, &mut out);
                black_box(out[0])
            })
        });
    }
    group.finish();
    c.final_summary();
}
