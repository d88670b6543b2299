//! The shape plugins, one file each: geometry in world space (`to_world` and `flip_normals`,
//! the parameters every shape has, are read by the reader with the shape's nested BSDF, area
//! emitter and sensor; `shapegroup` and `instance` are the reader's structure).

pub mod bsplinecurve;
pub mod cube;
pub mod cylinder;
pub mod disk;
pub mod ellipsoids;
pub mod ellipsoidsmesh;
pub mod linearcurve;
pub mod mesh;
pub mod obj;
pub mod ply;
pub mod rectangle;
pub mod sdfgrid;
pub mod serialized;
pub mod sphere;
