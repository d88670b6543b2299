//! The spectrum plugins (`<spectrum type="…">`): constant spectra, in Mitsuba textures that
//! do not vary over the surface. Small enough to share one file.
//!
//! | plugin | parameter | type | default | meaning |
//! |---|---|---|---|---|
//! | `uniform` | `value` | float | 1 | the same value at every wavelength |
//! | `srgb` | `color` | rgb | required | a linear sRGB colour |
//! | `blackbody` | `temperature` | float | required | Planck's B(λ, T), T in kelvin |
//! | | `wavelength_min`, `wavelength_max` | float | | accepted |
//! | `regular` | `wavelength_min`, `wavelength_max` | float | 360, 830 | nm, the range of `values` |
//! | | `values` | string | required | ≥ 2 values at evenly spaced wavelengths |
//! | `irregular` | `wavelengths`, `values` | string | required | samples (λᵢ, vᵢ), λ strictly increasing |

use super::error::SceneResult;
use super::properties::{parse_floats, BuildContext, Prop, Properties, Value};
use super::spectrum::Spectrum;
use super::textures::TexturePlugin;

/// `uniform`.
pub fn uniform(props: &Properties, _cx: &mut dyn BuildContext) -> SceneResult<TexturePlugin> {
    Ok(TexturePlugin::Constant(Spectrum::Uniform(props.float("value", 1.0)?)))
}

/// `srgb`.
pub fn srgb(props: &Properties, _cx: &mut dyn BuildContext) -> SceneResult<TexturePlugin> {
    match props.get("color") {
        Some(Prop { value: Value::Rgb(c), .. }) => Ok(TexturePlugin::Constant(Spectrum::Rgb(*c))),
        Some(p) => Err(props.type_err(p, "an <rgb>")),
        None => Err(props.loc.err("missing required parameter \"color\"")),
    }
}

/// `blackbody`.
pub fn blackbody(props: &Properties, _cx: &mut dyn BuildContext) -> SceneResult<TexturePlugin> {
    let t = props.opt_float("temperature")?.ok_or_else(|| props.loc.err("missing required parameter \"temperature\""))?;
    if t <= 0.0 {
        return Err(props.loc.err(format!("temperature must be positive, got {t}")));
    }
    props.opt_float("wavelength_min")?;
    props.opt_float("wavelength_max")?;
    Ok(TexturePlugin::Constant(Spectrum::Blackbody { temperature: t }))
}

/// `regular`.
pub fn regular(props: &Properties, _cx: &mut dyn BuildContext) -> SceneResult<TexturePlugin> {
    let lo = props.float("wavelength_min", 360.0)?;
    let hi = props.float("wavelength_max", 830.0)?;
    let (v, loc) = props.opt_string("values")?.ok_or_else(|| props.loc.err("missing required parameter \"values\""))?;
    let vals: Vec<f32> = parse_floats(&v).map_err(|m| loc.err(m))?.into_iter().map(|x| x as f32).collect();
    let n = vals.len();
    if n < 2 {
        return Err(loc.err("a regular spectrum needs at least 2 values"));
    }
    let wl = (0..n).map(|k| lo + (hi - lo) * k as f32 / (n - 1) as f32).collect();
    Ok(TexturePlugin::Constant(Spectrum::sampled(wl, vals).map_err(|m| loc.err(m))?))
}

/// `irregular`.
pub fn irregular(props: &Properties, _cx: &mut dyn BuildContext) -> SceneResult<TexturePlugin> {
    let (w, loc) = props.opt_string("wavelengths")?.ok_or_else(|| props.loc.err("missing required parameter \"wavelengths\""))?;
    let (v, _) = props.opt_string("values")?.ok_or_else(|| props.loc.err("missing required parameter \"values\""))?;
    let wl = parse_floats(&w).map_err(|m| loc.err(m))?.into_iter().map(|x| x as f32).collect();
    let vals = parse_floats(&v).map_err(|m| loc.err(m))?.into_iter().map(|x| x as f32).collect();
    Ok(TexturePlugin::Constant(Spectrum::sampled(wl, vals).map_err(|m| loc.err(m))?))
}
