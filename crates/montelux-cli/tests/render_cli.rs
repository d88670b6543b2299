//! `montelux render` end to end: files written, channels, stop rules, refusals, determinism.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use montelux::image::{read_image, Image};

mod common;
use common::{files, montelux, stderr, stdout, BIN};

/// A fresh, empty directory for one test.
fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("render_cli", name)
}

fn channel(img: &Image, name: &str) -> Vec<f32> {
    let c = img.channel_index(name).unwrap_or_else(|| panic!("no channel {name} in {:?}", img.channels));
    (0..img.width * img.height).map(|i| img.data[i * img.channels.len() + c]).collect()
}

fn assert_ok(o: &Output) {
    assert!(o.status.success(), "montelux failed ({:?}):\nstdout: {}\nstderr: {}", o.status, stdout(o), stderr(o));
}

/// A refusal: exit status ≠ 0, a one-line error naming `what`, and no file written.
fn assert_refused(o: &Output, what: &[&str], dir: &Path, files_before: &[String]) {
    assert!(!o.status.success(), "montelux should have failed; stdout: {}", stdout(o));
    let err = stderr(o);
    for w in what {
        assert!(err.contains(w), "the error should name {w:?}:\n{err}");
    }
    assert_eq!(files(dir), files_before, "a refused run must write nothing");
}

#[test]
fn renders_the_builtin_box_to_exr_and_png() {
    let dir = temp_dir("builtin");
    let o = montelux(&dir, &["render", "-D", "res=32", "--spp", "4", "-o", "box.exr"]);
    assert_ok(&o);
    let out = stdout(&o);
    assert!(out.starts_with("wrote box.exr, box.png — 32×32, 4 spp (min 4), "), "{out}");
    assert!(out.contains("Msamples/s") && out.contains("mean relative std. error") && out.contains("samples per pixel reached"), "{out}");

    let exr = read_image(&dir.join("box.exr")).unwrap();
    assert_eq!((exr.width, exr.height), (32, 32));
    let mut names = exr.channels.clone();
    names.sort();
    assert_eq!(names, ["B", "G", "R", "spp", "stderr.B", "stderr.G", "stderr.R"]);
    assert!(channel(&exr, "spp").iter().all(|&n| n == 4.0));
    let (r, s) = (channel(&exr, "R"), channel(&exr, "stderr.R"));
    assert!(r.iter().all(|v| v.is_finite() && *v >= 0.0) && r.iter().any(|&v| v > 0.0));
    assert!(s.iter().all(|v| v.is_finite() && *v >= 0.0) && s.iter().any(|&v| v > 0.0));

    let png = read_image(&dir.join("box.png")).unwrap();
    assert_eq!((png.width, png.height, png.channels.clone()), (32, 32, vec!["R".to_string(), "G".into(), "B".into()]));
    assert_eq!(files(&dir), ["box.exr", "box.png"]);
}

#[test]
fn default_output_is_the_scene_stem_in_the_current_directory() {
    let dir = temp_dir("default_name");
    let o = montelux(&dir, &["render", "-D", "res=16", "--spp", "2", "--quiet"]);
    assert_ok(&o);
    assert!(stdout(&o).starts_with("wrote cornell-box.exr, cornell-box.png — 16×16, 2 spp"), "{}", stdout(&o));

    // a scene file: its stem names the output
    let xml = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../montelux/scenes/cornell-box.xml")).unwrap();
    std::fs::write(dir.join("my box.v2.xml"), xml).unwrap();
    let o = montelux(&dir, &["render", "my box.v2.xml", "-D", "res=16", "-D", "spp=3"]);
    assert_ok(&o);
    assert!(stdout(&o).starts_with("wrote my box.v2.exr, my box.v2.png — 16×16, 3 spp (min 3)"), "{}", stdout(&o));
    assert_eq!(files(&dir), ["cornell-box.exr", "cornell-box.png", "my box.v2.exr", "my box.v2.png", "my box.v2.xml"]);
}

