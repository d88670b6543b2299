//! Hostile inputs at the command line (issue 22): a scene load stopped by Ctrl-C, a
//! mistyped `-D`, a device named as a mesh.

use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{files, montelux, stderr, stdout, BIN};

fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("hostile_cli", name)
}

const CORNELL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../montelux/scenes/cornell-box.xml");

/// A flat scene of `n` spheres: loading 400 000 takes seconds.
fn write_flat_scene(path: &std::path::Path, n: usize) {
    let mut s = String::with_capacity(n * 110);
    s.push_str("<scene version=\"3.0.0\">\n");
    for i in 0..n {
        s += &format!("  <shape type=\"sphere\"><float name=\"radius\" value=\"0.1\"/><point name=\"center\" x=\"{}\" y=\"{}\" z=\"0\"/><bsdf type=\"diffuse\"/></shape>\n", i % 1000, i / 1000);
    }
    s.push_str("</scene>\n");
    std::fs::write(path, s).unwrap();
}

/// The Ctrl-C handler was installed before loading but the loader never looked at it: a
/// SIGINT during the load now stops it with an "interrupted" error and exit status 130,
/// for `render` and `info`, long before the load would have finished, writing nothing.
#[cfg(unix)]
#[test]
fn ctrl_c_stops_a_scene_load() {
    let dir = temp_dir("interrupt");
    write_flat_scene(&dir.join("big.xml"), 400_000);
    // how long the whole load takes here
    let t = Instant::now();
    let o = montelux(&dir, &["info", "big.xml"]);
    let full = t.elapsed();
    assert!(o.status.success(), "{}", stderr(&o));
    for command in ["info", "render"] {
        let child = Command::new(BIN).args([command, "big.xml"]).current_dir(&dir).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
        std::thread::sleep(Duration::from_millis(300));
        let sent = Instant::now();
        assert!(Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap().success());
        let o = child.wait_with_output().unwrap();
        let took = sent.elapsed();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(130), "{command}: {err}");
        assert!(err.contains("stopping the scene load") && err.contains("big.xml") && err.contains("interrupted: loading stopped"), "{command}: {err}");
        assert!(took < full / 2 + Duration::from_millis(300), "{command}: stopped {took:?} after the signal; the whole load takes {full:?}");
        assert!(stdout(&o).is_empty(), "{command}: {}", stdout(&o));
    }
    assert_eq!(files(&dir), ["big.xml"]);
}

/// `-D resx=96` on a scene that declares `res` rendered at the scene's size without a word.
#[test]
fn a_mistyped_define_is_an_error() {
    let dir = temp_dir("define");
    for args in [vec!["render", CORNELL, "-D", "resx=96", "--spp", "1"], vec!["info", CORNELL, "-D", "resx=96"], vec!["render", "-D", "resx=96", "--spp", "1"]]
    {
        let o = montelux(&dir, &args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("unused parameter $resx=\"96\"") && err.contains("spp, res, max_depth"), "{args:?}: {err}");
    }
    assert!(files(&dir).is_empty());
    let o = montelux(&dir, &["info", CORNELL, "-D", "res=96"]);
    assert!(o.status.success() && stdout(&o).contains("96×96"), "{}", stderr(&o));
}

/// `/dev/zero` named as a mesh was read until memory ran out.
#[cfg(unix)]
#[test]
fn a_device_named_as_a_mesh_is_refused_at_once() {
    let dir = temp_dir("device");
    std::os::unix::fs::symlink("/dev/zero", dir.join("zero.ply")).unwrap();
    let t = Instant::now();
    let o = montelux(&dir, &["info", "zero.ply"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("zero.ply") && err.contains("a character device"), "{err}");
    assert!(t.elapsed() < Duration::from_secs(10), "{:?}", t.elapsed());
}

/// `montelux info scene.xml | head -1` used to panic ("failed printing to stdout: Broken
/// pipe") with a backtrace: a report to a reader that has gone away now ends quietly with
/// status 141, as a Unix tool ended by SIGPIPE does. The reader here is closed before the
/// command writes anything, so the first line already meets the closed pipe.
#[cfg(unix)]
#[test]
fn a_closed_stdout_ends_quietly() {
    let dir = temp_dir("closed_stdout");
    for args in [vec!["info", CORNELL], vec!["demo"]] {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let o = Command::new(BIN).args(&args).current_dir(&dir).stdout(writer).stderr(Stdio::piped()).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(141), "{args:?}: {err}");
        assert!(!err.contains("panicked") && err.trim().is_empty(), "{args:?}: {err}");
    }
}
