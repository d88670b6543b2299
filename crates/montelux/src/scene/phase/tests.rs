//! Tests of the phase functions: normalisation (estimated with its standard error), the
//! sampler's pdf and weight, the sampler against the pdf by the chi-square test, moments of
//! the scattering cosine, and the plugins' parameters.

use std::cell::RefCell;
use std::sync::Arc;

use glam::{Affine3A, DVec2, DVec3, Vec2, Vec3};

use super::blendphase::BlendPhase;
use super::tabphase::TabPhase;
use super::*;
use crate::mc::chi2::{sidak_alpha, test_sphere_sampler};
use crate::mc::{Estimate, Pcg32};
use crate::scene::properties::{Object, Tag, Value};
use crate::scene::volumes::gridvolume::{Filter, GridVolume, Wrap};
use crate::scene::volumes::reader_tests::TestCx;
use crate::scene::volumes::Volume;

/// z for the estimate tests: a correct estimator fails less than once in 10⁵ runs.
const Z: f64 = 4.5;

fn blend(w: f32, p0: Phase, p1: Phase) -> Phase {
    Phase::Blend(Box::new(BlendPhase { weight: Volume::constant(Vec3::splat(w)), phases: [p0, p1] }))
}

/// A blend whose weight varies in x (a 2-voxel grid, 0.1 at x = 0.25 and 0.9 at x = 0.75).
fn varying_blend() -> Phase {
    let g = GridVolume::new([2, 1, 1], 1, vec![0.1, 0.9], Filter::Nearest, Wrap::Clamp, Affine3A::IDENTITY).unwrap();
    Phase::Blend(Box::new(BlendPhase { weight: Volume::Grid(Arc::new(g)), phases: [Phase::Hg { g: 0.6 }, Phase::Rayleigh] }))
}

fn tab() -> Phase {
    Phase::Tabulated(Arc::new(TabPhase::new(vec![0.5, 1.0, 3.0, 0.2, 0.0, 2.0]).unwrap()))
}

/// The phase functions tested, with a name.
fn all() -> Vec<(&'static str, Phase)> {
    vec![
        ("isotropic", Phase::Isotropic),
        ("hg 0.7", Phase::Hg { g: 0.7 }),
        ("hg -0.4", Phase::Hg { g: -0.4 }),
        ("hg 0", Phase::Hg { g: 0.0 }),
        ("hg 0.95", Phase::Hg { g: 0.95 }),
        ("rayleigh", Phase::Rayleigh),
        ("blend 0.3", blend(0.3, Phase::Hg { g: 0.7 }, Phase::Hg { g: -0.4 })),
        ("blend varying", varying_blend()),
        ("tabphase", tab()),
    ]
}

fn wi_tilted() -> Vec3 {
    Vec3::new(0.3, -0.5, 0.8).normalize()
}

#[test]
fn scene_phase_integrates_to_one() {
    let n = 400_000;
    for (name, p) in all() {
        for x in [Vec3::new(0.25, 0.5, 0.5), Vec3::new(0.75, 0.5, 0.5)] {
            let mut rng = Pcg32::new(11, 2);
            let wi = wi_tilted();
            let xs: Vec<f64> = (0..n)
                .map(|_| {
                    let w = crate::mc::warp::uniform_sphere(DVec2::new(rng.next_f64(), rng.next_f64())).as_vec3();
                    4.0 * std::f64::consts::PI * p.eval(x, wi, w) as f64
                })
                .collect();
            let e = Estimate::of(&xs);
            // plus the f32 rounding of p itself (1/(4π) in f32 is 1 − 4·10⁻⁸ of the true value)
            assert!((e.mean() - 1.0).abs() <= Z * e.std_error() + 1e-6, "{name}: ∫p = {} ± {}", e.mean(), e.std_error());
        }
    }
}

#[test]
fn scene_phase_sample_pdf_and_weight() {
    let mut rng = Pcg32::new(5, 9);
    for (name, p) in all() {
        for _ in 0..20_000 {
            let wi = crate::mc::warp::uniform_sphere(DVec2::new(rng.next_f64(), rng.next_f64())).as_vec3();
            let x = Vec3::new(rng.next_f32(), 0.5, 0.5);
            let (u1, u2) = (rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32()));
            let s = p.sample(x, wi, u1, u2).unwrap_or_else(|| panic!("{name}: no sample"));
            assert!((s.wo.length() - 1.0).abs() < 1e-5, "{name}: |wo| = {}", s.wo.length());
            let (pdf, eval) = (p.pdf(x, wi, s.wo), p.eval(x, wi, s.wo));
            assert!((s.pdf - pdf).abs() <= 2e-4 * pdf, "{name}: sample pdf {} vs pdf {pdf}", s.pdf);
            assert!((s.weight - eval / pdf).abs() <= 1e-5, "{name}: weight {} vs eval/pdf {}", s.weight, eval / pdf);
            assert!((eval - pdf).abs() <= 1e-6 * pdf, "{name}: eval = pdf for a normalised phase function");
        }
    }
}

