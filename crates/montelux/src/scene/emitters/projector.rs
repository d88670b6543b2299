//! `projector`: a pinhole at q = to_world·0 projecting the texture `irradiance` through the
//! frustum of a perspective camera looking along local +z (Mitsuba's `projector`, the
//! reciprocal of its `perspective` sensor, with the same pixel ↔ direction mapping).
//!
//! A receiver x, in local coordinates p = to_world⁻¹·x with p_z > 0, sees the texture at
//! (Mitsuba's `perspective_projection`, aspect a = W/H of the texture, t = tan(fov_x / 2))
//!   u = ½ − ½ p_x / (p_z t),   v = ½ − ½ a p_y / (p_z t),
//! lit only when (u, v) ∈ [0, 1]². It receives from the Dirac position q, along
//! ω = (q − x)/|q − x|, the irradiance (on a surface facing q; projector.cpp's
//! `sample_direction` weight)
//!   E(x) = π · scale · T(u, v) / (p_z² · cos α),   cos α = −⟨n, ω⟩,  n = to_world·(0, 0, 1),
//! so that a plane perpendicular to the axis at local depth z receives π·scale·T/z²
//! (dist² cos³α = p_z² cos α): the texture lands undistorted and, at z = 1, as π·scale·T.
//! The pdf is 1 (a delta position); no ray meets the light (eval and pdf_direction are 0).
//!
//! Power (for choosing lights): every ray crosses the plane z = 1 inside the image rectangle
//! of area A = (2t)(2t/a), so Φ = π · scale · T̄ · A (T̄ the texture's mean), as the weight of
//! projector.cpp's `sample_ray`.
//!
//! Ray sampling (particle tracing; Mitsuba's `projector::sample_ray`): (u, v) uniform on the
//! image (density 1), the local point on the plane z = 1, p = ((½ − u)·2t, (½ − v)·2t/a, 1)
//! (the inverse of the map above), the ray from q along to_world·p̂; its direction density is
//! 1/(A cos³α) (dω = cos³α dA on z = 1) and the intensity I(ω) = π·scale·T/cos³α, so
//! weight = I/p = π·scale·T(u, v)·A. (Mitsuba draws (u, v) by the texture's
//! `sample_position`, importance-sampling a bitmap; the expectation is the same.)
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `irradiance` | spectrum or texture | 1 | T, on the virtual image plane z = 1 |
//! | `scale` | float | 1 | a factor on T |
//! | `to_world` | transform | identity | position and orientation (camera to world) |
//! | `fov` | float | — | field of view in degrees along `fov_axis`, in (0, 180) |
//! | `fov_axis` | string | `x` | `x`, `y`, `diagonal`, `smaller`, `larger` (with `fov` only) |
//! | `focal_length` | string | `50mm` | 35 mm equivalent, instead of `fov` |
//!
//! The aspect a is that of the texture's resolution: a `bitmap`'s W/H, 1 for anything else
//! (Mitsuba's `Texture::resolution()`).

use glam::{Mat4, Vec2, Vec3};

use super::types::{BoundingSphere, Emission, LightContext, LightSample, RaySample};
use crate::geometry::{Ray, Transform};
use crate::scene::color::SpectrumRole;
use crate::scene::error::SceneResult;
use crate::scene::properties::{color, BuildContext, Built, Properties};
use crate::scene::sensors::perspective::parse_fov;
use crate::scene::spectrum::SpectrumParam;
use crate::scene::texture::{downcast, Color};
use crate::scene::textures::bitmap::BitmapTexture;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProjectorLight {
    pub position: Vec3,
    /// to_world⁻¹ (applied to points) and to_world (to vectors).
    to_local: Mat4,
    to_world: Mat4,
    /// to_world·(0, 0, 1), as Mitsuba takes it (not normalised).
    axis: Vec3,
    pub irradiance: Color,
    pub scale: f32,
    /// tan(fov_x / 2) and the texture's aspect W/H.
    tan_half: f32,
    aspect: f32,
}

impl ProjectorLight {
    /// `x_fov` in degrees (already resolved along x), `aspect` = W/H of the texture.
    pub fn new(to_world: &Transform, irradiance: Color, scale: f32, x_fov: f32, aspect: f32) -> ProjectorLight {
        ProjectorLight {
            position: to_world.point(Vec3::ZERO),
            to_local: to_world.inverse,
            to_world: to_world.matrix,
            axis: to_world.vector(Vec3::Z),
            irradiance,
            scale,
            tan_half: (0.5 * x_fov.to_radians()).tan(),
            aspect,
        }
    }

