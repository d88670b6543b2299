//! Mitsuba's `.serialized` mesh files: several zlib-compressed triangle meshes in one file.
//!
//! Layout (little endian). Each mesh: `u16` format id `0x041C`, `u16` version (3 or 4), then
//! a zlib stream holding
//!
//! | field | type |
//! |---|---|
//! | flags: 0x0001 vertex normals, 0x0002 uvs, 0x0008 colours, 0x0010 face-normals hint, 0x1000 single, 0x2000 double precision | `u32` |
//! | mesh name, null-terminated UTF-8 (version 4 only) | bytes |
//! | vertex count V, triangle count T | `u64`, `u64` |
//! | positions, [normals], [uvs], [colours] | 3V, 3V, 2V, 3V floats (f32 or f64) |
//! | indices | 3T × `u32` (`u64` when V > 2³²) |
//!
//! After the last mesh: the file offset of each mesh (`u64`; `u32` in version 3), then the
//! mesh count (`u32`). Colours are skipped; the face-normals hint is the scene's business.
//!
//! Allocation is bounded by the data present, not by what a header claims: only a regular
//! file of at most `input::bounded::MAX_MESH_BYTES` is read; the size the mesh header
//! declares (V, T and the flags give it exactly) may be at most [`MAX_INFLATION`] times
//! the compressed stream holding it (mesh data deflates about 1.2–5:1; a "zlib bomb" of
//! zeros 1000:1), checked before inflating; the payload is inflated into a buffer of
//! exactly that size, never beyond it — a stream holding more than its header declares is
//! an error — and its length is checked before anything is decoded.

use std::io::Read;
use std::path::Path;

use flate2::read::ZlibDecoder;
use flate2::write::ZlibEncoder;
use flate2::Compression;
use glam::{Vec2, Vec3};

use crate::geometry::mesh::TriangleMesh;
use crate::input::bounded::MAX_MESH_BYTES;
use crate::input::{excerpt, read_bounded};
use crate::scene::error::{SceneError, SceneResult};
use crate::scene::load_options::Interrupt;

/// Most bytes a mesh's stream may inflate to per compressed byte (plus [`INFLATION_SLACK`]).
pub const MAX_INFLATION: u64 = 64;
/// Inflated bytes allowed on top of [`MAX_INFLATION`] × the compressed size (small meshes).
const INFLATION_SLACK: u64 = 1 << 20;
/// Bytes inflated between two polls of the interrupt check.
const CHUNK: u64 = 4 << 20;

const FORMAT_ID: u16 = 0x041C;
const HAS_NORMALS: u32 = 0x0001;
const HAS_UVS: u32 = 0x0002;
const HAS_COLORS: u32 = 0x0008;
const SINGLE: u32 = 0x1000;
const DOUBLE: u32 = 0x2000;

/// Read mesh `shape_index` (from 0) of a `.serialized` file.
pub fn read_serialized(path: &Path, shape_index: usize) -> SceneResult<TriangleMesh> {
    read_serialized_with(path, shape_index, Interrupt::NEVER)
}

/// [`read_serialized`], polling `interrupt` between inflated chunks.
pub fn read_serialized_with(path: &Path, shape_index: usize, interrupt: Interrupt) -> SceneResult<TriangleMesh> {
    let bytes = read_bounded(path, MAX_MESH_BYTES).map_err(|e| SceneError::io(path, e))?;
    parse(&bytes, shape_index, interrupt).map_err(|e| e.in_file(path))
}

/// Parse mesh `shape_index` of `.serialized` bytes; `name` only labels errors.
pub fn parse_serialized(bytes: &[u8], shape_index: usize, name: &Path) -> SceneResult<TriangleMesh> {
    parse(bytes, shape_index, Interrupt::NEVER).map_err(|e| e.in_file(name))
}

/// Write `meshes` as a version-4, single-precision `.serialized` file.
pub fn write_serialized(meshes: &[TriangleMesh]) -> Vec<u8> {
    encode(meshes, 4, false)
}

