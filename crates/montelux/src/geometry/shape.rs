//! The closed set of shapes, matched: triangle meshes and the analytic sphere, disk and
//! cylinder. Each knows its bounds, area and how to be sampled.
//!
//! Area sampling is uniform: pdf_A = 1/A. For meshes one extra uniform u_c picks triangle i
//! with probability Aᵢ/A (mc::distribution::Discrete built once), then a uniform point
//! on it (mc::warp::uniform_triangle): together density 1/A on the mesh.
//! Solid-angle sampling from a reference x converts: pdf_ω = pdf_A · |p − x|² / |cos θ_p|,
//! θ_p between n and p − x; spheres seen from outside instead sample their visible cap
//! (uniform cone, pdf_ω = 1/(2π(1 − cos θ_max))), which wastes no samples on the back.
//! Degenerate shapes (zero area) return pdf 0 and no solid-angle sample.
//! Every sampled point carries the uv a ray hitting it would report (textured emitters):
//! for a triangle with barycentrics (b₀, b₁, b₂) of its vertices, uv = Σ bᵢ uvᵢ, or (b₁, b₂)
//! without vertex uvs, as `triangle_surface`; the analytic shapes' own uv maps otherwise.

use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::bounds::Bounds3;
use super::bsplinecurve::BSplineCurve;
use super::cylinder::Cylinder;
use super::disk::Disk;
use super::ellipsoid::Ellipsoids;
use super::linearcurve::LinearCurve;
use super::mesh::TriangleMesh;
use super::sdfgrid::SdfGrid;
use super::sphere::Sphere;
use super::triangle::{is_degenerate, triangle_normal};
use crate::mc::distribution::Discrete;
use crate::mc::warp;

/// A validated triangle mesh with its triangle-area distribution for sampling. Both are
/// shared, not copied, by clones (the scene, its BVH and the renderer's world hold the
/// same arrays).
#[derive(Clone, Debug)]
pub struct Mesh {
    mesh: Arc<TriangleMesh>,
    areas: Option<Arc<Discrete>>,
    area: f64,
}

impl Mesh {
    /// Validate (finite values, indices in range, attribute lengths) and precompute areas.
    pub fn new(mesh: TriangleMesh) -> Result<Mesh, String> {
        mesh.validate()?;
        let weights: Vec<f64> = mesh
            .indices
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
                if is_degenerate(a, b, c) {
                    0.0
                } else {
                    warp::triangle_area(a.as_dvec3(), b.as_dvec3(), c.as_dvec3())
                }
            })
            .collect();
        let area: f64 = weights.iter().sum();
        let areas = if area > 0.0 && area.is_finite() { Discrete::new(&weights).ok().map(Arc::new) } else { None };
        Ok(Mesh { mesh: Arc::new(mesh), areas, area })
    }
    pub fn mesh(&self) -> &TriangleMesh {
        &self.mesh
    }
    pub fn into_mesh(self) -> TriangleMesh {
        Arc::try_unwrap(self.mesh).unwrap_or_else(|shared| (*shared).clone())
    }
    #[inline]
    pub fn vertices(&self, prim: usize) -> [Vec3; 3] {
        self.mesh.indices[prim].map(|i| self.mesh.positions[i as usize])
    }
    pub fn area(&self) -> f64 {
        self.area
    }
}

#[derive(Clone, Debug)]
pub enum Shape {
    Mesh(Mesh),
    Sphere(Sphere),
    Disk(Disk),
    Cylinder(Cylinder),
    /// A signed-distance grid (no area measure: never an emitter).
    SdfGrid(Arc<SdfGrid>),
    /// Ellipsoids, analytic or as triangle shells (no area measure: never an emitter).
    Ellipsoids(Arc<Ellipsoids>),
    /// Round linear curves (`linearcurve`): never sampled by area (not an emitter).
    LinearCurve(LinearCurve),
    /// Round cubic B-spline curves (`bsplinecurve`): never sampled by area (not an emitter).
    BSplineCurve(BSplineCurve),
}

