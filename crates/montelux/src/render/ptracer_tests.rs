//! The particle tracer (ptracer.rs) against closed forms and the path tracer, within
//! tolerances from the estimates' own standard errors (fixed seeds):
//!
//! - a diffuse plane under a point light, seen from above through a box filter: each pixel
//!   is the mean over its footprint of L(x) = ρ/π · I cos θ / r² (midpoint quadrature, 8×8
//!   points a pixel); the z-scores (image − exact)/stderr have mean ≈ 0 and variance ≈ 1
//!   (the error bars are calibrated), max |z| < 5;
//! - a rectangle area emitter seen directly: Le where it covers the pixel, 0 around it; and
//!   nothing with hide_emitters; max_depth 1 sees the emitter only, 0 nothing;
//! - a small scene of diffuse and glossy surfaces agrees with the path tracer (box filter,
//!   where both estimate the same pixel mean), pinhole and thin lens: z-scores of unit
//!   variance (within 0.3: a glossy sphere's caustic on the floor makes the particle
//!   tracer's per-pixel samples heavy-tailed, so its error bars are a little short at low
//!   counts: variance 1.48 at 512 spp with α = 0.3, 1.06–1.10 at 2048 with α = 0.6), max |z| < 5;
//! - every emitter that samples rays (spot, directional, constant, envmap, sunsky, projector; area
//!   and point above) agrees with the path tracer on a small scene of its own (box filter;
//!   the environments seen directly past a small floor, as Mitsuba's ptracer sees them);
//! - the same seed gives the same image on 1 and 2 threads and any pass schedule;
//! - what does not apply is refused.

use std::path::Path;

use super::method::Method;
use super::method::PTracer;
use super::options::RenderOptions;
use super::render_loop::render;
use super::world::World;
use crate::scene::load_string;

fn world(xml: &str) -> World {
    let scene = load_string(xml, Path::new("."), &[]).unwrap_or_else(|e| panic!("{e}"));
    World::new(&scene).unwrap_or_else(|e| panic!("{e}"))
}

fn ptracer(max_depth: i32, hide_emitters: bool) -> Method {
    Method::PTracer(PTracer { max_depth, rr_depth: 5, hide_emitters, samples_per_pass: None })
}

fn sensor(w: u32, h: u32, filter: &str, camera: &str) -> String {
    format!(
        r#"<sensor type="{camera}">
            <float name="fov" value="40"/>
            <transform name="to_world"><lookat origin="0, 0, 3" target="0, 0, 0" up="0, 1, 0"/></transform>
            <film type="hdrfilm"><integer name="width" value="{w}"/><integer name="height" value="{h}"/><rfilter type="{filter}"/></film>
        </sensor>"#
    )
}

/// (mean, variance, max |z|) of the z-scores of one channel's pixels.
fn z_stats(z: &[f64]) -> (f64, f64, f64) {
    let n = z.len() as f64;
    let mean = z.iter().sum::<f64>() / n;
    let var = z.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0);
    (mean, var, z.iter().fold(0.0f64, |m, v| m.max(v.abs())))
}

