//! Normal mapping (Mitsuba 3's `normalmap`, v3.9.1), and what it shares with bump mapping:
//! the shading frame Mitsuba starts from, and the evaluation of a nested BSDF in a
//! perturbed frame.
//!
//! Shading frame (Mitsuba's `initialize_sh_frame`): with n the shading normal and ∂p/∂u the
//! surface tangent (`Hit::dp_du`),
//!   s = normalize(∂p/∂u − n (n·∂p/∂u)),  t = n × s
//! (s = `coordinate_system(n).0` when ∂p/∂u = 0 or is parallel to n).
//!
//! Normal map: the texture's RGB c (raw, as stored) at uv gives the normal relative to that
//! frame, n' = 2c − 1. If `flip_invalid_normals` (default on) and cos θi · (wi·n') ≤ 0 (the
//! normal faces away from the viewer), n' ← (−n'_x, −n'_y, n'_z). Then the perturbed frame,
//! in the local coordinates of the shading frame:
//!   n_p = n'/|n'|,  s_p = normalize(x̂ − n_p n_p,x),  t_p = n_p × s_p.
//!
//! Nested BSDF in a perturbed frame P (local to the shading frame; bump maps use it too):
//!   eval(wi, wo) = f_nested(P⁻¹wi, P⁻¹wo) · S(n_p, wo)   if cos θo · (P⁻¹wo)_z > 0, else 0;
//!   pdf(wi, wo)  = pdf_nested(P⁻¹wi, P⁻¹wo)             under the same condition;
//!   sample: draw wo' for P⁻¹wi from the nested BSDF, wo = P wo', rejected unless
//!           wo'_z · wo_z > 0 and the nested weight is non-zero; weight ·= S(n_p, wo).
//! S is the shadowing term of Estévez et al. 2019 (`use_shadowing_function`, default on):
//!   α² = min(tan²θ(n_p)/8, 1),  S = 2 / (1 + √(1 + α² tan²θ(wo))),
//! with θ measured from the unperturbed normal (tan²θ(v) = (1 − v_z²)/v_z²); pdf has no S.
//!
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `normalmap` | texture | required | tangent-space normals, (r, g, b) = (n + 1)/2 (a raw bitmap) |
//! | `flip_invalid_normals` | boolean | true | accepted (montelux always flips) |
//! | `use_shadowing_function` | boolean | true | accepted (montelux always uses it) |
//! | (nested) | bsdf | — | the BSDF in the perturbed frame |

use glam::{Vec2, Vec3};

use super::nested::{nested_one_bsdf, BsdfContext, InContext, NestedBsdf};
use super::types::{Bsdf, BsdfSample, MaterialContext};
use crate::geometry::frame::Frame;
use crate::geometry::tangent::coordinate_system;
use crate::scene::error::SceneResult;
use crate::scene::properties::{usable, Built, Properties};

/// Mitsuba's two switches of `normalmap` and `bumpmap` (both default on).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PerturbOptions {
    pub flip_invalid_normals: bool,
    pub use_shadowing_function: bool,
}

impl Default for PerturbOptions {
    fn default() -> Self {
        PerturbOptions { flip_invalid_normals: true, use_shadowing_function: true }
    }
}

/// Mitsuba's shading frame from the shading normal `n` (unit) and ∂p/∂u.
#[inline]
pub fn shading_frame(n: Vec3, dp_du: Vec3) -> Frame {
    let s = (dp_du - n * n.dot(dp_du)).normalize_or_zero();
    let s = if s == Vec3::ZERO || !s.is_finite() { coordinate_system(n).0 } else { s };
    Frame { s, t: n.cross(s), n }
}

/// The frame (s_p, t_p, n_p) of a unit normal n_p given in local coordinates, s_p from
/// the local x axis (Mitsuba's normal-map frame).
#[inline]
fn frame_from_local_normal(n: Vec3) -> Frame {
    let s = (Vec3::X - n * n.x).normalize_or_zero();
    let s = if s == Vec3::ZERO || !s.is_finite() { coordinate_system(n).0 } else { s };
    Frame { s, t: n.cross(s), n }
}

