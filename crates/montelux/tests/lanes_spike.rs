//! The experimental lane kernel (render/lanes) computes the scalar `path` estimator: the
//! built-in Cornell box (128², max_depth 8) rendered by both kernels, compared by z-tests
//! whose tolerances come from the two renders' own standard errors,
//!   z = (a − b) / √(σ̂_a² + σ̂_b²),
//! * per pixel and channel (R, G, B, Y), splatting film, independent seeds: pass when at
//!   least 99.75% of them have p > α, α Šidák-corrected for the pixel count (the recipe of
//!   image::ztest); a splatted pixel's error bar ignores its neighbours' shared samples,
//!   which only makes the per-pixel z smaller than the truth would (conservative);
//! * per 8×8 block mean and for the whole image's mean, on the filter-importance-sampled
//!   film, whose pixels are independent (so σ̂²_block = Σ σ̂²ᵢ / 64²): |z| < 5 everywhere
//!   (P(|z| ≥ 5) = 6·10⁻⁷ per block: < 10⁻³ over the 1024 block-channels); emitters
//!   hidden from the camera (`hide_emitters`), whose edges would dominate these variances;
//! * the image test must fail on the lane image scaled by 1.02 (|z| ≈ 12: it detects a 2%
//!   bias; the block and per-pixel tests at this spp are at the edge, and printed only);
//! * with the same seed both kernels draw the same random numbers for each sample, so
//!   nearly every pixel agrees to float rounding (a path may still part where a rounding
//!   difference flips a roulette or an edge test).

use montelux::render::film::{Film, Reconstruction};
use montelux::render::lanes::Kernel;
use montelux::render::strategy::Heuristic;
use montelux::render::{render, Method, RenderOptions, Strategy, World};
use montelux::scene::Scene;
use statrs::distribution::{ContinuousCDF, Normal};

const SPP: u32 = 48;

fn cornell() -> (World, Method) {
    let scene = Scene::cornell_box_with(&[("res".into(), "128".into())]).expect("built-in scene");
    let method = Method::from_scene(&scene.integrator).expect("method");
    (World::new(&scene).expect("world"), method)
}

fn render_with(world: &World, method: Method, kernel: Kernel, reconstruction: Reconstruction, seed: u64) -> Film {
    let mut options = RenderOptions::new(method, SPP);
    options.seed = seed;
    options.kernel = kernel;
    options.reconstruction = reconstruction;
    render(world, &options, &mut |_| true).expect("render").film
}

/// (mean, standard error) of every pixel's R, G, B, Y, the mean scaled by `scale`.
fn pixels(film: &Film, scale: f64) -> Vec<([f64; 4], [f64; 4])> {
    film.pixel_values().map(|p| (p.mean.map(|m| m * scale), p.std_error.map(|s| s * scale))).collect()
}

/// The fraction of pixel-channels whose two-sided p exceeds the Šidák level.
fn per_pixel_pass_fraction(a: &[([f64; 4], [f64; 4])], b: &[([f64; 4], [f64; 4])]) -> f64 {
    let normal = Normal::new(0.0, 1.0).unwrap();
    let alpha = 1.0 - 0.99f64.powf(1.0 / a.len() as f64);
    let mut ok = 0usize;
    for (pa, pb) in a.iter().zip(b) {
        for c in 0..4 {
            let var = pa.1[c].powi(2) + pb.1[c].powi(2);
            let d = (pa.0[c] - pb.0[c]).abs();
            let z = if var > 0.0 {
                d / var.sqrt()
            } else if d == 0.0 {
                0.0
            } else {
                f64::INFINITY
            };
            ok += usize::from(2.0 * (1.0 - normal.cdf(z)) > alpha);
        }
    }
    ok as f64 / (4 * a.len()) as f64
}

/// Largest |z| of the 8×8 block means and of the whole image's mean (independent pixels).
fn block_and_image_z(a: &[([f64; 4], [f64; 4])], b: &[([f64; 4], [f64; 4])], width: usize) -> (f64, f64) {
    let z_of = |idx: &mut dyn Iterator<Item = usize>| -> f64 {
        let (mut d, mut var, mut n) = ([0.0f64; 4], [0.0f64; 4], 0.0);
        for i in idx {
            for c in 0..4 {
                d[c] += a[i].0[c] - b[i].0[c];
                var[c] += a[i].1[c].powi(2) + b[i].1[c].powi(2);
            }
            n += 1.0;
        }
        (0..4).map(|c| if var[c] > 0.0 { (d[c] / n).abs() / (var[c].sqrt() / n) } else { 0.0 }).fold(0.0, f64::max)
    };
    let height = a.len() / width;
    let mut block = 0.0f64;
    for by in 0..height / 8 {
        for bx in 0..width / 8 {
            let mut idx = (0..64).map(|k| (by * 8 + k / 8) * width + bx * 8 + k % 8);
            block = block.max(z_of(&mut idx));
        }
    }
    (block, z_of(&mut (0..a.len())))
}

