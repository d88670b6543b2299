//! OpenEXR through the `exr` crate's high-level API.
//!
//! Reading takes the first valid layer (part) at its largest resolution level, every
//! channel, f16 and u32 samples widened to f32, the data window as the image (the display
//! window is ignored). Channels come back in the canonical order of the module docs.
//! Writing stores one scan-line layer, every channel as f32, ZIP-compressed (lossless), so a
//! write–read round trip is bit-exact.
//!
//! The decoder allocates every layer's samples from the header's data window before reading
//! any pixel, so the headers are read first and what they declare is bounded: each layer at
//! most `MAX_DIMENSION` on a side and `MAX_SAMPLES` samples, and all layers together at most
//! [`MAX_EXPANSION`] bytes of samples per byte of the file (ZIP inflates at most about
//! 1032:1, RLE 64:1; a header on a few hundred bytes claiming terabytes is refused, not
//! allocated).

use std::io::Cursor;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use ::exr::prelude::traits::{ReadChannels, ReadLayers, WritableImage};
use ::exr::prelude::{read, AnyChannel, AnyChannels, Encoding, FlatSamples, Image as ExrImage, Layer, LayerAttributes, Text, Vec2};

use super::atomic;
use super::raster::{check_shape, Image, ImageError, MAX_DIMENSION, MAX_SAMPLES};

/// Most bytes of samples the headers may declare per byte of the file.
pub const MAX_EXPANSION: usize = 4096;
/// Bytes of samples allowed whatever the file's size (small files of constant images).
const MIN_BUDGET: usize = 64 << 20;

/// Refuse headers that declare more samples than the limits (module header) before the
/// decoder allocates them. Headers the `exr` crate cannot read pass: the decoder reports them.
fn check_declared_size(path: &Path, bytes: &[u8]) -> Result<(), ImageError> {
    let meta = catch_unwind(AssertUnwindSafe(|| ::exr::meta::MetaData::read_from_buffered(Cursor::new(bytes), false)));
    let Ok(Ok(meta)) = meta else { return Ok(()) };
    let budget = bytes.len().saturating_mul(MAX_EXPANSION).max(MIN_BUDGET);
    let mut total = 0usize;
    for header in meta.headers.iter().filter(|h| !h.deep) {
        let Vec2(w, h) = header.layer_size;
        if w > MAX_DIMENSION || h > MAX_DIMENSION {
            return Err(ImageError::format(path, format!("the header declares a {w}×{h} layer; at most {MAX_DIMENSION} pixels a side are read")));
        }
        let channels = header.channels.list.len();
        let samples = (w * h).saturating_mul(channels);
        if samples > MAX_SAMPLES {
            return Err(ImageError::format(path, format!("the header declares a {w}×{h} layer of {channels} channels: more than {MAX_SAMPLES} samples")));
        }
        let layer: usize = header.channels.list.iter().map(|c| (w * h).saturating_mul(c.sample_type.bytes_per_sample())).fold(0, usize::saturating_add);
        total = total.saturating_add(layer);
    }
    if total > budget {
        return Err(ImageError::format(
            path,
            format!(
                "the headers declare {total} bytes of samples in a {}-byte file: more than {MAX_EXPANSION} per byte (a corrupt or hostile header)",
                bytes.len()
            ),
        ));
    }
    Ok(())
}

/// Sort key of the canonical channel order: unprefixed first, then by prefix; within a
/// prefix R, G, B, A, then the rest by name.
fn order_key(name: &str) -> (bool, &str, u8, &str) {
    let (prefix, suffix) = name.rsplit_once('.').unwrap_or(("", name));
    let rank = match suffix {
        "R" => 0,
        "G" => 1,
        "B" => 2,
        "A" => 3,
        _ => 4,
    };
    (!prefix.is_empty(), prefix, rank, suffix)
}

