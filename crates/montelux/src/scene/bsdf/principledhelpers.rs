//! What `principled` and `principledthin` share (Mitsuba 3's `principledhelpers.h`), in
//! the local shading frame:
//!
//! - Schlick's weight w(c) = (1 − clamp(c, 0, 1))⁵ and approximation
//!   F_s(R₀, cos θ, η) = R₀ + (1 − R₀)·w(c), with c = |cos θ| when η_it > 1, else the cosine
//!   of the refracted direction (η_it = η outside, 1/η inside);
//! - R₀(η) = ((η − 1)/(η + 1))²;
//! - the GGX roughnesses (α_x, α_y) = max(10⁻³, r²/a, r²·a), a = √(1 − 0.9·anisotropic)
//!   (isotropic max(10⁻³, r²) when no `anisotropic` is given);
//! - the clearcoat's GTR1 distribution D(m) = (α² − 1)/(π ln α² (1 + (α² − 1) cos² θ_m)),
//!   sampled by cos² θ_m = (1 − α^{2(1−u₂)})/(1 − α²), density D(m) cos θ_m, and its
//!   separable GGX masking G₁(v) = 2/(1 + √(1 + α² tan² θ_v)) at α = 0.25;
//! - the macro/micro compatibility test: wi and wo on the sides of m that reflection
//!   (both on m's side, m oriented towards wi's side of the surface) or refraction implies;
//! - the tinted colour c_tint = base_color/lum (1 where lum = 0), lum the Rec. 709
//!   luminance Mitsuba's RGB variants use.
//!
//! A parameter given as a float 0, or not given, is *off* in Mitsuba (its lobe is not
//! evaluated nor sampled, `get_flag`); `opt_scalar` keeps that as `None`.

use glam::Vec3;

use crate::scene::properties::{scalar, BuildContext, Built};
use crate::scene::spectrum::FloatParam;
use crate::scene::texture::{Scalar, SurfaceContext};

/// Mitsuba's `schlick_weight`: (1 − clamp(c, 0, 1))⁵.
#[inline]
pub fn schlick_weight(cos_i: f32) -> f32 {
    let m = (1.0 - cos_i).clamp(0.0, 1.0);
    let m2 = m * m;
    m2 * m2 * m
}

/// Mitsuba's `calc_schlick` for one channel.
#[inline]
pub fn calc_schlick(r0: f32, cos_theta_i: f32, eta: f32) -> f32 {
    let w = schlick_cos_weight(cos_theta_i, eta);
    w * (1.0 - r0) + r0
}

/// Mitsuba's `calc_schlick` per channel.
#[inline]
pub fn calc_schlick3(r0: Vec3, cos_theta_i: f32, eta: f32) -> Vec3 {
    let w = schlick_cos_weight(cos_theta_i, eta);
    w * (Vec3::ONE - r0) + r0
}

/// The Schlick weight of `calc_schlick`: of |cos θi| from the rarer side, else of cos θt.
#[inline]
fn schlick_cos_weight(cos_theta_i: f32, eta: f32) -> f32 {
    let outside = cos_theta_i >= 0.0;
    let rcp_eta = 1.0 / eta;
    let (eta_it, eta_ti) = if outside { (eta, rcp_eta) } else { (rcp_eta, eta) };
    let cos_theta_t_sqr = 1.0 - (1.0 - cos_theta_i * cos_theta_i) * (eta_ti * eta_ti);
    let cos_theta_t = cos_theta_t_sqr.max(0.0).sqrt();
    if eta_it > 1.0 {
        schlick_weight(cos_theta_i.abs())
    } else {
        schlick_weight(cos_theta_t)
    }
}

/// R₀ = ((η − 1)/(η + 1))².
#[inline]
pub fn schlick_r0_eta(eta: f32) -> f32 {
    let r = (eta - 1.0) / (eta + 1.0);
    r * r
}

/// Mitsuba's `mulsign`: v, negated where s has its sign bit set (the sign bit of s XORed
/// into each component).
#[inline]
pub fn mulsign(v: Vec3, s: f32) -> Vec3 {
    let sign = s.to_bits() & 0x8000_0000;
    Vec3::from_array(v.to_array().map(|c| f32::from_bits(c.to_bits() ^ sign)))
}

