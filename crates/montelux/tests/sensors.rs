//! The projective cameras (scene/sensors/perspective.rs, orthographic.rs, thinlens.rs,
//! render/camera.rs) and the film's crop window (scene/films/hdrfilm.rs):
//!
//! - every camera's rays equal Mitsuba 3's `Sensor.sample_ray` for the same sensor XML, film
//!   position and aperture sample (tests/data/mitsuba_sensor_rays.txt, made by
//!   scripts/mitsuba_sensor_rays.py): every `fov_axis`, `focal_length`, principal-point
//!   offsets, clip planes, crops, a scaled orthographic camera, the thin lens. Tolerances
//!   are f32 rounding (a few ulps of the values' size), not statistical;
//! - thin lens closed forms: the focal plane is sharp (every aperture point sends a film
//!   point through the pinhole ray's point at depth F); at depth z the rays of one film
//!   point fill a disk of radius R·|1 − z/F| uniformly (E|Δ|² = r²/2 within 5 standard
//!   errors); a blurred edge rendered through the render loop equals the disk-chord
//!   closed form within 5 standard errors per pixel;
//! - a crop's pixels are the same pixels of the full render with the same seed (its samples
//!   follow the pixel's index in the full film): bit for bit with a box filter, and to
//!   float rounding inside the window with the gaussian one;
//! - bad input is refused with the parameter's name.

use glam::{Vec2, Vec3};
use montelux::geometry::Ray;
use montelux::render::{render, Method, RenderOptions, SamplerType, World};
use montelux::scene::{load_string, Scene};

fn scene(xml: &str) -> Scene {
    load_string(xml, std::path::Path::new("."), &[]).unwrap_or_else(|e| panic!("{e}\n{xml}"))
}

fn load_err(xml: &str) -> String {
    match load_string(xml, std::path::Path::new("."), &[]) {
        Ok(_) => panic!("loaded, expected an error: {xml}"),
        Err(e) => e.to_string(),
    }
}

/// The camera sample's ray at film position (x, y) (pixels of the full film) with aperture
/// sample u, as the render loop and `Method::radiance` form it.
fn camera_ray(world: &World, x: f32, y: f32, u: Vec2) -> Ray {
    let ray = world.camera.ray(x, y);
    match world.camera.sample(&ray, &[], &mut || u) {
        Some((r, w)) => {
            assert_eq!(w, 1.0);
            r
        }
        None => ray,
    }
}

#[test]
fn cameras_match_mitsuba_rays() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/mitsuba_sensor_rays.txt");
    let text = std::fs::read_to_string(&path).unwrap();
    let (mut world, mut crop, mut name, mut rays) = (None, [0f32; 4], String::new(), 0);
    let mut cases = 0;
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let (tag, rest) = line.split_once(' ').unwrap();
        match tag {
            "case" => {
                let w: Vec<&str> = rest.split(' ').collect();
                name = w[0].to_string();
                crop = [w[1], w[2], w[3], w[4]].map(|v| v.parse::<f32>().unwrap());
                cases += 1;
            }
            "xml" => {
                let s = scene(&format!(r#"<scene version="3.0.0">{rest}</scene>"#));
                let wd = World::new(&s).unwrap();
                assert_eq!(wd.size(), (crop[2] as u32, crop[3] as u32), "{name}: the rendered window is the crop");
                world = Some(wd);
            }
            "ray" => {
                let v: Vec<f32> = rest.split(' ').map(|t| t.parse().unwrap()).collect();
                let world = world.as_ref().unwrap();
                let (x, y) = (crop[0] + v[0] * crop[2], crop[1] + v[1] * crop[3]);
                let r = camera_ray(world, x, y, Vec2::new(v[2], v[3]));
                let (o, d, t_max) = (Vec3::new(v[4], v[5], v[6]), Vec3::new(v[7], v[8], v[9]), v[10]);
                let what = format!("{name} at {:?} aperture {:?}: montelux {r:?}, Mitsuba o {o} d {d} maxt {t_max}", &v[..2], &v[2..4]);
                assert!((r.o - o).length() <= 2e-5 * (1.0 + o.length()), "origin: {what}");
                assert!((r.d - d).length() <= 2e-5, "direction: {what}");
                assert!((r.t_max - t_max).abs() <= 2e-5 * t_max.abs().max(1.0), "maxt: {what}");
                rays += 1;
            }
            _ => panic!("{}: unknown line {line}", path.display()),
        }
    }
    assert!(cases >= 15 && rays >= 15 * 20, "{cases} cases, {rays} rays");
}

