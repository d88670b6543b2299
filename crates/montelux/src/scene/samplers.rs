//! The sampler plugins (`<sampler type="…">`): how many samples per pixel, and the point set
//! standing in for Mitsuba's (the mapping is in settings.rs). Five small plugins, one file.
//!
//! | plugin | parameter | type | default | meaning |
//! |---|---|---|---|---|
//! | all | `sample_count` | integer | 4 | samples per pixel (≥ 1) |
//! | | `seed` | integer | 0 | |
//! | `stratified`, `multijitter`, `orthogonal` | `jitter` | boolean | true | jitter within strata |
//! | `orthogonal` | `strength` | integer | | accepted |

use super::error::SceneResult;
use super::properties::Properties;
use super::settings::{Sampler, SamplerKind};

pub fn independent(props: &Properties) -> SceneResult<Sampler> {
    sampler(props, SamplerKind::Independent)
}
pub fn stratified(props: &Properties) -> SceneResult<Sampler> {
    sampler(props, SamplerKind::Stratified)
}
pub fn multijitter(props: &Properties) -> SceneResult<Sampler> {
    sampler(props, SamplerKind::Multijitter)
}
pub fn ldsampler(props: &Properties) -> SceneResult<Sampler> {
    sampler(props, SamplerKind::LdSampler)
}
pub fn orthogonal(props: &Properties) -> SceneResult<Sampler> {
    sampler(props, SamplerKind::Orthogonal)
}

fn sampler(props: &Properties, kind: SamplerKind) -> SceneResult<Sampler> {
    let sample_count = props.u32("sample_count", 4)?;
    if sample_count == 0 {
        return Err(props.loc.err("sample_count must be at least 1"));
    }
    let seed = props.u32("seed", 0)?;
    let jitter = if matches!(kind, SamplerKind::Stratified | SamplerKind::Multijitter | SamplerKind::Orthogonal) { props.bool("jitter", true)? } else { true };
    if kind == SamplerKind::Orthogonal {
        props.opt_int("strength")?;
    }
    Ok(Sampler { kind, sample_count, seed, jitter })
}
