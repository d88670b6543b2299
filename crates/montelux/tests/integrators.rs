//! The `depth`, `aov` and `moment` integrators (scene/integrators/, render/aov.rs,
//! render/outputs.rs) rendered through the normal render path (`RenderRequest`, as both
//! faces do) and checked against closed forms. Tolerances: |mean − truth| ≤ 5σ (σ the
//! pixel's own standard error) plus a few ulps of f32 where every sample is exact (σ = 0).
//! Pixel means are compared with the closed form averaged over the pixel by a 300 × 300
//! midpoint rule (box filter: a pixel is the plain mean of its own samples).

use montelux::image::Image;
use montelux::render::{render, RenderOutput, RenderRequest, World};
use montelux::scene::load_string;

const FOV: f64 = 40.0;

/// A `w`×`h` perspective camera at the origin looking down +z (Mitsuba's `lookat`), box filter.
fn sensor(w: u32, h: u32) -> String {
    format!(
        r#"<sensor type="perspective"><float name="fov" value="{FOV}"/><string name="fov_axis" value="x"/>
           <transform name="to_world"><lookat origin="0, 0, 0" target="0, 0, 1" up="0, 1, 0"/></transform>
           <sampler type="independent"><integer name="sample_count" value="4"/></sampler>
           <film type="hdrfilm"><integer name="width" value="{w}"/><integer name="height" value="{h}"/><rfilter type="box"/></film></sensor>"#
    )
}

