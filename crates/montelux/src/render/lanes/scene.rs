//! What the lane kernel reads of the world, in flat tables it can gather from lane by lane,
//! and the check that a render is in its class (anything else is refused with an error
//! naming what is outside it, never rendered differently; `Kernel::Auto` then runs the
//! scalar kernel):
//! * the `path` integrator, the independent sampler, no adaptive sampling;
//! * the pinhole camera (perspective or orthographic; no sensor plugin);
//! * triangle meshes only (no analytic shapes, curves, grids or instances);
//! * every material diffuse with a constant reflectance ρ (f = ρ/π), one-sided or
//!   twosided (seen from behind: the back material in the mirrored frame);
//! * every light an area light on a triangle mesh with a constant radiance L; no
//!   environment and no Dirac lights.
//!
//! Emitter triangles: per triangle p₀, e₁ = p₁ − p₀, e₂ = p₂ − p₀ and the unit normal n, the
//! triangle chosen ∝ area by the same `Discrete` table as `render::light::triangles` (so the
//! same u_choice picks the same triangle) and 1/A of the light's mesh, for
//!   y = p₀ + b₁e₁ + b₂e₂,   p_ω(y | x) = (1/A)·|y − x|³ / |n·(y − x)|.
//! The light itself is chosen by the world's own `LightSelection` (pmf ∝ power, mixed).

use glam::Vec3;

use super::super::error::RenderError;
use super::super::light::Emitter;
use super::super::method::Method;
use super::super::sampler::SamplerType;
use super::super::world::World;
use crate::geometry::triangle::{is_degenerate, triangle_normal};
use crate::geometry::Shape;
use crate::mc::distribution::Discrete;
use crate::mc::warp;
use crate::scene::bsdf::diffuse::Diffuse;
use crate::scene::texture::Color;
use crate::scene::Material;

/// One emitter triangle, ready for sampling.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EmitterTriangle {
    pub p0: Vec3,
    pub e1: Vec3,
    pub e2: Vec3,
    pub n: Vec3,
}

/// One area light's part of the tables.
#[derive(Clone, Debug)]
pub struct LaneLight {
    pub radiance: Vec3,
    pub inv_area: f32,
    /// Emits on the side opposite the normal (flip_normals).
    pub flip: bool,
    /// Its triangles: `triangles[first..first + count]`.
    pub first: u32,
    /// Triangle choice ∝ area (None: a single triangle).
    choice: Option<Discrete>,
}

/// Light index of shapes that are not emitters.
pub const NO_LIGHT: i32 = -1;

#[derive(Clone, Debug)]
pub struct LaneScene {
    /// ρ of each material (`World::materials` index).
    pub reflectance: Vec<Vec3>,
    /// Per shape: its material, its back material (twosided), its light (or `NO_LIGHT`),
    /// whether its normals are flipped.
    pub shape_material: Vec<u32>,
    pub shape_back: Vec<Option<u32>>,
    pub shape_light: Vec<i32>,
    pub shape_flip: Vec<bool>,
    pub lights: Vec<LaneLight>,
    /// The selection pmf of each light.
    pub light_pmf: Vec<f32>,
    pub triangles: Vec<EmitterTriangle>,
    pub max_depth: i32,
    pub rr_depth: i32,
    pub hide_emitters: bool,
    /// How the packets' rays are traced.
    pub rays: RayQueries,
}

/// How a packet's rays are traced: `Lane` (rays.rs: the one-ray BVH kernel for each lane,
/// two rays interleaved), the default; `Packet` (traverse.rs: the packet walks the BVH
/// together), where the scene is one triangle BVH (`Accel::sole_mesh`), on request: the
/// environment variable MONTELUX_LANES_RAYS=packet. On the Cornell box the two measured
/// the same (benches/RESULTS-lanes-spike.md); on large meshes incoherent packets part early.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RayQueries {
    Lane,
    Packet,
}

fn outside(what: &str) -> RenderError {
    RenderError::InvalidArgument(format!("the lane kernel (kernel lanes) renders only its class of scenes so far (the path integrator, the independent sampler without adaptive sampling, a pinhole camera, triangle meshes with diffuse materials of constant reflectance, one-sided or twosided, area lights of constant radiance); this render has {what}: use kernel auto or scalar"))
}

