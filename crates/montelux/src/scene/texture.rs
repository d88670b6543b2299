//! Textures evaluated at a surface point, and colours that are either a constant or a
//! texture. A bitmap is looked up at uv' = M·(u, v, 1) in texel space x = u'·W (row 0 the
//! image's top row at v' = 0, as Mitsuba 3 does): `nearest` takes texel ⌊x⌋, `bilinear`
//! blends the four texels around x − ½; indices outside the image wrap by `repeat`
//! (i mod W), `mirror` (period 2W, reflected) or `clamp`. A checkerboard is colour0 where
//! frac(u') and frac(v') are both at most ½ or both above, colour1 elsewhere.
//!
//! Read as one value (a [`Scalar`]: roughness, opacity, blend weight) a texture gives what
//! Mitsuba 3's `eval_1` gives: a bitmap its luminance 0.2126 R + 0.7152 G + 0.0722 B (a grey
//! one its value); a checkerboard the channel mean (R + G + B)/3 of a colour (the `eval_1` of
//! Mitsuba's constant `srgb` colours; a grey colour its value) — and of the *other* colour
//! than `eval` picks: colour0 where exactly one of frac(u'), frac(v') is above ½. Mitsuba's
//! `src/textures/checkerboard.cpp` compares the two masks with `neq` in `eval_1` and `eq`
//! in `eval` (checked in v3.9.1, whose renders are the references), so the same checkerboard
//! is one pattern as a colour and its complement as a roughness. montelux does the same.

use std::sync::Arc;

use glam::{Mat3, Vec2, Vec3};