/// A point sampled on a shape by area.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AreaSample {
    pub p: Vec3,
    /// Unit geometric normal at p.
    pub n: Vec3,
    /// Density w.r.t. area (1/area; 0 for a degenerate shape).
    pub pdf_area: f32,
    pub prim: u32,
    /// Surface uv at p (as a ray hit there reports it).
    pub uv: Vec2,
}

/// A point sampled on a shape as seen from a reference point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolidAngleSample {
    pub p: Vec3,
    pub n: Vec3,
    /// Density w.r.t. solid angle at the reference point.
    pub pdf_sa: f32,
    pub prim: u32,
    /// Surface uv at p (as a ray hit there reports it).
    pub uv: Vec2,
}

impl From<Sphere> for Shape {
    fn from(s: Sphere) -> Shape {
        Shape::Sphere(s)
    }
}
impl From<Disk> for Shape {
    fn from(s: Disk) -> Shape {
        Shape::Disk(s)
    }
}
impl From<Cylinder> for Shape {
    fn from(s: Cylinder) -> Shape {
        Shape::Cylinder(s)
    }
}
impl From<Mesh> for Shape {
    fn from(m: Mesh) -> Shape {
        Shape::Mesh(m)
    }
}

impl Shape {
    /// The kind, as a scene file names it (a mesh: "mesh", whatever file it came from).
    pub fn kind(&self) -> &'static str {
        match self {
            Shape::Mesh(_) => "mesh",
            Shape::Sphere(_) => "sphere",
            Shape::Disk(_) => "disk",
            Shape::Cylinder(_) => "cylinder",
            Shape::SdfGrid(_) => "sdfgrid",
            Shape::Ellipsoids(_) => "ellipsoids",
            Shape::LinearCurve(_) => "linearcurve",
            Shape::BSplineCurve(_) => "bsplinecurve",
        }
    }

    /// A mesh shape (validated).
    pub fn mesh(mesh: TriangleMesh) -> Result<Shape, String> {
        Mesh::new(mesh).map(Shape::Mesh)
    }

    pub fn bounds(&self) -> Bounds3 {
        match self {
            Shape::Mesh(m) => m.mesh.positions.iter().fold(Bounds3::EMPTY, |b, &p| b.extend(p)),
            Shape::Sphere(s) => s.bounds(),
            Shape::Disk(d) => d.bounds(),
            Shape::Cylinder(c) => c.bounds(),
            Shape::SdfGrid(g) => g.bounds(),
            Shape::Ellipsoids(e) => e.bounds(),
            Shape::LinearCurve(c) => c.bounds(),
            Shape::BSplineCurve(c) => c.bounds(),
        }
    }

    pub fn area(&self) -> f32 {
        match self {
            Shape::Mesh(m) => m.area as f32,
            Shape::Sphere(s) => s.area(),
            Shape::Disk(d) => d.area(),
            Shape::Cylinder(c) => c.area(),
            // Mitsuba's surface_area() is 0 for both
            Shape::SdfGrid(_) | Shape::Ellipsoids(_) => 0.0,
            Shape::LinearCurve(c) => c.area(),
            Shape::BSplineCurve(c) => c.area(),
        }
    }

    pub fn primitive_count(&self) -> usize {
        match self {
            Shape::Mesh(m) => m.mesh.indices.len(),
            Shape::SdfGrid(g) => g.surface_voxel_count(),
            Shape::Ellipsoids(e) => e.count(),
            Shape::LinearCurve(c) => c.segment_count(),
            Shape::BSplineCurve(c) => c.segment_count(),
            _ => 1,
        }
    }

    /// Density of `sample_area` w.r.t. area: 1/area (0 if the area is 0).
    pub fn pdf_area(&self) -> f32 {
        if matches!(self, Shape::LinearCurve(_) | Shape::BSplineCurve(_)) {
            return 0.0; // curves are not sampled (the loader refuses them as emitters)
        }
        let a = self.area();
        if a > 0.0 && a.is_finite() {
            1.0 / a
        } else {
            0.0
        }
    }

    /// Uniform point by area; `u` places it, `u_choice` picks the triangle of a mesh.
    pub fn sample_area(&self, u: Vec2, u_choice: f32) -> AreaSample {
        let pdf_area = self.pdf_area();
        let (p, n, prim, uv) = match self {
            Shape::Mesh(m) => match &m.areas {
                Some(dist) => {
                    let i = dist.sample(u_choice as f64);
                    let [a, b, c] = m.vertices(i);
                    // barycentrics of a, b, c
                    let bary = warp::uniform_triangle(u.as_dvec2());
                    let (b0, b1, b2) = (bary.x, bary.y, 1.0 - bary.x - bary.y);
                    let p = b0 * a.as_dvec3() + b1 * b.as_dvec3() + b2 * c.as_dvec3();
                    let uv = match &m.mesh.uvs {
                        Some(t) => {
                            let [ta, tb, tc] = m.mesh.indices[i].map(|k| t[k as usize].as_dvec2());
                            (b0 * ta + b1 * tb + b2 * tc).as_vec2()
                        }
                        None => Vec2::new(b1 as f32, b2 as f32),
                    };
                    (p.as_vec3(), triangle_normal(a, b, c), i as u32, uv)
                }
                None => (m.mesh.positions.first().copied().unwrap_or(Vec3::ZERO), Vec3::Z, 0, Vec2::ZERO),
            },
            Shape::Sphere(s) => {
                let (p, n, uv) = s.sample_area(u);
                (p, n, 0, uv)
            }
            Shape::Disk(d) => {
                let (p, n, uv) = d.sample_area(u);
                (p, n, 0, uv)
            }
            Shape::Cylinder(c) => {
                let (p, n, uv) = c.sample_area(u);
                (p, n, 0, uv)
            }
            // no area measure (pdf 0, as Mitsuba's sample_position returns zeros)
            Shape::SdfGrid(_) | Shape::Ellipsoids(_) => (self.bounds().min, Vec3::Z, 0, Vec2::ZERO),
            // not sampled: pdf 0 (the loader refuses curves as emitters and sensors)
            Shape::LinearCurve(c) => (c.points().first().map_or(Vec3::ZERO, |p| p.truncate()), Vec3::Z, 0, Vec2::ZERO),
            Shape::BSplineCurve(c) => (c.points().first().map_or(Vec3::ZERO, |p| p.truncate()), Vec3::Z, 0, Vec2::ZERO),
        };
        AreaSample { p, n, pdf_area, prim, uv }
    }

    /// A point on the shape as seen from `reference`, with its solid-angle density there.
    pub fn sample_solid_angle(&self, reference: Vec3, u: Vec2, u_choice: f32) -> Option<SolidAngleSample> {
        if let Shape::Sphere(s) = self {
            if let Some((p, n, pdf_sa)) = s.sample_cone(reference, u) {
                return Some(SolidAngleSample { p, n, pdf_sa, prim: 0, uv: s.uv_of(n.as_dvec3()) });
            }
        }
        let a = self.sample_area(u, u_choice);
        let pdf_sa = area_to_solid_angle(a.pdf_area, reference, a.p, a.n);
        (pdf_sa > 0.0 && pdf_sa.is_finite()).then_some(SolidAngleSample { p: a.p, n: a.n, pdf_sa, prim: a.prim, uv: a.uv })
    }

    /// Solid-angle density of `sample_solid_angle` from `reference` for the point p (normal n).
    pub fn pdf_solid_angle(&self, reference: Vec3, p: Vec3, n: Vec3) -> f32 {
        if let Shape::Sphere(s) = self {
            if let Some(pdf) = s.pdf_cone(reference, p) {
                return pdf;
            }
        }
        let pdf = area_to_solid_angle(self.pdf_area(), reference, p, n);
        if pdf.is_finite() {
            pdf
        } else {
            0.0
        }
    }
}

