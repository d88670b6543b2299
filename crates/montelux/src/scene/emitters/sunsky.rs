//! `sunsky`: Mitsuba 3's sun and sky environment, the Hosek–Wilkie sky (2012) plus the
//! Hosek–Wilkie sun (2013), in RGB. Local frame z up (x towards north); `to_world` orients it.
//!
//! Data: Hosek & Wilkie's published fitted coefficients as Mitsuba 3 ships them (RGB),
//! embedded from `data/sunsky/sunsky_rgb.bin` (f32, as Mitsuba evaluates them; written by
//! `scripts/sunsky_data.py` from Mitsuba's `sunsky_datasets.bin` / `sampling_data.bin`;
//! 3-clause BSD, © 2012–2013 Lukas Hosek and Alexander Wilkie, Mitsuba 3 © its authors:
//! see data/sunsky/LICENSE.md). Tables: sky parameters P[t][a][k][c][9] and mean radiance
//! R[t][a][k][c] (10 turbidities t = 1…10, 2 albedos a = 0, 1, 6 Bézier control points k),
//! the complex sun's polynomials S[t][45 segments][c][4][6], and the solar irradiance
//! E[t][30 elevations][c] (the 11-wavelength spectra reduced to linear sRGB).
//!
//! With s the local sun direction (elevation η = π/2 − θ_s) and v the local view direction,
//! cos θ = v_z and γ = ∠(s, v):
//!
//! * Coefficients: lerp in turbidity (index T − 1), then per channel in albedo, then the
//!   quintic Bézier Σ_k C(5, k) x^k (1 − x)^{5−k} P_k with x = min((2η/π)^{1/3}, 1 − ε).
//! * Sky (per channel, parameters A…I = p₀…p₈), with N = 1/106.7502593994140625 (Mitsuba's
//!   CIE Y normalisation) and χ = (1 + cos²γ)/(1 + I² − 2I cos γ)^{3/2}:
//!   L_sky = sky_scale · N · (1 + A e^{B/(cos θ + 0.01)}) · (C + D e^{Eγ} + F cos²γ + G χ + H √cos θ) · R.
//! * Sun, only where cos γ ≥ cos α (α = sun_aperture/2, its cosine taken in f32 as Mitsuba):
//!   plain: L_sun = sun_scale · N · K · E(T, η) / (2π (1 − cos α)), bilinear in turbidity
//!   and in (η° − 2)/3 clamped to [0, 29]; K = 467.069280386 (Mitsuba's spectral→RGB sun
//!   constant). `complex_sun`: L_sun = sun_scale · N · K · ρ · Σ_{k<4, j<6} x^k cos^j ψ
//!   S[T][i][c][k][j] with the view elevation e = π/2 − θ, segment i = ⌊(2e/π)^{1/3}·45⌋ (≤ 44),
//!   x = e − (π/2)(i/45)³, cos ψ = √(1 − sin²γ / sin²α) (limb darkening baked in the RGB
//!   data), ρ = (1 − cos α₀)/(1 − cos α) keeping the irradiance of the standard
//!   α₀ = 0.2679° whatever the aperture.
//! * Nothing (sky and sun) below the horizon (cos θ < 0), and nothing at all while the sun
//!   is below it (η < 0): Mitsuba warns and renders the emitter black, as here.
//!
//! Sun position (date/location): sun_position.rs.
//!
//! Sampling (this renderer's own; Mitsuba's truncated-Gaussian mixture is not needed): the
//! sky by a piecewise-constant table over (z = cos θ ∈ [0, 1], φ ∈ [0, 2π)), 64 × 128 cells,
//! each weighted by the mean sky luminance at 2 × 2 points inside it plus 10⁻³ of the mean
//! (so every upper direction can be drawn); dz dφ is solid angle, so p_sky(ω) = p(z, φ).
//! The sun: uniform in its cone, p_sun = 1/(2π(1 − cos α)) inside. Mixture
//! p(ω) = w p_sky + (1 − w) p_sun with w = Y_sky/(Y_sky + Y_sun) clamped to [0.1, 0.9]
//! (Y: luminance of ∫ L dω of each part; w = 1 or 0 when one part is off).
//! Power: Φ = π r² ∫ L dω, ∫ L dω from the table plus L_sun(centre) · 2π(1 − cos α).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `turbidity` | float | 3 | atmospheric turbidity, in [1, 10] |
//! | `albedo` | spectrum | 0.3 | ground albedo per channel, in [0, 1]; no texture |
//! | `sun_direction` | vector | | world direction to the sun (excludes the date/location ones) |
//! | `latitude` | float | 35.6894 | degrees |
//! | `longitude` | float | 139.6917 | degrees |
//! | `timezone` | float | 9 | hours |
//! | `year` | integer | 2010 | |
//! | `month` | integer | 7 | |
//! | `day` | integer | 10 | |
//! | `hour` | float | 15 | local time |
//! | `minute` | float | 0 | |
//! | `second` | float | 0 | |
//! | `sun_scale` | float | 1 | factor on the sun (≥ 0; 0: no sun) |
//! | `sky_scale` | float | 1 | factor on the sky (≥ 0; 0: no sky) |
//! | `sun_aperture` | float | 0.5358 | the sun's apparent diameter (degrees, in ]0, 180[) |
//! | `complex_sun` | boolean | false | the limb-darkened sun polynomial instead of its mean |
//! | `to_world` | transform | identity | the emitter's frame (local z up) |

