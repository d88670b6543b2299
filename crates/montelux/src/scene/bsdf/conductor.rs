//! Smooth conductor: a perfect mirror whose reflectance is the Fresnel reflectance of a
//! metal with complex index of refraction η + ik (relative to the outside), per channel, as
//! Mitsuba 3's `conductor` plugin:
//!
//!   wo = (−wi_x, −wi_y, wi_z),   weight = specular · F_c(cos θi, η, k),   pdf = 1 (Dirac),
//!
//! eval and pdf are 0 (a Dirac lobe), and one-sided: nothing for wi.z ≤ 0. The unpolarised
//! conductor Fresnel term (Moeller, "Optics", as Mitsuba's `fresnel_conductor`): with
//! c = cos θi, s² = 1 − c², t = η² − k² − s², a² + b² = √(t² + 4η²k²), a = √((a² + b² + t)/2),
//!
//!   R_s = (a² + b² + c² − 2ac) / (a² + b² + c² + 2ac),
//!   R_p = R_s · ((a² + b²)c² + s⁴ − 2ac·s²) / ((a² + b²)c² + s⁴ + 2ac·s²),
//!   F_c = (R_s + R_p)/2.
//!
//! η = 0, k = 1 gives F_c ≡ 1 (Mitsuba's default, `material = "none"`). Named materials
//! (`material = "Au"` …) use the RGB values of [`named_conductor`].
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `material` | string | `none` | a measured metal by Mitsuba's name ([`CONDUCTOR_MATERIALS`]); `none`: η = 0, k = 1, a perfect mirror |
//! | `eta`, `k` | spectrum or texture | 0, 1 | the complex IOR η + ik (instead of `material`) |
//! | `specular_reflectance` | spectrum or texture | 1 | a factor on the reflectance (not physical) |

use glam::{Vec2, Vec3};

use super::types::{surface_bsdf, BsdfSample};
use crate::input::excerpt;
use crate::scene::color::SpectrumRole;
use crate::scene::error::SceneResult;
use crate::scene::properties::{color, BuildContext, Built, Properties};
use crate::scene::spectrum::SpectrumParam;
use crate::scene::texture::Color;
use crate::scene::texture::SurfaceContext;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conductor {
    pub eta: Color,
    pub k: Color,
    pub specular_reflectance: Color,
}

/// Unpolarised Fresnel reflectance of a conductor of complex relative index η + ik, per
/// channel, at incidence cos θi (≥ 0 is the side the normal points to).
#[inline]
pub fn fresnel_conductor(cos_theta_i: f32, eta: Vec3, k: Vec3) -> Vec3 {
    let c2 = cos_theta_i * cos_theta_i;
    let s2 = 1.0 - c2;
    let s4 = s2 * s2;
    let temp_1 = eta * eta - k * k - Vec3::splat(s2);
    let a2pb2 = (temp_1 * temp_1 + 4.0 * k * k * eta * eta).max(Vec3::ZERO).sqrt();
    let a = (0.5 * (a2pb2 + temp_1)).max(Vec3::ZERO).sqrt();
    let term_1 = a2pb2 + Vec3::splat(c2);
    let term_2 = 2.0 * cos_theta_i * a;
    let r_s = (term_1 - term_2) / (term_1 + term_2);
    let term_3 = a2pb2 * c2 + Vec3::splat(s4);
    let term_4 = term_2 * s2;
    let r_p = r_s * (term_3 - term_4) / (term_3 + term_4);
    0.5 * (r_s + r_p)
}

impl Conductor {
    /// A perfect mirror (η = 0, k = 1: F = 1), Mitsuba's default.
    pub fn mirror() -> Self {
        Conductor { eta: Color::Constant(Vec3::ZERO), k: Color::Constant(Vec3::ONE), specular_reflectance: Color::Constant(Vec3::ONE) }
    }

    /// Dirac only: light sampling cannot help.
    pub fn is_smooth(&self) -> bool {
        false
    }

    #[inline]
    pub fn eval(&self, _ctx: &SurfaceContext, _wi: Vec3, _wo: Vec3) -> Vec3 {
        Vec3::ZERO
    }

