//! Readers of scene and mesh files, one a format.

pub mod mitsuba_xml;
pub mod obj;
pub mod options;
pub mod ply;
pub mod serialized;

pub use options::{Interrupt, LoadOptions};

#[cfg(test)]
mod hostile_tests;
