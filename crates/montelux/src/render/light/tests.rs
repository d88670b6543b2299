//! Emitter tests. Mitsuba numbers come from Mitsuba 3.9.1, scalar_rgb, for the same
//! generated images (see `env_image` / `spot_texture`, written as PFM by both sides): the
//! envmap's `eval(si)` (si.wi = −ω) and the spot's `sample_direction(it, ·)` weights.
//! Closed forms: a directional light gives E⟨n, −d⟩ exactly; a constant image gives πL; two
//! spheres give Σ π L sin²α cos β; every direct strategy must agree within 4σ. Light
//! selection: pmf = ½ (power-based) + ½ uniform (light/mod.rs).

use std::path::{Path, PathBuf};

use glam::{DVec2, DVec3, Vec2, Vec3};

use super::*;
use crate::geometry::Transform;
use crate::image::{write_image, Image, WriteOptions};
use crate::mc::chi2::{chi_square, pdf_integral_sphere, sidak_alpha, test_sphere_sampler};
use crate::mc::estimate::EstimateN;
use crate::mc::rng::Pcg32;
use crate::render::method::Method;
use crate::render::strategy::Strategy;
use crate::render::{probe, World};
use crate::scene::emitters::envmap::EnvmapLight;
use crate::scene::emitters::spot::SpotLight;
use crate::scene::load_string;

const OPEN: &str = r#"<scene version="3.0.0"><sensor type="perspective"><film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>"#;

/// Chi-square tests in this file (Šidák).
const CHI2_TESTS: usize = 2;

fn world_in(xml: &str, dir: &Path) -> World {
    let scene = load_string(xml, dir, &[]).unwrap_or_else(|e| panic!("{e}"));
    World::new(&scene).unwrap_or_else(|e| panic!("{e}"))
}

fn world(xml: &str) -> World {
    world_in(xml, Path::new("."))
}

/// A fresh directory for one test's files.
fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("montelux-light-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write_pfm(dir: &Path, name: &str, w: usize, h: usize, f: impl Fn(usize, usize) -> [f64; 3]) {
    let data: Vec<f32> = (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).flat_map(|(x, y)| f(x, y).map(|c| c as f32)).collect();
    write_image(&dir.join(name), &Image::rgb(w, h, data).unwrap(), &WriteOptions::default()).unwrap();
}

/// 64 × 32 HDR sky: a gradient (discontinuous across the u seam in G) and a sun blob of
/// peak 400 at texel (40.3, 9.6), σ = 1.5 texels.
fn env_image(x: usize, y: usize) -> [f64; 3] {
    let (u, v) = ((x as f64 + 0.5) / 64.0, (y as f64 + 0.5) / 32.0);
    let s = 400.0 * (-((x as f64 - 40.3).powi(2) + (y as f64 - 9.6).powi(2)) / (2.0 * 1.5 * 1.5)).exp();
    [0.2 + 0.8 * v + s, 0.3 + 0.5 * u + 0.9 * s, 0.5 + 0.25 * (std::f64::consts::TAU * u).sin() + 0.7 * s]
}

/// 8 × 4 texture projected by the spot.
fn spot_texture(x: usize, y: usize) -> [f64; 3] {
    [(x + 1) as f64 / 8.0, (y + 1) as f64 / 4.0, ((3 * x + y) % 5) as f64 / 5.0 + 0.1]
}

fn envmap_of(w: &World) -> &EnvmapLight {
    match &w.lights[w.environment.unwrap() as usize] {
        Emitter::Envmap(e) => e,
        other => panic!("{other:?}"),
    }
}

fn assert_close(e: &EstimateN<3>, expected: Vec3, what: &str) {
    let (m, s) = (e.mean(), e.std_error());
    for c in 0..3 {
        let rounding = 1e-5 * expected[c].abs() as f64;
        let z = ((m[c] - expected[c] as f64).abs() - rounding).max(0.0) / s[c].max(1e-300);
        assert!(z < 4.0, "{what}: channel {c}: {} ± {} vs {} (z = {z:.2})", m[c], s[c], expected[c]);
    }
}

fn rel_close(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).abs().max_element() <= tol * b.abs().max_element().max(1e-6)
}

const ENV_XML: &str = r#"<emitter type="envmap"><string name="filename" value="env.pfm"/><float name="scale" value="1.5"/>
    <transform name="to_world"><rotate x="1" angle="90"/><rotate z="1" angle="30"/></transform></emitter>"#;

