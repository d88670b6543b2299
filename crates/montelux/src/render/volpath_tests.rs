//! The volumetric path tracers (volpath.rs, free_flight.rs) against closed forms, each
//! within a tolerance from the estimate's own standard error (fixed seeds):
//!
//! - transmittance through a slab: a pure absorber in front of a uniform sky lets e^{−σ_t d}
//!   through, per colour channel (chromatic σ_t, both integrators);
//! - a white furnace: a sphere of albedo-1 medium behind an index-matched (null) boundary in
//!   a uniform sky L is invisible: radiance L from outside and from inside, for any σ_t;
//! - single scattering in unbounded fog around a point light against its 1D integral
//!   L = ∫ e^{−σ_t t} σ_s p I e^{−σ_t r(t)} / r(t)² dt (max_depth 2);
//! - irradiance from a point light through an absorbing medium, I e^{−σ_t r} cos θ / r²;
//! - max_depth 1 sees emitters only, attenuated: Le e^{−σ_t d};
//! - a heterogeneous slab (a graded gridvolume) lets e^{−τ} through, τ its optical depth by
//!   Simpson on the lookups, by delta tracking and by ratio tracking; a heterogeneous white
//!   furnace (Henyey–Greenstein) is invisible;
//! - hidden emitters are seen through; a mask's null lobe is no bounce and passes 1 − opacity
//!   of a shadow ray;
//! - the same seed gives the same image on 1 and 2 threads.

use std::path::Path;

use glam::Vec3;

use super::method::Method;
use super::options::RenderOptions;
use super::probe;
use super::render_loop::render;
use super::strategy::Strategy;
use super::volpath::VolPath;
use super::world::World;
use crate::scene::load_string;

fn world(xml: &str) -> World {
    let scene = load_string(xml, Path::new("."), &[]).unwrap_or_else(|e| panic!("{e}"));
    World::new(&scene).unwrap_or_else(|e| panic!("{e}"))
}

fn volpath(max_depth: i32, spectral_mis: bool) -> Method {
    Method::VolPath(VolPath { max_depth, rr_depth: 5, hide_emitters: false, spectral_mis })
}

/// The probe's RGB mean and standard error.
fn probe_radiance(world: &World, x: Vec3, d: Vec3, n: u64, method: &Method, seed: u64) -> ([f64; 3], [f64; 3]) {
    let e = probe::radiance(world, x, d, n, method, seed).unwrap();
    (e.mean(), e.std_error())
}

/// Every channel of `got` within `k` standard errors (plus a float margin) of `want`.
fn assert_close(what: &str, (mean, se): ([f64; 3], [f64; 3]), want: [f64; 3], k: f64) {
    for c in 0..3 {
        let tol = k * se[c] + 1e-5 * want[c].abs().max(1e-3);
        assert!((mean[c] - want[c]).abs() <= tol, "{what}: channel {c}: {} vs {} (tolerance {tol}, se {})", mean[c], want[c], se[c]);
    }
}

fn sky_and(shapes: &str) -> String {
    format!(
        r#"<scene version="3.0.0">
        {shapes}
        <emitter type="constant"><rgb name="radiance" value="1"/></emitter>
    </scene>"#
    )
}

#[test]
fn a_slab_of_absorber_lets_exp_minus_sigma_d_through() {
    let sigma = [0.5, 1.0, 2.0];
    let w = world(&sky_and(
        r#"<medium type="homogeneous" id="m"><rgb name="sigma_t" value="0.5, 1.0, 2.0"/><float name="albedo" value="0"/></medium>
        <shape type="cube"><bsdf type="null"/><ref name="interior" id="m"/></shape>"#,
    ));
    let want = sigma.map(|s: f64| (-2.0 * s).exp());
    for mis in [false, true] {
        let got = probe_radiance(&w, Vec3::new(0.1, 0.2, 5.0), Vec3::NEG_Z, 40_000, &volpath(-1, mis), 1);
        assert_close(&format!("slab (spectral MIS {mis})"), got, want, 4.0);
        // the estimate can fail: a slab twice as thick lets far less through
        assert!(got.0[2] < 0.5 * (-2.0f64).exp());
    }
}