/// pdf_A · |p − x|² / |cos θ_p| (0 when p = x or the direction grazes the surface).
fn area_to_solid_angle(pdf_area: f32, x: Vec3, p: Vec3, n: Vec3) -> f32 {
    let w = (p - x).as_dvec3();
    let d2 = w.length_squared();
    let cos = (n.as_dvec3().dot(w) / d2.sqrt()).abs();
    if !(d2 > 0.0 && cos > 0.0) {
        return 0.0;
    }
    (pdf_area as f64 * d2 / cos) as f32
}

#[cfg(test)]
mod tests {
    use std::cell::RefCell;

    use glam::{DVec2, DVec3};

    use super::*;
    use crate::geometry::{Accel, Ray, Transform};
    use crate::mc::chi2::{chi_square, sidak_alpha, test_sphere_sampler, test_sphere_sampler_range};
    use crate::mc::rng::Pcg32;

    const TESTS: usize = 4;

    /// Chi-square of the directions (p − x)/|p − x| of `sample_solid_angle` against
    /// `pdf_solid_angle` (evaluated at the surface point the direction meets).
    fn solid_angle_chi2(shape: Shape, x: Vec3, cos_range: Option<(f64, f64)>) {
        let accel = Accel::build(vec![shape.clone()]);
        let rng = RefCell::new(Pcg32::new(77, 1));
        let sample = |u: DVec2| -> DVec3 {
            let uc = rng.borrow_mut().next_f32();
            match shape.sample_solid_angle(x, u.as_vec2(), uc) {
                Some(s) => {
                    // the sample lies on the surface: a ray towards it hits it
                    (s.p - x).as_dvec3().normalize()
                }
                None => DVec3::ZERO,
            }
        };
        let pdf = |w: DVec3| -> f64 {
            match accel.intersect(&Ray::new(x, w.as_vec3())) {
                Some(h) => shape.pdf_solid_angle(x, h.p, h.n_geo) as f64,
                None => 0.0,
            }
        };
        let r = match cos_range {
            Some(c) => test_sphere_sampler_range(sample, pdf, c, (24, 48), 400_000, 5),
            None => test_sphere_sampler(sample, pdf, (48, 96), 400_000, 5),
        };
        assert!(r.passes(sidak_alpha(0.01, TESTS)), "{shape:?}: {r}");
    }

