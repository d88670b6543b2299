//! The render loop: progressive passes over tiles, in parallel (rayon), until a stop rule
//! holds. Sample s of pixel p draws its numbers from (seed, p, s) only; a tile's samples go
//! into its f64 window in index order and the windows are folded into the store at fixed
//! sample indices (flushes.rs), each pixel taking its parts in tile order whatever the
//! threads (`render_span`), so the image is bit-identical on 1 or N threads and whatever
//! the pass schedule was — given which samples each pixel gets, which the stop rules fix.
//!
//! Stop rules, checked after every pass (a pass is never cut short, so the image written
//! after a time limit or a cancel has its true per-pixel counts):
//! * `spp` reached (every pixel);
//! * `target_error`: the 95% CI half-width of a pixel's luminance, 1.96·s_Y/√n, relative to
//!   max(Y, 1% of the image's mean Y) is ≤ target for at least `target_fraction` of the
//!   pixels, or `max_spp` is reached. With `adaptive`, converged pixels stop taking samples
//!   (see film.rs for why the image stays unbiased) and the rule is met when the fraction
//!   is; without it, all pixels go on. Convergence is tested only at the fixed checkpoints
//!   of [`Checkpoints`] (min_spp, then 25 % more each time, up to the goal), where a pass
//!   always ends; passes are sized by the clock between them, which changes no sample. So
//!   a target-error render, adaptive or not, is a function of its seed and options alone;
//! * `time_limit` reached (the next pass is sized to fit the time left), or the progress
//!   callback returns false (Ctrl-C in the CLI, KeyboardInterrupt in Python): these stop at
//!   a pass boundary that depends on timing, so such an image is reproducible only up to
//!   where it stopped (its per-pixel counts say where; the stop reason says why).

use std::time::Instant;

use rayon::prelude::*;

use super::checkpoints::Checkpoints;
use super::error::RenderError;
use super::film::{Film, PixelSums, Reconstruction, Tile, LUMINANCE, TILE_SIZE, WINDOW_BUDGET};
use super::flushes::Flushes;
use super::lanes::{self, Kernel, LaneScene};
use super::method::Method;
use super::outputs::{self, Channels};
use super::sampler::{Sampler, SamplerType};
use super::splat::Splat;
use super::tile_window::TileWindow;
use super::world::World;

/// The spp goal of a render that runs until its time limit is spent (no sample goal).
pub const UNBOUNDED_SPP: u32 = u32::MAX;

/// The most worker threads a render (or the CLI's integration) may ask for, in both faces.
pub const MAX_THREADS: usize = 1024;

#[derive(Clone, Debug)]
pub struct RenderOptions {
    pub method: Method,
    /// Samples per pixel (the target when no target error is given).
    pub spp: u32,
    pub seed: u64,
    /// Worker threads (None: all cores).
    pub threads: Option<usize>,
    /// Wall-clock budget in seconds.
    pub time_limit: Option<f64>,
    /// Relative 95% CI half-width to reach.
    pub target_error: Option<f64>,
    /// Fraction of pixels that must reach it.
    pub target_fraction: f64,
    /// Most samples per pixel under a target error.
    pub max_spp: u32,
    /// Fewest samples per pixel before the error is trusted: the first convergence
    /// checkpoint (sample indices: image and pilot samples together when adaptive).
    pub min_spp: u32,
    /// Send further samples only to unconverged pixels.
    pub adaptive: bool,
    /// Splatted (Mitsuba's film, the default) or filter-importance-sampled pixels (film.rs).
    pub reconstruction: Reconstruction,
    /// Which numbers camera samples draw (independent PCG or per-pixel Owen-scrambled Sobol).
    pub sampler: SamplerType,
    /// Keep each pixel's second moments for its standard error (32 of the film's 64 bytes a
    /// pixel); without, the errors are NaN (a non-adaptive target-error render keeps them).
    pub error_bars: bool,
    /// The further films of an `aov` or `moment` integrator (outputs.rs); plain: none.
    pub channels: Channels,
    /// EXPERIMENTAL: which kernel runs the samples (render/lanes: `Lanes` renders only the
    /// Cornell-box class of scenes and refuses the others). Default: the scalar kernel.
    pub kernel: Kernel,
}

