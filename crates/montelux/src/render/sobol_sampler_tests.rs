//! Tests of the Sobol camera sampler: the construction, marginal uniformity (chi-square),
//! the net property, independence across pixels and requests, and the variance it saves.
//! Fixed seeds; tolerances from standard errors; each test can fail (see the comments).

use super::*;
use crate::mc::chi2::{chi_square, sidak_alpha};
use crate::mc::rng::Pcg32;
use crate::mc::sequence::sobol_directions;
use crate::render::sampler::{Sampler, SamplerType};

/// Cell of u ∈ [0,1) among n equal cells.
fn cell(u: f32, n: usize) -> usize {
    ((u as f64 * n as f64) as usize).min(n - 1)
}

#[test]
fn directions_match_the_joe_kuo_table() {
    let dirs = sobol_directions();
    assert_eq!(c1_directions(), dirs[1], "C1 is Sobol's second dimension");
    let mut rng = Pcg32::new(5, 9);
    let fixed = [0u32, 1, 2, 3, 0xff, 0x100, 0xdead_beef, u32::MAX];
    for g in fixed.into_iter().chain((0..10_000).map(|_| rng.next_u32())) {
        let mut v = 0u32;
        for c in 0..32 {
            if g >> c & 1 == 1 {
                v ^= dirs[1][c];
            }
        }
        assert_eq!(c1_reversed(g), v, "g = {g:#x}");
    }
}

#[test]
fn pure_function_of_seed_pixel_sample_and_request() {
    let draw = |seed, pixel, s| {
        let mut a = SobolSampler::new(seed, pixel, s);
        let v: Vec<u32> = (0..6).flat_map(|_| a.next_2d_bits()).collect();
        v
    };
    // Any order of construction, same bits.
    let first = draw(3, 17, 9);
    for _ in 0..3 {
        let _ = draw(3, 18, 9);
        assert_eq!(draw(3, 17, 9), first);
    }
    assert_ne!(draw(4, 17, 9), first, "seed");
    assert_ne!(draw(3, 16, 9), first, "pixel");
    assert_ne!(draw(3, 17, 8), first, "sample");
    assert_ne!(draw(3, 17, 9 + (1 << 32)), first, "2^32 block");
    // The wrapper: `new` is the independent PCG stream, bit for bit.
    let mut a = Sampler::new(5, 6, 7);
    let mut b = Sampler::with_type(SamplerType::Independent, 5, 6, 7);
    let mut r = Pcg32::for_sample(5, 6, 7);
    for _ in 0..8 {
        let x = r.next_f32();
        assert_eq!(a.next_1d(), x);
        assert_eq!(b.next_1d(), x);
    }
    let mut c = Sampler::with_type(SamplerType::Sobol, 5, 6, 7);
    let mut d = SobolSampler::new(5, 6, 7);
    assert_eq!(c.next_2d().to_array(), d.next_2d());
    assert_eq!(c.next_1d(), d.next_1d());
    for k in SamplerType::ALL {
        assert_eq!(k.name().parse::<SamplerType>().unwrap(), k);
    }
    assert!("halton".parse::<SamplerType>().is_err());
}

/// Chi-square of the marginals over many pixels (each an independent randomisation) at a
/// fixed sample index: 1D request values on 64 bins, 2D request points on 16 × 16 cells,
/// and the joint (1D value of request k, 1D value of request k+1) on 16 × 16 cells (one
/// sample's coordinates must be independent). A biased or clumped scramble fails this.
#[test]
fn marginals_are_uniform_chi_square() {
    let pixels = 40_000usize;
    let samples = [0u64, 1, 2, 7, 1000, (1 << 31) + 5, (1 << 32) + 3];
    let tests = samples.len() * 4;
    let alpha = sidak_alpha(0.01, tests);
    for (si, &s) in samples.iter().enumerate() {
        let mut h1 = vec![0.0; 64];
        let mut h2 = vec![0.0; 256];
        let mut h2deep = vec![0.0; 256];
        let mut hj = vec![0.0; 256];
        for p in 0..pixels {
            let mut sm = SobolSampler::new(0x5eed + si as u64, p as u64, s);
            let film = sm.next_2d();
            let a = sm.next_1d();
            let b = sm.next_1d();
            for _ in 0..5 {
                sm.next_2d();
            }
            let deep = sm.next_2d();
            h1[cell(a, 64)] += 1.0;
            h2[cell(film[0], 16) * 16 + cell(film[1], 16)] += 1.0;
            h2deep[cell(deep[0], 16) * 16 + cell(deep[1], 16)] += 1.0;
            hj[cell(a, 16) * 16 + cell(b, 16)] += 1.0;
        }
        for (name, h) in [("1D", &h1), ("2D film", &h2), ("2D request 8", &h2deep), ("1D×1D joint", &hj)] {
            let e = vec![pixels as f64 / h.len() as f64; h.len()];
            let r = chi_square(h, &e, 5.0);
            assert!(r.passes(alpha), "sample {s}, {name}: {r}");
        }
    }
}

