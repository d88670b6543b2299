//! PLY (Stanford polygon file) reader: `ascii`, `binary_little_endian` and
//! `binary_big_endian` bodies.
//!
//! A header of lines (`ply`, `format …`, `comment …`, `obj_info …`, `element NAME COUNT`,
//! `property TYPE NAME`, `property list COUNT_TYPE ITEM_TYPE NAME`, `end_header`) declares
//! elements; the body holds each element's COUNT records in order, each record its
//! properties in order. We read
//!
//! - `vertex`: `x y z` (required), `nx ny nz` (all three or none), texture coordinates as
//!   `u v`, `s t`, `texture_u texture_v` or `texture_s texture_t`; any scalar type;
//! - `face`: the list `vertex_indices` (or `vertex_index`) of any length n ≥ 3,
//!   triangulated as the fan (v₀, v_{k}, v_{k+1}), k = 1 … n − 2;
//!
//! and skip every other element and property by its declared types. Values are returned as
//! stored: no transform, no texture-coordinate flip (Mitsuba's `flip_tex_coords` belongs to
//! the scene loader).
//!
//! Other scalar properties of `vertex` and `face` become named mesh attributes as Mitsuba 3's
//! PLY loader groups them (`find_other_fields`, v3.9.1):
//!
//! - colour: `r g b` (+ `a`), or `red green blue` (+ `alpha`), anywhere in the record →
//!   `vertex_color` / `face_color` with 3 (4) channels;
//! - otherwise `{prefix}_{c}`: consecutive properties (the reserved x y z nx ny nz, uv and
//!   colour names, and lists, are passed over without breaking a run) sharing a prefix, with
//!   one-letter postfixes running through one of x y z w · r g b a · 0 1 2 3 · 1 2 3 4 from
//!   its start, form `vertex_{prefix}` / `face_{prefix}` (`…_{prefix}_color` for r g b a);
//!   only runs of 1 or 3 are kept. A run whose sequence breaks is dropped, together with the
//!   following properties that start with its prefix, and — as in Mitsuba — the property
//!   after them; a prefix already used is dropped the same way. Properties without `_` or with
//!   a longer postfix are ignored;
//! - values: floating-point ones as stored; `uchar` as the integer (Mitsuba applies no
//!   scaling to 8-bit data); other integer types as Mitsuba's normalised, gamma-flagged
//!   conversion does: x = v / max (the type's largest value), then sRGB → linear
//!   (x ≤ 0.04045: x/12.92, else ((x + 0.055)/1.055)^2.4).
//!
//! Face attributes are stored per triangle: a polygon's value is repeated over its fan.
//!
//! A lying header cannot make us allocate more than the body can hold: before reading an
//! element, the smallest size of its records times its count is checked against the bytes
//! that remain (binary), and reservations are capped by the bytes present (ascii). The
//! header itself must end (`end_header`) within its first [`MAX_HEADER_BYTES`], and only a
//! regular file of at most `input::bounded::MAX_MESH_BYTES` is read.

use std::collections::HashSet;
use std::path::Path;

use glam::{Vec2, Vec3};

use crate::geometry::mesh::{MeshAttribute, TriangleMesh};
use crate::input::bounded::MAX_MESH_BYTES;
use crate::input::{excerpt, excerpt_bytes, read_bounded};
use crate::scene::error::{SceneError, SceneResult};
use crate::scene::load_options::Interrupt;

/// Longest header accepted: a file without `end_header` in its first 64 KiB is not a PLY.
pub const MAX_HEADER_BYTES: usize = 64 << 10;

/// Read and parse a PLY file.
pub fn read_ply(path: &Path) -> SceneResult<TriangleMesh> {
    read_ply_with(path, Interrupt::NEVER)
}

/// [`read_ply`], polling `interrupt` every few thousand records.
pub fn read_ply_with(path: &Path, interrupt: Interrupt) -> SceneResult<TriangleMesh> {
    let bytes = read_bounded(path, MAX_MESH_BYTES).map_err(|e| SceneError::io(path, e))?;
    parse(&bytes, interrupt).map_err(|e| e.in_file(path))
}

/// Parse PLY bytes; `name` only labels errors.
pub fn parse_ply(bytes: &[u8], name: &Path) -> SceneResult<TriangleMesh> {
    parse(bytes, Interrupt::NEVER).map_err(|e| e.in_file(name))
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn from_name(s: &str) -> Option<Scalar> {
        Some(match s {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }
    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }
    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }
    /// A mesh attribute's value as Mitsuba converts it (see the module header).
    fn attribute_value(self, v: f64) -> f32 {
        let max = match self {
            Scalar::F32 | Scalar::F64 | Scalar::U8 => return v as f32,
            Scalar::I8 => i8::MAX as f64,
            Scalar::I16 => i16::MAX as f64,
            Scalar::U16 => u16::MAX as f64,
            Scalar::I32 => i32::MAX as f64,
            Scalar::U32 => u32::MAX as f64,
        };
        let x = v / max;
        (if x <= 0.04045 { x / 12.92 } else { ((x + 0.055) / 1.055).powf(2.4) }) as f32
    }
}

/// A mesh attribute found among an element's properties: its name and the indices of its
/// properties, channel by channel.
#[derive(Clone, Debug, PartialEq)]
struct AttributeLayout {
    name: String,
    props: Vec<usize>,
}

