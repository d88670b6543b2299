//! Small, dependency-free figures drawn straight into an [`Image`]: a log–log line plot
//! ([`LogLogPlot`]) with decade ticks, labels, a title, several series with distinct colours
//! and markers, and a legend; a pixel [`Canvas`] with an embedded 5×7 bitmap font (plus a
//! descender row) for the text; and [`hstack`] to put figures side by side.
//!
//! Colours are linear RGB, like every `Image`; the PNG writer applies the sRGB transfer, so
//! [`srgb8`] turns the usual 8-bit sRGB colour codes into the linear values to draw with.

use super::{srgb_decode, Image, ImageError};

/// A linear RGB colour.
pub type Rgb = [f32; 3];

pub const WHITE: Rgb = [1.0, 1.0, 1.0];
pub const BLACK: Rgb = [0.0, 0.0, 0.0];

/// The linear colour of 8-bit sRGB codes.
pub fn srgb8(r: u8, g: u8, b: u8) -> Rgb {
    [srgb_decode(r as f32 / 255.0), srgb_decode(g as f32 / 255.0), srgb_decode(b as f32 / 255.0)]
}

/// Series colours, in order (Matplotlib's "tab10", sRGB codes).
pub const PALETTE: [[u8; 3]; 8] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [23, 190, 207],
];

/// The `i`-th palette colour (cycling), linear.
pub fn palette(i: usize) -> Rgb {
    let [r, g, b] = PALETTE[i % PALETTE.len()];
    srgb8(r, g, b)
}

// ---------------------------------------------------------------------------------------
// Font: 5 columns × 8 rows per glyph (rows 0–6 the cell of capitals and digits, row 7 the
// descender of g j p q y and the comma). Bit 4 is the leftmost column.

/// Glyph width in font pixels.
pub const GLYPH_WIDTH: usize = 5;
/// Glyph height in font pixels (7 rows plus a descender row).
pub const GLYPH_HEIGHT: usize = 8;
/// Horizontal advance per character in font pixels (glyph plus one column of space).
pub const GLYPH_ADVANCE: usize = 6;

