//! Renders against Mitsuba 3 references (../shared/scenes), with the two z-tests of
//! `image::ztest` at spp = 32,000,000 / pixels. A failure is a bias to find.

use std::path::{Path, PathBuf};

use montelux::image::{read_image, ztest};
use montelux::render::{render, Method, RenderOptions, Strategy, World};
use montelux::scene::load_file;

fn shared() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/scenes")
}

fn rgb_of(path: &Path) -> (Vec<f32>, usize, usize) {
    let img = read_image(path).unwrap_or_else(|e| panic!("{e}"));
    let img = img.select(&["R", "G", "B"]).unwrap();
    (img.data.clone(), img.width, img.height)
}

struct Outcome {
    pixel: ztest::PixelTest,
    block: Option<ztest::BlockTest>,
}

fn check(scene: &Path, method: Option<Method>, reference: &Path, var: &Path, spp_ref: Option<f64>, seed: u64) -> Outcome {
    let scene = load_file(scene, &[]).unwrap_or_else(|e| panic!("{e}"));
    let world = World::new(&scene).unwrap_or_else(|e| panic!("{e}"));
    let (w, h) = world.size();
    let spp = (32_000_000u64 / (w as u64 * h as u64)).max(1) as u32;
    let method = method.unwrap_or_else(|| Method::from_scene(&scene.integrator).unwrap());
    let mut options = RenderOptions::new(method, spp);
    options.seed = seed;
    let t = std::time::Instant::now();
    let out = render(&world, &options, &mut |_| true).unwrap();
    let img = out.film.mean_rgb();
    let (r, rw, rh) = rgb_of(reference);
    let (v, _, _) = rgb_of(var);
    assert_eq!((rw, rh), (w as usize, h as usize));
    let pixel = ztest::per_pixel_test(&img, &r, &v, rw, rh, spp as f64).unwrap();
    let block = spp_ref.map(|s| ztest::block_test(&img, &r, &v, rw, rh, spp as f64, s).unwrap());
    eprintln!(
        "{}: {} spp, {:.2} s ({:.2} Msamples/s); per-pixel pass {:.5} (max z {:.2}); block {:?}",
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
    let dir = shared().join("cornell-box");
    let o = check(&dir.join("scene.xml"), None, &dir.join("ref_path_d8.exr"), &dir.join("ref_path_d8_var.exr"), Some(8192.0), 1);
    assert!(o.pixel.passed, "{:?}", o.pixel);
    let b = o.block.unwrap();
    assert!(b.passed, "{b:?}");
}

#[test]
fn render_cornell_box_direct_matches_mitsuba() {
    let dir = shared().join("cornell-box");
    let scene = load_file(&dir.join("scene.xml"), &[]).unwrap();
    let _ = scene;
    let o = check(&dir.join("scene.xml"), Some(Method::direct(Strategy::Mis)), &dir.join("ref_direct.exr"), &dir.join("ref_direct_var.exr"), Some(8192.0), 2);
    assert!(o.pixel.passed, "{:?}", o.pixel);
    let b = o.block.unwrap();
    assert!(b.passed, "{b:?}");
}
