//! Triangle meshes as loaded: vertex positions, optional per-vertex normals and uvs, and
//! index triples, in world space once `transform` has been applied (normals by (M⁻¹)ᵀ,
//! winding reversed when M flips handedness so geometric normals keep their side).
//!
//! Named attributes (Mitsuba's mesh attributes, read by `mesh_attribute` textures): a
//! `vertex_*` attribute holds `channels` values per vertex, a `face_*` one `channels` values
//! per triangle (a polygon's value repeated over each triangle it was split into). They are
//! not geometric: `transform` leaves them as they are (Mitsuba does not transform them
//! either) and the winding swap keeps every vertex and triangle index, so they stay attached.

use glam::{Vec2, Vec3};

use super::transform::Transform;

#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    pub positions: Vec<Vec3>,
    /// Per-vertex shading normals (same length as positions), if the file has them.
    pub normals: Option<Vec<Vec3>>,
    /// Per-vertex texture coordinates, if the file has them.
    pub uvs: Option<Vec<Vec2>>,
    pub indices: Vec<[u32; 3]>,
    /// Named per-vertex / per-triangle attributes (`vertex_color`, `face_weight`, …).
    pub attributes: Vec<MeshAttribute>,
}

/// A named attribute of a mesh: `channels` values per vertex, or per triangle if `per_face`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshAttribute {
    /// Mitsuba's name, starting with `vertex_` or `face_` (e.g. `vertex_color`).
    pub name: String,
    pub per_face: bool,
    pub channels: usize,
    /// `channels` values per vertex (triangle), vertex (triangle) after vertex.
    pub data: Vec<f32>,
}

impl MeshAttribute {
    /// The values of vertex (or triangle) `i`.
    #[inline]
    pub fn get(&self, i: usize) -> &[f32] {
        &self.data[i * self.channels..(i + 1) * self.channels]
    }
}

