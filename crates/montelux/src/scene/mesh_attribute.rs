//! Mesh attributes as textures (Mitsuba 3's `mesh_attribute`, v3.9.1): the value of a named
//! per-vertex or per-face attribute of the hit mesh, times the texture's `scale`.
//!
//! - `vertex_*`: barycentric interpolation over the hit triangle (i₀, i₁, i₂) with
//!   (b₀, b₁, b₂) = (1 − b₁ − b₂, b₁, b₂) from the intersection (`Hit::bary`),
//!   a(p) = b₀ a[i₀] + b₁ a[i₁] + b₂ a[i₂] (evaluated as b₀a₀ + (b₁a₁ + b₂a₂), like Mitsuba);
//! - `face_*`: the hit triangle's value, constant over it.
//!
//! Mitsuba's three lookups differ in what they accept (scalar variants throw otherwise):
//! a spectrum/colour parameter (`eval`: a diffuse reflectance…) takes 1 or 3 channels (1 is
//! a grey), a scalar parameter (`eval_1`: blend weight, mask opacity…) exactly 1, an RGB one
//! (`eval_3`: a normal map) exactly 3; a shape without the attribute is an error, and bump
//! maps cannot use it (no `eval_1_grad`). `resolve` performs those checks up front.

use glam::{Vec2, Vec3};

use crate::geometry::mesh::{MeshAttribute, TriangleMesh};

/// How a texture's value is used, which decides the channel counts Mitsuba accepts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AttributeUse {
    /// A spectrum / colour parameter (`Texture::eval`): 1 or 3 channels.
    Spectrum,
    /// A scalar parameter (`Texture::eval_1`): 1 channel.
    Scalar,
    /// An RGB value read as such (`Texture::eval_3`, e.g. a normal map): 3 channels.
    Rgb,
}

/// The index into `mesh.attributes` of the attribute `name`, if Mitsuba would evaluate it
/// for `use_`; otherwise the reason it would refuse.
pub fn resolve(mesh: &TriangleMesh, name: &str, use_: AttributeUse) -> Result<usize, String> {
    let i = mesh.attribute_index(name).ok_or_else(|| format!("the mesh has no attribute \"{name}\""))?;
    let c = mesh.attributes[i].channels;
    let ok = match use_ {
        AttributeUse::Spectrum => c == 1 || c == 3,
        AttributeUse::Scalar => c == 1,
        AttributeUse::Rgb => c == 3,
    };
    if ok {
        Ok(i)
    } else {
        Err(format!(
            "mesh attribute \"{name}\" has {c} channels; a {use_:?} parameter takes {}",
            match use_ {
                AttributeUse::Spectrum => "1 or 3",
                AttributeUse::Scalar => "1",
                AttributeUse::Rgb => "3",
            }
        ))
    }
}

#[inline]
fn channels3(v: &[f32]) -> Vec3 {
    match v.len() {
        0 => Vec3::ZERO,
        1 => Vec3::splat(v[0]),
        2 => Vec3::new(v[0], v[1], 0.0),
        _ => Vec3::new(v[0], v[1], v[2]),
    }
}

/// The attribute's value at barycentrics (b₁, b₂) of triangle `prim`, as RGB: one channel
/// is repeated (grey), 3 or more give the first three (see `resolve` for what Mitsuba
/// accepts).
#[inline]
pub fn eval_attribute(mesh: &TriangleMesh, attribute_index: usize, prim: u32, bary: Vec2) -> Vec3 {
    let a = &mesh.attributes[attribute_index];
    if a.per_face {
        return channels3(a.get(prim as usize));
    }
    let [i0, i1, i2] = mesh.indices[prim as usize].map(|i| i as usize);
    let (b1, b2) = (bary.x, bary.y);
    let b0 = 1.0 - b1 - b2;
    let (v0, v1, v2) = (channels3(a.get(i0)), channels3(a.get(i1)), channels3(a.get(i2)));
    v0 * b0 + (v1 * b1 + v2 * b2)
}

/// The first channel of the attribute's value (a scalar parameter).
#[inline]
pub fn eval_attribute_1(mesh: &TriangleMesh, attribute_index: usize, prim: u32, bary: Vec2) -> f32 {
    let a: &MeshAttribute = &mesh.attributes[attribute_index];
    if a.per_face {
        return a.get(prim as usize)[0];
    }
    let [i0, i1, i2] = mesh.indices[prim as usize].map(|i| i as usize);
    let (b1, b2) = (bary.x, bary.y);
    let b0 = 1.0 - b1 - b2;
    a.get(i0)[0] * b0 + (a.get(i1)[0] * b1 + a.get(i2)[0] * b2)
}

