//! The lane path loop: LANES (16) paths at a time, each step of the scalar `path` estimator
//! (render/path.rs) done for all live lanes at once under masks,
//!   L = Σ_k T_k · [ Le(x_k) · w_bsdf  +  f·Le·V / (pmf·p_ω) · w_light ],
//!   T_{k+1} = T_k · ρ (cosine sampling: f cos θ / p = ρ),   T /= q past rr_depth,
//! with the power heuristic w_a = p_a² / (p_a² + p_b²) between the light sample
//! (p_light = pmf·p_ω) and the BSDF sample (p_bsdf = cos θ/π), the emission met by a BSDF
//! sample weighted with the pmf·p_ω of the light it meets (weight 1 at the camera vertex),
//! Russian roulette from rr_depth on with q = min(max(T)·η², 0.95) (η: the relative IORs
//! crossed at the path's scalar vertices; 1 at diffuse ones).
//!
//! `direct` (scene.rs `LaneScene::direct`): by mis with one sample of each kind it is this path
//! of max_depth 2; by light samples only, the first vertex's n light samples, each
//! weighted 1/n (w(n·p_light, 0)/n by mis), and the path ends; by the other strategies
//! every lane is shaded by the scalar estimator (render/direct.rs `seen`), as are the
//! light-only lanes without the lane form.
//!
//! Each lane draws the numbers of the scalar renderer's sample (sampler.rs: independent or
//! Sobol) in the scalar order — film position (2); per vertex: light choice (1), point on the light (2),
//! triangle choice (1), lobe (1), direction (2), then roulette (1) where depth ≥ rr_depth —
//! so lane and scalar kernels compute the same estimator from the same streams (their
//! images differ only by floating-point rounding where the lane form reorders a formula).
//!
//! Dispatch per vertex: the lanes whose hit has the lane form (scene.rs `vector_shape`:
//! constant diffuse under constant area lights) run the formulas above on `Floats` lanes; every
//! other live lane — another material, a texture, another light, a miss — runs the scalar
//! kernel's own vertex (render/path.rs `PathState::vertex`) on that lane's state and
//! numbers, its generator handed over and back (so the same source, the same numbers).
//! The lane form's draws advance only its own lanes (`next_masked`).
//!
//! Path regeneration: a lane whose path ends is refilled at the next step with the next
//! camera sample of its tile, in the scalar order (sample index, then pixel), so lanes stay
//! busy until the tile's last samples; occupancy = live lanes / (LANES · steps) is counted.
//! The shading frame, the emission with its MIS weight, the light sample's geometry and
//! weights, the BSDF sample, the spawned rays and Russian roulette run on `Floats` lanes; the
//! ray queries (rays.rs), the gathers of per-shape / per-light data, the film position of
//! a new path and the film's f64 splat of a finished one (film.rs) run lane by lane; the
//! new paths' camera rays run on lanes where the camera is a pinhole (render/camera.rs `pinhole_ray`,
//! written once over the lane type; `aim`),
//! else lane by lane.

use std::f32::consts::FRAC_1_PI;

use glam::Vec3;

use super::film::{finish_pilot, finish_sample};
use super::rays::{closest_hits, closest_hits_general, occluded, Found, Rays};
use super::sampler::LaneSampler;
use super::scene::{LaneScene, RayQueries};
use super::simd::{Bools, Floats, Ints, LANES, V3};
use super::surface::Hits;
use super::traverse;
use super::Occupancy;
use crate::geometry::accel::SoleMesh;
use crate::geometry::hit::SHADOW_EPSILON;
use crate::render::camera::pinhole_ray;
use crate::render::companion::Companion;
use crate::render::direct::{seen, Techniques};
use crate::render::film::Tile;
use crate::render::light::Emission;
use crate::render::path::PathState;
use crate::render::splat::Splat;
use crate::render::strategy::{power_heuristic, Strategy};
use crate::render::tile_window::TileWindow;
use crate::render::world::World;
use crate::scene::bsdf::cosine::cosine_hemisphere_of;
use crate::scene::Material;

/// What a tile's run shares with every other tile of the render.
pub struct TileRun<'a> {
    pub world: &'a World,
    pub scene: &'a LaneScene,
    pub seed: u64,
    pub splat: Option<&'a Splat>,
    /// The scene's one triangle BVH where its packets walk it together
    /// (`RayQueries::Packet`), else None.
    pub(crate) mesh: Option<SoleMesh<'a>>,
    /// The render's companion films, filled from the same samples (render/companion.rs).
    pub companions: &'a [Companion],
}