use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::sync::OnceLock;

use glam::{DVec2, DVec3, Mat4, Vec2, Vec3};

pub use super::sun_position::SunTime;
use super::types::{BoundingSphere, Emission, LightContext, LightSample, RaySample};
use crate::geometry::Transform;
use crate::mc::distribution::Piecewise2D;
use crate::scene::color::{spectrum_to_rgb, SpectrumRole};
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Built, Properties, Value};
use crate::scene::spectrum::SpectrumParam;

/// The embedded tables (see the header and data/sunsky/LICENSE.md).
static DATA: &[u8] = include_bytes!("../../../data/sunsky/sunsky_rgb.bin");

/// Mitsuba's MI_CIE_Y_NORMALIZATION.
const CIE_Y_NORMALIZATION: f64 = 1.0 / 106.750_259_399_414_06;
/// Mitsuba's SPEC_TO_RGB_SUN_CONV.
const SUN_RGB_CONSTANT: f64 = 467.069_280_386;
/// The standard sun's half aperture (radians), Mitsuba's SUN_HALF_APERTURE.
const STANDARD_HALF_APERTURE: f64 = PI * (0.5 * 0.5358) / 180.0;
const LUMINANCE: DVec3 = DVec3::new(0.212671, 0.715160, 0.072169);

/// Sampling table resolution: rows in z = cos θ, columns in φ.
const ROWS: usize = 64;
const COLS: usize = 128;

struct Tables {
    /// [10][2][6][3][9]
    sky_params: Vec<f32>,
    /// [10][2][6][3]
    sky_rad: Vec<f32>,
    /// [10][45][3][4][6]
    sun_rad: Vec<f32>,
    /// [10][30][3]
    sun_irrad: Vec<f32>,
}