/// A thin-lens camera at `lookat` with aperture R and focus F, on a 48×32 film.
fn thinlens(radius: f32, focus: f32) -> World {
    let xml = format!(
        r#"<scene version="3.0.0"><sensor type="thinlens"><float name="fov" value="40"/>
        <float name="aperture_radius" value="{radius}"/><float name="focus_distance" value="{focus}"/>
        <transform name="to_world"><lookat origin="0.5, 1, -2" target="0, 0, 3" up="0, 1, 0"/></transform>
        <film type="hdrfilm"><integer name="width" value="48"/><integer name="height" value="32"/></film></sensor></scene>"#
    );
    World::new(&scene(&xml)).unwrap()
}

/// Where `ray` crosses camera-space depth z (camera at `origin` looking along unit `axis`).
fn at_depth(ray: &Ray, origin: Vec3, axis: Vec3, z: f32) -> Vec3 {
    let t = (z - (ray.o - origin).dot(axis)) / ray.d.dot(axis);
    ray.o + ray.d * t
}

fn film_points() -> Vec<(f32, f32)> {
    (0..9).flat_map(|i| (0..7).map(move |j| (0.5 + i as f32 * 5.9, 0.3 + j as f32 * 5.2))).collect()
}

fn apertures(n: usize, seed: u64) -> Vec<Vec2> {
    let mut rng = montelux::mc::rng::Pcg32::for_sample(seed, 0, 0);
    (0..n).map(|_| Vec2::new(rng.next_f32(), rng.next_f32())).collect()
}

#[test]
fn thinlens_focal_plane_is_sharp() {
    let (radius, focus) = (0.3, 4.0);
    let world = thinlens(radius, focus);
    let (origin, axis) = (Vec3::new(0.5, 1.0, -2.0), Vec3::new(-0.5, -1.0, 5.0).normalize());
    let mut spread = 0f32;
    for (x, y) in film_points() {
        let pinhole = at_depth(&world.camera.ray(x, y), origin, axis, focus);
        for u in apertures(64, (x * 100.0 + y) as u64) {
            let r = camera_ray(&world, x, y, u);
            spread = spread.max((at_depth(&r, origin, axis, focus) - pinhole).length());
        }
    }
    // f32 rounding at a distance of ~4; an aperture of 0.3 out of focus would spread ≥ 0.1
    assert!(spread < 2e-5 * focus, "rays of one film point spread {spread} on the focal plane");
}