/// The state of a packet's paths, by column.
struct Paths<S: LaneSampler> {
    live: Bools,
    /// Tile pixel index, film position (window pixels) and filter weight of each lane's sample.
    tile_pixel: [u32; LANES],
    /// Each lane's sample index, and whether it goes to its pixel's pilot (adaptive).
    sample: [u32; LANES],
    pilot: Bools,
    position: [[f32; 2]; LANES],
    /// Each lane's film position (pixels of the full film), until `aim` makes its ray.
    film: [Floats; 2],
    weight: [f32; LANES],
    /// The sensor's weight on each lane's sample (1 but for sensors that draw their rays).
    sensor_weight: [f32; LANES],
    rng: S,
    ray: Rays,
    throughput: V3,
    radiance: V3,
    eta: Floats,
    depth: Ints,
    prev_p: V3,
    prev_pdf: Floats,
    prev_delta: Bools,
}

/// The closest hits of the rays of `m`, by the scene's ray queries (scene.rs
/// `RayQueries`).
#[inline(always)]
fn trace(run: &TileRun, rays: &Rays, m: Bools) -> (Hits, Found) {
    match &run.mesh {
        Some(mesh) => (traverse::closest_hits(&run.world.accel, mesh, rays, m), Found::Nothing),
        None if run.scene.rays == RayQueries::General => closest_hits_general(&run.world.accel, rays, m),
        None => closest_hits(&run.world.accel, rays, m),
    }
}

/// Which rays of `m` are blocked (as `trace`).
#[inline(always)]
fn blocked(run: &TileRun, rays: &Rays, m: Bools) -> Bools {
    match &run.mesh {
        Some(mesh) => traverse::occluded(mesh, rays, m),
        None => occluded(&run.world.accel, rays, m),
    }
}

/// A step runs the lane form only for at least this many lanes; fewer go to the scalar
/// vertex with the others (the same numbers either way): the lane form costs about the
/// same for one live lane as for all of them (measured on the `crop` validation scene, an
/// area light and an environment over diffuse and rough surfaces, at 8 lanes: 0.85× the
/// scalar kernel with no minimum, 0.98× with 3; benches/RESULTS-lanes-spike.md).
const MIN_LANE_FORM: u32 = 3;

/// The next f32 above / below each lane (`geometry::ray::next_float_up` / `_down`).
#[inline(always)]
fn next_float(v: Floats, up: bool) -> Floats {
    let zero = v.eq(Floats::ZERO);
    let v0 = Floats::select(zero, Floats::splat(if up { 0.0 } else { -0.0 }), v);
    let bits = v0.to_bits();
    let grow = if up { v0.ge(Floats::ZERO) } else { !v0.gt(Floats::ZERO) };
    let stepped = Floats::from_bits(Ints::select(grow, bits + Ints::splat(1), bits + Ints::splat(-1)));
    let keep = v.ne(v) | v.eq(Floats::splat(if up { f32::INFINITY } else { f32::NEG_INFINITY }));
    Floats::select(keep, v, stepped)
}

/// `geometry::ray::offset_ray_origin` on lanes: p moved along ±n by |n|·p_error to w's
/// side, each coordinate rounded one ulp away from the surface.
#[inline(always)]
fn offset_origin(p: V3, p_error: V3, n: V3, w: V3) -> V3 {
    let d = n.abs().dot(p_error);
    let flip = w.dot(n).lt(Floats::ZERO);
    let offset = n.scale(Floats::select(flip, -d, d));
    let po = p + offset;
    V3 { x: round_away(po.x, offset.x), y: round_away(po.y, offset.y), z: round_away(po.z, offset.z) }
}

/// One coordinate of an offset origin rounded one ulp further in the offset's direction.
#[inline(always)]
fn round_away(po: Floats, offset: Floats) -> Floats {
    Floats::select(offset.gt(Floats::ZERO), next_float(po, true), Floats::select(offset.lt(Floats::ZERO), next_float(po, false), po))
}

