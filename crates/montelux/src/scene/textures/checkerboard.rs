//! `checkerboard`: color0 where frac(u') and frac(v') are both ≤ ½ or both above, color1
//! elsewhere, on uv' = M·(u, v, 1).
//!
//! Read as one value it gives what Mitsuba 3's `eval_1` gives: the channel mean
//! (R + G + B)/3 of a colour (the `eval_1` of Mitsuba's constant `srgb` colours; a grey
//! colour its value) — and of the *other* colour than `eval` picks: colour0 where exactly
//! one of frac(u'), frac(v') is above ½. Mitsuba's `src/textures/checkerboard.cpp` compares
//! the two masks with `neq` in `eval_1` and `eq` in `eval` (checked in v3.9.1, whose renders
//! are the references), so the same checkerboard is one pattern as a colour and its
//! complement as a roughness. montelux does the same.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `color0` | spectrum | 0.4 | (constant colours only: a textured one is not evaluated yet) |
//! | `color1` | spectrum | 0.2 | |
//! | `to_uv` | transform | identity | M (0.x files: `uoffset` …, see bitmap.rs) |

use std::sync::Arc;

use glam::{Mat3, Vec2, Vec3};

use super::bitmap::to_uv;
use super::TexturePlugin;
use crate::scene::color::{spectrum_to_rgb, SpectrumRole};
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};
use crate::scene::spectrum::SpectrumParam;
use crate::scene::texture::{map_uv, RenderTexture, Texture};

/// Two constant colours on the squares of uv' = M·uv.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkerboard {
    pub color0: Vec3,
    pub color1: Vec3,
    pub to_uv: Mat3,
}

/// Whether uv' = M·uv lies on a checkerboard square of colour0 (for `eval`): frac(u') and
/// frac(v') both above ½ or both not, as Mitsuba's `(uv − ⌊uv⌋) > .5` masks compare.
#[inline]
fn checker_even(m: &Mat3, uv: Vec2) -> bool {
    let p = map_uv(m, uv);
    (p.x - p.x.floor() > 0.5) == (p.y - p.y.floor() > 0.5)
}

fn channel_mean(c: Vec3) -> f32 {
    (c.x + c.y + c.z) / 3.0
}

impl Texture for Checkerboard {
    #[inline]
    fn eval(&self, uv: Vec2) -> Vec3 {
        if checker_even(&self.to_uv, uv) {
            self.color0
        } else {
            self.color1
        }
    }

    /// The channel mean of the colour `eval` does not pick (see the header).
    #[inline]
    fn eval_1(&self, uv: Vec2) -> f32 {
        let c = if checker_even(&self.to_uv, uv) { self.color1 } else { self.color0 };
        if c.x == c.y && c.y == c.z {
            c.x
        } else {
            channel_mean(c)
        }
    }

    fn average(&self) -> Vec3 {
        0.5 * (self.color0 + self.color1)
    }

    fn mitsuba_mean(&self) -> f32 {
        0.5 * (channel_mean(self.color0) + channel_mean(self.color1))
    }
}

/// The `checkerboard` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<TexturePlugin> {
    let color0 = props.spectrum(cx, "color0", SpectrumParam::uniform(0.4))?;
    let color1 = props.spectrum(cx, "color1", SpectrumParam::uniform(0.2))?;
    let to_uv = to_uv(props)?;
    let constant = |s: &SpectrumParam| match s {
        SpectrumParam::Value(v) => spectrum_to_rgb(v, SpectrumRole::Reflectance).ok().map(Vec3::from),
        SpectrumParam::Texture(_) => None,
    };
    let t = match (constant(&color0), constant(&color1)) {
        (Some(color0), Some(color1)) => Some(Arc::new(Checkerboard { color0, color1, to_uv }) as RenderTexture),
        _ => None,
    };
    Ok(TexturePlugin::Texture(t))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::texture::{Scalar, SurfaceContext};

    #[test]
    fn render_texture_checkerboard_quadrants() {
        let c = Checkerboard { color0: Vec3::ZERO, color1: Vec3::ONE, to_uv: Mat3::IDENTITY };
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
        let c = Checkerboard { color0, color1: Vec3::splat(0.4), to_uv: Mat3::from_diagonal(Vec3::new(6.0, 3.0, 1.0)) };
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
            let textures: [RenderTexture; 1] = [Arc::new(c.clone())];
            let ctx = SurfaceContext::new(uv, &textures);
            assert_eq!(Scalar::Texture(0).at(&ctx), c.eval_1(uv));
            assert_eq!(Scalar::Texture(0).eval(&textures, uv), c.eval_1(uv));
        }
    }
}
