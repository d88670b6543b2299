//! The SIMD-across-paths kernel (issue 17): LANES (16) paths run at once, one per f32 lane,
//! through the same estimator as the scalar `path` kernel (path.rs here gives the
//! formulas; it draws the scalar sampler's numbers, rng.rs), for the renders it covers so
//! far (scene.rs: the `path` integrator, and `direct` by mis as the path of depth 2; any
//! sampler and scene; `direct` by light samples only on lanes too, by its direction
//! strategies with its camera rays on lanes and its shading lane by lane). Vertices on diffuse surfaces run on lanes; every other vertex
//! runs the scalar kernel's own vertex function for its lane. `Kernel::Auto`, the default, runs it where a render is in that
//! class and the scalar kernel elsewhere; `Kernel::Lanes` asks for it and refuses a render
//! outside the class with an error naming what is outside; `Kernel::Scalar` is the
//! readable reference. Only the main film of a render runs here (an aov / moment
//! integrator's further films and the denoiser's feature films are other estimators).
//!
//! | file | concept |
//! |---|---|
//! | simd.rs | the lane types Floats / Ints / Bools / V3 |
//! | rng.rs | a PCG32 stream per lane, seeded per (seed, pixel, sample) |
//! | sampler.rs | the lanes' samplers (independent, Sobol) and their hand-over to the scalar vertex |
//! | scene.rs | the flat tables gathered from, and the class check |
//! | rays.rs | closest-hit and occlusion queries of a packet, lane by lane (the BVH), and each lane's hit in the scalar form |
//! | traverse.rs | the same queries, the packet walking the BVH together |
//! | packet.rs | the watertight triangle test of a packet's rays at once |
//! | surface.rs | the surface at a packet's hits, on lanes |
//! | path.rs | the lane path loop with path regeneration |
//! | film.rs | a finished sample into the tile's window |
//!
//! SIMD mechanism: plain `[f32; LANES]` lanes (LANES = 16, simd.rs) whose operations are
//! loops LLVM vectorises, the whole tile loop compiled three times — for AVX-512
//! (F/VL/BW/DQ: one zmm register an operation), for AVX2 + FMA (two ymm registers) and
//! portably (SSE2 on x86-64, NEON on aarch64: four xmm / q registers) — by
//! `#[target_feature]` on the entries, everything below `#[inline(always)]`; the widest
//! the CPU has is taken after runtime detection (`has_avx512`, then
//! `geometry::bvh8::has_avx2`). MONTELUX_NO_AVX512 forces the AVX2 copy, MONTELUX_NO_AVX2
//! the portable one. All three copies run 16 lanes and the same IEEE operations (no
//! contraction into FMA): AVX-512 and AVX2 give the same image bit for bit, the portable
//! copy the same to rounding (the traversal's portable lanes group some operations
//! differently; tests/render_cli.rs checks both); one width everywhere also keeps a
//! render's samples in the same packets on every CPU. Sixteen lanes measured
//! faster than eight on the AVX2 copy too (the per-packet work — masks, loops over lanes,
//! the ray queries' set-up — is shared by twice the paths: benches/RESULTS-lanes-spike.md,
//! 2026-12-25 third section). Why not `pulp` or `multiversion`: the engine already
//! dispatches its traversal this way (accel.rs), so no new dependency and one detection
//! for both; the lane code stays readable scalar-looking Rust, and math written once over
//! the lane type (`mc::lane::Lane`, for f32 and Floats: so far the cosine warp of
//! scene/bsdf/cosine.rs, the MIS weights of render/strategy.rs and the pinhole camera of
//! render/camera.rs) runs in both kernels, tested bit for bit lane by lane (simd.rs,
//! render/camera.rs). `std::simd` is nightly-only; `wide` has no runtime dispatch.

mod film;
mod packet;
pub mod path;
mod rays;
mod rng;
mod sampler;
pub mod scene;
pub mod simd;
mod surface;
mod traverse;

use std::sync::atomic::{AtomicU64, Ordering};

pub use scene::LaneScene;

use super::error::RenderError;
use super::film::Tile;
use super::method::Method;
use super::sampler::SamplerType;
use super::tile_window::TileWindow;
use super::world::World;
use path::{TilePass, TileRun};
use sampler::LaneSampler;

/// `Kernel::Auto` takes the lane kernel where every light is sampled on lanes
/// (`LaneScene::lane_lights`) and at least this share of the camera's view has the lane
/// form (`LaneScene::view_share`). Measured on the validation scenes against the scalar
/// kernel (benches/RESULTS-lanes-spike.md): lanes gained 1.10–1.34× on such scenes, and lost
/// up to 10% where under about a third of the vertices had the lane form or where an
/// environment or other lights were sampled lane by lane.
const AUTO_VIEW_SHARE: f64 = 0.5;

/// Which kernel runs the camera samples.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Kernel {
    /// `Lanes` where the render is in its class (the module header), else `Scalar`.
    #[default]
    Auto,
    /// One path at a time (render/path.rs), every feature: the readable reference.
    Scalar,
    /// A packet of paths per instruction (this module); a render outside its class is refused.
    Lanes,
}