/// Mitsuba's `mac_mic_compatibility`.
#[inline]
pub fn mac_mic_compatible(m: Vec3, wi: Vec3, wo: Vec3, cos_theta_i: f32, reflection: bool) -> bool {
    let m = mulsign(m, cos_theta_i);
    if reflection {
        wi.dot(m) > 0.0 && wo.dot(m) > 0.0
    } else {
        wi.dot(m) > 0.0 && wo.dot(-m) > 0.0
    }
}

/// (α_x, α_y) of the GGX lobes (`calc_dist_params`).
#[inline]
pub fn dist_params(anisotropic: f32, roughness: f32, has_anisotropic: bool) -> (f32, f32) {
    let r2 = roughness * roughness;
    if !has_anisotropic {
        let a = r2.max(0.001);
        return (a, a);
    }
    let aspect = (1.0 - 0.9 * anisotropic).sqrt();
    ((r2 / aspect).max(0.001), (r2 * aspect).max(0.001))
}

/// Luminance of linear sRGB (Mitsuba's `luminance` in its RGB variants).
#[inline]
pub fn luminance(c: Vec3) -> f32 {
    c.x * 0.212671 + c.y * 0.715160 + c.z * 0.072169
}

/// c_tint = c/lum (1 where lum ≤ 0).
#[inline]
pub fn tint(c: Vec3, lum: f32) -> Vec3 {
    if lum > 0.0 {
        c / lum
    } else {
        Vec3::ONE
    }
}

/// a·(1 − t) + b·t (Drjit's `lerp(a, b, t)`).
#[inline]
pub fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a * (1.0 - t) + b * t
}

/// The clearcoat's GTR1 distribution of roughness α.
#[derive(Clone, Copy, Debug)]
pub struct Gtr1 {
    pub alpha: f32,
}

impl Gtr1 {
    #[inline]
    pub fn d(&self, m: Vec3) -> f32 {
        let (c2, a2) = (m.z * m.z, self.alpha * self.alpha);
        let r = (a2 - 1.0) / (std::f32::consts::PI * a2.ln() * (1.0 + (a2 - 1.0) * c2));
        if r * m.z > 1e-20 {
            r
        } else {
            0.0
        }
    }

    /// Density of `sample` (per solid angle of m).
    #[inline]
    pub fn pdf(&self, m: Vec3) -> f32 {
        if m.z < 0.0 {
            0.0
        } else {
            m.z * self.d(m)
        }
    }

    #[inline]
    pub fn sample(&self, u: glam::Vec2) -> Vec3 {
        let (sin_phi, cos_phi) = (std::f32::consts::TAU * u.x).sin_cos();
        let a2 = self.alpha * self.alpha;
        let cos2 = (1.0 - a2.powf(1.0 - u.y)) / (1.0 - a2);
        let sin_theta = (1.0 - cos2).max(0.0).sqrt();
        let cos_theta = cos2.max(0.0).sqrt();
        Vec3::new(cos_phi * sin_theta, sin_phi * sin_theta, cos_theta)
    }
}

/// Mitsuba's `smith_ggx1` (the clearcoat's masking).
#[inline]
pub fn smith_ggx1(v: Vec3, wh: Vec3, alpha: f32) -> f32 {
    if v.dot(wh) * v.z <= 0.0 {
        return 0.0;
    }
    if v.z == 1.0 {
        return 1.0;
    }
    let c = v.z.abs();
    let c2 = c * c;
    let tan2 = (1.0 - c2) / c2;
    2.0 / (1.0 + (1.0 + alpha * alpha * tan2).sqrt())
}

/// A float parameter that may be off (`None`: absent or the float 0, Mitsuba's `get_flag`).
pub fn opt_scalar(cx: &dyn BuildContext, f: &FloatParam, what: &str) -> Built<Option<Scalar>> {
    match f {
        FloatParam::Value(v) if *v == 0.0 => Ok(None),
        _ => scalar(cx, f, what, true).map(Some),
    }
}

