//! Readers of scene and mesh files, one a format.

pub mod obj;
pub mod ply;
pub mod serialized;
pub mod mitsuba_xml;