fn scene_xml(integrator: &str, body: &str, w: u32, h: u32) -> String {
    format!(r#"<scene version="3.0.0">{integrator}{}{body}</scene>"#, sensor(w, h))
}

/// Render with the scene's own integrator (its further films too).
fn render_scene(xml: &str, spp: u32, seed: u64) -> RenderOutput {
    let scene = load_string(xml, std::path::Path::new("."), &[]).unwrap_or_else(|e| panic!("{e}"));
    let world = World::new(&scene).unwrap_or_else(|e| panic!("{e}"));
    let o = RenderRequest { spp: Some(spp), seed: Some(seed), ..Default::default() }.resolve(&world).unwrap_or_else(|e| panic!("{e}"));
    render(&world, &o, &mut |_| true).unwrap()
}

/// Channel `name` of the image, row-major.
fn channel(img: &Image, name: &str) -> Vec<f64> {
    let k = img.channel_index(name).unwrap_or_else(|| panic!("no channel {name} in {:?}", img.channels));
    (0..img.height).flat_map(|y| (0..img.width).map(move |x| (x, y))).map(|(x, y)| img.get(x, y, k) as f64).collect()
}

/// The screen-plane point (u, v) (z = 1) of film position (fx, fy) ∈ [0, 1]²: +u is the
/// image's left (Mitsuba's camera x is `up × dir`), +v its top.
fn screen(fx: f64, fy: f64, w: u32, h: u32) -> (f64, f64) {
    let a = (FOV.to_radians() / 2.0).tan();
    let b = a * h as f64 / w as f64;
    (a * (1.0 - 2.0 * fx), b * (1.0 - 2.0 * fy))
}

/// The mean and variance of f(u, v) over pixel (x, y).
fn pixel_mean(x: u32, y: u32, w: u32, h: u32, f: impl Fn(f64, f64) -> f64) -> (f64, f64) {
    const N: usize = 300;
    let (mut sum, mut sq) = (0.0, 0.0);
    for i in 0..N {
        for j in 0..N {
            let fx = (x as f64 + (i as f64 + 0.5) / N as f64) / w as f64;
            let fy = (y as f64 + (j as f64 + 0.5) / N as f64) / h as f64;
            let (u, v) = screen(fx, fy, w, h);
            let v = f(u, v);
            sum += v;
            sq += v * v;
        }
    }
    let mean = sum / (N * N) as f64;
    (mean, (sq / (N * N) as f64 - mean * mean).max(0.0))
}

/// Every pixel of `name` within 5σ (+ 2e-6 relative) of the pixel mean of `f`; σ the
/// larger of the pixel's standard error and the true one (the quadrature's variance over
/// n samples: a pixel whose samples all missed a sliver of the sphere has σ̂ = 0).
fn check_pixels(img: &Image, name: &str, f: impl Fn(f64, f64) -> f64 + Copy) {
    let (w, h) = (img.width as u32, img.height as u32);
    let (mean, se, n) = (channel(img, name), channel(img, &format!("stderr.{name}")), channel(img, "spp"));
    for y in 0..h {
        for x in 0..w {
            let p = (y * w + x) as usize;
            let (want, var) = pixel_mean(x, y, w, h, f);
            let tol = 5.0 * se[p].max((var / n[p]).sqrt()) + 2e-6 * want.abs() + 1e-6;
            assert!((mean[p] - want).abs() <= tol, "{name} pixel ({x}, {y}): {} ± {} vs {want}", mean[p], se[p]);
        }
    }
}

const PLANE: &str = r#"<shape type="rectangle"><transform name="to_world"><scale value="100"/><translate z="5"/></transform></shape>"#;
const SPHERE: &str = r#"<shape type="sphere"><point name="center" value="0, 0, 5"/><float name="radius" value="1"/></shape>"#;

/// Mitsuba's perspective camera starts its rays on the near plane z = near_clip (default
/// 0.01): t along (u, v, 1)/|·| is the distance from the origin less near_clip·|(u, v, 1)|.
const NEAR: f64 = 0.01;

/// t along (u, v, 1) to the plane z = 5.
fn plane_depth(u: f64, v: f64) -> f64 {
    (5.0 - NEAR) * (1.0 + u * u + v * v).sqrt()
}

/// t along (u, v, 1) to the unit sphere at (0, 0, 5); 0 for a miss.
fn sphere_depth(u: f64, v: f64) -> f64 {
    let len = (1.0 + u * u + v * v).sqrt();
    let b = 5.0 / len;
    let disc = b * b - 24.0;
    if disc < 0.0 {
        0.0
    } else {
        b - disc.sqrt() - NEAR * len
    }
}

#[test]
fn depth_of_a_plane_and_a_sphere_matches_the_closed_form() {
    let out = render_scene(&scene_xml(r#"<integrator type="depth"/>"#, PLANE, 4, 4), 256, 1);
    let img = out.to_image(true).unwrap();
    assert_eq!(img.channels, ["R", "G", "B", "stderr.R", "stderr.G", "stderr.B", "spp"]);
    for c in ["R", "G", "B"] {
        check_pixels(&img, c, plane_depth);
    }
    assert_eq!(channel(&img, "R"), channel(&img, "B"), "depth is written to R, G and B alike");

    let out = render_scene(&scene_xml(r#"<integrator type="depth"/>"#, SPHERE, 8, 8), 1024, 2);
    let img = out.to_image(true).unwrap();
    check_pixels(&img, "G", sphere_depth);
    // the corner pixels miss the sphere: exactly 0 with no error
    assert_eq!((channel(&img, "G")[0], channel(&img, "stderr.G")[0]), (0.0, 0.0));
}

#[test]
fn aovs_of_a_known_quad_match_the_closed_form() {
    let quad = r#"<shape type="rectangle"><transform name="to_world"><scale value="10"/><translate z="5"/></transform></shape>"#;
    let aovs = "dd.y:depth,pos:position,n:geo_normal,sh:sh_normal,uv:uv,dpdu:dp_du,dpdv:dp_dv,i:prim_index,s:shape_index";
    let (w, h) = (4, 3);
    let out = render_scene(&scene_xml(&format!(r#"<integrator type="aov"><string name="aovs" value="{aovs}"/></integrator>"#), quad, w, h), 256, 3);
    let img = out.to_image(true).unwrap();
    let names: Vec<&str> = img.channels.iter().map(String::as_str).filter(|n| !n.starts_with("stderr.")).collect();
    assert_eq!(
        names,
        [
            "R", "G", "B", "dd.y.T", "pos.X", "pos.Y", "pos.Z", "n.X", "n.Y", "n.Z", "sh.X", "sh.Y", "sh.Z", "uv.U", "uv.V", "dpdu.X", "dpdu.Y", "dpdu.Z",
            "dpdv.X", "dpdv.Y", "dpdv.Z", "i.I", "s.I", "spp"
        ]
    );
    // closed forms: the plane z = 5 seen through (u, v, 1)
    check_pixels(&img, "dd.y.T", plane_depth);
    check_pixels(&img, "pos.X", |u, _| 5.0 * u);
    check_pixels(&img, "pos.Y", |_, v| 5.0 * v);
    // Mitsuba's rectangle: uv = (x + 1)/2, (y + 1)/2 of its local [-1, 1]²; ∂p/∂u = (20, 0, 0), ∂p/∂v = (0, 20, 0)
    check_pixels(&img, "uv.U", |u, _| 0.5 + 5.0 * u / 20.0);
    check_pixels(&img, "uv.V", |_, v| 0.5 + 5.0 * v / 20.0);
    // constant over the quad: exact
    for (name, want) in [
        ("pos.Z", 5.0),
        ("n.X", 0.0),
        ("n.Y", 0.0),
        ("n.Z", 1.0),
        ("sh.Z", 1.0),
        ("dpdu.X", 20.0),
        ("dpdu.Y", 0.0),
        ("dpdv.Y", 20.0),
        ("dpdv.Z", 0.0),
        ("s.I", 1.0),
        ("R", 0.0),
        ("G", 0.0),
    ] {
        for (p, v) in channel(&img, name).into_iter().enumerate() {
            assert!((v - want).abs() <= 1e-5 * want.abs().max(1.0), "{name} pixel {p}: {v} vs {want}");
        }
    }
    for v in channel(&img, "i.I") {
        assert!((0.0..=1.0).contains(&v), "the quad's two triangles: {v}");
    }
    // a miss is 0 in every AOV
    let out =
        render_scene(&scene_xml(r#"<integrator type="aov"><string name="aovs" value="p:position,n:geo_normal,s:shape_index"/></integrator>"#, "", 2, 2), 8, 3);
    let img = out.to_image(true).unwrap();
    for name in ["p.X", "p.Z", "n.Z", "s.I", "stderr.p.Z"] {
        assert!(channel(&img, name).iter().all(|&v| v == 0.0), "{name}");
    }
}

#[test]
fn aov_films_see_the_samples_of_their_nested_integrator() {
    let body = r#"<emitter type="constant"><rgb name="radiance" value="0.4, 0.5, 0.6"/></emitter>
        <shape type="sphere"><point name="center" value="0, 0, 5"/><float name="radius" value="1"/><bsdf type="diffuse"/></shape>"#;
    let aov = r#"<integrator type="aov"><string name="aovs" value="d:depth"/><integrator type="path" name="img"><integer name="max_depth" value="3"/></integrator></integrator>"#;
    let out = render_scene(&scene_xml(aov, body, 8, 8), 64, 5);
    let img = out.to_image(true).unwrap();
    let path = render_scene(&scene_xml(r#"<integrator type="path"><integer name="max_depth" value="3"/></integrator>"#, body, 8, 8), 64, 5);
    let path = path.to_image(true).unwrap();
    let depth = render_scene(&scene_xml(r#"<integrator type="depth"/>"#, body, 8, 8), 64, 5).to_image(true).unwrap();
    for c in ["R", "G", "B", "stderr.R", "spp"] {
        assert_eq!(channel(&img, c), channel(&path, c), "{c}: the aov's R G B are its nested path tracer's, bit for bit");
    }
    assert_eq!(channel(&img, "img.G"), channel(&path, "G"));
    assert_eq!(channel(&img, "d.T"), channel(&depth, "R"), "the depth AOV is the depth integrator's image, bit for bit");
    assert_eq!(channel(&img, "stderr.d.T"), channel(&depth, "stderr.R"));
}

/// Mitsuba's sRGB → XYZ.
fn xyz(rgb: [f64; 3]) -> [f64; 3] {
    montelux::scene::color::srgb_to_xyz(rgb)
}

#[test]
fn moment_of_a_constant_radiance_has_no_variance() {
    let c = [0.2, 0.5, 0.8];
    let body = format!(r#"<emitter type="constant"><rgb name="radiance" value="{}, {}, {}"/></emitter>"#, c[0], c[1], c[2]);
    let out = render_scene(&scene_xml(r#"<integrator type="moment"><integrator type="path" name="p"/></integrator>"#, &body, 3, 2), 16, 1);
    let img = out.to_image(true).unwrap();
    let want = xyz(c);
    for (k, axis) in ["X", "Y", "Z"].iter().enumerate() {
        let (m1, m2) = (channel(&img, &format!("p.{axis}")), channel(&img, &format!("m2_p.{axis}")));
        for p in 0..m1.len() {
            assert!((m1[p] - want[k]).abs() <= 1e-6, "p.{axis}: {} vs {}", m1[p], want[k]);
            assert!((m2[p] - want[k] * want[k]).abs() <= 1e-6, "m2_p.{axis}: {} vs {}", m2[p], want[k] * want[k]);
            assert!((m2[p] - m1[p] * m1[p]).abs() <= 1e-6, "variance of a constant");
        }
    }
}

#[test]
fn moment_agrees_with_montelux_own_variance() {
    let body = r#"<emitter type="constant"><rgb name="radiance" value="0.4, 0.5, 0.6"/></emitter>
        <shape type="sphere"><point name="center" value="0, 0, 5"/><float name="radius" value="1"/><bsdf type="diffuse"/></shape>"#;
    let (w, h, n) = (6, 6, 64u32);
    let out = render_scene(&scene_xml(r#"<integrator type="moment"><integrator type="path"/></integrator>"#, body, w, h), n, 9);
    let img = out.to_image(true).unwrap();
    let path = render_scene(&scene_xml(r#"<integrator type="path"/>"#, body, w, h), n, 9).to_image(true).unwrap();
    for c in ["R", "G", "B", "stderr.G"] {
        assert_eq!(channel(&img, c), channel(&path, c), "{c}: moment's image is its nested integrator's");
    }
    let (r, g, b) = (channel(&path, "R"), channel(&path, "G"), channel(&path, "B"));
    let mut checked = 0;
    for (k, axis) in ["X", "Y", "Z"].iter().enumerate() {
        let m1 = channel(&img, &format!("_arg_0.{axis}"));
        let m2 = channel(&img, &format!("m2__arg_0.{axis}"));
        let se = channel(&img, &format!("stderr._arg_0.{axis}"));
        for p in 0..m1.len() {
            // the first moment is M·(mean RGB)
            let want = xyz([r[p], g[p], b[p]])[k];
            assert!((m1[p] - want).abs() <= 1e-5 * want.abs().max(1e-3), "{axis} pixel {p}: {} vs {want}", m1[p]);
            // a box-filtered pixel is a plain mean: m2 − m1² = Σ(x − x̄)²/n = (n − 1)·stderr²
            let biased = m2[p] - m1[p] * m1[p];
            let own = (n as f64 - 1.0) * se[p] * se[p];
            assert!((biased - own).abs() <= 2e-3 * own + 1e-6 * m2[p], "{axis} pixel {p}: m2 − m1² = {biased} vs (n − 1)σ² = {own}");
            checked += usize::from(own > 0.0);
        }
    }
    assert!(checked > 30, "only {checked} noisy pixels");
}

#[test]
fn bad_integrators_are_refused_with_their_line() {
    let load = |xml: &str| load_string(xml, std::path::Path::new("scene.xml"), &[]).map(|_| ()).unwrap_err().to_string();
    let e = load(
        r#"<scene version="3.0.0">
        <integrator type="aov"><string name="aovs" value="a:depth,b:normal"/></integrator></scene>"#,
    );
    assert!(e.contains("unknown AOV type \"normal\"") && e.contains(":2"), "{e}");
    let e = load(r#"<scene version="3.0.0"><integrator type="aov"/></scene>"#);
    assert!(e.contains("aovs"), "{e}");
    let e = load(r#"<scene version="3.0.0"><integrator type="depth"><integer name="max_depth" value="3"/></integrator></scene>"#);
    assert!(e.contains("max_depth") && e.contains("unreferenced"), "{e}");
    let e = load(r#"<scene version="3.0.0"><integrator type="moment"/></scene>"#);
    assert!(e.contains("nested"), "{e}");
    let e = load(r#"<scene version="3.0.0"><integrator type="moment"><bsdf type="diffuse"/></integrator></scene>"#);
    assert!(e.contains("integrator"), "{e}");
    // read, refused at render time
    for (integrator, want) in [
        (r#"<integrator type="aov"><string name="aovs" value="a:duv_dx"/></integrator>"#, "ray differentials"),
        (r#"<integrator type="moment"><integrator type="aov"><string name="aovs" value="a:depth"/></integrator></integrator>"#, "nested in \"moment\""),
        (r#"<integrator type="stokes"/>"#, "stokes"),
        (r#"<integrator type="aov"><string name="aovs" value="a:depth"/><integrator type="ptracer"/></integrator>"#, "ptracer\" integrator nested"),
    ] {
        let scene = load_string(&scene_xml(integrator, "", 2, 2), std::path::Path::new("."), &[]).unwrap_or_else(|e| panic!("{e}"));
        let world = World::new(&scene).unwrap();
        let e = RenderRequest { spp: Some(2), ..Default::default() }.resolve(&world).unwrap_err().to_string();
        assert!(e.contains(want), "{e}");
    }
}

/// The `albedo` AOV against Mitsuba 3.9.1 (llvm_ad_rgb, 16 passes of 1024 spp, box filter;
/// the reference's standard error from the spread of the passes): a checkerboard `diffuse`
/// floor, a `roughconductor` (Mitsuba's default π·eval(wi, n)), a `blendbsdf` of
/// `roughplastic` (its diffuse_reflectance) and `roughdielectric` (π·eval), a `principled`
/// (base_color) and a smooth `dielectric` cube (0). Values from /tmp scripts of the ptr
/// helper: `integrator.render(...)` then the film's `alb.R/G/B` channels.
#[test]
fn aov_albedo_matches_mitsuba() {
    const XML: &str = r#"<scene version="3.0.0">
    <integrator type="aov"><string name="aovs" value="alb:albedo"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="50"/>
        <transform name="to_world"><lookat origin="0, 1.5, 4" target="0, 0.3, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="64"/></sampler>
        <film type="hdrfilm"><integer name="width" value="12"/><integer name="height" value="8"/><rfilter type="box"/></film>
    </sensor>
    <shape type="rectangle"><transform name="to_world"><scale value="3, 3, 1"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse"><texture type="checkerboard" name="reflectance"><rgb name="color0" value="0.1, 0.2, 0.3"/><rgb name="color1" value="0.8, 0.7, 0.2"/><transform name="to_uv"><scale x="4" y="4"/></transform></texture></bsdf></shape>
    <shape type="sphere"><point name="center" x="-1.1" y="0.5" z="0"/><float name="radius" value="0.5"/>
        <bsdf type="roughconductor"><float name="alpha" value="0.4"/></bsdf></shape>
    <shape type="sphere"><point name="center" x="0" y="0.5" z="0"/><float name="radius" value="0.5"/>
        <bsdf type="blendbsdf"><float name="weight" value="0.3"/>
            <bsdf type="roughplastic"><rgb name="diffuse_reflectance" value="0.2, 0.6, 0.3"/></bsdf>
            <bsdf type="roughdielectric"><float name="alpha" value="0.3"/></bsdf></bsdf></shape>
    <shape type="sphere"><point name="center" x="1.1" y="0.5" z="0"/><float name="radius" value="0.5"/>
        <bsdf type="principled"><rgb name="base_color" value="0.9, 0.4, 0.1"/></bsdf></shape>
    <shape type="cube"><transform name="to_world"><scale value="0.3"/><translate x="0.6" y="0.3" z="1.2"/></transform>
        <bsdf type="dielectric"/></shape>
</scene>
"#;
    const MITSUBA_ALBEDO: [f32; 288] = [
        0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000,
        0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000,
        0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.005112, 0.005112, 0.005112, 0.060109, 0.060109, 0.060109,
        0.003810, 0.003810, 0.003810, 0.000000, 0.000000, 0.000000, 0.012572, 0.037574, 0.018822, 0.012365, 0.036957, 0.018513, 0.000000, 0.000000, 0.000000,
        0.012085, 0.005371, 0.001343, 0.141229, 0.062769, 0.015692, 0.013403, 0.005957, 0.001489, 0.000000, 0.000000, 0.000000, 0.013283, 0.011892, 0.004934,
        0.616316, 0.616316, 0.616316, 1.148984, 1.148984, 1.148984, 0.642249, 0.642249, 0.642249, 0.052768, 0.126183, 0.062559, 0.148698, 0.422699, 0.217198,
        0.148720, 0.422738, 0.217224, 0.048597, 0.118650, 0.061525, 0.702081, 0.312036, 0.078009, 0.900001, 0.400000, 0.100000, 0.701916, 0.311963, 0.077991,
        0.007739, 0.005566, 0.004810, 0.395345, 0.398482, 0.238900, 1.038895, 1.038926, 1.038956, 1.498369, 1.498369, 1.498369, 1.111415, 1.111415, 1.111415,
        0.261307, 0.417865, 0.242979, 0.164381, 0.444381, 0.234381, 0.164365, 0.444365, 0.234365, 0.296610, 0.390190, 0.193719, 0.794421, 0.353076, 0.088269,
        0.834961, 0.371094, 0.092773, 0.899982, 0.400055, 0.100018, 0.471356, 0.424646, 0.217340, 0.610559, 0.564685, 0.227063, 0.676494, 0.653148, 0.494694,
        0.950162, 0.944284, 0.914896, 0.612808, 0.618661, 0.557205, 0.534172, 0.540124, 0.225058, 0.177405, 0.421437, 0.225191, 0.208246, 0.442489, 0.221079,
        0.038114, 0.068566, 0.042840, 0.000000, 0.000000, 0.000000, 0.044604, 0.019824, 0.004956, 0.503241, 0.297314, 0.150177, 0.291107, 0.336505, 0.272699,
        0.233343, 0.295245, 0.280951, 0.636108, 0.582935, 0.223413, 0.680414, 0.614582, 0.217084, 0.466150, 0.461536, 0.247693, 0.226123, 0.290088, 0.281982,
        0.223260, 0.288043, 0.282391, 0.679730, 0.614093, 0.217181, 0.101099, 0.091345, 0.032324, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000,
        0.208130, 0.241797, 0.197925, 0.670160, 0.607257, 0.218549, 0.155243, 0.239459, 0.292108, 0.100000, 0.200000, 0.300000, 0.160327, 0.243091, 0.291382,
        0.772570, 0.680408, 0.203918, 0.800000, 0.700000, 0.200000, 0.800000, 0.700000, 0.200000, 0.100000, 0.200000, 0.300000, 0.021680, 0.043359, 0.065039,
        0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.000000, 0.659375, 0.576953, 0.164844, 0.741339, 0.658100, 0.208380, 0.610645, 0.564746, 0.227051,
        0.606885, 0.562061, 0.227588, 0.373010, 0.395008, 0.260999, 0.292645, 0.337604, 0.272479, 0.294098, 0.338641, 0.272272, 0.290594, 0.336139, 0.272772,
        0.610730, 0.564807, 0.227039, 0.596368, 0.531964, 0.173883, 0.583594, 0.510645, 0.145898, 0.375488, 0.362335, 0.176453, 0.266620, 0.315381, 0.267316,
        0.288501, 0.334644, 0.273071,
    ];
    const MITSUBA_ALBEDO_STDERR: [f32; 288] = [
        0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00,
        0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00,
        0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00,
        2.582e-04, 2.582e-04, 2.582e-04, 9.648e-04, 9.648e-04, 9.648e-04, 2.183e-04, 2.183e-04, 2.183e-04, 0.000e+00, 0.000e+00, 0.000e+00, 3.384e-04,
        1.011e-03, 5.065e-04, 3.412e-04, 1.019e-03, 5.107e-04, 0.000e+00, 0.000e+00, 0.000e+00, 9.374e-04, 4.166e-04, 1.042e-04, 2.691e-03, 1.196e-03,
        2.990e-04, 1.026e-03, 4.560e-04, 1.140e-04, 0.000e+00, 0.000e+00, 0.000e+00, 5.910e-04, 5.128e-04, 1.602e-04, 3.505e-03, 3.505e-03, 3.505e-03,
        1.991e-03, 1.991e-03, 1.991e-03, 4.255e-03, 4.255e-03, 4.255e-03, 8.986e-04, 1.893e-03, 9.779e-04, 1.947e-04, 5.197e-04, 2.745e-04, 2.354e-04,
        6.637e-04, 3.406e-04, 8.079e-04, 1.645e-03, 9.490e-04, 3.201e-03, 1.423e-03, 3.557e-04, 0.000e+00, 0.000e+00, 0.000e+00, 2.494e-03, 1.108e-03,
        2.771e-04, 4.954e-04, 2.779e-04, 3.281e-04, 2.366e-03, 1.728e-03, 7.003e-04, 2.526e-03, 2.525e-03, 2.525e-03, 3.112e-04, 3.112e-04, 3.112e-04,
        1.963e-03, 1.963e-03, 1.963e-03, 2.540e-03, 1.584e-03, 6.159e-04, 4.851e-05, 4.852e-05, 4.851e-05, 5.665e-05, 5.665e-05, 5.666e-05, 3.513e-03,
        1.918e-03, 5.234e-04, 2.053e-03, 9.125e-04, 2.281e-04, 1.887e-03, 8.386e-04, 2.096e-04, 9.841e-06, 2.952e-05, 9.841e-06, 2.951e-03, 2.040e-03,
        4.288e-04, 3.357e-03, 2.398e-03, 4.796e-04, 3.042e-03, 3.054e-03, 3.746e-03, 2.616e-03, 2.628e-03, 2.861e-03, 2.664e-03, 2.463e-03, 2.661e-03,
        2.686e-03, 1.415e-03, 2.229e-04, 1.331e-03, 9.137e-04, 2.068e-04, 1.480e-03, 8.407e-04, 1.810e-04, 9.258e-04, 1.357e-03, 7.904e-04, 0.000e+00,
        0.000e+00, 0.000e+00, 1.528e-03, 6.789e-04, 1.697e-04, 3.222e-03, 1.017e-03, 9.660e-04, 2.776e-03, 1.983e-03, 3.966e-04, 2.395e-03, 1.711e-03,
        3.422e-04, 1.734e-03, 1.239e-03, 2.478e-04, 1.634e-03, 1.167e-03, 2.334e-04, 3.780e-03, 2.700e-03, 5.400e-04, 2.827e-03, 2.019e-03, 4.038e-04,
        2.005e-03, 1.432e-03, 2.865e-04, 2.528e-03, 1.805e-03, 3.611e-04, 2.086e-03, 1.823e-03, 6.074e-04, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00,
        0.000e+00, 0.000e+00, 1.899e-03, 1.594e-03, 1.157e-03, 1.624e-03, 1.160e-03, 2.320e-04, 1.318e-03, 9.416e-04, 1.883e-04, 0.000e+00, 0.000e+00,
        0.000e+00, 1.650e-03, 1.179e-03, 2.358e-04, 1.161e-03, 8.290e-04, 1.658e-04, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00,
        0.000e+00, 0.000e+00, 0.000e+00, 3.055e-04, 6.109e-04, 9.164e-04, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 0.000e+00, 2.124e-03,
        1.859e-03, 5.310e-04, 1.785e-03, 1.275e-03, 2.550e-04, 2.187e-03, 1.562e-03, 3.124e-04, 2.246e-03, 1.604e-03, 3.208e-04, 2.740e-03, 1.957e-03,
        3.914e-04, 2.568e-03, 1.834e-03, 3.668e-04, 2.792e-03, 1.994e-03, 3.988e-04, 2.447e-03, 1.748e-03, 3.496e-04, 2.754e-03, 1.967e-03, 3.934e-04,
        2.242e-03, 1.841e-03, 5.678e-04, 3.082e-03, 2.697e-03, 7.706e-04, 2.904e-03, 2.450e-03, 9.499e-04, 2.133e-03, 1.548e-03, 4.610e-04, 1.888e-03,
        1.349e-03, 2.697e-04,
    ];

    let out = render_scene(XML, 1024, 1);
    let img = out.to_image(true).unwrap();
    let (mut worst, mut n) = (0.0f64, 0);
    for (c, name) in ["R", "G", "B"].iter().enumerate() {
        let (v, s) = (channel(&img, &format!("alb.{name}")), channel(&img, &format!("stderr.alb.{name}")));
        for i in 0..v.len() {
            let (m, ms) = (MITSUBA_ALBEDO[i * 3 + c] as f64, MITSUBA_ALBEDO_STDERR[i * 3 + c] as f64);
            let se = (s[i].max(0.0).powi(2) + ms * ms).sqrt();
            let d = (v[i] - m).abs();
            if se == 0.0 {
                assert!(d < 1e-5, "pixel {i} alb.{name}: {} vs Mitsuba's {m} (no variance)", v[i]);
            } else {
                worst = worst.max(d / se);
                n += 1;
            }
        }
    }
    eprintln!("albedo AOV vs Mitsuba: max |z| {worst:.2} over {n} pixel channels with variance");
    assert!(n > 50 && worst < 5.0, "max |z| {worst}");
}

/// `moment`'s films of its first nested integrator (its XYZ and XYZ², render/companion.rs)
/// are filled in the main film's own passes from the same samples: the same films, to the
/// bit, as passes of their own (a runner that renders them so), with the scalar kernel,
/// splatting (Gaussian) and box films, one or two nested integrators (the second's films
/// still passes of their own); with the lane kernel on the main film, the same to rounding.
#[test]
fn moment_fills_its_films_in_the_main_films_passes() {
    use montelux::render::flushes::Flushes;
    use montelux::render::lanes::Kernel;
    use montelux::render::render_loop::render_with;
    use montelux::render::spans::{LocalRunner, PassRunner};
    use montelux::render::{Film, RenderError, RenderOptions};

    /// The local runner, its companion films left to passes of their own.
    struct Separate<'a>(LocalRunner<'a>);
    impl PassRunner for Separate<'_> {
        fn run(&mut self, options: &RenderOptions, film_index: usize, film: &mut Film, flushes: &Flushes, from: u32, until: u32) -> Result<u64, RenderError> {
            self.0.run(options, film_index, film, flushes, from, until)
        }
    }
    let body = r#"<emitter type="constant"><rgb name="radiance" value="0.4, 0.5, 0.6"/></emitter>
        <shape type="sphere"><point name="center" value="0, 0, 5"/><float name="radius" value="1"/><bsdf type="roughplastic"/></shape>
        <shape type="rectangle"><transform name="to_world"><scale value="3"/><translate value="0, 0, 7"/></transform><bsdf type="diffuse"/></shape>
        <shape type="rectangle"><transform name="to_world"><rotate x="1" angle="90"/><translate value="0, 2, 5"/></transform>
          <emitter type="area"><rgb name="radiance" value="3"/></emitter></shape>"#;
    let integrators = [
        r#"<integrator type="moment"><integrator type="path" name="p"/></integrator>"#,
        r#"<integrator type="moment"><integrator type="path" name="p"><integer name="max_depth" value="3"/></integrator><integrator type="direct" name="d"/></integrator>"#,
    ];
    for (integrator, splat, kernel) in [(0, true, Kernel::Scalar), (0, false, Kernel::Scalar), (1, true, Kernel::Scalar), (0, true, Kernel::Lanes)] {
        let mut xml = scene_xml(integrators[integrator], body, 12, 10);
        if splat {
            xml = xml.replace(r#"<rfilter type="box"/>"#, r#"<rfilter type="gaussian"/>"#);
        }
        let scene = load_string(&xml, std::path::Path::new("."), &[]).unwrap_or_else(|e| panic!("{e}"));
        let world = World::new(&scene).unwrap_or_else(|e| panic!("{e}"));
        let mut o = RenderRequest { spp: Some(8), seed: Some(3), ..Default::default() }.resolve(&world).unwrap_or_else(|e| panic!("{e}"));
        o.kernel = kernel;
        let one_here = render(&world, &o, &mut |_| true).unwrap();
        o.kernel = Kernel::Scalar;
        let mut separate = Separate(LocalRunner { world: &world, lane_scene: None, pool: None, windows: Vec::new() });
        let apart = render_with(&world, &o, Some(&mut separate), None, &mut |_| true).unwrap();
        assert_eq!(one_here.films.len(), apart.films.len());
        let (a, b) = (one_here.to_image(true).unwrap(), apart.to_image(true).unwrap());
        assert_eq!(a.channels, b.channels);
        let mut noisy = 0;
        for name in a.channels.iter().filter(|c| c.contains('.') || c.len() == 1) {
            let (x, y) = (channel(&a, name), channel(&b, name));
            if kernel == Kernel::Scalar {
                assert_eq!(x, y, "{name}: one pass and passes of their own differ ({integrator}, splat {splat})");
            } else {
                assert!(x.iter().zip(&y).all(|(p, q)| (p - q).abs() <= 1e-4 * (1.0 + q.abs())), "{name}: lanes' companions differ beyond rounding");
            }
            noisy += x.iter().filter(|v| **v != 0.0).count();
        }
        assert!(noisy > 100, "an image of zeros");
    }
}
