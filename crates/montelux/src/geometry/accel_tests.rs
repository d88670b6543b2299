//! Tests of the acceleration structure against brute force, watertightness and
//! self-intersection avoidance.

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use super::*;
use crate::geometry::{Cylinder, Disk, Sphere, Transform, TriangleMesh};
use crate::mc::rng::Pcg32;

fn rand3(rng: &mut Pcg32) -> Vec3 {
    Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32())
}
fn rand_dir(rng: &mut Pcg32) -> Vec3 {
    loop {
        let v = rand3(rng) * 2.0 - 1.0;
        if v.length_squared() <= 1.0 && v.length_squared() > 1e-6 {
            return v.normalize();
        }
    }
}

fn soup(n: usize, seed: u64) -> TriangleMesh {
    let mut rng = Pcg32::new(seed, 3);
    let mut m = TriangleMesh::default();
    for i in 0..n {
        let c = rand3(&mut rng) * 10.0;
        let s = 0.05 + rng.next_f32() * 0.6;
        for _ in 0..3 {
            m.positions.push(c + (rand3(&mut rng) - 0.5) * s);
        }
        let b = 3 * i as u32;
        m.indices.push([b, b + 1, b + 2]);
    }
    m
}

/// A grid with zero-area triangles (repeated vertex, collinear), duplicated and overlapping
/// coplanar triangles.
fn degenerate_mesh() -> TriangleMesh {
    let n = 20;
    let mut m = TriangleMesh::default();
    for j in 0..=n {
        for i in 0..=n {
            m.positions.push(Vec3::new(i as f32 * 0.5, j as f32 * 0.5, 0.0));
        }
    }
    let v = |i: u32, j: u32| j * (n + 1) + i;
    for j in 0..n {
        for i in 0..n {
            m.indices.push([v(i, j), v(i + 1, j), v(i + 1, j + 1)]);
            m.indices.push([v(i + 1, j + 1), v(i, j + 1), v(i, j)]);
            if (i + j) % 3 == 0 {
                m.indices.push([v(i, j), v(i + 1, j), v(i + 1, j + 1)]); // duplicate
                m.indices.push([v(i, j), v(i, j), v(i + 1, j)]); // repeated vertex
            }
            if (i + j) % 5 == 0 && i + 2 <= n {
                m.indices.push([v(i, j), v(i + 1, j), v(i + 2, j)]); // collinear
                m.indices.push([v(i, j), v(i + 2, j), v(i + 1, j + 1)]); // overlapping coplanar
            }
        }
    }
    // a vertical wall crossing the grid (meets it along a shared line) and a sliver
    let b = m.positions.len() as u32;
    m.positions.extend([Vec3::new(0.0, 5.0, -2.0), Vec3::new(10.0, 5.0, -2.0), Vec3::new(10.0, 5.0, 2.0), Vec3::new(0.0, 5.0, 2.0)]);
    m.indices.extend([[b, b + 1, b + 2], [b + 2, b + 3, b]]);
    let b = m.positions.len() as u32;
    m.positions.extend([Vec3::new(1.0, 1.0, 1.0), Vec3::new(9.0, 1.0, 1.0), Vec3::new(9.0, 1.0 + 1e-6, 1.0)]);
    m.indices.push([b, b + 1, b + 2]);
    m
}

fn transformed(mut m: TriangleMesh, t: &Transform) -> TriangleMesh {
    m.transform(t);
    m
}

fn mixed_scene(scale: f32, offset: f32) -> Vec<Shape> {
    let world = Transform::translate(Vec3::splat(offset)).compose(&Transform::scale(Vec3::splat(scale)).unwrap());
    let mut shapes = vec![];
    let mut rng = Pcg32::new(11, 5);
    for k in 0..12 {
        let c = rand3(&mut rng) * 10.0;
        let t = world
            .compose(&Transform::translate(c))
            .compose(&Transform::rotate(rand_dir(&mut rng), rng.next_f32() * 360.0).unwrap())
            .compose(&Transform::scale(Vec3::splat(0.3 + rng.next_f32())).unwrap());
        let shape = match k % 5 {
            0 => Shape::Sphere(Sphere::from_transform(&t).unwrap()),
            1 => Shape::Disk(Disk::new(t)),
            2 => Shape::Cylinder(Cylinder::from_transform(t)),
            3 => Shape::mesh(transformed(TriangleMesh::cube(), &t)).unwrap(),
            _ => Shape::mesh(transformed(TriangleMesh::rectangle(), &t)).unwrap(),
        };
        shapes.push(shape);
    }
    shapes.push(Shape::mesh(transformed(soup(2000, 4), &world)).unwrap());
    shapes
}