    #[test]
    fn geometry_shape_sphere_cone_sampling_chi2() {
        // cap around +z seen from below
        let s = Shape::Sphere(Sphere::new(Vec3::new(0.0, 0.0, 1.6), 1.0).unwrap());
        solid_angle_chi2(s.clone(), Vec3::ZERO, Some((0.7, 1.0)));
        // from inside: area sampling converted to solid angle
        let inner = Shape::Sphere(Sphere::new(Vec3::new(0.2, 0.1, 0.0), 1.0).unwrap());
        solid_angle_chi2(inner, Vec3::ZERO, None);
        // cone pdf agrees with the conversion of area sampling restricted to the visible cap
        let mut rng = Pcg32::new(3, 3);
        for _ in 0..1000 {
            let u = Vec2::new(rng.next_f32(), rng.next_f32());
            let smp = s.sample_solid_angle(Vec3::ZERO, u, 0.5).unwrap();
            assert!(((smp.p - Vec3::new(0.0, 0.0, 1.6)).length() - 1.0).abs() < 1e-5);
            assert!(smp.n.dot(smp.p) <= 1e-4, "sampled point must face the reference");
            assert_eq!(smp.pdf_sa, s.pdf_solid_angle(Vec3::ZERO, smp.p, smp.n));
        }
    }

