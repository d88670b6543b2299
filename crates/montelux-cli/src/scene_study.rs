//! Studies of a scene's render: `montelux compare` (direct-lighting strategies side by side,
//! at equal spp and equal time) and the scene form of `montelux convergence` (RMSE against
//! spp and time, with the fitted slopes). The numbers are the engine's
//! (`montelux::render::{compare, convergence}`); this file parses, prints and writes files.
//!
//! Like `render`, everything that can be wrong with the input (flags, -D, the scene, the
//! reference, the output path) is checked before the first sample.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;

use montelux::image::{read_image, write_image, WriteOptions};
use montelux::mc::estimate::fmt_sig;
use montelux::render::compare::compare_with;
use montelux::render::convergence::{convergence, Reference, REFERENCE_FACTOR};
use montelux::render::{IntegratorKind, Method, MethodChoice, Strategy, World};
use montelux::scene::Scene;

fn parse_strategy(s: &str) -> Result<Strategy, String> {
    Strategy::parse(s.trim()).map_err(|e| e.to_string())
}

/// The scene (file or built-in box) and the name to call it by.
fn load_scene(path: Option<&Path>, define: &[String]) -> Result<(Scene, String)> {
    let params = crate::defines::parse_defines(define)?;
    match path {
        Some(p) => Ok((montelux::scene::load_file(p, &params)?, p.display().to_string())),
        None => Ok((Scene::cornell_box_with(&params).context("the built-in Cornell box")?, "the built-in Cornell box".to_string())),
    }
}

/// Check an output path before any work: a known image extension and an existing folder.
fn check_output(path: &Path, flag: &str) -> Result<()> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    if !matches!(ext.as_str(), "png" | "exr" | "pfm") {
        bail!("{flag} {}: the image must end in .png, .exr or .pfm", path.display());
    }
    if path.file_stem().is_none_or(|s| s.is_empty()) {
        bail!("{flag} {}: the output needs a file name", path.display());
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        if !dir.is_dir() {
            bail!("{flag} {}: the directory {} does not exist", path.display(), dir.display());
        }
    }
    Ok(())
}

fn write_text(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))
}

fn threads_note(threads: Option<usize>) -> String {
    let n = threads.unwrap_or_else(rayon::current_num_threads);
    format!("{n} thread{}", if n == 1 { "" } else { "s" })
}

// ---------------------------------------------------------------------------------------

#[derive(Args)]
pub struct CompareArgs {
    /// The scene file (Mitsuba 3 XML); default: the built-in Cornell box.
    scene: Option<PathBuf>,
    /// Override a scene parameter, as `mitsuba -D res=64` (repeatable).
    #[arg(short = 'D', value_name = "NAME=VALUE")]
    define: Vec<String>,
    /// Strategies, comma-separated, from hemisphere-uniform, hemisphere-cosine, bsdf, light,
    /// mis; the first is the baseline of the relative efficiencies.
    #[arg(long, value_delimiter = ',', value_parser = parse_strategy, default_value = "hemisphere-uniform,hemisphere-cosine,light,mis")]
    strategies: Vec<Strategy>,
    /// Samples per pixel of the equal-spp renders (at least 2, for a variance).
    #[arg(long, default_value_t = 16, allow_hyphen_values = true, value_parser = crate::numbers::whole(2u32, u32::MAX))]
    spp: u32,
    /// Seed of the sample streams (default: the scene's sampler seed).
    #[arg(long, value_name = "S", allow_hyphen_values = true, value_parser = crate::numbers::whole(0u64, u64::MAX))]
    seed: Option<u64>,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "T", allow_hyphen_values = true, value_parser = crate::numbers::whole(1u64, montelux::render::MAX_THREADS as u64))]
    threads: Option<u64>,
    /// Keep emitters seen directly by the camera. By default they are hidden: their
    /// pixel-filter noise is the same for every strategy and swamps the differences.
    #[arg(long)]
    show_emitters: bool,
    /// Exposure of the PNG in stops.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true, value_parser = crate::numbers::real)]
    exposure: f64,
    /// The side-by-side image (.png, .exr or .pfm); the table is written beside it as .csv
    /// and .md with the same stem.
    #[arg(short = 'o', long, value_name = "FILE", default_value = "compare.png")]
    output: PathBuf,
}

