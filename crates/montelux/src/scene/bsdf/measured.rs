//! Measured BRDF (Mitsuba 3's `measured`): the RGL database's `.bsdf` files (Dupuy & Jakob
//! 2018, "An adaptive parameterization for efficient material acquisition and rendering"),
//! one-sided glossy reflection, RGB files only (as Mitsuba's RGB variants; a spectral file
//! is refused, as there).
//!
//! The file (a tensor file, input/tensor_file.rs) holds, over the incident elevations θ_i
//! (`theta_i`) and azimuths φ_i (`phi_i`): the NDF D and projected area σ (2-D, `ndf`,
//! `sigma`), the visible-normal density (`vndf`, [φ_i][θ_i][h][w]), a luminance map on the
//! VNDF's sample space (`luminance`), the reflectance in RGB on that space (`rgb`,
//! [φ_i][θ_i][3][h][w]) and a flag (`jacobian`). Every 2-D table is the bilinear
//! interpolant of mc/marginal2d.rs, blended linearly in (φ_i, θ_i) (channels: a third
//! parameter with values 0, 1, 2). Spherical coordinates map to [0,1]² by
//! u_θ = √(2θ/π), u_φ = (φ + π)/2π (θ by elevation(d) = 2 asin(|d − z|/2), φ = atan2(y, x)).
//!
//! With h = (wi + wo)/|wi + wo|, u_h = (u_θ(θ_h), u_φ(φ_h − φ_i if isotropic, else φ_h))
//! wrapped to [0, 1), and s = VNDF⁻¹(u_h; φ_i, θ_i) (the VNDF warp's inverse):
//!   f·cos θo = RGB(s; φ_i, θ_i) · [D(u_h) / (4 σ(u_wi))]   (the bracket if `jacobian`)
//!   pdf = VNDF(u_h) · L(s) / (max(2π² u_θ sin θ_h, 10⁻⁶) · 4 (wi·h)),
//! (2π² u_θ sin θ = dω/du² of the chart, 4 wi·h the reflection's Jacobian). Sampling: s from
//! the luminance warp L (u swapped, as Mitsuba), h = VNDF(s), wo = reflect(wi, h), weight =
//! RGB(s)·[…]/pdf. Anisotropic files (more than 2 φ_i) cover 2π/r of azimuth (r = 2 or 4,
//! `reduction`); wi and wo are mirrored into the measured quadrant(s) by the signs of wi.
//! Isotropic files: Mitsuba leaves its `m_reduction` unset; 3.9.1 behaves as r = 2 (checked
//! on its samples), which for isotropic data only turns wi = ẑ's φi from 0 into π.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `filename` | string | (required) | the RGL `.bsdf` file (RGB version) |

use std::f32::consts::{FRAC_PI_2, PI, TAU};
use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::types::{surface_bsdf, BsdfSample};
use crate::input::excerpt;
use crate::input::tensor_file::{DType, TensorFile};
use crate::mc::marginal2d::Marginal2D;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Built, Properties};
use crate::scene::texture::SurfaceContext;

/// The tables of one file.
#[derive(Debug, PartialEq)]
pub struct MeasuredData {
    /// The file's `description`.
    pub description: String,
    ndf: Marginal2D,
    sigma: Marginal2D,
    vndf: Marginal2D,
    luminance: Marginal2D,
    rgb: Marginal2D,
    pub isotropic: bool,
    pub jacobian: bool,
    /// 2π over the measured azimuth range (anisotropic files), 2 for isotropic ones.
    pub reduction: i32,
}

/// The measured BRDF (see the module comment).
#[derive(Clone, Debug, PartialEq)]
pub struct Measured {
    pub data: Arc<MeasuredData>,
}

/// Dr.Jit's `mulsign_neg`: a, negated unless b has its sign bit set.
#[inline]
fn mulsign_neg(a: f32, b: f32) -> f32 {
    f32::from_bits(a.to_bits() ^ (!b.to_bits() & 0x8000_0000))
}

/// Dr.Jit's atan2, which ignores the sign of a zero: atan2(±0, ±0) = 0, atan2(±0, x < 0) = π
/// (IEEE: ±π, ±0). It matters at wi = ẑ, which the half-turn reduction maps to (−0, −0).
#[inline]
fn atan2(y: f32, x: f32) -> f32 {
    if y == 0.0 {
        if x < 0.0 {
            PI
        } else {
            0.0
        }
    } else {
        y.atan2(x)
    }
}

#[inline]
fn safe_asin(x: f32) -> f32 {
    x.clamp(-1.0, 1.0).asin()
}

/// θ of a unit vector, stable near the pole: 2 asin(|d − z|/2).
#[inline]
fn elevation(d: Vec3) -> f32 {
    let dist = (d.x * d.x + d.y * d.y + (d.z - 1.0) * (d.z - 1.0)).sqrt();
    2.0 * safe_asin(0.5 * dist)
}

#[inline]
fn u2theta(u: f32) -> f32 {
    u * u * FRAC_PI_2
}

#[inline]
fn u2phi(u: f32) -> f32 {
    (2.0 * u - 1.0) * PI
}

#[inline]
fn theta2u(theta: f32) -> f32 {
    (theta * (2.0 / PI)).sqrt()
}

#[inline]
fn phi2u(phi: f32) -> f32 {
    (phi + PI) * (1.0 / TAU)
}

