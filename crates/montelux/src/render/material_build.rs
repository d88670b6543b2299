//! Scene BSDFs (parameters as the file gave them) → render materials: colours converted as
//! Mitsuba 3's RGB variants do, relative IORs η = int_ior/ext_ior, named conductors looked up,
//! wrappers built around what they wrap. Anything the renderer cannot evaluate is refused
//! with the plugin's name and the shape using it.

use glam::Vec3;

use crate::scene::bsdf::conductor::{named_conductor, Conductor};
use crate::scene::bsdf::dielectric::Dielectric;
use crate::scene::bsdf::microfacet::MicrofacetType;
use crate::scene::bsdf::plastic::Plastic;
use crate::scene::bsdf::roughconductor::RoughConductor;
use crate::scene::bsdf::roughdielectric::RoughDielectric;
use crate::scene::bsdf::roughplastic::RoughPlastic;
use crate::scene::bsdf::thindielectric::ThinDielectric;
use crate::scene::material::Material;
use crate::scene::texture::{Color, RenderTexture, Scalar};
use super::world::RenderError;
use crate::scene::bsdf_desc::{ConductorIor, Distribution, Roughness};
use crate::scene::color::{spectrum_to_rgb, SpectrumRole};
use crate::scene::{Bsdf, FloatParam, Origin, SpectrumParam};

/// What building a material needs: the scene's BSDFs and the (evaluable) textures.
pub struct MaterialBuilder<'a> {
    pub bsdfs: &'a [Bsdf],
    /// Where each BSDF was written (for messages); may be shorter than `bsdfs`.
    pub origins: &'a [Origin],
    /// Per scene texture: Some when the renderer can evaluate it.
    pub textures: &'a [Option<RenderTexture>],
    /// The same, with placeholders for the unevaluable ones (for constructors that look at
    /// texture means).
    pub all_textures: &'a [RenderTexture],
}

