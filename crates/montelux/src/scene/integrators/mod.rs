//! Integrators: `<integrator type="…">`, one plugin per file (registry::INTEGRATORS). Each
//! reads its own parameters from the property bag and builds a typed [`Integrator`]; the
//! renderer (render/request.rs, render/outputs.rs) matches on that value, never on a name.
//!
//! | plugin | file | rendered as |
//! |---|---|---|
//! | `path` | path.rs | the path tracer |
//! | `direct` | direct.rs | direct illumination (MIS of emitter and BSDF samples) |
//! | `depth` | depth.rs | the distance to the first hit, R = G = B = t (0 for a miss) |
//! | `aov` | aov.rs | nested integrators plus geometric AOV channels |
//! | `moment` | moment.rs | nested integrators' XYZ first and second moments |
//! | `volpath`, `volpathmis` | volpath.rs | volumetric path tracing through participating media |
//! | `ptracer` | ptracer.rs | particle tracing from the emitters, splatted (render/ptracer.rs) |
//! | `stokes prb prb_basic prbvolpath direct_projective prb_projective` | refused.rs | read, refused at render time |
//!
//! Nested integrators (`aov`, `moment`) are built through [`IntegratorContext`], which the
//! scene reader implements: the plugin asks for the integrator a nested element designates.

pub mod aov;
pub mod depth;
pub mod direct;
pub mod moment;
pub mod path;
pub mod ptracer;
pub mod refused;
pub mod volpath;

use std::collections::BTreeMap;

use super::error::SceneResult;
use super::properties::{Prop, Properties, Value};

/// Mitsuba 3's default depths of its path tracers (`max_depth` −1: unbounded; Russian
/// roulette from `rr_depth` 5), the one place they are written.
pub const DEFAULT_MAX_DEPTH: i32 = -1;
pub const DEFAULT_RR_DEPTH: i32 = 5;

/// A parameter value kept by name (path, direct and the refused integrators keep every
/// scalar parameter they do not read, as Mitsuba's base classes accept `timeout`,
/// `samples_per_pass`, …).
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    Float(f64),
    Integer(i64),
    Boolean(bool),
    String(String),
}

impl std::fmt::Display for ParamValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParamValue::Float(v) => write!(f, "{v}"),
            ParamValue::Integer(v) => write!(f, "{v}"),
            ParamValue::Boolean(v) => write!(f, "{v}"),
            ParamValue::String(v) => write!(f, "{v:?}"),
        }
    }
}

/// What a scene's `<integrator>` built.
#[derive(Clone, Debug, PartialEq)]
pub enum Integrator {
    Path(path::Path),
    Direct(direct::Direct),
    Depth(depth::Depth),
    Aov(aov::Aov),
    Moment(moment::Moment),
    /// `volpath` / `volpathmis`.
    VolPath(volpath::VolPath),
    /// `ptracer`: light paths splatted into the film.
    PTracer(ptracer::PTracer),
    /// Read (its parameters kept), refused at render time.
    Refused(refused::Refused),
}

impl Default for Integrator {
    /// Mitsuba's default: `path` with its default depths.
    fn default() -> Self {
        Integrator::Path(path::Path::default())
    }
}

impl Integrator {
    /// Mitsuba's plugin name.
    pub fn name(&self) -> &str {
        match self {
            Integrator::Path(_) => "path",
            Integrator::Direct(_) => "direct",
            Integrator::Depth(_) => "depth",
            Integrator::Aov(_) => "aov",
            Integrator::Moment(_) => "moment",
            Integrator::VolPath(v) => {
                if v.spectral_mis {
                    "volpathmis"
                } else {
                    "volpath"
                }
            }
            Integrator::PTracer(_) => "ptracer",
            Integrator::Refused(r) => &r.plugin,
        }
    }

    /// The name with the nested integrators, for summaries: `moment(path)`, `aov(path, direct)`.
    pub fn describe(&self) -> String {
        match self {
            Integrator::Aov(a) if !a.nested.is_empty() => format!("aov({})", a.nested.iter().map(|(_, i)| i.describe()).collect::<Vec<_>>().join(", ")),
            Integrator::Moment(m) => format!("moment({})", m.nested.iter().map(|(_, i)| i.describe()).collect::<Vec<_>>().join(", ")),
            other => other.name().to_string(),
        }
    }

