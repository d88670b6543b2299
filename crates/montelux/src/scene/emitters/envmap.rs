//! `envmap`: a latitude-longitude image of W × H texels times
//! `scale`, oriented by `to_world`, lit from infinitely far away.
//!
//! Directions ↔ uv (envmap.cpp), for a local direction v = to_world⁻¹ ω (normalised here;
//! Mitsuba's transforms are rotations, where this changes nothing):
//!   u = atan2(v_x, −v_z) / 2π (wrapped into [0, 1)),   v = acos(v_y) / π,
//!   θ = π v, φ = 2π u:  v = (sin φ sin θ, cos θ, −cos φ sin θ),  so dω = 2π² sin θ du dv.
//!
//! Lookup (envmap.cpp's `eval_spectrum`, bilinear): texel-centred and periodic in u, with
//! the W columns at u = (i + ½)/W; corner-aligned and clamped in v, with the H rows at
//! v = j/(H − 1) (row 0 the +y pole). In texel coordinates x = uW − ½ (column i at x = i,
//! indices mod W) and y = v(H − 1) (rows clamped to [0, H − 1]),
//!   L(u, v) = scale · Σ bilinear weights × texels of the 2 × 2 block around (x, y).
//! Images smaller than 2 × 3 are first padded by repeating the last column / row, as
//! Mitsuba's `Bitmap::pad_to`.
//!
//! Importance sampling (piecewise constant, crate::mc::distribution::Piecewise2D): one cell
//! per bilinear patch, W columns (between texel columns i and i + 1 mod W) by H − 1 rows
//! (between rows j and j + 1), over (u′, v) ∈ [0, 1]² with u′ = u − ½/W (mod 1). A cell's
//! weight is the mean of the luminance Y = 0.212671 R + 0.715160 G + 0.072169 B of its four
//! corners (the mean of the bilinear Y over the cell) times the mean of sin θ over its band,
//! (cos θ_j − cos θ_{j+1})/Δθ with Δθ = π/(H − 1): so the density follows Y·sin θ, i.e. the
//! radiance per unit (u, v), and is positive on every cell where L can be. A sample
//! (u′, v) of density p(u′, v) gives the direction of u = u′ + ½/W and
//!   p(ω) = p(u′, v) / (2π² sin θ)                      (dω = 2π² sin θ du dv),
//! which `pdf_direction` recomputes from any direction (sin θ = √(v_x² + v_z²)); 0 at the
//! poles. Mitsuba warps a piecewise-bilinear density instead: the two densities differ,
//! the radiance they estimate does not.
//!
//! `mis_compensation` (Karlík et al. 2019, "MIS compensation", as envmap.cpp does it): the
//! texel weights Y become max(0, Y − Ȳ), Ȳ the plain mean of the raw luminance over the
//! W × H texels (after padding, no sin θ weighting), unless Ȳ − min Y ≤ 0.01 Ȳ (a nearly
//! constant map: compensation off). Light sampling then never picks the directions darker
//! than the mean; they are left to the BSDF samples that MIS combines with it, so the
//! MIS-combined estimate keeps its expectation while light sampling alone (no MIS) misses
//! those directions, in Mitsuba as here.
//!
//! Power: Φ = π r² ∫ L dω, ∫ L dω ≈ 2π² Σ_cells (mean RGB of the corners)·(mean sin θ)·ΔuΔv.
//!
//! Ray sampling (particle tracing; Mitsuba's `envmap::sample_ray`): a direction ω towards
//! the sky by the importance map above (density p(ω)), a point o′ uniform on the disk of
//! the scene's bounding sphere (centre c, radius r) perpendicular to ω (concentric map,
//! density 1/(π r²)), the ray from o = o′ + r ω along −ω, weight = L(ω) π r² / p(ω): across
//! any plane inside the sphere the rays carry the irradiance ∫ L(ω) cos dω. (Mitsuba builds
//! the disk's frame from the map's local direction, before to_world: for a rotated map its
//! disk is not perpendicular to the ray, which biases its particle tracer; here the disk is
//! perpendicular to the world direction.)
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `filename` | string | required | the image (EXR, HDR, PFM, PNG, …) |
//! | `scale` | float | 1 | a factor on the radiance |
//! | `to_world` | transform | identity | its orientation |
//! | `mis_compensation` | boolean | false | sample max(0, Y − mean Y) (see above) |
//!
//! Mitsuba's `bitmap` (a Bitmap object passed from Python or C++) has no XML form and is
//! refused; `data` is its traversal name for the texels, not a constructor parameter.