pub(crate) fn decode(path: &Path, bytes: Vec<u8>) -> Result<Image, ImageError> {
    check_declared_size(path, &bytes)?;
    // The decoder is third-party code fed user data: a panic in it becomes an error.
    let decoded = catch_unwind(AssertUnwindSafe(|| {
        read().no_deep_data().largest_resolution_level().all_channels().first_valid_layer().all_attributes().pedantic().from_buffered(Cursor::new(bytes))
    }))
    .map_err(|_| ImageError::format(path, "the OpenEXR decoder failed on this file"))?
    .map_err(|e| ImageError::format(path, format!("not a readable OpenEXR file: {e}")))?;

    let layer = decoded.layer_data;
    let Vec2(width, height) = layer.size;
    let mut list: Vec<(String, &AnyChannel<FlatSamples>)> = layer.channel_data.list.iter().map(|c| (c.name.to_string(), c)).collect();
    list.sort_by(|a, b| order_key(&a.0).cmp(&order_key(&b.0)));
    let channels: Vec<String> = list.iter().map(|(n, _)| n.clone()).collect();
    let n = check_shape(width, height, &channels).map_err(|e| ImageError::format(path, e.to_string()))?;
    let pixels = width * height;
    let c = channels.len();
    let mut data = vec![0.0f32; n];
    for (k, (name, ch)) in list.iter().enumerate() {
        if ch.sampling != Vec2(1, 1) {
            return Err(ImageError::format(
                path,
                format!("channel {name:?} is subsampled ({}×{}); subsampled channels are not supported", ch.sampling.0, ch.sampling.1),
            ));
        }
        let len = match &ch.sample_data {
            FlatSamples::F16(v) => v.len(),
            FlatSamples::F32(v) => v.len(),
            FlatSamples::U32(v) => v.len(),
        };
        if len != pixels {
            return Err(ImageError::format(path, format!("channel {name:?} has {len} samples for {pixels} pixels")));
        }
        let dst = data.iter_mut().skip(k).step_by(c);
        match &ch.sample_data {
            FlatSamples::F16(v) => dst.zip(v).for_each(|(d, s)| *d = s.to_f32()),
            FlatSamples::F32(v) => dst.zip(v).for_each(|(d, &s)| *d = s),
            FlatSamples::U32(v) => dst.zip(v).for_each(|(d, &s)| *d = s as f32),
        }
    }
    Ok(Image { width, height, channels, data })
}

/// A header attribute of an EXR that montelux writes besides the channels (readers that do
/// not know it skip it): text, or bytes (OpenEXR's untyped `bytes` attribute).
#[derive(Clone, Debug, PartialEq)]
pub enum Attribute {
    Text(String),
    Bytes(Vec<u8>),
}

/// The attributes of the EXR at `path` that are text or bytes, by name (the layer's own).
pub(crate) fn attributes(path: &Path, bytes: Vec<u8>) -> Result<Vec<(String, Attribute)>, ImageError> {
    use ::exr::meta::attribute::AttributeValue;
    check_declared_size(path, &bytes)?;
    let meta = catch_unwind(AssertUnwindSafe(|| ::exr::meta::MetaData::read_from_buffered(Cursor::new(bytes), true)))
        .map_err(|_| ImageError::format(path, "the OpenEXR decoder failed on this file"))?
        .map_err(|e| ImageError::format(path, format!("not a readable OpenEXR file: {e}")))?;
    let mut out = Vec::new();
    for header in &meta.headers {
        for (name, value) in header.own_attributes.other.iter().chain(&header.shared_attributes.other) {
            let value = match value {
                AttributeValue::Text(t) => Attribute::Text(t.to_string()),
                AttributeValue::Bytes { bytes, .. } => Attribute::Bytes(bytes.to_vec()),
                _ => continue,
            };
            out.push((name.to_string(), value));
        }
    }
    out.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(out)
}

/// The EXR of `image` in a temporary beside `path` (atomic.rs), ready to be renamed.
pub(crate) fn prepare(path: &Path, image: &Image) -> Result<atomic::Pending, ImageError> {
    prepare_with(path, image, &[])
}

/// [`prepare`] with further header attributes.
pub(crate) fn prepare_with(path: &Path, image: &Image, extra: &[(String, Attribute)]) -> Result<atomic::Pending, ImageError> {
    let c = image.channels.len();
    let mut list = Vec::with_capacity(c);
    for (k, name) in image.channels.iter().enumerate() {
        let text = Text::new_or_none(name)
            .filter(|t| !t.as_slice().is_empty())
            .ok_or_else(|| ImageError::unsupported(path, format!("channel name {name:?} is not valid in OpenEXR (Latin-1 only)")))?;
        let samples: Vec<f32> = image.data.iter().skip(k).step_by(c).copied().collect();
        list.push(AnyChannel::new(text, FlatSamples::F32(samples)));
    }
    let mut attributes = LayerAttributes::default();
    for (name, value) in extra {
        use ::exr::meta::attribute::AttributeValue;
        let key = Text::new_or_none(name).ok_or_else(|| ImageError::unsupported(path, format!("attribute name {name:?} is not valid in OpenEXR")))?;
        let value = match value {
            Attribute::Text(t) => {
                AttributeValue::Text(Text::new_or_none(t).ok_or_else(|| ImageError::unsupported(path, format!("attribute {name:?}: not Latin-1 text")))?)
            }
            Attribute::Bytes(b) => AttributeValue::Bytes { type_hint: Text::from("montelux"), bytes: b.as_slice().into() },
        };
        attributes.other.insert(key, value);
    }
    let layer = Layer::new(Vec2(image.width, image.height), attributes, Encoding::SMALL_LOSSLESS, AnyChannels::sort(list.into()));
    let exr_image = ExrImage::from_layer(layer);
    atomic::prepare(path, |w| {
        exr_image.write().to_buffered(w).map_err(|e| match e {
            ::exr::error::Error::Io(io) => ImageError::io(path, io),
            other => ImageError::unsupported(path, format!("OpenEXR encoder: {other}")),
        })
    })
}
