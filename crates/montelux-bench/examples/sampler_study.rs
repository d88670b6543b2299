//! Independent vs Sobol camera samples: the cost per sample, and the Cornell box's per-pixel
//! error against the Mitsuba 3 reference at equal spp, over several seeds.
//!
//! `cargo run --release -p montelux-bench --example sampler_study -- [spp,spp,..] [seeds] [threads]`
//!
//! The camera-sample loop here is the render loop's (`render_tile`): film position from the
//! first 2D request, then the integrator, samples averaged per pixel; it takes the sampler
//! type as an argument, which `RenderOptions` does not carry yet. MSE is over pixels and RGB
//! channels; the reference's own noise (its per-sample variance / 8192 spp, known from
//! `ref_path_d8_var.exr`) is subtracted, so the ratio compares the renders' own errors.

use std::path::Path;
use std::time::Instant;

use montelux::image::read_image;
use montelux::render::sampler::Sampler;
use montelux::render::{Method, SamplerType, World};
use montelux::scene::load_file;
use rayon::prelude::*;

fn render(world: &World, method: &Method, kind: SamplerType, seed: u64, spp: u32) -> Vec<f64> {
    let (w, h) = world.size();
    (0..h)
        .into_par_iter()
        .flat_map_iter(|y| {
            (0..w).flat_map(move |x| {
                let pixel = y as u64 * w as u64 + x as u64;
                let mut acc = [0.0f64; 3];
                for s in 0..spp {
                    let mut sampler = Sampler::with_type(kind, seed, pixel, s as u64);
                    let u = sampler.next_2d();
                    let (pos, weight) = world.filter.sample(x, y, [u.x, u.y]);
                    let fp = world.film_position(pos[0], pos[1]);
                    let ray = world.camera.ray(fp.x, fp.y);
                    let l = method.radiance(world, &ray, &mut sampler) * weight;
                    if l.is_finite() {
                        acc[0] += l.x as f64;
                        acc[1] += l.y as f64;
                        acc[2] += l.z as f64;
                    }
                }
                acc.map(|a| a / spp as f64)
            })
        })
        .collect()
}

fn speed(kind: SamplerType) -> (f64, f64) {
    // One camera sample of a short path: the film 2D, then 4 bounces of (2D BSDF, 1D light
    // choice, 2D light): 13 requests, 22 dimensions.
    let n = 4_000_000u64;
    let t = Instant::now();
    let mut acc = 0.0f32;
    for s in 0..n {
        let mut sm = Sampler::with_type(kind, 7, s / 64, s % 64);
        let u = sm.next_2d();
        acc += u.x + u.y;
        for _ in 0..4 {
            let a = sm.next_2d();
            let b = sm.next_1d();
            let c = sm.next_2d();
            acc += a.x + a.y + b + c.x + c.y;
        }
    }
    let secs = t.elapsed().as_secs_f64();
    std::hint::black_box(acc);
    (secs / n as f64 * 1e9, secs / (n * 13) as f64 * 1e9)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let spps: Vec<u32> = args.get(1).map(|s| s.split(',').filter_map(|x| x.parse().ok()).collect()).unwrap_or(vec![16, 64]);
    let seeds: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(4);
    if let Some(t) = args.get(3).and_then(|s| s.parse::<usize>().ok()) {
        rayon::ThreadPoolBuilder::new().num_threads(t).build_global().unwrap();
    }
    for kind in SamplerType::ALL {
        let (per_sample, per_request) = speed(kind);
        println!("speed {kind}: {per_sample:.1} ns per camera sample of 13 requests (22 dims), {per_request:.2} ns per request");
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/scenes/cornell-box");
    let scene = load_file(&dir.join("scene.xml"), &[]).unwrap_or_else(|e| panic!("{e}"));
    let world = World::new(&scene).unwrap_or_else(|e| panic!("{e}"));
    let method = Method::from_scene(&scene.integrator).unwrap();
    let pick = |name: &str| -> Vec<f64> {
        let img = read_image(&dir.join(name)).unwrap_or_else(|e| panic!("{e}")).select(&["R", "G", "B"]).unwrap();
        img.data.iter().map(|&v| v as f64).collect()
    };
    let reference = pick("ref_path_d8.exr");
    let ref_var = pick("ref_path_d8_var.exr");
    let ref_noise = ref_var.iter().sum::<f64>() / ref_var.len() as f64 / 8192.0;
    let (w, h) = world.size();
    println!("cornell box {w}×{h}, {method:?}; reference noise (mean var/8192) {ref_noise:.3e}");
    for &spp in &spps {
        let mut mse = [Vec::new(), Vec::new()];
        let mut secs = [0.0f64; 2];
        for seed in 0..seeds {
            for (j, kind) in SamplerType::ALL.into_iter().enumerate() {
                let t = Instant::now();
                let img = render(&world, &method, kind, 1000 + seed, spp);
                secs[j] += t.elapsed().as_secs_f64();
                let m = img.iter().zip(&reference).map(|(a, b)| (a - b) * (a - b)).sum::<f64>() / img.len() as f64;
                mse[j].push(m - ref_noise);
            }
        }
        let stats = |v: &[f64]| {
            let m = v.iter().sum::<f64>() / v.len() as f64;
            let sd = (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (v.len().max(2) - 1) as f64).sqrt();
            (m, sd / (v.len() as f64).sqrt())
        };
        let (mi, si) = stats(&mse[0]);
        let (ms, ss) = stats(&mse[1]);
        println!(
            "spp {spp:>4}: MSE independent {mi:.4e} ± {si:.1e} (RMSE {:.4e}), sobol {ms:.4e} ± {ss:.1e} (RMSE {:.4e}); ratio {:.3}; time {:.2} s vs {:.2} s per render; per-seed ratios {:?}",
            mi.sqrt(),
            ms.sqrt(),
            ms / mi,
            secs[0] / seeds as f64,
            secs[1] / seeds as f64,
            mse[1].iter().zip(&mse[0]).map(|(a, b)| format!("{:.3}", a / b)).collect::<Vec<_>>()
        );
    }
}