impl MaterialBuilder<'_> {
    /// Whether texture i may be used here: mesh attributes everywhere except where a
    /// texture's mean is needed (the plastics' sampling weight) or a map is read by uv.
    fn usable(&self, i: usize, attributes: bool, what: &str) -> Result<(), RenderError> {
        match self.textures.get(i) {
            Some(Some(RenderTexture::MeshAttribute { .. })) if !attributes => Err(RenderError::Unsupported(format!("{what}: a mesh_attribute texture here"))),
            Some(Some(_)) => Ok(()),
            _ => Err(RenderError::Unsupported(format!("{what}: this texture kind"))),
        }
    }

    fn color_with(&self, s: &SpectrumParam, role: SpectrumRole, what: &str, attributes: bool) -> Result<Color, RenderError> {
        match s {
            SpectrumParam::Value(v) => spectrum_to_rgb(v, role).map(|c| Color::Constant(Vec3::from(c))).map_err(|e| RenderError::Unsupported(format!("{what}: {e}; this spectrum"))),
            SpectrumParam::Texture(i) => self.usable(*i, attributes, what).map(|_| Color::Texture(*i as u32)),
        }
    }

    fn color(&self, s: &SpectrumParam, role: SpectrumRole, what: &str) -> Result<Color, RenderError> {
        self.color_with(s, role, what, true)
    }

    fn scalar_with(&self, f: &FloatParam, what: &str, attributes: bool) -> Result<Scalar, RenderError> {
        match f {
            FloatParam::Value(v) => Ok(Scalar::Constant(*v)),
            FloatParam::Texture(i) => self.usable(*i, attributes, what).map(|_| Scalar::Texture(*i as u32)),
        }
    }

    fn scalar(&self, f: &FloatParam, what: &str) -> Result<Scalar, RenderError> {
        self.scalar_with(f, what, true)
    }

    fn texture(&self, i: usize, what: &str) -> Result<u32, RenderError> {
        self.usable(i, false, what).map(|_| i as u32)
    }

    fn ior(&self, ior: &ConductorIor, who: &str) -> Result<(Color, Color), RenderError> {
        match ior {
            ConductorIor::Material(name) => match named_conductor(name) {
                Some((eta, k)) => Ok((Color::Constant(Vec3::from(eta)), Color::Constant(Vec3::from(k)))),
                None => Err(RenderError::Unsupported(format!("conductor material \"{name}\" (used by {who})"))),
            },
            ConductorIor::Explicit { eta, k } => Ok((self.color(eta, SpectrumRole::Unbounded, "conductor eta")?, self.color(k, SpectrumRole::Unbounded, "conductor k")?)),
        }
    }

    fn roughness(&self, r: &Roughness) -> Result<(MicrofacetType, Scalar, Scalar, bool), RenderError> {
        let kind = match r.distribution {
            Distribution::Beckmann => MicrofacetType::Beckmann,
            Distribution::Ggx => MicrofacetType::Ggx,
        };
        Ok((kind, self.scalar(&r.alpha_u, "alpha_u")?, self.scalar(&r.alpha_v, "alpha_v")?, r.sample_visible))
    }

    /// The material of scene BSDF `i`; `user` names the shape for error messages, which also
    /// give the file and line of the BSDF at fault.
    pub fn build(&self, i: usize, user: &str, depth: usize) -> Result<Material, RenderError> {
        let who = &match self.origins.get(i) {
            Some(o) => format!("{user}; defined at {o}"),
            None => user.to_string(),
        };
        let who = who.as_str();
        if depth > 16 {
            return Err(RenderError::Unsupported(format!("BSDFs nested more than 16 deep (used by {who})")));
        }
        let unsupported = |b: &Bsdf| RenderError::Unsupported(format!("bsdf \"{}\" (used by {who})", b.kind()));
        let b = &self.bsdfs[i];
        let nested = |j: usize| self.build(j, user, depth + 1).map(Box::new);
        let refl = |s: &SpectrumParam, what: &str| self.color(s, SpectrumRole::Reflectance, what);
        Ok(match b {
            Bsdf::Diffuse { reflectance } => Material::Diffuse { reflectance: self.color_with(reflectance, SpectrumRole::Reflectance, "diffuse reflectance", true)? },
            Bsdf::Conductor { ior, specular_reflectance } => {
                let (eta, k) = self.ior(ior, who)?;
                Material::Conductor(Conductor { eta, k, specular_reflectance: refl(specular_reflectance, "specular_reflectance")? })
            }
            Bsdf::RoughConductor { ior, specular_reflectance, roughness } => {
                let (eta, k) = self.ior(ior, who)?;
                let (kind, alpha_u, alpha_v, sample_visible) = self.roughness(roughness)?;
                Material::RoughConductor(RoughConductor { eta, k, specular_reflectance: refl(specular_reflectance, "specular_reflectance")?, kind, alpha_u, alpha_v, sample_visible })
            }
            Bsdf::Dielectric { int_ior, ext_ior, specular_reflectance, specular_transmittance } => Material::Dielectric(Dielectric {
                eta: int_ior / ext_ior,
                specular_reflectance: refl(specular_reflectance, "specular_reflectance")?,
                specular_transmittance: refl(specular_transmittance, "specular_transmittance")?,
            }),
            Bsdf::ThinDielectric { int_ior, ext_ior, specular_reflectance, specular_transmittance } => Material::ThinDielectric(ThinDielectric {
                eta: int_ior / ext_ior,
                specular_reflectance: refl(specular_reflectance, "specular_reflectance")?,
                specular_transmittance: refl(specular_transmittance, "specular_transmittance")?,
            }),
            Bsdf::RoughDielectric { int_ior, ext_ior, specular_reflectance, specular_transmittance, roughness } => {
                let (kind, alpha_u, alpha_v, sample_visible) = self.roughness(roughness)?;
                Material::RoughDielectric(RoughDielectric {
                    eta: int_ior / ext_ior,
                    specular_reflectance: refl(specular_reflectance, "specular_reflectance")?,
                    specular_transmittance: refl(specular_transmittance, "specular_transmittance")?,
                    kind,
                    alpha_u,
                    alpha_v,
                    sample_visible,
                })
            }
            Bsdf::Plastic { diffuse_reflectance, specular_reflectance, nonlinear, int_ior, ext_ior } => Material::Plastic(Plastic::new(
                self.color_with(diffuse_reflectance, SpectrumRole::Reflectance, "diffuse_reflectance", false)?,
                self.color_with(specular_reflectance, SpectrumRole::Reflectance, "specular_reflectance", false)?,
                int_ior / ext_ior,
                *nonlinear,
                self.all_textures,
            )),
            Bsdf::RoughPlastic { diffuse_reflectance, specular_reflectance, nonlinear, int_ior, ext_ior, roughness } => {
                let (kind, alpha, _, sample_visible) = self.roughness(roughness)?;
                let Scalar::Constant(alpha) = alpha else {
                    return Err(RenderError::Unsupported(format!("a textured roughplastic alpha (used by {who})")));
                };
                Material::RoughPlastic(Box::new(RoughPlastic::new(
                    self.color_with(diffuse_reflectance, SpectrumRole::Reflectance, "diffuse_reflectance", false)?,
                    self.color_with(specular_reflectance, SpectrumRole::Reflectance, "specular_reflectance", false)?,
                    int_ior / ext_ior,
                    *nonlinear,
                    kind,
                    alpha,
                    sample_visible,
                    self.all_textures,
                )))
            }
            Bsdf::Mask { opacity, nested: n } => Material::Mask { opacity: self.scalar_with(opacity, "mask opacity", true)?, nested: nested(*n)? },
            Bsdf::Blend { weight, bsdfs } => Material::Blend {
                weight: self.scalar_with(weight, "blendbsdf weight", true)?,
                bsdfs: Box::new([self.build(bsdfs[0], user, depth + 1)?, self.build(bsdfs[1], user, depth + 1)?]),
            },
            Bsdf::NormalMap { normalmap, nested: n } => Material::NormalMap { texture: self.texture(*normalmap, "normalmap")?, nested: nested(*n)? },
            Bsdf::BumpMap { texture, scale, nested: n } => {
                let t = self.texture(*texture, "bumpmap")?;
                if self.all_textures[t as usize].eval_gradient(glam::Vec2::ZERO).is_none() {
                    return Err(RenderError::Unsupported(format!("a bump map from a non-bitmap texture (used by {who})")));
                }
                Material::BumpMap { texture: t, scale: *scale, nested: nested(*n)? }
            }
            Bsdf::TwoSided { front, back } => Material::TwoSided { bsdfs: Box::new([self.build(*front, user, depth + 1)?, self.build(*back, user, depth + 1)?]) },
            Bsdf::Null => Material::Null,
            other @ (Bsdf::Principled(_) | Bsdf::PrincipledThin(_)) => return Err(unsupported(other)),
        })
    }
}
