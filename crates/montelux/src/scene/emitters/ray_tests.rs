//! The emitters' ray sampling (`Emission::sample_ray`, for particle tracing) against closed
//! forms, within tolerances from the estimates' own standard errors (fixed seeds):
//!
//! - flux (every emitter, sunsky included): for a square patch P (normal n) the rays' mean of weight · [the ray crosses P from
//!   its front] / |P| estimates the irradiance the light delivers onto P, averaged over P.
//!   The exact value is a midpoint quadrature over P of what each light's `sample` (checked
//!   against Mitsuba in its own file) delivers at a point, E(x) = sample(x).radiance · ⟨n, ωᵢ⟩⁺,
//!   or, for the environments, ∫ L(ω) ⟨n, ω⟩⁺ dω by quadrature over the map (πL for
//!   `constant`); |z| < 5 per channel. Patches sit where the falloff / texture / map
//!   varies, off-centre in the bounding sphere, tilted, so that a wrong density, weight,
//!   orientation or disk placement fails;
//! - pointwise: a sampled ray's weight equals the intensity `sample` reports along it over
//!   the direction density (spot: uniform cone; projector: 1/(A cos³α));
//! - chi-square of the sampled directions against their density where it is not Dirac
//!   (spot: uniform in the cutoff cone, as Mitsuba; constant: uniform marginal and the
//!   cosine about the inward normal; envmap: the importance map, in its own cells;
//!   projector: uniform over the image), Šidák-corrected over the module's tests.

use std::cell::RefCell;
use std::f64::consts::PI;

use glam::{DVec2, DVec3, Vec2, Vec3};

use super::constant::ConstantLight;
use super::directional::DirectionalLight;
use super::envmap::EnvmapLight;
use super::types::{BoundingSphere, Emission, LightContext, RaySample};
use crate::geometry::frame::Frame;
use crate::geometry::{Ray, Transform};
use crate::image::{write_image, Image, WriteOptions};
use crate::mc::chi2::{chi_square, sidak_alpha, test_sphere_sampler, test_sphere_sampler_range};
use crate::mc::rng::Pcg32;
use crate::mc::warp;
use crate::render::World;

/// Chi-square tests in this module (Šidák).
const CHI2_TESTS: usize = 5;

fn alpha() -> f64 {
    sidak_alpha(0.01, CHI2_TESTS)
}

/// A square of side 2h centred at c, its normal frame.n.
struct Patch {
    c: Vec3,
    frame: Frame,
    h: f32,
}

impl Patch {
    fn new(c: Vec3, n: Vec3, h: f32) -> Patch {
        Patch { c, frame: Frame::from_normal(n.normalize()), h }
    }

    fn area(&self) -> f64 {
        4.0 * (self.h as f64).powi(2)
    }

    /// Whether the ray crosses the patch from its front (against the normal).
    fn crossed_by(&self, ray: &Ray) -> bool {
        let n = self.frame.n;
        let denom = ray.d.dot(n);
        if !(denom < 0.0) {
            return false;
        }
        let t = (self.c - ray.o).dot(n) / denom;
        if !(t > 0.0) {
            return false;
        }
        let q = self.frame.to_local(ray.o + ray.d * t - self.c);
        q.x.abs() <= self.h && q.y.abs() <= self.h
    }

    /// The midpoints of a k × k grid over the patch.
    fn points(&self, k: usize) -> impl Iterator<Item = Vec3> + '_ {
        (0..k * k).map(move |i| {
            let (a, b) = ((i % k) as f32 + 0.5, (i / k) as f32 + 0.5);
            let (x, y) = ((2.0 * a / k as f32 - 1.0) * self.h, (2.0 * b / k as f32 - 1.0) * self.h);
            self.c + self.frame.to_world(Vec3::new(x, y, 0.0))
        })
    }
}

