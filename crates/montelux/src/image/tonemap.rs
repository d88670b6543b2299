//! The sRGB transfer (IEC 61966-2-1) and the tone mapping of linear radiance to 8/16 bits.
//!
//!   encode(L) = 12.92 L                  for L ≤ 0.0031308
//!             = 1.055 L^(1/2.4) − 0.055  otherwise
//!   decode(V) = V / 12.92                for V ≤ 0.04045
//!             = ((V + 0.055) / 1.055)^2.4 otherwise
//!
//! A display value is q = round(clamp(encode(2^exposure · L), 0, 1) · (2^bits − 1)); alpha is
//! quantised linearly, without exposure. Computed in f64 so that encode ∘ decode is the
//! identity to f32 rounding.

/// The sRGB opto-electronic transfer: linear → encoded (defined for every real; NaN stays NaN).
pub fn srgb_encode(linear: f32) -> f32 {
    let l = f64::from(linear);
    let v = if l <= 0.003_130_8 { 12.92 * l } else { 1.055 * l.powf(1.0 / 2.4) - 0.055 };
    v as f32
}

/// The inverse transfer: encoded → linear.
pub fn srgb_decode(encoded: f32) -> f32 {
    let v = f64::from(encoded);
    let l = if v <= 0.040_45 { v / 12.92 } else { ((v + 0.055) / 1.055).powf(2.4) };
    l as f32
}

/// Linear colour (already scaled by the exposure) → an integer code in 0..=max.
/// NaN must be rejected by the caller; ±∞ clamp to max / 0.
pub(crate) fn quantize_colour(scaled: f32, max: f32) -> u16 {
    let v = if scaled.is_infinite() {
        if scaled > 0.0 {
            1.0
        } else {
            0.0
        }
    } else {
        srgb_encode(scaled)
    };
    (v.clamp(0.0, 1.0) * max).round() as u16
}

/// Linear alpha → an integer code in 0..=max.
pub(crate) fn quantize_linear(a: f32, max: f32) -> u16 {
    (a.clamp(0.0, 1.0) * max).round() as u16
}

/// The 256 linear values of the 8-bit sRGB codes.
pub(crate) fn srgb_decode_table_u8() -> [f32; 256] {
    std::array::from_fn(|i| srgb_decode(i as f32 / 255.0))
}