pub fn run_compare(a: &CompareArgs) -> Result<()> {
    check_output(&a.output, "-o")?;
    let (scene, name) = load_scene(a.scene.as_deref(), &a.define)?;
    let world = World::new(&scene).with_context(|| format!("{name}: cannot render"))?;
    let seed = a.seed.unwrap_or(world.scene_seed as u64);
    let threads = a.threads.map(|t| t as usize);
    let (w, h) = world.size();
    let names: Vec<&str> = a.strategies.iter().map(|s| s.name()).collect();
    eprintln!("comparing {} on {name}: {w}×{h}, {} spp, seed {seed}, {}", names.join(", "), a.spp, threads_note(threads));
    let c = compare_with(&world, &a.strategies, a.spp, seed, threads, a.show_emitters).with_context(|| format!("{name}: cannot compare"))?;

    let table = c.table();
    out!("{table}");
    let image = c.side_by_side();
    write_image(&a.output, &image, &WriteOptions { exposure: a.exposure as f32, ..WriteOptions::default() }).context("cannot write the side-by-side image")?;
    let (csv, md) = (a.output.with_extension("csv"), a.output.with_extension("md"));
    write_text(&csv, &c.to_csv())?;
    write_text(&md, &format!("# Direct-lighting strategies on {name}\n\n{table}"))?;
    outln!("wrote {}, {}, {}", a.output.display(), csv.display(), md.display());
    Ok(())
}

// ---------------------------------------------------------------------------------------

/// The flags of `montelux convergence scene.xml` (flattened into `ConvergenceArgs`).
#[derive(Args)]
#[command(next_help_heading = "Scene form (first argument a .xml scene)")]
pub struct SceneConvergenceArgs {
    /// Reference image of the scene (.exr, .pfm, …; R G B at the render's size). Default:
    /// rendered first by the same method at 16 × the largest spp with its own seed, and
    /// saved as <output stem>-reference.exr for reuse.
    #[arg(long, value_name = "FILE")]
    reference: Option<PathBuf>,
    /// Samples per pixel to study, comma-separated [default: 1,2,4,8,16,32,64,128,256].
    #[arg(long, value_delimiter = ',', value_name = "N,…", allow_hyphen_values = true, value_parser = crate::numbers::whole(1u32, u32::MAX))]
    spp: Option<Vec<u32>>,
    /// Integrator: path, direct, volpath, volpathmis or ptracer (default: the scene's).
    #[arg(long, value_parser = crate::render_cmd::parse_integrator)]
    integrator: Option<IntegratorKind>,
    /// Direct-lighting strategy (default mis); implies --integrator direct.
    #[arg(long, value_parser = parse_strategy)]
    strategy: Option<Strategy>,
    /// Override a scene parameter, as `mitsuba -D res=64` (repeatable).
    #[arg(short = 'D', value_name = "NAME=VALUE")]
    define: Vec<String>,
    /// Seed from which each level's seed is derived (default: the scene's sampler seed).
    #[arg(long, value_name = "S", allow_hyphen_values = true, value_parser = crate::numbers::whole(0u64, u64::MAX))]
    seed: Option<u64>,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "T", allow_hyphen_values = true, value_parser = crate::numbers::whole(1u64, montelux::render::MAX_THREADS as u64))]
    threads: Option<u64>,
    /// The plot (.png, .exr or .pfm): RMSE vs spp and vs time; the CSV (spp, seconds, rmse)
    /// is written beside it with the same stem [default: conv.png].
    #[arg(short = 'o', long, value_name = "FILE")]
    output: Option<PathBuf>,
}

impl SceneConvergenceArgs {
    /// The first scene-only flag given, if any.
    pub fn first_given(&self) -> Option<&'static str> {
        [
            (self.reference.is_some(), "--reference"),
            (self.spp.is_some(), "--spp"),
            (self.integrator.is_some(), "--integrator"),
            (self.strategy.is_some(), "--strategy"),
            (!self.define.is_empty(), "-D"),
            (self.seed.is_some(), "--seed"),
            (self.threads.is_some(), "--threads"),
            (self.output.is_some(), "-o"),
        ]
        .into_iter()
        .find(|(given, _)| *given)
        .map(|(_, flag)| flag)
    }
}

/// Whether the first argument of `convergence` names a scene rather than an integrand.
pub fn is_scene(first: &str) -> bool {
    first.trim().to_ascii_lowercase().ends_with(".xml")
}

