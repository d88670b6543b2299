//! Convergence of a render: the RMSE against a reference image as samples per pixel (and
//! time) grow, with the least-squares slopes of log RMSE on log spp and on log seconds
//! (−½ for Monte Carlo; the time slope is flatter where fixed costs dominate small renders).
//!
//! RMSE = √(mean over pixels and R, G, B of (render − reference)²). Each spp level renders
//! with its own seed (derived from the caller's), so the levels are independent. Without a
//! reference one is rendered here at `REFERENCE_FACTOR` × the largest spp with yet another
//! seed; its own noise then adds its mean squared standard error to every level's MSE, a
//! floor of 1/16 of the largest level's MSE (≈ 3% on its RMSE), reported as
//! `Reference::Rendered::rms_stderr`. A reference from another renderer brings its own
//! bias (filter, sampling details): the RMSE then levels off where the bias dominates.

use super::compare::{derive_seed, with_pool};
use super::error::RenderError;
use super::method::Method;
use super::render_loop::{render, RenderOptions};
use super::world::World;
#[cfg(feature = "plot")]
use crate::image::plot::{row, LineStyle, LogLogPlot, Marker, Series};
#[cfg(feature = "plot")]
use crate::image::{Image, ImageError};
use crate::mc::convergence::slope;
use crate::mc::estimate::fmt_sig;

/// A self-rendered reference takes this many times the largest spp studied.
pub const REFERENCE_FACTOR: u32 = 16;

/// Where the reference came from.
#[derive(Clone, Debug, PartialEq)]
pub enum Reference {
    /// Supplied by the caller.
    Given,
    /// Rendered by `convergence` with the same method.
    Rendered {
        spp: u32,
        seed: u64,
        seconds: f64,
        /// √(mean over pixels and channels of the reference's stderr²): the reference's own
        /// RMS error, a floor under the measured RMSE.
        rms_stderr: f64,
        /// The reference image, H × W × 3 (to save and reuse).
        image: Vec<f32>,
    },
}

#[derive(Clone, Debug)]
pub struct ConvergenceData {
    pub method: Method,
    pub width: u32,
    pub height: u32,
    pub spp: Vec<u32>,
    /// Render seconds per level.
    pub seconds: Vec<f64>,
    pub rmse: Vec<f64>,
    /// Least-squares slope of log RMSE on log spp.
    pub slope_spp: f64,
    /// Least-squares slope of log RMSE on log seconds.
    pub slope_time: f64,
    pub seed: u64,
    pub reference: Reference,
}

/// RMSE of `image` against `reference` (same length).
pub fn rmse(image: &[f32], reference: &[f32]) -> f64 {
    let n = image.len().max(1) as f64;
    (image.iter().zip(reference).map(|(a, b)| (*a as f64 - *b as f64).powi(2)).sum::<f64>() / n).sqrt()
}

/// The log–log slope over the points with positive, finite coordinates (NaN with fewer
/// than two distinct x).
fn log_slope(x: &[f64], y: &[f64]) -> f64 {
    let (lx, ly): (Vec<f64>, Vec<f64>) =
        x.iter().zip(y).filter(|(a, b)| **a > 0.0 && **b > 0.0 && a.is_finite() && b.is_finite()).map(|(a, b)| (a.ln(), b.ln())).unzip();
    let distinct = lx.iter().any(|v| (v - lx[0]).abs() > 1e-12);
    if lx.len() < 2 || !distinct {
        f64::NAN
    } else {
        slope(&lx, &ly)
    }
}

