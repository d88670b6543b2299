//! The film plugins, one file each.

pub mod hdrfilm;
