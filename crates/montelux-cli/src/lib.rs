//! `montelux`: the command-line face of the engine. Parses arguments, prints results;
//! every computation is the engine's. A library, so that the Rust binary (`main.rs`) and the
//! Python package's `montelux` command (`montelux-py`) are the same program, flag for flag.

#[macro_use]
mod stdout;
pub mod cluster;
mod defines;
mod demo;
pub mod denoise;
mod expression;
mod interrupt;
mod merge_cmd;
mod numbers;
mod render_cmd;
mod scene_study;

use std::io::IsTerminal;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};

use montelux::mc::estimate::fmt_sig;
use montelux::mc::integrate::{integrate, Integral, Options};
use montelux::mc::quadrature::{quadrature, Rule};
use montelux::mc::sequence::PointSetKind;

use expression::Expression;

#[derive(Parser)]
#[command(name = "montelux", version, about = "Monte Carlo integration and light transport, with error bars on every estimate")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Estimate ∫ f over a box by Monte Carlo or randomised QMC, with its standard error.
    Integrate(IntegrateArgs),
    /// Apply a deterministic tensor-product quadrature rule, to compare against.
    Quadrature(QuadratureArgs),
    /// Error against N over independent seeds, with the fitted log–log slope.
    ///
    /// Integrand form: `montelux convergence 'exp(x)*cos(y)' --exact 1.4458843`.
    /// Scene form: `montelux convergence [scene.xml] [--spp 1,2,…] [--reference ref.exr]`
    /// (a first argument ending in .xml, or none for the built-in Cornell box): the RMSE of
    /// renders against a reference, per spp and per second, with the fitted slopes, plotted
    /// to conv.png and listed in conv.csv. Without --reference one is rendered first at 16 ×
    /// the largest spp, which costs more than the study itself: give one when you have it.
    Convergence(ConvergenceArgs),
    /// Direct-lighting strategies on one scene (default: the built-in Cornell box): variance,
    /// time and efficiency at equal spp and at equal time; a side-by-side PNG of the renders
    /// and their standard errors, and the table as .csv and .md beside it.
    Compare(scene_study::CompareArgs),
    /// Summarise a scene (Mitsuba 3 XML, or a bare .obj/.ply/.serialized mesh in the default
    /// studio; the built-in Cornell box when no file is given) and build its BVH.
    Info(InfoArgs),
    /// A tour of the integration toolkit: the lecture's examples, run and checked.
    Demo,
    /// Render a scene (default: the built-in Cornell box) to EXR and PNG, with error bars.
    ///
    /// The EXR holds R G B, the standard error of every pixel (stderr.R/G/B) and its sample
    /// count (spp); the PNG beside it is the tone-mapped 8-bit sRGB image. Ctrl-C, SIGTERM or
    /// SIGHUP stop it after the current pass and write what was rendered (exit status 130).
    Render(render_cmd::RenderArgs),
    /// Merge renders of one scene and settings made with other seeds or disjoint sample
    /// ranges (EXRs that montelux rendered) into one, exactly, with error bars:
    /// `montelux merge a.exr b.exr -o c.exr`.
    Merge(merge_cmd::MergeArgs),
}

/// Point sets of `--method`, as the help lists them.
const METHODS: &str = "independent, stratified, lhs, halton, sobol (Owen-scrambled), sobol-lms (linear matrix scramble)";

#[derive(Args)]
pub(crate) struct DomainSpec {
    /// One interval a:b per axis (repeat, or separate by commas); the bounds may be
    /// constant expressions such as PI, 2*PI or -PI/2; default [0,1] on every axis.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub(crate) domain: Vec<String>,
    /// Number of dimensions, when the expression does not read them all (default: the
    /// domain's axes, or the highest variable used).
    #[arg(long, allow_hyphen_values = true, value_parser = numbers::whole(1usize, 64))]
    pub(crate) dim: Option<usize>,
}

#[derive(Args)]
struct DomainArgs {
    /// The integrand, e.g. '5*x^4' or 'sin(x0)*x1'; variables x, y, z or x0 … x9.
    expression: String,
    #[command(flatten)]
    spec: DomainSpec,
}

