//! Spectra to linear sRGB, as Mitsuba 3's RGB variants (`scalar_rgb`, `llvm_ad_rgb`) convert
//! them when they read a scene file, so that a scene renders with the colours Mitsuba gives it.
//!
//! A sampled spectrum v(λ) (piecewise linear between its samples, 0 outside them) becomes
//!
//!   XYZ = N · Σᵢ v(λᵢ) · (x̄, ȳ, z̄)(λᵢ) · [D65(λᵢ)/N₆₅] · Δ,   λᵢ = 360 + 470·i/999 nm, i = 0..999,
//!
//! a 1000-point sum for ∫ v (x̄, ȳ, z̄) [D65] dλ over [360, 830] nm with weight Δ = 470/1000 nm
//! (Mitsuba's; as the points are 470/999 nm apart the sum is ≈ 0.999 × the integral), where
//! the λᵢ outside [first, last] sample are skipped, x̄ȳz̄ (CIE 1931 2°) and D65 are linear
//! between their 5 nm tabulation, N = 1/106.7502593994140625 (≈ 1/∫ȳ) and N₆₅ = 98.99741751876255
//! (so that the sum for D65 itself has Y ≈ 1). The D65 weight is applied to reflectances and
//! other unbounded non-emissive quantities (a reflectance is seen under the sRGB white, D65),
//! not to emission. Then
//!
//!   RGB = M · XYZ,   M = the XYZ → linear sRGB (Rec. 709 primaries, D65 white) matrix,
//!
//! clamped: to [0, 1] for a reflectance, to [0, ∞) otherwise (Mitsuba warns; we clamp quietly).
//!
//! The other forms: `<rgb>` is taken as is (for emitters too). A constant c is (c, c, c) for a
//! reflectance or an unbounded quantity; for an emitter, a `<spectrum value="c"/>` is a flat
//! (equal-energy) spectrum, c · M·(1, 1, 1), which is not white in sRGB — but a `<float>`, an
//! `<integer>`, a `<spectrum type="uniform">` or the default there is the grey (c, c, c), and
//! the loader stores those as `Spectrum::Rgb([c; 3])`. A black body cannot be rendered by
//! Mitsuba's RGB variants (the scene loads; evaluating it throws "Not implemented for
//! non-spectral modes"), so it is an error here.
//!
//! Numbers Mitsuba 3.9 (`scalar_rgb`) gives, reproduced by the tests below:
//! - emitter `<spectrum name="radiance" value="400:0, 500:8, 600:15.6, 700:18.4"/>`
//!   → (20.7108, 10.8546, 2.77115);
//! - reflectance `<spectrum value="400:0.78, 500:0.78, 600:0.78, 700:0.78"/>`
//!   → (0.776367, 0.77981, 0.776029);
//! - emitter `<spectrum name="radiance" value="5"/>` → (6.02397, 4.74146, 4.54458) = 5·M·(1, 1, 1);
//!   `<float name="radiance" value="5"/>` → (5, 5, 5).

use crate::scene::spectrum::Spectrum;

/// How a spectrum is used, which decides Mitsuba's conversion rules.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpectrumRole {
    /// A reflectance or transmittance: D65-weighted, clamped to [0, 1].
    Reflectance,
    /// A non-emissive quantity that may exceed 1 (an index of refraction, an absorption
    /// coefficient): D65-weighted, clamped to ≥ 0.
    Unbounded,
    /// Radiance, intensity or irradiance: no D65 weight, clamped to ≥ 0; a uniform spectrum c
    /// is c·xyz_to_srgb(1, 1, 1).
    Emission,
}

/// The linear sRGB value Mitsuba's RGB variants use for `s` in the role `role`; an error for
/// what they cannot render (a black body).
pub fn spectrum_to_rgb(s: &Spectrum, role: SpectrumRole) -> Result<[f32; 3], String> {
    match s {
        Spectrum::Rgb(c) => Ok(*c),
        Spectrum::Uniform(v) => Ok(match role {
            SpectrumRole::Emission => to_f32(xyz_to_srgb([1.0; 3]).map(|c| *v as f64 * c)),
            SpectrumRole::Reflectance | SpectrumRole::Unbounded => [*v; 3],
        }),
        Spectrum::Sampled { wavelengths, values } => {
            if wavelengths.len() < 2 || wavelengths.len() != values.len() {
                return Err(format!("a sampled spectrum needs at least two wavelengths and as many values (got {} and {})", wavelengths.len(), values.len()));
            }
            let wl: Vec<f64> = wavelengths.iter().map(|&w| w as f64).collect();
            let v: Vec<f64> = values.iter().map(|&x| x as f64).collect();
            let d65 = role != SpectrumRole::Emission;
            let rgb = xyz_to_srgb(sampled_to_xyz(&wl, &v, d65));
            Ok(to_f32(match role {
                SpectrumRole::Reflectance => rgb.map(|c| c.clamp(0.0, 1.0)),
                SpectrumRole::Unbounded | SpectrumRole::Emission => rgb.map(|c| c.max(0.0)),
            }))
        }
        Spectrum::Blackbody { temperature } => Err(format!(
            "a black-body spectrum ({temperature} K) needs a spectral renderer: Mitsuba's RGB variants \
             cannot render it either (\"Not implemented for non-spectral modes\"); give the colour as <rgb>"
        )),
    }
}