#[test]
fn png_output_writes_the_exr_beside_it() {
    let dir = temp_dir("png_first");
    std::fs::create_dir(dir.join("out")).unwrap();
    let o = montelux(&dir, &["render", "-D", "res=16", "--spp", "2", "-o", "out/view.png"]);
    assert_ok(&o);
    assert_eq!(files(&dir.join("out")), ["view.exr", "view.png"]);
    assert_eq!(read_image(&dir.join("out/view.exr")).unwrap().channels.len(), 7);
}

#[test]
fn direct_strategies_and_target_error() {
    let dir = temp_dir("direct");
    let o = montelux(&dir, &["render", "-D", "res=16", "--spp", "2", "--strategy", "light", "-o", "light.exr"]);
    assert_ok(&o);
    assert!(stderr(&o).contains("direct (light)"), "{}", stderr(&o));

    let o = montelux(&dir, &["render", "-D", "res=16", "--integrator", "direct", "--target-error", "0.5", "--max-spp", "64", "--adaptive", "-o", "te.exr"]);
    assert_ok(&o);
    let out = stdout(&o);
    assert!(out.contains("within ±50%") && (out.contains("target error reached") || out.contains("max spp reached")), "{out}");
    let spp = channel(&read_image(&dir.join("te.exr")).unwrap(), "spp");
    assert!(spp.iter().all(|&n| (1.0..=64.0).contains(&n)), "{spp:?}");
}

#[test]
fn time_limit_stops_early_and_writes_the_image() {
    let dir = temp_dir("time");
    let t = std::time::Instant::now();
    let o = montelux(&dir, &["render", "-D", "res=32", "--spp", "1000000", "--time", "0.5s", "-o", "t.exr"]);
    assert_ok(&o);
    assert!(t.elapsed().as_secs_f64() < 20.0);
    assert!(stdout(&o).contains("time limit reached"), "{}", stdout(&o));
    let spp = channel(&read_image(&dir.join("t.exr")).unwrap(), "spp");
    assert!(spp[0] >= 1.0 && spp[0] < 1_000_000.0 && spp.iter().all(|&n| n == spp[0]), "the true, equal counts: {:?}", &spp[..4]);
    assert!(dir.join("t.png").exists());
}

#[test]
fn bad_time_is_refused_and_an_existing_output_is_untouched() {
    let dir = temp_dir("bad_time");
    std::fs::write(dir.join("keep.exr"), b"not an image").unwrap();
    let before = files(&dir);
    for bad in ["3x", "0", "-1s", "soon"] {
        let o = montelux(&dir, &["render", "-D", "res=16", "--spp", "2", "--time", bad, "-o", "keep.exr"]);
        assert_refused(&o, &["--time", bad], &dir, &before);
    }
    assert_eq!(std::fs::read(dir.join("keep.exr")).unwrap(), b"not an image");
}

#[test]
fn bad_arguments_are_refused_with_the_parameter_named() {
    let dir = temp_dir("bad_args");
    let before = files(&dir);
    let cases: &[(&[&str], &[&str])] = &[
        (&["--strategy", "sideways"], &["--strategy", "sideways", "hemisphere-uniform", "mis"]),
        (&["--integrator", "bdpt"], &["--integrator", "bdpt", "volpathmis"]),
        (&["--reconstruction", "blur"], &["--reconstruction", "blur", "splat or sampled"]),
        (&["--spp", "0"], &["--spp"]),
        (&["-D", "res"], &["-D res", "NAME=VALUE"]),
        (&["-D", "max_depth=deep"], &["max_depth", "deep"]),
        (&["-D", "spp=0"], &["sample_count"]),
        (&["--threads", "0"], &["--threads"]),
        (&["--sampler", "halton"], &["--sampler", "halton", "independent", "sobol"]),
        (&["--max-spp", "8"], &["--max-spp", "--target-error"]),
        (&["--adaptive"], &["--adaptive", "--target-error"]),
        (&["--target-error", "0.1", "--spp", "8"], &["--spp", "--target-error"]),
        (&["--target-error", "-1"], &["--target-error"]),
        (&["--target-error", "0.1", "--target-fraction", "1.5"], &["--target-fraction"]),
        (&["--integrator", "path", "--strategy", "bsdf"], &["--strategy"]),
        (&["--strategy", "bsdf", "--max-depth", "3"], &["--max-depth"]),
        (&["--integrator", "direct", "--rr-depth", "3"], &["--rr-depth"]),
        (&["-o", "out.jpg"], &["out.jpg", ".exr or .png"]),
        (&["-o", "no/such/dir/out.exr"], &["no/such/dir", "does not exist"]),
    ];
    for (args, named) in cases {
        let mut a = vec!["render", "-D", "res=8", "--spp", "1"];
        if args.iter().any(|s| s.contains("spp") || s.starts_with("--target")) {
            a.truncate(3);
        }
        a.extend_from_slice(args);
        let o = montelux(&dir, &a);
        assert_refused(&o, named, &dir, &before);
        assert_eq!(stderr(&o).trim().lines().filter(|l| l.starts_with("error")).count(), 1, "{a:?}: one error line:\n{}", stderr(&o));
    }
}

