//! BVH build and traversal throughput: a ≥ 1M-triangle displaced sphere and a Cornell-box
//! made of TriangleMesh::cube/rectangle. Build: triangles/s (best of 3). Traversal: Mrays/s
//! for camera rays (closest hit), shadow rays (occlusion towards a light point) and diffuse
//! bounce rays (closest hit, cosine-distributed from the camera hits), one thread and all
//! threads (rayon), closest hits also two at a time (`Accel::intersect2`); one thread is
//! timed by its CPU time. Run: cargo bench -p montelux-bench --bench bvh
//! (BVH_BENCH_ONE_THREAD=1: one thread only).

use std::hint::black_box;
use std::time::Instant;

use glam::{Vec2, Vec3};
use montelux::geometry::{Accel, Ray, Shape, Transform, TriangleMesh};
use montelux::mc::rng::Pcg32;
use rayon::prelude::*;

#[path = "common/displaced_sphere.rs"]
mod displaced_sphere;
use displaced_sphere::displaced_sphere;

fn placed(mut m: TriangleMesh, t: Transform) -> Shape {
    m.transform(&t);
    Shape::mesh(m).expect("valid mesh")
}

fn cornell_box() -> Vec<Shape> {
    let rect = TriangleMesh::rectangle;
    let tr = Transform::translate;
    let rot = |a: Vec3, d: f32| Transform::rotate(a, d).unwrap();
    let sc = |s: Vec3| Transform::scale(s).unwrap();
    vec![
        placed(rect(), tr(Vec3::new(0.0, -1.0, 0.0)).compose(&rot(Vec3::X, -90.0))), // floor
        placed(rect(), tr(Vec3::new(0.0, 1.0, 0.0)).compose(&rot(Vec3::X, 90.0))),   // ceiling
        placed(rect(), tr(Vec3::new(0.0, 0.0, -1.0))),                               // back
        placed(rect(), tr(Vec3::new(-1.0, 0.0, 0.0)).compose(&rot(Vec3::Y, 90.0))),  // left
        placed(rect(), tr(Vec3::new(1.0, 0.0, 0.0)).compose(&rot(Vec3::Y, -90.0))),  // right
        placed(rect(), tr(Vec3::new(0.0, 0.99, 0.0)).compose(&rot(Vec3::X, 90.0)).compose(&sc(Vec3::splat(0.25)))), // light
        placed(TriangleMesh::cube(), tr(Vec3::new(0.33, -0.7, 0.37)).compose(&rot(Vec3::Y, -17.0)).compose(&sc(Vec3::splat(0.3)))),
        placed(TriangleMesh::cube(), tr(Vec3::new(-0.33, -0.4, -0.28)).compose(&rot(Vec3::Y, 18.0)).compose(&sc(Vec3::new(0.3, 0.6, 0.3)))),
    ]
}

fn camera_rays(eye: Vec3, target: Vec3, fov_deg: f32, res: u32) -> Vec<Ray> {
    let cam = Transform::look_at(eye, target, Vec3::Y).unwrap();
    let h = (fov_deg.to_radians() * 0.5).tan();
    (0..res * res)
        .map(|k| {
            let (x, y) = ((k % res) as f32 + 0.5, (k / res) as f32 + 0.5);
            let d = Vec3::new(h * (1.0 - 2.0 * x / res as f32), h * (1.0 - 2.0 * y / res as f32), 1.0);
            Ray::new(eye, cam.vector(d).normalize())
        })
        .collect()
}

/// Shadow rays to a light point and cosine-weighted bounce rays from the camera hits.
fn secondary_rays(accel: &Accel, cam: &[Ray], light: Vec3) -> (Vec<Ray>, Vec<Ray>) {
    let mut rng = Pcg32::new(1, 1);
    let (mut shadow, mut bounce) = (vec![], vec![]);
    for r in cam {
        if let Some(h) = accel.intersect(r) {
            let n = if h.n_geo.dot(r.d) < 0.0 { h.n_geo } else { -h.n_geo };
            let jitter = Vec3::new(rng.next_f32() - 0.5, 0.0, rng.next_f32() - 0.5) * 0.4;
            shadow.push(h.spawn_ray_to(light + jitter));
            let u = Vec2::new(rng.next_f32(), rng.next_f32());
            let w = montelux::mc::warp::cosine_hemisphere(u.as_dvec2()).as_vec3();
            let (s, t) = n.any_orthonormal_pair();
            bounce.push(h.spawn_ray(s * w.x + t * w.y + n * w.z));
        }
    }
    (shadow, bounce)
}

