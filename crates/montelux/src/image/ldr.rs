//! 8/16-bit images (PNG, JPEG, BMP) and Radiance HDR through the `image` crate.
//!
//! Reading: colour codes q of b bits become linear values decode(q / (2^b − 1)) (sRGB
//! transfer removed, see `tonemap`), unless raw; alpha is q / (2^b − 1). Channels `R G B [A]`
//! or `Y [A]`. Float formats (HDR) are taken as stored.
//! Writing PNG: the channels named `R G B [A]` (or `Y [A]`), colour exposed and sRGB-encoded,
//! alpha linear, at 8 or 16 bits. NaN colour is an error (it would silently become black);
//! +∞ becomes white, values are clamped to [0, 1] after encoding.

use std::path::Path;

use ::image::codecs::png::PngEncoder;
use ::image::{DynamicImage, ExtendedColorType, ImageEncoder, ImageFormat};
use rayon::prelude::*;

use super::raster::{names, Image, ImageError, WriteOptions};
use super::tonemap::{quantize_colour, quantize_linear, srgb_decode, srgb_decode_table_u8};

fn layout(colour: bool, alpha: bool) -> Vec<String> {
    match (colour, alpha) {
        (true, false) => names(&["R", "G", "B"]),
        (true, true) => names(&["R", "G", "B", "A"]),
        (false, false) => names(&["Y"]),
        (false, true) => names(&["Y", "A"]),
    }
}

/// Linear samples of integer codes; the last channel is alpha when `alpha`.
fn linearise<T: Copy + Into<u32>>(raw: &[T], c: usize, alpha: bool, bits: u32, srgb: bool) -> Vec<f32> {
    let max = ((1u32 << bits) - 1) as f32;
    let table = srgb_decode_table_u8();
    raw.iter()
        .enumerate()
        .map(|(i, &q)| {
            let q: u32 = q.into();
            let v = q as f32 / max;
            if (alpha && i % c == c - 1) || !srgb {
                v
            } else if bits == 8 {
                table[q as usize]
            } else {
                srgb_decode(v)
            }
        })
        .collect()
}

pub(crate) fn decode(path: &Path, bytes: Vec<u8>, format: ImageFormat, srgb: bool) -> Result<Image, ImageError> {
    // the decoder's buffer is bounded so that the f32 image made of it stays within
    // MAX_DECODED_BYTES: 8/16-bit codes widen up to 4× (a header claiming a huge size is an
    // error, not an allocation that takes the machine's memory)
    let max_alloc = if format == ImageFormat::Hdr { MAX_DECODED_BYTES } else { MAX_DECODED_BYTES / 4 };
    let mut limits = ::image::Limits::default();
    limits.max_alloc = Some(max_alloc);
    let mut reader = ::image::ImageReader::with_format(std::io::Cursor::new(&bytes), format);
    reader.limits(limits);
    let dynamic = reader.decode().map_err(|e| match e {
        ::image::ImageError::IoError(io) => ImageError::format(path, format!("truncated or unreadable {format:?} file: {io}")),
        ::image::ImageError::Limits(l) => {
            ImageError::format(path, format!("{format:?} image too large to read ({l}; at most {} MiB of decoded codes)", max_alloc >> 20))
        }
        other => ImageError::format(path, format!("not a readable {format:?} file: {other}")),
    })?;
    let (w, h) = (dynamic.width() as usize, dynamic.height() as usize);
    let (channels, data) = match dynamic {
        DynamicImage::ImageLuma8(b) => (layout(false, false), linearise(b.as_raw(), 1, false, 8, srgb)),
        DynamicImage::ImageLumaA8(b) => (layout(false, true), linearise(b.as_raw(), 2, true, 8, srgb)),
        DynamicImage::ImageRgb8(b) => (layout(true, false), linearise(b.as_raw(), 3, false, 8, srgb)),
        DynamicImage::ImageRgba8(b) => (layout(true, true), linearise(b.as_raw(), 4, true, 8, srgb)),
        DynamicImage::ImageLuma16(b) => (layout(false, false), linearise(b.as_raw(), 1, false, 16, srgb)),
        DynamicImage::ImageLumaA16(b) => (layout(false, true), linearise(b.as_raw(), 2, true, 16, srgb)),
        DynamicImage::ImageRgb16(b) => (layout(true, false), linearise(b.as_raw(), 3, false, 16, srgb)),
        DynamicImage::ImageRgba16(b) => (layout(true, true), linearise(b.as_raw(), 4, true, 16, srgb)),
        DynamicImage::ImageRgb32F(b) => (layout(true, false), b.into_raw()),
        DynamicImage::ImageRgba32F(b) => (layout(true, true), b.into_raw()),
        other => (layout(true, true), other.into_rgba32f().into_raw()),
    };
    Image::from_data(w, h, channels, data).map_err(|e| ImageError::format(path, e.to_string()))
}

