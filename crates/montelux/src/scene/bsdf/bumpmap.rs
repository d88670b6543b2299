//! Bump mapping (Mitsuba 3's `bumpmap`, v3.9.1): a height texture h(u, v) displaces the
//! surface along its shading normal, and the shading frame follows the displaced surface.
//!
//! With g = scale · ∇_uv h (`Texture::eval_gradient`: the analytic derivative of the
//! bilinear lookup, as Mitsuba's `eval_1_grad`; zero for nearest filtering), n the shading
//! normal and ∂p/∂u, ∂p/∂v the surface tangents (world space, `Hit::dp_du/dp_dv`):
//!   ∂p'/∂u = ∂p/∂u + n (g_u − n·∂p/∂u),   ∂p'/∂v = ∂p/∂v + n (g_v − n·∂p/∂v)
//! (the tangents projected onto the tangent plane, plus the height slope along n),
//!   n_b = normalize(∂p'/∂u × ∂p'/∂v),  flipped if n_b · n_geo < 0,
//! then taken to the local coordinates of the shading frame. If `flip_invalid_normals` and
//! cos θi · (wi·n_b) ≤ 0: n_b ← (−n_b,x, −n_b,y, n_b,z). The frame's tangent is
//!   s_b = normalize(∂p/∂u − n_b (n_b·∂p/∂u)),  t_b = n_b × s_b,
//! where — exactly as Mitsuba writes it — ∂p/∂u is the world-space vector while n_b is
//! local (this only rotates the frame about n_b: isotropic BSDFs do not see it).
//!
//! The nested BSDF is then evaluated in that frame as for normal maps
//! (`normalmap::{eval,pdf,sample}_perturbed`, shadowing term included).
//!
//! For a flat surface with orthogonal tangents of lengths L_u, L_v and a height ramp of
//! slope g_u: n_b ∝ (−g_u/L_u, 0, 1) in the (∂p/∂u, ∂p/∂v, n) frame, a tilt of atan(g_u/L_u).
//!
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | (nested) | texture | — | the height field (a bitmap: its gradient is needed) |
//! | `scale` | float | 1 | a factor on the height |
//! | `flip_invalid_normals`, `use_shadowing_function` | boolean | true | accepted |
//! | (nested) | bsdf | — | the BSDF in the perturbed frame |

use glam::{Vec2, Vec3};

use super::nested::BsdfContext;
use super::normalmap::perturbed_bsdf;
use super::types::MaterialContext;
use crate::geometry::frame::Frame;
use crate::geometry::tangent::coordinate_system;
use crate::scene::error::SceneResult;
use crate::scene::properties::{usable, Built, Object, Properties, Tag, Unevaluable};

/// The bump-mapped frame, local to `frame`.
///
/// - `frame`: the shape's shading frame at the hit on its front side (Mitsuba's
///   `si.sh_frame`, `normalmap::shading_frame(n_shading, dp_du)`; a two-sided back face
///   uses the same, since Mitsuba's `twosided` only mirrors wi),
/// - `n_geo`: the geometric normal (world, after flip_normals),
/// - `dp_du`, `dp_dv`: the surface tangents (world),
/// - `grad`: scale · ∇_uv h at the hit,
/// - `wi`: the direction towards the viewer in the local frame the nested BSDF sees.
#[allow(clippy::too_many_arguments)]
pub fn local_frame(frame: &Frame, n_geo: Vec3, dp_du: Vec3, dp_dv: Vec3, grad: Vec2, wi: Vec3, flip_invalid_normals: bool) -> Frame {
    let n = frame.n;
    let du = n * (grad.x - n.dot(dp_du)) + dp_du;
    let dv = n * (grad.y - n.dot(dp_dv)) + dp_dv;
    let Some(mut nb) = du.cross(dv).try_normalize() else {
        return Frame { s: Vec3::X, t: Vec3::Y, n: Vec3::Z };
    };
    if n_geo.dot(nb) < 0.0 {
        nb = -nb;
    }
    let mut nb = frame.to_local(nb);
    if flip_invalid_normals && wi.z * wi.dot(nb) <= 0.0 {
        nb = Vec3::new(-nb.x, -nb.y, nb.z);
    }
    let s = (dp_du - nb * nb.dot(dp_du)).normalize_or_zero();
    let s = if s == Vec3::ZERO || !s.is_finite() { coordinate_system(nb).0 } else { s };
    Frame { s, t: nb.cross(s), n: nb }
}

/// `nested` in the shading frame tilted by the gradient of a height texture · scale.
#[derive(Clone, Debug, PartialEq)]
pub struct BumpMap<B> {
    pub texture: u32,
    pub scale: f32,
    pub nested: Box<B>,
}

