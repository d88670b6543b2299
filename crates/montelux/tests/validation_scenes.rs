//! The repository's own validation set, `scenes/validation/` (its README says what each scene
//! covers): every scene listed in `refs/refs.json` is rendered with its own integrator at
//! spp = test_samples / pixels (the entry's optional "test_samples", by default 32,000,000;
//! 8,000,000 for the participating-media scenes) and must pass both z-tests of
//! `image::ztest` (per pixel and per 8×8 block, in XYZ; ../shared/scenes/README.md) against
//! its Mitsuba 3 reference, made by `scripts/make_references.py` with the reference spp
//! recorded in refs.json. The files are in the repository, so unlike `mitsuba_references.rs`
//! this test runs in a plain clone.
//!
//! A particle tracer's pixels are correlated (one light path splats into many), so its
//! references carry the block test's variance apart ("block_var", from the spread of the
//! passes' block means), without which its block z-scores come out ≈ 1.5× too wide.
//!
//! Seeds are fixed per scene (from its name), so the result is deterministic. A failure is
//! a bias to find, not a tolerance to loosen. MONTELUX_SCENES=substring renders only the
//! matching scenes (for development; the check that every scene has a reference still runs).

use std::path::{Path, PathBuf};

use montelux::image::{read_image, ztest};
use montelux::render::{render, Method, RenderOptions, World};
use montelux::scene::load_file;

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/validation")
}

fn rgb_of(path: &Path) -> (Vec<f32>, usize, usize) {
    let img = read_image(path).unwrap_or_else(|e| panic!("{e}"));
    let img = img.select(&["R", "G", "B"]).unwrap();
    (img.data.clone(), img.width, img.height)
}

/// One entry of refs.json: what the test needs of it.
#[derive(Debug)]
struct Entry {
    name: String,
    scene: String,
    file: String,
    var: String,
    /// The variance image of the block test where one differs from `var` ("block_var":
    /// particle-tracer references, whose pixels are correlated; make_references.py).
    block_var: Option<String>,
    spp: f64,
    /// Total samples the test renders (spp = test_samples / pixels): "test_samples" when
    /// the entry has it, else DEFAULT_TEST_SAMPLES.
    test_samples: u64,
}

const DEFAULT_TEST_SAMPLES: u64 = 32_000_000;

/// The value of `"key": value` in one JSON object's text (written by make_references.py
/// with `json.dump`: flat objects whose only nested values are arrays of numbers), as text
/// without quotes. A dependency-free reader of that file, not a JSON parser.
fn field<'a>(object: &'a str, key: &str) -> Option<&'a str> {
    let at = object.find(&format!("\"{key}\":"))? + key.len() + 3;
    let rest = object[at..].trim_start();
    if let Some(s) = rest.strip_prefix('"') {
        return s.find('"').map(|end| &s[..end]);
    }
    let end = rest.find([',', '\n', '}']).unwrap_or(rest.len());
    Some(rest[..end].trim())
}