impl RenderOptions {
    pub fn new(method: Method, spp: u32) -> RenderOptions {
        RenderOptions {
            method,
            spp,
            seed: 0,
            threads: None,
            time_limit: None,
            target_error: None,
            target_fraction: 0.95,
            max_spp: 1 << 16,
            min_spp: 16,
            adaptive: false,
            reconstruction: Reconstruction::Splat,
            sampler: SamplerType::Independent,
            error_bars: true,
            channels: Channels::default(),
            kernel: Kernel::Scalar,
        }
    }

    /// Every option in range, or an error naming it.
    pub fn validate(&self) -> Result<(), RenderError> {
        let bad = |m: String| Err(RenderError::InvalidArgument(m));
        if self.spp == 0 && self.target_error.is_none() {
            return bad("spp must be ≥ 1".into());
        }
        if self.spp == UNBOUNDED_SPP && self.target_error.is_none() && self.time_limit.is_none() {
            return bad("an unbounded spp needs a time_limit (or a target_error) to stop".into());
        }
        if let Some(t) = self.time_limit {
            if !(t > 0.0 && t.is_finite()) {
                return bad(format!("time_limit must be > 0 seconds, got {t}"));
            }
        }
        if let Some(e) = self.target_error {
            if !(e > 0.0 && e.is_finite()) {
                return bad(format!("target_error must be > 0, got {e}"));
            }
        }
        if !(self.target_fraction > 0.0 && self.target_fraction <= 1.0) {
            return bad(format!("target_fraction must be in (0, 1], got {}", self.target_fraction));
        }
        if self.max_spp == 0 {
            return bad("max_spp must be ≥ 1".into());
        }
        if let Some(t) = self.threads {
            if t == 0 || t > MAX_THREADS {
                return bad(format!("threads must be in 1..={MAX_THREADS}, got {t}"));
            }
        }
        if !self.channels.is_plain() {
            if self.adaptive {
                return bad("adaptive sampling is not available for an integrator of several images (aov, moment): give spp".into());
            }
            if self.target_error.is_some() {
                return bad("target_error is not available for an integrator of several images (aov, moment): give spp or a time_limit".into());
            }
        }
        if let Method::Path { max_depth, .. } = self.method {
            if max_depth < -1 {
                return bad(format!("max_depth must be ≥ −1, got {max_depth}"));
            }
        }
        Ok(())
    }

    /// The per-pixel sample goal.
    fn goal(&self) -> u32 {
        if self.target_error.is_some() {
            self.max_spp
        } else {
            self.spp
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    SamplesReached,
    TargetErrorReached,
    MaxSamplesReached,
    TimeLimit,
    Cancelled,
}

impl StopReason {
    pub fn describe(&self) -> &'static str {
        match self {
            StopReason::SamplesReached => "samples per pixel reached",
            StopReason::TargetErrorReached => "target error reached",
            StopReason::MaxSamplesReached => "max spp reached before the target error",
            StopReason::TimeLimit => "time limit reached",
            StopReason::Cancelled => "cancelled",
        }
    }
}

/// The state after a pass, given to the progress callback.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    pub pass: u32,
    /// Image samples per pixel so far (the mean over pixels).
    pub spp: f64,
    /// The per-pixel goal (spp, or max_spp under a target error; `UNBOUNDED_SPP` when the
    /// render runs until its time limit).
    pub spp_goal: u32,
    /// Camera samples drawn so far (all pixels).
    pub samples: u64,
    pub elapsed: f64,
    pub samples_per_second: f64,
    /// Under a target error: the fraction of pixels that reached it.
    pub converged: Option<f64>,
    /// Seconds left at the current rate to reach the spp goal (or the time limit).
    pub eta: f64,
}

/// A finished render.
#[derive(Clone, Debug)]
pub struct RenderOutput {
    pub film: Film,
    pub stop: StopReason,
    pub passes: u32,
    pub seconds: f64,
    pub samples: u64,
    /// Fraction of pixels at the target error (None without a target).
    pub converged: Option<f64>,
    pub method: Method,
    /// The further films (outputs.rs) and the channels they hold; empty and plain for one film.
    pub films: Vec<Film>,
    pub channels: Channels,
}

impl RenderOutput {
    /// The image: R, G, B (with `with_error` `stderr.R/G/B` and `spp`, Film::to_image) and,
    /// for an integrator of several films, their channels with their errors (outputs.rs).
    pub fn to_image(&self, with_error: bool) -> Result<crate::image::Image, crate::image::ImageError> {
        if self.channels.is_plain() {
            return self.film.to_image(with_error);
        }
        outputs::image(&self.film, &self.channels, &self.films, with_error)
    }