#[test]
fn ptracer_diffuse_plane_under_a_point_light_matches_the_closed_form() {
    let (w, h) = (24u32, 20u32);
    let (rho, intensity, light) = (0.6f64, 2.0f64, glam::DVec3::new(0.3, 0.2, 1.0));
    // the plane's front, or the back of a twosided plane facing away (the mirrored frame)
    for (flip, bsdf) in [("", "diffuse"), (r#"<rotate x="1" angle="180"/>"#, "twosided")] {
        let inner = format!(r#"<bsdf type="diffuse"><rgb name="reflectance" value="{rho}, {rho}, {rho}"/></bsdf>"#);
        let material = if bsdf == "twosided" {
            format!(r#"<bsdf type="twosided">{inner}<bsdf type="diffuse"><rgb name="reflectance" value="{rho}, {rho}, {rho}"/></bsdf></bsdf>"#)
        } else {
            inner
        };
        let xml = format!(
            r#"<scene version="3.0.0">{}
            <emitter type="point"><point name="position" x="{}" y="{}" z="{}"/><rgb name="intensity" value="{intensity}, {intensity}, {intensity}"/></emitter>
            <shape type="rectangle"><transform name="to_world"><scale value="10, 10, 1"/>{flip}</transform>
                {material}</shape>
        </scene>"#,
            sensor(w, h, "box", "perspective"),
            light.x,
            light.y,
            light.z
        );
        let world = world(&xml);
        let mut o = RenderOptions::new(ptracer(-1, false), 400);
        o.seed = 7;
        let out = render(&world, &o, &mut |_| true).unwrap();
        let px = out.film.pixels();
        // the exact pixel: the mean of L over its footprint (8×8 midpoints)
        let radiance = |x: f32, y: f32| {
            let ray = world.camera.ray(x, y);
            let t = -ray.o.z as f64 / ray.d.z as f64;
            let p = ray.o.as_dvec3() + ray.d.as_dvec3() * t;
            let d = light - p;
            let r2 = d.length_squared();
            rho / std::f64::consts::PI * intensity * (d.z / r2.sqrt()) / r2
        };
        let mut z = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let mut exact = 0.0;
                for j in 0..8 {
                    for i in 0..8 {
                        exact += radiance(x as f32 + (i as f32 + 0.5) / 8.0, y as f32 + (j as f32 + 0.5) / 8.0);
                    }
                }
                exact /= 64.0;
                let p = px[(y * w + x) as usize];
                z.push((p.mean[1] - exact) / p.std_error[1]);
            }
        }
        let (mean, var, max) = z_stats(&z);
        eprintln!("point light on a plane ({bsdf}): z mean {mean:.3}, variance {var:.3}, max |z| {max:.2} over {} pixels", z.len());
        assert!(max < 5.0, "max |z| {max}");
        assert!(mean.abs() < 5.0 / (z.len() as f64).sqrt(), "mean z {mean}");
        // the variance of n unit-variance z-scores has a standard deviation ≈ √(2/n) ≈ 0.07
        assert!((var - 1.0).abs() < 0.3, "z variance {var}: the error bars are not calibrated");
    }
}

#[test]
fn ptracer_sees_an_area_emitter_directly_unless_hidden() {
    let (w, h) = (20u32, 20u32);
    let xml = format!(
        r#"<scene version="3.0.0">{}
            <shape type="rectangle"><transform name="to_world"><scale value="0.5, 0.5, 1"/></transform>
                <emitter type="area"><rgb name="radiance" value="3, 2, 1"/></emitter></shape>
        </scene>"#,
        sensor(w, h, "box", "perspective")
    );
    let world = world(&xml);
    // the emitter covers film positions whose ray meets |x|, |y| ≤ 0.5 at z = 0
    let inside = |x: f32, y: f32| {
        let ray = world.camera.ray(x, y);
        let t = -ray.o.z / ray.d.z;
        let p = ray.o + ray.d * t;
        p.x.abs() < 0.5 && p.y.abs() < 0.5
    };
    let mut o = RenderOptions::new(ptracer(-1, false), 64);
    o.seed = 3;
    let px = render(&world, &o, &mut |_| true).unwrap().film.pixels();
    let (mut full, mut empty) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let corners = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)].map(|(i, j)| inside(x as f32 + i, y as f32 + j));
            let p = px[(y * w + x) as usize];
            if corners.iter().all(|&c| c) {
                full += 1;
                for (c, le) in [3.0, 2.0, 1.0].into_iter().enumerate() {
                    let z = (p.mean[c] - le) / p.std_error[c];
                    assert!(z.abs() < 5.0, "pixel ({x}, {y}) channel {c}: {} vs {le} (z {z})", p.mean[c]);
                }
            } else if corners.iter().all(|&c| !c) {
                empty += 1;
                assert_eq!(p.mean[3], 0.0, "pixel ({x}, {y}) outside the emitter");
            }
        }
    }
    assert!(full > 20 && empty > 100, "{full} pixels inside, {empty} outside");
    // hidden, or max_depth 0: nothing; max_depth 1: the emitter (no surface to light here)
    for (method, lit) in [(ptracer(-1, true), false), (ptracer(0, false), false), (ptracer(1, false), true)] {
        let o = RenderOptions::new(method.clone(), 8);
        let img = render(&world, &o, &mut |_| true).unwrap().film.mean_rgb();
        assert_eq!(img.iter().any(|&v| v > 0.0), lit, "{method:?}");
    }
}