/// CIE XYZ → linear sRGB (Rec. 709 primaries, D65 white), with Mitsuba's coefficients.
pub fn xyz_to_srgb(xyz: [f64; 3]) -> [f64; 3] {
    mat_vec(&XYZ_TO_SRGB, xyz)
}

/// Linear sRGB → CIE XYZ, with Mitsuba's coefficients (the inverse of [`xyz_to_srgb`] to
/// about 1e-6: both are published to six decimals).
pub fn srgb_to_xyz(rgb: [f64; 3]) -> [f64; 3] {
    mat_vec(&SRGB_TO_XYZ, rgb)
}

/// The wavelength range of the tables and of the sum, in nm.
const LAMBDA_MIN: f64 = 360.0;
const LAMBDA_MAX: f64 = 830.0;
/// Table entries: 360..=830 nm every 5 nm.
const N: usize = 95;
/// Points of the sum over [LAMBDA_MIN, LAMBDA_MAX].
const STEPS: usize = 1000;
/// 1/∫ȳ as Mitsuba computes it (MI_CIE_Y_NORMALIZATION, 1/106.7502593994140625).
const CIE_Y_NORMALIZATION: f64 = 1.0 / 106.750_259_399_414_06;
/// D65 is divided by this so that it integrates to a luminance of 1 (MI_CIE_D65_NORMALIZATION).
const D65_NORMALIZATION: f64 = 98.99741751876255;

/// Mitsuba keeps its coefficients and tables in single precision and computes in double:
/// rounding each through f32 reproduces its numbers to the last digit.
fn single(x: f64) -> f64 {
    x as f32 as f64
}

const XYZ_TO_SRGB: [[f64; 3]; 3] = [[3.240479, -1.537150, -0.498535], [-0.969256, 1.875991, 0.041556], [0.055648, -0.204043, 1.057311]];
const SRGB_TO_XYZ: [[f64; 3]; 3] = [[0.412453, 0.357580, 0.180423], [0.212671, 0.715160, 0.072169], [0.019334, 0.119193, 0.950227]];

fn mat_vec(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    m.map(|row| single(row[0]) * v[0] + single(row[1]) * v[1] + single(row[2]) * v[2])
}

fn to_f32(c: [f64; 3]) -> [f32; 3] {
    c.map(|x| x as f32)
}

/// A table on the 5 nm grid at λ, linear between entries, 0 outside [360, 830] nm.
fn table_at(table: &[f64; N], lambda: f64) -> f64 {
    if !(LAMBDA_MIN..=LAMBDA_MAX).contains(&lambda) {
        return 0.0;
    }
    let t = (lambda - LAMBDA_MIN) * ((N - 1) as f64 / (LAMBDA_MAX - LAMBDA_MIN));
    let i = (t as usize).min(N - 2);
    let f = t - i as f64;
    (1.0 - f) * single(table[i]) + f * single(table[i + 1])
}