/// Each sampler against its pdf: the chi-square tests of this file, at the Šidák level of
/// all of them.
const CHI2_TESTS: usize = 15;

fn chi2(name: &str, p: &Phase, wi: Vec3, x: Vec3, seed: u64) {
    let rng = RefCell::new(Pcg32::new(seed, 3));
    let r = test_sphere_sampler(
        |u: DVec2| {
            let u1 = rng.borrow_mut().next_f32();
            p.sample(x, wi, u1, u.as_vec2()).map(|s| s.wo.as_dvec3().normalize()).unwrap_or(DVec3::ZERO)
        },
        |w: DVec3| p.pdf(x, wi, w.as_vec3()) as f64,
        (24, 48),
        200_000,
        seed,
    );
    let level = sidak_alpha(0.01, CHI2_TESTS);
    assert!(r.passes(level), "{name} wi={wi}: {r} (level {level:.2e})");
    eprintln!("phase chi-square {name} wi={wi}: {r}");
}

#[test]
fn scene_phase_chi2_isotropic_and_rayleigh() {
    chi2("isotropic", &Phase::Isotropic, wi_tilted(), Vec3::ZERO, 1);
    chi2("rayleigh", &Phase::Rayleigh, wi_tilted(), Vec3::ZERO, 2);
    chi2("rayleigh", &Phase::Rayleigh, Vec3::X, Vec3::ZERO, 3);
}

#[test]
fn scene_phase_chi2_hg() {
    for (i, g) in [0.7f32, -0.4, 0.0, 0.95].into_iter().enumerate() {
        chi2(&format!("hg {g}"), &Phase::Hg { g }, wi_tilted(), Vec3::ZERO, 10 + i as u64);
        if g != 0.0 {
            chi2(&format!("hg {g}"), &Phase::Hg { g }, Vec3::new(0.0, 1.0, 0.0), Vec3::ZERO, 20 + i as u64);
        }
    }
}

#[test]
fn scene_phase_chi2_blend_and_tabulated() {
    let b = blend(0.3, Phase::Hg { g: 0.7 }, Phase::Hg { g: -0.4 });
    chi2("blend 0.3", &b, wi_tilted(), Vec3::ZERO, 30);
    chi2("blend 0.3", &b, -Vec3::Y, Vec3::ZERO, 31);
    // the weight at x: 0.1 there, 0.9 here
    chi2("blend varying", &varying_blend(), wi_tilted(), Vec3::new(0.25, 0.5, 0.5), 32);
    // (seed 33 here gave p = 6.8e-5 with 200 000 samples, and p = 0.52 and 0.68 with the same
    // seed and 2·10⁶ and 4·10⁶: chance, not a bias, which would grow with the sample count)
    chi2("blend varying", &varying_blend(), wi_tilted(), Vec3::new(0.75, 0.5, 0.5), 35);
    chi2("tabphase", &tab(), wi_tilted(), Vec3::ZERO, 34);
}

/// The mean of cos θ = −wi·wo over samples: g for Henyey–Greenstein (forward for g > 0);
/// Rayleigh: E[μ] = 0 and E[μ²] = 2/5.
#[test]
fn scene_phase_hg_mean_cosine_is_g_forward() {
    let n = 200_000;
    let mut rng = Pcg32::new(8, 8);
    let wi = wi_tilted();
    let mut moments = |p: &Phase, power: i32| {
        let xs: Vec<f64> = (0..n)
            .map(|_| {
                let s = p.sample(Vec3::ZERO, wi, rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32())).unwrap();
                (-wi.dot(s.wo) as f64).powi(power)
            })
            .collect();
        Estimate::of(&xs)
    };
    for g in [0.7f32, -0.4, 0.0, 0.95, 1e-5] {
        let e = moments(&Phase::Hg { g }, 1);
        assert!((e.mean() - g as f64).abs() <= Z * e.std_error(), "hg {g}: E[μ] = {} ± {}", e.mean(), e.std_error());
    }
    let e = moments(&Phase::Rayleigh, 1);
    assert!(e.mean().abs() <= Z * e.std_error(), "rayleigh E[μ] = {}", e.mean());
    let e = moments(&Phase::Rayleigh, 2);
    assert!((e.mean() - 0.4).abs() <= Z * e.std_error(), "rayleigh E[μ²] = {}", e.mean());
}

