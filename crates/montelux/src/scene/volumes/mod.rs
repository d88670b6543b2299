//! Volumes: a value (one or three channels) at every point of space, Mitsuba 3's
//! `<volume>` plugins (`constvolume`, `gridvolume`), as its RGB variants evaluate them. Media
//! read their extinction, albedo and blend weights from them.
//!
//! Every volume has a map L (`to_local`) from world space to its unit cube [0, 1]³,
//! L = to_world⁻¹ (for a `gridvolume` with `use_grid_bbox`, composed with the map of the
//! file's box onto the unit cube). Its `bbox` is the world box of the unit cube's eight corners
//! mapped by L⁻¹ (Mitsuba's `Volume::update_bbox`). A constant volume has its value
//! everywhere (the box matters only to a heterogeneous medium, which lives in it).
//!
//! `eval_1` is what Mitsuba's `eval_1` gives: for a `constvolume` the mean of its three
//! channels (its texture's `mean()`), for a grid its single channel or its luminance.
//!
//! A volume-valued parameter ([`volume_param`], Mitsuba's `Properties::get_volume`):
//!
//! | written | volume |
//! |---|---|
//! | absent | the constant default (grey) |
//! | `<float>`, `<integer>` | that constant |
//! | `<rgb>` | that colour (Mitsuba refuses one outside [0, 1] here, as it reads it as a reflectance; montelux takes it as written) |
//! | `<spectrum>` | its linear sRGB as a reflectance (D65-weighted, clamped to [0, 1]: what Mitsuba's `get_volume` does with it; inside a `constvolume` it is unbounded) |
//! | a nested or referenced `<spectrum type=…>` | its linear sRGB, unbounded (`constvolume` of it) |
//! | a nested or referenced `<volume>` | that volume |
//! | a `<texture>` | refused (Mitsuba wraps it in a `constvolume`, evaluating it at uv = (0, 0)) |

pub mod constvolume;
pub mod gridvolume;

#[cfg(test)]
pub(crate) mod reader_tests;
#[cfg(test)]
mod tests;

use std::sync::Arc;

use glam::{Affine3A, Vec3};

pub use self::gridvolume::GridVolume;
use crate::geometry::Bounds3;
use crate::scene::color::{spectrum_to_rgb, SpectrumRole};
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Object, Prop, Properties, Tag, Value};
use crate::scene::spectrum::Spectrum;

/// A volume as the renderer evaluates it.
#[derive(Clone, Debug, PartialEq)]
pub enum Volume {
    /// The same value everywhere, in the unit cube mapped by `to_local`'s inverse.
    Const {
        value: Vec3,
        to_local: Affine3A,
    },
    Grid(Arc<GridVolume>),
}

/// Luminance with Mitsuba's coefficients (the Y row of linear sRGB → XYZ).
#[inline]
pub fn luminance(v: Vec3) -> f32 {
    0.212671 * v.x + 0.715160 * v.y + 0.072169 * v.z
}

/// The world box of the unit cube mapped by `to_world` (its eight corners).
pub fn world_box(to_world: &Affine3A) -> Bounds3 {
    let mut b = Bounds3::EMPTY;
    for i in 0..8 {
        let c = Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32);
        b = b.extend(to_world.transform_point3(c));
    }
    b
}

impl Volume {
    /// A constant volume over the unit cube.
    pub fn constant(value: Vec3) -> Volume {
        Volume::Const { value, to_local: Affine3A::IDENTITY }
    }
    /// The value at world point p (three channels; a one-channel grid gives it in all three).
    #[inline]
    pub fn eval(&self, p: Vec3) -> Vec3 {
        match self {
            Volume::Const { value, .. } => *value,
            Volume::Grid(g) => g.eval(p),
        }
    }
    /// One value at p (Mitsuba's `eval_1`: a constant's channel mean; a grid's single
    /// channel or luminance).
    #[inline]
    pub fn eval_1(&self, p: Vec3) -> f32 {
        match self {
            Volume::Const { value, .. } => (value.x + value.y + value.z) / 3.0,
            Volume::Grid(g) => g.eval_1(p),
        }
    }
    /// The largest value of any channel anywhere (a grid's `max_value` when given).
    pub fn max(&self) -> f32 {
        match self {
            Volume::Const { value, .. } => value.max_element(),
            Volume::Grid(g) => g.max(),
        }
    }
    /// World → the volume's unit cube.
    pub fn to_local(&self) -> Affine3A {
        match self {
            Volume::Const { to_local, .. } => *to_local,
            Volume::Grid(g) => g.to_local(),
        }
    }
    /// The world-space box of the unit cube.
    pub fn bbox(&self) -> Bounds3 {
        match self {
            Volume::Const { to_local, .. } => world_box(&to_local.inverse()),
            Volume::Grid(g) => g.bbox(),
        }
    }
    /// Whether it is the same everywhere.
    pub fn is_constant(&self) -> bool {
        matches!(self, Volume::Const { .. })
    }
}

/// A constant spectrum as linear sRGB in `role`; `p` names the parameter in the error.
pub(crate) fn spectrum_rgb(p: &Prop, s: &Spectrum, role: SpectrumRole) -> SceneResult<Vec3> {
    spectrum_to_rgb(s, role).map(Vec3::from).map_err(|e| p.loc.err(format!("\"{}\": {e}", p.name)))
}

/// What building a volume-valued parameter asks of the scene besides a [`BuildContext`]:
/// the `<volume>` a property designates (implemented by the scene reader).
pub trait VolumeContext: BuildContext {
    /// Build (or find, if built before) the `<volume>` `via` designates.
    fn build_volume(&mut self, via: &Prop) -> SceneResult<Volume>;
}

/// A volume-valued parameter: a number, `<rgb>`, `<spectrum>` (constant) or a nested /
/// referenced `<volume>`; `default` (grey) when absent (the table in the module header).
pub fn volume_param(props: &Properties, cx: &mut dyn VolumeContext, name: &str, default: f32) -> SceneResult<Volume> {
    let Some(p) = props.get(name) else { return Ok(Volume::constant(Vec3::splat(default))) };
    let value = match &p.value {
        Value::Float(v) => Vec3::splat(*v as f32),
        Value::Integer(v) => Vec3::splat(*v as f32),
        Value::Rgb(c) => Vec3::from(*c),
        Value::Spectrum(s) => spectrum_rgb(p, s, SpectrumRole::Reflectance)?,
        Value::Object(_) | Value::Ref(_) => {
            let (tag, _, element) = cx.describe(p)?;
            match tag {
                Tag::Volume => return cx.build_volume(p),
                Tag::Spectrum => match cx.build(p)? {
                    Object::Spectrum(s) => spectrum_rgb(p, &s, SpectrumRole::Unbounded)?,
                    _ => return Err(p.loc.err(format!("\"{name}\" must be a volume, a number, <rgb> or <spectrum>, not {element}"))),
                },
                Tag::Texture => {
                    return Err(p.loc.err(format!(
                        "\"{name}\" must be a volume, a number, <rgb> or <spectrum>, not a texture ({element}): a texture has no value in space \
                         (Mitsuba would evaluate it at uv = (0, 0)); use a <volume type=\"gridvolume\">"
                    )))
                }
                _ => return Err(p.loc.err(format!("\"{name}\" must be a volume, a number, <rgb> or <spectrum>, not {element}"))),
            }
        }
        _ => return Err(props.type_err(p, "a <volume>, <float>, <rgb> or <spectrum>")),
    };
    Ok(Volume::constant(value))
}