#[derive(Args)]
struct IntegrateArgs {
    #[command(flatten)]
    domain: DomainArgs,
    /// Number of samples (the first round when a target error is set; randomised QMC
    /// rounds it up to whole replicates).
    #[arg(long, short, default_value_t = 100_000, allow_hyphen_values = true, value_parser = numbers::whole(1u64, u64::MAX))]
    n: u64,
    #[arg(long, short, default_value = "independent", help = format!("Point set: {METHODS}"))]
    method: String,
    /// Seed of the random numbers (the same seed gives the same estimate).
    #[arg(long, default_value_t = 0, allow_hyphen_values = true, value_parser = numbers::whole(0u64, u64::MAX))]
    seed: u64,
    /// Independent randomisations for the error bar of the QMC point sets (halton, sobol,
    /// sobol-lms); at least 2.
    #[arg(long, default_value_t = 8, allow_hyphen_values = true, value_parser = numbers::whole(2u64, 1 << 20))]
    replicates: u64,
    /// Stop when the standard error is at most this.
    #[arg(long, allow_hyphen_values = true, value_parser = numbers::positive)]
    target_abs_error: Option<f64>,
    /// Stop when the standard error relative to |estimate| is at most this.
    #[arg(long, allow_hyphen_values = true, value_parser = numbers::positive)]
    target_rel_error: Option<f64>,
    /// The most samples a target-error run may take.
    #[arg(long, default_value_t = 1 << 30, allow_hyphen_values = true, value_parser = numbers::whole(1u64, u64::MAX))]
    max_n: u64,
    /// Confidence level of the printed interval.
    #[arg(long, default_value_t = 0.95, allow_hyphen_values = true, value_parser = numbers::level)]
    level: f64,
    /// Threads for evaluating the integrand (default: all cores).
    #[arg(long, allow_hyphen_values = true, value_parser = numbers::whole(1usize, montelux::render::MAX_THREADS))]
    threads: Option<usize>,
    /// No progress line (there is none either when stderr is not a terminal).
    #[arg(long, short = 'q')]
    quiet: bool,
}

#[derive(Args)]
struct QuadratureArgs {
    #[command(flatten)]
    domain: DomainArgs,
    /// Nodes per axis.
    #[arg(long, short, default_value_t = 16, allow_hyphen_values = true, value_parser = numbers::whole(1usize, 1 << 20))]
    n: usize,
    /// midpoint, trapezoid, simpson, gauss-legendre.
    #[arg(long, short, default_value = "gauss-legendre")]
    rule: String,
}

#[derive(Args)]
struct InfoArgs {
    /// The scene file (Mitsuba 3 XML, or a .obj/.ply/.serialized mesh placed in a default
    /// studio); default: the built-in Cornell box.
    scene: Option<std::path::PathBuf>,
    /// Override a scene parameter, as `mitsuba -D spp=64` (repeatable).
    #[arg(short = 'D', value_name = "NAME=VALUE")]
    define: Vec<String>,
}