fn u16_at(b: &[u8], at: usize) -> Option<u16> {
    b.get(at..at.checked_add(2)?).map(|s| u16::from_le_bytes([s[0], s[1]]))
}
fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    b.get(at..at.checked_add(4)?).map(|s| u32::from_le_bytes(s.try_into().unwrap_or([0; 4])))
}
fn u64_at(b: &[u8], at: usize) -> Option<u64> {
    b.get(at..at.checked_add(8)?).map(|s| u64::from_le_bytes(s.try_into().unwrap_or([0; 8])))
}

fn parse(bytes: &[u8], shape_index: usize, interrupt: Interrupt) -> SceneResult<TriangleMesh> {
    if (4..8).contains(&bytes.len()) && u32_at(bytes, bytes.len() - 4) == Some(0) {
        return Err(SceneError::new("the file holds no meshes (its mesh count is 0)"));
    }
    let (Some(id), Some(version)) = (u16_at(bytes, 0), u16_at(bytes, 2)) else {
        return Err(SceneError::new(format!("{} bytes: too short for a .serialized file", bytes.len())));
    };
    if id != FORMAT_ID {
        return Err(SceneError::new(format!("not a .serialized file (format id {id:#06x}, expected 0x041c)")));
    }
    if version != 3 && version != 4 {
        return Err(SceneError::new(format!("unsupported .serialized version {version} (3 and 4 are known)")));
    }
    // The table of offsets at the end.
    let count_at = bytes.len().checked_sub(4).filter(|&c| c >= 4).ok_or_else(|| SceneError::new("truncated: no mesh table"))?;
    let count = u32_at(bytes, count_at).unwrap_or(0) as usize;
    if count == 0 {
        return Err(SceneError::new("the file holds no meshes (its mesh count is 0)"));
    }
    if shape_index >= count {
        return Err(SceneError::new(format!("shape_index {shape_index} is out of range: the file holds {count} meshes (0..{})", count - 1)));
    }
    let entry = if version == 4 { 8 } else { 4 };
    let table = count
        .checked_mul(entry)
        .and_then(|t| count_at.checked_sub(t))
        .ok_or_else(|| SceneError::new(format!("the mesh table claims {count} meshes but the file has only {} bytes", bytes.len())))?;
    let offset_of = |i: usize| -> u64 {
        let at = table + i * entry;
        if version == 4 {
            u64_at(bytes, at).unwrap_or(u64::MAX)
        } else {
            u32_at(bytes, at).map_or(u64::MAX, u64::from)
        }
    };
    let start = offset_of(shape_index);
    let mesh_err = |msg: String| SceneError::new(msg).at_element(format!("mesh {shape_index}"));
    if start >= table as u64 || start + 4 > table as u64 {
        return Err(mesh_err(format!("its offset {start} lies outside the data (mesh table at byte {table})")));
    }
    let start = start as usize;
    // The stream ends where the next mesh begins (if that offset is sane), else at the table.
    let end = match offset_of(shape_index + 1) {
        next if shape_index + 1 < count && next > start as u64 + 4 && next <= table as u64 => next as usize,
        _ => table,
    };
    if u16_at(bytes, start) != Some(FORMAT_ID) || u16_at(bytes, start + 2) != Some(version) {
        return Err(mesh_err(format!("no mesh header (0x041c, version {version}) at its offset {start}")));
    }
    let mut z = ZlibDecoder::new(&bytes[start + 4..end]);
    let zerr = |what: &str, e: std::io::Error| {
        if e.kind() == std::io::ErrorKind::UnexpectedEof {
            mesh_err(format!("the compressed stream ends inside the {what}"))
        } else {
            mesh_err(format!("bad zlib data in the {what}: {e}"))
        }
    };
    let mut b4 = [0u8; 4];
    z.read_exact(&mut b4).map_err(|e| zerr("flags", e))?;
    let flags = u32::from_le_bytes(b4);
    let mut name = String::new();
    if version == 4 {
        let mut raw = Vec::new();
        let mut b = [0u8; 1];
        loop {
            z.read_exact(&mut b).map_err(|e| zerr("mesh name", e))?;
            if b[0] == 0 {
                break;
            }
            if raw.len() >= 1 << 16 {
                return Err(mesh_err("the mesh name has no terminating null in its first 64 KiB".into()));
            }
            raw.push(b[0]);
        }
        name = String::from_utf8_lossy(&raw).into_owned();
    }
    let label = if name.is_empty() { format!("mesh {shape_index}") } else { format!("mesh {shape_index} ({})", excerpt(&name)) };
    let err = |msg: String| SceneError::new(msg).at_element(label.clone());
    let mut b16 = [0u8; 16];
    z.read_exact(&mut b16).map_err(|e| zerr("vertex and triangle counts", e))?;
    let vertices = u64::from_le_bytes(b16[..8].try_into().unwrap_or([0; 8]));
    let triangles = u64::from_le_bytes(b16[8..].try_into().unwrap_or([0; 8]));
    if flags & SINGLE != 0 && flags & DOUBLE != 0 {
        return Err(err(format!("flags {flags:#x} claim both single and double precision")));
    }
    let fsize: u64 = if flags & DOUBLE != 0 { 8 } else { 4 };
    if vertices > u32::MAX as u64 {
        return Err(err(format!("{vertices} vertices: more than 32-bit indices can address")));
    }
    let isize_: u64 = 4; // vertices ≤ 2³² − 1 here, so indices are u32
    let mut per_vertex = 3u64;
    for (flag, n) in [(HAS_NORMALS, 3), (HAS_UVS, 2), (HAS_COLORS, 3)] {
        if flags & flag != 0 {
            per_vertex += n;
        }
    }
    let need = vertices
        .checked_mul(per_vertex * fsize)
        .and_then(|v| triangles.checked_mul(3 * isize_).and_then(|t| v.checked_add(t)))
        .ok_or_else(|| err(format!("{vertices} vertices and {triangles} triangles: impossibly large")))?;
    // The declared size against the compressed stream: a header cannot make us inflate (and
    // allocate) more than MAX_INFLATION times the bytes the file really spends on it.
    let compressed = (end - (start + 4)) as u64;
    let allowed = compressed.saturating_mul(MAX_INFLATION).saturating_add(INFLATION_SLACK);
    if need > allowed {
        return Err(err(format!(
            "{vertices} vertices and {triangles} triangles need {need} bytes of data, more than {MAX_INFLATION} times its {compressed}-byte compressed stream: mesh data does not compress that well (a zlib bomb, or a corrupt header)"
        )));
    }
    // Inflate exactly `need` bytes (need ≤ allowed: the buffer is bounded by the file), in
    // chunks between which the interrupt is polled.
    let mut payload = Vec::with_capacity(need as usize);
    while (payload.len() as u64) < need {
        interrupt.check().map_err(|e| e.at_element(label.clone()))?;
        let want = (need - payload.len() as u64).min(CHUNK);
        let got = z.by_ref().take(want).read_to_end(&mut payload).map_err(|e| zerr("mesh data", e))?;
        if got == 0 {
            break;
        }
    }
    if (payload.len() as u64) < need {
        return Err(err(format!("truncated: {vertices} vertices and {triangles} triangles need {need} bytes of data, the stream holds {}", payload.len())));
    }
    // ... and the stream must end there
    let mut extra = [0u8; 1];
    match z.read(&mut extra) {
        Ok(0) => {}
        Ok(_) => {
            return Err(err(format!("the compressed stream holds more than the {need} bytes its header declares ({vertices} vertices, {triangles} triangles)")))
        }
        Err(e) => return Err(zerr("end of the mesh data", e)),
    }
    let v = vertices as usize;
    let mut at = 0usize;
    let mut floats = |n: usize| -> Vec<f32> {
        let bytes = &payload[at..at + n * fsize as usize];
        at += bytes.len();
        if fsize == 8 {
            bytes.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])) as f32).collect()
        } else {
            bytes.chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().unwrap_or([0; 4]))).collect()
        }
    };
    let vec3s = |f: Vec<f32>| f.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect::<Vec<_>>();
    let positions = vec3s(floats(3 * v));
    let normals = (flags & HAS_NORMALS != 0).then(|| vec3s(floats(3 * v)));
    let uvs = (flags & HAS_UVS != 0).then(|| floats(2 * v).chunks_exact(2).map(|c| Vec2::new(c[0], c[1])).collect::<Vec<_>>());
    if flags & HAS_COLORS != 0 {
        floats(3 * v);
    }
    let index_bytes = &payload[at..];
    let indices: Vec<[u32; 3]> = index_bytes
        .chunks_exact(12)
        .map(|c| {
            let i = |k: usize| u32::from_le_bytes(c[4 * k..4 * k + 4].try_into().unwrap_or([0; 4]));
            [i(0), i(1), i(2)]
        })
        .collect();
    let mesh = TriangleMesh { positions, normals, uvs, indices, attributes: Vec::new() };
    mesh.validate().map_err(err)?;
    Ok(mesh)
}

