//! Ray queries of `sdfgrid` against closed forms: a plane (a linear SDF, which trilinear
//! interpolation reproduces exactly, so hits and normals are exact) and a sphere (hits
//! within the trilinear interpolant's error bound), under a composed to_world; misses,
//! occlusion, rays from inside, grazing rays.

use std::sync::Arc;

use glam::{DVec3, Vec3};

use super::*;
use crate::geometry::{Accel, Ray, Shape};
use crate::mc::rng::Pcg32;

/// Values of `f` (unit-cube coordinates) at the nodes of a `res` grid.
fn sample(res: [usize; 3], f: impl Fn(DVec3) -> f64) -> Vec<f32> {
    let mut out = Vec::with_capacity(res[0] * res[1] * res[2]);
    for z in 0..res[2] {
        for y in 0..res[1] {
            for x in 0..res[0] {
                let u = DVec3::new(x as f64 / (res[0] - 1) as f64, y as f64 / (res[1] - 1) as f64, z as f64 / (res[2] - 1) as f64);
                out.push(f(u) as f32);
            }
        }
    }
    out
}

fn world() -> Transform {
    // translate · rotate · non-uniform scale, as an instance composes them
    Transform::translate(Vec3::new(0.3, -1.0, 2.0))
        .compose(&Transform::rotate(Vec3::new(1.0, 2.0, -0.5), 37.0).unwrap())
        .compose(&Transform::scale(Vec3::new(2.0, 1.5, 2.5)).unwrap())
}

fn accel_of(g: SdfGrid) -> Accel {
    Accel::build(vec![Shape::SdfGrid(Arc::new(g))])
}

/// A random direction and an origin outside the world box of the unit cube, aimed at a
/// point inside it.
fn random_ray(rng: &mut Pcg32, t: &Transform) -> Ray {
    let target = t.point(Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()));
    let w = loop {
        let v = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - Vec3::ONE;
        if v.length_squared() > 0.01 && v.length_squared() <= 1.0 {
            break v.normalize();
        }
    };
    Ray::new(target - 12.0 * w, w)
}

#[test]
fn geometry_sdfgrid_plane_hits_are_exact() {
    // f(u) = n·u − 0.45, n unit: the plane through the cube; anisotropic grid
    let n = DVec3::new(0.3, -0.5, 0.8).normalize();
    let res = [5, 7, 4];
    let data = sample(res, |u| n.dot(u) - 0.45);
    let tw = world();
    let lin = tw.matrix.as_dmat4();
    let (a, inv) = (glam::DAffine3::from_mat4(lin), glam::DAffine3::from_mat4(tw.inverse.as_dmat4()));
    // the world plane: {p : n·L(p) = 0.45}, L = to_world⁻¹; world normal ∝ L_linᵀ n
    let n_world = (inv.matrix3.transpose() * n).normalize();
    for mode in [SdfNormals::Analytic, SdfNormals::Smooth] {
        let accel = accel_of(SdfGrid::new(res, data.clone(), tw, mode).unwrap());
        let mut rng = Pcg32::new(5, 9);
        let (mut hits, mut smooth_checked) = (0, 0);
        for _ in 0..4000 {
            let ray = random_ray(&mut rng, &tw);
            // closed form: n·L(o + t d) = 0.45, clipped to the unit cube
            let (o, d) = (inv.transform_point3(ray.o.as_dvec3()), inv.matrix3 * ray.d.as_dvec3());
            let t = (0.45 - n.dot(o)) / n.dot(d);
            let u = o + t * d;
            let inside = t > 0.0 && u.min_element() > 1e-4 && u.max_element() < 1.0 - 1e-4;
            let margin = u.min_element().abs().min((u.max_element() - 1.0).abs());
            let h = accel.intersect(&ray);
            assert_eq!(accel.occluded(&ray), h.is_some());
            match h {
                Some(h) => {
                    assert!(inside || margin < 1e-4, "hit outside the cube at {u}");
                    assert!(((h.t as f64) - t).abs() <= 1e-5 * t, "t {} vs {t}", h.t);
                    assert!((h.p.as_dvec3() - a.transform_point3(u)).length() < 1e-4);
                    assert!((h.n_geo.as_dvec3() - n_world).length() < 1e-5, "{} vs {n_world}", h.n_geo);
                    assert_eq!(h.uv, glam::Vec2::ZERO);
                    if mode == SdfNormals::Analytic {
                        assert_eq!(h.n_shading, h.n_geo);
                    } else {
                        // all voxel gradients agree inside (Mitsuba's clamped lookup changes
                        // the voxels past the upper end, so only interior hits are exact)
                        let v = u * DVec3::new(4.0, 6.0, 3.0);
                        if v.min_element() > 0.5 && (v - DVec3::new(4.0, 6.0, 3.0)).max_element() < -0.5 {
                            assert!((h.n_shading.as_dvec3() - n_world).length() < 1e-5, "{} vs {n_world}", h.n_shading);
                            smooth_checked += 1;
                        }
                    }
                    hits += 1;
                }
                None => assert!(!inside || margin < 1e-4, "missed the plane at {u} (t {t})"),
            }
        }
        assert!(hits > 800, "{hits}");
        assert!(mode == SdfNormals::Analytic || smooth_checked > 100, "{smooth_checked}");
    }
}