/// Compare BVH and brute force for closest hit and occlusion on `rays`.
fn check_against_brute(accel: &Accel, rays: &[Ray]) -> usize {
    let failures: Vec<String> = rays
        .par_iter()
        .enumerate()
        .filter_map(|(i, ray)| {
            let a = accel.intersect(ray);
            let b = accel.intersect_brute(ray);
            match (a, b) {
                (None, None) => {}
                (Some(a), Some(b)) => {
                    let same = (a.shape, a.prim) == (b.shape, b.prim);
                    let rel = ((a.t - b.t) / b.t).abs();
                    // a tie: the BVH's primitive is hit at the same distance
                    let tie = accel.intersect_one(ray, a.shape, a.prim).is_some_and(|t| ((t - b.t) / b.t).abs() <= 1e-6);
                    if !(rel <= 1e-6 && (same || tie)) {
                        return Some(format!("ray {i} {ray:?}: bvh {:?}/{}/{} brute {:?}/{}/{}", a.t, a.shape, a.prim, b.t, b.shape, b.prim));
                    }
                }
                (a, b) => return Some(format!("ray {i} {ray:?}: bvh {:?} brute {:?}", a.map(|h| h.t), b.map(|h| h.t))),
            }
            // The lean query finds the same hit as the full one.
            if accel.nearest(ray) != a.map(|h| h.nearest()) {
                return Some(format!("ray {i} {ray:?}: nearest {:?} differs from intersect {:?}", accel.nearest(ray), a.map(|h| h.nearest())));
            }
            let occ = accel.occluded(ray);
            // The portable lanes give the same answers as the dispatched (AVX2) ones.
            if accel.intersect_portable(ray) != a || accel.occluded_portable(ray) != occ {
                return Some(format!("ray {i} {ray:?}: portable and dispatched traversal differ"));
            }
            let expected = b.is_some();
            if occ != expected {
                return Some(format!("ray {i} {ray:?}: occluded {occ}, brute says {expected}"));
            }
            None
        })
        .collect();
    assert!(failures.is_empty(), "{} of {} rays disagree, e.g.\n{}", failures.len(), rays.len(), failures[..failures.len().min(5)].join("\n"));
    // Two rays traced together find what each finds alone.
    for (i, pair) in rays.chunks_exact(2).enumerate() {
        let (a, b) = (&pair[0], &pair[1]);
        assert_eq!(accel.intersect2([a, b]), [accel.intersect(a), accel.intersect(b)], "rays {} and {}", 2 * i, 2 * i + 1);
        assert_eq!(accel.nearest2([b, a]), [accel.nearest(b), accel.nearest(a)], "rays {} and {}", 2 * i + 1, 2 * i);
    }
    // The batch queries answer as the single-ray ones, in order (an odd count included).
    let odd = &rays[..rays.len() - (rays.len() + 1) % 2];
    let mut batch = Collect { rays: odd, nearest: vec![], hits: vec![], blocked: vec![] };
    assert!(accel.nearest_each(odd.len(), &mut batch) && accel.intersect_each(odd.len(), &mut batch) && accel.occluded_each(odd.len(), &mut batch));
    for (i, r) in odd.iter().enumerate() {
        assert_eq!(batch.nearest[i], (i, accel.nearest(r)), "ray {i}");
        assert_eq!(batch.hits[i], (i, accel.intersect(r)), "ray {i}");
        assert_eq!(batch.blocked[i], (i, accel.occluded(r)), "ray {i}");
    }
    rays.len()
}

/// A batch of rays whose results are collected with their indices.
struct Collect<'a> {
    rays: &'a [Ray],
    nearest: Vec<(usize, Option<Nearest>)>,
    hits: Vec<(usize, Option<Hit>)>,
    blocked: Vec<(usize, bool)>,
}

impl Batch<Nearest> for Collect<'_> {
    fn ray(&mut self, i: usize) -> Ray {
        self.rays[i]
    }
    fn found(&mut self, i: usize, result: Option<Nearest>) {
        self.nearest.push((i, result));
    }
}

impl Batch<Hit> for Collect<'_> {
    fn ray(&mut self, i: usize) -> Ray {
        self.rays[i]
    }
    fn found(&mut self, i: usize, result: Option<Hit>) {
        self.hits.push((i, result));
    }
}

impl Batch<()> for Collect<'_> {
    fn ray(&mut self, i: usize) -> Ray {
        self.rays[i]
    }
    fn found(&mut self, i: usize, result: Option<()>) {
        self.blocked.push((i, result.is_some()));
    }
}

fn random_rays(n: usize, seed: u64, lo: Vec3, hi: Vec3) -> Vec<Ray> {
    let mut rng = Pcg32::new(seed, 9);
    (0..n)
        .map(|_| {
            let o = lo + rand3(&mut rng) * (hi - lo);
            let d = rand_dir(&mut rng) * (0.5 + rng.next_f32() * 2.0);
            let t_max = if rng.next_f32() < 0.3 { rng.next_f32() * (hi - lo).length() } else { f32::INFINITY };
            Ray::with_t_max(o, d, t_max)
        })
        .collect()
}