/// The shading frame (s, t, n) of `normalmap::shading_frame`: s from ∂p/∂u made
/// orthogonal to n, else the branchless basis of n (`tangent::coordinate_system`).
#[inline(always)]
fn shading_frame(n: V3, dp_du: V3) -> [V3; 3] {
    let s = (dp_du - n.scale(n.dot(dp_du))).normalize_or_zero();
    let degenerate = s.x.eq(Floats::ZERO) & s.y.eq(Floats::ZERO) & s.z.eq(Floats::ZERO);
    let sign = n.z.sign_of();
    let a = -(Floats::ONE / (sign + n.z));
    let b = n.x * n.y * a;
    let basis = V3 { x: Floats::ONE + sign * n.x * n.x * a, y: sign * b, z: -(sign * n.x) };
    let s = V3::select(degenerate, basis, s);
    [s, n.cross(s), n]
}

#[inline(always)]
fn to_local(frame: &[V3; 3], v: V3) -> V3 {
    V3 { x: v.dot(frame[0]), y: v.dot(frame[1]), z: v.dot(frame[2]) }
}

#[inline(always)]
fn to_world(frame: &[V3; 3], v: V3) -> V3 {
    frame[0].scale(v.x) + frame[1].scale(v.y) + frame[2].scale(v.z)
}

impl<S: LaneSampler> Paths<S> {
    fn new() -> Paths<S> {
        Paths {
            live: Bools::NONE,
            tile_pixel: [0; LANES],
            sample: [0; LANES],
            pilot: Bools::NONE,
            position: [[0.0; 2]; LANES],
            film: [Floats::ZERO; 2],
            weight: [0.0; LANES],
            sensor_weight: [1.0; LANES],
            rng: S::new(),
            ray: Rays { o: V3::ZERO, d: V3::splat(Vec3::Z), t_max: Floats::ZERO },
            throughput: V3::ZERO,
            radiance: V3::ZERO,
            eta: Floats::ONE,
            depth: Ints::splat(0),
            prev_p: V3::ZERO,
            prev_pdf: Floats::ONE,
            prev_delta: Bools::ALL,
        }
    }

    /// Lane `lane` takes camera sample `sample` of tile pixel `i` (the scalar
    /// `render_tile`'s film position, filter weight and camera ray).
    #[inline(always)]
    fn start(&mut self, run: &TileRun, tile: &Tile, lane: usize, i: u32, sample: u32, adaptive: bool) {
        let world = run.world;
        let (x, y) = (tile.x0 + i % tile.width, tile.y0 + i / tile.width);
        // the numbers of the full film's pixel, so a crop draws what the uncropped film does
        let (crop_x, crop_y) = (world.crop.0 as u64, world.crop.1 as u64);
        let pixel = (y as u64 + crop_y) * world.camera.film_width() as u64 + x as u64 + crop_x;
        self.rng.seed_lane(lane, run.seed, pixel, sample as u64, adaptive);
        let [ux, uy] = self.rng.next_2d_lane(lane);
        let (pos, weight) = match run.splat {
            Some(_) => ([x as f32 + ux, y as f32 + uy], 1.0),
            None => world.filter.sample(x, y, [ux, uy]),
        };
        let fp = match run.splat {
            Some(_) => glam::Vec2::new((x as u64 + crop_x) as f32 + ux, (y as u64 + crop_y) as f32 + uy),
            None => world.film_position(pos[0], pos[1]),
        };
        if run.scene.pinhole.is_some() {
            // its ray is made with the others' (`aim`)
            (self.film[0].0[lane], self.film[1].0[lane]) = (fp.x, fp.y);
            self.sensor_weight[lane] = 1.0;
        } else {
            let ray = world.camera.ray(fp.x, fp.y);
            // a sensor that draws its own ray (a thin lens, a surface meter): from the lane's
            // next numbers, its weight on the sample (`Method::radiance`)
            let rng = &mut self.rng;
            let (ray, sensor_weight) = match world.camera.sample(&ray, world.geometry(), &mut || glam::Vec2::from(rng.next_2d_lane(lane))) {
                Some((r, w)) => (r, w),
                None => (ray, 1.0),
            };
            self.sensor_weight[lane] = sensor_weight;
            self.ray.o.set_lane(lane, ray.o);
            self.ray.d.set_lane(lane, ray.d);
            self.ray.t_max.0[lane] = ray.t_max;
            self.prev_p.set_lane(lane, ray.o);
        }
        self.tile_pixel[lane] = i;
        self.sample[lane] = sample;
        self.pilot.set(lane, adaptive && sample % 2 == 1);
        self.position[lane] = pos;
        self.weight[lane] = weight;
        self.throughput.set_lane(lane, Vec3::ONE);
        self.radiance.set_lane(lane, Vec3::ZERO);
        self.eta.0[lane] = 1.0;
        self.depth.0[lane] = 0;
        self.prev_pdf.0[lane] = 1.0;
        self.prev_delta.set(lane, true);
        self.live.set(lane, true);
    }