/// Group the non-reserved scalar properties of an element into attributes named
/// `{kind}…` (kind `vertex_` or `face_`), as Mitsuba's `find_other_fields` does (module
/// header). `reserved[k]`: property k is one of the element's own (position, normal, uv,
/// indices) or a list.
fn attribute_layouts(kind: &str, props: &[Property], reserved: &[bool]) -> Vec<AttributeLayout> {
    const POSTFIXES: [&[u8; 4]; 4] = [b"xr01", b"yg12", b"zb23", b"wa34"];
    let find = |name: &str| props.iter().position(|p| p.name == name && matches!(p.kind, Kind::Scalar(_)));
    let mut out = Vec::new();
    let push = |out: &mut Vec<AttributeLayout>, name: String, props: Vec<usize>| {
        if !out.iter().any(|a: &AttributeLayout| a.name == name) {
            out.push(AttributeLayout { name, props });
        }
    };
    // colour
    let rgb = match (find("r"), find("g"), find("b")) {
        (Some(r), Some(g), Some(b)) => Some(([r, g, b], find("a"))),
        _ => match (find("red"), find("green"), find("blue")) {
            (Some(r), Some(g), Some(b)) => Some(([r, g, b], find("alpha").or_else(|| find("a")))),
            _ => None,
        },
    };
    if let Some((c, a)) = rgb {
        let mut v = c.to_vec();
        v.extend(a);
        push(&mut out, format!("{kind}color"), v);
    }
    let colour_names = ["r", "g", "b", "a", "red", "green", "blue", "alpha"];
    let is_reserved = |i: usize| reserved[i] || colour_names.contains(&props[i].name.as_str());

    let mut encountered: HashSet<String> = HashSet::new();
    let (mut prefix, mut category, mut level, mut reading) = (String::new(), 0usize, 0usize, false);
    let flush = |out: &mut Vec<AttributeLayout>, prefix: &str, category: usize, level: usize, encountered: &mut HashSet<String>| {
        if level != 1 && level != 3 {
            return;
        }
        let fields: Option<Vec<usize>> = (0..level).map(|l| find(&format!("{prefix}_{}", POSTFIXES[l][category] as char))).collect();
        if let Some(fields) = fields {
            let suffix = if category == 1 { "_color" } else { "" };
            push(out, format!("{kind}{prefix}{suffix}"), fields);
            encountered.insert(prefix.to_string());
        }
    };
    let n = props.len();
    let mut i = 0;
    while i < n {
        if is_reserved(i) {
            i += 1;
            continue;
        }
        let name = props[i].name.as_str();
        let Some(pos) = name.rfind('_') else {
            if reading {
                flush(&mut out, &prefix, category, level, &mut encountered);
                (prefix, category, level, reading) = (String::new(), 0, 0, false);
            }
            i += 1;
            continue;
        };
        let (head, postfix) = (&name[..pos], &name.as_bytes()[pos + 1..]);
        if postfix.len() != 1 {
            if reading {
                flush(&mut out, &prefix, category, level, &mut encountered);
                (prefix, category, level, reading) = (String::new(), 0, 0, false);
            }
            i += 1;
            continue;
        }
        if reading && head != prefix {
            flush(&mut out, &prefix, category, level, &mut encountered);
            (prefix, category, level, reading) = (String::new(), 0, 0, false);
        }
        if !reading && encountered.contains(head) {
            while i < n && props[i].name.starts_with(head) {
                i += 1;
            }
            i += 1; // Mitsuba's loop increment passes over one more property
            continue;
        }
        let c = postfix[0];
        if !reading {
            let Some(j) = POSTFIXES[0].iter().position(|&p| p == c) else {
                i += 1;
                continue;
            };
            (prefix, category, reading) = (head.to_string(), j, true);
        } else if level >= 4 || c != POSTFIXES[level][category] {
            // a broken sequence: drop it and the properties sharing its prefix
            let head = head.to_string();
            (prefix, category, level, reading) = (String::new(), 0, 0, false);
            while i < n && props[i].name.starts_with(&head) {
                i += 1;
            }
            if i == n {
                break;
            }
        }
        level += 1;
        i += 1;
    }
    if reading {
        flush(&mut out, &prefix, category, level, &mut encountered);
    }
    out
}

/// Storage for the attributes of one element while its records are read.
fn new_attributes(layouts: &[AttributeLayout], per_face: bool, count: usize) -> Vec<MeshAttribute> {
    layouts.iter().map(|l| MeshAttribute { name: l.name.clone(), per_face, channels: l.props.len(), data: Vec::with_capacity(count * l.props.len()) }).collect()
}

#[derive(Clone, Debug)]
enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Clone, Debug)]
struct Property {
    name: String,
    kind: Kind,
}

#[derive(Clone, Debug)]
struct Element {
    name: String,
    count: u64,
    props: Vec<Property>,
}

