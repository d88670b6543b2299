//! Mitsuba's tensor file (`TensorFile`, `mi.tensor_io`; RGL's `.bsdf` measured materials):
//! named n-dimensional arrays in one little-endian file,
//!
//! | bytes | content |
//! |---|---|
//! | 12 | `tensor_file\0` |
//! | 2 | version: major, minor (1, 0; Mitsuba refuses a minor ≠ 0) |
//! | 4 | u32 number of fields |
//! | per field | u16 name length, the name (UTF-8), u16 rank, u8 dtype, u64 byte offset of the data, rank × u64 shape |
//!
//! and each field's data, C order (last index fastest), at its offset. dtypes (Mitsuba's
//! struct types): 1 u8, 2 i8, 3 u16, 4 i16, 5 u32, 6 i32, 7 u64, 8 i64, 9 f16, 10 f32,
//! 11 f64. A later field of the same name replaces an earlier one (as Mitsuba's map does).
//!
//! Hostile input: the file is read within a size bound; every count (fields, name length,
//! rank) is checked against the bytes left before anything is allocated for it, the shape's
//! product and byte size are computed with overflow checks, and a field's data range is
//! checked against the file when it is read. Errors name the file and the field.

use std::path::Path;

use super::bounded::read_bounded;
use super::excerpt::excerpt;

/// Largest tensor file (RGL's spectral measurements are a few hundred MB at most).
pub const MAX_TENSOR_BYTES: u64 = 2 << 30;

/// Element type of a field (Mitsuba's numbering).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DType {
    U8,
    I8,
    U16,
    I16,
    U32,
    I32,
    U64,
    I64,
    F16,
    F32,
    F64,
}

impl DType {
    fn from_code(c: u8) -> Option<DType> {
        use DType::*;
        Some(match c {
            1 => U8,
            2 => I8,
            3 => U16,
            4 => I16,
            5 => U32,
            6 => I32,
            7 => U64,
            8 => I64,
            9 => F16,
            10 => F32,
            11 => F64,
            _ => return None,
        })
    }

    /// Bytes per element.
    pub fn size(self) -> u64 {
        use DType::*;
        match self {
            U8 | I8 => 1,
            U16 | I16 | F16 => 2,
            U32 | I32 | F32 => 4,
            U64 | I64 | F64 => 8,
        }
    }

    pub fn name(self) -> &'static str {
        use DType::*;
        match self {
            U8 => "uint8",
            I8 => "int8",
            U16 => "uint16",
            I16 => "int16",
            U32 => "uint32",
            I32 => "int32",
            U64 => "uint64",
            I64 => "int64",
            F16 => "float16",
            F32 => "float32",
            F64 => "float64",
        }
    }
}

/// One field's header.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Field {
    pub name: String,
    pub dtype: DType,
    pub offset: u64,
    pub shape: Vec<u64>,
    /// Product of the shape (checked).
    pub len: u64,
}

/// A parsed tensor file: its bytes and the fields' headers.
#[derive(Debug)]
pub struct TensorFile {
    /// How errors name the file.
    pub label: String,
    bytes: Vec<u8>,
    fields: Vec<Field>,
}

/// A cursor over the header that refuses to read past the end.
struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn left(&self) -> usize {
        self.bytes.len() - self.pos
    }
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        if n > self.left() {
            return Err(format!("truncated: {what} needs {n} bytes at offset {}, {} left", self.pos, self.left()));
        }
        let s = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    fn u8(&mut self, what: &str) -> Result<u8, String> {
        Ok(self.take(1, what)?[0])
    }
    fn u16(&mut self, what: &str) -> Result<u16, String> {
        let b = self.take(2, what)?;
        Ok(u16::from_le_bytes([b[0], b[1]]))
    }
    fn u32(&mut self, what: &str) -> Result<u32, String> {
        let b = self.take(4, what)?;
        Ok(u32::from_le_bytes(b.try_into().expect("4 bytes")))
    }
    fn u64(&mut self, what: &str) -> Result<u64, String> {
        let b = self.take(8, what)?;
        Ok(u64::from_le_bytes(b.try_into().expect("8 bytes")))
    }
}

/// Smallest header of one field: name length, rank, dtype, offset (empty name, rank 0).
const MIN_FIELD_HEADER: usize = 2 + 2 + 1 + 8;

impl TensorFile {
    /// Read and parse the file at `path` (bounded read).
    pub fn read(path: &Path) -> Result<TensorFile, String> {
        let label = path.display().to_string();
        let bytes = read_bounded(path, MAX_TENSOR_BYTES).map_err(|e| format!("{label}: cannot read: {e}"))?;
        TensorFile::parse(label, bytes)
    }

