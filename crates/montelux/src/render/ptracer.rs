//! Particle tracing (Mitsuba 3's `ptracer`): light paths are traced from the emitters and
//! every surface vertex is connected to the camera; the contribution is splatted into the
//! film at the pixel the connection lands in, with the film's reconstruction filter.
//!
//! One sample k (Mitsuba's `ParticleTracerIntegrator::sample`) is
//! * unless `hide_emitters` (or max_depth = 0): a point y on an emitter (light i with
//!   probability pmf_i) connected to the camera (Mitsuba's `sample_visible_emitters`): an
//!   area light's y uniform by area (density 1/A_i),
//!   X = Le(y → c) cos θ_y · W cos θ_c / d² / (pmf_i / A_i), front side only, unoccluded;
//!   an environment (constant, envmap): a direction ω by its light sampling (density p(ω))
//!   from the sensor's position s, y = s + D ω at D = 2 max(r, |s − c|) (the scene's
//!   bounding sphere, centre c, radius r: outside the scene), X = L(ω) D² / p(ω) ·
//!   W cos θ_c / d² / pmf_i when the segment y → camera is unoccluded: the background is seen
//!   directly, as in Mitsuba's ptracer (D² · W cos θ_c / d² = W(ω) for the pinhole). Dirac
//!   lights (point, spot, projector, directional) are never seen;
//! * a light path: a ray (y₀, ω₀) and its weight by the light's `sample_ray` (each emitter's
//!   file: area: y₀ uniform by area, ω₀ cosine, π A Le; point: 4π I; spot: uniform in the
//!   cone; projector: uniform on its image; directional and envmap: a disk of the bounding
//!   sphere perpendicular to the direction; constant: the sphere itself, cosine inwards),
//!   T₀ = weight / pmf_i; at every vertex x_j (j ≥ 1, while j < max_depth) the connection
//!   X_j = T_j · f*(x_j; ω_in → c) · W cos θ_c / d², f* the adjoint BSDF (f·cos θ at the
//!   camera side); then ω_j by BSDF sampling, T_{j+1} = T_j · f* cos / p. Russian roulette
//!   once j > rr_depth: go on with q = min(max(T)·η², 0.95), T /= q.
//!
//! The camera's W cos θ_c / d² = 1/(A cos³θ d²) is render/camera.rs's `connect`; its
//! importance is normalised over the whole film, so a pixel's measurement I_p is W·H times
//! the expected splat into p: with N = spp · (crop pixels) samples,
//!   I_p = (1/N) Σ_k V_{k,p},   V_{k,p} = W·H · Σ_j X_{k,j} · w̄_p(x_{k,j}),
//! the sum over sample k's connections that land at film position x, w̄_p the filter weight
//! of pixel p normalised by the sum of the filter over every pixel it reaches (inside the
//! film or not; Mitsuba's `ImageBlock::put` with `normalize`): a connection's splats sum to
//! its value, less what falls off the film. A pixel is thus a linear filter of the image
//! plane with the kernel w(x − c_p)/Σ_q w(x − c_q) (integral 1), as Mitsuba's ptracer makes
//! it; the path tracer's ratio Σ wL/Σ w differs from it by the filter's ripple (Gaussian
//! σ = ½: Σ_q w(x − c_q) varies by ±1.4 % with x) where the image is not smooth, and at the
//! border, where the ratio renormalises and this does not.
//!
//! Adjoint BSDF (importance transport), as Mitsuba: the BSDFs here are written for radiance
//! transport; the adjoint differs only across a refracting interface, by the factor η²
//! (η the relative index on the incident side): a sampled refraction's weight times
//! bs.eta², a rough dielectric's evaluated transmission times η². Shading normals: f* is
//! multiplied by |cos_s(ω_in) cos_g(ω_out) / (cos_s(ω_out) cos_g(ω_in))| (Veach, p. 155),
//! and a direction on opposite sides of the geometric and the shading normal carries nothing.
//!
//! Error bars: the samples k are i.i.d. (each draws its own stream, keyed by its index), so
//! V_{k,p} for fixed p are i.i.d. and I_p is their plain mean, whose variance is estimated
//! without bias by s²/N = (Σ V² − N Ī²) / (N(N − 1)). A sample's contributions to one pixel
//! (from several vertices, and the neighbours' filter taps of one vertex) are summed into
//! V_{k,p} before squaring, so their correlation is accounted for. Each sample's
//! contributions are merged by pixel and the per-pixel sums Σ V, Σ V² (R, G, B) and Σ Y²
//! (luminance) are accumulated in f64; the film then holds, per pixel, W = W₂ = N, S = Σ V
//! and Q = Σ (V − Ī)², so the film's delta-method error (pixel_moments.rs) is exactly s/√N.
//! Neighbouring pixels are correlated (a connection splats into several), as a splatting
//! film's always are.
//!
//! Determinism: sample k draws from (seed, k) only, samples are cut into chunks traced in
//! parallel, and every chunk's merged contributions are added in sample order, so the image
//! is bit-identical on any thread count and any pass schedule, given the number of samples.
//!
//! What applies: `spp` (light paths per pixel, N = spp × crop pixels); `time_limit` and the
//! progress callback (Ctrl-C): the render stops after a pass (a whole number of samples per
//! pixel, a multiple of `samples_per_pass` when the scene gives it), the image normalised by
//! the samples traced. Refused: `target_error` and `adaptive` (a light path lands anywhere:
//! there is no per-pixel sampling to stop), `reconstruction sampled` (the particle tracer
//! splats), the lanes kernel, resuming a render. Light paths draw independent numbers
//! whatever the sampler (Sobol's per-pixel nets do not apply to light paths; the error bars
//! need independent samples). Refused scenes: media (as Mitsuba), sensors other than
//! perspective and thinlens, emitters without ray sampling (named: `Emission::samples_rays`),
//! BSDFs whose adjoint differs
//! from what is written here (principled with spec_trans, a rough dielectric inside a
//! wrapper), filters wider than splat.rs reaches.

