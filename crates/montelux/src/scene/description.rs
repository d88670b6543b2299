//! The `Scene`: everything a scene file describes, in world space, with a readable summary.

use std::collections::BTreeMap;
use std::fmt;
use std::path::PathBuf;

use super::media::Medium;
use super::properties::Built;
pub use super::properties::Origin;
use super::registry::Emitter;
use super::registry::Material;
use super::sensor::{Camera, Sensor};
use super::settings::Integrator;
use super::texture::RenderTexture;
use crate::geometry::{Shape, Transform};

/// One shape of the scene with what is attached to it.
#[derive(Clone, Debug)]
pub struct SceneShape {
    pub shape: Shape,
    /// Index into `Scene::bsdfs`; None means Mitsuba's default (diffuse, reflectance 0.5;
    /// reflectance 0 on an area emitter).
    pub bsdf: Option<usize>,
    /// Index into `Scene::emitters` of its area emitter.
    pub emitter: Option<usize>,
    pub id: Option<String>,
    /// Normals (and so the emitting side of an area light) point inward.
    pub flip_normals: bool,
    /// Indices into `Scene::media` of the medium inside (behind the normals) and outside:
    /// crossing the shape changes the medium a path is in (Mitsuba's `interior`/`exterior`).
    pub interior: Option<usize>,
    pub exterior: Option<usize>,
}

impl SceneShape {
    pub fn kind(&self) -> &'static str {
        shape_kind(&self.shape)
    }
    pub fn triangle_count(&self) -> usize {
        match &self.shape {
            Shape::Mesh(m) => m.mesh().triangle_count(),
            _ => 0,
        }
    }
}

fn shape_kind(s: &Shape) -> &'static str {
    match s {
        Shape::Mesh(_) => "mesh",
        Shape::Sphere(_) => "sphere",
        Shape::Disk(_) => "disk",
        Shape::Cylinder(_) => "cylinder",
        Shape::SdfGrid(_) => "sdfgrid",
        Shape::Ellipsoids(e) if e.kind() == crate::geometry::ellipsoid::ShellKind::Analytic => "ellipsoids",
        Shape::Ellipsoids(_) => "ellipsoidsmesh",
        Shape::LinearCurve(_) => "linearcurve",
        Shape::BSplineCurve(_) => "bsplinecurve",
    }
}

/// A BSDF of the scene, built by its plugin (scene/bsdf/*.rs, named in registry.rs).
#[derive(Clone, Debug, PartialEq)]
pub struct SceneBsdf {
    /// Mitsuba's plugin name ("roughconductor").
    pub kind: String,
    /// The material as the renderer evaluates it (nested BSDFs inside), or why it cannot.
    pub material: Built<Material>,
    /// Indices into `Scene::bsdfs` of the BSDFs it wraps, in the order it took them.
    pub nested: Vec<usize>,
    /// Longest chain of wrapped BSDFs below it (0 for a BSDF wrapping none).
    pub height: usize,
}

impl SceneBsdf {
    pub fn kind(&self) -> &str {
        &self.kind
    }
}

/// An emitter of the scene, built by its plugin (scene/emitters/*.rs).
#[derive(Clone, Debug)]
pub struct SceneEmitter {
    /// Mitsuba's plugin name ("area").
    pub kind: &'static str,
    /// The emitter as the renderer samples it, or why it cannot.
    pub emitter: Built<Emitter>,
    /// It emits from the surface of the shape that holds it (`SceneShape::emitter`).
    pub on_surface: bool,
}

impl SceneEmitter {
    pub fn kind(&self) -> &str {
        self.kind
    }
}

/// A participating medium of the scene, built by its plugin (scene/media/*.rs).
#[derive(Clone, Debug)]
pub struct SceneMedium {
    /// Mitsuba's plugin name ("homogeneous").
    pub kind: String,
    pub medium: Built<Medium>,
    pub id: Option<String>,
}

/// A texture of the scene, built by its plugin (scene/textures/*.rs).
#[derive(Clone, Debug)]
pub struct SceneTexture {
    /// Mitsuba's plugin name ("bitmap").
    pub kind: String,
    /// As the renderer evaluates it; None: a kind it cannot evaluate yet (an error only where
    /// something uses it).
    pub texture: Option<RenderTexture>,
}

impl SceneTexture {
    pub fn kind(&self) -> &str {
        &self.kind
    }
}

/// A `shapegroup`: shapes (with their BSDFs, media, flip_normals; never emitters) in the
/// group's object space, rendered only through instances.
#[derive(Clone, Debug)]
pub struct SceneGroup {
    pub id: Option<String>,
    pub shapes: Vec<SceneShape>,
}

