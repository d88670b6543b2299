//! Unidirectional path tracing: L = Σ_k throughput_k · (emission met by BSDF sampling,
//! MIS-weighted + next-event estimate from a light sample, MIS-weighted), the path extended
//! by BSDF sampling (throughput *= f cos θ / p). Power-heuristic MIS between the light
//! sample (p_light = pmf · p_ω) and the BSDF sample (p_bsdf) at every vertex, as Mitsuba 3's
//! `path`; emission met by a BSDF sample is weighted with pmf · p_ω of the light it meets
//! (or of the environment, for escaped rays). Depth counts segments: max_depth = 1 sees
//! emitters only, 2 adds direct light, −1 is unbounded. With hide_emitters a camera ray passes
//! through the area emitters it meets and shades what lies behind them, as Mitsuba 3 does. Russian roulette from rr_depth on: continue with q = min(max(T)·η², 0.95)
//! and divide the throughput by q, which keeps the estimator unbiased.

use glam::Vec3;

use super::direct::{light_sample, ShadingPoint};
use super::sampler::Sampler;
use super::strategy::Heuristic;
use super::world::World;
use crate::geometry::Ray;
use crate::scene::Bsdf;

pub fn radiance(world: &World, camera_ray: &Ray, sampler: &mut Sampler, max_depth: i32, rr_depth: i32, hide_emitters: bool) -> Vec3 {
    if max_depth == 0 {
        return Vec3::ZERO;
    }
    let mis = Heuristic::Power;
    let mut ray = *camera_ray;
    let mut throughput = Vec3::ONE;
    let mut result = Vec3::ZERO;
    let mut eta = 1.0f32;
    let mut depth: i32 = 0;
    let mut prev_p = ray.o;
    let mut prev_pdf = 1.0f32;
    let mut prev_delta = true;
    loop {
        let found = if hide_emitters && depth == 0 {
            // hidden emitters seen directly are passed, not black (Mitsuba's skip_area_emitters)
            let (found, past) = world.intersect_past_emitters(&ray);
            ray = past;
            found
        } else {
            world.intersect(&ray)
        };
        let Some(it) = &found else {
            if world.environment.is_some() && !(hide_emitters && depth == 0) {
                let em_pdf = if prev_delta { 0.0 } else { world.environment_pdf(ray.d) };
                result += throughput * world.environment_radiance(ray.d) * mis.weight(prev_pdf, em_pdf);
            }
            break;
        };
        if let Some(l) = it.light {
            if !(hide_emitters && depth == 0) {
                let le = world.emitted(it);
                if le != Vec3::ZERO {
                    let em_pdf = if prev_delta { 0.0 } else { world.light_pdf(l, prev_p, it) };
                    result += throughput * le * mis.weight(prev_pdf, em_pdf);
                }
            }
        }
        if max_depth >= 0 && depth + 1 >= max_depth {
            break;
        }
        let sp = ShadingPoint::of(world, it);
        let ctx = &sp.ctx;
        if world.smooth[it.material as usize] {
            if let Some((c, p_light, p_bsdf, delta)) = light_sample(world, &sp, sampler) {
                let w = if delta { 1.0 } else { mis.weight(p_light, p_bsdf) };
                result += throughput * c * w;
            }
        }
        let u1 = sampler.next_1d();
        let u2 = sampler.next_2d();
        let Some(bs) = sp.material.sample(ctx, sp.wi, u1, u2) else { break };
        throughput *= bs.weight;
        eta *= bs.eta;
        let wo = it.frame.to_world(bs.wo);
        prev_p = it.hit.p;
        prev_pdf = bs.pdf;
        prev_delta = bs.delta;
        ray = it.hit.spawn_ray(wo);
        depth += 1;
        let t_max = throughput.max_element();
        if !(t_max > 0.0) {
            break;
        }
        if depth >= rr_depth {
            let q = (t_max * eta * eta).min(0.95);
            if sampler.next_1d() >= q {
                break;
            }
            throughput /= q;
        }
    }
    result
}