    /// Parse a tensor file's bytes; `label` names it in errors.
    pub fn parse(label: String, bytes: Vec<u8>) -> Result<TensorFile, String> {
        let fail = |m: String| format!("{label}: invalid tensor file: {m}");
        if bytes.len() < 12 + 2 + 4 {
            return Err(fail(format!("too small ({} bytes), truncated?", bytes.len())));
        }
        let mut r = Reader { bytes: &bytes, pos: 0 };
        if r.take(12, "header").map_err(&fail)? != b"tensor_file\0" {
            return Err(fail("invalid header (not \"tensor_file\")".into()));
        }
        let (major, minor) = (r.u8("version").map_err(&fail)?, r.u8("version").map_err(&fail)?);
        if minor != 0 {
            return Err(fail(format!("unknown file version {major}.{minor}")));
        }
        let n_fields = r.u32("field count").map_err(&fail)? as usize;
        if n_fields > r.left() / MIN_FIELD_HEADER {
            return Err(fail(format!("{n_fields} fields cannot fit in the {} bytes left (truncated?)", r.left())));
        }
        let mut fields: Vec<Field> = Vec::with_capacity(n_fields);
        for i in 0..n_fields {
            let at = |m: String| fail(format!("field #{i}: {m}"));
            let name_len = r.u16("name length").map_err(at)? as usize;
            let name = String::from_utf8_lossy(r.take(name_len, "name").map_err(at)?).into_owned();
            let at = |m: String| fail(format!("field {}: {m}", excerpt(&name)));
            let rank = r.u16("rank").map_err(at)? as usize;
            let code = r.u8("dtype").map_err(at)?;
            let dtype = DType::from_code(code).ok_or_else(|| at(format!("unknown type {code}")))?;
            let offset = r.u64("offset").map_err(at)?;
            if rank > r.left() / 8 {
                return Err(at(format!("rank {rank} needs {} bytes of shape, {} left (truncated?)", rank * 8, r.left())));
            }
            let mut shape = Vec::with_capacity(rank);
            let mut len = 1u64;
            for _ in 0..rank {
                let s = r.u64("shape").map_err(at)?;
                len = len.checked_mul(s).ok_or_else(|| at("shape product overflows".into()))?;
                shape.push(s);
            }
            let end = len.checked_mul(dtype.size()).and_then(|n| n.checked_add(offset));
            match end {
                Some(e) if e <= bytes.len() as u64 => {}
                _ => {
                    return Err(at(format!(
                        "{shape:?} {} elements at offset {offset} do not fit in the file ({} bytes; truncated?)",
                        dtype.name(),
                        bytes.len()
                    )))
                }
            }
            let field = Field { name, dtype, offset, shape, len };
            match fields.iter_mut().find(|f| f.name == field.name) {
                Some(old) => *old = field,
                None => fields.push(field),
            }
        }
        Ok(TensorFile { label, bytes, fields })
    }

    /// Every field, in file order.
    pub fn fields(&self) -> &[Field] {
        &self.fields
    }

    pub fn has_field(&self, name: &str) -> bool {
        self.fields.iter().any(|f| f.name == name)
    }

    /// The field `name`, or an error naming the file.
    pub fn field(&self, name: &str) -> Result<&Field, String> {
        self.fields.iter().find(|f| f.name == name).ok_or_else(|| format!("{}: tensor file has no field \"{name}\"", self.label))
    }

    /// The raw bytes of a field (in bounds: checked at parse time).
    pub fn bytes(&self, f: &Field) -> &[u8] {
        let start = f.offset as usize;
        &self.bytes[start..start + (f.len * f.dtype.size()) as usize]
    }

    /// A float32 field's values, or an error naming the file and field.
    pub fn f32s(&self, name: &str) -> Result<Vec<f32>, String> {
        let f = self.field(name)?;
        if f.dtype != DType::F32 {
            return Err(format!("{}: field \"{name}\" is {}, expected float32", self.label, f.dtype.name()));
        }
        Ok(self.bytes(f).chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().expect("4 bytes"))).collect())
    }

    /// The bytes of a uint8 field, or an error naming the file and field.
    pub fn u8s(&self, name: &str) -> Result<&[u8], String> {
        let f = self.field(name)?;
        if f.dtype != DType::U8 {
            return Err(format!("{}: field \"{name}\" is {}, expected uint8", self.label, f.dtype.name()));
        }
        Ok(self.bytes(f))
    }
}