/// Rays through vertices and along edges of the meshes among `shapes`.
fn edge_rays(shapes: &[Shape], n: usize, seed: u64) -> Vec<Ray> {
    let mut rng = Pcg32::new(seed, 13);
    let meshes: Vec<&TriangleMesh> = shapes.iter().filter_map(|s| if let Shape::Mesh(m) = s { Some(m.mesh()) } else { None }).collect();
    (0..n)
        .map(|_| {
            let m = meshes[rng.next_below(meshes.len() as u32) as usize];
            let tri = m.indices[rng.next_below(m.indices.len() as u32) as usize].map(|i| m.positions[i as usize]);
            let (a, b) = (tri[rng.next_below(3) as usize], tri[rng.next_below(3) as usize]);
            match rng.next_below(3) {
                // along the edge line, from outside it
                0 if a != b => Ray::new(a - (b - a) * (0.5 + rng.next_f32()), b - a),
                // at the vertex
                1 => {
                    let o = a + rand_dir(&mut rng) * 3.0;
                    Ray::new(o, a - o)
                }
                // at a point on the edge
                _ => {
                    let q = a + (b - a) * rng.next_f32();
                    let o = q + rand_dir(&mut rng) * 3.0;
                    Ray::new(o, q - o)
                }
            }
        })
        .collect()
}

/// Rays spawned from hits of `seeds` in random directions (either side).
fn spawned_rays(accel: &Accel, seeds: &[Ray], seed: u64) -> Vec<(Hit, Ray)> {
    let mut rng = Pcg32::new(seed, 17);
    seeds
        .iter()
        .filter_map(|r| accel.intersect(r))
        .map(|h| {
            let d = rand_dir(&mut rng);
            (h, h.spawn_ray(d))
        })
        .collect()
}

#[test]
fn geometry_accel_matches_brute_force() {
    let mut total = 0;
    // random triangle soup
    let accel = Accel::build(vec![Shape::mesh(soup(10_000, 1)).unwrap()]);
    total += check_against_brute(&accel, &random_rays(6_000, 1, Vec3::splat(-2.0), Vec3::splat(12.0)));
    total += check_against_brute(&accel, &edge_rays(accel.shapes(), 3_000, 2));
    let seeds = random_rays(3_000, 3, Vec3::splat(-2.0), Vec3::splat(12.0));
    let spawned: Vec<Ray> = spawned_rays(&accel, &seeds, 4).into_iter().map(|(_, r)| r).collect();
    total += check_against_brute(&accel, &spawned);
    // degenerate mesh
    let accel = Accel::build(vec![Shape::mesh(degenerate_mesh()).unwrap()]);
    assert!(accel.stats().degenerate_triangles > 0);
    total += check_against_brute(&accel, &random_rays(30_000, 5, Vec3::new(-1.0, -1.0, -3.0), Vec3::new(11.0, 11.0, 3.0)));
    total += check_against_brute(&accel, &edge_rays(accel.shapes(), 30_000, 6));
    let seeds = random_rays(10_000, 7, Vec3::new(-1.0, -1.0, -3.0), Vec3::new(11.0, 11.0, 3.0));
    let spawned: Vec<Ray> = spawned_rays(&accel, &seeds, 8).into_iter().map(|(_, r)| r).collect();
    total += check_against_brute(&accel, &spawned);
    // a mix of analytic shapes and meshes
    let accel = Accel::build(mixed_scene(1.0, 0.0));
    total += check_against_brute(&accel, &random_rays(30_000, 9, Vec3::splat(-2.0), Vec3::splat(12.0)));
    total += check_against_brute(&accel, &edge_rays(accel.shapes(), 10_000, 10));
    let seeds = random_rays(10_000, 11, Vec3::splat(-2.0), Vec3::splat(12.0));
    let spawned: Vec<Ray> = spawned_rays(&accel, &seeds, 12).into_iter().map(|(_, r)| r).collect();
    total += check_against_brute(&accel, &spawned);
    assert!(total >= 100_000, "{total}");
}

