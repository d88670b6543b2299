//! Tests of the Mitsuba XML loader: one small inline scene per feature, the shared scenes,
//! and malformed inputs.

use std::path::{Path, PathBuf};

use glam::{Mat4, Vec3};

use crate::geometry::TriangleMesh;

use super::*;
use crate::scene::bsdf::conductor::named_conductor;
use crate::scene::bsdf::diffuse::Diffuse;
use crate::scene::bsdf::microfacet::MicrofacetType;
use crate::scene::color::{spectrum_to_rgb, SpectrumRole};
use crate::scene::sensor::Camera;
use crate::scene::settings::{ParamValue, SamplerKind};
use crate::scene::texture::{downcast, Color, Scalar};
use crate::scene::textures::bitmap::{BitmapTexture, FilterType, WrapMode};
use crate::scene::textures::mesh_attribute::MeshAttribute;
use crate::scene::{Emitter, Material};

/// Scene BSDF `i`'s material, or the message of why it cannot be evaluated.
fn material(s: &Scene, i: usize) -> Result<Material, String> {
    s.bsdfs[i].material.clone().map_err(|u| u.what)
}

/// The material a `diffuse` of reflectance `spectrum` builds (the colour converted as Mitsuba
/// 3's RGB variants do).
fn diffuse_of(spectrum: &Spectrum) -> Result<Material, String> {
    spectrum_to_rgb(spectrum, SpectrumRole::Reflectance)
        .map(|c| Material::Diffuse(Diffuse { reflectance: Color::Constant(Vec3::from(c)) }))
        .map_err(|e| format!("diffuse reflectance: {e}; this spectrum"))
}

fn constant(spectrum: &Spectrum, role: SpectrumRole) -> Color {
    Color::Constant(Vec3::from(spectrum_to_rgb(spectrum, role).unwrap()))
}

/// The shared validation set, or None (the test skips, visibly) in a plain clone.
#[track_caller]
fn shared_dir() -> Option<String> {
    montelux_testdata::shared_scenes().map(|p| p.display().to_string())
}

fn scene(body: &str) -> SceneResult<Scene> {
    load_string(&format!("<scene version=\"3.0.0\">{body}</scene>"), Path::new("."), &[])
}

fn ok(body: &str) -> Scene {
    scene(body).unwrap_or_else(|e| panic!("{e}"))
}

fn err(body: &str) -> String {
    match scene(body) {
        Ok(_) => panic!("expected an error for {body}"),
        Err(e) => e.to_string(),
    }
}

fn close(a: Mat4, b: Mat4) -> bool {
    a.to_cols_array().iter().zip(b.to_cols_array()).all(|(x, y)| (x - y).abs() < 1e-5)
}

fn cam_matrix(s: &Scene) -> Mat4 {
    s.sensor.camera.to_world().matrix
}