    pub fn samples_per_second(&self) -> f64 {
        self.samples as f64 / self.seconds.max(1e-9)
    }
}

/// Samples [from, until) of the tile's active pixels into its window, sample index first
/// (tile_window.rs); adaptive, each pixel from its own next sample and its odd samples into
/// its deciding estimate.
#[allow(clippy::too_many_arguments)]
#[inline]
fn render_tile(
    world: &World,
    method: &Method,
    sampler_type: SamplerType,
    seed: u64,
    splat: Option<&Splat>,
    tile: &mut Tile,
    window: &mut TileWindow,
    from: u32,
    until: u32,
    adaptive: bool,
) -> u64 {
    let mut drawn = 0u64;
    let pixels = (tile.width * tile.height) as usize;
    // a sample's numbers follow its pixel of the full film, so a crop draws what the same
    // pixels of the uncropped film draw
    let (crop_x, crop_y, film_width) = (world.crop.0 as u64, world.crop.1 as u64, world.camera.film_width() as u64);
    let first = if adaptive { (0..pixels).filter(|&i| tile.active[i]).map(|i| tile.next_sample[i]).min().unwrap_or(until) } else { from };
    for s in first.max(from)..until {
        for i in 0..pixels {
            if adaptive && (!tile.active[i] || s < tile.next_sample[i]) {
                continue;
            }
            let (x, y) = (tile.x0 + i as u32 % tile.width, tile.y0 + i as u32 / tile.width);
            let pixel = (y as u64 + crop_y) * film_width + x as u64 + crop_x;
            // adaptive: even samples feed the image, odd ones the pilot; each half must be a
            // low-discrepancy sequence of its own
            let mut sampler = if adaptive {
                Sampler::with_type_interleaved(sampler_type, seed, pixel, s as u64)
            } else {
                Sampler::with_type(sampler_type, seed, pixel, s as u64)
            };
            let u = sampler.next_2d();
            let pilot = adaptive && s % 2 == 1;
            let (pos, weight) = match splat {
                Some(_) => ([x as f32 + u.x, y as f32 + u.y], 1.0),
                None => world.filter.sample(x, y, [u.x, u.y]),
            };
            // the full film's position: from its integer pixel when splatting, so that a crop's
            // sample lands where the full film's does, to the bit
            let fp = match splat {
                Some(_) => glam::Vec2::new((x as u64 + crop_x) as f32 + u.x, (y as u64 + crop_y) as f32 + u.y),
                None => world.film_position(pos[0], pos[1]),
            };
            let ray = world.camera.ray(fp.x, fp.y);
            let l = method.radiance(world, &ray, &mut sampler) * weight;
            let l = if l.is_finite() { l.as_dvec3() } else { glam::DVec3::ZERO };
            let v = [l.x, l.y, l.z, LUMINANCE[0] * l.x + LUMINANCE[1] * l.y + LUMINANCE[2] * l.z];
            match splat {
                _ if pilot => tile.pilot[i].add(v[3], s.div_ceil(2)),
                Some(sp) if !sp.is_box() => window.add_splat(sp, pos[0] as f64, pos[1] as f64, v),
                _ => window.add_own(i, 1.0, v),
            }
            drawn += 1;
        }
    }
    if adaptive {
        for i in 0..pixels {
            if tile.active[i] {
                tile.next_sample[i] = until.max(tile.next_sample[i]);
            }
        }
    }
    drawn
}

/// Tiles rendered at once (then folded, film.rs): enough for every thread to have many,
/// within `WINDOW_BUDGET`.
fn tiles_in_flight(threads: usize, window_cells: usize, tiles: usize) -> usize {
    let window = (window_cells * std::mem::size_of::<PixelSums>()).max(1) as u64;
    let budget = (WINDOW_BUDGET / window).max(1) as usize;
    (64 * threads.max(1)).min(budget).min(tiles).max(1)
}