fn run_info(a: &InfoArgs) -> Result<()> {
    let params = defines::parse_defines(&a.define)?;
    interrupt::install(ProgressBar::hidden());
    let t = Instant::now();
    let scene = interrupt::load_scene(a.scene.as_deref(), &params)?;
    let load = t.elapsed().as_secs_f64();
    outln!("{}", scene.summary());
    outln!("loaded in {load:.3} s");
    let count = |kinds: Vec<&str>| {
        let mut m = std::collections::BTreeMap::new();
        for k in kinds {
            *m.entry(k).or_insert(0) += 1;
        }
        if m.is_empty() {
            "none".to_string()
        } else {
            m.iter().map(|(k, n)| format!("{k} ×{n}")).collect::<Vec<_>>().join(", ")
        }
    };
    outln!("bsdfs      {}", count(scene.bsdfs.iter().map(|b| b.kind()).collect()));
    outln!("emitters   {}", count(scene.emitters.iter().map(|e| e.kind()).collect()));
    // the scene's integrator as the renderer takes it: its estimator(s) and image channels
    match montelux::render::outputs::plan(&scene.integrator) {
        Ok((method, channels)) => {
            let films = 1 + channels.passes.len();
            outln!("renders    {} ({films} film{}): channels {}", method.name(), if films == 1 { "" } else { "s" }, channels.names().join(" "));
        }
        Err(e) => outln!("renders    {e} (render with --integrator path, direct, volpath, volpathmis or ptracer)"),
    }
    // what the renderer makes of it: the first unsupported plugin, by name and user
    let t = Instant::now();
    match montelux::render::World::new(&scene) {
        Ok(world) => {
            outln!("renderer   supported (world built in {:.3} s)", t.elapsed().as_secs_f64());
            outln!("{}", world.accel.stats());
        }
        Err(e) => {
            outln!("renderer   {e}");
            let accel = scene.build_accel();
            outln!("{}", accel.stats());
        }
    }
    Ok(())
}

#[derive(Args)]
pub(crate) struct ConvergenceArgs {
    /// An integrand such as 'exp(x)*cos(y)' (with --exact), or a scene file ending in .xml;
    /// default: the built-in Cornell box.
    pub(crate) target: Option<String>,
    #[command(flatten)]
    pub(crate) domain: DomainSpec,
    /// The exact value of the integral (required for an integrand).
    #[arg(long, allow_hyphen_values = true, value_parser = numbers::real)]
    pub(crate) exact: Option<f64>,
    /// Sample counts to study (comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "256,1024,4096,16384,65536", allow_hyphen_values = true, value_parser = numbers::whole(1u64, u64::MAX))]
    ns: Vec<u64>,
    #[arg(long, short, default_value = "independent", help = format!("Point set: {METHODS}"))]
    method: String,
    /// Independent runs per sample count.
    #[arg(long, default_value_t = 32, allow_hyphen_values = true, value_parser = numbers::whole(2u64, 1 << 20))]
    seeds: u64,
    /// Independent randomisations per run for the QMC point sets (halton, sobol, sobol-lms).
    #[arg(long, default_value_t = 8, allow_hyphen_values = true, value_parser = numbers::whole(2u64, 1 << 20))]
    replicates: u64,
    #[command(flatten)]
    pub(crate) scene: scene_study::SceneConvergenceArgs,
}

fn run_convergence(a: &ConvergenceArgs) -> Result<()> {
    let expression = match &a.target {
        Some(t) if !scene_study::is_scene(t) => t,
        scene => {
            let what = scene.as_deref().unwrap_or("the built-in Cornell box");
            if a.exact.is_some() {
                bail!("--exact applies to an integrand; {what} is a scene (compare against --reference instead)");
            }
            if !a.domain.domain.is_empty() || a.domain.dim.is_some() {
                bail!("--domain and --dim apply to an integrand; {what} is a scene");
            }
            return scene_study::run_scene_convergence(&a.scene, scene.as_deref());
        }
    };
    if let Some(flag) = a.scene.first_given() {
        bail!("{flag} applies to a scene (a first argument ending in .xml, or none for the built-in Cornell box), not to the integrand {expression}");
    }
    let exact = a.exact.context("--exact: give the exact value of the integral")?;
    let (mut expr, domain) = setup(expression, &a.domain)?;
    let method: PointSetKind = a.method.parse()?;
    let base = Options { method, replicates: a.replicates, ..Options::default() };
    let s = montelux::mc::convergence::study(&mut expr, &domain, exact, &a.ns, a.seeds, &base)?;
    outln!("∫ {expression} over {} = {exact} ({} runs per N, method {})", describe_domain(&domain), a.seeds, method.name());
    outln!("{:>12} {:>12} {:>14} {:>12}", "N", "RMSE", "reported err", "time/run");
    for i in 0..s.ns.len() {
        outln!("{:>12} {:>12} {:>14} {:>10.4} s", s.ns[i], fmt_sig(s.rmse[i], 3), fmt_sig(s.reported_error[i], 3), s.seconds[i]);
    }
    outln!("log–log slope of RMSE vs N: {:.3} (Monte Carlo: −0.5)", s.slope);
    Ok(())
}

