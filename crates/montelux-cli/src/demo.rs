//! `montelux demo`: the lecture's examples, computed by the engine and checked against
//! their closed forms, printed as a short tour.

use std::f64::consts::PI;

use anyhow::Result;
use glam::DVec2;

use montelux::mc::distribution::{Analytic1D, Discrete};
use montelux::mc::estimate::{fmt_sig, Estimate};
use montelux::mc::integrand::FnIntegrand;
use montelux::mc::integrate::{integrate, integrate_points, Integral, Options};
use montelux::mc::quadrature::{quadrature, Rule};
use montelux::mc::rejection::rejection_sample;
use montelux::mc::sequence::PointSetKind;
use montelux::mc::warp;

fn line(label: &str, r: &Integral, truth: f64) {
    let err = r.mean(0) - truth;
    // Below 1e-12 relative, both the error and its bar are rounding: no σ count then.
    let sigmas = if r.std_error(0) > 1e-12 * truth.abs() { format!("({:.1} σ)", err.abs() / r.std_error(0)) } else { "(zero variance)".into() };
    outln!("  {label:<34} {:>13} ± {:<9}  true error {:>10}  {sigmas}", fmt_sig(r.mean(0), 8), fmt_sig(r.std_error(0), 2), fmt_sig(err, 2),);
}

fn opts(method: PointSetKind, n: u64, seed: u64) -> Options {
    Options { method, n, seed, ..Options::default() }
}