impl MeasuredData {
    /// Build the tables from a parsed tensor file. Errors name the file and the field.
    pub fn from_tensor_file(tf: &TensorFile) -> Result<MeasuredData, String> {
        let label = &tf.label;
        let bad = |m: String| format!("{label}: invalid measured BSDF file: {m}");
        if tf.has_field("wavelengths") {
            return Err(format!(
                "{label}: a spectral measurement (field \"wavelengths\"): montelux renders in RGB, as Mitsuba's RGB variants, which need the RGB version of the file"
            ));
        }
        let field = |name: &str, dtype: DType, rank: usize| -> Result<Vec<u64>, String> {
            let f = tf.field(name)?;
            if f.dtype != dtype || f.shape.len() != rank {
                return Err(bad(format!("field \"{name}\" is {} of rank {}, expected {} of rank {rank}", f.dtype.name(), f.shape.len(), dtype.name())));
            }
            Ok(f.shape.clone())
        };
        let theta_i = field("theta_i", DType::F32, 1)?;
        let phi_i = field("phi_i", DType::F32, 1)?;
        let ndf = field("ndf", DType::F32, 2)?;
        let sigma = field("sigma", DType::F32, 2)?;
        let vndf = field("vndf", DType::F32, 4)?;
        let luminance = field("luminance", DType::F32, 4)?;
        let rgb = field("rgb", DType::F32, 5)?;
        field("description", DType::U8, 1)?;
        let jacobian = field("jacobian", DType::U8, 1)?;
        let (n_phi, n_theta) = (phi_i[0], theta_i[0]);
        let check = |ok: bool, what: &str| if ok { Ok(()) } else { Err(bad(what.to_string())) };
        check(vndf[0] == n_phi && vndf[1] == n_theta, "vndf's shape does not start with [phi_i, theta_i]")?;
        check(luminance[0] == n_phi && luminance[1] == n_theta, "luminance's shape does not start with [phi_i, theta_i]")?;
        check(luminance[2] == luminance[3], "luminance is not square")?;
        check(rgb[0] == n_phi && rgb[1] == n_theta && rgb[2] == 3, "rgb's shape does not start with [phi_i, theta_i, 3]")?;
        check(rgb[3] == rgb[4], "rgb is not square")?;
        check(luminance[2] == rgb[3] && luminance[3] == rgb[4], "luminance and rgb differ in resolution")?;
        check(jacobian[0] == 1, "jacobian must hold one value")?;
        let jacobian = tf.u8s("jacobian")?[0] != 0;
        let description = String::from_utf8_lossy(tf.u8s("description")?).into_owned();
        let (thetas, phis) = (tf.f32s("theta_i")?, tf.f32s("phi_i")?);
        let isotropic = n_phi <= 2;
        // Mitsuba leaves m_reduction unset for isotropic files; 3.9.1 behaves as 2 (a
        // half-turn, a no-op on isotropic data but for wi = ẑ, whose φi becomes π)
        let mut reduction = 2;
        if !isotropic {
            let span = phis[phis.len() - 1] - phis[0];
            let r = (TAU / span).round();
            if !(r.is_finite() && (1.0..=64.0).contains(&r)) {
                return Err(bad(format!("phi_i spans {span} rad, not a fraction of 2π")));
            }
            reduction = r as i32;
        }
        let size = |s: &[u64], what: &str| -> Result<[usize; 2], String> {
            let (w, h) = (s[s.len() - 1], s[s.len() - 2]);
            if w > u32::MAX as u64 || h > u32::MAX as u64 {
                return Err(bad(format!("{what} is too large")));
            }
            Ok([w as usize, h as usize])
        };
        let warp = |name: &str, shape: &[u64], params: Vec<Vec<f32>>, normalize: bool, sampling: bool| {
            let data = tf.f32s(name)?;
            Marginal2D::new(&data, size(shape, name)?, params, normalize, sampling).map_err(|e| bad(format!("field \"{name}\": {e}")))
        };
        let angles = vec![phis.clone(), thetas.clone()];
        Ok(MeasuredData {
            description,
            ndf: warp("ndf", &ndf, vec![], false, false)?,
            sigma: warp("sigma", &sigma, vec![], false, false)?,
            vndf: warp("vndf", &vndf, angles.clone(), true, true)?,
            luminance: warp("luminance", &luminance, angles, true, true)?,
            rgb: warp("rgb", &rgb, vec![phis, thetas, vec![0.0, 1.0, 2.0]], false, false)?,
            isotropic,
            jacobian,
            reduction,
        })
    }

    /// The RGB value at the VNDF sample `s` for (φ_i, θ_i), times D/(4σ) if `jacobian`.
    #[inline]
    fn spectrum(&self, s: [f32; 2], phi_i: f32, theta_i: f32, u_m: [f32; 2], u_wi: [f32; 2]) -> Vec3 {
        let mut v = Vec3::from_array([0.0, 1.0, 2.0].map(|c| self.rgb.eval(s, &[phi_i, theta_i, c])));
        if self.jacobian {
            v *= self.ndf.eval(u_m, &[]) / (4.0 * self.sigma.eval(u_wi, &[]));
        }
        v
    }

    /// Mirror (wi, wo) into the measured azimuths (anisotropic files).
    #[inline]
    fn reduce(&self, wi: &mut Vec3, wo: &mut Vec3) {
        if self.reduction >= 2 {
            let sy = wi.y;
            let sx = if self.reduction == 4 { wi.x } else { sy };
            wi.x = mulsign_neg(wi.x, sx);
            wi.y = mulsign_neg(wi.y, sy);
            wo.x = mulsign_neg(wo.x, sx);
            wo.y = mulsign_neg(wo.y, sy);
        }
    }

    /// (θ_i, φ_i, u_wi, u_m, h) for a pair of reduced directions.
    #[inline]
    fn coordinates(&self, wi: Vec3, wo: Vec3) -> (f32, f32, [f32; 2], [f32; 2], Vec3) {
        let m = (wo + wi).normalize();
        let (theta_i, phi_i) = (elevation(wi), atan2(wi.y, wi.x));
        let (theta_m, phi_m) = (elevation(m), atan2(m.y, m.x));
        let u_wi = [theta2u(theta_i), phi2u(phi_i)];
        let mut u_m = [theta2u(theta_m), phi2u(if self.isotropic { phi_m - phi_i } else { phi_m })];
        u_m[1] -= u_m[1].floor();
        (theta_i, phi_i, u_wi, u_m, m)
    }
}

impl Measured {
    /// Glossy reflection.
    pub fn is_smooth(&self) -> bool {
        true
    }

    /// f·cos θo.
    pub fn eval(&self, _ctx: &SurfaceContext, wi: Vec3, wo: Vec3) -> Vec3 {
        if !(wi.z > 0.0 && wo.z > 0.0) {
            return Vec3::ZERO;
        }
        let d = &*self.data;
        let (mut wi, mut wo) = (wi, wo);
        d.reduce(&mut wi, &mut wo);
        let (theta_i, phi_i, u_wi, u_m, _) = d.coordinates(wi, wo);
        let (s, _) = d.vndf.invert(u_m, &[phi_i, theta_i]);
        let v = d.spectrum(s, phi_i, theta_i, u_m, u_wi);
        if v.is_finite() {
            v
        } else {
            Vec3::ZERO
        }
    }

    /// Solid-angle density of `sample`.
    pub fn pdf(&self, _ctx: &SurfaceContext, wi: Vec3, wo: Vec3) -> f32 {
        if !(wi.z > 0.0 && wo.z > 0.0) {
            return 0.0;
        }
        let d = &*self.data;
        let (mut wi, mut wo) = (wi, wo);
        d.reduce(&mut wi, &mut wo);
        let (theta_i, phi_i, _, u_m, m) = d.coordinates(wi, wo);
        let params = [phi_i, theta_i];
        let (s, vndf_pdf) = d.vndf.invert(u_m, &params);
        let lum = d.luminance.eval(s, &params);
        // Mitsuba's Frame::sin_theta: √(x² + y²), accurate near the pole (1 − z² is not)
        let sin_theta_m = (m.x * m.x + m.y * m.y).sqrt();
        let jacobian = (2.0 * PI * PI * u_m[0] * sin_theta_m).max(1e-6) * 4.0 * wi.dot(m);
        let pdf = vndf_pdf * lum / jacobian;
        if pdf.is_finite() && pdf > 0.0 {
            pdf
        } else {
            0.0
        }
    }

