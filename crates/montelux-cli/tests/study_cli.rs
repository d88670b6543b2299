//! `montelux compare` and `montelux convergence scene.xml` end to end: files written, their
//! contents, and refusals that name what is wrong and write nothing.

use std::path::{Path, PathBuf};
use std::process::Output;

use montelux::image::read_image;

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../montelux/scenes/cornell-box.xml");

mod common;
use common::{files, montelux, stderr, stdout};

/// A fresh, empty directory for one test.
fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("study_cli", name)
}

fn assert_ok(o: &Output) {
    assert!(o.status.success(), "montelux failed ({:?}):\nstdout: {}\nstderr: {}", o.status, stdout(o), stderr(o));
}

/// A refusal: exit status ≠ 0, an error naming each of `what`, and no file written.
fn assert_refused(o: &Output, what: &[&str], dir: &Path) {
    assert!(!o.status.success(), "montelux should have failed; stdout: {}", stdout(o));
    let err = stderr(o);
    for w in what {
        assert!(err.contains(w), "the error should name {w:?}:\n{err}");
    }
    assert_eq!(files(dir), Vec::<String>::new(), "a refused run must write nothing");
}

#[test]
fn compare_writes_the_image_and_the_tables() {
    let dir = temp_dir("compare");
    let o = montelux(&dir, &["compare", "-D", "res=16", "--spp", "8", "--seed", "3", "--threads", "2", "-o", "cmp.png"]);
    assert_ok(&o);
    assert_eq!(files(&dir), ["cmp.csv", "cmp.md", "cmp.png"]);
    let out = stdout(&o);
    for s in ["hemisphere-uniform", "hemisphere-cosine", "light", "mis"] {
        assert!(out.contains(&format!("| {s} ")), "table row for {s}:\n{out}");
    }
    let csv = std::fs::read_to_string(dir.join("cmp.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 5, "{csv}");
    assert!(lines[0].starts_with("strategy,spp,seconds,"));
    for l in &lines[1..] {
        let cells: Vec<&str> = l.split(',').collect();
        assert_eq!(cells.len(), 14, "{l}");
        for c in &cells[1..] {
            let v: f64 = c.parse().unwrap_or_else(|_| panic!("{c} in {l}"));
            assert!(v.is_finite() && v > 0.0, "{c} in {l}");
        }
    }
    let md = std::fs::read_to_string(dir.join("cmp.md")).unwrap();
    assert!(md.contains("|:---") && md.contains("| light "), "{md}");
    let img = read_image(&dir.join("cmp.png")).unwrap();
    // four 16-pixel renders enlarged to 128, 4-pixel gaps
    assert_eq!(img.width, 4 * 128 + 5 * 4);
}

#[test]
fn compare_refuses_an_unknown_strategy_by_name() {
    let dir = temp_dir("compare-bad");
    let o = montelux(&dir, &["compare", "-D", "res=16", "--strategies", "light,hemisphere-uniformm"]);
    assert_refused(&o, &["hemisphere-uniformm", "expected one of"], &dir);
    let o = montelux(&dir, &["compare", "-D", "res=16", "-o", "out.jpg"]);
    assert_refused(&o, &["out.jpg", ".png"], &dir);
    let o = montelux(&dir, &["compare", "-D", "res=16", "--spp", "1"]);
    assert_refused(&o, &["--spp"], &dir);
}

#[test]
fn scene_convergence_writes_the_plot_the_csv_and_the_reference() {
    let dir = temp_dir("convergence");
    let o = montelux(&dir, &["convergence", SCENE, "-D", "res=16", "--spp", "2,4,8,16", "--strategy", "light", "--threads", "2"]);
    assert_ok(&o);
    assert_eq!(files(&dir), ["conv-reference.exr", "conv.csv", "conv.png"]);
    let out = stdout(&o);
    assert!(out.contains("slope of RMSE vs spp") && out.contains("slope of RMSE vs time"), "{out}");
    assert!(out.contains("rendered here") && out.contains("256 spp"), "{out}");
    let csv = std::fs::read_to_string(dir.join("conv.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "spp,seconds,rmse");
    assert_eq!(lines.len(), 5);
    let spp: Vec<&str> = lines[1..].iter().map(|l| l.split(',').next().unwrap()).collect();
    assert_eq!(spp, ["2", "4", "8", "16"]);
    let plot = read_image(&dir.join("conv.png")).unwrap();
    assert_eq!((plot.width, plot.height), (1200, 450));
    let reference = read_image(&dir.join("conv-reference.exr")).unwrap();
    assert_eq!((reference.width, reference.height), (16, 16));

    // again against the saved reference: no new reference, and it says so
    let o =
        montelux(&dir, &["convergence", SCENE, "-D", "res=16", "--spp", "2,8", "--strategy", "light", "--reference", "conv-reference.exr", "-o", "again.png"]);
    assert_ok(&o);
    assert!(stdout(&o).contains("reference: given"), "{}", stdout(&o));
    assert!(dir.join("again.png").exists() && dir.join("again.csv").exists() && !dir.join("again-reference.exr").exists());

    // a reference of another size
    let o = montelux(&dir, &["convergence", SCENE, "-D", "res=8", "--spp", "2", "--reference", "conv-reference.exr", "-o", "small.png"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("16×16") && stderr(&o).contains("8×8"), "{}", stderr(&o));
    assert!(!dir.join("small.png").exists());
}

#[test]
fn scene_convergence_refusals_and_the_integrand_form() {
    let dir = temp_dir("convergence-bad");
    let o = montelux(&dir, &["convergence", SCENE, "-D", "res=16", "--strategy", "lights"]);
    assert_refused(&o, &["lights", "expected one of"], &dir);
    let o = montelux(&dir, &["convergence", SCENE, "-D", "res=16", "--integrator", "path", "--strategy", "light"]);
    assert_refused(&o, &["--strategy light", "--integrator path"], &dir);
    let o = montelux(&dir, &["convergence", SCENE, "--exact", "1"]);
    assert_refused(&o, &["--exact"], &dir);
    let o = montelux(&dir, &["convergence", "missing.xml", "-D", "res=16"]);
    assert_refused(&o, &["missing.xml"], &dir);
    // the integrand form as before, and scene flags refused there
    let o = montelux(&dir, &["convergence", "x^2", "--exact", "0.3333333333333333", "--ns", "64,256,1024", "--seeds", "8"]);
    assert_ok(&o);
    assert!(stdout(&o).contains("log–log slope of RMSE vs N"), "{}", stdout(&o));
    let o = montelux(&dir, &["convergence", "x^2", "--exact", "0.3333333333333333", "--spp", "4"]);
    assert_refused(&o, &["--spp", "scene"], &dir);
    let o = montelux(&dir, &["convergence", "x^2"]);
    assert_refused(&o, &["--exact"], &dir);
}