#[test]
fn missing_and_unsupported_scenes_are_refused() {
    let dir = temp_dir("bad_scene");
    let before = files(&dir);
    let o = montelux(&dir, &["render", "nope.xml"]);
    assert_refused(&o, &["nope.xml"], &dir, &before);

    let xml = r#"<scene version="3.0.0">
    <sensor type="perspective">
        <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film>
    </sensor>
    <emitter type="constant"/>
    <shape type="sphere"><bsdf type="roughplastic"><texture type="checkerboard" name="alpha"/></bsdf></shape>
</scene>"#;
    std::fs::write(dir.join("shiny.xml"), xml).unwrap();
    let before = files(&dir);
    let o = montelux(&dir, &["render", "shiny.xml", "--spp", "1"]);
    assert_refused(&o, &["shiny.xml", "roughplastic", "not supported"], &dir, &before);

    // an integrator we do not have: refused, unless another is asked for
    let xml = xml
        .replace(r#"<bsdf type="roughplastic"><texture type="checkerboard" name="alpha"/></bsdf>"#, r#"<bsdf type="diffuse"/>"#)
        .replace("<sensor", r#"<integrator type="stokes"/><sensor"#);
    std::fs::write(dir.join("particles.xml"), &xml).unwrap();
    let before = files(&dir);
    let o = montelux(&dir, &["render", "particles.xml", "--spp", "1"]);
    assert_refused(&o, &["particles.xml", "stokes", "--integrator path"], &dir, &before);
    let o = montelux(&dir, &["render", "particles.xml", "--spp", "2", "--integrator", "path"]);
    assert_ok(&o);
    assert!(stdout(&o).starts_with("wrote particles.exr, particles.png — 8×8, 2 spp"), "{}", stdout(&o));
    // the particle tracer, by the scene's <integrator> or by --integrator; the environment
    // light samples rays too (and is seen directly)
    let o = montelux(&dir, &["render", "particles.xml", "--spp", "2", "--integrator", "ptracer", "-o", "env.exr"]);
    assert_ok(&o);
    assert!(stdout(&o).starts_with("wrote env.exr, env.png — 8×8, 2 spp"), "{}", stdout(&o));
    let lit = xml
        .replace(r#"<integrator type="stokes"/>"#, r#"<integrator type="ptracer"/>"#)
        .replace(r#"<emitter type="constant"/>"#, r#"<emitter type="point"><point name="position" x="0" y="0" z="3"/></emitter>"#);
    std::fs::write(dir.join("light.xml"), lit).unwrap();
    let o = montelux(&dir, &["render", "light.xml", "--spp", "2"]);
    assert_ok(&o);
    assert!(stdout(&o).starts_with("wrote light.exr, light.png — 8×8, 2 spp"), "{}", stdout(&o));
    let o = montelux(&dir, &["render", "light.xml", "--integrator", "ptracer", "--adaptive", "--target-error", "0.1"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("ptracer"), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn same_seed_same_image_on_one_and_two_threads() {
    let dir = temp_dir("determinism");
    for (threads, name) in [("1", "a.exr"), ("2", "b.exr"), ("2", "c.exr")] {
        let o = montelux(&dir, &["render", "-D", "res=24", "--spp", "4", "--seed", "7", "--threads", threads, "-o", name]);
        assert_ok(&o);
    }
    let (a, b) = (read_image(&dir.join("a.exr")).unwrap(), read_image(&dir.join("b.exr")).unwrap());
    assert_eq!(a.channels, b.channels);
    assert!(a.data.iter().zip(&b.data).all(|(x, y)| x.to_bits() == y.to_bits()), "values differ between 1 and 2 threads");
    assert_eq!(std::fs::read(dir.join("a.exr")).unwrap(), std::fs::read(dir.join("b.exr")).unwrap());
    assert_eq!(std::fs::read(dir.join("b.exr")).unwrap(), std::fs::read(dir.join("c.exr")).unwrap());

    let o = montelux(&dir, &["render", "-D", "res=24", "--spp", "4", "--seed", "8", "-o", "d.exr"]);
    assert_ok(&o);
    assert_ne!(read_image(&dir.join("d.exr")).unwrap().data, a.data, "another seed, another image");

    // Sobol camera samples: deterministic across thread counts too; the scene's sampler
    // (independent) is the default.
    for (threads, name) in [("1", "s1.exr"), ("2", "s2.exr")] {
        assert_ok(&montelux(&dir, &["render", "-D", "res=24", "--spp", "4", "--seed", "7", "--sampler", "sobol", "--threads", threads, "-o", name]));
    }
    assert_eq!(std::fs::read(dir.join("s1.exr")).unwrap(), std::fs::read(dir.join("s2.exr")).unwrap());
    assert_ne!(read_image(&dir.join("s1.exr")).unwrap().data, a.data, "sobol differs from independent");
    assert_ok(&montelux(&dir, &["render", "-D", "res=24", "--spp", "4", "--seed", "7", "--sampler", "independent", "-o", "i.exr"]));
    assert_eq!(std::fs::read(dir.join("i.exr")).unwrap(), std::fs::read(dir.join("a.exr")).unwrap());
}

/// Both kernels on every ISA path this machine has (AVX-512 and AVX2 where detected, AVX2
/// forced by MONTELUX_NO_AVX512; the portable SSE2 / NEON copy forced by MONTELUX_NO_AVX2):
/// AVX-512 and AVX2 the same image bit for bit (the same lanes, the same IEEE operations);
/// the portable copy with the same seed the same image to rounding (the same f32
/// operations, vectorised differently), and with other seeds images that agree by a
/// per-pixel z-test on their own standard errors,
///   z = (a − b) / √(σ̂_a² + σ̂_b²),  at most 0.2 % of pixel-channels beyond |z| = 4
/// (6·10⁻⁵ of them would be, were the two the same estimator), and on the image mean.
#[test]
fn both_kernels_agree_across_isa_paths() {
    let dir = temp_dir("isa_paths");
    let render = |kernel: &str, isa: &str, seed: &str, name: &str| {
        let mut c = Command::new(BIN);
        c.args(["render", "-q", "-D", "res=48", "--spp", "64", "--kernel", kernel, "--seed", seed, "-o", name]).current_dir(&dir);
        match isa {
            "avx2" => c.env("MONTELUX_NO_AVX512", "1"),
            "portable" => c.env("MONTELUX_NO_AVX2", "1"),
            _ => &mut c,
        };
        let o = c.output().unwrap();
        assert_ok(&o);
        assert!(stdout(&o).contains(&format!("({kernel} kernel)")), "{}", stdout(&o));
        read_image(&dir.join(name)).unwrap()
    };
    for kernel in ["lanes", "scalar"] {
        let detected = render(kernel, "detected", "5", "detected.exr");
        let avx2 = render(kernel, "avx2", "5", "avx2.exr");
        assert!(detected.data == avx2.data, "{kernel}: AVX-512 and AVX2 differ");
        let portable = render(kernel, "portable", "5", "portable.exr");
        let other = render(kernel, "portable", "6", "other.exr");
        let (a, b, c) = (channel(&detected, "R"), channel(&portable, "R"), channel(&other, "R"));
        let close = a.iter().zip(&b).filter(|(x, y)| (**x - **y).abs() <= 1e-4 * (1.0 + y.abs())).count();
        assert!(close as f64 >= 0.99 * a.len() as f64, "{kernel}: same seed, only {close} of {} pixels agree", a.len());
        let (mut beyond, mut n, mut sum, mut var) = (0, 0, 0.0f64, 0.0f64);
        for ch in ["R", "G", "B"] {
            let (x, y) = (channel(&detected, ch), channel(&other, ch));
            let (sx, sy) = (channel(&detected, &format!("stderr.{ch}")), channel(&other, &format!("stderr.{ch}")));
            for i in 0..x.len() {
                let s2 = (sx[i] as f64).powi(2) + (sy[i] as f64).powi(2);
                sum += x[i] as f64 - y[i] as f64;
                var += s2;
                if s2 > 0.0 && ((x[i] - y[i]) as f64).abs() > 4.0 * s2.sqrt() {
                    beyond += 1;
                }
                n += 1;
            }
        }
        assert!(beyond as f64 <= 0.002 * n as f64, "{kernel}: {beyond} of {n} pixel-channels beyond |z| = 4 across ISA paths");
        // the splatting film correlates neighbours, so Σσ² understates the sum's variance: a loose bound
        assert!(sum.abs() < 6.0 * var.sqrt(), "{kernel}: image sums differ by {sum} (σ {})", var.sqrt());
        assert!(c.iter().zip(&a).any(|(x, y)| x != y), "{kernel}: another seed, another image");
    }
}

#[cfg(unix)]
#[test]
fn ctrl_c_stops_after_the_pass_and_writes_the_partial_image() {
    use std::io::{BufRead, BufReader};
    let dir = temp_dir("ctrl_c");
    let mut child = Command::new(BIN)
        .args(["render", "-D", "res=32", "--spp", "1000000", "-o", "partial.exr"])
        .current_dir(&dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // the "rendering …" line comes after the handler is installed, just before the first pass
    let mut err = BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    err.read_line(&mut line).unwrap();
    assert!(line.starts_with("rendering"), "{line}");
    std::thread::sleep(std::time::Duration::from_millis(300));
    let killed = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(killed.success());
    let o = child.wait_with_output().unwrap();
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut err, &mut rest).unwrap();
    assert_eq!(o.status.code(), Some(130), "stdout: {}\nstderr: {rest}", stdout(&o));
    assert!(stdout(&o).contains("cancelled"), "{}", stdout(&o));
    let spp = channel(&read_image(&dir.join("partial.exr")).unwrap(), "spp");
    assert!(spp[0] >= 1.0 && spp[0] < 1_000_000.0 && spp.iter().all(|&n| n == spp[0]), "{:?}", &spp[..4]);
    assert!(dir.join("partial.png").exists());
}

#[test]
fn top_level_help_lists_render() {
    let o = Command::new(BIN).arg("--help").output().unwrap();
    assert_ok(&o);
    assert!(stdout(&o).lines().any(|l| l.trim_start().starts_with("render ")), "{}", stdout(&o));
    let o = Command::new(BIN).args(["render", "--help"]).output().unwrap();
    assert_ok(&o);
    for flag in [
        "--spp",
        "--integrator",
        "--strategy",
        "--max-depth",
        "--rr-depth",
        "--seed",
        "--sampler",
        "--threads",
        "--target-error",
        "--target-fraction",
        "--max-spp",
        "--adaptive",
        "--reconstruction",
        "--time",
        "--output",
        "--quiet",
        "--denoise",
        "-D",
    ] {
        assert!(stdout(&o).contains(flag), "render --help lacks {flag}");
    }
}

#[test]
fn denoise_without_the_python_package_names_it_and_writes_nothing() {
    // the binary alone has no denoiser (it comes with `pip install montelux[denoise]`)
    let dir = temp_dir("denoise");
    let before = files(&dir);
    let o = montelux(&dir, &["render", "-q", "-D", "res=8", "--spp", "1", "--denoise", "-o", "d.exr"]);
    assert_refused(&o, &["--denoise", "montelux[denoise]"], &dir, &before);
    let o = montelux(&dir, &["render", "-q", "-D", "res=8", "--spp", "1", "--denoise", "--no-error-bars", "-o", "d.exr"]);
    assert_refused(&o, &["--denoise", "--no-error-bars"], &dir, &before);
}