#[test]
fn geometry_accel_invalid_rays_and_empty_scenes_do_not_panic() {
    let accel = Accel::build(mixed_scene(1.0, 0.0));
    for r in [
        Ray::new(Vec3::NAN, Vec3::X),
        Ray::new(Vec3::ZERO, Vec3::new(f32::NAN, 1.0, 0.0)),
        Ray::new(Vec3::ZERO, Vec3::ZERO),
        Ray::with_t_max(Vec3::ZERO, Vec3::X, f32::NAN),
        Ray::new(Vec3::splat(f32::INFINITY), Vec3::X),
    ] {
        assert!(accel.intersect(&r).is_none() && !accel.occluded(&r));
        // A batch with an invalid ray says so, and still answers the valid ones.
        let good = Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z);
        let rays = [good, r, good];
        let mut batch = Collect { rays: &rays, nearest: vec![], hits: vec![], blocked: vec![] };
        assert!(!accel.nearest_each(3, &mut batch) && !accel.intersect_each(3, &mut batch) && !accel.occluded_each(3, &mut batch));
        assert_eq!(batch.nearest, vec![(0, accel.nearest(&good)), (1, None), (2, accel.nearest(&good))]);
        assert_eq!(batch.blocked, vec![(0, accel.occluded(&good)), (1, false), (2, accel.occluded(&good))]);
        assert_eq!(batch.hits, vec![(0, accel.intersect(&good)), (1, None), (2, accel.intersect(&good))]);
    }
    let empty = Accel::build(vec![]);
    assert!(empty.intersect(&Ray::new(Vec3::ZERO, Vec3::X)).is_none());
    let all_degenerate = TriangleMesh { positions: vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0], indices: vec![[0, 1, 2], [0, 0, 0]], ..Default::default() };
    let a = Accel::build(vec![Shape::mesh(all_degenerate).unwrap()]);
    assert!(a.intersect(&Ray::new(Vec3::new(0.5, 0.0, 1.0), -Vec3::Z)).is_none());
    assert!(Shape::mesh(TriangleMesh { positions: vec![Vec3::ZERO], indices: vec![[0, 1, 2]], ..Default::default() }).is_err());
    let s = a.stats().to_string();
    assert!(s.contains("2 degenerate"), "{s}");
}

/// A closed UV sphere with shared vertices (poles as single vertices).
fn uv_sphere(n_theta: u32, n_phi: u32) -> TriangleMesh {
    let mut m = TriangleMesh::default();
    m.positions.push(Vec3::Z);
    for i in 1..n_theta {
        let th = std::f32::consts::PI * i as f32 / n_theta as f32;
        for j in 0..n_phi {
            let ph = std::f32::consts::TAU * j as f32 / n_phi as f32;
            m.positions.push(Vec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()));
        }
    }
    m.positions.push(-Vec3::Z);
    let ring = |i: u32, j: u32| 1 + (i - 1) * n_phi + j % n_phi;
    let south = m.positions.len() as u32 - 1;
    for j in 0..n_phi {
        m.indices.push([0, ring(1, j), ring(1, j + 1)]);
        m.indices.push([south, ring(n_theta - 1, j + 1), ring(n_theta - 1, j)]);
    }
    for i in 1..n_theta - 1 {
        for j in 0..n_phi {
            m.indices.push([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)]);
            m.indices.push([ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)]);
        }
    }
    m
}

#[test]
fn geometry_accel_is_watertight_at_edges_and_vertices() {
    let mut rng = Pcg32::new(21, 1);
    for (mesh, inner) in [(uv_sphere(60, 90), 0.8f32), (TriangleMesh::cube(), 0.95)] {
        let big = transformed(mesh.clone(), &Transform::translate(Vec3::splat(1000.0)).compose(&Transform::scale(Vec3::splat(37.0)).unwrap()));
        for (mesh, origin, scale) in [(mesh, Vec3::ZERO, 1.0f32), (big, Vec3::splat(1000.0), 37.0)] {
            let accel = Accel::build(vec![Shape::mesh(mesh.clone()).unwrap()]);
            let mut leaks = 0;
            let mut n = 0;
            for tri in &mesh.indices {
                let v = tri.map(|i| mesh.positions[i as usize]);
                for k in 0..3 {
                    let (a, b) = (v[k], v[(k + 1) % 3]);
                    for target in [a, a + (b - a) * 0.5, a + (b - a) * rng.next_f32()] {
                        // from inside, and from outside through the target into the inside
                        let inside = origin + (rand3(&mut rng) - 0.5) * inner * scale;
                        let outside = target + (target - inside).normalize() * 3.0 * scale;
                        for o in [inside, outside] {
                            n += 1;
                            if accel.intersect(&Ray::new(o, target - o)).is_none() {
                                if leaks < 3 {
                                    eprintln!("leak {o:?} -> {target:?} brute {:?}", accel.intersect_brute(&Ray::new(o, target - o)).map(|h| h.t));
                                }
                                leaks += 1;
                            }
                        }
                    }
                }
            }
            assert_eq!(leaks, 0, "{leaks} of {n} rays leaked through edges/vertices (scale {scale}, {} tris)", mesh.indices.len());
        }
    }
}