fn env_world(name: &str) -> World {
    let dir = temp_dir(name);
    write_pfm(&dir, "env.pfm", 64, 32, env_image);
    let w = world_in(&format!("{OPEN}{ENV_XML}</scene>"), &dir);
    let _ = std::fs::remove_dir_all(&dir); // the image is in memory now
    w
}

#[test]
fn render_light_spot_falloff_matches_mitsuba() {
    // spot at the origin along +z, intensity (1, 2, 3), cutoff 20°, beam 15°; receivers at
    // distance 2 at angle θ: Mitsuba's sample_direction weights (irradiance I·falloff/r²)
    let t = Transform::look_at(Vec3::ZERO, Vec3::Z, Vec3::Y).unwrap();
    let spot = SpotLight::new(&t, Vec3::new(1.0, 2.0, 3.0), 20.0, 15.0, None);
    let ctx = LightContext { shapes: &[], textures: &[] };
    let mitsuba = [
        (0.0, 0.25),
        (10.0, 0.2500000596046448),
        (14.9, 0.25),
        (15.0, 0.2500000596046448),
        (15.5, 0.2249997854232788),
        (17.5, 0.12499982863664627),
        (19.0, 0.049999725073575974),
        (19.9, 0.004999955650418997),
        (20.0, 0.0),
        (25.0, 0.0),
    ];
    for (deg, e_r) in mitsuba {
        let th = (deg as f32).to_radians();
        let x = Vec3::new(2.0 * th.sin(), 0.0, 2.0 * th.cos());
        let got = spot.sample(&ctx, x).map_or(Vec3::ZERO, |s| {
            assert!(s.delta && s.pdf == 1.0 && (s.wi + x.normalize()).length() < 1e-6);
            s.radiance
        });
        let want = Vec3::new(1.0, 2.0, 3.0) * e_r as f32;
        assert!((got - want).abs().max_element() <= 2e-6, "{deg}°: {got} vs Mitsuba {want}");
    }
    // default beam width = ¾ cutoff (loader), cutoff 30°: Mitsuba 1, 1, 1, 0.66667, 0.13333
    let spot = SpotLight::new(&Transform::translate(Vec3::ZERO), Vec3::ONE, 30.0, 22.5, None);
    for (deg, want) in [(0.0f32, 1.0f64), (22.0, 1.0), (22.5, 1.000000238418579), (25.0, 0.6666674613952637), (29.0, 0.1333339363336563)] {
        let th = deg.to_radians();
        let f = spot.falloff(Vec3::new(0.0, th.sin(), th.cos()));
        assert!((f as f64 - want).abs() < 2e-6, "{deg}°: {f} vs {want}");
    }
    // ∫ falloff dω against a quadrature of the profile
    let n = 200_000;
    let (c, b) = (30f64.to_radians(), 22.5f64.to_radians());
    let q: f64 = (0..n)
        .map(|i| {
            let th = (i as f64 + 0.5) / n as f64 * c;
            let f = if th <= b { 1.0 } else { (c - th) / (c - b) };
            f * th.sin() * std::f64::consts::TAU * c / n as f64
        })
        .sum();
    assert!((spot.profile_solid_angle() - q).abs() < 1e-6 * q, "{} vs {q}", spot.profile_solid_angle());
}

#[test]
fn render_light_textured_spot_matches_mitsuba() {
    let dir = temp_dir("spot");
    write_pfm(&dir, "spot_tex.pfm", 8, 4, spot_texture);
    let w = world_in(
        &format!(
            r#"{OPEN}<emitter type="spot"><rgb name="intensity" value="2, 3, 4"/><float name="cutoff_angle" value="30"/><float name="beam_width" value="20"/>
               <texture name="texture" type="bitmap"><string name="filename" value="spot_tex.pfm"/></texture>
               <transform name="to_world"><lookat origin="0, 0, 0" target="0.2, 0.1, 1" up="0, 1, 0"/></transform></emitter></scene>"#
        ),
        &dir,
    );
    let _ = std::fs::remove_dir_all(&dir);
    let ctx = w.light_context();
    // Mitsuba 3.9.1: spot.sample_direction(it(p), ·) weights
    let mitsuba: [([f32; 3], [f64; 3]); 7] = [
        ([0.4, 0.2, 2.0], [0.267857164144516, 0.4464285969734192, 0.4761905074119568]),
        ([0.0, 0.0, 2.0], [0.19423207640647888, 0.4050593972206116, 0.48897799849510193]),
        ([0.9, 0.3, 2.0], [0.3099481761455536, 0.4047674536705017, 0.34739652276039124]),
        ([-0.3, 0.6, 2.0], [0.08932031691074371, 0.41948142647743225, 0.12754647433757782]),
        ([0.7, -0.4, 1.5], [0.34851014614105225, 0.21255365014076233, 0.26623260974884033]),
        ([1.4, 0.7, 2.0], [0.13179990649223328, 0.17076028883457184, 0.11923539638519287]),
        ([0.2, 0.1, -1.0], [0.0, 0.0, 0.0]),
    ];
    for (p, want) in mitsuba {
        let got = w.lights[0].sample(&ctx, Vec3::from(p), Vec2::ZERO, 0.0).map_or(Vec3::ZERO, |s| s.radiance);
        let want = DVec3::from(want).as_vec3();
        assert!(rel_close(got, want, 2e-5), "{p:?}: {got} vs Mitsuba {want}");
    }
    // a point in the beam, facing the spot: every strategy gives E cos exactly
    let x = Vec3::new(0.4, 0.2, 2.0);
    let n = -x.normalize();
    let e = w.lights[0].sample(&ctx, x, Vec2::ZERO, 0.0).unwrap().radiance;
    for s in Strategy::ALL {
        let est = probe::irradiance(&w, x, n, 64, s, 3).unwrap();
        let m = Vec3::new(est.mean()[0] as f32, est.mean()[1] as f32, est.mean()[2] as f32);
        assert!(rel_close(m, e, 1e-5), "{}: {m} vs {e}", s.name());
    }
}