    /// The longest path of a path-tracing integrator, or of the first one a wrapper nests
    /// (−1: unbounded, also for those without a depth), for summaries.
    pub fn max_depth(&self) -> i32 {
        match self {
            Integrator::Path(p) => p.max_depth,
            Integrator::VolPath(v) => v.max_depth,
            Integrator::PTracer(p) => p.max_depth,
            Integrator::Refused(r) => r.max_depth,
            Integrator::Aov(a) => a.nested.first().map_or(DEFAULT_MAX_DEPTH, |(_, i)| i.max_depth()),
            Integrator::Moment(m) => m.first().max_depth(),
            _ => DEFAULT_MAX_DEPTH,
        }
    }

    /// The parameters kept by name (those its plugin does not read itself).
    pub fn params(&self) -> Option<&BTreeMap<String, ParamValue>> {
        match self {
            Integrator::Path(p) => Some(&p.params),
            Integrator::Direct(d) => Some(&d.params),
            Integrator::VolPath(v) => Some(&v.params),
            Integrator::PTracer(p) => Some(&p.params),
            Integrator::Refused(r) => Some(&r.params),
            _ => None,
        }
    }
}

/// What an integrator plugin may ask of the scene being built.
pub trait IntegratorContext {
    /// The integrator a nested (or referenced) object-valued property designates; an error
    /// naming the property when it is not an `<integrator>`.
    fn integrator(&mut self, via: &Prop) -> SceneResult<Integrator>;
}

/// `max_depth` (−1 or ≥ 0) and `rr_depth`, Mitsuba's `MonteCarloIntegrator` parameters.
pub(crate) fn depths(props: &Properties) -> SceneResult<(i32, i32)> {
    let int32 = |v: i64, p: &str| i32::try_from(v).map_err(|_| props.loc.err(format!("{p} out of range: {v}")));
    let max_depth = int32(props.int("max_depth", DEFAULT_MAX_DEPTH as i64)?, "max_depth")?;
    if max_depth < -1 {
        return Err(props.loc.err(format!("max_depth must be -1 (unbounded) or ≥ 0, got {max_depth}")));
    }
    let rr_depth = int32(props.int("rr_depth", DEFAULT_RR_DEPTH as i64)?, "rr_depth")?;
    Ok((max_depth, rr_depth))
}

/// Every scalar property but those named in `own` (the plugin's own, read already), by name.
pub(crate) fn other_params(props: &Properties, own: &[&str]) -> SceneResult<BTreeMap<String, ParamValue>> {
    let mut out = BTreeMap::new();
    for p in props.all().iter().filter(|p| !matches!(p.value, Value::Object(_) | Value::Ref(_))) {
        if out.contains_key(&p.name) || own.contains(&p.name.as_str()) {
            continue;
        }
        let Some(pp) = props.get(&p.name) else { continue };
        let v = match &pp.value {
            Value::Float(v) => ParamValue::Float(*v),
            Value::Integer(v) => ParamValue::Integer(*v),
            Value::Bool(v) => ParamValue::Boolean(*v),
            Value::Str(v) => ParamValue::String(v.clone()),
            _ => return Err(props.type_err(pp, "a float, integer, boolean or string")),
        };
        out.insert(p.name.clone(), v);
    }
    Ok(out)
}

/// The parameters every Mitsuba integrator's base class reads (`Integrator`,
/// `SamplingIntegrator`): accepted and without effect on what montelux computes
/// (`hide_emitters` aside, which the integrators that use it read themselves).
pub(crate) fn base_params(props: &Properties) -> SceneResult<()> {
    props.opt_float("timeout")?;
    props.opt_int("samples_per_pass")?;
    props.opt_int("block_size")?;
    Ok(())
}

/// The nested integrators of a wrapper (`aov`, `moment`), with the names Mitsuba gives
/// their channels (the element's `name`, else `_arg_<k>` as the reader numbers them).
pub(crate) fn nested(props: &Properties, cx: &mut dyn IntegratorContext) -> SceneResult<Vec<(String, Integrator)>> {
    let mut out = Vec::new();
    for p in props.objects() {
        let it = cx.integrator(p)?;
        out.push((p.name.clone(), it));
    }
    Ok(out)
}