impl Element {
    /// The fewest bytes one binary record can take (a list at least its count).
    fn min_binary_size(&self) -> usize {
        self.props
            .iter()
            .map(|p| match p.kind {
                Kind::Scalar(s) => s.size(),
                Kind::List { count, .. } => count.size(),
            })
            .sum()
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Format {
    Ascii,
    BinaryLe,
    BinaryBe,
}

struct Header {
    format: Format,
    elements: Vec<Element>,
    /// Offset of the first body byte.
    body: usize,
    /// Number of header lines (the body's first line is `lines + 1`).
    lines: usize,
}

fn parse_header(bytes: &[u8]) -> SceneResult<Header> {
    let mut pos = 0usize;
    let mut line_no = 0usize;
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    // the header must end within MAX_HEADER_BYTES: lines are looked for there only
    let window = &bytes[..bytes.len().min(MAX_HEADER_BYTES)];
    loop {
        if pos >= window.len() {
            if bytes.len() > MAX_HEADER_BYTES {
                return Err(
                    SceneError::new(format!("no end_header line in the first {} KiB (not a PLY file?)", MAX_HEADER_BYTES >> 10)).at_line(line_no.max(1))
                );
            }
            return Err(SceneError::new("the header has no end_header line (file truncated or not a PLY file)").at_line(line_no.max(1)));
        }
        let end = match window[pos..].iter().position(|&b| b == b'\n') {
            Some(i) => Some(pos + i),
            None if bytes.len() > MAX_HEADER_BYTES => {
                return Err(SceneError::new(format!("no end_header line in the first {} KiB (not a PLY file?)", MAX_HEADER_BYTES >> 10)).at_line(line_no + 1));
            }
            None => None,
        };
        let raw = &bytes[pos..end.unwrap_or(bytes.len())];
        pos = end.map_or(bytes.len(), |e| e + 1);
        line_no += 1;
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        if line_no == 1 {
            if raw.trim_ascii() != b"ply" {
                return Err(SceneError::new("not a PLY file: the first line is not `ply`").at_line(1));
            }
            continue;
        }
        let line = std::str::from_utf8(raw).map_err(|_| SceneError::new("the header line is not text").at_line(line_no))?;
        let mut words = line.split_ascii_whitespace();
        let first = words.next();
        let err = |msg: String| SceneError::new(msg).at_line(line_no);
        match first {
            None => {}
            Some("comment") | Some("obj_info") => {}
            Some("format") => {
                let f = match words.next() {
                    Some("ascii") => Format::Ascii,
                    Some("binary_little_endian") => Format::BinaryLe,
                    Some("binary_big_endian") => Format::BinaryBe,
                    other => return Err(err(format!("unknown PLY format {}", excerpt(other.unwrap_or(""))))),
                };
                if format.is_some() {
                    return Err(err("a second format line".into()));
                }
                format = Some(f);
            }
            Some("element") => {
                let (Some(name), Some(count)) = (words.next(), words.next()) else {
                    return Err(err("expected `element NAME COUNT`".into()));
                };
                let count: u64 =
                    count.parse().map_err(|_| err(format!("element {}: the count {} is not a non-negative integer", excerpt(name), excerpt(count))))?;
                if elements.iter().any(|e| e.name == name) {
                    return Err(err(format!("a second element named {}", excerpt(name))));
                }
                elements.push(Element { name: name.to_string(), count, props: Vec::new() });
            }
            Some("property") => {
                let Some(el) = elements.last_mut() else {
                    return Err(err("a property before any element".into()));
                };
                let ty = words.next().ok_or_else(|| err("expected `property TYPE NAME`".into()))?;
                let scalar = |s: Option<&str>| -> SceneResult<Scalar> {
                    let s = s.ok_or_else(|| err("incomplete property line".into()))?;
                    Scalar::from_name(s).ok_or_else(|| err(format!("unknown property type {}", excerpt(s))))
                };
                let kind = if ty == "list" {
                    let count = scalar(words.next())?;
                    let item = scalar(words.next())?;
                    if !count.is_integer() {
                        return Err(err(format!("a list count must have an integer type, not {count:?}")));
                    }
                    Kind::List { count, item }
                } else {
                    Kind::Scalar(scalar(Some(ty))?)
                };
                let name = words.next().ok_or_else(|| err("the property has no name".into()))?;
                if el.props.iter().any(|p| p.name == name) {
                    return Err(err(format!("element {}: a second property named {}", excerpt(&el.name), excerpt(name))));
                }
                el.props.push(Property { name: name.to_string(), kind });
            }
            Some("end_header") => {
                let format = format.ok_or_else(|| err("the header has no format line".into()))?;
                return Ok(Header { format, elements, body: pos, lines: line_no });
            }
            Some(other) => return Err(err(format!("unknown header keyword {}", excerpt(other)))),
        }
    }
}

/// A source of body values, ascii or binary.
trait Body {
    /// The next value, as f64 (exact for every integer type of PLY).
    fn value(&mut self, ty: Scalar) -> Result<f64, SceneError>;
    /// Skip `n` values of type `ty`.
    fn skip(&mut self, ty: Scalar, n: u64) -> Result<(), SceneError>;
    /// Bytes not yet read.
    fn remaining(&self) -> usize;
    /// Error context: the line (ascii) or byte offset (binary) of the last value.
    fn locate(&self, e: SceneError) -> SceneError;
    /// After the last element: anything left over means the header lied.
    fn finish(&mut self) -> Result<(), SceneError>;
    fn is_ascii(&self) -> bool;
}

struct Binary<'a> {
    data: &'a [u8],
    pos: usize,
    big_endian: bool,
}

impl<'a> Binary<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], SceneError> {
        if self.data.len() - self.pos < n {
            return Err(SceneError::new(format!("unexpected end of file at byte {} of the body", self.pos)));
        }
        let s = &self.data[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
}

impl Body for Binary<'_> {
    fn value(&mut self, ty: Scalar) -> Result<f64, SceneError> {
        let b = self.take(ty.size())?;
        let be = self.big_endian;
        macro_rules! get {
            ($t:ty, $n:expr) => {{
                let mut a = [0u8; $n];
                a.copy_from_slice(b);
                if be {
                    <$t>::from_be_bytes(a) as f64
                } else {
                    <$t>::from_le_bytes(a) as f64
                }
            }};
        }
        Ok(match ty {
            Scalar::I8 => get!(i8, 1),
            Scalar::U8 => get!(u8, 1),
            Scalar::I16 => get!(i16, 2),
            Scalar::U16 => get!(u16, 2),
            Scalar::I32 => get!(i32, 4),
            Scalar::U32 => get!(u32, 4),
            Scalar::F32 => get!(f32, 4),
            Scalar::F64 => get!(f64, 8),
        })
    }
    fn skip(&mut self, ty: Scalar, n: u64) -> Result<(), SceneError> {
        let bytes = usize::try_from(n).ok().and_then(|n| n.checked_mul(ty.size()));
        match bytes {
            Some(b) if b <= self.remaining() => {
                self.pos += b;
                Ok(())
            }
            _ => Err(SceneError::new(format!("a list of {n} values runs past the end of the file (byte {} of the body)", self.pos))),
        }
    }
    fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }
    fn locate(&self, e: SceneError) -> SceneError {
        e
    }
    fn finish(&mut self) -> Result<(), SceneError> {
        match self.remaining() {
            0 => Ok(()),
            n => Err(SceneError::new(format!("{n} bytes left after the last element: the header's element counts or property types do not match the data"))),
        }
    }
    fn is_ascii(&self) -> bool {
        false
    }
}

struct Ascii<'a> {
    data: &'a [u8],
    pos: usize,
    line: usize,
    /// Line of the last token read.
    token_line: usize,
}

impl<'a> Ascii<'a> {
    fn token(&mut self) -> Option<&'a [u8]> {
        while self.pos < self.data.len() && self.data[self.pos].is_ascii_whitespace() {
            if self.data[self.pos] == b'\n' {
                self.line += 1;
            }
            self.pos += 1;
        }
        if self.pos >= self.data.len() {
            return None;
        }
        let start = self.pos;
        while self.pos < self.data.len() && !self.data[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        self.token_line = self.line;
        Some(&self.data[start..self.pos])
    }
}

impl Body for Ascii<'_> {
    fn value(&mut self, ty: Scalar) -> Result<f64, SceneError> {
        let line = self.line;
        let t = self.token().ok_or_else(|| SceneError::new("unexpected end of file").at_line(line))?;
        let parsed = std::str::from_utf8(t).ok().and_then(|s| s.parse::<f64>().ok());
        match parsed {
            Some(v) if !ty.is_integer() || v.fract() == 0.0 => Ok(v),
            _ => Err(SceneError::new(format!("{} is not a valid {ty:?} value", excerpt_bytes(t))).at_line(self.token_line)),
        }
    }
    fn skip(&mut self, ty: Scalar, n: u64) -> Result<(), SceneError> {
        for _ in 0..n {
            self.value(ty)?;
        }
        Ok(())
    }
    fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }
    fn locate(&self, e: SceneError) -> SceneError {
        e.at_line(self.token_line)
    }
    fn finish(&mut self) -> Result<(), SceneError> {
        match self.token() {
            None => Ok(()),
            Some(_) => Err(SceneError::new("values left after the last element: the header's element counts do not match the data").at_line(self.token_line)),
        }
    }
    fn is_ascii(&self) -> bool {
        true
    }
}

/// Where the vertex attributes sit among a vertex record's properties.
struct VertexLayout {
    pos: [usize; 3],
    normal: Option<[usize; 3]>,
    uv: Option<[usize; 2]>,
}

fn vertex_layout(el: &Element) -> SceneResult<VertexLayout> {
    let find = |name: &str| -> SceneResult<Option<usize>> {
        match el.props.iter().position(|p| p.name == name) {
            None => Ok(None),
            Some(i) => match el.props[i].kind {
                Kind::Scalar(_) => Ok(Some(i)),
                Kind::List { .. } => Err(SceneError::new(format!("vertex property {} is a list; it must be a scalar", excerpt(name)))),
            },
        }
    };
    let (Some(x), Some(y), Some(z)) = (find("x")?, find("y")?, find("z")?) else {
        return Err(SceneError::new("the vertex element lacks one of the properties x, y, z"));
    };
    let normal = match (find("nx")?, find("ny")?, find("nz")?) {
        (Some(a), Some(b), Some(c)) => Some([a, b, c]),
        (None, None, None) => None,
        _ => return Err(SceneError::new("the vertex element has some but not all of nx, ny, nz")),
    };
    let mut uv = None;
    for (u, v) in [("u", "v"), ("s", "t"), ("texture_u", "texture_v"), ("texture_s", "texture_t")] {
        match (find(u)?, find(v)?) {
            (Some(a), Some(b)) => {
                uv = Some([a, b]);
                break;
            }
            (None, None) => {}
            _ => return Err(SceneError::new(format!("the vertex element has only one of {u}, {v}"))),
        }
    }
    Ok(VertexLayout { pos: [x, y, z], normal, uv })
}