/// Whether `pts` (2^m of them) have exactly one point in every elementary interval
/// 2^-a × 2^-(m−a), a = 0..=m.
fn is_02_net(pts: &[[f32; 2]]) -> bool {
    let n = pts.len();
    let m = n.trailing_zeros();
    assert_eq!(1 << m, n);
    (0..=m).all(|a| {
        let (ca, cb) = (1usize << a, 1usize << (m - a));
        let mut seen = vec![false; n];
        pts.iter().all(|p| {
            let id = cell(p[0], ca) * cb + cell(p[1], cb);
            !std::mem::replace(&mut seen[id], true)
        })
    })
}

fn is_1d_net(xs: &[f32]) -> bool {
    let n = xs.len();
    let mut seen = vec![false; n];
    xs.iter().all(|&x| !std::mem::replace(&mut seen[cell(x, n)], true))
}

/// Request `k` (all 2D) of samples `idx` of `pixel`.
fn points(seed: u64, pixel: u64, k: usize, idx: impl Iterator<Item = u64>) -> Vec<[f32; 2]> {
    points_of(SobolSampler::new, seed, pixel, k, idx)
}

fn points_of(make: fn(u64, u64, u64) -> SobolSampler, seed: u64, pixel: u64, k: usize, idx: impl Iterator<Item = u64>) -> Vec<[f32; 2]> {
    idx.map(|s| {
        let mut sm = make(seed, pixel, s);
        for _ in 0..k {
            sm.next_2d();
        }
        sm.next_2d()
    })
    .collect()
}

/// The net property in 2D and 1D: first 2^m samples, an aligned later block (a progressive
/// pass), and, interleaved, the even-only / odd-only samples (the adaptive image / pilot
/// split). The f32 conversion keeps 24 bits, so m ≤ 12 is exact in both axes.
#[test]
fn every_aligned_block_is_a_net() {
    let il = SobolSampler::new_interleaved;
    for seed in [0u64, 1, 99] {
        for pixel in [0u64, 12345] {
            for m in 0..=12u32 {
                let n = 1u64 << m;
                for k in [0usize, 1, 4] {
                    assert!(is_02_net(&points(seed, pixel, k, 0..n)), "first 2^{m}, request {k}");
                    assert!(is_02_net(&points(seed, pixel, k, 5 * n..6 * n)), "block 5 of 2^{m}");
                    assert!(is_02_net(&points_of(il, seed, pixel, k, (0..n).map(|t| 2 * t))), "interleaved evens 2^{m}");
                    assert!(is_02_net(&points_of(il, seed, pixel, k, (0..n).map(|t| 2 * t + 1))), "interleaved odds 2^{m}");
                    assert!(is_02_net(&points_of(il, seed, pixel, k, (3 * n..4 * n).map(|t| 2 * t + 1))), "interleaved odds, block 3");
                }
                // 1D requests after a 2D one.
                let xs: Vec<f32> = (0..n)
                    .map(|s| {
                        let mut sm = SobolSampler::new(seed, pixel, s);
                        sm.next_2d();
                        sm.next_1d();
                        sm.next_1d()
                    })
                    .collect();
                assert!(is_1d_net(&xs), "1D, first 2^{m}");
            }
        }
    }
    // The property is not vacuous: a window of 64 that is not aligned is usually no
    // (0,6,2)-net, nor are plain (not interleaved) even samples.
    let unaligned = (0..20u64).filter(|&p| !is_02_net(&points(7, p, 0, 3..67))).count();
    assert!(unaligned > 10, "{unaligned}/20 unaligned windows fail");
    let evens = (0..20u64).filter(|&p| !is_02_net(&points(7, p, 0, (0..64).map(|t| 2 * t)))).count();
    assert_eq!(evens, 20, "plain even samples are a net with one digit fixed");
    // Interleaved streams are independent randomisations, and both parities differ.
    assert_ne!(points_of(il, 7, 3, 0, [0u64, 1].into_iter())[0], points_of(il, 7, 3, 0, [0u64, 1].into_iter())[1]);
}