/// Encode meshes (version 3 or 4, single or double precision). Version 4 names each mesh
/// `mesh_<i>`.
pub(crate) fn encode(meshes: &[TriangleMesh], version: u16, double: bool) -> Vec<u8> {
    use std::io::Write;
    let mut out = Vec::new();
    let mut offsets = Vec::with_capacity(meshes.len());
    for (i, m) in meshes.iter().enumerate() {
        offsets.push(out.len() as u64);
        out.extend_from_slice(&FORMAT_ID.to_le_bytes());
        out.extend_from_slice(&version.to_le_bytes());
        let mut data = Vec::new();
        let normals = m.normals.as_ref().filter(|n| n.len() == m.positions.len());
        let uvs = m.uvs.as_ref().filter(|n| n.len() == m.positions.len());
        let mut flags = if double { DOUBLE } else { SINGLE };
        if normals.is_some() {
            flags |= HAS_NORMALS;
        }
        if uvs.is_some() {
            flags |= HAS_UVS;
        }
        data.extend_from_slice(&flags.to_le_bytes());
        if version >= 4 {
            data.extend_from_slice(format!("mesh_{i}").as_bytes());
            data.push(0);
        }
        data.extend_from_slice(&(m.positions.len() as u64).to_le_bytes());
        data.extend_from_slice(&(m.indices.len() as u64).to_le_bytes());
        let mut put = |x: f32| {
            if double {
                data.extend_from_slice(&(x as f64).to_le_bytes())
            } else {
                data.extend_from_slice(&x.to_le_bytes())
            }
        };
        m.positions.iter().for_each(|p| p.to_array().into_iter().for_each(&mut put));
        normals.into_iter().flatten().for_each(|p| p.to_array().into_iter().for_each(&mut put));
        uvs.into_iter().flatten().for_each(|p| p.to_array().into_iter().for_each(&mut put));
        for t in &m.indices {
            t.iter().for_each(|i| data.extend_from_slice(&i.to_le_bytes()));
        }
        let mut enc = ZlibEncoder::new(Vec::new(), Compression::default());
        // Writing into a Vec cannot fail.
        let _ = enc.write_all(&data);
        out.extend(enc.finish().unwrap_or_default());
    }
    for o in offsets {
        if version >= 4 {
            out.extend_from_slice(&o.to_le_bytes());
        } else {
            out.extend_from_slice(&(o as u32).to_le_bytes());
        }
    }
    out.extend_from_slice(&(meshes.len() as u32).to_le_bytes());
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::meshes::ply::tests::{mutate, shared, Rng};

    fn meshes() -> Vec<TriangleMesh> {
        let mut plain = TriangleMesh::cube();
        plain.normals = None;
        plain.uvs = None;
        let mut uv_only = TriangleMesh::rectangle();
        uv_only.normals = None;
        vec![TriangleMesh::cube(), plain, uv_only, TriangleMesh::rectangle()]
    }

    #[test]
    fn round_trip_single_and_multi_mesh_single_and_double_precision() {
        let ms = meshes();
        let one = write_serialized(&ms[..1]);
        assert_eq!(parse_serialized(&one, 0, Path::new("one.serialized")).unwrap(), ms[0]);
        for (version, double) in [(4, false), (4, true), (3, false), (3, true)] {
            let bytes = encode(&ms, version, double);
            for (i, m) in ms.iter().enumerate() {
                let got = parse_serialized(&bytes, i, Path::new("multi.serialized")).unwrap_or_else(|e| panic!("v{version} {double}: {e}"));
                assert_eq!(&got, m, "v{version} double={double} mesh {i}");
            }
            assert!(parse_serialized(&bytes, ms.len(), Path::new("multi.serialized")).unwrap_err().to_string().contains("out of range"));
        }
    }

    #[test]
    fn double_precision_is_read_as_double() {
        let mut m = TriangleMesh::rectangle();
        m.positions[0].x = 0.1; // f32 0.1 → f64 → f32 is exact
        let bytes = encode(&[m.clone()], 4, true);
        assert!(bytes.len() > encode(&[m.clone()], 4, false).len());
        assert_eq!(parse_serialized(&bytes, 0, Path::new("d")).unwrap().positions[0].x, 0.1);
    }

    #[test]
    fn real_files_load() {
        let Some(dir) = shared("") else { return };
        let mut found = 0;
        let mut stack = vec![dir];
        while let Some(d) = stack.pop() {
            for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
                let p = e.path();
                if p.is_dir() {
                    stack.push(p);
                } else if p.extension().is_some_and(|x| x == "serialized") {
                    let m = read_serialized(&p, 0).unwrap_or_else(|e| panic!("{e}"));
                    assert!(m.triangle_count() > 0, "{}", p.display());
                    found += 1;
                }
            }
        }
        eprintln!("{found} .serialized files loaded");
        if let Some(p) = shared("mitsuba-tests/tests/serialized/rectangle_normals_uv.serialized") {
            let m = read_serialized(&p, 0).unwrap();
            // Same rectangle as tests/obj/rectangle_normals_uv.obj.
            assert_eq!((m.vertex_count(), m.triangle_count()), (4, 2));
            assert!(m.normals.is_some() && m.uvs.is_some());
            assert!(m.positions.contains(&Vec3::new(-2.85, 0.0, -7.6)));
            assert!(read_serialized(&p, 1).unwrap_err().to_string().contains("out of range"));
        }
    }

    fn err(bytes: &[u8], index: usize) -> String {
        match parse_serialized(bytes, index, Path::new("bad.serialized")) {
            Ok(_) => panic!("accepted a malformed file"),
            Err(e) => {
                let s = e.to_string();
                assert!(s.starts_with("bad.serialized"), "{s}");
                s
            }
        }
    }

    #[test]
    fn malformed_files_are_errors() {
        let good = write_serialized(&meshes());
        assert!(err(&[0x1c], 0).contains("too short"));
        assert!(err(b"PK\x03\x04 not a mesh at all", 0).contains("not a .serialized"));
        let mut v = good.clone();
        v[2] = 9;
        assert!(err(&v, 0).contains("version 9"));
        assert!(err(&write_serialized(&[]), 0).contains("no meshes"));
        assert!(err(&good, 7).contains("out of range"));
        // truncated at every length
        for len in 0..good.len() {
            err(&good[..len], 0);
        }
        // bad zlib: corrupt the first mesh's stream header
        let mut z = good.clone();
        z[4] ^= 0xff;
        assert!(err(&z, 0).contains("zlib"), "{}", err(&z, 0));
        // a lying vertex count: 2^31 vertices in a tiny stream
        let mut m = TriangleMesh::rectangle();
        m.normals = None;
        m.uvs = None;
        let lie = relabel(&m, |d| d[12..20].copy_from_slice(&(1u64 << 31).to_le_bytes()));
        assert!(err(&lie, 0).contains("more than 64 times"), "{}", err(&lie, 0));
        // one vertex more than the stream holds
        let lie = relabel(&m, |d| d[12..20].copy_from_slice(&(m.positions.len() as u64 + 1).to_le_bytes()));
        assert!(err(&lie, 0).contains("truncated"), "{}", err(&lie, 0));
        let lie = relabel(&m, |d| d[20..28].copy_from_slice(&u64::MAX.to_le_bytes()));
        assert!(err(&lie, 0).contains("impossibly large"));
        // NaN vertex, out-of-range index
        let mut nan = m.clone();
        nan.positions[2].y = f32::NAN;
        assert!(err(&write_serialized(&[nan]), 0).contains("vertex 2"));
        let mut oob = m.clone();
        oob.indices[1][2] = 4;
        assert!(err(&write_serialized(&[oob]), 0).contains("triangle 1"));
        // a table pointing outside the file
        let mut t = good.clone();
        let n = t.len();
        t[n - 12..n - 4].copy_from_slice(&(1u64 << 40).to_le_bytes());
        assert!(err(&t, 3).contains("outside"));
    }

    /// Write `m` as one mesh, then edit its inflated stream: flags at 0..4, the name padded
    /// to 8 bytes at 4..12, vertex count at 12..20, triangle count at 20..28.
    fn relabel(m: &TriangleMesh, edit: impl Fn(&mut Vec<u8>)) -> Vec<u8> {
        let bytes = write_serialized(std::slice::from_ref(m));
        let end = bytes.len() - 12;
        let mut data = Vec::new();
        ZlibDecoder::new(&bytes[4..end]).read_to_end(&mut data).unwrap();
        // Pad the name by one byte ("mesh_0" → "mesh_00") so the counts sit at 12..28.
        data.insert(4, b'0');
        edit(&mut data);
        let mut out = bytes[..4].to_vec();
        let mut enc = ZlibEncoder::new(Vec::new(), Compression::default());
        std::io::Write::write_all(&mut enc, &data).unwrap();
        out.extend(enc.finish().unwrap());
        out.extend_from_slice(&0u64.to_le_bytes());
        out.extend_from_slice(&1u32.to_le_bytes());
        out
    }

    pub(crate) fn serialized_seeds() -> Vec<Vec<u8>> {
        let mut seeds = vec![write_serialized(&meshes()), encode(&meshes()[..2], 3, true)];
        let p = montelux_testdata::shared_root().join("mitsuba-tests/tests/serialized/rectangle_normals_uv.serialized");
        if let Ok(b) = std::fs::read(p) {
            seeds.push(b);
        }
        seeds
    }

    fn mutation_loop(iterations: usize, seed: u64) {
        let seeds = serialized_seeds();
        let mut rng = Rng(seed);
        let mut ok = 0usize;
        for _ in 0..iterations {
            let s = &seeds[rng.below(seeds.len())];
            let m = mutate(&mut rng, s);
            // Mutations of the compressed bytes mostly break the checksum; also mutate
            // the inflated stream and recompress, to reach the decoder's checks.
            let m = if rng.below(2) == 0 && s.len() > 16 { remutate_payload(&mut rng, s).unwrap_or(m) } else { m };
            if let Ok(mesh) = parse_serialized(&m, rng.below(3), Path::new("fuzz.serialized")) {
                mesh.validate().unwrap();
                ok += 1;
            }
        }
        eprintln!("serialized mutation loop: {iterations} inputs, {ok} accepted");
    }

    /// Inflate mesh 0's stream, mutate it, deflate it back as a one-mesh file.
    fn remutate_payload(rng: &mut Rng, s: &[u8]) -> Option<Vec<u8>> {
        let mut data = Vec::new();
        ZlibDecoder::new(&s[4..]).read_to_end(&mut data).ok()?;
        let data = mutate(rng, &data);
        let mut out = s[..4].to_vec();
        let mut enc = ZlibEncoder::new(Vec::new(), Compression::fast());
        std::io::Write::write_all(&mut enc, &data).ok()?;
        out.extend(enc.finish().ok()?);
        out.extend_from_slice(&0u64.to_le_bytes());
        out.extend_from_slice(&1u32.to_le_bytes());
        Some(out)
    }

    #[test]
    fn mutated_files_never_panic() {
        mutation_loop(3_000, 0x5eed_0001);
    }

    #[test]
    #[ignore = "long fuzz-style run: cargo test --release -p montelux serialized::tests::long_mutation -- --ignored"]
    fn long_mutation_loop() {
        mutation_loop(1_000_000, 0x5eed_0002);
    }
}
