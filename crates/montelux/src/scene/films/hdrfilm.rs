//! `hdrfilm`: the pixel grid the render accumulates into (each pixel an estimate with its
//! standard error; the film itself is render/film.rs), its crop window and its
//! reconstruction filter (a nested `<rfilter>`, default `gaussian` with σ = 0.5).
//!
//! Crop window (Mitsuba 3's `Film::set_crop_window`): the image is the crop_width ×
//! crop_height window at (crop_offset_x, crop_offset_y) of the width × height film; the
//! camera still maps the full film (film position x ∈ [0, width) spans the field of view),
//! so a crop's pixels are the same pixels of the full image, samples drawn only inside the
//! window (without `sample_border`, as Mitsuba: splats from outside are absent at its edge).
//! A pixel's random numbers follow its index in the full film, so with the same seed a
//! crop's samples are those of the full render's pixels. It needs offset + size ≤ size of
//! the film on each axis.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `width`, `height` | integer | 768, 576 | pixels |
//! | `crop_offset_x`, `crop_offset_y` | integer | 0 | the rendered window's upper-left corner (pixels of the full film) |
//! | `crop_width`, `crop_height` | integer | `width`, `height` | the rendered window's size (> 0, inside the film) |
//! | `pixel_format` | string | `rgb` | `rgb`, `rgba`, `luminance`, `luminance_alpha`, `xyz`, `xyza` (accepted; montelux writes RGB) |
//! | `component_format` | string | `float16` | `float16`, `float32`, `uint32` (accepted) |
//! | `file_format`, `banner`, `compensate` | | | accepted |
//! | `sample_border` | boolean | false | kept |

use crate::input::excerpt;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};
use crate::scene::sensor::{Film, RFilter};
use crate::scene::sensors::loc_of;

/// The `hdrfilm` plugin (parameters in the header), given its nested filter.
pub fn from_properties(props: &Properties, _cx: &mut dyn BuildContext, rfilter: Option<RFilter>) -> SceneResult<Film> {
    let width = props.u32("width", 768)?;
    let height = props.u32("height", 576)?;
    if width == 0 || height == 0 {
        return Err(props.loc.err(format!("film size must be positive, got {width}×{height}")));
    }
    if width as usize > crate::image::MAX_DIMENSION || height as usize > crate::image::MAX_DIMENSION {
        return Err(props.loc.err(format!("film size {width}×{height} exceeds {} per side", crate::image::MAX_DIMENSION)));
    }
    let crop_offset_x = props.u32("crop_offset_x", 0)?;
    let crop_offset_y = props.u32("crop_offset_y", 0)?;
    let crop_width = props.u32("crop_width", width)?;
    let crop_height = props.u32("crop_height", height)?;
    for (axis, offset, size, full) in [("x", crop_offset_x, crop_width, width), ("y", crop_offset_y, crop_height, height)] {
        let (offset_name, size_name, full_name) =
            if axis == "x" { ("crop_offset_x", "crop_width", "width") } else { ("crop_offset_y", "crop_height", "height") };
        if size == 0 {
            return Err(loc_of(props, size_name).err(format!("\"{size_name}\" must be positive, got 0")));
        }
        if offset as u64 + size as u64 > full as u64 {
            let at = if props.has(offset_name) { offset_name } else { size_name };
            return Err(loc_of(props, at).err(format!(
                "crop window outside the film: \"{offset_name}\" {offset} + \"{size_name}\" {size} = {} exceeds the film's \"{full_name}\" {full} (Mitsuba 3: crop_offset + crop_size must not exceed size)",
                offset as u64 + size as u64
            )));
        }
    }
    let pixel_format = props.opt_string("pixel_format")?.map(|s| s.0).unwrap_or_else(|| "rgb".into());
    if !matches!(pixel_format.as_str(), "rgb" | "rgba" | "luminance" | "luminance_alpha" | "xyz" | "xyza") {
        return Err(props.loc.err(format!("unknown pixel_format {}", excerpt(&pixel_format))));
    }
    let component_format = props.opt_string("component_format")?.map(|s| s.0).unwrap_or_else(|| "float16".into());
    if !matches!(component_format.as_str(), "float16" | "float32" | "uint32") {
        return Err(props.loc.err(format!("unknown component_format {}", excerpt(&component_format))));
    }
    props.opt_string("file_format")?;
    props.bool("banner", true)?;
    props.bool("compensate", false)?;
    let sample_border = props.bool("sample_border", false)?;
    Ok(Film {
        width,
        height,
        crop_offset_x,
        crop_offset_y,
        crop_width,
        crop_height,
        rfilter: rfilter.unwrap_or(RFilter::Gaussian { stddev: 0.5 }),
        pixel_format,
        component_format,
        sample_border,
    })
}