/// Samples [from, until) of every tile, then the fold of every window into the stores it
/// overlaps: tiles in groups of `windows.len()`, each group rendered in parallel, then
/// folded in parallel over the tiles receiving, each from its (≤ 9) neighbours in tile
/// order. So every pixel gets its parts in tile order, whatever the grouping and threads.
#[allow(clippy::too_many_arguments)]
fn render_span(
    world: &World,
    lane_scene: Option<&LaneScene>,
    options: &RenderOptions,
    film: &mut Film,
    windows: &mut [TileWindow],
    from: u32,
    until: u32,
    adaptive: bool,
) -> u64 {
    let (width, height, pad, tiles_x) = (film.width, film.height, film.pad(), film.tiles_x as usize);
    let (method, seed, sampler_type, splat) = (&options.method, options.seed, options.sampler, film.splat);
    let n = film.tiles.len();
    let group = windows.len().max(1);
    let mut drawn = 0;
    for start in (0..n).step_by(group) {
        let end = (start + group).min(n);
        let windows = &mut windows[..end - start];
        drawn += film.tiles[start..end]
            .par_iter_mut()
            .zip(windows.par_iter_mut())
            .map(|(tile, window)| {
                window.reset([tile.x0, tile.y0, tile.width, tile.height], pad, width, height);
                match lane_scene {
                    Some(scene) => {
                        let run = lanes::path::TileRun { world, scene, seed, film_width: width, splat: splat.as_ref() };
                        lanes::render_tile(&run, tile, window, from, until)
                    }
                    None => render_tile(world, method, sampler_type, seed, splat.as_ref(), tile, window, from, until, adaptive),
                }
            })
            .sum::<u64>();
        let windows = &*windows;
        let (lo, hi) = (start.saturating_sub(tiles_x + 1), (end + tiles_x + 1).min(n));
        film.tiles[lo..hi].par_iter_mut().enumerate().for_each(|(k, tile)| {
            let t = lo + k;
            let (tx, ty) = ((t % tiles_x) as i64, (t / tiles_x) as i64);
            for dy in -1..=1i64 {
                for dx in -1..=1i64 {
                    let (sx, sy) = (tx + dx, ty + dy);
                    if sx < 0 || sy < 0 || sx >= tiles_x as i64 {
                        continue;
                    }
                    let source = (sy * tiles_x as i64 + sx) as usize;
                    if (start..end).contains(&source) && windows[source - start].touched {
                        tile.fold(&windows[source - start]);
                    }
                }
            }
        });
    }
    if !adaptive {
        film.samples = until;
    }
    drawn
}

/// Memory this process may still allocate: the system's available memory (Linux:
/// MemAvailable of /proc/meminfo) or the address-space limit, whichever is smaller; None
/// where neither can be read.
fn available_memory() -> Option<u64> {
    #[cfg(target_os = "linux")]
    {
        let meminfo = std::fs::read_to_string("/proc/meminfo").ok()?;
        let kib: u64 = meminfo.lines().find(|l| l.starts_with("MemAvailable:"))?.split_whitespace().nth(1)?.parse().ok()?;
        let mut available = kib * 1024;
        let mut limit = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
        // SAFETY: getrlimit writes the struct it is given.
        if unsafe { libc::getrlimit(libc::RLIMIT_AS, &mut limit) } == 0 && limit.rlim_cur != libc::RLIM_INFINITY {
            // SAFETY: sysconf reads a constant of the system.
            let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) }.max(4096) as u64;
            let used = std::fs::read_to_string("/proc/self/statm").ok().and_then(|s| s.split_whitespace().next()?.parse::<u64>().ok()).unwrap_or(0) * page;
            #[allow(clippy::unnecessary_cast)] // rlim_t is u64 on Linux, narrower elsewhere
            let limit = limit.rlim_cur as u64;
            available = available.min(limit.saturating_sub(used));
        }
        Some(available)
    }
    #[cfg(not(target_os = "linux"))]
    None
}

/// A film that needs more than the memory available is refused, naming its size and need.
pub(crate) fn check_fits(width: u32, height: u32, need: u64, available: u64) -> Result<(), RenderError> {
    if need <= available {
        return Ok(());
    }
    let gib = |b: u64| b as f64 / (1u64 << 30) as f64;
    Err(RenderError::InvalidArgument(format!(
        "the film of {width}×{height} pixels needs about {:.1} GiB ({need} bytes, {} a pixel), more than the {:.1} GiB this process can have: render a smaller image",
        gib(need),
        need / (width as u64 * height as u64).max(1),
        gib(available)
    )))
}

/// Relative 95% CI half-width of luminance with the floor described above.
#[inline]
fn relative_half_width(mean_y: f64, stderr_y: f64, floor: f64) -> f64 {
    if !stderr_y.is_finite() {
        return f64::INFINITY;
    }
    1.96 * stderr_y / mean_y.abs().max(floor)
}