#[rustfmt::skip]
const FONT: &[(char, [u8; 8])] = &[
    (' ', [0, 0, 0, 0, 0, 0, 0, 0]),
    ('0', [0b01110, 0b10001, 0b10011, 0b10101, 0b11001, 0b10001, 0b01110, 0]),
    ('1', [0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110, 0]),
    ('2', [0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b01000, 0b11111, 0]),
    ('3', [0b11111, 0b00010, 0b00100, 0b00010, 0b00001, 0b10001, 0b01110, 0]),
    ('4', [0b00010, 0b00110, 0b01010, 0b10010, 0b11111, 0b00010, 0b00010, 0]),
    ('5', [0b11111, 0b10000, 0b11110, 0b00001, 0b00001, 0b10001, 0b01110, 0]),
    ('6', [0b00110, 0b01000, 0b10000, 0b11110, 0b10001, 0b10001, 0b01110, 0]),
    ('7', [0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b01000, 0b01000, 0]),
    ('8', [0b01110, 0b10001, 0b10001, 0b01110, 0b10001, 0b10001, 0b01110, 0]),
    ('9', [0b01110, 0b10001, 0b10001, 0b01111, 0b00001, 0b00010, 0b01100, 0]),
    ('A', [0b01110, 0b10001, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0]),
    ('B', [0b11110, 0b10001, 0b10001, 0b11110, 0b10001, 0b10001, 0b11110, 0]),
    ('C', [0b01110, 0b10001, 0b10000, 0b10000, 0b10000, 0b10001, 0b01110, 0]),
    ('D', [0b11100, 0b10010, 0b10001, 0b10001, 0b10001, 0b10010, 0b11100, 0]),
    ('E', [0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b11111, 0]),
    ('F', [0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b10000, 0]),
    ('G', [0b01110, 0b10001, 0b10000, 0b10111, 0b10001, 0b10001, 0b01111, 0]),
    ('H', [0b10001, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001, 0]),
    ('I', [0b01110, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110, 0]),
    ('J', [0b00111, 0b00010, 0b00010, 0b00010, 0b00010, 0b10010, 0b01100, 0]),
    ('K', [0b10001, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010, 0b10001, 0]),
    ('L', [0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b11111, 0]),
    ('M', [0b10001, 0b11011, 0b10101, 0b10101, 0b10001, 0b10001, 0b10001, 0]),
    ('N', [0b10001, 0b10001, 0b11001, 0b10101, 0b10011, 0b10001, 0b10001, 0]),
    ('O', [0b01110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110, 0]),
    ('P', [0b11110, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000, 0b10000, 0]),
    ('Q', [0b01110, 0b10001, 0b10001, 0b10001, 0b10101, 0b10010, 0b01101, 0]),
    ('R', [0b11110, 0b10001, 0b10001, 0b11110, 0b10100, 0b10010, 0b10001, 0]),
    ('S', [0b01111, 0b10000, 0b10000, 0b01110, 0b00001, 0b00001, 0b11110, 0]),
    ('T', [0b11111, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0]),
    ('U', [0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110, 0]),
    ('V', [0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100, 0]),
    ('W', [0b10001, 0b10001, 0b10001, 0b10101, 0b10101, 0b10101, 0b01010, 0]),
    ('X', [0b10001, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0b10001, 0]),
    ('Y', [0b10001, 0b10001, 0b10001, 0b01010, 0b00100, 0b00100, 0b00100, 0]),
    ('Z', [0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b11111, 0]),
    ('a', [0, 0, 0b01110, 0b00001, 0b01111, 0b10001, 0b01111, 0]),
    ('b', [0b10000, 0b10000, 0b10110, 0b11001, 0b10001, 0b10001, 0b11110, 0]),
    ('c', [0, 0, 0b01110, 0b10000, 0b10000, 0b10001, 0b01110, 0]),
    ('d', [0b00001, 0b00001, 0b01101, 0b10011, 0b10001, 0b10001, 0b01111, 0]),
    ('e', [0, 0, 0b01110, 0b10001, 0b11111, 0b10000, 0b01110, 0]),
    ('f', [0b00110, 0b01001, 0b01000, 0b11100, 0b01000, 0b01000, 0b01000, 0]),
    ('g', [0, 0, 0b01111, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110]),
    ('h', [0b10000, 0b10000, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001, 0]),
    ('i', [0b00100, 0, 0b01100, 0b00100, 0b00100, 0b00100, 0b01110, 0]),
    ('j', [0b00010, 0, 0b00110, 0b00010, 0b00010, 0b00010, 0b10010, 0b01100]),
    ('k', [0b10000, 0b10000, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010, 0]),
    ('l', [0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110, 0]),
    ('m', [0, 0, 0b11010, 0b10101, 0b10101, 0b10001, 0b10001, 0]),
    ('n', [0, 0, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001, 0]),
    ('o', [0, 0, 0b01110, 0b10001, 0b10001, 0b10001, 0b01110, 0]),
    ('p', [0, 0, 0b11110, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000]),
    ('q', [0, 0, 0b01111, 0b10001, 0b10001, 0b01111, 0b00001, 0b00001]),
    ('r', [0, 0, 0b10110, 0b11001, 0b10000, 0b10000, 0b10000, 0]),
    ('s', [0, 0, 0b01111, 0b10000, 0b01110, 0b00001, 0b11110, 0]),
    ('t', [0b01000, 0b01000, 0b11100, 0b01000, 0b01000, 0b01001, 0b00110, 0]),
    ('u', [0, 0, 0b10001, 0b10001, 0b10001, 0b10011, 0b01101, 0]),
    ('v', [0, 0, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100, 0]),
    ('w', [0, 0, 0b10001, 0b10001, 0b10101, 0b10101, 0b01010, 0]),
    ('x', [0, 0, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0]),
    ('y', [0, 0, 0b10001, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110]),
    ('z', [0, 0, 0b11111, 0b00010, 0b00100, 0b01000, 0b11111, 0]),
    ('.', [0, 0, 0, 0, 0, 0b01100, 0b01100, 0]),
    (',', [0, 0, 0, 0, 0, 0b01100, 0b00100, 0b01000]),
    (':', [0, 0b01100, 0b01100, 0, 0b01100, 0b01100, 0, 0]),
    (';', [0, 0b01100, 0b01100, 0, 0b01100, 0b00100, 0b01000, 0]),
    ('-', [0, 0, 0, 0b01110, 0, 0, 0, 0]),
    ('−', [0, 0, 0, 0b11111, 0, 0, 0, 0]),
    ('+', [0, 0b00100, 0b00100, 0b11111, 0b00100, 0b00100, 0, 0]),
    ('^', [0b00100, 0b01010, 0b10001, 0, 0, 0, 0, 0]),
    ('(', [0b00010, 0b00100, 0b01000, 0b01000, 0b01000, 0b00100, 0b00010, 0]),
    (')', [0b01000, 0b00100, 0b00010, 0b00010, 0b00010, 0b00100, 0b01000, 0]),
    ('[', [0b01110, 0b01000, 0b01000, 0b01000, 0b01000, 0b01000, 0b01110, 0]),
    (']', [0b01110, 0b00010, 0b00010, 0b00010, 0b00010, 0b00010, 0b01110, 0]),
    ('/', [0, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0, 0]),
    ('=', [0, 0, 0b11111, 0, 0b11111, 0, 0, 0]),
    ('%', [0b11000, 0b11001, 0b00010, 0b00100, 0b01000, 0b10011, 0b00011, 0]),
    ('_', [0, 0, 0, 0, 0, 0, 0, 0b11111]),
    ('*', [0, 0b00100, 0b10101, 0b01110, 0b10101, 0b00100, 0, 0]),
    ('×', [0, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0, 0]),
    ('·', [0, 0, 0, 0b00100, 0, 0, 0, 0]),
    ('<', [0b00010, 0b00100, 0b01000, 0b10000, 0b01000, 0b00100, 0b00010, 0]),
    ('>', [0b01000, 0b00100, 0b00010, 0b00001, 0b00010, 0b00100, 0b01000, 0]),
    ('!', [0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0, 0b00100, 0]),
    ('?', [0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0, 0b00100, 0]),
    ('\'', [0b00100, 0b00100, 0b01000, 0, 0, 0, 0, 0]),
    ('"', [0b01010, 0b01010, 0b10100, 0, 0, 0, 0, 0]),
    ('|', [0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0]),
    ('#', [0b01010, 0b01010, 0b11111, 0b01010, 0b11111, 0b01010, 0b01010, 0]),
    ('²', [0b01100, 0b00010, 0b00100, 0b01110, 0, 0, 0, 0]),
    ('½', [0b10000, 0b10010, 0b10100, 0b01011, 0b10001, 0b00010, 0b00111, 0]),
    ('≈', [0, 0b01000, 0b10101, 0b00010, 0b01000, 0b10101, 0b00010, 0]),
    ('∝', [0, 0, 0b01010, 0b10100, 0b10100, 0b01010, 0, 0]),
    ('√', [0b00111, 0b00100, 0b00100, 0b00100, 0b10100, 0b01100, 0b00100, 0]),
    ('σ', [0, 0, 0b01111, 0b10010, 0b10001, 0b10001, 0b01110, 0]),
];

