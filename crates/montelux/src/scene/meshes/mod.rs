//! Readers of mesh files, one a format (the shape plugins in `shapes/` call them).

pub mod obj;
pub mod ply;
pub mod serialized;
