//! Hostile inputs of issue 22, one regression test a failure: loading time linear in the
//! number of elements, include "diamonds", unbounded reads (devices, lying headers, zlib
//! bombs — memory checked in a child process under RLIMIT_AS), messages that echo a file's
//! contents, values that used to be accepted or misreported (huge radii, non-positive IORs),
//! parameters the scene does not use, and interrupting a load.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use super::mitsuba_xml::{load_string, load_string_with};
use crate::scene::load_options::{Interrupt, LoadOptions, POLL_EVERY};
use crate::scene::meshes::{obj, ply, serialized};
use crate::scene::studio::studio_for_mesh;
use crate::scene::{load_file, load_file_with};

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("montelux-hostile-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn p(k: &str, v: &str) -> (String, String) {
    (k.to_string(), v.to_string())
}

/// A scene of `n` spheres, one element a line.
fn flat_scene(n: usize) -> String {
    let mut s = String::from("<scene version=\"3.0.0\">\n");
    for i in 0..n {
        s += &format!(
            "  <shape type=\"sphere\"><float name=\"radius\" value=\"0.{}\"/><point name=\"center\" x=\"{}\" y=\"{}\" z=\"0\"/><bsdf type=\"diffuse\"/></shape>\n",
            1 + i % 4,
            i % 97,
            i / 97
        );
    }
    s + "</scene>\n"
}

fn load_seconds(xml: &str) -> f64 {
    let t = Instant::now();
    let s = load_string(xml, Path::new("."), &[]).unwrap();
    assert!(!s.shapes.is_empty());
    t.elapsed().as_secs_f64()
}

/// Loading time is linear in the number of elements: line numbers came from rescanning the
/// document for every element, duplicate properties from a linear search (50 000 spheres took
/// minutes).
#[test]
fn flat_scenes_load_in_linear_time() {
    let (small, big) = (2_000, 40_000);
    let best = |xml: &str, n: usize| (0..n).map(|_| load_seconds(xml)).fold(f64::INFINITY, f64::min);
    let t_small = best(&flat_scene(small), 3);
    let t_big = best(&flat_scene(big), 2);
    // linear: about 20× (quadratic: 400×); the margin absorbs cache effects and a busy machine
    assert!(t_big < 150.0 * t_small.max(1e-3), "{small} spheres: {t_small:.3} s, {big}: {t_big:.3} s");
    assert!(t_big < 20.0, "{big} spheres took {t_big:.1} s");
    // line numbers are still right, far into the file
    let mut xml = flat_scene(big);
    xml = xml.replace("</scene>", "  <shape type=\"sphere\"><float name=\"radius\" value=\"0\"/></shape>\n</scene>");
    let e = load_string(&xml, Path::new("."), &[]).unwrap_err();
    assert_eq!(e.line, Some(big + 2), "{e}");
}

/// 30 files each including the next one twice (no cycle): 2³⁰ documents. Refused after
/// 10 000, naming the file and line of the include.
#[test]
fn include_diamonds_are_refused() {
    let d = temp_dir("diamond");
    let levels = 30;
    for k in 0..levels {
        let body = if k + 1 < levels {
            format!("<scene version=\"3.0.0\">\n  <include filename=\"l{}.xml\"/>\n  <include filename=\"l{}.xml\"/>\n</scene>\n", k + 1, k + 1)
        } else {
            "<scene version=\"3.0.0\">\n  <bsdf type=\"diffuse\"/>\n</scene>\n".to_string()
        };
        std::fs::write(d.join(format!("l{k}.xml")), body).unwrap();
    }
    let t = Instant::now();
    let e = load_file(&d.join("l0.xml"), &[]).unwrap_err();
    assert!(t.elapsed().as_secs_f64() < 30.0, "took {:?}", t.elapsed());
    assert!(e.message.contains("more than 10000 documents"), "{e}");
    assert!(e.file.as_ref().unwrap().file_name().unwrap().to_str().unwrap().starts_with('l') && matches!(e.line, Some(2 | 3)), "{e}");
    // a small diamond still loads (each include is its own copy)
    let e = load_file(&d.join("l25.xml"), &[]).unwrap();
    assert_eq!(e.bsdfs.len(), 16);
    let _ = std::fs::remove_dir_all(&d);
}

// ------------------------------------------------------------------------------ memory