    /// The camera rays of the lanes of `m`, just started, through their film positions,
    /// where the camera is a pinhole (camera.rs; else `start` made them).
    #[inline(always)]
    fn aim(&mut self, run: &TileRun, m: Bools) {
        let Some(pinhole) = &run.scene.pinhole else { return };
        if !m.any() {
            return;
        }
        let (o, d, t_max) = pinhole_ray(pinhole, self.film[0], self.film[1]);
        let o = V3::from(o);
        self.ray.o = V3::select(m, o, self.ray.o);
        self.ray.d = V3::select(m, V3::from(d), self.ray.d);
        self.ray.t_max = Floats::select(m, t_max, self.ray.t_max);
        self.prev_p = V3::select(m, o, self.prev_p);
    }

    /// One vertex of every live path; returns the lanes whose path ended.
    #[inline(always)]
    fn step(&mut self, run: &TileRun) -> Bools {
        let (world, scene) = (run.world, run.scene);
        let live = self.live;
        let (mut hits, mut found) = trace(run, &self.ray, live);
        if scene.params.hide_emitters {
            // camera rays pass through the area emitters they meet (path.rs, Mitsuba's
            // skip_area_emitters): those lanes go on from behind the emitter
            for _ in 0..1024 {
                let mut skip = Bools::NONE;
                let mut bits = (hits.hit & self.depth.lt(Ints::splat(1))).bits();
                while bits != 0 {
                    let i = bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    skip.set(i, scene.shape_light[hits.shape[i] as usize] >= 0);
                }
                if !skip.any() {
                    break;
                }
                let past = offset_origin(hits.p, hits.p_error, hits.n_geo, self.ray.d);
                self.ray.o = V3::select(skip, past, self.ray.o);
                (hits, found) = trace(run, &self.ray, live);
            }
        }

        // direct: by light samples only, n of them at the lane form's vertices; else every
        // lane by the scalar estimator
        let light_only = scene.direct.and_then(|d| d.light_only());
        if let (Some(direct), None) = (&scene.direct, light_only) {
            self.direct_vertices(run, live, &found, direct);
            self.live = Bools::NONE;
            return live;
        }

        // the lanes whose surface has no lane form (and misses) take the scalar vertex
        let mut at = Bools::NONE;
        let mut bits = hits.hit.bits();
        while bits != 0 {
            let i = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            at.set(i, scene.vector_shape[hits.shape[i] as usize]);
        }
        // (the packet walk keeps no scalar hits: its lanes all stay on the lane form)
        if at.count() < MIN_LANE_FORM && !matches!(found, Found::Nothing) {
            at = Bools::NONE;
        }
        // a miss where no environment shines ends its path with nothing added: no scalar
        // vertex needed for it
        let scalar = if scene.environment { live.and_not(at) } else { (live & hits.hit).and_not(at) };
        let go_scalar = match &scene.direct {
            Some(direct) => {
                self.direct_vertices(run, scalar, &found, direct);
                Bools::NONE
            }
            None => self.scalar_vertices(run, scalar, &found),
        };
        if !at.any() {
            self.live = go_scalar;
            return live.and_not(go_scalar);
        }

        // per lane: the shape's material, light and normal orientation; where ρ is a
        // texture or the light met has no lane tables, the scalar surface (`Found::hit`)
        let (mut reflectance, mut back) = (V3::ZERO, V3::ZERO);
        let (mut twosided, mut flip, mut needs_surface) = (Bools::NONE, Bools::NONE, Bools::NONE);
        let mut light = Ints::splat(-1);
        let mut emitted = V3::ZERO;
        let mut hit_pdf_scale = Floats::ZERO; // pmf · 1/A of the light met
        let mut bits = at.bits();
        while bits != 0 {
            let i = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let shape = hits.shape[i] as usize;
            let front = scene.shape_material[shape] as usize;
            reflectance.set_lane(i, scene.reflectance[front]);
            let mut textured = scene.textured[front];
            if let Some(b) = scene.shape_back[shape] {
                back.set_lane(i, scene.reflectance[b as usize]);
                twosided.set(i, true);
                textured |= scene.textured[b as usize];
            }
            flip.set(i, scene.shape_flip[shape]);
            let l = scene.shape_light[shape];
            if l >= 0 {
                light.0[i] = l;
                match &scene.lights[l as usize] {
                    Some(ll) => {
                        emitted.set_lane(i, ll.radiance);
                        hit_pdf_scale.0[i] = scene.light_pmf[l as usize] * ll.inv_area;
                    }
                    None => textured = true,
                }
            }
            needs_surface.set(i, textured);
        }
        let n_geo = V3::select(flip, -hits.n_geo, hits.n_geo);
        let n_shading = V3::select(flip, -hits.n_shading, hits.n_shading);
        let p = hits.p;
        let dn = self.ray.d.normalize();
        let mut frame = shading_frame(n_shading, hits.dp_du);
        let mut wi = to_local(&frame, -dn);
        // twosided, seen from behind: the back material in the front frame mirrored (n, and
        // so wi.z and wo.z, negated), as `World::intersect` does
        let mirrored = twosided & wi.z.lt(Floats::ZERO);
        frame[2] = V3::select(mirrored, -frame[2], frame[2]);
        wi.z = Floats::select(mirrored, -wi.z, wi.z);
        let mut reflectance = V3::select(mirrored, back, reflectance);

        // emission met, MIS-weighted with the light sample's density of this direction
        let camera_vertex = self.depth.lt(Ints::splat(1));
        let visible = if scene.params.hide_emitters { !camera_vertex } else { Bools::ALL };
        let is_light = at & !light.lt(Ints::splat(0)) & visible;
        let cos = n_shading.dot(to_world(&frame, wi));
        let mut emits = is_light & cos.gt(Floats::ZERO);
        let w = p - self.prev_p;
        let d2 = w.length_squared();
        let nw = n_geo.dot(w).abs();
        let pdf_area = hit_pdf_scale * d2 * d2.sqrt() / nw;
        let pdf_ok = d2.gt(Floats::ZERO) & nw.gt(Floats::ZERO) & pdf_area.is_finite();
        let mut em_pdf = Floats::select(self.prev_delta | !pdf_ok, Floats::ZERO, pdf_area);
        // the scalar surface where the lanes lack a table: ρ by its texture, the emission
        // of a light without lane tables by its own `emitted` and `pdf`
        let mut bits = needs_surface.bits();
        while bits != 0 {
            let i = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let Some(hit) = found.hit(&world.accel, i) else { continue };
            let it = world.interaction(hit, self.ray.d.lane(i));
            if let Material::Diffuse(d) = &world.materials[it.material as usize] {
                reflectance.set_lane(i, world.material_context(&it).color(&d.reflectance));
            }
            if let Some(l) = it.light.filter(|&l| scene.lights[l as usize].is_none()) {
                let le = if is_light.at(i) { world.emitted(&it) } else { Vec3::ZERO };
                emitted.set_lane(i, le);
                emits.set(i, le != Vec3::ZERO);
                em_pdf.0[i] = if self.prev_delta.at(i) || le == Vec3::ZERO { 0.0 } else { world.light_pdf(l, self.prev_p.lane(i), &it) };
            }
        }
        let mis = power_heuristic(self.prev_pdf, em_pdf);
        let contribution = self.throughput.mul_each(emitted).scale(mis);
        self.radiance = V3::select(emits, self.radiance + contribution, self.radiance);

        // the depth limit
        let cut = if scene.params.max_depth >= 0 { (self.depth + Ints::splat(1)).ge(Ints::splat(scene.params.max_depth)) } else { Bools::NONE };
        let alive = at.and_not(cut);
        if !alive.any() {
            self.live = go_scalar;
            return live.and_not(go_scalar);
        }

        // next-event estimation: a point on a light (an emitter triangle on lanes, any
        // other light by its own `sample`, lane by lane), a shadow ray
        // (direct by light samples only: n of them, and the path ends)
        for _ in 0..light_only.unwrap_or(1) {
            let u_light = self.rng.next_1d(alive);
            let (ux, uy) = self.rng.next_2d(alive);
            let u_choice = self.rng.next_1d(alive);
            let (mut p0, mut e1, mut e2, mut n_l, mut le) = (V3::ZERO, V3::ZERO, V3::ZERO, V3::ZERO, V3::ZERO);
            let (mut inv_area, mut pmf, mut light_flip, mut chosen) = (Floats::ZERO, Floats::ZERO, Bools::NONE, Bools::NONE);
            let (mut sampled, mut infinite, mut delta) = (Bools::NONE, Bools::NONE, Bools::NONE);
            let (mut s_wi, mut s_p, mut s_pdf) = (V3::ZERO, V3::ZERO, Floats::ZERO);
            let mut bits = alive.bits();
            while bits != 0 {
                let i = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let Some((l, q)) = world.sample_light(u_light.0[i]) else { continue };
                pmf.0[i] = q;
                if let Some(k) = scene.triangle(l, u_choice.0[i]) {
                    let (t, ll) = (&scene.triangles[k], scene.lights[l].as_ref().expect("a lane light"));
                    p0.set_lane(i, t.p0);
                    e1.set_lane(i, t.e1);
                    e2.set_lane(i, t.e2);
                    n_l.set_lane(i, t.n);
                    le.set_lane(i, ll.radiance);
                    inv_area.0[i] = ll.inv_area;
                    light_flip.set(i, ll.flip);
                    chosen.set(i, true);
                } else if let Some(ls) = world.lights[l].sample(&world.light_context(), p.lane(i), glam::Vec2::new(ux.0[i], uy.0[i]), u_choice.0[i]) {
                    s_wi.set_lane(i, ls.wi);
                    s_p.set_lane(i, ls.p);
                    s_pdf.0[i] = ls.pdf;
                    le.set_lane(i, ls.radiance);
                    infinite.set(i, ls.infinite);
                    delta.set(i, ls.delta);
                    sampled.set(i, true);
                }
            }
            let below = ux.lt(uy);
            let b0 = Floats::select(below, ux * 0.5, ux - uy * 0.5);
            let b1 = Floats::select(below, uy - ux * 0.5, uy * 0.5);
            let b2 = Floats::ONE - b0 - b1;
            let y = p0 + e1.scale(b1) + e2.scale(b2);
            let w = y - p;
            let d2 = w.length_squared();
            let dist = d2.sqrt();
            let nw = n_l.dot(w);
            let pdf = Floats::select(sampled, s_pdf, inv_area * d2 * dist / nw.abs());
            let wi_light = V3::select(sampled, s_wi, w.scale(Floats::ONE / dist));
            let cos_light = nw / dist;
            // front side: the normal faces away from x (cos < 0), or towards it under flip
            let front = sampled | ((cos_light.lt(Floats::ZERO) ^ light_flip) & chosen);
            let wo = to_local(&frame, wi_light);
            let p_bsdf = wo.z * FRAC_1_PI;
            let f = reflectance.scale(p_bsdf);
            let mut ok = alive & front & pdf.gt(Floats::ZERO) & pdf.is_finite() & le.any_nonzero();
            ok = ok & wi.z.gt(Floats::ZERO) & wo.z.gt(Floats::ZERO) & f.any_nonzero();
            // to the point on the light (t < 1 − ε), or along the direction to an infinite one
            let target = V3::select(sampled, s_p, y);
            let towards = V3::select(infinite, wi_light, target - p);
            let origin = offset_origin(p, hits.p_error, n_geo, towards);
            let shadow = Rays {
                o: origin,
                d: V3::select(infinite, wi_light, target - origin),
                t_max: Floats::select(infinite, Floats::splat(f32::INFINITY), Floats::splat(1.0 - SHADOW_EPSILON)),
            };
            let blocked = blocked(run, &shadow, ok);
            ok = ok.and_not(blocked);
            let p_light = pdf * pmf;
            let weight = match (scene.direct, light_only) {
                (Some(d), Some(n)) => {
                    // each weighted 1/n; by mis, w(n·p_light, 0)/n (no BSDF sample)
                    let n = Floats::splat(n as f32);
                    let w = if d.strategy == Strategy::Mis {
                        Floats::select(delta, Floats::ONE, d.heuristic.weight(n * p_light, Floats::ZERO))
                    } else {
                        Floats::ONE
                    };
                    w / n
                }
                _ => Floats::select(delta, Floats::ONE, power_heuristic(p_light, p_bsdf)),
            };
            let contribution = self.throughput.mul_each(f.mul_each(le).scale(weight / p_light));
            self.radiance = V3::select(ok, self.radiance + contribution, self.radiance);
        }
        if light_only.is_some() {
            self.live = go_scalar;
            return live.and_not(go_scalar);
        }

        // the BSDF sample extends the path
        let _lobe = self.rng.next_1d(alive);
        let (ux, uy) = self.rng.next_2d(alive);
        let [x, y, z] = cosine_hemisphere_of(ux, uy);
        let wo = V3 { x, y, z };
        let pdf = wo.z * FRAC_1_PI;
        let mut go = alive & wi.z.gt(Floats::ZERO) & pdf.gt(Floats::ZERO);
        self.throughput = V3::select(go, self.throughput.mul_each(reflectance), self.throughput);
        let direction = to_world(&frame, wo);
        self.prev_p = V3::select(go, p, self.prev_p);
        self.prev_pdf = Floats::select(go, pdf, self.prev_pdf);
        self.prev_delta = self.prev_delta.and_not(go);
        self.ray.o = V3::select(go, offset_origin(p, hits.p_error, n_geo, direction), self.ray.o);
        self.ray.d = V3::select(go, direction, self.ray.d);
        self.ray.t_max = Floats::select(go, Floats::splat(f32::INFINITY), self.ray.t_max);
        self.depth = Ints::select(go, self.depth + Ints::splat(1), self.depth);
        let t_max = self.throughput.max_element();
        go = go & t_max.gt(Floats::ZERO);
        let roulette = go & self.depth.ge(Ints::splat(scene.params.rr_depth));
        let u_rr = self.rng.next_1d(roulette);
        let q = (t_max * self.eta * self.eta).min(Floats::splat(0.95));
        go = go.and_not(roulette & u_rr.ge(q));
        self.throughput = V3::select(roulette & go, self.throughput.scale(Floats::ONE / q), self.throughput);
        self.live = go | go_scalar;
        live.and_not(self.live)
    }

