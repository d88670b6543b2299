//! Veach's multiple-importance-sampling scene (scenes/veach-mis.xml, after fig. 9.2 of his
//! thesis): four glossy plates of increasing roughness lit by four equal-power spherical
//! lights of increasing radius, rendered by direct lighting with BSDF sampling, light
//! sampling and MIS (power heuristic).
//!
//! 1. The three strategies are unbiased estimators of the same image: their 8×8 block means
//!    agree pairwise within a z-test using each render's own standard errors, and so do
//!    their image means.
//! 2. MIS wins: its mean per-pixel variance at equal spp is below both single strategies'
//!    (the table of `render::compare` with times and efficiencies is printed; run with
//!    `--nocapture` to see it).
//!
//! Emitters seen directly by the camera are hidden (as `compare` does): that term is the
//! same for every strategy and only adds pixel-filter noise at the lights' edges.

use std::path::Path;

use montelux::render::compare::{compare, method_of};
use montelux::render::{render, RenderOptions, Strategy, World};
use montelux::scene::load_file;

const BLOCK: usize = 8;

/// The tests render one at a time: `compare`'s timings would otherwise include the other
/// test's renders competing for the same cores.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn world() -> World {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/veach-mis.xml");
    let scene = load_file(&path, &[]).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    World::new(&scene).unwrap_or_else(|e| panic!("{e}"))
}

/// Mean and standard error (H × W × 3 each) of one strategy's render.
fn render_strategy(world: &World, s: Strategy, spp: u32, seed: u64) -> (Vec<f32>, Vec<f32>) {
    let mut o = RenderOptions::new(method_of(s, false), spp);
    o.seed = seed;
    let out = render(world, &o, &mut |_| true).unwrap();
    (out.film.mean_rgb(), out.film.stderr_rgb())
}

/// Per 8×8 block (partial blocks at the right and bottom edges included) and channel:
/// (mean, standard error of the mean). Pixels are independent (box filter, one pixel per
/// sample), so the block's variance is the sum of its pixels' over n².
fn blocks(mean: &[f32], se: &[f32], w: usize, h: usize) -> Vec<[(f64, f64); 3]> {
    let mut out = Vec::new();
    for by in (0..h).step_by(BLOCK) {
        for bx in (0..w).step_by(BLOCK) {
            let mut acc = [(0.0f64, 0.0f64); 3];
            let mut n = 0usize;
            for y in by..(by + BLOCK).min(h) {
                for x in bx..(bx + BLOCK).min(w) {
                    let i = (y * w + x) * 3;
                    for c in 0..3 {
                        acc[c].0 += mean[i + c] as f64;
                        acc[c].1 += (se[i + c] as f64).powi(2);
                    }
                    n += 1;
                }
            }
            out.push(acc.map(|(m, v)| (m / n as f64, v.sqrt() / n as f64)));
        }
    }
    out
}

/// Image mean and its standard error, per channel.
fn image_mean(mean: &[f32], se: &[f32]) -> [(f64, f64); 3] {
    let n = (mean.len() / 3) as f64;
    let mut acc = [(0.0f64, 0.0f64); 3];
    for (m, s) in mean.chunks(3).zip(se.chunks(3)) {
        for c in 0..3 {
            acc[c].0 += m[c] as f64;
            acc[c].1 += (s[c] as f64).powi(2);
        }
    }
    acc.map(|(m, v)| (m / n, v.sqrt() / n))
}

