//! Renders against Mitsuba 3 references (../shared/scenes), with the two z-tests of
//! `image::ztest` at spp = 32,000,000 / pixels. A failure is a bias to find.
//!
//! Camera samples: independent, or every test with Sobol under MONTELUX_TEST_SAMPLER=sobol;
//! the Cornell box path test also runs with Sobol always (the z-tests use the reference's
//! per-sample variance, so a lower-variance sampler is held to the same bias bound).

use std::path::{Path, PathBuf};

use montelux::image::{read_image, ztest};
use montelux::render::film::Reconstruction;
use montelux::render::{render, Method, RenderOptions, SamplerType, Strategy, World};
use montelux::scene::load_file;

fn rgb_of(path: &Path) -> (Vec<f32>, usize, usize) {
    let img = read_image(path).unwrap_or_else(|e| panic!("{e}"));
    let img = img.select(&["R", "G", "B"]).unwrap();
    (img.data.clone(), img.width, img.height)
}

/// The sampler of these tests (MONTELUX_TEST_SAMPLER=independent|sobol; default independent).
fn sampler_under_test() -> SamplerType {
    std::env::var("MONTELUX_TEST_SAMPLER").map(|s| s.parse().unwrap_or_else(|e| panic!("MONTELUX_TEST_SAMPLER: {e}"))).unwrap_or_default()
}

struct Outcome {
    pixel: ztest::PixelTest,
    block: Option<ztest::BlockTest>,
}

fn check(scene: &Path, method: Option<Method>, reference: &Path, var: &Path, spp_ref: Option<f64>, seed: u64) -> Outcome {
    check_with(scene, method, reference, var, spp_ref, seed, sampler_under_test())
}

fn check_with(scene: &Path, method: Option<Method>, reference: &Path, var: &Path, spp_ref: Option<f64>, seed: u64, sampler: SamplerType) -> Outcome {
    let scene = load_file(scene, &[]).unwrap_or_else(|e| panic!("{e}"));
    let world = World::new(&scene).unwrap_or_else(|e| panic!("{e}"));
    let (w, h) = world.size();
    let spp = (32_000_000u64 / (w as u64 * h as u64)).max(1) as u32;
    let method = method.unwrap_or_else(|| Method::from_scene(&scene.integrator).unwrap());
    let mut options = RenderOptions::new(method, spp);
    options.seed = seed;
    options.sampler = sampler;
    let t = std::time::Instant::now();
    let out = render(&world, &options, &mut |_| true).unwrap();
    let img = out.film.mean_rgb();
    let (r, rw, rh) = rgb_of(reference);
    let (v, _, _) = rgb_of(var);
    assert_eq!((rw, rh), (w as usize, h as usize));
    let pixel = ztest::per_pixel_test(&img, &r, &v, rw, rh, spp as f64).unwrap();
    let block = spp_ref.map(|s| ztest::block_test(&img, &r, &v, rw, rh, spp as f64, s).unwrap());
    eprintln!(
        "{}: {} spp ({sampler}), {:.2} s ({:.2} Msamples/s); per-pixel pass {:.5} (max z {:.2}); block {:?}",
        reference.display(),
        spp,
        t.elapsed().as_secs_f64(),
        out.samples_per_second() / 1e6,
        pixel.pass_fraction,
        pixel.max_z,
        block.as_ref().map(|b| (b.max_abs_z, b.luminance_difference))
    );
    Outcome { pixel, block }
}

#[test]
fn render_cornell_box_path_matches_mitsuba() {
    let Some(dir) = montelux_testdata::shared("cornell-box") else { return };
    let o = check(&dir.join("scene.xml"), None, &dir.join("ref_path_d8.exr"), &dir.join("ref_path_d8_var.exr"), Some(8192.0), 1);
    assert!(o.pixel.passed, "{:?}", o.pixel);
    let b = o.block.unwrap();
    assert!(b.passed, "{b:?}");
}

