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

use super::checkpoints::Checkpoints;
use super::companion::Companion;
use super::error::RenderError;
use super::feature_films;
use super::features::Feature;
use super::film::Film;
use super::flushes::Flushes;
use super::lanes::{self, Kernel};
use super::method::Method;
use super::outputs::Channels;
use super::spans::{LocalRunner, PassRunner};
use super::world::World;

pub use super::options::{RenderOptions, MAX_THREADS, UNBOUNDED_SPP};

pub use super::outcome::{Progress, RenderOutput, StopReason};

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
    render_with(world, options, None, None, progress)
}

/// [`render`] with the passes run by `runner` (None: on this process's threads, spans.rs)
/// and, with `resume`, continuing the film of an earlier render of the same scene and
/// options from where it stopped (film_state.rs): its next sample indices are drawn, so the
/// result is the render that had gone on.
pub fn render_with<'s>(
    world: &World,
    options: &RenderOptions,
    runner: Option<&mut (dyn PassRunner + 's)>,
    resume: Option<Film>,
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Result<RenderOutput, RenderError> {
    options.validate()?;
    if let Method::PTracer(pt) = options.method {
        // light paths land in any pixel: their own loop (ptracer.rs), not tiles of pixels
        if resume.is_some() {
            return Err(RenderError::InvalidArgument("ptracer cannot resume a render: render it again".into()));
        }
        if runner.is_some() {
            return Err(RenderError::InvalidArgument("ptracer renders on this process's threads only (not in bands of other processes)".into()));
        }
        if options.kernel == Kernel::Lanes {
            return Err(RenderError::InvalidArgument("ptracer has no lanes kernel: use the scalar kernel".into()));
        }
        return super::ptracer::render(world, options, pt, progress);
    }
    if resume.is_some() && !options.channels.is_radiance_only() {
        return Err(RenderError::InvalidArgument("an integrator of several images (aov, moment) cannot resume a render: render it again".into()));
    }
    let pool = match (options.threads, &runner) {
        (Some(n), None) => {
            Some(rayon::ThreadPoolBuilder::new().num_threads(n).build().map_err(|e| RenderError::InvalidArgument(format!("cannot start {n} threads: {e}")))?)
        }
        _ => None,
    };
    let lane_scene = lanes::scene_for(options.kernel, world, &options.method, options.sampler)?;
    let kernel = if lane_scene.is_some() { Kernel::Lanes } else { Kernel::Scalar };
    let out = match runner {
        // the bands' processes choose the same way (bands.rs)
        Some(r) => run_films(world, options, r, resume, progress),
        None => {
            let mut local = LocalRunner { world, lane_scene, pool: pool.as_ref(), windows: Vec::new() };
            run_films(world, options, &mut local, resume, progress)
        }
    };
    out.map(|o| RenderOutput { kernel, ..o })
}

/// The main film, then the further films of an aov or moment integrator.
fn run_films(
    world: &World,
    options: &RenderOptions,
    runner: &mut dyn PassRunner,
    resume: Option<Film>,
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Result<RenderOutput, RenderError> {
    // the companion films (companion.rs: moment's films of the main estimator) in the main
    // film's own passes, where the runner can; the other further films after it
    let companions = if runner.fills_companions() && resume.is_none() { Companion::of_render(&options.method, &options.channels) } else { Vec::new() };
    let kinds: Vec<Companion> = companions.iter().map(|(_, c)| *c).collect();
    let mut out = run_passes(world, options, 0, runner, resume, progress, &kinds)?;
    let mut filled: Vec<Option<Film>> = vec![None; options.channels.passes.len()];
    for ((k, _), film) in companions.iter().zip(std::mem::take(&mut out.films)) {
        filled[*k] = Some(film);
    }
    // the further films of aov / moment: the same samples, as many as the main film took
    for k in 0..options.channels.passes.len() {
        if let Some(film) = filled[k].take() {
            out.films.push(film);
            continue;
        }
        if out.stop == StopReason::Cancelled {
            // cancelled before this film was made: it stays empty
            out.films.push(empty_film(world, options, &out.film));
            continue;
        }
        // an adaptive main film's count: its mean image samples per pixel
        let samples = if out.film.adaptive { out.film.total_samples().div_ceil(out.film.pixel_count().max(1)) as u32 } else { out.film.samples };
        let o = film_options(options, k + 1, samples);
        // a feature film may start from the one before it (feature_films.rs)
        let more = feature_film(world, &o, out.films.last(), progress, |o, start, progress| run_passes(world, o, k + 1, runner, start, progress, &[]))?;
        (out.seconds, out.samples, out.passes) = (out.seconds + more.seconds, out.samples + more.samples, out.passes + more.passes);
        if more.stop == StopReason::Cancelled {
            out.stop = StopReason::Cancelled;
        }
        out.films.push(more.film);
    }
    out.channels = options.channels.clone();
    Ok(out)
}

/// An empty further film beside `main`.
fn empty_film(world: &World, options: &RenderOptions, main: &Film) -> Film {
    let (w, h) = world.size();
    Film::new(w, h, false, main.has_error_bars(), world.filter.x().filter(), options.reconstruction)
}

/// A feature film rendered by `run` (its options, the film to start from, the progress): the
/// fine emission film from and after the emission film before it (feature_films.rs).
fn feature_film<R>(
    world: &World,
    options: &RenderOptions,
    before: Option<&Film>,
    progress: &mut dyn FnMut(&Progress) -> bool,
    run: R,
) -> Result<RenderOutput, RenderError>
where
    R: FnOnce(&RenderOptions, Option<Film>, &mut dyn FnMut(&Progress) -> bool) -> Result<RenderOutput, RenderError>,
{
    let fine = matches!(options.method, Method::Feature(Feature::Emission { fine: true, .. }));
    let emission = before.filter(|_| fine);
    let start = emission.map(|e| feature_films::fine_start(new_film(world, options), e));
    let mut out = run(options, start, progress)?;
    if let Some(e) = emission {
        feature_films::fill_unsampled(&mut out.film, e);
    }
    Ok(out)
}

/// The feature films of a render of `options` (its size, filter, reconstruction, sampler and
/// seed) whose image has `image_spp` samples per pixel: what a denoiser needs for a render
/// that has none (a merged one; its emission film then holds other samples than the image,
/// so it is only in expectation what the image saw directly).
pub fn render_feature_films(world: &World, options: &RenderOptions, image_spp: u32) -> Result<Vec<(Feature, Film)>, RenderError> {
    let mut films: Vec<(Feature, Film)> = Vec::new();
    for feature in feature_films::of(&options.method, feature_films::has_fine_emission(options)) {
        let mut o = options.clone();
        o.method = Method::Feature(feature);
        o.channels = Channels::default();
        feature_films::film_options(feature, &mut o, image_spp);
        let out = feature_film(world, &o, films.last().map(|(_, f)| f), &mut |_| true, |o, start, progress| render_with(world, o, None, start, progress))?;
        films.push((feature, out.film));
    }
    Ok(films)
}

/// The options of film `index` of a render (0: the main film; k ≥ 1: the k-th further film
/// of an aov or moment integrator, outputs.rs, with the main film's `samples` per pixel).
pub fn film_options(options: &RenderOptions, index: usize, samples: u32) -> RenderOptions {
    if index == 0 {
        return options.clone();
    }
    let mut o = options.clone();
    o.channels = Channels::default();
    o.method = options.channels.passes[index - 1].method.clone();
    (o.spp, o.time_limit, o.made_from_spp) = (samples.max(1), None, samples);
    if let Method::Feature(f) = o.method {
        // guides, at the main film's count or their own (feature_films.rs)
        feature_films::film_options(f, &mut o, samples.max(1));
    }
    o
}

/// The fixed points of a render of `pixels` pixels (checkpoints.rs, flushes.rs): where
/// convergence is tested, where windows are folded, and the sample index goal; a function of
/// the options and the size alone, so every process that renders part of it agrees.
pub fn schedule(options: &RenderOptions, pixels: u64) -> (Checkpoints, Flushes, u32) {
    let adaptive = options.adaptive && options.target_error.is_some();
    let goal = options.goal();
    // adaptive: pixel sample indices alternate image / pilot, so draw twice the goal
    let index_goal = if adaptive { goal.saturating_mul(2) } else { goal };
    // convergence is tested at these sample indices only (never by the clock)
    let checkpoints = Checkpoints::new(options.min_spp, index_goal, adaptive);
    // the windows are folded into the store at these sample indices only (flushes.rs)
    let flushes = Flushes::new(pixels.max(1), index_goal, adaptive, options.target_error.map(|_| checkpoints));
    (checkpoints, flushes, index_goal)
}

/// The film a render of these options makes (empty).
pub fn new_film(world: &World, options: &RenderOptions) -> Film {
    let (width, height) = world.size();
    let adaptive = options.adaptive && options.target_error.is_some();
    // the image's own error decides a non-adaptive target-error render
    let error_bars = options.error_bars || (options.target_error.is_some() && !adaptive);
    Film::new(width, height, adaptive, error_bars, world.filter.x().filter(), options.reconstruction)
}

#[allow(clippy::too_many_arguments)]
fn run_passes(
    world: &World,
    options: &RenderOptions,
    film_index: usize,
    runner: &mut dyn PassRunner,
    resume: Option<Film>,
    progress: &mut dyn FnMut(&Progress) -> bool,
    companions: &[Companion],
) -> Result<RenderOutput, RenderError> {
    let (width, height) = world.size();
    let adaptive = options.adaptive && options.target_error.is_some();
    let error_bars = options.error_bars || (options.target_error.is_some() && !adaptive);
    let need = Film::memory_estimate(width, height, adaptive, error_bars, world.filter.x().filter(), options.reconstruction);
    if let Some(available) = available_memory() {
        check_fits(width, height, need.saturating_mul(1 + companions.len() as u64), available)?;
    }
    let mut film = new_film(world, options);
    // the companion films, filled in the same passes (returned in `films`)
    let mut others: Vec<Film> = companions.iter().map(|_| new_film(world, options)).collect();
    let goal = options.goal();
    let pixels = (width as u64 * height as u64).max(1);
    let (checkpoints, flushes, index_goal) = schedule(options, pixels);
    // sample index all active pixels have reached
    let mut reached: u32 = 0;
    if let Some(earlier) = resume {
        let fits = (earlier.width, earlier.height, earlier.adaptive, earlier.has_error_bars(), earlier.splat.is_some())
            == (film.width, film.height, film.adaptive, film.has_error_bars(), film.splat.is_some());
        if !fits {
            return Err(RenderError::InvalidArgument(format!(
                "the render to resume is a {}×{} film{}{}; these options make a {}×{} film{}{}",
                earlier.width,
                earlier.height,
                if earlier.adaptive { ", adaptive" } else { "" },
                if earlier.has_error_bars() { ", with error bars" } else { ", without error bars" },
                film.width,
                film.height,
                if film.adaptive { ", adaptive" } else { "" },
                if film.has_error_bars() { ", with error bars" } else { ", without error bars" },
            )));
        }
        reached = if earlier.adaptive { earlier.tiles.iter().flat_map(|t| t.next_sample.iter().copied()).max().unwrap_or(0) } else { earlier.samples };
        if reached >= index_goal && index_goal > 0 {
            let have = if adaptive { reached / 2 } else { reached };
            return Err(RenderError::InvalidArgument(format!(
                "the render to resume already has {have} samples per pixel, the goal of these options ({goal}): ask for more (spp, max_spp or a time limit)"
            )));
        }
        film = earlier;
    }
    let start = Instant::now();
    let mut drawn: u64 = 0;
    let mut pass = 0u32;
    let first_pass = reached;
    let mut converged = None;
    let stop = loop {
        // size the pass: 2 samples first, then about half a second of work, within the goal
        let elapsed = start.elapsed().as_secs_f64();
        let rate = if elapsed > 0.0 && drawn > 0 { drawn as f64 / elapsed } else { 0.0 };
        let active_pixels: u64 = if adaptive { film.tiles.iter().flat_map(|t| t.active.iter()).filter(|&&a| a).count() as u64 } else { pixels };
        // the first pass takes 2 samples (4 adaptive: 2 image + 2 pilot), so that every
        // image, even one stopped by time after a single pass, has a standard error
        let mut step = if pass == 0 && first_pass == 0 {
            if adaptive {
                4
            } else {
                2
            }
        } else {
            let per_pass = (rate * runner.pass_seconds() / active_pixels.max(1) as f64).floor() as u32;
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
        let ran = if companions.is_empty() {
            runner.run(options, film_index, &mut film, &flushes, reached, until)
        } else {
            let mut pairs: Vec<(Companion, &mut Film)> = companions.iter().copied().zip(others.iter_mut()).collect();
            runner.run_companions(options, &mut film, &mut pairs, &flushes, reached, until)
        };
        match ran {
            Ok(n) => drawn += n,
            // a pass that could not finish leaves the film as it was: the passes before it stay
            Err(RenderError::Cancelled) => break StopReason::Cancelled,
            Err(e) => return Err(e),
        }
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
        films: others,
        channels: Channels::default(),
        kernel: Kernel::Scalar,
    })
}