/// hg: the stable form of the inverse CDF is Mitsuba's formula; eval at fixed angles.
#[test]
fn scene_phase_hg_matches_mitsuba_formulas() {
    for g in [0.8f64, 0.3, -0.5, -0.9] {
        for k in 0..=20 {
            let u = k as f64 / 20.0;
            let sqr = (1.0 - g * g) / (1.0 - g + 2.0 * g * u);
            let mitsuba = (1.0 + g * g - sqr * sqr) / (2.0 * g);
            assert!((hg::sample_mu(g as f32, u as f32) as f64 - mitsuba).abs() < 2e-6, "g={g} u={u}");
        }
    }
    // Mitsuba: eval_hg(cos) = (1 − g²)/(4π (1 + g² + 2g cos)^{3/2}), cos = wi·wo
    let (g, c) = (0.8f64, 0.3f64);
    let want = (1.0 - g * g) / (4.0 * std::f64::consts::PI * (1.0 + g * g + 2.0 * g * c).powf(1.5));
    assert!((hg::eval(0.8, 0.3) as f64 - want).abs() < 1e-6 * want);
    // forward (wo = −wi) is the peak for g > 0
    let wi = wi_tilted();
    assert!(Phase::Hg { g: 0.8 }.eval(Vec3::ZERO, wi, -wi) > Phase::Hg { g: 0.8 }.eval(Vec3::ZERO, wi, wi));
    // rayleigh: the inverse CDF solves (3μ + μ³ + 4)/8 = u
    for k in 0..=20 {
        let u = k as f32 / 20.0;
        let mu = rayleigh::sample_mu(u);
        assert!(((3.0 * mu + mu * mu * mu + 4.0) / 8.0 - u).abs() < 1e-5, "u={u} μ={mu}");
    }
}

// ---- parameters ----

fn phase_node(cx: &mut TestCx, plugin: &str, props: Vec<(&str, Value)>) -> usize {
    let props = props.into_iter().map(|(n, v)| cx.prop(n, v)).collect();
    cx.node(Tag::Phase, plugin, props)
}