/// Drawn for characters the font lacks: a hollow box.
const MISSING: [u8; 8] = [0b11111, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b11111, 0];

/// The glyph of a character (dashes and the typographic minus share `-`/`−`; unknown
/// characters get a hollow box).
pub fn glyph(c: char) -> [u8; 8] {
    let c = match c {
        '–' | '‐' => '-',
        '—' => '−',
        '\u{00a0}' => ' ',
        c => c,
    };
    FONT.iter().find(|(k, _)| *k == c).map(|(_, g)| *g).unwrap_or(MISSING)
}

/// Width in pixels of `text` at `scale` (no trailing space column).
pub fn text_width(text: &str, scale: usize) -> usize {
    let n = text.chars().count();
    if n == 0 {
        0
    } else {
        (n * GLYPH_ADVANCE - 1) * scale
    }
}

/// Height in pixels of a line of text at `scale` (with the descender row).
pub fn text_height(scale: usize) -> usize {
    GLYPH_HEIGHT * scale
}

// ---------------------------------------------------------------------------------------

/// An RGB pixel buffer to draw on, with an optional clip rectangle.
#[derive(Clone, Debug)]
pub struct Canvas {
    pub width: usize,
    pub height: usize,
    /// Linear RGB, row-major, top row first.
    pub data: Vec<f32>,
    /// Drawing is confined to x0 ≤ x < x1, y0 ≤ y < y1 when set.
    pub clip: Option<(i64, i64, i64, i64)>,
}

impl Canvas {
    pub fn new(width: usize, height: usize, background: Rgb) -> Canvas {
        let mut data = Vec::with_capacity(width * height * 3);
        for _ in 0..width * height {
            data.extend_from_slice(&background);
        }
        Canvas { width, height, data, clip: None }
    }

    /// The colour at (x, y).
    pub fn get(&self, x: usize, y: usize) -> Rgb {
        let i = (y * self.width + x) * 3;
        [self.data[i], self.data[i + 1], self.data[i + 2]]
    }

    /// Set one pixel (ignored outside the canvas or the clip rectangle).
    #[inline]
    pub fn set(&mut self, x: i64, y: i64, c: Rgb) {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 {
            return;
        }
        if let Some((x0, y0, x1, y1)) = self.clip {
            if x < x0 || y < y0 || x >= x1 || y >= y1 {
                return;
            }
        }
        let i = (y as usize * self.width + x as usize) * 3;
        self.data[i..i + 3].copy_from_slice(&c);
    }

    pub fn fill_rect(&mut self, x: i64, y: i64, w: i64, h: i64, c: Rgb) {
        for yy in y..y + h {
            for xx in x..x + w {
                self.set(xx, yy, c);
            }
        }
    }

    /// A one-pixel rectangle outline.
    pub fn stroke_rect(&mut self, x: i64, y: i64, w: i64, h: i64, c: Rgb) {
        self.fill_rect(x, y, w, 1, c);
        self.fill_rect(x, y + h - 1, w, 1, c);
        self.fill_rect(x, y, 1, h, c);
        self.fill_rect(x + w - 1, y, 1, h, c);
    }