/// An `instance`: group `group` placed by `to_world`.
#[derive(Clone, Debug)]
pub struct SceneInstance {
    pub group: usize,
    pub to_world: Transform,
    pub id: Option<String>,
    /// How many of `Scene::shapes` were declared before it (Mitsuba's shape order, which
    /// the `aov` integrator's shape_index follows, interleaves shapes and instances).
    pub shapes_before: usize,
}

#[derive(Clone, Debug)]
pub struct Scene {
    pub shapes: Vec<SceneShape>,
    /// Shape groups and their instances (two-level instancing: each group built once).
    pub groups: Vec<SceneGroup>,
    pub instances: Vec<SceneInstance>,
    pub bsdfs: Vec<SceneBsdf>,
    /// Where each of `bsdfs` was written.
    pub bsdf_origins: Vec<Origin>,
    pub emitters: Vec<SceneEmitter>,
    /// Where each of `emitters` was written (an area emitter: its shape).
    pub emitter_origins: Vec<Origin>,
    pub textures: Vec<SceneTexture>,
    /// Participating media (referenced by shapes and the sensor).
    pub media: Vec<SceneMedium>,
    /// The medium the sensor is in (its rays start there).
    pub sensor_medium: Option<usize>,
    /// Camera, film and sampler.
    pub sensor: Sensor,
    pub integrator: Integrator,
    /// The file it was loaded from, if any.
    pub source: Option<PathBuf>,
    /// Every file the load read, the scene file first (includes, meshes, images, spectra):
    /// what another machine needs to load it too.
    pub files: Vec<PathBuf>,
    /// A hash of the scene's text and parameters (fingerprint.rs).
    pub origin: u64,
}

/// Counts and settings of a scene, for `montelux info` and `repr` in Python.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneSummary {
    pub source: Option<PathBuf>,
    pub shapes: usize,
    /// Shapes by kind ("mesh", "sphere", "disk", "cylinder").
    pub shapes_by_kind: BTreeMap<String, usize>,
    /// How many `shapegroup`s there are, and their shapes by kind (each group counted once,
    /// however often it is instanced; the instances are `shapes_by_kind["instance"]`).
    pub groups: usize,
    pub grouped_shapes_by_kind: BTreeMap<String, usize>,
    pub triangles: usize,
    pub vertices: usize,
    pub emitters: usize,
    /// Emitters by kind ("area", "point", …).
    pub emitters_by_kind: BTreeMap<String, usize>,
    pub bsdfs: usize,
    pub textures: usize,
    /// Participating media by kind ("homogeneous", "heterogeneous").
    pub media_by_kind: BTreeMap<String, usize>,
    pub camera: String,
    pub camera_origin: [f32; 3],
    pub camera_direction: [f32; 3],
    /// Horizontal field of view (degrees); None for orthographic cameras.
    pub x_fov: Option<f32>,
    /// A thin lens's (aperture radius, focus distance); None for the other cameras.
    pub lens: Option<(f32, f32)>,
    pub width: u32,
    pub height: u32,
    /// The film's crop window (offset x, y, width, height) when it is not the whole film.
    pub crop: Option<(u32, u32, u32, u32)>,
    pub rfilter: String,
    pub sampler: String,
    pub spp: u32,
    pub integrator: String,
    pub max_depth: i32,
}

impl Scene {
    /// The scene's geometry in one acceleration structure, instances included (groups
    /// built once), with the shape ids the renderer's world uses.
    pub fn build_accel(&self) -> crate::geometry::Accel {
        let groups = self.groups.iter().map(|g| g.shapes.iter().map(|s| s.shape.clone()).collect()).collect();
        let instances = self.instances.iter().map(|i| (i.group as u32, i.to_world)).collect();
        crate::geometry::Accel::build_instanced(self.shapes.iter().map(|s| s.shape.clone()).collect(), groups, instances)
    }

