//! The world: a `Scene` compiled for rendering. Geometry in the acceleration structure;
//! per shape its front material, its back material (Some only under `twosided`) and its
//! area light; colours converted to linear sRGB as Mitsuba 3's RGB variants do
//! (scene::color); lights chosen uniformly (pmf 1/n, as Mitsuba 3 does by default).
//!
//! Anything the renderer does not evaluate yet is refused here with a clear
//! "not supported yet" naming the plugin and the shape or emitter using it, never skipped.

use glam::{Vec2, Vec3};

use super::camera::CameraModel;
use super::filter::PixelFilter;
use super::frame::Frame;
use super::light::Light;
use super::material::{Material, SurfaceContext};
use super::texture::{Color, RenderTexture};
use crate::geometry::{Accel, Hit, Ray, Shape};
use crate::scene::color::{spectrum_to_rgb, SpectrumRole};
use crate::scene::{Bsdf, Emitter, Scene, SpectrumParam};

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RenderError {
    /// A plugin or parameter the renderer does not evaluate yet.
    #[error("{0} is not supported yet")]
    Unsupported(String),
    /// A render option or probe argument out of range.
    #[error("{0}")]
    InvalidArgument(String),
}

/// What is attached to one shape.
#[derive(Clone, Copy, Debug)]
pub struct ShapeInfo {
    pub front: u32,
    /// The material seen from behind (twosided); None: one-sided, black from behind.
    pub back: Option<u32>,
    pub light: Option<u32>,
    /// flip_normals: the shape's normals (and emitting side) are reversed.
    pub flip: bool,
}

/// A camera ray's or a path's surface point, ready to shade.
#[derive(Clone, Copy, Debug)]
pub struct Interaction {
    pub hit: Hit,
    /// Shading frame on the side the ray came from when the material is two-sided, else on
    /// the shape's front side.
    pub frame: Frame,
    /// Direction towards the previous vertex, in `frame`.
    pub wi: Vec3,
    pub material: u32,
    pub light: Option<u32>,
}

#[derive(Clone, Debug)]
pub struct World {
    pub accel: Accel,
    pub shapes: Vec<ShapeInfo>,
    pub materials: Vec<Material>,
    pub lights: Vec<Light>,
    /// The environment light (constant), if any: radiance of escaped rays.
    pub environment: Option<u32>,
    pub textures: Vec<RenderTexture>,
    pub camera: CameraModel,
    pub filter: PixelFilter,
    /// The rendered window (the film's crop) in pixels of the full film.
    pub crop: (u32, u32, u32, u32),
    /// Samples per pixel asked for by the scene file.
    pub scene_spp: u32,
    pub scene_seed: u32,
    pub scene_integrator: crate::scene::Integrator,
}

fn rgb(s: &SpectrumParam, role: SpectrumRole, textures: &[Option<RenderTexture>], what: &str) -> Result<Color, RenderError> {
    match s {
        SpectrumParam::Value(v) => spectrum_to_rgb(v, role).map(|c| Color::Constant(Vec3::from(c))).map_err(|e| RenderError::Unsupported(format!("{what}: {e}; this spectrum"))),
        SpectrumParam::Texture(i) => match textures.get(*i) {
            Some(Some(_)) => Ok(Color::Texture(*i as u32)),
            _ => Err(RenderError::Unsupported(format!("{what}: this texture kind"))),
        },
    }
}

fn constant_rgb(s: &SpectrumParam, role: SpectrumRole, what: &str) -> Result<Vec3, RenderError> {
    match s {
        SpectrumParam::Value(v) => spectrum_to_rgb(v, role).map(Vec3::from).map_err(|e| RenderError::Unsupported(format!("{what}: {e}; this spectrum"))),
        SpectrumParam::Texture(_) => Err(RenderError::Unsupported(format!("{what}: a textured value"))),
    }
}