    /// `direct` by `direct`'s strategy at the camera rays' hits (`found`) of the lanes of
    /// `m`: the scalar estimator (render/direct.rs `seen`) on each lane's own numbers.
    #[inline(always)]
    fn direct_vertices(&mut self, run: &TileRun, m: Bools, found: &Found, direct: &Techniques) {
        let world = run.world;
        let mut bits = m.bits();
        while bits != 0 {
            let i = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let d = self.ray.d.lane(i);
            let it = found.hit(&world.accel, i).map(|h| world.interaction(h, d));
            let mut sampler = self.rng.take(i);
            let hide = run.scene.params.hide_emitters;
            let l = seen(world, it.as_ref(), d, &mut sampler, direct, hide);
            self.rng.put(i, sampler);
            self.radiance.set_lane(i, l);
        }
    }

    /// The scalar kernel's vertex (render/path.rs `PathState::vertex`) for each lane of
    /// `m`, on its own lane's numbers; returns the lanes whose paths go on.
    #[inline(always)]
    fn scalar_vertices(&mut self, run: &TileRun, m: Bools, found: &Found) -> Bools {
        let world = run.world;
        let mut go = Bools::NONE;
        let mut bits = m.bits();
        while bits != 0 {
            let i = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let ray = self.ray.lane(i);
            let it = found.hit(&world.accel, i).map(|h| world.interaction(h, ray.d));
            let mut path = PathState {
                ray,
                throughput: self.throughput.lane(i),
                result: self.radiance.lane(i),
                eta: self.eta.0[i],
                depth: self.depth.0[i],
                prev_p: self.prev_p.lane(i),
                prev_pdf: self.prev_pdf.0[i],
                prev_delta: self.prev_delta.at(i),
            };
            let mut sampler = self.rng.take(i);
            let on = path.vertex(world, it.as_ref(), &mut sampler, run.scene.params);
            self.rng.put(i, sampler);
            self.ray.o.set_lane(i, path.ray.o);
            self.ray.d.set_lane(i, path.ray.d);
            self.ray.t_max.0[i] = path.ray.t_max;
            self.throughput.set_lane(i, path.throughput);
            self.radiance.set_lane(i, path.result);
            self.eta.0[i] = path.eta;
            self.depth.0[i] = path.depth;
            self.prev_p.set_lane(i, path.prev_p);
            self.prev_pdf.0[i] = path.prev_pdf;
            self.prev_delta.set(i, path.prev_delta);
            go.set(i, on);
        }
        go
    }
}