fn entries() -> Vec<Entry> {
    let path = dir().join("refs/refs.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let text = text.trim();
    assert!(text.starts_with('[') && text.ends_with(']'), "{}: expected a JSON array of objects", path.display());
    let mut out = Vec::new();
    for object in text[1..text.len() - 1].split('}').filter(|o| o.contains('{')) {
        let get = |k: &str| field(object, k).unwrap_or_else(|| panic!("{}: an entry without \"{k}\": {object}", path.display())).to_string();
        let spp = get("spp").parse::<f64>().unwrap_or_else(|e| panic!("{}: spp: {e}", path.display()));
        let test_samples = field(object, "test_samples")
            .map(|v| v.parse::<u64>().unwrap_or_else(|e| panic!("{}: test_samples: {e}", path.display())))
            .unwrap_or(DEFAULT_TEST_SAMPLES);
        let block_var = field(object, "block_var").map(str::to_string);
        out.push(Entry { name: get("name"), scene: get("scene"), file: get("file"), var: get("var"), block_var, spp, test_samples });
    }
    out
}

/// A fixed seed per scene, from its name (FNV-1a), so that adding a scene changes no other's.
fn seed_of(name: &str) -> u64 {
    name.bytes().fold(0xcbf29ce484222325u64, |h, b| (h ^ b as u64).wrapping_mul(0x100000001b3))
}

#[test]
fn refs_json_reader_reads_fields() {
    let o = "{\n  \"name\": \"box\",\n  \"spp\": 31488,\n  \"mean_rgb\": [\n   0.4,\n   0.3\n  ],\n  \"seconds\": 1.5\n";
    assert_eq!(field(o, "name"), Some("box"));
    assert_eq!(field(o, "spp"), Some("31488"));
    assert_eq!(field(o, "seconds"), Some("1.5"));
    assert_eq!(field(o, "file"), None);
}

/// Every scenes/validation/*.xml has a reference, and every reference is of a scene there.
#[test]
fn every_validation_scene_has_a_reference() {
    let mut xml: Vec<String> = std::fs::read_dir(dir())
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "xml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().to_string())
        .collect();
    xml.sort();
    let mut refs: Vec<String> = entries().into_iter().map(|e| e.name).collect();
    refs.sort();
    assert_eq!(xml, refs, "scenes/validation/*.xml and the scenes of refs/refs.json differ: rerun scripts/make_references.py");
    assert!(xml.len() >= 4, "only {} validation scenes", xml.len());
}

#[test]
fn validation_scenes_match_mitsuba() {
    let only = std::env::var("MONTELUX_SCENES").ok();
    let (mut rows, mut failed) = (Vec::new(), Vec::new());
    let t_all = std::time::Instant::now();
    for e in entries() {
        if only.as_deref().is_some_and(|s| !e.name.contains(s)) {
            continue;
        }
        let scene = load_file(&dir().join(&e.scene), &[]).unwrap_or_else(|err| panic!("{}: {err}", e.scene));
        let world = World::new(&scene).unwrap_or_else(|err| panic!("{}: {err}", e.scene));
        let (w, h) = world.size();
        let (w, h) = (w as usize, h as usize);
        let spp = (e.test_samples / (w * h) as u64).max(1) as u32;
        assert!(e.spp >= 4.0 * spp as f64, "{}: reference spp {} is under 4× the test's {spp}", e.name, e.spp);
        let method = Method::from_scene(&scene.integrator).unwrap_or_else(|err| panic!("{}: {err}", e.scene));
        let mut options = RenderOptions::new(method, spp);
        options.seed = seed_of(&e.name);
        let t = std::time::Instant::now();
        let out = render(&world, &options, &mut |_| true).unwrap();
        let seconds = t.elapsed().as_secs_f64();
        let img = out.film.mean_rgb();
        let (r, rw, rh) = rgb_of(&dir().join(&e.file));
        let (v, vw, vh) = rgb_of(&dir().join(&e.var));
        assert_eq!((rw, rh, vw, vh), (w, h, w, h), "{}: reference size differs from the scene's film", e.name);
        let pixel = ztest::per_pixel_test(&img, &r, &v, w, h, spp as f64).unwrap();
        let block_var = e.block_var.as_ref().map(|f| rgb_of(&dir().join(f)).0);
        let block = ztest::block_test(&img, &r, block_var.as_ref().unwrap_or(&v), w, h, spp as f64, e.spp).unwrap();
        let ok = pixel.passed && block.passed;
        let row = format!(
            "{:8} {w}×{h} {spp} spp (ref {}), {seconds:.1} s ({:.2} Msamples/s): per-pixel pass {:.5} (max z {:.2}); block max |z| {:.2} at {:?}; ΔY {:+.4}%  {}",
            e.name,
            e.spp,
            out.samples_per_second() / 1e6,
            pixel.pass_fraction,
            pixel.max_z,
            block.max_abs_z,
            block.worst_block,
            block.luminance_difference * 100.0,
            if ok { "PASS" } else { "FAIL" }
        );
        eprintln!("{row}");
        rows.push(row);
        if !ok {
            failed.push(format!("{}: {pixel:?} {block:?}", e.name));
        }
    }
    eprintln!("\nscenes/validation at spp = test_samples / pixels ({:.1} s):\n{}", t_all.elapsed().as_secs_f64(), rows.join("\n"));
    assert!(failed.is_empty(), "failing the z-tests against Mitsuba 3:\n{}", failed.join("\n"));
}
