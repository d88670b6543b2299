//! `spot`: a Dirac position q = to_world·0 emitting along the local
//! +z axis with intensity I(ω) = I · T(uv(ω)) · falloff(ω) (W/sr). For a local direction
//! v (from q towards the receiver, v̂ = v/|v|, θ = acos v̂_z), with θ_c = cutoff_angle and
//! θ_b = beam_width in radians:
//!
//!   falloff = 1                          if cos θ ≥ cos θ_b,
//!           = (θ_c − θ) / (θ_c − θ_b)    if cos θ_c < cos θ < cos θ_b,
//!           = 0                          if cos θ ≤ cos θ_c,
//!
//! exactly as spot.cpp's `falloff_curve` (a linear ramp in angle, evaluated in f32 with its
//! constants cos θ_b, cos θ_c and 1/(θ_c − θ_b) computed once; θ_b ≥ θ_c gives the full
//! cone). The optional texture T is projected over the cone, uv = ½ + ½ (v_x, v_y)/(v_z tan θ_c)
//! (v unnormalised, as spot.cpp's `direction_to_uv`); T is looked up only where falloff > 0.
//!
//! From x: ω = (q − x)/|q − x|, v = to_world⁻¹ · (−ω), irradiance I(v)/|q − x|², pdf 1.
//!
//! Power: Φ = I T̄ ∫ falloff dω with (by parts, ∫ (θ_c − θ) sin θ dθ = −(θ_c − θ) cos θ − sin θ)
//!   ∫ falloff dω = 2π [1 + (sin θ_b − sin θ_c)/(θ_c − θ_b)]   (θ_b < θ_c),
//!                = 2π (1 − cos θ_c)                          (θ_b ≥ θ_c),
//! T̄ the texture's mean (selection weight only).
//!
//! Ray sampling (particle tracing; Mitsuba's `spot::sample_ray`): from q, a local direction
//! v uniform in the cutoff cone (density 1/(2π(1 − cos θ_c)), warp::uniform_cone), sent along
//! to_world·v (normalised), weight = I(v) / p = I T(uv(v)) falloff(v) · 2π(1 − cos θ_c): the
//! falloff is carried by the weight, not sampled (as Mitsuba).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `to_world` | transform | identity | position and orientation |
//! | `intensity` | spectrum | 1 | I (W·sr⁻¹) on the axis |
//! | `cutoff_angle` | float | 20 | degrees, in (0, 180] |
//! | `beam_width` | float | ¾ `cutoff_angle` | degrees |
//! | `texture` | texture | | projected over the cone |

use glam::{Mat4, Vec2, Vec3};

use super::types::{BoundingSphere, Emission, LightContext, LightSample, RaySample};
use crate::geometry::{Ray, Transform};
use crate::scene::color::SpectrumRole;
use crate::scene::error::SceneResult;
use crate::scene::properties::{color, constant_color, BuildContext, Built, Properties};
use crate::scene::spectrum::SpectrumParam;
use crate::scene::texture::Color;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpotLight {
    pub position: Vec3,
    /// to_world⁻¹ and to_world (applied to vectors).
    to_local: Mat4,
    to_world: Mat4,
    pub intensity: Vec3,
    pub texture: Option<Color>,
    cutoff_rad: f32,
    beam_rad: f32,
    cos_cutoff: f32,
    cos_beam: f32,
    inv_transition: f32,
    uv_factor: f32,
}

impl SpotLight {
    /// Angles in degrees, as the scene gives them.
    pub fn new(to_world: &Transform, intensity: Vec3, cutoff_angle: f32, beam_width: f32, texture: Option<Color>) -> SpotLight {
        let cutoff_rad = cutoff_angle.to_radians();
        let beam_rad = beam_width.to_radians();
        SpotLight {
            position: to_world.point(Vec3::ZERO),
            to_local: to_world.inverse,
            to_world: to_world.matrix,
            intensity,
            texture,
            cutoff_rad,
            beam_rad,
            cos_cutoff: cutoff_rad.cos(),
            cos_beam: beam_rad.cos(),
            inv_transition: 1.0 / (cutoff_rad - beam_rad),
            uv_factor: cutoff_rad.tan(),
        }
    }

    /// The profile in [0, 1] for a local direction v (not necessarily unit).
    #[inline]
    pub fn falloff(&self, v: Vec3) -> f32 {
        let cos = v.normalize_or_zero().z;
        // (NaN-safe: only directions strictly inside the cutoff cone pass)
        if cos.is_nan() || cos <= self.cos_cutoff {
            return 0.0;
        }
        if cos >= self.cos_beam {
            1.0
        } else {
            (self.cutoff_rad - cos.clamp(-1.0, 1.0).acos()) * self.inv_transition
        }
    }

    /// Texture coordinates of a local direction v (z > 0) on the projected texture.
    #[inline]
    pub fn uv(&self, v: Vec3) -> Vec2 {
        Vec2::new(0.5 + 0.5 * v.x / (v.z * self.uv_factor), 0.5 + 0.5 * v.y / (v.z * self.uv_factor))
    }

