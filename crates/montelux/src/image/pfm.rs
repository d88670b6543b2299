//! Portable Float Map: `PF` (colour, R G B) or `Pf` (grey, Y), then width and height, then a
//! scale whose sign gives the byte order (negative: little-endian, positive: big-endian);
//! each separated by whitespace, the scale followed by exactly one whitespace byte. Then
//! width·height·channels f32 samples, rows from the bottom of the image to the top. Samples
//! are taken as stored (|scale| is not applied, as most readers do). We write little-endian
//! with scale −1.

use std::path::Path;

use super::raster::{check_shape, names, Image, ImageError};

struct Header<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Header<'a> {
    fn token(&mut self, path: &Path, what: &str) -> Result<&'a str, ImageError> {
        while self.pos < self.bytes.len() && self.bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        let start = self.pos;
        while self.pos < self.bytes.len() && !self.bytes[self.pos].is_ascii_whitespace() && self.pos - start < 64 {
            self.pos += 1;
        }
        if start == self.pos {
            return Err(ImageError::format(path, format!("PFM header ends before its {what}")));
        }
        std::str::from_utf8(&self.bytes[start..self.pos]).map_err(|_| ImageError::format(path, format!("PFM header: the {what} is not text")))
    }

    fn number<T: std::str::FromStr>(&mut self, path: &Path, what: &str) -> Result<T, ImageError> {
        let t = self.token(path, what)?;
        t.parse().map_err(|_| ImageError::format(path, format!("PFM header: {what} {t:?} is not a number")))
    }
}

pub(crate) fn decode(path: &Path, bytes: &[u8]) -> Result<Image, ImageError> {
    let mut h = Header { bytes, pos: 0 };
    let magic = h.token(path, "magic number").map_err(|_| ImageError::format(path, "not a PFM file (empty)"))?;
    let channels = match magic {
        "PF" => names(&["R", "G", "B"]),
        "Pf" => names(&["Y"]),
        _ => return Err(ImageError::format(path, "not a PFM file (expected \"PF\" or \"Pf\" at the start)")),
    };
    let width: usize = h.number(path, "width")?;
    let height: usize = h.number(path, "height")?;
    let scale: f32 = h.number(path, "scale")?;
    if scale == 0.0 || !scale.is_finite() {
        return Err(ImageError::format(path, format!("PFM header: scale {scale} must be finite and non-zero")));
    }
    if h.pos >= bytes.len() || !bytes[h.pos].is_ascii_whitespace() {
        return Err(ImageError::format(path, "PFM header: no whitespace after the scale"));
    }
    let start = h.pos + 1;
    let n = check_shape(width, height, &channels).map_err(|e| ImageError::format(path, format!("PFM header: {e}")))?;
    let need = n * 4;
    let body = &bytes[start..];
    if body.len() < need {
        return Err(ImageError::format(
            path,
            format!("PFM of {width}×{height}×{} needs {need} bytes of samples, the file has {} (truncated?)", channels.len(), body.len()),
        ));
    }
    let little = scale < 0.0;
    let row = width * channels.len();
    let mut data = vec![0.0f32; n];
    for (r, file_row) in body[..need].chunks_exact(row * 4).enumerate() {
        let y = height - 1 - r;
        for (dst, b) in data[y * row..(y + 1) * row].iter_mut().zip(file_row.chunks_exact(4)) {
            let b = [b[0], b[1], b[2], b[3]];
            *dst = if little { f32::from_le_bytes(b) } else { f32::from_be_bytes(b) };
        }
    }
    Ok(Image { width, height, channels, data })
}

/// The file's bytes (little-endian); the image must have exactly `R G B` or `Y`.
pub(crate) fn encode(path: &Path, image: &Image) -> Result<Vec<u8>, ImageError> {
    encode_endian(path, image, true)
}

pub(crate) fn encode_endian(path: &Path, image: &Image, little: bool) -> Result<Vec<u8>, ImageError> {
    let idx: Vec<usize> = match image.colour_indices() {
        Some((idx, true)) if image.channels.len() == 3 => idx,
        Some((idx, false)) if image.channels.len() == 1 => idx,
        _ => {
            return Err(ImageError::unsupported(
                path,
                format!("PFM stores exactly R G B or Y, the image has channels {:?} (select them first)", image.channels),
            ))
        }
    };
    let magic = if idx.len() == 3 { "PF" } else { "Pf" };
    let scale = if little { "-1.0" } else { "1.0" };
    let mut out = format!("{magic}\n{} {}\n{scale}\n", image.width, image.height).into_bytes();
    out.reserve(image.width * image.height * idx.len() * 4);
    let c = image.channels.len();
    for y in (0..image.height).rev() {
        let row = &image.data[y * image.width * c..(y + 1) * image.width * c];
        for px in row.chunks_exact(c) {
            for &i in &idx {
                out.extend_from_slice(&if little { px[i].to_le_bytes() } else { px[i].to_be_bytes() });
            }
        }
    }
    Ok(out)
}