#[test]
fn render_lanes_kernel_agrees_with_the_scalar_kernel() {
    let (world, method) = cornell();
    let width = world.size().0 as usize;

    // splatting film: per-pixel z-test, independent seeds
    let scalar = pixels(&render_with(&world, method.clone(), Kernel::Scalar, Reconstruction::Splat, 1), 1.0);
    let lanes_film = render_with(&world, method.clone(), Kernel::Lanes, Reconstruction::Splat, 2);
    let lanes = pixels(&lanes_film, 1.0);
    let pass = per_pixel_pass_fraction(&lanes, &scalar);
    assert!(pass >= 0.9975, "per-pixel z-test: {pass} of pixel-channels pass");
    let biased = pixels(&lanes_film, 1.02);
    let pass_biased = per_pixel_pass_fraction(&biased, &scalar);
    println!("per pixel (splat): {pass:.5} pass; the lane image × 1.02: {pass_biased:.5}");

    // filter-importance-sampled film: block and image means, independent seeds; emitters
    // hidden from the camera (their edges would dominate the variance of these means)
    let Method::Path { max_depth, rr_depth, .. } = method else { panic!("the Cornell box renders with path") };
    let hidden = Method::Path { max_depth, rr_depth, hide_emitters: true };
    let scalar = pixels(&render_with(&world, hidden.clone(), Kernel::Scalar, Reconstruction::Sampled, 3), 1.0);
    let lanes_film = render_with(&world, hidden.clone(), Kernel::Lanes, Reconstruction::Sampled, 4);
    let (block, image) = block_and_image_z(&pixels(&lanes_film, 1.0), &scalar, width);
    let (block_biased, image_biased) = block_and_image_z(&pixels(&lanes_film, 1.02), &scalar, width);
    println!("sampled film: max block |z| {block:.2}, image |z| {image:.2}; × 1.02: {block_biased:.2}, {image_biased:.2}");
    assert!(block < 5.0 && image < 5.0, "block |z| {block}, image |z| {image}");
    assert!(image_biased >= 5.0, "a 2% bias must fail the image test: |z| {image_biased}");

    // same seed: the same random numbers, so the same image up to rounding
    let a = pixels(&render_with(&world, method.clone(), Kernel::Scalar, Reconstruction::Splat, 5), 1.0);
    let b = pixels(&render_with(&world, method.clone(), Kernel::Lanes, Reconstruction::Splat, 5), 1.0);
    let close = a.iter().zip(&b).filter(|(p, q)| (0..4).all(|c| (p.0[c] - q.0[c]).abs() <= 1e-4 * (1.0 + p.0[c].abs()))).count();
    let fraction = close as f64 / a.len() as f64;
    println!("same seed: {fraction:.5} of pixels agree to 1e-4");
    assert!(fraction >= 0.99, "same seed: only {fraction} of pixels agree to 1e-4");
}

/// `direct` by every strategy and sample count runs under `Kernel::Lanes`: its camera
/// rays and their hits on lanes, each lane's shading by the scalar estimator on the lane's
/// own numbers (lanes/scene.rs `LaneScene::direct`), so with the same seed both kernels give
/// the same image to rounding, on the Cornell box and on the mixed scene (a point light,
/// an environment, glass, textures, instances), some with the emitters hidden; and not by chance:
/// another seed moves most pixels. An integrator outside the class is refused, naming it.
#[test]
fn render_lanes_kernel_runs_direct_by_every_strategy() {
    let (cornell, _) = cornell();
    let mixed = mixed_scene("sphere", true, MORE_LIGHTS, false, true);
    let film = |world: &World, method: &Method, kernel: Kernel, seed: u64, sampler: montelux::render::SamplerType| {
        let mut options = RenderOptions::new(method.clone(), 8);
        (options.seed, options.kernel, options.sampler) = (seed, kernel, sampler);
        let out = render(world, &options, &mut |_| true).expect("render");
        assert_eq!(out.kernel, kernel);
        pixels(&out.film, 1.0)
    };
    let direct = |strategy: &str, heuristic, ne, nb, hide_emitters| Method::Direct {
        strategy: Strategy::parse(strategy).unwrap(),
        heuristic,
        emitter_samples: ne,
        bsdf_samples: nb,
        hide_emitters,
    };
    let cases = [
        ("light", Heuristic::Power, 1, 1, false),
        ("light", Heuristic::Power, 3, 1, true),
        ("bsdf", Heuristic::Power, 1, 2, false),
        ("hemisphere-uniform", Heuristic::Power, 1, 1, false),
        ("hemisphere-cosine", Heuristic::Power, 1, 1, true),
        ("mis", Heuristic::Balance, 1, 1, false),
        ("mis", Heuristic::Power, 2, 3, false),
        ("mis", Heuristic::Power, 0, 2, false),
        ("mis", Heuristic::Power, 2, 0, true),
    ];
    for (i, (strategy, heuristic, ne, nb, hide)) in cases.into_iter().enumerate() {
        let method = direct(strategy, heuristic, ne, nb, hide);
        let sampler = if i % 2 == 0 { montelux::render::SamplerType::Independent } else { montelux::render::SamplerType::Sobol };
        for (name, world) in [("cornell", &cornell), ("mixed", &mixed)] {
            let what = format!("{name}, direct {strategy} {heuristic:?} {ne}+{nb}, hide {hide}, {sampler:?}");
            let a = film(world, &method, Kernel::Scalar, 5, sampler);
            let b = film(world, &method, Kernel::Lanes, 5, sampler);
            assert!(a.iter().any(|p| p.0[3] > 0.0), "{what}: black");
            let close = a.iter().zip(&b).filter(|(p, q)| (0..4).all(|k| (p.0[k] - q.0[k]).abs() <= 1e-4 * (1.0 + p.0[k].abs()))).count();
            println!("{what}: {close} of {} pixels agree to 1e-4", a.len());
            assert!(close as f64 >= 0.99 * a.len() as f64, "{what}: {close} of {} pixels agree", a.len());
            let c = film(world, &method, Kernel::Lanes, 6, sampler);
            let moved = a.iter().zip(&c).filter(|(p, q)| (p.0[3] - q.0[3]).abs() > 1e-4 * (1.0 + p.0[3].abs())).count();
            assert!(moved as f64 > 0.3 * a.len() as f64, "{what}: seed 6 moved only {moved} of {} pixels", a.len());
        }
    }
    let mut options = RenderOptions::new(Method::Depth, 1);
    options.kernel = Kernel::Lanes;
    let err = render(&cornell, &options, &mut |_| true).expect_err("depth is outside the class").to_string();
    assert!(err.contains("lane kernel") && err.contains("depth"), "{err}");
}