impl LaneScene {
    /// The tables of `world` for a render by `method` with `sampler` (`adaptive`: with a
    /// per-pixel target error), or the error naming what is outside the spike's class.
    pub fn new(world: &World, method: &Method, sampler: SamplerType, adaptive: bool) -> Result<LaneScene, RenderError> {
        let Method::Path { max_depth, rr_depth, hide_emitters } = *method else {
            return Err(outside(&format!("the integrator {}", method.name())));
        };
        if sampler != SamplerType::Independent {
            return Err(outside(&format!("the {} sampler", sampler.name())));
        }
        if adaptive {
            return Err(outside("adaptive sampling"));
        }
        if world.camera.sample(&crate::geometry::Ray::new(Vec3::ZERO, Vec3::Z), world.geometry(), &mut || glam::Vec2::ZERO).is_some() {
            return Err(outside("a sensor that draws its own rays"));
        }
        let mut reflectance = Vec::with_capacity(world.materials.len());
        for (k, m) in world.materials.iter().enumerate() {
            match m {
                Material::Diffuse(Diffuse { reflectance: Color::Constant(c) }) => reflectance.push(*c),
                // a material no shape uses may be anything
                _ if !world.shapes.iter().any(|s| s.front as usize == k || s.back == Some(k as u32)) => reflectance.push(Vec3::ZERO),
                _ => return Err(outside("a material other than a diffuse one of constant reflectance")),
            }
        }
        if world.environment.is_some() {
            return Err(outside("an environment emitter"));
        }
        if let Some(shape) = world.geometry().iter().find(|s| !matches!(s, Shape::Mesh(_))) {
            return Err(outside(&format!("a {} shape (triangle meshes only)", shape.kind())));
        }
        if !world.accel.instances().is_empty() {
            return Err(outside("instanced shapes (shapegroup)"));
        }
        let mut lights = Vec::with_capacity(world.lights.len());
        let mut triangles = Vec::new();
        for light in &world.lights {
            let Emitter::Area(a) = light else { return Err(outside(&format!("a {} emitter", light.kind()))) };
            let Color::Constant(radiance) = a.radiance else { return Err(outside("a textured area emitter")) };
            let Some(Shape::Mesh(mesh)) = world.geometry().get(a.shape as usize) else { return Err(outside("an area emitter on an analytic shape")) };
            let m = mesh.mesh();
            let area = mesh.area();
            let inv_area = (1.0 / area) as f32;
            if !(area > 0.0 && area.is_finite() && inv_area > 0.0 && inv_area.is_finite()) {
                return Err(outside("an area emitter without area"));
            }
            let first = triangles.len() as u32;
            let mut weights = Vec::with_capacity(m.indices.len());
            for i in 0..m.indices.len() {
                let [p0, p1, p2] = mesh.vertices(i);
                weights.push(if is_degenerate(p0, p1, p2) { 0.0 } else { warp::triangle_area(p0.as_dvec3(), p1.as_dvec3(), p2.as_dvec3()) });
                triangles.push(EmitterTriangle { p0, e1: p1 - p0, e2: p2 - p0, n: triangle_normal(p0, p1, p2) });
            }
            let choice = if m.indices.len() > 1 {
                Some(Discrete::new(&weights).map_err(|_| outside("an area emitter whose triangles cannot be chosen"))?)
            } else {
                None
            };
            lights.push(LaneLight { radiance, inv_area, flip: a.flip, first, choice });
        }
        let light_pmf = (0..world.lights.len()).map(|i| world.light_pmf(i as u32)).collect();
        let packet = std::env::var("MONTELUX_LANES_RAYS").is_ok_and(|v| v == "packet") && world.accel.sole_mesh().is_some();
        let rays = if packet { RayQueries::Packet } else { RayQueries::Lane };
        Ok(LaneScene {
            reflectance,
            shape_material: world.shapes.iter().map(|s| s.front).collect(),
            shape_back: world.shapes.iter().map(|s| s.back).collect(),
            shape_light: world.shapes.iter().map(|s| s.light.map_or(NO_LIGHT, |l| l as i32)).collect(),
            shape_flip: world.shapes.iter().map(|s| s.flip).collect(),
            lights,
            light_pmf,
            triangles,
            max_depth,
            rr_depth,
            hide_emitters,
            rays,
        })
    }

    /// The light and emitter triangle a light sample uses: (light, triangle index, light pmf),
    /// from the same two uniforms as the scalar light sample (`World::sample_light`, then
    /// the triangle table); None without lights.
    #[inline]
    pub fn choose(&self, world: &World, u_light: f32, u_choice: f32) -> Option<(usize, usize, f32)> {
        let (light, pmf) = world.sample_light(u_light)?;
        let l = self.lights.get(light)?;
        let k = match &l.choice {
            Some(d) => d.sample(u_choice as f64),
            None => 0,
        };
        Some((light, l.first as usize + k, pmf))
    }
}
