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
mod tonemap;
pub mod ztest;

use std::path::{Path, PathBuf};

pub use tonemap::{srgb_decode, srgb_encode};

/// Largest width or height accepted.
pub const MAX_DIMENSION: usize = 1 << 18;
/// Largest number of samples (width · height · channels) accepted: 4 GiB of f32.
pub const MAX_SAMPLES: usize = 1 << 30;
/// Largest number of channels accepted.
pub const MAX_CHANNELS: usize = 1024;

/// What went wrong reading, writing or building an image. File errors name the file.
#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    /// The operating system refused: missing file, no permission, disk full…
    #[error("{}: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    /// The file's contents are malformed or use a feature we do not read.
    #[error("{}: {message}", path.display())]
    Format { path: PathBuf, message: String },
    /// The image cannot be stored in the requested format (e.g. five channels in a PFM).
    #[error("{}: cannot write: {message}", path.display())]
    Unsupported { path: PathBuf, message: String },
    /// The file name's extension names no format we know.
    #[error("{}: unknown image format (extension {ext:?}); expected {expected}", path.display())]
    Extension { path: PathBuf, ext: String, expected: &'static str },
    /// An image that cannot exist: 0×0, too large, bad channel names, wrong data length.
    #[error("invalid image: {0}")]
    Invalid(String),
}

impl ImageError {
    pub(crate) fn format(path: &Path, message: impl Into<String>) -> Self {
        ImageError::Format { path: path.to_path_buf(), message: message.into() }
    }
    pub(crate) fn unsupported(path: &Path, message: impl Into<String>) -> Self {
        ImageError::Unsupported { path: path.to_path_buf(), message: message.into() }
    }
    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        ImageError::Io { path: path.to_path_buf(), source }
    }
}

/// A float image: `width × height` pixels of named channels, interleaved row-major, top row
/// first.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub channels: Vec<String>,
    pub data: Vec<f32>,
}

fn check_shape(width: usize, height: usize, channels: &[String]) -> Result<usize, ImageError> {
    if width == 0 || height == 0 {
        return Err(ImageError::Invalid(format!("size {width}×{height}: width and height must be positive")));
    }
    if width > MAX_DIMENSION || height > MAX_DIMENSION {
        return Err(ImageError::Invalid(format!("size {width}×{height} exceeds the limit of {MAX_DIMENSION}")));
    }
    if channels.is_empty() || channels.len() > MAX_CHANNELS {
        return Err(ImageError::Invalid(format!("{} channels: between 1 and {MAX_CHANNELS} are needed", channels.len())));
    }
    for (i, name) in channels.iter().enumerate() {
        if name.is_empty() || name.chars().any(char::is_control) {
            return Err(ImageError::Invalid(format!("channel {i}: name {name:?} is empty or has control characters")));
        }
        if channels[..i].contains(name) {
            return Err(ImageError::Invalid(format!("channel name {name:?} appears twice")));
        }
    }
    let n = width
        .checked_mul(height)
        .and_then(|p| p.checked_mul(channels.len()))
        .filter(|&n| n <= MAX_SAMPLES)
        .ok_or_else(|| ImageError::Invalid(format!("{width}×{height}×{} samples exceed the limit of {MAX_SAMPLES}", channels.len())))?;
    Ok(n)
}

fn names(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

impl Image {
    /// A black image (all samples 0).
    pub fn new(width: usize, height: usize, channels: Vec<String>) -> Result<Image, ImageError> {
        let n = check_shape(width, height, &channels)?;
        Ok(Image { width, height, channels, data: vec![0.0; n] })
    }

    /// An image over existing samples; `data.len()` must be `width · height · channels`.
    pub fn from_data(width: usize, height: usize, channels: Vec<String>, data: Vec<f32>) -> Result<Image, ImageError> {
        let n = check_shape(width, height, &channels)?;
        if data.len() != n {
            return Err(ImageError::Invalid(format!("{width}×{height} pixels of {} channels need {n} samples, got {}", channels.len(), data.len())));
        }
        Ok(Image { width, height, channels, data })
    }

    /// An `R G B` image.
    pub fn rgb(width: usize, height: usize, data: Vec<f32>) -> Result<Image, ImageError> {
        Image::from_data(width, height, names(&["R", "G", "B"]), data)
    }

    /// A one-channel `Y` image.
    pub fn luminance(width: usize, height: usize, data: Vec<f32>) -> Result<Image, ImageError> {
        Image::from_data(width, height, names(&["Y"]), data)
    }

    pub fn num_channels(&self) -> usize {
        self.channels.len()
    }

    pub fn channel_index(&self, name: &str) -> Option<usize> {
        self.channels.iter().position(|c| c == name)
    }

    /// Sample `(x, y, c)`. Panics when out of range (a programming error, not user data).
    pub fn get(&self, x: usize, y: usize, c: usize) -> f32 {
        assert!(x < self.width && y < self.height && c < self.channels.len(), "pixel ({x}, {y}, {c}) out of range");
        self.data[(y * self.width + x) * self.channels.len() + c]
    }

    /// The samples of pixel `(x, y)`, one per channel.
    pub fn pixel(&self, x: usize, y: usize) -> &[f32] {
        assert!(x < self.width && y < self.height, "pixel ({x}, {y}) out of range");
        let c = self.channels.len();
        let i = (y * self.width + x) * c;
        &self.data[i..i + c]
    }

    pub fn pixel_mut(&mut self, x: usize, y: usize) -> &mut [f32] {
        assert!(x < self.width && y < self.height, "pixel ({x}, {y}) out of range");
        let c = self.channels.len();
        let i = (y * self.width + x) * c;
        &mut self.data[i..i + c]
    }

    /// A new image of the named channels, in the order given.
    pub fn select(&self, names: &[&str]) -> Result<Image, ImageError> {
        let idx: Vec<usize> = names
            .iter()
            .map(|n| self.channel_index(n).ok_or_else(|| ImageError::Invalid(format!("no channel {n:?}; the image has {:?}", self.channels))))
            .collect::<Result<_, _>>()?;
        let channels: Vec<String> = names.iter().map(|s| s.to_string()).collect();
        check_shape(self.width, self.height, &channels)?;
        let c = self.channels.len();
        let data = self.data.chunks_exact(c).flat_map(|px| idx.iter().map(move |&i| px[i])).collect();
        Ok(Image { width: self.width, height: self.height, channels, data })
    }

    /// The indices of `R G B` (and `A` where present), or of `Y` (and `A`), for formats that
    /// store colour; `None` when neither set is there.
    pub(crate) fn colour_indices(&self) -> Option<(Vec<usize>, bool)> {
        let alpha = self.channel_index("A");
        if let (Some(r), Some(g), Some(b)) = (self.channel_index("R"), self.channel_index("G"), self.channel_index("B")) {
            let mut v = vec![r, g, b];
            v.extend(alpha);
            return Some((v, true));
        }
        self.channel_index("Y").map(|y| {
            let mut v = vec![y];
            v.extend(alpha);
            (v, false)
        })
    }
}

/// How images are written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WriteOptions {
    /// Exposure in stops for 8/16-bit output: colour is multiplied by `2^exposure` before the
    /// sRGB transfer. Ignored by EXR and PFM, which store linear values as they are.
    pub exposure: f32,
    /// 8 or 16 bits per sample for PNG.
    pub png_bit_depth: u8,
}

impl Default for WriteOptions {
    fn default() -> Self {
        WriteOptions { exposure: 0.0, png_bit_depth: 8 }
    }
}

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
