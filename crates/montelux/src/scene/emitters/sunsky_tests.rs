//! Tests of sunsky.rs: eval and the sun direction against Mitsuba 3.9.1, chi-square of the
//! sampler, refusals.
//!
//! Values: Mitsuba 3.9.1 scalar_rgb, printed by scripts/sunsky_reference_values.py (the
//! world sun direction Mitsuba reports as `sun_direction`, and `emitter.eval` with
//! si.wi = −d at 20 directions per set: 4 in the sun's disk, 14 random, 2 near the sun).
use super::*;
use crate::mc::chi2::{sidak_alpha, test_sphere_sampler_range};
use crate::render::World;

/// Chi-square tests in this module (Šidák).
const CHI2_TESTS: usize = 2;

/// Set A: {'type': 'sunsky', 'sun_direction': [0.3, 0.5, 0.6]}
const SUN_A: [f64; 3] = [3.585685790e-01, 5.976142883e-01, 7.171371579e-01];
const EVAL_A: [([f64; 3], [f64; 3]); 20] = [
    ([3.585685849291e-01, 5.976142982810e-01, 7.171371698581e-01], [2.140678125e+04, 1.760821289e+04, 1.301430664e+04]),
    ([3.593563308601e-01, 5.982804907838e-01, 7.161867646210e-01], [2.140678125e+04, 1.760821289e+04, 1.301430762e+04]),
    ([3.611520283762e-01, 5.973226415508e-01, 7.160830079611e-01], [2.140678125e+04, 1.760821289e+04, 1.301430762e+04]),
    ([3.549005937077e-01, 5.989845455030e-01, 7.178182798136e-01], [2.140678125e+04, 1.760821289e+04, 1.301430664e+04]),
    ([-4.161485846805e-01, -9.076288246873e-01, 5.504790700167e-02], [1.562644541e-01, 2.179521173e-01, 2.702537179e-01]),
    ([8.609125160530e-01, -3.161781316167e-01, -3.985737432279e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
    ([7.962798625139e-01, 5.801501477532e-01, 1.713598162251e-01], [1.488463432e-01, 2.092368901e-01, 2.875719965e-01]),
    ([-8.007977409319e-01, -2.517527977447e-02, 5.984055342379e-01], [3.048381582e-02, 5.811866745e-02, 1.145618111e-01]),
    ([-5.664699478426e-01, -1.928453882693e-01, -8.012006330592e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
    ([-5.704487915048e-01, -8.147225894727e-01, -1.039965310650e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
    ([-9.707814428983e-01, 2.077708286064e-01, 1.200611215360e-01], [1.010857821e-01, 1.557396352e-01, 2.263511121e-01]),
    ([-7.243855170020e-02, -9.752822294358e-01, -2.087515968186e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
    ([-3.159481829498e-02, 7.381251632022e-02, -9.967715284314e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
    ([-3.522076937986e-01, -7.213806060762e-01, -5.962883208702e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
    ([7.954730807583e-01, -6.054980955251e-01, -2.438512055182e-02], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
    ([8.300518614831e-01, -5.477433012595e-01, -1.048388438212e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
    ([8.968584952399e-02, 5.178442922690e-02, -9.946229543323e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
    ([3.695146004303e-02, 6.594478257473e-01, -7.508416309168e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
    ([3.585333090543e-01, 6.083311539843e-01, 7.080869109020e-01], [1.827503443e-01, 2.073546946e-01, 2.345747352e-01]),
    ([3.574217772838e-01, 6.570951211152e-01, 6.636834146865e-01], [1.832206994e-01, 2.093159854e-01, 2.432526648e-01]),
];
/// Set B: {'type': 'sunsky', 'turbidity': 6.5, 'albedo': {'type': 'rgb', 'value': [0.1, 0.5, 0.8]}, 'complex_sun': True, 'sun_aperture': 3.0, 'sky_scale': 0.7, 'sun_scale': 1.3, 'to_world': 'rotate(axis [0.28221626051507914, 0.9407208683835973, 0.18814417367671946], 35°)'}
const SUN_B: [f64; 3] = [3.969728053e-01, 5.918259621e-01, 7.015373111e-01];
const EVAL_B: [([f64; 3], [f64; 3]); 20] = [
    ([3.969728099604e-01, 5.918259690719e-01, 7.015373193810e-01], [9.457783203e+02, 7.971538696e+02, 6.284235229e+02]),
    ([3.973124516427e-01, 5.857136607760e-01, 7.064575877928e-01], [9.276315308e+02, 7.793575439e+02, 6.114248657e+02]),
    ([4.073497008429e-01, 5.971371892331e-01, 6.910089713296e-01], [8.575692749e+02, 7.079590454e+02, 5.401691895e+02]),
    ([3.812424165826e-01, 5.850943341885e-01, 7.157645142774e-01], [7.240758667e+02, 5.768046265e+02, 4.152796936e+02]),
    ([5.356765487563e-01, -8.427979727335e-01, 5.236613666156e-02], [3.115718253e-02, 6.842858344e-02, 1.282053590e-01]),
    ([6.312612942956e-01, -2.066464388525e-01, 7.475335628811e-01], [2.847648226e-02, 4.668669030e-02, 8.442632109e-02]),
    ([-4.191036342358e-02, 4.204106194484e-01, 9.063655071177e-01], [1.016241834e-01, 1.293398440e-01, 1.682754308e-01]),
    ([-8.004899976912e-01, 2.406682118466e-01, -5.489030655798e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
    ([9.589898513664e-02, -8.945719466755e-01, -4.365139366285e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
    ([-1.335623993062e-01, 6.118426257762e-01, 7.796215022528e-01], [1.303697973e-01, 1.661283225e-01, 2.089019418e-01]),
    ([-7.907238872769e-01, -4.747483990863e-01, 3.864837534162e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
    ([-9.729280694359e-01, -2.261727002052e-01, -4.750664570055e-02], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
    ([8.548090683543e-01, 4.688159780233e-01, -2.225152475883e-01], [7.503491640e-02, 1.264146417e-01, 1.991628259e-01]),
    ([-2.321999824551e-01, -1.576211807136e-01, 9.598118208994e-01], [3.210219368e-02, 5.855732039e-02, 1.068472192e-01]),
    ([-6.769816802997e-01, -4.803132694871e-01, 5.576692278522e-01], [5.969946086e-02, 1.196656972e-01, 1.953088641e-01]),
    ([-1.061412298953e-01, -1.733867137795e-01, -9.791175040827e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
    ([-9.234177911668e-03, -3.555196193329e-01, 9.346232022733e-01], [2.534645051e-02, 4.802481085e-02, 9.138300270e-02]),
    ([6.986439528508e-01, -2.582772343961e-02, 7.150031858999e-01], [3.966628760e-02, 5.813469365e-02, 9.536458552e-02]),
    ([3.957490752703e-01, 6.499712363489e-01, 6.487835242527e-01], [4.362897873e-01, 4.568586946e-01, 4.048006237e-01]),
    ([3.957031743243e-01, 6.510153815193e-01, 6.477638233607e-01], [4.358627498e-01, 4.563612938e-01, 4.047151208e-01]),
];
/// Set C: {'type': 'sunsky', 'latitude': 48.85, 'longitude': 2.35, 'timezone': 1.0, 'year': 2024, 'month': 12, 'day': 21, 'hour': 9.5, 'minute': 12.0, 'second': 30.0, 'turbidity': 9.3, 'albedo': 0.9, 'sun_aperture': 1.5}
const SUN_C: [f64; 3] = [7.366696596e-01, -6.663149595e-01, 1.155086681e-01];
const EVAL_C: [([f64; 3], [f64; 3]); 20] = [
    ([7.366696356371e-01, -6.663149378386e-01, 1.155086643651e-01], [1.461684265e+02, 6.508255005e+01, 1.887574959e+01]),
    ([7.342766587361e-01, -6.691659793265e-01, 1.142570809505e-01], [1.461682281e+02, 6.508200836e+01, 1.887559891e+01]),
    ([7.419579534331e-01, -6.605827109538e-01, 1.145813131634e-01], [1.461679230e+02, 6.508154297e+01, 1.887557983e+01]),
    ([7.354378081382e-01, -6.656702384814e-01, 1.265478722101e-01], [1.461676331e+02, 6.508193970e+01, 1.887663460e+01]),
    ([-5.995001766701e-01, 1.610007266701e-01, -7.840142244782e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
    ([-9.061456441728e-01, -1.355556786904e-01, -4.006553750064e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
    ([6.836952276723e-02, 9.355094414280e-01, -3.466232729574e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
    ([-7.596884436641e-01, 2.500915266999e-01, 6.002730185808e-01], [3.360361978e-02, 4.027860239e-02, 4.314324632e-02]),
    ([-2.342768701975e-01, -2.734867024144e-01, 9.329090907977e-01], [1.662614942e-02, 2.157124132e-02, 2.748872712e-02]),
    ([4.482863052311e-01, -8.912789244848e-01, -6.827347443505e-02], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
    ([3.247455547385e-02, -9.704442491754e-01, 2.391304298685e-01], [1.119343191e-01, 8.391817659e-02, 5.768071860e-02]),
    ([-6.545370202575e-01, 7.415919844622e-01, 1.470463113916e-01], [4.582829028e-02, 4.884160683e-02, 4.504380003e-02]),
    ([1.465501756748e-01, -9.698658299449e-01, -1.946363735662e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
    ([-8.594762270370e-01, -4.867574163242e-01, 1.561019948994e-01], [4.086568579e-02, 3.963241354e-02, 3.617201746e-02]),
    ([-7.389968419547e-01, 2.939259189182e-01, -6.062105424431e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
    ([5.498145588642e-01, -6.143027961665e-01, 5.659823543919e-01], [1.451084018e-01, 1.053668931e-01, 6.629884243e-02]),
    ([6.597743609908e-02, -7.743069417841e-01, 6.293613730051e-01], [5.918930098e-02, 5.429405719e-02, 4.800654575e-02]),
    ([9.814392352065e-01, -4.479655689457e-02, -1.864679492237e-01], [0.000000000e+00, 0.000000000e+00, 0.000000000e+00]),
    ([7.361016900455e-01, -6.590953845733e-01, 1.541024852048e-01], [6.621131301e-01, 3.717409968e-01, 1.374270171e-01]),
    ([7.343135497844e-01, -6.505338834464e-01, 1.938795427351e-01], [6.325537562e-01, 3.570880592e-01, 1.359926611e-01]),
];

fn axis_b() -> Vec3 {
    Vec3::new(0.3, 1.0, 0.2).normalize()
}

fn set_a() -> SunskyLight {
    let p = SunskyParams { sun: SunPosition::Direction(Vec3::new(0.3, 0.5, 0.6)), ..Default::default() };
    SunskyLight::new(&p, &Transform::default()).unwrap()
}

fn set_b() -> SunskyLight {
    let p =
        SunskyParams { turbidity: 6.5, albedo: [0.1, 0.5, 0.8], complex_sun: true, sun_aperture: 3.0, sky_scale: 0.7, sun_scale: 1.3, ..Default::default() };
    SunskyLight::new(&p, &Transform::rotate(axis_b(), 35.0).unwrap()).unwrap()
}

const SET_C_XML: &str = r#"<emitter type="sunsky">
    <float name="latitude" value="48.85"/> <float name="longitude" value="2.35"/>
    <float name="timezone" value="1"/> <integer name="year" value="2024"/>
    <integer name="month" value="12"/> <integer name="day" value="21"/>
    <float name="hour" value="9.5"/> <float name="minute" value="12"/> <float name="second" value="30"/>
    <float name="turbidity" value="9.3"/> <float name="albedo" value="0.9"/>
    <float name="sun_aperture" value="1.5"/></emitter>"#;

fn load(xml: &str) -> crate::scene::error::SceneResult<World> {
    let scene = crate::scene::load_string(&format!(r#"<scene version="3.0.0">{xml}</scene>"#), std::path::Path::new("."), &[])?;
    Ok(World::new(&scene).unwrap_or_else(|e| panic!("{e}")))
}

/// |a − b| ≤ tol · max|b| per direction (channels compared together), zeros exact.
fn check(name: &str, eval: impl Fn(Vec3) -> Vec3, table: &[([f64; 3], [f64; 3])], tol: f64) {
    let mut worst = 0.0f64;
    for (d, want) in table {
        let d = Vec3::new(d[0] as f32, d[1] as f32, d[2] as f32);
        let got = eval(d).as_dvec3();
        let want = DVec3::from(*want);
        if want == DVec3::ZERO {
            assert_eq!(got, DVec3::ZERO, "{name}: {d} should be black");
            continue;
        }
        let err = (got - want).abs().max_element() / want.abs().max_element();
        worst = worst.max(err);
        assert!(err <= tol, "{name}: eval({d}) = {got}, Mitsuba {want} (rel {err:.2e})");
    }
    eprintln!("{name}: worst relative difference to Mitsuba {worst:.2e}");
}

#[test]
fn sunsky_eval_matches_mitsuba() {
    let (a, b) = (set_a(), set_b());
    check("A", |d| a.eval(d), &EVAL_A, 2e-4);
    check("B (complex sun, to_world)", |d| b.eval(d), &EVAL_B, 2e-4);
    let world = load(SET_C_XML).unwrap();
    check("C (date/location, XML)", |d| world.environment_radiance(d), &EVAL_C, 2e-4);
}

#[test]
fn sunsky_sun_direction_matches_mitsuba() {
    let dirs = [(set_a().sun_world_direction(), SUN_A), (set_b().sun_world_direction(), SUN_B)];
    let p = SunskyParams {
        turbidity: 9.3,
        albedo: [0.9; 3],
        sun_aperture: 1.5,
        sun: SunPosition::Time(SunTime {
            latitude: 48.85,
            longitude: 2.35,
            timezone: 1.0,
            year: 2024,
            month: 12,
            day: 21,
            hour: 9.5,
            minute: 12.0,
            second: 30.0,
        }),
        ..Default::default()
    };
    let c = SunskyLight::new(&p, &Transform::default()).unwrap();
    for (i, (got, want)) in dirs.into_iter().chain([(c.sun_world_direction(), SUN_C)]).enumerate() {
        let err = (got.as_dvec3() - DVec3::from(want)).length();
        eprintln!("sun direction {i}: {got} vs Mitsuba {want:?}: |Δ| = {err:.2e}");
        // Mitsuba's PSA is f32 (at 2024 its mean longitude is ≈ 155 rad, f32 ulp 1.5e-5):
        // without the fused c₀ + c₁n set C is 1.5e-5 off, with them 5e-7 (numpy model)
        assert!(err < 2e-6, "set {i}: sun {got} vs Mitsuba {want:?}");
    }
}

/// The sky table alone (sun_scale 0): chi-square over the upper hemisphere in (z, φ)
/// cells of 2 × 2 table cells, where the quadrature of the piecewise-constant pdf is
/// exact; and ∫ pdf = 1.
#[test]
fn sunsky_sky_sampling_chi2() {
    let p = SunskyParams { sun: SunPosition::Direction(Vec3::new(0.6, -0.2, 0.35)), sun_scale: 0.0, turbidity: 2.2, ..Default::default() };
    let s = SunskyLight::new(&p, &Transform::default()).unwrap();
    assert_eq!(s.sky_weight, 1.0);
    let r = test_sphere_sampler_range(|u| s.sample_local(u).unwrap_or(DVec3::ZERO), |v| s.pdf_local(v), (0.0, 1.0), (ROWS / 2, COLS / 2), 1_000_000, 11);
    eprintln!("chi2 sunsky sky table: {r}");
    assert!(r.passes(sidak_alpha(0.01, CHI2_TESTS)), "{r}");
    let total = crate::mc::chi2::pdf_integral_sphere(|v| s.pdf_local(v), (ROWS, COLS));
    assert!((total - 1.0).abs() < 1e-9, "∫ pdf dω = {total}");
}

/// The whole mixture (sky table and sun cone), histogrammed in the sun's frame over its
/// cone (sky samples elsewhere fall in the overflow cell with their expected count); the
/// cone's density integrates to 1 exactly; pdf_direction is the mixture of the two.
#[test]
fn sunsky_mixture_sampling_chi2() {
    let p = SunskyParams { sun: SunPosition::Direction(Vec3::new(0.2, 0.4, 0.7)), sun_aperture: 6.0, complex_sun: true, ..Default::default() };
    let to_world = Transform::rotate(Vec3::new(1.0, 0.0, 0.0), -90.0).unwrap();
    let s = SunskyLight::new(&p, &to_world).unwrap();
    assert!(s.sky_weight > 0.1 && s.sky_weight < 0.9, "{}", s.sky_weight);
    let (t, b) = s.sun.any_orthonormal_pair();
    let to_cone = |v: DVec3| DVec3::new(v.dot(t), v.dot(b), v.dot(s.sun));
    let from_cone = |c: DVec3| t * c.x + b * c.y + s.sun * c.z;
    let r = test_sphere_sampler_range(
        |u| s.sample_local(u).map(to_cone).unwrap_or(DVec3::ZERO),
        |c| s.pdf_local(from_cone(c)),
        (s.cos_cut, 1.0),
        (8, 16),
        1_000_000,
        12,
    );
    eprintln!("chi2 sunsky mixture (sun cone chart): {r}");
    assert!(r.passes(sidak_alpha(0.01, CHI2_TESTS)), "{r}");
    // ∫ p_sun dω over its cone (midpoints in (z, φ) of the sun's frame; dz dφ = dω),
    // and nothing outside it
    let (nz, nphi) = (64, 64);
    let dz = (1.0 - s.cos_cut) / nz as f64;
    let mut cone = 0.0;
    for i in 0..nz {
        for j in 0..nphi {
            let (z, phi) = (s.cos_cut + (i as f64 + 0.5) * dz, (j as f64 + 0.5) / nphi as f64 * TAU);
            cone += s.sun_pdf(from_cone(local_direction(z, phi))) * dz * TAU / nphi as f64;
        }
    }
    assert!((cone - 1.0).abs() < 1e-6, "∫ p_sun dω = {cone}");
    assert_eq!(s.sun_pdf(from_cone(local_direction(s.cos_cut - 1e-6, 0.3))), 0.0);
    let sky = crate::mc::chi2::pdf_integral_sphere(|v| s.sky_pdf(v), (ROWS, COLS));
    assert!((sky - 1.0).abs() < 1e-9, "∫ p_sky dω = {sky}");
    // world-space queries: sample and pdf_direction agree, radiance is eval, support
    // (a world direction rounded to f32 can cross the sun's rim, where the cone's pdf
    // steps and the limb-darkened radiance has an infinite slope: a few per mille may)
    let mut rng = crate::mc::rng::Pcg32::for_sample(3, 0, 0);
    let (n, mut mismatched) = (20_000, 0);
    for _ in 0..n {
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        if let Some((wi, l, pdf)) = s.sample_direction(u) {
            let q = s.pdf_direction(wi);
            if (q - pdf).abs() > 1e-4 * pdf || (s.eval(wi) - l).abs().max_element() > 1e-4 * l.abs().max_element() {
                mismatched += 1;
            }
        }
        let d = crate::mc::warp::uniform_sphere(DVec2::new(rng.next_f64(), rng.next_f64())).as_vec3();
        let v = s.local(d);
        let want = s.sky_weight * s.sky_pdf(v) + (1.0 - s.sky_weight) * s.sun_pdf(v);
        assert!(((s.pdf_direction(d) as f64) - want).abs() <= 1e-6 * want.max(1e-3));
        if s.eval(d) != Vec3::ZERO {
            assert!(s.pdf_direction(d) > 0.0, "radiance without density at {d}");
        }
    }
    assert!(mismatched <= n / 500, "{mismatched} of {n} samples disagree with pdf_direction / eval");
}

/// A sun below the horizon: nothing at all (sky included), as Mitsuba.
#[test]
fn sunsky_sun_below_the_horizon_is_black() {
    let p = SunskyParams { sun: SunPosition::Direction(Vec3::new(0.3, 0.2, -0.1)), ..Default::default() };
    let s = SunskyLight::new(&p, &Transform::default()).unwrap();
    assert_eq!(s.eval(Vec3::Z), Vec3::ZERO);
    assert!(s.sample_direction(Vec2::new(0.3, 0.6)).is_none());
    assert_eq!(s.integral(), Vec3::ZERO);
}

#[test]
fn sunsky_bad_parameters_are_refused() {
    for (body, want) in [
        (r#"<vector name="sun_direction" x="0" y="1" z="1"/><float name="hour" value="9"/>"#, "hour"),
        (r#"<float name="turbidity" value="11"/>"#, "turbidity"),
        (r#"<float name="albedo" value="1.5"/>"#, "albedo"),
        (r#"<rgb name="albedo" value="0.2, -0.1, 0.3"/>"#, "albedo"),
        (r#"<float name="sun_aperture" value="0"/>"#, "sun_aperture"),
        (r#"<float name="sun_scale" value="-1"/>"#, "sun_scale"),
        (r#"<string name="hour" value="9"/>"#, "hour"),
        (r#"<float name="sun_radius" value="1"/>"#, "sun_radius"),
        (r#"<integer name="year" value="2000000000"/>"#, "year"),
        (r#"<texture type="checkerboard" name="albedo"/>"#, "albedo"),
    ] {
        let err = match load(&format!(r#"<emitter type="sunsky">{body}</emitter>"#)) {
            Ok(_) => panic!("{body} accepted"),
            Err(e) => e.to_string(),
        };
        assert!(err.contains(want) && err.contains(":1"), "{body}: {err}");
    }
}