#[test]
fn render_cornell_box_path_sobol_matches_mitsuba() {
    let Some(dir) = montelux_testdata::shared("cornell-box") else { return };
    let o = check_with(&dir.join("scene.xml"), None, &dir.join("ref_path_d8.exr"), &dir.join("ref_path_d8_var.exr"), Some(8192.0), 5, SamplerType::Sobol);
    assert!(o.pixel.passed, "{:?}", o.pixel);
    let b = o.block.unwrap();
    assert!(b.passed, "{b:?}");
}

#[test]
fn render_cornell_box_direct_matches_mitsuba() {
    let Some(dir) = montelux_testdata::shared("cornell-box") else { return };
    let scene = load_file(&dir.join("scene.xml"), &[]).unwrap();
    let _ = scene;
    let o = check(&dir.join("scene.xml"), Some(Method::direct(Strategy::Mis)), &dir.join("ref_direct.exr"), &dir.join("ref_direct_var.exr"), Some(8192.0), 2);
    assert!(o.pixel.passed, "{:?}", o.pixel);
    let b = o.block.unwrap();
    assert!(b.passed, "{b:?}");
}

/// Each `tests/scenes/<group>/<name>_<integrator>.xml` with its `refs/<name>_ref_rgb.exr`.
/// None (the test skips, visibly) in a plain clone.
#[track_caller]
fn mitsuba_test_scenes() -> Option<Vec<(PathBuf, PathBuf, PathBuf)>> {
    let root = montelux_testdata::shared("mitsuba-tests/tests/scenes")?;
    let mut out = Vec::new();
    let mut groups: Vec<_> = std::fs::read_dir(&root).map(|d| d.filter_map(|e| e.ok()).map(|e| e.path()).collect()).unwrap_or_default();
    groups.sort();
    for g in groups {
        let mut files: Vec<_> = std::fs::read_dir(&g).map(|d| d.filter_map(|e| e.ok()).map(|e| e.path()).collect()).unwrap_or_default();
        files.sort();
        for f in files.into_iter().filter(|f| f.extension().is_some_and(|e| e == "xml")) {
            let stem = f.file_stem().unwrap().to_string_lossy().to_string();
            let name = stem.rsplit_once('_').map(|(a, _)| a.to_string()).unwrap_or(stem);
            let r = g.join("refs").join(format!("{name}_ref_rgb.exr"));
            let v = g.join("refs").join(format!("{name}_ref_rgb_var.exr"));
            out.push((f, r, v));
        }
    }
    Some(out)
}

#[test]
fn render_texture_interp_matches_mitsuba() {
    let Some(scenes) = mitsuba_test_scenes() else { return };
    let (scene, r, v) = scenes.into_iter().find(|(s, ..)| s.ends_with("test_texture_interp_direct.xml")).expect("texture_interp scene");
    let o = check(&scene, None, &r, &v, None, 3);
    assert!(o.pixel.passed, "{:?}", o.pixel);
}

/// Every scene of mitsuba-tests is rendered, its pass fraction printed, and each must pass
/// the per-pixel test; a scene that fails to load or compile must do so with a clear
/// "not supported" error, and (every one being supported today) fails the test too.
#[test]
fn render_mitsuba_test_scenes_report() {
    let Some(scenes) = mitsuba_test_scenes() else { return };
    assert!(scenes.len() >= 20, "found {} scenes", scenes.len());
    let mut rows = Vec::new();
    let mut failed = Vec::new();
    let mut refused = Vec::new();
    for (scene_path, r, v) in scenes {
        let name = scene_path.file_name().unwrap().to_string_lossy().to_string();
        if name == "test_texture_interp_direct.xml" {
            continue; // asserted by its own test
        }
        // MONTELUX_SCENES=substring renders only the matching scenes (for development)
        if let Ok(only) = std::env::var("MONTELUX_SCENES") {
            if !scene_path.to_string_lossy().contains(only.as_str()) {
                continue;
            }
        }
        let scene = match load_file(&scene_path, &[]) {
            Ok(s) => s,
            Err(e) => {
                let msg = e.to_string();
                assert!(msg.contains("not supported"), "{name}: unclear load error: {msg}");
                rows.push(format!("{name:50} not loaded: {msg}"));
                refused.push(name);
                continue;
            }
        };
        if let Err(e) = World::new(&scene) {
            let msg = e.to_string();
            assert!(msg.contains("not supported yet"), "{name}: unclear error: {msg}");
            rows.push(format!("{name:50} not supported yet: {msg}"));
            refused.push(name);
            continue;
        }
        let o = check(&scene_path, None, &r, &v, None, 4);
        rows.push(format!("{name:50} per-pixel pass {:.4} {}", o.pixel.pass_fraction, if o.pixel.passed { "PASS" } else { "FAIL" }));
        if !o.pixel.passed {
            failed.push(name);
        }
    }
    eprintln!("\nmitsuba-tests at spp = 32,000,000 / pixels:\n{}", rows.join("\n"));
    // every scene the renderer supports must pass (seeds are fixed: the result is deterministic)
    assert!(failed.is_empty(), "failing the per-pixel test: {failed:?}");
    // every shared scene is supported today (README: "all 20"); a refusal is a regression
    assert!(refused.is_empty(), "refused: {refused:?}");
}