use std::f64::consts::{PI, TAU};

use glam::{DVec2, DVec3, Mat4, Vec2, Vec3};

use super::types::{BoundingSphere, Emission, LightContext, LightSample, RaySample};
use crate::geometry::Transform;
use crate::image::Image;
use crate::mc::distribution::Piecewise2D;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Built, Properties, Unevaluable};

const LUMINANCE: DVec3 = DVec3::new(0.212671, 0.715160, 0.072169);

#[derive(Clone, Debug)]
pub struct EnvmapLight {
    width: usize,
    height: usize,
    /// RGB, row-major, row 0 at the +y pole (after padding).
    texels: Vec<Vec3>,
    scale: f32,
    /// to_world and its inverse, applied to vectors.
    to_world: Mat4,
    to_local: Mat4,
    /// None when the image is black (nothing to sample).
    distribution: Option<Piecewise2D>,
    /// ∫ L dω per channel (scale included).
    integral: Vec3,
}

impl EnvmapLight {
    pub fn new(image: &Image, scale: f32, to_world: &Transform) -> Result<EnvmapLight, String> {
        Self::with_options(image, scale, to_world, false)
    }

    /// As [`EnvmapLight::new`], with Mitsuba's `mis_compensation` (see the header).
    pub fn with_options(image: &Image, scale: f32, to_world: &Transform, mis_compensation: bool) -> Result<EnvmapLight, String> {
        let (w0, h0) = (image.width, image.height);
        let c = image.num_channels();
        if w0 == 0 || h0 == 0 || c == 0 || image.data.len() < w0 * h0 * c {
            return Err(format!("an environment image of {w0}×{h0} pixels and {c} channels"));
        }
        let texel = |x: usize, y: usize| {
            let px = &image.data[(y * w0 + x) * c..(y * w0 + x + 1) * c];
            if c >= 3 {
                Vec3::new(px[0], px[1], px[2])
            } else {
                Vec3::splat(px[0])
            }
        };
        // pad to at least 2 × 3, repeating the last column and row
        let (width, height) = (w0.max(2), h0.max(3));
        let texels: Vec<Vec3> = (0..height).flat_map(|y| (0..width).map(move |x| (x.min(w0 - 1), y.min(h0 - 1)))).map(|(x, y)| texel(x, y)).collect();

        let lum: Vec<f64> = texels
            .iter()
            .map(|t| {
                let t = t.as_dvec3();
                let y = t.dot(LUMINANCE).max(0.0);
                // a texel with colour but no positive luminance must still be sampled
                let y = if y > 0.0 { y } else { (t.x.max(0.0) + t.y.max(0.0) + t.z.max(0.0)) / 3.0 };
                if y.is_finite() {
                    y
                } else {
                    0.0
                }
            })
            .collect();
        let lum = if mis_compensation { Self::compensated(&texels).unwrap_or(lum) } else { lum };
        let d_theta = PI / (height - 1) as f64;
        let cell_area = 1.0 / (width * (height - 1)) as f64;
        let mut values = Vec::with_capacity(width * (height - 1));
        let mut integral = DVec3::ZERO;
        for y in 0..height - 1 {
            let sin_mean = (((y as f64) * d_theta).cos() - ((y + 1) as f64 * d_theta).cos()) / d_theta;
            for x in 0..width {
                let x1 = (x + 1) % width;
                let corners = [(x, y), (x1, y), (x, y + 1), (x1, y + 1)];
                let l: f64 = corners.iter().map(|&(i, j)| lum[j * width + i]).sum::<f64>() * 0.25;
                let rgb: DVec3 = corners.iter().map(|&(i, j)| texels[j * width + i].as_dvec3()).sum::<DVec3>() * 0.25;
                values.push(l * sin_mean);
                integral += rgb * sin_mean * cell_area;
            }
        }
        let distribution = Piecewise2D::new(&values, width, height - 1, [(0.0, 1.0), (0.0, 1.0)]).ok();
        let integral = (integral * (2.0 * PI * PI * scale as f64)).as_vec3();
        Ok(EnvmapLight { width, height, texels, scale, to_world: to_world.matrix, to_local: to_world.inverse, distribution, integral })
    }