fn parse(bytes: &[u8], interrupt: Interrupt) -> SceneResult<TriangleMesh> {
    let header = parse_header(bytes)?;
    let data = &bytes[header.body..];
    match header.format {
        Format::Ascii => {
            let mut body = Ascii { data, pos: 0, line: header.lines + 1, token_line: header.lines + 1 };
            read_body(&header, &mut body, interrupt)
        }
        Format::BinaryLe | Format::BinaryBe => {
            let mut body = Binary { data, pos: 0, big_endian: header.format == Format::BinaryBe };
            read_body(&header, &mut body, interrupt)
        }
    }
}

fn read_body(header: &Header, body: &mut dyn Body, interrupt: Interrupt) -> SceneResult<TriangleMesh> {
    let vertex_count = match header.elements.iter().find(|e| e.name == "vertex") {
        Some(e) => e.count,
        None => return Err(SceneError::new("the header declares no vertex element")),
    };
    if vertex_count > u32::MAX as u64 {
        return Err(SceneError::new(format!("{vertex_count} vertices: more than 32-bit indices can address")).at_element("vertex"));
    }
    let mut mesh = TriangleMesh::default();
    let mut values: Vec<f64> = Vec::new();

    for el in &header.elements {
        if el.props.is_empty() || el.count == 0 {
            continue; // records of no properties take no space
        }
        // A binary record takes at least `min` bytes, an ascii one at least 2 per value:
        // the count can be no larger than the bytes left allow.
        let min = if body.is_ascii() { 2 * el.props.len() } else { el.min_binary_size() };
        let fits = usize::try_from(el.count).ok().and_then(|c| c.checked_mul(min)).is_some_and(|need| need <= body.remaining() + 1);
        if !fits {
            return Err(SceneError::new(format!(
                "the header declares {} {} records of at least {min} bytes each, but only {} bytes remain",
                el.count,
                excerpt(&el.name),
                body.remaining()
            ))
            .at_element(format!("element {}", excerpt(&el.name))));
        }
        let count = el.count as usize; // fits: checked above
        match el.name.as_str() {
            "vertex" => {
                let layout = vertex_layout(el).map_err(|e| e.at_element("vertex"))?;
                mesh.positions.reserve_exact(count);
                let mut normals = layout.normal.map(|_| Vec::with_capacity(count));
                let mut uvs = layout.uv.map(|_| Vec::with_capacity(count));
                let own: Vec<usize> = layout.pos.iter().chain(layout.normal.iter().flatten()).chain(layout.uv.iter().flatten()).copied().collect();
                let reserved: Vec<bool> = (0..el.props.len())
                    .map(|k| {
                        own.contains(&k)
                            || matches!(el.props[k].kind, Kind::List { .. })
                            || ["x", "y", "z", "nx", "ny", "nz", "u", "v"].contains(&el.props[k].name.as_str())
                    })
                    .collect();
                let layouts = attribute_layouts("vertex_", &el.props, &reserved);
                let mut attributes = new_attributes(&layouts, false, count);
                for i in 0..count {
                    interrupt.every(i + 1).map_err(|e| body.locate(e.at_element(format!("vertex {i}"))))?;
                    values.clear();
                    let at = |e: SceneError, body: &dyn Body| body.locate(e.at_element(format!("vertex {i}")));
                    for p in &el.props {
                        match p.kind {
                            Kind::Scalar(s) => values.push(body.value(s).map_err(|e| at(e, body))?),
                            Kind::List { count, item } => {
                                let n = body.value(count).and_then(list_len).map_err(|e| at(e, body))?;
                                body.skip(item, n).map_err(|e| at(e, body))?;
                                values.push(0.0);
                            }
                        }
                    }
                    let f = |k: usize| values[k] as f32;
                    let p = Vec3::new(f(layout.pos[0]), f(layout.pos[1]), f(layout.pos[2]));
                    if !p.is_finite() {
                        return Err(at(SceneError::new(format!("non-finite position {p:?}")), body));
                    }
                    mesh.positions.push(p);
                    if let (Some(n), Some(ix)) = (normals.as_mut(), layout.normal) {
                        n.push(Vec3::new(f(ix[0]), f(ix[1]), f(ix[2])));
                    }
                    if let (Some(t), Some(ix)) = (uvs.as_mut(), layout.uv) {
                        t.push(Vec2::new(f(ix[0]), f(ix[1])));
                    }
                    push_attributes(&mut attributes, &layouts, &el.props, &values, 1);
                }
                mesh.normals = normals;
                mesh.uvs = uvs;
                mesh.attributes.extend(attributes);
            }
            "face" => {
                let list = el.props.iter().position(|p| p.name == "vertex_indices" || p.name == "vertex_index");
                let Some(list) = list else {
                    return Err(SceneError::new("the face element has no vertex_indices list").at_element("face"));
                };
                if matches!(el.props[list].kind, Kind::Scalar(_)) {
                    return Err(SceneError::new(format!("face property {} must be a list", excerpt(&el.props[list].name))).at_element("face"));
                }
                mesh.indices.reserve(count);
                let reserved: Vec<bool> = (0..el.props.len())
                    .map(|k| matches!(el.props[k].kind, Kind::List { .. }) || ["i0", "i1", "i2"].contains(&el.props[k].name.as_str()))
                    .collect();
                let layouts = attribute_layouts("face_", &el.props, &reserved);
                let mut attributes = new_attributes(&layouts, true, count);
                let mut face: Vec<u32> = Vec::new();
                for i in 0..count {
                    interrupt.every(i + 1).map_err(|e| body.locate(e.at_element(format!("face {i}"))))?;
                    let at = |e: SceneError, body: &dyn Body| body.locate(e.at_element(format!("face {i}")));
                    values.clear();
                    let before = mesh.indices.len();
                    for (k, p) in el.props.iter().enumerate() {
                        match p.kind {
                            Kind::Scalar(s) => {
                                values.push(body.value(s).map_err(|e| at(e, body))?);
                            }
                            Kind::List { count, item } => {
                                values.push(0.0);
                                let n = body.value(count).and_then(list_len).map_err(|e| at(e, body))?;
                                if k != list {
                                    body.skip(item, n).map_err(|e| at(e, body))?;
                                    continue;
                                }
                                if n < 3 {
                                    return Err(at(SceneError::new(format!("a face of {n} vertices; a face needs at least 3")), body));
                                }
                                face.clear();
                                for _ in 0..n {
                                    let v = body.value(item).map_err(|e| at(e, body))?;
                                    if !(v >= 0.0 && v < vertex_count as f64 && v.fract() == 0.0) {
                                        return Err(at(SceneError::new(format!("vertex index {v} out of range: there are {vertex_count} vertices")), body));
                                    }
                                    face.push(v as u32);
                                }
                                for k in 1..face.len() - 1 {
                                    mesh.indices.push([face[0], face[k], face[k + 1]]);
                                }
                            }
                        }
                    }
                    push_attributes(&mut attributes, &layouts, &el.props, &values, mesh.indices.len() - before);
                }
                mesh.attributes.extend(attributes);
            }
            _ => {
                for i in 0..count {
                    interrupt.every(i + 1).map_err(|e| body.locate(e.at_element(format!("{} {i}", excerpt(&el.name)))))?;
                    for p in &el.props {
                        let r = match p.kind {
                            Kind::Scalar(s) => body.skip(s, 1),
                            Kind::List { count, item } => body.value(count).and_then(list_len).and_then(|n| body.skip(item, n)),
                        };
                        r.map_err(|e| body.locate(e.at_element(format!("{} {i}", excerpt(&el.name)))))?;
                    }
                }
            }
        }
    }
    body.finish()?;
    if mesh.positions.len() as u64 != vertex_count {
        // Only possible for a vertex element of no properties, rejected by vertex_layout.
        return Err(SceneError::new("vertex count mismatch").at_element("vertex"));
    }
    mesh.validate().map_err(SceneError::new)?;
    Ok(mesh)
}

