//! Ray queries of `ellipsoids` / `ellipsoidsmesh` against closed forms and against
//! Mitsuba 3.9.1 (scalar_rgb, `load_dict` with `centers`/`scales`/`quaternions` tensors):
//! exact hit distances and normals, back-face culling (rays from inside pass), occlusion,
//! misses, grazing rays.

use std::sync::Arc;

use glam::{DVec3, Quat};

use super::*;
use crate::geometry::{Accel, Ray, Shape};
use crate::mc::rng::Pcg32;

fn accel(items: Vec<Ellipsoid>, kind: ShellKind) -> Accel {
    Accel::build(vec![Shape::Ellipsoids(Arc::new(Ellipsoids::new(items, kind).unwrap()))])
}

/// Mitsuba's test scene: ellipsoid 0 at the origin, scales (1, 0.5, 0.25); ellipsoid 1 at
/// (0.5, 0, 0), scales 0.1; identity rotations; extent 1.
/// (origin, direction, t, normal, ellipsoid) of a ray query.
type Query = ([f32; 3], [f32; 3], f32, [f32; 3], u32);

fn mitsuba_pair() -> Vec<Ellipsoid> {
    vec![
        Ellipsoid::new(Vec3::ZERO, [0.0, 0.0, 0.0, 1.0], Vec3::new(1.0, 0.5, 0.25)),
        Ellipsoid::new(Vec3::new(0.5, 0.0, 0.0), [0.0, 0.0, 0.0, 1.0], Vec3::splat(0.1)),
    ]
}

#[test]
fn geometry_ellipsoids_match_mitsuba() {
    // (origin, direction, t, normal, ellipsoid) as Mitsuba 3.9.1 reports them
    let analytic: [Query; 6] = [
        ([-5.0, 0.0, 0.0], [1.0, 0.0, 0.0], 3.999_999_8, [-1.0, 0.0, 0.0], 0),
        // from inside ellipsoid 0: it is culled, ellipsoid 1 is hit
        ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 0.400_000_1, [-1.0, 0.0, 0.0], 1),
        ([0.0, -5.0, 0.0], [0.0, 1.0, 0.0], 4.500_001, [0.0, -1.0, 0.0], 0),
        ([0.0, 0.0, -5.0], [0.0, 0.0, 1.0], 4.749_985, [0.0, 0.0, -1.0], 0),
        ([0.5, 0.3, -5.0], [0.0, 0.0, 1.0], 4.843_872, [0.177_553, 0.426_126, -0.887_069], 0),
        ([0.3, 0.2, -5.0], [0.0, 0.0, 1.0], 4.783_476, [0.084_076_3, 0.224_203, -0.970_909], 0),
    ];
    let a = accel(mitsuba_pair(), ShellKind::Analytic);
    for (o, d, t, n, prim) in analytic {
        let ray = Ray::new(Vec3::from(o), Vec3::from(d));
        let h = a.intersect(&ray).unwrap_or_else(|| panic!("{o:?}"));
        assert!((h.t - t).abs() < 2e-5 * t, "{o:?}: t {} vs {t}", h.t);
        assert!((h.n_geo - Vec3::from(n)).length() < 2e-5 && h.n_shading == h.n_geo, "{o:?}: {}", h.n_geo);
        assert_eq!((h.prim, h.uv, h.dp_du), (prim, glam::Vec2::ZERO, Vec3::ZERO));
        assert!(a.occluded(&ray));
    }
    let mesh: [Query; 6] = [
        ([-5.0, 0.0, 0.0], [1.0, 0.0, 0.0], 3.981_917_9, [-0.934_169, 0.356_83, 0.0], 0),
        ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 0.398_191_8, [-0.982_246, 0.187_597, 0.0], 1),
        // off the shell's edges and vertices (where the face a ray meets is a tie)
        ([0.11, -5.0, 0.05], [0.0, 1.0, 0.0], 4.456_426, [0.066_767_2, -0.565_646, 0.821_941], 0),
        ([0.07, 0.05, -5.0], [0.0, 0.0, 1.0], 4.733_049, [0.080_562_1, -0.099_577, -0.991_763], 0),
        ([0.5, 0.3, -5.0], [0.0, 0.0, 1.0], 4.805_468, [0.224_065, 0.725_089, -0.651_185], 0),
        ([-0.3, 0.1, -5.0], [0.0, 0.0, 1.0], 4.766_793, [-0.080_562_1, 0.099_577, -0.991_763], 0),
    ];
    let m = accel(mitsuba_pair(), ShellKind::IcoSphere);
    for (o, d, t, n, prim) in mesh {
        let ray = Ray::new(Vec3::from(o), Vec3::from(d));
        let h = m.intersect(&ray).unwrap_or_else(|| panic!("{o:?}"));
        // Mitsuba's template is rounded to 6 digits (0.894425 for 2/√5 = 0.894427): vertices
        // differ by ~2·10⁻⁶ relative, the normals of the flattened (z scale 0.25) faces by
        // up to ~2·10⁻⁵
        assert!((h.t - t).abs() < 1e-5 * t, "{o:?}: t {} vs {t}", h.t);
        assert!((h.n_geo - Vec3::from(n)).length() < 5e-5, "{o:?}: {}", h.n_geo);
        assert_eq!(h.prim, prim);
        assert!(m.occluded(&ray));
    }
}