/// Block means (8×8) per channel in XYZ of an H×W×3 RGB image.
fn blocks_xyz(rgb: &[f32], w: usize, h: usize) -> Vec<f64> {
    let xyz = ztest::rgb_to_xyz(rgb);
    let (bw, bh) = (w / 8, h / 8);
    let mut out = vec![0.0; bw * bh * 3];
    for y in 0..bh * 8 {
        for x in 0..bw * 8 {
            for c in 0..3 {
                out[((y / 8) * bw + x / 8) * 3 + c] += xyz[(y * w + x) * 3 + c] / 64.0;
            }
        }
    }
    out
}

/// Block means of the variance of the pixel means (stderr², XYZ) divided by 64: the
/// variance of a block mean of 64 independent pixels.
fn blocks_var_of_mean(stderr: &[f32], w: usize, h: usize) -> Vec<f64> {
    // Var(XYZ) of a pixel from per-channel RGB variances, ignoring RGB covariances, is not
    // exact; instead the XYZ variance is bounded by (|M|·σ)²: conservative by at most the
    // correlation between channels.
    let m = ztest::SRGB_TO_XYZ;
    let (bw, bh) = (w / 8, h / 8);
    let mut out = vec![0.0; bw * bh * 3];
    for y in 0..bh * 8 {
        for x in 0..bw * 8 {
            let i = (y * w + x) * 3;
            let s = [stderr[i] as f64, stderr[i + 1] as f64, stderr[i + 2] as f64];
            for c in 0..3 {
                let sd = m[c][0] * s[0] + m[c][1] * s[1] + m[c][2] * s[2];
                out[((y / 8) * bw + x / 8) * 3 + c] += sd * sd / (64.0 * 64.0);
            }
        }
    }
    out
}

/// Block z statistic between two block-mean images with their variances of the mean.
fn max_block_z(a: &[f64], va: &[f64], b: &[f64], vb: &[f64], skip: impl Fn(usize) -> bool) -> (f64, usize) {
    let mut worst = (0.0, 0);
    for k in 0..a.len() {
        if skip(k) {
            continue;
        }
        let var = va[k] + vb[k] + (1e-3 * b[k]).powi(2);
        let z = if var > 0.0 {
            (a[k] - b[k]).abs() / var.sqrt()
        } else if a[k] == b[k] {
            0.0
        } else {
            f64::INFINITY
        };
        if z > worst.0 {
            worst = (z, k);
        }
    }
    worst
}

