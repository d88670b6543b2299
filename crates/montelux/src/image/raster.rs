//! An image in memory: `width × height` pixels of named f32 channels, interleaved, row-major,
//! top row first (sample `(x, y, c)` is `data[(y·width + x)·C + c]`), the limits every reader
//! checks against, and what goes wrong.

use std::path::{Path, PathBuf};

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

pub(crate) fn check_shape(width: usize, height: usize, channels: &[String]) -> Result<usize, ImageError> {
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

pub(crate) fn names(list: &[&str]) -> Vec<String> {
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
