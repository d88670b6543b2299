//! The radiance and irradiance meters (scene/sensors/radiancemeter.rs, irradiancemeter.rs):
//! the lecture's L(x, ω) and E(x) as scene sensors, rendered through the normal render path
//! (a 1×1 film whose pixel carries its standard error) and checked against closed forms.
//! Tolerances: |mean − truth| ≤ 5σ (σ the pixel's standard error), plus 1e-5 relative for
//! the estimators whose every sample is exact (σ = 0).

use montelux::render::{render, Method, RenderOptions, World};
use montelux::scene::load_string;

/// The one pixel of `xml` rendered with the scene's integrator: (mean, standard error) RGB.
fn measure(xml: &str, spp: u32) -> ([f64; 3], [f64; 3]) {
    let scene = load_string(xml, std::path::Path::new("."), &[]).unwrap_or_else(|e| panic!("{e}"));
    let world = World::new(&scene).unwrap_or_else(|e| panic!("{e}"));
    let mut o = RenderOptions::new(Method::from_scene(&scene.integrator).unwrap(), spp);
    o.seed = 7;
    let out = render(&world, &o, &mut |_| true).unwrap();
    let (m, s) = (out.film.mean_rgb(), out.film.stderr_rgb());
    assert_eq!(m.len(), 3, "a 1×1 film");
    ([m[0] as f64, m[1] as f64, m[2] as f64], [s[0] as f64, s[1] as f64, s[2] as f64])
}

fn assert_close(what: &str, (mean, se): ([f64; 3], [f64; 3]), want: [f64; 3]) {
    for c in 0..3 {
        let tol = 5.0 * se[c] + 1e-5 * want[c].abs();
        assert!((mean[c] - want[c]).abs() <= tol, "{what}: channel {c}: {} ± {} vs {}", mean[c], se[c], want[c]);
    }
}

const FILM: &str = r#"<film type="hdrfilm"><integer name="width" value="1"/><integer name="height" value="1"/></film>"#;

#[test]
fn radiancemeter_in_a_constant_environment_measures_its_radiance() {
    let xml = format!(
        r#"<scene version="3.0.0"><integrator type="path"/><emitter type="constant"><rgb name="radiance" value="0.3, 0.5, 0.7"/></emitter>
        <sensor type="radiancemeter"><point name="origin" value="1, 2, 3"/><vector name="direction" value="0, 1, 1"/>{FILM}</sensor></scene>"#
    );
    assert_close("radiancemeter, constant environment", measure(&xml, 64), [0.3, 0.5, 0.7]);
}

#[test]
fn radiancemeter_sees_a_diffuse_plane_in_a_constant_environment() {
    // a plane of albedo ρ facing up under a constant sky L (it cannot see itself): L_o = ρ·L
    let xml = format!(
        r#"<scene version="3.0.0"><integrator type="path"><integer name="max_depth" value="3"/></integrator>
        <emitter type="constant"><rgb name="radiance" value="2"/></emitter>
        <shape type="rectangle"><transform name="to_world"><scale value="1000"/></transform>
          <bsdf type="diffuse"><rgb name="reflectance" value="0.25, 0.5, 0.75"/></bsdf></shape>
        <sensor type="radiancemeter"><transform name="to_world"><lookat origin="0, 0.3, 1" target="0, 0, 0" up="0, 1, 0"/></transform>{FILM}</sensor></scene>"#
    );
    assert_close("radiancemeter, diffuse plane", measure(&xml, 20_000), [0.5, 1.0, 1.5]);
}

#[test]
fn irradiancemeter_on_a_disk_facing_a_constant_environment_measures_pi_l() {
    let xml = format!(
        r#"<scene version="3.0.0"><integrator type="path"/><emitter type="constant"><rgb name="radiance" value="0.3, 0.5, 0.7"/></emitter>
        <shape type="disk"><transform name="to_world"><scale value="0.01"/><rotate x="1" angle="30"/></transform>
          <sensor type="irradiancemeter">{FILM}</sensor></shape></scene>"#
    );
    let pi = std::f64::consts::PI;
    assert_close("irradiancemeter, constant environment", measure(&xml, 64), [0.3 * pi, 0.5 * pi, 0.7 * pi]);
}

#[test]
fn irradiancemeter_under_a_spherical_light_measures_pi_l_sin2() {
    // a uniform sphere of radius R whose centre is at distance d along the normal: E = π L (R/d)²
    let (l, r, d) = (3.0, 0.5, 2.0);
    let xml = format!(
        r#"<scene version="3.0.0"><integrator type="path"><integer name="max_depth" value="1"/></integrator>
        <shape type="sphere"><point name="center" value="0, 0, {d}"/><float name="radius" value="{r}"/>
          <emitter type="area"><rgb name="radiance" value="{l}"/></emitter></shape>
        <shape type="disk"><transform name="to_world"><scale value="0.001"/></transform>
          <sensor type="irradiancemeter">{FILM}</sensor></shape></scene>"#
    );
    let e = std::f64::consts::PI * l * (r / d) * (r / d);
    assert_close("irradiancemeter, spherical light", measure(&xml, 200_000), [e; 3]);
}

#[test]
fn meters_refuse_a_larger_film_and_an_irradiancemeter_needs_a_shape() {
    let e = load_string(
        r#"<scene version="3.0.0"><sensor type="radiancemeter"><film type="hdrfilm"><integer name="width" value="2"/><integer name="height" value="1"/></film></sensor></scene>"#,
        std::path::Path::new("."),
        &[],
    )
    .unwrap_err();
    assert!(e.to_string().contains("1×1") && e.line == Some(1), "{e}");
    let e =
        load_string(&format!(r#"<scene version="3.0.0"><sensor type="irradiancemeter">{FILM}</sensor></scene>"#), std::path::Path::new("."), &[]).unwrap_err();
    assert!(e.to_string().contains("attached to a shape"), "{e}");
    let e = load_string(
        &format!(
            r#"<scene version="3.0.0"><sensor type="radiancemeter"><point name="origin" value="0,0,0"/><transform name="to_world"/>{FILM}</sensor></scene>"#
        ),
        std::path::Path::new("."),
        &[],
    )
    .unwrap_err();
    assert!(e.to_string().contains("not both"), "{e}");
}