/// The camera samples of a tile in the scalar order (sample index, then pixel), from
/// `from` until `until`; adaptive: of the active pixels only, each from its own next sample.
struct Samples {
    s: u32,
    i: u32,
    until: u32,
    pixels: u32,
    adaptive: bool,
}

impl Samples {
    fn new(tile: &Tile, from: u32, until: u32, adaptive: bool) -> Samples {
        let pixels = tile.width * tile.height;
        let first = if adaptive { (0..pixels as usize).filter(|&i| tile.active[i]).map(|i| tile.next_sample[i]).min().unwrap_or(until) } else { from };
        Samples { s: first.max(from), i: 0, until, pixels, adaptive }
    }

    /// The next (sample, tile pixel), if any.
    #[inline(always)]
    fn next(&mut self, tile: &Tile) -> Option<(u32, u32)> {
        while self.s < self.until && self.pixels > 0 {
            let (s, i) = (self.s, self.i);
            self.i += 1;
            if self.i == self.pixels {
                (self.i, self.s) = (0, self.s + 1);
            }
            if !self.adaptive || (tile.active[i as usize] && s >= tile.next_sample[i as usize]) {
                return Some((s, i));
            }
        }
        None
    }
}

/// A finished sample (`l`: its radiance, the sensor's weight included; the filter weight is
/// the lane's): into the window with its companions, or (adaptive, odd samples) its pixel's
/// pilot.
#[inline(always)]
fn finish<S: LaneSampler>(run: &TileRun, tile: &mut Tile, window: &mut TileWindow, paths: &Paths<S>, lane: usize, l: Vec3) {
    let (i, weight) = (paths.tile_pixel[lane], paths.weight[lane]);
    if paths.pilot.at(lane) {
        finish_pilot(tile, i, paths.sample[lane], l * weight);
    } else {
        finish_sample(run.splat, window, run.companions, i, paths.position[lane], l, weight);
    }
}