/// The most bytes of f32 samples a read image may take (1 GiB: an 8192² RGBA 8-bit image,
/// or an HDR of 89 M pixels).
const MAX_DECODED_BYTES: u64 = 1 << 30;

/// The bytes of a PNG of `image`'s colour channels.
pub(crate) fn encode_png(path: &Path, image: &Image, options: &WriteOptions) -> Result<Vec<u8>, ImageError> {
    let Some((idx, colour)) = image.colour_indices() else {
        return Err(ImageError::unsupported(path, format!("PNG needs channels R G B [A] or Y [A], the image has {:?}", image.channels)));
    };
    let alpha = idx.len() == if colour { 4 } else { 2 };
    let bits = options.png_bit_depth;
    if bits != 8 && bits != 16 {
        return Err(ImageError::unsupported(path, format!("PNG bit depth must be 8 or 16, got {bits}")));
    }
    if !options.exposure.is_finite() {
        return Err(ImageError::unsupported(path, format!("exposure must be finite, got {}", options.exposure)));
    }
    let c = image.channels.len();
    if let Some(i) = image.data.chunks_exact(c).position(|px| idx.iter().any(|&k| px[k].is_nan())) {
        let (x, y) = (i % image.width, i / image.width);
        return Err(ImageError::unsupported(path, format!("pixel ({x}, {y}) is NaN; PNG cannot store NaN")));
    }
    let scale = (options.exposure as f64).exp2() as f32;
    let max = if bits == 8 { 255.0 } else { 65535.0 };
    let k = idx.len();
    let mut codes = vec![0u16; image.width * image.height * k];
    codes.par_chunks_mut(k * image.width).zip(image.data.par_chunks(c * image.width)).for_each(|(dst, src)| {
        for (d, px) in dst.chunks_exact_mut(k).zip(src.chunks_exact(c)) {
            for (j, (dj, &i)) in d.iter_mut().zip(&idx).enumerate() {
                *dj = if alpha && j == k - 1 { quantize_linear(px[i], max) } else { quantize_colour(px[i] * scale, max) };
            }
        }
    });
    let buf: Vec<u8> = if bits == 8 { codes.iter().map(|&q| q as u8).collect() } else { codes.iter().flat_map(|q| q.to_ne_bytes()).collect() };
    let ty = match (colour, alpha, bits) {
        (true, false, 8) => ExtendedColorType::Rgb8,
        (true, true, 8) => ExtendedColorType::Rgba8,
        (false, false, 8) => ExtendedColorType::L8,
        (false, true, 8) => ExtendedColorType::La8,
        (true, false, _) => ExtendedColorType::Rgb16,
        (true, true, _) => ExtendedColorType::Rgba16,
        (false, false, _) => ExtendedColorType::L16,
        (false, true, _) => ExtendedColorType::La16,
    };
    let mut out = Vec::new();
    PngEncoder::new(&mut out)
        .write_image(&buf, image.width as u32, image.height as u32, ty)
        .map_err(|e| ImageError::unsupported(path, format!("PNG encoder: {e}")))?;
    Ok(out)
}
