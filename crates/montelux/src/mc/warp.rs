//! Warps of the unit square u ∈ [0,1)² onto common domains, each with its pdf and inverse
//! (`name`, `name_pdf`, `name_invert`). Directions have z "up"; θ is the angle to +z.
//!
//! | warp | map | pdf (measure) |
//! |---|---|---|
//! | `uniform_disk` | Shirley–Chiu concentric: a = 2u−1, r = a₀, φ = π/4·a₁/a₀ (or swapped) | 1/π (area) |
//! | `uniform_hemisphere` | z = u₀, φ = 2πu₁ | 1/(2π) (solid angle) |
//! | `cosine_hemisphere` | concentric disk lifted by z = √(1 − x² − y²) (Malley) | cos θ/π |
//! | `uniform_sphere` | z = 1 − 2u₀, φ = 2πu₁ | 1/(4π) |
//! | `uniform_cone` | cos θ = 1 − u₀(1 − cos θ_max), φ = 2πu₁ | 1/(2π(1 − cos θ_max)) |
//! | `power_cosine` | cos θ = u₀^{1/(n+1)}, φ = 2πu₁ | (n+1)/(2π)·cosⁿθ |
//! | `uniform_triangle` | Heitz 2019: u₀<u₁ ⇒ b₀=u₀/2, b₁=u₁−b₀; else b₁=u₁/2, b₀=u₀−b₁ | 2 (barycentric area) |
//! | `triangle_point` | p = b₀a + b₁b + (1−b₀−b₁)c | 1/area |
//!
//! Every map is a bijection from the square (up to a null set) onto its support, so
//! pdf = 1/|Jacobian|; pdfs are exactly 0 outside the support. The cone and power-cosine
//! free functions take their parameter unchecked (documented range); [`Cone`] and
//! [`PowerCosine`] are the validated forms for user input.

use std::f64::consts::{FRAC_1_PI, FRAC_PI_2, FRAC_PI_4, PI, TAU};

use glam::{DVec2, DVec3};

use super::error::{McError, McResult};

/// The largest f64 below 1.
pub const ONE_MINUS_EPSILON: f64 = 1.0 - f64::EPSILON / 2.0;

#[inline]
fn safe_sqrt(x: f64) -> f64 {
    x.max(0.0).sqrt()
}

/// φ of (x, y) in [0, 2π).
#[inline]
fn azimuth(x: f64, y: f64) -> f64 {
    let phi = y.atan2(x);
    if phi < 0.0 {
        (phi + TAU).min(TAU * ONE_MINUS_EPSILON)
    } else {
        phi
    }
}

/// u₁ = φ/(2π) of a direction, in [0, 1).
#[inline]
fn invert_azimuth(x: f64, y: f64) -> f64 {
    (azimuth(x, y) / TAU).min(ONE_MINUS_EPSILON)
}

#[inline]
fn from_spherical(cos_theta: f64, sin_theta: f64, u1: f64) -> DVec3 {
    let phi = TAU * u1;
    DVec3::new(sin_theta * phi.cos(), sin_theta * phi.sin(), cos_theta)
}

// ---- disk ------------------------------------------------------------------------------

/// Concentric map (Shirley & Chiu 1997) of the square onto the unit disk; area preserving
/// up to the constant π, low distortion.
pub fn uniform_disk(u: DVec2) -> DVec2 {
    let a = 2.0 * u - DVec2::ONE;
    if a.x == 0.0 && a.y == 0.0 {
        return DVec2::ZERO;
    }
    let (r, phi) = if a.x.abs() > a.y.abs() { (a.x, FRAC_PI_4 * (a.y / a.x)) } else { (a.y, FRAC_PI_2 - FRAC_PI_4 * (a.x / a.y)) };
    DVec2::new(r * phi.cos(), r * phi.sin())
}

/// 1/π inside the closed unit disk, 0 outside (area measure).
pub fn uniform_disk_pdf(p: DVec2) -> f64 {
    if p.length_squared() <= 1.0 {
        FRAC_1_PI
    } else {
        0.0
    }
}