    /// A filled disk of radius r (pixel centres at +½).
    pub fn disk(&mut self, cx: f64, cy: f64, r: f64, c: Rgb) {
        let (x0, x1) = ((cx - r).floor() as i64, (cx + r).ceil() as i64);
        let (y0, y1) = ((cy - r).floor() as i64, (cy + r).ceil() as i64);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (dx, dy) = (x as f64 + 0.5 - cx, y as f64 + 0.5 - cy);
                if dx * dx + dy * dy <= r * r {
                    self.set(x, y, c);
                }
            }
        }
    }

    /// A line of the given width from (x0, y0) to (x1, y1); with `dash` = (on, off) in
    /// pixels, dashed, the pattern starting `phase` pixels in. Returns the phase at the end.
    #[allow(clippy::too_many_arguments)]
    pub fn line(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, width: f64, c: Rgb, dash: Option<(f64, f64)>, phase: f64) -> f64 {
        let len = ((x1 - x0).powi(2) + (y1 - y0).powi(2)).sqrt();
        let steps = (len * 4.0).ceil().max(1.0) as usize;
        let r = (width * 0.5).max(0.5);
        for i in 0..=steps {
            let t = i as f64 / steps as f64;
            let s = phase + t * len;
            if let Some((on, off)) = dash {
                if s.rem_euclid(on + off) >= on {
                    continue;
                }
            }
            self.disk(x0 + t * (x1 - x0), y0 + t * (y1 - y0), r, c);
        }
        phase + len
    }

    /// Text with its top-left corner at (x, y).
    pub fn text(&mut self, x: i64, y: i64, text: &str, scale: usize, c: Rgb) {
        let s = scale as i64;
        for (k, ch) in text.chars().enumerate() {
            let g = glyph(ch);
            let gx = x + (k * GLYPH_ADVANCE) as i64 * s;
            for (row, bits) in g.iter().enumerate() {
                for col in 0..GLYPH_WIDTH {
                    if bits >> (GLYPH_WIDTH - 1 - col) & 1 == 1 {
                        self.fill_rect(gx + col as i64 * s, y + row as i64 * s, s, s, c);
                    }
                }
            }
        }
    }

    /// Text rotated a quarter turn anticlockwise (reading upwards), the corner where its
    /// first character starts at (x, y) being the bottom-left of the rotated box.
    pub fn text_vertical(&mut self, x: i64, y: i64, text: &str, scale: usize, c: Rgb) {
        let s = scale as i64;
        for (k, ch) in text.chars().enumerate() {
            let g = glyph(ch);
            let gx = (k * GLYPH_ADVANCE) as i64 * s;
            for (row, bits) in g.iter().enumerate() {
                for col in 0..GLYPH_WIDTH {
                    if bits >> (GLYPH_WIDTH - 1 - col) & 1 == 1 {
                        // unrotated (u, v) = (gx + col·s, row·s) → (x + v, y − u)
                        let (u, v) = (gx + col as i64 * s, row as i64 * s);
                        self.fill_rect(x + v, y - u - s, s, s, c);
                    }
                }
            }
        }
    }

    /// Copy the R G B channels of `image` (or its Y channel as grey) with the top-left at
    /// (x, y), each pixel blown up to `zoom` × `zoom`.
    pub fn blit(&mut self, image: &Image, x: i64, y: i64, zoom: usize) {
        let idx: Vec<usize> = match image.colour_indices() {
            Some((v, true)) => v[..3].to_vec(),
            Some((v, false)) => vec![v[0]; 3],
            None => vec![0; 3],
        };
        let z = zoom.max(1) as i64;
        for py in 0..image.height {
            for px in 0..image.width {
                let p = image.pixel(px, py);
                let c = [p[idx[0]], p[idx[1]], p[idx[2]]];
                self.fill_rect(x + px as i64 * z, y + py as i64 * z, z, z, c);
            }
        }
    }

    pub fn into_image(self) -> Image {
        Image { width: self.width, height: self.height, channels: vec!["R".into(), "G".into(), "B".into()], data: self.data }
    }
}

/// Images side by side, top-aligned, `gap` pixels apart, on `background`.
pub fn hstack(images: &[Image], gap: usize, background: Rgb) -> Result<Image, ImageError> {
    if images.is_empty() {
        return Err(ImageError::Invalid("hstack of no images".into()));
    }
    let width = images.iter().map(|i| i.width).sum::<usize>() + gap * (images.len() - 1);
    let height = images.iter().map(|i| i.height).max().unwrap_or(1);
    let mut canvas = Canvas::new(width, height, background);
    let mut x = 0;
    for im in images {
        canvas.blit(im, x as i64, 0, 1);
        x += im.width + gap;
    }
    let image = canvas.into_image();
    Image::from_data(image.width, image.height, image.channels, image.data)
}

// ---------------------------------------------------------------------------------------

/// How a series' points are marked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    None,
    Circle,
    Square,
    Diamond,
    Triangle,
}

