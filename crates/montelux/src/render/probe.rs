//! Radiance probes: one query answered with an Estimate, for checking estimators against
//! closed forms and for users who want a number rather than an image.
//!
//! radiance(x, ω): the chosen method's estimate of L(x → −ω)... precisely, the radiance
//! arriving at x from direction ω, i.e. along the ray x + tω (what a camera at x looking
//! along ω measures). irradiance(x, n): E = ∫_{H²(n)} L_in cos θ dω from the lights, by a
//! direct strategy: the reflected radiance of a virtual white Lambertian surface (ρ = 1)
//! at x is E/π, so E is π times that estimate.

use glam::{Vec2, Vec3};

use super::direct::{reflected, ShadingPoint};
use super::error::RenderError;
use super::method::Method;
use super::sampler::Sampler;
use super::strategy::{Heuristic, Strategy};
use super::world::World;
use crate::geometry::frame::Frame;
use crate::geometry::{Hit, Ray};
use crate::mc::estimate::EstimateN;
use crate::scene::bsdf::diffuse::Diffuse;
use crate::scene::texture::Color;
use crate::scene::texture::SurfaceContext;
use crate::scene::{Material, MaterialContext};

fn check(p: Vec3, d: Vec3, n: u64, what: &str) -> Result<Vec3, RenderError> {
    if n == 0 {
        return Err(RenderError::InvalidArgument("n must be ≥ 1".into()));
    }
    if !p.is_finite() {
        return Err(RenderError::InvalidArgument(format!("point must be finite, got {p}")));
    }
    match d.try_normalize() {
        Some(d) if d.is_finite() => Ok(d),
        _ => Err(RenderError::InvalidArgument(format!("{what} must be a non-zero finite vector, got {d}"))),
    }
}

/// RGB Estimate of the radiance arriving at `point` from `direction` (the ray point + t·direction).
pub fn radiance(world: &World, point: Vec3, direction: Vec3, n: u64, method: &Method, seed: u64) -> Result<EstimateN<3>, RenderError> {
    let d = check(point, direction, n, "direction")?;
    let ray = Ray::new(point, d);
    let mut e = EstimateN::<3>::new();
    for s in 0..n {
        let mut sampler = Sampler::new(seed, u64::MAX, s);
        let l = method.radiance(world, &ray, &mut sampler);
        e.add([l.x as f64, l.y as f64, l.z as f64]);
    }
    Ok(e)
}

/// RGB Estimate of the irradiance at `point` on a surface facing `normal`, by a direct
/// strategy (`Mis` uses the power heuristic, one sample of each technique).
pub fn irradiance(world: &World, point: Vec3, normal: Vec3, n: u64, strategy: Strategy, seed: u64) -> Result<EstimateN<3>, RenderError> {
    let nrm = check(point, normal, n, "normal")?;
    // the point carries no rounding error of its own; offset by a relative epsilon
    let p_error = Vec3::splat(point.abs().max_element().max(1.0) * 1e-6);
    let hit = Hit {
        t: 0.0,
        p: point,
        p_error,
        n_geo: nrm,
        n_shading: nrm,
        uv: Vec2::ZERO,
        dp_du: Vec3::ZERO,
        dp_dv: Vec3::ZERO,
        bary: Vec2::ZERO,
        shape: u32::MAX,
        prim: 0,
    };
    let white = Material::Diffuse(Diffuse { reflectance: Color::Constant(Vec3::ONE) });
    let frame = Frame::from_normal(nrm);
    let ctx = MaterialContext::flat(SurfaceContext::new(Vec2::ZERO, &world.textures), frame);
    let sp = ShadingPoint { hit: &hit, frame, wi: Vec3::Z, material: &white, ctx };
    let mut e = EstimateN::<3>::new();
    for s in 0..n {
        let mut sampler = Sampler::new(seed, u64::MAX - 1, s);
        let l = reflected(world, &sp, &mut sampler, strategy, Heuristic::Power, 1, 1) * std::f32::consts::PI;
        e.add([l.x as f64, l.y as f64, l.z as f64]);
    }
    Ok(e)
}