/// Inverse of [`uniform_disk`]: the u that maps to `p` (p inside the unit disk).
pub fn uniform_disk_invert(p: DVec2) -> DVec2 {
    let r = p.length();
    if r == 0.0 {
        return DVec2::splat(0.5);
    }
    // Angle in [−π/4, 7π/4): four wedges, one per side of the square.
    let mut theta = p.y.atan2(p.x);
    if theta < -FRAC_PI_4 {
        theta += TAU;
    }
    let k = 4.0 / PI;
    let a = if theta < FRAC_PI_4 {
        DVec2::new(r, r * theta * k)
    } else if theta < 3.0 * FRAC_PI_4 {
        DVec2::new(r * (FRAC_PI_2 - theta) * k, r)
    } else if theta < 5.0 * FRAC_PI_4 {
        let t = theta - PI;
        DVec2::new(-r, -r * t * k)
    } else {
        let t = theta - PI;
        DVec2::new(-r * (FRAC_PI_2 - t) * k, -r)
    };
    ((a + DVec2::ONE) * 0.5).clamp(DVec2::ZERO, DVec2::splat(ONE_MINUS_EPSILON))
}

// ---- hemisphere, sphere ----------------------------------------------------------------

/// Uniform direction on the upper hemisphere (z ≥ 0).
pub fn uniform_hemisphere(u: DVec2) -> DVec3 {
    let z = u.x;
    from_spherical(z, safe_sqrt(1.0 - z * z), u.y)
}

/// 1/(2π) for z ≥ 0, else 0 (solid angle).
pub fn uniform_hemisphere_pdf(w: DVec3) -> f64 {
    if w.z >= 0.0 {
        0.5 * FRAC_1_PI
    } else {
        0.0
    }
}

/// Inverse of [`uniform_hemisphere`].
pub fn uniform_hemisphere_invert(w: DVec3) -> DVec2 {
    DVec2::new(w.z.clamp(0.0, ONE_MINUS_EPSILON), invert_azimuth(w.x, w.y))
}

/// Cosine-weighted direction on the upper hemisphere: a concentric disk point lifted
/// vertically onto the hemisphere (Malley's method).
pub fn cosine_hemisphere(u: DVec2) -> DVec3 {
    let d = uniform_disk(u);
    DVec3::new(d.x, d.y, safe_sqrt(1.0 - d.length_squared()))
}

/// cos θ/π for z ≥ 0, else 0 (solid angle).
pub fn cosine_hemisphere_pdf(w: DVec3) -> f64 {
    if w.z >= 0.0 {
        w.z * FRAC_1_PI
    } else {
        0.0
    }
}

/// Inverse of [`cosine_hemisphere`]: project onto the disk and invert the concentric map.
pub fn cosine_hemisphere_invert(w: DVec3) -> DVec2 {
    uniform_disk_invert(DVec2::new(w.x, w.y))
}

/// Uniform direction on the unit sphere.
pub fn uniform_sphere(u: DVec2) -> DVec3 {
    let z = 1.0 - 2.0 * u.x;
    from_spherical(z, safe_sqrt(1.0 - z * z), u.y)
}

/// 1/(4π) everywhere (solid angle).
pub fn uniform_sphere_pdf(_w: DVec3) -> f64 {
    0.25 * FRAC_1_PI
}

/// Inverse of [`uniform_sphere`].
pub fn uniform_sphere_invert(w: DVec3) -> DVec2 {
    DVec2::new(((1.0 - w.z) * 0.5).clamp(0.0, ONE_MINUS_EPSILON), invert_azimuth(w.x, w.y))
}

// ---- cone ------------------------------------------------------------------------------

/// Uniform direction in the spherical cap {cos θ ≥ cos_theta_max} around +z;
/// `cos_theta_max` ∈ [−1, 1) (validate with [`Cone::new`]).
pub fn uniform_cone(u: DVec2, cos_theta_max: f64) -> DVec3 {
    let c = cos_theta_max.clamp(-1.0, 1.0);
    // t = 1 − cos θ; sin θ = √(t(2 − t)) is accurate for narrow cones.
    let t = u.x * (1.0 - c);
    from_spherical((1.0 - t).max(c), safe_sqrt(t * (2.0 - t)), u.y)
}

/// 1/(2π(1 − cos θ_max)) inside the cap, 0 outside (and 0 for an invalid cos_theta_max).
pub fn uniform_cone_pdf(w: DVec3, cos_theta_max: f64) -> f64 {
    if !(-1.0..1.0).contains(&cos_theta_max) || w.z < cos_theta_max {
        return 0.0;
    }
    1.0 / (TAU * (1.0 - cos_theta_max))
}