fn parse_interval(s: &str) -> Result<(f64, f64)> {
    let (a, b) = s.split_once(':').with_context(|| format!("--domain: `{s}` is not an interval a:b"))?;
    let bound = |v: &str, which: &str| expression::constant(v.trim()).with_context(|| format!("--domain: {which} bound `{v}` in `{s}`"));
    Ok((bound(a, "lower")?, bound(b, "upper")?))
}

/// The expression and its domain, consistent with each other.
fn setup(expression: &str, args: &DomainSpec) -> Result<(Expression, Vec<(f64, f64)>)> {
    let given: Vec<(f64, f64)> = args.domain.iter().filter(|s| !s.is_empty()).map(|s| parse_interval(s)).collect::<Result<_>>()?;
    let dim_hint = match (args.dim, given.len()) {
        (Some(d), 0) => Some(d),
        (Some(d), k) if d == k || k == 1 => Some(d),
        (Some(d), k) => bail!("--dim {d} disagrees with the {k} intervals of --domain"),
        (None, 0) => None,
        (None, k) => Some(k),
    };
    if dim_hint == Some(0) {
        bail!("--dim must be at least 1");
    }
    let expr = Expression::parse(expression, dim_hint)?;
    let domain = match given.len() {
        0 => vec![(0.0, 1.0); expr.dim()],
        1 => vec![given[0]; expr.dim()],
        _ => given,
    };
    Ok((expr, domain))
}

fn print_integral(r: &Integral, level: f64) {
    let (lo, hi) = r.ci(0, level);
    outln!("estimate   {}", fmt_sig(r.mean(0), 10));
    outln!("std error  {}  (relative {})", fmt_sig(r.std_error(0), 3), fmt_sig(r.estimates[0].relative_error(), 3));
    outln!("{:<10} [{}, {}]", format!("{}% CI", level * 100.0), fmt_sig(lo, 10), fmt_sig(hi, 10));
    if r.units != r.n {
        outln!("samples    {} ({} randomised replicates of {} points, method {})", r.n, r.units, r.n / r.units, r.method.name());
    } else {
        outln!("samples    {} (method {})", r.n, r.method.name());
    }
    if let Some(c) = r.converged {
        outln!("target     {} after {} evaluations", if c { "met" } else { "NOT met (max_n reached)" }, r.evaluations);
    }
    outln!("time       {:.3} s  ({:.3} M samples/s)", r.seconds, r.evaluations as f64 / r.seconds.max(1e-12) / 1e6);
}

fn run_integrate(a: &IntegrateArgs) -> Result<()> {
    let (expr, domain) = setup(&a.domain.expression, &a.domain.spec)?;
    let method: PointSetKind = a.method.parse()?;
    let opts = Options {
        method,
        n: a.n,
        seed: a.seed,
        replicates: a.replicates,
        target_abs_error: a.target_abs_error,
        target_rel_error: a.target_rel_error,
        max_n: a.max_n.max(if a.target_abs_error.is_none() && a.target_rel_error.is_none() { a.n } else { 0 }),
        ..Options::default()
    };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads.unwrap_or(0)).build()?;
    // a progress line on a terminal: evaluations so far and their rate
    let bar = if a.quiet || !std::io::stderr().is_terminal() { ProgressBar::hidden() } else { ProgressBar::new_spinner() };
    if !bar.is_hidden() {
        bar.set_style(ProgressStyle::with_template("{spinner} {elapsed:>4} {wide_msg}").expect("a valid template"));
        bar.enable_steady_tick(std::time::Duration::from_millis(200));
    }
    let target = match (a.target_abs_error, a.target_rel_error) {
        (Some(e), _) => format!(" · target std error {e}"),
        (None, Some(e)) => format!(" · target relative error {e}"),
        _ => String::new(),
    };
    let start = Instant::now();
    let mut on_batch = |done: u64| {
        let rate = done as f64 / start.elapsed().as_secs_f64().max(1e-9);
        bar.set_message(format!("{done} evaluations · {:.3} M/s{target} (≤ {})", rate / 1e6, opts.max_n));
    };
    let mut counted = expression::Counted { inner: expr, on_batch: &mut on_batch, evaluations: 0 };
    let r = pool.install(|| integrate(&mut counted, &domain, None, &opts));
    bar.finish_and_clear();
    let r = r?;
    outln!("∫ {} over {}", a.domain.expression, describe_domain(&domain));
    print_integral(&r, a.level);
    Ok(())
}