#[test]
fn a_white_furnace_is_invisible_from_outside_and_inside() {
    for (sigma, mis) in [("2", false), ("1, 2, 4", false), ("1, 2, 4", true)] {
        let w = world(&sky_and(&format!(
            r#"<medium type="homogeneous" id="m"><rgb name="sigma_t" value="{sigma}"/><float name="albedo" value="1"/></medium>
            <shape type="sphere"><bsdf type="null"/><ref name="interior" id="m"/></shape>"#
        )));
        let method = volpath(-1, mis);
        let outside = probe_radiance(&w, Vec3::new(0.3, 0.0, 4.0), Vec3::NEG_Z, 20_000, &method, 2);
        assert_close(&format!("furnace from outside (σ_t {sigma}, MIS {mis})"), outside, [1.0; 3], 4.0);
        let inside = probe_radiance(&w, Vec3::new(0.1, 0.2, 0.0), Vec3::new(1.0, 1.0, 0.5), 20_000, &method, 3);
        assert_close(&format!("furnace from inside (σ_t {sigma}, MIS {mis})"), inside, [1.0; 3], 4.0);
    }
    // an albedo below 1 darkens it: the test can fail
    let w = world(&sky_and(
        r#"<medium type="homogeneous" id="m"><float name="sigma_t" value="2"/><float name="albedo" value="0.9"/></medium>
        <shape type="sphere"><bsdf type="null"/><ref name="interior" id="m"/></shape>"#,
    ));
    let (mean, se) = probe_radiance(&w, Vec3::new(0.3, 0.0, 4.0), Vec3::NEG_Z, 20_000, &volpath(-1, false), 2);
    assert!(mean[0] + 10.0 * se[0] < 1.0, "{mean:?} ± {se:?}");
}

