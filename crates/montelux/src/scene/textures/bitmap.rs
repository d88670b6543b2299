//! `bitmap`: an image looked up at uv' = M·(u, v, 1) in texel space x = u'·W (row 0 the
//! image's top row at v' = 0, as Mitsuba 3 does): `nearest` takes texel ⌊x⌋, `bilinear`
//! blends the four texels around x − ½; indices outside the image wrap by `repeat`
//! (i mod W), `mirror` (period 2W, reflected) or `clamp`. As one value: its luminance (a
//! grey image its value). PNG, JPEG, BMP, EXR, HDR and PFM files (`image::read_texture`).
//!
//! Gradient of a bitmap in uv (for bump maps), as Mitsuba 3's `BitmapTexture::eval_1_grad`
//! (v3.9.1). For bilinear filtering, with x = u'W − ½, y = v'H − ½ (uv' = M·uv), the four
//! texels f₀₀, f₁₀, f₀₁, f₁₁ around (x, y) (their luminance for RGB images) and the weights
//! w₁ = (x − ⌊x⌋, y − ⌊y⌋), w₀ = 1 − w₁:
//!   ∂f/∂x = w₀,y (f₁₀ − f₀₀) + w₁,y (f₁₁ − f₀₁),   ∂f/∂y = w₀,x (f₀₁ − f₀₀) + w₁,x (f₁₁ − f₁₀),
//!   ∇_uv f = (W (M₀₀ ∂f/∂x + M₁₀ ∂f/∂y), H (M₀₁ ∂f/∂x + M₁₁ ∂f/∂y))
//! (Mitsuba applies the resolution after the transposed 2×2 part of M, so for non-square
//! images under a rotating M this is not the exact chain rule: kept as Mitsuba has it).
//! Nearest filtering: zero. Other textures: None (Mitsuba has no gradient for them).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `filename` | string | required | the image (searched in the `<path>` folders and the scene's) |
//! | `filter_type` | string | `bilinear` | `nearest` or `bilinear` |
//! | `wrap_mode` | string | `repeat` | `repeat`, `mirror` or `clamp` |
//! | `raw` | boolean | false | values as stored (no sRGB decoding), as normal and bump maps need |
//! | `to_uv` | transform | identity | M, the uv map (0.x files: `uoffset`, `voffset`, `uscale`, `vscale`) |
//! | `accel` | boolean | true | accepted |
//! | `format` | string | `auto` | `auto` (or `variant`) only |

use std::sync::Arc;

use glam::{Mat3, Mat4, Vec2, Vec3};

use super::TexturePlugin;
use crate::image::Image;
use crate::input::excerpt;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};
use crate::scene::texture::{map_uv, Texture};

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