#[test]
fn render_light_envmap_eval_matches_mitsuba() {
    let w = env_world("eval");
    // Mitsuba 3.9.1: envmap.eval(si) with si.wi = −ω, for the same image, scale and to_world
    let mitsuba: [([f64; 3], [f64; 3]); 19] = [
        ([0.0, 0.0, 1.0], [0.3187500238418579, 0.8250000476837158, 0.75]),
        ([0.0, 0.0, -1.0], [1.4812500476837158, 0.8250000476837158, 0.75]),
        ([1.0, 0.0, 0.0], [0.8999999761581421, 0.7000000476837158, 1.0745395421981812]),
        ([-1.0, 0.0, 0.0], [0.8999999761581421, 1.0750000476837158, 0.4254605174064636]),
        ([0.0, 1.0, 0.0], [0.8999999761581421, 0.5125000476837158, 0.9373793601989746]),
        ([0.0, -1.0, 0.0], [0.937925398349762, 0.9216329455375671, 0.5891684293746948]),
        ([0.30304574966430664, -0.5050762891769409, 0.8081220388412476], [0.5518170595169067, 0.8229960203170776, 0.7563081979751587]),
        ([-0.9525793194770813, 0.27216553688049316, -0.13608276844024658], [0.9505121111869812, 1.1082196235656738, 0.4895280599594116]),
        ([0.0009999994654208422, -0.9999995231628418, 9.999994654208422e-05], [0.937588095664978, 0.9212433099746704, 0.5892887115478516]),
        ([0.20628425478935242, 0.9282791018486023, -0.30942636728286743], [1.0164092779159546, 0.5386017560958862, 1.0034135580062866]),
        ([-0.5773502588272095, -0.5773502588272095, 0.5773502588272095], [8.636308670043945, 8.148900985717773, 5.962859153747559]),
        ([0.9457324743270874, 0.07881104201078415, 0.3152441680431366], [0.7813246250152588, 0.6900757551193237, 1.089186668395996]),
        // the sun's centre and its flank
        ([-0.2758948504924774, -0.7791031002998352, 0.5629212856292725], [544.15478515625, 490.05657958984375, 380.89837646484375]),
        ([-0.23383164405822754, -0.7744877338409424, 0.5877852439880371], [521.3330688476562, 469.5215148925781, 364.94268798828125]),
        // either side of the u seam, at the first texel centre, and next to both poles
        ([-0.47501063346862793, 0.823937714099884, 0.30901700258255005], [0.783750057220459, 0.8202747702598572, 0.7502355575561523]),
        ([-0.4760456681251526, 0.823340117931366, 0.30901700258255005], [0.783750057220459, 0.8297258019447327, 0.7497644424438477]),
        ([-0.3696430027484894, 0.7196336388587952, -0.5877852439880371], [1.1324999332427979, 0.45585939288139343, 0.7684004306793213]),
        ([0.002720694523304701, 0.0015707938000559807, -0.9999950528144836], [1.480086088180542, 0.6375000476837158, 1.124548316001892]),
        ([0.002720694523304701, 0.0015707938000559807, 0.9999950528144836], [0.31991395354270935, 0.6375000476837158, 1.1245481967926025]),
    ];
    for (d, want) in mitsuba {
        let got = w.environment_radiance(DVec3::from(d).as_vec3());
        let want = DVec3::from(want).as_vec3();
        assert!(rel_close(got, want, 2e-5), "{d:?}: {got} vs Mitsuba {want}");
    }
}