/// Run `body` in a child process — this test binary, running only `test` — whose address
/// space may grow `extra_mib` above its size when `body` starts (RLIMIT_AS): an allocation
/// beyond that aborts the child, and the test fails.
#[cfg(target_os = "linux")]
fn with_memory_limit(test: &str, extra_mib: u64, body: impl FnOnce()) {
    const CHILD: &str = "MONTELUX_TEST_RLIMIT_CHILD";
    if std::env::var_os(CHILD).is_some() {
        let status = std::fs::read_to_string("/proc/self/status").unwrap();
        let vm_kib: u64 = status.lines().find_map(|l| l.strip_prefix("VmSize:")).and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok()).unwrap();
        let limit = (vm_kib << 10) + (extra_mib << 20);
        let r = libc::rlimit { rlim_cur: limit as libc::rlim_t, rlim_max: limit as libc::rlim_t };
        // SAFETY: setrlimit with a valid struct.
        assert_eq!(unsafe { libc::setrlimit(libc::RLIMIT_AS, &r) }, 0);
        body();
        return;
    }
    let exe = std::env::current_exe().unwrap();
    let out = std::process::Command::new(exe).args([test, "--exact", "--nocapture", "--test-threads=1"]).env(CHILD, "1").output().unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{test} under a {extra_mib} MiB address-space limit: {:?}\n{text}", out.status);
    assert!(text.contains("1 passed"), "the child ran no test: {text}");
}

