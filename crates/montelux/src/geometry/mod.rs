//! Geometry: transforms, triangle meshes, rays and their intersection with shapes, the BVH.

pub mod mesh;
pub mod transform;

pub use mesh::TriangleMesh;
pub use transform::Transform;