/// Pixels at the target error: by their pilot estimate (adaptive; with `retire`, those
/// also stop taking samples) or by their image estimate (which needs 2 samples for an
/// error). Called from the first checkpoint on: before it nothing is trusted.
fn converged_pixels(film: &mut Film, target: f64, adaptive: bool, retire: bool) -> u64 {
    let floor = 0.01 * film.mean_luminance().abs().max(1e-12);
    if adaptive {
        let mut ok = 0u64;
        for t in film.tiles.iter_mut() {
            for i in 0..t.pilot.len() {
                let (e, n) = (&t.pilot[i], t.next_sample[i] / 2);
                // a retired pixel stays converged: its pilot no longer changes
                let done = !t.active[i] || relative_half_width(e.mean(), e.std_error(n), floor) <= target;
                ok += u64::from(done);
                if done && retire {
                    t.active[i] = false;
                }
            }
        }
        ok
    } else {
        film.pixel_values().filter(|e| e.count >= 2 && relative_half_width(e.mean[3], e.std_error[3], floor) <= target).count() as u64
    }
}

/// Render the world with the options; `progress` is called after every pass and stops the
/// render (cleanly, after that pass) by returning false.
pub fn render(world: &World, options: &RenderOptions, progress: &mut dyn FnMut(&Progress) -> bool) -> Result<RenderOutput, RenderError> {
    options.validate()?;
    let pool = match options.threads {
        Some(n) => {
            Some(rayon::ThreadPoolBuilder::new().num_threads(n).build().map_err(|e| RenderError::InvalidArgument(format!("cannot start {n} threads: {e}")))?)
        }
        None => None,
    };
    let mut out = render_on_pool(world, options, pool.as_ref(), progress)?;
    // the further films of aov / moment: the same samples, as many as the main film took
    for pass in &options.channels.passes {
        if out.stop == StopReason::Cancelled {
            break;
        }
        let mut o = options.clone();
        o.channels = Channels::default();
        o.method = pass.method.clone();
        (o.spp, o.time_limit) = (out.film.samples.max(1), None);
        let more = render_on_pool(world, &o, pool.as_ref(), progress)?;
        (out.seconds, out.samples, out.passes) = (out.seconds + more.seconds, out.samples + more.samples, out.passes + more.passes);
        if more.stop == StopReason::Cancelled {
            out.stop = StopReason::Cancelled;
        }
        out.films.push(more.film);
    }
    if out.films.len() < options.channels.passes.len() {
        // cancelled before every film was made: the missing ones are empty
        while out.films.len() < options.channels.passes.len() {
            let (w, h) = world.size();
            out.films.push(Film::new(w, h, false, out.film.has_error_bars(), world.filter.x().filter(), options.reconstruction));
        }
    }
    out.channels = options.channels.clone();
    Ok(out)
}