/// The Sobol sampler on lanes: each lane draws its sample's Sobol numbers (one 2-d request
/// one point, as the scalar sampler), so with the same seed both kernels give the same
/// image to rounding, on the Cornell box (every vertex on lanes) and where lane and scalar
/// vertices meet (a lane's Sobol sampler handed to the scalar vertex and back).
#[test]
fn render_lanes_kernel_draws_the_sobol_samplers_numbers() {
    let (cornell, method) = cornell();
    let mixed = mixed_scene("sphere", true, MORE_LIGHTS, false, true);
    for (name, world, method) in [("cornell", &cornell, method), ("mixed", &mixed, Method::Path { max_depth: 7, rr_depth: 3, hide_emitters: false })] {
        let film = |kernel: Kernel| {
            let mut options = RenderOptions::new(method.clone(), 16);
            (options.seed, options.kernel, options.sampler) = (3, kernel, montelux::render::SamplerType::Sobol);
            let out = render(world, &options, &mut |_| true).expect("render");
            assert_eq!(out.kernel, kernel);
            pixels(&out.film, 1.0)
        };
        let (a, b) = (film(Kernel::Scalar), film(Kernel::Lanes));
        let close = a.iter().zip(&b).filter(|(p, q)| (0..4).all(|c| (p.0[c] - q.0[c]).abs() <= 1e-4 * (1.0 + p.0[c].abs()))).count();
        println!("{name}: sobol, same seed: {close} of {} pixels agree to 1e-4", a.len());
        assert!(close as f64 >= 0.99 * a.len() as f64, "{name}: sobol, same seed: {close} of {} pixels agree", a.len());
        // and not by chance: another seed moves most pixels
        let mut options = RenderOptions::new(method.clone(), 16);
        (options.seed, options.sampler) = (4, montelux::render::SamplerType::Sobol);
        let c = pixels(&render(world, &options, &mut |_| true).expect("render").film, 1.0);
        let moved = a.iter().zip(&c).filter(|(p, q)| (p.0[3] - q.0[3]).abs() > 1e-4 * (1.0 + p.0[3].abs())).count();
        assert!(moved as f64 > 0.5 * a.len() as f64, "{name}: seed 4 moved only {moved} pixels");
    }
}

/// `Kernel::Auto` (the default) runs the lane kernel where the render is in its class (the
/// path integrator: any shape, material, sampler; adaptive sampling) and the lane form pays
/// (lights sampled on lanes, half the view or more of the lane form), the scalar one
/// elsewhere, and says which ran; `Kernel::Lanes` runs any render in the class and refuses
/// the others (direct by a single technique), naming what is outside.
#[test]
fn render_auto_kernel_takes_lanes_where_the_render_is_in_their_class() {
    use montelux::render::{RenderRequest, SamplerType};
    use montelux::scene::load_string;
    let scene = |extra: &str, bsdf: &str| {
        let xml = format!(
            r#"<scene version="3.0.0"><integrator type="path"/>
            <sensor type="perspective"><float name="fov" value="40"/>
              <transform name="to_world"><lookat origin="0, 0, -4" target="0, 0, 0" up="0, 1, 0"/></transform>
              <sampler type="independent"><integer name="sample_count" value="2"/></sampler>
              <film type="hdrfilm"><integer name="width" value="16"/><integer name="height" value="12"/></film></sensor>
            <bsdf type="{bsdf}" id="m"/>
            <shape type="rectangle"><transform name="to_world"><scale value="3"/></transform><ref id="m"/></shape>
            <shape type="rectangle"><transform name="to_world"><translate value="0, 0, -3"/></transform><ref id="m"/>
              <emitter type="area"><rgb name="radiance" value="2"/></emitter></shape>{extra}</scene>"#
        );
        World::new(&load_string(&xml, std::path::Path::new("."), &[]).unwrap_or_else(|e| panic!("{e}"))).unwrap_or_else(|e| panic!("{e}"))
    };
    let run = |world: &World, request: RenderRequest| {
        let o = request.resolve(world).unwrap_or_else(|e| panic!("{e}"));
        render(world, &o, &mut |_| true).map(|out| out.kernel)
    };
    let default = || RenderRequest { spp: Some(2), ..Default::default() };
    let lanes = || RenderRequest { kernel: Some(Kernel::Lanes), ..default() };
    let plain = scene("", "diffuse");
    assert_eq!(run(&plain, default()), Ok(Kernel::Lanes));
    assert_eq!(run(&plain, RenderRequest { kernel: Some(Kernel::Scalar), ..default() }), Ok(Kernel::Scalar));
    let sphere = scene(r#"<shape type="sphere"><float name="radius" value="0.3"/><ref id="m"/></shape>"#, "diffuse");
    assert_eq!(run(&sphere, default()), Ok(Kernel::Lanes));
    // a point, spot or directional light is sampled lane by lane by its own few operations
    let point = scene(r#"<emitter type="point"><point name="position" x="0" y="1" z="-2"/><rgb name="intensity" value="3"/></emitter>"#, "diffuse");
    assert_eq!(run(&point, default()), Ok(Kernel::Lanes));
    let a = render(&point, &lanes().resolve(&point).unwrap(), &mut |_| true).unwrap().film.mean_rgb();
    let b = render(&point, &RenderRequest { kernel: Some(Kernel::Scalar), ..default() }.resolve(&point).unwrap(), &mut |_| true).unwrap().film.mean_rgb();
    assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() <= 1e-4 * (1.0 + y.abs())), "point light: {a:?} vs {b:?}");
    // where the lane form would not pay, auto leaves the render to the scalar kernel, and
    // lanes, asked for, runs it: a view of another material; lights sampled lane by lane
    let rough = scene("", "roughplastic");
    let lit = scene(r#"<emitter type="constant"><rgb name="radiance" value="0.5"/></emitter>"#, "diffuse");
    for (world, what) in [(&rough, "rough plastic"), (&lit, "environment")] {
        assert_eq!(run(world, default()), Ok(Kernel::Scalar), "{what}");
        assert_eq!(run(world, lanes()), Ok(Kernel::Lanes), "{what}");
    }
    let direct = || montelux::render::MethodChoice { integrator: Some(montelux::render::IntegratorKind::Direct), ..Default::default() };
    let light_only = || montelux::render::MethodChoice { strategy: Some(Strategy::Light), ..Default::default() };
    // direct by mis (the default strategy), one sample of each kind: the path of depth 2
    assert_eq!(run(&plain, RenderRequest { method: direct(), ..default() }), Ok(Kernel::Lanes));
    assert_eq!(run(&plain, RenderRequest { sampler: Some(SamplerType::Sobol), ..default() }), Ok(Kernel::Lanes));
    assert_eq!(run(&plain, RenderRequest { spp: None, target_error: Some(0.2), max_spp: Some(8), adaptive: true, ..default() }), Ok(Kernel::Lanes));
    // direct by light samples only runs on the lane form; by a direction strategy its
    // shading is the scalar estimator's, lane by lane: lanes runs it when asked for, auto
    // leaves it to the scalar kernel
    assert_eq!(run(&plain, RenderRequest { method: light_only(), ..default() }), Ok(Kernel::Lanes));
    let bsdf_only = || montelux::render::MethodChoice { strategy: Some(Strategy::Bsdf), ..Default::default() };
    assert_eq!(run(&plain, RenderRequest { method: bsdf_only(), ..default() }), Ok(Kernel::Scalar));
    assert_eq!(run(&plain, RenderRequest { method: bsdf_only(), ..lanes() }), Ok(Kernel::Lanes));
    // the same image to rounding from either kernel, by default
    let a = render(&plain, &lanes().resolve(&plain).unwrap(), &mut |_| true).unwrap().film.mean_rgb();
    let b = render(&plain, &RenderRequest { kernel: Some(Kernel::Scalar), ..default() }.resolve(&plain).unwrap(), &mut |_| true).unwrap().film.mean_rgb();
    assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() <= 1e-4 * (1.0 + y.abs())));
}