#[test]
fn render_light_envmap_sampling_chi2_and_pdf() {
    let w = env_world("chi2");
    let env = envmap_of(&w);
    assert_eq!(env.size(), (64, 32));
    // (1) samples against pdf_direction on the sphere, histogrammed in (cos θ, φ) about the
    // world z axis (the map's pole under this to_world). The harness integrates the pdf per
    // cell by Gauss–Legendre, which a piecewise-constant density with jumps inside cells
    // (the sun's) and its integrable 1/sin θ at the poles defeat at fine charts and large N:
    // 64 × 32 cells and 200k samples keep that quadrature error far below the noise.
    let sample = |u: DVec2| env.sample_direction(u.as_vec2()).map_or(DVec3::ZERO, |(d, ..)| d.as_dvec3());
    let pdf = |d: DVec3| env.pdf_direction(d.as_vec3()) as f64;
    let r = test_sphere_sampler(sample, pdf, (64, 32), 200_000, 17);
    eprintln!("chi2 envmap on the sphere (64 × 32 cells in cos θ × φ): {r}");
    assert!(r.passes(sidak_alpha(0.01, CHI2_TESTS)), "{r}");
    // (2) exact cell masses: directions mapped back to the importance map's cells, whose
    // expected counts N·p(ω_c)·2π² sin θ_c·ΔuΔv come from pdf_direction at the cell centres
    let (cw, ch) = (64usize, 31usize);
    let n = 1_000_000;
    let mut counts = vec![0.0; cw * ch];
    let mut rng = Pcg32::new(5, 5);
    for _ in 0..n {
        let (d, ..) = env.sample_direction(Vec2::new(rng.next_f32(), rng.next_f32())).unwrap();
        let (p, _) = env.sampling_coordinates(d).unwrap();
        let (i, j) = (((p.x * cw as f64) as usize).min(cw - 1), ((p.y * ch as f64) as usize).min(ch - 1));
        counts[j * cw + i] += 1.0;
    }
    let mut expected = vec![0.0; cw * ch];
    // to_world = Rz(30°)·Rx(90°), as in ENV_XML
    let to_world = Transform::rotate(Vec3::Z, 30.0).unwrap().compose(&Transform::rotate(Vec3::X, 90.0).unwrap());
    for j in 0..ch {
        for i in 0..cw {
            let uv = DVec2::new((i as f64 + 0.5) / cw as f64, (j as f64 + 0.5) / ch as f64);
            // the cell centre's direction: u = u′ + ½/W, through to_world
            let d = to_world.vector(EnvmapLight::uv_to_direction(DVec2::new(uv.x + 0.5 / 64.0, uv.y)).as_vec3());
            let (p, sin_t) = env.sampling_coordinates(d).unwrap();
            assert!((p - uv).abs().max_element() < 1e-5, "{p} vs {uv}");
            expected[j * cw + i] = env.pdf_direction(d) as f64 * 2.0 * std::f64::consts::PI.powi(2) * sin_t / (cw * ch) as f64 * n as f64;
        }
    }
    let total: f64 = expected.iter().sum::<f64>() / n as f64;
    assert!((total - 1.0).abs() < 1e-5, "Σ cell masses = {total}");
    let r = chi_square(&counts, &expected, 5.0);
    eprintln!("chi2 envmap by importance-map cell (64 × 31, exact masses): {r}");
    assert!(r.passes(sidak_alpha(0.01, CHI2_TESTS)), "{r}");
    // ∫ pdf dω = 1 (quadrature of the piecewise-constant density; the sun's cells are small)
    let total = pdf_integral_sphere(pdf, (512, 512));
    assert!((total - 1.0).abs() < 2e-3, "∫ pdf = {total}");
    // each sample's radiance and pdf are eval and pdf_direction of its direction
    let mut rng = Pcg32::new(3, 9);
    let (mut mismatched, n) = (0, 100_000);
    let mut mc = EstimateN::<3>::new();
    for _ in 0..n {
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        let Some((d, l, p)) = env.sample_direction(u) else { panic!("no sample for {u}") };
        assert!((d.length() - 1.0).abs() < 1e-5);
        assert!(rel_close(l, env.eval(d), 1e-4), "{d}: {l} vs {}", env.eval(d));
        if (p - env.pdf_direction(d)).abs() > 1e-3 * p {
            mismatched += 1; // a direction on a cell boundary, rounded into the neighbour
        }
        let x = l / p;
        mc.add([x.x as f64, x.y as f64, x.z as f64]);
    }
    assert!(mismatched < n / 1000, "{mismatched} samples disagree with pdf_direction");
    // ∫ L dω: importance-sampled estimate vs a quadrature of eval vs the stored integral
    let (nt, np) = (1024, 2048);
    let mut q = DVec3::ZERO;
    for i in 0..nt {
        let th = (i as f64 + 0.5) / nt as f64 * std::f64::consts::PI;
        for j in 0..np {
            let ph = (j as f64 + 0.5) / np as f64 * std::f64::consts::TAU;
            let d = DVec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos());
            q += env.eval(d.as_vec3()).as_dvec3() * th.sin();
        }
    }
    let q = (q * (std::f64::consts::PI / nt as f64) * (std::f64::consts::TAU / np as f64)).as_vec3();
    assert_close(&mc, q, "∫ L dω by importance sampling vs quadrature");
    assert!(rel_close(env.integral(), q, 0.02), "stored ∫ L dω {} vs {q}", env.integral());
    // the sun carries most of it, and importance sampling makes L/p nearly constant
    let rel = mc.std_error()[1] * (n as f64).sqrt() / mc.mean()[1];
    assert!(rel < 0.5, "relative std dev of L/p: {rel}");
}