/// Each direct strategy against Mitsuba's `direct` reference, with its own standard error:
/// the block-averaged relative difference below 1% and within 4 of its standard errors;
/// light and mis (no blind spots) also pass the block z-test on every block. The variance
/// ordering of the lecture: light, mis ≪ cosine < uniform.
#[test]
fn render_direct_strategies_match_mitsuba_direct() {
    let Some(dir) = montelux_testdata::shared("cornell-box") else { return };
    let scene = load_file(&dir.join("scene.xml"), &[]).unwrap();
    let world = World::new(&scene).unwrap();
    let (w, h) = world.size();
    let (w, h) = (w as usize, h as usize);
    let (r, ..) = rgb_of(&dir.join("ref_direct.exr"));
    let (v, ..) = rgb_of(&dir.join("ref_direct_var.exr"));
    let ref_blocks = blocks_xyz(&r, w, h);
    let ref_var: Vec<f64> = blocks_xyz(&v, w, h).iter().map(|x| x.max(0.0) / (64.0 * 8192.0)).collect();
    let mut variance = Vec::new();
    for (k, s) in Strategy::ALL.into_iter().enumerate() {
        let spp = 64;
        let mut o = RenderOptions::new(Method::direct(s), spp);
        o.seed = 100 + k as u64;
        // block variances from our own per-pixel errors need independent pixels
        o.reconstruction = Reconstruction::Sampled;
        o.sampler = sampler_under_test();
        let out = render(&world, &o, &mut |_| true).unwrap();
        let (img, err) = (out.film.mean_rgb(), out.film.stderr_rgb());
        let per_sample: f64 = err.chunks(3).map(|e| (e[1] as f64).powi(2) * spp as f64).sum::<f64>() / (w * h) as f64;
        variance.push(per_sample);
        let blocks = blocks_xyz(&img, w, h);
        let var = blocks_var_of_mean(&err, w, h);
        // block-averaged relative difference of Y, Σ_b (img_b − ref_b) / Σ_b ref_b (weighted by
        // the reference, so that near-black blocks do not dominate), and its standard error
        let (mut diff, mut total, mut var_sum) = (0.0, 0.0, 0.0);
        for k in (1..blocks.len()).step_by(3) {
            diff += blocks[k] - ref_blocks[k];
            total += ref_blocks[k];
            var_sum += var[k] + ref_var[k];
        }
        let (rel, se) = (diff / total, var_sum.sqrt() / total);
        // the block test: own variance, floored by the reference's per-sample variance at our
        // spp (Mitsuba's `direct` is our `mis`; light-only sampling is noisier, not less
        // noisy): blocks at the image's edges whose few filter-tail samples rarely reach the
        // floor would otherwise report "0 ± 0"
        let floored: Vec<f64> = var.iter().zip(&ref_var).map(|(a, b)| a.max(b * 8192.0 / spp as f64)).collect();
        let (max_z, worst) = max_block_z(&blocks, &floored, &ref_blocks, &ref_var, |_| false);
        eprintln!(
            "{:20} {spp} spp {:.2} s  per-sample variance (G) {per_sample:.5}  block-averaged ΔY {:+.3}% ± {:.3}%  block max|z| {max_z:.2} (block {worst})",
            s.name(),
            out.seconds,
            rel * 100.0,
            se * 100.0
        );
        assert!(rel.abs() < 0.01 && rel.abs() < 4.0 * se.max(1e-4), "{}: block-averaged relative difference {rel} ± {se}", s.name());
        if matches!(s, Strategy::Light | Strategy::Mis) {
            assert!(max_z < 5.0, "{}: block max |z| = {max_z}", s.name());
        }
    }
    let [uni, cos, _bsdf, light, mis] = variance[..] else { unreachable!() };
    assert!(light < 0.25 * cos && mis < 0.25 * cos && cos < uni, "variances {variance:?}");
}