    #[test]
    fn geometry_shape_rectangle_and_disk_sampling_chi2() {
        // Charts are cos θ ∈ [z₀, 1] bands that lie wholly inside the shape's projection
        // (samples outside go to the overflow cell): no sliver cells at the silhouette.
        let x = Vec3::new(0.1, -0.05, -0.3);
        solid_angle_chi2(Shape::mesh(TriangleMesh::rectangle()).unwrap(), x, Some((0.35, 1.0)));
        let disk = Shape::Disk(Disk::new(Transform::scale(Vec3::new(1.5, 0.8, 1.0)).unwrap()));
        solid_angle_chi2(disk, x, Some((0.45, 1.0)));
    }

    #[test]
    fn geometry_shape_sampled_uv_is_the_hit_uv() {
        // A ray from just outside each sampled point (along its normal) hits it first and
        // reports the same uv; φ-like coordinates compared modulo 1 (seams), poles skipped.
        let mut rng = Pcg32::new(21, 4);
        let mut plain = TriangleMesh::cube();
        plain.uvs = None;
        plain.normals = None;
        let mut rect = TriangleMesh::rectangle();
        rect.transform(&Transform::rotate(Vec3::new(1.0, 2.0, 0.5), 35.0).unwrap());
        let shapes = [
            (Shape::mesh(TriangleMesh::cube()).unwrap(), false),
            (Shape::mesh(plain).unwrap(), false),
            (Shape::mesh(rect).unwrap(), false),
            (Shape::Sphere(Sphere::new(Vec3::new(0.3, -0.2, 0.5), 1.5).unwrap()), true),
            (Shape::Disk(Disk::new(Transform::rotate(Vec3::X, 30.0).unwrap().compose(&Transform::scale(Vec3::new(2.0, 1.0, 1.0)).unwrap()))), true),
            (Shape::Cylinder(Cylinder::new(Vec3::new(0.0, 0.0, -1.0), Vec3::new(0.5, 0.0, 1.0), 0.7).unwrap()), true),
        ];
        for (shape, periodic) in shapes {
            let accel = Accel::build(vec![shape.clone()]);
            let close = |a: Vec2, b: Vec2| {
                let d = (a - b).abs();
                let d = if periodic { d.min(Vec2::ONE - d) } else { d };
                d.max_element() < 2e-4
            };
            let mut checked = 0;
            for k in 0..2000 {
                let u = Vec2::new(rng.next_f32(), rng.next_f32());
                let uc = rng.next_f32();
                let (p, n, uv) = if k % 2 == 0 {
                    let a = shape.sample_area(u, uc);
                    (a.p, a.n, a.uv)
                } else {
                    let x = Vec3::new(4.0, 3.0, 5.0);
                    let Some(s) = shape.sample_solid_angle(x, u, uc) else { continue };
                    if s.n.dot(x - s.p) <= 0.05 * (x - s.p).length() {
                        continue; // back-facing or grazing: the ray would meet the shape elsewhere first
                    }
                    (s.p, s.n, s.uv)
                };
                let o = p + n * 0.5;
                let Some(h) = accel.intersect(&Ray::new(o, p - o)) else { panic!("{shape:?}: no hit at {p}") };
                if (h.p - p).length() > 1e-3 || (periodic && (h.uv.y < 1e-3 || h.uv.y > 1.0 - 1e-3 || h.uv.x < 1e-3)) {
                    continue; // another face first, or a pole / the disk's centre where φ is undefined
                }
                assert!(close(h.uv, uv), "{shape:?}: sampled uv {uv} vs hit uv {} at {p}", h.uv);
                checked += 1;
            }
            assert!(checked > 500, "{shape:?}: {checked}");
        }
    }