#[test]
fn render_light_envmap_irradiance_every_strategy() {
    // E = ∫_{H²} L cos θ dω on a plane facing +z under the sun sky, by quadrature
    let w = env_world("irr");
    let env = envmap_of(&w);
    let (nt, np) = (1024, 2048);
    let mut q = DVec3::ZERO;
    for i in 0..nt {
        let th = (i as f64 + 0.5) / nt as f64 * std::f64::consts::FRAC_PI_2;
        for j in 0..np {
            let ph = (j as f64 + 0.5) / np as f64 * std::f64::consts::TAU;
            let d = DVec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos());
            q += env.eval(d.as_vec3()).as_dvec3() * th.sin() * th.cos();
        }
    }
    let expected = (q * (std::f64::consts::FRAC_PI_2 / nt as f64) * (std::f64::consts::TAU / np as f64)).as_vec3();
    // the sun lies above this plane's horizon (it dominates E) for normal −y, below for +y
    for (normal, label) in [(Vec3::NEG_Y, "facing the sun"), (Vec3::Z, "+z")] {
        let expected = if normal == Vec3::Z {
            expected
        } else {
            let mut q = DVec3::ZERO;
            for i in 0..nt {
                let th = (i as f64 + 0.5) / nt as f64 * std::f64::consts::FRAC_PI_2;
                for j in 0..np {
                    let ph = (j as f64 + 0.5) / np as f64 * std::f64::consts::TAU;
                    // local frame around −y: (x, z, −y)
                    let d = DVec3::new(th.sin() * ph.cos(), -th.cos(), th.sin() * ph.sin());
                    q += env.eval(d.as_vec3()).as_dvec3() * th.sin() * th.cos();
                }
            }
            (q * (std::f64::consts::FRAC_PI_2 / nt as f64) * (std::f64::consts::TAU / np as f64)).as_vec3()
        };
        let mut errors = Vec::new();
        for s in Strategy::ALL {
            let e = probe::irradiance(&w, Vec3::ZERO, normal, 200_000, s, 21).unwrap();
            assert_close(&e, expected, &format!("{label}: {}", s.name()));
            errors.push(e.std_error()[0]);
        }
        eprintln!("envmap irradiance {label}: E = {expected}; std errors (uniform, cosine, bsdf, light, mis) {errors:?}");
        if normal == Vec3::NEG_Y {
            // importance sampling the sun beats every direction strategy
            assert!(errors[3] < 0.2 * errors[1] && errors[4] < 0.5 * errors[1], "{errors:?}");
        }
    }
}