fn parse_tables(bytes: &[u8]) -> Result<Tables, String> {
    struct Cursor<'a>(&'a [u8], usize);
    impl<'a> Cursor<'a> {
        fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
            let s = self.0.get(self.1..self.1.saturating_add(n)).ok_or("sunsky_rgb.bin is truncated")?;
            self.1 += n;
            Ok(s)
        }
        fn u32(&mut self) -> Result<u32, String> {
            Ok(u32::from_le_bytes(self.take(4)?.try_into().map_err(|_| "sunsky_rgb.bin is truncated")?))
        }
    }
    let mut cur = Cursor(bytes, 0);
    if cur.take(8)? != b"MLSUNSKY" {
        return Err("sunsky_rgb.bin: bad magic".into());
    }
    let (version, count) = (cur.u32()?, cur.u32()?);
    if version != 1 || count != 4 {
        return Err(format!("sunsky_rgb.bin: version {version} with {count} tables (want 1, 4)"));
    }
    let shapes: [&[u32]; 4] = [&[10, 2, 6, 3, 9], &[10, 2, 6, 3], &[10, 45, 3, 4, 6], &[10, 30, 3]];
    let mut out = Vec::new();
    for want in shapes {
        let ndim = cur.u32()? as usize;
        if ndim != want.len() {
            return Err(format!("sunsky_rgb.bin: a table of {ndim} dimensions (want {want:?})"));
        }
        let dims: Vec<u32> = (0..ndim).map(|_| cur.u32()).collect::<Result<_, _>>()?;
        if dims != want {
            return Err(format!("sunsky_rgb.bin: a table of shape {dims:?} (want {want:?})"));
        }
        let n: usize = dims.iter().map(|&d| d as usize).product();
        let raw = cur.take(4 * n)?;
        out.push(raw.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect::<Vec<f32>>());
    }
    let mut it = out.into_iter();
    Ok(Tables { sky_params: it.next().unwrap(), sky_rad: it.next().unwrap(), sun_rad: it.next().unwrap(), sun_irrad: it.next().unwrap() })
}

fn tables() -> Result<&'static Tables, String> {
    static TABLES: OnceLock<Result<Tables, String>> = OnceLock::new();
    TABLES.get_or_init(|| parse_tables(DATA)).as_ref().map_err(|e| e.clone())
}

/// Linear interpolation along a leading axis of length n at fractional index f (as
/// drjit's take_interp: the lower index clamped to [0, n − 2]); `stride` values per index.
fn take_interp(data: &[f64], n: usize, stride: usize, f: f64) -> Vec<f64> {
    let i = (f.floor().max(0.0) as usize).min(n - 2);
    let w = f - i as f64;
    (0..stride).map(|k| (1.0 - w) * data[i * stride + k] + w * data[(i + 1) * stride + k]).collect()
}

/// The angle between unit vectors, accurate near 0 and π.
fn unit_angle(a: DVec3, b: DVec3) -> f64 {
    if a.dot(b) < 0.0 {
        PI - 2.0 * ((a + b).length() * 0.5).min(1.0).asin()
    } else {
        2.0 * ((a - b).length() * 0.5).min(1.0).asin()
    }
}

/// Where the sun is: a world direction, or a date and place.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SunPosition {
    Direction(Vec3),
    Time(SunTime),
}

/// The parameters of the plugin (see the header).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SunskyParams {
    pub turbidity: f32,
    pub albedo: [f32; 3],
    pub sun: SunPosition,
    pub sun_scale: f32,
    pub sky_scale: f32,
    /// Degrees (the full apparent diameter).
    pub sun_aperture: f32,
    pub complex_sun: bool,
}

impl Default for SunskyParams {
    fn default() -> Self {
        SunskyParams {
            turbidity: 3.0,
            albedo: [0.3; 3],
            sun: SunPosition::Time(SunTime::default()),
            sun_scale: 1.0,
            sky_scale: 1.0,
            sun_aperture: 0.5358,
            complex_sun: false,
        }
    }
}

#[derive(Clone, Debug)]
pub struct SunskyLight {
    to_world: Mat4,
    to_local: Mat4,
    /// Local unit direction to the sun.
    sun: DVec3,
    /// The sun is above the horizon (else nothing is emitted).
    active: bool,
    /// Per channel: A…I, and the mean radiance times sky_scale · N.
    sky_params: [[f64; 9]; 3],
    sky_rad: DVec3,
    sky_on: bool,
    /// The plain sun's radiance (all factors in), or the complex sun's polynomials
    /// [45][3][4][6] (turbidity-interpolated, times sun_scale · N · K · ρ).
    sun_flat: DVec3,
    sun_poly: Option<Vec<f64>>,
    sun_on: bool,
    /// cos α (rounded to f32 as Mitsuba) and sin² α.
    cos_cut: f64,
    sin2_half: f64,
    /// Sky sampling table over (φ, z) and the probability of sampling the sky.
    distribution: Option<Piecewise2D>,
    sky_weight: f64,
    /// ∫ L dω per channel.
    integral: Vec3,
}

