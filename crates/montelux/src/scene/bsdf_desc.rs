//! Materials as described in the scene file (parameters stored; the radiance and materials
//! issues evaluate them). Nested materials (twosided, mask, bumpmap, normalmap, blendbsdf)
//! refer to their inner BSDFs by index into `Scene::bsdfs`. Defaults are Mitsuba 3's.
//!
//! Microfacet roughness α: Beckmann D(h) = exp(−tan²θ/α²)/(π α² cos⁴θ), GGX
//! D(h) = α²/(π cos⁴θ (α² + tan²θ)²); anisotropic with α_u, α_v along the tangents.

use super::spectrum::{FloatParam, SpectrumParam};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Distribution {
    Beckmann,
    Ggx,
}

/// Microfacet roughness (Mitsuba defaults: beckmann, α = 0.1, visible-normal sampling on).
#[derive(Clone, Debug, PartialEq)]
pub struct Roughness {
    pub distribution: Distribution,
    pub alpha_u: FloatParam,
    pub alpha_v: FloatParam,
    pub sample_visible: bool,
}

/// Complex index of refraction η + i k of a conductor.
#[derive(Clone, Debug, PartialEq)]
pub enum ConductorIor {
    /// A measured preset by Mitsuba's name (e.g. "Au", "Cu", "Al"); spectral data is looked
    /// up by the materials code.
    Material(String),
    /// Explicit η and k (Mitsuba's `material="none"` is η = 0, k = 1: a perfect mirror).
    Explicit { eta: SpectrumParam, k: SpectrumParam },
}

/// Parameters of the Disney-style `principled` and `principledthin` BSDFs (Mitsuba names).
#[derive(Clone, Debug, PartialEq)]
pub struct Principled {
    pub base_color: SpectrumParam,
    pub roughness: FloatParam,
    pub metallic: FloatParam,
    /// `principled` only: the specular reflectance at normal incidence (from which η follows
    /// when `eta` is absent).
    pub specular: f32,
    pub spec_tint: FloatParam,
    pub anisotropic: FloatParam,
    pub sheen: FloatParam,
    pub sheen_tint: FloatParam,
    pub clearcoat: FloatParam,
    pub clearcoat_gloss: FloatParam,
    pub spec_trans: FloatParam,
    /// `principled`: Some when given (else derived from `specular`); `principledthin`:
    /// default 1.5.
    pub eta: Option<FloatParam>,
    /// `principledthin` only.
    pub diff_trans: FloatParam,
    /// `principledthin` only.
    pub flatness: FloatParam,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Bsdf {
    /// Lambertian f = ρ/π (reflectance default 0.5).
    Diffuse { reflectance: SpectrumParam },
    /// `front` on the outside, `back` on the inside (the same index when one BSDF was given).
    TwoSided { front: usize, back: usize },
    Conductor { ior: ConductorIor, specular_reflectance: SpectrumParam },
    RoughConductor { ior: ConductorIor, specular_reflectance: SpectrumParam, roughness: Roughness },
    /// Smooth dielectric; IORs numeric or looked up by name (defaults bk7 / air).
    Dielectric { int_ior: f32, ext_ior: f32, specular_reflectance: SpectrumParam, specular_transmittance: SpectrumParam },
    ThinDielectric { int_ior: f32, ext_ior: f32, specular_reflectance: SpectrumParam, specular_transmittance: SpectrumParam },
    RoughDielectric { int_ior: f32, ext_ior: f32, specular_reflectance: SpectrumParam, specular_transmittance: SpectrumParam, roughness: Roughness },
    /// Diffuse base under a smooth dielectric coat (defaults polypropylene / air).
    Plastic { diffuse_reflectance: SpectrumParam, specular_reflectance: SpectrumParam, nonlinear: bool, int_ior: f32, ext_ior: f32 },
    /// Isotropic roughness only (Mitsuba's roughplastic has no α_u/α_v).
    RoughPlastic { diffuse_reflectance: SpectrumParam, specular_reflectance: SpectrumParam, nonlinear: bool, int_ior: f32, ext_ior: f32, roughness: Roughness },
    /// Opacity-blended with a null (pass-through) interface (opacity default 0.5).
    Mask { opacity: FloatParam, nested: usize },
    /// Shading normal from the gradient of a height texture (`texture`, index into
    /// `Scene::textures`) times `scale`.
    BumpMap { texture: usize, scale: f32, nested: usize },
    /// Shading normal read from an RGB texture (index into `Scene::textures`).
    NormalMap { normalmap: usize, nested: usize },
    /// (1 − w)·f₀ + w·f₁.
    Blend { weight: FloatParam, bsdfs: [usize; 2] },
    Principled(Box<Principled>),
    PrincipledThin(Box<Principled>),
    /// An invisible interface: light passes straight through (e.g. to bound media).
    Null,
}

impl Bsdf {
    /// Mitsuba's plugin name.
    pub fn kind(&self) -> &'static str {
        match self {
            Bsdf::Diffuse { .. } => "diffuse",
            Bsdf::TwoSided { .. } => "twosided",
            Bsdf::Conductor { .. } => "conductor",
            Bsdf::RoughConductor { .. } => "roughconductor",
            Bsdf::Dielectric { .. } => "dielectric",
            Bsdf::ThinDielectric { .. } => "thindielectric",
            Bsdf::RoughDielectric { .. } => "roughdielectric",
            Bsdf::Plastic { .. } => "plastic",
            Bsdf::RoughPlastic { .. } => "roughplastic",
            Bsdf::Mask { .. } => "mask",
            Bsdf::BumpMap { .. } => "bumpmap",
            Bsdf::NormalMap { .. } => "normalmap",
            Bsdf::Blend { .. } => "blendbsdf",
            Bsdf::Principled(_) => "principled",
            Bsdf::PrincipledThin(_) => "principledthin",
            Bsdf::Null => "null",
        }
    }
}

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

/// Mitsuba's measured conductor presets (`material` of conductor / roughconductor).
pub const CONDUCTOR_MATERIALS: &[&str] = &[
    "a-C", "Ag", "Al", "AlAs", "AlAs_palik", "AlSb", "AlSb_palik", "Au", "Be", "Be_palik", "Cr", "CsI", "CsI_palik",
    "Cu", "Cu_palik", "Cu2O", "Cu2O_palik", "CuO", "CuO_palik", "d-C", "d-C_palik", "Hg", "Hg_palik", "HgTe",
    "HgTe_palik", "Ir", "Ir_palik", "K", "K_palik", "Li", "Li_palik", "MgO", "MgO_palik", "Mo", "Mo_palik",
    "Na_palik", "Nb", "Nb_palik", "Ni_palik", "Rh", "Rh_palik", "Se", "Se_palik", "SiC", "SiC_palik", "SnTe",
    "SnTe_palik", "Ta", "Ta_palik", "Te", "Te_palik", "ThF4", "ThF4_palik", "TiC", "TiC_palik", "TiN", "TiN_palik",
    "TiO2", "TiO2_palik", "VC", "VC_palik", "V_palik", "VN", "VN_palik", "W",
];