impl Marker {
    const CYCLE: [Marker; 4] = [Marker::Circle, Marker::Square, Marker::Diamond, Marker::Triangle];
}

/// How a series' points are joined.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LineStyle {
    Solid,
    Dashed,
    None,
}

/// One line of the plot.
#[derive(Clone, Debug)]
pub struct Series {
    pub label: String,
    /// (x, y) data; points with a non-positive or non-finite coordinate are skipped (and
    /// break the line).
    pub points: Vec<(f64, f64)>,
    /// None: the palette colour of the series' index.
    pub color: Option<Rgb>,
    /// None: a marker by the series' index (circle, square, diamond, triangle).
    pub marker: Option<Marker>,
    pub line: LineStyle,
}

impl Series {
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series { label: label.into(), points, color: None, marker: None, line: LineStyle::Solid }
    }
    pub fn color(mut self, c: Rgb) -> Series {
        self.color = Some(c);
        self
    }
    pub fn marker(mut self, m: Marker) -> Series {
        self.marker = Some(m);
        self
    }
    pub fn line(mut self, l: LineStyle) -> Series {
        self.line = l;
        self
    }
}

/// A log–log line plot.
#[derive(Clone, Debug)]
pub struct LogLogPlot {
    pub width: usize,
    pub height: usize,
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Font pixels per glyph pixel.
    pub font_scale: usize,
}

/// Where a plot's axes lie: the plot area in pixels and the decades it spans.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    /// Plot area: left, top, right, bottom pixel edges (the frame is drawn on them).
    pub left: f64,
    pub top: f64,
    pub right: f64,
    pub bottom: f64,
    /// The axes span 10^x_decades.0 … 10^x_decades.1 (likewise y).
    pub x_decades: (i32, i32),
    pub y_decades: (i32, i32),
}

impl Layout {
    /// The pixel position of data point (x, y); None when it is not on a log scale.
    pub fn to_pixel(&self, x: f64, y: f64) -> Option<(f64, f64)> {
        if !(x > 0.0 && y > 0.0 && x.is_finite() && y.is_finite()) {
            return None;
        }
        let fx = (x.log10() - self.x_decades.0 as f64) / (self.x_decades.1 - self.x_decades.0) as f64;
        let fy = (y.log10() - self.y_decades.0 as f64) / (self.y_decades.1 - self.y_decades.0) as f64;
        Some((self.left + fx * (self.right - self.left), self.bottom - fy * (self.bottom - self.top)))
    }
}

/// The label of decade 10^k: plain digits for 10⁻³ … 10⁴, else `1e-5` style.
pub fn decade_label(k: i32) -> String {
    if (0..=4).contains(&k) {
        format!("{}", 10u64.pow(k as u32))
    } else if (-3..0).contains(&k) {
        format!("0.{}1", "0".repeat((-k - 1) as usize))
    } else {
        format!("1e{k}")
    }
}

fn decades(values: impl Iterator<Item = f64>) -> (i32, i32) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| *v > 0.0 && v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0, 1);
    }
    let a = (lo.log10() + 1e-9).floor() as i32;
    let b = (hi.log10() - 1e-9).ceil() as i32;
    if b <= a {
        (a, a + 1)
    } else {
        (a, b)
    }
}

const GRID: [f32; 3] = [0.80, 0.80, 0.80];
const MINOR: [f32; 3] = [0.92, 0.92, 0.92];
const FRAME: [f32; 3] = [0.0, 0.0, 0.0];