/// Inverse of [`uniform_cone`].
pub fn uniform_cone_invert(w: DVec3, cos_theta_max: f64) -> DVec2 {
    let c = cos_theta_max.clamp(-1.0, 1.0);
    // 1 − z computed as (x² + y²)/(1 + z) near the pole to keep precision.
    let t = if w.z > 0.0 { (w.x * w.x + w.y * w.y) / (1.0 + w.z) } else { 1.0 - w.z };
    let u0 = if c < 1.0 { t / (1.0 - c) } else { 0.0 };
    DVec2::new(u0.clamp(0.0, ONE_MINUS_EPSILON), invert_azimuth(w.x, w.y))
}

/// Validated uniform cone (spherical cap) sampler.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    cos_theta_max: f64,
}

impl Cone {
    /// A cap around +z of half-angle θ_max; `cos_theta_max` must lie in [−1, 1).
    pub fn new(cos_theta_max: f64) -> McResult<Cone> {
        if !(-1.0..1.0).contains(&cos_theta_max) {
            return Err(McError::param("cos_theta_max", format!("must lie in [-1, 1) (a cap of positive solid angle), got {cos_theta_max}")));
        }
        Ok(Cone { cos_theta_max })
    }
    pub fn cos_theta_max(&self) -> f64 {
        self.cos_theta_max
    }
    pub fn sample(&self, u: DVec2) -> DVec3 {
        uniform_cone(u, self.cos_theta_max)
    }
    pub fn pdf(&self, w: DVec3) -> f64 {
        uniform_cone_pdf(w, self.cos_theta_max)
    }
    pub fn invert(&self, w: DVec3) -> DVec2 {
        uniform_cone_invert(w, self.cos_theta_max)
    }
}

// ---- power cosine ----------------------------------------------------------------------

/// Direction from the lobe ∝ cosⁿθ about +z (upper hemisphere); `exponent` n ≥ 0 finite
/// (validate with [`PowerCosine::new`]).
pub fn power_cosine(u: DVec2, exponent: f64) -> DVec3 {
    let n = exponent.max(0.0);
    let z = u.x.powf(1.0 / (n + 1.0));
    from_spherical(z, safe_sqrt(1.0 - z * z), u.y)
}

/// (n+1)/(2π)·cosⁿθ for z ≥ 0, else 0 (solid angle).
pub fn power_cosine_pdf(w: DVec3, exponent: f64) -> f64 {
    if !(exponent >= 0.0 && exponent.is_finite()) || w.z < 0.0 {
        return 0.0;
    }
    (exponent + 1.0) / TAU * w.z.min(1.0).powf(exponent)
}

/// Inverse of [`power_cosine`]: u₀ = cos^{n+1}θ.
pub fn power_cosine_invert(w: DVec3, exponent: f64) -> DVec2 {
    let n = exponent.max(0.0);
    DVec2::new(w.z.clamp(0.0, 1.0).powf(n + 1.0).min(ONE_MINUS_EPSILON), invert_azimuth(w.x, w.y))
}

/// Validated power-cosine lobe sampler.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PowerCosine {
    exponent: f64,
}

impl PowerCosine {
    /// The lobe cosⁿθ; `exponent` must be finite and ≥ 0.
    pub fn new(exponent: f64) -> McResult<PowerCosine> {
        if !(exponent >= 0.0 && exponent.is_finite()) {
            return Err(McError::param("exponent", format!("must be finite and ≥ 0, got {exponent}")));
        }
        Ok(PowerCosine { exponent })
    }
    pub fn exponent(&self) -> f64 {
        self.exponent
    }
    pub fn sample(&self, u: DVec2) -> DVec3 {
        power_cosine(u, self.exponent)
    }
    pub fn pdf(&self, w: DVec3) -> f64 {
        power_cosine_pdf(w, self.exponent)
    }
    pub fn invert(&self, w: DVec3) -> DVec2 {
        power_cosine_invert(w, self.exponent)
    }
}

// ---- triangle --------------------------------------------------------------------------