#[test]
fn thinlens_circle_of_confusion_is_a_uniform_disk_of_radius_r_times_one_minus_z_over_f() {
    let (radius, focus) = (0.3f32, 4.0f32);
    let world = thinlens(radius, focus);
    let (origin, axis) = (Vec3::new(0.5, 1.0, -2.0), Vec3::new(-0.5, -1.0, 5.0).normalize());
    for (z, (x, y)) in [(2.0f32, (10.3, 7.7)), (9.0, (40.1, 25.5)), (0.7, (24.0, 16.0))] {
        let r_coc = (radius * (1.0 - z / focus)).abs();
        let pinhole = at_depth(&world.camera.ray(x, y), origin, axis, z);
        let n = 20_000;
        let (mut s, mut s2, mut mean) = (0f64, 0f64, glam::DVec3::ZERO);
        let mut max = 0f32;
        for u in apertures(n, z.to_bits() as u64) {
            let off = at_depth(&camera_ray(&world, x, y, u), origin, axis, z) - pinhole;
            // the offset lies in the plane of depth z
            assert!(off.dot(axis).abs() < 1e-4, "off the plane: {off}");
            let q = off.length_squared() as f64;
            s += q;
            s2 += q * q;
            mean += off.as_dvec3();
            max = max.max(off.length());
        }
        let nf = n as f64;
        let (m, var) = (s / nf, s2 / nf - (s / nf).powi(2));
        let want = (r_coc as f64).powi(2) / 2.0;
        assert!(max <= r_coc * (1.0 + 1e-4) + 1e-6, "depth {z}: offset {max} beyond the circle of confusion {r_coc}");
        assert!(max >= 0.95 * r_coc, "depth {z}: offsets reach only {max} of {r_coc}");
        assert!((m - want).abs() <= 5.0 * (var / nf).sqrt(), "depth {z}: E|Δ|² = {m} ± {}, want r²/2 = {want}", (var / nf).sqrt());
        // centred: each component's mean within 5σ (σ² = r²/4 / n per component)
        let sigma = (r_coc as f64) / 2.0 / nf.sqrt();
        assert!((mean / nf).abs().max_element() <= 5.0 * sigma, "depth {z}: mean offset {}", mean / nf);
    }
}