/// The XYZ of the piecewise-linear spectrum (wl, v) (wl increasing, ≥ 2 entries), weighted by
/// the normalised D65 when `d65`: the 1000-point sum of the module header.
fn sampled_to_xyz(wl: &[f64], v: &[f64], d65: bool) -> [f64; 3] {
    let (first, last) = (wl[0], wl[wl.len() - 1]);
    let mut xyz = [0.0f64; 3];
    for i in 0..STEPS {
        let lambda = LAMBDA_MIN + (i as f64 / (STEPS - 1) as f64) * (LAMBDA_MAX - LAMBDA_MIN);
        if lambda < first || lambda > last {
            continue;
        }
        // the segment [wl[k], wl[k+1]] holding λ (the last one for λ = last)
        let k = (wl.partition_point(|&w| w <= lambda) - 1).min(wl.len() - 2);
        let (w0, w1) = (wl[k], wl[k + 1]);
        let value = ((lambda - w1) * v[k] + (w0 - lambda) * v[k + 1]) / (w0 - w1);
        let weight = if d65 { table_at(&D65, lambda) / D65_NORMALIZATION } else { 1.0 };
        let cmf = [table_at(&CIE_X, lambda), table_at(&CIE_Y, lambda), table_at(&CIE_Z, lambda)];
        for c in 0..3 {
            xyz[c] += cmf[c] * value * weight;
        }
    }
    let scale = (LAMBDA_MAX - LAMBDA_MIN) * CIE_Y_NORMALIZATION / STEPS as f64;
    xyz.map(|c| c * scale)
}