/// Correlation across pixels and across requests: sample correlation of u and u′ over
/// N pairs; under independence r·√N is ≈ N(0,1) (for the within-pixel pairs the net's
/// negative correlation only shrinks it), so |r|·√N < 4.5 (≈ 1e-5 false alarm per test).
#[test]
fn independent_across_pixels_and_requests() {
    let (pixels, spp) = (4096u64, 64u64);
    let n = (pixels * spp) as f64;
    let corr = |pairs: &mut dyn FnMut(u64, u64) -> (f32, f32)| -> f64 {
        let (mut sx, mut sy, mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for p in 0..pixels {
            for s in 0..spp {
                let (x, y) = pairs(p, s);
                let (x, y) = (x as f64, y as f64);
                sx += x;
                sy += y;
                sxx += x * x;
                syy += y * y;
                sxy += x * y;
            }
        }
        let cov = sxy / n - sx / n * sy / n;
        cov / ((sxx / n - (sx / n).powi(2)) * (syy / n - (sy / n).powi(2))).sqrt()
    };
    let req = |seed: u64, p: u64, s: u64, k: usize| -> [f32; 2] {
        let mut sm = SobolSampler::new(seed, p, s);
        for _ in 0..k {
            sm.next_2d();
        }
        sm.next_2d()
    };
    type Pair<'a> = Box<dyn FnMut(u64, u64) -> (f32, f32) + 'a>;
    let cases: Vec<(&str, Pair)> = vec![
        ("pixel p vs p+1, request 0 x", Box::new(|p, s| (req(1, p, s, 0)[0], req(1, p + 1, s, 0)[0]))),
        ("pixel p vs p+width, request 2 y", Box::new(|p, s| (req(1, p, s, 2)[1], req(1, p + 640, s, 2)[1]))),
        ("request 0 x vs request 1 x", Box::new(|p, s| (req(2, p, s, 0)[0], req(2, p, s, 1)[0]))),
        ("request 0 y vs request 1 y", Box::new(|p, s| (req(2, p, s, 0)[1], req(2, p, s, 1)[1]))),
        ("request 0 x vs y", Box::new(|p, s| (req(2, p, s, 0)[0], req(2, p, s, 0)[1]))),
        ("request 1 x vs request 5 y", Box::new(|p, s| (req(2, p, s, 1)[0], req(2, p, s, 5)[1]))),
        ("seed 3 vs seed 4", Box::new(|p, s| (req(3, p, s, 0)[0], req(4, p, s, 0)[0]))),
    ];
    for (name, mut f) in cases {
        let z = corr(&mut *f) * n.sqrt();
        assert!(z.abs() < 4.5, "{name}: r·√N = {z:.2}");
    }
}

/// Variance of the per-pixel estimate (1/n) Σ f(u_s) over `reps` pixels for both samplers,
/// request `k` carrying the integrand's 2D point; returns (mean, variance) for each.
fn pixel_variance(kind: SamplerType, f: &dyn Fn(f32, f32) -> f64, n: u64, reps: u64, k: usize) -> (f64, f64) {
    let (mut s1, mut s2) = (0.0, 0.0);
    for p in 0..reps {
        let mut acc = 0.0;
        for s in 0..n {
            let mut sm = Sampler::with_type(kind, 2024, p, s);
            for _ in 0..k {
                sm.next_2d();
            }
            let u = sm.next_2d();
            acc += f(u.x, u.y);
        }
        let e = acc / n as f64;
        s1 += e;
        s2 += e * e;
    }
    let mean = s1 / reps as f64;
    (mean, (s2 / reps as f64 - mean * mean) * reps as f64 / (reps - 1) as f64)
}

/// Unbiased and lower variance at equal n, on a smooth and a discontinuous integrand (the
/// measured ratios are printed; run with --nocapture). Ratio tolerances are far from the
/// measured values: the sample variance over R replicates has relative standard error
/// ≈ √(2/R) (≈ 3 % here; more with heavy tails), and the means are held to 4.5 standard
/// errors of the replicate mean.
#[test]
fn variance_reduction_on_smooth_and_discontinuous_integrands() {
    use std::f64::consts::PI;
    let smooth = |x: f32, y: f32| -> f64 {
        let (x, y) = (x as f64, y as f64);
        (1.0 + 0.5 * (2.0 * PI * x).cos()) * (1.0 + 0.5 * (2.0 * PI * y).sin()) + x * y
    };
    let disk = |x: f32, y: f32| -> f64 {
        let (x, y) = (x as f64, y as f64);
        if x * x + y * y < 0.6 {
            1.0
        } else {
            0.0
        }
    };
    // (n, request, largest variance ratio accepted): about twice the measured ratios
    // (smooth 0.32, 0.040, 0.0045, 0.0004, 0.018; disk 0.51, 0.16, 0.074, 0.038, 0.075).
    let smooth_cases = [(4u64, 0usize, 0.6), (16, 0, 0.1), (64, 3, 0.012), (256, 0, 0.002), (100, 1, 0.05)];
    let disk_cases = [(4u64, 0usize, 0.8), (16, 0, 0.3), (64, 3, 0.15), (256, 0, 0.08), (100, 1, 0.15)];
    type Case<'a> = (&'a str, &'a dyn Fn(f32, f32) -> f64, f64, [(u64, usize, f64); 5]);
    let cases: [Case; 2] = [("smooth", &smooth, 1.25, smooth_cases), ("quarter disk", &disk, PI * 0.6 / 4.0, disk_cases)];
    let reps = 2000u64;
    for (name, f, exact, sizes) in cases {
        for (n, k, max_ratio) in sizes {
            let (mi, vi) = pixel_variance(SamplerType::Independent, f, n, reps, k);
            let (ms, vs) = pixel_variance(SamplerType::Sobol, f, n, reps, k);
            for (kind, m, v) in [("independent", mi, vi), ("sobol", ms, vs)] {
                let se = (v / reps as f64).sqrt();
                assert!((m - exact).abs() < 4.5 * se + 1e-7, "{name} n={n} {kind}: mean {m} vs {exact} (se {se:.2e})");
            }
            let ratio = vs / vi;
            eprintln!("variance ratio sobol/independent, {name}, n = {n}, request {k}: {ratio:.4} (independent var {vi:.3e})");
            assert!(ratio < max_ratio, "{name} n={n}: ratio {ratio}");
        }
    }
}

/// Padding: an integrand of two 1D requests, f = 1[u₀ < ½]·1[u₁ < ½]. Independent
/// requests give Var ≤ the i.i.d. value p(1−p)/n; without the index shuffle the two
/// requests' values are one nested permutation of each other and the estimate of every
/// pixel is 0 or ½ (Var = 1/16 at any n). The second half checks that this test would see it.
#[test]
fn padded_requests_are_decorrelated() {
    let (n, reps) = (64u64, 4000u64);
    let f = |a: f32, b: f32| if a < 0.5 && b < 0.5 { 1.0 } else { 0.0 };
    let var_of = |draw: &dyn Fn(u64, u64) -> (f32, f32)| -> f64 {
        let (mut s1, mut s2) = (0.0, 0.0);
        for p in 0..reps {
            let e = (0..n).map(|s| draw(p, s)).map(|(a, b)| f(a, b)).sum::<f64>() / n as f64;
            s1 += e;
            s2 += e * e;
        }
        s2 / reps as f64 - (s1 / reps as f64).powi(2)
    };
    let iid = 0.25 * 0.75 / n as f64;
    let ours = var_of(&|p, s| {
        let mut sm = SobolSampler::new(8, p, s);
        let a = sm.next_1d();
        (a, sm.next_1d())
    });
    eprintln!("padded 1D×1D indicator, n = {n}: var {ours:.3e}, i.i.d. {iid:.3e}, ratio {:.3}", ours / iid);
    assert!(ours < 1.15 * iid, "padding correlates requests: var {ours:.3e} vs i.i.d. {iid:.3e}");
    // The same construction without the shuffle (index = s): strongly correlated.
    let unshuffled = var_of(&|p, s| {
        let key = hash_words(&[8, TAG, p, 0]);
        let g = s as u32;
        let u = |k: u64| {
            let h = mix64(key.wrapping_add(k.wrapping_mul(GOLDEN)));
            to_unit(owen(g, (h >> 32) as u32).reverse_bits())
        };
        (u(1), u(2))
    });
    assert!(unshuffled > 0.03, "the unshuffled control should be degenerate: {unshuffled}");
}

#[test]
fn scene_samplers_map_to_camera_samplers() {
    use crate::scene::SamplerKind as K;
    assert_eq!(SamplerType::from_scene(K::Independent), SamplerType::Independent);
    for k in [K::Stratified, K::Multijitter, K::LdSampler, K::Orthogonal] {
        assert_eq!(SamplerType::from_scene(k), SamplerType::Sobol, "{}", k.name());
    }
    assert_eq!(SamplerType::default(), SamplerType::Independent);
}