#[cfg(test)]
#[allow(clippy::excessive_precision)]
mod tests {
    use super::*;
    use crate::geometry::{Accel, Ray, Shape};
    use crate::scene::meshes::ply::read_ply;

    fn sphere_attribute_mesh() -> Option<TriangleMesh> {
        let p = montelux_testdata::shared("mitsuba-tests/tests/scenes/mesh_attributes/meshes/sphere_attribute.ply")?;
        Some(read_ply(&p).unwrap())
    }

    #[test]
    fn render_mesh_attribute_interpolation_and_resolution() {
        let mut m = TriangleMesh::rectangle();
        m.attributes.push(MeshAttribute {
            name: "vertex_color".into(),
            per_face: false,
            channels: 3,
            data: vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.5, 0.5, 0.5],
        });
        m.attributes.push(MeshAttribute { name: "face_weight".into(), per_face: true, channels: 1, data: vec![0.25, 0.75] });
        m.validate().unwrap();
        let c = resolve(&m, "vertex_color", AttributeUse::Spectrum).unwrap();
        let w = resolve(&m, "face_weight", AttributeUse::Scalar).unwrap();
        // triangle 0 = vertices (0, 1, 2): at (b1, b2) = (0.2, 0.3) → 0.5 v0 + 0.2 v1 + 0.3 v2
        let v = eval_attribute(&m, c, 0, Vec2::new(0.2, 0.3));
        assert!((v - Vec3::new(0.5, 0.2, 0.3)).length() < 1e-6, "{v}");
        // at a vertex: its value; a face attribute is constant over the triangle
        assert_eq!(eval_attribute(&m, c, 1, Vec2::new(1.0, 0.0)), Vec3::splat(0.5));
        assert_eq!(eval_attribute(&m, w, 1, Vec2::new(0.1, 0.1)), Vec3::splat(0.75));
        assert_eq!(eval_attribute_1(&m, w, 0, Vec2::new(0.6, 0.1)), 0.25);
        assert!((eval_attribute_1(&m, c, 0, Vec2::new(0.2, 0.3)) - 0.5).abs() < 1e-6);
        // what Mitsuba refuses
        assert!(resolve(&m, "vertex_color", AttributeUse::Scalar).is_err());
        assert!(resolve(&m, "face_weight", AttributeUse::Rgb).is_err());
        assert!(resolve(&m, "face_weight", AttributeUse::Spectrum).is_ok());
        assert!(resolve(&m, "vertex_nothing", AttributeUse::Spectrum).unwrap_err().contains("no attribute"));
    }

    /// Values at two ray hits on the mesh_attributes test sphere, against Mitsuba 3.9.1
    /// (`shape.eval_attribute_3/_1(name, si)` for the same rays, the mesh untransformed).
    #[test]
    fn render_mesh_attribute_matches_mitsuba_on_the_test_sphere() {
        let Some(mesh) = sphere_attribute_mesh() else { return };
        let accel = Accel::build(vec![Shape::mesh(mesh).unwrap()]);
        let Shape::Mesh(m) = &accel.shapes()[0] else { unreachable!() };
        let mesh = m.mesh();
        let color = resolve(mesh, "vertex_color", AttributeUse::Rgb).unwrap();
        let face_color = resolve(mesh, "face_color", AttributeUse::Rgb).unwrap();
        let weight = resolve(mesh, "face_weight", AttributeUse::Scalar).unwrap();
        let cases = [
            (
                Vec3::new(0.1, 0.2, -5.0),
                Vec3::new(0.0, 0.0, 1.0),
                14,
                Vec3::new(0.163585395, 0.69028914, 0.5673998),
                Vec3::new(0.629457593, 0.310209185, 0.252680689),
                0.39292264,
            ),
            (
                Vec3::new(-0.3, 0.45, 5.0),
                Vec3::new(0.02, -0.01, -1.0),
                272,
                Vec3::new(0.371584624, 0.682398021, 0.206263065),
                Vec3::new(0.695992172, 0.937669933, 0.724656284),
                0.910435319,
            ),
        ];
        for (o, d, prim, vc, fc, fw) in cases {
            let hit = accel.intersect(&Ray::new(o, d.normalize())).unwrap();
            assert_eq!(hit.prim, prim);
            let v = eval_attribute(mesh, color, hit.prim, hit.bary);
            assert!((v - vc).abs().max_element() < 2e-5, "{v} vs {vc}");
            assert_eq!(eval_attribute(mesh, face_color, hit.prim, hit.bary), fc);
            assert_eq!(eval_attribute_1(mesh, weight, hit.prim, hit.bary), fw);
        }
    }
}