impl SunskyLight {
    pub fn new(p: &SunskyParams, to_world: &Transform) -> Result<SunskyLight, String> {
        let t = tables()?;
        if !(1.0..=10.0).contains(&p.turbidity) {
            return Err(format!("turbidity {} is out of range [1, 10]", p.turbidity));
        }
        if let Some(a) = p.albedo.iter().find(|a| !(0.0..=1.0).contains(*a)) {
            return Err(format!("albedo values must be in [0, 1], got {a}"));
        }
        if !(p.sun_scale >= 0.0 && p.sun_scale.is_finite()) {
            return Err(format!("invalid sun_scale {}: must be ≥ 0", p.sun_scale));
        }
        if !(p.sky_scale >= 0.0 && p.sky_scale.is_finite()) {
            return Err(format!("invalid sky_scale {}: must be ≥ 0", p.sky_scale));
        }
        // Mitsuba: deg_to_rad(0.5 · aperture) in f32, in ]0, π/2[
        let half = (0.5f32 * p.sun_aperture) * (std::f32::consts::PI / 180.0);
        if !(half > 0.0 && half < std::f32::consts::FRAC_PI_2) {
            return Err(format!("invalid sun_aperture {}: must be in ]0, 180[ degrees", p.sun_aperture));
        }
        let cos_cut = half.cos() as f64;
        let sin_half = half.sin() as f64;
        let area_ratio = (1.0f32 - (STANDARD_HALF_APERTURE as f32).cos()) as f64 / (1.0f32 - half.cos()) as f64;

        let sun_world = match p.sun {
            SunPosition::Direction(d) => d.try_normalize().ok_or("sun_direction must be non-zero")?,
            SunPosition::Time(time) => {
                let (theta, phi) = time.sun_angles();
                let local = Vec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos());
                to_world.vector(local)
            }
        };
        let sun = to_world.inverse.transform_vector3(sun_world).as_dvec3().normalize_or_zero();
        if sun == DVec3::ZERO || !sun.is_finite() {
            return Err("the sun direction is degenerate in the emitter's frame".into());
        }
        let eta = FRAC_PI_2 - sun.z.clamp(-1.0, 1.0).acos();
        let active = sun.z >= 0.0;

        // ---- sky coefficients: turbidity, albedo, Bézier in η
        let tf = p.turbidity as f64 - 1.0;
        let params64: Vec<f64> = t.sky_params.iter().map(|&v| v as f64).collect();
        let rad64: Vec<f64> = t.sky_rad.iter().map(|&v| v as f64).collect();
        let params_t = take_interp(&params64, 10, 2 * 6 * 3 * 9, tf); // [2][6][3][9]
        let rad_t = take_interp(&rad64, 10, 2 * 6 * 3, tf); // [2][6][3]
        let x = (2.0 * eta / PI).max(0.0).cbrt().min(1.0 - f32::EPSILON as f64 / 2.0);
        let bernstein: Vec<f64> = (0..6).map(|k| [1.0, 5.0, 10.0, 10.0, 5.0, 1.0][k] * x.powi(k as i32) * (1.0 - x).powi(5 - k as i32)).collect();
        let mut sky_params = [[0.0; 9]; 3];
        let mut sky_rad = DVec3::ZERO;
        for c in 0..3 {
            let a = p.albedo[c] as f64;
            for (k, b) in bernstein.iter().enumerate() {
                for (j, sp) in sky_params[c].iter_mut().enumerate() {
                    let idx = |alb: usize| ((alb * 6 + k) * 3 + c) * 9 + j;
                    *sp += b * ((1.0 - a) * params_t[idx(0)] + a * params_t[idx(1)]);
                }
                let idx = |alb: usize| (alb * 6 + k) * 3 + c;
                sky_rad[c] += b * ((1.0 - a) * rad_t[idx(0)] + a * rad_t[idx(1)]);
            }
        }
        let sky_rad = sky_rad * (p.sky_scale as f64 * CIE_Y_NORMALIZATION);
        let sky_on = p.sky_scale > 0.0 && active;