/// The bytes of a tensor file holding `fields` (name, dtype, shape, little-endian data), data
/// aligned to 8 bytes as `mi.tensor_io.write` does (for tests and tools).
pub fn write_tensor_file(fields: &[(&str, DType, &[u64], &[u8])]) -> Vec<u8> {
    let mut header = Vec::new();
    header.extend_from_slice(b"tensor_file\0");
    header.extend_from_slice(&[1, 0]);
    header.extend_from_slice(&(fields.len() as u32).to_le_bytes());
    let header_len: usize = header.len() + fields.iter().map(|(n, _, s, _)| 2 + n.len() + 2 + 1 + 8 + 8 * s.len()).sum::<usize>();
    let align = |x: usize| x.div_ceil(8) * 8;
    let mut offset = align(header_len);
    let mut body = Vec::new();
    for (name, dtype, shape, data) in fields {
        header.extend_from_slice(&(name.len() as u16).to_le_bytes());
        header.extend_from_slice(name.as_bytes());
        header.extend_from_slice(&(shape.len() as u16).to_le_bytes());
        header.push(*dtype as u8 + 1);
        header.extend_from_slice(&(offset as u64).to_le_bytes());
        for s in *shape {
            header.extend_from_slice(&s.to_le_bytes());
        }
        body.extend_from_slice(data);
        let padded = align(data.len());
        body.resize(body.len() + padded - data.len(), 0);
        offset += padded;
    }
    header.resize(align(header.len()), 0);
    header.extend_from_slice(&body);
    header
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f32_bytes(v: &[f32]) -> Vec<u8> {
        v.iter().flat_map(|x| x.to_le_bytes()).collect()
    }

    fn sample() -> Vec<u8> {
        let a = f32_bytes(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        write_tensor_file(&[("a", DType::F32, &[2, 3], &a), ("description", DType::U8, &[5], b"hello"), ("empty", DType::F64, &[0], &[])])
    }

    #[test]
    fn tensor_file_round_trip() {
        let t = TensorFile::parse("t.bsdf".into(), sample()).unwrap();
        assert_eq!(t.fields().len(), 3);
        let a = t.field("a").unwrap();
        assert_eq!((a.dtype, a.shape.clone(), a.len), (DType::F32, vec![2, 3], 6));
        assert_eq!(a.offset % 8, 0);
        assert_eq!(t.f32s("a").unwrap(), [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        assert_eq!(t.u8s("description").unwrap(), b"hello");
        assert!(t.f32s("empty").unwrap_err().contains("float64"));
        assert!(t.u8s("a").unwrap_err().contains("expected uint8"));
        let e = t.field("vndf").unwrap_err();
        assert!(e.contains("t.bsdf") && e.contains("vndf"), "{e}");
    }

    #[test]
    fn tensor_file_hostile_inputs_refused() {
        let good = sample();
        let parse = |b: Vec<u8>| TensorFile::parse("bad.bsdf".into(), b).map(|_| ()).unwrap_err();
        // every truncation is refused, none panics
        for n in 0..good.len() {
            let e = parse(good[..n].to_vec());
            assert!(e.starts_with("bad.bsdf: invalid tensor file"), "{n}: {e}");
        }
        let mut b = good.clone();
        b[0] = b'T';
        assert!(parse(b).contains("invalid header"));
        let mut b = good.clone();
        b[13] = 1;
        assert!(parse(b).contains("version"));
        // a huge field count, rank, shape and offset: refused before allocating
        let mut b = good.clone();
        b[14..18].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(parse(b).contains("cannot fit"));
        // field "a": name length at 18, name at 20, rank at 21, dtype 23, offset 24, shape 32
        let mut b = good.clone();
        b[21..23].copy_from_slice(&u16::MAX.to_le_bytes());
        let e = parse(b);
        assert!(e.contains("field \"a\"") && e.contains("rank 65535"), "{e}");
        let mut b = good.clone();
        b[23] = 12;
        assert!(parse(b).contains("unknown type 12"));
        let mut b = good.clone();
        b[32..40].copy_from_slice(&(1u64 << 62).to_le_bytes());
        b[40..48].copy_from_slice(&(1u64 << 62).to_le_bytes());
        assert!(parse(b).contains("overflows"));
        let mut b = good.clone();
        b[32..40].copy_from_slice(&(1u64 << 40).to_le_bytes());
        let e = parse(b);
        assert!(e.contains("do not fit") && e.contains("field \"a\""), "{e}");
        let mut b = good.clone();
        b[24..32].copy_from_slice(&u64::MAX.to_le_bytes());
        assert!(parse(b).contains("do not fit"));
        let mut b = good;
        b[18..20].copy_from_slice(&u16::MAX.to_le_bytes());
        assert!(parse(b).contains("truncated"));
    }

    #[test]
    fn tensor_file_read_refuses_non_files() {
        let e = TensorFile::read(Path::new("/nonexistent/x.bsdf")).unwrap_err();
        assert!(e.contains("/nonexistent/x.bsdf") && e.contains("cannot read"), "{e}");
        assert!(TensorFile::read(Path::new("/dev/zero")).unwrap_err().contains("/dev/zero"));
    }
}