#[test]
fn veach_mis_strategies_agree() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let world = world();
    let (w, h) = world.size();
    let (w, h) = (w as usize, h as usize);
    // 256 spp: each 8×8 block then has 16,384 samples, enough for BSDF sampling to hit
    // the smallest light from the roughest plate often enough for its standard error to
    // mean something (see the restriction below).
    let spp = 256;
    let strategies = [Strategy::Bsdf, Strategy::Light, Strategy::Mis];
    // independent seeds, so the renders' errors are independent and add in the z-test
    let renders: Vec<_> = strategies.iter().enumerate().map(|(k, &s)| render_strategy(&world, s, spp, 1000 + k as u64)).collect();
    let block: Vec<_> = renders.iter().map(|(m, s)| blocks(m, s, w, h)).collect();
    let image: Vec<_> = renders.iter().map(|(m, s)| image_mean(m, s)).collect();
    let overall = image[2].iter().map(|c| c.0).sum::<f64>() / 3.0;
    // Restrictions, each counted and printed. A block (and channel) is tested only where
    // (a) both means are at least 20% of the image mean: the plates' highlights. Below
    //     that are the unlit gaps (a difference of ~0 over a standard error of ~0 says
    //     nothing; an all-zero block has no standard error at all) and the dark backdrop,
    //     lit diffusely by all four lights, a quarter of it by the r = 0.03 one; and
    // (b) both relative standard errors are at most 10% (≳ 100 effective samples).
    // Both exclude where BSDF sampling cannot be z-tested at any affordable spp: the small
    // lights seen from the backdrop or in the rough plates are hit by a BSDF sample with
    // probability ~1e-4 or less, so a block of 8-16k samples scores a hit or two, or none,
    // and its sample variance knows nothing of the contribution it missed (mean and
    // standard error both too low) while light sampling sees it plainly. That heavy tail is
    // exactly what Veach's scene exhibits; it is not a bias.
    // The image means, which pool every sample, are compared in full.
    let floor = 0.2 * overall;

    for a in 0..3 {
        for b in a + 1..3 {
            let (mut max_z, mut at, mut tested, mut dark, mut noisy) = (0.0f64, (0usize, 0usize), 0usize, 0usize, 0usize);
            for (k, (ba, bb)) in block[a].iter().zip(&block[b]).enumerate() {
                for c in 0..3 {
                    let ((ma, sa), (mb, sb)) = (ba[c], bb[c]);
                    if ma.min(mb) < floor {
                        dark += 1;
                        continue;
                    }
                    if sa > 0.1 * ma || sb > 0.1 * mb {
                        noisy += 1;
                        continue;
                    }
                    let se = (sa * sa + sb * sb).sqrt();
                    assert!(se > 0.0, "block {k} channel {c}: {ma} vs {mb} with zero standard error");
                    let z = (ma - mb) / se;
                    tested += 1;
                    if z.abs() > max_z.abs() {
                        max_z = z;
                        at = (k, c);
                    }
                }
            }
            let bw = w.div_ceil(BLOCK);
            let (k, c) = at;
            eprintln!(
                "{} vs {}: {tested} block-channels tested, skipped: {dark} with a mean < {floor:.2e}, {noisy} with a relative standard error > 10%; max |z| {:.2} at block ({}, {}) channel {c}: {:.4e} ± {:.1e} vs {:.4e} ± {:.1e}",
                strategies[a].name(),
                strategies[b].name(),
                max_z.abs(),
                k % bw,
                k / bw,
                block[a][k][c].0,
                block[a][k][c].1,
                block[b][k][c].0,
                block[b][k][c].1
            );
            assert!(max_z.abs() < 5.0, "{} vs {}: block z = {max_z:.2}", strategies[a].name(), strategies[b].name());
            for c in 0..3 {
                let ((ma, sa), (mb, sb)) = (image[a][c], image[b][c]);
                let z = (ma - mb) / (sa * sa + sb * sb).sqrt();
                eprintln!("  image mean, channel {c}: {ma:.5e} ± {sa:.1e} vs {mb:.5e} ± {sb:.1e}, z = {z:.2}");
                assert!(z.abs() < 4.0, "{} vs {}: image mean channel {c}, z = {z:.2}", strategies[a].name(), strategies[b].name());
            }
        }
    }
}

#[test]
fn veach_mis_wins() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let world = world();
    let c = compare(&world, &[Strategy::Bsdf, Strategy::Light, Strategy::Mis], 32, 7, None).unwrap();
    println!("{}", c.table());
    let [bsdf, light, mis] = [&c.results[0], &c.results[1], &c.results[2]];
    // Equal-spp variance: deterministic for the fixed seed, unlike the timings.
    assert!(mis.variance_of_mean < bsdf.variance_of_mean, "mis {} ≥ bsdf {}", mis.variance_of_mean, bsdf.variance_of_mean);
    assert!(mis.variance_of_mean < light.variance_of_mean, "mis {} ≥ light {}", mis.variance_of_mean, light.variance_of_mean);
    // Efficiency (variance × time) is printed, not asserted: timings on a shared machine
    // are noisy.
    println!(
        "efficiency relative to bsdf: light {:.3}, mis {:.3}; mis/light {:.3}",
        light.relative_efficiency,
        mis.relative_efficiency,
        mis.efficiency / light.efficiency
    );
}
