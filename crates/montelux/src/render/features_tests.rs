//! The feature films (features.rs) against what they must equal: a diffuse surface's albedo
//! is its reflectance in every sample, a glossy one's the integral ∫ f cos dωo computed by
//! other directions (within their standard errors); the normal of a plane facing the camera is its normal;
//! the emission film of a path tracer that sees emitters only (max_depth 1) is that image,
//! sample for sample; the fine emission film agrees with the emission film within their
//! errors and is exact off the emitters' edges; and feature films rendered in bands on other
//! "processes" and after a resume are those of one process, to the bit.

use std::path::Path;

use super::bands::{render_band, BandRunner};
use super::features::Feature;
use super::film::{Film, Reconstruction};
use super::method::Method;
use super::options::RenderOptions;
use super::render_loop::{render, render_with, RenderOutput};
use super::request::RenderRequest;
use super::world::World;
use crate::scene::load_string;

fn world(xml: &str) -> World {
    let scene = load_string(xml, Path::new("."), &[]).unwrap_or_else(|e| panic!("{e}"));
    World::new(&scene).unwrap_or_else(|e| panic!("{e}"))
}

fn cornell(res: u32) -> World {
    World::new(&crate::scene::Scene::cornell_box_with(&[("res".into(), res.to_string())]).unwrap()).unwrap()
}

/// A render of `world` with the feature films, as `RenderRequest { features: true }` asks.
fn with_features(world: &World, spp: u32, reconstruction: Reconstruction, max_depth: Option<i32>) -> (RenderOptions, RenderOutput) {
    let request = RenderRequest {
        spp: Some(spp),
        seed: Some(3),
        reconstruction: Some(reconstruction),
        features: true,
        method: super::request::MethodChoice { max_depth, ..Default::default() },
        threads: Some(2),
        ..Default::default()
    };
    let options = request.resolve(world).unwrap();
    let out = render(world, &options, &mut |_| true).unwrap();
    (options, out)
}

fn film<'a>(out: &'a RenderOutput, layer: &str) -> &'a Film {
    let k = out.channels.passes.iter().position(|p| matches!(&p.method, Method::Feature(f) if f.layer() == layer)).unwrap_or_else(|| panic!("no {layer} film"));
    &out.films[k]
}

const PLANE: &str = r#"<scene version="3.0.0">
    <sensor type="perspective"><float name="fov" value="30"/>
        <transform name="to_world"><lookat origin="0, 0, 3" target="0, 0, 0" up="0, 1, 0"/></transform>
        <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>
    <shape type="rectangle"><transform name="to_world"><scale value="10"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.2, 0.4, 0.6"/></bsdf></shape>
    <emitter type="constant"><rgb name="radiance" value="1"/></emitter>
</scene>"#;

#[test]
fn a_diffuse_plane_has_its_reflectance_and_normal_in_every_sample() {
    let w = world(PLANE);
    // the splatting film: every sample's weight 1 (filter importance sampling's are only near 1)
    let (_, out) = with_features(&w, 4, Reconstruction::Splat, None);
    let albedo = film(&out, "albedo").mean_rgb();
    let normal = film(&out, "normal").mean_rgb();
    for p in 0..64 {
        for (c, want) in [0.2f32, 0.4, 0.6].into_iter().enumerate() {
            assert!((albedo[3 * p + c] - want).abs() < 1e-5, "pixel {p} albedo {c}: {}", albedo[3 * p + c]);
        }
        // the rectangle's normal is +z, towards the camera at z = 3
        for (c, want) in [0.0f32, 0.0, 1.0].into_iter().enumerate() {
            assert!((normal[3 * p + c] - want).abs() < 1e-5, "pixel {p} normal {c}: {}", normal[3 * p + c]);
        }
    }
    // the sky is not seen, so no emission; the feature films' own error is 0
    assert!(film(&out, "emission").mean_rgb().iter().all(|&v| v == 0.0));
    assert!(film(&out, "albedo").stderr_rgb().iter().all(|&v| v.abs() < 1e-6));
}