impl World {
    pub fn new(scene: &Scene) -> Result<World, RenderError> {
        // textures (None: a kind we cannot evaluate; an error only if something uses it)
        let scene_textures: Vec<Option<RenderTexture>> = scene
            .textures
            .iter()
            .map(|t| RenderTexture::from_scene(t, |c| constant_rgb(c, SpectrumRole::Reflectance, "checkerboard colour").ok()))
            .collect();

        // materials, by scene bsdf index
        let mut materials: Vec<Material> = vec![Material::Diffuse { reflectance: Color::Constant(Vec3::splat(0.5)) }];
        let mut leaf_index: Vec<Option<u32>> = vec![None; scene.bsdfs.len()];
        let mut leaf = |i: usize, materials: &mut Vec<Material>, who: &str| -> Result<u32, RenderError> {
            if let Some(m) = leaf_index[i] {
                return Ok(m);
            }
            let m = match &scene.bsdfs[i] {
                Bsdf::Diffuse { reflectance } => Material::Diffuse { reflectance: rgb(reflectance, SpectrumRole::Reflectance, &scene_textures, "diffuse reflectance")? },
                other => return Err(RenderError::Unsupported(format!("bsdf \"{}\" (used by {who})", other.kind()))),
            };
            materials.push(m);
            let k = (materials.len() - 1) as u32;
            leaf_index[i] = Some(k);
            Ok(k)
        };

        let mut shapes = Vec::with_capacity(scene.shapes.len());
        let mut lights = Vec::new();
        let mut geometry: Vec<Shape> = Vec::with_capacity(scene.shapes.len());
        for (k, s) in scene.shapes.iter().enumerate() {
            let who = match &s.id {
                Some(id) => format!("shape \"{id}\""),
                None => format!("shape {k} ({})", s.kind()),
            };
            let (front, back) = match s.bsdf {
                None => (0, None),
                Some(b) => match &scene.bsdfs[b] {
                    Bsdf::TwoSided { front, back } => (leaf(*front, &mut materials, &who)?, Some(leaf(*back, &mut materials, &who)?)),
                    _ => (leaf(b, &mut materials, &who)?, None),
                },
            };
            let light = match s.emitter {
                None => None,
                Some(e) => match &scene.emitters[e] {
                    Emitter::Area { radiance, .. } => {
                        let radiance = constant_rgb(radiance, SpectrumRole::Emission, &format!("area emitter radiance of {who}"))?;
                        lights.push(Light::Area { shape: k as u32, radiance, flip: s.flip_normals });
                        Some((lights.len() - 1) as u32)
                    }
                    other => return Err(RenderError::Unsupported(format!("emitter \"{}\" on {who}", other.kind()))),
                },
            };
            shapes.push(ShapeInfo { front, back, light, flip: s.flip_normals });
            geometry.push(s.shape.clone());
        }

        let mut environment = None;
        for (k, e) in scene.emitters.iter().enumerate() {
            match e {
                Emitter::Area { .. } => {}
                Emitter::Point { position, intensity } => {
                    let intensity = constant_rgb(intensity, SpectrumRole::Emission, "point emitter intensity")?;
                    lights.push(Light::Point { position: *position, intensity });
                }
                Emitter::Constant { radiance } => {
                    if environment.is_some() {
                        return Err(RenderError::Unsupported("more than one environment emitter".into()));
                    }
                    let radiance = constant_rgb(radiance, SpectrumRole::Emission, "constant emitter radiance")?;
                    lights.push(Light::Constant { radiance });
                    environment = Some((lights.len() - 1) as u32);
                }
                other => return Err(RenderError::Unsupported(format!("emitter \"{}\" (emitter {k})", other.kind()))),
            }
        }

        let textures = scene_textures.into_iter().map(|t| t.unwrap_or(RenderTexture::Constant(Vec3::ZERO))).collect();
        let film = &scene.sensor.film;
        let crop = (film.crop_offset_x, film.crop_offset_y, film.crop_width.max(1), film.crop_height.max(1));
        Ok(World {
            accel: Accel::build(geometry),
            shapes,
            materials,
            lights,
            environment,
            textures,
            camera: CameraModel::new(&scene.sensor.camera, film),
            filter: PixelFilter::new(film.rfilter, crop.2, crop.3),
            crop,
            scene_spp: scene.sensor.sampler.sample_count,
            scene_seed: scene.sensor.sampler.seed,
            scene_integrator: scene.integrator.clone(),
        })
    }

    #[inline]
    pub fn geometry(&self) -> &[Shape] {
        self.accel.shapes()
    }

    /// Probability of choosing light `i` for a light sample.
    #[inline]
    pub fn light_pmf(&self) -> f32 {
        if self.lights.is_empty() {
            0.0
        } else {
            1.0 / self.lights.len() as f32
        }
    }

    /// Radiance of the environment towards −d (rays that escape).
    #[inline]
    pub fn environment_radiance(&self, _d: Vec3) -> Vec3 {
        match self.environment.map(|i| self.lights[i as usize]) {
            Some(Light::Constant { radiance }) => radiance,
            _ => Vec3::ZERO,
        }
    }

    /// The nearest surface along the ray, prepared for shading.
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<Interaction> {
        let mut hit = self.accel.intersect(ray)?;
        let info = self.shapes[hit.shape as usize];
        if info.flip {
            hit.n_geo = -hit.n_geo;
            hit.n_shading = -hit.n_shading;
        }
        let d = ray.d.normalize();
        let mut frame = Frame::from_normal(hit.n_shading);
        let mut wi = frame.to_local(-d);
        let mut material = info.front;
        if wi.z < 0.0 {
            if let Some(back) = info.back {
                frame = Frame::from_normal(-hit.n_shading);
                wi = frame.to_local(-d);
                material = back;
            }
        }
        Some(Interaction { hit, frame, wi, material, light: info.light })
    }

    #[inline]
    pub fn occluded(&self, ray: &Ray) -> bool {
        self.accel.occluded(ray)
    }

    /// Radiance emitted by the surface of `it` towards the previous vertex (area lights).
    #[inline]
    pub fn emitted(&self, it: &Interaction) -> Vec3 {
        match it.light.map(|i| self.lights[i as usize]) {
            // normals are already flipped for flip_normals shapes
            Some(Light::Area { radiance, .. }) => Light::area_radiance(radiance, false, it.hit.n_shading, it.frame.to_world(it.wi)),
            _ => Vec3::ZERO,
        }
    }

    #[inline]
    pub fn surface_context(&self, it: &Interaction) -> SurfaceContext<'_> {
        SurfaceContext { uv: it.hit.uv, textures: &self.textures }
    }

    /// Width and height of the rendered window.
    pub fn size(&self) -> (u32, u32) {
        (self.crop.2, self.crop.3)
    }

    /// Full-film position (pixels) of a position (x, y) in the rendered window.
    #[inline]
    pub fn film_position(&self, x: f32, y: f32) -> Vec2 {
        Vec2::new(self.crop.0 as f32 + x, self.crop.1 as f32 + y)
    }
}
