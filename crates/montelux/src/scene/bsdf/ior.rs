//! Indices of refraction as a dielectric's `int_ior` / `ext_ior` take them: a number, or a
//! name from Mitsuba's table (Hecht, Optics; ~589 nm). The relative IOR of an interface is
//! η = int_ior / ext_ior.

use crate::input::excerpt;
use crate::scene::color::SpectrumRole;
use crate::scene::error::SceneResult;
use crate::scene::properties::{color, BuildContext, Built, Loc, Prop, Properties, Value};
use crate::scene::spectrum::SpectrumParam;
use crate::scene::texture::Color;

/// Mitsuba's table of named indices of refraction (Hecht, Optics; ~589 nm).
pub const NAMED_IORS: &[(&str, f32)] = &[
    ("vacuum", 1.0),
    ("helium", 1.000036),
    ("hydrogen", 1.000132),
    ("air", 1.000277),
    ("carbon dioxide", 1.00045),
    ("water", 1.3330),
    ("acetone", 1.36),
    ("ethanol", 1.361),
    ("carbon tetrachloride", 1.461),
    ("glycerol", 1.4729),
    ("benzene", 1.501),
    ("silicone oil", 1.52045),
    ("bromine", 1.661),
    ("water ice", 1.31),
    ("fused quartz", 1.458),
    ("pyrex", 1.470),
    ("acrylic glass", 1.49),
    ("polypropylene", 1.49),
    ("bk7", 1.5046),
    ("sodium chloride", 1.544),
    ("amber", 1.55),
    ("pet", 1.5750),
    ("diamond", 2.419),
];

/// The IOR of a named material (case-insensitive).
pub fn lookup_ior(name: &str) -> Option<f32> {
    let lower = name.to_ascii_lowercase();
    NAMED_IORS.iter().find(|(n, _)| *n == lower).map(|&(_, v)| v)
}

/// The IOR parameter `name` of a BSDF: a number or a name from Mitsuba's table, `default`
/// (a name) when absent. A number must be finite and positive (Mitsuba: "indices of
/// refraction must be positive"; a zero or negative one would make the surface vanish).
pub fn ior(props: &Properties, name: &str, default: &str) -> SceneResult<f32> {
    let positive = |v: f64, loc: &Loc| {
        let f = v as f32;
        if f.is_finite() && f > 0.0 {
            Ok(f)
        } else {
            Err(loc.err(format!("{name} of <bsdf type={}> must be a finite index of refraction > 0, got {v}", excerpt(props.plugin))))
        }
    };
    match props.get(name) {
        None => Ok(lookup_ior(default).unwrap_or(1.0)),
        Some(Prop { value: Value::Float(v), loc, .. }) => positive(*v, loc),
        Some(Prop { value: Value::Integer(v), loc, .. }) => positive(*v as f64, loc),
        Some(Prop { value: Value::Str(s), loc, .. }) => lookup_ior(s).ok_or_else(|| {
            let names: Vec<&str> = NAMED_IORS.iter().map(|(n, _)| *n).collect();
            loc.err(format!("unknown IOR name {} (known: {})", excerpt(s), names.join(", ")))
        }),
        Some(p) => Err(props.type_err(p, "a <float> or a <string> material name")),
    }
}

/// What the smooth dielectrics (`dielectric`, `thindielectric`) read: η = int_ior / ext_ior
/// (defaults bk7 / air) and the `specular_reflectance` and `specular_transmittance` factors
/// (default 1).
pub fn smooth_dielectric(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<(f32, Color, Color)>> {
    let int_ior = ior(props, "int_ior", "bk7")?;
    let ext_ior = ior(props, "ext_ior", "air")?;
    let reflectance = props.spectrum(cx, "specular_reflectance", SpectrumParam::uniform(1.0))?;
    let transmittance = props.spectrum(cx, "specular_transmittance", SpectrumParam::uniform(1.0))?;
    let cx = &*cx;
    Ok((|| {
        let r = color(cx, &reflectance, SpectrumRole::Reflectance, "specular_reflectance", true)?;
        let t = color(cx, &transmittance, SpectrumRole::Reflectance, "specular_transmittance", true)?;
        Ok((int_ior / ext_ior, r, t))
    })())
}
