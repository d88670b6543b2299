//! A mesh emitter's triangles, prepared once for light sampling: per triangle its vertex
//! p₀, edges e₁ = p₁ − p₀, e₂ = p₂ − p₀ and unit normal n (as a ray hit reports it), the
//! triangle choice ∝ area (the same discrete distribution as geometry::Mesh, so the same
//! u_choice picks the same triangle) and 1/A of the whole mesh. The math is the mesh's
//! uniform area sampling (geometry::shape), done in f32 without per-sample normals:
//!
//!   (b₀, b₁) = uniform_triangle(u),  b₂ = 1 − b₀ − b₁,  y = p₀ + b₁ e₁ + b₂ e₂,
//!   p_ω(y | x) = (1/A) |y − x|² / |cos θ_y| = (1/A) |w|³ / |n·w|   (w = y − x),
//!
//! uv(y) = Σ bᵢ uvᵢ with vertex uvs, else (b₁, b₂), computed only for textured radiance.

use glam::{Vec2, Vec3};

use crate::geometry::triangle::{is_degenerate, triangle_normal};
use crate::geometry::Mesh;
use crate::mc::distribution::Discrete;
use crate::mc::warp;

#[derive(Clone, Copy, Debug, PartialEq)]
struct Triangle {
    p0: Vec3,
    e1: Vec3,
    e2: Vec3,
    n: Vec3,
}

#[derive(Clone, Debug)]
pub struct EmitterTriangles {
    triangles: Vec<Triangle>,
    uvs: Option<Vec<[Vec2; 3]>>,
    /// Triangle choice ∝ area; None with a single triangle.
    choice: Option<Discrete>,
    inv_area: f32,
}

impl PartialEq for EmitterTriangles {
    fn eq(&self, other: &Self) -> bool {
        self.triangles == other.triangles && self.uvs == other.uvs && self.inv_area == other.inv_area
    }
}

/// A point drawn on the emitter from a reference point x.
#[derive(Clone, Copy, Debug)]
pub struct TriangleSample {
    pub p: Vec3,
    /// Unit direction x → p.
    pub wi: Vec3,
    /// n·(p − x) / |p − x| (n the unflipped normal).
    pub cos: f32,
    pub pdf: f32,
    pub prim: u32,
    pub bary: Vec2,
}

impl EmitterTriangles {
    /// The table of a mesh with positive finite area; None otherwise (the shape's own
    /// sampler then handles it).
    pub fn new(mesh: &Mesh) -> Option<EmitterTriangles> {
        let m = mesh.mesh();
        let area = mesh.area();
        if !(area > 0.0 && area.is_finite()) {
            return None;
        }
        let mut weights = Vec::with_capacity(m.indices.len());
        let mut triangles = Vec::with_capacity(m.indices.len());
        for t in &m.indices {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            weights.push(if is_degenerate(a, b, c) { 0.0 } else { warp::triangle_area(a.as_dvec3(), b.as_dvec3(), c.as_dvec3()) });
            triangles.push(Triangle { p0: a, e1: b - a, e2: c - a, n: triangle_normal(a, b, c) });
        }
        let choice = if triangles.len() > 1 { Some(Discrete::new(&weights).ok()?) } else { None };
        let uvs = m.uvs.as_ref().map(|uv| m.indices.iter().map(|t| t.map(|i| uv[i as usize])).collect());
        let inv_area = (1.0 / area) as f32;
        (inv_area > 0.0 && inv_area.is_finite()).then_some(EmitterTriangles { triangles, uvs, choice, inv_area })
    }

    /// A uniform point by area seen from x; None where the density is 0 or not finite.
    #[inline]
    pub fn sample(&self, x: Vec3, u: Vec2, u_choice: f32) -> Option<TriangleSample> {
        let i = match &self.choice {
            Some(d) => d.sample(u_choice as f64),
            None => 0,
        };
        let tri = self.triangles.get(i)?;
        let (b0, b1) = if u.x < u.y {
            let b0 = 0.5 * u.x;
            (b0, u.y - b0)
        } else {
            let b1 = 0.5 * u.y;
            (u.x - b1, b1)
        };
        let b2 = 1.0 - b0 - b1;
        let p = tri.p0 + b1 * tri.e1 + b2 * tri.e2;
        let w = p - x;
        let d2 = w.length_squared();
        let dist = d2.sqrt();
        let nw = tri.n.dot(w);
        let pdf = self.inv_area * d2 * dist / nw.abs();
        if !(pdf > 0.0 && pdf.is_finite()) {
            return None;
        }
        Some(TriangleSample { p, wi: w / dist, cos: nw / dist, pdf, prim: i as u32, bary: Vec2::new(b1, b2) })
    }

    /// The uv a ray hitting triangle `prim` at barycentrics (b₁, b₂) reports.
    #[inline]
    pub fn uv(&self, prim: u32, bary: Vec2) -> Vec2 {
        match &self.uvs {
            Some(t) => {
                let [ta, tb, tc] = t[prim as usize];
                (1.0 - bary.x - bary.y) * ta + bary.x * tb + bary.y * tc
            }
            None => bary,
        }
    }

    /// Solid-angle density at x of the point p (unit normal n) on the emitter.
    #[inline]
    pub fn pdf(&self, x: Vec3, p: Vec3, n: Vec3) -> f32 {
        let w = p - x;
        let d2 = w.length_squared();
        let nw = n.dot(w).abs();
        if !(d2 > 0.0 && nw > 0.0) {
            return 0.0;
        }
        let pdf = self.inv_area * d2 * d2.sqrt() / nw;
        if pdf.is_finite() {
            pdf
        } else {
            0.0
        }
    }
}
