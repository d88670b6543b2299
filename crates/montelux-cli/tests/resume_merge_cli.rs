//! `montelux render --resume` and `montelux merge`: a resumed render is the render that had
//! gone on; merged renders are one render of all their samples; what cannot be combined is
//! refused with the file and the reason, and writes nothing.

use std::path::PathBuf;

use montelux::image::{read_image, Image};

mod common;
use common::{files, montelux, stderr, stdout};

fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("resume_merge_cli", name)
}

fn channel(img: &Image, name: &str) -> Vec<f32> {
    let c = img.channel_index(name).unwrap_or_else(|| panic!("no channel {name} in {:?}", img.channels));
    (0..img.width * img.height).map(|i| img.data[i * img.channels.len() + c]).collect()
}

fn ok(dir: &std::path::Path, args: &[&str]) {
    let o = montelux(dir, args);
    assert!(o.status.success(), "montelux {args:?} failed:\nstdout: {}\nstderr: {}", stdout(&o), stderr(&o));
}

#[test]
fn a_resumed_render_is_the_uninterrupted_render() {
    // 128²: the fold points fall every 16 samples, so a stop at 16 is one of them
    let dir = temp_dir("resume");
    ok(&dir, &["render", "-q", "-D", "res=128", "--integrator", "direct", "--spp", "32", "--seed", "3", "-o", "whole.exr"]);
    ok(&dir, &["render", "-q", "-D", "res=128", "--integrator", "direct", "--spp", "16", "--seed", "3", "-o", "half.exr"]);
    ok(&dir, &["render", "-q", "-D", "res=128", "--integrator", "direct", "--spp", "32", "--resume", "half.exr", "-o", "resumed.exr"]);
    let (whole, resumed) = (read_image(&dir.join("whole.exr")).unwrap(), read_image(&dir.join("resumed.exr")).unwrap());
    for c in ["R", "G", "B", "stderr.R", "spp"] {
        assert!(channel(&whole, c) == channel(&resumed, c), "channel {c} differs");
    }
    // another seed, another scene, fewer samples: refused, nothing written
    let before = files(&dir);
    for (args, what) in [
        (vec!["--spp", "32", "--seed", "4"], "seed 3"),
        (vec!["--spp", "8"], "already has 16"),
        (vec!["--spp", "32", "-D", "max_depth=3"], "another scene"),
        (vec!["--spp", "32", "--sampler", "sobol"], "other settings"),
    ] {
        let mut all = vec!["render", "-q", "-D", "res=128", "--integrator", "direct", "--resume", "half.exr", "-o", "x.exr"];
        all.extend(args);
        let o = montelux(&dir, &all);
        assert!(!o.status.success(), "{all:?} should be refused");
        assert!(stderr(&o).contains(what), "{all:?}: the error should say {what:?}:\n{}", stderr(&o));
        assert_eq!(files(&dir), before);
    }
}

#[test]
fn merged_renders_hold_all_their_samples() {
    let dir = temp_dir("merge");
    for seed in ["1", "2", "3"] {
        ok(&dir, &["render", "-q", "-D", "res=32", "--spp", "8", "--seed", seed, "-o", &format!("s{seed}.exr")]);
    }
    ok(&dir, &["merge", "s1.exr", "s2.exr", "-o", "m12.exr"]);
    ok(&dir, &["merge", "m12.exr", "s3.exr", "-o", "m123.exr"]);
    ok(&dir, &["merge", "s3.exr", "s2.exr", "s1.exr", "-o", "m321.exr"]);
    let m = read_image(&dir.join("m123.exr")).unwrap();
    assert!(channel(&m, "spp").iter().all(|&n| n == 24.0));
    let other = read_image(&dir.join("m321.exr")).unwrap();
    for (a, b) in channel(&m, "R").iter().zip(channel(&other, "R")) {
        assert!((a - b).abs() <= 1e-6 * b.abs().max(1e-6), "the order of a merge changes only rounding: {a} vs {b}");
    }
    // the merged error is that of one render of 24 spp (mean variance over the pixels), and
    // the two agree within their errors (z-scores of mean 0 and spread 1)
    ok(&dir, &["render", "-q", "-D", "res=32", "--spp", "24", "--seed", "9", "-o", "s24.exr"]);
    let one = read_image(&dir.join("s24.exr")).unwrap();
    let mean_var = |img: &Image| {
        let e = channel(img, "stderr.G");
        e.iter().filter(|v| v.is_finite()).map(|v| (v * v) as f64).sum::<f64>() / e.len() as f64
    };
    let ratio = mean_var(&m) / mean_var(&one);
    assert!((0.85..1.15).contains(&ratio), "merged / 24-spp variance {ratio}");
    let z: Vec<f64> = channel(&m, "G")
        .iter()
        .zip(channel(&one, "G"))
        .zip(channel(&m, "stderr.G").iter().zip(channel(&one, "stderr.G")))
        .map(|((a, b), (ea, eb))| ((a - b) / (ea * ea + eb * eb).sqrt()) as f64)
        .filter(|z| z.is_finite())
        .collect();
    let mean = z.iter().sum::<f64>() / z.len() as f64;
    let spread = (z.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / z.len() as f64).sqrt();
    assert!(mean.abs() < 0.15 && (0.85..1.15).contains(&spread), "z-scores: mean {mean}, spread {spread}");
    let before = files(&dir);
    for (inputs, what) in [(vec!["s1.exr", "s1.exr"], "count twice"), (vec!["m12.exr", "s2.exr"], "count twice")] {
        let mut all = vec!["merge"];
        all.extend(inputs);
        all.extend(["-o", "bad.exr"]);
        let o = montelux(&dir, &all);
        assert!(!o.status.success() && stderr(&o).contains(what), "{all:?}: {}", stderr(&o));
        assert_eq!(files(&dir), before);
    }
    ok(&dir, &["render", "-q", "-D", "res=16", "--spp", "8", "-o", "small.exr"]);
    let before = files(&dir);
    let o = montelux(&dir, &["merge", "s1.exr", "small.exr", "-o", "bad.exr"]);
    assert!(!o.status.success() && stderr(&o).contains("different scenes"), "{}", stderr(&o));
    // an EXR montelux did not render
    let o = montelux(&dir, &["merge", "s1.exr", "s1.png", "-o", "bad.exr"]);
    assert!(!o.status.success() && stderr(&o).contains("s1.png"), "{}", stderr(&o));
    assert_eq!(files(&dir), before);
}
