//! `principled` and `principledthin`: the Disney-style BSDFs of Mitsuba 3. Their parameters
//! are read and checked (so a scene using them loads, and `montelux info` describes it);
//! the renderer does not evaluate them yet, which a render reports naming the shape.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `base_color` | spectrum or texture | 0.5 | |
//! | `roughness` | float or texture | 0.5 | |
//! | `metallic` | float or texture | 0 | `principled` only |
//! | `specular` | float | 0.5 | `principled` only; sets η when `eta` is absent |
//! | `spec_tint`, `anisotropic`, `sheen`, `sheen_tint`, `spec_trans`, `flatness` | float or texture | 0 | |
//! | `clearcoat`, `clearcoat_gloss` | float or texture | 0 | `principled` only |
//! | `eta` | float or texture | from `specular` (`principledthin`: 1.5) | not with `specular` |
//! | `diff_trans` | float or texture | 0 | `principledthin` only |
//! | `*_sampling_rate` | float | | accepted |

use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Built, Properties, Unevaluable};
use crate::scene::spectrum::SpectrumParam;

/// The `principled` / `principledthin` plugins (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<std::convert::Infallible>> {
    let thin = props.plugin == "principledthin";
    let z = Some(0.0);
    props.spectrum(cx, "base_color", SpectrumParam::uniform(0.5))?;
    props.float_param(cx, "roughness", Some(0.5))?;
    if !thin {
        props.float_param(cx, "metallic", z)?;
        props.float("specular", 0.5)?;
    }
    for name in ["spec_tint", "anisotropic", "sheen", "sheen_tint"] {
        props.float_param(cx, name, z)?;
    }
    if !thin {
        props.float_param(cx, "clearcoat", z)?;
        props.float_param(cx, "clearcoat_gloss", z)?;
    }
    props.float_param(cx, "spec_trans", z)?;
    if thin {
        props.float_param(cx, "eta", Some(1.5))?;
    } else if props.has("eta") {
        if props.has("specular") {
            return Err(props.loc.err("give either eta or specular, not both"));
        }
        props.float_param(cx, "eta", None)?;
    }
    if thin {
        props.float_param(cx, "diff_trans", z)?;
    }
    props.float_param(cx, "flatness", z)?;
    for rate in [
        "diffuse_reflectance_sampling_rate",
        "main_specular_sampling_rate",
        "clearcoat_sampling_rate",
        "specular_reflectance_sampling_rate",
        "specular_transmittance_sampling_rate",
        "diffuse_transmittance_sampling_rate",
    ] {
        props.opt_float(rate)?;
    }
    Ok(Err(Unevaluable::of_plugin(format!("bsdf \"{}\"", props.plugin))))
}