use std::time::Instant;

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use super::direct::ShadingPoint;
use super::error::RenderError;
use super::film::{Film, Reconstruction};
pub use super::method::PTracer;
use super::outcome::{Progress, RenderOutput, StopReason};
use super::pixel_moments::{FirstMoments, SecondMoments, LUMINANCE};
use super::sampler::Sampler;
use super::splat::Splat;
use super::world::{Interaction, World};
use super::RenderOptions;
use crate::geometry::hit::SHADOW_EPSILON;
use crate::geometry::ray::offset_ray_origin;
use crate::geometry::Ray;
use crate::scene::emitters::types::{BoundingSphere, Emission};
use crate::scene::{Bsdf, Emitter, Material};

/// Samples traced by one task (their contributions are merged before they are added).
const CHUNK: u64 = 2048;

/// Stream tag separating light-path numbers from camera samples of the same seed.
const STREAM: u64 = 0x7074_7261_6365_7200;

/// One sample's merged contribution to one pixel (crop pixel index, R, G, B).
type Entry = (u32, [f32; 3]);

/// Per pixel: Σ V (R, G, B), Σ V² (R, G, B), Σ Y².
type Sums = [f64; 7];

/// Why the scene or the options cannot be rendered by the particle tracer (header).
fn check(world: &World, options: &RenderOptions, splat: Option<Splat>) -> Result<(), RenderError> {
    let refuse = |m: String| Err(RenderError::Unsupported(format!("ptracer: {m}")));
    if options.target_error.is_some() || options.adaptive {
        return Err(RenderError::InvalidArgument(
            "ptracer: target_error and adaptive sampling do not apply to particle tracing (a light path lands in any pixel): give spp or a time_limit".into(),
        ));
    }
    if options.reconstruction == Reconstruction::Sampled {
        return Err(RenderError::InvalidArgument("ptracer: reconstruction \"sampled\" does not apply (light paths are splatted into the film)".into()));
    }
    if !options.channels.is_radiance_only() {
        return Err(RenderError::InvalidArgument("ptracer renders one image: feature films and further channels do not apply".into()));
    }
    if splat.is_none() {
        return refuse("the reconstruction filter is too wide to splat".into());
    }
    if !world.camera.connects() {
        return refuse("light paths connect to a perspective or thinlens camera only; this scene's sensor is another".into());
    }
    if !world.media.is_empty() || world.camera_medium.is_some() || world.shapes.iter().any(|s| s.is_medium_boundary()) {
        return refuse("participating media are not supported (neither are they by Mitsuba's ptracer): use volpath".into());
    }
    if let Some(l) = world.lights.iter().find(|l| !l.samples_rays()) {
        return refuse(format!(
            "emitter \"{}\" is not supported yet (it samples no rays; area, point, spot, projector, directional, constant and envmap emitters do)",
            l.kind()
        ));
    }
    for m in &world.materials {
        adjoint_supported(m, true).map_err(|why| RenderError::Unsupported(format!("ptracer: {why}")))?;
    }
    Ok(())
}

