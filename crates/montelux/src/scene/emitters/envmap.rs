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
//! Power: Φ = π r² ∫ L dω, ∫ L dω ≈ 2π² Σ_cells (mean RGB of the corners)·(mean sin θ)·ΔuΔv.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `filename` | string | required | the image (EXR, HDR, PFM, PNG, …) |
//! | `scale` | float | 1 | a factor on the radiance |
//! | `to_world` | transform | identity | its orientation |

use std::f64::consts::{PI, TAU};

use glam::{DVec2, DVec3, Mat4, Vec2, Vec3};

use super::types::{Emission, LightContext, LightSample};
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
}

/// The `envmap` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<EnvmapLight>> {
    let to_world = props.transform("to_world")?.unwrap_or_default();
    let (_filename, image) = cx.load_image(props, false)?;
    let scale = props.float("scale", 1.0)?;
    Ok(EnvmapLight::new(&image, scale, &to_world).map_err(|m| Unevaluable::new(format!("envmap emitter: {m}"))))
}
