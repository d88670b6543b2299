//! Build the BVH of a displaced UV sphere (the ray-tracing benchmark's mesh) several
//! times, for profiling the build: `cargo run --release --example profile_build --
//! [n (n×n quads, 2n² triangles; default 1000)] [repetitions]`.
use std::time::Instant;

use glam::Vec3;
use montelux::geometry::{Accel, Shape, TriangleMesh};

fn displaced_sphere(n: u32) -> TriangleMesh {
    let mut m = TriangleMesh::default();
    let r = |th: f32, ph: f32| 1.0 + 0.04 * (13.0 * th).sin() * (17.0 * ph).cos() + 0.015 * (61.0 * th + 5.0 * ph).sin();
    for i in 0..=n {
        let th = std::f32::consts::PI * i as f32 / n as f32;
        for j in 0..n {
            let ph = std::f32::consts::TAU * j as f32 / n as f32;
            m.positions.push(r(th, ph) * Vec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()));
        }
    }
    let v = |i: u32, j: u32| i * n + j % n;
    for i in 0..n {
        for j in 0..n {
            m.indices.push([v(i, j), v(i + 1, j), v(i + 1, j + 1)]);
            m.indices.push([v(i, j), v(i + 1, j + 1), v(i, j + 1)]);
        }
    }
    m
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: u32 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(1000);
    let reps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(5);
    let shape = Shape::mesh(displaced_sphere(n)).expect("valid mesh");
    let tris = 2.0 * (n as f64) * (n as f64);
    for _ in 0..reps {
        let start = Instant::now();
        let accel = Accel::build(vec![shape.clone()]);
        let s = start.elapsed().as_secs_f64();
        println!("{:.0} triangles: {:.3} s = {:.2} M tris/s (own build_seconds {:.3})", tris, s, tris / s / 1e6, accel.stats().build_seconds);
        if reps == 1 {
            println!("{}", accel.stats());
        }
    }
}
