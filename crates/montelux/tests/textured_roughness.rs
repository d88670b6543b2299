//! Textured roughness against Mitsuba 3 (issue 22): the `rough_tex_*` scenes of
//! `scenes/validation/` put textures into the roughness of every rough BSDF — roughconductor
//! with Beckmann and with GGX, anisotropic (alpha_u, alpha_v from checkerboards and an sRGB
//! bitmap under `to_uv` transforms), roughdielectric (a checkerboard alpha under a rotated
//! to_uv), and roughplastic (whose alpha Mitsuba 3 does not texture: a blendbsdf of two by a
//! checkerboard weight). Each is rendered with its own integrator at spp = 32,000,000 / pixels
//! and must pass both z-tests of `image::ztest` (per pixel, Šidák-corrected, and per 8×8
//! block: max |z| < 5 and |ΔY| < 1%; ../shared/scenes/README.md) against its reference, made
//! by `scripts/make_references.py` (Mitsuba 3.9.1; spp, ≥ 4× the test's, in refs.json).
//!
//! What the scenes caught: a roughness (a scalar) read from a checkerboard is the colour
//! Mitsuba's `eval_1` picks — the other one than its `eval` picks — as the channel mean
//! (`render::texture`). Before that fix the four scenes passed the per-pixel test on 31–69 %
//! of pixel-channels (block max |z| 122–392, ΔY +0.4 to +2.6 %); after it 100 %, block max
//! |z| ≤ 1.9, |ΔY| ≤ 0.02 %. The emitters carry an explicit black BSDF (Mitsuba's default
//! for an emitting shape), so the scenes test roughness and not that default.
//!
//! Seeds are fixed per scene (FNV-1a of the name), so results are deterministic. A failure
//! is a bias to find, not a tolerance to loosen.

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

/// The value of `"key": value` in the refs.json object of scene `name` (the file is
/// `json.dump` output of flat objects), as text without quotes.
fn ref_field(name: &str, key: &str) -> String {
    let path = dir().join("refs/refs.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let object = text
        .split('}')
        .find(|o| o.contains(&format!("\"name\": \"{name}\"")))
        .unwrap_or_else(|| panic!("{}: no entry for {name}: rerun scripts/make_references.py --scenes {name}", path.display()));
    let at = object.find(&format!("\"{key}\":")).unwrap_or_else(|| panic!("{name}: no \"{key}\" in refs.json")) + key.len() + 3;
    let rest = object[at..].trim_start();
    match rest.strip_prefix('"') {
        Some(s) => s[..s.find('"').unwrap()].to_string(),
        None => rest[..rest.find([',', '\n']).unwrap_or(rest.len())].trim().to_string(),
    }
}

/// A fixed seed per scene, from its name (FNV-1a).
fn seed_of(name: &str) -> u64 {
    name.bytes().fold(0xcbf29ce484222325u64, |h, b| (h ^ b as u64).wrapping_mul(0x100000001b3))
}

fn check(name: &str) {
    let scene_path = dir().join(ref_field(name, "scene"));
    let scene = load_file(&scene_path, &[]).unwrap_or_else(|e| panic!("{name}: {e}"));
    let world = World::new(&scene).unwrap_or_else(|e| panic!("{name}: {e}"));
    let (w, h) = world.size();
    let (w, h) = (w as usize, h as usize);
    let spp = (32_000_000u64 / (w * h) as u64).max(1) as u32;
    let spp_ref: f64 = ref_field(name, "spp").parse().unwrap();
    assert!(spp_ref >= 4.0 * spp as f64, "{name}: reference spp {spp_ref} is under 4× the test's {spp}");
    let mut options = RenderOptions::new(Method::from_scene(&scene.integrator).unwrap(), spp);
    options.seed = seed_of(name);
    let t = std::time::Instant::now();
    let out = render(&world, &options, &mut |_| true).unwrap();
    let img = out.film.mean_rgb();
    let (r, rw, rh) = rgb_of(&dir().join(ref_field(name, "file")));
    let (v, vw, vh) = rgb_of(&dir().join(ref_field(name, "var")));
    assert_eq!((rw, rh, vw, vh), (w, h, w, h), "{name}: reference size differs from the film");
    let pixel = ztest::per_pixel_test(&img, &r, &v, w, h, spp as f64).unwrap();
    let block = ztest::block_test(&img, &r, &v, w, h, spp as f64, spp_ref).unwrap();
    eprintln!(
        "{name}: {w}×{h}, {spp} spp (ref {spp_ref}), {:.1} s; per-pixel pass {:.5} (max z {:.2}); block max |z| {:.2} at {:?}; ΔY {:+.4}%",
        t.elapsed().as_secs_f64(),
        pixel.pass_fraction,
        pixel.max_z,
        block.max_abs_z,
        block.worst_block,
        block.luminance_difference * 100.0
    );
    assert!(pixel.passed, "{name}: per-pixel test against Mitsuba 3: {pixel:?}");
    assert!(block.passed, "{name}: block test against Mitsuba 3: {block:?}");
}

#[test]
fn textured_roughness_conductor_beckmann_anisotropic_matches_mitsuba() {
    check("rough_tex_conductor_beckmann");
}

#[test]
fn textured_roughness_conductor_ggx_anisotropic_matches_mitsuba() {
    check("rough_tex_conductor_ggx");
}

#[test]
fn textured_roughness_dielectric_matches_mitsuba() {
    check("rough_tex_dielectric");
}

#[test]
fn textured_roughness_plastic_blend_matches_mitsuba() {
    check("rough_tex_plastic");
}
