//! What the lane kernel reads of the world, in flat tables it can gather from lane by lane,
//! and the check that a render is in its class (anything else is refused with an error
//! naming what is outside it, never rendered differently; `Kernel::Auto` then runs the
//! scalar kernel): the `path` integrator, `direct` by mis with one sample of each kind
//! (`direct_as_path`) on the path's lane form, and `direct` by every other strategy and
//! sample count with its camera rays on lanes (by light samples only on the lane form,
//! the other strategies' shading lane by lane: `LaneScene::direct`), by the independent or Sobol sampler, adaptive or not, with any sensor (a thin lens or a surface meter draws its ray from the lane's
//! numbers), shapes, materials and lights.
//!
//! Which vertices the lane form shades (`vector_shape`): a hit on a shape whose materials
//! are diffuse (f = ρ/π; one-sided, or twosided: seen from behind, the back material in the
//! mirrored frame), ρ a constant (`reflectance`) or a texture (`textured`: evaluated lane by
//! lane by the scalar texture code), under any lights: constant area lights on triangle
//! meshes are sampled on lanes from the tables below (`lights[l]` Some), every other light
//! lane by lane by its own `sample`, and the emission met at a hit on such a light is its
//! own `emitted` / `pdf`. Every other vertex, and misses into an environment, runs the
//! scalar kernel's own vertex (render/path.rs `PathState::vertex`) for that lane: the same
//! source, the same random numbers (a miss where no environment shines ends its path on
//! lanes).
//!
//! Emitter triangles: per triangle p₀, e₁ = p₁ − p₀, e₂ = p₂ − p₀ and the unit normal n, the
//! triangle chosen ∝ area by the same `Discrete` table as `render::light::triangles` (so the
//! same u_choice picks the same triangle) and 1/A of the light's mesh, for
//!   y = p₀ + b₁e₁ + b₂e₂,   p_ω(y | x) = (1/A)·|y − x|³ / |n·(y − x)|.
//! The light itself is chosen by the world's own `LightSelection` (pmf ∝ power, mixed).

use glam::Vec3;

use super::super::direct::Techniques;
use super::super::error::RenderError;
use super::super::light::Emitter;
use super::super::method::Method;
use super::super::path::PathParams;
use super::super::sampler::SamplerType;
use super::super::strategy::{Heuristic, Strategy};
use super::super::world::World;
use crate::geometry::triangle::{is_degenerate, triangle_normal};
use crate::geometry::Shape;
use crate::mc::distribution::Discrete;
use crate::mc::warp;
use crate::render::camera::Projection;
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
    /// ρ of each material (`World::materials` index; 0 for those the lane form lacks or
    /// whose ρ is a texture).
    pub reflectance: Vec<Vec3>,
    /// Per material: diffuse with a textured ρ.
    pub textured: Vec<bool>,
    /// Per shape: whether the lane form shades its vertices (the header).
    pub vector_shape: Vec<bool>,
    /// The lane form shades every vertex that meets a surface from its tables alone (no
    /// texture, every light in `lights`), and no ray escapes to an environment: no lane
    /// ever takes the scalar vertex but at a miss, and no lane needs the scalar hit.
    pub pure: bool,
    /// Per shape: its material, its back material (twosided), its light (or `NO_LIGHT`),
    /// whether its normals are flipped.
    pub shape_material: Vec<u32>,
    pub shape_back: Vec<Option<u32>>,
    pub shape_light: Vec<i32>,
    pub shape_flip: Vec<bool>,
    /// Per light of the world: its lane tables, where it is a constant area light on a
    /// triangle mesh.
    pub lights: Vec<Option<LaneLight>>,
    /// The selection pmf of each light.
    pub light_pmf: Vec<f32>,
    pub triangles: Vec<EmitterTriangle>,
    /// The path estimator's depths (`direct` by mis, one sample of each kind: the path of
    /// max_depth 2 without roulette, `direct_as_path`).
    pub params: PathParams,
    /// `direct` by a strategy or sample counts that the path estimator does not equal (not
    /// `direct_as_path`), else None: the camera rays and their closest hits run on lanes;
    /// by light samples only (`Techniques::light_only`) the lane form shades its vertices as
    /// the path's first vertex without the BSDF sample, n light samples each weighted 1/n
    /// (by mis, the weight of no BSDF sample, w(n·p_light, 0)/n); every other lane, and
    /// every lane of the direction strategies, is shaded by the scalar `direct::seen` on
    /// that lane's own numbers (so the same image as the scalar kernel, to rounding; no
    /// faster than it, and `Kernel::Auto` leaves those renders to the scalar kernel).
    pub direct: Option<Techniques>,
    /// The world has an environment light.
    pub environment: bool,
    /// `lane_lights`.
    lights_on_lanes: bool,
    /// The camera samples' sampler.
    pub sampler: SamplerType,
    /// How the packets' rays are traced.
    pub rays: RayQueries,
    /// The camera's constants where it is a pinhole (its rays then made on lanes,
    /// camera.rs), else None (lane by lane, `CameraModel::ray`).
    pub(crate) pinhole: Option<Projection>,
}