impl LogLogPlot {
    /// A 640 × 480 plot with font scale 2.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> LogLogPlot {
        LogLogPlot { width: 640, height: 480, title: title.into(), x_label: x_label.into(), y_label: y_label.into(), series: Vec::new(), font_scale: 2 }
    }

    pub fn size(mut self, width: usize, height: usize) -> LogLogPlot {
        self.width = width;
        self.height = height;
        self
    }

    pub fn with(mut self, s: Series) -> LogLogPlot {
        self.series.push(s);
        self
    }

    pub fn add(&mut self, s: Series) {
        self.series.push(s);
    }

    fn colour_of(&self, i: usize) -> Rgb {
        self.series[i].color.unwrap_or_else(|| palette(i))
    }

    fn marker_of(&self, i: usize) -> Marker {
        self.series[i].marker.unwrap_or(Marker::CYCLE[i % Marker::CYCLE.len()])
    }

    /// The plot area and axis ranges (whole decades around the data).
    pub fn layout(&self) -> Layout {
        let s = self.font_scale.max(1);
        let (w, h) = (self.width.max(160) as f64, self.height.max(120) as f64);
        let x_decades = decades(self.series.iter().flat_map(|s| s.points.iter().filter(|p| p.1 > 0.0).map(|p| p.0)));
        let y_decades = decades(self.series.iter().flat_map(|s| s.points.iter().filter(|p| p.0 > 0.0).map(|p| p.1)));
        let gh = text_height(s) as f64;
        let ylab_w = (y_decades.0..=y_decades.1).map(|k| text_width(&decade_label(k), s)).max().unwrap_or(0) as f64;
        let last_x = text_width(&decade_label(x_decades.1), s) as f64;
        let top = 8.0 + if self.title.is_empty() { 0.0 } else { gh + 8.0 } + 4.0;
        let bottom = h - (5.0 + 4.0 + gh + if self.x_label.is_empty() { 0.0 } else { 6.0 + gh } + 8.0);
        let left = 8.0 + if self.y_label.is_empty() { 0.0 } else { gh + 6.0 } + ylab_w + 4.0 + 5.0;
        let right = w - (last_x * 0.5 + 4.0).max(16.0);
        Layout { left: left.round(), top: top.round(), right: right.round(), bottom: bottom.round(), x_decades, y_decades }
    }

    /// Draw the plot.
    pub fn render(&self) -> Image {
        let s = self.font_scale.max(1);
        let (w, h) = (self.width.max(160), self.height.max(120));
        let lay = self.layout();
        let mut cv = Canvas::new(w, h, WHITE);
        let (l, t, r, b) = (lay.left as i64, lay.top as i64, lay.right as i64, lay.bottom as i64);
        let gh = text_height(s) as i64;

        // title
        if !self.title.is_empty() {
            let tw = text_width(&self.title, s) as i64;
            cv.text(((l + r) / 2 - tw / 2).max(2), 8, &self.title, s, BLACK);
        }

        // grid and ticks
        let (xd, yd) = (lay.x_decades, lay.y_decades);
        let x_span = (r - l) as f64 / (xd.1 - xd.0) as f64;
        let y_span = (b - t) as f64 / (yd.1 - yd.0) as f64;
        let label_every = |span: f64, widest: f64| ((widest + 8.0) / span.max(1.0)).ceil().max(1.0) as i32;
        let xw = (xd.0..=xd.1).map(|k| text_width(&decade_label(k), s)).max().unwrap_or(0) as f64;
        let x_every = label_every(x_span, xw);
        let y_every = label_every(y_span, gh as f64);
        for k in xd.0..=xd.1 {
            let Some((px, _)) = lay.to_pixel(10f64.powi(k), 10f64.powi(yd.0)) else { continue };
            let px = px.round() as i64;
            if x_span >= 30.0 && k < xd.1 {
                for m in 2..10 {
                    let Some((mx, _)) = lay.to_pixel(m as f64 * 10f64.powi(k), 10f64.powi(yd.0)) else { continue };
                    let mx = mx.round() as i64;
                    cv.fill_rect(mx, t + 1, 1, b - t - 1, MINOR);
                    cv.fill_rect(mx, b, 1, 3, FRAME);
                }
            }
            cv.fill_rect(px, t + 1, 1, b - t - 1, GRID);
            cv.fill_rect(px, b, 1, 5, FRAME);
            if (k - xd.0) % x_every == 0 {
                let label = decade_label(k);
                let lw = text_width(&label, s) as i64;
                cv.text(px - lw / 2, b + 9, &label, s, BLACK);
            }
        }
        for k in yd.0..=yd.1 {
            let Some((_, py)) = lay.to_pixel(10f64.powi(xd.0), 10f64.powi(k)) else { continue };
            let py = py.round() as i64;
            if y_span >= 30.0 && k < yd.1 {
                for m in 2..10 {
                    let Some((_, my)) = lay.to_pixel(10f64.powi(xd.0), m as f64 * 10f64.powi(k)) else { continue };
                    let my = my.round() as i64;
                    cv.fill_rect(l + 1, my, r - l - 1, 1, MINOR);
                    cv.fill_rect(l - 3, my, 3, 1, FRAME);
                }
            }
            cv.fill_rect(l + 1, py, r - l - 1, 1, GRID);
            cv.fill_rect(l - 5, py, 5, 1, FRAME);
            if (k - yd.0) % y_every == 0 {
                let label = decade_label(k);
                let lw = text_width(&label, s) as i64;
                cv.text(l - 9 - lw, py - (7 * s as i64) / 2, &label, s, BLACK);
            }
        }

        // axis labels
        if !self.x_label.is_empty() {
            let lw = text_width(&self.x_label, s) as i64;
            cv.text((l + r) / 2 - lw / 2, b + 9 + gh + 6, &self.x_label, s, BLACK);
        }
        if !self.y_label.is_empty() {
            let lw = text_width(&self.y_label, s) as i64;
            cv.text_vertical(8, (t + b) / 2 + lw / 2, &self.y_label, s, BLACK);
        }

        // series, clipped to the plot area
        cv.clip = Some((l + 1, t + 1, r, b));
        for i in 0..self.series.len() {
            let c = self.colour_of(i);
            let ser = &self.series[i];
            let pix: Vec<Option<(f64, f64)>> = ser.points.iter().map(|&(x, y)| lay.to_pixel(x, y)).collect();
            let dash = match ser.line {
                LineStyle::Solid => Some(None),
                LineStyle::Dashed => Some(Some((8.0, 5.0))),
                LineStyle::None => None,
            };
            if let Some(dash) = dash {
                let mut phase = 0.0;
                for pair in pix.windows(2) {
                    if let (Some(a), Some(z)) = (pair[0], pair[1]) {
                        phase = cv.line(a.0, a.1, z.0, z.1, 2.5, c, dash, phase);
                    }
                }
            }
            let m = self.marker_of(i);
            for p in pix.iter().flatten() {
                draw_marker(&mut cv, m, p.0, p.1, 4.0, c);
            }
        }
        cv.clip = None;
        cv.stroke_rect(l, t, r - l + 1, b - t + 1, FRAME);

        // legend, in the corner the data cross least
        let labelled: Vec<usize> = (0..self.series.len()).filter(|&i| !self.series[i].label.is_empty()).collect();
        if !labelled.is_empty() {
            let row = gh + 6;
            let sample = 28;
            let lw = labelled.iter().map(|&i| text_width(&self.series[i].label, s)).max().unwrap_or(0) as i64;
            let (bw, bh) = (8 + sample + 8 + lw + 8, labelled.len() as i64 * row + 8);
            let corners = [(r - 8 - bw, t + 8), (l + 8, t + 8), (r - 8 - bw, b - 8 - bh), (l + 8, b - 8 - bh)];
            let crossings = |(x0, y0): (i64, i64)| -> usize {
                let inside = |p: (f64, f64)| p.0 >= x0 as f64 && p.0 <= (x0 + bw) as f64 && p.1 >= y0 as f64 && p.1 <= (y0 + bh) as f64;
                let mut n = 0;
                for ser in &self.series {
                    let pix: Vec<Option<(f64, f64)>> = ser.points.iter().map(|&(x, y)| lay.to_pixel(x, y)).collect();
                    for p in pix.iter().flatten() {
                        n += 10 * inside(*p) as usize;
                    }
                    for pair in pix.windows(2) {
                        if let (Some(a), Some(z)) = (pair[0], pair[1]) {
                            for k in 0..=32 {
                                let f = k as f64 / 32.0;
                                n += inside((a.0 + f * (z.0 - a.0), a.1 + f * (z.1 - a.1))) as usize;
                            }
                        }
                    }
                }
                n
            };
            let (x0, y0) = corners.iter().copied().min_by_key(|&c| crossings(c)).unwrap_or(corners[0]);
            cv.fill_rect(x0, y0, bw, bh, WHITE);
            cv.stroke_rect(x0, y0, bw, bh, [0.5, 0.5, 0.5]);
            for (k, &i) in labelled.iter().enumerate() {
                let c = self.colour_of(i);
                let yy = y0 + 4 + k as i64 * row;
                let cy = (yy + (7 * s as i64) / 2) as f64 + 0.5;
                let (sx0, sx1) = ((x0 + 8) as f64, (x0 + 8 + sample) as f64);
                match self.series[i].line {
                    LineStyle::Solid => {
                        cv.line(sx0, cy, sx1, cy, 2.5, c, None, 0.0);
                    }
                    LineStyle::Dashed => {
                        cv.line(sx0, cy, sx1, cy, 2.5, c, Some((8.0, 5.0)), 0.0);
                    }
                    LineStyle::None => {}
                }
                draw_marker(&mut cv, self.marker_of(i), (sx0 + sx1) * 0.5, cy, 4.0, c);
                cv.text(x0 + 8 + sample + 8, yy, &self.series[i].label, s, BLACK);
            }
        }
        cv.into_image()
    }
}

