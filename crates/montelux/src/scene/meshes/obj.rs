//! Wavefront OBJ reader, through `tobj` (triangulated, single index).
//!
//! Every object and group of the file is merged into one mesh. Polygons become the fan
//! (v₀, v_k, v_{k+1}); a vertex is the distinct (position, uv, normal) triple of a face
//! corner, so normals and uvs are per vertex, and kept only when every vertex has one.
//! Values are returned as stored: no texture-coordinate flip (Mitsuba's `flip_tex_coords`
//! belongs to the scene loader). `mtllib` / `usemtl` are ignored: materials come from the
//! scene file. Points (`p`) and polylines (`l`) are not surfaces and are skipped.
//!
//! `tobj` reports errors without a line, so a first pass checks what it would reject, and
//! what it would accept but we must not (non-finite values, indices out of range, faces of
//! fewer than three corners), and names the line.

use std::borrow::Cow;
use std::path::Path;

use glam::{Vec2, Vec3};

use crate::geometry::mesh::TriangleMesh;
use crate::input::bounded::MAX_MESH_BYTES;
use crate::input::{excerpt, read_bounded};
use crate::scene::error::{SceneError, SceneResult};
use crate::scene::load_options::Interrupt;

/// Read and parse an OBJ file (a regular file of at most `input::bounded::MAX_MESH_BYTES`).
pub fn read_obj(path: &Path) -> SceneResult<TriangleMesh> {
    read_obj_with(path, Interrupt::NEVER)
}

/// [`read_obj`], polling `interrupt` every few thousand lines of the first pass.
pub fn read_obj_with(path: &Path, interrupt: Interrupt) -> SceneResult<TriangleMesh> {
    let bytes = read_bounded(path, MAX_MESH_BYTES).map_err(|e| SceneError::io(path, e))?;
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        let line = 1 + bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count();
        SceneError::new("the file is not UTF-8 text").at_line(line).in_file(path)
    })?;
    parse(text, interrupt).map_err(|e| e.in_file(path))
}

/// Parse OBJ text; `name` only labels errors. No file is opened (`mtllib` is ignored).
pub fn parse_obj(text: &str, name: &Path) -> SceneResult<TriangleMesh> {
    parse(text, Interrupt::NEVER).map_err(|e| e.in_file(name))
}

#[derive(Clone, Copy)]
enum Attr {
    Position,
    Uv,
    Normal,
}

const ATTR_NAMES: [&str; 3] = ["vertex position", "texture coordinate", "normal"];

