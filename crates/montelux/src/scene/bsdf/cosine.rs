//! Cosine-weighted directions on the upper hemisphere in f32, the diffuse lobe's sampler
//! (the same map as mc::warp::cosine_hemisphere, which works in f64): Shirley and Chiu's
//! concentric map of a = 2u − 1 onto the unit disk,
//!   |a_x| > |a_y|:  r = a_x,  (x, y) = r (cos φ, sin φ),  φ = π/4 · a_y/a_x,
//!   otherwise:      r = a_y,  (x, y) = r (sin φ, cos φ),  φ = π/4 · a_x/a_y,
//! lifted to z = √(1 − r²) (Malley), so p(ω) = cos θ/π. With |φ| ≤ π/4, sin and cos are
//! their Taylor polynomials to degree 9 and 10 (truncation below 2·10⁻⁹, under f32 rounding).

use glam::{Vec2, Vec3};

/// (sin φ, cos φ) for |φ| ≤ π/4.
#[inline]
fn sin_cos_quarter(phi: f32) -> (f32, f32) {
    let x2 = phi * phi;
    let s = phi * (1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0 * (1.0 - x2 / 72.0))));
    let c = 1.0 - x2 / 2.0 * (1.0 - x2 / 12.0 * (1.0 - x2 / 30.0 * (1.0 - x2 / 56.0 * (1.0 - x2 / 90.0))));
    (s, c)
}

/// A cosine-weighted direction (z ≥ 0) from two uniforms.
#[inline]
pub fn cosine_hemisphere(u: Vec2) -> Vec3 {
    let a = 2.0 * u - Vec2::ONE;
    let (ax, ay) = (a.x.abs(), a.y.abs());
    if ax == 0.0 && ay == 0.0 {
        return Vec3::Z;
    }
    let (x, y, r) = if ax > ay {
        let (s, c) = sin_cos_quarter(std::f32::consts::FRAC_PI_4 * (a.y / a.x));
        (a.x * c, a.x * s, a.x)
    } else {
        let (s, c) = sin_cos_quarter(std::f32::consts::FRAC_PI_4 * (a.x / a.y));
        (a.y * s, a.y * c, a.y)
    };
    Vec3::new(x, y, (1.0 - r * r).max(0.0).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::rng::Pcg32;
    use crate::mc::warp;

    #[test]
    fn render_bsdf_cosine_matches_the_f64_warp() {
        let mut rng = Pcg32::new(9, 2);
        let edge = [0.0, 0.5, 1.0 - f32::EPSILON, 0.25, 0.75];
        let grid = edge.iter().flat_map(|&x| edge.iter().map(move |&y| Vec2::new(x, y)));
        let random = (0..100_000).map(|_| Vec2::new(rng.next_f32(), rng.next_f32())).collect::<Vec<_>>();
        for u in grid.chain(random) {
            let w = cosine_hemisphere(u);
            let r = warp::cosine_hemisphere(u.as_dvec2()).as_vec3();
            assert!((w - r).abs().max_element() < 1e-6, "{u}: {w} vs {r}");
            assert!(w.z >= 0.0 && (w.length() - 1.0).abs() < 1e-6);
        }
    }
}