/// ∫₀^∞ e^{−σ t} σ_s p(θ(t)) I e^{−σ r(t)} / r(t)² dt by the composite Simpson rule.
fn single_scattering(x0: [f64; 3], d: [f64; 3], sigma_t: f64, albedo: f64, intensity: f64, phase: impl Fn(f64) -> f64) -> f64 {
    let (n, t_max) = (200_000, 60.0 / sigma_t);
    let h = t_max / n as f64;
    let f = |t: f64| {
        let y = [x0[0] + t * d[0], x0[1] + t * d[1], x0[2] + t * d[2]];
        let r2 = y[0] * y[0] + y[1] * y[1] + y[2] * y[2];
        let r = r2.sqrt();
        // cos between wi = −d and wo = (light − y)/r
        let cos = (d[0] * y[0] + d[1] * y[1] + d[2] * y[2]) / r;
        (-sigma_t * (t + r)).exp() * sigma_t * albedo * phase(cos) * intensity / r2
    };
    let mut s = f(0.0) + f(t_max);
    for i in 1..n {
        s += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

const FOG_AROUND_A_POINT_LIGHT: &str = r#"<scene version="3.0.0">
    <medium type="homogeneous" id="fog"><float name="sigma_t" value="0.4"/><float name="albedo" value="0.7"/></medium>
    <sensor type="perspective"><ref id="fog"/></sensor>
    <emitter type="point"><point name="position" x="0" y="0" z="0"/><rgb name="intensity" value="3"/></emitter>
</scene>"#;

#[test]
fn single_scattering_in_fog_matches_its_integral() {
    let w = world(FOG_AROUND_A_POINT_LIGHT);
    let (x0, d) = ([-2.0, 0.5, 0.3], [1.0, 0.0, 0.0]);
    let iso = |_: f64| 0.25 / std::f64::consts::PI;
    let want = single_scattering(x0, d, 0.4, 0.7, 3.0, iso);
    for mis in [false, true] {
        let got = probe_radiance(&w, Vec3::from(x0.map(|v| v as f32)), Vec3::X, 100_000, &volpath(2, mis), 4);
        assert_close("single scattering", got, [want; 3], 4.0);
    }
    // Henyey–Greenstein, g = 0.5: p(cos) with cos = wi·wo (wi = −d), Mitsuba's convention
    let g = 0.5f64;
    let w_hg = world(&FOG_AROUND_A_POINT_LIGHT.replace("</medium>", r#"<phase type="hg"><float name="g" value="0.5"/></phase></medium>"#));
    let hg = |cos: f64| (1.0 - g * g) / (4.0 * std::f64::consts::PI * (1.0 + g * g + 2.0 * g * cos).powf(1.5));
    let want_hg = single_scattering(x0, d, 0.4, 0.7, 3.0, hg);
    let got = probe_radiance(&w_hg, Vec3::from(x0.map(|v| v as f32)), Vec3::X, 100_000, &volpath(2, false), 4);
    assert_close("single scattering (hg)", got, [want_hg; 3], 4.0);
    assert!((want_hg - want).abs() > 0.05 * want, "the phase function matters here: {want_hg} vs {want}");
    // with max_depth 3 double scattering adds light: clearly more
    let (more, se) = probe_radiance(&w, Vec3::from(x0.map(|v| v as f32)), Vec3::X, 100_000, &volpath(3, false), 4);
    assert!(more[0] > want + 6.0 * se[0], "{more:?} vs {want}");
}

#[test]
fn irradiance_from_a_point_light_through_an_absorber() {
    let w = world(&FOG_AROUND_A_POINT_LIGHT.replace(r#"<float name="albedo" value="0.7"/>"#, r#"<float name="albedo" value="0"/>"#));
    let (r, cos) = (2.0f64, 0.8f64);
    let x = Vec3::new(0.0, 0.0, -2.0);
    let n = Vec3::new(0.6, 0.0, 0.8);
    let want = 3.0 * (-0.4 * r).exp() * cos / (r * r);
    for strategy in [Strategy::Light, Strategy::Mis, Strategy::HemisphereCosine, Strategy::HemisphereUniform] {
        let e = probe::irradiance(&w, x, n, 4_000, strategy, 5).unwrap();
        assert_close(&format!("irradiance ({})", strategy.name()), (e.mean(), e.std_error()), [want; 3], 4.0);
    }
}

#[test]
fn max_depth_one_sees_the_emitter_through_the_medium_only() {
    let w = world(
        r#"<scene version="3.0.0">
        <medium type="homogeneous" id="m"><float name="sigma_t" value="0.8"/><float name="albedo" value="0.6"/></medium>
        <shape type="cube"><bsdf type="null"/><ref name="interior" id="m"/></shape>
        <shape type="rectangle"><transform name="to_world"><scale value="5"/><translate value="0, 0, -3"/></transform>
            <emitter type="area"><rgb name="radiance" value="2"/></emitter></shape>
    </scene>"#,
    );
    let want = 2.0 * (-0.8f64 * 2.0).exp();
    let got = probe_radiance(&w, Vec3::new(0.0, 0.0, 4.0), Vec3::NEG_Z, 40_000, &volpath(1, false), 6);
    assert_close("max_depth 1", got, [want; 3], 4.0);
}

#[test]
fn a_volumetric_render_is_the_same_on_one_and_two_threads() {
    let w = world(
        r#"<scene version="3.0.0">
        <integrator type="volpath"/>
        <medium type="homogeneous" id="m"><rgb name="sigma_t" value="0.5, 1, 1.5"/></medium>
        <sensor type="perspective"><transform name="to_world"><lookat origin="0, 0, 4" target="0, 0, 0" up="0, 1, 0"/></transform>
            <film type="hdrfilm"><integer name="width" value="16"/><integer name="height" value="12"/></film></sensor>
        <shape type="sphere"><bsdf type="dielectric"/><ref name="interior" id="m"/></shape>
        <emitter type="constant"><rgb name="radiance" value="1"/></emitter>
    </scene>"#,
    );
    let image = |threads| {
        let mut o = RenderOptions::new(Method::from_scene(&w.scene_integrator).unwrap(), 16);
        o.threads = threads;
        o.seed = 9;
        render(&w, &o, &mut |_| true).unwrap().film.to_image(true).unwrap().data
    };
    assert_eq!(image(Some(1)), image(Some(2)));
}

#[test]
fn hidden_emitters_are_seen_through_not_black() {
    // a small area light in front of a diffuse wall lit by a point light off to the side
    let w = world(
        r#"<scene version="3.0.0">
        <shape type="rectangle"><transform name="to_world"><scale value="0.2"/></transform>
            <emitter type="area"><rgb name="radiance" value="5"/></emitter></shape>
        <shape type="rectangle"><transform name="to_world"><scale value="10"/><translate value="0, 0, -1"/></transform>
            <bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf></shape>
        <emitter type="point"><point name="position" x="2" y="0" z="0"/><rgb name="intensity" value="1"/></emitter>
    </scene>"#,
    );
    let want = 0.5 / std::f64::consts::PI * (1.0 / 5f64.sqrt()) / 5.0;
    let methods = [
        Method::Path { max_depth: 2, rr_depth: 5, hide_emitters: true },
        Method::VolPath(VolPath { max_depth: 2, rr_depth: 5, hide_emitters: true, spectral_mis: false }),
        Method::Direct { strategy: Strategy::Mis, heuristic: super::strategy::Heuristic::Power, emitter_samples: 1, bsdf_samples: 1, hide_emitters: true },
    ];
    for method in methods {
        let got = probe_radiance(&w, Vec3::new(0.0, 0.0, 3.0), Vec3::NEG_Z, 4_000, &method, 7);
        assert_close(&method.name(), got, [want; 3], 4.0);
    }
}

/// A 16×8×8 grid whose density rises along x (and wiggles along y, z), written as a .vol
/// file into a fresh folder, as the σ_t of a heterogeneous medium filling the null cube
/// [−1, 1]³ (to_world: scale 2, translate −1) under a uniform sky; `more`: the medium's
/// other parameters. The world, and the folder to remove.
fn graded_world(tag: &str, more: &str) -> (World, std::path::PathBuf) {
    use crate::scene::volumes::gridvolume::write_vol;
    let res = [16usize, 8, 8];
    let mut data = Vec::with_capacity(16 * 8 * 8);
    for z in 0..8 {
        for y in 0..8 {
            for x in 0..16 {
                data.push(0.2 + 1.8 * x as f32 / 15.0 + 0.3 * ((y + 2 * z) % 3) as f32);
            }
        }
    }
    let dir = std::env::temp_dir().join(format!("montelux-volpath-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("graded.vol"), write_vol(res, 1, [Vec3::ZERO, Vec3::ONE], &data)).unwrap();
    let xml = format!(
        r#"<scene version="3.0.0">
        <medium type="heterogeneous" id="m">
            <volume name="sigma_t" type="gridvolume"><string name="filename" value="graded.vol"/>
                <transform name="to_world"><scale value="2"/><translate value="-1, -1, -1"/></transform></volume>
            {more}</medium>
        <shape type="cube"><bsdf type="null"/><ref name="interior" id="m"/></shape>
        <emitter type="constant"><rgb name="radiance" value="1"/></emitter>
    </scene>"#
    );
    let scene = load_string(&xml, &dir, &[]).unwrap_or_else(|e| panic!("{e}"));
    (World::new(&scene).unwrap(), dir)
}

#[test]
fn heterogeneous_transmittance_is_exp_of_the_optical_depth() {
    // σ_t = 1.5 · density
    let (w, dir) = graded_world("slab", r#"<float name="scale" value="1.5"/><float name="albedo" value="0"/>"#);
    let m = &w.media[0];
    for (o, d) in [(Vec3::new(-3.0, 0.1, 0.2), Vec3::X), (Vec3::new(0.3, 3.0, -0.4), Vec3::NEG_Y), (Vec3::new(2.0, 2.0, 2.0), Vec3::new(-1.0, -0.9, -1.1))] {
        let d = d.normalize();
        // the optical depth along the ray inside the cube, by Simpson's rule on the lookups
        let (t0, t1) = super::free_flight::clip(&crate::geometry::Bounds3::new(Vec3::splat(-1.0), Vec3::ONE), o, d, f32::INFINITY).unwrap();
        let n = 20_000;
        let h = (t1 - t0) as f64 / n as f64;
        let sigma = |i: usize| m.sigma_t(o + (t0 + (i as f64 * h) as f32) * d).x as f64;
        let tau = h / 3.0 * (sigma(0) + sigma(n) + (1..n).map(|i| sigma(i) * if i % 2 == 1 { 4.0 } else { 2.0 }).sum::<f64>());
        let want = (-tau).exp();
        for mis in [false, true] {
            let got = probe_radiance(&w, o, d, 20_000, &volpath(-1, mis), 8);
            assert_close(&format!("heterogeneous slab from {o}"), got, [want; 3], 4.0);
        }
        // and the transmittance of a shadow ray (ratio tracking) through the same segment
        let mut sampler = super::sampler::Sampler::new(11, 0, 0);
        let mut e = crate::mc::estimate::EstimateN::<3>::new();
        for _ in 0..20_000 {
            let tr = super::free_flight::transmittance(m, o, d, t1 + 1.0, &mut sampler);
            e.add([tr.x as f64, tr.y as f64, tr.z as f64]);
        }
        assert_close("ratio tracking", (e.mean(), e.std_error()), [want; 3], 4.0);
    }
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_heterogeneous_white_furnace_is_invisible() {
    let (w, dir) =
        graded_world("furnace", r#"<float name="scale" value="3"/><float name="albedo" value="1"/><phase type="hg"><float name="g" value="0.6"/></phase>"#);
    for mis in [false, true] {
        let got = probe_radiance(&w, Vec3::new(0.2, -0.1, 4.0), Vec3::NEG_Z, 20_000, &volpath(-1, mis), 9);
        assert_close("heterogeneous furnace", got, [1.0; 3], 4.0);
    }
    std::fs::remove_dir_all(dir).ok();
}

const MASK: &str = r#"<medium type="homogeneous" id="clear"><float name="sigma_t" value="0"/></medium>
    <sensor type="perspective"><ref id="clear"/></sensor>
    <shape type="rectangle"><transform name="to_world"><scale value="10"/></transform>
        <bsdf type="mask"><float name="opacity" value="0.3"/><bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf></bsdf></shape>
    <emitter type="point"><point name="position" x="0" y="0" z="-2"/><rgb name="intensity" value="1"/></emitter>"#;

#[test]
fn a_masks_null_lobe_is_no_bounce_and_shadow_rays_pass_its_transparent_part() {
    // a 30 %-opaque black mask in front of the sky: with max_depth 1, the 70 % that pass
    // straight through still see the sky (a null lobe is not a bounce)
    let w = world(&sky_and(MASK));
    let got = probe_radiance(&w, Vec3::new(0.0, 0.0, 3.0), Vec3::NEG_Z, 20_000, &volpath(1, false), 10);
    assert_close("through a mask, max_depth 1", got, [0.7; 3], 4.0);
    // the point light 2 behind it, seen from 1 in front: 70 % of I/r², as Mitsuba's shadow
    // rays (the same scene without its sky)
    let w = world(&sky_and(MASK).replace(r#"<emitter type="constant"><rgb name="radiance" value="1"/></emitter>"#, ""));
    let e = probe::irradiance(&w, Vec3::new(0.0, 0.0, 1.0), Vec3::NEG_Z, 2_000, Strategy::Light, 11).unwrap();
    assert_close("irradiance through a mask", (e.mean(), e.std_error()), [0.7 / 9.0; 3], 4.0);
}