/// Render `world` by `method` at each spp of `spp_list` and measure the RMSE against
/// `reference` (H × W × 3 linear RGB, row-major), or against a reference rendered here.
pub fn convergence(
    world: &World,
    method: Method,
    reference: Option<&[f32]>,
    spp_list: &[u32],
    seed: u64,
    threads: Option<usize>,
) -> Result<ConvergenceData, RenderError> {
    let bad = |m: String| Err(RenderError::InvalidArgument(m));
    if spp_list.is_empty() {
        return bad("no spp levels to study".into());
    }
    if let Some(z) = spp_list.iter().find(|&&n| n == 0) {
        return bad(format!("spp levels must be ≥ 1, got {z}"));
    }
    let (width, height) = world.size();
    let len = width as usize * height as usize * 3;
    if let Some(r) = reference {
        if r.len() != len {
            return bad(format!("the reference holds {} values; a {width}×{height} RGB render needs {len}", r.len()));
        }
        if let Some(i) = r.iter().position(|v| !v.is_finite()) {
            let p = i / 3;
            return bad(format!("the reference is not finite at pixel ({}, {})", p % width as usize, p / width as usize));
        }
    }
    let largest = *spp_list.iter().max().unwrap();
    with_pool(threads, || {
        let reference_source;
        let owned;
        let reference: &[f32] = match reference {
            Some(r) => {
                // warm-up (caches, worker threads), not timed
                let mut o = RenderOptions::new(method.clone(), 1);
                o.seed = derive_seed(seed, u64::MAX - 1);
                render(world, &o, &mut |_| true)?;
                reference_source = Reference::Given;
                r
            }
            None => {
                let spp = largest
                    .checked_mul(REFERENCE_FACTOR)
                    .ok_or_else(|| RenderError::InvalidArgument(format!("{REFERENCE_FACTOR} × {largest} spp overflows")))?;
                let mut o = RenderOptions::new(method.clone(), spp);
                o.seed = derive_seed(seed, u64::MAX);
                let out = render(world, &o, &mut |_| true)?;
                let err = out.film.stderr_rgb();
                let rms_stderr = (err.iter().map(|e| (*e as f64).powi(2)).sum::<f64>() / err.len().max(1) as f64).sqrt();
                owned = out.film.mean_rgb();
                reference_source = Reference::Rendered { spp, seed: o.seed, seconds: out.seconds, rms_stderr, image: owned.clone() };
                &owned
            }
        };
        let (mut seconds, mut errors) = (Vec::new(), Vec::new());
        for (i, &n) in spp_list.iter().enumerate() {
            let mut o = RenderOptions::new(method.clone(), n);
            o.seed = derive_seed(seed, i as u64);
            let out = render(world, &o, &mut |_| true)?;
            seconds.push(out.seconds);
            errors.push(rmse(&out.film.mean_rgb(), reference));
        }
        let xs: Vec<f64> = spp_list.iter().map(|&n| n as f64).collect();
        Ok(ConvergenceData {
            method,
            width,
            height,
            spp: spp_list.to_vec(),
            slope_spp: log_slope(&xs, &errors),
            slope_time: log_slope(&seconds, &errors),
            seconds,
            rmse: errors,
            seed,
            reference: reference_source,
        })
    })
}

impl ConvergenceData {
    /// CSV with columns spp, seconds, rmse.
    pub fn to_csv(&self) -> String {
        let mut out = String::from("spp,seconds,rmse\n");
        for i in 0..self.spp.len() {
            out += &format!("{},{},{}\n", self.spp[i], self.seconds[i], self.rmse[i]);
        }
        out
    }

    /// A few lines: where the reference came from, and the slopes.
    pub fn summary(&self) -> String {
        let reference = match &self.reference {
            Reference::Given => "reference: given".to_string(),
            Reference::Rendered { spp, seconds, rms_stderr, .. } => format!(
                "reference: rendered here by the same method at {spp} spp ({REFERENCE_FACTOR} × the largest level, its own seed) in {seconds:.3} s; \
                 its own RMS standard error {} is a floor under the RMSE",
                fmt_sig(*rms_stderr, 3)
            ),
        };
        format!(
            "{reference}\nlog–log slope of RMSE vs spp:  {:.3} (Monte Carlo: −0.5)\nlog–log slope of RMSE vs time: {:.3}\n",
            self.slope_spp, self.slope_time
        )
    }

    /// Two log–log panels side by side: RMSE vs spp and RMSE vs render time, each with the
    /// measured points and a dashed slope −½ guide through their centroid.
    #[cfg(feature = "plot")]
    pub fn plot(&self) -> Result<Image, ImageError> {
        let name = self.method.name();
        let spp: Vec<f64> = self.spp.iter().map(|&n| n as f64).collect();
        let left = panel(&format!("RMSE vs spp: {name}"), "samples per pixel", &spp, &self.rmse, self.slope_spp);
        let right = panel(&format!("RMSE vs time: {name}"), "render time (s)", &self.seconds, &self.rmse, self.slope_time);
        row(&[left, right])
    }
}