    #[inline]
    pub fn pdf(&self, _ctx: &SurfaceContext, _wi: Vec3, _wo: Vec3) -> f32 {
        0.0
    }

    /// The mirror direction, weighted by specular · F_c (no random numbers used).
    #[inline]
    pub fn sample(&self, ctx: &SurfaceContext, wi: Vec3, _u1: f32, _u2: Vec2) -> Option<BsdfSample> {
        if wi.z.is_nan() || wi.z <= 0.0 {
            return None;
        }
        let (t, uv) = (ctx.textures, ctx.uv);
        let f = fresnel_conductor(wi.z, self.eta.eval(t, uv), self.k.eval(t, uv));
        Some(BsdfSample { wo: Vec3::new(-wi.x, -wi.y, wi.z), pdf: 1.0, weight: self.specular_reflectance.eval(t, uv) * f, delta: true, eta: 1.0 })
    }

    /// Reflectance at normal incidence (for summaries).
    pub fn albedo(&self, ctx: &SurfaceContext) -> Vec3 {
        let (t, uv) = (ctx.textures, ctx.uv);
        self.specular_reflectance.eval(t, uv) * fresnel_conductor(1.0, self.eta.eval(t, uv), self.k.eval(t, uv))
    }
}

surface_bsdf!(Conductor);

/// The (η, k) in linear sRGB that Mitsuba 3's RGB variants use for a named conductor
/// (`material` of `conductor` / `roughconductor`), or (0, 1) for `"none"`; `None` for an
/// unknown name (names are case-sensitive, as Mitsuba's data file names).
pub fn named_conductor(name: &str) -> Option<([f32; 3], [f32; 3])> {
    if name == "none" {
        return Some(([0.0; 3], [1.0; 3]));
    }
    CONDUCTOR_IOR.iter().find(|e| e.0 == name).map(|e| (e.1, e.2))
}

