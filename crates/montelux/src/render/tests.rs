//! Closed-form checks of the estimators, each within 4 of its own standard errors:
//! irradiance from a spherical emitter E = π L sin²α (α its angular radius) and from a disk
//! on its axis E = π L R²/(R² + h²), for every direct strategy; the white furnace (a convex
//! diffuse sphere of albedo ρ under a constant sky L reflects ρL); the closed emitting
//! sphere (inside, L Σ_{k<d} ρᵏ at max_depth d, L/(1 − ρ) unbounded); a diffuse plane under
//! a constant sky (ρL); and bit-identical images on 1 and 2 threads.

use std::path::Path;

use glam::Vec3;

use super::*;
use crate::mc::estimate::EstimateN;
use crate::scene::load_string;

fn world(xml: &str) -> World {
    let scene = load_string(xml, Path::new("."), &[]).unwrap_or_else(|e| panic!("{e}"));
    World::new(&scene).unwrap_or_else(|e| panic!("{e}"))
}

fn assert_close(e: &EstimateN<3>, expected: Vec3, what: &str) {
    let (m, s) = (e.mean(), e.std_error());
    for c in 0..3 {
        // radiance is f32 in the render loop: allow its rounding (a few ulps) on top of 4σ
        let rounding = 1e-6 * expected[c].abs() as f64;
        let z = ((m[c] - expected[c] as f64).abs() - rounding).max(0.0) / s[c].max(1e-300);
        assert!(z < 4.0, "{what}: channel {c}: {} ± {} vs {} (z = {z:.2})", m[c], s[c], expected[c]);
    }
}

const SCENE_OPEN: &str = r#"<scene version="3.0.0"><sensor type="perspective"><film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>"#;

#[test]
fn render_irradiance_from_a_sphere_every_strategy() {
    // sphere of radius 1 at distance 2: sin α = 1/2, E = π L / 4
    let l = Vec3::new(1.0, 2.0, 3.0);
    let w = world(&format!(
        r#"{SCENE_OPEN}<shape type="sphere"><point name="center" x="0" y="0" z="2"/><float name="radius" value="1"/>
           <emitter type="area"><rgb name="radiance" value="1, 2, 3"/></emitter></shape></scene>"#
    ));
    let expected = std::f32::consts::PI * l * 0.25;
    let mut errors = Vec::new();
    for s in Strategy::ALL {
        let e = probe::irradiance(&w, Vec3::ZERO, Vec3::Z, 100_000, s, 11).unwrap();
        assert_close(&e, expected, s.name());
        errors.push(e.std_error()[1]);
    }
    // light sampling (visible cap) is exact up to the cosine: far below uniform directions
    assert!(errors[3] < 0.5 * errors[0], "{errors:?}");
}

#[test]
fn render_irradiance_from_a_disk_every_strategy() {
    // disk of radius 2 at height 1 facing down: E = π L R²/(R² + h²) = π L · 4/5
    let w = world(&format!(
        r#"{SCENE_OPEN}<shape type="disk"><transform name="to_world"><scale value="2"/><rotate x="1" angle="180"/><translate z="1"/></transform>
           <emitter type="area"><rgb name="radiance" value="0.5"/></emitter></shape></scene>"#
    ));
    let expected = Vec3::splat(std::f32::consts::PI * 0.5 * 0.8);
    for s in Strategy::ALL {
        let e = probe::irradiance(&w, Vec3::ZERO, Vec3::Z, 100_000, s, 12).unwrap();
        assert_close(&e, expected, s.name());
    }
}