/// The first element of a PLY file as a table of scalars (a point cloud such as Mitsuba's
/// ellipsoids): its property names in order and each record's values as f32, row-major.
/// Later elements are not read (as Mitsuba's ellipsoid loader).
#[derive(Clone, Debug, PartialEq)]
pub struct PlyTable {
    pub element: String,
    pub names: Vec<String>,
    pub rows: usize,
    pub values: Vec<f32>,
}

/// Read the first element of the PLY file at `path` as a [`PlyTable`] (bounded read; a list
/// property is refused).
pub fn read_ply_table(path: &Path, interrupt: Interrupt) -> SceneResult<PlyTable> {
    let bytes = read_bounded(path, MAX_MESH_BYTES).map_err(|e| SceneError::io(path, e))?;
    parse_table(&bytes, interrupt).map_err(|e| e.in_file(path))
}

fn parse_table(bytes: &[u8], interrupt: Interrupt) -> SceneResult<PlyTable> {
    let header = parse_header(bytes)?;
    let data = &bytes[header.body..];
    let Some(el) = header.elements.first() else { return Err(SceneError::new("the header declares no element")) };
    if let Some(p) = el.props.iter().find(|p| matches!(p.kind, Kind::List { .. })) {
        return Err(SceneError::new(format!("property {} is a list; a point table holds scalars", excerpt(&p.name)))
            .at_element(format!("element {}", excerpt(&el.name))));
    }
    let mut ascii = Ascii { data, pos: 0, line: header.lines + 1, token_line: header.lines + 1 };
    let mut binary = Binary { data, pos: 0, big_endian: header.format == Format::BinaryBe };
    let body: &mut dyn Body = if header.format == Format::Ascii { &mut ascii } else { &mut binary };
    let min = if body.is_ascii() { 2 * el.props.len() } else { el.min_binary_size() };
    let n = el.props.len();
    let fits = usize::try_from(el.count).ok().and_then(|c| c.checked_mul(min.max(1))).is_some_and(|need| need <= body.remaining() + 1);
    if !fits {
        return Err(SceneError::new(format!(
            "the header declares {} {} records of at least {min} bytes each, but only {} bytes remain",
            el.count,
            excerpt(&el.name),
            body.remaining()
        ))
        .at_element(format!("element {}", excerpt(&el.name))));
    }
    let rows = el.count as usize;
    let mut values = Vec::with_capacity(rows * n);
    for i in 0..rows {
        interrupt.every(i + 1).map_err(|e| body.locate(e.at_element(format!("{} {i}", excerpt(&el.name)))))?;
        for p in &el.props {
            let Kind::Scalar(ty) = p.kind else { unreachable!("lists refused above") };
            let v = body.value(ty).map_err(|e| body.locate(e.at_element(format!("{} {i}", excerpt(&el.name)))))?;
            values.push(v as f32);
        }
    }
    Ok(PlyTable { element: el.name.clone(), names: el.props.iter().map(|p| p.name.clone()).collect(), rows, values })
}

/// Append one record's attribute values, `times` times (a face's triangles).
fn push_attributes(attributes: &mut [MeshAttribute], layouts: &[AttributeLayout], props: &[Property], values: &[f64], times: usize) {
    for (a, l) in attributes.iter_mut().zip(layouts) {
        for _ in 0..times {
            for &k in &l.props {
                let Kind::Scalar(ty) = props[k].kind else { continue };
                a.data.push(ty.attribute_value(values[k]));
            }
        }
    }
}