use crate::geometry::TriangleMesh;
use crate::image::Image;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FilterType {
    Nearest,
    Bilinear,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WrapMode {
    Repeat,
    Mirror,
    Clamp,
}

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

/// A texture ready to evaluate (RGB).
#[derive(Clone, Debug)]
pub enum RenderTexture {
    Bitmap {
        image: Arc<Image>,
        filter: FilterType,
        wrap: WrapMode,
        to_uv: Mat3,
    },
    Checkerboard {
        color0: Vec3,
        color1: Vec3,
        to_uv: Mat3,
    },
    Constant(Vec3),
    /// A per-vertex or per-face attribute of the hit mesh, times `scale`: evaluated by the
    /// material dispatch, which knows the mesh (`MaterialContext::color`); `eval` gives 0.
    MeshAttribute {
        name: String,
        scale: f32,
    },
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
/// value, as Mitsuba's `eval_1` reads it ([`RenderTexture::eval_1`]).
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

#[inline]
fn luminance_or_grey(c: Vec3) -> f32 {
    if c.x == c.y && c.y == c.z {
        c.x
    } else {
        0.212671 * c.x + 0.715160 * c.y + 0.072169 * c.z
    }
}

#[inline]
fn map_uv(m: &Mat3, uv: Vec2) -> Vec2 {
    let p = *m * Vec3::new(uv.x, uv.y, 1.0);
    Vec2::new(p.x, p.y)
}

/// Whether uv' = M·uv lies on a checkerboard square of colour0 (for `eval`): frac(u') and
/// frac(v') both above ½ or both not, as Mitsuba's `(uv − ⌊uv⌋) > .5` masks compare.
#[inline]
fn checker_even(m: &Mat3, uv: Vec2) -> bool {
    let p = map_uv(m, uv);
    (p.x - p.x.floor() > 0.5) == (p.y - p.y.floor() > 0.5)
}

#[inline]
fn wrap(i: i64, n: i64, mode: WrapMode) -> usize {
    let r = match mode {
        WrapMode::Repeat => i.rem_euclid(n),
        WrapMode::Clamp => i.clamp(0, n - 1),
        WrapMode::Mirror => {
            let k = i.rem_euclid(2 * n);
            if k >= n {
                2 * n - 1 - k
            } else {
                k
            }
        }
    };
    r as usize
}

impl RenderTexture {
    #[inline]
    fn texel(image: &Image, x: usize, y: usize) -> Vec3 {
        let c = image.num_channels();
        let i = (y * image.width + x) * c;
        let px = &image.data[i..i + c];
        if c >= 3 {
            Vec3::new(px[0], px[1], px[2])
        } else {
            Vec3::splat(px[0])
        }
    }

    /// The value at a surface point: `eval(uv)`, or the mesh attribute of the hit triangle.
    #[inline]
    pub fn at(&self, ctx: &SurfaceContext) -> Vec3 {
        match self {
            RenderTexture::MeshAttribute { name, scale } => {
                let v = ctx.mesh.and_then(|m| m.attribute_index(name).map(|k| crate::scene::mesh_attribute::eval_attribute(m, k, ctx.prim, ctx.bary)));
                v.unwrap_or(Vec3::ZERO) * *scale
            }
            t => t.eval(ctx.uv),
        }
    }

    /// The value at a surface point read as one number (see the header): `eval_1(uv)`, or
    /// the luminance of the mesh attribute.
    #[inline]
    pub fn at_1(&self, ctx: &SurfaceContext) -> f32 {
        match self {
            RenderTexture::MeshAttribute { .. } => luminance_or_grey(self.at(ctx)),
            t => t.eval_1(ctx.uv),
        }
    }

    /// The texture at uv read as one number, as Mitsuba 3's `eval_1` (see the header): the
    /// luminance of `eval`, but for a checkerboard the channel mean of the colour `eval`
    /// does not pick (a grey value as it is, either way).
    #[inline]
    pub fn eval_1(&self, uv: Vec2) -> f32 {
        match self {
            RenderTexture::Checkerboard { color0, color1, to_uv } => {
                let c = if checker_even(to_uv, uv) { *color1 } else { *color0 };
                if c.x == c.y && c.y == c.z {
                    c.x
                } else {
                    (c.x + c.y + c.z) / 3.0
                }
            }
            t => luminance_or_grey(t.eval(uv)),
        }
    }

    pub fn eval(&self, uv: Vec2) -> Vec3 {
        match self {
            RenderTexture::Constant(c) => *c,
            // needs the hit mesh: see `at` (uv alone cannot say)
            RenderTexture::MeshAttribute { .. } => Vec3::ZERO,
            RenderTexture::Checkerboard { color0, color1, to_uv } => {
                if checker_even(to_uv, uv) {
                    *color0
                } else {
                    *color1
                }
            }
            RenderTexture::Bitmap { image, filter, wrap: mode, to_uv } => {
                let (w, h) = (image.width as i64, image.height as i64);
                if w == 0 || h == 0 {
                    return Vec3::ZERO;
                }
                let p = map_uv(to_uv, uv);
                if !p.is_finite() {
                    return Vec3::ZERO;
                }
                let (x, y) = (p.x as f64 * w as f64, p.y as f64 * h as f64);
                match filter {
                    FilterType::Nearest => {
                        let (ix, iy) = (wrap(x.floor() as i64, w, *mode), wrap(y.floor() as i64, h, *mode));
                        Self::texel(image, ix, iy)
                    }
                    FilterType::Bilinear => {
                        let (x, y) = (x - 0.5, y - 0.5);
                        let (x0, y0) = (x.floor(), y.floor());
                        let (fx, fy) = ((x - x0) as f32, (y - y0) as f32);
                        let (x0, y0) = (x0 as i64, y0 as i64);
                        let (xa, xb) = (wrap(x0, w, *mode), wrap(x0 + 1, w, *mode));
                        let (ya, yb) = (wrap(y0, h, *mode), wrap(y0 + 1, h, *mode));
                        let top = Self::texel(image, xa, ya) * (1.0 - fx) + Self::texel(image, xb, ya) * fx;
                        let bottom = Self::texel(image, xa, yb) * (1.0 - fx) + Self::texel(image, xb, yb) * fx;
                        top * (1.0 - fy) + bottom * fy
                    }
                }
            }
        }
    }

    pub fn average(&self) -> Vec3 {
        match self {
            RenderTexture::Constant(c) => *c,
            // never asked for: mesh attributes are allowed only where no mean is needed
            // (diffuse reflectance, blend weight, mask opacity; see material_build.rs)
            RenderTexture::MeshAttribute { scale, .. } => Vec3::splat(0.5 * scale),
            RenderTexture::Checkerboard { color0, color1, .. } => 0.5 * (*color0 + *color1),
            RenderTexture::Bitmap { image, .. } => {
                let n = (image.width * image.height).max(1);
                let mut sum = glam::DVec3::ZERO;
                for y in 0..image.height {
                    for x in 0..image.width {
                        sum += Self::texel(image, x, y).as_dvec3();
                    }
                }
                (sum / n as f64).as_vec3()
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Gradient of a bitmap in uv (for bump maps), as Mitsuba 3's `BitmapTexture::eval_1_grad`
// (v3.9.1). For bilinear filtering, with x = u'W − ½, y = v'H − ½ (uv' = M·uv), the four
// texels f₀₀, f₁₀, f₀₁, f₁₁ around (x, y) (their luminance for RGB images) and the weights
// w₁ = (x − ⌊x⌋, y − ⌊y⌋), w₀ = 1 − w₁:
//   ∂f/∂x = w₀,y (f₁₀ − f₀₀) + w₁,y (f₁₁ − f₀₁),   ∂f/∂y = w₀,x (f₀₁ − f₀₀) + w₁,x (f₁₁ − f₁₀),
//   ∇_uv f = (W (M₀₀ ∂f/∂x + M₁₀ ∂f/∂y), H (M₀₁ ∂f/∂x + M₁₁ ∂f/∂y))
// (Mitsuba applies the resolution after the transposed 2×2 part of M, so for non-square
// images under a rotating M this is not the exact chain rule: kept as Mitsuba has it).
// Nearest filtering: zero. Other textures: None (Mitsuba has no gradient for them).
// ---------------------------------------------------------------------------------------
impl RenderTexture {
    pub fn eval_gradient(&self, uv: Vec2) -> Option<Vec2> {
        let RenderTexture::Bitmap { image, filter, wrap: mode, to_uv } = self else { return None };
        let (w, h) = (image.width as i64, image.height as i64);
        if *filter == FilterType::Nearest || w == 0 || h == 0 {
            return Some(Vec2::ZERO);
        }
        let p = map_uv(to_uv, uv);
        if !p.is_finite() {
            return Some(Vec2::ZERO);
        }
        let (x, y) = (p.x as f64 * w as f64 - 0.5, p.y as f64 * h as f64 - 0.5);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = ((x - x0) as f32, (y - y0) as f32);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let (xa, xb) = (wrap(x0, w, *mode), wrap(x0 + 1, w, *mode));
        let (ya, yb) = (wrap(y0, h, *mode), wrap(y0 + 1, h, *mode));
        let rgb = image.num_channels() >= 3;
        let f = |x: usize, y: usize| {
            let v = Self::texel(image, x, y);
            if rgb {
                v.dot(Vec3::new(0.212671, 0.715160, 0.072169))
            } else {
                v.x
            }
        };
        let (f00, f10, f01, f11) = (f(xa, ya), f(xb, ya), f(xa, yb), f(xb, yb));
        let dfx = (1.0 - fy) * (f10 - f00) + fy * (f11 - f01);
        let dfy = (1.0 - fx) * (f01 - f00) + fx * (f11 - f10);
        let (c0, c1) = (to_uv.col(0), to_uv.col(1));
        Some(Vec2::new(w as f32 * (c0.x * dfx + c0.y * dfy), h as f32 * (c1.x * dfx + c1.y * dfy)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp() -> RenderTexture {
        // 4×2 image, value = x + 10·y in every channel
        let data: Vec<f32> = (0..2).flat_map(|y| (0..4).flat_map(move |x| [(x + 10 * y) as f32; 3])).collect();
        let image = Image::rgb(4, 2, data).unwrap();
        RenderTexture::Bitmap { image: Arc::new(image), filter: FilterType::Bilinear, wrap: WrapMode::Clamp, to_uv: Mat3::IDENTITY }
    }

    #[test]
    fn render_texture_wrap_modes() {
        assert_eq!(wrap(-1, 4, WrapMode::Repeat), 3);
        assert_eq!(wrap(5, 4, WrapMode::Repeat), 1);
        assert_eq!(wrap(-1, 4, WrapMode::Clamp), 0);
        assert_eq!(wrap(9, 4, WrapMode::Clamp), 3);
        assert_eq!(wrap(4, 4, WrapMode::Mirror), 3);
        assert_eq!(wrap(-1, 4, WrapMode::Mirror), 0);
        assert_eq!(wrap(8, 4, WrapMode::Mirror), 0);
    }

    #[test]
    fn render_texture_bilinear_hits_texel_centres_and_interpolates() {
        let t = ramp();
        // centre of texel (1, 0): u = 1.5/4, v = 0.5/2
        assert!((t.eval(Vec2::new(1.5 / 4.0, 0.25)).x - 1.0).abs() < 1e-5);
        // halfway between texels (1,0) and (2,1)
        assert!((t.eval(Vec2::new(2.0 / 4.0, 0.5)).x - (1.5 + 5.0)).abs() < 1e-4);
        // clamped beyond the edge
        assert!((t.eval(Vec2::new(-3.0, 0.25)).x - 0.0).abs() < 1e-5);
    }

    #[test]
    fn render_texture_checkerboard_quadrants() {
        let c = RenderTexture::Checkerboard { color0: Vec3::ZERO, color1: Vec3::ONE, to_uv: Mat3::IDENTITY };
        assert_eq!(c.eval(Vec2::new(0.25, 0.25)), Vec3::ZERO);
        assert_eq!(c.eval(Vec2::new(0.75, 0.25)), Vec3::ONE);
        assert_eq!(c.eval(Vec2::new(0.75, 0.75)), Vec3::ZERO);
        assert_eq!(c.eval(Vec2::new(-0.25, 0.25)), Vec3::ONE);
    }

    /// Mitsuba 3.9.1 `scalar_rgb`: `mi.load_dict({'type': 'checkerboard', 'color0': {'type':
    /// 'rgb', 'value': [0.2, 0.5, 0.9]}, 'color1': 0.4, 'to_uv': mi.ScalarTransform4f().scale([6,
    /// 3, 1])})`, `eval` and `eval_1` at si.uv: `eval_1` takes the other colour, as its mean.
    #[test]
    fn render_texture_checkerboard_scalar_is_mitsubas_eval_1() {
        let color0 = Vec3::new(0.2, 0.5, 0.9);
        let c = RenderTexture::Checkerboard { color0, color1: Vec3::splat(0.4), to_uv: Mat3::from_diagonal(Vec3::new(6.0, 3.0, 1.0)) };
        // (u, v, eval is color0, Mitsuba's eval_1)
        let mitsuba = [
            (0.05, 0.05, true, 0.4),
            (0.1, 0.1, false, 0.53333336),
            (0.2, 0.05, true, 0.4),
            (0.05, 0.2, false, 0.53333336),
            (0.3, 0.3, true, 0.4),
            (0.9, 0.9, false, 0.53333336),
            (0.25, 0.5, true, 0.4), // u' = 1.5, v' = 1.5: frac exactly ½ is "not above"
            (-0.05, 0.1, false, 0.53333336),
        ];
        for (u, v, first, e1) in mitsuba {
            let uv = Vec2::new(u, v);
            assert_eq!(c.eval(uv), if first { color0 } else { Vec3::splat(0.4) }, "eval at {uv}");
            assert!((c.eval_1(uv) - e1).abs() < 1e-6, "eval_1 at {uv}: {} vs Mitsuba {e1}", c.eval_1(uv));
            let textures = [c.clone()];
            let ctx = SurfaceContext::new(uv, &textures);
            assert_eq!(Scalar::Texture(0).at(&ctx), c.eval_1(uv));
            assert_eq!(Scalar::Texture(0).eval(&textures, uv), c.eval_1(uv));
        }
        // a bitmap's eval_1 stays its luminance (Mitsuba: 0.46506631 for this texel)
        let image = Image::rgb(1, 1, vec![0.2, 0.5, 0.9]).unwrap();
        let b = RenderTexture::Bitmap { image: Arc::new(image), filter: FilterType::Bilinear, wrap: WrapMode::Repeat, to_uv: Mat3::IDENTITY };
        assert!((b.eval_1(Vec2::new(0.3, 0.3)) - 0.465_066_3).abs() < 1e-6);
    }
}