    pub fn summary(&self) -> SceneSummary {
        let mut shapes_by_kind = BTreeMap::new();
        let (mut triangles, mut vertices) = (0, 0);
        // a group's triangles once, however often it is instanced
        for s in self.shapes.iter().chain(self.groups.iter().flat_map(|g| &g.shapes)) {
            if let Shape::Mesh(m) = &s.shape {
                triangles += m.mesh().triangle_count();
                vertices += m.mesh().vertex_count();
            }
        }
        for s in &self.shapes {
            *shapes_by_kind.entry(s.kind().to_string()).or_insert(0) += 1;
        }
        if !self.instances.is_empty() {
            shapes_by_kind.insert("instance".to_string(), self.instances.len());
        }
        let mut grouped_shapes_by_kind = BTreeMap::new();
        for s in self.groups.iter().flat_map(|g| &g.shapes) {
            *grouped_shapes_by_kind.entry(s.kind().to_string()).or_insert(0) += 1;
        }
        let mut emitters_by_kind = BTreeMap::new();
        for e in &self.emitters {
            *emitters_by_kind.entry(e.kind().to_string()).or_insert(0) += 1;
        }
        let cam = &self.sensor.camera;
        SceneSummary {
            source: self.source.clone(),
            shapes: self.shapes.len() + self.instances.len(),
            shapes_by_kind,
            groups: self.groups.len(),
            grouped_shapes_by_kind,
            triangles,
            vertices,
            emitters: self.emitters.len(),
            emitters_by_kind,
            bsdfs: self.bsdfs.len(),
            textures: self.textures.len(),
            media_by_kind: {
                let mut m = BTreeMap::new();
                for medium in &self.media {
                    *m.entry(medium.kind.clone()).or_insert(0) += 1;
                }
                m
            },
            camera: cam.kind().to_string(),
            camera_origin: cam.origin().to_array(),
            camera_direction: cam.direction().to_array(),
            x_fov: match cam {
                Camera::Perspective(p) => Some(p.x_fov),
                Camera::ThinLens(t) => Some(t.x_fov),
                Camera::Orthographic(_) | Camera::Batch(_) | Camera::Plugin(_) => None,
            },
            lens: match cam {
                Camera::ThinLens(t) => Some((t.aperture_radius, t.focus_distance)),
                _ => None,
            },
            width: self.sensor.film.width,
            height: self.sensor.film.height,
            crop: {
                let f = &self.sensor.film;
                let c = (f.crop_offset_x, f.crop_offset_y, f.crop_width, f.crop_height);
                (c != (0, 0, f.width, f.height)).then_some(c)
            },
            rfilter: self.sensor.film.rfilter.kind().to_string(),
            sampler: self.sensor.sampler.kind.name().to_string(),
            spp: self.sensor.sampler.sample_count,
            integrator: self.integrator.describe(),
            max_depth: self.integrator.max_depth(),
        }
    }
}

fn counts(m: &BTreeMap<String, usize>) -> String {
    if m.is_empty() {
        return "none".into();
    }
    m.iter().map(|(k, v)| format!("{v} {k}")).collect::<Vec<_>>().join(", ")
}

impl fmt::Display for SceneSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.source {
            Some(p) => writeln!(f, "scene      {}", p.display())?,
            None => writeln!(f, "scene      (built in)")?,
        }
        writeln!(f, "shapes     {} ({})", self.shapes, counts(&self.shapes_by_kind))?;
        if self.groups > 0 {
            let n: usize = self.grouped_shapes_by_kind.values().sum();
            writeln!(f, "groups     {} shapegroup(s) of {n} shapes in all ({})", self.groups, counts(&self.grouped_shapes_by_kind))?;
        }
        writeln!(f, "triangles  {} ({} vertices)", self.triangles, self.vertices)?;
        writeln!(f, "emitters   {} ({})", self.emitters, counts(&self.emitters_by_kind))?;
        writeln!(f, "materials  {} bsdfs, {} textures", self.bsdfs, self.textures)?;
        if !self.media_by_kind.is_empty() {
            let n: usize = self.media_by_kind.values().sum();
            writeln!(f, "media      {n} ({}; rendered by volpath and volpathmis, ignored by path and direct as in Mitsuba)", counts(&self.media_by_kind))?;
        }
        let [ox, oy, oz] = self.camera_origin;
        let [dx, dy, dz] = self.camera_direction;
        write!(f, "camera     {} at ({ox}, {oy}, {oz}) looking ({dx:.4}, {dy:.4}, {dz:.4})", self.camera)?;
        if let Some(fov) = self.x_fov {
            write!(f, ", fov_x {fov:.4}°")?;
        }
        match self.lens {
            Some((radius, focus)) => writeln!(f, ", aperture radius {radius}, focus distance {focus}")?,
            None => writeln!(f)?,
        }
        write!(f, "film       {}×{}", self.width, self.height)?;
        if let Some((x, y, w, h)) = self.crop {
            write!(f, ", crop {w}×{h} at ({x}, {y})")?;
        }
        writeln!(f, ", {} filter", self.rfilter)?;
        writeln!(f, "sampler    {}, {} spp", self.sampler, self.spp)?;
        write!(f, "integrator {}, max_depth {}", self.integrator, self.max_depth)
    }
}