    /// The `mis_compensation` texel weights max(0, Y − Ȳ) (envmap.cpp's `rebuild_distribution`),
    /// or None when compensation is off for this map (Ȳ − min Y ≤ 0.01 Ȳ, or not finite).
    fn compensated(texels: &[Vec3]) -> Option<Vec<f64>> {
        // Mitsuba's luminance in f32, accumulated in f64, its mean rounded to f32
        let raw: Vec<f32> = texels.iter().map(|t| t.dot(LUMINANCE.as_vec3())).collect();
        let min = raw.iter().copied().fold(f32::INFINITY, f32::min);
        let offset = (raw.iter().map(|&y| y as f64).sum::<f64>() / raw.len() as f64) as f32;
        if !(offset.is_finite() && min.is_finite()) || offset - min <= 0.01 * offset {
            return None;
        }
        Some(raw.iter().map(|&y| (y - offset).max(0.0) as f64).collect())
    }

    /// uv of a local unit direction.
    #[inline]
    pub fn direction_to_uv(v: DVec3) -> DVec2 {
        let mut u = v.x.atan2(-v.z) / TAU;
        u -= u.floor();
        DVec2::new(u, v.y.clamp(-1.0, 1.0).acos() / PI)
    }

    /// Local unit direction of uv.
    #[inline]
    pub fn uv_to_direction(uv: DVec2) -> DVec3 {
        let (sin_t, cos_t) = (uv.y * PI).sin_cos();
        let (sin_p, cos_p) = (uv.x * TAU).sin_cos();
        DVec3::new(sin_p * sin_t, cos_t, -cos_p * sin_t)
    }

    #[inline]
    fn texel(&self, x: usize, y: usize) -> Vec3 {
        self.texels[y * self.width + x]
    }

    /// Radiance at uv (bilinear, see the header), scale included.
    pub fn eval_uv(&self, uv: Vec2) -> Vec3 {
        let (w, h) = (self.width, self.height);
        let u = uv.x - uv.x.floor();
        let v = uv.y.clamp(0.0, 1.0);
        if !(u.is_finite() && v.is_finite()) {
            return Vec3::ZERO;
        }
        let x = u * w as f32 - 0.5;
        let y = v * (h - 1) as f32;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let xa = (x0 as i64).rem_euclid(w as i64) as usize;
        let xb = (xa + 1) % w;
        let ya = (y0 as i64).clamp(0, h as i64 - 1) as usize;
        let yb = (ya + 1).min(h - 1);
        let top = self.texel(xa, ya) * (1.0 - fx) + self.texel(xb, ya) * fx;
        let bottom = self.texel(xa, yb) * (1.0 - fx) + self.texel(xb, yb) * fx;
        (top * (1.0 - fy) + bottom * fy) * self.scale
    }

    #[inline]
    fn local(&self, d: Vec3) -> DVec3 {
        self.to_local.transform_vector3(d).as_dvec3().normalize_or_zero()
    }