/// Uniform barycentrics (b₀, b₁) (b₂ = 1 − b₀ − b₁) by Heitz's low-distortion map (2019):
/// it folds the square along its diagonal, Jacobian 1/2 everywhere.
pub fn uniform_triangle(u: DVec2) -> DVec2 {
    if u.x < u.y {
        let b0 = 0.5 * u.x;
        DVec2::new(b0, u.y - b0)
    } else {
        let b1 = 0.5 * u.y;
        DVec2::new(u.x - b1, b1)
    }
}

/// 2 inside the triangle b₀, b₁ ≥ 0, b₀ + b₁ ≤ 1 (barycentric area measure), else 0.
pub fn uniform_triangle_pdf(b: DVec2) -> f64 {
    if b.x >= 0.0 && b.y >= 0.0 && b.x + b.y <= 1.0 {
        2.0
    } else {
        0.0
    }
}

/// Inverse of [`uniform_triangle`]: b₁ > b₀ came from u₀ < u₁.
pub fn uniform_triangle_invert(b: DVec2) -> DVec2 {
    let u = if b.y > b.x { DVec2::new(2.0 * b.x, b.y + b.x) } else { DVec2::new(b.x + b.y, 2.0 * b.y) };
    u.clamp(DVec2::ZERO, DVec2::splat(ONE_MINUS_EPSILON))
}

/// Area of the triangle (a, b, c).
pub fn triangle_area(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    0.5 * (b - a).cross(c - a).length()
}

/// Uniform point on the triangle (a, b, c): b₀a + b₁b + b₂c with (b₀, b₁) = uniform_triangle(u).
pub fn triangle_point(u: DVec2, a: DVec3, b: DVec3, c: DVec3) -> DVec3 {
    let w = uniform_triangle(u);
    w.x * a + w.y * b + (1.0 - w.x - w.y) * c
}

/// 1/area (area measure on the triangle); 0 for a degenerate triangle.
pub fn triangle_point_pdf(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let area = triangle_area(a, b, c);
    if area > 0.0 && area.is_finite() {
        1.0 / area
    } else {
        0.0
    }
}