    /// s from the luminance map, h from the VNDF, wo = reflect(wi, h); u1 unused.
    pub fn sample(&self, _ctx: &SurfaceContext, wi: Vec3, _u1: f32, u2: Vec2) -> Option<BsdfSample> {
        if wi.z.is_nan() || wi.z <= 0.0 {
            return None;
        }
        let d = &*self.data;
        let (mut sx, mut sy) = (-1.0f32, -1.0f32);
        let mut wi = wi;
        if d.reduction >= 2 {
            sy = wi.y;
            sx = if d.reduction == 4 { wi.x } else { sy };
            wi.x = mulsign_neg(wi.x, sx);
            wi.y = mulsign_neg(wi.y, sy);
        }
        let (theta_i, phi_i) = (elevation(wi), atan2(wi.y, wi.x));
        let params = [phi_i, theta_i];
        let u_wi = [theta2u(theta_i), phi2u(phi_i)];
        let (s, lum_pdf) = d.luminance.sample([u2.y, u2.x], &params);
        let (u_m, ndf_pdf) = d.vndf.sample(s, &params);
        let mut phi_m = u2phi(u_m[1]);
        let theta_m = u2theta(u_m[0]);
        if d.isotropic {
            phi_m += phi_i;
        }
        let (sin_phi, cos_phi) = phi_m.sin_cos();
        let (sin_theta, cos_theta) = theta_m.sin_cos();
        let m = Vec3::new(cos_phi * sin_theta, sin_phi * sin_theta, cos_theta);
        let jacobian = (2.0 * PI * PI * u_m[0] * sin_theta).max(1e-6) * 4.0 * wi.dot(m);
        let mut wo = m * (2.0 * m.dot(wi)) - wi;
        let pdf = ndf_pdf * lum_pdf / jacobian;
        let spec = d.spectrum(s, phi_i, theta_i, u_m, u_wi);
        wo.x = mulsign_neg(wo.x, sx);
        wo.y = mulsign_neg(wo.y, sy);
        if !(wo.z > 0.0 && pdf > 0.0 && pdf.is_finite()) {
            return None;
        }
        let weight = spec / pdf;
        if !weight.is_finite() {
            return None;
        }
        Some(BsdfSample { wo, pdf, weight, delta: false, eta: 1.0 })
    }
}

surface_bsdf!(Measured);

/// The `measured` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<Box<Measured>>> {
    let (path, name) = cx.resolve_file(props, "filename")?;
    let loc = props.get("filename").map(|p| p.loc.clone()).unwrap_or_else(|| props.loc.clone());
    let fail = |msg: String| loc.err(format!("filename {}: {msg}", excerpt(&name)));
    let tf = TensorFile::read(&path).map_err(fail)?;
    let data = MeasuredData::from_tensor_file(&tf).map_err(fail)?;
    Ok(Ok(Box::new(Measured { data: Arc::new(data) })))
}

#[cfg(test)]
mod tests {
    use std::cell::RefCell;
    use std::path::PathBuf;

    use glam::{DVec2, DVec3};

    use super::*;
    use crate::input::tensor_file::write_tensor_file;
    use crate::mc::chi2::{sidak_alpha, test_sphere_sampler};
    use crate::mc::rng::Pcg32;
    use crate::scene::bsdf::cosine::cosine_hemisphere;

    const CTX: SurfaceContext<'static> = SurfaceContext::new(Vec2::new(0.3, 0.7), &[]);
    const ANGLES: [f32; 4] = [0.0, 30.0, 60.0, 85.0];
    /// The synthetic file's analytic model (scripts/make_references.py, `measured_bsdf`).
    const ALPHA: f64 = 0.3;
    const F0: [f64; 3] = [0.95, 0.64, 0.54];