#[test]
fn geometry_accel_spawned_rays_do_not_self_intersect() {
    for (scale, offset) in [(1.0f32, 0.0f32), (1e4, 1e4)] {
        let accel = Accel::build(mixed_scene(scale, offset));
        let lo = Vec3::splat(offset - 2.0 * scale);
        let hi = Vec3::splat(offset + 12.0 * scale);
        let seeds = random_rays(60_000, 31, lo, hi);
        let mut rng = Pcg32::new(33, 2);
        let mut tested = 0;
        let mut bad = vec![];
        for r in &seeds {
            let Some(h) = accel.intersect(r) else { continue };
            for side in [1.0f32, -1.0] {
                // direction in the hemisphere of ±n_geo
                let mut d = rand_dir(&mut rng);
                if d.dot(h.n_geo) * side < 0.0 {
                    d = -d;
                }
                let ray = h.spawn_ray(d);
                tested += 1;
                if let Some(h2) = accel.intersect(&ray) {
                    let planar = !matches!(accel.shapes()[h.shape as usize], Shape::Sphere(_) | Shape::Cylinder(_));
                    let same = (h2.shape, h2.prim) == (h.shape, h.prim);
                    if same && (planar || h2.t * d.length() < 1e-3 * scale) {
                        bad.push(format!("shape {} prim {} re-hit at t = {:e} (side {side})", h.shape, h.prim, h2.t));
                    }
                }
                // shadow rays back to the surface point that spawned the seed ray
                let to = h.spawn_ray_to(r.o);
                let _ = accel.occluded(&to);
            }
        }
        assert!(tested > 10_000, "{tested}");
        assert!(bad.is_empty(), "scale {scale}: {} of {tested} self-hits, e.g. {:?}", bad.len(), &bad[..bad.len().min(5)]);
    }
}

#[test]
fn geometry_accel_hit_records() {
    // mesh with normals and uvs: the rectangle, hit at its centre
    let accel = Accel::build(vec![Shape::mesh(TriangleMesh::rectangle()).unwrap(), Shape::Sphere(Sphere::new(Vec3::new(0.0, 0.0, -5.0), 1.0).unwrap())]);
    let h = accel.intersect(&Ray::new(Vec3::new(0.5, -0.5, 2.0), -Vec3::Z)).unwrap();
    assert_eq!((h.shape, h.t), (0, 2.0));
    assert!((h.uv - Vec2::new(0.75, 0.25)).length() < 1e-6 && h.n_geo == Vec3::Z && h.n_shading == Vec3::Z);
    let h = accel.intersect(&Ray::new(Vec3::new(0.3, 0.0, -1.0), -Vec3::Z)).unwrap();
    assert_eq!(h.shape, 1);
    assert!((h.p - Vec3::new(0.0, 0.0, -4.0)).length() > 0.0);
    let h = accel.intersect(&Ray::new(Vec3::new(0.0, 0.0, 0.5), -Vec3::Z)).unwrap();
    assert_eq!(h.shape, 0);
    let h2 = accel.intersect(&h.spawn_ray(-Vec3::Z)).unwrap();
    assert_eq!(h2.shape, 1);
    assert!((h2.t - 4.0).abs() < 1e-4 && (h2.n_geo - Vec3::Z).length() < 1e-5 && (h2.uv.y - 0.0).abs() < 1e-3);
    assert!(!accel.occluded(&h.spawn_ray_to(h2.p)) && accel.occluded(&Ray::new(Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 0.0, -10.0))));
    let st = accel.stats();
    assert_eq!(st.primitives, 3);
    assert!(st.nodes >= 2 && st.sah_cost > 0.0);
    assert!(accel.bounds().contains(Vec3::new(0.0, 0.0, -5.5), 0.0));
}

// ---------------------------------------------------------------- instancing

/// `s` moved by `t` as a scene would flatten it (meshes re-transformed, the analytic shapes'
/// transforms composed; spheres under uniform scales only).
fn flattened(s: &Shape, t: &Transform) -> Shape {
    match s {
        Shape::Mesh(m) => Shape::mesh(transformed(m.mesh().clone(), t)).unwrap(),
        Shape::Sphere(sp) => {
            let unit = Sphere::from_transform(&t.compose(&Transform::translate(sp.center))).unwrap();
            Shape::Sphere(Sphere { frame: unit.frame * sp.frame, ..Sphere::new(unit.center, unit.radius * sp.radius).unwrap() })
        }
        Shape::Disk(d) => Shape::Disk(Disk::new(t.compose(&d.to_world))),
        Shape::Cylinder(c) => Shape::Cylinder(Cylinder::from_transform(t.compose(&c.to_world))),
        Shape::SdfGrid(g) => Shape::SdfGrid(std::sync::Arc::new(g.transformed(t).unwrap())),
        Shape::Ellipsoids(e) => Shape::Ellipsoids(std::sync::Arc::new(e.transformed(t).unwrap())),
        Shape::LinearCurve(c) => Shape::LinearCurve(c.transformed(t).unwrap()),
        Shape::BSplineCurve(c) => Shape::BSplineCurve(c.transformed(t).unwrap()),
    }
}