#[test]
fn thinlens_with_a_vanishing_aperture_is_the_perspective_camera() {
    let film = r#"<film type="hdrfilm"><integer name="width" value="40"/><integer name="height" value="24"/></film>"#;
    let look = r#"<transform name="to_world"><lookat origin="1, 0, 2" target="0, 0.3, -1" up="0, 1, 0"/></transform>"#;
    let cam = |plugin: &str, extra: &str| {
        let xml = format!(
            r#"<scene version="3.0.0"><sensor type="{plugin}"><float name="fov" value="35"/><string name="fov_axis" value="y"/><float name="near_clip" value="0.1"/>{extra}{look}{film}</sensor></scene>"#
        );
        World::new(&scene(&xml)).unwrap()
    };
    let p = cam("perspective", "");
    for r in [0.0, 1e-7] {
        let t = cam("thinlens", &format!(r#"<float name="aperture_radius" value="{r}"/><float name="focus_distance" value="3"/>"#));
        for (x, y) in film_points() {
            for u in apertures(4, 3) {
                let (a, b) = (p.camera.ray(x * 0.8, y * 0.7), camera_ray(&t, x * 0.8, y * 0.7, u));
                assert!((a.o - b.o).length() < 2e-6 && (a.d - b.d).length() < 2e-6 && (a.t_max - b.t_max).abs() < 1e-6 * a.t_max, "{a:?} vs {b:?}");
            }
        }
    }
}

/// Fraction of the unit disk with x > d.
fn disk_beyond(d: f64) -> f64 {
    let d = d.clamp(-1.0, 1.0);
    (d.acos() - d * (1.0 - d * d).sqrt()) / std::f64::consts::PI
}

#[test]
fn thinlens_blurs_an_edge_as_the_disk_chord_closed_form() {
    // An emitting half-plane x < 0 (camera space) at depth z = 2, facing the camera at the
    // origin (looking +z), radiance L; F = 4, R = 0.5: the circle of confusion at z is
    // s = R·|1 − z/F| = 0.25 (about 5 pixels of 0.09 at that depth). A film point X ∈ [0,1] sees, through the lens centre, the
    // point x(X) = (1 − 2X)·tan(fov/2)·z of the plane, and through aperture point a the
    // point x(X) + a_x·(1 − z/F): emitting with probability P(a_x/R > x/s) = G(x/s), the
    // fraction of the unit disk beyond a chord. A 1-pixel-high film with a box filter: pixel
    // i is L times the mean of G over X ∈ [i/W, (i+1)/W] (midpoint rule, 4000 points).
    let (w, l, z, focus, radius, fov) = (16usize, 3.0f64, 2.0f64, 4.0f64, 0.5f64, 40.0f64);
    let xml = format!(
        r#"<scene version="3.0.0"><integrator type="path"><integer name="max_depth" value="1"/></integrator>
        <sensor type="thinlens"><float name="fov" value="{fov}"/><float name="aperture_radius" value="{radius}"/><float name="focus_distance" value="{focus}"/>
          <sampler type="independent"/>
          <film type="hdrfilm"><integer name="width" value="{w}"/><integer name="height" value="1"/><rfilter type="box"/></film></sensor>
        <shape type="rectangle"><transform name="to_world"><scale value="50, 100, 1"/><rotate y="1" angle="180"/><translate value="-50, 0, {z}"/></transform>
          <emitter type="area"><rgb name="radiance" value="{l}"/></emitter></shape></scene>"#
    );
    let world = World::new(&scene(&xml)).unwrap();
    let mut o = RenderOptions::new(Method::Path { max_depth: 1, rr_depth: 5, hide_emitters: false }, 40_000);
    o.seed = 11;
    let out = render(&world, &o, &mut |_| true).unwrap();
    let (mean, se) = (out.film.mean_rgb(), out.film.stderr_rgb());
    let s = radius * (1.0 - z / focus);
    let t = (0.5 * fov.to_radians()).tan();
    let mut blurred = 0;
    for i in 0..w {
        let k = 4000;
        let want = l
            * (0..k)
                .map(|j| {
                    let x_film = (i as f64 + (j as f64 + 0.5) / k as f64) / w as f64;
                    disk_beyond((1.0 - 2.0 * x_film) * t * z / s)
                })
                .sum::<f64>()
            / k as f64;
        let (m, e) = (mean[3 * i] as f64, se[3 * i] as f64);
        assert!((m - want).abs() <= 5.0 * e + 1e-6, "pixel {i}: {m} ± {e}, closed form {want}");
        if want > 0.01 * l && want < 0.99 * l {
            blurred += 1;
        }
    }
    // the pinhole would blur only the one pixel the edge crosses
    assert!(blurred >= 4, "only {blurred} pixels in the blur");
}

/// A small scene on a `w`×`h` film with `film_extra` (crop, filter) rendered at `spp`.
fn render_small(film_extra: &str, sampler: SamplerType, seed: u64) -> (Vec<f32>, (u32, u32)) {
    let xml = format!(
        r#"<scene version="3.0.0"><integrator type="path"><integer name="max_depth" value="3"/></integrator>
        <sensor type="perspective"><float name="fov" value="50"/>
          <transform name="to_world"><lookat origin="0, 1, 4" target="0, 0, 0" up="0, 1, 0"/></transform>
          <film type="hdrfilm"><integer name="width" value="24"/><integer name="height" value="18"/>{film_extra}</film></sensor>
        <emitter type="constant"><rgb name="radiance" value="0.8, 0.9, 1.0"/></emitter>
        <shape type="rectangle"><transform name="to_world"><rotate x="1" angle="-90"/><scale value="3"/></transform>
          <bsdf type="diffuse"><rgb name="reflectance" value="0.6, 0.4, 0.3"/></bsdf></shape>
        <shape type="sphere"><point name="center" x="0.3" y="0.6" z="0"/><float name="radius" value="0.6"/>
          <bsdf type="diffuse"><rgb name="reflectance" value="0.2, 0.5, 0.7"/></bsdf></shape></scene>"#
    );
    let s = scene(&xml);
    let world = World::new(&s).unwrap();
    let mut o = RenderOptions::new(Method::from_scene(&s.integrator).unwrap(), 16);
    o.seed = seed;
    o.sampler = sampler;
    o.threads = Some(2);
    let out = render(&world, &o, &mut |_| true).unwrap();
    (out.film.mean_rgb(), world.size())
}

#[test]
fn a_crop_renders_the_same_pixels_as_the_full_film() {
    let crop = r#"<integer name="crop_offset_x" value="7"/><integer name="crop_offset_y" value="5"/><integer name="crop_width" value="11"/><integer name="crop_height" value="9"/>"#;
    for sampler in SamplerType::ALL {
        // box filter: each pixel only its own samples, the same numbers: bit for bit
        let (full, (fw, _)) = render_small(r#"<rfilter type="box"/>"#, sampler, 5);
        let (cropped, size) = render_small(&format!(r#"{crop}<rfilter type="box"/>"#), sampler, 5);
        assert_eq!(size, (11, 9));
        for y in 0..9 {
            for x in 0..11 {
                for c in 0..3 {
                    let (a, b) = (cropped[(y * 11 + x) * 3 + c], full[((y + 5) * fw as usize + x + 7) * 3 + c]);
                    assert_eq!(a.to_bits(), b.to_bits(), "{sampler}: crop pixel ({x}, {y}) channel {c}: {a} vs {b}");
                }
            }
        }
        // gaussian (radius 2 px): the pixels 2 or more inside the window get the same splats
        let (full, _) = render_small("", sampler, 6);
        let (cropped, _) = render_small(crop, sampler, 6);
        let mut edge_differs = false;
        for y in 0..9 {
            for x in 0..11 {
                for c in 0..3 {
                    let (a, b) = (cropped[(y * 11 + x) * 3 + c], full[((y + 5) * fw as usize + x + 7) * 3 + c]);
                    if (2..9).contains(&x) && (2..7).contains(&y) {
                        assert!((a - b).abs() <= 1e-6 * b.abs().max(1e-3), "{sampler}: crop pixel ({x}, {y}) channel {c}: {a} vs {b}");
                    } else {
                        edge_differs |= a != b;
                    }
                }
            }
        }
        // at the window's edge the splats from outside it are missing (Mitsuba's film, no
        // sample_border): the test would not see a crop that rendered the full film
        assert!(edge_differs, "{sampler}: the crop's edge pixels equal the full film's");
    }
}

const FILM_64: &str = r#"<integer name="width" value="64"/><integer name="height" value="48"/>"#;

#[test]
fn crop_windows_outside_the_film_are_refused_naming_the_parameter() {
    let film = |extra: &str| format!(r#"<scene version="3.0.0"><sensor type="perspective"><film type="hdrfilm">{FILM_64}{extra}</film></sensor></scene>"#);
    let e = load_err(&film(r#"<integer name="crop_offset_x" value="60"/><integer name="crop_width" value="8"/>"#));
    assert!(e.contains("crop_offset_x") && e.contains("crop_width") && e.contains("68") && e.contains("\"width\" 64"), "{e}");
    let e = load_err(&film(r#"<integer name="crop_height" value="49"/>"#));
    assert!(e.contains("crop_height") && e.contains("\"height\" 48"), "{e}");
    let e = load_err(&film(r#"<integer name="crop_offset_y" value="48"/>"#));
    assert!(e.contains("crop_offset_y"), "{e}");
    let e = load_err(&film(r#"<integer name="crop_width" value="0"/>"#));
    assert!(e.contains("crop_width") && e.contains("positive"), "{e}");
    let e = load_err(&film(r#"<integer name="crop_offset_x" value="-1"/>"#));
    assert!(e.contains("crop_offset_x"), "{e}");
    // the window touching the film's corner is fine
    let s = scene(&film(
        r#"<integer name="crop_offset_x" value="60"/><integer name="crop_width" value="4"/><integer name="crop_offset_y" value="47"/><integer name="crop_height" value="1"/>"#,
    ));
    assert_eq!(World::new(&s).unwrap().size(), (4, 1));
}

#[test]
fn thinlens_and_perspective_refuse_bad_parameters_by_name() {
    let cam =
        |plugin: &str, extra: &str| format!(r#"<scene version="3.0.0"><sensor type="{plugin}">{extra}<film type="hdrfilm">{FILM_64}</film></sensor></scene>"#);
    let e = load_err(&cam("thinlens", ""));
    assert!(e.contains("aperture_radius"), "{e}");
    let e = load_err(&cam("thinlens", r#"<float name="aperture_radius" value="-0.1"/>"#));
    assert!(e.contains("aperture_radius") && e.contains("-0.1"), "{e}");
    for f in ["0", "-2"] {
        let e = load_err(&cam("thinlens", &format!(r#"<float name="aperture_radius" value="0.1"/><float name="focus_distance" value="{f}"/>"#)));
        assert!(e.contains("focus_distance"), "{e}");
    }
    let scaled = r#"<transform name="to_world"><scale value="2"/></transform>"#;
    for (plugin, extra) in [("perspective", ""), ("thinlens", r#"<float name="aperture_radius" value="0.1"/>"#)] {
        let e = load_err(&cam(plugin, &format!("{extra}{scaled}")));
        assert!(e.contains("to_world") && e.contains("scale"), "{plugin}: {e}");
    }
    // a reflection is rigid (Mitsuba 0.x scenes flip x so), and orthographic takes a scale
    let flip = r#"<transform name="to_world"><scale x="-1"/><lookat origin="0, 0, 5" target="0, 0, 0"/></transform>"#;
    scene(&cam("perspective", flip));
    scene(&cam("thinlens", &format!(r#"<float name="aperture_radius" value="0.1"/>{flip}"#)));
    scene(&cam("orthographic", scaled));
    let e = load_err(&cam("thinlens", r#"<float name="aperture_radius" value="0.1"/><string name="fov_axis" value="z"/><float name="fov" value="30"/>"#));
    assert!(e.contains("fov_axis"), "{e}");
    let e =
        load_err(&cam("thinlens", r#"<float name="aperture_radius" value="0.1"/><float name="fov" value="30"/><string name="focal_length" value="30mm"/>"#));
    assert!(e.contains("fov") && e.contains("focal_length"), "{e}");
    // the summary (`montelux info`) names the camera
    let s = scene(&cam("thinlens", r#"<float name="aperture_radius" value="0.1"/><float name="fov" value="30"/>"#));
    let text = s.summary().to_string();
    assert!(text.contains("camera     thinlens") && text.contains("aperture radius 0.1, focus distance 10000"), "{text}");
    let s = scene(&format!(
        r#"<scene version="3.0.0"><sensor type="perspective"><film type="hdrfilm">{FILM_64}<integer name="crop_offset_x" value="8"/><integer name="crop_width" value="16"/></film></sensor></scene>"#
    ));
    let text = s.summary().to_string();
    assert!(text.contains("film       64×48, crop 16×48 at (8, 0), gaussian filter"), "{text}");
}

#[test]
fn batch_refuses_what_it_cannot_render_by_name() {
    let persp = r#"<sensor type="perspective"><float name="fov" value="30"/></sensor>"#;
    let batch = |inner: &str, film: &str| format!(r#"<scene version="3.0.0"><sensor type="batch">{inner}<film type="hdrfilm">{film}</film></sensor></scene>"#);
    let e = load_err(&batch("", FILM_64));
    assert!(e.contains("at least one nested <sensor>"), "{e}");
    let e = load_err(&batch(&format!("{persp}{persp}{persp}"), FILM_64));
    assert!(e.contains("\"width\" (64)") && e.contains("multiple") && e.contains("(3)"), "{e}");
    let e = load_err(&batch(r#"<sensor type="thinlens"><float name="aperture_radius" value="0.1"/></sensor>"#, FILM_64));
    assert!(e.contains("thinlens") && e.contains("not supported"), "{e}");
    let e = load_err(&batch(persp, &format!(r#"{FILM_64}<integer name="crop_width" value="32"/>"#)));
    assert!(e.contains("crop"), "{e}");
    // a sensor nested in any other sensor stays an error
    let e = load_err(&format!(r#"<scene version="3.0.0"><sensor type="perspective">{persp}</sensor></scene>"#));
    assert!(e.contains("a sensor takes one <film> and one <sampler>"), "{e}");
    // two halves: the summary names the batch, the world renders the whole film
    let s = scene(&batch(&format!("{persp}{persp}"), FILM_64));
    assert!(s.summary().to_string().contains("camera     batch"), "{}", s.summary());
    assert_eq!(World::new(&s).unwrap().size(), (64, 48));
}