    #[test]
    fn geometry_shape_area_sampling_is_uniform_and_on_the_surface() {
        let mut rng = Pcg32::new(5, 5);
        // cube scaled anisotropically: faces have different areas; counts per face ∝ area
        let mut cube = TriangleMesh::cube();
        cube.transform(&Transform::scale(Vec3::new(1.0, 2.0, 3.0)).unwrap());
        let shape = Shape::mesh(cube.clone()).unwrap();
        let area = cube.area();
        assert!((shape.area() as f64 - area).abs() < 1e-4 * area && (shape.pdf_area() as f64 * area - 1.0).abs() < 1e-6);
        let n = 200_000;
        let mut counts = [0.0f64; 6];
        for _ in 0..n {
            let s = shape.sample_area(Vec2::new(rng.next_f32(), rng.next_f32()), rng.next_f32());
            let scaled = s.p / Vec3::new(1.0, 2.0, 3.0);
            assert!((scaled.abs().max_element() - 1.0).abs() < 1e-5, "{:?}", s.p);
            counts[(s.prim / 2) as usize] += 1.0;
            assert_eq!(s.pdf_area, shape.pdf_area());
        }
        let expected: Vec<f64> = (0..6)
            .map(|f| {
                let [a, b, c] = cube.indices[2 * f].map(|i| cube.positions[i as usize].as_dvec3());
                n as f64 * (b - a).cross(c - a).length() / area
            })
            .collect();
        let r = chi_square(&counts, &expected, 5.0);
        assert!(r.passes(sidak_alpha(0.01, TESTS)), "{r}");
        // analytic shapes: points on the surface, normals unit and outward, pdf 1/area
        let sphere = Sphere::new(Vec3::new(1.0, 2.0, 3.0), 0.5).unwrap();
        let cyl = Cylinder::new(Vec3::ZERO, Vec3::new(0.0, 0.0, 2.0), 0.5).unwrap();
        let disk = Disk::new(Transform::translate(Vec3::Z));
        for (shape, area) in
            [(Shape::Sphere(sphere), std::f32::consts::PI), (Shape::Cylinder(cyl), 2.0 * std::f32::consts::PI), (Shape::Disk(disk), std::f32::consts::PI)]
        {
            assert!((shape.area() - area).abs() < 1e-4, "{shape:?}");
            let mut mean = Vec3::ZERO;
            for _ in 0..10_000 {
                let s = shape.sample_area(Vec2::new(rng.next_f32(), rng.next_f32()), 0.0);
                assert!((s.n.length() - 1.0).abs() < 1e-5);
                let ok = match &shape {
                    Shape::Sphere(sp) => ((s.p - sp.center).length() - sp.radius).abs() < 1e-5 && s.n.dot(s.p - sp.center) > 0.0,
                    Shape::Cylinder(_) => (s.p.truncate().length() - 0.5).abs() < 1e-5 && (0.0..=2.0).contains(&s.p.z) && s.n.dot(s.p.with_z(0.0)) > 0.0,
                    _ => (s.p.z - 1.0).abs() < 1e-6 && s.p.truncate().length() <= 1.0 + 1e-6 && s.n == Vec3::Z,
                };
                assert!(ok, "{shape:?}: {s:?}");
                mean += s.p / 10_000.0;
            }
            // uniform by area: the mean point is the centroid
            let c = match &shape {
                Shape::Sphere(sp) => sp.center,
                Shape::Cylinder(_) => Vec3::Z,
                _ => Vec3::Z,
            };
            assert!((mean - c).length() < 0.03, "{shape:?} mean {mean:?}");
        }
        // degenerate mesh: pdf 0, no solid-angle sample, no panic
        let flat = Shape::mesh(TriangleMesh { positions: vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0], indices: vec![[0, 1, 2]], ..Default::default() }).unwrap();
        assert_eq!(flat.sample_area(Vec2::splat(0.5), 0.5).pdf_area, 0.0);
        assert!(flat.sample_solid_angle(Vec3::Z, Vec2::splat(0.5), 0.5).is_none());
    }
}