impl TriangleMesh {
    pub fn triangle_count(&self) -> usize {
        self.indices.len()
    }
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }
    /// The attribute called `name`, by index into `attributes`.
    pub fn attribute_index(&self, name: &str) -> Option<usize> {
        self.attributes.iter().position(|a| a.name == name)
    }
    pub fn attribute(&self, name: &str) -> Option<&MeshAttribute> {
        self.attributes.iter().find(|a| a.name == name)
    }

    /// Check what readers cannot guarantee: finite values, indices in range, attribute
    /// arrays as long as the position array. The message names the first offender.
    pub fn validate(&self) -> Result<(), String> {
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(format!("vertex {i} has a non-finite position {:?}", self.positions[i]));
        }
        let n = self.positions.len();
        if let Some(normals) = &self.normals {
            if normals.len() != n {
                return Err(format!("{} normals for {n} vertices", normals.len()));
            }
            if let Some(i) = normals.iter().position(|v| !v.is_finite()) {
                return Err(format!("vertex {i} has a non-finite normal {:?}", normals[i]));
            }
        }
        if let Some(uvs) = &self.uvs {
            if uvs.len() != n {
                return Err(format!("{} uvs for {n} vertices", uvs.len()));
            }
            if let Some(i) = uvs.iter().position(|v| !v.is_finite()) {
                return Err(format!("vertex {i} has a non-finite uv {:?}", uvs[i]));
            }
        }
        if let Some((t, tri)) = self.indices.iter().enumerate().find(|(_, t)| t.iter().any(|&v| v as usize >= n)) {
            return Err(format!("triangle {t} refers to vertex {:?} but there are {n} vertices", tri));
        }
        for (k, a) in self.attributes.iter().enumerate() {
            let (count, what) = if a.per_face { (self.indices.len(), "triangles") } else { (n, "vertices") };
            if a.channels == 0 || a.data.len() != count * a.channels {
                return Err(format!("attribute \"{}\" has {} values of {} channels for {count} {what}", a.name, a.data.len(), a.channels));
            }
            if self.attributes[..k].iter().any(|b| b.name == a.name) {
                return Err(format!("two attributes named \"{}\"", a.name));
            }
        }
        Ok(())
    }

    /// Apply `t` to positions and normals (attributes are kept as they are).
    pub fn transform(&mut self, t: &Transform) {
        if t.is_identity() {
            return;
        }
        for p in &mut self.positions {
            *p = t.point(*p);
        }
        if let Some(normals) = &mut self.normals {
            for v in normals.iter_mut() {
                *v = t.normal(*v).normalize_or_zero();
            }
        }
        if t.flips_handedness() {
            for tri in &mut self.indices {
                tri.swap(1, 2);
            }
        }
    }

    /// Append another mesh (indices shifted); normals, uvs and each named attribute kept
    /// only if both have them (attributes: the same name, kind and channel count).
    pub fn append(&mut self, other: &TriangleMesh) {
        let base = self.positions.len() as u32;
        if self.positions.is_empty() {
            self.attributes = other.attributes.clone();
        } else {
            let mut kept = Vec::with_capacity(self.attributes.len());
            for mut a in std::mem::take(&mut self.attributes) {
                if let Some(b) = other.attributes.iter().find(|b| b.name == a.name && b.per_face == a.per_face && b.channels == a.channels) {
                    a.data.extend_from_slice(&b.data);
                    kept.push(a);
                }
            }
            self.attributes = kept;
        }
        let keep_normals = self.normals.is_some() && other.normals.is_some() || self.positions.is_empty() && other.normals.is_some();
        let keep_uvs = self.uvs.is_some() && other.uvs.is_some() || self.positions.is_empty() && other.uvs.is_some();
        self.normals = if keep_normals {
            let mut v = self.normals.take().unwrap_or_default();
            v.extend_from_slice(other.normals.as_deref().unwrap_or_default());
            Some(v)
        } else {
            None
        };
        self.uvs = if keep_uvs {
            let mut v = self.uvs.take().unwrap_or_default();
            v.extend_from_slice(other.uvs.as_deref().unwrap_or_default());
            Some(v)
        } else {
            None
        };
        self.positions.extend_from_slice(&other.positions);
        self.indices.extend(other.indices.iter().map(|t| [t[0] + base, t[1] + base, t[2] + base]));
    }

    /// Smooth vertex normals where a file gave none, as Mitsuba 3 makes them: each vertex
    /// gets Σ over its triangles of the unit face normal times the triangle's angle at the
    /// vertex (Thürmer & Wüthrich 1998), normalised; a vertex whose sum vanishes gets
    /// (1, 0, 0) as in Mitsuba. Zero-area triangles contribute nothing. Call after
    /// `transform` (the angles are those of world space, as in Mitsuba).
    pub fn compute_vertex_normals(&mut self) {
        let mut sums = vec![glam::DVec3::ZERO; self.positions.len()];
        for tri in &self.indices {
            let v = tri.map(|i| self.positions[i as usize].as_dvec3());
            let n = (v[1] - v[0]).cross(v[2] - v[0]);
            if !(n.length_squared() > 0.0) || !n.is_finite() {
                continue;
            }
            let n = n.normalize();
            for k in 0..3 {
                let (a, b) = ((v[(k + 1) % 3] - v[k]).normalize(), (v[(k + 2) % 3] - v[k]).normalize());
                sums[tri[k] as usize] += n * unit_angle(a, b);
            }
        }
        self.normals = Some(
            sums.into_iter()
                .map(|s| {
                    let l = s.length();
                    if l > 0.0 && l.is_finite() {
                        (s / l).as_vec3()
                    } else {
                        Vec3::X
                    }
                })
                .collect(),
        );
    }

    /// Surface area Σ ½|(b − a) × (c − a)|.
    pub fn area(&self) -> f64 {
        self.indices
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.positions[i as usize].as_dvec3());
                0.5 * (b - a).cross(c - a).length()
            })
            .sum()
    }

    /// A unit rectangle [−1,1]² in the z = 0 plane facing +z, uvs over [0,1]² (Mitsuba's
    /// `rectangle`).
    pub fn rectangle() -> TriangleMesh {
        TriangleMesh {
            positions: vec![Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 0.0), Vec3::new(-1.0, 1.0, 0.0)],
            normals: Some(vec![Vec3::Z; 4]),
            uvs: Some(vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0), Vec2::new(0.0, 1.0)]),
            indices: vec![[0, 1, 2], [2, 3, 0]],
            attributes: Vec::new(),
        }
    }

    /// The cube [−1,1]³ with outward faces, 4 vertices per face, laid out as Mitsuba 3's
    /// `cube` (v3.9.1: its vertex order, per-face uv corners (0,1) (1,1) (1,0) (0,0) and
    /// triangles (0,1,2) (3,0,2) of each face), so that textures land where Mitsuba puts them.
    pub fn cube() -> TriangleMesh {
        // per face: the outward normal and its four corners in Mitsuba's order
        let faces: [(Vec3, [[f32; 3]; 4]); 6] = [
            (-Vec3::Y, [[1.0, -1.0, -1.0], [1.0, -1.0, 1.0], [-1.0, -1.0, 1.0], [-1.0, -1.0, -1.0]]),
            (Vec3::Y, [[1.0, 1.0, -1.0], [-1.0, 1.0, -1.0], [-1.0, 1.0, 1.0], [1.0, 1.0, 1.0]]),
            (Vec3::X, [[1.0, -1.0, -1.0], [1.0, 1.0, -1.0], [1.0, 1.0, 1.0], [1.0, -1.0, 1.0]]),
            (Vec3::Z, [[1.0, -1.0, 1.0], [1.0, 1.0, 1.0], [-1.0, 1.0, 1.0], [-1.0, -1.0, 1.0]]),
            (-Vec3::X, [[-1.0, -1.0, 1.0], [-1.0, 1.0, 1.0], [-1.0, 1.0, -1.0], [-1.0, -1.0, -1.0]]),
            (-Vec3::Z, [[1.0, 1.0, -1.0], [1.0, -1.0, -1.0], [-1.0, -1.0, -1.0], [-1.0, 1.0, -1.0]]),
        ];
        let uv = [Vec2::new(0.0, 1.0), Vec2::new(1.0, 1.0), Vec2::new(1.0, 0.0), Vec2::new(0.0, 0.0)];
        let mut mesh = TriangleMesh { normals: Some(vec![]), uvs: Some(vec![]), ..Default::default() };
        for (n, corners) in faces {
            let base = mesh.positions.len() as u32;
            for (k, c) in corners.into_iter().enumerate() {
                mesh.positions.push(Vec3::from(c));
                if let Some(v) = mesh.normals.as_mut() {
                    v.push(n);
                }
                if let Some(v) = mesh.uvs.as_mut() {
                    v.push(uv[k]);
                }
            }
            // (0, 1, 2) and (3, 0, 2) wind counter-clockwise seen from outside
            mesh.indices.push([base, base + 1, base + 2]);
            mesh.indices.push([base + 3, base, base + 2]);
        }
        mesh
    }
}

