//! `constvolume`: one value everywhere (Mitsuba 3's `ConstVolume`), v(p) = value for every
//! world point p. Its box (what a heterogeneous medium made of it fills) is the unit cube
//! mapped by `to_world`; `eval_1` is the mean of the three channels and `max` the largest,
//! as Mitsuba's constant texture gives them.
//!
//! `value` is read as Mitsuba's `get_unbounded_texture` reads it in RGB mode: a number c is
//! (c, c, c); `<rgb>` as written; a `<spectrum>` (inline or a `<spectrum type=…>` plugin) its
//! linear sRGB, D65-weighted and clamped to ≥ 0 only (`SpectrumRole::Unbounded`); a uniform
//! spectrum c is (c, c, c). A texture is refused: it has no value in space (Mitsuba would
//! evaluate it at uv = (0, 0)).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `value` | float, rgb or spectrum | 1 | the value |
//! | `to_world` | transform | identity | unit cube → world (the box) |

use glam::Vec3;

use super::gridvolume::to_world;
use super::{spectrum_rgb, Volume};
use crate::scene::color::SpectrumRole;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Object, Properties, Tag, Value};

/// The `constvolume` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Volume> {
    let value = match props.get("value") {
        None => Vec3::ONE,
        Some(p) => match &p.value {
            Value::Float(v) => Vec3::splat(*v as f32),
            Value::Integer(v) => Vec3::splat(*v as f32),
            Value::Rgb(c) => Vec3::from(*c),
            Value::Spectrum(s) => spectrum_rgb(p, s, SpectrumRole::Unbounded)?,
            Value::Object(_) | Value::Ref(_) => {
                let (tag, _, element) = cx.describe(p)?;
                match tag {
                    Tag::Spectrum => match cx.build(p)? {
                        Object::Spectrum(s) => spectrum_rgb(p, &s, SpectrumRole::Unbounded)?,
                        _ => return Err(p.loc.err(format!("\"value\" of a constvolume must be a number, <rgb> or <spectrum>, not {element}"))),
                    },
                    Tag::Texture => {
                        return Err(p.loc.err(format!(
                            "\"value\" of a constvolume must be a number, <rgb> or <spectrum>, not a texture ({element}): a texture has no value in space \
                             (Mitsuba would evaluate it at uv = (0, 0))"
                        )))
                    }
                    _ => return Err(p.loc.err(format!("\"value\" of a constvolume must be a number, <rgb> or <spectrum>, not {element}"))),
                }
            }
            _ => return Err(props.type_err(p, "a <float>, <rgb> or <spectrum>")),
        },
    };
    let to_world = to_world(props)?;
    Ok(Volume::Const { value, to_local: to_world.inverse() })
}