#[test]
fn the_emission_film_is_the_image_of_a_path_that_sees_emitters_only() {
    // max_depth 1: the image is the emission seen directly, so the emission film, drawn from
    // the same numbers, is the same film to the bit
    let w = cornell(24);
    for reconstruction in [Reconstruction::Splat, Reconstruction::Sampled] {
        let (_, out) = with_features(&w, 6, reconstruction, Some(1));
        let e = film(&out, "emission");
        assert_eq!(e.mean_rgb(), out.film.mean_rgb(), "{reconstruction:?}");
        assert_eq!(e.stderr_rgb(), out.film.stderr_rgb(), "{reconstruction:?}");
    }
    // max_depth 8: the image holds more, never less, in every pixel
    let (_, out) = with_features(&w, 6, Reconstruction::Sampled, None);
    let (e, x) = (film(&out, "emission").mean_rgb(), out.film.mean_rgb());
    assert!(e.iter().zip(&x).all(|(e, x)| *e <= *x * (1.0 + 1e-5) + 1e-6));
}

#[test]
fn the_fine_emission_is_the_emission_converged_at_edges_and_exact_off_them() {
    let w = cornell(96);
    let (options, out) = with_features(&w, 16, Reconstruction::Sampled, None);
    let (e, fine) = (film(&out, "emission"), film(&out, "emission_fine"));
    // the emission converged: 2048 spp of it alone
    let mut o = options.clone();
    o.method = Method::Feature(Feature::Emission { vertices: 9, hide_first: false, fine: false });
    (o.channels, o.spp, o.seed) = (Default::default(), 2048, 99);
    let truth = render(&w, &o, &mut |_| true).unwrap().film;
    let (em, es, fm, fs, tm, ts) = (e.pixels(), e.stderr_rgb(), fine.pixels(), fine.stderr_rgb(), truth.pixels(), truth.stderr_rgb());
    let (counts, fine_counts) = (e.counts(), fine.counts());
    let mut edges = 0;
    for p in 0..em.len() {
        let sampled = fine_counts[p] > counts[p];
        edges += usize::from(sampled);
        for c in 0..3 {
            let (a, b, t) = (em[p].mean[c], fm[p].mean[c], tm[p].mean[c]);
            if !sampled {
                assert_eq!(a, b, "pixel {p}: a pixel the fine film left takes the emission film's value");
                assert!(es[3 * p + c] == 0.0 || es[3 * p + c].is_nan(), "pixel {p}: its emission varied, yet it was left");
            } else {
                let s = ((fs[3 * p + c] as f64).powi(2) + (ts[3 * p + c] as f64).powi(2)).sqrt();
                assert!((b - t).abs() <= 5.0 * s + 1e-6, "pixel {p} channel {c}: fine {b} vs converged {t} (±{s})");
                assert_eq!(fine_counts[p], 16 * super::feature_films::FINE_EMISSION_SPP_FACTOR, "pixel {p}");
            }
        }
    }
    assert!(edges > 0 && edges <= em.len() / super::feature_films::FINE_EMISSION_MAX_SHARE, "{edges} edge pixels of {}", em.len());
    // a small image, whose edges are more than that share of its pixels: the fine film is the
    // emission film
    let (_, out) = with_features(&cornell(16), 4, Reconstruction::Sampled, None);
    assert_eq!(film(&out, "emission").mean_rgb(), film(&out, "emission_fine").mean_rgb());
    // a splatting film has no fine emission film
    let (_, out) = with_features(&w, 4, Reconstruction::Splat, None);
    assert!(!out.channels.passes.iter().any(|p| matches!(p.method, Method::Feature(Feature::Emission { fine: true, .. }))));
}

#[test]
fn feature_films_in_bands_and_after_a_resume_are_those_of_one_process() {
    let w = cornell(24);
    let bits = |out: &RenderOutput| -> Vec<Vec<u32>> {
        std::iter::once(&out.film).chain(&out.films).map(|f| f.mean_rgb().into_iter().chain(f.stderr_rgb()).map(f32::to_bits).collect()).collect()
    };
    let (options, one) = with_features(&w, 8, Reconstruction::Sampled, None);
    let mut runner = BandRunner {
        bands: 3,
        pass_seconds: 0.01,
        execute: |tasks: Vec<Vec<u8>>| Some(tasks.iter().map(|t| render_band(&w, &options, t, Some(1)).unwrap()).collect()),
    };
    let banded = render_with(&w, &options, Some(&mut runner), None, &mut |_| true).unwrap();
    same_films(&bits(&banded), &bits(&one), "in bands");
    // a render of 4 spp resumed to 8: the image is the same; the feature films are made anew
    // at the final count, the same as one process makes them
    let mut half = options.clone();
    half.spp = 4;
    let first = render(&w, &half, &mut |_| true).unwrap();
    let resumed = render_with(&w, &options, None, Some(first.film), &mut |_| true).unwrap();
    // (the image to rounding: 4 spp is not one of its fold points, render_loop.rs)
    let (a, b) = (resumed.film.mean_rgb(), one.film.mean_rgb());
    assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() <= 1e-5 * y.abs().max(1e-3)), "resumed image");
    same_films(&bits(&resumed)[1..], &bits(&one)[1..], "resumed");
}

