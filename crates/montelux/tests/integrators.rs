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
        (r#"<integrator type="aov"><string name="aovs" value="a:albedo"/></integrator>"#, "albedo"),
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