/// How a packet's rays are traced: `Lane` (rays.rs: the one-ray BVH kernel for each lane,
/// two rays interleaved, triangle hits only), the default for scenes of triangle meshes;
/// `General` (rays.rs: whole hits of any shape), for scenes with other shapes or
/// instances; `Packet` (traverse.rs: the packet walks the BVH together), where the scene is
/// one triangle BVH (`Accel::sole_mesh`) that the lane form shades throughout, on request:
/// the environment variable MONTELUX_LANES_RAYS=packet. On the Cornell box `Lane` and
/// `Packet` measured the same (benches/RESULTS-lanes-spike.md); on large meshes incoherent
/// packets part early.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RayQueries {
    Lane,
    General,
    Packet,
}

fn outside(what: &str) -> RenderError {
    RenderError::InvalidArgument(format!(
        "the lane kernel (kernel lanes) renders only the path and direct integrators so far; this render has {what}: use kernel auto or scalar"
    ))
}

/// `direct` by `mis` with one light and one BSDF sample and the power heuristic (Mitsuba's
/// `direct`, render/direct.rs) as the path estimator it equals: max_depth 2 (the camera
/// vertex's emission with weight 1, one light sample, one BSDF sample whose emission met is
/// weighted against the light sample's density) and no Russian roulette. The two draw the
/// same numbers in the same order (light choice, point, triangle, lobe, direction), but
/// at a material with no non-Dirac lobe, where `direct` draws a light sample that `path`
/// skips (both add nothing there). Other strategies and sample counts: None.
pub(crate) fn direct_as_path(method: &Method) -> Option<PathParams> {
    match *method {
        Method::Direct { strategy: Strategy::Mis, heuristic: Heuristic::Power, emitter_samples: 1, bsdf_samples: 1, hide_emitters } => {
            Some(PathParams { max_depth: 2, rr_depth: i32::MAX, hide_emitters })
        }
        _ => None,
    }
}

/// Whether material `m` has the lane form, diffuse: Some(its ρ, or None for a texture).
fn lane_reflectance(m: &Material) -> Option<Option<Vec3>> {
    match m {
        Material::Diffuse(Diffuse { reflectance: Color::Constant(c) }) => Some(Some(*c)),
        Material::Diffuse(_) => Some(None),
        _ => None,
    }
}

/// The lane tables of `light` (its triangles appended to `triangles`), where it is a
/// constant area light on a triangle mesh with an area.
fn lane_light(world: &World, light: &Emitter, triangles: &mut Vec<EmitterTriangle>) -> Option<LaneLight> {
    let Emitter::Area(a) = light else { return None };
    let Color::Constant(radiance) = a.radiance else { return None };
    let Some(Shape::Mesh(mesh)) = world.geometry().get(a.shape as usize) else { return None };
    let m = mesh.mesh();
    let area = mesh.area();
    let inv_area = (1.0 / area) as f32;
    if !(area > 0.0 && area.is_finite() && inv_area > 0.0 && inv_area.is_finite()) {
        return None;
    }
    let mut weights = Vec::with_capacity(m.indices.len());
    let mut own = Vec::with_capacity(m.indices.len());
    for i in 0..m.indices.len() {
        let [p0, p1, p2] = mesh.vertices(i);
        weights.push(if is_degenerate(p0, p1, p2) { 0.0 } else { warp::triangle_area(p0.as_dvec3(), p1.as_dvec3(), p2.as_dvec3()) });
        own.push(EmitterTriangle { p0, e1: p1 - p0, e2: p2 - p0, n: triangle_normal(p0, p1, p2) });
    }
    let choice = if m.indices.len() > 1 { Some(Discrete::new(&weights).ok()?) } else { None };
    let first = triangles.len() as u32;
    triangles.extend(own);
    Some(LaneLight { radiance, inv_area, flip: a.flip, first, choice })
}

