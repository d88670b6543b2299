//! What a new user runs into first: negative numbers, time budgets, signals, bare meshes,
//! constants in a domain, the default scene of `convergence`.

use std::path::PathBuf;
use std::process::{Command, Stdio};

mod common;
use common::{files, montelux, stderr, stdout, BIN};

fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("front_door_cli", name)
}

#[test]
fn negative_numbers_get_montelux_s_own_error() {
    let dir = temp_dir("negative");
    for (args, flag, want) in [
        (vec!["render", "--spp", "-4"], "--spp", "must be a whole number ≥ 1, got -4"),
        (vec!["render", "--threads", "-2"], "--threads", "must be a whole number in 1..=1024, got -2"),
        (vec!["render", "--max-depth", "-3"], "--max-depth", "must be a whole number ≥ -1, got -3"),
        (vec!["integrate", "x", "-n", "-10"], "--n", "must be a whole number ≥ 1, got -10"),
        (vec!["integrate", "x", "--seed", "-1"], "--seed", "must be a whole number ≥ 0, got -1"),
        (vec!["convergence", "--spp", "1,-2"], "--spp", "must be a whole number ≥ 1, got -2"),
    ] {
        let o = montelux(&dir, &args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(flag) && err.contains(want), "{args:?}: {err}");
        assert!(!err.contains("use '--"), "{args:?}: clap's hint leaked: {err}");
    }
    assert!(files(&dir).is_empty());
}

#[test]
fn a_time_budget_without_spp_renders_until_it_is_spent() {
    let dir = temp_dir("time");
    let start = std::time::Instant::now();
    let o = montelux(&dir, &["render", "-D", "res=16", "-D", "spp=4", "--time", "1.5s", "-o", "t.exr"]);
    let took = start.elapsed().as_secs_f64();
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("time limit reached"), "{out}");
    // far more than the scene's 4 spp, and it took the budget
    let spp: f64 = out.split(" spp (min").next().unwrap().rsplit(' ').next().unwrap().parse().unwrap();
    assert!(spp > 4.0, "{out}");
    assert!(took >= 1.4, "stopped after {took} s: {out}");
    assert_eq!(files(&dir), ["t.exr", "t.png"]);
}

#[cfg(unix)]
#[test]
fn sigterm_and_sighup_write_the_partial_image() {
    for (signal, name) in [(libc_signal::TERM, "term"), (libc_signal::HUP, "hup")] {
        let dir = temp_dir(name);
        let child = Command::new(BIN)
            .args(["render", "-D", "res=16", "--spp", "100000000", "-o", "p.exr"])
            .current_dir(&dir)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // let the first passes run, then signal
        std::thread::sleep(std::time::Duration::from_millis(1500));
        let killed = Command::new("kill").args([&format!("-{signal}"), &child.id().to_string()]).status().unwrap();
        assert!(killed.success());
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(130), "{name}: {}", stderr(&o));
        assert!(stdout(&o).contains("cancelled"), "{name}: {}", stdout(&o));
        assert_eq!(files(&dir), ["p.exr", "p.png"], "{name}");
    }
}

#[cfg(unix)]
mod libc_signal {
    pub const TERM: &str = "TERM";
    pub const HUP: &str = "HUP";
}

#[test]
fn a_bare_mesh_renders_in_the_default_studio() {
    let dir = temp_dir("mesh");
    std::fs::write(dir.join("tetra.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n").unwrap();
    let ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    std::fs::write(dir.join("tri.ply"), ply).unwrap();
    for mesh in ["tetra.obj", "tri.ply"] {
        let o = montelux(&dir, &["render", mesh, "-D", "spp=2", "-D", "resx=24", "-D", "resy=16", "-q"]);
        assert!(o.status.success(), "{mesh}: {}", stderr(&o));
        assert!(stdout(&o).contains("24×16"), "{}", stdout(&o));
    }
    assert!(files(&dir).contains(&"tetra.png".to_string()) && files(&dir).contains(&"tri.exr".to_string()));
    let o = montelux(&dir, &["info", "tetra.obj"]);
    assert!(o.status.success() && stdout(&o).contains("triangles"), "{}", stderr(&o));
}

#[test]
fn domain_bounds_may_be_constants() {
    let dir = temp_dir("domain");
    let o = montelux(&dir, &["integrate", "sin(x)", "--domain", "0:PI", "-n", "20000", "-m", "sobol"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("[0, 3.14159265"), "{out}");
    let est: f64 = out.lines().find(|l| l.starts_with("estimate")).unwrap().split_whitespace().nth(1).unwrap().parse().unwrap();
    assert!((est - 2.0).abs() < 1e-3, "{out}");
    let o = montelux(&dir, &["integrate", "x", "--domain", "-PI/2:1e1"]);
    assert!(o.status.success() && stdout(&o).contains("[-1.5707963"), "{}", stderr(&o));
    let o = montelux(&dir, &["integrate", "x", "--domain", "0:y"]);
    assert!(!o.status.success() && stderr(&o).contains("not a constant"), "{}", stderr(&o));
}

#[test]
fn convergence_defaults_to_the_builtin_box() {
    let dir = temp_dir("convergence");
    let o = montelux(&dir, &["convergence", "-D", "res=12", "--spp", "1,2", "--threads", "1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("the built-in Cornell box"), "{}", stderr(&o));
    assert_eq!(files(&dir), ["conv-reference.exr", "conv.csv", "conv.png"]);
}

#[test]
fn every_output_is_checked_before_rendering() {
    let dir = temp_dir("outputs");
    std::fs::create_dir(dir.join("x.png")).unwrap();
    std::fs::write(dir.join("x.exr"), b"old").unwrap();
    let o = montelux(&dir, &["render", "-D", "res=8", "--spp", "2", "-o", "x.exr"]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("x.png") && err.contains("directory"), "{err}");
    assert!(!err.contains("rendering"), "refused after rendering: {err}");
    assert_eq!(std::fs::read(dir.join("x.exr")).unwrap(), b"old", "the old EXR must stay");
    assert_eq!(files(&dir), ["x.exr", "x.png"]);
}