// Published data (CIE 015, 5 nm tables), transcribed.
#[rustfmt::skip]
mod tables {
    use super::N;
    /// x̄(λ): CIE 1931 2° colour matching function, 360..=830 nm every 5 nm.
    pub(super) const CIE_X: [f64; N] = [
        0.0001299, 0.0002321, 0.0004149, 0.0007416, 0.001368, 0.002236, 0.004243,
        0.00765, 0.01431, 0.02319, 0.04351, 0.07763, 0.13438, 0.21477,
        0.2839, 0.3285, 0.34828, 0.34806, 0.3362, 0.3187, 0.2908,
        0.2511, 0.19536, 0.1421, 0.09564, 0.05795001, 0.03201, 0.0147,
        0.0049, 0.0024, 0.0093, 0.0291, 0.06327, 0.1096, 0.1655,
        0.2257499, 0.2904, 0.3597, 0.4334499, 0.5120501, 0.5945, 0.6784,
        0.7621, 0.8425, 0.9163, 0.9786, 1.0263, 1.0567, 1.0622,
        1.0456, 1.0026, 0.9384, 0.8544499, 0.7514, 0.6424, 0.5419,
        0.4479, 0.3608, 0.2835, 0.2187, 0.1649, 0.1212, 0.0874,
        0.0636, 0.04677, 0.0329, 0.0227, 0.01584, 0.01135916, 0.008110916,
        0.005790346, 0.004109457, 0.002899327, 0.00204919, 0.001439971, 0.0009999493, 0.0006900786,
        0.0004760213, 0.0003323011, 0.0002348261, 0.0001661505, 0.000117413, 0.00008307527, 0.00005870652,
        0.00004150994, 0.00002935326, 0.00002067383, 0.00001455977, 0.00001025398, 0.000007221456, 0.000005085868,
        0.000003581652, 0.000002522525, 0.000001776509, 0.000001251141,
    ];
    /// ȳ(λ), same grid.
    pub(super) const CIE_Y: [f64; N] = [
        0.000003917, 0.000006965, 0.00001239, 0.00002202, 0.000039, 0.000064, 0.00012,
        0.000217, 0.000396, 0.00064, 0.00121, 0.00218, 0.004, 0.0073,
        0.0116, 0.01684, 0.023, 0.0298, 0.038, 0.048, 0.06,
        0.0739, 0.09098, 0.1126, 0.13902, 0.1693, 0.20802, 0.2586,
        0.323, 0.4073, 0.503, 0.6082, 0.71, 0.7932, 0.862,
        0.9148501, 0.954, 0.9803, 0.9949501, 1.0, 0.995, 0.9786,
        0.952, 0.9154, 0.87, 0.8163, 0.757, 0.6949, 0.631,
        0.5668, 0.503, 0.4412, 0.381, 0.321, 0.265, 0.217,
        0.175, 0.1382, 0.107, 0.0816, 0.061, 0.04458, 0.032,
        0.0232, 0.017, 0.01192, 0.00821, 0.005723, 0.004102, 0.002929,
        0.002091, 0.001484, 0.001047, 0.00074, 0.00052, 0.0003611, 0.0002492,
        0.0001719, 0.00012, 0.0000848, 0.00006, 0.0000424, 0.00003, 0.0000212,
        0.00001499, 0.0000106, 0.0000074657, 0.0000052578, 0.0000037029, 0.0000026078, 0.0000018366,
        0.0000012934, 0.00000091093, 0.00000064153, 0.00000045181,
    ];
    /// z̄(λ), same grid.
    pub(super) const CIE_Z: [f64; N] = [
        0.0006061, 0.001086, 0.001946, 0.003486, 0.006450001, 0.01054999, 0.02005001,
        0.03621, 0.06785001, 0.1102, 0.2074, 0.3713, 0.6456, 1.0390501,
        1.3856, 1.62296, 1.74706, 1.7826, 1.77211, 1.7441, 1.6692,
        1.5281, 1.28764, 1.0419, 0.8129501, 0.6162, 0.46518, 0.3533,
        0.272, 0.2123, 0.1582, 0.1117, 0.07824999, 0.05725001, 0.04216,
        0.02984, 0.0203, 0.0134, 0.008749999, 0.005749999, 0.0039, 0.002749999,
        0.0021, 0.0018, 0.001650001, 0.0014, 0.0011, 0.001, 0.0008,
        0.0006, 0.00034, 0.00024, 0.00019, 0.0001, 0.00004999999, 0.00003,
        0.00002, 0.00001, 0.0, 0.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0,
    ];
    /// CIE standard illuminant D65, relative spectral power (100 at 560 nm), same grid.
    pub(super) const D65: [f64; N] = [
        46.6383, 49.3637, 52.0891, 51.0323, 49.9755, 52.3118, 54.6482, 68.7015, 82.7549, 87.1204,
        91.486, 92.4589, 93.4318, 90.057, 86.6823, 95.7736, 104.865, 110.936, 117.008, 117.41,
        117.812, 116.336, 114.861, 115.392, 115.923, 112.367, 108.811, 109.082, 109.354, 108.578,
        107.802, 106.296, 104.79, 106.239, 107.689, 106.047, 104.405, 104.225, 104.046, 102.023,
        100.0, 98.1671, 96.3342, 96.0611, 95.788, 92.2368, 88.6856, 89.3459, 90.0062, 89.8026,
        89.5991, 88.6489, 87.6987, 85.4936, 83.2886, 83.4939, 83.6992, 81.863, 80.0268, 80.1207,
        80.2146, 81.2462, 82.2778, 80.281, 78.2842, 74.0027, 69.7213, 70.6652, 71.6091, 72.979,
        74.349, 67.9765, 61.604, 65.7448, 69.8856, 72.4863, 75.087, 69.3398, 63.5927, 55.0054,
        46.4182, 56.6118, 66.8054, 65.0941, 63.3828, 63.8434, 64.304, 61.8779, 59.4519, 55.7054,
        51.959, 54.6998, 57.4406, 58.8765, 60.3125,
    ];
}
use tables::{CIE_X, CIE_Y, CIE_Z, D65};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::texture::Color;
    use crate::scene::Emitter;

    fn sampled(pairs: &[(f32, f32)]) -> Spectrum {
        Spectrum::Sampled { wavelengths: pairs.iter().map(|p| p.0).collect(), values: pairs.iter().map(|p| p.1).collect() }
    }

    fn close(a: [f32; 3], b: [f64; 3], tol: f64) -> bool {
        (0..3).all(|i| (a[i] as f64 - b[i]).abs() <= tol)
    }

    /// ∫ from `lo` to `hi` (multiples of 5 nm) of the table × D65/N₆₅, exactly: on each 5 nm
    /// segment both are linear, their product quadratic, so Simpson's rule is exact there.
    fn exact_integral(table: &[f64; N], lo: f64, hi: f64) -> f64 {
        let f = |l: f64| table_at(table, l) * table_at(&D65, l) / D65_NORMALIZATION;
        let mut sum = 0.0;
        let mut a = lo;
        while a < hi - 1e-9 {
            let b = a + 5.0;
            sum += (b - a) / 6.0 * (f(a) + 4.0 * f(0.5 * (a + b)) + f(b));
            a = b;
        }
        sum
    }

    #[test]
    fn scene_color_reflectance_078_matches_mitsuba() {
        let s = sampled(&[(400.0, 0.78), (500.0, 0.78), (600.0, 0.78), (700.0, 0.78)]);
        let rgb = spectrum_to_rgb(&s, SpectrumRole::Reflectance).unwrap();
        // What Mitsuba 3.9 scalar_rgb gives for this <spectrum> as a diffuse reflectance.
        assert!(close(rgb, [0.776367, 0.77981, 0.776029], 2e-6), "{rgb:?}");
        // Independently: 0.78 · M · N · ∫₄₀₀⁷⁰⁰ (x̄, ȳ, z̄) D65/N₆₅ dλ, the integral done exactly
        // (Simpson per table segment) rather than by Mitsuba's 1000-point sum. That sum weighs
        // points 470/999 nm apart by 470/1000 nm, so it is 0.999 × the integral, up to the ends
        // of [400, 700] falling between its points (≈ 1e-4 here).
        let xyz = [&CIE_X, &CIE_Y, &CIE_Z].map(|t| 0.78 * CIE_Y_NORMALIZATION * 0.999 * exact_integral(t, 400.0, 700.0));
        let expect = xyz_to_srgb(xyz);
        assert!(close(rgb, expect, 2e-4), "{rgb:?} vs {expect:?}");
        // not quite grey: the spectrum misses the ends of the visible range
        assert!(rgb.iter().all(|&c| c < 0.78));
    }

    #[test]
    fn scene_color_d65_weighted_white_is_white() {
        let white = sampled(&[(360.0, 1.0), (830.0, 1.0)]);
        for role in [SpectrumRole::Reflectance, SpectrumRole::Unbounded] {
            let rgb = spectrum_to_rgb(&white, role).unwrap();
            // Mitsuba: (0.998985, 0.998874, 0.998802), 1 less the 0.999 of its sum
            assert!(close(rgb, [0.998985, 0.998874, 0.998802], 2e-6), "{rgb:?}");
            assert!(close(rgb, [1.0; 3], 2e-3), "{rgb:?}");
        }
        // the D65 white point in XYZ maps to (1, 1, 1)
        assert!(close(to_f32(xyz_to_srgb([0.950456, 1.0, 1.088754])), [1.0; 3], 1e-4));
    }

    #[test]
    fn scene_color_emission_uniform() {
        let m1 = xyz_to_srgb([1.0; 3]);
        let rgb = spectrum_to_rgb(&Spectrum::Uniform(5.0), SpectrumRole::Emission).unwrap();
        assert_eq!(rgb, to_f32(m1.map(|c| 5.0 * c)));
        // Mitsuba for <spectrum name="radiance" value="5"/>: purplish, not grey
        assert!(close(rgb, [6.02397, 4.74146, 4.54458], 1e-5), "{rgb:?}");
        // a constant reflectance or IOR stays grey
        for role in [SpectrumRole::Reflectance, SpectrumRole::Unbounded] {
            assert_eq!(spectrum_to_rgb(&Spectrum::Uniform(1.5), role).unwrap(), [1.5; 3]);
        }
        // the same flat spectrum given as samples over the whole range agrees (to the 1e-3 of
        // the sum); Mitsuba: (1.20488, 0.948228, 0.909267)
        let flat = spectrum_to_rgb(&sampled(&[(360.0, 1.0), (830.0, 1.0)]), SpectrumRole::Emission).unwrap();
        assert!(close(flat, [1.20488, 0.948228, 0.909267], 5e-6), "{flat:?}");
        assert!(close(flat, m1, 1e-3), "{flat:?} vs {m1:?}");
    }

    #[test]
    fn scene_color_emitter_sampled_matches_mitsuba() {
        let s = sampled(&[(400.0, 0.0), (500.0, 8.0), (600.0, 15.6), (700.0, 18.4)]);
        let rgb = spectrum_to_rgb(&s, SpectrumRole::Emission).unwrap();
        // Mitsuba 3.9 scalar_rgb, the area emitter's radiance
        assert!(close(rgb, [20.7108, 10.8546, 2.77115], 1e-4), "{rgb:?}");
    }

    #[test]
    fn scene_color_xyz_srgb_round_trip() {
        for c in [[1.0, 1.0, 1.0], [0.2, 0.5, 0.9], [3.0, 0.0, 0.1], [0.0, 0.0, 0.0], [-0.1, 0.4, 2.0]] {
            let back = xyz_to_srgb(srgb_to_xyz(c));
            assert!((0..3).all(|i| (back[i] - c[i]).abs() < 1e-5), "{c:?} → {back:?}");
            let x = [c[0] * 0.9, c[1], c[2] * 1.1];
            let back = srgb_to_xyz(xyz_to_srgb(x));
            assert!((0..3).all(|i| (back[i] - x[i]).abs() < 1e-5), "{x:?} → {back:?}");
        }
        // sRGB white is D65: Y = 1
        let w = srgb_to_xyz([1.0; 3]);
        assert!((w[1] - 1.0).abs() < 1e-6 && (w[0] - 0.950456).abs() < 1e-6 && (w[2] - 1.088754).abs() < 1e-6, "{w:?}");
    }

    #[test]
    fn scene_color_out_of_gamut_clamping() {
        // a narrow green line lies outside the sRGB gamut: XYZ → (−0.171, 0.246, −0.008)
        let line = sampled(&[(500.0, 0.0), (520.0, 1.0), (540.0, 0.0)]);
        for role in [SpectrumRole::Reflectance, SpectrumRole::Unbounded] {
            let rgb = spectrum_to_rgb(&line, role).unwrap();
            assert!(rgb[0] == 0.0 && rgb[2] == 0.0 && (rgb[1] - 0.246295).abs() < 2e-6, "{rgb:?}");
        }
        // too bright for a reflectance: clamped to 1, but not as an unbounded quantity
        let bright = sampled(&[(400.0, 5.0), (700.0, 5.0)]);
        assert_eq!(spectrum_to_rgb(&bright, SpectrumRole::Reflectance).unwrap(), [1.0; 3]);
        let rgb = spectrum_to_rgb(&bright, SpectrumRole::Unbounded).unwrap();
        assert!(close(rgb, [4.97671, 4.99878, 4.97455], 2e-5), "{rgb:?}");
        // emission: negative parts to 0, no upper bound
        let rgb = spectrum_to_rgb(&sampled(&[(500.0, 0.0), (520.0, 100.0), (540.0, 0.0)]), SpectrumRole::Emission).unwrap();
        assert!(rgb[0] == 0.0 && rgb[1] > 20.0 && rgb[2] == 0.0, "{rgb:?}");
        // a spectrum wholly outside 360..830 nm is black
        assert_eq!(spectrum_to_rgb(&sampled(&[(900.0, 1.0), (1000.0, 1.0)]), SpectrumRole::Reflectance).unwrap(), [0.0; 3]);
    }

    #[test]
    fn scene_color_rgb_passes_and_blackbody_fails() {
        for role in [SpectrumRole::Reflectance, SpectrumRole::Unbounded, SpectrumRole::Emission] {
            assert_eq!(spectrum_to_rgb(&Spectrum::Rgb([18.387, 13.9873, 6.75357]), role).unwrap(), [18.387, 13.9873, 6.75357]);
            let e = spectrum_to_rgb(&Spectrum::Blackbody { temperature: 5000.0 }, role).unwrap_err();
            assert!(e.contains("black-body") && e.contains("5000"), "{e}");
        }
        let bad = Spectrum::Sampled { wavelengths: vec![400.0], values: vec![1.0] };
        assert!(spectrum_to_rgb(&bad, SpectrumRole::Reflectance).is_err());
    }

    /// The loader keeps what tells an emitter's <float> (grey) from its <spectrum value> (flat).
    #[test]
    fn scene_color_loader_float_vs_spectrum_radiance() {
        let scene = |radiance: &str| {
            let xml = format!(r#"<scene version="3.0.0"><shape type="sphere"><emitter type="area">{radiance}</emitter></shape></scene>"#);
            let s = crate::scene::load_string(&xml, std::path::Path::new("."), &[]).unwrap();
            let Ok(Emitter::Area(area)) = &s.emitters[0].emitter else { panic!() };
            let Color::Constant(c) = area.radiance else { panic!() };
            c.to_array()
        };
        // Mitsuba: (5, 5, 5), (6.02397, 4.74146, 4.54458), 5.0 (uniform plugin), 1.0 (default)
        assert_eq!(scene(r#"<float name="radiance" value="5"/>"#), [5.0; 3]);
        assert_eq!(scene(r#"<integer name="radiance" value="5"/>"#), [5.0; 3]);
        assert!(close(scene(r#"<spectrum name="radiance" value="5"/>"#), [6.02397, 4.74146, 4.54458], 1e-5));
        assert_eq!(scene(r#"<spectrum name="radiance" type="uniform"><float name="value" value="5"/></spectrum>"#), [5.0; 3]);
        assert_eq!(scene(""), [1.0; 3]);
        assert_eq!(scene(r#"<rgb name="radiance" value="1 2 3"/>"#), [1.0, 2.0, 3.0]);
        // a reflectance <float> and <spectrum value> are the same constant
        let xml = r#"<scene version="3.0.0"><bsdf type="diffuse"><float name="reflectance" value="0.5"/></bsdf><bsdf type="diffuse"><spectrum name="reflectance" value="0.5"/></bsdf></scene>"#;
        let s = crate::scene::load_string(xml, std::path::Path::new("."), &[]).unwrap();
        assert_eq!(s.bsdfs[0], s.bsdfs[1]);
    }
}