pub fn run() -> Result<()> {
    outln!("montelux: Monte Carlo integration, with error bars on every estimate\n");

    outln!("1. The lecture's worked example: ∫₀¹ 5x⁴ dx = 1 from the samples 0.86, 0.41, 0.02, 0.38");
    let samples = [0.86, 0.41, 0.02, 0.38];
    let mut running = Vec::new();
    for k in 1..=samples.len() {
        let mut f = FnIntegrand::new(1, |x: &[f64]| 5.0 * x[0].powi(4));
        running.push(integrate_points(&mut f, &[(0.0, 1.0)], None, &samples[..k])?.mean(0));
    }
    outln!("   running secondary estimates: {}\n", running.iter().map(|v| format!("{v:.2}")).collect::<Vec<_>>().join(", "));

    outln!("2. The error falls as σ/√N (σ² of 5x⁴ is 16/9, so σ/√N = 1.333/√N)");
    for n in [100u64, 10_000, 1_000_000] {
        let mut f = FnIntegrand::new(1, |x: &[f64]| 5.0 * x[0].powi(4));
        let r = integrate(&mut f, &[(0.0, 1.0)], None, &opts(PointSetKind::Independent, n, 1))?;
        line(&format!("N = {n} (σ/√N = {})", fmt_sig(4.0 / 3.0 / (n as f64).sqrt(), 2)), &r, 1.0);
    }
    outln!();

    outln!("3. Importance sampling of ∫₀¹ 5x⁴ dx, N = 10 000: p ∝ f gives zero variance");
    for (label, density) in [
        ("uniform p = 1", None),
        ("p = 2x (closer shape)", Some(Analytic1D::power(1.0)?)),
        ("p = 5x⁴ (p ∝ f)", Some(Analytic1D::power(4.0)?)),
        ("p ∝ (1−x) + x/50 (bad match)", Some(Analytic1D::linear(1.0, 0.02)?)),
    ] {
        let mut f = FnIntegrand::new(1, |x: &[f64]| 5.0 * x[0].powi(4));
        let mut d = density;
        let r = integrate(&mut f, &[(0.0, 1.0)], d.as_mut().map(|d| d as _), &opts(PointSetKind::Independent, 10_000, 2))?;
        line(label, &r, 1.0);
    }
    outln!();

    outln!("4. A smooth 6-D integral ∏(1 + ½cos 2πxᵢ) = 1 at about 2¹⁸ evaluations");
    let smooth = |x: &[f64]| x.iter().map(|&v| 1.0 + 0.5 * (2.0 * PI * v).cos()).product::<f64>();
    for method in [PointSetKind::Independent, PointSetKind::LatinHypercube, PointSetKind::Halton, PointSetKind::Sobol] {
        let mut f = FnIntegrand::new(6, smooth);
        let r = integrate(&mut f, &[(0.0, 1.0); 6], None, &opts(method, 1 << 18, 3))?;
        line(method.name(), &r, 1.0);
    }
    let mut f = FnIntegrand::new(6, smooth);
    let q = quadrature(&mut f, &[(0.0, 1.0); 6], 8, Rule::GaussLegendre)?;
    outln!("  {:<34} {:>13}   ({} evaluations, no error bar)\n", "gauss-legendre 8⁶ (deterministic)", fmt_sig(q.value[0], 8), q.evaluations);

    outln!("5. On the hemisphere: ∫ cos θ dω = π, and the irradiance of a spherical light (L = 1,");
    outln!("   half-angle 30°, overhead) E = π L sin²α = {}", fmt_sig(PI * 0.25, 8));
    let n = 100_000;
    let mut uniform = FnIntegrand::new(2, |u: &[f64]| {
        let w = warp::uniform_hemisphere(DVec2::new(u[0], u[1]));
        w.z / warp::uniform_hemisphere_pdf(w)
    });
    line("∫cos θ dω, uniform hemisphere", &integrate(&mut uniform, &[(0.0, 1.0); 2], None, &opts(PointSetKind::Independent, n, 4))?, PI);
    let mut cosine = FnIntegrand::new(2, |u: &[f64]| {
        let w = warp::cosine_hemisphere(DVec2::new(u[0], u[1]));
        w.z / warp::cosine_hemisphere_pdf(w)
    });
    line("∫cos θ dω, cosine-weighted", &integrate(&mut cosine, &[(0.0, 1.0); 2], None, &opts(PointSetKind::Independent, n, 4))?, PI);
    let cos_alpha = (PI / 6.0).cos();
    let mut hemi = FnIntegrand::new(2, move |u: &[f64]| {
        let w = warp::uniform_hemisphere(DVec2::new(u[0], u[1]));
        if w.z >= cos_alpha {
            w.z / warp::uniform_hemisphere_pdf(w)
        } else {
            0.0
        }
    });
    line("E, uniform hemisphere directions", &integrate(&mut hemi, &[(0.0, 1.0); 2], None, &opts(PointSetKind::Independent, n, 5))?, PI * 0.25);
    let mut cone = FnIntegrand::new(2, move |u: &[f64]| {
        let w = warp::uniform_cone(DVec2::new(u[0], u[1]), cos_alpha);
        w.z / warp::uniform_cone_pdf(w, cos_alpha)
    });
    line("E, directions in the light's cone", &integrate(&mut cone, &[(0.0, 1.0); 2], None, &opts(PointSetKind::Independent, n, 5))?, PI * 0.25);
    outln!();

    outln!("6. Rejection sampling of the unit disk in [−1,1]²: acceptance rate A(f)/A(box) = π/4");
    let mut disk = FnIntegrand::new(2, |x: &[f64]| if x[0] * x[0] + x[1] * x[1] < 1.0 { 1.0 } else { 0.0 });
    let r = rejection_sample(&mut disk, 1.0, &[(-1.0, 1.0); 2], 100_000, 6, None)?;
    outln!(
        "  accepted {} of {} proposals: rate {} ± {} (π/4 = {})\n",
        r.accepted,
        r.proposed,
        fmt_sig(r.acceptance_rate(), 6),
        fmt_sig(r.acceptance_stderr(), 2),
        fmt_sig(PI / 4.0, 6)
    );

    outln!("7. The lecture's average die (faces 2, 3, 3, 4, 4, 5), rolled by inverse CDF 600 000 times");
    let faces = [2.0, 3.0, 3.0, 4.0, 4.0, 5.0];
    let die = Discrete::new(&[1.0; 6])?;
    let mut rng = montelux::mc::Pcg32::new(7, 0);
    let mut e = Estimate::new();
    for _ in 0..600_000 {
        e.add(faces[die.sample(rng.next_f64())]);
    }
    outln!("  mean {} (E = 3.5), variance {} (Var = 11/12 = {})", e, fmt_sig(e.variance(), 5), fmt_sig(11.0 / 12.0, 5));
    Ok(())
}
