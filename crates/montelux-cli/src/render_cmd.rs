//! `montelux render`: a scene (or the built-in Cornell box) rendered to an EXR with its
//! per-pixel standard errors and sample counts, plus a PNG to look at.
//!
//! Everything that can be wrong with the input (flags, -D, the scene, its plugins, the output
//! path) is checked before the first sample, so a bad run writes nothing and leaves an
//! existing output as it was. The image is written once, at the end, atomically.

use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::time::Duration;

use anyhow::{bail, Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use montelux::image::{check_output, write_images_with, WriteOptions};
use montelux::mc::estimate::fmt_sig;
use montelux::render::film::Reconstruction;
use montelux::render::lanes::Kernel;
use montelux::render::record::RenderRecord;
use montelux::render::render_loop::render_with;
use montelux::render::{IntegratorKind, Method, MethodChoice, Progress, RenderRequest, SamplerType, StopReason, Strategy, World, UNBOUNDED_SPP};

use crate::interrupt::{install, load_scene, CANCEL, EXIT_CANCELLED};

#[derive(Args)]
pub struct RenderArgs {
    /// The scene file: Mitsuba 3 XML, or a bare mesh (.obj, .ply, .serialized) placed in a
    /// default studio (camera framing it, environment and key light, ground plane; -D spp,
    /// resx, resy, max_depth); default: the built-in Cornell box.
    scene: Option<PathBuf>,
    /// Override a scene parameter, as `mitsuba -D spp=64` (repeatable; applies to the
    /// built-in box too: res, spp, max_depth).
    #[arg(short = 'D', value_name = "NAME=VALUE")]
    define: Vec<String>,
    /// Samples per pixel (default: the scene's sampler sample_count).
    #[arg(long, value_name = "N", allow_hyphen_values = true, value_parser = crate::numbers::whole(1u32, u32::MAX), conflicts_with = "target_error")]
    spp: Option<u32>,
    /// Integrator: path, direct, volpath, volpathmis or ptracer (default: the scene's).
    #[arg(long, value_parser = parse_integrator)]
    integrator: Option<IntegratorKind>,
    /// Direct-lighting strategy: hemisphere-uniform, hemisphere-cosine, bsdf, light or mis
    /// (default mis); implies --integrator direct.
    #[arg(long, value_parser = parse_strategy)]
    strategy: Option<Strategy>,
    /// Longest path of the path tracer (−1: unbounded; default: the scene's).
    #[arg(long, value_name = "N", allow_hyphen_values = true, value_parser = crate::numbers::whole(-1i32, i32::MAX))]
    max_depth: Option<i32>,
    /// Depth from which the path tracer plays Russian roulette (default: the scene's).
    #[arg(long, value_name = "N", allow_hyphen_values = true, value_parser = crate::numbers::whole(1i32, i32::MAX))]
    rr_depth: Option<i32>,
    /// Camera samples: independent (i.i.d.) or sobol (Owen-scrambled Sobol nets per pixel);
    /// default: the scene's sampler (independent → independent, stratified, multijitter,
    /// ldsampler, orthogonal → sobol).
    #[arg(long, value_name = "KIND", value_parser = parse_sampler)]
    sampler: Option<SamplerType>,
    /// Seed of the sample streams (default: the scene's sampler seed).
    #[arg(long, value_name = "S", allow_hyphen_values = true, value_parser = crate::numbers::whole(0u64, u64::MAX))]
    seed: Option<u64>,
    /// Worker threads (default: all cores). The image does not depend on it.
    #[arg(long, value_name = "T", allow_hyphen_values = true, value_parser = crate::numbers::whole(1u64, montelux::render::MAX_THREADS as u64))]
    threads: Option<u64>,
    /// Render until the relative 95% CI half-width of pixel luminance is at most E
    /// (e.g. 0.05) for --target-fraction of the pixels, or --max-spp is reached. Convergence
    /// is tested at fixed sample counts (16, then 25% more each time), not by the clock, so
    /// the same seed gives the same image, with or without --adaptive, on any --threads.
    #[arg(long, value_name = "E", allow_hyphen_values = true, value_parser = crate::numbers::positive)]
    target_error: Option<f64>,
    /// Fraction of pixels that must reach --target-error (default 0.95).
    #[arg(long, value_name = "F", allow_hyphen_values = true, value_parser = crate::numbers::fraction)]
    target_fraction: Option<f64>,
    /// Most samples per pixel under --target-error (default 65536).
    #[arg(long, value_name = "N", allow_hyphen_values = true, value_parser = crate::numbers::whole(1u32, u32::MAX))]
    max_spp: Option<u32>,
    /// Under --target-error, stop sampling pixels that have converged.
    #[arg(long)]
    adaptive: bool,
    /// How samples become pixels: splat (default; Mitsuba's film: every sample weighted
    /// into the pixels its filter reaches, less noise, neighbours correlated) or sampled
    /// (filter importance sampling: every pixel a plain mean of its own samples).
    #[arg(long, value_name = "R", value_parser = parse_reconstruction)]
    reconstruction: Option<Reconstruction>,
    /// Which kernel runs the camera samples: auto (default: lanes for the renders lanes
    /// runs where their lights are sampled on lanes or are point, spot or directional
    /// lights, and half the view is diffuse or open sky, else scalar), lanes (sixteen paths per instruction, for the path integrator and for direct
    /// by mis with one emitter and one bsdf sample, as the path of max_depth 2; any
    /// sampler, sensor and scene: diffuse vertices run on the SIMD lanes, every other
    /// vertex the scalar code for its lane; direct by light samples only on lanes too, by
    /// its direction strategies with its camera rays on lanes and its shading lane by
    /// lane; refused for other integrators)
    /// or scalar (one path at a time, every feature). Both give the same image
    /// to rounding.
    #[arg(long, value_name = "K", value_parser = parse_kernel)]
    kernel: Option<Kernel>,
    /// Keep only each pixel's mean, not what its standard error needs (the film's 32 bytes
    /// a pixel instead of 64): the EXR then holds R G B only.
    #[arg(long)]
    no_error_bars: bool,
    /// Wall-clock budget: 30s, 2m, 1.5h, or bare seconds (45). Without --spp the render
    /// goes on until the time is spent; with it, it stops at whichever comes first. The last
    /// pass is sized to end at the limit, and the image has its true per-pixel counts. Where
    /// the time stops a render depends on the machine: a render stopped by time ("time limit
    /// reached") is reproducible only up to where it stopped.
    #[arg(long, value_name = "DURATION", allow_hyphen_values = true, value_parser = parse_duration)]
    time: Option<f64>,
    /// Output image, .exr (all channels) or .png; the other of the two is written beside it
    /// with the same stem (default: <scene stem>.exr and .png in the current directory).
    #[arg(short = 'o', long, value_name = "FILE")]
    output: Option<PathBuf>,
    /// No progress bar (there is none either when stderr is not a terminal).
    #[arg(long, short = 'q')]
    quiet: bool,
    /// Go on with the render saved in FILE (an EXR that montelux rendered, of the same scene,
    /// -D values and settings): its seed, its next sample indices, up to --spp (or for
    /// --time); the output holds all its samples. When the earlier render stopped at one of
    /// this render's fixed fold points (flushes), the image is the uninterrupted render's,
    /// bit for bit; otherwise equal to rounding.
    #[arg(long, value_name = "FILE")]
    resume: Option<PathBuf>,
    /// Render on the Dask cluster of this scheduler (tcp://host:8786): each pass's bands of
    /// tile rows go to its workers, which load the scene from what this command sends them;
    /// the image is the one this machine would render, bit for bit. Needs the Python
    /// package's `montelux` (pip install montelux[distributed]); start workers with
    /// `montelux worker tcp://host:8786` (or `dask worker`).
    #[arg(long, value_name = "ADDRESS", conflicts_with = "threads")]
    scheduler: Option<String>,
    /// Also write a denoised image (Open Image Denoise, guided by albedo and normal films
    /// rendered after the image): BIASED, so labelled: the EXR layer `denoised_biased.*`
    /// (with its trust map) and `<stem>.denoised_biased.png`. The unbiased image and its
    /// standard errors stay as they are; its film is `sampled` unless --reconstruction says
    /// otherwise (the denoiser keeps the splatting film's correlated noise); --time bounds the
    /// image, the feature films come after it. Needs the Python package's `montelux` (pip
    /// install montelux[denoise]).
    #[arg(long)]
    denoise: bool,
}

pub(crate) fn parse_integrator(s: &str) -> Result<IntegratorKind, String> {
    IntegratorKind::parse(s).map_err(|e| e.to_string())
}

fn parse_strategy(s: &str) -> Result<Strategy, String> {
    Strategy::parse(s).map_err(|e| e.to_string())
}

fn parse_reconstruction(s: &str) -> Result<Reconstruction, String> {
    Reconstruction::from_name(s.trim()).ok_or_else(|| format!("expected splat or sampled, got \"{s}\""))
}

fn parse_kernel(s: &str) -> Result<Kernel, String> {
    Kernel::from_name(s.trim()).ok_or_else(|| format!("expected auto, scalar or lanes, got \"{s}\""))
}

fn parse_sampler(s: &str) -> Result<SamplerType, String> {
    s.parse()
}

/// A duration in seconds: `30s`, `2m`, `1.5h`, `250ms`, or bare seconds `45`.
pub fn parse_duration(s: &str) -> Result<f64, String> {
    let t = s.trim();
    let (number, unit) = if let Some(n) = t.strip_suffix("ms") {
        (n, 1e-3)
    } else if let Some(n) = t.strip_suffix('s') {
        (n, 1.0)
    } else if let Some(n) = t.strip_suffix('m') {
        (n, 60.0)
    } else if let Some(n) = t.strip_suffix('h') {
        (n, 3600.0)
    } else {
        (t, 1.0)
    };
    let bad = || format!("expected a duration such as 30s, 2m, 1.5h or 45 (seconds), got \"{s}\"");
    let number = number.trim();
    // digits and one point only: no signs, exponents, inf or nan
    if number.is_empty() || !number.chars().all(|c| c.is_ascii_digit() || c == '.') {
        return Err(bad());
    }
    let v: f64 = number.parse().map_err(|_| bad())?;
    let seconds = v * unit;
    if !(seconds > 0.0 && seconds.is_finite()) {
        return Err(format!("the time limit must be more than 0 seconds, got \"{s}\""));
    }
    Ok(seconds)
}

/// The EXR and PNG paths to write.
fn output_paths(a: &RenderArgs) -> Result<(PathBuf, PathBuf)> {
    let given = match &a.output {
        Some(p) => p.clone(),
        None => {
            let stem = match &a.scene {
                Some(scene) => scene.file_stem().map(|s| s.to_os_string()).with_context(|| format!("{}: the scene path has no file name", scene.display()))?,
                None => "cornell-box".into(),
            };
            // the stem as it is, dots included: `a.b.xml` → `a.b.exr`
            let mut name = stem;
            name.push(".exr");
            PathBuf::from(name)
        }
    };
    let ext = given.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    if ext != "exr" && ext != "png" {
        bail!("-o {}: the output must end in .exr or .png (both are written)", given.display());
    }
    if given.file_stem().is_none_or(|s| s.is_empty()) {
        bail!("-o {}: the output needs a file name", given.display());
    }
    if let Some(dir) = given.parent().filter(|d| !d.as_os_str().is_empty()) {
        if !dir.is_dir() {
            bail!("-o {}: the directory {} does not exist", given.display(), dir.display());
        }
    }
    let (exr, png) = if ext == "exr" { (given.clone(), given.with_extension("png")) } else { (given.with_extension("exr"), given.clone()) };
    Ok((exr, png))
}

/// `<stem>.denoised_biased.png` beside the PNG.
fn denoised_png_path(png: &std::path::Path) -> PathBuf {
    let stem = png.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    png.with_file_name(format!("{stem}.{}.png", crate::denoise::LAYER))
}

/// Flags that make no sense together, refused before the scene is read.
fn check_flags(a: &RenderArgs) -> Result<()> {
    if a.target_error.is_none() {
        for (given, flag) in [(a.max_spp.is_some(), "--max-spp"), (a.target_fraction.is_some(), "--target-fraction"), (a.adaptive, "--adaptive")] {
            if given {
                bail!("{flag} applies only with --target-error E");
            }
        }
    }
    if a.denoise && a.no_error_bars {
        bail!("--denoise needs the error bars (its trust map compares the denoised image with them): drop --no-error-bars");
    }
    if let (Some(k), Some(s)) = (a.integrator, a.strategy) {
        if k.has_depth() {
            bail!("--strategy {} applies to the direct integrator, not --integrator {}", s.name(), k.name());
        }
    }
    let direct = a.integrator == Some(IntegratorKind::Direct) || a.strategy.is_some();
    if direct && (a.max_depth.is_some() || a.rr_depth.is_some()) {
        let flag = if a.max_depth.is_some() { "--max-depth" } else { "--rr-depth" };
        bail!("{flag} applies to the path tracer, not the direct integrator");
    }
    Ok(())
}

/// The render as asked for on the command line; the engine fills in the scene's settings.
fn request(a: &RenderArgs) -> RenderRequest {
    RenderRequest {
        method: MethodChoice { integrator: a.integrator, strategy: a.strategy, max_depth: a.max_depth, rr_depth: a.rr_depth },
        spp: a.spp,
        seed: a.seed,
        sampler: a.sampler,
        threads: a.threads.map(|t| t as usize),
        time_limit: a.time,
        target_error: a.target_error,
        target_fraction: a.target_fraction,
        max_spp: a.max_spp,
        adaptive: a.adaptive,
        // the denoiser needs each pixel's noise its own: it keeps the splatting film's
        // correlated noise as texture
        reconstruction: a.reconstruction.or(a.denoise.then_some(Reconstruction::Sampled)),
        without_error_bars: a.no_error_bars,
        features: a.denoise,
        kernel: a.kernel,
    }
}

fn fmt_duration(seconds: f64) -> String {
    if seconds < 60.0 {
        format!("{seconds:.1} s")
    } else if seconds < 3600.0 {
        let s = seconds.round() as u64;
        format!("{} min {:02} s", s / 60, s % 60)
    } else {
        let m = (seconds / 60.0).round() as u64;
        format!("{} h {:02} min", m / 60, m % 60)
    }
}

fn fmt_eta(seconds: f64) -> String {
    if !seconds.is_finite() {
        return "?".into();
    }
    let s = seconds.ceil() as u64;
    match s {
        0..=59 => format!("{s}s"),
        60..=3599 => format!("{}m{:02}s", s / 60, s % 60),
        _ => format!("{}h{:02}m", s / 3600, s % 3600 / 60),
    }
}

fn fmt_spp(spp: f64) -> String {
    if (spp - spp.round()).abs() < 1e-9 {
        format!("{}", spp.round() as u64)
    } else {
        format!("{spp:.1}")
    }
}

fn fmt_percent(fraction: f64) -> String {
    format!("{}%", fmt_sig(fraction * 100.0, 2))
}

fn progress_bar(quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr())
    }
}