/// All five direct strategies agree pairwise on the Cornell box by the per-block z-test
/// (64×64, so that every block gets enough samples for the direction strategies to meet the
/// light even where only a sliver of it is visible, and their own variances are honest).
#[test]
fn render_direct_strategies_agree_pairwise() {
    let scene = montelux::scene::Scene::cornell_box_with(&[("res".into(), "64".into())]).unwrap();
    let world = World::new(&scene).unwrap();
    let (w, h) = world.size();
    let (w, h) = (w as usize, h as usize);
    let mut renders = Vec::new();
    for (k, s) in Strategy::ALL.into_iter().enumerate() {
        let spp = if matches!(s, Strategy::Light | Strategy::Mis) { 256 } else { 2048 };
        let mut o = RenderOptions::new(Method::direct(s), spp);
        o.seed = 200 + k as u64;
        o.reconstruction = Reconstruction::Sampled;
        o.sampler = sampler_under_test();
        let out = render(&world, &o, &mut |_| true).unwrap();
        renders.push((s, blocks_xyz(&out.film.mean_rgb(), w, h), blocks_var_of_mean(&out.film.stderr_rgb(), w, h)));
    }
    for i in 0..renders.len() {
        for j in i + 1..renders.len() {
            let (a, b) = (&renders[i], &renders[j]);
            let (z, worst) = max_block_z(&a.1, &a.2, &b.1, &b.2, |_| false);
            eprintln!("{:20} vs {:20} block max|z| {z:.2} (block {worst})", a.0.name(), b.0.name());
            assert!(z < 5.0, "{} vs {}: block max |z| = {z} at block {worst}", a.0.name(), b.0.name());
        }
    }
}

/// Our per-pixel error bars are honest, splatted or not: against Mitsuba's `direct`
/// reference (8192 spp, its own variance added), z = (img − ref)/√(se² + var_ref/8192) per
/// pixel (Y) must look standard normal: 95% of |z| below 1.96 and the median |z| at 0.674.
/// The bounds (coverage 0.93–0.965, median 0.62–0.73) allow for a t-like tail at 64 spp and
/// for pixels at the light's edge, whose samples are Bernoulli-like; an error bar 15% too
/// small or too large fails them. Splatting must also lower the per-pixel variance by at
/// least 2× (the effective sample count (∫w)²/∫w² is π for the Gaussian of σ = ½).
#[test]
fn render_pixel_error_bars_cover_the_reference() {
    let Some(dir) = montelux_testdata::shared("cornell-box") else { return };
    let scene = load_file(&dir.join("scene.xml"), &[]).unwrap();
    let world = World::new(&scene).unwrap();
    let (r, ..) = rgb_of(&dir.join("ref_direct.exr"));
    let (v, ..) = rgb_of(&dir.join("ref_direct_var.exr"));
    let y = |p: &[f32], i: usize| ztest::rgb_to_xyz(&p[3 * i..3 * i + 3])[1];
    let mut mean_var = Vec::new();
    for (k, recon) in [Reconstruction::Splat, Reconstruction::Sampled].into_iter().enumerate() {
        let mut o = RenderOptions::new(Method::direct(Strategy::Mis), 64);
        o.seed = 300 + k as u64;
        o.reconstruction = recon;
        let out = render(&world, &o, &mut |_| true).unwrap();
        let pixels = out.film.pixels();
        let (mut z, mut var) = (Vec::with_capacity(pixels.len()), 0.0);
        for (i, p) in pixels.iter().enumerate() {
            // the film's own luminance (Rec. 709 Y = XYZ's Y) and its standard error
            let se = p.std_error[3];
            let vref = y(&v, i).max(0.0) / 8192.0;
            let total = se * se + vref + (1e-3 * y(&r, i)).powi(2);
            if total > 0.0 && se > 0.0 {
                z.push(((p.mean[3] - y(&r, i)) / total.sqrt()).abs());
                var += se * se;
            }
        }
        z.sort_by(|a, b| a.total_cmp(b));
        let m = z.len() as f64;
        let inside = z.iter().filter(|&&x| x < 1.96).count() as f64 / m;
        let median = z[z.len() / 2];
        eprintln!("{}: {} pixels, |z| < 1.96 for {inside:.4}, median |z| {median:.4}, mean se² {:.3e}", recon.name(), z.len(), var / m);
        assert!((0.93..0.965).contains(&inside), "{}: coverage {inside}", recon.name());
        assert!((0.62..0.73).contains(&median), "{}: median |z| {median}", recon.name());
        mean_var.push(var / m);
    }
    let ratio = mean_var[1] / mean_var[0];
    eprintln!("per-pixel variance, sampled / splat: {ratio:.2}");
    assert!(ratio > 2.0, "splatting should lower per-pixel variance about π-fold, got {ratio}");
}