    /// The image uv of a local point (None behind the pinhole or outside the frustum).
    #[inline]
    pub fn uv(&self, p: Vec3) -> Option<Vec2> {
        if !(p.z > 0.0) {
            return None;
        }
        let k = 0.5 / (p.z * self.tan_half);
        let uv = Vec2::new(0.5 - p.x * k, 0.5 - self.aspect * p.y * k);
        (uv.x >= 0.0 && uv.x <= 1.0 && uv.y >= 0.0 && uv.y <= 1.0).then_some(uv)
    }

    /// Area of the image rectangle on the plane z = 1.
    pub fn image_area(&self) -> f32 {
        4.0 * self.tan_half * self.tan_half / self.aspect
    }

    #[inline]
    pub fn sample(&self, ctx: &LightContext, x: Vec3) -> Option<LightSample> {
        let p = self.to_local.transform_point3(x);
        let uv = self.uv(p)?;
        let d = self.position - x;
        let dist = d.length();
        if !(dist > 0.0) {
            return None;
        }
        let wi = d / dist;
        let cos = -self.axis.dot(wi);
        if !(cos > 0.0) {
            return None;
        }
        let e = self.irradiance.eval(ctx.textures, uv) * (std::f32::consts::PI * self.scale / (p.z * p.z * cos));
        if e == Vec3::ZERO || !e.is_finite() {
            return None;
        }
        Some(LightSample { wi, p: self.position, radiance: e, pdf: 1.0, delta: true, infinite: false })
    }

    /// The local coordinates of the world point x.
    #[inline]
    pub fn to_local_point(&self, x: Vec3) -> Vec3 {
        self.to_local.transform_point3(x)
    }

    /// The local point on the plane z = 1 that the image shows at uv (the inverse of `uv`).
    #[inline]
    pub fn image_point(&self, uv: Vec2) -> Vec3 {
        let k = 2.0 * self.tan_half;
        Vec3::new((0.5 - uv.x) * k, (0.5 - uv.y) * k / self.aspect, 1.0)
    }

    /// A ray leaving the pinhole (header), its image position from u.
    #[inline]
    pub fn sample_ray(&self, ctx: &LightContext, u: Vec2) -> Option<RaySample> {
        let t = self.irradiance.eval(ctx.textures, u);
        let d = self.to_world.transform_vector3(self.image_point(u).normalize()).normalize_or_zero();
        let weight = t * (std::f32::consts::PI * self.scale * self.image_area());
        if d == Vec3::ZERO || !(weight.max_element() > 0.0) || !weight.is_finite() {
            return None;
        }
        Some(RaySample { ray: Ray::new(self.position, d), weight })
    }

    pub fn power(&self, ctx: &LightContext) -> Vec3 {
        self.irradiance.average(ctx.textures) * (std::f32::consts::PI * self.scale * self.image_area())
    }
}

impl Emission for ProjectorLight {
    fn is_delta(&self) -> bool {
        true
    }
    fn position(&self) -> Option<Vec3> {
        Some(self.position)
    }
    #[inline]
    fn sample(&self, ctx: &LightContext, x: Vec3, _u: Vec2, _u_choice: f32) -> Option<LightSample> {
        ProjectorLight::sample(self, ctx, x)
    }
    fn power(&self, ctx: &LightContext, _scene_radius: f32) -> Vec3 {
        ProjectorLight::power(self, ctx)
    }
    fn samples_rays(&self) -> bool {
        true
    }
    #[inline]
    fn sample_ray(&self, ctx: &LightContext, _sphere: &BoundingSphere, _u_pos: Vec2, _u_choice: f32, u_dir: Vec2) -> Option<RaySample> {
        ProjectorLight::sample_ray(self, ctx, u_dir)
    }
}

/// The `projector` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<ProjectorLight>> {
    let to_world = props.transform("to_world")?.unwrap_or_default();
    let scale = props.float("scale", 1.0)?;
    let irradiance = props.emission(cx, "irradiance", 1.0)?;
    // Mitsuba's Texture::resolution(): a bitmap's size, (1, 1) for anything else
    let aspect = match &irradiance {
        SpectrumParam::Texture(i) => cx.texture(*i).and_then(downcast::<BitmapTexture>).map_or(1.0, |b| b.image.width as f64 / b.image.height.max(1) as f64),
        SpectrumParam::Value(_) => 1.0,
    };
    let (_fov, _axis, x_fov) = parse_fov(props, aspect)?;
    if !scale.is_finite() {
        return Err(props.err(format!("projector scale must be finite, got {scale}")));
    }
    let irradiance = color(cx, &irradiance, SpectrumRole::Emission, "projector emitter irradiance", false);
    Ok(irradiance.map(|t| ProjectorLight::new(&to_world, t, scale, x_fov, aspect as f32)))
}