/// The first pass: check every line as tobj will read it; returns whether the file has
/// `l` lines (which tobj would turn into triangles and we must hide from it).
fn check(text: &str, interrupt: Interrupt) -> SceneResult<bool> {
    let mut counts = [0usize; 3];
    // Largest positive (1-based, made 0-based) reference of each kind and its line: checked
    // against the final counts, since tobj resolves positive indices after reading the file.
    let mut max_ref: [Option<(usize, usize)>; 3] = [None; 3];
    let mut has_polylines = false;
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        interrupt.every(line_no).map_err(|e| e.at_line(line_no))?;
        let err = |msg: String| SceneError::new(msg).at_line(line_no);
        let mut words = line.split_whitespace();
        let Some(key) = words.next() else { continue };
        let finite = |what: &str, n: usize, words: &mut std::str::SplitWhitespace| -> SceneResult<Vec<f32>> {
            let vals: Vec<f32> =
                words.take(n).map(|w| w.parse::<f32>().map_err(|_| err(format!("{} is not a number ({what})", excerpt(w))))).collect::<Result<_, _>>()?;
            if vals.len() < n {
                return Err(err(format!("a {what} needs {n} numbers, found {}", vals.len())));
            }
            if vals.iter().any(|v| !v.is_finite()) {
                return Err(err(format!("non-finite {what} {vals:?}")));
            }
            Ok(vals)
        };
        match key {
            "v" => {
                let p = finite("vertex position", 3, &mut words)?;
                let rest: Vec<&str> = words.collect();
                match rest.len() {
                    0 | 3 => {}
                    1 => {
                        let w: f32 = rest[0].parse().map_err(|_| err(format!("{} is not a number (w)", excerpt(rest[0]))))?;
                        if w == 0.0 || !p.iter().all(|x| (x / w).is_finite()) {
                            return Err(err(format!("vertex w = {w} makes the position non-finite")));
                        }
                    }
                    n => return Err(err(format!("{n} values after the position: expected none, w, or r g b"))),
                }
                counts[Attr::Position as usize] += 1;
            }
            "vt" => {
                finite("texture coordinate", 2, &mut words)?;
                counts[Attr::Uv as usize] += 1;
            }
            "vn" => {
                finite("normal", 3, &mut words)?;
                counts[Attr::Normal as usize] += 1;
            }
            "f" | "l" => {
                let mut corners = 0usize;
                for w in words {
                    corners += 1;
                    let parts: Vec<&str> = w.split('/').collect();
                    if parts.len() > 3 || parts[0].is_empty() {
                        return Err(err(format!("{} is not a face corner (v, v/vt, v//vn or v/vt/vn)", excerpt(w))));
                    }
                    for (k, part) in parts.iter().enumerate() {
                        if part.is_empty() {
                            continue;
                        }
                        let attr = [Attr::Position, Attr::Uv, Attr::Normal][k] as usize;
                        let x: isize = part.parse().map_err(|_| err(format!("{} is not an index", excerpt(part))))?;
                        let have = counts[attr];
                        if x == 0 {
                            return Err(err(format!("{} index 0: OBJ indices start at 1", ATTR_NAMES[attr])));
                        } else if x < 0 {
                            if x.unsigned_abs() > have {
                                return Err(err(format!("relative {} index {x} reaches before the first ({have} defined so far)", ATTR_NAMES[attr])));
                            }
                        } else {
                            let z = x as usize - 1;
                            if max_ref[attr].is_none_or(|(m, _)| z > m) {
                                max_ref[attr] = Some((z, line_no));
                            }
                        }
                    }
                }
                if key == "l" {
                    has_polylines = true;
                } else if corners < 3 {
                    return Err(err(format!("a face of {corners} corners; a face needs at least 3")));
                }
            }
            _ => {}
        }
    }
    for attr in 0..3 {
        if let Some((m, line)) = max_ref[attr] {
            if m >= counts[attr] {
                return Err(SceneError::new(format!("{} index {} out of range: the file has {}", ATTR_NAMES[attr], m + 1, counts[attr])).at_line(line));
            }
        }
    }
    Ok(has_polylines)
}

