//! Direct-lighting strategies compared on one scene: each strategy's variance, cost and
//! efficiency, at equal samples per pixel and again at equal time.
//!
//! Definitions (means over all pixels and the three channels R, G, B):
//! * variance of the mean V = s²/n per pixel (the squared standard error of the pixel);
//! * per-sample variance σ² = s² (V·n), the variance of one camera sample's estimate;
//! * efficiency ε = 1 / (σ² · τ), τ = render seconds / camera samples drawn (wall time of
//!   all threads together per sample). Equivalently ε = P / (V · T) for a render of P
//!   pixels taking T seconds at equal spp, so ratios of ε are ratios of 1/(V·T): "how much
//!   less variance per unit of time". Relative efficiency is ε / ε of the first strategy.
//!
//! Emitters seen directly by the camera are hidden (black) by default: their radiance
//! reaches a pixel by the pixel filter alone, identically for every strategy, yet at the
//! edge of a bright light that term's variance is larger than all the rest together (on
//! the Cornell box at 32², var(mean) ≈ 0.033 from it against 5·10⁻⁵ for light sampling of
//! the reflected light), so it would hide the differences being measured. `compare_with`
//! keeps them (`show_emitters`).
//!
//! Times are the fastest of up to three identical equal-spp renders (same seed, same image;
//! repeats stop once a strategy has used a second), which removes most of the noise of a
//! shared machine from short renders.
//!
//! Equal-spp renders all use the caller's seed: the strategies then see the same camera
//! samples (common random numbers), which makes their differences less noisy.
//!
//! Equal time: each strategy renders again, with another seed, under a time limit equal to
//! the median of the equal-spp render times (for an even count, the mean of the two middle
//! ones). The median keeps every strategy's budget near its own equal-spp cost, so the
//! equal-time spp stays in the range the equal-spp numbers describe, and one very slow or
//! very fast strategy does not set the budget for all. The equal-time variance ratio is
//! the efficiency ratio measured directly, with no assumption that variance falls as 1/n.
//! Passes are never cut short, so the times overshoot the budget a little (reported).

use super::error::RenderError;
use super::film::Film;
use super::method::Method;
use super::render_loop::{render, RenderOptions, RenderOutput};
use super::strategy::Strategy;
use super::world::World;
#[cfg(feature = "plot")]
use crate::image::plot::{paste, sheet, text_size, Label};
#[cfg(feature = "plot")]
use crate::image::Image;
use crate::mc::estimate::fmt_sig;

/// One strategy's numbers.
#[derive(Clone, Debug)]
pub struct StrategyResult {
    pub strategy: Strategy,
    /// Equal spp: samples per pixel, render seconds, camera samples drawn.
    pub spp: u32,
    pub seconds: f64,
    pub samples: u64,
    pub samples_per_second: f64,
    /// Mean over pixels and channels of the squared standard error of the pixel mean.
    pub variance_of_mean: f64,
    /// Mean over pixels and channels of the per-sample variance (stderr² · n).
    pub variance_per_sample: f64,
    /// 1 / (per-sample variance × seconds per camera sample).
    pub efficiency: f64,
    /// efficiency / efficiency of the first strategy.
    pub relative_efficiency: f64,
    /// Equal time: seconds taken (≥ the budget by at most a pass), mean spp reached, and
    /// the variance of the mean then.
    pub equal_time_seconds: f64,
    pub equal_time_spp: f64,
    pub equal_time_variance_of_mean: f64,
    /// 1/(V·T) at equal time relative to the first strategy's: the measured efficiency ratio.
    pub equal_time_relative_efficiency: f64,
}

/// The comparison and its renders.
#[derive(Clone, Debug)]
pub struct Comparison {
    pub width: u32,
    pub height: u32,
    pub spp: u32,
    pub seed: u64,
    /// Whether emitters seen directly by the camera were rendered (see the module notes).
    pub show_emitters: bool,
    /// The equal-time budget: the median equal-spp time, in seconds.
    pub time_budget: f64,
    pub results: Vec<StrategyResult>,
    /// The renders at equal spp and at equal time, in the order of `results`.
    pub equal_spp: Vec<RenderOutput>,
    pub equal_time: Vec<RenderOutput>,
}