#[test]
fn render_white_furnace_convex_sphere_reflects_rho_l() {
    for rho in [1.0f32, 0.6] {
        let w = world(&format!(
            r#"{SCENE_OPEN}<emitter type="constant"><rgb name="radiance" value="2"/></emitter>
               <shape type="sphere"><float name="radius" value="1"/><bsdf type="diffuse"><rgb name="reflectance" value="{rho}"/></bsdf></shape></scene>"#
        ));
        let path = Method::Path { max_depth: -1, rr_depth: 5, hide_emitters: false };
        let e = probe::radiance(&w, Vec3::new(0.3, 0.2, 5.0), Vec3::new(-0.06, -0.04, -1.0), 20_000, &path, 3).unwrap();
        assert_close(&e, Vec3::splat(2.0 * rho), "path");
        for s in Strategy::ALL {
            let e = probe::radiance(&w, Vec3::new(0.3, 0.2, 5.0), Vec3::new(-0.06, -0.04, -1.0), 20_000, &Method::direct(s), 4).unwrap();
            assert_close(&e, Vec3::splat(2.0 * rho), s.name());
        }
    }
}

#[test]
fn render_closed_emitting_sphere_geometric_series() {
    // inside a sphere emitting L inward with albedo ρ: L Σ_{k<d} ρᵏ, and L/(1 − ρ) unbounded
    let (l, rho) = (1.5f32, 0.5f32);
    let w = world(&format!(
        r#"{SCENE_OPEN}<shape type="sphere"><float name="radius" value="1"/><boolean name="flip_normals" value="true"/>
           <bsdf type="diffuse"><rgb name="reflectance" value="{rho}"/></bsdf><emitter type="area"><rgb name="radiance" value="{l}"/></emitter></shape></scene>"#
    ));
    let p = Vec3::new(0.1, -0.2, 0.3);
    for (depth, expected) in [(1, l), (2, l * (1.0 + rho)), (3, l * (1.0 + rho + rho * rho)), (-1, l / (1.0 - rho))] {
        let m = Method::Path { max_depth: depth, rr_depth: 5, hide_emitters: false };
        let e = probe::radiance(&w, p, Vec3::new(0.3, 0.5, -0.8), 40_000, &m, 5).unwrap();
        if depth == 1 {
            assert_eq!(e.mean()[0] as f32, l);
        } else {
            assert_close(&e, Vec3::splat(expected), &format!("max_depth {depth}"));
        }
    }
}

#[test]
fn render_diffuse_plane_under_constant_sky() {
    let w = world(&format!(
        r#"{SCENE_OPEN}<emitter type="constant"><rgb name="radiance" value="0.8, 1.0, 1.2"/></emitter>
           <shape type="rectangle"><transform name="to_world"><scale value="1000"/></transform><bsdf type="diffuse"><rgb name="reflectance" value="0.25, 0.5, 0.75"/></bsdf></shape></scene>"#
    ));
    let expected = Vec3::new(0.8 * 0.25, 0.5, 1.2 * 0.75);
    for m in Strategy::ALL.map(Method::direct).into_iter().chain([Method::Path { max_depth: 8, rr_depth: 5, hide_emitters: false }]) {
        let e = probe::radiance(&w, Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.2, 0.1, -1.0), 20_000, &m, 6).unwrap();
        assert_close(&e, expected, &m.name());
    }
    // irradiance on the plane from the sky: π L (the plane blocks nothing above it)
    for s in Strategy::ALL {
        let e = probe::irradiance(&w, Vec3::new(0.0, 0.0, 1e-3), Vec3::Z, 20_000, s, 7).unwrap();
        assert_close(&e, std::f32::consts::PI * Vec3::new(0.8, 1.0, 1.2), s.name());
    }
}