/// `direct` by mis with one light and one BSDF sample (Mitsuba's `direct`) runs on lanes as
/// the path estimator it equals (lanes/scene.rs `direct_as_path`: max_depth 2, no
/// roulette). The scalar kernel's two estimators give the Cornell box bit for bit the same
/// image with the same seed (they draw the same numbers in the same order there); the lane
/// kernel's direct image agrees with the scalar `direct` by the same seed (to rounding) and,
/// where lane and scalar vertices meet (the mixed scene, with a point light and an
/// environment; its glass draws light samples only in `direct`) and with the emitters
/// hidden from the camera (the Cornell box), by z-tests from the
/// renders' own standard errors, a 2% bias failing the image test.
#[test]
fn render_lanes_kernel_renders_direct_by_mis_as_the_path_of_depth_two() {
    let direct = Method::direct(Strategy::Mis);
    let (cornell, _) = cornell();
    let as_path = Method::Path { max_depth: 2, rr_depth: i32::MAX, hide_emitters: false };
    let film = |world: &World, method: &Method, kernel: Kernel, reconstruction: Reconstruction, seed: u64, spp: u32| {
        let mut options = RenderOptions::new(method.clone(), spp);
        (options.seed, options.kernel, options.reconstruction) = (seed, kernel, reconstruction);
        let out = render(world, &options, &mut |_| true).expect("render");
        assert_eq!(out.kernel, kernel);
        pixels(&out.film, 1.0)
    };
    let a = film(&cornell, &direct, Kernel::Scalar, Reconstruction::Splat, 5, 16);
    let b = film(&cornell, &as_path, Kernel::Scalar, Reconstruction::Splat, 5, 16);
    assert!(a.iter().any(|p| p.0[3] > 0.0));
    assert!(a.iter().zip(&b).all(|(p, q)| p.0 == q.0), "scalar direct and path of depth 2 differ on the Cornell box");
    let c = film(&cornell, &direct, Kernel::Lanes, Reconstruction::Splat, 5, 16);
    let close = a.iter().zip(&c).filter(|(p, q)| (0..4).all(|k| (p.0[k] - q.0[k]).abs() <= 1e-4 * (1.0 + p.0[k].abs()))).count();
    println!("cornell, direct, same seed: {close} of {} pixels agree to 1e-4", a.len());
    assert!(close as f64 >= 0.99 * a.len() as f64, "direct, same seed: {close} of {} pixels agree", a.len());
    let mixed = mixed_scene("sphere", true, MORE_LIGHTS, false, true);
    for (name, world, hide_emitters, spp) in [("mixed", &mixed, false, 1024), ("cornell, emitters hidden", &cornell, true, 128)] {
        let width = world.size().0 as usize;
        let method = Method::Direct { strategy: Strategy::Mis, heuristic: Heuristic::Power, emitter_samples: 1, bsdf_samples: 1, hide_emitters };
        let scalar = film(world, &method, Kernel::Scalar, Reconstruction::Sampled, 1, spp);
        let lanes_film = {
            let mut options = RenderOptions::new(method.clone(), spp);
            (options.seed, options.kernel, options.reconstruction) = (2, Kernel::Lanes, Reconstruction::Sampled);
            render(world, &options, &mut |_| true).expect("render").film
        };
        let lanes = pixels(&lanes_film, 1.0);
        let pass = per_pixel_pass_fraction(&lanes, &scalar);
        let (block, image) = block_and_image_z(&lanes, &scalar, width);
        let (_, image_biased) = block_and_image_z(&pixels(&lanes_film, 1.02), &scalar, width);
        println!("{name}, direct: per pixel {pass:.5} pass; max block |z| {block:.2}, image |z| {image:.2}; × 1.02: {image_biased:.2}");
        assert!(pass >= 0.9975 && block < 5.0 && image < 5.0, "per pixel {pass}, block {block}, image {image}");
        assert!(image_biased >= 5.0, "a 2% bias must fail the image test: |z| {image_biased}");
    }
}