/// `/dev/zero` read as a PLY and `/dev/urandom` as an OBJ were read until memory ran out.
#[cfg(target_os = "linux")]
#[test]
fn devices_are_not_read_as_meshes() {
    with_memory_limit("scene::load::hostile_tests::devices_are_not_read_as_meshes", 256, || {
        let d = temp_dir("devices");
        for (name, dev) in [("zero.ply", "/dev/zero"), ("random.obj", "/dev/urandom"), ("zero.serialized", "/dev/zero"), ("zero.xml", "/dev/zero")] {
            let link = d.join(name);
            std::os::unix::fs::symlink(dev, &link).unwrap();
            let e = load_file(&link, &[]).unwrap_err();
            assert!(e.message.contains("a character device") && e.file.as_deref() == Some(link.as_path()), "{name}: {e}");
        }
        let e = ply::read_ply(Path::new("/dev/zero")).unwrap_err();
        assert!(e.message.contains("only regular files are read"), "{e}");
        let e = obj::read_obj(&d).unwrap_err();
        assert!(e.message.contains("a folder"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    });
}

/// A PLY header must end within 64 KiB, and the counts it declares must fit in the file
/// before anything is allocated for them.
#[cfg(target_os = "linux")]
#[test]
fn lying_ply_headers_allocate_nothing() {
    with_memory_limit("scene::load::hostile_tests::lying_ply_headers_allocate_nothing", 128, || {
        let mut endless = b"ply\nformat ascii 1.0\n".to_vec();
        endless.extend(std::iter::repeat_n(b'c', 1 << 20));
        let e = ply::parse_ply(&endless, Path::new("a.ply")).unwrap_err();
        assert!(e.message.contains("no end_header line in the first 64 KiB"), "{e}");
        let mut comments = b"ply\nformat ascii 1.0\n".to_vec();
        for _ in 0..10_000 {
            comments.extend(b"comment padding padding\n");
        }
        let e = ply::parse_ply(&comments, Path::new("b.ply")).unwrap_err();
        assert!(e.message.contains("64 KiB") && e.line == Some(2732), "{e}");
        for format in ["binary_little_endian", "ascii"] {
            let header = format!("ply\nformat {format} 1.0\nelement vertex 2000000000\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n");
            let mut bytes = header.into_bytes();
            bytes.extend([0u8; 4096]);
            let e = ply::parse_ply(&bytes, Path::new("c.ply")).unwrap_err();
            assert!(e.message.contains("declares 2000000000 \"vertex\" records"), "{format}: {e}");
        }
    });
}

/// A `.serialized` mesh: version 4, single precision, one mesh whose header declares
/// `vertices` and `triangles` and whose stream holds `payload` zero bytes after it.
fn serialized_with_zeros(vertices: u64, triangles: u64, payload: usize) -> Vec<u8> {
    use flate2::{write::ZlibEncoder, Compression};
    use std::io::Write;
    let mut enc = ZlibEncoder::new(Vec::new(), Compression::best());
    enc.write_all(&0x1000u32.to_le_bytes()).unwrap();
    enc.write_all(b"bomb\0").unwrap();
    enc.write_all(&vertices.to_le_bytes()).unwrap();
    enc.write_all(&triangles.to_le_bytes()).unwrap();
    let zeros = vec![0u8; 1 << 20];
    let mut left = payload;
    while left > 0 {
        let n = left.min(zeros.len());
        enc.write_all(&zeros[..n]).unwrap();
        left -= n;
    }
    let mut file = vec![0x1c, 0x04, 4, 0];
    file.extend(enc.finish().unwrap());
    file.extend(0u64.to_le_bytes());
    file.extend(1u32.to_le_bytes());
    file
}

/// An 8 MB `.serialized` zlib bomb drove the RSS to 4 GB: the size a header declares is
/// checked against the compressed stream before inflating, and a stream holding more than
/// its header declares is an error.
#[cfg(target_os = "linux")]
#[test]
fn serialized_zlib_bombs_are_refused_in_bounded_memory() {
    with_memory_limit("scene::load::hostile_tests::serialized_zlib_bombs_are_refused_in_bounded_memory", 160, || {
        // 512 MiB of zeros (about 0.5 MB compressed) under a header that declares them all
        let inflated = 512usize << 20;
        let v = (inflated / 16) as u64;
        let bomb = serialized_with_zeros(v, v / 3, inflated);
        assert!(bomb.len() < 1 << 20, "{}", bomb.len());
        let d = temp_dir("bomb");
        let path = d.join("bomb.serialized");
        std::fs::write(&path, &bomb).unwrap();
        let e = serialized::read_serialized(&path, 0).unwrap_err();
        assert!(e.message.contains("more than 64 times") && e.file.as_deref() == Some(path.as_path()), "{e}");
        assert_eq!(e.element.as_deref(), Some("mesh 0 (\"bomb\")"), "{e}");
        // a small declared mesh (one triangle) whose stream inflates to 512 MiB more
        let bomb = serialized_with_zeros(3, 1, inflated);
        let e = serialized::parse_serialized(&bomb, 0, Path::new("b.serialized")).unwrap_err();
        assert!(e.message.contains("holds more than the 48 bytes its header declares"), "{e}");
        // the exact size still loads (a degenerate but valid triangle of zeros)
        let exact = serialized_with_zeros(3, 1, 48);
        assert_eq!(serialized::parse_serialized(&exact, 0, Path::new("c.serialized")).unwrap().indices.len(), 1);
        let _ = std::fs::remove_dir_all(&d);
    });
}

// ------------------------------------------------------------------------------ messages

/// A file read as the wrong type echoed its lines in the error ("… is not a number"): an
/// excerpt of at most 32 characters, escaped, is quoted instead.
#[test]
fn errors_quote_short_escaped_excerpts() {
    let secret = "v root:x:0:0:root:/root:/bin/bash:SECRET-TOKEN-abcdefghijklmnopqrstuvwxyz\n";
    let e = obj::parse_obj(secret, Path::new("passwd.obj")).unwrap_err().to_string();
    assert!(e.contains("\"root:x:0:0:root:/root:/bin/bash:…\" is not a number") && !e.contains("SECRET"), "{e}");
    let e = obj::parse_obj("f 1/\u{1b}[31mred 2 3\n", Path::new("esc.obj")).unwrap_err().to_string();
    assert!(e.contains("\\u{1b}") && !e.contains('\u{1b}'), "{e}");
    let mut ply_text = b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n".to_vec();
    ply_text.extend(b"0 0 nobody:*:65534:65534:nobody:/nonexistent:/usr/sbin/nologin\n");
    let e = ply::parse_ply(&ply_text, Path::new("p.ply")).unwrap_err().to_string();
    assert!(e.contains("\"nobody:*:65534:65534:nobody:/non…\"") && !e.contains("nologin"), "{e}");
    let e =
        ply::parse_ply(b"ply\nformat ascii 1.0\nbogus-keyword-that-goes-on-and-on-and-on-forever\nend_header\n", Path::new("q.ply")).unwrap_err().to_string();
    assert!(e.contains("\"bogus-keyword-that-goes-on-and-o…\"") && !e.contains("forever"), "{e}");
    let xml = r#"<scene version="3.0.0"><shape type="sphere"><float name="radius" value="daemon:x:1:1:daemon:/usr/sbin:/usr/sbin/nologin"/></shape></scene>"#;
    let e = load_string(xml, Path::new("."), &[]).unwrap_err().to_string();
    assert!(e.contains("<string>:1") && !e.contains("nologin"), "{e}");
    // a spectrum file that is not one
    let d = temp_dir("spectrum");
    std::fs::write(d.join("s.spd"), "root:x:0:0:root:/root:/bin/bash-and-more-of-it\n").unwrap();
    let xml = r#"<scene version="3.0.0"><bsdf type="diffuse"><spectrum name="reflectance" filename="s.spd"/></bsdf></scene>"#;
    let e = load_string(xml, &d, &[]).unwrap_err().to_string();
    assert!(!e.contains("more-of-it"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}

/// Radius 1e30 said "radius must be non-zero" (the scale transform's determinant overflowed).
#[test]
fn sphere_radius_errors_say_what_is_wrong() {
    let sphere = |r: &str| {
        load_string(&format!("<scene version=\"3.0.0\">\n<shape type=\"sphere\">\n<float name=\"radius\" value=\"{r}\"/></shape></scene>"), Path::new("."), &[])
    };
    for r in ["1e30", "1e20", "-1e30", "1e300"] {
        let e = sphere(r).unwrap_err();
        assert!(e.message.contains("too large") && e.line == Some(3), "{r}: {e}");
    }
    for r in ["1e-30", "1e-200"] {
        let e = sphere(r).unwrap_err();
        assert!(e.message.contains("too small"), "{r}: {e}");
    }
    assert!(sphere("0").unwrap_err().message.contains("must be non-zero"));
    // large, small and negative radii that fit are fine; the radius is kept as given
    for (r, want) in [("1e15", 1e15f32), ("1e-12", 1e-12), ("2.5", 2.5), ("-2", 2.0)] {
        let s = sphere(r).unwrap();
        let crate::geometry::Shape::Sphere(sp) = &s.shapes[0].shape else { panic!("not a sphere") };
        assert_eq!(sp.radius, want, "{r}");
    }
}

/// A dielectric of int_ior or ext_ior ≤ 0 was accepted and rendered invisible.
#[test]
fn non_positive_iors_are_refused() {
    for plugin in ["dielectric", "roughdielectric", "thindielectric", "plastic", "roughplastic"] {
        for (name, value) in [("int_ior", "-1.5"), ("ext_ior", "0"), ("int_ior", "1e39")] {
            let xml = format!("<scene version=\"3.0.0\">\n<bsdf type=\"{plugin}\">\n<float name=\"{name}\" value=\"{value}\"/></bsdf></scene>");
            let e = load_string(&xml, Path::new("."), &[]).unwrap_err();
            let text = e.to_string();
            assert!(text.starts_with("<string>:3:") && text.contains(name) && text.contains("> 0"), "{plugin} {name}={value}: {text}");
        }
        let xml = format!(
            "<scene version=\"3.0.0\"><bsdf type=\"{plugin}\"><float name=\"int_ior\" value=\"1.33\"/><string name=\"ext_ior\" value=\"air\"/></bsdf></scene>"
        );
        load_string(&xml, Path::new("."), &[]).unwrap();
    }
}

// ------------------------------------------------------------------------------ parameters

/// `-D resx=96` on a scene that declares `res` rendered at the scene's size without a word.
#[test]
fn unused_parameters_are_errors() {
    let xml = r#"<scene version="3.0.0"><default name="res" value="64"/><default name="spp" value="4"/>
        <sensor type="perspective"><film type="hdrfilm"><integer name="width" value="$res"/></film></sensor></scene>"#;
    let e = load_string(xml, Path::new("."), &[p("resx", "96")]).unwrap_err().to_string();
    assert!(e.contains("unused parameter $resx=\"96\"") && e.contains("the scene's parameters: res, spp"), "{e}");
    let e = load_string(xml, Path::new("."), &[p("resx", "96"), p("res", "8"), p("sp", "1")]).unwrap_err().to_string();
    assert!(e.contains("unused parameters $resx=\"96\", $sp=\"1\"") && !e.contains("$res="), "{e}");
    // used: substituted somewhere, or named by a <default> (even one never substituted)
    assert_eq!(load_string(xml, Path::new("."), &[p("res", "8"), p("spp", "2")]).unwrap().sensor.film.width, 8);
    let bare = r#"<scene version="3.0.0"><sensor type="perspective"><film type="hdrfilm"><integer name="width" value="$w"/></film></sensor></scene>"#;
    assert_eq!(load_string(bare, Path::new("."), &[p("w", "9")]).unwrap().sensor.film.width, 9);
    let e = load_string(bare, Path::new("."), &[p("w", "9"), p("h", "1")]).unwrap_err().to_string();
    assert!(e.contains("$h=\"1\"") && e.contains("declares no parameters"), "{e}");
    let e = load_string(bare, Path::new("."), &[p("w", "9"), p("", "1")]).unwrap_err().to_string();
    assert!(e.contains("empty name"), "{e}");
    // the built-in box and the studio around a bare mesh go through the same check
    let e = crate::scene::Scene::cornell_box_with(&[p("resx", "96")]).unwrap_err().to_string();
    assert!(e.contains("$resx") && e.contains("spp, res, max_depth"), "{e}");
    let d = temp_dir("studio-params");
    let mesh = d.join("tri.obj");
    std::fs::write(&mesh, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let e = studio_for_mesh(&mesh, &[p("res", "96")]).unwrap_err().to_string();
    assert!(e.contains("tri.obj") && e.contains("$res=\"96\"") && e.contains("spp, resx, resy, max_depth") && !e.contains("<string>"), "{e}");
    assert_eq!(studio_for_mesh(&mesh, &[p("resx", "96")]).unwrap().sensor.film.width, 96);
    let _ = std::fs::remove_dir_all(&d);
}

// ------------------------------------------------------------------------------ interrupts

/// The CLI's Ctrl-C handler was installed before loading, but the loader never looked at it.
#[test]
fn loading_can_be_interrupted() {
    let stop = AtomicBool::new(true);
    let options = LoadOptions { params: &[], interrupt: Interrupt::flag(&stop) };
    // an XML scene: stopped at element POLL_EVERY
    let xml = flat_scene(2 * POLL_EVERY);
    let e = load_string_with(&xml, Path::new("."), &options).unwrap_err();
    assert!(e.is_interrupted() && e.line.is_some_and(|l| l < POLL_EVERY), "{e}");
    // not stopped: the same scene loads
    let go = AtomicBool::new(false);
    assert_eq!(load_string_with(&xml, Path::new("."), &LoadOptions { params: &[], interrupt: Interrupt::flag(&go) }).unwrap().shapes.len(), 2 * POLL_EVERY);
    // every poll counts, the last one (in the pass that builds the objects) too
    let polls = std::cell::Cell::new(0);
    let count = || {
        polls.set(polls.get() + 1);
        false
    };
    load_string_with(&xml, Path::new("."), &LoadOptions { params: &[], interrupt: Interrupt::call(&count) }).unwrap();
    let total = polls.get();
    assert!(total >= 4 * 2 * POLL_EVERY / POLL_EVERY + 2, "{total} polls");
    polls.set(0);
    let last = || {
        polls.set(polls.get() + 1);
        polls.get() == total
    };
    let e = load_string_with(&xml, Path::new("."), &LoadOptions { params: &[], interrupt: Interrupt::call(&last) }).unwrap_err();
    assert!(e.is_interrupted() && polls.get() == total, "{e}");
    // meshes: a PLY, an OBJ and a .serialized of many vertices
    let d = temp_dir("interrupt");
    let n = 3 * POLL_EVERY;
    let mut ply_text = format!("ply\nformat ascii 1.0\nelement vertex {n}\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n");
    let mut obj_text = String::new();
    for i in 0..n {
        ply_text += &format!("{i} {} 0\n", i * i % 7);
        obj_text += &format!("v {i} {} 0\n", i * i % 7);
    }
    ply_text += "3 0 1 2\n";
    obj_text += "f 1 2 3\n";
    std::fs::write(d.join("m.ply"), &ply_text).unwrap();
    std::fs::write(d.join("m.obj"), &obj_text).unwrap();
    let mesh = crate::geometry::mesh::TriangleMesh {
        positions: (0..n).map(|i| glam::Vec3::new(i as f32, (i * i % 7) as f32, 0.0)).collect(),
        normals: None,
        uvs: None,
        indices: vec![[0, 1, 2]],
        attributes: Vec::new(),
    };
    std::fs::write(d.join("m.serialized"), serialized::write_serialized(&[mesh])).unwrap();
    for name in ["m.ply", "m.obj", "m.serialized"] {
        let path = d.join(name);
        let e = load_file_with(&path, &options).unwrap_err();
        assert!(e.is_interrupted() && e.file.as_deref() == Some(path.as_path()), "{name}: {e}");
        assert!(e.to_string().contains("interrupted"), "{e}");
        load_file(&path, &[]).unwrap();
    }
    // a mesh named by a scene
    let xml = r#"<scene version="3.0.0"><shape type="ply"><string name="filename" value="m.ply"/></shape></scene>"#;
    let e = load_string_with(xml, &d, &options).unwrap_err();
    assert!(e.is_interrupted() && e.file.as_deref() == Some(d.join("m.ply").as_path()), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}