impl Kernel {
    /// `auto`, `scalar` or `lanes`.
    pub fn from_name(name: &str) -> Option<Kernel> {
        match name {
            "auto" => Some(Kernel::Auto),
            "scalar" => Some(Kernel::Scalar),
            "lanes" => Some(Kernel::Lanes),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Kernel::Auto => "auto",
            Kernel::Scalar => "scalar",
            Kernel::Lanes => "lanes",
        }
    }
}

/// The lane kernel's tables for a render by `kernel`: Some where the lane kernel runs it
/// (`Lanes`: else the error naming what is outside its class; `Auto`: where it is in the
/// class and the lane form pays: `AUTO_VIEW_SHARE`), None where the scalar kernel does.
pub(crate) fn scene_for(kernel: Kernel, world: &World, method: &Method, sampler: SamplerType) -> Result<Option<LaneScene>, RenderError> {
    match kernel {
        Kernel::Scalar => Ok(None),
        Kernel::Lanes => LaneScene::new(world, method, sampler).map(Some),
        // where few vertices have the lane form, or their light samples are taken lane by
        // lane, most of the work is the scalar code's: the scalar kernel does it without
        // the lanes' bookkeeping
        // (nor does `direct` shaded lane by lane: `LaneScene::direct` but by light samples only)
        Kernel::Auto => Ok(LaneScene::new(world, method, sampler)
            .ok()
            .filter(|s| s.direct.is_none_or(|d| d.light_only().is_some()) && s.lane_lights() && s.view_share(world) >= AUTO_VIEW_SHARE)),
    }
}

/// Lane-steps of the path loop: `steps` packet steps, `lane_steps` live lanes summed over
/// them; occupancy = lane_steps / (LANES · steps).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Occupancy {
    pub steps: u64,
    pub lane_steps: u64,
}

impl Occupancy {
    pub fn fraction(&self) -> f64 {
        self.lane_steps as f64 / (simd::LANES as u64 * self.steps).max(1) as f64
    }
}

static STEPS: AtomicU64 = AtomicU64::new(0);
static LANE_STEPS: AtomicU64 = AtomicU64::new(0);

/// The lane-steps of every lane render of this process so far (for benchmarks).
pub fn occupancy() -> Occupancy {
    Occupancy { steps: STEPS.load(Ordering::Relaxed), lane_steps: LANE_STEPS.load(Ordering::Relaxed) }
}

/// Samples [from, until) of the tile into its window by the lane kernel (`adaptive`: of
/// its active pixels, each from its own next sample, odd samples into its pilot estimate,
/// as the scalar `render_tile`); the samples drawn.
pub(crate) fn render_tile(run: &TileRun, tile: &mut Tile, window: &mut TileWindow, from: u32, until: u32, adaptive: bool) -> u64 {
    let pass = TilePass { tile, window, from, until, adaptive };
    let mut occupancy = Occupancy::default();
    let drawn = match run.scene.sampler {
        SamplerType::Independent => render_tile_on::<rng::PcgLanes>(run, pass, &mut occupancy),
        SamplerType::Sobol => render_tile_on::<sampler::SobolLanes>(run, pass, &mut occupancy),
    };
    STEPS.fetch_add(occupancy.steps, Ordering::Relaxed);
    LANE_STEPS.fetch_add(occupancy.lane_steps, Ordering::Relaxed);
    drawn
}

/// `render_tile` with the lane sampler S, on the CPU's widest path.
#[inline(always)]
fn render_tile_on<S: LaneSampler>(run: &TileRun, pass: TilePass, occupancy: &mut Occupancy) -> u64 {
    #[cfg(target_arch = "x86_64")]
    if has_avx512() {
        // SAFETY: the CPU has AVX-512 F/VL/BW/DQ, AVX2 and FMA (checked at run time).
        return unsafe { render_tile_avx512::<S>(run, pass, occupancy) };
    }
    #[cfg(target_arch = "x86_64")]
    if crate::geometry::bvh8::has_avx2() {
        // SAFETY: the CPU has AVX2 and FMA (checked at run time).
        return unsafe { render_tile_avx2::<S>(run, pass, occupancy) };
    }
    path::run_tile::<S>(run, pass, occupancy)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq,avx2,fma,bmi1")]
unsafe fn render_tile_avx512<S: LaneSampler>(run: &TileRun, pass: TilePass, occupancy: &mut Occupancy) -> u64 {
    path::run_tile::<S>(run, pass, occupancy)
}

/// The CPU has AVX-512 F/VL/BW/DQ (and AVX2), and MONTELUX_NO_AVX512 is unset.
#[cfg(target_arch = "x86_64")]
fn has_avx512() -> bool {
    use std::sync::atomic::{AtomicU8, Ordering};
    // 0: not checked yet, 1: no, 2: yes.
    static STATE: AtomicU8 = AtomicU8::new(0);
    match STATE.load(Ordering::Relaxed) {
        0 => {
            let yes = crate::geometry::bvh8::has_avx2()
                && std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512vl")
                && std::arch::is_x86_feature_detected!("avx512bw")
                && std::arch::is_x86_feature_detected!("avx512dq")
                && std::env::var_os("MONTELUX_NO_AVX512").is_none();
            STATE.store(1 + yes as u8, Ordering::Relaxed);
            yes
        }
        s => s == 2,
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1")]
unsafe fn render_tile_avx2<S: LaneSampler>(run: &TileRun, pass: TilePass, occupancy: &mut Occupancy) -> u64 {
    path::run_tile::<S>(run, pass, occupancy)
}
