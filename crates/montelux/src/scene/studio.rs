//! A default studio for a bare mesh (`montelux render bunny.ply`, `ml.load_scene("a.obj")`):
//! the mesh in diffuse grey standing on a large ground plane (y up, as OBJ and PLY files
//! usually are), lit by a uniform white environment and a directional key light, seen by a
//! perspective camera that frames the mesh's bounding sphere. Written as Mitsuba XML and
//! read by the XML reader, so it is an ordinary scene: `-D spp=…`, `-D resx=…`, `-D resy=…`,
//! `-D max_depth=…` override its defaults.
//!
//! Framing: with bounds [lo, hi], centre c = (lo + hi)/2 and radius r = |hi − lo|/2, a
//! camera with horizontal field of view φ sees the whole sphere from distance
//! d = r / sin(φ/2) (times a 10 % margin), looking at c from the front-right, above.

use std::path::Path;

use glam::Vec3;

use super::description::Scene;
use super::error::{SceneError, SceneResult};
use super::load::{mitsuba_xml, LoadOptions};
use super::meshes::{obj, ply, serialized};

/// The mesh formats a studio can be made for, by file extension.
pub const MESH_EXTENSIONS: [&str; 3] = ["obj", "ply", "serialized"];

/// Horizontal field of view of the studio camera, degrees.
const FOV: f32 = 39.6;

/// The studio scene around the mesh file at `path`.
pub fn studio_for_mesh(path: &Path, params: &[(String, String)]) -> SceneResult<Scene> {
    studio_for_mesh_with(path, &LoadOptions::new(params))
}

/// [`studio_for_mesh`] with an interrupt check (`load_options`).
pub fn studio_for_mesh_with(path: &Path, options: &LoadOptions) -> SceneResult<Scene> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    let interrupt = options.interrupt;
    let mesh = match ext.as_str() {
        "obj" => obj::read_obj_with(path, interrupt)?,
        "ply" => ply::read_ply_with(path, interrupt)?,
        "serialized" => serialized::read_serialized_with(path, 0, interrupt)?,
        _ => return Err(SceneError::new("not a mesh file (expected .obj, .ply or .serialized)").in_file(path)),
    };
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for p in mesh.positions.iter().filter(|p| p.is_finite()) {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    if mesh.triangle_count() == 0 || !(lo.is_finite() && hi.is_finite()) {
        return Err(SceneError::new("the mesh has no triangles to render").in_file(path));
    }
    let absolute = std::fs::canonicalize(path).map_err(|e| SceneError::io(path, e))?;
    let file = absolute.to_str().ok_or_else(|| SceneError::new("the path is not valid UTF-8").in_file(path))?;
    if file.contains('$') {
        return Err(SceneError::new("a mesh path with '$' cannot be placed in a studio scene ('$' marks a Mitsuba parameter); rename or move it").in_file(path));
    }
    let xml = studio_xml(&escape(file), &ext, lo, hi);
    let dir = absolute.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut scene = mitsuba_xml::load_string_with(&xml, &dir, options).map_err(|e| {
        if e.is_interrupted() {
            SceneError::interrupted().in_file(path)
        } else if e.line.is_none() && e.file.as_deref() == Some(Path::new("<string>")) {
            // a whole-scene error (e.g. an unused parameter): the generated text has no name
            SceneError::new(format!("the studio scene around the mesh: {}", e.message)).in_file(path)
        } else {
            SceneError::new(format!("the studio scene around the mesh: {e}")).in_file(path)
        }
    })?;
    scene.source = Some(path.to_path_buf());
    // the studio's XML names the mesh by its absolute path: the file to ship is the mesh
    scene.files = vec![path.to_path_buf()];
    Ok(scene)
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;").replace('\'', "&apos;")
}

fn studio_xml(file: &str, kind: &str, lo: Vec3, hi: Vec3) -> String {
    let centre = (lo + hi) * 0.5;
    let radius = ((hi - lo).length() * 0.5).max(1e-6);
    let distance = 1.1 * radius / (0.5 * FOV.to_radians()).sin();
    let eye = centre + Vec3::new(0.55, 0.45, 1.0).normalize() * distance;
    let ground = 40.0 * radius;
    let v = |p: Vec3| format!("{} {} {}", p.x, p.y, p.z);
    format!(
        r#"<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="resx" value="480"/>
    <default name="resy" value="360"/>
    <default name="max_depth" value="8"/>
    <integrator type="path"><integer name="max_depth" value="$max_depth"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="{FOV}"/>
        <float name="near_clip" value="{near}"/>
        <float name="far_clip" value="{far}"/>
        <transform name="to_world"><lookat origin="{eye}" target="{target}" up="0 1 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="$resx"/>
            <integer name="height" value="$resy"/>
            <rfilter type="gaussian"/>
        </film>
    </sensor>
    <emitter type="constant"><rgb name="radiance" value="0.4"/></emitter>
    <emitter type="directional">
        <vector name="direction" value="-0.4 -1 -0.3"/>
        <rgb name="irradiance" value="1.5"/>
    </emitter>
    <shape type="{kind}">
        <string name="filename" value="{file}"/>
        <bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <rotate x="1" angle="-90"/>
            <scale value="{ground}"/>
            <translate value="{floor}"/>
        </transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.45"/></bsdf>
    </shape>
</scene>
"#,
        near = (distance * 1e-3).max(1e-4),
        far = distance * 100.0 + ground * 2.0,
        eye = v(eye),
        target = v(centre),
        floor = v(Vec3::new(centre.x, lo.y, centre.z)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mesh_gets_a_studio_that_frames_it() {
        let dir = std::env::temp_dir().join(format!("montelux-studio-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let obj = dir.join("tetra & co.obj");
        std::fs::write(&obj, "v 0 0 0\nv 2 0 0\nv 0 2 0\nv 0 0 2\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n").unwrap();
        let s = studio_for_mesh(&obj, &[("spp".into(), "4".into())]).unwrap();
        assert_eq!(s.summary().triangles, 4 + 2);
        assert_eq!(s.sensor.sampler.sample_count, 4);
        assert_eq!(s.emitters.len(), 2);
        // the loader's dispatch on extension gives the same scene
        assert_eq!(crate::scene::load_file(&obj, &[]).unwrap().summary().triangles, 6);
        std::fs::write(dir.join("empty.ply"), "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n").unwrap();
        let e = studio_for_mesh(&dir.join("empty.ply"), &[]).unwrap_err().to_string();
        assert!(e.contains("empty.ply") && e.contains("no triangles"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