/// The estimator: the scene's integrator unless --integrator or --strategy say otherwise.
fn scene_method(a: &SceneConvergenceArgs, scene: &Scene) -> Result<Method> {
    if let (Some(k), Some(s)) = (a.integrator, a.strategy) {
        if k.has_depth() {
            bail!("--strategy {} applies to the direct integrator, not --integrator {}", s.name(), k.name());
        }
    }
    if a.integrator.is_none() && a.strategy.is_none() && IntegratorKind::of_scene(&scene.integrator).is_none() {
        bail!("the scene's integrator \"{}\" is not supported yet (render it with --integrator path or --integrator direct)", scene.integrator.name());
    }
    let choice = MethodChoice { integrator: a.integrator, strategy: a.strategy, max_depth: None, rr_depth: None };
    Ok(choice.resolve(&scene.integrator)?)
}

/// `montelux convergence [scene.xml] …`: the scene file, or None for the built-in box.
pub fn run_scene_convergence(s: &SceneConvergenceArgs, scene_file: Option<&str>) -> Result<()> {
    let output = s.output.clone().unwrap_or_else(|| PathBuf::from("conv.png"));
    check_output(&output, "-o")?;
    let spp: Vec<u32> = s.spp.clone().unwrap_or_else(|| (0..=8).map(|k| 1u32 << k).collect());
    if spp.is_empty() {
        bail!("--spp: give at least one sample count");
    }
    let path = scene_file.map(|f| PathBuf::from(f.trim()));
    let (scene, name) = load_scene(path.as_deref(), &s.define)?;
    let method = scene_method(s, &scene).with_context(|| name.clone())?;
    let world = World::new(&scene).with_context(|| format!("{name}: cannot render"))?;
    let (w, h) = world.size();
    let reference = match &s.reference {
        None => None,
        Some(p) => {
            let img = read_image(p).context("--reference")?;
            let img = img.select(&["R", "G", "B"]).with_context(|| format!("--reference {}: needs channels R G B", p.display()))?;
            if (img.width, img.height) != (w as usize, h as usize) {
                bail!("--reference {}: the image is {}×{}, the render {w}×{h} (set the size with -D or the scene's film)", p.display(), img.width, img.height);
            }
            Some(img.data)
        }
    };
    let seed = s.seed.unwrap_or(world.scene_seed as u64);
    let threads = s.threads.map(|t| t as usize);
    let levels: Vec<String> = spp.iter().map(|n| n.to_string()).collect();
    eprintln!("convergence of {name}: {w}×{h}, {}, spp {}, seed {seed}, {}", method.name(), levels.join(","), threads_note(threads));
    if reference.is_none() {
        let largest = spp.iter().max().copied().unwrap_or(1);
        eprintln!(
            "rendering a reference first at {} spp ({REFERENCE_FACTOR} × {largest}); give --reference to use your own",
            largest.saturating_mul(REFERENCE_FACTOR)
        );
    }
    let d = convergence(&world, method, reference.as_deref(), &spp, seed, threads).with_context(|| format!("{name}: cannot render"))?;

    outln!("{:>8} {:>10} {:>12}", "spp", "seconds", "RMSE");
    for i in 0..d.spp.len() {
        outln!("{:>8} {:>10.4} {:>12}", d.spp[i], d.seconds[i], fmt_sig(d.rmse[i], 4));
    }
    out!("{}", d.summary());
    let plot = d.plot().context("cannot draw the plot")?;
    write_image(&output, &plot, &WriteOptions::default()).context("cannot write the plot")?;
    let csv = output.with_extension("csv");
    write_text(&csv, &d.to_csv())?;
    let mut wrote = vec![output.display().to_string(), csv.display().to_string()];
    if let Reference::Rendered { image, .. } = &d.reference {
        let stem = output.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "conv".into());
        let ref_path = output.with_file_name(format!("{stem}-reference.exr"));
        let img = montelux::image::Image::rgb(w as usize, h as usize, image.clone()).context("the reference image")?;
        write_image(&ref_path, &img, &WriteOptions::default()).context("cannot write the reference")?;
        wrote.push(ref_path.display().to_string());
    }
    outln!("wrote {}", wrote.join(", "));
    Ok(())
}
