//! Build the BVH of a displaced UV sphere (the ray-tracing benchmark's mesh) several
//! times, for profiling the build: `cargo run --release -p montelux-bench --example profile_build --
//! [n (n×n quads, 2n² triangles; default 1000)] [repetitions]`.
use std::time::Instant;

use montelux::geometry::{Accel, Shape};

#[path = "../benches/common/displaced_sphere.rs"]
mod displaced_sphere;
use displaced_sphere::displaced_sphere;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: u32 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(1000);
    let reps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(5);
    let shape = Shape::mesh(displaced_sphere(n, n)).expect("valid mesh");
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