    fn asset() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/validation/assets/ggx_copper.bsdf")
    }

    fn copper() -> Measured {
        let tf = TensorFile::read(&asset()).unwrap();
        Measured { data: Arc::new(MeasuredData::from_tensor_file(&tf).unwrap()) }
    }

    fn dir(theta_deg: f32, phi_deg: f32) -> Vec3 {
        let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
        Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos())
    }

    /// The analytic GGX conductor the file tabulates: F(wi·h) D(h) G₁(wi) G₁(wo)/(4 cos θi).
    fn analytic(wi: DVec3, wo: DVec3) -> DVec3 {
        let h = (wi + wo).normalize();
        let c2 = h.z * h.z;
        let a2 = ALPHA * ALPHA;
        let d = a2 / (std::f64::consts::PI * (c2 * (a2 - 1.0) + 1.0).powi(2));
        let g1 = |c: f64| 2.0 / (1.0 + (1.0 + a2 * (1.0 - c * c) / (c * c)).sqrt());
        let f = DVec3::from(F0) + (DVec3::ONE - DVec3::from(F0)) * (1.0 - h.dot(wi)).powi(5);
        f * (d * g1(wi.z) * g1(wo.z) / (4.0 * wi.z))
    }

    #[test]
    fn measured_loads_the_synthetic_rgl_file() {
        let m = copper();
        assert!(m.data.isotropic && m.data.jacobian && m.data.reduction == 2);
        assert!(m.data.description.starts_with("synthetic GGX copper"), "{}", m.data.description);
        // it reproduces the analytic model it tabulates within a few per cent off the
        // grazing and pole regions (a 24×24 bilinear table of the lobe)
        let mut worst = 0.0f64;
        for (ti, to, po) in [(0.0, 30.0, 180.0), (30.0, 30.0, 170.0), (45.0, 40.0, 180.0), (20.0, 10.0, 0.0), (30.0, 50.0, 90.0), (60.0, 55.0, 200.0)] {
            let (wi, wo) = (dir(ti, 0.0), dir(to, po));
            let ours = m.eval(&CTX, wi, wo).as_dvec3();
            let truth = analytic(wi.as_dvec3(), wo.as_dvec3());
            let rel = ((ours - truth) / truth).abs().max_element();
            worst = worst.max(rel);
            assert!(rel < 0.04, "θi {ti} θo {to} φo {po}: {ours} vs analytic {truth}");
        }
        eprintln!("measured: synthetic table vs analytic GGX: largest relative deviation {worst:.3}");
    }

    /// Chi-square tests in this module.
    /// The copper file at 2 azimuths per elevation, and the two anisotropic files at 2
    /// incident directions each (in mirrored quadrants).
    const N_CHI2: usize = 2 * ANGLES.len() + 4;

    #[test]
    fn measured_chi2() {
        let level = sidak_alpha(0.01, N_CHI2);
        let chi2 = |m: &Measured, theta: f32, phi: f32, samples: usize, seed: u64| {
            let wi = dir(theta, phi);
            let rng = RefCell::new(Pcg32::new(10 + seed, seed));
            let r = test_sphere_sampler(
                |u: DVec2| {
                    let u1 = rng.borrow_mut().next_f32();
                    m.sample(&CTX, wi, u1, u.as_vec2()).map_or(DVec3::ZERO, |s| s.wo.as_dvec3())
                },
                |w: DVec3| m.pdf(&CTX, wi, w.as_vec3()) as f64,
                (60, 120),
                samples,
                seed,
            );
            let kind = if m.data.isotropic { "isotropic".to_string() } else { format!("reduction {}", m.data.reduction) };
            eprintln!("measured chi2 ({kind}) θi = {theta}° φi = {phi}°: {r}");
            assert!(r.passes(level), "{kind} θi = {theta}° φi = {phi}°: {r}");
        };
        let m = copper();
        for (k, &theta) in ANGLES.iter().enumerate() {
            for (j, phi) in [0.0f32, 123.0].into_iter().enumerate() {
                chi2(&m, theta, phi, 300_000, (2 * k + j) as u64 + 1);
            }
        }
        // at incident directions on the files' nodes (θ_i 0.6 and 0.9 rad, φ_i mirrored onto
        // a node), so the VNDF used is one node's, whose support is the visible normals
        for (k, reduction) in [2, 4].into_iter().enumerate() {
            let m = anisotropic_file(reduction, true);
            let phi = if reduction == 2 { 90.0 } else { 135.0 };
            for (j, (theta, phi)) in [(0.6f32.to_degrees(), phi), (0.9f32.to_degrees(), -phi)].into_iter().enumerate() {
                chi2(&m, theta, phi, 200_000, 100 + (2 * k + j) as u64);
            }
        }
    }

    #[test]
    fn measured_eval_pdf_sample_consistent() {
        let m = copper();
        let mut rng = Pcg32::new(3, 4);
        let (mut worst_pdf, mut worst_w, mut n) = (0.0f32, 0.0f32, 0);
        for &theta in &ANGLES {
            let wi = dir(theta, 200.0);
            for _ in 0..2000 {
                let Some(s) = m.sample(&CTX, wi, rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32())) else {
                    continue;
                };
                n += 1;
                assert!(!s.delta && s.eta == 1.0 && s.wo.z > 0.0);
                // sample() reads the tables at the luminance warp's point, eval/pdf at its
                // image through the VNDF warp's inverse: equal up to f32 rounding
                let pdf = m.pdf(&CTX, wi, s.wo);
                worst_pdf = worst_pdf.max((s.pdf - pdf).abs() / pdf);
                let w = m.eval(&CTX, wi, s.wo) / pdf;
                worst_w = worst_w.max((w - s.weight).abs().max_element() / w.max_element().max(1e-3));
            }
        }
        eprintln!("measured: {n} samples; weight vs eval/pdf ≤ {worst_w:.1e}, pdf ≤ {worst_pdf:.1e} relative");
        assert!(n > 7000 && worst_pdf < 2e-3 && worst_w < 2e-3);
        assert!(m.sample(&CTX, Vec3::new(0.3, 0.0, -0.95).normalize(), 0.1, Vec2::splat(0.3)).is_none());
        assert_eq!(m.eval(&CTX, -Vec3::Z, Vec3::Z), Vec3::ZERO);
        assert_eq!(m.eval(&CTX, Vec3::Z, -Vec3::Z), Vec3::ZERO);
        assert_eq!(m.pdf(&CTX, Vec3::Z, Vec3::new(0.6, 0.0, -0.8)), 0.0);
    }

    /// White furnace: the albedo by importance sampling (mean weight) and by cosine-weighted
    /// directions (mean of eval·π/cos θo) agree within 4.5σ, below 1, and near the analytic
    /// model's (F·single-scattering GGX albedo: green channel F0 = 0.64).
    #[test]
    fn measured_white_furnace() {
        let m = copper();
        for &theta in &ANGLES {
            let wi = dir(theta, 45.0);
            let mut rng = Pcg32::new(17, theta as u64);
            let n = 60_000;
            let (mut s1, mut s2, mut c1, mut c2) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
            for _ in 0..n {
                let w = m.sample(&CTX, wi, rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32())).map_or(0.0, |s| s.weight.y as f64);
                s1 += w;
                s2 += w * w;
                let wo = cosine_hemisphere(Vec2::new(rng.next_f32(), rng.next_f32()));
                let c = if wo.z > 0.0 { (m.eval(&CTX, wi, wo).y / wo.z) as f64 * std::f64::consts::PI } else { 0.0 };
                c1 += c;
                c2 += c * c;
            }
            let (a, b) = (s1 / n as f64, c1 / n as f64);
            let sa = ((s2 / n as f64 - a * a).max(0.0) / n as f64).sqrt();
            let sb = ((c2 / n as f64 - b * b).max(0.0) / n as f64).sqrt();
            eprintln!("measured furnace θi = {theta}° (green): {a:.5} ± {sa:.5} (cosine-sampled {b:.5} ± {sb:.5})");
            assert!(a <= 1.0 && (a - b).abs() <= 4.5 * (sa * sa + sb * sb).sqrt(), "θi = {theta}°: {a} ± {sa} vs {b} ± {sb}");
            assert!(a > 0.5 && a < 0.64, "θi = {theta}°: {a}");
        }
    }

    type Eval = ([f32; 3], [f32; 3], [f32; 3], f32);
    type Sample = ([f32; 3], f32, [f32; 2], Option<([f32; 3], f32, [f32; 3])>);

    /// Mitsuba 3.9.1 scalar_rgb on the same file (scripts/mitsuba_bsdf_values.py measured).
    #[rustfmt::skip]
    const MITSUBA: (&[Eval], &[Sample]) = (
        &[
            ([0.31448546, 0.104828484, 0.94345635], [-0.22792116, 0.34188172, 0.91168463], [0.35706073, 0.2405462, 0.20296088], 0.43001074),
            ([0.31448546, 0.104828484, 0.94345635], [0.13834289, 0.96840024, 0.20751435], [0.014756654, 0.009942444, 0.008389474], 0.017784035),
            ([0.31448546, 0.104828484, 0.94345635], [0.0, 0.0, 1.0], [0.5366365, 0.36152357, 0.30503547], 0.63987845),
            ([0.31448546, 0.104828484, 0.94345635], [0.5, -0.3, 0.8124038], [0.107756525, 0.072593875, 0.061251078], 0.12799893),
            ([0.31448546, 0.104828484, 0.94345635], [-0.30819574, -0.10273191, 0.9457598], [0.8855661, 0.59659207, 0.50337464], 1.3369178),
            ([0.91168463, -0.34188172, 0.22792116], [-0.22792116, 0.34188172, 0.91168463], [0.21056287, 0.14220761, 0.120157525], 0.26037222),
            ([0.91168463, -0.34188172, 0.22792116], [0.13834289, 0.96840024, 0.20751435], [0.019777318, 0.0133770155, 0.011312402], 0.025226327),
            ([0.91168463, -0.34188172, 0.22792116], [0.0, 0.0, 1.0], [0.116704546, 0.07864668, 0.06636995], 0.14706324),
            ([0.91168463, -0.34188172, 0.22792116], [0.5, -0.3, 0.8124038], [0.043853536, 0.02954349, 0.024927344], 0.05545897),
            ([0.91168463, -0.34188172, 0.22792116], [-0.8934509, 0.3350441, 0.29915032], [2.0897856, 1.5959351, 1.4366281], 3.0067177),
            ([0.0, 0.0, 1.0], [-0.22792116, 0.34188172, 0.91168463], [0.40098077, 0.27013442, 0.22792591], 0.47390887),
            ([0.0, 0.0, 1.0], [0.13834289, 0.96840024, 0.20751435], [0.02205799, 0.014863784, 0.012543075], 0.026586412),
            ([0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.8399844, 0.56588423, 0.47746485], 0.0),
            ([0.0, 0.0, 1.0], [0.5, -0.3, 0.8124038], [0.22080803, 0.14875491, 0.12551196], 0.2614822),
            ([0.0, 0.0, 1.0], [-0.0, -0.0, 1.0], [0.8399844, 0.56588423, 0.47746485], 0.0),
            ([-0.77849895, 0.62279916, 0.077849895], [-0.22792116, 0.34188172, 0.91168463], [0.07161498, 0.048246242, 0.040707935], 0.06985414),
            ([-0.77849895, 0.62279916, 0.077849895], [0.13834289, 0.96840024, 0.20751435], [0.018637372, 0.012555912, 0.01059415], 0.017563218),
            ([-0.77849895, 0.62279916, 0.077849895], [0.0, 0.0, 1.0], [0.13500133, 0.09096553, 0.07676043], 0.13446671),
            ([-0.77849895, 0.62279916, 0.077849895], [0.5, -0.3, 0.8124038], [0.51848525, 0.35181272, 0.29804736], 0.555382),
            ([-0.77849895, 0.62279916, 0.077849895], [0.76292896, -0.61034316, 0.21312116], [3.018797, 2.3352582, 2.1147618], 5.2906437),
        ],
        &[
            ([0.31448546, 0.104828484, 0.94345635], 0.02, [0.4, 0.6], Some(([0.33206382, -0.23935974, 0.9123817], 0.23210979, [0.8448731, 0.5691777, 0.48024365]))),
            ([0.31448546, 0.104828484, 0.94345635], 0.7, [0.13, 0.81], Some(([-0.48098677, -0.7065096, 0.51913], 0.15459755, [0.8437963, 0.5685661, 0.47978213]))),
            ([0.31448546, 0.104828484, 0.94345635], 0.3, [0.9, 0.05], Some(([-0.4122214, -0.05871951, 0.9091894], 1.0166037, [0.8095836, 0.5454044, 0.46018523]))),
            ([0.31448546, 0.104828484, 0.94345635], 0.1, [0.62, 0.33], Some(([-0.08526189, 0.21998192, 0.97177064], 0.5261462, [0.8411832, 0.5666919, 0.47814628]))),
            ([0.91168463, -0.34188172, 0.22792116], 0.02, [0.4, 0.6], Some(([-0.32026967, -0.06683775, 0.9449657], 0.24869807, [0.81011045, 0.5467365, 0.46177712]))),
            ([0.91168463, -0.34188172, 0.22792116], 0.7, [0.13, 0.81], Some(([-0.7949592, -0.3202616, 0.5152401], 0.10879202, [0.7958197, 0.5457431, 0.46507317]))),
            ([0.91168463, -0.34188172, 0.22792116], 0.3, [0.9, 0.05], Some(([-0.87978363, 0.3750555, 0.29208577], 2.692038, [0.7434531, 0.5596066, 0.50030124]))),
            ([0.91168463, -0.34188172, 0.22792116], 0.1, [0.62, 0.33], Some(([-0.6005757, 0.32241586, 0.7316808], 0.8946978, [0.8051934, 0.55171627, 0.4699493]))),
            ([0.0, 0.0, 1.0], 0.02, [0.4, 0.6], Some(([-0.46706465, 0.3393423, 0.8165155], 0.26746532, [0.842151, 0.56734395, 0.4786965]))),
            ([0.0, 0.0, 1.0], 0.7, [0.13, 0.81], Some(([0.53232235, 0.5668656, 0.628726], 0.11801963, [0.84320563, 0.5680571, 0.4792996]))),
            ([0.0, 0.0, 1.0], 0.3, [0.9, 0.05], Some(([0.10138643, -0.07366157, 0.9921164], 0.9501346, [0.81377274, 0.54822576, 0.46256554]))),
            ([0.0, 0.0, 1.0], 0.1, [0.62, 0.33], Some(([-0.2689279, -0.25254017, 0.92946285], 0.545491, [0.8337089, 0.56165653, 0.4738977]))),
            ([-0.77849895, 0.62279916, 0.077849895], 0.02, [0.4, 0.6], Some(([0.3831302, -0.117060825, 0.91624665], 0.28280663, [0.96474946, 0.6513702, 0.5502801]))),
            ([-0.77849895, 0.62279916, 0.077849895], 0.7, [0.13, 0.81], Some(([0.8273091, 0.024462791, 0.5612141], 0.116582, [0.9435677, 0.6452834, 0.5490626]))),
            ([-0.77849895, 0.62279916, 0.077849895], 0.3, [0.9, 0.05], Some(([0.756543, -0.6323528, 0.16665104], 5.3578277, [0.5378915, 0.41587844, 0.37651947]))),
            ([-0.77849895, 0.62279916, 0.077849895], 0.1, [0.62, 0.33], Some(([0.5514218, -0.5282121, 0.645698], 1.1529293, [0.8827829, 0.6075538, 0.5187703]))),
        ],
    );

    #[test]
    fn measured_matches_mitsuba() {
        agrees_with_mitsuba(&copper(), MITSUBA);
    }

    /// eval and pdf to 10⁻⁴ relative, samples as explained inside, of `m` against Mitsuba's
    /// values for the same file.
    fn agrees_with_mitsuba(m: &Measured, mitsuba: (&[Eval], &[Sample])) {
        let worst = std::cell::Cell::new(0.0f32);
        let close = |a: f32, b: f32| {
            let rel = (a - b).abs() / b.abs().max(1e-3);
            worst.set(worst.get().max(rel));
            rel <= 1e-4
        };
        for &(wi, wo, e, p) in mitsuba.0 {
            let (wi, wo) = (Vec3::from(wi), Vec3::from(wo));
            let ours = m.eval(&CTX, wi, wo);
            let pdf = m.pdf(&CTX, wi, wo);
            assert!((0..3).all(|c| close(ours[c], e[c])), "eval {wi} {wo}: {ours} vs Mitsuba {e:?}");
            assert!(close(pdf, p), "pdf {wi} {wo}: {pdf} vs Mitsuba {p}");
        }
        // sampling chains two f32 warp inversions (quadratic solves) whose rounding differs
        // from Dr.Jit's (fused multiply-adds): directions agree to ~2·10⁻⁵, so the sample
        // comparison is held to 2·10⁻⁴ (direction) and 10⁻³ (relative pdf, weight)
        let (mut worst_wo, mut worst_s) = (0.0f32, 0.0f32);
        let mut rel = |a: f32, b: f32| {
            let r = (a - b).abs() / b.abs().max(1e-3);
            worst_s = worst_s.max(r);
            r <= 1e-3
        };
        for &(wi, u1, u2, expect) in mitsuba.1 {
            let s = m.sample(&CTX, Vec3::from(wi), u1, Vec2::from(u2));
            match (s, expect) {
                (None, None) => {}
                (Some(s), Some((wo, p, w))) => {
                    let d = (s.wo - Vec3::from(wo)).abs().max_element();
                    worst_wo = worst_wo.max(d);
                    assert!(d < 2e-4, "{} vs {wo:?}", s.wo);
                    assert!(rel(s.pdf, p), "pdf {} vs Mitsuba {p}", s.pdf);
                    assert!((0..3).all(|c| rel(s.weight[c], w[c])), "weight {} vs Mitsuba {w:?}", s.weight);
                }
                (s, e) => panic!("wi {wi:?} u {u1} {u2:?}: {s:?} vs Mitsuba {e:?}"),
            }
        }
        eprintln!("measured samples vs Mitsuba: directions within {worst_wo:.1e}, pdf and weight within {worst_s:.1e} relative");
        eprintln!("measured eval/pdf: largest relative deviation from Mitsuba: {:.2e}", worst.get());
    }

    /// Mitsuba 3.9.1 scalar_rgb on `anisotropic_file(2, false)`
    /// (scripts/mitsuba_bsdf_values.py measured-anisotropic 2).
    #[rustfmt::skip]
    const MITSUBA_ANISOTROPIC_2: (&[Eval], &[Sample]) = (
        &[
        ([0.31448546, 0.104828484, 0.94345635], [-0.22792116, 0.34188172, 0.91168463], [0.19466351, 0.2443845, 0.17077407], 0.10468987),
        ([0.31448546, 0.104828484, 0.94345635], [0.13834289, 0.96840024, 0.20751435], [0.15042537, 0.11163535, 0.1451924], 0.04093261),
        ([0.31448546, 0.104828484, 0.94345635], [0.0, 0.0, 1.0], [0.19997072, 0.22378518, 0.24158269], 0.15015773),
        ([0.31448546, 0.104828484, 0.94345635], [0.5, -0.3, 0.8124038], [0.1649603, 0.19203864, 0.25646764], 0.035611324),
        ([0.31448546, 0.104828484, 0.94345635], [-0.30819574, -0.10273191, 0.9457598], [0.18294315, 0.20304318, 0.16675724], 93.83573),
        ([0.91168463, -0.34188172, 0.22792116], [-0.22792116, 0.34188172, 0.91168463], [0.38610852, 0.25907356, 0.39650747], 0.041788824),
        ([0.91168463, -0.34188172, 0.22792116], [0.13834289, 0.96840024, 0.20751435], [0.14835492, 0.23867871, 0.12729426], 0.025904728),
        ([0.91168463, -0.34188172, 0.22792116], [0.0, 0.0, 1.0], [0.21926083, 0.22063516, 0.30082613], 0.028452719),
        ([0.91168463, -0.34188172, 0.22792116], [0.5, -0.3, 0.8124038], [0.12682195, 0.19999689, 0.18972585], 0.019208703),
        ([0.91168463, -0.34188172, 0.22792116], [-0.8934509, 0.3350441, 0.29915032], [0.12008237, 0.15988947, 0.19807859], 6.764297),
        ([0.0, 0.0, 1.0], [-0.22792116, 0.34188172, 0.91168463], [0.14686072, 0.20326675, 0.12759578], 0.1265404),
        ([0.0, 0.0, 1.0], [0.13834289, 0.96840024, 0.20751435], [0.18528943, 0.20497939, 0.16720222], 0.044673365),
        ([0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.21392347, 0.32308155, 0.18873315], 182646.25),
        ([0.0, 0.0, 1.0], [0.5, -0.3, 0.8124038], [0.19809975, 0.1433189, 0.18163097], 0.15313281),
        ([0.0, 0.0, 1.0], [-0.0, -0.0, 1.0], [0.21392347, 0.32308155, 0.18873315], 182646.25),
        ([-0.77849895, 0.62279916, 0.077849895], [-0.22792116, 0.34188172, 0.91168463], [0.11742283, 0.18304907, 0.16198213], 0.020388274),
        ([-0.77849895, 0.62279916, 0.077849895], [0.13834289, 0.96840024, 0.20751435], [0.2502489, 0.20445044, 0.22548789], 0.024909547),
        ([-0.77849895, 0.62279916, 0.077849895], [0.0, 0.0, 1.0], [0.11499608, 0.17309563, 0.18615018], 0.027030932),
        ([-0.77849895, 0.62279916, 0.077849895], [0.5, -0.3, 0.8124038], [0.31136066, 0.2677259, 0.34054607], 0.11559719),
        ([-0.77849895, 0.62279916, 0.077849895], [0.76292896, -0.61034316, 0.21312116], [0.12381592, 0.18129729, 0.16355985], 5.5373845),
        ],
        &[
        ([0.31448546, 0.104828484, 0.94345635], 0.02, [0.4, 0.6], Some(([-0.907406, 0.3721447, 0.19524994], 0.05019252, [3.8890343, 5.3173833, 4.039024]))),
        ([0.31448546, 0.104828484, 0.94345635], 0.7, [0.13, 0.81], None),
        ([0.31448546, 0.104828484, 0.94345635], 0.3, [0.9, 0.05], Some(([-0.30130234, -0.115569174, 0.9464991], 14.174513, [0.014439013, 0.020070866, 0.015989287]))),
        ([0.31448546, 0.104828484, 0.94345635], 0.1, [0.62, 0.33], Some(([-0.5062047, -0.2971309, 0.8096111], 0.33707258, [0.54741496, 0.3984145, 0.5368458]))),
        ([0.91168463, -0.34188172, 0.22792116], 0.02, [0.4, 0.6], Some(([-0.34591496, -0.13357207, 0.92870957], 0.041183777, [7.4808397, 6.434168, 9.148673]))),
        ([0.91168463, -0.34188172, 0.22792116], 0.7, [0.13, 0.81], None),
        ([0.91168463, -0.34188172, 0.22792116], 0.3, [0.9, 0.05], Some(([-0.912826, 0.3426821, 0.22207594], 434.62985, [0.00083486224, 0.00060153776, 0.0007795703]))),
        ([0.91168463, -0.34188172, 0.22792116], 0.1, [0.62, 0.33], Some(([-0.8016194, 0.42480716, 0.42064866], 0.69606704, [0.28917414, 0.40621033, 0.25428584]))),
        ([0.0, 0.0, 1.0], 0.02, [0.4, 0.6], Some(([-0.7687079, 0.5703427, 0.28947777], 0.038525473, [4.5386944, 5.1158023, 4.05512]))),
        ([0.0, 0.0, 1.0], 0.7, [0.13, 0.81], None),
        ([0.0, 0.0, 1.0], 0.3, [0.9, 0.05], Some(([0.022199513, -0.016923562, 0.9996102], 6.184763, [0.030835068, 0.048047114, 0.026863059]))),
        ([0.0, 0.0, 1.0], 0.1, [0.62, 0.33], Some(([-0.18518284, -0.18513888, 0.9651067], 0.50427014, [0.3311591, 0.20990258, 0.33100948]))),
        ([-0.77849895, 0.62279916, 0.077849895], 0.02, [0.4, 0.6], Some(([0.32290936, -0.25823042, 0.9105199], 0.06958405, [3.9719625, 3.8489907, 5.1786685]))),
        ([-0.77849895, 0.62279916, 0.077849895], 0.7, [0.13, 0.81], None),
        ([-0.77849895, 0.62279916, 0.077849895], 0.3, [0.9, 0.05], Some(([0.77883136, -0.6230251, 0.07253571], 1812.7893, [0.00017469267, 0.0001308241, 0.00016628852]))),
        ([-0.77849895, 0.62279916, 0.077849895], 0.1, [0.62, 0.33], Some(([0.7383233, -0.6548566, 0.161374], 1.7234492, [0.11119788, 0.142321, 0.098604776]))),
        ],
    );

    /// Mitsuba 3.9.1 scalar_rgb on `anisotropic_file(4, false)`
    /// (scripts/mitsuba_bsdf_values.py measured-anisotropic 4).
    #[rustfmt::skip]
    const MITSUBA_ANISOTROPIC_4: (&[Eval], &[Sample]) = (
        &[
        ([0.31448546, 0.104828484, 0.94345635], [-0.22792116, 0.34188172, 0.91168463], [0.22225441, 0.22978288, 0.19872133], 0.11104677),
        ([0.31448546, 0.104828484, 0.94345635], [0.13834289, 0.96840024, 0.20751435], [0.14629705, 0.12546372, 0.13866149], 0.04499726),
        ([0.31448546, 0.104828484, 0.94345635], [0.0, 0.0, 1.0], [0.21906906, 0.21078509, 0.25201085], 0.15853417),
        ([0.31448546, 0.104828484, 0.94345635], [0.5, -0.3, 0.8124038], [0.18481438, 0.18712358, 0.2477428], 0.036485624),
        ([0.31448546, 0.104828484, 0.94345635], [-0.30819574, -0.10273191, 0.9457598], [0.17489205, 0.20493533, 0.15818854], 92.843895),
        ([0.91168463, -0.34188172, 0.22792116], [-0.22792116, 0.34188172, 0.91168463], [0.11316553, 0.15093653, 0.10083726], 0.06443714),
        ([0.91168463, -0.34188172, 0.22792116], [0.13834289, 0.96840024, 0.20751435], [0.13539068, 0.12673347, 0.1216109], 0.024711812),
        ([0.91168463, -0.34188172, 0.22792116], [0.0, 0.0, 1.0], [0.18239656, 0.19592811, 0.16406673], 0.028243309),
        ([0.91168463, -0.34188172, 0.22792116], [0.5, -0.3, 0.8124038], [0.20454739, 0.17240712, 0.20952335], 0.014754612),
        ([0.91168463, -0.34188172, 0.22792116], [-0.8934509, 0.3350441, 0.29915032], [0.19726543, 0.18143763, 0.17929688], 5.104616),
        ([0.0, 0.0, 1.0], [-0.22792116, 0.34188172, 0.91168463], [0.14686072, 0.20326675, 0.12759578], 0.1265404),
        ([0.0, 0.0, 1.0], [0.13834289, 0.96840024, 0.20751435], [0.18528943, 0.20497939, 0.16720222], 0.044673365),
        ([0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.21392347, 0.32308155, 0.18873315], 182646.25),
        ([0.0, 0.0, 1.0], [0.5, -0.3, 0.8124038], [0.19809975, 0.1433189, 0.18163097], 0.15313281),
        ([0.0, 0.0, 1.0], [-0.0, -0.0, 1.0], [0.21392347, 0.32308155, 0.18873315], 182646.25),
        ([-0.77849895, 0.62279916, 0.077849895], [-0.22792116, 0.34188172, 0.91168463], [0.17278424, 0.19122055, 0.1561041], 0.018437432),
        ([-0.77849895, 0.62279916, 0.077849895], [0.13834289, 0.96840024, 0.20751435], [0.27455357, 0.1679207, 0.25141522], 0.021207923),
        ([-0.77849895, 0.62279916, 0.077849895], [0.0, 0.0, 1.0], [0.15010224, 0.20856923, 0.13280717], 0.022639891),
        ([-0.77849895, 0.62279916, 0.077849895], [0.5, -0.3, 0.8124038], [0.22733614, 0.32499385, 0.19961634], 0.074389644),
        ([-0.77849895, 0.62279916, 0.077849895], [0.76292896, -0.61034316, 0.21312116], [0.18843383, 0.21059532, 0.17132725], 5.277198),
        ],
        &[
        ([0.31448546, 0.104828484, 0.94345635], 0.02, [0.4, 0.6], Some(([-0.9096763, 0.35190535, 0.22057094], 0.05421147, [3.4585261, 4.988646, 4.258558]))),
        ([0.31448546, 0.104828484, 0.94345635], 0.7, [0.13, 0.81], None),
        ([0.31448546, 0.104828484, 0.94345635], 0.3, [0.9, 0.05], Some(([-0.30340427, -0.1137068, 0.9460531], 20.006681, [0.010750322, 0.013447046, 0.012438891]))),
        ([0.31448546, 0.104828484, 0.94345635], 0.1, [0.62, 0.33], Some(([-0.49884015, -0.29979676, 0.81319153], 0.31881452, [0.5547915, 0.46038562, 0.5356084]))),
        ([0.91168463, -0.34188172, 0.22792116], 0.02, [0.4, 0.6], None),
        ([0.91168463, -0.34188172, 0.22792116], 0.7, [0.13, 0.81], Some(([0.13423502, -0.82818013, 0.54414916], 0.015500905, [15.889634, 10.55092, 15.070336]))),
        ([0.91168463, -0.34188172, 0.22792116], 0.3, [0.9, 0.05], Some(([-0.910462, 0.34262216, 0.2316656], 527.24243, [0.00043994127, 0.00050978834, 0.00047786196]))),
        ([0.91168463, -0.34188172, 0.22792116], 0.1, [0.62, 0.33], None),
        ([0.0, 0.0, 1.0], 0.02, [0.4, 0.6], Some(([-0.7687079, 0.5703427, 0.28947777], 0.038525473, [4.5386944, 5.1158023, 4.05512]))),
        ([0.0, 0.0, 1.0], 0.7, [0.13, 0.81], None),
        ([0.0, 0.0, 1.0], 0.3, [0.9, 0.05], Some(([0.022199513, -0.016923562, 0.9996102], 6.184763, [0.030835068, 0.048047114, 0.026863059]))),
        ([0.0, 0.0, 1.0], 0.1, [0.62, 0.33], Some(([-0.18518284, -0.18513888, 0.9651067], 0.50427014, [0.3311591, 0.20990258, 0.33100948]))),
        ([-0.77849895, 0.62279916, 0.077849895], 0.02, [0.4, 0.6], None),
        ([-0.77849895, 0.62279916, 0.077849895], 0.7, [0.13, 0.81], Some(([-0.4327978, 0.6451227, 0.6296847], 0.018181413, [12.886467, 8.041402, 11.8938]))),
        ([-0.77849895, 0.62279916, 0.077849895], 0.3, [0.9, 0.05], Some(([0.7782002, -0.6229843, 0.079341196], 2807.3252, [9.304553e-05, 7.957847e-05, 9.46664e-05]))),
        ([-0.77849895, 0.62279916, 0.077849895], 0.1, [0.62, 0.33], None),
        ],
    );
    /// The anisotropic test file of scripts/mitsuba_bsdf_values.py's `anisotropic_fields`:
    /// 3 azimuths φ_i over [−π, −π + 2π/reduction] (where the mirroring takes every
    /// incident direction), 5 elevations, 8×8 tables whose entry k (row-major) is
    /// 0.5 + ((7k + salt) mod 29)/29, the same f32 operations as numpy's. With `visible`,
    /// the VNDF is also multiplied at its nodes by max(0, wi·m) · u_θ sin θ_m, as a measured
    /// one is: it vanishes for normals facing away from wi, and at the pole with the chart's
    /// Jacobian dω/du² = 2π² u_θ sin θ (without that factor the pdf has an integrable
    /// singularity at m = ẑ that the chi-square's cell quadrature cannot follow).
    fn anisotropic_file(reduction: i32, visible: bool) -> Measured {
        use std::f64::consts::PI as PI64;
        let span = if reduction == 2 { PI64 } else { PI64 / 2.0 };
        let (phis, thetas) = ([-PI64, -PI64 + span / 2.0, -PI64 + span].map(|p| p as f32), [0.0f32, 0.3, 0.6, 0.9, 1.2]);
        let table = |shape: &[u64], salt: u64| -> Vec<f32> { (0..shape.iter().product()).map(|k: u64| ((k * 7 + salt) % 29) as f32 / 29.0 + 0.5).collect() };
        let (t2, t4, t5) = ([8u64, 8], [3u64, 5, 8, 8], [3u64, 5, 3, 8, 8]);
        let mut vndf = table(&t4, 3);
        if visible {
            for (i, v) in vndf.iter_mut().enumerate() {
                let (p, t, r, c) = (i / 320, i / 64 % 5, i / 8 % 8, i % 8);
                let wi = Vec3::new(phis[p].cos() * thetas[t].sin(), phis[p].sin() * thetas[t].sin(), thetas[t].cos());
                let (theta_m, phi_m) = (u2theta(c as f32 / 7.0), u2phi(r as f32 / 7.0));
                let m = Vec3::new(phi_m.cos() * theta_m.sin(), phi_m.sin() * theta_m.sin(), theta_m.cos());
                *v *= wi.dot(m).max(0.0) * (c as f32 / 7.0) * theta_m.sin();
            }
        }
        let bytes = |v: &[f32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
        let (phis, thetas) = (bytes(&phis), bytes(&thetas));
        let (ndf, sigma, vndf, lum, rgb) = (bytes(&table(&t2, 1)), bytes(&table(&t2, 2)), bytes(&vndf), bytes(&table(&t4, 4)), bytes(&table(&t5, 5)));
        let fields: Vec<(&str, DType, &[u64], &[u8])> = vec![
            ("description", DType::U8, &[25], b"montelux anisotropic test"),
            ("phi_i", DType::F32, &[3], &phis),
            ("theta_i", DType::F32, &[5], &thetas),
            ("ndf", DType::F32, &t2, &ndf),
            ("sigma", DType::F32, &t2, &sigma),
            ("vndf", DType::F32, &t4, &vndf),
            ("luminance", DType::F32, &t4, &lum),
            ("rgb", DType::F32, &t5, &rgb),
            ("jacobian", DType::U8, &[1], &[1]),
        ];
        let tf = TensorFile::parse("anisotropic.bsdf".into(), write_tensor_file(&fields)).unwrap();
        let data = MeasuredData::from_tensor_file(&tf).unwrap();
        assert!(!data.isotropic && data.reduction == reduction);
        Measured { data: Arc::new(data) }
    }

    /// Anisotropic files, whose directions are mirrored into the measured azimuths (a
    /// half-turn for reduction 2, the quadrant for 4), against Mitsuba at incident
    /// directions in three quadrants and at the pole.
    #[test]
    fn measured_anisotropic_matches_mitsuba() {
        agrees_with_mitsuba(&anisotropic_file(2, false), MITSUBA_ANISOTROPIC_2);
        agrees_with_mitsuba(&anisotropic_file(4, false), MITSUBA_ANISOTROPIC_4);
    }

    #[test]
    fn measured_scene_loads_and_refuses_hostile_files() {
        use crate::scene::load::mitsuba_xml::load_string;
        let load = |dir: &std::path::Path, body: &str| load_string(&format!(r#"<scene version="3.0.0"><bsdf type="measured">{body}</bsdf></scene>"#), dir, &[]);
        let assets = asset().parent().unwrap().to_path_buf();
        let s = load(&assets, r#"<string name="filename" value="ggx_copper.bsdf"/>"#).unwrap();
        assert!(s.bsdfs.len() == 1 && s.bsdfs[0].kind() == "measured");
        let e = load(&assets, "").unwrap_err().to_string();
        assert!(e.contains("filename") && e.contains("<string>:1"), "{e}");
        let e = load(&assets, r#"<string name="filename" value="ggx_copper.bsdf"/><float name="alpha" value="0.1"/>"#).unwrap_err().to_string();
        assert!(e.contains("alpha"), "{e}");
        // truncated and huge-dimension copies of the asset: load errors naming the file
        let dir = std::env::temp_dir().join(format!("montelux-measured-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let good = std::fs::read(asset()).unwrap();
        std::fs::write(dir.join("cut.bsdf"), &good[..good.len() / 2]).unwrap();
        let mut huge = good.clone();
        // the first field's first dimension (name "description" of 11 bytes: shape at 18 + 2 + 11 + 2 + 1 + 8)
        huge[42..50].copy_from_slice(&(1u64 << 60).to_le_bytes());
        std::fs::write(dir.join("huge.bsdf"), &huge).unwrap();
        for (f, want) in [("cut.bsdf", "do not fit"), ("huge.bsdf", "do not fit")] {
            let e = load(&dir, &format!(r#"<string name="filename" value="{f}"/>"#)).unwrap_err().to_string();
            assert!(e.contains(f) && e.contains(want) && e.contains("<string>:1"), "{e}");
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    /// A file's fields as (name, dtype, shape, bytes).
    type Fields = Vec<(String, DType, Vec<u64>, Vec<u8>)>;

    /// The fields of a small valid file.
    fn small_fields() -> Fields {
        let f = |n: usize, v: f32| (0..n).flat_map(|i| (v + i as f32 * 0.01).to_le_bytes()).collect::<Vec<u8>>();
        vec![
            ("theta_i".into(), DType::F32, vec![2], [0.0f32, 0.5].iter().flat_map(|v| v.to_le_bytes()).collect()),
            ("phi_i".into(), DType::F32, vec![1], 0.0f32.to_le_bytes().to_vec()),
            ("ndf".into(), DType::F32, vec![3, 3], f(9, 1.0)),
            ("sigma".into(), DType::F32, vec![3, 3], f(9, 1.0)),
            ("vndf".into(), DType::F32, vec![1, 2, 3, 3], f(18, 1.0)),
            ("luminance".into(), DType::F32, vec![1, 2, 3, 3], f(18, 1.0)),
            ("rgb".into(), DType::F32, vec![1, 2, 3, 3, 3], f(54, 0.5)),
            ("description".into(), DType::U8, vec![4], b"test".to_vec()),
            ("jacobian".into(), DType::U8, vec![1], vec![1]),
        ]
    }

    fn build(fields: &[(String, DType, Vec<u64>, Vec<u8>)]) -> Result<MeasuredData, String> {
        let refs: Vec<(&str, DType, &[u64], &[u8])> = fields.iter().map(|(n, d, s, b)| (n.as_str(), *d, s.as_slice(), b.as_slice())).collect();
        let tf = TensorFile::parse("x.bsdf".into(), write_tensor_file(&refs))?;
        MeasuredData::from_tensor_file(&tf)
    }

    #[test]
    fn measured_refuses_invalid_files() {
        assert!(build(&small_fields()).is_ok());
        let with = |f: &dyn Fn(&mut Fields)| {
            let mut v = small_fields();
            f(&mut v);
            build(&v).unwrap_err()
        };
        let e = with(&|v| v.push(("wavelengths".into(), DType::F32, vec![1], vec![0; 4])));
        assert!(e.contains("x.bsdf") && e.contains("spectral"), "{e}");
        let e = with(&|v| {
            v.remove(4);
        });
        assert!(e.contains("x.bsdf") && e.contains("\"vndf\""), "{e}");
        let e = with(&|v| v[2].1 = DType::F64);
        assert!(e.contains("\"ndf\"") && e.contains("float64"), "{e}");
        let e = with(&|v| {
            v[4].2 = vec![1, 3, 3, 2];
        });
        assert!(e.contains("vndf"), "{e}");
        let e = with(&|v| v[6].2 = vec![1, 2, 4, 3, 3]);
        assert!(e.contains("rgb") || e.contains("do not fit"), "{e}");
        let e = with(&|v| v[8].2 = vec![2]);
        assert!(e.contains("jacobian"), "{e}");
        // 1×1 tables and negative densities: refused by the warp, naming the field
        let e = with(&|v| {
            v[2].2 = vec![1, 9];
        });
        assert!(e.contains("\"ndf\"") && e.contains("≥ 2"), "{e}");
        let e = with(&|v| v[5].3[0..4].copy_from_slice(&(-1.0f32).to_le_bytes()));
        assert!(e.contains("\"luminance\"") && e.contains("negative"), "{e}");
        let e = with(&|v| v[0].3[4..8].copy_from_slice(&0.0f32.to_le_bytes()));
        assert!(e.contains("increasing"), "{e}");
    }
}