    /// Radiance arriving from the world direction d (an escaped ray's direction).
    #[inline]
    pub fn eval(&self, d: Vec3) -> Vec3 {
        let v = self.local(d);
        if v == DVec3::ZERO {
            return Vec3::ZERO;
        }
        self.eval_uv(Self::direction_to_uv(v).as_vec2())
    }

    /// A world direction by the importance map: (direction, radiance, solid-angle pdf).
    #[inline]
    pub fn sample_direction(&self, u: Vec2) -> Option<(Vec3, Vec3, f32)> {
        let dist = self.distribution.as_ref()?;
        let (p, pdf_uv) = dist.sample(u.as_dvec2());
        let uv = DVec2::new(p.x + 0.5 / self.width as f64, p.y);
        let sin_t = (uv.y * PI).sin();
        if !(pdf_uv > 0.0 && sin_t > 0.0) {
            return None;
        }
        let pdf = (pdf_uv / (2.0 * PI * PI * sin_t)) as f32;
        let wi = self.to_world.transform_vector3(Self::uv_to_direction(uv).as_vec3()).normalize_or_zero();
        if !(pdf.is_finite() && pdf > 0.0) || wi == Vec3::ZERO {
            return None;
        }
        Some((wi, self.eval_uv(uv.as_vec2()), pdf))
    }

    #[inline]
    pub fn sample(&self, x: Vec3, u: Vec2) -> Option<LightSample> {
        let (wi, radiance, pdf) = self.sample_direction(u)?;
        if radiance == Vec3::ZERO {
            return None;
        }
        Some(LightSample { wi, p: x + wi, radiance, pdf, delta: false, infinite: true })
    }

    /// A ray leaving the sky into the scene's bounding sphere (header): the direction from
    /// u_dir, the disk point from u_pos.
    #[inline]
    pub fn sample_ray(&self, sphere: &BoundingSphere, u_pos: Vec2, u_dir: Vec2) -> Option<RaySample> {
        sphere.ray_from_sky(self.sample_direction(u_dir)?, u_pos)
    }

    /// The importance map's coordinates (u′, v) ∈ [0, 1)×[0, 1] of the world direction d
    /// and its sin θ (None for a zero vector).
    #[inline]
    pub fn sampling_coordinates(&self, d: Vec3) -> Option<(DVec2, f64)> {
        let v = self.local(d);
        if v == DVec3::ZERO {
            return None;
        }
        let uv = Self::direction_to_uv(v);
        let mut up = uv.x - 0.5 / self.width as f64;
        up -= up.floor();
        Some((DVec2::new(up, uv.y), (v.x * v.x + v.z * v.z).sqrt()))
    }

    /// Solid-angle density of `sample_direction` for the world direction d.
    #[inline]
    pub fn pdf_direction(&self, d: Vec3) -> f32 {
        let Some(dist) = &self.distribution else { return 0.0 };
        match self.sampling_coordinates(d) {
            Some((p, sin_t)) if sin_t > 0.0 => (dist.pdf(p) / (2.0 * PI * PI * sin_t)) as f32,
            _ => 0.0,
        }
    }

    /// ∫ L dω over the sphere per channel.
    pub fn integral(&self) -> Vec3 {
        self.integral
    }

    pub fn power(&self, scene_radius: f32) -> Vec3 {
        self.integral * (std::f32::consts::PI * scene_radius * scene_radius)
    }

    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }
}
impl Emission for EnvmapLight {
    fn is_environment(&self) -> bool {
        true
    }
    #[inline]
    fn sample(&self, _ctx: &LightContext, x: Vec3, u: Vec2, _u_choice: f32) -> Option<LightSample> {
        EnvmapLight::sample(self, x, u)
    }
    #[inline]
    fn pdf_direction(&self, d: Vec3) -> f32 {
        EnvmapLight::pdf_direction(self, d)
    }
    #[inline]
    fn eval_direction(&self, d: Vec3) -> Vec3 {
        self.eval(d)
    }
    fn power(&self, _ctx: &LightContext, scene_radius: f32) -> Vec3 {
        EnvmapLight::power(self, scene_radius)
    }
    fn samples_rays(&self) -> bool {
        true
    }
    #[inline]
    fn sample_ray(&self, _ctx: &LightContext, sphere: &BoundingSphere, u_pos: Vec2, _u_choice: f32, u_dir: Vec2) -> Option<RaySample> {
        EnvmapLight::sample_ray(self, sphere, u_pos, u_dir)
    }
}