fn draw_marker(cv: &mut Canvas, m: Marker, x: f64, y: f64, r: f64, c: Rgb) {
    let (x0, x1, y0, y1) = ((x - r).floor() as i64, (x + r).ceil() as i64, (y - r).floor() as i64, (y + r).ceil() as i64);
    let inside = |dx: f64, dy: f64| match m {
        Marker::None => false,
        Marker::Circle => dx * dx + dy * dy <= r * r,
        Marker::Square => dx.abs() <= r * 0.85 && dy.abs() <= r * 0.85,
        Marker::Diamond => dx.abs() + dy.abs() <= r * 1.2,
        // apex up: within the band, and within the widening sides
        Marker::Triangle => dy >= -r && dy <= r * 0.8 && dx.abs() <= (dy + r) * 0.6,
    };
    for py in y0..=y1 {
        for px in x0..=x1 {
            if inside(px as f64 + 0.5 - x, py as f64 + 0.5 - y) {
                cv.set(px, py, c);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn is(c: &[f32], want: Rgb) -> bool {
        c.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-6)
    }

    /// Whether some pixel within `radius` of (x, y) has colour `c`.
    fn near(img: &Image, x: f64, y: f64, radius: i64, c: Rgb) -> bool {
        let (cx, cy) = (x.floor() as i64, y.floor() as i64);
        for dy in -radius..=radius {
            for dx in -radius..=radius {
                let (px, py) = (cx + dx, cy + dy);
                if px >= 0 && py >= 0 && (px as usize) < img.width && (py as usize) < img.height && is(img.pixel(px as usize, py as usize), c) {
                    return true;
                }
            }
        }
        false
    }

    #[test]
    fn image_plot_known_line_is_drawn_along_its_path() {
        // y = 3 x^(-1/2), straight on log–log axes
        let pts: Vec<(f64, f64)> = (0..=10).map(|i| 2f64.powi(i)).map(|x| (x, 3.0 / x.sqrt())).collect();
        let red = srgb8(214, 39, 40);
        let plot = LogLogPlot::new("RMSE vs spp", "spp", "RMSE").with(Series::new("measured", pts).color(red).marker(Marker::Circle));
        let img = plot.render();
        assert_eq!((img.width, img.height, img.channels.len()), (640, 480, 3));
        let lay = plot.layout();
        assert_eq!(lay.x_decades, (0, 4));
        assert_eq!(lay.y_decades, (-2, 1));
        // along the line, between and at the points
        for k in 0..=60 {
            let x = 10f64.powf(k as f64 / 60.0 * 3.0103); // 1 … 1024
            let (px, py) = lay.to_pixel(x, 3.0 / x.sqrt()).unwrap();
            assert!(near(&img, px, py, 1, red), "no series colour near ({px:.1}, {py:.1}) for x = {x}");
        }
        // and not on the mirrored line y = 3 x^(+1/2)/32 away from the crossing
        for x in [1.5, 2.0, 200.0, 800.0] {
            let (px, py) = lay.to_pixel(x, 3.0 * x.sqrt() / 32.0).unwrap();
            assert!(!near(&img, px, py, 2, red), "series colour off the line at x = {x}");
        }
        // background white, frame black, title dark pixels in the top band
        assert!(is(img.pixel(1, 1), WHITE));
        assert!(is(img.pixel(lay.left as usize, ((lay.top + lay.bottom) / 2.0) as usize), BLACK));
        let dark_title = (0..img.width).flat_map(|x| (8..24).map(move |y| (x, y))).filter(|&(x, y)| is(img.pixel(x, y), BLACK)).count();
        assert!(dark_title > 50, "title pixels: {dark_title}");
    }

    #[test]
    fn image_plot_series_get_distinct_colours_and_a_legend() {
        let a: Vec<(f64, f64)> = (1..=8).map(|i| (i as f64 * 10.0, 1.0 / i as f64)).collect();
        let b: Vec<(f64, f64)> = (1..=8).map(|i| (i as f64 * 10.0, 0.1 / i as f64)).collect();
        let plot = LogLogPlot::new("two", "x", "y").with(Series::new("a", a)).with(Series::new("b", b).line(LineStyle::Dashed));
        let img = plot.render();
        let count = |c: Rgb| img.data.chunks_exact(3).filter(|p| is(p, c)).count();
        let (ca, cb) = (count(palette(0)), count(palette(1)));
        assert!(ca > 200 && cb > 100, "pixels of series a {ca}, b {cb}");
        assert_ne!(palette(0), palette(1));
    }

    #[test]
    fn image_plot_font_covers_labels_and_text_has_the_stated_width() {
        for c in "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz.-−^()/=%".chars() {
            assert_ne!(glyph(c), MISSING, "glyph for {c:?}");
        }
        assert_eq!(glyph('€'), MISSING);
        assert_eq!(decade_label(-2), "0.01");
        assert_eq!(decade_label(3), "1000");
        assert_eq!(decade_label(-5), "1e-5");
        let mut cv = Canvas::new(40, 12, WHITE);
        cv.text(1, 1, "00", 1, BLACK);
        let cols: Vec<usize> = (0..40).filter(|&x| (0..12).any(|y| cv.get(x, y) == BLACK)).collect();
        assert_eq!((*cols.first().unwrap(), *cols.last().unwrap()), (1, text_width("00", 1)));
    }

    #[test]
    fn image_plot_hstack_places_images_with_a_gap() {
        let a = Image::rgb(2, 3, vec![0.25; 18]).unwrap();
        let b = Image::rgb(4, 2, vec![0.5; 24]).unwrap();
        let s = hstack(&[a, b], 3, WHITE).unwrap();
        assert_eq!((s.width, s.height), (9, 3));
        assert_eq!(s.pixel(1, 2), &[0.25; 3]);
        assert_eq!(s.pixel(3, 0), &[1.0; 3]);
        assert_eq!(s.pixel(5, 1), &[0.5; 3]);
        assert_eq!(s.pixel(5, 2), &[1.0; 3]);
    }
}
