//! Images: float buffers of named channels, and their files.
//!
//! An [`Image`] is `width × height` pixels of `channels.len()` f32 samples, interleaved,
//! row-major, top row first: sample `(x, y, c)` is `data[(y·width + x)·C + c]`. Values are
//! linear (scene-referred radiance, or linear reflectance for textures).
//!
//! | extension | read | write |
//! |---|---|---|
//! | `.exr` | every channel of the first valid layer, largest level; f16/u32 → f32 | f32, ZIP, every channel |
//! | `.pfm` | `PF` colour (R G B) / `Pf` grey (Y), either endianness | little-endian, RGB or Y only |
//! | `.png` | 8/16-bit, sRGB transfer removed, alpha linear | 8/16-bit sRGB after `2^exposure` |
//! | `.jpg` `.jpeg` `.bmp` | 8-bit, sRGB transfer removed | — |
//! | `.hdr` | Radiance RGBE, linear | — |
//!
//! Channel order after reading an EXR: the file stores channels sorted by name, so the order
//! as written is lost; we return a canonical order instead — channels grouped by layer prefix
//! (the part before the last `.`, the unprefixed group first), and within a group `R G B A`
//! first, then the rest by name. So `R G B A N.X …` or `R G B variance.R variance.G …`.
//!
//! Writing is atomic ([`atomic`]): a failed write leaves no file and an existing target intact.

mod atomic;
mod exr;
mod ldr;
mod pfm;
#[cfg(feature = "plot")]
pub mod plot;
mod raster;
mod tonemap;
pub mod ztest;

use std::path::Path;

pub use exr::Attribute;
use raster::{check_shape, names};
pub use raster::{Image, ImageError, WriteOptions, MAX_CHANNELS, MAX_DIMENSION, MAX_SAMPLES};
pub use tonemap::{srgb_decode, srgb_encode};

#[derive(Clone, Copy, PartialEq, Debug)]
enum Format {
    Exr,
    Pfm,
    Png,
    Jpeg,
    Bmp,
    Hdr,
}

const READ_FORMATS: &str = ".exr, .pfm, .png, .jpg, .jpeg, .bmp or .hdr";
const WRITE_FORMATS: &str = ".exr, .pfm or .png";

fn format_of(path: &Path, expected: &'static str) -> Result<Format, ImageError> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    Ok(match ext.as_str() {
        "exr" => Format::Exr,
        "pfm" => Format::Pfm,
        "png" => Format::Png,
        "jpg" | "jpeg" => Format::Jpeg,
        "bmp" => Format::Bmp,
        "hdr" => Format::Hdr,
        _ => return Err(ImageError::Extension { path: path.to_path_buf(), ext, expected }),
    })
}

/// Read an image, choosing the format by extension (see the module table). 8/16-bit formats
/// come back linear: the sRGB transfer is removed from colour, alpha is kept as stored.
pub fn read_image(path: &Path) -> Result<Image, ImageError> {
    read_with(path, true)
}

fn read_with(path: &Path, srgb: bool) -> Result<Image, ImageError> {
    let format = format_of(path, READ_FORMATS)?;
    // a regular file of bounded size only (not /dev/zero, a FIFO…): input::bounded
    let bytes = crate::input::read_bounded(path, crate::input::bounded::MAX_IMAGE_BYTES).map_err(|e| ImageError::io(path, e))?;
    decode_with(path, format, bytes, srgb)
}

/// Decode the bytes of an image file as [`read_image`] would read them, the format chosen
/// by `name`'s extension (`name` only labels errors; nothing is opened).
pub fn decode_image(name: &Path, bytes: Vec<u8>) -> Result<Image, ImageError> {
    decode_with(name, format_of(name, READ_FORMATS)?, bytes, true)
}

fn decode_with(path: &Path, format: Format, bytes: Vec<u8>, srgb: bool) -> Result<Image, ImageError> {
    match format {
        Format::Exr => exr::decode(path, bytes),
        Format::Pfm => pfm::decode(path, &bytes),
        Format::Png => ldr::decode(path, bytes, ::image::ImageFormat::Png, srgb),
        Format::Jpeg => ldr::decode(path, bytes, ::image::ImageFormat::Jpeg, srgb),
        Format::Bmp => ldr::decode(path, bytes, ::image::ImageFormat::Bmp, srgb),
        Format::Hdr => ldr::decode(path, bytes, ::image::ImageFormat::Hdr, false),
    }
}

/// Write an image atomically, choosing the format by extension: `.exr` (every channel, f32),
/// `.pfm` (exactly `R G B` or `Y`), `.png` (`R G B [A]` or `Y [A]` by name, sRGB, exposure).
pub fn write_image(path: &Path, image: &Image, options: &WriteOptions) -> Result<(), ImageError> {
    prepare_image(path, image, options)?.commit()
}