/// Whether the adjoint of the material is what this file computes (header).
fn adjoint_supported(m: &Material, top: bool) -> Result<(), String> {
    match m {
        Material::RoughDielectric(_) if !top => Err("a roughdielectric inside a wrapper BSDF has no adjoint here yet".into()),
        Material::Principled(p) if !matches!(p.spec_trans, None | Some(crate::scene::texture::Scalar::Constant(0.0))) => {
            Err("principled with spec_trans: its rough transmission's adjoint is not implemented".into())
        }
        Material::TwoSided(t) => t.bsdfs.iter().try_for_each(|b| adjoint_supported(b, false)),
        Material::Blend(b) => b.bsdfs.iter().try_for_each(|b| adjoint_supported(b, false)),
        Material::Mask(b) => adjoint_supported(&b.nested, false),
        Material::BumpMap(b) => adjoint_supported(&b.nested, false),
        Material::NormalMap(b) => adjoint_supported(&b.nested, false),
        _ => Ok(()),
    }
}

/// The adjoint BSDF's f*(wi → wo)·cos θ_o (wi towards the light, wo towards the camera,
/// local): the radiance BSDF's value, times η² across a rough dielectric (header).
#[inline]
fn eval_adjoint(sp: &ShadingPoint, wo: Vec3) -> Vec3 {
    let f = sp.material.eval(&sp.ctx, sp.wi, wo);
    match sp.material {
        Material::RoughDielectric(b) if sp.wi.z * wo.z < 0.0 => {
            let eta = if sp.wi.z > 0.0 { b.eta } else { 1.0 / b.eta };
            f * (eta * eta)
        }
        _ => f,
    }
}

/// The shading-normal factor of the adjoint BSDF (Veach p. 155) for the world directions
/// wi (towards the light) and wo: 0 when either lies on opposite sides of the geometric and
/// the shading normal.
#[inline]
fn shading_correction(it: &Interaction, wi: Vec3, wo: Vec3) -> f32 {
    let ng = it.hit.n_geo;
    // the shading normal of the shape's front (a twosided back material's frame is mirrored,
    // n → −n: unmirrored here so that both normals are on the same side of the surface)
    let ns = if it.mirrored { -it.frame.n } else { it.frame.n };
    let (gi, go, si, so) = (ng.dot(wi), ng.dot(wo), ns.dot(wi), ns.dot(wo));
    if !(gi * si > 0.0 && go * so > 0.0) {
        return 0.0;
    }
    let c = (si * go / (so * gi)).abs();
    if c.is_finite() {
        c
    } else {
        0.0
    }
}

/// A shadow ray from a point p (normal n, no hit record) on an emitter towards q.
#[inline]
fn shadow_ray_from(p: Vec3, n: Vec3, q: Vec3) -> Ray {
    let err = (p.abs() + Vec3::ONE) * (64.0 * f32::EPSILON);
    let o = offset_ray_origin(p, err, n, q - p);
    Ray { o, d: q - o, t_max: 1.0 - SHADOW_EPSILON }
}

/// What one sample needs of the render.
struct Tracer<'a> {
    world: &'a World,
    pt: PTracer,
    splat: Splat,
    /// The rendered window (crop) in pixels of the full film.
    crop: (u32, u32, u32, u32),
    /// W·H of the full film (the camera's importance is normalised over it).
    film_pixels: f32,
    /// The scene's bounding sphere (infinite lights' rays start on it).
    sphere: BoundingSphere,
}

