//! Triangle meshes as loaded: vertex positions, optional per-vertex normals and uvs, and
//! index triples, in world space once `transform` has been applied (normals by (M⁻¹)ᵀ,
//! winding reversed when M flips handedness so geometric normals keep their side).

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
}

impl TriangleMesh {
    pub fn triangle_count(&self) -> usize {
        self.indices.len()
    }
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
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
        Ok(())
    }

    /// Apply `t` to positions and normals.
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

    /// Append another mesh (indices shifted); attributes kept only if both have them.
    pub fn append(&mut self, other: &TriangleMesh) {
        let base = self.positions.len() as u32;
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
        }
    }

    /// The cube [−1,1]³ with outward faces, 4 vertices per face (Mitsuba's `cube`).
    pub fn cube() -> TriangleMesh {
        let mut mesh = TriangleMesh { normals: Some(vec![]), uvs: Some(vec![]), ..Default::default() };
        let faces: [(Vec3, Vec3, Vec3); 6] = [
            (Vec3::X, Vec3::Y, Vec3::Z),
            (-Vec3::X, Vec3::Z, Vec3::Y),
            (Vec3::Y, Vec3::Z, Vec3::X),
            (-Vec3::Y, Vec3::X, Vec3::Z),
            (Vec3::Z, Vec3::X, Vec3::Y),
            (-Vec3::Z, Vec3::Y, Vec3::X),
        ];
        for (n, s, t) in faces {
            let base = mesh.positions.len() as u32;
            for (i, (a, b)) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].into_iter().enumerate() {
                mesh.positions.push(n + s * a + t * b);
                mesh.normals.as_mut().map(|v| v.push(n));
                mesh.uvs.as_mut().map(|v| v.push(Vec2::new([0.0, 1.0, 1.0, 0.0][i], [0.0, 0.0, 1.0, 1.0][i])));
            }
            // s × t = n for each face above, so (0,1,2) winds counter-clockwise seen from outside.
            mesh.indices.push([base, base + 1, base + 2]);
            mesh.indices.push([base + 2, base + 3, base]);
        }
        mesh
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn geometric_normal(m: &TriangleMesh, t: usize) -> Vec3 {
        let [a, b, c] = m.indices[t].map(|i| m.positions[i as usize]);
        (b - a).cross(c - a).normalize()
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