/// A small scene of diffuse and glossy surfaces under a rectangle light (and a point light).
fn small_scene(filter: &str, camera: &str) -> String {
    let camera = if camera == "orthographic" {
        sensor(24, 24, filter, camera).replace(r#"<float name="fov" value="40"/>"#, "")
    } else if camera == "thinlens" {
        sensor(24, 24, filter, camera)
            .replace(r#"<float name="fov""#, r#"<float name="aperture_radius" value="0.1"/><float name="focus_distance" value="3"/><float name="fov""#)
    } else {
        sensor(24, 24, filter, camera)
    };
    format!(
        r#"<scene version="3.0.0">{camera}
            <shape type="rectangle"><transform name="to_world"><scale value="0.4, 0.4, 1"/><rotate y="1" angle="-150"/><translate x="1.3" y="0.3" z="1.4"/></transform>
                <emitter type="area"><rgb name="radiance" value="8, 7, 6"/></emitter></shape>
            <emitter type="point"><point name="position" x="-0.8" y="0.8" z="1"/><rgb name="intensity" value="0.5, 0.6, 0.8"/></emitter>
            <shape type="rectangle"><transform name="to_world"><scale value="3, 3, 1"/></transform>
                <bsdf type="diffuse"><rgb name="reflectance" value="0.7, 0.6, 0.5"/></bsdf></shape>
            <shape type="sphere"><point name="center" x="0.4" y="0" z="0.4"/><float name="radius" value="0.4"/>
                <bsdf type="roughconductor"><float name="alpha" value="0.6"/></bsdf></shape>
            <shape type="sphere"><point name="center" x="-0.5" y="-0.3" z="0.3"/><float name="radius" value="0.3"/>
                <bsdf type="roughplastic"><rgb name="diffuse_reflectance" value="0.2, 0.5, 0.3"/></bsdf></shape>
        </scene>"#
    )
}

#[test]
fn ptracer_agrees_with_the_path_tracer() {
    for camera in ["perspective", "thinlens"] {
        let world = world(&small_scene("box", camera));
        let mut o = RenderOptions::new(ptracer(4, false), 2048);
        o.seed = 11;
        let a = render(&world, &o, &mut |_| true).unwrap().film.pixels();
        let mut o = RenderOptions::new(Method::Path { max_depth: 4, rr_depth: 5, hide_emitters: false }, 256);
        o.seed = 12;
        let b = render(&world, &o, &mut |_| true).unwrap().film.pixels();
        let z: Vec<f64> = a
            .iter()
            .zip(&b)
            .filter(|(p, q)| p.std_error[3] > 0.0 || q.std_error[3] > 0.0)
            .map(|(p, q)| (p.mean[3] - q.mean[3]) / (p.std_error[3].powi(2) + q.std_error[3].powi(2)).sqrt())
            .collect();
        let (mean, var, max) = z_stats(&z);
        eprintln!("{camera}: ptracer vs path: z mean {mean:.3}, variance {var:.3}, max |z| {max:.2} over {} pixels", z.len());
        assert!(z.len() > 500);
        assert!(max < 5.0, "{camera}: max |z| {max}");
        assert!(mean.abs() < 5.0 / (z.len() as f64).sqrt(), "{camera}: mean z {mean}");
        assert!((var - 1.0).abs() < 0.3, "{camera}: z variance {var}");
    }
}

/// z-scores of two renders' pixels (luminance) where either has an error bar.
fn z_of(a: &[super::film::PixelValue], b: &[super::film::PixelValue]) -> Vec<f64> {
    a.iter()
        .zip(b)
        .filter(|(p, q)| p.std_error[3] > 0.0 || q.std_error[3] > 0.0)
        .map(|(p, q)| (p.mean[3] - q.mean[3]) / (p.std_error[3].powi(2) + q.std_error[3].powi(2)).sqrt())
        .collect()
}

#[test]
fn ptracer_agrees_with_the_path_tracer_for_every_emitter() {
    use crate::image::{write_image, Image, WriteOptions};
    let dir = std::env::temp_dir().join(format!("montelux-ptracer-lights-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // a 16 × 8 sky (gradient and a warm patch) and a 4 × 3 slide
    let sky: Vec<f32> = (0..8)
        .flat_map(|y| (0..16).map(move |x| (x, y)))
        .flat_map(|(x, y)| {
            let s = if (9..12).contains(&x) && (2..4).contains(&y) { 6.0 } else { 0.0 };
            [0.3 + 0.1 * y as f32 + s, 0.4 + 0.05 * x as f32 + 0.8 * s, 0.8 - 0.05 * y as f32 + 0.3 * s]
        })
        .collect();
    write_image(&dir.join("sky.pfm"), &Image::rgb(16, 8, sky).unwrap(), &WriteOptions::default()).unwrap();
    let slide: Vec<f32> = (0..3).flat_map(|y| (0..4).flat_map(move |x| [(x + 1) as f32 / 2.0, (y + 1) as f32 / 1.5, ((x + 2 * y) % 3) as f32 + 0.2])).collect();
    write_image(&dir.join("slide.pfm"), &Image::rgb(4, 3, slide).unwrap(), &WriteOptions::default()).unwrap();
    let lights = [
        (
            "spot",
            r#"<emitter type="spot"><transform name="to_world"><lookat origin="0.6, -0.5, 2" target="0, 0.1, 0" up="0, 1, 0"/></transform>
            <rgb name="intensity" value="5, 4, 3"/><float name="cutoff_angle" value="30"/><float name="beam_width" value="20"/></emitter>"#,
            3.0,
        ),
        (
            "directional",
            r#"<emitter type="directional"><vector name="direction" x="0.4" y="0.3" z="-1"/><rgb name="irradiance" value="1.5, 1.2, 1"/></emitter>"#,
            3.0,
        ),
        ("constant", r#"<emitter type="constant"><rgb name="radiance" value="0.6, 0.8, 1"/></emitter>"#, 0.9),
        (
            "envmap",
            r#"<emitter type="envmap"><string name="filename" value="sky.pfm"/><transform name="to_world"><rotate x="1" angle="80"/></transform></emitter>"#,
            0.9,
        ),
        (
            "sunsky",
            r#"<emitter type="sunsky"><vector name="sun_direction" x="0.3" y="0.4" z="0.8"/><float name="sun_aperture" value="4"/>
            <float name="turbidity" value="4"/><float name="sun_scale" value="0.02"/><float name="sky_scale" value="0.1"/></emitter>"#,
            0.9,
        ),
        (
            "projector",
            r#"<emitter type="projector"><texture type="bitmap" name="irradiance"><string name="filename" value="slide.pfm"/><string name="filter_type" value="nearest"/></texture>
            <float name="scale" value="2"/><float name="fov" value="35"/><transform name="to_world"><lookat origin="-0.8, 0.4, 2.2" target="0, 0, 0" up="0, 1, 0"/></transform></emitter>"#,
            3.0,
        ),
    ];
    for (name, emitter, floor) in lights {
        let xml = format!(
            r#"<scene version="3.0.0">{}{emitter}
            <shape type="rectangle"><transform name="to_world"><scale value="{floor}, {floor}, 1"/></transform>
                <bsdf type="diffuse"><rgb name="reflectance" value="0.7, 0.6, 0.5"/></bsdf></shape>
            <shape type="sphere"><point name="center" x="0.4" y="0" z="0.4"/><float name="radius" value="0.4"/>
                <bsdf type="roughconductor"><float name="alpha" value="0.6"/></bsdf></shape>
            <shape type="sphere"><point name="center" x="-0.5" y="-0.3" z="0.3"/><float name="radius" value="0.3"/>
                <bsdf type="roughplastic"><rgb name="diffuse_reflectance" value="0.2, 0.5, 0.3"/></bsdf></shape>
        </scene>"#,
            sensor(24, 24, "box", "perspective")
        );
        let scene = load_string(&xml, &dir, &[]).unwrap_or_else(|e| panic!("{name}: {e}"));
        let world = World::new(&scene).unwrap_or_else(|e| panic!("{name}: {e}"));
        let mut o = RenderOptions::new(ptracer(4, false), 2048);
        o.seed = 21;
        let a = render(&world, &o, &mut |_| true).unwrap_or_else(|e| panic!("{name}: {e}")).film.pixels();
        let mut o = RenderOptions::new(Method::Path { max_depth: 4, rr_depth: 5, hide_emitters: false }, 2048);
        o.seed = 22;
        let b = render(&world, &o, &mut |_| true).unwrap().film.pixels();
        // (the path tracer at 2048 spp too: at 256 its error bars are short where a Dirac
        // light reaches the floor by the metal sphere (floor → BSDF sample → sphere → light),
        // a heavy-tailed estimate; spot at max_depth 3: z variance 1.7 with path at 256 spp,
        // 1.12 at 8192)
        let z = z_of(&a, &b);
        let (mean, var, max) = z_stats(&z);
        eprintln!("{name}: ptracer vs path: z mean {mean:.3}, variance {var:.3}, max |z| {max:.2} over {} pixels", z.len());
        assert!(z.len() > 400, "{name}: only {} pixels lit", z.len());
        assert!(max < 5.0, "{name}: max |z| {max}");
        assert!(mean.abs() < 5.0 / (z.len() as f64).sqrt(), "{name}: mean z {mean}");
        assert!((var - 1.0).abs() < 0.3, "{name}: z variance {var}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn ptracer_is_deterministic_across_threads_and_seeded() {
    let world = world(&small_scene("gaussian", "perspective"));
    let run = |threads: usize, seed: u64| {
        let mut o = RenderOptions::new(ptracer(-1, false), 6);
        (o.threads, o.seed) = (Some(threads), seed);
        let out = render(&world, &o, &mut |_| true).unwrap();
        (out.film.mean_rgb(), out.film.stderr_rgb())
    };
    let one = run(1, 5);
    assert_eq!(one, run(2, 5), "1 and 2 threads");
    assert_ne!(one.0, run(2, 6).0, "another seed");
    // a time-limited render stops after whole passes, with the count it has
    let mut o = RenderOptions::new(ptracer(-1, false), super::UNBOUNDED_SPP);
    o.time_limit = Some(0.3);
    let out = render(&world, &o, &mut |_| true).unwrap();
    assert_eq!(out.stop, super::StopReason::TimeLimit);
    assert!(out.film.samples >= 1 && out.film.counts().iter().all(|&c| c == out.film.samples));
    // cancelled after the first pass
    let mut o = RenderOptions::new(ptracer(-1, false), 1000);
    o.seed = 5;
    let out = render(&world, &o, &mut |_| false).unwrap();
    assert_eq!(out.stop, super::StopReason::Cancelled);
    assert!(out.film.samples < 1000);
}

#[test]
fn ptracer_refuses_what_does_not_apply() {
    let world_of = |xml: &str| world(xml);
    let ok = world_of(&small_scene("gaussian", "perspective"));
    let err = |w: &World, o: RenderOptions| render(w, &o, &mut |_| true).unwrap_err().to_string();
    let mut o = RenderOptions::new(ptracer(-1, false), 4);
    o.target_error = Some(0.1);
    assert!(err(&ok, o).contains("target_error"));
    let mut o = RenderOptions::new(ptracer(-1, false), 4);
    o.reconstruction = super::film::Reconstruction::Sampled;
    assert!(err(&ok, o).contains("sampled"));
    let ortho = world_of(&small_scene("gaussian", "orthographic"));
    assert!(err(&ortho, RenderOptions::new(ptracer(-1, false), 4)).contains("perspective or thinlens"));
    let per = Method::PTracer(PTracer { max_depth: -1, rr_depth: 5, hide_emitters: false, samples_per_pass: Some(3) });
    assert!(err(&ok, RenderOptions::new(per, 4)).contains("samples_per_pass"));
}