impl Tracer<'_> {
    /// Splat `value` at full-film position x into `out` (crop pixel, value·w̄).
    fn splat(&self, x: Vec2, value: Vec3, out: &mut Vec<Entry>) {
        if !(value.max_element() > 0.0) || !value.is_finite() {
            return;
        }
        let (cx, cy, cw, ch) = self.crop;
        let (x, y) = (x.x as f64 - cx as f64, x.y as f64 - cy as f64);
        let pad = self.splat.pad() as i64;
        const N: usize = 2 * super::splat::MAX_TAPS + 1;
        let (mut wx, mut wy) = ([0.0f64; N], [0.0f64; N]);
        let (x0, y0) = (x.floor() as i64 - pad, y.floor() as i64 - pad);
        let taps = (2 * pad + 1) as usize;
        let (mut sx, mut sy) = (0.0, 0.0);
        for k in 0..taps {
            wx[k] = self.splat.weight(x - ((x0 + k as i64) as f64 + 0.5));
            wy[k] = self.splat.weight(y - ((y0 + k as i64) as f64 + 0.5));
            sx += wx[k];
            sy += wy[k];
        }
        let norm = sx * sy;
        if !(norm > 0.0) {
            return;
        }
        let v = value.as_dvec3() * (self.film_pixels as f64 / norm);
        for j in 0..taps {
            let py = y0 + j as i64;
            if py < 0 || py >= ch as i64 || wy[j] == 0.0 {
                continue;
            }
            for (k, &w) in wx[..taps].iter().enumerate() {
                let px = x0 + k as i64;
                if px < 0 || px >= cw as i64 || w == 0.0 {
                    continue;
                }
                let c = v * (w * wy[j]);
                out.push(((py as u32) * cw + px as u32, [c.x as f32, c.y as f32, c.z as f32]));
            }
        }
    }

    /// One sample (header): its splats into `out`, unmerged.
    fn sample(&self, sampler: &mut Sampler, out: &mut Vec<Entry>) {
        let world = self.world;
        let pt = self.pt;
        if pt.max_depth == 0 {
            return;
        }
        let shapes = world.geometry();
        let ctx = world.light_context();
        if !pt.hide_emitters {
            // an emitter's own point, connected to the camera (Dirac lights: never seen)
            if let Some((i, pmf)) = world.sample_light(sampler.next_1d()) {
                let (u, u_choice, u_cam) = (sampler.next_2d(), sampler.next_1d(), sampler.next_2d());
                match &world.lights[i] {
                    Emitter::Area(a) => {
                        let s = shapes[a.shape as usize].sample_area(u, u_choice);
                        let n = if a.flip { -s.n } else { s.n };
                        if let Some(c) = world.camera.connect(s.p, u_cam) {
                            let d = c.point - s.p;
                            let cos = n.dot(d) / d.length();
                            if cos > 0.0 && s.pdf_area > 0.0 && pmf > 0.0 && !world.occluded(&shadow_ray_from(s.p, n, c.point)) {
                                let le = a.radiance.eval(&world.textures, s.uv);
                                self.splat(c.film, le * (cos * c.weight / (pmf * s.pdf_area)), out);
                            }
                        }
                    }
                    l if l.is_environment() && !l.is_delta() => {
                        // the background, seen directly (header): a point far along a sampled
                        // direction from the sensor's position
                        let s_pos = world.camera.position();
                        if let Some(ls) = l.sample(&ctx, s_pos, u, u_choice) {
                            let dist = 2.0 * self.sphere.radius.max((s_pos - self.sphere.center).length());
                            let y = s_pos + ls.wi * dist;
                            if let Some(c) = world.camera.connect(y, u_cam) {
                                if ls.pdf > 0.0 && pmf > 0.0 && !world.occluded(&Ray { o: y, d: c.point - y, t_max: 1.0 - SHADOW_EPSILON }) {
                                    self.splat(c.film, ls.radiance * (dist * dist * c.weight / (ls.pdf * pmf)), out);
                                }
                            }
                        }
                    }
                    _ => {}
                }
            }
        }
        // the light path
        let Some((i, pmf)) = world.sample_light(sampler.next_1d()) else { return };
        let (u_pos, u_choice, u_dir) = (sampler.next_2d(), sampler.next_1d(), sampler.next_2d());
        if !(pmf > 0.0) {
            return;
        }
        let Some(rs) = world.lights[i].sample_ray(&ctx, &self.sphere, u_pos, u_choice, u_dir) else { return };
        let (mut ray, mut throughput) = (rs.ray, rs.weight / pmf);
        if !(throughput.max_element() > 0.0) {
            return;
        }
        let mut depth: i32 = 1;
        let mut eta = 1.0f32;
        if pt.max_depth >= 0 && depth >= pt.max_depth {
            return;
        }
        while let Some(it) = world.intersect(&ray) {
            let sp = ShadingPoint::of(world, &it);
            let wi_world = it.frame.to_world(it.wi);
            // connect to the camera
            let u_cam = sampler.next_2d();
            if let Some(c) = world.camera.connect(it.hit.p, u_cam) {
                if !world.occluded(&it.hit.spawn_ray_to(c.point)) {
                    let wo_world = (c.point - it.hit.p).normalize();
                    let corr = shading_correction(&it, wi_world, wo_world);
                    if corr > 0.0 {
                        let f = eval_adjoint(&sp, it.frame.to_local(wo_world));
                        self.splat(c.film, throughput * f * (corr * c.weight), out);
                    }
                }
            }
            // extend by BSDF sampling (importance transport)
            let (u1, u2) = (sampler.next_1d(), sampler.next_2d());
            let Some(bs) = sp.material.sample(&sp.ctx, sp.wi, u1, u2) else { break };
            let wo_world = it.frame.to_world(bs.wo);
            let corr = shading_correction(&it, wi_world, wo_world);
            if !(corr > 0.0) {
                break;
            }
            let refracted = sp.wi.z * bs.wo.z < 0.0;
            let adjoint = if refracted { bs.eta * bs.eta } else { 1.0 };
            throughput *= bs.weight * (corr * adjoint);
            eta *= bs.eta;
            if !(throughput.max_element() > 0.0) || !throughput.is_finite() {
                break;
            }
            depth += 1;
            if pt.max_depth >= 0 && depth >= pt.max_depth {
                break;
            }
            if depth > pt.rr_depth {
                let q = (throughput.max_element() * eta * eta).min(0.95);
                if sampler.next_1d() >= q {
                    break;
                }
                throughput /= q;
            }
            ray = it.hit.spawn_ray(wo_world);
        }
    }

    /// Samples [start, end): their contributions merged per sample and pixel, in order.
    fn chunk(&self, seed: u64, start: u64, end: u64) -> Vec<Entry> {
        let mut out = Vec::new();
        let mut scratch: Vec<Entry> = Vec::new();
        for k in start..end {
            let mut sampler = Sampler::new(seed ^ STREAM, k, 0);
            scratch.clear();
            self.sample(&mut sampler, &mut scratch);
            // merge one sample's splats by pixel (stable: the same order on every run)
            scratch.sort_by_key(|e| e.0);
            let mut i = 0;
            while i < scratch.len() {
                let (p, mut v) = scratch[i];
                let mut j = i + 1;
                while j < scratch.len() && scratch[j].0 == p {
                    for c in 0..3 {
                        v[c] += scratch[j].1[c];
                    }
                    j += 1;
                }
                out.push((p, v));
                i = j;
            }
        }
        out
    }
}