/// The normal map's perturbed frame, in the local coordinates of the shading frame, for the
/// texture value `tex_value` and the direction `wi` (local) towards the viewer. A value
/// decoding to a zero normal (c = ½) leaves the frame unperturbed (Mitsuba: NaN).
pub fn local_frame(tex_value: Vec3, wi: Vec3, flip_invalid_normals: bool) -> Frame {
    let mut n = 2.0 * tex_value - Vec3::ONE;
    if flip_invalid_normals && wi.z * wi.dot(n) <= 0.0 {
        n = Vec3::new(-n.x, -n.y, n.z);
    }
    match n.try_normalize() {
        Some(n) => frame_from_local_normal(n),
        None => Frame { s: Vec3::X, t: Vec3::Y, n: Vec3::Z },
    }
}

/// A local frame `local` (relative to `frame`) in world space.
#[inline]
pub fn compose(frame: &Frame, local: &Frame) -> Frame {
    Frame { s: frame.to_world(local.s), t: frame.to_world(local.t), n: frame.to_world(local.n) }
}

/// The normal-mapped shading frame in world space: `frame` is the shading frame at the hit
/// (`shading_frame(n_shading, hit.dp_du)`, mirrored for a two-sided back face), `wi` the
/// direction towards the viewer in it, `tex_value` the raw RGB of the normal map at uv.
pub fn perturbed_frame(frame: &Frame, wi: Vec3, tex_value: Vec3, flip_invalid_normals: bool) -> Frame {
    compose(frame, &local_frame(tex_value, wi, flip_invalid_normals))
}

/// tan²θ of a local direction (∞ in the tangent plane).
#[inline]
fn tan2(v: Vec3) -> f32 {
    (1.0 - v.z * v.z).max(0.0) / (v.z * v.z)
}

/// Estévez et al.'s shadowing term for a perturbed normal `n_p` and a direction `wo`, both
/// local to the unperturbed frame.
#[inline]
pub fn shadow_terminator(n_p: Vec3, wo: Vec3) -> f32 {
    let alpha2 = (0.125 * tan2(n_p)).min(1.0);
    2.0 / (1.0 + (1.0 + alpha2 * tan2(wo)).sqrt())
}

/// The nested BSDF's value in the perturbed frame `p` (local), times the shadowing term.
pub fn eval_perturbed<B: NestedBsdf + ?Sized>(p: &Frame, nested: &B, wi: Vec3, wo: Vec3, use_shadowing_function: bool) -> Vec3 {
    let wo_p = p.to_local(wo);
    if wo.z * wo_p.z > 0.0 {
        let value = nested.eval(p.to_local(wi), wo_p);
        if use_shadowing_function {
            value * shadow_terminator(p.n, wo)
        } else {
            value
        }
    } else {
        Vec3::ZERO
    }
}

/// The nested BSDF's density in the perturbed frame `p` (local).
pub fn pdf_perturbed<B: NestedBsdf + ?Sized>(p: &Frame, nested: &B, wi: Vec3, wo: Vec3) -> f32 {
    let wo_p = p.to_local(wo);
    if wo.z * wo_p.z > 0.0 {
        nested.pdf(p.to_local(wi), wo_p)
    } else {
        0.0
    }
}

/// A direction drawn by the nested BSDF in the perturbed frame `p` (local), returned in the
/// unperturbed local frame.
pub fn sample_perturbed<B: NestedBsdf + ?Sized>(p: &Frame, nested: &B, wi: Vec3, u1: f32, u2: Vec2, use_shadowing_function: bool) -> Option<BsdfSample> {
    let s = nested.sample(p.to_local(wi), u1, u2)?;
    let wo = p.to_world(s.wo);
    let same_side = s.wo.z * wo.z > 0.0;
    if s.weight == Vec3::ZERO || !same_side {
        return None;
    }
    let weight = if use_shadowing_function { s.weight * shadow_terminator(p.n, wo) } else { s.weight };
    Some(BsdfSample { wo, weight, ..s })
}

/// `nested` in the shading frame of a tangent-space normal map (texture index).
#[derive(Clone, Debug, PartialEq)]
pub struct NormalMap<B> {
    pub texture: u32,
    pub nested: Box<B>,
}

/// The identity frame (no perturbation).
const LOCAL: Frame = Frame { s: Vec3::X, t: Vec3::Y, n: Vec3::Z };

