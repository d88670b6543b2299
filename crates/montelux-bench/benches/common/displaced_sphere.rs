//! The benchmarks' large mesh: a UV sphere of n_theta × n_phi quads (2·n_theta·n_phi
//! triangles) with its radius displaced by two sine waves (shared by `benches/bvh.rs` and
//! `examples/profile_build.rs`).

use glam::Vec3;
use montelux::geometry::TriangleMesh;

pub fn displaced_sphere(n_theta: u32, n_phi: u32) -> TriangleMesh {
    let mut m = TriangleMesh::default();
    let r = |th: f32, ph: f32| 1.0 + 0.04 * (13.0 * th).sin() * (17.0 * ph).cos() + 0.015 * (61.0 * th + 5.0 * ph).sin();
    for i in 0..=n_theta {
        let th = std::f32::consts::PI * i as f32 / n_theta as f32;
        for j in 0..n_phi {
            let ph = std::f32::consts::TAU * j as f32 / n_phi as f32;
            m.positions.push(r(th, ph) * Vec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()));
        }
    }
    let v = |i: u32, j: u32| i * n_phi + j % n_phi;
    for i in 0..n_theta {
        for j in 0..n_phi {
            m.indices.push([v(i, j), v(i + 1, j), v(i + 1, j + 1)]);
            m.indices.push([v(i, j), v(i + 1, j + 1), v(i, j + 1)]);
        }
    }
    m
}