/// Add one chunk's entries to the per-pixel sums (in order).
fn accumulate(sums: &mut [Sums], entries: &[Entry]) {
    for &(p, v) in entries {
        let s = &mut sums[p as usize];
        let v = v.map(|c| c as f64);
        let y = LUMINANCE[0] * v[0] + LUMINANCE[1] * v[1] + LUMINANCE[2] * v[2];
        for c in 0..3 {
            s[c] += v[c];
            s[3 + c] += v[c] * v[c];
        }
        s[6] += y * y;
    }
}

/// The film of `samples` samples (N) with the per-pixel sums (header: W = W₂ = N, S = Σ V,
/// Q = Σ V² − (Σ V)²/N).
fn to_film(world: &World, options: &RenderOptions, sums: &[Sums], n: u64, spp: u32) -> Film {
    let (w, h) = world.size();
    let mut film = Film::new(w, h, false, options.error_bars, world.filter.x().filter(), Reconstruction::Splat);
    film.samples = spp;
    let nf = n as f64;
    for y in 0..h {
        for x in 0..w {
            let s = &sums[(y * w + x) as usize];
            let (t, i) = film.locate_mut(x, y);
            t.first[i] = FirstMoments { weighted: [s[0], s[1], s[2]], weight: nf };
            if t.has_error_bars() {
                let mean_y = LUMINANCE[0] * s[0] + LUMINANCE[1] * s[1] + LUMINANCE[2] * s[2];
                let q = |sq: f64, sum: f64| if nf > 0.0 { (sq - sum * sum / nf).max(0.0) } else { 0.0 };
                t.second[i] = SecondMoments::of_plain_mean(nf, [q(s[3], s[0]), q(s[4], s[1]), q(s[5], s[2]), q(s[6], mean_y)]);
            }
        }
    }
    film
}