#[cfg(feature = "plot")]
fn panel(title: &str, x_label: &str, x: &[f64], y: &[f64], fitted: f64) -> LogLogPlot {
    let pts: Vec<(f64, f64)> = x.iter().copied().zip(y.iter().copied()).collect();
    let label = if fitted.is_finite() { format!("measured, slope {fitted:.2}") } else { "measured".to_string() };
    let mut plot = LogLogPlot::new(title, x_label, "RMSE").size(600, 450);
    // the guide: slope −½ through the centroid of the logs
    let ok: Vec<(f64, f64)> = pts.iter().copied().filter(|(a, b)| *a > 0.0 && *b > 0.0 && a.is_finite() && b.is_finite()).collect();
    if ok.len() >= 2 {
        let n = ok.len() as f64;
        let (mx, my) = (ok.iter().map(|p| p.0.ln()).sum::<f64>() / n, ok.iter().map(|p| p.1.ln()).sum::<f64>() / n);
        let (lo, hi) = ok.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), p| (lo.min(p.0), hi.max(p.0)));
        let at = |x: f64| (my - 0.5 * (x.ln() - mx)).exp();
        plot.add(Series::new("slope -1/2", vec![(lo, at(lo)), (hi, at(hi))]).color([128, 128, 128]).marker(Marker::None).line(LineStyle::Dashed));
    }
    plot.add(Series::new(label, pts).color([31, 119, 180]).marker(Marker::Circle));
    plot
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::strategy::Strategy;
    use crate::scene::Scene;

    fn tiny_world() -> World {
        let scene = Scene::cornell_box_with(&[("res".to_string(), "16".to_string())]).unwrap();
        World::new(&scene).unwrap()
    }

    #[test]
    fn render_convergence_slope_is_minus_one_half() {
        let world = tiny_world();
        // the path tracer with directly seen emitters hidden: their pixel-filter noise (a
        // few pixels at the light's edge, Bernoulli-like) makes a 16² image's RMSE too
        // noisy for a tight slope test
        let Method::Path { max_depth, rr_depth, .. } = Method::from_scene(&world.scene_integrator).unwrap() else { panic!() };
        let method = Method::Path { max_depth, rr_depth, hide_emitters: true };
        let levels = [4, 8, 16, 32, 64, 128];
        let t = std::time::Instant::now();
        let d = convergence(&world, method, None, &levels, 7, Some(2)).unwrap();
        eprintln!("{}{}({:.2} s)", d.to_csv(), d.summary(), t.elapsed().as_secs_f64());
        assert!((d.slope_spp + 0.5).abs() < 0.15, "slope {}", d.slope_spp);
        assert!(d.slope_time.is_finite() && d.slope_time < 0.0, "time slope {}", d.slope_time);
        assert_eq!(d.spp, levels);
        assert!(d.rmse.iter().all(|e| e.is_finite() && *e > 0.0));
        assert!(d.rmse[0] > d.rmse[5]);
        let Reference::Rendered { spp, rms_stderr, ref image, .. } = d.reference else { panic!("{:?}", d.reference) };
        assert_eq!(spp, 128 * REFERENCE_FACTOR);
        assert!(rms_stderr > 0.0 && rms_stderr < d.rmse[5]);
        assert_eq!(image.len(), 16 * 16 * 3);

        let csv = d.to_csv();
        assert_eq!(csv.lines().next(), Some("spp,seconds,rmse"));
        assert_eq!(csv.lines().count(), 1 + levels.len());
        assert!(csv.lines().skip(1).all(|l| l.split(',').count() == 3));

        #[cfg(feature = "plot")]
        {
            let img = d.plot().unwrap();
            assert_eq!((img.width, img.height), (1200, 450));
        }
    }

    #[test]
    fn render_convergence_against_a_given_reference() {
        let world = tiny_world();
        let method = Method::direct(Strategy::Light);
        let mut o = RenderOptions::new(method.clone(), 1024);
        o.seed = 11;
        let reference = render(&world, &o, &mut |_| true).unwrap().film.mean_rgb();
        let d = convergence(&world, method.clone(), Some(&reference), &[2, 8, 32], 1, None).unwrap();
        assert_eq!(d.reference, Reference::Given);
        assert!(d.rmse[0] > d.rmse[1] && d.rmse[1] > d.rmse[2], "{:?}", d.rmse);
        assert!(d.summary().contains("reference: given"));
        // the same image as the reference has no error
        assert_eq!(rmse(&reference, &reference), 0.0);
        let short = &reference[..10];
        assert!(matches!(convergence(&world, method.clone(), Some(short), &[2], 1, None), Err(RenderError::InvalidArgument(_))));
        assert!(matches!(convergence(&world, method.clone(), None, &[], 1, None), Err(RenderError::InvalidArgument(_))));
        assert!(matches!(convergence(&world, method.clone(), None, &[4, 0], 1, None), Err(RenderError::InvalidArgument(_))));
    }

    #[test]
    fn render_convergence_slope_fit() {
        let x = [1.0, 10.0, 100.0];
        let y = [1.0, 0.1f64.sqrt(), 0.1];
        assert!((log_slope(&x, &y) + 0.5).abs() < 1e-12);
        assert!(log_slope(&[2.0, 2.0], &[1.0, 0.5]).is_nan());
        assert!(log_slope(&[2.0], &[1.0]).is_nan());
    }
}
