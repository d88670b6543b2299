//! Geometry: transforms, triangle meshes, rays and their intersection with shapes, the BVH.

pub mod accel;
pub mod bounds;
pub mod bsplinecurve;
pub mod bvh;
pub mod bvh8;
mod collapse;
pub mod cylinder;
pub mod disk;
pub mod ellipsoid;
pub mod frame;
pub mod hit;
mod huge_pages;
pub mod instance;
pub mod linearcurve;
pub mod mesh;
pub mod ray;
pub mod sdfgrid;
pub mod shape;
pub mod sphere;
pub mod tangent;
pub mod transform;
pub mod triangle;
pub mod triangle4;

pub use accel::{Accel, Batch, BvhStats};
pub use bounds::Bounds3;
pub use bsplinecurve::BSplineCurve;
pub use cylinder::Cylinder;
pub use disk::Disk;
pub use hit::{Hit, Nearest};
pub use instance::Instance;
pub use linearcurve::LinearCurve;
pub use mesh::TriangleMesh;
pub use ray::{offset_ray_origin, Ray};
pub use shape::{AreaSample, Mesh, Shape, SolidAngleSample};
pub use sphere::Sphere;
pub use transform::Transform;