/// The mean irradiance on the patch estimated from n rays: (mean, its standard error).
fn flux(patch: &Patch, n: usize, seed: u64, sample: impl Fn(Vec2, f32, Vec2) -> Option<RaySample>) -> (DVec3, DVec3) {
    let mut rng = Pcg32::new(seed, 9);
    let (mut s, mut s2) = (DVec3::ZERO, DVec3::ZERO);
    for _ in 0..n {
        let (u_pos, u_choice, u_dir) = (Vec2::new(rng.next_f32(), rng.next_f32()), rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32()));
        if let Some(r) = sample(u_pos, u_choice, u_dir) {
            assert!((r.ray.d.length() - 1.0).abs() < 1e-5, "direction {} not unit", r.ray.d);
            if patch.crossed_by(&r.ray) {
                let w = r.weight.as_dvec3() / patch.area();
                s += w;
                s2 += w * w;
            }
        }
    }
    let nf = n as f64;
    let mean = s / nf;
    let var = (s2 / nf - mean * mean) * (nf / (nf - 1.0));
    (mean, (var / nf).max(DVec3::ZERO).map(f64::sqrt))
}

/// The mean over the patch of E(x) = sample(x) · ⟨n, ωᵢ⟩⁺ (k × k midpoints).
fn delivered(patch: &Patch, k: usize, light: &dyn Fn(Vec3) -> Option<(Vec3, Vec3)>) -> DVec3 {
    let mut e = DVec3::ZERO;
    for x in patch.points(k) {
        if let Some((wi, radiance)) = light(x) {
            e += radiance.as_dvec3() * (patch.frame.n.dot(wi).max(0.0) as f64);
        }
    }
    e / (k * k) as f64
}

fn assert_agrees(what: &str, (mean, se): (DVec3, DVec3), exact: DVec3) {
    for c in 0..3 {
        let z = (mean[c] - exact[c]) / se[c];
        eprintln!("{what}, channel {c}: estimate {:.5} ± {:.5}, exact {:.5} (z {z:.2})", mean[c], se[c], exact[c]);
        assert!(exact[c] > 0.0 && se[c] > 0.0, "{what}: nothing to compare");
        assert!(z.abs() < 5.0, "{what}, channel {c}: {} ± {} vs exact {} (z {z})", mean[c], se[c], exact[c]);
    }
}