fn list_len(v: f64) -> Result<u64, SceneError> {
    if v >= 0.0 && v.fract() == 0.0 && v < u64::MAX as f64 {
        Ok(v as u64)
    } else {
        Err(SceneError::new(format!("a list length of {v}")))
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use std::path::PathBuf;

    /// The shared validation set's `rel`, or None (skipped visibly) in a plain clone.
    #[track_caller]
    pub(crate) fn shared(rel: &str) -> Option<PathBuf> {
        montelux_testdata::shared(rel)
    }

    /// Count of the element `name` in a PLY file's own header.
    fn header_count(bytes: &[u8], name: &str) -> u64 {
        let h = parse_header(bytes).unwrap();
        h.elements.iter().find(|e| e.name == name).unwrap().count
    }

    fn sample_mesh() -> TriangleMesh {
        TriangleMesh {
            positions: vec![Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), Vec3::new(1.0, 1.0, 0.5), Vec3::new(0.0, 1.0, -0.25), Vec3::new(0.5, 2.0, 1.0)],
            normals: Some(vec![Vec3::Z, Vec3::Z, Vec3::Y, Vec3::X, Vec3::new(0.0, 0.6, 0.8)]),
            uvs: Some(vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0), Vec2::new(0.0, 1.0), Vec2::new(0.5, 0.75)]),
            // a quad 0 1 2 3 and a triangle 3 2 4
            indices: vec![[0, 1, 2], [0, 2, 3], [3, 2, 4]],
            attributes: Vec::new(),
        }
    }

    const HEADER_PROPS: &str = "comment made by hand\nobj_info nothing\nelement vertex 5\nproperty float x\nproperty double y\nproperty float z\nproperty uchar red\nproperty float nx\nproperty float ny\nproperty float nz\nproperty list uchar int extra\nproperty float s\nproperty float t\nelement face 2\nproperty list uchar uint vertex_indices\nproperty short flags\nelement edge 1\nproperty int vertex1\nproperty list ushort float weights\nend_header\n";

    /// The sample mesh, quad kept as a quad, in the given format; the vertex records carry
    /// an unknown scalar and an unknown list, the faces an unknown scalar, and an unknown
    /// element follows.
    pub(crate) fn sample_ply(format: &str) -> Vec<u8> {
        let m = sample_mesh();
        let mut out = format!("ply\nformat {format} 1.0\n{HEADER_PROPS}").into_bytes();
        let faces: [&[u32]; 2] = [&[0, 1, 2, 3], &[3, 2, 4]];
        if format == "ascii" {
            for i in 0..5 {
                let (p, n, t) = (m.positions[i], m.normals.as_ref().unwrap()[i], m.uvs.as_ref().unwrap()[i]);
                out.extend(format!("{} {} {} 7 {} {} {} 2 10 -20 {} {}\n", p.x, p.y, p.z, n.x, n.y, n.z, t.x, t.y).bytes());
            }
            for f in faces {
                out.extend(format!("{} {} -3\n", f.len(), f.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(" ")).bytes());
            }
            out.extend(b"4 3 1.5 2.5 3.5\n");
            return out;
        }
        let be = format == "binary_big_endian";
        macro_rules! put {
            ($v:expr) => {
                if be {
                    out.extend_from_slice(&$v.to_be_bytes())
                } else {
                    out.extend_from_slice(&$v.to_le_bytes())
                }
            };
        }
        for i in 0..5 {
            let (p, n, t) = (m.positions[i], m.normals.as_ref().unwrap()[i], m.uvs.as_ref().unwrap()[i]);
            put!(p.x);
            put!(p.y as f64);
            put!(p.z);
            put!(7u8);
            put!(n.x);
            put!(n.y);
            put!(n.z);
            put!(2u8);
            put!(10i32);
            put!(-20i32);
            put!(t.x);
            put!(t.y);
        }
        for f in faces {
            put!(f.len() as u8);
            for &v in f {
                put!(v);
            }
            put!(-3i16);
        }
        put!(4i32);
        put!(3u16);
        put!(1.5f32);
        put!(2.5f32);
        put!(3.5f32);
        out
    }

    #[test]
    fn three_encodings_give_the_same_mesh() {
        let expect = sample_mesh();
        for format in ["ascii", "binary_little_endian", "binary_big_endian"] {
            let m = parse_ply(&sample_ply(format), Path::new("sample.ply")).unwrap_or_else(|e| panic!("{format}: {e}"));
            assert_eq!(m, expect, "{format}");
        }
    }

    #[test]
    fn crlf_header_and_type_aliases() {
        let text = "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty float32 x\r\nproperty int16 y\r\nproperty uint8 z\r\nproperty float64 texture_u\r\nproperty float64 texture_v\r\nelement face 1\r\nproperty list uint8 int32 vertex_index\r\nend_header\r\n0 0 0 0 0\r\n1 0 0 1 0\r\n0 1 0 0 1\r\n3 0 1 2\r\n";
        let m = parse_ply(text.as_bytes(), Path::new("a.ply")).unwrap();
        assert_eq!(m.triangle_count(), 1);
        assert_eq!(m.uvs.unwrap()[2], Vec2::new(0.0, 1.0));
        assert!(m.normals.is_none());
    }

    fn attr<'a>(m: &'a TriangleMesh, name: &str) -> &'a MeshAttribute {
        m.attribute(name).unwrap_or_else(|| panic!("no attribute {name}: {:?}", m.attributes.iter().map(|a| &a.name).collect::<Vec<_>>()))
    }

    /// Mitsuba 3.9.1's grouping and conversion of extra properties, on the same files
    /// (values and names as `mi.traverse` of the loaded ply shows them).
    #[test]
    fn scene_ply_attributes_grouped_as_mitsuba() {
        let text = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
            property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\nproperty float temp_x\n\
            property short foo_0\nproperty float bar_r\nproperty float bar_g\nproperty float bar_b\n\
            element face 1\nproperty list uchar int vertex_indices\nproperty uchar r\nproperty uchar g\nproperty uchar b\nproperty float w_1\nend_header\n\
            0 0 0 255 128 0 64 0.5 7 0.1 0.2 0.3\n1 0 0 0 255 10 255 1.5 -7 0.4 0.5 0.6\n0 1 0 30 60 90 128 2.5 100 0.7 0.8 0.9\n3 0 1 2 200 100 50 3.25\n";
        let m = parse_ply(text.as_bytes(), Path::new("t.ply")).unwrap();
        let names: Vec<&str> = m.attributes.iter().map(|a| a.name.as_str()).collect();
        assert_eq!(names, ["vertex_color", "vertex_temp", "vertex_foo", "vertex_bar_color", "face_color", "face_w"]);
        let c = attr(&m, "vertex_color");
        assert_eq!((c.per_face, c.channels), (false, 4));
        assert_eq!(c.data, [255.0, 128.0, 0.0, 64.0, 0.0, 255.0, 10.0, 255.0, 30.0, 60.0, 90.0, 128.0]);
        assert_eq!(attr(&m, "vertex_temp").data, [0.5, 1.5, 2.5]);
        let foo = &attr(&m, "vertex_foo").data; // short: v/32767, then sRGB → linear
        for (v, e) in foo.iter().zip([1.65348e-05f32, -1.65348e-05, 0.000236211]) {
            assert!((v - e).abs() <= 1e-5 * e.abs(), "{foo:?}");
        }
        assert_eq!(attr(&m, "vertex_bar_color").data, [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]);
        let fc = attr(&m, "face_color");
        assert_eq!((fc.per_face, fc.channels, fc.data.as_slice()), (true, 3, [200.0, 100.0, 50.0].as_slice()));
        assert_eq!(attr(&m, "face_w").data, [3.25]);

        let text = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
            property uchar a_0\nproperty char b_0\nproperty ushort c_0\nproperty int d_0\nproperty uint e_0\nproperty double f_0\n\
            property uchar g_x\nproperty uchar g_y\nproperty uchar g_z\nproperty uchar h_x\nproperty uchar h_y\n\
            element face 1\nproperty list uchar int vertex_indices\nend_header\n\
            0 0 0 255 127 65535 5 6 0.25 10 20 30 1 2\n1 0 0 128 -128 1000 -5 7 0.5 40 50 60 3 4\n0 1 0 1 0 0 100000 8 0.75 70 80 90 5 6\n3 0 1 2\n";
        let m = parse_ply(text.as_bytes(), Path::new("t2.ply")).unwrap();
        let mut names: Vec<&str> = m.attributes.iter().map(|a| a.name.as_str()).collect();
        names.sort();
        // vertex_h has 2 fields: dropped, as Mitsuba does
        assert_eq!(names, ["vertex_a", "vertex_b", "vertex_c", "vertex_d", "vertex_e", "vertex_f", "vertex_g"]);
        let expect: [(&str, [f32; 3]); 6] = [
            ("vertex_a", [255.0, 128.0, 1.0]),
            ("vertex_b", [1.0, -0.0780088, 0.0]),
            ("vertex_c", [1.0, 0.00118104, 0.0]),
            ("vertex_d", [1.80209e-10, -1.80209e-10, 3.60419e-06]),
            ("vertex_e", [1.08126e-10, 1.26147e-10, 1.44168e-10]),
            ("vertex_f", [0.25, 0.5, 0.75]),
        ];
        for (name, e) in expect {
            let d = &attr(&m, name).data;
            for (v, e) in d.iter().zip(e) {
                assert!((v - e).abs() <= 2e-5 * e.abs(), "{name}: {d:?}");
            }
        }
        assert_eq!(attr(&m, "vertex_g").data, [10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0]);
    }

    #[test]
    fn scene_ply_attribute_runs_and_polygons() {
        let props = |names: &[&str]| names.iter().map(|n| Property { name: n.to_string(), kind: Kind::Scalar(Scalar::F32) }).collect::<Vec<_>>();
        let groups = |names: &[&str]| {
            let p = props(names);
            attribute_layouts("vertex_", &p, &vec![false; p.len()]).into_iter().map(|a| (a.name, a.props)).collect::<Vec<_>>()
        };
        // a run is broken by another prefix, may be interrupted by reserved names
        assert_eq!(groups(&["n_x", "n_y", "n_z", "k_1", "k_2", "k_3"]), [("vertex_n".to_string(), vec![0, 1, 2]), ("vertex_k".to_string(), vec![3, 4, 5])]);
        assert_eq!(groups(&["q_r", "q_g", "q_b", "single"]), [("vertex_q_color".to_string(), vec![0, 1, 2])]);
        // a sequence that starts wrong or has 2 or 4 members is dropped
        assert!(groups(&["m_y", "m_z"]).is_empty());
        assert!(groups(&["m_x", "m_y"]).is_empty());
        assert!(groups(&["m_0", "m_1", "m_2", "m_3"]).is_empty());
        // a broken sequence drops its prefix's properties, (Mitsuba's loop) the next one, and
        // leaves the count of the following run one ahead, which drops it too (Mitsuba: [])
        assert!(groups(&["m_x", "m_z", "m_w", "skipped_x", "t_x"]).is_empty());
        // a prefix seen before is dropped the same way
        assert_eq!(
            groups(&["s_x", "o_x", "s_y", "after_x", "z_0"]),
            [("vertex_s".to_string(), vec![0]), ("vertex_o".to_string(), vec![1]), ("vertex_z".to_string(), vec![4])]
        );

        // a quad's face attribute repeats over its two triangles; uv / normals are not attributes
        let text = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nproperty float s\nproperty float t\nproperty float nx\nproperty float ny\nproperty float nz\nproperty float k_0\n\
            element face 2\nproperty list uchar int vertex_indices\nproperty float id_0\nend_header\n\
            0 0 0 0 0 0 0 1 10\n1 0 0 1 0 0 0 1 11\n1 1 0 1 1 0 0 1 12\n0 1 0 0 1 0 0 1 13\n4 0 1 2 3 7\n3 0 2 3 8\n";
        let m = parse_ply(text.as_bytes(), Path::new("q.ply")).unwrap();
        assert_eq!(m.indices.len(), 3);
        assert_eq!(m.attributes.len(), 2);
        assert_eq!(attr(&m, "vertex_k").data, [10.0, 11.0, 12.0, 13.0]);
        assert_eq!(attr(&m, "face_id").data, [7.0, 7.0, 8.0]);
        m.validate().unwrap();
    }

    /// The mesh_attributes test mesh: its three attributes, with the values stored in the file
    /// (read back here from the binary records: vertex = 11 floats, face = u8 + 3 i32 + 4 floats).
    #[test]
    fn scene_ply_mesh_attributes_test_mesh() {
        let Some(path) = shared("mitsuba-tests/tests/scenes/mesh_attributes/meshes/sphere_attribute.ply") else { return };
        let bytes = std::fs::read(&path).unwrap();
        let m = read_ply(&path).unwrap();
        assert_eq!((m.vertex_count(), m.triangle_count()), (1192, 528));
        let names: Vec<(&str, bool, usize, usize)> = m.attributes.iter().map(|a| (a.name.as_str(), a.per_face, a.channels, a.data.len())).collect();
        assert_eq!(names, [("vertex_color", false, 3, 3 * 1192), ("face_color", true, 3, 3 * 528), ("face_weight", true, 1, 528)]);
        let body = bytes.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
        let f32_at = |o: usize| f32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
        for v in [0usize, 1, 517, 1191] {
            let rec = body + v * 44;
            assert_eq!(attr(&m, "vertex_color").get(v), [f32_at(rec + 32), f32_at(rec + 36), f32_at(rec + 40)], "vertex {v}");
        }
        let faces = body + 1192 * 44;
        for f in [0usize, 14, 272, 527] {
            let rec = faces + f * 29;
            assert_eq!(bytes[rec], 3);
            assert_eq!(attr(&m, "face_color").get(f), [f32_at(rec + 13), f32_at(rec + 17), f32_at(rec + 21)], "face {f}");
            assert_eq!(attr(&m, "face_weight").get(f), [f32_at(rec + 25)], "face {f}");
        }
    }

    #[test]
    fn polygon_is_a_fan() {
        let text = "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n2 1 0\n1 2 0\n0 2 0\n-1 1 0\n6 0 1 2 3 4 5\n";
        let m = parse_ply(text.as_bytes(), Path::new("hex.ply")).unwrap();
        assert_eq!(m.indices, vec![[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 5]]);
    }

    #[test]
    fn real_files_load() {
        for (rel, normals, uvs) in [
            ("mitsuba-tests/tests/ply/rectangle_normals_uv.ply", true, true),
            ("mitsuba-tests/common/meshes/sphere.ply", false, false),
            ("mitsuba-tests/tests/scenes/mesh_attributes/meshes/sphere_attribute.ply", true, true),
        ] {
            let Some(path) = shared(rel) else { continue };
            let bytes = std::fs::read(&path).unwrap();
            let m = read_ply(&path).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(m.vertex_count() as u64, header_count(&bytes, "vertex"), "{rel}");
            assert!(m.triangle_count() as u64 >= header_count(&bytes, "face"), "{rel}");
            assert_eq!(m.normals.is_some(), normals, "{rel}");
            assert_eq!(m.uvs.is_some(), uvs, "{rel}");
        }
        if let Some(path) = shared("mitsuba-tests/tests/ply/rectangle_normals_uv.ply") {
            let m = read_ply(&path).unwrap();
            assert_eq!(m.triangle_count(), 2);
            assert_eq!(m.positions[1], Vec3::new(-2.85, 0.0, 0.599999));
            assert_eq!(m.normals.as_ref().unwrap()[3], Vec3::Y);
            assert_eq!(m.uvs.as_ref().unwrap()[0], Vec2::new(0.950589, 0.988416));
        }
        if let Some(path) = shared("mitsuba-tests/common/meshes/sphere.ply") {
            let m = read_ply(&path).unwrap();
            assert_eq!((m.vertex_count(), m.triangle_count()), (422, 840));
        }
    }

    fn err(bytes: &[u8]) -> String {
        match parse_ply(bytes, Path::new("bad.ply")) {
            Ok(_) => panic!("accepted malformed PLY {:?}", String::from_utf8_lossy(&bytes[..bytes.len().min(300)])),
            Err(e) => {
                let s = e.to_string();
                assert!(s.starts_with("bad.ply"), "{s}");
                s
            }
        }
    }

    #[test]
    fn malformed_files_are_errors() {
        let good = sample_ply("ascii");
        let good_s = String::from_utf8(good.clone()).unwrap();
        // unknown format, missing end_header, not a PLY, unknown type
        assert!(err(good_s.replace("format ascii", "format utf16").as_bytes()).contains("unknown PLY format"));
        assert!(err(b"ply\nformat ascii 1.0\nelement vertex 3\n").contains("end_header"));
        assert!(err(b"PNG\x89 junk").contains("not a PLY"));
        assert!(err(good_s.replace("property float z", "property quad z").as_bytes()).contains(":8:"));
        // header lies: more vertices than present (ascii and binary), too few
        assert!(err(good_s.replace("element vertex 5", "element vertex 6").as_bytes()).contains("bad.ply"));
        assert!(err(good_s.replace("element vertex 5", "element vertex 4").as_bytes()).contains("bad.ply"));
        let mut lying = sample_ply("binary_little_endian");
        let at = lying.windows(16).position(|w| w == b"element vertex 5").unwrap();
        lying.splice(at..at + 16, b"element vertex 999999999".iter().copied());
        let e = err(&lying);
        assert!(e.contains("999999999 \"vertex\" records") && e.contains("bytes remain"), "{e}");
        let mut lying = sample_ply("binary_little_endian");
        lying.splice(at..at + 16, b"element vertex 6".iter().copied());
        err(&lying);
        // truncated binary body, at every length
        let full = sample_ply("binary_big_endian");
        let body = full.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
        for len in body..full.len() {
            err(&full[..len]);
        }
        // truncated ascii
        for len in (body..good.len() - 5).step_by(3) {
            err(&good[..len]);
        }
        // NaN and inf vertices
        let nan = good_s.replacen("\n0 0 0 7", "\nnan 0 0 7", 1);
        assert!(err(nan.as_bytes()).contains("vertex 0"));
        assert!(err(good_s.replacen("\n0 0 0 7", "\n0 inf 0 7", 1).as_bytes()).contains("non-finite"));
        // index out of range, with the line
        let e = err(good_s.replace("3 3 2 4 -3", "3 3 2 5 -3").as_bytes());
        assert!(e.contains(":29:") && e.contains("face 1") && e.contains("out of range"), "{e}");
        // negative / fractional index, a 2-vertex face
        err(good_s.replace("3 3 2 4 -3", "3 3 -2 4 -3").as_bytes());
        err(good_s.replace("3 3 2 4 -3", "3 3 2.5 4 -3").as_bytes());
        assert!(err(good_s.replace("3 3 2 4 -3", "2 3 2 -3").as_bytes()).contains("at least 3"));
        // no x, half normals
        err(good_s.replace("property float x\n", "property float w\n").as_bytes());
        err(good_s.replace("property float nz\n", "property float q\n").as_bytes());
        // float list count
        assert!(err(good_s.replace("list uchar uint vertex_indices", "list float uint vertex_indices").as_bytes()).contains("integer"));
    }

    /// A tiny xorshift for the mutation loops (no dependency).
    pub(crate) struct Rng(pub u64);
    impl Rng {
        pub fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }
        pub fn below(&mut self, n: usize) -> usize {
            (self.next() % n.max(1) as u64) as usize
        }
    }

    /// Mutate `seed` by byte flips, insertions, deletions, splices of interesting values.
    pub(crate) fn mutate(rng: &mut Rng, seed: &[u8]) -> Vec<u8> {
        let mut d = seed.to_vec();
        for _ in 0..1 + rng.below(8) {
            let at = rng.below(d.len() + 1);
            match rng.below(7) {
                0 if at < d.len() => d[at] ^= 1 << rng.below(8),
                1 if at < d.len() => d[at] = rng.next() as u8,
                2 => d.insert(at, rng.next() as u8),
                3 if at < d.len() => {
                    let n = rng.below(16).min(d.len() - at);
                    d.drain(at..at + n);
                }
                4 => {
                    let words: [&[u8]; 10] = [b"0", b"-1", b"4294967295", b"nan", b"1e39", b"255", b"\xff\xff\xff\xff", b"\x00\x00\x00\x80", b"\n", b" "];
                    let w = words[rng.below(words.len())];
                    d.splice(at..at, w.iter().copied());
                }
                5 => d.truncate(at),
                _ if at + 4 <= d.len() => {
                    let v = [0u32, 1, 2, 3, 0x7fff_ffff, 0xffff_ffff, 0x0000_ffff][rng.below(7)];
                    d[at..at + 4].copy_from_slice(&v.to_le_bytes());
                }
                _ => {}
            }
        }
        d
    }

    pub(crate) fn ply_seeds() -> Vec<Vec<u8>> {
        let mut seeds = vec![sample_ply("ascii"), sample_ply("binary_little_endian"), sample_ply("binary_big_endian")];
        for rel in ["mitsuba-tests/tests/ply/rectangle_normals_uv.ply", "mitsuba-tests/common/meshes/sphere.ply"] {
            let p = montelux_testdata::shared_root().join(rel);
            if let Ok(b) = std::fs::read(p) {
                seeds.push(b);
            }
        }
        seeds
    }

    fn mutation_loop(iterations: usize, seed: u64) {
        let seeds = ply_seeds();
        let mut rng = Rng(seed);
        let (mut ok, mut bad) = (0usize, 0usize);
        for _ in 0..iterations {
            let s = &seeds[rng.below(seeds.len())];
            let m = mutate(&mut rng, s);
            match parse_ply(&m, Path::new("fuzz.ply")) {
                Ok(mesh) => {
                    mesh.validate().unwrap();
                    ok += 1
                }
                Err(_) => bad += 1,
            }
        }
        eprintln!("ply mutation loop: {iterations} inputs, {ok} accepted, {bad} rejected");
    }

    #[test]
    fn mutated_files_never_panic() {
        mutation_loop(3_000, 0x9e37_79b9_7f4a_7c15);
    }

    #[test]
    #[ignore = "long fuzz-style run: cargo test --release -p montelux ply::tests::long_mutation -- --ignored"]
    fn long_mutation_loop() {
        mutation_loop(2_000_000, 0x1234_5678_9abc_def1);
    }
}