#[cfg(test)]
mod tests {
    //! Mitsuba numbers: Mitsuba 3.9.1 scalar_rgb, `projector.sample_direction(it, ·)` weights
    //! for the same 6 × 4 texture (written as EXR there, PFM here: the same floats).
    use std::path::PathBuf;

    use super::*;
    use crate::image::{write_image, Image, WriteOptions};
    use crate::render::strategy::Strategy;
    use crate::render::{probe, World};

    fn texel(x: usize, y: usize) -> [f32; 3] {
        [(x + 1) as f32 / 6.0, (y + 1) as f32 / 4.0, ((2 * x + 3 * y) % 5) as f32 / 5.0 + 0.1]
    }

    fn temp_dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("montelux-projector-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let data = (0..4).flat_map(|y| (0..6).flat_map(move |x| texel(x, y))).collect();
        write_image(&d.join("proj.pfm"), &Image::rgb(6, 4, data).unwrap(), &WriteOptions::default()).unwrap();
        d
    }

    fn load(xml: &str, dir: &std::path::Path) -> crate::scene::error::SceneResult<World> {
        let scene = crate::scene::load_string(&format!(r#"<scene version="3.0.0">{xml}</scene>"#), dir, &[])?;
        Ok(World::new(&scene).unwrap_or_else(|e| panic!("{e}")))
    }

    fn rel_close(a: Vec3, b: Vec3, tol: f32) -> bool {
        (a - b).abs().max_element() <= tol * b.abs().max_element().max(1e-6)
    }

    type Table = [([f32; 3], [f64; 3]); 9];

    #[test]
    fn projector_textured_matches_mitsuba() {
        let dir = temp_dir("mitsuba");
        let fov_40_y: Table = [
            ([0.7, 0.0, 1.8], [0.7272205948829651, 0.7791649699211121, 0.6233317852020264]),
            ([0.9, 0.1, 2.5], [0.4261576235294342, 0.3363177478313446, 0.5063019394874573]),
            ([0.2, -0.3, 1.5], [1.2158091068267822, 1.3943172693252563, 0.8408252000808716]),
            ([1.3, 0.4, 1.2], [0.5531749725341797, 1.4153786897659302, 1.4907073974609375]),
            ([0.6, -0.6, 3.0], [0.3154175579547882, 0.31013795733451843, 0.3101074993610382]),
            ([0.0, 0.0, 1.0], [3.139789342880249, 3.1971230506896973, 2.591481924057007]),
            ([2.0, 0.0, 1.0], [0.0, 0.0, 0.0]),
            ([0.5, 1.0, -1.0], [0.0, 0.0, 0.0]),
            ([0.55, 0.8, 0.4], [9.619184494018555, 6.92089319229126, 10.982146263122559]),
        ];
        let fov_30: Table = [
            ([0.7, 0.0, 1.8], [0.7272206544876099, 0.7791649699211121, 0.6233320236206055]),
            ([0.9, 0.1, 2.5], [0.39212891459465027, 0.26158812642097473, 0.687770426273346]),
            ([0.2, -0.3, 1.5], [0.0, 0.0, 0.0]),
            ([1.3, 0.4, 1.2], [0.0, 0.0, 0.0]),
            ([0.6, -0.6, 3.0], [0.3441382348537445, 0.31205692887306213, 0.3328798711299896]),
            ([0.0, 0.0, 1.0], [0.0, 0.0, 0.0]),
            ([2.0, 0.0, 1.0], [0.0, 0.0, 0.0]),
            ([0.5, 1.0, -1.0], [0.0, 0.0, 0.0]),
            ([0.55, 0.8, 0.4], [9.861398696899414, 5.085912227630615, 7.657896518707275]),
        ];
        let focal_35: Table = [
            ([0.7, 0.0, 1.8], [0.7272205948829651, 0.7791649699211121, 0.6233317852020264]),
            ([0.9, 0.1, 2.5], [0.4241379201412201, 0.32674700021743774, 0.5113073587417603]),
            ([0.2, -0.3, 1.5], [1.2354344129562378, 1.4209890365600586, 0.8452509641647339]),
            ([1.3, 0.4, 1.2], [0.4898577332496643, 1.3981999158859253, 1.7067723274230957]),
            ([0.6, -0.6, 3.0], [0.3171221911907196, 0.3102518618106842, 0.3140164315700531]),
            ([0.0, 0.0, 1.0], [3.2165863513946533, 3.170988082885742, 2.7794928550720215]),
            ([2.0, 0.0, 1.0], [0.0, 0.0, 0.0]),
            ([0.5, 1.0, -1.0], [0.0, 0.0, 0.0]),
            ([0.55, 0.8, 0.4], [9.633560180664062, 6.727824687957764, 10.843945503234863]),
        ];
        for (opts, table) in [
            (r#"<float name="fov" value="40"/><string name="fov_axis" value="y"/>"#, fov_40_y),
            (r#"<float name="fov" value="30"/>"#, fov_30),
            (r#"<string name="focal_length" value="35mm"/>"#, focal_35),
        ] {
            let w = load(
                &format!(
                    r#"<emitter type="projector"><texture type="bitmap" name="irradiance"><string name="filename" value="proj.pfm"/></texture>
                    <float name="scale" value="2"/>{opts}<transform name="to_world"><lookat origin="0.5, 1, -0.2" target="0.7, 0, 1.8" up="0, 1, 0"/></transform></emitter>"#
                ),
                &dir,
            )
            .unwrap();
            let ctx = w.light_context();
            assert!(w.lights[0].is_delta());
            for (p, want) in table {
                let got = w.lights[0].sample(&ctx, Vec3::from(p), Vec2::ZERO, 0.0);
                let want = glam::DVec3::from(want).as_vec3();
                match got {
                    Some(s) => {
                        assert!(s.delta && s.pdf == 1.0 && !s.infinite);
                        assert!((s.wi - (Vec3::new(0.5, 1.0, -0.2) - Vec3::from(p)).normalize()).length() < 1e-6);
                        assert!(rel_close(s.radiance, want, 2e-5), "{opts} {p:?}: {} vs Mitsuba {want}", s.radiance);
                    }
                    None => assert_eq!(want, Vec3::ZERO, "{opts} {p:?}: none vs Mitsuba {want}"),
                }
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn projector_constant_irradiance_on_perpendicular_planes() {
        // constant T = (1, 2, 3), scale 0.5, fov 50 (t = tan 25°): a plane facing the
        // projector at depth z receives E = π·scale·T / z² inside |x|, |y| ≤ z t, 0 outside
        // (every strategy adds the Dirac light exactly); the same through a rotated to_world
        let t = 25f32.to_radians().tan();
        let t_rgb = Vec3::new(1.0, 2.0, 3.0);
        for to_world in ["", r#"<transform name="to_world"><rotate y="1" angle="35"/><rotate x="1" angle="-20"/><translate x="0.3" y="-1" z="2"/></transform>"#]
        {
            let w = load(&format!(r#"<emitter type="projector"><rgb name="irradiance" value="1, 2, 3"/><float name="scale" value="0.5"/><float name="fov" value="50"/>{to_world}</emitter>"#), std::path::Path::new(".")).unwrap();
            let tr = if to_world.is_empty() {
                Transform::default()
            } else {
                Transform::translate(Vec3::new(0.3, -1.0, 2.0))
                    .compose(&Transform::rotate(Vec3::X, -20.0).unwrap())
                    .compose(&Transform::rotate(Vec3::Y, 35.0).unwrap())
            };
            let axis = tr.vector(Vec3::Z).normalize();
            for z in [1.0f32, 2.5] {
                for (fx, fy) in [(0.0, 0.0), (0.3, -0.7), (-0.95, 0.95), (0.99, 0.2), (1.02, 0.0), (0.0, -1.03), (1.5, 1.5)] {
                    let x = tr.point(Vec3::new(fx * z * t, fy * z * t, z));
                    let inside = fx.abs() <= 1.0 && fy.abs() <= 1.0;
                    let want = if inside { t_rgb * (std::f32::consts::PI * 0.5 / (z * z)) } else { Vec3::ZERO };
                    for s in Strategy::ALL {
                        let e = probe::irradiance(&w, x, -axis, 16, s, 1).unwrap();
                        let m = Vec3::new(e.mean()[0] as f32, e.mean()[1] as f32, e.mean()[2] as f32);
                        assert!(
                            rel_close(m, want, 2e-5) || (want == Vec3::ZERO && m == Vec3::ZERO),
                            "{to_world} z {z} ({fx}, {fy}) {}: {m} vs {want}",
                            s.name()
                        );
                    }
                }
            }
            // power: π·scale·T·(2t)² (aspect 1), all of it crossing the plane z = 1
            let p = w.lights[0].power(&w.light_context(), 1.0);
            assert!(rel_close(p, t_rgb * (std::f32::consts::PI * 0.5 * 4.0 * t * t), 1e-5), "power {p}");
        }
    }

    #[test]
    fn projector_textured_plane_integral_is_the_power_through_it() {
        // ∫ E dA over the plane z = 1 (facing the projector) = π·scale·∫∫ T(u, v) du dv · A:
        // a midpoint quadrature of sample() over the plane against one over the texture
        let dir = temp_dir("power");
        let w = load(
            r#"<emitter type="projector"><texture type="bitmap" name="irradiance"><string name="filename" value="proj.pfm"/></texture><float name="scale" value="2"/><float name="fov" value="60"/></emitter>"#,
            &dir,
        )
        .unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        let ctx = w.light_context();
        let t = 30f32.to_radians().tan();
        let (hw, hh) = (t, t / 1.5); // aspect 6/4
        let crate::scene::registry::Emitter::Projector(light) = &w.lights[0] else { panic!() };
        let crate::scene::texture::Color::Texture(k) = light.irradiance else { panic!() };
        // midpoints of an n × n grid over the image rectangle: its uv are the midpoints of
        // the same grid over the texture (u = 1 − a, v = 1 − b), so the two sums must agree
        // to rounding; E on the plane is π·scale·T·(1/(z² cos α))·cos α
        let n = 400;
        let mut flux = glam::DVec3::ZERO;
        let mut tex = glam::DVec3::ZERO;
        for i in 0..n {
            for j in 0..n {
                let (a, b) = ((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
                let x = Vec3::new((2.0 * a - 1.0) * hw, (2.0 * b - 1.0) * hh, 1.0);
                let s = w.lights[0].sample(&ctx, x, Vec2::ZERO, 0.0).unwrap_or_else(|| panic!("{x}: outside"));
                flux += (s.radiance * -s.wi.z).as_dvec3() * (4.0 * (hw * hh) as f64 / (n * n) as f64);
                tex += ctx.textures[k as usize].eval(Vec2::new(a, b)).as_dvec3() / (n * n) as f64;
            }
        }
        // and nothing lands beyond the rectangle (a 10 % margin)
        for i in 0..200 {
            let a = i as f32 / 199.0;
            for x in [Vec3::new((1.0 + 0.1 * a + 1e-3) * hw, (2.0 * a - 1.0) * hh, 1.0), Vec3::new((2.0 * a - 1.0) * hw, -(1.0 + 0.1 * a + 1e-3) * hh, 1.0)] {
                assert!(w.lights[0].sample(&ctx, x, Vec2::ZERO, 0.0).is_none(), "{x} lit");
            }
        }
        let want = tex * (std::f64::consts::PI * 2.0 * (4.0 * hw * hh) as f64);
        // the power the light reports, π·scale·T̄·A with T̄ the texel mean (= the mean of the
        // bilinear interpolant under the repeat wrap)
        let p = light.power(&ctx).as_dvec3();
        assert!((p - want).abs().max_element() < 1e-3 * want.max_element(), "power {p} vs {want}");
        assert!((flux - want).abs().max_element() < 1e-5 * want.max_element(), "flux {flux} vs {want}");
    }

    #[test]
    fn projector_bad_parameters_are_refused() {
        for (body, want) in [
            (r#"<float name="fov" value="30"/><string name="focal_length" value="35mm"/>"#, "fov or focal_length"),
            (r#"<float name="fov" value="180"/>"#, "field of view"),
            (r#"<float name="cutoff_angle" value="20"/>"#, "cutoff_angle"),
            (r#"<string name="fov_axis" value="z"/><float name="fov" value="30"/>"#, "fov_axis"),
            (r#"<string name="scale" value="2"/>"#, "scale"),
        ] {
            let err = match load(&format!(r#"<emitter type="projector">{body}</emitter>"#), std::path::Path::new(".")) {
                Ok(_) => panic!("{body} accepted"),
                Err(e) => e.to_string(),
            };
            assert!(err.contains(want) && err.contains(":1"), "{body}: {err}");
        }
    }
}
