//! Affine transforms of 3-space as 4×4 matrices M (points p ↦ M·(p,1), vectors v ↦ M·(v,0))
//! kept with their inverse; normals transform by the inverse transpose, n ↦ (M⁻¹)ᵀ·n.
//! Composition follows Mitsuba's XML: a later operation applies after the earlier ones,
//! T = M_k ⋯ M_2 M_1.

use glam::{Mat4, Vec3};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    pub matrix: Mat4,
    pub inverse: Mat4,
}

impl Default for Transform {
    fn default() -> Self {
        Transform::IDENTITY
    }
}

impl Transform {
    pub const IDENTITY: Transform = Transform { matrix: Mat4::IDENTITY, inverse: Mat4::IDENTITY };

    /// A transform from its matrix; None if the matrix is singular or not finite.
    pub fn from_matrix(matrix: Mat4) -> Option<Transform> {
        let det = matrix.determinant();
        if !det.is_finite() || det.abs() < 1e-30 || !matrix.is_finite() {
            return None;
        }
        let inverse = matrix.inverse();
        inverse.is_finite().then_some(Transform { matrix, inverse })
    }

    pub fn translate(t: Vec3) -> Transform {
        Transform { matrix: Mat4::from_translation(t), inverse: Mat4::from_translation(-t) }
    }

    /// Scale by `s` per axis; None if any factor is zero.
    pub fn scale(s: Vec3) -> Option<Transform> {
        Transform::from_matrix(Mat4::from_scale(s))
    }

    /// Rotation by `degrees` about `axis` (right-handed); None for a zero axis. Computed in
    /// f64, with quarter turns exact (cos 90° = 0, not the f32 −4.4e-8 that would open seams
    /// between walls meeting at a corner).
    pub fn rotate(axis: Vec3, degrees: f32) -> Option<Transform> {
        let a = axis.as_dvec3().try_normalize()?;
        let deg = degrees as f64;
        let quarter = deg / 90.0;
        let (sin, cos) = if quarter == quarter.round() {
            [(0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (-1.0, 0.0)][(quarter.round() as i64).rem_euclid(4) as usize]
        } else {
            deg.to_radians().sin_cos()
        };
        let t = 1.0 - cos;
        let (x, y, z) = (a.x, a.y, a.z);
        // Rodrigues' formula, columns of R.
        let m = glam::DMat4::from_cols(
            glam::DVec4::new(t * x * x + cos, t * x * y + sin * z, t * x * z - sin * y, 0.0),
            glam::DVec4::new(t * x * y - sin * z, t * y * y + cos, t * y * z + sin * x, 0.0),
            glam::DVec4::new(t * x * z + sin * y, t * y * z - sin * x, t * z * z + cos, 0.0),
            glam::DVec4::W,
        )
        .as_mat4();
        Some(Transform { matrix: m, inverse: m.transpose() })
    }

    /// Camera-to-world look-at (Mitsuba's convention: +z looks from `origin` to `target`,
    /// `up` fixes the roll, x = up × z, y = z × x). None when degenerate.
    pub fn look_at(origin: Vec3, target: Vec3, up: Vec3) -> Option<Transform> {
        let dir = (target - origin).try_normalize()?;
        let left = up.normalize_or_zero().cross(dir).try_normalize()?;
        let new_up = dir.cross(left);
        let m = Mat4::from_cols(left.extend(0.0), new_up.extend(0.0), dir.extend(0.0), origin.extend(1.0));
        Transform::from_matrix(m)
    }

    /// self after other: (self ∘ other)(p) = self(other(p)).
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform { matrix: self.matrix * other.matrix, inverse: other.inverse * self.inverse }
    }

    pub fn inverse(&self) -> Transform {
        Transform { matrix: self.inverse, inverse: self.matrix }
    }

    pub fn point(&self, p: Vec3) -> Vec3 {
        self.matrix.transform_point3(p)
    }
    pub fn vector(&self, v: Vec3) -> Vec3 {
        self.matrix.transform_vector3(v)
    }
    /// Transform a normal (not normalised).
    pub fn normal(&self, n: Vec3) -> Vec3 {
        self.inverse.transpose().transform_vector3(n)
    }
    /// Whether the transform flips orientation (negative determinant).
    pub fn flips_handedness(&self) -> bool {
        self.matrix.determinant() < 0.0
    }
    pub fn is_identity(&self) -> bool {
        self.matrix == Mat4::IDENTITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compose_order_and_inverse() {
        let t = Transform::translate(Vec3::new(1.0, 2.0, 3.0));
        let s = Transform::scale(Vec3::splat(2.0)).unwrap();
        // scale first, then translate
        let m = t.compose(&s);
        assert_eq!(m.point(Vec3::ONE), Vec3::new(3.0, 4.0, 5.0));
        assert!((m.inverse().point(Vec3::new(3.0, 4.0, 5.0)) - Vec3::ONE).length() < 1e-6);
        let r = Transform::rotate(Vec3::Z, 90.0).unwrap();
        assert_eq!(r.point(Vec3::X), Vec3::Y, "quarter turns are exact");
        assert_eq!(Transform::rotate(Vec3::X, -90.0).unwrap().point(Vec3::Y), -Vec3::Z);
        assert_eq!(Transform::rotate(Vec3::Y, 180.0).unwrap().point(Vec3::X), -Vec3::X);
        let r = Transform::rotate(Vec3::new(1.0, 1.0, 0.0), 37.0).unwrap();
        let g = Mat4::from_axis_angle(Vec3::new(1.0, 1.0, 0.0).normalize(), 37f32.to_radians());
        assert!((r.point(Vec3::Z) - g.transform_point3(Vec3::Z)).length() < 1e-6);
        assert!(Transform::scale(Vec3::new(1.0, 0.0, 1.0)).is_none());
    }

    #[test]
    fn normals_stay_perpendicular() {
        let m = Transform::scale(Vec3::new(1.0, 4.0, 1.0)).unwrap();
        let (t, n) = (Vec3::new(1.0, 1.0, 0.0), Vec3::new(1.0, -1.0, 0.0));
        assert!(m.vector(t).dot(m.normal(n)).abs() < 1e-6);
    }

    #[test]
    fn look_at_maps_z_to_the_view_direction() {
        let l = Transform::look_at(Vec3::new(0.0, 1.0, 5.0), Vec3::new(0.0, 1.0, 0.0), Vec3::Y).unwrap();
        assert!((l.vector(Vec3::Z) - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-6);
        assert!((l.point(Vec3::ZERO) - Vec3::new(0.0, 1.0, 5.0)).length() < 1e-6);
        assert!((l.vector(Vec3::Y) - Vec3::Y).length() < 1e-6);
        assert!(Transform::look_at(Vec3::ZERO, Vec3::ZERO, Vec3::Y).is_none());
    }
}