/// The value of a parameter that may be off (0 when off).
#[inline]
pub fn at_or_zero(s: &Option<Scalar>, ctx: &SurfaceContext) -> f32 {
    s.as_ref().map_or(0.0, |s| s.at(ctx))
}

/// The diffuse lobe's factor: (f_diff + f_retro), or its lerp towards the fake subsurface
/// term by `flatness` (where `flatness` is on). Fo, Fi: Schlick weights of |cos θo|, |cos θi|;
/// Rr = 2·roughness·cos² θd.
#[inline]
pub fn diffuse_factor(cos_i: f32, cos_o: f32, cos_d: f32, roughness: f32, flatness: Option<f32>) -> f32 {
    let (fo, fi) = (schlick_weight(cos_o.abs()), schlick_weight(cos_i.abs()));
    let f_diff = (1.0 - 0.5 * fi) * (1.0 - 0.5 * fo);
    let rr = 2.0 * roughness * cos_d * cos_d;
    let f_retro = rr * (fo + fi + fo * fi * (rr - 1.0));
    match flatness {
        Some(flatness) => {
            let fss90 = rr / 2.0;
            let fss = lerp(1.0, fss90, fo) * lerp(1.0, fss90, fi);
            let f_ss = 1.25 * (fss * (1.0 / (cos_o.abs() + cos_i.abs()) - 0.5) + 0.5);
            lerp(f_diff + f_retro, f_ss, flatness)
        }
        None => f_diff + f_retro,
    }
}

/// The sheen colour factor: lerp(1, c_tint, sheen_tint) where `sheen_tint` is on, else 1.
#[inline]
pub fn sheen_colour(base_color: Vec3, sheen_tint: Option<f32>) -> Vec3 {
    match sheen_tint {
        Some(t) => {
            let c = tint(base_color, luminance(base_color));
            Vec3::ONE * (1.0 - t) + c * t
        }
        None => Vec3::ONE,
    }
}

/// The tests' harness of both principled BSDFs: the chi-square of a sampler against its pdf
/// on the whole sphere, the sample weight, and the white furnace.
#[cfg(test)]
pub mod test_support {
    use std::cell::RefCell;
    use std::collections::HashMap;

    use glam::{DVec2, DVec3, Vec2, Vec3};

    use crate::mc::chi2::{test_sphere_sampler, Chi2Result};
    use crate::mc::estimate::Estimate;
    use crate::mc::rng::Pcg32;