fn describe_domain(domain: &[(f64, f64)]) -> String {
    domain.iter().map(|(a, b)| format!("[{a}, {b}]")).collect::<Vec<_>>().join("×")
}

fn run_quadrature(a: &QuadratureArgs) -> Result<()> {
    let (mut expr, domain) = setup(&a.domain.expression, &a.domain.spec)?;
    let rule: Rule = a.rule.parse()?;
    let t = Instant::now();
    let r = quadrature(&mut expr, &domain, a.n, rule)?;
    outln!("∫ {} over {}", a.domain.expression, describe_domain(&domain));
    outln!("value      {}", fmt_sig(r.value[0], 15));
    outln!("rule       {} with {} nodes per axis ({} evaluations)", a.rule, r.nodes_per_axis, r.evaluations);
    outln!("time       {:.3} s", t.elapsed().as_secs_f64());
    Ok(())
}

/// Run the `montelux` command line on `args` (the program name first); the exit status:
/// 0 done, 2 an error (printed), 130 interrupted (a render writes its partial image first),
/// 141 stdout closed by its reader.
pub fn main_with_args<I, T>(args: I) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() { 2 } else { 0 };
        }
    };
    stdout::catching_closed_pipe(|| run_command(&cli))
}

fn run_command(cli: &Cli) -> i32 {
    let result = match &cli.command {
        Command::Integrate(a) => run_integrate(a),
        Command::Quadrature(a) => run_quadrature(a),
        Command::Convergence(a) => run_convergence(a),
        Command::Info(a) => run_info(a),
        Command::Demo => demo::run(),
        Command::Render(a) => render_cmd::run(a),
        Command::Merge(a) => merge_cmd::run(a),
        Command::Compare(a) => scene_study::run_compare(a),
    };
    match result {
        Ok(()) => 0,
        Err(e) if e.downcast_ref::<interrupt::Interrupted>().is_some() => {
            eprintln!("montelux: {e:#}");
            interrupt::EXIT_CANCELLED
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            2
        }
    }
}

/// The command's definition, for tests of its help.
pub fn command() -> clap::Command {
    <Cli as clap::CommandFactory>::command()
}

#[cfg(test)]
mod tests {
    /// Every flag and argument of every subcommand says what it is in `--help`.
    #[test]
    fn every_flag_is_documented() {
        let mut cmd = super::command();
        cmd.build();
        let mut missing = Vec::new();
        for sub in cmd.get_subcommands() {
            for arg in sub.get_arguments() {
                let id = arg.get_id().as_str();
                if id == "help" || id == "version" {
                    continue;
                }
                let help = arg.get_help().or(arg.get_long_help()).map(|h| h.to_string()).unwrap_or_default();
                if help.trim().is_empty() {
                    missing.push(format!("{} {}", sub.get_name(), id));
                }
            }
        }
        assert!(missing.is_empty(), "flags without help: {missing:?}");
    }

    /// `--method`'s help lists every point set the engine has.
    #[test]
    fn method_help_lists_every_point_set() {
        for kind in ["independent", "stratified", "lhs", "halton", "sobol", "sobol-lms"] {
            assert!(super::METHODS.split(", ").any(|m| m.split(' ').next() == Some(kind)), "{kind} missing from --method's help");
            assert!(kind.parse::<montelux::mc::sequence::PointSetKind>().is_ok(), "{kind}");
        }
    }
}