/// (name, η, k) for each of Mitsuba's measured conductors, in linear sRGB.
///
/// Provenance: computed from Mitsuba 3's spectral data files `data/ior/<name>.eta.spd` and
/// `<name>.k.spd` (the mitsuba-data repository, as shipped with Mitsuba 3.9.1) with this
/// crate's conversion, `scene::color::spectrum_to_rgb(…, SpectrumRole::Emission)`: the
/// 1000-point CIE 1931 sum without the D65 weight and clamped to ≥ 0, which is what Mitsuba's
/// `ior_from_file` does in RGB mode (`spectrum_list_to_srgb(λ, v, bounded = false,
/// d65 = false)`). Regenerate with `MITSUBA_IOR_DIR=…/mitsuba/data/ior cargo test -p
/// montelux --lib render_bsdf_conductor_table_from_spd -- --ignored --nocapture`.
#[rustfmt::skip]
pub const CONDUCTOR_IOR: &[(&str, [f32; 3], [f32; 3])] = &[
    ("a-C", [2.9440458, 2.2271364, 1.9681617], [0.8874649, 0.7992985, 0.81529]),
    ("Ag", [0.1552762, 0.116727956, 0.13838764], [4.8283544, 3.1222224, 2.1469011]),
    ("Al", [1.6575009, 0.8804047, 0.52124447], [9.223811, 6.269502, 4.837004]),
    ("AlAs", [3.605296, 3.2329378, 2.2163184], [0.0006794373, 0.0, 0.0075127096]),
    ("AlAs_palik", [3.605296, 3.2329378, 2.2163184], [0.0006794373, 0.0, 0.0075127096]),
    ("AlSb", [0.0, 4.1393747, 4.6692543], [0.0, 0.09400908, 1.30057]),
    ("AlSb_palik", [0.0, 4.1393747, 4.6692543], [0.0, 0.09400908, 1.30057]),
    ("Au", [0.14303598, 0.37530708, 1.4420453], [3.982997, 2.3855565, 1.6033592]),
    ("Be", [4.1850123, 3.1850293, 2.7840612], [3.835466, 3.0101223, 2.8689942]),
    ("Be_palik", [4.1850123, 3.1850293, 2.7840612], [3.835466, 3.0101223, 2.8689942]),
    ("Cr", [4.3696675, 2.9165053, 1.6549046], [5.206547, 4.231306, 3.7546988]),
    ("CsI", [2.1448998, 1.7023189, 1.6624272], [0.0, 0.0, 0.0]),
    ("CsI_palik", [2.1448998, 1.7023189, 1.6624272], [0.0, 0.0, 0.0]),
    ("Cu", [0.20100546, 0.9237495, 1.1022154], [3.9132621, 2.4530451, 2.1420898]),
    ("Cu_palik", [0.21322852, 0.9197154, 1.1024107], [3.9218733, 2.4573317, 2.136584]),
    ("Cu2O", [3.5517726, 2.9498694, 2.7518752], [0.11420702, 0.19389686, 0.6061339]),
    ("Cu2O_palik", [3.5517726, 2.9498694, 2.7518752], [0.11420702, 0.19389686, 0.6061339]),
    ("CuO", [3.2475412, 2.447805, 2.2102196], [0.52108955, 0.57003075, 0.72217894]),
    ("CuO_palik", [3.2475412, 2.447805, 2.2102196], [0.52108955, 0.57003075, 0.72217894]),
    ("d-C", [2.7087197, 2.3188257, 2.2288976], [0.0, 0.0, 0.0]),
    ("d-C_palik", [2.7087197, 2.3188257, 2.2288976], [0.0, 0.0, 0.0]),
    ("Hg", [2.3989387, 1.440028, 0.9095704], [6.327587, 4.371925, 3.4217637]),
    ("Hg_palik", [2.3989387, 1.440028, 0.9095704], [6.327587, 4.371925, 3.4217637]),
    ("HgTe", [4.77904, 3.2311962, 2.6599011], [1.6316127, 1.5808104, 1.7292874]),
    ("HgTe_palik", [4.77904, 3.2311962, 2.6599011], [1.6316127, 1.5808104, 1.7292874]),
    ("Ir", [3.0863, 2.0821905, 1.6179144], [5.592153, 4.067088, 3.267312]),
    ("Ir_palik", [3.0863, 2.0821905, 1.6179144], [5.592153, 4.067088, 3.267312]),
    ("K", [0.06404319, 0.046409767, 0.03818492], [2.1041996, 1.3489399, 0.9131259]),
    ("K_palik", [0.06404319, 0.046409767, 0.03818492], [2.1041996, 1.3489399, 0.9131259]),
    ("Li", [0.26579094, 0.19561832, 0.22094862], [3.5401552, 2.3111234, 1.6686072]),
    ("Li_palik", [0.26579094, 0.19561832, 0.22094862], [3.5401552, 2.3111234, 1.6686072]),
    ("MgO", [2.0895839, 1.6507235, 1.594879], [4.3326957e-12, 0.0, 2.4986459e-11]),
    ("MgO_palik", [2.0895839, 1.6507235, 1.594879], [4.3326957e-12, 0.0, 2.4986459e-11]),
    ("Mo", [4.483974, 3.5251307, 2.7763104], [4.1114373, 3.420827, 3.1506073]),
    ("Mo_palik", [4.483974, 3.5251307, 2.7763104], [4.1114373, 3.420827, 3.1506073]),
    ("Na_palik", [0.060269352, 0.056140948, 0.061988436], [3.1792734, 2.1124904, 1.5790411]),
    ("Nb", [3.420074, 2.7900932, 2.3956294], [3.4413943, 2.7376661, 2.5797458]),
    ("Nb_palik", [3.420074, 2.7900932, 2.3956294], [3.4413943, 2.7376661, 2.5797458]),
    ("Ni_palik", [2.3673046, 1.6633731, 1.4670781], [4.4988117, 3.050153, 2.3454392]),
    ("Rh", [2.5857933, 1.8602164, 1.5542634], [6.7822604, 4.7029877, 3.976073]),
    ("Rh_palik", [2.5857933, 1.8602164, 1.5542634], [6.7822604, 4.7029877, 3.976073]),
    ("Se", [4.0583115, 2.842935, 2.8208532], [0.75404954, 0.6384436, 0.5218075]),
    ("Se_palik", [4.0583115, 2.842935, 2.8208532], [0.75404954, 0.6384436, 0.5218075]),
    ("SiC", [3.1723416, 2.5259717, 2.4793706], [7.5376636e-7, 0.0, 1.0192531e-5]),
    ("SiC_palik", [3.1723416, 2.5259717, 2.4793706], [7.5376636e-7, 0.0, 1.0192531e-5]),
    ("SnTe", [4.5242496, 1.981645, 1.2815913], [0.0, 0.0, 0.0]),
    ("SnTe_palik", [4.5242496, 1.981645, 1.2815913], [0.0, 0.0, 0.0]),
    ("Ta", [2.062721, 2.3929389, 2.6279287], [2.4083598, 1.7414864, 1.9470278]),
    ("Ta_palik", [2.062721, 2.3929389, 2.6279287], [2.4083598, 1.7414864, 1.9470278]),
    ("Te", [7.3902335, 4.482105, 2.637106], [3.2560222, 3.5270588, 3.2920542]),
    ("Te_palik", [7.3902335, 4.482105, 2.637106], [3.2560222, 3.5270588, 3.2920542]),
    ("ThF4", [1.8307136, 1.4422286, 1.3876477], [0.0, 0.0, 0.0]),
    ("ThF4_palik", [1.8307136, 1.4422286, 1.3876477], [0.0, 0.0, 0.0]),
    ("TiC", [3.7005284, 2.8374221, 2.582287], [3.265635, 2.3515894, 2.1727908]),
    ("TiC_palik", [3.7005284, 2.8374221, 2.582287], [3.265635, 2.3515894, 2.1727908]),
    ("TiN", [1.6484497, 1.150516, 1.3798234], [3.368328, 1.9434981, 1.1020676]),
    ("TiN_palik", [1.6484497, 1.150516, 1.3798234], [3.368328, 1.9434981, 1.1020676]),
    ("TiO2", [3.45661, 2.801736, 2.905175], [0.000105264844, 0.0, 0.0006528865]),
    ("TiO2_palik", [3.45661, 2.801736, 2.905175], [0.000105264844, 0.0, 0.0006528865]),
    ("VC", [3.657566, 2.7527359, 2.5326717], [3.0683007, 2.1986876, 1.9631928]),
    ("VC_palik", [3.657566, 2.7527359, 2.5326717], [3.0683007, 2.1986876, 1.9631928]),
    ("V_palik", [4.277582, 3.5129488, 2.7610714], [3.4913008, 2.8894548, 3.111522]),
    ("VN", [2.865602, 2.119189, 1.9400913], [3.0322428, 2.0561156, 1.6163064]),
    ("VN_palik", [2.865602, 2.119189, 1.9400913], [3.0322428, 2.0561156, 1.6163064]),
    ("W", [4.3708167, 3.3002465, 2.9984074], [3.5006406, 2.604874, 2.2732332]),
];