    /// Intensity (W/sr) emitted along the local direction v.
    #[inline]
    pub fn intensity_towards(&self, ctx: &LightContext, v: Vec3) -> Vec3 {
        let falloff = self.falloff(v);
        if falloff <= 0.0 {
            return Vec3::ZERO;
        }
        let t = match self.texture {
            Some(c) => c.eval(ctx.textures, self.uv(v)),
            None => Vec3::ONE,
        };
        self.intensity * t * falloff
    }

    #[inline]
    pub fn sample(&self, ctx: &LightContext, x: Vec3) -> Option<LightSample> {
        let d = self.position - x;
        let dist = d.length();
        if dist.is_nan() || dist <= 0.0 {
            return None;
        }
        let inv_dist = 1.0 / dist;
        let wi = d * inv_dist;
        let e = self.intensity_towards(ctx, self.to_local.transform_vector3(-wi)) * (inv_dist * inv_dist);
        if e == Vec3::ZERO {
            return None;
        }
        Some(LightSample { wi, p: self.position, radiance: e, pdf: 1.0, delta: true, infinite: false })
    }

    /// The cosine of the cutoff angle (the cone `sample_ray` draws from).
    pub fn cos_cutoff(&self) -> f32 {
        self.cos_cutoff
    }

    /// The local direction of the world direction d (not normalised).
    pub fn local(&self, d: Vec3) -> Vec3 {
        self.to_local.transform_vector3(d)
    }

    /// A ray leaving the light (header), its direction from u.
    #[inline]
    pub fn sample_ray(&self, ctx: &LightContext, u: Vec2) -> Option<RaySample> {
        let cos_c = self.cos_cutoff as f64;
        let v = crate::mc::warp::uniform_cone(u.as_dvec2(), cos_c).as_vec3();
        let i = self.intensity_towards(ctx, v);
        let d = self.to_world.transform_vector3(v).normalize_or_zero();
        if i == Vec3::ZERO || d == Vec3::ZERO {
            return None;
        }
        let weight = i * (std::f64::consts::TAU * (1.0 - cos_c)) as f32;
        Some(RaySample { ray: Ray::new(self.position, d), weight })
    }

    /// ∫ falloff dω over the sphere (see the header).
    pub fn profile_solid_angle(&self) -> f64 {
        let (c, b) = (self.cutoff_rad as f64, self.beam_rad as f64);
        let tau = std::f64::consts::TAU;
        if b < c {
            tau * (1.0 + (b.sin() - c.sin()) / (c - b))
        } else {
            tau * (1.0 - c.cos())
        }
    }

    pub fn power(&self, ctx: &LightContext) -> Vec3 {
        let t = self.texture.map_or(Vec3::ONE, |c| c.average(ctx.textures));
        self.intensity * t * self.profile_solid_angle() as f32
    }
}
impl Emission for SpotLight {
    fn is_delta(&self) -> bool {
        true
    }
    fn position(&self) -> Option<Vec3> {
        Some(self.position)
    }
    #[inline]
    fn sample(&self, ctx: &LightContext, x: Vec3, _u: Vec2, _u_choice: f32) -> Option<LightSample> {
        SpotLight::sample(self, ctx, x)
    }
    fn power(&self, ctx: &LightContext, _scene_radius: f32) -> Vec3 {
        SpotLight::power(self, ctx)
    }
    fn samples_rays(&self) -> bool {
        true
    }
    #[inline]
    fn sample_ray(&self, ctx: &LightContext, _sphere: &BoundingSphere, _u_pos: Vec2, _u_choice: f32, u_dir: Vec2) -> Option<RaySample> {
        SpotLight::sample_ray(self, ctx, u_dir)
    }
}

/// The `spot` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<SpotLight>> {
    let to_world = props.transform("to_world")?.unwrap_or_default();
    let intensity = props.emission(cx, "intensity", 1.0)?;
    let cutoff_angle = props.float("cutoff_angle", 20.0)?;
    let beam_width = props.float("beam_width", cutoff_angle * 0.75)?;
    if !(cutoff_angle > 0.0 && cutoff_angle <= 180.0 && beam_width > 0.0) {
        return Err(props.loc.err(format!("spot angles must be positive (cutoff_angle {cutoff_angle}, beam_width {beam_width})")));
    }
    let texture = match props.get("texture") {
        Some(p) => Some(props.texture_of(cx, p)?),
        None => None,
    };
    let intensity = constant_color(&intensity, SpectrumRole::Emission, "spot emitter intensity");
    let texture = texture.map(|t| color(cx, &SpectrumParam::Texture(t), SpectrumRole::Reflectance, "spot emitter texture", false)).transpose();
    Ok((|| Ok(SpotLight::new(&to_world, intensity?, cutoff_angle, beam_width, texture?)))())
}
