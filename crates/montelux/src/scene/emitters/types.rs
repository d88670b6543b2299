//! What every emitter file shares with the emitter dispatch (scene/registry.rs), kept below
//! both: a sample towards a light from a reference point, what lights read of the world to
//! make one, and the [`Emission`] trait each emitter plugin implements.
//!
//! Units: radiance L (W·m⁻²·sr⁻¹) for area, constant and environment emitters; intensity I
//! (W·sr⁻¹) for point and spot lights, whose irradiance at distance r is I cosθ / r²;
//! irradiance E (W·m⁻²) for directional lights. A Dirac light's sample carries the irradiance
//! it delivers as its "radiance", with pdf 1.

use glam::{Vec2, Vec3};

use crate::geometry::{Ray, Shape};
use crate::scene::texture::RenderTexture;

/// What lights read of the world: the shapes (area lights) and the textures (textured
/// area lights, spot projections).
#[derive(Clone, Copy, Debug)]
pub struct LightContext<'a> {
    pub shapes: &'a [Shape],
    pub textures: &'a [RenderTexture],
}

/// A direction towards a light from a reference point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit direction from the reference point to the light.
    pub wi: Vec3,
    /// The point on the light (for shadow rays); unused when `infinite`.
    pub p: Vec3,
    /// Radiance arriving along −wi (for a Dirac light: the irradiance it delivers).
    pub radiance: Vec3,
    /// Solid-angle density of wi (1 for Dirac lights).
    pub pdf: f32,
    pub delta: bool,
    /// At infinite distance (environment, directional): the shadow ray has no end.
    pub infinite: bool,
}

/// The scene's bounding sphere, as Mitsuba's infinite emitters take it (`set_scene`): the
/// sphere around the box of the scene's shapes, centre the box's centre, radius half its
/// diagonal × (1 + ε), ε = Mitsuba's f32 ray epsilon (at least ε for an empty scene).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundingSphere {
    pub center: Vec3,
    pub radius: f32,
}

impl BoundingSphere {
    /// Mitsuba's `math::RayEpsilon<float>` (2⁻²⁴ · 1500).
    pub const RAY_EPSILON: f32 = 1500.0 / 16_777_216.0;

    /// The sphere of the box [min, max] (as above; an empty or invalid box: radius ε at 0).
    pub fn of_box(min: Vec3, max: Vec3) -> BoundingSphere {
        if !(min.cmple(max).all() && min.is_finite() && max.is_finite()) {
            return BoundingSphere { center: Vec3::ZERO, radius: Self::RAY_EPSILON };
        }
        let center = 0.5 * (min + max);
        let radius = ((max - center).length() * (1.0 + Self::RAY_EPSILON)).max(Self::RAY_EPSILON);
        BoundingSphere { center, radius }
    }

    /// A ray travelling along the unit direction d into the sphere, from the point u_pos
    /// (uniform on the disk of radius r perpendicular to d, one radius behind the centre)
    /// and the disk's area πr²: how a light at infinity (directional, envmap, sunsky)
    /// starts a particle, with density 1/(πr²) in area.
    #[inline]
    pub fn ray_from_infinity(&self, d: Vec3, u_pos: Vec2) -> (Ray, f32) {
        let disk = crate::mc::warp::uniform_disk(u_pos.as_dvec2()).as_vec2();
        let offset = crate::geometry::frame::Frame::from_normal(d).to_world(Vec3::new(disk.x, disk.y, 0.0));
        let o = self.center + (offset - d) * self.radius;
        (Ray::new(o, d), std::f32::consts::PI * self.radius * self.radius)
    }

    /// The particle of a sky (envmap, sunsky) that sampled the direction wi towards it with
    /// radiance L and solid-angle density p: entering along −wi from the disk, weight
    /// L·πr²/p (None where L is zero or the weight not finite).
    #[inline]
    pub fn ray_from_sky(&self, (wi, radiance, pdf): (Vec3, Vec3, f32), u_pos: Vec2) -> Option<RaySample> {
        if radiance == Vec3::ZERO {
            return None;
        }
        let (ray, area) = self.ray_from_infinity(-wi, u_pos);
        let weight = radiance * (area / pdf);
        weight.is_finite().then_some(RaySample { ray, weight })
    }
}

/// A ray leaving a light, for particle tracing (Mitsuba's `Emitter::sample_ray`): the ray
/// (unit direction, origin already offset off a surface) and its weight, the emitted
/// quantity over the joint density of the origin and the direction, so that
/// E[weight · g(ray)] = ∫∫ L_e(y, ω) g(y, ω) cos θ dA dω for any g (the light's power
/// for g = 1: each emitter's file writes out its own form).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RaySample {
    pub ray: Ray,
    pub weight: Vec3,
}

/// An emitter as the renderer samples and evaluates it. Defaults: a light found only by
/// sampling it (no surface, no environment), with no density to report.
pub trait Emission {
    /// Emits from the surface of the shape it is written in (then it must be nested in a
    /// `<shape>`, and [`Emission::on_shape`] gives it that shape).
    const ON_SURFACE: bool = false;