/// The three queries of a nested BSDF in the perturbed frame `p` (a normal or a bump map).
pub(crate) fn perturbed_eval<B: Bsdf>(p: Option<Frame>, nested: &B, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> Vec3 {
    eval_perturbed(&p.unwrap_or(LOCAL), &InContext(nested, mc), wi, wo, true)
}
pub(crate) fn perturbed_pdf<B: Bsdf>(p: Option<Frame>, nested: &B, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> f32 {
    pdf_perturbed(&p.unwrap_or(LOCAL), &InContext(nested, mc), wi, wo)
}
pub(crate) fn perturbed_sample<B: Bsdf>(p: Option<Frame>, nested: &B, mc: &MaterialContext, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
    sample_perturbed(&p.unwrap_or(LOCAL), &InContext(nested, mc), wi, u1, u2, true)
}

/// `impl Bsdf` for a wrapper `$name<B>` whose `nested: Box<B>` is evaluated in the frame its
/// inherent `frame(mc, wi)` gives (the normal and the bump map).
macro_rules! perturbed_bsdf {
    ($name:ident) => {
        impl<B: $crate::scene::bsdf::types::Bsdf> $crate::scene::bsdf::types::Bsdf for $name<B> {
            fn is_smooth(&self) -> bool {
                self.nested.is_smooth()
            }
            fn eval(&self, mc: &$crate::scene::bsdf::types::MaterialContext, wi: glam::Vec3, wo: glam::Vec3) -> glam::Vec3 {
                $crate::scene::bsdf::normalmap::perturbed_eval(self.frame(mc, wi), &*self.nested, mc, wi, wo)
            }
            fn pdf(&self, mc: &$crate::scene::bsdf::types::MaterialContext, wi: glam::Vec3, wo: glam::Vec3) -> f32 {
                $crate::scene::bsdf::normalmap::perturbed_pdf(self.frame(mc, wi), &*self.nested, mc, wi, wo)
            }
            fn sample(
                &self,
                mc: &$crate::scene::bsdf::types::MaterialContext,
                wi: glam::Vec3,
                u1: f32,
                u2: glam::Vec2,
            ) -> Option<$crate::scene::bsdf::types::BsdfSample> {
                $crate::scene::bsdf::normalmap::perturbed_sample(self.frame(mc, wi), &*self.nested, mc, wi, u1, u2)
            }
        }
    };
}
pub(crate) use perturbed_bsdf;

impl<B> NormalMap<B> {
    /// The perturbed frame, relative to the unperturbed one.
    #[inline]
    fn frame(&self, mc: &MaterialContext, wi: Vec3) -> Option<Frame> {
        let ctx = &mc.surface;
        Some(local_frame(ctx.textures[self.texture as usize].eval(ctx.uv), wi, true))
    }
}

perturbed_bsdf!(NormalMap);

/// The `normalmap` plugin (parameters in the header).
pub fn from_properties<M>(props: &Properties, cx: &mut dyn BsdfContext<M>) -> SceneResult<Built<NormalMap<M>>> {
    let Some(p) = props.get("normalmap") else {
        return Err(props.loc.err("missing required parameter \"normalmap\" (a texture)"));
    };
    let normalmap = props.texture_of(cx, p)?;
    props.bool("flip_invalid_normals", true)?;
    props.bool("use_shadowing_function", true)?;
    let nested = nested_one_bsdf(props, cx)?;
    let texture = usable(cx, normalmap, false, "normalmap").map(|_| normalmap as u32);
    Ok((|| Ok(NormalMap { texture: texture?, nested: Box::new(cx.material(nested)?) }))())
}

#[cfg(test)]
#[allow(clippy::excessive_precision)]
pub(crate) mod tests {
    use super::*;
    use crate::geometry::{Accel, Ray, Shape, TriangleMesh};
    use crate::scene::bsdf::nested::testing::{Lambert, Mirror};

    fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
        (a - b).abs().max_element() <= tol
    }

    #[test]
    fn render_bsdf_normalmap_flat_value_is_the_identity() {
        for wi in [Vec3::Z, Vec3::new(0.3, -0.5, 0.4).normalize(), Vec3::new(-0.9, 0.1, 0.05).normalize()] {
            let f = local_frame(Vec3::new(0.5, 0.5, 1.0), wi, true);
            assert_eq!((f.s, f.t, f.n), (Vec3::X, Vec3::Y, Vec3::Z));
        }
        let base = shading_frame(Vec3::new(0.0, 0.6, 0.8), Vec3::new(2.0, 0.0, 0.3));
        let w = perturbed_frame(&base, Vec3::Z, Vec3::new(0.5, 0.5, 1.0), true);
        assert!(close(w.s, base.s, 1e-6) && close(w.t, base.t, 1e-6) && close(w.n, base.n, 1e-6));
        // and the nested BSDF is evaluated unchanged, shadowing term 1
        let identity = Frame { s: Vec3::X, t: Vec3::Y, n: Vec3::Z };
        let (wi, wo) = (Vec3::new(0.2, 0.1, 0.9).normalize(), Vec3::new(-0.5, 0.3, 0.6).normalize());
        let lambert = Lambert(Vec3::splat(0.5));
        assert_eq!(eval_perturbed(&identity, &lambert, wi, wo, true), lambert.eval(wi, wo));
        assert_eq!(shadow_terminator(Vec3::Z, wo), 1.0);
    }

    #[test]
    fn render_bsdf_normalmap_frames_are_orthonormal() {
        let n = Vec3::new(0.1, -0.3, 0.9).normalize();
        for dp_du in [Vec3::new(1.0, 0.2, 0.0), Vec3::ZERO, n * 3.0] {
            let f = shading_frame(n, dp_du);
            assert!((f.s.length() - 1.0).abs() < 1e-5 && f.s.dot(n).abs() < 1e-5 && (f.s.cross(f.t) - n).length() < 1e-5, "{dp_du}");
        }
        for c in [Vec3::new(0.8, 0.3, 0.9), Vec3::new(1.0, 0.5, 0.5), Vec3::new(0.0, 0.5, 0.5), Vec3::splat(0.5)] {
            let f = local_frame(c, Vec3::Z, false);
            assert!(f.s.is_finite() && (f.s.cross(f.t) - f.n).length() < 1e-5 && (f.n.length() - 1.0).abs() < 1e-5, "{c}");
        }
    }

    /// The quad of the Mitsuba reference (/tmp/mienv, Mitsuba 3.9.1 scalar_rgb): vertices
    /// with unit normals and uvs, loaded by Mitsuba from the same values as a PLY.
    pub(crate) fn reference_quad() -> TriangleMesh {
        let n = |v: Vec3| v.normalize();
        TriangleMesh {
            positions: vec![Vec3::new(0.0, 0.0, 0.0), Vec3::new(2.0, 0.5, 0.0), Vec3::new(1.5, 2.0, 0.3), Vec3::new(-0.2, 1.5, 0.1)],
            normals: Some(vec![Vec3::Z, n(Vec3::new(0.1, -0.2, 1.0)), n(Vec3::new(-0.1, 0.1, 1.0)), n(Vec3::new(0.0, 0.2, 1.0))]),
            uvs: Some(vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.1), Vec2::new(0.9, 1.0), Vec2::new(0.1, 0.8)]),
            indices: vec![[0, 1, 2], [0, 2, 3]],
            attributes: Vec::new(),
        }
    }

    /// Hit, Mitsuba's shading frame and the local wi for a ray at the reference quad.
    pub(crate) fn reference_hit(o: Vec3, d: Vec3) -> (crate::geometry::Hit, Frame, Vec3) {
        let accel = Accel::build(vec![Shape::mesh(reference_quad()).unwrap()]);
        let d = d.normalize();
        let hit = accel.intersect(&Ray::new(o, d)).unwrap();
        let frame = shading_frame(hit.n_shading, hit.dp_du);
        (hit, frame, frame.to_local(-d))
    }

    /// A tilted constant normal map on the reference quad, against Mitsuba 3.9.1: the world
    /// normal of the perturbed frame (recovered in Mitsuba from a nested mirror's reflection,
    /// n = normalize(wi + wo)), the mirror's weight (= the shadowing term), a nested diffuse
    /// material's value, and the flip of invalid normals.
    #[test]
    fn render_bsdf_normalmap_tilted_matches_mitsuba() {
        let (hit, frame, wi) = reference_hit(Vec3::new(0.9, 0.5, 3.0), Vec3::new(0.1, 0.2, -1.0));
        // Mitsuba: sh_frame s (0.986787736, 0.160232067, 0.0239863526),
        // t (−0.160151795, 0.987078249, −0.00524355844), n (−0.024516603, 0.00133282226, 0.99969846)
        assert_eq!(hit.prim, 0);
        assert!(close(frame.s, Vec3::new(0.986787736, 0.160232067, 0.0239863526), 2e-6), "{:?}", frame);
        assert!(close(frame.t, Vec3::new(-0.160151795, 0.987078249, -0.00524355844), 2e-6), "{:?}", frame);
        assert!(close(frame.n, Vec3::new(-0.024516603, 0.00133282226, 0.99969846), 2e-6), "{:?}", frame);
        assert!(close(wi, Vec3::new(-0.104166448, -0.182145923, 0.977738202), 2e-6), "{wi}");

        let tex = Vec3::new(0.8, 0.3, 0.9);
        let world = perturbed_frame(&frame, wi, tex, true);
        assert!(close(world.n, Vec3::new(0.590994091, -0.276338694, 0.757867344), 2e-6), "{}", world.n);
        let p = local_frame(tex, wi, true);
        let mirror = Mirror(Vec3::ONE);
        let s = sample_perturbed(&p, &mirror, wi, 0.5, Vec2::splat(0.5), true).unwrap();
        assert!(close(s.wo, Vec3::new(0.924044788, -0.364439636, 0.115432821), 2e-6), "{}", s.wo);
        assert!(close(s.weight, Vec3::splat(0.51033473), 2e-6), "{}", s.weight);

        let lambert = Lambert(Vec3::splat(0.5));
        let wo = Vec3::new(0.3, -0.2, 0.9).normalize();
        assert!(close(eval_perturbed(&p, &lambert, wi, wo, true), Vec3::splat(0.148762763), 1e-6));
        assert!((pdf_perturbed(&p, &lambert, wi, wo) - 0.298733056).abs() < 1e-6);
        let below = Vec3::new(-0.6, 0.1, 0.3).normalize(); // below the perturbed horizon
        assert_eq!(eval_perturbed(&p, &lambert, wi, below, true), Vec3::ZERO);
        assert_eq!(pdf_perturbed(&p, &lambert, wi, below), 0.0);

        // n' = 2c − 1 = (−0.85, 0, 0.5) faces away from this wi: flipped to (0.85, 0, 0.5)
        let (_, frame5, wi5) = reference_hit(Vec3::new(2.8, 0.6, 2.5), Vec3::new(-0.6, 0.0, -0.8));
        assert!(close(wi5, Vec3::new(0.589836478, -0.061407499, 0.805184484), 2e-6), "{wi5}");
        let tex5 = Vec3::new(0.075, 0.5, 0.75);
        let p5 = local_frame(tex5, wi5, true);
        assert!(close(compose(&frame5, &p5).n, Vec3::new(0.85589218, 0.11638907, 0.503887052), 2e-6), "{}", compose(&frame5, &p5).n);
        let s5 = sample_perturbed(&p5, &mirror, wi5, 0.5, Vec2::splat(0.5), true).unwrap();
        assert!(close(s5.wo, Vec3::new(0.990338922, 0.061407499, 0.12433029), 2e-6) && close(s5.weight, Vec3::splat(0.33899188), 2e-6), "{s5:?}");
        // without the flip the perturbed wi lies below the surface: no sample (Mitsuba: weight 0)
        let p5 = local_frame(tex5, wi5, false);
        assert!(sample_perturbed(&p5, &mirror, wi5, 0.5, Vec2::splat(0.5), true).is_none());
    }

    #[test]
    fn render_bsdf_normalmap_sampling_matches_eval_and_pdf() {
        let p = local_frame(Vec3::new(0.7, 0.4, 0.9), Vec3::Z, true);
        let lambert = Lambert(Vec3::new(0.2, 0.5, 0.8));
        let wi = Vec3::new(0.3, 0.1, 0.9).normalize();
        let mut rng = crate::mc::rng::Pcg32::new(5, 6);
        let mut n = 0;
        for _ in 0..2000 {
            let Some(s) = sample_perturbed(&p, &lambert, wi, rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32()), true) else { continue };
            n += 1;
            let pdf = pdf_perturbed(&p, &lambert, wi, s.wo);
            assert!((s.pdf - pdf).abs() <= 1e-4 * pdf.max(1.0), "{} vs {pdf}", s.pdf);
            let w = eval_perturbed(&p, &lambert, wi, s.wo, true) / pdf;
            assert!((w - s.weight).abs().max_element() < 1e-3, "{w} vs {}", s.weight);
        }
        assert!(n > 1500);
    }
}