/// Mitsuba's measured conductor presets (`material` of conductor / roughconductor).
pub const CONDUCTOR_MATERIALS: &[&str] = &[
    "a-C",
    "Ag",
    "Al",
    "AlAs",
    "AlAs_palik",
    "AlSb",
    "AlSb_palik",
    "Au",
    "Be",
    "Be_palik",
    "Cr",
    "CsI",
    "CsI_palik",
    "Cu",
    "Cu_palik",
    "Cu2O",
    "Cu2O_palik",
    "CuO",
    "CuO_palik",
    "d-C",
    "d-C_palik",
    "Hg",
    "Hg_palik",
    "HgTe",
    "HgTe_palik",
    "Ir",
    "Ir_palik",
    "K",
    "K_palik",
    "Li",
    "Li_palik",
    "MgO",
    "MgO_palik",
    "Mo",
    "Mo_palik",
    "Na_palik",
    "Nb",
    "Nb_palik",
    "Ni_palik",
    "Rh",
    "Rh_palik",
    "Se",
    "Se_palik",
    "SiC",
    "SiC_palik",
    "SnTe",
    "SnTe_palik",
    "Ta",
    "Ta_palik",
    "Te",
    "Te_palik",
    "ThF4",
    "ThF4_palik",
    "TiC",
    "TiC_palik",
    "TiN",
    "TiN_palik",
    "TiO2",
    "TiO2_palik",
    "VC",
    "VC_palik",
    "V_palik",
    "VN",
    "VN_palik",
    "W",
];