#[test]
fn geometry_ellipsoids_rotated_closed_form() {
    // a rotated, anisotropic ellipsoid; the hit solves |M⁻¹(p − c)| = 1, the normal is
    // ∝ the implicit function's gradient M⁻ᵀM⁻¹(p − c), and no earlier point is on it
    let e = Ellipsoid::new(
        Vec3::new(0.3, -0.2, 1.0),
        {
            let q = Quat::from_axis_angle(Vec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
            [q.x, q.y, q.z, q.w]
        },
        Vec3::new(0.7, 0.3, 1.2),
    );
    let a = accel(vec![e], ShellKind::Analytic);
    let inv = e.m.as_dmat3().inverse();
    let g = |p: DVec3| (inv * (p - e.center.as_dvec3())).length_squared() - 1.0;
    let mut rng = Pcg32::new(1, 2);
    let mut hits = 0;
    for _ in 0..5000 {
        let dir = loop {
            let v = DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()) * 2.0 - DVec3::ONE;
            if v.length_squared() > 0.01 && v.length_squared() <= 1.0 {
                break v.normalize();
            }
        };
        let target = e.center.as_dvec3() + DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()) * 2.4 - DVec3::splat(1.2);
        let o = target - 6.0 * dir;
        let ray = Ray::new(o.as_vec3(), dir.as_vec3());
        // closed form in f64: |u + t v|² = 1
        let (u, v) = (inv * (ray.o.as_dvec3() - e.center.as_dvec3()), inv * ray.d.as_dvec3());
        let (qa, qb, qc) = (v.length_squared(), 2.0 * u.dot(v), u.length_squared() - 1.0);
        let disc = qb * qb - 4.0 * qa * qc;
        let h = a.intersect(&ray);
        assert_eq!(h.is_some(), a.occluded(&ray));
        match h {
            Some(h) => {
                let t = (-qb - disc.sqrt()) / (2.0 * qa);
                assert!((h.t as f64 - t).abs() < 1e-5 * t, "{} vs {t}", h.t);
                assert!(g(h.p.as_dvec3()).abs() < 1e-5);
                let grad = (inv.transpose() * inv * (h.p.as_dvec3() - e.center.as_dvec3())).normalize();
                assert!((h.n_geo.as_dvec3() - grad).length() < 1e-5);
                assert!(h.n_geo.as_dvec3().dot(dir) < 0.0, "front face");
                hits += 1;
            }
            None => assert!(disc < 1e-9, "missed with discriminant {disc}"),
        }
        // from the hit point's far side inside: culled, no hit
        if disc > 1e-6 {
            let mid = o + dir * ((-qb) / (2.0 * qa));
            assert!(a.intersect(&Ray::new(mid.as_vec3(), dir.as_vec3())).is_none(), "inside rays pass");
        }
    }
    assert!(hits > 1000, "{hits}");
    // t_max short of the surface; grazing (tangent) rays: a hit only on their side
    let top = e.center + e.m * Vec3::Y;
    let tangent = (e.m * Vec3::X).normalize();
    let normal = (inv.transpose() * DVec3::Y).normalize().as_vec3();
    for (off, want) in [(1e-3f32, false), (-1e-3, true)] {
        let o = top + normal * off - tangent * 5.0;
        assert_eq!(a.intersect(&Ray::new(o, tangent)).is_some(), want, "offset {off}");
    }
    let r = Ray::with_t_max(e.center - Vec3::new(5.0, 0.0, 0.0), Vec3::X, 1.0);
    assert!(a.intersect(&r).is_none() && !a.occluded(&r));
}