/// The bytes of the PNG that [`write_image`] would write for `image` (the same tone map:
/// exposure, sRGB, 8 or 16 bits; NaN colour is an error), in memory; `name` only labels errors.
pub fn encode_png(name: &Path, image: &Image, options: &WriteOptions) -> Result<Vec<u8>, ImageError> {
    ldr::encode_png(name, image, options)
}

/// Write several images together (an EXR and the PNG beside it): every file is encoded and
/// written to its temporary first, and only when all are ready are they renamed over their
/// targets, so an error in any of them leaves every old file as it was.
pub fn write_images(files: &[(&Path, &Image, &WriteOptions)]) -> Result<(), ImageError> {
    let pending = files.iter().map(|(path, image, options)| prepare_image(path, image, options)).collect::<Result<Vec<_>, _>>()?;
    pending.into_iter().try_for_each(atomic::Pending::commit)
}

/// [`write_images`] with further header attributes in each EXR (exr.rs `Attribute`).
pub fn write_images_with(files: &[(&Path, &Image, &WriteOptions)], exr_attributes: &[(String, Attribute)]) -> Result<(), ImageError> {
    let pending = files
        .iter()
        .map(|(path, image, options)| match format_of(path, WRITE_FORMATS)? {
            Format::Exr => {
                check_shape(image.width, image.height, &image.channels)?;
                exr::prepare_with(path, image, exr_attributes)
            }
            _ => prepare_image(path, image, options),
        })
        .collect::<Result<Vec<_>, _>>()?;
    pending.into_iter().try_for_each(atomic::Pending::commit)
}

/// The text and bytes attributes of the EXR at `path` (what [`write_images_with`] wrote).
pub fn read_exr_attributes(path: &Path) -> Result<Vec<(String, Attribute)>, ImageError> {
    if format_of(path, ".exr")? != Format::Exr {
        return Err(ImageError::Extension { path: path.to_path_buf(), ext: ext_of(path), expected: ".exr" });
    }
    let bytes = crate::input::read_bounded(path, crate::input::bounded::MAX_IMAGE_BYTES).map_err(|e| ImageError::io(path, e))?;
    exr::attributes(path, bytes)
}

/// Check before any work that an image can be written to `path`: a format we write, not a
/// directory, in an existing, writable directory.
pub fn check_output(path: &Path) -> Result<(), ImageError> {
    if matches!(format_of(path, WRITE_FORMATS)?, Format::Jpeg | Format::Bmp | Format::Hdr) {
        return Err(ImageError::Extension { path: path.to_path_buf(), ext: ext_of(path), expected: WRITE_FORMATS });
    }
    atomic::check_writable(path)
}

fn prepare_image(path: &Path, image: &Image, options: &WriteOptions) -> Result<atomic::Pending, ImageError> {
    check_shape(image.width, image.height, &image.channels)?;
    if image.data.len() != image.width * image.height * image.channels.len() {
        return Err(ImageError::Invalid(format!("{}×{}×{} image holds {} samples", image.width, image.height, image.channels.len(), image.data.len())));
    }
    match format_of(path, WRITE_FORMATS)? {
        Format::Exr => exr::prepare(path, image),
        Format::Pfm => {
            let bytes = pfm::encode(path, image)?;
            atomic::prepare_bytes(path, &bytes)
        }
        Format::Png => {
            let bytes = ldr::encode_png(path, image, options)?;
            atomic::prepare_bytes(path, &bytes)
        }
        Format::Jpeg | Format::Bmp | Format::Hdr => Err(ImageError::Extension { path: path.to_path_buf(), ext: ext_of(path), expected: WRITE_FORMATS }),
    }
}

fn ext_of(path: &Path) -> String {
    path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase()
}

/// A texture for the renderer: like [`read_image`] (8/16-bit colour sRGB-decoded), but always
/// `R G B` or `R G B A`: grey is expanded, other channels dropped.
pub fn read_texture(path: &Path) -> Result<Image, ImageError> {
    to_rgb(path, read_with(path, true)?)
}

/// A texture whose stored values are data, not colour (normal, roughness maps; Mitsuba's
/// `raw="true"`): no sRGB decoding of 8/16-bit files; otherwise as [`read_texture`].
pub fn read_texture_raw(path: &Path) -> Result<Image, ImageError> {
    to_rgb(path, read_with(path, false)?)
}

fn to_rgb(path: &Path, image: Image) -> Result<Image, ImageError> {
    let Some((idx, colour)) = image.colour_indices() else {
        return Err(ImageError::format(path, format!("a texture needs channels R G B or Y; the file has {:?}", image.channels)));
    };
    let alpha = idx.len() == if colour { 4 } else { 2 };
    let take: Vec<usize> = if colour { idx } else { [idx[0]; 3].into_iter().chain(idx.get(1).copied()).collect() };
    let channels = names(if alpha { &["R", "G", "B", "A"] } else { &["R", "G", "B"] });
    let c = image.channels.len();
    let data = image.data.chunks_exact(c).flat_map(|px| take.iter().map(move |&i| px[i])).collect();
    Image::from_data(image.width, image.height, channels, data)
}

#[cfg(test)]
mod tests;
