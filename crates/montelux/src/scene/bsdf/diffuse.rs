//! `diffuse`: the Lambertian BSDF, f = ρ/π. Sampled cosine-weighted, pdf = cos θo/π, so the
//! weight f·cos θo/pdf is ρ. (Its eval, pdf and sample are inlined in the material dispatch,
//! scene/material.rs, the hottest path of the renderer.)
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `reflectance` | spectrum or texture | 0.5 | albedo ρ (`diffuse_reflectance` in files older than 2.0) |

use crate::scene::color::SpectrumRole;
use crate::scene::error::SceneResult;
use crate::scene::properties::{color, BuildContext, Built, Properties};
use crate::scene::spectrum::SpectrumParam;
use crate::scene::texture::Color;

/// The `diffuse` plugin (parameters in the header): its reflectance ρ.
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<Color>> {
    // Mitsuba's upgrade of 0.x files renames diffuse_reflectance to reflectance
    let name = if props.legacy && props.has("diffuse_reflectance") { "diffuse_reflectance" } else { "reflectance" };
    let reflectance = props.spectrum(cx, name, SpectrumParam::uniform(0.5))?;
    Ok(color(cx, &reflectance, SpectrumRole::Reflectance, "diffuse reflectance", true))
}