impl LaneScene {
    /// The tables of `world` for a render by `method` with `sampler`, or the error naming
    /// what is outside the kernel's class.
    pub fn new(world: &World, method: &Method, sampler: SamplerType) -> Result<LaneScene, RenderError> {
        let (params, direct) = match *method {
            Method::Path { max_depth, rr_depth, hide_emitters } => (PathParams { max_depth, rr_depth, hide_emitters }, None),
            Method::Direct { strategy, heuristic, emitter_samples, bsdf_samples, hide_emitters } => match direct_as_path(method) {
                Some(params) => (params, None),
                None => {
                    (PathParams { max_depth: 2, rr_depth: i32::MAX, hide_emitters }, Some(Techniques { strategy, heuristic, emitter_samples, bsdf_samples }))
                }
            },
            _ => return Err(outside(&format!("the integrator {}", method.name()))),
        };
        let lane: Vec<Option<Option<Vec3>>> = world.materials.iter().map(lane_reflectance).collect();
        let reflectance = lane.iter().map(|m| m.flatten().unwrap_or(Vec3::ZERO)).collect();
        let textured: Vec<bool> = lane.iter().map(|m| matches!(m, Some(None))).collect();
        let mut triangles = Vec::new();
        let lights: Vec<Option<LaneLight>> = world.lights.iter().map(|l| lane_light(world, l, &mut triangles)).collect();
        let vector_shape: Vec<bool> =
            world.shapes.iter().map(|s| lane[s.front as usize].is_some() && s.back.is_none_or(|b| lane[b as usize].is_some())).collect();
        let untextured = world.shapes.iter().all(|s| !textured[s.front as usize] && s.back.is_none_or(|b| !textured[b as usize]));
        // (a light on no shape, a point / spot / directional one, is never met by a ray)
        let met_lights_on_lanes = world.shapes.iter().all(|s| s.light.is_none_or(|l| lights[l as usize].is_some()));
        let pure = vector_shape.iter().all(|&v| v) && untextured && met_lights_on_lanes && world.environment.is_none();
        let cheap = |l: &Emitter| matches!(l, Emitter::Point(_) | Emitter::Spot(_) | Emitter::Directional(_));
        let lights_on_lanes = world.environment.is_none() && world.lights.iter().zip(&lights).all(|(l, ll)| ll.is_some() || cheap(l));
        let light_pmf = (0..world.lights.len()).map(|i| world.light_pmf(i as u32)).collect();
        let triangles_only = world.geometry().iter().all(|s| matches!(s, Shape::Mesh(_))) && world.accel.instances().is_empty();
        let packet = std::env::var("MONTELUX_LANES_RAYS").is_ok_and(|v| v == "packet") && pure && direct.is_none() && world.accel.sole_mesh().is_some();
        let rays = match (packet, triangles_only) {
            (true, _) => RayQueries::Packet,
            (false, true) => RayQueries::Lane,
            (false, false) => RayQueries::General,
        };
        Ok(LaneScene {
            reflectance,
            textured,
            vector_shape,
            pure,
            shape_material: world.shapes.iter().map(|s| s.front).collect(),
            shape_back: world.shapes.iter().map(|s| s.back).collect(),
            shape_light: world.shapes.iter().map(|s| s.light.map_or(NO_LIGHT, |l| l as i32)).collect(),
            shape_flip: world.shapes.iter().map(|s| s.flip).collect(),
            lights,
            light_pmf,
            triangles,
            params,
            direct,
            environment: world.environment.is_some(),
            lights_on_lanes,
            sampler,
            rays,
            pinhole: world.camera.pinhole().copied(),
        })
    }

    /// The emitter triangle of lane light `light` that `u_choice` picks (the same as the
    /// scalar light sample's triangle table), None where the light has no lane tables.
    #[inline]
    pub fn triangle(&self, light: usize, u_choice: f32) -> Option<usize> {
        let l = self.lights.get(light)?.as_ref()?;
        let k = match &l.choice {
            Some(d) => d.sample(u_choice as f64),
            None => 0,
        };
        Some(l.first as usize + k)
    }

    /// Every light is sampled on lanes (a constant area light on a mesh) or is a point,
    /// spot or directional light (whose own `sample`, lane by lane, is a few operations),
    /// and no ray escapes to an environment.
    pub fn lane_lights(&self) -> bool {
        self.lights_on_lanes
    }

    /// The share of the camera's view whose first vertex has the lane form: of the camera
    /// rays through the centres of a 16 × 16 grid over the rendered window, those whose
    /// first hit is on a shape the lane form shades, or that miss where no environment
    /// shines (the path ends on lanes there; a miss into an environment counts as not). A proxy for
    /// the share of all vertices, at 256 rays' cost, and the same on any thread count.
    pub fn view_share(&self, world: &World) -> f64 {
        if !self.vector_shape.iter().any(|&v| v) {
            return 0.0;
        }
        let (w, h) = world.size();
        const N: u32 = 16;
        let mut on = 0u32;
        for gy in 0..N {
            for gx in 0..N {
                let (x, y) = ((gx as f32 + 0.5) * w as f32 / N as f32, (gy as f32 + 0.5) * h as f32 / N as f32);
                let fp = world.film_position(x, y);
                let hit = world.accel.nearest(&world.camera.ray(fp.x, fp.y));
                on += u32::from(match hit {
                    Some(h) => self.vector_shape.get(h.shape as usize).copied().unwrap_or(false),
                    None => !self.environment,
                });
            }
        }
        on as f64 / (N * N) as f64
    }
}