fn sensor_with(transform: &str) -> Scene {
    // orthographic: a projective camera that allows a scale (perspective refuses one)
    ok(&format!("<sensor type=\"orthographic\"><transform name=\"to_world\">{transform}</transform></sensor>"))
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("montelux-xml-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn p(k: &str, v: &str) -> (String, String) {
    (k.to_string(), v.to_string())
}

#[test]
fn cornell_box_builtin_matches_its_file() {
    let s = Scene::cornell_box();
    let sum = s.summary();
    assert_eq!(sum.shapes, 8);
    assert_eq!(sum.triangles, 6 * 2 + 2 * 12);
    assert_eq!(sum.emitters, 1);
    assert_eq!(sum.emitters_by_kind.get("area"), Some(&1));
    assert_eq!((sum.width, sum.height, sum.spp), (256, 256, 64));
    assert!((sum.x_fov.unwrap() - 39.3077).abs() < 1e-4);
    assert_eq!((sum.integrator.as_str(), sum.max_depth), ("path", 8));
    assert_eq!(sum.rfilter, "gaussian");
    assert_eq!(sum.camera_origin, [0.0, 0.0, 3.9]);
    assert!((Vec3::from(sum.camera_direction) - Vec3::NEG_Z).length() < 1e-6);
    // the emitter is on the light rectangle, which has it back
    let Ok(Emitter::Area(area)) = &s.emitters[0].emitter else { panic!() };
    let shape = s.shapes.iter().position(|sh| sh.emitter == Some(0)).unwrap();
    assert_eq!(s.shapes[shape].id.as_deref(), Some("light"));
    assert_eq!(area.radiance, Color::Constant(Vec3::new(18.387, 13.9873, 6.75357)));
    assert_eq!(s.bsdfs.len(), 3);
    let text = sum.to_string();
    assert!(text.contains("36") && text.contains("256×256") && text.contains("64 spp"), "{text}");
    // same as the shared file, and the defaults can be overridden
    if let Some(shared) = montelux_testdata::shared("cornell-box/scene.xml") {
        assert_eq!(load_file(&shared, &[]).unwrap().summary().triangles, 36);
    }
    let o = Scene::cornell_box_with(&[p("spp", "16"), p("res", "32"), p("max_depth", "-1")]).unwrap();
    assert_eq!((o.sensor.film.width, o.sensor.sampler.sample_count, o.integrator.max_depth()), (32, 16, -1));
    // a parameter the scene does not declare is an error naming it and those it declares
    // (issue 22; Mitsuba 3: "Found unused parameters")
    let e = Scene::cornell_box_with(&[p("spp", "16"), p("unused", "1")]).unwrap_err().to_string();
    assert!(e.contains("unused parameter $unused=\"1\"") && e.contains("spp, res, max_depth") && !e.contains("$spp="), "{e}");
}

#[test]
fn transforms_match_hand_computed_matrices() {
    // each operation applies after the previous ones: T = T3 · T2 · T1
    let s = sensor_with(r#"<scale value="2"/><rotate z="1" angle="90"/><translate x="1" y="2" z="3"/>"#);
    let want = Mat4::from_cols_array_2d(&[[0.0, 2.0, 0.0, 0.0], [-2.0, 0.0, 0.0, 0.0], [0.0, 0.0, 2.0, 0.0], [1.0, 2.0, 3.0, 1.0]]);
    assert!(close(cam_matrix(&s), want), "{:?}", cam_matrix(&s));
    // scale with partial components defaults to 1, translate to 0; value with 3 numbers
    let s = sensor_with(r#"<scale x="3"/><translate value="0, 0, -1"/><translate y="5"/>"#);
    let want = Mat4::from_cols_array_2d(&[[3.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 5.0, -1.0, 1.0]]);
    assert!(close(cam_matrix(&s), want));
    // matrix is row-major; 9 values fill the upper-left 3×3
    let s = sensor_with(r#"<matrix value="1 0 0 4  0 1 0 5  0 0 1 6  0 0 0 1"/>"#);
    assert!(close(cam_matrix(&s), Mat4::from_translation(Vec3::new(4.0, 5.0, 6.0))));
    let s = sensor_with(r#"<matrix value="0 -1 0 1 0 0 0 0 1"/>"#);
    let want = Mat4::from_cols_array_2d(&[[0.0, 1.0, 0.0, 0.0], [-1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]);
    assert!(close(cam_matrix(&s), want));
    // rotate about an axis given as value (normalised); lookat: columns left, up, forward, origin
    let s = sensor_with(r#"<rotate value="0 0 5" angle="-90"/>"#);
    assert!((s.sensor.camera.to_world().vector(Vec3::X) - Vec3::NEG_Y).length() < 1e-6);
    let s = sensor_with(r#"<lookat origin="1, 2, 3" target="1, 2, 0" up="0, 1, 0"/>"#);
    let want = Mat4::from_cols_array_2d(&[[-1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [1.0, 2.0, 3.0, 1.0]]);
    assert!(close(cam_matrix(&s), want), "{:?}", cam_matrix(&s));
    // lookat without up gets one
    let s = sensor_with(r#"<lookat origin="0,0,0" target="0,0,1"/>"#);
    assert!((s.sensor.camera.direction() - Vec3::Z).length() < 1e-6);
    // shapes are transformed at load: a rectangle scaled and moved
    let s = ok(r#"<shape type="rectangle"><transform name="to_world"><scale value="2, 3, 1"/><translate z="1"/></transform></shape>"#);
    let Shape::Mesh(m) = &s.shapes[0].shape else { panic!() };
    assert!(m.mesh().positions.contains(&Vec3::new(2.0, 3.0, 1.0)));
    for bad in [
        r#"<rotate angle="10"/>"#,
        r#"<scale value="0"/>"#,
        r#"<matrix value="1 2 3"/>"#,
        r#"<translate x="1" value="2"/>"#,
        r#"<lookat origin="0,0,0" target="0,0,0"/>"#,
        r#"<float name="a" value="1"/>"#,
    ] {
        let e = scene(&format!("<sensor type=\"perspective\"><transform name=\"to_world\">{bad}</transform></sensor>")).unwrap_err();
        assert_eq!(e.line, Some(1), "{e}");
    }
}

#[test]
fn defaults_params_and_overrides() {
    let xml = r#"<scene version="3.0.0"><default name="spp" value="8"/><default name="spp" value="99"/>
        <default name="sp" value="1"/><default name="kind" value="direct"/>
        <integrator type="$kind"/>
        <sensor type="perspective"><sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm"><integer name="width" value="$sp$sp"/><integer name="height" value="2"/></film></sensor></scene>"#;
    let s = load_string(xml, Path::new("."), &[]).unwrap();
    assert_eq!((s.sensor.sampler.sample_count, s.sensor.film.width, s.integrator.name()), (8, 11, "direct"));
    let s = load_string(xml, Path::new("."), &[p("spp", "3"), p("kind", "path")]).unwrap();
    assert_eq!((s.sensor.sampler.sample_count, s.integrator.name()), (3, "path"));
    let e = load_string(xml, Path::new("."), &[p("spp", "3"), p("never", "x")]).unwrap_err().to_string();
    assert!(e.contains("unused parameter $never=\"x\"") && e.contains("spp, sp, kind"), "{e}");
    let e = err(r#"<integrator type="path"><integer name="max_depth" value="$depth"/></integrator>"#);
    assert!(e.contains("$depth") && e.contains("<string>:1"), "{e}");
}

#[test]
fn include_path_and_cycles() {
    let d = temp_dir("include");
    std::fs::create_dir_all(d.join("sub/meshes")).unwrap();
    std::fs::write(
        d.join("sub/part.xml"),
        r#"<scene version="2.0.0"><default name="w" value="7"/><bsdf type="diffuse" id="b"/><shape type="cube"><ref id="b"/></shape></scene>"#,
    )
    .unwrap();
    std::fs::write(d.join("sub/bsdf.xml"), r#"<bsdf version="3.0.0" type="conductor"/>"#).unwrap();
    std::fs::write(
        d.join("main.xml"),
        r#"<scene version="3.0.0"><include filename="sub/part.xml"/>
        <shape type="sphere"><include filename="sub/bsdf.xml"/></shape>
        <sensor type="perspective"><film type="hdrfilm"><integer name="width" value="$w"/></film></sensor></scene>"#,
    )
    .unwrap();
    let s = load_file(&d.join("main.xml"), &[]).unwrap();
    assert_eq!((s.shapes.len(), s.bsdfs.len(), s.sensor.film.width), (2, 2, 7));
    assert!(matches!(material(&s, s.shapes[1].bsdf.unwrap()), Ok(Material::Conductor(_))));
    // cycle a → b → a
    std::fs::write(d.join("a.xml"), r#"<scene version="3.0.0"><include filename="b.xml"/></scene>"#).unwrap();
    std::fs::write(
        d.join("b.xml"),
        r#"<scene version="3.0.0">
        <include filename="a.xml"/></scene>"#,
    )
    .unwrap();
    let e = load_file(&d.join("a.xml"), &[]).unwrap_err();
    assert!(e.to_string().contains("cyclic include") && e.line == Some(2), "{e}");
    assert!(e.file.as_ref().unwrap().ends_with("b.xml"));
    // <path> adds a search folder for relative filenames
    std::fs::write(d.join("sub/meshes/r.obj"), "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3\nf 1 3 4\n").unwrap();
    std::fs::write(
        d.join("p.xml"),
        r#"<scene version="3.0.0"><path value="sub"/><shape type="obj"><string name="filename" value="meshes/r.obj"/></shape></scene>"#,
    )
    .unwrap();
    assert_eq!(load_file(&d.join("p.xml"), &[]).unwrap().summary().triangles, 2);
    let e = scene(r#"<path value="/nonexistent/folder"/>"#).unwrap_err();
    assert!(e.message.contains("not found"));
    let e = scene(r#"<include filename="nope.xml"/>"#).unwrap_err();
    assert!(e.message.contains("nope.xml"));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn refs_ids_and_moment() {
    // forward reference, named ref to a texture, shared bsdf
    let s = ok(r#"<shape type="cube"><ref id="later"/></shape>
        <texture type="checkerboard" id="tex"/>
        <bsdf type="diffuse" id="later"><ref name="reflectance" id="tex"/></bsdf>
        <shape type="sphere"><ref id="later"/></shape>
        <integrator type="moment"><integrator type="direct"><integer name="emitter_samples" value="2"/></integrator></integrator>"#);
    assert_eq!(s.shapes[0].bsdf, s.shapes[1].bsdf);
    assert_eq!(s.bsdfs.len(), 1);
    assert_eq!(material(&s, 0), Ok(Material::Diffuse(Diffuse { reflectance: Color::Texture(0) })));
    let Integrator::Moment(m) = &s.integrator else { panic!("{:?}", s.integrator) };
    assert!(matches!(&m.nested[..], [(name, Integrator::Direct(d))] if name == "_arg_0" && (d.emitter_samples, d.bsdf_samples) == (2, 1)), "{m:?}");
    let e = err(r#"<shape type="cube"><ref id="nothing"/></shape>"#);
    assert!(e.contains("undefined id \"nothing\""), "{e}");
    let e = err(r#"<bsdf type="diffuse" id="a"/><bsdf type="diffuse" id="a"/>"#);
    assert!(e.contains("duplicate id"), "{e}");
    let e = err(r#"<bsdf type="twosided" id="x"><ref id="x"/></bsdf>"#);
    assert!(e.contains("cycle"), "{e}");
    // shapegroup / instance: the group's shapes once (in its object space), instances by
    // reference with their to_world, in declaration order among the scene's shapes
    let s = ok(r#"<shape type="disk"/><shape type="shapegroup" id="g"><shape type="cube"/><shape type="sphere" id="ball"><float name="radius" value="0.5"/>
          <bsdf type="conductor"/></shape></shape>
        <shape type="instance" id="i0"><ref id="g"/><transform name="to_world"><translate x="10"/></transform></shape>
        <shape type="rectangle"/>
        <shape type="instance"><ref id="g"/><transform name="to_world"><scale x="2" y="1" z="3"/></transform></shape>"#);
    assert_eq!(s.shapes.len(), 2);
    assert_eq!((s.groups.len(), s.groups[0].shapes.len(), s.groups[0].id.as_deref()), (1, 2, Some("g")));
    let Shape::Sphere(sp) = &s.groups[0].shapes[1].shape else { panic!() };
    assert!(sp.center == Vec3::ZERO && (sp.radius - 0.5).abs() < 1e-6);
    assert_eq!(s.groups[0].shapes[1].id.as_deref(), Some("ball"));
    assert!(s.groups[0].shapes[1].bsdf.is_some() && s.groups[0].shapes[0].bsdf.is_none());
    assert_eq!(s.instances.len(), 2);
    let (a, b) = (&s.instances[0], &s.instances[1]);
    assert_eq!((a.group, a.shapes_before, a.id.as_deref(), b.shapes_before), (0, 1, Some("i0"), 2));
    assert_eq!(a.to_world.point(Vec3::ZERO), Vec3::new(10.0, 0.0, 0.0));
    assert_eq!(b.to_world.point(Vec3::ONE), Vec3::new(2.0, 1.0, 3.0));
    let sum = s.summary();
    assert_eq!((sum.shapes, sum.shapes_by_kind.get("instance"), sum.triangles), (4, Some(&2), 12 + 2));
    let grouped: Vec<_> = sum.grouped_shapes_by_kind.iter().map(|(k, v)| (k.as_str(), *v)).collect();
    assert_eq!((sum.groups, grouped), (1, vec![("mesh", 1), ("sphere", 1)]));
    assert!(sum.to_string().contains("groups     1 shapegroup(s) of 2 shapes in all (1 mesh, 1 sphere)"), "{sum}");
    // refused as Mitsuba refuses them: emitters and instances inside groups, groups inside groups
    for (xml, want) in [
        (r#"<shape type="shapegroup" id="g"><shape type="sphere"><emitter type="area"/></shape></shape>"#, "area emitters"),
        (r#"<shape type="shapegroup" id="h"/><shape type="shapegroup" id="g"><shape type="instance"><ref id="h"/></shape></shape>"#, "nested"),
        (r#"<shape type="shapegroup" id="g"><shape type="shapegroup" id="h"/></shape>"#, "nested"),
        (r#"<shape type="instance"/>"#, "needs a <ref"),
        (r#"<bsdf type="diffuse" id="b"/><shape type="instance"><ref id="b"/></shape>"#, "reference to a shapegroup"),
        (r#"<shape type="shapegroup" id="g"/><shape type="instance"><ref id="g"/><ref id="g"/></shape>"#, "exactly one"),
        (r#"<shape type="shapegroup" id="g"/><shape type="instance"><ref id="g"/><float name="radius" value="1"/></shape>"#, "radius"),
    ] {
        let e = err(xml);
        assert!(e.contains(want), "{xml}: {e}");
    }
}

#[test]
fn legacy_camel_case_is_upgraded() {
    let xml = r#"<scene version="0.6.0"><integrator type="path"><integer name="maxDepth" value="3"/><integer name="rrDepth" value="2"/></integrator>
        <sensor type="perspective"><string name="fovAxis" value="y"/><float name="fov" value="40"/>
          <transform name="toWorld"><translate x="1"/></transform>
          <sampler type="ldsampler"><integer name="sampleCount" value="16"/></sampler>
          <film type="hdrfilm"><integer name="width" value="200"/><integer name="height" value="100"/></film></sensor>
        <shape type="cube"><bsdf type="diffuse"><rgb name="diffuseReflectance" value="0.2"/></bsdf></shape>
        <shape type="sphere"><bsdf type="dielectric"><string name="intIOR" value="water"/></bsdf></shape></scene>"#;
    let s = load_string(xml, Path::new("."), &[]).unwrap();
    let Integrator::Path(p) = &s.integrator else { panic!() };
    assert_eq!((p.max_depth, p.rr_depth, s.sensor.sampler.sample_count), (3, 2, 16));
    assert_eq!(s.sensor.sampler.kind.point_set(), crate::mc::sequence::PointSetKind::Sobol);
    let Camera::Perspective(pc) = &s.sensor.camera else { panic!() };
    assert_eq!(pc.fov_axis, crate::scene::sensor::FovAxis::Y);
    let want = 2.0 * ((20f64.to_radians().tan()) * 2.0).atan().to_degrees();
    assert!((pc.x_fov as f64 - want).abs() < 1e-4);
    assert_eq!(pc.to_world.point(Vec3::ZERO), Vec3::X);
    assert_eq!(material(&s, 0), diffuse_of(&Spectrum::Rgb([0.2; 3])));
    assert!(matches!(material(&s, 1), Ok(Material::Dielectric(d)) if d.eta == 1.333 / 1.000277));
    // in 3.0 the camelCase name is simply unknown (integrators keep unknown names in `params`)
    let e = err(r#"<sensor type="perspective"><sampler type="independent"><integer name="sampleCount" value="3"/></sampler></sensor>"#);
    assert!(e.contains("sampleCount") && e.contains("unreferenced"), "{e}");
    let s = ok(r#"<integrator type="path"><integer name="maxDepth" value="3"/></integrator>"#);
    assert_eq!((s.integrator.max_depth(), s.integrator.params().and_then(|p| p.get("maxDepth"))), (-1, Some(&ParamValue::Integer(3))));
}

#[test]
fn spectra_forms() {
    let s = ok(r#"<bsdf type="diffuse"><spectrum name="reflectance" value="0.5"/></bsdf>
        <bsdf type="diffuse"><spectrum name="reflectance" value="400:0.1, 500:0.2 600:0.3"/></bsdf>
        <bsdf type="diffuse"><float name="reflectance" value="0.25"/></bsdf>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.1 0.2 0.3"/></bsdf>
        <bsdf type="diffuse"><spectrum name="reflectance" type="blackbody"><float name="temperature" value="3000"/></spectrum></bsdf>
        <bsdf type="diffuse"><spectrum name="reflectance" type="regular"><float name="wavelength_min" value="400"/><float name="wavelength_max" value="600"/><string name="values" value="1, 2, 3"/></spectrum></bsdf>
        <bsdf type="diffuse"><spectrum name="reflectance" type="srgb"><rgb name="color" value="0.5"/></spectrum></bsdf>"#);
    let r: Vec<Result<Material, String>> = (0..s.bsdfs.len()).map(|i| material(&s, i)).collect();
    assert_eq!(r[0], diffuse_of(&Spectrum::Uniform(0.5)));
    assert_eq!(r[1], diffuse_of(&Spectrum::Sampled { wavelengths: vec![400.0, 500.0, 600.0], values: vec![0.1, 0.2, 0.3] }));
    assert_eq!(r[2], diffuse_of(&Spectrum::Uniform(0.25)));
    assert_eq!(r[3], diffuse_of(&Spectrum::Rgb([0.1, 0.2, 0.3])));
    assert_eq!(r[4], diffuse_of(&Spectrum::Blackbody { temperature: 3000.0 }));
    assert_eq!(r[5], diffuse_of(&Spectrum::Sampled { wavelengths: vec![400.0, 500.0, 600.0], values: vec![1.0, 2.0, 3.0] }));
    assert_eq!(r[6], diffuse_of(&Spectrum::Rgb([0.5; 3])));
    // from a file
    let d = temp_dir("spd");
    std::fs::write(d.join("s.spd"), "# comment\n400 0.5\n700 0.25\n").unwrap();
    let s = load_string(r#"<scene version="3.0.0"><bsdf type="diffuse"><spectrum name="reflectance" filename="s.spd"/></bsdf></scene>"#, &d, &[]).unwrap();
    assert_eq!(material(&s, 0), diffuse_of(&Spectrum::Sampled { wavelengths: vec![400.0, 700.0], values: vec![0.5, 0.25] }));
    for bad in [r#"value="500:1, 400:2""#, r#"value="400:x""#, r#"value="1 2""#, r#"value="1" filename="x""#] {
        let e = err(&format!("<bsdf type=\"diffuse\"><spectrum name=\"reflectance\" {bad}/></bsdf>"));
        assert!(e.contains("<spectrum"), "{e}");
    }
    let e = err(r#"<bsdf type="diffuse"><rgb name="reflectance" value="1 2"/></bsdf>"#);
    assert!(e.contains("one or three"), "{e}");
}

#[test]
fn every_bsdf() {
    let s = ok(r#"
        <bsdf type="diffuse" id="d"/>
        <bsdf type="twosided"><ref id="d"/></bsdf>
        <bsdf type="twosided"><ref id="d"/><bsdf type="diffuse"/></bsdf>
        <bsdf type="conductor"><string name="material" value="Au"/></bsdf>
        <bsdf type="conductor"><spectrum name="eta" value="0.2"/><spectrum name="k" value="3"/></bsdf>
        <bsdf type="roughconductor"><string name="distribution" value="ggx"/><float name="alpha_u" value="0.3"/><float name="alpha_v" value="0.1"/><boolean name="sample_visible" value="false"/></bsdf>
        <bsdf type="dielectric"><float name="int_ior" value="1.7"/><string name="ext_ior" value="water"/></bsdf>
        <bsdf type="thindielectric"/>
        <bsdf type="roughdielectric"><float name="alpha" value="0.2"/></bsdf>
        <bsdf type="plastic"><boolean name="nonlinear" value="true"/></bsdf>
        <bsdf type="roughplastic"><string name="distribution" value="ggx"/><float name="alpha" value="0.05"/></bsdf>
        <bsdf type="mask"><float name="opacity" value="0.3"/><ref id="d"/></bsdf>
        <bsdf type="bumpmap"><texture type="checkerboard" name="h"/><ref id="d"/><float name="scale" value="2"/></bsdf>
        <bsdf type="normalmap"><texture type="rawconstant" name="normalmap"><vector name="value" value="0.5, 0.5, 1"/></texture><ref id="d"/></bsdf>
        <bsdf type="blendbsdf"><float name="weight" value="0.25"/><ref id="d"/><bsdf type="conductor"/></bsdf>
        <bsdf type="principled"><rgb name="base_color" value="0.2 0.8 0.1"/><float name="metallic" value="0.7"/></bsdf>
        <bsdf type="principledthin"><float name="eta" value="1.33"/><float name="diff_trans" value="0.4"/></bsdf>
        <bsdf type="pplastic"><string name="distribution" value="ggx"/><float name="alpha_u" value="0.2"/><float name="alpha_v" value="0.05"/><string name="int_ior" value="diamond"/><float name="ext_ior" value="1.2"/><rgb name="specular_reflectance" value="0.5"/><boolean name="sample_visible" value="false"/></bsdf>"#);
    let kinds: Vec<&str> = s.bsdfs.iter().map(|b| b.kind()).collect();
    for k in [
        "diffuse",
        "twosided",
        "conductor",
        "roughconductor",
        "dielectric",
        "thindielectric",
        "roughdielectric",
        "plastic",
        "roughplastic",
        "mask",
        "bumpmap",
        "normalmap",
        "blendbsdf",
        "principled",
        "principledthin",
        "pplastic",
    ] {
        assert!(kinds.contains(&k), "{k} missing from {kinds:?}");
    }
    let find = |k: &str| material(&s, s.bsdfs.iter().position(|b| b.kind() == k).unwrap());
    let first_twosided = s.bsdfs.iter().find(|b| b.kind() == "twosided").unwrap();
    assert_eq!(first_twosided.nested.len(), 1);
    assert!(matches!(find("twosided"), Ok(Material::TwoSided(t)) if t.bsdfs[0] == t.bsdfs[1]));
    match find("roughconductor") {
        Ok(Material::RoughConductor(r)) => {
            assert_eq!((r.eta, r.k), (constant(&Spectrum::Uniform(0.0), SpectrumRole::Unbounded), constant(&Spectrum::Uniform(1.0), SpectrumRole::Unbounded)));
            assert_eq!((r.kind, r.alpha_u, r.alpha_v, r.sample_visible), (MicrofacetType::Ggx, Scalar::Constant(0.3), Scalar::Constant(0.1), false));
        }
        b => panic!("{b:?}"),
    }
    let (eta, k) = named_conductor("Au").unwrap();
    assert!(matches!(find("conductor"), Ok(Material::Conductor(c)) if (c.eta, c.k) == (Color::Constant(Vec3::from(eta)), Color::Constant(Vec3::from(k)))));
    assert!(matches!(find("dielectric"), Ok(Material::Dielectric(d)) if d.eta == 1.7 / 1.333));
    assert!(matches!(find("thindielectric"), Ok(Material::ThinDielectric(d)) if d.eta == 1.5046 / 1.000277));
    assert!(matches!(find("plastic"), Ok(Material::Plastic(p)) if p.nonlinear && p.eta == 1.49 / 1.000277));
    assert!(matches!(find("roughdielectric"), Ok(Material::RoughDielectric(r)) if r.kind == MicrofacetType::Beckmann && r.alpha_u == Scalar::Constant(0.2)));
    assert!(matches!(find("principled"), Ok(Material::Principled(p)) if p.metallic == Some(Scalar::Constant(0.7)) && p.clearcoat.is_none()));
    assert!(
        matches!(find("principledthin"), Ok(Material::PrincipledThin(p)) if p.eta == Scalar::Constant(1.33) && p.diff_trans == Some(Scalar::Constant(0.4)))
    );
    assert!(matches!(find("pplastic"), Ok(Material::PPlastic(p)) if p.eta == Scalar::Constant(2.419 / 1.2) && p.kind == MicrofacetType::Ggx
        && (p.alpha_u, p.alpha_v) == (Scalar::Constant(0.2), Scalar::Constant(0.05)) && !p.sample_visible && (p.specular_sampling_weight - 0.5).abs() < 1e-6));
    for (bad, want) in [
        (r#"<bsdf type="conductor"><string name="material" value="Unobtainium"/></bsdf>"#, "Unobtainium"),
        (r#"<bsdf type="pplastic"><float name="eta" value="1.5"/><float name="int_ior" value="1.4"/></bsdf>"#, "either eta or int_ior"),
        (r#"<bsdf type="pplastic"><float name="int_ior" value="1.4"/><float name="ext_ior" value="1.4"/></bsdf>"#, "must differ"),
        (r#"<bsdf type="pplastic"><float name="alpha_u" value="0.4"/></bsdf>"#, "alpha_u and alpha_v"),
        (r#"<bsdf type="pplastic"><float name="nonlinear" value="1"/></bsdf>"#, "nonlinear"),
        (r#"<bsdf type="dielectric"><string name="int_ior" value="glass?"/></bsdf>"#, "glass?"),
        (r#"<bsdf type="roughconductor"><string name="distribution" value="phong"/></bsdf>"#, "phong"),
        (r#"<bsdf type="diffuse"><float name="reflectence" value="0.5"/></bsdf>"#, "reflectence"),
        (r#"<bsdf type="diffuse"><string name="reflectance" value="red"/></bsdf>"#, "must be"),
        (r#"<bsdf type="mask"/>"#, "nested bsdf"),
        (r#"<bsdf type="hair"><float name="eta" value="1.5"/></bsdf>"#, "eta"),
        (r#"<bsdf type="hair"><float name="pheomelanin" value="0.5"/><rgb name="sigma_a" value="1, 1, 1"/></bsdf>"#, "not both"),
        (r#"<bsdf type="principled"><float name="eta" value="1.5"/><float name="specular" value="0.5"/></bsdf>"#, "either eta or specular"),
        (r#"<bsdf type="principled"><float name="clearcoat_glos" value="0.5"/></bsdf>"#, "clearcoat_glos"),
        (r#"<bsdf type="principled"><float name="diff_trans" value="0.5"/></bsdf>"#, "diff_trans"),
        (r#"<bsdf type="principledthin"><float name="clearcoat" value="0.5"/></bsdf>"#, "clearcoat"),
        (r#"<bsdf type="principledthin"><string name="sheen" value="lots"/></bsdf>"#, "sheen"),
    ] {
        let e = err(bad);
        assert!(e.contains(want) && e.contains("<string>:1"), "{e}");
    }
}

#[test]
fn textures_emitters_sensors_films_samplers() {
    let Some(shared) = shared_dir() else { return };
    let common = format!("{shared}/mitsuba-tests/common");
    let xml = r#"<scene version="3.0.0">
        <texture type="bitmap" id="wood"><string name="filename" value="textures/wood.jpg"/><string name="filter_type" value="nearest"/><string name="wrap_mode" value="clamp"/>
           <transform name="to_uv"><scale value="2"/><translate x="0.5"/></transform></texture>
        <texture type="bitmap" id="raw"><string name="filename" value="textures/wood.jpg"/><boolean name="raw" value="true"/></texture>
        <texture type="mesh_attribute" id="ma"><string name="name" value="vertex_color"/><float name="scale" value="2"/></texture>
        <emitter type="point"><point name="position" x="1" y="2" z="3"/><rgb name="intensity" value="5"/></emitter>
        <emitter type="point"><transform name="to_world"><translate z="4"/></transform></emitter>
        <emitter type="spot"><ref name="texture" id="wood"/><float name="cutoff_angle" value="30"/></emitter>
        <emitter type="constant"><rgb name="radiance" value="0.1"/></emitter>
        <emitter type="envmap"><string name="filename" value="textures/museum.exr"/><float name="scale" value="2"/></emitter>
        <emitter type="directional"><vector name="direction" value="0, 0, -2"/></emitter>
        <emitter type="directional"><transform name="to_world"><rotate x="1" angle="90"/></transform></emitter>
        <shape type="disk"><emitter type="area"><rgb name="radiance" value="1 2 3"/></emitter></shape>
        <shape type="cylinder"><point name="p0" value="0 0 1"/><point name="p1" value="0 0 3"/><float name="radius" value="0.5"/><boolean name="flip_normals" value="true"/></shape>
        <sensor type="orthographic"><float name="near_clip" value="0.5"/>
           <film type="hdrfilm"><integer name="width" value="64"/><integer name="height" value="32"/><integer name="crop_offset_x" value="8"/><integer name="crop_width" value="16"/><rfilter type="tent"><float name="radius" value="2"/></rfilter></film>
           <sampler type="multijitter"><integer name="sample_count" value="9"/><integer name="seed" value="7"/><boolean name="jitter" value="false"/></sampler></sensor>
        </scene>"#;
    let s = load_string(xml, Path::new(&common), &[]).unwrap();
    let kinds: Vec<&str> = s.emitters.iter().map(|e| e.kind()).collect();
    assert_eq!(kinds, ["point", "point", "spot", "constant", "envmap", "directional", "directional", "area"]);
    let built: Vec<&Emitter> = s.emitters.iter().map(|e| e.emitter.as_ref().unwrap()).collect();
    assert!(matches!(built[0], Emitter::Point(p) if p.position == Vec3::new(1.0, 2.0, 3.0) && p.intensity == Vec3::splat(5.0)));
    assert!(matches!(built[1], Emitter::Point(p) if p.position == Vec3::new(0.0, 0.0, 4.0)));
    // beam 22.5° (¾ of the cutoff), cutoff 30°: half the intensity halfway between
    let halfway = 26.25f32.to_radians();
    assert!(
        matches!(built[2], Emitter::Spot(p) if p.texture == Some(Color::Texture(0)) && (p.falloff(Vec3::new(halfway.sin(), 0.0, halfway.cos())) - 0.5).abs() < 1e-4)
    );
    assert!(matches!(built[4], Emitter::Envmap(e) if e.size().0 > 0));
    assert!(matches!(built[5], Emitter::Directional(d) if d.direction == Vec3::NEG_Z));
    assert!(matches!(built[6], Emitter::Directional(d) if (d.direction - Vec3::NEG_Y).length() < 1e-6));
    assert_eq!(s.shapes[0].emitter, Some(7));
    assert!(matches!(s.shapes[0].shape, Shape::Disk(_)));
    assert!(s.shapes[1].flip_normals && matches!(s.shapes[1].shape, Shape::Cylinder(_)));
    let Shape::Cylinder(c) = &s.shapes[1].shape else { panic!() };
    assert!((c.to_world.point(Vec3::new(0.0, 0.0, 1.0)) - Vec3::new(0.0, 0.0, 3.0)).length() < 1e-6);
    let bitmap = |i: usize| s.textures[i].texture.as_ref().and_then(downcast::<BitmapTexture>).unwrap_or_else(|| panic!("{:?}", s.textures[i]));
    let (srgb, raw) = (bitmap(0), bitmap(1));
    assert_eq!((srgb.filter, srgb.wrap), (FilterType::Nearest, WrapMode::Clamp));
    assert!((srgb.to_uv.transform_point2(glam::Vec2::new(1.0, 1.0)) - glam::Vec2::new(2.5, 2.0)).length() < 1e-6);
    // raw: the same file read without sRGB decoding
    assert_eq!((raw.filter, raw.wrap), (FilterType::Bilinear, WrapMode::Repeat));
    assert!(!std::sync::Arc::ptr_eq(&srgb.image, &raw.image) && srgb.image.data != raw.image.data);
    let attribute = s.textures[2].texture.as_ref().and_then(downcast::<MeshAttribute>);
    assert!(matches!(attribute, Some(MeshAttribute { name, scale }) if name == "vertex_color" && *scale == 2.0));
    assert!(matches!(s.sensor.camera, Camera::Orthographic(ref o) if o.near_clip == 0.5));
    let f = &s.sensor.film;
    assert_eq!((f.width, f.height, f.crop_offset_x, f.crop_width, f.crop_height, f.rfilter), (64, 32, 8, 16, 32, RFilter::Tent { radius: 2.0 }));
    assert_eq!((s.sensor.sampler.kind, s.sensor.sampler.sample_count, s.sensor.sampler.seed, s.sensor.sampler.jitter), (SamplerKind::Multijitter, 9, 7, false));
    // perspective variants: focal length, principal point, box / gaussian filters, stratified
    let s = ok(r#"<sensor type="perspective"><string name="focal_length" value="35mm"/><float name="principal_point_offset_x" value="0.1"/>
        <film type="hdrfilm"><integer name="width" value="30"/><integer name="height" value="20"/><rfilter type="box"/></film><sampler type="stratified"/></sensor>"#);
    let Camera::Perspective(pc) = &s.sensor.camera else { panic!() };
    assert_eq!(
        (pc.fov_axis, pc.principal_point_offset_x, s.sensor.film.rfilter, s.sensor.sampler.sample_count),
        (crate::scene::sensor::FovAxis::Diagonal, 0.1, RFilter::Box, 4)
    );
    let diag = 2.0 * (43.2666f64 / 70.0).atan();
    let w = 2.0 * (diag / 2.0).tan() / (1.0 + 1.0 / 2.25f64).sqrt();
    assert!((pc.x_fov as f64 - 2.0 * (w / 2.0).atan().to_degrees()).abs() < 1e-3, "{}", pc.x_fov);
    let s = ok(r#"<sensor type="perspective"><film type="hdrfilm"><rfilter type="gaussian"><float name="stddev" value="0.25"/></rfilter></film></sensor>"#);
    assert_eq!(s.sensor.film.rfilter, RFilter::Gaussian { stddev: 0.25 });
    assert_eq!((s.sensor.film.width, s.sensor.film.height), (768, 576));
    // no sensor / integrator at all: Mitsuba's defaults
    let s = ok("");
    assert_eq!((s.integrator.name(), s.integrator.max_depth(), s.sensor.sampler.sample_count), ("path", -1, 4));
    for (bad, want) in [
        (r#"<emitter type="area"/>"#, "area emitter"),
        (r#"<emitter type="point"><point name="position" value="0 0 0"/><transform name="to_world"/></emitter>"#, "either"),
        (r#"<emitter type="envmap"/>"#, "filename"),
        (r#"<sensor type="thinlens"/>"#, "thinlens"),
        (r#"<sensor type="perspective"><film type="hdrfilm"><rfilter type="mitchell"/></film></sensor>"#, "mitchell"),
        (r#"<sensor type="perspective"><float name="fov" value="200"/></sensor>"#, "field of view"),
        (r#"<sensor type="perspective"><sampler type="independent"><integer name="sample_count" value="0"/></sampler></sensor>"#, "at least 1"),
        (r#"<texture type="mesh_attribute"/>"#, "name"),
        (r#"<texture type="bitmap"><string name="filename" value="textures/wood.jpg"/><string name="wrap_mode" value="tile"/></texture>"#, "tile"),
        (r#"<medium type="homogeneous"><phase type="sggx"/></medium>"#, "sggx"),
        (r#"<medium type="fog"/>"#, "homogeneous, heterogeneous"),
        (r#"<shape type="sphere"><medium type="homogeneous" name="inside"/></shape>"#, "interior"),
        (r#"<shape type="sphere"><medium type="homogeneous" name="interior"/><medium type="homogeneous" name="interior"/></shape>"#, "more than once"),
        (r#"<medium type="homogeneous"><float name="scale" value="-1"/></medium>"#, "scale"),
        (r#"<medium type="homogeneous"><phase type="isotropic"/><phase type="isotropic"/></medium>"#, "one <phase>"),
        (r#"<sensor type="perspective"><medium type="homogeneous"/><medium type="homogeneous"/></sensor>"#, "one medium"),
        (r#"<integrator type="bdpt"/>"#, "bdpt"),
    ] {
        let e = load_string(&format!("<scene version=\"3.0.0\">{bad}</scene>"), Path::new(&common), &[]).unwrap_err().to_string();
        assert!(e.contains(want) && e.contains("<string>:1"), "{want}: {e}");
    }
}

#[test]
fn malformed_inputs_give_clear_errors() {
    let e = load_string("<scene version=\"3.0.0\">\n<shape type=\"cube\">\n", Path::new("."), &[]).unwrap_err();
    assert!(e.message.contains("malformed XML") && e.line.is_some(), "{e}");
    let e = load_string("<scene>\n</scene>", Path::new("."), &[]).unwrap_err();
    assert!(e.message.contains("version"), "{e}");
    let e = load_string("<scene version=\"3.0.0\">\n\n  <shape type=\"heightfield\"/></scene>", Path::new("."), &[]).unwrap_err();
    assert_eq!((e.line, e.element.as_deref()), (Some(3), Some("<shape type=\"heightfield\">")));
    assert!(e.to_string().contains("shape plugin \"heightfield\" is not supported"), "{e}");
    let e = err(r#"<shape type="obj"><string name="filename" value="missing.obj"/></shape>"#);
    assert!(e.contains("missing.obj") && e.contains("not found"), "{e}");
    let e = err(r#"<shape type="obj"/>"#);
    assert!(e.contains("missing required parameter \"filename\""), "{e}");
    let e = err(r#"<shape type="sphere"><float name="radius" value="1.0.0"/></shape>"#);
    assert!(e.contains("1.0.0") && e.contains("<float name=\"radius\">"), "{e}");
    let e = err(r#"<integrator type="path"><integer name="max_depth" value="2.5"/></integrator>"#);
    assert!(e.contains("integer"), "{e}");
    let e = err(r#"<sensor type="perspective"><film type="hdrfilm"><integer name="width" value="0"/><integer name="height" value="0"/></film></sensor>"#);
    assert!(e.contains("0×0"), "{e}");
    let e = err(r#"<sensor type="perspective"><film type="hdrfilm"><integer name="width" value="-4"/></film></sensor>"#);
    assert!(e.contains("-4"), "{e}");
    let e = err(r#"<bsdf type="diffuse"><float name="reflectance" value="nan"/></bsdf>"#);
    assert!(e.contains("finite"), "{e}");
    let e = err(r#"<foo/>"#);
    assert!(e.contains("unknown element <foo>"), "{e}");
    let e = err(r#"<shape type="cube" colour="red"/>"#);
    assert!(e.contains("colour"), "{e}");
    let e = err(r#"<shape type="cube"><float name="a" value="1"/><float name="a" value="2"/></shape>"#);
    assert!(e.contains("more than once"), "{e}");
    let e = err(r#"<shape type="cube"><texture type="checkerboard"/></shape>"#);
    assert!(e.contains("cannot contain"), "{e}");
    let e = err(r#"<sensor type="perspective"/><sensor type="perspective"/>"#);
    assert!(e.contains("more than one <sensor>"), "{e}");
}

/// Scenes of the shared test suite, with what their files say.
#[test]
fn shared_scenes_load_and_match_their_files() {
    let Some(shared) = shared_dir() else { return };
    let dir = format!("{shared}/mitsuba-tests/tests/scenes");
    let mut files = Vec::new();
    let mut stack = vec![PathBuf::from(&dir)];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                if p.file_name().unwrap() != "fragments" {
                    stack.push(p);
                }
            } else if p.extension().is_some_and(|x| x == "xml") {
                files.push(p);
            }
        }
    }
    files.sort();
    assert_eq!(files.len(), 20);
    // the sphere.obj used everywhere, and the fragments' spheres
    let sphere_tris = crate::scene::meshes::obj::read_obj(Path::new(&format!("{shared}/mitsuba-tests/common/meshes/sphere.obj"))).unwrap().triangle_count();
    let attr_tris = crate::scene::meshes::ply::read_ply(Path::new(&format!("{dir}/mesh_attributes/meshes/sphere_attribute.ply"))).unwrap().triangle_count();
    for f in &files {
        let name = f.file_stem().unwrap().to_string_lossy().to_string();
        let r = load_file(f, &[]);
        let s = r.unwrap_or_else(|e| panic!("{name}: {e}"));
        let sum = s.summary();
        eprintln!("{name}\n{sum}\n");
        let grid = f.to_string_lossy().contains("bsdf_spheres")
            && !["bumpmap", "normalmap", "roughdielectric", "roughplastic", "textured_diffuse", "texturedprincipled"].iter().any(|k| name.contains(k));
        let (tris, emitters, res, spp, integ) = match name.as_str() {
            "scene_path" => (3 * sphere_tris, 1, 32, 64, "path"),
            // a rectangle and the obj / ply / serialized rectangles (2 triangles each) and two
            // cubes (12 each): 32 triangles; analytic sphere, cylinder, disk; the instanced sdfgrid
            "test_various_shapes_path" => {
                let in_groups = s.groups.iter().flat_map(|g| &g.shapes);
                assert!(s.shapes.iter().chain(in_groups).any(|sh| sh.kind() == "sdfgrid"), "{name}: no sdfgrid");
                assert_eq!(s.instances.len(), 1, "{name}: the sdfgrid's instance");
                (32, 1, 480, 16, "path")
            }
            "test_directional_direct" => (2 + sphere_tris, 1, 48, 32, "direct"),
            n if n.starts_with("test_mesh_attributes") => (attr_tris, 1, 48, 32, "direct"),
            "test_spot_direct" => (2, 2, 48, 32, "direct"),
            "test_texture_interp_direct" => (12, 1, 128, 4, "direct"),
            // grid scenes: 10 spheres + 2 rectangles (+ the area light's rectangle for arealight)
            n if grid => (10 * sphere_tris + 4 + if n.contains("arealight") { 2 } else { 0 }, 1, 48, 128, "path"),
            // single-sphere scenes: the fragment's light rectangle, envmap and point light
            n => {
                let objects = if n.contains("roughplastic") {
                    4 * sphere_tris
                } else if n.contains("principledthin") {
                    2
                } else {
                    sphere_tris
                };
                (objects + 2, 3, 48, 128, "path")
            }
        };
        assert_eq!(
            // `moment(path)` for the fragments wrapped in Mitsuba's moment integrator
            (sum.triangles, sum.emitters, sum.width, sum.height, sum.spp, sum.integrator.trim_start_matches("moment(").trim_end_matches(')')),
            (tris, emitters, res, res, spp, integ),
            "{name}\n{sum}"
        );
        match &s.sensor.camera {
            Camera::Perspective(pc) => assert!(pc.x_fov > 0.0),
            c => panic!("{name}: {c:?}"),
        }
    }
    // camera parameters of two of them, as in their files
    let s = load_file(&PathBuf::from(format!("{dir}/spot_light/test_spot_direct.xml")), &[]).unwrap();
    let Camera::Perspective(pc) = &s.sensor.camera else { panic!() };
    assert_eq!((pc.fov, pc.x_fov, pc.near_clip, pc.far_clip), (50.0, 50.0, 0.01, 1e4));
    assert_eq!(s.summary().camera_direction, [0.0, 0.0, 1.0]);
    let s = load_file(&PathBuf::from(format!("{dir}/bsdf_spheres/test_constant_path.xml")), &[p("spp", "7")]).unwrap();
    assert_eq!((s.summary().camera_origin, s.sensor.sampler.sample_count, s.integrator.max_depth()), ([-24.0, 0.0, 0.0], 7, 2));
    assert_eq!(s.summary().emitters_by_kind.get("constant"), Some(&1));
}

/// Inputs the `mitsuba_xml` fuzz target (fuzz/fuzz_targets/mitsuba_xml.rs) showed to crash
/// or hang; each must now give a `SceneError`.
#[test]
fn fuzz_regressions() {
    // a cycle of texture refs recursed until the stack overflowed (SIGSEGV)
    let e = err(
        r#"<texture type="checkerboard" id="a"><ref name="color0" id="b"/></texture><texture type="checkerboard" id="b"><ref name="color0" id="a"/></texture><bsdf type="diffuse"><ref name="reflectance" id="a"/></bsdf>"#,
    );
    assert!(e.contains("reference cycle"), "{e}");
    let e = err(r#"<texture type="checkerboard" id="a"><ref name="color0" id="a"/></texture><bsdf type="diffuse"><ref name="reflectance" id="a"/></bsdf>"#);
    assert!(e.contains("reference cycle"), "{e}");
    // <default>s doubling one another: 2^33 bytes of substituted text (timeout / OOM)
    let mut body = String::from(r#"<default name="a0" value="xx"/>"#);
    for i in 1..34 {
        body += &format!(r#"<default name="a{i}" value="$a{j}$a{j}"/>"#, j = i - 1);
    }
    let e = err(&body);
    assert!(e.contains("substitution produces more than"), "{e}");
    // thousands of nested objects: deep recursion in both passes
    let n = 3000;
    let e = err(&format!("{}{}", r#"<bsdf type="twosided">"#.repeat(n), "</bsdf>".repeat(n)));
    assert!(e.contains("nested deeper than"), "{e}");
    // a long (acyclic) chain of refs: deep recursion when building
    let mut body: String = (0..n).map(|i| format!(r#"<texture type="checkerboard" id="t{i}"><ref name="color0" id="t{}"/></texture>"#, i + 1)).collect();
    body += &format!(r#"<texture type="checkerboard" id="t{n}"/><bsdf type="diffuse"><ref name="reflectance" id="t0"/></bsdf>"#);
    let e = err(&body);
    assert!(e.contains("deeper than"), "{e}");
    // legitimate nesting and shared textures still load
    ok(
        r#"<texture type="checkerboard" id="c"/><bsdf type="blendbsdf"><ref name="weight" id="c"/><bsdf type="twosided"><bsdf type="diffuse"><ref name="reflectance" id="c"/></bsdf></bsdf><bsdf type="diffuse"><ref name="reflectance" id="c"/></bsdf></bsdf>"#,
    );
}

/// The mesh_attributes scenes: the PLY's attributes reach the scene's mesh (through the
/// loader's face_normals / flip_tex_coords / to_world steps) and the textures name them.
#[test]
fn scene_mesh_attributes_scenes_keep_their_attributes() {
    let Some(dir) = montelux_testdata::shared("mitsuba-tests/tests/scenes/mesh_attributes") else { return };
    for (file, name) in [
        ("test_mesh_attributes_1_face_direct.xml", "face_weight"),
        ("test_mesh_attributes_3_face_direct.xml", "face_color"),
        ("test_mesh_attributes_3_vertex_direct.xml", "vertex_color"),
    ] {
        let s = load_file(&dir.join(file), &[]).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert!(
            s.textures.iter().any(
                |t| matches!(t.texture.as_ref().and_then(downcast::<MeshAttribute>), Some(MeshAttribute { name: n, scale }) if n == name && *scale == 1.0)
            ),
            "{file}"
        );
        let meshes: Vec<&TriangleMesh> = s.shapes.iter().filter_map(|sh| if let Shape::Mesh(m) = &sh.shape { Some(m.mesh()) } else { None }).collect();
        assert_eq!(meshes.len(), 1, "{file}");
        let m = meshes[0];
        let got: Vec<(&str, bool, usize, usize)> = m.attributes.iter().map(|a| (a.name.as_str(), a.per_face, a.channels, a.data.len())).collect();
        assert_eq!(got, [("vertex_color", false, 3, 3 * 1192), ("face_color", true, 3, 3 * 528), ("face_weight", true, 1, 528)], "{file}");
        // moved by to_world (translate 0 0 1), attributes as in the file
        let raw = crate::scene::meshes::ply::read_ply(&dir.join("meshes/sphere_attribute.ply")).unwrap();
        assert!((m.positions[7] - (raw.positions[7] + Vec3::Z)).length() < 1e-6);
        assert_eq!(m.attributes, raw.attributes);
    }
}

#[test]
fn media_are_read_from_shapes_the_sensor_and_emitters() {
    let xml = r#"<scene version="3.0.0">
        <medium type="homogeneous" id="fog"><float name="sigma_t" value="0.5"/><phase type="isotropic"/></medium>
        <sensor type="perspective"><ref id="fog"/></sensor>
        <shape type="sphere" id="ball"><bsdf type="null"/>
            <medium type="heterogeneous" name="interior"><float name="albedo" value="0.9"/></medium>
            <ref name="exterior" id="fog"/></shape>
        <shape type="cube"/>
        <emitter type="point"><ref name="medium" id="fog"/></emitter>
    </scene>"#;
    let scene = load_string(xml, Path::new("."), &[]).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.media.len(), 2);
    assert_eq!(scene.sensor_medium, Some(0));
    assert_eq!((scene.shapes[0].interior, scene.shapes[0].exterior), (Some(1), Some(0)));
    assert_eq!((scene.shapes[1].interior, scene.shapes[1].exterior), (None, None));
    assert_eq!(scene.media[1].kind, "heterogeneous");
    let summary = scene.summary().to_string();
    assert!(summary.contains("media      2 (1 heterogeneous, 1 homogeneous"), "{summary}");
}
