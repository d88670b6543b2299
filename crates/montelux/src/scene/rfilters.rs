//! The reconstruction filter plugins (`<rfilter type="…">`), the weight of a sample at offset
//! (dx, dy) pixels being w(dx)·w(dy) (evaluated and sampled by render/filter.rs). Three
//! small plugins, one file.
//!
//! | plugin | parameter | type | default | w(d) |
//! |---|---|---|---|---|
//! | `box` | | | | 1 on \|d\| ≤ ½ |
//! | `gaussian` | `stddev` | float | 0.5 | exp(−d²/2σ²) − exp(−r²/2σ²) on \|d\| ≤ r = 4σ |
//! | `tent` | `radius` | float | 1 | max(0, 1 − \|d\|/radius) |

use super::error::SceneResult;
use super::properties::Properties;
use super::sensor::RFilter;

/// `box`.
pub fn box_filter(_props: &Properties) -> SceneResult<RFilter> {
    Ok(RFilter::Box)
}

/// `gaussian`.
pub fn gaussian(props: &Properties) -> SceneResult<RFilter> {
    Ok(RFilter::Gaussian { stddev: positive(props, props.float("stddev", 0.5)?)? })
}

/// `tent`.
pub fn tent(props: &Properties) -> SceneResult<RFilter> {
    Ok(RFilter::Tent { radius: positive(props, props.float("radius", 1.0)?)? })
}

fn positive(props: &Properties, r: f32) -> SceneResult<f32> {
    if r <= 0.0 {
        return Err(props.loc.err(format!("filter width must be positive, got {r}")));
    }
    Ok(r)
}