    /// The direction at (θ, φ) in degrees.
    pub fn dir(theta_deg: f32, phi_deg: f32) -> Vec3 {
        let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
        Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos())
    }

    /// Chi-square of `sample(u1, u2)` (u1 from a second generator; `None` to the overflow
    /// cell, expected N(1 − ∫pdf)) against `pdf` over the whole sphere, for wi in the
    /// xz-plane. As roughdielectric.rs's test does: the sphere is rotated by
    /// R(x, y, z) = (x, z, −y) so that the plane of incidence (both lobes' peaks) lies on
    /// the chart's equator and the horizon on the cell edges φ = 0, π; a cell where the pdf
    /// has a support edge (the horizon's cut-offs, the macro/micro-surface tests) is
    /// integrated adaptively and its nodes return that cell mean.
    pub fn chi2_sphere(sample: impl Fn(f32, Vec2) -> Option<Vec3>, pdf: impl Fn(Vec3) -> f32, res: (usize, usize), n: usize, seed: u64) -> Chi2Result {
        let rot = |w: DVec3| DVec3::new(w.x, w.z, -w.y);
        let unrot = |v: DVec3| DVec3::new(v.x, -v.z, v.y);
        let rng = RefCell::new(Pcg32::new(seed, 77));
        let pdf_chart = |z: f64, phi: f64| {
            let r = (1.0 - z * z).max(0.0).sqrt();
            pdf(unrot(DVec3::new(r * phi.cos(), r * phi.sin(), z)).as_vec3()) as f64
        };
        let tau = std::f64::consts::TAU;
        let (dz, dphi) = (2.0 / res.0 as f64, tau / res.1 as f64);
        let cells: RefCell<HashMap<(usize, usize), Option<f64>>> = RefCell::new(HashMap::new());
        let cell_value = |i: usize, j: usize| -> Option<f64> {
            let (z0, phi0) = (-1.0 + i as f64 * dz, j as f64 * dphi);
            let mut probes = (0..25).map(|k| (((k % 5) as f64 + 0.5) / 5.0, ((k / 5) as f64 + 0.5) / 5.0)).collect::<Vec<_>>();
            for k in 0..=8 {
                let t = (1e-3 + k as f64 / 8.0).min(1.0 - 1e-3);
                probes.extend([(t, 1e-3), (t, 1.0 - 1e-3), (1e-3, t), (1.0 - 1e-3, t)]);
            }
            let nonzero = probes.iter().filter(|&&(a, c)| pdf_chart(z0 + a * dz, phi0 + c * dphi) > 0.0).count();
            (nonzero > 0 && nonzero < probes.len())
                .then(|| crate::scene::bsdf::roughdielectric::tests::adaptive_integral(&pdf_chart, (z0, z0 + dz), (phi0, phi0 + dphi), 0) / (dz * dphi))
        };
        test_sphere_sampler(
            |u: DVec2| {
                let u1 = rng.borrow_mut().next_f32();
                match sample(u1, u.as_vec2()) {
                    Some(wo) => rot(wo.as_dvec3().normalize()),
                    None => DVec3::ZERO,
                }
            },
            |v: DVec3| {
                let mut phi = v.y.atan2(v.x);
                if phi < 0.0 {
                    phi += tau;
                }
                let i = (((v.z + 1.0) / dz) as usize).min(res.0 - 1);
                let j = ((phi / dphi) as usize).min(res.1 - 1);
                let cached = *cells.borrow_mut().entry((i, j)).or_insert_with(|| cell_value(i, j));
                cached.unwrap_or_else(|| pdf_chart(v.z, phi))
            },
            res,
            n,
            seed,
        )
    }

    /// A sampled direction with its pdf and weight, to compare with `pdf` and `eval`.
    pub struct Drawn {
        pub wo: Vec3,
        pub pdf: f32,
        pub weight: Vec3,
    }

    /// For `n` draws: the weight is eval/pdf and the pdf is `pdf(wo)` (relative 10⁻⁴);
    /// returns how many draws succeeded.
    pub fn check_weights(sample: impl Fn(f32, Vec2) -> Option<Drawn>, eval: impl Fn(Vec3) -> Vec3, pdf: impl Fn(Vec3) -> f32, n: usize, seed: u64) -> usize {
        let mut rng = Pcg32::new(seed, 3);
        let mut ok = 0;
        for _ in 0..n {
            let (u1, u2) = (rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32()));
            let Some(s) = sample(u1, u2) else { continue };
            let p = pdf(s.wo);
            assert!((s.pdf - p).abs() <= 1e-4 * p.abs(), "pdf {} vs {p} at {:?}", s.pdf, s.wo);
            let want = eval(s.wo) / p;
            let tol = 1e-4 * want.abs().max_element().max(1e-6);
            assert!(
                (s.weight - want).abs().max_element() <= tol,
                "weight {:?} vs eval/pdf {want:?} at {:?} (pdf {p}, sampled pdf {}, u = {u1}, {u2:?})",
                s.weight,
                s.wo,
                s.pdf
            );
            assert!(s.weight.is_finite() && s.weight.min_element() >= 0.0, "{:?}", s.weight);
            ok += 1;
        }
        ok
    }

    /// The white furnace: the mean over `n` draws of the sampled weight's largest channel
    /// (failed draws count 0), with its standard error.
    pub fn albedo(sample: impl Fn(f32, Vec2) -> Option<Vec3>, n: usize, seed: u64) -> Estimate {
        let mut rng = Pcg32::new(seed, 5);
        let mut e = Estimate::default();
        for _ in 0..n {
            let (u1, u2) = (rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32()));
            e.add(sample(u1, u2).map_or(0.0, |w| w.max_element() as f64));
        }
        e
    }
}
