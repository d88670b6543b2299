//! Unidirectional path tracing: L = Σ_k throughput_k · (emission met by BSDF sampling,
//! MIS-weighted + next-event estimate from a light sample, MIS-weighted), the path extended
//! by BSDF sampling (throughput *= f cos θ / p). Power-heuristic MIS between the light
//! sample (p_light = pmf · p_ω) and the BSDF sample (p_bsdf) at every vertex, as Mitsuba 3's
//! `path`; emission met by a BSDF sample is weighted with pmf · p_ω of the light it meets
//! (or of the environment, for escaped rays). Depth counts segments: max_depth = 1 sees
//! emitters only, 2 adds direct light, −1 is unbounded. With hide_emitters a camera ray passes
//! through the area emitters it meets and shades what lies behind them, as Mitsuba 3 does. Russian roulette from rr_depth on: continue with q = min(max(T)·η², 0.95)
//! and divide the throughput by q, which keeps the estimator unbiased.
//!
//! One vertex of the loop is `PathState::vertex`: the lane kernel (render/lanes) runs the
//! same function for the lanes whose surface it has no lane form of, so both kernels share
//! this source.

use glam::Vec3;

use super::direct::{light_sample, ShadingPoint};
use super::sampler::Sampler;
use super::strategy::Heuristic;
use super::world::{Interaction, World};
use crate::geometry::Ray;
use crate::scene::Bsdf;

/// The path integrator's parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PathParams {
    pub max_depth: i32,
    pub rr_depth: i32,
    pub hide_emitters: bool,
}

/// A path between vertices: the ray to trace next and what the estimator carries.
#[derive(Clone, Copy, Debug)]
pub struct PathState {
    pub ray: Ray,
    pub throughput: Vec3,
    pub result: Vec3,
    /// Product of the relative IORs crossed (Russian roulette's η²).
    pub eta: f32,
    /// Segments traced before `ray`.
    pub depth: i32,
    pub prev_p: Vec3,
    pub prev_pdf: f32,
    pub prev_delta: bool,
}

impl PathState {
    /// A path starting along the camera ray.
    pub fn new(camera_ray: &Ray) -> PathState {
        PathState { ray: *camera_ray, throughput: Vec3::ONE, result: Vec3::ZERO, eta: 1.0, depth: 0, prev_p: camera_ray.o, prev_pdf: 1.0, prev_delta: true }
    }

    /// The vertex `found` along `self.ray` (None: the ray escaped; with hide_emitters, at
    /// depth 0, the first surface past the hidden emitters): its emission and light sample
    /// added, the path extended by a BSDF sample. Returns whether the path goes on (along
    /// the new `self.ray`).
    #[inline]
    pub fn vertex(&mut self, world: &World, found: Option<&Interaction>, sampler: &mut Sampler, params: PathParams) -> bool {
        let mis = Heuristic::Power;
        let PathParams { max_depth, rr_depth, hide_emitters } = params;
        let hidden = hide_emitters && self.depth == 0;
        let Some(it) = found else {
            if world.environment.is_some() && !hidden {
                let em_pdf = if self.prev_delta { 0.0 } else { world.environment_pdf(self.ray.d) };
                self.result += self.throughput * world.environment_radiance(self.ray.d) * mis.weight(self.prev_pdf, em_pdf);
            }
            return false;
        };
        if let Some(l) = it.light {
            if !hidden {
                let le = world.emitted(it);
                if le != Vec3::ZERO {
                    let em_pdf = if self.prev_delta { 0.0 } else { world.light_pdf(l, self.prev_p, it) };
                    self.result += self.throughput * le * mis.weight(self.prev_pdf, em_pdf);
                }
            }
        }
        if max_depth >= 0 && self.depth + 1 >= max_depth {
            return false;
        }
        let sp = ShadingPoint::of(world, it);
        let ctx = &sp.ctx;
        if world.smooth[it.material as usize] {
            if let Some((c, p_light, p_bsdf, delta)) = light_sample(world, &sp, sampler) {
                let w = if delta { 1.0 } else { mis.weight(p_light, p_bsdf) };
                self.result += self.throughput * c * w;
            }
        }
        let u1 = sampler.next_1d();
        let u2 = sampler.next_2d();
        let Some(bs) = sp.material.sample(ctx, sp.wi, u1, u2) else { return false };
        self.throughput *= bs.weight;
        self.eta *= bs.eta;
        let wo = it.frame.to_world(bs.wo);
        self.prev_p = it.hit.p;
        self.prev_pdf = bs.pdf;
        self.prev_delta = bs.delta;
        self.ray = it.hit.spawn_ray(wo);
        self.depth += 1;
        let t_max = self.throughput.max_element();
        if !(t_max > 0.0) {
            return false;
        }
        if self.depth >= rr_depth {
            let q = (t_max * self.eta * self.eta).min(0.95);
            if sampler.next_1d() >= q {
                return false;
            }
            self.throughput /= q;
        }
        true
    }
}

pub fn radiance(world: &World, camera_ray: &Ray, sampler: &mut Sampler, max_depth: i32, rr_depth: i32, hide_emitters: bool) -> Vec3 {
    if max_depth == 0 {
        return Vec3::ZERO;
    }
    let params = PathParams { max_depth, rr_depth, hide_emitters };
    let mut path = PathState::new(camera_ray);
    loop {
        let found = if hide_emitters && path.depth == 0 {
            // hidden emitters seen directly are passed, not black (Mitsuba's skip_area_emitters)
            let (found, past) = world.intersect_past_emitters(&path.ray);
            path.ray = past;
            found
        } else {
            world.intersect(&path.ray)
        };
        if !path.vertex(world, found.as_ref(), sampler, params) {
            return path.result;
        }
    }
}