/// The `envmap` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<EnvmapLight>> {
    if let Some(p) = props.get("bitmap") {
        return Err(p.loc.err("envmap's \"bitmap\" is a Bitmap object given from Python or C++; in a scene file use \"filename\""));
    }
    let to_world = props.transform("to_world")?.unwrap_or_default();
    let (_filename, image) = cx.load_image(props, false)?;
    let scale = props.float("scale", 1.0)?;
    let mis_compensation = props.bool("mis_compensation", false)?;
    Ok(EnvmapLight::with_options(&image, scale, &to_world, mis_compensation).map_err(|m| Unevaluable::new(format!("envmap emitter: {m}"))))
}

#[cfg(test)]
mod tests {
    //! `scale` and `mis_compensation`. Mitsuba numbers: Mitsuba 3.9.1 scalar_rgb,
    //! `envmap.pdf_direction` for the same 64 × 32 image, scale 1.5 and to_world.
    use super::*;
    use crate::image::{write_image, WriteOptions};
    use crate::mc::chi2::{chi_square, sidak_alpha};
    use crate::mc::estimate::EstimateN;
    use crate::mc::rng::Pcg32;
    use crate::render::strategy::Strategy;
    use crate::render::{probe, World};
    use crate::scene::registry::Emitter;

    /// Chi-square tests in this module (Šidák).
    const CHI2_TESTS: usize = 1;

    /// The 64 × 32 sky of render/light/tests.rs: a gradient and a sun of peak 400 at texel
    /// (40.3, 9.6); its mean luminance (3.06) is exceeded by 3.5 % of the texels only.
    fn sky(x: usize, y: usize) -> [f32; 3] {
        let (u, v) = ((x as f64 + 0.5) / 64.0, (y as f64 + 0.5) / 32.0);
        let s = 400.0 * (-((x as f64 - 40.3).powi(2) + (y as f64 - 9.6).powi(2)) / (2.0 * 1.5 * 1.5)).exp();
        [0.2 + 0.8 * v + s, 0.3 + 0.5 * u + 0.9 * s, 0.5 + 0.25 * (TAU * u).sin() + 0.7 * s].map(|c| c as f32)
    }

    fn sky_image() -> Image {
        Image::rgb(64, 32, (0..32).flat_map(|y| (0..64).flat_map(move |x| sky(x, y))).collect()).unwrap()
    }

    /// Rz(30°)·Rx(90°), as the Mitsuba runs.
    fn to_world() -> Transform {
        Transform::rotate(Vec3::Z, 30.0).unwrap().compose(&Transform::rotate(Vec3::X, 90.0).unwrap())
    }

    fn random_dir(rng: &mut Pcg32) -> Vec3 {
        let z = 2.0 * rng.next_f32() - 1.0;
        let phi = TAU as f32 * rng.next_f32();
        let r = (1.0 - z * z).max(0.0).sqrt();
        Vec3::new(r * phi.cos(), r * phi.sin(), z)
    }

    #[test]
    fn envmap_scale_scales_the_image_only() {
        let img = sky_image();
        let one = EnvmapLight::new(&img, 1.0, &to_world()).unwrap();
        let k = 3.7f32;
        let scaled = EnvmapLight::new(&img, k, &to_world()).unwrap();
        let mut rng = Pcg32::new(4, 2);
        for _ in 0..2000 {
            let d = random_dir(&mut rng);
            let (a, b) = (one.eval(d), scaled.eval(d));
            assert!((b - k * a).abs().max_element() <= 1e-6 * (k * a).abs().max_element(), "{d}: {b} vs {k}·{a}");
            // the importance map ignores the scale
            assert_eq!(one.pdf_direction(d), scaled.pdf_direction(d));
        }
        assert!((scaled.integral() - k * one.integral()).abs().max_element() <= 1e-5 * scaled.integral().max_element());
    }

