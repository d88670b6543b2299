//! `aov`: arbitrary output variables of the surface a camera ray meets first, as image
//! channels beside the images of nested integrators (Mitsuba 3's `aov`). Every value is the
//! film's weighted mean over a pixel's samples, with its standard error (AOVs vary across a
//! pixel at silhouettes, so they have error bars like radiance; integer AOVs average into
//! fractions there, as in Mitsuba). A ray that meets nothing gives 0 in every AOV (Mitsuba
//! zeroes its surface interaction).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `aovs` | string | — (required) | `<name>:<type>` pairs separated by commas or spaces, e.g. `dd.y:depth,nn:sh_normal` |
//! | nested `<integrator name="…">` | integrator | none | rendered with the same samples; its R, G, B are the image's R, G, B (the first one's) and `<name>.R/G/B` |
//! | `hide_emitters`, `timeout`, `samples_per_pass`, `block_size` | | | Mitsuba's base-class parameters: accepted, no effect |
//!
//! | type | channels | value |
//! |---|---|---|
//! | `depth` | `<name>.T` | distance t along the (unit) camera ray |
//! | `position` | `<name>.X/Y/Z` | world-space hit point p |
//! | `uv` | `<name>.U/V` | the shape's uv at p |
//! | `geo_normal` | `<name>.X/Y/Z` | unit geometric normal (as the shape's winding / outward, flipped by `flip_normals`) |
//! | `sh_normal` | `<name>.X/Y/Z` | shading normal (interpolated vertex normals; normal and bump maps are not applied) |
//! | `dp_du`, `dp_dv` | `<name>.X/Y/Z` | ∂p/∂u, ∂p/∂v of the shape's uv parametrisation |
//! | `prim_index` | `<name>.I` | primitive (triangle) index within its shape |
//! | `shape_index` | `<name>.I` | 1 + the shape's index in the scene (0: no hit), as Mitsuba's scalar variants |
//! | `albedo` | `<name>.R/G/B` | Mitsuba's `eval_diffuse_reflectance` of the BSDF met (render/aov.rs: a diffuse-like BSDF's reflectance texture, else π·eval(wi, n)) |
//! | `duv_dx`, `duv_dy` | `.U/V` | read, refused at render time: they are Mitsuba's ray-differential uv derivatives, and montelux's camera rays carry no differentials (a finite-difference stand-in would not be Mitsuba's value at silhouettes and would need a second intersection per sample) |
//!
//! Without `R G B` from a nested integrator the image's R, G, B are 0, as in Mitsuba (its
//! AOV pass returns no radiance). montelux writes no alpha channel (Mitsuba's `.A`).

use super::{base_params, nested, Integrator, IntegratorContext};
use crate::scene::error::SceneResult;
use crate::scene::properties::Properties;

/// What an AOV records (header table).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AovType {
    Depth,
    Position,
    Uv,
    GeoNormal,
    ShNormal,
    DpDu,
    DpDv,
    PrimIndex,
    ShapeIndex,
    Albedo,
    DuvDx,
    DuvDy,
}

impl AovType {
    /// Mitsuba's names, in its order.
    pub const ALL: [(&'static str, AovType); 12] = [
        ("albedo", AovType::Albedo),
        ("depth", AovType::Depth),
        ("position", AovType::Position),
        ("uv", AovType::Uv),
        ("geo_normal", AovType::GeoNormal),
        ("sh_normal", AovType::ShNormal),
        ("dp_du", AovType::DpDu),
        ("dp_dv", AovType::DpDv),
        ("duv_dx", AovType::DuvDx),
        ("duv_dy", AovType::DuvDy),
        ("prim_index", AovType::PrimIndex),
        ("shape_index", AovType::ShapeIndex),
    ];

    pub fn name(&self) -> &'static str {
        AovType::ALL.iter().find(|(_, t)| t == self).map_or("?", |(n, _)| n)
    }

    /// The suffixes of its channels, as Mitsuba names them.
    pub fn suffixes(&self) -> &'static [&'static str] {
        match self {
            AovType::Depth => &["T"],
            AovType::Uv | AovType::DuvDx | AovType::DuvDy => &["U", "V"],
            AovType::PrimIndex | AovType::ShapeIndex => &["I"],
            AovType::Albedo => &["R", "G", "B"],
            _ => &["X", "Y", "Z"],
        }
    }

    /// Why the renderer cannot produce it (None: it can).
    pub fn unsupported(&self) -> Option<&'static str> {
        match self {
            AovType::DuvDx | AovType::DuvDy => Some("the duv_dx / duv_dy AOVs need ray differentials, which montelux's cameras do not make"),
            _ => None,
        }
    }
}

/// One `<name>:<type>` of `aovs`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AovItem {
    pub name: String,
    pub kind: AovType,
}

impl AovItem {
    /// Its channel names (`dd.y.T`, `nn.X`, …).
    pub fn channels(&self) -> Vec<String> {
        self.kind.suffixes().iter().map(|s| format!("{}.{s}", self.name)).collect()
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Aov {
    pub aovs: Vec<AovItem>,
    /// The nested integrators with the names of their channels.
    pub nested: Vec<(String, Integrator)>,
}

/// `aovs` as Mitsuba tokenises it: items split at commas and spaces, each `<name>:<type>`.
pub fn parse_aovs(spec: &str) -> Result<Vec<AovItem>, String> {
    let mut out = Vec::new();
    for token in spec.split([',', ' ', '\t', '\n']).filter(|t| !t.is_empty()) {
        let parts: Vec<&str> = token.split(':').collect();
        let [name, kind] = parts.as_slice() else {
            return Err(format!("aovs: {token:?} is not a <name>:<type> pair"));
        };
        if name.is_empty() || kind.is_empty() {
            return Err(format!("aovs: {token:?} is not a <name>:<type> pair"));
        }
        let Some((_, kind)) = AovType::ALL.iter().find(|(n, _)| n == kind) else {
            let known: Vec<&str> = AovType::ALL.iter().map(|(n, _)| *n).collect();
            return Err(format!("aovs: unknown AOV type {kind:?} in {token:?} (known: {})", known.join(", ")));
        };
        out.push(AovItem { name: name.to_string(), kind: *kind });
    }
    Ok(out)
}

/// The `aov` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn IntegratorContext) -> SceneResult<Integrator> {
    base_params(props)?;
    props.bool("hide_emitters", false)?;
    let Some((spec, loc)) = props.opt_string("aovs")? else {
        return Err(props.err("the aov integrator needs its \"aovs\" string (e.g. \"dd.y:depth,nn:sh_normal\")"));
    };
    let aovs = parse_aovs(&spec).map_err(|e| loc.err(e))?;
    let nested = nested(props, cx)?;
    Ok(Integrator::Aov(Aov { aovs, nested }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aovs_are_parsed_as_mitsuba_tokenises_them() {
        let a = parse_aovs("dd.y:depth, nn:sh_normal pos:position,uv:uv").unwrap();
        let names: Vec<String> = a.iter().flat_map(|i| i.channels()).collect();
        assert_eq!(names, ["dd.y.T", "nn.X", "nn.Y", "nn.Z", "pos.X", "pos.Y", "pos.Z", "uv.U", "uv.V"]);
        assert!(parse_aovs("a:normal").unwrap_err().contains("unknown AOV type \"normal\""));
        assert!(parse_aovs("depth").unwrap_err().contains("<name>:<type>"));
        assert!(parse_aovs("a:b:c").is_err());
        assert_eq!(parse_aovs("i:prim_index,s:shape_index").unwrap()[1].channels(), ["s.I"]);
    }
}