/// The films' bits equal, or the first film and value that differ.
fn same_films(a: &[Vec<u32>], b: &[Vec<u32>], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: films");
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        if let Some(i) = x.iter().zip(y).position(|(p, q)| p != q) {
            panic!("{what}: film {k} value {i} of {}: {} vs {}", x.len(), f32::from_bits(x[i]), f32::from_bits(y[i]));
        }
    }
}

#[test]
fn features_take_the_stop_rules_of_any_render() {
    // adaptive target-error renders keep their features (the guides follow the image's count)
    let w = cornell(16);
    let request = RenderRequest { target_error: Some(0.5), adaptive: true, max_spp: Some(32), features: true, seed: Some(1), ..Default::default() };
    let options = request.resolve(&w).unwrap();
    let out = render(&w, &options, &mut |_| true).unwrap();
    assert_eq!(out.films.len(), out.channels.passes.len());
    assert!(out.channels.has_features() && out.channels.is_radiance_only());
    // an aov integrator is still refused adaptive sampling
    let aov = world(&PLANE.replace("<emitter", r#"<integrator type="aov"><string name="aovs" value="nn:sh_normal"/></integrator><emitter"#));
    let request = RenderRequest { target_error: Some(0.5), adaptive: true, features: true, ..Default::default() };
    assert!(request.resolve(&aov).is_err());
}

#[test]
fn the_albedo_of_a_glossy_surface_is_its_directional_albedo() {
    // one BSDF sample's weight is an unbiased estimate of ρ(ωi) = ∫ f cos dωo for any
    // material: the albedo film's mean against the same integral by uniform directions
    // (another estimator of it), within 4 of their joint standard errors
    use crate::mc::estimate::EstimateN;
    use crate::mc::warp::uniform_hemisphere;
    use crate::scene::Bsdf;
    let scene = PLANE.replace(
        r#"<bsdf type="diffuse"><rgb name="reflectance" value="0.2, 0.4, 0.6"/></bsdf>"#,
        r#"<bsdf type="roughplastic"><float name="alpha" value="0.3"/><rgb name="diffuse_reflectance" value="0.5, 0.3, 0.1"/></bsdf>"#,
    );
    let scene = scene.replace(r#"<float name="fov" value="30"/>"#, r#"<float name="fov" value="0.5"/>"#);
    let w = world(&scene.replace(r#"value="8""#, r#"value="1""#));
    let (_, out) = with_features(&w, 8, Reconstruction::Splat, None);
    // the albedo film takes at most FEATURE_SPP samples: estimate the albedo at many more
    let mut o = RenderOptions::new(Method::Feature(Feature::Albedo), 200_000);
    o.seed = 5;
    let albedo = render(&w, &o, &mut |_| true).unwrap().film.pixels()[0];
    assert!(out.channels.has_features());
    // the surface point the camera sees, and ∫ f cos dωo there by uniform directions
    let ray = w.camera.ray(0.5, 0.5);
    let it = w.intersect(&ray).unwrap();
    let sp = super::direct::ShadingPoint::of(&w, &it);
    let mut rng = crate::mc::rng::Pcg32::new(7, 0);
    let mut e = EstimateN::<3>::new();
    for _ in 0..400_000 {
        let wo = uniform_hemisphere(glam::DVec2::new(rng.next_f64(), rng.next_f64())).as_vec3();
        let f = sp.material.eval(&sp.ctx, sp.wi, wo) * (2.0 * std::f32::consts::PI);
        e.add([f.x as f64, f.y as f64, f.z as f64]);
    }
    let (m, s) = (e.mean(), e.std_error());
    for c in 0..3 {
        let z = (albedo.mean[c] - m[c]) / (albedo.std_error[c].powi(2) + s[c].powi(2)).sqrt();
        assert!(z.abs() < 4.0, "channel {c}: albedo film {} ± {} vs ∫ f cos {} ± {} (z = {z:.2})", albedo.mean[c], albedo.std_error[c], m[c], s[c]);
    }
}