/// An image, its filter, its wrap mode and its uv map M.
#[derive(Clone, Debug)]
pub struct BitmapTexture {
    pub image: Arc<Image>,
    pub filter: FilterType,
    pub wrap: WrapMode,
    pub to_uv: Mat3,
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

#[inline]
pub fn texel(image: &Image, x: usize, y: usize) -> Vec3 {
    let c = image.num_channels();
    let i = (y * image.width + x) * c;
    let px = &image.data[i..i + c];
    if c >= 3 {
        Vec3::new(px[0], px[1], px[2])
    } else {
        Vec3::splat(px[0])
    }
}

impl Texture for BitmapTexture {
    fn eval(&self, uv: Vec2) -> Vec3 {
        let (image, filter, mode, to_uv) = (&self.image, self.filter, self.wrap, &self.to_uv);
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
                let (ix, iy) = (wrap(x.floor() as i64, w, mode), wrap(y.floor() as i64, h, mode));
                texel(image, ix, iy)
            }
            FilterType::Bilinear => {
                let (x, y) = (x - 0.5, y - 0.5);
                let (x0, y0) = (x.floor(), y.floor());
                let (fx, fy) = ((x - x0) as f32, (y - y0) as f32);
                let (x0, y0) = (x0 as i64, y0 as i64);
                let (xa, xb) = (wrap(x0, w, mode), wrap(x0 + 1, w, mode));
                let (ya, yb) = (wrap(y0, h, mode), wrap(y0 + 1, h, mode));
                let top = texel(image, xa, ya) * (1.0 - fx) + texel(image, xb, ya) * fx;
                let bottom = texel(image, xa, yb) * (1.0 - fx) + texel(image, xb, yb) * fx;
                top * (1.0 - fy) + bottom * fy
            }
        }
    }

    fn average(&self) -> Vec3 {
        let image = &self.image;
        let n = (image.width * image.height).max(1);
        let mut sum = glam::DVec3::ZERO;
        for y in 0..image.height {
            for x in 0..image.width {
                sum += texel(image, x, y).as_dvec3();
            }
        }
        (sum / n as f64).as_vec3()
    }

    fn eval_gradient(&self, uv: Vec2) -> Option<Vec2> {
        let (image, filter, mode, to_uv) = (&self.image, self.filter, self.wrap, &self.to_uv);
        let (w, h) = (image.width as i64, image.height as i64);
        if filter == FilterType::Nearest || w == 0 || h == 0 {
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
        let (xa, xb) = (wrap(x0, w, mode), wrap(x0 + 1, w, mode));
        let (ya, yb) = (wrap(y0, h, mode), wrap(y0 + 1, h, mode));
        let rgb = image.num_channels() >= 3;
        let f = |x: usize, y: usize| {
            let v = texel(image, x, y);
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

/// The `bitmap` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<TexturePlugin> {
    let raw = props.bool("raw", false)?;
    let (_, image) = cx.load_image(props, raw)?;
    let filter = match props.opt_string("filter_type")? {
        None => FilterType::Bilinear,
        Some((s, loc)) => match s.as_str() {
            "bilinear" => FilterType::Bilinear,
            "nearest" => FilterType::Nearest,
            _ => return Err(loc.err(format!("unknown filter_type {} (expected nearest or bilinear)", excerpt(&s)))),
        },
    };
    let wrap = match props.opt_string("wrap_mode")? {
        None => WrapMode::Repeat,
        Some((s, loc)) => match s.as_str() {
            "repeat" => WrapMode::Repeat,
            "mirror" => WrapMode::Mirror,
            "clamp" => WrapMode::Clamp,
            _ => return Err(loc.err(format!("unknown wrap_mode {} (expected repeat, mirror or clamp)", excerpt(&s)))),
        },
    };
    props.bool("accel", true)?;
    if let Some((f, loc)) = props.opt_string("format")? {
        if !matches!(f.as_str(), "auto" | "variant") {
            return Err(loc.err(format!("bitmap format {} is not supported (auto only)", excerpt(&f))));
        }
    }
    let to_uv = to_uv(props)?;
    Ok(TexturePlugin::Texture(Some(Arc::new(BitmapTexture { image, filter, wrap, to_uv }))))
}

/// The uv map M of a texture: `to_uv`, or in 0.x files `uoffset`, `voffset`, `uscale`,
/// `vscale` (M = scale · translate, as Mitsuba's upgrade writes it).
pub fn to_uv(props: &Properties) -> SceneResult<Mat3> {
    let legacy = props.legacy && ["uoffset", "voffset", "uscale", "vscale"].iter().any(|k| props.has(k));
    if legacy {
        let uo = props.float("uoffset", 0.0)?;
        let vo = props.float("voffset", 0.0)?;
        let us = props.float("uscale", 1.0)?;
        let vs = props.float("vscale", 1.0)?;
        return Ok(Mat3::from_scale(Vec2::new(us, vs)) * Mat3::from_translation(Vec2::new(uo, vo)));
    }
    Ok(props.transform("to_uv")?.map(|t| uv_matrix(&t.matrix)).unwrap_or(Mat3::IDENTITY))
}

/// The 2-D affine part of a 4×4 `to_uv` transform: rows/columns x, y and the translation.
pub fn uv_matrix(m: &Mat4) -> Mat3 {
    Mat3::from_cols(Vec3::new(m.x_axis.x, m.x_axis.y, 0.0), Vec3::new(m.y_axis.x, m.y_axis.y, 0.0), Vec3::new(m.w_axis.x, m.w_axis.y, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp() -> BitmapTexture {
        // 4×2 image, value = x + 10·y in every channel
        let data: Vec<f32> = (0..2).flat_map(|y| (0..4).flat_map(move |x| [(x + 10 * y) as f32; 3])).collect();
        let image = Image::rgb(4, 2, data).unwrap();
        BitmapTexture { image: Arc::new(image), filter: FilterType::Bilinear, wrap: WrapMode::Clamp, to_uv: Mat3::IDENTITY }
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

    /// A bitmap's eval_1 is its luminance (Mitsuba 3.9.1: 0.46506631 for this texel).
    #[test]
    fn bitmap_scalar_is_its_luminance() {
        let image = Image::rgb(1, 1, vec![0.2, 0.5, 0.9]).unwrap();
        let b = BitmapTexture { image: Arc::new(image), filter: FilterType::Bilinear, wrap: WrapMode::Repeat, to_uv: Mat3::IDENTITY };
        assert!((b.eval_1(Vec2::new(0.3, 0.3)) - 0.465_066_3).abs() < 1e-6);
    }
}