fn load(xml: &str, dir: &std::path::Path) -> World {
    let scene = crate::scene::load_string(&format!(r#"<scene version="3.0.0">{xml}</scene>"#), dir, &[]).unwrap_or_else(|e| panic!("{e}"));
    World::new(&scene).unwrap_or_else(|e| panic!("{e}"))
}

const SPHERE: BoundingSphere = BoundingSphere { center: Vec3::new(0.3, -0.2, 0.5), radius: 2.5 };

// ---- spot ------------------------------------------------------------------------------

fn spot_world() -> World {
    load(
        r#"<emitter type="spot"><rgb name="intensity" value="3, 2, 1"/><float name="cutoff_angle" value="35"/><float name="beam_width" value="15"/>
            <texture type="checkerboard" name="texture"><rgb name="color0" value="0.2, 0.4, 0.9"/><rgb name="color1" value="1, 0.7, 0.3"/></texture>
            <transform name="to_world"><lookat origin="0.2, 0.1, -0.3" target="0.5, 0.4, 2" up="0, 1, 0"/></transform></emitter>"#,
        std::path::Path::new("."),
    )
}

#[test]
fn spot_rays_deliver_its_irradiance() {
    let w = spot_world();
    let ctx = w.light_context();
    let l = &w.lights[0];
    assert!(l.samples_rays());
    let light = |x: Vec3| l.sample(&ctx, x, Vec2::ZERO, 0.0).map(|s| (s.wi, s.radiance));
    let axis_point = Vec3::new(0.2, 0.1, -0.3) + (Vec3::new(0.3, 0.3, 2.3)).normalize() * 2.0;
    // across the axis, and a tilted patch over the falloff ramp and the cone's edge
    for (c, n, h) in [(axis_point, Vec3::new(-0.1, -0.2, -1.0), 0.3), (axis_point + Vec3::new(0.9, 0.0, 0.0), Vec3::new(-0.5, 0.1, -1.0), 0.35)] {
        let patch = Patch::new(c, n, h);
        let est = flux(&patch, 400_000, 1, |_, uc, ud| l.sample_ray(&ctx, &SPHERE, Vec2::ZERO, uc, ud));
        assert_agrees(&format!("spot patch at {c}"), est, delivered(&patch, 300, &light));
    }
}

#[test]
fn spot_ray_weights_and_directions_follow_the_cone() {
    let w = spot_world();
    let ctx = w.light_context();
    let crate::scene::registry::Emitter::Spot(spot) = &w.lights[0] else { panic!() };
    let cos_c = spot.cos_cutoff() as f64;
    let cone = 2.0 * PI * (1.0 - cos_c);
    // pointwise: weight = I(ω) · 2π(1 − cos θ_c), I(ω) = sample's irradiance × dist²
    let mut rng = Pcg32::new(3, 1);
    for _ in 0..2000 {
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        let Some(r) = spot.sample_ray(&ctx, u) else { continue };
        assert_eq!(r.ray.o, spot.position);
        let x = r.ray.o + r.ray.d * 1.7;
        let s = spot.sample(&ctx, x).expect("lit along its own ray");
        let want = s.radiance * (1.7f32 * 1.7) * cone as f32;
        // (relative to the peak: the ramp's (θ_c − θ) loses digits near the edge in f32)
        let peak = spot.intensity.max_element() * cone as f32;
        assert!((r.weight - want).abs().max_element() <= 1e-4 * peak, "{}: {} vs {want}", r.ray.d, r.weight);
    }
    // the directions, in the light's frame: uniform in the cone (chart: the cone's cos range)
    let res = test_sphere_sampler_range(
        |u| match spot.sample_ray(&ctx, u.as_vec2()) {
            Some(r) => spot.local(r.ray.d).normalize().as_dvec3(),
            None => DVec3::ZERO,
        },
        |v| warp::uniform_cone_pdf(v, cos_c),
        (cos_c, 1.0),
        (20, 40),
        300_000,
        17,
    );
    eprintln!("spot directions: {res}");
    assert!(res.passes(alpha()), "{res}");
}

// ---- directional -----------------------------------------------------------------------

#[test]
fn directional_rays_deliver_its_irradiance_inside_the_sphere() {
    let d = Vec3::new(0.3, -0.8, 0.5).normalize();
    let light = DirectionalLight { direction: d, irradiance: Vec3::new(2.0, 1.0, 0.5) };
    let ctx = LightContext { shapes: &[], textures: &[] };
    assert!(light.samples_rays());
    // the origins lie outside the sphere, the rays cross its disk uniformly
    let mut rng = Pcg32::new(5, 5);
    for _ in 0..1000 {
        let r = light.sample_ray(&ctx, &SPHERE, Vec2::new(rng.next_f32(), rng.next_f32()), 0.0, Vec2::ZERO).unwrap();
        assert!((r.ray.d - d).length() < 1e-6);
        let off = r.ray.o - SPHERE.center;
        assert!((off.dot(d) + SPHERE.radius).abs() < 1e-4 && (off - d * off.dot(d)).length() <= SPHERE.radius * (1.0 + 1e-5), "{}", r.ray.o);
    }
    let exact = |x: Vec3| light.sample(&ctx, x, Vec2::ZERO, 0.0).map(|s| (s.wi, s.radiance));
    // facing the light at the centre, and tilted near the sphere's rim
    for (c, n, h) in [(SPHERE.center, -d, 0.4), (SPHERE.center + Vec3::new(1.6, 0.6, -0.9), Vec3::new(0.2, 1.0, 0.4), 0.3)] {
        assert!((c - SPHERE.center).length() + 1.5 * h < SPHERE.radius);
        let patch = Patch::new(c, n, h);
        let est = flux(&patch, 300_000, 2, |up, _, _| light.sample_ray(&ctx, &SPHERE, up, 0.0, Vec2::ZERO));
        assert_agrees(&format!("directional patch at {c}"), est, delivered(&patch, 4, &exact));
    }
}

// ---- constant --------------------------------------------------------------------------

#[test]
fn constant_rays_deliver_pi_l_inside_the_sphere() {
    let light = ConstantLight { radiance: Vec3::new(0.5, 1.0, 2.0) };
    let ctx = LightContext { shapes: &[], textures: &[] };
    assert!(light.samples_rays());
    for (c, n) in [(SPHERE.center, Vec3::new(0.0, 0.0, 1.0)), (SPHERE.center + Vec3::new(-1.2, 0.9, 0.8), Vec3::new(1.0, -0.3, 0.6))] {
        let patch = Patch::new(c, n, 0.3);
        let est = flux(&patch, 1_000_000, 3, |up, _, ud| light.sample_ray(&ctx, &SPHERE, up, 0.0, ud));
        assert_agrees(&format!("constant patch at {c}"), est, light.radiance.as_dvec3() * PI);
    }
}

#[test]
fn constant_ray_directions_are_cosine_inwards_and_uniform_overall() {
    let light = ConstantLight { radiance: Vec3::ONE };
    let ctx = LightContext { shapes: &[], textures: &[] };
    // the other two numbers of each ray from a second stream
    let rng = RefCell::new(Pcg32::new(7, 2));
    let next = || {
        let mut r = rng.borrow_mut();
        Vec2::new(r.next_f32(), r.next_f32())
    };
    // conditional: cosine about the inward normal at the origin (which is on the sphere)
    let res = test_sphere_sampler(
        |u| {
            let r = light.sample_ray(&ctx, &SPHERE, next(), 0.0, u.as_vec2()).unwrap();
            let v0 = (r.ray.o - SPHERE.center) / SPHERE.radius;
            assert!((v0.length() - 1.0).abs() < 1e-4);
            Frame::from_normal(-v0.normalize()).to_local(r.ray.d).as_dvec3().normalize()
        },
        warp::cosine_hemisphere_pdf,
        (20, 40),
        300_000,
        23,
    );
    eprintln!("constant: local directions {res}");
    assert!(res.passes(alpha()), "{res}");
    // marginal over the sphere's points: uniform
    let res = test_sphere_sampler(
        |u| light.sample_ray(&ctx, &SPHERE, u.as_vec2(), 0.0, next()).unwrap().ray.d.as_dvec3().normalize(),
        |_| 0.25 / PI,
        (20, 40),
        300_000,
        29,
    );
    eprintln!("constant: marginal directions {res}");
    assert!(res.passes(alpha()), "{res}");
}

// ---- sunsky ----------------------------------------------------------------------------

/// The sky alone (sun_scale 0) against a quadrature of its eval over the sphere
/// (z = cos θ, φ: dω = dz dφ); the sun alone (sky_scale 0, a plain sun of 4°, uniform
/// radiance L in its cone of half-angle α): E = L π sin²α cos β, β = ∠(n, sun), for a cone
/// wholly in front of the patch. A rotated frame, the sun placed by date and place.
#[test]
fn sunsky_rays_deliver_its_irradiance_inside_the_sphere() {
    use super::sunsky::{SunskyLight, SunskyParams};
    let tw = Transform::rotate(Vec3::new(1.0, 0.2, 0.0), -80.0).unwrap();
    let ctx = LightContext { shapes: &[], textures: &[] };
    let sky = SunskyLight::new(&SunskyParams { sun_scale: 0.0, turbidity: 4.5, ..Default::default() }, &tw).unwrap();
    let sun = SunskyLight::new(&SunskyParams { sky_scale: 0.0, sun_aperture: 4.0, ..Default::default() }, &tw).unwrap();
    assert!(sky.samples_rays() && sun.samples_rays());
    let s = sun.sun_world_direction();
    let exact_sky = |n: Vec3| {
        let (kz, kp) = (1024usize, 2048usize);
        let mut e = DVec3::ZERO;
        for j in 0..kz {
            for i in 0..kp {
                let z = -1.0 + 2.0 * (j as f64 + 0.5) / kz as f64;
                let phi = 2.0 * PI * (i as f64 + 0.5) / kp as f64;
                let r = (1.0 - z * z).sqrt();
                let d = DVec3::new(r * phi.cos(), r * phi.sin(), z).as_vec3();
                let cos = n.dot(d).max(0.0) as f64;
                if cos > 0.0 {
                    e += sky.eval(d).as_dvec3() * cos;
                }
            }
        }
        e * (4.0 * PI / (kz * kp) as f64)
    };
    for (c, n) in [(SPHERE.center, tw.vector(Vec3::Z)), (SPHERE.center + Vec3::new(1.0, -0.8, 0.9), Vec3::new(-0.7, 0.6, -0.2))] {
        let patch = Patch::new(c, n, 0.3);
        let est = flux(&patch, 1_000_000, 6, |up, _, ud| sky.sample_ray(&ctx, &SPHERE, up, 0.0, ud));
        assert_agrees(&format!("sunsky's sky, patch at {c}, normal {n}"), est, exact_sky(patch.frame.n));
    }
    let l_sun = sun.eval(s).as_dvec3();
    let alpha = (2.0f64).to_radians();
    for (c, n) in [(SPHERE.center, s), (SPHERE.center + Vec3::new(-0.9, 0.7, 0.6), (s + 0.8 * s.any_orthonormal_vector()).normalize())] {
        let patch = Patch::new(c, n, 0.3);
        let cos_beta = patch.frame.n.dot(s) as f64;
        let est = flux(&patch, 300_000, 7, |up, _, ud| sun.sample_ray(&ctx, &SPHERE, up, 0.0, ud));
        assert_agrees(&format!("sunsky's sun, patch at {c}, normal {n}"), est, l_sun * (PI * alpha.sin().powi(2) * cos_beta));
    }
}

// ---- envmap ----------------------------------------------------------------------------

/// A 32 × 16 sky: a gradient and a broad bright spot.
fn sky() -> Image {
    let (w, h) = (32usize, 16usize);
    let data = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .flat_map(|(x, y)| {
            let (u, v) = ((x as f64 + 0.5) / w as f64, (y as f64 + 0.5) / h as f64);
            let s = 6.0 * (-((x as f64 - 20.3).powi(2) + (y as f64 - 5.6).powi(2)) / (2.0 * 2.0 * 2.0)).exp();
            [0.2 + 0.8 * v + s, 0.3 + 0.5 * u + 0.9 * s, 0.5 + 0.25 * (2.0 * PI * u).sin() + 0.7 * s].map(|c| c as f32)
        })
        .collect();
    Image::rgb(w, h, data).unwrap()
}

fn sky_to_world() -> Transform {
    Transform::rotate(Vec3::Z, 30.0).unwrap().compose(&Transform::rotate(Vec3::X, 70.0).unwrap())
}

#[test]
fn envmap_rays_deliver_its_irradiance_inside_the_sphere() {
    let tw = sky_to_world();
    let env = EnvmapLight::new(&sky(), 1.5, &tw).unwrap();
    assert!(Emission::samples_rays(&env));
    // ∫ L(ω) ⟨n, ω⟩⁺ dω by a midpoint quadrature over the map's (u, v), dω = 2π² sin θ du dv
    let exact = |n: Vec3| {
        let (ku, kv) = (1024usize, 512usize);
        let mut e = DVec3::ZERO;
        for j in 0..kv {
            for i in 0..ku {
                let uv = DVec2::new((i as f64 + 0.5) / ku as f64, (j as f64 + 0.5) / kv as f64);
                let d = tw.vector(EnvmapLight::uv_to_direction(uv).as_vec3()).normalize();
                let cos = n.dot(d).max(0.0) as f64;
                if cos > 0.0 {
                    e += env.eval_uv(uv.as_vec2()).as_dvec3() * (cos * 2.0 * PI * PI * (uv.y * PI).sin() / (ku * kv) as f64);
                }
            }
        }
        e
    };
    for (c, n) in [
        (SPHERE.center, Vec3::new(0.2, 0.3, 1.0)),
        (SPHERE.center + Vec3::new(1.1, -1.0, 0.9), Vec3::new(-0.7, 0.6, -0.2)),
        (SPHERE.center, Vec3::new(0.0, -1.0, 0.1)),
    ] {
        let patch = Patch::new(c, n, 0.3);
        let est = flux(&patch, 1_000_000, 4, |up, _, ud| env.sample_ray(&SPHERE, up, ud));
        assert_agrees(&format!("envmap patch at {c}, normal {n}"), est, exact(patch.frame.n));
    }
}

#[test]
fn envmap_ray_directions_follow_its_importance_map() {
    let tw = sky_to_world();
    let env = EnvmapLight::new(&sky(), 1.0, &tw).unwrap();
    let (w, h) = env.size();
    // the cells of the map (W × (H − 1) in (u′, v)); a cell's mass is its (constant) density
    // in (u′, v), pdf_direction · 2π² sin θ at its centre, times its area
    let cells = w * (h - 1);
    let mut expected = vec![0.0; cells];
    let n = 400_000;
    for j in 0..h - 1 {
        for i in 0..w {
            let uv = DVec2::new((i as f64 + 0.5) / w as f64 + 0.5 / w as f64, (j as f64 + 0.5) / (h - 1) as f64);
            let d = tw.vector(EnvmapLight::uv_to_direction(uv).as_vec3()).normalize();
            expected[j * w + i] = env.pdf_direction(d) as f64 * 2.0 * PI * PI * (uv.y * PI).sin() / cells as f64 * n as f64;
        }
    }
    let total: f64 = expected.iter().sum::<f64>() / n as f64;
    assert!((total - 1.0).abs() < 1e-3, "masses sum to {total}");
    let mut counts = vec![0.0; cells];
    let mut rng = Pcg32::new(11, 4);
    for _ in 0..n {
        let (up, ud) = (Vec2::new(rng.next_f32(), rng.next_f32()), Vec2::new(rng.next_f32(), rng.next_f32()));
        let r = env.sample_ray(&SPHERE, up, ud).unwrap();
        // the sky direction is −d
        let (q, _) = env.sampling_coordinates(-r.ray.d).unwrap();
        let (i, j) = (((q.x * w as f64) as usize).min(w - 1), ((q.y * (h - 1) as f64) as usize).min(h - 2));
        counts[j * w + i] += 1.0;
        // pointwise: weight = L(ω) π r² / p(ω)
        let want = env.eval(-r.ray.d) * (std::f32::consts::PI * SPHERE.radius * SPHERE.radius / env.pdf_direction(-r.ray.d));
        assert!((r.weight - want).abs().max_element() <= 2e-3 * want.max_element(), "{}: {} vs {want}", r.ray.d, r.weight);
    }
    let res = chi_square(&counts, &expected, 5.0);
    eprintln!("envmap ray directions: {res}");
    assert!(res.passes(alpha()), "{res}");
}

// ---- projector -------------------------------------------------------------------------

fn projector_world() -> (World, std::path::PathBuf) {
    let d = std::env::temp_dir().join(format!("montelux-ray-tests-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    // 6 × 4 texels, distinct in x and y (a flipped axis would move the flux)
    let data = (0..4).flat_map(|y| (0..6).flat_map(move |x| [(x + 1) as f32 / 3.0, (y + 1) as f32 / 2.0, ((2 * x + 3 * y) % 5) as f32 / 2.5 + 0.1])).collect();
    write_image(&d.join("proj.pfm"), &Image::rgb(6, 4, data).unwrap(), &WriteOptions::default()).unwrap();
    let w = load(
        r#"<emitter type="projector"><texture type="bitmap" name="irradiance"><string name="filename" value="proj.pfm"/><string name="filter_type" value="nearest"/></texture>
            <float name="scale" value="2"/><float name="fov" value="50"/>
            <transform name="to_world"><lookat origin="0.5, 1, -0.2" target="0.7, 0, 1.8" up="0, 1, 0"/></transform></emitter>"#,
        &d,
    );
    (w, d)
}

#[test]
fn projector_rays_deliver_its_irradiance() {
    let (w, dir) = projector_world();
    let ctx = w.light_context();
    let l = &w.lights[0];
    assert!(l.samples_rays());
    let light = |x: Vec3| l.sample(&ctx, x, Vec2::ZERO, 0.0).map(|s| (s.wi, s.radiance));
    let (o, t) = (Vec3::new(0.5, 1.0, -0.2), Vec3::new(0.7, 0.0, 1.8));
    let axis = (t - o).normalize();
    let right = axis.cross(Vec3::Y).normalize();
    // patches over texel edges on the left, the right and near the top of the image
    for (c, n, h) in [(o + axis * 2.0 + right * 0.45, -axis, 0.25), (o + axis * 1.5 - right * 0.3 + Vec3::Y * 0.25, Vec3::new(0.3, 0.4, -1.0), 0.2)] {
        let patch = Patch::new(c, n, h);
        let est = flux(&patch, 400_000, 6, |_, uc, ud| l.sample_ray(&ctx, &SPHERE, Vec2::ZERO, uc, ud));
        assert_agrees(&format!("projector patch at {c}"), est, delivered(&patch, 400, &light));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn projector_ray_weights_and_image_positions() {
    let (w, dir) = projector_world();
    let _ = std::fs::remove_dir_all(&dir);
    let ctx = w.light_context();
    let crate::scene::registry::Emitter::Projector(p) = &w.lights[0] else { panic!() };
    let area = p.image_area();
    let mut rng = Pcg32::new(13, 3);
    // pointwise: weight = I(ω) · A cos³α, I(ω) = sample's irradiance × dist²
    for _ in 0..2000 {
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        let Some(r) = p.sample_ray(&ctx, u) else { panic!("{u}: no ray") };
        let x = r.ray.o + r.ray.d * 2.3;
        let s = p.sample(&ctx, x).expect("lit along its own ray");
        let cos = -(s.wi.dot(Vec3::new(0.2, -1.0, 2.0).normalize()));
        let want = s.radiance * (2.3f32 * 2.3) * area * cos * cos * cos;
        assert!((r.weight - want).abs().max_element() <= 1e-3 * want.max_element(), "{u}: {} vs {want}", r.weight);
    }
    // the image positions the rays pass through: uniform over [0, 1]² (so the directions
    // have density 1/(A cos³α))
    let (bx, by) = (12usize, 8usize);
    let n = 200_000;
    let mut counts = vec![0.0; bx * by];
    for _ in 0..n {
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        let r = p.sample_ray(&ctx, u).unwrap();
        let q = p.to_local_point(r.ray.o + r.ray.d);
        let uv = p.uv(q).expect("inside the frustum");
        assert!((uv - u).abs().max_element() < 1e-4, "{u} → {uv}");
        counts[((uv.y * by as f32) as usize).min(by - 1) * bx + ((uv.x * bx as f32) as usize).min(bx - 1)] += 1.0;
    }
    let expected = vec![n as f64 / (bx * by) as f64; bx * by];
    let res = chi_square(&counts, &expected, 5.0);
    eprintln!("projector image positions: {res}");
    assert!(res.passes(alpha()), "{res}");
}
