//! What the mesh plugins (obj.rs, ply.rs, serialized.rs) share: a mesh read from a file,
//! finished as Mitsuba does (uv flip, face normals, smooth normals when the file has none,
//! moved to world space, checked).

use glam::Vec2;

use crate::geometry::{Shape, Transform, TriangleMesh};
use crate::scene::error::{SceneError, SceneResult};
use crate::scene::properties::{Loc, Properties};

/// `face_normals` (boolean, false: drop the file's normals and shade flat).
pub fn finish(
    props: &Properties,
    mesh: SceneResult<TriangleMesh>,
    path: &std::path::Path,
    to_world: &Transform,
    flip_uv: bool,
    face_normals: bool,
) -> SceneResult<Shape> {
    let mut mesh = mesh.map_err(|e| mesh_error(e, props.loc))?;
    if face_normals {
        mesh.normals = None;
    }
    if flip_uv {
        if let Some(uvs) = &mut mesh.uvs {
            for uv in uvs.iter_mut() {
                *uv = Vec2::new(uv.x, 1.0 - uv.y);
            }
        }
    }
    mesh.transform(to_world);
    if !face_normals && mesh.normals.is_none() {
        // Mitsuba smooths a mesh that came without normals (its recompute_vertex_normals, in
        // world space).
        mesh.compute_vertex_normals();
    }
    mesh.validate().map_err(|m| props.loc.err(format!("{}: {m}", path.display())))?;
    if mesh.indices.is_empty() {
        return Err(props.loc.err(format!("{}: the mesh has no triangles", path.display())));
    }
    Shape::mesh(mesh).map_err(|m| props.loc.err(format!("{}: {m}", path.display())))
}

/// A mesh reader's error, placed at the element that asked for the file.
fn mesh_error(e: SceneError, loc: &Loc) -> SceneError {
    let mut e = e;
    if e.is_interrupted() {
        return e;
    }
    if e.file.is_none() {
        return e.in_file(&*loc.file).at_line(loc.line).at_element(loc.element.clone());
    }
    e.message = format!("{} (loaded for {} at {}:{})", e.message, loc.element, loc.file.display(), loc.line);
    e
}