fn parse(text: &str, interrupt: Interrupt) -> SceneResult<TriangleMesh> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let text: Cow<str> = if check(text, interrupt)? {
        // Hide polylines from tobj (it would triangulate `l a b c`), keeping line numbers.
        let kept: Vec<&str> = text.lines().map(|l| if l.split_whitespace().next() == Some("l") { "" } else { l }).collect();
        Cow::Owned(kept.join("\n"))
    } else {
        Cow::Borrowed(text)
    };
    // `..Default::default()` covers the fields tobj's optional features add.
    #[allow(clippy::needless_update)]
    let options = tobj::LoadOptions { triangulate: true, single_index: true, ignore_points: true, ignore_lines: true, ..Default::default() };
    let (models, _) =
        tobj::load_obj_buf(&mut text.as_bytes(), &options, |_| Ok(Default::default())).map_err(|e| SceneError::new(format!("malformed OBJ: {e}")))?;
    interrupt.check()?;

    let total: usize = models.iter().map(|m| m.mesh.positions.len() / 3).sum();
    if total > u32::MAX as usize {
        return Err(SceneError::new(format!("{total} vertices: more than 32-bit indices can address")));
    }
    let all_normals = models.iter().all(|m| m.mesh.normals.len() == m.mesh.positions.len());
    let all_uvs = models.iter().all(|m| m.mesh.texcoords.len() / 2 == m.mesh.positions.len() / 3);
    let mut mesh = TriangleMesh {
        positions: Vec::with_capacity(total),
        normals: all_normals.then(|| Vec::with_capacity(total)),
        uvs: all_uvs.then(|| Vec::with_capacity(total)),
        indices: Vec::new(),
        attributes: Vec::new(),
    };
    for model in &models {
        let m = &model.mesh;
        let base = mesh.positions.len() as u32;
        mesh.positions.extend(m.positions.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])));
        if let Some(n) = mesh.normals.as_mut() {
            n.extend(m.normals.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])));
        }
        if let Some(t) = mesh.uvs.as_mut() {
            t.extend(m.texcoords.chunks_exact(2).map(|c| Vec2::new(c[0], c[1])));
        }
        let local = (m.positions.len() / 3) as u32;
        for t in m.indices.chunks_exact(3) {
            if t.iter().any(|&i| i >= local) {
                return Err(SceneError::new(format!("object {}: a face refers to a vertex it does not have", excerpt(&model.name))));
            }
            mesh.indices.push([t[0] + base, t[1] + base, t[2] + base]);
        }
    }
    mesh.validate().map_err(SceneError::new)?;
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::meshes::ply::tests::{mutate, shared, Rng};

    /// Corners of the faces (`f` lines) and vertices (`v` lines) in an OBJ file, counted
    /// from the file itself: (positions, triangles after fan triangulation).
    fn own_counts(text: &str) -> (usize, usize) {
        let v = text.lines().filter(|l| l.split_whitespace().next() == Some("v")).count();
        let t = text.lines().filter(|l| l.split_whitespace().next() == Some("f")).map(|l| l.split_whitespace().count() - 1 - 2).sum();
        (v, t)
    }

    #[test]
    fn real_files_load() {
        let Some(dir) = shared("mitsuba-tests") else { return };
        let mut files = vec![dir.join("tests/obj/rectangle_normals_uv.obj"), dir.join("common/meshes/sphere.obj"), dir.join("common/meshes/rectangle.obj")];
        for e in std::fs::read_dir(dir.join("common/meshes/cbox")).into_iter().flatten().flatten() {
            if e.path().extension().is_some_and(|x| x == "obj") {
                files.push(e.path());
            }
        }
        assert!(files.len() >= 11);
        for f in &files {
            let text = std::fs::read_to_string(f).unwrap();
            let m = read_obj(f).unwrap_or_else(|e| panic!("{e}"));
            let (_, tris) = own_counts(&text);
            assert_eq!(m.triangle_count(), tris, "{}", f.display());
            assert!(m.vertex_count() > 0);
            let has = |k: &str| text.lines().any(|l| l.split_whitespace().next() == Some(k));
            assert_eq!(m.normals.is_some(), has("vn"), "{}", f.display());
            assert_eq!(m.uvs.is_some(), has("vt"), "{}", f.display());
        }
        let m = read_obj(&files[0]).unwrap();
        assert_eq!((m.vertex_count(), m.triangle_count()), (4, 2));
        assert_eq!(m.normals.as_ref().unwrap()[2], Vec3::Y);
        assert_eq!(m.uvs.as_ref().unwrap()[0], Vec2::new(0.950589, 0.988416));
        assert_eq!(m.positions[0], Vec3::new(-2.85, 0.0, -7.6));
    }

    #[test]
    fn quads_and_polygons_are_triangulated_and_groups_merged() {
        let text = "# two objects\no quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\ng hexagon\nv 0 0 1\nv 1 0 1\nv 2 1 1\nv 1 2 1\nv 0 2 1\nv -1 1 1\nf -6 -5 -4 -3 -2 -1\nl 1 2 3\np 1\n";
        let m = parse_obj(text, Path::new("poly.obj")).unwrap();
        assert_eq!(m.triangle_count(), 2 + 4);
        assert_eq!(m.vertex_count(), 10);
        assert!(m.normals.is_none() && m.uvs.is_none());
        assert!((m.area() - (1.0 + 4.0)).abs() < 1e-6, "area {}", m.area());
    }

    #[test]
    fn attributes_kept_only_when_every_vertex_has_them() {
        let both = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1\n";
        let m = parse_obj(both, Path::new("a.obj")).unwrap();
        assert_eq!(m.normals.as_ref().unwrap(), &vec![Vec3::Z; 3]);
        assert_eq!(m.uvs.as_ref().unwrap()[1], Vec2::new(1.0, 0.0));
        let partial = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 2 4 3\n";
        let m = parse_obj(partial, Path::new("b.obj")).unwrap();
        assert!(m.normals.is_none());
        assert_eq!(m.triangle_count(), 2);
    }

    fn err(text: &str) -> String {
        match parse_obj(text, Path::new("bad.obj")) {
            Ok(_) => panic!("accepted malformed OBJ {text:?}"),
            Err(e) => {
                let s = e.to_string();
                assert!(s.starts_with("bad.obj"), "{s}");
                s
            }
        }
    }

    #[test]
    fn malformed_files_are_errors() {
        let tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
        assert!(err(&format!("{tri}f 1 2 4\n")).starts_with("bad.obj:4:"));
        assert!(err(&format!("{tri}f 1 2 3\nf 1/5 2 3\n")).contains(":5:"));
        assert!(err(&format!("{tri}f 1 2 0\n")).contains("start at 1"));
        assert!(err(&format!("{tri}f -1 -2 -4\n")).contains(":4:"));
        assert!(err("v 0 nan 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").starts_with("bad.obj:1:"));
        assert!(err("v 0 0 0\nv 1e39 0 0\n").contains(":2:"));
        assert!(err(&format!("{tri}vn inf 0 1\n")).contains(":4:"));
        assert!(err(&format!("{tri}vt 0.5\n")).contains(":4:"));
        assert!(err("v 0 0\n").contains(":1:"));
        assert!(err("v 0 0 0 0\n").contains(":1:"));
        assert!(err(&format!("{tri}f 1 2\n")).contains("at least 3"));
        assert!(err(&format!("{tri}f 1 x 3\n")).contains(":4:"));
        assert!(err(&format!("{tri}f 1/1/1/1 2 3\n")).contains(":4:"));
        assert!(err(&format!("{tri}f /1 2 3\n")).contains(":4:"));
    }

    #[test]
    fn utf8_errors_name_the_line() {
        let dir = std::env::temp_dir().join(format!("montelux-obj-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("latin1.obj");
        std::fs::write(&p, b"v 0 0 0\n# caf\xe9\n").unwrap();
        let e = read_obj(&p).unwrap_err().to_string();
        assert!(e.contains("latin1.obj:2:"), "{e}");
        assert!(read_obj(&dir.join("missing.obj")).unwrap_err().to_string().contains("missing.obj"));
        std::fs::remove_dir_all(&dir).ok();
    }

    pub(crate) fn obj_seeds() -> Vec<Vec<u8>> {
        let mut seeds =
            vec![b"o a\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/1/1 4/2/1\ng b\nf -1 -2 -3\nl 1 2\n".to_vec()];
        for rel in ["mitsuba-tests/tests/obj/rectangle_normals_uv.obj", "mitsuba-tests/common/meshes/cbox/smallbox.obj"] {
            let p = montelux_testdata::shared_root().join(rel);
            if let Ok(b) = std::fs::read(p) {
                seeds.push(b);
            }
        }
        seeds
    }

    fn mutation_loop(iterations: usize, seed: u64) {
        let seeds = obj_seeds();
        let mut rng = Rng(seed);
        let mut ok = 0usize;
        for _ in 0..iterations {
            let s = &seeds[rng.below(seeds.len())];
            let m = mutate(&mut rng, s);
            let text = String::from_utf8_lossy(&m);
            if let Ok(mesh) = parse_obj(&text, Path::new("fuzz.obj")) {
                mesh.validate().unwrap();
                ok += 1;
            }
        }
        eprintln!("obj mutation loop: {iterations} inputs, {ok} accepted");
    }

    #[test]
    fn mutated_files_never_panic() {
        mutation_loop(3_000, 0x0b1_0001);
    }

    #[test]
    #[ignore = "long fuzz-style run: cargo test --release -p montelux obj::tests::long_mutation -- --ignored"]
    fn long_mutation_loop() {
        mutation_loop(1_000_000, 0x0b1_0002);
    }
}