    /// Mitsuba's pdf_direction, mis_compensation = true: eight directions at the edge of the
    /// support (small non-zero pdf) and the eight nearest the sun where it is 0.
    const MITSUBA_PDF: [([f32; 3], f64); 16] = [
        ([-0.6622635, -0.5280986, 0.531525], 6.179543561302125e-05),
        ([-0.53310305, -0.84400785, 0.05875273], 9.765865979716182e-05),
        ([-0.66898924, -0.53582996, 0.5151113], 0.00010246277088299394),
        ([-0.5867126, -0.5382247, 0.60504746], 0.00018466771871317178),
        ([-0.6712408, -0.5776769, 0.46446228], 0.000280275329714641),
        ([-0.6236474, -0.52621824, 0.57806426], 0.00036036677192896605),
        ([-0.009734834, -0.4939135, 0.8694565], 0.00036456016823649406),
        ([-0.6618029, -0.57726216, 0.47831506], 0.0005219391314312816),
        ([-0.5391232, -0.5010459, 0.67697805], 0.0),
        ([-0.5178107, -0.48585114, 0.70414543], 0.0),
        ([-0.5818635, -0.5302286, 0.61667854], 0.0),
        ([0.14654846, -0.7397759, 0.65670025], 0.0),
        ([0.12687989, -0.68390083, 0.71845746], 0.0),
        ([0.01238947, -0.5517093, 0.8339445], 0.0),
        ([0.079788886, -0.6070112, 0.79067767], 0.0),
        ([-0.57644385, -0.5013602, 0.6452522], 0.0),
    ];

