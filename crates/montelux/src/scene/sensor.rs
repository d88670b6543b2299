//! The sensor: a camera (perspective, thin lens or orthographic, looking along +z of
//! `to_world` with +y up), its film (pixel grid, crop window, reconstruction filter) and its
//! sampler.
//!
//! Perspective (Mitsuba's convention): a film point (x, y) ∈ [0,1]² (x right, y down) maps to
//! the camera-space direction ∝ ((½ − x)·2 tan(fov_x/2), (½ − y)·2 tan(fov_x/2)/aspect, 1):
//! the image's right is the camera's −x (`look_at` puts +x at up × forward, i.e. left), and
//! the principal point is shifted by (offset_x, offset_y) in units of the film size.

use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::settings::Sampler;
use crate::geometry::{Ray, Shape, Transform};

/// Which extent of the film `fov` spans (Mitsuba's `fov_axis`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FovAxis {
    X,
    Y,
    Diagonal,
    Smaller,
    Larger,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Perspective {
    pub to_world: Transform,
    /// The field of view as given, in degrees, along `fov_axis` (from `focal_length` when no
    /// fov was given: fov = 2 atan(√(36²+24²) / 2f) along the diagonal).
    pub fov: f32,
    pub fov_axis: FovAxis,
    /// The horizontal field of view (degrees) this gives for the film's aspect ratio.
    pub x_fov: f32,
    pub principal_point_offset_x: f32,
    pub principal_point_offset_y: f32,
    pub near_clip: f32,
    pub far_clip: f32,
    pub focus_distance: f32,
}

/// Mitsuba's `thinlens`: the perspective camera's film mapping (no principal-point offset)
/// with a circular aperture of radius `aperture_radius` at the camera's origin, in focus at
/// camera-space depth z = `focus_distance` (scene/sensors/thinlens.rs has the math).
#[derive(Clone, Debug, PartialEq)]
pub struct ThinLens {
    /// Camera to world, rigid (Mitsuba refuses a scale).
    pub to_world: Transform,
    /// The field of view as given (degrees) along `fov_axis`, as for `Perspective`.
    pub fov: f32,
    pub fov_axis: FovAxis,
    /// The horizontal field of view (degrees).
    pub x_fov: f32,
    pub aperture_radius: f32,
    pub focus_distance: f32,
    pub near_clip: f32,
    pub far_clip: f32,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Orthographic {
    /// Maps the [−1,1]² (x, y) square at z ∈ [near, far] to world space.
    pub to_world: Transform,
    pub near_clip: f32,
    pub far_clip: f32,
}

#[derive(Clone, Debug)]
pub enum Camera {
    Perspective(Perspective),
    ThinLens(ThinLens),
    Orthographic(Orthographic),
    /// Mitsuba's `batch`: these cameras side by side, camera i drawing the film's columns
    /// [i·W/n, (i+1)·W/n) as its own W/n × H film (scene/sensors/batch.rs).
    Batch(Vec<Camera>),
    /// A sensor that generates its own rays (scene/sensors/*.rs: radiancemeter, …).
    Plugin(Arc<dyn SensorModel>),
}

impl PartialEq for Camera {
    fn eq(&self, other: &Camera) -> bool {
        match (self, other) {
            (Camera::Perspective(a), Camera::Perspective(b)) => a == b,
            (Camera::ThinLens(a), Camera::ThinLens(b)) => a == b,
            (Camera::Batch(a), Camera::Batch(b)) => a == b,
            (Camera::Orthographic(a), Camera::Orthographic(b)) => a == b,
            (Camera::Plugin(a), Camera::Plugin(b)) => Arc::ptr_eq(a, b),
            _ => false,
        }
    }
}

impl Camera {
    pub fn to_world(&self) -> &Transform {
        match self {
            Camera::Perspective(p) => &p.to_world,
            Camera::ThinLens(t) => &t.to_world,
            Camera::Batch(c) => c.first().map_or(&Transform::IDENTITY, |c| c.to_world()),
            Camera::Orthographic(o) => &o.to_world,
            Camera::Plugin(s) => s.to_world(),
        }
    }
    /// Camera position in world space.
    pub fn origin(&self) -> Vec3 {
        self.to_world().point(Vec3::ZERO)
    }
    /// Unit viewing direction (+z of the camera) in world space.
    pub fn direction(&self) -> Vec3 {
        self.to_world().vector(Vec3::Z).normalize_or_zero()
    }
    pub fn kind(&self) -> &'static str {
        match self {
            Camera::Perspective(_) => "perspective",
            Camera::ThinLens(_) => "thinlens",
            Camera::Batch(_) => "batch",
            Camera::Orthographic(_) => "orthographic",
            Camera::Plugin(s) => s.kind(),
        }
    }
}

/// Pixel reconstruction filter (weights of a sample at offset (dx, dy) pixels:
/// w(dx)·w(dy)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RFilter {
    /// w = 1 on |d| ≤ ½.
    Box,
    /// w = exp(−d²/2σ²) − exp(−r²/2σ²) on |d| ≤ r = 4σ (Mitsuba's truncation), σ = stddev.
    Gaussian { stddev: f32 },
    /// w = max(0, 1 − |d|/radius).
    Tent { radius: f32 },
}

impl RFilter {
    pub fn kind(&self) -> &'static str {
        match self {
            RFilter::Box => "box",
            RFilter::Gaussian { .. } => "gaussian",
            RFilter::Tent { .. } => "tent",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    pub crop_offset_x: u32,
    pub crop_offset_y: u32,
    pub crop_width: u32,
    pub crop_height: u32,
    pub rfilter: RFilter,
    /// "rgb", "rgba", "luminance", … as given (Mitsuba's default "rgb").
    pub pixel_format: String,
    /// "float16", "float32", "uint32" as given (Mitsuba's default "float16").
    pub component_format: String,
    pub sample_border: bool,
}

impl Default for Film {
    fn default() -> Self {
        Film {
            width: 768,
            height: 576,
            crop_offset_x: 0,
            crop_offset_y: 0,
            crop_width: 768,
            crop_height: 576,
            rfilter: RFilter::Gaussian { stddev: 0.5 },
            pixel_format: "rgb".into(),
            component_format: "float16".into(),
            sample_border: false,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Sensor {
    pub camera: Camera,
    pub film: Film,
    pub sampler: Sampler,
}

/// A sensor that generates its own rays (not in the hot loop: one call per camera sample).
pub trait SensorModel: Send + Sync + std::fmt::Debug {
    /// Mitsuba's plugin name.
    fn kind(&self) -> &'static str;
    /// Sensor to world (its origin and +z viewing direction, for summaries).
    fn to_world(&self) -> &Transform;
    /// The ray through film position (x, y) (pixels of the full film).
    fn ray(&self, x: f32, y: f32) -> Ray;
    /// For sensors that need more random numbers than the film position (a point and a
    /// direction on a surface): the sample's ray and its weight, drawing 2-D uniforms from
    /// `next_2d`; `shapes` are the scene's, by index. None: `ray(x, y)` as it is, weight 1.
    fn sample(&self, _film_ray: &Ray, _shapes: &[Shape], _next_2d: &mut dyn FnMut() -> Vec2) -> Option<(Ray, f32)> {
        None
    }
}