pub fn run(a: &RenderArgs) -> Result<()> {
    let params = crate::defines::parse_defines(&a.define)?;
    check_flags(a)?;
    let (exr_path, png_path) = output_paths(a)?;
    let denoised_png = a.denoise.then(|| denoised_png_path(&png_path));
    for path in [&exr_path, &png_path].into_iter().chain(denoised_png.as_ref()) {
        check_output(path).context("cannot write the image")?;
    }
    if a.denoise {
        crate::denoise::check()?;
    }
    let bar = progress_bar(a.quiet);
    install(bar.clone());

    let scene = load_scene(a.scene.as_deref(), &params)?;
    let scene_name = match &a.scene {
        Some(path) => path.display().to_string(),
        None => "the built-in Cornell box".to_string(),
    };
    let world = World::new(&scene).with_context(|| format!("{scene_name}: cannot render"))?;
    if a.integrator.is_none() && a.strategy.is_none() {
        if let Err(e) = Method::from_scene(&scene.integrator) {
            bail!("{scene_name}: the scene's integrator \"{}\": {e} (render it with --integrator path or --integrator direct)", scene.integrator.name());
        }
    }
    let record = match &a.resume {
        Some(path) => Some(RenderRecord::read(path).map_err(|e| anyhow::anyhow!("--resume {e}"))?),
        None => None,
    };
    let mut asked = request(a);
    if let (Some(r), None) = (&record, asked.seed) {
        asked.seed = r.seed();
    }
    let options = asked.resolve(&world).with_context(|| format!("{scene_name}: cannot render"))?;
    let fingerprint = scene.fingerprint().map_err(|e| anyhow::anyhow!("{scene_name}: {e}"))?;
    let resume = match (&record, &a.resume) {
        (Some(r), Some(path)) => Some(r.resume_film(fingerprint, &world, &options).map_err(|e| anyhow::anyhow!("--resume {}: {e}", path.display()))?),
        _ => None,
    };
    let (method, spp) = (&options.method, options.spp);
    let (width, height) = world.size();
    if !a.quiet {
        let goal = match options.target_error {
            Some(e) => format!("to ±{} on {} of pixels (≤ {} spp)", fmt_percent(e), fmt_percent(options.target_fraction), options.max_spp),
            None if spp == UNBOUNDED_SPP => "until the time limit".to_string(),
            None => format!("{spp} spp"),
        };
        let threads =
            options.threads.map_or_else(|| format!("{} threads", rayon::current_num_threads()), |t| format!("{t} thread{}", if t == 1 { "" } else { "s" }));
        let limit = a.time.map(|t| format!(", at most {}", fmt_duration(t))).unwrap_or_default();
        eprintln!("rendering {scene_name}: {width}×{height}, {}, {goal}, {} sampler, seed {}, {threads}{limit}", method.name(), options.sampler, options.seed);
    }

    let (target_fraction, time_limit) = (options.target_fraction, options.time_limit);
    if !bar.is_hidden() {
        let template = "{elapsed:>4} [{bar:20.cyan/blue}] {wide_msg}";
        bar.set_style(ProgressStyle::with_template(template).expect("a valid template").progress_chars("=> "));
        bar.set_length(1000);
        bar.set_message("first pass…");
        bar.enable_steady_tick(Duration::from_millis(200));
    }
    let mut on_pass = |p: &Progress| {
        let cancelled = CANCEL.load(Ordering::SeqCst);
        if !bar.is_hidden() {
            // how far along: samples towards the goal, pixels towards the target fraction,
            // time towards the limit, whichever is furthest
            let mut fraction = p.spp / p.spp_goal.max(1) as f64;
            if let Some(c) = p.converged {
                fraction = fraction.max(c / target_fraction);
            }
            if let Some(limit) = time_limit {
                fraction = fraction.max(p.elapsed / limit);
            }
            bar.set_position((fraction.clamp(0.0, 1.0) * 1000.0) as u64);
            // most important first: a narrow terminal cuts the end
            let done = fmt_spp((p.spp * 10.0).floor() / 10.0);
            let mut msg = if p.spp_goal == UNBOUNDED_SPP { format!("{done} spp") } else { format!("{done}/{} spp", p.spp_goal) };
            if let Some(c) = p.converged {
                msg.push_str(&format!(" · {:.1}% converged", c * 100.0));
            }
            msg.push_str(&format!(
                " · eta {}{} · {:.2} Msamples/s · pass {}",
                if p.converged.is_some() { "≤ " } else { "" },
                fmt_eta(p.eta),
                p.samples_per_second / 1e6,
                p.pass
            ));
            if cancelled {
                msg = format!("stopping… {msg}");
            }
            bar.set_message(msg);
        }
        !cancelled
    };
    let mut cluster = match &a.scheduler {
        Some(address) => {
            let render = crate::cluster::ClusterRender { address, scene: &scene, params: &params, builtin: a.scene.is_none(), request: asked.to_text() };
            Some(crate::cluster::runner(&render)?)
        }
        None => None,
    };
    let runner = cluster.as_deref_mut();
    let out = render_with(&world, &options, runner, resume, &mut on_pass).with_context(|| format!("{scene_name}: cannot render"))?;
    bar.finish_and_clear();

    let film = &out.film;
    let pixels = (film.width as u64 * film.height as u64).max(1);
    let mean_spp = film.total_samples() as f64 / pixels as f64;
    let error = if !film.has_error_bars() {
        "no std. error (--no-error-bars)".to_string()
    } else if film.min_spp() >= 2 {
        format!("mean relative std. error {}", fmt_percent(film.mean_relative_stderr()))
    } else {
        "no std. error (1 spp)".to_string()
    };
    let converged = match (out.converged, options.target_error) {
        (Some(c), Some(e)) => format!(", {} of pixels within ±{}", fmt_percent(c), fmt_percent(e)),
        _ => String::new(),
    };
    let (width, height, min_spp, rate, kernel) = (film.width, film.height, film.min_spp(), out.samples_per_second(), out.kernel.name());
    let image = out.to_image(!a.no_error_bars).context("the rendered image")?;
    // what a later --resume or `montelux merge` needs (record.rs), for a render of one film
    let attributes = if out.channels.is_radiance_only() { RenderRecord::new(fingerprint, &world, &options, out.film, 0).attributes() } else { Vec::new() };
    drop(out.films);
    // both files, or neither: each is written in full to a temporary before either is renamed
    let encoding = WriteOptions::default();
    let mut denoised_line = String::new();
    match &denoised_png {
        None => write_images_with(&[(&exr_path, &image, &encoding), (&png_path, &image, &encoding)], &attributes).context("cannot write the image")?,
        Some(dpng) => {
            let denoised = crate::denoise::denoise(&image)?;
            let (all, alone) = crate::denoise::with_channels(&image, &denoised)?;
            write_images_with(&[(&exr_path, &all, &encoding), (&png_path, &image, &encoding), (dpng, &alone, &encoding)], &attributes)
                .context("cannot write the image")?;
            denoised_line = format!("denoised (BIASED) → {} and the EXR's {} layer: {}", dpng.display(), crate::denoise::LAYER, denoised.summary);
        }
    }
    outln!(
        "wrote {}, {} — {}×{}, {} spp (min {}), {}, {} Msamples/s ({} kernel), {}{}, {}",
        exr_path.display(),
        png_path.display(),
        width,
        height,
        fmt_spp(mean_spp),
        min_spp,
        fmt_duration(out.seconds),
        fmt_sig(rate / 1e6, 3),
        kernel,
        error,
        converged,
        out.stop.describe()
    );
    if !denoised_line.is_empty() {
        outln!("{denoised_line}");
    }
    if out.stop == StopReason::Cancelled {
        std::io::stdout().flush().ok();
        std::process::exit(EXIT_CANCELLED);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::parse_duration;

    #[test]
    fn durations() {
        assert_eq!(parse_duration("30s"), Ok(30.0));
        assert_eq!(parse_duration("2m"), Ok(120.0));
        assert_eq!(parse_duration("1.5h"), Ok(5400.0));
        assert_eq!(parse_duration("45"), Ok(45.0));
        assert_eq!(parse_duration("0.25"), Ok(0.25));
        assert_eq!(parse_duration("250ms"), Ok(0.25));
        assert_eq!(parse_duration(" 3 s "), Ok(3.0));
        for bad in ["", "s", "abc", "3x", "-5", "-5s", "0", "0s", "inf", "nan", "1e3", "3 minutes", "1..2s"] {
            assert!(parse_duration(bad).is_err(), "{bad:?} should be refused");
        }
    }
}