/// Render by particle tracing (see the header for what applies).
pub fn render(world: &World, options: &RenderOptions, pt: PTracer, progress: &mut dyn FnMut(&Progress) -> bool) -> Result<RenderOutput, RenderError> {
    let splat = Film::splat_for(world.filter.x().filter(), Reconstruction::Splat);
    check(world, options, splat)?;
    let Some(splat) = splat else { unreachable!("checked") };
    let goal = options.goal();
    if let Some(per) = pt.samples_per_pass {
        if goal != super::UNBOUNDED_SPP && !goal.is_multiple_of(per) {
            return Err(RenderError::InvalidArgument(format!("ptracer: spp ({goal}) must be a multiple of samples_per_pass ({per})")));
        }
    }
    let (w, h) = world.size();
    let pixels = w as u64 * h as u64;
    let full = (world.camera.film_width() as f64) * (world.camera.film_height() as f64);
    let bounds = world.accel.bounds();
    let sphere = BoundingSphere::of_box(bounds.min, bounds.max);
    let tracer = Tracer { world, pt, splat, crop: world.crop, film_pixels: full as f32, sphere };
    let pool = match options.threads {
        Some(n) => {
            Some(rayon::ThreadPoolBuilder::new().num_threads(n).build().map_err(|e| RenderError::InvalidArgument(format!("cannot start {n} threads: {e}")))?)
        }
        None => None,
    };
    let mut sums: Vec<Sums> = vec![[0.0; 7]; pixels as usize];
    let start = Instant::now();
    let (mut spp_done, mut pass) = (0u32, 0u32);
    let stop = loop {
        // size the pass (whole spp; a multiple of samples_per_pass): about half a second
        let elapsed = start.elapsed().as_secs_f64();
        let rate = if spp_done > 0 && elapsed > 0.0 { spp_done as f64 / elapsed } else { 0.0 };
        let unit = pt.samples_per_pass.unwrap_or(1).max(1);
        let mut step = if rate > 0.0 { ((rate * 0.5) as u32 / unit).max(1) * unit } else { unit };
        if let (Some(limit), true) = (options.time_limit, rate > 0.0) {
            let fit = (((limit - elapsed).max(0.0) * rate) as u32 / unit).max(1) * unit;
            step = step.min(fit);
        }
        let until = spp_done.saturating_add(step).min(goal);
        let (first, last) = (spp_done as u64 * pixels, until as u64 * pixels);
        let chunks: Vec<(u64, u64)> = (first..last).step_by(CHUNK as usize).map(|s| (s, (s + CHUNK).min(last))).collect();
        let run = || chunks.par_iter().map(|&(s, e)| tracer.chunk(options.seed, s, e)).collect::<Vec<_>>();
        let parts = match &pool {
            Some(p) => p.install(run),
            None => run(),
        };
        for part in &parts {
            accumulate(&mut sums, part);
        }
        spp_done = until;
        pass += 1;
        let elapsed = start.elapsed().as_secs_f64();
        let samples = spp_done as u64 * pixels;
        let sps = samples as f64 / elapsed.max(1e-9);
        let left = goal.saturating_sub(spp_done) as f64 * pixels as f64;
        let mut eta = left / sps.max(1e-9);
        if let Some(limit) = options.time_limit {
            eta = eta.min((limit - elapsed).max(0.0));
        }
        let keep_going = progress(&Progress { pass, spp: spp_done as f64, spp_goal: goal, samples, elapsed, samples_per_second: sps, converged: None, eta });
        if spp_done >= goal {
            break StopReason::SamplesReached;
        }
        if !keep_going {
            break StopReason::Cancelled;
        }
        if options.time_limit.is_some_and(|l| elapsed >= l) {
            break StopReason::TimeLimit;
        }
    };
    let n = spp_done as u64 * pixels;
    let film = to_film(world, options, &sums, n, spp_done);
    Ok(RenderOutput {
        film,
        stop,
        passes: pass,
        seconds: start.elapsed().as_secs_f64(),
        samples: n,
        converged: None,
        method: options.method.clone(),
        films: Vec::new(),
        channels: Default::default(),
        kernel: super::lanes::Kernel::Scalar,
    })
}
