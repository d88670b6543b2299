//! The surface at a packet's hits, from each lane's triangle corners (positions, and vertex
//! normals and uvs where its mesh has them) and barycentrics (b₁, b₂), b₀ = 1 − b₁ − b₂,
//! as `geometry::triangle::triangle_surface` computes it for one hit (the same f32
//! operations in the same order, so the same values), on lanes:
//!   p = b₀p₀ + b₁p₁ + b₂p₂,   δp = γ₇ (|b₀p₀| + |b₁p₁| + |b₂p₂|)   (p's rounding bound),
//!   n = e₁ × e₂ / |e₁ × e₂|   (e₁ = p₁ − p₀, e₂ = p₂ − p₀),
//!   n_s = Σ bᵢnᵢ / |Σ bᵢnᵢ| (else n),
//!   ∂p/∂u = (Δv₂ e₁ − Δv₁ e₂) / (Δu₁Δv₂ − Δv₁Δu₂) with uvs (the basis of n where that
//!   determinant is 0), else e₁.
//! A lane whose normal needs the f64 fallback (|e₁ × e₂|² ≤ 10⁻³⁰) takes the scalar one.

use glam::{Vec2, Vec3};

use super::simd::{Bools, Floats, LANES, V3};
use crate::geometry::ray::gamma;
use crate::geometry::triangle::triangle_normal;

/// The closest hits of a packet, by column.
#[derive(Clone, Copy, Debug)]
pub struct Hits {
    pub hit: Bools,
    pub p: V3,
    pub p_error: V3,
    pub n_geo: V3,
    pub n_shading: V3,
    pub dp_du: V3,
    pub shape: [u32; LANES],
}

/// The corners of each lane's hit triangle, by column.
#[derive(Clone, Copy, Debug)]
pub struct Corners {
    p: [V3; 3],
    n: [V3; 3],
    uv: [[Floats; 2]; 3],
    hit: Bools,
    has_normals: Bools,
    has_uvs: Bools,
    shape: [u32; LANES],
}

impl Default for Corners {
    fn default() -> Corners {
        Corners {
            p: [V3::ZERO; 3],
            n: [V3::ZERO; 3],
            uv: [[Floats::ZERO; 2]; 3],
            hit: Bools::NONE,
            has_normals: Bools::NONE,
            has_uvs: Bools::NONE,
            shape: [0; LANES],
        }
    }
}

impl Corners {
    /// Lane i hit a triangle of `shape` with these corners.
    #[inline(always)]
    pub fn set_lane(&mut self, i: usize, shape: u32, p: &[Vec3; 3], normals: Option<&[Vec3; 3]>, uvs: Option<&[Vec2; 3]>) {
        for k in 0..3 {
            self.p[k].set_lane(i, p[k]);
        }
        if let Some(n) = normals {
            for k in 0..3 {
                self.n[k].set_lane(i, n[k]);
            }
        }
        if let Some(t) = uvs {
            for k in 0..3 {
                (self.uv[k][0].0[i], self.uv[k][1].0[i]) = (t[k].x, t[k].y);
            }
        }
        self.hit.set(i, true);
        self.has_normals.set(i, normals.is_some());
        self.has_uvs.set(i, uvs.is_some());
        self.shape[i] = shape;
    }

    /// The surfaces at (b₁, b₂) (the header's formulas).
    #[inline(always)]
    pub fn surface(&self, b1: Floats, b2: Floats) -> Hits {
        let [p0, p1, p2] = self.p;
        let [n0, n1, n2] = self.n;
        let [uv0, uv1, uv2] = self.uv;
        let b0 = Floats::ONE - b1 - b2;
        let p = p0.scale(b0) + p1.scale(b1) + p2.scale(b2);
        let abs_sum = p0.scale(b0).abs() + p1.scale(b1).abs() + p2.scale(b2).abs();
        let (e1, e2) = (p1 - p0, p2 - p0);
        let n = e1.cross(e2);
        let l2 = n.length_squared();
        let n_ok = l2.gt(Floats::splat(1e-30)) & l2.is_finite();
        let length = l2.sqrt();
        let mut n_geo = V3 { x: n.x / length, y: n.y / length, z: n.z / length };
        let mut bits = self.hit.and_not(n_ok).bits();
        while bits != 0 {
            let i = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            n_geo.set_lane(i, triangle_normal(p0.lane(i), p1.lane(i), p2.lane(i)));
        }
        let interpolated = n0.scale(b0) + n1.scale(b1) + n2.scale(b2);
        let rcp = Floats::ONE / interpolated.length_squared().sqrt();
        let normalisable = self.has_normals & rcp.is_finite() & rcp.gt(Floats::ZERO);
        let n_shading = V3::select(normalisable, interpolated.scale(rcp), n_geo);
        let (du0, dv0, du1, dv1) = (uv1[0] - uv0[0], uv1[1] - uv0[1], uv2[0] - uv0[0], uv2[1] - uv0[1]);
        let det = du0 * dv1 - dv0 * du1;
        let by_uv = (e1.scale(dv1) - e2.scale(dv0)).scale(Floats::ONE / det);
        let sign = n_geo.z.sign_of();
        let a = -(Floats::ONE / (sign + n_geo.z));
        let basis = V3 { x: Floats::ONE + sign * n_geo.x * n_geo.x * a, y: sign * (n_geo.x * n_geo.y * a), z: -(sign * n_geo.x) };
        let dp_du = V3::select(self.has_uvs, V3::select(det.eq(Floats::ZERO), basis, by_uv), e1);
        Hits { hit: self.hit, p, p_error: abs_sum.scale(Floats::splat(gamma(7))), n_geo, n_shading, dp_du, shape: self.shape }
    }
}