/// A scene of every kind of vertex: a checkerboard-textured diffuse floor, a rough
/// conductor box, a dielectric (`glass`: a sphere, or a cube for a scene of meshes only),
/// a plastic sphere by instance (`instanced`), twosided and plain constant diffuse
/// panels, an area light on a rectangle, and `lights` more (a point light, an environment).
/// Without `diffuse`, rough plastics take the diffuse materials' places (and the light's).
fn mixed_scene(glass: &str, instanced: bool, lights: &str, crop: bool, diffuse: bool) -> World {
    world_of(&mixed_xml(glass, instanced, lights, crop, diffuse))
}

fn world_of(xml: &str) -> World {
    World::new(&montelux::scene::load_string(xml, std::path::Path::new("."), &[]).unwrap_or_else(|e| panic!("{e}"))).unwrap_or_else(|e| panic!("{e}"))
}

/// The scene file of `mixed_scene`.
fn mixed_xml(glass: &str, instanced: bool, lights: &str, crop: bool, diffuse: bool) -> String {
    let glass = match glass {
        "sphere" => r#"<shape type="sphere"><point name="center" x="-0.9" y="-0.3" z="0"/><float name="radius" value="0.6"/><ref id="glass"/></shape>"#,
        _ => {
            r#"<shape type="cube"><transform name="to_world"><scale value="0.5"/><rotate y="1" angle="30"/><translate value="-0.9, -0.5, 0"/></transform><ref id="glass"/></shape>"#
        }
    };
    let instance = if instanced {
        r#"<shape type="shapegroup" id="g"><shape type="sphere"><float name="radius" value="0.3"/><ref id="plastic"/></shape></shape>
        <shape type="instance"><ref id="g"/><transform name="to_world"><translate value="0.3, -0.7, -1.2"/></transform></shape>"#
    } else {
        ""
    };
    let crop = if crop {
        r#"<integer name="crop_offset_x" value="7"/><integer name="crop_offset_y" value="5"/><integer name="crop_width" value="25"/><integer name="crop_height" value="20"/>"#
    } else {
        ""
    };
    let (kind, light_bsdf) = if diffuse { ("diffuse", "") } else { ("roughplastic", r#"<bsdf type="roughplastic"/>"#) };
    let xml = format!(
        r#"<scene version="3.0.0"><integrator type="path"><integer name="max_depth" value="7"/><integer name="rr_depth" value="3"/></integrator>
        <sensor type="perspective"><float name="fov" value="50"/>
          <transform name="to_world"><lookat origin="0, 0.8, -4.5" target="0, -0.3, 0" up="0, 1, 0"/></transform>
          <sampler type="independent"><integer name="sample_count" value="2"/></sampler>
          <film type="hdrfilm"><integer name="width" value="40"/><integer name="height" value="32"/>{crop}</film></sensor>
        <bsdf type="{kind}" id="check"><texture type="checkerboard" name="{refl}"><rgb name="color0" value="0.1, 0.2, 0.3"/><rgb name="color1" value="0.8, 0.7, 0.2"/><transform name="to_uv"><scale x="4" y="4"/></transform></texture></bsdf>
        <bsdf type="roughconductor" id="metal"><float name="alpha" value="0.25"/></bsdf>
        <bsdf type="dielectric" id="glass"/>
        <bsdf type="plastic" id="plastic"><rgb name="diffuse_reflectance" value="0.2, 0.4, 0.7"/></bsdf>
        <bsdf type="{kind}" id="white"><rgb name="{refl}" value="0.7, 0.7, 0.6"/></bsdf>
        <bsdf type="twosided" id="two"><bsdf type="{kind}"><rgb name="{refl}" value="0.3, 0.7, 0.5"/></bsdf></bsdf>
        <shape type="rectangle"><transform name="to_world"><scale value="4"/><rotate x="1" angle="-90"/><translate value="0, -1, 0"/></transform><ref id="check"/></shape>
        <shape type="rectangle"><transform name="to_world"><scale value="4"/><translate value="0, 0, 2.5"/></transform><ref id="white"/></shape>
        <shape type="rectangle"><transform name="to_world"><scale value="1"/><rotate y="1" angle="70"/><translate value="2, 0, 0.5"/></transform><ref id="two"/></shape>
        <shape type="cube"><transform name="to_world"><scale value="0.45"/><rotate y="1" angle="-20"/><translate value="0.9, -0.55, 0.4"/></transform><ref id="metal"/></shape>
        {glass}{instance}
        <shape type="rectangle"><transform name="to_world"><scale value="0.6"/><rotate x="1" angle="90"/><translate value="0, 2, 0"/></transform>{light_bsdf}
          <emitter type="area"><rgb name="radiance" value="6"/></emitter></shape>{lights}</scene>"#,
        refl = if diffuse { "reflectance" } else { "diffuse_reflectance" }
    );
    xml
}

fn render_spp(world: &World, kernel: Kernel, reconstruction: Reconstruction, seed: u64, spp: u32) -> Film {
    let mut options = RenderOptions::new(Method::Path { max_depth: 7, rr_depth: 3, hide_emitters: false }, spp);
    (options.seed, options.kernel, options.reconstruction) = (seed, kernel, reconstruction);
    render(world, &options, &mut |_| true).expect("render").film
}

const MORE_LIGHTS: &str = r#"<emitter type="point"><point name="position" x="0.5" y="2.5" z="-1.5"/><rgb name="intensity" value="6"/></emitter>
        <emitter type="constant"><rgb name="radiance" value="0.25"/></emitter>"#;

/// Where no vertex has the lane form (no diffuse surface), every lane runs the scalar
/// kernel's own vertex on its own numbers, after the lane ray queries (whole hits: a
/// sphere, an instance): the image is the scalar kernel's up to the order of the film's
/// f64 sums, with a crop too; `Kernel::Auto` leaves such a scene to the scalar kernel.
#[test]
fn render_lanes_kernel_runs_the_scalar_vertex_where_no_surface_has_the_lane_form() {
    for crop in [false, true] {
        let world = mixed_scene("sphere", true, MORE_LIGHTS, crop, false);
        let a = render_spp(&world, Kernel::Scalar, Reconstruction::Splat, 7, 16);
        let b = render_spp(&world, Kernel::Lanes, Reconstruction::Splat, 7, 16);
        let (a, b): (Vec<_>, Vec<_>) = (a.pixel_values().map(|p| p.mean).collect(), b.pixel_values().map(|p| p.mean).collect());
        assert!(a.iter().any(|p| p[3] > 0.0));
        // the window's f64 sums take the lanes' samples in the order their paths end
        let same = a.iter().zip(&b).filter(|(p, q)| (0..4).all(|c| (p[c] - q[c]).abs() <= 1e-12 * (1.0 + p[c].abs()))).count();
        assert_eq!(same, a.len(), "crop {crop}: {same} of {} pixels the same", a.len());
        let mut options = RenderOptions::new(Method::Path { max_depth: 7, rr_depth: 3, hide_emitters: false }, 1);
        options.kernel = Kernel::Auto;
        assert_eq!(render(&world, &options, &mut |_| true).expect("render").kernel, Kernel::Scalar);
    }
}

/// Mixed materials: the diffuse vertices on lanes (constant ρ, and a checkerboard ρ read
/// lane by lane), the others (conductor, dielectric, plastic) by the scalar vertex, in one
/// packet; on a scene of meshes only (triangle queries, the scalar hit made from the
/// triangle hit) and with a sphere and an instance (whole-hit queries); under the area
/// light alone (sampled on lanes) and with a point light and an environment (sampled lane
/// by lane by their own code, and met by escaping rays). Against the scalar kernel: the
/// per-pixel z-test, the 8×8 blocks and the image mean of the filter-importance film
/// (independent seeds, tolerances from the renders' own standard errors), a 2% bias
/// failing the image test; the same seed giving the same image to rounding.
#[test]
fn render_lanes_kernel_agrees_where_lane_and_scalar_vertices_meet_in_one_packet() {
    for (glass, instanced, lights) in [("cube", false, ""), ("sphere", true, ""), ("cube", false, MORE_LIGHTS), ("sphere", true, MORE_LIGHTS)] {
        let world = mixed_scene(glass, instanced, lights, false, true);
        let glass = if lights.is_empty() { glass.to_string() } else { format!("{glass} + point and environment") };
        let scalar = pixels(&render_spp(&world, Kernel::Scalar, Reconstruction::Sampled, 1, 2048), 1.0);
        let lanes_film = render_spp(&world, Kernel::Lanes, Reconstruction::Sampled, 2, 2048);
        let lanes = pixels(&lanes_film, 1.0);
        let pass = per_pixel_pass_fraction(&lanes, &scalar);
        let (block, image) = block_and_image_z(&lanes, &scalar, 40);
        let (_, image_biased) = block_and_image_z(&pixels(&lanes_film, 1.02), &scalar, 40);
        println!("{glass}: per pixel {pass:.5} pass; max block |z| {block:.2}, image |z| {image:.2}; × 1.02: {image_biased:.2}");
        assert!(pass >= 0.9975 && block < 5.0 && image < 5.0, "{glass}: per pixel {pass}, block {block}, image {image}");
        assert!(image_biased >= 5.0, "{glass}: a 2% bias must fail the image test: |z| {image_biased}");
        let a = pixels(&render_spp(&world, Kernel::Scalar, Reconstruction::Splat, 9, 16), 1.0);
        let b = pixels(&render_spp(&world, Kernel::Lanes, Reconstruction::Splat, 9, 16), 1.0);
        let close = a.iter().zip(&b).filter(|(p, q)| (0..4).all(|c| (p.0[c] - q.0[c]).abs() <= 1e-4 * (1.0 + p.0[c].abs()))).count();
        assert!(close as f64 >= 0.99 * a.len() as f64, "{glass}: same seed, {close} of {} pixels agree", a.len());
    }
}

/// Adaptive sampling on lanes: each active pixel from its own next sample, odd samples
/// into its pilot estimate (which decides when it has converged), with the independent and
/// the Sobol sampler (whose adaptive samples are two interleaved sequences): with the same
/// seed both kernels stop the same pixels at the same sample counts and give the same
/// image to rounding (a pixel whose test sits on the edge may part by a rounding).
#[test]
fn render_lanes_kernel_samples_adaptively_as_the_scalar_kernel() {
    let scene = Scene::cornell_box_with(&[("res".into(), "48".into())]).expect("built-in scene");
    let method = Method::from_scene(&scene.integrator).expect("method");
    let world = World::new(&scene).expect("world");
    for sampler in [montelux::render::SamplerType::Independent, montelux::render::SamplerType::Sobol] {
        let film = |kernel: Kernel| {
            let mut options = RenderOptions::new(method.clone(), 256);
            (options.seed, options.kernel, options.sampler) = (5, kernel, sampler);
            (options.adaptive, options.target_error, options.max_spp, options.target_fraction) = (true, Some(0.08), 256, 1.0);
            let out = render(&world, &options, &mut |_| true).expect("render");
            assert_eq!(out.kernel, if kernel == Kernel::Auto { Kernel::Lanes } else { kernel });
            out.film.pixel_values().collect::<Vec<_>>()
        };
        let (a, b) = (film(Kernel::Scalar), film(Kernel::Auto));
        let spp: Vec<u64> = a.iter().map(|p| p.count).collect();
        let (lo, hi) = (spp.iter().min().unwrap(), spp.iter().max().unwrap());
        assert!(lo < hi, "{sampler:?}: adaptive sampling stopped every pixel at {lo}");
        let same_spp = a.iter().zip(&b).filter(|(p, q)| p.count == q.count).count();
        let close = a.iter().zip(&b).filter(|(p, q)| (0..4).all(|c| (p.mean[c] - q.mean[c]).abs() <= 1e-4 * (1.0 + p.mean[c].abs()))).count();
        println!("{sampler:?}: spp {lo}..{hi}; the same spp in {same_spp}, the same value in {close} of {} pixels", a.len());
        assert!(same_spp as f64 >= 0.99 * a.len() as f64 && close as f64 >= 0.99 * a.len() as f64, "{sampler:?}: {same_spp} / {close} of {}", a.len());
    }
}

/// Sensors that draw their own rays on lanes: a thin lens (the lens point from the lane's
/// next numbers) and an irradiance meter on the floor (ray and weight from the sensor):
/// with the same seed, the image (the meter's one value) of the scalar kernel to rounding.
#[test]
fn render_lanes_kernel_takes_the_rays_of_sensors_that_draw_them() {
    let lens = mixed_xml("sphere", false, MORE_LIGHTS, false, true).replace(
        r#"<sensor type="perspective">"#,
        r#"<sensor type="thinlens"><float name="aperture_radius" value="0.2"/><float name="focus_distance" value="3.5"/>"#,
    );
    let meter = r#"<scene version="3.0.0"><integrator type="path"><integer name="max_depth" value="5"/></integrator>
        <shape type="rectangle"><transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/><translate value="0, -1, 0"/></transform>
          <bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf>
          <sensor type="irradiancemeter"><sampler type="independent"><integer name="sample_count" value="4"/></sampler><film type="hdrfilm"><integer name="width" value="1"/><integer name="height" value="1"/></film></sensor></shape>
        <shape type="cube"><transform name="to_world"><scale value="0.4"/></transform><bsdf type="diffuse"><rgb name="reflectance" value="0.5, 0.3, 0.2"/></bsdf></shape>
        <shape type="rectangle"><transform name="to_world"><scale value="0.5"/><rotate x="1" angle="90"/><translate value="0, 2, 0"/></transform><emitter type="area"><rgb name="radiance" value="5"/></emitter></shape>
        <emitter type="constant"><rgb name="radiance" value="0.2"/></emitter></scene>"#;
    for (name, xml, spp) in [("thinlens", lens, 16), ("irradiancemeter", meter.to_string(), 4096)] {
        let world = world_of(&xml);
        let film = |kernel: Kernel| {
            let mut options = RenderOptions::new(Method::Path { max_depth: 5, rr_depth: 3, hide_emitters: false }, spp);
            (options.seed, options.kernel) = (11, kernel);
            let out = render(&world, &options, &mut |_| true).expect("render");
            assert_eq!(out.kernel, kernel);
            pixels(&out.film, 1.0)
        };
        let (a, b) = (film(Kernel::Scalar), film(Kernel::Lanes));
        assert!(a.iter().any(|p| p.0[3] > 0.0), "{name}: black");
        let close = a.iter().zip(&b).filter(|(p, q)| (0..4).all(|c| (p.0[c] - q.0[c]).abs() <= 1e-4 * (1.0 + p.0[c].abs()))).count();
        assert!(close as f64 >= 0.99 * a.len() as f64, "{name}: same seed, {close} of {} pixels agree", a.len());
    }
}

/// Twosided diffuse surfaces seen from behind (the back material in the mirrored frame):
/// the lane kernel against the scalar one on a plane whose back faces the camera and a
/// light, by the per-pixel z-test and the block / image means of the filter-importance
/// film (independent seeds); the same seed gives the same image to rounding; and the back
/// is lit (a one-sided plane there is black, which the scalar kernel agrees with too).
#[test]
fn render_lanes_kernel_agrees_on_twosided_surfaces_seen_from_behind() {
    use montelux::scene::load_string;
    let world = |plane: &str| {
        let xml = format!(
            r#"<scene version="3.0.0"><integrator type="path"><integer name="max_depth" value="6"/></integrator>
            <sensor type="perspective"><float name="fov" value="50"/>
              <transform name="to_world"><lookat origin="0, 0, -4" target="0, 0, 0" up="0, 1, 0"/></transform>
              <sampler type="independent"><integer name="sample_count" value="2"/></sampler>
              <film type="hdrfilm"><integer name="width" value="48"/><integer name="height" value="40"/></film></sensor>
            <bsdf type="diffuse" id="grey"><rgb name="reflectance" value="0.6, 0.5, 0.4"/></bsdf>
            <bsdf type="twosided" id="two"><bsdf type="diffuse"><rgb name="reflectance" value="0.3, 0.7, 0.5"/></bsdf></bsdf>
            <shape type="rectangle"><transform name="to_world"><scale value="1.6"/></transform>{plane}</shape>
            <shape type="rectangle"><transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/><translate value="0, -1.2, 0"/></transform><ref id="grey"/></shape>
            <shape type="rectangle"><transform name="to_world"><scale value="0.5"/><rotate x="1" angle="90"/><translate value="0, 1.6, -1.5"/></transform>
              <emitter type="area"><rgb name="radiance" value="8"/></emitter></shape></scene>"#
        );
        World::new(&load_string(&xml, std::path::Path::new("."), &[]).unwrap_or_else(|e| panic!("{e}"))).unwrap_or_else(|e| panic!("{e}"))
    };
    let (two, one) = (world(r#"<ref id="two"/>"#), world(r#"<ref id="grey"/>"#));
    let method = Method::Path { max_depth: 6, rr_depth: 5, hide_emitters: false };
    let render_film = |w: &World, kernel: Kernel, reconstruction: Reconstruction, seed: u64| {
        let mut options = RenderOptions::new(method.clone(), 256);
        (options.seed, options.kernel, options.reconstruction) = (seed, kernel, reconstruction);
        render(w, &options, &mut |_| true).expect("render").film
    };
    let scalar = pixels(&render_film(&two, Kernel::Scalar, Reconstruction::Splat, 1), 1.0);
    let lanes = pixels(&render_film(&two, Kernel::Lanes, Reconstruction::Splat, 2), 1.0);
    let pass = per_pixel_pass_fraction(&lanes, &scalar);
    let (a, b) = (
        pixels(&render_film(&two, Kernel::Scalar, Reconstruction::Sampled, 3), 1.0),
        pixels(&render_film(&two, Kernel::Lanes, Reconstruction::Sampled, 4), 1.0),
    );
    let (block, image) = block_and_image_z(&b, &a, 48);
    println!("twosided: per pixel {pass:.5} pass; sampled film: max block |z| {block:.2}, image |z| {image:.2}");
    assert!(pass >= 0.9975 && block < 5.0 && image < 5.0, "per pixel {pass}, block {block}, image {image}");
    let same = |w: &World| {
        let (a, b) = (render_film(w, Kernel::Scalar, Reconstruction::Splat, 9).mean_rgb(), render_film(w, Kernel::Lanes, Reconstruction::Splat, 9).mean_rgb());
        assert!(a.iter().zip(&b).filter(|(x, y)| (**x - **y).abs() <= 1e-4 * (1.0 + y.abs())).count() as f64 >= 0.99 * a.len() as f64);
        a.iter().map(|&x| x as f64).sum::<f64>()
    };
    let (lit, dark) = (same(&two), same(&one));
    // the plane covers the middle of the image: its lit back must show
    assert!(lit > 1.3 * dark, "twosided back {lit} vs one-sided {dark}");
}

/// Every validation scene of the repository (scenes/validation) that the lane kernel runs
/// (the path integrator; direct by mis), rendered by both kernels with one seed: the same image to
/// rounding, whatever their shapes, materials, lights, sensors and films.
#[test]
fn render_lanes_kernel_agrees_on_every_validation_scene() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/validation");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("scenes/validation")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "xml"))
        .collect();
    files.sort();
    let mut ran = 0;
    for path in files {
        let scene = montelux::scene::load_file(&path, &[("spp".into(), "4".into())]).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let Ok(method) = Method::from_scene(&scene.integrator) else { continue };
        // direct by mis, one sample of each kind, runs on lanes as the path of depth 2: the
        // scalar kernel's path of depth 2 draws the same numbers (its `direct` draws a light
        // sample more at a smooth surface)
        let scalar_method = match method {
            Method::Path { .. } => method.clone(),
            Method::Direct { strategy: Strategy::Mis, heuristic: Heuristic::Power, emitter_samples: 1, bsdf_samples: 1, hide_emitters } => {
                Method::Path { max_depth: 2, rr_depth: i32::MAX, hide_emitters }
            }
            _ => continue,
        };
        let world = World::new(&scene).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let film = |method: &Method, kernel: Kernel| {
            let mut options = RenderOptions::new(method.clone(), 4);
            (options.seed, options.kernel) = (13, kernel);
            let out = render(&world, &options, &mut |_| true).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert_eq!(out.kernel, kernel);
            pixels(&out.film, 1.0)
        };
        let (a, b) = (film(&scalar_method, Kernel::Scalar), film(&method, Kernel::Lanes));
        let close = a.iter().zip(&b).filter(|(p, q)| (0..4).all(|c| (p.0[c] - q.0[c]).abs() <= 1e-4 * (1.0 + p.0[c].abs()))).count();
        println!("{}: {close} of {} pixels agree", path.display(), a.len());
        assert!(close as f64 >= 0.99 * a.len() as f64, "{}: same seed, {close} of {} pixels agree", path.display(), a.len());
        ran += 1;
    }
    assert!(ran >= 20, "only {ran} validation scenes ran on lanes");
}