#[test]
fn geometry_sdfgrid_sphere_within_interpolation_error() {
    // f = |u − c| − r on a 33³ grid: the trilinear interpolant differs from f by at most
    // (h²/8)·Σ_k |∂²f/∂u_k²| ≤ (h²/8)·2/ρ (ρ ≥ r − √3 h the distance to the centre over the
    // voxel), so the surface by δ = that bound (|∇f| = 1) and the hit t by δ/cos θ.
    let (c, r) = (DVec3::splat(0.5), 0.3);
    let res = [33; 3];
    let h = 1.0 / 32.0;
    let data = sample(res, |u| (u - c).length() - r);
    let delta = h * h / 8.0 * 2.0 / (r - 3f64.sqrt() * h);
    let tw = Transform::translate(Vec3::new(1.0, 2.0, 3.0)).compose(&Transform::scale(Vec3::splat(2.0)).unwrap());
    let accel = accel_of(SdfGrid::new(res, data, tw, SdfNormals::Smooth).unwrap());
    let analytic = accel_of(SdfGrid::new(res, sample(res, |u| (u - c).length() - r), tw, SdfNormals::Analytic).unwrap());
    let centre = DVec3::new(2.0, 3.0, 4.0);
    let mut rng = Pcg32::new(11, 3);
    let (mut worst_t, mut worst_n, mut worst_na) = (0.0f64, 0.0f64, 0.0f64);
    let mut hits = 0;
    for _ in 0..3000 {
        // rays aimed within 0.45 (world) of the centre: cos θ ≥ √(1 − (0.45/0.6)²) ≈ 0.66
        let w = loop {
            let v = DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()) * 2.0 - DVec3::ONE;
            if v.length_squared() > 0.01 && v.length_squared() <= 1.0 {
                break v.normalize();
            }
        };
        let off = loop {
            let v = DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()) * 2.0 - DVec3::ONE;
            if v.length_squared() <= 1.0 {
                break (v - w * w.dot(v)) * 0.45;
            }
        };
        let o = centre + off - 5.0 * w;
        let ray = Ray::new(o.as_vec3(), w.as_vec3());
        // exact sphere, world radius 0.6
        let oc = o - centre;
        let b = oc.dot(w);
        let disc = b * b - (oc.length_squared() - 0.36);
        let t_exact = -b - disc.sqrt();
        let p = o + t_exact * w;
        let n_exact = (p - centre) / 0.6;
        let cos = n_exact.dot(-w);
        let hit = accel.intersect(&ray).expect("hits the sphere");
        assert!(accel.occluded(&ray));
        // world δ is 2δ (the scale)
        let err = (hit.t as f64 - t_exact).abs() * cos / (2.0 * delta);
        worst_t = worst_t.max(err);
        worst_n = worst_n.max((hit.n_shading.as_dvec3() - n_exact).length());
        let ha = analytic.intersect(&ray).unwrap();
        assert_eq!(ha.t, hit.t);
        assert_eq!(ha.n_geo, hit.n_geo);
        worst_na = worst_na.max((ha.n_geo.as_dvec3() - n_exact).length());
        hits += 1;
    }
    assert!(worst_t <= 1.0, "hit error {worst_t} of the bound (δ = {delta})");
    // normals: the gradient of the interpolant is within O(h·|Hessian|) of the exact one
    // (analytic: h/ρ·√3); the smooth blend is closer
    let bound = 3f64.sqrt() * h / (r - 3f64.sqrt() * h);
    assert!(worst_na <= bound, "analytic normal error {worst_na} > {bound}");
    assert!(worst_n <= worst_na, "smooth normal error {worst_n} > analytic {worst_na}");
    eprintln!("sphere: {hits} hits, worst t error {worst_t:.3} of the bound, normal errors analytic {worst_na:.4} smooth {worst_n:.4}");
    // from the centre: every ray leaves the solid through the surface (no culling)
    for k in 0..200 {
        let a = k as f64 * 0.61;
        let w = DVec3::new(a.cos() * (1.0 - (k as f64 / 200.0).powi(2)).sqrt(), a.sin() * (1.0 - (k as f64 / 200.0).powi(2)).sqrt(), k as f64 / 200.0);
        let h = accel.intersect(&Ray::new(centre.as_vec3(), w.as_vec3())).expect("from inside");
        assert!((h.t as f64 - 0.6).abs() <= 2.0 * delta * 1.0001, "{}", h.t);
        assert!(h.n_geo.as_dvec3().dot(w) > 0.9, "outward normal");
    }
}