fn render_on_pool(
    world: &World,
    options: &RenderOptions,
    pool: Option<&rayon::ThreadPool>,
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Result<RenderOutput, RenderError> {
    let (width, height) = world.size();
    let adaptive = options.adaptive && options.target_error.is_some();
    // the image's own error decides a non-adaptive target-error render
    let error_bars = options.error_bars || (options.target_error.is_some() && !adaptive);
    let need = Film::memory_estimate(width, height, adaptive, error_bars, world.filter.x().filter(), options.reconstruction);
    if let Some(available) = available_memory() {
        check_fits(width, height, need, available)?;
    }
    let lane_scene = match options.kernel {
        Kernel::Scalar => None,
        Kernel::Lanes => Some(LaneScene::new(world, &options.method, options.sampler, options.adaptive && options.target_error.is_some())?),
    };
    let mut film = Film::new(width, height, adaptive, error_bars, world.filter.x().filter(), options.reconstruction);
    let threads = pool.map_or_else(rayon::current_num_threads, |p| p.current_num_threads());
    let window_cells = TileWindow::largest_cells(TILE_SIZE, film.pad());
    let mut windows = vec![TileWindow::default(); tiles_in_flight(threads, window_cells, film.tiles.len())];
    let goal = options.goal();
    // adaptive: pixel sample indices alternate image / pilot, so draw twice the goal
    let index_goal = if adaptive { goal.saturating_mul(2) } else { goal };
    let pixels = (width as u64 * height as u64).max(1);
    let start = Instant::now();
    let mut drawn: u64 = 0;
    let mut pass = 0u32;
    let mut reached: u32 = 0; // sample index all active pixels have reached
    let mut converged = None;
    // convergence is tested at these sample indices only (never by the clock)
    let checkpoints = Checkpoints::new(options.min_spp, index_goal, adaptive);
    // the windows are folded into the store at these sample indices only (flushes.rs)
    let flushes = Flushes::new(pixels, index_goal, adaptive, options.target_error.map(|_| checkpoints));
    let stop = loop {
        // size the pass: 2 samples first, then about half a second of work, within the goal
        let elapsed = start.elapsed().as_secs_f64();
        let rate = if elapsed > 0.0 && drawn > 0 { drawn as f64 / elapsed } else { 0.0 };
        let active_pixels: u64 = if adaptive { film.tiles.iter().flat_map(|t| t.active.iter()).filter(|&&a| a).count() as u64 } else { pixels };
        // the first pass takes 2 samples (4 adaptive: 2 image + 2 pilot), so that every
        // image, even one stopped by time after a single pass, has a standard error
        let mut step = if pass == 0 {
            if adaptive {
                4
            } else {
                2
            }
        } else {
            let per_pass = (rate * 0.5 / active_pixels.max(1) as f64).floor() as u32;
            per_pass.clamp(1, 1 << 14)
        };
        // a time limit may cut the pass short of the flush boundary (flushes.rs)
        let mut time_cut = None;
        if let Some(limit) = options.time_limit {
            if rate > 0.0 {
                let left = (limit - elapsed).max(0.0);
                let fit = (left * rate / active_pixels.max(1) as f64).floor() as u32;
                let fit = fit.max(1);
                step = step.min(fit);
                time_cut = Some(reached.saturating_add(fit + u32::from(adaptive && fit % 2 == 1)));
            }
        }
        if adaptive && step % 2 == 1 {
            step += 1;
        }
        let mut until = reached.saturating_add(step).min(index_goal);
        if options.target_error.is_some() {
            // a pass ends at the next checkpoint at the latest (checkpoints are even when
            // adaptive, so image/pilot pairs stay whole)
            until = until.min(checkpoints.next_after(reached));
        }
        // whole flush spans, unless the time limit says otherwise
        let rounded = flushes.round_up(reached, until);
        until = match time_cut {
            Some(cut) if rounded > cut => until,
            _ => rounded,
        };
        let mut work = || {
            let mut drawn = 0;
            let mut from = reached;
            while from < until {
                let to = flushes.next_after(from).min(until);
                drawn += render_span(world, lane_scene.as_ref(), options, &mut film, &mut windows, from, to, adaptive);
                from = to;
            }
            drawn
        };
        drawn += match pool {
            Some(p) => p.install(work),
            None => work(),
        };
        pass += 1;
        reached = until;

        // convergence: the fraction is reported after every pass; pixels retire and the
        // render stops on it only at a checkpoint
        let at_checkpoint = options.target_error.is_some() && checkpoints.is_checkpoint(reached);
        if let Some(target) = options.target_error {
            let ok = if reached >= checkpoints.first() { converged_pixels(&mut film, target, adaptive, at_checkpoint) } else { 0 };
            converged = Some(ok as f64 / pixels as f64);
        }
        let elapsed = start.elapsed().as_secs_f64();
        let samples_per_second = drawn as f64 / elapsed.max(1e-9);
        let spp_mean = film.total_samples() as f64 / pixels as f64;
        let left_samples = (index_goal.saturating_sub(reached)) as f64 * pixels as f64;
        let mut eta = left_samples / samples_per_second.max(1e-9);
        if let Some(limit) = options.time_limit {
            eta = eta.min((limit - elapsed).max(0.0));
        }
        let keep_going = progress(&Progress { pass, spp: spp_mean, spp_goal: goal, samples: drawn, elapsed, samples_per_second, converged, eta });
        if let (Some(c), true) = (converged, at_checkpoint) {
            if c >= options.target_fraction {
                break StopReason::TargetErrorReached;
            }
        }
        if reached >= index_goal || (adaptive && film.tiles.iter().all(|t| t.active.iter().all(|a| !a))) {
            break if options.target_error.is_some() { StopReason::MaxSamplesReached } else { StopReason::SamplesReached };
        }
        if !keep_going {
            break StopReason::Cancelled;
        }
        if let Some(limit) = options.time_limit {
            if elapsed >= limit {
                break StopReason::TimeLimit;
            }
        }
    };
    let seconds = start.elapsed().as_secs_f64();
    Ok(RenderOutput {
        film,
        stop,
        passes: pass,
        seconds,
        samples: drawn,
        converged,
        method: options.method.clone(),
        films: Vec::new(),
        channels: Channels::default(),
    })
}