    #[test]
    fn envmap_mis_compensation_density_chi2_and_support() {
        let img = sky_image();
        let env = EnvmapLight::with_options(&img, 1.5, &to_world(), true).unwrap();
        // the support is Mitsuba's: both warp the corner weights max(0, Y − Ȳ)·sin θ of each
        // cell (Mitsuba bilinearly, here as their mean), so a cell is empty iff its four
        // corners are
        for (d, p) in MITSUBA_PDF {
            let ours = env.pdf_direction(Vec3::from(d));
            assert_eq!(ours > 0.0, p > 0.0, "{d:?}: pdf {ours} vs Mitsuba {p}");
        }
        // expected cell masses from the formula of the header, written out independently
        let (w, h) = (64usize, 32usize);
        let y: Vec<f64> =
            (0..h).flat_map(|j| (0..w).map(move |i| (i, j))).map(|(i, j)| sky(i, j)).map(|t| Vec3::from(t).dot(LUMINANCE.as_vec3()) as f64).collect();
        let mean = y.iter().sum::<f64>() / y.len() as f64;
        assert!((mean - 3.0609418810199713).abs() < 1e-5, "Ȳ = {mean}"); // numpy on Mitsuba's input
        let dt = PI / (h - 1) as f64;
        let mut mass = vec![0.0; w * (h - 1)];
        for j in 0..h - 1 {
            for i in 0..w {
                let c: f64 = [(i, j), ((i + 1) % w, j), (i, j + 1), ((i + 1) % w, j + 1)].iter().map(|&(a, b)| (y[b * w + a] - mean).max(0.0)).sum();
                mass[j * w + i] = c * ((j as f64 * dt).cos() - ((j + 1) as f64 * dt).cos());
            }
        }
        let total: f64 = mass.iter().sum();
        let n = 400_000;
        let expected: Vec<f64> = mass.iter().map(|m| m / total * n as f64).collect();
        let empty = expected.iter().filter(|&&e| e == 0.0).count();
        assert!(empty > (w * (h - 1)) * 9 / 10, "only {empty} empty cells: compensation inactive?");
        let mut counts = vec![0.0; w * (h - 1)];
        let mut rng = Pcg32::new(8, 3);
        let mut mismatched = 0;
        for _ in 0..n {
            let (d, l, p) = env.sample_direction(Vec2::new(rng.next_f32(), rng.next_f32())).unwrap();
            assert!((l - env.eval(d)).abs().max_element() <= 1e-4 * l.max_element(), "{d}: {l} vs {}", env.eval(d));
            let (q, sin_t) = env.sampling_coordinates(d).unwrap();
            let (i, j) = (((q.x * w as f64) as usize).min(w - 1), ((q.y * (h - 1) as f64) as usize).min(h - 2));
            counts[j * w + i] += 1.0;
            // the sample's density is its cell's mass over the cell's measure (a direction
            // on a cell boundary may round into the neighbour)
            let want = mass[j * w + i] / total * (w * (h - 1)) as f64 / (2.0 * PI * PI * sin_t);
            if (p as f64 - want).abs() > 1e-3 * want {
                mismatched += 1;
            }
        }
        assert!(mismatched < n / 1000, "{mismatched} samples' pdf differ from their cell's density");
        let r = chi_square(&counts, &expected, 5.0);
        eprintln!("chi2 envmap with mis_compensation (64 × 31 importance cells, {} in the support): {r}", w * (h - 1) - empty);
        assert!(r.passes(sidak_alpha(0.01, CHI2_TESTS)), "{r}");
        // pdf_direction is this density: ∫ pdf dω = Σ_cells pdf(centre)·2π² sin θ_c ΔuΔv = 1
        let mut s = 0.0;
        for j in 0..h - 1 {
            for i in 0..w {
                let uv = DVec2::new((i as f64 + 0.5) / w as f64 + 0.5 / w as f64, (j as f64 + 0.5) / (h - 1) as f64);
                let d = to_world().vector(EnvmapLight::uv_to_direction(uv).as_vec3());
                let (_, sin_t) = env.sampling_coordinates(d).unwrap();
                let p = env.pdf_direction(d) as f64;
                let want = mass[j * w + i] / total * (w * (h - 1)) as f64 / (2.0 * PI * PI * sin_t);
                assert!((p - want).abs() <= 1e-4 * want.max(1e-6), "cell ({i}, {j}): pdf {p} vs {want}");
                s += p * 2.0 * PI * PI * sin_t / (w * (h - 1)) as f64;
            }
        }
        assert!((s - 1.0).abs() < 1e-5, "∫ pdf = {s}");
    }

    #[test]
    fn envmap_mis_compensation_off_for_a_nearly_constant_map() {
        // Ȳ − min Y ≤ 1 % of Ȳ: Mitsuba disables the offset, so the density is the plain one
        let img = Image::rgb(8, 4, (0..32).flat_map(|i| [1.0 + 0.004 * (i % 5) as f32; 3]).collect()).unwrap();
        let (a, b) = (EnvmapLight::new(&img, 1.0, &Transform::default()).unwrap(), EnvmapLight::with_options(&img, 1.0, &Transform::default(), true).unwrap());
        let mut rng = Pcg32::new(1, 7);
        for _ in 0..500 {
            let d = random_dir(&mut rng);
            assert_eq!(a.pdf_direction(d), b.pdf_direction(d));
        }
        // 3 % below the mean: on
        let img = Image::rgb(8, 4, (0..32).flat_map(|i| [if i == 5 { 0.1 } else { 1.0 }; 3]).collect()).unwrap();
        let b = EnvmapLight::with_options(&img, 1.0, &Transform::default(), true).unwrap();
        assert!(b.distribution.is_some());
        let c = EnvmapLight::new(&img, 1.0, &Transform::default()).unwrap();
        assert!((0..200).any(|_| {
            let d = random_dir(&mut rng);
            b.pdf_direction(d) != c.pdf_direction(d)
        }));
    }