/// Complex index of refraction η + i k of a conductor, as a file gives it.
#[derive(Clone, Debug, PartialEq)]
pub enum ConductorIor {
    /// A measured preset by Mitsuba's name (e.g. "Au", "Cu", "Al").
    Material(String),
    /// Explicit η and k (Mitsuba's `material="none"` is η = 0, k = 1: a perfect mirror).
    Explicit { eta: SpectrumParam, k: SpectrumParam },
}

impl ConductorIor {
    /// Read `material`, or `eta` and `k`.
    pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<ConductorIor> {
        let material = props.opt_string("material")?;
        let explicit = props.has("eta") || props.has("k");
        match material {
            Some((m, loc)) if m != "none" => {
                if explicit {
                    return Err(loc.err("give either eta/k or material, not both"));
                }
                if !CONDUCTOR_MATERIALS.contains(&m.as_str()) {
                    return Err(loc.err(format!("unknown conductor material {} (known: {}, none)", excerpt(&m), CONDUCTOR_MATERIALS.join(", "))));
                }
                Ok(ConductorIor::Material(m))
            }
            _ => Ok(ConductorIor::Explicit {
                eta: props.spectrum(cx, "eta", SpectrumParam::uniform(0.0))?,
                k: props.spectrum(cx, "k", SpectrumParam::uniform(1.0))?,
            }),
        }
    }

    /// (η, k) as the renderer's colours.
    pub fn build(&self, cx: &dyn BuildContext) -> Built<(Color, Color)> {
        match self {
            ConductorIor::Material(name) => match named_conductor(name) {
                Some((eta, k)) => Ok((Color::Constant(Vec3::from(eta)), Color::Constant(Vec3::from(k)))),
                None => Err(crate::scene::properties::Unevaluable::of_plugin(format!("conductor material \"{name}\""))),
            },
            ConductorIor::Explicit { eta, k } => {
                Ok((color(cx, eta, SpectrumRole::Unbounded, "conductor eta", true)?, color(cx, k, SpectrumRole::Unbounded, "conductor k", true)?))
            }
        }
    }
}