#[test]
fn render_light_constant_envmap_equals_constant_emitter() {
    let dir = temp_dir("const");
    write_pfm(&dir, "sky.pfm", 16, 8, |_, _| [0.5, 1.0, 2.0]);
    let l = Vec3::new(1.0, 2.0, 4.0);
    let env =
        world_in(&format!(r#"{OPEN}<emitter type="envmap"><string name="filename" value="sky.pfm"/><float name="scale" value="2"/></emitter></scene>"#), &dir);
    let constant = world(&format!(r#"{OPEN}<emitter type="constant"><rgb name="radiance" value="1, 2, 4"/></emitter></scene>"#));
    let mut rng = Pcg32::new(1, 1);
    for _ in 0..100 {
        let d = Vec3::new(rng.next_f32() - 0.5, rng.next_f32() - 0.5, rng.next_f32() - 0.5);
        assert!(rel_close(env.environment_radiance(d), l, 1e-6));
    }
    let normal = Vec3::new(0.3, -0.4, 0.8);
    for (w, what) in [(&env, "envmap"), (&constant, "constant")] {
        for s in Strategy::ALL {
            let e = probe::irradiance(w, Vec3::ZERO, normal, 50_000, s, 5).unwrap();
            assert_close(&e, std::f32::consts::PI * l, &format!("{what}: {}", s.name()));
        }
    }
    // a diffuse plane under either sky reflects ρL (path tracing: escaped-ray MIS)
    for sky in [
        r#"<emitter type="envmap"><string name="filename" value="sky.pfm"/><float name="scale" value="2"/></emitter>"#,
        r#"<emitter type="constant"><rgb name="radiance" value="1, 2, 4"/></emitter>"#,
    ] {
        let w = world_in(
            &format!(
                r#"{OPEN}{sky}<shape type="rectangle"><transform name="to_world"><scale value="1000"/></transform><bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf></shape></scene>"#
            ),
            &dir,
        );
        let path = Method::Path { max_depth: 4, rr_depth: 5, hide_emitters: false };
        let e = probe::radiance(&w, Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.2, 0.1, -1.0), 20_000, &path, 6).unwrap();
        assert_close(&e, 0.5 * l, "path, plane under the sky");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn render_light_directional_irradiance_is_exact() {
    // light travelling along d: a plane of normal n receives E max(0, ⟨n, −d⟩), exactly
    let d = Vec3::new(0.3, -0.2, -1.0).normalize();
    let w = world(&format!(
        r#"{OPEN}<emitter type="directional"><vector name="direction" x="0.3" y="-0.2" z="-1"/><rgb name="irradiance" value="1, 2, 3"/></emitter>
           <shape type="sphere"><point name="center" x="10" y="0" z="10"/><float name="radius" value="1"/></shape></scene>"#
    ));
    for (n, cos) in [(Vec3::Z, -d.z), (Vec3::new(0.0, 1.0, 1.0).normalize(), (-d).dot(Vec3::new(0.0, 1.0, 1.0).normalize())), (Vec3::NEG_Z, 0.0)] {
        for s in Strategy::ALL {
            let e = probe::irradiance(&w, Vec3::ZERO, n, 64, s, 2).unwrap();
            for c in 0..3 {
                let want = (c + 1) as f64 * cos as f64;
                assert!((e.mean()[c] - want).abs() <= 1e-5 * want.max(1.0) && e.std_error()[c] <= 1e-6, "{} n = {n}: {:?} vs {want}", s.name(), e.mean());
            }
        }
    }
    // a point in the sphere's shadow (the shadow ray has no end) receives nothing
    let x = Vec3::new(10.0, 0.0, 10.0) + d * 5.0;
    for s in Strategy::ALL {
        let e = probe::irradiance(&w, x, -d, 16, s, 2).unwrap();
        assert_eq!(e.mean(), [0.0; 3], "{}", s.name());
    }
    assert_eq!(w.lights[0].kind(), "directional");
    assert!(w.lights[0].is_delta());
}

#[test]
fn render_light_selection_by_power_two_spheres() {
    // sphere A: radius 1 at distance 3 on the normal (sin α = 1/3, β = 0), L = 50;
    // sphere B: radius 0.5 at distance 2√2, 45° off the normal (sin² α = 1/32), L = 1.
    // E = Σ π L sin²α cos β (each sphere wholly above the horizon)
    let w = world(&format!(
        r#"{OPEN}<shape type="sphere"><point name="center" x="0" y="0" z="3"/><float name="radius" value="1"/><emitter type="area"><rgb name="radiance" value="50"/></emitter></shape>
           <shape type="sphere"><point name="center" x="2" y="0" z="2"/><float name="radius" value="0.5"/><emitter type="area"><rgb name="radiance" value="1, 2, 3"/></emitter></shape></scene>"#
    ));
    let pi = std::f32::consts::PI;
    let expected = pi * 50.0 / 9.0 + pi * Vec3::new(1.0, 2.0, 3.0) / 32.0 * std::f32::consts::FRAC_1_SQRT_2;
    // pmfs: ½ (∝ mean-RGB power π A L: A 4π·50, B π·2) + ½ uniform
    let (pa, pb) = (4.0 * pi * 50.0, pi * 2.0);
    let mixed = |p: f32, n: f32| 0.5 * p + 0.5 / n;
    assert!((w.light_pmf(0) - mixed(pa / (pa + pb), 2.0)).abs() < 1e-6 && (w.light_pmf(1) - mixed(pb / (pa + pb), 2.0)).abs() < 1e-6);
    let mut uniform = w.clone();
    uniform.light_selection = LightSelection::uniform(2);
    assert_eq!(uniform.light_pmf(1), 0.5);
    for s in [Strategy::Light, Strategy::Mis] {
        let by_power = probe::irradiance(&w, Vec3::ZERO, Vec3::Z, 200_000, s, 31).unwrap();
        let flat = probe::irradiance(&uniform, Vec3::ZERO, Vec3::Z, 200_000, s, 31).unwrap();
        assert_close(&by_power, expected, &format!("{} by power", s.name()));
        assert_close(&flat, expected, &format!("{} uniform", s.name()));
        let (vp, vu) = (by_power.variance()[1], flat.variance()[1]);
        eprintln!("two spheres, {}: variance by power {vp:.4e}, uniform {vu:.4e}", s.name());
        assert!(vp < 0.5 * vu, "{}: {vp} vs {vu}", s.name());
    }
    for s in [Strategy::HemisphereUniform, Strategy::HemisphereCosine, Strategy::Bsdf] {
        assert_close(&probe::irradiance(&w, Vec3::ZERO, Vec3::Z, 200_000, s, 32).unwrap(), expected, s.name());
    }
    // with infinite lights the groups are split by count, each in proportion to power:
    // two spheres and a sky: the sky 1/2, the spheres 1/2 in the ratio above (then mixed)
    let with_sky = world(&format!(
        r#"{OPEN}<emitter type="constant"><rgb name="radiance" value="0.1"/></emitter>
           <shape type="sphere"><point name="center" x="0" y="0" z="3"/><float name="radius" value="1"/><emitter type="area"><rgb name="radiance" value="50"/></emitter></shape>
           <shape type="sphere"><point name="center" x="2" y="0" z="2"/><float name="radius" value="0.5"/><emitter type="area"><rgb name="radiance" value="1, 2, 3"/></emitter></shape></scene>"#
    ));
    let pmfs: Vec<f32> = (0..3).map(|i| with_sky.light_pmf(i)).collect();
    assert!((pmfs[2] - mixed(0.5, 3.0)).abs() < 1e-6 && (pmfs[0] - mixed(0.5 * pa / (pa + pb), 3.0)).abs() < 1e-6, "{pmfs:?}");
    let e = probe::irradiance(&with_sky, Vec3::ZERO, Vec3::Z, 200_000, Strategy::Mis, 33).unwrap();
    // the spheres hide part of the sky: E_sky = π L (1 − sin²α_A − sin²α_B cos β)
    let sky = 0.1 * pi * (1.0 - 1.0 / 9.0 - std::f32::consts::FRAC_1_SQRT_2 / 32.0);
    assert_close(&e, expected + Vec3::splat(sky), "mis, spheres under a sky");
    // between infinite lights the bounding radius cancels: sun E = 2 vs sky Φ ∝ 4π L = 4π·0.5
    let sun_sky = world(&format!(
        r#"{OPEN}<emitter type="constant"><rgb name="radiance" value="0.5"/></emitter><emitter type="directional"><vector name="direction" x="0" y="0" z="-1"/><rgb name="irradiance" value="2"/></emitter>
           <shape type="sphere"><float name="radius" value="0.1"/><point name="center" x="5" y="5" z="5"/></shape></scene>"#
    ));
    assert!((sun_sky.light_pmf(1) - mixed(2.0 / (2.0 + 2.0 * pi), 2.0)).abs() < 1e-6, "{}", sun_sky.light_pmf(1));
    // the selection itself draws in proportion to the pmf
    let sel = LightSelection::new(&[1.0, 0.0, 3.0]);
    assert_eq!((sel.pmf(0), sel.pmf(1), sel.pmf(2)), (0.25, 0.0, 0.75));
    let mut counts = [0usize; 3];
    let mut rng = Pcg32::new(8, 8);
    for _ in 0..40_000 {
        let (i, p) = sel.sample(rng.next_f32()).unwrap();
        assert_eq!(p, sel.pmf(i));
        counts[i] += 1;
    }
    assert!(counts[1] == 0 && (counts[0] as f64 / 40_000.0 - 0.25).abs() < 0.01, "{counts:?}");
    assert_eq!(LightSelection::new(&[0.0, 0.0]).pmf(1), 0.5);
    assert!(LightSelection::new(&[]).sample(0.5).is_none());
}

#[test]
fn render_light_textured_area_emitter() {
    // a 2 × 2 rectangle at height 1 facing down, radiance a 2 × 2 checkerboard of uv
    // (0.5 and 4): what a ray sees, and the irradiance below it against a quadrature
    let w = world(&format!(
        r#"{OPEN}<shape type="rectangle"><transform name="to_world"><rotate x="1" angle="180"/><translate z="1"/></transform>
           <emitter type="area"><texture name="radiance" type="checkerboard"><rgb name="color0" value="0.5"/><rgb name="color1" value="4"/>
           <transform name="to_uv"><scale x="2" y="2"/></transform></texture></emitter></shape></scene>"#
    ));
    // rectangle [−1,1]² (uv = ((x+1)/2, (y+1)/2) before the 180° turn about x: y ↦ −y)
    let radiance_at = |x: f64, y: f64| {
        let (u, v) = ((x + 1.0) / 2.0, (-y + 1.0) / 2.0);
        let (fu, fv) = ((2.0 * u).fract(), (2.0 * v).fract());
        if (fu < 0.5) == (fv < 0.5) {
            0.5
        } else {
            4.0
        }
    };
    let path = Method::Path { max_depth: 1, rr_depth: 5, hide_emitters: false };
    for (x, y) in [(0.3, 0.4), (-0.7, 0.2), (0.6, -0.8), (-0.2, -0.3)] {
        let e = probe::radiance(&w, Vec3::new(x as f32, y as f32, 0.0), Vec3::Z, 1, &path, 1).unwrap();
        assert_eq!(e.mean()[0], radiance_at(x, y), "ray to ({x}, {y})");
    }
    // E at p = (0.2, −0.3, 0) facing up: ∫ L cos θ cos θ' / r² dA, with cos θ = cos θ' = 1/r
    let p = (0.2, -0.3);
    let n = 2000;
    let mut q = 0.0;
    for i in 0..n {
        for j in 0..n {
            let (x, y) = (-1.0 + 2.0 * (i as f64 + 0.5) / n as f64, -1.0 + 2.0 * (j as f64 + 0.5) / n as f64);
            let r2 = (x - p.0).powi(2) + (y - p.1).powi(2) + 1.0;
            q += radiance_at(x, y) / (r2 * r2);
        }
    }
    let expected = (q * 4.0 / (n * n) as f64) as f32;
    for s in Strategy::ALL {
        let e = probe::irradiance(&w, Vec3::new(p.0 as f32, p.1 as f32, 0.0), Vec3::Z, 100_000, s, 9).unwrap();
        assert_close(&e, Vec3::splat(expected), s.name());
    }
    // its selection weight uses the texture's mean: π A (0.5 + 4)/2
    let power = w.lights[0].power(&w.light_context(), 1.0);
    assert!((power.x - std::f32::consts::PI * 4.0 * 2.25).abs() < 1e-4, "{power}");
}

#[test]
fn render_light_kinds_and_world_wiring() {
    let w = world(&format!(
        r#"{OPEN}<emitter type="point"><point name="position" x="0" y="0" z="2"/><rgb name="intensity" value="4"/></emitter>
           <emitter type="spot"><transform name="to_world"><lookat origin="0, 0, 3" target="0, 0, 0" up="0, 1, 0"/></transform><rgb name="intensity" value="9"/></emitter>
           <emitter type="directional"><vector name="direction" x="0" y="0" z="-1"/><rgb name="irradiance" value="0.5"/></emitter></scene>"#
    ));
    let kinds: Vec<&str> = w.lights.iter().map(|l| l.kind()).collect();
    assert_eq!(kinds, ["point", "spot", "directional"]);
    assert!(w.lights.iter().all(|l| l.is_delta() && !l.is_environment()));
    assert!(w.environment.is_none() && w.environment_radiance(Vec3::Z) == Vec3::ZERO && w.environment_pdf(Vec3::Z) == 0.0);
    // E = 4/4 + 9/9 + 0.5: exactly for the direction strategies (they add every Dirac
    // light), within 4σ for light / mis (one light drawn by its pmf per sample)
    for s in Strategy::ALL {
        let e = probe::irradiance(&w, Vec3::ZERO, Vec3::Z, 20_000, s, 1).unwrap();
        if matches!(s, Strategy::Light | Strategy::Mis) {
            assert_close(&e, Vec3::splat(2.5), s.name());
        } else {
            assert!((e.mean()[0] - 2.5).abs() < 1e-5, "{}: {:?}", s.name(), e.mean());
        }
    }
    let sum: f32 = (0..3).map(|i| w.light_pmf(i)).sum();
    assert!((sum - 1.0).abs() < 1e-6);
}