    #[test]
    fn envmap_mis_compensation_keeps_the_mis_expectation() {
        // E = ∫_{H²} L cos θ dω by quadrature of eval; MIS (light + cosine samples) and the
        // BSDF strategy must give it with compensation on; light sampling alone loses the
        // sky below the mean, as in Mitsuba (it is meant to be combined by MIS)
        let dir = std::env::temp_dir().join(format!("montelux-envmap-mis-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        write_image(&dir.join("sky.pfm"), &sky_image(), &WriteOptions::default()).unwrap();
        let xml = |comp: bool| {
            format!(
                r#"<scene version="3.0.0"><emitter type="envmap"><string name="filename" value="sky.pfm"/><float name="scale" value="1.5"/><boolean name="mis_compensation" value="{comp}"/>
                <transform name="to_world"><rotate x="1" angle="90"/><rotate z="1" angle="30"/></transform></emitter></scene>"#
            )
        };
        let load = |comp: bool| World::new(&crate::scene::load_string(&xml(comp), &dir, &[]).unwrap()).unwrap();
        let (on, off) = (load(true), load(false));
        let _ = std::fs::remove_dir_all(&dir);
        let Emitter::Envmap(env) = &on.lights[0] else { panic!() };
        for normal in [Vec3::Z, Vec3::NEG_Y] {
            let frame = crate::geometry::frame::Frame::from_normal(normal);
            let (nt, np) = (512, 1024);
            let mut q = DVec3::ZERO;
            for i in 0..nt {
                let th = (i as f64 + 0.5) / nt as f64 * std::f64::consts::FRAC_PI_2;
                for j in 0..np {
                    let ph = (j as f64 + 0.5) / np as f64 * TAU;
                    let d = frame.to_world(DVec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()).as_vec3());
                    q += env.eval(d).as_dvec3() * th.sin() * th.cos();
                }
            }
            let expected = q * (std::f64::consts::FRAC_PI_2 / nt as f64) * (TAU / np as f64);
            let z =
                |e: &EstimateN<3>| (0..3).map(|c| (e.mean()[c] - expected[c]) / e.std_error()[c]).fold(0.0f64, |a, b| if b.abs() > a.abs() { b } else { a });
            for (w, what) in [(&on, "compensated"), (&off, "plain")] {
                for s in [Strategy::Mis, Strategy::HemisphereCosine] {
                    let e = probe::irradiance(w, Vec3::ZERO, normal, 200_000, s, 11).unwrap();
                    eprintln!("{what} {} n = {normal}: {:?} ± {:?} vs {expected} (z {:.2})", s.name(), e.mean(), e.std_error(), z(&e));
                    assert!(z(&e).abs() < 4.5, "{what} {} n = {normal}: z = {:.2}", s.name(), z(&e));
                }
            }
            let e = probe::irradiance(&on, Vec3::ZERO, normal, 50_000, Strategy::Light, 12).unwrap();
            assert!(z(&e) < -6.0, "light sampling alone should miss the sky below the mean: z = {:.2}", z(&e));
        }
    }

    #[test]
    fn envmap_bitmap_and_bad_options_are_refused() {
        let dir = std::env::temp_dir().join(format!("montelux-envmap-opt-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        write_image(&dir.join("sky.pfm"), &sky_image(), &WriteOptions::default()).unwrap();
        for (body, want) in [
            (r#"<string name="bitmap" value="x"/>"#, "bitmap"),
            (r#"<string name="mis_compensation" value="yes"/>"#, "mis_compensation"),
            (r#"<float name="filter_type" value="1"/>"#, "filter_type"),
        ] {
            let xml = format!(r#"<scene version="3.0.0"><emitter type="envmap"><string name="filename" value="sky.pfm"/>{body}</emitter></scene>"#);
            let err = crate::scene::load_string(&xml, &dir, &[]).map(|_| ()).unwrap_err().to_string();
            assert!(err.contains(want) && err.contains(":1"), "{err}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