/// Object-space groups: every kind of shape (one mesh above SMALL_MESH), and one without
/// spheres (for non-uniform scales, which only instancing can apply to a sphere).
fn instance_groups() -> Vec<Vec<Shape>> {
    let rot = |axis: Vec3, deg: f32| Transform::rotate(axis, deg).unwrap();
    let all = vec![
        Shape::mesh(TriangleMesh::cube()).unwrap(),
        Shape::Sphere(Sphere::new(Vec3::new(1.5, 0.3, -0.2), 0.7).unwrap()),
        Shape::Disk(Disk::new(Transform::translate(Vec3::new(0.0, 0.0, 1.6)).compose(&rot(Vec3::X, 20.0)))),
        Shape::Cylinder(Cylinder::new(Vec3::new(-1.8, 0.0, -1.0), Vec3::new(-1.5, 0.4, 1.0), 0.4).unwrap()),
        Shape::mesh(transformed(soup(1100, 21), &Transform::translate(Vec3::splat(-1.5)).compose(&Transform::scale(Vec3::splat(0.3)).unwrap()))).unwrap(),
    ];
    let no_spheres = vec![
        Shape::mesh(transformed(TriangleMesh::rectangle(), &rot(Vec3::Y, 30.0))).unwrap(),
        Shape::Cylinder(Cylinder::new(Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0), 0.5).unwrap()),
        Shape::Disk(Disk::new(Transform::translate(Vec3::new(0.0, 1.0, 0.0)))),
        Shape::mesh(transformed(TriangleMesh::cube(), &Transform::scale(Vec3::splat(0.4)).unwrap())).unwrap(),
    ];
    vec![all, no_spheres]
}

/// Instances of `instance_groups` scattered over [0, 12]³ (group 1 with non-uniform scales).
fn instance_list(n: usize, seed: u64) -> Vec<(u32, Transform)> {
    let mut rng = Pcg32::new(seed, 41);
    (0..n)
        .map(|k| {
            let g = (k % 2) as u32;
            let scale = if g == 0 { Vec3::splat(0.3 + rng.next_f32()) } else { Vec3::new(0.3, 0.3, 0.3) + rand3(&mut rng) * 1.2 };
            let t = Transform::translate(rand3(&mut rng) * 12.0)
                .compose(&Transform::rotate(rand_dir(&mut rng), rng.next_f32() * 360.0).unwrap())
                .compose(&Transform::scale(scale).unwrap());
            (g, t)
        })
        .collect()
}