impl<B> BumpMap<B> {
    /// The perturbed frame, relative to the unperturbed one.
    #[inline]
    fn frame(&self, mc: &MaterialContext, wi: Vec3) -> Option<Frame> {
        let ctx = &mc.surface;
        let g = ctx.textures[self.texture as usize].eval_gradient(ctx.uv).unwrap_or(Vec2::ZERO) * self.scale;
        Some(local_frame(&mc.front, mc.n_geo, mc.dp_du, mc.dp_dv, g, wi, true))
    }
}

perturbed_bsdf!(BumpMap);

/// The `bumpmap` plugin (parameters in the header).
pub fn from_properties<M>(props: &Properties, cx: &mut dyn BsdfContext<M>) -> SceneResult<Built<BumpMap<M>>> {
    let scale = props.float("scale", 1.0)?;
    props.bool("flip_invalid_normals", true)?;
    props.bool("use_shadowing_function", true)?;
    let (mut tex, mut inner) = (None, None);
    for prop in props.objects() {
        match cx.describe(prop)?.0 {
            Tag::Texture | Tag::Spectrum if tex.is_none() => tex = Some(props.texture_of(cx, prop)?),
            Tag::Bsdf if inner.is_none() => {
                if let Object::Bsdf(b) = cx.build(prop)? {
                    inner = Some(b);
                }
            }
            _ => return Err(prop.loc.err("a bumpmap takes one texture and one nested bsdf")),
        }
    }
    let (Some(texture), Some(nested)) = (tex, inner) else {
        return Err(props.loc.err("a bumpmap needs a nested texture and a nested bsdf"));
    };
    let t = usable(cx, texture, false, "bumpmap").and_then(|_| match cx.textures()[texture].eval_gradient(Vec2::ZERO) {
        Some(_) => Ok(texture as u32),
        None => Err(Unevaluable::of_plugin("a bump map from a non-bitmap texture")),
    });
    Ok((|| Ok(BumpMap { texture: t?, scale, nested: Box::new(cx.material(nested)?) }))())
}

#[cfg(test)]
#[allow(clippy::excessive_precision)]
mod tests {
    use std::sync::Arc;

    use glam::Mat3;

    use super::*;
    use crate::image::Image;
    use crate::scene::bsdf::nested::testing::{Lambert, Mirror};
    use crate::scene::bsdf::normalmap::{compose, eval_perturbed, sample_perturbed, shading_frame};
    use crate::scene::texture::{ConstantTexture, RenderTexture};
    use crate::scene::textures::bitmap::{BitmapTexture, FilterType, WrapMode};

    fn bitmap(w: usize, h: usize, f: impl Fn(usize, usize) -> f32, filter: FilterType, wrap: WrapMode, to_uv: Mat3) -> RenderTexture {
        let data: Vec<f32> = (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).flat_map(|(x, y)| [f(x, y); 3]).collect();
        Arc::new(BitmapTexture { image: Arc::new(Image::rgb(w, h, data).unwrap()), filter, wrap, to_uv })
    }

    /// The reference height map: 4×4 texels, h = 0.1 x + 0.05 y (clamped, bilinear).
    fn ramp() -> RenderTexture {
        bitmap(4, 4, |x, y| 0.1 * x as f32 + 0.05 * y as f32, FilterType::Bilinear, WrapMode::Clamp, Mat3::IDENTITY)
    }