/// The angle between unit vectors a and b, accurate near 0 and π (unlike acos of the dot).
fn unit_angle(a: glam::DVec3, b: glam::DVec3) -> f64 {
    if a.dot(b) < 0.0 {
        std::f64::consts::PI - 2.0 * ((a + b).length() * 0.5).min(1.0).asin()
    } else {
        2.0 * ((a - b).length() * 0.5).min(1.0).asin()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn geometric_normal(m: &TriangleMesh, t: usize) -> Vec3 {
        let [a, b, c] = m.indices[t].map(|i| m.positions[i as usize]);
        (b - a).cross(c - a).normalize()
    }

    /// Angle weights: a corner shared by three faces at right angles gets the diagonal
    /// whatever the faces' triangulation (the cube's corner vertices are shared here);
    /// a flat mesh its face normal; an unused vertex Mitsuba's (1, 0, 0).
    #[test]
    fn vertex_normals_are_angle_weighted() {
        // A corner of three unit squares, each split into two triangles, sharing vertices.
        let p = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
        let mut m = TriangleMesh {
            positions: vec![p(0., 0., 0.), p(1., 0., 0.), p(0., 1., 0.), p(0., 0., 1.), p(1., 1., 0.), p(0., 1., 1.), p(1., 0., 1.), p(5., 5., 5.)],
            ..Default::default()
        };
        // −z face (0,2,4,1), −x face (0,3,5,2), −y face (0,1,6,3), each as two triangles
        // that both touch the corner: its angle there is split between them.
        m.indices = vec![[0, 2, 4], [0, 4, 1], [0, 3, 5], [0, 5, 2], [0, 1, 6], [0, 6, 3]];
        m.compute_vertex_normals();
        let n = m.normals.as_ref().unwrap();
        assert!((n[0] + Vec3::ONE.normalize()).length() < 1e-6, "{:?}", n[0]);
        assert_eq!(n[7], Vec3::X);
        let mut flat = TriangleMesh::rectangle();
        flat.normals = None;
        flat.compute_vertex_normals();
        assert!(flat.normals.unwrap().iter().all(|v| (*v - Vec3::Z).length() < 1e-6));
    }

    #[test]
    fn cube_faces_point_outwards_and_area_is_24() {
        let c = TriangleMesh::cube();
        assert_eq!(c.triangle_count(), 12);
        assert!((c.area() - 24.0).abs() < 1e-9);
        for t in 0..12 {
            let [a, b, cc] = c.indices[t].map(|i| c.positions[i as usize]);
            let centre = (a + b + cc) / 3.0;
            assert!(geometric_normal(&c, t).dot(centre) > 0.0, "face {t} points inwards");
        }
        c.validate().unwrap();
    }

    #[test]
    fn rectangle_faces_plus_z() {
        let r = TriangleMesh::rectangle();
        assert!((r.area() - 4.0).abs() < 1e-9);
        assert!((geometric_normal(&r, 0) - Vec3::Z).length() < 1e-6);
    }

    #[test]
    fn mirroring_keeps_the_geometric_normal_outside() {
        let mut c = TriangleMesh::cube();
        c.transform(&Transform::scale(Vec3::new(-1.0, 1.0, 1.0)).unwrap());
        for t in 0..12 {
            let [a, b, cc] = c.indices[t].map(|i| c.positions[i as usize]);
            assert!(geometric_normal(&c, t).dot((a + b + cc) / 3.0) > 0.0);
        }
    }

    fn with_attributes(mut m: TriangleMesh) -> TriangleMesh {
        let (v, t) = (m.vertex_count(), m.triangle_count());
        m.attributes.push(MeshAttribute { name: "vertex_color".into(), per_face: false, channels: 3, data: (0..3 * v).map(|i| i as f32).collect() });
        m.attributes.push(MeshAttribute { name: "face_weight".into(), per_face: true, channels: 1, data: (0..t).map(|i| i as f32 * 0.5).collect() });
        m
    }

    #[test]
    fn geometry_mesh_attributes_survive_transform_and_append() {
        let m = with_attributes(TriangleMesh::cube());
        m.validate().unwrap();
        let mut mirrored = m.clone();
        mirrored.transform(&Transform::scale(Vec3::new(-1.0, 2.0, 1.0)).unwrap());
        assert_eq!(mirrored.attributes, m.attributes);
        // append: kept when both have them (shifted by nothing: values are per element)
        let mut a = with_attributes(TriangleMesh::rectangle());
        a.append(&with_attributes(TriangleMesh::rectangle()));
        a.validate().unwrap();
        assert_eq!(a.attribute("face_weight").unwrap().data, [0.0, 0.5, 0.0, 0.5]);
        assert_eq!(a.attribute("vertex_color").unwrap().get(5), [3.0, 4.0, 5.0]);
        // into an empty mesh: taken over; with a mesh lacking one: dropped
        let mut e = TriangleMesh::default();
        e.append(&m);
        assert_eq!(e.attributes, m.attributes);
        let mut b = with_attributes(TriangleMesh::rectangle());
        b.append(&TriangleMesh::rectangle());
        assert!(b.attributes.is_empty());
        b.validate().unwrap();
        // wrong lengths and duplicate names are refused
        let mut bad = with_attributes(TriangleMesh::rectangle());
        bad.attributes[1].data.pop();
        assert!(bad.validate().unwrap_err().contains("face_weight"));
        let mut dup = with_attributes(TriangleMesh::rectangle());
        dup.attributes[1].name = "vertex_color".into();
        dup.attributes[1].per_face = false;
        assert!(dup.validate().is_err());
    }

    #[test]
    fn validation_names_the_problem() {
        let mut m = TriangleMesh::rectangle();
        m.indices.push([0, 1, 9]);
        assert!(m.validate().unwrap_err().contains("triangle 2"));
        let mut m = TriangleMesh::rectangle();
        m.positions[1].x = f32::NAN;
        assert!(m.validate().unwrap_err().contains("vertex 1"));
    }
}