/// The `conductor` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Built<Conductor>> {
    let ior = ConductorIor::from_properties(props, cx)?;
    let specular_reflectance = props.spectrum(cx, "specular_reflectance", SpectrumParam::uniform(1.0))?;
    let cx = &*cx;
    Ok((|| {
        let (eta, k) = ior.build(cx)?;
        Ok(Conductor { eta, k, specular_reflectance: color(cx, &specular_reflectance, SpectrumRole::Reflectance, "specular_reflectance", true)? })
    })())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::rng::Pcg32;

    fn ctx() -> SurfaceContext<'static> {
        SurfaceContext::new(Vec2::ZERO, &[])
    }

    fn gold() -> Conductor {
        let (eta, k) = named_conductor("Au").unwrap();
        Conductor { eta: Color::Constant(Vec3::from(eta)), k: Color::Constant(Vec3::from(k)), ..Conductor::mirror() }
    }

    #[test]
    fn render_bsdf_conductor_fresnel_limits() {
        // the default (η = 0, k = 1) reflects everything at every angle
        for c in [0.0, 0.1, 0.5, 0.9, 1.0] {
            let f = fresnel_conductor(c, Vec3::ZERO, Vec3::ONE);
            assert!((f - Vec3::ONE).abs().max_element() < 1e-6, "{c}: {f}");
        }
        // k = 0 is a dielectric: normal incidence ((η−1)/(η+1))², grazing 1
        let f = fresnel_conductor(1.0, Vec3::splat(1.5), Vec3::ZERO);
        assert!((f.x - 0.04).abs() < 1e-6, "{f}");
        let f = fresnel_conductor(0.0, Vec3::splat(1.5), Vec3::ZERO);
        assert!((f.x - 1.0).abs() < 1e-6, "{f}");
        // normal incidence of a metal: ((η−1)² + k²)/((η+1)² + k²)
        let (eta, k) = (Vec3::new(0.2, 0.9, 1.4), Vec3::new(3.9, 2.4, 1.6));
        let f = fresnel_conductor(1.0, eta, k);
        let expect = ((eta - 1.0) * (eta - 1.0) + k * k) / ((eta + 1.0) * (eta + 1.0) + k * k);
        assert!((f - expect).abs().max_element() < 1e-6, "{f} vs {expect}");
    }

    #[test]
    fn render_bsdf_conductor_mirror_sample() {
        let c = Conductor::mirror();
        let mut rng = Pcg32::new(5, 6);
        // white furnace: every sample carries exactly 1
        for _ in 0..1000 {
            let wi = crate::scene::bsdf::cosine::cosine_hemisphere(Vec2::new(rng.next_f32(), rng.next_f32()));
            if wi.z <= 0.0 {
                continue;
            }
            let s = c.sample(&ctx(), wi, rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32())).unwrap();
            assert!(s.delta && s.pdf == 1.0 && s.eta == 1.0);
            assert_eq!(s.wo, Vec3::new(-wi.x, -wi.y, wi.z));
            assert!((s.weight - Vec3::ONE).abs().max_element() < 1e-6, "{}", s.weight);
            assert_eq!(c.eval(&ctx(), wi, s.wo), Vec3::ZERO);
            assert_eq!(c.pdf(&ctx(), wi, s.wo), 0.0);
        }
        assert!(!c.is_smooth());
        // one-sided
        assert!(c.sample(&ctx(), Vec3::new(0.0, 0.6, -0.8), 0.5, Vec2::splat(0.5)).is_none());
        assert!(c.sample(&ctx(), Vec3::new(1.0, 0.0, 0.0), 0.5, Vec2::splat(0.5)).is_none());
        // specular reflectance scales the weight
        let tinted = Conductor { specular_reflectance: Color::Constant(Vec3::new(0.2, 0.5, 0.9)), ..c };
        let s = tinted.sample(&ctx(), Vec3::new(0.6, 0.0, 0.8), 0.5, Vec2::splat(0.5)).unwrap();
        assert!((s.weight - Vec3::new(0.2, 0.5, 0.9)).abs().max_element() < 1e-6);
    }

    /// Mitsuba 3.9.1 `scalar_rgb`: `mi.traverse(mi.load_dict({'type': 'conductor',
    /// 'material': name}))` → (eta.value, k.value).
    const MITSUBA_NAMED: [(&str, [f32; 3], [f32; 3]); 5] = [
        ("Au", [0.14303598, 0.37530708, 1.4420453], [3.982997, 2.3855565, 1.6033592]),
        ("Cu", [0.20100547, 0.9237495, 1.1022154], [3.9132621, 2.4530451, 2.1420898]),
        ("Al", [1.6575009, 0.8804047, 0.52124447], [9.223811, 6.269502, 4.837004]),
        ("Ag", [0.1552762, 0.116727956, 0.13838764], [4.8283544, 3.1222224, 2.1469011]),
        ("Cr", [4.3696675, 2.9165053, 1.6549046], [5.206547, 4.231306, 3.7546988]),
    ];

    #[test]
    fn render_bsdf_conductor_matches_mitsuba() {
        for (name, eta, k) in MITSUBA_NAMED {
            let (e, kk) = named_conductor(name).unwrap();
            for c in 0..3 {
                assert!((e[c] - eta[c]).abs() <= 1e-6 * eta[c].max(1.0), "{name} η: {e:?} vs {eta:?}");
                assert!((kk[c] - k[c]).abs() <= 1e-6 * k[c].max(1.0), "{name} k: {kk:?} vs {k:?}");
            }
        }
        // Mitsuba: conductor {material: Au, specular_reflectance: rgb(0.9, 0.8, 0.7)},
        // sample(ctx, si(wi = normalize(wi)), 0.5, (0.5, 0.5)) → (bs.wo, bs.pdf = 1, weight)
        let c = Conductor { specular_reflectance: Color::Constant(Vec3::new(0.9, 0.8, 0.7)), ..gold() };
        for (wi, wo, weight) in [
            ([0.3, 0.2, 0.9], [-0.3094264, -0.20628427, 0.92827916], [0.86994606, 0.6415121, 0.22727247]),
            ([0.9, -0.3, 0.15], [-0.9370426, 0.31234753, 0.15617377], [0.86843175, 0.7077796, 0.43220505]),
        ] {
            let s = c.sample(&ctx(), Vec3::from(wi).normalize(), 0.5, Vec2::splat(0.5)).unwrap();
            assert!((s.wo - Vec3::from(wo)).abs().max_element() < 1e-6, "{}", s.wo);
            assert!((s.weight - Vec3::from(weight)).abs().max_element() < 1e-5, "{} vs {weight:?}", s.weight);
            assert!(s.delta && s.pdf == 1.0);
        }
    }

    #[test]
    fn render_bsdf_conductor_names() {
        assert_eq!(named_conductor("none"), Some(([0.0; 3], [1.0; 3])));
        assert_eq!(named_conductor("Unobtainium"), None);
        assert_eq!(named_conductor("au"), None);
        // every preset the scene loader accepts has data, and no more
        for name in CONDUCTOR_MATERIALS {
            let (eta, k) = named_conductor(name).unwrap_or_else(|| panic!("{name}"));
            assert!(eta.iter().chain(k.iter()).all(|v| v.is_finite() && *v >= 0.0), "{name}");
        }
        assert_eq!(CONDUCTOR_IOR.len(), CONDUCTOR_MATERIALS.len());
    }

    /// Rebuilds [`CONDUCTOR_IOR`] from Mitsuba's `.spd` files (directory in
    /// `MITSUBA_IOR_DIR`), prints it, and checks the embedded table against it.
    #[test]
    #[ignore]
    fn render_bsdf_conductor_table_from_spd() {
        use crate::scene::color::{spectrum_to_rgb, SpectrumRole};
        use crate::scene::spectrum::Spectrum;
        let Ok(dir) = std::env::var("MITSUBA_IOR_DIR") else {
            eprintln!("set MITSUBA_IOR_DIR to Mitsuba's data/ior directory");
            return;
        };
        let rgb = |name: &str, part: &str| -> [f32; 3] {
            let text = std::fs::read_to_string(format!("{dir}/{name}.{part}.spd")).unwrap();
            let (mut wavelengths, mut values) = (Vec::new(), Vec::new());
            for line in text.lines() {
                let line = line.split('#').next().unwrap_or("");
                let mut it = line.split_whitespace().map(|t| t.parse::<f32>().unwrap());
                if let (Some(w), Some(v)) = (it.next(), it.next()) {
                    wavelengths.push(w);
                    values.push(v);
                }
            }
            // no D65 weight, clamped at 0: Mitsuba's spectrum_list_to_srgb(…, false, false)
            spectrum_to_rgb(&Spectrum::Sampled { wavelengths, values }, SpectrumRole::Emission).unwrap()
        };
        for name in CONDUCTOR_MATERIALS {
            let (eta, k) = (rgb(name, "eta"), rgb(name, "k"));
            println!("    (\"{name}\", {eta:?}, {k:?}),");
            if let Some((e, kk)) = named_conductor(name) {
                for c in 0..3 {
                    assert!((e[c] - eta[c]).abs() <= 1e-6 * eta[c].max(1.0), "{name} η");
                    assert!((kk[c] - k[c]).abs() <= 1e-6 * k[c].max(1.0), "{name} k");
                }
            }
        }
    }
}
