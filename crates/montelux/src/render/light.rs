//! Emitters as the renderer samples them. From a reference point x, `sample` returns a
//! direction ω towards the light with the radiance arriving along it and the solid-angle
//! density of ω (the area form's pdf_A converted by |x − y|²/|cos θ_y|, or a visible-cap
//! density for spheres, see geometry::shape); point lights are Dirac: ω is fixed, the
//! "radiance" returned is the irradiance I/r² and pdf = 1.
//!
//! area: L on the emitting (front) side of its shape; point: intensity I (W/sr);
//! constant: the same L from every direction, sampled uniformly on the sphere (pdf 1/4π).

use glam::Vec3;

use crate::geometry::Shape;
use crate::mc::warp;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// Shape `shape` emits `radiance` from its front side (the side of its normal, or of the
    /// opposite when `flip`).
    Area { shape: u32, radiance: Vec3, flip: bool },
    Point { position: Vec3, intensity: Vec3 },
    Constant { radiance: Vec3 },
}

/// A direction towards a light from a reference point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit direction from the reference point to the light.
    pub wi: Vec3,
    /// The point on the light (for shadow rays); unused when `infinite`.
    pub p: Vec3,
    /// Radiance arriving along −wi (for a point light: the irradiance I/r²).
    pub radiance: Vec3,
    /// Solid-angle density of wi (1 for Dirac lights).
    pub pdf: f32,
    pub delta: bool,
    /// At infinite distance (environment): the shadow ray has no end.
    pub infinite: bool,
}

impl Light {
    pub fn kind(&self) -> &'static str {
        match self {
            Light::Area { .. } => "area",
            Light::Point { .. } => "point",
            Light::Constant { .. } => "constant",
        }
    }

    pub fn is_delta(&self) -> bool {
        matches!(self, Light::Point { .. })
    }

    /// Emitted radiance leaving an area light's surface with normal n in direction w.
    #[inline]
    pub fn area_radiance(radiance: Vec3, flip: bool, n: Vec3, w: Vec3) -> Vec3 {
        let cos = n.dot(w);
        if (cos > 0.0) != flip && cos != 0.0 {
            radiance
        } else {
            Vec3::ZERO
        }
    }

    /// A direction towards the light from x; `u` two uniforms, `u_choice` one more (which
    /// triangle of a mesh).
    #[inline]
    pub fn sample(&self, shapes: &[Shape], x: Vec3, u: glam::Vec2, u_choice: f32) -> Option<LightSample> {
        match *self {
            Light::Area { shape, radiance, flip } => {
                let s = shapes[shape as usize].sample_solid_angle(x, u, u_choice)?;
                let d = s.p - x;
                let dist = d.length();
                if !(dist > 0.0) {
                    return None;
                }
                let wi = d / dist;
                let le = Self::area_radiance(radiance, flip, s.n, -wi);
                if le == Vec3::ZERO {
                    return None;
                }
                Some(LightSample { wi, p: s.p, radiance: le, pdf: s.pdf_sa, delta: false, infinite: false })
            }
            Light::Point { position, intensity } => {
                let d = position - x;
                let r2 = d.length_squared();
                if !(r2 > 0.0) {
                    return None;
                }
                Some(LightSample { wi: d / r2.sqrt(), p: position, radiance: intensity / r2, pdf: 1.0, delta: true, infinite: false })
            }
            Light::Constant { radiance } => {
                let wi = warp::uniform_sphere(u.as_dvec2()).as_vec3();
                Some(LightSample { wi, p: x, radiance, pdf: 0.25 * std::f32::consts::FRAC_1_PI, delta: false, infinite: true })
            }
        }
    }

    /// Solid-angle density of `sample` producing the direction towards point p (normal n)
    /// of this light, or direction `w` for infinite lights. 0 for Dirac lights.
    #[inline]
    pub fn pdf(&self, shapes: &[Shape], x: Vec3, p: Vec3, n: Vec3) -> f32 {
        match *self {
            Light::Area { shape, .. } => shapes[shape as usize].pdf_solid_angle(x, p, n),
            Light::Point { .. } => 0.0,
            Light::Constant { .. } => 0.25 * std::f32::consts::FRAC_1_PI,
        }
    }

    /// Total emitted power Φ (W), for choosing lights in proportion to it.
    pub fn power(&self, shapes: &[Shape], scene_radius: f32) -> Vec3 {
        match *self {
            Light::Area { shape, radiance, .. } => radiance * (std::f32::consts::PI * shapes[shape as usize].area()),
            Light::Point { intensity, .. } => intensity * (4.0 * std::f32::consts::PI),
            Light::Constant { radiance } => radiance * (std::f32::consts::PI * std::f32::consts::PI * 4.0 * scene_radius * scene_radius),
        }
    }
}