#[test]
fn scene_phase_parameters() {
    let mut cx = TestCx::new(std::env::temp_dir());
    let n = phase_node(&mut cx, "hg", vec![]);
    assert_eq!(cx.phase(n).unwrap(), Phase::Hg { g: 0.8 });
    let n = phase_node(&mut cx, "hg", vec![("g", Value::Float(-0.3))]);
    assert_eq!(cx.phase(n).unwrap(), Phase::Hg { g: -0.3 });
    for bad in [1.0, -1.0, 1.5] {
        let n = phase_node(&mut cx, "hg", vec![("g", Value::Float(bad))]);
        let line = cx.nodes[n].props[0].loc.line;
        let e = cx.phase(n).unwrap_err().to_string();
        assert!(e.contains("g (the mean cosine) must lie in (−1, 1)") && e.starts_with(&format!("test.xml:{line}:")), "{e}");
    }
    let n = phase_node(&mut cx, "isotropic", vec![("g", Value::Float(0.5))]);
    assert!(cx.phase(n).unwrap_err().to_string().contains("unknown parameter \"g\""));
    let n = phase_node(&mut cx, "rayleigh", vec![]);
    assert_eq!(cx.phase(n).unwrap(), Phase::Rayleigh);

    // blendphase: weight (a number, a volume), two nested phases in order
    let hg = phase_node(&mut cx, "hg", vec![("g", Value::Float(0.5))]);
    let iso = phase_node(&mut cx, "isotropic", vec![]);
    let n = phase_node(&mut cx, "blendphase", vec![("weight", Value::Float(0.3)), ("_arg_0", Value::Object(hg)), ("_arg_1", Value::Object(iso))]);
    match cx.phase(n).unwrap() {
        Phase::Blend(b) => {
            assert_eq!(b.phases, [Phase::Hg { g: 0.5 }, Phase::Isotropic]);
            assert_eq!(b.weight_at(Vec3::ZERO), 0.3);
        }
        other => panic!("{other:?}"),
    }
    let cv = {
        let p = cx.prop("value", Value::Rgb([0.2, 0.5, 0.8]));
        cx.node(Tag::Volume, "constvolume", vec![p])
    };
    let n = phase_node(&mut cx, "blendphase", vec![("_arg_0", Value::Object(hg)), ("weight", Value::Object(cv)), ("_arg_1", Value::Object(iso))]);
    match cx.phase(n).unwrap() {
        Phase::Blend(b) => assert!((b.weight_at(Vec3::ZERO) - 0.5).abs() < 1e-6, "a constant's eval_1 is its channel mean"),
        other => panic!("{other:?}"),
    }
    let n = phase_node(&mut cx, "blendphase", vec![("weight", Value::Float(7.0)), ("_arg_0", Value::Object(hg)), ("_arg_1", Value::Object(iso))]);
    match cx.phase(n).unwrap() {
        Phase::Blend(b) => assert_eq!(b.weight_at(Vec3::ZERO), 1.0, "clamped"),
        other => panic!("{other:?}"),
    }
    let refused = |cx: &mut TestCx, props: Vec<(&str, Value)>, want: &str| {
        let n = phase_node(cx, "blendphase", props);
        let e = cx.phase(n).unwrap_err().to_string();
        assert!(e.contains(want), "{e} (want {want:?})");
    };
    refused(&mut cx, vec![("_arg_0", Value::Object(hg)), ("_arg_1", Value::Object(iso))], "missing required parameter \"weight\"");
    refused(&mut cx, vec![("weight", Value::Float(0.5)), ("_arg_0", Value::Object(hg))], "two nested <phase> elements, got 1");
    refused(
        &mut cx,
        vec![("weight", Value::Float(0.5)), ("_arg_0", Value::Object(hg)), ("_arg_1", Value::Object(iso)), ("_arg_2", Value::Object(iso))],
        "not more",
    );
    let tex = cx.object(Tag::Texture, "bitmap", Object::Texture(0));
    refused(&mut cx, vec![("weight", Value::Float(0.5)), ("_arg_0", Value::Object(hg)), ("_arg_1", Value::Object(tex))], "not <texture type=\"bitmap\">");
    refused(&mut cx, vec![("weight", Value::Object(tex)), ("_arg_0", Value::Object(hg)), ("_arg_1", Value::Object(iso))], "not a texture");
    let bad_hg = phase_node(&mut cx, "hg", vec![("g", Value::Float(2.0))]);
    refused(&mut cx, vec![("weight", Value::Float(0.5)), ("_arg_0", Value::Object(hg)), ("_arg_1", Value::Object(bad_hg))], "must lie in (−1, 1)");

    // tabphase
    let n = phase_node(&mut cx, "tabphase", vec![("values", Value::Str("1, 2 3".into()))]);
    assert!(matches!(cx.phase(n).unwrap(), Phase::Tabulated(_)));
    for (values, want) in [("1", "at least two values"), ("1, -2", "≥ 0"), ("0 0 0", "no probability mass"), ("1, x", "could not parse")] {
        let n = phase_node(&mut cx, "tabphase", vec![("values", Value::Str(values.into()))]);
        let e = cx.phase(n).unwrap_err().to_string();
        assert!(e.contains(want), "{values}: {e}");
    }
    let n = phase_node(&mut cx, "tabphase", vec![]);
    assert!(cx.phase(n).unwrap_err().to_string().contains("missing required parameter \"values\""));
}

/// tabphase of a table that is HG's density at the nodes: close to HG (a check of the
/// orientation: μ = 1 is forward) — and exactly linear in μ between nodes.
#[test]
fn scene_phase_tabphase_orientation_and_interpolation() {
    let t = TabPhase::new(vec![1.0, 3.0]).unwrap();
    // v(μ) = 2 + μ, I = 4: p = (2 + μ)/(8π)
    for mu in [-1.0f32, -0.3, 0.0, 0.5, 1.0] {
        assert!((t.eval(mu) - (2.0 + mu) / (8.0 * std::f32::consts::PI)).abs() < 1e-6);
    }
    let p = Phase::Tabulated(Arc::new(t));
    let wi = wi_tilted();
    assert!(p.eval(Vec3::ZERO, wi, -wi) > p.eval(Vec3::ZERO, wi, wi), "μ = 1 (wo = −wi) holds the larger value");
    // the mean of μ: ∫ μ (2 + μ)/4 dμ = 1/6
    let mut rng = Pcg32::new(4, 4);
    let xs: Vec<f64> = (0..200_000)
        .map(|_| {
            let s = p.sample(Vec3::ZERO, wi, 0.0, Vec2::new(rng.next_f32(), rng.next_f32())).unwrap();
            -wi.dot(s.wo) as f64
        })
        .collect();
    let e = Estimate::of(&xs);
    assert!((e.mean() - 1.0 / 6.0).abs() <= Z * e.std_error(), "E[μ] = {} ± {}", e.mean(), e.std_error());
}