/// Barycentrics (b₀, b₁) of the projection of `p` onto the plane of (a, b, c)
/// (p = b₀a + b₁b + b₂c); (NaN, NaN) for a degenerate triangle.
pub fn triangle_barycentrics(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> DVec2 {
    // Solve p − c = b₀(a − c) + b₁(b − c) in the least-squares sense.
    let (e0, e1, d) = (a - c, b - c, p - c);
    let (m00, m01, m11) = (e0.dot(e0), e0.dot(e1), e1.dot(e1));
    let (r0, r1) = (e0.dot(d), e1.dot(d));
    let det = m00 * m11 - m01 * m01;
    if !(det > 0.0) {
        return DVec2::splat(f64::NAN);
    }
    DVec2::new((m11 * r0 - m01 * r1) / det, (m00 * r1 - m01 * r0) / det)
}

/// Inverse of [`triangle_point`].
pub fn triangle_point_invert(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> DVec2 {
    uniform_triangle_invert(triangle_barycentrics(p, a, b, c))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::chi2::{
        battery_alpha, pdf_integral_sphere, pdf_integral_square, test_sphere_sampler, test_sphere_sampler_range, test_square_sampler, Chi2Result,
    };
    use crate::mc::rng::Pcg32;

    const N: usize = 1_000_000;

    fn assert_pass(name: &str, r: &Chi2Result) {
        eprintln!("chi2 {name}: {r}");
        assert!(r.passes(battery_alpha()), "{name}: {r}");
    }

    fn random_u(count: usize, seed: u64) -> Vec<DVec2> {
        let mut rng = Pcg32::new(seed, 11);
        let mut v: Vec<DVec2> = (0..count).map(|_| DVec2::new(rng.next_f64(), rng.next_f64())).collect();
        v.extend([DVec2::ZERO, DVec2::new(0.0, 0.5), DVec2::new(0.5, 0.0), DVec2::new(0.25, 0.75), DVec2::new(0.9, 0.1)]);
        v
    }

    /// |a − b| on the circle for the azimuth coordinate, plain for the other.
    fn u_close(a: DVec2, b: DVec2, tol: f64) -> bool {
        let dy = (a.y - b.y).abs();
        (a.x - b.x).abs() < tol && dy.min(1.0 - dy) < tol
    }

    // Polar chart of the disk: (r, φ) ∈ [0,1]×[0,2π) with density p(r cos φ, r sin φ)·r,
    // so the support boundary r = 1 lies on a cell edge.
    fn disk_chart(p: DVec2) -> DVec2 {
        DVec2::new(p.length(), azimuth(p.x, p.y))
    }
    fn disk_chart_pdf(pdf: impl Fn(DVec2) -> f64) -> impl Fn(DVec2) -> f64 {
        move |q: DVec2| pdf(DVec2::new(q.x * q.y.cos(), q.x * q.y.sin())) * q.x
    }
    const DISK_CHART: [(f64, f64); 2] = [(0.0, 1.0), (0.0, TAU)];

    // Chart of the triangle b₀, b₁ ≥ 0, b₀ + b₁ ≤ 1: (s, t) = (b₀ + b₁, b₀/(b₀ + b₁)) ∈ [0,1]²,
    // b = (s t, s(1 − t)), Jacobian s: the hypotenuse becomes the cell edge s = 1.
    fn tri_chart(b: DVec2) -> DVec2 {
        let s = b.x + b.y;
        DVec2::new(s, if s > 0.0 { b.x / s } else { 0.5 })
    }
    fn tri_unchart(q: DVec2) -> DVec2 {
        DVec2::new(q.x * q.y, q.x * (1.0 - q.y))
    }

    #[test]
    fn chi2_uniform_disk() {
        let r = test_square_sampler(|u| disk_chart(uniform_disk(u)), disk_chart_pdf(uniform_disk_pdf), DISK_CHART, (20, 40), N, 101);
        assert_pass("uniform_disk", &r);
    }

    #[test]
    fn chi2_hemispheres_and_sphere() {
        assert_pass("uniform_hemisphere", &test_sphere_sampler(uniform_hemisphere, uniform_hemisphere_pdf, (20, 40), N, 102));
        assert_pass("cosine_hemisphere", &test_sphere_sampler(cosine_hemisphere, cosine_hemisphere_pdf, (20, 40), N, 103));
        assert_pass("uniform_sphere", &test_sphere_sampler(uniform_sphere, uniform_sphere_pdf, (20, 40), N, 104));
    }

    #[test]
    fn chi2_cones() {
        // Wide cone on the full sphere grid (cap edge on a cell edge), narrow one zoomed in.
        let c = 0.5;
        let r = test_sphere_sampler(|u| uniform_cone(u, c), |w| uniform_cone_pdf(w, c), (20, 40), N, 105);
        assert_pass("cone 0.5", &r);
        let c = 0.99;
        let r = test_sphere_sampler_range(|u| uniform_cone(u, c), |w| uniform_cone_pdf(w, c), (c, 1.0), (10, 40), N, 106);
        assert_pass("cone 0.99", &r);
        let c = -0.6;
        let r = test_sphere_sampler(|u| uniform_cone(u, c), |w| uniform_cone_pdf(w, c), (20, 40), N, 107);
        assert_pass("cone -0.6", &r);
    }

    #[test]
    fn chi2_power_cosine() {
        for (k, n) in [1.0, 7.5, 60.0].into_iter().enumerate() {
            // Zoom the cos θ axis onto where the lobe lives.
            let z0 = if n > 10.0 { 0.8 } else { 0.0 };
            let r = test_sphere_sampler_range(|u| power_cosine(u, n), |w| power_cosine_pdf(w, n), (z0, 1.0), (20, 40), N, 108 + k as u64);
            assert_pass(&format!("power_cosine {n}"), &r);
        }
    }

    #[test]
    fn chi2_triangle_and_triangle_point() {
        let r =
            test_square_sampler(|u| tri_chart(uniform_triangle(u)), |q| uniform_triangle_pdf(tri_unchart(q)) * q.x, [(0.0, 1.0), (0.0, 1.0)], (30, 30), N, 111);
        assert_pass("uniform_triangle", &r);
        // A skewed triangle in space: its barycentrics are uniform with density 2 iff the
        // points are uniform by area (the affine map has constant Jacobian).
        let (a, b, c) = (DVec3::new(0.3, -1.0, 2.0), DVec3::new(4.0, 0.5, 1.0), DVec3::new(-1.0, 2.0, -0.5));
        let pdf_area = triangle_point_pdf(a, b, c);
        let r = test_square_sampler(
            |u| tri_chart(triangle_barycentrics(triangle_point(u, a, b, c), a, b, c)),
            // dA = 2·area·dA_bary, so the barycentric density is pdf_area · 2·area (= 2).
            |q| (uniform_triangle_pdf(tri_unchart(q)) > 0.0) as u8 as f64 * pdf_area * 2.0 * triangle_area(a, b, c) * q.x,
            [(0.0, 1.0), (0.0, 1.0)],
            (30, 30),
            N,
            112,
        );
        assert_pass("triangle_point", &r);
    }

    #[test]
    fn pdfs_integrate_to_one() {
        let res = (64, 64);
        let check = |name: &str, v: f64| assert!((v - 1.0).abs() < 1e-3, "{name}: ∫pdf = {v}");
        check("disk", pdf_integral_square(disk_chart_pdf(uniform_disk_pdf), DISK_CHART, res));
        check("hemisphere", pdf_integral_sphere(uniform_hemisphere_pdf, res));
        check("cosine", pdf_integral_sphere(cosine_hemisphere_pdf, res));
        check("sphere", pdf_integral_sphere(uniform_sphere_pdf, res));
        for c in [-1.0, -0.6, 0.0, 0.5, 0.875] {
            check("cone", pdf_integral_sphere(|w| uniform_cone_pdf(w, c), res));
        }
        for n in [0.0, 1.0, 7.5, 60.0] {
            check("power_cosine", pdf_integral_sphere(|w| power_cosine_pdf(w, n), (256, 8)));
        }
        check("triangle", pdf_integral_square(|q| uniform_triangle_pdf(tri_unchart(q)) * q.x, [(0.0, 1.0), (0.0, 1.0)], res));
        // Square-domain quadrature straight over the disk is only approximate (the circle
        // crosses cells), but must still be close.
        let direct = pdf_integral_square(uniform_disk_pdf, [(-1.0, 1.0), (-1.0, 1.0)], (256, 256));
        assert!((direct - 1.0).abs() < 1e-3, "{direct}");
    }

    #[test]
    fn pdfs_vanish_outside_support() {
        assert_eq!(uniform_disk_pdf(DVec2::new(0.8, 0.7)), 0.0);
        assert_eq!(uniform_hemisphere_pdf(DVec3::new(0.0, 1.0, -1e-12).normalize()), 0.0);
        assert_eq!(cosine_hemisphere_pdf(DVec3::new(0.0, 0.6, -0.8)), 0.0);
        assert_eq!(uniform_cone_pdf(DVec3::new(0.0, 0.8, 0.6), 0.7), 0.0);
        assert_eq!(uniform_cone_pdf(DVec3::Z, 1.0), 0.0);
        assert_eq!(power_cosine_pdf(DVec3::new(0.0, 0.6, -0.8), 3.0), 0.0);
        assert_eq!(uniform_triangle_pdf(DVec2::new(0.6, 0.5)), 0.0);
        assert_eq!(uniform_triangle_pdf(DVec2::new(-1e-15, 0.5)), 0.0);
    }

    #[test]
    fn samples_lie_in_support_even_at_the_boundary() {
        let edge = [0.0, 1e-300, 0.5, 1.0 - 1e-12, ONE_MINUS_EPSILON];
        for &a in &edge {
            for &b in &edge {
                let u = DVec2::new(a, b);
                assert!(uniform_disk(u).length() <= 1.0 + 1e-15);
                for w in [uniform_hemisphere(u), cosine_hemisphere(u), uniform_sphere(u), uniform_cone(u, 0.3), power_cosine(u, 5.0)] {
                    assert!(w.is_finite() && (w.length() - 1.0).abs() < 1e-12, "{u:?} → {w:?}");
                }
                assert!(cosine_hemisphere_pdf(cosine_hemisphere(u)) >= 0.0);
                assert!(uniform_cone_pdf(uniform_cone(u, 0.3), 0.3) > 0.0);
                assert!(uniform_hemisphere_pdf(uniform_hemisphere(u)) > 0.0);
                assert!(uniform_triangle_pdf(uniform_triangle(u)) > 0.0, "{u:?}");
            }
        }
    }

    #[test]
    fn inverses_round_trip() {
        let tol = 1e-9;
        let (a, b, c) = (DVec3::new(0.3, -1.0, 2.0), DVec3::new(4.0, 0.5, 1.0), DVec3::new(-1.0, 2.0, -0.5));
        for u in random_u(20_000, 7) {
            let chk = |name: &str, v: DVec2| assert!(u_close(u, v, tol), "{name}: {u:?} → {v:?}");
            let plain = |name: &str, v: DVec2| assert!((u - v).abs().max_element() < tol, "{name}: {u:?} → {v:?}");
            plain("disk", uniform_disk_invert(uniform_disk(u)));
            chk("hemisphere", uniform_hemisphere_invert(uniform_hemisphere(u)));
            plain("cosine", cosine_hemisphere_invert(cosine_hemisphere(u)));
            chk("sphere", uniform_sphere_invert(uniform_sphere(u)));
            for ct in [-0.6, 0.5, 0.999] {
                chk("cone", uniform_cone_invert(uniform_cone(u, ct), ct));
            }
            for n in [0.0, 1.0, 20.0] {
                // The pole is ill-conditioned in φ only where sin θ ≈ 0: compare directions there.
                let w = power_cosine(u, n);
                let v = power_cosine_invert(w, n);
                assert!((u.x - v.x).abs() < tol, "power {n}: {u:?} → {v:?}");
                assert!((power_cosine(v, n) - w).length() < 1e-9);
            }
            plain("triangle", uniform_triangle_invert(uniform_triangle(u)));
            plain("triangle_point", triangle_point_invert(triangle_point(u, a, b, c), a, b, c));
        }
    }

    #[test]
    fn harness_rejects_wrong_pdfs() {
        // Uniform pdf claimed for the cosine sampler.
        let r = test_sphere_sampler(cosine_hemisphere, uniform_hemisphere_pdf, (20, 40), 100_000, 9);
        assert!(r.p_value < 1e-6, "{r}");
        // Cosine pdf claimed for a uniform sampler.
        let r = test_sphere_sampler(uniform_hemisphere, cosine_hemisphere_pdf, (20, 40), 100_000, 9);
        assert!(r.p_value < 1e-6, "{r}");
        // A power-cosine lobe with the wrong exponent.
        let r = test_sphere_sampler(|u| power_cosine(u, 5.0), |w| power_cosine_pdf(w, 4.0), (20, 40), 100_000, 9);
        assert!(r.p_value < 1e-6, "{r}");
        // The naive polar disk map (r = u₀) is not uniform.
        let naive = |u: DVec2| DVec2::new(u.x * (TAU * u.y).cos(), u.x * (TAU * u.y).sin());
        let r = test_square_sampler(|u| disk_chart(naive(u)), disk_chart_pdf(uniform_disk_pdf), DISK_CHART, (20, 40), 100_000, 9);
        assert!(r.p_value < 1e-6, "{r}");
    }

    #[test]
    fn validated_constructors_name_the_parameter() {
        for c in [1.0, 1.5, -1.0001, f64::NAN, f64::INFINITY] {
            match Cone::new(c) {
                Err(McError::InvalidParameter { name, .. }) => assert_eq!(name, "cos_theta_max"),
                other => panic!("{c}: {other:?}"),
            }
        }
        for n in [-0.5, f64::NAN, f64::INFINITY] {
            match PowerCosine::new(n) {
                Err(McError::InvalidParameter { name, .. }) => assert_eq!(name, "exponent"),
                other => panic!("{n}: {other:?}"),
            }
        }
        let cone = Cone::new(-1.0).unwrap();
        assert!((cone.pdf(DVec3::NEG_Z) - 0.25 * FRAC_1_PI).abs() < 1e-15);
        let lobe = PowerCosine::new(0.0).unwrap();
        assert!((lobe.pdf(DVec3::Z) - 0.5 * FRAC_1_PI).abs() < 1e-15);
        let u = DVec2::new(0.3, 0.7);
        assert!((cone.invert(cone.sample(u)) - u).length() < 1e-12);
        assert!((lobe.invert(lobe.sample(u)) - u).length() < 1e-12);
        assert_eq!(triangle_point_pdf(DVec3::ZERO, DVec3::X, DVec3::X * 2.0), 0.0);
    }
}