#[test]
fn geometry_ellipsoidsmesh_shells() {
    // ico and box shells enclose what Mitsuba's scaling makes them enclose: vertices and
    // face centres at |v| ≥ 1 (their minimum exactly 1); faces wound outward
    for kind in [ShellKind::IcoSphere, ShellKind::Box] {
        let (v, f) = shell(kind);
        assert_eq!(f.len(), if kind == ShellKind::Box { 12 } else { 20 });
        let mut least = f32::MAX;
        for t in &f {
            let [a, b, c] = t.map(|i| v[i as usize]);
            let centre = (a + b + c) / 3.0;
            least = least.min(a.length()).min(b.length()).min(c.length()).min(centre.length());
            assert!((b - a).cross(c - a).dot(centre) > 0.0, "{kind:?}: inward face");
        }
        assert!((least - 1.0).abs() < 1e-6, "{kind:?}: {least}");
    }
    // a ray from inside an ellipsoid's shell passes it (back faces culled), from outside hits
    let e = vec![Ellipsoid::new(Vec3::ZERO, [0.0, 0.0, 0.0, 1.0], Vec3::new(1.0, 2.0, 0.5))];
    for kind in [ShellKind::IcoSphere, ShellKind::Box] {
        let a = accel(e.clone(), kind);
        let mut rng = Pcg32::new(4, 4);
        for _ in 0..500 {
            let d = Vec3::new(rng.next_f32() - 0.5, rng.next_f32() - 0.5, rng.next_f32() - 0.5).normalize();
            assert!(a.intersect(&Ray::new(Vec3::ZERO, d)).is_none() && !a.occluded(&Ray::new(Vec3::ZERO, d)));
            let h = a.intersect(&Ray::new(-10.0 * d, d)).expect("from outside");
            assert!(h.n_geo.dot(d) < 0.0 && h.prim == 0);
            assert_eq!((h.uv, h.dp_du.length() > 0.0), (h.bary, true));
        }
    }
}

#[test]
fn geometry_ellipsoids_transform_and_invalid() {
    // an instance's affine map keeps an ellipsoid exact (c ← T c, M ← A M)
    let e = Ellipsoids::new(vec![Ellipsoid::new(Vec3::ZERO, [0.0, 0.0, 0.0, 1.0], Vec3::ONE)], ShellKind::Analytic).unwrap();
    let t = Transform::translate(Vec3::new(1.0, 0.0, 0.0)).compose(&Transform::scale(Vec3::new(2.0, 1.0, 1.0)).unwrap());
    let moved = Accel::build(vec![Shape::Ellipsoids(Arc::new(e.transformed(&t).unwrap()))]);
    let h = moved.intersect(&Ray::new(Vec3::new(-5.0, 0.0, 0.0), Vec3::X)).unwrap();
    assert!((h.t - 4.0).abs() < 1e-5 && (h.n_geo + Vec3::X).length() < 1e-6);
    let h = moved.intersect(&Ray::new(Vec3::new(2.0, 0.0, -5.0), Vec3::Z)).unwrap();
    // x = 2 on the ellipse ((x − 1)/2)² + z² = 1: z = −√(3/4)
    assert!((h.t - (5.0 - 0.75f32.sqrt())).abs() < 1e-5);
    // flat or non-finite ellipsoids are left out; none at all is an error
    let flat = Ellipsoid::new(Vec3::ZERO, [0.0, 0.0, 0.0, 1.0], Vec3::new(1.0, 0.0, 1.0));
    let nan = Ellipsoid::new(Vec3::ZERO, [0.0, 0.0, 0.0, 1.0], Vec3::splat(f32::NAN));
    assert!(Ellipsoids::new(vec![flat, nan], ShellKind::Analytic).is_err());
    let a = accel(vec![flat, Ellipsoid::new(Vec3::new(3.0, 0.0, 0.0), [0.0, 0.0, 0.0, 1.0], Vec3::ONE)], ShellKind::IcoSphere);
    let h = a.intersect(&Ray::new(Vec3::new(-5.0, 0.0, 0.0), Vec3::X)).unwrap();
    assert_eq!(h.prim, 1);
}
