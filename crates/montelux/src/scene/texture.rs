//! Textures evaluated at a surface point, and colours that are either a constant or a
//! texture. Each texture plugin (scene/textures/, one file each) implements [`Texture`]; the
//! renderer holds them as [`RenderTexture`]s (shared trait objects: a texture lookup is a
//! bilinear fetch or a checker test, so its one indirect call costs little, and a new
//! texture needs no edit outside its file and its registry line).
//!
//! Read as one value (a [`Scalar`]: roughness, opacity, blend weight) a texture gives what
//! Mitsuba 3's `eval_1` gives: by default the luminance 0.2126 R + 0.7152 G + 0.0722 B of
//! `eval` (a grey value as it is); a texture may say otherwise (the checkerboard does).

use std::any::Any;
use std::fmt::Debug;
use std::sync::Arc;

use glam::{Mat3, Vec2, Vec3};

use crate::geometry::TriangleMesh;

/// What a material needs to know of the surface point besides the directions: its uv and
/// the textures, and for mesh-attribute textures the hit mesh, triangle and barycentrics.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceContext<'a> {
    pub uv: Vec2,
    pub textures: &'a [RenderTexture],
    pub mesh: Option<&'a TriangleMesh>,
    pub prim: u32,
    pub bary: Vec2,
}

impl<'a> SurfaceContext<'a> {
    /// A context off any mesh.
    pub const fn new(uv: Vec2, textures: &'a [RenderTexture]) -> Self {
        SurfaceContext { uv, textures, mesh: None, prim: 0, bary: Vec2::ZERO }
    }
}

/// A texture as the renderer evaluates it (RGB, or one value as Mitsuba's `eval_1`).
pub trait Texture: Debug + Send + Sync + Any {
    /// The value at uv.
    fn eval(&self, uv: Vec2) -> Vec3;
    /// The mean over the texture (for light power and summaries).
    fn average(&self) -> Vec3;
    /// The value at uv read as one number (see the header).
    #[inline]
    fn eval_1(&self, uv: Vec2) -> f32 {
        luminance_or_grey(self.eval(uv))
    }
    /// The value at a surface point (a texture of the hit mesh's attributes needs more than uv).
    #[inline]
    fn at(&self, ctx: &SurfaceContext) -> Vec3 {
        self.eval(ctx.uv)
    }
    /// The value at a surface point read as one number.
    #[inline]
    fn at_1(&self, ctx: &SurfaceContext) -> f32 {
        self.eval_1(ctx.uv)
    }
    /// The scalar mean Mitsuba's `Texture::mean()` reports in RGB variants (the plastics'
    /// sampling weight): by default the mean luminance (luminance is linear, so that of
    /// the mean).
    fn mitsuba_mean(&self) -> f32 {
        self.average().dot(Vec3::new(0.212671, 0.715160, 0.072169))
    }
    /// ∇_uv of the value read as one number, for bump maps; None: this texture has none.
    fn eval_gradient(&self, _uv: Vec2) -> Option<Vec2> {
        None
    }
    /// Whether it needs the hit mesh (`at`), so that uv alone (`eval`) cannot evaluate it.
    fn needs_mesh(&self) -> bool {
        false
    }
}

/// A texture of the world, shared between the scene and its renders.
pub type RenderTexture = Arc<dyn Texture>;

/// The value of `texture` as what it is (tests and summaries that look inside).
pub fn downcast<T: Texture>(texture: &RenderTexture) -> Option<&T> {
    let any: &dyn Any = &**texture;
    any.downcast_ref::<T>()
}

/// The same value everywhere (a `rawconstant`, or a stand-in for a texture that cannot be
/// evaluated, never read).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantTexture(pub Vec3);

impl ConstantTexture {
    pub fn shared(v: Vec3) -> RenderTexture {
        Arc::new(ConstantTexture(v))
    }
}

impl Texture for ConstantTexture {
    #[inline]
    fn eval(&self, _uv: Vec2) -> Vec3 {
        self.0
    }
    fn average(&self) -> Vec3 {
        self.0
    }
    fn mitsuba_mean(&self) -> f32 {
        (self.0.x + self.0.y + self.0.z) / 3.0
    }
}

/// A colour parameter: constant, or a texture index into `World::textures`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Color {
    Constant(Vec3),
    Texture(u32),
}

impl Color {
    #[inline]
    pub fn eval(&self, textures: &[RenderTexture], uv: Vec2) -> Vec3 {
        match *self {
            Color::Constant(c) => c,
            Color::Texture(i) => textures[i as usize].eval(uv),
        }
    }
    /// The colour at a surface point, mesh attributes included.
    #[inline]
    pub fn at(&self, ctx: &SurfaceContext) -> Vec3 {
        match *self {
            Color::Constant(c) => c,
            Color::Texture(i) => ctx.textures[i as usize].at(ctx),
        }
    }

    /// The colour's mean over the texture (for light power and summaries).
    pub fn average(&self, textures: &[RenderTexture]) -> Vec3 {
        match *self {
            Color::Constant(c) => c,
            Color::Texture(i) => textures[i as usize].average(),
        }
    }
}

/// A scalar parameter (roughness, opacity, weight): constant, or a texture read as one
/// value, as Mitsuba's `eval_1` reads it ([`Texture::eval_1`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scalar {
    Constant(f32),
    Texture(u32),
}

impl Scalar {
    /// The value at a surface point, mesh attributes included.
    #[inline]
    pub fn at(&self, ctx: &SurfaceContext) -> f32 {
        match *self {
            Scalar::Constant(v) => v,
            Scalar::Texture(i) => ctx.textures[i as usize].at_1(ctx),
        }
    }

    #[inline]
    pub fn eval(&self, textures: &[RenderTexture], uv: Vec2) -> f32 {
        match *self {
            Scalar::Constant(v) => v,
            Scalar::Texture(i) => textures[i as usize].eval_1(uv),
        }
    }
}

/// A grey value as it is, else the luminance (Rec. 709 / sRGB primaries).
#[inline]
pub fn luminance_or_grey(c: Vec3) -> f32 {
    if c.x == c.y && c.y == c.z {
        c.x
    } else {
        0.212671 * c.x + 0.715160 * c.y + 0.072169 * c.z
    }
}

/// uv' = M·(u, v, 1).
#[inline]
pub fn map_uv(m: &Mat3, uv: Vec2) -> Vec2 {
    let p = *m * Vec3::new(uv.x, uv.y, 1.0);
    Vec2::new(p.x, p.y)
}