#[test]
fn geometry_accel_instances_match_brute_force_and_the_flattened_scene() {
    let groups = instance_groups();
    let instances = instance_list(40, 3);
    let own = vec![
        Shape::mesh(transformed(soup(1200, 5), &Transform::scale(Vec3::splat(1.2)).unwrap())).unwrap(),
        Shape::Sphere(Sphere::new(Vec3::splat(6.0), 1.0).unwrap()),
    ];
    let accel = Accel::build_instanced(own.clone(), groups.clone(), instances.clone());
    let mut flat = own.clone();
    for (g, t) in &instances {
        flat.extend(groups[*g as usize].iter().map(|s| flattened(s, t)));
    }
    let flat = Accel::build(flat);
    assert_eq!(accel.shape_count(), flat.shapes().len());
    assert_eq!((accel.stats().instances, accel.stats().groups), (40, 2));
    assert!(accel.stats().to_string().contains("40 instances of 2 shape groups"));
    // ids resolve to the group's shape
    for id in 0..accel.shape_count() as u32 {
        let kind = |s: &Shape| std::mem::discriminant(s);
        assert_eq!(kind(accel.shape(id).unwrap()), kind(&flat.shapes()[id as usize]), "id {id}");
    }
    assert!(accel.shape(accel.shape_count() as u32).is_none() && accel.instance_of(0).is_none() && accel.instance_of(2) == Some((0, 0)));

    let mut rays = random_rays(12_000, 7, Vec3::splat(-2.0), Vec3::splat(14.0));
    let seeds = random_rays(4_000, 8, Vec3::splat(-2.0), Vec3::splat(14.0));
    rays.extend(spawned_rays(&accel, &seeds, 9).into_iter().map(|(_, r)| r));
    // the instanced traversal against its brute force (and portable, batch, paired queries)
    check_against_brute(&accel, &rays);
    // and against the same scene flattened: the same hit for every ray
    let mut bad = vec![];
    let mut hits = 0;
    for (i, r) in rays.iter().enumerate() {
        let (a, b) = (accel.intersect(r), flat.intersect(r));
        match (a, b) {
            (None, None) => {}
            (Some(a), Some(b)) => {
                hits += 1;
                // t to rounding: relative, or absolute in distance for the short rays that
                // start on a surface (the object-space origin carries M⁻¹'s rounding of o)
                let len = r.d.length();
                let near = |x: f32, y: f32| ((x - y) / y).abs() <= 1e-5 || (x - y).abs() * len <= 1e-5 * (1.0 + r.o.length());
                let rel = if near(a.t, b.t) { 0.0 } else { 1.0 };
                let tie = flat.intersect_one(r, a.shape, a.prim).is_some_and(|t| near(t, b.t));
                let same = (a.shape, a.prim) == (b.shape, b.prim);
                let close = |x: Vec3, y: Vec3, tol: f32| (x - y).length() <= tol * (1.0 + y.length());
                let scale = r.d.length() * b.t;
                if !(rel <= 1e-5 && (same || tie)) {
                    bad.push(format!("ray {i}: instanced {}/{}/{} flattened {}/{}/{}", a.t, a.shape, a.prim, b.t, b.shape, b.prim));
                } else if same
                    && !(close(a.p, b.p, 1e-5 * (1.0 + scale))
                        && close(a.n_geo, b.n_geo, 1e-3)
                        && close(a.n_shading, b.n_shading, 1e-3)
                        && a.bary.abs_diff_eq(b.bary, 1e-3))
                {
                    bad.push(format!("ray {i}: instanced {a:?}\nflattened {b:?}"));
                } else if same
                    && !matches!(accel.shape(a.shape), Some(Shape::Sphere(_)))
                    && !((a.uv - b.uv).length() < 1e-3 && close(a.dp_du, b.dp_du, 1e-3) && close(a.dp_dv, b.dp_dv, 1e-3))
                {
                    // (a flattened sphere keeps only centre and radius, its uv axes the world's;
                    // an instanced one's turn with the instance, as Mitsuba's sphere's to_world)
                    bad.push(format!("ray {i}: tangents {:?} {:?} vs {:?} {:?}", a.dp_du, a.dp_dv, b.dp_du, b.dp_dv));
                }
            }
            (a, b) => bad.push(format!("ray {i} {r:?}: instanced {:?} flattened {:?}", a.map(|h| (h.t, h.shape)), b.map(|h| (h.t, h.shape)))),
        }
        if accel.occluded(r) != flat.occluded(r) {
            bad.push(format!("ray {i}: occluded {} vs {}", accel.occluded(r), flat.occluded(r)));
        }
    }
    assert!(hits > 3_000, "{hits}");
    assert!(bad.is_empty(), "{} of {} rays differ, e.g.\n{}", bad.len(), rays.len(), bad[..bad.len().min(6)].join("\n"));
}