#[test]
fn geometry_sdfgrid_misses_grazing_and_limits() {
    // the plane z = 0.5 in the unit cube (f = z − 0.5)
    let res = [3, 3, 5];
    let g = SdfGrid::new(res, sample(res, |u| u.z - 0.5), Transform::default(), SdfNormals::Smooth).unwrap();
    assert_eq!(g.surface_voxel_count(), 2 * 2 * 2); // the voxels on either side of z = ½ touch it
    let accel = accel_of(g);
    let ray = |o: Vec3, d: Vec3| Ray::new(o, d);
    // beside the cube; away from it; t_max short of the plane
    assert!(accel.intersect(&ray(Vec3::new(2.0, 0.5, 2.0), Vec3::new(0.0, 0.0, -1.0))).is_none());
    assert!(accel.intersect(&ray(Vec3::new(0.5, 0.5, 2.0), Vec3::new(0.0, 0.0, 1.0))).is_none());
    let down = Ray::with_t_max(Vec3::new(0.5, 0.5, 2.0), Vec3::new(0.0, 0.0, -1.0), 1.49);
    assert!(accel.intersect(&down).is_none() && !accel.occluded(&down));
    let down = Ray::with_t_max(Vec3::new(0.5, 0.5, 2.0), Vec3::new(0.0, 0.0, -1.0), 1.51);
    assert_eq!(accel.intersect(&down).map(|h| h.t), Some(1.5));
    // from below (inside the solid): the surface is met going up, with the normal +z
    let h = accel.intersect(&ray(Vec3::new(0.25, 0.75, 0.1), Vec3::Z)).unwrap();
    assert!((h.t - 0.4).abs() < 1e-6 && (h.n_geo - Vec3::Z).length() < 1e-6);
    // grazing: parallel just above and below: no hit; no panic on axis-parallel rays
    for z in [0.5001f32, 0.4999] {
        assert!(accel.intersect(&ray(Vec3::new(-1.0, 0.3, z), Vec3::X)).is_none());
        assert!(accel.intersect(&ray(Vec3::new(-1.0, 0.3, z), Vec3::new(1.0, 0.7, 0.0))).is_none());
    }
    // nearly grazing, descending slowly: hits at the exact crossing
    let d = Vec3::new(1.0, 0.0, -0.001);
    let h = accel.intersect(&ray(Vec3::new(-0.2, 0.4, 0.5004), d)).unwrap();
    assert!((h.t - 0.4).abs() < 1e-4, "{}", h.t);
    // bad input
    assert!(SdfGrid::new([1, 3, 3], vec![0.0; 9], Transform::default(), SdfNormals::Smooth).unwrap_err().contains("at least 2"));
    assert!(SdfGrid::new([2, 2, 2], vec![0.0; 7], Transform::default(), SdfNormals::Smooth).unwrap_err().contains("7 values"));
    assert!(SdfGrid::new([2, 2, 2], vec![1.0; 8], Transform::default(), SdfNormals::Smooth).unwrap_err().contains("no voxel with surface"));
    let mut nan = vec![1.0; 8];
    nan[3] = f32::NAN;
    assert!(SdfGrid::new([2, 2, 2], nan, Transform::default(), SdfNormals::Smooth).unwrap_err().contains("finite"));
}

