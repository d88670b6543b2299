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
//! Sun position (date/location): the PSA algorithm of Blanco-Muriel et al. ("Computing the
//! solar vector", Solar Energy 70(5), 2001) as Mitsuba evaluates it, in f32 (its Julian date
//! is rounded to f32, a quarter of a day at this epoch, which moves the sun by ≈ 0.25°; the
//! hour also enters the sidereal time exactly; its c₀ + c₁n terms fused as Mitsuba's build
//! evaluates them): zenith θ_s (with the parallax correction)
//! and azimuth φ_s − π, the local direction (sin θ_s cos φ_s, sin θ_s sin φ_s, cos θ_s).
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

use super::types::{Emission, LightContext, LightSample};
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

/// Date, time and place of the sun-position algorithm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SunTime {
    pub latitude: f32,
    pub longitude: f32,
    pub timezone: f32,
    pub year: i32,
    pub month: i32,
    pub day: i32,
    pub hour: f32,
    pub minute: f32,
    pub second: f32,
}

impl Default for SunTime {
    fn default() -> Self {
        SunTime { latitude: 35.6894, longitude: 139.6917, timezone: 9.0, year: 2010, month: 7, day: 10, hour: 15.0, minute: 0.0, second: 0.0 }
    }
}

impl SunTime {
    /// (zenith angle θ_s, azimuth φ_s) of the sun in the local frame (radians), by the PSA
    /// algorithm in f32 (see the header; its published constants, rounded to f32 as
    /// Mitsuba's f32 literals are).
    #[allow(clippy::excessive_precision)]
    pub fn sun_angles(&self) -> (f32, f32) {
        // time of day in UT hours and the days elapsed since JD 2451545.0 (f32, as Mitsuba)
        let dec_hours = self.hour - self.timezone + (self.minute + self.second / 60.0) / 60.0;
        // (in i64: the same integers as Mitsuba's i32 wherever those do not overflow)
        let (y, m, d) = (self.year as i64, self.month as i64, self.day as i64);
        let aux1 = (m - 14) / 12;
        let aux2 = (1461 * (y + 4800 + aux1)) / 4 + (367 * (m - 2 - 12 * aux1)) / 12 - (3 * ((y + 4900 + aux1) / 100)) / 4 + d - 32075;
        let julian = aux2 as f32 - 0.5 + dec_hours / 24.0;
        let n = julian - 2_451_545.0;
        // ecliptic coordinates (the linear terms fused, c₀ + c₁n in one rounding, as
        // Mitsuba's build evaluates them: it matters at 1e-5 rad)
        let omega = (-0.001_039_459_4f32).mul_add(n, 2.1429);
        let mean_longitude = 0.017_202_791_698f32.mul_add(n, 4.895_063);
        let anomaly = 0.017_201_969_9f32.mul_add(n, 6.240_06);
        let ecl_longitude =
            mean_longitude + 0.033_416_07f32 * anomaly.sin() + 0.000_348_94f32 * (2.0 * anomaly).sin() - 0.000_113_4f32 - 0.000_020_3f32 * omega.sin();
        let ecl_obliquity = 0.409_092_8f32 - 6.214e-9f32 * n + 0.000_039_6f32 * omega.cos();
        // celestial coordinates
        let sin_l = ecl_longitude.sin();
        let mut right_ascension = (ecl_obliquity.cos() * sin_l).atan2(ecl_longitude.cos());
        if right_ascension < 0.0 {
            right_ascension += std::f32::consts::TAU;
        }
        let declination = (ecl_obliquity.sin() * sin_l).asin();
        // local coordinates
        let gmst = 0.065_709_828_3f32.mul_add(n, 6.697_424_324_2) + dec_hours;
        let lmst = (gmst * 15.0 + self.longitude) * (std::f32::consts::PI / 180.0);
        let lat = self.latitude * (std::f32::consts::PI / 180.0);
        let (sin_lat, cos_lat) = (lat.sin(), lat.cos());
        let hour_angle = lmst - right_ascension;
        let cos_ha = hour_angle.cos();
        let mut zenith = (cos_lat * cos_ha * declination.cos() + declination.sin() * sin_lat).acos();
        let mut azimuth = (-hour_angle.sin()).atan2(declination.tan() * cos_lat - sin_lat * cos_ha);
        if azimuth < 0.0 {
            azimuth += std::f32::consts::TAU;
        }
        // parallax: Earth's mean radius over the astronomical unit (km)
        zenith += (6371.01f64 / 149_597_890.0) as f32 * zenith.sin();
        (zenith, azimuth - std::f32::consts::PI)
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
mod tests {
    //! Values: Mitsuba 3.9.1 scalar_rgb, printed by scripts/sunsky_reference_values.py (the
    //! world sun direction Mitsuba reports as `sun_direction`, and `emitter.eval` with
    //! si.wi = −d at 20 directions per set: 4 in the sun's disk, 14 random, 2 near the sun).
    use super::*;
    use crate::mc::chi2::{sidak_alpha, test_sphere_sampler_range};
    use crate::render::World;

    /// Chi-square tests in this module (Šidák).
    const CHI2_TESTS: usize = 2;

    /// Set A: {'type': 'sunsky', 'sun_direction': [0.3, 0.5, 0.6]}
    const SUN_A: [f64; 3] = [3.585685790e-01, 5.976142883e-01, 7.171371579e-01];
    const EVAL_A: [([f64; 3], [f64; 3]); 20] = [
        ([3.585685849291e-01, 5.976142982810e-01, 7.171371698581e-01], [2.140678125e+04, 1.760821289e+04, 1.301430664e+04]),
        ([3.593563308601e-01, 5.982804907838e-01, 7.161867646210e-01], [2.140678125e+04, 1.760821289e+04, 1.301430762e+04]),
        ([3.611520283762e-01, 5.973226415508e-01, 7.160830079611e-01], [2.140678125e+04, 1.760821289e+04, 1.301430762e+04]),
        ([3.549005937077e-01, 5.989845455030e-01, 7.178182798136e-01], [2.140678125e+04, 1.760821289e+04, 1.301430664e+04]),
        ([-4.161485846805e-01, -9.076288246873e-01, 5.504790700167e-02], [1.562644541e-01, 2.179521173e-01, 2.702537179e-01]),
        ([8.609125160530e-01, -3.161781316167e-01, -3.985737432279e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
        ([7.962798625139e-01, 5.801501477532e-01, 1.713598162251e-01], [1.488463432e-01, 2.092368901e-01, 2.875719965e-01]),
        ([-8.007977409319e-01, -2.517527977447e-02, 5.984055342379e-01], [3.048381582e-02, 5.811866745e-02, 1.145618111e-01]),
        ([-5.664699478426e-01, -1.928453882693e-01, -8.012006330592e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
        ([-5.704487915048e-01, -8.147225894727e-01, -1.039965310650e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
        ([-9.707814428983e-01, 2.077708286064e-01, 1.200611215360e-01], [1.010857821e-01, 1.557396352e-01, 2.263511121e-01]),
        ([-7.243855170020e-02, -9.752822294358e-01, -2.087515968186e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
        ([-3.159481829498e-02, 7.381251632022e-02, -9.967715284314e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
        ([-3.522076937986e-01, -7.213806060762e-01, -5.962883208702e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
        ([7.954730807583e-01, -6.054980955251e-01, -2.438512055182e-02], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
        ([8.300518614831e-01, -5.477433012595e-01, -1.048388438212e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
        ([8.968584952399e-02, 5.178442922690e-02, -9.946229543323e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
        ([3.695146004303e-02, 6.594478257473e-01, -7.508416309168e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
        ([3.585333090543e-01, 6.083311539843e-01, 7.080869109020e-01], [1.827503443e-01, 2.073546946e-01, 2.345747352e-01]),
        ([3.574217772838e-01, 6.570951211152e-01, 6.636834146865e-01], [1.832206994e-01, 2.093159854e-01, 2.432526648e-01]),
    ];
    /// Set B: {'type': 'sunsky', 'turbidity': 6.5, 'albedo': {'type': 'rgb', 'value': [0.1, 0.5, 0.8]}, 'complex_sun': True, 'sun_aperture': 3.0, 'sky_scale': 0.7, 'sun_scale': 1.3, 'to_world': 'rotate(axis [0.28221626051507914, 0.9407208683835973, 0.18814417367671946], 35°)'}
    const SUN_B: [f64; 3] = [3.969728053e-01, 5.918259621e-01, 7.015373111e-01];
    const EVAL_B: [([f64; 3], [f64; 3]); 20] = [
        ([3.969728099604e-01, 5.918259690719e-01, 7.015373193810e-01], [9.457783203e+02, 7.971538696e+02, 6.284235229e+02]),
        ([3.973124516427e-01, 5.857136607760e-01, 7.064575877928e-01], [9.276315308e+02, 7.793575439e+02, 6.114248657e+02]),
        ([4.073497008429e-01, 5.971371892331e-01, 6.910089713296e-01], [8.575692749e+02, 7.079590454e+02, 5.401691895e+02]),
        ([3.812424165826e-01, 5.850943341885e-01, 7.157645142774e-01], [7.240758667e+02, 5.768046265e+02, 4.152796936e+02]),
        ([5.356765487563e-01, -8.427979727335e-01, 5.236613666156e-02], [3.115718253e-02, 6.842858344e-02, 1.282053590e-01]),
        ([6.312612942956e-01, -2.066464388525e-01, 7.475335628811e-01], [2.847648226e-02, 4.668669030e-02, 8.442632109e-02]),
        ([-4.191036342358e-02, 4.204106194484e-01, 9.063655071177e-01], [1.016241834e-01, 1.293398440e-01, 1.682754308e-01]),
        ([-8.004899976912e-01, 2.406682118466e-01, -5.489030655798e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
        ([9.589898513664e-02, -8.945719466755e-01, -4.365139366285e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
        ([-1.335623993062e-01, 6.118426257762e-01, 7.796215022528e-01], [1.303697973e-01, 1.661283225e-01, 2.089019418e-01]),
        ([-7.907238872769e-01, -4.747483990863e-01, 3.864837534162e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
        ([-9.729280694359e-01, -2.261727002052e-01, -4.750664570055e-02], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
        ([8.548090683543e-01, 4.688159780233e-01, -2.225152475883e-01], [7.503491640e-02, 1.264146417e-01, 1.991628259e-01]),
        ([-2.321999824551e-01, -1.576211807136e-01, 9.598118208994e-01], [3.210219368e-02, 5.855732039e-02, 1.068472192e-01]),
        ([-6.769816802997e-01, -4.803132694871e-01, 5.576692278522e-01], [5.969946086e-02, 1.196656972e-01, 1.953088641e-01]),
        ([-1.061412298953e-01, -1.733867137795e-01, -9.791175040827e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
        ([-9.234177911668e-03, -3.555196193329e-01, 9.346232022733e-01], [2.534645051e-02, 4.802481085e-02, 9.138300270e-02]),
        ([6.986439528508e-01, -2.582772343961e-02, 7.150031858999e-01], [3.966628760e-02, 5.813469365e-02, 9.536458552e-02]),
        ([3.957490752703e-01, 6.499712363489e-01, 6.487835242527e-01], [4.362897873e-01, 4.568586946e-01, 4.048006237e-01]),
        ([3.957031743243e-01, 6.510153815193e-01, 6.477638233607e-01], [4.358627498e-01, 4.563612938e-01, 4.047151208e-01]),
    ];
    /// Set C: {'type': 'sunsky', 'latitude': 48.85, 'longitude': 2.35, 'timezone': 1.0, 'year': 2024, 'month': 12, 'day': 21, 'hour': 9.5, 'minute': 12.0, 'second': 30.0, 'turbidity': 9.3, 'albedo': 0.9, 'sun_aperture': 1.5}
    const SUN_C: [f64; 3] = [7.366696596e-01, -6.663149595e-01, 1.155086681e-01];
    const EVAL_C: [([f64; 3], [f64; 3]); 20] = [
        ([7.366696356371e-01, -6.663149378386e-01, 1.155086643651e-01], [1.461684265e+02, 6.508255005e+01, 1.887574959e+01]),
        ([7.342766587361e-01, -6.691659793265e-01, 1.142570809505e-01], [1.461682281e+02, 6.508200836e+01, 1.887559891e+01]),
        ([7.419579534331e-01, -6.605827109538e-01, 1.145813131634e-01], [1.461679230e+02, 6.508154297e+01, 1.887557983e+01]),
        ([7.354378081382e-01, -6.656702384814e-01, 1.265478722101e-01], [1.461676331e+02, 6.508193970e+01, 1.887663460e+01]),
        ([-5.995001766701e-01, 1.610007266701e-01, -7.840142244782e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
        ([-9.061456441728e-01, -1.355556786904e-01, -4.006553750064e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
        ([6.836952276723e-02, 9.355094414280e-01, -3.466232729574e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
        ([-7.596884436641e-01, 2.500915266999e-01, 6.002730185808e-01], [3.360361978e-02, 4.027860239e-02, 4.314324632e-02]),
        ([-2.342768701975e-01, -2.734867024144e-01, 9.329090907977e-01], [1.662614942e-02, 2.157124132e-02, 2.748872712e-02]),
        ([4.482863052311e-01, -8.912789244848e-01, -6.827347443505e-02], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
        ([3.247455547385e-02, -9.704442491754e-01, 2.391304298685e-01], [1.119343191e-01, 8.391817659e-02, 5.768071860e-02]),
        ([-6.545370202575e-01, 7.415919844622e-01, 1.470463113916e-01], [4.582829028e-02, 4.884160683e-02, 4.504380003e-02]),
        ([1.465501756748e-01, -9.698658299449e-01, -1.946363735662e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
        ([-8.594762270370e-01, -4.867574163242e-01, 1.561019948994e-01], [4.086568579e-02, 3.963241354e-02, 3.617201746e-02]),
        ([-7.389968419547e-01, 2.939259189182e-01, -6.062105424431e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
        ([5.498145588642e-01, -6.143027961665e-01, 5.659823543919e-01], [1.451084018e-01, 1.053668931e-01, 6.629884243e-02]),
        ([6.597743609908e-02, -7.743069417841e-01, 6.293613730051e-01], [5.918930098e-02, 5.429405719e-02, 4.800654575e-02]),
        ([9.814392352065e-01, -4.479655689457e-02, -1.864679492237e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
        ([7.361016900455e-01, -6.590953845733e-01, 1.541024852048e-01], [6.621131301e-01, 3.717409968e-01, 1.374270171e-01]),
        ([7.343135497844e-01, -6.505338834464e-01, 1.938795427351e-01], [6.325537562e-01, 3.570880592e-01, 1.359926611e-01]),
    ];

    fn axis_b() -> Vec3 {
        Vec3::new(0.3, 1.0, 0.2).normalize()
    }

    fn set_a() -> SunskyLight {
        let p = SunskyParams { sun: SunPosition::Direction(Vec3::new(0.3, 0.5, 0.6)), ..Default::default() };
        SunskyLight::new(&p, &Transform::default()).unwrap()
    }

    fn set_b() -> SunskyLight {
        let p = SunskyParams {
            turbidity: 6.5,
            albedo: [0.1, 0.5, 0.8],
            complex_sun: true,
            sun_aperture: 3.0,
            sky_scale: 0.7,
            sun_scale: 1.3,
            ..Default::default()
        };
        SunskyLight::new(&p, &Transform::rotate(axis_b(), 35.0).unwrap()).unwrap()
    }

    const SET_C_XML: &str = r#"<emitter type="sunsky">
        <float name="latitude" value="48.85"/> <float name="longitude" value="2.35"/>
        <float name="timezone" value="1"/> <integer name="year" value="2024"/>
        <integer name="month" value="12"/> <integer name="day" value="21"/>
        <float name="hour" value="9.5"/> <float name="minute" value="12"/> <float name="second" value="30"/>
        <float name="turbidity" value="9.3"/> <float name="albedo" value="0.9"/>
        <float name="sun_aperture" value="1.5"/></emitter>"#;

    fn load(xml: &str) -> crate::scene::error::SceneResult<World> {
        let scene = crate::scene::load_string(&format!(r#"<scene version="3.0.0">{xml}</scene>"#), std::path::Path::new("."), &[])?;
        Ok(World::new(&scene).unwrap_or_else(|e| panic!("{e}")))
    }

    /// |a − b| ≤ tol · max|b| per direction (channels compared together), zeros exact.
    fn check(name: &str, eval: impl Fn(Vec3) -> Vec3, table: &[([f64; 3], [f64; 3])], tol: f64) {
        let mut worst = 0.0f64;
        for (d, want) in table {
            let d = Vec3::new(d[0] as f32, d[1] as f32, d[2] as f32);
            let got = eval(d).as_dvec3();
            let want = DVec3::from(*want);
            if want == DVec3::ZERO {
                assert_eq!(got, DVec3::ZERO, "{name}: {d} should be black");
                continue;
            }
            let err = (got - want).abs().max_element() / want.abs().max_element();
            worst = worst.max(err);
            assert!(err <= tol, "{name}: eval({d}) = {got}, Mitsuba {want} (rel {err:.2e})");
        }
        eprintln!("{name}: worst relative difference to Mitsuba {worst:.2e}");
    }

    #[test]
    fn sunsky_eval_matches_mitsuba() {
        let (a, b) = (set_a(), set_b());
        check("A", |d| a.eval(d), &EVAL_A, 2e-4);
        check("B (complex sun, to_world)", |d| b.eval(d), &EVAL_B, 2e-4);
        let world = load(SET_C_XML).unwrap();
        check("C (date/location, XML)", |d| world.environment_radiance(d), &EVAL_C, 2e-4);
    }

    #[test]
    fn sunsky_sun_direction_matches_mitsuba() {
        let dirs = [(set_a().sun_world_direction(), SUN_A), (set_b().sun_world_direction(), SUN_B)];
        let p = SunskyParams {
            turbidity: 9.3,
            albedo: [0.9; 3],
            sun_aperture: 1.5,
            sun: SunPosition::Time(SunTime {
                latitude: 48.85,
                longitude: 2.35,
                timezone: 1.0,
                year: 2024,
                month: 12,
                day: 21,
                hour: 9.5,
                minute: 12.0,
                second: 30.0,
            }),
            ..Default::default()
        };
        let c = SunskyLight::new(&p, &Transform::default()).unwrap();
        for (i, (got, want)) in dirs.into_iter().chain([(c.sun_world_direction(), SUN_C)]).enumerate() {
            let err = (got.as_dvec3() - DVec3::from(want)).length();
            eprintln!("sun direction {i}: {got} vs Mitsuba {want:?}: |Δ| = {err:.2e}");
            // Mitsuba's PSA is f32 (at 2024 its mean longitude is ≈ 155 rad, f32 ulp 1.5e-5):
            // without the fused c₀ + c₁n set C is 1.5e-5 off, with them 5e-7 (numpy model)
            assert!(err < 2e-6, "set {i}: sun {got} vs Mitsuba {want:?}");
        }
    }

    /// The sky table alone (sun_scale 0): chi-square over the upper hemisphere in (z, φ)
    /// cells of 2 × 2 table cells, where the quadrature of the piecewise-constant pdf is
    /// exact; and ∫ pdf = 1.
    #[test]
    fn sunsky_sky_sampling_chi2() {
        let p = SunskyParams { sun: SunPosition::Direction(Vec3::new(0.6, -0.2, 0.35)), sun_scale: 0.0, turbidity: 2.2, ..Default::default() };
        let s = SunskyLight::new(&p, &Transform::default()).unwrap();
        assert_eq!(s.sky_weight, 1.0);
        let r = test_sphere_sampler_range(|u| s.sample_local(u).unwrap_or(DVec3::ZERO), |v| s.pdf_local(v), (0.0, 1.0), (ROWS / 2, COLS / 2), 1_000_000, 11);
        eprintln!("chi2 sunsky sky table: {r}");
        assert!(r.passes(sidak_alpha(0.01, CHI2_TESTS)), "{r}");
        let total = crate::mc::chi2::pdf_integral_sphere(|v| s.pdf_local(v), (ROWS, COLS));
        assert!((total - 1.0).abs() < 1e-9, "∫ pdf dω = {total}");
    }

    /// The whole mixture (sky table and sun cone), histogrammed in the sun's frame over its
    /// cone (sky samples elsewhere fall in the overflow cell with their expected count); the
    /// cone's density integrates to 1 exactly; pdf_direction is the mixture of the two.
    #[test]
    fn sunsky_mixture_sampling_chi2() {
        let p = SunskyParams { sun: SunPosition::Direction(Vec3::new(0.2, 0.4, 0.7)), sun_aperture: 6.0, complex_sun: true, ..Default::default() };
        let to_world = Transform::rotate(Vec3::new(1.0, 0.0, 0.0), -90.0).unwrap();
        let s = SunskyLight::new(&p, &to_world).unwrap();
        assert!(s.sky_weight > 0.1 && s.sky_weight < 0.9, "{}", s.sky_weight);
        let (t, b) = s.sun.any_orthonormal_pair();
        let to_cone = |v: DVec3| DVec3::new(v.dot(t), v.dot(b), v.dot(s.sun));
        let from_cone = |c: DVec3| t * c.x + b * c.y + s.sun * c.z;
        let r = test_sphere_sampler_range(
            |u| s.sample_local(u).map(to_cone).unwrap_or(DVec3::ZERO),
            |c| s.pdf_local(from_cone(c)),
            (s.cos_cut, 1.0),
            (8, 16),
            1_000_000,
            12,
        );
        eprintln!("chi2 sunsky mixture (sun cone chart): {r}");
        assert!(r.passes(sidak_alpha(0.01, CHI2_TESTS)), "{r}");
        // ∫ p_sun dω over its cone (midpoints in (z, φ) of the sun's frame; dz dφ = dω),
        // and nothing outside it
        let (nz, nphi) = (64, 64);
        let dz = (1.0 - s.cos_cut) / nz as f64;
        let mut cone = 0.0;
        for i in 0..nz {
            for j in 0..nphi {
                let (z, phi) = (s.cos_cut + (i as f64 + 0.5) * dz, (j as f64 + 0.5) / nphi as f64 * TAU);
                cone += s.sun_pdf(from_cone(local_direction(z, phi))) * dz * TAU / nphi as f64;
            }
        }
        assert!((cone - 1.0).abs() < 1e-6, "∫ p_sun dω = {cone}");
        assert_eq!(s.sun_pdf(from_cone(local_direction(s.cos_cut - 1e-6, 0.3))), 0.0);
        let sky = crate::mc::chi2::pdf_integral_sphere(|v| s.sky_pdf(v), (ROWS, COLS));
        assert!((sky - 1.0).abs() < 1e-9, "∫ p_sky dω = {sky}");
        // world-space queries: sample and pdf_direction agree, radiance is eval, support
        // (a world direction rounded to f32 can cross the sun's rim, where the cone's pdf
        // steps and the limb-darkened radiance has an infinite slope: a few per mille may)
        let mut rng = crate::mc::rng::Pcg32::for_sample(3, 0, 0);
        let (n, mut mismatched) = (20_000, 0);
        for _ in 0..n {
            let u = Vec2::new(rng.next_f32(), rng.next_f32());
            if let Some((wi, l, pdf)) = s.sample_direction(u) {
                let q = s.pdf_direction(wi);
                if (q - pdf).abs() > 1e-4 * pdf || (s.eval(wi) - l).abs().max_element() > 1e-4 * l.abs().max_element() {
                    mismatched += 1;
                }
            }
            let d = crate::mc::warp::uniform_sphere(DVec2::new(rng.next_f64(), rng.next_f64())).as_vec3();
            let v = s.local(d);
            let want = s.sky_weight * s.sky_pdf(v) + (1.0 - s.sky_weight) * s.sun_pdf(v);
            assert!(((s.pdf_direction(d) as f64) - want).abs() <= 1e-6 * want.max(1e-3));
            if s.eval(d) != Vec3::ZERO {
                assert!(s.pdf_direction(d) > 0.0, "radiance without density at {d}");
            }
        }
        assert!(mismatched <= n / 500, "{mismatched} of {n} samples disagree with pdf_direction / eval");
    }

    /// A sun below the horizon: nothing at all (sky included), as Mitsuba.
    #[test]
    fn sunsky_sun_below_the_horizon_is_black() {
        let p = SunskyParams { sun: SunPosition::Direction(Vec3::new(0.3, 0.2, -0.1)), ..Default::default() };
        let s = SunskyLight::new(&p, &Transform::default()).unwrap();
        assert_eq!(s.eval(Vec3::Z), Vec3::ZERO);
        assert!(s.sample_direction(Vec2::new(0.3, 0.6)).is_none());
        assert_eq!(s.integral(), Vec3::ZERO);
    }

    #[test]
    fn sunsky_bad_parameters_are_refused() {
        for (body, want) in [
            (r#"<vector name="sun_direction" x="0" y="1" z="1"/><float name="hour" value="9"/>"#, "hour"),
            (r#"<float name="turbidity" value="11"/>"#, "turbidity"),
            (r#"<float name="albedo" value="1.5"/>"#, "albedo"),
            (r#"<rgb name="albedo" value="0.2, -0.1, 0.3"/>"#, "albedo"),
            (r#"<float name="sun_aperture" value="0"/>"#, "sun_aperture"),
            (r#"<float name="sun_scale" value="-1"/>"#, "sun_scale"),
            (r#"<string name="hour" value="9"/>"#, "hour"),
            (r#"<float name="sun_radius" value="1"/>"#, "sun_radius"),
            (r#"<integer name="year" value="2000000000"/>"#, "year"),
            (r#"<texture type="checkerboard" name="albedo"/>"#, "albedo"),
        ] {
            let err = match load(&format!(r#"<emitter type="sunsky">{body}</emitter>"#)) {
                Ok(_) => panic!("{body} accepted"),
                Err(e) => e.to_string(),
            };
            assert!(err.contains(want) && err.contains(":1"), "{body}: {err}");
        }
    }
}