/// A seed for stream `k` derived from `seed` (SplitMix64 finaliser), so that derived runs
/// are independent of the caller's seed and of each other.
pub(crate) fn derive_seed(seed: u64, k: u64) -> u64 {
    let mut z = seed ^ k.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Run `f` on a pool of `threads` workers (None: rayon's global pool).
pub(crate) fn with_pool<T: Send>(threads: Option<usize>, f: impl FnOnce() -> Result<T, RenderError> + Send) -> Result<T, RenderError> {
    match threads {
        None => f(),
        Some(0) => Err(RenderError::InvalidArgument("threads must be ≥ 1".into())),
        Some(n) => {
            let pool =
                rayon::ThreadPoolBuilder::new().num_threads(n).build().map_err(|e| RenderError::InvalidArgument(format!("cannot start {n} threads: {e}")))?;
            pool.install(f)
        }
    }
}

/// (variance of the mean, per-sample variance), means over pixels with ≥ 2 samples and
/// over R, G, B.
pub fn film_variances(film: &Film) -> (f64, f64) {
    let (mut vm, mut vs, mut k) = (0.0, 0.0, 0u64);
    for e in film.pixels() {
        let n = e.count;
        if n >= 2 {
            let var = e.sample_variance();
            for v in &var[..3] {
                if v.is_finite() {
                    vs += v;
                    vm += v / n as f64;
                }
            }
            k += 3;
        }
    }
    if k == 0 {
        (f64::NAN, f64::NAN)
    } else {
        (vm / k as f64, vs / k as f64)
    }
}

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(|a, b| a.total_cmp(b));
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

/// Render `world` with each direct-lighting strategy (one light and one BSDF sample per
/// camera sample, as `Method::direct`) at `spp`, then at equal time, with directly seen
/// emitters hidden; see the module notes.
pub fn compare(world: &World, strategies: &[Strategy], spp: u32, seed: u64, threads: Option<usize>) -> Result<Comparison, RenderError> {
    compare_with(world, strategies, spp, seed, threads, false)
}

/// The method a strategy is compared with.
pub fn method_of(strategy: Strategy, show_emitters: bool) -> Method {
    match Method::direct(strategy) {
        Method::Direct { strategy, heuristic, emitter_samples, bsdf_samples, .. } => {
            Method::Direct { strategy, heuristic, emitter_samples, bsdf_samples, hide_emitters: !show_emitters }
        }
        other => other,
    }
}

/// As [`compare`], choosing whether directly seen emitters are rendered.
pub fn compare_with(
    world: &World,
    strategies: &[Strategy],
    spp: u32,
    seed: u64,
    threads: Option<usize>,
    show_emitters: bool,
) -> Result<Comparison, RenderError> {
    if strategies.is_empty() {
        return Err(RenderError::InvalidArgument("no strategies to compare".into()));
    }
    if spp < 2 {
        return Err(RenderError::InvalidArgument(format!("spp must be ≥ 2 to estimate a variance, got {spp}")));
    }
    with_pool(threads, || {
        // warm-up (caches, worker threads), not timed
        let mut warm = RenderOptions::new(method_of(strategies[0], show_emitters), 1);
        warm.seed = derive_seed(seed, 99);
        render(world, &warm, &mut |_| true)?;

        let mut equal_spp = Vec::with_capacity(strategies.len());
        for &s in strategies {
            let mut o = RenderOptions::new(method_of(s, show_emitters), spp);
            o.seed = seed;
            let mut out = render(world, &o, &mut |_| true)?;
            let mut spent = out.seconds;
            for _ in 0..2 {
                if spent >= 1.0 {
                    break;
                }
                let again = render(world, &o, &mut |_| true)?;
                spent += again.seconds;
                out.seconds = out.seconds.min(again.seconds);
            }
            equal_spp.push(out);
        }
        let time_budget = median(&equal_spp.iter().map(|r| r.seconds).collect::<Vec<_>>()).max(1e-4);
        let mut equal_time = Vec::with_capacity(strategies.len());
        for &s in strategies {
            let mut o = RenderOptions::new(method_of(s, show_emitters), 1 << 30);
            o.seed = derive_seed(seed, 1);
            o.time_limit = Some(time_budget);
            equal_time.push(render(world, &o, &mut |_| true)?);
        }

        let pixels = (world.size().0 as f64 * world.size().1 as f64).max(1.0);
        let mut results: Vec<StrategyResult> = Vec::with_capacity(strategies.len());
        for (k, &s) in strategies.iter().enumerate() {
            let (a, b) = (&equal_spp[k], &equal_time[k]);
            let (vm, vs) = film_variances(&a.film);
            let tau = a.seconds / a.samples.max(1) as f64;
            let efficiency = 1.0 / (vs * tau);
            let (tvm, _) = film_variances(&b.film);
            let t_eff = 1.0 / (tvm * b.seconds);
            results.push(StrategyResult {
                strategy: s,
                spp,
                seconds: a.seconds,
                samples: a.samples,
                samples_per_second: a.samples_per_second(),
                variance_of_mean: vm,
                variance_per_sample: vs,
                efficiency,
                relative_efficiency: f64::NAN,
                equal_time_seconds: b.seconds,
                equal_time_spp: b.film.total_samples() as f64 / pixels,
                equal_time_variance_of_mean: tvm,
                equal_time_relative_efficiency: t_eff,
            });
        }
        let (e0, t0) = (results[0].efficiency, results[0].equal_time_relative_efficiency);
        for r in results.iter_mut() {
            r.relative_efficiency = r.efficiency / e0;
            r.equal_time_relative_efficiency /= t0;
        }
        let (width, height) = world.size();
        Ok(Comparison { width, height, spp, seed, show_emitters, time_budget, results, equal_spp, equal_time })
    })
}

const COLUMNS: [&str; 12] = [
    "strategy",
    "spp",
    "time (s)",
    "samples/s",
    "var(mean)",
    "var/sample",
    "efficiency",
    "rel. eff.",
    "eq-time spp",
    "eq-time (s)",
    "eq-time var(mean)",
    "eq-time rel. eff.",
];

impl Comparison {
    fn cells(&self) -> Vec<[String; 12]> {
        self.results
            .iter()
            .map(|r| {
                [
                    r.strategy.name().to_string(),
                    r.spp.to_string(),
                    format!("{:.4}", r.seconds),
                    fmt_sig(r.samples_per_second, 3),
                    fmt_sig(r.variance_of_mean, 3),
                    fmt_sig(r.variance_per_sample, 3),
                    fmt_sig(r.efficiency, 3),
                    fmt_sig(r.relative_efficiency, 3),
                    format!("{:.1}", r.equal_time_spp),
                    format!("{:.4}", r.equal_time_seconds),
                    fmt_sig(r.equal_time_variance_of_mean, 3),
                    fmt_sig(r.equal_time_relative_efficiency, 3),
                ]
            })
            .collect()
    }

    /// The results as a Markdown table (aligned, so it reads as plain text too), with a
    /// line saying what the columns mean.
    pub fn table(&self) -> String {
        let rows = self.cells();
        let mut widths: Vec<usize> = COLUMNS.iter().map(|c| c.chars().count()).collect();
        for r in &rows {
            for (w, c) in widths.iter_mut().zip(r.iter()) {
                *w = (*w).max(c.chars().count());
            }
        }
        let line = |cells: &[String]| -> String {
            let parts: Vec<String> =
                cells.iter().enumerate().map(|(i, c)| if i == 0 { format!("{c:<w$}", w = widths[i]) } else { format!("{c:>w$}", w = widths[i]) }).collect();
            format!("| {} |\n", parts.join(" | "))
        };
        let mut out = line(&COLUMNS.map(String::from));
        let rule: Vec<String> =
            widths.iter().enumerate().map(|(i, &w)| if i == 0 { format!(":{}", "-".repeat(w + 1)) } else { format!("{}:", "-".repeat(w + 1)) }).collect();
        out += &format!("|{}|\n", rule.join("|"));
        for r in &rows {
            out += &line(r);
        }
        out += &format!(
            "\n{}×{} pixels, {} spp, seed {}. var(mean): mean over pixels and R,G,B of stderr²; var/sample: of stderr²·n; \
             efficiency: 1/(var/sample × seconds per camera sample); rel. eff.: vs {}. \
             Equal time: every strategy given the median equal-spp time, {:.4} s. {}\n",
            self.width,
            self.height,
            self.spp,
            self.seed,
            self.results[0].strategy.name(),
            self.time_budget,
            if self.show_emitters {
                "Emitters seen by the camera included."
            } else {
                "Emitters seen by the camera hidden (their noise is the same for every strategy)."
            }
        );
        out
    }

    /// The results as CSV (one header row, one row per strategy).
    pub fn to_csv(&self) -> String {
        let mut out = String::from(
            "strategy,spp,seconds,samples,samples_per_second,variance_of_mean,variance_per_sample,efficiency,relative_efficiency,\
             equal_time_budget,equal_time_seconds,equal_time_spp,equal_time_variance_of_mean,equal_time_relative_efficiency\n",
        );
        for r in &self.results {
            out += &format!(
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                r.strategy.name(),
                r.spp,
                r.seconds,
                r.samples,
                r.samples_per_second,
                r.variance_of_mean,
                r.variance_per_sample,
                r.efficiency,
                r.relative_efficiency,
                self.time_budget,
                r.equal_time_seconds,
                r.equal_time_spp,
                r.equal_time_variance_of_mean,
                r.equal_time_relative_efficiency
            );
        }
        out
    }

    /// The scale of the standard-error maps: the 99th percentile of the standard errors
    /// (all channels) of the noisiest strategy (largest mean variance of the mean) is shown
    /// white; larger values clip. One outlier pixel cannot darken every map, and all maps
    /// share the scale, so they compare directly.
    pub fn stderr_scale(&self) -> f64 {
        let noisiest = (0..self.results.len()).max_by(|&a, &b| self.results[a].variance_of_mean.total_cmp(&self.results[b].variance_of_mean)).unwrap_or(0);
        let mut e: Vec<f32> = self.equal_spp[noisiest].film.stderr_rgb().into_iter().filter(|v| v.is_finite()).collect();
        e.sort_by(|a, b| a.total_cmp(b));
        let p99 = e.get(((e.len() as f64 * 0.99) as usize).min(e.len().saturating_sub(1))).copied().unwrap_or(0.0) as f64;
        let max = e.last().copied().unwrap_or(0.0) as f64;
        if p99 > 0.0 {
            p99
        } else if max > 0.0 {
            max
        } else {
            1.0
        }
    }

    /// The equal-spp renders in the top row and their standard-error maps (RGB, one shared
    /// scale, see `stderr_scale`) in the bottom row, a 4-pixel white gap between panels,
    /// each strategy's name above its column and the scale below. Linear RGB: write it as
    /// PNG for the sRGB view. Small renders are enlarged (nearest neighbour, an integer
    /// factor) to at least 128 pixels wide so the labels fit. The labels are drawn with the
    /// embedded font of `image::plot`; should it fail (a test rules that out) the figure
    /// comes without them.
    #[cfg(feature = "plot")]
    pub fn side_by_side(&self) -> Image {
        const SIZE: f64 = 12.0;
        let (w, h) = (self.width as usize, self.height as usize);
        let zoom = 128usize.div_ceil(w.max(1)).max(1);
        let (pw, ph) = (w * zoom, h * zoom);
        let gap = 4usize;
        let n = self.results.len();
        let width_of = |t: &str| text_size(t, SIZE).map_or(0, |s| s.0 as usize);
        let th = text_size("Ag", SIZE).map_or(SIZE as usize, |s| s.1 as usize);
        let header = th + 2 * gap;
        let footer = th + 2 * gap;
        let width = n * pw + (n + 1) * gap;
        let height = header + 2 * ph + gap + footer;
        let s = self.stderr_scale();
        let fit = |text: String, room: usize| -> String {
            let mut t = text;
            while width_of(&t) > room && !t.is_empty() {
                t.pop();
            }
            t
        };
        let mut labels = Vec::with_capacity(n + 1);
        for k in 0..n {
            let x = gap + k * (pw + gap);
            let name = fit(self.results[k].strategy.name().to_string(), pw);
            let left = x as i32 + (pw as i32 - width_of(&name) as i32) / 2;
            labels.push(Label { x: left, y: gap as i32, text: name, size: SIZE, color: [0, 0, 0] });
        }
        let note = fit(format!("top: {} spp; bottom: std. error, white = {}", self.spp, fmt_sig(s, 3)), width - 2 * gap);
        labels.push(Label { x: gap as i32, y: (header + 2 * ph + 2 * gap) as i32, text: note, size: SIZE, color: [0, 0, 0] });
        let rgb = || vec!["R".to_string(), "G".to_string(), "B".to_string()];
        let mut figure = sheet(width, height, &labels).unwrap_or_else(|_| Image { width, height, channels: rgb(), data: vec![1.0; width * height * 3] });
        for (k, r) in self.equal_spp.iter().enumerate() {
            let x = gap + k * (pw + gap);
            let mean = r.film.mean_rgb();
            let err: Vec<f32> = r.film.stderr_rgb().into_iter().map(|e| (e as f64 / s).min(1.0) as f32).collect();
            let top = Image { width: w, height: h, channels: rgb(), data: mean };
            let bottom = Image { width: w, height: h, channels: rgb(), data: err };
            paste(&mut figure, &top, x, header, zoom);
            paste(&mut figure, &bottom, x, header + ph + gap, zoom);
        }
        figure
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;

    fn tiny_world() -> World {
        let scene = Scene::cornell_box_with(&[("res".to_string(), "16".to_string())]).unwrap();
        World::new(&scene).unwrap()
    }

    #[test]
    fn render_compare_reports_every_strategy_and_light_beats_uniform() {
        let world = tiny_world();
        let strategies = [Strategy::HemisphereUniform, Strategy::HemisphereCosine, Strategy::Light, Strategy::Mis];
        let c = compare(&world, &strategies, 16, 3, Some(2)).unwrap();
        assert_eq!(c.results.len(), 4);
        assert_eq!((c.width, c.height), (16, 16));
        for r in &c.results {
            for (what, v) in [
                ("seconds", r.seconds),
                ("samples/s", r.samples_per_second),
                ("var(mean)", r.variance_of_mean),
                ("var/sample", r.variance_per_sample),
                ("efficiency", r.efficiency),
                ("rel. eff.", r.relative_efficiency),
                ("eq-time s", r.equal_time_seconds),
                ("eq-time spp", r.equal_time_spp),
                ("eq-time var", r.equal_time_variance_of_mean),
                ("eq-time rel", r.equal_time_relative_efficiency),
            ] {
                assert!(v.is_finite() && v > 0.0, "{}: {what} = {v}", r.strategy.name());
            }
            assert_eq!(r.samples, 16 * 256);
            // per-sample variance is the variance of the mean times n
            assert!((r.variance_per_sample / r.variance_of_mean / 16.0 - 1.0).abs() < 1e-9);
        }
        assert_eq!(c.results[0].relative_efficiency, 1.0);
        let v = |s: Strategy| c.results.iter().find(|r| r.strategy == s).unwrap().variance_of_mean;
        assert!(v(Strategy::Light) < v(Strategy::HemisphereUniform), "{}", c.table());
        assert!(v(Strategy::Mis) < v(Strategy::HemisphereUniform), "{}", c.table());

        let table = c.table();
        assert_eq!(table.lines().filter(|l| l.starts_with('|')).count(), 2 + 4, "{table}");
        for s in strategies {
            assert!(table.contains(s.name()));
        }
        let csv = c.to_csv();
        assert_eq!(csv.lines().count(), 5);
        assert!(csv.lines().all(|l| l.split(',').count() == 14));

        #[cfg(feature = "plot")]
        {
            let img = c.side_by_side();
            // 16 px renders zoomed ×8 to 128; 4 columns, 5 gaps
            assert_eq!(img.width, 4 * 128 + 5 * 4);
            assert_eq!(img.channels, ["R", "G", "B"]);
            assert!(img.data.iter().all(|v| v.is_finite() && *v >= 0.0));
            // the gap between the first two columns is white, the error map is within [0, 1]
            assert_eq!(img.pixel(4 + 128 + 1, 40), &[1.0, 1.0, 1.0]);
            // the strategies' names above their columns: dark pixels in the header band
            let dark = (4..132).flat_map(|x| (0..16).map(move |y| (x, y))).filter(|&(x, y)| img.pixel(x, y).iter().all(|v| *v < 0.2)).count();
            assert!(dark > 10, "name pixels: {dark}");
        }
    }

    #[test]
    fn render_compare_hides_emitters_unless_asked() {
        let world = tiny_world();
        let hidden = compare(&world, &[Strategy::Light], 4, 0, None).unwrap();
        let shown = compare_with(&world, &[Strategy::Light], 4, 0, None, true).unwrap();
        assert!(!hidden.show_emitters && shown.show_emitters);
        let brightest = |c: &Comparison| c.equal_spp[0].film.mean_rgb().into_iter().fold(0.0f32, f32::max);
        // the light's radiance is 18.4 in red; at 16² its image is about two pixels wide, so
        // the filtered pixels peak near half of it (≈ 9.7); reflected light stays below 1
        assert!(brightest(&shown) > 5.0 && brightest(&hidden) < 1.0, "{} {}", brightest(&shown), brightest(&hidden));
        assert!(shown.results[0].variance_of_mean > 10.0 * hidden.results[0].variance_of_mean);
    }

    #[test]
    fn render_compare_refuses_bad_arguments() {
        let world = tiny_world();
        assert!(matches!(compare(&world, &[], 4, 0, None), Err(RenderError::InvalidArgument(_))));
        assert!(matches!(compare(&world, &[Strategy::Light], 1, 0, None), Err(RenderError::InvalidArgument(_))));
        assert!(matches!(compare(&world, &[Strategy::Light], 4, 0, Some(0)), Err(RenderError::InvalidArgument(_))));
    }

    #[test]
    fn render_compare_median_and_seeds() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
        assert_ne!(derive_seed(0, 0), derive_seed(0, 1));
        assert_ne!(derive_seed(0, 1), derive_seed(1, 1));
    }
}