#[test]
fn render_point_light_is_exact_for_every_strategy() {
    // a point light of intensity I at height 2 over a point facing up: E = I / 4
    let w =
        world(&format!(r#"{SCENE_OPEN}<emitter type="point"><point name="position" x="0" y="0" z="2"/><rgb name="intensity" value="4"/></emitter></scene>"#));
    for s in Strategy::ALL {
        let e = probe::irradiance(&w, Vec3::ZERO, Vec3::Z, 100, s, 8).unwrap();
        assert!((e.mean()[0] - 1.0).abs() < 1e-5, "{}: {:?}", s.name(), e.mean());
    }
}

#[test]
fn render_same_seed_same_image_on_1_and_2_threads() {
    let scene = crate::scene::Scene::cornell_box_with(&[("res".into(), "24".into())]).unwrap();
    let w = World::new(&scene).unwrap();
    let run = |threads| {
        let mut o = RenderOptions::new(Method::from_scene(&scene.integrator).unwrap(), 6);
        o.threads = Some(threads);
        o.seed = 42;
        let out = render(&w, &o, &mut |_| true).unwrap();
        (out.film.mean_rgb(), out.film.stderr_rgb(), out.film.counts())
    };
    let (a, b) = (run(1), run(2));
    assert!(a.0.iter().zip(&b.0).all(|(x, y)| x.to_bits() == y.to_bits()));
    assert!(a.1.iter().zip(&b.1).all(|(x, y)| x.to_bits() == y.to_bits()));
    assert_eq!(a.2, b.2);
    assert!(a.2.iter().all(|&n| n == 6), "{:?}", &a.2[..4]);
}

/// 100 tiles: one thread renders them in groups of 64 and 36, two in one group of 100 (and
/// splits each group differently); every pixel still takes its parts in the same order.
#[test]
fn render_same_image_whatever_the_tile_groups() {
    let scene = crate::scene::Scene::cornell_box_with(&[("res".into(), "160".into())]).unwrap();
    let w = World::new(&scene).unwrap();
    let run = |threads| {
        let mut o = RenderOptions::new(Method::direct(Strategy::Mis), 3);
        o.threads = Some(threads);
        o.seed = 9;
        let out = render(&w, &o, &mut |_| true).unwrap();
        let bits = |v: Vec<f32>| v.into_iter().map(f32::to_bits).collect::<Vec<_>>();
        (bits(out.film.mean_rgb()), bits(out.film.stderr_rgb()))
    };
    assert!(run(1) == run(2), "the image depends on the grouping of the tiles");
}

/// A target-error render, adaptive or not, is a function of its seed and options: the same
/// film (means, errors, counts), stop and convergence on 1 and 2 threads, twice, and however
/// the passes fall — a progress callback that sleeps makes the clock size them differently.
#[test]
fn render_target_error_renders_are_reproducible_whatever_the_timing() {
    let scene = crate::scene::Scene::cornell_box_with(&[("res".into(), "24".into())]).unwrap();
    let w = World::new(&scene).unwrap();
    for adaptive in [false, true] {
        let run = |threads: usize, sleep_ms: u64| {
            let mut o = RenderOptions::new(Method::direct(Strategy::Mis), 1);
            o.target_error = Some(0.08);
            o.target_fraction = 0.9;
            o.max_spp = 4096;
            o.min_spp = 8;
            o.adaptive = adaptive;
            o.threads = Some(threads);
            o.seed = 42;
            let out = render(&w, &o, &mut |_| {
                std::thread::sleep(std::time::Duration::from_millis(sleep_ms));
                true
            })
            .unwrap();
            let bits = |v: Vec<f32>| v.into_iter().map(f32::to_bits).collect::<Vec<_>>();
            (bits(out.film.mean_rgb()), bits(out.film.stderr_rgb()), out.film.counts(), out.samples, out.stop, out.converged, out.passes)
        };
        let a = run(1, 0);
        assert_eq!(a.4, StopReason::TargetErrorReached, "adaptive {adaptive}");
        if adaptive {
            assert!(a.2.iter().any(|&c| c != a.2[0]), "adaptive: pixels stopped at different counts");
        }
        for (threads, sleep_ms) in [(1, 0), (2, 0), (1, 15), (2, 4)] {
            let b = run(threads, sleep_ms);
            let what = format!("adaptive {adaptive}, {threads} threads, {sleep_ms} ms per pass ({} passes vs {})", b.6, a.6);
            assert!(a.0 == b.0 && a.1 == b.1, "{what}: the image differs");
            assert_eq!((&a.2, a.3, a.4, a.5), (&b.2, b.3, b.4, b.5), "{what}: counts, samples, stop or convergence differ");
        }
    }
}

#[test]
fn render_unsupported_plugins_are_refused_by_name() {
    let scene = load_string(
        &format!(r#"{SCENE_OPEN}<shape type="sphere"><bsdf type="roughplastic"><texture type="checkerboard" name="alpha"/></bsdf></shape></scene>"#),
        Path::new("."),
        &[],
    )
    .unwrap();
    let e = World::new(&scene).unwrap_err().to_string();
    assert!(e.contains("roughplastic") && e.contains("not supported yet"), "{e}");
    assert!(e.contains("defined at <string>:1"), "names the file and line: {e}");
    let scene = load_string(&format!(r#"{SCENE_OPEN}<emitter type="constant"/><emitter type="constant"/></scene>"#), Path::new("."), &[]).unwrap();
    let e = World::new(&scene).unwrap_err().to_string();
    assert!(e.contains("environment emitter") && e.contains("not supported yet"), "{e}");
}

#[test]
fn render_time_limit_and_cancel_stop_after_a_whole_pass() {
    let scene = crate::scene::Scene::cornell_box_with(&[("res".into(), "32".into())]).unwrap();
    let w = World::new(&scene).unwrap();
    let mut o = RenderOptions::new(Method::from_scene(&scene.integrator).unwrap(), 1 << 20);
    o.time_limit = Some(0.3);
    let out = render(&w, &o, &mut |_| true).unwrap();
    assert_eq!(out.stop, StopReason::TimeLimit);
    let counts = out.film.counts();
    assert!(counts.iter().all(|&n| n == counts[0] && n > 0), "every pixel has the same true count");
    let mut calls = 0;
    o.time_limit = None;
    let out = render(&w, &o, &mut |_| {
        calls += 1;
        calls < 3
    })
    .unwrap();
    assert_eq!((out.stop, out.passes), (StopReason::Cancelled, 3));
}

#[test]
fn render_target_error_is_reached_and_counts_are_honest() {
    let scene = crate::scene::Scene::cornell_box_with(&[("res".into(), "32".into())]).unwrap();
    let w = World::new(&scene).unwrap();
    for adaptive in [false, true] {
        let mut o = RenderOptions::new(Method::direct(Strategy::Mis), 1);
        o.target_error = Some(0.05);
        o.target_fraction = 0.9;
        o.adaptive = adaptive;
        let out = render(&w, &o, &mut |_| true).unwrap();
        assert_eq!(out.stop, StopReason::TargetErrorReached, "adaptive {adaptive}");
        // recompute the criterion from the image's own estimates
        let (img, err) = (out.film.mean_rgb(), out.film.stderr_rgb());
        let lum = |v: &[f32]| 0.212671 * v[0] as f64 + 0.715160 * v[1] as f64 + 0.072169 * v[2] as f64;
        let counts = out.film.counts();
        assert_eq!(out.samples, out.film.drawn_samples());
        assert!(counts.iter().map(|&c| c as u64).sum::<u64>() <= out.samples);
        let mean_y: f64 = img.chunks(3).map(lum).sum::<f64>() / counts.len() as f64;
        if !adaptive {
            // the stderr of Y is not a linear function of the RGB stderrs; use a bound
            let ok = img.chunks(3).zip(err.chunks(3)).filter(|(m, s)| 1.96 * lum(s) <= 0.05 * lum(m).max(0.01 * mean_y) * 1.2).count();
            assert!(ok as f64 >= 0.85 * counts.len() as f64, "{ok}");
        } else {
            assert!(counts.iter().any(|&c| c != counts[0]), "adaptive sends samples where needed");
        }
    }
}

/// A film larger than the memory the process can have is refused before it is allocated
/// (a 100,000² film used to abort the process), naming its size and need.
#[test]
fn render_a_film_too_large_for_memory_is_refused_before_allocation() {
    let scene = crate::scene::Scene::cornell_box_with(&[("res".into(), "100000".into()), ("spp".into(), "1".into())]).unwrap();
    let world = World::new(&scene).unwrap();
    let e = render(&world, &RenderOptions::new(Method::direct(Strategy::Light), 1), &mut |_| true).unwrap_err().to_string();
    assert!(e.contains("100000×100000") && e.contains("GiB"), "{e}");
    // the estimate matches what the film holds, to within the end's conversions
    let filter = world.filter.x().filter();
    let (w, h) = (96u32, 64u32);
    let film = film::Film::new(w, h, false, true, filter, film::Reconstruction::Splat);
    let held: u64 = (w * h) as u64 * 64;
    let estimate = film::Film::memory_estimate(w, h, false, true, filter, film::Reconstruction::Splat);
    assert!(estimate > held && estimate < 2000 * (w * h) as u64, "{estimate}");
    assert_eq!(film.tiles.len(), 6 * 4);
}

/// The film holds at most 64 bytes a pixel (issue 22: it held about 361), 32 without error
/// bars, and an 8K film with its image fits in 4 GB.
#[test]
fn render_film_bytes_per_pixel_at_most_64() {
    assert_eq!(film::Film::bytes_per_pixel(false, true), 64);
    assert_eq!(film::Film::bytes_per_pixel(false, false), 32);
    let gaussian = crate::scene::sensor::RFilter::Gaussian { stddev: 0.5 };
    for (w, h) in [(7680u32, 4320u32), (2048, 2048), (1000, 7)] {
        let pixels = w as u64 * h as u64;
        let estimate = film::Film::memory_estimate(w, h, false, true, gaussian, film::Reconstruction::Splat);
        let image = pixels * 7 * 4;
        let film_bytes = estimate - image;
        // the store, its tiles' bookkeeping (< 1 B a pixel at 16 × 16) and the windows in flight
        assert!(film_bytes <= pixels * 65 + film::WINDOW_BUDGET, "{w}×{h}: {film_bytes} bytes, {} a pixel", film_bytes / pixels);
    }
    let eight_k = film::Film::memory_estimate(7680, 4320, false, true, gaussian, film::Reconstruction::Splat);
    assert!(eight_k < 4_000_000_000, "8K: {eight_k} bytes");
}

/// What does not fit is refused with its size and need, not allocated and aborted.
#[test]
fn render_check_fits_names_the_size_and_the_bytes() {
    let e = render_loop::check_fits(7680, 4320, 3 << 30, 1 << 30).unwrap_err().to_string();
    assert!(e.contains("7680×4320") && e.contains(&format!("{} bytes", 3u64 << 30)) && e.contains("GiB"), "{e}");
    assert!(render_loop::check_fits(7680, 4320, 1 << 30, 1 << 30).is_ok());
}

/// A film without error bars holds the same image (bit for bit) and NaN errors.
#[test]
fn render_without_error_bars_same_image() {
    let scene = crate::scene::Scene::cornell_box_with(&[("res".into(), "24".into())]).unwrap();
    let w = World::new(&scene).unwrap();
    let run = |error_bars| {
        let mut o = RenderOptions::new(Method::from_scene(&scene.integrator).unwrap(), 4);
        o.error_bars = error_bars;
        o.seed = 5;
        render(&w, &o, &mut |_| true).unwrap().film
    };
    let (a, b) = (run(true), run(false));
    assert!(a.mean_rgb().iter().zip(&b.mean_rgb()).all(|(x, y)| x.to_bits() == y.to_bits()));
    assert!(a.stderr_rgb().iter().all(|e| e.is_finite()));
    assert!(b.stderr_rgb().iter().all(|e| e.is_nan()));
    assert_eq!(a.counts(), b.counts());
}