    /// A direction towards the light from `x` (u: two uniform numbers; `u_choice` one more,
    /// for picking a triangle of a mesh).
    fn sample(&self, ctx: &LightContext, x: Vec3, u: Vec2, u_choice: f32) -> Option<LightSample>;
    /// The power Φ (W), for choosing among lights; `scene_radius` bounds the scene.
    fn power(&self, ctx: &LightContext, scene_radius: f32) -> Vec3;
    /// A Dirac light (a point, a cone apex or one direction): no ray hits it.
    fn is_delta(&self) -> bool {
        false
    }
    /// At infinite distance (environment, directional).
    fn is_infinite(&self) -> bool {
        self.is_environment()
    }
    /// Met by every ray that escapes the scene (at most one per scene).
    fn is_environment(&self) -> bool {
        false
    }
    /// Where a light at a point sits (it widens the scene's bounds for the power estimate).
    fn position(&self) -> Option<Vec3> {
        None
    }
    /// The solid-angle density of `sample` for the direction from `x` to the point `p` of
    /// normal `n` on a surface light.
    fn pdf(&self, _ctx: &LightContext, _x: Vec3, _p: Vec3, _n: Vec3) -> f32 {
        0.0
    }
    /// The solid-angle density of `sample` for direction `d` (environment lights).
    fn pdf_direction(&self, _d: Vec3) -> f32 {
        0.0
    }
    /// The radiance arriving from direction `d` at infinity (environment lights).
    fn eval_direction(&self, _d: Vec3) -> Vec3 {
        Vec3::ZERO
    }
    /// Radiance leaving a surface light's point (uv, normal n) in direction w.
    fn emitted(&self, _ctx: &LightContext, _uv: Vec2, _n: Vec3, _w: Vec3) -> Vec3 {
        Vec3::ZERO
    }
    /// A surface light attached to shape `index` (geometry `shape`; `flip`: it emits on the
    /// side opposite to the normals).
    fn on_shape(&mut self, _index: u32, _shape: &Shape, _flip: bool) {}
    /// Whether [`Emission::sample_ray`] is written for this light (the particle tracer
    /// refuses a scene with a light that has none, naming it).
    fn samples_rays(&self) -> bool {
        false
    }
    /// A ray leaving the light (see [`RaySample`]): `u_pos` (and `u_choice`, a mesh's
    /// triangle) for the origin, `u_dir` for the direction; `sphere` bounds the scene (the
    /// infinite lights start their rays on it). None: no ray (zero weight).
    fn sample_ray(&self, _ctx: &LightContext, _sphere: &BoundingSphere, _u_pos: Vec2, _u_choice: f32, _u_dir: Vec2) -> Option<RaySample> {
        None
    }
}

/// A shared emitter (a large environment map).
impl<E: Emission> Emission for std::sync::Arc<E> {
    const ON_SURFACE: bool = E::ON_SURFACE;
    #[inline]
    fn sample(&self, ctx: &LightContext, x: Vec3, u: Vec2, u_choice: f32) -> Option<LightSample> {
        (**self).sample(ctx, x, u, u_choice)
    }
    fn power(&self, ctx: &LightContext, scene_radius: f32) -> Vec3 {
        (**self).power(ctx, scene_radius)
    }
    fn is_delta(&self) -> bool {
        (**self).is_delta()
    }
    fn is_infinite(&self) -> bool {
        (**self).is_infinite()
    }
    fn is_environment(&self) -> bool {
        (**self).is_environment()
    }
    fn position(&self) -> Option<Vec3> {
        (**self).position()
    }
    #[inline]
    fn pdf(&self, ctx: &LightContext, x: Vec3, p: Vec3, n: Vec3) -> f32 {
        (**self).pdf(ctx, x, p, n)
    }
    #[inline]
    fn pdf_direction(&self, d: Vec3) -> f32 {
        (**self).pdf_direction(d)
    }
    #[inline]
    fn eval_direction(&self, d: Vec3) -> Vec3 {
        (**self).eval_direction(d)
    }
    #[inline]
    fn emitted(&self, ctx: &LightContext, uv: Vec2, n: Vec3, w: Vec3) -> Vec3 {
        (**self).emitted(ctx, uv, n, w)
    }
    fn on_shape(&mut self, index: u32, shape: &Shape, flip: bool) {
        if let Some(e) = std::sync::Arc::get_mut(self) {
            e.on_shape(index, shape, flip);
        }
    }
    fn samples_rays(&self) -> bool {
        (**self).samples_rays()
    }
    #[inline]
    fn sample_ray(&self, ctx: &LightContext, sphere: &BoundingSphere, u_pos: Vec2, u_choice: f32, u_dir: Vec2) -> Option<RaySample> {
        (**self).sample_ray(ctx, sphere, u_pos, u_choice, u_dir)
    }
}