#[test]
fn geometry_accel_instanced_sphere_is_the_exact_ellipsoid() {
    // a sphere group instanced with translation, rotation and a non-uniform scale: the
    // ellipsoid M·S, hit distance and normal in closed form (f64)
    let (c0, r0) = (Vec3::new(0.2, -0.1, 0.3), 0.8f32);
    let group = vec![Shape::Sphere(Sphere::new(c0, r0).unwrap())];
    let transforms = [
        Transform::translate(Vec3::new(1.0, 2.0, -3.0))
            .compose(&Transform::rotate(Vec3::new(1.0, -2.0, 0.5), 37.0).unwrap())
            .compose(&Transform::scale(Vec3::new(2.5, 0.6, 1.3)).unwrap()),
        Transform::translate(Vec3::new(-4.0, 0.0, 1.0)).compose(&Transform::scale(Vec3::new(-1.0, 2.0, 0.5)).unwrap()), // mirrored
    ];
    let mut rng = Pcg32::new(5, 6);
    let mut tested = 0;
    for (j, t) in transforms.iter().enumerate() {
        let accel = Accel::build_instanced(vec![], vec![group.clone()], vec![(0, *t)]);
        let m = t.matrix.as_dmat4();
        let inv = m.inverse();
        let centre = m.transform_point3(c0.as_dvec3());
        for _ in 0..4000 {
            let o = centre + (rand_dir(&mut rng) * (4.0 + 3.0 * rng.next_f32())).as_dvec3();
            let target = m.transform_point3((c0 + rand_dir(&mut rng) * r0 * rng.next_f32().sqrt()).as_dvec3());
            let d = ((target - o) * (0.3 + 2.0 * rng.next_f64())).as_vec3();
            let ray = Ray::new(o.as_vec3(), d);
            // closed form: |M⁻¹(o + t d) − c₀|² = r₀², the nearest positive root
            let (oo, dd) = (inv.transform_point3(ray.o.as_dvec3()) - c0.as_dvec3(), inv.transform_vector3(ray.d.as_dvec3()));
            let (a, b, c) = (dd.dot(dd), 2.0 * oo.dot(dd), oo.dot(oo) - (r0 as f64).powi(2));
            let disc = b * b - 4.0 * a * c;
            let hit = accel.intersect(&ray);
            assert_eq!(hit.is_some(), accel.occluded(&ray));
            if disc < 0.0 || disc < 1e-6 * b * b {
                assert!(disc >= 0.0 || hit.is_none(), "instance {j}: hit {hit:?} where the ellipsoid is missed");
                continue; // grazing: not compared
            }
            let (t0, t1) = ((-b - disc.sqrt()) / (2.0 * a), (-b + disc.sqrt()) / (2.0 * a));
            let t_true = if t0 > 0.0 { t0 } else { t1 };
            let h = hit.unwrap_or_else(|| panic!("instance {j}: ray {ray:?} misses, t = {t_true}"));
            assert!(((h.t as f64 - t_true) / t_true).abs() < 2e-5, "instance {j}: t {} vs {t_true}", h.t);
            assert_eq!((h.shape, h.prim), (0, 0));
            let p_obj = oo + dd * t_true;
            let n_true = (inv.transpose().transform_vector3(p_obj)).normalize();
            assert!((h.n_geo.as_dvec3() - n_true).length() < 1e-4 && (h.n_shading - h.n_geo).length() < 1e-6, "instance {j}: n {} vs {n_true}", h.n_geo);
            let p_true = ray.o.as_dvec3() + ray.d.as_dvec3() * t_true;
            assert!((h.p.as_dvec3() - p_true).length() < 1e-4 * (1.0 + p_true.length()), "p {} vs {p_true}", h.p);
            // the rounding bound holds the distance to the exact surface (|M⁻¹p − c₀| = r₀)
            let x = inv.transform_point3(h.p.as_dvec3()) - c0.as_dvec3();
            let grad = inv.transpose().transform_vector3(x / x.length());
            let dist = (x.length() - r0 as f64).abs() / grad.length();
            assert!(dist <= h.n_geo.abs().dot(h.p_error) as f64, "instance {j}: {dist:e} off the surface, bound {:e}", h.n_geo.abs().dot(h.p_error));
            assert!(h.dp_du.dot(h.n_geo).abs() <= 1e-4 * h.dp_du.length() + 1e-6 && h.dp_dv.dot(h.n_geo).abs() <= 1e-4 * h.dp_dv.length() + 1e-6);
            // occlusion: blocked iff the hit lies before t_max
            let short = Ray::with_t_max(ray.o, ray.d, (t_true * (1.0 - 1e-3)) as f32);
            let long = Ray::with_t_max(ray.o, ray.d, (t_true * (1.0 + 1e-3)) as f32);
            assert!(!accel.occluded(&short) && accel.occluded(&long), "instance {j}: occlusion around t = {t_true}");
            // a spawned ray leaving outward does not re-hit its own surface
            if let Some(h2) = accel.intersect(&h.spawn_ray(h.n_geo)) {
                assert!(h2.t * h.n_geo.length() > 1e-3, "self-hit at {}", h2.t);
            }
            tested += 1;
        }
    }
    assert!(tested > 6000, "{tested}");
}

#[test]
fn geometry_accel_instances_cost_one_copy_plus_the_instances() {
    // 10⁴ instances of a 10⁵-triangle mesh: the group's hierarchy once, then a few hundred
    // bytes an instance (its record and its share of the top level)
    let mesh = Shape::mesh(uv_sphere(224, 224)).unwrap();
    assert!(mesh.primitive_count() >= 99_000, "{}", mesh.primitive_count());
    let one = Accel::build(vec![mesh.clone()]).stats().bytes;
    let n = 10_000;
    let mut rng = Pcg32::new(8, 8);
    let instances = (0..n)
        .map(|k| {
            let t = Transform::translate(Vec3::new((k % 100) as f32 * 3.0, 0.0, (k / 100) as f32 * 3.0))
                .compose(&Transform::rotate(rand_dir(&mut rng), 360.0 * rng.next_f32()).unwrap())
                .compose(&Transform::scale(Vec3::splat(0.5) + rand3(&mut rng)).unwrap());
            (0, t)
        })
        .collect();
    let accel = Accel::build_instanced(vec![], vec![vec![mesh]], instances);
    let st = accel.stats();
    let per_instance = (st.bytes - one) as f64 / n as f64;
    assert!(st.bytes > one && per_instance < 400.0, "{} bytes for one copy, {} for {n} instances: {per_instance:.0} an instance", one, st.bytes);
    assert_eq!((st.instances, st.groups, accel.shape_count()), (n, 1, n));
    // and they are all there: a ray down onto each instance's centre hits it
    for k in (0..n).step_by(97) {
        let c = Vec3::new((k % 100) as f32 * 3.0, 0.0, (k / 100) as f32 * 3.0);
        let h = accel.intersect(&Ray::new(c + Vec3::Y * 5.0, -Vec3::Y)).unwrap();
        assert_eq!(h.shape, k as u32);
    }
}