        // ---- sun
        let sun_factor = p.sun_scale as f64 * CIE_Y_NORMALIZATION * SUN_RGB_CONSTANT;
        let irr64: Vec<f64> = t.sun_irrad.iter().map(|&v| v as f64).collect();
        let irr_t = take_interp(&irr64, 10, 30 * 3, tf); // [30][3]
        let e_index = ((eta.to_degrees() - 2.0) / 3.0).clamp(0.0, 29.0);
        let irr = take_interp(&irr_t, 30, 3, e_index);
        let sun_flat = DVec3::new(irr[0], irr[1], irr[2]) * (sun_factor / (TAU * (1.0f32 - half.cos()) as f64));
        let sun_poly = p.complex_sun.then(|| {
            let s64: Vec<f64> = t.sun_rad.iter().map(|&v| v as f64).collect();
            take_interp(&s64, 10, 45 * 3 * 4 * 6, tf).into_iter().map(|v| v * sun_factor * area_ratio).collect::<Vec<f64>>()
        });
        let sun_on = p.sun_scale > 0.0 && active;

        let mut light = SunskyLight {
            to_world: to_world.matrix,
            to_local: to_world.inverse,
            sun,
            active,
            sky_params,
            sky_rad,
            sky_on,
            sun_flat,
            sun_poly,
            sun_on,
            cos_cut,
            sin2_half: sin_half * sin_half,
            distribution: None,
            sky_weight: 0.0,
            integral: Vec3::ZERO,
        };
        light.build_sampling();
        Ok(light)
    }

    /// The sky table, the sky/sun choice and ∫ L dω.
    fn build_sampling(&mut self) {
        let mut sky_integral = DVec3::ZERO;
        if self.sky_on {
            let cell = (1.0 / ROWS as f64) * (TAU / COLS as f64);
            let mut values = Vec::with_capacity(ROWS * COLS);
            for r in 0..ROWS {
                for c in 0..COLS {
                    let mut rgb = DVec3::ZERO;
                    for (a, b) in [(0.25, 0.25), (0.75, 0.25), (0.25, 0.75), (0.75, 0.75)] {
                        let z = (r as f64 + a) / ROWS as f64;
                        let phi = (c as f64 + b) / COLS as f64 * TAU;
                        rgb += self.sky_local(local_direction(z, phi)) * 0.25;
                    }
                    sky_integral += rgb * cell;
                    values.push(weight_of(rgb));
                }
            }
            let mean = values.iter().sum::<f64>() / values.len() as f64;
            if mean > 0.0 && mean.is_finite() {
                let floored: Vec<f64> = values.iter().map(|v| v + 1e-3 * mean).collect();
                self.distribution = Piecewise2D::new(&floored, COLS, ROWS, [(0.0, TAU), (0.0, 1.0)]).ok();
            }
        }
        let sun_integral = if self.sun_on { self.sun_local(self.sun, 0.0) * (TAU * (1.0 - self.cos_cut)) } else { DVec3::ZERO };
        let (ys, yn) = (weight_of(sky_integral), weight_of(sun_integral));
        self.sky_weight = match (self.distribution.is_some(), self.sun_on && yn > 0.0) {
            (true, true) => (ys / (ys + yn)).clamp(0.1, 0.9),
            (true, false) => 1.0,
            (false, true) => 0.0,
            (false, false) => {
                self.sun_on = false;
                0.0
            }
        };
        self.integral = (sky_integral + sun_integral).as_vec3();
    }

    /// The sky's radiance towards the local unit direction v (0 below the horizon).
    fn sky_local(&self, v: DVec3) -> DVec3 {
        if !self.sky_on || v.z < 0.0 {
            return DVec3::ZERO;
        }
        let cos_t = v.z;
        let gamma = unit_angle(self.sun, v);
        let cos_g = gamma.cos();
        let cos_g2 = cos_g * cos_g;
        let mut out = DVec3::ZERO;
        for c in 0..3 {
            let [a, b, cc, d, e, f, g, h, i] = self.sky_params[c];
            let c1 = 1.0 + a * (b / (cos_t + 0.01)).exp();
            let chi = (1.0 + cos_g2) / (1.0 + i * i - 2.0 * i * cos_g).powf(1.5);
            let c2 = cc + d * (e * gamma).exp() + f * cos_g2 + g * chi + h * cos_t.max(0.0).sqrt();
            out[c] = c1 * c2 * self.sky_rad[c];
        }
        out
    }

    /// The sun's radiance towards local v at angle γ from its centre, v inside the disk.
    fn sun_local(&self, v: DVec3, gamma: f64) -> DVec3 {
        let Some(poly) = &self.sun_poly else { return self.sun_flat };
        let elevation = FRAC_PI_2 - v.z.clamp(-1.0, 1.0).acos();
        let segment = (((2.0 * elevation / PI).max(0.0).cbrt() * 45.0).floor() as usize).min(44);
        let x = elevation - FRAC_PI_2 * (segment as f64 / 45.0).powi(3);
        let s = gamma.sin();
        let cos_psi = (1.0 - s * s / self.sin2_half).max(0.0).sqrt();
        let mut out = DVec3::ZERO;
        for c in 0..3 {
            let base = &poly[(segment * 3 + c) * 24..(segment * 3 + c + 1) * 24];
            let mut xk = 1.0;
            for k in 0..4 {
                let mut pj = 1.0;
                for j in 0..6 {
                    out[c] += xk * pj * base[k * 6 + j];
                    pj *= cos_psi;
                }
                xk *= x;
            }
        }
        out
    }

    /// Radiance towards the local unit direction v.
    pub fn eval_local(&self, v: DVec3) -> DVec3 {
        if !self.active || v.z < 0.0 {
            return DVec3::ZERO;
        }
        let mut out = self.sky_local(v);
        if self.sun_on && self.sun.dot(v) >= self.cos_cut {
            out += self.sun_local(v, unit_angle(self.sun, v));
        }
        out
    }

    #[inline]
    fn local(&self, d: Vec3) -> DVec3 {
        self.to_local.transform_vector3(d).as_dvec3().normalize_or_zero()
    }

    /// Radiance arriving from the world direction d (an escaped ray's direction).
    pub fn eval(&self, d: Vec3) -> Vec3 {
        let v = self.local(d);
        if v == DVec3::ZERO {
            return Vec3::ZERO;
        }
        self.eval_local(v).as_vec3()
    }

    /// The sky table's solid-angle density at local v.
    fn sky_pdf(&self, v: DVec3) -> f64 {
        let Some(dist) = &self.distribution else { return 0.0 };
        if v.z < 0.0 {
            return 0.0;
        }
        let mut phi = v.y.atan2(v.x);
        if phi < 0.0 {
            phi += TAU;
        }
        dist.pdf(DVec2::new(phi.min(TAU * (1.0 - f64::EPSILON)), v.z.min(1.0)))
    }

    /// The sun cone's solid-angle density at local v.
    fn sun_pdf(&self, v: DVec3) -> f64 {
        if self.sun_on && self.sun.dot(v) >= self.cos_cut {
            1.0 / (TAU * (1.0 - self.cos_cut))
        } else {
            0.0
        }
    }

    fn pdf_local(&self, v: DVec3) -> f64 {
        self.sky_weight * self.sky_pdf(v) + (1.0 - self.sky_weight) * self.sun_pdf(v)
    }

    /// Solid-angle density of `sample_direction` for the world direction d.
    pub fn pdf_direction(&self, d: Vec3) -> f32 {
        let v = self.local(d);
        if v == DVec3::ZERO {
            return 0.0;
        }
        self.pdf_local(v) as f32
    }

    /// A local direction by the mixture (sky table or sun cone).
    fn sample_local(&self, u: DVec2) -> Option<DVec3> {
        if !self.active {
            return None;
        }
        if u.x < self.sky_weight {
            let dist = self.distribution.as_ref()?;
            let (p, _) = dist.sample(DVec2::new(u.x / self.sky_weight, u.y));
            Some(local_direction(p.y, p.x))
        } else if self.sun_on {
            let ux = ((u.x - self.sky_weight) / (1.0 - self.sky_weight)).clamp(0.0, 1.0);
            let z = 1.0 - ux * (1.0 - self.cos_cut);
            let phi = TAU * u.y;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let (t, b) = self.sun.any_orthonormal_pair();
            Some((t * (r * phi.cos()) + b * (r * phi.sin()) + self.sun * z).normalize())
        } else {
            None
        }
    }

    /// A world direction towards the emitter: (direction, radiance, solid-angle pdf).
    pub fn sample_direction(&self, u: Vec2) -> Option<(Vec3, Vec3, f32)> {
        let v = self.sample_local(u.as_dvec2())?;
        let radiance = self.eval_local(v);
        let pdf = self.pdf_local(v);
        if !(pdf > 0.0) || radiance == DVec3::ZERO {
            return None;
        }
        let wi = self.to_world.transform_vector3(v.as_vec3()).normalize_or_zero();
        if wi == Vec3::ZERO {
            return None;
        }
        Some((wi, radiance.as_vec3(), pdf as f32))
    }

    /// ∫ L dω per channel.
    pub fn integral(&self) -> Vec3 {
        self.integral
    }

    /// The local unit direction to the sun.
    pub fn sun_local_direction(&self) -> DVec3 {
        self.sun
    }

    /// The world direction to the sun.
    pub fn sun_world_direction(&self) -> Vec3 {
        self.to_world.transform_vector3(self.sun.as_vec3()).normalize_or_zero()
    }
}