    #[test]
    fn render_bsdf_bumpmap_gradient_of_bitmaps() {
        let t = ramp();
        // inside: ∂h/∂u = W · 0.1, ∂h/∂v = H · 0.05 (an RGB image: its luminance, grey here)
        let g = t.eval_gradient(Vec2::new(0.4, 0.6)).unwrap();
        assert!((g - Vec2::new(0.4, 0.2)).length() < 1e-5, "{g}");
        // past the clamped edge the lookup is flat
        assert!(t.eval_gradient(Vec2::new(0.05, 0.6)).unwrap().x.abs() < 1e-6);
        // against central differences of eval, away from texel centres' kinks
        let wavy = bitmap(
            5,
            3,
            |x, y| ((x * 7 + y * 3) % 5) as f32 * 0.2,
            FilterType::Bilinear,
            WrapMode::Repeat,
            Mat3::from_cols_array(&[2.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.1, 0.2, 1.0]),
        );
        for uv in [Vec2::new(0.13, 0.61), Vec2::new(0.72, 0.27), Vec2::new(-0.43, 1.27)] {
            let h = 1e-4;
            let f = |u: Vec2| wavy.eval(u).x as f64;
            let nu = (f(uv + Vec2::new(h, 0.0)) - f(uv - Vec2::new(h, 0.0))) / (2.0 * h as f64);
            let nv = (f(uv + Vec2::new(0.0, h)) - f(uv - Vec2::new(0.0, h))) / (2.0 * h as f64);
            let g = wavy.eval_gradient(uv).unwrap();
            assert!((g.x as f64 - nu).abs() < 2e-2 && (g.y as f64 - nv).abs() < 2e-2, "{uv}: {g} vs ({nu}, {nv})");
        }
        // nearest: zero; not a bitmap: none (Mitsuba cannot bump-map it either)
        let near = bitmap(4, 4, |x, _| x as f32, FilterType::Nearest, WrapMode::Clamp, Mat3::IDENTITY);
        assert_eq!(near.eval_gradient(Vec2::new(0.4, 0.4)), Some(Vec2::ZERO));
        assert_eq!(ConstantTexture::shared(Vec3::ONE).eval_gradient(Vec2::ZERO), None);
    }

    /// A linear height ramp on the flat rectangle [−1, 1]² (uv over [0, 1]², so
    /// ∂p/∂u = (2, 0, 0), ∂p/∂v = (0, 2, 0)): the normal tilts by atan(g/2) against +x.
    #[test]
    fn render_bsdf_bumpmap_ramp_tilts_the_normal() {
        let frame = shading_frame(Vec3::Z, Vec3::new(2.0, 0.0, 0.0));
        for g in [0.0f32, 0.3, 1.0, 4.0, -2.5] {
            let p = local_frame(&frame, Vec3::Z, Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, 2.0, 0.0), Vec2::new(g, 0.0), Vec3::Z, true);
            let tilt = p.n.z.acos();
            assert!((tilt - (g.abs() / 2.0).atan()).abs() < 1e-5, "g {g}: tilt {tilt}");
            assert!(p.n.y.abs() < 1e-6 && (p.n.x * g) <= 0.0, "g {g}: {}", p.n);
            assert!((p.s.cross(p.t) - p.n).length() < 1e-5 && p.s.dot(p.n).abs() < 1e-5);
        }
        // a slope along v tilts against +y; the geometric normal decides the side
        let p = local_frame(&frame, Vec3::Z, Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, 2.0, 0.0), Vec2::new(0.0, 2.0), Vec3::Z, true);
        assert!((p.n - Vec3::new(0.0, -1.0, 1.0).normalize()).length() < 1e-5, "{}", p.n);
    }

    /// The reference quad (see normalmap's tests) bump-mapped by the ramp, against Mitsuba
    /// 3.9.1: the world normal (from a nested mirror), the mirror's weight and a diffuse value.
    #[test]
    fn render_bsdf_bumpmap_matches_mitsuba() {
        use crate::scene::bsdf::normalmap::tests::reference_hit;
        let (hit, frame, wi) = reference_hit(Vec3::new(0.9, 0.5, 3.0), Vec3::new(0.1, 0.2, -1.0));
        let tex = ramp();
        let cases = [
            (1.0, Vec3::new(-0.192054067, -0.144951796, 0.97062053), Vec3::new(-0.272581369, -0.0513277911, 0.960762203), 0.999863863, 0.138511598),
            (0.25, Vec3::new(-0.0675297637, -0.0361145923, 0.997063422), Vec3::new(0.00844267942, 0.122825064, 0.992392182), 0.99999845, 0.146095082),
        ];
        for (scale, n_world, wo, weight, diffuse) in cases {
            let grad = scale * tex.eval_gradient(hit.uv).unwrap();
            let p = local_frame(&frame, hit.n_geo, hit.dp_du, hit.dp_dv, grad, wi, true);
            let n = compose(&frame, &p).n;
            assert!((n - n_world).abs().max_element() < 3e-6, "scale {scale}: {n} vs {n_world}");
            let s = sample_perturbed(&p, &Mirror(Vec3::ONE), wi, 0.5, Vec2::splat(0.5), true).unwrap();
            assert!((s.wo - wo).abs().max_element() < 3e-6 && (s.weight - Vec3::splat(weight)).abs().max_element() < 2e-6, "scale {scale}: {s:?}");
            let v = eval_perturbed(&p, &Lambert(Vec3::splat(0.5)), wi, Vec3::new(0.3, -0.2, 0.9).normalize(), true);
            assert!((v - Vec3::splat(diffuse)).abs().max_element() < 1e-6, "scale {scale}: {v}");
        }
    }
}