/// CPU time of the calling thread: unlike wall time, it does not count the time other
/// jobs on a shared machine take the core away.
fn thread_cpu_seconds() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: a valid out-pointer for clock_gettime.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// Mrays/s, best of 3: one thread by its CPU time, all threads by wall time.
fn rate(rays: &[Ray], f: impl Fn(&Ray) -> bool + Sync, parallel: bool) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let (t, c) = (Instant::now(), thread_cpu_seconds());
        let hits = if parallel { rays.par_iter().with_min_len(512).filter(|r| f(r)).count() } else { rays.iter().filter(|r| f(r)).count() };
        black_box(hits);
        let took = if parallel { t.elapsed().as_secs_f64() } else { thread_cpu_seconds() - c };
        best = best.min(took);
    }
    rays.len() as f64 / best / 1e6
}

fn report(name: &str, shapes: Vec<Shape>, eye: Vec3, target: Vec3, fov: f32, light: Vec3) {
    let tris: usize = shapes.iter().map(|s| s.primitive_count()).sum();
    let mut best = f64::INFINITY;
    let mut accel = None;
    for _ in 0..3 {
        let copy = shapes.clone();
        let t = Instant::now();
        let a = Accel::build(copy);
        best = best.min(t.elapsed().as_secs_f64());
        accel = Some(a);
    }
    let accel = accel.unwrap();
    println!("\n{name}: {tris} triangles");
    println!("  {}", accel.stats());
    println!("  build: {:.3} s best of 3 = {:.2} M tris/s ({} threads)", best, tris as f64 / best / 1e6, rayon::current_num_threads());
    let cam = camera_rays(eye, target, fov, 512);
    let (shadow, bounce) = secondary_rays(&accel, &cam, light);
    let closest = |r: &Ray| accel.intersect(r).is_some();
    let occl = |r: &Ray| accel.occluded(r);
    println!("  {:<10} {:>8} {:>12} {:>12}", "rays", "count", "1 thread", "all threads");
    // Closest hits two at a time (interleaved traversals), as Scene.intersect traces them.
    let pairs = |r: &Ray, s: &Ray| accel.intersect2([r, s]).iter().filter(|h| h.is_some()).count();
    for (kind, rays) in [("camera", &cam), ("diffuse", &bounce)] {
        let st = rate_pairs(rays, &pairs, false);
        let mt = if one_thread_only() { f64::NAN } else { rate_pairs(rays, &pairs, true) };
        println!("  {:<10} {:>8} {:>9.2} Mr/s {:>9.2} Mr/s   (two at a time)", kind, rays.len(), st, mt);
    }
    for (kind, rays, f) in [("camera", &cam, &closest as &(dyn Fn(&Ray) -> bool + Sync)), ("shadow", &shadow, &occl), ("diffuse", &bounce, &closest)] {
        let st = rate(rays, f, false);
        let mt = if one_thread_only() { f64::NAN } else { rate(rays, f, true) };
        println!("  {:<10} {:>8} {:>9.2} Mr/s {:>9.2} Mr/s", kind, rays.len(), st, mt);
    }
}

/// As `rate`, for a query of two rays at once.
fn rate_pairs(rays: &[Ray], f: &(dyn Fn(&Ray, &Ray) -> usize + Sync), parallel: bool) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let (t, c) = (Instant::now(), thread_cpu_seconds());
        let hits: usize = if parallel {
            rays.par_chunks(2).with_min_len(256).map(|p| if let [a, b] = p { f(a, b) } else { 0 }).sum()
        } else {
            rays.chunks(2).map(|p| if let [a, b] = p { f(a, b) } else { 0 }).sum()
        };
        black_box(hits);
        let took = if parallel { t.elapsed().as_secs_f64() } else { thread_cpu_seconds() - c };
        best = best.min(took);
    }
    rays.len() as f64 / best / 1e6
}

/// BVH_BENCH_ONE_THREAD=1 skips the all-threads rates (quicker A/B runs on a shared machine).
fn one_thread_only() -> bool {
    std::env::var_os("BVH_BENCH_ONE_THREAD").is_some()
}

fn main() {
    let sphere = vec![Shape::mesh(displaced_sphere(512, 1024)).expect("valid mesh")];
    report("displaced sphere", sphere, Vec3::new(0.0, 0.3, 3.2), Vec3::ZERO, 45.0, Vec3::new(3.0, 4.0, 5.0));
    report("cornell box", cornell_box(), Vec3::new(0.0, 0.0, 3.9), Vec3::ZERO, 39.0, Vec3::new(0.0, 0.98, 0.0));
}