/// The local direction of (z = cos θ, φ).
fn local_direction(z: f64, phi: f64) -> DVec3 {
    let r = (1.0 - z * z).max(0.0).sqrt();
    DVec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// A non-negative sampling weight of an RGB value: its luminance, or the mean of its
/// positive channels when that is not positive.
fn weight_of(rgb: DVec3) -> f64 {
    let y = rgb.dot(LUMINANCE);
    let y = if y > 0.0 { y } else { (rgb.x.max(0.0) + rgb.y.max(0.0) + rgb.z.max(0.0)) / 3.0 };
    if y.is_finite() {
        y
    } else {
        0.0
    }
}

impl Emission for SunskyLight {
    fn is_environment(&self) -> bool {
        true
    }
    #[inline]
    fn sample(&self, _ctx: &LightContext, x: Vec3, u: Vec2, _u_choice: f32) -> Option<LightSample> {
        let (wi, radiance, pdf) = self.sample_direction(u)?;
        Some(LightSample { wi, p: x + wi, radiance, pdf, delta: false, infinite: true })
    }
    #[inline]
    fn pdf_direction(&self, d: Vec3) -> f32 {
        SunskyLight::pdf_direction(self, d)
    }
    #[inline]
    fn eval_direction(&self, d: Vec3) -> Vec3 {
        self.eval(d)
    }
    fn power(&self, _ctx: &LightContext, scene_radius: f32) -> Vec3 {
        self.integral * (std::f32::consts::PI * scene_radius * scene_radius)
    }
    fn samples_rays(&self) -> bool {
        true
    }
    /// A particle from the sky or the sun (for `ptracer`), as Mitsuba's: a direction by this
    /// emitter's sampler, entering the scene's bounding sphere from its perpendicular disk;
    /// weight L·πr²/p.
    #[inline]
    fn sample_ray(&self, _ctx: &LightContext, sphere: &BoundingSphere, u_pos: Vec2, _u_choice: f32, u_dir: Vec2) -> Option<RaySample> {
        sphere.ray_from_sky(self.sample_direction(u_dir)?, u_pos)
    }
}

/// The `sunsky` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<SunskyLight>> {
    let to_world = props.transform("to_world")?.unwrap_or_default();
    const TIME: [&str; 9] = ["latitude", "longitude", "timezone", "year", "month", "day", "hour", "minute", "second"];
    let sun = match props.opt_vector("sun_direction")? {
        Some(d) => {
            if let Some(name) = TIME.iter().find(|n| props.has(n)) {
                let p = props.get(name).unwrap();
                return Err(p.loc.err(format!("sunsky: both \"sun_direction\" and the time/location parameter \"{name}\" are given; give one or the other")));
            }
            if !(d.is_finite() && d.length() > 0.0) {
                return Err(props.err("sunsky: sun_direction must be a finite non-zero vector"));
            }
            SunPosition::Direction(d)
        }
        None => {
            let def = SunTime::default();
            let int32 = |name: &str, default: i32, min: i64| -> SceneResult<i32> {
                let v = props.int(name, default as i64)?;
                // (bounded so that the Julian-day arithmetic cannot overflow)
                if v < min || v > 1_000_000 {
                    return Err(props
                        .get(name)
                        .map_or_else(|| props.err(name.to_string()), |p| p.loc.err(format!("sunsky: \"{name}\" = {v} is out of range"))));
                }
                Ok(v as i32)
            };
            let float = |name: &str, default: f32| -> SceneResult<f32> {
                let v = props.float(name, default)?;
                if !v.is_finite() {
                    return Err(props.get(name).unwrap().loc.err(format!("sunsky: \"{name}\" must be finite")));
                }
                Ok(v)
            };
            SunPosition::Time(SunTime {
                latitude: float("latitude", def.latitude)?,
                longitude: float("longitude", def.longitude)?,
                timezone: float("timezone", def.timezone)?,
                year: int32("year", def.year, -1_000_000)?,
                month: int32("month", def.month, 0)?,
                day: int32("day", def.day, 0)?,
                hour: float("hour", def.hour)?,
                minute: float("minute", def.minute)?,
                second: float("second", def.second)?,
            })
        }
    };
    let albedo = match props.spectrum(cx, "albedo", SpectrumParam::uniform(0.3))? {
        SpectrumParam::Value(s) => {
            let rgb = spectrum_to_rgb(&s, SpectrumRole::Unbounded).map_err(|e| props.err(format!("sunsky albedo: {e}")))?;
            let raw = match props.get("albedo").map(|p| &p.value) {
                Some(Value::Rgb(c)) => *c,
                Some(Value::Float(v)) => [*v as f32; 3],
                _ => rgb,
            };
            if let Some(a) = raw.iter().find(|a| !(0.0..=1.0).contains(*a)) {
                return Err(props.get("albedo").unwrap().loc.err(format!("sunsky: albedo values must be in [0, 1], got {a}")));
            }
            rgb
        }
        SpectrumParam::Texture(_) => {
            return Err(props.get("albedo").unwrap().loc.err("sunsky: the albedo must be a constant spectrum (Mitsuba refuses a spatially varying one)"))
        }
    };
    let params = SunskyParams {
        turbidity: props.float("turbidity", 3.0)?,
        albedo,
        sun,
        sun_scale: props.float("sun_scale", 1.0)?,
        sky_scale: props.float("sky_scale", 1.0)?,
        sun_aperture: props.float("sun_aperture", 0.5358)?,
        complex_sun: props.bool("complex_sun", false)?,
    };
    SunskyLight::new(&params, &to_world).map(Ok).map_err(|m| props.err(format!("sunsky: {m}")))
}

#[cfg(test)]
#[path = "sunsky_tests.rs"]
mod tests;