#[test]
fn geometry_sdfgrid_matches_mitsuba_ray_queries() {
    // Mitsuba 3.9.1 (scalar_rgb): its test04 grid (a diagonal plane through the 2³ cube),
    // translated by (−0.5, 0.5, 0.2), rays (x, y, 3) + t (0, 0, −1): t = 2 + y, n = (0, 1, 1)/√2
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let data = [-s, -s, 0.0, 0.0, 0.0, 0.0, s, s].map(|v| v as f32).to_vec();
    let tr = Vec3::new(-0.5, 0.5, 0.2);
    for mode in [SdfNormals::Analytic, SdfNormals::Smooth] {
        let accel = accel_of(SdfGrid::new([2, 2, 2], data.clone(), Transform::translate(tr), mode).unwrap());
        for i in 0..10 {
            for j in 0..10 {
                let (x, y) = (-2.0 + 4.0 * i as f32 / 9.0, -2.0 + 4.0 * j as f32 / 9.0);
                let ray = Ray::new(tr + Vec3::new(x, y, 3.0), -Vec3::Z);
                let inside = (0.0..=1.0).contains(&x) && (0.0..=1.0).contains(&y);
                assert_eq!(accel.occluded(&ray), inside, "({x}, {y})");
                if let Some(h) = accel.intersect(&ray) {
                    assert!((h.t - (2.0 + y)).abs() < 1e-5);
                    let n = Vec3::new(0.0, 1.0, 1.0).normalize();
                    assert!((h.n_geo - n).length() < 1e-5, "{}", h.n_geo);
                    if mode == SdfNormals::Analytic {
                        assert_eq!(h.n_shading, h.n_geo);
                    }
                }
            }
        }
    }
}

#[test]
fn geometry_sdfgrid_torus_matches_mitsuba() {
    // Mitsuba 3.9.1 (llvm_ad_rgb) on the shared torus grid (40³), identity to_world, rays
    // (x, y, −2) + t (0, 0, 1): t, geometric normal, smooth shading normal
    let Some(path) = montelux_testdata::shared("mitsuba-tests/docs/scenes/sdfgrid/torus_sdfgrid.vol") else { return };
    let vol = crate::scene::volumes::gridvolume::load_vol(&path, crate::scene::load_options::Interrupt::NEVER).unwrap();
    type Case = ([f32; 2], f32, [f32; 3], [f32; 3]);
    let cases: [Case; 3] = [
        ([0.5, 0.5], 2.15592, [-0.035_757_2, -0.127_241, -0.991_227], [-0.035_643_7, -0.126_837, -0.991_283]),
        ([0.4, 0.45], 2.19602, [-0.264_802, -0.616_796, -0.741_244], [-0.263_901, -0.619_111, -0.739_634]),
        ([0.3, 0.5], 2.22596, [-0.592_956, -0.125_618, -0.795_376], [-0.590_989, -0.127_403, -0.796_556]),
    ];
    let accel = accel_of(SdfGrid::new(vol.res, vol.data, Transform::default(), SdfNormals::Smooth).unwrap());
    for ([x, y], t, n, ns) in cases {
        let h = accel.intersect(&Ray::new(Vec3::new(x, y, -2.0), Vec3::Z)).expect("hit");
        // Mitsuba stops its regula falsi at 1e-5
        assert!((h.t - t).abs() < 2e-5, "({x}, {y}): t {} vs {t}", h.t);
        assert!((h.n_geo - Vec3::from(n)).length() < 1e-4, "({x}, {y}): n {} vs {n:?}", h.n_geo);
        assert!((h.n_shading - Vec3::from(ns)).length() < 1e-4, "({x}, {y}): shading n {} vs {ns:?}", h.n_shading);
    }
}
