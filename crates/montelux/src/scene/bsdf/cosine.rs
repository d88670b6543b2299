//! Cosine-weighted directions on the upper hemisphere in f32, the diffuse lobe's sampler
//! (the same map as mc::warp::cosine_hemisphere, which works in f64): Shirley and Chiu's
//! concentric map of a = 2u − 1 onto the unit disk,
//!   |a_x| > |a_y|:  r = a_x,  (x, y) = r (cos φ, sin φ),  φ = π/4 · a_y/a_x,
//!   otherwise:      r = a_y,  (x, y) = r (sin φ, cos φ),  φ = π/4 · a_x/a_y,
//! lifted to z = √(1 − r²) (Malley), so p(ω) = cos θ/π. With |φ| ≤ π/4, sin and cos are
//! their Taylor polynomials to degree 9 and 10 (truncation below 2·10⁻⁹, under f32 rounding).

//!
//! Written once over the lane type (`mc::lane::Lane`): the scalar BSDFs take it on `f32`,
//! the lane kernel on its lanes, both branches of the concentric map computed and
//! selected (the same operations on either, so the same directions).

use glam::{Vec2, Vec3};

use crate::mc::lane::Lane;

/// (sin φ, cos φ) for |φ| ≤ π/4.
#[inline(always)]
fn sin_cos_quarter<L: Lane>(phi: L) -> (L, L) {
    let (one, k) = (L::splat(1.0), L::splat);
    let x2 = phi * phi;
    let s = phi * (one - x2 * k(1.0 / 6.0) * (one - x2 * k(1.0 / 20.0) * (one - x2 * k(1.0 / 42.0) * (one - x2 * k(1.0 / 72.0)))));
    let c = one - x2 * k(0.5) * (one - x2 * k(1.0 / 12.0) * (one - x2 * k(1.0 / 30.0) * (one - x2 * k(1.0 / 56.0) * (one - x2 * k(1.0 / 90.0)))));
    (s, c)
}

/// A cosine-weighted direction (x, y, z ≥ 0) from two uniforms, on any lane type.
#[inline(always)]
pub fn cosine_hemisphere_of<L: Lane>(ux: L, uy: L) -> [L; 3] {
    let (one, two) = (L::splat(1.0), L::splat(2.0));
    let (ax, ay) = (ux * two - one, uy * two - one);
    let wide = ax.abs().gt(ay.abs());
    let (num, r) = (L::select(wide, ay, ax), L::select(wide, ax, ay));
    let (s, c) = sin_cos_quarter((num / r) * L::splat(std::f32::consts::FRAC_PI_4));
    let x = r * L::select(wide, c, s);
    let y = r * L::select(wide, s, c);
    let z = (one - r * r).max(L::splat(0.0)).sqrt();
    let centre = ax.eq(L::splat(0.0)) & ay.eq(L::splat(0.0));
    [L::select(centre, L::splat(0.0), x), L::select(centre, L::splat(0.0), y), L::select(centre, one, z)]
}

/// A cosine-weighted direction (z ≥ 0) from two uniforms.
#[inline]
pub fn cosine_hemisphere(u: Vec2) -> Vec3 {
    Vec3::from(cosine_hemisphere_of(u.x, u.y))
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