/// One tile's part of a pass: its samples [from, until) (`adaptive`: of its active pixels,
/// each from its own next sample), into its window.
pub struct TilePass<'a> {
    pub tile: &'a mut Tile,
    pub window: &'a mut TileWindow,
    pub from: u32,
    pub until: u32,
    pub adaptive: bool,
}

/// The samples of `pass` through the lanes; returns the samples drawn, and adds the
/// lane-steps to `occupancy`.
#[inline(always)]
pub fn run_tile<S: LaneSampler>(run: &TileRun, pass: TilePass, occupancy: &mut Occupancy) -> u64 {
    let TilePass { tile, window, from, until, adaptive } = pass;
    let mut samples = Samples::new(tile, from, until, adaptive);
    let mut drawn = 0u64;
    let mut paths = Paths::<S>::new();
    loop {
        let idle = !paths.live;
        for lane in 0..LANES {
            while !paths.live.at(lane) {
                let Some((s, i)) = samples.next(tile) else { break };
                drawn += 1;
                paths.start(run, tile, lane, i, s, adaptive);
                if run.scene.params.max_depth == 0 {
                    // no segment at all: the sample is 0, still splatted at its position
                    paths.live.set(lane, false);
                    finish(run, tile, window, &paths, lane, Vec3::ZERO);
                }
            }
        }
        paths.aim(run, idle & paths.live);
        if !paths.live.any() {
            break;
        }
        occupancy.steps += 1;
        occupancy.lane_steps += paths.live.count() as u64;
        let ended = paths.step(run);
        let mut bits = ended.bits();
        while bits != 0 {
            let i = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            finish(run, tile, window, &paths, i, paths.radiance.lane(i) * paths.sensor_weight[i]);
        }
    }
    if adaptive {
        for i in 0..tile.active.len() {
            if tile.active[i] {
                tile.next_sample[i] = until.max(tile.next_sample[i]);
            }
        }
    }
    drawn
}
